//! The label changes inside a wide bracket of neighbouring cells.

use compactor_core::boundaries::{refine, Boundary, BoundaryKind, BoundaryOptions, Incomplete};
use compactor_core::continuation::SpecialKind;
use compactor_core::map::{Axis, AxisParam, CellBuilder, MapSpec, StandardBuilder};
use compactor_core::modes::{classify, ClassifyOptions};
use compactor_core::ode::Tolerances;
use compactor_core::Scenario;

/// `compactor map --freq 30,60` of frame 1 (its 350 kg): two cells, one bracket.
fn two_cells() -> MapSpec<StandardBuilder> {
    MapSpec {
        axes: vec![
            Axis {
                name: "freq_hz".into(),
                unit: "Hz".into(),
                values: vec![30.0, 60.0],
            },
            Axis {
                name: "m_a_kg".into(),
                unit: "kg".into(),
                values: vec![350.0],
            },
        ],
        builder: StandardBuilder {
            base: Scenario::bundled("frame1").unwrap().params,
            params: vec![AxisParam::FreqHz, AxisParam::AddedMassKg],
        },
        tol: Tolerances::default(),
        opts: ClassifyOptions::default(),
    }
}

/// The labels `b` names on its two sides are the classifier's there, the changes run up the
/// bracket, and each one's upper label is the next one's lower label.
fn check_chain(spec: &MapSpec<StandardBuilder>, b: &[Boundary]) {
    let label_at = |x: f64| {
        let p = spec.builder.params(&[x, 350.0]).unwrap();
        let c = classify(&p, spec.tol, &spec.opts).expect("the run classifies");
        (c.mode, c.period)
    };
    for c in b {
        assert!(c.bracket[0] <= c.at && c.at <= c.bracket[1], "{c:?}");
        assert_eq!(label_at(c.bracket[0]), (c.below, c.period_below), "{c:?}");
        assert_eq!(label_at(c.bracket[1]), (c.above, c.period_above), "{c:?}");
        assert_eq!(c.changes_in_bracket, b.len());
    }
    for w in b.windows(2) {
        assert!(w[0].bracket[1] <= w[1].bracket[0], "{w:?}");
        assert_eq!(
            (w[0].above, w[0].period_above),
            (w[1].below, w[1].period_below)
        );
    }
}

/// `map --freq 30,60 --boundaries` reported one period doubling at 47.437 Hz between periodic
/// loss of contact and chaos, though the bracket holds many more changes (period 2, the double
/// jump, tori, windows). Now the search goes on past the first change: within a budget far
/// below what 30 Hz needs, it lists more than one change, the period doubling among them, and
/// says the bracket is incomplete and why, on every row; with a budget of changes, that one.
#[test]
fn a_wide_bracket_lists_more_than_its_first_change_and_says_it_is_incomplete() {
    let spec = two_cells();
    let cells = spec.run(&[0, 1], ());
    for (opts, why) in [
        (
            BoundaryOptions {
                max_evaluations: 16,
                ..BoundaryOptions::default()
            },
            Incomplete::Evaluations { max: 16 },
        ),
        (
            BoundaryOptions {
                max_changes: 2,
                ..BoundaryOptions::default()
            },
            Incomplete::Changes { max: 2 },
        ),
    ] {
        let b = refine(&spec, &cells, true, &opts, &|| {});
        assert!(b.len() > 1, "{b:#?}");
        assert!(b.iter().all(|c| c.incomplete == Some(why)), "{b:#?}");
        let pd = b
            .iter()
            .find(|c| c.kind == BoundaryKind::Bifurcation(SpecialKind::PeriodDoubling))
            .unwrap_or_else(|| panic!("no period doubling in {b:#?}"));
        assert!((pd.at - 47.437).abs() < 0.01, "{pd:?}");
        assert_eq!((pd.period_below, pd.period_above), (Some(1), Some(2)));
        check_chain(&spec, &b);
    }
}
