//! The periodic orbit in contact by time integration, where Fourier collocation cannot
//! resolve it (docs/MODEL.md, "Fallback by integration").
//!
//! At large eta some orbits keep contact but their spectrum decays too slowly for the most
//! harmonics a solve allows (`SolveError::HarmonicsExhausted`): the collocation grid runs
//! out while the orbit itself is smooth enough for a time stepper. RK4 shooting does not
//! care about the spectrum: it is continued in eta from the loaded equilibrium on a coarse
//! step ([`coarse_steps_per_period`]), then
//! polished at [`FINE_STEPS`] steps a period. The orbit is checked by its own residual,
//! the periodicity defect |y(2 pi) - y(0)|, and its n_min and force-balance margin come
//! from the integration. Where the continuation at the coarse step stalls short of any
//! boundary it goes on at [`FINE_STEPS`] ([`FineStage`]: the variational Newton matrix
//! first, central differences within a budget of RK4 steps where its verdict is not
//! decisive). Where it cannot reach
//! the target, the last orbit
//! it solved and one just below name what ends the family of orbits in contact: the
//! singular set of the force balance ([`SolveError::ForceBalanceSingular`], as for the
//! collocation's continuation; [`SolveError::Jamming`] where the friction limit is set and
//! the jamming condition holds at the last orbit's point of least margin), contact loss ([`SolveError::ContactLost`]) or a fold in
//! eta ([`ContactOrbitError::Fold`]: a Floquet multiplier reaching +1).

use crate::error::{JammingPoint, SolveError};
use crate::model::groups::Groups;
use crate::model::loaded::loaded_equilibrium_groups;
use crate::model::rhs::Model;
use crate::numerics::rk4;
use crate::orbit::adaptive_map::{adaptive_period, MAP_TOLERANCE};
use crate::orbit::floquet::{eigenvalues_3x3, monodromy, Multiplier};
use crate::orbit::shooting::{
    shoot_with, shooting_continued_charged, PeriodJacobian, Rk4Budget, ShootingOrbit,
    ShootingStalled, MAX_SHOOTING_ITERATIONS, MIN_SHOOTING_STEP,
};
use std::f64::consts::TAU;
use std::fmt;

/// RK4 steps a period of the polished orbit: as the CLI's `--check` (step 3e-4 in tau).
pub const FINE_STEPS: usize = 20_000;

/// A continuation that ends with its last orbit's force-balance margin (S - xi u C) / S
/// below this, n_min still positive, has run into the singular set of the force balance
/// (the collocation's continuation uses the same bound).
pub const SINGULAR_MARGIN: f64 = 0.1;

/// A periodic orbit in contact found by shooting.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IntegratedOrbit {
    /// The orbit: its state at tau = 0, `<w>`, n_min and periodicity defect (`residual`),
    /// by the integration `integration` names.
    pub orbit: ShootingOrbit,
    /// How it was integrated.
    pub integration: Integration,
    /// The least (S - xi u C) / S over the period (1 without slip, 0 at the singular set).
    pub margin: f64,
    /// The largest normal force n over the period.
    pub n_max: f64,
    /// The largest bristle angle alpha + eps theta over the period (rad).
    pub largest_bristle_angle: f64,
    /// Newton iterations of the last solve.
    pub iterations: usize,
}

/// The integration an [`IntegratedOrbit`] comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Integration {
    /// Adaptive DOP853 at [`MAP_TOLERANCE`] ([`PeriodJacobian::Adaptive`]; the default).
    Adaptive,
    /// RK4 at [`FINE_STEPS`] steps a period, continued at `coarse_steps` a period first
    /// ([`contact_orbit_by_rk4_shooting_with`]).
    Rk4 {
        /// RK4 steps a period of the coarse continuation.
        coarse_steps: usize,
        /// `<w>` of the coarse orbit at the target (an estimate of the integration error
        /// is the difference from the fine one, divided by (fine / coarse)⁴ - 1).
        coarse_mean_w: f64,
    },
}

impl fmt::Display for Integration {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Integration::Adaptive => write!(
                f,
                "shooting with an adaptive integrator (DOP853, tolerance {MAP_TOLERANCE:.0e})"
            ),
            Integration::Rk4 { .. } => write!(f, "RK4 shooting ({FINE_STEPS} steps a period)"),
        }
    }
}

/// The force balance over one period of the orbit from `y0` (`steps` RK4 steps): the least
/// margin (S - xi u C) / S and the largest n.
pub fn force_balance_along(m: &Model, y0: [f64; 3], steps: usize) -> (f64, f64) {
    let (margin, n_max, _) = force_balance_with_jamming(m, y0, steps);
    (margin, n_max)
}

