//! Scenario files: a machine, a soil, a load and an exciter setting in TOML.
//!
//! The TOML is read into a flat wire struct with `deny_unknown_fields` (so a typo is an error that
//! names the key), then converted into validated [`ModelParams`]. Overrides such as
//! `soil.k_e=1e8` are applied to the TOML tree before conversion, so they are checked exactly like
//! the file. Paper symbols (`k_e`, `c_e`, `k_p`, `m_a`, `f`, ...) are accepted as aliases in
//! overrides; see [`ALIASES`]. Beside the tables, the top level has `name`, `description`,
//! `source` and, in a scenario written by `compactor fit`, `fit_reproduced` (`false` marks
//! the parameters of a fit that did not reproduce its recording; see
//! [`Scenario::fit_reproduced`]).
//!
//! ```
//! let s = compactor_core::Scenario::bundled("frame1").unwrap();
//! assert_eq!(s.params.exciter.freq_hz, 51.0);
//! ```

mod bundled;
pub mod cone;
mod overrides;
pub mod params;
pub mod rocking;
mod spec;
mod wire;

pub use bundled::{bundled_names, bundled_text, bundled_with_table, BUNDLED, DEFAULT_SCENARIO};
pub use overrides::{missing_table, resolve_key, OverrideProblem, OverrideValue, ALIASES};
pub use spec::{Spec, SpecError};

use std::sync::Arc;

use serde::Serialize;
use thiserror::Error;

use crate::scenario::cone::ConeSoil;
use crate::scenario::params::{ModelParams, ParamError};
use overrides::{apply_override, missing_table_in, split_override};
use wire::Wire;

/// What went wrong reading a scenario; `origin` is the file path or bundled name.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// Not valid TOML, an unknown key, a missing key or a value of the wrong type.
    #[error("{origin}{}: {message}", at_line(.line))]
    #[non_exhaustive]
    Parse {
        /// Where the text came from (a file path or the name given).
        origin: String,
        /// The line of the key in that text (1-based; of its table's header for a missing
        /// key), when the key is there and its value is not an override's; TOML syntax errors
        /// name their line in `message`.
        line: Option<usize>,
        /// What is wrong.
        message: String,
    },
    /// A value out of range.
    #[error("{origin}{}: {source}{}", at_line(.line), by_override(.set_by))]
    #[non_exhaustive]
    Invalid {
        /// Where the text came from (a file path or the name given).
        origin: String,
        /// The line of the value's key in that text (1-based), when it is there and its value
        /// is not an override's or derived (a cone soil's `k_e` and `c_e`).
        line: Option<usize>,
        /// The override (`KEY=VALUE`, as given) that set the value, if one did.
        set_by: Option<String>,
        #[source]
        /// The parameter check that failed.
        source: ParamError,
    },
    /// The soil section is missing or gives both a direct and a cone soil.
    #[error("{origin}{}: [soil]: {message}", at_line(.line))]
    #[non_exhaustive]
    Soil {
        /// Where the text came from (a file path or the name given).
        origin: String,
        /// The line of the `[soil]` table in that text (1-based), when it has one.
        line: Option<usize>,
        /// What is wrong.
        message: String,
    },
    /// An override that cannot be applied to the scenario's tree.
    #[error("override `{text}`: {problem}")]
    #[non_exhaustive]
    Override {
        /// The scenario it was applied to (a file path or a bundled name).
        origin: String,
        /// The key as given (a dotted key or a paper symbol).
        key: String,
        /// The value given; `None` for a `--set` text without `=`.
        value: Option<OverrideValue>,
        /// The override as given (`KEY=VALUE`).
        text: String,
        /// What is wrong, and what was expected (boxed: the error stays small for the
        /// `Result`s of every cell of a map).
        problem: Box<OverrideProblem>,
    },
    /// No bundled scenario of that name.
    #[error("no bundled scenario `{name}` (bundled: {available})")]
    UnknownBundled {
        /// The name asked for.
        name: String,
        /// The bundled names, comma-separated.
        available: String,
    },
}

