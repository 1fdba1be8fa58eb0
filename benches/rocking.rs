//! The rocking model's cost against the vertical model's: one steady-state excitation period of
//! each, in the same run (a rocking period should cost at most 2.5 times a vertical one).
//!
//! `cargo bench -p compactor-benches --bench rocking`
//!
//! `rocking/vertical/<case>` is a period of the vertical [`Simulation`], `rocking/rocking/<case>`
//! one of a [`RockingRun`] with MODEL.md's default geometry (pitch excited) and
//! `rocking/centred/<case>` with the exciter on the plate's mass centre (no pitch: the vertical
//! model's steps, twice the state). The set-up prints the ratios from interleaved rounds (the
//! fastest of 40 each), which a machine shared with other work disturbs far less than the
//! separate criterion figures.

use std::hint::black_box;

use compactor_core::model::rocking::{RockingGeometry, RockingRun};
use compactor_core::ode::Tolerances;
use compactor_core::simulate::Simulation;
use compactor_core::Scenario;
use criterion::{criterion_group, criterion_main, Criterion};

/// Periods per timed round.
const ROUND: u64 = 50;

fn period(c: &mut Criterion) {
    let mut g = c.benchmark_group("rocking");
    for (case, ov) in [
        // The paper's frame 1 at its bundled load: the double jump.
        ("frame1", &[][..]),
        // Continuous contact: valleys and peaks in every period (the exciter inside the events).
        ("frame1_m_a3000_f30", &["m_a=3000", "f=30"][..]),
    ] {
        let ov: Vec<String> = ov.iter().map(|s: &&str| s.to_string()).collect();
        let p = Scenario::bundled_with_overrides("frame1", &ov)
            .expect("bundled")
            .params;
        let tol = Tolerances::default();
        let mut vertical = Simulation::new(&p, tol).expect("valid");
        vertical.run_periods(100, &mut ()).expect("transient");
        let runs = [
            RockingGeometry::default(),
            RockingGeometry::default().centred(),
        ]
        .map(|geo| {
            let mut run = RockingRun::rocking(&p, &geo, tol).expect("valid");
            run.run_periods(100, &mut ()).expect("transient");
            run
        });
        let [mut rocking, mut centred] = runs.clone();
        let per_period = |steps: u64| steps as f64 / 100.0;
        eprintln!(
            "rocking/{case}: accepted steps per period over the transient: vertical {:.1}, \
             rocking {:.1}, centred {:.1}",
            per_period(vertical.counts().steps),
            per_period(runs[0].counts().steps),
            per_period(runs[1].counts().steps),
        );
        let mut best = [f64::INFINITY; 3];
        let mut time = |i: usize, f: &mut dyn FnMut()| {
            let start = std::time::Instant::now();
            f();
            best[i] = best[i].min(start.elapsed().as_secs_f64() / ROUND as f64);
        };
        for _ in 0..40 {
            time(0, &mut || {
                vertical.run_periods(ROUND, &mut ()).expect("run")
            });
            time(1, &mut || rocking.run_periods(ROUND, &mut ()).expect("run"));
            time(2, &mut || centred.run_periods(ROUND, &mut ()).expect("run"));
        }
        eprintln!(
            "rocking/{case}: fastest of 40 interleaved rounds, us per period: vertical {:.2}, \
             rocking {:.2} (ratio {:.2}), centred {:.2} (ratio {:.2})",
            best[0] * 1e6,
            best[1] * 1e6,
            best[1] / best[0],
            best[2] * 1e6,
            best[2] / best[0],
        );
        // Each side starts again now and then, so the clock stays where a map's cells run.
        let restart_after = 1000.0 * p.exciter.period_s();
        let steady = vertical.clone();
        g.bench_function(format!("vertical/{case}"), |b| {
            b.iter(|| {
                if vertical.t_s() > steady.t_s() + restart_after {
                    vertical = steady.clone();
                }
                vertical.run_periods(1, &mut ()).expect("period");
                black_box(vertical.t_s())
            })
        });
        for (name, mut run, steady) in [
            ("rocking", rocking, runs[0].clone()),
            ("centred", centred, runs[1].clone()),
        ] {
            g.bench_function(format!("{name}/{case}"), |b| {
                b.iter(|| {
                    if run.t_s() > steady.t_s() + restart_after {
                        run = steady.clone();
                    }
                    run.run_periods(1, &mut ()).expect("period");
                    black_box(run.t_s())
                })
            });
        }
    }
    g.finish();
}

criterion_group!(benches, period);
criterion_main!(benches);
