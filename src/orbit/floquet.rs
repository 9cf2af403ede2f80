//! Stability of a periodic orbit in contact from its Floquet multipliers: the eigenvalues of
//! the monodromy matrix, integrated from the variational equations over one period.
//!
//! The state is y = (theta, p, w) (docs/MODEL.md, "The full model as an explicit ODE"). A
//! small deviation dy from a periodic orbit y*(tau) obeys the variational equations
//!
//!   d(dy)/dtau = J(y*(tau)) dy,   J = d(rhs)/dy,
//!
//! and after one period dy(2 pi) = M dy(0) with the monodromy matrix M, the solution of
//! Phi' = J(y*) Phi from Phi(0) = I at tau = 2 pi. The shaker forces the system (the
//! right-hand side depends on tau through eta sin(tau)), so none of the three eigenvalues
//! of M (the Floquet multipliers) is trivially 1: the orbit is linearly stable when all
//! three lie inside the unit circle (docs/MODEL.md, "Continuation and stability").

use crate::model::groups::Groups;
use crate::model::loaded::loaded_equilibrium_groups;
use crate::model::rhs::Model;
use crate::orbit::transient::steps_per_period;
use crate::orbit::variational::period_map_with_jacobian;
pub use crate::orbit::variational::rhs_jacobian;
use serde::Serialize;
use std::f64::consts::TAU;
use std::fmt;

/// RK4 steps per period of the variational equations, as a multiple of the resolution
/// [`steps_per_period`] picks for a transient run (h times the fastest linear rate at
/// most 0.5): eight times finer, h times that rate at most 1/16, so that RK4's error in
/// the multipliers (of order (h rate)⁴) is far below what decides stability: with four
/// times the steps the largest multiplier changes by less than 1e-6 relative on the bots
/// of `tests/folds.rs` (1e-9 to 1e-11 there).
pub const FLOQUET_STEP_FACTOR: usize = 8;

/// Why the Floquet multipliers of an orbit could not be computed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FloquetError {
    /// The groups have no loaded equilibrium (the bristles collapse).
    NoEquilibrium {
        /// Unloaded bristle angle alpha (rad).
        alpha: f64,
        /// eps of the groups.
        epsilon: f64,
    },
    /// The integration left the model's domain (the denominator of n reached zero, or a
    /// value stopped being finite) at `tau`: the state given is not on an orbit in contact.
    LeftDomain {
        /// Time (tau) at which it happened.
        tau: f64,
    },
}

impl fmt::Display for FloquetError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FloquetError::NoEquilibrium { alpha, epsilon } => write!(
                f,
                "no Floquet multipliers: the groups (alpha = {alpha} rad, eps = {epsilon}) have \
                 no loaded equilibrium"
            ),
            FloquetError::LeftDomain { tau } => write!(
                f,
                "no Floquet multipliers: integrating over one period left the model's domain at \
                 tau = {tau} (the normal force's denominator reached zero)"
            ),
        }
    }
}

impl std::error::Error for FloquetError {}

/// A Floquet multiplier, a complex number re + i im (complex ones come in conjugate pairs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Multiplier {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
}

impl Multiplier {
    /// |multiplier|: the factor by which its mode grows (> 1) or decays (< 1) per period.
    pub fn modulus(&self) -> f64 {
        self.re.hypot(self.im)
    }
}

/// The monodromy matrix of an orbit and what it says about the orbit's stability.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Floquet {
    /// The monodromy matrix M, row-major: dy(2 pi) = M dy(0) for y = (theta, p, w).
    pub monodromy: [[f64; 3]; 3],
    /// Its eigenvalues, the Floquet multipliers, largest modulus first.
    pub multipliers: [Multiplier; 3],
    /// The largest |multiplier| (none is trivial: the system is forced).
    pub floquet_max: f64,
    /// Whether the orbit is linearly stable: `floquet_max` < 1.
    pub stable: bool,
    /// RK4 steps per period used.
    pub steps: usize,
    /// The state reached after one period from the orbit's state (equal to it, to the
    /// integration's accuracy, on a periodic orbit).
    pub end: [f64; 3],
}

/// RK4 steps per period for the variational equations of `g`:
/// [`FLOQUET_STEP_FACTOR`] times [`steps_per_period`].
pub fn floquet_steps(g: &Groups) -> Result<usize, FloquetError> {
    let eq = loaded_equilibrium_groups(g.alpha, g.epsilon).ok_or(FloquetError::NoEquilibrium {
        alpha: g.alpha,
        epsilon: g.epsilon,
    })?;
    Ok(FLOQUET_STEP_FACTOR * steps_per_period(&Model::new(g), eq.theta_e))
}

