//! Benchmarks: one 200-period frame-1 run, one integrator step, the bare right-hand side, the
//! cost of one period against a bare Dormand–Prince loop, a small mode map and three costly
//! map cells (`classify/...`). Names follow `group/case/size`.
//!
//! `cargo bench -p compactor-benches --bench simulate`
//!
//! The `period` group: `period/simulation/<case>` is one steady-state
//! excitation period of a real [`Simulation`] as a map cell runs it (events, dense output, the
//! period clock, no recording observer); `period/bare_dopri5/<case>` is a bare Dormand–Prince
//! loop over the same model right-hand side for the same number of step attempts (accepted and
//! rejected) as that period needs, with a fixed step: six stages, the fifth-order solution and
//! the error norm, no step control, no events, no dense output. Their ratio is the overhead of
//! everything around the method. `period/bare_dopri5_pi/<case>` adds the PI step-size factor
//! (one `ln`, one `exp` per step, as any adaptive Dormand–Prince pays) to the bare loop, without
//! feeding it back. `period/bare_dopri5_adaptive/<case>` is the bare loop made adaptive with
//! Hairer's PI controller: the error accepts or rejects the step and the PI factor sets the next
//! one (a rejected step retries as `Dopri5` does, `err^(-1/5)`, at most 10x shorter).
//! The bare loops call the model's
//! `rhs` at every stage (a sine each), as a textbook loop does, while the simulation shares
//! the exciter's sine between its stages (docs/model.md section 8); the set-up also prints the
//! fixed-step and the adaptive loop with that sharing, the like-for-like figures.
//! `period/bare_dopri5_replay/<case>` takes the simulation's own steps: the bare loop (shared
//! exciter force) with the step sizes the simulation's accepted steps had over 200 steady-state
//! periods, in their order and cycled, as many attempts as the simulation made; no control, no
//! events, no dense output. A fixed step lets the compiler compute every step-size product of
//! the tableau (`A_ij h`, `C_i h`, the small-angle series of the stage forces) once, outside the
//! loop; no loop over steps of varying size can, so the replay is the bare loop "for the same
//! steps" in the literal sense, and the fixed-step loop a floor below it.
//! `period/bare_dopri5_replay_pi/<case>` is the replay with the PI factor computed at every
//! attempt (one `ln`, one `exp`, not fed back, as `bare_dopri5_pi`): the work of a bare adaptive
//! Dormand–Prince 5(4) loop, whose embedded error estimate exists to set the next step, for
//! exactly the simulation's steps; what the simulation adds to it is dense output, event
//! location, the hybrid phases and the period clock. The set-up also prints the
//! ratios from interleaved rounds (the fastest of 40 each), which a machine shared with other
//! work disturbs far less than the separate criterion figures. Only `cargo bench -p
//! compactor-benches --bench simulate -- period` runs that group (`-- period/none` only its
//! set-up, the ratios).

use std::hint::black_box;

use compactor_core::ccc::{classify_with_values, CccOptions, SteadyOptions};
use compactor_core::map::{Axis, AxisParam, CellBuilder, MapSpec, StandardBuilder};
use compactor_core::model::{Phase, PlateModel, State, STATE_LEN};
use compactor_core::modes::{classify, ClassifyOptions};
use compactor_core::ode::{Dopri5, SpeedHooks, System, Tolerances};
use compactor_core::simulate::{Observer, Simulation, StepView};
use compactor_core::Scenario;
use criterion::{criterion_group, criterion_main, Criterion};

// The bare loops take the integrator's own coefficients: the file is compiled into the bench, as
// the core keeps its tableau private (the bench uses some of them; the file's own test is the
// core's to run).
#[allow(dead_code, unused_imports)]
#[path = "../crates/compactor-core/src/ode/tableau.rs"]
mod tableau;
use tableau::*;

fn frame1(m_a: f64) -> compactor_core::ModelParams {
    Scenario::bundled_with_overrides("frame1", &[format!("m_a={m_a}")])
        .expect("bundled")
        .params
}

