//! Overrides (`key=value`, the key dotted or a paper symbol from [`ALIASES`]) applied to the
//! TOML tree before it is read, so they are checked exactly like the file.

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
    let table: toml::Table = text.parse().ok()?;
    let parts: Vec<&str> = resolve_key(key).split('.').collect();
    let mut node = &table;
    for (i, part) in parts.iter().enumerate().take(parts.len().saturating_sub(1)) {
        match node.get(*part) {
            None => return Some(parts[..=i].join(".")),
            Some(toml::Value::Table(t)) => node = t,
            Some(_) => return None,
        }
    }
    None
}

/// Applies `key=value` (key dotted, or a paper symbol from [`ALIASES`]) to a TOML tree; returns
/// the full key it set.
pub(super) fn apply_override(table: &mut toml::Table, text: &str) -> Result<String, ScenarioError> {
    let err = |message: String| ScenarioError::Override {
        text: text.to_string(),
        message,
    };
    let (key, value) = text
        .split_once('=')
        .ok_or_else(|| err("expected KEY=VALUE, e.g. soil.k_e=1e8".into()))?;
    let given = key.trim();
    let key = resolve_key(given);
    // An undotted key is a paper symbol or one of the top-level texts: anything else is a typo
    // (`k_ee`), which serde would report as an unknown top-level table.
    if !key.contains('.')
        && !ALIASES.iter().any(|(a, _)| *a == key)
        && !["name", "description", "source"].contains(&key)
        && table.get(key).is_none_or(|v| v.is_table())
    {
        let near = ALIASES
            .iter()
            .map(|(a, full)| (edit_distance(a, key), *a, *full))
            .filter(|(d, ..)| *d <= 2)
            .min_by_key(|(d, ..)| *d);
        let hint = match near {
            Some((_, a, full)) => format!("; did you mean {a} ({full})?"),
            None => String::new(),
        };
        let symbols: Vec<&str> = ALIASES.iter().map(|(a, _)| *a).collect();
        return Err(err(format!(
            "no scenario key `{given}`: expected a paper symbol ({}) or a dotted key such as \
             soil.stiffness_n_per_m{hint}",
            symbols.join(", ")
        )));
    }
    let value = value.trim();
    // Parse the value as a TOML value: numbers, inf, strings in quotes, bare words as strings.
    let parsed: toml::Value = format!("v = {value}")
        .parse::<toml::Table>()
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(value.to_string()));
    let mut parts = key.split('.').peekable();
    let mut node = table;
    while let Some(part) = parts.next() {
        if part.is_empty() {
            return Err(err(format!("empty key segment in `{key}`")));
        }
        if parts.peek().is_none() {
            node.insert(part.to_string(), parsed);
            return Ok(key.to_string());
        }
        // A cone key on a scenario whose soil is given by k_e and c_e would make a cone table
        // of one key beside them: say what is missing instead ("soil.cone: missing field
        // poisson_ratio" was all a user saw).
        if key.starts_with("soil.cone.") && part == "cone" && !node.contains_key("cone") {
            let with = bundled_with_table("soil.cone").join(", ");
            return Err(err(format!(
                "the scenario has no [soil.cone] table (its soil is given by k_e and c_e: set \
                 those, e.g. --set k_e=6e7); the cone's keys need a scenario with that table, \
                 such as {with}"
            )));
        }
        let entry = node
            .entry(part.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        node = entry
            .as_table_mut()
            .ok_or_else(|| err(format!("`{part}` in `{key}` is not a table")))?;
    }
    Err(err("empty key".into()))
}
