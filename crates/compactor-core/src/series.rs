//! [`TimeSeries`]: sampled signals on one time axis, simulated or measured.
//!
//! The same type carries a simulator's recorder output and a field recording after
//! field-io has read it, so mode classification and plotting run the same on both.
//! Values may be `NaN` where a channel has a gap; the time axis may not.

use thiserror::Error;

/// The smallest and the largest finite value (`NaN` and `±inf` are skipped): the workspace's
/// one finite min/max; `(inf, -inf)` when there is none.
///
/// ```
/// use compactor_core::series::finite_range;
/// assert_eq!(finite_range(&[2.0, f64::NAN, -1.0, f64::INFINITY]), (-1.0, 2.0));
/// assert_eq!(finite_range(&[f64::NAN]), (f64::INFINITY, f64::NEG_INFINITY));
/// ```
pub fn finite_range<'a>(values: impl IntoIterator<Item = &'a f64>) -> (f64, f64) {
    values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        })
}

/// Something wrong with a time axis or a channel.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SeriesError {
    /// The time axis has a non-finite value.
    #[error("time axis: sample {index} is {value} (expected a finite time in s)")]
    NonFiniteTime {
        /// The sample, 0-based.
        index: usize,
        /// Its time value, s.
        value: f64,
    },
    /// The time axis does not increase strictly.
    #[error("time axis: sample {index} at t = {t_s} s does not come after {prev_s} s (time must increase strictly)")]
    NotIncreasing {
        /// The sample, 0-based.
        index: usize,
        /// Its time, s.
        t_s: f64,
        /// The time of the sample before, s.
        prev_s: f64,
    },
    /// A channel's length differs from the time axis'.
    #[error("channel `{name}`: {got} values for {expected} time samples")]
    LengthMismatch {
        /// The channel.
        name: String,
        /// Its number of values.
        got: usize,
        /// The number of time samples.
        expected: usize,
    },
    /// Two channels with one name.
    #[error("channel `{name}` is already present")]
    DuplicateChannel {
        /// The channel.
        name: String,
    },
}

/// One named signal with its unit (SI symbols: `N`, `m`, `m/s`, `m/s^2`, `rad`, `Hz`, `-`).
#[derive(Debug, Clone, PartialEq)]
pub struct Channel {
    /// Short machine name, such as `F_b` or `z1`.
    pub name: String,
    /// Unit symbol, such as `N`.
    pub unit: String,
    /// One value per time sample; `NaN` marks a gap.
    pub values: Vec<f64>,
}

/// Signals sampled on one strictly increasing time axis (seconds).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TimeSeries {
    time_s: Vec<f64>,
    channels: Vec<Channel>,
}

impl TimeSeries {
    /// A series with the given time axis and no channels yet.
    pub fn new(time_s: Vec<f64>) -> Result<Self, SeriesError> {
        for (index, &t) in time_s.iter().enumerate() {
            if !t.is_finite() {
                return Err(SeriesError::NonFiniteTime { index, value: t });
            }
            if index > 0 && t <= time_s[index - 1] {
                return Err(SeriesError::NotIncreasing {
                    index,
                    t_s: t,
                    prev_s: time_s[index - 1],
                });
            }
        }
        Ok(Self {
            time_s,
            channels: Vec::new(),
        })
    }

    /// A series sampled uniformly: `len` samples from `t0_s` every `dt_s`.
    pub fn uniform(t0_s: f64, dt_s: f64, len: usize) -> Result<Self, SeriesError> {
        Self::new((0..len).map(|i| t0_s + i as f64 * dt_s).collect())
    }

    /// Adds a channel; its length must equal the time axis'.
    pub fn add_channel(
        &mut self,
        name: impl Into<String>,
        unit: impl Into<String>,
        values: Vec<f64>,
    ) -> Result<(), SeriesError> {
        let name = name.into();
        if values.len() != self.time_s.len() {
            return Err(SeriesError::LengthMismatch {
                name,
                got: values.len(),
                expected: self.time_s.len(),
            });
        }
        if self.channel(&name).is_some() {
            return Err(SeriesError::DuplicateChannel { name });
        }
        self.channels.push(Channel {
            name,
            unit: unit.into(),
            values,
        });
        Ok(())
    }

    /// The time axis in s.
    pub fn time_s(&self) -> &[f64] {
        &self.time_s
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.time_s.len()
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.time_s.is_empty()
    }

    /// All channels, in the order they were added.
    pub fn channels(&self) -> &[Channel] {
        &self.channels
    }

    /// The channel called `name`.
    pub(crate) fn channel(&self, name: &str) -> Option<&Channel> {
        self.channels.iter().find(|c| c.name == name)
    }

    /// The values of channel `name`.
    pub fn values(&self, name: &str) -> Option<&[f64]> {
        self.channel(name).map(|c| c.values.as_slice())
    }

    /// The samples with `t0_s <= t <= t1_s`, all channels.
    pub fn window(&self, t0_s: f64, t1_s: f64) -> TimeSeries {
        let lo = self.time_s.partition_point(|&t| t < t0_s);
        let hi = self.time_s.partition_point(|&t| t <= t1_s);
        let hi = hi.max(lo);
        TimeSeries {
            time_s: self.time_s[lo..hi].to_vec(),
            channels: self
                .channels
                .iter()
                .map(|c| Channel {
                    name: c.name.clone(),
                    unit: c.unit.clone(),
                    values: c.values[lo..hi].to_vec(),
                })
                .collect(),
        }
    }

    /// The sample interval in s when the axis is uniform to `rel_tol` of it, else `None`.
    pub fn uniform_interval_s(&self, rel_tol: f64) -> Option<f64> {
        if self.time_s.len() < 2 {
            return None;
        }
        let n = self.time_s.len() - 1;
        let dt = (self.time_s[n] - self.time_s[0]) / n as f64;
        let ok = self
            .time_s
            .windows(2)
            .all(|w| ((w[1] - w[0]) - dt).abs() <= rel_tol * dt);
        ok.then_some(dt)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_time_going_backwards_and_names_the_sample() {
        let err = TimeSeries::new(vec![0.0, 0.1, 0.1]).unwrap_err();
        assert_eq!(
            err,
            SeriesError::NotIncreasing {
                index: 2,
                t_s: 0.1,
                prev_s: 0.1
            }
        );
        assert!(err.to_string().contains("sample 2"));
    }

    #[test]
    fn channel_length_must_match() {
        let mut s = TimeSeries::uniform(0.0, 0.5, 3).unwrap();
        assert!(s.add_channel("F_b", "N", vec![1.0, 2.0]).is_err());
        s.add_channel("F_b", "N", vec![1.0, 2.0, 3.0]).unwrap();
        assert!(s.add_channel("F_b", "N", vec![1.0, 2.0, 3.0]).is_err());
        let w = s.window(0.4, 1.0);
        assert_eq!(w.time_s(), &[0.5, 1.0]);
        assert_eq!(w.values("F_b").unwrap(), &[2.0, 3.0]);
        assert_eq!(s.uniform_interval_s(1e-9), Some(0.5));
    }
}
