//! Mode boundaries of a map refined along its frequency axis.
//!
//! A map knows where its label changes only to its grid step, and one pair of neighbouring
//! cells can hold several changes (a period-doubling cascade, a window of chaos). For every
//! pair of neighbouring cells along the first axis (frequency) whose labels differ, [`refine`]
//! finds every change inside the bracket they span, each to a stated width:
//!
//! - **by the multiplier** where a side is a periodic orbit and the change is one of its
//!   bifurcations: the orbits of the bracket's periodic ends are continued
//!   ([`crate::orbits::continuation`]) across the whole bracket (and those of periodic points inside,
//!   across their stretch), and a period doubling, fold, Neimark–Sacker or grazing point is
//!   taken where the classifier gives two labels on its two sides, one of them the orbit's;
//! - **by bisection on the label** otherwise (chaos, a torus, a jump to a coexisting
//!   attractor): the point is classified from rest at midpoints, down to the width asked for.
//!
//! Stretches whose two ends have the same label are split down to that width too (the widest
//! first), so a window between them is found as a scan of that spacing would find it; within a
//! budget of classifications and changes per bracket, beyond which the bracket is marked as not
//! fully resolved ([`Boundary::incomplete`]), as it is where a label stands alone between
//! others at the search spacing.

use serde::Serialize;

use crate::map::{CellBuilder, CellResult, MapSpec};
use crate::modes::{classify, ClassifyOptions, Mode, SteadyState};
use crate::ode::Tolerances;
use crate::orbits::continuation::{
    continue_branch, start_from_rest, ContinuationOptions, SpecialKind,
};
use crate::scenario::params::ModelParams;

use crate::names::{stable_names, UnknownName};

mod bracket;

pub use bracket::Incomplete;

/// What kind of change a boundary is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum BoundaryKind {
    /// A bifurcation of the lower cell's orbit, located by its multiplier or contact.
    Bifurcation(SpecialKind),
    /// The label changes without a bifurcation of the lower cell's orbit that the continuation
    /// could follow (located by bisection).
    ModeChange,
}

/// The stable name for files: the special point's name, or `mode_change`.
impl std::fmt::Display for BoundaryKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            BoundaryKind::Bifurcation(k) => k.fmt(f),
            BoundaryKind::ModeChange => f.pad("mode_change"),
        }
    }
}

impl std::str::FromStr for BoundaryKind {
    type Err = UnknownName;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        const NAMES: &[&str] = &[
            "period_doubling",
            "fold",
            "neimark_sacker",
            "grazing",
            "mode_change",
        ];
        if s == "mode_change" {
            return Ok(BoundaryKind::ModeChange);
        }
        s.parse()
            .map(BoundaryKind::Bifurcation)
            .map_err(|_| UnknownName {
                what: "boundary kind",
                given: s.to_string(),
                accepted: NAMES,
            })
    }
}

/// How a boundary was located.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Method {
    /// From the continued orbit (multiplier through the unit circle, or contact change).
    Continuation,
    /// Bisection on the classifier's label.
    Bisection,
}

// Stable names for files.
stable_names!(Method, "boundary method", {
    Continuation => "continuation",
    Bisection => "bisection",
});

/// One label change between neighbouring cells (a pair of cells can hold several).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Boundary {
    /// Index of the lower cell (its upper neighbour along the first axis is `cell + 1`).
    pub cell: usize,
    /// Coordinates of the lower cell, one per axis.
    pub coords: Vec<f64>,
    /// Where the label changes, in the first axis's unit (Hz).
    pub at: f64,
    /// The final bracket, `[lower, upper]`, first-axis units: the two classified points the
    /// change lies between (at most `2 tol` apart where the change was located).
    pub bracket: [f64; 2],
    /// The mode at the bracket's lower end, classified from rest.
    pub below: Mode,
    /// Its period, when it has one.
    pub period_below: Option<u32>,
    /// The mode at the bracket's upper end, classified from rest.
    pub above: Mode,
    /// Its period, when it has one.
    pub period_above: Option<u32>,
    /// What changes.
    pub kind: BoundaryKind,
    /// How it was found.
    pub method: Method,
    /// Changes found between the two cells (this one among them).
    pub changes_in_bracket: usize,
    /// Why the two cells may hold more changes than were found (the same for every change
    /// between them); `None` when the search reached `2 tol` everywhere between them with no
    /// label standing alone. Where a budget ran out, a change may also be located only to its
    /// (wider) bracket.
    pub incomplete: Option<Incomplete>,
}

