//! What a map varies: its axes ([`Axis`], [`AxisParam`]) and the seam that turns a cell's
//! coordinates into model parameters ([`CellBuilder`], [`StandardBuilder`],
//! [`ScenarioBuilder`], [`CellError`]).

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::model::rocking::RockingGeometry;
#[cfg(doc)]
use crate::modes::SteadyState;
use crate::scenario::cone::scale_damping;
#[cfg(doc)]
use crate::scenario::params::HOLD_DOWN_BOUND;
use crate::scenario::params::{ModelParams, ParamError, GRAVITY_M_S2};
use crate::scenario::rocking::ModelKind;
use crate::scenario::{resolve_key, Scenario, ScenarioError};

/// One axis of a map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axis {
    /// Machine name, e.g. `freq_hz`.
    pub name: String,
    /// Unit symbol.
    pub unit: String,
    /// The values, in map order.
    pub values: Vec<f64>,
}

/// An axis that cannot be mapped ([`Axis::validate`]).
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum AxisError {
    /// No values, or more than [`MAX_AXIS_VALUES`](super::MAX_AXIS_VALUES).
    #[error(
        "axis `{name}`: {count} values: expected 1 to {}",
        super::MAX_AXIS_VALUES
    )]
    Count {
        /// The axis.
        name: String,
        /// How many values it has.
        count: usize,
    },
    /// A value that is NaN or infinite.
    #[error("axis `{name}`: value {value:?} (number {}): expected a finite number", .index + 1)]
    NotFinite {
        /// The axis.
        name: String,
        /// Its place, 0-based.
        index: usize,
        /// The value.
        value: f64,
    },
}

impl Axis {
    /// Checks the axis holds 1 to [`MAX_AXIS_VALUES`](super::MAX_AXIS_VALUES) values, all
    /// finite (a map's coordinates are written as numbers, and a cell of NaN has no model).
    pub fn validate(&self) -> Result<(), AxisError> {
        let count = self.values.len();
        if count == 0 || count > super::MAX_AXIS_VALUES {
            return Err(AxisError::Count {
                name: self.name.clone(),
                count,
            });
        }
        match self.values.iter().position(|v| !v.is_finite()) {
            Some(index) => Err(AxisError::NotFinite {
                name: self.name.clone(),
                index,
                value: self.values[index],
            }),
            None => Ok(()),
        }
    }
}

/// Turns a cell's coordinates (one per axis) into model parameters.
pub trait CellBuilder: Sync {
    /// The parameters of the cell at `coords`, or why there are none.
    fn params(&self, coords: &[f64]) -> Result<ModelParams, CellError>;

    /// The parameters of the cell at `coords` and, where its cells run the rocking model, its
    /// geometry (`None`, the default: the vertical model).
    fn cell(&self, coords: &[f64]) -> Result<(ModelParams, Option<RockingGeometry>), CellError> {
        Ok((self.params(coords)?, None))
    }
}

/// Why a map cell has no parameters ([`CellBuilder::params`]). The map goes on: the cell is a
/// [`CellFailure::Params`](super::CellFailure::Params), its row's `error` word for word the
/// inner error's.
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
    /// An axis over a scenario key ([`AxisParam::Key`]) in a builder of parameters alone
    /// ([`StandardBuilder`]): only a [`ScenarioBuilder`] has the scenario to set it in.
    #[error(
        "the axis over the scenario key `{key}` needs the scenario (map::ScenarioBuilder), not \
         its parameters alone (map::StandardBuilder)"
    )]
    KeyWithoutScenario {
        /// The key.
        key: String,
    },
}

/// The quantities a map can vary: the standard ones on the parameters ([`StandardBuilder`]),
/// any scenario key on the scenario ([`ScenarioBuilder`]).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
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
    /// Any scenario key (dotted, or a paper symbol: [`Scenario::with`]), set in the scenario
    /// for each cell, so it is checked as the file is and derived values follow (a cone soil's
    /// `soil.cone.shear_modulus_pa` moves `k_e` and `c_e`).
    Key {
        /// The key as given, e.g. `m_f` or `soil.cone.shear_modulus_pa`.
        key: String,
        /// Its unit symbol (may be empty).
        unit: String,
    },
}

