//! Mode boundaries of a map refined along its frequency axis.
//!
//! A map knows where its label changes only to its grid step. For every pair of neighbouring
//! cells along the first axis (frequency) whose labels differ, [`refine`] finds the change to
//! a stated width:
//!
//! - **by the multiplier** where the lower cell is a periodic orbit and the change is one of its
//!   bifurcations: the orbit is continued ([`crate::continuation`]) from the lower cell to the
//!   upper one, and a period doubling, fold, Neimark–Sacker or grazing point found between them
//!   is taken, once the classifier confirms the two labels on either side of it;
//! - **by bisection on the label** otherwise (chaos, a torus, a jump to a coexisting attractor):
//!   the cell is classified from rest at the midpoint, down to the width asked for.

use serde::Serialize;

use crate::continuation::{continue_branch, start_from_rest, ContinuationOptions, SpecialKind};
use crate::map::{CellBuilder, CellResult, MapSpec};
use crate::modes::{classify, Mode};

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

/// The neighbouring pairs of `results` (a whole map, any order) whose labels differ along the
/// first axis: `(lower cell, upper cell)` indices.
pub fn changes<B: CellBuilder>(spec: &MapSpec<B>, results: &[CellResult]) -> Vec<(usize, usize)> {
    let Some(first) = spec.axes.first() else {
        return Vec::new();
    };
    let nf = first.values.len();
    let mut by_index: Vec<Option<&CellResult>> = vec![None; spec.num_cells()];
    for r in results {
        if r.index < by_index.len() {
            by_index[r.index] = Some(r);
        }
    }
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
    let mut by_index: Vec<Option<&CellResult>> = vec![None; spec.num_cells()];
    for r in results {
        if r.index < by_index.len() {
            by_index[r.index] = Some(r);
        }
    }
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

/// The label of the cell at `coords` with its first coordinate replaced by `x`.
fn label_at<B: CellBuilder>(
    spec: &MapSpec<B>,
    coords: &[f64],
    x: f64,
) -> Option<(Mode, Option<u32>)> {
    let mut c = coords.to_vec();
    c[0] = x;
    let p = spec.builder.params(&c).ok()?;
    let class = classify(&p, spec.tol, &spec.opts);
    Some((class.mode, class.period))
}

fn refine_pair<B: CellBuilder>(
    spec: &MapSpec<B>,
    a: &CellResult,
    b: &CellResult,
    first_is_freq: bool,
    opts: &BoundaryOptions,
) -> Option<Boundary> {
    let (x_a, x_b) = (a.coords[0], b.coords[0]);
    let label_a = (a.class.mode, a.class.period);
    let boundary = |at: f64, bracket: [f64; 2], kind, method| Boundary {
        cell: a.index,
        coords: a.coords.clone(),
        at,
        bracket,
        below: a.class.mode,
        above: b.class.mode,
        kind,
        method,
    };
    // By the continued orbit of the lower cell, where it is periodic.
    if first_is_freq && a.class.mode.is_periodic() {
        if let Ok(params) = spec.builder.params(&a.coords) {
            let copts = ContinuationOptions {
                step_hz: ((x_b - x_a).abs() / 4.0).min(opts.continuation.step_hz),
                ..opts.continuation
            };
            if let Ok(start) = start_from_rest(&params, spec.tol, &spec.opts, &copts) {
                let branch = continue_branch(&start, x_b, spec.tol, &copts);
                for sp in &branch.special {
                    let (lo, hi) = (sp.bracket_hz[0], sp.bracket_hz[1]);
                    if !(lo >= x_a.min(x_b) && hi <= x_a.max(x_b)) {
                        continue;
                    }
                    // The classifier must agree: the lower label just below, another just
                    // above (a coexisting attractor can take over elsewhere).
                    let d = opts.tol;
                    let (below, above) = if x_b > x_a {
                        (sp.freq_hz - d, sp.freq_hz + d)
                    } else {
                        (sp.freq_hz + d, sp.freq_hz - d)
                    };
                    if label_at(spec, &a.coords, below) == Some(label_a)
                        && label_at(spec, &a.coords, above).is_some_and(|l| l != label_a)
                    {
                        return Some(boundary(
                            sp.freq_hz,
                            [sp.freq_hz - d, sp.freq_hz + d],
                            BoundaryKind::Bifurcation(sp.kind),
                            Method::Continuation,
                        ));
                    }
                }
            }
        }
    }
    // By bisection on the label.
    let (mut lo, mut hi) = (x_a, x_b);
    while (hi - lo).abs() > 2.0 * opts.tol {
        let mid = 0.5 * (lo + hi);
        match label_at(spec, &a.coords, mid) {
            Some(l) if l == label_a => lo = mid,
            Some(_) => hi = mid,
            None => break,
        }
    }
    let bracket = if lo <= hi { [lo, hi] } else { [hi, lo] };
    Some(boundary(
        0.5 * (lo + hi),
        bracket,
        BoundaryKind::ModeChange,
        Method::Bisection,
    ))
}
