//! Every label change inside one bracket of neighbouring cells, for [`super::refine`].
//!
//! The bracket is cut into stretches between classified points (probes): first at both sides
//! of the special points of the orbits continued from its periodic ends, then on the bracket's
//! own halving grid (so its points are those bisection from the two cells visits). A stretch
//! whose two ends differ holds at least one change: the orbits of its periodic ends are
//! continued across it, then it is halved until it is at most `2 tol` wide. A stretch whose
//! ends agree can still hold a window: it is halved down to the same spacing, the widest
//! first. All within [`BoundaryOptions::max_evaluations`] classifications and
//! [`BoundaryOptions::max_changes`] changes.

use serde::Serialize;

use crate::modes::{classify, ClassifyOptions, Mode, SteadyState};
use crate::ode::Tolerances;
use crate::orbits::continuation::{
    continue_branch, start_from_rest, ContinuationOptions, SpecialKind,
};
use crate::scenario::params::ModelParams;

use super::{BoundaryKind, BoundaryOptions, Method};

/// A mode with its period: what the map's cells are compared by.
pub(super) type Label = (Mode, Option<u32>);

fn label(c: &SteadyState) -> Label {
    (c.mode, c.period)
}

/// Why a bracket may hold more changes than were found in it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Incomplete {
    /// The classifications allowed per bracket ran out before every stretch was searched.
    Evaluations {
        /// The limit ([`BoundaryOptions::max_evaluations`]).
        max: usize,
    },
    /// This many changes were found with stretches still unsearched.
    Changes {
        /// The limit ([`BoundaryOptions::max_changes`]).
        max: usize,
    },
    /// A label was seen at one point only, with other labels at the search spacing on both
    /// sides: the labels change on the scale of the search, and windows narrower than it may
    /// have been passed over (coexisting attractors, a run from rest that lands on either).
    Alternating {
        /// The first such point.
        at: f64,
        /// The search spacing there.
        spacing: f64,
    },
    /// A point of the bracket has no valid parameters.
    OutOfRange {
        /// The point.
        at: f64,
    },
}

impl std::fmt::Display for Incomplete {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Incomplete::Evaluations { max } => {
                write!(f, "the search stopped at {max} classifications")
            }
            Incomplete::Changes { max } => write!(f, "the search stopped at {max} changes"),
            Incomplete::Alternating { at, spacing } => write!(
                f,
                "the label at {at:.4} alone differs from both neighbours {spacing:.4} away: \
                 labels alternate at the search spacing"
            ),
            Incomplete::OutOfRange { at } => write!(f, "no valid parameters at {at}"),
        }
    }
}

/// One change inside a bracket, between two neighbouring probes.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Change {
    pub at: f64,
    pub bracket: [f64; 2],
    pub below: Label,
    pub above: Label,
    pub kind: BoundaryKind,
    pub method: Method,
}

/// What [`resolve`] found in one bracket.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Resolved {
    /// In increasing order of the varied quantity.
    pub changes: Vec<Change>,
    /// Why more changes may hide in the bracket; `None` when every stretch was searched down
    /// to `2 tol` and no label stood alone.
    pub incomplete: Option<Incomplete>,
}

/// A classified point of the bracket.
struct Probe {
    x: f64,
    class: SteadyState,
}

/// A stretch of a continued orbit: `label`'s orbit exists from `lo` to `hi`.
struct Covered {
    label: Label,
    lo: f64,
    hi: f64,
}

/// A special point of a continued orbit kept by [`Bracket::mark`].
struct Marked {
    at: f64,
    kind: SpecialKind,
}

struct Bracket<'a> {
    params_at: &'a dyn Fn(f64) -> Option<ModelParams>,
    tol: Tolerances,
    classify_opts: &'a ClassifyOptions,
    opts: &'a BoundaryOptions,
    /// The bracket's ends (`lo < hi`).
    lo: f64,
    hi: f64,
    /// The halving grid: `2^levels` intervals of `(hi - lo) / 2^levels <= 2 tol`.
    levels: i32,
    /// Sorted by `x`, the bracket's ends first and last.
    probes: Vec<Probe>,
    covered: Vec<Covered>,
    /// The continuations tried: from `x` to `to` (not tried again, whatever they reached).
    tried: Vec<(f64, f64)>,
    marks: Vec<Marked>,
    out_of_range: Option<f64>,
    evaluations: usize,
}

