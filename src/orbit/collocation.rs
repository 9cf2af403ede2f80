//! Periodic orbit of the full model by Fourier collocation (spectral harmonic balance) and Newton's method.
//!
//! Unknowns: theta and w at the N = 2K + 1 points of the odd grid tau_j = 2 pi j / N; the
//! orbit is their trigonometric interpolant, periodic by construction, so the periodic
//! solution is solved for directly with no transient to wait out. p = dtheta/dtau and
//! dp/dtau come from exact spectral derivatives. The residuals at each point are the two
//! differential equations of "norm" with n eliminated by its algebraic equation
//! ([`Model::local`]):
//!
//!   R1 = gamma S theta'' + kappa theta'² C + n - 1 + eta sin(tau) = 0
//!   R2 = w' + lambda n (w + theta' C) = 0
//!
//! Newton's method with a dense LU and a backtracking line search solves them; the number
//! of harmonics K grows by about 1.5x until the spectrum's top third is below [`TAIL_TOLERANCE`]
//! (spectral convergence, so the trapezoidal mean <w> is exact to that level). If Newton
//! fails from the given guess, the amplitude eta is continued up from zero.

use crate::error::{ParamError, SolveError};
use crate::model::groups::Groups;
use crate::model::loaded::{loaded_equilibrium_groups, loaded_first_order};
use crate::model::rhs::Model;
use crate::numerics::fourier::{apply_circulant, derivative_kernels, grid, Series};
use crate::numerics::lu::solve_in_place;
use serde::Serialize;

/// Harmonics of the first attempt when no guess is given.
pub const INITIAL_HARMONICS: usize = 8;
/// Largest number of harmonics tried before giving up (N = 2K + 1 = 513 points).
pub const MAX_HARMONICS: usize = 256;
/// Required decay of the spectrum: the largest amplitude among the top third of the
/// harmonics, relative to the largest oscillation amplitude of theta and of w. At 1e-10 the
/// aliasing error of every returned quantity is far below the 1e-4 relative accuracy the
/// solver promises for <w>, even when <w> is only eta times the oscillation of w.
pub const TAIL_TOLERANCE: f64 = 1e-10;
/// A looser tail for interactive sweeps: the relative error it leaves in <w> is about
/// tail / eta (the harmonics of w are O(eta) and <w> is O(eta²)), so 1e-8 keeps <w> to
/// 1e-6 relative for eta >= 0.01; below that the spectrum decays like eta^k and the tail
/// is far smaller anyway. Checked against the reference accuracy by the benchmarks and by
/// `tests/full_model.rs`.
pub const INTERACTIVE_TAIL_TOLERANCE: f64 = 1e-8;
/// Newton stops when a full step's max-norm is below this, relative to 1 + |x|: Newton
/// converges quadratically, so the error left after such a step is of order its square,
/// 1e-20, far below rounding.
const STEP_TOLERANCE: f64 = 1e-10;
/// Largest residual accepted for a converged orbit (max-norm of R1, R2).
pub const RESIDUAL_TOLERANCE: f64 = 1e-9;
/// Newton from a guess inside its basin converges quadratically in a handful of steps; more
/// than this means the guess is outside it, and continuation is the better use of time.
const MAX_NEWTON_ITERATIONS: usize = 20;
/// Give up when this many consecutive iterations each fail to halve the residual.
const MAX_SLOW_ITERATIONS: usize = 5;
const MAX_LINE_SEARCH_HALVINGS: usize = 12;

