//! What a map is before it runs: its cells ([`MapSetup`]: identity and the core's spec), built
//! from the flags or rebuilt from a journal's identity, and the checks that refuse a map before
//! any cell is computed.

use anyhow::{bail, Context as _};
use compactor_core::map::{AxisParam, MapSpec, ScenarioBuilder};
use compactor_core::modes::ClassifyOptions;
use compactor_core::ode::Tolerances;
use compactor_core::scenario::rocking::ModelKind;
use compactor_core::scenario::{bundled_with_table, resolve_key};
use compactor_core::{ModelParams, Scenario, ScenarioError};

use super::hints::axis_flag;
use crate::journal::{scenario_values, AxisInfo, MapIdentity, ScenarioInfo, SweepMode};
use crate::limits::MAX_MAP_CELLS;
use crate::scenario_arg::{load_scenario_any_model, Overrides, PointArgs};

/// A map's cells: its identity and its spec.
pub(crate) struct MapSetup {
    /// What the map is (the journal header).
    pub(crate) identity: MapIdentity,
    /// What the core runs: the scenario (`--set` applied) and what each axis varies, a key
    /// axis (`--axis`) set in the scenario per cell by the core.
    pub(crate) spec: MapSpec<ScenarioBuilder>,
}

/// What varies along the map's axes and how each cell is classified: the part of a map that
/// the flags give (`compactor map`) or a journal's identity (`compactor merge --boundaries`).
pub(crate) struct Grid {
    pub(crate) axes: Vec<AxisInfo>,
    pub(crate) sweep: SweepMode,
    pub(crate) tol: Tolerances,
    pub(crate) opts: ClassifyOptions,
}

/// An axis of the map.
pub(crate) fn axis(
    name: &str,
    unit: &str,
    label: &str,
    param: AxisParam,
    values: Vec<f64>,
) -> AxisInfo {
    AxisInfo {
        name: name.into(),
        unit: unit.into(),
        label: label.into(),
        param,
        values,
    }
}

/// Reads the scenario of a map's identity again: its `--scenario` and `--set`, on the model
/// the map ran (its values record it).
fn read_identity_scenario(sc: &ScenarioInfo) -> anyhow::Result<Scenario> {
    let overrides = Overrides {
        set: sc.overrides.clone(),
        model: Some(sc.model().to_string()),
    };
    load_scenario_any_model(&sc.spec, &overrides, &PointArgs::NONE)
}

/// Refuses a grid given on the command line that no run can compute: too many cells for the
/// run (or its `shard`), a standard axis's value that gives no valid model (`load_given`: the
/// mass axis came from `--load`, for the message).
pub(crate) fn check_grid(
    base: &ModelParams,
    grid: &Grid,
    shard: Option<(usize, usize)>,
    load_given: bool,
) -> anyhow::Result<()> {
    check_cell_count(&grid.axes, grid.sweep, shard)?;
    check_standard_values(base, &grid.axes, load_given)
}

impl MapSetup {
    /// The map a journal's header describes, rebuilt to compute more of it (`compactor merge
    /// --boundaries` refines the boundaries of merged shards with the very spec `compactor
    /// map` used): the scenario is read again as the shards' `--scenario` named it (a path
    /// relative to where `compactor map` ran), and the rebuilt identity must mean the map of
    /// `id` (the tool version aside), so a scenario whose values changed since (a comment is no
    /// change), or a header this version cannot rebuild, is refused with what differs.
    pub(crate) fn from_identity(id: &MapIdentity) -> anyhow::Result<Self> {
        let sc = &id.scenario;
        let scenario = read_identity_scenario(sc).with_context(|| {
            format!(
                "the map's scenario `{}` (the shards' --scenario, read again to refine the \
                 boundaries; a path is relative to where `compactor map` ran)",
                sc.spec
            )
        })?;
        let values = scenario_values(&scenario);
        if values != sc.values {
            let mut now = id.clone();
            now.scenario.values = values;
            bail!(
                "the map's scenario is not the shards' any more ({}): the boundaries would not \
                 be those of the shards' cells; restore the file, or compute the map again",
                id.differences(&now).join("; ")
            );
        }
        // The settings as the journal holds them, typed: checked as a flag's value would be.
        id.tolerances
            .validate()
            .map_err(|e| anyhow::anyhow!("the map's tolerances: {e}"))?;
        id.classify
            .validate()
            .map_err(|e| anyhow::anyhow!("the map's classification options: {e}"))?;
        let grid = Grid {
            axes: id.axes.clone(),
            sweep: id.sweep,
            tol: id.tolerances,
            opts: id.classify,
        };
        let mut setup = Self::new(&sc.spec, &sc.overrides, scenario, grid);
        setup.identity.tool_version.clone_from(&id.tool_version);
        if setup.identity.fingerprint() != id.fingerprint() {
            let what = id.differences(&setup.identity);
            bail!(
                "this compactor cannot rebuild the map of the shards ({}): compute the boundaries \
                 with the version that computed the cells",
                if what.is_empty() {
                    "fingerprints differ".to_string()
                } else {
                    what.join("; ")
                }
            );
        }
        Ok(setup)
    }