/// As [`force_balance_along`], with the jamming condition checked at the state of least
/// margin on the way ([`Model::jamming_point`]: `Some` where the friction limit is set and
/// mu_s >= tan(alpha + phi) holds there).
pub fn force_balance_with_jamming(
    m: &Model,
    y0: [f64; 3],
    steps: usize,
) -> (f64, f64, Option<JammingPoint>) {
    let (mut margin, mut n_max) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut least = None;
    let mut observe = |y: &[f64; 3]| {
        let l = m.local(y[0], y[1], y[2]);
        if l.den / l.s < margin {
            margin = l.den / l.s;
            least = Some(*y);
        }
        n_max = n_max.max(l.n);
    };
    observe(&y0);
    rk4::integrate(
        |tau, y: &[f64; 3]| m.rhs(tau, *y),
        0.0,
        y0,
        TAU / steps as f64,
        steps,
        |_, y| observe(y),
    );
    let jamming = least.and_then(|[theta, p, w]| m.jamming_point(theta, p, w));
    (margin, n_max, jamming)
}

/// The largest bristle angle alpha + phi = alpha + eps theta over one period of the orbit
/// from `y0` (`steps` RK4 steps, rad), to check the model's geometry (below 90 deg).
pub fn largest_bristle_angle_along(m: &Model, y0: [f64; 3], steps: usize) -> f64 {
    let mut theta_max = y0[0];
    rk4::integrate(
        |tau, y: &[f64; 3]| m.rhs(tau, *y),
        0.0,
        y0,
        TAU / steps as f64,
        steps,
        |_, y| theta_max = theta_max.max(y[0]),
    );
    m.alpha + m.epsilon * theta_max
}

/// Restarts of the shooting continuation from the last orbit it reached: each restart's
/// smallest step is 1/64 of the way still left, so that the steps shrink geometrically
/// where the branch sharpens (Newton on the period map has no line search).
pub const MAX_RESTARTS: usize = 4;

/// Restarts from rest, each heading for [`NEARER_FROM_REST`] times less eta, where the
/// continuation finds no orbit at all, not even at its first and smallest step: its
/// smallest step is then 1/64 of 1/256 of the target, below which the linear guess is as
/// good as the loaded equilibrium's at rest.
pub const MAX_RESTARTS_FROM_REST: usize = 2;

/// How much nearer (in eta) a restart from rest heads (see [`MAX_RESTARTS_FROM_REST`]).
pub const NEARER_FROM_REST: f64 = 16.0;

/// One orbit on the continuation's way: its eta, n_min and force-balance margin.
#[derive(Debug, Clone, Copy)]
struct OnTheWay {
    eta: f64,
    n_min: f64,
    margin: f64,
    n_max: f64,
    /// The jamming condition at the orbit's state of least margin, where it holds.
    jamming: Option<JammingPoint>,
    /// Whether the friction limit is set (then the margin reaches 0 only where the
    /// jamming condition holds).
    limited: bool,
}

impl OnTheWay {
    fn of(g: &Groups, orbit: &ShootingOrbit, eta: f64, resolution: Resolution) -> Self {
        let m = Model::new(&g.with_eta(eta));
        let (margin, n_max, jamming) = match resolution {
            Resolution::Rk4(steps, _) => force_balance_with_jamming(&m, orbit.y0, steps),
            Resolution::Adaptive => orbit.along.map_or((f64::NAN, f64::NAN, None), |a| {
                let [theta, p, w] = a.least_margin_state;
                (a.margin, a.n_max, m.jamming_point(theta, p, w))
            }),
        };
        OnTheWay {
            eta,
            n_min: orbit.n_min,
            margin,
            n_max,
            jamming,
            limited: m.friction_limit.is_some(),
        }
    }
}

/// Why a continuation that stopped at `last` (after `before`) cannot go on, when the
/// branch visibly ends there: extrapolating n_min and the margin linearly in eta from the
/// two orbits, the one that reaches 0 first names the boundary, contact loss
/// ([`SolveError::ContactLost`]) or the singular force balance
/// ([`SolveError::ForceBalanceSingular`]); only when the last orbit is near it (n_min
/// below [`NEAR_CONTACT_LOSS`] or the margin below [`SINGULAR_MARGIN`]; with
/// `extrapolated`, also a margin below [`REACH_MARGIN`] whose linear extrapolation reaches
/// 0 within [`FOLD_WITHIN_STEPS`] of the continuation's smallest steps: on a sample bot
/// the margin falls by 0.06 per 0.0044 in eta and the steps stall at 0.19). Near a fold
/// every quantity falls like a square root, so the extrapolated test is made only after
/// [`fold_ahead`] has found no fold.
fn boundary_ahead(
    last: OnTheWay,
    before: Option<OnTheWay>,
    eta_target: f64,
    extrapolated: bool,
) -> Option<SolveError> {
    let ahead = |value: f64, previous: Option<f64>| -> f64 {
        match (before, previous) {
            (Some(b), Some(p)) if p > value && last.eta > b.eta => {
                value * (last.eta - b.eta) / (p - value)
            }
            _ => f64::INFINITY,
        }
    };
    let to_contact_loss = ahead(last.n_min, before.map(|b| b.n_min));
    let to_singular = ahead(last.margin, before.map(|b| b.margin));
    let singular = || {
        SolveError::jamming_or(
            SolveError::ForceBalanceSingular {
                eta_reached: last.eta,
                eta_target,
                margin: last.margin,
                n_max: last.n_max,
                n_min: last.n_min,
            },
            last.jamming,
        )
    };
    let lost = |singular_as_near| SolveError::ContactLost {
        n_min: None,
        eta_reached: last.eta,
        singular_as_near,
    };
    // Within reach (when asked): the margin's linear extrapolation reaches 0 within the
    // continuation's smallest steps past the last orbit, where the steps failed.
    let reach = FOLD_WITHIN_STEPS * MIN_SHOOTING_STEP * (eta_target - last.eta).abs();
    let within_reach = extrapolated && last.margin < REACH_MARGIN && to_singular <= reach;
    // With the friction limit the margin reaches 0 only where the jamming condition holds
    // (elsewhere it has the floor 1 - mu_s / tan(alpha + phi) > 0).
    let can_be_singular = !last.limited || last.jamming.is_some();
    let near_singular = (last.margin < SINGULAR_MARGIN || within_reach) && can_be_singular;
    let near_lost = last.n_min < NEAR_CONTACT_LOSS;
    match (near_lost, near_singular) {
        // Both near: the nearer by extrapolation, its message saying the other is as near.
        (true, true) if to_contact_loss <= to_singular => Some(lost(true)),
        (true, true) | (false, true) => Some(singular()),
        (true, false) => Some(lost(false)),
        (false, false) => None,
    }
}

