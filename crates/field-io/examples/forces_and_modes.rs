//! A recording read with its layout, the forces reconstructed from it and a mode timeline:
//! what `compactor field forces` does, as library calls.
//!
//! `cargo run --release -p field-io --example forces_and_modes -- REC.csv|REC.mcap LAYOUT.toml`
//!
//! Without arguments it first writes a 3 s synthetic DAQ export of frame 1 at 51 Hz with
//! 250 kg and its layout to the temp folder (the `synth` feature, on for examples) and reads
//! that.

use compactor_core::Scenario;
use field_io::synth::{synthesize_scenario, write_csv, SensorModel};
use field_io::{mode_timeline, open, ForceOptions, Layout, TimelineOptions};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (recording, layout) = match args.as_slice() {
        [rec, layout] => (rec.into(), layout.into()),
        [] => {
            let s = Scenario::bundled_with_overrides("frame1", &["m_a=250".into()])?;
            let rec = synthesize_scenario(&s, 3.0, &SensorModel::daq())?;
            let path = std::env::temp_dir().join("field-io-example.csv");
            let written = write_csv(&rec, &path)?;
            println!("wrote {} and {}", path.display(), written.layout.display());
            (path, written.layout)
        }
        _ => return Err("expected REC LAYOUT, or no arguments".into()),
    };

    // The layout says which column or topic is which sensor; `open` reads CSV or MCAP.
    let layout = Layout::from_file(&layout)?;
    let rec = open(&recording, &layout)?;
    println!(
        "{}: {} samples at {:.0} Hz, signals {}",
        recording.display(),
        rec.series.len(),
        1.0 / rec.dt_s,
        rec.series
            .channels()
            .iter()
            .map(|c| c.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    );

    // Exciter angle and frequency from the proximity pulses, F_ex and F_b (eq. 5).
    let forces = rec.forces(&ForceOptions::default())?;
    let f_b = forces.series.values("F_b").ok_or("no F_b")?;
    let peak = f_b
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(f64::NEG_INFINITY, f64::max);
    println!(
        "ring offset {:.1} deg, {} pulses, peak F_b {:.1} kN",
        forces.exciter.offset_deg,
        forces.exciter.pulses,
        peak / 1e3
    );

    // The simulator's classifier on the measured soil force, window by window.
    for w in mode_timeline(&forces, &TimelineOptions::default()) {
        println!(
            "  {:>5.2}..{:<5.2} s  {:>5.1} Hz  {}",
            w.t_start_s,
            w.t_end_s,
            w.freq_hz,
            w.mode.label()
        );
    }
    Ok(())
}
