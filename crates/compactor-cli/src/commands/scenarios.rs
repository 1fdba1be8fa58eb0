//! `compactor scenarios`: list the bundled scenarios, or show one (or all) in full.

use anyhow::{bail, Context as _};
use clap::Args;
use compactor_core::cone::ConeSoil;
use compactor_core::params::{LoadMode, ModelParams};
use compactor_core::Scenario;

use crate::context::Context;
use crate::numfmt::num;
use crate::scenario_arg::{bundled_names, load_scenario_any_model, Overrides, PointArgs, Warnings};

/// Examples shown under `compactor scenarios --help`.
pub(crate) const AFTER_HELP: &str = "\
Examples:
  compactor scenarios                                  names and descriptions
  compactor scenarios --verbose                        every parameter of every bundled scenario
  compactor scenarios --scenario frame1 --m-a 250      one scenario, with an override
  compactor scenarios --scenario ./my-plate.toml       check and show your own file
  compactor scenarios --scenario frame3 --json         as JSON, for scripts";

/// Arguments of `compactor scenarios`.
#[derive(Debug, Clone, Args)]
pub(crate) struct ScenariosArgs {
    /// Show every parameter, including the soil's k_e and c_e derived from the cone model.
    #[arg(long, short)]
    pub(crate) verbose: bool,
    /// Show only this scenario (a bundled name or a TOML path); implies --verbose.
    #[arg(long, value_name = "NAME|PATH", help_heading = "Scenario")]
    pub(crate) scenario: Option<String>,
    /// Print JSON (one array of scenarios) instead of text.
    #[arg(long)]
    pub(crate) json: bool,
    /// Overrides applied to every scenario shown.
    #[command(flatten)]
    pub(crate) overrides: Overrides,
    /// The operating point, when not the scenarios'.
    #[command(flatten)]
    pub(crate) point: PointArgs,
}

/// Runs `compactor scenarios`.
pub(crate) fn run(args: &ScenariosArgs, ctx: &mut Context) -> anyhow::Result<()> {
    let scenarios = selected(args, ctx)?;
    let verbose = args.verbose || args.scenario.is_some() || !args.overrides.is_empty(&args.point);
    let overrides = args.overrides.to_strings(&args.point);
    for (spec, s) in &scenarios {
        // Worded as the other commands word them, with the scenario named beside an override
        // (a listing shows several); a bundled scenario never comes from a failed fit.
        let warnings = Warnings {
            spec,
            overrides: &overrides,
            replaced: &[],
            name_scenario: true,
            goes_on: "a command would run with the value as given",
        };
        for w in warnings.of(s) {
            ctx.warn(w);
        }
    }
    let scenarios: Vec<Scenario> = scenarios.into_iter().map(|(_, s)| s).collect();
    if args.json {
        serde_json::to_writer_pretty(&mut *ctx.out, &scenarios)
            .context("writing JSON to stdout")?;
        writeln!(ctx.out)?;
    } else if verbose {
        for (i, s) in scenarios.iter().enumerate() {
            if i > 0 {
                writeln!(ctx.out)?;
            }
            ctx.out.write_all(describe(s).as_bytes())?;
        }
    } else {
        ctx.out.write_all(list(&scenarios).as_bytes())?;
    }
    Ok(())
}

/// The scenarios to show, each with the spec it was loaded from. All the bundled ones: an
/// override that one of them refuses (a cone key on a scenario without a cone) leaves that one
/// out with a warning rather than the whole list; an error only when every one refuses.
fn selected(args: &ScenariosArgs, ctx: &mut Context) -> anyhow::Result<Vec<(String, Scenario)>> {
    match &args.scenario {
        Some(spec) => Ok(vec![(
            spec.clone(),
            load_scenario_any_model(spec, &args.overrides, &args.point)?,
        )]),
        None => {
            let mut shown = Vec::new();
            let mut refused = Vec::new();
            for name in bundled_names() {
                match load_scenario_any_model(name, &args.overrides, &args.point) {
                    Ok(s) => shown.push((name.to_string(), s)),
                    // No --scenario was given: the message without that context, and the
                    // name once.
                    Err(e) => {
                        let why = e.root_cause().to_string();
                        let why = why.strip_prefix(&format!("{name}: ")).unwrap_or(&why);
                        refused.push((name, why.to_string()));
                    }
                }
            }
            if shown.is_empty() {
                let (name, why) = &refused[0];
                bail!("every bundled scenario refuses the overrides, e.g. {name}: {why}");
            }
            for (name, why) in refused {
                ctx.warn(format!(
                    "{name}: {why} (with the overrides given); {name} is not shown"
                ));
            }
            Ok(shown)
        }
    }
}

