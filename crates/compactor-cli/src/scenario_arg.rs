//! `--scenario NAME|PATH` with overrides, as reusable clap arguments.
//!
//! Flatten [`ScenarioArgs`] (and [`PointArgs`] where a command runs one operating point) into a
//! command's `Args` and call [`ScenarioArgs::resolve`].
//!
//! Without `--scenario` a command takes [`DEFAULT_SCENARIO`] (frame 1 of Table 1), so
//! `compactor map --freq 30..60` works as typed; [`scenario_line`] says on stderr which
//! scenario was used.
//!
//! Resolution of `--scenario X` is the core's [`Spec`] (a file when `X` looks like a path,
//! else a bundled name, else a file of that name), read by `field_io::scenario`.

use std::path::Path;

use anyhow::Context as _;
use clap::Args;
use compactor_core::ode::Tolerances;
use compactor_core::scenario::rocking::ModelKind;
use compactor_core::scenario::{resolve_key, Spec, BUNDLED};
use compactor_core::Scenario;
use field_io::scenario::LoadError;

use crate::context::Context;

/// Scenario values changed from the command line, besides the operating point ([`PointArgs`]):
/// `--set` and `--model`. Part of [`ScenarioArgs`]; `compactor scenarios` flattens it beside its
/// own `--scenario`.
#[derive(Debug, Clone, Default, PartialEq, Args)]
pub(crate) struct Overrides {
    /// Override a scenario value, KEY=VALUE (repeatable). KEY is a dotted scenario key
    /// (`soil.cone.shear_modulus_pa`) or a paper symbol (k_e, c_e, k_p, m_a, f, m_f, ...; on a
    /// scenario whose soil comes from [soil.cone], k_e replaces the cone's value and c_e follows
    /// as √k_e unless given); VALUE is a TOML value (`1e8`, `inf`, `force`).
    #[arg(long = "set", value_name = "KEY=VALUE", help_heading = "Scenario")]
    pub(crate) set: Vec<String>,
    /// The model to run: `vertical` (the paper's two masses) or `rocking` (plate and frame
    /// also pitch, two contact edges; `simulate`, `map`, `synth`, `compare` and `fit` only so
    /// far). Default: the scenario's `model`, else vertical.
    #[arg(long, value_name = "MODEL", value_parser = ["vertical", "rocking"], help_heading = "Scenario")]
    pub(crate) model: Option<String>,
}

/// The operating point as flags, for the commands that run one point (a map's or an optimum's
/// frequency and load are axes, their own flags).
#[derive(Debug, Clone, Copy, Default, PartialEq, Args)]
pub(crate) struct PointArgs {
    /// Excitation frequency f in Hz (the same as `--set exciter.freq_hz=HZ`).
    #[arg(long, value_name = "HZ", value_parser = finite_f64, help_heading = "Scenario")]
    pub(crate) freq: Option<f64>,
    /// Static load m_a on the frame in kg (the same as `--set load.added_mass_kg=KG`).
    #[arg(long = "m-a", value_name = "KG", value_parser = finite_f64, help_heading = "Scenario")]
    pub(crate) m_a: Option<f64>,
}

impl PointArgs {
    /// No operating point given: the scenario's frequency and load.
    pub(crate) const NONE: PointArgs = PointArgs {
        freq: None,
        m_a: None,
    };
}

impl Overrides {
    /// All overrides as `key=value` strings: the `--set` ones in order, then the `point`'s
    /// flags (so `--freq` wins over a `--set f=...`).
    pub(crate) fn to_strings(&self, point: &PointArgs) -> Vec<String> {
        let mut all = self.set.clone();
        if let Some(f) = point.freq {
            all.push(format!("exciter.freq_hz={}", toml_float(f)));
        }
        if let Some(m) = point.m_a {
            all.push(format!("load.added_mass_kg={}", toml_float(m)));
        }
        all
    }

