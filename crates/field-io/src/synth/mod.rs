//! Synthetic field recordings: the core simulator seen through a model of the WBB 530's sensors,
//! written as a DAQ CSV export or a ROS 2 MCAP log together with the matching layout file
//! (`compactor synth`). For tests, demos and the readers' fuzz seeds.
//!
//! [`synthesize`] runs [`compactor_core::simulate::Simulation`] from the static equilibrium,
//! drops [`SensorModel::settle_s`] of start-up transient and samples the plate and frame motion on
//! an internal grid that is an integer multiple (≥ 4×) of the sensor rate and of the load cell's
//! rate. From there each sensor is modelled as it is described in `shared/field-samples/README.md`:
//!
//! | sensor | model (defaults) |
//! |---|---|
//! | accelerometers (ADXL375) | 3200 Hz; per axis: specific force (gravity included, z up), × sensitivity error (uniform ±1 %), + cross-axis coupling (uniform ±0.5 % of the other axes), + zero-g offset (uniform ±30 mg), + white noise 0.15 g RMS, quantised to 49 mg LSB in 13 bits (±4096 LSB = ±200.7 g, clipped there). Optional causal 2nd-order low-pass ([`AccelModel::bandwidth_hz`], default off). |
//! | proximity sensors Ini_1..4 | nominal 0°, 90°, 180°, 270° plus one common ring offset (default 12°); each pulse `base + (peak − base) cos²(π d / w)` for `|d| < w/2`, `d` the unbalance's angle from the sensor, `w` ≈ 30° (±2° per sensor), base 0.4–0.7 V, peak 21–23 V (drawn per sensor), + 30 mV RMS noise, clipped to 0..24 V, 1 mV resolution. |
//! | load cell | the hold-down's force on the frame, compression positive, + 30 N tare, causal 2nd-order Butterworth at 1 kHz (DAQ) or 300 Hz (ROS node), + 12 N RMS noise, 0.1 N resolution; 3200 Hz (DAQ) or 1000 Hz (ROS). |
//!
//! Every random draw comes from a seeded [`Pcg32`] ([`SensorModel::seed`]), one stream per sensor,
//! so a recording is reproducible bit for bit.
//!
//! **Motion of each sensor.** [`synthesize`] runs the vertical model (MODEL.md, `z` down),
//! [`synthesize_rocking`] the rocking plate ([`synthesize_scenario`] takes the scenario's
//! `model`). With `G` the model's gravity (9.81 m/s²) the upward specific forces are
//! `f1 = G − z1''` (plate) and `f2 = G − z2''` (frame). Choices and approximations:
//!
//! - On the rocking model a point at `x` ahead of a body's mass centre moves as `z + x φ`
//!   (MODEL.md, pitch `φ` nose down positive), and a sensor's `x_k` is from the exciter axis,
//!   which sits `x_e` ahead of the plate's mass centre. Plate sensor k reads vertically
//!   `G − (z1'' + (x_e + x_k) φ1'')`, plus the roll of the sensor model (below; the model has
//!   no roll): the reader's plane fit gives `−φ1''` as its pitch (front up) and
//!   `G − z1'' − x_e φ1''` at the axis. The frame sensor reads `G − (z2'' + (x_e + x_k) φ2'')`
//!   (the frame's mass centre above the plate's). [`SensorModel::pitch_per_m`] is not used.
//!   The reader's `F_b` (eq. 5 with the axis's and the frame sensor's accelerations) then
//!   differs from the model's by `(m_b + m_e) x_e φ1'' + m_f (x_e + x_f) φ2''`: it knows no
//!   mass centres.
//!
//! - On the vertical model, plate sensor k (at `x_k`, `y_k` from the exciter axis) reads vertically
//!   `f1 + (f1 − G)(p x_k + r y_k)`: an optional small pitch and roll whose accelerations are
//!   proportional to the plate's dynamic vertical acceleration ([`SensorModel::pitch_per_m`],
//!   default 0.3 /m: the front sensors swing 9 % more than the centre, the rear ones 8 % less, as
//!   in the lane-2 samples; [`SensorModel::roll_per_m`], default 0.05 /m). The plane fit of the
//!   reader recovers `f1` at the axis exactly from it.
//! - Plate X (forward) is the horizontal shake of the lower mass by the unbalance,
//!   `m_e e θ² cos ψ / (m_b + m_e)` (momentum balance of plate + unbalance with no horizontal
//!   force from soil or buffers: an approximation; the real plate is restrained a little). Y is
//!   zero motion (noise, offset and cross-axis only). The sensors' height under the axis
//!   (0.055 m), which would add pitch to X, is ignored.
//! - Frame: vertical `f2`; X and Y zero motion.
//! - Exciter angle ψ = the model's `θ t + φ0` (0° forward, 90° top: MODEL.md's `F_ex = m_e e θ²
//!   sin ψ` acts upward); it increases, so the unbalance passes Ini_1, Ini_2, Ini_3, Ini_4
//!   (front → top → rear → bottom). Sensor k's pulse is centred where ψ = `90° (k − 1) + offset`.
//! - Load cell: with [`LoadMode::Mass`](compactor_core::LoadMode::Mass) (the paper's interpretation, `m_a` is mass on the frame)
//!   the hold-down pushes the frame with `m_a (G − z2'')`: the force that accelerates `m_a`
//!   together with the frame, so it swings with the frame's motion and can go into tension. With
//!   [`LoadMode::Force`](compactor_core::LoadMode::Force) it is the constant `m_a G`. Either way the reader's
//!   `F_b = (m_b + m_e) f1 + m_f f2 + F_lc − F_ex` is then eq. (5) of MODEL.md exactly. Without a
//!   load cell ([`SensorModel::load_cell`] `None`) the layout gives `m_a` instead.
//!
//! Not modelled: exciter speed changes (the core model has one frequency), the hydraulic
//! regulator's ripple, missing or doubled pulses (see `tests/suite/synthetic.rs` for those), a plate that
//! rotates about another point than the axis.
//!
//! **Writers.** [`write_csv`] writes a DAQ export like `lane2_pass1.csv` (semicolon, decimal comma,
//! CRLF, a names row and a units row, `Zeit` in s, accelerations in g, proximity in V, the load
//! cell in kN); [`write_mcap`] a ROS 2 log like `lane2_pass2.mcap` (profile `ros2`, zstd chunks of
//! about 1 MiB, a summary with message indexes; CDR `sensor_msgs/msg/Imu` per accelerometer stamped
//! by `header.stamp` and logged 0.3–1.1 ms later, CDR `std_msgs/msg/Float64` load cell in N at its
//! own rate stamped by `log_time`, JSON proximity `{"t": s, "volts": [..]}` with a jsonschema, and a
//! `recording` metadata record). Both write the recording and its layout TOML (same stem,
//! `.toml`) to temporary files in the target folder and rename them into place, so no reader ever
//! sees half a file. [`write_csv_to`] and [`write_mcap_to`] write to any writer (in memory for
//! tests); [`csv_layout_toml`] and [`mcap_layout_toml`] give the layouts as text.
//!
//! ```
//! use field_io::synth::{synthesize, SensorModel};
//! use compactor_core::Scenario;
//!
//! let s = Scenario::bundled_with_overrides("frame1", &["m_a=250".into()]).unwrap();
//! let model = SensorModel { settle_s: 0.2, ..SensorModel::daq() };
//! let rec = synthesize(&s.params, 0.05, &model, ()).unwrap();
//! assert_eq!(rec.time_s.len(), 160); // 0.05 s at 3200 Hz
//! let mut csv = Vec::new();
//! field_io::synth::write_csv_to(&rec, &mut csv).unwrap();
//! assert!(csv.starts_with(b"Zeit;BP_VL_X;BP_VL_Y;BP_VL_Z;"));
//! ```
//!
//! | file | what |
//! |---|---|
//! | `csv.rs` | The DAQ CSV export (semicolon, decimal comma, CRLF, names and units rows). |
//! | `files.rs` | Recordings and their layouts written to disk, each atomically. |
//! | `layout.rs` | The layout TOML that goes with a synthetic recording, CSV or MCAP. |
//! | `mcap.rs` | The ROS 2 MCAP log (profile `ros2`, zstd chunks, a summary with message indexes). |
//! | `recording.rs` | A synthetic recording: what the sensors put out, and the simulated truth behind it. |
//! | `rng.rs` | The seeded random numbers of the sensor models: PCG32 with independent streams. |
//! | `ros2.rs` | The ROS 2 message schemas the MCAP writer declares. |
//! | `sensors.rs` | The sensor models: accelerometers, proximity sensors, load cell, their places and the logger. |
//! | `synthesize.rs` | The synthesiser: the core simulator sampled on a fine grid, seen through the sensor models. |