/// Most RK4 steps a period of the coarse continuation ([`coarse_steps_per_period`]): it
/// only has to stay on the branch; the orbit reported is polished at
/// [`FINE_STEPS`].
pub const MAX_COARSE_STEPS: usize = 4096;

/// Newton iterations per continuation step: from the previous orbit a step that
/// converges takes 3 to 5, so a step that needs more is better halved.
pub const STEP_ITERATIONS: usize = 8;

/// The neighbour whose orbit gives the rates of n_min and the margin at a stall, as a
/// fraction of the eta reached below it.
const NEIGHBOUR_STEP: f64 = 1e-3;

/// A continuation that ends with its last orbit's n_min below this has reached the end
/// of the family of orbits in contact (n_min falls to 0 within the next small steps).
/// Defined with the errors, whose message for the singular force balance names it.
pub use crate::error::NEAR_CONTACT_LOSS;

/// Why [`contact_orbit_by_shooting`] found no orbit in contact at the target.
#[derive(Debug, Clone, PartialEq)]
pub enum ContactOrbitError {
    /// The solver's verdict: no loaded equilibrium, the end of the family of orbits in
    /// contact at contact loss or at the singular force balance, or a "not converged" kind.
    Solve(SolveError),
    /// The family of orbits in contact continued in eta from rest folds back before the
    /// target (a saddle-node: one Floquet multiplier of its orbits reaches +1, so
    /// det(M - I) of the monodromy matrix M falls to 0), with n_min and the force-balance
    /// margin still positive: no orbit of that family exists at the target, and the bot
    /// leaves it for another motion.
    Fold {
        /// The fold's eta, extrapolated linearly in eta from det(M - I) at the last two
        /// orbits (an upper bound: det(M - I) falls like the square root of the distance).
        eta_fold: f64,
        /// The eta of the last orbit solved, below the fold.
        eta_reached: f64,
        /// The eta asked for.
        eta_target: f64,
        /// The last orbit's Floquet multiplier nearest to +1 (a complex pair about to meet
        /// on the real axis, or a real one).
        multiplier: Multiplier,
        /// The last orbit's n_min.
        n_min: f64,
        /// The last orbit's state (theta, p, w) at tau = 0 (where the hybrid model starts).
        state: [f64; 3],
    },
    /// Where the variational stage at [`FINE_STEPS`] stalls near both boundaries at once
    /// (its verdict not decisive, see [`FineStage::VariationalFirst`]), the central
    /// differences that decide there ran out of their budget of RK4 steps
    /// ([`FINE_CENTRAL_DIFFERENCES_RK4_STEPS`]) before they stalled or reached the
    /// target: a bound on the cost, not a verdict on the model.
    FineBudgetSpent {
        /// RK4 steps the central differences spent.
        rk4_steps: usize,
        /// Their budget.
        max_rk4_steps: usize,
        /// The eta of their last orbit (where the variational stage stalled, if they
        /// solved none).
        eta_reached: f64,
        /// The eta asked for.
        eta_target: f64,
        /// What the variational stage named (not decisive there).
        variational: Box<ContactOrbitError>,
    },
}

impl fmt::Display for ContactOrbitError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ContactOrbitError::Solve(e) => e.fmt(f),
            ContactOrbitError::Fold {
                eta_fold,
                eta_reached,
                eta_target,
                multiplier,
                n_min,
                ..
            } => write!(
                f,
                "the family of orbits in contact continued from rest folds back at eta = \
                 {eta_fold:.6} (of {eta_target:.6} asked; a Floquet multiplier reaches +1 \
                 there: the nearest is {:.4}{:+.4}i at eta = {eta_reached:.6}, where n_min = \
                 {n_min:.4}), so none of its orbits exists at these settings",
                multiplier.re, multiplier.im
            ),
            ContactOrbitError::FineBudgetSpent {
                rk4_steps,
                max_rk4_steps,
                eta_reached,
                eta_target,
                variational,
            } => write!(
                f,
                "where the family of orbits in contact ends near both boundaries at once \
                 (contact loss and the singular force balance), the continuation at \
                 {FINE_STEPS} RK4 steps a period with central differences ran out of its \
                 budget ({rk4_steps} of {max_rk4_steps} RK4 steps) at eta = \
                 {eta_reached:.6} (of {eta_target:.6} asked), so which boundary ends it is \
                 not decided (the variational equations' continuation: {variational})"
            ),
        }
    }
}

