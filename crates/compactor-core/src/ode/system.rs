//! The [`System`] trait: an ODE with event functions and discrete resets.

/// The most event functions a [`System`] may have.
pub const MAX_EVENTS: usize = 8;

/// Most interior event-check points per step (`Tolerances::event_samples`).
pub(crate) const MAX_EVENT_SAMPLES: usize = 16;

/// The time-only forcing at an instant and its quadrature: for a sinusoid `A sin ψ(t)`,
/// `[A sin ψ, A cos ψ]`, so that a system whose right-hand side needs both (the rocking plate's
/// exciter acts vertically and horizontally) takes them from the one `sin_cos` the stages share.
/// A system that needs only the first leaves the second at 0.
pub type Forcing = [f64; 2];

/// What the integration does after a located event.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EventAction {
    /// Restart from the (possibly reset) state and go on.
    Continue,
    /// Stop at the event time.
    Stop,
}

/// A first-order system `y' = f(t, y)` of fixed size `N`, possibly hybrid. The integrator
/// takes a [`SpeedHooks`] system: a system without hooks adds `impl SpeedHooks<N> for S {}`.
///
/// Event functions follow one convention: **event `i` fires when `g[i]` falls through zero**
/// (from `> 0` to `<= 0`). Negate a function to catch a rising crossing. An event is armed only
/// once its function has been seen strictly positive since the last event, so a function that
/// starts at exactly zero after a reset and moves away from it does not fire again.
pub trait System<const N: usize> {
    /// `dy/dt` at `(t, y)`, written into `dydt`. Must not allocate.
    fn rhs(&self, t: f64, y: &[f64; N], dydt: &mut [f64; N]);

    /// Number of event slots (`<= MAX_EVENTS`). Default: none.
    fn num_events(&self) -> usize {
        0
    }

    /// Bit mask of the events that are active now (bit `i` for event `i`).
    /// Queried after every reset and every event. Default: all slots.
    fn active_events(&self) -> u32 {
        (1u32 << self.num_events()) - 1
    }

    /// Event functions at `(t, y)`, written into `g[..num_events()]`; inactive slots are ignored.
    fn events(&self, _t: f64, _y: &[f64; N], _g: &mut [f64]) {}

    /// The discrete transition at a located event: may change the state and the phase.
    fn on_event(&mut self, _event: usize, _t: f64, _y: &mut [f64; N]) -> EventAction {
        EventAction::Continue
    }

    /// Typical magnitude of each component: the absolute tolerance is `atol * scale[i]`.
    fn scale(&self) -> [f64; N] {
        [1.0; N]
    }
}

/// What a [`System`] may tell the integrator to save work, each hook with a default that is
/// exact: the forcing apart from the state, one event function alone, the events at the end of
/// a step from the derivative the solver has, and how far a function can bend between the
/// ends of a step. A system needs none of them to be integrated correctly:
/// `impl SpeedHooks<N> for S {}` takes every default.
pub trait SpeedHooks<const N: usize>: System<N> {
    /// The part of the right-hand side that depends on time alone, for a system whose `rhs(t,
    /// y)` is [`rhs_forced`](Self::rhs_forced)`(t, forcing(t), y)`: an external excitation,
    /// whose `sin` can cost as much as the rest of `rhs`. Default zero (no forcing).
    fn forcing(&self, _t: f64) -> Forcing {
        [0.0; 2]
    }

    /// The [`forcing`](Self::forcing) at `t + offsets_s[i]`, s, for instants shortly after `t`
    /// (the interior stages of one step), written into `out`. A system may compute them
    /// together, e.g. a sinusoid by angle addition from one `sin_cos` at `t`, to within a few ulp
    /// of `forcing` at each instant. Default: `forcing` at each instant, exactly. (Generic in the
    /// number of instants, hence `Self: Sized`: the trait stays usable as `dyn System<N>`.)
    fn forcings_after<const K: usize>(&self, t: f64, offsets_s: &[f64; K], out: &mut [Forcing; K])
    where
        Self: Sized,
    {
        for (o, dt) in out.iter_mut().zip(offsets_s) {
            *o = self.forcing(t + dt);
        }
    }

    /// [`rhs`](System::rhs) with the forcing at `t` given (from [`forcing`](Self::forcing) or
    /// [`forcings_after`](Self::forcings_after)); with `forcing == self.forcing(t)` it must give
    /// exactly what `rhs` gives. Default: `rhs`, the forcing unused.
    fn rhs_forced(&self, t: f64, _forcing: Forcing, y: &[f64; N], dydt: &mut [f64; N]) {
        self.rhs(t, y, dydt)
    }

    /// Event function `i` alone at `(t, y)`: exactly what [`events`](System::events) writes into
    /// `g[i]`. The location of one event's zero needs no other function; a system whose
    /// functions differ in cost (one needs the forcing, the others not) computes only this one.
    /// Default: `events`, and its value `i`.
    fn event(&self, i: usize, t: f64, y: &[f64; N]) -> f64 {
        let mut g = [0.0; MAX_EVENTS];
        self.events(t, y, &mut g[..self.num_events()]);
        g[i]
    }

    /// [`events`](System::events) at a point where the solver already has `dydt = f(t, y)` (the
    /// end of an accepted step, FSAL): a system whose event functions involve the derivative may
    /// take it from there instead of computing it again. Must give exactly what `events` gives.
    /// Default: `events`.
    fn events_with_rate(&self, t: f64, y: &[f64; N], _dydt: &[f64; N], g: &mut [f64]) {
        self.events(t, y, g)
    }

    /// How far event function `i` can fall below its chord (the straight line between its values
    /// at the two ends) over a step of `h_s` seconds, along a path each component `j` of which
    /// stays within `dev[j]` of its own chord. For an affine function `a·y + b(t)` that is
    /// `Σ |a_j| dev[j]` plus the chord deviation of `b` over `h_s` (`max |b''| h_s² / 8`).
    ///
    /// The solver skips a step's interior event samples when both ends of every active function
    /// are above twice this slack (no zero is possible inside). Default `None`: unknown, always
    /// sample.
    fn event_chord_slack(&self, _i: usize, _dev: &[f64; N], _h_s: f64) -> Option<f64> {
        None
    }
}
