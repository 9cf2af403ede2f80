#!/usr/bin/env python3
"""Independent reference values for tests/friction_limit_reference.rs: orbits under the
saturated friction law F = -mu_s N tanh(mu dP/dt / mu_s) (docs/MODEL.md, "Friction that
saturates"), in contact and hopping.

Written from the model, sharing no code with the crate. The law enters the dimensionless
model through g(u) = (mu_s / beta) tanh(beta u / mu_s), beta = xi sigma / chi, in place of
the slip u wherever it is friction: n = theta / (S - xi g(u) C), w' = -lambda n g(u).

- contact orbits: SciPy's DOP853 (rtol 1e-12, atol 1e-14) for the one-period map and
  scipy.optimize.fsolve on y(2 pi) - y(0), started after a few periods from the loaded
  equilibrium; n_min from the dense output minimised by Brent's method (as
  full_model_scipy.py does for the paper's law);
- hopping motions: the event-located hybrid integration of hopping_scipy.py with the
  saturated contact phase (its class Hybrid with g(u) in place of u); the start is found
  here, not taken from the crate: a transient of TRANSIENT periods from the loaded
  equilibrium at rtol 1e-9, then the smallest m <= 4 whose m-period map closes on itself
  to 1e-3, then fsolve (xtol 1e-13) on P^m(y) - y at rtol 1e-12.

Run: python3 tests/reference/friction_limit_scipy.py > tests/reference/friction_limit_scipy.json
(needs numpy and scipy; a few minutes; not run by CI: the Rust test reads the committed
JSON).
"""
import json
import math
import sys

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, fsolve, minimize_scalar

import hopping_scipy
from full_model_scipy import groups
from hopping_scipy import Hybrid, TAU

TRANSIENT = 200


def saturation(G, mu_s):
    beta = G["xi"] * math.sin(G["alpha"]) / math.cos(G["alpha"])
    return lambda u: (mu_s / beta) * math.tanh(beta * u / mu_s)


def contact_orbit(G, mu_s):
    a, eps, xi, lam, gam, eta = G["alpha"], G["eps"], G["xi"], G["lam"], G["gam"], G["eta"]
    sig, chi = math.sin(a), math.cos(a)
    friction = saturation(G, mu_s)

    def normal(th, p, w):
        S = math.sin(a + eps * th) / sig
        C = math.cos(a + eps * th) / chi
        gu = friction(w + p * C)
        return th / (S - xi * gu * C), S, C, gu

    def rhs(t, y):
        th, p, w, _ = y
        n, S, C, gu = normal(th, p, w)
        dp = -(n - 1 + eta * math.sin(t) + eps * gam * chi / sig * p * p * C) / (gam * S)
        return [p, dp, -lam * n * gu, w]

    phi_e = brentq(lambda ph: ph * sig / eps - math.sin(a + ph), 0.0, math.pi / 2 - a, xtol=1e-16)

    def flow(y0, dense=False):
        return solve_ivp(rhs, (0, TAU), [*y0, 0.0], method="DOP853", rtol=1e-12, atol=1e-14,
                         dense_output=dense)

    y = np.array([phi_e / eps, 0.0, 0.0])
    for _ in range(3):
        y = flow(y).y[:3, -1]
    y = fsolve(lambda y0: flow(y0).y[:3, -1] - np.asarray(y0), y, xtol=1e-14)
    sol = flow(y, dense=True)
    ts = np.linspace(0, TAU, 4001)
    ns = [normal(*sol.sol(t)[:3])[0] for t in ts]
    i = int(np.argmin(ns))
    res = minimize_scalar(lambda t: normal(*sol.sol(t)[:3])[0],
                          bounds=(ts[max(i - 1, 0)], ts[min(i + 1, len(ts) - 1)]),
                          method="bounded", options={"xatol": 1e-12})
    angles = [math.degrees(a + eps * sol.sol(t)[0]) for t in ts]
    return dict(mean_w=sol.y[3, -1] / TAU, n_min=float(min(res.fun, min(ns))),
                residual=float(np.max(np.abs(sol.y[:3, -1] - y))),
                max_angle_deg=max(angles))


class SaturatedHybrid(Hybrid):
    def __init__(self, G, mu_s):
        super().__init__(G)
        self.friction = saturation(G, mu_s)

    def parts(self, th, p, w):
        G = self.G
        S = math.sin(G["alpha"] + G["eps"] * th) / self.sig
        C = math.cos(G["alpha"] + G["eps"] * th) / self.chi
        gu = self.friction(w + p * C)
        return S, C, gu, S - G["xi"] * gu * C


def hopping_motion(G, mu_s):
    H = SaturatedHybrid(G, mu_s)
    hopping_scipy.RTOL, hopping_scipy.ATOL = 1e-9, 1e-9
    y = np.array([H.theta_e, 0.0, 0.0])
    y = H.run(y, 0.0, TAU * TRANSIENT)[0]
    ends = [y]
    for _ in range(4):
        ends.append(H.run(ends[-1], 0.0, TAU)[0])
    m = next(k for k in range(1, 5) if np.max(np.abs(ends[k] - ends[0])) < 1e-3)
    hopping_scipy.RTOL, hopping_scipy.ATOL = 1e-12, 1e-12
    F = lambda yy: H.run(np.asarray(yy), 0.0, TAU * m)[0] - np.asarray(yy)
    y = fsolve(F, ends[0], xtol=1e-13)
    end, x, flight = H.run(y, 0.0, TAU * m)
    return dict(period_multiple=m, mean_w=x / (TAU * m), flight_fraction=flight / (TAU * m),
                residual=float(np.max(np.abs(end - y))))


# (M g, L mm, mu s/m, k mN·m, alpha deg, g m/s², f Hz, eta), mu_s
CONTACT = {
    "prototype_10hz_eta035_mus04": ((10.5, 8, 5, 3.5, 35.2, 9.81, 10.0, 0.35), 0.4),
    "prototype_14hz_eta02_mus025": ((10.5, 8, 5, 3.5, 35.2, 9.81, 14.0, 0.2), 0.25),
    "heavy_shallow_9hz_eta02_mus025": ((25, 12, 2, 8, 25, 9.81, 9.0, 0.2), 0.25),
}
HOPPING = {
    "prototype_12hz_eta15_mus04": ((10.5, 8, 5, 3.5, 35.2, 9.81, 12.0, 1.5), 0.4),
    "prototype_20hz_eta12_mus04": ((10.5, 8, 5, 3.5, 35.2, 9.81, 20.0, 1.2), 0.4),
    "mu1_15hz_eta1_mus03": ((10.5, 8, 1.0, 3.5, 35.2, 9.81, 15.0, 1.0), 0.3),
}

if __name__ == "__main__":
    names = sys.argv[1:] or [*CONTACT, *HOPPING]
    out = {}
    for name in names:
        if name in CONTACT:
            args, mu_s = CONTACT[name]
            r = dict(kind="contact", **contact_orbit(groups(*args), mu_s))
        else:
            args, mu_s = HOPPING[name]
            r = dict(kind="hopping", **hopping_motion(groups(*args), mu_s))
        out[name] = dict(args=args, friction_limit=mu_s, **r)
        print(name, json.dumps(out[name]), file=sys.stderr)
    print(json.dumps(out, indent=1))
