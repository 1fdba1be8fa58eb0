//! `map.html`: a map as one self-contained page (no network, no external script or style):
//! the mode pictures as inline SVG, the legend, the inputs and the counts; hovering or tapping a
//! cell shows its coordinates and figures (mode, period, peak force, contact fraction, the
//! leading Floquet multiplier where known).
//!
//! The cells' figures travel as one JSON document inside the page (`<script
//! type="application/json">`); a short script gives every cell its tooltip (an SVG `<title>`,
//! which also reaches screen readers) and fills the info panel on hover, tap or keyboard
//! focus. `map.html#cell=D:I` opens with cell `I` of direction `D` (0, or 1 for the down
//! sweep) selected, a link to one cell. The page sets `data-ready` on `<body>` to the number of
//! cells it wired up, and `data-script-error` if a script error happened, so a headless browser
//! can check it ran (`crates/compactor-cli/tests/suite/html.rs`). With `--boundaries` the refined boundaries are
//! lines across their rows, as in `modes-boundaries.png`.
//!
//! Maps above [`MAX_HTML_CELLS`] cells get a page with the inputs and counts only: a browser
//! cannot draw millions of SVG cells, the PNG pictures show them.

use std::fmt::Write as _;

use compactor_core::boundaries::Boundary;
use compactor_core::ccc::{CccValues, Value};
use compactor_core::map::Sweep;
use compactor_core::modes::Mode;
use serde_json::json;

use crate::journal::{key, sweep_name, CellSet, MapCell, MapIdentity};
use crate::mapping::files::{kind_index, segment_kinds, Summary, NOT_COMPUTED_COLOR};
use crate::numfmt::{num, plural};
use crate::plot::{mode_color, Rgb};

/// Largest map (cells over all directions) whose cells the page draws.
pub(crate) const MAX_HTML_CELLS: usize = 250_000;

/// `text` with `&`, `<`, `>`, `"` and `'` escaped for HTML text and attribute values.
pub(crate) fn escape(text: &str) -> String {
    let mut s = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => s.push_str("&amp;"),
            '<' => s.push_str("&lt;"),
            '>' => s.push_str("&gt;"),
            '"' => s.push_str("&quot;"),
            '\'' => s.push_str("&#39;"),
            _ => s.push(c),
        }
    }
    s
}

fn css(c: Rgb) -> String {
    format!("#{:02x}{:02x}{:02x}", c.0, c.1, c.2)
}

