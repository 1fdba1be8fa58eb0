//! `compactor_core::optimize` against brute force on a fine map (issue 5: "on a map computed on a
//! fine grid, the optimiser's answer is within one grid step of the best safe cell, at a fraction
//! of the map's cost").
//!
//! The brute force classifies every lattice point with the map machinery ([`MapSpec::run`]) and
//! applies the feasibility definition of the module docs itself: safe mode, finite criterion,
//! drive power within the limit, and the same mode at `f ± margin` and `f ± margin/2` where those
//! lie in the frequency range. With a margin of 1 Hz on a 0.5 Hz lattice the probes are lattice
//! points, so the map alone decides. Nothing here is tuned: the map says where the best cell is.

use compactor_core::map::{Axis, AxisParam, MapSpec, StandardBuilder};
use compactor_core::modes::{ClassifyOptions, Mode, SteadyState};
use compactor_core::optimize::{optimize, LatticeAxis, OptimizeResult, OptimizeSpec, Verdict};
use compactor_core::Scenario;

/// Frame 3 (35 Hz in the paper) from 40 to 52 Hz and 0 to 600 kg: periodic
/// loss of contact at low frequency and high load, period-2 and double jump beyond a diagonal
/// boundary, so the margin binds (the optimum lies 1 Hz from it).
fn spec() -> OptimizeSpec {
    let base = Scenario::bundled("frame3").unwrap().params;
    let mut s = OptimizeSpec::new(
        base,
        LatticeAxis::new(40.0, 52.0, 0.5),
        LatticeAxis::new(0.0, 600.0, 50.0),
    );
    s.opts = ClassifyOptions {
        max_periods: 800,
        lyapunov_periods: 100,
        ..Default::default()
    };
    s
}

/// A cell of the brute-force map as the optimiser reports one: its index and its row.
struct Cell {
    index: usize,
    class: SteadyState,
}

fn brute_force(spec: &OptimizeSpec) -> Vec<Cell> {
    let map = MapSpec {
        axes: vec![
            Axis {
                name: "freq_hz".into(),
                unit: "Hz".into(),
                values: spec.freq_hz.values(),
            },
            Axis {
                name: "m_a_kg".into(),
                unit: "kg".into(),
                values: spec.load_kg.values(),
            },
        ],
        builder: StandardBuilder {
            base: spec.base,
            params: vec![AxisParam::FreqHz, AxisParam::AddedMassKg],
        },
        tol: spec.tol,
        opts: spec.opts,
    };
    let cells: Vec<usize> = (0..map.num_cells()).collect();
    map.run(&cells, ())
        .into_iter()
        .map(|r| Cell {
            index: r.index,
            class: r.outcome.into_row(),
        })
        .collect()
}

/// Feasibility of every cell of the brute-force map, by the definition (not by the optimiser).
fn feasible_cells(spec: &OptimizeSpec, cells: &[Cell]) -> Vec<bool> {
    let nf = spec.freq_hz.len();
    let steps = (spec.margin_hz / spec.freq_hz.step).round() as i64;
    assert!(
        ((steps as f64) * spec.freq_hz.step - spec.margin_hz).abs() < 1e-12 && steps % 2 == 0,
        "the margin probes must be lattice points for this test"
    );
    cells
        .iter()
        .map(|c| {
            let (i, j) = ((c.index % nf) as i64, c.index / nf);
            let mode = c.class.mode;
            spec.safe_modes.contains(&mode)
                && spec.criterion.value(&c.class).is_finite()
                && spec
                    .max_power_w
                    .is_none_or(|p| c.class.exciter_power_w <= p)
                && [-steps, -steps / 2, steps / 2, steps].iter().all(|d| {
                    // A probe beyond the range is moved to the range's end.
                    let k = (i + d).clamp(0, nf as i64 - 1);
                    cells[j * nf + k as usize].class.mode == mode
                })
        })
        .collect()
}

