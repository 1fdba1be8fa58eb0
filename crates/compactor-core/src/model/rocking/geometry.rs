//! [`RockingGeometry`]: where the rocking plate's forces act and how it resists pitch, and the
//! exciter's sense of rotation. None of it is in the source paper.

use serde::{Deserialize, Serialize};

use crate::params::{check, positive, ParamError};

/// The exciter's sense of rotation, MODEL.md's `s`: the sign of the horizontal force
/// `F_h = s m_e e θ² cos(θt + φ0)`. Read as `"normal"` or `"reversed"`, or as `s` itself (`1`
/// or `-1`), so that a map axis over numbers can vary it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase", try_from = "SenseText")]
pub enum RotationSense {
    /// `s = +1`: frames 1 and 2.
    #[default]
    Normal,
    /// `s = -1`: reversed, as on site in frame 3.
    Reversed,
}

/// A sense of rotation as a scenario writes it: its name or its sign.
#[derive(Deserialize)]
#[serde(untagged)]
enum SenseText {
    Name(String),
    Sign(f64),
    /// Anything else (a boolean, a table), refused with the values expected rather than
    /// serde's "did not match any variant".
    Other(serde::de::IgnoredAny),
}

impl TryFrom<SenseText> for RotationSense {
    type Error = String;

    fn try_from(v: SenseText) -> Result<Self, String> {
        match v {
            SenseText::Name(n) if n == "normal" => Ok(RotationSense::Normal),
            SenseText::Name(n) if n == "reversed" => Ok(RotationSense::Reversed),
            SenseText::Sign(1.0) => Ok(RotationSense::Normal),
            SenseText::Sign(-1.0) => Ok(RotationSense::Reversed),
            SenseText::Name(n) => Err(format!(
                "unknown sense of rotation `{n}`, expected `normal` or `reversed` (or 1, -1)"
            )),
            SenseText::Sign(s) => Err(format!(
                "sense of rotation {s}, expected 1 (normal) or -1 (reversed)"
            )),
            SenseText::Other(_) => {
                Err("sense of rotation: expected `normal` or `reversed` (or 1, -1)".to_string())
            }
        }
    }
}

impl RotationSense {
    /// `s`: `+1` or `-1`.
    pub fn sign(self) -> f64 {
        match self {
            RotationSense::Normal => 1.0,
            RotationSense::Reversed => -1.0,
        }
    }
}

/// Where the rocking plate's forces act and how it resists pitch. None of it is in the source
/// paper: every default is MODEL.md's, **assumed** by this project (chosen for the slight tilt
/// the paper reports in frame 1), and outputs that use them say so.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RockingGeometry {
    /// Contact length `L`, m: the soil acts at the edges `x = ±L/2`. Default 0.75 (assumed:
    /// 0.40 m² of contact at the WBB 530's 0.53 m width).
    pub contact_length_m: f64,
    /// Pitch inertia `J_b` of plate and exciter about their mass centre, kg m². Default 14
    /// (assumed: `m_b L² / 12`).
    pub plate_pitch_inertia_kg_m2: f64,
    /// Pitch inertia `J_f` of frame and hold-down about their mass centre, kg m². Default 26
    /// (assumed).
    pub frame_pitch_inertia_kg_m2: f64,
    /// Buffer arm `a_r`, m: the buffers act at `x = ±a_r`, each with half of `k_r` and `c_r`.
    /// Default 0.30 (assumed).
    pub buffer_arm_m: f64,
    /// `x_e`, m: the exciter axis ahead of the plate's mass centre. Default 0.01 (assumed).
    pub exciter_ahead_m: f64,
    /// `h_e`, m: the exciter axis above the plate's mass centre. Default 0.02 (assumed).
    pub exciter_above_m: f64,
    /// Sense of rotation `s`. Default normal (`+1`; frame 3 ran reversed on site).
    pub sense: RotationSense,
}

