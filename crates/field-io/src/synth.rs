//! Synthetic field recordings: the core simulator seen through a model of the WBB 530's sensors,
//! written as a DAQ CSV export or a ROS 2 MCAP log together with the matching layout file (issue 4,
//! `compactor synth`). For tests, demos and the readers' fuzz seeds.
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
//! **Motion of each sensor.** The model is vertical only (MODEL.md, `z` down). With `G` the
//! model's gravity (9.81 m/s²) the upward specific forces are `f1 = G − z1''` (plate) and
//! `f2 = G − z2''` (frame). Choices and approximations:
//!
//! - Plate sensor k (at `x_k`, `y_k` from the exciter axis) reads vertically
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
//! - Load cell: with [`LoadMode::Mass`] (the paper's interpretation, `m_a` is mass on the frame)
//!   the hold-down pushes the frame with `m_a (G − z2'')`: the force that accelerates `m_a`
//!   together with the frame, so it swings with the frame's motion and can go into tension. With
//!   [`LoadMode::Force`] it is the constant `m_a G`. Either way the reader's
//!   `F_b = (m_b + m_e) f1 + m_f f2 + F_lc − F_ex` is then eq. (5) of MODEL.md exactly. Without a
//!   load cell ([`SensorModel::load_cell`] `None`) the layout gives `m_a` instead.
//!
//! Not modelled: exciter speed changes (the core model has one frequency), the hydraulic
//! regulator's ripple, missing or doubled pulses (see `tests/synthetic.rs` for those), a plate that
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
//! let rec = synthesize(&s.params, 0.05, &model).unwrap();
//! assert_eq!(rec.time_s.len(), 160); // 0.05 s at 3200 Hz
//! let mut csv = Vec::new();
//! field_io::synth::write_csv_to(&rec, &mut csv).unwrap();
//! assert!(csv.starts_with(b"Zeit;BP_VL_X;BP_VL_Y;BP_VL_Z;"));
//! ```

use std::collections::BTreeMap;
use std::f64::consts::{PI, TAU};
use std::fmt::Write as _;
use std::io::{BufWriter, Cursor, Seek, Write};
use std::path::{Path, PathBuf};

use compactor_core::model::PlateState;
use compactor_core::ode::Tolerances;
use compactor_core::simulate::{GridSampler, SimError, Simulation};
use compactor_core::{LoadMode, ModelParams, Scenario, TimeSeries, GRAVITY_M_S2};
use thiserror::Error;

use crate::atomic::AtomicWriteError;
use crate::cdr::{encode_float64, Imu};
use crate::layout::Part;
use crate::signal::{Biquad, Pass};
use crate::units::STANDARD_GRAVITY_M_S2;
use crate::IoError;

// ------------------------------------------------------------------------------------ errors

/// What can go wrong in synthesising or writing a recording.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SynthError {
    /// A setting out of range.
    #[error("synth: `{what}` = {value}: expected {expected}")]
    Invalid {
        what: String,
        value: String,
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
    Mcap { path: String, message: String },
}

fn invalid(what: &str, value: impl std::fmt::Display, expected: &str) -> SynthError {
    SynthError::Invalid {
        what: what.to_string(),
        value: value.to_string(),
        expected: expected.to_string(),
    }
}

// ------------------------------------------------------------------------------------ RNG

/// PCG32 (XSH-RR, O'Neill 2014): a small, fast, seedable generator with independent streams.
#[derive(Debug, Clone)]
pub struct Pcg32 {
    state: u64,
    inc: u64,
    spare: Option<f64>,
}

impl Pcg32 {
    /// The generator for `seed` on stream `stream` (streams are independent sequences).
    pub fn new(seed: u64, stream: u64) -> Self {
        let mut r = Self {
            state: 0,
            inc: (stream << 1) | 1,
            spare: None,
        };
        r.next_u32();
        r.state = r.state.wrapping_add(seed);
        r.next_u32();
        r
    }

    /// The next 32 random bits.
    pub fn next_u32(&mut self) -> u32 {
        let old = self.state;
        self.state = old
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(self.inc);
        let xorshifted = (((old >> 18) ^ old) >> 27) as u32;
        xorshifted.rotate_right((old >> 59) as u32)
    }

    /// Uniform in (0, 1), 53 bits.
    pub fn uniform(&mut self) -> f64 {
        let hi = (self.next_u32() as u64) << 21;
        let lo = (self.next_u32() >> 11) as u64;
        ((hi | lo) as f64 + 0.5) / (1u64 << 53) as f64
    }

    /// Uniform in `[lo, hi)`.
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// Uniform in `[-max, max)`.
    pub fn symmetric(&mut self, max: f64) -> f64 {
        self.range(-max, max)
    }

    /// Standard normal (Box–Muller, both values used).
    pub fn normal(&mut self) -> f64 {
        if let Some(v) = self.spare.take() {
            return v;
        }
        let (u, v) = (self.uniform(), self.uniform());
        let r = (-2.0 * u.ln()).sqrt();
        self.spare = Some(r * (TAU * v).sin());
        r * (TAU * v).cos()
    }
}

// ------------------------------------------------------------------------------------ model

/// Where a sensor sits and what it is called in the files.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorPlacement {
    /// Its name: the layout's accelerometer name and the CSV column prefix (`BP_VL` → `BP_VL_Z`).
    pub name: String,
    /// Forward of the exciter axis, m.
    pub x_m: f64,
    /// Left of the centre line, m.
    pub y_m: f64,
    /// MCAP topic of its `sensor_msgs/msg/Imu`.
    pub topic: String,
    /// `header.frame_id` of its messages.
    pub frame_id: String,
}

impl SensorPlacement {
    fn new(name: &str, x_m: f64, y_m: f64, topic: &str, frame_id: &str) -> Self {
        Self {
            name: name.to_string(),
            x_m,
            y_m,
            topic: topic.to_string(),
            frame_id: frame_id.to_string(),
        }
    }
}

