//! Hopping: the full model with flight phases (docs/MODEL.md, "Hopping: the hybrid model").
//!
//! Contact is lost where n reaches 0, that is where theta = phi / eps returns to 0: the
//! bristles are back at their unloaded angle alpha and carry no load. With massless
//! bristles (the paper's own assumption) the body then flies ballistically: vertically
//! under gravity, seen from the moving shaker; horizontally at constant w. It lands when
//! the attachment's height above the shaker is back to L cos(alpha), and the contact
//! equations continue from theta = 0 with the vertical velocity carried over (the normal
//! force is continuous, so no restitution law is needed).
//!
//! - [`flow`]: the hybrid flow (adaptive DOP853 in contact, closed form in flight, event location,
//!   the Jacobian with the saltation terms at lift-off and touchdown);
//! - [`hybrid_attractor`]: a long integration, then Newton's method on the stroboscopic
//!   (one shaker period) map for period-1 orbits, on its m-th iterate (m up to
//!   [`MAX_PERIOD_MULTIPLE`]) where no period-1 orbit is stable, and otherwise the regime
//!   `irregular` with a long-time mean and its standard error by batch means.
//!
//! Everything here is plain Rust without browser types: the page can draw a hopping orbit
//! from [`HybridOrbit::trajectory`] and [`attachment_height`].

pub mod flow;
#[cfg(test)]
mod tests;

pub use flow::{HybridFlow, Matrix3, Phase, Run, Sample, State};

use crate::model::groups::Groups;
use crate::model::loaded::loaded_equilibrium_groups;
use crate::model::rhs::Model;
use crate::numerics::lu::solve_in_place;
use crate::orbit::cost::{timed, Stage};
use serde::Serialize;
use std::f64::consts::TAU;
use std::fmt;

/// Periods integrated from the start before Newton's method is tried.
pub const TRANSIENT_PERIODS: usize = 100;
/// Longest period, in shaker periods, looked for before the motion is called irregular.
pub const MAX_PERIOD_MULTIPLE: usize = 8;
/// Batches of the long-time mean of an irregular motion.
pub const BATCHES: usize = 16;
/// Shaker periods per batch.
pub const PERIODS_PER_BATCH: usize = 32;
/// Newton iterations on the stroboscopic map before giving up at one period multiple.
const MAX_NEWTON_ITERATIONS: usize = 15;
/// Newton iterations on the stroboscopic map after which a residual still above
/// [`STALLED_FRACTION`] of the first one ends the attempt (it wanders outside the basin).
const STALLED_AFTER: usize = 4;
/// See [`STALLED_AFTER`].
const STALLED_FRACTION: f64 = 0.1;
/// Converged when |P^m(y) - y|_inf is below this times (1 + |y|_inf).
const NEWTON_TOLERANCE: f64 = 1e-10;
/// A period multiple m is tried only when the long integration comes back within this
/// fraction of the state's size after m periods (m = 1 is always tried).
const RETURN_FRACTION: f64 = 0.1;

/// Which motion the hybrid model settles into. Serialised as `contact`, `hopping` or
/// `irregular`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Regime {
    /// A periodic orbit that never leaves the shaker.
    Contact,
    /// A periodic orbit (period `period_multiple` shaker periods) with flight phases.
    Hopping,
    /// No stable periodic orbit of up to [`MAX_PERIOD_MULTIPLE`] periods: a long-time mean.
    Irregular,
}

impl Regime {
    /// The serialised token, e.g. "hopping".
    pub fn as_str(self) -> &'static str {
        match self {
            Regime::Contact => "contact",
            Regime::Hopping => "hopping",
            Regime::Irregular => "irregular",
        }
    }
}

