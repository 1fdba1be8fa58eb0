//! `compactor compare REC --layout L --window A..B --scenario S --out DIR`: the model against a
//! measured window (the paper's Figures 4–6 a).
//!
//! The measured side comes from field-io (forces of the recording, cut to the window as a
//! [`FieldWindow`]); the simulation, the alignment and the figures of agreement are
//! [`compactor_core::compare`]'s. This module reads the arguments, formats the report and draws
//! the two-panel picture; [`fit`](super::fit) reuses the renderers. The measured side's arguments
//! and its reconstruction are [`recording_arg`](crate::recording_arg)'s ([`MeasuredArgs`]).

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::{bail, Context as _};
use clap::Args;
use compactor_core::compare::{
    compare, compare_rocking, model_params, AlignedPitch, CompareOptions, Comparison, FieldWindow,
    PitchAgreement, PitchWindow, RockingComparison,
};
use compactor_core::model::rocking::RockingGeometry;
use compactor_core::scenario::rocking::ModelKind;
use compactor_core::{ModelParams, Scenario, GRAVITY_M_S2};
use serde::Serialize;

use crate::context::Context;
use crate::export;
use crate::inputs;
use crate::numfmt::{num, plural};
use crate::output::OutputSet;
use crate::plot::{Figure, LinePlot, Panel, Series, PALETTE};
use crate::recording_arg::{Measured, MeasuredArgs};
use crate::scenario_arg::{override_setting, Overrides, PointArgs, ScenarioArgs};

/// Examples shown under `compactor compare --help`.
pub(crate) const AFTER_HELP: &str = "\
Examples:
  compactor synth --scenario frame1 --m-a 250 --seconds 6 --format csv --out runs/demo/rec.csv
  compactor compare runs/demo/rec.csv --layout runs/demo/rec.toml --window 5.0..5.3 --scenario frame1 --out runs/demo/compare

