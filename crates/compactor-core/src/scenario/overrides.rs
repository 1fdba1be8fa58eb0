//! Overrides (`key=value`, the key dotted or a paper symbol from [`ALIASES`]) applied to the
//! TOML tree before it is read, so they are checked exactly like the file.

use std::fmt;

use thiserror::Error;

use super::bundled::bundled_with_table;
use super::ScenarioError;

/// Paper symbols accepted in overrides, and the scenario key each stands for.
pub const ALIASES: &[(&str, &str)] = &[
    ("m_f", "machine.frame_mass_kg"),
    ("m_b", "machine.plate_mass_kg"),
    ("m_e", "machine.eccentric_mass_kg"),
    ("e", "machine.eccentricity_m"),
    ("k_r", "machine.buffer_stiffness_n_per_m"),
    ("c_r", "machine.buffer_damping_ns_per_m"),
    ("f", "exciter.freq_hz"),
    ("freq", "exciter.freq_hz"),
    ("phi0", "exciter.phase_deg"),
    ("m_a", "load.added_mass_kg"),
    ("k_e", "soil.stiffness_n_per_m"),
    ("c_e", "soil.damping_ns_per_m"),
    ("k_p", "soil.plastic_stiffness_n_per_m"),
    ("x_e", "rocking.exciter_ahead_m"),
    ("h_e", "rocking.exciter_above_m"),
];

/// The scenario key an override's `key` names: a paper symbol from [`ALIASES`] stands for its
/// full key, alone or after that key's own section (`k_e` and `soil.k_e` are
/// `soil.stiffness_n_per_m`; `soil.f` is the key `soil.f`, which a scenario does not have, not
/// the exciter's frequency). Any other key is returned as it is.
///
/// ```
/// use compactor_core::scenario::resolve_key;
/// assert_eq!(resolve_key("m_a"), "load.added_mass_kg");
/// assert_eq!(resolve_key("load.m_a"), "load.added_mass_kg");
/// assert_eq!(resolve_key("soil.f"), "soil.f");
/// assert_eq!(resolve_key("soil.damping_ns_per_m"), "soil.damping_ns_per_m");
/// ```
pub fn resolve_key(key: &str) -> &str {
    ALIASES
        .iter()
        .find(|(alias, full)| {
            *alias == key
                || full.split_once('.').is_some_and(|(section, _)| {
                    key.strip_prefix(section)
                        .and_then(|rest| rest.strip_prefix('.'))
                        == Some(*alias)
                })
        })
        .map(|(_, full)| *full)
        .unwrap_or(key)
}

/// The Levenshtein distance of two short ASCII keys (insertions, deletions, substitutions).
pub(super) fn edit_distance(a: &str, b: &str) -> usize {
    let b = b.as_bytes();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.bytes().enumerate() {
        let mut diag = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let next = (row[j + 1] + 1)
                .min(row[j] + 1)
                .min(diag + usize::from(ca != cb));
            diag = row[j + 1];
            row[j + 1] = next;
        }
    }
    row[b.len()]
}

/// The table on the way to `key` (dotted, or a paper symbol from [`ALIASES`]) that the
/// scenario `text` does not have, e.g. `soil.cone` for `soil.cone.shear_modulus_pa` in `frame3`
/// (whose soil is given by `k_e` and `c_e`, not by the cone model). `None` when every table
/// along the key is there, when a part of the way is a value and not a table, or when `text` is
/// not TOML.
///
/// ```
/// use compactor_core::scenario::{bundled_text, missing_table};
/// let frame3 = bundled_text("frame3").unwrap();
/// assert_eq!(missing_table(frame3, "soil.cone.shear_modulus_pa").as_deref(), Some("soil.cone"));
/// assert_eq!(missing_table(frame3, "m_f"), None);
/// let cone = bundled_text("cone-example").unwrap();
/// assert_eq!(missing_table(cone, "soil.cone.shear_modulus_pa"), None);
/// ```
pub fn missing_table(text: &str, key: &str) -> Option<String> {
    missing_table_in(&text.parse().ok()?, key)
}

/// [`missing_table`] of a parsed tree.
pub(super) fn missing_table_in(table: &toml::Table, key: &str) -> Option<String> {
    let parts: Vec<&str> = resolve_key(key).split('.').collect();
    let mut node = table;
    for (i, part) in parts.iter().enumerate().take(parts.len().saturating_sub(1)) {
        match node.get(*part) {
            None => return Some(parts[..=i].join(".")),
            Some(toml::Value::Table(t)) => node = t,
            Some(_) => return None,
        }
    }
    None
}

