#!/usr/bin/env python3
"""Independent reference values for tests/hopping.rs: hopping orbits of the hybrid model.

The hybrid model (docs/MODEL.md, "Hopping: the hybrid model") integrated with event
location by SciPy, sharing no code with the crate:

- contact: system "norm" as an explicit ODE in (theta, p, w), with the drift x = int w;
  lift-off is the terminal event theta = 0 (falling), a singular force balance
  S - xi u C = 0 the terminal event that aborts;
- flight: z'' = (-1 + eta sin tau) / gamma integrated numerically (not in closed form),
  w constant; touchdown is the terminal event z = 0 (falling); then contact resumes with
  theta = 0, p = -z' (the vertical velocity carried over, n continuous);
- DOP853 with rtol 1e-12, atol 1e-12 and max_step 2 pi / 256 (so no event pair is
  missed within a step);
- the orbit: scipy.optimize.fsolve (xtol 1e-13) on P^m(y) - y, with y = (theta, p, w) in
  contact and (-z, -z', w) in flight, started from the crate's state rounded to three
  digits and its period m (table START: a Python transient of tens of periods from rest
  costs minutes a case at this accuracy; the rounding leaves the fixed point to SciPy);
  mean_w and the flight fraction over the m periods, and the largest eigenvalue modulus
  of the m-period map's Jacobian by central differences (step 1e-6), its stability.

Run: python3 tests/reference/hopping_scipy.py > tests/reference/hopping_scipy.json
(needs numpy and scipy, `pip install scipy`; about a minute a case; not run by CI: the
Rust test reads the committed JSON). `python3 tests/reference/hopping_scipy.py NAME ...`
prints only the cases named (one JSON object each), to run them in parallel.
"""
import json
import math

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, fsolve

from full_model_scipy import groups  # the same dimensionless groups (docs/MODEL.md)

TAU = 2 * math.pi
MAX_STEP = TAU / 256
RTOL, ATOL = 1e-12, 1e-12


class Singular(Exception):
    pass


class Hybrid:
    def __init__(self, G):
        self.G = G
        a, eps = G["alpha"], G["eps"]
        self.sig, self.chi = math.sin(a), math.cos(a)
        self.kappa = eps * G["gam"] * self.chi / self.sig
        phi_e = brentq(lambda ph: ph * self.sig / eps - math.sin(a + ph), 0.0,
                       math.pi / 2 - a, xtol=1e-16)
        self.theta_e = phi_e / eps

    def parts(self, th, p, w):
        G = self.G
        S = math.sin(G["alpha"] + G["eps"] * th) / self.sig
        C = math.cos(G["alpha"] + G["eps"] * th) / self.chi
        u = w + p * C
        return S, C, u, S - G["xi"] * u * C

    def contact_rhs(self, t, y):
        G = self.G
        th, p, w, _ = y
        S, C, u, den = self.parts(th, p, w)
        n = th / den
        dp = -(n - 1 + G["eta"] * math.sin(t) + self.kappa * p * p * C) / (G["gam"] * S)
        return [p, dp, -G["lam"] * n * u, w]

    def flight_rhs(self, t, y):
        G = self.G
        return [y[1], (-1 + G["eta"] * math.sin(t)) / G["gam"], 0.0, y[2]]

    def run(self, y, t0, t1):
        """Unified state y at t0 -> (state at t1, drift, flight time)."""
        q, v, w = y
        flying = q < 0 or (q == 0 and v < 0)
        x, flight, t = 0.0, 0.0, t0
        events = 0
        while t < t1 - 1e-14:
            if flying:
                ev = lambda tt, s: s[0]
                ev.terminal, ev.direction = True, -1
                sol = solve_ivp(self.flight_rhs, (t, t1), [-q, -v, w, x], method="DOP853",
                                rtol=RTOL, atol=ATOL, max_step=MAX_STEP, events=ev)
                z, zd, w, x = sol.y[:, -1]
                flight += sol.t[-1] - t
                t = sol.t[-1]
                if sol.status == 1:
                    q, v, flying = 0.0, -zd, False
                else:
                    q, v = -z, -zd
            else:
                lift = lambda tt, s: s[0]
                lift.terminal, lift.direction = True, -1
                sing = lambda tt, s: self.parts(*s[:3])[3]
                sing.terminal, sing.direction = True, -1
                sol = solve_ivp(self.contact_rhs, (t, t1), [q, v, w, x], method="DOP853",
                                rtol=RTOL, atol=ATOL, max_step=MAX_STEP, events=[lift, sing])
                th, p, w, x = sol.y[:, -1]
                t = sol.t[-1]
                if sol.status == 1 and len(sol.t_events[1]) > 0:
                    raise Singular(t)
                if sol.status == 1:
                    q, v, flying = 0.0, p, True
                    events += 1
                else:
                    q, v = th, p
            if events > 64 * (t1 - t0) / TAU + 64:
                raise Singular(t)
        return np.array([q, v, w]), x, flight


