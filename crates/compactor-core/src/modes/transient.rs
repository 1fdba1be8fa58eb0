//! The transient stage: the first periods of a run from rest, where only the orbit search looks.

use super::stepping::{Reached, Stepping};
use super::ClassifyOptions;
use crate::model::HybridModel;
use crate::simulate::{EventLog, PeriodStats, SimError, Simulation, Stroboscope};

/// Runs the transient (`transient_periods`, at most `max_periods`): `search_after_periods`
/// unobserved, then chunks the orbit search looks at. Returns the orbit when the search finds
/// one the run goes to; otherwise what the transient recorded is dropped, its last chunk's
/// amplitudes and the search's state kept.
pub(super) fn run_transient<M: HybridModel<N>, const N: usize>(
    sim: &mut Simulation<M, N>,
    st: &mut Stepping<M, N>,
    opts: &ClassifyOptions,
) -> Result<Option<Reached<M, N>>, SimError> {
    let transient = opts.transient_periods.min(opts.max_periods);
    let search_after = opts.search_after_periods.min(transient);
    sim.run_periods(search_after, &mut ())?;
    st.run = search_after;
    while st.run < transient {
        if let Some(reached) = st.chunk(sim, opts, transient)? {
            return Ok(Some(reached));
        }
    }
    st.strobe = Stroboscope::default();
    st.periods = PeriodStats::default();
    st.log = EventLog::default();
    st.blows = Default::default();
    Ok(None)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::modes::tests_common::{linear_contact, linear_contact_after_transient};
    use crate::ode::Tolerances;

    #[test]
    fn linear_contact_goes_to_its_period_one_orbit_within_the_transient() {
        let mut sim = Simulation::new(&linear_contact(), Tolerances::default()).unwrap();
        let opts = ClassifyOptions::default();
        let mut st = Stepping::new(&sim, &opts);
        let (orbit, on) = run_transient(&mut sim, &mut st, &opts)
            .unwrap()
            .expect("an orbit within the transient");
        assert_eq!(orbit.period, 1);
        assert!(orbit.is_stable(), "{orbit:?}");
        assert!(st.run <= opts.transient_periods, "{}", st.run);
        // The run stands on the orbit at its section.
        let off = (on.t_s() - orbit.t0_s).rem_euclid(on.period_s());
        assert!(off.min(on.period_s() - off) < 1e-9 * on.period_s(), "{off}");
    }

    #[test]
    fn without_newton_the_transient_ends_with_nothing_and_its_records_dropped() {
        let (_, st, opts) = linear_contact_after_transient();
        assert_eq!(st.run, opts.transient_periods.min(opts.max_periods));
        assert!(st.strobe.samples.is_empty() && st.log.events.is_empty());
        assert!(
            st.ranges.span(4) > 0.0,
            "the last chunk's amplitudes are kept"
        );
    }
}