/// The best feasible cell: (index, value).
fn best_cell(spec: &OptimizeSpec, cells: &[Cell], ok: &[bool]) -> (usize, f64) {
    cells
        .iter()
        .zip(ok)
        .filter(|(_, ok)| **ok)
        .map(|(c, _)| (c.index, spec.criterion.value(&c.class)))
        .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(&a.0)))
        .expect("some feasible cell")
}

fn describe(r: &OptimizeResult) -> String {
    let b = r.best.as_ref().unwrap();
    format!(
        "{} Hz, {} kg, {:.4} mm/s, {} ({} of {} cells classified)",
        b.freq_hz,
        b.load_kg,
        b.value * 1e3,
        b.class.mode.name(),
        r.evaluations,
        r.lattice_cells
    )
}

#[test]
fn optimiser_finds_the_best_safe_cell_of_a_fine_map_at_a_fraction_of_its_cost() {
    let spec = spec();
    let cells = brute_force(&spec);
    let ok = feasible_cells(&spec, &cells);
    let nf = spec.freq_hz.len();
    // A readable picture of the map in the test output: mode initial, `*` where feasible.
    for j in (0..spec.load_kg.len()).rev() {
        let row: String = (0..nf)
            .map(|i| {
                let c = &cells[j * nf + i];
                let ch = match c.class.mode {
                    Mode::ContinuousContact => 'c',
                    Mode::PeriodicLossOfContact => 'p',
                    Mode::DoubleJump => 'D',
                    Mode::Period2Alternating => 'A',
                    Mode::PeriodN => 'N',
                    Mode::Chaotic => 'X',
                    Mode::QuasiPeriodic => 'Q',
                    Mode::Unresolved => '?',
                    _ => '!',
                };
                if ok[j * nf + i] {
                    ch.to_ascii_uppercase()
                } else {
                    ch
                }
            })
            .collect();
        eprintln!("{:>5} kg  {row}", spec.load_kg.value(j));
    }
    let (bi, bv) = best_cell(&spec, &cells, &ok);
    let (bf, bl) = (bi % nf, bi / nf);
    eprintln!(
        "brute force: {} cells, {} feasible; best {} Hz, {} kg, {:.4} mm/s",
        cells.len(),
        ok.iter().filter(|x| **x).count(),
        spec.freq_hz.value(bf),
        spec.load_kg.value(bl),
        bv * 1e3
    );

    let r = optimize(&spec);
    let best = r.best.as_ref().expect("a feasible point");
    eprintln!("optimiser: {}", describe(&r));
    let (oi, oj) = best.index;
    assert!(
        oi.abs_diff(bf) <= 1 && oj.abs_diff(bl) <= 1,
        "optimiser at ({oi}, {oj}), brute force at ({bf}, {bl})"
    );
    assert!(
        ok[oj * nf + oi],
        "the optimiser's answer must be feasible by the definition"
    );
    // Within one step is the tolerance; in value it may lose at most what one step of
    // the criterion's gradient costs (here it finds the very cell: 0 lost).
    assert!(
        best.value >= 0.97 * bv,
        "optimiser {} mm/s against the best cell's {} mm/s",
        best.value * 1e3,
        bv * 1e3
    );
    assert!(
        2 * r.evaluations < r.lattice_cells,
        "{} classifications for {} cells",
        r.evaluations,
        r.lattice_cells
    );
    // The optimiser's classifications are the map's, bit for bit (a point is a pure function of
    // its parameters), and its verdicts agree with the definition where it decided them.
    for e in &r.evaluated {
        if let Some((i, j)) = e.index {
            assert_eq!(
                e.class,
                cells[j * nf + i].class,
                "{} Hz {} kg",
                e.freq_hz,
                e.load_kg
            );
            match e.verdict {
                Verdict::Feasible => assert!(ok[j * nf + i]),
                Verdict::NoMargin | Verdict::UnsafeMode | Verdict::OverPower => {
                    assert!(!ok[j * nf + i])
                }
                _ => {}
            }
        }
    }
    // The next best are feasible, distinct and not better than the best.
    assert_eq!(r.next.len(), 3);
    for n in &r.next {
        assert!(ok[n.index.1 * nf + n.index.0]);
        assert!(n.index != best.index && n.value <= best.value);
    }
    // The boundary distances respect the margin on both sides.
    let b = best.boundaries.unwrap();
    for side in [b.below, b.above] {
        if let Some(d) = side.distance_hz {
            assert!(d + 0.5 * side.bracket_hz > spec.margin_hz, "{b:?}");
        }
    }

    // With every coarse margin checked (the picture's feasible region), the answer is the same
    // and every coarse cell's verdict is decided and agrees with the brute force.
    let mut full = spec.clone();
    full.coarse_margins = true;
    let rf = optimize(&full);
    assert_eq!(rf.best.as_ref().unwrap().index, best.index);
    assert!(rf.evaluations >= r.evaluations && 2 * rf.evaluations < rf.lattice_cells);
    for e in rf.evaluated.iter().filter(|e| e.coarse) {
        let (i, j) = e.index.unwrap();
        assert_ne!(
            e.verdict,
            Verdict::MarginUnchecked,
            "{} Hz {} kg",
            e.freq_hz,
            e.load_kg
        );
        assert_eq!(e.verdict == Verdict::Feasible, ok[j * nf + i], "{e:?}");
    }
    eprintln!(
        "with coarse margins: {} classifications of {} cells",
        rf.evaluations, rf.lattice_cells
    );
}