/// A validated scenario. It keeps the TOML tree it was read from (overrides applied) and its
/// origin, so [`with`](Self::with) changes one more key without any text parsed again.
#[derive(Debug, Clone, Serialize)]
pub struct Scenario {
    /// Short name, e.g. `frame1`.
    pub name: String,
    /// One line on what it is.
    pub description: String,
    /// Where the numbers come from.
    pub source: String,
    /// Top-level `fit_reproduced`, optional: written by `compactor fit` into its fitted scenario,
    /// `true` when the fitted model reproduced the recording's window, `false` when it did not
    /// (the parameters are then the best of a failed fit, not a description of the soil; the
    /// commands that load such a scenario warn). `None` (the key left out) for a scenario that
    /// does not come from a fit.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fit_reproduced: Option<bool>,
    /// The cone-model soil properties, when the soil was given that way.
    pub cone: Option<ConeSoil>,
    /// The model parameters.
    pub params: ModelParams,
    /// Top-level `model`: which model the scenario runs (default vertical).
    #[serde(skip_serializing_if = "rocking::ModelKind::is_vertical")]
    pub model: rocking::ModelKind,
    /// The `[rocking]` table: the rocking plate's geometry, each value the file's or assumed.
    #[serde(skip_serializing_if = "rocking::RockingSpec::all_assumed")]
    pub rocking: rocking::RockingSpec,
    /// Where it was read from and its tree; `None` for one made from parameters.
    #[serde(skip)]
    tree: Option<Arc<Tree>>,
    /// The file path or bundled name (the name for one made from parameters).
    #[serde(skip)]
    origin: String,
}

/// Two scenarios are equal when they say the same: every public field and the TOML tree
/// (not the origin, nor how the values came to be, by the file or by overrides).
impl PartialEq for Scenario {
    fn eq(&self, other: &Self) -> bool {
        self.name == other.name
            && self.description == other.description
            && self.source == other.source
            && self.fit_reproduced == other.fit_reproduced
            && self.cone == other.cone
            && self.params == other.params
            && self.model == other.model
            && self.rocking == other.rocking
            && self.table() == other.table()
    }
}

/// A scenario's TOML: the text (for the line of a key in errors), the tree with the overrides
/// applied, and which keys the overrides set.
#[derive(Debug)]
struct Tree {
    text: Arc<str>,
    table: toml::Table,
    /// Whether the file gives k_e or c_e itself (then beside a cone table it is the file's
    /// error, which no override mends).
    file_gives_soil_directly: bool,
    /// Each override applied, in order: its full dotted key and its text (`KEY=VALUE`).
    set_by: Vec<(String, String)>,
}

impl Scenario {
    /// Parses and validates TOML text; `origin` names it in errors (a path or a bundled name).
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self, ScenarioError> {
        Self::read(text, origin, std::iter::empty())
    }

    /// As [`from_toml_str`](Self::from_toml_str), with `--set` texts (`key=value`, the value
    /// a TOML value or a word: [`OverrideValue::parse`]) applied before the tree is checked,
    /// so an override may complete a file. Prefer [`with`](Self::with) in code.
    pub fn from_toml_str_with_overrides(
        text: &str,
        origin: &str,
        overrides: &[String],
    ) -> Result<Self, ScenarioError> {
        let typed = overrides
            .iter()
            .map(|t| split_override(t, origin).map(|(k, v)| (k, v, t.clone())))
            .collect::<Result<Vec<_>, _>>()?;
        Self::read(text, origin, typed)
    }

    /// A scenario of parameters alone (a fit's result): no TOML tree, so [`with`](Self::with)
    /// refuses it; `name` is also its origin. Its description and source are empty.
    pub fn from_params(name: &str, params: ModelParams) -> Self {
        Self {
            name: name.to_string(),
            description: String::new(),
            source: String::new(),
            fit_reproduced: None,
            cone: None,
            params,
            model: rocking::ModelKind::default(),
            rocking: rocking::RockingSpec::default(),
            tree: None,
            origin: name.to_string(),
        }
    }

    /// A new scenario: this one's tree with each `(key, value)` set in order and checked as
    /// the file is. A key is dotted (`soil.cone.shear_modulus_pa`) or a paper symbol
    /// ([`ALIASES`]: `m_a`, `f`, `k_e`, ...); a value is an `f64`, `i64`, `bool` or `&str`
    /// ([`OverrideValue`]). Errors name the origin, the key, the value and what was expected.
    ///
    /// ```
    /// use compactor_core::Scenario;
    /// let s = Scenario::bundled("frame3")?.with([("m_a", 1000.0)])?;
    /// assert_eq!(s.params.load.added_mass_kg, 1000.0);
    /// let e = s.with([("m_a", -1.0)]).unwrap_err().to_string();
    /// assert!(e.starts_with("frame3: load.added_mass_kg = -1: expected a finite value >= 0"));
    /// assert!(e.ends_with("(the override `m_a=-1.0`)"), "{e}");
    /// # Ok::<(), compactor_core::ScenarioError>(())
    /// ```
    pub fn with<K: AsRef<str>, V: Into<OverrideValue>>(
        &self,
        overrides: impl IntoIterator<Item = (K, V)>,
    ) -> Result<Self, ScenarioError> {
        let Some(tree) = &self.tree else {
            let mut it = overrides.into_iter();
            let Some((key, value)) = it.next() else {
                return Ok(self.clone());
            };
            let (key, value) = (key.as_ref().to_string(), value.into());
            return Err(ScenarioError::Override {
                origin: self.origin.clone(),
                text: format!("{key}={value}"),
                key,
                value: Some(value),
                problem: Box::new(OverrideProblem::NoTable),
            });
        };
        let mut table = tree.table.clone();
        let mut set_by = tree.set_by.clone();
        let mut model_set = false;
        for (key, value) in overrides {
            let (key, value) = (key.as_ref(), value.into());
            let text = format!("{key}={value}");
            let full = apply_override(&mut table, key, &value, &text, &self.origin)?;
            model_set |= full == "model";
            set_by.push((full, text));
        }
        let tree = Tree {
            text: Arc::clone(&tree.text),
            table,
            file_gives_soil_directly: tree.file_gives_soil_directly,
            set_by,
        };
        // The model this one runs (set on it by `--model`, not in its tree) is kept unless an
        // override sets it: a map axis over the rocking geometry keeps the rocking model.
        let mut built = Self::build(tree, &self.origin)?;
        if !model_set {
            built.model = self.model;
        }
        Ok(built)
    }

