//! The classifications of one optimisation, cached by their coordinates: lattice points, margin
//! probes and the boundary distances of the optimum.

use std::collections::BTreeMap;
use std::sync::Mutex;

use super::{BoundaryDistance, OptimizeSpec};
use crate::ccc::calibration::stiffness_slope;
use crate::ccc::{classify_with_values, CccOptions, SteadyOptions};
use crate::map::boundaries::{locate_change, BoundaryOptions};
use crate::modes::{classify, SteadyState};

/// Cache key of a point: frequency in µHz (so probes that coincide with lattice points share the
/// entry) and the load index.
pub(super) type Key = (i64, usize);

pub(super) fn key(f_hz: f64, j: usize) -> Key {
    ((f_hz * 1e6).round() as i64, j)
}

pub(super) struct Evaluator<'a> {
    pub(super) spec: &'a OptimizeSpec,
    pub(super) cache: Mutex<BTreeMap<Key, (f64, SteadyState)>>,
    /// Classifications run outside the cache (the boundary location).
    pub(super) extra: std::sync::atomic::AtomicUsize,
}

impl Evaluator<'_> {
    /// Classifies the points `(f_hz, load index)` not yet in the cache, in parallel.
    pub(super) fn ensure(&self, points: &[(f64, usize)]) {
        let todo: Vec<(f64, usize)> = {
            let cache = self.cache.lock().expect("no panic while holding the cache");
            let mut seen = std::collections::BTreeSet::new();
            points
                .iter()
                .copied()
                .filter(|&(f, j)| !cache.contains_key(&key(f, j)) && seen.insert(key(f, j)))
                .collect()
        };
        let one = |&(f, j): &(f64, usize)| {
            let p = self.spec.params_at(f, self.spec.load_kg.value(j));
            let c = match p.validate() {
                Ok(()) => {
                    classify(&p, self.spec.tol, &self.spec.opts).unwrap_or_else(SteadyState::from)
                }
                Err(e) => SteadyState::failed(e.to_string()),
            };
            (key(f, j), (f, c))
        };
        #[cfg(feature = "parallel")]
        let done: Vec<(Key, (f64, SteadyState))> = {
            use rayon::prelude::*;
            todo.par_iter().map(one).collect()
        };
        #[cfg(not(feature = "parallel"))]
        let done: Vec<(Key, (f64, SteadyState))> = todo.iter().map(one).collect();
        self.cache
            .lock()
            .expect("no panic while holding the cache")
            .extend(done);
    }

    pub(super) fn get(&self, f_hz: f64, j: usize) -> SteadyState {
        self.ensure(&[(f_hz, j)]);
        self.cache.lock().expect("no panic while holding the cache")[&key(f_hz, j)]
            .1
            .clone()
    }

    pub(super) fn lattice(&self, i: usize, j: usize) -> SteadyState {
        self.get(self.spec.freq_hz.value(i), j)
    }

    pub(super) fn value(&self, i: usize, j: usize) -> f64 {
        self.spec.criterion.value(&self.lattice(i, j))
    }

    /// The margin verdict of an admissible lattice point (probes run in parallel).
    pub(super) fn margin_ok(&self, i: usize, j: usize) -> bool {
        let probes = self.margin_probes(i, j);
        self.ensure(&probes);
        let mode = self.lattice(i, j).mode;
        probes.iter().all(|&(g, j)| self.get(g, j).mode == mode)
    }

    /// True when the spec requires no value, or when the required value is meaningful at
    /// lattice point (i, j) and rises with soil stiffness there (up to three more runs: the
    /// point's values and the two stiffness probes, outside the cache).
    pub(super) fn value_rises(&self, i: usize, j: usize) -> bool {
        let spec = self.spec;
        let Some(q) = spec.require_meaningful else {
            return true;
        };
        let p = spec.params_at(spec.freq_hz.value(i), spec.load_kg.value(j));
        let (steady, ccc) = (SteadyOptions::default(), CccOptions::default());
        // The mode of a point whose value is meaningful.
        let mode = match classify_with_values(&p, spec.tol, &spec.opts, &steady, &ccc) {
            Ok((c, Ok(v))) if v.get(q).is_meaningful() => Some(c.mode),
            _ => None,
        };
        let meaningful = mode.is_some();
        let slope = |mode| {
            stiffness_slope(
                &p,
                mode,
                q,
                spec.stiffness_step,
                spec.tol,
                &spec.opts,
                &steady,
                &ccc,
            )
        };
        let rises = mode.is_some_and(|m| slope(m).is_some_and(|d| d > 0.0));
        // The point's run, and the two probes when the value was meaningful (a failed first
        // probe skips the second: counted all the same, the count is an upper bound then).
        let runs = if meaningful { 3 } else { 1 };
        self.extra
            .fetch_add(runs, std::sync::atomic::Ordering::Relaxed);
        rises
    }

    /// The margin probes of lattice point (i, j).
    pub(super) fn margin_probes(&self, i: usize, j: usize) -> Vec<(f64, usize)> {
        let f = self.spec.freq_hz.value(i);
        // A probe beyond the range moves to the range's end: the machine cannot go further, but a
        // mode change between the point and the end is within reach of a drift.
        let (lo, hi) = (self.spec.freq_hz.lo, self.spec.freq_hz.hi);
        let mut probes: Vec<(f64, usize)> = Vec::new();
        for d in self.spec.margin_offsets_hz() {
            let g = if self.spec.in_freq_range(f + d) {
                f + d
            } else {
                (f + d).clamp(lo, hi)
            };
            if g != f && !probes.iter().any(|p| p.0 == g) {
                probes.push((g, j));
            }
        }
        probes
    }

    /// One side of the boundary search from lattice point (i, j); `dir` is -1 or +1.
    pub(super) fn boundary(&self, i: usize, j: usize, dir: f64) -> BoundaryDistance {
        let spec = self.spec;
        let f0 = spec.freq_hz.value(i);
        let mode = self.lattice(i, j).mode;
        let reach = spec.boundary_search_margins * spec.margin_hz;
        let limit = if dir > 0.0 {
            (spec.freq_hz.hi - f0).min(reach)
        } else {
            (f0 - spec.freq_hz.lo).min(reach)
        }
        .max(0.0);
        // Walk out in half-margin steps (these coincide with the margin probes), then bisect.
        // Floors keep a zero margin or resolution from stalling the walk or the bisection.
        let resolution = spec.boundary_resolution_hz.max(1e-6);
        let stride = (0.5 * spec.margin_hz).max(resolution);
        let mut same = 0.0;
        let mut found = None;
        let mut d = stride;
        while d <= limit + 1e-9 {
            let c = self.get(f0 + dir * d, j);
            if c.mode != mode {
                found = Some((d, c.mode));
                break;
            }
            same = d;
            d += stride;
        }
        if found.is_none() && limit - same > 1e-9 {
            let c = self.get(f0 + dir * limit, j);
            if c.mode != mode {
                found = Some((limit, c.mode));
            } else {
                same = limit;
            }
        }
        let Some((diff, beyond)) = found else {
            return BoundaryDistance {
                distance_hz: None,
                bracket_hz: 0.0,
                searched_hz: same,
                beyond: None,
            };
        };
        // Inside the bracket the change is located as `compactor map --boundaries` locates a
        // map's boundaries: by the continued orbit at a bifurcation, by bisection otherwise.
        let load = spec.load_kg.value(j);
        let params_at = |f: f64| {
            let p = spec.params_at(f, load);
            p.validate().ok().map(|()| p)
        };
        let opts = BoundaryOptions {
            tol: 0.5 * resolution,
            ..BoundaryOptions::default()
        };
        let l = locate_change(
            &params_at,
            spec.tol,
            &spec.opts,
            &self.get(f0 + dir * same, j),
            f0 + dir * same,
            f0 + dir * diff,
            &|c: &SteadyState| c.mode == mode,
            true,
            &opts,
        );
        self.extra
            .fetch_add(l.evaluations, std::sync::atomic::Ordering::Relaxed);
        BoundaryDistance {
            distance_hz: Some((l.at - f0).abs()),
            bracket_hz: l.bracket[1] - l.bracket[0],
            searched_hz: diff,
            beyond: Some(l.beyond.unwrap_or(beyond)),
        }
    }
}
