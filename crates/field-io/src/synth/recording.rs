//! A synthetic recording: what the sensors put out, and the simulated truth behind it.

use compactor_core::model::rocking::{RockingGeometry, RockingState};
use compactor_core::model::{Phase, PlateState};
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

/// The simulated states behind a recording, one per sample, on the model that made it.
#[derive(Debug, Clone, PartialEq)]
pub enum Truth {
    /// The vertical model's.
    Vertical(Vec<PlateState>),
    /// The rocking model's, with its geometry.
    Rocking {
        /// The geometry simulated.
        geometry: RockingGeometry,
        /// The states.
        states: Vec<RockingState>,
    },
}

impl Truth {
    /// Samples.
    pub fn len(&self) -> usize {
        match self {
            Truth::Vertical(v) => v.len(),
            Truth::Rocking { states, .. } => states.len(),
        }
    }

    /// True without samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Simulation time of sample `j`, s.
    pub fn t_s(&self, j: usize) -> f64 {
        match self {
            Truth::Vertical(v) => v[j].t_s,
            Truth::Rocking { states, .. } => states[j].t_s,
        }
    }

    /// The plate's soil force at sample `j` (both edges on the rocking model), N.
    pub fn soil_force_n(&self, j: usize) -> f64 {
        match self {
            Truth::Vertical(v) => v[j].soil_force_n,
            Truth::Rocking { states, .. } => states[j].soil_force_n,
        }
    }

    /// The exciter force at sample `j`, N (upward).
    pub fn exciter_force_n(&self, j: usize) -> f64 {
        match self {
            Truth::Vertical(v) => v[j].exciter_force_n,
            Truth::Rocking { states, .. } => states[j].exciter_force_n,
        }
    }

    /// The exciter angle at sample `j`, rad in [0, 2π).
    pub fn exciter_angle_rad(&self, j: usize) -> f64 {
        match self {
            Truth::Vertical(v) => v[j].exciter_angle_rad,
            Truth::Rocking { states, .. } => states[j].exciter_angle_rad,
        }
    }

    /// The plate's pitch acceleration at sample `j` in the readers' convention (front up
    /// positive: MODEL.md's `-φ1''`), rad/s²; zero on the vertical model.
    pub fn pitch_acc_front_up_rad_s2(&self, j: usize) -> f64 {
        match self {
            Truth::Vertical(_) => 0.0,
            Truth::Rocking { states, .. } => -states[j].pitch_acc1_rad_s2,
        }
    }

    /// The plate's downward acceleration at the exciter axis, m/s² (what the readers' `z1_acc`
    /// reconstructs: `z1'' + x_e φ1''` on the rocking model), and the frame's at its mass centre.
    fn accelerations(&self, j: usize) -> (f64, f64) {
        match self {
            Truth::Vertical(v) => (v[j].a1_m_s2, v[j].a2_m_s2),
            Truth::Rocking { geometry, states } => {
                let r = &states[j];
                (
                    r.a1_m_s2 + geometry.exciter_ahead_m * r.pitch_acc1_rad_s2,
                    r.a2_m_s2,
                )
            }
        }
    }

    /// The soil phase of sample `j` as a number (0 loading, 1 unloading, 2 flight): the plate's,
    /// or per edge (front, rear) on the rocking model.
    fn phase_codes(&self, j: usize) -> [f64; 2] {
        let code = |p: Phase| match p {
            Phase::Loading => 0.0,
            Phase::Unloading => 1.0,
            Phase::Flight => 2.0,
        };
        match self {
            Truth::Vertical(v) => [code(v[j].phase); 2],
            Truth::Rocking { states, .. } => {
                [code(states[j].front.phase), code(states[j].rear.phase)]
            }
        }
    }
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
    pub truth: Truth,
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
    /// `freq` (Hz), `z1_acc` (m/s², down, at the exciter axis), `z2_acc` (m/s², down),
    /// `F_lc` (N, the hold-down force before the load cell's errors), `phase` (0 = loading,
    /// 1 = unloading, 2 = flight); on the rocking model also `pitch_acc` (rad/s², front up, as
    /// the readers' forces) and the phase per edge (`phase_front`, `phase_rear`) instead of
    /// `phase`.
    pub fn truth_series(&self) -> TimeSeries {
        let mut s = TimeSeries::new(self.time_s.clone()).expect("times increase");
        let f = self.params.exciter.freq_hz;
        let a = self.params.exciter_amplitude_n();
        let t = &self.truth;
        let rocking = matches!(t, Truth::Rocking { .. });
        type Column<'a> = (&'a str, &'a str, Box<dyn Fn(usize) -> f64 + 'a>);
        let mut cols: Vec<Column> = vec![
            ("F_b", "N", Box::new(|j| t.soil_force_n(j))),
            ("F_ex", "N", Box::new(|j| t.exciter_force_n(j))),
            (
                "F_ex_x",
                "N",
                Box::new(move |j| a * t.exciter_angle_rad(j).cos()),
            ),
            ("angle", "rad", Box::new(|j| t.exciter_angle_rad(j))),
            ("freq", "Hz", Box::new(move |_| f)),
            ("z1_acc", "m/s^2", Box::new(|j| t.accelerations(j).0)),
            ("z2_acc", "m/s^2", Box::new(|j| t.accelerations(j).1)),
            (
                "F_lc",
                "N",
                Box::new(|j| hold_down_n(&self.params, t.accelerations(j).1)),
            ),
        ];
        if rocking {
            cols.push((
                "pitch_acc",
                "rad/s^2",
                Box::new(|j| t.pitch_acc_front_up_rad_s2(j)),
            ));
            cols.push(("phase_front", "-", Box::new(|j| t.phase_codes(j)[0])));
            cols.push(("phase_rear", "-", Box::new(|j| t.phase_codes(j)[1])));
        } else {
            cols.push(("phase", "-", Box::new(|j| t.phase_codes(j)[0])));
        }
        for (name, unit, f) in cols {
            s.add_channel(name, unit, (0..t.len()).map(f).collect())
                .expect("lengths match");
        }
        s
    }
}
