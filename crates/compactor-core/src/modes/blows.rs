//! The local extrema of the plate's total soil force over a run ([`ForceExtremaLog`]), for a
//! model whose figures tell two blows within one contact from one
//! ([`HybridModel::LOGS_FORCE_EXTREMA`]): the rocking plate's double impact is a dip of the
//! total force between its edges' blows (docs/model.md, "Modes per edge").

use crate::model::{ForceExtremum, HybridModel, Transition};
use crate::simulate::{Observer, StepView};

/// The extrema of the total soil force, from samples at the quarter points and the end of each
/// step and on both sides of each reset. Between events the force is smooth, so a crest or a
/// trough between samples a quarter step apart is missed by about `(π h / 4w)²/8` of the blow
/// for steps `h` in a blow of width `w` (below 1e-3 with ten steps a blow); where the other edge
/// lands, the total force has a corner at the event, which is sampled exactly.
#[derive(Debug, Clone, Default)]
pub(super) struct ForceExtremaLog {
    /// The extrema so far, in time order.
    pub(super) extrema: Vec<ForceExtremum>,
    last: Option<(f64, f64)>,
    rising: Option<bool>,
    /// The first samples, for [`ForceExtremaLog::close_cycle`].
    opening: Vec<(f64, f64)>,
}

/// Samples kept from the start of a run: more than a step's, so that a turn at the start shows.
const OPENING: usize = 9;

impl ForceExtremaLog {
    /// Ends a run over whole periods of an orbit (its state at the end that of its start) as
    /// a cycle: the first samples, one cycle of `duration_s` later, continue the last, so
    /// that a turn of the force at the run's start is logged at its end.
    pub(super) fn close_cycle(&mut self, duration_s: f64) {
        let opening = std::mem::take(&mut self.opening);
        for &(t, f) in opening.iter().skip(1) {
            self.add(t + duration_s, f);
        }
    }

    fn add(&mut self, t_s: f64, force_n: f64) {
        if let Some((t, f)) = self.last {
            let rising = if force_n > f {
                Some(true)
            } else if force_n < f {
                Some(false)
            } else {
                None
            };
            if let Some(up) = rising {
                if self.rising == Some(!up) {
                    self.extrema.push(ForceExtremum {
                        t_s: t,
                        force_n: f,
                        max: !up,
                    });
                }
                self.rising = Some(up);
            }
        }
        self.last = Some((t_s, force_n));
        if self.opening.len() < OPENING {
            self.opening.push((t_s, force_n));
        }
    }
}

impl<M: HybridModel<N>, const N: usize> Observer<M, N> for ForceExtremaLog {
    fn on_step(&mut self, step: &StepView<'_, M, N>) {
        const PARTS: usize = 4;
        if !M::LOGS_FORCE_EXTREMA {
            return;
        }
        let (a, b) = (step.t_start_s, step.t_end_s);
        if self.last.is_none() {
            self.add(a, M::section_force_n(&step.section_at(a).0));
        }
        for i in 1..=PARTS {
            let t = if i == PARTS {
                b
            } else {
                a + (b - a) * i as f64 / PARTS as f64
            };
            self.add(t, M::section_force_n(&step.section_at(t).0));
        }
    }

    fn on_event(&mut self, e: &M::Event, before: &M::Observed, after: &M::Observed) {
        if !M::LOGS_FORCE_EXTREMA {
            return;
        }
        self.add(e.t_s(), M::section_force_n(&M::observed_section(before).0));
        self.add(e.t_s(), M::section_force_n(&M::observed_section(after).0));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two blows with a trough between them, a flat stretch of flight after: the crests and
    /// the troughs, each once, at the samples where the force turns.
    #[test]
    fn the_log_keeps_each_turn_of_the_force_once() {
        let mut log = ForceExtremaLog::default();
        for (t, f) in [
            (0.0, 0.0),
            (1.0, 5.0),
            (2.0, 3.0),
            (3.0, 3.0),
            (4.0, 8.0),
            (5.0, 0.0),
            (6.0, 0.0),
            (7.0, 1.0),
        ] {
            log.add(t, f);
        }
        let turns: Vec<(f64, f64, bool)> = log
            .extrema
            .iter()
            .map(|e| (e.t_s, e.force_n, e.max))
            .collect();
        assert_eq!(
            turns,
            [
                (1.0, 5.0, true),
                (3.0, 3.0, false),
                (4.0, 8.0, true),
                (6.0, 0.0, false)
            ]
        );
    }
}
