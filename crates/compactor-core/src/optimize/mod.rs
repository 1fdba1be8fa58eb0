//! Operating-point optimisation: the exciter frequency and static load, within the machine's
//! limits, that maximise a compaction criterion in a safe operating mode with a margin to the
//! nearest mode boundary.
//!
//! The decision variables live on a fine lattice (`f = f_lo + i Δf`, `m_a = m_lo + j Δm`). A
//! lattice point is **feasible** when
//!
//! 1. its mode is one of [`OptimizeSpec::safe_modes`] (continuous contact and periodic loss of
//!    contact by default) and its criterion is a finite number;
//! 2. its drive power ([`SteadyState::exciter_power_w`]) is at most
//!    [`OptimizeSpec::max_power_w`], if a limit is given;
//! 3. the mode is the same at `f ± margin` and `f ± margin/2` (same load). A probe beyond the
//!    frequency range is **moved to the range's end**: the machine cannot be driven further, but a
//!    mode change between the point and the end is within reach of a drift. Between the probes
//!    the mode is not checked: an island of another mode narrower than half the margin can hide
//!    there.
//!    The reported boundary distances ([`Boundaries`]) are searched inside the range only too:
//!    walked out in half-margin steps to the first other mode, then located inside that step as
//!    `compactor map --boundaries` locates each change (`crate::map::boundaries::locate_change`:
//!    the continued orbit's multiplier at a bifurcation, bisection otherwise), the first one
//!    only.
//! 4. with [`OptimizeSpec::require_meaningful`], the compaction value given is meaningful in the
//!    point's mode and rises with soil stiffness there (`docs/ccc.md`): the mode is checked with
//!    condition 1, the rise (a finite difference in `k_e`) with the margin.
//!
//! Algorithm ([`optimize`]): a coarse pass classifies every `c`-th lattice point of both axes
//! (and the last one of each, so the range ends are seen), in parallel; the `K` best feasible
//! coarse points start hill climbs on the fine lattice (8 neighbours; move to the best feasible
//! improvement; stop at a local optimum). Every classification is cached by its coordinates, so
//! no point is computed twice, and margin probes are run only for candidates. All decisions are
//! taken on the values alone (ties broken by lattice index), so 1 and N threads give the same
//! answer.
//!
//! ```no_run
//! use compactor_core::optimize::{optimize, LatticeAxis, OptimizeSpec};
//! use compactor_core::Scenario;
//! let base = Scenario::bundled("frame3").unwrap().params;
//! let spec = OptimizeSpec::new(
//!     base,
//!     LatticeAxis::new(30.0, 40.0, 0.5),
//!     LatticeAxis::new(0.0, 1000.0, 50.0),
//! );
//! let r = optimize(&spec);
//! let best = r.best.expect("a feasible point");
//! println!("{} Hz, {} kg: {:.2} mm/s", best.freq_hz, best.load_kg, 1e3 * best.value);
//! ```

mod evaluator;

use std::collections::BTreeMap;
use std::sync::Mutex;

use serde::Serialize;

use crate::ccc::{meaningful_in, Quantity};
use crate::modes::{ClassifyOptions, Mode, SteadyState};
use crate::names::stable_names;
use crate::ode::Tolerances;
use crate::scenario::params::ModelParams;

use evaluator::{key, Evaluator};

/// One axis of the decision lattice: `lo, lo + step, ...` up to `hi` (included when a step
/// lands on it, to 1e-9 of a step).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LatticeAxis {
    /// First value (Hz or kg, as the axis).
    pub lo: f64,
    /// Largest value allowed.
    pub hi: f64,
    /// Lattice step, > 0.
    pub step: f64,
}

impl LatticeAxis {
    /// An axis from `lo` to `hi` in steps of `step`.
    pub fn new(lo: f64, hi: f64, step: f64) -> Self {
        Self { lo, hi, step }
    }

