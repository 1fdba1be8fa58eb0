//! `compactor bifurcation`: the periodic orbits continued in frequency by Newton's method
//! ([`compactor_core::continuation`]), stable branches solid and unstable ones dashed, with their
//! period doublings, folds, Neimark–Sacker and grazing points, over the stroboscopic samples of
//! slow up and down sweeps by time stepping ([`compactor_core::map::BifurcationSpec`]); the leading
//! multiplier of every branch against frequency. CSV and PNG/SVG.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context as _;
use clap::{Args, ValueEnum};
use compactor_core::continuation::{follow_attractors, Branch, ContinuationOptions, SpecialKind};
use compactor_core::map::{BifurcationPoint, BifurcationSpec, BifurcationSpecError, Sweep};
use compactor_core::modes::ClassifyOptions;

use crate::accuracy_arg::ToleranceArgs;
use crate::context::Context;
use crate::export;
use crate::inputs::Inputs;
use crate::limits::MAX_MAP_CELLS;
use crate::mapping::hints::axis_unit_hint;
use crate::numfmt::{num, plural};
use crate::output::{path_component, OutputSet};
use crate::plot::{BranchLine, Figure, Marker, MarkerShape, PointSet, Rgb, Scatter, PALETTE};
use crate::range::{RangeSpec, Resolution};

mod files;
use crate::scenario_arg::{finite_f64, PointArgs, ScenarioArgs};
pub(crate) use files::{bifurcation_csv, branches_csv, special_points_csv, Provenance};

/// Examples shown under `compactor bifurcation --help`.
pub(crate) const AFTER_HELP: &str = "\
Examples:
  compactor bifurcation --scenario frame1 --freq 20..70 --m-a 250
  compactor bifurcation --scenario frame1 --freq 45..60:0.05 --m-a 250 --quantity v1
  compactor bifurcation --scenario frame3 --freq 30..60 --sweep up --samples 64

Writes into --out (default runs/bifurcation-SCENARIO):
  branches.csv        the continued orbits: branch, direction, period, freq_hz, sample,
                      peak_force_n, stable, multiplier_modulus, multiplier_arg_deg,
                      min_force_n, touchdowns, newton_iterations
  special_points.csv  branch, direction, kind (period_doubling, fold, neimark_sacker,
                      grazing), freq_hz, bracket_lo_hz, bracket_hi_hz, period,
                      multiplier_modulus, multiplier_arg_deg, stable_before, stable_after
  bifurcation.csv     the sweeps' samples: freq_hz, sweep, sample, peak_force_n, v1_m_s, error
  bifurcation.png/.svg  branches (stable solid, unstable dashed) and marked points over the
                      sweeps' samples (grey)
  multipliers.png/.svg  |mu| of each branch's leading multiplier against frequency
Every CSV row ends in scenario and overrides (e.g. frame1, c_e=5e4 m_a=1000); every title
names them.

A period doubling (PD) is where every other blow starts to differ (the plate jumps high and
low in turn); a fold (F) is where an orbit meets an unstable one and vanishes, so the machine
jumps to another motion, and back at another frequency (hysteresis); a Neimark-Sacker point
(NS) starts a slow beat; grazing (G) is lift-off appearing or disappearing.";

/// What the picture shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum Quantity {
    /// Largest soil force F_b of each sampled period.
    PeakForce,
    /// Plate velocity z1' at each period boundary (the Poincaré section).
    V1,
}

/// Which sweeps to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum Sweeps {
    /// Increasing frequency.
    Up,
    /// Decreasing frequency.
    Down,
    /// Both, in two colours.
    Both,
}

