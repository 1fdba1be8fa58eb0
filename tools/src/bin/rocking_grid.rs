//! The paper's question on a grid: does the rocking plate strike the soil twice per period, one
//! end after the other, with alternating low and high blows, where the vertical model shows
//! periodic loss of contact? For each sense of rotation, lever arm and frequency it runs a
//! scenario (default frame 3) from rest and counts, over the last periods,
//! each edge's blows per period, the lag between the two edges' touchdowns and the ratio of
//! the lower to the higher peak force of the two blows; beside it the vertical model's
//! touchdowns per period.
//!
//! `cargo run --release -p compactor-tools --bin rocking_grid -- [SCENARIO] [--axis x_e|h_e]
//! [--values V,V,...] [--freqs F,F,...] [--periods N] [--last K]`
//!
//! The geometry is MODEL.md's default (assumed, not the paper's) but for the axis varied.

use compactor_core::model::rocking::{
    Edge, EdgeEvent, RockingGeometry, RockingModel, RockingRun, RockingState, RotationSense,
    STATE_LEN,
};
use compactor_core::model::{EventKind, Phase};
use compactor_core::ode::Tolerances;
use compactor_core::simulate::{EventLog, Observer, Simulation};
use compactor_core::Scenario;

/// The blows of the last periods, per edge: touchdown time, peak force, and whether the other
/// edge was in the air at the touchdown (a separate strike of the plate).
struct Blows {
    from_s: f64,
    /// `(touchdown time s, edge, peak force N, other edge in the air)` per blow.
    blows: Vec<(f64, Edge, f64, bool)>,
    /// Per edge, the blow still open (its index in `blows`).
    open: [Option<usize>; 2],
}

impl Observer<RockingModel, STATE_LEN> for Blows {
    fn on_event(&mut self, e: &EdgeEvent, before: &RockingState, _after: &RockingState) {
        let i = e.edge.index();
        if e.t_s < self.from_s {
            return;
        }
        match e.kind {
            EventKind::Touchdown => {
                let apart = before.edge(e.edge.other()).phase == Phase::Flight;
                self.blows.push((e.t_s, e.edge, e.force_after_n, apart));
                self.open[i] = Some(self.blows.len() - 1);
            }
            EventKind::ForcePeak => {
                if let Some(j) = self.open[i] {
                    self.blows[j].2 = self.blows[j].2.max(e.force_before_n);
                }
            }
            EventKind::LiftOff => self.open[i] = None,
            EventKind::ForceValley => {}
        }
    }
}

/// One cell: blows per period and edge, the mean lag from the first edge's touchdown to the
/// other's (in periods), the mean low/high ratio of their peaks, which edge strikes first, and
/// the share of blows that are separate strikes (the other edge in the air).
fn cell(w: &Blows, period_s: f64, periods: u64) -> String {
    let per_edge = |e: Edge| w.blows.iter().filter(|b| b.1 == e).count() as f64 / periods as f64;
    let (mut lags, mut ratios, mut front_first) = (Vec::new(), Vec::new(), 0);
    for pair in w.blows.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        if a.1 != b.1 && b.0 - a.0 < 0.5 * period_s {
            lags.push((b.0 - a.0) / period_s);
            ratios.push(a.2.min(b.2) / a.2.max(b.2));
            front_first += usize::from(a.1 == Edge::Front);
        }
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
    let apart = w.blows.iter().filter(|b| b.3).count() as f64 / w.blows.len().max(1) as f64;
    let first = if lags.is_empty() {
        "-"
    } else if 2 * front_first >= lags.len() {
        "F"
    } else {
        "R"
    };
    format!(
        "{:.1}/{:.1} {:.3}T {:.2} {first} {:.0}%",
        per_edge(Edge::Front),
        per_edge(Edge::Rear),
        mean(&lags),
        mean(&ratios),
        100.0 * apart
    )
}

fn list(text: &str) -> Vec<f64> {
    text.split(',')
        .map(|v| v.parse().expect("a number"))
        .collect()
}

fn main() {
    let mut args = std::env::args().skip(1).peekable();
    let name = match args.peek() {
        Some(a) if !a.starts_with("--") => args.next().expect("peeked"),
        _ => "frame3".to_string(),
    };
    let mut axis = "x_e".to_string();
    let mut values = list("-0.05,-0.02,0,0.01,0.02,0.05,0.1");
    let mut freqs = list("30,33,35,37,40");
    let (mut periods, mut last) = (300u64, 20u64);
    while let Some(a) = args.next() {
        let v = args.next().expect("a value");
        match a.as_str() {
            "--axis" => axis = v,
            "--values" => values = list(&v),
            "--freqs" => freqs = list(&v),
            "--periods" => periods = v.parse().expect("N"),
            "--last" => last = v.parse().expect("K"),
            _ => panic!("unknown option {a}"),
        }
    }
    println!(
        "{name}, the last {last} of {periods} periods. Cell: front/rear blows per period, mean \
         lag from the first edge's touchdown to the other's (periods), mean low/high ratio of \
         their peak forces, the edge first (F/R), the share of blows struck while the other \
         edge was in the air. Geometry: MODEL.md's default but {axis} ({})",
        RockingGeometry::ASSUMED
    );
    for sense in [RotationSense::Normal, RotationSense::Reversed] {
        println!("\nsense {sense:?}; rows {axis} [m], columns f [Hz]");
        let head: Vec<String> = freqs.iter().map(|f| format!("{f:>26}")).collect();
        println!("{:>7} {}", axis, head.join(""));
        for &x in &values {
            let mut cells = Vec::new();
            for &f in &freqs {
                let p = Scenario::bundled_with_overrides(&name, &[format!("f={f}")])
                    .expect("scenario")
                    .params;
                let mut g = RockingGeometry {
                    sense,
                    ..RockingGeometry::default()
                };
                match axis.as_str() {
                    "x_e" => g.exciter_ahead_m = x,
                    "h_e" => g.exciter_above_m = x,
                    other => panic!("--axis {other}: expected x_e or h_e"),
                }
                let period = p.exciter.period_s();
                let mut w = Blows {
                    from_s: (periods - last) as f64 * period,
                    blows: Vec::new(),
                    open: [None; 2],
                };
                let text = match RockingRun::rocking(&p, &g, Tolerances::default())
                    .and_then(|mut run| run.run_periods(periods, &mut w))
                {
                    Err(e) => format!("failed: {e}"),
                    Ok(()) => cell(&w, period, last),
                };
                cells.push(text);
            }
            let row: Vec<String> = cells.iter().map(|c| format!("{c:>26}")).collect();
            println!("{x:>7} {}", row.join(""));
        }
    }
    let mut row = Vec::new();
    for &f in &freqs {
        let p = Scenario::bundled_with_overrides(&name, &[format!("f={f}")])
            .expect("scenario")
            .params;
        let mut sim = Simulation::new(&p, Tolerances::default()).expect("valid");
        let mut log = EventLog::default();
        sim.run_periods(periods, &mut log).expect("run");
        let from = (periods - last) as f64 * p.exciter.period_s();
        let n = log
            .events
            .iter()
            .filter(|e| e.t_s >= from && e.kind == EventKind::Touchdown)
            .count();
        row.push(format!("{:>26.2}", n as f64 / last as f64));
    }
    println!(
        "\nvertical model, touchdowns per period\n{:>7} {}",
        "",
        row.join("")
    );
}
