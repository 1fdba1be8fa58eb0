//! The rocking plate's figures per edge over a classified stretch
//! ([`HybridModel::edge_figures`](crate::model::HybridModel::edge_figures)): touchdowns and
//! peak force per edge, the pitch amplitudes, the share of the time flat on the soil, and
//! whether both edges strike within one contact (docs/model.md, "Modes per edge").

use super::{Edge, EdgeEvent, Tracked, ROCKING_SECTION_LEN};
use crate::model::{EventKind, Stretch};
use crate::modes::EdgeFigures;
use crate::simulate::SECTION_LEN;

/// A second edge's touchdown is a second strike only this many exciter periods after the
/// first: a centred plate's edges, mirrored but for rounding once Newton has set the orbit,
/// land within 1e-12 of a period of each other, while the blows the model shows one after the
/// other come 1e-3 to 0.2 periods apart (docs/model.md §10).
pub const DOUBLE_IMPACT_MIN_LAG: f64 = 1e-4;

/// The figures of `stretch`, whose period is `period_s`.
pub(super) fn edge_figures(
    stretch: &Stretch<'_, EdgeEvent, [f64; ROCKING_SECTION_LEN], Tracked>,
    period_s: f64,
) -> EdgeFigures {
    let t0 = stretch.t_from_s;
    let duration = stretch.periods as f64 * period_s;
    let t1 = t0 + duration;
    let events: Vec<&EdgeEvent> = stretch
        .events
        .iter()
        .filter(|e| e.t_s >= t0 && e.t_s < t1)
        .collect();
    let peak = |e: Edge| stretch.section_hi[SECTION_LEN * e.index() + 3];
    // Touchdowns per period p (per period without one), as the plate's are counted.
    let cycles = match stretch.period {
        Some(p) if p > 0 => (stretch.periods / p).max(1) as f64,
        _ => stretch.periods.max(1) as f64,
    };
    let touchdowns = |edge: Edge| {
        let n = events
            .iter()
            .filter(|e| e.edge == edge && e.kind == EventKind::Touchdown)
            .count();
        (n as f64 / cycles).round() as u32
    };
    // Each edge's contact at the start: before its first lift-off or touchdown in the stretch,
    // or, without either, throughout (in contact where it carried a force).
    let mut contact = Edge::BOTH.map(|edge| {
        events
            .iter()
            .find(|e| e.edge == edge && matches!(e.kind, EventKind::LiftOff | EventKind::Touchdown))
            .map_or(peak(edge) > 0.0, |e| e.kind == EventKind::LiftOff)
    });
    let mut both_time = 0.0;
    let mut since = t0;
    // The edge that landed first in the plate's present contact (where it began from flight),
    // when, and whether its blow has passed its peak.
    let mut landed: Option<(Edge, f64, bool)> = None;
    let mut double_impact = false;
    // The stretch is whole periods of the orbit, so it is read as a cycle: the first pass
    // times the flat contact and ends in the state the stretch starts from, the second finds
    // the double impacts, a pair of strikes straddling the stretch's start included.
    for pass in 0..2 {
        let offset = pass as f64 * duration;
        for e in &events {
            let t = e.t_s + offset;
            if pass == 0 {
                if contact[0] && contact[1] {
                    both_time += t - since;
                }
                since = t;
            }
            match (e.kind, landed) {
                // A second blow: the other edge strikes after the first edge's blow peaked.
                (EventKind::Touchdown, Some((first, t_first, peaked)))
                    if e.located && first != e.edge =>
                {
                    double_impact |=
                        pass == 1 && peaked && t - t_first >= DOUBLE_IMPACT_MIN_LAG * period_s;
                }
                (EventKind::Touchdown, None) if e.located && !contact[0] && !contact[1] => {
                    landed = Some((e.edge, t, false));
                }
                (EventKind::ForcePeak, Some((first, t_first, _))) if first == e.edge => {
                    landed = Some((first, t_first, true));
                }
                _ => {}
            }
            contact[e.edge.index()] = e.to.in_contact();
            if !contact[0] && !contact[1] {
                landed = None;
            }
        }
        if pass == 0 && contact[0] && contact[1] {
            both_time += t1 - since;
        }
    }
    EdgeFigures {
        front_touchdowns: touchdowns(Edge::Front),
        rear_touchdowns: touchdowns(Edge::Rear),
        front_peak_force_n: peak(Edge::Front),
        rear_peak_force_n: peak(Edge::Rear),
        plate_pitch_p2p_rad: stretch.tracked_span[2],
        frame_pitch_p2p_rad: stretch.tracked_span[3],
        both_contact_fraction: if duration > 0.0 {
            both_time / duration
        } else {
            f64::NAN
        },
        double_impact,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Phase;

    const T: f64 = 0.03;

    /// An edge's transition at `t` (a fraction of the period), located unless `twin`.
    fn ev(t: f64, edge: Edge, kind: EventKind, twin: bool, plate_in_flight: bool) -> EdgeEvent {
        let (from, to) = match kind {
            EventKind::Touchdown => (Phase::Flight, Phase::Loading),
            EventKind::LiftOff => (Phase::Unloading, Phase::Flight),
            EventKind::ForcePeak => (Phase::Loading, Phase::Unloading),
            EventKind::ForceValley => (Phase::Unloading, Phase::Loading),
        };
        EdgeEvent {
            t_s: t * T,
            edge,
            kind,
            from,
            to,
            force_before_n: 0.0,
            force_after_n: 0.0,
            located: !twin,
            plate_force_before_n: 0.0,
            plate_in_flight_before: plate_in_flight,
        }
    }

    fn figures(events: &[EdgeEvent], periods: usize, period: usize) -> EdgeFigures {
        let hi = [1.0; ROCKING_SECTION_LEN];
        let span = [0.0, 0.0, 1e-3, 1e-4, 0.0, 0.0];
        let stretch = Stretch {
            events,
            t_from_s: 0.0,
            periods,
            period: Some(period),
            section_hi: &hi,
            tracked_span: &span,
        };
        edge_figures(&stretch, T)
    }

    /// The front lands as the rear leaves and the other way round, every period: the edges
    /// alternate, the plate never flat on the soil (one touchdown per edge and period).
    #[test]
    fn edges_that_alternate_are_rocking_and_not_a_double_impact() {
        use {Edge::*, EventKind::*};
        let mut events = Vec::new();
        for k in 0..2 {
            let k = k as f64;
            events.push(ev(k + 0.1, Front, Touchdown, false, false));
            events.push(ev(k + 0.1001, Rear, LiftOff, false, false));
            events.push(ev(k + 0.6, Rear, Touchdown, false, false));
            events.push(ev(k + 0.6001, Front, LiftOff, false, false));
        }
        let f = figures(&events, 2, 1);
        assert_eq!((f.front_touchdowns, f.rear_touchdowns), (1, 1), "{f:?}");
        assert!(f.both_contact_fraction < 1e-3, "{f:?}");
        assert!(f.rocking(1.0) && !f.double_impact, "{f:?}");
        // The same touchdowns with the plate off the soil between them are not rocking.
        assert!(!f.rocking(0.2), "{f:?}");
        // The same edges flat on the soil for a fifth of the period are not rocking.
        let mut flat = events.clone();
        for e in flat.iter_mut().filter(|e| e.kind == LiftOff) {
            e.t_s += 0.2 * T;
        }
        let f = figures(&flat, 2, 1);
        assert!((f.both_contact_fraction - 0.4).abs() < 1e-3, "{f:?}");
        assert!(!f.rocking(1.0), "{f:?}");
    }

    /// The front lands from flight just before the period ends and the rear strikes just
    /// after the next begins: the stretch is a cycle, so the pair is one double impact.
    #[test]
    fn a_double_impact_straddling_the_stretch_start_is_found() {
        use {Edge::*, EventKind::*};
        let events = [
            ev(0.03, Rear, Touchdown, false, false),
            ev(0.40, Front, LiftOff, false, false),
            ev(0.42, Rear, LiftOff, false, false),
            ev(0.98, Front, Touchdown, false, true),
            ev(0.99, Front, ForcePeak, false, false),
        ];
        let f = figures(&events, 1, 1);
        assert!(f.double_impact, "{f:?}");
    }

    /// The plate flies, lands on its front and then, its blow past its peak and still in
    /// contact, on its rear: a double impact; both edges landing together (the rear crossing with the located front) is one.
    #[test]
    fn a_second_edge_striking_within_the_contact_is_a_double_impact() {
        use {Edge::*, EventKind::*};
        let events = [
            ev(0.1, Front, Touchdown, false, true),
            ev(0.12, Front, ForcePeak, false, false),
            ev(0.15, Rear, Touchdown, false, false),
            ev(0.5, Front, LiftOff, false, false),
            ev(0.52, Rear, LiftOff, false, false),
        ];
        let f = figures(&events, 1, 1);
        assert!(f.double_impact && !f.rocking(0.42), "{f:?}");
        // The rear landing while the front's blow still rises is one blow, landed unevenly.
        let mut one_blow = events;
        one_blow[1].t_s = 0.2 * T;
        one_blow.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
        let f = figures(&one_blow, 1, 1);
        assert!(!f.double_impact, "{f:?}");
        let together = [
            ev(0.1, Front, Touchdown, false, true),
            ev(0.1, Rear, Touchdown, true, true),
            ev(0.5, Front, LiftOff, false, false),
            ev(0.5, Rear, LiftOff, true, false),
        ];
        let f = figures(&together, 1, 1);
        assert!(!f.double_impact && !f.rocking(0.4), "{f:?}");
        assert!((f.both_contact_fraction - 0.4).abs() < 1e-9, "{f:?}");
    }
}
