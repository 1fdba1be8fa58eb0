//! Transient chaos in a frame-1 map: runs the cells of `map.csv` with the given modes from rest
//! to `N` periods and reports, per cell, whether the stroboscopic samples settle onto a period
//! (up to 256) and from which period they follow it (within 0.05 and 0.5 of each component's
//! scale, the scale being the samples' spread over the run), with the steps per period.
//!
//! `cargo run --release -p compactor-tools --bin transient -- MAP.csv [N] [modes,...]`
//! (default N 12000, modes `chaotic,quasi_periodic,unresolved`); the environment's `THREADS`
//! (default 2) sets the worker threads.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use compactor_core::map::{AxisParam, CellBuilder, StandardBuilder};
use compactor_core::ode::Tolerances;
use compactor_core::simulate::{Simulation, Stroboscope, SECTION_LEN};
use compactor_core::Scenario;

type Sample = [f64; SECTION_LEN];

/// The smallest period `p <= 256` with which the last `max(3p, 60)` samples repeat to `tol` of
/// `scale`.
fn settled(s: &[Sample], scale: &Sample, tol: f64) -> Option<usize> {
    let n = s.len();
    (1..=256).find(|&p| {
        let w = (3 * p).max(60);
        w + p <= n
            && (n - w..n)
                .all(|k| (0..SECTION_LEN).all(|i| (s[k][i] - s[k - p][i]).abs() <= tol * scale[i]))
    })
}

/// The first sample from which every later one lies within `tol` of the orbit (the last `p`
/// samples) in its residue class.
fn follows_from(s: &[Sample], p: usize, scale: &Sample, tol: f64) -> usize {
    let n = s.len();
    let orbit = &s[n - p..];
    let off = |k: usize| {
        let o = &orbit[(k + p - (n - p) % p) % p];
        (0..SECTION_LEN).any(|i| (s[k][i] - o[i]).abs() > tol * scale[i])
    };
    (0..n).rev().find(|&k| off(k)).map_or(0, |k| k + 1)
}

fn main() {
    let mut args = std::env::args().skip(1);
    let path = args.next().expect("MAP.csv");
    let n_max: u64 = args.next().map_or(12000, |a| a.parse().expect("N"));
    let modes: Vec<String> = args
        .next()
        .unwrap_or_else(|| "chaotic,quasi_periodic,unresolved".into())
        .split(',')
        .map(String::from)
        .collect();
    let threads: usize = std::env::var("THREADS").map_or(2, |t| t.parse().expect("THREADS"));
    let text = std::fs::read_to_string(&path).expect("map.csv");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).expect(name);
    let (cf, cm, ck, cmode) = (
        col("freq_hz"),
        col("m_a_kg"),
        col("k_e_n_per_m"),
        col("mode"),
    );
    let cells: Vec<(f64, f64, f64, String)> = lines
        .map(|l| l.split(',').collect::<Vec<_>>())
        .filter(|r| modes.iter().any(|m| m == r[cmode]))
        .map(|r| {
            (
                r[cf].parse().unwrap(),
                r[cm].parse().unwrap(),
                r[ck].parse().unwrap(),
                r[cmode].to_string(),
            )
        })
        .collect();
    let builder = StandardBuilder {
        base: Scenario::bundled("frame1").expect("bundled").params,
        params: vec![
            AxisParam::FreqHz,
            AxisParam::AddedMassKg,
            AxisParam::SoilStiffness,
        ],
    };
    eprintln!("{} cells to {n_max} periods", cells.len());
    let next = AtomicUsize::new(0);
    let out = Mutex::new(Vec::new());
    std::thread::scope(|sc| {
        for _ in 0..threads {
            sc.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some((f, m, k, mode)) = cells.get(i) else {
                    break;
                };
                let p = builder.params(&[*f, *m, *k]).expect("params");
                let mut sim = Simulation::new(&p, Tolerances::default()).expect("sim");
                let mut strobe = Stroboscope::default();
                let mut found = None;
                while sim.counts().periods < n_max {
                    if sim.run_periods(200, &mut strobe).is_err() {
                        break;
                    }
                    let s: Vec<Sample> = strobe.samples.iter().map(|x| x.1).collect();
                    let mut scale = [0.0; SECTION_LEN];
                    for i in 0..SECTION_LEN {
                        let (lo, hi) = s.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, x| {
                            (a.0.min(x[i]), a.1.max(x[i]))
                        });
                        scale[i] = (hi - lo).max(1e-9);
                    }
                    if let Some(q) = settled(&s, &scale, 1e-6) {
                        found = Some((
                            q,
                            follows_from(&s, q, &scale, 0.05),
                            follows_from(&s, q, &scale, 0.5),
                        ));
                        break;
                    }
                }
                let c = sim.counts();
                let line = format!(
                    "{f} {m} {k:e} {mode} {} periods {} steps/period {}",
                    c.periods,
                    c.steps / c.periods.max(1),
                    match found {
                        Some((q, a, b)) =>
                            format!("SETTLED p={q} within0.05_from={a} within0.5_from={b}"),
                        None => "none".into(),
                    }
                );
                eprintln!("{line}");
                out.lock().unwrap().push(line);
            });
        }
    });
    let mut out = out.into_inner().unwrap();
    out.sort();
    for l in out {
        println!("{l}");
    }
}
