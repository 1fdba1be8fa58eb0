//! Model against measurement: simulate the steady state with the measured exciter frequency and
//! load, align it to the measured exciter angle, and say how well the two soil forces agree.
//!
//! The measured side is a [`FieldWindow`]: samples of the exciter angle (in the model's
//! convention, `F_ex = m_e e θ² sin(angle)`, so `π/2` is the unbalance at the top), the exciter
//! force and the soil force over a stretch of a recording (`field-io` builds one from its
//! reconstructed forces). [`compare`] then
//!
//! 1. sets the model's frequency to the window's mean measured frequency and, when the window
//!    carries a measured hold-down force, `m_a` to that force over g ([`model_params`]);
//! 2. classifies the steady state ([`crate::modes::classify_run`]) and continues the same run;
//! 3. maps every measured sample to a simulated instant of equal exciter phase: with the unwrapped
//!    measured angle `Ψ_i` (plus an optional offset δ) and `θ = 2π f`, `τ_i = τ_0 + (Ψ_i − Ψ_0)/θ
//!    + k T`, where `θ τ_0 ≡ Ψ_0 + δ (mod 2π)`. Slow drifts of the measured speed inside the
//!    window are thereby followed. A steady state of period `p` has `p` candidate alignments
//!    (`k = 0 … p − 1`): the one with the smallest squared force error is kept
//!    ([`CompareOptions::shifts`] of them are tried);
//! 4. reports the [`Agreement`]: RMS error, correlation, peak error, impact-time offset, and the
//!    mode of each side (the simulation's steady-state mode, the measurement's from
//!    [`crate::modes::classify_force_signal`] with a tolerance for measured data).
//!
//! [`aligned_force`] is step 3 alone, from a fixed number of transient periods instead of a
//! classification: the residual that [`crate::field::fit`] minimises.

use serde::Serialize;

use crate::modes::{
    classify_force_signal, classify_run, ClassifyOptions, ForceSignalClass, Mode, SteadyState,
};
use crate::ode::Tolerances;
use crate::scenario::params::{ModelParams, GRAVITY_M_S2};
use crate::series::finite_range;
use crate::simulate::{ForceSampler, GridSampler, SimError, Simulation};

pub use super::error::{CompareError, FitError, TrialFailure, WindowError};
pub use super::rocking::{
    compare_rocking, AlignedPitch, PitchAgreement, PitchWindow, RockingComparison, SignalAgreement,
};

/// A stretch of a measurement, in SI units, on one time axis.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FieldWindow {
    /// Sample times, s (strictly increasing).
    pub time_s: Vec<f64>,
    /// Exciter angle, rad, wrapped or not (model convention: `F_ex = A sin(angle)`).
    pub angle_rad: Vec<f64>,
    /// Instantaneous exciter frequency, Hz.
    pub freq_hz: Vec<f64>,
    /// Measured exciter force `F_ex`, N (upward positive).
    pub exciter_force_n: Vec<f64>,
    /// Measured soil force `F_b`, N (compression positive; `NaN` in gaps).
    pub soil_force_n: Vec<f64>,
    /// Mean measured hold-down force on the frame (load cell), N; `None` without a load cell.
    pub hold_down_n: Option<f64>,
}

/// A measured window shorter than this many exciter periods is too short to classify: a
/// period `p` of the measured force must repeat over `max(3 p, 6)` periods
/// ([`classify_force_signal`]), so below 10 even a period 3 cannot show. The comparison's
/// figures of agreement are made on any window of 2 periods or more; its modes are compared
/// only from this length ([`Comparison::modes_equal`]).
pub const MIN_CLASSIFIED_PERIODS: f64 = 10.0;

