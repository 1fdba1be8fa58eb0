//! A scenario to a classified cell: which operating mode frame 3 of the paper reaches with a
//! 1000 kg hold-down, and how robust that steady state is.
//!
//! `cargo run --release -p compactor-core --example classify_cell -- [m_a_kg]`

use compactor_core::modes::{classify, ClassifyOptions};
use compactor_core::ode::Tolerances;
use compactor_core::Scenario;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let m_a_kg = std::env::args().nth(1).unwrap_or_else(|| "1000".into());
    // A bundled scenario (or `Scenario::from_toml_str` for your own), with an override.
    let s = Scenario::bundled_with_overrides("frame3", &[format!("m_a={m_a_kg}")])?;
    let c = classify(
        &s.params,
        Tolerances::default(),
        &ClassifyOptions::default(),
    )?;
    println!(
        "frame3, f = {} Hz, m_a = {m_a_kg} kg: {}",
        s.params.exciter.freq_hz,
        c.mode.label()
    );
    println!(
        "  period {:?}, touchdowns per period {:?}, peak soil force {:.1} kN, contact fraction {:.3}",
        c.period,
        c.touchdowns,
        c.peak_force_n / 1e3,
        c.contact_fraction
    );
    if let (Some(modulus), Some(arg_deg)) = (c.multiplier_modulus, c.multiplier_arg_deg) {
        println!(
            "  leading Floquet multiplier {modulus:.4} at {arg_deg:.1} deg: a disturbance \
             shrinks to {:.0} % of itself every orbit",
            100.0 * modulus
        );
    }
    Ok(())
}
