//! `compactor calibrate`: the compaction values (CMV, RMV, k_B, Omega) against soil stiffness at
//! the scenario's operating point, with the mode along the curve, where each value is usable and
//! how far the scenario's k_e sits from the nearest mode change. The curve is the core's
//! ([`compactor_core::ccc::calibrate`]); this file parses, runs it on a rayon pool and writes
//! `calibration.csv`, `calibration.png/.svg` and the report.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use clap::Args;
use compactor_core::ccc::calibration::{Calibration, MAX_POINTS};
use compactor_core::ccc::{calibrate, CalibrationSpec, Quantity};
use compactor_core::modes::Mode;

use crate::context::Context;
use crate::export;
use crate::inputs::Inputs;
use crate::limits::{parse_threads, worker_pool};
use crate::mapping::files::csv_float;
use crate::numfmt::num;
use crate::output::{path_component, OutputSet};
use crate::plot::{mode_color, Figure, LinePlot, Panel, Rgb, Series, Strip, PALETTE};
use crate::scenario_arg::{PointArgs, ScenarioArgs};

/// Examples shown under `compactor calibrate --help`.
pub(crate) const AFTER_HELP: &str = "\
Examples:
  compactor calibrate --scenario frame1
  compactor calibrate --scenario frame3 --m-a 1000 --freq 35 --k-e 0.5..3 --points 41
  compactor calibrate --scenario frame1 --set k_p=inf --set e=0.004 --m-a 3000 --out runs/cal

The soil stiffness k_e runs log-spaced from LO to HI times the scenario's (its own k_e one of the
points); c_e and k_p follow as `map --k-e` scales them (c_e ∝ √k_e, k_p/k_e kept). A value is
usable where it is meaningful in its mode (docs/ccc.md) and rises with k_e (the finite difference
to the neighbours in the same mode). Each mode change between neighbours is located by bisection
of the classifier to --width of k_e.

Writes into --out (default runs/calibrate-SCENARIO):
  calibration.csv      one row per point: k_e_n_per_m, scenario, mode, period, then for cmv, rmv,
                       k_b_n_per_m and omega_j the value, its flag (why it is not meaningful) and
                       the sign of d(value)/d(k_e) (+, -, 0, empty without a neighbour in the same
                       mode), and error
  calibration.png/.svg each value against k_e over the mode bands, the scenario's k_e marked
The report on stdout: the mode changes, the distance of the scenario's k_e to the nearest one,
and the k_e ranges where each value is usable.";

/// Arguments of `compactor calibrate`.
#[derive(Debug, Clone, Args)]
pub(crate) struct CalibrateArgs {
    /// The scenario: its operating point (f, m_a, e) and soil.
    #[command(flatten)]
    pub(crate) scenario: ScenarioArgs,
    /// The operating point, when not the scenario's.
    #[command(flatten)]
    pub(crate) point: PointArgs,
    /// The range of k_e as factors of the scenario's, LO..HI with LO <= 1 <= HI.
    #[arg(long = "k-e", value_name = "LO..HI", default_value = "0.5..3")]
    pub(crate) k_e: String,
    /// Points along the curve (log-spaced; the scenario's k_e is added when it is not one).
    #[arg(long, value_name = "N", default_value_t = 25)]
    pub(crate) points: usize,
    /// Relative width of k_e to which each mode change is located.
    #[arg(long, value_name = "REL", default_value_t = 1e-3)]
    pub(crate) width: f64,
    /// Worker threads (default: one per core; at most 4 per core).
    #[arg(long, value_name = "N", value_parser = parse_threads)]
    pub(crate) threads: Option<usize>,
    /// Output directory (default runs/calibrate-SCENARIO).
    #[arg(long, value_name = "DIR")]
    pub(crate) out: Option<PathBuf>,
}

/// The files `calibrate` writes into `--out`.
fn writes(name: &str) -> bool {
    matches!(
        name,
        "calibration.csv" | "calibration.png" | "calibration.svg"
    )
}