The model runs with the measured exciter frequency (the window's mean; --freq is refused) and
the measured load (the load cell's mean, as m_a = F / g; the layout's m_a without a load cell;
--scenario-load keeps the scenario's, and --m-a only takes effect with it) to its steady state,
and is aligned to the measured exciter angle. Writes compare.csv (t_s, angle_rad, sim_t_s,
F_ex_field_N, F_ex_sim_N, F_ex_delta_N, F_b_field_N, F_b_sim_N, F_b_delta_N), compare.json (inputs,
modes, figures of agreement) and compare.png/svg (above: F_b of both; below: F_ex of both and
their delta, which checks the frequency input). The report gives: mode of each and whether they
agree, peak F_b error, impact-time offset (ms), RMS error of F_b over the window, correlation.
With --model rocking the plate's pitch acceleration (front up) and the vertical acceleration of
its front and rear sensor rows are compared too: six more columns (pitch_acc_field_rad_s2,
pitch_acc_sim_rad_s2, front_acc_field_m_s2, front_acc_sim_m_s2, rear_acc_field_m_s2,
rear_acc_sim_m_s2), two more panels, and their agreement in the report and compare.json.";

/// Arguments of `compactor compare`.
#[derive(Debug, Clone, Args)]
pub(crate) struct CompareArgs {
    /// The measurement.
    #[command(flatten)]
    pub(crate) measured: MeasuredArgs,
    /// The model.
    #[command(flatten)]
    pub(crate) scenario: ScenarioArgs,
    /// The operating point, when not the scenario's.
    #[command(flatten)]
    pub(crate) point: PointArgs,
    /// Output directory (created if needed).
    #[arg(long, value_name = "DIR")]
    pub(crate) out: PathBuf,
}

/// The scenario keys a comparison takes from the measurement: the exciter frequency, and the
/// load unless `--scenario-load`.
pub(crate) fn measured_keys(m: &MeasuredArgs) -> Vec<&'static str> {
    let mut keys = vec!["exciter.freq_hz"];
    if !m.scenario_load {
        keys.push("load.added_mass_kg");
    }
    keys
}

/// Options from the arguments.
pub(crate) fn compare_options(m: &MeasuredArgs) -> CompareOptions {
    CompareOptions {
        measured_load: !m.scenario_load,
        ..CompareOptions::default()
    }
}

/// The override among `o` that set scenario key `key` last, as the user typed it: the
/// convenience flag `flag` (applied after every `--set`) when given, else the last `--set`
/// whose key names `key` (a paper symbol or the dotted key).
fn given_override(o: &Overrides, flag: (&str, Option<f64>, &str), key: &str) -> Option<String> {
    if let (name, Some(v), unit) = flag {
        return Some(format!("{name} {} {unit}", num(v)));
    }
    override_setting(&o.set, key).map(|kv| format!("--set {kv}"))
}

/// The inputs the user gave that the recording's measured ones replace: refuses a frequency
/// (`--freq`, `--set f=...`: the model always runs at the window's measured mean, whatever it
/// is given), and warns once of a load (`--m-a`, `--set m_a=...`) that the measured hold-down
/// replaces, naming `--scenario-load`, which keeps it. `command` names the command; `given` are
/// the model's flags.
pub(crate) fn check_replaced_inputs(
    ctx: &mut Context,
    command: &str,
    given: (&ScenarioArgs, &PointArgs),
    m: &MeasuredArgs,
    measured: &Measured,
    s: &Scenario,
) -> anyhow::Result<()> {
    let (a, point) = given;
    let o = &a.overrides;
    let used = model_params(&s.params, &measured.window, &compare_options(m));
    if let Some(given) = given_override(o, ("--freq", point.freq, "Hz"), "exciter.freq_hz") {
        bail!(
            "{given}: `{command}` always runs the model at the recording's exciter frequency \
             (here {} Hz, the mean over --window {}..{} s), so a frequency given cannot take \
             effect; leave it out (to run the scenario at another frequency, `compactor \
             simulate --scenario {} --freq HZ`)",
            num((used.exciter.freq_hz * 100.0).round() / 100.0),
            num(m.window.0),
            num(m.window.1),
            a.spec()
        );
    }
    let replaced = !m.scenario_load && measured.window.hold_down_n.is_some();
    if let (true, Some(given)) = (
        replaced,
        given_override(o, ("--m-a", point.m_a, "kg"), "load.added_mass_kg"),
    ) {
        let from = if measured.has_load_cell {
            "the load cell's mean over the window"
        } else {
            "the layout's machine.added_mass_kg, without a load cell"
        };
        ctx.warn(format!(
            "{given}: not used; `{command}` takes the load from the recording, m_a = {} kg \
             ({from}); add --scenario-load to simulate with the value given",
            num((used.load.added_mass_kg * 10.0).round() / 10.0)
        ));
    }
    Ok(())
}

/// Warns about clipped sensors, and when the scenario's machine is not the layout's (the forces
/// were reconstructed with the layout's masses and eccentric); notes what the reconstruction
/// assumed (a default hold-down, gaps).
pub(crate) fn warn_inputs(ctx: &mut Context, s: &Scenario, m: &Measured) {
    for n in &m.notes {
        ctx.note(n);
    }
    for w in &m.warnings {
        ctx.warn(w);
    }
    if s.params.machine != m.layout.machine {
        ctx.warn(format!(
            "the scenario `{}` has another machine than the layout `{}` (masses, eccentric or \
             buffers differ): the measured F_b was reconstructed with the layout's",
            s.name, m.name
        ));
    }
}

/// Runs `compactor compare`.
pub(crate) fn run(args: &CompareArgs, ctx: &mut Context) -> anyhow::Result<()> {
    // Before anything is read: no output may replace the recording, its layout or the scenario.
    let out_dir = inputs::Inputs::new()
        .recording(&args.measured.recording, &args.measured.layout)
        .scenario(args.scenario.spec())
        .check_dir("--out", &args.out, |n| {
            matches!(
                n,
                "compare.csv" | "compare.json" | "compare.png" | "compare.svg"
            )
        })?;
    let quiet = ctx.global().quiet;
    let reading = crate::progress::spinner(
        &format!("reading {}", args.measured.recording.display()),
        quiet,
    );
    let m = args.measured.load();
    reading.finish_and_clear();
    let m = m?;
    let s = args.scenario.resolve_any_model(&args.point)?;
    args.scenario
        .announce(ctx, &args.point, &s, &measured_keys(&args.measured));
    let pitch = rocking_pitch(&s, &m, &args.measured)?;
    let given = (&args.scenario, &args.point);
    check_replaced_inputs(ctx, "compare", given, &args.measured, &m, &s)?;
    warn_inputs(ctx, &s, &m);
    let set = OutputSet::begin_checked(&out_dir)?;
    let out = set.dir();
    let opts = compare_options(&args.measured);
    let running = crate::progress::spinner("simulating the model to its steady state", quiet);
    let c = match pitch {
        Some(pw) => compare_rocking(&s.params, &s.rocking.geometry, &m.window, pw, &opts)
            .map(|rc| (rc.comparison.clone(), Some(rc))),
        None => compare(&s.params, &m.window, &opts).map(|c| (c, None)),
    };
    running.finish_and_clear();
    let (c, rc) = c.context("comparing model and measurement")?;
    let beside = rc.as_ref().zip(pitch).map(|(rc, pw)| (pw, &rc.aligned));
    let title = format!(
        "{}: measured vs model ({}), t = {}..{} s",
        m.name,
        s.name,
        num(args.measured.window.0),
        num(args.measured.window.1)
    );
    let mut files = render_comparison("compare", &m.window, &c, beside, &title)?;
    let mut json = CompareJson::new(&args.measured, &s, &m, &c);
    if let (Some(rc), Some(pw)) = (&rc, pitch) {
        json.rocking = Some(RockingJson::new(rc, &s, pw));
    }
    files.push(export::json("compare.json", &json)?);
    out.write_files(&files)?;
    let out = set.path().to_path_buf();
    set.commit()?;
    let mut report = comparison_report(&m, &c, args.measured.window);
    if let Some(rc) = &rc {
        report.push_str(&pitch_report(&rc.agreement, &s));
    }
    ctx.out.write_all(report.as_bytes())?;
    writeln!(
        ctx.out,
        "wrote {0}/compare.csv, {0}/compare.json, {0}/compare.png, {0}/compare.svg",
        out.display()
    )?;
    Ok(())
}

/// compare.json.
#[derive(Serialize)]
struct CompareJson<'a> {
    recording: String,
    layout: String,
    window_s: (f64, f64),
    scenario: &'a str,
    inputs: Inputs,
    sim_mode: &'a compactor_core::modes::SteadyState,
    field_mode: &'a compactor_core::modes::ForceSignalClass,
    /// `null` when the window is too short to classify the measured mode.
    modes_equal: Option<bool>,
    window_periods: f64,
    agreement: &'a compactor_core::compare::Agreement,
    alignment_shift_periods: usize,
    params: &'a ModelParams,
    /// The rocking model's geometry and the pitch's agreement; absent on the vertical model.
    #[serde(skip_serializing_if = "Option::is_none")]
    rocking: Option<RockingJson<'a>>,
}