/// Arguments of `compactor bifurcation`.
#[derive(Debug, Clone, Args)]
pub(crate) struct BifurcationArgs {
    /// The scenario and its overrides.
    #[command(flatten)]
    pub(crate) scenario: ScenarioArgs,
    /// Static load m_a in kg (default: the scenario's).
    #[arg(long = "m-a", value_name = "KG", value_parser = finite_f64, help_heading = "Scenario")]
    pub(crate) m_a: Option<f64>,
    /// Frequencies in Hz (a range, default step 0.25; see `compactor map --help`).
    #[arg(long, value_name = "RANGE", allow_hyphen_values = true)]
    pub(crate) freq: RangeSpec,
    /// Sweep direction(s).
    #[arg(long, value_enum, default_value_t = Sweeps::Both)]
    pub(crate) sweep: Sweeps,
    /// The quantity drawn (the CSV has both).
    #[arg(long, value_enum, default_value_t = Quantity::PeakForce)]
    pub(crate) quantity: Quantity,
    /// Periods run at each frequency before sampling (at most 100000).
    #[arg(long, value_name = "N", default_value_t = 200)]
    pub(crate) transient: u64,
    /// Periods sampled at each frequency (1 to 10000).
    #[arg(long, value_name = "N", default_value_t = 32, value_parser = clap::value_parser!(u64).range(1..))]
    pub(crate) samples: u64,
    /// Skip the continuation of periodic orbits (sweeps only, as before issue 11).
    #[arg(long)]
    pub(crate) no_continuation: bool,
    #[command(flatten)]
    pub(crate) tol: ToleranceArgs,
    /// Output directory (default runs/bifurcation-SCENARIO).
    #[arg(long, value_name = "DIR")]
    pub(crate) out: Option<PathBuf>,
}

/// The files `bifurcation` writes into `--out`.
fn writes(name: &str) -> bool {
    matches!(
        name,
        "bifurcation.csv"
            | "branches.csv"
            | "special_points.csv"
            | "bifurcation.png"
            | "bifurcation.svg"
            | "multipliers.png"
            | "multipliers.svg"
    )
}

/// The frequency step of a sorted or unsorted grid (its smallest positive spacing), Hz; 0.25
/// for a single frequency.
fn step_of(freqs: &[f64]) -> f64 {
    let mut f = freqs.to_vec();
    f.sort_by(f64::total_cmp);
    f.windows(2)
        .map(|w| w[1] - w[0])
        .filter(|d| *d > 0.0)
        .fold(f64::INFINITY, f64::min)
        .min(0.25)
}

/// The short label of a special point in pictures and notes.
fn kind_label(kind: SpecialKind) -> &'static str {
    match kind {
        SpecialKind::PeriodDoubling => "period doubling (PD)",
        SpecialKind::Fold => "fold (F)",
        SpecialKind::NeimarkSacker => "Neimark-Sacker (NS)",
        SpecialKind::Grazing => "grazing (G)",
        _ => "special point",
    }
}

fn kind_code(kind: SpecialKind) -> &'static str {
    match kind {
        SpecialKind::PeriodDoubling => "PD",
        SpecialKind::Fold => "F",
        SpecialKind::NeimarkSacker => "NS",
        SpecialKind::Grazing => "G",
        _ => "?",
    }
}

/// The branch point nearest to `f_hz`.
fn nearest(b: &Branch, f_hz: f64) -> Option<&compactor_core::continuation::BranchPoint> {
    b.points.iter().min_by(|x, y| {
        (x.freq_hz - f_hz)
            .abs()
            .total_cmp(&(y.freq_hz - f_hz).abs())
    })
}

/// The colour of a branch of period `p`: one palette entry per power of two.
fn period_color(p: u32) -> Rgb {
    PALETTE[(p.max(1).ilog2() as usize) % 6]
}

/// Lines of every branch for `value(point, sample)` (a `None` ends a sample's line): one line
/// per sample of the orbit and per run of equal stability, solid where stable, dashed where not.
fn branch_lines<'a>(
    mut fig: Scatter<'a>,
    branches: &[(Sweep, Branch)],
    value: impl Fn(&compactor_core::continuation::BranchPoint, usize) -> Option<f64>,
) -> Scatter<'a> {
    for (_, b) in branches {
        let color = period_color(b.period);
        let samples = b
            .points
            .iter()
            .map(|p| p.peak_force_n.len())
            .max()
            .unwrap_or(1)
            .max(1);
        // Runs of equal stability, each sharing its end point with the next (no gaps).
        let mut start = 0;
        while start < b.points.len() {
            let stable = b.points[start].stable;
            let mut end = start;
            while end + 1 < b.points.len() && b.points[end + 1].stable == stable {
                end += 1;
            }
            let run = &b.points[start..=(end + 1).min(b.points.len() - 1)];
            for k in 0..samples {
                let (x, y): (Vec<f64>, Vec<f64>) = run
                    .iter()
                    .map(|p| (p.freq_hz, value(p, k).unwrap_or(f64::NAN)))
                    .unzip();
                if y.iter().all(|v| v.is_nan()) {
                    continue;
                }
                fig = fig.line(BranchLine {
                    name: format!(
                        "period {} {}",
                        b.period,
                        if stable { "stable" } else { "unstable" }
                    ),
                    x,
                    y,
                    color,
                    dashed: !stable,
                });
            }
            start = end + 1;
        }
    }
    fig
}

