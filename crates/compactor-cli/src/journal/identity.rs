//! What a map is: the identity a journal's header carries ([`MapIdentity`]), its
//! fingerprint, and the words for what differs between two of them.

use std::collections::{BTreeMap, BTreeSet};

use anyhow::Context as _;
use compactor_core::map::{AxisParam, Sweep};
use compactor_core::modes::ClassifyOptions;
use compactor_core::ode::Tolerances;
use compactor_core::scenario::rocking::ModelKind;
use compactor_core::Scenario;
use serde::{Deserialize, Serialize};

use super::fnv1a;

/// Everything that decides a map's cells: two journals with equal identities hold
/// interchangeable cells. It is the map's plan as serialised, read back with serde (the
/// settings and the axes typed, unknown fields refused), so nothing in it is parsed by hand.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapIdentity {
    /// `compactor` version that computed the cells.
    pub tool_version: String,
    /// The scenario.
    pub(crate) scenario: ScenarioInfo,
    /// The axes, first fastest.
    pub(crate) axes: Vec<AxisInfo>,
    /// `none`, `up`, `down` or `both`.
    pub(crate) sweep: SweepMode,
    /// Integrator tolerances.
    pub(crate) tolerances: Tolerances,
    /// Classification options.
    pub(crate) classify: ClassifyOptions,
}

/// The scenario of a map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ScenarioInfo {
    /// Its name, e.g. `frame1`.
    pub(crate) name: String,
    /// What `--scenario` said (a bundled name or a path): where `merge --boundaries` reads it
    /// again. Not part of the fingerprint.
    pub(crate) spec: String,
    /// One line on what it is (not part of the fingerprint).
    pub(crate) description: String,
    /// Where its numbers come from (not part of the fingerprint).
    pub(crate) source: String,
    /// `--set` overrides, in order, as given (their effect is in `values`).
    pub(crate) overrides: Vec<String>,
    /// Every value of the scenario as parsed and resolved, `--set` applied
    /// ([`scenario_values`]): what the fingerprint takes of the scenario.
    pub(crate) values: BTreeMap<String, serde_json::Value>,
}

impl ScenarioInfo {
    /// The model the map ran: `vertical` or `rocking` (its values hold `model` only for the
    /// rocking model, so a vertical journal reads as it always did).
    pub(crate) fn model(&self) -> &str {
        self.values
            .get("model")
            .and_then(|v| v.as_str())
            .unwrap_or("vertical")
    }
}

/// The values of a parsed scenario by dotted key (`machine.frame_mass_kg`,
/// `soil.cone.shear_modulus_pa`, `exciter.phase_rad`), as its serialisation gives them: every
/// value the model reads (a cone's properties too, not only the `k_e` they give), none of the
/// prose (`description`, `source`, notes) and nothing of how the file was written.
pub(crate) fn scenario_values(s: &Scenario) -> BTreeMap<String, serde_json::Value> {
    fn flatten(prefix: &str, v: serde_json::Value, out: &mut BTreeMap<String, serde_json::Value>) {
        match v {
            serde_json::Value::Object(m) => {
                for (k, v) in m {
                    let key = if prefix.is_empty() {
                        k
                    } else {
                        format!("{prefix}.{k}")
                    };
                    flatten(&key, v, out);
                }
            }
            v => {
                out.insert(prefix.to_string(), v);
            }
        }
    }
    let mut out = BTreeMap::new();
    let Ok(serde_json::Value::Object(top)) = serde_json::to_value(s) else {
        return out;
    };
    for (k, v) in top {
        match k.as_str() {
            "name" | "description" | "source" => {}
            "params" => flatten("", v, &mut out),
            "cone" => flatten("soil.cone", v, &mut out),
            // The geometry the rocking model ran, below; which values the file gave is how it
            // was written.
            "rocking" => {}
            _ => flatten(&k, v, &mut out),
        }
    }
    // A rocking map records its whole geometry, the assumed values too (a scenario serialises
    // its `[rocking]` table only when it gave a value), so a change of MODEL.md's defaults
    // is a different map.
    if s.model == ModelKind::Rocking {
        if let Ok(g) = serde_json::to_value(s.rocking.geometry) {
            flatten("rocking", g, &mut out);
        }
    }
    out
}

