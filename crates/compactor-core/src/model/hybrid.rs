//! [`HybridModel`]: what the run ([`crate::simulate::Simulation`]) and the shooting
//! ([`crate::orbits::shooting`]) need of a plate–soil model, so that both are written once and
//! monomorphised for each model: its fixed-size state (the `N` of
//! [`System`](crate::ode::System)), its phases, events and resets (the `System` part), what
//! observers see of an instant and of an event, and the reduced coordinates of its
//! stroboscopic section with the ones Newton may vary.
//!
//! Nothing outside a model names its state indices: every access to a component goes through
//! this trait, so the vertical model ([`super::PlateModel`], `N = 8`) and the rocking plate
//! ([`super::rocking::RockingModel`], `N = 16`) share one dynamics layer.

use std::fmt::Debug;

use serde::Serialize;

use super::EventKind;
use crate::modes::EdgeFigures;
use crate::ode::{Forcing, SpeedHooks};
use crate::params::ModelParams;

/// A column of a recorded time series: name, unit and the value of an observation.
pub type Column<O> = (&'static str, &'static str, fn(&O) -> f64);

/// What observers see of one instant: its time, and the channels a recorded run has.
pub trait Observation: Copy + Debug {
    /// Time, s.
    fn t_s(&self) -> f64;
    /// The channels of a recorded time series, in their order.
    fn columns() -> Vec<Column<Self>>;
    /// The plastic settlement of the plate as a whole, m (a mean over contact points).
    fn settlement_m(&self) -> f64;
    /// Work done on the soil since t = 0, J (all contact points).
    fn soil_work_j(&self) -> f64;
}

/// One transition as observers see it.
pub trait Transition: Copy + Debug + Serialize {
    /// Its time, s.
    fn t_s(&self) -> f64;
    /// Which of the four transitions.
    fn kind(&self) -> EventKind;
    /// The plate's soil force at a force peak the plate's figures count, N: `None` for other
    /// transitions, and for a contact point that peaked with another in one reset (counted
    /// once).
    fn plate_peak_n(&self) -> Option<f64>;
    /// True for a touchdown of the plate as a whole: from flight (every contact point off the
    /// soil) into contact, counted once when several points touch down together.
    fn plate_touchdown(&self) -> bool;
}

/// A stretch of a classified run, as [`HybridModel::edge_figures`] reads it.
#[derive(Debug, Clone, Copy)]
pub struct Stretch<'a, E, S, T> {
    /// The events of the run (those before `t_from_s` are ignored).
    pub events: &'a [E],
    /// Start of the stretch, s.
    pub t_from_s: f64,
    /// Its exciter periods.
    pub periods: usize,
    /// The steady state's period, where one was found.
    pub period: Option<usize>,
    /// The largest value of each section component over the stretch.
    pub section_hi: &'a S,
    /// The range of each tracked quantity over the stretch.
    pub tracked_span: &'a T,
    /// The local extrema of the plate's total soil force, in time order (empty unless the
    /// model logs them, [`HybridModel::LOGS_FORCE_EXTREMA`]).
    pub force_extrema: &'a [ForceExtremum],
}

/// A local extremum of the plate's total soil force (all contact points), as the classifier
/// logs it for a model whose figures read the blows within one contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceExtremum {
    /// Its time, s.
    pub t_s: f64,
    /// The force there, N.
    pub force_n: f64,
    /// True for a maximum, false for a minimum.
    pub max: bool,
}

/// A fixed-size vector of section components (an array of `f64`).
pub trait Components:
    Copy + Debug + Default + PartialEq + AsRef<[f64]> + AsMut<[f64]> + Send + Sync
{
}

impl<T: Copy + Debug + Default + PartialEq + AsRef<[f64]> + AsMut<[f64]> + Send + Sync> Components
    for T
{
}

/// A hybrid plate–soil model with an `N`-component state: a system (with its
/// [`SpeedHooks`]) the integrator runs, plus what the run, its observers and the shooting need.
pub trait HybridModel<const N: usize>: SpeedHooks<N> + Clone + Debug {
    /// The soil phase(s) the model is in between events.
    type Phase: Copy + PartialEq + Debug + Serialize;
    /// A state with its derived quantities.
    type Observed: Observation;
    /// A transition as observers see it.
    type Event: Transition;
    /// Coordinates of the stroboscopic section in which the motion is periodic (relative to the
    /// soil: settlement drifts the absolute positions).
    type Reduced: Copy + Debug + PartialEq + Serialize + Default + AsRef<[f64]> + AsMut<[f64]>;
    /// A square matrix over [`HybridModel::Reduced`] (row `i` holds `∂P_i/∂u_j`).
    type Jacobian: Copy
        + Debug
        + PartialEq
        + Default
        + AsRef<[Self::Reduced]>
        + AsMut<[Self::Reduced]>;

    /// The excitation period `T`, s.
    fn period_s(&self) -> f64;
    /// The present phase(s).
    fn phase(&self) -> Self::Phase;
    /// Sets the phase(s), with a state consistent with them.
    fn set_phase(&mut self, phase: Self::Phase);
    /// All derived quantities at `(t, y)` as if in `phase`.
    fn observe_in(&self, phase: Self::Phase, t: f64, y: &[f64; N]) -> Self::Observed;
    /// All derived quantities at `(t, y)` in the present phase.
    fn observe(&self, t: f64, y: &[f64; N]) -> Self::Observed {
        self.observe_in(self.phase(), t, y)
    }
    /// The transitions of the reset that just followed the located event `index` at `t`, from
    /// phase `before` (state `y_before`) to the present phase (state `y_after`), in order.
    fn transitions(
        &self,
        t: f64,
        index: usize,
        before: Self::Phase,
        y_before: &[f64; N],
        y_after: &[f64; N],
        out: &mut dyn FnMut(Self::Event),
    );
    /// The exciter's mechanical power on the plate at `(t, y)`, W.
    fn exciter_power_w(&self, t: f64, y: &[f64; N]) -> f64;

