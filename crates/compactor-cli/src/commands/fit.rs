//! `compactor fit REC --layout L --window A..B --scenario S --out DIR`: soil parameters that make
//! the simulated `F_b` match a measured window ([`compactor_core::fit`]), the fitted scenario as
//! TOML, and the overlay.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::{bail, Context as _};
use clap::Args;
use compactor_core::fit::{fit, fit_rocking, FitOptions, FitParam, FitProgress, FitResult};
use compactor_core::scenario::rocking::ValueSource;
use compactor_core::Scenario;
use serde::Serialize;

use crate::commands::compare::{
    check_replaced_inputs, compare_options, comparison_report, pitch_report, render_comparison,
    rocking_pitch, scenario_toml, warn_inputs, RockingJson,
};
use crate::context::Context;
use crate::export;
use crate::inputs::Inputs;
use crate::numfmt::{num, plural};
use crate::output::OutputSet;
use crate::recording_arg::{file_name, Measured, MeasuredArgs};
use crate::scenario_arg::{finite_f64, PointArgs, ScenarioArgs};

/// Examples shown under `compactor fit --help`.
pub(crate) const AFTER_HELP: &str = "\
Examples:
  compactor fit runs/demo/rec.csv --layout runs/demo/rec.toml --window 5.0..5.4 --scenario frame1 --out runs/demo/fit
  compactor fit rec.csv --layout rec.toml --window 5.0..5.4 --scenario frame1 --params k_e,c_e,k_p,phase --set k_e=6e7 --out fit

The start is the scenario (with --set overrides) at the measured frequency and load (--freq is
refused; --m-a only takes effect with --scenario-load). Writes fitted.toml (a scenario:
--scenario fitted.toml simulates it; a fit started from it goes to another --out, as no file a
command reads is replaced; fit_reproduced = false and a name ending in -fit-not-reproduced mark
a fit that did not reproduce the window), fit.json (estimates with standard
errors, their correlations, every start, the comparison of the fitted model), fit.csv and
fit.png/svg (the overlay, as compare.png). Exit status 3 when the fitted model does not reproduce
the window (other mode, or RMS error above --reproduced-rms): the report says which.
With --model rocking the pitch joins the residual, --params may name the exciter's lever arms
x_e and h_e (within 0.1 m of the start), fitted.toml gets model = \"rocking\" and the fitted
lever arms, and the pitch and the rows are compared as in `compactor compare --model rocking`:
  compactor fit rock.csv --layout rock.toml --window 2.0..2.3 --scenario frame1 --model rocking --params x_e,h_e,phase --out fit";

/// Arguments of `compactor fit`.
#[derive(Debug, Clone, Args)]
pub(crate) struct FitArgs {
    /// The measurement.
    #[command(flatten)]
    pub(crate) measured: MeasuredArgs,
    /// The start: a scenario and overrides.
    #[command(flatten)]
    pub(crate) scenario: ScenarioArgs,
    /// The operating point, when not the scenario's.
    #[command(flatten)]
    pub(crate) point: PointArgs,
    /// Output directory (created if needed).
    #[arg(long, value_name = "DIR")]
    pub(crate) out: PathBuf,
    /// Parameters to fit, comma separated: k_e, c_e, k_p, m_a, phase (the exciter-angle offset),
    /// and on the rocking model x_e, h_e (the exciter's lever arms).
    #[arg(long, value_name = "LIST", default_value = "k_e,c_e,k_p")]
    pub(crate) params: String,
    /// Starts: the scenario's values and this many minus one spread around them.
    #[arg(long, value_name = "N", default_value_t = 4)]
    pub(crate) starts: usize,
    /// Stiffness and damping stay within this factor of their start, either side.
    #[arg(long = "bound-factor", value_name = "X", default_value_t = 5.0, value_parser = finite_f64)]
    pub(crate) bound_factor: f64,
    /// The fit reproduces the window when the modes agree and the RMS error of F_b is below
    /// this share of the measured peak.
    #[arg(long = "reproduced-rms", value_name = "SHARE", default_value_t = 0.10, value_parser = finite_f64)]
    pub(crate) reproduced_rms: f64,
}