impl FieldWindow {
    /// Checks lengths, order and finiteness; the error says which sample and what was expected.
    pub fn validate(&self) -> Result<(), CompareError> {
        let n = self.time_s.len();
        for (name, len) in [
            ("angle_rad", self.angle_rad.len()),
            ("freq_hz", self.freq_hz.len()),
            ("exciter_force_n", self.exciter_force_n.len()),
            ("soil_force_n", self.soil_force_n.len()),
        ] {
            if len != n {
                return Err(WindowError::Length {
                    channel: name,
                    samples: len,
                    expected: n,
                }
                .into());
            }
        }
        if n < 16 {
            return Err(WindowError::TooFewSamples { samples: n }.into());
        }
        for i in 0..n {
            let t = self.time_s[i];
            if !t.is_finite() || (i > 0 && t <= self.time_s[i - 1]) {
                return Err(WindowError::TimeNotIncreasing {
                    index: i,
                    time_s: t,
                }
                .into());
            }
            if !self.angle_rad[i].is_finite() {
                return Err(WindowError::NoAngle { time_s: t }.into());
            }
        }
        let f = self.mean_freq_hz();
        if !(f.is_finite() && f > 0.0) {
            return Err(WindowError::Frequency { freq_hz: f }.into());
        }
        let periods = self.duration_s() * f;
        if periods < 2.0 {
            return Err(WindowError::TooShort { periods }.into());
        }
        let finite = self.soil_force_n.iter().filter(|v| v.is_finite()).count();
        if finite < n / 2 {
            return Err(WindowError::SoilForceMissing { finite, samples: n }.into());
        }
        if let Some(h) = self.hold_down_n {
            if !(h.is_finite() && h >= 0.0) {
                return Err(WindowError::HoldDown { hold_down_n: h }.into());
            }
        }
        Ok(())
    }

    /// Mean of the finite frequency samples, Hz (`NaN` for none).
    pub(crate) fn mean_freq_hz(&self) -> f64 {
        let (s, n) = self
            .freq_hz
            .iter()
            .filter(|f| f.is_finite())
            .fold((0.0, 0usize), |(s, n), f| (s + f, n + 1));
        s / n as f64
    }

    /// Time from the first to the last sample, s.
    pub fn duration_s(&self) -> f64 {
        match (self.time_s.first(), self.time_s.last()) {
            (Some(a), Some(b)) => b - a,
            _ => 0.0,
        }
    }

    /// The window's length in exciter periods: its duration times its mean frequency.
    pub fn periods(&self) -> f64 {
        self.duration_s() * self.mean_freq_hz()
    }

    /// The angle unwrapped to a continuous phase, rad. Between samples the phase is expected to
    /// advance by `2π f Δt` (the mean of the two frequencies, or the window's mean where one is
    /// missing); the measured angle decides the rest, to within ±π of that. So gaps in the time
    /// axis and sparse samples unwrap right, as long as the frequency is known.
    pub(crate) fn unwrapped_angle_rad(&self) -> Vec<f64> {
        let tau = std::f64::consts::TAU;
        let mean_f = self.mean_freq_hz();
        let mut out: Vec<f64> = Vec::with_capacity(self.angle_rad.len());
        for i in 0..self.angle_rad.len() {
            let a = self.angle_rad[i];
            let u = match out.last() {
                Some(&prev) if prev.is_finite() && a.is_finite() => {
                    let f = 0.5 * (self.freq_hz[i - 1] + self.freq_hz[i]);
                    let f = if f.is_finite() { f } else { mean_f };
                    let guess = prev + tau * f * (self.time_s[i] - self.time_s[i - 1]);
                    guess + (a - guess + std::f64::consts::PI).rem_euclid(tau)
                        - std::f64::consts::PI
                }
                _ => a,
            };
            out.push(u);
        }
        out
    }

    /// Every `stride`-th sample (for cheaper residuals), the angle unwrapped at the full rate first;
    /// the hold-down force is kept.
    pub(crate) fn decimated(&self, stride: usize) -> FieldWindow {
        let s = stride.max(1);
        let pick = |v: &[f64]| v.iter().step_by(s).copied().collect::<Vec<_>>();
        FieldWindow {
            time_s: pick(&self.time_s),
            angle_rad: pick(&self.unwrapped_angle_rad()),
            freq_hz: pick(&self.freq_hz),
            exciter_force_n: pick(&self.exciter_force_n),
            soil_force_n: pick(&self.soil_force_n),
            hold_down_n: self.hold_down_n,
        }
    }
}