    /// True when nothing is overridden (`point` included).
    pub(crate) fn is_empty(&self, point: &PointArgs) -> bool {
        self.set.is_empty() && self.model.is_none() && *point == PointArgs::NONE
    }
}

/// The scenario of every command that takes `--scenario`, when it is not given: frame 1 of
/// Table 1 (the paper's double-jump frame).
pub(crate) const DEFAULT_SCENARIO: &str = "frame1";

/// The help of every `--scenario NAME|PATH`: the bundled names come from the core's list
/// ([`compactor_core::scenario::BUNDLED`]), so a new bundled scenario is in every help at once.
pub(crate) fn scenario_help() -> String {
    format!(
        "A bundled scenario ({}; see `compactor scenarios`) or the path of a scenario TOML file \
         [default: {DEFAULT_SCENARIO}]",
        compactor_core::scenario::bundled_names()
    )
}

/// The model's flags of every command that runs one: `--scenario NAME|PATH`, `--set` and
/// `--model` ([`Overrides`]); a command that runs one operating point adds [`PointArgs`].
#[derive(Debug, Clone, Default, PartialEq, Args)]
pub(crate) struct ScenarioArgs {
    #[arg(long, value_name = "NAME|PATH", help_heading = "Scenario", help = scenario_help())]
    pub(crate) scenario: Option<String>,
    /// Overrides applied on top of the scenario.
    #[command(flatten)]
    pub(crate) overrides: Overrides,
}

impl ScenarioArgs {
    /// The scenario the flags give at `point`: read, overridden and validated, for a command
    /// that runs the vertical model only (a rocking one is refused, naming where the choice
    /// came from); errors name `--scenario`, the file and the key.
    pub(crate) fn resolve(&self, point: &PointArgs) -> anyhow::Result<Scenario> {
        load_scenario(self.spec(), &self.overrides, point)
    }

    /// As [`resolve`](Self::resolve), on either model (for the commands that run the rocking
    /// model).
    pub(crate) fn resolve_any_model(&self, point: &PointArgs) -> anyhow::Result<Scenario> {
        load_scenario_any_model(self.spec(), &self.overrides, point)
    }

    /// What `--scenario` said, or [`DEFAULT_SCENARIO`].
    pub(crate) fn spec(&self) -> &str {
        spec_or_default(self.scenario.as_deref())
    }

    /// The overrides at `point` as `key=value` strings, as applied ([`Overrides::to_strings`]).
    pub(crate) fn override_strings(&self, point: &PointArgs) -> Vec<String> {
        self.overrides.to_strings(point)
    }

    /// The line that says which scenario was used (see [`scenario_line`]).
    #[cfg(test)]
    pub(crate) fn line(&self, s: &Scenario) -> String {
        scenario_line(self.scenario.as_deref(), &s.name)
    }

    /// [`announce`]s the scenario `s` that [`resolve`](Self::resolve) gave at `point`;
    /// `replaced` are the keys the command sets itself.
    pub(crate) fn announce(
        &self,
        ctx: &mut Context,
        point: &PointArgs,
        s: &Scenario,
        replaced: &[&str],
    ) {
        let overrides = self.override_strings(point);
        announce(ctx, self.scenario.as_deref(), s, &overrides, replaced);
    }
}

/// The warning for a scenario whose parameters come from a fit that did not reproduce its
/// recording (`fit_reproduced = false`, as `compactor fit` writes it), naming `--scenario`
/// `spec`; `None` for any other scenario (a good fit's too).
pub(crate) fn failed_fit_warning(spec: &str, s: &Scenario) -> Option<String> {
    (s.fit_reproduced == Some(false)).then(|| {
        let verdict = if s.description.is_empty() {
            String::new()
        } else {
            format!(" ({})", s.description)
        };
        format!(
            "--scenario {spec}: its parameters come from a fit that did not reproduce its \
             recording (fit_reproduced = false){verdict}; what is computed from them describes \
             that failed fit, not the soil (fit a window the model can reproduce, or give \
             another scenario)"
        )
    })
}

