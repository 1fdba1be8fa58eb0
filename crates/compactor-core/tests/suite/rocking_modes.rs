//! The classifier and the map on the rocking plate (issue 26): with the exciter on the plate's
//! mass centre (`x_e = h_e = 0`) a map on the rocking model is the vertical model's map, label
//! for label and figure for figure, and never rocking nor a double impact.
//!
//! The run itself is the vertical model's to the bit; a cell whose orbit Newton closes differs
//! by what Newton leaves open: it varies each edge's coordinates on its own (a finite
//! difference of the front alone breaks the mirror), so its iterates are not the vertical
//! model's, and both stop within `ShootingOptions::tol` (1e-9 of each coordinate's scale) of
//! the orbit. The figures are compared to [`REL`], ten times that.

use compactor_core::map::{Axis, AxisParam, CellResult, MapSpec, ScenarioBuilder};
use compactor_core::modes::{ClassifyOptions, Mode};
use compactor_core::ode::Tolerances;
use compactor_core::scenario::rocking::ModelKind;
use compactor_core::Scenario;

/// A small map of `scenario` over frequency and added mass.
fn map(scenario: Scenario, freqs: &[f64], loads: &[f64]) -> Vec<CellResult> {
    let spec = MapSpec {
        axes: vec![
            Axis {
                name: "freq_hz".into(),
                unit: "Hz".into(),
                values: freqs.to_vec(),
            },
            Axis {
                name: "m_a_kg".into(),
                unit: "kg".into(),
                values: loads.to_vec(),
            },
        ],
        builder: ScenarioBuilder {
            scenario,
            params: vec![AxisParam::FreqHz, AxisParam::AddedMassKg],
        },
        tol: Tolerances::default(),
        opts: ClassifyOptions::default(),
    };
    let cells: Vec<usize> = (0..spec.num_cells()).collect();
    spec.run(&cells, ())
}

fn scenario(name: &str, set: &[&str]) -> Scenario {
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    Scenario::bundled_with_overrides(name, &set).expect("the scenario reads")
}

/// How far a figure of the centred rocking model may be from the vertical model's, relative.
const REL: f64 = 1e-8;

/// ... and a figure integrated over the period (a power, the settlement rate): a sum of large
/// contributions of both signs over the cycle, it moves by a hundred times more.
const REL_INTEGRAL: f64 = 1e-6;

/// `a` within `rel` of the larger magnitude of the two (both NaN counts as equal).
fn close(a: f64, b: f64, rel: f64) -> bool {
    (a.is_nan() && b.is_nan()) || (a - b).abs() <= rel * a.abs().max(b.abs())
}

/// Frame 1 and frame 3 across continuous contact, loss of contact and the double jump: on the
/// centred rocking model every cell has the vertical cell's label, period and touchdowns and
/// its figures to [`REL`] of each, its pitch zero, never rocking, never a double impact.
#[test]
fn a_centred_rocking_map_is_the_vertical_map() {
    for (name, freqs, loads) in [
        ("frame1", &[40.0, 51.0][..], &[0.0, 1000.0][..]),
        ("frame3", &[35.0][..], &[0.0][..]),
    ] {
        let vertical = map(scenario(name, &[]), freqs, loads);
        let mut centred = scenario(name, &[]);
        centred.model = ModelKind::Rocking;
        centred.rocking.geometry.exciter_ahead_m = 0.0;
        centred.rocking.geometry.exciter_above_m = 0.0;
        let rocking = map(centred, freqs, loads);
        let mut modes = Vec::new();
        let mut worst: f64 = 0.0;
        for (v, r) in vertical.iter().zip(&rocking) {
            let (v, r) = (v.outcome.row(), r.outcome.row());
            let at = format!("{name} cell {:?}", (v.mode, v.period));
            assert_eq!(v.edges, None, "{at}");
            assert_eq!(
                (r.mode, r.period, r.touchdowns, r.stop),
                (v.mode, v.period, v.touchdowns, v.stop),
                "{at}"
            );
            for (what, a, b, rel) in [
                ("peak force", v.peak_force_n, r.peak_force_n, REL),
                (
                    "mean peak force",
                    v.mean_peak_force_n,
                    r.mean_peak_force_n,
                    REL,
                ),
                ("min force", v.min_force_n, r.min_force_n, REL),
                ("contact", v.contact_fraction, r.contact_fraction, REL),
                ("plate p2p", v.plate_p2p_m, r.plate_p2p_m, REL),
                ("frame p2p", v.frame_p2p_m, r.frame_p2p_m, REL),
                (
                    "settlement",
                    v.settlement_rate_m_s,
                    r.settlement_rate_m_s,
                    REL_INTEGRAL,
                ),
                ("soil power", v.soil_power_w, r.soil_power_w, REL_INTEGRAL),
                (
                    "exciter power",
                    v.exciter_power_w,
                    r.exciter_power_w,
                    REL_INTEGRAL,
                ),
            ] {
                worst = worst.max((a - b).abs() / a.abs().max(b.abs()).max(f64::MIN_POSITIVE));
                assert!(close(a, b, rel), "{at}: {what} {a} vs {b}");
            }
            let e = r.edges.expect("the rocking model's edge figures");
            // Zero to rounding: Newton's iterates are mirrored only to rounding.
            assert!(e.plate_pitch_p2p_rad < 1e-12, "{at}: {e:?}");
            assert!(!e.double_impact && r.mode != Mode::Rocking, "{at}: {e:?}");
            assert_eq!(e.front_touchdowns, e.rear_touchdowns, "{at}: {e:?}");
            assert!(
                close(e.front_peak_force_n, e.rear_peak_force_n, REL),
                "{at}: {e:?}"
            );
            // Each edge is half the soil element: it carries half of the plate's peak.
            assert!(
                close(e.front_peak_force_n, 0.5 * v.peak_force_n, REL),
                "{at}: {e:?} against the plate's {}",
                v.peak_force_n
            );
            modes.push(v.mode);
        }
        eprintln!("{name}: the figures within {worst:.1e} of the vertical model's");
        if name == "frame1" {
            // The map covers more than one mode (else it would test little).
            modes.dedup();
            assert!(modes.len() >= 2, "{modes:?}");
        }
    }
}

