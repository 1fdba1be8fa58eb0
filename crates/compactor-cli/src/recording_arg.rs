//! The measured side of a command, as reusable clap arguments: the recording, its sensor
//! layout, a time window and a ring offset ([`MeasuredArgs`], flatten it into a command's
//! `Args`), the `FROM..TO` parser ([`parse_window`]), and the one reconstruction every field
//! command shares: read the recording through field-io ([`load_layout`], [`open_recording`]),
//! reconstruct its forces ([`reconstruct`]) and word the warnings about what was read (a
//! truncated file, clipped and implausible samples).
//!
//! Beside [`scenario_arg`](crate::scenario_arg), the model's side. `field forces`, `field
//! orbit`, `compare` and `fit` use it; the signal processing stays field-io's.

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use clap::Args;
use compactor_core::compare::{FieldWindow, PitchWindow, MIN_CLASSIFIED_PERIODS};
use field_io::units::Unit;
use field_io::{ForceOptions, Forces, Layout, ReadOptions, Recording, DEFAULT_PAD_S};

use crate::numfmt::{num, plural};
use crate::scenario_arg::finite_f64;

/// The measured window: recording, layout, window and how to reconstruct the forces.
#[derive(Debug, Clone, Args)]
pub(crate) struct MeasuredArgs {
    /// The recording (.csv or .mcap).
    #[arg(value_name = "REC")]
    pub(crate) recording: PathBuf,
    /// The sensor layout (TOML).
    #[arg(long, value_name = "L")]
    pub(crate) layout: PathBuf,
    /// Time window FROM..TO in s of the recording, e.g. 12.0..12.3 (10 or more exciter periods:
    /// a shorter one is compared without its modes, with a warning).
    #[arg(long, value_name = "FROM..TO", value_parser = parse_window, allow_hyphen_values = true)]
    pub(crate) window: (f64, f64),
    /// Ring offset in deg, overriding the layout and the calibration.
    #[arg(long = "offset-deg", value_name = "DEG", value_parser = finite_f64, allow_hyphen_values = true)]
    pub(crate) offset_deg: Option<f64>,
    /// Simulate with the scenario's m_a instead of the measured load.
    #[arg(long = "scenario-load")]
    pub(crate) scenario_load: bool,
}

/// A measured window with where it came from.
pub(crate) struct Measured {
    /// The window.
    pub(crate) window: FieldWindow,
    /// The plate's pitch and its front and rear rows over the window (the rocking model's
    /// comparison), or why the layout cannot give them.
    pub(crate) pitch: Result<PitchWindow, String>,
    /// The layout.
    pub(crate) layout: Layout,
    /// The recording's file name, for titles.
    pub(crate) name: String,
    /// Ring offset used, deg.
    pub(crate) offset_deg: f64,
    /// True with a load cell.
    pub(crate) has_load_cell: bool,
    /// What to warn of: clipped and implausible samples, a truncated file, a window too short
    /// to classify.
    pub(crate) warnings: Vec<String>,
    /// What the reconstruction assumed or bridged (notes to print): [`reading_notes`].
    pub(crate) notes: Vec<String>,
}

