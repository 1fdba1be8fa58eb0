//! Implausible accelerometer samples: values no sensor of the layout or no plate can
//! produce, and single-sample spikes. `field inspect` counts them, `field forces` warns and leaves
//! them out of the plane fit (as gaps, like clipped samples); the bounds are documented in
//! `docs/field-io.md` ("Implausible samples").
//!
//! - **Beyond the bound**: `|value| > 1.02 range_g` when the layout gives the sensor's range (a
//!   sensor cannot put out more than its full scale; 2 % for its sensitivity error and offset),
//!   else `|value| > 500 g` ([`PLATE_BOUND_G`]).
//! - **Single-sample spike**: a sample that differs from both neighbours in the same direction by
//!   more than [`SPIKE_DEVIATIONS`] robust deviations of the signal's sample-to-sample change
//!   (1.4826 × the median |Δx| over blocks of [`SPIKE_BLOCK`] samples) and by at least
//!   [`SPIKE_MIN_G`], while its neighbours agree (they differ by less than half the spike's
//!   height). The sensors' own filters (1.3 kHz at 3200 Hz on the ADXL375) spread a real shock
//!   over several samples; on the lane-2 recordings no sample exceeds 6 deviations.
//!
//! One streaming pass ([`Screen`]), memory one block: the same for `inspect` (per signal, as read)
//! and for `forces` (on the common axis).

use crate::units::Unit;

/// Bound on a plate accelerometer's |specific force| without a sensor range, g. The WBB 530's
/// exciter alone shakes its lower mass with `m_e e θ² / (m_b + m_e)` = 24 g at 54 Hz; its
/// largest measured impact (222 kN on 315 kg) is about 72 g for the rigid plate; a sensor mount
/// can ring at a few times that. 500 g is seven times the rigid-body peak and 2.5 times the
/// ±200 g range of the ADXL375 the plates carry: beyond it a sample is a fault, not a motion.
pub const PLATE_BOUND_G: f64 = 500.0;

/// With a sensor range: a sample beyond this many times `range_g` is implausible (the range
/// itself is reached by a clipped sample; 2 % for sensitivity and offset).
pub const RANGE_MARGIN: f64 = 1.02;

/// A single-sample spike differs from both neighbours by more than this many robust deviations
/// of the sample-to-sample change.
pub const SPIKE_DEVIATIONS: f64 = 25.0;

/// ... and by at least this much, g (no spike on a quiet, quantised signal whose deviation is 0).
pub const SPIKE_MIN_G: f64 = 5.0;

/// Samples per block over which the robust deviation is taken.
pub const SPIKE_BLOCK: usize = 1024;

/// What is wrong with a sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Flag {
    /// Beyond the sensor's range or the plate bound.
    Beyond,
    /// A single-sample spike.
    Spike,
}

/// The bound on |value| in SI (m/s²): from the range when given, else [`PLATE_BOUND_G`].
pub fn bound_si(range_si: Option<f64>) -> f64 {
    range_si.map_or(Unit::G.to_si(PLATE_BOUND_G), |r| RANGE_MARGIN * r)
}

/// The streaming screen of one signal: [`Screen::push`] every sample, then [`Screen::finish`];
/// flagged samples are handed to the callback as `(tag, value, flag)` (not in time order: a
/// value beyond the bound at once, a spike when its block is complete).
#[derive(Debug, Clone)]
pub struct Screen {
    bound: f64,
    /// Samples not yet judged for spikes: `(tag, value)`, value `NaN` where beyond the bound.
    buf: Vec<(i64, f64, f64)>,
    sigma: f64,
    diffs: Vec<f64>,
}

impl Screen {
    /// A screen with the bound of [`bound_si`].
    pub fn new(range_si: Option<f64>) -> Self {
        Self {
            bound: bound_si(range_si),
            buf: Vec::with_capacity(SPIKE_BLOCK + 2),
            sigma: f64::NAN,
            diffs: Vec::with_capacity(SPIKE_BLOCK),
        }
    }

    /// The bound on |value|, SI.
    pub fn bound(&self) -> f64 {
        self.bound
    }

    /// One sample (`NaN` for a gap); `tag` comes back with a flag (a time, an index).
    pub fn push(&mut self, tag: i64, v: f64, on_flag: &mut impl FnMut(i64, f64, Flag)) {
        let judged = if v.is_finite() && v.abs() > self.bound {
            on_flag(tag, v, Flag::Beyond);
            f64::NAN
        } else {
            v
        };
        self.buf.push((tag, judged, v));
        if self.buf.len() == SPIKE_BLOCK + 2 {
            self.block(on_flag);
            self.buf.drain(..SPIKE_BLOCK);
        }
    }

    /// Judges the samples left.
    pub fn finish(mut self, on_flag: &mut impl FnMut(i64, f64, Flag)) {
        if self.buf.len() >= 3 {
            self.block(on_flag);
        }
    }

