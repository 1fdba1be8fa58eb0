//! [`classify`]: the steady state of a run from rest, by the orbit search, long time stepping,
//! the Lyapunov exponent and the torus test.

use super::decision::{Decision, NoOrbit, OrbitFacts};
use super::exponent::{exponent_evidence, Evidence};
use super::figures::{orbit_classification, set_counts, window_classification};
use super::horizon::watch_to_horizon;
use super::lyapunov::LyapunovEstimate;
use super::orbit_search::is_complex;
use super::stepping::{step_until_period, Stepped, Stepping};
use super::transient::run_transient;
use super::verdict::{verdict, Weighed};
use super::{ClassifyOptions, Mode, SteadyState, StopReason};
use crate::model::rocking::RockingGeometry;
use crate::model::HybridModel;
use crate::ode::Tolerances;
use crate::scenario::params::ModelParams;
use crate::simulate::{SimError, Simulation};

/// Classifies the steady state of `params` from MODEL.md's default initial state.
pub fn classify(
    params: &ModelParams,
    tol: Tolerances,
    opts: &ClassifyOptions,
) -> Result<SteadyState, ClassifyError> {
    let mut sim = Simulation::new(params, tol).map_err(ClassifyError::before_run)?;
    classify_run(&mut sim, opts)
}

/// Classifies the steady state of the rocking plate with `params` and `geometry` from its
/// static equilibrium, as [`classify`] the vertical model's.
pub fn classify_rocking(
    params: &ModelParams,
    geometry: &RockingGeometry,
    tol: Tolerances,
    opts: &ClassifyOptions,
) -> Result<SteadyState, ClassifyError> {
    let mut sim = Simulation::rocking(params, geometry, tol).map_err(ClassifyError::before_run)?;
    classify_run(&mut sim, opts)
}

/// Classifies the steady state reached by continuing `sim` (which must stand on a period
/// boundary). On return `sim` stands at the end of the classified stretch, so a sweep can start
/// its next cell from there.
pub fn classify_run<M: HybridModel<N>, const N: usize>(
    sim: &mut Simulation<M, N>,
    opts: &ClassifyOptions,
) -> Result<SteadyState, ClassifyError> {
    classify_inner(sim, opts).map_err(|(stage, error)| {
        let counts = sim.counts();
        ClassifyError {
            stage,
            error,
            periods_run: counts.periods,
            steps: counts.steps,
            events: counts.events(),
        }
    })
}

/// The stage of [`classify`] a run failed in, in the order they run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Stage {
    /// Setting the run up (the parameters validated, the integrator started): nothing ran.
    Setup,
    /// The transient from rest, watched by the orbit search alone.
    Transient,
    /// Time stepping: the orbit search and the period test, chunk by chunk.
    Stepping,
    /// The figures of the periodic orbit the run reached, measured on a run along it.
    OrbitFigures,
    /// The largest Lyapunov exponent's window, for a run without a period.
    Exponent,
    /// The verdict on a run without a period: a long or marginal orbit's figures.
    Verdict,
    /// The watch of a chaotic run up to the horizon, and the orbit it settled onto.
    Horizon,
}

/// A classification that could not finish: the stage it stopped in, the run's error (its
/// cause and time: a parameter out of range, a step size underflow, a non-finite state, a step
/// limit reached, ...), and what the simulation had run until then (all of it, from its start).
/// Its `Display` is the run's error alone, the text a table writes as the cell's `error`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{error}")]
pub struct ClassifyError {
    /// The stage the run failed in.
    pub stage: Stage,
    /// Why the run failed.
    pub error: SimError,
    /// Exciter periods the simulation had run.
    pub periods_run: u64,
    /// Accepted integrator steps.
    pub steps: u64,
    /// Events located.
    pub events: u64,
}

impl ClassifyError {
    /// A run that failed before it started (its simulation could not be set up): nothing run.
    pub(crate) fn before_run(error: SimError) -> Self {
        Self {
            stage: Stage::Setup,
            error,
            periods_run: 0,
            steps: 0,
            events: 0,
        }
    }
}

