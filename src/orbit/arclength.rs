//! Pseudo-arclength continuation of the periodic orbit in the shaker frequency f, around
//! the folds where the resonance bends over (docs/MODEL.md, "Continuation and stability").
//!
//! The unknowns are the collocation samples x = (dtheta, w) at the N grid points and
//! s = ln f. The equations are the N + N collocation residuals R(x, s) = 0 (the orbit
//! solver's, on a collocation workspace with one extra unknown) and the arclength condition
//!
//!   < t, (x, s) - (x_pred, s_pred) > = 0,   (x_pred, s_pred) = (x_k, s_k) + h t,
//!
//! with t the unit tangent of the branch at the last point (x_k, s_k) and the inner product
//! <a, b> = (a_dtheta · b_dtheta + a_w · b_w) / N + a_s b_s (the samples' mean, so that it
//! does not depend on the grid). The augmented Jacobian \[J_x  J_s; t\] stays regular at a
//! fold, where J_x alone is singular and f ceases to grow along the branch: a fold is where
//! ds/dsigma, the tangent's s component, changes sign. The tangent at the new point solves
//! \[J_x J_s; t_k\] t = (0, 1), normalised, which keeps its orientation.

use crate::error::{ParamError, SolveError};
use crate::model::groups::Groups;
use crate::model::loaded::loaded_equilibrium_groups;
use crate::model::params::{Amplitude, BotParams};
use crate::model::rhs::Model;
use crate::numerics::dot;
use crate::numerics::fourier::Series;
use crate::orbit::collocation::{
    next_harmonics, periodic_orbit_allowing_contact_loss, spectral_tail, Unknowns, Workspace,
    Workspaces, INITIAL_HARMONICS, INTERACTIVE_TAIL_TOLERANCE, RESIDUAL_TOLERANCE, TAIL_TOLERANCE,
};
use crate::orbit::effort::Effort;
use serde::Serialize;
use std::fmt;

/// First arclength step (in the norm of the module's inner product).
const FIRST_STEP: f64 = 0.01;
/// Largest arclength step: 2% in f where the branch is flat in f.
const MAX_STEP: f64 = 0.02;
/// Smallest arclength step before the continuation gives up.
const MIN_STEP: f64 = 1e-6;
/// Most accepted steps along one branch.
pub const MAX_BRANCH_STEPS: usize = 1000;
/// Newton iterations of one corrector before the step is halved.
const MAX_CORRECTOR_ITERATIONS: usize = 10;
/// Correctors that converge within this many iterations let the step grow.
const FAST_CORRECTOR: usize = 3;
/// Growth of the step after a fast corrector.
const STEP_GROWTH: f64 = 1.5;
/// The corrector may move the point at most this fraction of the step away from the
/// prediction; more means it may have jumped to another part of the branch.
const MAX_CORRECTION: f64 = 0.5;
/// Consecutive tangents must make an angle with cosine at least this (a sharper turn is
/// resolved with a shorter step).
const MIN_TANGENT_COSINE: f64 = 0.9;
/// Newton ends when a step's max-norm is below this, relative to 1 + |x|.
const STEP_TOLERANCE: f64 = 1e-10;
/// Relative step in s = ln f of the central differences for d(R1, R2)/ds.
const LOG_F_DIFFERENCE: f64 = 1e-6;
/// Points at which the Hermite interpolant of s is sampled to locate a fold's frequency.
const FOLD_SAMPLES: usize = 64;
/// Most harmonics of a branch's grid: orbits needing more lie far past contact loss, where
/// the model does not apply (and each step would cost a dense LU of order 4K + 2).
pub const MAX_BRANCH_HARMONICS: usize = 128;
/// The branch is followed past contact loss (it may come back into contact around a fold)
/// but not beyond this n_min: deeper, the orbits sharpen towards impacts the model does not
/// describe; the branch from the window's other end covers what lies beyond.
pub const MIN_BRANCH_N_MIN: f64 = -0.5;
/// A point of the branch is resolved when its spectral tail is below this (the page's
/// accuracy); the orbits at the requested frequencies meet [`TAIL_TOLERANCE`].
const BRANCH_TAIL: f64 = INTERACTIVE_TAIL_TOLERANCE;
/// The grid is coarsened to the lowest rung of the harmonic ladder where the tail stays
/// this far below [`BRANCH_TAIL`].
const COARSENING_MARGIN: f64 = 0.1;
/// Oversampling of the interpolant of n when its minimum is found.
const N_MIN_OVERSAMPLING: usize = 4;