/// Every label change between `a` and `b` (two points of different labels, `a.0 < b.0`): see
/// the module docs. `first_is_freq`: `params_at` varies the excitation frequency, so periodic
/// points' orbits are continued; otherwise only the grid is classified.
pub(super) fn resolve(
    params_at: &dyn Fn(f64) -> Option<ModelParams>,
    tol: Tolerances,
    classify_opts: &ClassifyOptions,
    a: (f64, &SteadyState),
    b: (f64, &SteadyState),
    first_is_freq: bool,
    opts: &BoundaryOptions,
) -> Resolved {
    let width = b.0 - a.0;
    let mut levels = 0;
    while levels < 40 && width / 2f64.powi(levels) > 2.0 * opts.tol {
        levels += 1;
    }
    let mut br = Bracket {
        params_at,
        tol,
        classify_opts,
        opts,
        lo: a.0,
        hi: b.0,
        levels,
        probes: vec![
            Probe {
                x: a.0,
                class: a.1.clone(),
            },
            Probe {
                x: b.0,
                class: b.1.clone(),
            },
        ],
        covered: Vec::new(),
        tried: Vec::new(),
        marks: Vec::new(),
        out_of_range: None,
        evaluations: 0,
    };
    if first_is_freq {
        // Across the whole bracket from both ends: a pair of special points (a period doubling
        // and its reverse) leaves the ends' labels equal.
        br.continue_from(0, br.hi);
        let last = br.probes.len() - 1;
        br.continue_from(last, br.lo);
    }
    let stopped = loop {
        let Some((s, split)) = br.open_stretch() else {
            break None;
        };
        if br.count_changes() >= opts.max_changes {
            break Some(Incomplete::Changes {
                max: opts.max_changes,
            });
        }
        // Where a label stands alone at the search spacing, a search of that spacing cannot
        // resolve the bracket: once every change seen is located, it ends there.
        if !br.differs(s) {
            if let Some(a) = br.alternating() {
                break Some(a);
            }
        }
        let (p, q) = (br.probes[s].x, br.probes[s + 1].x);
        // The ends' orbits first: where one is periodic the change may be its bifurcation.
        if br.differs(s) && first_is_freq {
            let before = br.probes.len();
            br.continue_from(s, q);
            if br.probes.len() == before {
                br.continue_from(s + 1, p);
            }
            if br.probes.len() != before {
                continue;
            }
        }
        if br.evaluations >= opts.max_evaluations {
            break Some(Incomplete::Evaluations {
                max: opts.max_evaluations,
            });
        }
        if br.classify_at(split).is_none() {
            break Some(Incomplete::OutOfRange { at: split });
        }
    };
    let incomplete = stopped
        .or(br.out_of_range.map(|at| Incomplete::OutOfRange { at }))
        .or_else(|| br.alternating());
    Resolved {
        changes: br.changes(),
        incomplete,
    }
}

/// The coarsest point strictly inside `(p, q)` of the grid that halves `[lo, hi]` `levels`
/// times, if any.
fn grid_split(lo: f64, hi: f64, levels: i32, p: f64, q: f64) -> Option<f64> {
    let n = 2f64.powi(levels);
    let (kp, kq) = ((p - lo) / (hi - lo) * n, (q - lo) / (hi - lo) * n);
    let eps = 1e-6;
    (0..=levels).rev().find_map(|shift| {
        let m = 2f64.powi(shift);
        let k = ((kp + eps) / m).floor() * m + m;
        (k < kq - eps).then(|| lo + (hi - lo) * (k / n))
    })
}

/// Two points closer than this (relative) are one probe.
fn same_point(x: f64, y: f64) -> bool {
    (x - y).abs() <= 1e-9 * x.abs().max(y.abs()).max(1.0)
}