/// A periodic orbit of the full model in permanent contact, sampled on its collocation grid.
#[derive(Debug, Clone, Serialize)]
pub struct PeriodicOrbit {
    /// The dimensionless groups it solves.
    pub groups: Groups,
    /// Loaded equilibrium theta_e = phi_e / eps about which theta oscillates.
    pub theta_e: f64,
    /// Sample times tau_j = 2 pi j / N over one period.
    pub tau: Vec<f64>,
    /// theta = phi / eps at the samples.
    pub theta: Vec<f64>,
    /// p = dtheta/dtau.
    pub p: Vec<f64>,
    /// Normalised horizontal velocity w.
    pub w: Vec<f64>,
    /// Normalised normal force n = N / (M g).
    pub n: Vec<f64>,
    /// Period mean <w> (exact trapezoidal mean of the interpolant).
    pub mean_w: f64,
    /// Minimum over the period of the interpolant of n.
    pub n_min: f64,
    /// Where n is smallest.
    pub tau_n_min: f64,
    /// Max-norm of the collocation residuals (R1, R2) at the returned samples.
    pub residual: f64,
    /// Newton iterations spent in total (all harmonic levels and continuation steps).
    pub iterations: usize,
    /// Harmonics K of the returned orbit.
    pub harmonics: usize,
    /// Relative amplitude of the spectrum's top third (see [`TAIL_TOLERANCE`]).
    pub spectral_tail: f64,
}

impl PeriodicOrbit {
    /// Trigonometric series of theta, p, w and n, for evaluation at any tau.
    pub fn series(&self) -> [Series; 4] {
        [
            Series::from_samples(&self.theta),
            Series::from_samples(&self.p),
            Series::from_samples(&self.w),
            Series::from_samples(&self.n),
        ]
    }
}

/// The state Newton works on: deviations dtheta = theta - theta_e and w at the grid points.
#[derive(Debug, Clone)]
struct Unknowns {
    dtheta: Vec<f64>,
    w: Vec<f64>,
}

impl Unknowns {
    fn len(&self) -> usize {
        self.dtheta.len()
    }

    fn max_abs(&self) -> f64 {
        self.dtheta
            .iter()
            .chain(self.w.iter())
            .fold(0.0_f64, |m, v| m.max(v.abs()))
    }