/// The `compactor fit` command that makes the same fit, for the fitted scenario's `source`:
/// every option that changes the result, the overrides as `--set key=value` (`--freq` and
/// `--m-a` as the keys they set), arguments quoted for a POSIX shell. `--scenario` and
/// `--params` are always written; `--starts`, `--bound-factor` and `--reproduced-rms` only
/// when not at their defaults; `--out` never (the line makes the fit, where is the user's
/// choice: add `--out DIR` to run it).
pub(crate) fn command_line(args: &FitArgs) -> String {
    let m = &args.measured;
    let recording = m.recording.display().to_string();
    // A relative path starting with `-` would be read as an option.
    let recording = if recording.starts_with('-') {
        format!("./{recording}")
    } else {
        recording
    };
    let mut words = vec![
        "compactor".to_string(),
        "fit".into(),
        shell_word(&recording),
        "--layout".into(),
        shell_word(&m.layout.display().to_string()),
        "--window".into(),
        format!("{}..{}", m.window.0, m.window.1),
    ];
    if let Some(deg) = m.offset_deg {
        words.push(format!("--offset-deg={deg}"));
    }
    if m.scenario_load {
        words.push("--scenario-load".into());
    }
    words.push("--scenario".into());
    words.push(shell_word(args.scenario.spec()));
    for kv in args.scenario.override_strings(&args.point) {
        words.push("--set".into());
        words.push(shell_word(&kv));
    }
    words.push("--params".into());
    words.push(shell_word(&args.params));
    if args.starts != 4 {
        words.push(format!("--starts {}", args.starts));
    }
    if args.bound_factor != 5.0 {
        words.push(format!("--bound-factor {}", args.bound_factor));
    }
    if args.reproduced_rms != 0.10 {
        words.push(format!("--reproduced-rms {}", args.reproduced_rms));
    }
    words.join(" ")
}

/// `text` as one word for a POSIX shell: as it is when it holds only characters no shell
/// treats specially, else in single quotes (a quote inside as `'\''`).
fn shell_word(text: &str) -> String {
    let plain = !text.is_empty()
        && text
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "_-+=.,:/@%".contains(c));
    if plain {
        text.to_string()
    } else {
        format!("'{}'", text.replace('\'', "'\\''"))
    }
}

/// Parses `--params`.
pub(crate) fn parse_params(list: &str) -> anyhow::Result<Vec<FitParam>> {
    let mut out = Vec::new();
    for name in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let Ok(p) = name.parse::<FitParam>() else {
            bail!(
                "--params: unknown parameter `{name}`; expected a comma-separated list of \
                 k_e, c_e, k_p, m_a, phase, x_e, h_e"
            );
        };
        out.push(p);
    }
    if out.is_empty() {
        bail!("--params: empty; expected e.g. --params k_e,c_e,k_p");
    }
    Ok(out)
}