/// Says on stderr which scenario a command used ([`scenario_line`]), warns when its parameters
/// come from a fit that did not reproduce its recording ([`failed_fit_warning`]) and warns, once per value,
/// of each value of `s` that looks like a unit slip ([`Scenario::suspect_units`]), naming where it came
/// from: the last of the `overrides` (`key=value`, as applied) that set its key, or the
/// scenario. The run goes on with the value as given (a user may mean it) and exits with the
/// warnings' status. The keys in `replaced` are left out: the command sets them itself (a
/// map's axes, a measured frequency), and checks its own values where they are suspect.
pub(crate) fn announce(
    ctx: &mut Context,
    spec: Option<&str>,
    s: &Scenario,
    overrides: &[String],
    replaced: &[&str],
) {
    ctx.info(scenario_line(spec, &s.name));
    let warnings = Warnings {
        spec: spec_or_default(spec),
        overrides,
        replaced,
        name_scenario: false,
        goes_on: "the run goes on with the value as given",
    };
    for w in warnings.of(s) {
        ctx.warn(w);
    }
}

/// How [`Warnings::of`] words the warnings of a scenario loaded from `spec` with `overrides`.
pub(crate) struct Warnings<'a> {
    /// What `--scenario` said (or the default).
    pub(crate) spec: &'a str,
    /// The overrides applied (`key=value`).
    pub(crate) overrides: &'a [String],
    /// Keys the command sets itself, not warned of.
    pub(crate) replaced: &'a [&'a str],
    /// Name the scenario beside an override (`scenario frame1, the override m_e=20000`), for a
    /// listing of several scenarios.
    pub(crate) name_scenario: bool,
    /// What the command does with a suspect value, ending each hint.
    pub(crate) goes_on: &'a str,
}

impl Warnings<'_> {
    /// The warnings of `s`: a failed fit ([`failed_fit_warning`]), then each value that looks
    /// like a unit slip ([`Scenario::suspect_units`]) but those in `replaced`, naming where it
    /// came from: the last override that set its key ([`override_setting`]), or `--scenario`.
    pub(crate) fn of(&self, s: &Scenario) -> Vec<String> {
        let mut out: Vec<String> = failed_fit_warning(self.spec, s).into_iter().collect();
        for hint in s.suspect_units() {
            if self.replaced.contains(&hint.field.as_str()) {
                continue;
            }
            let from = match override_setting(self.overrides, &hint.field) {
                Some(kv) if self.name_scenario => {
                    format!("scenario {}, the override {kv}", self.spec)
                }
                Some(kv) => format!("the override {kv}"),
                None => format!("--scenario {}", self.spec),
            };
            out.push(format!("{from}: {hint}; {}", self.goes_on));
        }
        out
    }
}

/// The last of the `overrides` (`key=value`, as applied) that set the scenario key `field`.
pub(crate) fn override_setting<'a>(overrides: &'a [String], field: &str) -> Option<&'a String> {
    overrides.iter().rev().find(|kv| {
        kv.split_once('=')
            .is_some_and(|(k, _)| resolve_key(k.trim()) == field)
    })
}

/// `spec`, or [`DEFAULT_SCENARIO`] when `--scenario` was not given.
pub(crate) fn spec_or_default(spec: Option<&str>) -> &str {
    spec.unwrap_or(DEFAULT_SCENARIO)
}

/// One line for stderr naming the scenario a command used and where it came from:
/// `scenario: frame1 (bundled, Table 1 frame 1; the default, --scenario chooses another)`, or
/// `scenario: mine (file ./mine.toml)`. `spec` is what `--scenario` said, `None` for the
/// default; `name` is the scenario's name.
pub(crate) fn scenario_line(spec: Option<&str>, name: &str) -> String {
    let given = spec_or_default(spec);
    let origin = if matches!(given.parse(), Ok(Spec::Bundled(_))) {
        match given.strip_prefix("frame") {
            Some(n) if !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()) => {
                format!("bundled, Table 1 frame {n}")
            }
            _ => "bundled".to_string(),
        }
    } else {
        format!("file {given}")
    };
    let default = if spec.is_none() {
        "; the default, --scenario chooses another"
    } else {
        ""
    };
    format!("scenario: {name} ({origin}{default})")
}

