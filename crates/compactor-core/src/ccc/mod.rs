//! Compaction values of continuous compaction control: CMV, RMV, `k_B` and Omega, from the
//! plate's vertical acceleration, displacement and contact force over whole exciter periods, each
//! with the reason when it is not meaningful. Definitions, sources and the choices made where
//! they leave things open: `docs/ccc.md`.
//!
//! Signs and units (MODEL.md): `z` positive **down**; acceleration `z''` in m/s² (gravity may be
//! in it: a constant does not reach the harmonics), displacement `z` in m (a linear trend, the
//! plastic settlement, is fitted and left out), contact force `F_b` in N, compression positive.
//!
//! - `CMV = C A(2f) / A(f)`, `RMV = C A(f/2) / A(f)`: amplitudes of the acceleration's
//!   components at twice, half and once the exciter frequency, `C` = `CMV_CONSTANT`.
//! - `k_B = Re(F(f) / Z(f))`, N/m: the contact force's fundamental in phase with the
//!   displacement's.
//! - `Omega = (1/n) ∮ F_b dz` over the `n` periods, J per exciter period: the work of the contact
//!   force over its displacement loop, the energy the plate puts into the soil.
//!
//! Components are fitted at exactly `j f / 2` over the longest whole number of periods (a
//! multiple of 2, and of the motion's period `p` when it is known) from the window's start; see
//! `harmonics.rs`. [`compute`] does one window; [`classify_with_values`] classifies a model's
//! steady state and computes its values.
//!
//! ```
//! use compactor_core::ccc::{compute, CccOptions, Window};
//! use compactor_core::modes::Mode;
//!
//! // A plate on a Kelvin–Voigt soil (k = 5e7 N/m, c = 2e5 N s/m) moving 1 mm at 40 Hz.
//! let (f, k, c) = (40.0, 5e7, 2e5);
//! let w = std::f64::consts::TAU * f;
//! let t: Vec<f64> = (0..1600).map(|i| i as f64 / 3200.0).collect();
//! let z: Vec<f64> = t.iter().map(|t| 1e-3 * (w * t).sin()).collect();
//! let a: Vec<f64> = z.iter().map(|z| -w * w * z).collect();
//! let fb: Vec<f64> = t.iter().map(|t| 3e4 + k * 1e-3 * (w * t).sin() + c * w * 1e-3 * (w * t).cos()).collect();
//! let v = compute(&Window::model(&t, &a, &z, &fb, f, Mode::ContinuousContact, Some(1)), &CccOptions::default()).unwrap();
//! assert!((v.k_b_n_per_m.value - k).abs() < 1e-6 * k);
//! assert!(v.cmv.value < 1e-9);
//! assert!((v.omega_j.value - std::f64::consts::PI * c * w * 1e-6).abs() < 2e-3 * v.omega_j.value);
//! ```

pub mod calibration;
mod harmonics;
mod steady;

use std::cmp::Ordering::Greater;

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::modes::Mode;
use crate::names::stable_names;

pub use calibration::{calibrate, Calibration, CalibrationError, CalibrationSpec};
pub(crate) use steady::map_values;
pub(crate) use steady::sweep_values;
pub use steady::{classify_with_values, steady_state_values, SteadyOptions};

/// The constant `C` of CMV and RMV (Geodynamik's, as the literature gives it: 300).
pub(crate) const CMV_CONSTANT: f64 = 300.0;

/// Settings of [`compute`]. See [`Default`] for the values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CccOptions {
    /// The constant `C` of CMV and RMV. Default `CMV_CONSTANT`.
    pub constant: f64,
    /// Whole exciter periods a window needs for its values to count. Default 8.
    pub min_periods: u32,
    /// Highest harmonic fitted, in multiples of `f` (every half multiple below it too; fewer
    /// where the sample rate does not carry them). Default 8.
    pub harmonics: u32,
    /// Largest spread `(max - min) / f` of the measured frequency over a window. Default 0.02.
    pub freq_tolerance: f64,
    /// Largest share of gap samples (any channel not finite) in a window. Default 0.01.
    pub max_gap_fraction: f64,
}

