//! The ROS 2 MCAP log (profile `ros2`, zstd chunks, a summary with message indexes).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::{Seek, Write};

use compactor_core::GRAVITY_M_S2;

use crate::cdr::{encode_float64, Imu};
use crate::units::STANDARD_GRAVITY_M_S2;

use super::*;

/// One message to write, sorted by log time.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub(super) struct Slot {
    log_time: u64,
    kind: u8, // 0 imu, 1 proximity, 2 load cell
    index: u16,
    sample: u32,
}

/// How [`write_mcap_to_with`] lays out the log.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct McapOptions {
    /// zstd-compressed chunks (the ROS 2 logger's); false writes them uncompressed.
    pub zstd: bool,
    /// Target uncompressed chunk size, bytes. Default 1 MiB.
    pub chunk_bytes: u64,
}

impl Default for McapOptions {
    fn default() -> Self {
        Self {
            zstd: true,
            chunk_bytes: 1 << 20,
        }
    }
}

/// The ROS 2 MCAP log of `rec` (see the module docs) into `out`; returns the writer.
pub fn write_mcap_to<W: Write + Seek>(rec: &SynthRecording, out: W) -> Result<W, SynthError> {
    write_mcap_to_with(rec, out, &McapOptions::default())
}

/// [`write_mcap_to`] with other chunking or no compression (small fuzz seeds, for example).
pub fn write_mcap_to_with<W: Write + Seek>(
    rec: &SynthRecording,
    out: W,
    options: &McapOptions,
) -> Result<W, SynthError> {
    let err = |e: ::mcap::McapError| SynthError::Mcap {
        path: "(mcap)".to_string(),
        message: e.to_string(),
    };
    let model = &rec.model;
    let rate = model.sample_rate_hz;
    let stamp = |j: usize| model.start_unix_ns + (j as f64 * 1e9 / rate).round() as i64;
    let opts = ::mcap::WriteOptions::new()
        .profile("ros2")
        .library("compactor field-io synth")
        .compression(options.zstd.then_some(::mcap::Compression::Zstd))
        .chunk_size(Some(options.chunk_bytes.max(1)));
    let mut w = opts.create(out).map_err(err)?;
    // Metadata first: a record outside a chunk would close the chunk of schemas and channels.
    let p = &rec.params;
    let mut meta = BTreeMap::new();
    meta.insert(
        "machine".to_string(),
        "Wimmer WBB 530 (simulated)".to_string(),
    );
    meta.insert(
        "site".to_string(),
        "synthetic (compactor-core simulator)".to_string(),
    );
    meta.insert(
        "operator_setting".to_string(),
        format!(
            "{} Hz, hold-down about {:.1} kN",
            p.exciter.freq_hz,
            p.load.added_mass_kg * GRAVITY_M_S2 / 1e3
        ),
    );
    meta.insert("description".to_string(), rec.description.clone());
    meta.insert(
        "ring_offset_deg".to_string(),
        format!("{}", model.proximity.ring_offset_deg),
    );
    w.write_metadata(&::mcap::records::Metadata {
        name: "recording".to_string(),
        metadata: meta,
    })
    .map_err(err)?;
    let imu_schema = w
        .add_schema("sensor_msgs/msg/Imu", "ros2msg", IMU_MSG.as_bytes())
        .map_err(err)?;
    let f64_schema = w
        .add_schema("std_msgs/msg/Float64", "ros2msg", FLOAT64_MSG.as_bytes())
        .map_err(err)?;
    let prox_schema = w
        .add_schema(
            "compactor_msgs/ProximitySample",
            "jsonschema",
            PROXIMITY_SCHEMA.as_bytes(),
        )
        .map_err(err)?;
    let qos: BTreeMap<String, String> =
        [("offered_qos_profiles".to_string(), String::new())].into();
    let mut imu_channels = Vec::new();
    for a in &rec.accelerometers {
        imu_channels.push(
            w.add_channel(imu_schema, &a.placement.topic, "cdr", &qos)
                .map_err(err)?,
        );
    }
    let lc_channel = match &rec.load_cell {
        Some(_) => Some(
            w.add_channel(f64_schema, MCAP_LOAD_CELL, "cdr", &qos)
                .map_err(err)?,
        ),
        None => None,
    };
    let prox_channel = w
        .add_channel(prox_schema, MCAP_PROXIMITY, "json", &BTreeMap::new())
        .map_err(err)?;

    // Every message by log time (IMU messages arrive late, by a random delay).
    let n = rec.time_s.len();
    let mut slots = Vec::with_capacity(n * (rec.accelerometers.len() + 1) + 2 * n);
    let (d0, d1) = model.imu_log_delay_ns;
    for ai in 0..rec.accelerometers.len() {
        let mut rng = Pcg32::new(model.seed, 400 + ai as u64);
        for j in 0..n {
            let delay = d0 + ((d1 - d0) as f64 * rng.uniform()) as u64;
            slots.push(Slot {
                log_time: stamp(j) as u64 + delay,
                kind: 0,
                index: ai as u16,
                sample: j as u32,
            });
        }
    }
    for j in 0..n {
        slots.push(Slot {
            log_time: stamp(j) as u64,
            kind: 1,
            index: 0,
            sample: j as u32,
        });
    }
    if let Some(lc) = &rec.load_cell {
        for (l, t) in lc.time_s.iter().enumerate() {
            slots.push(Slot {
                log_time: (model.start_unix_ns + (t * 1e9).round() as i64) as u64,
                kind: 2,
                index: 0,
                sample: l as u32,
            });
        }
    }
    slots.sort_unstable();

    let var = (model.accel.noise_g_rms * STANDARD_GRAVITY_M_S2).powi(2);
    let mut cov = [0.0; 9];
    for i in [0, 4, 8] {
        cov[i] = var;
    }
    let ms2 = model.accel.lsb_g * STANDARD_GRAVITY_M_S2;
    let mut seq = vec![0u32; imu_channels.len() + 2];
    let mut json = String::with_capacity(128);
    for s in &slots {
        let j = s.sample as usize;
        let (channel_id, data, si): (u16, Vec<u8>, usize) = match s.kind {
            0 => {
                let a = &rec.accelerometers[s.index as usize];
                let st = stamp(j);
                let imu = Imu {
                    stamp_sec: st.div_euclid(1_000_000_000) as i32,
                    stamp_nanosec: st.rem_euclid(1_000_000_000) as u32,
                    frame_id: a.placement.frame_id.clone(),
                    orientation: [0.0, 0.0, 0.0, 1.0],
                    angular_velocity: [0.0; 3],
                    linear_acceleration: [0, 1, 2].map(|axis| a.counts[axis][j] as f64 * ms2),
                    linear_acceleration_covariance: cov,
                };
                (
                    imu_channels[s.index as usize],
                    imu.encode(),
                    s.index as usize,
                )
            }
            1 => {
                let st = stamp(j);
                json.clear();
                let _ = write!(
                    json,
                    "{{\"t\": {}.{:09}, \"volts\": [",
                    st.div_euclid(1_000_000_000),
                    st.rem_euclid(1_000_000_000)
                );
                for (k, pc) in rec.proximity.iter().enumerate() {
                    let sep = if k == 0 { "" } else { ", " };
                    let _ = write!(json, "{sep}{:.3}", pc.volts[j]);
                }
                json.push_str("]}");
                (prox_channel, json.as_bytes().to_vec(), imu_channels.len())
            }
            _ => {
                let lc = rec.load_cell.as_ref().expect("slot of the load cell");
                (
                    lc_channel.expect("load-cell channel"),
                    encode_float64(lc.force_n[j]),
                    imu_channels.len() + 1,
                )
            }
        };
        seq[si] += 1;
        let header = ::mcap::records::MessageHeader {
            channel_id,
            sequence: seq[si],
            log_time: s.log_time,
            publish_time: s.log_time,
        };
        w.write_to_known_channel(&header, &data).map_err(err)?;
    }
    w.finish().map_err(err)?;
    Ok(w.into_inner())
}
