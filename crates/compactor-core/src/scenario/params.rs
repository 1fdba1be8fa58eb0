//! Validated model parameters: machine, soil, static load and exciter.
//!
//! Every field carries its unit in its name. Construct them from a
//! [`Scenario`](crate::Scenario) or directly; [`ModelParams::validate`] checks
//! ranges and is called by the simulator before anything runs.

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Gravitational acceleration used throughout the model, m/s² (MODEL: `g = 9.81`).
pub const GRAVITY_M_S2: f64 = 9.81;

/// Most steps per exciter period the fastest time scale of the parameters may call for before
/// [`ModelParams::validate`] refuses them (see `check_time_scales`).
pub(crate) const MAX_STEPS_PER_PERIOD_ESTIMATE: f64 = 1e6;

/// The largest hold-down mass `m_a`, kg, that [`ModelParams::suspect_units`] takes for a
/// hold-down mass and not a unit slip (about 130 times the heaviest that is mapped).
pub(crate) const SUSPECT_ADDED_MASS_KG: f64 = 1e5;

/// That bound in words, as the hints say it.
pub const HOLD_DOWN_BOUND: &str = "a hold-down mass up to 100 000 kg";

/// The largest exciter phase `phase_deg` in magnitude, degrees, that
/// [`ModelParams::validate`] accepts. Any angle is reduced modulo 360, but nobody means a
/// phase of thousands of turns: a larger value is a slip, and from about 1e16 degrees on not
/// even the whole degrees survive the reduction (`phase_deg = 1e300` was taken as some angle).
pub(crate) const MAX_PHASE_DEG: f64 = 1e6;

/// A parameter outside its valid range.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{field} = {}: expected {expected}", shown(*.value))]
pub struct ParamError {
    /// Dotted path of the field, e.g. `soil.stiffness_n_per_m`.
    pub field: String,
    /// The offending value.
    pub value: f64,
    /// What was expected, e.g. `a finite value > 0`.
    pub expected: String,
}

/// `value` as an error says it: as written for everyday sizes, in powers of ten from 1e15 on
/// (`phase_deg = 1e300`, not 301 digits).
fn shown(value: f64) -> String {
    if value.abs() >= 1e15 && value.is_finite() {
        format!("{value:e}")
    } else {
        format!("{value}")
    }
}

pub(crate) fn check(field: &str, value: f64, ok: bool, expected: &str) -> Result<(), ParamError> {
    if ok && value.is_finite() {
        Ok(())
    } else {
        Err(ParamError {
            field: field.to_string(),
            value,
            expected: expected.to_string(),
        })
    }
}

pub(crate) fn positive(field: &str, value: f64) -> Result<(), ParamError> {
    check(field, value, value > 0.0, "a finite value > 0")
}

pub(crate) fn non_negative(field: &str, value: f64) -> Result<(), ParamError> {
    check(field, value, value >= 0.0, "a finite value >= 0")
}

/// The plate compactor: two masses coupled by rubber buffers, and the unbalance exciter.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Machine {
    /// Frame (upper mass) `m_f`, kg. WBB 530: 385.
    pub frame_mass_kg: f64,
    /// Base plate `m_b`, kg. WBB 530: 295.
    pub plate_mass_kg: f64,
    /// Eccentric (unbalance) mass `m_e`, kg; it moves with the plate. WBB 530: 20.
    pub eccentric_mass_kg: f64,
    /// Eccentricity `e` of the unbalance, m. WBB 530: 0.032.
    pub eccentricity_m: f64,
    /// Rubber buffers' total stiffness `k_r`, N/m. WBB 530: 2e6.
    pub buffer_stiffness_n_per_m: f64,
    /// Rubber buffers' total damping `c_r`, N s/m. WBB 530: 15000.
    pub buffer_damping_ns_per_m: f64,
}