impl fmt::Display for Regime {
    /// The serialised token (as in the CSV's regime column).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Why the hybrid model gave no motion.
#[derive(Debug, Clone, PartialEq)]
pub enum HybridError {
    /// The groups have no loaded equilibrium (the bristles collapse).
    NoEquilibrium {
        /// Bristle inclination alpha (rad).
        alpha: f64,
        /// eps = M g L sin(alpha) / k.
        epsilon: f64,
    },
    /// In contact the denominator S(theta) - xi u C(theta) of n reached zero: the normal
    /// force grows without bound, beyond the model's reach.
    ForceBalanceSingular {
        /// tau = Omega t where it happened.
        tau: f64,
    },
    /// At a touchdown the denominator S(theta) - xi u C(theta) of n is already <= 0: the
    /// landing slips so fast that the tips' force balance is singular at once (n would
    /// have to jump to an unbounded value, a Painlevé-type paradox), beyond the model's
    /// reach.
    SingularTouchdown {
        /// tau = Omega t of the touchdown.
        tau: f64,
        /// p = dtheta/dtau carried over from the flight (the landing's vertical velocity
        /// in the units of theta).
        landing_velocity: f64,
    },
    /// With the friction limit mu_s, the denominator S - xi g(u) C of n reached zero in
    /// contact or at a touchdown: that needs mu_s >= tan(alpha + phi) (den = (sin(alpha +
    /// phi) - mu_s tanh(mu dP/dt / mu_s) cos(alpha + phi)) / sigma), the bristles wedge
    /// against the shaker (jamming, Painlevé's paradox of stiff dry friction on an
    /// inclined leg). The paper's law keeps [`HybridError::ForceBalanceSingular`] and
    /// [`HybridError::SingularTouchdown`].
    Jamming {
        /// tau = Omega t where it happened.
        tau: f64,
        /// Whether it happened at a touchdown (else in contact).
        at_touchdown: bool,
        /// The friction limit mu_s.
        friction_limit: f64,
        /// tan(alpha + phi) at the point, at most mu_s.
        tan_angle: f64,
        /// The bristle angle alpha + phi there (deg).
        angle_deg: f64,
    },
    /// On the motion found the bristle angle alpha + phi reaches 90 deg in contact: the
    /// body would reach the shaker, outside the model's geometry (it needs the attachment
    /// point above the tips). Not a motion.
    BristleReachesShaker {
        /// The largest bristle angle alpha + phi on the motion (deg).
        angle_deg: f64,
    },
    /// The state stopped being finite.
    LeftDomain {
        /// tau where it happened.
        tau: f64,
    },
    /// The contact phase needed more than [`flow::MAX_EVALUATIONS_PER_PERIOD`] derivative
    /// evaluations a period: the step size control cannot follow the motion (a stiffness
    /// the model does not resolve).
    TooStiff {
        /// tau where it stopped.
        tau: f64,
        /// The evaluations a period allowed.
        evaluations_per_period: usize,
    },
    /// More than [`flow::MAX_LIFT_OFFS_PER_PERIOD`] lift-offs per period.
    Chattering {
        /// tau of the last lift-off.
        tau: f64,
        /// Lift-offs counted.
        lift_offs: usize,
        /// Periods of the run.
        periods: usize,
    },
    /// A flight longer than [`flow::MAX_FLIGHT_PERIODS`] periods.
    EndlessFlight {
        /// tau of the lift-off.
        tau: f64,
    },
}

impl fmt::Display for HybridError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            HybridError::NoEquilibrium { alpha, epsilon } => write!(
                f,
                "no loaded equilibrium (alpha = {alpha} rad, eps = {epsilon}): the bristles \
                 collapse"
            ),
            HybridError::ForceBalanceSingular { tau } => write!(
                f,
                "the force balance at the tips became singular after {:.2} periods: the normal \
                 force grows without bound at these settings, beyond the model's reach",
                tau / TAU
            ),
            HybridError::SingularTouchdown {
                tau,
                landing_velocity,
            } => write!(
                f,
                "the force balance at the tips is singular at a touchdown after {:.2} periods \
                 (landing velocity p = {landing_velocity:.4}, den = S - xi u C <= 0): the \
                 normal force grows without bound at these settings, beyond the model's reach",
                tau / TAU
            ),
            HybridError::Jamming {
                tau,
                at_touchdown,
                friction_limit,
                tan_angle,
                angle_deg,
            } => write!(
                f,
                "the bristles wedge against the shaker (jamming){} after {:.2} periods: \
                 friction limit mu_s = {friction_limit} is above tan(alpha + phi) = \
                 {tan_angle:.4} at the bristle angle alpha + phi = {angle_deg:.2} deg, so \
                 the tips' friction can hold any normal force",
                if *at_touchdown { " at a touchdown" } else { "" },
                tau / TAU
            ),
            HybridError::BristleReachesShaker { angle_deg } => write!(
                f,
                "the bristle angle alpha + phi reaches {angle_deg:.1} deg (at least 90) on \
                 the motion found: the body would reach the shaker, outside the model's \
                 geometry"
            ),
            HybridError::LeftDomain { tau } => write!(
                f,
                "the hybrid integration left the model's domain after {:.2} periods",
                tau / TAU
            ),
            HybridError::TooStiff {
                tau,
                evaluations_per_period,
            } => write!(
                f,
                "the hybrid integration needed more than {evaluations_per_period} derivative \
                 evaluations a period after {:.2} periods: the motion is too stiff for it to \
                 follow",
                tau / TAU
            ),
            HybridError::Chattering {
                tau,
                lift_offs,
                periods,
            } => write!(
                f,
                "{lift_offs} lift-offs in {periods} periods (the last after {:.2} periods): the \
                 bot chatters on the shaker faster than the integration resolves",
                tau / TAU
            ),
            HybridError::EndlessFlight { tau } => write!(
                f,
                "a flight from {:.2} periods lasts over {} periods",
                tau / TAU,
                flow::MAX_FLIGHT_PERIODS
            ),
        }
    }
}

