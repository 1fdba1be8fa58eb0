//! A scenario's choice of model (`model = "vertical"` or `"rocking"`) and its `[rocking]` table:
//! the rocking plate's geometry ([`RockingGeometry`]), each value the file's or MODEL.md's
//! default, which is assumed (not in the source paper) and said to be so.

use serde::{Deserialize, Serialize};

use super::ScenarioError;
use crate::model::rocking::{RockingGeometry, RotationSense};
use crate::names::stable_names;

/// Which model a scenario runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ModelKind {
    /// The paper's vertical two-mass model (the default).
    #[default]
    Vertical,
    /// The rocking plate: heave and pitch, two contact edges (MODEL.md's second model).
    Rocking,
}

impl ModelKind {
    /// True for the vertical model.
    pub(crate) fn is_vertical(&self) -> bool {
        *self == ModelKind::Vertical
    }
}

// Its name in a scenario and on the command line.
stable_names!(ModelKind, "model", {
    Vertical => "vertical",
    Rocking => "rocking",
});

/// Where a geometry value came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ValueSource {
    /// The scenario's `[rocking]` table (or an override of it).
    Scenario,
    /// MODEL.md's default: assumed by this project, not in the source paper.
    Assumed,
}

/// The keys of the `[rocking]` table, in [`RockingSpec::values`]' order.
pub const ROCKING_KEYS: [&str; 7] = [
    "contact_length_m",
    "plate_pitch_inertia_kg_m2",
    "frame_pitch_inertia_kg_m2",
    "buffer_arm_m",
    "exciter_ahead_m",
    "exciter_above_m",
    "sense",
];

/// A scenario's rocking geometry and where each of its values came from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RockingSpec {
    /// The geometry (validated).
    pub geometry: RockingGeometry,
    /// Per key of [`ROCKING_KEYS`]: given by the scenario, or assumed.
    pub sources: [ValueSource; 7],
}

impl Default for RockingSpec {
    fn default() -> Self {
        Self {
            geometry: RockingGeometry::default(),
            sources: [ValueSource::Assumed; 7],
        }
    }
}

impl RockingSpec {
    /// `(key, value as text, source)` for each value, in [`ROCKING_KEYS`]' order.
    pub fn values(&self) -> Vec<(&'static str, String, ValueSource)> {
        let g = &self.geometry;
        let text = [
            g.contact_length_m.to_string(),
            g.plate_pitch_inertia_kg_m2.to_string(),
            g.frame_pitch_inertia_kg_m2.to_string(),
            g.buffer_arm_m.to_string(),
            g.exciter_ahead_m.to_string(),
            g.exciter_above_m.to_string(),
            match g.sense {
                RotationSense::Normal => "normal".to_string(),
                RotationSense::Reversed => "reversed".to_string(),
            },
        ];
        ROCKING_KEYS
            .into_iter()
            .zip(text)
            .zip(self.sources)
            .map(|((k, v), s)| (k, v, s))
            .collect()
    }

    /// True when no value came from the scenario.
    pub(crate) fn all_assumed(&self) -> bool {
        self.sources.iter().all(|s| *s == ValueSource::Assumed)
    }
}

/// The `[rocking]` table as written: every key optional.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct WireRocking {
    contact_length_m: Option<f64>,
    plate_pitch_inertia_kg_m2: Option<f64>,
    frame_pitch_inertia_kg_m2: Option<f64>,
    buffer_arm_m: Option<f64>,
    exciter_ahead_m: Option<f64>,
    exciter_above_m: Option<f64>,
    sense: Option<RotationSense>,
}