/// The values that differ between two scenarios, `key old vs new` (the first few, and the
/// count of the others); empty when none does.
fn value_differences(
    old: &BTreeMap<String, serde_json::Value>,
    new: &BTreeMap<String, serde_json::Value>,
) -> String {
    const SHOWN: usize = 4;
    let show = |v: Option<&serde_json::Value>| v.map_or("none".into(), |v| v.to_string());
    let keys: BTreeSet<&String> = old.keys().chain(new.keys()).collect();
    let differ: Vec<String> = keys
        .into_iter()
        .filter(|k| old.get(*k) != new.get(*k))
        .map(|k| format!("{k} {} vs {}", show(old.get(k)), show(new.get(k))))
        .collect();
    let mut text = differ[..differ.len().min(SHOWN)].join(", ");
    if differ.len() > SHOWN {
        text.push_str(&format!(" and {} more", differ.len() - SHOWN));
    }
    text
}

/// One axis of a map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct AxisInfo {
    /// Column name in `map.csv`, e.g. `freq_hz`.
    pub(crate) name: String,
    /// Unit symbol.
    pub(crate) unit: String,
    /// Axis label on pictures, e.g. `f [Hz]`.
    pub(crate) label: String,
    /// What it varies: a standard quantity or a scenario key (the core's [`AxisParam`]).
    pub(crate) param: AxisParam,
    /// The values, increasing.
    pub(crate) values: Vec<f64>,
}

/// Continuation along the frequency axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub(crate) enum SweepMode {
    /// Every cell from rest (the default).
    None,
    /// Upwards in frequency, each cell from its neighbour's end state.
    Up,
    /// Downwards.
    Down,
    /// Both, and a map of where they differ.
    Both,
}

impl SweepMode {
    /// The directions run.
    pub(crate) fn directions(self) -> Vec<Option<Sweep>> {
        match self {
            SweepMode::None => vec![None],
            SweepMode::Up => vec![Some(Sweep::Up)],
            SweepMode::Down => vec![Some(Sweep::Down)],
            SweepMode::Both => vec![Some(Sweep::Up), Some(Sweep::Down)],
        }
    }
}

impl MapIdentity {
    /// Number of cells per direction.
    pub(crate) fn num_cells(&self) -> usize {
        self.axes.iter().map(|a| a.values.len()).product()
    }

    /// [`num_cells`](Self::num_cells), refusing a count that overflows or has an empty axis
    /// (a damaged or hand-made header).
    pub(crate) fn checked_num_cells(&self) -> anyhow::Result<usize> {
        self.axes
            .iter()
            .try_fold(1usize, |n, a| n.checked_mul(a.values.len()))
            .filter(|n| *n > 0)
            .context("line 1 (the header): its axes give no cells or too many")
    }

    /// Coordinates of cell `index`, first axis fastest.
    pub(crate) fn coords(&self, mut index: usize) -> Vec<f64> {
        self.axes
            .iter()
            .map(|a| {
                let n = a.values.len();
                let v = a.values[index % n];
                index /= n;
                v
            })
            .collect()
    }