/// Runs `compactor fit`.
pub(crate) fn run(args: &FitArgs, ctx: &mut Context) -> anyhow::Result<()> {
    let params = parse_params(&args.params)?;
    if args.starts == 0 || args.starts > 64 {
        bail!("--starts {}: expected 1 to 64", args.starts);
    }
    if args.bound_factor <= 1.0 {
        bail!(
            "--bound-factor {}: expected a factor above 1, e.g. 5",
            args.bound_factor
        );
    }
    if !(args.reproduced_rms > 0.0 && args.reproduced_rms < 1.0) {
        bail!(
            "--reproduced-rms {}: expected a share between 0 and 1, e.g. 0.1",
            args.reproduced_rms
        );
    }
    // Before anything is read: no output may replace the recording, its layout or the scenario
    // (a fit started from an earlier fit's fitted.toml goes to another --out).
    let out_dir = Inputs::new()
        .recording(&args.measured.recording, &args.measured.layout)
        .scenario(args.scenario.spec())
        .check_dir("--out", &args.out, |n| {
            matches!(
                n,
                "fitted.toml" | "fit.json" | "fit.csv" | "fit.png" | "fit.svg"
            )
        })?;
    let reading = crate::progress::spinner(
        &format!("reading {}", args.measured.recording.display()),
        ctx.global().quiet,
    );
    let m = args.measured.load();
    reading.finish_and_clear();
    let m = m?;
    let s = args.scenario.resolve_any_model(&args.point)?;
    let pitch = rocking_pitch(&s, &m, &args.measured)?;
    if let (None, Some(p)) = (pitch, params.iter().find(|p| p.is_geometry())) {
        bail!(
            "--params {p}: a lever arm of the rocking model; add --model rocking to fit it (the \
             vertical model has no pitch)"
        );
    }
    args.scenario.announce(
        ctx,
        &args.point,
        &s,
        &crate::commands::compare::measured_keys(&args.measured),
    );
    let given = (&args.scenario, &args.point);
    check_replaced_inputs(ctx, "fit", given, &args.measured, &m, &s)?;
    warn_inputs(ctx, &s, &m);
    let set = OutputSet::begin_checked(&out_dir)?;
    let out = set.dir();
    let opts = FitOptions {
        params,
        starts: args.starts,
        bound_factor: args.bound_factor,
        reproduced_rms_rel: args.reproduced_rms,
        compare: compare_options(&args.measured),
        ..FitOptions::default()
    };
    let bar = crate::progress::bar_with_message(opts.starts as u64, "starts", ctx.global().quiet);
    let tell = |p: &FitProgress| {
        bar.set_position(p.starts_done as u64);
        bar.set_message(format!("{} simulations", p.evaluations));
    };
    let r = match pitch {
        Some(pw) => fit_rocking(&s.params, &s.rocking.geometry, &m.window, pw, &opts, tell)
            .map(|x| (x.fit, Some(x.comparison))),
        None => fit(&s.params, &m.window, &opts, tell).map(|r| (r, None)),
    };
    bar.finish_and_clear();
    let (r, rc) = r.context("fitting the model to the window")?;
    let beside = rc.as_ref().zip(pitch).map(|(rc, pw)| (pw, &rc.aligned));
    let (a, b) = args.measured.window;
    let title = format!(
        "{}: measured vs fitted model, t = {}..{} s",
        m.name,
        num(a),
        num(b)
    );
    let mut files = render_comparison("fit", &m.window, &r.comparison, beside, &title)?;
    // A failed fit's scenario says so in its name too, which every scenario line shows.
    let name = if r.reproduced {
        format!("{}-fit", s.name)
    } else {
        format!("{}-fit-not-reproduced", s.name)
    };
    let toml = scenario_toml(
        &r.params,
        &name,
        &format!("Fitted to {} over {a}..{b} s: {}", m.name, r.verdict),
        &command_line(args),
        r.reproduced,
    );
    let toml = if r.estimates.iter().any(|e| e.param == FitParam::PhaseOffset) {
        format!(
            "# The fit also found an exciter-angle offset of {:.4} rad ({:.2} deg): the simulation was\n\
             # aligned to the measured angle plus it. A scenario has no place for it; check the\n\
             # ring offset of the layout (or --offset-deg) instead.\n{toml}",
            r.phase_offset_rad,
            r.phase_offset_rad.to_degrees()
        )
    } else {
        toml
    };
    let toml = match &rc {
        Some(rc) => rocking_toml(&toml, &s, &r, &rc.geometry),
        None => toml,
    };
    files.push(export::file("fitted.toml", toml));
    let json = FitJson {
        recording: args.measured.recording.display().to_string(),
        window_s: args.measured.window,
        start_scenario: &s.name,
        result: &r,
        rocking: rc
            .as_ref()
            .zip(pitch)
            .map(|(rc, pw)| RockingJson::new(rc, &s, pw)),
    };
    files.push(export::json("fit.json", &json)?);
    out.write_files(&files)?;
    let out = set.path().to_path_buf();
    set.commit()?;
    ctx.out.write_all(fit_report(&m, &r).as_bytes())?;
    ctx.out
        .write_all(comparison_report(&m, &r.comparison, args.measured.window).as_bytes())?;
    if let Some(rc) = &rc {
        ctx.out
            .write_all(pitch_report(&rc.agreement, &s).as_bytes())?;
    }
    writeln!(
        ctx.out,
        "wrote {0}/fitted.toml, {0}/fit.json, {0}/fit.csv, {0}/fit.png, {0}/fit.svg",
        out.display()
    )?;
    if !r.reproduced {
        ctx.warn(format!(
            "{}: {} (window {a}..{b} s of {})",
            file_name(&args.measured.recording),
            r.verdict,
            m.name
        ));
    }
    Ok(())
}