impl std::error::Error for HybridError {}

/// The motion the hybrid model settles into at one point.
#[derive(Debug, Clone, Copy)]
pub struct HybridOrbit {
    /// Contact, hopping or irregular.
    pub regime: Regime,
    /// The orbit's period in shaker periods (None when irregular).
    pub period_multiple: Option<usize>,
    /// Mean of w over the orbit's period, or the long-time mean when irregular.
    pub mean_w: f64,
    /// Standard error of the long-time mean by batch means (irregular only).
    pub mean_w_std_error: Option<f64>,
    /// Fraction of the time in flight.
    pub flight_fraction: f64,
    /// Lift-offs per shaker period.
    pub lift_offs_per_period: f64,
    /// The state (q, v, w) at tau = 0 on the orbit (the last state reached when irregular).
    pub y0: State,
    /// Largest modulus of the eigenvalues of the orbit's m-period map (< 1: stable).
    pub floquet_max: Option<f64>,
    /// |P^m(y0) - y0|_inf at the returned orbit.
    pub residual: Option<f64>,
    /// Newton iterations spent (all period multiples tried).
    pub newton_iterations: usize,
    /// Shaker periods integrated in all (the cost).
    pub periods_integrated: usize,
    /// The flow (groups and error tolerance) it belongs to.
    pub flow: HybridFlow,
}

impl HybridOrbit {
    /// The orbit over its period (one period when irregular) from `y0`, sampled at every
    /// contact step (at most [`flow::OBSERVED_MAX_STEP`] apart) and as finely in flight,
    /// with every lift-off and touchdown.
    pub fn trajectory(&self) -> Result<Vec<Sample>, HybridError> {
        let mut samples = Vec::new();
        let mut push = |s: Sample| samples.push(s);
        self.flow.run(
            0.0,
            self.y0,
            self.period_multiple.unwrap_or(1),
            false,
            Some(&mut push),
        )?;
        Ok(samples)
    }
}

/// The height of the bristles' attachment above the shaker over L, for drawing the bot:
/// cos(alpha + eps theta) in contact, cos(alpha) - eps sin(alpha) q in flight (q < 0).
pub fn attachment_height(m: &Model, y: &State) -> f64 {
    match flow::phase_of(y) {
        Phase::Contact => (m.alpha + m.epsilon * y[0]).cos(),
        Phase::Flight => m.chi - m.epsilon * m.sigma * y[0],
    }
}

/// The flow of `g` at its default tolerance ([`flow::DEFAULT_TOLERANCE`]) and the loaded
/// equilibrium's theta_e.
pub fn default_flow(g: &Groups) -> Result<(HybridFlow, f64), HybridError> {
    let m = Model::new(g);
    let eq = loaded_equilibrium_groups(g.alpha, g.epsilon).ok_or(HybridError::NoEquilibrium {
        alpha: g.alpha,
        epsilon: g.epsilon,
    })?;
    Ok((HybridFlow::new(m, flow::DEFAULT_TOLERANCE), eq.theta_e))
}