impl Default for RockingGeometry {
    fn default() -> Self {
        Self {
            contact_length_m: 0.75,
            plate_pitch_inertia_kg_m2: 14.0,
            frame_pitch_inertia_kg_m2: 26.0,
            buffer_arm_m: 0.30,
            exciter_ahead_m: 0.01,
            exciter_above_m: 0.02,
            sense: RotationSense::Normal,
        }
    }
}

impl RockingGeometry {
    /// What every output that uses a default value must say about it.
    pub const ASSUMED: &'static str =
        "rocking geometry assumed (MODEL.md's defaults, ours: not in the source paper)";

    /// This geometry with the exciter on the plate's mass centre (`x_e = h_e = 0`): nothing
    /// excites pitch, and the model is the vertical one.
    pub fn centred(self) -> Self {
        Self {
            exciter_ahead_m: 0.0,
            exciter_above_m: 0.0,
            ..self
        }
    }

    /// Checks every field; the error names it (`rocking.<field>`) and what was expected.
    pub(crate) fn validate(&self) -> Result<(), ParamError> {
        positive("rocking.contact_length_m", self.contact_length_m)?;
        positive(
            "rocking.plate_pitch_inertia_kg_m2",
            self.plate_pitch_inertia_kg_m2,
        )?;
        positive(
            "rocking.frame_pitch_inertia_kg_m2",
            self.frame_pitch_inertia_kg_m2,
        )?;
        positive("rocking.buffer_arm_m", self.buffer_arm_m)?;
        let lever = |field: &str, v: f64| {
            check(
                field,
                v,
                v.abs() < 1.0,
                "a finite lever arm below 1 m in size (is it in mm?)",
            )
        };
        lever("rocking.exciter_ahead_m", self.exciter_ahead_m)?;
        lever("rocking.exciter_above_m", self.exciter_above_m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::rocking::RockingRun;
    use crate::ode::Tolerances;

    /// Each field out of range is refused with its name and what was expected, by `validate`
    /// and by a run, before anything is integrated; MODEL.md's defaults pass.
    #[test]
    fn a_geometry_out_of_range_is_refused_by_its_name() {
        assert!(RockingGeometry::default().validate().is_ok());
        let d = RockingGeometry::default();
        let cases = [
            (
                RockingGeometry {
                    contact_length_m: 0.0,
                    ..d
                },
                "rocking.contact_length_m",
                "> 0",
            ),
            (
                RockingGeometry {
                    plate_pitch_inertia_kg_m2: -14.0,
                    ..d
                },
                "rocking.plate_pitch_inertia_kg_m2",
                "> 0",
            ),
            (
                RockingGeometry {
                    frame_pitch_inertia_kg_m2: f64::NAN,
                    ..d
                },
                "rocking.frame_pitch_inertia_kg_m2",
                "> 0",
            ),
            (
                RockingGeometry {
                    buffer_arm_m: f64::INFINITY,
                    ..d
                },
                "rocking.buffer_arm_m",
                "finite",
            ),
            (
                RockingGeometry {
                    exciter_ahead_m: 10.0,
                    ..d
                },
                "rocking.exciter_ahead_m",
                "mm",
            ),
            (
                RockingGeometry {
                    exciter_above_m: f64::NAN,
                    ..d
                },
                "rocking.exciter_above_m",
                "finite",
            ),
        ];
        let p = crate::Scenario::bundled("frame1").unwrap().params;
        for (g, field, expected) in cases {
            let e = g.validate().unwrap_err();
            assert_eq!(e.field, field);
            assert!(e.expected.contains(expected), "{e}");
            let e = RockingRun::rocking(&p, &g, Tolerances::default()).unwrap_err();
            assert!(e.to_string().contains(field), "{e}");
        }
        // A lever arm behind or below the mass centre is a geometry, not an error.
        let behind = RockingGeometry {
            exciter_ahead_m: -0.05,
            exciter_above_m: -0.01,
            ..d
        };
        assert!(behind.validate().is_ok());
    }
}