impl std::error::Error for ContactOrbitError {}

impl From<SolveError> for ContactOrbitError {
    fn from(e: SolveError) -> Self {
        ContactOrbitError::Solve(e)
    }
}

/// A fold is named where det(M - I), extrapolated linearly from the orbit just below
/// (`NEIGHBOUR_STEP`), reaches 0 within this many of the continuation's smallest steps
/// past the last orbit (the failed steps were at least one smallest step long).
const FOLD_WITHIN_STEPS: f64 = 2.0;

/// The periodic orbit of the contact model at `g` by shooting continued in eta on the
/// adaptive period map ([`PeriodJacobian::Adaptive`], see the module's documentation). Its
/// n_min may be <= 0: the contact model's orbit then loses contact, and it is the hybrid
/// model's start. Where the continuation stalls short of any boundary, RK4 central
/// differences at [`FINE_STEPS`] (a different Newton path) go on from its last orbit
/// within [`FINE_CENTRAL_DIFFERENCES_RK4_STEPS`], as in [`FineStage::VariationalFirst`].
/// Errors: no loaded equilibrium ([`SolveError::NoStartingGuess`]); where the continuation
/// reaches the end of the family of orbits in contact, [`SolveError::ContactLost`] or
/// [`SolveError::ForceBalanceSingular`] (whichever boundary is ahead), or
/// [`ContactOrbitError::Fold`] where the family folds back; otherwise the
/// continuation's or the polish's error (a "not converged" kind).
pub fn contact_orbit_by_shooting(g: &Groups) -> Result<IntegratedOrbit, ContactOrbitError> {
    crate::orbit::cost::timed(crate::orbit::cost::Stage::ShootingFallback, || {
        contact_orbit_by_adaptive_shooting(g)
    })
}

/// [`contact_orbit_by_shooting`] without the cost profile.
fn contact_orbit_by_adaptive_shooting(g: &Groups) -> Result<IntegratedOrbit, ContactOrbitError> {
    loaded_equilibrium_groups(g.alpha, g.epsilon).ok_or(SolveError::NoStartingGuess {
        alpha: g.alpha,
        epsilon: g.epsilon,
    })?;
    let adaptive = Resolution::Adaptive;
    let mut unbounded = Rk4Budget::UNBOUNDED;
    let orbit = match continued_with_restarts(g, adaptive, None, &mut unbounded) {
        Ok(o) => o,
        Err(stalled) => {
            if let Some(named) = end_of_family(g, adaptive, &stalled) {
                return Err(named);
            }
            let Some(last) = stalled.last else {
                return Err(ContactOrbitError::Solve(stalled.error));
            };
            let first = (ContactOrbitError::Solve(stalled.error), Some(last));
            let decided = central_differences_decide(g, last, first)?;
            shoot_with(
                g,
                FINE_STEPS,
                decided.y0,
                MAX_SHOOTING_ITERATIONS,
                PeriodJacobian::Adaptive,
            )?
        }
    };
    integrated_orbit(g, orbit).ok_or(ContactOrbitError::Solve(SolveError::LeftDomain {
        iteration: orbit.iterations,
    }))
}

/// The [`IntegratedOrbit`] of an orbit found on the adaptive map, with the extremes its
/// last period gave; `None` without them.
fn integrated_orbit(g: &Groups, orbit: ShootingOrbit) -> Option<IntegratedOrbit> {
    let m = Model::new(g);
    let along = orbit.along?;
    Some(IntegratedOrbit {
        orbit,
        integration: Integration::Adaptive,
        margin: along.margin,
        n_max: along.n_max,
        largest_bristle_angle: m.alpha + m.epsilon * along.theta_max,
        iterations: orbit.iterations,
    })
}

/// How the orbits of a continuation are integrated: by RK4 at a number of steps a period
/// (with the variational Newton matrix), or by the adaptive map.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Resolution {
    /// RK4 at this many steps a period, the Newton matrix as given.
    Rk4(usize, PeriodJacobian),
    /// The adaptive map ([`PeriodJacobian::Adaptive`]).
    Adaptive,
}

impl Resolution {
    /// The steps a period passed to shooting (the adaptive map does not use them).
    fn steps(self) -> usize {
        match self {
            Resolution::Rk4(steps, _) => steps,
            Resolution::Adaptive => FINE_STEPS,
        }
    }

    /// The Newton matrix of the continuation.
    fn jacobian(self) -> PeriodJacobian {
        match self {
            Resolution::Rk4(_, jacobian) => jacobian,
            Resolution::Adaptive => PeriodJacobian::Adaptive,
        }
    }