/// What compare.json (and fit.json) add on the rocking model.
#[derive(Serialize)]
pub(crate) struct RockingJson<'a> {
    geometry: &'a RockingGeometry,
    /// The geometry's keys that are MODEL.md's defaults, not the scenario's.
    assumed: Vec<&'static str>,
    note: &'static str,
    pitch: &'a PitchAgreement,
    front_x_m: f64,
    rear_x_m: f64,
}

impl<'a> RockingJson<'a> {
    pub(crate) fn new(rc: &'a RockingComparison, s: &Scenario, pw: &PitchWindow) -> Self {
        Self {
            geometry: &rc.geometry,
            assumed: assumed_keys(s),
            note: RockingGeometry::ASSUMED,
            pitch: &rc.agreement,
            front_x_m: pw.front_x_m,
            rear_x_m: pw.rear_x_m,
        }
    }
}

/// The rocking geometry's keys that are assumed (MODEL.md's defaults) in `s`.
pub(crate) fn assumed_keys(s: &Scenario) -> Vec<&'static str> {
    s.rocking
        .values()
        .into_iter()
        .filter(|(_, _, source)| *source == compactor_core::scenario::rocking::ValueSource::Assumed)
        .map(|(key, _, _)| key)
        .collect()
}

/// The measured pitch for a comparison on the rocking model (`None` on the vertical one), or
/// why the recording's layout cannot give it.
pub(crate) fn rocking_pitch<'m>(
    s: &Scenario,
    m: &'m Measured,
    a: &MeasuredArgs,
) -> anyhow::Result<Option<&'m PitchWindow>> {
    if s.model != ModelKind::Rocking {
        return Ok(None);
    }
    match &m.pitch {
        Ok(pw) => Ok(Some(pw)),
        Err(e) => bail!(
            "--model rocking: the layout {} gives no pitch to compare ({e})",
            a.layout.display()
        ),
    }
}