impl AxisParam {
    /// The scenario keys the axis sets in each cell, in the keys of
    /// [`ParamError::field`](crate::ParamError) (`exciter.freq_hz`, ...).
    ///
    /// ```
    /// use compactor_core::map::AxisParam;
    /// assert_eq!(AxisParam::HoldDownForceN.fields(), ["load.added_mass_kg"]);
    /// assert_eq!(AxisParam::SoilStiffness.fields().len(), 3);
    /// let m_f = AxisParam::Key { key: "m_f".into(), unit: "kg".into() };
    /// assert_eq!(m_f.fields(), ["machine.frame_mass_kg"]);
    /// ```
    pub fn fields(&self) -> Vec<&str> {
        match self {
            AxisParam::FreqHz => vec!["exciter.freq_hz"],
            AxisParam::AddedMassKg | AxisParam::HoldDownForceN => vec!["load.added_mass_kg"],
            AxisParam::SoilStiffness => vec![
                "soil.stiffness_n_per_m",
                "soil.plastic_stiffness_n_per_m",
                "soil.damping_ns_per_m",
            ],
            AxisParam::SoilStiffnessOnly => vec!["soil.stiffness_n_per_m"],
            AxisParam::EccentricityM => vec!["machine.eccentricity_m"],
            AxisParam::Key { key, .. } => vec![resolve_key(key)],
        }
    }

    /// Machine name and unit (a key axis: its key as given and its unit).
    pub fn name_unit(&self) -> (&str, &str) {
        match self {
            AxisParam::FreqHz => ("freq_hz", "Hz"),
            AxisParam::AddedMassKg => ("m_a_kg", "kg"),
            AxisParam::HoldDownForceN => ("hold_down_n", "N"),
            AxisParam::SoilStiffness | AxisParam::SoilStiffnessOnly => ("k_e_n_per_m", "N/m"),
            AxisParam::EccentricityM => ("e_m", "m"),
            AxisParam::Key { key, unit } => (key, unit),
        }
    }

    /// The scenario key of a [`Key`](Self::Key) axis; `None` for a standard one.
    pub fn key(&self) -> Option<&str> {
        match self {
            AxisParam::Key { key, .. } => Some(key),
            _ => None,
        }
    }

    /// The unit-slip hint ([`ModelParams::suspect_units`]) that `value` on this axis raises on
    /// the fields the axis sets ([`fields`](Self::fields)), from the base `base`; `None` when the
    /// value looks right there (a hint on another field is the scenario's, not the axis's).
    /// For [`HoldDownForceN`](Self::HoldDownForceN) the hint is of the mass `value / g`; a
    /// front end that words it as a force has the bound in [`HOLD_DOWN_BOUND`]. A key axis
    /// has no hint here: [`ScenarioBuilder::suspect_unit`] sets it in the scenario.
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
    pub fn suspect_unit(&self, base: &ModelParams, value: f64) -> Option<ParamError> {
        if self.key().is_some() {
            return None;
        }
        let mut p = *base;
        self.apply(base, &mut p, value);
        p.suspect_units()
            .into_iter()
            .find(|h| self.fields().contains(&h.field.as_str()))
    }

    /// Applies `value` to `p` (from the base `base`); a [`Key`](Self::Key) axis changes
    /// nothing here, it is set in the scenario ([`ScenarioBuilder`]).
    pub fn apply(&self, base: &ModelParams, p: &mut ModelParams, value: f64) {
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
            AxisParam::Key { .. } => {}
        }
    }
}

/// A base parameter set with one [`AxisParam`] per axis (the standard ones: a key axis needs
/// a [`ScenarioBuilder`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StandardBuilder {
    /// The scenario's parameters.
    pub base: ModelParams,
    /// What each axis varies.
    pub params: Vec<AxisParam>,
}

