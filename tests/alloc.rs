//! Test 8: no heap allocation in the step loop, proven with a counting global allocator.
//!
//! The allocator counts allocations (and reallocations) of the current thread only, while
//! counting is switched on, so the test harness's own threads do not disturb the figure. A
//! warm-up run comes first (anything lazily set up on first use is allowed to allocate once);
//! then a 50-period run, with lift-offs and touchdowns, must allocate nothing at all.
//!
//! A binary of its own (not a module of `tests/suite/`): a `#[global_allocator]` replaces the
//! allocator of the whole binary, so a counting allocator must be alone in it.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use compactor_core::model::PlateModel;
use compactor_core::ode::{Dopri5, StepResult, Tolerances};
use compactor_core::simulate::Simulation;
use compactor_core::Scenario;

struct Counting;

thread_local! {
    static ON: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<u64> = const { Cell::new(0) };
}

fn bump() {
    // `try_with`: thread-locals may be gone while a thread shuts down.
    let _ = ON.try_with(|on| {
        if on.get() {
            let _ = COUNT.try_with(|c| c.set(c.get() + 1));
        }
    });
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        bump();
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        bump();
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        bump();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made by `f` on this thread.
fn allocations<R>(f: impl FnOnce() -> R) -> (u64, R) {
    COUNT.with(|c| c.set(0));
    ON.with(|on| on.set(true));
    let r = f();
    ON.with(|on| on.set(false));
    (COUNT.with(|c| c.get()), r)
}

fn params(ov: &[&str]) -> compactor_core::ModelParams {
    let ov: Vec<String> = ov.iter().map(|s| s.to_string()).collect();
    Scenario::bundled_with_overrides("frame1", &ov)
        .unwrap()
        .params
}

/// The counter counts: a guard against a test that passes because nothing is measured.
#[test]
fn the_counter_sees_an_allocation() {
    let (n, v) = allocations(|| Vec::<u64>::with_capacity(16));
    assert_eq!(n, 1);
    drop(v);
}

/// `Simulation::run_periods(50, &mut ())` after a warm-up: zero allocations, on plastic soil with
/// lift-off (frame 1, `m_a = 250`: peaks, lift-offs, touchdowns), on elastic soil, in continuous
/// contact (valleys), and in load mode force.
#[test]
fn simulation_run_allocates_nothing() {
    for ov in [
        &["m_a=250"][..],
        &["m_a=250", "k_p=inf"],
        &["m_a=3000", "f=30"],
        &["m_a=1000", "load.mode=force"],
    ] {
        let p = params(ov);
        let mut sim = Simulation::new(&p, Tolerances::default()).unwrap();
        sim.run_periods(5, &mut ()).unwrap();
        let before = sim.counts();
        let (n, r) = allocations(|| sim.run_periods(50, &mut ()));
        r.unwrap();
        let c = sim.counts();
        let (steps, events) = (c.steps - before.steps, c.events() - before.events());
        eprintln!("{ov:?}: {n} allocations in {steps} steps and {events} events");
        assert!(steps > 1000 && events > 0, "{ov:?}: {c:?}");
        assert_eq!(n, 0, "{ov:?}: allocations in the run");
        let (n, _) = allocations(|| (sim.state(), sim.raw_state(), sim.counts()));
        assert_eq!(n, 0, "{ov:?}: allocations in the accessors");
    }
}

/// Driving `Dopri5::step` (with its event location) and `interpolate` directly on the model.
#[test]
fn dopri5_step_allocates_nothing() {
    let p = params(&["m_a=250"]);
    let mut model = PlateModel::new(&p);
    let (y0, phase) = model.equilibrium();
    model.set_phase(phase);
    let mut solver = Dopri5::<8>::new(Tolerances {
        h_max_s: p.exciter.period_s() / 8.0,
        ..Default::default()
    })
    .unwrap();
    solver.reset(&model, 0.0, y0).unwrap();
    let mut run = |t_stop: f64| {
        let (mut steps, mut events) = (0u64, 0u64);
        let mut y = [0.0; 8];
        loop {
            match solver.step(&mut model, t_stop).unwrap() {
                StepResult::Done => return (steps, events),
                StepResult::Step { t_old, t } => {
                    steps += 1;
                    solver.interpolate(0.5 * (t_old + t), &mut y);
                }
                StepResult::Event { .. } => events += 1,
            }
        }
    };
    run(0.1);
    let (n, (steps, events)) = allocations(|| run(1.1));
    eprintln!("Dopri5: {n} allocations in {steps} steps and {events} events");
    assert!(steps > 1000 && events > 20);
    assert_eq!(n, 0);
    let (n, _) = allocations(|| solver.reset(&model, 1.1, *solver.y()));
    assert_eq!(n, 0, "reset");
    let (n, _) = allocations(|| solver.set_state(&model, *solver.y()));
    assert_eq!(n, 0, "set_state");
}