/// A 3-axis MEMS accelerometer (defaults: the ADXL375 modules of the field samples).
#[derive(Debug, Clone, PartialEq)]
pub struct AccelModel {
    /// One LSB, g. Default 0.049.
    pub lsb_g: f64,
    /// Output word, bits (two's complement: full scale ±2^(bits−1) LSB). Default 13 (±200.7 g).
    pub bits: u32,
    /// White noise per axis, g RMS at the output rate. Default 0.15.
    pub noise_g_rms: f64,
    /// Zero-g offset per axis, drawn uniformly within ±this, g. Default 0.030.
    pub offset_max_g: f64,
    /// Sensitivity error per axis, drawn uniformly within ±this (fraction). Default 0.01.
    pub sensitivity_max: f64,
    /// Cross-axis coupling, each off-diagonal term drawn within ±this (fraction). Default 0.005.
    pub cross_axis_max: f64,
    /// Corner of a causal 2nd-order Butterworth low-pass before sampling (the module's digital
    /// filter), Hz; `None` (default) samples the motion directly. The reader does not correct the
    /// delay of such a filter (0.17 ms at 1.3 kHz, 3° at 51 Hz): on frame 1 with `m_a` = 250 kg,
    /// `Some(1300.0)` makes the ring calibration absorb 3.2° of it, and the round trip's `F_b`
    /// error grows from 0.6 % to 2.6 % of the peak and its angle error from 0.2° to 3.3°.
    pub bandwidth_hz: Option<f64>,
}

impl Default for AccelModel {
    fn default() -> Self {
        Self {
            lsb_g: 0.049,
            bits: 13,
            noise_g_rms: 0.15,
            offset_max_g: 0.030,
            sensitivity_max: 0.01,
            cross_axis_max: 0.005,
            bandwidth_hz: None,
        }
    }
}

impl AccelModel {
    /// Largest count, `2^(bits−1) − 1`.
    pub fn max_count(&self) -> i32 {
        (1i32 << (self.bits - 1)) - 1
    }
}

/// The four inductive proximity sensors on the exciter housing.
#[derive(Debug, Clone, PartialEq)]
pub struct ProximityModel {
    /// The ring's angular offset, deg: sensor k's pulse is centred where the unbalance is at
    /// `90° (k − 1) + ring_offset_deg`. Default 12 (the README expects up to ±25).
    pub ring_offset_deg: f64,
    /// Output while the unbalance is away, V, drawn per sensor in this range. Default 0.4..0.7.
    pub baseline_v: (f64, f64),
    /// Output with the unbalance in front of the sensor, V, drawn per sensor. Default 21..23.
    pub peak_v: (f64, f64),
    /// Full width of the pulse at its base, deg of shaft rotation. Default 30.
    pub width_deg: f64,
    /// Per-sensor width variation, drawn within ±this, deg. Default 2.
    pub width_spread_deg: f64,
    /// White noise, V RMS. Default 0.03.
    pub noise_v_rms: f64,
    /// Supply: the output is clipped to 0..supply_v. Default 24.
    pub supply_v: f64,
    /// Resolution of the logged value, V. Default 0.001.
    pub resolution_v: f64,
}

impl Default for ProximityModel {
    fn default() -> Self {
        Self {
            ring_offset_deg: 12.0,
            baseline_v: (0.4, 0.7),
            peak_v: (21.0, 23.0),
            width_deg: 30.0,
            width_spread_deg: 2.0,
            noise_v_rms: 0.03,
            supply_v: 24.0,
            resolution_v: 0.001,
        }
    }
}

/// The load cell between the hold-down cylinder and the frame.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadCellModel {
    /// Its own sample rate, Hz; `None` is [`SensorModel::sample_rate_hz`] (a DAQ logs every
    /// channel at one rate). The ROS node logs at 1000 Hz.
    pub rate_hz: Option<f64>,
    /// Amplifier bandwidth: corner of a causal 2nd-order Butterworth, Hz. Default 1000 (DAQ);
    /// 300 on the ROS node.
    pub bandwidth_hz: f64,
    /// White noise, N RMS. Default 12.
    pub noise_n_rms: f64,
    /// Zero (tare) offset, N. Default 30.
    pub tare_n: f64,
    /// Resolution of the logged value, N. Default 0.1.
    pub resolution_n: f64,
}

impl Default for LoadCellModel {
    fn default() -> Self {
        Self {
            rate_hz: None,
            bandwidth_hz: 1000.0,
            noise_n_rms: 12.0,
            tare_n: 30.0,
            resolution_n: 0.1,
        }
    }
}

/// Everything between the simulated machine and the file: sensors, their places, the logger.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorModel {
    /// Accelerometer and proximity sample rate, Hz. Default 3200.
    pub sample_rate_hz: f64,
    /// Simulated time before the recording starts (the start-up transient from rest is not
    /// recorded: the logger starts with the machine running), s. Default 1.0.
    pub settle_s: f64,
    /// Seed of every random draw. Default 530.
    pub seed: u64,
    /// Unix time of the first sample (MCAP stamps), ns. Default 2026-07-08 09:14:27.5 UTC.
    pub start_unix_ns: i64,
    /// The accelerometers' characteristics (all five alike; each draws its own errors).
    pub accel: AccelModel,
    /// The plate accelerometers. Default: BP_VL, BP_VR, BP_HL, BP_HR at the README's positions.
    pub plate_sensors: Vec<SensorPlacement>,
    /// The frame accelerometer. Default: Rahmen at x = −0.05 m.
    pub frame_sensor: SensorPlacement,
    /// Pitch acceleration (front up) per m/s² of the plate's dynamic upward acceleration, 1/m.
    /// Default 0.3.
    pub pitch_per_m: f64,
    /// Roll acceleration (left up) likewise, 1/m. Default 0.05.
    pub roll_per_m: f64,
    /// The proximity sensors.
    pub proximity: ProximityModel,
    /// The load cell; `None` for a recording without one (the layout then gives `m_a`).
    pub load_cell: Option<LoadCellModel>,
    /// MCAP: an IMU message's `log_time` is its `header.stamp` plus a delay drawn uniformly in this
    /// range, ns. Default 300 000..1 100 000 (0.3 to 1.1 ms).
    pub imu_log_delay_ns: (u64, u64),
    /// True writes the true ring offset into the layout (`offset_deg`); false (default) writes
    /// `"auto"`, and the reader calibrates it from the flight phases as on site. Set it for a
    /// recording in continuous contact, where the offset cannot be calibrated.
    pub offset_in_layout: bool,
}

