//! `f64` fields that may be NaN or infinite, persisted in JSON, which has neither: a finite value
//! as a number, NaN as `null`, the infinities as the strings `"inf"` and `"-inf"`. Use with
//! `#[serde(with = "crate::serde_float")]`, or [`option`] for `Option<f64>` (where `null` is
//! `None` and NaN is the string `"NaN"`).

use serde::{Deserialize, Deserializer, Serializer};

/// Writes `v`.
pub(crate) fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
    if v.is_nan() {
        s.serialize_none()
    } else {
        write(*v, s)
    }
}

/// Reads a number, `null` (NaN), `"NaN"`, `"inf"` or `"-inf"`.
pub(crate) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(read(d)?.unwrap_or(f64::NAN))
}

fn write<S: Serializer>(v: f64, s: S) -> Result<S::Ok, S::Error> {
    if v.is_finite() {
        s.serialize_f64(v)
    } else if v.is_nan() {
        s.serialize_str("NaN")
    } else if v > 0.0 {
        s.serialize_str("inf")
    } else {
        s.serialize_str("-inf")
    }
}

fn read<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Wire {
        N(f64),
        S(String),
    }
    match Option::<Wire>::deserialize(d)? {
        None => Ok(None),
        Some(Wire::N(v)) => Ok(Some(v)),
        Some(Wire::S(s)) => match s.as_str() {
            "NaN" => Ok(Some(f64::NAN)),
            "inf" => Ok(Some(f64::INFINITY)),
            "-inf" => Ok(Some(f64::NEG_INFINITY)),
            _ => Err(serde::de::Error::custom(format!(
                "`{s}` is not a float (expected a number, null, \"NaN\", \"inf\" or \"-inf\")"
            ))),
        },
    }
}

/// The same for `Option<f64>`: `None` is `null`, NaN the string `"NaN"`.
pub(crate) mod option {
    use serde::{Deserializer, Serializer};

    /// Writes `v`.
    pub(crate) fn serialize<S: Serializer>(v: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
        match v {
            None => s.serialize_none(),
            Some(v) => super::write(*v, s),
        }
    }

    /// Reads a number, `null` (`None`), `"NaN"`, `"inf"` or `"-inf"`.
    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
        super::read(d)
    }
}

#[cfg(test)]
mod tests {
    use serde::{Deserialize, Serialize};

    #[derive(Debug, Serialize, Deserialize)]
    struct Both {
        #[serde(with = "crate::serde_float")]
        x: f64,
        #[serde(with = "crate::serde_float::option")]
        y: Option<f64>,
    }

    #[test]
    fn every_float_round_trips_through_json() {
        for x in [
            0.0,
            -1.5e-300,
            3.0e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ] {
            for y in [None, Some(x), Some(f64::NAN)] {
                let text = serde_json::to_string(&Both { x, y }).unwrap();
                let back: Both = serde_json::from_str(&text).unwrap();
                assert!(back.x == x || (x.is_nan() && back.x.is_nan()), "{text}");
                match (y, back.y) {
                    (None, None) => {}
                    (Some(a), Some(b)) => assert!(a == b || (a.is_nan() && b.is_nan()), "{text}"),
                    _ => panic!("{text}"),
                }
            }
        }
        let e = serde_json::from_str::<Both>(r#"{"x": "big", "y": null}"#).unwrap_err();
        assert!(e.to_string().contains("`big` is not a float"), "{e}");
    }
}
