//! Parameter identification through the whole field chain (issue 5): a synthetic recording made
//! with known soil parameters and the DAQ's realistic sensor errors (noise, offsets,
//! sensitivities, quantisation, an unknown proximity-ring offset, load-cell noise), written as a
//! CSV, read back, turned into forces, and fitted from a start 40 % off: `k_e`, `c_e` and `k_p`
//! must come back within 5 %.

use compactor_core::fit::{fit, FitOptions};
use compactor_core::modes::Mode;
use compactor_core::Scenario;
use field_io::synth::{synthesize_scenario, write_csv_to, SensorModel};
use field_io::{csv::CsvReader, ForceOptions, Reader, Recording};

use crate::common::csv_layout;

fn fitted_within_five_per_cent(scenario: &str, m_a: f64, mode: Mode, starts: usize) {
    fitted_from(scenario, m_a, mode, starts, 0.4);
}

/// As [`fitted_within_five_per_cent`], from a start `off` away (stiffnesses `1 + off` times the
/// truth, damping `1 - off` times).
fn fitted_from(scenario: &str, m_a: f64, mode: Mode, starts: usize, off: f64) {
    let s = Scenario::bundled_with_overrides(scenario, &[format!("m_a={m_a}")]).unwrap();
    let synth = synthesize_scenario(&s, 5.0, &SensorModel::daq(), ()).unwrap();
    let mut bytes = Vec::new();
    write_csv_to(&synth, &mut bytes).unwrap();
    let layout = csv_layout(&synth, "synth.csv", "synth.toml");
    let raw = CsvReader::new(bytes.as_slice(), "synth.csv")
        .read(&layout)
        .unwrap();
    let rec = Recording::assemble(raw, &layout, "synth.csv").unwrap();
    let forces = rec.forces(&ForceOptions::default()).unwrap();
    // Late in the recording: the synthetic run settles for 1 s before it, and a double jump
    // takes a few seconds to reach its steady state.
    let t0 = rec.series.time_s()[0] + 4.0;
    let w = forces.field_window(t0, t0 + 0.4).unwrap();
    // The load cell's mean over whole cycles is m_a g plus its 30 N tare: 3 kg. (The plain mean
    // over a window that ends mid-cycle of a double jump was 4 % high.)
    let m_a_measured = w.hold_down_n.unwrap() / compactor_core::GRAVITY_M_S2;
    assert!(
        (m_a_measured - m_a - 3.06).abs() < 0.01 * m_a,
        "{m_a_measured} kg"
    );
    let truth = s.params.soil;
    let mut start = s.params;
    start.soil.stiffness_n_per_m *= 1.0 + off;
    start.soil.damping_ns_per_m *= 1.0 - off;
    start.soil.plastic_stiffness_n_per_m = truth.plastic_stiffness_n_per_m.map(|k| k * (1.0 + off));
    let opts = FitOptions {
        starts,
        ..FitOptions::default()
    };
    let r = fit(&start, &w, &opts, ()).unwrap();
    let want = [
        truth.stiffness_n_per_m,
        truth.damping_ns_per_m,
        truth.plastic_stiffness_n_per_m.unwrap(),
    ];
    eprintln!("{scenario} m_a={m_a} from {off:+}: {}", r.verdict);
    for (e, w) in r.estimates.iter().zip(want) {
        let err = (e.value - w) / w;
        eprintln!(
            "  {} = {:.4e} ± {:.2e} {} (truth {w:.4e}, {:+.2} %)",
            e.name,
            e.value,
            e.std_error,
            e.unit,
            100.0 * err
        );
        assert!(
            err.abs() < 0.05,
            "{}: {} vs {w} ({err:+.4})",
            e.name,
            e.value
        );
    }
    eprintln!("  evaluations {}, samples {}", r.evaluations, r.samples);
    assert!(r.reproduced, "{}", r.verdict);
    assert_eq!(r.comparison.sim.mode, mode);
    assert_eq!(r.comparison.field.mode, mode);
}

#[test]
fn fit_recovers_the_soil_of_a_periodic_loss_of_contact_recording() {
    // One start, the given one 40 % off: Levenberg-Marquardt alone gets there.
    fitted_within_five_per_cent("frame3", 1000.0, Mode::PeriodicLossOfContact, 1);
}

/// One start, 20 % off, where the double jump's residual is smooth enough for
/// Levenberg-Marquardt (the single-start path, without the spread starts' help).
#[test]
fn fit_recovers_the_soil_of_a_double_jump_recording_from_one_start_nearby() {
    fitted_from("frame1", 250.0, Mode::DoubleJump, 1, 0.2);
}

#[test]
fn fit_recovers_the_soil_of_a_double_jump_recording() {
    // The default four starts. From 40 % off the double jump's start is chaotic: its residual
    // is too rough for the Jacobian, and from that one start alone the fit depends on the
    // trajectory's last bits (a rounding-level change of the exciter's stage values sent it to
    // k_e -38 %); the spread starts are what a user gets.
    fitted_within_five_per_cent(
        "frame1",
        250.0,
        Mode::DoubleJump,
        FitOptions::default().starts,
    );
}