impl Default for CccOptions {
    fn default() -> Self {
        Self {
            constant: CMV_CONSTANT,
            min_periods: 8,
            harmonics: 8,
            freq_tolerance: 0.02,
            max_gap_fraction: 0.01,
        }
    }
}

/// One window of signals and what is known about it.
#[derive(Debug, Clone, Copy)]
pub struct Window<'a> {
    /// Sample times, s, increasing.
    pub time_s: &'a [f64],
    /// Plate vertical acceleration `z1''`, m/s², down positive (`NaN` is a gap).
    pub accel_m_s2: &'a [f64],
    /// Plate vertical displacement `z1`, m, down positive.
    pub displacement_m: &'a [f64],
    /// Contact force `F_b`, N, compression positive.
    pub contact_force_n: &'a [f64],
    /// Exciter frequency, Hz.
    pub freq_hz: f64,
    /// Smallest and largest measured exciter frequency in the window, Hz (`None`: constant).
    pub freq_range_hz: Option<(f64, f64)>,
    /// The window's operating mode.
    pub mode: Mode,
    /// Its period in exciter periods, when one repeats.
    pub period: Option<u32>,
    /// Samples of the window where a sensor was at its range or beyond what it can measure.
    pub clipped_samples: usize,
}

impl<'a> Window<'a> {
    /// A window of simulated signals: constant frequency, no clipping.
    pub fn model(
        time_s: &'a [f64],
        accel_m_s2: &'a [f64],
        displacement_m: &'a [f64],
        contact_force_n: &'a [f64],
        freq_hz: f64,
        mode: Mode,
        period: Option<u32>,
    ) -> Self {
        Self {
            time_s,
            accel_m_s2,
            displacement_m,
            contact_force_n,
            freq_hz,
            freq_range_hz: None,
            mode,
            period,
            clipped_samples: 0,
        }
    }
}

/// Which value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// Compaction meter value.
    Cmv,
    /// Resonance meter value.
    Rmv,
    /// Stiffness `k_B`.
    KB,
    /// Energy per period, Omega.
    Omega,
}

impl Quantity {
    /// All four, in table order.
    pub const ALL: [Quantity; 4] = [Quantity::Cmv, Quantity::Rmv, Quantity::KB, Quantity::Omega];

    /// The value's name with its unit, as [`CccValues`] names its field: `cmv`, `rmv`,
    /// `k_b_n_per_m`, `omega_j`.
    pub const fn field_name(self) -> &'static str {
        match self {
            Quantity::Cmv => "cmv",
            Quantity::Rmv => "rmv",
            Quantity::KB => "k_b_n_per_m",
            Quantity::Omega => "omega_j",
        }
    }

    /// The name of the value's validity flag beside it: its name ([`Display`](std::fmt::Display))
    /// and `_flag`.
    pub const fn flag_name(self) -> &'static str {
        match self {
            Quantity::Cmv => "cmv_flag",
            Quantity::Rmv => "rmv_flag",
            Quantity::KB => "k_b_flag",
            Quantity::Omega => "omega_flag",
        }
    }
}

// The names in tables.
stable_names!(Quantity, "compaction value", {
    Cmv => "cmv",
    Rmv => "rmv",
    KB => "k_b",
    Omega => "omega",
});

/// Whether a value measures what it was made for in an operating mode (`docs/ccc.md`, "Where each
/// value can be trusted"): CMV only with periodic loss of contact (in continuous contact it reads
/// only the soil's nonlinearity, in double jump it can fall while the soil stiffens); RMV in the
/// period-1 and period-2 modes, where `f/2` is the only subharmonic; `k_B` with period-1 contact;
/// Omega in every periodic mode.
pub fn meaningful_in(q: Quantity, mode: Mode) -> bool {
    use Mode::*;
    match q {
        Quantity::Cmv => mode == PeriodicLossOfContact,
        Quantity::Rmv => matches!(
            mode,
            ContinuousContact | PeriodicLossOfContact | DoubleJump | Period2Alternating
        ),
        Quantity::KB => matches!(mode, ContinuousContact | PeriodicLossOfContact),
        Quantity::Omega => matches!(
            mode,
            ContinuousContact | PeriodicLossOfContact | DoubleJump | Period2Alternating | PeriodN
        ),
    }
}