#[derive(Serialize)]
struct FitJson<'a> {
    recording: String,
    window_s: (f64, f64),
    start_scenario: &'a str,
    result: &'a FitResult,
    /// The rocking model's geometry and the pitch's agreement; absent on the vertical model.
    #[serde(skip_serializing_if = "Option::is_none")]
    rocking: Option<RockingJson<'a>>,
}

/// The fitted scenario `toml` on the rocking model: `model = "rocking"` and a `[rocking]` table
/// with the fitted lever arms and the start's own geometry values (the assumed ones stay
/// assumed).
fn rocking_toml(
    toml: &str,
    s: &Scenario,
    r: &FitResult,
    g: &compactor_core::model::rocking::RockingGeometry,
) -> String {
    let mut table = String::from("\n[rocking]\n");
    for (key, text, source) in s.rocking.values() {
        let fitted = |p: FitParam| r.estimates.iter().any(|e| e.param == p);
        let fitted = match key {
            "exciter_ahead_m" if fitted(FitParam::ExciterAhead) => Some(g.exciter_ahead_m),
            "exciter_above_m" if fitted(FitParam::ExciterAbove) => Some(g.exciter_above_m),
            _ => None,
        };
        match (fitted, source) {
            (Some(v), _) => {
                let _ = writeln!(table, "{key} = {v:?}");
            }
            (None, ValueSource::Scenario) if key == "sense" => {
                let _ = writeln!(table, "{key} = {text:?}");
            }
            (None, ValueSource::Scenario) => {
                let _ = writeln!(table, "{key} = {text}");
            }
            (None, ValueSource::Assumed) => {}
        }
    }
    format!("model = \"rocking\"\n{toml}{table}")
}