/// Why a branch could not be continued at all.
#[derive(Debug, Clone, PartialEq)]
pub enum ArclengthError {
    /// The bot or the amplitude at the starting frequency is invalid.
    Param(ParamError),
    /// The branch's tangent at its first point could not be found (the Newton matrix
    /// there is singular).
    NoTangent {
        /// The starting frequency (Hz).
        f_hz: f64,
    },
    /// No periodic orbit to start from at `f_hz`.
    Start {
        /// The starting frequency (Hz).
        f_hz: f64,
        /// Why the orbit solver found none.
        reason: SolveError,
    },
}

impl fmt::Display for ArclengthError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ArclengthError::Param(e) => write!(f, "{e}"),
            ArclengthError::NoTangent { f_hz } => write!(
                f,
                "no direction to continue the branch in from {f_hz} Hz: the Newton matrix of \
                 the orbit there is singular"
            ),
            ArclengthError::Start { f_hz, reason } => {
                write!(
                    f,
                    "no periodic orbit to continue from at {f_hz} Hz: {reason}"
                )
            }
        }
    }
}

impl std::error::Error for ArclengthError {}

impl From<ParamError> for ArclengthError {
    fn from(e: ParamError) -> Self {
        ArclengthError::Param(e)
    }
}

/// How the continuation of a branch ended.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum BranchEnd {
    /// The branch left the frequency window at its far (or near) end.
    LeftWindow {
        /// The last point's frequency (Hz).
        f_hz: f64,
    },
    /// The arclength step fell below its minimum at `f_hz` (the corrector failed even for
    /// tiny steps: the branch leaves the model's domain there, or ends).
    Stalled {
        /// The last point's frequency (Hz).
        f_hz: f64,
    },
    /// The orbit needs more than the most harmonics allowed (past contact loss the orbit
    /// sharpens).
    Unresolved {
        /// The last point's frequency (Hz).
        f_hz: f64,
        /// Harmonics of the last grid.
        harmonics: usize,
    },
    /// The branch lost contact by more than [`MIN_BRANCH_N_MIN`].
    ContactLostDeeply {
        /// The last point's frequency (Hz).
        f_hz: f64,
        /// Its n_min.
        n_min: f64,
    },
    /// The most steps allowed were taken.
    StepLimit {
        /// The last point's frequency (Hz).
        f_hz: f64,
    },
}

/// One point of a branch of periodic orbits.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BranchPoint {
    /// Shaker frequency (Hz).
    pub f_hz: f64,
    /// The orbit's mean velocity `<w>` (normalised).
    pub mean_w: f64,
    /// The orbit's smallest normal force n = N / (M g) (<= 0: contact lost there).
    pub n_min: f64,
    /// df/dsigma along the branch, the tangent's component in s = ln f times f: its sign
    /// changes at a fold.
    pub df_ds: f64,
    /// Harmonics K of the grid.
    pub harmonics: usize,
}

/// A fold of the branch: f has a local extremum along it (two orbits merge and vanish).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Fold {
    /// The fold's frequency (Hz), from the cubic Hermite interpolant of ln f between the
    /// two points whose df/ds have opposite signs.
    pub f_hz: f64,
    /// Index in [`Branch::points`] of the point before the fold (the next one is after it).
    pub after_point: usize,
}

/// A periodic orbit at one of the requested frequencies, where the branch crosses it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BranchOrbit {
    /// The groups it solves.
    pub groups: Groups,
    /// Its frequency (Hz).
    pub f_hz: f64,
    /// Its state (theta, p, w) at tau = 0.
    pub state: [f64; 3],
    /// Mean velocity `<w>` (normalised).
    pub mean_w: f64,
    /// Smallest normal force n over the period.
    pub n_min: f64,
    /// Max-norm of the collocation residuals.
    pub residual: f64,
    /// Harmonics K.
    pub harmonics: usize,
    /// Index in [`Branch::points`] of the point before the crossing.
    pub after_point: usize,
}