impl Machine {
    /// The Wimmer WBB 530 of MODEL.md / Table 1.
    pub const WBB_530: Machine = Machine {
        frame_mass_kg: 385.0,
        plate_mass_kg: 295.0,
        eccentric_mass_kg: 20.0,
        eccentricity_m: 0.032,
        buffer_stiffness_n_per_m: 2.0e6,
        buffer_damping_ns_per_m: 15_000.0,
    };

    /// Lower (vibrating) mass `m_b + m_e`, kg.
    pub fn lower_mass_kg(&self) -> f64 {
        self.plate_mass_kg + self.eccentric_mass_kg
    }

    /// Static moment of the unbalance `m_e e`, kg m.
    pub fn static_moment_kg_m(&self) -> f64 {
        self.eccentric_mass_kg * self.eccentricity_m
    }

    fn validate(&self) -> Result<(), ParamError> {
        positive("machine.frame_mass_kg", self.frame_mass_kg)?;
        positive("machine.plate_mass_kg", self.plate_mass_kg)?;
        non_negative("machine.eccentric_mass_kg", self.eccentric_mass_kg)?;
        non_negative("machine.eccentricity_m", self.eccentricity_m)?;
        check(
            "machine.eccentricity_m",
            self.eccentricity_m,
            self.eccentricity_m < 1.0,
            "an eccentricity below 1 m (is it in mm?)",
        )?;
        positive(
            "machine.buffer_stiffness_n_per_m",
            self.buffer_stiffness_n_per_m,
        )?;
        non_negative(
            "machine.buffer_damping_ns_per_m",
            self.buffer_damping_ns_per_m,
        )
    }
}

/// How the static hold-down load `m_a` enters the frame equation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum LoadMode {
    /// `m_a` is mass on the frame: inertia and weight (the paper's eq. 1). The default.
    #[default]
    Mass,
    /// `m_a g` is a pure static force on the frame: weight without inertia.
    Force,
}

/// The static vertical load on the frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Load {
    /// Additional mass `m_a` on the frame, kg (hold-down force / g). Default 0.
    pub added_mass_kg: f64,
    /// Mass (default) or pure force.
    pub mode: LoadMode,
}

impl Default for Load {
    fn default() -> Self {
        Self {
            added_mass_kg: 0.0,
            mode: LoadMode::Mass,
        }
    }
}

/// Soil under the plate: Kelvin–Voigt (`k_e`, `c_e`) with a plastic spring `k_p` in series.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Soil {
    /// Elastic stiffness `k_e`, N/m.
    pub stiffness_n_per_m: f64,
    /// Viscous damping `c_e`, N s/m.
    pub damping_ns_per_m: f64,
    /// Plastic spring `k_p`, N/m; `None` is the purely elastic soil (`k_p = inf`).
    pub plastic_stiffness_n_per_m: Option<f64>,
}

impl Soil {
    fn validate(&self) -> Result<(), ParamError> {
        positive("soil.stiffness_n_per_m", self.stiffness_n_per_m)?;
        positive("soil.damping_ns_per_m", self.damping_ns_per_m)?;
        if let Some(kp) = self.plastic_stiffness_n_per_m {
            positive("soil.plastic_stiffness_n_per_m", kp)?;
        }
        Ok(())
    }
}

/// The rotating unbalance.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Exciter {
    /// Excitation frequency `f`, Hz (θ = 2πf).
    pub freq_hz: f64,
    /// Exciter phase `φ0` at t = 0, rad. Default 0. Any finite value up to
    /// `MAX_PHASE_DEG` in magnitude; the model reduces it modulo 2π. Serialized as
    /// `phase_deg`, in degrees, as every input gives it (scenario files, `--set phi0=`).
    #[serde(rename = "phase_deg", with = "degrees")]
    pub phase_rad: f64,
}

/// An angle held in radians, written and read in degrees.
mod degrees {
    use serde::{Deserialize, Deserializer, Serializer};

    pub(super) fn serialize<S: Serializer>(rad: &f64, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_f64(rad.to_degrees())
    }

    pub(super) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        f64::deserialize(d).map(f64::to_radians)
    }
}

