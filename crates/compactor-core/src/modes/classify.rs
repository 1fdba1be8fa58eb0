//! [`classify`]: the steady state of a run from rest, by the orbit search, long time stepping,
//! the Lyapunov exponent and the torus test.

use super::extremes::{reduced_scale, section_scale, Extremes, Ranges};
use super::lyapunov::{lyapunov_sampled, LyapunovEstimate};
use super::orbit_search::{
    is_complex, long_period_orbit, near_recurrences, OrbitSearch, LONG_PERIOD_FACTOR,
};
use super::period::detect_period;
use super::torus::torus_curve;
use super::{Classification, ClassifyOptions, Mode, StopReason};
use crate::model::EventKind;
use crate::ode::Tolerances;
use crate::orbits::shooting::PeriodicOrbit;
use crate::scenario::params::ModelParams;
use crate::simulate::{
    EventLog, EventRecord, PeriodStats, PeriodTotals, SimError, Simulation, Stroboscope,
    SECTION_LEN,
};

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Exciter, Load, LoadMode, Machine, Soil};

    fn opts() -> ClassifyOptions {
        ClassifyOptions::default()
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
}
