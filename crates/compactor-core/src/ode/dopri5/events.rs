//! Event location: the earliest sign change of an active event function inside an accepted
//! step (interior samples, a cheap bound test first, a golden-section search for a grazing
//! minimum), refined by Illinois on the dense output.

use super::Dopri5;
use crate::ode::system::{SpeedHooks, MAX_EVENTS, MAX_EVENT_SAMPLES};

impl<const N: usize> Dopri5<N> {
    /// The earliest event in `[t_old, t_end]`. Updates `g_prev` to the values at `t_end` when
    /// there is none.
    ///
    /// Each active event function is sampled at the step's end and at `event_samples` interior
    /// points of the dense output. An event is found where a sample interval goes from `> 0` to
    /// `<= 0`, and also where the samples have an interior local minimum above zero but the
    /// function dips to zero between them (a grazing contact): the minimum is then searched on
    /// the dense output. When one event is located, every other active function is evaluated at
    /// that instant: one that is already `<= 0` crossed first and wins.
    ///
    /// A function that is not strictly positive at the start of the first step after a reset is
    /// probed a little later (`PROBE` of the first sample interval): if it has risen by then, it
    /// is armed from there. So a function that starts at exactly zero after a reset and moves
    /// away never fires at the reset, while one that rises and falls back within the first
    /// interval (a short flight) is still caught.
    pub(super) fn find_event<S: SpeedHooks<N>>(
        &mut self,
        sys: &S,
        t_old: f64,
        t_end: f64,
    ) -> Option<(usize, f64)> {
        const PROBE: f64 = 1e-3;
        let m = self.num_events;
        if m == 0 || self.active == 0 {
            return None;
        }
        let mut g_end = [0.0; MAX_EVENTS];
        if t_end == t_old + self.dense_h {
            // f_new is f(t_end, y_new) exactly: the last stage was evaluated there.
            sys.events_with_rate(t_end, &self.y_new, &self.f_new, &mut g_end[..m]);
        } else {
            sys.events(t_end, &self.y_new, &mut g_end[..m]);
        }
        if self.no_event_possible(sys, t_end - t_old, &g_end) {
            // What the full search below would conclude, without its interior samples.
            self.fresh = false;
            self.g_prev = g_end; // whole arrays: a fixed-size copy, not a memcpy call
            return None;
        }
        let n = self.tol.event_samples + 1;
        let mut y_s = [0.0; N];
        // Sample times and values; row 0 is the start (per event: t_a, g_prev).
        let mut ts = [0.0; MAX_EVENT_SAMPLES + 2];
        let mut gs = [[0.0; MAX_EVENTS]; MAX_EVENT_SAMPLES + 2];
        let mut t_a = [t_old; MAX_EVENTS];
        if self.fresh {
            self.fresh = false;
            let t_probe = t_old + PROBE * (t_end - t_old) / n as f64;
            self.interpolate(t_probe, &mut y_s);
            sys.events(t_probe, &y_s, &mut self.g_tmp[..m]);
            for i in 0..m {
                if self.g_prev[i] <= 0.0 && self.g_tmp[i] > 0.0 {
                    self.g_prev[i] = self.g_tmp[i];
                    t_a[i] = t_probe;
                }
            }
        }
        ts[0] = t_old;
        gs[0] = self.g_prev;
        for j in 1..=n {
            let t_s = if j == n {
                t_end
            } else {
                t_old + (t_end - t_old) * (j as f64 / n as f64)
            };
            ts[j] = t_s;
            if j == n {
                gs[j] = g_end;
            } else {
                self.interpolate(t_s, &mut y_s);
                sys.events(t_s, &y_s, &mut gs[j][..m]);
            }
        }
        let mut best: Option<(usize, f64)> = None;
        for i in 0..m {
            if self.active & (1 << i) == 0 {
                continue;
            }
            let start = |k: usize| if k == 0 { t_a[i] } else { ts[k] };
            // First sign change, and the interval it is in.
            let mut cross = None;
            for k in 1..=n {
                if gs[k - 1][i] > 0.0 && gs[k][i] <= 0.0 {
                    cross = Some(k);
                    break;
                }
            }
            let mut root =
                cross.map(|k| self.locate(sys, i, start(k - 1), ts[k], gs[k - 1][i], gs[k][i]));
            // Grazing dips before that interval: interior local minima of the samples, and a
            // minimum inside the first interval when the function falls at the step's start.
            let last = cross.map_or(n, |k| k - 1);
            if cross != Some(1) && gs[0][i] > 0.0 && gs[1][i] > 0.0 && gs[1][i] > gs[0][i] {
                let t0 = start(0);
                let t_probe = t0 + 1e-3 * (ts[1] - t0);
                self.interpolate(t_probe, &mut y_s);
                if sys.event(i, t_probe, &y_s) < gs[0][i] {
                    let (t_min, g_min) = self.minimize(sys, i, t0, ts[1]);
                    if g_min <= 0.0 {
                        let r = self.locate(sys, i, t0, t_min, gs[0][i], g_min);
                        if root.is_none_or(|t| r < t) {
                            root = Some(r);
                        }
                    }
                }
            }
            // ... and inside the last interval when the function rises again at the step's end.
            if cross.is_none() && gs[n][i] > 0.0 && gs[n - 1][i] > gs[n][i] {
                let t1 = ts[n - 1].max(start(n - 1));
                let t_probe = t_end - 1e-3 * (t_end - t1);
                self.interpolate(t_probe, &mut y_s);
                if sys.event(i, t_probe, &y_s) < gs[n][i] {
                    let (t_min, g_min) = self.minimize(sys, i, t1, t_end);
                    if g_min <= 0.0 {
                        let r = self.locate(sys, i, t1, t_min, gs[n - 1][i], g_min);
                        if root.is_none_or(|t| r < t) {
                            root = Some(r);
                        }
                    }
                }
            }
            for k in 1..last {
                let (g0, g1, g2) = (gs[k - 1][i], gs[k][i], gs[k + 1][i]);
                if g0 > 0.0 && g1 > 0.0 && g2 > 0.0 && g1 <= g0 && g1 <= g2 {
                    let (t_min, g_min) = self.minimize(sys, i, start(k - 1), ts[k + 1]);
                    if g_min <= 0.0 {
                        let r = self.locate(sys, i, start(k - 1), t_min, g0, g_min);
                        if root.is_none_or(|t| r < t) {
                            root = Some(r);
                        }
                        break;
                    }
                }
            }
            if let Some(r) = root {
                if best.is_none_or(|(_, tb)| r < tb) {
                    best = Some((i, r));
                }
            }
        }
        // Every other active function at the chosen instant: one already at or below zero
        // crossed earlier (its crossing was hidden inside a sample interval).
        if let Some((i_best, t_best)) = best {
            self.interpolate(t_best, &mut y_s);
            sys.events(t_best, &y_s, &mut self.g_tmp[..m]);
            let g_at = self.g_tmp;
            let mut out = (i_best, t_best);
            for i in 0..m {
                if i == i_best || self.active & (1 << i) == 0 || g_at[i] > 0.0 {
                    continue;
                }
                // The last sample before t_best where function i was positive.
                let mut k = 0;
                while k < n && ts[k + 1] < t_best && gs[k + 1][i] > 0.0 {
                    k += 1;
                }
                let t0 = if k == 0 { t_a[i] } else { ts[k] };
                if gs[k][i] > 0.0 && t0 < t_best {
                    let r = self.locate(sys, i, t0, t_best, gs[k][i], g_at[i]);
                    if r < out.1 {
                        out = (i, r);
                    }
                }
            }
            return Some(out);
        }
        self.g_prev = gs[n];
        None
    }