/// `LO..HI` of `--k-e`.
fn parse_factors(text: &str) -> anyhow::Result<(f64, f64)> {
    let bad = || {
        crate::context::UsageError(format!(
            "--k-e {text}: expected LO..HI, factors of the scenario's k_e with 0 < LO <= 1 <= HI \
             and LO < HI, e.g. --k-e 0.5..3"
        ))
    };
    let (a, b) = text.split_once("..").ok_or_else(bad)?;
    let (lo, hi): (f64, f64) = match (a.trim().parse(), b.trim().parse()) {
        (Ok(lo), Ok(hi)) => (lo, hi),
        _ => return Err(bad().into()),
    };
    if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo <= 1.0 && hi >= 1.0 && lo < hi) {
        return Err(bad().into());
    }
    Ok((lo, hi))
}

fn sign(s: f64) -> &'static str {
    if s > 0.0 {
        "+"
    } else if s < 0.0 {
        "-"
    } else if s == 0.0 {
        "0"
    } else {
        ""
    }
}

/// The bytes of `calibration.csv`.
pub(crate) fn calibration_csv(cal: &Calibration) -> Vec<u8> {
    let mut s = String::from("k_e_n_per_m,scenario,mode,period");
    for q in ["cmv", "rmv", "k_b_n_per_m", "omega_j"] {
        let short = q.split('_').next().unwrap_or(q);
        let short = if q.starts_with("k_b") { "k_b" } else { short };
        let _ = write!(s, ",{q},{short}_flag,{short}_slope_sign");
    }
    s.push_str(",error\n");
    for p in &cal.points {
        let _ = write!(
            s,
            "{},{},{},{}",
            csv_float(p.k_e_n_per_m),
            p.scenario,
            p.mode.name(),
            p.period.map(|p| p.to_string()).unwrap_or_default()
        );
        for q in Quantity::ALL {
            let flag = p
                .values
                .and_then(|v| v.get(q).invalid)
                .map_or("", |i| i.name());
            let _ = write!(s, ",{},{flag},{}", csv_float(p.value(q)), sign(p.slope(q)));
        }
        let error = p
            .error
            .clone()
            .unwrap_or_default()
            .replace(['\n', ','], " ");
        let _ = writeln!(s, ",{error}");
    }
    s.into_bytes()
}

/// A lighter tint of `c` (towards white), for the values that are not meaningful.
fn tint(c: Rgb) -> Rgb {
    let t = |v: u8| (f64::from(v) + 0.62 * (255.0 - f64::from(v))).round() as u8;
    Rgb(t(c.0), t(c.1), t(c.2))
}

fn mode_label(m: Mode) -> String {
    if m == Mode::Unresolved {
        "irregular".into()
    } else {
        m.label().into()
    }
}

/// The mode bands: each point's mode from the change (or the midpoint) before it to the one
/// after it, MN/m.
fn mode_strip(cal: &Calibration) -> Strip {
    let pts = &cal.points;
    let edge = |i: usize| -> f64 {
        // The boundary between points i and i + 1.
        cal.changes
            .iter()
            .find(|c| c.between.0 == i)
            .map_or((pts[i].k_e_n_per_m * pts[i + 1].k_e_n_per_m).sqrt(), |c| {
                c.at_n_per_m
            })
    };
    let n = pts.len();
    let intervals = (0..n)
        .map(|i| {
            let lo = if i == 0 {
                pts[0].k_e_n_per_m
            } else {
                edge(i - 1)
            };
            let hi = if i + 1 == n {
                pts[n - 1].k_e_n_per_m
            } else {
                edge(i)
            };
            (lo / 1e6, hi / 1e6, mode_color(pts[i].mode))
        })
        .collect();
    Strip {
        label: "mode".into(),
        intervals,
        legend: Mode::ALL
            .iter()
            .filter(|m| pts.iter().any(|p| p.mode == **m))
            .map(|&m| (mode_color(m), mode_label(m)))
            .collect(),
    }
}

/// The words for the nearest change: `at X MN/m (+Y %, double jump -> ...)`.
fn nearest_words(cal: &Calibration) -> String {
    match cal.nearest {
        Some(n) => {
            let c = &cal.changes[n.change];
            format!(
                "{} MN/m ({:+.1} %: {} -> {})",
                num(c.at_n_per_m / 1e6),
                100.0 * n.relative,
                mode_label(c.from),
                mode_label(c.to)
            )
        }
        None => "none in the range".into(),
    }
}