    /// The TOML tree the scenario was read from, its overrides applied; `None` for one made
    /// from parameters.
    pub(crate) fn table(&self) -> Option<&toml::Table> {
        self.tree.as_ref().map(|t| &t.table)
    }

    /// Where it was read from: the file path or the bundled name.
    pub fn origin(&self) -> &str {
        &self.origin
    }

    /// The table on the way to `key` that the scenario's tree does not have ([`missing_table`]);
    /// `None` when every table along it is there, or for a scenario made from parameters.
    pub fn missing_table(&self, key: &str) -> Option<String> {
        missing_table_in(self.table()?, key)
    }

    /// The overrides applied to the file, in order, as `KEY=VALUE` texts.
    pub fn overrides(&self) -> impl Iterator<Item = &str> {
        self.tree
            .iter()
            .flat_map(|t| t.set_by.iter().map(|(_, text)| text.as_str()))
    }

    /// Parses `text`, applies `overrides` (key as given, value, text as given) and validates.
    fn read(
        text: &str,
        origin: &str,
        overrides: impl IntoIterator<Item = (String, OverrideValue, String)>,
    ) -> Result<Self, ScenarioError> {
        let mut table: toml::Table =
            text.parse()
                .map_err(|e: toml::de::Error| ScenarioError::Parse {
                    origin: origin.to_string(),
                    line: None,
                    message: e.to_string(),
                })?;
        let file_gives_soil_directly = table
            .get("soil")
            .and_then(toml::Value::as_table)
            .is_some_and(|t| {
                t.contains_key("stiffness_n_per_m") || t.contains_key("damping_ns_per_m")
            });
        let mut set_by = Vec::new();
        for (key, value, given) in overrides {
            set_by.push((
                apply_override(&mut table, &key, &value, &given, origin)?,
                given,
            ));
        }
        let tree = Tree {
            text: Arc::from(text),
            table,
            file_gives_soil_directly,
            set_by,
        };
        Self::build(tree, origin)
    }

    /// The scenario of a tree: read into the wire struct, converted and validated.
    fn build(tree: Tree, origin: &str) -> Result<Self, ScenarioError> {
        let parse = |message: String| ScenarioError::Parse {
            origin: origin.to_string(),
            line: None,
            message,
        };
        let Tree {
            text,
            set_by,
            file_gives_soil_directly,
            ..
        } = &tree;
        let soil_overridden = !file_gives_soil_directly
            && set_by
                .iter()
                .any(|(key, _)| key == "soil.stiffness_n_per_m" || key == "soil.damping_ns_per_m");
        // Through serde_path_to_error: the tree has no spans left, so the key path is what
        // says where a value of the wrong type (or a missing or unknown key) is.
        let wire: Wire = serde_path_to_error::deserialize(toml::Value::Table(tree.table.clone()))
            .map_err(|e: serde_path_to_error::Error<toml::de::Error>| {
            let path = e.path().to_string();
            let message = e.inner().message();
            if path.is_empty() || path == "." {
                return parse(message.to_string());
            }
            let by = set_by.iter().rev().find(|(key, _)| *key == path);
            let from = by
                .map(|(_, text)| format!(" (the override `{text}`)"))
                .unwrap_or_default();
            ScenarioError::Parse {
                origin: origin.to_string(),
                line: by.map_or_else(|| line_of(text, &path), |_| None),
                message: format!("{path}: {message}{from}"),
            }
        })?;
        let mut s = wire
            .into_scenario(origin, soil_overridden)
            .map_err(|e| e.located(text, set_by))?;
        s.tree = Some(Arc::new(tree));
        Ok(s)
    }