/// Resolves `spec` (a bundled name or a path) and applies `overrides`, for a command that runs
/// the vertical model only: a scenario on the rocking model (its `model`, or `--model`) is
/// refused, naming where the choice came from.
pub(crate) fn load_scenario(
    spec: &str,
    overrides: &Overrides,
    point: &PointArgs,
) -> anyhow::Result<Scenario> {
    let s = load_scenario_any_model(spec, overrides, point)?;
    if s.model == ModelKind::Rocking {
        let set_model = overrides
            .set
            .iter()
            .find(|o| o.split_once('=').is_some_and(|(k, _)| k.trim() == "model"));
        let by = if overrides.model.is_some() {
            "--model rocking".to_string()
        } else if let Some(o) = set_model {
            format!("--set {o}")
        } else {
            format!("--scenario {spec}: model = \"rocking\"")
        };
        anyhow::bail!(
            "{by}: the rocking model runs in simulate, map, synth, compare and fit only so far \
             (its bifurcation and optimisation come later); use one of those, or --model \
             vertical here"
        );
    }
    Ok(s)
}

/// As [`load_scenario`], on either model: `--model` replaces the scenario's `model`.
pub(crate) fn load_scenario_any_model(
    spec: &str,
    overrides: &Overrides,
    point: &PointArgs,
) -> anyhow::Result<Scenario> {
    let mut s = read_scenario(spec, &overrides.to_strings(point))?;
    if let Some(m) = overrides
        .model
        .as_deref()
        .and_then(|m| m.parse::<ModelKind>().ok())
    {
        s.model = m;
    }
    Ok(s)
}

/// Resolves `spec` (a bundled name or a path: [`Spec`]) and applies `list` (`key=value`).
fn read_scenario(spec: &str, list: &[String]) -> anyhow::Result<Scenario> {
    let parsed: Spec = spec
        .parse()
        .with_context(|| format!("--scenario {spec:?}"))?;
    field_io::scenario::load_with(&parsed, list).map_err(|e| match e {
        LoadError::Scenario(e) => scenario_error(e, &parsed.origin()),
        // The loader's message begins with the path already.
        e @ LoadError::Read { .. } => anyhow::anyhow!("--scenario {e}"),
        other => anyhow::Error::new(other).context(format!("--scenario {spec}")),
    })
}

/// The file `--scenario spec` reads (as [`load_scenario`] resolves it); `None` for a bundled
/// scenario.
pub(crate) fn scenario_file(spec: &str) -> Option<&Path> {
    match spec.parse() {
        Ok(Spec::File(_)) => Some(Path::new(spec)),
        _ => None,
    }
}

/// The names of the bundled scenarios, in order.
pub(crate) fn bundled_names() -> Vec<&'static str> {
    BUNDLED.iter().map(|(name, _)| *name).collect()
}

/// A scenario error for the command line: as the core words it when it begins with the
/// scenario's origin (the path, or the bundled name, then the line: `frame.toml:14: ...`, the
/// form editors jump to), else after `--scenario ORIGIN` (an override's error names only the
/// override).
fn scenario_error(e: compactor_core::ScenarioError, origin: &str) -> anyhow::Error {
    use compactor_core::ScenarioError as E;
    let named = matches!(e, E::Parse { .. } | E::Invalid { .. } | E::Soil { .. });
    let e = anyhow::Error::new(e);
    if named {
        e
    } else {
        e.context(format!("--scenario {origin}"))
    }
}

/// A clap value parser for a finite floating-point number.
pub(crate) fn finite_f64(text: &str) -> Result<f64, String> {
    let v: f64 = text
        .trim()
        .parse()
        .map_err(|_| format!("`{text}` is not a number"))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("`{text}`: expected a finite number"))
    }
}

