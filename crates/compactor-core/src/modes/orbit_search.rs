//! The orbit search of one cell: Newton's method ([`crate::orbits::shooting`]) where the
//! stroboscopic samples nearly recur, and the test that the run from rest goes to the orbit
//! found (it follows the orbit's linearisation).

use super::extremes::{reduced_scale, RangesOf};
use super::period::quiet_offset;
use super::stepping::Reached;
use super::ClassifyOptions;
use crate::model::{HybridModel, PlateModel, STATE_LEN};
use crate::orbits::shooting::{minimal_period_of, shoot_model, Multiplier, OrbitOf, Section};
use crate::simulate::{SimError, Simulation};

/// The state of the orbit search of one cell: what was tried and what it cost.
#[derive(Debug)]
pub(super) struct OrbitSearch<M: HybridModel<N> = PlateModel, const N: usize = STATE_LEN> {
    attempts: u32,
    pub(super) iterations: u32,
    pub(super) periods_integrated: u64,
    /// The loose residual at the last attempt of each period.
    tried: Vec<(usize, f64)>,
    /// The most telling unstable orbit found (see [`note_unstable`](Self::note_unstable)).
    pub(super) unstable: Option<OrbitOf<M, N>>,
    /// A stable orbit the run has not gone to (yet: it is checked again at the next chunks;
    /// for good: a coexisting attractor).
    pub(super) elsewhere: Option<OrbitOf<M, N>>,
    /// A barely stable orbit near which the run creeps (see [`look_inside`](Self::look_inside)),
    /// with the run standing at its section.
    pub(super) marginal: Option<(OrbitOf<M, N>, Simulation<M, N>)>,
    /// How often `elsewhere` was checked again without a new search.
    pending_checks: u32,
    last_error: Option<String>,
}

impl<M: HybridModel<N>, const N: usize> Default for OrbitSearch<M, N> {
    fn default() -> Self {
        Self {
            attempts: 0,
            iterations: 0,
            periods_integrated: 0,
            tried: Vec::new(),
            unstable: None,
            elsewhere: None,
            marginal: None,
            pending_checks: 0,
            last_error: None,
        }
    }
}

