//! The rocking model as an [`ode::System`](crate::ode::System): right-hand side, the eight
//! event functions, their chord slack and the resets, each edge as the vertical model's soil
//! element with its halves.

use super::idx::*;
use super::{Edge, RockingModel, State, ValleySlack, EVENTS_PER_EDGE, STATE_LEN};
use crate::angle::{sin_cos_small, SMALL_ANGLE_MAX_RAD};
use crate::model::{EventKind, Phase};
use crate::ode::{EventAction, Forcing, SpeedHooks, System, MAX_EVENTS};

/// The phases in their order as numbers (`Phase as usize`).
const PHASES: [Phase; 3] = [Phase::Loading, Phase::Unloading, Phase::Flight];

/// The event slots of one edge active in `phase` (bit `k` for kind `k`).
fn edge_mask(phase: Phase, plastic: bool) -> u32 {
    match phase {
        Phase::Loading => 1 << EventKind::ForcePeak as u32,
        Phase::Unloading if plastic => {
            (1 << EventKind::ForceValley as u32) | (1 << EventKind::LiftOff as u32)
        }
        Phase::Unloading => 1 << EventKind::LiftOff as u32,
        Phase::Flight => 1 << EventKind::Touchdown as u32,
    }
}

impl RockingModel {
    /// Soil forces of both edges in the current phases, N.
    #[inline(always)]
    fn soil_forces_n(&self, y: &State) -> [f64; 2] {
        [
            self.soil_force_in_phase(Edge::Front, self.phases[0], y),
            self.soil_force_in_phase(Edge::Rear, self.phases[1], y),
        ]
    }

    /// The accelerations of the plate's edges for the exciter's force and moment given, m/s².
    #[inline]
    fn edge_accelerations(&self, y: &State, f_ex: f64, m_ex: f64) -> [f64; 2] {
        self.accelerations(self.buffer_forces_n(y), self.soil_forces_n(y), f_ex, m_ex)[0]
    }

    /// The accelerations of the plate's edges at `(t, y)`, m/s².
    #[inline]
    fn exciter_edge_accelerations(&self, t: f64, y: &State) -> [f64; 2] {
        let forcing = self.exciter_forcing(t);
        self.edge_accelerations(y, forcing[0], self.exciter_moment_n_m(forcing))
    }

    /// Edge `e`'s valley function without its dead band, `-(k_e/2 z1±' + c_e/2 z1±'')`.
    #[inline]
    fn valley_rate(&self, e: usize, y: &State, edge_acc: f64) -> f64 {
        -(self.k_e * y[e * SIDE_LEN + V1] + self.c_e * edge_acc)
    }

    /// The valley functions' slack coefficients for the present phases, from the table
    /// [`valley_slack_table`](Self::valley_slack_table) made for every pair of phases.
    pub(super) fn update_valley_slack(&mut self) {
        let [front, rear] = self.phases.map(|p| p as usize);
        (self.valley_slack, self.valley_time_curvature) = self.valley_table[3 * front + rear];
    }

    /// The valley slack of every pair of phases (front, rear), index `3 front + rear` in
    /// [`Phase`] order: they depend on the phases alone, and an event would otherwise recompute
    /// them from nineteen evaluations of the function.
    pub(super) fn valley_slack_table(&self) -> [ValleySlack; 9] {
        let mut model = self.clone();
        let mut table = [([[0.0; STATE_LEN]; 2], [0.0; 2]); 9];
        for (k, entry) in table.iter_mut().enumerate() {
            model.phases = [PHASES[k / 3], PHASES[k % 3]];
            *entry = model.valley_slack_now();
        }
        table
    }

