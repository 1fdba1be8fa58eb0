//! A calibration curve: the compaction values of a model against soil stiffness at one operating
//! point, the way site practice calibrates a roller value against plate load tests, with the
//! operating mode along it (`docs/ccc.md`, "Calibration curve").
//!
//! The stiffness `k_e` runs over log-spaced points (the scenario's own `k_e` among them), `c_e`
//! and `k_p` scaled as the map's soil-stiffness axis scales them
//! ([`AxisParam::SoilStiffness`]: `k_p/k_e` kept, `c_e ∝ √k_e`). Each point is classified and its
//! values computed ([`classify_with_values`]); the slope of each value is the finite difference
//! to its neighbours in the same mode; each mode change between neighbours is located by
//! bisection of the classifier in `ln k_e` to a relative width. Points and bisections run in
//! parallel; every result is a pure function of the spec, so 1 and N threads agree.

use serde::Serialize;
use thiserror::Error;

use super::{classify_with_values, CccOptions, CccValues, Quantity, SteadyOptions};
use crate::map::AxisParam;
use crate::modes::{classify, ClassifyOptions, Mode};
use crate::ode::Tolerances;
use crate::scenario::params::ModelParams;

/// Most points of one curve (each is a classification and a steady-state run).
pub const MAX_POINTS: usize = 10_000;

/// What to compute. [`CalibrationSpec::new`] gives the defaults.
#[derive(Debug, Clone)]
pub struct CalibrationSpec {
    /// The operating point and soil; its `k_e` is the scenario's.
    pub base: ModelParams,
    /// Range of `k_e` as factors of the base's, `(lo, hi)`, `0 < lo <= 1 <= hi`, `lo < hi`.
    /// Default `(0.5, 3.0)`.
    pub factors: (f64, f64),
    /// Log-spaced points over the range (the base's `k_e` is added when it is not one of them).
    /// Default 25, at least 3.
    pub points: usize,
    /// Mode changes are located to this relative width of `k_e`. Default 1e-3.
    pub rel_width: f64,
    /// Integration settings.
    pub tol: Tolerances,
    /// Classification settings.
    pub classify: ClassifyOptions,
    /// Steady-state sampling of the values.
    pub steady: SteadyOptions,
    /// Settings of the values.
    pub ccc: CccOptions,
}

/// A spec that cannot be run: the setting, its value and what was expected.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("calibration: {setting} = {value} (expected {expected})")]
pub struct CalibrationError {
    /// `factors`, `points`, `rel_width` or `base`.
    pub setting: &'static str,
    /// The value given.
    pub value: String,
    /// What is allowed.
    pub expected: String,
}

impl CalibrationSpec {
    /// A spec with the defaults listed on the fields.
    pub fn new(base: ModelParams) -> Self {
        Self {
            base,
            factors: (0.5, 3.0),
            points: 25,
            rel_width: 1e-3,
            tol: Tolerances::default(),
            classify: ClassifyOptions::default(),
            steady: SteadyOptions::default(),
            ccc: CccOptions::default(),
        }
    }

