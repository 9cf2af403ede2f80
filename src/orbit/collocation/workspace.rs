//! The collocation equations on one grid: unknowns, residuals and their exact Jacobian, and the cache of per-grid workspaces.

use super::PeriodicOrbit;
use crate::model::rhs::{Local, Model};
use crate::numerics::fourier::{derivative_kernels, grid, Circulant, Series};
use crate::numerics::lu::{factor_in_place, solve_factored, LuError};
use crate::orbit::cost::{timed, Stage};
use std::fmt;

/// The state Newton works on: deviations dtheta = theta - theta_e and w at the grid points.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Unknowns {
    /// dtheta = theta - theta_e at the grid points.
    pub(crate) dtheta: Vec<f64>,
    /// The normalised horizontal velocity w at the grid points.
    pub(crate) w: Vec<f64>,
}

impl Unknowns {
    /// The unknowns of the samples of `orbit` (on its own grid).
    pub(crate) fn of_orbit(orbit: &PeriodicOrbit) -> Unknowns {
        Unknowns {
            dtheta: orbit.theta.iter().map(|t| t - orbit.theta_e).collect(),
            w: orbit.w.clone(),
        }
    }

    /// Number of grid points N.
    pub(crate) fn len(&self) -> usize {
        self.dtheta.len()
    }

    /// Max-norm over both fields.
    pub(crate) fn max_abs(&self) -> f64 {
        self.dtheta
            .iter()
            .chain(self.w.iter())
            .fold(0.0_f64, |m, v| m.max(v.abs()))
    }

    /// The same unknowns times `scale` (the oscillation scaled to another eta).
    pub(super) fn scaled(&self, scale: f64) -> Unknowns {
        let scale_all = |v: &[f64]| v.iter().map(|x| x * scale).collect();
        Unknowns {
            dtheta: scale_all(&self.dtheta),
            w: scale_all(&self.w),
        }
    }