/// Why a value is not meaningful.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "reason", rename_all = "snake_case")]
#[non_exhaustive]
pub enum Invalid {
    /// More of the window's samples are gaps than [`CccOptions::max_gap_fraction`] allows (any
    /// gap, for Omega).
    Gaps {
        /// Gap samples.
        samples: usize,
        /// Samples in the stretch used.
        of: usize,
    },
    /// A sensor was at its range, or beyond what it can measure, in the window.
    ClippedSensor {
        /// Such samples.
        samples: usize,
    },
    /// Fewer whole exciter periods than [`CccOptions::min_periods`].
    TooFewPeriods {
        /// Whole periods used (a multiple of 2 and of the motion's period).
        periods: u32,
        /// Periods needed.
        needed: u32,
    },
    /// The measured frequency changed by more than [`CccOptions::freq_tolerance`] of itself.
    FrequencyNotConstant {
        /// `(max - min) / f`.
        spread: f64,
        /// The tolerance.
        tolerance: f64,
    },
    /// The acceleration (CMV, RMV) or the displacement (`k_B`) has no fundamental to divide by.
    NoFundamental,
    /// Not meaningful in this operating mode ([`meaningful_in`]).
    Mode {
        /// The mode.
        mode: Mode,
    },
    /// A model's steady state was classified, but the run that samples it failed (a map cell;
    /// the classification stands), so there is no value.
    SamplingFailed,
}

impl Invalid {
    /// Snake-case name, as written in tables.
    pub fn name(&self) -> &'static str {
        match self {
            Invalid::Gaps { .. } => "gaps",
            Invalid::ClippedSensor { .. } => "clipped_sensor",
            Invalid::TooFewPeriods { .. } => "too_few_periods",
            Invalid::FrequencyNotConstant { .. } => "frequency_not_constant",
            Invalid::NoFundamental => "no_fundamental",
            Invalid::Mode { .. } => "mode",
            Invalid::SamplingFailed => "sampling_failed",
        }
    }
}

impl std::fmt::Display for Invalid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Invalid::Gaps { samples, of } => write!(f, "{samples} of {of} samples are gaps"),
            Invalid::ClippedSensor { samples } => {
                write!(f, "{samples} samples with a sensor at its range")
            }
            Invalid::TooFewPeriods { periods, needed } => {
                write!(f, "{periods} whole periods (expected at least {needed})")
            }
            Invalid::FrequencyNotConstant { spread, tolerance } => write!(
                f,
                "the frequency varies by {:.1} % (expected at most {:.1} %)",
                100.0 * spread,
                100.0 * tolerance
            ),
            Invalid::NoFundamental => write!(f, "no fundamental to divide by"),
            Invalid::Mode { mode } => write!(f, "not meaningful in {}", mode.label()),
            Invalid::SamplingFailed => write!(f, "the run sampling the steady state failed"),
        }
    }
}

/// A value and, when it is not meaningful, why.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Value {
    /// The value (computed whenever the signals allow, meaningful or not; `NaN` when they do not).
    #[serde(with = "crate::serde_float")]
    pub value: f64,
    /// Why it is not meaningful; `None` when it is.
    pub invalid: Option<Invalid>,
}

impl Value {
    /// True when the value is meaningful.
    pub fn is_meaningful(&self) -> bool {
        self.invalid.is_none()
    }

    fn nan(why: Invalid) -> Self {
        Self {
            value: f64::NAN,
            invalid: Some(why),
        }
    }
}

