#!/usr/bin/env python3
"""Independent reference values for tests/full_model.rs.

Solves the full model (paper, system "norm"; docs/MODEL.md, "The full model as an
explicit ODE") for its periodic orbit by a method
that shares no code with the crate: SciPy's DOP853 (rtol 1e-12, atol 1e-14) for the
one-period map and scipy.optimize.fsolve on y(2 pi) - y(0) = 0, with the mean of w from an
augmented quadrature state and n_min from the dense output minimised by Brent's method.
Run: python3 tests/reference/full_model_scipy.py  (needs numpy and scipy; not run by CI,
its printed numbers are pasted into the Rust tests with this file named as their source).
"""
import json
import math

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, fsolve, minimize_scalar


def groups(M_g, L_mm, mu, k_mNm, alpha_deg, g, f_hz, eta):
    M, L, k, a = M_g * 1e-3, L_mm * 1e-3, k_mNm * 1e-3, math.radians(alpha_deg)
    om = 2 * math.pi * f_hz
    s, c = math.sin(a), math.cos(a)
    return dict(alpha=a, eps=M * g * L * s / k, xi=mu * M * g * L * L * c * c * om / k,
                lam=mu * g / om, gam=(L * s * om) ** 2 * M / k, eta=eta,
                vscale_mm_s=(M * g * L * s / k) * om * L * c * 1e3)


def rhs_factory(G):
    a, eps, xi, lam, gam, eta = G["alpha"], G["eps"], G["xi"], G["lam"], G["gam"], G["eta"]
    sig, chi = math.sin(a), math.cos(a)

    def normal(th, p, w):
        S = math.sin(a + eps * th) / sig
        C = math.cos(a + eps * th) / chi
        u = w + p * C
        return th / (S - xi * u * C), S, C, u

    def rhs(t, y):
        th, p, w, _ = y
        n, S, C, u = normal(th, p, w)
        dp = -(n - 1 + eta * math.sin(t) + eps * gam * chi / sig * p * p * C) / (gam * S)
        return [p, dp, -lam * n * u, w]

    return rhs, normal


def periodic_orbit(G):
    rhs, normal = rhs_factory(G)
    a, eps = G["alpha"], G["eps"]
    sig = math.sin(a)
    phi_e = brentq(lambda ph: ph * sig / eps - math.sin(a + ph), 0.0, math.pi / 2 - a, xtol=1e-16)
    th_e = phi_e / eps

    def flow(y0, dense=False):
        return solve_ivp(rhs, (0, 2 * math.pi), [*y0, 0.0], method="DOP853", rtol=1e-12,
                         atol=1e-14, dense_output=dense)

    def F(y0):
        sol = flow(y0)
        return sol.y[:3, -1] - np.asarray(y0)

    y = np.array([th_e, 0.0, 0.0])
    # march a few periods from equilibrium to get into the basin, then Newton
    for _ in range(3):
        y = flow(y).y[:3, -1]
    y = fsolve(F, y, xtol=1e-14)
    sol = flow(y, dense=True)
    mean_w = sol.y[3, -1] / (2 * math.pi)
    ts = np.linspace(0, 2 * math.pi, 4001)
    ns = [normal(*sol.sol(t)[:3])[0] for t in ts]
    i = int(np.argmin(ns))
    lo, hi = ts[max(i - 1, 0)], ts[min(i + 1, len(ts) - 1)]
    res = minimize_scalar(lambda t: normal(*sol.sol(t)[:3])[0], bounds=(lo, hi), method="bounded",
                          options={"xatol": 1e-12})
    return dict(mean_w=mean_w, n_min=float(min(res.fun, min(ns))),
                residual=float(np.max(np.abs(F(y)))), theta_e=th_e)


CASES = {
    "prototype_7hz_eta005": (10.5, 8, 5, 3.5, 35.2, 9.81, 7.0, 0.05),
    "prototype_21hz_eta01": (10.5, 8, 5, 3.5, 35.2, 9.81, 21.0, 0.1),
    "heavy_shallow_9hz_eta03": (25, 12, 2, 8, 25, 9.81, 9.0, 0.3),
    "light_steep_33hz_eta02": (4, 5, 12, 1.2, 50, 9.81, 33.0, 0.2),
    "weakly_damped_55hz": (10.5, 8, 0.3, 3.5, 35.2, 9.81, 55.0, 0.05),
    "prototype_3hz_eta08": (10.5, 8, 5, 3.5, 35.2, 9.81, 3.0, 0.8),
    "moon_gravity_12hz_eta04": (10.5, 8, 5, 3.5, 35.2, 1.62, 12.0, 0.4),
}

if __name__ == "__main__":
    out = {}
    for name, args in CASES.items():
        G = groups(*args)
        r = periodic_orbit(G)
        out[name] = dict(args=args, gamma=G["gam"], xi=G["xi"], lam=G["lam"], eps=G["eps"], **r)
    print(json.dumps(out, indent=1))