impl MeasuredArgs {
    /// Reads the recording, reconstructs its forces and cuts the window.
    pub(crate) fn load(&self) -> anyhow::Result<Measured> {
        let layout = load_layout(&self.layout)?;
        // Only the window and a second either side are read (memory bounded by the window); the
        // ring offset and the accelerometer offsets are calibrated over that stretch.
        let read = ReadOptions {
            window_s: Some(self.window),
            pad_s: DEFAULT_PAD_S,
        };
        let opts = ForceOptions {
            offset_deg: self.offset_deg,
            ..ForceOptions::default()
        };
        let (rec, forces, warnings) =
            reconstruct(&self.recording, &layout, &self.layout, &read, &opts)?;
        let notes = reading_notes(&rec);
        let (a, b) = self.window;
        let window = match forces.field_window(a, b) {
            Ok(w) => w,
            Err(e) => {
                // The forces cover the window and its padding only: the span that was read is
                // not the recording's. Give the recording's, from one pass over the file.
                if let Some((t0, t1)) = recording_span(&self.recording, &layout) {
                    let slack = 0.5 * rec.dt_s;
                    if a < t0 - slack || b > t1 + slack {
                        anyhow::bail!(
                            "--window {a}..{b}: expected a window FROM..TO inside the recording's \
                             {} s (its first and last sample; a window reaching past an end would \
                             compare fewer periods than asked for)",
                            field_io::forces::span_inside(t0, t1)
                        );
                    }
                }
                return Err(anyhow::Error::new(e).context(format!("--window {a}..{b}")));
            }
        };
        window
            .validate()
            .with_context(|| format!("--window {a}..{b}"))?;
        // Below the minimum the forces are still compared (the figures of agreement mean what
        // they say on a short window); the modes are not, and a warning says why (exit 3).
        let mut warnings = warnings;
        let periods = window.periods();
        if periods < MIN_CLASSIFIED_PERIODS {
            warnings.push(format!(
                "--window {a}..{b}: {} exciter periods, too short to classify the measured mode \
                 ({} or more are needed): the modes are not compared; the figures of agreement \
                 cover the window",
                num((periods * 10.0).round() / 10.0),
                num(MIN_CLASSIFIED_PERIODS)
            ));
        }
        let name = file_name(&self.recording);
        let pitch = forces
            .pitch_window(a, b, &layout)
            .map_err(|e| e.to_string());
        Ok(Measured {
            window,
            pitch,
            has_load_cell: layout.load_cell.is_some(),
            layout,
            name,
            offset_deg: forces.exciter.offset_deg,
            warnings,
            notes,
        })
    }
}

/// The recording's first and last sample time where every signal has begun and not yet ended
/// (the span of a full read's time axis), from [`field_io::survey`]; `None` when it cannot tell.
fn recording_span(rec: &Path, layout: &Layout) -> Option<(f64, f64)> {
    let sv = field_io::survey(rec, layout).ok()?;
    let live = sv.signals.iter().filter(|c| c.samples > 0);
    let first = live
        .clone()
        .map(|c| c.first_s)
        .fold(f64::NEG_INFINITY, f64::max);
    let last = live.map(|c| c.last_s).fold(f64::INFINITY, f64::min);
    (first.is_finite() && last.is_finite() && first < last).then_some((first, last))
}

/// The file name of a path, for messages.
pub(crate) fn file_name(p: &Path) -> String {
    p.file_name().map_or_else(
        || p.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}

/// Parses `FROM..TO` (seconds) into an increasing pair.
pub(crate) fn parse_window(text: &str) -> Result<(f64, f64), String> {
    let (a, b) = text
        .split_once("..")
        .ok_or_else(|| format!("`{text}`: expected FROM..TO in seconds, e.g. 12.0..12.3"))?;
    let num = |s: &str| -> Result<f64, String> {
        s.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("`{text}`: `{s}` is not a time in seconds (e.g. 12.0..12.3)"))
    };
    let (a, b) = (num(a)?, num(b)?);
    if a >= b {
        return Err(format!(
            "`{text}`: FROM must come before TO (e.g. 12.0..12.3)"
        ));
    }
    Ok((a, b))
}

/// Reads the sensor layout at `path`; the error names `--layout` and where the format is described.
pub(crate) fn load_layout(path: &Path) -> anyhow::Result<Layout> {
    Layout::from_file(path).with_context(|| {
        format!(
            "--layout {}: not a usable sensor layout (see docs/field-io.md and layouts/*.toml)",
            path.display()
        )
    })
}

/// Reads the recording, only `read`'s window (plus padding) when it has one.
pub(crate) fn open_recording(
    rec: &Path,
    layout: &Layout,
    layout_path: &Path,
    read: &ReadOptions,
) -> anyhow::Result<Recording> {
    field_io::open_with(rec, layout, read).with_context(|| {
        let window = match read.window_s {
            Some((a, b)) => format!(" in --window {a}..{b}"),
            None => String::new(),
        };
        format!(
            "reading `{}`{window} with the layout `{}` (run `compactor field inspect {}` to see \
             its columns or topics and its span)",
            rec.display(),
            layout_path.display(),
            rec.display()
        )
    })
}

/// What [`clip_warning`] says the forces make of a clipped sample.
pub(crate) const CLIPS_IN_FORCES: &str =
    "the accelerations and F_b are wrong where every sensor clips";