    /// Computes the valley functions' slack coefficients for the present phases (zero for an
    /// edge without a valley). A valley function is affine in the state and in `(F_ex, F_h)`:
    /// its coefficients are its changes from the zero state for a unit change of each (exact
    /// up to rounding).
    fn valley_slack_now(&self) -> ValleySlack {
        let mut out = ([[0.0; STATE_LEN]; 2], [0.0; 2]);
        for e in 0..2 {
            if !(self.plastic && self.phases[e] == Phase::Unloading) {
                continue;
            }
            let g = |y: &State, f_ex: f64, m_ex: f64| {
                self.valley_rate(e, y, self.edge_accelerations(y, f_ex, m_ex)[e])
            };
            let zero = [0.0; STATE_LEN];
            let g0 = g(&zero, 0.0, 0.0);
            let mut coef = [0.0; STATE_LEN];
            for (j, c) in coef.iter_mut().enumerate() {
                let mut unit = zero;
                unit[j] = 1.0;
                *c = (g(&unit, 0.0, 0.0) - g0).abs();
            }
            // With F_ex = A sin ψ and M_ex = -x_e A sin ψ + h_e s A cos ψ, the time part is
            // A ((g_F - x_e g_M) sin ψ + s h_e g_M cos ψ): its second derivative is at most θ²
            // times its amplitude.
            let (g_f, g_m) = (g(&zero, 1.0, 0.0) - g0, g(&zero, 0.0, 1.0) - g0);
            let amp = self.exciter_amp_n
                * (g_f - self.exciter_ahead_m * g_m).hypot(self.exciter_above_m * g_m);
            out.0[e] = coef;
            out.1[e] = amp * self.omega_rad_s * self.omega_rad_s / 8.0;
        }
        out
    }

    /// True when the two halves of the state are the same numbers and the edges are in the same
    /// phase: the rear is then a copy of the front, and switches with it.
    #[inline]
    fn mirrored(&self, y: &State) -> bool {
        self.phases[0] == self.phases[1] && y[..SIDE_LEN] == y[SIDE_LEN..]
    }

    /// The event functions; while the rear mirrors the front (see [`mirrored`](Self::mirrored))
    /// the rear's are reported as the front's but never below the least positive number. Equal
    /// functions would otherwise both reach zero in one step, and the integrator would locate
    /// the rear's again on a shorter bracket, at an instant up to the location tolerance
    /// earlier than the front's: not where the vertical model places the event. The rear
    /// switches with the front in [`on_event`](System::on_event) instead.
    #[inline]
    fn reported_events(&self, y: &State, edge_acc: impl Fn() -> [f64; 2], g: &mut [f64]) {
        self.events_with(y, edge_acc, g);
        if self.mirrored(y) {
            for k in 0..EVENTS_PER_EDGE {
                g[EVENTS_PER_EDGE + k] = g[k].max(f64::MIN_POSITIVE);
            }
        }
    }

    /// The event functions as they are, with the edge accelerations from `edge_acc` (called
    /// only when a valley is active).
    #[inline]
    fn events_with(&self, y: &State, edge_acc: impl Fn() -> [f64; 2], g: &mut [f64]) {
        g[..MAX_EVENTS].fill(0.0);
        let valley_active = self.plastic && self.phases.contains(&Phase::Unloading);
        let acc = if valley_active { edge_acc() } else { [0.0; 2] };
        for (e, &edge_acc) in acc.iter().enumerate() {
            let b = e * SIDE_LEN;
            let slot = |k: EventKind| e * EVENTS_PER_EDGE + k as usize;
            match self.phases[e] {
                Phase::Loading => {
                    // c_e z_p' = c_e F_b' / k_p, less the dead band (the vertical model's, halved).
                    g[slot(EventKind::ForcePeak)] =
                        self.c_e * y[b + V1] + self.k_e * y[b + ZE] - y[b + FL] + self.peak_bias_n;
                }
                Phase::Unloading => {
                    if self.plastic {
                        g[slot(EventKind::ForceValley)] =
                            self.rate_deadband_n_s + self.valley_rate(e, y, edge_acc);
                    }
                    g[slot(EventKind::LiftOff)] = self.k_e * y[b + ZE] + self.c_e * y[b + V1];
                }
                Phase::Flight => {
                    g[slot(EventKind::Touchdown)] = y[b + ZE] - (y[b + Z1] - y[b + ZP]);
                }
            }
        }
    }

    /// Edge `edge`'s event function of `kind` alone, as [`events_with`](Self::events_with)
    /// writes it (0 when the edge's phase does not have it).
    #[inline]
    fn edge_event(&self, edge: Edge, kind: EventKind, t: f64, y: &State) -> f64 {
        let (e, b) = (edge.index(), edge.base());
        match (self.phases[e], kind) {
            (Phase::Loading, EventKind::ForcePeak) => {
                self.c_e * y[b + V1] + self.k_e * y[b + ZE] - y[b + FL] + self.peak_bias_n
            }
            (Phase::Unloading, EventKind::ForceValley) if self.plastic => {
                let acc = self.exciter_edge_accelerations(t, y)[e];
                self.rate_deadband_n_s + self.valley_rate(e, y, acc)
            }
            (Phase::Unloading, EventKind::LiftOff) => self.k_e * y[b + ZE] + self.c_e * y[b + V1],
            (Phase::Flight, EventKind::Touchdown) => y[b + ZE] - (y[b + Z1] - y[b + ZP]),
            _ => 0.0,
        }
    }