    /// Number of lattice values (at least 1).
    pub fn len(&self) -> usize {
        let valid = self.step > 0.0 && self.hi > self.lo;
        if !valid {
            return 1;
        }
        ((self.hi - self.lo) / self.step + 1e-9).floor() as usize + 1
    }

    /// Never empty; for clippy's `len` convention.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Value `i`: `lo + i step`.
    pub fn value(&self, i: usize) -> f64 {
        self.lo + i as f64 * self.step
    }

    /// All values.
    pub fn values(&self) -> Vec<f64> {
        (0..self.len()).map(|i| self.value(i)).collect()
    }

    /// Every `c`-th index from 0, and the last index.
    pub fn coarse_indices(&self, c: usize) -> Vec<usize> {
        let n = self.len();
        let mut v: Vec<usize> = (0..n).step_by(c.max(1)).collect();
        if v.last() != Some(&(n - 1)) {
            v.push(n - 1);
        }
        v
    }
}

/// What is maximised.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Criterion {
    /// Plastic settlement per second, m/s ([`SteadyState::settlement_rate_m_s`]).
    SettlementRate,
    /// Energy into the soil per second, W ([`SteadyState::soil_power_w`]).
    SoilPower,
}

impl Criterion {
    /// The criterion's value of a classification (m/s or W).
    pub fn value(self, c: &SteadyState) -> f64 {
        match self {
            Criterion::SettlementRate => c.settlement_rate_m_s,
            Criterion::SoilPower => c.soil_power_w,
        }
    }
}

// Snake-case names as written in files.
stable_names!(Criterion, "criterion", {
    SettlementRate => "settlement_rate",
    SoilPower => "soil_power",
});

/// What to optimise and within which limits. [`OptimizeSpec::new`] gives the defaults.
#[derive(Debug, Clone)]
pub struct OptimizeSpec {
    /// Every other parameter (soil, machine, load mode, exciter phase).
    pub base: ModelParams,
    /// Exciter frequency lattice, Hz: the machine's frequency range.
    pub freq_hz: LatticeAxis,
    /// Static load `m_a` lattice, kg: up to the largest load.
    pub load_kg: LatticeAxis,
    /// What is maximised. Default [`Criterion::SettlementRate`].
    pub criterion: Criterion,
    /// Modes allowed. Default continuous contact and periodic loss of contact.
    pub safe_modes: Vec<Mode>,
    /// Required distance to a mode change along frequency, Hz. Default 1.0.
    pub margin_hz: f64,
    /// Largest mean drive power, W (a hydraulic power limit). Default none.
    pub max_power_w: Option<f64>,
    /// Coarse pass on every `coarse_every`-th lattice point of each axis. Default 4.
    pub coarse_every: usize,
    /// Hill climbs started from this many best feasible coarse points. Default 4.
    pub starts: usize,
    /// Check the margin of every admissible coarse point too, not only of candidates, so that
    /// the coarse cells' feasibility (the picture's feasible region) is decided everywhere. More
    /// classifications (the probes); the answer is the same. Default false.
    pub coarse_margins: bool,
    /// Boundary distances are located to this width, Hz, as `compactor map --boundaries` locates
    /// each change (`crate::map::boundaries::locate_change`). Default 0.05.
    pub boundary_resolution_hz: f64,
    /// ... and searched this many margins away from the optimum. Default 3.
    pub boundary_search_margins: f64,
    /// A compaction value the chosen point must be able to measure with: meaningful in the
    /// point's mode ([`meaningful_in`], and its signals) and rising with soil stiffness there
    /// (the central difference over `k_e (1 ± stiffness_step)`, both probes in the point's mode,
    /// the soil scaled as the map's soil-stiffness axis scales it). Default none.
    pub require_meaningful: Option<Quantity>,
    /// The relative step of that difference. Default 0.05.
    pub stiffness_step: f64,
    /// Integration settings.
    pub tol: Tolerances,
    /// Classification settings.
    pub opts: ClassifyOptions,
}