/// The motion the hybrid model settles into from `start` (the state at tau = 0; the
/// loaded equilibrium at rest when None), at the default resolution.
pub fn hybrid_attractor(g: &Groups, start: Option<State>) -> Result<HybridOrbit, HybridError> {
    let (flow, theta_e) = default_flow(g)?;
    attractor_of(&flow, start.unwrap_or([theta_e, 0.0, 0.0]))
}

/// Halvings of eta [`hybrid_attractor_continued`] goes down to (eta / 16 at most).
pub const CONTINUATION_DEPTH: usize = 4;
/// Steps of the continuation from eta / 2 back up to eta.
pub const CONTINUATION_STEPS: usize = 4;

/// As [`hybrid_attractor`], and where that fails (a violent start can meet the singular
/// force balance or chatter on the way into a motion that has neither), continued in
/// eta: the motion at eta / 2 (found the same way, at most [`CONTINUATION_DEPTH`]
/// halvings down), then [`CONTINUATION_STEPS`] steps back up to eta, each started from
/// the previous motion's state. The error is that of the direct attempt at `g`'s eta.
pub fn hybrid_attractor_continued(
    g: &Groups,
    start: Option<State>,
) -> Result<HybridOrbit, HybridError> {
    continued(g, start, CONTINUATION_DEPTH)
}

/// Most derivative evaluations of the contact phases (all attempts;
/// [`flow::thread_evaluations`]) that [`hybrid_attractor_continued`] spends on the
/// continuation below the direct attempt: about 0.5 s natively. Where the continuation
/// would cost more, the direct attempt's error stands.
pub const MAX_CONTINUATION_EVALUATIONS: usize = 1_000_000;

/// [`hybrid_attractor_continued`] with `depth` halvings left.
fn continued(g: &Groups, start: Option<State>, depth: usize) -> Result<HybridOrbit, HybridError> {
    continued_spending(g, start, depth, MAX_CONTINUATION_EVALUATIONS).0
}

/// As [`hybrid_attractor_continued`], the continuation below the direct attempt bounded
/// by `max_continuation_evaluations` derivative evaluations instead of
/// [`MAX_CONTINUATION_EVALUATIONS`]; also returns the evaluations the continuation spent
/// (0 where the direct attempt succeeded). With `max_continuation_evaluations` 0 there is
/// no continuation: the direct attempt's result stands.
pub fn hybrid_attractor_continued_within(
    g: &Groups,
    start: Option<State>,
    max_continuation_evaluations: usize,
) -> (Result<HybridOrbit, HybridError>, usize) {
    continued_spending(g, start, CONTINUATION_DEPTH, max_continuation_evaluations)
}

/// [`hybrid_attractor_continued_within`] with `depth` halvings left.
fn continued_spending(
    g: &Groups,
    start: Option<State>,
    depth: usize,
    max_continuation_evaluations: usize,
) -> (Result<HybridOrbit, HybridError>, usize) {
    let direct = hybrid_attractor(g, start);
    let Err(error) = direct else {
        return (direct, 0);
    };
    if max_continuation_evaluations == 0 {
        return (Err(error), 0);
    }
    let mut budget = max_continuation_evaluations;
    let found = continued_within(g, depth, &mut budget).ok_or(error);
    // A search that overdrew the budget empties it: the spending is then the whole budget.
    (found, max_continuation_evaluations.saturating_sub(budget))
}

/// The result of `search` and the derivative evaluations it cost.
fn costing<T>(search: impl FnOnce() -> Result<T, HybridError>) -> (Result<T, HybridError>, usize) {
    let before = flow::thread_evaluations();
    let result = search();
    (result, flow::thread_evaluations().saturating_sub(before))
}

