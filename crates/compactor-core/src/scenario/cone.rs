//! Wolf's cone model: soil spring and dashpot of a rigid surface plate from soil properties.
//!
//! For a plate of area `A` (equivalent radius `r0 = sqrt(A/π)`) on a homogeneous half-space of
//! shear modulus `G`, Poisson's ratio `ν` and density `ρ` (Wolf 1994, vertical motion):
//!
//! - `k_e = 4 G r0 / (1 - ν)`
//! - `c_e = ρ c A` with `c = c_p` for `ν < 1/3` and `c = 2 c_s` for `1/3 <= ν < 1/2`,
//!   `c_s = sqrt(G/ρ)`, `c_p = c_s sqrt(2(1-ν)/(1-2ν))`.
//!
//! So `k_e ∝ G` and `c_e ∝ √G`: `scale_damping` keeps that relation when a map varies `k_e`.

use serde::{Deserialize, Serialize};

use crate::scenario::params::{check, positive, ParamError};

/// Shear moduli of granular soil lie well below this; a larger value is most likely a
/// Young's modulus or a modulus in the wrong unit. Pa.
pub(crate) const MAX_PLAUSIBLE_SHEAR_MODULUS_PA: f64 = 1.0e9;

/// Soil properties under a rigid plate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConeSoil {
    /// Shear modulus `G`, Pa (not Young's modulus `E = 2G(1+ν)`). Granular layers: 1e7–3e8.
    pub shear_modulus_pa: f64,
    /// Poisson's ratio `ν`, in [0, 0.5).
    pub poisson_ratio: f64,
    /// Density `ρ`, kg/m³. Granular layers: 1600–2300.
    pub density_kg_m3: f64,
    /// Contact area of the plate `A`, m².
    pub plate_area_m2: f64,
}

/// Spring and dashpot from the cone model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ConeStiffness {
    /// `k_e`, N/m.
    pub stiffness_n_per_m: f64,
    /// `c_e`, N s/m.
    pub damping_ns_per_m: f64,
}

impl ConeSoil {
    /// Checks ranges, including the Young's-for-shear-modulus mistake by its magnitude.
    pub(crate) fn validate(&self) -> Result<(), ParamError> {
        positive("soil.cone.shear_modulus_pa", self.shear_modulus_pa)?;
        check(
            "soil.cone.shear_modulus_pa",
            self.shear_modulus_pa,
            self.shear_modulus_pa <= MAX_PLAUSIBLE_SHEAR_MODULUS_PA,
            "a shear modulus G up to 1e9 Pa for soil; this looks like a Young's modulus \
             (G = E / (2 (1 + ν))) or a value in the wrong unit",
        )?;
        check(
            "soil.cone.shear_modulus_pa",
            self.shear_modulus_pa,
            self.shear_modulus_pa >= 1.0e5,
            "a shear modulus G of at least 1e5 Pa (is it in MPa? 1 MPa = 1e6 Pa)",
        )?;
        check(
            "soil.cone.poisson_ratio",
            self.poisson_ratio,
            (0.0..0.5).contains(&self.poisson_ratio),
            "a Poisson's ratio in [0, 0.5)",
        )?;
        check(
            "soil.cone.density_kg_m3",
            self.density_kg_m3,
            (500.0..=5000.0).contains(&self.density_kg_m3),
            "a density in [500, 5000] kg/m³ (is it in g/cm³ or t/m³?)",
        )?;
        check(
            "soil.cone.plate_area_m2",
            self.plate_area_m2,
            self.plate_area_m2 > 0.0 && self.plate_area_m2 <= 100.0,
            "a plate area in (0, 100] m² (is it in cm²?)",
        )
    }

    /// Shear-wave speed `c_s = sqrt(G/ρ)`, m/s.
    pub fn shear_wave_speed_m_s(&self) -> f64 {
        (self.shear_modulus_pa / self.density_kg_m3).sqrt()
    }

    /// The wave speed of the vertical cone: `c_p` for ν < 1/3, `2 c_s` above, m/s.
    pub fn cone_wave_speed_m_s(&self) -> f64 {
        let cs = self.shear_wave_speed_m_s();
        let nu = self.poisson_ratio;
        if nu < 1.0 / 3.0 {
            cs * (2.0 * (1.0 - nu) / (1.0 - 2.0 * nu)).sqrt()
        } else {
            2.0 * cs
        }
    }

    /// `k_e` and `c_e`. Call [`validate`](Self::validate) first for meaningful numbers.
    pub(crate) fn stiffness(&self) -> ConeStiffness {
        let r0 = (self.plate_area_m2 / std::f64::consts::PI).sqrt();
        ConeStiffness {
            stiffness_n_per_m: 4.0 * self.shear_modulus_pa * r0 / (1.0 - self.poisson_ratio),
            damping_ns_per_m: self.density_kg_m3 * self.cone_wave_speed_m_s() * self.plate_area_m2,
        }
    }
}

/// `c_e` for a new `k_e` under the cone model's `c_e ∝ √k_e` (same ν, ρ, A).
pub(crate) fn scale_damping(damping_ns_per_m: f64, old_k_n_per_m: f64, new_k_n_per_m: f64) -> f64 {
    damping_ns_per_m * (new_k_n_per_m / old_k_n_per_m).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn soil(g: f64, nu: f64) -> ConeSoil {
        ConeSoil {
            shear_modulus_pa: g,
            poisson_ratio: nu,
            density_kg_m3: 2000.0,
            plate_area_m2: std::f64::consts::PI, // r0 = 1 m
        }
    }

    #[test]
    fn closed_form_values() {
        // nu = 0.25 < 1/3: c_p = c_s sqrt(2 * 0.75 / 0.5) = c_s sqrt(3).
        let s = soil(5.0e7, 0.25).stiffness();
        assert_relative_eq!(
            s.stiffness_n_per_m,
            4.0 * 5.0e7 / 0.75,
            max_relative = 1e-14
        );
        let cs = (5.0e7f64 / 2000.0).sqrt();
        assert_relative_eq!(
            s.damping_ns_per_m,
            2000.0 * cs * 3f64.sqrt() * std::f64::consts::PI,
            max_relative = 1e-14
        );
        // nu = 0.4 >= 1/3: c = 2 c_s.
        let s = soil(5.0e7, 0.4).stiffness();
        assert_relative_eq!(
            s.damping_ns_per_m,
            2000.0 * 2.0 * cs * std::f64::consts::PI,
            max_relative = 1e-14
        );
    }

    #[test]
    fn stiffness_is_linear_and_damping_goes_with_root_of_g() {
        let a = soil(4.0e7, 0.3).stiffness();
        let b = soil(1.6e8, 0.3).stiffness();
        assert_relative_eq!(
            b.stiffness_n_per_m / a.stiffness_n_per_m,
            4.0,
            max_relative = 1e-13
        );
        assert_relative_eq!(
            scale_damping(a.damping_ns_per_m, a.stiffness_n_per_m, b.stiffness_n_per_m),
            b.damping_ns_per_m,
            max_relative = 1e-13
        );
    }

    #[test]
    fn young_modulus_for_shear_modulus_is_caught() {
        // Someone passes E = 3 GPa of a stiff gravel in GPa-as-Pa confusion.
        let err = soil(3.0e9, 0.3).validate().unwrap_err();
        assert_eq!(err.field, "soil.cone.shear_modulus_pa");
        assert!(err.expected.contains("Young"), "{err}");
        let err = soil(60.0, 0.3).validate().unwrap_err();
        assert!(err.expected.contains("MPa"), "{err}");
        assert!(soil(5.0e7, 0.5).validate().is_err());
    }
}
