//! Operating modes after Adam (1996): classify the steady state of a run, or of a force signal.
//!
//! The steady state is judged on the stroboscopic (Poincaré) section: the relative state once per
//! exciter period ([`Stroboscope`]). A period `p` is confirmed when, over the last
//! `max(repeats · p, min_window)` samples, every residue class mod `p` stays within `rel_tol` of
//! each component's cycle amplitude: a drift across the window fails this even when neighbouring
//! samples agree, so slowly decaying transients are not taken for periods. Runs go in chunks and
//! stop as soon as a period is confirmed; a run without a period at `max_periods` gets a largest
//! Lyapunov exponent (Benettin), and only a positive one makes it [`Mode::Chaotic`].
//!
//! [`classify_force_signal`] applies the same period test to a sampled soil force alone, for
//! measured recordings.

// Component loops index several fixed-size arrays in step.
#![allow(clippy::needless_range_loop)]

use serde::Serialize;

use crate::model::{EventKind, PlateState, State, STATE_LEN};
use crate::ode::Tolerances;
use crate::params::ModelParams;
use crate::simulate::{
    section_of, EventLog, EventRecord, Observer, PeriodStats, PeriodTotals, SimError, Simulation,
    StepView, Stroboscope, SECTION_LEN,
};

/// An operating mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// The plate never leaves the soil (`min F_b > 0`).
    ContinuousContact,
    /// Period 1 with a flight in every period ("partial uplift").
    PeriodicLossOfContact,
    /// Period 2, one touchdown per two periods: the plate flies through a whole period.
    DoubleJump,
    /// Period 2 with a touchdown in every period and alternating peak force.
    Period2Alternating,
    /// Period `p >= 3`.
    PeriodN,
    /// No period up to `p_max` and a positive largest Lyapunov exponent.
    Chaotic,
    /// No period up to `p_max` and no positive exponent, or still changing at the maximum.
    Unresolved,
    /// The run failed (the cell's error says why).
    Failed,
}

impl Mode {
    /// All modes, in legend order.
    pub const ALL: [Mode; 8] = [
        Mode::ContinuousContact,
        Mode::PeriodicLossOfContact,
        Mode::DoubleJump,
        Mode::Period2Alternating,
        Mode::PeriodN,
        Mode::Chaotic,
        Mode::Unresolved,
        Mode::Failed,
    ];

    /// Snake-case name as written in files.
    pub fn name(self) -> &'static str {
        match self {
            Mode::ContinuousContact => "continuous_contact",
            Mode::PeriodicLossOfContact => "periodic_loss_of_contact",
            Mode::DoubleJump => "double_jump",
            Mode::Period2Alternating => "period2_alternating",
            Mode::PeriodN => "period_n",
            Mode::Chaotic => "chaotic",
            Mode::Unresolved => "unresolved",
            Mode::Failed => "failed",
        }
    }

    /// Human label for legends.
    pub fn label(self) -> &'static str {
        match self {
            Mode::ContinuousContact => "continuous contact",
            Mode::PeriodicLossOfContact => "periodic loss of contact",
            Mode::DoubleJump => "double jump",
            Mode::Period2Alternating => "period-2 alternating",
            Mode::PeriodN => "period-n",
            Mode::Chaotic => "chaotic",
            Mode::Unresolved => "unresolved",
            Mode::Failed => "failed",
        }
    }

    /// Parses [`name`](Self::name).
    pub fn from_name(s: &str) -> Option<Mode> {
        Mode::ALL.into_iter().find(|m| m.name() == s)
    }
}

/// Why a classification stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// A period was confirmed.
    PeriodConfirmed,
    /// `max_periods` reached without a period.
    MaxPeriods,
    /// The simulation failed.
    Error,
}

