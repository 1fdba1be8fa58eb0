//! `compactor map --dry-run`: what a map would be, before it is run: its cells, how they fall
//! into shards, and its cost, extrapolated from a few cells actually classified and timed.
//!
//! The sample is a simple random sample of the cells (without replacement, a fixed seed, so
//! two dry runs of one map classify the same cells). The cost of the map is the population
//! total estimated from the sample mean, `N · mean`, with the standard error
//! `N · s / √n · √(1 − n/N)` (`s` the sample's standard deviation, the last factor the
//! finite-population correction: a sample of every cell has no error). Cell costs are skewed
//! (a period-180 orbit or a torus can cost a hundred cheap cells), so the report gives the
//! spread of the sample too and says that rare slow cells may be missed.

use std::fmt::Write as _;
use std::time::Instant;

use rayon::prelude::*;

use crate::journal::SweepMode;
use crate::mapping::plan::MapSetup;
use crate::mapping::summary::describe_cell;
use crate::numfmt::{num, plural};

/// Cells classified by default to estimate the cost (`--sample`).
pub(crate) const DEFAULT_SAMPLE: usize = 12;

/// `--sample N`: the number of cells to classify and time, at least 1.
pub(crate) fn parse_sample(text: &str) -> Result<usize, String> {
    match text.trim().parse::<usize>() {
        Ok(n) if n >= 1 => Ok(n),
        _ => Err(format!(
            "`{text}`: --sample is how many of the map's cells the dry run classifies and times \
             to estimate its cost: expected a whole number of at least 1 (default \
             {DEFAULT_SAMPLE}; more cells, a narrower estimate)"
        )),
    }
}

/// The cost of a map estimated from a sample of its cells.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Estimate {
    /// Estimated total compute time of all cells, s (one thread each).
    pub(crate) total_s: f64,
    /// Standard error of `total_s`, s.
    pub(crate) std_error_s: f64,
    /// Mean compute time of a sampled cell, s.
    pub(crate) mean_s: f64,
    /// Cheapest and dearest sampled cell, s.
    pub(crate) range_s: (f64, f64),
}

/// The estimate of the total time of `population` cells from the sampled times `sample_s`
/// (seconds, at least one).
pub(crate) fn estimate(sample_s: &[f64], population: usize) -> Estimate {
    let n = sample_s.len().max(1) as f64;
    let big_n = population as f64;
    let mean = sample_s.iter().sum::<f64>() / n;
    let var = if sample_s.len() > 1 {
        sample_s.iter().map(|t| (t - mean).powi(2)).sum::<f64>() / (n - 1.0)
    } else {
        // One cell says nothing about the spread: as uncertain as the cell itself.
        mean * mean
    };
    let fpc = (1.0 - n / big_n).max(0.0);
    let (lo, hi) = sample_s
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(l, h), &t| (l.min(t), h.max(t)));
    Estimate {
        total_s: big_n * mean,
        std_error_s: big_n * (var / n).sqrt() * fpc.sqrt(),
        mean_s: mean,
        range_s: (lo, hi),
    }
}

/// `n` distinct cell indices of `0..cells` (all of them when `n >= cells`), drawn with a fixed
/// seed, in increasing order.
pub(crate) fn sample_cells(cells: usize, n: usize) -> Vec<usize> {
    if n >= cells {
        return (0..cells).collect();
    }
    // Floyd's algorithm with SplitMix64: n draws, no allocation of the population.
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = || {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    };
    let mut chosen = std::collections::BTreeSet::new();
    for j in cells - n..cells {
        let t = (next() % (j as u64 + 1)) as usize;
        if !chosen.insert(t) {
            chosen.insert(j);
        }
    }
    chosen.into_iter().collect()
}

/// Cells of the smallest and the largest shard of `n` (and how many shards are empty), for a
/// map of `units` shard units (cells, or frequency lines with `--sweep`) of `per_unit` cells
/// each in `dirs` directions.
fn shard_sizes(units: usize, per_unit: usize, dirs: usize, n: usize) -> (usize, usize, usize) {
    let small = units / n * per_unit * dirs;
    let large = units.div_ceil(n) * per_unit * dirs;
    (small, large, n.saturating_sub(units))
}

fn seconds(s: f64) -> String {
    if s >= 7200.0 {
        format!("{} h", num((s / 360.0).round() / 10.0))
    } else if s >= 120.0 {
        format!("{} min", num((s / 6.0).round() / 10.0))
    } else if s >= 1.0 {
        format!("{} s", num((s * 10.0).round() / 10.0))
    } else {
        format!("{} ms", num((s * 1e4).round() / 10.0))
    }
}