impl OptimizeSpec {
    /// A spec with the defaults listed on the fields.
    pub fn new(base: ModelParams, freq_hz: LatticeAxis, load_kg: LatticeAxis) -> Self {
        Self {
            base,
            freq_hz,
            load_kg,
            criterion: Criterion::SettlementRate,
            safe_modes: vec![Mode::ContinuousContact, Mode::PeriodicLossOfContact],
            margin_hz: 1.0,
            max_power_w: None,
            coarse_every: 4,
            starts: 4,
            coarse_margins: false,
            boundary_resolution_hz: 0.05,
            boundary_search_margins: 3.0,
            require_meaningful: None,
            stiffness_step: 0.05,
            tol: Tolerances::default(),
            opts: ClassifyOptions::default(),
        }
    }

    /// Number of lattice points.
    pub(crate) fn lattice_cells(&self) -> usize {
        self.freq_hz.len() * self.load_kg.len()
    }

    /// The parameters at frequency `f_hz` and load `m_a_kg`.
    pub fn params_at(&self, f_hz: f64, m_a_kg: f64) -> ModelParams {
        let mut p = self.base;
        p.exciter.freq_hz = f_hz;
        p.load.added_mass_kg = m_a_kg;
        p
    }

    /// True when a classification passes conditions 1 and 2 (safe mode, finite criterion,
    /// power limit, and a mode in which [`require_meaningful`](Self::require_meaningful) is
    /// meaningful); the margin and the value's rise are checked separately.
    pub(crate) fn admissible(&self, c: &SteadyState) -> bool {
        self.safe_modes.contains(&c.mode)
            && self
                .require_meaningful
                .is_none_or(|q| meaningful_in(q, c.mode))
            && self.criterion.value(c).is_finite()
            && match self.max_power_w {
                Some(limit) => c.exciter_power_w <= limit,
                None => true,
            }
    }

    /// The frequency offsets of the margin probes, Hz.
    pub(crate) fn margin_offsets_hz(&self) -> [f64; 4] {
        let m = self.margin_hz;
        [-m, -0.5 * m, 0.5 * m, m]
    }

    fn in_freq_range(&self, f_hz: f64) -> bool {
        let tol = 1e-9 * self.freq_hz.step.max(1e-12);
        f_hz >= self.freq_hz.lo - tol && f_hz <= self.freq_hz.hi + tol
    }
}

/// Why a point is or is not feasible.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// All conditions hold.
    Feasible,
    /// Its mode is not a safe one (or its criterion is not a number).
    UnsafeMode,
    /// Its drive power is above the limit.
    OverPower,
    /// The mode changes within the margin.
    NoMargin,
    /// The required compaction value is not meaningful in the point's mode, or does not rise
    /// with soil stiffness there ([`OptimizeSpec::require_meaningful`]).
    NotMeaningful,
    /// Safe mode and power, but the margin was never checked (not a candidate).
    MarginUnchecked,
    /// A margin probe off the lattice, not a decision point.
    Probe,
}

// Snake-case names as written in files.
stable_names!(Verdict, "verdict", {
    Feasible => "feasible",
    UnsafeMode => "unsafe_mode",
    OverPower => "over_power",
    NoMargin => "no_margin",
    NotMeaningful => "not_meaningful",
    MarginUnchecked => "margin_unchecked",
    Probe => "probe",
});

/// Distance from a point to the nearest mode change along frequency, one side.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BoundaryDistance {
    /// Midpoint of the bracket `[last same, first different]` minus the point, in absolute
    /// value, Hz; `None` when the mode stays the same over the whole search.
    pub distance_hz: Option<f64>,
    /// Width of that bracket, Hz (at most the spec's resolution).
    pub bracket_hz: f64,
    /// How far the search went on this side, Hz (less than the spec's margins times the margin
    /// at the end of the frequency range).
    pub searched_hz: f64,
    /// The mode found beyond the boundary.
    pub beyond: Option<Mode>,
}