    /// The fingerprint: FNV-1a 64 of the identity's JSON, hex.
    /// The fingerprint: FNV-1a 64 of what the map means, hex. The scenario enters as its
    /// resolved values, not as spelled: `--scenario sc/x.toml`, `./sc/x.toml` and the absolute
    /// path, a comment edited in the file, `--set m_a=350` against a file saying so, are one
    /// map; the description and source (prose) are not part of it either.
    pub fn fingerprint(&self) -> String {
        #[derive(Serialize)]
        struct Meaning<'a> {
            tool_version: &'a str,
            scenario: &'a str,
            values: &'a BTreeMap<String, serde_json::Value>,
            axes: &'a [AxisInfo],
            sweep: SweepMode,
            tolerances: &'a Tolerances,
            classify: &'a ClassifyOptions,
        }
        let meaning = Meaning {
            tool_version: &self.tool_version,
            scenario: &self.scenario.name,
            values: &self.scenario.values,
            axes: &self.axes,
            sweep: self.sweep,
            tolerances: &self.tolerances,
            classify: &self.classify,
        };
        let json = serde_json::to_string(&meaning).unwrap_or_default();
        format!("{:016x}", fnv1a(json.as_bytes()))
    }

    /// What differs between `self` and `other`, in words (empty when nothing does).
    pub(crate) fn differences(&self, other: &MapIdentity) -> Vec<String> {
        let mut d = Vec::new();
        if self.tool_version != other.tool_version {
            d.push(format!(
                "tool version {} vs {}",
                self.tool_version, other.tool_version
            ));
        }
        let (a, b) = (&self.scenario, &other.scenario);
        if a.name != b.name {
            d.push(format!("scenario `{}` vs `{}`", a.name, b.name));
        }
        if a.model() != b.model() {
            d.push(format!(
                "model {} vs {} (a journal holds the cells of one model: give the --model, or \
                 the scenario's `model`, it was computed with)",
                a.model(),
                b.model()
            ));
        }
        let unmodelled = |v: &BTreeMap<String, serde_json::Value>| {
            let mut v = v.clone();
            v.remove("model");
            v
        };
        let changed = value_differences(&unmodelled(&a.values), &unmodelled(&b.values));
        if !changed.is_empty() {
            if a.spec == b.spec && a.overrides == b.overrides {
                // Same --scenario and --set, other values: the file was edited.
                d.push(format!(
                    "the scenario `{}` changed since the journal was written ({changed})",
                    a.spec
                ));
            } else {
                d.push(format!(
                    "scenario values ({changed}; `{}` with {:?} vs `{}` with {:?})",
                    a.spec, a.overrides, b.spec, b.overrides
                ));
            }
        }
        if self.axes != other.axes {
            // The axes that differ, each with its values (all of them when few, else the ends).
            let show = |x: &AxisInfo| {
                let v = &x.values;
                let list = if v.len() <= 6 {
                    v.iter()
                        .map(|f| f.to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                } else {
                    format!("{} .. {}", v[0], v[v.len() - 1])
                };
                format!(
                    "{} {}: {list}",
                    x.name,
                    crate::numfmt::plural(v.len(), "value")
                )
            };
            let n = self.axes.len().max(other.axes.len());
            let mut what = Vec::new();
            for i in 0..n {
                match (self.axes.get(i), other.axes.get(i)) {
                    (Some(a), Some(b)) if a == b => {}
                    (Some(a), Some(b)) => what.push(format!("{} vs {}", show(a), show(b))),
                    (Some(a), None) => what.push(format!("{} vs no such axis", show(a))),
                    (None, Some(b)) => what.push(format!("no such axis vs {}", show(b))),
                    (None, None) => {}
                }
            }
            d.push(format!("axes ({})", what.join("; ")));
        }
        if self.sweep != other.sweep {
            d.push(format!("sweep {:?} vs {:?}", self.sweep, other.sweep));
        }
        if self.tolerances != other.tolerances {
            d.push("integrator tolerances (--rtol)".into());
        }
        if self.classify != other.classify {
            let json = |o: &ClassifyOptions| serde_json::to_value(o).unwrap_or_default();
            d.push(format!(
                "classification options ({})",
                classify_differences(&json(&self.classify), &json(&other.classify))
            ));
        }
        d
    }
}

/// The classification options that differ between two journals, `old vs new`, each named by
/// the flag that sets it (`--p-max 32 vs 16`) or, for one no flag sets, by its name with the
/// note that another version of compactor (other defaults) made the map.
fn classify_differences(old: &serde_json::Value, new: &serde_json::Value) -> String {
    let flag = |key: &str| match key {
        "max_periods" => Some("--max-periods"),
        "transient_periods" => Some("--transient"),
        "p_max" => Some("--p-max"),
        _ => None,
    };
    let (Some(a), Some(b)) = (old.as_object(), new.as_object()) else {
        return "--max-periods, --transient, --p-max".into();
    };
    let show = |v: Option<&serde_json::Value>| v.map_or("none".into(), |v| v.to_string());
    let keys: BTreeSet<&String> = a.keys().chain(b.keys()).collect();
    let (mut parts, mut unflagged) = (Vec::new(), Vec::new());
    for key in keys {
        let (x, y) = (a.get(key), b.get(key));
        if x == y {
            continue;
        }
        if flag(key).is_none() {
            unflagged.push(key.as_str());
        }
        parts.push(format!(
            "{} {} vs {}",
            flag(key).unwrap_or(key),
            show(x),
            show(y)
        ));
    }
    let mut text = parts.join(", ");
    if !unflagged.is_empty() {
        text.push_str(&format!(
            "; no flag sets {}: another version of compactor, with other defaults, made that map",
            unflagged.join(", ")
        ));
    }
    text
}

