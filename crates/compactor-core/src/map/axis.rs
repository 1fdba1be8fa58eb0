//! What a map varies: its axes ([`Axis`], [`AxisParam`]) and the seam that turns a cell's
//! coordinates into model parameters ([`CellBuilder`], [`StandardBuilder`], [`CellError`]).

use serde::Serialize;
use thiserror::Error;

#[cfg(doc)]
use crate::modes::Classification;
use crate::scenario::cone::scale_damping;
#[cfg(doc)]
use crate::scenario::params::HOLD_DOWN_BOUND;
use crate::scenario::params::{ModelParams, ParamError, GRAVITY_M_S2};
use crate::scenario::ScenarioError;

/// One axis of a map.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Axis {
    /// Machine name, e.g. `freq_hz`.
    pub name: String,
    /// Unit symbol.
    pub unit: String,
    /// The values, in map order.
    pub values: Vec<f64>,
}

/// Turns a cell's coordinates (one per axis) into model parameters.
pub trait CellBuilder: Sync {
    /// The parameters of the cell at `coords`, or why there are none.
    fn params(&self, coords: &[f64]) -> Result<ModelParams, CellError>;
}

/// Why a map cell has no parameters ([`CellBuilder::params`]). The map goes on: the message is
/// the failed cell's `error` ([`Classification::failed`]), word for word the inner error's.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum CellError {
    /// A parameter of the cell is outside its range: the [`ParamError`] names the field (e.g.
    /// `soil.stiffness_n_per_m`), the cell's value and the range expected (e.g. `a finite
    /// value > 0`).
    #[error(transparent)]
    Param(#[from] ParamError),
    /// The scenario with the cell's coordinates as overrides (an axis over a scenario key) does
    /// not read: the [`ScenarioError`] names the scenario, the key, the value and what was
    /// expected there.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
}

/// The quantities [`StandardBuilder`] can vary.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum AxisParam {
    /// Exciter frequency `f`, Hz.
    FreqHz,
    /// Static load `m_a`, kg.
    AddedMassKg,
    /// Static load as a hold-down force `m_a g`, N.
    HoldDownForceN,
    /// Soil stiffness `k_e`, N/m; `k_p` keeps its ratio to `k_e` and `c_e ∝ √k_e` (cone model).
    SoilStiffness,
    /// Soil stiffness `k_e`, N/m, alone (`k_p`, `c_e` as in the base).
    SoilStiffnessOnly,
    /// Eccentricity `e`, m.
    EccentricityM,
}

impl AxisParam {
    /// The scenario keys the axis sets in each cell, in the keys of
    /// [`ParamError::field`](crate::ParamError) (`exciter.freq_hz`, ...).
    ///
    /// ```
    /// use compactor_core::map::AxisParam;
    /// assert_eq!(AxisParam::HoldDownForceN.fields(), ["load.added_mass_kg"]);
    /// assert_eq!(AxisParam::SoilStiffness.fields().len(), 3);
    /// ```
    pub fn fields(self) -> &'static [&'static str] {
        match self {
            AxisParam::FreqHz => &["exciter.freq_hz"],
            AxisParam::AddedMassKg | AxisParam::HoldDownForceN => &["load.added_mass_kg"],
            AxisParam::SoilStiffness => &[
                "soil.stiffness_n_per_m",
                "soil.plastic_stiffness_n_per_m",
                "soil.damping_ns_per_m",
            ],
            AxisParam::SoilStiffnessOnly => &["soil.stiffness_n_per_m"],
            AxisParam::EccentricityM => &["machine.eccentricity_m"],
        }
    }

    /// Machine name and unit.
    pub fn name_unit(self) -> (&'static str, &'static str) {
        match self {
            AxisParam::FreqHz => ("freq_hz", "Hz"),
            AxisParam::AddedMassKg => ("m_a_kg", "kg"),
            AxisParam::HoldDownForceN => ("hold_down_n", "N"),
            AxisParam::SoilStiffness | AxisParam::SoilStiffnessOnly => ("k_e_n_per_m", "N/m"),
            AxisParam::EccentricityM => ("e_m", "m"),
        }
    }

    /// The unit-slip hint ([`ModelParams::suspect_units`]) that `value` on this axis raises on
    /// the fields the axis sets ([`fields`](Self::fields)), from the base `base`; `None` when the
    /// value looks right there (a hint on another field is the scenario's, not the axis's).
    /// For [`HoldDownForceN`](Self::HoldDownForceN) the hint is of the mass `value / g`; a
    /// front end that words it as a force has the bound in [`HOLD_DOWN_BOUND`].
    ///
    /// ```
    /// use compactor_core::map::AxisParam;
    /// use compactor_core::Scenario;
    /// let base = Scenario::bundled("frame1").unwrap().params;
    /// assert!(AxisParam::FreqHz.suspect_unit(&base, 45.0).is_none());
    /// let h = AxisParam::FreqHz.suspect_unit(&base, 300.0).unwrap();
    /// assert_eq!(h.field, "exciter.freq_hz");
    /// let h = AxisParam::HoldDownForceN.suspect_unit(&base, 2e6).unwrap();
    /// assert_eq!(h.field, "load.added_mass_kg");
    /// ```
    pub fn suspect_unit(self, base: &ModelParams, value: f64) -> Option<ParamError> {
        let mut p = *base;
        self.apply(base, &mut p, value);
        p.suspect_units()
            .into_iter()
            .find(|h| self.fields().contains(&h.field.as_str()))
    }

    /// Applies `value` to `p` (from the base `base`).
    pub fn apply(self, base: &ModelParams, p: &mut ModelParams, value: f64) {
        match self {
            AxisParam::FreqHz => p.exciter.freq_hz = value,
            AxisParam::AddedMassKg => p.load.added_mass_kg = value,
            AxisParam::HoldDownForceN => p.load.added_mass_kg = value / GRAVITY_M_S2,
            AxisParam::SoilStiffness => {
                let k0 = base.soil.stiffness_n_per_m;
                p.soil.stiffness_n_per_m = value;
                p.soil.damping_ns_per_m = scale_damping(base.soil.damping_ns_per_m, k0, value);
                p.soil.plastic_stiffness_n_per_m = base
                    .soil
                    .plastic_stiffness_n_per_m
                    .map(|kp| kp * value / k0);
            }
            AxisParam::SoilStiffnessOnly => p.soil.stiffness_n_per_m = value,
            AxisParam::EccentricityM => p.machine.eccentricity_m = value,
        }
    }
}

/// A base parameter set with one [`AxisParam`] per axis.
#[derive(Debug, Clone)]
pub struct StandardBuilder {
    /// The scenario's parameters.
    pub base: ModelParams,
    /// What each axis varies.
    pub params: Vec<AxisParam>,
}

impl CellBuilder for StandardBuilder {
    fn params(&self, coords: &[f64]) -> Result<ModelParams, CellError> {
        let mut p = self.base;
        for (a, &v) in self.params.iter().zip(coords) {
            a.apply(&self.base, &mut p, v);
        }
        p.validate()?;
        Ok(p)
    }
}