impl Default for SensorModel {
    fn default() -> Self {
        Self::daq()
    }
}

impl SensorModel {
    /// The DAQ of `lane2_pass1.csv`: every channel at 3200 Hz, load cell bandwidth 1 kHz.
    pub fn daq() -> Self {
        let p = |name: &str, x, y, topic: &str, frame: &str| {
            SensorPlacement::new(name, x, y, topic, frame)
        };
        Self {
            sample_rate_hz: 3200.0,
            settle_s: 1.0,
            seed: 530,
            start_unix_ns: 1_783_502_067_500_000_000,
            accel: AccelModel::default(),
            plate_sensors: vec![
                p(
                    "BP_VL",
                    0.300,
                    0.230,
                    "/compactor/plate/front_left/imu",
                    "plate_front_left_imu",
                ),
                p(
                    "BP_VR",
                    0.300,
                    -0.215,
                    "/compactor/plate/front_right/imu",
                    "plate_front_right_imu",
                ),
                p(
                    "BP_HL",
                    -0.270,
                    0.230,
                    "/compactor/plate/rear_left/imu",
                    "plate_rear_left_imu",
                ),
                p(
                    "BP_HR",
                    -0.270,
                    -0.215,
                    "/compactor/plate/rear_right/imu",
                    "plate_rear_right_imu",
                ),
            ],
            frame_sensor: p("Rahmen", -0.050, 0.0, "/compactor/frame/imu", "frame_imu"),
            pitch_per_m: 0.3,
            roll_per_m: 0.05,
            proximity: ProximityModel::default(),
            load_cell: Some(LoadCellModel::default()),
            imu_log_delay_ns: (300_000, 1_100_000),
            offset_in_layout: false,
        }
    }

    /// The ROS 2 logger of `lane2_pass2.mcap`: load cell at 1000 Hz with a 300 Hz amplifier.
    pub fn ros2_logger() -> Self {
        Self {
            load_cell: Some(LoadCellModel {
                rate_hz: Some(1000.0),
                bandwidth_hz: 300.0,
                ..LoadCellModel::default()
            }),
            ..Self::daq()
        }
    }

    /// The same sensors without noise, offsets, sensitivity and cross-axis errors, tare or log
    /// delay (quantisation, clipping, filters and pulse shapes stay): for checking the chain.
    pub fn without_errors(mut self) -> Self {
        let a = &mut self.accel;
        a.noise_g_rms = 0.0;
        a.offset_max_g = 0.0;
        a.sensitivity_max = 0.0;
        a.cross_axis_max = 0.0;
        self.proximity.noise_v_rms = 0.0;
        if let Some(lc) = &mut self.load_cell {
            lc.noise_n_rms = 0.0;
            lc.tare_n = 0.0;
        }
        self.imu_log_delay_ns = (0, 0);
        self
    }

    fn validate(&self) -> Result<(), SynthError> {
        let pos = |what: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(invalid(what, v, "a finite value > 0"))
            }
        };
        let nonneg = |what: &str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(invalid(what, v, "a finite value >= 0"))
            }
        };
        pos("sample_rate_hz", self.sample_rate_hz)?;
        nonneg("settle_s", self.settle_s)?;
        let a = &self.accel;
        pos("accel.lsb_g", a.lsb_g)?;
        if !(2..=16).contains(&a.bits) {
            return Err(invalid("accel.bits", a.bits, "2 to 16 bits"));
        }
        nonneg("accel.noise_g_rms", a.noise_g_rms)?;
        nonneg("accel.offset_max_g", a.offset_max_g)?;
        nonneg("accel.sensitivity_max", a.sensitivity_max)?;
        nonneg("accel.cross_axis_max", a.cross_axis_max)?;
        if let Some(b) = a.bandwidth_hz {
            pos("accel.bandwidth_hz", b)?;
        }
        if self.plate_sensors.len() < 3 {
            return Err(invalid(
                "plate_sensors",
                self.plate_sensors.len(),
                "at least 3 plate sensors",
            ));
        }
        let p = &self.proximity;
        if !p.ring_offset_deg.is_finite() {
            return Err(invalid(
                "proximity.ring_offset_deg",
                p.ring_offset_deg,
                "a finite angle",
            ));
        }
        pos("proximity.width_deg", p.width_deg)?;
        if p.width_deg + p.width_spread_deg.abs() >= 180.0 {
            return Err(invalid(
                "proximity.width_deg",
                p.width_deg,
                "a pulse narrower than 180 deg",
            ));
        }
        nonneg("proximity.noise_v_rms", p.noise_v_rms)?;
        pos("proximity.supply_v", p.supply_v)?;
        pos("proximity.resolution_v", p.resolution_v)?;
        if let Some(lc) = &self.load_cell {
            if let Some(r) = lc.rate_hz {
                pos("load_cell.rate_hz", r)?;
            }
            pos("load_cell.bandwidth_hz", lc.bandwidth_hz)?;
            nonneg("load_cell.noise_n_rms", lc.noise_n_rms)?;
            pos("load_cell.resolution_n", lc.resolution_n)?;
        }
        if self.imu_log_delay_ns.0 > self.imu_log_delay_ns.1 {
            return Err(invalid(
                "imu_log_delay_ns",
                format!("{:?}", self.imu_log_delay_ns),
                "a range (min, max) with min <= max",
            ));
        }
        Ok(())
    }

    /// The proximity sensors' names and nominal angles: `Ini_1` at 0° … `Ini_4` at 270°.
    pub fn proximity_sensors() -> [(&'static str, f64); 4] {
        [
            ("Ini_1", 0.0),
            ("Ini_2", 90.0),
            ("Ini_3", 180.0),
            ("Ini_4", 270.0),
        ]
    }
}