impl Exciter {
    /// Angular frequency θ = 2πf, rad/s.
    pub fn omega_rad_s(&self) -> f64 {
        std::f64::consts::TAU * self.freq_hz
    }

    /// Excitation period `T = 1/f`, s.
    pub fn period_s(&self) -> f64 {
        1.0 / self.freq_hz
    }
}

/// Everything the model needs: machine, soil, load, exciter.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ModelParams {
    /// The machine.
    pub machine: Machine,
    /// The soil.
    pub soil: Soil,
    /// The static load on the frame.
    pub load: Load,
    /// The exciter.
    pub exciter: Exciter,
}

impl ModelParams {
    /// Checks every field's range; the error names the field and what was expected.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.machine.validate()?;
        self.soil.validate()?;
        non_negative("load.added_mass_kg", self.load.added_mass_kg)?;
        positive("exciter.freq_hz", self.exciter.freq_hz)?;
        check(
            "exciter.freq_hz",
            self.exciter.freq_hz,
            self.exciter.freq_hz <= 1000.0,
            "a frequency up to 1000 Hz (is it in rpm?)",
        )?;
        // Named as the scenario key (degrees): that is where a user sets it.
        let phase_deg = self.exciter.phase_rad.to_degrees();
        check(
            "exciter.phase_deg",
            phase_deg,
            phase_deg.abs() <= MAX_PHASE_DEG,
            "a finite angle in degrees, at most 1e6 in magnitude (it is reduced modulo 360)",
        )?;
        self.check_time_scales()
    }

    /// Refuses parameters whose fastest time scale is so short against the exciter period that a
    /// run would need more than [`MAX_STEPS_PER_PERIOD_ESTIMATE`] steps per period (issue 12:
    /// `k_e = 1e20`, `k_r = 1e30` or `f = 1e-6` Hz ran minutes before a step-limit error). An
    /// explicit method's step is bounded by about `3 τ` for a time scale `τ`, so the estimate is
    /// `T / (3 τ)`. The time scales: plate on soil `sqrt(m/k_e)`, surface relaxation `c_e/k_e`,
    /// soil damping `m/c_e`, buffers `sqrt(m/k_r)` and `m/c_r` (`m` the lighter of the two
    /// masses). The loading time `c_e/k_p` is left out on purpose: `k_p` may be anything up to
    /// infinity (the elastic limit) and acts only while loading; a run it makes too stiff is
    /// stopped by [`Tolerances::max_steps_per_period`](crate::ode::Tolerances). Everything the
    /// project maps (k_e 2.5e7..1.5e8 N/m, f 1..200 Hz, m_a 0..10000 kg) needs fewer than 1e4.
    ///
    /// The error names the value that makes the time scale short, its value and the bound that
    /// would pass; or the frequency, when the time scale itself would pass at 1 Hz (the lowest
    /// frequency the project maps) and only the period is long.
    fn check_time_scales(&self) -> Result<(), ParamError> {
        let period_s = self.exciter.period_s();
        let m_low = self.machine.lower_mass_kg();
        let m_min = m_low.min(self.frame_inertia_kg());
        let (k_e, c_e) = (self.soil.stiffness_n_per_m, self.soil.damping_ns_per_m);
        let k_r = self.machine.buffer_stiffness_n_per_m;
        let c_r = self.machine.buffer_damping_ns_per_m;
        let relaxation = format!("surface relaxation c_e/k_e (k_e = {k_e:e} N/m)");
        /// A time scale, the key that shortens it, its value and unit, and the exponent of the
        /// value in the rate `1/τ`.
        struct Scale<'a> {
            tau_s: f64,
            key: &'a str,
            value: f64,
            unit: &'a str,
            what: &'a str,
            expo: f64,
        }
        let scales = [
            Scale {
                tau_s: (m_low / k_e).sqrt(),
                key: "soil.stiffness_n_per_m",
                value: k_e,
                unit: "N/m",
                what: "plate on soil sqrt(m/k_e)",
                expo: 0.5,
            },
            Scale {
                tau_s: c_e / k_e,
                key: "soil.damping_ns_per_m",
                value: c_e,
                unit: "N s/m",
                what: &relaxation,
                expo: -1.0,
            },
            Scale {
                tau_s: m_low / c_e,
                key: "soil.damping_ns_per_m",
                value: c_e,
                unit: "N s/m",
                what: "soil damping m/c_e",
                expo: 1.0,
            },
            Scale {
                tau_s: (m_min / k_r).sqrt(),
                key: "machine.buffer_stiffness_n_per_m",
                value: k_r,
                unit: "N/m",
                what: "buffers sqrt(m/k_r)",
                expo: 0.5,
            },
            Scale {
                tau_s: m_min / c_r,
                key: "machine.buffer_damping_ns_per_m",
                value: c_r,
                unit: "N s/m",
                what: "buffer damping m/c_r",
                expo: 1.0,
            },
        ];
        let max = MAX_STEPS_PER_PERIOD_ESTIMATE;
        let fastest = scales
            .iter()
            .min_by(|a, b| a.tau_s.total_cmp(&b.tau_s))
            .expect("five scales");
        // In the order above, so a stiffness is named before the damping a cone soil derives
        // from it. An infinite time scale (no damping) gives 0 steps.
        for sc in &scales {
            let steps = period_s / (3.0 * sc.tau_s);
            if steps <= max {
                continue;
            }
            // The frequency is what is out of range when even the fastest time scale would
            // pass at 1 Hz (the lowest frequency the project maps).
            let (tau_s, what) = (fastest.tau_s, fastest.what);
            if 1.0 / (3.0 * tau_s) <= max {
                let steps = period_s / (3.0 * tau_s);
                let f_min = 1.0 / (3.0 * tau_s * max);
                return Err(ParamError {
                    field: "exciter.freq_hz".to_string(),
                    value: self.exciter.freq_hz,
                    expected: format!(
                        "a frequency of at least {f_min:.3e} Hz: the fastest time scale \
                         ({what} = {tau_s:.3e} s) would need {steps:.1e} steps per exciter \
                         period, at most {max:e}"
                    ),
                });
            }
            let limit = sc.value * (max / steps).powf(1.0 / sc.expo);
            let bound = if sc.expo > 0.0 { "at most" } else { "at least" };
            return Err(ParamError {
                field: sc.key.to_string(),
                value: sc.value,
                expected: format!(
                    "{bound} {limit:.3e} {} at f = {} Hz: the time scale {} = {:.3e} s would \
                     need {steps:.1e} steps per exciter period, at most {max:e}",
                    sc.unit, self.exciter.freq_hz, sc.what, sc.tau_s
                ),
            });
        }
        Ok(())
    }

    /// Values that are valid but far outside what a plate compactor on soil has, each with the
    /// unit slip that most likely made it (grams for kilograms, kN/m for N/m, rad/s for Hz).
    /// [`validate`](Self::validate) accepts them, since the model holds for any machine; a tool
    /// shows them to the user, who may mean them, before a long run. Empty for every bundled
    /// scenario and everything the project maps.
    ///
    /// The bounds lie well beyond what the project maps and the literature the model comes from
    /// has (frame and plate 385 and 295 kg, k_e 2.5e7..1.5e8 N/m, m_a up to 10 000 kg, f up to
    /// 200 Hz): about 130 times the masses, 1/250 of the soil stiffness, 10 times the load.
    /// So a slip by a factor of 1000 is caught on every bundled scenario, and no mapped value is
    /// suspected. The frequency is the exception: rad/s for Hz is a factor of 2π, and 250 Hz
    /// is as low as the bound can go without warning on what is mapped, so the slip is caught
    /// only above 40 Hz (frame 3's 35 Hz as 219.9 "Hz" passes). A force in N given as a mass
    /// is caught only above 1e5 N.
    ///
    /// | value | hint when | the slip |
    /// |---|---|---|
    /// | `machine.frame_mass_kg`, `machine.plate_mass_kg` | above 50 000 kg, below 5 kg | grams, tonnes |
    /// | `machine.eccentric_mass_kg` | heavier than the plate | grams |
    /// | `machine.buffer_stiffness_n_per_m` | below 1e4 N/m | kN/m |
    /// | `soil.stiffness_n_per_m` | below 1e5 N/m | kN/m or MN/m |
    /// | `soil.plastic_stiffness_n_per_m` | below 1e6 N/m | kN/m or MN/m |
    /// | `soil.damping_ns_per_m` | below 1000 N s/m | kN s/m |
    /// | `load.added_mass_kg` | above 100 000 kg | grams, or a force in N |
    /// | `exciter.freq_hz` | above 250 Hz | the angular frequency in rad/s |
    /// | `load.added_mass_kg`, `machine.eccentric_mass_kg`, `machine.eccentricity_m`, `machine.buffer_damping_ns_per_m` | `-0` | a minus sign on a zero (`m_a = -0`): the value is 0, the sign says something else was meant |
    ///
    /// ```
    /// use compactor_core::Scenario;
    /// for name in ["frame1", "frame2", "frame3", "cone-example"] {
    ///     let s = Scenario::bundled(name).unwrap();
    ///     assert!(s.params.suspect_units().is_empty(), "{name}");
    /// }
    /// let mut p = Scenario::bundled("frame1").unwrap().params;
    /// p.machine.eccentric_mass_kg = 20_000.0;
    /// let hints = p.suspect_units();
    /// assert_eq!(hints[0].field, "machine.eccentric_mass_kg");
    /// assert!(hints[0].to_string().contains("is it in g?"), "{}", hints[0]);
    /// ```
    pub fn suspect_units(&self) -> Vec<ParamError> {
        let m = &self.machine;
        let soil = &self.soil;
        let mut hints = Vec::new();
        let mut hint = |field: &str, value: f64, suspect: bool, expected: String| {
            if suspect {
                hints.push(ParamError {
                    field: field.to_string(),
                    value,
                    expected,
                });
            }
        };
        for (field, value) in [
            ("machine.frame_mass_kg", m.frame_mass_kg),
            ("machine.plate_mass_kg", m.plate_mass_kg),
        ] {
            hint(
                field,
                value,
                value > 5e4,
                "a plate compactor's mass, up to 50 000 kg (is it in g?)".into(),
            );
            hint(
                field,
                value,
                value < 5.0,
                "a plate compactor's mass, at least 5 kg (is it in t?)".into(),
            );
        }
        hint(
            "machine.eccentric_mass_kg",
            m.eccentric_mass_kg,
            m.eccentric_mass_kg > m.plate_mass_kg,
            format!(
                "an unbalance lighter than the plate it turns in, {} kg (is it in g?)",
                m.plate_mass_kg
            ),
        );
        hint(
            "machine.buffer_stiffness_n_per_m",
            m.buffer_stiffness_n_per_m,
            m.buffer_stiffness_n_per_m < 1e4,
            "a buffer stiffness of at least 1e4 N/m (is it in kN/m?)".into(),
        );
        hint(
            "soil.stiffness_n_per_m",
            soil.stiffness_n_per_m,
            soil.stiffness_n_per_m < 1e5,
            "a soil stiffness of at least 1e5 N/m (is it in kN/m or MN/m?)".into(),
        );
        if let Some(kp) = soil.plastic_stiffness_n_per_m {
            hint(
                "soil.plastic_stiffness_n_per_m",
                kp,
                kp < 1e6,
                "a plastic stiffness of at least 1e6 N/m (is it in kN/m or MN/m?)".into(),
            );
        }
        hint(
            "soil.damping_ns_per_m",
            soil.damping_ns_per_m,
            soil.damping_ns_per_m < 1e3,
            "a soil damping of at least 1000 N s/m (is it in kN s/m?)".into(),
        );
        hint(
            "load.added_mass_kg",
            self.load.added_mass_kg,
            self.load.added_mass_kg > SUSPECT_ADDED_MASS_KG,
            format!("{HOLD_DOWN_BOUND} (is it in g, or the force in N? m_a = F/g)"),
        );
        hint(
            "exciter.freq_hz",
            self.exciter.freq_hz,
            self.exciter.freq_hz > 250.0,
            format!(
                "an exciter frequency up to 250 Hz (is it the angular frequency in rad/s? \
                 f = {:.2} Hz for that)",
                self.exciter.freq_hz / std::f64::consts::TAU
            ),
        );
        for (field, value) in [
            ("load.added_mass_kg", self.load.added_mass_kg),
            ("machine.eccentric_mass_kg", m.eccentric_mass_kg),
            ("machine.eccentricity_m", m.eccentricity_m),
            ("machine.buffer_damping_ns_per_m", m.buffer_damping_ns_per_m),
        ] {
            hint(
                field,
                value,
                value == 0.0 && value.is_sign_negative(),
                "0 or more without a minus sign: -0 is taken as 0 (was a digit or another \
                 value meant?)"
                    .into(),
            );
        }
        hints
    }

    /// Inertia of the frame side `m_f (+ m_a)`, kg.
    pub fn frame_inertia_kg(&self) -> f64 {
        match self.load.mode {
            LoadMode::Mass => self.machine.frame_mass_kg + self.load.added_mass_kg,
            LoadMode::Force => self.machine.frame_mass_kg,
        }
    }

    /// Static weight on the frame `(m_f + m_a) g`, N.
    pub fn frame_weight_n(&self) -> f64 {
        (self.machine.frame_mass_kg + self.load.added_mass_kg) * GRAVITY_M_S2
    }

    /// Total static weight on the soil `(m_b + m_e + m_f + m_a) g`, N.
    pub fn total_weight_n(&self) -> f64 {
        self.frame_weight_n() + self.machine.lower_mass_kg() * GRAVITY_M_S2
    }

    /// Exciter force amplitude `m_e e θ²`, N.
    pub fn exciter_amplitude_n(&self) -> f64 {
        let w = self.exciter.omega_rad_s();
        self.machine.static_moment_kg_m() * w * w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame1() -> ModelParams {
        crate::Scenario::bundled("frame1").unwrap().params
    }

    #[test]
    fn a_unit_slip_by_a_thousand_is_suspected_and_what_the_project_maps_is_not() {
        // The corners of everything the project maps (docs: k_e 2.5e7..1.5e8 N/m, f 1..200 Hz,
        // m_a 0..10000 kg), and the soils of the bundled scenarios.
        for (k_e, f, m_a) in [(2.5e7, 1.0, 0.0), (1.5e8, 200.0, 10_000.0)] {
            let mut p = frame1();
            p.soil.stiffness_n_per_m = k_e;
            p.exciter.freq_hz = f;
            p.load.added_mass_kg = m_a;
            assert!(p.suspect_units().is_empty(), "{:?}", p.suspect_units());
        }
        type Slip = fn(&mut ModelParams);
        let slips: [(&str, Slip); 9] = [
            ("machine.frame_mass_kg", |p| p.machine.frame_mass_kg *= 1e3),
            ("machine.plate_mass_kg", |p| p.machine.plate_mass_kg *= 1e3),
            ("machine.eccentric_mass_kg", |p| {
                p.machine.eccentric_mass_kg *= 1e3
            }),
            ("machine.buffer_stiffness_n_per_m", |p| {
                p.machine.buffer_stiffness_n_per_m /= 1e3
            }),
            ("soil.stiffness_n_per_m", |p| {
                p.soil.stiffness_n_per_m /= 1e3
            }),
            ("soil.plastic_stiffness_n_per_m", |p| {
                p.soil.plastic_stiffness_n_per_m = Some(3.2e5)
            }),
            ("soil.damping_ns_per_m", |p| p.soil.damping_ns_per_m /= 1e3),
            ("load.added_mass_kg", |p| p.load.added_mass_kg = 2e6),
            ("exciter.freq_hz", |p| {
                p.exciter.freq_hz *= std::f64::consts::TAU
            }),
        ];
        for (field, slip) in slips {
            let mut p = frame1();
            slip(&mut p);
            assert!(p.validate().is_ok(), "{field}: {:?}", p.validate());
            let hints = p.suspect_units();
            assert_eq!(hints.len(), 1, "{field}: {hints:?}");
            assert_eq!(hints[0].field, field);
            assert!(hints[0].to_string().contains("(is it"), "{}", hints[0]);
        }
        // Tonnes for kilograms (0.385 for the frame): caught below 5 kg. A plate in tonnes also
        // makes the unbalance heavier than the plate.
        let mut p = frame1();
        p.machine.frame_mass_kg /= 1e3;
        let hints = p.suspect_units();
        assert_eq!(hints.len(), 1, "{hints:?}");
        assert!(hints[0].to_string().contains("at least 5 kg (is it in t?)"));
        let mut p = frame1();
        p.machine.plate_mass_kg /= 1e3;
        let hints = p.suspect_units();
        assert!(
            hints
                .iter()
                .any(|h| h.field == "machine.plate_mass_kg"
                    && h.to_string().contains("(is it in t?)")),
            "{hints:?}"
        );
        let mut p = frame1();
        p.exciter.freq_hz = 40.0 * std::f64::consts::TAU;
        let hint = p.suspect_units()[0].to_string();
        assert!(hint.contains("f = 40.00 Hz"), "{hint}");
    }

    /// summary.json (and every JSON of the parameters) said `exciter.phase_rad` where every
    /// input gives degrees.
    #[test]
    fn the_phase_is_written_and_read_in_degrees() {
        let mut p = frame1();
        p.exciter.phase_rad = f64::to_radians(37.0);
        let json = serde_json::to_value(p).unwrap();
        let exciter = &json["exciter"];
        assert!(exciter.get("phase_rad").is_none(), "{exciter}");
        assert!(
            (exciter["phase_deg"].as_f64().unwrap() - 37.0).abs() < 1e-12,
            "{exciter}"
        );
        let back: ModelParams = serde_json::from_value(json).unwrap();
        assert!((back.exciter.phase_rad - p.exciter.phase_rad).abs() < 1e-15);
    }

    /// `phase_deg = 1e300` and `m_a = -0.0` passed without a word.
    #[test]
    fn a_phase_of_a_million_turns_is_refused_and_a_negative_zero_suspected() {
        for ok in [0.0, -90.0, 720.0, MAX_PHASE_DEG, -MAX_PHASE_DEG] {
            let mut p = frame1();
            p.exciter.phase_rad = f64::to_radians(ok);
            assert!(p.validate().is_ok(), "{ok}: {:?}", p.validate());
        }
        for bad in [1e300, -2e6, f64::INFINITY] {
            let mut p = frame1();
            p.exciter.phase_rad = f64::to_radians(bad);
            let e = p.validate().unwrap_err();
            assert_eq!(e.field, "exciter.phase_deg");
            let text = e.to_string();
            assert!(text.contains("at most 1e6 in magnitude"), "{text}");
            assert!(text.len() < 160, "{text}");
        }
        let mut p = frame1();
        p.exciter.phase_rad = f64::to_radians(1e300);
        assert!(
            p.validate()
                .unwrap_err()
                .to_string()
                .starts_with("exciter.phase_deg = 1e300:"),
            "{:?}",
            p.validate()
        );

        let mut p = frame1();
        p.load.added_mass_kg = -0.0;
        assert!(p.validate().is_ok());
        let hints = p.suspect_units();
        assert_eq!(hints.len(), 1, "{hints:?}");
        assert_eq!(hints[0].field, "load.added_mass_kg");
        let hint = hints[0].to_string();
        assert!(
            hint.contains("= -0: expected 0 or more without a minus sign"),
            "{hint}"
        );
        p.load.added_mass_kg = 0.0;
        assert!(p.suspect_units().is_empty());
    }
}
