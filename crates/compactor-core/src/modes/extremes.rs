//! What a stretch of a run spans: the section components' cycle ranges ([`Ranges`], the scales
//! of the period test and of Newton's method) and the plate's and frame's extremes between the
//! steps' ends ([`Extremes`], the amplitudes of an orbit).

use crate::model::HybridModel;
use crate::simulate::{Observer, StepView};

/// Cycle range of the section components and of the tracked quantities over a stretch of a
/// run.
#[derive(Debug, Clone, Copy)]
pub(super) struct Ranges<S, T> {
    lo: S,
    hi: S,
    tracked_lo: T,
    tracked_hi: T,
}

impl<S: AsMut<[f64]> + Default, T: AsMut<[f64]> + Default> Default for Ranges<S, T> {
    fn default() -> Self {
        let filled = |v: f64| {
            let mut s = S::default();
            s.as_mut().fill(v);
            let mut t = T::default();
            t.as_mut().fill(v);
            (s, t)
        };
        let ((lo, tracked_lo), (hi, tracked_hi)) =
            (filled(f64::INFINITY), filled(f64::NEG_INFINITY));
        Self {
            lo,
            hi,
            tracked_lo,
            tracked_hi,
        }
    }
}

/// The ranges of model `M`.
pub(super) type RangesOf<M, const N: usize> =
    Ranges<<M as HybridModel<N>>::Section, <M as HybridModel<N>>::Tracked>;

impl<S: AsRef<[f64]> + AsMut<[f64]>, T: AsRef<[f64]> + AsMut<[f64]>> Ranges<S, T> {
    #[inline]
    fn add_section(&mut self, (x, f): (S, T)) {
        widen(self.lo.as_mut(), self.hi.as_mut(), x.as_ref());
        widen(
            self.tracked_lo.as_mut(),
            self.tracked_hi.as_mut(),
            f.as_ref(),
        );
    }

    /// The range of section component `i`.
    pub(super) fn span(&self, i: usize) -> f64 {
        (self.hi.as_ref()[i] - self.lo.as_ref()[i]).max(0.0)
    }

    /// The largest value of each section component.
    pub(super) fn section_hi(&self) -> &S {
        &self.hi
    }

    /// The range of tracked quantity `k`.
    pub(super) fn tracked_span(&self, k: usize) -> f64 {
        (self.tracked_hi.as_ref()[k] - self.tracked_lo.as_ref()[k]).max(0.0)
    }

    /// The ranges of all tracked quantities.
    pub(super) fn tracked_spans(&self) -> T
    where
        T: Default,
    {
        let mut t = T::default();
        for (k, v) in t.as_mut().iter_mut().enumerate() {
            *v = self.tracked_span(k);
        }
        t
    }
}

#[inline]
fn widen(lo: &mut [f64], hi: &mut [f64], x: &[f64]) {
    for i in 0..x.len() {
        lo[i] = lo[i].min(x[i]);
        hi[i] = hi[i].max(x[i]);
    }
}

impl<M: HybridModel<N>, const N: usize> Observer<M, N> for RangesOf<M, N> {
    fn on_step(&mut self, step: &StepView<'_, M, N>) {
        self.add_section(step.section_at(step.t_end_s));
    }
    fn on_event(&mut self, _e: &M::Event, b: &M::Observed, a: &M::Observed) {
        self.add_section(M::observed_section(b));
        self.add_section(M::observed_section(a));
    }
}

/// The cycle ranges of the model's tracked quantities (the plate's and the frame's position
/// relative to the settlement first: the figures `plate_p2p_m` and `frame_p2p_m`) over a
/// stretch of a run, with the extremes between the steps' ends: where the dense output's rate
/// changes sign inside a step (the interpolant is C¹), the extremum is located on it. The step
/// ends alone ([`Ranges`]) miss a crest between them by up to `(π/n)²/2` of the amplitude with
/// `n` steps per period, 2e-3 at 50; and by a different amount for each step sequence. A reset
/// moves no position, so events add nothing to the steps' ends.
#[derive(Debug, Clone, Copy)]
pub(super) struct Extremes<T> {
    lo: T,
    hi: T,
}