    /// Resample to `n` points through the trigonometric interpolant, scaling the
    /// oscillation by `scale` (a predictor when eta changes).
    pub(crate) fn resampled(&self, n: usize, scale: f64) -> Unknowns {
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

/// The normal force n at the grid points of the last evaluation, with its partial
/// derivatives in theta, p = dtheta/dtau and w (what an equation on n, such as the contact
/// limit's n(tau*) = 0, needs for its Jacobian row).
#[derive(Debug, Clone, Default)]
pub(crate) struct NormalForce {
    /// n at the grid points.
    pub(crate) n: Vec<f64>,
    /// dn/dtheta.
    pub(crate) n_theta: Vec<f64>,
    /// dn/dp.
    pub(crate) n_p: Vec<f64>,
    /// dn/dw.
    pub(crate) n_w: Vec<f64>,
}

impl NormalForce {
    fn new(n: usize) -> Self {
        NormalForce {
            n: vec![0.0; n],
            n_theta: vec![0.0; n],
            n_p: vec![0.0; n],
            n_w: vec![0.0; n],
        }
    }

    /// Keep the values at grid point `i`.
    fn set(&mut self, i: usize, l: &Local) {
        self.n[i] = l.n;
        self.n_theta[i] = l.n_theta;
        self.n_p[i] = l.n_p;
        self.n_w[i] = l.n_w;
    }
}

/// Per-grid workspace: derivative matrices, the residual, the Newton matrix and its LU
/// factors. Made for the collocation equations alone (2N unknowns) or with one extra
/// unknown and equation (2N + 1: the contact limit's eta and n(tau*) = 0), whose Jacobian
/// row the caller writes ([`Workspace::set_extra_equation`]).
#[derive(Clone)]
pub(crate) struct Workspace {
    /// Grid points N.
    pub(crate) n: usize,
    /// Unknowns (and equations) of the system: 2N, or 2N + 1 with the extra one.
    size: usize,
    sin_tau: Vec<f64>,
    /// First spectral derivative D1, a circulant matrix.
    d1: Circulant,
    /// Second spectral derivative D2.
    d2: Circulant,
    p: Vec<f64>,
    q: Vec<f64>,
    dw: Vec<f64>,
    /// Residuals (R1 at 0..N, R2 at N..2N, the extra equation at 2N) of the last evaluation.
    pub(crate) residual: Vec<f64>,
    /// n and its partial derivatives at the grid points of the last evaluation.
    pub(crate) normal: NormalForce,
    /// Row-major `size` x `size` Jacobian of the last evaluation that asked for it, or (once
    /// [`Workspace::factor`] has run) its LU factors.
    jacobian: Vec<f64>,
    /// Row interchanges of the LU factors in `jacobian`.
    pivots: Vec<usize>,
    /// Whether `jacobian` holds valid LU factors (of the Jacobian at some iterate on this
    /// grid, not necessarily the current one: chord steps reuse them).
    factored: bool,
    /// LU factorisations made on this grid.
    factorisations: usize,
}

thread_local! {
    /// The LU work of every collocation solve on this thread (see [`thread_lu_work`]).
    static THREAD_LU_WORK: std::cell::Cell<f64> = const { std::cell::Cell::new(0.0) };
}

/// The LU work done by every collocation solve on this thread so far, in factorisations
/// of the largest grid's Newton matrix: a measure of cost that does not depend on the
/// machine's load (the coverage tests print it per point).
pub fn thread_lu_work() -> f64 {
    THREAD_LU_WORK.with(std::cell::Cell::get)
}

/// The size of the largest grid's Newton matrix (2N, N = 2 [`crate::orbit::effort::MAX_HARMONICS`] + 1):
/// the unit of [`Workspaces::factorisation_work`].
const LARGEST_SIZE: f64 = (2 * (2 * crate::orbit::effort::MAX_HARMONICS + 1)) as f64;

impl Workspace {
    /// A workspace for a grid of `n` points, with `extra` (0 or 1) unknowns beyond the 2N
    /// samples of dtheta and w.
    fn new(n: usize, extra: usize) -> Self {
        let sin_tau = grid(n).iter().map(|t| t.sin()).collect();
        let (d1, d2) = derivative_kernels(n);
        let size = 2 * n + extra;
        Workspace {
            n,
            size,
            sin_tau,
            d1: Circulant::new(&d1),
            d2: Circulant::new(&d2),
            p: vec![0.0; n],
            q: vec![0.0; n],
            dw: vec![0.0; n],
            residual: vec![0.0; size],
            normal: NormalForce::new(n),
            jacobian: vec![0.0; size * size],
            pivots: vec![0; size],
            factored: false,
            factorisations: 0,
        }
    }

    /// The LU work done on this grid, in factorisations of the largest grid's matrix.
    fn work(&self) -> f64 {
        self.factorisations as f64 * self.factorisation_work()
    }

    /// The LU work of one factorisation on this grid, in factorisations of the largest
    /// grid's matrix ((size / 1026)³).
    pub(super) fn factorisation_work(&self) -> f64 {
        (self.size as f64 / LARGEST_SIZE).powi(3)
    }

    /// p = dtheta/dtau at the grid points of `x`, into `out`.
    pub(super) fn derivative(&self, x: &Unknowns, out: &mut [f64]) {
        self.d1.apply(&x.dtheta, out);
    }

    /// Row `i` of the first spectral derivative D1: (D1)_ij, j = 0 to N - 1.
    pub(crate) fn derivative_row(&self, i: usize) -> &[f64] {
        self.d1.row(i)
    }

    /// Whether LU factors of a Jacobian on this grid are kept (see [`Workspace::factor`]).
    pub(super) fn has_factors(&self) -> bool {
        self.factored
    }

    /// LU-factorise the Jacobian of the last evaluation that computed it, in place; the
    /// factors then serve [`Workspace::solve`] until the next Jacobian evaluation.
    pub(crate) fn factor(&mut self) -> Result<(), LuError> {
        self.factorisations += 1;
        let work = self.factorisation_work();
        THREAD_LU_WORK.with(|total| total.set(total.get() + work));
        let result = timed(Stage::DenseLu, || {
            factor_in_place(&mut self.jacobian, &mut self.pivots, self.size)
        });
        self.factored = result.is_ok();
        result
    }

    /// Solve J step = rhs in place of `rhs` (length 2N, or 2N + 1 with the extra unknown)
    /// with the kept LU factors; `None` when none are kept, or the solution is not finite.
    pub(crate) fn solve(&self, rhs: &mut [f64]) -> Option<()> {
        if !self.factored {
            return None;
        }
        timed(Stage::DenseLu, || {
            solve_factored(&self.jacobian, &self.pivots, rhs, self.size).ok()
        })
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
        self.evaluate_at_eta(m, theta_e, x, m.eta, jacobian)
    }

    /// [`Workspace::evaluate`] with the shaker's eta given (the contact limit's unknown)
    /// instead of the model's. With the extra unknown, the Jacobian's last column is
    /// d(R1, R2)/d eta; the extra equation (residual and row) is left to the caller.
    pub(crate) fn evaluate_at_eta(
        &mut self,
        m: &Model,
        theta_e: f64,
        x: &Unknowns,
        eta: f64,
        jacobian: bool,
    ) -> Option<f64> {
        let n = self.n;
        self.d1
            .apply_pair(&self.d2, &x.dtheta, &mut self.p, &mut self.q);
        self.d1.apply(&x.w, &mut self.dw);
        let mut norm = 0.0_f64;
        if jacobian {
            // Every entry is written below; what was here (possibly LU factors) is gone.
            self.factored = false;
        }
        for i in 0..n {
            let l = self.point_residuals(m, theta_e, x, eta, i)?;
            norm = norm
                .max(self.residual[i].abs())
                .max(self.residual[n + i].abs());
            if jacobian {
                self.jacobian_rows(m, i, &l);
            }
        }
        Some(norm)
    }

    /// R1 and R2 at grid point `i` into the residual, and n there into
    /// [`Workspace::normal`]; the point's local values, or `None` outside the model's
    /// domain. The products p, q and w' must be those of `x`.
    fn point_residuals(
        &mut self,
        m: &Model,
        theta_e: f64,
        x: &Unknowns,
        eta: f64,
        i: usize,
    ) -> Option<Local> {
        let theta = theta_e + x.dtheta[i];
        let (p, q, w) = (self.p[i], self.q[i], x.w[i]);
        let l = m.local(theta, p, w);
        if !(l.den > 0.0) || !l.n.is_finite() {
            return None;
        }
        let r1 = m.gamma * l.s * q + m.kappa * p * p * l.c + l.n - 1.0 + eta * self.sin_tau[i];
        let r2 = self.dw[i] + m.lambda * l.n * l.friction;
        if !(r1.is_finite() && r2.is_finite()) {
            return None;
        }
        self.residual[i] = r1;
        self.residual[self.n + i] = r2;
        self.normal.set(i, &l);
        Some(l)
    }

    /// Jacobian rows i (R1) and N + i (R2) from the local values `l` at grid point `i`,
    /// each \[d/dtheta block | d/dw block | d/d eta with the extra unknown\].
    fn jacobian_rows(&mut self, m: &Model, i: usize, l: &Local) {
        let (n, size) = (self.n, self.size);
        let (p, q) = (self.p[i], self.q[i]);
        // Coefficients of D2 (on theta), D1 (on theta) and the diagonal terms.
        let r1_q = m.gamma * l.s;
        let r1_p = 2.0 * m.kappa * p * l.c + l.n_p;
        let r1_theta = m.gamma * l.s_theta * q + m.kappa * p * p * l.c_theta + l.n_theta;
        let r1_w = l.n_w;
        let u_theta = p * l.c_theta;
        // The friction's slip velocity g(u) and its slope g'(u) (u and 1 for the paper's law).
        let (g, slope) = (l.friction, l.friction_slope);
        let r2_p = m.lambda * (l.n_p * g + l.n * l.c * slope);
        let r2_theta = m.lambda * (l.n_theta * g + l.n * u_theta * slope);
        let r2_w = m.lambda * (l.n_w * g + l.n * slope);
        let (d1, d2) = (self.d1.row(i), self.d2.row(i));
        let rows = &mut self.jacobian[i * size..(i + 1) * size];
        let (r1_theta_block, r1_rest) = rows.split_at_mut(n);
        let (r1_w_block, r1_eta) = r1_rest.split_at_mut(n);
        for ((jac, d2), d1) in r1_theta_block.iter_mut().zip(d2).zip(d1) {
            *jac = r1_q * d2 + r1_p * d1;
        }
        r1_w_block.fill(0.0);
        r1_theta_block[i] += r1_theta;
        r1_w_block[i] += r1_w;
        // d R1 / d eta = sin(tau_i) (an empty slice without the extra unknown).
        r1_eta.fill(self.sin_tau[i]);
        let rows = &mut self.jacobian[(n + i) * size..(n + i + 1) * size];
        let (r2_theta_block, r2_rest) = rows.split_at_mut(n);
        let (r2_w_block, r2_eta) = r2_rest.split_at_mut(n);
        for (jac, d1) in r2_theta_block.iter_mut().zip(d1) {
            *jac = r2_p * d1;
        }
        r2_w_block.copy_from_slice(d1);
        r2_theta_block[i] += r2_theta;
        r2_w_block[i] += r2_w;
        r2_eta.fill(0.0);
    }

    /// Overwrite the Jacobian's last column (d(R1, R2)/d of the extra unknown, 2N entries)
    /// after an evaluation that computed the Jacobian, for an extra unknown other than eta
    /// (the pseudo-arclength continuation's log f, [`crate::orbit::arclength`]). `None`
    /// (nothing set) for a workspace without the extra unknown or a column of another length.
    pub(crate) fn set_extra_column(&mut self, column: &[f64]) -> Option<()> {
        let n = self.n;
        if self.size != 2 * n + 1 || column.len() != 2 * n {
            return None;
        }
        for (i, c) in column.iter().enumerate() {
            self.jacobian[i * self.size + 2 * n] = *c;
        }
        Some(())
    }

    /// Set the extra equation after an evaluation: its `residual`, and its Jacobian `row`
    /// (\[d/d dtheta | d/dw | d/d eta\], 2N + 1 entries) when that evaluation computed the
    /// Jacobian. `None` (nothing set) for a workspace without the extra unknown or a row of
    /// another length.
    pub(crate) fn set_extra_equation(&mut self, residual: f64, row: Option<&[f64]>) -> Option<()> {
        let n = self.n;
        if self.size != 2 * n + 1 || row.is_some_and(|r| r.len() != self.size) {
            return None;
        }
        self.residual[2 * n] = residual;
        if let Some(row) = row {
            self.jacobian[2 * n * self.size..].copy_from_slice(row);
        }
        Some(())
    }
}

/// Most grid sizes kept: the harmonic ladder from 8 to 256 has 10 rungs, so a whole solve
/// at any effort fits, and memory stays bounded (the largest, N = 513, holds a 1026x1026
/// Newton matrix, 8 MB).
const MAX_CACHED_GRIDS: usize = 12;

/// How Newton's method uses the Jacobian on each grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub(super) enum Steps {
    /// A fresh Jacobian and LU factorisation at every iterate (quadratic convergence).
    #[default]
    Exact,
    /// Chord steps: the last LU factors on the grid are reused, across iterates and across
    /// solves, while they contract the residual well; refreshed when they do not.
    Chord,
}

/// Reusable collocation workspaces by grid size: derivative matrices, residual and Newton
/// matrix buffers, which are the costly part of a small solve to set up. A sweep owns one
/// and passes it to every solve (the `_with` functions, such as
/// [`super::periodic_orbit_bounded_with`]); one-off solves make a fresh one.
///
/// Made by [`Workspaces::new`] it holds no results, only buffers, so sharing it never
/// changes an orbit. Made by [`Workspaces::with_chord_steps`] it also keeps each grid's LU
/// factorisation of the Newton matrix and reuses it for chord steps, within a solve and in
/// the next solve on the same grid (a sweep's next frequency): the orbits then agree with
/// a fresh solve's to rounding, not bit for bit, with the same convergence test.
#[derive(Clone, Default)]
pub struct Workspaces {
    by_size: Vec<Workspace>,
    steps: Steps,
    /// Unknowns beyond the 2N samples in each workspace (0, or 1 for the contact limit).
    extra_unknowns: usize,
    /// Factorisations counted by workspaces evicted from the cache.
    evicted_factorisations: usize,
    /// Their work (see [`Workspaces::factorisation_work`]).
    evicted_work: f64,
    /// [`Workspaces::factorisation_work`] when the current solve began.
    work_at_solve_start: f64,
}

impl Workspaces {
    /// An empty cache; workspaces are made on first use of each grid size. Newton takes
    /// exact steps (a fresh Jacobian at every iterate).
    pub fn new() -> Self {
        Workspaces::default()
    }

