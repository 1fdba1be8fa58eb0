//! The figure columns of `map.csv`: every field of a [`SteadyState`], named as the field
//! (units in the name), in one list with the code that writes each; then the cell's compaction
//! values, each with its flag (`docs/ccc.md`).

use compactor_core::ccc::{CccValues, Quantity, Value};
use compactor_core::modes::{EdgeFigures, SteadyState};

use super::csv_float;

/// One figure as `map.csv` writes it.
enum Field<'a> {
    /// A number, empty for NaN (no value).
    Float(f64),
    /// A number that may be absent.
    OptFloat(Option<f64>),
    /// A count that may be absent.
    Count(Option<u64>),
    /// A name or a message (empty: none).
    Text(&'a str),
}

/// The figures of `c`, named, in column order: a new figure is one line here.
fn named(c: &SteadyState) -> [(&'static str, Field<'_>); COLUMNS] {
    use Field::{Count, Float, OptFloat, Text};
    [
        ("mode", Text(c.mode.name())),
        ("period", Count(c.period.map(u64::from))),
        ("touchdowns", Count(c.touchdowns.map(u64::from))),
        ("peak_force_n", Float(c.peak_force_n)),
        ("mean_peak_force_n", Float(c.mean_peak_force_n)),
        ("min_force_n", Float(c.min_force_n)),
        ("contact_fraction", Float(c.contact_fraction)),
        ("plate_p2p_m", Float(c.plate_p2p_m)),
        ("frame_p2p_m", Float(c.frame_p2p_m)),
        ("settlement_rate_m_s", Float(c.settlement_rate_m_s)),
        ("soil_power_w", Float(c.soil_power_w)),
        (
            "soil_energy_per_period_j",
            Float(c.soil_energy_per_period_j),
        ),
        ("exciter_power_w", Float(c.exciter_power_w)),
        ("lyapunov_per_s", OptFloat(c.lyapunov_per_s)),
        ("lyapunov_error_per_s", OptFloat(c.lyapunov_error_per_s)),
        ("multiplier_modulus", OptFloat(c.multiplier_modulus)),
        ("multiplier_arg_deg", OptFloat(c.multiplier_arg_deg)),
        (
            "chaotic_transient_periods",
            Count(c.chaotic_transient_periods.map(u64::from)),
        ),
        (
            "newton_iterations",
            Count(Some(u64::from(c.newton_iterations))),
        ),
        ("periods_run", Count(Some(c.periods_run))),
        ("steps", Count(Some(c.steps))),
        ("events", Count(Some(c.events))),
        ("stop", Text(c.stop.name())),
        ("note", Text(c.note.as_deref().unwrap_or(""))),
        ("error", Text(c.error.as_deref().unwrap_or(""))),
    ]
}

/// Number of figure columns.
const COLUMNS: usize = 25;

/// The names of the figure columns, as [`named`] gives them.
pub(super) const NAMES: [&str; COLUMNS] = [
    "mode",
    "period",
    "touchdowns",
    "peak_force_n",
    "mean_peak_force_n",
    "min_force_n",
    "contact_fraction",
    "plate_p2p_m",
    "frame_p2p_m",
    "settlement_rate_m_s",
    "soil_power_w",
    "soil_energy_per_period_j",
    "exciter_power_w",
    "lyapunov_per_s",
    "lyapunov_error_per_s",
    "multiplier_modulus",
    "multiplier_arg_deg",
    "chaotic_transient_periods",
    "newton_iterations",
    "periods_run",
    "steps",
    "events",
    "stop",
    "note",
    "error",
];

/// The figures of `c` as `map.csv`'s fields.
pub(super) fn fields(c: &SteadyState) -> impl Iterator<Item = String> + '_ {
    named(c).into_iter().map(|(_, f)| match f {
        Field::Float(v) => csv_float(v),
        Field::OptFloat(v) => v.map(csv_float).unwrap_or_default(),
        Field::Count(v) => v.map(|n| n.to_string()).unwrap_or_default(),
        Field::Text(s) => s.to_string(),
    })
}