/// Settings of the steady-state classification. See [`Default`] for the values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ClassifyOptions {
    /// Periods dropped before any sample is taken. Default 100.
    pub transient_periods: u64,
    /// Periods per chunk between period checks. Default 25.
    pub chunk_periods: u64,
    /// Most periods in all (transient included). Default 2000.
    pub max_periods: u64,
    /// Largest period looked for. Default 32.
    pub p_max: usize,
    /// Samples must repeat to this fraction of each component's cycle amplitude. Default 1e-5.
    pub rel_tol: f64,
    /// The window spans at least this many repetitions of the period. Default 3.
    pub repeats: usize,
    /// ... and at least this many samples. Default 24.
    pub min_window: usize,
    /// Periods of Lyapunov estimation for cells without a period (0 = none). Default 300.
    pub lyapunov_periods: u64,
    /// Initial separation of the Lyapunov partner, relative to the component scales. Default 1e-7.
    pub lyapunov_d0: f64,
    /// An exponent above this, 1/s, counts as positive. Default 0.5 (well above the estimate's
    /// noise over 300 periods).
    pub lyapunov_threshold_per_s: f64,
}

impl Default for ClassifyOptions {
    fn default() -> Self {
        Self {
            transient_periods: 100,
            chunk_periods: 25,
            max_periods: 2000,
            p_max: 32,
            rel_tol: 1e-5,
            repeats: 3,
            min_window: 24,
            lyapunov_periods: 300,
            lyapunov_d0: 1e-7,
            lyapunov_threshold_per_s: 0.5,
        }
    }
}

impl ClassifyOptions {
    /// Samples needed to test period `p`.
    pub fn window(&self, p: usize) -> usize {
        (self.repeats * p).max(self.min_window)
    }
}

/// How far `samples` are from period `p`: the largest span of a residue class mod `p` over the
/// last `opts.window(p)` samples, relative to the component scale (`NaN` counts as infinite).
/// `None` when there are too few samples.
pub fn period_residual<const K: usize>(
    samples: &[[f64; K]],
    scale: &[f64; K],
    p: usize,
    opts: &ClassifyOptions,
) -> Option<f64> {
    let n = samples.len();
    let w = opts.window(p);
    if w > n || p == 0 {
        return None;
    }
    let win = &samples[n - w..];
    let mut worst: f64 = 0.0;
    for c in 0..p {
        for i in 0..K {
            let mut lo = f64::INFINITY;
            let mut hi = f64::NEG_INFINITY;
            for x in win.iter().skip(c).step_by(p) {
                lo = lo.min(x[i]);
                hi = hi.max(x[i]);
            }
            let r = (hi - lo) / scale[i];
            // NaN (a gap or a blown-up run) never passes.
            worst = if r.is_nan() {
                f64::INFINITY
            } else {
                worst.max(r)
            };
        }
    }
    Some(worst)
}

/// The smallest period `p <= p_max` of `samples` (oldest first): over the last
/// `opts.window(p)` samples each residue class mod `p` spans less than `rel_tol · scale[i]` in
/// every component `i`, **and** every proper divisor `d` of `p` fails clearly (residual above
/// `DIVISOR_MARGIN · rel_tol`). A divisor that fails only narrowly means the sequence is still
/// converging onto period `d` (a decaying oscillation whose phase nearly returns after `p`
/// periods passes the test at `p` first): then no period is reported yet. `None` when no `p`
/// passes, the answer is not yet clear, or there are too few samples for the `p` that could.
pub fn detect_period<const K: usize>(
    samples: &[[f64; K]],
    scale: &[f64; K],
    opts: &ClassifyOptions,
) -> Option<usize> {
    let mut residual = vec![f64::NAN; opts.p_max + 1];
    for p in 1..=opts.p_max {
        let r = period_residual(samples, scale, p, opts)?;
        residual[p] = r;
        if r <= opts.rel_tol {
            // 100 tolerances for a simulation (1e-3 of the scale); for a noisy signal, whose
            // tolerance is per cent, at most half the scale (or twice the tolerance).
            let margin = (DIVISOR_MARGIN * opts.rel_tol).min(0.5f64.max(2.0 * opts.rel_tol));
            let clear = (1..p).filter(|d| p % d == 0).all(|d| residual[d] > margin);
            return clear.then_some(p);
        }
    }
    None
}

/// A proper divisor of a detected period must miss by more than this many tolerances.
pub const DIVISOR_MARGIN: f64 = 100.0;