def motion(case, start, m):
    G = groups(*case)
    H = Hybrid(G)
    F = lambda yy: H.run(np.asarray(yy), 0.0, TAU * m)[0] - np.asarray(yy)
    y = fsolve(F, np.asarray(start), xtol=1e-13)
    end, x, flight = H.run(y, 0.0, TAU * m)
    jac = np.zeros((3, 3))
    for j in range(3):
        d = 1e-6 * (1 + abs(y[j]))
        yp, ym = y.copy(), y.copy()
        yp[j] += d
        ym[j] -= d
        jac[:, j] = (H.run(yp, 0.0, TAU * m)[0] - H.run(ym, 0.0, TAU * m)[0]) / (2 * d)
    return dict(period_multiple=m, mean_w=x / (TAU * m), flight_fraction=flight / (TAU * m),
                residual=float(np.max(np.abs(end - y))), y0=[float(v) for v in y],
                floquet_max=float(max(abs(np.linalg.eigvals(jac)))),
                gamma=G["gam"], xi=G["xi"], lam=G["lam"], eps=G["eps"])


# (M g, L mm, mu s/m, k mN·m, alpha deg, g m/s², f Hz, eta)
CASES = {
    "mu1_10hz_eta05": (10.5, 8, 1.0, 3.5, 35.2, 9.81, 10.0, 0.5),
    "mu1_15hz_eta1": (10.5, 8, 1.0, 3.5, 35.2, 9.81, 15.0, 1.0),
    "mu1_15hz_eta15_period2": (10.5, 8, 1.0, 3.5, 35.2, 9.81, 15.0, 1.5),
    "mu1_20hz_eta15": (10.5, 8, 1.0, 3.5, 35.2, 9.81, 20.0, 1.5),
    "stiff_short_6hz_eta1": (10.5, 6, 1.0, 6.0, 35.2, 9.81, 6.0, 1.0),
    "stiff_short_10hz_eta1_two_hops": (10.5, 6, 1.0, 6.0, 35.2, 9.81, 10.0, 1.0),
    "stiff_short_20hz_eta1": (10.5, 6, 1.0, 6.0, 35.2, 9.81, 20.0, 1.0),
    "soft_long_6hz_eta05": (10.5, 10, 0.3, 2.0, 35.2, 9.81, 6.0, 0.5),
    "soft_long_10hz_eta1": (10.5, 10, 0.3, 2.0, 35.2, 9.81, 10.0, 1.0),
    "mu05_20hz_eta1": (10.5, 8, 0.5, 3.5, 35.2, 9.81, 20.0, 1.0),
}

# The crate's orbit state at tau = 0 (three digits) and period, where fsolve starts.
START = {
    "mu1_10hz_eta05": ([3.831e-1, 8.873e0, 3.234e-1], 1),
    "mu1_15hz_eta1": ([1.357e0, 3.555e0, -9.282e-3], 1),
    "mu1_15hz_eta15_period2": ([-2.806e0, 5.617e0, 1.038e-1], 2),
    "mu1_20hz_eta15": ([1.533e0, 2.113e0, -6.481e-2], 1),
    "stiff_short_6hz_eta1": ([1.093e0, -1.024e0, 2.747e-1], 1),
    "stiff_short_10hz_eta1_two_hops": ([1.136e0, -2.444e0, 1.678e-1], 1),
    "stiff_short_20hz_eta1": ([-1.929e0, 8.611e0, -3.825e-3], 1),
    "soft_long_6hz_eta05": ([-1.922e0, 8.699e0, -2.874e-2], 1),
    "soft_long_10hz_eta1": ([1.765e0, 1.870e0, -3.956e-3], 1),
    "mu05_20hz_eta1": ([1.509e0, 1.608e0, -1.678e-2], 1),
}

if __name__ == "__main__":
    import sys
    names = sys.argv[1:] or list(CASES)
    out = {}
    for name in names:
        out[name] = dict(args=CASES[name], **motion(CASES[name], *START[name]))
        print(name, out[name]["mean_w"], out[name]["flight_fraction"], file=sys.stderr)
    print(json.dumps(out, indent=1))
