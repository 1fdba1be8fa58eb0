//! A scenario to a classified cell: which operating mode frame 3 of the paper reaches with a
//! 1000 kg hold-down, and how robust that steady state is.
//!
//! `cargo run --release -p compactor-core --example classify_cell -- [m_a_kg]`

use compactor_core::modes::{classify, ClassifyOptions, SteadyState};
use compactor_core::ode::Tolerances;
use compactor_core::Scenario;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let m_a_kg: f64 = match std::env::args().nth(1) {
        Some(text) => text.parse()?,
        None => 1000.0,
    };
    // A bundled scenario (or `Scenario::from_toml_str` for your own), with one key changed.
    let s = Scenario::bundled("frame3")?.with([("m_a", m_a_kg)])?;
    let c = classify(
        &s.params,
        Tolerances::default(),
        &ClassifyOptions::default(),
    )?;
    print!("{}", report(s.params.exciter.freq_hz, m_a_kg, &c));
    Ok(())
}

/// What the example prints: the mode, its period and touchdowns as a user reads them ("period
/// 1", or "no period" where none repeats), the peak force and the leading multiplier.
fn report(freq_hz: f64, m_a_kg: f64, c: &SteadyState) -> String {
    let period = match c.period {
        Some(p) => format!("period {p}"),
        None => "no period".to_string(),
    };
    let s = |n: u32| if n == 1 { "" } else { "s" };
    let touchdowns = match (c.touchdowns, c.period) {
        (Some(n), Some(1) | None) => format!("{n} touchdown{} per period", s(n)),
        (Some(n), Some(p)) => format!("{n} touchdown{} every {p} periods", s(n)),
        (None, _) => "touchdowns not counted".to_string(),
    };
    let mut out = format!(
        "frame3, f = {freq_hz} Hz, m_a = {m_a_kg} kg: {}\n  {period}, {touchdowns}, peak soil \
         force {:.1} kN, contact fraction {:.3}\n",
        c.mode.label(),
        c.peak_force_n / 1e3,
        c.contact_fraction
    );
    if let (Some(modulus), Some(arg_deg)) = (c.multiplier_modulus, c.multiplier_arg_deg) {
        out += &format!(
            "  leading Floquet multiplier {modulus:.4} at {arg_deg:.1} deg: a disturbance \
             shrinks to {:.0} % of itself every orbit\n",
            100.0 * modulus
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The example's report of its own cell names the period as a number, never as Rust's
    /// `Some(1)`.
    #[test]
    fn the_report_says_the_period_as_a_user_reads_it() {
        let s = Scenario::bundled("frame3")
            .unwrap()
            .with([("m_a", 1000.0)])
            .unwrap();
        let c = classify(
            &s.params,
            Tolerances::default(),
            &ClassifyOptions::default(),
        )
        .unwrap();
        let text = report(s.params.exciter.freq_hz, 1000.0, &c);
        let p = c.period.expect("frame 3 under 1000 kg is periodic");
        assert!(text.contains(&format!("  period {p}, ")), "{text}");
        assert!(!text.contains("Some(") && !text.contains("None"), "{text}");
    }
}