/// Figures and verdict of one steady state.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Classification {
    /// The mode.
    pub mode: Mode,
    /// Period in exciter periods, when one was confirmed.
    pub period: Option<u32>,
    /// Touchdowns per `period` exciter periods (per one period when none was found).
    pub touchdowns: Option<u32>,
    /// Largest soil force over the steady-state window, N.
    pub peak_force_n: f64,
    /// Mean of the force maxima (force-peak events; per-period maxima on elastic soil), N.
    pub mean_peak_force_n: f64,
    /// Smallest soil force, N (0 with any flight).
    pub min_force_n: f64,
    /// Share of time in contact.
    pub contact_fraction: f64,
    /// Peak-to-peak of the plate relative to the plastic surface (`z1 - z_p`), m.
    pub plate_p2p_m: f64,
    /// Peak-to-peak of the frame relative to the plastic surface (`z2 - z_p`), m.
    pub frame_p2p_m: f64,
    /// Plastic settlement rate, m/s.
    pub settlement_rate_m_s: f64,
    /// Energy into the soil per second, W.
    pub soil_power_w: f64,
    /// Energy into the soil per exciter period, J.
    pub soil_energy_per_period_j: f64,
    /// Mean drive power: the exciter's work on the plate `∫ -F_ex z1' dt` per second, W (what
    /// the hydraulic motor delivers to keep the unbalance at constant speed, losses aside).
    pub exciter_power_w: f64,
    /// Largest Lyapunov exponent, 1/s (computed for cells without a period).
    pub lyapunov_per_s: Option<f64>,
    /// Exciter periods simulated (transient included).
    pub periods_run: u64,
    /// Accepted integrator steps.
    pub steps: u64,
    /// Events located.
    pub events: u64,
    /// Why it stopped.
    pub stop: StopReason,
    /// The error of a failed run.
    pub error: Option<String>,
}

impl Classification {
    /// A failed cell with its error.
    pub fn failed(error: String) -> Self {
        Self {
            mode: Mode::Failed,
            period: None,
            touchdowns: None,
            peak_force_n: f64::NAN,
            mean_peak_force_n: f64::NAN,
            min_force_n: f64::NAN,
            contact_fraction: f64::NAN,
            plate_p2p_m: f64::NAN,
            frame_p2p_m: f64::NAN,
            settlement_rate_m_s: f64::NAN,
            soil_power_w: f64::NAN,
            soil_energy_per_period_j: f64::NAN,
            exciter_power_w: f64::NAN,
            lyapunov_per_s: None,
            periods_run: 0,
            steps: 0,
            events: 0,
            stop: StopReason::Error,
            error: Some(error),
        }
    }
}

/// Cycle range of the section components and of `z2 - z_p` over a stretch of a run.
#[derive(Debug, Clone, Copy)]
struct Ranges {
    lo: [f64; SECTION_LEN + 1],
    hi: [f64; SECTION_LEN + 1],
}

impl Default for Ranges {
    fn default() -> Self {
        Self {
            lo: [f64::INFINITY; SECTION_LEN + 1],
            hi: [f64::NEG_INFINITY; SECTION_LEN + 1],
        }
    }
}

impl Ranges {
    fn add(&mut self, s: &PlateState) {
        self.add_section((section_of(s), s.z2_m - s.z_p_m));
    }

    fn add_section(&mut self, (x, f): ([f64; SECTION_LEN], f64)) {
        for i in 0..SECTION_LEN {
            self.lo[i] = self.lo[i].min(x[i]);
            self.hi[i] = self.hi[i].max(x[i]);
        }
        self.lo[SECTION_LEN] = self.lo[SECTION_LEN].min(f);
        self.hi[SECTION_LEN] = self.hi[SECTION_LEN].max(f);
    }

    fn span(&self, i: usize) -> f64 {
        (self.hi[i] - self.lo[i]).max(0.0)
    }
}

impl Observer for Ranges {
    fn on_step(&mut self, step: &StepView<'_>) {
        self.add_section(step.section_at(step.t_end_s));
    }
    fn on_event(&mut self, _e: &EventRecord, b: &PlateState, a: &PlateState) {
        self.add(b);
        self.add(a);
    }
}

