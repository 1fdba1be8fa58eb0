//! The compaction values of `compactor field forces` (field-io's [`field_io::ccc`]): `ccc.csv`,
//! one row per window of the mode timeline and one for `--window`, and `ccc.png`/`.svg`, the
//! values over time above the mode strip. Definitions: `docs/ccc.md`.

use std::fmt::Write as _;

use anyhow::Context as _;
use compactor_core::ccc::{CccOptions, Quantity, Value};
use field_io::{CccSignals, CccWindow, Forces, ModeWindow, Recording};

use super::forces::timeline_strip;
use crate::numfmt::num;
use crate::plot::{Figure, LinePlot, Panel, Rgb, Series, PALETTE};

/// The header of `ccc.csv`: the window, the compaction values with their flags as every table
/// names them ([`crate::ccc_text::COMPACTION_COLUMNS`]), and the harmonics they come from.
fn ccc_header() -> String {
    format!(
        "source,t_start_s,t_end_s,freq_hz,mode,period,periods,clipped_samples,{},a_half_m_s2,\
         a_1_m_s2,a_2_m_s2,z_1_m,force_lead_deg",
        crate::ccc_text::COMPACTION_COLUMNS.join(",")
    )
}

/// The values of every window of `timeline`, and of `window` (the span of the data shown).
pub(crate) fn compaction_values(
    rec: &Recording,
    forces: &Forces,
    timeline: &[ModeWindow],
    window: Option<(f64, f64)>,
) -> anyhow::Result<(Vec<CccWindow>, Option<CccWindow>)> {
    let opts = CccOptions::default();
    let sig = CccSignals::new(rec, forces).context("compaction values")?;
    let per = sig
        .timeline(timeline, &opts)
        .context("compaction values of the mode timeline")?;
    let one = match window {
        Some(span) => Some(
            sig.span(forces, span, &opts)
                .context("compaction values of --window")?,
        ),
        None => None,
    };
    Ok((per, one))
}

/// A number for the table; empty for `NaN`.
fn cell(v: f64, decimals: usize) -> String {
    if v.is_finite() {
        format!("{v:.decimals$}")
    } else {
        String::new()
    }
}

fn flag(v: &Value) -> &'static str {
    v.invalid.map_or("", |i| i.name())
}

fn row(source: &str, w: &CccWindow) -> String {
    let v = &w.values;
    format!(
        "{source},{},{},{:.4},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
        w.t_start_s,
        w.t_end_s,
        w.freq_hz,
        field_io::timeline::timeline_label(w.mode).replace(' ', "_"),
        w.period.map(|p| p.to_string()).unwrap_or_default(),
        v.periods,
        w.clipped_samples,
        cell(v.cmv.value, 4),
        flag(&v.cmv),
        cell(v.rmv.value, 4),
        flag(&v.rmv),
        cell(v.k_b_n_per_m.value, 0),
        flag(&v.k_b_n_per_m),
        cell(v.omega_j.value, 3),
        flag(&v.omega_j),
        cell(v.accel_half_m_s2, 4),
        cell(v.accel_fundamental_m_s2, 4),
        cell(v.accel_second_m_s2, 4),
        cell(v.displacement_m, 8),
        cell(v.force_lead_deg, 2),
    )
}

/// `ccc.csv` as text.
pub(crate) fn ccc_csv(per: &[CccWindow], window: Option<&CccWindow>) -> String {
    let mut csv = format!("{}\n", ccc_header());
    for w in per {
        csv += &row("timeline", w);
    }
    if let Some(w) = window {
        csv += &row("window", w);
    }
    csv
}

/// A lighter tint of `c` (towards white), for the values that are not meaningful.
fn tint(c: Rgb) -> Rgb {
    let t = |v: u8| (f64::from(v) + 0.62 * (255.0 - f64::from(v))).round() as u8;
    Rgb(t(c.0), t(c.1), t(c.2))
}

