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

use serde::{Deserialize, Serialize};

use crate::model::{EventKind, PlateState, State, STATE_LEN};
use crate::ode::Tolerances;
use crate::orbits::shooting::{
    shoot_counted, Multiplier, PeriodicOrbit, Reduced, Section, ShootingOptions,
};
use crate::scenario::params::ModelParams;
use crate::simulate::{
    section_of, EventLog, EventRecord, Observer, PeriodStats, PeriodTotals, SimError, Simulation,
    StepView, Stroboscope, SECTION_LEN,
};

/// An operating mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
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
    /// No stable orbit, an unstable one whose leading multipliers are a complex pair outside
    /// the unit circle, and a zero Lyapunov exponent: a torus after a Neimark–Sacker point.
    QuasiPeriodic,
    /// No period up to `p_max` and no positive exponent, or still changing at the maximum
    /// (the cell's note says why).
    Unresolved,
    /// The run failed (the cell's error says why).
    Failed,
}

impl Mode {
    /// All modes, in legend order.
    pub const ALL: [Mode; 9] = [
        Mode::ContinuousContact,
        Mode::PeriodicLossOfContact,
        Mode::DoubleJump,
        Mode::Period2Alternating,
        Mode::PeriodN,
        Mode::Chaotic,
        Mode::QuasiPeriodic,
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
            Mode::QuasiPeriodic => "quasi_periodic",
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
            Mode::QuasiPeriodic => "quasi-periodic",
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
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum StopReason {
    /// Newton's method found a stable periodic orbit that the run goes to.
    OrbitConverged,
    /// A period was confirmed by long time stepping.
    PeriodConfirmed,
    /// `max_periods` reached without a period.
    MaxPeriods,
    /// Stopped early: no recurrence after `early_chaos_periods` and a clearly positive exponent.
    ClearlyChaotic,
    /// The simulation failed.
    Error,
}

impl StopReason {
    /// Snake-case name, as written in files.
    pub fn name(self) -> &'static str {
        match self {
            StopReason::OrbitConverged => "orbit_converged",
            StopReason::PeriodConfirmed => "period_confirmed",
            StopReason::MaxPeriods => "max_periods",
            StopReason::ClearlyChaotic => "clearly_chaotic",
            StopReason::Error => "error",
        }
    }
}

/// Settings of the steady-state classification. See [`Default`] for the values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ClassifyOptions {
    /// Periods dropped before the long-time-stepping classification takes any sample (the
    /// recurrence test, the Lyapunov exponent, the figures of a cell without an orbit).
    /// Default 100.
    pub transient_periods: u64,
    /// Periods run before the first look for a periodic orbit (at most `transient_periods`).
    /// It can start before the transient is over: an orbit is taken only when the run follows
    /// its linearisation and its figures are the orbit's own, so a transient that has not died
    /// yet cannot enter them. Default 30.
    pub search_after_periods: u64,
    /// Periods per chunk between period checks. Default 25.
    pub chunk_periods: u64,
    /// Most periods of the run from rest (transient included) before a cell without an orbit is
    /// decided by its Lyapunov exponent. Default 2000. Not the cell's whole budget: the
    /// exponent's own window (`lyapunov_periods`, growing up to `lyapunov_max_periods` while
    /// inconclusive, for the run and again for its partner) and Newton's attempts
    /// (`max_shooting_periods`)
    /// come on top; [`Classification::periods_run`] says what a cell took.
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
    /// An exponent must lie above this, 1/s, to count as positive. Default 0.
    pub lyapunov_threshold_per_s: f64,
    /// ... and above this many of its standard errors. Default 2.
    pub lyapunov_sigmas: f64,
    /// An exponent within `lyapunov_sigmas` errors of 0 counts as zero (a torus) when its error
    /// is at most this, 1/s (and the window stops growing). Default 0.1.
    pub lyapunov_zero_per_s: f64,
    /// While the exponent is neither positive, zero nor negative beyond its error (and, where the
    /// stroboscopic points lie on a closed curve, while it is positive beyond `lyapunov_sigmas`
    /// errors but not one more), its window grows by `lyapunov_periods` up to this many periods.
    /// Default 20000.
    pub lyapunov_max_periods: u64,
    /// After this many periods without a near recurrence, a clearly positive exponent (beyond
    /// `lyapunov_sigmas + 1` errors over `lyapunov_periods`) labels the cell chaotic without
    /// waiting for `max_periods` (0: never early). Default 500.
    pub early_chaos_periods: u64,
    /// Periods run after the transient before the first look for an orbit. Default 8.
    pub probe_periods: u64,
    /// Samples `p` periods apart that agree to this fraction of the scale make `p` a candidate
    /// for Newton's method. Default 0.05.
    pub loose_tol: f64,
    /// Most Newton attempts per cell (0: long time stepping only). Default 6.
    pub max_shooting_attempts: u32,
    /// No new Newton attempt once the attempts of a cell have integrated this many periods.
    /// Default 600.
    pub max_shooting_periods: u64,
    /// Newton's settings.
    pub shooting: ShootingOptions,
}