/// The report's lines on the pitch and the rows.
pub(crate) fn pitch_report(a: &PitchAgreement, s: &Scenario) -> String {
    let mut out = String::new();
    let line = |out: &mut String,
                what: &str,
                g: &compactor_core::compare::SignalAgreement,
                unit| {
        let _ = writeln!(
            out,
            "  {what}: RMS model {} {unit}, field {} {unit}, error {:.1} % of the field's, correlation {:.3}",
            num((g.sim_rms * 100.0).round() / 100.0),
            num((g.field_rms * 100.0).round() / 100.0),
            100.0 * g.rms_error_rel,
            g.correlation
        );
    };
    line(&mut out, "pitch acceleration", &a.pitch, "rad/s^2");
    line(&mut out, "front row z''", &a.front, "m/s^2");
    line(&mut out, "rear row z''", &a.rear, "m/s^2");
    let assumed = assumed_keys(s);
    if !assumed.is_empty() {
        let _ = writeln!(
            out,
            "  geometry: {} ({})",
            RockingGeometry::ASSUMED,
            assumed.join(", ")
        );
    }
    out
}

/// What the simulation took from the recording.
#[derive(Serialize)]
struct Inputs {
    freq_hz: f64,
    added_mass_kg: f64,
    hold_down_n: Option<f64>,
    load_from: &'static str,
    ring_offset_deg: f64,
}

impl<'a> CompareJson<'a> {
    fn new(a: &MeasuredArgs, s: &'a Scenario, m: &Measured, c: &'a Comparison) -> Self {
        Self {
            recording: a.recording.display().to_string(),
            layout: a.layout.display().to_string(),
            window_s: a.window,
            scenario: &s.name,
            inputs: inputs(a, m, &c.params),
            sim_mode: &c.sim,
            field_mode: &c.field,
            modes_equal: c.modes_equal,
            window_periods: c.window_periods,
            agreement: &c.agreement,
            alignment_shift_periods: c.aligned.shift_periods,
            params: &c.params,
            rocking: None,
        }
    }
}

fn inputs(a: &MeasuredArgs, m: &Measured, p: &ModelParams) -> Inputs {
    Inputs {
        freq_hz: p.exciter.freq_hz,
        added_mass_kg: p.load.added_mass_kg,
        hold_down_n: m.window.hold_down_n,
        load_from: load_source(a, m),
        ring_offset_deg: m.offset_deg,
    }
}

fn load_source(a: &MeasuredArgs, m: &Measured) -> &'static str {
    match (a.scenario_load, m.has_load_cell) {
        (true, _) => "scenario",
        (false, true) => "load cell",
        (false, false) => "layout m_a (no load cell)",
    }
}

