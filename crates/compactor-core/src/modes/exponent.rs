//! The exponent stage, for a run without a period at `max_periods`: a long period in the
//! samples, the largest Lyapunov exponent with the torus test, further stepping where the run
//! still converges, and a last look for a barely stable orbit.

use super::extremes::reduced_scale;
use super::lyapunov::{lyapunov_sampled, lyapunov_to_convergence, LyapunovEstimate};
use super::orbit_search::{long_period_orbit, OrbitSearch, LONG_PERIOD_FACTOR};
use super::stepping::Stepping;
use super::torus::torus_curve;
use super::ClassifyOptions;
use crate::model::{HybridModel, PlateModel, STATE_LEN};
use crate::orbits::shooting::OrbitOf;
use crate::simulate::{SimError, Simulation, Stroboscope};

/// What the exponent stage found.
pub(super) enum Evidence<M: HybridModel<N> = PlateModel, const N: usize = STATE_LEN> {
    /// A stable orbit the run converged to (it stands on it), before the exponent's window
    /// (`None`) or during it (the exponent).
    LongPeriod(OrbitOf<M, N>, Option<LyapunovEstimate>),
    /// A barely stable orbit the run creeps along, and the run standing on it.
    Marginal(
        OrbitOf<M, N>,
        Box<Simulation<M, N>>,
        Option<LyapunovEstimate>,
    ),
    /// The exponent (where computed) and the closed curve of the stroboscopic points (its
    /// thickness and largest gap) with the number of points tested.
    Exponent(Option<LyapunovEstimate>, Option<(f64, f64)>, usize),
}

/// Gathers the evidence for a run without a period; `early` is the exponent of a run stopped
/// as clearly chaotic.
pub(super) fn exponent_evidence<M: HybridModel<N>, const N: usize>(
    sim: &mut Simulation<M, N>,
    st: &mut Stepping<M, N>,
    early: Option<LyapunovEstimate>,
    opts: &ClassifyOptions,
) -> Result<Evidence<M, N>, SimError> {
    let (scale, ranges, floor) = (st.scale, st.ranges, st.floor);
    let search = &mut st.search;
    // A period above p_max in the time-stepping samples themselves.
    if early.is_none() {
        let tail: Vec<M::Section> = st.strobe.samples.iter().map(|s| s.1).collect();
        if let Some(o) = long_period_orbit(sim, &tail, &scale, &ranges, &floor, opts, search)? {
            return Ok(Evidence::LongPeriod(o, None));
        }
    }
    let mut strobe = Vec::new();
    let (mut est, at_convergence) = if early.is_some() {
        (early, false)
    } else if opts.lyapunov_periods > 0 {
        let (e, converged) = lyapunov_to_convergence(sim, &scale, opts, &mut strobe)?;
        (Some(e), converged)
    } else {
        (None, false)
    };
    let mut curve = torus_curve(&strobe, &scale);
    let mut points = strobe.len();
    // A period above p_max, to which the run converged during the exponent's window:
    // confirmed by Newton like any other (its multipliers), and reported as such. Looked for
    // where the exponent is not positive or the samples close a curve.
    let converged_to = |sim: &mut Simulation<M, N>,
                        strobe: &[M::Section],
                        est: Option<LyapunovEstimate>,
                        curve: bool,
                        search: &mut OrbitSearch<M, N>| {
        if est.is_some_and(|e| !e.is_positive(opts) || curve) {
            long_period_orbit(sim, strobe, &scale, &ranges, &floor, opts, search)
        } else {
            Ok(None)
        }
    };
    let mut long = converged_to(sim, &strobe, est, curve.is_some(), search)?;
    // The window ended where the samples recurred but no stable orbit closes there (a torus
    // can nearly close on itself): the exponent is the window's that goes on from here, as
    // long as the rest of the longest window.
    if let (true, None, Some(e)) = (at_convergence, &long, est) {
        let rest = ClassifyOptions {
            lyapunov_max_periods: opts.lyapunov_max_periods.saturating_sub(e.periods),
            ..*opts
        };
        est = Some(lyapunov_sampled(sim, &scale, &rest, &mut strobe)?);
        curve = torus_curve(&strobe, &scale);
        points = strobe.len();
        long = converged_to(sim, &strobe, est, curve.is_some(), search)?;
    }
    // An exponent that is not positive and no curve: the run may still be converging
    // (slowly, near a fold or a torus point, or to a long period). Go on stepping, up
    // to the exponent's longest window, and look again every 1000 periods.
    if long.is_none() && curve.is_none() && est.is_some_and(|e| !e.is_positive(opts)) {
        let keep = 2 * LONG_PERIOD_FACTOR * opts.p_max + 1;
        let mut more = 0;
        let mut recent: Vec<M::Section> = Vec::new();
        while long.is_none() && curve.is_none() && more < opts.lyapunov_max_periods {
            let mut s = Stroboscope::default();
            sim.run_periods(1000, &mut s)?;
            more += 1000;
            recent.extend(s.samples.iter().map(|s| s.1));
            recent.drain(..recent.len().saturating_sub(3000));
            let tail = &recent[recent.len().saturating_sub(keep)..];
            long = long_period_orbit(sim, tail, &scale, &ranges, &floor, opts, search)?;
            if long.is_none() {
                curve = torus_curve(&recent, &scale);
                points = recent.len();
            }
        }
    }
    if let Some(orbit) = long {
        return Ok(Evidence::LongPeriod(orbit, est));
    }
    if est.is_some_and(|e| !e.is_positive(opts)) {
        let recent = st.log.events.len().saturating_sub(64);
        search.look_inside(
            sim,
            &reduced_scale::<M, N>(&ranges, &floor),
            &st.log.events[recent..],
            opts,
        )?;
    }
    if let Some((orbit, probe)) = search.marginal.take() {
        let (orbit, on) = OrbitSearch::stand_on(probe, orbit)?;
        return Ok(Evidence::Marginal(orbit, Box::new(on), est));
    }
    Ok(Evidence::Exponent(est, curve, points))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::modes::tests_common::linear_contact_after_transient;

    #[test]
    fn a_stable_linear_cell_has_a_negative_exponent_and_its_orbit_in_the_window() {
        let (mut sim, mut st, opts) = linear_contact_after_transient();
        match exponent_evidence(&mut sim, &mut st, None, &opts).unwrap() {
            Evidence::LongPeriod(orbit, Some(e)) => {
                assert_eq!(orbit.period, 1);
                assert!(e.is_negative(&opts), "{e:?}");
            }
            Evidence::LongPeriod(_, None) => panic!("found before the window"),
            Evidence::Marginal(o, ..) => panic!("marginal: {o:?}"),
            Evidence::Exponent(e, curve, _) => panic!("no orbit: {e:?} {curve:?}"),
        }
    }
}