    /// Spikes among `buf[1..len - 1]`, with the deviation of this block (or the last one).
    fn block(&mut self, on_flag: &mut impl FnMut(i64, f64, Flag)) {
        self.diffs.clear();
        self.diffs.extend(
            self.buf
                .windows(2)
                .map(|w| (w[1].1 - w[0].1).abs())
                .filter(|d| d.is_finite()),
        );
        if self.diffs.len() >= 16 {
            let mid = self.diffs.len() / 2;
            let (_, m, _) = self.diffs.select_nth_unstable_by(mid, f64::total_cmp);
            self.sigma = 1.4826 * *m;
        }
        let floor = Unit::G.to_si(SPIKE_MIN_G);
        let level = (SPIKE_DEVIATIONS * self.sigma).max(floor);
        if !level.is_finite() {
            return;
        }
        for w in self.buf.windows(3) {
            let (p, (tag, v, raw), n) = (w[0].1, w[1], w[2].1);
            let (a, c) = (v - p, v - n);
            // Not both the same way (or NaN: a gap or a value beyond the bound next to it).
            if (a * c).partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
                continue;
            }
            let h = a.abs().min(c.abs());
            if h > level && (n - p).abs() < 0.5 * h {
                on_flag(tag, raw, Flag::Spike);
            }
        }
    }
}

/// The flags of a whole signal: `(index, flag)` in index order.
pub fn screen(values: &[f64], range_si: Option<f64>) -> Vec<(usize, Flag)> {
    let mut out = Vec::new();
    let mut s = Screen::new(range_si);
    let mut keep = |tag: i64, _v: f64, f: Flag| out.push((tag as usize, f));
    for (i, &v) in values.iter().enumerate() {
        s.push(i as i64, v, &mut keep);
    }
    s.finish(&mut keep);
    out.sort_unstable_by_key(|x| x.0);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn signal(n: usize) -> Vec<f64> {
        // 51 Hz at 3200 Hz, 20 g amplitude, with impacts spread over three samples.
        (0..n)
            .map(|i| {
                let t = i as f64 / 3200.0;
                let mut v = 9.81 + 196.0 * (std::f64::consts::TAU * 51.0 * t).sin();
                if i % 128 == 5 {
                    v += 300.0;
                }
                if i % 128 == 4 || i % 128 == 6 {
                    v += 150.0;
                }
                v
            })
            .collect()
    }

    #[test]
    fn a_single_spike_and_a_value_beyond_the_bound_are_flagged_real_impacts_are_not() {
        let mut x = signal(5000);
        assert!(screen(&x, None).is_empty(), "{:?}", screen(&x, None));
        x[2500] = Unit::G.to_si(5000.0);
        x[1025] += 600.0; // a spike at a block's edge, within the bound
        x[3000] = Unit::G.to_si(-510.0); // beyond the 500 g plate bound
        let f = screen(&x, None);
        assert_eq!(
            f,
            vec![
                (1025, Flag::Spike),
                (2500, Flag::Beyond),
                (3000, Flag::Beyond)
            ]
        );
        // With a range of 200 g the bound is 204 g.
        let mut y = signal(5000);
        y[100] = Unit::G.to_si(205.0);
        assert_eq!(
            screen(&y, Some(Unit::G.to_si(200.0))),
            vec![(100, Flag::Beyond)]
        );
        // A step is no spike; nor is a quiet signal's one-LSB blip.
        let step: Vec<f64> = (0..3000)
            .map(|i| if i < 1500 { 0.0 } else { 400.0 })
            .collect();
        assert!(screen(&step, None).is_empty());
        let mut quiet = vec![9.81; 3000];
        quiet[700] += 0.48;
        assert!(screen(&quiet, None).is_empty());
    }
}

/// Exciter frequencies a vibratory plate runs at, Hz: the paper's 35 to 54 Hz and the project's
/// maps well inside. A measured median outside is a time axis in the wrong unit or a wrong
/// pulse mapping, not a plate.
pub const EXCITER_HZ: (f64, f64) = (10.0, 200.0);

/// Sample rates an accelerometer logger of a plate runs at, Hz: hundreds of Hz (the impacts need
/// several samples per exciter period) to tens of kHz; 1 MHz leaves room for any DAQ.
pub const SAMPLE_RATE_HZ: (f64, f64) = (200.0, 1.0e6);

/// A time axis that does not look like seconds: the sample rate or the exciter frequency it gives
/// is far from a plate's ([`time_scale`]).
#[derive(Debug, Clone, PartialEq)]
pub struct TimeScale {
    /// The sample rate on the time axis as read, Hz.
    pub rate_hz: f64,
    /// The exciter's median frequency on it, Hz, when known.
    pub exciter_hz: Option<f64>,
    /// The factor the times are likely too large by (1000: ms read as s; 0.001: s read as ms),
    /// when one brings the rate (and the exciter, when known) into range.
    pub factor: Option<f64>,
    /// For a CSV layout, the key that sets the time unit.
    pub csv: bool,
}

fn inside(v: f64, (lo, hi): (f64, f64)) -> bool {
    v >= lo && v <= hi
}