// ------------------------------------------------------------------------------------ recording

/// One accelerometer's output: raw counts per axis, as the module delivers them.
#[derive(Debug, Clone, PartialEq)]
pub struct AccelChannel {
    /// Where it sits and what it is called.
    pub placement: SensorPlacement,
    /// Plate or frame.
    pub part: Part,
    /// Counts of X (forward), Y (left), Z (up), one per sample.
    pub counts: [Vec<i16>; 3],
    /// One count, g.
    pub lsb_g: f64,
    /// The zero-g offsets drawn, g (X, Y, Z).
    pub offset_g: [f64; 3],
    /// The sensitivity errors drawn (X, Y, Z; 0.01 is +1 %).
    pub sensitivity: [f64; 3],
}

impl AccelChannel {
    /// Axis `axis` (0 = X, 1 = Y, 2 = Z) of sample `i`, g.
    pub fn g(&self, axis: usize, i: usize) -> f64 {
        self.counts[axis][i] as f64 * self.lsb_g
    }
}

/// One proximity sensor's output.
#[derive(Debug, Clone, PartialEq)]
pub struct ProximityChannel {
    /// `Ini_1` … `Ini_4`.
    pub name: String,
    /// Nominal angle, deg (the ring offset is not in it).
    pub angle_deg: f64,
    /// Output, V, one per sample.
    pub volts: Vec<f64>,
}

/// The load cell's output, on its own time axis.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadCellChannel {
    /// Sample rate, Hz.
    pub rate_hz: f64,
    /// Sample times, s from the recording start.
    pub time_s: Vec<f64>,
    /// Force, N, compression positive (tare and noise included).
    pub force_n: Vec<f64>,
}

/// A synthetic recording: what the sensors put out, and the simulated truth behind it.
#[derive(Debug, Clone, PartialEq)]
pub struct SynthRecording {
    /// One line on what was simulated.
    pub description: String,
    /// The model parameters simulated.
    pub params: ModelParams,
    /// The sensor model used.
    pub model: SensorModel,
    /// Sample times of the accelerometers and proximity sensors, s from the recording start.
    pub time_s: Vec<f64>,
    /// The five accelerometers: the plate's in [`SensorModel::plate_sensors`] order, then the
    /// frame's.
    pub accelerometers: Vec<AccelChannel>,
    /// Ini_1 … Ini_4.
    pub proximity: Vec<ProximityChannel>,
    /// The load cell, if modelled.
    pub load_cell: Option<LoadCellChannel>,
    /// The simulated state at each of [`Self::time_s`] (its `t_s` is simulation time:
    /// `time_s + t0_sim_s`).
    pub truth: Vec<PlateState>,
    /// Simulation time of the first sample, s.
    pub t0_sim_s: f64,
    /// Accelerometer samples that hit full scale (clipped).
    pub clipped_samples: usize,
}

impl SynthRecording {
    /// Sample rate of the accelerometers and proximity sensors, Hz.
    pub fn sample_rate_hz(&self) -> f64 {
        self.model.sample_rate_hz
    }

    /// The truth on [`Self::time_s`]: `F_b`, `F_ex`, `F_ex_x` (N), `angle` (ψ, rad in [0, 2π)),
    /// `freq` (Hz), `z1_acc`, `z2_acc` (m/s², down), `F_lc` (N, the hold-down force before the
    /// load cell's errors), `phase` (0 = loading, 1 = unloading, 2 = flight).
    pub fn truth_series(&self) -> TimeSeries {
        let mut s = TimeSeries::new(self.time_s.clone()).expect("times increase");
        let f = self.params.exciter.freq_hz;
        let a = self.params.exciter_amplitude_n();
        type Column<'a> = (&'a str, &'a str, Box<dyn Fn(&PlateState) -> f64 + 'a>);
        let cols: Vec<Column> = vec![
            ("F_b", "N", Box::new(|r| r.soil_force_n)),
            ("F_ex", "N", Box::new(|r| r.exciter_force_n)),
            (
                "F_ex_x",
                "N",
                Box::new(move |r| a * r.exciter_angle_rad.cos()),
            ),
            ("angle", "rad", Box::new(|r| r.exciter_angle_rad)),
            ("freq", "Hz", Box::new(move |_| f)),
            ("z1_acc", "m/s^2", Box::new(|r| r.a1_m_s2)),
            ("z2_acc", "m/s^2", Box::new(|r| r.a2_m_s2)),
            ("F_lc", "N", Box::new(|r| self.hold_down_n(r))),
            (
                "phase",
                "-",
                Box::new(|r| match r.phase {
                    compactor_core::model::Phase::Loading => 0.0,
                    compactor_core::model::Phase::Unloading => 1.0,
                    compactor_core::model::Phase::Flight => 2.0,
                }),
            ),
        ];
        for (name, unit, f) in cols {
            s.add_channel(name, unit, self.truth.iter().map(f).collect())
                .expect("lengths match");
        }
        s
    }

    /// The hold-down's force on the frame in state `r`, N (see the module docs).
    fn hold_down_n(&self, r: &PlateState) -> f64 {
        hold_down_n(&self.params, r.a2_m_s2)
    }
}

fn hold_down_n(p: &ModelParams, a2_down: f64) -> f64 {
    match p.load.mode {
        LoadMode::Mass => p.load.added_mass_kg * (GRAVITY_M_S2 - a2_down),
        LoadMode::Force => p.load.added_mass_kg * GRAVITY_M_S2,
    }
}