/// A branch of periodic orbits followed by pseudo-arclength continuation in f.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Branch {
    /// The points, in order along the branch.
    pub points: Vec<BranchPoint>,
    /// The folds met, in order.
    pub folds: Vec<Fold>,
    /// The orbits at the requested frequencies, in the order the branch met them.
    pub orbits: Vec<BranchOrbit>,
    /// How the continuation ended.
    pub end: BranchEnd,
}

/// What every orbit of the branch shares: the bot, its amplitude (eta or A held) and its
/// loaded equilibrium, which does not depend on f.
struct Family {
    bot: BotParams,
    amplitude: Amplitude,
    theta_e: f64,
}

impl Family {
    /// The groups at s = ln f; `None` where the amplitude gives no valid eta.
    fn groups(&self, log_f: f64) -> Option<Groups> {
        let f_hz = log_f.exp();
        let eta = self.amplitude.eta_at(f_hz, self.bot.gravity).ok()?;
        Some(Groups::new(&self.bot, f_hz, eta))
    }
}

/// A point (x, s) of the augmented space, or a tangent there.
#[derive(Debug, Clone)]
struct State {
    x: Unknowns,
    log_f: f64,
}

impl State {
    /// The module's inner product: the samples' mean products plus the s product.
    fn dot(&self, other: &State) -> f64 {
        let n = self.x.len() as f64;
        (dot(&self.x.dtheta, &other.x.dtheta) + dot(&self.x.w, &other.x.w)) / n
            + self.log_f * other.log_f
    }

    /// self + h t.
    fn along(&self, t: &State, h: f64) -> State {
        let add = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(a, b)| a + h * b).collect();
        State {
            x: Unknowns {
                dtheta: add(&self.x.dtheta, &t.x.dtheta),
                w: add(&self.x.w, &t.x.w),
            },
            log_f: self.log_f + h * t.log_f,
        }
    }

    /// The same state on a grid of `n` points.
    fn resampled(&self, n: usize) -> State {
        State {
            x: self.x.resampled(n, 1.0),
            log_f: self.log_f,
        }
    }

    /// Scaled to unit norm.
    fn normalised(self) -> Option<State> {
        let norm = self.dot(&self).sqrt();
        (norm > 0.0 && norm.is_finite()).then(|| self.along(&self, 1.0 / norm - 1.0))
    }

    /// From the 2N + 1 entries of a solved system.
    fn from_vector(v: &[f64], n: usize) -> State {
        State {
            x: Unknowns {
                dtheta: v[..n].to_vec(),
                w: v[n..2 * n].to_vec(),
            },
            log_f: v[2 * n],
        }
    }
}

/// The equation added to the collocation equations.
#[derive(Debug, Clone, Copy)]
enum Constraint<'a> {
    /// `<tangent, z - predicted> = 0`.
    Arclength {
        tangent: &'a State,
        predicted: &'a State,
    },
    /// s = the given ln f: the orbit at one frequency.
    FixedLogF(f64),
}

impl Constraint<'_> {
    /// Its residual at `z` and its Jacobian row (2N + 1 entries).
    fn residual_and_row(&self, z: &State) -> (f64, Vec<f64>) {
        let n = z.x.len();
        match *self {
            Constraint::Arclength { tangent, predicted } => {
                let r = tangent.dot(&z.along(predicted, -1.0));
                let scale = 1.0 / n as f64;
                let mut row: Vec<f64> = tangent.x.dtheta.iter().map(|v| v * scale).collect();
                row.extend(tangent.x.w.iter().map(|v| v * scale));
                row.push(tangent.log_f);
                (r, row)
            }
            Constraint::FixedLogF(log_f) => {
                let mut row = vec![0.0; 2 * n + 1];
                row[2 * n] = 1.0;
                (z.log_f - log_f, row)
            }
        }
    }
}

/// A corrected point: the state, its residual, n_min and the Newton iterations taken.
struct Corrected {
    z: State,
    residual: f64,
    n_min: f64,
    iterations: usize,
}

/// The continuation's equations and their solver on each grid.
struct Continuation {
    family: Family,
    workspaces: Workspaces,
}

