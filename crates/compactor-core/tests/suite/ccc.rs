//! Compaction values of the model's steady state against what nobody tuned: the linear
//! continuous contact's closed forms (CMV and RMV at the numerical floor, `k_B` the soil's `k_e`,
//! Omega the dashpot's loop and the run's own soil work), the two-mass closed form of a
//! stiffness computed from the plate's side alone, and the double jump (a large RMV, Omega the
//! soil work less the weight's work on the settlement).

use std::f64::consts::{PI, TAU};

use compactor_core::ccc::{
    classify_with_values, compute, CccOptions, CccValues, Invalid, SteadyOptions, Window,
};
use compactor_core::modes::{classify_run, ClassifyOptions, Mode, SteadyState};
use compactor_core::ode::Tolerances;
use compactor_core::params::ModelParams;
use compactor_core::simulate::{GridSampler, Simulation};
use compactor_core::{Scenario, GRAVITY_M_S2};

fn scenario(name: &str, overrides: &[&str]) -> ModelParams {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Scenario::bundled_with_overrides(name, &o).unwrap().params
}

fn steady(p: &ModelParams) -> (SteadyState, CccValues) {
    let (c, v) = classify_with_values(
        p,
        Tolerances::default(),
        &ClassifyOptions::default(),
        &SteadyOptions::default(),
        &CccOptions::default(),
    )
    .unwrap();
    (c, v.unwrap())
}

/// The purely elastic soil under a heavy hold-down and a small eccentric (no flight).
fn linear() -> ModelParams {
    scenario("frame1", &["k_p=inf", "e=0.004", "m_a=3000"])
}

#[test]
fn linear_continuous_contact_gives_the_closed_forms() {
    let p = linear();
    let (c, v) = steady(&p);
    assert_eq!(c.mode, Mode::ContinuousContact);
    println!("{v:#?}");
    // No harmonics in a linear system: CMV and RMV at the floor of the integrator's error.
    assert!(
        v.cmv.value < 1e-5 && v.rmv.value < 1e-5,
        "{} {}",
        v.cmv.value,
        v.rmv.value
    );
    assert_eq!(
        v.cmv.invalid,
        Some(Invalid::Mode {
            mode: Mode::ContinuousContact
        })
    );
    assert!(v.rmv.is_meaningful() && v.k_b_n_per_m.is_meaningful() && v.omega_j.is_meaningful());
    // The contact force of a Kelvin–Voigt soil is k_e z + c_e z': in phase, k_e exactly.
    let k_e = p.soil.stiffness_n_per_m;
    assert!(
        ((v.k_b_n_per_m.value - k_e) / k_e).abs() < 1e-6,
        "k_B {} vs k_e {k_e}",
        v.k_b_n_per_m.value
    );
    // Omega: the dashpot's loop π c_e ω Z², and the run's own ∫ F_b z1' dt per period.
    let w = TAU * p.exciter.freq_hz;
    let loop_j = PI * p.soil.damping_ns_per_m * w * v.displacement_m.powi(2);
    assert!(
        ((v.omega_j.value - loop_j) / loop_j).abs() < 2e-4,
        "{} vs {loop_j}",
        v.omega_j.value
    );
    let e = c.soil_energy_per_period_j;
    assert!(
        ((v.omega_j.value - e) / e).abs() < 2e-4,
        "{} vs {e}",
        v.omega_j.value
    );
}

/// A roller's own stiffness value sees only its drum: the force `−F_ex − m1 z1''` (the drum's
/// inertia and the exciter) is the contact force plus the buffers' dynamic force, and the frame
/// adds `Re[M2 ω² K_r / (M2 ω² − K_r)]`, `K_r = k_r + i ω c_r`, to `k_e` (docs/ccc.md).
#[test]
fn a_stiffness_from_the_plate_side_alone_adds_the_frames_closed_form() {
    let p = linear();
    let mut sim = Simulation::new(&p, Tolerances::default()).unwrap();
    let c = classify_run(&mut sim, &ClassifyOptions::default()).expect("the run classifies");
    assert_eq!(c.mode, Mode::ContinuousContact);
    let f = p.exciter.freq_hz;
    let rate = 256.0 * f;
    let first = (sim.t_s() * rate).round() as u64;
    let mut grid = GridSampler::new(rate, first, first + 16 * 256);
    sim.run_periods(17, &mut grid).unwrap();
    let rows = grid.into_rows();
    let m1 = p.machine.lower_mass_kg();
    let t: Vec<f64> = rows.iter().map(|r| r.t_s).collect();
    let a: Vec<f64> = rows.iter().map(|r| r.a1_m_s2).collect();
    let z: Vec<f64> = rows.iter().map(|r| r.z1_m).collect();
    let plate_side: Vec<f64> = rows
        .iter()
        .map(|r| m1 * GRAVITY_M_S2 - r.exciter_force_n - m1 * r.a1_m_s2)
        .collect();
    let w = Window::model(&t, &a, &z, &plate_side, f, c.mode, c.period);
    let v = compute(&w, &CccOptions::default()).unwrap();
    let om = TAU * f;
    let m2w2 = (p.machine.frame_mass_kg + p.load.added_mass_kg) * om * om;
    let (kr, cr) = (
        p.machine.buffer_stiffness_n_per_m,
        p.machine.buffer_damping_ns_per_m * om,
    );
    // M2ω² (kr + i cr) / (M2ω² − kr − i cr), real part.
    let (nr, ni) = (m2w2 * kr, m2w2 * cr);
    let (dr, di) = (m2w2 - kr, -cr);
    let frame = (nr * dr + ni * di) / (dr * dr + di * di);
    let want = p.soil.stiffness_n_per_m + frame;
    println!(
        "plate-side k_B {} N/m, closed form {want} (k_e {}, frame {frame})",
        v.k_b_n_per_m.value, p.soil.stiffness_n_per_m
    );
    assert!(((v.k_b_n_per_m.value - want) / want).abs() < 1e-6);
    assert!(
        frame > 0.02 * p.soil.stiffness_n_per_m,
        "the frame's share is not negligible"
    );
}

/// Frame 1 at 51 Hz with the bundled hold-down is the paper's double jump: a large RMV, CMV not
/// meaningful, and Omega the soil work less the weight's work on the plastic settlement.
#[test]
fn double_jump_has_a_large_rmv() {
    let p = scenario("frame1", &[]);
    let (c, v) = steady(&p);
    assert_eq!(c.mode, Mode::DoubleJump);
    println!("{v:#?}");
    assert!(
        v.rmv.is_meaningful() && v.rmv.value > 100.0,
        "RMV {}",
        v.rmv.value
    );
    for (value, name) in [(&v.cmv, "CMV"), (&v.k_b_n_per_m, "k_B")] {
        assert_eq!(
            value.invalid,
            Some(Invalid::Mode {
                mode: Mode::DoubleJump
            }),
            "{name}"
        );
    }
    // Omega is taken about the displacement's trend (the settlement): the run's soil work per
    // period less the mean force, the machine's weight, times the settlement per period.
    let period = 1.0 / p.exciter.freq_hz;
    let weight_work = p.total_weight_n() * c.settlement_rate_m_s * period;
    let want = c.soil_energy_per_period_j - weight_work;
    assert!(v.omega_j.is_meaningful());
    assert!(
        ((v.omega_j.value - want) / want).abs() < 1e-3,
        "{} vs {want}",
        v.omega_j.value
    );
}