/// The smallest oversampling `m >= 4` of `rate` that the load cell's rate divides.
fn oversampling(rate: f64, lc_rate: Option<f64>) -> Result<u64, SynthError> {
    for m in 4..=64u64 {
        let internal = rate * m as f64;
        match lc_rate {
            None => return Ok(m),
            Some(l) => {
                let q = internal / l;
                if q >= 1.0 && (q - q.round()).abs() < 1e-9 {
                    return Ok(m);
                }
            }
        }
    }
    Err(invalid(
        "load_cell.rate_hz",
        lc_rate.unwrap_or(f64::NAN),
        "a rate that divides a multiple (4 to 64) of the sample rate, such as 1000 Hz for 3200 Hz",
    ))
}

fn butterworth_causal(x: &mut [f64], corner_hz: f64, rate_hz: f64) {
    if let Some(s) = Biquad::butterworth(Pass::Low, corner_hz, rate_hz) {
        s.run(x);
    }
}

fn quantise(v: f64, step: f64) -> f64 {
    (v / step).round() * step
}

/// The shortest distance from `a` to `b` on the circle, deg, in [−180, 180).
fn wrap180(d: f64) -> f64 {
    (d + 180.0).rem_euclid(360.0) - 180.0
}

/// Simulates `params` for [`SensorModel::settle_s`] + `seconds` and records `seconds` of it
/// through `model` (see the module docs).
pub fn synthesize(
    params: &ModelParams,
    seconds: f64,
    model: &SensorModel,
) -> Result<SynthRecording, SynthError> {
    model.validate()?;
    let rate = model.sample_rate_hz;
    if !(seconds.is_finite() && seconds * rate >= 2.0) {
        return Err(invalid(
            "seconds",
            seconds,
            "a duration of at least two samples",
        ));
    }
    let lc_rate = model.load_cell.as_ref().map(|l| l.rate_hz.unwrap_or(rate));
    let m = oversampling(rate, lc_rate)?;
    let r_int = rate * m as f64;
    let n = (seconds * rate).round() as usize;
    let k0 = (model.settle_s * rate).round() as u64;
    let first = k0 * m; // internal index of the recording's first sample
    let pre = ((0.05 * r_int).ceil() as u64).min(first); // filter pre-roll
    let i0 = first - pre;
    let last = first + (n as u64 - 1) * m;

    let mut sim = Simulation::new(params, Tolerances::default())?;
    let mut grid = GridSampler::new(r_int, i0, last);
    sim.run_until(grid.end_s(), &mut grid)?;
    let rows = grid.into_rows();
    if rows.len() as u64 != last - i0 + 1 {
        return Err(invalid(
            "seconds",
            seconds,
            "a run the simulator samples completely (internal error: samples missing)",
        ));
    }
    let at = |j: usize| (first - i0) as usize + j * m as usize; // row of recording sample j

    // True specific forces at the internal rate.
    let mach = &params.machine;
    let m_lower = mach.lower_mass_kg();
    let amp = params.exciter_amplitude_n();
    let f1: Vec<f64> = rows.iter().map(|r| GRAVITY_M_S2 - r.a1_m_s2).collect();
    let f2: Vec<f64> = rows.iter().map(|r| GRAVITY_M_S2 - r.a2_m_s2).collect();
    let ax: Vec<f64> = rows
        .iter()
        .map(|r| amp * r.exciter_angle_rad.cos() / m_lower)
        .collect();
    let zeros = vec![0.0; rows.len()];

    // Accelerometers.
    let a = &model.accel;
    let max_count = a.max_count();
    let mut clipped = 0usize;
    let mut accelerometers = Vec::new();
    let sensors: Vec<(&SensorPlacement, Part)> = model
        .plate_sensors
        .iter()
        .map(|p| (p, Part::Plate))
        .chain(std::iter::once((&model.frame_sensor, Part::Frame)))
        .collect();
    for (si, (place, part)) in sensors.iter().enumerate() {
        let mut rng = Pcg32::new(model.seed, 100 + si as u64);
        let mut truth: [Vec<f64>; 3] = match part {
            Part::Plate => {
                let tilt = model.pitch_per_m * place.x_m + model.roll_per_m * place.y_m;
                let z = f1.iter().map(|&f| f + (f - GRAVITY_M_S2) * tilt).collect();
                [ax.clone(), zeros.clone(), z]
            }
            Part::Frame => [zeros.clone(), zeros.clone(), f2.clone()],
        };
        if let Some(b) = a.bandwidth_hz {
            for axis in truth.iter_mut() {
                butterworth_causal(axis, b, r_int);
            }
        }
        let offset_g = [0; 3].map(|_| rng.symmetric(a.offset_max_g));
        let sensitivity = [0; 3].map(|_| rng.symmetric(a.sensitivity_max));
        let mut mix = [[0.0; 3]; 3];
        for (i, row) in mix.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = if i == j {
                    1.0 + sensitivity[i]
                } else {
                    rng.symmetric(a.cross_axis_max)
                };
            }
        }
        let mut counts: [Vec<i16>; 3] = [
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
        ];
        for j in 0..n {
            let k = at(j);
            let v = [truth[0][k], truth[1][k], truth[2][k]];
            for axis in 0..3 {
                let s = (0..3).map(|b| mix[axis][b] * v[b]).sum::<f64>() / STANDARD_GRAVITY_M_S2;
                let g = s + offset_g[axis] + a.noise_g_rms * rng.normal();
                let c = (g / a.lsb_g).round();
                let cl = c.clamp(-(max_count as f64) - 1.0, max_count as f64);
                if cl != c {
                    clipped += 1;
                }
                counts[axis].push(cl as i16);
            }
        }
        accelerometers.push(AccelChannel {
            placement: (*place).clone(),
            part: *part,
            counts,
            lsb_g: a.lsb_g,
            offset_g,
            sensitivity,
        });
    }

    // Proximity sensors.
    let p = &model.proximity;
    let mut proximity = Vec::new();
    for (k, (name, angle)) in SensorModel::proximity_sensors().iter().enumerate() {
        let mut rng = Pcg32::new(model.seed, 200 + k as u64);
        let base = rng.range(p.baseline_v.0, p.baseline_v.1);
        let peak = rng.range(p.peak_v.0, p.peak_v.1);
        let width = p.width_deg + rng.symmetric(p.width_spread_deg);
        let centre = angle + p.ring_offset_deg;
        let volts = (0..n)
            .map(|j| {
                let psi = rows[at(j)].exciter_angle_rad.to_degrees();
                let d = wrap180(psi - centre);
                let bump = if d.abs() < 0.5 * width {
                    (PI * d / width).cos().powi(2)
                } else {
                    0.0
                };
                let v = base + (peak - base) * bump + p.noise_v_rms * rng.normal();
                quantise(v.clamp(0.0, p.supply_v), p.resolution_v)
            })
            .collect();
        proximity.push(ProximityChannel {
            name: name.to_string(),
            angle_deg: *angle,
            volts,
        });
    }

    // Load cell.
    let load_cell = match (&model.load_cell, lc_rate) {
        (Some(lc), Some(lc_rate)) => {
            let mut rng = Pcg32::new(model.seed, 300);
            let mut force: Vec<f64> = rows
                .iter()
                .map(|r| hold_down_n(params, r.a2_m_s2))
                .collect();
            butterworth_causal(&mut force, lc.bandwidth_hz, r_int);
            let q = (r_int / lc_rate).round() as u64;
            let mut time_s = Vec::new();
            let mut force_n = Vec::new();
            let mut l = 0u64;
            while first + l * q <= last {
                let v = force[(pre + l * q) as usize] + lc.tare_n + lc.noise_n_rms * rng.normal();
                time_s.push(l as f64 / lc_rate);
                force_n.push(quantise(v, lc.resolution_n));
                l += 1;
            }
            Some(LoadCellChannel {
                rate_hz: lc_rate,
                time_s,
                force_n,
            })
        }
        _ => None,
    };

    let truth: Vec<PlateState> = (0..n).map(|j| rows[at(j)]).collect();
    let t0_sim_s = truth[0].t_s;
    let load = &params.load;
    Ok(SynthRecording {
        description: format!(
            "synthetic: {:.1} Hz, m_a {:.0} kg ({}), {:.2} s after {:.2} s settling, seed {}",
            params.exciter.freq_hz,
            load.added_mass_kg,
            match load.mode {
                LoadMode::Mass => "mass",
                LoadMode::Force => "force",
            },
            n as f64 / rate,
            t0_sim_s,
            model.seed
        ),
        params: *params,
        model: model.clone(),
        time_s: (0..n).map(|j| j as f64 / rate).collect(),
        accelerometers,
        proximity,
        load_cell,
        truth,
        t0_sim_s,
        clipped_samples: clipped,
    })
}