    /// Resample to `n` points through the trigonometric interpolant, scaling the
    /// oscillation by `scale` (a predictor when eta changes).
    fn resampled(&self, n: usize, scale: f64) -> Unknowns {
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

/// Per-grid workspace: derivative kernels and the Newton matrix.
struct Workspace {
    n: usize,
    sin_tau: Vec<f64>,
    d1: Vec<f64>,
    d2: Vec<f64>,
    p: Vec<f64>,
    q: Vec<f64>,
    dw: Vec<f64>,
    residual: Vec<f64>,
    jacobian: Vec<f64>,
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

    /// Evaluate the residuals (and, if asked, the Jacobian) at `x`. Returns the max-norm of
    /// the residual, or `None` if the point leaves the model's domain (den <= 0 or a
    /// non-finite value), which the line search treats as a rejected step.
    fn evaluate(&mut self, m: &Model, theta_e: f64, x: &Unknowns, jacobian: bool) -> Option<f64> {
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

/// Outcome of Newton's method at one grid size.
struct Converged {
    x: Unknowns,
    residual: f64,
    iterations: usize,
}

fn newton(
    ws: &mut Workspace,
    m: &Model,
    theta_e: f64,
    mut x: Unknowns,
) -> Result<Converged, (f64, usize)> {
    let n = ws.n;
    let mut res = match ws.evaluate(m, theta_e, &x, true) {
        Some(r) => r,
        None => return Err((f64::INFINITY, 0)),
    };
    let mut step_rhs = vec![0.0; 2 * n];
    let mut trial = x.clone();
    let mut previous_step = f64::INFINITY;
    let mut slow = 0;
    for iteration in 1..=MAX_NEWTON_ITERATIONS {
        for (s, r) in step_rhs.iter_mut().zip(&ws.residual) {
            *s = -r;
        }
        if !solve_in_place(&mut ws.jacobian, &mut step_rhs, 2 * n) {
            return Err((res, iteration));
        }
        let step = step_rhs.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        let mut t = 1.0;
        let mut accepted = None;
        for _ in 0..=MAX_LINE_SEARCH_HALVINGS {
            for i in 0..n {
                trial.dtheta[i] = x.dtheta[i] + t * step_rhs[i];
                trial.w[i] = x.w[i] + t * step_rhs[n + i];
            }
            if let Some(r) = ws.evaluate(m, theta_e, &trial, false) {
                // Armijo-type sufficient decrease, or already at rounding level.
                if r <= (1.0 - 1e-4 * t) * res || r <= 1e-14 {
                    accepted = Some(r);
                    break;
                }
            }
            t *= 0.5;
        }
        let Some(new_res) = accepted else {
            // No decrease along the Newton direction: at rounding level this is success.
            if step <= 1e-9 * (1.0 + x.max_abs()) && res <= RESIDUAL_TOLERANCE {
                return Ok(Converged {
                    x,
                    residual: res,
                    iterations: iteration,
                });
            }
            return Err((res, iteration));
        };
        std::mem::swap(&mut x, &mut trial);
        slow = if new_res > 0.5 * res { slow + 1 } else { 0 };
        if slow >= MAX_SLOW_ITERATIONS {
            return Err((new_res, iteration));
        }
        res = new_res;
        let scale = 1.0 + x.max_abs();
        let tiny_step = t == 1.0 && step <= STEP_TOLERANCE * scale;
        // Rounding floor: the full step stopped shrinking while already tiny.
        let stagnated = t == 1.0 && step <= 1e-9 * scale && step > 0.5 * previous_step;
        if (tiny_step || stagnated) && res <= RESIDUAL_TOLERANCE {
            return Ok(Converged {
                x,
                residual: res,
                iterations: iteration,
            });
        }
        previous_step = step;
        // Fresh residual and Jacobian at the accepted point.
        res = match ws.evaluate(m, theta_e, &x, true) {
            Some(r) => r,
            None => return Err((res, iteration)),
        };
    }
    Err((res, MAX_NEWTON_ITERATIONS))
}

/// Relative size of the top third of the spectrum of dtheta and w.
/// Harmonic amplitudes below this (absolute; theta and w are O(1) at most) are rounding
/// noise. Without this floor a tiny or zero eta, whose oscillation is itself at rounding
/// level, would never look converged.
const ROUNDING_FLOOR: f64 = 1e-14;

fn spectral_tail(x: &Unknowns) -> f64 {
    let mut worst = 0.0_f64;
    for v in [&x.dtheta, &x.w] {
        let s = Series::from_samples(v);
        let k = s.degree();
        let tail = s.tail_amplitude(2 * k / 3 + 1);
        if tail > ROUNDING_FLOOR {
            worst = worst.max(tail / s.oscillation_amplitude().max(ROUNDING_FLOOR));
        }
    }
    worst
}

/// The linear (first-order loaded) solution as a guess on `n` points:
/// dtheta = eta Re(Th e^{i tau}), w = eta Re(W e^{i tau}) + eta² w*_loaded.
fn linear_guess(g: &Groups, n: usize) -> Option<Unknowns> {
    let fo = loaded_first_order(g)?;
    let mean = -0.5 * (fo.n * fo.u.conj()).re;
    let tau = grid(n);
    let re = |c: crate::numerics::complex::Complex, t: f64| c.re * t.cos() - c.im * t.sin();
    Some(Unknowns {
        dtheta: tau.iter().map(|&t| g.eta * re(fo.theta, t)).collect(),
        w: tau
            .iter()
            .map(|&t| g.eta * re(fo.w, t) + g.eta * g.eta * mean)
            .collect(),
    })
}

fn check_groups(g: &Groups) -> Result<f64, SolveError> {
    let finite = [g.alpha, g.epsilon, g.xi, g.lambda, g.gamma, g.eta];
    let names = ["alpha", "epsilon", "xi", "lambda", "gamma", "eta"];
    for (v, name) in finite.iter().zip(names) {
        if !v.is_finite() {
            return Err(ParamError::NotFinite { name, value: *v }.into());
        }
    }
    let positive = [
        ("alpha", g.alpha),
        ("epsilon", g.epsilon),
        ("xi", g.xi),
        ("lambda", g.lambda),
        ("gamma", g.gamma),
    ];
    for (name, v) in positive {
        if !(v > 0.0) {
            return Err(ParamError::OutOfRange {
                name,
                value: v,
                min: f64::MIN_POSITIVE,
                max: f64::MAX,
                unit: "",
            }
            .into());
        }
    }
    if g.alpha >= std::f64::consts::FRAC_PI_2 {
        return Err(ParamError::OutOfRange {
            name: "alpha",
            value: g.alpha,
            min: 0.0,
            max: std::f64::consts::FRAC_PI_2,
            unit: "rad",
        }
        .into());
    }
    loaded_equilibrium_groups(g.alpha, g.epsilon)
        .map(|eq| eq.theta_e)
        .ok_or_else(|| {
            SolveError::Param(ParamError::OutOfRange {
                name: "epsilon",
                value: g.epsilon,
                min: 0.0,
                max: g.alpha.sin() * (std::f64::consts::FRAC_PI_2 - g.alpha),
                unit: "",
            })
        })
}

/// The next number of harmonics to try: about 1.5 times more (a multiple of 4), since the
/// cost of a level grows as K³ and the spectrum usually needs only a little more.
fn next_harmonics(k: usize, max: usize) -> usize {
    (k.div_ceil(2) * 3)
        .next_multiple_of(4)
        .clamp(k + 4, max.max(k + 4))
}

thread_local! {
    /// Workspaces by grid size, reused across solves (kernels and buffers are the costly
    /// part of a small solve).
    static WORKSPACES: std::cell::RefCell<Vec<Workspace>> = const { std::cell::RefCell::new(Vec::new()) };
}

fn take_workspace(n: usize) -> Workspace {
    WORKSPACES
        .with(|w| {
            let mut w = w.borrow_mut();
            w.iter().position(|ws| ws.n == n).map(|i| w.swap_remove(i))
        })
        .unwrap_or_else(|| Workspace::new(n))
}

fn give_back_workspace(ws: Workspace) {
    WORKSPACES.with(|w| {
        let mut w = w.borrow_mut();
        if w.len() >= 12 {
            w.remove(0);
        }
        w.push(ws);
    });
}

/// Smallest n over the grid of the unknowns `x` (a cheap contact indicator).
fn grid_n_min(g: &Groups, theta_e: f64, x: &Unknowns) -> f64 {
    let m = Model::new(g);
    let ws = take_workspace(x.len());
    let mut p = vec![0.0; x.len()];
    apply_circulant(&ws.d1, &x.dtheta, &mut p);
    give_back_workspace(ws);
    (0..x.len())
        .map(|i| m.local(theta_e + x.dtheta[i], p[i], x.w[i]).n)
        .fold(f64::INFINITY, f64::min)
}

/// Below this grid minimum of n an under-resolved orbit has certainly lost contact, whatever
/// its resolution error: refining it further (costly, as the orbit sharpens past contact
/// loss) is not needed to know that the model no longer applies.
const CLEARLY_LOST: f64 = -0.02;

/// Solve at fixed eta, refining harmonics until the spectrum has decayed.
fn solve_refined(
    g: &Groups,
    theta_e: f64,
    mut x: Unknowns,
    iterations: &mut usize,
    effort: Effort,
) -> Result<(Unknowns, f64, f64), SolveError> {
    let m = Model::new(g);
    loop {
        let n = x.len();
        let k = n / 2;
        let mut ws = take_workspace(n);
        let result = newton(&mut ws, &m, theta_e, x);
        give_back_workspace(ws);
        let c = result.map_err(|(residual, its)| {
            *iterations += its;
            SolveError::NotConverged {
                residual,
                iterations: *iterations,
                harmonics: k,
            }
        })?;
        *iterations += c.iterations;
        let tail = spectral_tail(&c.x);
        if tail <= effort.tail {
            return Ok((c.x, c.residual, tail));
        }
        if grid_n_min(g, theta_e, &c.x) < CLEARLY_LOST {
            return Err(SolveError::ContactLost {
                n_min: None,
                eta_reached: g.eta,
            });
        }
        if k >= effort.max_harmonics {
            return Err(SolveError::NotConverged {
                residual: c.residual,
                iterations: *iterations,
                harmonics: k,
            });
        }
        x =
            c.x.resampled(2 * next_harmonics(k, effort.max_harmonics) + 1, 1.0);
    }
}

/// Assemble the reported orbit from converged unknowns; Err if contact is lost.
fn finish(
    g: &Groups,
    theta_e: f64,
    x: Unknowns,
    residual: f64,
    tail: f64,
    iterations: usize,
    contact: Contact,
) -> Result<PeriodicOrbit, SolveError> {
    let n_points = x.len();
    let m = Model::new(g);
    let ws = take_workspace(n_points);
    let mut p = vec![0.0; n_points];
    apply_circulant(&ws.d1, &x.dtheta, &mut p);
    give_back_workspace(ws);
    let theta: Vec<f64> = x.dtheta.iter().map(|d| theta_e + d).collect();
    let n: Vec<f64> = (0..n_points)
        .map(|i| m.local(theta[i], p[i], x.w[i]).n)
        .collect();
    let (tau_n_min, n_min) = Series::from_samples(&n).minimum(4);
    let mean_w = x.w.iter().sum::<f64>() / n_points as f64;
    if !(n_min > 0.0) && contact == Contact::Required {
        return Err(SolveError::ContactLost {
            n_min: Some(n_min),
            eta_reached: g.eta,
        });
    }
    Ok(PeriodicOrbit {
        groups: *g,
        theta_e,
        tau: grid(n_points),
        theta,
        p,
        w: x.w,
        n,
        mean_w,
        n_min,
        tau_n_min,
        residual,
        iterations,
        harmonics: n_points / 2,
        spectral_tail: tail,
    })
}

/// The periodic orbit of the full model (paper, system "norm") for the groups `g`.
///
/// `guess` (for example the orbit at a neighbouring frequency in a sweep) is used as the
/// starting point, its oscillation scaled by the ratio of amplitudes; without one, the
/// loaded-equilibrium linear solution is. If Newton fails from there, eta is continued up
/// from zero. Errors: invalid groups; [`SolveError::ContactLost`] when the orbit's n falls
/// to zero or below, or the branch of orbits in contact ends before the requested eta;
/// [`SolveError::NotConverged`] otherwise.
pub fn periodic_orbit(
    g: &Groups,
    guess: Option<&PeriodicOrbit>,
) -> Result<PeriodicOrbit, SolveError> {
    solve(g, guess, Contact::Required, Effort::REFERENCE)
}

/// As [`periodic_orbit`] within a bounded effort (see [`Effort::INTERACTIVE`]): for the
/// page, where a crafted link must not keep the main thread busy for seconds.
pub fn periodic_orbit_bounded(
    g: &Groups,
    guess: Option<&PeriodicOrbit>,
    effort: Effort,
) -> Result<PeriodicOrbit, SolveError> {
    solve(g, guess, Contact::Required, effort)
}

/// How hard the solver may try: the spectral tail to reach, the most harmonics, and the
/// most Newton iterations over all levels and continuation steps of one solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Effort {
    pub tail: f64,
    pub max_harmonics: usize,
    pub max_iterations: usize,
    /// Try the half-period mirror problem when the direct path fails (doubles the cost of
    /// a failure, so the page does without it).
    pub use_symmetry: bool,
}

impl Effort {
    /// CLI and tests: reference accuracy, up to 256 harmonics, practically unbounded.
    pub const REFERENCE: Effort = Effort {
        tail: TAIL_TOLERANCE,
        max_harmonics: MAX_HARMONICS,
        max_iterations: 100_000,
        use_symmetry: true,
    };
    /// The page: interactive accuracy, at most 64 harmonics (a 258x258 Newton matrix, about
    /// 10 ms per iteration in wasm) and 120 Newton iterations (ordinary points need 3 to 30),
    /// so that no single solve blocks the page for long; beyond that the point is reported
    /// as not converged.
    pub const INTERACTIVE: Effort = Effort {
        tail: INTERACTIVE_TAIL_TOLERANCE,
        max_harmonics: 64,
        max_iterations: 120,
        use_symmetry: false,
    };
    /// Root searches on n_min (the contact limit, run in a worker): interactive tail, but
    /// the full harmonic budget, since orbits near n = 0 can need many harmonics and a
    /// give-up must not be mistaken for contact loss.
    pub const CONTACT_SEARCH: Effort = Effort {
        tail: INTERACTIVE_TAIL_TOLERANCE,
        max_harmonics: MAX_HARMONICS,
        max_iterations: 100_000,
        use_symmetry: false,
    };
    /// The page's current point: reference accuracy (its read-outs are compared with the
    /// CLI) within the interactive bounds.
    pub const INTERACTIVE_REFERENCE: Effort = Effort {
        tail: TAIL_TOLERANCE,
        ..Effort::INTERACTIVE
    };
}

/// As [`periodic_orbit`], but an orbit whose n dips to zero or below is returned too (its
/// `n_min` is then <= 0). Such an orbit is outside the model's validity; it is what the
/// time-series panel shows past contact loss and what the contact-limit search brackets.
/// Orbits far past contact loss that would need very many harmonics are still errors.
pub fn periodic_orbit_allowing_contact_loss(
    g: &Groups,
    guess: Option<&PeriodicOrbit>,
    effort: Effort,
) -> Result<PeriodicOrbit, SolveError> {
    solve(g, guess, Contact::MayBeLost, effort)
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Contact {
    Required,
    MayBeLost,
}

fn solve(
    g: &Groups,
    guess: Option<&PeriodicOrbit>,
    contact: Contact,
    effort: Effort,
) -> Result<PeriodicOrbit, SolveError> {
    solve_inner(g, guess, contact, effort, false)
}

fn solve_inner(
    g: &Groups,
    guess: Option<&PeriodicOrbit>,
    contact: Contact,
    effort: Effort,
    mirrored: bool,
) -> Result<PeriodicOrbit, SolveError> {
    let theta_e = check_groups(g)?;
    let mut iterations = 0;
    let start = guess
        .filter(|o| o.groups.eta != 0.0 && o.groups.eta.is_finite())
        .map(|o| {
            let x = Unknowns {
                dtheta: o.theta.iter().map(|t| t - o.theta_e).collect(),
                w: o.w.clone(),
            };
            // Start coarse: Newton iterations at the guess's full resolution are costly, and
            // the refinement loop returns to it in one or two iterations per level.
            x.resampled(2 * INITIAL_HARMONICS + 1, g.eta / o.groups.eta)
        })
        .or_else(|| linear_guess(g, 2 * INITIAL_HARMONICS + 1));
    if let Some(x) = start {
        if let Ok((x, residual, tail)) = solve_refined(g, theta_e, x, &mut iterations, effort) {
            return finish(g, theta_e, x, residual, tail, iterations, contact);
        }
    }
    let direct = continue_in_eta(g, theta_e, iterations, contact, effort);
    match direct {
        Err(SolveError::NotConverged { .. })
            if g.eta != 0.0 && !mirrored && effort.use_symmetry =>
        {
            mirror(g, theta_e, contact, effort).unwrap_or(direct)
        }
        other => other,
    }
}

/// The orbit for -eta shifted by half a period is the orbit for eta (tau -> tau + pi maps
/// sin(tau) to -sin(tau) and leaves the rest of "norm" unchanged). When Newton cannot reach
/// the orbit for eta along its own path, try the mirrored problem, shift its solution, and
/// polish it with Newton at eta (one iteration if the symmetry holds, as it must).
fn mirror(
    g: &Groups,
    theta_e: f64,
    contact: Contact,
    effort: Effort,
) -> Option<Result<PeriodicOrbit, SolveError>> {
    let other = solve_inner(&g.with_eta(-g.eta), None, contact, effort, true).ok()?;
    let n = other.tau.len();
    let shift = |v: &[f64]| -> Vec<f64> {
        let series = Series::from_samples(v);
        grid(n)
            .into_iter()
            .map(|t| series.eval(t + std::f64::consts::PI))
            .collect()
    };
    let x = Unknowns {
        dtheta: shift(&other.theta)
            .into_iter()
            .map(|t| t - theta_e)
            .collect(),
        w: shift(&other.w),
    };
    let mut iterations = other.iterations;
    let (x, residual, tail) = solve_refined(g, theta_e, x, &mut iterations, effort).ok()?;
    Some(finish(g, theta_e, x, residual, tail, iterations, contact))
}

/// Natural-parameter continuation in eta from 0 to g.eta, with adaptive steps. Stops with
/// [`SolveError::ContactLost`] as soon as an orbit on the way has n <= 0: past that point
/// the model no longer applies, whatever happens at larger eta.
fn continue_in_eta(
    g: &Groups,
    theta_e: f64,
    mut iterations: usize,
    contact: Contact,
    effort: Effort,
) -> Result<PeriodicOrbit, SolveError> {
    const MIN_STEP: f64 = 1e-4;
    let target = g.eta;
    let mut reached = 0.0_f64;
    let mut last: Option<Unknowns> = None;
    let mut step = 0.2;
    loop {
        if iterations > effort.max_iterations {
            return Err(SolveError::NotConverged {
                residual: f64::INFINITY,
                iterations,
                harmonics: last.as_ref().map_or(0, |x| x.len() / 2),
            });
        }
        let s = (reached + step).min(1.0);
        let gs = g.with_eta(target * s);
        let guess = match &last {
            Some(x) => Some(x.resampled(2 * INITIAL_HARMONICS + 1, s / reached)),
            None => linear_guess(&gs, 2 * INITIAL_HARMONICS + 1),
        };
        let solved = match guess {
            Some(x) => solve_refined(&gs, theta_e, x, &mut iterations, effort),
            None => Err(SolveError::NotConverged {
                residual: f64::INFINITY,
                iterations,
                harmonics: 0,
            }),
        };
        match solved {
            Ok((x, residual, tail)) => {
                reached = s;
                if reached >= 1.0 {
                    return finish(g, theta_e, x, residual, tail, iterations, contact);
                }
                if contact == Contact::Required && grid_n_min(&gs, theta_e, &x) <= 0.0 {
                    return Err(SolveError::ContactLost {
                        n_min: None,
                        eta_reached: gs.eta,
                    });
                }
                last = Some(x);
                step = (step * 1.5).min(0.5);
            }
            Err(SolveError::ContactLost { .. }) => {
                return Err(SolveError::ContactLost {
                    n_min: None,
                    eta_reached: gs.eta,
                })
            }
            Err(_) => {
                step *= 0.5;
                if step < MIN_STEP {
                    return Err(SolveError::NotConverged {
                        residual: f64::INFINITY,
                        iterations,
                        harmonics: last.as_ref().map_or(0, |x| x.len() / 2),
                    });
                }
            }
        }
    }
}