impl Continuation {
    /// Residuals (R1, R2, constraint) at `z` into the workspace of its grid, with the
    /// Jacobian (the s column by central differences in s) when asked: the max-norm, or
    /// `None` outside the model's domain.
    fn evaluate(&mut self, z: &State, constraint: Constraint<'_>, jacobian: bool) -> Option<f64> {
        let n = z.x.len();
        let theta_e = self.family.theta_e;
        let groups = |s: f64| self.family.groups(s);
        let g = groups(z.log_f)?;
        let mut column = Vec::new();
        if jacobian {
            let h = LOG_F_DIFFERENCE;
            let mut at = |s: f64| -> Option<Vec<f64>> {
                let gs = groups(s)?;
                let ws = self.workspaces.get(n);
                ws.evaluate_at_eta(&Model::new(&gs), theta_e, &z.x, gs.eta, false)?;
                Some(ws.residual[..2 * n].to_vec())
            };
            let (plus, minus) = (at(z.log_f + h)?, at(z.log_f - h)?);
            column = plus
                .iter()
                .zip(&minus)
                .map(|(p, m)| (p - m) / (2.0 * h))
                .collect();
        }
        let ws = self.workspaces.get(n);
        let norm = ws.evaluate_at_eta(&Model::new(&g), theta_e, &z.x, g.eta, jacobian)?;
        let (r, row) = constraint.residual_and_row(z);
        ws.set_extra_equation(r, jacobian.then_some(row.as_slice()))?;
        if jacobian {
            ws.set_extra_column(&column)?;
        }
        Some(norm.max(r.abs()))
    }

    /// Newton's method on the augmented system from `z`, halving a step that does not
    /// decrease the residual (up to 8 times). `None` when it leaves the model's domain or
    /// the amplitude's range, meets a singular matrix or does not converge within
    /// [`MAX_CORRECTOR_ITERATIONS`].
    fn correct(&mut self, mut z: State, constraint: Constraint<'_>) -> Option<Corrected> {
        let n = z.x.len();
        let mut res = self.evaluate(&z, constraint, true)?;
        for iteration in 1..=MAX_CORRECTOR_ITERATIONS {
            let ws = self.workspaces.get(n);
            ws.factor().ok()?;
            let mut step: Vec<f64> = ws.residual.iter().map(|r| -r).collect();
            ws.solve(&mut step)?;
            let step = State::from_vector(&step, n);
            let step_norm = step.x.max_abs().max(step.log_f.abs());
            let mut t = 1.0;
            let (trial, new_res) = loop {
                let trial = z.along(&step, t);
                match self.evaluate(&trial, constraint, false) {
                    Some(r) if r < res || r <= RESIDUAL_TOLERANCE => break (trial, r),
                    _ if t > 1.0 / 256.0 => t *= 0.5,
                    _ => return None,
                }
            };
            z = trial;
            res = new_res;
            let small = step_norm <= STEP_TOLERANCE * (1.0 + z.x.max_abs() + z.log_f.abs());
            if t == 1.0 && res <= RESIDUAL_TOLERANCE && small {
                let n_min = self.n_min(&z, constraint)?;
                return Some(Corrected {
                    z,
                    residual: res,
                    n_min,
                    iterations: iteration,
                });
            }
            self.evaluate(&z, constraint, true)?;
        }
        None
    }

    /// n_min of the orbit `z` (its residuals evaluated again).
    fn n_min(&mut self, z: &State, constraint: Constraint<'_>) -> Option<f64> {
        self.evaluate(z, constraint, false)?;
        let ws = self.workspaces.get(z.x.len());
        Some(
            Series::from_samples(&ws.normal.n)
                .minimum(N_MIN_OVERSAMPLING)
                .1,
        )
    }

    /// The unit tangent at the corrected point `z` oriented along `previous` (positive
    /// inner product), from \[J_x J_s; previous\] t = (0, 1).
    fn tangent(&mut self, z: &State, previous: &State) -> Option<State> {
        let n = z.x.len();
        let constraint = Constraint::Arclength {
            tangent: previous,
            predicted: z,
        };
        self.evaluate(z, constraint, true)?;
        let ws = self.workspaces.get(n);
        ws.factor().ok()?;
        let mut rhs = vec![0.0; 2 * n + 1];
        rhs[2 * n] = 1.0;
        ws.solve(&mut rhs)?;
        State::from_vector(&rhs, n).normalised()
    }

