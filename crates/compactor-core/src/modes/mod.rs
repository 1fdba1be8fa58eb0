//! Operating modes after Adam (1996): classify the steady state of a run, or of a force signal.
//!
//! The steady state is judged on the stroboscopic (Poincaré) section: the relative state once per
//! exciter period ([`Stroboscope`](crate::simulate::Stroboscope)). A period `p` is confirmed
//! when, over the last `max(repeats · p, min_window)` samples, every residue class mod `p` stays
//! within `rel_tol` of each component's cycle amplitude: a drift across the window fails this
//! even when neighbouring samples agree, so slowly decaying transients are not taken for periods.
//! Runs go in chunks and stop as soon as a period is confirmed; a run without a period at
//! `max_periods` gets a largest Lyapunov exponent (Benettin), and only a positive one makes it
//! [`Mode::Chaotic`]: chaos is what stays chaotic up to `chaos_horizon_periods`, and a run that
//! settles onto a stable orbit before it is labelled by the orbit, its chaotic transient's length
//! in [`SteadyState::chaotic_transient_periods`].
//!
//! [`classify_force_signal`] applies the same period test to a sampled soil force alone, for
//! measured recordings.

// Component loops index several fixed-size arrays in step.
#![allow(clippy::needless_range_loop)]

mod blows;
mod classify;
mod decision;
mod exponent;
mod extremes;
mod figures;
mod force_signal;
mod horizon;
mod lyapunov;
mod options;
mod orbit_search;
mod period;
mod result;
mod stepping;
#[cfg(test)]
mod tests_common;
mod torus;
mod transient;
mod verdict;

pub use classify::{classify, classify_rocking, classify_run, ClassifyError, Stage};
pub use decision::{Decision, NoOrbit, OrbitFacts};
pub use force_signal::{classify_force_signal, ForceSignalClass};
pub use lyapunov::{lyapunov, LyapunovEstimate};
pub use options::{ClassifyOptions, OptionsError};
pub(crate) use period::quiet_offset;
pub use result::{EdgeFigures, SteadyState};

use serde::{Deserialize, Serialize};

use crate::names::stable_names;

/// An operating mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Mode {
    /// The plate never leaves the soil (`min F_b > 0`).
    ContinuousContact,
    /// Period 1 with a flight in every period ("partial uplift").
    PeriodicLossOfContact,
    /// Period 2, one touchdown per two periods: the plate flies through a whole period.
    DoubleJump,
    /// Period 2 with a touchdown in every period and alternating peak force.
    Period2Alternating,
    /// Period `p >= 3`.
    PeriodN,
    /// A periodic orbit of the rocking plate whose edges alternate: each touches down, and
    /// one carries while the other flies (`EdgeFigures::rocking`); its period in `period`.
    Rocking,
    /// No period up to `p_max` and a positive largest Lyapunov exponent.
    Chaotic,
    /// No stable orbit, an unstable one whose leading multipliers are a complex pair outside
    /// the unit circle, and a zero Lyapunov exponent: a torus after a Neimark–Sacker point.
    QuasiPeriodic,
    /// No period up to `p_max` and no positive exponent, or still changing at the maximum
    /// (the cell's note says why).
    Unresolved,
    /// The run failed (the cell's error says why).
    Failed,
}

impl Mode {
    /// All modes, in legend order; the rocking plate's own label last (a vertical map's
    /// legend and counts leave it out: [`Mode::of_model`]).
    pub const ALL: [Mode; 10] = [
        Mode::ContinuousContact,
        Mode::PeriodicLossOfContact,
        Mode::DoubleJump,
        Mode::Period2Alternating,
        Mode::PeriodN,
        Mode::Chaotic,
        Mode::QuasiPeriodic,
        Mode::Unresolved,
        Mode::Failed,
        Mode::Rocking,
    ];

    /// The modes a map of one model can show, in [`Mode::ALL`]'s order: all of them on the
    /// rocking model, all but [`Mode::Rocking`] on the vertical one.
    pub fn of_model(rocking: bool) -> impl Iterator<Item = Mode> {
        Mode::ALL
            .into_iter()
            .filter(move |m| rocking || *m != Mode::Rocking)
    }

    /// Snake-case name as written in files (as `Display` writes it), for tables that need a
    /// `&'static str`.
    pub fn name(self) -> &'static str {
        self.stable_name()
    }

    /// Human label for legends.
    pub fn label(self) -> &'static str {
        match self {
            Mode::ContinuousContact => "continuous contact",
            Mode::PeriodicLossOfContact => "periodic loss of contact",
            Mode::DoubleJump => "double jump",
            Mode::Period2Alternating => "period-2 alternating",
            Mode::PeriodN => "period-n",
            Mode::Rocking => "rocking",
            Mode::Chaotic => "chaotic",
            Mode::QuasiPeriodic => "quasi-periodic",
            Mode::Unresolved => "unresolved",
            Mode::Failed => "failed",
        }
    }

    /// True for the labels that are periodic orbits: continuous contact, periodic loss of
    /// contact, double jump, period-2 alternating, period-n, rocking.
    pub(crate) fn is_periodic(self) -> bool {
        matches!(
            self,
            Mode::ContinuousContact
                | Mode::PeriodicLossOfContact
                | Mode::DoubleJump
                | Mode::Period2Alternating
                | Mode::PeriodN
                | Mode::Rocking
        )
    }
}

/// Why a classification stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum StopReason {
    /// Newton's method found a stable periodic orbit that the run goes to.
    OrbitConverged,
    /// A period was confirmed by long time stepping.
    PeriodConfirmed,
    /// `max_periods` reached without a period.
    MaxPeriods,
    /// Stopped early: no recurrence after `early_chaos_periods` and a clearly positive exponent.
    ClearlyChaotic,
    /// The simulation failed.
    Error,
}

impl StopReason {
    /// Snake-case name, as written in files (as `Display` writes it), for tables that need a
    /// `&'static str`.
    pub fn name(self) -> &'static str {
        self.stable_name()
    }
}

stable_names!(StopReason, "stop reason", {
    OrbitConverged => "orbit_converged",
    PeriodConfirmed => "period_confirmed",
    MaxPeriods => "max_periods",
    ClearlyChaotic => "clearly_chaotic",
    Error => "error",
});

stable_names!(Mode, "mode", {
    ContinuousContact => "continuous_contact",
    PeriodicLossOfContact => "periodic_loss_of_contact",
    DoubleJump => "double_jump",
    Period2Alternating => "period2_alternating",
    PeriodN => "period_n",
    Rocking => "rocking",
    Chaotic => "chaotic",
    QuasiPeriodic => "quasi_periodic",
    Unresolved => "unresolved",
    Failed => "failed",
});