/// [`synthesize`] for a scenario; the description names it.
pub fn synthesize_scenario(
    scenario: &Scenario,
    seconds: f64,
    model: &SensorModel,
) -> Result<SynthRecording, SynthError> {
    let mut rec = synthesize(&scenario.params, seconds, model)?;
    rec.description = format!("{} ({})", rec.description, scenario.name);
    Ok(rec)
}

// ------------------------------------------------------------------------------------ writers

/// What a writer wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Written {
    /// The recording.
    pub recording: PathBuf,
    /// Its layout file.
    pub layout: PathBuf,
    /// Size of the recording, bytes.
    pub bytes: u64,
}

/// Name of the load-cell column and its unit in the CSV.
pub const CSV_LOAD_CELL: &str = "Kraftmessdose";
/// Name of the time column of the CSV.
pub const CSV_TIME: &str = "Zeit";
/// MCAP topic of the load cell.
pub const MCAP_LOAD_CELL: &str = "/compactor/load_cell";
/// MCAP topic of the proximity samples.
pub const MCAP_PROXIMITY: &str = "/compactor/exciter/proximity";

/// Appends `v / 10^decimals` with a decimal separator `sep`.
fn push_fixed(buf: &mut Vec<u8>, v: i64, decimals: u32, sep: u8) {
    if v < 0 {
        buf.push(b'-');
    }
    let a = v.unsigned_abs();
    let p = 10u64.pow(decimals);
    push_u64(buf, a / p);
    if decimals > 0 {
        buf.push(sep);
        let mut frac = a % p;
        let start = buf.len();
        for _ in 0..decimals {
            buf.push(b'0' + (frac % 10) as u8);
            frac /= 10;
        }
        buf[start..].reverse();
    }
}

fn push_u64(buf: &mut Vec<u8>, mut v: u64) {
    let start = buf.len();
    loop {
        buf.push(b'0' + (v % 10) as u8);
        v /= 10;
        if v == 0 {
            break;
        }
    }
    buf[start..].reverse();
}

/// Decimals that show `step` exactly (at most 9), and `step` in those units.
fn decimals_for(step: f64) -> (u32, i64) {
    for d in 0..=9u32 {
        let s = step * 10f64.powi(d as i32);
        if (s - s.round()).abs() < 1e-6 * s.max(1.0) && s.round() >= 1.0 {
            return (d, s.round() as i64);
        }
    }
    (9, (step * 1e9).round().max(1.0) as i64)
}