/// Floors of the component scales, so a component that does not move (the gap in continuous
/// contact) cannot make the test impossible: `[m, m/s, m/s, N, m, m]`, the force floor
/// relative to the static weight.
fn scale_floor(static_weight_n: f64) -> [f64; SECTION_LEN] {
    [1e-7, 1e-5, 1e-5, 1e-6 * static_weight_n, 1e-7, 1e-7]
}

/// Classifies the steady state of `params` from MODEL.md's default initial state.
pub fn classify(params: &ModelParams, tol: Tolerances, opts: &ClassifyOptions) -> Classification {
    match Simulation::new(params, tol) {
        Ok(mut sim) => classify_run(&mut sim, opts),
        Err(e) => Classification::failed(e.to_string()),
    }
}

/// Classifies the steady state reached by continuing `sim` (which must stand on a period
/// boundary). On return `sim` stands at the end of the classified stretch, so a sweep can start
/// its next cell from there.
pub fn classify_run(sim: &mut Simulation, opts: &ClassifyOptions) -> Classification {
    match classify_inner(sim, opts) {
        Ok(c) => c,
        Err(e) => {
            let mut c = Classification::failed(e.to_string());
            let counts = sim.counts();
            c.periods_run = counts.periods;
            c.steps = counts.steps;
            c.events = counts.events();
            c
        }
    }
}

fn classify_inner(
    sim: &mut Simulation,
    opts: &ClassifyOptions,
) -> Result<Classification, SimError> {
    let start = sim.counts();
    let weight = sim.model().params().total_weight_n();
    let floor = scale_floor(weight);
    sim.run_periods(opts.transient_periods.min(opts.max_periods), &mut ())?;
    let keep = opts.window(opts.p_max) + opts.p_max;
    let mut strobe = Stroboscope::default();
    // Per-chunk figures; the last chunks are kept for the steady-state window.
    let mut periods = PeriodStats::default();
    let mut log = EventLog::default();
    let mut ranges = Ranges::default();
    let mut found = None;
    let mut candidate = None;
    let mut run = opts.transient_periods.min(opts.max_periods);
    while run < opts.max_periods {
        let n = opts.chunk_periods.max(1).min(opts.max_periods - run);
        let mut chunk_ranges = Ranges::default();
        sim.run_periods(
            n,
            &mut (&mut strobe, &mut periods, &mut log, &mut chunk_ranges),
        )?;
        run += n;
        ranges = chunk_ranges;
        if strobe.samples.len() > keep {
            strobe.samples.drain(..strobe.samples.len() - keep);
        }
        let samples: Vec<[f64; SECTION_LEN]> = strobe.samples.iter().map(|s| s.1).collect();
        let mut scale = [0.0; SECTION_LEN];
        for i in 0..SECTION_LEN {
            scale[i] = ranges.span(i).max(floor[i]);
        }
        // A period counts once two consecutive checks agree on it.
        let p = detect_period(&samples, &scale, opts);
        if p.is_some() && p == candidate {
            found = p;
            break;
        }
        candidate = p;
    }
    let counts = sim.counts();
    let window = match found {
        Some(p) => opts.window(p).div_ceil(p) * p,
        None => opts.chunk_periods.max(1) as usize,
    };
    let figs = periods.periods();
    let figs = &figs[figs.len().saturating_sub(window)..];
    let t_from = figs.first().map(|f| f.t_start_s).unwrap_or(0.0);
    let peaks: Vec<f64> = log
        .events
        .iter()
        .filter(|e| e.t_s >= t_from && e.kind == EventKind::ForcePeak)
        .map(|e| e.force_before_n)
        .collect();
    let totals = PeriodTotals::of(figs);
    let (total_s, min, touch_total) = (totals.duration_s, totals.min_force_n, totals.touchdowns);
    let mean_peak = if peaks.is_empty() {
        PeriodTotals::mean_period_peak_n(figs)
    } else {
        peaks.iter().sum::<f64>() / peaks.len() as f64
    };
    let (mode, period, touchdowns, lyap, stop) = match found {
        Some(p) => {
            let td = PeriodTotals::of(&figs[figs.len() - p..]).touchdowns;
            let mode = if min > 0.0 && touch_total == 0 {
                Mode::ContinuousContact
            } else {
                match p {
                    1 => Mode::PeriodicLossOfContact,
                    2 if td < 2 => Mode::DoubleJump,
                    2 => Mode::Period2Alternating,
                    _ => Mode::PeriodN,
                }
            };
            (
                mode,
                Some(p as u32),
                Some(td),
                None,
                StopReason::PeriodConfirmed,
            )
        }
        None => {
            let mut scale = [0.0; SECTION_LEN];
            for i in 0..SECTION_LEN {
                scale[i] = ranges.span(i).max(floor[i]);
            }
            let lyap = if opts.lyapunov_periods > 0 {
                Some(lyapunov(sim, &scale, opts)?)
            } else {
                None
            };
            let mode = match lyap {
                Some(l) if l > opts.lyapunov_threshold_per_s => Mode::Chaotic,
                _ => Mode::Unresolved,
            };
            let td = (touch_total as f64 / figs.len().max(1) as f64).round() as u32;
            (mode, None, Some(td), lyap, StopReason::MaxPeriods)
        }
    };
    Ok(Classification {
        mode,
        period,
        touchdowns,
        peak_force_n: totals.peak_force_n,
        mean_peak_force_n: mean_peak,
        min_force_n: min,
        contact_fraction: totals.contact_fraction(),
        plate_p2p_m: ranges.span(4),
        frame_p2p_m: ranges.span(SECTION_LEN),
        settlement_rate_m_s: totals.plastic_settlement_m / total_s,
        soil_power_w: totals.soil_energy_j / total_s,
        soil_energy_per_period_j: totals.soil_energy_j / figs.len().max(1) as f64,
        exciter_power_w: totals.exciter_energy_j / total_s,
        lyapunov_per_s: lyap,
        periods_run: counts.periods - start.periods,
        steps: counts.steps - start.steps,
        events: counts.events() - start.events(),
        stop,
        error: None,
    })
}