    /// Correct at the grid of `z`, refining the grid (the predicted point, the tangent and
    /// the guess resampled) while the spectrum's top third is above `tail`.
    /// `Err(Some(k))` when more than [`MAX_BRANCH_HARMONICS`] would be needed (k the last).
    fn correct_resolved(
        &mut self,
        guess: State,
        tangent: &State,
        predicted: Option<&State>,
        tail: f64,
    ) -> Result<(Corrected, State), Option<usize>> {
        let (mut guess, mut tangent, mut predicted) = (guess, tangent.clone(), predicted.cloned());
        loop {
            let constraint = match &predicted {
                Some(p) => Constraint::Arclength {
                    tangent: &tangent,
                    predicted: p,
                },
                None => Constraint::FixedLogF(guess.log_f),
            };
            let corrected = self.correct(guess, constraint).ok_or(None)?;
            let k = corrected.z.x.len() / 2;
            if spectral_tail(&corrected.z.x) <= tail {
                return Ok((corrected, tangent));
            }
            if k >= MAX_BRANCH_HARMONICS {
                return Err(Some(k));
            }
            let n = 2 * next_harmonics(k, MAX_BRANCH_HARMONICS) + 1;
            guess = corrected.z.resampled(n);
            tangent = tangent.resampled(n);
            predicted = predicted.map(|p| p.resampled(n));
        }
    }
}

/// Grid points of the lowest rung of the harmonic ladder (from [`INITIAL_HARMONICS`]) on
/// which `x`'s spectral tail is below [`COARSENING_MARGIN`] times [`BRANCH_TAIL`], or its
/// own: past a resonance the branch needs fewer harmonics again.
fn coarsest_grid(x: &Unknowns) -> usize {
    let own = x.len() / 2;
    let mut k = INITIAL_HARMONICS;
    while k < own {
        let n = 2 * k + 1;
        if spectral_tail(&x.resampled(n, 1.0)) <= COARSENING_MARGIN * BRANCH_TAIL {
            return n;
        }
        k = next_harmonics(k, MAX_BRANCH_HARMONICS);
    }
    x.len()
}

/// The state (theta, p, w) at tau = 0 of the orbit `x` about `theta_e`.
fn state_at_zero(ws: &Workspace, theta_e: f64, x: &Unknowns) -> [f64; 3] {
    let p0 = dot(ws.derivative_row(0), &x.dtheta);
    [theta_e + x.dtheta[0], p0, x.w[0]]
}

/// The frequency of the fold between `a` and `b` (tangent s components `ta`, `tb` of
/// opposite signs, a step `h` of arclength apart): the extremum of the cubic Hermite
/// interpolant of s.
fn fold_log_f(a: f64, b: f64, ta: f64, tb: f64, h: f64) -> f64 {
    let hermite = |u: f64| {
        let (u2, u3) = (u * u, u * u * u);
        (2.0 * u3 - 3.0 * u2 + 1.0) * a
            + (u3 - 2.0 * u2 + u) * h * ta
            + (-2.0 * u3 + 3.0 * u2) * b
            + (u3 - u2) * h * tb
    };
    let samples = (0..=FOLD_SAMPLES).map(|i| hermite(i as f64 / FOLD_SAMPLES as f64));
    // A fold where f grows before it is a maximum of s, else a minimum.
    if ta > 0.0 {
        samples.fold(f64::NEG_INFINITY, f64::max)
    } else {
        samples.fold(f64::INFINITY, f64::min)
    }
}