/// The stages in turn: the transient (the orbit search alone), time stepping (orbit search and
/// period test), for a run without a period the exponent and the verdict, and for a chaotic one
/// the watch up to the horizon; an error with the stage it came from.
fn classify_inner<M: HybridModel<N>, const N: usize>(
    sim: &mut Simulation<M, N>,
    opts: &ClassifyOptions,
) -> Result<SteadyState, (Stage, SimError)> {
    let at = |stage: Stage| move |e: SimError| (stage, e);
    let mut st = Stepping::new(sim, opts);
    let stepped = match run_transient(sim, &mut st, opts).map_err(at(Stage::Transient))? {
        Some(reached) => Stepped::Orbit(Box::new(reached)),
        None => step_until_period(sim, &mut st, opts).map_err(at(Stage::Stepping))?,
    };
    let periods = sim.counts().periods - st.start.periods;
    let (p, early) = match stepped {
        Stepped::Orbit(reached) => {
            let (orbit, on) = *reached;
            *sim = on;
            let mut c = orbit_classification(sim, &orbit, &st.search, st.start)
                .map_err(at(Stage::OrbitFigures))?;
            c.set_decision(Decision::OrbitReached);
            return Ok(c);
        }
        Stepped::Period(p) => (Some(p), None),
        Stepped::Chaotic(e) => (None, Some(e)),
        Stepped::MaxPeriods => (None, None),
    };
    let mut c = window_classification(sim.model(), &st, p, opts);
    if let Some(p) = p {
        let no_orbit = NoOrbit::of(&st.search);
        c.set_decision(Decision::PeriodConfirmed {
            period: p as u32,
            no_orbit,
        });
        set_counts(&mut c, sim, &st.search, st.start);
        return Ok(c);
    }
    if early.is_some() {
        c.stop = StopReason::ClearlyChaotic;
    }
    let evidence = exponent_evidence(sim, &mut st, early, opts).map_err(at(Stage::Exponent))?;
    let (mut c, decision, exponent) =
        settle(evidence, c, sim, &st, periods, opts).map_err(at(Stage::Verdict))?;
    // Chaos is what stays chaotic up to the horizon (the label is the attractor).
    if let Some(e) = exponent.filter(|_| c.mode == Mode::Chaotic) {
        if let Some(settled) = watch_to_horizon(sim, &mut st, opts).map_err(at(Stage::Horizon))? {
            return settled
                .classification(sim, &st, e)
                .map_err(at(Stage::Horizon));
        }
        set_counts(&mut c, sim, &st.search, st.start);
    }
    c.lyapunov_per_s = exponent.map(|e| e.per_s);
    c.lyapunov_error_per_s = exponent.map(|e| e.error_per_s);
    c.set_decision(decision);
    Ok(c)
}