/// One line per scenario: name and description.
pub(crate) fn list(scenarios: &[Scenario]) -> String {
    let width = scenarios.iter().map(|s| s.name.len()).max().unwrap_or(0);
    scenarios
        .iter()
        .map(|s| format!("{:width$}  {}\n", s.name, s.description))
        .collect()
}

/// Every parameter of `s`, with units, derived values and paper symbols.
pub(crate) fn describe(s: &Scenario) -> String {
    let p = &s.params;
    let mut t = Table::default();
    t.head(&format!("{}: {}", s.name, s.description));
    if !s.source.is_empty() {
        t.head(&format!("  source: {}", s.source));
    }
    machine_rows(&mut t, p);
    exciter_rows(&mut t, p);
    load_rows(&mut t, p);
    soil_rows(&mut t, p, s.cone.as_ref());
    rocking_rows(&mut t, s);
    t.text
}

/// The model and the rocking plate's geometry, each value with where it came from: the
/// scenario's `[rocking]` table, or MODEL.md's default (assumed, not in the source paper).
fn rocking_rows(t: &mut Table, s: &Scenario) {
    use compactor_core::scenario::rocking::ValueSource;
    t.section(&format!(
        "model: {} (rocking geometry, used by --model rocking)",
        s.model
    ));
    let labels = [
        ("contact length", "L", "m"),
        ("plate pitch inertia", "J_b", "kg m^2"),
        ("frame pitch inertia", "J_f", "kg m^2"),
        ("buffer arm", "a_r", "m"),
        ("exciter ahead of the mass centre", "x_e", "m"),
        ("exciter above the mass centre", "h_e", "m"),
        ("sense of rotation", "s", ""),
    ];
    for ((label, symbol, unit), (key, value, source)) in labels.into_iter().zip(s.rocking.values())
    {
        let from = match source {
            ValueSource::Scenario => "from the scenario",
            ValueSource::Assumed => "assumed: MODEL.md's default, not in the paper",
        };
        let value = if unit.is_empty() {
            value
        } else {
            value.parse::<f64>().map_or(value, num)
        };
        let label = format!("{label} (rocking.{key})");
        t.row(&label, symbol, value, &format!("{unit}  ({from})"));
    }
}

fn machine_rows(t: &mut Table, p: &ModelParams) {
    let m = &p.machine;
    t.section("machine");
    t.row("frame mass", "m_f", num(m.frame_mass_kg), "kg");
    t.row("plate mass", "m_b", num(m.plate_mass_kg), "kg");
    t.row("eccentric mass", "m_e", num(m.eccentric_mass_kg), "kg");
    t.row(
        "lower (plate) mass",
        "m_b + m_e",
        num(m.lower_mass_kg()),
        "kg",
    );
    t.row("eccentricity", "e", num(m.eccentricity_m), "m");
    t.row(
        "static moment",
        "m_e e",
        num(m.static_moment_kg_m()),
        "kg m",
    );
    t.row(
        "buffer stiffness",
        "k_r",
        num(m.buffer_stiffness_n_per_m),
        "N/m",
    );
    t.row(
        "buffer damping",
        "c_r",
        num(m.buffer_damping_ns_per_m),
        "N s/m",
    );
}

fn exciter_rows(t: &mut Table, p: &ModelParams) {
    let e = &p.exciter;
    t.section("exciter");
    t.row("frequency", "f", num(e.freq_hz), "Hz");
    t.row("period", "T = 1/f", num(e.period_s() * 1e3), "ms");
    t.row(
        "phase at t = 0",
        "phi0",
        num(e.phase_rad.to_degrees()),
        "deg",
    );
    t.row(
        "force amplitude",
        "m_e e (2 pi f)^2",
        num(p.exciter_amplitude_n() / 1e3),
        "kN",
    );
}

