//! The least-squares plane `a + b x + c y` through the plate's accelerometers: its value at the
//! exciter axis (`x = y = 0`) is the plate's specific force there, its slopes are pitch and roll
//! ([`crate::forces`]; the sensors are not symmetric about the axis, so their plain mean would be
//! biased by pitch). [`plane_series`] fits it at every sample through the sensors present there.

/// Least-squares plane `a + b x + c y` through fixed sensor positions: the weights per sensor.
#[derive(Debug, Clone, PartialEq)]
pub struct PlaneFit {
    /// Weights giving `a` (value at x = y = 0), `b` (slope along x), `c` (slope along y).
    pub weights: Vec<[f64; 3]>,
}

impl PlaneFit {
    /// `None` when the points do not determine a plane (fewer than 3, or all on one line).
    pub fn new(points: &[(f64, f64)]) -> Option<Self> {
        if points.len() < 3 {
            return None;
        }
        // Normal matrix M = Σ [1 x y]^T [1 x y].
        let mut m = [[0.0f64; 3]; 3];
        for &(x, y) in points {
            let r = [1.0, x, y];
            for i in 0..3 {
                for j in 0..3 {
                    m[i][j] += r[i] * r[j];
                }
            }
        }
        let inv = invert3(&m)?;
        let weights = points
            .iter()
            .map(|&(x, y)| {
                let r = [1.0, x, y];
                let mut w = [0.0; 3];
                for (i, wi) in w.iter_mut().enumerate() {
                    *wi = (0..3).map(|j| inv[i][j] * r[j]).sum();
                }
                w
            })
            .collect();
        Some(Self { weights })
    }

    /// `(a, b, c)` from one value per sensor.
    pub fn fit(&self, values: &[f64]) -> [f64; 3] {
        let mut out = [0.0; 3];
        for (w, v) in self.weights.iter().zip(values) {
            for i in 0..3 {
                out[i] += w[i] * v;
            }
        }
        out
    }
}

pub(crate) fn invert3(m: &[[f64; 3]; 3]) -> Option<[[f64; 3]; 3]> {
    let det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    // Scale-free test: a normal matrix is positive definite, det <= the product of its diagonal.
    let diag = (m[0][0] * m[1][1] * m[2][2]).abs();
    if det.abs().partial_cmp(&(1e-12 * diag)) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    let mut inv = [[0.0; 3]; 3];
    for (i, row) in inv.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            let (a, b) = ((j + 1) % 3, (j + 2) % 3);
            let (c, d) = ((i + 1) % 3, (i + 2) % 3);
            *v = (m[a][c] * m[b][d] - m[a][d] * m[b][c]) / det;
        }
    }
    Some(inv)
}

/// A plane fit per sample, with the sensors present at that sample (gaps drop a sensor).
pub(crate) fn plane_series(points: &[(f64, f64)], signals: &[Vec<f64>], n: usize) -> [Vec<f64>; 3] {
    let full = PlaneFit::new(points);
    let mut out = [vec![f64::NAN; n], vec![f64::NAN; n], vec![f64::NAN; n]];
    let mut cache: Vec<(u64, Option<PlaneFit>)> = Vec::new();
    let mut vals = Vec::with_capacity(points.len());
    for i in 0..n {
        let mask: u64 = signals
            .iter()
            .enumerate()
            .filter(|(_, s)| s[i].is_finite())
            .fold(0, |m, (k, _)| m | (1 << k));
        let fit = if mask.count_ones() as usize == points.len() {
            full.as_ref()
        } else {
            if !cache.iter().any(|c| c.0 == mask) {
                let pts: Vec<(f64, f64)> = (0..points.len())
                    .filter(|k| mask & (1 << k) != 0)
                    .map(|k| points[k])
                    .collect();
                cache.push((mask, PlaneFit::new(&pts)));
            }
            cache
                .iter()
                .find(|c| c.0 == mask)
                .and_then(|c| c.1.as_ref())
        };
        if let Some(f) = fit {
            vals.clear();
            vals.extend(signals.iter().map(|s| s[i]).filter(|v| v.is_finite()));
            let abc = f.fit(&vals);
            for k in 0..3 {
                out[k][i] = abc[k];
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plane_fit_recovers_a_plane_from_asymmetric_sensors() {
        let pts = [(0.3, 0.23), (0.3, -0.215), (-0.27, 0.23), (-0.27, -0.215)];
        let fit = PlaneFit::new(&pts).unwrap();
        let vals: Vec<f64> = pts.iter().map(|(x, y)| 9.81 + 2.0 * x - 0.5 * y).collect();
        let [a, b, c] = fit.fit(&vals);
        assert!((a - 9.81).abs() < 1e-12 && (b - 2.0).abs() < 1e-12 && (c + 0.5).abs() < 1e-12);
        // The plain mean would be off by b * mean(x) = 2 * 0.015.
        let mean = vals.iter().sum::<f64>() / 4.0;
        assert!((mean - a).abs() > 0.02);
        assert!(PlaneFit::new(&[(0.0, 0.0), (1.0, 1.0), (2.0, 2.0)]).is_none());
    }
}
