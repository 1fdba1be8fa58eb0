//! The rocking plate's figures per edge over a classified stretch
//! ([`HybridModel::edge_figures`](crate::model::HybridModel::edge_figures)): touchdowns and
//! peak force per edge, the pitch amplitudes, the share of the time flat on the soil, and
//! whether both edges strike within one contact (docs/model.md, "Modes per edge").

use super::{Edge, EdgeEvent, Tracked, ROCKING_SECTION_LEN};
use crate::model::{EventKind, ForceExtremum, Stretch};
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
    // Second strikes (the first edge's landing, the second's) and the plate's flights, in the
    // second pass.
    let mut seconds: Vec<(f64, f64)> = Vec::new();
    let mut flights: Vec<f64> = Vec::new();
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
                (EventKind::Touchdown, Some((first, t_first, true)))
                    if e.located
                        && first != e.edge
                        && pass == 1
                        && t - t_first >= DOUBLE_IMPACT_MIN_LAG * period_s =>
                {
                    seconds.push((t_first, t));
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
                if pass == 1 {
                    flights.push(t);
                }
            }
        }
        if pass == 0 && contact[0] && contact[1] {
            both_time += t1 - since;
        }
    }
    // The total force's turns over the stretch, read as a cycle as the events are.
    let base = stretch
        .force_extrema
        .iter()
        .filter(|x| x.t_s >= t0 && x.t_s <= t1);
    // Three turns: a contact that begins in the second may end in the third.
    let cycled: Vec<ForceExtremum> = (0..3)
        .flat_map(|k| {
            base.clone().map(move |x| ForceExtremum {
                t_s: x.t_s + k as f64 * duration,
                ..*x
            })
        })
        .collect();
    let dip_ratio = seconds
        .iter()
        .filter_map(|&(t_first, t_second)| {
            // The plate's next flight, in the next turn where the contact outlasts this one.
            let next_turn = flights.iter().map(|f| f + duration);
            let t_end = (flights.iter().copied().chain(next_turn))
                .find(|&f| f > t_second)
                .unwrap_or(t_second + duration);
            dip_ratio(&cycled, t_first, t_second, t_end)
        })
        .min_by(f64::total_cmp);
    let double_impact = dip_ratio.is_some_and(|r| r <= EdgeFigures::DOUBLE_IMPACT_MAX_DIP);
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
        dip_ratio,
    }
}

