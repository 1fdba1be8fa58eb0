//! Periodic orbits continued in frequency, and the points where they change.
//!
//! Natural-parameter continuation: the orbit at the next frequency is found by Newton's method
//! ([`super::shooting`]) from the orbit at the last one, held at the same exciter angle. A step
//! where Newton fails (or the orbit's phase at the section changes) is halved, down to
//! [`ContinuationOptions::min_step_hz`]. Where that happens with a real leading multiplier (a
//! fold: the branch turns back), the branch is followed around the fold by pseudo-arclength
//! continuation (module `fold`) and continued on in the opposite direction; otherwise (a
//! grazing that the section cannot follow, the end of the orbit's basin) it ends there.
//!
//! Between two neighbouring points the branch is searched for
//! - a **period doubling**: a real multiplier through -1 (the orbit of period `p` gives way to
//!   one of period `2p`: on site, every other blow is different);
//! - a **fold**: a real multiplier through +1 (the orbit meets an unstable one and both vanish:
//!   the machine jumps to another motion, and back at another frequency: hysteresis);
//! - a **Neimark–Sacker** point: a complex pair through the unit circle (a torus is born: the
//!   blows drift in a slow beat);
//! - **grazing**: lift-off appearing or disappearing (the smallest soil force of the orbit
//!   reaching zero, or the number of flights per orbit changing).
//!
//! Each is located by bisection in frequency (Newton at every midpoint) to
//! [`ContinuationOptions::locate_tol_hz`]; a stability change is then placed by linear
//! interpolation of `|μ| - 1` inside the last bracket.

use serde::Serialize;

mod attractors;
mod fold;
#[cfg(test)]
mod tests;

pub use attractors::follow_attractors;

use crate::model::EventKind;
use crate::modes::{classify_run, quiet_offset, ClassifyOptions, SteadyState};
use crate::names::stable_names;
use crate::ode::Tolerances;
use crate::orbits::shooting::{
    minimal_period, shoot, Multiplier, PeriodicOrbit, Reduced, Section, ShootError, ShootingOptions,
};
use crate::scenario::params::{ModelParams, ParamError};
use crate::simulate::{EventLog, PeriodStats, SimError, Simulation};

/// Settings of `continue_branch` and [`follow_attractors`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ContinuationOptions {
    /// First and largest frequency step, Hz. Default 0.25.
    pub step_hz: f64,
    /// Smallest step before the branch is given up, Hz. Default 0.002.
    pub min_step_hz: f64,
    /// Special points are located to this half-width, Hz. Default 0.004 (within 0.01 Hz).
    pub locate_tol_hz: f64,
    /// Most points on one branch. Default 4000.
    pub max_points: usize,
    /// Most branches [`follow_attractors`] starts. Default 8.
    pub max_branches: usize,
    /// Newton's settings.
    pub shooting: ShootingOptions,
}

impl Default for ContinuationOptions {
    fn default() -> Self {
        Self {
            step_hz: 0.25,
            min_step_hz: 0.002,
            locate_tol_hz: 0.004,
            max_points: 4000,
            max_branches: 8,
            shooting: ShootingOptions::default(),
        }
    }
}

/// What happens to a branch at a [`SpecialPoint`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum SpecialKind {
    /// A real multiplier through -1.
    PeriodDoubling,
    /// A real multiplier through +1: the branch turns back (followed around it by
    /// pseudo-arclength, or ending there where that fails too).
    Fold,
    /// A complex pair of multipliers through the unit circle.
    NeimarkSacker,
    /// Lift-off appears or disappears.
    Grazing,
}

// Stable names, as in CSV files.
stable_names!(SpecialKind, "special point", {
    PeriodDoubling => "period_doubling",
    Fold => "fold",
    NeimarkSacker => "neimark_sacker",
    Grazing => "grazing",
});