/// Largest Lyapunov exponent, 1/s, by Benettin's method: a partner run displaced by `d0` (in
/// the scaled section norm) through the same event logic, renormalised at every period boundary
/// where both stand in the same soil phase. `sim` advances by `lyapunov_periods`.
pub fn lyapunov(
    sim: &mut Simulation,
    scale: &[f64; SECTION_LEN],
    opts: &ClassifyOptions,
) -> Result<f64, SimError> {
    let d0 = opts.lyapunov_d0;
    let mut partner = sim.clone();
    let (mut y, phase) = partner.raw_state();
    // Displace the plate velocity by d0 of its scale.
    y[crate::model::idx::V1] += d0 * scale[1];
    partner.set_state(y, phase)?;
    let mut sum_log = 0.0;
    let mut counted = 0u64;
    for _ in 0..opts.lyapunov_periods {
        sim.run_periods(1, &mut ())?;
        partner.run_periods(1, &mut ())?;
        let a = section_of(&sim.state());
        let b = section_of(&partner.state());
        let d = scaled_distance(&a, &b, scale);
        let (ya, pa) = sim.raw_state();
        let (yb, pb) = partner.raw_state();
        if pa == pb && d > 0.0 && d.is_finite() {
            sum_log += (d / d0).ln();
            counted += 1;
            let s = d0 / d;
            let mut y = [0.0; STATE_LEN];
            for i in 0..STATE_LEN {
                y[i] = ya[i] + s * (yb[i] - ya[i]);
            }
            partner.set_state(y, pa)?;
        } else if d == 0.0 {
            // The partner fell onto the reference: restart it.
            let mut y: State = ya;
            y[crate::model::idx::V1] += d0 * scale[1];
            partner.set_state(y, pa)?;
        }
    }
    let span = sim.period_s() * opts.lyapunov_periods as f64;
    Ok(if counted == 0 {
        f64::NAN
    } else {
        sum_log / span
    })
}