/// The dip between the blows of a contact whose first edge landed at `t_first` and whose other
/// edge struck at `t_second`, the plate in flight again at `t_end`: the lowest total force
/// between the first blow's crest (the highest before `t_second`) and the second's (the
/// highest after it), over the smaller crest. `None` where the total force does not rise again
/// after the second strike: the second edge only slows the first blow's fall.
fn dip_ratio(extrema: &[ForceExtremum], t_first: f64, t_second: f64, t_end: f64) -> Option<f64> {
    let crest = |from: f64, to: f64, open: bool| {
        extrema
            .iter()
            .filter(|x| x.max && x.t_s <= to && (x.t_s > from || (!open && x.t_s == from)))
            .max_by(|a, b| a.force_n.total_cmp(&b.force_n))
    };
    let first = crest(t_first, t_second, false)?;
    let second = crest(t_second, t_end, true)?;
    let dip = extrema
        .iter()
        .filter(|x| !x.max && x.t_s > first.t_s && x.t_s < second.t_s)
        .map(|x| x.force_n)
        .min_by(f64::total_cmp)?;
    let smaller = first.force_n.min(second.force_n);
    (smaller > 0.0).then(|| dip / smaller)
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

    /// The total force's turns `(t, kN)` (a fraction of the period), crests and troughs in
    /// turn from `first_max`.
    fn turns(at: &[(f64, f64)], first_max: bool) -> Vec<ForceExtremum> {
        at.iter()
            .enumerate()
            .map(|(i, &(t, f))| ForceExtremum {
                t_s: t * T,
                force_n: 1e3 * f,
                max: (i % 2 == 0) == first_max,
            })
            .collect()
    }

    fn figures_with(
        events: &[EdgeEvent],
        extrema: &[ForceExtremum],
        periods: usize,
        period: usize,
    ) -> EdgeFigures {
        let hi = [1.0; ROCKING_SECTION_LEN];
        let span = [0.0, 0.0, 1e-3, 1e-4, 0.0, 0.0];
        let stretch = Stretch {
            events,
            t_from_s: 0.0,
            periods,
            period: Some(period),
            section_hi: &hi,
            tracked_span: &span,
            force_extrema: extrema,
        };
        edge_figures(&stretch, T)
    }

    fn figures(events: &[EdgeEvent], periods: usize, period: usize) -> EdgeFigures {
        figures_with(events, &[], periods, period)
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
        // The front's blow crests at 50 kN, the total falls to 5 kN as the rear lands and
        // crests again at 60 kN.
        let extrema = turns(
            &[(0.03, 5.0), (0.08, 60.0), (0.42, 0.0), (0.99, 50.0)],
            false,
        );
        let f = figures_with(&events, &extrema, 1, 1);
        assert!(f.double_impact, "{f:?}");
        assert!((f.dip_ratio.unwrap() - 0.1).abs() < 1e-12, "{f:?}");
        // The rear lands from flight late in the period, the front strikes after the rear's
        // crest and its blow crests in the next period: the contact outlasts the stretch.
        let events = [
            ev(0.008, Front, ForcePeak, false, false),
            ev(0.146, Rear, LiftOff, false, false),
            ev(0.147, Front, LiftOff, false, false),
            ev(0.882, Rear, Touchdown, false, true),
            ev(0.924, Rear, ForcePeak, false, false),
            ev(0.966, Front, Touchdown, false, false),
        ];
        let extrema = turns(
            &[(0.008, 143.0), (0.146, 0.0), (0.924, 64.0), (0.966, 22.4)],
            true,
        );
        let f = figures_with(&events, &extrema, 1, 1);
        assert!(f.double_impact, "{f:?}");
        assert!((f.dip_ratio.unwrap() - 0.35).abs() < 1e-12, "{f:?}");
    }

    /// The plate flies, lands on its front and then, its blow past its peak and still in
    /// contact, on its rear, the total force falling to a fifth of the smaller crest between
    /// the blows: a double impact. Both edges landing together (the rear crossing with the
    /// located front) is one blow.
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
        let two_blows = turns(
            &[(0.12, 50.0), (0.15, 10.0), (0.2, 80.0), (0.52, 0.0)],
            true,
        );
        let f = figures_with(&events, &two_blows, 1, 1);
        assert!(f.double_impact && !f.rocking(0.42), "{f:?}");
        assert!((f.dip_ratio.unwrap() - 0.2).abs() < 1e-12, "{f:?}");
        // The rear landing while the front's blow still rises is one blow, landed unevenly.
        let mut one_blow = events;
        one_blow[1].t_s = 0.2 * T;
        one_blow.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
        let f = figures_with(&one_blow, &two_blows, 1, 1);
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

    /// The same strikes, the rear landing after the front's crest, but the total force only
    /// sags between the blows (to 0.9 of the smaller crest), or keeps falling after the rear
    /// lands: one blow landed unevenly, not a double impact.
    #[test]
    fn a_second_strike_without_a_dip_of_the_total_force_is_one_blow() {
        use {Edge::*, EventKind::*};
        let events = [
            ev(0.1, Front, Touchdown, false, true),
            ev(0.12, Front, ForcePeak, false, false),
            ev(0.15, Rear, Touchdown, false, false),
            ev(0.5, Front, LiftOff, false, false),
            ev(0.52, Rear, LiftOff, false, false),
        ];
        let sag = turns(
            &[(0.12, 50.0), (0.15, 45.0), (0.2, 80.0), (0.52, 0.0)],
            true,
        );
        let f = figures_with(&events, &sag, 1, 1);
        assert!(!f.double_impact, "{f:?}");
        assert!((f.dip_ratio.unwrap() - 0.9).abs() < 1e-12, "{f:?}");
        let no_rise = turns(&[(0.12, 50.0), (0.52, 0.0)], true);
        let f = figures_with(&events, &no_rise, 1, 1);
        assert!(!f.double_impact && f.dip_ratio.is_none(), "{f:?}");
    }
}
