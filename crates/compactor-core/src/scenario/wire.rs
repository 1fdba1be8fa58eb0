//! The wire structs a scenario's TOML is read into (`deny_unknown_fields`, so a typo names its
//! key) and their conversion into the validated [`Scenario`].

use serde::Deserialize;

use super::rocking::{ModelKind, WireRocking};
use super::{Scenario, ScenarioError};
use crate::scenario::cone::{scale_damping, ConeSoil};
use crate::scenario::params::{Exciter, Load, LoadMode, Machine, ModelParams, ParamError, Soil};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct Wire {
    name: String,
    #[serde(default)]
    description: String,
    #[serde(default)]
    source: String,
    fit_reproduced: Option<bool>,
    machine: Machine,
    exciter: WireExciter,
    #[serde(default)]
    load: WireLoad,
    soil: Option<WireSoil>,
    #[serde(default)]
    model: ModelKind,
    #[serde(default)]
    rocking: WireRocking,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct WireExciter {
    freq_hz: f64,
    #[serde(default)]
    phase_deg: f64,
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct WireLoad {
    #[serde(default)]
    added_mass_kg: f64,
    #[serde(default)]
    mode: LoadMode,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct WireSoil {
    stiffness_n_per_m: Option<f64>,
    damping_ns_per_m: Option<f64>,
    cone: Option<ConeSoil>,
    plastic_stiffness_n_per_m: Option<f64>,
    #[serde(default)]
    note: String,
}

impl Wire {
    /// The scenario; `soil_overridden`: k_e or c_e of a cone soil come from overrides (the file
    /// gives the cone only), so they replace the cone's values: the other one follows the
    /// cone's, c_e as `sqrt(k_e)` ([`scale_damping`], as a map's soil-stiffness axis), and the
    /// soil is no longer the cone's.
    pub(super) fn into_scenario(
        self,
        origin: &str,
        soil_overridden: bool,
    ) -> Result<Scenario, ScenarioError> {
        let soil_err = |message: &str| ScenarioError::Soil {
            origin: origin.to_string(),
            line: None,
            message: message.to_string(),
        };
        let invalid = |source: ParamError| ScenarioError::Invalid {
            origin: origin.to_string(),
            line: None,
            set_by: None,
            source,
        };
        let ws = self.soil.ok_or_else(|| {
            soil_err("missing: give stiffness_n_per_m and damping_ns_per_m, or a [soil.cone] table, and plastic_stiffness_n_per_m (a number in N/m, or inf for elastic soil)")
        })?;
        let _ = ws.note;
        let (k_e, c_e, cone) = match (ws.stiffness_n_per_m, ws.damping_ns_per_m, ws.cone) {
            (Some(k), Some(c), None) => (k, c, None),
            (None, None, Some(cone)) => {
                cone.validate().map_err(invalid)?;
                let s = cone.stiffness();
                (s.stiffness_n_per_m, s.damping_ns_per_m, Some(cone))
            }
            (k, c, Some(cone)) if soil_overridden => {
                cone.validate().map_err(invalid)?;
                let s = cone.stiffness();
                let k = k.unwrap_or(s.stiffness_n_per_m);
                let c = c.unwrap_or_else(|| {
                    scale_damping(s.damping_ns_per_m, s.stiffness_n_per_m, k)
                });
                (k, c, None)
            }
            (k, c, Some(_)) => {
                let given = match (k, c) {
                    (Some(_), Some(_)) => "stiffness_n_per_m (k_e) and damping_ns_per_m (c_e)",
                    (Some(_), None) => "stiffness_n_per_m (k_e)",
                    _ => "damping_ns_per_m (c_e)",
                };
                return Err(soil_err(&format!(
                    "gives {given} beside a [soil.cone] table: give the soil either directly \
                     (stiffness_n_per_m and damping_ns_per_m) or through the cone model, not both \
                     (to change a cone soil's stiffness, set soil.cone.shear_modulus_pa)"
                )));
            }
            _ => {
                return Err(soil_err(
                    "give both stiffness_n_per_m (k_e, N/m) and damping_ns_per_m (c_e, N s/m), or a [soil.cone] table",
                ))
            }
        };
        let k_p = match ws.plastic_stiffness_n_per_m {
            None => {
                return Err(soil_err(
                    "missing plastic_stiffness_n_per_m (k_p in N/m; write inf for a purely elastic soil)",
                ))
            }
            Some(v) if v == f64::INFINITY => None,
            Some(v) => Some(v),
        };
        let params = ModelParams {
            machine: self.machine,
            soil: Soil {
                stiffness_n_per_m: k_e,
                damping_ns_per_m: c_e,
                plastic_stiffness_n_per_m: k_p,
            },
            load: Load {
                added_mass_kg: self.load.added_mass_kg,
                mode: self.load.mode,
            },
            exciter: Exciter {
                freq_hz: self.exciter.freq_hz,
                phase_rad: self.exciter.phase_deg.to_radians(),
            },
        };
        params.validate().map_err(invalid)?;
        let rocking = self.rocking.into_spec(origin)?;
        Ok(Scenario {
            model: self.model,
            rocking,
            name: self.name,
            description: self.description,
            source: self.source,
            fit_reproduced: self.fit_reproduced,
            cone,
            params,
            tree: None,
            origin: origin.to_string(),
        })
    }
}
