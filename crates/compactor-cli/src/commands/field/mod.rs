//! `compactor field inspect|forces|orbit`: field recordings (DAQ CSV exports, ROS 2 MCAP logs)
//! through `field-io`: what is in a file, the exciter and soil forces (the paper's Figure 4a,
//! field side) and the plate's orbits (Figure 4b).
//!
//! All signal processing is field-io's ([`Recording::forces`], [`Recording::orbits`],
//! [`Recording::angle_track`]); these modules only read arguments, pick windows, format tables
//! and draw. Outputs are rendered to bytes first and then written atomically, so a failure leaves
//! no half-written file.
//!
//! One file per subcommand: [`inspect`] (with the raw listings of a file without a layout in
//! `listing`), [`forces`] (and the mode timeline, and in [`ccc`] the compaction values),
//! [`orbit`]. The recording, layout, window and
//! offset arguments and the reconstruction they share with `compare` and `fit` are in
//! [`recording_arg`](crate::recording_arg); the tables are written by
//! [`series_csv`](crate::series_csv).
//!
//! [`Recording::forces`]: field_io::Recording::forces
//! [`Recording::orbits`]: field_io::Recording::orbits
//! [`Recording::angle_track`]: field_io::Recording::angle_track

use std::borrow::Cow;
use std::fmt::Write as _;

use anyhow::bail;
use clap::{Args, Subcommand};
use compactor_core::TimeSeries;
use field_io::PulseEventKind;

use crate::context::Context;
use crate::numfmt::{num, plural};

pub(crate) mod ccc;
pub(crate) mod forces;
pub(crate) mod inspect;
mod listing;
pub(crate) mod orbit;

pub(crate) use forces::ForcesArgs;
pub(crate) use inspect::InspectArgs;
pub(crate) use orbit::OrbitArgs;

/// Examples shown under `compactor field --help`.
pub(crate) const AFTER_HELP: &str = "\
Examples:
  compactor field inspect lane2_pass1.csv                       raw columns, no layout needed
  compactor field inspect lane2_pass1.csv --layout layouts/lane2_pass1.toml
  compactor field forces lane2_pass1.csv --layout layouts/lane2_pass1.toml --window 2.0..2.3 --out runs/p1
  compactor field orbit lane2_pass1.csv --layout layouts/lane2_pass1.toml --window 2.0..2.06 --inflate 5 --out runs/p1