/// Settings of [`refine`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BoundaryOptions {
    /// The boundary is located to this half-width, first-axis units, and a bracket is searched
    /// for changes at a spacing of `2 tol`. Default 0.005 (Hz: the 0.01 Hz an engineer asks
    /// for).
    pub tol: f64,
    /// Most classifications from rest inside one bracket of [`refine`] (points classified,
    /// and the starts of continued orbits). Default 160: a 1 Hz bracket searched at 0.0078 Hz
    /// (127 points) with a few special points.
    pub max_evaluations: usize,
    /// Most changes [`refine`] looks for in one bracket. Default 32.
    pub max_changes: usize,
    /// The continuation's settings.
    pub continuation: ContinuationOptions,
}

impl Default for BoundaryOptions {
    fn default() -> Self {
        Self {
            tol: 0.005,
            max_evaluations: 160,
            max_changes: 32,
            continuation: ContinuationOptions {
                locate_tol_hz: 0.004,
                ..ContinuationOptions::default()
            },
        }
    }
}

/// The classified cells of `results` by cell index, with their steady states (`None` for a
/// cell not among them or failed: a failed cell has no label to change).
fn by_index<'r, B: CellBuilder>(
    spec: &MapSpec<B>,
    results: &'r [CellResult],
) -> Vec<Option<Classified<'r>>> {
    let mut out = vec![None; spec.num_cells()];
    for r in results {
        if let (Some(slot), Some(s)) = (out.get_mut(r.index), r.outcome.steady_state()) {
            *slot = Some((r, s));
        }
    }
    out
}

/// A classified cell and its steady state.
type Classified<'r> = (&'r CellResult, &'r SteadyState);

/// The neighbouring pairs of `results` (a whole map, any order) whose labels differ along the
/// first axis, failed cells aside: `(lower cell, upper cell)` indices.
pub fn changes<B: CellBuilder>(spec: &MapSpec<B>, results: &[CellResult]) -> Vec<(usize, usize)> {
    let Some(first) = spec.axes.first() else {
        return Vec::new();
    };
    let nf = first.values.len();
    let by_index = by_index(spec, results);
    let label = |s: &SteadyState| (s.mode, s.period);
    let mut out = Vec::new();
    for i in 0..spec.num_cells() {
        if i % nf + 1 >= nf {
            continue;
        }
        if let (Some((_, a)), Some((_, b))) = (by_index[i], by_index[i + 1]) {
            if label(a) != label(b) {
                out.push((i, i + 1));
            }
        }
    }
    out
}

/// Every label change inside each bracket of neighbouring cells of `results` whose labels
/// differ along the first axis (which must be the excitation frequency for the continuation;
/// any other first axis is refined by bisection): by cell, then in increasing order. Runs the
/// pairs in parallel with the `parallel` feature; `done` is called after each.
pub fn refine<B: CellBuilder>(
    spec: &MapSpec<B>,
    results: &[CellResult],
    first_is_freq: bool,
    opts: &BoundaryOptions,
    done: &(dyn Fn() + Sync),
) -> Vec<Boundary> {
    let pairs = changes(spec, results);
    let by_index = by_index(spec, results);
    let one = |&(i, j): &(usize, usize)| {
        let (a, b) = (
            by_index[i].expect("pair cell"),
            by_index[j].expect("pair cell"),
        );
        let out = refine_pair(spec, a, b, first_is_freq, opts);
        done();
        out
    };
    #[cfg(feature = "parallel")]
    let found: Vec<Vec<Boundary>> = {
        use rayon::prelude::*;
        pairs.par_iter().map(one).collect()
    };
    #[cfg(not(feature = "parallel"))]
    let found: Vec<Vec<Boundary>> = pairs.iter().map(one).collect();
    found.into_iter().flatten().collect()
}

