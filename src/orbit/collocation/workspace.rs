//! The collocation equations on one grid: unknowns, residuals and their exact Jacobian, and the cache of per-grid workspaces.

use crate::model::rhs::Model;
use crate::numerics::fourier::{apply_circulant, derivative_kernels, grid, Series};
use std::fmt;

/// The state Newton works on: deviations dtheta = theta - theta_e and w at the grid points.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Unknowns {
    pub(super) dtheta: Vec<f64>,
    pub(super) w: Vec<f64>,
}

impl Unknowns {
    /// Number of grid points N.
    pub(super) fn len(&self) -> usize {
        self.dtheta.len()
    }

    /// Max-norm over both fields.
    pub(super) fn max_abs(&self) -> f64 {
        self.dtheta
            .iter()
            .chain(self.w.iter())
            .fold(0.0_f64, |m, v| m.max(v.abs()))
    }

    /// Resample to `n` points through the trigonometric interpolant, scaling the
    /// oscillation by `scale` (a predictor when eta changes).
    pub(super) fn resampled(&self, n: usize, scale: f64) -> Unknowns {
        let resample = |v: &[f64]| -> Vec<f64> {
            let out = if v.len() == n {
                v.to_vec()
            } else {
                Series::from_samples(v).resample(n)
            };
            out.into_iter().map(|x| x * scale).collect()
        };
        Unknowns {
            dtheta: resample(&self.dtheta),
            w: resample(&self.w),
        }
    }
}

/// Per-grid workspace: derivative kernels, the residual and the Newton matrix.
#[derive(Clone)]
pub(super) struct Workspace {
    /// Grid points N.
    pub(super) n: usize,
    sin_tau: Vec<f64>,
    /// First-derivative circulant kernel.
    pub(super) d1: Vec<f64>,
    d2: Vec<f64>,
    p: Vec<f64>,
    q: Vec<f64>,
    dw: Vec<f64>,
    /// Residuals (R1 at 0..N, R2 at N..2N) of the last evaluation.
    pub(super) residual: Vec<f64>,
    /// Row-major 2N x 2N Jacobian of the last evaluation that asked for it (overwritten by
    /// its LU factors when a Newton step is solved).
    pub(super) jacobian: Vec<f64>,
}

impl Workspace {
    fn new(n: usize) -> Self {
        let sin_tau = grid(n).iter().map(|t| t.sin()).collect();
        let (d1, d2) = derivative_kernels(n);
        Workspace {
            n,
            sin_tau,
            d1,
            d2,
            p: vec![0.0; n],
            q: vec![0.0; n],
            dw: vec![0.0; n],
            residual: vec![0.0; 2 * n],
            jacobian: vec![0.0; 4 * n * n],
        }
    }

    /// p = dtheta/dtau at the grid points of `x`, into `out`.
    pub(super) fn derivative(&self, x: &Unknowns, out: &mut [f64]) {
        apply_circulant(&self.d1, &x.dtheta, out);
    }

    /// Evaluate the residuals (and, if asked, the Jacobian) at `x`. Returns the max-norm of
    /// the residual, or `None` if the point leaves the model's domain (den <= 0 or a
    /// non-finite value), which the line search treats as a rejected step.
    pub(super) fn evaluate(
        &mut self,
        m: &Model,
        theta_e: f64,
        x: &Unknowns,
        jacobian: bool,
    ) -> Option<f64> {
        let n = self.n;
        apply_circulant(&self.d1, &x.dtheta, &mut self.p);
        apply_circulant(&self.d2, &x.dtheta, &mut self.q);
        apply_circulant(&self.d1, &x.w, &mut self.dw);
        let mut norm = 0.0_f64;
        if jacobian {
            self.jacobian.iter_mut().for_each(|v| *v = 0.0);
        }
        let size = 2 * n;
        for i in 0..n {
            let theta = theta_e + x.dtheta[i];
            let (p, q, w) = (self.p[i], self.q[i], x.w[i]);
            let l = m.local(theta, p, w);
            if !(l.den > 0.0) || !l.n.is_finite() {
                return None;
            }
            let r1 =
                m.gamma * l.s * q + m.kappa * p * p * l.c + l.n - 1.0 + m.eta * self.sin_tau[i];
            let r2 = self.dw[i] + m.lambda * l.n * l.u;
            if !(r1.is_finite() && r2.is_finite()) {
                return None;
            }
            self.residual[i] = r1;
            self.residual[n + i] = r2;
            norm = norm.max(r1.abs()).max(r2.abs());
            if jacobian {
                // Coefficients of D2 (on theta), D1 (on theta) and the diagonal terms.
                let r1_q = m.gamma * l.s;
                let r1_p = 2.0 * m.kappa * p * l.c + l.n_p;
                let r1_theta = m.gamma * l.s_theta * q + m.kappa * p * p * l.c_theta + l.n_theta;
                let r1_w = l.n_w;
                let u_theta = p * l.c_theta;
                let r2_p = m.lambda * (l.n_p * l.u + l.n * l.c);
                let r2_theta = m.lambda * (l.n_theta * l.u + l.n * u_theta);
                let r2_w = m.lambda * (l.n_w * l.u + l.n);
                let row1 = i * size;
                let row2 = (n + i) * size;
                for j in 0..n {
                    let k = if i >= j { i - j } else { n + i - j };
                    let (d1, d2) = (self.d1[k], self.d2[k]);
                    self.jacobian[row1 + j] = r1_q * d2 + r1_p * d1;
                    self.jacobian[row2 + j] = r2_p * d1;
                    self.jacobian[row2 + n + j] = d1;
                }
                self.jacobian[row1 + i] += r1_theta;
                self.jacobian[row1 + n + i] += r1_w;
                self.jacobian[row2 + i] += r2_theta;
                self.jacobian[row2 + n + i] += r2_w;
            }
        }
        Some(norm)
    }
}

/// Most grid sizes kept: the harmonic ladder from 8 to 256 has 10 rungs, so a whole solve
/// at any effort fits, and memory stays bounded (the largest, N = 513, holds a 1026x1026
/// Newton matrix, 8 MB).
const MAX_CACHED_GRIDS: usize = 12;

/// Reusable collocation workspaces by grid size: derivative kernels, residual and Newton
/// matrix buffers, which are the costly part of a small solve to set up. A sweep owns one
/// and passes it to every solve (the `_with` functions, such as
/// [`super::periodic_orbit_bounded_with`]); one-off solves make a fresh one. It holds no
/// results, only buffers, so sharing it never changes an orbit.
#[derive(Clone, Default)]
pub struct Workspaces {
    by_size: Vec<Workspace>,
}

impl Workspaces {
    /// An empty cache; workspaces are made on first use of each grid size.
    pub fn new() -> Self {
        Workspaces::default()
    }

    /// The workspace for a grid of `n` points, made (and the oldest evicted beyond
    /// [`MAX_CACHED_GRIDS`]) if not cached yet.
    pub(super) fn get(&mut self, n: usize) -> &mut Workspace {
        let index = match self.by_size.iter().position(|ws| ws.n == n) {
            Some(i) => i,
            None => {
                if self.by_size.len() >= MAX_CACHED_GRIDS {
                    self.by_size.remove(0);
                }
                self.by_size.push(Workspace::new(n));
                self.by_size.len() - 1
            }
        };
        &mut self.by_size[index]
    }
}

impl fmt::Debug for Workspaces {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let sizes: Vec<usize> = self.by_size.iter().map(|ws| ws.n).collect();
        f.debug_struct("Workspaces")
            .field("grid_sizes", &sizes)
            .finish()
    }
}