/// The warnings on the samples of `recording` that a command uses: a truncated file, clipped
/// and implausible samples, of the plate's sensors only when `plate_only` (`field orbit`);
/// `clipped` says what the command makes of a clipped sample (e.g. [`CLIPS_IN_FORCES`]).
pub(crate) fn reading_warnings(
    recording: &Recording,
    plate_only: bool,
    clipped: &str,
) -> Vec<String> {
    let plate: Vec<&str> = recording
        .layout
        .accelerometers_on(field_io::layout::Part::Plate)
        .map(|a| a.name.as_str())
        .collect();
    // A signal is `SENSOR.axis`.
    let used = |name: &str| !plate_only || plate.contains(&name.split('.').next().unwrap_or(name));
    let mut warnings: Vec<String> = recording
        .truncated
        .iter()
        .map(|t| truncation_warning(&recording.origin, t))
        .collect();
    warnings.extend(
        recording
            .clipping()
            .iter()
            .filter(|c| used(&c.name))
            .map(|c| {
                clip_warning(
                    &recording.origin,
                    (&c.name, &c.source),
                    c.samples,
                    c.range_si,
                    clipped,
                )
            }),
    );
    warnings.extend(
        recording
            .implausible()
            .iter()
            .filter(|p| used(&p.name))
            .map(|p| {
                implausible_warning(
                    &recording.origin,
                    &p.name,
                    &p.source,
                    (p.beyond, p.spikes),
                    p.first_t_s,
                    p.largest_si,
                    p.bound_si,
                    p.from_range,
                )
            }),
    );
    warnings
}

/// Reads `rec` (as `read` says) and reconstructs its forces; also the warnings to print (a
/// truncated file, clipped and implausible samples).
pub(crate) fn reconstruct(
    rec: &Path,
    layout: &Layout,
    layout_path: &Path,
    read: &ReadOptions,
    opts: &ForceOptions,
) -> anyhow::Result<(Recording, Forces, Vec<String>)> {
    let recording = open_recording(rec, layout, layout_path, read)?;
    let mut warnings = reading_warnings(&recording, false, CLIPS_IN_FORCES);
    let forces = recording.forces(opts).map_err(|e| {
        let what = match (&e, opts.lowpass_hz) {
            (field_io::Error::Option { option, .. }, Some(lp)) if option == "lowpass_hz" => {
                format!("--lowpass {lp}: refused for `{}`", rec.display())
            }
            _ => format!("reconstructing the forces of `{}`", rec.display()),
        };
        anyhow::Error::new(e).context(what)
    })?;
    if let Some(scale) = &forces.time_scale {
        warnings.push(format!("{}: {scale}", recording.origin));
    }
    Ok((recording, forces, warnings))
}

/// Notes on what the forces of `rec` rest on beyond its samples: the hold-down taken by default
/// (no load cell, no `machine.added_mass_kg`: [`Layout::hold_down_note`]) and the gaps in the
/// signals' times ([`gap_note`]).
pub(crate) fn reading_notes(rec: &Recording) -> Vec<String> {
    let mut notes: Vec<String> = rec.layout.hold_down_note().into_iter().collect();
    notes.extend(gap_note(rec, GAPS_IN_FORCES));
    notes
}

/// Gaps shown in a note, at most.
const GAPS_LISTED: usize = 5;

/// What [`gap_note`] says the forces (`field forces`, `compare`, `fit`) make of a gap.
pub(crate) const GAPS_IN_FORCES: &str =
    "the signals are not bridged there (F_b and the accelerations \
     are empty; exciter pulses across a gap are interpolated)";

/// What [`gap_note`] says `field orbit` makes of a gap.
pub(crate) const GAPS_IN_ORBITS: &str =
    "the displacements are empty there; for the integration the \
     accelerations are bridged by a straight line, so the displacements beside a gap are less \
     certain than elsewhere";