/// The monodromy matrix of the orbit through `y0` at tau = 0 (its state (theta, p, w)):
/// y and Phi (row-major, from the identity) integrated together over one period by RK4
/// with `steps` steps. Returns (y(2 pi), M). This is the exact derivative of the RK4
/// one-period map (differentiating an RK4 step gives the RK4 step of the variational
/// equations), so it agrees with [`finite_difference_monodromy`] at the same `steps` to
/// the difference quotient's error.
pub fn monodromy(
    g: &Groups,
    y0: [f64; 3],
    steps: usize,
) -> Result<([f64; 3], [[f64; 3]; 3]), FloquetError> {
    let m = Model::new(g);
    let mut left = None;
    let (end, phi) = period_map_with_jacobian(&m, y0, steps.max(1), |tau, z| {
        let l = m.local(z[0], z[1], z[2]);
        let finite = z.iter().all(|v| v.is_finite());
        if left.is_none() && !(l.den > 0.0 && finite) {
            left = Some(tau);
        }
    });
    if let Some(tau) = left {
        return Err(FloquetError::LeftDomain { tau });
    }
    Ok((end, phi))
}

/// The monodromy matrix by central differences of the RK4 one-period map (the same
/// `steps`): column j is (y(2 pi; y0 + h e_j) - y(2 pi; y0 - h e_j)) / (2 h), with h =
/// `relative_step` (1 + |y0_j|). The independent check of [`monodromy`].
pub fn finite_difference_monodromy(
    g: &Groups,
    y0: [f64; 3],
    steps: usize,
    relative_step: f64,
) -> [[f64; 3]; 3] {
    let m = Model::new(g);
    let mut out = [[0.0; 3]; 3];
    for j in 0..3 {
        let h = relative_step * (1.0 + y0[j].abs());
        let shifted = |sign: f64| {
            let mut y = y0;
            y[j] += sign * h;
            crate::orbit::shooting::one_period(&m, y, steps.max(1)).0
        };
        let (plus, minus) = (shifted(1.0), shifted(-1.0));
        for (i, row) in out.iter_mut().enumerate() {
            row[j] = (plus[i] - minus[i]) / (2.0 * h);
        }
    }
    out
}

/// The Floquet multipliers of the orbit through `y0` = (theta, p, w) at tau = 0 for the
/// groups `g`, with [`floquet_steps`] RK4 steps per period.
pub fn floquet(g: &Groups, y0: [f64; 3]) -> Result<Floquet, FloquetError> {
    let steps = floquet_steps(g)?;
    let (end, monodromy) = monodromy(g, y0, steps)?;
    let multipliers = eigenvalues_3x3(&monodromy);
    let floquet_max = multipliers[0].modulus();
    Ok(Floquet {
        monodromy,
        multipliers,
        floquet_max,
        stable: floquet_max < 1.0,
        steps,
        end,
    })
}

/// The eigenvalues of a real 3x3 matrix, largest modulus first: the roots of its
/// characteristic polynomial l³ + a l² + b l + c (a = -trace, b = the sum of the principal
/// 2x2 minors, c = -det), one real root by Cardano's formula (or all three by the
/// trigonometric one when they are real), each polished by Newton's method on the
/// polynomial, and the other two from the quadratic left after dividing it out.
pub fn eigenvalues_3x3(a: &[[f64; 3]; 3]) -> [Multiplier; 3] {
    let trace = a[0][0] + a[1][1] + a[2][2];
    let minors = a[0][0] * a[1][1] - a[0][1] * a[1][0] + a[0][0] * a[2][2] - a[0][2] * a[2][0]
        + a[1][1] * a[2][2]
        - a[1][2] * a[2][1];
    let det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
        - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
        + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
    let mut roots = cubic_roots(-trace, minors, -det);
    roots.sort_by(|x, y| y.modulus().total_cmp(&x.modulus()));
    roots
}