/// One solved orbit of a branch.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BranchPoint {
    /// Excitation frequency, Hz.
    pub freq_hz: f64,
    /// Period in exciter periods.
    pub period: u32,
    /// The multiplier of largest modulus.
    pub leading: Multiplier,
    /// Every multiplier inside the unit circle.
    pub stable: bool,
    /// The largest soil force of each exciter period of the orbit, N (`period` values).
    pub peak_force_n: Vec<f64>,
    /// The smallest soil force over the orbit, N (0 where the plate flies).
    pub min_force_n: f64,
    /// Touchdowns over one orbit (`period` exciter periods).
    pub touchdowns: u32,
    /// Newton iterations at this point.
    pub newton_iterations: u32,
}

/// A located change of a branch.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SpecialPoint {
    /// What changes.
    pub kind: SpecialKind,
    /// Where, Hz.
    pub freq_hz: f64,
    /// The bracket the bisection ended with, Hz (`freq_hz` inside it).
    pub bracket_hz: [f64; 2],
    /// Period of the branch (for a period doubling met from the doubled side: of the orbit it
    /// merges into).
    pub period: u32,
    /// The leading multiplier on the bracket's side nearer the start of the branch (for a
    /// period doubling met from the doubled side, where the branch merges into the orbit it
    /// was born from: that orbit's, as the doubling is its own).
    pub multiplier: Multiplier,
    /// Stable before (towards the branch's start) the point.
    pub stable_before: bool,
    /// Stable after it.
    pub stable_after: bool,
}

/// Why a branch stopped.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum BranchEnd {
    /// It reached the end of the frequency range.
    Reached,
    /// Newton failed with the smallest step, just beyond `freq_hz`.
    Lost {
        /// The last frequency solved, Hz.
        freq_hz: f64,
        /// Newton's last error.
        reason: OrbitFailure,
    },
    /// `max_points` points.
    TooManyPoints,
    /// At `freq_hz` the orbit closed after fewer periods: it merged with the period-`period`
    /// orbit it was born from (at a period doubling).
    Merged {
        /// The first frequency where it closes after `period` periods, Hz.
        freq_hz: f64,
        /// The shorter period.
        period: u32,
    },
}

/// A continued branch of periodic orbits.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Branch {
    /// Period of its orbits.
    pub period: u32,
    /// The points, in the order continued (increasing or decreasing frequency).
    pub points: Vec<BranchPoint>,
    /// Special points, in the same order.
    pub special: Vec<SpecialPoint>,
    /// Why it stopped.
    pub end: BranchEnd,
}

/// A solved orbit, ready to be continued: the orbit at a section chosen away from its events.
#[derive(Debug, Clone)]
pub(crate) struct Solved {
    params: ModelParams,
    orbit: PeriodicOrbit,
    /// Exciter angle `θ t0 + φ0` of the section, rad in `[0, 2π)`.
    angle_rad: f64,
    point: BranchPoint,
    scale: Reduced,
}

impl Solved {
    /// The orbit (multipliers, state at the section).
    pub(crate) fn orbit(&self) -> &PeriodicOrbit {
        &self.orbit
    }
}

/// Errors of the continuation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ContinuationError {
    /// The motion from rest at the start frequency is not periodic.
    #[error("at {freq_hz} Hz the motion from rest is {mode}, not a periodic orbit to continue")]
    NotPeriodic {
        /// The start frequency, Hz.
        freq_hz: f64,
        /// Its classification.
        mode: &'static str,
    },
    /// Newton's method failed on the start orbit.
    #[error("at {freq_hz} Hz: {reason}")]
    Start {
        /// The start frequency, Hz.
        freq_hz: f64,
        /// What failed.
        reason: OrbitFailure,
    },
}

