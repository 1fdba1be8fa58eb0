//! Stable names of the core's enums: each named enum writes its name with `Display` (the name in
//! files, the same as its serde name) and parses it with `FromStr`, whose error lists the names
//! accepted. One macro writes both, so a name cannot be spelt two ways.

use thiserror::Error;

/// A name that is none of an enum's stable names.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("unknown {what} `{given}`; expected one of {}", accepted.join(", "))]
pub struct UnknownName {
    /// What was being named (`mode`, `fit parameter`, ...).
    pub what: &'static str,
    /// The text given.
    pub given: String,
    /// The names accepted, in the enum's order (aliases last).
    pub accepted: &'static [&'static str],
}

/// `Display` and `FromStr` for a fieldless enum from one list of `Variant => "name"` (a variant
/// may add `| "alias"` names that parse to it). Inside the enum's `impl` it defines the private
/// `const NAMES` (every accepted name) and `const fn stable_name`, for a public `name()` where a
/// `&'static str` is needed.
macro_rules! stable_names {
    ($ty:ident, $what:literal, { $($variant:ident => $name:literal $(| $alias:literal)*),+ $(,)? }) => {
        impl $ty {
            const NAMES: &'static [&'static str] = &[$($name,)+ $($($alias,)*)+];

            #[allow(dead_code)]
            const fn stable_name(self) -> &'static str {
                match self {
                    $($ty::$variant => $name,)+
                }
            }
        }

        impl ::std::fmt::Display for $ty {
            fn fmt(&self, f: &mut ::std::fmt::Formatter<'_>) -> ::std::fmt::Result {
                f.pad(self.stable_name())
            }
        }

        impl ::std::str::FromStr for $ty {
            type Err = $crate::names::UnknownName;

            fn from_str(s: &str) -> Result<Self, Self::Err> {
                match s {
                    $($name $(| $alias)* => Ok($ty::$variant),)+
                    _ => Err($crate::names::UnknownName {
                        what: $what,
                        given: s.to_string(),
                        accepted: Self::NAMES,
                    }),
                }
            }
        }
    };
}

pub(crate) use stable_names;

#[cfg(test)]
mod tests {
    use std::fmt::Display;
    use std::str::FromStr;

    use serde::Serialize;

    use crate::ccc::Quantity;
    use crate::field::fit::FitParam;
    use crate::map::boundaries::{BoundaryKind, Method};
    use crate::model::rocking::Edge;
    use crate::model::EventKind;
    use crate::modes::{Mode, StopReason};
    use crate::optimize::{Criterion, Verdict};
    use crate::orbits::continuation::SpecialKind;
    use crate::scenario::rocking::ModelKind;

    /// Every value's `Display` parses back to it (and is its serde name where `serde_too`: the
    /// enums whose serde name is the one in files).
    fn round_trip<T>(all: &[T], serde_too: bool)
    where
        T: Display + FromStr<Err = super::UnknownName> + Serialize + PartialEq + std::fmt::Debug,
    {
        for v in all {
            let name = v.to_string();
            if serde_too {
                let serde = serde_json::to_value(v).unwrap();
                assert_eq!(serde.as_str(), Some(name.as_str()), "{v:?}");
            }
            assert_eq!(name.parse::<T>().as_ref(), Ok(v), "{name}");
        }
        let e = "no such name".parse::<T>().unwrap_err();
        assert_eq!(e.given, "no such name");
        for v in all {
            assert!(e.accepted.contains(&v.to_string().as_str()), "{e}");
            assert!(e.to_string().contains(&v.to_string()), "{e}");
        }
    }

    #[test]
    fn every_named_enum_displays_its_serde_name_and_parses_it_back() {
        round_trip(&Mode::ALL, true);
        round_trip(
            &[
                StopReason::OrbitConverged,
                StopReason::PeriodConfirmed,
                StopReason::MaxPeriods,
                StopReason::ClearlyChaotic,
                StopReason::Error,
            ],
            true,
        );
        round_trip(
            &[
                FitParam::SoilStiffness,
                FitParam::SoilDamping,
                FitParam::PlasticStiffness,
                FitParam::AddedMass,
                FitParam::PhaseOffset,
                FitParam::ExciterAhead,
                FitParam::ExciterAbove,
            ],
            false,
        );
        round_trip(&EventKind::ALL, false);
        round_trip(&[Edge::Front, Edge::Rear], false);
        round_trip(&[ModelKind::Vertical, ModelKind::Rocking], true);
        round_trip(
            &[
                SpecialKind::PeriodDoubling,
                SpecialKind::Fold,
                SpecialKind::NeimarkSacker,
                SpecialKind::Grazing,
            ],
            true,
        );
        round_trip(&Quantity::ALL, true);
        round_trip(&[Method::Continuation, Method::Bisection], true);
        round_trip(&[Criterion::SettlementRate, Criterion::SoilPower], true);
        round_trip(
            &[
                Verdict::Feasible,
                Verdict::UnsafeMode,
                Verdict::OverPower,
                Verdict::NoMargin,
                Verdict::NotMeaningful,
                Verdict::MarginUnchecked,
                Verdict::Probe,
            ],
            true,
        );
    }

    #[test]
    fn a_boundary_kind_is_named_by_its_special_point_or_mode_change() {
        for k in [
            BoundaryKind::Bifurcation(SpecialKind::Fold),
            BoundaryKind::ModeChange,
        ] {
            assert_eq!(k.to_string().parse::<BoundaryKind>(), Ok(k));
        }
        assert_eq!(
            BoundaryKind::Bifurcation(SpecialKind::Grazing).to_string(),
            "grazing"
        );
        let e = "loop".parse::<BoundaryKind>().unwrap_err();
        assert!(e.accepted.contains(&"mode_change") && e.accepted.contains(&"fold"));
    }

    #[test]
    fn an_alias_parses_and_the_error_says_what_was_named() {
        assert_eq!("phase".parse::<FitParam>(), Ok(FitParam::PhaseOffset));
        assert_eq!(FitParam::PhaseOffset.to_string(), "phase_offset");
        // Column widths in reports apply to the name.
        assert_eq!(format!("[{:6}]", Edge::Rear), "[rear  ]");
        let e = "G".parse::<FitParam>().unwrap_err();
        assert_eq!(
            e.to_string(),
            "unknown fit parameter `G`; expected one of k_e, c_e, k_p, m_a, phase_offset, x_e, h_e, phase"
        );
    }
}