    /// The cheap bound test before the interior samples: true when no active event function can
    /// reach zero inside the step, so [`find_event`](Self::find_event) would find nothing.
    ///
    /// Each component of the dense output stays within `dev_i = (|r2| + |r3| + |r4|/4) / 4` of
    /// its chord (`θ(1-θ) <= 1/4` in `y(θ) = r0 + θ r1 + θ(1-θ)(r2 + θ(r3 + (1-θ) r4))`); the
    /// system turns that into how far each function can fall below its own chord
    /// ([`System::event_chord_slack`]). When both ends of every active function are above twice
    /// that slack (a margin for rounding), the function is positive on the whole step. A system
    /// that gives no slack is always searched in full.
    fn no_event_possible<S: SpeedHooks<N>>(
        &self,
        sys: &S,
        h: f64,
        g_end: &[f64; MAX_EVENTS],
    ) -> bool {
        let r = &self.rcont;
        let mut dev = [0.0; N];
        for i in 0..N {
            dev[i] = 0.25 * (r[2][i].abs() + r[3][i].abs() + 0.25 * r[4][i].abs());
        }
        (0..self.num_events)
            .filter(|&i| self.active & (1 << i) != 0)
            .all(|i| match sys.event_chord_slack(i, &dev, h) {
                Some(slack) => self.g_prev[i].min(g_end[i]) > 2.0 * slack,
                None => false,
            })
    }