use compactor_core::simulate::SimError;
use thiserror::Error;

use crate::IoError;

mod csv;
mod files;
mod layout;
mod mcap;
mod recording;
mod rng;
mod ros2;
mod sensors;
mod synthesize;

pub use self::csv::*;
pub use self::mcap::*;
pub use files::*;
pub use layout::*;
pub use recording::*;
pub use rng::*;
use ros2::*;
pub use sensors::*;
pub use synthesize::*;

/// What can go wrong in synthesising or writing a recording.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SynthError {
    /// A setting out of range.
    #[error("synth: `{what}` = {value}: expected {expected}")]
    Invalid {
        /// The setting.
        what: String,
        /// The value given.
        value: String,
        /// What was expected.
        expected: String,
    },
    /// The simulator gave up.
    #[error("synth: the simulation failed: {0}")]
    Sim(#[from] SimError),
    /// A file cannot be written.
    #[error("{path}: cannot write: {source}")]
    Io {
        /// The file.
        path: String,
        /// What the operating system said.
        #[source]
        source: IoError,
    },
    /// The MCAP writer failed.
    #[error("{path}: cannot write the MCAP log: {message}")]
    Mcap {
        /// The file.
        path: String,
        /// What the MCAP writer said.
        message: String,
    },
}

fn invalid(what: &str, value: impl std::fmt::Display, expected: &str) -> SynthError {
    SynthError::Invalid {
        what: what.to_string(),
        value: value.to_string(),
        expected: expected.to_string(),
    }
}

