//! `compactor synth`: a synthetic field recording from the simulator through a sensor model.
//!
//! Args -> a [`SensorModel`] (the DAQ or the ROS 2 logger preset, seed, ring offset, error-free
//! option) -> `field_io::synth` simulates and writes the recording and its layout TOML, each
//! atomically. All physics and sensor modelling are in field-io and the core.

use std::io::Read as _;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context as _};
use clap::{Args, ValueEnum};
use compactor_core::model::rocking::RockingGeometry;
use compactor_core::scenario::rocking::{ModelKind, ValueSource};
use field_io::atomic::{destination, AtomicWriteError, Destination};
use field_io::synth::{
    is_own_layout, layout_path_for, synthesize_scenario, write_csv, write_mcap, SensorModel,
    SynthProgress,
};

use crate::context::Context;
use crate::inputs::Inputs;
use crate::scenario_arg::{finite_f64, PointArgs, ScenarioArgs};

/// Examples and what is written, for `--help`.
pub(crate) const AFTER_HELP: &str = "\
Examples:
  compactor synth --scenario frame1 --m-a 250 --seconds 10 --format csv --out runs/rec/f1.csv
  compactor synth --scenario frame3 --m-a 1500 --seconds 4 --format mcap --out runs/rec/f3.mcap
  compactor synth --scenario frame1 --m-a 250 --model rocking --seconds 4 --out runs/rec/rock.csv
  compactor field forces runs/rec/f1.csv --layout runs/rec/f1.toml --out runs/rec/f1-forces

Writes the recording (CSV like a DAQ export: semicolon, decimal comma, units row, values in g and V;
or MCAP like a ROS 2 logger: sensor_msgs/Imu in CDR, std_msgs/Float64, JSON proximity) and its
layout beside it (same name, .toml), each atomically. Without --force synth replaces no file it
did not write itself: an existing recording at --out is refused, and so is a layout beside it
unless its first line says synth wrote it for this recording (a hand-written layout, or one of a
.mcap beside a new .csv, is kept). The scenario file it reads is never replaced, not even with
--force (exit status 2). The sensor model follows the WBB 530 test
rig: five ADXL375 accelerometers (noise, offset, sensitivity, 13-bit quantisation, +-200 g
clipping), four proximity sensors with an unknown ring offset, a load cell on the hold-down. With
--model rocking each plate and frame sensor sees its body's heave and pitch at its position.";

/// True when the file at `layout` begins with the line synth writes into the layout of the
/// recording `recording` (only the start of the file is read).
fn own_layout(layout: &Path, recording: &Path) -> bool {
    let Some(name) = recording.file_name().and_then(|n| n.to_str()) else {
        return false;
    };
    let mut head = Vec::new();
    let read = std::fs::File::open(layout).and_then(|f| f.take(1024).read_to_end(&mut head));
    read.is_ok() && is_own_layout(&String::from_utf8_lossy(&head), name)
}

/// Recording format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum SynthFormat {
    /// DAQ-style CSV export.
    Csv,
    /// ROS 2-style MCAP log.
    Mcap,
}

/// `compactor synth` options.
#[derive(Debug, Clone, Args)]
pub(crate) struct SynthArgs {
    /// The scenario and its overrides.
    #[command(flatten)]
    pub(crate) scenario: ScenarioArgs,
    /// The operating point, when not the scenario's.
    #[command(flatten)]
    pub(crate) point: PointArgs,
    /// Length of the recording, s (after the settling time the model drops).
    #[arg(long, default_value_t = 10.0, value_parser = finite_f64)]
    pub(crate) seconds: f64,
    /// File format.
    #[arg(long, value_enum, default_value_t = SynthFormat::Csv)]
    pub(crate) format: SynthFormat,
    /// The recording's path (the layout goes beside it as .toml).
    #[arg(long)]
    pub(crate) out: PathBuf,
    /// Seed of the sensor noise (the same seed gives the same bytes).
    #[arg(long, default_value_t = 1)]
    pub(crate) seed: u64,
    /// Proximity ring offset, degrees (the unknown of the real rig; the layout says "auto").
    #[arg(long, value_parser = finite_f64)]
    pub(crate) ring_offset_deg: Option<f64>,
    /// Perfect sensors: no noise, offsets, quantisation or clipping.
    #[arg(long)]
    pub(crate) ideal: bool,
    /// Replace an existing recording at --out, and a layout beside it that synth did not write
    /// for it (one written by hand, or another recording's).
    #[arg(long)]
    pub(crate) force: bool,
}