/// `<stem>.csv`, `<stem>.png` and `<stem>.svg`: the overlay of model and measurement; with
/// `pitch` (the rocking model's) also the measured and simulated pitch and rows.
pub(crate) fn render_comparison(
    stem: &str,
    w: &FieldWindow,
    c: &Comparison,
    pitch: Option<(&PitchWindow, &AlignedPitch)>,
    title: &str,
) -> anyhow::Result<Vec<(String, Vec<u8>)>> {
    let a = &c.aligned;
    let mut csv = String::from(
        "t_s,angle_rad,sim_t_s,F_ex_field_N,F_ex_sim_N,F_ex_delta_N,F_b_field_N,F_b_sim_N,F_b_delta_N",
    );
    if pitch.is_some() {
        csv.push_str(",pitch_acc_field_rad_s2,pitch_acc_sim_rad_s2,front_acc_field_m_s2,front_acc_sim_m_s2,rear_acc_field_m_s2,rear_acc_sim_m_s2");
    }
    csv.push('\n');
    let cell = |v: f64| {
        if v.is_finite() {
            format!("{v}")
        } else {
            String::new()
        }
    };
    for i in 0..w.time_s.len() {
        let (fe, se) = (w.exciter_force_n[i], a.exciter_force_n[i]);
        let (fb, sb) = (w.soil_force_n[i], a.soil_force_n[i]);
        let _ = write!(
            csv,
            "{},{},{},{},{},{},{},{},{}",
            w.time_s[i],
            w.angle_rad[i].rem_euclid(std::f64::consts::TAU),
            a.sim_time_s[i],
            cell(fe),
            cell(se),
            cell(se - fe),
            cell(fb),
            cell(sb),
            cell(sb - fb)
        );
        if let Some((f, s)) = pitch {
            let _ = write!(
                csv,
                ",{},{},{},{},{},{}",
                cell(f.pitch_acc_rad_s2[i]),
                cell(s.pitch_acc_rad_s2[i]),
                cell(f.front_acc_m_s2[i]),
                cell(s.front_acc_m_s2[i]),
                cell(f.rear_acc_m_s2[i]),
                cell(s.rear_acc_m_s2[i])
            );
        }
        csv.push('\n');
    }
    let kn = |v: &[f64]| v.iter().map(|x| x / 1e3).collect::<Vec<f64>>();
    let t = &w.time_s;
    let (fb, sb) = (kn(&w.soil_force_n), kn(&a.soil_force_n));
    let (fe, se) = (kn(&w.exciter_force_n), kn(&a.exciter_force_n));
    let de: Vec<f64> = se.iter().zip(&fe).map(|(s, f)| s - f).collect();
    let mode = |m: compactor_core::modes::Mode| m.label();
    let mut fig = LinePlot::new("t [s]")
        .title(title.to_string())
        .panel(
            Panel::new("F_b [kN]")
                .series(
                    Series::new(
                        match c.modes_equal {
                            Some(_) => format!("field ({})", mode(c.field.mode)),
                            None => "field".to_string(),
                        },
                        t,
                        &fb,
                    )
                    .color(PALETTE[0]),
                )
                .series(
                    Series::new(format!("model ({})", mode(c.sim.mode)), t, &sb).color(PALETTE[1]),
                ),
        )
        .panel(
            Panel::new("F_ex [kN]")
                .series(Series::new("field", t, &fe).color(PALETTE[0]))
                .series(Series::new("model", t, &se).color(PALETTE[1]))
                .series(Series::new("model - field", t, &de).color(PALETTE[2])),
        )
        .size(1200, 800);
    if let Some((f, s)) = pitch {
        fig = fig
            .panel(
                Panel::new("pitch acc. (front up) [rad/s^2]")
                    .series(Series::new("field", t, &f.pitch_acc_rad_s2).color(PALETTE[0]))
                    .series(Series::new("model", t, &s.pitch_acc_rad_s2).color(PALETTE[1])),
            )
            .panel(
                Panel::new("z'' of the rows (down) [m/s^2]")
                    .series(Series::new("field, front", t, &f.front_acc_m_s2).color(PALETTE[0]))
                    .series(Series::new("model, front", t, &s.front_acc_m_s2).color(PALETTE[1]))
                    .series(Series::new("field, rear", t, &f.rear_acc_m_s2).color(PALETTE[2]))
                    .series(Series::new("model, rear", t, &s.rear_acc_m_s2).color(PALETTE[3])),
            )
            .size(1200, 1400);
    }
    let mut files = vec![(format!("{stem}.csv"), csv.into_bytes())];
    files.extend(fig.rendered(stem)?);
    Ok(files)
}

/// The human summary of a comparison.
pub(crate) fn comparison_report(m: &Measured, c: &Comparison, window: (f64, f64)) -> String {
    let mut s = String::new();
    let p = &c.params;
    let periods = m.window.duration_s() * p.exciter.freq_hz;
    let _ = writeln!(
        s,
        "{}: window {}..{} s ({} exciter periods)",
        m.name,
        num(window.0),
        num(window.1),
        num((periods * 10.0).round() / 10.0)
    );
    let load = match m.window.hold_down_n {
        Some(h) if m.has_load_cell => format!(
            "m_a = {} kg (load cell {} kN)",
            num(p.load.added_mass_kg.round()),
            num((h / 1e2).round() / 10.0)
        ),
        _ => format!("m_a = {} kg", num(p.load.added_mass_kg.round())),
    };
    let _ = writeln!(
        s,
        "  inputs: f = {} Hz (measured mean), {load}, ring offset {} deg",
        num((p.exciter.freq_hz * 100.0).round() / 100.0),
        num((m.offset_deg * 10.0).round() / 10.0)
    );
    let desc = |mode: compactor_core::modes::Mode, period: Option<u32>, td: Option<u32>| {
        let mut d = mode.label().to_string();
        if let Some(p) = period {
            let _ = write!(d, " (p = {p}");
            if let Some(t) = td {
                let _ = write!(d, ", {}", plural(t as usize, "touchdown"));
            }
            d.push(')');
        }
        d
    };
    let field = match c.modes_equal {
        Some(_) => desc(c.field.mode, c.field.period, c.field.touchdowns),
        None => "not classified".to_string(),
    };
    let _ = writeln!(
        s,
        "  mode: model {}, field {field} -> {}",
        desc(c.sim.mode, c.sim.period, c.sim.touchdowns),
        match c.modes_equal {
            Some(true) => "equal",
            Some(false) => "DIFFERENT",
            None => "not compared (too short to classify)",
        }
    );
    let a = &c.agreement;
    let _ = writeln!(
        s,
        "  peak F_b: model {} kN, field {} kN ({:+.1} %)",
        num((a.sim_peak_n / 1e2).round() / 10.0),
        num((a.field_peak_n / 1e2).round() / 10.0),
        100.0 * a.peak_error_rel
    );
    match a.impact_offset_ms {
        Some(ms) => {
            let _ = writeln!(
                s,
                "  impact-time offset (model - field): {ms:+.2} ms ({} of {} impacts matched)",
                a.matched_impacts, a.field_impacts
            );
        }
        None => {
            let _ = writeln!(
                s,
                "  impact-time offset: none matched ({} measured impacts)",
                a.field_impacts
            );
        }
    }
    let _ = writeln!(
        s,
        "  RMS error of F_b: {} kN ({:.1} % of the measured peak), correlation {:.3}",
        num((a.rms_error_n / 1e2).round() / 10.0),
        100.0 * a.rms_error_rel,
        a.correlation
    );
    let _ = writeln!(
        s,
        "  F_ex delta: {:.2} % RMS of the exciter amplitude {} kN",
        100.0 * a.exciter_rms_delta_rel,
        num((p.exciter_amplitude_n() / 1e2).round() / 10.0)
    );
    s
}

