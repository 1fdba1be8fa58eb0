//! A recording read with its layout, the forces reconstructed from it and a mode timeline:
//! what `compactor field forces` does, as library calls.
//!
//! `cargo run --release -p field-io --example forces_and_modes -- REC.csv|REC.mcap LAYOUT.toml`
//!
//! Without arguments it first writes a 3 s synthetic DAQ export of frame 1 at 51 Hz with
//! 250 kg and its layout into `runs/forces_and_modes/` (under the current directory, as the
//! CLI's `runs/`; the `synth` feature, on for examples) and reads that.

use std::io::Write;
use std::path::{Path, PathBuf};

use compactor_core::Scenario;
use field_io::synth::{synthesize_scenario, write_csv, SensorModel};
use field_io::timeline::timeline_label;
use field_io::{mode_timeline, open, ForceOptions, Layout, ModeWindow, TimelineOptions};

/// Where the example writes its synthetic recording when given none.
const DEFAULT_DIR: &str = "runs/forces_and_modes";

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    run(&args, Path::new("."), &mut std::io::stdout().lock())
}

/// The example with its arguments, relative paths taken from `cwd`, its report written to `out`.
fn run(
    args: &[String],
    cwd: &Path,
    out: &mut impl Write,
) -> Result<(), Box<dyn std::error::Error>> {
    let (recording, layout): (PathBuf, PathBuf) = match args {
        [rec, layout] => (cwd.join(rec), cwd.join(layout)),
        [] => {
            let s = Scenario::bundled_with_overrides("frame1", &["m_a=250".into()])?;
            let rec = synthesize_scenario(&s, 3.0, &SensorModel::daq(), ())?;
            let dir = cwd.join(DEFAULT_DIR);
            std::fs::create_dir_all(&dir)?;
            let path = dir.join("rec.csv");
            let written = write_csv(&rec, &path)?;
            writeln!(
                out,
                "wrote {} and {}",
                path.display(),
                written.layout.display()
            )?;
            (path, written.layout)
        }
        _ => return Err("expected REC LAYOUT, or no arguments".into()),
    };

    // The layout says which column or topic is which sensor; `open` reads CSV or MCAP.
    let layout = Layout::from_file(&layout)?;
    let rec = open(&recording, &layout)?;
    writeln!(
        out,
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
    )?;

    // Exciter angle and frequency from the proximity pulses, F_ex and F_b (eq. 5).
    let forces = rec.forces(&ForceOptions::default())?;
    let f_b = forces.series.values("F_b").ok_or("no F_b")?;
    let peak = f_b
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(f64::NEG_INFINITY, f64::max);
    writeln!(
        out,
        "ring offset {:.1} deg, {} pulses, peak F_b {:.1} kN",
        forces.exciter.offset_deg,
        forces.exciter.pulses,
        peak / 1e3
    )?;

    // The simulator's classifier on the measured soil force, window by window.
    for w in mode_timeline(&forces, &TimelineOptions::default()) {
        writeln!(out, "{}", window_line(&w))?;
    }
    Ok(())
}

/// One window of the timeline, in the CLI's words: "irregular" where no period repeats (no
/// Lyapunov exponent is known for a measurement, so it is never "unresolved" or "chaotic").
fn window_line(w: &ModeWindow) -> String {
    format!(
        "  {:>5.2}..{:<5.2} s  {:>5.1} Hz  {}",
        w.t_start_s,
        w.t_end_s,
        w.freq_hz,
        timeline_label(w.mode)
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use compactor_core::modes::Mode;

    #[test]
    fn a_window_without_a_period_is_irregular_as_the_cli_says() {
        let w = ModeWindow {
            t_start_s: 7.0,
            t_end_s: 7.5,
            freq_hz: 43.0,
            mode: Mode::Unresolved,
            period: None,
            touchdowns: None,
            peak_force_n: 1e5,
        };
        let line = window_line(&w);
        assert!(line.ends_with("irregular"), "{line}");
    }

    /// Without arguments the recording goes into the folder the example names, under the
    /// directory it runs in, not into the system's temporary folder.
    #[test]
    fn without_arguments_it_writes_into_the_folder_it_names() {
        let cwd = std::env::temp_dir().join(format!("forces-and-modes-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&cwd);
        std::fs::create_dir_all(&cwd).unwrap();
        let mut out = Vec::new();
        run(&[], &cwd, &mut out).unwrap();
        let text = String::from_utf8(out).unwrap();
        let dir = cwd.join(DEFAULT_DIR);
        for f in ["rec.csv", "rec.toml"] {
            assert!(
                dir.join(f).is_file(),
                "{f} not in {}:\n{text}",
                dir.display()
            );
        }
        assert!(
            text.contains(&dir.join("rec.csv").display().to_string()),
            "{text}"
        );
        assert!(text.contains("Hz  double jump"), "{text}");
        std::fs::remove_dir_all(&cwd).unwrap();
    }
}