fn run(c: &mut Criterion) {
    let p = frame1(250.0);
    let mut g = c.benchmark_group("simulate");
    g.bench_function("frame1_m_a250/200_periods", |b| {
        b.iter(|| {
            let mut sim = Simulation::new(&p, Tolerances::default()).expect("valid");
            sim.run_periods(200, &mut ()).expect("run");
            black_box(sim.counts())
        })
    });
    g.finish();
}

fn kernels(c: &mut Criterion) {
    let p = frame1(250.0);
    let model = PlateModel::new(&p);
    let (y0, _) = model.equilibrium();
    let mut g = c.benchmark_group("kernel");
    g.bench_function("rhs/plate/8", |b| {
        let mut d = [0.0; 8];
        let mut t = 0.0;
        b.iter(|| {
            t += 1e-5;
            model.rhs(black_box(t), black_box(&y0), &mut d);
            black_box(d[1])
        })
    });
    g.bench_function("step/plate/8", |b| {
        let mut m = PlateModel::new(&p);
        let mut s = Dopri5::new(Tolerances::default()).expect("tol");
        s.reset(&m, 0.0, y0).expect("reset");
        b.iter(|| {
            // Restart after a long way so the clock stays in range.
            if s.t() > 100.0 {
                s.reset(&m, 0.0, y0).expect("reset");
            }
            black_box(s.step(&mut m, f64::INFINITY).expect("step"))
        })
    });
    g.finish();
}