    /// Edge `e`'s reset for its event `kind`, as the vertical model's.
    fn reset(&mut self, e: usize, kind: EventKind, y: &mut State) {
        let b = e * SIDE_LEN;
        self.phases[e] = match kind {
            // F_b = F_L = c_e z1' + k_e z_e at the peak: continuous into U.
            EventKind::ForcePeak => Phase::Unloading,
            // Re-arm the plastic spring at the present force; the peak function's expression,
            // so that function starts at exactly zero.
            EventKind::ForceValley => {
                y[b + FL] = self.c_e * y[b + V1] + self.k_e * y[b + ZE];
                Phase::Loading
            }
            // The surface leaves with the edge: the gap starts at exactly zero.
            EventKind::LiftOff => {
                y[b + ZE] = y[b + Z1] - y[b + ZP];
                Phase::Flight
            }
            // Contact again: F_b = 0 continuous through the series spring, or the Kelvin–Voigt
            // impact jump for elastic soil.
            EventKind::Touchdown => {
                y[b + ZE] = y[b + Z1] - y[b + ZP];
                if self.plastic {
                    y[b + FL] = 0.0;
                    Phase::Loading
                } else {
                    Phase::Unloading
                }
            }
        };
    }
}

impl System<STATE_LEN> for RockingModel {
    #[inline]
    fn rhs(&self, t: f64, y: &State, d: &mut State) {
        self.rhs_forced(t, self.exciter_forcing(t), y, d)
    }

    fn num_events(&self) -> usize {
        2 * EVENTS_PER_EDGE
    }

    fn active_events(&self) -> u32 {
        edge_mask(self.phases[0], self.plastic)
            | edge_mask(self.phases[1], self.plastic) << EVENTS_PER_EDGE
    }

    #[inline]
    fn events(&self, t: f64, y: &State, g: &mut [f64]) {
        self.reported_events(y, || self.exciter_edge_accelerations(t, y), g)
    }

    /// The located edge's reset; and the other edge's, when its event of the same kind is
    /// active and its function at or below zero at this instant: it crossed with the located
    /// one (to within the location tolerance), and left unarmed at a non-positive value it
    /// would never fire. Only the same kind: an edge that has just switched on its own starts
    /// its new phase's function at zero (after a lift-off the gap grows from zero with zero
    /// rate), which is no crossing.
    fn on_event(&mut self, event: usize, t: f64, y: &mut State) -> EventAction {
        let (edge, kind) = Edge::of_slot(event);
        let mut g = [0.0; MAX_EVENTS];
        self.events_with(y, || self.exciter_edge_accelerations(t, y), &mut g);
        let other = edge.other();
        let slot = other.slot(kind);
        let twin = (self.active_events() & (1 << slot) != 0 && g[slot] <= 0.0).then_some(kind);
        self.switched = [None; 2];
        self.reset(edge.index(), kind, y);
        self.switched[edge.index()] = Some(kind);
        if let Some(k) = twin {
            self.reset(other.index(), k, y);
            self.switched[other.index()] = Some(k);
        }
        self.update_valley_slack();
        EventAction::Continue
    }

    fn scale(&self) -> State {
        self.scale
    }
}

impl SpeedHooks<STATE_LEN> for RockingModel {
    /// The exciter force `F_ex(t)`, N, and its quadrature `m_e e θ² cos(θt + φ0)` for the
    /// horizontal force (0 when the exciter has no height: then it is not needed).
    #[inline]
    fn forcing(&self, t: f64) -> Forcing {
        self.exciter_forcing(t)
    }