/// Name of the load-cell column and its unit in the CSV.
pub const CSV_LOAD_CELL: &str = "Kraftmessdose";
/// Name of the time column of the CSV.
pub const CSV_TIME: &str = "Zeit";
/// MCAP topic of the load cell.
pub const MCAP_LOAD_CELL: &str = "/compactor/load_cell";
/// MCAP topic of the proximity samples.
pub const MCAP_PROXIMITY: &str = "/compactor/exciter/proximity";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_point_formatting() {
        let f = |v, d| {
            let mut b = Vec::new();
            push_fixed(&mut b, v, d, b',');
            String::from_utf8(b).unwrap()
        };
        assert_eq!(f(0, 7), "0,0000000");
        assert_eq!(f(3125, 7), "0,0003125");
        assert_eq!(f(-49, 3), "-0,049");
        assert_eq!(f(15435, 3), "15,435");
        assert_eq!(f(24257, 4), "2,4257");
        assert_eq!(f(7, 0), "7");
        assert_eq!(decimals_for(0.049), (3, 49));
        assert_eq!(decimals_for(0.1), (1, 1));
        assert_eq!(decimals_for(2.0), (0, 2));
    }

    #[test]
    fn pcg_is_reproducible_and_streams_differ() {
        let a: Vec<u32> = (0..4)
            .map({
                let mut r = Pcg32::new(42, 1);
                move |_| r.next_u32()
            })
            .collect();
        let b: Vec<u32> = (0..4)
            .map({
                let mut r = Pcg32::new(42, 1);
                move |_| r.next_u32()
            })
            .collect();
        let c: Vec<u32> = (0..4)
            .map({
                let mut r = Pcg32::new(42, 2);
                move |_| r.next_u32()
            })
            .collect();
        assert_eq!(a, b);
        assert_ne!(a, c);
        let mut r = Pcg32::new(7, 0);
        let xs: Vec<f64> = (0..20_000).map(|_| r.normal()).collect();
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / xs.len() as f64;
        assert!(
            mean.abs() < 0.03 && (var - 1.0).abs() < 0.05,
            "{mean} {var}"
        );
    }

    #[test]
    fn oversampling_fits_both_rates() {
        assert_eq!(oversampling(3200.0, None).unwrap(), 4);
        assert_eq!(oversampling(3200.0, Some(3200.0)).unwrap(), 4);
        assert_eq!(oversampling(3200.0, Some(1000.0)).unwrap(), 5);
        let e = oversampling(3200.0, Some(997.0)).unwrap_err().to_string();
        assert!(e.contains("load_cell.rate_hz"), "{e}");
    }
}