    /// Checks the settings before anything is computed.
    pub fn validate(&self) -> Result<(), CalibrationError> {
        let (lo, hi) = self.factors;
        if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo <= 1.0 && hi >= 1.0 && lo < hi) {
            return Err(CalibrationError {
                setting: "factors",
                value: format!("{lo}..{hi}"),
                expected: "finite factors 0 < lo <= 1 <= hi with lo < hi (the range must hold \
                           the scenario's k_e)"
                    .into(),
            });
        }
        if !(3..=MAX_POINTS).contains(&self.points) {
            return Err(CalibrationError {
                setting: "points",
                value: self.points.to_string(),
                expected: format!("3 to {MAX_POINTS}"),
            });
        }
        if !(self.rel_width.is_finite() && self.rel_width >= 1e-9 && self.rel_width <= 0.5) {
            return Err(CalibrationError {
                setting: "rel_width",
                value: self.rel_width.to_string(),
                expected: "1e-9 to 0.5".into(),
            });
        }
        self.base.validate().map_err(|e| CalibrationError {
            setting: "base",
            value: e.to_string(),
            expected: "a valid scenario".into(),
        })?;
        for k in [lo, hi].map(|f| f * self.base.soil.stiffness_n_per_m) {
            self.params_at(k).validate().map_err(|e| CalibrationError {
                setting: "factors",
                value: format!("{lo}..{hi}"),
                expected: format!("a range whose every k_e gives a valid soil ({e})"),
            })?;
        }
        Ok(())
    }

    /// The curve's stiffnesses, N/m: log-spaced over the range, the base's `k_e` inserted.
    pub(crate) fn stiffnesses(&self) -> Vec<f64> {
        let k0 = self.base.soil.stiffness_n_per_m;
        let (a, b) = (self.factors.0.ln(), self.factors.1.ln());
        let n = self.points.max(2);
        // A point that is the base's to rounding is the base's exactly.
        let mut k: Vec<f64> = (0..n)
            .map(|i| k0 * (a + (b - a) * i as f64 / (n - 1) as f64).exp())
            .map(|v| if (v / k0 - 1.0).abs() < 1e-12 { k0 } else { v })
            .collect();
        if !k.contains(&k0) {
            k.push(k0);
            k.sort_by(f64::total_cmp);
        }
        k
    }

    /// The parameters at stiffness `k_e` (the map's soil-stiffness axis).
    pub fn params_at(&self, k_e_n_per_m: f64) -> ModelParams {
        let mut p = self.base;
        AxisParam::SoilStiffness.apply(&self.base, &mut p, k_e_n_per_m);
        p
    }
}

/// One point of the curve.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CalibrationPoint {
    /// Soil stiffness `k_e`, N/m.
    pub k_e_n_per_m: f64,
    /// True for the scenario's own `k_e`.
    pub scenario: bool,
    /// Operating mode.
    pub mode: Mode,
    /// Period of the motion in exciter periods, when periodic.
    pub period: Option<u32>,
    /// The values; `None` when the run failed (see `error`).
    pub values: Option<CccValues>,
    /// Why there are no values.
    pub error: Option<String>,
    /// `d value / d k_e` of CMV, RMV, `k_B`, Omega (table order) by finite differences to the
    /// neighbours in the same mode; `NaN` when no neighbour shares the mode.
    #[serde(with = "slopes")]
    pub slope: [f64; 4],
}

mod slopes {
    pub(super) fn serialize<S: serde::Serializer>(v: &[f64; 4], s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeSeq;
        let mut seq = s.serialize_seq(Some(4))?;
        for x in v {
            seq.serialize_element(&x.is_finite().then_some(*x))?;
        }
        seq.end()
    }
}

impl CalibrationPoint {
    /// The value of `q` (`NaN` without values).
    pub fn value(&self, q: Quantity) -> f64 {
        self.values.map_or(f64::NAN, |v| v.get(q).value)
    }

    /// True when `q` is meaningful here (its mode and signals).
    pub fn meaningful(&self, q: Quantity) -> bool {
        self.values.is_some_and(|v| v.get(q).is_meaningful())
    }

    /// The slope of `q`, per N/m.
    pub fn slope(&self, q: Quantity) -> f64 {
        self.slope[index(q)]
    }

    /// Usable for calibration: meaningful and rising with stiffness.
    pub fn usable(&self, q: Quantity) -> bool {
        self.meaningful(q) && self.slope(q) > 0.0
    }
}

fn index(q: Quantity) -> usize {
    Quantity::ALL
        .iter()
        .position(|&a| a == q)
        .expect("ALL holds every quantity")
}

/// A mode change between two neighbouring points, located by bisection.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModeChange {
    /// The points' indices either side.
    pub between: (usize, usize),
    /// Mode on the lower-stiffness side.
    pub from: Mode,
    /// Mode found first beyond it (at the bracket's upper end).
    pub to: Mode,
    /// The final bracket `[last k_e in from, first k_e not in from]`, N/m.
    pub bracket_n_per_m: [f64; 2],
    /// Its geometric midpoint, N/m.
    pub at_n_per_m: f64,
    /// Classifications of the bisection.
    pub evaluations: usize,
}