    /// The identity and spec of `grid` on `scenario` (`--scenario spec`, `--set` overrides
    /// `set` applied); `grid` is checked already ([`check_grid`]).
    pub(crate) fn new(spec_arg: &str, set: &[String], scenario: Scenario, grid: Grid) -> Self {
        let values = scenario_values(&scenario);
        let Grid {
            axes,
            sweep,
            tol,
            opts,
        } = grid;
        let identity = MapIdentity {
            tool_version: env!("CARGO_PKG_VERSION").into(),
            scenario: ScenarioInfo {
                name: scenario.name.clone(),
                spec: spec_arg.to_string(),
                description: scenario.description.clone(),
                source: scenario.source.clone(),
                overrides: set.to_vec(),
                values,
            },
            axes: axes.clone(),
            sweep,
            tolerances: tol,
            classify: opts,
        };
        let spec = MapSpec {
            axes: axes
                .iter()
                .map(|a| compactor_core::map::Axis {
                    name: a.name.clone(),
                    unit: a.unit.clone(),
                    values: a.values.clone(),
                })
                .collect(),
            builder: ScenarioBuilder {
                params: axes.iter().map(|a| a.param.clone()).collect(),
                scenario,
            },
            tol,
            opts,
        };
        Self { identity, spec }
    }
}

/// Refuses a map whose run (or shard) would hold more than [`MAX_MAP_CELLS`] cells, before
/// any cell, journal entry or index list is allocated; the message points to `--shard`.
fn check_cell_count(
    axes: &[AxisInfo],
    sweep: SweepMode,
    shard: Option<(usize, usize)>,
) -> anyhow::Result<()> {
    // In f64: a product of several 100 000-value axes overflows usize.
    let per_dir: f64 = axes.iter().map(|a| a.values.len() as f64).product();
    let dirs = sweep.directions().len() as f64;
    let total = per_dir * dirs;
    let (shard, n) = match shard {
        Some((_, n)) => {
            // With --sweep, shards are whole frequency lines.
            let nf = axes[0].values.len() as f64;
            let lines = if sweep == SweepMode::None {
                per_dir
            } else {
                per_dir / nf
            };
            let per_line = if sweep == SweepMode::None { 1.0 } else { nf };
            ((lines / n as f64).ceil() * per_line * dirs, n)
        }
        None => (total, 1),
    };
    // Beyond this even the cell indices of a shard's header overflow; no split helps.
    const MAX_TOTAL: f64 = 1e15;
    if shard <= MAX_MAP_CELLS as f64 && total <= MAX_TOTAL {
        return Ok(());
    }
    let sizes = axes
        .iter()
        .map(|a| a.values.len().to_string())
        .collect::<Vec<_>>()
        .join(" x ");
    let sweeps = if dirs > 1.0 { " x 2 sweeps" } else { "" };
    if total > MAX_TOTAL {
        bail!(
            "the map has {total:.0} cells ({sizes}{sweeps}), more than the {MAX_TOTAL:e} any \
             set of shards can compute; choose coarser axes"
        );
    }
    let need = (total / MAX_MAP_CELLS as f64).ceil();
    let what = if n > 1 {
        format!("its shard 1 of {n} has {shard:.0} cells")
    } else {
        format!("{total:.0} cells")
    };
    bail!(
        "the map has {total:.0} cells ({sizes}{sweeps}): {what}, more than the {MAX_MAP_CELLS} \
         one run may hold in memory; split it with --shard K/N for N >= {need:.0} (each shard \
         holds only its own cells; `compactor merge` joins at most {MAX_MAP_CELLS} cells into \
         one map.csv), or choose coarser axes"
    )
}