/// The motion at `g` by continuation from eta / 2 ([`hybrid_attractor_continued`]'s
/// steps), `depth` halvings left, within `budget` derivative evaluations (decreased by
/// what is spent); None when it fails or the budget runs out. The steps below eta only
/// carry the state up ([`waypoint`]); the last one, at eta, is the motion.
fn continued_within(g: &Groups, depth: usize, budget: &mut usize) -> Option<HybridOrbit> {
    if depth == 0 {
        return None;
    }
    let half = g.with_eta(0.5 * g.eta);
    let (flow, theta_e) = default_flow(&half).ok()?;
    let (direct, cost) = costing(|| waypoint(&flow, [theta_e, 0.0, 0.0]));
    spend(budget, cost)?;
    let mut state = match direct {
        Ok(y) => y,
        Err(_) => continued_within(&half, depth - 1, budget)?.y0,
    };
    for i in 1..CONTINUATION_STEPS {
        let eta = g.eta * (0.5 + 0.5 * i as f64 / CONTINUATION_STEPS as f64);
        let (flow, _) = default_flow(&g.with_eta(eta)).ok()?;
        let (next, cost) = costing(|| waypoint(&flow, state));
        spend(budget, cost)?;
        state = next.ok()?;
    }
    let (flow, _) = default_flow(g).ok()?;
    let (motion, cost) = costing(|| attractor_of(&flow, state));
    spend(budget, cost)?;
    motion.ok()
}

/// Takes `cost` evaluations from `budget`; None (and the budget emptied) where it does not
/// cover them.
fn spend(budget: &mut usize, cost: usize) -> Option<()> {
    let left = budget.checked_sub(cost);
    *budget = left.unwrap_or(0);
    left.map(|_| ())
}

/// A converged Newton solve of P^m(y) = y.
struct Fixed {
    y: State,
    run: Run,
    residual: f64,
}

/// The cost of an attractor search so far, carried from the periodic orbits tried into
/// the long-time mean.
#[derive(Debug, Clone, Copy)]
struct Effort {
    /// Newton iterations spent (all period multiples tried).
    newton_iterations: usize,
    /// Shaker periods integrated.
    periods: usize,
}

/// As [`hybrid_attractor`], with the flow given. A start near a periodic motion (a
/// neighbouring point's motion, the contact model's orbit, a continuation's last step)
/// settles within a few periods: after [`SHORT_TRANSIENT_PERIODS`] periods from `start`,
/// where the state nearly returns after m = 1 or 2 periods, Newton's method is tried for
/// that m, and a stable orbit of least period m found there is the motion. Otherwise the
/// transient goes on to [`TRANSIENT_PERIODS`] periods in all, then Newton's method for
/// m = 1, ..., [`MAX_PERIOD_MULTIPLE`] (m = 1 and 2 always, a larger m only where the
/// integration nearly returns after m periods); the first stable orbit whose least period
/// is m wins; otherwise the long-time mean over [`BATCHES`] x [`PERIODS_PER_BATCH`]
/// periods.
pub fn attractor_of(flow: &HybridFlow, start: State) -> Result<HybridOrbit, HybridError> {
    match settle(flow, start)? {
        Settled::Periodic(orbit) => Ok(*orbit),
        // Irregular: batch means of the long-time mean, after the strobe periods.
        Settled::Unsettled { last, effort } => timed(Stage::HybridLongTimeMean, || {
            long_time_mean(flow, last, effort)
        }),
    }
}

/// The state a continuation in eta carries to its next step from `start` at `flow`: the
/// stable periodic orbit's state at tau = 0 where [`attractor_of`] finds one, else the
/// state after its transient and strobe periods (no long-time mean: the step's motion is
/// not reported).
fn waypoint(flow: &HybridFlow, start: State) -> Result<State, HybridError> {
    Ok(match settle(flow, start)? {
        Settled::Periodic(orbit) => orbit.y0,
        Settled::Unsettled { last, .. } => last,
    })
}

/// What [`settle`] found.
enum Settled {
    /// A stable periodic orbit.
    Periodic(Box<HybridOrbit>),
    /// None: the state after the transient and the strobe periods, and the effort spent.
    Unsettled { last: State, effort: Effort },
}