impl FieldWindow {
    /// A "measurement" made by the model itself: `params` simulated from its static equilibrium
    /// and sampled at `rate_hz` over `[t0_s, t0_s + seconds]`, exact forces and angle, the hold-down
    /// `m_a g`. For tests, benchmarks and studies of what a window can identify.
    pub fn from_model(
        params: &ModelParams,
        t0_s: f64,
        seconds: f64,
        rate_hz: f64,
        tol: Tolerances,
    ) -> Result<FieldWindow, SimError> {
        let mut sim = Simulation::new(params, tol)?;
        let mut grid = GridSampler::new(
            rate_hz,
            (t0_s * rate_hz).ceil().max(0.0) as u64,
            ((t0_s + seconds) * rate_hz).floor().max(0.0) as u64,
        );
        sim.run_until(grid.end_s(), &mut grid)?;
        let rows = grid.into_rows();
        Ok(FieldWindow {
            time_s: rows.iter().map(|r| r.t_s).collect(),
            angle_rad: rows.iter().map(|r| r.exciter_angle_rad).collect(),
            freq_hz: vec![params.exciter.freq_hz; rows.len()],
            exciter_force_n: rows.iter().map(|r| r.exciter_force_n).collect(),
            soil_force_n: rows.iter().map(|r| r.soil_force_n).collect(),
            hold_down_n: Some(params.load.added_mass_kg * GRAVITY_M_S2),
        })
    }
}

/// Settings of [`compare`] and [`aligned_force`]. See [`Default`] for the values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CompareOptions {
    /// Integration tolerances.
    pub tol: Tolerances,
    /// Steady-state classification of the simulation ([`compare`]).
    pub classify: ClassifyOptions,
    /// Periods run before sampling in [`aligned_force`] (no classification there). Default 150.
    pub transient_periods: u64,
    /// Alignments tried, in whole exciter periods (covers steady states of period up to this).
    /// Default 4.
    pub shifts: usize,
    /// Take `m_a` from the window's hold-down force when it has one. Default true.
    pub measured_load: bool,
    /// Take the frequency from the window. Default true.
    pub measured_freq: bool,
    /// Exciter-angle offset δ added to the measured angle, rad. Default 0.
    pub phase_offset_rad: f64,
    /// Period test on the measured force: tolerance (fraction of the force range). Default 0.08,
    /// as the field mode timeline.
    pub field_rel_tol: f64,
    /// A touchdown is a rise of the measured `F_b` through this fraction of its peak. Default 0.1.
    pub touchdown_threshold_rel: f64,
    /// Largest period looked for in the measured force. Default 8.
    pub field_p_max: usize,
}

impl Default for CompareOptions {
    fn default() -> Self {
        Self {
            tol: Tolerances::default(),
            classify: ClassifyOptions::default(),
            transient_periods: 150,
            shifts: 4,
            measured_load: true,
            measured_freq: true,
            phase_offset_rad: 0.0,
            field_rel_tol: 0.08,
            touchdown_threshold_rel: 0.1,
            field_p_max: 8,
        }
    }
}

/// `base` with the window's measured frequency (mean) and, when present and asked for, `m_a`
/// from the measured hold-down force (`F / g`); the exciter phase at t = 0 is set to 0 (the
/// alignment takes the phase from the measured angle).
pub fn model_params(base: &ModelParams, w: &FieldWindow, opts: &CompareOptions) -> ModelParams {
    let mut p = *base;
    if opts.measured_freq {
        p.exciter.freq_hz = w.mean_freq_hz();
    }
    if let (true, Some(h)) = (opts.measured_load, w.hold_down_n) {
        p.load.added_mass_kg = h / GRAVITY_M_S2;
    }
    p.exciter.phase_rad = 0.0;
    p
}

/// The simulated soil force at the measured samples' instants of equal exciter phase.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Aligned {
    /// Simulated instant of each measured sample, s.
    pub sim_time_s: Vec<f64>,
    /// Simulated `F_b` there, N.
    pub soil_force_n: Vec<f64>,
    /// Simulated `F_ex` there, N (`m_e e θ² sin(θ τ)`).
    pub exciter_force_n: Vec<f64>,
    /// The alignment kept, in exciter periods.
    pub shift_periods: usize,
    /// Sum of squared force errors of that alignment, N².
    pub sse_n2: f64,
}

/// The simulated instants of `w`'s samples for a run standing on a period boundary at `t_now`
/// (`params` with `exciter.phase_rad = 0`), for each of the [`CompareOptions::shifts`]
/// alignments in turn, and the samples per alignment.
pub(crate) fn aligned_times(
    t_now: f64,
    p: &ModelParams,
    w: &FieldWindow,
    opts: &CompareOptions,
) -> (Vec<f64>, usize) {
    let omega = p.exciter.omega_rad_s();
    let period = p.exciter.period_s();
    let tau = std::f64::consts::TAU;
    let psi = w.unwrapped_angle_rad();
    // θ t_now ≡ 0 (mod 2π): the run stands on a period boundary.
    let tau0 = t_now + (psi[0] + opts.phase_offset_rad).rem_euclid(tau) / omega;
    let base: Vec<f64> = psi.iter().map(|x| tau0 + (x - psi[0]) / omega).collect();
    let shifts = opts.shifts.max(1);
    let n = base.len();
    let mut times = Vec::with_capacity(n * shifts);
    for k in 0..shifts {
        times.extend(base.iter().map(|t| t + k as f64 * period));
    }
    (times, n)
}