/// Why no orbit was found at one frequency: its parameters, its run or Newton's method. Its
/// `Display` (and its serialisation, a string) is the underlying error's.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum OrbitFailure {
    /// The parameters at that frequency are out of range.
    #[error(transparent)]
    Params(#[from] ParamError),
    /// The run on the orbit failed.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// Newton's method did not close the orbit.
    #[error(transparent)]
    Shoot(#[from] ShootError),
}

impl Serialize for OrbitFailure {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

fn with_freq(base: &ModelParams, freq_hz: f64) -> ModelParams {
    let mut p = *base;
    p.exciter.freq_hz = freq_hz;
    p
}

fn reduce_angle(a: f64) -> f64 {
    crate::model::reduce_angle_rad(a)
}

/// The attractor that the machine reaches from rest at `params` (its frequency), as a solved
/// orbit, when it is periodic.
pub(crate) fn start_from_rest(
    params: &ModelParams,
    tol: Tolerances,
    classify: &ClassifyOptions,
    opts: &ContinuationOptions,
) -> Result<Solved, ContinuationError> {
    let f = params.exciter.freq_hz;
    let err = |e: SimError| ContinuationError::Start {
        freq_hz: f,
        reason: e.into(),
    };
    let mut sim = Simulation::new(params, tol).map_err(err)?;
    attractor_of(&mut sim, classify, opts)
}

/// The attractor reached by continuing `sim` (on a period boundary), as a solved orbit.
fn attractor_of(
    sim: &mut Simulation,
    classify: &ClassifyOptions,
    opts: &ContinuationOptions,
) -> Result<Solved, ContinuationError> {
    let params = *sim.model().params();
    let f = params.exciter.freq_hz;
    let c = classify_run(sim, classify).unwrap_or_else(SteadyState::from);
    let period = match c.period {
        Some(p) if c.mode.is_periodic() => p,
        _ => {
            return Err(ContinuationError::NotPeriodic {
                freq_hz: f,
                mode: c.mode.name(),
            })
        }
    };
    let start = |e: OrbitFailure| ContinuationError::Start {
        freq_hz: f,
        reason: e,
    };
    // On the orbit, at a period boundary: re-section at the quiet angle and close it by Newton.
    let (section, scale) = quiet_section(sim, period).map_err(|e| start(e.into()))?;
    let orbit = shoot(
        &params,
        *sim.tolerances(),
        &section,
        period,
        &scale,
        &opts.shooting,
    )
    .orbit
    .map_err(|e| start(e.into()))?;
    finish(&params, *sim.tolerances(), orbit).map_err(|e| start(e.into()))
}

/// Runs `sim` (on the orbit) to the next period boundary and `period` periods on; returns the
/// section at the exciter angle farthest from every event of those periods, and the orbit's
/// coordinate scales.
fn quiet_section(sim: &mut Simulation, period: u32) -> Result<(Section, Reduced), SimError> {
    let t_period = sim.period_s();
    let boundary = (sim.t_s() / t_period).ceil() * t_period;
    sim.run_until(boundary, &mut ())?;
    let mut log = EventLog::default();
    let mut stats = PeriodStats::default();
    sim.run_periods(period as u64, &mut (&mut log, &mut stats))?;
    let offset = quiet_offset(&log.events, t_period);
    let t0 = sim.t_s() + offset * t_period;
    sim.run_until(t0, &mut ())?;
    let scale = orbit_scale(stats.periods(), sim.model().params());
    Ok((Section::of(sim), scale))
}

/// Newton's coordinate scales for an orbit with per-period figures `figs`: the plate's and the
/// frame's peak-to-peak amplitudes (and those times θ for the velocities), the largest force.
fn orbit_scale(figs: &[crate::simulate::PeriodFigures], params: &ModelParams) -> Reduced {
    let plate = figs.iter().map(|f| f.plate_p2p_m).fold(1e-6, f64::max);
    let frame = figs.iter().map(|f| f.frame_p2p_m).fold(1e-7, f64::max);
    let force = figs
        .iter()
        .map(|f| f.peak_force_n)
        .fold(params.total_weight_n(), f64::max);
    let w = params.exciter.omega_rad_s();
    [plate, plate * w, frame, frame * w, plate, force]
}

/// The figures of a converged orbit, and the section for the next step.
fn finish(params: &ModelParams, tol: Tolerances, orbit: PeriodicOrbit) -> Result<Solved, SimError> {
    let mut sim = Simulation::with_state(
        params,
        tol,
        orbit.t0_s,
        orbit.raw_state(0.0, 0.0),
        orbit.phase,
    )?;
    let t_period = sim.period_s();
    let boundary = (orbit.t0_s / t_period).ceil() * t_period;
    sim.run_until(boundary, &mut ())?;
    let mut stats = PeriodStats::default();
    let mut log = EventLog::default();
    sim.run_periods(orbit.period as u64, &mut (&mut stats, &mut log))?;
    let figs = stats.periods();
    let point = BranchPoint {
        freq_hz: params.exciter.freq_hz,
        period: orbit.period,
        leading: orbit.leading(),
        stable: orbit.is_stable(),
        peak_force_n: figs.iter().map(|f| f.peak_force_n).collect(),
        min_force_n: figs
            .iter()
            .map(|f| f.min_force_n)
            .fold(f64::INFINITY, f64::min),
        touchdowns: log
            .events
            .iter()
            .filter(|e| e.kind == EventKind::Touchdown)
            .count() as u32,
        newton_iterations: orbit.iterations,
    };
    // The next section: the quietest angle of this orbit (events move with the frequency).
    let offset = quiet_offset(&log.events, t_period);
    sim.run_until(sim.t_s() + offset * t_period, &mut ())?;
    let (y, phase) = sim.raw_state();
    let w = params.exciter.omega_rad_s();
    let orbit = PeriodicOrbit {
        t0_s: sim.t_s(),
        phase,
        state: crate::orbits::shooting::reduce(&y),
        jacobian: None,
        ..orbit
    };
    Ok(Solved {
        params: *params,
        angle_rad: reduce_angle(w * sim.t_s() + params.exciter.phase_rad),
        orbit,
        point,
        scale: orbit_scale(figs, params),
    })
}

/// The time in `[0, T)` at which the exciter has turned by `angle_rad` past its start angle; an
/// angle within rounding of a whole turn is the period boundary itself (a section a few ulp
/// before a boundary would leave the integrator a step of 1e-17 s).
fn section_time(angle_rad: f64, params: &ModelParams) -> f64 {
    let period_s = params.exciter.period_s();
    let t = reduce_angle(angle_rad) / params.exciter.omega_rad_s();
    if t < 1e-9 * period_s || t > (1.0 - 1e-9) * period_s {
        0.0
    } else {
        t
    }
}

/// The orbit of `from` continued to `freq_hz` by Newton from `from`'s state at the same
/// exciter angle.
pub(crate) fn solve_at(
    from: &Solved,
    freq_hz: f64,
    tol: Tolerances,
    opts: &ContinuationOptions,
) -> Result<Solved, OrbitFailure> {
    let params = with_freq(&from.params, freq_hz);
    params.validate()?;
    let phi0 = reduce_angle(params.exciter.phase_rad);
    let t0 = section_time(from.angle_rad - phi0, &params);
    let section = Section {
        t0_s: t0,
        y: from.orbit.raw_state(0.0, 0.0),
        phase: from.orbit.phase,
    };
    let orbit = shoot(
        &params,
        tol,
        &section,
        from.orbit.period,
        &from.scale,
        &opts.shooting,
    )
    .and_then(|o| {
        // Just past a period doubling the new orbit's two halves differ by a few per cent
        // (their distance grows as the square root of the distance to the doubling: 1e-3 of
        // the amplitude is a few micro-hertz from it), on the doubled orbit by Newton's error,
        // which near the doubling (a multiplier of P^2p near +1) is far above its tolerance:
        // frame 1's period-2 branch continued down past 47.437 Hz closed after one period to
        // only 1e-6, and ran on as period 2 without a mark.
        let strict = ShootingOptions {
            divisor_tol: MERGE_TOL,
            ..opts.shooting
        };
        minimal_period(&params, tol, o, &from.scale, &strict)
    })
    .orbit?;
    Ok(finish(&params, tol, orbit)?)
}

/// How closely, in the orbit's own scale, a period-`2p` orbit must close after `p` periods to
/// be the period-`p` orbit run twice (a branch met at its period doubling).
const MERGE_TOL: f64 = 1e-3;

/// Folds one branch is followed around (an S-shaped branch has two).
const MAX_TURNS: u32 = 4;

/// What distinguishes two points of a branch for the special points.
fn signature(p: &BranchPoint) -> (bool, bool, u32) {
    (p.stable, p.min_force_n > 0.0, p.touchdowns)
}

/// Continues `start` towards `to_hz` (up or down), with special points between neighbours.
pub(crate) fn continue_branch(
    start: &Solved,
    to_hz: f64,
    tol: Tolerances,
    opts: &ContinuationOptions,
) -> Branch {
    let mut dir = if to_hz >= start.point.freq_hz {
        1.0
    } else {
        -1.0
    };
    // Past a fold the branch runs back: it may go on to the start's end of the range.
    let [lo_hz, hi_hz] = sorted(start.point.freq_hz, to_hz);
    let mut points = vec![start.point.clone()];
    let mut special = Vec::new();
    let mut last = start.clone();
    let mut step = opts.step_hz;
    let mut turns = 0;
    let end = loop {
        if points.len() >= opts.max_points {
            break BranchEnd::TooManyPoints;
        }
        let to_hz = if dir > 0.0 { hi_hz } else { lo_hz };
        let f_last = last.point.freq_hz;
        if (to_hz - f_last) * dir <= 1e-9 {
            break BranchEnd::Reached;
        }
        let f_next = if (to_hz - f_last) * dir <= step * 1.0001 {
            to_hz
        } else {
            f_last + dir * step
        };
        match solve_at(&last, f_next, tol, opts) {
            // A period-2p branch continued through the period doubling it was born at lands on
            // the period-p orbit run twice: that is the other branch, not this one.
            // (A long step near the doubling can also jump onto it: only the smallest step
            // decides.)
            Ok(next) if next.orbit.period < start.orbit.period => {
                step *= 0.5;
                if step < opts.min_step_hz {
                    // Met from the doubled side, the period doubling of the shorter orbit: in
                    // the last bracket, as the other direction locates it (to min_step_hz).
                    special.push(SpecialPoint {
                        kind: SpecialKind::PeriodDoubling,
                        freq_hz: 0.5 * (f_last + f_next),
                        bracket_hz: sorted(f_last, f_next),
                        period: next.orbit.period,
                        multiplier: next.point.leading,
                        stable_before: last.point.stable,
                        stable_after: next.point.stable,
                    });
                    break BranchEnd::Merged {
                        freq_hz: f_next,
                        period: next.orbit.period,
                    };
                }
            }
            Ok(next) => {
                if signature(&last.point) != signature(&next.point) {
                    special.extend(locate(&last, &next, tol, opts));
                }
                points.push(next.point.clone());
                last = next;
                step = (step * 1.5).min(opts.step_hz);
            }
            Err(reason) => {
                step *= 0.5;
                if step < opts.min_step_hz {
                    let l = last.point.leading;
                    let real = l.im.abs() <= 1e-6 * l.modulus() && l.re > 0.8;
                    // A fold: around it by pseudo-arclength, and on in the other direction.
                    if real && turns < MAX_TURNS {
                        let room = opts.max_points.saturating_sub(points.len());
                        if let Some(t) = fold::turn(&last, dir, lo_hz, hi_hz, tol, opts)
                            .filter(|t| t.points.len() <= room)
                        {
                            for f in &t.folds {
                                let before =
                                    t.points[..f.past].last().map_or(&last.point, |s| &s.point);
                                let after = &t.points[f.past].point;
                                special.push(SpecialPoint {
                                    kind: SpecialKind::Fold,
                                    freq_hz: f.freq_hz,
                                    bracket_hz: f.bracket_hz,
                                    period: last.orbit.period,
                                    multiplier: before.leading,
                                    stable_before: before.stable,
                                    stable_after: after.stable,
                                });
                            }
                            points.extend(t.points.iter().map(|s| s.point.clone()));
                            last = t.points.last().cloned().unwrap_or(last);
                            dir = t.dir;
                            turns += t.folds.len() as u32;
                            // Natural continuation from a point where the branch has only just
                            // turned along the frequency: short steps first, growing.
                            step = 0.25 * opts.step_hz;
                            continue;
                        }
                    }
                    if real {
                        special.push(SpecialPoint {
                            kind: SpecialKind::Fold,
                            freq_hz: f_last,
                            bracket_hz: sorted(f_last, f_last + dir * opts.min_step_hz * 2.0),
                            period: last.orbit.period,
                            multiplier: l,
                            stable_before: last.point.stable,
                            stable_after: last.point.stable,
                        });
                    }
                    break BranchEnd::Lost {
                        freq_hz: f_last,
                        reason,
                    };
                }
            }
        }
    };
    Branch {
        period: start.orbit.period,
        points,
        special,
        end,
    }
}

fn sorted(a: f64, b: f64) -> [f64; 2] {
    if a <= b {
        [a, b]
    } else {
        [b, a]
    }
}

/// A figure of a branch point that a special point changes.
type PointKey = fn(&BranchPoint) -> u32;

/// The special points between `a` and `b` (neighbours whose signatures differ), by bisection.
fn locate(
    a: &Solved,
    b: &Solved,
    tol: Tolerances,
    opts: &ContinuationOptions,
) -> Vec<SpecialPoint> {
    let mut out = Vec::new();
    // Stability and contact change separately: one bisection for each that differs.
    let tests: [(PointKey, bool); 3] = [
        (|p| p.stable as u32, true),
        (|p| (p.min_force_n > 0.0) as u32, false),
        (|p| p.touchdowns, false),
    ];
    for (key, is_stability) in tests {
        if key(&a.point) == key(&b.point) {
            continue;
        }
        let (mut lo, mut hi) = (a.clone(), b.clone());
        while (hi.point.freq_hz - lo.point.freq_hz).abs() > 2.0 * opts.locate_tol_hz {
            let mid = 0.5 * (lo.point.freq_hz + hi.point.freq_hz);
            // From the side whose orbit is nearer in kind first; near a grazing one side's
            // section can meet the new event where the other's does not.
            match solve_at(&lo, mid, tol, opts).or_else(|_| solve_at(&hi, mid, tol, opts)) {
                Ok(m) if key(&m.point) == key(&lo.point) => lo = m,
                Ok(m) => hi = m,
                Err(_) => break,
            }
        }
        let (fl, fh) = (lo.point.freq_hz, hi.point.freq_hz);
        let f = if is_stability {
            // |μ| - 1 is smooth through the crossing: interpolate inside the bracket.
            let (ml, mh) = (
                lo.point.leading.modulus() - 1.0,
                hi.point.leading.modulus() - 1.0,
            );
            if (ml - mh).abs() > 0.0 && ml * mh <= 0.0 {
                fl + (fh - fl) * ml / (ml - mh)
            } else {
                0.5 * (fl + fh)
            }
        } else {
            0.5 * (fl + fh)
        };
        let kind = if is_stability {
            // The multiplier that crosses is the leading one on the unstable side.
            let m = if lo.point.stable {
                hi.point.leading
            } else {
                lo.point.leading
            };
            if m.im.abs() > 1e-6 * m.modulus() {
                SpecialKind::NeimarkSacker
            } else if m.re < 0.0 {
                SpecialKind::PeriodDoubling
            } else {
                SpecialKind::Fold
            }
        } else {
            SpecialKind::Grazing
        };
        // Lift-off and the first touchdown appear together: one grazing, not two.
        if kind == SpecialKind::Grazing
            && out.iter().any(|p: &SpecialPoint| {
                p.kind == kind && (p.freq_hz - f).abs() <= 2.0 * opts.locate_tol_hz
            })
        {
            continue;
        }
        out.push(SpecialPoint {
            kind,
            freq_hz: f,
            bracket_hz: sorted(fl, fh),
            period: a.orbit.period,
            multiplier: lo.point.leading,
            stable_before: lo.point.stable,
            stable_after: hi.point.stable,
        });
    }
    out.sort_by(|x, y| x.freq_hz.total_cmp(&y.freq_hz));
    if b.point.freq_hz < a.point.freq_hz {
        out.reverse();
    }
    out
}
