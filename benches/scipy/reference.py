#!/usr/bin/env python3
"""SciPy reference implementation of the compactor model of /work/shared/MODEL.md.

2-DOF plate compactor (plate z1, frame z2, z positive downward) on Kelvin-Voigt soil (k_e, c_e)
with a plastic spring k_p in series, active only while loading.  Hybrid system, three phases:

  L  loading   (contact, F_b' > 0):  c_e F_b' = k_p [c_e z1' + k_e (z1 - z_p) - F_b],  z_p' = F_b'/k_p
  U  unloading (contact, F_b' <= 0): F_b = k_e (z1 - z_p) + c_e z1',                 z_p' = 0
  F  flight    (no contact):         F_b = 0,  c_e z_e' = -k_e z_e,                   z_p' = 0

Events (each terminal; the integration restarts from the event state in the new phase):
  L -> U  F_b' crosses zero downward (force peak)
  U -> L  F_b' crosses zero upward   (force valley in contact)
  U -> F  F_b  crosses zero downward (lift-off)
  F -> L  z1 - z0 crosses zero upward, z0 = z_e + z_p (touchdown)

State y = [z1, v1, z2, v2, z_e, z_p, F_L]  (F_L: the soil force, integrated in L, tracked in U).
Start: static equilibrium in contact, at rest, phase U; exciter on at t = 0 at full frequency.
Every solve_ivp call also stops at each period boundary t_k = k T (the stroboscopic section the
converged protocol samples), so one call never spans two periods.

solve_ivp(method='DOP853' (default) or 'RK45', rtol=1e-8, atol per component, events=...,
dense_output=False).  The right-hand sides use plain Python floats and precomputed constants.

  python3 reference.py --periods 200 --freq 51 --m-a 0           # wall time per period
  python3 reference.py --periods 200 --freq 30 --m-a 2000 --repeat 3
"""
import argparse
import math
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

G = 9.81

# Table 1, frame 1 (scenarios/frame1.toml)
FRAME1 = dict(m_f=385.0, m_b=295.0, m_e=20.0, e=0.032, k_r=2.0e6, c_r=15000.0,
              k_e=5.7e7, c_e=2.3e5, k_p=3.2e8, phi0=0.0)

PH_L, PH_U, PH_F = "L", "U", "F"