/// How far the scenario's `k_e` sits from the nearest mode change.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct NearestChange {
    /// Index into [`Calibration::changes`].
    pub change: usize,
    /// `at − k_e`, N/m (negative: the change is at a softer soil).
    pub distance_n_per_m: f64,
    /// `at / k_e − 1`.
    pub relative: f64,
}

/// A range of stiffness over which a value is usable: consecutive points all meaningful and
/// rising.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct UsableRange {
    /// First point's `k_e`, N/m.
    pub from_n_per_m: f64,
    /// Last point's `k_e`, N/m.
    pub to_n_per_m: f64,
    /// Points in it.
    pub points: usize,
}

/// The curve.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Calibration {
    /// The scenario's `k_e`, N/m.
    pub scenario_k_e_n_per_m: f64,
    /// The points, by increasing `k_e`.
    pub points: Vec<CalibrationPoint>,
    /// Every mode change between neighbours, by increasing `k_e`.
    pub changes: Vec<ModeChange>,
    /// The change nearest the scenario's `k_e`, if any.
    pub nearest: Option<NearestChange>,
    /// The relative width the changes are located to.
    pub rel_width: f64,
    /// Classifications run (points and bisections).
    pub evaluations: usize,
}

impl Calibration {
    /// The ranges where `q` is usable.
    pub fn usable(&self, q: Quantity) -> Vec<UsableRange> {
        let mut out: Vec<UsableRange> = Vec::new();
        let mut open = false;
        for p in &self.points {
            if !p.usable(q) {
                open = false;
                continue;
            }
            match out.last_mut() {
                Some(r) if open => {
                    r.to_n_per_m = p.k_e_n_per_m;
                    r.points += 1;
                }
                _ => out.push(UsableRange {
                    from_n_per_m: p.k_e_n_per_m,
                    to_n_per_m: p.k_e_n_per_m,
                    points: 1,
                }),
            }
            open = true;
        }
        out
    }

    /// Where `q` turns within one mode: the geometric midpoints between neighbours in the same
    /// mode, `q` meaningful at both, whose slopes have opposite signs, N/m.
    pub fn turns(&self, q: Quantity) -> Vec<f64> {
        self.points
            .windows(2)
            .filter(|w| w[0].mode == w[1].mode && w[0].meaningful(q) && w[1].meaningful(q))
            .filter(|w| w[0].slope(q) * w[1].slope(q) < 0.0)
            .map(|w| (w[0].k_e_n_per_m * w[1].k_e_n_per_m).sqrt())
            .collect()
    }

    /// The scenario's point.
    pub fn scenario_point(&self) -> Option<&CalibrationPoint> {
        self.points.iter().find(|p| p.scenario)
    }
}

#[cfg(feature = "parallel")]
fn par_map<T: Sync, U: Send>(items: &[T], f: impl Fn(&T) -> U + Sync + Send) -> Vec<U> {
    use rayon::prelude::*;
    items.par_iter().map(f).collect()
}

#[cfg(not(feature = "parallel"))]
fn par_map<T: Sync, U: Send>(items: &[T], f: impl Fn(&T) -> U + Sync + Send) -> Vec<U> {
    items.iter().map(f).collect()
}

/// Computes the curve of `spec` (see the module docs). Runs on the current rayon pool.
pub fn calibrate(spec: &CalibrationSpec) -> Result<Calibration, CalibrationError> {
    spec.validate()?;
    let k0 = spec.base.soil.stiffness_n_per_m;
    let ks = spec.stiffnesses();
    let mut points = par_map(&ks, |&k| {
        let run = classify_with_values(
            &spec.params_at(k),
            spec.tol,
            &spec.classify,
            &spec.steady,
            &spec.ccc,
        );
        let (mode, period, values, error) = match run {
            Ok((c, Ok(v))) => (c.mode, c.period, Some(v), None),
            Ok((c, Err(e))) => (c.mode, c.period, None, Some(e.to_string())),
            Err(e) => (Mode::Failed, None, None, Some(e.to_string())),
        };
        CalibrationPoint {
            k_e_n_per_m: k,
            scenario: k == k0,
            mode,
            period,
            values,
            error,
            slope: [f64::NAN; 4],
        }
    });
    set_slopes(&mut points);
    let pairs: Vec<usize> = (0..points.len().saturating_sub(1))
        .filter(|&i| points[i].mode != points[i + 1].mode)
        .collect();
    let changes = par_map(&pairs, |&i| locate(spec, &points[i], &points[i + 1], i));
    let nearest = changes
        .iter()
        .enumerate()
        .min_by(|a, b| {
            (a.1.at_n_per_m / k0)
                .ln()
                .abs()
                .total_cmp(&(b.1.at_n_per_m / k0).ln().abs())
        })
        .map(|(i, c)| NearestChange {
            change: i,
            distance_n_per_m: c.at_n_per_m - k0,
            relative: c.at_n_per_m / k0 - 1.0,
        });
    let evaluations = points.len() + changes.iter().map(|c| c.evaluations).sum::<usize>();
    Ok(Calibration {
        scenario_k_e_n_per_m: k0,
        points,
        changes,
        nearest,
        rel_width: spec.rel_width,
        evaluations,
    })
}