impl<M: HybridModel<N>, const N: usize> OrbitSearch<M, N> {
    /// Tries Newton on the periods whose samples nearly recur; returns the orbit and a run
    /// standing on it at its section when a stable one is found that the run goes to.
    pub(super) fn seek(
        &mut self,
        sim: &Simulation<M, N>,
        samples: &[M::Section],
        scale: &M::Reduced,
        chunk_events: &[M::Event],
        opts: &ClassifyOptions,
    ) -> Result<Option<Reached<M, N>>, SimError> {
        if opts.max_shooting_attempts == 0 {
            return Ok(None);
        }
        let section_scale = M::recurrence_scale(scale);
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
            let (model, tol) = (sim.model(), *sim.tolerances());
            let result = shoot_model(model, tol, &section, p as u32, scale, &opts.shooting)
                .and_then(|o| minimal_period_of(model, tol, o, scale, &opts.shooting))
                .counted(&mut self.periods_integrated);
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
    fn note_unstable(&mut self, orbit: OrbitOf<M, N>) {
        let rank = |o: &OrbitOf<M, N>| (!is_complex(&o.leading()), o.period);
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
    pub(super) fn look_inside(
        &mut self,
        sim: &Simulation<M, N>,
        scale: &M::Reduced,
        events: &[M::Event],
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
            let result = shoot_model(
                sim.model(),
                *sim.tolerances(),
                &section,
                p,
                scale,
                &opts.shooting,
            )
            .counted(&mut self.periods_integrated);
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
    pub(super) fn stand_on(
        mut probe: Simulation<M, N>,
        orbit: OrbitOf<M, N>,
    ) -> Result<Reached<M, N>, SimError> {
        let (y, _) = probe.raw_state();
        let on = probe.model().expand_like(&orbit.state, orbit.phase, &y);
        probe.set_state(on, orbit.phase)?;
        Ok((orbit, probe))
    }

    /// The message of the last failed Newton attempt.
    pub(super) fn last_error(&self) -> Option<&str> {
        self.last_error.as_deref()
    }
}

/// Periods `p <= p_max` whose last two sample pairs `x_k`, `x_{k-p}` agree to `loose_tol` of the
/// scale, smallest `p` first, with that residual. Periods 1 and 2 are candidates up to ten times
/// `loose_tol`: a slowly decaying transient that turns (a complex multiplier) can recur better
/// after many periods than after one or two, and Newton's basin is wide.
pub(super) fn near_recurrences<S: AsRef<[f64]>>(
    samples: &[S],
    scale: &S,
    opts: &ClassifyOptions,
) -> Vec<(usize, f64)> {
    let scale = scale.as_ref();
    let n = samples.len();
    let mut out = Vec::new();
    for p in 1..=opts.p_max {
        if n < p + 2 {
            break;
        }
        let mut r: f64 = 0.0;
        for k in [n - 1, n - 2] {
            let (a, b) = (samples[k].as_ref(), samples[k - p].as_ref());
            for i in 0..scale.len() {
                let d = ((a[i] - b[i]) / scale[i]).abs();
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
fn goes_to<M: HybridModel<N>, const N: usize>(
    probe: &mut Simulation<M, N>,
    orbit: &OrbitOf<M, N>,
    scale: &M::Reduced,
    opts: &ClassifyOptions,
) -> Result<bool, SimError> {
    const AT_ORBIT: f64 = 1e-6;
    let Some(jac) = &orbit.jacobian else {
        return Ok(false);
    };
    let jac = jac.as_ref();
    let free = &M::free_coords(orbit.phase)[..];
    let sc = scale.as_ref();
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
        let (ev, nv) = (e.as_ref(), next.as_ref());
        for &i in free {
            let row = jac[i].as_ref();
            let predicted: f64 = free.iter().map(|&k| row[k] * ev[k]).sum();
            off = nan_max(off, ((nv[i] - predicted) / sc[i]).abs());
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
pub(super) fn long_period_orbit<M: HybridModel<N>, const N: usize>(
    sim: &mut Simulation<M, N>,
    samples: &[M::Section],
    scale: &M::Section,
    ranges: &RangesOf<M, N>,
    floor: &M::Section,
    opts: &ClassifyOptions,
    search: &mut OrbitSearch<M, N>,
) -> Result<Option<OrbitOf<M, N>>, SimError> {
    let tol = opts.loose_tol / 100.0;
    let candidates = recurring_periods(samples, scale, tol, LONG_PERIOD_FACTOR * opts.p_max);
    let rscale = reduced_scale::<M, N>(ranges, floor);
    let model = sim.model().clone();
    let tol_ = *sim.tolerances();
    let mut tried: Vec<u32> = Vec::new();
    for p in candidates {
        if tried.len() >= LONG_PERIOD_ATTEMPTS {
            break;
        }
        let mut probe = sim.clone();
        probe.run_until(sim.t_s() + 0.5 * sim.period_s(), &mut ())?;
        let section = Section::of(&probe);
        let orbit = shoot_model(&model, tol_, &section, p as u32, &rscale, &opts.shooting)
            .and_then(|o| minimal_period_of(&model, tol_, o, &rscale, &opts.shooting))
            .counted(&mut search.periods_integrated);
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

/// The periods `p <= max_p` (with more than `2 p` samples) with which the last `p` stroboscopic
/// `samples` recur to `tol` of the scale, in the order Newton should try them.
pub(super) fn recurring_periods<S: AsRef<[f64]>>(
    samples: &[S],
    scale: &S,
    tol: f64,
    max_p: usize,
) -> Vec<usize> {
    let n = samples.len();
    let scale = scale.as_ref();
    // Every period whose last `p` samples recur, with the worst recurrence of those samples.
    // Near the end of a period-doubling cascade the attractor's half period recurs nearly as well
    // as the period itself (a period-64 orbit recurs at 32 to 1e-3 of the amplitude, at 64 to the
    // integration error): the periods that recur within ten times the best residual come first,
    // smallest first (a multiple of the period recurs as well as the period), then the others by
    // residual. An unstable orbit at one candidate sends Newton to the next.
    // The worst recurrence, or `None` as soon as one pair misses `tol` (most periods of a
    // chaotic run miss at the first pair, so a look costs about `max_p` comparisons).
    let residual = |p: usize| {
        let mut worst = 0.0f64;
        for k in n - p..n {
            let (a, b) = (samples[k].as_ref(), samples[k - p].as_ref());
            for i in 0..scale.len() {
                let d = ((a[i] - b[i]) / scale[i]).abs();
                worst = worst.max(d);
                if worst >= tol {
                    return None;
                }
            }
        }
        Some(worst)
    };
    let mut candidates: Vec<(usize, f64)> = (1..=max_p)
        .take_while(|p| n > 2 * p)
        .filter_map(|p| Some((p, residual(p)?)))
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
    candidates.into_iter().map(|c| c.0).collect()
}

/// A stable orbit with a leading multiplier at least this large is "barely stable": a run from
/// rest approaches it too slowly to verify within the classifier's budget.
const MARGINAL_MODULUS: f64 = 0.99;

/// ... and one at most this far above 1 is at its bifurcation to within the finite-difference
/// Jacobian's accuracy.
const MARGINAL_EXCESS: f64 = 1e-3;

/// The largest scaled distance, in the orbit's free coordinates, between `sim`'s state and the
/// orbit (infinite in another phase).
fn orbit_distance<M: HybridModel<N>, const N: usize>(
    sim: &Simulation<M, N>,
    orbit: &OrbitOf<M, N>,
    scale: &M::Reduced,
) -> f64 {
    deviation(sim, orbit).map_or(f64::INFINITY, |e| {
        scaled_size(&e, &M::free_coords(orbit.phase), scale)
    })
}

/// The run's deviation from the orbit in reduced coordinates, on the orbit's free coordinates
/// (zero on the others); `None` in another soil phase.
fn deviation<M: HybridModel<N>, const N: usize>(
    sim: &Simulation<M, N>,
    orbit: &OrbitOf<M, N>,
) -> Option<M::Reduced> {
    let (y, phase) = sim.raw_state();
    if phase != orbit.phase {
        return None;
    }
    let u = sim.model().reduce(&y);
    let mut e = M::Reduced::default();
    for i in M::free_coords(orbit.phase) {
        e.as_mut()[i] = u.as_ref()[i] - orbit.state.as_ref()[i];
    }
    Some(e)
}

/// The largest component of `e` on `free`, each relative to its scale; a NaN counts as
/// infinitely far.
fn scaled_size<R: AsRef<[f64]>>(e: &R, free: &[usize], scale: &R) -> f64 {
    let (e, scale) = (e.as_ref(), scale.as_ref());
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
pub(super) fn is_complex(m: &Multiplier) -> bool {
    m.im.abs() > 1e-6 * m.modulus()
}

/// Candidate periods [`long_period_orbit`] closes by Newton in one look, smallest first.
const LONG_PERIOD_ATTEMPTS: usize = 3;

/// Periods up to this multiple of `p_max` are looked for in the Lyapunov window.
pub(crate) const LONG_PERIOD_FACTOR: usize = 8;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::modes::extremes::section_scale;
    use crate::modes::tests_common::linear_contact;
    use crate::ode::Tolerances;
    use crate::simulate::Stroboscope;

    #[test]
    fn newton_closes_the_linear_cells_period_one_orbit_where_its_samples_recur() {
        let mut sim = Simulation::new(&linear_contact(), Tolerances::default()).unwrap();
        let opts = ClassifyOptions::default();
        let (mut strobe, mut ranges, mut log) = (
            Stroboscope::default(),
            RangesOf::<PlateModel, STATE_LEN>::default(),
            crate::simulate::EventLog::default(),
        );
        sim.run_periods(200, &mut (&mut strobe, &mut ranges, &mut log))
            .unwrap();
        let floor = sim.model().section_floor();
        let samples: Vec<_> = strobe.samples.iter().map(|s| s.1).collect();
        let scale = section_scale(&ranges, &floor);
        assert_eq!(
            near_recurrences(&samples, &scale, &opts)
                .first()
                .map(|r| r.0),
            Some(1)
        );
        let mut search = OrbitSearch::default();
        let (orbit, _) = search
            .seek(
                &sim,
                &samples,
                &reduced_scale::<PlateModel, STATE_LEN>(&ranges, &floor),
                &log.events,
                &opts,
            )
            .unwrap()
            .expect("the period-1 orbit");
        assert_eq!(orbit.period, 1);
        assert!(search.iterations > 0 && search.elsewhere.is_none());
    }
}