/// The value an override gives a scenario key: what the TOML file could write there. Made from
/// `f64`, `i64`, `i32`, `bool`, `&str` and `String`, so `Scenario::with([("m_a", 1000.0)])` and
/// `with([("load.mode", "force")])` need no conversion.
#[derive(Debug, Clone, PartialEq)]
pub enum OverrideValue {
    /// A number with a fraction or an exponent, `inf` or `nan`.
    Float(f64),
    /// A whole number (TOML reads it as a float where the key is one).
    Integer(i64),
    /// `true` or `false` (`fit_reproduced`).
    Bool(bool),
    /// A word: `force` or `mass` for `load.mode`, a name, a description.
    Text(String),
}

impl OverrideValue {
    /// The value as the text of a `--set KEY=VALUE`: a TOML value (`54.0`, `1e20`, `inf`,
    /// `true`), or any other text as a word (`force`).
    ///
    /// ```
    /// use compactor_core::scenario::OverrideValue;
    /// assert_eq!(OverrideValue::parse("1e8"), OverrideValue::Float(1e8));
    /// assert_eq!(OverrideValue::parse("inf"), OverrideValue::Float(f64::INFINITY));
    /// assert_eq!(OverrideValue::parse("40"), OverrideValue::Integer(40));
    /// assert_eq!(OverrideValue::parse("\"a b\""), OverrideValue::Text("a b".into()));
    /// assert_eq!(OverrideValue::parse("force"), OverrideValue::Text("force".into()));
    /// ```
    pub fn parse(text: &str) -> Self {
        let text = text.trim();
        let parsed = format!("v = {text}")
            .parse::<toml::Table>()
            .ok()
            .and_then(|mut t| t.remove("v"));
        match parsed {
            Some(toml::Value::Float(v)) => Self::Float(v),
            Some(toml::Value::Integer(v)) => Self::Integer(v),
            Some(toml::Value::Boolean(v)) => Self::Bool(v),
            Some(toml::Value::String(v)) => Self::Text(v),
            _ => Self::Text(text.to_string()),
        }
    }

    fn to_toml(&self) -> toml::Value {
        match self {
            Self::Float(v) => toml::Value::Float(*v),
            Self::Integer(v) => toml::Value::Integer(*v),
            Self::Bool(v) => toml::Value::Boolean(*v),
            Self::Text(v) => toml::Value::String(v.clone()),
        }
    }
}

/// As a `--set` writes it: a float in its shortest exact form (`1000.0`, `1e20`, `inf`).
impl fmt::Display for OverrideValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Float(v) if v.is_nan() => f.write_str("nan"),
            Self::Float(v) if v.is_infinite() => f.write_str(if *v > 0.0 { "inf" } else { "-inf" }),
            Self::Float(v) => write!(f, "{v:?}"),
            Self::Integer(v) => write!(f, "{v}"),
            Self::Bool(v) => write!(f, "{v}"),
            Self::Text(v) => f.write_str(v),
        }
    }
}

impl From<f64> for OverrideValue {
    fn from(v: f64) -> Self {
        Self::Float(v)
    }
}

impl From<i64> for OverrideValue {
    fn from(v: i64) -> Self {
        Self::Integer(v)
    }
}

impl From<i32> for OverrideValue {
    fn from(v: i32) -> Self {
        Self::Integer(v.into())
    }
}

impl From<bool> for OverrideValue {
    fn from(v: bool) -> Self {
        Self::Bool(v)
    }
}

impl From<&str> for OverrideValue {
    fn from(v: &str) -> Self {
        Self::Text(v.to_string())
    }
}

impl From<String> for OverrideValue {
    fn from(v: String) -> Self {
        Self::Text(v)
    }
}