    /// The Newton matrix of the neighbour solved at a stall: the variational one at RK4.
    fn neighbour_jacobian(self) -> PeriodJacobian {
        match self {
            Resolution::Rk4(..) => PeriodJacobian::Variational,
            Resolution::Adaptive => PeriodJacobian::Adaptive,
        }
    }
}

/// How the continuation at [`FINE_STEPS`] (where the coarse one stalls short of any
/// boundary) gets its Newton matrix.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FineStage {
    /// Central differences only ([`PeriodJacobian::CentralDifferences`]: seven periods a
    /// Newton iteration), without the cheaper variational stage: the reference the
    /// other is checked against.
    CentralDifferences,
    /// The variational equations first ([`PeriodJacobian::Variational`]: one period of
    /// the 12-dimensional system an iteration, and an iterate through the singular set
    /// rejected at once), 3 to 7 times cheaper on the sample's costliest points; their
    /// verdict is kept where it is decisive (`decisive_end`: a fold, the last orbit near
    /// exactly the boundary named, or the singular force balance named far from contact
    /// loss, [`FAR_FROM_CONTACT_LOSS`]), else the central differences decide as before
    /// (near both boundaries at once the two Newton paths stall at different orbits, as
    /// on the coverage sample's index 6930, and the label would depend on it), within
    /// [`FINE_CENTRAL_DIFFERENCES_RK4_STEPS`] ([`ContactOrbitError::FineBudgetSpent`]
    /// past it).
    VariationalFirst,
    /// The variational equations only, whatever their verdict (for the comparison with
    /// the central differences).
    Variational,
}

/// The orbit as [`contact_orbit_by_shooting`] finds it, by fixed-step RK4 instead of the
/// adaptive map: continued on a coarse step ([`coarse_steps_per_period`]), where that
/// stalls short of any boundary at [`FINE_STEPS`] with the Newton matrix by `fine`, then
/// polished at [`FINE_STEPS`] (the cross-check of the Newton matrices and of the adaptive
/// map; a fixed step loses stability where the orbit stiffens).
pub fn contact_orbit_by_rk4_shooting_with(
    g: &Groups,
    fine: FineStage,
) -> Result<IntegratedOrbit, ContactOrbitError> {
    let m = Model::new(g);
    let theta_e = loaded_equilibrium_groups(g.alpha, g.epsilon)
        .ok_or(SolveError::NoStartingGuess {
            alpha: g.alpha,
            epsilon: g.epsilon,
        })?
        .theta_e;
    let coarse_steps = coarse_steps_per_period(&m, theta_e);
    let coarse_resolution = Resolution::Rk4(coarse_steps, PeriodJacobian::Variational);
    let mut unbounded = Rk4Budget::UNBOUNDED;
    let coarse = match continued_with_restarts(g, coarse_resolution, None, &mut unbounded) {
        Ok(o) => o,
        Err(stalled) => {
            let verdict = end_of_family(g, coarse_resolution, &stalled);
            match (verdict, stalled.last) {
                (Some(named), _) => return Err(named),
                (None, Some(last)) if coarse_steps < FINE_STEPS => {
                    fine_continuation(g, last, fine)?
                }
                (None, _) => return Err(ContactOrbitError::Solve(stalled.error)),
            }
        }
    };
    let orbit = shoot_with(
        g,
        FINE_STEPS,
        coarse.y0,
        MAX_SHOOTING_ITERATIONS,
        PeriodJacobian::Variational,
    )?;
    let (margin, n_max) = force_balance_along(&m, orbit.y0, FINE_STEPS);
    Ok(IntegratedOrbit {
        orbit,
        integration: Integration::Rk4 {
            coarse_steps,
            coarse_mean_w: coarse.mean_w,
        },
        margin,
        n_max,
        largest_bristle_angle: largest_bristle_angle_along(&m, orbit.y0, FINE_STEPS),
        iterations: orbit.iterations,
    })
}

/// The continuation at [`FINE_STEPS`] from the coarse one's `last` orbit (and its eta),
/// its Newton matrix by `fine` ([`FineStage`]): the orbit at the target, or what ends the
/// family of orbits in contact ([`end_of_family`]), or the stall's error.
fn fine_continuation(
    g: &Groups,
    last: (ShootingOrbit, f64),
    fine: FineStage,
) -> Result<ShootingOrbit, ContactOrbitError> {
    let continued = |jacobian| {
        let resolution = Resolution::Rk4(FINE_STEPS, jacobian);
        let mut unbounded = Rk4Budget::UNBOUNDED;
        continued_with_restarts(g, resolution, Some(last), &mut unbounded).map_err(|stalled| {
            let verdict = end_of_family(g, resolution, &stalled);
            (verdict, stalled)
        })
    };
    let named = |(verdict, stalled): (Option<ContactOrbitError>, Box<ShootingStalled>)| {
        verdict.unwrap_or(ContactOrbitError::Solve(stalled.error))
    };
    let variational = Resolution::Rk4(FINE_STEPS, PeriodJacobian::Variational);
    let first = match fine {
        FineStage::CentralDifferences => {
            return continued(PeriodJacobian::CentralDifferences).map_err(named)
        }
        FineStage::Variational => return continued(PeriodJacobian::Variational).map_err(named),
        FineStage::VariationalFirst => match continued(PeriodJacobian::Variational) {
            Ok(o) => return Ok(o),
            Err((Some(verdict), stalled)) if decisive_end(g, &verdict, &stalled, variational) => {
                return Err(verdict)
            }
            Err(not_decisive) => (named(not_decisive.clone()), not_decisive.1.last),
        },
    };
    central_differences_decide(g, last, first)
}