/// Runs the dry run of `setup`: classifies `sample` cells on `pool`, returns the report.
/// `shards` is the number of shards to describe (none: one run).
pub(crate) fn report(
    setup: &MapSetup,
    shards: Option<usize>,
    sample: usize,
    pool: &rayon::ThreadPool,
) -> String {
    let id = &setup.identity;
    let cells = id.num_cells();
    let dirs = id.sweep.directions().len();
    let total = cells * dirs;
    let mut s = String::new();
    let sizes: Vec<String> = id.axes.iter().map(|a| a.values.len().to_string()).collect();
    let names: Vec<&str> = id.axes.iter().map(|a| a.name.as_str()).collect();
    let _ = writeln!(
        s,
        "map: {} ({} of {}{}), scenario {}",
        plural(total, "cell"),
        sizes.join(" x "),
        names.join(" x "),
        if dirs > 1 { ", 2 sweeps" } else { "" },
        id.scenario.name
    );
    let nf = id.axes[0].values.len();
    let (units, per_unit) = if id.sweep == SweepMode::None {
        (cells, 1)
    } else {
        (cells / nf, nf)
    };
    if let Some(n) = shards {
        let (small, large, empty) = shard_sizes(units, per_unit, dirs, n);
        let each = if small == large {
            format!("{} each", plural(small, "cell"))
        } else {
            format!("{small} or {large} cells each")
        };
        let _ = writeln!(
            s,
            "shards: {n}, {each}{}",
            if id.sweep == SweepMode::None {
                String::new()
            } else {
                format!(" (whole lines of {})", plural(nf, "frequency"))
            }
        );
        if empty > 0 {
            let _ = writeln!(
                s,
                "  {empty} of the {n} shards would have no cell: --shards {units} is enough"
            );
        }
    }
    let picked = sample_cells(cells, sample.max(1));
    let threads = pool.current_num_threads();
    let spec = &setup.spec;
    let start = Instant::now();
    let timed: Vec<(usize, f64, String)> = pool.install(|| {
        picked
            .par_iter()
            .map(|&i| {
                let t = Instant::now();
                let r = spec.run_cell(i);
                (
                    i,
                    t.elapsed().as_secs_f64(),
                    r.outcome.mode().label().to_string(),
                )
            })
            .collect()
    });
    let wall = start.elapsed().as_secs_f64();
    let times: Vec<f64> = timed.iter().map(|t| t.1).collect();
    let e = estimate(&times, total);
    let _ = writeln!(
        s,
        "sample: {} of {} classified in {} on {}: {} to {} per cell, mean {}",
        picked.len(),
        plural(cells, "cell"),
        seconds(wall),
        plural(threads, "thread"),
        seconds(e.range_s.0),
        seconds(e.range_s.1),
        seconds(e.mean_s)
    );
    if let Some((i, t, mode)) = timed.iter().max_by(|a, b| a.1.total_cmp(&b.1)) {
        let _ = writeln!(
            s,
            "  dearest sampled cell: {} ({mode}), {}",
            describe_cell(id, *i),
            seconds(*t)
        );
    }
    let exact = picked.len() >= cells && dirs == 1;
    let err = if exact {
        " (every cell was sampled)".to_string()
    } else {
        format!(
            " ± {} (two standard errors of the sample mean)",
            seconds(2.0 * e.std_error_s)
        )
    };
    let _ = writeln!(
        s,
        "estimate: {} of compute{err}, about {} on {}",
        seconds(e.total_s),
        seconds(e.total_s / threads as f64),
        plural(threads, "thread"),
    );
    if let Some(n) = shards {
        let (_, large, _) = shard_sizes(units, per_unit, dirs, n);
        let _ = writeln!(
            s,
            "  per shard: about {} of compute ({} at the sample's mean)",
            seconds(large as f64 * e.mean_s),
            plural(large, "cell")
        );
    }
    if e.range_s.0 > 0.0 && e.range_s.1 > 5.0 * e.range_s.0 && !exact {
        let _ = writeln!(
            s,
            "  the sampled cells differ {}x in cost: rare slow cells (long periods, tori) may \
             make the map dearer than this; a larger --sample narrows the estimate",
            num((e.range_s.1 / e.range_s.0).round())
        );
    }
    if id.sweep != SweepMode::None {
        let _ = writeln!(
            s,
            "  with --sweep each cell starts from its neighbour's end state; the sampled cells \
             start from rest, so the estimate is rough"
        );
    }
    let _ = writeln!(s, "nothing was written (--dry-run)");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_estimate_is_the_total_for_a_full_sample_and_scales_with_the_population() {
        let e = estimate(&[0.5, 1.5], 2);
        assert_eq!(e.total_s, 2.0);
        assert_eq!(e.std_error_s, 0.0);
        let e = estimate(&[0.5, 1.5], 200);
        assert_eq!(e.total_s, 200.0);
        // s = 0.7071, n = 2: 200 * 0.7071 / sqrt(2) * sqrt(0.99).
        assert!(
            (e.std_error_s - 100.0 * 0.99f64.sqrt()).abs() < 1e-9,
            "{e:?}"
        );
        assert_eq!(e.range_s, (0.5, 1.5));
    }

    #[test]
    fn samples_are_distinct_in_range_and_cover_small_maps() {
        assert_eq!(sample_cells(5, 12), vec![0, 1, 2, 3, 4]);
        for (cells, n) in [(10, 9), (1000, 12), (10_000_000, 12)] {
            let s = sample_cells(cells, n);
            assert_eq!(s.len(), n);
            assert!(s.windows(2).all(|w| w[0] < w[1]) && *s.last().unwrap() < cells);
        }
        // Spread over the map, not bunched at one end.
        let s = sample_cells(1000, 50);
        assert!(s.iter().filter(|&&i| i < 500).count() > 10);
        assert!(s.iter().filter(|&&i| i >= 500).count() > 10);
    }

    #[test]
    fn shard_sizes_are_floor_and_ceiling() {
        assert_eq!(shard_sizes(279, 1, 1, 32), (8, 9, 0));
        assert_eq!(shard_sizes(4, 61, 2, 8), (0, 122, 4));
        assert_eq!(shard_sizes(64, 1, 1, 32), (2, 2, 0));
    }
}

#[cfg(test)]
mod examples {
    /// The example that was in the docs.
    #[test]
    fn example_of_module_docs() {
        use crate::dry_run::{estimate, sample_cells};
        let e = estimate(&[1.0, 2.0, 3.0], 3);
        assert_eq!((e.total_s, e.std_error_s), (6.0, 0.0));
        let s = sample_cells(100, 5);
        assert_eq!(s.len(), 5);
        assert_eq!(s, sample_cells(100, 5));
    }
}
