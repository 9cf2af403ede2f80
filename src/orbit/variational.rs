//! The RK4 one-period map of the full model with its exact Jacobian, from the variational
//! equations integrated alongside (docs/MODEL.md, "Continuation and stability"): the
//! monodromy matrix of the Floquet analysis ([`crate::orbit::floquet`]) and the Newton
//! matrix of the fallback's shooting ([`crate::orbit::shooting::PeriodJacobian`]).
//!
//! A small deviation dy from a trajectory y(tau) obeys d(dy)/dtau = J(y(tau)) dy with J =
//! d(rhs)/dy; Phi' = J(y) Phi from Phi(0) = I, integrated by the same RK4 steps as y, is
//! the exact derivative of the RK4 one-period map (differentiating an RK4 step gives the
//! RK4 step of the variational equations).

use crate::model::rhs::{Local, Model};
use crate::numerics::rk4;
use std::f64::consts::TAU;

/// The Jacobian d(rhs)/dy of [`Model::rhs`] at y = (theta, p, w), row-major (it does not
/// depend on tau: the forcing eta sin(tau) is additive). With n = theta / den from
/// [`Model::local`], F = n - 1 + eta sin(tau) + kappa p² C and G = gamma S:
///
///   p'  = -F / G:      d/dtheta = -(n_theta + kappa p² C_theta) / G + F gamma S_theta / G²,
///                      d/dp = -(n_p + 2 kappa p C) / G,   d/dw = -n_w / G
///   w'  = -lambda n g: d/dtheta = -lambda (n_theta g + n g' p C_theta),
///                      d/dp = -lambda (n_p g + n g' C),    d/dw = -lambda (n_w g + n g')
///
/// with g = g(u) the friction's slip velocity and g' = g'(u) (u and 1 for the paper's law;
/// [`Local::friction`]).
/// F needs tau, so it is passed in through `tau`.
pub fn rhs_jacobian(m: &Model, tau: f64, y: [f64; 3]) -> [[f64; 3]; 3] {
    let (_, l, force) = m.rhs_and_local(tau, y);
    jacobian_of_local(m, &l, y[1], force)
}

/// [`rhs_jacobian`] from the force balance `l` already evaluated at the state, its p and
/// its F = n - 1 + eta sin(tau) + kappa p² C (the hybrid flow's contact phase has them).
pub fn jacobian_of_local(m: &Model, l: &Local, p: f64, force: f64) -> [[f64; 3]; 3] {
    let inertia = m.gamma * l.s;
    [
        [0.0, 1.0, 0.0],
        [
            -(l.n_theta + m.kappa * p * p * l.c_theta) / inertia
                + force * m.gamma * l.s_theta / (inertia * inertia),
            -(l.n_p + 2.0 * m.kappa * p * l.c) / inertia,
            -l.n_w / inertia,
        ],
        [
            -m.lambda * (l.n_theta * l.friction + l.n * p * l.c_theta * l.friction_slope),
            -m.lambda * (l.n_p * l.friction + l.n * l.c * l.friction_slope),
            -m.lambda * (l.n_w * l.friction + l.n * l.friction_slope),
        ],
    ]
}

/// One period of `m` from `y0` at tau = 0 with `steps` RK4 steps (at least 1), y and Phi
/// (row-major, from the identity) together; `observe(tau, z)` sees the combined state z =
/// (y, Phi) at the start and after every step. Returns (y(2 pi), Phi(2 pi)).
pub fn period_map_with_jacobian(
    m: &Model,
    y0: [f64; 3],
    steps: usize,
    observe: impl FnMut(f64, &[f64; 12]),
) -> ([f64; 3], [[f64; 3]; 3]) {
    let steps = steps.max(1);
    let h = TAU / steps as f64;
    let variational = |tau: f64, z: &[f64; 12]| variational_rhs(m, tau, z);
    let mut start = [0.0; 12];
    start[..3].copy_from_slice(&y0);
    for i in 0..3 {
        start[3 + 4 * i] = 1.0;
    }
    let z = rk4::integrate(variational, 0.0, start, h, steps, observe);
    let mut phi = [[0.0; 3]; 3];
    for (i, row) in phi.iter_mut().enumerate() {
        row.copy_from_slice(&z[3 + 3 * i..6 + 3 * i]);
    }
    ([z[0], z[1], z[2]], phi)
}

/// The state's right-hand side and its variational equations together, for z = (y, Phi)
/// with Phi row-major: (y', Phi') = ([`Model::rhs`], J(y) Phi), J = [`rhs_jacobian`]; the
/// force balance [`Model::local`] and sin(tau) are evaluated once for both.
pub fn variational_rhs(m: &Model, tau: f64, z: &[f64; 12]) -> [f64; 12] {
    let (dy, l, force) = m.rhs_and_local(tau, [z[0], z[1], z[2]]);
    let mut out = [0.0; 12];
    out[..3].copy_from_slice(&dy);
    let jac = jacobian_of_local(m, &l, z[1], force);
    times_phi(&jac, &z[3..], &mut out[3..]);
    out
}

/// The contact phase's right-hand side for s = (theta, p, w, x, Phi), x = the integral of
/// w and Phi row-major (the hybrid flow's and the adaptive period map's layout): x' = w,
/// and, when `with_jacobian`, Phi' = J(y) Phi as in [`variational_rhs`] (else Phi' = 0).
/// Also returns the force balance at the state, whose den = S - xi g(u) C says whether
/// it is in the model's domain (den > 0).
pub fn contact_rhs_with_x(
    m: &Model,
    tau: f64,
    s: &[f64; 13],
    with_jacobian: bool,
) -> ([f64; 13], Local) {
    let (dy, l, force) = m.rhs_and_local(tau, [s[0], s[1], s[2]]);
    let mut out = [0.0; 13];
    out[..3].copy_from_slice(&dy);
    out[3] = s[2];
    if with_jacobian {
        let jac = jacobian_of_local(m, &l, s[1], force);
        times_phi(&jac, &s[4..], &mut out[4..]);
    }
    (out, l)
}

/// out = jac Phi for the row-major 3x3 `phi` (both slices of 9).
fn times_phi(jac: &[[f64; 3]; 3], phi: &[f64], out: &mut [f64]) {
    for i in 0..3 {
        for j in 0..3 {
            out[3 * i + j] = (0..3).map(|k| jac[i][k] * phi[3 * k + j]).sum();
        }
    }
}
