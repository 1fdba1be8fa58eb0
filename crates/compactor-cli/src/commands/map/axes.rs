//! The axes of `compactor map` from its flags, and the map's cells on them.

use anyhow::bail;
use compactor_core::map::AxisParam;
use compactor_core::scenario::rocking::ModelKind;

use super::{MapArgs, AXIS_VALUES, FORCE_STEP_N, FREQ_STEP_HZ, LOAD_STEP_KG};
use crate::mapping::plan::{axis, check_extra_axis, check_grid, Grid, MapSetup};
use crate::range::Resolution;
use crate::scenario_arg::PointArgs;

/// Reads the scenario and builds the map's cells from the flags; `shard` is the shard the run
/// computes (its cell limit).
pub(super) fn setup(args: &MapArgs, shard: Option<(usize, usize)>) -> anyhow::Result<MapSetup> {
    let scenario = args.scenario.resolve_any_model(&PointArgs::NONE)?;
    if scenario.model == ModelKind::Rocking && args.boundaries {
        bail!(
            "--boundaries: the boundaries are refined on the vertical model only so far (its \
             continuation); map the rocking model without --boundaries, or use --model vertical"
        );
    }
    let base = &scenario.params;

    let mut axes = vec![axis(
        "freq_hz",
        "Hz",
        "f [Hz]",
        AxisParam::FreqHz,
        args.freq.values("--freq", Resolution::Step(FREQ_STEP_HZ))?,
    )];
    if let Some(r) = &args.load_force {
        let v = r.values("--load-force", Resolution::Step(FORCE_STEP_N))?;
        let p = AxisParam::HoldDownForceN;
        axes.push(axis("hold_down_n", "N", "m_a g [N]", p, v));
    } else {
        let v = match &args.load {
            Some(r) => r.values("--load", Resolution::Step(LOAD_STEP_KG))?,
            None => vec![base.load.added_mass_kg],
        };
        axes.push(axis("m_a_kg", "kg", "m_a [kg]", AxisParam::AddedMassKg, v));
    }
    if let Some(r) = &args.soil_stiffness {
        let v = r.values("--soil-stiffness", Resolution::Count(AXIS_VALUES))?;
        let p = if args.soil_stiffness_only {
            AxisParam::SoilStiffnessOnly
        } else {
            AxisParam::SoilStiffness
        };
        axes.push(axis("k_e_n_per_m", "N/m", "k_e [N/m]", p, v));
    }
    for kr in &args.axis {
        let values = kr.range.values(
            &format!("--axis {}", kr.key),
            Resolution::Count(AXIS_VALUES),
        )?;
        check_extra_axis(&kr.key, &values, &scenario)?;
        if axes.iter().any(|a| a.name == kr.key) {
            bail!("--axis {}: this axis is given twice", kr.key);
        }
        let p = AxisParam::Key {
            key: kr.key.clone(),
            unit: String::new(),
        };
        axes.push(axis(&kr.key, "", &kr.key, p, values));
    }

    let grid = Grid {
        axes,
        sweep: args.sweep,
        tol: args.accuracy.tol.tolerances(),
        opts: args.accuracy.classify.options()?,
    };
    check_grid(base, &grid, shard, args.load.is_some())?;
    let set = &args.scenario.overrides.set;
    Ok(MapSetup::new(args.scenario.spec(), set, scenario, grid))
}