/// The key to the special points' codes the branches have, in the order PD, F, NS, G.
fn special_key<'a>(mut fig: Scatter<'a>, branches: &[(Sweep, Branch)]) -> Scatter<'a> {
    let kinds = [
        (SpecialKind::PeriodDoubling, "period doubling"),
        (SpecialKind::Fold, "fold: the orbit turns back"),
        (SpecialKind::NeimarkSacker, "Neimark-Sacker: a slow beat"),
        (SpecialKind::Grazing, "grazing: lift-off begins or ends"),
    ];
    for (kind, meaning) in kinds {
        if branches
            .iter()
            .any(|(_, b)| b.special.iter().any(|s| s.kind == kind))
        {
            fig = fig.key(kind_code(kind), meaning);
        }
    }
    fig
}

/// A marker per special point at `y(branch, f)` (or at its multiplier's modulus).
fn special_markers(
    branches: &[(Sweep, Branch)],
    y: impl Fn(&Branch, f64) -> Option<f64>,
) -> Vec<Marker> {
    let mut out = Vec::new();
    for (_, b) in branches {
        for sp in &b.special {
            let at = y(b, sp.freq_hz).unwrap_or(sp.multiplier.modulus());
            out.push(Marker::new(
                sp.freq_hz,
                at,
                MarkerShape::Circle,
                period_color(b.period),
                kind_code(sp.kind),
            ));
        }
    }
    out
}

/// A refused [`BifurcationSpec`] in the words of the command line: the flags that set it.
fn spec_error(e: &BifurcationSpecError) -> String {
    match e.setting {
        "freqs_hz" => format!(
            "--freq gives {} frequencies: expected {} (a coarser step or a narrower range)",
            e.value, e.expected
        ),
        "transient_periods" => format!("--transient {}: expected {}", e.value, e.expected),
        "sample_periods" => format!("--samples {}: expected {}", e.value, e.expected),
        _ => format!(
            "--freq, --transient and --samples give {} periods per sweep: expected {} (fewer \
             frequencies or a shorter --transient)",
            e.value, e.expected
        ),
    }
}

