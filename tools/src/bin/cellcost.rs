//! The first map's cost cell by cell: classifies every cell of frame 1 over 20-70 Hz by `f`,
//! 0-3000 kg by `m`, `n_k` soil stiffnesses 2.5e7-1.5e8 (the CLI's first map at the defaults
//! 0.5, 100, 5), timing each on its thread's CPU clock (`/proc/thread-self/schedstat`, so other
//! processes on the machine do not count), and prints one CSV row per cell (index, mode, stop,
//! period, periods_run, steps, cpu_ms) and the totals per mode on stderr.
//!
//! `cargo run --release -p compactor-tools --bin cellcost -- [f] [m] [n_k] > cost.csv`
//! (`THREADS`, default 2, sets the worker threads; `STRIDE=s` classifies every `s`-th cell
//! only, for a quick sample of the map; `OPTS=key=value,...` sets the classifier's whole-number
//! settings, e.g. `OPTS=early_chaos_periods=300,search_after_periods=20`, to weigh a default).

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use compactor_core::map::{Axis, AxisParam, MapSpec, StandardBuilder};
use compactor_core::modes::ClassifyOptions;
use compactor_core::ode::Tolerances;
use compactor_core::Scenario;

fn range(a: f64, b: f64, step: f64) -> Vec<f64> {
    let n = ((b - a) / step).round() as usize;
    (0..=n).map(|i| a + step * i as f64).collect()
}

/// This thread's CPU time, ns.
fn thread_cpu_ns() -> u64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse().ok())
        .unwrap_or(0)
}

/// The default settings with the whole-number ones `OPTS` names changed.
fn options() -> ClassifyOptions {
    let mut o = ClassifyOptions::default();
    let Ok(text) = std::env::var("OPTS") else {
        return o;
    };
    for kv in text.split(',').filter(|s| !s.is_empty()) {
        let (k, v) = kv.split_once('=').expect("OPTS: key=value");
        let v: u64 = v.parse().expect("OPTS: a whole number");
        let field = match k {
            "transient_periods" => &mut o.transient_periods,
            "search_after_periods" => &mut o.search_after_periods,
            "chunk_periods" => &mut o.chunk_periods,
            "max_periods" => &mut o.max_periods,
            "lyapunov_periods" => &mut o.lyapunov_periods,
            "early_chaos_periods" => &mut o.early_chaos_periods,
            "chaos_horizon_periods" => &mut o.chaos_horizon_periods,
            "probe_periods" => &mut o.probe_periods,
            "max_shooting_periods" => &mut o.max_shooting_periods,
            _ => panic!("OPTS: {k} is not one of the whole-number settings"),
        };
        *field = v;
    }
    eprintln!("{o:?}");
    o
}

fn main() {
    let mut args = std::env::args()
        .skip(1)
        .map(|a| a.parse::<f64>().expect("number"));
    let fs = args.next().unwrap_or(0.5);
    let ls = args.next().unwrap_or(100.0);
    let nk = args.next().unwrap_or(5.0) as usize;
    let threads: usize = std::env::var("THREADS").map_or(2, |t| t.parse().expect("THREADS"));
    let ks: Vec<f64> = (0..nk)
        .map(|i| 2.5e7 + (1.5e8 - 2.5e7) * i as f64 / (nk.max(2) - 1) as f64)
        .collect();
    let spec = MapSpec {
        axes: vec![
            Axis {
                name: "freq_hz".into(),
                unit: "Hz".into(),
                values: range(20.0, 70.0, fs),
            },
            Axis {
                name: "m_a_kg".into(),
                unit: "kg".into(),
                values: range(0.0, 3000.0, ls),
            },
            Axis {
                name: "k_e".into(),
                unit: "N/m".into(),
                values: ks,
            },
        ],
        builder: StandardBuilder {
            base: Scenario::bundled("frame1").expect("bundled").params,
            params: vec![
                AxisParam::FreqHz,
                AxisParam::AddedMassKg,
                AxisParam::SoilStiffness,
            ],
        },
        tol: Tolerances::default(),
        opts: options(),
    };
    let stride: usize = std::env::var("STRIDE").map_or(1, |s| s.parse().expect("STRIDE"));
    let cells: Vec<usize> = (0..spec.num_cells()).step_by(stride.max(1)).collect();
    let n = cells.len();
    let next = AtomicUsize::new(0);
    let rows = Mutex::new(Vec::with_capacity(n));
    std::thread::scope(|sc| {
        for _ in 0..threads {
            sc.spawn(|| {
                while let Some(&i) = cells.get(next.fetch_add(1, Ordering::Relaxed)) {
                    let t0 = thread_cpu_ns();
                    let r = spec.run_cell(i);
                    let ns = thread_cpu_ns() - t0;
                    rows.lock()
                        .expect("lock")
                        .push((i, r.outcome.into_row(), ns));
                }
            });
        }
    });
    let mut rows = rows.into_inner().expect("lock");
    rows.sort_by_key(|r| r.0);
    println!("cell,mode,stop,period,periods_run,steps,cpu_ms,note");
    let mut per_mode = BTreeMap::<&str, (usize, u64, u64, u64)>::new();
    for (i, c, ns) in &rows {
        println!(
            "{i},{},{},{},{},{},{:.3},\"{}\"",
            c.mode.name(),
            c.stop.name(),
            c.period.map(|p| p.to_string()).unwrap_or_default(),
            c.periods_run,
            c.steps,
            *ns as f64 * 1e-6,
            c.note.as_deref().unwrap_or("").replace('"', "\"\"")
        );
        let e = per_mode.entry(c.mode.name()).or_default();
        *e = (e.0 + 1, e.1 + c.periods_run, e.2 + c.steps, e.3 + ns);
    }
    let total: u64 = per_mode.values().map(|v| v.3).sum();
    eprintln!("{n} cells, {:.2} CPU-s", total as f64 * 1e-9);
    for (m, (k, p, s, ns)) in &per_mode {
        eprintln!(
            "{m:<26} {k:>6} cells {:>7.0} periods/cell {:>8.0} steps/cell {:>7.2} ms/cell {:>5.1}% of CPU",
            *p as f64 / *k as f64,
            *s as f64 / *k as f64,
            *ns as f64 * 1e-6 / *k as f64,
            100.0 * *ns as f64 / total as f64
        );
    }
}