/// Boundary distances below and above the point's frequency.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Boundaries {
    /// Towards lower frequency.
    pub below: BoundaryDistance,
    /// Towards higher frequency.
    pub above: BoundaryDistance,
}

/// A feasible lattice point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Candidate {
    /// Lattice indices (frequency, load).
    pub index: (usize, usize),
    /// Exciter frequency, Hz.
    pub freq_hz: f64,
    /// Static load `m_a`, kg.
    pub load_kg: f64,
    /// The criterion's value (m/s or W).
    pub value: f64,
    /// Its steady state.
    pub class: SteadyState,
    /// Distances to the nearest mode change (for the optimum only).
    pub boundaries: Option<Boundaries>,
}

/// One classified point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Evaluated {
    /// Exciter frequency, Hz.
    pub freq_hz: f64,
    /// Static load `m_a`, kg.
    pub load_kg: f64,
    /// Lattice indices, when the point is on the lattice.
    pub index: Option<(usize, usize)>,
    /// True for a point of the coarse pass.
    pub coarse: bool,
    /// Its steady state.
    pub class: SteadyState,
    /// Its feasibility as far as it was checked.
    pub verdict: Verdict,
}

/// What [`optimize`] found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OptimizeResult {
    /// The best feasible point found; `None` when no point is feasible.
    pub best: Option<Candidate>,
    /// The next best distinct feasible points found (up to three), best first.
    pub next: Vec<Candidate>,
    /// Every classified point, in (load, frequency) order.
    pub evaluated: Vec<Evaluated>,
    /// Classifications run (lattice points, margin probes and boundary bisection).
    pub evaluations: usize,
    /// Points of the fine lattice (what a full map on it would classify).
    pub lattice_cells: usize,
    /// Points of the coarse pass.
    pub coarse_cells: usize,
}

/// Decreasing value, then increasing (load, frequency) index: the order every choice is made in.
fn rank(a: &(f64, usize, usize), b: &(f64, usize, usize)) -> std::cmp::Ordering {
    b.0.total_cmp(&a.0)
        .then_with(|| (a.2, a.1).cmp(&(b.2, b.1)))
}