/// Runs `compactor bifurcation`.
pub(crate) fn run(args: &BifurcationArgs, ctx: &mut Context) -> anyhow::Result<()> {
    let start = Instant::now();
    let point = PointArgs {
        freq: None,
        m_a: args.m_a,
    };
    let scenario = args.scenario.resolve(&point)?;
    let replaced = ["exciter.freq_hz"];
    args.scenario.announce(ctx, &point, &scenario, &replaced);
    let freqs = args.freq.values("--freq", Resolution::Step(0.25))?;
    let goes_on = "the diagram is computed with the values as given";
    let p = compactor_core::map::AxisParam::FreqHz;
    if let Some(hint) = axis_unit_hint(&scenario.params, &p, &freqs, "--freq", goes_on) {
        ctx.warn(hint);
    }
    if freqs.len() < 2 {
        // One frequency has no branch to continue and no sweep to draw (it once wrote an
        // empty diagram with "0 continued branch(es)" and exit status 0).
        crate::usage_bail!(
            "--freq {}: a bifurcation diagram needs at least two frequencies, e.g. --freq \
             40..70 (for one operating point, `compactor simulate` or `compactor map`)",
            freqs[0]
        );
    }
    let spec = BifurcationSpec {
        freqs_hz: freqs.clone(),
        transient_periods: args.transient,
        sample_periods: args.samples,
    };
    if let Err(e) = spec.validate() {
        crate::usage_bail!("{}", spec_error(&e));
    }
    let sweeps = if args.sweep == Sweeps::Both { 2.0 } else { 1.0 };
    let samples = freqs.len() as f64 * args.samples as f64 * sweeps;
    if samples > MAX_MAP_CELLS as f64 {
        crate::usage_bail!(
            "--samples {} at {} frequencies gives {samples:.0} samples, more than the \
             {MAX_MAP_CELLS} one diagram may hold; give fewer --samples or a coarser --freq",
            args.samples,
            freqs.len()
        );
    }
    let tol = args.tol.tolerances();
    let out_path = args.out.clone().unwrap_or_else(|| {
        PathBuf::from(format!(
            "runs/bifurcation-{}",
            path_component(&scenario.name)
        ))
    });
    // Before the sweeps: no file of the diagram may replace the scenario file.
    let out_dir = Inputs::new()
        .scenario(args.scenario.spec())
        .check_dir("--out", &out_path, writes)?;
    let base = scenario.params;
    let quiet = ctx.global().quiet;
    let bar = crate::progress::bar(freqs.len() as u64 * sweeps as u64, "frequencies", quiet);
    let step = || bar.inc(1);
    let sweep = |d| spec.sweep(&base, d, tol, &step);
    let points: Vec<BifurcationPoint> = match args.sweep {
        Sweeps::Up => sweep(Sweep::Up)?,
        Sweeps::Down => sweep(Sweep::Down)?,
        Sweeps::Both => {
            let (up, down) = rayon::join(|| sweep(Sweep::Up), || sweep(Sweep::Down));
            let mut up = up?;
            up.extend(down?);
            up
        }
    };
    bar.finish_and_clear();
    let running = crate::progress::spinner("continuing the periodic orbits", quiet);
    let (lo, hi) = (
        freqs.iter().copied().fold(f64::INFINITY, f64::min),
        freqs.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    );
    let copts = ContinuationOptions {
        step_hz: step_of(&freqs).min(ContinuationOptions::default().step_hz),
        ..ContinuationOptions::default()
    };
    let classify = ClassifyOptions::default();
    let follow = |from: f64, to: f64| follow_attractors(&base, from, to, tol, &classify, &copts);
    let mut branches: Vec<(Sweep, Branch)> = Vec::new();
    if !args.no_continuation && hi > lo {
        let (up, down) = match args.sweep {
            Sweeps::Up => (Some(follow(lo, hi)), None),
            Sweeps::Down => (None, Some(follow(hi, lo))),
            Sweeps::Both => {
                let (u, d) = rayon::join(|| follow(lo, hi), || follow(hi, lo));
                (Some(u), Some(d))
            }
        };
        running.finish_and_clear();
        for (dir, r) in [(Sweep::Up, up), (Sweep::Down, down)] {
            match r {
                Some(Ok(bs)) => branches.extend(bs.into_iter().map(|b| (dir, b))),
                Some(Err(e)) => ctx.warn(format!(
                    "no continuation {}: {e}",
                    if dir == Sweep::Up {
                        "upwards"
                    } else {
                        "downwards"
                    }
                )),
                None => {}
            }
        }
    }
    running.finish_and_clear();
    if out_path.join("bifurcation.csv").is_file() {
        // With --out given, the user chose this directory: no advice to give it.
        let keep = if args.out.is_none() {
            " (give --out to keep both)"
        } else {
            ""
        };
        ctx.note(format!(
            "{} held an earlier bifurcation diagram: replaced by this one{keep}",
            out_path.display()
        ));
    }
    let tag = Provenance::new(&scenario.name, &args.scenario.override_strings(&point));
    let mut files = vec![export::file(
        "bifurcation.csv",
        bifurcation_csv(&points, &tag)?,
    )];
    if !args.no_continuation {
        files.push(export::file("branches.csv", branches_csv(&branches, &tag)?));
        let special = special_points_csv(&branches, &tag)?;
        files.push(export::file("special_points.csv", special));
    }

    let (label, scale) = match args.quantity {
        Quantity::PeakForce => ("peak F_b per period [kN]", 1e-3),
        Quantity::V1 => ("plate velocity z1' at the section [m/s]", 1.0),
    };
    let mut series: Vec<(&str, Vec<f64>, Vec<f64>)> = Vec::new();
    for (dir, name) in [(Sweep::Up, "sweep up"), (Sweep::Down, "sweep down")] {
        let (mut x, mut y) = (Vec::new(), Vec::new());
        for p in points.iter().filter(|p| p.sweep == dir) {
            let v = match args.quantity {
                Quantity::PeakForce => &p.peak_force_n,
                Quantity::V1 => &p.v1_section_m_s,
            };
            for s in v {
                x.push(p.freq_hz);
                y.push(s * scale);
            }
        }
        if points.iter().any(|p| p.sweep == dir) {
            series.push((name, x, y));
        }
    }
    let for_what = tag.title(base.load.added_mass_kg);
    let mut fig = Scatter::new("f [Hz]", label).title(format!("{for_what}: bifurcation diagram"));
    let grey = [Rgb::hex(0x9A9A9A), Rgb::hex(0xC8C8C8)];
    for (i, (name, x, y)) in series.iter().enumerate() {
        let color = if branches.is_empty() {
            PALETTE[i % 2]
        } else {
            grey[i % 2]
        };
        fig = fig.set(PointSet::new(*name, x, y).color(color));
    }
    if matches!(args.quantity, Quantity::PeakForce) {
        // The k-th largest peak of the orbit: which exciter period of the orbit comes first
        // depends on where its section lies, which moves along the branch.
        fig = branch_lines(fig, &branches, |p, k| {
            let mut v = p.peak_force_n.clone();
            v.sort_by(|a, b| b.total_cmp(a));
            v.get(k).map(|v| v * 1e-3)
        });
        fig = special_key(fig, &branches);
        fig = fig.markers(special_markers(&branches, |b, f| {
            nearest(b, f).and_then(|p| {
                p.peak_force_n
                    .iter()
                    .copied()
                    .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.max(v))))
                    .map(|v| v * 1e-3)
            })
        }));
    }
    let figure = fig.rendered("bifurcation");
    files.extend(figure.context("drawing the bifurcation diagram")?);
    if !branches.is_empty() {
        let mut m = Scatter::new("f [Hz]", "leading multiplier |μ|")
            .title(format!(
                "{for_what}: leading Floquet multiplier of each branch (|μ| < 1: stable)"
            ))
            .reference(1.0);
        m = branch_lines(m, &branches, |p, k| (k == 0).then(|| p.leading.modulus()));
        m = special_key(m, &branches);
        m = m.markers(special_markers(&branches, |_, _| None));
        files.extend(
            m.rendered("multipliers")
                .context("drawing the multipliers")?,
        );
    }
    let set = OutputSet::begin_checked(&out_dir)?;
    set.dir().write_files(&files)?;
    let out = set.path().to_path_buf();
    set.commit()?;

    for (dir, b) in &branches {
        for sp in &b.special {
            ctx.note(format!(
                // The multiplier is the near side's of the bracket: at a fold |μ| - 1 goes as
                // the square root of the distance, so it reads 0.97 there, not 1.
                "{} {} at {} Hz on the period-{} branch ({}; |μ| = {:.3} just before it)",
                if *dir == Sweep::Up { "up:" } else { "down:" },
                kind_label(sp.kind),
                num((sp.freq_hz * 1000.0).round() / 1000.0),
                sp.period,
                match (sp.stable_before, sp.stable_after) {
                    (true, false) => "loses stability",
                    (false, true) => "becomes stable",
                    (true, true) => "stays stable",
                    (false, false) => "stays unstable",
                },
                sp.multiplier.modulus()
            ));
        }
    }
    let failed: Vec<&BifurcationPoint> = points.iter().filter(|p| p.error.is_some()).collect();
    ctx.note(format!(
        "{} x {} and {} in {:.1} s; wrote {} in {}",
        plural(freqs.len(), "frequency"),
        plural(series.len(), "sweep"),
        plural(branches.len(), "continued branch"),
        start.elapsed().as_secs_f64(),
        if args.no_continuation {
            "bifurcation.csv and bifurcation.png/.svg"
        } else {
            "branches.csv, special_points.csv, bifurcation.csv, bifurcation.png/.svg and \
             multipliers.png/.svg"
        },
        out.display()
    ));
    if let Some(p) = failed.first() {
        let error = p.error.clone().unwrap_or_default();
        let advice = crate::limits::step_budget_advice(&error).map(|a| format!("; {a}"));
        ctx.warn(format!(
            "{} failed (the sweep restarted from rest after each), e.g. f = {} Hz: {error}{}",
            plural(failed.len(), "frequency"),
            num(p.freq_hz),
            advice.unwrap_or_default()
        ));
    }
    Ok(())
}