/// Of the alignments sampled at `times` (`n` per alignment) with soil force `force`, the one
/// with the smallest squared error against `w`.
pub(crate) fn best_shift(
    p: &ModelParams,
    w: &FieldWindow,
    times: &[f64],
    force: &[f64],
    n: usize,
    opts: &CompareOptions,
) -> Aligned {
    let omega = p.exciter.omega_rad_s();
    let shifts = opts.shifts.max(1);
    let mut best = (f64::INFINITY, 0usize);
    for k in 0..shifts {
        let sse = sse(&force[k * n..(k + 1) * n], &w.soil_force_n);
        if sse < best.0 {
            best = (sse, k);
        }
    }
    let (sse_n2, k) = best;
    let amp = p.exciter_amplitude_n();
    let sim_time_s: Vec<f64> = times[k * n..(k + 1) * n].to_vec();
    // The simulated exciter on the measured clock, not on the measured angle: where the machine's
    // speed drifts from the simulated frequency, or the frequency input is wrong, F_ex slips.
    let t0 = w.time_s[0];
    let exciter_force_n = w
        .time_s
        .iter()
        .map(|t| amp * (omega * (sim_time_s[0] + (t - t0))).sin())
        .collect();
    Aligned {
        soil_force_n: force[k * n..(k + 1) * n].to_vec(),
        sim_time_s,
        exciter_force_n,
        shift_periods: k,
        sse_n2,
    }
}

/// Aligns a run standing on a period boundary (`sim`) to `w` and samples it; `params` must have
/// `exciter.phase_rad = 0`.
fn sample_aligned(
    sim: &mut Simulation,
    w: &FieldWindow,
    opts: &CompareOptions,
) -> Result<Aligned, CompareError> {
    let p = *sim.model().params();
    let (times, n) = aligned_times(sim.t_s(), &p, w, opts);
    let t_end = times.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let mut sampler = ForceSampler::new(times);
    sim.run_until(t_end, &mut sampler)?;
    Ok(best_shift(
        &p,
        w,
        sampler.times_s(),
        sampler.force_n(),
        n,
        opts,
    ))
}

/// Sum of squared differences over the samples where both are finite.
fn sse(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .map(|(x, y)| (x - y) * (x - y))
        .sum()
}

/// The simulated soil force of `params` (frequency and load as given: see [`model_params`])
/// aligned to `w`, after [`CompareOptions::transient_periods`] periods from the static
/// equilibrium. This is the residual of [`crate::field::fit`].
pub fn aligned_force(
    params: &ModelParams,
    w: &FieldWindow,
    opts: &CompareOptions,
) -> Result<Aligned, CompareError> {
    let mut p = *params;
    p.exciter.phase_rad = 0.0;
    let mut sim = Simulation::new(&p, opts.tol)?;
    sim.run_periods(opts.transient_periods, &mut ())?;
    sample_aligned(&mut sim, w, opts)
}

/// Figures of agreement between measured and simulated soil force over a window.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Agreement {
    /// RMS of `F_b,sim − F_b,field`, N.
    pub rms_error_n: f64,
    /// The same over the measured peak force.
    pub rms_error_rel: f64,
    /// Pearson correlation of the two forces.
    pub correlation: f64,
    /// Largest measured `F_b`, N.
    pub field_peak_n: f64,
    /// Largest simulated `F_b`, N.
    pub sim_peak_n: f64,
    /// `(sim − field) / field` of the peaks.
    pub peak_error_rel: f64,
    /// Median of (simulated − measured) impact time over the matched impacts, ms; `None` when
    /// no impact matched. An impact is a rise of the force through 20 % of its range.
    pub impact_offset_ms: Option<f64>,
    /// Measured impacts in the window.
    pub field_impacts: usize,
    /// Measured impacts with a simulated one within half a period.
    pub matched_impacts: usize,
    /// RMS of `F_ex,sim − F_ex,field` over the exciter amplitude, the simulated exciter on the
    /// measured clock from the window's first sample: grows with a wrong frequency input and with
    /// the machine's speed drift inside the window (the soil force is aligned by angle and does
    /// not see either).
    pub exciter_rms_delta_rel: f64,
}

