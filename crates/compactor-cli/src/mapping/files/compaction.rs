//! The compaction-value pictures of a map: one value map per value (CMV, RMV, `k_B`, Omega),
//! slice and direction, each cell coloured by its value where the value is meaningful and drawn
//! grey where it is not (the legend says so), so a reader never takes a value outside its mode
//! for one to trust (`docs/ccc.md`).

use compactor_core::ccc::Quantity;
use compactor_core::series::finite_range;

use crate::journal::{CellSet, MapCell};
use crate::plot::{Rgb, ValueMap};

/// The colour of a cell whose value is not meaningful (or that has none).
pub(crate) const NOT_MEANINGFUL_COLOR: Rgb = Rgb::hex(0xBDBDBD);

/// One value's picture: its file stem, the title's words, the colour bar's label and the scale
/// from SI to the bar's unit.
pub(super) struct Picture {
    pub(super) quantity: Quantity,
    pub(super) stem: &'static str,
    pub(super) what: &'static str,
    pub(super) label: &'static str,
    pub(super) scale: f64,
}

/// The four pictures, in the order of the columns.
pub(super) const PICTURES: [Picture; 4] = [
    Picture {
        quantity: Quantity::Cmv,
        stem: "cmv",
        what: "compaction meter value CMV",
        label: "CMV [-]",
        scale: 1.0,
    },
    Picture {
        quantity: Quantity::Rmv,
        stem: "rmv",
        what: "resonance meter value RMV",
        label: "RMV [-]",
        scale: 1.0,
    },
    Picture {
        quantity: Quantity::KB,
        stem: "k_b",
        what: "soil stiffness k_B",
        label: "k_B [MN/m]",
        scale: 1e-6,
    },
    Picture {
        quantity: Quantity::Omega,
        stem: "omega",
        what: "energy per period Omega",
        label: "Omega [J]",
        scale: 1.0,
    },
];

/// The meaningful value of `q` in `c`, in the picture's unit; `None` when the cell has no
/// values or the value is not meaningful.
fn meaningful(c: &MapCell, pic: &Picture) -> Option<f64> {
    let v = c.compaction.as_ref()?.get(pic.quantity);
    (v.is_meaningful() && v.value.is_finite()).then_some(v.value * pic.scale)
}

/// The value map of `pic` for `cells` (`None`: not computed), its colour range the meaningful
/// values' of the whole map (`all`), so the slices compare.
pub(super) fn value_map(
    pic: &Picture,
    axes: crate::plot::GridAxes,
    cells: &[Option<&MapCell>],
    all: &CellSet,
    partial: bool,
) -> ValueMap {
    let values = cells
        .iter()
        .map(|c| c.and_then(|c| meaningful(c, pic)).unwrap_or(f64::NAN))
        .collect();
    let mut masks = vec![(
        NOT_MEANINGFUL_COLOR,
        "not meaningful in the cell's mode".to_string(),
    )];
    if partial {
        masks.push((super::NOT_COMPUTED_COLOR, "not computed".into()));
    }
    let mask_of = cells
        .iter()
        .map(|c| match c {
            None => Some(1),
            Some(c) => meaningful(c, pic).is_none().then_some(0),
        })
        .collect();
    let mut map = ValueMap::new(axes, values, pic.label).masked(masks, mask_of);
    let every: Vec<f64> = all.values().filter_map(|c| meaningful(c, pic)).collect();
    let (lo, hi) = finite_range(&every);
    if lo < hi {
        map = map.range(lo, hi);
    }
    map
}
