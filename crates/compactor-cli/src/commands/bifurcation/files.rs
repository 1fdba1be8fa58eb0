//! The diagram's CSV files, each row carrying the scenario and its overrides (`scenario`,
//! `overrides` columns), so a file read on its own, or several diagrams' files put together,
//! still say what they were computed for.

use compactor_core::continuation::Branch;
use compactor_core::map::{BifurcationPoint, Sweep};

use crate::mapping::files::csv_float;

/// What a diagram was computed for: the scenario's name and the overrides as given
/// (`key=value`, space-separated; empty for none).
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Provenance {
    /// The scenario's name, e.g. `frame1`.
    pub(crate) scenario: String,
    /// Every override, e.g. `c_e=5e4 m_a=1000`.
    pub(crate) overrides: String,
}

impl Provenance {
    /// The scenario and the overrides as the command line gave them.
    pub(crate) fn new(scenario: &str, overrides: &[String]) -> Self {
        Self {
            scenario: scenario.to_string(),
            overrides: overrides.join(" "),
        }
    }

    /// The title's prefix: `frame1, c_e=5e4, m_a=1000`, or `frame1, m_a = 350 kg` when the
    /// load is not among the overrides (a diagram always says its load).
    pub(crate) fn title(&self, added_mass_kg: f64) -> String {
        let mut parts = vec![self.scenario.clone()];
        let sets_load = self.overrides.split_whitespace().any(|o| {
            o.split_once('=').is_some_and(|(k, _)| {
                compactor_core::scenario::resolve_key(k.trim()) == "load.added_mass_kg"
            })
        });
        parts.extend(self.overrides.split_whitespace().map(String::from));
        if !sets_load {
            parts.push(format!("m_a = {} kg", crate::numfmt::num(added_mass_kg)));
        }
        parts.join(", ")
    }

    fn header<'a>(&self, names: &[&'a str]) -> Vec<&'a str> {
        let mut h = names.to_vec();
        h.extend(["scenario", "overrides"]);
        h
    }

    fn row(&self, mut values: Vec<String>) -> Vec<String> {
        values.push(self.scenario.clone());
        values.push(self.overrides.clone());
        values
    }
}

/// The bytes of `bifurcation.csv`.
pub(crate) fn bifurcation_csv(
    points: &[BifurcationPoint],
    tag: &Provenance,
) -> anyhow::Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(tag.header(&[
        "freq_hz",
        "sweep",
        "sample",
        "peak_force_n",
        "v1_m_s",
        "error",
    ]))?;
    for p in points {
        let sweep = if p.sweep == Sweep::Up { "up" } else { "down" };
        let n = p.peak_force_n.len().max(p.v1_section_m_s.len());
        let f = csv_float(p.freq_hz);
        if n == 0 {
            let e = p.error.clone().unwrap_or_default();
            w.write_record(
                tag.row(
                    [f.as_str(), sweep, "", "", "", e.as_str()]
                        .map(String::from)
                        .to_vec(),
                ),
            )?;
        }
        for i in 0..n {
            let get = |v: &[f64]| v.get(i).map(|x| csv_float(*x)).unwrap_or_default();
            let e = if i == 0 {
                p.error.clone().unwrap_or_default()
            } else {
                String::new()
            };
            w.write_record(tag.row(vec![
                f.clone(),
                sweep.to_string(),
                i.to_string(),
                get(&p.peak_force_n),
                get(&p.v1_section_m_s),
                e,
            ]))?;
        }
    }
    w.into_inner().map_err(|e| anyhow::anyhow!("{e}"))
}

/// The bytes of `branches.csv`: one row per branch point and orbit sample.
pub(crate) fn branches_csv(
    branches: &[(Sweep, Branch)],
    tag: &Provenance,
) -> anyhow::Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(tag.header(&[
        "branch",
        "direction",
        "period",
        "freq_hz",
        "sample",
        "peak_force_n",
        "stable",
        "multiplier_modulus",
        "multiplier_arg_deg",
        "min_force_n",
        "touchdowns",
        "newton_iterations",
    ]))?;
    for (i, (dir, b)) in branches.iter().enumerate() {
        let d = if *dir == Sweep::Up { "up" } else { "down" };
        for p in &b.points {
            for (k, f) in p.peak_force_n.iter().enumerate() {
                w.write_record(tag.row(vec![
                    i.to_string(),
                    d.to_string(),
                    b.period.to_string(),
                    csv_float(p.freq_hz),
                    k.to_string(),
                    csv_float(*f),
                    p.stable.to_string(),
                    csv_float(p.leading.modulus()),
                    csv_float(p.leading.arg_rad().to_degrees()),
                    csv_float(p.min_force_n),
                    p.touchdowns.to_string(),
                    p.newton_iterations.to_string(),
                ]))?;
            }
        }
    }
    w.into_inner().map_err(|e| anyhow::anyhow!("{e}"))
}

/// The bytes of `special_points.csv`.
pub(crate) fn special_points_csv(
    branches: &[(Sweep, Branch)],
    tag: &Provenance,
) -> anyhow::Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(tag.header(&[
        "branch",
        "direction",
        "kind",
        "freq_hz",
        "bracket_lo_hz",
        "bracket_hi_hz",
        "period",
        "multiplier_modulus",
        "multiplier_arg_deg",
        "stable_before",
        "stable_after",
    ]))?;
    for (i, (dir, b)) in branches.iter().enumerate() {
        let d = if *dir == Sweep::Up { "up" } else { "down" };
        for sp in &b.special {
            w.write_record(tag.row(vec![
                i.to_string(),
                d.to_string(),
                sp.kind.to_string(),
                csv_float(sp.freq_hz),
                csv_float(sp.bracket_hz[0]),
                csv_float(sp.bracket_hz[1]),
                sp.period.to_string(),
                csv_float(sp.multiplier.modulus()),
                csv_float(sp.multiplier.arg_rad().to_degrees()),
                sp.stable_before.to_string(),
                sp.stable_after.to_string(),
            ]))?;
        }
    }
    w.into_inner().map_err(|e| anyhow::anyhow!("{e}"))
}