    /// The section's coordinates of a raw state.
    fn reduce(&self, y: &[f64; N]) -> Self::Reduced;
    /// The raw state of section coordinates `u` in `phase`, with the soil's plastic surface and
    /// work at zero; coordinates that `phase` fixes are taken from the others.
    fn expand(&self, u: &Self::Reduced, phase: Self::Phase) -> [f64; N];
    /// Sets the coordinates `phase` fixes from the free ones (in contact `z_e = z1 - z_p`).
    fn constrain(u: &mut Self::Reduced, phase: Self::Phase);
    /// The section coordinates Newton may vary in `phase`, in increasing order.
    fn free_coords(phase: Self::Phase) -> Vec<usize>;

    // What the classifier ([`crate::modes`]) needs of a model besides the run and the shooting.

    /// The model's parameters.
    fn params(&self) -> &ModelParams;
    /// True when the plate as a whole is in contact in `phase` (any contact point is).
    fn in_contact(phase: Self::Phase) -> bool;
    /// The exciter's mechanical power on the plate, W, for the forcing at that instant already
    /// computed ([`SpeedHooks::forcing`] or its angle addition).
    fn exciter_power_with_forcing_w(&self, forcing: Forcing, y: &[f64; N]) -> f64;
    /// The soil force of the plate as a whole at an event's instant `before` it, for the
    /// per-period extremes: a contact point that lifts off at this reset (in flight `after`)
    /// counts as its root, zero.
    fn event_force_n(before: &Self::Observed, after: &Self::Observed) -> f64;

    // The stroboscopic section the classifier reads: components relative to the soil
    // (periodic in a steady state), their scales, and the plate's amplitudes it reports.

    /// The components of a stroboscopic sample (the period test, the Lyapunov exponent and the
    /// torus test read them).
    type Section: Components;
    /// Quantities linear in the state whose cycle ranges are the amplitudes reported
    /// (component 0 the plate's heave and 1 the frame's, relative to the plastic surface),
    /// besides those that scale the section's coordinates.
    type Tracked: Components;

    /// The section components and the tracked quantities of raw state `y` in `phase` (cheap:
    /// no exciter force).
    fn section_in(&self, phase: Self::Phase, y: &[f64; N]) -> (Self::Section, Self::Tracked);
    /// The same of an observation.
    fn observed_section(o: &Self::Observed) -> (Self::Section, Self::Tracked);
    /// The tracked quantities of a raw state (linear in it, so that of a rate is their rate).
    fn tracked(&self, y: &[f64; N]) -> Self::Tracked;
    /// The plate's soil force, N, of a section sample.
    fn section_force_n(s: &Self::Section) -> f64;
    /// Floors of the section's scales, so that a component that does not move cannot make a
    /// test impossible.
    fn section_floor(&self) -> Self::Section;
    /// Scales of the reduced coordinates (Newton's), from the section's scales `section` (at
    /// least their floors `floor`) and the cycle ranges of the tracked quantities.
    fn reduced_scale(
        section: &Self::Section,
        tracked: &Self::Tracked,
        floor: &Self::Section,
    ) -> Self::Reduced;
    /// Scales of the section components for the near recurrences that start Newton, from the
    /// reduced coordinates' scales.
    fn recurrence_scale(reduced: &Self::Reduced) -> Self::Section;
    /// Displaces `y` by `size` of the plate velocity's scale in `scale` (the direction a
    /// Lyapunov partner starts in).
    fn kick(y: &mut [f64; N], size: f64, scale: &Self::Section);
    /// Scales the plate's velocity (at each contact point) by `1 + rel`: a start just off an
    /// orbit.
    fn nudge(y: &mut [f64; N], rel: f64);
    /// The raw state of section coordinates `u` in `phase`, with the plastic surface and the
    /// soil work of raw state `like` (a run standing at the section, set onto an orbit).
    fn expand_like(&self, u: &Self::Reduced, phase: Self::Phase, like: &[f64; N]) -> [f64; N];

    /// The figures per contact edge of a stretch of `periods` exciter periods from `t_from_s`
    /// of a steady state with period `p` (`None`: none found), from its `events` and the
    /// largest section components `section_hi` and the tracked quantities' ranges over it;
    /// `None` for a model with one contact point.
    fn edge_figures(
        &self,
        stretch: &Stretch<'_, Self::Event, Self::Section, Self::Tracked>,
    ) -> Option<EdgeFigures> {
        let _ = stretch;
        None
    }

    /// True for a model whose figures per edge read the plate's total soil force between
    /// events (its blows within one contact, [`Stretch::force_extrema`]): the classifier then
    /// logs the force's local extrema. A model with one contact point needs none, and its runs
    /// skip the sampling.
    const LOGS_FORCE_EXTREMA: bool = false;

    /// What a site's sensors on the plate's centre read at an observation, for the compaction
    /// values ([`crate::ccc`]): the plate's vertical acceleration, m/s², and displacement, m
    /// (both down positive), and the soil's contact force under the whole plate, N
    /// (compression positive).
    fn centre_signals(o: &Self::Observed) -> [f64; 3];
}