/// Follow the branch of periodic orbits through the orbit the solver finds at `from_hz`,
/// towards `to_hz` (up or down in f), by pseudo-arclength continuation around any fold,
/// until it leaves the window between the two frequencies, stalls, needs more than
/// [`MAX_BRANCH_HARMONICS`], loses contact by more than [`MIN_BRANCH_N_MIN`] or has
/// taken [`MAX_BRANCH_STEPS`] steps. Orbits past contact loss are
/// followed too (the equations hold while the denominator of n stays positive); their
/// points have n_min <= 0. At each frequency of `targets` that the branch crosses, the
/// orbit there is solved (with s fixed) and returned in [`Branch::orbits`].
pub fn continue_branch(
    bot: &BotParams,
    amplitude: Amplitude,
    from_hz: f64,
    to_hz: f64,
    targets: &[f64],
) -> Result<Branch, ArclengthError> {
    bot.validate()?;
    let g0 = Groups::new(bot, from_hz, amplitude.eta_at(from_hz, bot.gravity)?);
    let start = |reason| ArclengthError::Start {
        f_hz: from_hz,
        reason,
    };
    let eq = loaded_equilibrium_groups(g0.alpha, g0.epsilon).ok_or_else(|| {
        start(SolveError::NoStartingGuess {
            alpha: g0.alpha,
            epsilon: g0.epsilon,
        })
    })?;
    let orbit =
        periodic_orbit_allowing_contact_loss(&g0, None, Effort::REFERENCE).map_err(start)?;
    let mut walk = Walk {
        continuation: Continuation {
            family: Family {
                bot: *bot,
                amplitude,
                theta_e: eq.theta_e,
            },
            workspaces: Workspaces::with_extra_unknown(),
        },
        window: (from_hz.min(to_hz).ln(), from_hz.max(to_hz).ln()),
        targets: targets.iter().map(|f| f.ln()).collect(),
        branch: Branch {
            points: Vec::new(),
            folds: Vec::new(),
            orbits: Vec::new(),
            end: BranchEnd::StepLimit { f_hz: from_hz },
        },
    };
    let z0 = State {
        x: Unknowns::of_orbit(&orbit),
        log_f: from_hz.ln(),
    };
    let direction = if to_hz >= from_hz { 1.0 } else { -1.0 };
    walk.run(z0, direction, orbit.n_min)
        .ok_or(ArclengthError::NoTangent { f_hz: from_hz })?;
    Ok(walk.branch)
}

/// The state of one continuation run.
struct Walk {
    continuation: Continuation,
    /// ln f at the window's ends.
    window: (f64, f64),
    /// ln f of the requested frequencies.
    targets: Vec<f64>,
    branch: Branch,
}

impl Walk {
    /// Continue from `z0` (n_min `n_min0`) in the direction of s of `direction`; `None`
    /// when the first tangent cannot be found.
    fn run(&mut self, z0: State, direction: f64, n_min0: f64) -> Option<()> {
        let n = z0.x.len();
        let e_s = State {
            x: Unknowns {
                dtheta: vec![0.0; n],
                w: vec![0.0; n],
            },
            log_f: direction,
        };
        let mut tangent = self.continuation.tangent(&z0, &e_s)?;
        self.push_point(&z0, &tangent, n_min0);
        let (mut z, mut h) = (z0, FIRST_STEP);
        for _ in 0..MAX_BRANCH_STEPS {
            let f_hz = z.log_f.exp();
            if z.log_f < self.window.0 || z.log_f > self.window.1 {
                self.branch.end = BranchEnd::LeftWindow { f_hz };
                return Some(());
            }
            match self.step(&z, &tangent, h) {
                Step::Accepted(next, next_tangent, iterations) => {
                    self.record(&z, &tangent, &next, &next_tangent, h);
                    if iterations <= FAST_CORRECTOR {
                        h = (h * STEP_GROWTH).min(MAX_STEP);
                    }
                    let n = coarsest_grid(&next.x);
                    (z, tangent) = (next.resampled(n), next_tangent.resampled(n));
                    let n_min = self.branch.points.last().map_or(1.0, |p| p.n_min);
                    if !(n_min >= MIN_BRANCH_N_MIN) {
                        self.branch.end = BranchEnd::ContactLostDeeply {
                            f_hz: z.log_f.exp(),
                            n_min,
                        };
                        return Some(());
                    }
                }
                Step::Rejected => {
                    h *= 0.5;
                    if h < MIN_STEP {
                        self.branch.end = BranchEnd::Stalled { f_hz };
                        return Some(());
                    }
                }
                Step::Unresolved(harmonics) => {
                    self.branch.end = BranchEnd::Unresolved { f_hz, harmonics };
                    return Some(());
                }
            }
        }
        self.branch.end = BranchEnd::StepLimit {
            f_hz: z.log_f.exp(),
        };
        Some(())
    }

