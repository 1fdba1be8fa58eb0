//! `compactor bifurcation`: stroboscopic samples against frequency, sweeping up and down with
//! continuation ([`compactor_core::map::bifurcation`]), as CSV and a two-colour scatter plot.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context as _;
use clap::{Args, ValueEnum};
use compactor_core::map::{bifurcation, BifurcationPoint, Sweep};
use compactor_core::ode::Tolerances;

use crate::app::Context;
use crate::limits::MAX_MAP_CELLS;
use crate::mapfiles::csv_float;
use crate::numfmt::num;
use crate::output::{path_component, OutputSet};
use crate::plot::{Figure, PointSet, Scatter};
use crate::range::{RangeSpec, Resolution};
use crate::scenario_arg::{finite_f64, load_scenario, scenario_line, spec_or_default, Overrides};

/// Examples shown under `compactor bifurcation --help`.
pub const AFTER_HELP: &str = "\
Examples:
  compactor bifurcation --scenario frame1 --freq 20..70 --m-a 250
  compactor bifurcation --scenario frame1 --freq 45..60:0.05 --m-a 250 --quantity v1
  compactor bifurcation --scenario frame3 --freq 30..60 --sweep up --samples 64

Writes into --out (default runs/bifurcation-SCENARIO): bifurcation.csv (freq_hz, sweep,
sample, peak_force_n, v1_m_s, error) and bifurcation.png/.svg.";

/// What the picture shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Quantity {
    /// Largest soil force F_b of each sampled period.
    PeakForce,
    /// Plate velocity z1' at each period boundary (the Poincaré section).
    V1,
}

/// Which sweeps to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Sweeps {
    /// Increasing frequency.
    Up,
    /// Decreasing frequency.
    Down,
    /// Both, in two colours.
    Both,
}

/// Arguments of `compactor bifurcation`.
#[derive(Debug, Clone, Args)]
pub struct BifurcationArgs {
    /// A bundled scenario (frame1, frame2, frame3) or the path of a scenario TOML file
    /// [default: frame1].
    #[arg(long, value_name = "NAME|PATH", help_heading = "Scenario")]
    pub scenario: Option<String>,
    /// Override a scenario value, KEY=VALUE (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE", help_heading = "Scenario")]
    pub set: Vec<String>,
    /// Static load m_a in kg (default: the scenario's).
    #[arg(long = "m-a", value_name = "KG", value_parser = finite_f64, help_heading = "Scenario")]
    pub m_a: Option<f64>,
    /// Frequencies in Hz (a range, default step 0.25; see `compactor map --help`).
    #[arg(long, value_name = "RANGE", allow_hyphen_values = true)]
    pub freq: RangeSpec,
    /// Sweep direction(s).
    #[arg(long, value_enum, default_value_t = Sweeps::Both)]
    pub sweep: Sweeps,
    /// The quantity drawn (the CSV has both).
    #[arg(long, value_enum, default_value_t = Quantity::PeakForce)]
    pub quantity: Quantity,
    /// Periods run at each frequency before sampling.
    #[arg(long, value_name = "N", default_value_t = 200)]
    pub transient: u64,
    /// Periods sampled at each frequency.
    #[arg(long, value_name = "N", default_value_t = 32, value_parser = clap::value_parser!(u64).range(1..))]
    pub samples: u64,
    /// Relative tolerance of the integrator (default 1e-8).
    #[arg(long, value_name = "TOL")]
    pub rtol: Option<f64>,
    /// Output directory (default runs/bifurcation-SCENARIO).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// The bytes of `bifurcation.csv`.
pub fn bifurcation_csv(points: &[BifurcationPoint]) -> anyhow::Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "freq_hz",
        "sweep",
        "sample",
        "peak_force_n",
        "v1_m_s",
        "error",
    ])?;
    for p in points {
        let sweep = if p.sweep == Sweep::Up { "up" } else { "down" };
        let n = p.peak_force_n.len().max(p.v1_section_m_s.len());
        let f = csv_float(p.freq_hz);
        if n == 0 {
            let e = p.error.clone().unwrap_or_default();
            w.write_record([f.as_str(), sweep, "", "", "", e.as_str()])?;
        }
        for i in 0..n {
            let get = |v: &[f64]| v.get(i).map(|x| csv_float(*x)).unwrap_or_default();
            let e = if i == 0 {
                p.error.clone().unwrap_or_default()
            } else {
                String::new()
            };
            w.write_record([
                f.clone(),
                sweep.to_string(),
                i.to_string(),
                get(&p.peak_force_n),
                get(&p.v1_section_m_s),
                e,
            ])?;
        }
    }
    w.into_inner().map_err(|e| anyhow::anyhow!("{e}"))
}

/// Runs `compactor bifurcation`.
pub fn run(args: &BifurcationArgs, ctx: &mut Context) -> anyhow::Result<()> {
    let start = Instant::now();
    let overrides = Overrides {
        set: args.set.clone(),
        m_a: args.m_a,
        freq: None,
    };
    let scenario = load_scenario(spec_or_default(args.scenario.as_deref()), &overrides)?;
    ctx.info(scenario_line(args.scenario.as_deref(), &scenario.name));
    let freqs = args.freq.values("--freq", Resolution::Step(0.25))?;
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
    let tol = Tolerances {
        rtol: args.rtol.unwrap_or(Tolerances::default().rtol),
        ..Tolerances::default()
    };
    if !(tol.rtol.is_finite() && tol.rtol > 0.0) {
        anyhow::bail!("--rtol {}: expected a number above 0", tol.rtol);
    }
    let base = scenario.params;
    let sweep = |d| bifurcation(&base, &freqs, d, tol, args.transient, args.samples);
    let points: Vec<BifurcationPoint> = match args.sweep {
        Sweeps::Up => sweep(Sweep::Up),
        Sweeps::Down => sweep(Sweep::Down),
        Sweeps::Both => {
            let (mut up, down) = rayon::join(|| sweep(Sweep::Up), || sweep(Sweep::Down));
            up.extend(down);
            up
        }
    };
    let out_path = args.out.clone().unwrap_or_else(|| {
        PathBuf::from(format!(
            "runs/bifurcation-{}",
            path_component(&scenario.name)
        ))
    });
    let set = OutputSet::begin(&out_path)?;
    let out = set.dir();
    out.write_bytes("bifurcation.csv", &bifurcation_csv(&points)?)?;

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
    let mut fig = Scatter::new("f [Hz]", label).title(format!(
        "{}: bifurcation diagram, m_a = {} kg",
        scenario.name,
        num(base.load.added_mass_kg)
    ));
    for (i, (name, x, y)) in series.iter().enumerate() {
        fig = fig.set(PointSet::new(*name, x, y).color(crate::plot::PALETTE[i % 2]));
    }
    fig.save_in(out, "bifurcation")
        .context("drawing the bifurcation diagram")?;
    let out = set.path().to_path_buf();
    set.commit()?;

    let failed: Vec<&BifurcationPoint> = points.iter().filter(|p| p.error.is_some()).collect();
    ctx.note(format!(
        "{} frequencies x {} sweep(s) in {:.1} s; wrote bifurcation.csv and bifurcation.png/.svg \
         in {}",
        freqs.len(),
        series.len(),
        start.elapsed().as_secs_f64(),
        out.display()
    ));
    if let Some(p) = failed.first() {
        ctx.warn(format!(
            "{} frequencies failed (the sweep restarted from rest after each), e.g. f = {} Hz: {}",
            failed.len(),
            num(p.freq_hz),
            p.error.clone().unwrap_or_default()
        ));
    }
    Ok(())
}
