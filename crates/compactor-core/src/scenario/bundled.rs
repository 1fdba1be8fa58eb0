//! The scenarios compiled into the crate, by name.

use super::overrides::missing_table;

/// The scenarios shipped with the tool, compiled in: `(name, TOML text)`.
pub const BUNDLED: &[(&str, &str)] = &[
    ("frame1", include_str!("../../scenarios/frame1.toml")),
    ("frame2", include_str!("../../scenarios/frame2.toml")),
    ("frame3", include_str!("../../scenarios/frame3.toml")),
    (
        "cone-example",
        include_str!("../../scenarios/cone-example.toml"),
    ),
];

/// The bundled scenario every command uses when none is named: time frame 1 of Table 1.
pub const DEFAULT_SCENARIO: &str = "frame1";

/// The TOML text of a bundled scenario.
pub fn bundled_text(name: &str) -> Option<&'static str> {
    BUNDLED.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

/// The bundled scenarios that have the table `table` (dotted, e.g. `soil.cone`), in
/// [`BUNDLED`] order.
///
/// ```
/// assert_eq!(compactor_core::scenario::bundled_with_table("soil.cone"), ["cone-example"]);
/// ```
pub fn bundled_with_table(table: &str) -> Vec<&'static str> {
    let probe = format!("{table}.x");
    BUNDLED
        .iter()
        .filter(|(_, text)| missing_table(text, &probe).is_none())
        .map(|(name, _)| *name)
        .collect()
}

/// The names of the bundled scenarios, comma-separated: `frame1, frame2, frame3, cone-example`.
pub fn bundled_names() -> String {
    BUNDLED
        .iter()
        .map(|(n, _)| *n)
        .collect::<Vec<_>>()
        .join(", ")
}
