//! What the rocking plate does on a bundled frame: per edge, its blows (touchdown to lift-off,
//! peak force) in the last periods of a long run, whether they alternate, how long the plate
//! is flat on the soil, on one edge or in the air, and how far each edge moves; beside it the
//! vertical model's touchdowns and peaks on the same scenario.
//!
//! `cargo run --release -p compactor-tools --bin rocking -- SCENARIO [OVERRIDE...] [--reversed]
//! [--x-e M] [--h-e M] [--periods N] [--show K]`
//!
//! The geometry is MODEL.md's default (assumed, not the paper's) unless `--x-e`, `--h-e` or
//! `--reversed` change it. The run starts from rest and drops all but the last `--show` periods
//! (default 16 of 400).

use compactor_core::model::rocking::{
    Edge, EdgeEvent, RockingGeometry, RockingModel, RockingRun, RockingState, RotationSense,
    STATE_LEN,
};
use compactor_core::model::{EventKind, Phase};
use compactor_core::ode::Tolerances;
use compactor_core::simulate::{EventLog, Observer, Simulation, StepView};
use compactor_core::Scenario;

/// One contact of one edge.
#[derive(Debug, Clone, Copy)]
struct Blow {
    edge: Edge,
    down_s: f64,
    up_s: Option<f64>,
    peak_n: f64,
}

/// Blows, contact times and edge motions from `from_s` on.
struct Watch {
    from_s: f64,
    blows: Vec<Blow>,
    /// Time with both edges in contact, one, none, s.
    flat_s: f64,
    one_s: f64,
    air_s: f64,
    /// Per edge: extremes of displacement in the present period, the sum of their spans over
    /// the periods seen, and extremes of velocity and acceleration.
    z: [(f64, f64); 2],
    z_span_sum: [f64; 2],
    periods_seen: u64,
    v: [(f64, f64); 2],
    a: [(f64, f64); 2],
    pitch: (f64, f64),
    /// Events from `from_s` on, per edge and kind (slot order).
    counts: [[u64; 4]; 2],
}

fn widen(r: &mut (f64, f64), x: f64) {
    *r = (r.0.min(x), r.1.max(x));
}

impl Observer<RockingModel, STATE_LEN> for Watch {
    fn on_period(&mut self, _index: u64, state: &RockingState) {
        if state.t_s <= self.from_s {
            return;
        }
        for e in Edge::BOTH {
            let i = e.index();
            widen(&mut self.z[i], state.edge(e).z_m);
            self.z_span_sum[i] += self.z[i].1 - self.z[i].0;
            self.z[i] = (state.edge(e).z_m, state.edge(e).z_m);
        }
        self.periods_seen += 1;
    }

    fn on_step(&mut self, s: &StepView<'_, RockingModel, STATE_LEN>) {
        if s.t_end_s <= self.from_s {
            return;
        }
        let dt = s.t_end_s - s.t_start_s.max(self.from_s);
        match s.phase.iter().filter(|p| p.in_contact()).count() {
            2 => self.flat_s += dt,
            1 => self.one_s += dt,
            _ => self.air_s += dt,
        }
        for k in 0..=4 {
            let t = s.t_start_s + (s.t_end_s - s.t_start_s) * k as f64 / 4.0;
            if t < self.from_s {
                continue;
            }
            let st = s.state_at(t);
            widen(&mut self.pitch, st.pitch1_rad);
            for e in Edge::BOTH {
                let es = st.edge(e);
                widen(&mut self.z[e.index()], es.z_m);
                widen(&mut self.v[e.index()], es.v_m_s);
                widen(&mut self.a[e.index()], es.a_m_s2);
            }
        }
    }

    fn on_event(&mut self, ev: &EdgeEvent, _: &RockingState, _: &RockingState) {
        if ev.t_s >= self.from_s {
            self.counts[ev.edge.index()][ev.kind as usize] += 1;
        }
        let open = self
            .blows
            .iter_mut()
            .rev()
            .find(|b| b.edge == ev.edge && b.up_s.is_none());
        match ev.kind {
            EventKind::Touchdown if ev.t_s >= self.from_s => self.blows.push(Blow {
                edge: ev.edge,
                down_s: ev.t_s,
                up_s: None,
                peak_n: ev.force_after_n,
            }),
            EventKind::ForcePeak => {
                if let Some(b) = open {
                    b.peak_n = b.peak_n.max(ev.force_before_n);
                }
            }
            EventKind::LiftOff => {
                if let Some(b) = open {
                    b.up_s = Some(ev.t_s);
                }
            }
            _ => {}
        }
    }
}

