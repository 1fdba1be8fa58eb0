//! A synthetic recording: what the sensors put out, and the simulated truth behind it.

use compactor_core::model::PlateState;
use compactor_core::{ModelParams, TimeSeries};

use crate::layout::Part;

use super::*;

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