/// The values of one window, and the figures they come from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CccValues {
    /// Compaction meter value `C A(2f) / A(f)`.
    pub cmv: Value,
    /// Resonance meter value `C A(f/2) / A(f)`.
    pub rmv: Value,
    /// Stiffness `Re(F(f) / Z(f))`, N/m.
    pub k_b_n_per_m: Value,
    /// Work of the contact force over its displacement loop, J per exciter period.
    pub omega_j: Value,
    /// Exciter frequency used, Hz.
    #[serde(with = "crate::serde_float")]
    pub freq_hz: f64,
    /// Whole exciter periods used.
    pub periods: u32,
    /// Start of the stretch used, s.
    #[serde(with = "crate::serde_float")]
    pub t_start_s: f64,
    /// End of the stretch used, s (`t_start_s + periods / freq_hz`).
    #[serde(with = "crate::serde_float")]
    pub t_end_s: f64,
    /// Acceleration amplitude at `f/2`, m/s².
    #[serde(with = "crate::serde_float")]
    pub accel_half_m_s2: f64,
    /// Acceleration amplitude at `f`, m/s².
    #[serde(with = "crate::serde_float")]
    pub accel_fundamental_m_s2: f64,
    /// Acceleration amplitude at `2f`, m/s².
    #[serde(with = "crate::serde_float")]
    pub accel_second_m_s2: f64,
    /// Displacement amplitude at `f`, m.
    #[serde(with = "crate::serde_float")]
    pub displacement_m: f64,
    /// Contact-force amplitude at `f`, N.
    #[serde(with = "crate::serde_float")]
    pub force_n: f64,
    /// Phase by which the contact force's fundamental leads the displacement's, deg.
    #[serde(with = "crate::serde_float")]
    pub force_lead_deg: f64,
    /// Samples in the stretch used.
    pub samples: usize,
    /// Of them, gaps (some channel not finite).
    pub gaps: usize,
}

impl CccValues {
    /// The value of `q`.
    pub fn get(&self, q: Quantity) -> &Value {
        match q {
            Quantity::Cmv => &self.cmv,
            Quantity::Rmv => &self.rmv,
            Quantity::KB => &self.k_b_n_per_m,
            Quantity::Omega => &self.omega_j,
        }
    }

    fn empty(freq_hz: f64, periods: u32, why: Invalid) -> Self {
        Self {
            cmv: Value::nan(why),
            rmv: Value::nan(why),
            k_b_n_per_m: Value::nan(why),
            omega_j: Value::nan(why),
            freq_hz,
            periods,
            t_start_s: f64::NAN,
            t_end_s: f64::NAN,
            accel_half_m_s2: f64::NAN,
            accel_fundamental_m_s2: f64::NAN,
            accel_second_m_s2: f64::NAN,
            displacement_m: f64::NAN,
            force_n: f64::NAN,
            force_lead_deg: f64::NAN,
            samples: 0,
            gaps: 0,
        }
    }
}

/// Signals that cannot be read as a window.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum CccError {
    /// A channel's length differs from the time axis'.
    #[error("compaction values: {channel} has {got} samples for {expected} times")]
    LengthMismatch {
        /// The channel.
        channel: &'static str,
        /// Its samples.
        got: usize,
        /// Samples of the time axis.
        expected: usize,
    },
    /// The time axis has fewer than two samples.
    #[error(
        "compaction values: time axis: {samples} samples (expected at least 2 finite, increasing \
         times)"
    )]
    TooFewTimes {
        /// The samples given.
        samples: usize,
    },
    /// A time that is not finite or not after the one before.
    #[error(
        "compaction values: time axis: sample {index} at {time_s} s after {previous_s} s (expected \
         at least 2 finite, increasing times)"
    )]
    TimeNotIncreasing {
        /// The sample.
        index: usize,
        /// Its time, s.
        time_s: f64,
        /// The time of the sample before, s.
        previous_s: f64,
    },
    /// The exciter frequency is not a positive finite number.
    #[error("compaction values: exciter frequency {freq_hz} Hz (expected a positive frequency)")]
    Frequency {
        /// The frequency given.
        freq_hz: f64,
    },
    /// The sample rate does not carry the second harmonic.
    #[error(
        "compaction values: {rate_hz} Hz sampling of a {freq_hz} Hz exciter (expected at least \
         {needed_hz} Hz, so that 2f lies well below half the sample rate)"
    )]
    SampleRate {
        /// The sample rate, Hz.
        rate_hz: f64,
        /// The exciter frequency, Hz.
        freq_hz: f64,
        /// The lowest rate that works, Hz.
        needed_hz: f64,
    },
}

/// Whole periods a stretch is a multiple of: 2 (for `f/2`) and the motion's period `p` (up to 64).
pub(crate) fn cycle_unit(period: Option<u32>) -> u32 {
    let p = period.filter(|p| (1..=64).contains(p)).unwrap_or(1);
    if p.is_multiple_of(2) {
        p
    } else {
        2 * p
    }
}