/// Rising crossings of `lo + 0.2 (hi − lo)` with a hysteresis down to `lo + 0.1 (hi − lo)`,
/// linearly interpolated.
fn impacts(t: &[f64], f: &[f64]) -> Vec<f64> {
    let (lo, hi) = finite_range(f);
    if hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) {
        return Vec::new();
    }
    let up = lo + 0.2 * (hi - lo);
    let down = lo + 0.1 * (hi - lo);
    let mut armed = false;
    let mut out = Vec::new();
    for i in 1..f.len() {
        let (a, b) = (f[i - 1], f[i]);
        if !(a.is_finite() && b.is_finite()) {
            continue;
        }
        if a < down {
            armed = true;
        }
        if armed && a < up && b >= up {
            out.push(t[i - 1] + (up - a) / (b - a) * (t[i] - t[i - 1]));
            armed = false;
        }
    }
    out
}

fn median(v: &mut [f64]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    Some(if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    })
}

/// The figures of agreement of `aligned` with `w`; `period_s` bounds the impact matching and
/// `exciter_amplitude_n` scales the exciter delta.
pub(crate) fn agreement(
    w: &FieldWindow,
    aligned: &Aligned,
    period_s: f64,
    exciter_amplitude_n: f64,
) -> Agreement {
    let pairs: Vec<(f64, f64)> = aligned
        .soil_force_n
        .iter()
        .zip(&w.soil_force_n)
        .filter(|(s, f)| s.is_finite() && f.is_finite())
        .map(|(s, f)| (*s, *f))
        .collect();
    let n = pairs.len().max(1) as f64;
    let rms = (pairs.iter().map(|(s, f)| (s - f) * (s - f)).sum::<f64>() / n).sqrt();
    let (ms, mf) = (
        pairs.iter().map(|p| p.0).sum::<f64>() / n,
        pairs.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (s, f) in &pairs {
        sxy += (s - ms) * (f - mf);
        sxx += (s - ms) * (s - ms);
        syy += (f - mf) * (f - mf);
    }
    let correlation = sxy / (sxx * syy).sqrt();
    let field_peak = finite_range(&w.soil_force_n).1;
    let sim_peak = finite_range(&aligned.soil_force_n).1;
    // Impacts on the measured time axis: the simulated force is sampled there too.
    let fi = impacts(&w.time_s, &w.soil_force_n);
    let si = impacts(&w.time_s, &aligned.soil_force_n);
    let mut offsets: Vec<f64> = fi
        .iter()
        .filter_map(|tf| {
            si.iter()
                .map(|ts| ts - tf)
                .min_by(|a, b| a.abs().total_cmp(&b.abs()))
                .filter(|d| d.abs() < 0.5 * period_s)
        })
        .collect();
    let matched = offsets.len();
    let ex: Vec<f64> = aligned
        .exciter_force_n
        .iter()
        .zip(&w.exciter_force_n)
        .filter(|(s, f)| s.is_finite() && f.is_finite())
        .map(|(s, f)| (s - f) * (s - f))
        .collect();
    let ex_rms = (ex.iter().sum::<f64>() / ex.len().max(1) as f64).sqrt();
    Agreement {
        rms_error_n: rms,
        rms_error_rel: rms / field_peak,
        correlation,
        field_peak_n: field_peak,
        sim_peak_n: sim_peak,
        peak_error_rel: (sim_peak - field_peak) / field_peak,
        impact_offset_ms: median(&mut offsets).map(|d| d * 1e3),
        field_impacts: fi.len(),
        matched_impacts: matched,
        exciter_rms_delta_rel: ex_rms / exciter_amplitude_n,
    }
}

/// The mode of the measured soil force over `w`, with the period of frequency `freq_hz` cut at
/// the first wrap of the exciter angle through zero (as the field mode timeline does).
pub(crate) fn field_mode(w: &FieldWindow, freq_hz: f64, opts: &CompareOptions) -> ForceSignalClass {
    let tau = std::f64::consts::TAU;
    let psi = w.unwrapped_angle_rad();
    // First instant where the phase passes a multiple of 2π.
    let k0 = (psi[0] / tau).floor() + 1.0;
    let t0 = psi
        .windows(2)
        .zip(w.time_s.windows(2))
        .find(|(a, _)| a[0] < k0 * tau && a[1] >= k0 * tau)
        .map(|(a, t)| t[0] + (k0 * tau - a[0]) / (a[1] - a[0]) * (t[1] - t[0]))
        .unwrap_or(w.time_s[0]);
    let peak = finite_range(&w.soil_force_n).1;
    classify_force_signal(
        &w.time_s,
        &w.soil_force_n,
        t0,
        1.0 / freq_hz,
        opts.touchdown_threshold_rel * peak,
        opts.field_rel_tol,
        opts.field_p_max,
    )
}

/// True when a simulated steady-state mode and a measured force-signal mode say the same: equal
/// modes, or both without a period (a measurement is never "chaotic", only irregular).
pub(crate) fn modes_agree(sim: Mode, field: Mode) -> bool {
    let aperiodic = |m: Mode| matches!(m, Mode::Chaotic | Mode::Unresolved);
    sim == field || (aperiodic(sim) && aperiodic(field))
}

/// [`modes_agree`], and for period-n the same period.
pub(crate) fn same_motion(sim: &SteadyState, field: &ForceSignalClass) -> bool {
    modes_agree(sim.mode, field.mode) && (sim.mode != Mode::PeriodN || sim.period == field.period)
}

/// The result of [`compare`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    /// The parameters simulated (measured frequency and load applied).
    pub params: ModelParams,
    /// The simulation's steady state.
    pub sim: SteadyState,
    /// The measurement's mode over the window.
    pub field: ForceSignalClass,
    /// Whether the two modes say the same (`modes_agree`; period-n also needs the same
    /// period); `None` when the window is shorter than [`MIN_CLASSIFIED_PERIODS`]: too short to
    /// classify the measured mode, so the modes are not compared.
    pub modes_equal: Option<bool>,
    /// The window's length in exciter periods ([`FieldWindow::periods`]).
    pub window_periods: f64,
    /// The aligned simulation.
    pub aligned: Aligned,
    /// Figures of agreement.
    pub agreement: Agreement,
}