/// Finds the best feasible operating point of `spec` (see the module docs for the definition
/// and the algorithm). Runs on the current rayon pool.
pub fn optimize(spec: &OptimizeSpec) -> OptimizeResult {
    let ev = Evaluator {
        spec,
        cache: Mutex::new(BTreeMap::new()),
        extra: std::sync::atomic::AtomicUsize::new(0),
    };
    let (nf, nl) = (spec.freq_hz.len(), spec.load_kg.len());
    // Feasibility as far as decided: true/false once the margin was checked.
    let mut feasible: BTreeMap<(usize, usize), bool> = BTreeMap::new();
    // The points whose required value was checked and found not usable.
    let not_usable: Mutex<std::collections::BTreeSet<(usize, usize)>> = Mutex::default();
    let mut is_feasible = |i: usize, j: usize, ev: &Evaluator| -> bool {
        if let Some(&f) = feasible.get(&(i, j)) {
            return f;
        }
        let ok = spec.admissible(&ev.lattice(i, j)) && ev.margin_ok(i, j) && {
            let usable = ev.value_rises(i, j);
            if !usable {
                not_usable
                    .lock()
                    .expect("no panic while holding the set")
                    .insert((i, j));
            }
            usable
        };
        feasible.insert((i, j), ok);
        ok
    };

    // Coarse pass.
    let ci = spec.freq_hz.coarse_indices(spec.coarse_every);
    let cj = spec.load_kg.coarse_indices(spec.coarse_every);
    let coarse: Vec<(usize, usize)> = cj
        .iter()
        .flat_map(|&j| ci.iter().map(move |&i| (i, j)))
        .collect();
    let points: Vec<(f64, usize)> = coarse
        .iter()
        .map(|&(i, j)| (spec.freq_hz.value(i), j))
        .collect();
    ev.ensure(&points);
    let mut ranked: Vec<(f64, usize, usize)> = coarse
        .iter()
        .filter(|&&(i, j)| spec.admissible(&ev.lattice(i, j)))
        .map(|&(i, j)| (ev.value(i, j), i, j))
        .collect();
    ranked.sort_by(rank);
    if spec.coarse_margins {
        // All probes of the admissible coarse points in one parallel batch, then the verdicts.
        let probes: Vec<(f64, usize)> = ranked
            .iter()
            .flat_map(|&(_, i, j)| ev.margin_probes(i, j))
            .collect();
        ev.ensure(&probes);
        for &(_, i, j) in &ranked {
            is_feasible(i, j, &ev);
        }
    }
    let mut starts = Vec::new();
    for &(_, i, j) in &ranked {
        if starts.len() >= spec.starts {
            break;
        }
        if is_feasible(i, j, &ev) {
            starts.push((i, j));
        }
    }

    // Hill climbs on the fine lattice.
    let mut optima = Vec::new();
    for start in starts {
        let (mut i, mut j) = start;
        loop {
            let here = ev.value(i, j);
            let mut nb = Vec::new();
            for dj in -1i64..=1 {
                for di in -1i64..=1 {
                    let (a, b) = (i as i64 + di, j as i64 + dj);
                    if (di, dj) != (0, 0) && a >= 0 && b >= 0 && a < nf as i64 && b < nl as i64 {
                        nb.push((a as usize, b as usize));
                    }
                }
            }
            let pts: Vec<(f64, usize)> = nb
                .iter()
                .map(|&(a, b)| (spec.freq_hz.value(a), b))
                .collect();
            ev.ensure(&pts);
            let mut better: Vec<(f64, usize, usize)> = nb
                .iter()
                .filter(|&&(a, b)| spec.admissible(&ev.lattice(a, b)))
                .map(|&(a, b)| (ev.value(a, b), a, b))
                .filter(|&(v, _, _)| v > here)
                .collect();
            better.sort_by(rank);
            match better.iter().find(|&&(_, a, b)| is_feasible(a, b, &ev)) {
                Some(&(_, a, b)) => (i, j) = (a, b),
                None => break,
            }
        }
        optima.push((i, j));
    }

    // The best and the three next best: every admissible lattice point classified so far (climb
    // ends, their neighbours, coarse points, probes on the lattice), best first, its margin
    // checked lazily until four feasible ones are known. A climb's end is among them, so the
    // answer is at least as good as the best climb, and a better point the climbs only passed by
    // (a probe, a neighbour) is not lost.
    let mut best: Option<(f64, usize, usize)> = None;
    let mut next = Vec::new();
    if !optima.is_empty() {
        let lattice_points: Vec<(usize, usize)> = {
            let cache = ev.cache.lock().expect("no panic while holding the cache");
            cache
                .iter()
                .filter_map(|(&(_, j), (f, _))| lattice_index(spec, *f).map(|i| (i, j)))
                .collect()
        };
        let mut all: Vec<(f64, usize, usize)> = lattice_points
            .into_iter()
            .filter(|&(i, j)| spec.admissible(&ev.lattice(i, j)))
            .map(|(i, j)| (ev.value(i, j), i, j))
            .collect();
        all.sort_by(rank);
        all.dedup_by(|a, b| (a.1, a.2) == (b.1, b.2));
        for &(v, i, j) in &all {
            if next.len() >= 3 {
                break;
            }
            if is_feasible(i, j, &ev) {
                if best.is_none() {
                    best = Some((v, i, j));
                } else {
                    next.push((i, j));
                }
            }
        }
    }
    let candidate = |i: usize, j: usize, boundaries: Option<Boundaries>| Candidate {
        index: (i, j),
        freq_hz: spec.freq_hz.value(i),
        load_kg: spec.load_kg.value(j),
        value: ev.value(i, j),
        class: ev.lattice(i, j),
        boundaries,
    };
    let best = best.map(|(_, i, j)| {
        let b = Boundaries {
            below: ev.boundary(i, j, -1.0),
            above: ev.boundary(i, j, 1.0),
        };
        candidate(i, j, Some(b))
    });
    let next: Vec<Candidate> = next
        .into_iter()
        .map(|(i, j)| candidate(i, j, None))
        .collect();

    let cache = ev
        .cache
        .into_inner()
        .expect("no panic while holding the cache");
    let coarse_set: std::collections::BTreeSet<(usize, usize)> = coarse.iter().copied().collect();
    let not_usable = not_usable
        .into_inner()
        .expect("no panic while holding the set");
    let evaluations = cache.len() + ev.extra.load(std::sync::atomic::Ordering::Relaxed);
    let mut evaluated: Vec<Evaluated> = cache
        .into_iter()
        .map(|((_, j), (f, class))| {
            let index = lattice_index(spec, f).map(|i| (i, j));
            let verdict = match index {
                None => Verdict::Probe,
                Some(ij) => {
                    if !spec.safe_modes.contains(&class.mode)
                        || !spec.criterion.value(&class).is_finite()
                    {
                        Verdict::UnsafeMode
                    } else if spec
                        .require_meaningful
                        .is_some_and(|q| !meaningful_in(q, class.mode))
                        || not_usable.contains(&ij)
                    {
                        Verdict::NotMeaningful
                    } else if !spec.admissible(&class) {
                        Verdict::OverPower
                    } else {
                        match feasible.get(&ij) {
                            Some(true) => Verdict::Feasible,
                            Some(false) => Verdict::NoMargin,
                            None => Verdict::MarginUnchecked,
                        }
                    }
                }
            };
            Evaluated {
                freq_hz: f,
                load_kg: spec.load_kg.value(j),
                index,
                coarse: index.is_some_and(|ij| coarse_set.contains(&ij)),
                class,
                verdict,
            }
        })
        .collect();
    evaluated.sort_by(|a, b| {
        a.load_kg
            .total_cmp(&b.load_kg)
            .then(a.freq_hz.total_cmp(&b.freq_hz))
    });
    OptimizeResult {
        best,
        next,
        evaluated,
        evaluations,
        lattice_cells: spec.lattice_cells(),
        coarse_cells: coarse.len(),
    }
}

