//! The periodic orbit in contact by time integration, where Fourier collocation cannot
//! resolve it (docs/MODEL.md, "Fallback by integration").
//!
//! At large eta some orbits keep contact but their spectrum decays too slowly for the most
//! harmonics a solve allows (`SolveError::HarmonicsExhausted`): the collocation grid runs
//! out while the orbit itself is smooth enough for a time stepper. RK4 shooting does not
//! care about the spectrum: it is continued in eta from the loaded equilibrium on a coarse
//! step (the hybrid flow's, [`crate::orbit::hybrid::flow::steps_per_period`]), then
//! polished at [`FINE_STEPS`] steps a period. The orbit is checked by its own residual,
//! the periodicity defect |y(2 pi) - y(0)|, and its n_min and force-balance margin come
//! from the integration. Where the continuation cannot reach the target and the last orbit
//! it solved is close to the singular set of the force balance, the answer is
//! [`SolveError::ForceBalanceSingular`], as for the collocation's continuation.

use crate::error::SolveError;
use crate::model::groups::Groups;
use crate::model::loaded::loaded_equilibrium_groups;
use crate::model::rhs::Model;
use crate::numerics::rk4;
use crate::orbit::hybrid::flow::steps_per_period;
use crate::orbit::shooting::{shoot_from, shoot_within, shooting_continued_within, ShootingOrbit};
use std::f64::consts::TAU;

/// RK4 steps a period of the polished orbit: as the CLI's `--check` (step 3e-4 in tau).
pub const FINE_STEPS: usize = 20_000;

/// A continuation that stops with its last orbit's force-balance margin (S - xi u C) / S
/// below this, n_min still positive, has run into the singular set of the force balance
/// (the collocation's continuation uses the same bound).
pub const SINGULAR_MARGIN: f64 = 0.1;

/// A periodic orbit in contact found by RK4 shooting.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IntegratedOrbit {
    /// The orbit at [`FINE_STEPS`] steps a period: its state at tau = 0, `<w>`, n_min and
    /// periodicity defect (`residual`).
    pub orbit: ShootingOrbit,
    /// RK4 steps a period of the coarse continuation that led to it.
    pub coarse_steps: usize,
    /// `<w>` of the coarse orbit at the target (an estimate of the integration error is
    /// the difference from the fine one, divided by (fine / coarse)⁴ - 1).
    pub coarse_mean_w: f64,
    /// The least (S - xi u C) / S over the period (1 without slip, 0 at the singular set).
    pub margin: f64,
    /// The largest normal force n over the period.
    pub n_max: f64,
    /// Newton iterations of the polish at [`FINE_STEPS`].
    pub iterations: usize,
}

