//! The one-period map of the full model with its Jacobian by adaptive DOP853: the step follows the orbit's sharp features.
//!
//! The fixed-step RK4 map ([`crate::orbit::variational`]) spends the same step everywhere
//! on the period, so an orbit whose normal force spikes at one instant (near the singular
//! set of the force balance, or near contact loss) costs its 20 000 steps a period on every
//! Newton iteration, and where the orbit stiffens (the friction's damping grows as the
//! force balance nears its singular set) a fixed step can lose stability altogether: on the
//! coverage sample's index 7853 at eta 0.4515 RK4 at 20 000 steps a period blows up
//! (n -> -9) along an orbit whose n stays above 0.53, which RK4 at 80 000 steps confirms.
//! Here the state (theta, p, w) and x = integral of w are integrated by Hairer's DOP853
//! (`numerics::dop853`) with their error controlled at [`MAP_TOLERANCE`] and the
//! variational matrix Phi' = J(y) Phi riding along (not controlled: it follows the same
//! steps). Phi is then the derivative of the exact flow to the integrator's accuracy, not of
//! the discrete map (whose step sequence depends on y), which is all a Newton matrix needs
//! (docs/MODEL.md, "Fallback by integration").

use crate::model::rhs::Model;
use crate::numerics::dop853;
use crate::orbit::variational::contact_rhs_with_x;
use std::f64::consts::TAU;

/// Relative and absolute error tolerance of the state per step: a hundred times below the
/// Newton method's step tolerance on the map's fixed point
/// ([`crate::orbit::shooting::ADAPTIVE_NEWTON_TOLERANCE`]), so the map's own error does not
/// limit its convergence.
pub const MAP_TOLERANCE: f64 = 1e-12;

/// The longest step: 64 a period, so the forcing sin(tau) is sampled finely even where
/// the orbit is smooth (the error estimate alone would allow longer steps there and then
/// reject the first step into a sharp feature several times).
pub const MAP_MAX_STEP: f64 = TAU / 64.0;

/// The first step's length (the controller grows or shrinks it from there).
const FIRST_STEP: f64 = TAU / 1024.0;

/// The shortest step allowed: a trajectory that needs shorter steps is running into the
/// singular set of the force balance (n unbounded), where the map is not defined.
pub const MAP_MIN_STEP: f64 = 1e-10;

/// Most evaluations of the variational right-hand side a period: past this the
/// trajectory is treated as having left the model's domain (ten times the most a
/// sharply peaked orbit of the coverage sample needs).
pub const MAP_MAX_EVALUATIONS: usize = 200_000;

/// Probes of the cubic Hermite interpolant in each of the two steps beside the step end
/// where a quantity along the orbit is extreme (n_min, n_max, the least margin, theta's
/// largest), for the extreme between step ends.
const HERMITE_PROBES: usize = 16;

/// The state, x = integral of w, and Phi (row-major): 3 + 1 + 9 components (the layout of
/// [`contact_rhs_with_x`]).
type Augmented = [f64; 13];

/// What one period of [`adaptive_period`] gives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptivePeriod {
    /// y(2 pi).
    pub end: [f64; 3],
    /// Phi(2 pi) = dy(2 pi) / dy(0), row-major.
    pub phi: [[f64; 3]; 3],
    /// The period mean `<w>` = x(2 pi) / (2 pi).
    pub mean_w: f64,
    /// Evaluations of the right-hand side spent.
    pub evaluations: usize,
    /// The orbit's extremes, when asked for ([`adaptive_period`]'s `along`).
    pub along: Option<AlongOrbit>,
}

/// Extremes of the force balance and the bristle angle over one period, from the step
/// ends and the cubic Hermite interpolant of the steps beside each extreme.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AlongOrbit {
    /// The least normal force n.
    pub n_min: f64,
    /// The largest normal force n.
    pub n_max: f64,
    /// The least margin (S - xi g(u) C) / S of the force balance.
    pub margin: f64,
    /// The state (theta, p, w) where the margin is least.
    pub least_margin_state: [f64; 3],
    /// The largest theta.
    pub theta_max: f64,
}