impl Default for ClassifyOptions {
    fn default() -> Self {
        Self {
            transient_periods: 100,
            search_after_periods: 30,
            chunk_periods: 25,
            max_periods: 2000,
            p_max: 32,
            rel_tol: 1e-5,
            repeats: 3,
            min_window: 24,
            lyapunov_periods: 300,
            lyapunov_d0: 1e-7,
            lyapunov_threshold_per_s: 0.0,
            lyapunov_sigmas: 2.0,
            lyapunov_zero_per_s: 0.1,
            lyapunov_max_periods: 20000,
            early_chaos_periods: 500,
            probe_periods: 8,
            loose_tol: 0.05,
            max_shooting_attempts: 6,
            max_shooting_periods: 600,
            shooting: ShootingOptions::default(),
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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Classification {
    /// The mode.
    pub mode: Mode,
    /// Period in exciter periods, when one was confirmed.
    pub period: Option<u32>,
    /// Touchdowns per `period` exciter periods (per one period when none was found).
    pub touchdowns: Option<u32>,
    /// Largest soil force over the steady-state window, N.
    #[serde(with = "crate::serde_float")]
    pub peak_force_n: f64,
    /// Mean of the force maxima (force-peak events; per-period maxima on elastic soil), N.
    #[serde(with = "crate::serde_float")]
    pub mean_peak_force_n: f64,
    /// Smallest soil force, N (0 with any flight).
    #[serde(with = "crate::serde_float")]
    pub min_force_n: f64,
    /// Share of time in contact.
    #[serde(with = "crate::serde_float")]
    pub contact_fraction: f64,
    /// Peak-to-peak of the plate relative to the plastic surface (`z1 - z_p`), m. Of a periodic
    /// orbit found by Newton (`stop` `orbit_converged`), the orbit's own, crests between the
    /// integrator's steps located on its dense output; otherwise over the last stretch run, at
    /// the steps' ends and events (short by up to 2e-3 of the amplitude at 50 steps per period).
    #[serde(with = "crate::serde_float")]
    pub plate_p2p_m: f64,
    /// Peak-to-peak of the frame relative to the plastic surface (`z2 - z_p`), m, found as
    /// `plate_p2p_m` is.
    #[serde(with = "crate::serde_float")]
    pub frame_p2p_m: f64,
    /// Plastic settlement rate, m/s.
    #[serde(with = "crate::serde_float")]
    pub settlement_rate_m_s: f64,
    /// Energy into the soil per second, W.
    #[serde(with = "crate::serde_float")]
    pub soil_power_w: f64,
    /// Energy into the soil per exciter period, J.
    #[serde(with = "crate::serde_float")]
    pub soil_energy_per_period_j: f64,
    /// Mean drive power: the exciter's work on the plate `∫ -F_ex z1' dt` per second, W (what
    /// the hydraulic motor delivers to keep the unbalance at constant speed, losses aside).
    #[serde(with = "crate::serde_float")]
    pub exciter_power_w: f64,
    /// Largest Lyapunov exponent, 1/s (computed for cells without a period).
    #[serde(with = "crate::serde_float::option")]
    pub lyapunov_per_s: Option<f64>,
    /// Standard error of `lyapunov_per_s`, 1/s.
    #[serde(with = "crate::serde_float::option")]
    pub lyapunov_error_per_s: Option<f64>,
    /// Modulus of the leading Floquet multiplier of the orbit (below 1: stable; the closer to
    /// 1, the slower a disturbance dies out).
    #[serde(with = "crate::serde_float::option")]
    pub multiplier_modulus: Option<f64>,
    /// Argument of the leading multiplier, degrees: 0 real positive (a fold approaches), 180
    /// real negative (a period doubling approaches), between: a torus approaches.
    #[serde(with = "crate::serde_float::option")]
    pub multiplier_arg_deg: Option<f64>,
    /// Newton iterations of the orbit search, all attempts.
    pub newton_iterations: u32,
    /// Exciter periods integrated: transient, time stepping, the Lyapunov exponent's window
    /// and Newton's trial runs (the exponent's partner run, as long as its window, is not
    /// counted).
    pub periods_run: u64,
    /// Accepted integrator steps.
    pub steps: u64,
    /// Events located.
    pub events: u64,
    /// Why it stopped.
    pub stop: StopReason,
    /// How the label was decided, where it was not by a converged orbit (why a cell is
    /// unresolved, the exponent of a chaotic one).
    pub note: Option<String>,
    /// The error of a failed run.
    pub error: Option<String>,
}

impl Classification {
    /// A failed cell with its error.
    pub fn failed(error: String) -> Self {
        Self {
            error: Some(error),
            ..Self::empty(Mode::Failed, StopReason::Error)
        }
    }

    /// No figures yet: every number NaN, every option `None`, every count 0.
    fn empty(mode: Mode, stop: StopReason) -> Self {
        Self {
            mode,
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
            lyapunov_error_per_s: None,
            multiplier_modulus: None,
            multiplier_arg_deg: None,
            newton_iterations: 0,
            periods_run: 0,
            steps: 0,
            events: 0,
            stop,
            note: None,
            error: None,
        }
    }

    /// The figures of a classification, in the order of [`Classification::FIGURES`]: one list for
    /// every table that shows them (a new figure is one edit here).
    pub fn figures(&self) -> [Figure<'_>; FIGURE_COUNT] {
        use Figure::{Count, Float, OptFloat, Text};
        [
            Text(self.mode.name()),
            Count(self.period.map(u64::from)),
            Count(self.touchdowns.map(u64::from)),
            Float(self.peak_force_n),
            Float(self.mean_peak_force_n),
            Float(self.min_force_n),
            Float(self.contact_fraction),
            Float(self.plate_p2p_m),
            Float(self.frame_p2p_m),
            Float(self.settlement_rate_m_s),
            Float(self.soil_power_w),
            Float(self.soil_energy_per_period_j),
            Float(self.exciter_power_w),
            OptFloat(self.lyapunov_per_s),
            OptFloat(self.lyapunov_error_per_s),
            OptFloat(self.multiplier_modulus),
            OptFloat(self.multiplier_arg_deg),
            Count(Some(u64::from(self.newton_iterations))),
            Count(Some(self.periods_run)),
            Count(Some(self.steps)),
            Count(Some(self.events)),
            Text(self.stop.name()),
            Text(self.note.as_deref().unwrap_or("")),
            Text(self.error.as_deref().unwrap_or("")),
        ]
    }

    /// Names of [`figures`](Self::figures), with their units, as table headers.
    pub const FIGURES: [&'static str; FIGURE_COUNT] = [
        "mode",
        "period",
        "touchdowns",
        "peak_force_n",
        "mean_peak_force_n",
        "min_force_n",
        "contact_fraction",
        "plate_p2p_m",
        "frame_p2p_m",
        "settlement_rate_m_s",
        "soil_power_w",
        "soil_energy_per_period_j",
        "exciter_power_w",
        "lyapunov_per_s",
        "lyapunov_error_per_s",
        "multiplier_modulus",
        "multiplier_arg_deg",
        "newton_iterations",
        "periods_run",
        "steps",
        "events",
        "stop",
        "note",
        "error",
    ];

    fn set_multiplier(&mut self, orbit: &PeriodicOrbit) {
        let mu = orbit.leading();
        self.multiplier_modulus = Some(mu.modulus());
        self.multiplier_arg_deg = Some(mu.arg_rad().to_degrees());
    }
}

/// Number of [`Classification::FIGURES`].
pub const FIGURE_COUNT: usize = 24;

/// One figure of a [`Classification`], for a table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Figure<'a> {
    /// A number (NaN: no value).
    Float(f64),
    /// A number that may be absent.
    OptFloat(Option<f64>),
    /// A count that may be absent.
    Count(Option<u64>),
    /// A name or a message (empty: none).
    Text(&'a str),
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

/// The cycle ranges of the plate's and the frame's position relative to the settlement
/// (`z1 - z_p`, `z2 - z_p`: the figures `plate_p2p_m` and `frame_p2p_m`) over a stretch of a
/// run, with the extremes between the steps' ends: where the dense output's rate changes sign
/// inside a step (the interpolant is C¹), the extremum is located on it. The step ends alone
/// ([`Ranges`]) miss a crest between them by up to `(π/n)²/2` of the amplitude with `n` steps
/// per period, 2e-3 at 50; and by a different amount for each step sequence.
#[derive(Debug, Clone, Copy)]
struct Extremes {
    lo: [f64; 2],
    hi: [f64; 2],
}

impl Default for Extremes {
    fn default() -> Self {
        Self {
            lo: [f64::INFINITY; 2],
            hi: [f64::NEG_INFINITY; 2],
        }
    }
}

impl Extremes {
    /// The raw-state components whose difference to `z_p` each range follows.
    const OF: [usize; 2] = [crate::model::idx::Z1, crate::model::idx::Z2];

    fn add(&mut self, y: &State) {
        for (k, &j) in Self::OF.iter().enumerate() {
            let g = y[j] - y[crate::model::idx::ZP];
            self.lo[k] = self.lo[k].min(g);
            self.hi[k] = self.hi[k].max(g);
        }
    }

    fn span(&self, k: usize) -> f64 {
        (self.hi[k] - self.lo[k]).max(0.0)
    }

    /// The extremum of range `k` inside `(a, b)` of `step`, where the rate goes from `ra` to the
    /// opposite sign: bisection on the rate to a millionth of the bracket (the value is flat
    /// there: its error is of the bracket's square).
    fn locate(step: &StepView<'_>, k: usize, (mut a, mut b): (f64, f64), ra: f64) -> State {
        let rate = |t: f64| {
            let d = step.raw_rate_at(t);
            d[Self::OF[k]] - d[crate::model::idx::ZP]
        };
        let width = (b - a) * 1e-6;
        for _ in 0..60 {
            let m = 0.5 * (a + b);
            if b - a <= width || !(m > a && m < b) {
                break;
            }
            if (rate(m) > 0.0) == (ra > 0.0) {
                a = m;
            } else {
                b = m;
            }
        }
        step.raw_at(0.5 * (a + b))
    }
}

impl Observer for Extremes {
    fn on_step(&mut self, step: &StepView<'_>) {
        // The rate of a quartic interpolant is a cubic: up to three extrema in a step. The
        // rate at the quarter points brackets each one that is not within a quarter step of
        // another (a crest and a trough that close are below the step's own resolution).
        const PARTS: usize = 4;
        let (a, b) = (step.t_start_s, step.t_end_s);
        self.add(&step.raw_at(a));
        self.add(&step.raw_at(b));
        if b <= a {
            return;
        }
        let ts: [f64; PARTS + 1] = std::array::from_fn(|i| {
            if i == PARTS {
                b
            } else {
                a + (b - a) * i as f64 / PARTS as f64
            }
        });
        let rates = ts.map(|t| step.raw_rate_at(t));
        for &t in &ts[1..PARTS] {
            self.add(&step.raw_at(t));
        }
        let zp = crate::model::idx::ZP;
        for (k, &j) in Self::OF.iter().enumerate() {
            for i in 0..PARTS {
                let (r0, r1) = (
                    rates[i][j] - rates[i][zp],
                    rates[i + 1][j] - rates[i + 1][zp],
                );
                if r0 != 0.0 && r1 != 0.0 && (r0 > 0.0) != (r1 > 0.0) {
                    let y = Self::locate(step, k, (ts[i], ts[i + 1]), r0);
                    self.add(&y);
                }
            }
        }
    }

    fn on_event(&mut self, _e: &EventRecord, b: &PlateState, a: &PlateState) {
        // A reset moves neither position: both sides are the same point.
        for s in [b, a] {
            for (k, z) in [(0, s.z1_m), (1, s.z2_m)] {
                self.lo[k] = self.lo[k].min(z - s.z_p_m);
                self.hi[k] = self.hi[k].max(z - s.z_p_m);
            }
        }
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
    let transient = opts.transient_periods.min(opts.max_periods);
    let search_after = opts.search_after_periods.min(transient);
    sim.run_periods(search_after, &mut ())?;
    let keep = opts.window(opts.p_max) + opts.p_max;
    // Enough for a period up to LONG_PERIOD_FACTOR p_max to show twice.
    let keep_long = keep.max(2 * LONG_PERIOD_FACTOR * opts.p_max + 1);
    let mut strobe = Stroboscope::default();
    // Per-chunk figures; the last chunks are kept for the steady-state window.
    let mut periods = PeriodStats::default();
    let mut log = EventLog::default();
    let mut ranges = Ranges::default();
    let mut search = OrbitSearch::default();
    let mut found = None;
    let mut candidate = None;
    let mut run = search_after;
    let mut chunk = opts.probe_periods;
    let mut early_tried = false;
    let mut early = None;
    while run < opts.max_periods {
        let mut n = chunk.max(1).min(opts.max_periods - run);
        chunk = opts.chunk_periods;
        // Inside the transient only the orbit search looks; its last chunk ends exactly where
        // the transient does, and what it recorded is dropped there.
        let in_transient = run < transient;
        if in_transient {
            n = n.min(transient - run);
        }
        let mut chunk_ranges = Ranges::default();
        let events_before = log.events.len();
        sim.run_periods(
            n,
            &mut (&mut strobe, &mut periods, &mut log, &mut chunk_ranges),
        )?;
        run += n;
        ranges = chunk_ranges;
        if strobe.samples.len() > keep_long {
            strobe.samples.drain(..strobe.samples.len() - keep_long);
        }
        let from = strobe.samples.len().saturating_sub(keep);
        let samples: Vec<[f64; SECTION_LEN]> = strobe.samples[from..].iter().map(|s| s.1).collect();
        let scale = section_scale(&ranges, &floor);
        // The periodic orbit by Newton's method, where the samples nearly recur.
        if let Some((orbit, on_orbit)) = search.seek(
            sim,
            &samples,
            &reduced_scale(&ranges, &floor),
            &log.events[events_before..],
            opts,
        )? {
            *sim = on_orbit;
            return orbit_classification(sim, &orbit, &search, start);
        }
        if in_transient {
            if run >= transient {
                strobe = Stroboscope::default();
                periods = PeriodStats::default();
                log = EventLog::default();
            }
            continue;
        }
        // Long time stepping as the fallback: a period counts once two consecutive checks agree.
        let p = detect_period(&samples, &scale, opts);
        if p.is_some() && p == candidate {
            found = p;
            break;
        }
        candidate = p;
        // Clear chaos need not wait for the maximum: once, after `early_chaos_periods` without
        // any near recurrence or orbit in view, an exponent positive beyond three errors over
        // the next window decides (on a copy: a run that is not clearly chaotic goes on).
        if !early_tried
            && opts.early_chaos_periods > 0
            && run >= opts.early_chaos_periods
            && opts.lyapunov_periods > 0
            && search.elsewhere.is_none()
            && near_recurrences(&samples, &scale, opts).is_empty()
        {
            early_tried = true;
            let mut probe = sim.clone();
            let window = ClassifyOptions {
                lyapunov_max_periods: opts.lyapunov_periods,
                ..*opts
            };
            let mut strobe = Vec::new();
            let e = lyapunov_sampled(&mut probe, &scale, &window, &mut strobe)?;
            if e.is_positive(opts) && e.per_s > (opts.lyapunov_sigmas + 1.0) * e.error_per_s {
                *sim = probe;
                early = Some(e);
                break;
            }
        }
    }
    let counts = sim.counts();
    let window = match found {
        Some(p) => opts.window(p).div_ceil(p) * p,
        None => opts.chunk_periods.max(1) as usize,
    };
    let figs = periods.periods();
    let figs = &figs[figs.len().saturating_sub(window)..];
    let t_from = figs.first().map(|f| f.t_start_s).unwrap_or(0.0);
    let mut c = figures(figs, &log.events, t_from, &ranges);
    c.newton_iterations = search.iterations;
    match found {
        Some(p) => {
            let td = PeriodTotals::of(&figs[figs.len() - p..]).touchdowns;
            c.mode = periodic_mode(c.min_force_n, PeriodTotals::of(figs).touchdowns, p, td);
            c.period = Some(p as u32);
            c.touchdowns = Some(td);
            c.stop = StopReason::PeriodConfirmed;
            c.note = Some(format!(
                "period {p} confirmed by long time stepping; no Newton orbit{}",
                search.why_not()
            ));
        }
        None => {
            let scale = section_scale(&ranges, &floor);
            let totals = PeriodTotals::of(figs);
            c.touchdowns =
                Some((totals.touchdowns as f64 / figs.len().max(1) as f64).round() as u32);
            c.stop = if early.is_some() {
                StopReason::ClearlyChaotic
            } else {
                StopReason::MaxPeriods
            };
            // A period above p_max in the time-stepping samples themselves.
            let tail: Vec<[f64; SECTION_LEN]> = strobe.samples.iter().map(|s| s.1).collect();
            if early.is_none() {
                if let Some(orbit) =
                    long_period_orbit(sim, &tail, &scale, &ranges, &floor, opts, &mut search)?
                {
                    let mut c = orbit_classification(sim, &orbit, &search, start)?;
                    c.note = Some(format!(
                        "period {}{}: the run converged to it by {} periods, closed by Newton",
                        orbit.period,
                        if orbit.period as usize > opts.p_max {
                            format!(" is above p_max = {}", opts.p_max)
                        } else {
                            String::new()
                        },
                        run
                    ));
                    return Ok(c);
                }
            }
            let mut strobe = Vec::new();
            let est = if early.is_some() {
                early
            } else if opts.lyapunov_periods > 0 {
                Some(lyapunov_sampled(sim, &scale, opts, &mut strobe)?)
            } else {
                None
            };
            let mut curve = torus_curve(&strobe, &scale);
            let mut strobe_len = strobe.len();
            c.lyapunov_per_s = est.map(|e| e.per_s);
            c.lyapunov_error_per_s = est.map(|e| e.error_per_s);
            // A period above p_max, to which the run converged during the exponent's window:
            // confirmed by Newton like any other (its multipliers), and reported as such.
            let mut long = if est.is_some_and(|e| !e.is_positive(opts) || curve.is_some()) {
                long_period_orbit(sim, &strobe, &scale, &ranges, &floor, opts, &mut search)?
            } else {
                None
            };
            // An exponent that is not positive and no curve: the run may still be converging
            // (slowly, near a fold or a torus point, or to a long period). Go on stepping, up
            // to the exponent's longest window, and look again every 1000 periods.
            if long.is_none() && curve.is_none() && est.is_some_and(|e| !e.is_positive(opts)) {
                let keep = 2 * LONG_PERIOD_FACTOR * opts.p_max + 1;
                let mut more = 0;
                let mut recent: Vec<[f64; SECTION_LEN]> = Vec::new();
                while long.is_none() && curve.is_none() && more < opts.lyapunov_max_periods {
                    let mut st = Stroboscope::default();
                    sim.run_periods(1000, &mut st)?;
                    more += 1000;
                    recent.extend(st.samples.iter().map(|s| s.1));
                    recent.drain(..recent.len().saturating_sub(3000));
                    let tail = &recent[recent.len().saturating_sub(keep)..];
                    long =
                        long_period_orbit(sim, tail, &scale, &ranges, &floor, opts, &mut search)?;
                    if long.is_none() {
                        curve = torus_curve(&recent, &scale);
                        strobe_len = recent.len();
                    }
                }
            }
            if let Some(orbit) = long {
                let mut c = orbit_classification(sim, &orbit, &search, start)?;
                c.lyapunov_per_s = est.map(|e| e.per_s);
                c.lyapunov_error_per_s = est.map(|e| e.error_per_s);
                c.note = Some(format!(
                    "period {}{}: found where the run converged during the Lyapunov window (exponent {:.3} ± {:.3} 1/s), closed by Newton",
                    orbit.period,
                    if orbit.period as usize > opts.p_max {
                        format!(" is above p_max = {}", opts.p_max)
                    } else {
                        String::new()
                    },
                    c.lyapunov_per_s.unwrap_or(f64::NAN),
                    c.lyapunov_error_per_s.unwrap_or(f64::NAN)
                ));
                return Ok(c);
            }
            if est.is_some_and(|e| !e.is_positive(opts)) {
                let recent = log.events.len().saturating_sub(64);
                search.look_inside(
                    sim,
                    &reduced_scale(&ranges, &floor),
                    &log.events[recent..],
                    opts,
                )?;
            }
            if let Some((orbit, probe)) = search.marginal.take() {
                let (orbit, mut on) = OrbitSearch::stand_on(probe, orbit)?;
                let mut c = orbit_classification(&mut on, &orbit, &search, start)?;
                *sim = on;
                c.lyapunov_per_s = est.map(|e| e.per_s);
                c.lyapunov_error_per_s = est.map(|e| e.error_per_s);
                c.note = Some(format!(
                    "at a bifurcation: the period-{} orbit's leading multiplier is |μ| = {:.5} (1 to within the Jacobian's accuracy) and the run from rest is within {} of it but creeps (Lyapunov exponent {:.3} ± {:.3} 1/s){}",
                    orbit.period,
                    orbit.leading().modulus(),
                    opts.loose_tol,
                    c.lyapunov_per_s.unwrap_or(f64::NAN),
                    c.lyapunov_error_per_s.unwrap_or(f64::NAN),
                    search.why_not()
                ));
                return Ok(c);
            }
            let torus = search
                .unstable
                .as_ref()
                .filter(|o| is_complex(&o.leading()));
            // A thin closed curve is evidence against chaos of its own: then the exponent must
            // be positive beyond one more standard error to outweigh it.
            let positive = |e: &LyapunovEstimate| {
                e.is_positive(opts)
                    && (curve.is_none() || e.per_s > (opts.lyapunov_sigmas + 1.0) * e.error_per_s)
            };
            let (mode, note) = match est {
                Some(e) if positive(&e) => (
                    Mode::Chaotic,
                    format!(
                        "no stable orbit up to period {}; Lyapunov exponent {:.3} ± {:.3} 1/s",
                        opts.p_max, e.per_s, e.error_per_s
                    ),
                ),
                Some(e) if torus.is_some() && e.per_s <= opts.lyapunov_sigmas * e.error_per_s => {
                    let o = torus.unwrap();
                    (
                        Mode::QuasiPeriodic,
                        format!(
                            "the period-{} orbit is unstable with a complex pair |μ| = {:.4} at {:.1}°, Lyapunov exponent {:.3} ± {:.3} 1/s, not positive: a torus (or a long period locked on it)",
                            o.period,
                            o.leading().modulus(),
                            o.leading().arg_rad().to_degrees(),
                            e.per_s,
                            e.error_per_s
                        ),
                    )
                }
                Some(e) if curve.is_some() => (
                    Mode::QuasiPeriodic,
                    format!(
                        "no orbit up to period {}; the stroboscopic points lie on a closed curve (thickness {:.1e} of its size, largest gap {:.2} rad over {} periods): a torus; Lyapunov exponent {:.3} ± {:.3} 1/s {}",
                        opts.p_max,
                        curve.unwrap().0,
                        curve.unwrap().1,
                        strobe_len,
                        e.per_s,
                        e.error_per_s,
                        if e.is_positive(opts) {
                            format!(
                                "is positive beyond {} errors, not beyond the {} that a closed curve asks for",
                                opts.lyapunov_sigmas,
                                opts.lyapunov_sigmas + 1.0
                            )
                        } else {
                            "is not positive beyond its error".to_string()
                        }
                    ),
                ),
                Some(e) => (
                    Mode::Unresolved,
                    format!(
                        "no orbit up to period {} after {} periods{}; Lyapunov exponent {:.3} ± {:.3} 1/s is not positive beyond its error",
                        opts.p_max, counts.periods - start.periods, search.why_not(), e.per_s, e.error_per_s
                    ),
                ),
                None => (
                    Mode::Unresolved,
                    format!(
                        "no orbit up to period {} after {} periods{}; no Lyapunov exponent computed",
                        opts.p_max, counts.periods - start.periods, search.why_not()
                    ),
                ),
            };
            if let Some(o) = torus.filter(|_| mode == Mode::QuasiPeriodic) {
                c.set_multiplier(o);
            }
            c.mode = mode;
            c.note = Some(note);
        }
    }
    let counts = sim.counts();
    c.periods_run = counts.periods - start.periods + search.periods_integrated;
    c.steps = counts.steps - start.steps;
    c.events = counts.events() - start.events();
    Ok(c)
}

/// The mode of a steady state with period `p`, smallest force `min_force_n`, `touchdowns` over
/// the window and `touchdowns_per_period` per `p` periods.
fn periodic_mode(min_force_n: f64, touchdowns: u32, p: usize, touchdowns_per_period: u32) -> Mode {
    if min_force_n > 0.0 && touchdowns == 0 {
        Mode::ContinuousContact
    } else {
        match p {
            1 => Mode::PeriodicLossOfContact,
            2 if touchdowns_per_period < 2 => Mode::DoubleJump,
            2 => Mode::Period2Alternating,
            _ => Mode::PeriodN,
        }
    }
}

fn section_scale(ranges: &Ranges, floor: &[f64; SECTION_LEN]) -> [f64; SECTION_LEN] {
    let mut scale = [0.0; SECTION_LEN];
    for i in 0..SECTION_LEN {
        scale[i] = ranges.span(i).max(floor[i]);
    }
    scale
}

/// Scales of the reduced coordinates ([`crate::orbits::shooting::Reduced`]) from the section's ranges.
fn reduced_scale(ranges: &Ranges, floor: &[f64; SECTION_LEN]) -> Reduced {
    let s = section_scale(ranges, floor);
    let frame = ranges.span(SECTION_LEN).max(floor[0]);
    [s[4], s[1], frame, s[2], s[5], s[3]]
}

/// The steady-state figures over `figs` (whole periods), with the force peaks of `events` from
/// `t_from` and the amplitudes of `ranges`. Mode and period are left to the caller.
fn figures(
    figs: &[crate::simulate::PeriodFigures],
    events: &[EventRecord],
    t_from: f64,
    ranges: &Ranges,
) -> Classification {
    let peaks: Vec<f64> = events
        .iter()
        .filter(|e| e.t_s >= t_from && e.kind == EventKind::ForcePeak)
        .map(|e| e.force_before_n)
        .collect();
    let totals = PeriodTotals::of(figs);
    let total_s = totals.duration_s;
    let mean_peak = if peaks.is_empty() {
        PeriodTotals::mean_period_peak_n(figs)
    } else {
        peaks.iter().sum::<f64>() / peaks.len() as f64
    };
    Classification {
        peak_force_n: totals.peak_force_n,
        mean_peak_force_n: mean_peak,
        min_force_n: totals.min_force_n,
        contact_fraction: totals.contact_fraction(),
        plate_p2p_m: ranges.span(4),
        frame_p2p_m: ranges.span(SECTION_LEN),
        settlement_rate_m_s: totals.plastic_settlement_m / total_s,
        soil_power_w: totals.soil_energy_j / total_s,
        soil_energy_per_period_j: totals.soil_energy_j / figs.len().max(1) as f64,
        exciter_power_w: totals.exciter_energy_j / total_s,
        ..Classification::empty(Mode::Unresolved, StopReason::PeriodConfirmed)
    }
}

/// The figures of a stable, verified orbit: `sim` stands on it at its section; it runs to the
/// next period boundary and then `p` periods, and stands there (on the orbit) on return.
fn orbit_classification(
    sim: &mut Simulation,
    orbit: &PeriodicOrbit,
    search: &OrbitSearch,
    start: crate::simulate::RunCounts,
) -> Result<Classification, SimError> {
    let next = (sim.t_s() / sim.period_s()).floor() + 1.0;
    sim.run_until(next * sim.period_s(), &mut ())?;
    let p = orbit.period as usize;
    let mut periods = PeriodStats::default();
    let mut log = EventLog::default();
    let mut ranges = Ranges::default();
    let mut extremes = Extremes::default();
    sim.run_periods(
        p as u64,
        &mut (&mut periods, &mut log, &mut ranges, &mut extremes),
    )?;
    let figs = periods.periods();
    let t_from = figs.first().map(|f| f.t_start_s).unwrap_or(0.0);
    let mut c = figures(figs, &log.events, t_from, &ranges);
    // The orbit's own amplitudes, crests between the steps included.
    c.plate_p2p_m = extremes.span(0);
    c.frame_p2p_m = extremes.span(1);
    let td = PeriodTotals::of(figs).touchdowns;
    c.mode = periodic_mode(c.min_force_n, td, p, td);
    c.period = Some(orbit.period);
    c.touchdowns = Some(td);
    c.stop = StopReason::OrbitConverged;
    c.set_multiplier(orbit);
    c.newton_iterations = search.iterations;
    let counts = sim.counts();
    c.periods_run = counts.periods - start.periods + search.periods_integrated;
    c.steps = counts.steps - start.steps;
    c.events = counts.events() - start.events();
    Ok(c)
}

/// The state of the orbit search of one cell: what was tried and what it cost.
#[derive(Debug, Default)]
struct OrbitSearch {
    attempts: u32,
    iterations: u32,
    periods_integrated: u64,
    /// The loose residual at the last attempt of each period.
    tried: Vec<(usize, f64)>,
    /// The most telling unstable orbit found (see [`note_unstable`](Self::note_unstable)).
    unstable: Option<PeriodicOrbit>,
    /// A stable orbit the run has not gone to (yet: it is checked again at the next chunks;
    /// for good: a coexisting attractor).
    elsewhere: Option<PeriodicOrbit>,
    /// A barely stable orbit near which the run creeps (see [`look_inside`](Self::look_inside)),
    /// with the run standing at its section.
    marginal: Option<(PeriodicOrbit, Simulation)>,
    /// How often `elsewhere` was checked again without a new search.
    pending_checks: u32,
    last_error: Option<String>,
}

impl OrbitSearch {
    /// Tries Newton on the periods whose samples nearly recur; returns the orbit and a run
    /// standing on it at its section when a stable one is found that the run goes to.
    fn seek(
        &mut self,
        sim: &Simulation,
        samples: &[[f64; SECTION_LEN]],
        scale: &Reduced,
        chunk_events: &[EventRecord],
        opts: &ClassifyOptions,
    ) -> Result<Option<(PeriodicOrbit, Simulation)>, SimError> {
        if opts.max_shooting_attempts == 0 {
            return Ok(None);
        }
        let section_scale = {
            let mut s = [0.0; SECTION_LEN];
            for (i, v) in s.iter_mut().enumerate() {
                *v = match i {
                    0 => scale[0].max(scale[2]),
                    1 => scale[1],
                    2 => scale[3],
                    3 => scale[5],
                    4 => scale[0],
                    _ => scale[4],
                };
            }
            s
        };
        let period_s = sim.period_s();
        // A stable orbit found before, that the run had not reached yet: has it now? (At the
        // same point of the orbit: a period-p orbit's sections are p periods apart.)
        if let Some(orbit) = self.elsewhere.take() {
            let mut probe = sim.clone();
            let ahead = ((orbit.t0_s - sim.t_s()) / period_s).rem_euclid(f64::from(orbit.period));
            probe.run_until(sim.t_s() + ahead * period_s, &mut ())?;
            if goes_to(&mut probe, &orbit, scale, opts)? {
                return Ok(Some(Self::stand_on(probe, orbit)?));
            }
            self.elsewhere = Some(orbit);
            if self.pending_checks < 8 {
                self.pending_checks += 1;
                return Ok(None);
            }
        }
        let offset = quiet_offset(chunk_events, period_s);
        let mut this_call = 0;
        for (p, r) in near_recurrences(samples, &section_scale, opts) {
            if self.attempts >= opts.max_shooting_attempts
                || this_call >= 2
                || self.periods_integrated >= opts.max_shooting_periods
            {
                break;
            }
            // Retry a period only once the run has come ten times closer to recurring.
            if let Some(&(_, before)) = self.tried.iter().find(|(q, _)| *q == p) {
                if r > 0.1 * before {
                    continue;
                }
            }
            self.tried.retain(|(q, _)| *q != p);
            self.tried.push((p, r));
            self.attempts += 1;
            this_call += 1;
            let mut probe = sim.clone();
            probe.run_until(sim.t_s() + offset * period_s, &mut ())?;
            let section = Section::of(&probe);
            let mut cost = 0;
            let result = shoot_counted(
                sim.model().params(),
                *sim.tolerances(),
                &section,
                p as u32,
                scale,
                &opts.shooting,
                &mut cost,
            );
            self.periods_integrated += cost;
            let result = result.and_then(|o| {
                crate::orbits::shooting::minimal_period(
                    sim.model().params(),
                    *sim.tolerances(),
                    o,
                    scale,
                    &opts.shooting,
                    &mut self.periods_integrated,
                )
            });
            let orbit = match result {
                Ok(o) => o,
                Err(e) => {
                    self.last_error = Some(e.to_string());
                    continue;
                }
            };
            self.iterations += orbit.iterations;
            if !orbit.is_stable() {
                self.note_unstable(orbit);
                continue;
            }
            if goes_to(&mut probe, &orbit, scale, opts)? {
                return Ok(Some(Self::stand_on(probe, orbit)?));
            }
            self.elsewhere = Some(orbit);
        }
        Ok(None)
    }

    /// Keeps the unstable orbit that says most about the attractor around it: one with a
    /// complex leading pair (a torus is born from it) before one with a real multiplier, and
    /// of those the shortest period (a long near recurrence closed by Newton is rarely the
    /// orbit the motion turns around).
    fn note_unstable(&mut self, orbit: PeriodicOrbit) {
        let rank = |o: &PeriodicOrbit| (!is_complex(&o.leading()), o.period);
        if self
            .unstable
            .as_ref()
            .is_none_or(|old| rank(&orbit) <= rank(old))
        {
            self.unstable = Some(orbit);
        }
    }

    /// A last look for the orbit a torus would surround, where no orbit with a complex pair is
    /// known: Newton for periods 1 and 2 from the run's present state (at the quiet section
    /// time of the last `events`). Unstable orbits are noted; stable ones are not taken (the
    /// run did not go to them).
    fn look_inside(
        &mut self,
        sim: &Simulation,
        scale: &Reduced,
        events: &[EventRecord],
        opts: &ClassifyOptions,
    ) -> Result<(), SimError> {
        if self
            .unstable
            .as_ref()
            .is_some_and(|o| is_complex(&o.leading()))
        {
            return Ok(());
        }
        let period_s = sim.period_s();
        let offset = quiet_offset(events, period_s);
        let mut probe = sim.clone();
        probe.run_until(sim.t_s() + offset * period_s, &mut ())?;
        let section = Section::of(&probe);
        for p in 1..=2u32 {
            let result = shoot_counted(
                sim.model().params(),
                *sim.tolerances(),
                &section,
                p,
                scale,
                &opts.shooting,
                &mut self.periods_integrated,
            );
            if let Ok(o) = result {
                self.iterations += o.iterations;
                let m = o.leading().modulus();
                // Barely stable or barely unstable (within what the finite-difference Jacobian
                // resolves), and the run already near it: a cell at a bifurcation of this
                // orbit, creeping along it (a multiplier of 0.9999 takes 10^4 periods per
                // factor e).
                if (MARGINAL_MODULUS..=1.0 + MARGINAL_EXCESS).contains(&m)
                    && orbit_distance(&probe, &o, scale) <= opts.loose_tol
                    && self.marginal.is_none()
                {
                    self.marginal = Some((o.clone(), probe.clone()));
                }
                if !o.is_stable() {
                    self.note_unstable(o);
                }
            }
        }
        Ok(())
    }

    /// `probe`, which stands at a section time of `orbit`, set exactly onto it (with its own
    /// plastic displacement and soil work).
    fn stand_on(
        mut probe: Simulation,
        orbit: PeriodicOrbit,
    ) -> Result<(PeriodicOrbit, Simulation), SimError> {
        let (y, _) = probe.raw_state();
        let zp = y[crate::model::idx::ZP];
        let w = y[crate::model::idx::WSOIL];
        probe.set_state(orbit.raw_state(zp, w), orbit.phase)?;
        Ok((orbit, probe))
    }

    /// Why no orbit was taken, for a cell's note (empty when nothing was tried).
    fn why_not(&self) -> String {
        if let Some(o) = &self.elsewhere {
            return format!(
                " (a stable period-{} orbit exists, |μ| = {:.4}, but the run from rest does not go to it)",
                o.period,
                o.leading().modulus()
            );
        }
        if let Some(o) = &self.unstable {
            return format!(
                " (period-{} orbit unstable, |μ| = {:.4})",
                o.period,
                o.leading().modulus()
            );
        }
        match &self.last_error {
            Some(e) => format!(" ({e})"),
            None => String::new(),
        }
    }
}

/// Periods `p <= p_max` whose last two sample pairs `x_k`, `x_{k-p}` agree to `loose_tol` of the
/// scale, smallest `p` first, with that residual. Periods 1 and 2 are candidates up to ten times
/// `loose_tol`: a slowly decaying transient that turns (a complex multiplier) can recur better
/// after many periods than after one or two, and Newton's basin is wide.
fn near_recurrences(
    samples: &[[f64; SECTION_LEN]],
    scale: &[f64; SECTION_LEN],
    opts: &ClassifyOptions,
) -> Vec<(usize, f64)> {
    let n = samples.len();
    let mut out = Vec::new();
    for p in 1..=opts.p_max {
        if n < p + 2 {
            break;
        }
        let mut r: f64 = 0.0;
        for k in [n - 1, n - 2] {
            for i in 0..SECTION_LEN {
                let d = ((samples[k][i] - samples[k - p][i]) / scale[i]).abs();
                r = if d.is_nan() { f64::INFINITY } else { r.max(d) };
            }
        }
        let tol = if p <= 2 {
            10.0 * opts.loose_tol
        } else {
            opts.loose_tol
        };
        if r < tol {
            out.push((p, r));
        }
    }
    out
}

/// The offset into a period, as a fraction, farthest from every event of `events`.
pub(crate) fn quiet_offset(events: &[EventRecord], period_s: f64) -> f64 {
    const BINS: usize = 64;
    let mut hist = [0usize; BINS];
    for e in events {
        let phase = (e.t_s / period_s).rem_euclid(1.0);
        hist[((phase * BINS as f64) as usize).min(BINS - 1)] += 1;
    }
    quietest_phase(&hist)
}

/// Does the run in `probe` (standing at the orbit's section) go to `orbit`? Over `m` returns
/// (as many as the leading multiplier needs to halve a deviation, 2 to 8), the run must follow
/// the orbit's linearisation: each return's deviation from the orbit within
/// [`LINEAR_PREDICTION_TOL`] of what `DP^p` makes of the one before (relative to the deviation),
/// and the run within ten times `loose_tol` all along (the deviation of a slow spiral rises and
/// falls with the turn of a complex multiplier; the linearisation says by how much). It must
/// start within ten times `loose_tol`, and a run within the integration's noise of the orbit
/// goes there.
///
/// The linearisation is what tells a run spiralling slowly into the orbit from one circling
/// on another attractor around it: the distance alone does not. Frame 1 on the softest soil has
/// both beside a period-2 orbit with |μ| = 0.99 to 0.998: at 59.5 Hz and 100 kg the run spirals
/// in (deviation 0.05 to 0.2 of the amplitude, rising and falling with the turn of the complex
/// multiplier, predicted to 2 to 3 %), at 62 Hz without load it is chaotic at 0.07 to 0.36 (its
/// returns 26 to 35 % off the prediction) and sometimes nearer after a few returns than at the
/// first, which a test of the distance took for convergence.
///
/// An orbit without its matrix is not judged (the orbit search closes its orbits with
/// [`crate::orbits::shooting::shoot`], which keeps it).
fn goes_to(
    probe: &mut Simulation,
    orbit: &PeriodicOrbit,
    scale: &Reduced,
    opts: &ClassifyOptions,
) -> Result<bool, SimError> {
    const AT_ORBIT: f64 = 1e-6;
    let Some(jac) = &orbit.jacobian else {
        return Ok(false);
    };
    let free = crate::orbits::shooting::free_coords(orbit.phase);
    let Some(mut e) = deviation(probe, orbit) else {
        return Ok(false);
    };
    let d0 = scaled_size(&e, free, scale);
    if d0 > 10.0 * opts.loose_tol {
        return Ok(false);
    }
    if d0 <= AT_ORBIT {
        return Ok(true);
    }
    let rho = orbit.leading().modulus();
    let m = if rho < 0.5 {
        2
    } else {
        ((0.5f64.ln() / rho.ln()).ceil() as u32).clamp(2, 8)
    };
    let span = f64::from(orbit.period) * probe.period_s();
    let t0 = probe.t_s();
    for j in 1..=m {
        probe.run_until(t0 + f64::from(j) * span, &mut ())?;
        let Some(next) = deviation(probe, orbit) else {
            return Ok(false);
        };
        let d = scaled_size(&next, free, scale);
        if d <= AT_ORBIT {
            return Ok(true);
        }
        let mut off: f64 = 0.0;
        for &i in free {
            let predicted: f64 = free.iter().map(|&k| jac[i][k] * e[k]).sum();
            off = nan_max(off, ((next[i] - predicted) / scale[i]).abs());
        }
        if off > LINEAR_PREDICTION_TOL * scaled_size(&e, free, scale) || d > 10.0 * opts.loose_tol {
            return Ok(false);
        }
        e = next;
    }
    Ok(true)
}

/// How far a return may stray from the orbit's linearisation, relative to the deviation it
/// came from, for [`goes_to`]: a smooth return map errs by about a fifth of the deviation's
/// size (frame 1's slow spirals: 2 to 3 % at 0.1 to 0.17 of the amplitude); chaos around an
/// orbit by a quarter and more.
const LINEAR_PREDICTION_TOL: f64 = 0.1;

/// The smallest period `p` up to `LONG_PERIOD_FACTOR p_max` with which the last stroboscopic
/// `samples` repeat to `loose_tol / 100` of the scale (a run that converged late, or to a period
/// above `p_max`), as a stable orbit closed by Newton from where `sim` stands (`sim` must stand
/// at the end of `samples`).
fn long_period_orbit(
    sim: &mut Simulation,
    samples: &[[f64; SECTION_LEN]],
    scale: &[f64; SECTION_LEN],
    ranges: &Ranges,
    floor: &[f64; SECTION_LEN],
    opts: &ClassifyOptions,
    search: &mut OrbitSearch,
) -> Result<Option<PeriodicOrbit>, SimError> {
    let n = samples.len();
    let tol = opts.loose_tol / 100.0;
    // Every period whose last `p` samples recur, with the worst recurrence of those samples.
    // Near the end of a period-doubling cascade the attractor's half period recurs nearly as well
    // as the period itself (a period-64 orbit recurs at 32 to 1e-3 of the amplitude, at 64 to the
    // integration error): the periods that recur within ten times the best residual come first,
    // smallest first (a multiple of the period recurs as well as the period), then the others by
    // residual. An unstable orbit at one candidate sends Newton to the next.
    let residual = |p: usize| {
        (n - p..n)
            .flat_map(|k| {
                (0..SECTION_LEN)
                    .map(move |i| ((samples[k][i] - samples[k - p][i]) / scale[i]).abs())
            })
            .fold(0.0f64, f64::max)
    };
    let mut candidates: Vec<(usize, f64)> = (1..=LONG_PERIOD_FACTOR * opts.p_max)
        .take_while(|p| n > 2 * p)
        .map(|p| (p, residual(p)))
        .filter(|&(_, r)| r < tol)
        .collect();
    let best = candidates.iter().map(|c| c.1).fold(f64::INFINITY, f64::min);
    candidates.sort_by(|a, b| {
        let (a_near, b_near) = (a.1 <= 10.0 * best, b.1 <= 10.0 * best);
        b_near.cmp(&a_near).then(if a_near {
            a.0.cmp(&b.0)
        } else {
            a.1.total_cmp(&b.1)
        })
    });
    let candidates = candidates.into_iter().map(|c| c.0);
    let rscale = reduced_scale(ranges, floor);
    let params = *sim.model().params();
    let tol_ = *sim.tolerances();
    let mut tried: Vec<u32> = Vec::new();
    for p in candidates {
        if tried.len() >= LONG_PERIOD_ATTEMPTS {
            break;
        }
        let mut probe = sim.clone();
        probe.run_until(sim.t_s() + 0.5 * sim.period_s(), &mut ())?;
        let section = Section::of(&probe);
        let orbit = shoot_counted(
            &params,
            tol_,
            &section,
            p as u32,
            &rscale,
            &opts.shooting,
            &mut search.periods_integrated,
        )
        .and_then(|o| {
            crate::orbits::shooting::minimal_period(
                &params,
                tol_,
                o,
                &rscale,
                &opts.shooting,
                &mut search.periods_integrated,
            )
        });
        tried.push(p as u32);
        match orbit {
            Ok(o) if o.is_stable() => {
                search.iterations += o.iterations;
                let (orbit, on) = OrbitSearch::stand_on(probe, o)?;
                *sim = on;
                return Ok(Some(orbit));
            }
            Ok(o) => {
                search.iterations += o.iterations;
                search.note_unstable(o);
            }
            Err(e) => search.last_error = Some(e.to_string()),
        }
    }
    Ok(None)
}

impl Mode {
    /// True for the labels that are periodic orbits: continuous contact, periodic loss of
    /// contact, double jump, period-2 alternating, period-n.
    pub fn is_periodic(self) -> bool {
        matches!(
            self,
            Mode::ContinuousContact
                | Mode::PeriodicLossOfContact
                | Mode::DoubleJump
                | Mode::Period2Alternating
                | Mode::PeriodN
        )
    }
}

/// A stable orbit with a leading multiplier at least this large is "barely stable": a run from
/// rest approaches it too slowly to verify within the classifier's budget.
const MARGINAL_MODULUS: f64 = 0.99;

/// ... and one at most this far above 1 is at its bifurcation to within the finite-difference
/// Jacobian's accuracy.
const MARGINAL_EXCESS: f64 = 1e-3;

/// The largest scaled distance, in the orbit's free coordinates, between `sim`'s state and the
/// orbit (infinite in another phase).
fn orbit_distance(sim: &Simulation, orbit: &PeriodicOrbit, scale: &Reduced) -> f64 {
    deviation(sim, orbit).map_or(f64::INFINITY, |e| {
        scaled_size(&e, crate::orbits::shooting::free_coords(orbit.phase), scale)
    })
}

/// The run's deviation from the orbit in reduced coordinates, on the orbit's free coordinates
/// (zero on the others); `None` in another soil phase.
fn deviation(sim: &Simulation, orbit: &PeriodicOrbit) -> Option<Reduced> {
    let (y, phase) = sim.raw_state();
    if phase != orbit.phase {
        return None;
    }
    let u = crate::orbits::shooting::reduce(&y);
    let mut e = [0.0; crate::orbits::shooting::REDUCED_LEN];
    for &i in crate::orbits::shooting::free_coords(orbit.phase) {
        e[i] = u[i] - orbit.state[i];
    }
    Some(e)
}

/// The largest component of `e` on `free`, each relative to its scale; a NaN counts as
/// infinitely far.
fn scaled_size(e: &Reduced, free: &[usize], scale: &Reduced) -> f64 {
    free.iter()
        .map(|&i| (e[i] / scale[i]).abs())
        .fold(0.0, nan_max)
}

/// `m.max(v)`, but a NaN `v` gives infinity (`f64::max` would drop it).
fn nan_max(m: f64, v: f64) -> f64 {
    if v.is_nan() {
        f64::INFINITY
    } else {
        m.max(v)
    }
}

/// True for a multiplier off the real axis (one of a complex pair).
fn is_complex(m: &Multiplier) -> bool {
    m.im.abs() > 1e-6 * m.modulus()
}

/// Candidate periods [`long_period_orbit`] closes by Newton in one look, smallest first.
const LONG_PERIOD_ATTEMPTS: usize = 3;

/// Periods up to this multiple of `p_max` are looked for in the Lyapunov window.
pub const LONG_PERIOD_FACTOR: usize = 8;

/// [`closed_curve`] on every `q`-th sample, `q` up to 16: a torus around a period-`q` orbit
/// visits `q` curves in turn.
fn torus_curve(samples: &[[f64; SECTION_LEN]], scale: &[f64; SECTION_LEN]) -> Option<(f64, f64)> {
    (1..=16).find_map(|q| {
        let every: Vec<[f64; SECTION_LEN]> = samples.iter().step_by(q).copied().collect();
        closed_curve(&every, scale)
    })
}

/// Do the stroboscopic `samples` (scaled by `scale`) lie on one thin closed curve around their
/// centre, as on an invariant circle (a torus of the flow)? In the plane of their two principal
/// components, sorted by angle around the centroid, neighbouring points must have nearly the same
/// radius (the median jump below 3/N of the median radius for N points, about three point
/// spacings) and fill every angle (no gap above
/// 0.3 rad). Returns `(median jump / median radius, largest gap in rad)` when they do. A chaotic
/// cloud fails the first test; a periodic orbit (a few points) the second.
fn closed_curve(samples: &[[f64; SECTION_LEN]], scale: &[f64; SECTION_LEN]) -> Option<(f64, f64)> {
    use nalgebra::{SMatrix, SVector};
    let last = &samples[samples.len().saturating_sub(1500)..];
    if last.len() < 150 {
        return None;
    }
    let n = last.len() as f64;
    let pts: Vec<SVector<f64, SECTION_LEN>> = last
        .iter()
        .map(|x| SVector::from_fn(|i, _| x[i] / scale[i]))
        .collect();
    let mean = pts.iter().sum::<SVector<f64, SECTION_LEN>>() / n;
    let mut cov = SMatrix::<f64, SECTION_LEN, SECTION_LEN>::zeros();
    for p in &pts {
        let d = p - mean;
        cov += d * d.transpose();
    }
    let eig = (cov / n).symmetric_eigen();
    let mut order: Vec<usize> = (0..SECTION_LEN).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let (u, v) = (
        eig.eigenvectors.column(order[0]),
        eig.eigenvectors.column(order[1]),
    );
    let mut polar: Vec<(f64, f64)> = pts
        .iter()
        .map(|p| {
            let d = p - mean;
            let (a, b) = (d.dot(&u), d.dot(&v));
            (b.atan2(a), a.hypot(b))
        })
        .collect();
    if polar.iter().any(|(a, r)| !a.is_finite() || !r.is_finite()) {
        return None;
    }
    polar.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut radii: Vec<f64> = polar.iter().map(|p| p.1).collect();
    let mut jumps: Vec<f64> = polar.windows(2).map(|w| (w[1].1 - w[0].1).abs()).collect();
    let gap = polar.windows(2).map(|w| w[1].0 - w[0].0).fold(
        polar[0].0 + std::f64::consts::TAU - polar[polar.len() - 1].0,
        f64::max,
    );
    radii.sort_by(f64::total_cmp);
    jumps.sort_by(f64::total_cmp);
    let r_med = radii[radii.len() / 2];
    if r_med <= 0.0 {
        return None;
    }
    let thick = jumps[jumps.len() / 2] / r_med;
    // Points on a smooth curve, N of them, are about 1/N of its length apart, so neighbours'
    // radii differ by about that much; a cloud's by its whole width.
    (thick < 3.0 / n && gap < 0.3).then_some((thick, gap))
}

/// A largest Lyapunov exponent with its statistical error.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LyapunovEstimate {
    /// The exponent, 1/s.
    pub per_s: f64,
    /// Its standard error from the spread of block means over the averaging window, 1/s.
    pub error_per_s: f64,
    /// Periods averaged over.
    pub periods: u64,
}

impl LyapunovEstimate {
    fn of(per_s: f64, blocks: &[f64], periods: u64) -> Self {
        let n = blocks.len() as f64;
        let mean = blocks.iter().sum::<f64>() / n;
        let var = blocks.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
        Self {
            per_s,
            error_per_s: (var / n).sqrt(),
            periods,
        }
    }

    /// Positive beyond `lyapunov_sigmas` standard errors and above the threshold.
    pub fn is_positive(&self, opts: &ClassifyOptions) -> bool {
        self.per_s > opts.lyapunov_threshold_per_s
            && self.per_s > opts.lyapunov_sigmas * self.error_per_s
    }

    /// Zero within `lyapunov_sigmas` errors, the error itself within `lyapunov_zero_per_s`.
    pub fn is_zero(&self, opts: &ClassifyOptions) -> bool {
        self.per_s.abs() <= opts.lyapunov_sigmas * self.error_per_s
            && self.error_per_s <= opts.lyapunov_zero_per_s
    }

    /// Negative beyond `lyapunov_sigmas` errors (the run converges: a period above `p_max`, or
    /// a transient longer than the run).
    pub fn is_negative(&self, opts: &ClassifyOptions) -> bool {
        self.per_s < -opts.lyapunov_sigmas * self.error_per_s
    }

    /// Positive, zero or negative beyond the error.
    pub fn is_conclusive(&self, opts: &ClassifyOptions) -> bool {
        self.is_positive(opts) || self.is_zero(opts) || self.is_negative(opts)
    }
}

/// Largest Lyapunov exponent, 1/s, by Benettin's method: a partner run displaced by `d0` (in
/// the scaled section norm) through the same event logic, renormalised at every period boundary
/// where both stand in the same soil phase. `sim` advances by `lyapunov_periods`.
pub fn lyapunov(
    sim: &mut Simulation,
    scale: &[f64; SECTION_LEN],
    opts: &ClassifyOptions,
) -> Result<f64, SimError> {
    Ok(lyapunov_estimate(sim, scale, opts)?.per_s)
}

/// As [`lyapunov`], with the standard error: the window is cut into blocks of
/// `lyapunov_periods / LYAPUNOV_BLOCKS` periods, and the error is the standard deviation of the
/// block exponents over the square root of their number. While the answer is not clear (neither
/// positive nor zero beyond the error, see [`LyapunovEstimate::is_conclusive`]) the window grows
/// by `lyapunov_periods` at a time, up to `lyapunov_max_periods`. (Inside the classifier, a
/// closed curve of the stroboscopic points also keeps it growing while the exponent is positive
/// beyond `lyapunov_sigmas` errors but not one more, and ends it once the exponent is not
/// positive beyond them.)
pub fn lyapunov_estimate(
    sim: &mut Simulation,
    scale: &[f64; SECTION_LEN],
    opts: &ClassifyOptions,
) -> Result<LyapunovEstimate, SimError> {
    lyapunov_sampled(sim, scale, opts, &mut Vec::new())
}

/// As [`lyapunov_estimate`], keeping the reference run's stroboscopic samples in `samples`.
fn lyapunov_sampled(
    sim: &mut Simulation,
    scale: &[f64; SECTION_LEN],
    opts: &ClassifyOptions,
    samples: &mut Vec<[f64; SECTION_LEN]>,
) -> Result<LyapunovEstimate, SimError> {
    let d0 = opts.lyapunov_d0;
    let mut partner = sim.clone();
    let (mut y, phase) = partner.raw_state();
    // Displace the plate velocity by d0 of its scale.
    y[crate::model::idx::V1] += d0 * scale[1];
    partner.set_state(y, phase)?;
    let round = opts.lyapunov_periods.max(LYAPUNOV_BLOCKS as u64);
    let per_block = round / LYAPUNOV_BLOCKS as u64;
    let most = opts.lyapunov_max_periods.max(round);
    let mut blocks: Vec<f64> = Vec::new();
    let mut block = 0.0;
    let mut sum_log = 0.0;
    let mut counted = 0u64;
    let mut run = 0u64;
    let period_s = sim.period_s();
    loop {
        sim.run_periods(1, &mut ())?;
        partner.run_periods(1, &mut ())?;
        run += 1;
        let a = section_of(&sim.state());
        samples.push(a);
        let b = section_of(&partner.state());
        let d = scaled_distance(&a, &b, scale);
        let (ya, pa) = sim.raw_state();
        let (yb, pb) = partner.raw_state();
        if pa == pb && d > 0.0 && d.is_finite() {
            let growth = (d / d0).ln();
            sum_log += growth;
            block += growth;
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
        if run.is_multiple_of(per_block) {
            blocks.push(block / (period_s * per_block as f64));
            block = 0.0;
        }
        if run.is_multiple_of(round) {
            let est = LyapunovEstimate::of(sum_log / (period_s * run as f64), &blocks, run);
            // A torus is decided by its closed curve once the exponent is not positive beyond
            // its error: no need to wait for a small error. A curve is evidence against chaos
            // of its own, so an exponent positive beyond `lyapunov_sigmas` errors but not
            // beyond one more (what the label then asks) is no answer yet: the window grows
            // until it is one or the other (frame 1 at 57 Hz, 250 kg: 1.17 ± 0.55 1/s over 300
            // periods on a thick curve, 1.18 ± 0.13 over 3,000: chaos).
            let curve = || torus_curve(samples, scale).is_some();
            let decided = if est.is_positive(opts) {
                est.per_s > (opts.lyapunov_sigmas + 1.0) * est.error_per_s || !curve()
            } else {
                est.is_conclusive(opts) || curve()
            };
            if counted == 0 || decided || run + round > most {
                return Ok(if counted == 0 {
                    LyapunovEstimate {
                        per_s: f64::NAN,
                        error_per_s: f64::NAN,
                        periods: run,
                    }
                } else {
                    est
                });
            }
        }
    }
}

/// Blocks of each `lyapunov_periods` of the averaging window, for the error estimate.
pub const LYAPUNOV_BLOCKS: usize = 10;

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