    /// An empty cache whose solves take chord Newton steps, reusing each grid's last LU
    /// factorisation while it contracts the residual at least fourfold per step (for
    /// sweeps, where neighbouring frequencies have nearly the same Newton matrix).
    pub fn with_chord_steps() -> Self {
        Workspaces {
            steps: Steps::Chord,
            ..Workspaces::default()
        }
    }

    /// An empty cache of workspaces with one extra unknown and equation each (2N + 1), for
    /// the contact limit's augmented system; it never evaluates the extra equation itself.
    pub(crate) fn with_extra_unknown() -> Self {
        Workspaces {
            extra_unknowns: 1,
            ..Workspaces::default()
        }
    }

    /// The LU work done through this cache so far, in factorisations of the largest
    /// grid's Newton matrix ((size / 1026)³ per factorisation of a matrix of `size`
    /// unknowns): what bounds the cost of a reference solve ([`Effort::max_work`]).
    ///
    /// [`Effort::max_work`]: crate::orbit::effort::Effort::max_work
    pub fn factorisation_work(&self) -> f64 {
        self.evicted_work + self.by_size.iter().map(Workspace::work).sum::<f64>()
    }

    /// Mark the start of a solve, from which [`Workspaces::solve_work`] counts.
    pub(super) fn begin_solve(&mut self) {
        self.work_at_solve_start = self.factorisation_work();
    }

