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
use crate::ode::SpeedHooks;

/// A column of a recorded time series: name, unit and the value of an observation.
pub type Column<O> = (&'static str, &'static str, fn(&O) -> f64);

/// What observers see of one instant: its time, and the channels a recorded run has.
pub trait Observation: Copy + Debug {
    /// Time, s.
    fn t_s(&self) -> f64;
    /// The channels of a recorded time series, in their order.
    fn columns() -> Vec<Column<Self>>;
}

/// One transition as observers see it.
pub trait Transition: Copy + Debug + Serialize {
    /// Its time, s.
    fn t_s(&self) -> f64;
    /// Which of the four transitions.
    fn kind(&self) -> EventKind;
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
}
