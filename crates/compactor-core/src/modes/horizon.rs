//! The horizon stage: a run the exponent found chaotic is watched up to `chaos_horizon_periods`,
//! because chaos can be a transient. A run that settles onto a stable orbit before the horizon is
//! labelled by the orbit (the label is the attractor), with the length of its chaotic transient.

use super::decision::Decision;
use super::figures::orbit_classification;
use super::lyapunov::LyapunovEstimate;
use super::orbit_search::{long_period_orbit, LONG_PERIOD_FACTOR};
use super::stepping::Stepping;
use super::{ClassifyOptions, SteadyState};
use crate::model::{HybridModel, PlateModel, STATE_LEN};
use crate::orbits::shooting::OrbitOf;
use crate::simulate::{SimError, Simulation, Stroboscope};

/// Periods run between two looks for a settled orbit: a look costs far less than its block
/// (the recurrence of the last samples; Newton only where they recur), and the transient's end
/// is found in the samples afterwards, so the block only bounds the periods run past it.
const WATCH_BLOCK: u64 = 250;

/// A chaotic run that settled before the horizon: the stable orbit (the run stands on it) and
/// the periods of the run before its samples followed the orbit.
pub(super) struct Settled<M: HybridModel<N> = PlateModel, const N: usize = STATE_LEN> {
    pub(super) orbit: OrbitOf<M, N>,
    pub(super) transient_periods: u64,
}

impl<M: HybridModel<N>, const N: usize> Settled<M, N> {
    /// The orbit's figures, with the transient's length and, in the note, the exponent `e`
    /// the chaotic stretch had.
    pub(super) fn classification(
        self,
        sim: &mut Simulation<M, N>,
        st: &Stepping<M, N>,
        e: LyapunovEstimate,
    ) -> Result<SteadyState, SimError> {
        let mut c = orbit_classification(sim, &self.orbit, &st.search, st.start)?;
        let transient_periods = u32::try_from(self.transient_periods).unwrap_or(u32::MAX);
        c.chaotic_transient_periods = Some(transient_periods);
        c.set_decision(Decision::SettledAfterChaos {
            period: self.orbit.period,
            transient_periods,
            exponent: e,
        });
        Ok(c)
    }
}

/// Steps the run in blocks up to the horizon; after each, [`long_period_orbit`] looks for a
/// period (up to `LONG_PERIOD_FACTOR p_max`) with which the last samples recur to
/// `loose_tol / 100` of the scale, and closes it by Newton. Chaos does not recur that closely,
/// so Newton runs only once a run has settled.
pub(super) fn watch_to_horizon<M: HybridModel<N>, const N: usize>(
    sim: &mut Simulation<M, N>,
    st: &mut Stepping<M, N>,
    opts: &ClassifyOptions,
) -> Result<Option<Settled<M, N>>, SimError> {
    let run0 = sim.counts().periods - st.start.periods;
    let horizon = opts.chaos_horizon_periods;
    let keep = 2 * LONG_PERIOD_FACTOR * opts.p_max + 1;
    let mut watched: Vec<M::Section> = Vec::new();
    let (scale, ranges, floor) = (st.scale, st.ranges, st.floor);
    while run0 + (watched.len() as u64) < horizon {
        let n = WATCH_BLOCK.min(horizon - run0 - watched.len() as u64);
        let mut strobe = Stroboscope::default();
        sim.run_periods(n, &mut strobe)?;
        watched.extend(strobe.samples.iter().map(|s| s.1));
        let tail = &watched[watched.len().saturating_sub(keep)..];
        if let Some(orbit) =
            long_period_orbit(sim, tail, &scale, &ranges, &floor, opts, &mut st.search)?
        {
            let from = follows_from(&watched, orbit.period as usize, &scale, opts.loose_tol);
            return Ok(Some(Settled {
                orbit,
                transient_periods: run0 + from as u64,
            }));
        }
    }
    Ok(None)
}

/// The index of the first sample from which every later one lies within `tol` of the scale of
/// the settled cycle (the last `p` samples) in its residue class mod `p`: where the transient
/// ended, seen from the end.
pub(super) fn follows_from<S: AsRef<[f64]>>(samples: &[S], p: usize, scale: &S, tol: f64) -> usize {
    let n = samples.len();
    let scale = scale.as_ref();
    if p == 0 || n < p {
        return n;
    }
    let off = |k: usize| {
        let (x, cycle) = (
            samples[k].as_ref(),
            samples[n - p + (k + p - n % p) % p].as_ref(),
        );
        (0..scale.len()).any(|i| {
            let d = ((x[i] - cycle[i]) / scale[i]).abs();
            d.is_nan() || d > tol
        })
    };
    (0..n).rev().find(|&k| off(k)).map_or(0, |k| k + 1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::modes::orbit_search::recurring_periods;
    use crate::simulate::SECTION_LEN;

    /// A deterministic irregular sequence (the logistic map at r = 4, chaotic) for 600 samples,
    /// then a period-3 cycle approached geometrically (factor 0.8 a sample) from where the
    /// chaos left off.
    fn chaos_then_cycle(settle_at: usize, n: usize) -> Vec<[f64; SECTION_LEN]> {
        let cycle = [0.2, 0.5, 0.9];
        let mut x = 0.123_f64;
        let mut out = Vec::new();
        for k in 0..n {
            if k < settle_at {
                x = 4.0 * x * (1.0 - x);
                out.push([x, 1.0 - x, x * x, 0.5 * x, x, -x]);
            } else {
                let c = cycle[k % 3];
                let e = 0.8f64.powi((k - settle_at) as i32) * (x - c);
                let v = c + e;
                out.push([v, 1.0 - v, v * v, 0.5 * v, v, -v]);
            }
        }
        out
    }

    #[test]
    fn a_settled_cycle_recurs_and_its_transient_ends_where_the_samples_follow_it() {
        let scale = [1.0; SECTION_LEN];
        let s = chaos_then_cycle(600, 900);
        // The cycle recurs closely with its period (and its multiples), the chaos with none.
        let p = recurring_periods(&s, &scale, 1e-4, 100);
        assert_eq!(p.first(), Some(&3), "{p:?}");
        assert!(recurring_periods(&s[..600], &scale, 1e-4, 100).is_empty());
        // Within 0.05: 0.8^k |x - c| <= 0.05 takes at most 14 samples (|x - c| < 1), so the
        // transient ends between sample 600 and 614, not inside the chaos.
        let from = follows_from(&s, 3, &scale, 0.05);
        assert!((600..=614).contains(&from), "{from}");
        // A run still chaotic at its end follows only its own last cycle.
        assert_eq!(follows_from(&s[..600], 3, &scale, 0.05), 597);
    }
}