    /// The values that look like a unit slip ([`ModelParams::suspect_units`]), but for a cone
    /// soil's `k_e` and `c_e`: the scenario cannot give those, they follow from the cone's
    /// properties, which have range checks of their own.
    ///
    /// ```
    /// use compactor_core::Scenario;
    /// let small = [("soil.cone.shear_modulus_pa", 1e5), ("soil.cone.plate_area_m2", 0.02)];
    /// let s = Scenario::bundled("cone-example")?.with(small)?;
    /// assert!(s.params.soil.stiffness_n_per_m < 1e5);
    /// assert!(s.params.suspect_units().iter().any(|h| h.field == "soil.stiffness_n_per_m"));
    /// assert!(s.suspect_units().iter().all(|h| !h.field.starts_with("soil.")));
    /// # Ok::<(), compactor_core::ScenarioError>(())
    /// ```
    pub fn suspect_units(&self) -> Vec<ParamError> {
        let derived: &[&str] = if self.cone.is_some() {
            &["soil.stiffness_n_per_m", "soil.damping_ns_per_m"]
        } else {
            &[]
        };
        self.params
            .suspect_units()
            .into_iter()
            .filter(|h| !derived.contains(&h.field.as_str()))
            .collect()
    }

    /// A bundled scenario by name (`frame1`, `frame2`, `frame3`, `cone-example`).
    pub fn bundled(name: &str) -> Result<Self, ScenarioError> {
        let text = bundled_text(name).ok_or_else(|| ScenarioError::UnknownBundled {
            name: name.to_string(),
            available: bundled_names(),
        })?;
        Self::from_toml_str(text, name)
    }

    /// A bundled scenario with `--set` texts applied ([`from_toml_str_with_overrides`](Self::from_toml_str_with_overrides)).
    pub fn bundled_with_overrides(name: &str, overrides: &[String]) -> Result<Self, ScenarioError> {
        let text = bundled_text(name).ok_or_else(|| ScenarioError::UnknownBundled {
            name: name.to_string(),
            available: bundled_names(),
        })?;
        Self::from_toml_str_with_overrides(text, name, overrides)
    }
}

impl ScenarioError {
    /// The error with the line of the key it names in `text` filled in, or the override
    /// that gave the value: `set_by` pairs each override (as given) with its full dotted key.
    fn located(mut self, text: &str, set_by: &[(String, String)]) -> Self {
        match &mut self {
            ScenarioError::Invalid {
                line,
                set_by: by,
                source,
                ..
            } => match set_by.iter().rev().find(|(key, _)| *key == source.field) {
                Some((_, text)) => *by = Some(text.to_string()),
                None => *line = line_of(text, &source.field),
            },
            ScenarioError::Soil { line, .. } => *line = line_of(text, "soil"),
            _ => {}
        }
        self
    }
}

/// ` (the override `KEY=VALUE`)` after an error whose value an override gave.
fn by_override(set_by: &Option<String>) -> String {
    set_by
        .as_ref()
        .map(|text| format!(" (the override `{text}`)"))
        .unwrap_or_default()
}

/// `:N` after a scenario's origin for line `N`; nothing without a line.
fn at_line(line: &Option<usize>) -> String {
    line.map(|n| format!(":{n}")).unwrap_or_default()
}

/// The line (1-based) where TOML `text` writes the dotted `key`: the line of its key, for a
/// table the line of its header (or of the first key that opens it, as `soil.k = 1` does).
/// `None` when the text does not write that key or is not TOML.
///
/// ```
/// use compactor_core::scenario::line_of;
/// let text = "name = \"x\"\n\n[machine]\nplate_mass_kg = 295\n";
/// assert_eq!(line_of(text, "machine"), Some(3));
/// assert_eq!(line_of(text, "machine.plate_mass_kg"), Some(4));
/// assert_eq!(line_of(text, "machine.frame_mass_kg"), None);
/// assert_eq!(line_of("soil.k = 1", "soil.k"), Some(1));
/// ```
pub fn line_of(text: &str, key: &str) -> Option<usize> {
    let doc = toml_edit::ImDocument::parse(text).ok()?;
    let mut item = doc.as_item();
    let mut span = None;
    for part in key.split('.') {
        let (k, next) = item.as_table_like()?.get_key_value(part)?;
        span = k.span().or_else(|| next.span());
        item = next;
    }
    let start = span?.start;
    Some(text.get(..start)?.matches('\n').count() + 1)
}

#[cfg(test)]
mod tests {
    use super::overrides::edit_distance;
    use super::*;
    use crate::scenario::params::LoadMode;

