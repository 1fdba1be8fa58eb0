//! Mode boundaries of a map refined along its frequency axis.
//!
//! A map knows where its label changes only to its grid step. For every pair of neighbouring
//! cells along the first axis (frequency) whose labels differ, [`refine`] finds the change to
//! a stated width:
//!
//! - **by the multiplier** where the lower cell is a periodic orbit and the change is one of its
//!   bifurcations: the orbit is continued ([`crate::orbits::continuation`]) from the lower cell
//!   to the upper one, and a period doubling, fold, Neimark–Sacker or grazing point found
//!   between them is taken, once the classifier confirms the two labels on either side of it;
//! - **by bisection on the label** otherwise (chaos, a torus, a jump to a coexisting attractor):
//!   the cell is classified from rest at the midpoint, down to the width asked for.

use serde::Serialize;

use crate::map::{CellBuilder, CellResult, MapSpec};
use crate::modes::{classify, Classification, ClassifyOptions, Mode};
use crate::ode::Tolerances;
use crate::orbits::continuation::{
    continue_branch, start_from_rest, ContinuationOptions, SpecialKind,
};
use crate::scenario::params::ModelParams;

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

impl BoundaryKind {
    /// Stable name for files: the special point's name, or `mode_change`.
    pub fn name(self) -> &'static str {
        match self {
            BoundaryKind::Bifurcation(k) => k.name(),
            BoundaryKind::ModeChange => "mode_change",
        }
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

impl Method {
    /// Stable name for files.
    pub fn name(self) -> &'static str {
        match self {
            Method::Continuation => "continuation",
            Method::Bisection => "bisection",
        }
    }
}

/// One refined boundary between neighbouring cells.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Boundary {
    /// Index of the lower cell (its upper neighbour along the first axis is `cell + 1`).
    pub cell: usize,
    /// Coordinates of the lower cell, one per axis.
    pub coords: Vec<f64>,
    /// Where the label changes, in the first axis's unit (Hz).
    pub at: f64,
    /// The final bracket, `[lower, upper]`, first-axis units.
    pub bracket: [f64; 2],
    /// The lower cell's label.
    pub below: Mode,
    /// The upper cell's label.
    pub above: Mode,
    /// What changes.
    pub kind: BoundaryKind,
    /// How it was found.
    pub method: Method,
}

/// Settings of [`refine`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BoundaryOptions {
    /// The boundary is located to this half-width, first-axis units. Default 0.005 (Hz: the
    /// 0.01 Hz an engineer asks for).
    pub tol: f64,
    /// The continuation's settings.
    pub continuation: ContinuationOptions,
}

impl Default for BoundaryOptions {
    fn default() -> Self {
        Self {
            tol: 0.005,
            continuation: ContinuationOptions {
                locate_tol_hz: 0.004,
                ..ContinuationOptions::default()
            },
        }
    }
}

/// `results` by cell index (`None` for a cell not among them).
fn by_index<'r, B: CellBuilder>(
    spec: &MapSpec<B>,
    results: &'r [CellResult],
) -> Vec<Option<&'r CellResult>> {
    let mut out = vec![None; spec.num_cells()];
    for r in results {
        if r.index < out.len() {
            out[r.index] = Some(r);
        }
    }
    out
}

/// The neighbouring pairs of `results` (a whole map, any order) whose labels differ along the
/// first axis: `(lower cell, upper cell)` indices.
pub fn changes<B: CellBuilder>(spec: &MapSpec<B>, results: &[CellResult]) -> Vec<(usize, usize)> {
    let Some(first) = spec.axes.first() else {
        return Vec::new();
    };
    let nf = first.values.len();
    let by_index = by_index(spec, results);
    let label = |r: &CellResult| (r.class.mode, r.class.period);
    let mut out = Vec::new();
    for i in 0..spec.num_cells() {
        if i % nf + 1 >= nf {
            continue;
        }
        if let (Some(a), Some(b)) = (by_index[i], by_index[i + 1]) {
            if label(a) != label(b) && a.class.mode != Mode::Failed && b.class.mode != Mode::Failed
            {
                out.push((i, i + 1));
            }
        }
    }
    out
}

/// Refines every label change of `results` along the first axis (which must be the excitation
/// frequency for the continuation; any other first axis is refined by bisection). Runs the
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
    {
        use rayon::prelude::*;
        pairs.par_iter().filter_map(one).collect()
    }
    #[cfg(not(feature = "parallel"))]
    {
        pairs.iter().filter_map(one).collect()
    }
}

/// Where the label changes between `x_same` (which has `same`'s label) and `x_diff` (which
/// has another), found as [`refine`] finds a map's boundaries: by the continued orbit of
/// `same` where it is periodic and `params_at` varies the frequency (`first_is_freq`), by
/// bisection on `is_same` otherwise. `params_at(x)` gives the parameters at `x` (`None`
/// outside the model's range). The shared step of `compactor map --boundaries` and the margins
/// of [`crate::optimize`].
#[allow(clippy::too_many_arguments)]
pub fn locate_change(
    params_at: &dyn Fn(f64) -> Option<ModelParams>,
    tol: Tolerances,
    classify_opts: &ClassifyOptions,
    same: &Classification,
    x_same: f64,
    x_diff: f64,
    is_same: &dyn Fn(&Classification) -> bool,
    first_is_freq: bool,
    opts: &BoundaryOptions,
) -> Located {
    let mut evaluations = 0;
    let mut label_at = |x: f64| -> Option<Classification> {
        let p = params_at(x)?;
        evaluations += 1;
        Some(classify(&p, tol, classify_opts))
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
pub struct Located {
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
    a: &CellResult,
    b: &CellResult,
    first_is_freq: bool,
    opts: &BoundaryOptions,
) -> Option<Boundary> {
    let params_at = |x: f64| {
        let mut c = a.coords.clone();
        c[0] = x;
        spec.builder.params(&c).ok()
    };
    let label = (a.class.mode, a.class.period);
    let is_same = |c: &Classification| (c.mode, c.period) == label;
    let l = locate_change(
        &params_at,
        spec.tol,
        &spec.opts,
        &a.class,
        a.coords[0],
        b.coords[0],
        &is_same,
        first_is_freq,
        opts,
    );
    Some(Boundary {
        cell: a.index,
        coords: a.coords.clone(),
        at: l.at,
        bracket: l.bracket,
        below: a.class.mode,
        above: b.class.mode,
        kind: l.kind,
        method: l.method,
    })
}