/// Runs `compactor synth`.
pub(crate) fn run(args: &SynthArgs, ctx: &mut Context) -> anyhow::Result<()> {
    if !(args.seconds > 0.0 && args.seconds <= 3600.0) {
        bail!(
            "--seconds {}: expected a length in (0, 3600] s, e.g. --seconds 10",
            args.seconds
        );
    }
    // Before the simulation: a recording and its layout are not replaced unless asked.
    let layout =
        layout_path_for(&args.out).with_context(|| format!("--out {}", args.out.display()))?;
    // A recording has its layout beside it: it cannot go to a device or a FIFO.
    match destination(&args.out) {
        Ok(Destination::Stream(_)) => bail!(
            "--out {}: expected a file path for the recording, not a device or a FIFO (its \
             layout is written beside it as .toml)",
            args.out.display()
        ),
        Err(
            e @ (AtomicWriteError::Directory { .. }
            | AtomicWriteError::NotAFile { .. }
            | AtomicWriteError::Resolve { .. }),
        ) => return Err(anyhow::Error::new(e).context(format!("--out {}", args.out.display()))),
        // A file to replace, or one in a directory made below.
        _ => {}
    }
    // What synth reads is never replaced, not even with --force.
    let inputs = Inputs::new().scenario(args.scenario.spec());
    inputs.check_file("--out", &args.out)?;
    let beside = format!("the layout written beside --out, `{}`,", layout.display());
    inputs.check_written(&beside, &layout, "choose another --out")?;
    let exists = |p: &Path| p.symlink_metadata().is_ok();
    if !args.force && exists(&args.out) {
        bail!(
            "--out {}: the recording already exists; add --force to replace it and its layout \
             `{}`, or choose another --out",
            args.out.display(),
            layout.display()
        );
    }
    if !args.force && exists(&layout) && !own_layout(&layout, &args.out) {
        bail!(
            "--out {}: `{}` is there and synth did not write it for this recording (a layout \
             written by hand, or another recording's of the same name, such as a .mcap beside \
             a .csv); add --force to replace it, or choose another --out",
            args.out.display(),
            layout.display()
        );
    }
    let scenario = args.scenario.resolve_any_model(&args.point)?;
    args.scenario.announce(ctx, &args.point, &scenario, &[]);
    if scenario.model == ModelKind::Rocking {
        let assumed: Vec<&str> = scenario
            .rocking
            .values()
            .into_iter()
            .filter(|(_, _, source)| *source == ValueSource::Assumed)
            .map(|(key, _, _)| key)
            .collect();
        if !assumed.is_empty() {
            ctx.note(format!(
                "rocking model: {} ({})",
                RockingGeometry::ASSUMED,
                assumed.join(", ")
            ));
        }
    }
    let mut model = match args.format {
        SynthFormat::Csv => SensorModel::daq(),
        SynthFormat::Mcap => SensorModel::ros2_logger(),
    };
    model.seed = args.seed;
    if let Some(o) = args.ring_offset_deg {
        model.proximity.ring_offset_deg = o;
    }
    if args.ideal {
        model = model.without_errors();
    }
    if let Some(dir) = args.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("--out: creating `{}`", dir.display()))?;
    }
    // The bar counts exciter periods of the simulation, settling included.
    let f = scenario.params.exciter.freq_hz;
    let bar = crate::progress::bar(1, "periods simulated", ctx.global().quiet);
    let rec = synthesize_scenario(&scenario, args.seconds, &model, |p: &SynthProgress| {
        bar.set_length((p.total_s * f).ceil() as u64);
        bar.set_position((p.done_s * f).round() as u64);
    });
    bar.finish_and_clear();
    let rec = rec.with_context(|| format!("simulating `{}` for the recording", scenario.name))?;
    let writing = crate::progress::spinner(
        &format!("writing {}", args.out.display()),
        ctx.global().quiet,
    );
    let written = match args.format {
        SynthFormat::Csv => write_csv(&rec, &args.out),
        SynthFormat::Mcap => write_mcap(&rec, &args.out),
    };
    writing.finish_and_clear();
    let written = written.with_context(|| format!("--out {}", args.out.display()))?;
    writeln!(
        ctx.out,
        "wrote {} ({} bytes) and its layout {}",
        written.recording.display(),
        written.bytes,
        written.layout.display()
    )?;
    Ok(())
}