    const GOOD: &str = r#"
name = "t"
[machine]
frame_mass_kg = 385
plate_mass_kg = 295
eccentric_mass_kg = 20
eccentricity_m = 0.032
buffer_stiffness_n_per_m = 2e6
buffer_damping_ns_per_m = 15000
[exciter]
freq_hz = 51
[soil]
stiffness_n_per_m = 5e7
damping_ns_per_m = 1e5
plastic_stiffness_n_per_m = 2e8
"#;

    fn err_of(text: &str) -> String {
        Scenario::from_toml_str(text, "my.toml")
            .unwrap_err()
            .to_string()
    }

    fn override_err(set: &[&str]) -> String {
        let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
        Scenario::from_toml_str_with_overrides(GOOD, "my.toml", &set)
            .unwrap_err()
            .to_string()
    }

    /// The 1-based line of the first line of `text` that starts with `start`, counted here
    /// by hand (not by the TOML parser the code uses).
    fn line_starting(text: &str, start: &str) -> usize {
        1 + text
            .lines()
            .position(|l| l.trim_start().starts_with(start))
            .unwrap()
    }

    #[test]
    fn a_wrong_type_or_a_missing_key_names_its_place_and_line() {
        let text = GOOD.replace("frame_mass_kg = 385", "frame_mass_kg = \"385\"");
        let e = err_of(&text);
        let at = format!("my.toml:{}: ", line_starting(&text, "frame_mass_kg"));
        assert!(
            e.starts_with(&format!(
                "{at}machine.frame_mass_kg: invalid type: string \"385\""
            )) && e.contains("expected f64"),
            "{e}"
        );
        // A missing key: the line of its table's header.
        let text = GOOD.replace("eccentricity_m = 0.032\n", "");
        let at = format!("my.toml:{}: ", line_starting(&text, "[machine]"));
        assert!(err_of(&text).starts_with(&format!("{at}machine: missing field `eccentricity_m`")));
        let text = GOOD.replace("[exciter]", "[load]\nmode = \"Mass\"\n[exciter]");
        let e = err_of(&text);
        let at = format!("my.toml:{}: ", line_starting(&text, "mode = \"Mass\""));
        assert!(
            e.starts_with(&format!("{at}load.mode: unknown variant `Mass`")),
            "{e}"
        );
    }

