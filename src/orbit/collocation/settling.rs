//! The last fallback of a solve: let the bot settle. RK4 from rest at the loaded equilibrium
//! into the stable periodic orbit, one period of it sampled as Newton's starting guess.
//!
//! Where continuation in eta cannot reach the orbit (a fold of the branch in eta: a weakly
//! damped resonance bent over, whose branch from eta = 0 turns back before the target) the
//! orbit the bot actually settles into is still there, and integrating the model forward
//! finds it without following any branch. Only stable orbits are found this way, which are
//! the ones a bot shows.

use super::refinement::{solve_refined, Refined};
use super::workspace::{Unknowns, Workspaces};
use crate::model::groups::Groups;
use crate::model::rhs::Model;
use crate::numerics::rk4;
use crate::orbit::effort::Effort;
use crate::orbit::transient::steps_per_period;
use std::f64::consts::TAU;

/// Harmonics of the sampled guess: enough for the orbits continuation fails on (sharp
/// resonant ones), and the refinement ladder climbs from there.
const SETTLED_HARMONICS: usize = 32;

/// The numbers of periods (cumulative) after which the state is tried as a guess: most
/// bots settle to Newton's basin within tens of periods, weakly damped ones need hundreds.
/// The effort's `settling_periods` bounds the last.
const TRIES: [usize; 4] = [25, 100, 400, 1600];

/// The orbit `g` settles into from rest, by Newton from one period of the integrated state
/// after [`TRIES`] periods in turn (up to the effort's `settling_periods`); `None` when the
/// run leaves the model's domain or no try converges. `iterations` accumulates Newton's.
pub(super) fn settle(
    workspaces: &mut Workspaces,
    g: &Groups,
    theta_e: f64,
    iterations: &mut usize,
    effort: Effort,
) -> Option<Refined> {
    let m = Model::new(g);
    let n = 2 * SETTLED_HARMONICS + 1;
    // RK4 steps per period: at least the transient's, a multiple of the n samples.
    let per_sample = steps_per_period(&m, theta_e).div_ceil(n);
    let h = TAU / (n * per_sample) as f64;
    let rhs = |tau: f64, y: &[f64; 3]| m.rhs(tau, *y);
    let mut y = [theta_e, 0.0, 0.0];
    let mut periods = 0;
    for &until in TRIES.iter().filter(|&&p| p <= effort.settling_periods) {
        // Whole periods, so that tau = 0 (mod 2 pi) again at the start of the sampled one.
        y = rk4::integrate(
            rhs,
            0.0,
            y,
            h,
            (until - periods) * n * per_sample,
            |_, _| {},
        );
        periods = until;
        if !y.iter().all(|v| v.is_finite()) {
            return None;
        }
        let mut x = Unknowns {
            dtheta: Vec::with_capacity(n),
            w: Vec::with_capacity(n),
        };
        let mut sample = y;
        for j in 0..n {
            x.dtheta.push(sample[0] - theta_e);
            x.w.push(sample[2]);
            let tau = TAU * j as f64 / n as f64;
            sample = rk4::integrate(rhs, tau, sample, h, per_sample, |_, _| {});
        }
        if !sample.iter().all(|v| v.is_finite()) {
            return None;
        }
        if let Ok(refined) = solve_refined(workspaces, g, theta_e, x, iterations, effort) {
            return Some(refined);
        }
        if *iterations > effort.max_iterations {
            return None;
        }
    }
    None
}