/// [`attractor_of`] up to its long-time mean: the short transient and Newton's method,
/// then the whole transient and Newton's method again.
fn settle(flow: &HybridFlow, start: State) -> Result<Settled, HybridError> {
    let transients = flow.for_transients();
    // (periods of transient, strobe periods after it, the multiples tried): the short
    // transient, then the rest of the whole one.
    let stages = [
        (SHORT_TRANSIENT_PERIODS, 2, Returns::Required),
        (
            TRANSIENT_PERIODS - SHORT_TRANSIENT_PERIODS - 2,
            MAX_PERIOD_MULTIPLE,
            Returns::FirstTwoAlways,
        ),
    ];
    let mut effort = Effort {
        newton_iterations: 0,
        periods: 0,
    };
    let mut last = start;
    for (periods, multiples, returns) in stages {
        let strobe = timed(Stage::HybridTransient, || {
            strobe_states(&transients, last, periods, multiples)
        })?;
        effort.periods += periods + multiples;
        let periodic = timed(Stage::HybridNewton, || {
            stable_periodic_orbit(flow, &strobe, returns, &mut effort)
        })?;
        if let Some(orbit) = periodic {
            return Ok(Settled::Periodic(Box::new(orbit)));
        }
        last = strobe[multiples];
    }
    Ok(Settled::Unsettled { last, effort })
}

/// Periods of the short transient of [`attractor_of`] before Newton's method is first
/// tried.
pub const SHORT_TRANSIENT_PERIODS: usize = 6;

/// The state after `periods` periods from `start`, then the states `multiples` periods
/// after it one period apart: `[settled, P(settled), ..., P^multiples(settled)]`.
fn strobe_states(
    flow: &HybridFlow,
    start: State,
    periods: usize,
    multiples: usize,
) -> Result<Vec<State>, HybridError> {
    let settled = flow.run(0.0, start, periods, false, None)?.end;
    let mut strobe = vec![settled];
    for _ in 0..multiples {
        let last = strobe[strobe.len() - 1];
        strobe.push(flow.run(0.0, last, 1, false, None)?.end);
    }
    Ok(strobe)
}

/// Which period multiples [`stable_periodic_orbit`] tries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Returns {
    /// Only those after which the state nearly returns ([`RETURN_FRACTION`]).
    Required,
    /// m = 1 and 2 always (a period-doubled orbit converging slowly may not have returned
    /// yet), larger m where the state nearly returns.
    FirstTwoAlways,
}

/// The first stable periodic orbit of least period m = 1, 2, ... (up to the strobe's
/// length) found by Newton's method from the settled state `strobe[0]`, trying the
/// multiples that `returns` says (`strobe[m]` is the state m periods later); None when
/// there is none. Adds the Newton iterations and periods spent to `effort`.
fn stable_periodic_orbit(
    flow: &HybridFlow,
    strobe: &[State],
    returns: Returns,
    effort: &mut Effort,
) -> Result<Option<HybridOrbit>, HybridError> {
    let settled = strobe[0];
    let size = 1.0 + inf_norm(&settled);
    for (mult, returned) in strobe.iter().enumerate().skip(1) {
        let always = returns == Returns::FirstTwoAlways && mult <= 2;
        if !always && distance(returned, &settled) > RETURN_FRACTION * size {
            continue;
        }
        let (found, iterations, cost) = newton(flow, settled, mult);
        effort.newton_iterations += iterations;
        effort.periods += cost;
        let Some(fixed) = found else { continue };
        let Some(jac) = fixed.run.jacobian else {
            continue;
        };
        let rho = spectral_radius(&jac);
        if !(rho < 1.0) || least_period(flow, &fixed, mult)? != mult {
            continue;
        }
        within_geometry(flow, fixed.run.theta_max)?;
        return Ok(Some(periodic_motion(flow, &fixed, mult, rho, effort)));
    }
    Ok(None)
}

/// The motion reported must keep alpha + phi = alpha + eps theta below 90 deg (the
/// attachment point above the tips): [`HybridError::BristleReachesShaker`] otherwise.
fn within_geometry(flow: &HybridFlow, theta_max: f64) -> Result<(), HybridError> {
    let m = &flow.model;
    let angle = m.alpha + m.epsilon * theta_max;
    if angle < std::f64::consts::FRAC_PI_2 {
        Ok(())
    } else {
        Err(HybridError::BristleReachesShaker {
            angle_deg: angle.to_degrees(),
        })
    }
}

