//! [`CellOutcome`]: what one map cell came to, a steady state or the typed reason it has none;
//! and its table row ([`CellOutcome::row`]), the flat [`SteadyState`] that `map.csv`, the
//! CLI's journal and Python's dicts hold, where a failure is the mode `failed` with its message.

use serde::{Serialize, Serializer};
use thiserror::Error;

use super::CellError;
use crate::modes::{ClassifyError, Mode, SteadyState};

/// What one map cell came to.
// Nearly every cell is classified: boxing its steady state would cost an allocation per cell
// to save bytes only on the rare failure.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum CellOutcome {
    /// The run reached a steady state, labelled and measured.
    Classified(SteadyState),
    /// The cell has no steady state, and why.
    Failed(CellFailure),
}

/// Why a map cell has no steady state. Its `Display` is the message a table writes as the
/// cell's `error`.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum CellFailure {
    /// The cell's coordinates give no valid parameters: nothing was run.
    #[error(transparent)]
    Params(#[from] CellError),
    /// The run failed (with what it had run until then).
    #[error(transparent)]
    Run(#[from] ClassifyError),
}

impl CellOutcome {
    /// The steady state, where the cell was classified.
    pub(crate) fn steady_state(&self) -> Option<&SteadyState> {
        match self {
            CellOutcome::Classified(s) => Some(s),
            CellOutcome::Failed(_) => None,
        }
    }

    /// The failure, where the cell failed.
    pub fn failure(&self) -> Option<&CellFailure> {
        match self {
            CellOutcome::Classified(_) => None,
            CellOutcome::Failed(f) => Some(f),
        }
    }

    /// The mode: [`Mode::Failed`] for a failed cell.
    pub fn mode(&self) -> Mode {
        self.steady_state().map_or(Mode::Failed, |s| s.mode)
    }

    /// The cell as a table row: the steady state itself, or for a failure a row with mode
    /// `failed`, the failure's message as `error` and what the run cost.
    pub fn row(&self) -> SteadyState {
        match self {
            CellOutcome::Classified(s) => s.clone(),
            CellOutcome::Failed(f) => f.row(),
        }
    }

    /// [`CellOutcome::row`], without a copy of a steady state.
    pub fn into_row(self) -> SteadyState {
        match self {
            CellOutcome::Classified(s) => s,
            CellOutcome::Failed(f) => f.row(),
        }
    }
}

impl CellFailure {
    /// The failed row of a table: the message, and what the run cost (nothing where it never
    /// ran).
    pub(crate) fn row(&self) -> SteadyState {
        match self {
            CellFailure::Params(e) => SteadyState::failed(e.to_string()),
            CellFailure::Run(e) => SteadyState::failed_by(e),
        }
    }
}

impl From<Result<SteadyState, ClassifyError>> for CellOutcome {
    fn from(r: Result<SteadyState, ClassifyError>) -> Self {
        match r {
            Ok(s) => CellOutcome::Classified(s),
            Err(e) => CellOutcome::Failed(e.into()),
        }
    }
}

/// Serialised as its row: one shape for every cell, classified or failed, as tables write it.
impl Serialize for CellOutcome {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            CellOutcome::Classified(c) => c.serialize(s),
            CellOutcome::Failed(f) => f.row().serialize(s),
        }
    }
}