fn load_rows(t: &mut Table, p: &ModelParams) {
    let mode = match p.load.mode {
        LoadMode::Mass => "mass (inertia and weight)",
        LoadMode::Force => "force (weight only, no inertia)",
    };
    t.section("load");
    t.row("static load", "m_a", num(p.load.added_mass_kg), "kg");
    t.row("load mode", "", mode.to_string(), "");
    t.row(
        "frame-side inertia",
        "m_f (+ m_a)",
        num(p.frame_inertia_kg()),
        "kg",
    );
    t.row(
        "static weight on soil",
        "",
        num(p.total_weight_n() / 1e3),
        "kN",
    );
}

fn soil_rows(t: &mut Table, p: &ModelParams, cone: Option<&ConeSoil>) {
    let soil = &p.soil;
    t.section("soil");
    let derived = if let Some(c) = cone {
        t.row("shear modulus", "G", num(c.shear_modulus_pa), "Pa");
        t.row("Poisson's ratio", "nu", num(c.poisson_ratio), "");
        t.row("density", "rho", num(c.density_kg_m3), "kg/m^3");
        t.row("plate area", "A", num(c.plate_area_m2), "m^2");
        let r0 = (c.plate_area_m2 / std::f64::consts::PI).sqrt();
        t.row("equivalent radius", "r0", num(r0), "m");
        t.row(
            "shear-wave speed",
            "c_s",
            num(c.shear_wave_speed_m_s()),
            "m/s",
        );
        t.row("cone wave speed", "c", num(c.cone_wave_speed_m_s()), "m/s");
        true
    } else {
        false
    };
    let unit = |u: &str| {
        if derived {
            format!("{u}  (from the cone model)")
        } else {
            format!("{u}  (given)")
        }
    };
    let k = num(soil.stiffness_n_per_m);
    t.row("elastic stiffness", "k_e", k, &unit("N/m"));
    let c = num(soil.damping_ns_per_m);
    t.row("damping", "c_e", c, &unit("N s/m"));
    match soil.plastic_stiffness_n_per_m {
        Some(kp) => {
            t.row("plastic stiffness", "k_p", num(kp), "N/m");
            t.row("ratio", "k_p / k_e", num(kp / soil.stiffness_n_per_m), "");
        }
        None => t.row("plastic stiffness", "k_p", "inf (elastic soil)".into(), ""),
    }
}

/// Aligned `label  symbol  value unit` rows.
#[derive(Default)]
struct Table {
    text: String,
}

impl Table {
    fn head(&mut self, line: &str) {
        self.text.push_str(line);
        self.text.push('\n');
    }

    fn section(&mut self, name: &str) {
        self.head(&format!("  [{name}]"));
    }

    fn row(&mut self, label: &str, symbol: &str, value: String, unit: &str) {
        let line = format!("    {label:<22} {symbol:<17} {value} {unit}");
        self.head(line.trim_end());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn verbose_shows_given_or_derived_soil_and_masses() {
        let s = Scenario::bundled("frame1").unwrap();
        let text = describe(&s);
        let k_e = s.params.soil.stiffness_n_per_m;
        for needle in [
            "frame1:",
            "Table 1",
            "m_f",
            "385 kg",
            "m_b + m_e",
            "315 kg",
            "k_e",
            "N/m  (given)",
            "c_e",
            "k_p",
            "51 Hz",
        ] {
            assert!(text.contains(needle), "missing `{needle}` in\n{text}");
        }
        assert!(text.contains(&num(k_e)), "{text}");
        assert!(!text.contains("cone model)"), "{text}");
        // The cone example names the model and its inputs.
        let s = Scenario::bundled("cone-example").unwrap();
        let text = describe(&s);
        for needle in [
            "N/m  (from the cone model)",
            "shear modulus",
            "G",
            "nu",
            "rho",
        ] {
            assert!(text.contains(needle), "missing `{needle}` in\n{text}");
        }
        assert!(
            text.contains(&num(s.params.soil.stiffness_n_per_m)),
            "{text}"
        );
    }
}