/// The roots of l³ + a l² + b l + c (real coefficients).
fn cubic_roots(a: f64, b: f64, c: f64) -> [Multiplier; 3] {
    let real = |re: f64| Multiplier { re, im: 0.0 };
    let poly = |l: f64| ((l + a) * l + b) * l + c;
    let polish = |mut l: f64| {
        for _ in 0..3 {
            let slope = (3.0 * l + 2.0 * a) * l + b;
            let next = l - poly(l) / slope;
            if !next.is_finite() || poly(next).abs() >= poly(l).abs() {
                break;
            }
            l = next;
        }
        l
    };
    // l = t - a/3: t³ + P t + Q = 0.
    let shift = a / 3.0;
    let p = b - a * shift;
    let q = 2.0 * shift * shift * shift - b * shift + c;
    let discriminant = 0.25 * q * q + p * p * p / 27.0;
    if discriminant <= 0.0 && p < 0.0 {
        // Three real roots: t_k = 2 sqrt(-P/3) cos(phi/3 - 2 pi k / 3).
        let r = (-p / 3.0).sqrt();
        let phi = (-0.5 * q / (r * r * r)).clamp(-1.0, 1.0).acos();
        return [0.0, 1.0, 2.0]
            .map(|k| real(polish(2.0 * r * (phi / 3.0 - TAU * k / 3.0).cos() - shift)));
    }
    let root = discriminant.max(0.0).sqrt();
    let one = polish((-0.5 * q + root).cbrt() + (-0.5 * q - root).cbrt() - shift);
    // Divide out (l - one): l² + (a + one) l + e, e = -c / one (or b + one (a + one)).
    let linear = a + one;
    let constant = if one.abs() > 1e-8 {
        -c / one
    } else {
        b + one * linear
    };
    let half = -0.5 * linear;
    let d = half * half - constant;
    if d >= 0.0 {
        // Real pair, the larger in modulus first to avoid cancellation.
        let big = half + d.sqrt().copysign(half);
        let small = if big != 0.0 { constant / big } else { 0.0 };
        [real(one), real(big), real(small)]
    } else {
        let im = (-d).sqrt();
        [
            real(one),
            Multiplier { re: half, im },
            Multiplier { re: half, im: -im },
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * (1.0 + b.abs())
    }

    /// Matrices with known spectra: a diagonal one conjugated by a shear, and a rotation
    /// block times 0.9 beside a real eigenvalue, also conjugated.
    #[test]
    fn eigenvalues_of_known_spectra() {
        // S diag(0.5, -2, 3) S^-1 with S = [[1,1,0],[0,1,1],[1,0,1]] (det 2).
        let s = [[1.0, 1.0, 0.0], [0.0, 1.0, 1.0], [1.0, 0.0, 1.0]];
        let s_inv = [[0.5, -0.5, 0.5], [0.5, 0.5, -0.5], [-0.5, 0.5, 0.5]];
        let conj = |d: [[f64; 3]; 3]| {
            let mut sd = [[0.0; 3]; 3];
            let mut out = [[0.0; 3]; 3];
            for i in 0..3 {
                for j in 0..3 {
                    sd[i][j] = (0..3).map(|k| s[i][k] * d[k][j]).sum();
                }
            }
            for i in 0..3 {
                for j in 0..3 {
                    out[i][j] = (0..3).map(|k| sd[i][k] * s_inv[k][j]).sum();
                }
            }
            out
        };
        let e = eigenvalues_3x3(&conj([[0.5, 0.0, 0.0], [0.0, -2.0, 0.0], [0.0, 0.0, 3.0]]));
        let got: Vec<(f64, f64)> = e.iter().map(|m| (m.re, m.im)).collect();
        assert_eq!(got.len(), 3);
        for ((re, im), want) in got.iter().zip([3.0, -2.0, 0.5]) {
            assert!(close(*re, want, 1e-12) && im.abs() < 1e-12, "{got:?}");
        }
        let (c, s9) = (0.9 * 0.3_f64.cos(), 0.9 * 0.3_f64.sin());
        let e = eigenvalues_3x3(&conj([[c, -s9, 0.0], [s9, c, 0.0], [0.0, 0.0, 0.2]]));
        assert!(close(e[0].modulus(), 0.9, 1e-12) && close(e[1].modulus(), 0.9, 1e-12));
        assert!(
            close(e[0].re, c, 1e-12) && close(e[0].im.abs(), s9, 1e-12),
            "{e:?}"
        );
        assert!(close(e[2].re, 0.2, 1e-12) && e[2].im == 0.0, "{e:?}");
    }

    /// The analytic Jacobian of the right-hand side against central differences of it.
    #[test]
    fn rhs_jacobian_matches_differences() {
        let g = Groups {
            alpha: 0.6,
            epsilon: 0.3,
            xi: 0.4,
            lambda: 0.2,
            gamma: 0.7,
            eta: 0.3,
            friction_limit: None,
        };
        let m = Model::new(&g);
        let (tau, y) = (1.1, [1.05, 0.2, -0.03]);
        let jac = rhs_jacobian(&m, tau, y);
        for j in 0..3 {
            let h = 1e-6;
            let (mut plus, mut minus) = (y, y);
            plus[j] += h;
            minus[j] -= h;
            let (fp, fm) = (m.rhs(tau, plus), m.rhs(tau, minus));
            for i in 0..3 {
                let fd = (fp[i] - fm[i]) / (2.0 * h);
                assert!(
                    close(jac[i][j], fd, 1e-8),
                    "({i},{j}) {} vs {fd}",
                    jac[i][j]
                );
            }
        }
    }
}