    /// The forcing at `t + dt` by angle addition from one `sin_cos` at `t`, `F_ex` as the
    /// vertical model's (to the bit) and its quadrature beside it.
    #[inline]
    fn forcings_after<const K: usize>(&self, t: f64, offsets_s: &[f64; K], out: &mut [Forcing; K])
    where
        Self: Sized,
    {
        let (s0, c0) = self.exciter_sin_cos(t);
        let quad = self.exciter_above_m != 0.0;
        for (o, &dt) in out.iter_mut().zip(offsets_s) {
            let x = self.omega_rad_s * dt;
            *o = if x.abs() <= SMALL_ANGLE_MAX_RAD {
                let (s, c) = sin_cos_small(x);
                let a = self.exciter_amp_n;
                [
                    a * (s0 * c + c0 * s),
                    if quad { a * (c0 * c - s0 * s) } else { 0.0 },
                ]
            } else {
                self.exciter_forcing(t + dt)
            };
        }
    }

    /// The right-hand side for the forcing given, `F_ex` and the quadrature that makes `F_h`.
    #[inline(always)]
    fn rhs_forced(&self, _t: f64, forcing: Forcing, y: &State, d: &mut State) {
        let f_ex = forcing[0];
        let m_ex = self.exciter_moment_n_m(forcing);
        let f_r = self.buffer_forces_n(y);
        let mut f_b = [0.0; 2];
        for (e, f_b_e) in f_b.iter_mut().enumerate() {
            let b = e * SIDE_LEN;
            let v1 = y[b + V1];
            let (force, dze, dzp, dfl) = match self.phases[e] {
                Phase::Loading => {
                    let force = y[b + FL];
                    let dze = (force - self.k_e * y[b + ZE]) * self.inv_c_e;
                    let dzp = v1 - dze;
                    (force, dze, dzp, self.k_p * dzp)
                }
                Phase::Unloading => (self.k_e * y[b + ZE] + self.c_e * v1, v1, 0.0, 0.0),
                Phase::Flight => (0.0, -self.relax_rate_per_s * y[b + ZE], 0.0, 0.0),
            };
            *f_b_e = force;
            d[b + Z1] = v1;
            d[b + Z2] = y[b + V2];
            d[b + ZE] = dze;
            d[b + ZP] = dzp;
            d[b + FL] = dfl;
            d[b + WSOIL] = force * v1;
        }
        let [a_edge, a_frame] = self.accelerations(f_r, f_b, f_ex, m_ex);
        d[FRONT + V1] = a_edge[0];
        d[REAR + V1] = a_edge[1];
        d[FRONT + V2] = a_frame[0];
        d[REAR + V2] = a_frame[1];
    }

    /// One function, as [`events`](Self::events) reports it: only a valley needs the exciter
    /// and the accelerations, so locating a touchdown, lift-off or peak computes neither.
    #[inline]
    fn event(&self, i: usize, t: f64, y: &State) -> f64 {
        let (edge, kind) = Edge::of_slot(i);
        if edge == Edge::Rear && self.mirrored(y) {
            self.edge_event(Edge::Front, kind, t, y)
                .max(f64::MIN_POSITIVE)
        } else {
            self.edge_event(edge, kind, t, y)
        }
    }

    /// The valleys' `F_b±'` need the edge accelerations, which `dydt` already holds (computed by
    /// the same expressions as in [`events`](Self::events), so bit for bit the same).
    #[inline]
    fn events_with_rate(&self, _t: f64, y: &State, dydt: &State, g: &mut [f64]) {
        self.reported_events(y, || [dydt[FRONT + V1], dydt[REAR + V1]], g)
    }

    /// Every event function is affine in the state; only the valleys' have a time part (the
    /// exciter's forces through the edge acceleration). Coefficients as in
    /// [`events`](Self::events); the valleys' from `update_valley_slack`.
    fn event_chord_slack(&self, i: usize, dev: &State, h_s: f64) -> Option<f64> {
        let (edge, kind) = Edge::of_slot(i);
        let (e, b) = (edge.index(), edge.base());
        let slack = match kind {
            EventKind::ForcePeak => self.c_e * dev[b + V1] + self.k_e * dev[b + ZE] + dev[b + FL],
            EventKind::ForceValley => {
                let state: f64 = self.valley_slack[e]
                    .iter()
                    .zip(dev)
                    .map(|(c, d)| c * d)
                    .sum();
                state + self.valley_time_curvature[e] * h_s * h_s
            }
            EventKind::LiftOff => self.k_e * dev[b + ZE] + self.c_e * dev[b + V1],
            EventKind::Touchdown => dev[b + ZE] + dev[b + Z1] + dev[b + ZP],
        };
        Some(slack)
    }
}