fn fit_report(m: &Measured, r: &FitResult) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "{}: {}", m.name, r.verdict);
    let _ = writeln!(
        s,
        "  {:<13} {:>13} {:>13} {:>11} {:>13}",
        "parameter", "start", "fitted", "std error", "unit"
    );
    for e in &r.estimates {
        // Relative errors for the positive parameters; absolute ones for m_a (may be 0) and the
        // angle offset (near 0).
        let (start, value, err) = match e.param {
            FitParam::AddedMass => (
                format!("{:.1}", e.start),
                format!("{:.1}", e.value),
                format!("{:.1} kg", e.std_error),
            ),
            FitParam::PhaseOffset => (
                format!("{:.4}", e.start),
                format!("{:.4}", e.value),
                format!("{:.4} rad", e.std_error),
            ),
            _ => (
                format!("{:.4e}", e.start),
                format!("{:.4e}", e.value),
                format!(
                    "{:.2}%",
                    100.0 * e.std_error / e.value.abs().max(f64::MIN_POSITIVE)
                ),
            ),
        };
        let _ = writeln!(
            s,
            "  {:<13} {start:>13} {value:>13} {err:>11} {:>13}{}",
            e.name,
            e.unit,
            if e.at_bound { "  AT BOUND" } else { "" }
        );
    }
    if r.estimates.len() > 1 {
        let worst = r
            .correlation
            .iter()
            .enumerate()
            .flat_map(|(i, row)| {
                row.iter()
                    .enumerate()
                    .skip(i + 1)
                    .map(move |(j, c)| (i, j, *c))
            })
            .max_by(|a, b| a.2.abs().total_cmp(&b.2.abs()));
        if let Some((i, j, c)) = worst {
            let _ = writeln!(
                s,
                "  strongest correlation: {} with {} ({c:+.2})",
                r.estimates[i].name, r.estimates[j].name
            );
        }
    }
    let _ = writeln!(
        s,
        "  {}, {}, {}; errors inflated x{:.1} for correlated residuals",
        plural(r.starts.len(), "start"),
        plural(r.evaluations, "simulation"),
        plural(r.samples, "sample"),
        r.noise_inflation
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn params_parse_and_errors_name_the_expected_list() {
        assert_eq!(
            parse_params("k_e, c_e,k_p,phase").unwrap(),
            vec![
                FitParam::SoilStiffness,
                FitParam::SoilDamping,
                FitParam::PlasticStiffness,
                FitParam::PhaseOffset
            ]
        );
        let e = parse_params("k_e,G").unwrap_err().to_string();
        assert!(e.contains("unknown parameter `G`") && e.contains("k_e, c_e, k_p, m_a, phase"));
        assert!(parse_params(" , ").is_err());
    }

    #[derive(clap::Parser)]
    struct Fit {
        #[command(flatten)]
        args: FitArgs,
    }

    fn source_of(argv: &[&str]) -> String {
        use clap::Parser as _;
        let fit = Fit::try_parse_from(std::iter::once("fit").chain(argv.iter().copied()));
        command_line(&fit.unwrap().args)
    }

    #[test]
    fn the_source_line_repeats_every_option_that_changes_the_fit() {
        let line = source_of(&[
            "my run.csv",
            "--layout",
            "l.toml",
            "--window",
            "-0.5..2",
            "--offset-deg",
            "-3",
            "--scenario",
            "frame3",
            "--set",
            "k_e=6.86e7",
            "--m-a",
            "250",
            "--starts",
            "2",
            "--out",
            "o",
        ]);
        assert_eq!(
            line,
            "compactor fit 'my run.csv' --layout l.toml --window -0.5..2 --offset-deg=-3 \
             --scenario frame3 --set k_e=6.86e7 --set load.added_mass_kg=250.0 --params \
             k_e,c_e,k_p --starts 2"
        );
        let words = ["r.csv", "--layout", "l", "--window", "1..2", "--out", "o"];
        assert_eq!(
            source_of(&words),
            "compactor fit r.csv --layout l --window 1..2 --scenario frame1 --params k_e,c_e,k_p"
        );
        // Split by a real shell and parsed again (with an --out), the line gives itself.
        let odd = [
            "--layout",
            "a b/l.toml",
            "--window",
            "-1..2",
            "--set",
            "name=a \"b\"",
            "--bound-factor",
            "3",
            "--out",
            "o",
            "--",
            "-it's $HOME.csv",
        ];
        let line = source_of(&odd);
        assert!(
            line.starts_with("compactor fit './-it'\\''s $HOME.csv' "),
            "{line}"
        );
        let split = std::process::Command::new("sh")
            .arg("-c")
            .arg(format!(
                "printf '%s\\0' {}",
                line.strip_prefix("compactor fit ").unwrap()
            ))
            .output()
            .unwrap();
        let split = String::from_utf8(split.stdout).unwrap();
        let mut again: Vec<&str> = split.trim_end_matches('\0').split('\0').collect();
        again.extend(["--out", "o"]);
        assert_eq!(source_of(&again), line);
        assert_eq!(shell_word("it's"), "'it'\\''s'");
        assert_eq!(shell_word(""), "''");
    }
}