/// A clap value parser for `--rtol`: a relative tolerance in the range the integrator honours
/// ([`Tolerances::MIN_TOL`] to [`Tolerances::MAX_TOL`]; checked here, or every cell of a map
/// failed with it).
pub(crate) fn relative_tolerance(text: &str) -> Result<f64, String> {
    let expected = || {
        format!(
            "`{text}`: expected a relative tolerance from {:e} to {:e}, e.g. 1e-8",
            Tolerances::MIN_TOL,
            Tolerances::MAX_TOL
        )
    };
    let v: f64 = text.trim().parse().map_err(|_| expected())?;
    let tol = Tolerances {
        rtol: v,
        ..Tolerances::default()
    };
    tol.validate().map(|()| v).map_err(|_| expected())
}

/// `v` as TOML float text (`54.0`, `1e20`, `inf`, `nan`).
fn toml_float(v: f64) -> String {
    if v.is_nan() {
        "nan".into()
    } else if v.is_infinite() {
        if v > 0.0 { "inf" } else { "-inf" }.into()
    } else {
        format!("{v:?}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp_dir(tag: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!(
            "compactor-scenario-arg-{tag}-{}",
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn args(spec: &str) -> ScenarioArgs {
        ScenarioArgs {
            scenario: Some(spec.into()),
            overrides: Overrides::default(),
        }
    }

    #[test]
    fn bundled_name_with_convenience_flags_and_set() {
        let mut a = args("frame1");
        let point = PointArgs {
            freq: Some(54.0),
            m_a: Some(250.0),
        };
        a.overrides.set = vec!["k_p=inf".into(), "f=40".into()];
        let s = a.resolve(&point).unwrap();
        assert_eq!(s.params.exciter.freq_hz, 54.0, "--freq applies after --set");
        assert_eq!(s.params.load.added_mass_kg, 250.0);
        assert_eq!(s.params.soil.plastic_stiffness_n_per_m, None);
    }

    #[test]
    fn unknown_name_lists_the_bundled_ones() {
        let e = format!(
            "{:#}",
            args("frame9").resolve(&PointArgs::NONE).unwrap_err()
        );
        assert!(e.contains("--scenario frame9"), "{e}");
        assert!(e.contains("frame1, frame2, frame3"), "{e}");
    }

    #[test]
    fn user_file_is_read_and_errors_name_the_path() {
        let dir = tmp_dir("file");
        let path = dir.join("mine.toml");
        let text = compactor_core::scenario::bundled_text("frame2")
            .unwrap()
            .replace("frame2", "mine");
        std::fs::write(&path, text).unwrap();
        let s = args(path.to_str().unwrap())
            .resolve(&PointArgs::NONE)
            .unwrap();
        assert_eq!(s.name, "mine");

        let missing = dir.join("nope.toml");
        let e = format!(
            "{:#}",
            args(missing.to_str().unwrap())
                .resolve(&PointArgs::NONE)
                .unwrap_err()
        );
        assert!(e.contains("nope.toml") && e.contains("cannot read"), "{e}");

        std::fs::write(&path, "name = \"x\"\n[machine]\nframe_mass_kg = -1\n").unwrap();
        let e = format!(
            "{:#}",
            args(path.to_str().unwrap())
                .resolve(&PointArgs::NONE)
                .unwrap_err()
        );
        assert!(e.contains("mine.toml"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn bad_override_names_itself() {
        let mut a = args("frame1");
        a.overrides.set = vec!["exciter.freq_hz".into()];
        let e = format!("{:#}", a.resolve(&PointArgs::NONE).unwrap_err());
        assert!(
            e.contains("exciter.freq_hz") && e.contains("KEY=VALUE"),
            "{e}"
        );
        a.overrides.set = vec!["exciter.freq_hz=0".into()];
        let e = crate::context::describe_error(&a.resolve(&PointArgs::NONE).unwrap_err());
        assert_eq!(
            e,
            "frame1: exciter.freq_hz = 0: expected a finite value > 0 (the override \
             `exciter.freq_hz=0`)"
        );
    }

    #[test]
    fn no_scenario_means_frame1_and_the_line_says_so() {
        let a = ScenarioArgs {
            scenario: None,
            overrides: Overrides::default(),
        };
        let s = a.resolve(&PointArgs::NONE).unwrap();
        assert_eq!(s.name, "frame1");
        assert_eq!(
            a.line(&s),
            "scenario: frame1 (bundled, Table 1 frame 1; the default, --scenario chooses another)"
        );
        let s = args("frame3").resolve(&PointArgs::NONE).unwrap();
        assert_eq!(
            args("frame3").line(&s),
            "scenario: frame3 (bundled, Table 1 frame 3)"
        );
        assert_eq!(
            scenario_line(Some("./x/mine.toml"), &s.name),
            "scenario: frame3 (file ./x/mine.toml)"
        );
    }

    #[test]
    fn a_nan_phase_is_named_by_the_files_key() {
        let mut a = args("frame1");
        a.overrides.set = vec!["exciter.phase_deg=nan".into()];
        let e = format!("{:#}", a.resolve(&PointArgs::NONE).unwrap_err());
        assert!(e.contains("exciter.phase_deg = NaN"), "{e}");
        assert!(!e.contains("phase_rad"), "{e}");
    }

    #[test]
    fn direct_soil_override_on_a_cone_scenario_replaces_the_cones_value() {
        // As --set's help says: k_e replaces the cone's, c_e follows as sqrt(k_e).
        let base = args("cone-example")
            .resolve(&PointArgs::NONE)
            .unwrap()
            .params
            .soil;
        let mut a = args("cone-example");
        a.overrides.set = vec!["soil.k_e=1e8".into()];
        let soil = a.resolve(&PointArgs::NONE).unwrap().params.soil;
        assert_eq!(soil.stiffness_n_per_m, 1e8);
        let c = base.damping_ns_per_m * (1e8 / base.stiffness_n_per_m).sqrt();
        assert!((soil.damping_ns_per_m / c - 1.0).abs() < 1e-12);
        a.overrides.set = vec!["soil.cone.shear_modulus_pa=5.6e7".into()];
        let doubled = a
            .resolve(&PointArgs::NONE)
            .unwrap()
            .params
            .soil
            .stiffness_n_per_m;
        assert!((doubled / base.stiffness_n_per_m - 2.0).abs() < 1e-12);
    }

    #[test]
    fn float_text_round_trips_through_toml() {
        for v in [54.0, 1e20, 0.1, 3.5, 2.5e-7] {
            let point = PointArgs {
                m_a: Some(v),
                ..PointArgs::NONE
            };
            let strings = Overrides::default().to_strings(&point);
            let s = Scenario::bundled_with_overrides("frame1", &strings).unwrap();
            assert_eq!(s.params.load.added_mass_kg, v);
        }
        assert_eq!(toml_float(f64::INFINITY), "inf");
        assert!(finite_f64("nan").is_err());
        assert!(finite_f64("abc").unwrap_err().contains("not a number"));
        assert_eq!(finite_f64("54").unwrap(), 54.0);
    }
}

#[cfg(test)]
mod examples {
    /// The example that was in the docs.
    #[test]
    fn example_of_module_docs() {
        use crate::scenario_arg::{PointArgs, ScenarioArgs};
        use clap::Parser;

        #[derive(Parser)]
        struct Simulate {
            #[command(flatten)]
            scenario: ScenarioArgs,
            #[command(flatten)]
            point: PointArgs,
        }

        let args = Simulate::parse_from(["simulate", "--scenario", "frame1", "--freq", "54"]);
        let s = args.scenario.resolve(&args.point).unwrap();
        assert_eq!(s.params.exciter.freq_hz, 54.0);
    }
}