/// Where the label changes between `x_same` (which has `same`'s label) and `x_diff` (which
/// has another), located as [`refine`] locates each change: by the continued orbit of
/// `same` where it is periodic and `params_at` varies the frequency (`first_is_freq`), by
/// bisection on `is_same` otherwise. `params_at(x)` gives the parameters at `x` (`None`
/// outside the model's range). One change, not every one: the margins of [`crate::optimize`]
/// (whose brackets are a margin's stride wide); [`refine`] looks for all of them.
#[allow(clippy::too_many_arguments)]
pub(crate) fn locate_change(
    params_at: &dyn Fn(f64) -> Option<ModelParams>,
    tol: Tolerances,
    classify_opts: &ClassifyOptions,
    same: &SteadyState,
    x_same: f64,
    x_diff: f64,
    is_same: &dyn Fn(&SteadyState) -> bool,
    first_is_freq: bool,
    opts: &BoundaryOptions,
) -> Located {
    let mut evaluations = 0;
    let mut label_at = |x: f64| -> Option<SteadyState> {
        let p = params_at(x)?;
        evaluations += 1;
        Some(classify(&p, tol, classify_opts).unwrap_or_else(SteadyState::from))
    };
    // By the continued orbit, where the side we know is periodic.
    if first_is_freq && same.mode.is_periodic() {
        if let Some(params) = params_at(x_same) {
            let copts = ContinuationOptions {
                step_hz: ((x_diff - x_same).abs() / 4.0).min(opts.continuation.step_hz),
                ..opts.continuation
            };
            if let Ok(start) = start_from_rest(&params, tol, classify_opts, &copts) {
                let branch = continue_branch(&start, x_diff, tol, &copts);
                for sp in &branch.special {
                    let (lo, hi) = (sp.bracket_hz[0], sp.bracket_hz[1]);
                    if !(lo >= x_same.min(x_diff) && hi <= x_same.max(x_diff)) {
                        continue;
                    }
                    // The classifier must agree: the known label just before the point, another
                    // just beyond (a coexisting attractor can take over elsewhere).
                    let d = opts.tol;
                    let dir = (x_diff - x_same).signum();
                    let before = label_at(sp.freq_hz - dir * d);
                    let beyond = label_at(sp.freq_hz + dir * d);
                    if before.as_ref().is_some_and(is_same)
                        && beyond.as_ref().is_some_and(|c| !is_same(c))
                    {
                        return Located {
                            at: sp.freq_hz,
                            bracket: [sp.freq_hz - d, sp.freq_hz + d],
                            beyond: beyond.map(|c| c.mode),
                            kind: BoundaryKind::Bifurcation(sp.kind),
                            method: Method::Continuation,
                            evaluations,
                        };
                    }
                }
            }
        }
    }
    // By bisection on the label.
    let (mut lo, mut hi) = (x_same, x_diff);
    let mut beyond = None;
    while (hi - lo).abs() > 2.0 * opts.tol {
        let mid = 0.5 * (lo + hi);
        match label_at(mid) {
            Some(c) if is_same(&c) => lo = mid,
            Some(c) => {
                hi = mid;
                beyond = Some(c.mode);
            }
            None => break,
        }
    }
    Located {
        at: 0.5 * (lo + hi),
        bracket: if lo <= hi { [lo, hi] } else { [hi, lo] },
        beyond,
        kind: BoundaryKind::ModeChange,
        method: Method::Bisection,
        evaluations,
    }
}

/// A located label change ([`locate_change`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub(crate) struct Located {
    /// Where, in the varied quantity's unit.
    pub at: f64,
    /// The final bracket, `[lower, upper]`.
    pub bracket: [f64; 2],
    /// The label found beyond the change, when a classification saw it.
    pub beyond: Option<Mode>,
    /// What changes.
    pub kind: BoundaryKind,
    /// How it was found.
    pub method: Method,
    /// Classifications run.
    pub evaluations: usize,
}

fn refine_pair<B: CellBuilder>(
    spec: &MapSpec<B>,
    a: Classified<'_>,
    b: Classified<'_>,
    first_is_freq: bool,
    opts: &BoundaryOptions,
) -> Vec<Boundary> {
    let params_at = |x: f64| {
        let mut c = a.0.coords.clone();
        c[0] = x;
        spec.builder.params(&c).ok()
    };
    // The bracket runs up the axis, whichever way the axis's values run.
    let (lo, hi) = if a.0.coords[0] <= b.0.coords[0] {
        (a, b)
    } else {
        (b, a)
    };
    let r = bracket::resolve(
        &params_at,
        spec.tol,
        &spec.opts,
        (lo.0.coords[0], lo.1),
        (hi.0.coords[0], hi.1),
        first_is_freq,
        opts,
    );
    let n = r.changes.len();
    r.changes
        .into_iter()
        .map(|c| Boundary {
            cell: a.0.index,
            coords: a.0.coords.clone(),
            at: c.at,
            bracket: c.bracket,
            below: c.below.0,
            period_below: c.below.1,
            above: c.above.0,
            period_above: c.above.1,
            kind: c.kind,
            method: c.method,
            changes_in_bracket: n,
            incomplete: r.incomplete,
        })
        .collect()
}