/// One period of `m` from `y0` at tau = 0 by adaptive DOP853 with the variational matrix
/// alongside (see the module's documentation), with the orbit's extremes when `along`.
/// `None` where the trajectory leaves the model's domain: a state or derivative not
/// finite, the force balance singular (S - xi g(u) C <= 0) at any stage of an accepted
/// step (not of a rejected one, whose stages may overshoot where the trajectory does not
/// go), a step shorter than [`MAP_MIN_STEP`] or more than [`MAP_MAX_EVALUATIONS`]
/// evaluations.
pub fn adaptive_period(m: &Model, y0: [f64; 3], along: bool) -> Option<AdaptivePeriod> {
    let mut z = [0.0; 13];
    z[..3].copy_from_slice(&y0);
    for i in 0..3 {
        z[4 + 4 * i] = 1.0;
    }
    // Whether a stage of the step being tried lay outside the domain (den <= 0).
    let left_domain = std::cell::Cell::new(false);
    let mut f = |tau: f64, z: &Augmented| {
        let (out, l) = contact_rhs_with_x(m, tau, z, true);
        if !(l.den > 0.0) {
            left_domain.set(true);
        }
        out
    };
    let (mut tau, mut h, mut rejected) = (0.0, FIRST_STEP, false);
    let mut k1 = f(tau, &z);
    let mut evaluations = 1;
    // Step ends (tau, y, y'), when the extremes are asked for.
    let mut ends: Vec<StepEnd> = Vec::new();
    let mut keep = |tau: f64, z: &Augmented, k: &Augmented| {
        if along {
            ends.push(StepEnd {
                tau,
                y: [z[0], z[1], z[2]],
                dy: [k[0], k[1], k[2]],
            });
        }
    };
    if left_domain.get() {
        return None;
    }
    keep(tau, &z, &k1);
    while tau < TAU {
        if evaluations > MAP_MAX_EVALUATIONS || !k1.iter().all(|v| v.is_finite()) {
            return None;
        }
        let to_end = h.min(MAP_MAX_STEP) >= TAU - tau;
        let step = if to_end {
            TAU - tau
        } else {
            h.min(MAP_MAX_STEP)
        };
        left_domain.set(false);
        let tolerances = (MAP_TOLERANCE, MAP_TOLERANCE);
        let trial = dop853::step(&mut f, tau, &z, &k1, step, 4, tolerances);
        evaluations += dop853::STAGES - 1;
        if !(trial.error <= 1.0) {
            if step <= MAP_MIN_STEP {
                return None;
            }
            h = dop853::next_step_length(step, trial.error, true);
            rejected = true;
            continue;
        }
        if left_domain.get() {
            return None;
        }
        h = dop853::next_step_length(step, trial.error, rejected);
        rejected = false;
        z = trial.end;
        tau = if to_end { TAU } else { tau + step };
        k1 = f(tau, &z);
        evaluations += 1;
        if left_domain.get() {
            return None;
        }
        keep(tau, &z, &k1);
    }
    let mut phi = [[0.0; 3]; 3];
    for (i, row) in phi.iter_mut().enumerate() {
        row.copy_from_slice(&z[4 + 3 * i..7 + 3 * i]);
    }
    Some(AdaptivePeriod {
        end: [z[0], z[1], z[2]],
        phi,
        mean_w: z[3] / TAU,
        evaluations,
        along: along.then(|| extremes(m, &ends)),
    })
}

/// A step end of the integration: tau, the state and its derivative.
#[derive(Debug, Clone, Copy)]
struct StepEnd {
    tau: f64,
    y: [f64; 3],
    dy: [f64; 3],
}

/// The cubic Hermite interpolant of the state between step ends `a` and `b` at the
/// fraction `t` of the step.
fn hermite(a: &StepEnd, b: &StepEnd, t: f64) -> [f64; 3] {
    let h = b.tau - a.tau;
    let (h00, h10) = (
        (1.0 + 2.0 * t) * (1.0 - t) * (1.0 - t),
        t * (1.0 - t) * (1.0 - t),
    );
    let (h01, h11) = (t * t * (3.0 - 2.0 * t), t * t * (t - 1.0));
    std::array::from_fn(|i| h00 * a.y[i] + h10 * h * a.dy[i] + h01 * b.y[i] + h11 * h * b.dy[i])
}