/// Each value's slope: the central difference to both neighbours when they share the point's
/// mode, a one-sided one when one does, none otherwise.
fn set_slopes(points: &mut [CalibrationPoint]) {
    let n = points.len();
    for i in 0..n {
        let same = |j: usize| points[j].mode == points[i].mode && points[j].values.is_some();
        let lo = if i > 0 && same(i - 1) { i - 1 } else { i };
        let hi = if i + 1 < n && same(i + 1) { i + 1 } else { i };
        let mut s = [f64::NAN; 4];
        if lo != hi && points[i].values.is_some() {
            for (k, &q) in Quantity::ALL.iter().enumerate() {
                let dv = points[hi].value(q) - points[lo].value(q);
                s[k] = dv / (points[hi].k_e_n_per_m - points[lo].k_e_n_per_m);
            }
        }
        points[i].slope = s;
    }
}

/// Bisects the change between neighbours `a` (index `i`) and `b` in `ln k_e`: the upper end
/// moves down while the classifier leaves `a`'s mode, so the first departure from it is found.
fn locate(
    spec: &CalibrationSpec,
    a: &CalibrationPoint,
    b: &CalibrationPoint,
    i: usize,
) -> ModeChange {
    let (mut lo, mut hi, mut to) = (a.k_e_n_per_m, b.k_e_n_per_m, b.mode);
    let mut evaluations = 0;
    while hi / lo - 1.0 > spec.rel_width {
        let mid = (lo * hi).sqrt();
        let p = spec.params_at(mid);
        let mode = match p.validate() {
            Ok(()) => classify(&p, spec.tol, &spec.classify).map_or(Mode::Failed, |c| c.mode),
            Err(_) => Mode::Failed,
        };
        evaluations += 1;
        if mode == a.mode {
            lo = mid;
        } else {
            hi = mid;
            to = mode;
        }
    }
    ModeChange {
        between: (i, i + 1),
        from: a.mode,
        to,
        bracket_n_per_m: [lo, hi],
        at_n_per_m: (lo * hi).sqrt(),
        evaluations,
    }
}

/// The slope of `q` at `params` along the soil-stiffness axis: the values at `k_e (1 ± h)`,
/// both required in the point's mode `mode` (else `None`: the difference would straddle a mode
/// change), their central difference per N/m. Used by `optimize`'s `require_meaningful`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn stiffness_slope(
    params: &ModelParams,
    mode: Mode,
    q: Quantity,
    h: f64,
    tol: Tolerances,
    classify: &ClassifyOptions,
    steady: &SteadyOptions,
    opts: &CccOptions,
) -> Option<f64> {
    let k = params.soil.stiffness_n_per_m;
    let at = |f: f64| {
        let mut p = *params;
        AxisParam::SoilStiffness.apply(params, &mut p, k * f);
        p.validate().ok()?;
        match classify_with_values(&p, tol, classify, steady, opts) {
            Ok((c, Ok(v))) if c.mode == mode => Some(v.get(q).value),
            _ => None,
        }
    };
    let (lo, hi) = (at(1.0 - h)?, at(1.0 + h)?);
    let d = (hi - lo) / (2.0 * h * k);
    d.is_finite().then_some(d)
}
