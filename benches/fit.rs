//! Benchmarks of the model-against-field path: one aligned residual (what every fit iteration
//! pays per parameter), one full comparison (classified steady state), and a three-parameter fit
//! from one start 40 % off, on a 0.3 s window that the model itself made (frame 3, 35 Hz,
//! 1000 kg, 3200 Hz samples).
//!
//! `cargo bench -p compactor-benches --bench fit`

use std::hint::black_box;

use compactor_core::compare::{aligned_force, compare, CompareOptions, FieldWindow};
use compactor_core::fit::{fit, FitOptions};
use compactor_core::ode::Tolerances;
use compactor_core::Scenario;
use criterion::{criterion_group, criterion_main, Criterion};

fn benches(c: &mut Criterion) {
    let p = Scenario::bundled_with_overrides("frame3", &["m_a=1000".into()])
        .expect("bundled")
        .params;
    let w = FieldWindow::from_model(&p, 4.0, 0.3, 3200.0, Tolerances::default()).expect("runs");
    let opts = CompareOptions::default();
    let mut g = c.benchmark_group("field_model");
    g.bench_function("aligned_residual/frame3_0.3s", |b| {
        b.iter(|| black_box(aligned_force(&p, &w, &opts).expect("runs").sse_n2))
    });
    g.bench_function("compare/frame3_0.3s", |b| {
        b.iter(|| black_box(compare(&p, &w, &opts).expect("runs").agreement.rms_error_n))
    });
    let mut start = p;
    start.soil.stiffness_n_per_m *= 1.4;
    start.soil.damping_ns_per_m *= 0.6;
    start.soil.plastic_stiffness_n_per_m = p.soil.plastic_stiffness_n_per_m.map(|k| k * 1.4);
    let fopts = FitOptions {
        starts: 1,
        ..FitOptions::default()
    };
    g.sample_size(10);
    g.bench_function("fit_k_e_c_e_k_p/one_start", |b| {
        b.iter(|| black_box(fit(&start, &w, &fopts, ()).expect("fits").evaluations))
    });
    g.finish();
}

criterion_group!(field_model, benches);
criterion_main!(field_model);