    /// Golden-section search for the minimum of event function `i` on `[a, b]` (dense output).
    fn minimize<S: SpeedHooks<N>>(
        &mut self,
        sys: &S,
        i: usize,
        mut a: f64,
        mut b: f64,
    ) -> (f64, f64) {
        const R: f64 = 0.618_033_988_749_894_8;
        let mut y = [0.0; N];
        let mut eval = |s: &mut Self, t: f64| {
            s.interpolate(t, &mut y);
            sys.event(i, t, &y)
        };
        let mut c = b - R * (b - a);
        let mut d = a + R * (b - a);
        let mut gc = eval(self, c);
        let mut gd = eval(self, d);
        for _ in 0..40 {
            if gc.min(gd) <= 0.0 || b - a <= self.tol.event_time_tol_s {
                break;
            }
            if gc < gd {
                b = d;
                d = c;
                gd = gc;
                c = b - R * (b - a);
                gc = eval(self, c);
            } else {
                a = c;
                c = d;
                gc = gd;
                d = a + R * (b - a);
                gd = eval(self, d);
            }
        }
        if gc <= gd {
            (c, gc)
        } else {
            (d, gd)
        }
    }

    /// Illinois (modified regula falsi) on the dense output: `g_i(a) > 0 >= g_i(b)`. Stops at
    /// a bracket of `event_time_tol_s`, or of two adjacent floats where the clock cannot
    /// resolve the tolerance.
    fn locate<S: SpeedHooks<N>>(
        &mut self,
        sys: &S,
        i: usize,
        mut a: f64,
        mut b: f64,
        mut ga: f64,
        mut gb: f64,
    ) -> f64 {
        let mut y = [0.0; N];
        let mut side = 0i8;
        for _ in 0..200 {
            if b - a <= self.tol.event_time_tol_s {
                break;
            }
            let mut c = (a * gb - b * ga) / (gb - ga);
            if !(c > a && c < b) {
                c = 0.5 * (a + b);
                // a and b adjacent floats: late in a long run (t = 1e4 s, an ulp of 2e-12 s)
                // the tolerance can lie below the clock's resolution.
                if !(c > a && c < b) {
                    break;
                }
            }
            self.interpolate(c, &mut y);
            let gc = sys.event(i, c, &y);
            if gc > 0.0 {
                a = c;
                ga = gc;
                if side == 1 {
                    gb *= 0.5;
                }
                side = 1;
            } else {
                b = c;
                gb = gc;
                if side == -1 {
                    ga *= 0.5;
                }
                side = -1;
            }
        }
        // The first point at or after the crossing: the event is never placed before it.
        b
    }
}