/// The continuation at [`FINE_STEPS`] with RK4 central differences from `last`, within
/// [`FINE_CENTRAL_DIFFERENCES_RK4_STEPS`], where the first stage's verdict (with its last
/// orbit) `first` is not decisive: the orbit at the target, what ends the family, or
/// [`ContactOrbitError::FineBudgetSpent`] naming the first stage's verdict.
fn central_differences_decide(
    g: &Groups,
    last: (ShootingOrbit, f64),
    first: (ContactOrbitError, Option<(ShootingOrbit, f64)>),
) -> Result<ShootingOrbit, ContactOrbitError> {
    let resolution = Resolution::Rk4(FINE_STEPS, PeriodJacobian::CentralDifferences);
    let mut budget = Rk4Budget::new(FINE_CENTRAL_DIFFERENCES_RK4_STEPS);
    match continued_with_restarts(g, resolution, Some(last), &mut budget) {
        Ok(o) => Ok(o),
        Err(stalled) if stalled.budget_spent => {
            let (verdict, first_last) = first;
            let eta_reached = stalled.last.or(first_last).map_or(0.0, |(_, eta)| eta);
            Err(ContactOrbitError::FineBudgetSpent {
                rk4_steps: budget.spent,
                max_rk4_steps: budget.max,
                eta_reached,
                eta_target: g.eta,
                variational: Box::new(verdict),
            })
        }
        Err(stalled) => Err(end_of_family(g, resolution, &stalled)
            .unwrap_or(ContactOrbitError::Solve(stalled.error))),
    }
}

/// The RK4 steps the central differences at [`FINE_STEPS`] get where the variational
/// stage's verdict is not decisive ([`FineStage::VariationalFirst`]): 12 of their Newton
/// iterations (7 periods each). On the 10,000-point coverage sample (`tests/edges.rs`)
/// they run at one point (index 6930, near both boundaries at once), where they spent
/// about 1.9 s of CPU before naming contact loss; within this budget (about 0.2 s) they
/// do not get there, and the point is reported not converged with the reason.
pub const FINE_CENTRAL_DIFFERENCES_RK4_STEPS: usize = 12 * 7 * FINE_STEPS;

/// Whether `verdict` on a continuation that `stalled` at [`FINE_STEPS`] names the end of
/// the family without depending on the Newton path: a fold, or a last orbit near exactly
/// the boundary named (n_min below [`NEAR_CONTACT_LOSS`] with the margin at least
/// [`SINGULAR_MARGIN`] for contact loss, the reverse for the singular force balance), or
/// the singular force balance named with the last orbit far from contact loss (n_min at
/// least [`FAR_FROM_CONTACT_LOSS`]): only that boundary is ahead, so the label does not
/// depend on where a Newton path stalls (on the coverage sample's index 7853, n_min 0.52
/// and the margin 0.149 named by its extrapolation, both matrices stall at the same orbit).
fn decisive_end(
    g: &Groups,
    verdict: &ContactOrbitError,
    stalled: &ShootingStalled,
    resolution: Resolution,
) -> bool {
    let Some((last, eta)) = stalled.last else {
        return false;
    };
    let here = OnTheWay::of(g, &last, eta, resolution);
    let (near_lost, near_singular) = (
        here.n_min < NEAR_CONTACT_LOSS,
        here.margin < SINGULAR_MARGIN,
    );
    match verdict {
        ContactOrbitError::Fold { .. } => true,
        ContactOrbitError::Solve(SolveError::ContactLost { .. }) => near_lost && !near_singular,
        ContactOrbitError::Solve(
            SolveError::ForceBalanceSingular { .. } | SolveError::Jamming { .. },
        ) => (near_singular && !near_lost) || here.n_min >= FAR_FROM_CONTACT_LOSS,
        ContactOrbitError::Solve(_) | ContactOrbitError::FineBudgetSpent { .. } => false,
    }
}

/// A last orbit with n_min at least this (five times [`NEAR_CONTACT_LOSS`]) is far from
/// contact loss: where the singular force balance is named there, it is the only boundary
/// ahead (see [`FineStage::VariationalFirst`]).
pub const FAR_FROM_CONTACT_LOSS: f64 = 5.0 * NEAR_CONTACT_LOSS;

/// The orbit of `g` polished from `y0` by shooting on the adaptive map
/// ([`PeriodJacobian::Adaptive`]), with its extremes ([`IntegratedOrbit`]); a trajectory
/// that leaves the domain is [`SolveError::LeftDomain`].
pub fn polished(g: &Groups, y0: [f64; 3]) -> Result<IntegratedOrbit, SolveError> {
    let orbit = shoot_with(
        g,
        FINE_STEPS,
        y0,
        MAX_SHOOTING_ITERATIONS,
        PeriodJacobian::Adaptive,
    )?;
    integrated_orbit(g, orbit).ok_or(SolveError::LeftDomain {
        iteration: orbit.iterations,
    })
}