The sensor layout (TOML) says which column or topic is which sensor: see docs/field-io.md and
layouts/*.toml.";

/// Arguments of `compactor field`.
#[derive(Debug, Clone, Args)]
pub(crate) struct FieldArgs {
    /// What to do with the recording.
    #[command(subcommand)]
    pub(crate) command: FieldCommand,
}

/// The `field` subcommands.
#[derive(Debug, Clone, Subcommand)]
pub(crate) enum FieldCommand {
    /// Channels or topics, rates, duration, gaps, clipping, and whether the layout fits.
    #[command(after_help = inspect::INSPECT_HELP)]
    Inspect(InspectArgs),
    /// Exciter frequency, angle and force, soil force and accelerations: forces.csv and a plot.
    #[command(after_help = forces::FORCES_HELP)]
    Forces(ForcesArgs),
    /// Orbits of the plate's front, rear and centre (vertical over horizontal): orbit.csv and a plot.
    #[command(after_help = orbit::ORBIT_HELP)]
    Orbit(OrbitArgs),
}

/// Runs `compactor field ...`.
pub(crate) fn run(args: &FieldArgs, ctx: &mut Context) -> anyhow::Result<()> {
    match &args.command {
        FieldCommand::Inspect(a) => inspect::run(a, ctx),
        FieldCommand::Forces(a) => forces::run(a, ctx),
        FieldCommand::Orbit(a) => orbit::run(a, ctx),
    }
}

/// `series` cut to `window` (all of it, borrowed, without one); fewer than two samples in the
/// window is an error that names `flag` and the span. A window that reaches past the first or
/// last sample (by more than half a sample interval) is clipped to them; the second value is
/// then the warning that says so, naming `flag`, the recording's sample there and the window
/// used (the figures cover less than was asked for). `whole`: the series covers the whole
/// recording; otherwise it is a stretch read around the window, whose ends are the
/// recording's only where the window reached past them, so only those are named.
pub(crate) fn window_of<'a>(
    series: &'a TimeSeries,
    window: Option<(f64, f64)>,
    flag: &str,
    whole: bool,
) -> anyhow::Result<(Cow<'a, TimeSeries>, Option<String>)> {
    let t = series.time_s();
    let (t0, t1) = (
        t.first().copied().unwrap_or(0.0),
        t.last().copied().unwrap_or(0.0),
    );
    let Some((a, b)) = window else {
        return Ok((Cow::Borrowed(series), None));
    };
    let w = series.window(a, b);
    if w.len() < 2 {
        let span = if whole {
            "the recording"
        } else {
            "the data read"
        };
        bail!(
            "{flag} {a}..{b}: {} in the window; {span} spans t = {} .. {} s \
             (choose a window inside it)",
            plural(w.len(), "sample"),
            num(t0),
            num(t1)
        );
    }
    let slack = 0.5 * (t1 - t0) / (t.len() - 1).max(1) as f64;
    let (before, after) = (a < t0 - slack, b > t1 + slack);
    let mut past = Vec::new();
    if before {
        past.push(format!("its first sample is at t = {} s", num(t0)));
    }
    if after {
        past.push(format!("its last sample is at t = {} s", num(t1)));
    }
    let choose = if whole || (before && after) {
        format!(
            "choose a window inside the recording's t = {} .. {} s",
            num(t0),
            num(t1)
        )
    } else if after {
        format!("choose a window that ends by t = {} s", num(t1))
    } else {
        format!("choose a window that starts at or after t = {} s", num(t0))
    };
    let warning = (!past.is_empty()).then(|| {
        let wt = w.time_s();
        let (u0, u1) = (wt[0], wt[wt.len() - 1]);
        format!(
            "{flag} {a}..{b}: reaches past the recording ({}): clipped, the window used is \
             t = {} .. {} s ({} s of the {} s asked for; {choose})",
            past.join(", "),
            num(u0),
            num(u1),
            num(((u1 - u0) * 1e5).round() / 1e5),
            num(((b - a) * 1e5).round() / 1e5),
        )
    });
    Ok((Cow::Owned(w), warning))
}

/// The first and last time of `w` (0 for an empty series).
pub(crate) fn span_of(w: &TimeSeries) -> (f64, f64) {
    let t = w.time_s();
    (
        t.first().copied().unwrap_or(0.0),
        t.last().copied().unwrap_or(0.0),
    )
}

/// Missing, doubled and irregular pulses, counted and the first few listed.
pub(crate) fn pulse_events(events: &[field_io::PulseEvent]) -> String {
    let mut s = String::new();
    let (mut missing, mut doubled, mut irregular) = (0, 0, 0);
    for e in events {
        match &e.kind {
            PulseEventKind::Missing { count, .. } => missing += count,
            PulseEventKind::Doubled { .. } => doubled += 1,
            PulseEventKind::Irregular { .. } => irregular += 1,
        }
    }
    let _ = writeln!(
        s,
        "  pulse irregularities: {missing} missing, {doubled} doubled, {irregular} irregular"
    );
    for e in events.iter().take(5) {
        let what = match &e.kind {
            PulseEventKind::Missing { sensor, count } => {
                format!("{count} missing from {sensor} (interpolated)")
            }
            PulseEventKind::Doubled { sensor } => format!("doubled at {sensor} (one dropped)"),
            PulseEventKind::Irregular {
                sensor,
                step_deg,
                expected_deg,
            } => format!(
                "irregular at {sensor}: step {} deg, expected {} deg",
                num(*step_deg),
                num(*expected_deg)
            ),
        };
        let _ = writeln!(s, "    t = {} s: {what}", num(e.t_s));
    }
    if events.len() > 5 {
        let _ = writeln!(s, "    ... and {} more", events.len() - 5);
    }
    s
}