/// Why an override cannot be applied to a scenario's tree ([`ScenarioError::Override`]).
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum OverrideProblem {
    /// A `--set` text without `=`.
    #[error("expected KEY=VALUE, e.g. soil.k_e=1e8")]
    NotKeyValue,
    /// An undotted key that is neither a paper symbol nor a top-level text: a typo.
    #[error(
        "no scenario key `{given}`: expected a paper symbol ({}), `model`, or a dotted key such \
         as soil.stiffness_n_per_m{}",
        symbols(),
        near.map(|(a, full)| format!("; did you mean {a} ({full})?")).unwrap_or_default()
    )]
    UnknownKey {
        /// The key as given.
        given: String,
        /// The paper symbol nearest to it (within two edits) and its key.
        near: Option<(&'static str, &'static str)>,
    },
    /// An empty key, or an empty part of a dotted one (`soil..k`).
    #[error("empty key segment in `{key}`")]
    EmptySegment {
        /// The key as resolved.
        key: String,
    },
    /// A part of the dotted key is a value, not a table (`exciter.freq_hz.x`).
    #[error("`{part}` in `{key}` is not a table")]
    NotATable {
        /// The key as resolved.
        key: String,
        /// The part that is a value.
        part: String,
    },
    /// A cone key on a scenario whose soil is given by `k_e` and `c_e`.
    #[error(
        "the scenario has no [soil.cone] table (its soil is given by k_e and c_e: set those, \
         e.g. --set k_e=6e7); the cone's keys need a scenario with that table, such as {}",
        .with.join(", ")
    )]
    NoConeTable {
        /// The bundled scenarios that have one.
        with: Vec<&'static str>,
    },
    /// The scenario was made from parameters ([`Scenario::from_params`](super::Scenario::from_params)),
    /// not read from TOML: it has no tree to change.
    #[error(
        "the scenario was made from parameters, not read from TOML: it has no table to override \
         (read a scenario file or a bundled name instead)"
    )]
    NoTable,
}

fn symbols() -> String {
    ALIASES
        .iter()
        .map(|(a, _)| *a)
        .collect::<Vec<_>>()
        .join(", ")
}

/// Splits a `--set` text `KEY=VALUE` into its key (trimmed, as given) and value.
pub(super) fn split_override(
    text: &str,
    origin: &str,
) -> Result<(String, OverrideValue), ScenarioError> {
    let (key, value) = text
        .split_once('=')
        .ok_or_else(|| ScenarioError::Override {
            origin: origin.to_string(),
            key: text.trim().to_string(),
            value: None,
            text: text.to_string(),
            problem: Box::new(OverrideProblem::NotKeyValue),
        })?;
    Ok((key.trim().to_string(), OverrideValue::parse(value)))
}

/// Sets the scenario key `given` (dotted, or a paper symbol from [`ALIASES`]) to `value` in a
/// TOML tree; returns the full key it set. `text` is the override as the user wrote it, for
/// the error.
pub(super) fn apply_override(
    table: &mut toml::Table,
    given: &str,
    value: &OverrideValue,
    text: &str,
    origin: &str,
) -> Result<String, ScenarioError> {
    let err = |problem: OverrideProblem| ScenarioError::Override {
        origin: origin.to_string(),
        key: given.to_string(),
        value: Some(value.clone()),
        text: text.to_string(),
        problem: Box::new(problem),
    };
    let key = resolve_key(given);
    // An undotted key is a paper symbol or one of the top-level texts (`model` among them, so an
    // override can choose the rocking model where the file says nothing): anything else is a typo
    // (`k_ee`), which serde would report as an unknown top-level table.
    if !key.contains('.')
        && !ALIASES.iter().any(|(a, _)| *a == key)
        && !["name", "description", "source", "model"].contains(&key)
        && table.get(key).is_none_or(|v| v.is_table())
    {
        let near = ALIASES
            .iter()
            .map(|(a, full)| (edit_distance(a, key), *a, *full))
            .filter(|(d, ..)| *d <= 2)
            .min_by_key(|(d, ..)| *d)
            .map(|(_, a, full)| (a, full));
        return Err(err(OverrideProblem::UnknownKey {
            given: given.to_string(),
            near,
        }));
    }
    let mut parts = key.split('.').peekable();
    let mut node = table;
    while let Some(part) = parts.next() {
        if part.is_empty() {
            return Err(err(OverrideProblem::EmptySegment {
                key: key.to_string(),
            }));
        }
        if parts.peek().is_none() {
            node.insert(part.to_string(), value.to_toml());
            return Ok(key.to_string());
        }
        // A cone key on a scenario whose soil is given by k_e and c_e would make a cone table
        // of one key beside them: say what is missing instead ("soil.cone: missing field
        // poisson_ratio" was all a user saw).
        if key.starts_with("soil.cone.") && part == "cone" && !node.contains_key("cone") {
            return Err(err(OverrideProblem::NoConeTable {
                with: bundled_with_table("soil.cone"),
            }));
        }
        let entry = node
            .entry(part.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        node = entry.as_table_mut().ok_or_else(|| {
            err(OverrideProblem::NotATable {
                key: key.to_string(),
                part: part.to_string(),
            })
        })?;
    }
    Err(err(OverrideProblem::EmptySegment {
        key: key.to_string(),
    }))
}