/// Refuses a value of a standard axis that gives no valid model (a negative frequency, say),
/// naming its flag, before any cell runs: each value applied alone to the scenario.
fn check_standard_values(
    base: &ModelParams,
    axes: &[AxisInfo],
    load_given: bool,
) -> anyhow::Result<()> {
    for axis in axes.iter().filter(|a| a.param.key().is_none()) {
        let p = &axis.param;
        let flag = axis_flag(p, load_given);
        for &v in &axis.values {
            let mut model = *base;
            p.apply(base, &mut model, v);
            if let Err(e) = model.validate() {
                crate::usage_bail!("{flag} {v}: {e}");
            }
        }
    }
    Ok(())
}

/// Refuses an `--axis` key that the scenario does not have, or that another flag covers.
pub(crate) fn check_extra_axis(
    key: &str,
    values: &[f64],
    scenario: &Scenario,
) -> anyhow::Result<()> {
    // The key as the override will resolve it: `load.m_a` is `load.added_mass_kg` as much as
    // `m_a` is (a map with `--axis load.m_a=0,1000` once said so in its columns while `--load`'s
    // default set every cell's mass).
    let full = resolve_key(key);
    let covered = [
        ("exciter.freq_hz", "--freq"),
        ("load.added_mass_kg", "--load"),
        ("soil.stiffness_n_per_m", "--soil-stiffness"),
    ];
    if let Some((_, flag)) = covered.iter().find(|(k, _)| *k == full) {
        bail!("--axis {key}: use {flag} for this axis");
    }
    if full.starts_with("rocking.") && scenario.model != ModelKind::Rocking {
        bail!(
            "--axis {key}: the rocking geometry is read by the rocking model only, and scenario \
             `{}` runs the vertical model (add --model rocking)",
            scenario.origin()
        );
    }
    let with = |v: f64| scenario.with([(key, v)]);
    let (first, last) = (values[0], values[values.len() - 1]);
    if let (Ok(a), Ok(b)) = (with(first), with(last)) {
        if first != last && a.params == b.params && a.rocking.geometry == b.rocking.geometry {
            bail!(
                "--axis {key}: {first} and {last} give the same model, so `{key}` is not a \
                 scenario value the model reads (check the spelling; `compactor scenarios \
                 --verbose --scenario {}` lists the values)",
                a.name
            );
        }
    }
    match with(first) {
        Err(
            e @ (ScenarioError::Override { .. }
            | ScenarioError::Parse { .. }
            | ScenarioError::Soil { .. }),
        ) => {
            // A key under a table the scenario lacks (`soil.cone.*` in a scenario whose soil
            // is given by k_e and c_e) cannot be fixed by spelling: say which table is missing
            // and which scenarios have it, not "give a dotted key" (the key given was one).
            if let Some(table) = scenario.missing_table(key) {
                let have = bundled_with_table(&table);
                let elsewhere = match have.first() {
                    Some(s) => format!(
                        "; the keys of [{table}] need a scenario with that table, such as \
                         --scenario {s}"
                    ),
                    None => String::new(),
                };
                let direct = if table == "soil.cone" {
                    " (its soil is given by k_e and c_e: vary those with --soil-stiffness or \
                     --axis c_e=...)"
                } else {
                    ""
                };
                bail!(
                    "--axis {key}: scenario `{}` has no [{table}] table{direct}, so `{key}` is \
                     not one of its values{elsewhere}",
                    scenario.origin()
                );
            }
            Err(anyhow::Error::new(e).context(format!(
                "--axis {key}: not a scenario value that can vary (give a dotted scenario key \
                 such as `machine.buffer_stiffness_n_per_m` or a paper symbol such as `m_f`, \
                 `k_p`, `e`; `compactor scenarios --verbose` lists the values)"
            )))
        }
        _ => Ok(()),
    }
}
