//! Compare and fit on a window: the model against a measured stretch of soil force, then the
//! soil that makes them agree.
//!
//! The "measurement" here is the model itself (frame 1 at 51 Hz with 250 kg, 0.3 s after 5 s
//! of running, sampled at 3200 Hz), so the fit must find frame 1's soil again from a start
//! 50 % too stiff. With a real recording, field-io's `Forces::field_window` gives the window.
//!
//! `cargo run --release -p compactor-core --example compare_fit`

use compactor_core::compare::{compare, CompareOptions, FieldWindow};
use compactor_core::fit::{fit, FitOptions};
use compactor_core::ode::Tolerances;
use compactor_core::Scenario;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let truth = Scenario::bundled_with_overrides("frame1", &["m_a=250".into()])?.params;
    let window = FieldWindow::from_model(&truth, 5.0, 0.3, 3200.0, Tolerances::default())?;

    // A guessed soil: k_e 50 % too high. Frequency and load come from the window.
    let guess = Scenario::bundled_with_overrides("frame1", &["k_e=8.55e7".into()])?.params;
    let c = compare(&guess, &window, &CompareOptions::default())?;
    println!(
        "compare: model {} / field {}; peak F_b {:.1} kN vs {:.1} kN; RMS error {:.1} % of the peak",
        c.sim.mode.label(),
        c.field.mode.label(),
        c.agreement.sim_peak_n / 1e3,
        c.agreement.field_peak_n / 1e3,
        100.0 * c.agreement.rms_error_rel
    );

    // The soil (k_e, c_e, k_p) from that start, with standard errors and a verdict.
    let r = fit(&guess, &window, &FitOptions::default(), ())?;
    println!("fit: {}", r.verdict);
    for e in &r.estimates {
        println!(
            "  {:<4} start {:.4e}  fitted {:.4e} {} (std error {:.2} %)",
            e.name,
            e.start,
            e.value,
            e.unit,
            100.0 * e.std_error / e.value
        );
    }
    println!(
        "  frame 1's soil: k_e {:.4e}, c_e {:.4e}, k_p {:.4e}",
        truth.soil.stiffness_n_per_m,
        truth.soil.damping_ns_per_m,
        truth
            .soil
            .plastic_stiffness_n_per_m
            .unwrap_or(f64::INFINITY)
    );
    Ok(())
}
