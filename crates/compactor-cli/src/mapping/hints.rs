//! Unit-slip hints of a map's axes: the values of an axis that look like a slip of units (grams
//! for kilograms, say) on the keys the axis sets, one warning per axis. `map` warns of its axes,
//! `bifurcation` of its frequencies and `optimize` of its lattice, in the same words.

use compactor_core::map::{AxisParam, MapSpec, ScenarioBuilder};
use compactor_core::params::HOLD_DOWN_BOUND;
use compactor_core::ModelParams;

use crate::numfmt::num;

/// The first of `values` for which `hint_at` finds a suspect value, what it found, and
/// ` (and N more values of the axis)` for the others it finds (nothing for none).
fn first_suspect<T>(
    values: &[f64],
    mut hint_at: impl FnMut(f64) -> Option<T>,
) -> Option<(f64, T, String)> {
    let mut first = None;
    let mut count = 0usize;
    for &v in values {
        if let Some(found) = hint_at(v) {
            count += 1;
            first.get_or_insert((v, found));
        }
    }
    let (v, found) = first?;
    let more = match count - 1 {
        0 => String::new(),
        1 => " (and 1 more value of the axis)".to_string(),
        n => format!(" (and {n} more values of the axis)"),
    };
    Some((v, found, more))
}

/// The warnings for the values of the `--axis` scenario keys that make a value look like a
/// unit slip ([`Scenario::suspect_units`]) where the scenario alone does not: one per axis, at
/// its first such value, with the count of the others.
pub(crate) fn extra_axis_hints(spec: &MapSpec<ScenarioBuilder>) -> Vec<String> {
    let b = &spec.builder;
    let mut hints = Vec::new();
    for (i, (p, axis)) in b.params.iter().zip(&spec.axes).enumerate() {
        let Some(key) = p.key() else { continue };
        // Every value was set when the map was set up; one that fails here fails its cells.
        if let Some((v, h, more)) = first_suspect(&axis.values, |v| b.suspect_unit(i, v)) {
            hints.push(format!(
                "--axis {key}={}: {h}{more}; the map is computed with the values as given",
                num(v)
            ));
        }
    }
    hints
}

/// The flag that gave a standard axis (`load_given`: `--load` was, rather than the scenario's
/// `--m-a`).
pub(crate) fn axis_flag(p: &AxisParam, load_given: bool) -> &'static str {
    match p {
        AxisParam::FreqHz => "--freq",
        AxisParam::AddedMassKg if load_given => "--load",
        AxisParam::AddedMassKg => "--m-a",
        AxisParam::HoldDownForceN => "--load-force",
        _ => "--soil-stiffness",
    }
}

/// The warning for the values of one standard axis that look like a unit slip
/// ([`ModelParams::suspect_units`]) on the keys the axis sets: at its first such value, with
/// the count of the others; `goes_on` ends it (what the command does with them). Also used by
/// `bifurcation` (its frequencies) and `optimize` (its lattice).
pub(crate) fn axis_unit_hint(
    base: &ModelParams,
    p: &AxisParam,
    values: &[f64],
    flag: &str,
    goes_on: &str,
) -> Option<String> {
    let (v, h, more) = first_suspect(values, |v| p.suspect_unit(base, v))?;
    let what = if matches!(p, AxisParam::HoldDownForceN) {
        // The user gave a force: the mass's advice (grams, or newtons given as kilograms)
        // does not fit; the bound does.
        format!(
            "a hold-down force of {} N is m_a = {} kg: expected {HOLD_DOWN_BOUND}",
            num(v),
            num(h.value.round())
        )
    } else {
        h.to_string()
    };
    Some(format!("{flag} {}: {what}{more}; {goes_on}", num(v)))
}
