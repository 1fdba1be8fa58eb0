//! The layout's wire format: the TOML as read, before it is checked.

use serde::{Deserialize, Deserializer};

use super::*;

/// `"auto"` or a number.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(super) enum AutoOr {
    #[default]
    Auto,
    Value(f64),
}

impl<'de> Deserialize<'de> for AutoOr {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl serde::de::Visitor<'_> for V {
            type Value = AutoOr;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("\"auto\" or a number")
            }
            fn visit_str<E: serde::de::Error>(self, s: &str) -> Result<AutoOr, E> {
                if s == "auto" {
                    Ok(AutoOr::Auto)
                } else {
                    Err(E::custom(format!(
                        "invalid value `{s}`, expected \"auto\" or a number"
                    )))
                }
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<AutoOr, E> {
                Ok(AutoOr::Value(v))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<AutoOr, E> {
                Ok(AutoOr::Value(v as f64))
            }
        }
        d.deserialize_any(V)
    }
}

pub(super) fn one() -> f64 {
    1.0
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct Wire {
    #[serde(default)]
    pub(super) description: String,
    pub(super) source: SourceKind,
    pub(super) csv: Option<WireCsv>,
    pub(super) machine: WireMachine,
    #[serde(default)]
    pub(super) accelerometer: Vec<WireAccelerometer>,
    pub(super) proximity: WireProximity,
    pub(super) load_cell: Option<WireChannel>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct WireCsv {
    pub(super) delimiter: Option<String>,
    pub(super) decimal: Option<String>,
    pub(super) header_row: Option<usize>,
    pub(super) units_row: Option<usize>,
    pub(super) time_column: Option<String>,
    pub(super) time_unit: Option<Unit>,
    pub(super) sample_rate_hz: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct WireMachine {
    pub(super) scenario: Option<String>,
    pub(super) frame_mass_kg: Option<f64>,
    pub(super) plate_mass_kg: Option<f64>,
    pub(super) eccentric_mass_kg: Option<f64>,
    pub(super) eccentricity_m: Option<f64>,
    pub(super) buffer_stiffness_n_per_m: Option<f64>,
    pub(super) buffer_damping_ns_per_m: Option<f64>,
    pub(super) added_mass_kg: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct WireChannel {
    pub(super) column: Option<String>,
    pub(super) topic: Option<String>,
    pub(super) field: Option<String>,
    pub(super) time: Option<String>,
    pub(super) unit: Option<Unit>,
    #[serde(default = "one")]
    pub(super) scale: f64,
    #[serde(default = "one")]
    pub(super) sign: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct WireAccelerometer {
    pub(super) name: String,
    pub(super) part: Part,
    pub(super) x_m: f64,
    #[serde(default)]
    pub(super) y_m: f64,
    pub(super) vertical: WireChannel,
    pub(super) longitudinal: Option<WireChannel>,
    pub(super) range_g: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct WireProximity {
    #[serde(default = "auto_rotation")]
    pub(super) rotation: RotationSetting,
    #[serde(default)]
    pub(super) threshold_v: AutoOr,
    #[serde(default)]
    pub(super) offset_deg: AutoOr,
    pub(super) sensors: Vec<WireProximitySensor>,
}

pub(super) fn auto_rotation() -> RotationSetting {
    RotationSetting::Auto
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct WireProximitySensor {
    pub(super) name: String,
    pub(super) angle_deg: f64,
    pub(super) column: Option<String>,
    pub(super) topic: Option<String>,
    pub(super) field: Option<String>,
    pub(super) time: Option<String>,
    pub(super) unit: Option<Unit>,
    #[serde(default = "one")]
    pub(super) scale: f64,
    #[serde(default = "one")]
    pub(super) sign: f64,
}