fn scaled_distance(
    a: &[f64; SECTION_LEN],
    b: &[f64; SECTION_LEN],
    scale: &[f64; SECTION_LEN],
) -> f64 {
    let mut s = 0.0;
    for i in 0..SECTION_LEN {
        let r = (a[i] - b[i]) / scale[i];
        s += r * r;
    }
    s.sqrt()
}

/// The phase, as a fraction of a period, in the middle of the longest circular run of the
/// least-populated bins of `hist`: as far as possible from the edges of any contact (cutting
/// next to an impact would let the sampling jitter of its steep front into the neighbouring
/// period's peak).
fn quietest_phase(hist: &[usize]) -> f64 {
    let n = hist.len();
    let Some(&least) = hist.iter().min() else {
        return 0.0;
    };
    if hist.iter().all(|&h| h == least) {
        return 0.0;
    }
    // Start scanning after a bin above the minimum, so that no run wraps past the scan's end.
    let start = (0..n).find(|&b| hist[b] > least).unwrap_or(0) + 1;
    let (mut best, mut run, mut best_mid) = (0usize, 0usize, 0.0);
    for j in 0..n {
        let b = (start + j) % n;
        if hist[b] == least {
            run += 1;
            if run > best {
                best = run;
                // The run covers bins b+1-run ..= b; its middle, as a phase:
                best_mid = (b + 1) as f64 - run as f64 / 2.0;
            }
        } else {
            run = 0;
        }
    }
    (best_mid / n as f64).rem_euclid(1.0)
}

/// Period and touchdowns of a sampled soil-force signal (simulated or measured).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ForceSignalClass {
    /// The mode (only the force-derivable labels: never chaotic, since no exponent is known).
    pub mode: Mode,
    /// Period in exciter periods, if one repeats.
    pub period: Option<u32>,
    /// Touchdowns per `period` periods (per period when none).
    pub touchdowns: Option<u32>,
    /// Exciter periods in the signal.
    pub periods: usize,
}