/// The label of a run without a period from the exponent stage's evidence: a long or marginal
/// orbit's figures, or the window's figures `c` with the verdict's mode; with the decision and
/// the exponent to report.
fn settle<M: HybridModel<N>, const N: usize>(
    evidence: Evidence<M, N>,
    mut c: SteadyState,
    sim: &mut Simulation<M, N>,
    st: &Stepping<M, N>,
    periods: u64,
    opts: &ClassifyOptions,
) -> Result<(SteadyState, Decision, Option<LyapunovEstimate>), SimError> {
    Ok(match evidence {
        Evidence::LongPeriod(orbit, exponent) => {
            let c = orbit_classification(sim, &orbit, &st.search, st.start)?;
            let (period, p_max) = (orbit.period, opts.p_max);
            let d = match exponent {
                None => Decision::LongPeriodReached {
                    period,
                    p_max,
                    periods: st.run,
                },
                Some(exponent) => Decision::LongPeriodInWindow {
                    period,
                    p_max,
                    exponent,
                },
            };
            (c, d, exponent)
        }
        Evidence::Marginal(orbit, mut on, exponent) => {
            let c = orbit_classification(&mut on, &orbit, &st.search, st.start)?;
            *sim = *on;
            let (orbit, within) = (OrbitFacts::of(&orbit), opts.loose_tol);
            let no_orbit = NoOrbit::of(&st.search);
            (
                c,
                Decision::AtBifurcation {
                    orbit,
                    within,
                    exponent,
                    no_orbit,
                },
                exponent,
            )
        }
        Evidence::Exponent(exponent, curve, points) => {
            let unstable = st.search.unstable.as_ref();
            let torus = unstable
                .filter(|o| is_complex(&o.leading()))
                .map(OrbitFacts::of);
            let no_orbit = NoOrbit::of(&st.search);
            let w = Weighed {
                exponent,
                curve,
                points,
                torus,
                periods,
                no_orbit,
            };
            let (mode, d) = verdict(w, opts);
            if let Some(o) = torus.filter(|_| mode == Mode::QuasiPeriodic) {
                (c.multiplier_modulus, c.multiplier_arg_deg) = (Some(o.modulus), Some(o.arg_deg));
            }
            c.mode = mode;
            set_counts(&mut c, sim, &st.search, st.start);
            (c, d, exponent)
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::modes::tests_common::linear_contact;
    use crate::ode::SolverError;

    fn opts() -> ClassifyOptions {
        ClassifyOptions::default()
    }

    #[test]
    fn linear_continuous_contact_cell_is_continuous_contact() {
        let c = classify(&linear_contact(), Tolerances::default(), &opts()).unwrap();
        assert_eq!(c.mode, Mode::ContinuousContact, "{c:?}");
        assert_eq!(c.period, Some(1));
        assert_eq!(c.touchdowns, Some(0));
        assert!(c.min_force_n > 0.0 && c.contact_fraction == 1.0);
        assert!(c.periods_run < 2000, "stopped early: {}", c.periods_run);
        assert_eq!(c.settlement_rate_m_s, 0.0);
        assert_eq!(
            (&c.decision, &c.note),
            (&Some(Decision::OrbitReached), &None)
        );
        // What a table or journal keeps of the decision is the note, under its name.
        let json = serde_json::to_value(&c).unwrap();
        assert_eq!(json["note"], serde_json::Value::Null);
        assert!(json.get("decision").is_none(), "{json}");
        let back: SteadyState = serde_json::from_value(json).unwrap();
        assert_eq!((back.decision, back.note), (None, None));
    }

    #[test]
    fn parameters_out_of_range_are_an_error_not_a_label() {
        let mut p = linear_contact();
        p.soil.stiffness_n_per_m = -1.0;
        let e = classify(&p, Tolerances::default(), &opts()).unwrap_err();
        assert!(matches!(e.error, SimError::Invalid(_)), "{e:?}");
        assert_eq!(e.stage, Stage::Setup);
        assert_eq!((e.periods_run, e.steps, e.events), (0, 0, 0));
        let failed = SteadyState::from(e.clone());
        assert_eq!(failed.mode, Mode::Failed);
        assert_eq!(failed.error, Some(e.to_string()));
        assert_eq!((failed.decision, failed.note), (None, None));
    }

    #[test]
    fn a_run_that_fails_says_in_which_stage_and_of_what() {
        // Five step attempts per period: the first period of the run already fails.
        let tol = Tolerances {
            max_steps_per_period: 5,
            ..Tolerances::default()
        };
        let e = classify(&linear_contact(), tol, &opts()).unwrap_err();
        assert_eq!(e.stage, Stage::Transient, "{e:?}");
        let budget = |e: &ClassifyError| {
            matches!(
                e.error,
                SimError::Solver(SolverError::TooManyStepsPerPeriod {
                    period_index: 0,
                    max_steps_per_period: 5,
                    ..
                })
            )
        };
        assert!(budget(&e), "{e:?}");
        assert_eq!(e.periods_run, 0, "{e:?}");
        // Without a transient the same budget fails in time stepping.
        let no_transient = ClassifyOptions {
            transient_periods: 0,
            search_after_periods: 0,
            ..opts()
        };
        let e = classify(&linear_contact(), tol, &no_transient).unwrap_err();
        assert_eq!(e.stage, Stage::Stepping, "{e:?}");
        assert!(budget(&e), "{e:?}");
        // What a table writes of it is the run's error, its text as before the stage was kept.
        assert_eq!(e.to_string(), e.error.to_string());
        assert_eq!(
            SteadyState::from(e.clone()).error,
            Some(e.error.to_string())
        );
    }
}