/// RK4 shooting continued in eta to `g.eta` at `steps` a period, from `start` (an orbit
/// and its eta) or from rest, restarted from the last orbit reached where it stalls (at
/// most [`MAX_RESTARTS`] times, heading nearer when a restart made no progress) and from
/// rest heading nearer where it reached none ([`MAX_RESTARTS_FROM_REST`]). The error is
/// the last stall, with the last orbit reached.
fn continued_with_restarts(
    g: &Groups,
    resolution: Resolution,
    mut start: Option<(ShootingOrbit, f64)>,
    budget: &mut Rk4Budget,
) -> Result<ShootingOrbit, Box<ShootingStalled>> {
    let (steps, jacobian) = (resolution.steps(), resolution.jacobian());
    let mut reached: Option<f64> = None;
    // The amplitude the continuation heads for: g's, or nearer after a restart that made
    // no progress towards it.
    let mut heading = g.eta;
    let (mut restarts, mut restarts_from_rest) = (0, 0);
    loop {
        let stalled = match shooting_continued_charged(
            &g.with_eta(heading),
            steps,
            start.take(),
            STEP_ITERATIONS,
            jacobian,
            budget,
        ) {
            Ok(o) if heading == g.eta => return Ok(o),
            Err(stalled) if stalled.budget_spent => return Err(stalled),
            Ok(o) => {
                start = Some((o, heading));
                heading = g.eta;
                continue;
            }
            Err(stalled) => stalled,
        };
        let Some((last, eta_reached)) = stalled.last else {
            // Not even the first step (1/64 of the way) converged from the linear guess:
            // the orbit changes fast at small eta, so head for a nearer amplitude from rest.
            if restarts_from_rest == MAX_RESTARTS_FROM_REST
                || !matches!(stalled.error, SolveError::ContinuationStalled { .. })
            {
                return Err(stalled);
            }
            restarts_from_rest += 1;
            heading /= NEARER_FROM_REST;
            continue;
        };
        let progressed = reached.is_none_or(|eta| eta_reached > eta);
        reached = Some(eta_reached);
        restarts += 1;
        if restarts > MAX_RESTARTS {
            return Err(stalled);
        }
        if !progressed {
            heading = eta_reached + (heading - eta_reached) / 16.0;
        }
        start = Some((last, eta_reached));
    }
}

/// What ends the family of orbits in contact where the continuation at `steps` a period
/// stalled: the boundary ahead ([`boundary_ahead`]: contact loss or the singular force
/// balance) or a fold ([`fold_ahead`]), named from the last orbit and its neighbour just
/// below; None where neither is near.
fn end_of_family(
    g: &Groups,
    resolution: Resolution,
    stalled: &ShootingStalled,
) -> Option<ContactOrbitError> {
    let (last, eta_reached) = stalled.last?;
    let here = OnTheWay::of(g, &last, eta_reached, resolution);
    // A neighbour just below, for the rates at which n_min, the margin and det(M - I) fall;
    // next to a fold Newton's matrix is nearly singular and its convergence linear (on a
    // sample bot at 7.48 Hz, multiplier 0.9973 at the last orbit, 9 iterations), hence the
    // full count of iterations.
    let eta_below = eta_reached * (1.0 - NEIGHBOUR_STEP);
    let below = shoot_with(
        &g.with_eta(eta_below),
        resolution.steps(),
        last.y0,
        MAX_SHOOTING_ITERATIONS,
        resolution.neighbour_jacobian(),
    )
    .ok();
    let below_way = below.map(|o| OnTheWay::of(g, &o, eta_below, resolution));
    if let Some(named) = boundary_ahead(here, below_way, g.eta, false) {
        return Some(named.into());
    }
    if let Some(fold) = below
        .as_ref()
        .and_then(|b| fold_ahead(g, resolution, (&last, eta_reached), (b, eta_below)))
    {
        return Some(fold);
    }
    boundary_ahead(here, below_way, g.eta, true).map(ContactOrbitError::from)
}