/// One bare Dormand–Prince 5(4) attempt of `h` from `(t, y)` with FSAL derivative `f`: the six
/// stages, the fifth-order solution into `y_new` and its derivative into `f_new`; returns the
/// error norm (RMS of the scaled embedded error, `atol` per component, `rtol` 1e-8). Each stage
/// calls `rhs` (a sine per stage), as the bare loop does; with `SHARED` the stages take
/// the exciter force as `Dopri5` does (`forcings_after` for the four interior ones, one
/// `forcing` for the last stage and FSAL).
#[inline(always)]
fn bare_attempt<const SHARED: bool>(
    sys: &PlateModel,
    (t, y, f): (f64, &State, &State),
    h: f64,
    atol: &State,
    y_new: &mut State,
    f_new: &mut State,
) -> f64 {
    const N: usize = STATE_LEN;
    let rtol = 1e-8;
    let k1 = *f;
    let (mut k2, mut k3, mut k4, mut k5, mut k6, mut ys) =
        ([0.0; N], [0.0; N], [0.0; N], [0.0; N], [0.0; N], [0.0; N]);
    let mut u = [[0.0; 2]; 4];
    let mut u_end = [0.0; 2];
    if SHARED {
        sys.forcings_after(t, &[C2 * h, C3 * h, C4 * h, C5 * h], &mut u);
        u_end = sys.forcing(t + h);
    }
    let rhs = |ti: f64, ui: [f64; 2], ys: &State, d: &mut State| {
        if SHARED {
            sys.rhs_forced(ti, ui, ys, d)
        } else {
            sys.rhs(ti, ys, d)
        }
    };
    for i in 0..N {
        ys[i] = y[i] + h * (A21 * k1[i]);
    }
    rhs(t + C2 * h, u[0], &ys, &mut k2);
    for i in 0..N {
        ys[i] = y[i] + h * (A31 * k1[i] + A32 * k2[i]);
    }
    rhs(t + C3 * h, u[1], &ys, &mut k3);
    for i in 0..N {
        ys[i] = y[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
    }
    rhs(t + C4 * h, u[2], &ys, &mut k4);
    for i in 0..N {
        ys[i] = y[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
    }
    rhs(t + C5 * h, u[3], &ys, &mut k5);
    for i in 0..N {
        ys[i] = y[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
    }
    rhs(t + h, u_end, &ys, &mut k6);
    for i in 0..N {
        y_new[i] = y[i] + h * (B1 * k1[i] + B3 * k3[i] + B4 * k4[i] + B5 * k5[i] + B6 * k6[i]);
    }
    rhs(t + h, u_end, y_new, f_new);
    let mut s = 0.0;
    for i in 0..N {
        let e =
            h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * f_new[i]);
        let sk = atol[i] + rtol * y[i].abs().max(y_new[i].abs());
        s += (e / sk) * (e / sk);
    }
    (s / N as f64).sqrt()
}

/// The PI factor of Hairer's `dopri5` (`beta` 0.04) from an accepted step's error and the log of
/// the previous one's (floored at 1e-4), as one `ln` and one `exp`; updates `ln_err_old`.
#[inline(always)]
fn pi_factor(err: f64, ln_err_old: &mut f64) -> f64 {
    let ln_err = err.max(1e-300).ln();
    let fac = ((0.17 * ln_err - 0.04 * *ln_err_old).exp() / 0.9).clamp(0.1, 5.0);
    *ln_err_old = ln_err.max((1e-4f64).ln());
    fac
}

/// `n` step attempts of the bare Dormand–Prince 5(4) method from `(t, y)` with FSAL derivative
/// `f` and step `h`; returns the sum of the error norms (so nothing is optimised away).
///
/// Fixed-step (`ADAPTIVE` false): every attempt is taken with the same `h`; with `controller`
/// each also computes the PI step-size factor as `Dopri5` does (one `ln`, one `exp`) without
/// feeding it back, so the step count is the one asked for. Adaptive: each step's error decides
/// acceptance and the PI factor sets the next step, as `Dopri5` does (no events, no dense
/// output, no stop time); unlike the fixed-step loop each step then waits for the previous
/// one's error norm, `ln` and `exp`, the latency that adaptivity puts on the critical path of
/// any adaptive integrator, and `h` is left at the last proposal.
fn bare_loop<const SHARED: bool, const ADAPTIVE: bool>(
    sys: &PlateModel,
    (t, y, f): (&mut f64, &mut State, &mut State),
    h: &mut f64,
    n: usize,
    controller: bool,
) -> f64 {
    let mut ln_err_old = (1e-4f64).ln();
    let atol: State = sys.scale().map(|s| 1e-8 * s);
    let (mut y_new, mut f_new) = ([0.0; STATE_LEN], [0.0; STATE_LEN]);
    let mut err_sum = 0.0;
    for _ in 0..n {
        let err = bare_attempt::<SHARED>(sys, (*t, y, f), *h, &atol, &mut y_new, &mut f_new);
        err_sum += err;
        if ADAPTIVE && err > 1.0 {
            *h /= (err.powf(0.2) / 0.9).min(10.0);
            continue;
        }
        if ADAPTIVE || controller {
            let fac = pi_factor(err, &mut ln_err_old);
            err_sum += fac;
            if ADAPTIVE {
                *t += *h;
                *h /= fac;
                *y = y_new;
                *f = f_new;
                continue;
            }
        }
        *t += *h;
        *y = y_new;
        *f = f_new;
    }
    err_sum
}

/// A bare adaptive loop that runs on from where it stopped, with its own step size, and starts
/// again from `y0` once its clock passes `restart_s` (so that it stays where a map cell runs).
struct AdaptiveRun {
    t: f64,
    y: State,
    f: State,
    h: f64,
}

impl AdaptiveRun {
    fn new(model: &PlateModel, y0: State, h: f64) -> Self {
        let mut f = [0.0; STATE_LEN];
        model.rhs(0.0, &y0, &mut f);
        Self {
            t: 0.0,
            y: y0,
            f,
            h,
        }
    }

    fn run<const SHARED: bool>(
        &mut self,
        model: &PlateModel,
        (y0, h0, restart_s): (State, f64, f64),
        n: usize,
    ) -> f64 {
        if self.t > restart_s {
            *self = Self::new(model, y0, h0);
        }
        let AdaptiveRun { t, y, f, h } = self;
        bare_loop::<SHARED, true>(model, (t, y, f), h, n, true)
    }
}

/// The accepted steps of a run in order (steps that end in an event too): each one's length, s,
/// and the contact phase it was taken in.
#[derive(Default)]
struct StepSizes(Vec<(f64, Phase)>);

impl Observer for StepSizes {
    fn on_step(&mut self, step: &StepView<'_>) {
        self.0.push((step.t_end_s - step.t_start_s, step.phase));
    }
}

/// `n` attempts of the bare Dormand–Prince loop (shared exciter force) from `(t, y)` with FSAL
/// derivative `f`, with the steps `hs_s` in order and cycled, each in the simulation's phase
/// (the right-hand side costs more in loading than in flight), every attempt taken (no
/// control, no events, no dense output); returns the sum of the error norms.
fn replay_loop<const CONTROLLER: bool>(
    sys: &mut PlateModel,
    (t, y, f): (&mut f64, &mut State, &mut State),
    hs_s: &[(f64, Phase)],
    n: usize,
) -> f64 {
    let atol: State = sys.scale().map(|s| 1e-8 * s);
    let (mut y_new, mut f_new) = ([0.0; STATE_LEN], [0.0; STATE_LEN]);
    let mut err_sum = 0.0;
    let mut ln_err_old = (1e-4f64).ln();
    for &(h, phase) in hs_s.iter().cycle().take(n) {
        // The state is not one of that phase (the replay's trajectory is not the simulation's):
        // only the cost of its right-hand side is taken, and every value stays finite.
        sys.set_phase(phase);
        let err = bare_attempt::<true>(sys, (*t, y, f), h, &atol, &mut y_new, &mut f_new);
        err_sum += err;
        if CONTROLLER {
            err_sum += pi_factor(err, &mut ln_err_old);
        }
        *t += h;
        *y = y_new;
        *f = f_new;
    }
    err_sum
}

/// Times `run` (50 periods' worth) and keeps the fastest per-period time in `best`.
fn fastest_per_period(best: &mut f64, run: impl FnOnce() -> f64) {
    let start = std::time::Instant::now();
    black_box(run());
    *best = best.min(start.elapsed().as_secs_f64() / 50.0);
}

/// One steady-state period of a real run against the bare loop for as many step attempts.
fn period(c: &mut Criterion) {
    let mut g = c.benchmark_group("period");
    for (case, ov) in [
        // The paper's double jump: flights, touchdowns, peaks, lift-offs.
        ("frame1_m_a250", &["m_a=250"][..]),
        // Continuous contact: valleys and peaks in every period (the exciter inside the events).
        ("frame1_m_a3000_f30", &["m_a=3000", "f=30"][..]),
    ] {
        let ov: Vec<String> = ov.iter().map(|s| s.to_string()).collect();
        let p = Scenario::bundled_with_overrides("frame1", &ov)
            .expect("bundled")
            .params;
        let mut sim = Simulation::new(&p, Tolerances::default()).expect("valid");
        sim.run_periods(100, &mut ()).expect("transient");
        // Step attempts per steady-state period, for the bare loop.
        let before = sim.counts();
        let mut steps = StepSizes::default();
        sim.run_periods(200, &mut steps).expect("run");
        let hs_s = steps.0;
        let after = sim.counts();
        let attempts =
            (after.steps + after.rejected_steps) - (before.steps + before.rejected_steps);
        let per_period = (attempts as f64 / 200.0).round() as usize;
        eprintln!(
            "period/{case}: {per_period} step attempts, {:.1} rhs evaluations and {:.2} events per period",
            (after.rhs_evals - before.rhs_evals) as f64 / 200.0,
            (after.events() - before.events()) as f64 / 200.0
        );
        // The ratio itself, robust to a shared machine: interleaved rounds of 50 periods each,
        // the fastest round of each side (other processes only ever add time).
        let model = PlateModel::new(&p);
        // The replays' own model: they set its phase step by step.
        let mut replayed = model.clone();
        let (y0, _) = model.equilibrium();
        let h = p.exciter.period_s() / per_period as f64;
        let (mut t, mut y, mut f) = (0.0, y0, [0.0; STATE_LEN]);
        model.rhs(t, &y, &mut f);
        // The fixed-step loops' step (they never change it).
        let mut hf = h;
        // The adaptive loops run on from their own states with their own step sizes; per
        // period they are given the simulation's number of attempts.
        let restart = (y0, h, 1000.0 * p.exciter.period_s());
        let (mut adaptive, mut adaptive_shared) = (
            AdaptiveRun::new(&model, y0, h),
            AdaptiveRun::new(&model, y0, h),
        );
        let n = 50 * per_period;
        // Every fixed-step loop (and the replay) starts again from rest now and then.
        let restart_fixed = |t: &mut f64, y: &mut State, f: &mut State| {
            if *t > 1000.0 * p.exciter.period_s() {
                (*t, *y) = (0.0, y0);
                model.rhs(*t, y, f);
            }
        };
        let (mut tr, mut yr, mut fr) = (0.0, y0, f);
        let (mut tq, mut yq, mut fq) = (0.0, y0, f);
        let mut best = [f64::INFINITY; 8];
        for _ in 0..40 {
            let start = std::time::Instant::now();
            sim.run_periods(50, &mut ()).expect("run");
            best[0] = best[0].min(start.elapsed().as_secs_f64() / 50.0);
            fastest_per_period(&mut best[1], || {
                bare_loop::<false, false>(&model, (&mut t, &mut y, &mut f), &mut hf, n, false)
            });
            fastest_per_period(&mut best[2], || {
                bare_loop::<false, false>(&model, (&mut t, &mut y, &mut f), &mut hf, n, true)
            });
            fastest_per_period(&mut best[3], || adaptive.run::<false>(&model, restart, n));
            fastest_per_period(&mut best[4], || {
                bare_loop::<true, false>(&model, (&mut t, &mut y, &mut f), &mut hf, n, false)
            });
            fastest_per_period(&mut best[5], || {
                adaptive_shared.run::<true>(&model, restart, n)
            });
            fastest_per_period(&mut best[6], || {
                restart_fixed(&mut tr, &mut yr, &mut fr);
                replay_loop::<false>(&mut replayed, (&mut tr, &mut yr, &mut fr), &hs_s, n)
            });
            fastest_per_period(&mut best[7], || {
                restart_fixed(&mut tq, &mut yq, &mut fq);
                replay_loop::<true>(&mut replayed, (&mut tq, &mut yq, &mut fq), &hs_s, n)
            });
        }
        eprintln!(
            "period/{case}: fastest of 40 interleaved rounds, us per period: simulation {:.2}, \
             bare loop {:.2} (ratio {:.2}), bare loop with the PI controller {:.2} (ratio {:.2}), \
             bare adaptive loop {:.2} (ratio {:.2}); the fixed-step loop with the simulation's \
             shared exciter force at the stages {:.2} (ratio {:.2}), the adaptive loop with it {:.2} \
             (ratio {:.2}); the bare loop with the simulation's own steps (replay) {:.2} (ratio {:.2}), \
             the replay with the PI controller {:.2} (ratio {:.2})",
            best[0] * 1e6,
            best[1] * 1e6,
            best[0] / best[1],
            best[2] * 1e6,
            best[0] / best[2],
            best[3] * 1e6,
            best[0] / best[3],
            best[4] * 1e6,
            best[0] / best[4],
            best[5] * 1e6,
            best[0] / best[5],
            best[6] * 1e6,
            best[0] / best[6],
            best[7] * 1e6,
            best[0] / best[7]
        );
        // Criterion runs a million periods or more: each side starts again now and then, so
        // that the clock stays where a map's cells run (below 2,000 periods; an hour of
        // simulated time would make an ulp of t larger than the event tolerance, and sin's
        // argument ten thousand times larger).
        let steady = sim.clone();
        g.bench_function(format!("simulation/{case}"), |b| {
            b.iter(|| {
                if sim.t_s() > steady.t_s() + 1000.0 * p.exciter.period_s() {
                    sim = steady.clone();
                }
                sim.run_periods(1, &mut ()).expect("period");
                black_box(sim.t_s())
            })
        });
        for (name, controller) in [("bare_dopri5", false), ("bare_dopri5_pi", true)] {
            g.bench_function(format!("{name}/{case}"), |b| {
                b.iter(|| {
                    restart_fixed(&mut t, &mut y, &mut f);
                    black_box(bare_loop::<false, false>(
                        &model,
                        (&mut t, &mut y, &mut f),
                        &mut hf,
                        per_period,
                        controller,
                    ))
                })
            });
        }
        g.bench_function(format!("bare_dopri5_adaptive/{case}"), |b| {
            b.iter(|| black_box(adaptive.run::<false>(&model, restart, per_period)))
        });
        for (name, controller) in [
            ("bare_dopri5_replay", false),
            ("bare_dopri5_replay_pi", true),
        ] {
            g.bench_function(format!("{name}/{case}"), |b| {
                b.iter(|| {
                    restart_fixed(&mut tr, &mut yr, &mut fr);
                    let state = (&mut tr, &mut yr, &mut fr);
                    black_box(if controller {
                        replay_loop::<true>(&mut replayed, state, &hs_s, per_period)
                    } else {
                        replay_loop::<false>(&mut replayed, state, &hs_s, per_period)
                    })
                })
            });
        }
    }
    g.finish();
}

fn small_map(c: &mut Criterion) {
    let base = frame1(0.0);
    let spec = MapSpec {
        axes: vec![
            Axis {
                name: "freq_hz".into(),
                unit: "Hz".into(),
                values: (0..6).map(|i| 30.0 + 5.0 * i as f64).collect(),
            },
            Axis {
                name: "m_a_kg".into(),
                unit: "kg".into(),
                values: vec![500.0, 1500.0],
            },
        ],
        builder: StandardBuilder {
            base,
            params: vec![AxisParam::FreqHz, AxisParam::AddedMassKg],
        },
        tol: Tolerances::default(),
        opts: ClassifyOptions::default(),
    };
    let cells: Vec<usize> = (0..spec.num_cells()).collect();
    // The fastest of 8 runs, and the periods they simulate: robust to a shared machine.
    let mut best = f64::INFINITY;
    let mut periods = 0;
    for _ in 0..8 {
        let start = std::time::Instant::now();
        let out = spec.run(&cells, ());
        best = best.min(start.elapsed().as_secs_f64());
        periods = out.iter().map(|r| r.outcome.row().periods_run).sum::<u64>();
    }
    eprintln!(
        "map/frame1/6x2: fastest of 8 runs {:.1} ms, {periods} periods in all cells",
        best * 1e3
    );
    let mut g = c.benchmark_group("map");
    g.sample_size(10);
    g.bench_function("frame1/6x2", |b| b.iter(|| black_box(spec.run(&cells, ()))));
    g.finish();
}

/// The first map's costly cells, each classified from rest (frame 1 on the map's soil axis):
/// at 62 Hz without load on the second-softest soil, chaotic up to the horizon (the
/// transient-chaos test's cell; its stages, orbit search, the early exponent and the watch to
/// the horizon, are what the map's chaotic cells cost); at 62 Hz and 400 kg on Table 1's soil,
/// chaotic and then a double jump seen by the watch; at 53.5 Hz, 200 kg on 8.75e7 N/m, a
/// period-206 orbit the run converges to during the Lyapunov window.
fn chaotic_cell(c: &mut Criterion) {
    let builder = StandardBuilder {
        base: frame1(0.0),
        params: vec![
            AxisParam::FreqHz,
            AxisParam::AddedMassKg,
            AxisParam::SoilStiffness,
        ],
    };
    let table1_k_e = frame1(0.0).soil.stiffness_n_per_m;
    let cells = [
        ("frame1_62hz_0kg_5.625e7/chaotic", [62.0, 0.0, 5.625e7]),
        (
            "frame1_62hz_400kg/transient_chaos",
            [62.0, 400.0, table1_k_e],
        ),
        (
            "frame1_53.5hz_200kg_8.75e7/long_period",
            [53.5, 200.0, 8.75e7],
        ),
    ];
    let opts = ClassifyOptions::default();
    let mut g = c.benchmark_group("classify");
    g.sample_size(10);
    for (name, cell) in cells {
        let p = builder.params(&cell).expect("the cell's parameters");
        g.bench_function(name, |b| {
            b.iter(|| black_box(classify(&p, Tolerances::default(), &opts).expect("classifies")))
        });
    }
    g.finish();
}

/// What the compaction values add to a map cell: the cells of a small frame-1 map (30 to 60 Hz
/// by 3, 0 to 2000 kg by 500), each classified with and without its values (the map's
/// [`SteadyOptions::map`]) in interleaved rounds, the fastest of 5 each, serially, so that the
/// ratio is robust to a shared machine. Printed: the added share over the periodic cells (those
/// the classifier settles in under 500 periods; the chaotic ones run to the horizon and their
/// values, 16 periods, are noise beside it), its median over those cells, and the share over
/// all cells. `-- values/none` runs only the set-ups; a filter that does not start with
/// `values` skips the ratio (it runs outside criterion's filter).
fn values_cost(c: &mut Criterion) {
    let filters: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with('-'))
        .collect();
    if !filters.is_empty() && !filters.iter().any(|f| f.starts_with("values")) {
        return;
    }
    let builder = StandardBuilder {
        base: frame1(0.0),
        params: vec![AxisParam::FreqHz, AxisParam::AddedMassKg],
    };
    let cells: Vec<_> = (0..=10)
        .flat_map(|i| (0..=4).map(move |j| [30.0 + 3.0 * i as f64, 500.0 * j as f64]))
        .map(|cell| builder.params(&cell).expect("the cell's parameters"))
        .collect();
    let (tol, opts) = (Tolerances::default(), ClassifyOptions::default());
    let (steady, ccc) = (SteadyOptions::map(), CccOptions::default());
    let mut periodic = (0.0, 0.0);
    let mut all = (0.0, 0.0);
    let mut shares = Vec::new();
    for p in &cells {
        let (mut off, mut on) = (f64::INFINITY, f64::INFINITY);
        let mut periods = 0;
        for _ in 0..5 {
            let start = std::time::Instant::now();
            let c = black_box(classify(p, tol, &opts));
            off = off.min(start.elapsed().as_secs_f64());
            periods = c.map_or(u64::MAX, |c| c.periods_run);
            let start = std::time::Instant::now();
            let _ = black_box(classify_with_values(p, tol, &opts, &steady, &ccc));
            on = on.min(start.elapsed().as_secs_f64());
        }
        all = (all.0 + off, all.1 + on);
        if periods < 500 {
            periodic = (periodic.0 + off, periodic.1 + on);
            shares.push(on / off - 1.0);
        }
    }
    shares.sort_by(f64::total_cmp);
    eprintln!(
        "values/frame1/11x5: {} cells, {} periodic: the values add {:.1} % to the periodic cells \
         ({:.1} ms without, {:.1} ms with; median {:.1} %), {:.1} % to all ({:.1} ms without)",
        cells.len(),
        shares.len(),
        100.0 * (periodic.1 / periodic.0 - 1.0),
        periodic.0 * 1e3,
        periodic.1 * 1e3,
        100.0 * shares.get(shares.len() / 2).copied().unwrap_or(f64::NAN),
        100.0 * (all.1 / all.0 - 1.0),
        all.0 * 1e3
    );
    let mut g = c.benchmark_group("values");
    g.sample_size(10);
    let p = &cells[cells.len() / 2];
    g.bench_function("frame1_45hz_1000kg/with", |b| {
        b.iter(|| black_box(classify_with_values(p, tol, &opts, &steady, &ccc)))
    });
    g.bench_function("frame1_45hz_1000kg/without", |b| {
        b.iter(|| black_box(classify(p, tol, &opts)))
    });
    g.finish();
}

criterion_group!(
    benches,
    run,
    kernels,
    period,
    small_map,
    chaotic_cell,
    values_cost
);
criterion_main!(benches);