/// Classifies a soil-force signal `f_b_n` on `time_s` with exciter period `period_s`, starting at
/// `t0_s` (an exciter-angle reference, e.g. a zero of the exciter phase). The periods are cut at
/// the exciter phase where contact is rarest (so an impact is never split between two periods),
/// and each period is described by its peak force, its contact fraction (time above
/// `contact_threshold_n`) and its touchdowns (rises through the threshold); the period test runs
/// on these descriptors with tolerance `rel_tol` (of the peak-force range, and absolute on the
/// contact fraction and touchdowns). Descriptors, unlike the force at fixed phases, do not care
/// about the sub-millisecond jitter of real impacts: `1e-4` suits a simulation, a measurement
/// needs some per cent.
pub fn classify_force_signal(
    time_s: &[f64],
    f_b_n: &[f64],
    t0_s: f64,
    period_s: f64,
    contact_threshold_n: f64,
    rel_tol: f64,
    p_max: usize,
) -> ForceSignalClass {
    // Cut the periods where contact is rarest, so that no impact straddles a boundary (its tail
    // would count as the next period's peak): shift t0 to the start of the exciter-phase bin
    // with the fewest contact samples.
    const BINS: usize = 32;
    let mut hist = [0usize; BINS];
    for (t, f) in time_s.iter().zip(f_b_n) {
        if *f > contact_threshold_n {
            let ph = ((t - t0_s) / period_s).rem_euclid(1.0);
            hist[((ph * BINS as f64) as usize).min(BINS - 1)] += 1;
        }
    }
    let quiet = quietest_phase(&hist);
    let t0_s = t0_s + quiet * period_s;
    let n_periods = if time_s.is_empty() {
        0
    } else {
        // A signal ending on a period boundary holds that period (to 1e-9 of a period).
        (((time_s[time_s.len() - 1] - t0_s) / period_s + 1e-9)
            .floor()
            .max(0.0)) as usize
    };
    // [peak force, contact fraction, touchdowns] per period.
    let mut desc = vec![[f64::NEG_INFINITY, 0.0, 0.0]; n_periods];
    let mut samples = vec![0usize; n_periods];
    for w in 0..time_s.len() {
        let k = ((time_s[w] - t0_s) / period_s + 1e-9).floor();
        if k < 0.0 || k as usize >= n_periods || !f_b_n[w].is_finite() {
            continue;
        }
        let d = &mut desc[k as usize];
        d[0] = d[0].max(f_b_n[w]);
        samples[k as usize] += 1;
        if f_b_n[w] > contact_threshold_n {
            d[1] += 1.0;
            if w > 0 && f_b_n[w - 1] <= contact_threshold_n {
                d[2] += 1.0;
            }
        }
    }
    for (d, &n) in desc.iter_mut().zip(&samples) {
        d[1] /= n.max(1) as f64;
    }
    let lo = f_b_n
        .iter()
        .copied()
        .filter(|x| x.is_finite())
        .fold(f64::INFINITY, f64::min);
    let hi = f_b_n
        .iter()
        .copied()
        .filter(|x| x.is_finite())
        .fold(f64::NEG_INFINITY, f64::max);
    let range = (hi - lo).max(f64::MIN_POSITIVE);
    let opts = ClassifyOptions {
        p_max,
        rel_tol,
        repeats: 3,
        min_window: 6,
        ..Default::default()
    };
    // Touchdowns are integers: a tolerance below one keeps them exact.
    let period = detect_period(&desc, &[range, 1.0, 1.0], &opts);
    let flies = lo <= contact_threshold_n;
    let td = |from: usize| desc[from..].iter().map(|d| d[2]).sum::<f64>().round() as u32;
    let (mode, touchdowns) = match period {
        Some(p) => {
            let t = td(n_periods - p);
            let mode = if !flies {
                Mode::ContinuousContact
            } else {
                match p {
                    1 => Mode::PeriodicLossOfContact,
                    2 if t < 2 => Mode::DoubleJump,
                    2 => Mode::Period2Alternating,
                    _ => Mode::PeriodN,
                }
            };
            (mode, Some(t))
        }
        None if n_periods == 0 => (Mode::Unresolved, None),
        None => {
            let t = (td(0) as f64 / n_periods as f64).round() as u32;
            (
                if flies {
                    Mode::Unresolved
                } else {
                    Mode::ContinuousContact
                },
                Some(t),
            )
        }
    };
    ForceSignalClass {
        mode,
        period: period.map(|p| p as u32),
        touchdowns,
        periods: n_periods,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Exciter, Load, LoadMode, Machine, Soil};

    fn opts() -> ClassifyOptions {
        ClassifyOptions::default()
    }

    #[test]
    fn the_cut_goes_to_the_middle_of_the_longest_quiet_run_even_across_the_wrap() {
        // Equal bins: the start.
        assert_eq!(quietest_phase(&[3, 3, 3, 3]), 0.0);
        // Contact in bins 2..=3 of 8: the quiet run is 4..=7 then 0..=1 (across the wrap), from
        // phase 4/8 to 10/8; its middle is 7/8.
        let ph = quietest_phase(&[0, 0, 5, 9, 0, 0, 0, 0]);
        assert!((ph - 7.0 / 8.0).abs() < 1e-12, "{ph}");
        // Contact in bins 0 and 5 of 8: runs 1..=4 (4 bins) and 6..=7 (2): middle of 1..=4 is 3/8.
        let ph = quietest_phase(&[4, 0, 0, 0, 0, 1, 0, 0]);
        assert!((ph - 3.0 / 8.0).abs() < 1e-12, "{ph}");
        // The least-populated bins need not be empty.
        let ph = quietest_phase(&[9, 2, 2, 9, 9, 9, 9, 9]);
        assert!((ph - 2.0 / 8.0).abs() < 1e-12, "{ph}");
    }

    #[test]
    fn constructed_period_two_is_period_two() {
        let s: Vec<[f64; 2]> = (0..60)
            .map(|k| if k % 2 == 0 { [1.0, 0.0] } else { [-1.0, 0.5] })
            .collect();
        assert_eq!(detect_period(&s, &[2.0, 0.5], &opts()), Some(2));
    }

    #[test]
    fn period_nine_and_twelve_are_found_not_their_multiples() {
        for p in [9usize, 12, 32] {
            let s: Vec<[f64; 1]> = (0..200).map(|k| [((k % p) as f64).sin()]).collect();
            assert_eq!(detect_period(&s, &[2.0], &opts()), Some(p));
        }
    }

    #[test]
    fn decaying_rotation_is_not_taken_for_its_near_return_period() {
        // A period-1 orbit plus a transient rotating by 2π/7 per period and decaying slowly:
        // after 7 periods the phase returns and only the decay remains, which is below the
        // tolerance at lag 7 while lag 1 misses narrowly. That is not a period-7 orbit.
        let s: Vec<[f64; 1]> = (0..60)
            .map(|k| {
                let k = k as f64;
                [1.0 + 3e-5 * 0.9995f64.powf(k) * (std::f64::consts::TAU * k / 7.0).cos()]
            })
            .collect();
        let o = opts();
        assert!(period_residual(&s, &[1.0], 7, &o).unwrap() < o.rel_tol);
        assert!(period_residual(&s, &[1.0], 1, &o).unwrap() > o.rel_tol);
        assert_eq!(detect_period(&s, &[1.0], &o), None);
    }

    #[test]
    fn random_sequence_is_not_periodic() {
        // xorshift: deterministic, no dependency.
        let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
        let s: Vec<[f64; 3]> = (0..400)
            .map(|_| {
                let mut v = [0.0; 3];
                for c in v.iter_mut() {
                    x ^= x << 13;
                    x ^= x >> 7;
                    x ^= x << 17;
                    *c = (x >> 11) as f64 / (1u64 << 53) as f64;
                }
                v
            })
            .collect();
        assert_eq!(detect_period(&s, &[1.0; 3], &opts()), None);
    }

    #[test]
    fn slow_drift_is_not_a_period_even_when_neighbours_agree() {
        // Period-1 samples decaying as 0.999^k: neighbours differ by 1e-3 of the deviation, but
        // the residue class drifts across the window.
        let s: Vec<[f64; 1]> = (0..100).map(|k| [1.0 + 0.05 * 0.999f64.powi(k)]).collect();
        assert_eq!(
            detect_period(
                &s,
                &[1.0],
                &ClassifyOptions {
                    rel_tol: 1e-4,
                    ..opts()
                }
            ),
            None
        );
    }

    fn linear_contact() -> ModelParams {
        ModelParams {
            machine: Machine::WBB_530,
            soil: Soil {
                stiffness_n_per_m: 8e7,
                damping_ns_per_m: 2e5,
                plastic_stiffness_n_per_m: None,
            },
            load: Load {
                added_mass_kg: 3000.0,
                mode: LoadMode::Mass,
            },
            exciter: Exciter {
                freq_hz: 30.0,
                phase_rad: 0.0,
            },
        }
    }

    #[test]
    fn linear_continuous_contact_cell_is_continuous_contact() {
        let c = classify(&linear_contact(), Tolerances::default(), &opts());
        assert_eq!(c.mode, Mode::ContinuousContact, "{c:?}");
        assert_eq!(c.period, Some(1));
        assert_eq!(c.touchdowns, Some(0));
        assert!(c.min_force_n > 0.0 && c.contact_fraction == 1.0);
        assert!(c.periods_run < 2000, "stopped early: {}", c.periods_run);
        assert_eq!(c.settlement_rate_m_s, 0.0);
    }

    #[test]
    fn force_signal_of_a_double_jump_is_period_two_with_one_touchdown() {
        // A half-sine spike every other period, zero otherwise.
        let t: Vec<f64> = (0..20_000).map(|i| i as f64 * 1e-4).collect();
        let period = 0.02;
        let f: Vec<f64> = t
            .iter()
            .map(|&t| {
                let ph = (t / period) % 2.0;
                if ph < 0.3 {
                    5e4 * (std::f64::consts::PI * ph / 0.3).sin()
                } else {
                    0.0
                }
            })
            .collect();
        let c = classify_force_signal(&t, &f, 0.0, period, 100.0, 1e-3, 32);
        assert_eq!(c.period, Some(2), "{c:?}");
        assert_eq!(c.touchdowns, Some(1));
        assert_eq!(c.mode, Mode::DoubleJump);
    }
}
