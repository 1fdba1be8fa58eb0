//! What a steady-state exciter period costs on each model: right-hand-side evaluations, steps,
//! rejected steps, events and event-function evaluations (with the chord-slack tests that spare
//! them) per period, counted by a wrapper around the model that the integrator drives directly.
//! The counts say where a rocking period's time goes against a vertical one's (issue 26's
//! speed limit); `benches/rocking.rs` gives the times.
//!
//! `cargo run --release -p compactor-tools --bin rocking_cost -- [SCENARIO] [OVERRIDE...]`
//! (default `frame1`; 100 transient periods, then `PERIODS` counted, default 200). `ONLY=vertical`
//! (or `rocking`, `centred`) runs one model (for `perf record`); `TRACE=1` prints the steps of
//! the last three periods.

use std::cell::Cell;

use compactor_core::model::rocking::{RockingGeometry, RockingModel};
use compactor_core::model::{HybridModel, PlateModel};
use compactor_core::ode::{
    Dopri5, EventAction, Forcing, SpeedHooks, StepResult, System, Tolerances,
};
use compactor_core::Scenario;

/// Calls of each of the model's functions the integrator makes.
#[derive(Debug, Default, Clone)]
struct Calls {
    rhs: Cell<u64>,
    rhs_forced: Cell<u64>,
    forcing: Cell<u64>,
    forcings_after: Cell<u64>,
    events: Cell<u64>,
    event: Cell<u64>,
    events_with_rate: Cell<u64>,
    chord_slack: Cell<u64>,
    resets: Cell<u64>,
}

fn bump(c: &Cell<u64>) {
    c.set(c.get() + 1);
}

/// A model whose every call is counted.
struct Counted<'a, S> {
    inner: S,
    calls: &'a Calls,
}

impl<const N: usize, S: System<N>> System<N> for Counted<'_, S> {
    fn rhs(&self, t: f64, y: &[f64; N], d: &mut [f64; N]) {
        bump(&self.calls.rhs);
        self.inner.rhs(t, y, d)
    }

    fn num_events(&self) -> usize {
        self.inner.num_events()
    }

    fn active_events(&self) -> u32 {
        self.inner.active_events()
    }

    fn events(&self, t: f64, y: &[f64; N], g: &mut [f64]) {
        bump(&self.calls.events);
        self.inner.events(t, y, g)
    }

    fn on_event(&mut self, e: usize, t: f64, y: &mut [f64; N]) -> EventAction {
        bump(&self.calls.resets);
        self.inner.on_event(e, t, y)
    }

    fn scale(&self) -> [f64; N] {
        self.inner.scale()
    }
}

impl<const N: usize, S: SpeedHooks<N>> SpeedHooks<N> for Counted<'_, S> {
    fn forcing(&self, t: f64) -> Forcing {
        bump(&self.calls.forcing);
        self.inner.forcing(t)
    }

    fn forcings_after<const K: usize>(&self, t: f64, o: &[f64; K], out: &mut [Forcing; K]) {
        bump(&self.calls.forcings_after);
        self.inner.forcings_after(t, o, out)
    }

    fn rhs_forced(&self, t: f64, u: Forcing, y: &[f64; N], d: &mut [f64; N]) {
        bump(&self.calls.rhs_forced);
        self.inner.rhs_forced(t, u, y, d)
    }

    fn event(&self, i: usize, t: f64, y: &[f64; N]) -> f64 {
        bump(&self.calls.event);
        self.inner.event(i, t, y)
    }

    fn events_with_rate(&self, t: f64, y: &[f64; N], d: &[f64; N], g: &mut [f64]) {
        bump(&self.calls.events_with_rate);
        self.inner.events_with_rate(t, y, d, g)
    }

    fn event_chord_slack(&self, i: usize, dev: &[f64; N], h: f64) -> Option<f64> {
        bump(&self.calls.chord_slack);
        self.inner.event_chord_slack(i, dev, h)
    }
}

/// Runs `model` from `y0` for the transient, then counts `periods` periods.
fn count<M: HybridModel<N>, const N: usize>(name: &str, model: M, y0: [f64; N], periods: u64) {
    let calls = Calls::default();
    let period = model.period_s();
    let tol = Tolerances {
        h_max_s: period / 8.0,
        ..Tolerances::default()
    };
    let mut sys = Counted {
        inner: model,
        calls: &calls,
    };
    let mut solver = Dopri5::new(tol).expect("tolerances");
    solver.reset(&sys, 0.0, y0).expect("start");
    let trace = std::env::var("TRACE").is_ok();
    let run = |from: u64, to: u64, sys: &mut Counted<M>, solver: &mut Dopri5<N>| {
        for k in from..to {
            let stop = (k + 1) as f64 * period;
            loop {
                let r = solver.step(sys, stop).expect("step");
                if trace && k + 3 > to {
                    eprintln!("{name} {k} {:?} h_next {:.3e}", r, solver.step_size());
                }
                if r == StepResult::Done {
                    break;
                }
            }
        }
    };
    run(0, 100, &mut sys, &mut solver);
    let (stats0, calls0) = (solver.stats(), calls.clone());
    run(100, 100 + periods, &mut sys, &mut solver);
    let stats = solver.stats();
    let per = |a: u64, b: u64| (a - b) as f64 / periods as f64;
    let c = |f: fn(&Calls) -> &Cell<u64>| per(f(&calls).get(), f(&calls0).get());
    println!(
        "{name:>9}: steps {:6.1}  rejected {:5.1}  rhs {:6.1} (rhs {:5.1}, rhs_forced {:6.1})  \
         events {:4.1}  event fns {:6.1} (+ one alone {:5.1}, with rate {:5.1})  chord tests {:6.1}",
        per(stats.accepted_steps, stats0.accepted_steps),
        per(stats.rejected_steps, stats0.rejected_steps),
        per(stats.num_rhs, stats0.num_rhs),
        c(|c| &c.rhs),
        c(|c| &c.rhs_forced),
        per(stats.events, stats0.events),
        c(|c| &c.events),
        c(|c| &c.event),
        c(|c| &c.events_with_rate),
        c(|c| &c.chord_slack),
    );
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (name, overrides) = match args.split_first() {
        Some((n, rest)) => (n.as_str(), rest.to_vec()),
        None => ("frame1", Vec::new()),
    };
    let p = Scenario::bundled_with_overrides(name, &overrides)
        .expect("a bundled scenario")
        .params;
    println!("{name} {overrides:?}, per period after 100 transient periods:");
    let mut vertical = PlateModel::new(&p);
    let (y0, phase) = vertical.equilibrium();
    vertical.set_phase(phase);
    let periods = std::env::var("PERIODS").map_or(200, |s| s.parse().expect("PERIODS"));
    let only = std::env::var("ONLY").ok();
    if only.as_deref().is_none_or(|o| o == "vertical") {
        count("vertical", vertical, y0, periods);
    }
    for (label, geo) in [
        ("rocking", RockingGeometry::default()),
        ("centred", RockingGeometry::default().centred()),
    ] {
        if only.as_deref().is_some_and(|o| o != label) {
            continue;
        }
        let mut m = RockingModel::new(&p, &geo);
        let (y0, phases) = m.equilibrium();
        m.set_phases(phases);
        count(label, m, y0, periods);
    }
}