/// The least `value` over the step ends and the Hermite probes of the two steps beside
/// the least step end, with the state where it is least.
fn least_along(ends: &[StepEnd], value: impl Fn(&[f64; 3]) -> f64) -> (f64, [f64; 3]) {
    let Some((i, first)) = ends
        .iter()
        .enumerate()
        .min_by(|a, b| value(&a.1.y).total_cmp(&value(&b.1.y)))
    else {
        return (f64::NAN, [f64::NAN; 3]);
    };
    let mut best = (value(&first.y), first.y);
    for (a, b) in [(i.wrapping_sub(1), i), (i, i + 1)] {
        let (Some(a), Some(b)) = (ends.get(a), ends.get(b)) else {
            continue;
        };
        for probe in 1..HERMITE_PROBES {
            let y = hermite(a, b, probe as f64 / HERMITE_PROBES as f64);
            let v = value(&y);
            if v < best.0 {
                best = (v, y);
            }
        }
    }
    best
}

/// The orbit's extremes from its step ends.
fn extremes(m: &Model, ends: &[StepEnd]) -> AlongOrbit {
    let n = |y: &[f64; 3]| m.local(y[0], y[1], y[2]).n;
    let margin = |y: &[f64; 3]| {
        let l = m.local(y[0], y[1], y[2]);
        l.den / l.s
    };
    let (n_min, _) = least_along(ends, n);
    let (minus_n_max, _) = least_along(ends, |y| -n(y));
    let (least_margin, least_margin_state) = least_along(ends, margin);
    let (minus_theta_max, _) = least_along(ends, |y| -y[0]);
    AlongOrbit {
        n_min,
        n_max: -minus_n_max,
        margin: least_margin,
        least_margin_state,
        theta_max: -minus_theta_max,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::groups::Groups;
    use crate::model::params::BotParams;
    use crate::orbit::shooting::{one_period, periodic_orbit_shooting};
    use crate::orbit::variational::period_map_with_jacobian;

    /// On the paper's prototype at eta 0.1 (a smooth orbit) the adaptive map agrees with
    /// the RK4 map at 20 000 steps a period, whose own error is below 1e-13 there
    /// (RK4's h⁴ with h = 3.1e-4), at the periodic orbit RK4 shooting finds: the end state
    /// and `<w>` within `SAME_END` (a hundred times the per-step tolerance, for the error
    /// accumulated over the steps), Phi within `SAME_PHI` (Phi is not error-controlled; its
    /// error follows the state's steps), and n_min within `SAME_N_MIN` (RK4's is refined
    /// by a parabola through its samples, 3e-4 apart, this one by the Hermite
    /// interpolant's probes).
    #[test]
    fn agrees_with_the_fine_rk4_map_on_a_smooth_orbit() {
        const SAME_END: f64 = 1e-10;
        const SAME_PHI: f64 = 1e-8;
        const SAME_N_MIN: f64 = 1e-7;
        let g = Groups::new(&BotParams::default(), 14.0, 0.1);
        let m = Model::new(&g);
        let y0 = periodic_orbit_shooting(&g, 20_000).expect("converges").y0;
        let adaptive = adaptive_period(&m, y0, true).expect("in the domain");
        let (end, phi) = period_map_with_jacobian(&m, y0, 20_000, |_, _| {});
        let (_, mean_w, n_min) = one_period(&m, y0, 20_000);
        for i in 0..3 {
            assert!((adaptive.end[i] - end[i]).abs() <= SAME_END, "{i}");
            for (j, (a, b)) in adaptive.phi[i].iter().zip(phi[i]).enumerate() {
                assert!((a - b).abs() <= SAME_PHI, "{i}{j}");
            }
        }
        assert!((adaptive.mean_w - mean_w).abs() <= SAME_END);
        let along = adaptive.along.expect("asked for");
        assert!(
            (along.n_min - n_min).abs() <= SAME_N_MIN,
            "{} {n_min}",
            along.n_min
        );
        assert!(adaptive.evaluations < 20_000, "{}", adaptive.evaluations);
    }

    /// A start past the singular set of the force balance (a slip velocity u = w twice
    /// the one at which den = S - xi u C vanishes) has no map, nor has a state that is
    /// not a number.
    #[test]
    fn a_trajectory_past_the_singular_set_has_no_map() {
        let g = Groups::new(&BotParams::default(), 14.0, 0.1);
        let m = Model::new(&g);
        let theta = 0.4;
        let at_rest = m.local(theta, 0.0, 0.0);
        let w_singular = at_rest.s / (m.xi * at_rest.c);
        assert!(m.local(theta, 0.0, 2.0 * w_singular).den < 0.0);
        assert_eq!(
            adaptive_period(&m, [theta, 0.0, 2.0 * w_singular], false),
            None
        );
        assert_eq!(adaptive_period(&m, [f64::NAN, 0.0, 0.0], false), None);
    }
}