    /// The LU work since [`Workspaces::begin_solve`], in factorisations of the largest
    /// grid's matrix.
    pub(super) fn solve_work(&self) -> f64 {
        self.factorisation_work() - self.work_at_solve_start
    }

    /// LU factorisations of the Newton matrix made through this cache so far (the costly
    /// part of a Newton iteration: (2N)³ / 3 multiply-adds on a grid of N points).
    pub fn factorisations(&self) -> usize {
        self.evicted_factorisations
            + self
                .by_size
                .iter()
                .map(|ws| ws.factorisations)
                .sum::<usize>()
    }

    /// How Newton's method steps with these workspaces.
    pub(super) fn steps(&self) -> Steps {
        self.steps
    }

    /// The workspace for a grid of `n` points, made (and the oldest evicted beyond
    /// [`MAX_CACHED_GRIDS`]) if not cached yet.
    pub(crate) fn get(&mut self, n: usize) -> &mut Workspace {
        let index = match self.by_size.iter().position(|ws| ws.n == n) {
            Some(i) => i,
            None => {
                if self.by_size.len() >= MAX_CACHED_GRIDS {
                    let evicted = self.by_size.remove(0);
                    self.evicted_factorisations += evicted.factorisations;
                    self.evicted_work += evicted.work();
                }
                self.by_size.push(Workspace::new(n, self.extra_unknowns));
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
            .field("steps", &self.steps)
            .field("factorisations", &self.factorisations())
            .finish()
    }
}