/// Simulates `base` with the window's measured frequency and load to its steady state, aligns it
/// to the measured exciter angle and compares (see the module docs).
pub fn compare(
    base: &ModelParams,
    w: &FieldWindow,
    opts: &CompareOptions,
) -> Result<Comparison, CompareError> {
    w.validate()?;
    let params = model_params(base, w, opts);
    params.validate().map_err(SimError::from)?;
    compare_params(&params, w, opts)
}

/// [`compare`] with the parameters as given (frequency, load and all): no measured inputs are
/// applied. The fit's final comparison uses it.
pub(crate) fn compare_params(
    params: &ModelParams,
    w: &FieldWindow,
    opts: &CompareOptions,
) -> Result<Comparison, CompareError> {
    w.validate()?;
    let mut params = *params;
    params.exciter.phase_rad = 0.0;
    let mut sim = Simulation::new(&params, opts.tol)?;
    let class = classify_run(&mut sim, &opts.classify).map_err(WindowError::Classify)?;
    let aligned = sample_aligned(&mut sim, w, opts)?;
    let agreement = agreement(
        w,
        &aligned,
        params.exciter.period_s(),
        params.exciter_amplitude_n(),
    );
    let field = field_mode(w, params.exciter.freq_hz, opts);
    let window_periods = w.periods();
    Ok(Comparison {
        params,
        modes_equal: (window_periods >= MIN_CLASSIFIED_PERIODS)
            .then(|| same_motion(&class, &field)),
        window_periods,
        sim: class,
        field,
        aligned,
        agreement,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Scenario;

    /// The model's own window, its times moved to start near 100 s (the alignment must not
    /// care about the measurement's clock).
    fn window_of(params: &ModelParams, t0_s: f64, seconds: f64, rate_hz: f64) -> FieldWindow {
        let mut w =
            FieldWindow::from_model(params, t0_s, seconds, rate_hz, Tolerances::default()).unwrap();
        for t in &mut w.time_s {
            *t += 100.0 - t0_s;
        }
        w
    }

    fn frame3(m_a: f64) -> ModelParams {
        Scenario::bundled_with_overrides("frame3", &[format!("m_a={m_a}")])
            .unwrap()
            .params
    }

    #[test]
    fn the_model_agrees_with_itself_sampled_at_another_phase() {
        // Measured from a run with φ0 = 1 rad and a 7.3 s offset in time: the alignment must
        // find the same steady state from the angle alone.
        let mut p = frame3(1000.0);
        p.exciter.phase_rad = 1.0;
        let w = window_of(&p, 7.3, 0.3, 3200.0);
        let c = compare(&frame3(0.0), &w, &CompareOptions::default()).unwrap();
        assert_eq!(
            c.params.load.added_mass_kg, 1000.0,
            "load from the hold-down"
        );
        assert_eq!(c.sim.mode, Mode::PeriodicLossOfContact);
        assert_eq!(c.field.mode, Mode::PeriodicLossOfContact);
        assert_eq!(c.modes_equal, Some(true));
        let a = &c.agreement;
        assert!(a.rms_error_rel < 1e-4, "{a:?}");
        assert!(a.correlation > 0.999_999, "{a:?}");
        assert!(a.peak_error_rel.abs() < 1e-3, "{a:?}");
        assert!(a.exciter_rms_delta_rel < 1e-6, "{a:?}");
        assert_eq!(a.matched_impacts, a.field_impacts);
        assert!(a.field_impacts >= 9, "{a:?}");
        assert!(a.impact_offset_ms.unwrap().abs() < 0.01, "{a:?}");
    }

    #[test]
    fn a_time_shift_shows_as_the_impact_offset_and_a_period_two_picks_its_alignment() {
        // Frame 1 at 51 Hz, 250 kg: double jump (period 2). Shift the measured angle by 0.1 rad
        // (the simulation then lags the truth by 0.1/θ): the impact offset is that time, and of
        // the two period alignments only one matches.
        let p = Scenario::bundled_with_overrides("frame1", &["m_a=250".into()])
            .unwrap()
            .params;
        let w = window_of(&p, 15.0, 0.4, 3200.0);
        let c = compare(&p, &w, &CompareOptions::default()).unwrap();
        assert_eq!(c.sim.mode, Mode::DoubleJump);
        assert_eq!(c.field.mode, Mode::DoubleJump);
        assert!(c.agreement.rms_error_rel < 1e-5, "{:?}", c.agreement);
        let shift = c.aligned.shift_periods;
        let opts = CompareOptions {
            phase_offset_rad: -0.1,
            ..Default::default()
        };
        let c = compare(&p, &w, &opts).unwrap();
        let expect_ms = 0.1 / p.exciter.omega_rad_s() * 1e3;
        let got = c.agreement.impact_offset_ms.unwrap();
        assert!((got - expect_ms).abs() < 0.02, "{got} vs {expect_ms}");
        assert!(c.agreement.rms_error_rel > 0.01, "{:?}", c.agreement);
        assert_eq!(
            c.aligned.shift_periods % 2,
            shift % 2,
            "the same of the two alignments"
        );
    }

    #[test]
    fn a_different_soil_is_a_mode_mismatch() {
        // Measured on frame 1's soil at 51 Hz and 250 kg (double jump), simulated with a soil
        // half as stiff (k_e 3e7 N/m): a touchdown in every period, no double jump, and the
        // figures say so.
        let p = Scenario::bundled_with_overrides("frame1", &["m_a=250".into()])
            .unwrap()
            .params;
        let w = window_of(&p, 5.0, 0.4, 3200.0);
        let mut other = p;
        other.soil.stiffness_n_per_m = 3e7;
        let c = compare(&other, &w, &CompareOptions::default()).unwrap();
        assert_eq!(c.field.mode, Mode::DoubleJump);
        assert_ne!(c.sim.mode, Mode::DoubleJump);
        assert_eq!(c.modes_equal, Some(false));
        // The modes differ (which alone makes a fit say "not reproduced"); the force error is
        // 6 % of the peak, above the 1 % of a reproduced window.
        assert!(c.agreement.rms_error_rel > 0.05, "{:?}", c.agreement);
    }

    /// Issue 23: a window of 2.6 periods (the CLI's help asks 10 or more) compared the modes,
    /// and the measured one, unclassifiable from so few periods, made them "DIFFERENT".
    #[test]
    fn a_window_too_short_to_classify_compares_its_forces_but_not_its_modes() {
        let p = frame3(1000.0);
        let w = window_of(&p, 7.3, 0.075, 3200.0);
        let c = compare(&frame3(0.0), &w, &CompareOptions::default()).unwrap();
        assert!(
            (c.window_periods - 2.6).abs() < 0.05,
            "{}",
            c.window_periods
        );
        assert_eq!(c.modes_equal, None);
        assert!(c.agreement.rms_error_rel < 1e-3, "{:?}", c.agreement);
        // From 10 periods on the modes are compared.
        let w = window_of(&p, 7.3, 10.2 / 35.0, 3200.0);
        let c = compare(&frame3(0.0), &w, &CompareOptions::default()).unwrap();
        assert_eq!(c.modes_equal, Some(true), "{}", c.window_periods);
    }

    #[test]
    fn bad_windows_say_what_was_expected() {
        let p = frame3(1000.0);
        let mut w = window_of(&p, 2.0, 0.2, 3200.0);
        w.angle_rad[5] = f64::NAN;
        let e = compare(&p, &w, &CompareOptions::default()).unwrap_err();
        assert!(e.to_string().contains("no exciter angle at t ="), "{e}");
        let mut w = window_of(&p, 2.0, 0.2, 3200.0);
        w.freq_hz.pop();
        let e = compare(&p, &w, &CompareOptions::default()).unwrap_err();
        assert!(e.to_string().contains("freq_hz has"), "{e}");
        let w = window_of(&p, 2.0, 0.02, 3200.0);
        let e = compare(&p, &w, &CompareOptions::default()).unwrap_err();
        assert!(e.to_string().contains("exciter periods long"), "{e}");
    }

    #[test]
    fn a_wrong_frequency_input_shows_in_the_exciter_delta_not_in_the_soil_force_alignment() {
        // The measured angle is right, the frequency channel reads 1 % high: F_ex on the measured
        // clock slips by 0.01 x 10.5 periods = 38° over the window, F_ex by angle would not.
        let p = frame3(1000.0);
        let mut w = window_of(&p, 4.0, 0.3, 3200.0);
        let good = compare(&p, &w, &CompareOptions::default()).unwrap();
        for f in &mut w.freq_hz {
            *f *= 1.01;
        }
        let bad = compare(&p, &w, &CompareOptions::default()).unwrap();
        assert!(good.agreement.exciter_rms_delta_rel < 1e-6);
        assert!(
            bad.agreement.exciter_rms_delta_rel > 0.2,
            "{:?}",
            bad.agreement
        );
    }

    #[test]
    fn a_sparse_or_decimated_window_still_unwraps_and_aligns() {
        // 16 s of frame 1 (double jump) thinned to every 35th sample: 10.9 ms between samples,
        // more than half the 19.6 ms period. Unwrapping by frequency keeps every turn.
        let p = Scenario::bundled_with_overrides("frame1", &["m_a=250".into()])
            .unwrap()
            .params;
        let w = window_of(&p, 20.0, 16.0, 3200.0).decimated(35);
        let opts = CompareOptions {
            transient_periods: 1000,
            ..Default::default()
        };
        let a = aligned_force(&p, &w, &opts).unwrap();
        let peak = w.soil_force_n.iter().copied().fold(0.0, f64::max);
        let rms = (a.sse_n2 / w.time_s.len() as f64).sqrt();
        assert!(rms < 1e-3 * peak, "{rms} N of {peak} N");
    }

    #[test]
    fn unwrapping_follows_the_turns() {
        // 1 Hz sampled every 0.75 s: three quarters of a turn between samples, which a plain
        // unwrap (nearest jump) would take for a quarter turn backwards.
        let tau = std::f64::consts::TAU;
        let t: Vec<f64> = (0..8).map(|k| 0.75 * k as f64).collect();
        let truth: Vec<f64> = t.iter().map(|t| tau * t + 0.3).collect();
        let w = FieldWindow {
            angle_rad: truth.iter().map(|a| a.rem_euclid(tau)).collect(),
            time_s: t,
            freq_hz: vec![1.0; 8],
            exciter_force_n: vec![0.0; 8],
            soil_force_n: vec![0.0; 8],
            hold_down_n: None,
        };
        for (u, want) in w.unwrapped_angle_rad().iter().zip(&truth) {
            assert!((u - want).abs() < 1e-9, "{u} vs {want}");
        }
    }
}