impl CellBuilder for StandardBuilder {
    fn params(&self, coords: &[f64]) -> Result<ModelParams, CellError> {
        if let Some(key) = self.params.iter().find_map(AxisParam::key) {
            return Err(CellError::KeyWithoutScenario {
                key: key.to_string(),
            });
        }
        standard_params(&self.base, &self.params, coords)
    }
}

/// `base` with the standard axes' values applied (key axes skipped), validated.
fn standard_params(
    base: &ModelParams,
    params: &[AxisParam],
    coords: &[f64],
) -> Result<ModelParams, CellError> {
    let mut p = *base;
    for (a, &v) in params.iter().zip(coords) {
        a.apply(base, &mut p, v);
    }
    p.validate()?;
    Ok(p)
}

/// A scenario with one [`AxisParam`] per axis, key axes among them: a cell's keys are set in
/// the scenario ([`Scenario::with`], its tree, nothing parsed), then the standard axes on its
/// parameters.
///
/// ```
/// use compactor_core::map::{AxisParam, CellBuilder, ScenarioBuilder};
/// use compactor_core::Scenario;
/// let b = ScenarioBuilder {
///     scenario: Scenario::bundled("frame1")?,
///     params: vec![AxisParam::FreqHz, AxisParam::Key { key: "m_f".into(), unit: "kg".into() }],
/// };
/// let p = b.params(&[40.0, 300.0]).unwrap();
/// assert_eq!((p.exciter.freq_hz, p.machine.frame_mass_kg), (40.0, 300.0));
/// # Ok::<(), compactor_core::ScenarioError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioBuilder {
    /// The scenario every cell starts from.
    pub scenario: Scenario,
    /// What each axis varies.
    pub params: Vec<AxisParam>,
}

impl ScenarioBuilder {
    /// The scenario with the key axes' values of `coords` set ([`Scenario::with`]).
    fn keyed(&self, coords: &[f64]) -> Result<Option<Scenario>, ScenarioError> {
        let keyed: Vec<(&str, f64)> = self
            .params
            .iter()
            .zip(coords)
            .filter_map(|(a, &v)| a.key().map(|k| (k, v)))
            .collect();
        if keyed.is_empty() {
            return Ok(None);
        }
        self.scenario.with(keyed).map(Some)
    }

    /// The unit-slip hint ([`ModelParams::suspect_units`]) that `value` on axis `axis` raises
    /// where the scenario alone raises none (for a standard axis, on the fields it sets:
    /// [`AxisParam::suspect_unit`]); `None` when the value looks right or does not read.
    pub fn suspect_unit(&self, axis: usize, value: f64) -> Option<ParamError> {
        let a = self.params.get(axis)?;
        let Some(key) = a.key() else {
            return a.suspect_unit(&self.scenario.params, value);
        };
        let own: Vec<String> = self
            .scenario
            .suspect_units()
            .into_iter()
            .map(|h| h.field)
            .collect();
        self.scenario
            .with([(key, value)])
            .ok()?
            .suspect_units()
            .into_iter()
            .find(|h| !own.contains(&h.field))
    }
}

impl CellBuilder for ScenarioBuilder {
    fn params(&self, coords: &[f64]) -> Result<ModelParams, CellError> {
        Ok(self.cell(coords)?.0)
    }

    /// The scenario's model: the rocking plate's geometry (an axis may set one of its keys)
    /// where the scenario runs the rocking model.
    fn cell(&self, coords: &[f64]) -> Result<(ModelParams, Option<RockingGeometry>), CellError> {
        let keyed = self.keyed(coords)?;
        let s = keyed.as_ref().unwrap_or(&self.scenario);
        let params = standard_params(&s.params, &self.params, coords)?;
        let geometry = (s.model == ModelKind::Rocking).then_some(s.rocking.geometry);
        Ok((params, geometry))
    }
}