/// The motion on the stable orbit `fixed` of period `mult` (Floquet multiplier modulus
/// `rho`): contact if it never lifts off, hopping otherwise.
fn periodic_motion(
    flow: &HybridFlow,
    fixed: &Fixed,
    mult: usize,
    rho: f64,
    effort: &Effort,
) -> HybridOrbit {
    let span = TAU * mult as f64;
    let flight_fraction = fixed.run.flight_time / span;
    HybridOrbit {
        regime: if fixed.run.lift_offs == 0 && fixed.run.flight_time == 0.0 {
            Regime::Contact
        } else {
            Regime::Hopping
        },
        period_multiple: Some(mult),
        mean_w: fixed.run.drift / span,
        mean_w_std_error: None,
        flight_fraction,
        lift_offs_per_period: fixed.run.lift_offs as f64 / mult as f64,
        y0: fixed.y,
        floquet_max: Some(rho),
        residual: Some(fixed.residual),
        newton_iterations: effort.newton_iterations,
        periods_integrated: effort.periods,
        flow: *flow,
    }
}

/// The irregular motion from `y`: the long-time mean of w over [`BATCHES`] batches of
/// [`PERIODS_PER_BATCH`] periods with its standard error by batch means, the flight
/// fraction and lift-offs over all of them (contact if it never lifts off).
fn long_time_mean(
    flow: &HybridFlow,
    mut y: State,
    mut effort: Effort,
) -> Result<HybridOrbit, HybridError> {
    let mut means = Vec::with_capacity(BATCHES);
    let (mut flight_time, mut lift_offs) = (0.0, 0usize);
    let transients = flow.for_transients();
    for _ in 0..BATCHES {
        let run = transients.run(0.0, y, PERIODS_PER_BATCH, false, None)?;
        within_geometry(flow, run.theta_max)?;
        means.push(run.drift / (TAU * PERIODS_PER_BATCH as f64));
        flight_time += run.flight_time;
        lift_offs += run.lift_offs;
        y = run.end;
    }
    effort.periods += BATCHES * PERIODS_PER_BATCH;
    let total = (BATCHES * PERIODS_PER_BATCH) as f64;
    let (mean, std_error) = batch_mean(&means);
    Ok(HybridOrbit {
        regime: if lift_offs == 0 {
            Regime::Contact
        } else {
            Regime::Irregular
        },
        period_multiple: None,
        mean_w: mean,
        mean_w_std_error: Some(std_error),
        flight_fraction: flight_time / (TAU * total),
        lift_offs_per_period: lift_offs as f64 / total,
        y0: y,
        floquet_max: None,
        residual: None,
        newton_iterations: effort.newton_iterations,
        periods_integrated: effort.periods,
        flow: *flow,
    })
}

/// The mean of the batch means and its standard error sqrt(s² / B), s² their sample
/// variance (batches long against the correlation time are nearly independent).
pub fn batch_mean(means: &[f64]) -> (f64, f64) {
    let b = means.len() as f64;
    let mean = means.iter().sum::<f64>() / b;
    if means.len() < 2 {
        return (mean, f64::NAN);
    }
    let var = means.iter().map(|m| (m - mean).powi(2)).sum::<f64>() / (b - 1.0);
    (mean, (var / b).sqrt())
}

/// The least d dividing `mult` with P^d(y) = y (to a loose 1e-6 relative).
fn least_period(flow: &HybridFlow, fixed: &Fixed, mult: usize) -> Result<usize, HybridError> {
    let size = 1.0 + inf_norm(&fixed.y);
    for d in (1..mult).filter(|d| mult % d == 0) {
        let end = flow.run(0.0, fixed.y, d, false, None)?.end;
        if distance(&end, &fixed.y) < 1e-6 * size {
            return Ok(d);
        }
    }
    Ok(mult)
}