/// Checks a time axis by what it gives: `rate_hz` (the fastest signal's) and the exciter's median
/// frequency (`None` when not known). `None` when both lie in [`SAMPLE_RATE_HZ`] and
/// [`EXCITER_HZ`]; else what is off, and the factor of a unit slip that would put them in range.
/// `csv` words the advice for a CSV layout's `csv.time_unit`.
pub fn time_scale(rate_hz: f64, exciter_hz: Option<f64>, csv: bool) -> Option<TimeScale> {
    let exciter_ok =
        |f: f64| exciter_hz.is_none_or(|e| !e.is_finite() || inside(e * f, EXCITER_HZ));
    if !rate_hz.is_finite() || rate_hz <= 0.0 {
        return None;
    }
    if inside(rate_hz, SAMPLE_RATE_HZ) && exciter_ok(1.0) {
        return None;
    }
    // A unit slip scales rate and frequency alike: prefer the factor that fixes both; when
    // the exciter figure is not trusted (too few turns read), one that fixes the rate.
    let factors = [1e3, 1e6, 1e9, 1e-3];
    let factor = factors
        .iter()
        .copied()
        .find(|&f| inside(rate_hz * f, SAMPLE_RATE_HZ) && exciter_ok(f))
        .or_else(|| {
            (!inside(rate_hz, SAMPLE_RATE_HZ))
                .then(|| {
                    factors
                        .iter()
                        .copied()
                        .find(|&f| inside(rate_hz * f, SAMPLE_RATE_HZ))
                })
                .flatten()
        });
    Some(TimeScale {
        rate_hz,
        exciter_hz,
        factor,
        csv,
    })
}

/// A number with 3 significant digits at most, for messages.
fn sig3(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = (2 - v.abs().log10().floor() as i32).max(0) as usize;
    format!("{v:.digits$}")
}

impl std::fmt::Display for TimeScale {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "the time axis does not look like seconds: the signals are sampled at {} Hz",
            sig3(self.rate_hz)
        )?;
        if let Some(e) = self.exciter_hz {
            write!(f, " and the exciter runs at {} Hz", sig3(e))?;
        }
        write!(
            f,
            ", where a plate's exciter runs at {}..{} Hz and its accelerometers are logged at {} Hz \
             or more",
            EXCITER_HZ.0, EXCITER_HZ.1, SAMPLE_RATE_HZ.0
        )?;
        match self.factor {
            Some(k) => {
                let unit = if k == 1e3 {
                    "ms"
                } else if k == 1e6 {
                    "µs"
                } else if k == 1e9 {
                    "ns"
                } else {
                    "s where the layout says ms"
                };
                let read_as = if k < 1.0 { "" } else { " read as s" };
                write!(
                    f,
                    "; are the times in {unit}{read_as}? Times {} times {} give {} Hz",
                    if k < 1.0 { 1.0 / k } else { k },
                    if k < 1.0 { "larger" } else { "smaller" },
                    sig3(self.rate_hz * k)
                )?;
                if let Some(e) = self.exciter_hz {
                    write!(f, " and an exciter at {} Hz", sig3(e * k))?;
                }
                if self.csv && k == 1e3 {
                    write!(
                        f,
                        " (the time column's unit: `ms` in the units row, or csv.time_unit = \"ms\" \
                         in the layout without one)"
                    )?;
                } else if self.csv && k == 1e-3 {
                    write!(
                        f,
                        " (the time column's unit: `s` in the units row, or csv.time_unit = \"s\" \
                         in the layout without one)"
                    )?;
                }
            }
            None => write!(
                f,
                "; check the time column or stamps and the proximity sensors of the layout"
            )?,
        }
        Ok(())
    }
}

#[cfg(test)]
mod time_scale_tests {
    use super::*;

    /// Times in ms labelled as s (3.2 Hz sampling) are told, with the factor that makes them
    /// plausible.
    #[test]
    fn ms_read_as_s_is_told_with_its_factor() {
        assert_eq!(time_scale(3200.0, Some(51.0), true), None);
        let t = time_scale(3.2, Some(0.051), true).unwrap();
        assert_eq!(t.factor, Some(1e3));
        let m = t.to_string();
        assert!(
            m.contains("sampled at 3.20 Hz and the exciter runs at 0.0510 Hz"),
            "{m}"
        );
        assert!(m.contains("are the times in ms read as s? Times 1000 times smaller give 3200 Hz and an exciter at 51.0 Hz (the time column's unit: `ms` in the units row"), "{m}");
        // An exciter figure from a few samples only: the rate decides.
        assert_eq!(time_scale(3.2, Some(1.37), true).unwrap().factor, Some(1e3));
        // s read as ms.
        assert_eq!(
            time_scale(3.2e6, Some(51e3), false).unwrap().factor,
            Some(1e-3)
        );
        // A plausible rate with an exciter far off: said, without a factor.
        let t = time_scale(3200.0, Some(2.0), true).unwrap();
        assert_eq!(t.factor, None);
        assert!(t.to_string().contains("check the time column"), "{t}");
    }
}