/// The gaps in the signals' times (`Recording::time_gaps`): how many, where, how long, in
/// which signals, and `consequence` (what the command makes of a gap, e.g.
/// [`GAPS_IN_FORCES`]); `None` without one.
pub(crate) fn gap_note(rec: &Recording, consequence: &str) -> Option<String> {
    let gaps = &rec.time_gaps;
    if gaps.is_empty() {
        return None;
    }
    let csv = rec.layout.source == field_io::SourceKind::Csv;
    let list: Vec<String> = gaps
        .iter()
        .take(GAPS_LISTED)
        .map(|g| {
            let signals = if g.all_signals {
                String::new()
            } else {
                format!(", in {}", g.sources.join(", "))
            };
            format!(
                "t = {} .. {} s ({} ms, {} missing{signals})",
                num(g.from_s),
                num(g.to_s),
                num(((g.to_s - g.from_s) * 1e4).round() / 10.0),
                plural(g.missing, "sample")
            )
        })
        .collect();
    let more = if gaps.len() > GAPS_LISTED {
        format!(", and {} more", gaps.len() - GAPS_LISTED)
    } else {
        String::new()
    };
    let whose = if gaps.iter().all(|g| g.all_signals) {
        if csv {
            " in the time column"
        } else {
            " in every signal"
        }
    } else {
        ""
    };
    Some(format!(
        "{}: {} {}{whose} (intervals over {} times the sample interval): {}{more}; {consequence}",
        rec.origin,
        gaps.len(),
        if gaps.len() == 1 {
            "time gap"
        } else {
            "time gaps"
        },
        field_io::recording::GAP_FACTOR,
        list.join(", ")
    ))
}

/// The warning for a recording that stops before its end (read up to its last complete record),
/// or whose reading stopped at a damaged record; one whose data section was read in full (a cut
/// or damaged summary, a cut closing magic) says so itself.
pub(crate) fn truncation_warning(file: &str, t: &field_io::Truncation) -> String {
    if t.data_complete {
        format!("{file}: {t}")
    } else {
        format!("{file}: {t}; the results cover only what was read")
    }
}

/// The warning for implausible samples (beyond the bound, single-sample spikes).
#[allow(clippy::too_many_arguments)]
pub(crate) fn implausible_warning(
    file: &str,
    name: &str,
    source: &str,
    (beyond, spikes): (usize, usize),
    first_t_s: f64,
    largest_si: f64,
    bound_si: f64,
    from_range: bool,
) -> String {
    let g = |v: f64| num((v / Unit::G.si_factor() * 10.0).round() / 10.0);
    let bound = if from_range {
        format!(
            "the sensor's range_g (±{} g)",
            g(bound_si / field_io::plausible::RANGE_MARGIN)
        )
    } else {
        format!("the {} g a plate can do", g(bound_si))
    };
    let mut what = Vec::new();
    if beyond > 0 {
        what.push(format!("{} beyond {bound}", plural(beyond, "sample")));
    }
    if spikes > 0 {
        what.push(plural(spikes, "single-sample spike"));
    }
    format!(
        "{file}: `{name}` ({source}): {} (the first at t = {} s, the largest {} g): implausible, \
         left out of the plane fit and the offsets like gaps (see docs/field-io.md, \
         \"Implausible samples\")",
        what.join(" and "),
        num(first_t_s),
        g(largest_si)
    )
}

/// The warning for samples at a sensor's stated range; `consequence` is what the command
/// makes of them (e.g. [`CLIPS_IN_FORCES`]).
pub(crate) fn clip_warning(
    file: &str,
    (name, source): (&str, &str),
    samples: usize,
    range_si: f64,
    consequence: &str,
) -> String {
    format!(
        "{file}: {} of `{name}` ({source}) within 0.5 % of the sensor's ±{} g range (the \
         layout's range_g): clipped, left out of the plane fit there ({consequence})",
        plural(samples, "sample"),
        num(range_si / Unit::G.si_factor())
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn windows_parse_and_errors_say_the_form() {
        assert_eq!(parse_window("12.0..12.3").unwrap(), (12.0, 12.3));
        assert_eq!(parse_window(" 2 .. 2.5").unwrap(), (2.0, 2.5));
        assert!(parse_window("12.3..12.0")
            .unwrap_err()
            .contains("FROM must come before TO"));
        assert!(parse_window("12.0-12.3").unwrap_err().contains("FROM..TO"));
        assert!(parse_window("a..1").unwrap_err().contains("`a`"));
    }
}