/// Where a cell lies, in words: `frequency 45 Hz, static load 350 kg`.
fn cell_at(id: &MapIdentity, i: usize) -> String {
    id.axes
        .iter()
        .zip(id.coords(i))
        .map(|(a, v)| {
            let name = match a.name.as_str() {
                "freq_hz" => "frequency",
                "m_a_kg" => "static load",
                other => other,
            };
            format!("{name} {} {}", num(v), a.unit)
                .trim_end()
                .to_string()
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// One cell's figures for the page: what the info panel shows.
fn cell_json(id: &MapIdentity, i: usize, cell: Option<&MapCell>) -> serde_json::Value {
    let at = cell_at(id, i);
    let Some(cell) = cell else {
        return json!({ "at": at, "mode": "not computed" });
    };
    let c = &cell.class;
    let finite = |v: f64| v.is_finite().then_some(v);
    json!({
        "at": at,
        "mode": c.label(),
        "period": c.period,
        "touchdowns": c.touchdowns,
        "peak_force_kn": finite(c.peak_force_n / 1e3),
        "contact_fraction": finite(c.contact_fraction),
        "multiplier_modulus": c.multiplier_modulus.and_then(finite),
        "multiplier_arg_deg": c.multiplier_arg_deg.and_then(finite),
        "lyapunov_per_s": c.lyapunov_per_s.and_then(finite),
        "note": c.note,
        "error": c.error,
        "ccc": cell.compaction.map(|v| compaction_json(&v)),
    })
}

/// A cell's compaction values for the page: per value its number (`null` when there is none)
/// and its flag (`null` when meaningful, else why not, as `map.csv` writes it).
fn compaction_json(v: &CccValues) -> serde_json::Value {
    let one = |x: &Value| {
        json!({
            "v": x.value.is_finite().then_some(x.value),
            "flag": x.invalid.map(|i| i.name()),
        })
    };
    json!({
        "cmv": one(&v.cmv),
        "rmv": one(&v.rmv),
        "k_b_n_per_m": one(&v.k_b_n_per_m),
        "omega_j": one(&v.omega_j),
    })
}

/// The JSON document of the page's cells, safe inside a `<script>` element.
fn cells_document(id: &MapIdentity, cells: &CellSet) -> String {
    let dirs: Vec<serde_json::Value> = id
        .sweep
        .directions()
        .iter()
        .map(|&d| {
            let list: Vec<serde_json::Value> = (0..id.num_cells())
                .map(|i| cell_json(id, i, cells.get(&key(d, i))))
                .collect();
            json!({ "sweep": sweep_name(d), "cells": list })
        })
        .collect();
    let doc = json!({ "directions": dirs }).to_string();
    // `</script>` or `<!--` in a note must not end or confuse the element.
    doc.replace("</", "<\\/").replace("<!--", "<\\!--")
}

/// Pixel size of a cell along an axis of `n` cells that should span about `span` pixels.
fn cell_px(n: usize, span: f64) -> f64 {
    (span / n as f64).clamp(4.0, 36.0)
}

/// A JSON value as a person reads it: numbers and strings bare, anything else as JSON.
fn plain(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::Number(n) => n.as_f64().map_or_else(|| n.to_string(), num),
        serde_json::Value::String(s) => s.clone(),
        serde_json::Value::Null => "none".into(),
        other => other.to_string(),
    }
}

/// The leaves of a JSON object as (dotted key, value) rows, in key order.
fn flat(v: &serde_json::Value) -> Vec<(String, String)> {
    fn walk(prefix: &str, v: &serde_json::Value, out: &mut Vec<(String, String)>) {
        match v {
            serde_json::Value::Object(m) => {
                for (k, v) in m {
                    let key = if prefix.is_empty() {
                        k.clone()
                    } else {
                        format!("{prefix}.{k}")
                    };
                    walk(&key, v, out);
                }
            }
            leaf => out.push((prefix.to_string(), plain(leaf))),
        }
    }
    let mut out = Vec::new();
    walk("", v, &mut out);
    out
}

/// The pixel of the `k`-th cell edge from `start` with cells `size` wide, rounded to a whole pixel.
fn edge(start: f64, size: f64, k: usize) -> i64 {
    (start + size * k as f64).round() as i64
}

/// The SVG of one slice of one direction: a rect per cell with `data-d` and `data-i`, the
/// refined `boundaries` of the slice's rows over them, axes with a few tick labels.
fn slice_svg(
    id: &MapIdentity,
    cells: &CellSet,
    (dir_index, dir): (usize, Option<Sweep>),
    first: usize,
    caption: &str,
    boundaries: &[Boundary],
) -> String {
    let x = &id.axes[0];
    let (ny, y_values, y_label) = match id.axes.get(1) {
        Some(a) => (a.values.len(), a.values.clone(), a.label.clone()),
        None => (1, vec![0.0], String::new()),
    };
    let nx = x.values.len();
    let (cw, ch) = (cell_px(nx, 760.0), cell_px(ny, 440.0));
    let (left, top, bottom) = (78.0, 10.0, 54.0);
    let (w, h) = (left + cw * nx as f64 + 12.0, top + ch * ny as f64 + bottom);
    let mut s = String::new();
    // The period numbers go in after the boundaries, so a line never covers one.
    let mut numbers = String::new();
    let _ = write!(
        s,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w:.0}\" height=\"{h:.0}\" \
         viewBox=\"0 0 {w:.0} {h:.0}\" role=\"img\" aria-label=\"{}\">",
        escape(caption)
    );
    for iy in 0..ny {
        for ix in 0..nx {
            let i = first + iy * nx + ix;
            let c = cells.get(&key(dir, i));
            let fill = c.map_or(NOT_COMPUTED_COLOR, |c| mode_color(c.class.mode));
            // Whole-pixel edges shared by neighbours: each cell ends where the next begins, so
            // no seam of background shows between columns or rows.
            let (px, py) = (edge(left, cw, ix), edge(top, ch, ny - 1 - iy));
            let (pw, ph) = (edge(left, cw, ix + 1) - px, edge(top, ch, ny - iy) - py);
            let _ = write!(
                s,
                "<rect class=\"cell\" data-d=\"{dir_index}\" data-i=\"{i}\" x=\"{px}\" \
                 y=\"{py}\" width=\"{pw}\" height=\"{ph}\" fill=\"{}\" tabindex=\"0\"/>",
                css(fill)
            );
            let (px, py) = (px as f64, py as f64);
            if let Some(c) = c {
                if c.class.mode == Mode::PeriodN && cw >= 14.0 && ch >= 12.0 {
                    if let Some(p) = c.class.period {
                        let _ = write!(
                            numbers,
                            "<text x=\"{:.1}\" y=\"{:.1}\" class=\"p\">{p}</text>",
                            px + cw / 2.0,
                            py + ch / 2.0 + 4.0
                        );
                    }
                }
            }
        }
    }
    let kinds = segment_kinds();
    let per = nx * ny;
    for b in boundaries
        .iter()
        .filter(|b| (first..first + per).contains(&b.cell))
    {
        let (ix, iy) = ((b.cell - first) % nx, (b.cell - first) / nx);
        let Some(&above) = x.values.get(ix + 1) else {
            continue;
        };
        // Between the centres of the two cells, in proportion to the refined location.
        let below = x.values[ix];
        let px = left + cw * (ix as f64 + 0.5 + (b.at - below) / (above - below));
        let (y0, y1) = (edge(top, ch, ny - 1 - iy), edge(top, ch, ny - iy));
        let k = &kinds[kind_index(b.kind)];
        let dash = k.dash.map_or_else(String::new, |(on, off)| {
            format!(" stroke-dasharray=\"{on} {off}\"")
        });
        let _ = write!(
            s,
            "<g class=\"bd\" data-cell=\"{}\" data-at=\"{}\"><line x1=\"{px:.1}\" y1=\"{y0}\" \
             x2=\"{px:.1}\" y2=\"{y1}\" stroke=\"{}\" stroke-width=\"5\"/><line x1=\"{px:.1}\" \
             y1=\"{y0}\" x2=\"{px:.1}\" y2=\"{y1}\" stroke=\"{}\" stroke-width=\"2\"{dash}/></g>",
            b.cell,
            b.at,
            css(k.color.contrast()),
            css(k.color),
        );
    }
    s.push_str(&numbers);
    // Tick labels: about 8 along x, 6 along y.
    let base = top + ch * ny as f64;
    let step_x = nx.div_ceil(8).max(1);
    for ix in (0..nx).step_by(step_x) {
        let _ = write!(
            s,
            "<text x=\"{:.1}\" y=\"{:.1}\" class=\"tx\">{}</text>",
            left + (ix as f64 + 0.5) * cw,
            base + 16.0,
            escape(&num(x.values[ix]))
        );
    }
    let _ = write!(
        s,
        "<text x=\"{:.1}\" y=\"{:.1}\" class=\"lx\">{}</text>",
        left + cw * nx as f64 / 2.0,
        base + 40.0,
        escape(&x.label)
    );
    let step_y = ny.div_ceil(6).max(1);
    for iy in (0..ny).step_by(step_y) {
        let _ = write!(
            s,
            "<text x=\"{:.1}\" y=\"{:.1}\" class=\"ty\">{}</text>",
            left - 6.0,
            top + (ny - 1 - iy) as f64 * ch + ch / 2.0 + 4.0,
            escape(&num(y_values[iy]))
        );
    }
    if !y_label.is_empty() {
        let _ = write!(
            s,
            "<text transform=\"translate(14 {:.1}) rotate(-90)\" class=\"lx\">{}</text>",
            top + ch * ny as f64 / 2.0,
            escape(&y_label)
        );
    }
    s.push_str("</svg>");
    s
}

const STYLE: &str = "\
body{font-family:system-ui,-apple-system,'Segoe UI',sans-serif;margin:1.5em;color:#222;max-width:1200px}
h1{font-size:1.4em}h2{font-size:1.1em;margin-top:1.5em}
table{border-collapse:collapse;display:block;overflow-x:auto;max-width:100%}td,th{padding:2px 10px;text-align:left;border-bottom:1px solid #ddd}
td.n{text-align:right}.sw{display:inline-block;width:14px;height:14px;border:1px solid #333;vertical-align:middle;margin-right:6px}
.partial{background:#fff3cd;border:1px solid #e0b000;padding:6px 10px;font-weight:bold}
figure{margin:1em 0}figcaption{font-weight:bold;margin-bottom:4px}
svg{max-width:100%;height:auto}svg .cell{cursor:pointer;shape-rendering:crispEdges}svg .cell:hover,svg .cell:focus,svg .cell.sel{stroke:#000;stroke-width:2}
svg text{font-size:12px;fill:#222}svg .tx,svg .lx{text-anchor:middle}svg .ty{text-anchor:end}
svg .p{text-anchor:middle;fill:#fff;font-size:11px;pointer-events:none}svg .bd{pointer-events:none}
.kd{white-space:nowrap;margin-left:10px}.kd svg{vertical-align:middle;margin-right:4px}
#info{position:sticky;top:0;background:#f7f7f7;border:1px solid #ccc;padding:8px 12px;min-height:3.2em;white-space:pre-line}
";

/// The page's script: tooltips, the info panel, `#cell=D:I`. Text goes in with `textContent`
/// only, so nothing in a note can become markup.
const SCRIPT: &str = r##"
(function () {
  "use strict";
  var data = JSON.parse(document.getElementById("cells-data").textContent);
  var info = document.getElementById("info");
  function fmt(v, digits) {
    if (v === null || v === undefined) { return null; }
    return Number(v).toPrecision(digits).replace(/\.?0+$/, "").replace(/\.?0+e/, "e");
  }
  function lines(d, i) {
    var dir = data.directions[d];
    var c = dir.cells[i];
    var out = [c.at + (data.directions.length > 1 ? " (sweep " + dir.sweep + ")" : "")];
    out.push("mode: " + c.mode + (c.period ? ", period " + c.period : ""));
    if (c.mode === "not computed") { return out; }
    var f = fmt(c.peak_force_kn, 4);
    out.push("largest soil force: " + (f === null ? "-" : f + " kN"));
    var cf = c.contact_fraction;
    out.push("plate on the soil: " + (cf === null || cf === undefined ? "-" :
      fmt(100 * cf, 4) + " % of each period"));
    var mu = c.multiplier_modulus;
    if (mu !== null && mu !== undefined) {
      var said = "largest Floquet multiplier |mu| " + fmt(mu, 3) + ": ";
      if (mu < 1) {
        var halves = Math.log(0.5) / Math.log(Math.max(mu, 1e-9));
        said += "the motion returns to its orbit after a disturbance (stable below 1)" +
          (mu > 0.05 ? "; a knock halves in " + fmt(Math.max(halves, 1), 2) + " periods" : "");
      } else {
        said += "a disturbance grows (unstable: 1 or more)";
      }
      out.push(said);
    } else {
      out.push("largest Floquet multiplier: not known (no periodic orbit)");
    }
    if (c.lyapunov_per_s !== null && c.lyapunov_per_s !== undefined) {
      out.push("Lyapunov exponent " + fmt(c.lyapunov_per_s, 3) +
        " 1/s (above 0: nearby motions drift apart, chaos)");
    }
    if (c.ccc) {
      var names = [["cmv", "CMV", 1, ""], ["rmv", "RMV", 1, ""],
        ["k_b_n_per_m", "k_B", 1e-6, " MN/m"], ["omega_j", "Omega", 1, " J per period"]];
      for (var n = 0; n < names.length; n++) {
        var x = c.ccc[names[n][0]];
        var val = x.v === null ? "-" : fmt(x.v * names[n][2], 4) + names[n][3];
        out.push(names[n][1] + ": " + val + (x.flag ? " (not meaningful: " + x.flag + ")" : ""));
      }
    }
    if (c.note) { out.push("note: " + c.note); }
    if (c.error) { out.push("error: " + c.error); }
    return out;
  }
  var selected = null;
  function show(rect) {
    var d = Number(rect.getAttribute("data-d"));
    var i = Number(rect.getAttribute("data-i"));
    info.textContent = lines(d, i).join("\n");
    info.setAttribute("data-cell", d + ":" + i);
    if (selected) { selected.classList.remove("sel"); }
    selected = rect;
    rect.classList.add("sel");
  }
  var rects = document.querySelectorAll("rect.cell");
  var byKey = {};
  for (var k = 0; k < rects.length; k++) {
    var r = rects[k];
    var d = Number(r.getAttribute("data-d"));
    var i = Number(r.getAttribute("data-i"));
    var t = document.createElementNS("http://www.w3.org/2000/svg", "title");
    t.textContent = lines(d, i).join("\n");
    r.appendChild(t);
    byKey[d + ":" + i] = r;
    r.addEventListener("mouseenter", function (e) { show(e.currentTarget); });
    r.addEventListener("click", function (e) { show(e.currentTarget); });
    r.addEventListener("focus", function (e) { show(e.currentTarget); });
  }
  // Colour by: the mode (as drawn), or a figure on a blue-to-yellow scale over the map's own
  // range, grey where the figure is not meaningful or absent.
  function figure(c, by) {
    if (by === "peak_force") { return c.peak_force_kn === undefined ? null : c.peak_force_kn; }
    if (!c.ccc || !c.ccc[by] || c.ccc[by].flag) { return null; }
    return c.ccc[by].v;
  }
  function shade(f) {
    var a = [68, 1, 84], b = [33, 145, 140], y = [253, 231, 37];
    var p = f < 0.5 ? a : b, q = f < 0.5 ? b : y, g = f < 0.5 ? 2 * f : 2 * f - 1;
    var ch = function (k) { return Math.round(p[k] + g * (q[k] - p[k])); };
    return "rgb(" + ch(0) + "," + ch(1) + "," + ch(2) + ")";
  }
  function colourBy(by) {
    var lo = Infinity, hi = -Infinity, k, r, v;
    for (k = 0; k < rects.length; k++) {
      r = rects[k];
      v = figure(data.directions[r.getAttribute("data-d")].cells[r.getAttribute("data-i")], by);
      if (v !== null && isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
    }
    for (k = 0; k < rects.length; k++) {
      r = rects[k];
      if (!r.hasAttribute("data-mode-fill")) { r.setAttribute("data-mode-fill", r.getAttribute("fill")); }
      if (by === "mode") { r.setAttribute("fill", r.getAttribute("data-mode-fill")); continue; }
      v = figure(data.directions[r.getAttribute("data-d")].cells[r.getAttribute("data-i")], by);
      r.setAttribute("fill", v === null || !isFinite(v) ? "#bdbdbd" :
        shade(hi > lo ? (v - lo) / (hi - lo) : 0.5));
    }
    var scale = document.getElementById("scale");
    scale.textContent = by === "mode" ? "" : (lo <= hi ? "from " + fmt(lo, 4) + " (dark blue) to " +
      fmt(hi, 4) + " (yellow); grey: not meaningful in the cell's mode, or no value" :
      "no cell has a meaningful value; grey: not meaningful, or no value");
    document.body.setAttribute("data-colour", by);
  }
  var select = document.getElementById("colour-by");
  if (select) { select.addEventListener("change", function () { colourBy(select.value); }); }
  var m = /cell=(\d+):(\d+)/.exec(window.location.hash);
  if (m && byKey[m[1] + ":" + m[2]]) { show(byKey[m[1] + ":" + m[2]]); }
  document.body.setAttribute("data-ready", String(rects.length));
})();
"##;

/// The key to the boundary lines of the kinds in `boundaries`, in the page's words.
fn boundary_key(boundaries: &[Boundary]) -> String {
    let kinds = segment_kinds();
    let mut s = String::from(
        "<p id=\"boundary-key\">Lines across a row: where the mode changes between two cells, \
         located to 0.01 Hz (<code>boundaries.csv</code>).",
    );
    for (i, k) in kinds.iter().enumerate() {
        if !boundaries.iter().any(|b| kind_index(b.kind) == i) {
            continue;
        }
        let dash = k.dash.map_or_else(String::new, |(on, off)| {
            format!(" stroke-dasharray=\"{on} {off}\"")
        });
        let _ = write!(
            s,
            " <span class=\"kd\"><svg width=\"32\" height=\"14\" viewBox=\"0 0 32 14\" \
             aria-hidden=\"true\"><rect width=\"32\" height=\"14\" fill=\"{}\"/><line x1=\"2\" \
             y1=\"7\" x2=\"30\" y2=\"7\" stroke=\"{}\" stroke-width=\"2\"{dash}/></svg>{}</span>",
            css(k.color.contrast()),
            css(k.color),
            escape(&k.label)
        );
    }
    s.push_str("</p>\n");
    s
}

/// The bytes of `map.html` for `id` and its `cells` (missing cells drawn as not computed when
/// `partial`), with the counts of `summary` and the refined `boundaries` when there are some.
pub(crate) fn map_page(
    id: &MapIdentity,
    cells: &CellSet,
    summary: &Summary,
    partial: bool,
    slices: &[(usize, String)],
    boundaries: Option<&[Boundary]>,
) -> String {
    let dirs = id.sweep.directions();
    let total = id.num_cells() * dirs.len();
    let mut s = String::with_capacity(4096 + total * 400);
    let title = format!("{}: operating modes", id.scenario.name);
    let _ = write!(
        s,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\
         <title>{}</title><style>{STYLE}</style></head>\n\
         <body><script>window.onerror=function(m){{document.body.setAttribute(\
         'data-script-error',String(m));}};</script>\n<h1>{}</h1>\n",
        escape(&title),
        escape(&title)
    );
    if partial {
        let _ = writeln!(
            s,
            "<p class=\"partial\">PARTIAL: {} of {total} cells computed; the others are not \
             computed yet (compactor merge --partial). This is not a finished map.</p>",
            total - summary.not_computed
        );
    }

    let mut t = String::new();
    // Counts and legend.
    t.push_str("<h2>Modes</h2>\n<table id=\"counts\"><tr><th>mode</th>");
    for (dir, _) in &summary.counts {
        let head = if *dir == "none" {
            "cells".to_string()
        } else {
            format!("sweep {dir}")
        };
        let _ = write!(t, "<th>{}</th>", escape(&head));
    }
    t.push_str("</tr>\n");
    let modes: Vec<Mode> = summary.counts.first().map_or_else(
        || Mode::of_model(false).collect(),
        |(_, c)| c.iter().map(|e| e.0).collect(),
    );
    for (j, m) in modes.iter().enumerate() {
        let _ = write!(
            t,
            "<tr><td><span class=\"sw\" style=\"background:{}\"></span>{}</td>",
            css(mode_color(*m)),
            escape(m.label())
        );
        for (_, c) in &summary.counts {
            let _ = write!(t, "<td class=\"n\">{}</td>", c.get(j).map_or(0, |e| e.1));
        }
        t.push_str("</tr>\n");
    }
    if partial {
        let _ = writeln!(
            t,
            "<tr><td><span class=\"sw\" style=\"background:{}\"></span>not computed</td>\
             <td class=\"n\" colspan=\"{}\">{}</td></tr>",
            css(NOT_COMPUTED_COLOR),
            summary.counts.len().max(1),
            summary.not_computed
        );
    }
    t.push_str("</table>\n");

    // Inputs.
    let sc = &id.scenario;
    let mut rows: Vec<(String, String)> = vec![
        ("scenario".into(), format!("{} ({})", sc.name, sc.spec)),
        ("description".into(), sc.description.clone()),
        ("source".into(), sc.source.clone()),
    ];
    if !sc.overrides.is_empty() {
        rows.push(("--set".into(), sc.overrides.join(", ")));
    }
    for a in &id.axes {
        let (lo, hi) = (
            a.values.first().copied().unwrap_or(f64::NAN),
            a.values.last().copied().unwrap_or(f64::NAN),
        );
        let unit = if a.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", a.unit)
        };
        rows.push((
            format!("axis {}", a.name),
            format!(
                "{}, {} to {}{unit}",
                plural(a.values.len(), "value"),
                num(lo),
                num(hi)
            ),
        ));
    }
    rows.push(("sweep".into(), format!("{:?}", id.sweep).to_lowercase()));
    rows.push(("tool version".into(), id.tool_version.clone()));
    rows.push(("fingerprint".into(), id.fingerprint()));
    t.push_str("<h2>Inputs</h2>\n<table id=\"inputs\">");
    for (k, v) in rows {
        let _ = write!(t, "<tr><th>{}</th><td>{}</td></tr>", escape(&k), escape(&v));
    }
    t.push_str("</table>\n");
    // The journal holds the typed settings; the page lists their serialised fields.
    fn as_value<T: serde::Serialize>(v: &T) -> serde_json::Value {
        serde_json::to_value(v).unwrap_or_default()
    }
    // The machine, soil and load the map was computed for (an axis replaces its own value), and
    // the solver's and classifier's settings, one per row.
    let values: Vec<(String, String)> = sc
        .values
        .iter()
        .filter(|(_, v)| !v.is_null())
        .map(|(k, v)| (k.clone(), plain(v)))
        .collect();
    for (heading, table_id, entries) in [
        ("Machine, soil and load", "values", values),
        (
            "Integration tolerances",
            "tolerances",
            flat(&as_value(&id.tolerances)),
        ),
        (
            "Classification settings",
            "classify",
            flat(&as_value(&id.classify)),
        ),
    ] {
        let _ = write!(t, "<h2>{heading}</h2>\n<table id=\"{table_id}\">");
        for (k, v) in entries {
            // A dotted key may break after a dot, so the value beside it fits a phone's width.
            let _ = write!(
                t,
                "<tr><th>{}</th><td class=\"n\">{}</td></tr>",
                escape(&k).replace('.', ".<wbr>"),
                escape(&v)
            );
        }
        t.push_str("</table>\n");
    }

    if total > MAX_HTML_CELLS {
        let _ = writeln!(
            s,
            "<p>The map has {total} cells, more than the {MAX_HTML_CELLS} this page draws; the \
             pictures are in modes*.png and the figures in map.csv.</p>{t}</body></html>"
        );
        return s;
    }
    s.push_str(
        "<h2>Maps</h2>\n<p>Hover over, tap or tab to a cell for its figures; \
         <code>map.html#cell=0:I</code> opens with cell I selected.</p>\n\
         <p><label>Colour by <select id=\"colour-by\"><option value=\"mode\">operating mode\
         </option><option value=\"peak_force\">largest soil force [kN]</option><option \
         value=\"cmv\">CMV</option><option value=\"rmv\">RMV</option></select></label> \
         <span id=\"scale\"></span></p>\n\
         <div id=\"info\" role=\"status\" aria-live=\"polite\">no cell selected</div>\n",
    );
    for (first, fixed) in slices {
        for (d, &dir) in dirs.iter().enumerate() {
            let mut caption = "operating modes".to_string();
            if dir.is_some() {
                caption.push_str(&format!(", sweep {}", sweep_name(dir)));
            }
            if !fixed.is_empty() {
                caption.push_str(&format!(", {fixed}"));
            }
            let _ = writeln!(
                s,
                "<figure><figcaption>{}</figcaption>{}</figure>",
                escape(&caption),
                slice_svg(
                    id,
                    cells,
                    (d, dir),
                    *first,
                    &caption,
                    boundaries.unwrap_or_default()
                )
            );
        }
    }
    if let Some(b) = boundaries.filter(|b| !b.is_empty()) {
        s.push_str(&boundary_key(b));
    }
    s.push_str(&t);
    let _ = write!(
        s,
        "<script type=\"application/json\" id=\"cells-data\">{}</script>\n<script>{SCRIPT}</script>\n\
         </body></html>\n",
        cells_document(id, cells)
    );
    s
}

#[cfg(test)]
mod examples {
    /// The example that was in the docs.
    #[test]
    fn example_of_module_docs() {
        assert_eq!(
            crate::html::escape("a<b & \"c\""),
            "a&lt;b &amp; &quot;c&quot;"
        );
    }
}
