//! [`follow_attractors`]: the branches a machine meets on a slow sweep, each lost branch
//! followed by the attractor just beyond it (found by time stepping, then continued).

use super::{
    attractor_of, continue_branch, reduce_angle, section_time, solve_at, start_from_rest,
    with_freq, Branch, BranchEnd, ContinuationError, ContinuationOptions, Solved,
};
use crate::model::{HybridModel, PlateModel};
use crate::modes::ClassifyOptions;
use crate::ode::Tolerances;
use crate::scenario::params::ModelParams;
use crate::simulate::Simulation;

/// The branches a machine meets on a slow sweep from `from_hz` to `to_hz`: the orbit reached
/// from rest at `from_hz`, continued; where a stable branch loses stability (or is lost), the
/// attractor the motion goes to just beyond that point is found by time stepping from the old
/// orbit and continued in turn, up to `max_branches` branches. Each lost branch is continued
/// on as unstable (dashed in a diagram) until the range ends or Newton fails.
pub fn follow_attractors(
    base: &ModelParams,
    from_hz: f64,
    to_hz: f64,
    tol: Tolerances,
    classify: &ClassifyOptions,
    opts: &ContinuationOptions,
) -> Result<Vec<Branch>, ContinuationError> {
    let start = start_from_rest(&with_freq(base, from_hz), tol, classify, opts)?;
    let dir = if to_hz >= from_hz { 1.0 } else { -1.0 };
    let mut branches = Vec::new();
    let mut next = Some(start);
    while let Some(s) = next.take() {
        if branches.len() >= opts.max_branches {
            break;
        }
        let branch = continue_branch(&s, to_hz, tol, opts);
        // Where the branch stops being the attractor: its first loss of stability, or its end.
        let lost_at = branch
            .special
            .iter()
            .find(|p| p.stable_before && !p.stable_after)
            .map(|p| p.freq_hz)
            .or(match &branch.end {
                BranchEnd::Lost { freq_hz, .. } if s.point.stable => Some(*freq_hz),
                // Merged into the orbit it was born from: that orbit is the attractor beyond.
                BranchEnd::Merged { freq_hz, .. } => Some(*freq_hz),
                _ => None,
            });
        if let Some(f_loss) = lost_at {
            // Just beyond the point: time stepping from the old orbit, slightly disturbed.
            let f_new = f_loss + dir * 4.0 * opts.locate_tol_hz.max(0.01);
            if (to_hz - f_new) * dir > 0.0 {
                next = attractor_beyond(&s, &branch, f_new, tol, classify, opts);
            }
        }
        branches.push(branch);
    }
    Ok(branches)
}

/// The attractor at `f_hz` reached from the branch's orbit nearest to it (a little disturbed,
/// so an unstable orbit is left).
fn attractor_beyond(
    start: &Solved,
    branch: &Branch,
    f_hz: f64,
    tol: Tolerances,
    classify: &ClassifyOptions,
    opts: &ContinuationOptions,
) -> Option<Solved> {
    // Re-solve at the frequency of the branch's point nearest to `f_hz`, from the start (cheap:
    // it is on the branch). The nearest point can lie within a few millihertz of where the
    // branch ends, where Newton is all but singular (at a merge the period-2 orbit's map has a
    // multiplier of 1): then the next nearest, up to four, as a start for time stepping is all
    // it is. (From 50 Hz down, frame 1's period-2 branch re-solved at 47.4376 Hz, 1.2 mHz from
    // its merge, or not, by the last bits of its start orbit.)
    let mut points: Vec<_> = branch.points.iter().collect();
    points.sort_by(|a, b| {
        (a.freq_hz - f_hz)
            .abs()
            .total_cmp(&(b.freq_hz - f_hz).abs())
    });
    let on = points.iter().take(4).find_map(|nearest| {
        if nearest.freq_hz == start.point.freq_hz {
            Some(start.clone())
        } else {
            solve_at(start, nearest.freq_hz, tol, opts)
                .ok()
                .or_else(|| continue_to(start, nearest.freq_hz, tol, opts))
        }
    })?;
    let params = with_freq(&start.params, f_hz);
    let mut y = on.orbit.raw_state(0.0, 0.0);
    PlateModel::nudge(&mut y, 1e-4);
    let t0 = section_time(
        on.angle_rad - reduce_angle(params.exciter.phase_rad),
        &params,
    );
    let mut sim = Simulation::with_state(&params, tol, t0, y, on.orbit.phase).ok()?;
    let boundary = (t0 / sim.period_s()).ceil() * sim.period_s();
    sim.run_until(boundary, &mut ()).ok()?;
    attractor_of(&mut sim, classify, opts).ok()
}

/// `start` continued step by step to `f_hz` (where one Newton jump does not reach).
fn continue_to(
    start: &Solved,
    f_hz: f64,
    tol: Tolerances,
    opts: &ContinuationOptions,
) -> Option<Solved> {
    let mut s = start.clone();
    let dir = (f_hz - s.point.freq_hz).signum();
    while (f_hz - s.point.freq_hz) * dir > 1e-9 {
        let f = if (f_hz - s.point.freq_hz).abs() <= opts.step_hz {
            f_hz
        } else {
            s.point.freq_hz + dir * opts.step_hz
        };
        s = solve_at(&s, f, tol, opts).ok()?;
    }
    Some(s)
}