fn main() {
    let mut args = std::env::args().skip(1);
    let name = args.next().expect("SCENARIO");
    let (mut overrides, mut geo) = (Vec::new(), RockingGeometry::default());
    let (mut periods, mut show) = (400u64, 16u64);
    while let Some(a) = args.next() {
        let mut value = || {
            args.next()
                .expect("a value")
                .parse::<f64>()
                .expect("a number")
        };
        match a.as_str() {
            "--reversed" => geo.sense = RotationSense::Reversed,
            "--x-e" => geo.exciter_ahead_m = value(),
            "--h-e" => geo.exciter_above_m = value(),
            "--periods" => periods = value() as u64,
            "--show" => show = value() as u64,
            _ => overrides.push(a),
        }
    }
    let p = Scenario::bundled_with_overrides(&name, &overrides)
        .expect("scenario")
        .params;
    let period = p.exciter.period_s();
    let from_s = (periods - show) as f64 * period;
    println!(
        "{name} {overrides:?}: f {} Hz, m_a {} kg; geometry {geo:?} ({})",
        p.exciter.freq_hz,
        p.load.added_mass_kg,
        RockingGeometry::ASSUMED
    );

    let mut run = RockingRun::rocking(&p, &geo, Tolerances::default()).expect("valid");
    let mut w = Watch {
        from_s,
        blows: Vec::new(),
        flat_s: 0.0,
        one_s: 0.0,
        air_s: 0.0,
        z: [(f64::INFINITY, f64::NEG_INFINITY); 2],
        z_span_sum: [0.0; 2],
        periods_seen: 0,
        v: [(f64::INFINITY, f64::NEG_INFINITY); 2],
        a: [(f64::INFINITY, f64::NEG_INFINITY); 2],
        pitch: (f64::INFINITY, f64::NEG_INFINITY),
        counts: [[0; 4]; 2],
    };
    run.run_periods(periods, &mut w).expect("run");
    let st = run.counts();
    println!(
        "rocking: {:.1} steps per period, {} blows in the last {show} periods",
        st.steps as f64 / periods as f64,
        w.blows.len()
    );
    for b in &w.blows {
        let k = ((b.down_s / period) + 1e-9).floor();
        println!(
            "  period {:>4} +{:.3} T  {:5}  contact {:>6}  peak {:>7.1} kN",
            k as u64,
            b.down_s / period - k,
            b.edge,
            b.up_s
                .map(|u| format!("{:.3} T", (u - b.down_s) / period))
                .unwrap_or_else(|| "open".into()),
            b.peak_n / 1e3
        );
    }
    for e in Edge::BOTH {
        let c = w.counts[e.index()].map(|n| n as f64 / show as f64);
        println!(
            "{:5}: events per period: {:.2} peaks, {:.2} valleys, {:.2} lift-offs, {:.2} touchdowns",
            e,
            c[0],
            c[1],
            c[2],
            c[3]
        );
    }
    for e in Edge::BOTH {
        let i = e.index();
        let mine: Vec<f64> = w
            .blows
            .iter()
            .filter(|b| b.edge == e)
            .map(|b| b.peak_n / 1e3)
            .collect();
        let alternating = mine.len() >= 4
            && mine
                .windows(3)
                .all(|x| (x[1] - x[0]) * (x[2] - x[1]) < 0.0 && (x[1] - x[0]).abs() > 1.0);
        println!(
            "{:5}: {:.2} blows per period, peaks {:.1}..{:.1} kN{}; displacement {:.2} mm \
             peak-to-peak within a period (mean), velocity {:.3} m/s, acceleration {:.0} m/s² \
             peak-to-peak",
            e,
            mine.len() as f64 / show as f64,
            mine.iter().copied().fold(f64::INFINITY, f64::min),
            mine.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            if alternating {
                ", alternating low and high"
            } else {
                ""
            },
            1e3 * w.z_span_sum[i] / w.periods_seen as f64,
            w.v[i].1 - w.v[i].0,
            w.a[i].1 - w.a[i].0
        );
    }
    // The blows' pattern repeats after p periods: the smallest such p up to half the periods shown.
    let signature = |k: u64| -> Vec<(Edge, i64, i64)> {
        w.blows
            .iter()
            .filter(|b| ((b.down_s / period) + 1e-9).floor() as u64 == k)
            .map(|b| {
                let frac = b.down_s / period - k as f64;
                (
                    b.edge,
                    (frac * 1e3).round() as i64,
                    (b.peak_n / 100.0).round() as i64,
                )
            })
            .collect()
    };
    let first = periods - show;
    let repeat =
        (1..=show / 2).find(|&p| (first..periods - p).all(|k| signature(k) == signature(k + p)));
    match repeat {
        Some(p) => println!("the blows repeat every {p} period(s)"),
        None => println!("the blows do not repeat within {} periods", show / 2),
    }
    let total = w.flat_s + w.one_s + w.air_s;
    println!(
        "time: both edges in contact {:.1} %, one edge {:.1} %, none {:.1} %; plate pitch \
         {:.2}..{:.2} mrad",
        100.0 * w.flat_s / total,
        100.0 * w.one_s / total,
        100.0 * w.air_s / total,
        1e3 * w.pitch.0,
        1e3 * w.pitch.1
    );

    let mut sim = Simulation::new(&p, Tolerances::default()).expect("valid");
    let mut log = EventLog::default();
    sim.run_periods(periods, &mut log).expect("run");
    let late: Vec<_> = log.events.iter().filter(|e| e.t_s >= from_s).collect();
    let touchdowns = late
        .iter()
        .filter(|e| e.kind == EventKind::Touchdown)
        .count();
    let peaks: Vec<f64> = late
        .iter()
        .filter(|e| e.kind == EventKind::ForcePeak && e.from == Phase::Loading)
        .map(|e| e.force_before_n / 1e3)
        .collect();
    println!(
        "vertical: {:.2} touchdowns per period, force peaks {:.1}..{:.1} kN",
        touchdowns as f64 / show as f64,
        peaks.iter().copied().fold(f64::INFINITY, f64::min),
        peaks.iter().copied().fold(f64::NEG_INFINITY, f64::max)
    );
}