/// The DAQ CSV export of `rec` (see the module docs) into `out`.
///
/// Needs every channel at one rate: a load cell at its own rate ([`SensorModel::ros2_logger`])
/// is refused.
pub fn write_csv_to(rec: &SynthRecording, out: impl Write) -> Result<(), SynthError> {
    let io = |e: std::io::Error| SynthError::Io {
        path: "(csv)".to_string(),
        source: e.into(),
    };
    if let Some(lc) = &rec.load_cell {
        if lc.force_n.len() != rec.time_s.len() {
            return Err(invalid(
                "load_cell.rate_hz",
                lc.rate_hz,
                "the sample rate of the other channels (a DAQ export has one row per sample for all channels; use SensorModel::daq())",
            ));
        }
    }
    let mut out = BufWriter::with_capacity(1 << 16, out);
    let mut head = String::from(CSV_TIME);
    let mut units = String::from("s");
    for a in &rec.accelerometers {
        for axis in ["X", "Y", "Z"] {
            let _ = write!(head, ";{}_{axis}", a.placement.name);
            units.push_str(";g");
        }
    }
    for p in &rec.proximity {
        let _ = write!(head, ";{}", p.name);
        units.push_str(";V");
    }
    if rec.load_cell.is_some() {
        let _ = write!(head, ";{CSV_LOAD_CELL}");
        units.push_str(";kN");
    }
    write!(out, "{head}\r\n{units}\r\n").map_err(io)?;
    let (acc_dec, acc_unit) = decimals_for(rec.model.accel.lsb_g);
    let sep = b',';
    let mut buf = Vec::with_capacity(256);
    for (j, &t) in rec.time_s.iter().enumerate() {
        buf.clear();
        push_fixed(&mut buf, (t * 1e7).round() as i64, 7, sep);
        for a in &rec.accelerometers {
            for axis in 0..3 {
                buf.push(b';');
                push_fixed(&mut buf, a.counts[axis][j] as i64 * acc_unit, acc_dec, sep);
            }
        }
        for p in &rec.proximity {
            buf.push(b';');
            push_fixed(&mut buf, (p.volts[j] * 1e3).round() as i64, 3, sep);
        }
        if let Some(lc) = &rec.load_cell {
            buf.push(b';');
            // kN with 4 decimals = 0.1 N.
            push_fixed(&mut buf, (lc.force_n[j] * 10.0).round() as i64, 4, sep);
        }
        buf.extend_from_slice(b"\r\n");
        out.write_all(&buf).map_err(io)?;
    }
    out.flush().map_err(io)?;
    Ok(())
}

fn toml_str(s: &str) -> String {
    toml::Value::String(s.to_string()).to_string()
}

fn layout_head(rec: &SynthRecording, file: &str, source: &str) -> String {
    let m = &rec.params.machine;
    let mut t = String::new();
    let _ = writeln!(
        t,
        "# Layout of {file}, written by field-io's synth with the recording (a simulated WBB 530)."
    );
    let _ = writeln!(t, "description = {}", toml_str(&rec.description));
    let _ = writeln!(t, "source = \"{source}\"");
    t + &format!(
        "\n[machine]                          # the simulated machine\n\
             frame_mass_kg = {:?}\n\
             plate_mass_kg = {:?}\n\
             eccentric_mass_kg = {:?}\n\
             eccentricity_m = {:?}\n\
             buffer_stiffness_n_per_m = {:?}\n\
             buffer_damping_ns_per_m = {:?}\n\
             added_mass_kg = {:?}                # m_a: used only without a [load_cell]\n",
        m.frame_mass_kg,
        m.plate_mass_kg,
        m.eccentric_mass_kg,
        m.eccentricity_m,
        m.buffer_stiffness_n_per_m,
        m.buffer_damping_ns_per_m,
        rec.params.load.added_mass_kg,
    )
}

fn layout_proximity(
    rec: &SynthRecording,
    sensor: impl Fn(&ProximityChannel, usize) -> String,
) -> String {
    let mut t = String::new();
    let offset = if rec.model.offset_in_layout {
        format!("{:?}", rec.model.proximity.ring_offset_deg)
    } else {
        "\"auto\"".to_string()
    };
    let _ = write!(
        t,
        "\n# Ini_1 forward (0 deg), Ini_2 top, Ini_3 rear, Ini_4 bottom; the unbalance passes them in\n\
         # that order. The ring offset is {}.\n\
         [proximity]\nrotation = \"increasing\"\nthreshold_v = \"auto\"\noffset_deg = {offset}\nsensors = [\n",
        if rec.model.offset_in_layout {
            "the simulated one"
        } else {
            "calibrated from the flight phases, as on site"
        }
    );
    for (k, p) in rec.proximity.iter().enumerate() {
        let _ = writeln!(
            t,
            "  {{ name = {}, angle_deg = {:?}, {}, unit = \"V\" }},",
            toml_str(&p.name),
            p.angle_deg,
            sensor(p, k)
        );
    }
    t.push_str("]\n");
    t
}

/// The layout TOML of [`write_csv_to`]'s export; `file` names the recording in a comment.
pub fn csv_layout_toml(rec: &SynthRecording, file: &str) -> String {
    let mut t = layout_head(rec, file, "csv");
    t.push_str("\n[csv]\ndelimiter = \";\"\ndecimal = \",\"\nheader_row = 1\nunits_row = 2\n");
    let _ = writeln!(t, "time_column = \"{CSV_TIME}\"\ntime_unit = \"s\"");
    for a in &rec.accelerometers {
        let n = &a.placement.name;
        let _ = write!(
            t,
            "\n[[accelerometer]]\nname = {}\npart = \"{}\"\nx_m = {:?}\ny_m = {:?}\n\
             vertical = {{ column = {}, unit = \"g\" }}\n\
             longitudinal = {{ column = {}, unit = \"g\" }}\n",
            toml_str(n),
            part_name(a.part),
            a.placement.x_m,
            a.placement.y_m,
            toml_str(&format!("{n}_Z")),
            toml_str(&format!("{n}_X")),
        );
    }
    t.push_str(&layout_proximity(rec, |p, _| {
        format!("column = {}", toml_str(&p.name))
    }));
    if rec.load_cell.is_some() {
        let _ = write!(
            t,
            "\n# Load cell between hold-down and frame, compression positive.\n[load_cell]\ncolumn = \"{CSV_LOAD_CELL}\"\nunit = \"kN\"\n"
        );
    }
    t
}