    /// One predictor-corrector step of length `h` from `z` along `tangent`.
    fn step(&mut self, z: &State, tangent: &State, h: f64) -> Step {
        let predicted = z.along(tangent, h);
        let result = self.continuation.correct_resolved(
            predicted.clone(),
            tangent,
            Some(&predicted),
            BRANCH_TAIL,
        );
        let (corrected, tangent_used) = match result {
            Ok(c) => c,
            Err(Some(k)) => return Step::Unresolved(k),
            Err(None) => return Step::Rejected,
        };
        let predicted = predicted.resampled(corrected.z.x.len());
        let moved = corrected.z.along(&predicted, -1.0);
        if moved.dot(&moved).sqrt() > MAX_CORRECTION * h {
            return Step::Rejected;
        }
        let Some(next_tangent) = self.continuation.tangent(&corrected.z, &tangent_used) else {
            return Step::Rejected;
        };
        if next_tangent.dot(&tangent_used) < MIN_TANGENT_COSINE {
            return Step::Rejected;
        }
        self.push_point(&corrected.z, &next_tangent, corrected.n_min);
        Step::Accepted(corrected.z, next_tangent, corrected.iterations)
    }

    /// Keep the point `z` with its tangent and n_min.
    fn push_point(&mut self, z: &State, tangent: &State, n_min: f64) {
        let f_hz = z.log_f.exp();
        self.branch.points.push(BranchPoint {
            f_hz,
            mean_w: z.x.w.iter().sum::<f64>() / z.x.len() as f64,
            n_min,
            df_ds: f_hz * tangent.log_f,
            harmonics: z.x.len() / 2,
        });
    }

    /// A fold between the points `a` and `b` (just pushed), and the requested orbits the
    /// step from `a` to `b` crossed.
    fn record(&mut self, a: &State, ta: &State, b: &State, tb: &State, h: f64) {
        let after_point = self.branch.points.len() - 2;
        if ta.log_f * tb.log_f < 0.0 {
            let log_f = fold_log_f(a.log_f, b.log_f, ta.log_f, tb.log_f, h);
            self.branch.folds.push(Fold {
                f_hz: log_f.exp(),
                after_point,
            });
        }
        let n = b.x.len();
        let a = a.resampled(n);
        for i in 0..self.targets.len() {
            let target = self.targets[i];
            let (da, db) = (a.log_f - target, b.log_f - target);
            if da * db > 0.0 || da == db || da == 0.0 {
                continue;
            }
            // Linear interpolation between the two points as the guess, then s fixed.
            let u = da / (da - db);
            let guess = a.along(&b.along(&a, -1.0), u);
            let guess = State {
                log_f: target,
                ..guess
            };
            if let Some(orbit) = self.orbit_at(guess, tb, after_point) {
                self.branch.orbits.push(orbit);
            }
        }
    }

    /// The orbit at the guess's frequency, solved with s fixed.
    fn orbit_at(
        &mut self,
        guess: State,
        tangent: &State,
        after_point: usize,
    ) -> Option<BranchOrbit> {
        let (corrected, _) = self
            .continuation
            .correct_resolved(guess, tangent, None, TAIL_TOLERANCE)
            .ok()?;
        let z = corrected.z;
        let f_hz = z.log_f.exp();
        let groups = self.continuation.family.groups(z.log_f)?;
        let ws = self.continuation.workspaces.get(z.x.len());
        let state = state_at_zero(ws, self.continuation.family.theta_e, &z.x);
        Some(BranchOrbit {
            groups,
            f_hz,
            state,
            mean_w: z.x.w.iter().sum::<f64>() / z.x.len() as f64,
            n_min: corrected.n_min,
            residual: corrected.residual,
            harmonics: z.x.len() / 2,
            after_point,
        })
    }
}

/// What one predictor-corrector step came to.
enum Step {
    /// The next point, its tangent and the corrector's iterations.
    Accepted(State, State, usize),
    /// Rejected: try a shorter step.
    Rejected,
    /// The branch needs more harmonics than allowed.
    Unresolved(usize),
}