class Model:
    def __init__(self, freq, m_a, p=FRAME1, method="DOP853", rtol=1e-8, atol=None):
        self.freq = float(freq)
        self.T = 1.0 / self.freq
        self.th = 2.0 * math.pi * self.freq
        self.p = dict(p)
        self.m_a = float(m_a)
        self.M1 = p["m_b"] + p["m_e"]
        self.M2 = p["m_f"] + self.m_a
        self.method = method
        self.rtol = rtol
        # absolute tolerances per component: positions (m), velocities (m/s), force (N); each is
        # ~1e-8 of the component's scale (mm, 0.1-1 m/s, 1e5 N), so rtol governs; tightening them
        # 100x changes peak F_b and z1 - z2 by < 1e-7 relative and costs 10-25 % more time
        self.atol = np.array(atol if atol is not None else
                             [1e-11, 1e-9, 1e-11, 1e-9, 1e-11, 1e-11, 1e-3])
        self._build()

    def _build(self):
        p = self.p
        M1, M2 = self.M1, self.M2
        iM1, iM2 = 1.0 / M1, 1.0 / M2
        kr, cr, ke, ce, kp = p["k_r"], p["c_r"], p["k_e"], p["c_e"], p["k_p"]
        th, phi0 = self.th, p["phi0"]
        amp = p["m_e"] * p["e"] * th * th
        kpce = kp / ce
        ikp = 1.0 / kp
        kece = ke / ce
        sin = math.sin
        g = G

        def rhs_U(t, y):
            z1, v1, z2, v2, ze, zp, FL = y
            Fr = cr * (v1 - v2) + kr * (z1 - z2)
            Fb = ke * (z1 - zp) + ce * v1
            a1 = g - (Fr + amp * sin(th * t + phi0) + Fb) * iM1
            return [v1, a1, v2, g + Fr * iM2, v1, 0.0, ke * v1 + ce * a1]

        def rhs_L(t, y):
            z1, v1, z2, v2, ze, zp, FL = y
            Fr = cr * (v1 - v2) + kr * (z1 - z2)
            a1 = g - (Fr + amp * sin(th * t + phi0) + FL) * iM1
            dF = kpce * (ce * v1 + ke * (z1 - zp) - FL)
            dzp = dF * ikp
            return [v1, a1, v2, g + Fr * iM2, v1 - dzp, dzp, dF]

        def rhs_F(t, y):
            z1, v1, z2, v2, ze, zp, FL = y
            Fr = cr * (v1 - v2) + kr * (z1 - z2)
            a1 = g - (Fr + amp * sin(th * t + phi0)) * iM1
            return [v1, a1, v2, g + Fr * iM2, -kece * ze, 0.0, 0.0]

        # L -> U: F_b' (proportional to c_e z1' + k_e (z1 - z_p) - F_b) crosses zero downward
        def ev_LU(t, y):
            return ce * y[1] + ke * (y[0] - y[5]) - y[6]
        ev_LU.terminal = True
        ev_LU.direction = -1

        # U -> L: F_b' = k_e z1' + c_e z1'' crosses zero upward
        def ev_UL(t, y):
            z1, v1, z2, v2, ze, zp, FL = y
            Fr = cr * (v1 - v2) + kr * (z1 - z2)
            Fb = ke * (z1 - zp) + ce * v1
            a1 = g - (Fr + amp * sin(th * t + phi0) + Fb) * iM1
            return ke * v1 + ce * a1
        ev_UL.terminal = True
        ev_UL.direction = 1

        # U -> F: F_b crosses zero downward
        def ev_UF(t, y):
            return ke * (y[0] - y[5]) + ce * y[1]
        ev_UF.terminal = True
        ev_UF.direction = -1

        # F -> L: z1 - (z_e + z_p) crosses zero upward
        def ev_FL(t, y):
            return y[0] - y[4] - y[5]
        ev_FL.terminal = True
        ev_FL.direction = 1

        self.rhs = {PH_L: rhs_L, PH_U: rhs_U, PH_F: rhs_F}
        self.events = {PH_L: [ev_LU], PH_U: [ev_UL, ev_UF], PH_F: [ev_FL]}
        # target phase for event index i of each phase
        self.next_phase = {PH_L: [PH_U], PH_U: [PH_L, PH_F], PH_F: [PH_L]}
        self.ke, self.ce = ke, ce

    def initial_state(self):
        p = self.p
        Fb = (self.M1 + self.M2) * G
        ze = Fb / p["k_e"]
        zp = Fb / p["k_p"]
        z1 = ze + zp
        # frame equilibrium 0 = M2 g + k_r (z1 - z2), i.e. k_r (z2 - z1) = (m_f + m_a) g
        z2 = z1 + self.M2 * G / p["k_r"]
        return [z1, 0.0, z2, 0.0, ze, zp, Fb], PH_U

    def reset(self, phase, y):
        """State at entry into `phase` (continuous: only the bookkeeping components move)."""
        z1, v1, z2, v2, ze, zp, FL = y
        if phase == PH_L:
            if self._from == PH_F:
                FL = 0.0                       # touchdown: series spring starts at zero force
            else:
                FL = self.ke * (z1 - zp) + self.ce * v1   # valley: re-arm at the present force
            ze = z1 - zp
        elif phase == PH_U:
            ze = z1 - zp                       # peak: F_b = k_e z_e + c_e z1' continuous
        elif phase == PH_F:
            ze = z1 - zp
            FL = 0.0
        return [z1, v1, z2, v2, ze, zp, FL]

    def run(self, periods, record=False):
        y, phase = self.initial_state()
        t = 0.0
        T = self.T
        nfev = nsteps = nev = 0
        section = [] if record else None
        peaks = []
        for k in range(periods):
            t_end = (k + 1) * T
            n_in_period = 0
            peak = 0.0
            while True:
                sol = solve_ivp(self.rhs[phase], (t, t_end), y, method=self.method,
                                rtol=self.rtol, atol=self.atol, events=self.events[phase],
                                dense_output=False)
                if sol.status < 0:
                    raise RuntimeError(f"solve_ivp failed at t={t}: {sol.message}")
                nfev += sol.nfev
                nsteps += len(sol.t) - 1
                if record:
                    Y = sol.y
                    if phase == PH_L:
                        peak = max(peak, float(Y[6].max()))
                    elif phase == PH_U:
                        peak = max(peak, float((self.ke * (Y[0] - Y[5]) + self.ce * Y[1]).max()))
                t = float(sol.t[-1])
                y = [float(v) for v in sol.y[:, -1]]
                if sol.status == 1:            # a terminal event
                    idx = next(i for i, te in enumerate(sol.t_events) if len(te))
                    self._from = phase
                    phase = self.next_phase[phase][idx]
                    y = self.reset(phase, y)
                    nev += 1
                    n_in_period += 1
                    if n_in_period > 200:
                        raise RuntimeError(f"event chatter near t={t}")
                    if t >= t_end:
                        break
                    continue
                break                          # reached the period boundary
            t = t_end
            if record:
                z1, v1, z2, v2, ze, zp, FL = y
                Fb = {PH_L: FL, PH_U: self.ke * (z1 - zp) + self.ce * v1, PH_F: 0.0}[phase]
                section.append((k + 1, phase, z1 - z2, v1, v2, Fb, z1 - ze - zp, ze))
                peaks.append(peak)
        return dict(nfev=nfev, steps=nsteps, events=nev, section=section, peaks=peaks, y=y,
                    phase=phase)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--periods", type=int, default=200)
    ap.add_argument("--freq", type=float, default=51.0)
    ap.add_argument("--m-a", type=float, default=0.0)
    ap.add_argument("--method", default="DOP853", choices=["DOP853", "RK45"])
    ap.add_argument("--rtol", type=float, default=1e-8)
    ap.add_argument("--repeat", type=int, default=1, help="run N times, report the fastest")
    ap.add_argument("--show", type=int, default=0,
                    help="print the last N Poincare points and per-period peak forces")
    a = ap.parse_args()
    m = Model(a.freq, a.m_a, method=a.method, rtol=a.rtol)
    best = math.inf
    for _ in range(a.repeat):
        t0 = time.perf_counter()
        r = m.run(a.periods, record=a.show > 0)
        dt = time.perf_counter() - t0
        best = min(best, dt)
    if a.show:
        for row, pk in zip(r["section"][-a.show:], r["peaks"][-a.show:]):
            k, ph, rel, v1, v2, Fb, gap, ze = row
            print(f"k={k} phase={ph} z1-z2={rel:.9e} v1={v1:.9e} v2={v2:.9e} Fb={Fb:.6e} "
                  f"gap={-gap:.3e} peakFb={pk:.6e}")
    print(f"scipy {a.method} rtol={a.rtol:g} f={a.freq:g} Hz m_a={a.m_a:g} kg: {a.periods} periods "
          f"in {best:.3f} s (fastest of {a.repeat}), {1e3 * best / a.periods:.3f} ms/period, "
          f"{r['steps'] / a.periods:.1f} steps/period, {r['events'] / a.periods:.2f} events/period, "
          f"{r['nfev'] / a.periods:.0f} rhs/period")
    print(f"MS_PER_PERIOD {1e3 * best / a.periods:.6f}")


if __name__ == "__main__":
    sys.exit(main())
