//! `optimize.png`: the criterion over the coarse cells of the search, each cell rejected in the
//! colour of its reason, the optimum and the next best marked.

use compactor_core::optimize::{Criterion, OptimizeResult, OptimizeSpec, Verdict};

use super::{GridAxes, Marker, MarkerShape, Rgb, ValueMap, PALETTE};

/// The criterion in display units: (value, label with unit).
pub(crate) fn criterion_display(c: Criterion, v: f64) -> (f64, &'static str) {
    match c {
        Criterion::SettlementRate => (v * 1e3, "settlement rate [mm/s]"),
        Criterion::SoilPower => (v / 1e3, "soil power [kW]"),
    }
}

/// The colour and legend entry of each reason a coarse cell was rejected, in legend order:
/// flat colours apart from each other, from the "no value" grey and from every colour of the
/// value scale, so each reason reads as itself.
pub(crate) const INFEASIBLE: [(Verdict, u32, &str); 4] = [
    (Verdict::UnsafeMode, 0xB4B4B4, "unsafe mode"),
    (Verdict::OverPower, 0x6E6E6E, "over power limit"),
    (Verdict::NoMargin, 0xF4B6B6, "too near a mode change"),
    (
        Verdict::NotMeaningful,
        0xD2A86E,
        "value not meaningful (--require-meaningful)",
    ),
];

/// The picture: the criterion over the coarse cells, each infeasible one in the colour of its
/// reason ([`INFEASIBLE`]), markers on top.
pub(crate) fn optimize_figure(scenario: &str, spec: &OptimizeSpec, r: &OptimizeResult) -> ValueMap {
    let ci = spec.freq_hz.coarse_indices(spec.coarse_every);
    let cj = spec.load_kg.coarse_indices(spec.coarse_every);
    let x: Vec<f64> = ci.iter().map(|&i| spec.freq_hz.value(i)).collect();
    let y: Vec<f64> = cj.iter().map(|&j| spec.load_kg.value(j)).collect();
    let (_, label) = criterion_display(spec.criterion, 0.0);
    let mut values = vec![f64::NAN; x.len() * y.len()];
    let mut verdicts = vec![None; x.len() * y.len()];
    for e in r.evaluated.iter().filter(|e| e.coarse) {
        let Some((i, j)) = e.index else { continue };
        let (Ok(a), Ok(b)) = (ci.binary_search(&i), cj.binary_search(&j)) else {
            continue;
        };
        values[b * x.len() + a] =
            criterion_display(spec.criterion, spec.criterion.value(&e.class)).0;
        verdicts[b * x.len() + a] = Some(e.verdict);
    }
    let used: Vec<&(Verdict, u32, &str)> = INFEASIBLE
        .iter()
        .filter(|(v, _, _)| verdicts.contains(&Some(*v)))
        .collect();
    let masks = used
        .iter()
        .map(|(_, c, l)| (Rgb::hex(*c), l.to_string()))
        .collect();
    let mask_of = verdicts
        .iter()
        .map(|v| v.and_then(|v| used.iter().position(|(u, _, _)| *u == v)))
        .collect();
    // Colour range over the safe cells only, so an unsafe outlier does not wash out the rest.
    let safe: Vec<f64> = values
        .iter()
        .zip(&verdicts)
        .filter(|(_, v)| matches!(v, Some(Verdict::Feasible | Verdict::MarginUnchecked)))
        .map(|(x, _)| *x)
        .filter(|x| x.is_finite())
        .collect();
    let mut markers = Vec::new();
    for (k, n) in r.next.iter().enumerate().rev() {
        markers.push(Marker::new(
            n.freq_hz,
            n.load_kg,
            MarkerShape::Circle,
            PALETTE[0],
            (k + 2).to_string(),
        ));
    }
    if let Some(b) = &r.best {
        markers.push(Marker::new(
            b.freq_hz,
            b.load_kg,
            MarkerShape::Star,
            PALETTE[1],
            "optimum",
        ));
    }
    let axes = GridAxes::new(x, "f [Hz]", y, "m_a [kg]");
    let mut fig = ValueMap::new(axes, values, label)
        .title(format!(
            "{scenario}: {} where feasible{}",
            label.split(" [").next().unwrap_or(label),
            if spec.coarse_margins {
                ""
            } else {
                " (--quick: margins checked near the marks only)"
            }
        ))
        .masked(masks, mask_of)
        .markers(markers);
    let lo = safe.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = safe.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if lo < hi {
        fig = fig.range(lo, hi);
    }
    fig
}

#[cfg(test)]
mod tests {
    use super::super::continuous::{viridis, NO_VALUE};
    use super::*;

    fn distance(a: Rgb, b: Rgb) -> f64 {
        let d = |x: u8, y: u8| (x as f64 - y as f64).powi(2);
        (d(a.0, b.0) + d(a.1, b.1) + d(a.2, b.2)).sqrt()
    }

    /// Each reason's colour is apart (over 60 of 441 in RGB) from every other reason's, from
    /// the "no value" grey and from every colour of the value scale.
    #[test]
    fn each_reason_for_a_rejected_cell_has_a_colour_of_its_own() {
        let mut flat: Vec<(Rgb, &str)> = INFEASIBLE
            .iter()
            .map(|(_, c, l)| (Rgb::hex(*c), *l))
            .collect();
        flat.push((NO_VALUE, "no value"));
        for (i, (a, la)) in flat.iter().enumerate() {
            for (b, lb) in &flat[i + 1..] {
                let d = distance(*a, *b);
                assert!(d > 60.0, "{la} and {lb}: {d:.0} apart");
            }
        }
        for (c, l) in &flat {
            for k in 0..=200 {
                let v = viridis(k as f64 / 200.0);
                let d = distance(*c, v);
                assert!(d > 60.0, "{l} and the scale at {k}/200: {d:.0} apart");
            }
        }
    }
}