impl Bracket<'_> {
    fn split_point(&self, p: f64, q: f64) -> Option<f64> {
        grid_split(self.lo, self.hi, self.levels, p, q)
    }

    fn index_of(&self, x: f64) -> Option<usize> {
        self.probes.iter().position(|p| same_point(p.x, x))
    }

    /// The probe at `x`, classified now if there is none yet (`None` outside the model's
    /// range or beyond the budget).
    fn classify_at(&mut self, x: f64) -> Option<usize> {
        if let Some(i) = self.index_of(x) {
            return Some(i);
        }
        if self.evaluations >= self.opts.max_evaluations {
            return None;
        }
        let Some(p) = (self.params_at)(x) else {
            self.out_of_range.get_or_insert(x);
            return None;
        };
        self.evaluations += 1;
        let class = classify(&p, self.tol, self.classify_opts).unwrap_or_else(SteadyState::from);
        let i = self.probes.partition_point(|p| p.x < x);
        self.probes.insert(i, Probe { x, class });
        Some(i)
    }

    /// The stretch `[probes[i], probes[i + 1]]` holding `x`.
    fn stretch_of(&self, x: f64) -> usize {
        self.probes
            .partition_point(|p| p.x <= x)
            .clamp(1, self.probes.len() - 1)
            - 1
    }

    fn width(&self, s: usize) -> f64 {
        self.probes[s + 1].x - self.probes[s].x
    }

    fn is_located(&self, s: usize) -> bool {
        self.width(s) <= 2.0 * self.opts.tol * (1.0 + 1e-9)
    }

    fn differs(&self, s: usize) -> bool {
        label(&self.probes[s].class) != label(&self.probes[s + 1].class)
    }

    fn count_changes(&self) -> usize {
        (0..self.probes.len() - 1)
            .filter(|&s| self.differs(s))
            .count()
    }

    /// The next stretch to split, with its split point: a change not yet located (lowest
    /// first), else the widest.
    fn open_stretch(&self) -> Option<(usize, f64)> {
        let mut widest: Option<(usize, f64, f64)> = None;
        for s in 0..self.probes.len() - 1 {
            if self.is_located(s) {
                continue;
            }
            let Some(x) = self.split_point(self.probes[s].x, self.probes[s + 1].x) else {
                continue;
            };
            if self.differs(s) {
                return Some((s, x));
            }
            let w = self.width(s);
            if widest.is_none_or(|(_, ww, _)| w > ww) {
                widest = Some((s, w, x));
            }
        }
        widest.map(|(s, _, x)| (s, x))
    }

    /// The first probe whose label differs from both neighbours, each at most `2 tol` away.
    fn alternating(&self) -> Option<Incomplete> {
        (1..self.probes.len() - 1)
            .find(|&i| {
                self.differs(i - 1)
                    && self.differs(i)
                    && self.is_located(i - 1)
                    && self.is_located(i)
            })
            .map(|i| Incomplete::Alternating {
                at: self.probes[i].x,
                spacing: self.width(i - 1).max(self.width(i)),
            })
    }

    /// Continues the orbit of probe `i` (when periodic) to `to`, unless an orbit of its label
    /// was continued over that stretch already; every special point it passes where it is
    /// stable on one side at least is classified on both sides ([`Self::mark`]).
    fn continue_from(&mut self, i: usize, to: f64) {
        let (x, c) = (self.probes[i].x, &self.probes[i].class);
        let lab = label(c);
        let up = to >= x;
        let again = |&(y, t): &(f64, f64)| same_point(x, y) && if up { t >= to } else { t <= to };
        if !c.mode.is_periodic() || self.tried.iter().any(again) {
            return;
        }
        let (lo, hi) = if up { (x, to) } else { (to, x) };
        if self
            .covered
            .iter()
            .any(|k| k.label == lab && k.lo <= lo + 1e-12 && k.hi >= hi - 1e-12)
        {
            return;
        }
        if self.evaluations >= self.opts.max_evaluations {
            return;
        }
        let Some(params) = (self.params_at)(x) else {
            return;
        };
        self.evaluations += 1;
        self.tried.push((x, to));
        let copts = ContinuationOptions {
            step_hz: ((to - x).abs() / 4.0).min(self.opts.continuation.step_hz),
            ..self.opts.continuation
        };
        let Ok(start) = start_from_rest(&params, self.tol, self.classify_opts, &copts) else {
            return;
        };
        let branch = continue_branch(&start, to, self.tol, &copts);
        let reach = branch.points.iter().map(|p| p.freq_hz);
        self.covered.push(Covered {
            label: lab,
            lo: reach.clone().fold(x, f64::min),
            hi: reach.fold(x, f64::max),
        });
        // Where the orbit is unstable on both sides of a point, it is not what the machine
        // follows there.
        for sp in branch
            .special
            .iter()
            .filter(|p| p.stable_before || p.stable_after)
        {
            let [l, h] = sp.bracket_hz;
            if l >= self.lo && h <= self.hi {
                self.mark(sp.freq_hz, sp.kind, branch.period);
            }
        }
    }

    /// Classifies both sides (`tol` away) of a special point at `at` of a period-`period`
    /// branch, and keeps it when the labels there differ and one of them has the branch's
    /// period (the orbit is the attractor from rest on that side). A point inside a change
    /// already located is only kept (one place can hold two special points: a grazing with a
    /// period doubling).
    fn mark(&mut self, at: f64, kind: SpecialKind, period: u32) {
        let s = self.stretch_of(at);
        if !(self.differs(s) && self.is_located(s)) {
            let (p, q) = (self.probes[s].x, self.probes[s + 1].x);
            let d = self.opts.tol;
            let (Some(_), Some(_)) = (
                self.classify_at((at - d).max(p)),
                self.classify_at((at + d).min(q)),
            ) else {
                return;
            };
        }
        let s = self.stretch_of(at);
        let on_branch = |c: &SteadyState| c.mode.is_periodic() && c.period == Some(period);
        if self.differs(s)
            && (on_branch(&self.probes[s].class) || on_branch(&self.probes[s + 1].class))
        {
            self.marks.push(Marked { at, kind });
        }
    }

    /// The changes: every stretch whose ends differ, in order, at a special point kept inside
    /// it (a period doubling where the period doubles or halves across it, else the first),
    /// else at its middle.
    fn changes(&self) -> Vec<Change> {
        (0..self.probes.len() - 1)
            .filter(|&s| self.differs(s))
            .map(|s| {
                let (p, q) = (&self.probes[s], &self.probes[s + 1]);
                let (below, above) = (label(&p.class), label(&q.class));
                let doubles =
                    matches!((below.1, above.1), (Some(m), Some(n)) if m == 2 * n || n == 2 * m);
                let mut inside = self.marks.iter().filter(|m| m.at > p.x && m.at < q.x);
                let first = inside.clone().next();
                let mark = inside
                    .find(|m| doubles && m.kind == SpecialKind::PeriodDoubling)
                    .or(first);
                let (at, kind, method) = match mark {
                    Some(m) => (
                        m.at,
                        BoundaryKind::Bifurcation(m.kind),
                        Method::Continuation,
                    ),
                    None => (
                        0.5 * (p.x + q.x),
                        BoundaryKind::ModeChange,
                        Method::Bisection,
                    ),
                };
                Change {
                    at,
                    bracket: [p.x, q.x],
                    below,
                    above,
                    kind,
                    method,
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::grid_split;

    #[test]
    fn the_split_is_the_coarsest_grid_point_inside() {
        let split = |p, q| grid_split(50.0, 51.0, 7, p, q);
        // From the two cells: bisection's midpoints, level by level.
        assert_eq!(split(50.0, 51.0), Some(50.5));
        assert_eq!(split(50.5, 51.0), Some(50.75));
        assert_eq!(split(50.0, 50.5), Some(50.25));
        // Between points that are not on the grid (the sides of a special point).
        assert_eq!(split(50.2081, 50.4), Some(50.25));
        assert_eq!(split(50.2081, 50.2181), Some(50.2109375));
        // Neighbours on the finest grid (1/128): nothing inside.
        assert_eq!(split(50.0, 50.0078125), None);
        assert_eq!(split(50.2035, 50.2109375), None);
        assert_eq!(split(50.203, 50.2109375), Some(50.203125));
        assert_eq!(split(50.9921875, 51.0), None);
    }
}