/// A small identity for the journal's unit tests.
#[cfg(test)]
pub(crate) fn test_identity() -> MapIdentity {
    let values = [
        ("machine.frame_mass_kg", serde_json::json!(385.0)),
        ("soil.stiffness_n_per_m", serde_json::json!(5.7e7)),
    ];
    MapIdentity {
        tool_version: "0.1.0".into(),
        scenario: ScenarioInfo {
            name: "frame1".into(),
            spec: "./mine.toml".into(),
            description: String::new(),
            source: String::new(),
            overrides: vec!["k_p=inf".into()],
            values: values.map(|(k, v)| (k.to_string(), v)).into(),
        },
        axes: vec![AxisInfo {
            name: "freq_hz".into(),
            unit: "Hz".into(),
            label: "f [Hz]".into(),
            param: AxisParam::FreqHz,
            values: vec![40.0, 45.0, 50.0, 55.0],
        }],
        sweep: SweepMode::None,
        tolerances: Tolerances::default(),
        classify: ClassifyOptions {
            max_periods: 300,
            ..ClassifyOptions::default()
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use compactor_core::model::rocking::RockingGeometry;
    use compactor_core::scenario::rocking::ValueSource;

    fn identity() -> MapIdentity {
        test_identity()
    }

    /// Issue 12: resuming after editing the scenario file printed two identical strings
    /// (`scenario (`x` with [] vs `x` with [])`) as the difference; now the edited value is
    /// named, old and new.
    #[test]
    fn an_edited_scenario_file_is_named_as_the_difference() {
        let a = identity();
        let mut b = identity();
        b.scenario
            .values
            .insert("soil.stiffness_n_per_m".into(), serde_json::json!(6e7));
        let d = a.differences(&b).join("; ");
        assert!(
            d.contains("`./mine.toml` changed since the journal was written")
                && d.contains("soil.stiffness_n_per_m 57000000.0 vs 60000000.0"),
            "{d}"
        );
        b.scenario.overrides.clear();
        let d = a.differences(&b).join("; ");
        assert!(d.contains("with [\"k_p=inf\"] vs"), "{d}");
    }

    /// Issue 23: `--resume` refused `./sc/x.toml` for a journal of `sc/x.toml`, and a comment
    /// edited in the file. The spelling (path, `--set` text, prose) is not the map; a value is.
    #[test]
    fn the_fingerprint_is_what_the_map_means_not_how_it_was_spelled() {
        let a = identity();
        let mut b = identity();
        b.scenario.spec = "/abs/path/mine.toml".into();
        b.scenario.overrides = vec!["soil.plastic_stiffness_n_per_m=inf".into()];
        b.scenario.description = "another description".into();
        assert_eq!(a.fingerprint(), b.fingerprint());
        assert!(a.differences(&b).is_empty(), "{:?}", a.differences(&b));
        b.scenario
            .values
            .insert("machine.frame_mass_kg".into(), serde_json::json!(400.0));
        assert_ne!(a.fingerprint(), b.fingerprint());
        let d = a.differences(&b).join("; ");
        assert!(
            d.contains("scenario values (machine.frame_mass_kg 385.0 vs 400.0;"),
            "{d}"
        );
    }

    /// The identity is the plan serialised and read back with serde: equal after the round
    /// trip (a key axis, the default infinite `h_max_s`, an infinite option among it), with
    /// the same fingerprint; a header naming an axis quantity this version lacks is refused.
    #[test]
    fn the_identity_round_trips_through_json_typed() {
        let mut a = identity();
        a.axes.push(AxisInfo {
            name: "m_f".into(),
            unit: String::new(),
            label: "m_f".into(),
            param: AxisParam::Key {
                key: "m_f".into(),
                unit: String::new(),
            },
            values: vec![300.0, 385.0],
        });
        a.classify.lyapunov_zero_per_s = f64::INFINITY;
        assert!(a.tolerances.h_max_s.is_infinite());
        let json = serde_json::to_string(&a).unwrap();
        assert!(json.contains(r#""h_max_s":"inf""#), "{json}");
        let back: MapIdentity = serde_json::from_str(&json).unwrap();
        assert_eq!(back, a);
        assert_eq!(back.fingerprint(), a.fingerprint());
        let odd = json.replace(r#""param":"freq_hz""#, r#""param":"k_q""#);
        assert_ne!(odd, json);
        let e = serde_json::from_str::<MapIdentity>(&odd).unwrap_err();
        assert!(e.to_string().contains("unknown variant `k_q`"), "{e}");
        let old = json.replace(r#""param":"freq_hz""#, r#""varies":"freq_hz""#);
        assert!(serde_json::from_str::<MapIdentity>(&old).is_err());
    }

    /// The values of a scenario are its parsed values by key, without its prose.
    #[test]
    fn scenario_values_are_the_parsed_values_by_key() {
        let s = Scenario::bundled("cone-example").unwrap();
        let v = scenario_values(&s);
        assert_eq!(
            v["machine.frame_mass_kg"],
            serde_json::json!(s.params.machine.frame_mass_kg)
        );
        assert!(v.contains_key("soil.cone.shear_modulus_pa"), "{v:?}");
        assert!(v
            .keys()
            .all(|k| !k.contains("description") && !k.contains("source")));
        let edited = Scenario::bundled_with_overrides("cone-example", &["m_f=400".into()]).unwrap();
        assert_eq!(
            scenario_values(&edited)["machine.frame_mass_kg"],
            serde_json::json!(400.0)
        );
    }

    /// A rocking scenario's values hold its whole geometry, assumed or given, by the same keys,
    /// and nothing of which values the file gave; a vertical one's hold none of it.
    #[test]
    fn a_rocking_scenario_records_its_geometry_assumed_or_given() {
        let mut assumed = Scenario::bundled("frame3").unwrap();
        assumed.model = ModelKind::Rocking;
        let v = scenario_values(&assumed);
        let g = RockingGeometry::default();
        assert_eq!(
            v["rocking.exciter_ahead_m"],
            serde_json::json!(g.exciter_ahead_m)
        );
        assert_eq!(v["rocking.sense"], serde_json::json!("normal"));
        let given = assumed
            .with([("rocking.exciter_ahead_m", g.exciter_ahead_m)])
            .unwrap();
        assert!(given.rocking.sources.contains(&ValueSource::Scenario));
        assert_eq!(scenario_values(&given), v);
        let moved = assumed.with([("rocking.exciter_ahead_m", 0.05)]).unwrap();
        assert_eq!(
            scenario_values(&moved)["rocking.exciter_ahead_m"],
            serde_json::json!(0.05)
        );
        let vertical = scenario_values(&Scenario::bundled("frame3").unwrap());
        assert!(
            vertical.keys().all(|k| !k.starts_with("rocking")),
            "{vertical:?}"
        );
    }

    /// A journal of another version's defaults (the orbit search once started after 40
    /// periods, now 30) is named as such, not as a flag the user never gave.
    #[test]
    fn classification_options_are_named_by_their_flag_or_as_another_versions() {
        let a = identity();
        let mut b = identity();
        b.classify.max_periods = 500;
        assert_eq!(
            a.differences(&b),
            ["classification options (--max-periods 300 vs 500)"]
        );
        let mut old = identity();
        old.classify.search_after_periods = 40;
        b.classify = identity().classify;
        assert_eq!(
            old.differences(&b),
            [
                "classification options (search_after_periods 40 vs 30; no flag sets \
              search_after_periods: another version of compactor, with other defaults, made \
              that map)"
            ]
        );
    }
}
