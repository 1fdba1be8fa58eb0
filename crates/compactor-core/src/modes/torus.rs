//! The torus test: do the stroboscopic points lie on a thin closed curve?

/// [`closed_curve`] on every `q`-th sample, `q` up to 16: a torus around a period-`q` orbit
/// visits `q` curves in turn.
pub(super) fn torus_curve<S: AsRef<[f64]> + Copy>(samples: &[S], scale: &S) -> Option<(f64, f64)> {
    (1..=16).find_map(|q| {
        let every: Vec<S> = samples.iter().step_by(q).copied().collect();
        closed_curve(&every, scale)
    })
}

/// Do the stroboscopic `samples` (scaled by `scale`) lie on one thin closed curve around their
/// centre, as on an invariant circle (a torus of the flow)? In the plane of their two principal
/// components, sorted by angle around the centroid, neighbouring points must have nearly the same
/// radius (the median jump below 3/N of the median radius for N points, about three point
/// spacings) and fill every angle (no gap above
/// 0.3 rad). Returns `(median jump / median radius, largest gap in rad)` when they do. A chaotic
/// cloud fails the first test; a periodic orbit (a few points) the second.
fn closed_curve<S: AsRef<[f64]>>(samples: &[S], scale: &S) -> Option<(f64, f64)> {
    use nalgebra::{DMatrix, DVector};
    let last = &samples[samples.len().saturating_sub(1500)..];
    if last.len() < 150 {
        return None;
    }
    let (scale, k) = (scale.as_ref(), scale.as_ref().len());
    let n = last.len() as f64;
    let pts: Vec<DVector<f64>> = last
        .iter()
        .map(|x| DVector::from_fn(k, |i, _| x.as_ref()[i] / scale[i]))
        .collect();
    let mean = pts.iter().fold(DVector::zeros(k), |acc, p| acc + p) / n;
    let mut cov = DMatrix::<f64>::zeros(k, k);
    for p in &pts {
        let d = p - &mean;
        cov += &d * d.transpose();
    }
    let eig = (cov / n).symmetric_eigen();
    let mut order: Vec<usize> = (0..k).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let (u, v) = (
        eig.eigenvectors.column(order[0]),
        eig.eigenvectors.column(order[1]),
    );
    let mut polar: Vec<(f64, f64)> = pts
        .iter()
        .map(|p| {
            let d = p - &mean;
            let (a, b) = (d.dot(&u), d.dot(&v));
            (b.atan2(a), a.hypot(b))
        })
        .collect();
    if polar.iter().any(|(a, r)| !a.is_finite() || !r.is_finite()) {
        return None;
    }
    polar.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut radii: Vec<f64> = polar.iter().map(|p| p.1).collect();
    let mut jumps: Vec<f64> = polar.windows(2).map(|w| (w[1].1 - w[0].1).abs()).collect();
    let gap = polar.windows(2).map(|w| w[1].0 - w[0].0).fold(
        polar[0].0 + std::f64::consts::TAU - polar[polar.len() - 1].0,
        f64::max,
    );
    radii.sort_by(f64::total_cmp);
    jumps.sort_by(f64::total_cmp);
    let r_med = radii[radii.len() / 2];
    if r_med <= 0.0 {
        return None;
    }
    let thick = jumps[jumps.len() / 2] / r_med;
    // Points on a smooth curve, N of them, are about 1/N of its length apart, so neighbours'
    // radii differ by about that much; a cloud's by its whole width.
    (thick < 3.0 / n && gap < 0.3).then_some((thick, gap))
}