#[test]
fn power_limit_binds_and_one_and_two_threads_agree() {
    let mut spec = spec();
    spec.load_kg = LatticeAxis::new(0.0, 300.0, 50.0);
    let run = |spec: &OptimizeSpec, threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| optimize(spec))
    };
    let free = run(&spec, 2);
    let fb = free.best.clone().expect("a feasible point");
    eprintln!(
        "no limit: {}, drive power {:.2} kW",
        describe(&free),
        fb.class.exciter_power_w / 1e3
    );
    assert_eq!(format!("{free:?}"), format!("{:?}", run(&spec, 1)));

    // A limit below the free optimum's drive power must move the answer to a point within it.
    let limit = 0.8 * fb.class.exciter_power_w;
    spec.max_power_w = Some(limit);
    let bound = run(&spec, 2);
    let bb = bound
        .best
        .clone()
        .expect("a feasible point under the limit");
    eprintln!(
        "limit {:.2} kW: {}, drive power {:.2} kW",
        limit / 1e3,
        describe(&bound),
        bb.class.exciter_power_w / 1e3
    );
    assert!(bb.class.exciter_power_w <= limit);
    assert_ne!(bb.index, fb.index);
    assert!(bb.value <= fb.value);
    for n in &bound.next {
        assert!(n.class.exciter_power_w <= limit);
    }
    assert!(bound
        .evaluated
        .iter()
        .any(|e| e.verdict == Verdict::OverPower));
}

#[test]
fn a_mode_change_between_the_point_and_the_range_end_counts_against_the_margin() {
    // Frame 3 at 300 kg changes mode just below 47.7 Hz. With the range ending at 47.9 Hz, the
    // probes f + 1 and f + 0.5 of a point above 46.9 Hz lie beyond the range; they move to its end
    // and see the change, so the optimum keeps a 1 Hz margin to it.
    let base = Scenario::bundled("frame3").unwrap().params;
    let mut s = OptimizeSpec::new(
        base,
        LatticeAxis::new(44.0, 47.9, 0.1),
        LatticeAxis::new(300.0, 300.0, 50.0),
    );
    s.opts = ClassifyOptions {
        max_periods: 800,
        lyapunov_periods: 100,
        ..Default::default()
    };
    let r = optimize(&s);
    let b = r.best.as_ref().expect("a feasible point");
    let above = b.boundaries.expect("boundaries of the optimum").above;
    if let Some(d) = above.distance_hz {
        assert!(
            d >= s.margin_hz - 0.1,
            "{} Hz: a mode change {d} Hz above",
            b.freq_hz
        );
    }
    assert!(b.freq_hz < 47.0, "{} Hz", b.freq_hz);
}