/// `calibration.png` and `.svg` as bytes.
pub(crate) fn render_calibration(
    name: &str,
    cal: &Calibration,
) -> anyhow::Result<Vec<(String, Vec<u8>)>> {
    let x: Vec<f64> = cal.points.iter().map(|p| p.k_e_n_per_m / 1e6).collect();
    let panels = [
        (Quantity::Cmv, "CMV [-]", "CMV", 1.0, PALETTE[0]),
        (Quantity::Rmv, "RMV [-]", "RMV", 1.0, PALETTE[1]),
        (Quantity::KB, "k_B [MN/m]", "k_B", 1e6, PALETTE[2]),
        (
            Quantity::Omega,
            "Omega [J per period]",
            "Omega",
            1.0,
            PALETTE[4],
        ),
    ];
    let k0 = cal.scenario_k_e_n_per_m / 1e6;
    let mark_x = [k0, k0];
    let ys: Vec<[Vec<f64>; 3]> = panels
        .iter()
        .map(|&(q, _, _, scale, _)| {
            let pick = |meaningful: bool| -> Vec<f64> {
                cal.points
                    .iter()
                    .map(|p| {
                        if p.meaningful(q) == meaningful {
                            p.value(q) / scale
                        } else {
                            f64::NAN
                        }
                    })
                    .collect()
            };
            let all: Vec<f64> = cal
                .points
                .iter()
                .map(|p| p.value(q) / scale)
                .filter(|v| v.is_finite())
                .collect();
            let lo = all.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = all.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let mark = if lo.is_finite() {
                vec![lo, hi]
            } else {
                vec![f64::NAN; 2]
            };
            [pick(true), pick(false), mark]
        })
        .collect();
    let mut fig = LinePlot::new("k_e [MN/m]")
        .title(format!(
            "{name}: values vs k_e; grey: scenario's {} MN/m; nearest mode change {}",
            num(k0),
            match cal.nearest {
                Some(n) => format!(
                    "{} MN/m ({:+.1} %)",
                    num((cal.changes[n.change].at_n_per_m / 1e4).round() / 1e2),
                    100.0 * n.relative
                ),
                None => "none in the range".into(),
            }
        ))
        .size(1000, 110 + 4 * 220 + 74);
    for (&(_, label, short, _, color), [good, bad, mark]) in panels.iter().zip(&ys) {
        fig = fig.panel(
            Panel::new(label)
                .series(Series::new(short, &x, good).color(color))
                .series(Series::new(format!("{short}, not meaningful"), &x, bad).color(tint(color)))
                .series(Series::new("scenario k_e", &mark_x, mark).color(Rgb::hex(0x808080))),
        );
    }
    fig = fig.strip(mode_strip(cal));
    let mut files = Vec::new();
    files.extend(fig.rendered("calibration")?);
    Ok(files)
}

