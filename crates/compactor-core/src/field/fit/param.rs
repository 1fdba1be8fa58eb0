//! [`FitParam`]: what a fit can identify, and how each parameter is represented in the
//! iteration (a logarithm, units of 100 kg, radians).

use serde::Serialize;

use crate::model::rocking::RockingGeometry;
use crate::names::stable_names;
use crate::scenario::params::ModelParams;

/// A parameter [`fit`](super::fit) can identify.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FitParam {
    /// Soil stiffness `k_e`, N/m.
    SoilStiffness,
    /// Soil damping `c_e`, N s/m.
    SoilDamping,
    /// Plastic spring `k_p`, N/m (must be finite in the start).
    PlasticStiffness,
    /// Static load `m_a`, kg.
    AddedMass,
    /// Offset added to the measured exciter angle, rad.
    PhaseOffset,
    /// The exciter's lever arm ahead of the plate's mass centre `x_e`, m (rocking model only).
    ExciterAhead,
    /// The exciter's lever arm above the plate's mass centre `h_e`, m (rocking model only).
    ExciterAbove,
}

// `FromStr` also takes `phase` for the offset.
stable_names!(FitParam, "fit parameter", {
    SoilStiffness => "k_e",
    SoilDamping => "c_e",
    PlasticStiffness => "k_p",
    AddedMass => "m_a",
    PhaseOffset => "phase_offset" | "phase",
    ExciterAhead => "x_e",
    ExciterAbove => "h_e",
});

/// How a parameter is represented in the iteration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Scale {
    Log,
    Linear(f64),
}

impl FitParam {
    /// The three soil parameters, the default.
    pub const SOIL: [FitParam; 3] = [
        FitParam::SoilStiffness,
        FitParam::SoilDamping,
        FitParam::PlasticStiffness,
    ];

    /// The exciter's two lever arms, fitted from the pitch on the rocking model.
    pub const LEVER_ARMS: [FitParam; 2] = [FitParam::ExciterAhead, FitParam::ExciterAbove];

    /// True for a parameter of the rocking model's geometry.
    pub fn is_geometry(self) -> bool {
        matches!(self, FitParam::ExciterAhead | FitParam::ExciterAbove)
    }

    /// Short name (`k_e`, `c_e`, `k_p`, `m_a`, `phase_offset`, `x_e`, `h_e`), as `Display`
    /// writes it; for the `&'static str` of [`Estimate::name`](super::Estimate).
    pub(crate) fn name(self) -> &'static str {
        self.stable_name()
    }

    /// Unit of the value.
    pub(crate) fn unit(self) -> &'static str {
        match self {
            FitParam::SoilStiffness | FitParam::PlasticStiffness => "N/m",
            FitParam::SoilDamping => "N s/m",
            FitParam::AddedMass => "kg",
            FitParam::PhaseOffset => "rad",
            FitParam::ExciterAhead | FitParam::ExciterAbove => "m",
        }
    }

    pub(super) fn scale(self) -> Scale {
        match self {
            FitParam::SoilStiffness | FitParam::SoilDamping | FitParam::PlasticStiffness => {
                Scale::Log
            }
            FitParam::AddedMass => Scale::Linear(100.0),
            FitParam::PhaseOffset => Scale::Linear(1.0),
            // Centimetres: a step of one is a large change of the pitch.
            FitParam::ExciterAhead | FitParam::ExciterAbove => Scale::Linear(0.01),
        }
    }

    pub(super) fn get(self, p: &ModelParams, g: &RockingGeometry, offset_rad: f64) -> f64 {
        match self {
            FitParam::ExciterAhead => g.exciter_ahead_m,
            FitParam::ExciterAbove => g.exciter_above_m,
            FitParam::SoilStiffness => p.soil.stiffness_n_per_m,
            FitParam::SoilDamping => p.soil.damping_ns_per_m,
            FitParam::PlasticStiffness => p.soil.plastic_stiffness_n_per_m.unwrap_or(f64::INFINITY),
            FitParam::AddedMass => p.load.added_mass_kg,
            FitParam::PhaseOffset => offset_rad,
        }
    }

    pub(super) fn set(
        self,
        p: &mut ModelParams,
        g: &mut RockingGeometry,
        offset_rad: &mut f64,
        v: f64,
    ) {
        match self {
            FitParam::ExciterAhead => g.exciter_ahead_m = v,
            FitParam::ExciterAbove => g.exciter_above_m = v,
            FitParam::SoilStiffness => p.soil.stiffness_n_per_m = v,
            FitParam::SoilDamping => p.soil.damping_ns_per_m = v,
            FitParam::PlasticStiffness => p.soil.plastic_stiffness_n_per_m = Some(v),
            FitParam::AddedMass => p.load.added_mass_kg = v,
            FitParam::PhaseOffset => *offset_rad = v,
        }
    }

    pub(super) fn to_x(self, v: f64) -> f64 {
        match self.scale() {
            Scale::Log => v.ln(),
            Scale::Linear(s) => v / s,
        }
    }

    pub(super) fn value_of(self, x: f64) -> f64 {
        match self.scale() {
            Scale::Log => x.exp(),
            Scale::Linear(s) => x * s,
        }
    }
}