/// Newton's method with a halving line search on G(y) = P^m(y) - y from `y`, with the
/// Jacobian of P^m from the variational equations and the saltation terms. Returns the
/// converged fixed point (None if not converged or the flow failed), the iterations and
/// the periods integrated.
fn newton(flow: &HybridFlow, mut y: State, mult: usize) -> (Option<Fixed>, usize, usize) {
    let mut cost = 0;
    let residual_of = |run: &Run, y: &State| distance(&run.end, y);
    let Ok(mut run) = flow.run(0.0, y, mult, true, None) else {
        return (None, 0, mult);
    };
    cost += mult;
    let first_residual = residual_of(&run, &y);
    for iteration in 1..=MAX_NEWTON_ITERATIONS {
        let res = residual_of(&run, &y);
        // A start in Newton's basin has lost most of its residual by now (the rate is
        // quadratic near the orbit); one that has not is wandering: not this orbit.
        if iteration > STALLED_AFTER && res > STALLED_FRACTION * first_residual {
            return (None, iteration, cost);
        }
        if res <= NEWTON_TOLERANCE * (1.0 + inf_norm(&y)) {
            return (
                Some(Fixed {
                    y,
                    run,
                    residual: res,
                }),
                iteration - 1,
                cost,
            );
        }
        let Some(jac) = run.jacobian else {
            return (None, iteration, cost);
        };
        let mut a = [0.0; 9];
        for i in 0..3 {
            for j in 0..3 {
                a[3 * i + j] = jac[i][j] - if i == j { 1.0 } else { 0.0 };
            }
        }
        let mut dy = [y[0] - run.end[0], y[1] - run.end[1], y[2] - run.end[2]];
        if solve_in_place(&mut a, &mut dy, 3).is_err() {
            return (None, iteration, cost);
        }
        let mut step = 1.0;
        let mut accepted = None;
        while step >= 1.0 / 64.0 {
            let trial = [
                y[0] + step * dy[0],
                y[1] + step * dy[1],
                y[2] + step * dy[2],
            ];
            cost += mult;
            if let Ok(r) = flow.run(0.0, trial, mult, true, None) {
                if residual_of(&r, &trial) < res {
                    accepted = Some((trial, r));
                    break;
                }
            }
            step *= 0.5;
        }
        let Some((trial, r)) = accepted else {
            return (None, iteration, cost);
        };
        y = trial;
        run = r;
    }
    let res = residual_of(&run, &y);
    let converged = res <= NEWTON_TOLERANCE * (1.0 + inf_norm(&y));
    (
        converged.then_some(Fixed {
            y,
            run,
            residual: res,
        }),
        MAX_NEWTON_ITERATIONS,
        cost,
    )
}

/// max_i |a_i - b_i|.
fn distance(a: &State, b: &State) -> f64 {
    (0..3).fold(0.0_f64, |m, i| m.max((a[i] - b[i]).abs()))
}

/// max_i |a_i|.
fn inf_norm(a: &State) -> f64 {
    a.iter().fold(0.0_f64, |m, v| m.max(v.abs()))
}

/// The largest modulus of the eigenvalues of a 3x3 matrix: a real root r of the
/// characteristic polynomial lambda³ + a lambda² + b lambda + c by bisection, and the
/// two others from the quadratic left after dividing out (lambda - r).
pub fn spectral_radius(m: &Matrix3) -> f64 {
    let tr = m[0][0] + m[1][1] + m[2][2];
    let minors = m[0][0] * m[1][1] - m[0][1] * m[1][0] + m[0][0] * m[2][2] - m[0][2] * m[2][0]
        + m[1][1] * m[2][2]
        - m[1][2] * m[2][1];
    let det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    let (a, b, c) = (-tr, minors, -det);
    let poly = |x: f64| ((x + a) * x + b) * x + c;
    let bound = 1.0 + a.abs().max(b.abs()).max(c.abs());
    let (mut lo, mut hi) = (-bound, bound);
    if !bound.is_finite() {
        return f64::NAN;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if poly(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let r = 0.5 * (lo + hi);
    // lambda² + (a + r) lambda + (b + r (a + r)) = 0.
    let (p, q) = (a + r, b + r * (a + r));
    let disc = p * p - 4.0 * q;
    let other = if disc < 0.0 {
        q.abs().sqrt()
    } else {
        let sq = disc.sqrt();
        (0.5 * (-p + sq)).abs().max((0.5 * (-p - sq)).abs())
    };
    r.abs().max(other)
}