/// The report: the changes, the nearest one, and where each value is usable.
pub(crate) fn report(name: &str, cal: &Calibration) -> String {
    let mut s = String::new();
    let mn = |k: f64| num((k / 1e6 * 1e4).round() / 1e4);
    let (first, last) = (&cal.points[0], &cal.points[cal.points.len() - 1]);
    let here = cal
        .scenario_point()
        .map_or("?".into(), |p| mode_label(p.mode));
    let _ = writeln!(
        s,
        "calibration of {name}: k_e {} .. {} MN/m, {} points; the scenario's k_e {} MN/m is in {here}",
        mn(first.k_e_n_per_m),
        mn(last.k_e_n_per_m),
        cal.points.len(),
        mn(cal.scenario_k_e_n_per_m)
    );
    if cal.changes.is_empty() {
        let _ = writeln!(s, "mode changes: none between the points");
    } else {
        let _ = writeln!(
            s,
            "mode changes (located to {} % of k_e):",
            num(100.0 * cal.rel_width)
        );
        for c in &cal.changes {
            let _ = writeln!(
                s,
                "  at {} MN/m ({} .. {}): {} -> {}",
                mn(c.at_n_per_m),
                mn(c.bracket_n_per_m[0]),
                mn(c.bracket_n_per_m[1]),
                mode_label(c.from),
                mode_label(c.to)
            );
        }
    }
    let _ = writeln!(
        s,
        "nearest mode change to the scenario's k_e: {}",
        nearest_words(cal)
    );
    let _ = writeln!(s, "usable (meaningful in its mode and rising with k_e):");
    for (q, label) in Quantity::ALL.iter().zip(["CMV", "RMV", "k_B", "Omega"]) {
        let ranges: Vec<String> = cal
            .usable(*q)
            .iter()
            .map(|r| format!("{} .. {} MN/m", mn(r.from_n_per_m), mn(r.to_n_per_m)))
            .collect();
        let turns: Vec<String> = cal.turns(*q).iter().map(|&k| mn(k)).collect();
        let turns = if turns.is_empty() {
            String::new()
        } else {
            format!("; turns within a mode near {} MN/m", turns.join(", "))
        };
        let _ = writeln!(
            s,
            "  {label:<5} {}{turns}",
            if ranges.is_empty() {
                "nowhere".into()
            } else {
                ranges.join(", ")
            }
        );
    }
    let failed = cal.points.iter().filter(|p| p.values.is_none()).count();
    if failed > 0 {
        let _ = writeln!(
            s,
            "{failed} points without values (see error in calibration.csv)"
        );
    }
    s
}

/// Runs `compactor calibrate`.
pub(crate) fn run(args: &CalibrateArgs, ctx: &mut Context) -> anyhow::Result<()> {
    let start = Instant::now();
    let factors = parse_factors(&args.k_e)?;
    if !(3..=MAX_POINTS).contains(&args.points) {
        crate::usage_bail!("--points {}: expected 3 to {MAX_POINTS}", args.points);
    }
    if !(args.width.is_finite() && (1e-9..=0.5).contains(&args.width)) {
        crate::usage_bail!(
            "--width {}: expected a relative width of k_e from 1e-9 to 0.5",
            args.width
        );
    }
    let scenario = args.scenario.resolve(&args.point)?;
    args.scenario.announce(ctx, &args.point, &scenario, &[]);
    let mut spec = CalibrationSpec::new(scenario.params);
    spec.factors = factors;
    spec.points = args.points;
    spec.rel_width = args.width;
    if let Err(e) = spec.validate() {
        let flag = match e.setting {
            "factors" => "--k-e",
            "points" => "--points",
            "rel_width" => "--width",
            _ => "--scenario",
        };
        crate::usage_bail!("{flag} {}: expected {}", e.value, e.expected);
    }
    let out_path = args.out.clone().unwrap_or_else(|| {
        PathBuf::from(format!("runs/calibrate-{}", path_component(&scenario.name)))
    });
    let out_dir = Inputs::new()
        .scenario(args.scenario.spec())
        .check_dir("--out", &out_path, writes)?;
    let pool = worker_pool(args.threads)?;
    let running = crate::progress::spinner("computing the calibration curve", ctx.global().quiet);
    let cal = pool.install(|| calibrate(&spec))?;
    running.finish_and_clear();
    let mut files = vec![export::file("calibration.csv", calibration_csv(&cal))];
    files.extend(render_calibration(&scenario.name, &cal)?);
    let set = OutputSet::begin_checked(&out_dir)?;
    set.dir().write_files(&files)?;
    let out = set.path().to_path_buf();
    set.commit()?;
    write!(ctx.out, "{}", report(&scenario.name, &cal))?;
    ctx.note(format!(
        "{} classifications in {:.1} s; wrote calibration.csv and calibration.png/.svg in {}",
        cal.evaluations,
        start.elapsed().as_secs_f64(),
        out.display()
    ));
    let failed = cal.points.iter().filter(|p| p.values.is_none()).count();
    if failed > 0 {
        ctx.warn(format!(
            "{failed} of {} points have no values (the run failed; calibration.csv says why)",
            cal.points.len()
        ));
    }
    Ok(())
}