/// The highest component the values read, in half multiples of `f` (`2f`, CMV's): the direct
/// DFT computes no more, each of its components being independent of the others.
const VALUES_READ: usize = 4;

/// Harmonics up to this fraction of the sample rate are fitted (0.45: below the Nyquist
/// frequency with room for an anti-aliasing filter's roll-off).
const HARMONIC_RATE_FRACTION: f64 = 0.45;

/// The values of one window (see the module docs).
pub fn compute(w: &Window<'_>, opts: &CccOptions) -> Result<CccValues, CccError> {
    compute_with(w, opts, true)
}

/// [`compute`]; without `fit_trend`, the displacement is taken as it is, free of a trend, and
/// the window is a model's uniform grid over whole cycles (the settlement over them taken out:
/// a trend column, not orthogonal to the harmonics over few periods, would only take up what
/// lies above the highest harmonic), whose fit is the DFT computed directly.
pub(crate) fn compute_with(
    w: &Window<'_>,
    opts: &CccOptions,
    fit_trend: bool,
) -> Result<CccValues, CccError> {
    let t = w.time_s;
    let n = t.len();
    for (channel, v) in [
        ("the acceleration", w.accel_m_s2),
        ("the displacement", w.displacement_m),
        ("the contact force", w.contact_force_n),
    ] {
        if v.len() != n {
            return Err(CccError::LengthMismatch {
                channel,
                got: v.len(),
                expected: n,
            });
        }
    }
    if n < 2 {
        return Err(CccError::TooFewTimes { samples: n });
    }
    let increasing = |i: usize| t[i].is_finite() && t[i].partial_cmp(&t[i - 1]) == Some(Greater);
    if let Some(i) = (1..n).find(|&i| !increasing(i)) {
        return Err(CccError::TimeNotIncreasing {
            index: i,
            time_s: t[i],
            previous_s: t[i - 1],
        });
    }
    let f = w.freq_hz;
    if !(f.is_finite() && f > 0.0) {
        return Err(CccError::Frequency { freq_hz: f });
    }
    let rate = (n - 1) as f64 / (t[n - 1] - t[0]);
    let top = opts
        .harmonics
        .min((HARMONIC_RATE_FRACTION * rate / f).floor() as u32);
    if top < 2 {
        return Err(CccError::SampleRate {
            rate_hz: rate,
            freq_hz: f,
            needed_hz: 2.0 * f / HARMONIC_RATE_FRACTION,
        });
    }
    let half_harmonics = 2 * top as usize;
    // The stretch: whole periods, a multiple of 2 (for f/2) and of the motion's period.
    let unit = cycle_unit(w.period);
    let whole = ((t[n - 1] - t[0]) * f + 1e-6).floor().max(0.0) as u32;
    let periods = whole - whole % unit;
    if periods == 0 {
        return Ok(CccValues::empty(
            f,
            0,
            Invalid::TooFewPeriods {
                periods: whole,
                needed: opts.min_periods.max(unit),
            },
        ));
    }
    let (t0, t_end) = (t[0], t[0] + periods as f64 / f);
    let channels = [w.accel_m_s2, w.displacement_m, w.contact_force_n];
    let direct = if fit_trend {
        None
    } else {
        harmonics::uniform_cycle(t, &channels, t0, t_end, f, half_harmonics, VALUES_READ)
    };
    let Some(fit) = direct.or_else(|| {
        harmonics::fit(
            t,
            &channels,
            &[false, fit_trend, false],
            t0,
            t_end,
            f,
            half_harmonics,
        )
    }) else {
        return Ok(CccValues::empty(
            f,
            periods,
            Invalid::Gaps { samples: n, of: n },
        ));
    };
    let (acc, disp, force) = (&fit.channels[0], &fit.channels[1], &fit.channels[2]);
    let (a_half, a1, a2) = (acc.amplitude(1), acc.amplitude(2), acc.amplitude(4));
    let (zr, zi) = disp.phasor(2);
    let (fr, fi) = force.phasor(2);
    let z2 = zr * zr + zi * zi;
    let k_b = (fr * zr + fi * zi) / z2;
    let lead = ((fi * zr - fr * zi).atan2(fr * zr + fi * zi)).to_degrees();
    let (omega_sum, omega_gaps) = loop_work(
        t,
        w.contact_force_n,
        w.displacement_m,
        disp.trend_per_s,
        t_end,
    );
    let omega = omega_sum / periods as f64;

    // Flags: the data's first, then the mode's.
    let of = fit.used + fit.skipped;
    let data_flag = |any_gap_counts: bool| -> Option<Invalid> {
        let gap_limit = (opts.max_gap_fraction * of as f64).floor() as usize;
        let gaps = if any_gap_counts {
            fit.skipped.max(omega_gaps)
        } else {
            fit.skipped
        };
        if (any_gap_counts && gaps > 0) || gaps > gap_limit {
            return Some(Invalid::Gaps { samples: gaps, of });
        }
        if w.clipped_samples > 0 {
            return Some(Invalid::ClippedSensor {
                samples: w.clipped_samples,
            });
        }
        if periods < opts.min_periods {
            return Some(Invalid::TooFewPeriods {
                periods,
                needed: opts.min_periods,
            });
        }
        if let Some((lo, hi)) = w.freq_range_hz {
            let spread = (hi - lo) / f;
            if spread.is_nan() || spread > opts.freq_tolerance {
                return Some(Invalid::FrequencyNotConstant {
                    spread,
                    tolerance: opts.freq_tolerance,
                });
            }
        }
        None
    };
    // A fundamental below 1e-12 of the signal's size is rounding, not motion.
    let accel_scale = a1 + a_half + a2 + acc.mean.abs();
    let no_accel = a1.partial_cmp(&(1e-12 * accel_scale)) != Some(Greater);
    let no_disp = z2
        .sqrt()
        .partial_cmp(&(1e-12 * (z2.sqrt() + disp.mean.abs())))
        != Some(Greater);
    let value = |q: Quantity, v: f64, no_fundamental: bool| -> Value {
        let invalid = data_flag(q == Quantity::Omega)
            .or(no_fundamental.then_some(Invalid::NoFundamental))
            .or((!meaningful_in(q, w.mode)).then_some(Invalid::Mode { mode: w.mode }));
        Value {
            value: if no_fundamental { f64::NAN } else { v },
            invalid,
        }
    };
    Ok(CccValues {
        cmv: value(Quantity::Cmv, opts.constant * a2 / a1, no_accel),
        rmv: value(Quantity::Rmv, opts.constant * a_half / a1, no_accel),
        k_b_n_per_m: value(Quantity::KB, k_b, no_disp),
        omega_j: value(Quantity::Omega, omega, false),
        freq_hz: f,
        periods,
        t_start_s: t0,
        t_end_s: t_end,
        accel_half_m_s2: a_half,
        accel_fundamental_m_s2: a1,
        accel_second_m_s2: a2,
        displacement_m: z2.sqrt(),
        force_n: fr.hypot(fi),
        force_lead_deg: lead,
        samples: of,
        gaps: fit.skipped,
    })
}