/// The fitted scenario as TOML that `--scenario` reads back: the machine and load of `p`, the
/// soil as direct values; `reproduced` is written as `fit_reproduced` (whether the fit
/// reproduced its window: the commands that load a `false` one warn).
pub(crate) fn scenario_toml(
    p: &ModelParams,
    name: &str,
    description: &str,
    source: &str,
    reproduced: bool,
) -> String {
    let q = |v: &str| format!("{v:?}");
    let m = &p.machine;
    let kp = match p.soil.plastic_stiffness_n_per_m {
        Some(k) => format!("{k:e}"),
        None => "inf".into(),
    };
    let mode = match p.load.mode {
        compactor_core::LoadMode::Mass => "mass",
        compactor_core::LoadMode::Force => "force",
    };
    format!(
        "name = {}\ndescription = {}\nsource = {}\nfit_reproduced = {reproduced}\n\n[machine]\nframe_mass_kg = {:?}\nplate_mass_kg = {:?}\neccentric_mass_kg = {:?}\neccentricity_m = {:?}\nbuffer_stiffness_n_per_m = {:?}\nbuffer_damping_ns_per_m = {:?}\n\n[exciter]\nfreq_hz = {:?}\nphase_deg = 0.0\n\n[load]\nadded_mass_kg = {:?}                # hold-down {:.0} N\nmode = \"{mode}\"\n\n[soil]\nstiffness_n_per_m = {:e}\ndamping_ns_per_m = {:e}\nplastic_stiffness_n_per_m = {kp}\n",
        q(name),
        q(description),
        q(source),
        m.frame_mass_kg,
        m.plate_mass_kg,
        m.eccentric_mass_kg,
        m.eccentricity_m,
        m.buffer_stiffness_n_per_m,
        m.buffer_damping_ns_per_m,
        p.exciter.freq_hz,
        p.load.added_mass_kg,
        p.load.added_mass_kg * GRAVITY_M_S2,
        p.soil.stiffness_n_per_m,
        p.soil.damping_ns_per_m,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fitted_scenario_reads_back_to_the_same_parameters() {
        let mut p = Scenario::bundled("frame2").unwrap().params;
        p.soil.stiffness_n_per_m = 6.123_456_789e7;
        p.soil.damping_ns_per_m = 2.5e5 / 3.0;
        p.load.added_mass_kg = 251.3;
        p.exciter.freq_hz = 53.97;
        let text = scenario_toml(&p, "frame2-fit", "fitted \"here\"", "compactor fit", true);
        let s = Scenario::from_toml_str(&text, "fit.toml").unwrap();
        assert_eq!(s.params, p);
        assert_eq!(s.name, "frame2-fit");
        assert_eq!(s.description, "fitted \"here\"");
        assert_eq!(s.fit_reproduced, Some(true));
        p.soil.plastic_stiffness_n_per_m = None;
        let s =
            Scenario::from_toml_str(&scenario_toml(&p, "e", "", "", false), "fit.toml").unwrap();
        assert_eq!(s.params.soil.plastic_stiffness_n_per_m, None);
        assert_eq!(s.fit_reproduced, Some(false));
    }
}
