//! What a stretch of a run spans: the section components' cycle ranges ([`Ranges`], the scales
//! of the period test and of Newton's method) and the plate's and frame's extremes between the
//! steps' ends ([`Extremes`], the amplitudes of an orbit).

use crate::model::{PlateState, State};
use crate::orbits::shooting::Reduced;
use crate::simulate::{section_of, EventRecord, Observer, StepView, SECTION_LEN};

/// Cycle range of the section components and of `z2 - z_p` over a stretch of a run.
#[derive(Debug, Clone, Copy)]
pub(super) struct Ranges {
    lo: [f64; SECTION_LEN + 1],
    hi: [f64; SECTION_LEN + 1],
}

impl Default for Ranges {
    fn default() -> Self {
        Self {
            lo: [f64::INFINITY; SECTION_LEN + 1],
            hi: [f64::NEG_INFINITY; SECTION_LEN + 1],
        }
    }
}

impl Ranges {
    fn add(&mut self, s: &PlateState) {
        self.add_section((section_of(s), s.z2_m - s.z_p_m));
    }

    fn add_section(&mut self, (x, f): ([f64; SECTION_LEN], f64)) {
        for i in 0..SECTION_LEN {
            self.lo[i] = self.lo[i].min(x[i]);
            self.hi[i] = self.hi[i].max(x[i]);
        }
        self.lo[SECTION_LEN] = self.lo[SECTION_LEN].min(f);
        self.hi[SECTION_LEN] = self.hi[SECTION_LEN].max(f);
    }

    pub(super) fn span(&self, i: usize) -> f64 {
        (self.hi[i] - self.lo[i]).max(0.0)
    }
}

impl Observer for Ranges {
    fn on_step(&mut self, step: &StepView<'_>) {
        self.add_section(step.section_at(step.t_end_s));
    }
    fn on_event(&mut self, _e: &EventRecord, b: &PlateState, a: &PlateState) {
        self.add(b);
        self.add(a);
    }
}

/// The cycle ranges of the plate's and the frame's position relative to the settlement
/// (`z1 - z_p`, `z2 - z_p`: the figures `plate_p2p_m` and `frame_p2p_m`) over a stretch of a
/// run, with the extremes between the steps' ends: where the dense output's rate changes sign
/// inside a step (the interpolant is C¹), the extremum is located on it. The step ends alone
/// ([`Ranges`]) miss a crest between them by up to `(π/n)²/2` of the amplitude with `n` steps
/// per period, 2e-3 at 50; and by a different amount for each step sequence.
#[derive(Debug, Clone, Copy)]
pub(super) struct Extremes {
    lo: [f64; 2],
    hi: [f64; 2],
}

impl Default for Extremes {
    fn default() -> Self {
        Self {
            lo: [f64::INFINITY; 2],
            hi: [f64::NEG_INFINITY; 2],
        }
    }
}

impl Extremes {
    /// The raw-state components whose difference to `z_p` each range follows.
    const OF: [usize; 2] = [crate::model::idx::Z1, crate::model::idx::Z2];

    fn add(&mut self, y: &State) {
        for (k, &j) in Self::OF.iter().enumerate() {
            let g = y[j] - y[crate::model::idx::ZP];
            self.lo[k] = self.lo[k].min(g);
            self.hi[k] = self.hi[k].max(g);
        }
    }

    pub(super) fn span(&self, k: usize) -> f64 {
        (self.hi[k] - self.lo[k]).max(0.0)
    }

    /// The extremum of range `k` inside `(a, b)` of `step`, where the rate goes from `ra` to the
    /// opposite sign: bisection on the rate to a millionth of the bracket (the value is flat
    /// there: its error is of the bracket's square).
    fn locate(step: &StepView<'_>, k: usize, (mut a, mut b): (f64, f64), ra: f64) -> State {
        let rate = |t: f64| {
            let d = step.raw_rate_at(t);
            d[Self::OF[k]] - d[crate::model::idx::ZP]
        };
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
        step.raw_at(0.5 * (a + b))
    }
}

impl Observer for Extremes {
    fn on_step(&mut self, step: &StepView<'_>) {
        // The rate of a quartic interpolant is a cubic: up to three extrema in a step. The
        // rate at the quarter points brackets each one that is not within a quarter step of
        // another (a crest and a trough that close are below the step's own resolution).
        const PARTS: usize = 4;
        let (a, b) = (step.t_start_s, step.t_end_s);
        self.add(&step.raw_at(a));
        self.add(&step.raw_at(b));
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
        let rates = ts.map(|t| step.raw_rate_at(t));
        for &t in &ts[1..PARTS] {
            self.add(&step.raw_at(t));
        }
        let zp = crate::model::idx::ZP;
        for (k, &j) in Self::OF.iter().enumerate() {
            for i in 0..PARTS {
                let (r0, r1) = (
                    rates[i][j] - rates[i][zp],
                    rates[i + 1][j] - rates[i + 1][zp],
                );
                if r0 != 0.0 && r1 != 0.0 && (r0 > 0.0) != (r1 > 0.0) {
                    let y = Self::locate(step, k, (ts[i], ts[i + 1]), r0);
                    self.add(&y);
                }
            }
        }
    }

    fn on_event(&mut self, _e: &EventRecord, b: &PlateState, a: &PlateState) {
        // A reset moves neither position: both sides are the same point.
        for s in [b, a] {
            for (k, z) in [(0, s.z1_m), (1, s.z2_m)] {
                self.lo[k] = self.lo[k].min(z - s.z_p_m);
                self.hi[k] = self.hi[k].max(z - s.z_p_m);
            }
        }
    }
}

pub(super) fn section_scale(ranges: &Ranges, floor: &[f64; SECTION_LEN]) -> [f64; SECTION_LEN] {
    let mut scale = [0.0; SECTION_LEN];
    for i in 0..SECTION_LEN {
        scale[i] = ranges.span(i).max(floor[i]);
    }
    scale
}

/// Scales of the reduced coordinates ([`Reduced`]) from the section's ranges.
pub(super) fn reduced_scale(ranges: &Ranges, floor: &[f64; SECTION_LEN]) -> Reduced {
    let s = section_scale(ranges, floor);
    let frame = ranges.span(SECTION_LEN).max(floor[0]);
    [s[4], s[1], frame, s[2], s[5], s[3]]
}