/// `∮ F dz` from `t[0]` to `t_end` by the trapezoid rule on the samples, with the end point
/// interpolated and the displacement's trend taken out; intervals touching a gap are left out
/// and counted.
fn loop_work(t: &[f64], force: &[f64], disp: &[f64], trend_per_s: f64, t_end: f64) -> (f64, usize) {
    let z = |i: usize| disp[i] - trend_per_s * (t[i] - t[0]);
    let last = t.partition_point(|&x| x <= t_end).saturating_sub(1);
    let (mut work, mut gaps) = (0.0, 0);
    let mut add = |f0: f64, f1: f64, z0: f64, z1: f64| {
        let piece = 0.5 * (f0 + f1) * (z1 - z0);
        if piece.is_finite() {
            work += piece;
        } else {
            gaps += 1;
        }
    };
    for i in 0..last {
        add(force[i], force[i + 1], z(i), z(i + 1));
    }
    if last + 1 < t.len() && t_end > t[last] {
        let s = (t_end - t[last]) / (t[last + 1] - t[last]);
        let f_end = force[last] + s * (force[last + 1] - force[last]);
        let z_end = z(last) + s * (z(last + 1) - z(last));
        add(force[last], f_end, z(last), z_end);
    }
    (work, gaps)
}

#[cfg(test)]
mod tests;