/// The lattice index of frequency `f_hz`, if it is a lattice value (to 1e-6 Hz).
fn lattice_index(spec: &OptimizeSpec, f_hz: f64) -> Option<usize> {
    let ax = &spec.freq_hz;
    let i = ((f_hz - ax.lo) / ax.step).round();
    (i >= 0.0 && (i as usize) < ax.len() && key(ax.value(i as usize), 0) == key(f_hz, 0))
        .then_some(i as usize)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lattice_axis_counts_and_coarse_points_include_the_end() {
        let a = LatticeAxis::new(30.0, 60.0, 0.5);
        assert_eq!(a.len(), 61);
        assert_eq!(a.value(60), 60.0);
        let c = a.coarse_indices(4);
        assert_eq!(c.first(), Some(&0));
        assert_eq!(c.last(), Some(&60));
        assert_eq!(c.len(), 16);
        let b = LatticeAxis::new(0.0, 1000.0, 300.0);
        assert_eq!(b.len(), 4);
        assert_eq!(b.coarse_indices(4), vec![0, 3]);
        assert_eq!(LatticeAxis::new(5.0, 5.0, 1.0).len(), 1);
    }

    #[test]
    fn ranking_prefers_value_then_low_load_then_low_frequency() {
        let mut v = vec![(1.0, 2, 0), (2.0, 5, 5), (2.0, 1, 5), (2.0, 9, 1)];
        v.sort_by(rank);
        assert_eq!(v, vec![(2.0, 9, 1), (2.0, 1, 5), (2.0, 5, 5), (1.0, 2, 0)]);
    }
}
