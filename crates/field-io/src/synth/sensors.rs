//! The sensor models: accelerometers, proximity sensors, load cell, their places and the logger.

use super::*;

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

    pub(super) fn validate(&self) -> Result<(), SynthError> {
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
