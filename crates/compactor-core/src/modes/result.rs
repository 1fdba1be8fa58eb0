//! [`SteadyState`]: the figures and verdict of one steady state (a front end lays them out as
//! table columns of its own).

use serde::{Deserialize, Serialize};

use super::{Decision, Mode, StopReason};
use crate::orbits::shooting::PeriodicOrbit;

/// The figures per contact edge of a model with two (the rocking plate), over the same
/// stretch as the plate's: touchdowns and peak force per edge, the pitch amplitudes, and the
/// evidence of the labels **rocking** and **double impact** (docs/model.md, "Modes per edge").
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EdgeFigures {
    /// Touchdowns of the front edge per `period` exciter periods (per one period without a
    /// period).
    pub front_touchdowns: u32,
    /// Touchdowns of the rear edge, counted as `front_touchdowns`.
    pub rear_touchdowns: u32,
    /// Largest soil force on the front edge, N.
    #[serde(with = "crate::serde_float")]
    pub front_peak_force_n: f64,
    /// Largest soil force on the rear edge, N.
    #[serde(with = "crate::serde_float")]
    pub rear_peak_force_n: f64,
    /// Peak-to-peak of the plate's pitch, rad.
    #[serde(with = "crate::serde_float")]
    pub plate_pitch_p2p_rad: f64,
    /// Peak-to-peak of the frame's pitch, rad.
    #[serde(with = "crate::serde_float")]
    pub frame_pitch_p2p_rad: f64,
    /// Share of the time with both edges in contact (the plate flat on the soil).
    #[serde(with = "crate::serde_float")]
    pub both_contact_fraction: f64,
    /// Both edges strike within one contact of the plate, one after the other, with a dip of
    /// the plate's total force between the two blows (`dip_ratio` at most
    /// [`EdgeFigures::DOUBLE_IMPACT_MAX_DIP`]).
    pub double_impact: bool,
    /// Where the other edge strikes within one contact after the first edge's blow has
    /// peaked: the lowest total soil force between the two blows' crests over the smaller
    /// crest, the deepest such dip of the stretch (`None`: no second blow).
    #[serde(default)]
    pub dip_ratio: Option<f64>,
}

impl EdgeFigures {
    /// The plate is never flat on the soil beyond this share of the time for its edges to
    /// alternate: a handover where one edge lands just before the other leaves is still one
    /// edge carrying at a time.
    pub(crate) const ROCKING_MAX_BOTH_CONTACT: f64 = 0.01;

    /// The plate is off the soil with both edges beyond this share of the time at most for
    /// its edges to alternate: through the period one edge carries.
    pub(crate) const ROCKING_MAX_FLIGHT: f64 = 0.01;

    /// Two blows are a double impact when the plate's total soil force between their crests
    /// falls to at most this share of the smaller crest (docs/model.md, "Modes per edge").
    pub const DOUBLE_IMPACT_MAX_DIP: f64 = 2.0 / 3.0;

    /// The edges alternate: each touches down and, but for handovers, one carries while the
    /// other flies; `contact_fraction` is the plate's (either edge in contact).
    pub(crate) fn rocking(&self, contact_fraction: f64) -> bool {
        self.front_touchdowns > 0
            && self.rear_touchdowns > 0
            && contact_fraction >= 1.0 - Self::ROCKING_MAX_FLIGHT
            && self.both_contact_fraction <= Self::ROCKING_MAX_BOTH_CONTACT
    }
}