/// A fold of the family just past the last orbit (`last`, at its eta), from det(M - I) of
/// the monodromy matrices M of it and of its neighbour `below`: where det(M - I)
/// extrapolated linearly in eta reaches 0 within [`FOLD_WITHIN_STEPS`] of the
/// continuation's smallest steps and the multiplier nearest +1 is on its way there. By
/// RK4 that multiplier must be within [`FOLD_MULTIPLIER`] of +1 (a fixed step that no
/// longer resolves the orbit also makes det(M - I) fall); on the adaptive map, which
/// resolves it, it must be nearer +1 than at `below`: near a fold det(M - I) and the
/// multiplier's distance from +1 fall like the square root of the distance in eta, so
/// that within the continuation's smallest step the multiplier may still be far from +1
/// (on a sample bot at 11.3 Hz 0.887 with det(M - I) -0.0236 at the last orbit and -0.100
/// one thousandth below in eta, the fold about 3e-5 past it by the square-root law; at
/// 7.94 Hz a complex pair 0.787 ± 0.321i, the fold 4e-4 past it, where Newton on the map
/// stops converging).
fn fold_ahead(
    g: &Groups,
    resolution: Resolution,
    last: (&ShootingOrbit, f64),
    below: (&ShootingOrbit, f64),
) -> Option<ContactOrbitError> {
    let det_at = |(o, eta): (&ShootingOrbit, f64)| {
        let g = g.with_eta(eta);
        let mono = match resolution {
            Resolution::Rk4(steps, _) => monodromy(&g, o.y0, steps).ok()?.1,
            Resolution::Adaptive => adaptive_period(&Model::new(&g), o.y0, false)?.phi,
        };
        let mut a = mono;
        for (i, row) in a.iter_mut().enumerate() {
            row[i] -= 1.0;
        }
        Some((det3(&a), eigenvalues_3x3(&mono)))
    };
    let ((det_last, multipliers), (det_below, multipliers_below)) = (det_at(last)?, det_at(below)?);
    let (eta_last, eta_below) = (last.1, below.1);
    // det(M - I) heading for 0: same sign, smaller in size at the larger eta.
    if !(det_last * det_below > 0.0 && det_last.abs() < det_below.abs()) {
        return None;
    }
    let eta_fold = eta_last + det_last * (eta_last - eta_below) / (det_below - det_last);
    let within = FOLD_WITHIN_STEPS * MIN_SHOOTING_STEP * (g.eta - eta_last).abs();
    if !(eta_fold - eta_last <= within) {
        return None;
    }
    let to_one = |m: &Multiplier| (m.re - 1.0).hypot(m.im);
    let nearest = |ms: [Multiplier; 3]| {
        ms.into_iter()
            .min_by(|a, b| to_one(a).total_cmp(&to_one(b)))
    };
    let multiplier = nearest(multipliers)?;
    let on_its_way = match resolution {
        Resolution::Rk4(..) => to_one(&multiplier) <= FOLD_MULTIPLIER,
        Resolution::Adaptive => {
            nearest(multipliers_below).is_some_and(|b| to_one(&multiplier) < to_one(&b))
        }
    };
    if !on_its_way {
        return None;
    }
    Some(ContactOrbitError::Fold {
        eta_fold,
        eta_reached: eta_last,
        eta_target: g.eta,
        multiplier,
        n_min: last.0.n_min,
        state: last.0.y0,
    })
}

/// The largest margin at which a stall may be put down to the singular set ahead by the
/// margin's extrapolation ([`boundary_ahead`]).
const REACH_MARGIN: f64 = 0.25;

/// By RK4, a fold is named only where the last orbit has a Floquet multiplier within this
/// of +1 (det(M - I) can also fall fast where the coarse step no longer resolves the orbit); it
/// may still be one of a complex pair that meets on the real axis just before the fold
/// (as on a sample bot at eta 0.0594, 0.942 ± 0.068i).
const FOLD_MULTIPLIER: f64 = 0.1;

/// The determinant of a 3x3 matrix.
fn det3(a: &[[f64; 3]; 3]) -> f64 {
    a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
        - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
        + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
}

/// The coarse RK4 step is chosen so that h times the fastest rate of the model linearised
/// about the loaded equilibrium and about theta = 0 is at most this (and see
/// [`MIN_COARSE_STEPS`]).
pub const COARSE_STEP_RATE_PRODUCT: f64 = 0.05;
/// Fewest RK4 steps per shaker period of the coarse continuation: the rates above miss the
/// stiffness of orbits near the singular force balance, so the floor matters.
pub const MIN_COARSE_STEPS: usize = 2048;

/// RK4 steps per period of the coarse continuation for `m`: h times the fastest rate of the model
/// linearised about the loaded equilibrium `theta_e` and about lift-off theta = 0 (the
/// bristle's natural frequency 1 / (sqrt(gamma) S), the friction rate lambda and the
/// bristle's friction damping xi C² / (gamma S²)) at most [`COARSE_STEP_RATE_PRODUCT`], rounded
/// up to a multiple of 64 within [`MIN_COARSE_STEPS`]..=[`MAX_COARSE_STEPS`].
pub fn coarse_steps_per_period(m: &Model, theta_e: f64) -> usize {
    let rate = [theta_e, 0.0]
        .into_iter()
        .flat_map(|theta| {
            let angle = m.alpha + m.epsilon * theta;
            let s = angle.sin() / m.sigma;
            let c = angle.cos() / m.chi;
            [
                1.0 / (m.gamma.sqrt() * s),
                m.lambda,
                m.xi * c * c / (m.gamma * s * s),
            ]
        })
        .filter(|r| r.is_finite())
        .fold(1.0_f64, f64::max);
    let wanted = (TAU * rate / COARSE_STEP_RATE_PRODUCT).ceil();
    let wanted = if wanted.is_finite() {
        wanted.min(MAX_COARSE_STEPS as f64) as usize
    } else {
        MAX_COARSE_STEPS
    };
    (wanted.div_ceil(64) * 64).clamp(MIN_COARSE_STEPS, MAX_COARSE_STEPS)
}