/// The dip between the blows of the last periods of a run from rest, read off the total soil
/// force sampled `n` times a period: the lowest force between the first blow's crest (before the
/// second edge strikes) and the second's (the highest crest after it), over the smaller crest;
/// `None` without a second strike after the first blow's crest within one contact.
fn sampled_dip(scenario: &Scenario, periods: u64, n: u32) -> Option<f64> {
    use compactor_core::model::rocking::EdgeEvent;
    use compactor_core::model::EventKind;
    use compactor_core::simulate::{EventLog, Recorder, Simulation};
    let g = scenario.rocking.geometry;
    let mut sim = Simulation::rocking(&scenario.params, &g, Tolerances::default()).unwrap();
    let t = scenario.params.exciter.period_s();
    sim.run_periods(periods - 2, &mut ()).unwrap();
    // Two periods, so that a contact across the period boundary is seen whole.
    let from = (periods - 2) as f64 * t;
    let mut rec = Recorder::from_time(t / f64::from(n), from);
    let mut log = EventLog::<EdgeEvent>::default();
    sim.run_periods(2, &mut (&mut rec, &mut log)).unwrap();
    let rows = rec.rows();
    let force = |a: f64, b: f64| {
        rows.iter()
            .filter(move |r| r.t_s >= a && r.t_s <= b)
            .map(|r| (r.t_s, r.soil_force_n))
    };
    let ev = &log.events;
    // The plate's landings out of flight, each with its edge, then the other edge's strike
    // after this edge's crest, before the plate flies again.
    for (i, land) in ev.iter().enumerate() {
        if !(land.kind == EventKind::Touchdown && land.plate_in_flight_before && land.located) {
            continue;
        }
        let rest = &ev[i + 1..];
        let flight = rest
            .iter()
            .position(|e| e.kind == EventKind::LiftOff && e.edge != land.edge)
            .map(|k| rest[k].t_s);
        let Some(peak) = rest
            .iter()
            .find(|e| e.edge == land.edge && e.kind == EventKind::ForcePeak)
        else {
            continue;
        };
        let Some(second) = rest
            .iter()
            .find(|e| e.edge != land.edge && e.kind == EventKind::Touchdown && e.t_s > peak.t_s)
        else {
            continue;
        };
        let Some(end) = flight.filter(|&f| f > second.t_s) else {
            continue;
        };
        // The highest sample in `[a, b]` above both its neighbours: a crest of the force.
        let crest = |a: f64, b: f64| {
            let x: Vec<(f64, f64)> = force(a, b).collect();
            x.windows(3)
                .filter(|w| w[1].1 > w[0].1 && w[1].1 >= w[2].1)
                .map(|w| w[1])
                .fold(None, |m: Option<(f64, f64)>, c| match m {
                    Some(m) if m.1 >= c.1 => Some(m),
                    _ => Some(c),
                })
        };
        let (Some(first), Some(later)) = (crest(land.t_s, second.t_s), crest(second.t_s, end))
        else {
            continue;
        };
        let dip = force(first.0, later.0)
            .map(|x| x.1)
            .fold(f64::INFINITY, f64::min);
        return Some(dip / first.1.min(later.1));
    }
    None
}

/// On a run, the double impact is the dip of the plate's total force between its edges'
/// blows: frame 3 at 35 Hz without load (the default sense) strikes front and rear with a deep
/// dip between, frame 1 at 32 Hz under 1750 kg strikes with its rear after the front's crest but
/// the total force only sags. The classifier's dip agrees with the one read off the force
/// sampled densely over a run from rest, and only the first is a double impact.
#[test]
fn the_double_impact_is_a_dip_of_the_total_force_between_the_blows() {
    for (name, f, m_a, deep) in [("frame3", 35.0, 0.0, true), ("frame1", 32.0, 1750.0, false)] {
        let mut s = scenario(name, &[]);
        s.model = ModelKind::Rocking;
        let cell = &map(s.clone(), &[f], &[m_a])[0];
        let r = cell.outcome.row();
        let e = r.edges.expect("the rocking model's edge figures");
        let mut point = s.clone();
        point.params.exciter.freq_hz = f;
        point.params.load.added_mass_kg = m_a;
        let sampled = sampled_dip(&point, 400, 4000).expect("a second strike in the run");
        let dip = e.dip_ratio.expect("a second strike in the classified cell");
        assert!(
            (dip - sampled).abs() < 2e-3,
            "{name} {f} Hz {m_a} kg: dip {dip} vs sampled {sampled}"
        );
        assert_eq!(e.double_impact, deep, "{name}: {e:?}");
        assert_eq!(
            sampled <= compactor_core::modes::EdgeFigures::DOUBLE_IMPACT_MAX_DIP,
            deep,
            "{name}: sampled {sampled}"
        );
        assert_eq!(
            r.label().ends_with(", double impact"),
            deep,
            "{}",
            r.label()
        );
    }
}