impl WireRocking {
    /// The geometry, MODEL.md's default for each key left out, validated (an error names the
    /// key, `rocking.<key>`, and the range expected).
    pub(super) fn into_spec(self, origin: &str) -> Result<RockingSpec, ScenarioError> {
        let d = RockingGeometry::default();
        let mut sources = [ValueSource::Assumed; 7];
        let mut take = |i: usize, v: Option<f64>, default: f64| {
            v.inspect(|_| sources[i] = ValueSource::Scenario)
                .unwrap_or(default)
        };
        let mut geometry = RockingGeometry {
            contact_length_m: take(0, self.contact_length_m, d.contact_length_m),
            plate_pitch_inertia_kg_m2: take(
                1,
                self.plate_pitch_inertia_kg_m2,
                d.plate_pitch_inertia_kg_m2,
            ),
            frame_pitch_inertia_kg_m2: take(
                2,
                self.frame_pitch_inertia_kg_m2,
                d.frame_pitch_inertia_kg_m2,
            ),
            buffer_arm_m: take(3, self.buffer_arm_m, d.buffer_arm_m),
            exciter_ahead_m: take(4, self.exciter_ahead_m, d.exciter_ahead_m),
            exciter_above_m: take(5, self.exciter_above_m, d.exciter_above_m),
            sense: d.sense,
        };
        if let Some(s) = self.sense {
            geometry.sense = s;
            sources[6] = ValueSource::Scenario;
        }
        geometry
            .validate()
            .map_err(|source| ScenarioError::Invalid {
                origin: origin.to_string(),
                line: None,
                set_by: None,
                source,
            })?;
        Ok(RockingSpec { geometry, sources })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{bundled_text, Scenario};

    /// Frame 3 with a top-level `model = ...` line (`top`, may be empty) and overrides.
    fn with_top(top: &str, overrides: &[&str]) -> Result<Scenario, ScenarioError> {
        let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
        let text = format!("{top}\n{}", bundled_text("frame3").unwrap());
        Scenario::from_toml_str_with_overrides(&text, "frame3.toml", &o)
    }

    fn with(overrides: &[&str]) -> Result<Scenario, ScenarioError> {
        with_top("", overrides)
    }

    /// A bundled scenario runs the vertical model with the assumed geometry; `model` and each
    /// key of `[rocking]` are read, the others stay assumed.
    #[test]
    fn the_model_and_each_geometry_value_are_read_and_marked_by_their_source() {
        let s = with(&[]).unwrap();
        assert_eq!(s.model, ModelKind::Vertical);
        assert_eq!(s.rocking, RockingSpec::default());
        let s = with_top(
            "model = \"rocking\"",
            &["rocking.exciter_ahead_m=0.05", "rocking.sense=reversed"],
        )
        .unwrap();
        assert_eq!(s.model, ModelKind::Rocking);
        let g = s.rocking.geometry;
        assert_eq!(g.exciter_ahead_m, 0.05);
        assert_eq!(g.sense, RotationSense::Reversed);
        assert_eq!(
            g.contact_length_m,
            RockingGeometry::default().contact_length_m
        );
        let given: Vec<&str> = s
            .rocking
            .values()
            .into_iter()
            .filter(|(_, _, src)| *src == ValueSource::Scenario)
            .map(|(k, _, _)| k)
            .collect();
        assert_eq!(given, ["exciter_ahead_m", "sense"]);
    }

    /// The table written from a spec's values reads back as the same geometry, every value
    /// the scenario's.
    #[test]
    fn a_rocking_table_round_trips() {
        let spec = with(&[
            "rocking.contact_length_m=0.8",
            "rocking.plate_pitch_inertia_kg_m2=15.5",
            "rocking.frame_pitch_inertia_kg_m2=30",
            "rocking.buffer_arm_m=0.25",
            "rocking.exciter_ahead_m=-0.02",
            "rocking.exciter_above_m=0.03",
            "rocking.sense=reversed",
        ])
        .unwrap()
        .rocking;
        // Top-level keys come before the first table.
        let mut table = String::from("[rocking]\n");
        for (k, v, _) in spec.values() {
            if k == "sense" {
                table.push_str(&format!("{k} = \"{v}\"\n"));
            } else {
                table.push_str(&format!("{k} = {v}\n"));
            }
        }
        let text = format!(
            "model = \"rocking\"\n{}\n{table}",
            bundled_text("frame3").unwrap()
        );
        let back = Scenario::from_toml_str(&text, "written.toml").unwrap();
        assert_eq!(back.model, ModelKind::Rocking);
        assert_eq!(back.rocking.geometry, spec.geometry);
        assert!(back
            .rocking
            .sources
            .iter()
            .all(|s| *s == ValueSource::Scenario));
    }

    /// `model` is an override like any key: a file that names no model runs the rocking one
    /// with `model=rocking` (as Python's `{"model": "rocking"}` writes it), a geometry value
    /// set after keeps it, and an unknown model is refused naming the ones there are.
    #[test]
    fn the_model_is_an_override() {
        let frame3 = Scenario::bundled("frame3").unwrap();
        let s = frame3.with([("model", "rocking")]).unwrap();
        assert_eq!(s.model, ModelKind::Rocking);
        assert_eq!(s.with([("x_e", 0.05)]).unwrap().model, ModelKind::Rocking);
        assert_eq!(frame3.model, ModelKind::Vertical);
        let e = frame3
            .with([("model", "pitching")])
            .unwrap_err()
            .to_string();
        assert!(e.contains("model") && e.contains("rocking"), "{e}");
    }

    /// A geometry out of range, an unknown key and an unknown model are errors that name the
    /// key and what was expected.
    #[test]
    fn bad_geometry_errors_name_the_key() {
        for (o, key, expected) in [
            (
                "rocking.contact_length_m=0",
                "rocking.contact_length_m",
                "> 0",
            ),
            ("rocking.buffer_arm_m=-1", "rocking.buffer_arm_m", "> 0"),
            ("rocking.exciter_ahead_m=3", "rocking.exciter_ahead_m", "mm"),
            ("rocking.sense=backwards", "rocking.sense", "reversed"),
            ("rocking.sense=2", "rocking.sense", "-1 (reversed)"),
            ("rocking.sense=true", "rocking.sense", "`reversed`"),
            ("rocking.lever=1", "lever", "rocking"),
        ] {
            let e = with(&[o]).unwrap_err().to_string();
            assert!(e.contains(key) && e.contains(expected), "{o}: {e}");
        }
        let e = with_top("model = \"pitching\"", &[])
            .unwrap_err()
            .to_string();
        assert!(e.contains("model") && e.contains("rocking"), "{e}");
    }
}