impl<T: AsMut<[f64]> + Default> Default for Extremes<T> {
    fn default() -> Self {
        let (mut lo, mut hi) = (T::default(), T::default());
        lo.as_mut().fill(f64::INFINITY);
        hi.as_mut().fill(f64::NEG_INFINITY);
        Self { lo, hi }
    }
}

impl<T: AsRef<[f64]> + AsMut<[f64]>> Extremes<T> {
    #[inline]
    fn add(&mut self, g: &T) {
        widen(self.lo.as_mut(), self.hi.as_mut(), g.as_ref());
    }

    pub(super) fn span(&self, k: usize) -> f64 {
        (self.hi.as_ref()[k] - self.lo.as_ref()[k]).max(0.0)
    }

    /// The extremum of tracked quantity `k` inside `(a, b)` of `step`, where the rate goes
    /// from `ra` to the opposite sign: bisection on the rate to a millionth of the bracket (the
    /// value is flat there: its error is of the bracket's square).
    fn locate<M: HybridModel<N, Tracked = T>, const N: usize>(
        step: &StepView<'_, M, N>,
        k: usize,
        (mut a, mut b): (f64, f64),
        ra: f64,
    ) -> T {
        let model = step.model();
        let rate = |t: f64| model.tracked(&step.raw_rate_at(t)).as_ref()[k];
        let width = (b - a) * 1e-6;
        for _ in 0..60 {
            let m = 0.5 * (a + b);
            if b - a <= width || !(m > a && m < b) {
                break;
            }
            if (rate(m) > 0.0) == (ra > 0.0) {
                a = m;
            } else {
                b = m;
            }
        }
        model.tracked(&step.raw_at(0.5 * (a + b)))
    }
}

impl<M: HybridModel<N>, const N: usize> Observer<M, N> for Extremes<M::Tracked> {
    fn on_step(&mut self, step: &StepView<'_, M, N>) {
        // The rate of a quartic interpolant is a cubic: up to three extrema in a step. The
        // rate at the quarter points brackets each one that is not within a quarter step of
        // another (a crest and a trough that close are below the step's own resolution).
        const PARTS: usize = 4;
        let model = step.model();
        let (a, b) = (step.t_start_s, step.t_end_s);
        self.add(&model.tracked(&step.raw_at(a)));
        self.add(&model.tracked(&step.raw_at(b)));
        if b <= a {
            return;
        }
        let ts: [f64; PARTS + 1] = std::array::from_fn(|i| {
            if i == PARTS {
                b
            } else {
                a + (b - a) * i as f64 / PARTS as f64
            }
        });
        let rates = ts.map(|t| model.tracked(&step.raw_rate_at(t)));
        for &t in &ts[1..PARTS] {
            self.add(&model.tracked(&step.raw_at(t)));
        }
        for k in 0..rates[0].as_ref().len() {
            for i in 0..PARTS {
                let (r0, r1) = (rates[i].as_ref()[k], rates[i + 1].as_ref()[k]);
                if r0 != 0.0 && r1 != 0.0 && (r0 > 0.0) != (r1 > 0.0) {
                    let g = Self::locate(step, k, (ts[i], ts[i + 1]), r0);
                    self.add(&g);
                }
            }
        }
    }
}

/// The section's scales: each component's range, at least its floor.
pub(super) fn section_scale<
    S: AsRef<[f64]> + AsMut<[f64]> + Default,
    T: AsRef<[f64]> + AsMut<[f64]>,
>(
    ranges: &Ranges<S, T>,
    floor: &S,
) -> S {
    let mut scale = S::default();
    for (i, v) in scale.as_mut().iter_mut().enumerate() {
        *v = ranges.span(i).max(floor.as_ref()[i]);
    }
    scale
}

/// Scales of the reduced coordinates (Newton's) from the section's ranges.
pub(super) fn reduced_scale<M: HybridModel<N>, const N: usize>(
    ranges: &RangesOf<M, N>,
    floor: &M::Section,
) -> M::Reduced {
    M::reduced_scale(
        &section_scale(ranges, floor),
        &ranges.tracked_spans(),
        floor,
    )
}