/// Figures and verdict of one steady state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SteadyState {
    /// The mode.
    pub mode: Mode,
    /// Period in exciter periods, when one was confirmed.
    pub period: Option<u32>,
    /// Touchdowns per `period` exciter periods (per one period when none was found).
    pub touchdowns: Option<u32>,
    /// Largest soil force over the steady-state window, N.
    #[serde(with = "crate::serde_float")]
    pub peak_force_n: f64,
    /// Mean of the force maxima (force-peak events; per-period maxima on elastic soil), N.
    #[serde(with = "crate::serde_float")]
    pub mean_peak_force_n: f64,
    /// Smallest soil force, N (0 with any flight).
    #[serde(with = "crate::serde_float")]
    pub min_force_n: f64,
    /// Share of time in contact.
    #[serde(with = "crate::serde_float")]
    pub contact_fraction: f64,
    /// Peak-to-peak of the plate relative to the plastic surface (`z1 - z_p`), m. Of a periodic
    /// orbit found by Newton (`stop` `orbit_converged`), the orbit's own, crests between the
    /// integrator's steps located on its dense output; otherwise over the last stretch run, at
    /// the steps' ends and events (short by up to 2e-3 of the amplitude at 50 steps per period).
    #[serde(with = "crate::serde_float")]
    pub plate_p2p_m: f64,
    /// Peak-to-peak of the frame relative to the plastic surface (`z2 - z_p`), m, found as
    /// `plate_p2p_m` is.
    #[serde(with = "crate::serde_float")]
    pub frame_p2p_m: f64,
    /// Plastic settlement rate, m/s.
    #[serde(with = "crate::serde_float")]
    pub settlement_rate_m_s: f64,
    /// Energy into the soil per second, W.
    #[serde(with = "crate::serde_float")]
    pub soil_power_w: f64,
    /// Energy into the soil per exciter period, J.
    #[serde(with = "crate::serde_float")]
    pub soil_energy_per_period_j: f64,
    /// Mean drive power: the exciter's work on the plate `∫ -F_ex z1' dt` per second, W (what
    /// the hydraulic motor delivers to keep the unbalance at constant speed, losses aside).
    #[serde(with = "crate::serde_float")]
    pub exciter_power_w: f64,
    /// Largest Lyapunov exponent, 1/s (computed for cells without a period).
    #[serde(with = "crate::serde_float::option")]
    pub lyapunov_per_s: Option<f64>,
    /// Standard error of `lyapunov_per_s`, 1/s.
    #[serde(with = "crate::serde_float::option")]
    pub lyapunov_error_per_s: Option<f64>,
    /// Modulus of the leading Floquet multiplier of the orbit (below 1: stable; the closer to
    /// 1, the slower a disturbance dies out).
    #[serde(with = "crate::serde_float::option")]
    pub multiplier_modulus: Option<f64>,
    /// Argument of the leading multiplier, degrees: 0 real positive (a fold approaches), 180
    /// real negative (a period doubling approaches), between: a torus approaches.
    #[serde(with = "crate::serde_float::option")]
    pub multiplier_arg_deg: Option<f64>,
    /// Where a run was chaotic for a while and then settled onto the orbit of `mode`: the
    /// periods of the run before its stroboscopic samples followed the orbit (within
    /// `loose_tol` of the scale; where they already did when the watch began, at the end of
    /// the exponent's window, that start: an upper bound). `None` where there was no chaotic
    /// transient.
    pub chaotic_transient_periods: Option<u32>,
    /// Newton iterations of the orbit search, all attempts.
    pub newton_iterations: u32,
    /// Exciter periods integrated: transient, time stepping, the Lyapunov exponent's window
    /// and Newton's trial runs (the exponent's partner run, as long as its window, is not
    /// counted).
    pub periods_run: u64,
    /// Accepted integrator steps.
    pub steps: u64,
    /// Events located.
    pub events: u64,
    /// Why it stopped.
    pub stop: StopReason,
    /// How the label was decided, where it was not by a converged orbit (why a cell is
    /// unresolved, the exponent of a chaotic one): the text of `decision`, which is what a
    /// table or journal keeps of it.
    pub note: Option<String>,
    /// How the label was decided, as data (`None` for a failed cell, and for one read back
    /// from a table, which keeps the `note` only).
    #[serde(skip)]
    pub decision: Option<Decision>,
    /// The error of a failed run.
    pub error: Option<String>,
    /// Per contact edge, for a model with two (the rocking plate); `None` for the vertical
    /// model (and then not written).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub edges: Option<EdgeFigures>,
}

impl SteadyState {
    /// The table row of a failed cell with its message; the failure itself is typed (a
    /// [`ClassifyError`](super::ClassifyError), a map's `CellFailure`) and this its text.
    pub(crate) fn failed(error: String) -> Self {
        Self {
            error: Some(error),
            ..Self::empty(Mode::Failed, StopReason::Error)
        }
    }

    /// The failed cell of a table: its error's message and what the run cost.
    pub(crate) fn failed_by(e: &super::ClassifyError) -> Self {
        Self {
            periods_run: e.periods_run,
            steps: e.steps,
            events: e.events,
            ..Self::failed(e.to_string())
        }
    }

    /// No figures yet: every number NaN, every option `None`, every count 0.
    pub(super) fn empty(mode: Mode, stop: StopReason) -> Self {
        Self {
            mode,
            period: None,
            touchdowns: None,
            peak_force_n: f64::NAN,
            mean_peak_force_n: f64::NAN,
            min_force_n: f64::NAN,
            contact_fraction: f64::NAN,
            plate_p2p_m: f64::NAN,
            frame_p2p_m: f64::NAN,
            settlement_rate_m_s: f64::NAN,
            soil_power_w: f64::NAN,
            soil_energy_per_period_j: f64::NAN,
            exciter_power_w: f64::NAN,
            lyapunov_per_s: None,
            lyapunov_error_per_s: None,
            multiplier_modulus: None,
            multiplier_arg_deg: None,
            chaotic_transient_periods: None,
            newton_iterations: 0,
            periods_run: 0,
            steps: 0,
            events: 0,
            stop,
            note: None,
            decision: None,
            error: None,
            edges: None,
        }
    }

    /// The label: the mode's, with the qualifier **double impact** where both edges strike
    /// within one contact (for example "period-2 alternating, double impact").
    pub fn label(&self) -> String {
        match self.edges {
            Some(e) if e.double_impact => format!("{}, double impact", self.mode.label()),
            _ => self.mode.label().to_string(),
        }
    }

    /// Records how the label was decided: the decision, and its text as the note.
    pub(crate) fn set_decision(&mut self, d: Decision) {
        self.note = d.note();
        self.decision = Some(d);
    }

    pub(super) fn set_multiplier<P, R, J>(&mut self, orbit: &PeriodicOrbit<P, R, J>) {
        let mu = orbit.leading();
        self.multiplier_modulus = Some(mu.modulus());
        self.multiplier_arg_deg = Some(mu.arg_rad().to_degrees());
    }
}

impl From<super::ClassifyError> for SteadyState {
    fn from(e: super::ClassifyError) -> Self {
        Self::failed_by(&e)
    }
}