/// The layout TOML of [`write_mcap_to`]'s log; `file` names the recording in a comment.
pub fn mcap_layout_toml(rec: &SynthRecording, file: &str) -> String {
    let mut t = layout_head(rec, file, "mcap");
    for a in &rec.accelerometers {
        let topic = toml_str(&a.placement.topic);
        let _ = write!(
            t,
            "\n[[accelerometer]]\nname = {}\npart = \"{}\"\nx_m = {:?}\ny_m = {:?}\n\
             vertical = {{ topic = {topic}, field = \"linear_acceleration.z\", unit = \"m/s^2\" }}\n\
             longitudinal = {{ topic = {topic}, field = \"linear_acceleration.x\", unit = \"m/s^2\" }}\n",
            toml_str(&a.placement.name),
            part_name(a.part),
            a.placement.x_m,
            a.placement.y_m,
        );
    }
    t.push_str(&layout_proximity(rec, |_, k| {
        format!("topic = \"{MCAP_PROXIMITY}\", field = \"volts[{k}]\", time = \"t\"")
    }));
    if rec.load_cell.is_some() {
        let _ = write!(
            t,
            "\n# Load cell (std_msgs/msg/Float64, newtons, stamped by log_time).\n[load_cell]\ntopic = \"{MCAP_LOAD_CELL}\"\nfield = \"data\"\nunit = \"N\"\n"
        );
    }
    t
}

fn part_name(p: Part) -> &'static str {
    match p {
        Part::Plate => "plate",
        Part::Frame => "frame",
    }
}

/// `sensor_msgs/msg/Imu` in the `ros2msg` schema encoding, with its dependencies.
const IMU_MSG: &str = "std_msgs/Header header
geometry_msgs/Quaternion orientation
float64[9] orientation_covariance
geometry_msgs/Vector3 angular_velocity
float64[9] angular_velocity_covariance
geometry_msgs/Vector3 linear_acceleration
float64[9] linear_acceleration_covariance
================================================================================
MSG: std_msgs/Header
builtin_interfaces/Time stamp
string frame_id
================================================================================
MSG: builtin_interfaces/Time
int32 sec
uint32 nanosec
================================================================================
MSG: geometry_msgs/Quaternion
float64 x 0
float64 y 0
float64 z 0
float64 w 1
================================================================================
MSG: geometry_msgs/Vector3
float64 x
float64 y
float64 z
";

const FLOAT64_MSG: &str = "float64 data\n";

const PROXIMITY_SCHEMA: &str = r#"{
  "$schema": "https://json-schema.org/draft/2020-12/schema",
  "title": "compactor_msgs/ProximitySample",
  "description": "One sample of the four inductive proximity sensors on the exciter housing.",
  "type": "object",
  "properties": {
    "t": {
      "type": "number",
      "description": "sample time in seconds (Unix time, same clock as the IMU header stamps)"
    },
    "volts": {
      "type": "array",
      "items": { "type": "number" },
      "minItems": 4,
      "maxItems": 4,
      "description": "analog outputs of Ini_1..Ini_4 in volts (0-24 V)"
    }
  },
  "required": ["t", "volts"]
}
"#;

/// One message to write, sorted by log time.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
struct Slot {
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

/// The layout path that goes with a recording: the same stem, `.toml`.
pub fn layout_path_for(recording: &Path) -> Result<PathBuf, SynthError> {
    let layout = recording.with_extension("toml");
    if layout == recording {
        return Err(invalid(
            "output",
            recording.display(),
            "a recording path not ending in .toml (the layout is written beside it as .toml)",
        ));
    }
    Ok(layout)
}

/// Writes `path` atomically (field-io's one writer, [`crate::atomic`]) through `fill`; returns
/// the file's size in bytes. Errors name `path`.
fn write_atomic(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> Result<(), SynthError>,
) -> Result<u64, SynthError> {
    let io = |source: std::io::Error| SynthError::Io {
        path: path.display().to_string(),
        source: source.into(),
    };
    crate::atomic::write_atomic(path, fill).map_err(|e| match e {
        AtomicWriteError::NotAFile { .. } => invalid("output", path.display(), "a file path"),
        AtomicWriteError::Create { source, .. } | AtomicWriteError::Io(source) => io(source),
        AtomicWriteError::Write(e) => rename_errors(path, e),
    })
}

fn rename_errors(path: &Path, e: SynthError) -> SynthError {
    match e {
        SynthError::Io { source, .. } => SynthError::Io {
            path: path.display().to_string(),
            source,
        },
        SynthError::Mcap { message, .. } => SynthError::Mcap {
            path: path.display().to_string(),
            message,
        },
        other => other,
    }
}

fn file_label(path: &Path) -> String {
    path.file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_default()
}

/// Writes the DAQ CSV export and its layout (`<stem>.toml`), each atomically.
pub fn write_csv(rec: &SynthRecording, path: impl AsRef<Path>) -> Result<Written, SynthError> {
    let path = path.as_ref();
    let layout = layout_path_for(path)?;
    let bytes = write_atomic(path, |w| write_csv_to(rec, w))?;
    let text = csv_layout_toml(rec, &file_label(path));
    write_atomic(&layout, |w| write_all(w, text.as_bytes()))?;
    Ok(Written {
        recording: path.to_path_buf(),
        layout,
        bytes,
    })
}

/// Writes the ROS 2 MCAP log and its layout (`<stem>.toml`), each atomically.
pub fn write_mcap(rec: &SynthRecording, path: impl AsRef<Path>) -> Result<Written, SynthError> {
    let path = path.as_ref();
    let layout = layout_path_for(path)?;
    // The MCAP writer seeks: build it in memory, then write it out.
    let bytes = write_mcap_to(rec, Cursor::new(Vec::new()))?.into_inner();
    let size = write_atomic(path, |w| write_all(w, &bytes))?;
    let text = mcap_layout_toml(rec, &file_label(path));
    write_atomic(&layout, |w| write_all(w, text.as_bytes()))?;
    Ok(Written {
        recording: path.to_path_buf(),
        layout,
        bytes: size,
    })
}

/// `bytes` into `w`; the error's path is set by [`write_atomic`].
fn write_all(w: &mut dyn Write, bytes: &[u8]) -> Result<(), SynthError> {
    w.write_all(bytes).map_err(|e| SynthError::Io {
        path: String::new(),
        source: e.into(),
    })
}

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