    #[test]
    fn a_value_out_of_range_names_its_line_or_the_override_that_gave_it() {
        let text = GOOD.replace("plate_mass_kg = 295", "plate_mass_kg = -295");
        let e = err_of(&text);
        let line = line_starting(&text, "plate_mass_kg");
        assert_eq!(
            e,
            format!("my.toml:{line}: machine.plate_mass_kg = -295: expected a finite value > 0")
        );
        // The same value from an override: no line of the file (its value is not the one).
        assert_eq!(
            override_err(&["m_b=-295"]),
            "my.toml: machine.plate_mass_kg = -295: expected a finite value > 0 (the override \
             `m_b=-295`)"
        );
        // A key the file does not write (a dotted key at the top level is found too).
        let text = GOOD.replace("name = \"t\"\n", "name = \"t\"\nload.added_mass_kg = -1\n");
        match Scenario::from_toml_str(&text, "my.toml") {
            Err(ScenarioError::Invalid { line, source, .. }) => {
                assert_eq!(source.field, "load.added_mass_kg");
                assert_eq!(line, Some(line_starting(&text, "load.added_mass_kg")));
            }
            other => panic!("{other:?}"),
        }
        // The soil table's line for a soil that is not complete.
        let text = GOOD.replace("plastic_stiffness_n_per_m = 2e8\n", "");
        match Scenario::from_toml_str(&text, "s") {
            Err(ScenarioError::Soil { line, .. }) => {
                assert_eq!(line, Some(line_starting(&text, "[soil]")))
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn a_bad_override_names_the_key_and_the_override() {
        let e = override_err(&["k_e=abc"]);
        assert!(
            e.contains("soil.stiffness_n_per_m: invalid type: string \"abc\", expected f64")
                && e.contains("(the override `k_e=abc`)"),
            "{e}"
        );
    }

    /// `with` is the file edited to say the same: the same parameters, soil and tree, whether
    /// one key is set per call or several in one, and a value the file writes as a float
    /// given as an integer is the same value.
    #[test]
    fn with_equals_the_scenario_of_the_edited_file() {
        let frame3 = bundled_text("frame3").unwrap();
        let edited = frame3
            .replace("added_mass_kg = 350.0", "added_mass_kg = 1000.0")
            .replace("stiffness_n_per_m = 4.9e7", "stiffness_n_per_m = 6e7")
            .replace("mode = \"mass\"", "mode = \"force\"");
        assert_ne!(edited, frame3);
        let file = Scenario::from_toml_str(&edited, "edited.toml").unwrap();
        let base = Scenario::bundled("frame3").unwrap();
        assert_ne!(base, file);
        let one_by_one = base
            .with([("m_a", 1000.0)])
            .unwrap()
            .with([("soil.stiffness_n_per_m", 6e7)])
            .unwrap()
            .with([("load.mode", "force")])
            .unwrap();
        assert_eq!(one_by_one, file);
        assert_eq!(one_by_one.table(), file.table());
        assert_eq!(one_by_one.params.load.mode, LoadMode::Force);
        assert_eq!(one_by_one.origin(), "frame3");
        assert_eq!(
            one_by_one.overrides().collect::<Vec<_>>(),
            [
                "m_a=1000.0",
                "soil.stiffness_n_per_m=60000000.0",
                "load.mode=force"
            ]
        );
        let at_once = base
            .with([
                ("load.added_mass_kg", OverrideValue::Integer(1000)),
                ("k_e", 6e7.into()),
                ("load.mode", "force".into()),
            ])
            .unwrap();
        assert_eq!(at_once.params, file.params);
        // The string form is a wrapper of the same.
        let texts = ["m_a=1000.0", "k_e=6e7", "load.mode=force"].map(String::from);
        let s = Scenario::bundled_with_overrides("frame3", &texts).unwrap();
        assert_eq!(s, file);
        // A scenario made from parameters has no tree to change.
        let bare = Scenario::from_params("fitted", base.params);
        assert_eq!(bare.with([] as [(&str, f64); 0]).unwrap(), bare);
        let e = bare.with([("m_a", 1.0)]).unwrap_err();
        assert!(
            matches!(&e, ScenarioError::Override { problem, .. } if **problem == OverrideProblem::NoTable),
            "{e:?}"
        );
    }

    /// A bad key or a bad value: the error (typed) names the origin, the key, the value and
    /// what was expected.
    #[test]
    fn a_bad_key_or_value_of_with_names_key_value_and_expectation() {
        let base = Scenario::bundled("frame1").unwrap();
        match base.with([("k_ee", 6e7)]).unwrap_err() {
            ScenarioError::Override {
                origin,
                key,
                value,
                problem,
                ..
            } => {
                assert_eq!((origin.as_str(), key.as_str()), ("frame1", "k_ee"));
                assert_eq!(value, Some(OverrideValue::Float(6e7)));
                assert_eq!(
                    *problem,
                    OverrideProblem::UnknownKey {
                        given: "k_ee".into(),
                        near: Some(("k_e", "soil.stiffness_n_per_m"))
                    }
                );
            }
            other => panic!("{other:?}"),
        }
        let e = base.with([("m_a", "heavy")]).unwrap_err().to_string();
        assert_eq!(
            e,
            "frame1: load.added_mass_kg: invalid type: string \"heavy\", expected f64 (the \
             override `m_a=heavy`)"
        );
        match base.with([("f", -3.0)]).unwrap_err() {
            ScenarioError::Invalid {
                origin,
                set_by,
                source,
                ..
            } => {
                assert_eq!(origin, "frame1");
                assert_eq!(set_by.as_deref(), Some("f=-3.0"));
                assert_eq!(source.field, "exciter.freq_hz");
                assert_eq!(
                    source.to_string(),
                    "exciter.freq_hz = -3: expected a finite value > 0"
                );
            }
            other => panic!("{other:?}"),
        }
        let e = base.with([("exciter.freq_hz.x", 1.0)]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "override `exciter.freq_hz.x=1.0`: `freq_hz` in `exciter.freq_hz.x` is not a table"
        );
    }

    #[test]
    fn a_symbol_after_another_section_is_not_its_alias() {
        // `soil.f` once set the exciter's frequency (any `*.f` did): a map's `--axis soil.f`
        // then ran every cell at the scenario's frequency while its column said otherwise.
        let e = override_err(&["soil.f=30"]);
        assert!(e.contains("unknown field `f`"), "{e}");
        let set = |o: &str| {
            Scenario::from_toml_str_with_overrides(GOOD, "my.toml", &[o.to_string()])
                .unwrap()
                .params
        };
        assert_eq!(set("load.m_a=700").load.added_mass_kg, 700.0);
        assert_eq!(set("m_a=700").load.added_mass_kg, 700.0);
        assert_eq!(set("exciter.f=30").exciter.freq_hz, 30.0);
        assert_eq!(resolve_key("machine.k_e"), "machine.k_e");
    }

    #[test]
    fn bundled_scenarios_parse() {
        for (name, _) in BUNDLED {
            let s = Scenario::bundled(name).unwrap();
            assert_eq!(&s.name, name);
            assert_eq!(s.fit_reproduced, None, "{name} does not come from a fit");
        }
    }

    #[test]
    fn fit_reproduced_is_read_and_refuses_other_types() {
        // `compactor fit` marks its fitted scenario; a failed fit's parameters were once taken
        // by `optimize` as silently as a good fit's, the verdict only in the description.
        assert_eq!(
            Scenario::from_toml_str(GOOD, "my.toml")
                .unwrap()
                .fit_reproduced,
            None
        );
        for v in [false, true] {
            let text = GOOD.replace(
                "name = \"t\"",
                &format!("name = \"t\"\nfit_reproduced = {v}"),
            );
            let s = Scenario::from_toml_str(&text, "my.toml").unwrap();
            assert_eq!(s.fit_reproduced, Some(v));
        }
        let e = err_of(&GOOD.replace("name = \"t\"", "name = \"t\"\nfit_reproduced = \"no\""));
        assert!(
            e.contains("fit_reproduced: invalid type: string \"no\""),
            "{e}"
        );
    }

    #[test]
    fn good_file_and_overrides() {
        let s = Scenario::from_toml_str(GOOD, "my.toml").unwrap();
        assert_eq!(s.params.soil.plastic_stiffness_n_per_m, Some(2e8));
        let s = Scenario::from_toml_str_with_overrides(
            GOOD,
            "my.toml",
            &[
                "soil.k_e=1e8".into(),
                "f=54".into(),
                "k_p=inf".into(),
                "load.mode=force".into(),
            ],
        )
        .unwrap();
        assert_eq!(s.params.soil.stiffness_n_per_m, 1e8);
        assert_eq!(s.params.exciter.freq_hz, 54.0);
        assert_eq!(s.params.soil.plastic_stiffness_n_per_m, None);
        assert_eq!(s.params.load.mode, LoadMode::Force);
    }

    #[test]
    fn cone_soil_is_derived_and_never_mixed_with_direct_values() {
        let s = Scenario::bundled("cone-example").unwrap();
        let cone = s.cone.expect("the cone example derives its soil");
        let k = cone.stiffness();
        assert_eq!(s.params.soil.stiffness_n_per_m, k.stiffness_n_per_m);
        assert_eq!(s.params.soil.damping_ns_per_m, k.damping_ns_per_m);
        // The paper's frames give their soil directly.
        for name in ["frame1", "frame2", "frame3"] {
            assert!(Scenario::bundled(name).unwrap().cone.is_none(), "{name}");
        }
        // Both in one file: refused, naming what was given and what to do instead.
        let both = format!(
            "{}\n[soil.cone]\nshear_modulus_pa = 2e7\npoisson_ratio = 0.3\ndensity_kg_m3 = 1900\nplate_area_m2 = 0.4\n",
            GOOD
        );
        let e = err_of(&both);
        assert!(
            e.contains("my.toml")
                && e.contains("[soil]")
                && e.contains("stiffness_n_per_m (k_e) and damping_ns_per_m (c_e)")
                && e.contains("not both"),
            "{e}"
        );
        // ... and so is an override of k_e on a file that gives both (the file's error).
        let e = Scenario::from_toml_str_with_overrides(&both, "my.toml", &["k_e=1e8".into()])
            .unwrap_err()
            .to_string();
        assert!(e.contains("not both"), "{e}");
        // An override of k_e on a cone soil replaces the cone's value, c_e following as
        // sqrt(k_e) (as `--set`'s help says, and as a map's soil-stiffness axis does); c_e alone
        // keeps the cone's k_e; the soil is then given, not the cone's.
        let k_e = Scenario::bundled_with_overrides("cone-example", &["k_e=1e8".into()]).unwrap();
        assert_eq!(k_e.params.soil.stiffness_n_per_m, 1e8);
        let want = k.damping_ns_per_m * (1e8 / k.stiffness_n_per_m).sqrt();
        assert!((k_e.params.soil.damping_ns_per_m / want - 1.0).abs() < 1e-15);
        assert!(k_e.cone.is_none());
        let c_e =
            Scenario::bundled_with_overrides("cone-example", &["soil.c_e=1e5".into()]).unwrap();
        assert_eq!(c_e.params.soil.stiffness_n_per_m, k.stiffness_n_per_m);
        assert_eq!(c_e.params.soil.damping_ns_per_m, 1e5);
        let both_set =
            Scenario::bundled_with_overrides("cone-example", &["k_e=1e8".into(), "c_e=2e5".into()])
                .unwrap();
        assert_eq!(both_set.params.soil.damping_ns_per_m, 2e5);
        // A bad cone is still an error of the cone, override or not.
        let e = Scenario::bundled_with_overrides(
            "cone-example",
            &["k_e=1e8".into(), "soil.cone.poisson_ratio=0.7".into()],
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("poisson_ratio"), "{e}");
        // The cone soil's own key moves it.
        let s = Scenario::bundled_with_overrides(
            "cone-example",
            &["soil.cone.shear_modulus_pa=5.6e7".into()],
        )
        .unwrap();
        let ratio = s.params.soil.stiffness_n_per_m / k.stiffness_n_per_m;
        assert!((ratio - 2.0).abs() < 1e-12, "{ratio}");
    }

    #[test]
    fn a_cone_key_on_a_scenario_without_a_cone_says_what_is_missing() {
        let e =
            Scenario::bundled_with_overrides("frame1", &["soil.cone.shear_modulus_pa=4e7".into()])
                .unwrap_err()
                .to_string();
        assert!(
            e.contains(
                "override `soil.cone.shear_modulus_pa=4e7`: the scenario has no [soil.cone] table"
            ) && e.contains("such as cone-example"),
            "{e}"
        );
        // Where there is one, it moves the soil.
        assert!(Scenario::bundled_with_overrides(
            "cone-example",
            &["soil.cone.shear_modulus_pa=4e7".into()]
        )
        .is_ok());
    }

    #[test]
    fn an_undotted_key_that_is_no_symbol_is_a_typo_with_a_suggestion() {
        let e = |o: &str| {
            Scenario::bundled_with_overrides("frame1", &[o.into()])
                .unwrap_err()
                .to_string()
        };
        let t = e("k_ee=1");
        assert!(
            t.contains("override `k_ee=1`: no scenario key `k_ee`")
                && t.contains("did you mean k_e (soil.stiffness_n_per_m)?"),
            "{t}"
        );
        assert!(e("mf=1").contains("did you mean m_f (machine.frame_mass_kg)?"));
        let t = e("zzzzzz=1");
        assert!(t.contains("m_f, m_b") && !t.contains("did you mean"), "{t}");
        // Symbols and the top-level texts still work.
        let s = Scenario::bundled_with_overrides(
            "frame1",
            &["k_e=6e7".into(), "name=mine".into(), "description=x".into()],
        )
        .unwrap();
        assert_eq!(
            (s.name.as_str(), s.params.soil.stiffness_n_per_m),
            ("mine", 6e7)
        );
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "ab"), 2);
        assert_eq!(edit_distance("k_e", "k_e"), 0);
    }

    #[test]
    fn errors_name_file_key_and_expectation() {
        let e = err_of(&GOOD.replace("plate_mass_kg = 295", "plate_mass_kg = -295"));
        assert!(
            e.contains("my.toml") && e.contains("machine.plate_mass_kg") && e.contains("> 0"),
            "{e}"
        );
        let e = err_of(&GOOD.replace("freq_hz = 51", "freq_hz = 0"));
        assert!(e.contains("exciter.freq_hz") && e.contains("> 0"), "{e}");
        let e = err_of(&GOOD.replace("freq_hz = 51", "freq_hz = nan"));
        assert!(e.contains("exciter.freq_hz"), "{e}");
        let e = err_of(&GOOD.replace("freq_hz = 51", "freq_hz = 51\nfrequency = 3"));
        assert!(e.contains("unknown field `frequency`"), "{e}");
        // Every table, the machine's and the cone's too, rejects a typo (a silently ignored
        // override would be worse than an error).
        let e = err_of(&GOOD.replace(
            "plate_mass_kg = 295",
            "plate_mass_kg = 295\nplate_mas_kg = 1",
        ));
        assert!(e.contains("unknown field `plate_mas_kg`"), "{e}");
        let e = Scenario::bundled_with_overrides(
            "cone-example",
            &["soil.cone.shear_modulus=3e7".into()],
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("unknown field `shear_modulus`"), "{e}");
        let cut = GOOD.split("[soil]").next().unwrap();
        let e = err_of(cut);
        assert!(e.contains("[soil]") && e.contains("missing"), "{e}");
        let e = err_of(&GOOD.replace("plastic_stiffness_n_per_m = 2e8", ""));
        assert!(e.contains("plastic_stiffness_n_per_m"), "{e}");
        let e = err_of("name = ");
        assert!(e.contains("my.toml") && e.contains("line 1"), "{e}");
        let e = Scenario::from_toml_str_with_overrides(GOOD, "my.toml", &["soil.k_e".into()])
            .unwrap_err()
            .to_string();
        assert!(e.contains("KEY=VALUE"), "{e}");
    }
}