/// `ccc.csv`, and `ccc.png`/`.svg` when there are windows, as bytes.
pub(crate) fn render_ccc(
    name: &str,
    per: &[CccWindow],
    window: Option<&CccWindow>,
    timeline: &[ModeWindow],
) -> anyhow::Result<Vec<(String, Vec<u8>)>> {
    let mut files = vec![("ccc.csv".to_string(), ccc_csv(per, window).into_bytes())];
    if per.is_empty() {
        return Ok(files);
    }
    // Each window a flat step from its start to (just before) its end, the meaningful values in
    // one series and the others, lighter, in a second.
    let mut x = Vec::with_capacity(3 * per.len());
    for w in per {
        let eps = 1e-6 * (w.t_end_s - w.t_start_s);
        x.extend([w.t_start_s, w.t_end_s - eps, w.t_end_s - 0.5 * eps]);
    }
    let steps = |q: Quantity, meaningful: bool, scale: f64| -> Vec<f64> {
        per.iter()
            .flat_map(|w| {
                let v = w.values.get(q);
                let y = if v.is_meaningful() == meaningful {
                    v.value / scale
                } else {
                    f64::NAN
                };
                [y, y, f64::NAN]
            })
            .collect()
    };
    let panels = [
        (Quantity::Cmv, "CMV [-]", 1.0, PALETTE[0]),
        (Quantity::Rmv, "RMV [-]", 1.0, PALETTE[1]),
        (Quantity::KB, "k_B [MN/m]", 1e6, PALETTE[2]),
        (Quantity::Omega, "Omega [J per period]", 1.0, PALETTE[4]),
    ];
    let ys: Vec<(Vec<f64>, Vec<f64>)> = panels
        .iter()
        .map(|&(q, _, scale, _)| (steps(q, true, scale), steps(q, false, scale)))
        .collect();
    let mut fig = LinePlot::new("t [s]")
        .title(format!(
            "{name}: compaction values per {} s window (light: not meaningful in that window)",
            num(per[0].t_end_s - per[0].t_start_s)
        ))
        .size(1000, 110 + 4 * 220 + 74);
    for (&(q, label, _, color), (good, bad)) in panels.iter().zip(&ys) {
        let short = match q {
            Quantity::KB => "k_B",
            Quantity::Omega => "Omega",
            Quantity::Cmv => "CMV",
            Quantity::Rmv => "RMV",
        };
        fig = fig.panel(
            Panel::new(label)
                .series(Series::new(short, &x, good).color(color))
                .series(
                    Series::new(format!("{short}, not meaningful"), &x, bad).color(tint(color)),
                ),
        );
    }
    fig = fig.strip(timeline_strip(timeline, None));
    files.extend(fig.rendered("ccc")?);
    Ok(files)
}

/// The report's lines on the compaction values: a count per value over the timeline, and the
/// values of `--window`; `files` are the ones written.
pub(crate) fn ccc_report(
    per: &[CccWindow],
    window: Option<&CccWindow>,
    files: &[String],
) -> String {
    let mut s = String::new();
    let count = |q: Quantity| {
        per.iter()
            .filter(|w| w.values.get(q).is_meaningful())
            .count()
    };
    if per.is_empty() {
        let rows = if window.is_some() {
            "the window's row only"
        } else {
            "its header only"
        };
        let _ = writeln!(
            s,
            "compaction values: no timeline window (ccc.csv with {rows})"
        );
    } else {
        let _ = writeln!(
            s,
            "compaction values: {} windows, meaningful in CMV {}, RMV {}, k_B {}, Omega {} ({})",
            per.len(),
            count(Quantity::Cmv),
            count(Quantity::Rmv),
            count(Quantity::KB),
            count(Quantity::Omega),
            files.join(", ")
        );
    }
    if let Some(w) = window {
        let v = &w.values;
        let _ = writeln!(
            s,
            "  window t = {} .. {} s ({}, {} periods at {} Hz): {}",
            num(w.t_start_s),
            num(w.t_end_s),
            field_io::timeline::timeline_label(w.mode),
            v.periods,
            num((w.freq_hz * 1e3).round() / 1e3),
            crate::ccc_text::values_line(v),
        );
    }
    s
}