/// The force balance over one period of the orbit from `y0` (`steps` RK4 steps): the least
/// margin (S - xi u C) / S and the largest n.
fn force_balance_along(m: &Model, y0: [f64; 3], steps: usize) -> (f64, f64) {
    let (mut margin, mut n_max) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut observe = |y: &[f64; 3]| {
        let l = m.local(y[0], y[1], y[2]);
        margin = margin.min(l.den / l.s);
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
    (margin, n_max)
}

/// Restarts of the shooting continuation from the last orbit it reached: each restart's
/// smallest step is 1/64 of the way still left, so that the steps shrink geometrically
/// where the branch sharpens (Newton on the period map has no line search).
pub const MAX_RESTARTS: usize = 4;

/// One orbit on the continuation's way: its eta, n_min and force-balance margin.
#[derive(Debug, Clone, Copy)]
struct OnTheWay {
    eta: f64,
    n_min: f64,
    margin: f64,
    n_max: f64,
}

impl OnTheWay {
    fn of(g: &Groups, orbit: &ShootingOrbit, eta: f64, steps: usize) -> Self {
        let (margin, n_max) = force_balance_along(&Model::new(&g.with_eta(eta)), orbit.y0, steps);
        OnTheWay {
            eta,
            n_min: orbit.n_min,
            margin,
            n_max,
        }
    }
}

/// Why a continuation that stopped at `last` (after `before`) cannot go on, when the
/// branch visibly ends there: extrapolating n_min and the margin linearly in eta from the
/// two orbits, the one that reaches 0 first names the boundary, contact loss
/// ([`SolveError::ContactLost`]) or the singular force balance
/// ([`SolveError::ForceBalanceSingular`]); only when the last orbit is near it (n_min
/// below [`NEAR_CONTACT_LOSS`] or the margin below [`SINGULAR_MARGIN`]).
fn boundary_ahead(last: OnTheWay, before: Option<OnTheWay>, eta_target: f64) -> Option<SolveError> {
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
    let singular = || SolveError::ForceBalanceSingular {
        eta_reached: last.eta,
        eta_target,
        margin: last.margin,
        n_max: last.n_max,
        n_min: last.n_min,
    };
    let lost = SolveError::ContactLost {
        n_min: None,
        eta_reached: last.eta,
    };
    let near_singular = last.margin < SINGULAR_MARGIN;
    let near_lost = last.n_min < NEAR_CONTACT_LOSS;
    match (near_lost, near_singular) {
        (true, true) if to_contact_loss <= to_singular => Some(lost),
        (true, true) | (false, true) => Some(singular()),
        (true, false) => Some(lost),
        (false, false) => None,
    }
}

/// Most RK4 steps a period of the coarse continuation (the hybrid flow's resolution,
/// capped): it only has to stay on the branch; the orbit reported is polished at
/// [`FINE_STEPS`].
pub const MAX_COARSE_STEPS: usize = 4096;

/// Newton iterations per continuation step: from the previous orbit a step that
/// converges takes 3 to 5, so a step that needs more is better halved.
pub const STEP_ITERATIONS: usize = 8;

/// The neighbour whose orbit gives the rates of n_min and the margin at a stall, as a
/// fraction of the eta reached below it.
const NEIGHBOUR_STEP: f64 = 1e-3;

/// A continuation that stops with its last orbit's n_min below this has reached the end
/// of the family of orbits in contact (n_min falls to 0 within the next small steps).
pub const NEAR_CONTACT_LOSS: f64 = 0.02;

/// The periodic orbit of the contact model at `g` by RK4 shooting continued in eta (see
/// the module's documentation). Its n_min may be <= 0: the contact model's orbit then
/// loses contact, and it is the hybrid model's start. Errors: no loaded equilibrium
/// ([`SolveError::NoStartingGuess`]); where the continuation stops at the end of the
/// family of orbits in contact, [`SolveError::ContactLost`] or
/// [`SolveError::ForceBalanceSingular`] (whichever boundary is ahead);
/// otherwise the continuation's or the polish's error (a "not converged" kind).
pub fn contact_orbit_by_shooting(g: &Groups) -> Result<IntegratedOrbit, SolveError> {
    let m = Model::new(g);
    let theta_e = loaded_equilibrium_groups(g.alpha, g.epsilon)
        .ok_or(SolveError::NoStartingGuess {
            alpha: g.alpha,
            epsilon: g.epsilon,
        })?
        .theta_e;
    let coarse_steps = steps_per_period(&m, theta_e).min(MAX_COARSE_STEPS);
    let mut start = None;
    let mut reached: Option<f64> = None;
    // The amplitude the continuation heads for: g's, or nearer after a restart that made
    // no progress towards it.
    let mut heading = g.eta;
    let mut restarts = 0;
    let coarse = loop {
        let stalled = match shooting_continued_within(
            &g.with_eta(heading),
            coarse_steps,
            start.take(),
            STEP_ITERATIONS,
        ) {
            Ok(o) if heading == g.eta => break o,
            Ok(o) => {
                start = Some((o, heading));
                heading = g.eta;
                continue;
            }
            Err(stalled) => stalled,
        };
        let Some((last, eta_reached)) = stalled.last else {
            return Err(stalled.error);
        };
        let progressed = reached.is_none_or(|eta| eta_reached > eta);
        reached = Some(eta_reached);
        restarts += 1;
        if restarts > MAX_RESTARTS {
            let here = OnTheWay::of(g, &last, eta_reached, coarse_steps);
            // A neighbour just below, for the rates at which n_min and the margin fall.
            let eta_below = eta_reached * (1.0 - NEIGHBOUR_STEP);
            let below = shoot_within(
                &g.with_eta(eta_below),
                coarse_steps,
                last.y0,
                STEP_ITERATIONS,
            )
            .ok()
            .map(|o| OnTheWay::of(g, &o, eta_below, coarse_steps));
            return Err(boundary_ahead(here, below, g.eta).unwrap_or(stalled.error));
        }
        if !progressed {
            heading = eta_reached + (heading - eta_reached) / 16.0;
        }
        start = Some((last, eta_reached));
    };
    let orbit = shoot_from(g, FINE_STEPS, coarse.y0)?;
    let (margin, n_max) = force_balance_along(&m, orbit.y0, FINE_STEPS);
    Ok(IntegratedOrbit {
        orbit,
        coarse_steps,
        coarse_mean_w: coarse.mean_w,
        margin,
        n_max,
        iterations: orbit.iterations,
    })
}