/// The compaction-value columns: each value and its flag, the flag empty when the value is
/// meaningful, else the reason's name as `ccc.csv` writes it ([`compactor_core::ccc::Invalid::name`]).
pub(super) const COMPACTION_NAMES: [&str; 8] = crate::ccc_text::COMPACTION_COLUMNS;

/// The per-edge columns of a map on the rocking model ([`EdgeFigures`], `docs/model.md`), after
/// the compaction values; a vertical map has none.
pub(super) const EDGE_NAMES: [&str; 9] = [
    "front_touchdowns",
    "rear_touchdowns",
    "front_peak_force_n",
    "rear_peak_force_n",
    "plate_pitch_p2p_rad",
    "frame_pitch_p2p_rad",
    "both_contact_fraction",
    "double_impact",
    "dip_ratio",
];

/// The per-edge columns of a cell; all empty for a cell without them (a failed one).
pub(super) fn edge_fields(e: Option<&EdgeFigures>) -> Vec<String> {
    match e {
        Some(e) => vec![
            e.front_touchdowns.to_string(),
            e.rear_touchdowns.to_string(),
            csv_float(e.front_peak_force_n),
            csv_float(e.rear_peak_force_n),
            csv_float(e.plate_pitch_p2p_rad),
            csv_float(e.frame_pitch_p2p_rad),
            csv_float(e.both_contact_fraction),
            e.double_impact.to_string(),
            e.dip_ratio.map_or(String::new(), csv_float),
        ],
        None => vec![String::new(); EDGE_NAMES.len()],
    }
}

/// The flag of a value: empty when it is meaningful, else why not.
pub(crate) fn flag(v: &Value) -> &'static str {
    v.invalid.map_or("", |i| i.name())
}

/// The compaction columns of a cell; all empty for a cell without values (a failed one).
pub(super) fn compaction_fields(v: Option<&CccValues>) -> impl Iterator<Item = String> + '_ {
    Quantity::ALL.into_iter().flat_map(move |q| match v {
        Some(v) => {
            let x = v.get(q);
            [csv_float(x.value), flag(x).to_string()]
        }
        None => [String::new(), String::new()],
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use compactor_core::map::{CellError, CellOutcome};

    #[test]
    fn the_columns_are_the_classifications_fields_by_name_and_in_order() {
        let failure = CellError::KeyWithoutScenario { key: "x".into() };
        let c = CellOutcome::Failed(failure.into()).into_row();
        let named: Vec<&str> = named(&c).iter().map(|(n, _)| *n).collect();
        assert_eq!(named, NAMES);
        // The serde names of the type, in declaration order (serde_json's map sorts them).
        let json = serde_json::to_string(&c).unwrap();
        let mut at: Vec<usize> = NAMES
            .iter()
            .map(|n| {
                json.find(&format!("\"{n}\":"))
                    .unwrap_or_else(|| panic!("{n} in {json}"))
            })
            .collect();
        assert!(at.windows(2).all(|w| w[0] < w[1]), "{json}");
        at.dedup();
        assert_eq!(at.len(), COLUMNS);
        assert_eq!(json.matches("\":").count(), COLUMNS, "{json}");
    }

    /// The value columns are the core's quantities in order, each followed by its flag, and a
    /// cell without values has them all empty.
    #[test]
    fn the_compaction_columns_are_each_value_and_its_flag() {
        for (i, q) in Quantity::ALL.into_iter().enumerate() {
            let name = COMPACTION_NAMES[2 * i];
            assert!(name.starts_with(&q.to_string()), "{name} for {q:?}");
            assert_eq!(COMPACTION_NAMES[2 * i + 1], format!("{q}_flag"));
        }
        assert!(compaction_fields(None).all(|f| f.is_empty()));
        assert_eq!(compaction_fields(None).count(), COMPACTION_NAMES.len());
    }
}
