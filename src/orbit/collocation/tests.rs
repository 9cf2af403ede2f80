//! Unit tests of the collocation solver's parts: Newton's step, the harmonic ladder and the spectral tail.

use super::newton::{newton, newton_with, NewtonFailure};
use super::refinement::{
    needs_more_harmonics, next_harmonics, spectral_tail, FORECAST_FROM_HARMONICS, FORECAST_MARGIN,
};
use super::workspace::Steps;
use super::workspace::{Unknowns, Workspaces};
use super::{check_groups, periodic_orbit, INITIAL_HARMONICS, MAX_HARMONICS};
use crate::model::groups::Groups;
use crate::model::params::BotParams;
use crate::model::rhs::Model;
use crate::numerics::fourier::grid;
use crate::orbit::effort::Effort;

/// Residuals above this are far from rounding (the residual of an exact solution evaluates
/// to ~1e-16 to 1e-14 here): only steps that land above it show the convergence order,
/// below it the next residual is rounding noise rather than the square of the last.
const ABOVE_ROUNDING: f64 = 1e-12;
/// Bound on r_(k+1) / r_k², the quadratic-convergence constant (about |J⁻¹| |F''| / 2).
/// Measured 0.14 to 0.65 on these problems; a Newton that converged only linearly (a
/// wrong Jacobian) with rate rho would give rho / r_k, 1e3 to 1e7 at the residuals seen,
/// so 5 separates the two with a wide margin either way.
const QUADRATIC_CONSTANT: f64 = 5.0;

/// Newton from `x` on its own grid: the residual history (start and every accepted
/// iterate) and the end point.
fn newton_history(g: &Groups, x: Unknowns) -> (Vec<f64>, Unknowns) {
    let theta_e = check_groups(g).unwrap();
    let mut workspaces = Workspaces::new();
    let mut history = Vec::new();
    let c = newton(workspaces.get(x.len()), &Model::new(g), theta_e, x, |r| {
        history.push(r)
    })
    .unwrap_or_else(|f| panic!("Newton failed: {f:?}"));
    assert_eq!(history.len(), c.iterations + 1, "one residual per iterate");
    (history, c.x)
}

/// Checks r_(k+1) <= C r_k² for every step that lands above rounding; returns how many
/// steps were checked.
fn assert_quadratic(history: &[f64]) -> usize {
    let mut checked = 0;
    for pair in history.windows(2) {
        let (r, next) = (pair[0], pair[1]);
        assert!(next < r, "residual must fall: {history:?}");
        if next > ABOVE_ROUNDING {
            assert!(
                next <= QUADRATIC_CONSTANT * r * r,
                "not quadratic: {next:e} after {r:e} (ratio {}) in {history:?}",
                next / (r * r)
            );
            checked += 1;
        }
    }
    checked
}

/// Max-norm of the difference of two sets of unknowns on the same grid.
fn distance(a: &Unknowns, b: &Unknowns) -> f64 {
    a.dtheta
        .iter()
        .zip(&b.dtheta)
        .chain(a.w.iter().zip(&b.w))
        .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()))
}

/// With eta = 0 the periodic orbit is known exactly: the loaded equilibrium, dtheta = 0 and
/// w = 0. From a perturbation of a few percent, Newton converges to it quadratically.
#[test]
fn newton_converges_quadratically_to_the_resting_bot() {
    // The exact solution's residual is rounding (~1e-16); the Jacobian at N = 17 amplifies
    // it by at most ~100, so the end point is zero to 1e-13.
    const KNOWN_SOLUTION: f64 = 1e-13;
    let g = Groups::new(&BotParams::default(), 14.0, 0.0);
    let tau = grid(2 * INITIAL_HARMONICS + 1);
    let perturbed = Unknowns {
        dtheta: tau
            .iter()
            .map(|t| 0.05 * t.cos() + 0.02 * (2.0 * t).sin())
            .collect(),
        w: tau.iter().map(|t| 0.01 * t.sin() - 0.005).collect(),
    };
    let (history, end) = newton_history(&g, perturbed);
    assert!(
        assert_quadratic(&history) >= 2,
        "too few steps above rounding to show the order: {history:?}"
    );
    assert!(end.max_abs() < KNOWN_SOLUTION, "{}", end.max_abs());
}

/// Newton from the orbit at `g` perturbed by 1e-2 in theta's harmonic `harmonic` and in
/// w's first comes back to the same orbit, quadratically.
fn assert_newton_returns_quadratically(g: &Groups, harmonic: f64) {
    // Both end points are converged to rounding (Newton's last full step is below 1e-10,
    // so the error after it is ~1e-20); their samples agree to ~1e-15, 1e-12 leaves margin.
    const SAME_ORBIT: f64 = 1e-12;
    let o = periodic_orbit(g, None).unwrap();
    let exact = Unknowns {
        dtheta: o.theta.iter().map(|t| t - o.theta_e).collect(),
        w: o.w.clone(),
    };
    let perturbed = Unknowns {
        dtheta: exact
            .dtheta
            .iter()
            .zip(&o.tau)
            .map(|(d, t)| d + 1e-2 * (harmonic * t).cos())
            .collect(),
        w: exact
            .w
            .iter()
            .zip(&o.tau)
            .map(|(w, t)| w + 1e-2 * t.sin())
            .collect(),
    };
    let (history, end) = newton_history(g, perturbed);
    assert!(assert_quadratic(&history) >= 2, "{history:?}");
    assert!(
        distance(&end, &exact) < SAME_ORBIT,
        "{:e}",
        distance(&end, &exact)
    );
}

/// From the orbit at eta = 0.1 perturbed by 1e-2 in two harmonics, Newton comes back to
/// the same orbit, quadratically.
#[test]
fn newton_returns_to_the_orbit_from_a_perturbed_one() {
    assert_newton_returns_quadratically(&Groups::new(&BotParams::default(), 14.0, 0.1), 3.0);
}

/// With the friction limit mu_s = 0.4 at the prototype's 10 Hz and eta = 0.35, where the
/// slip saturates the friction (beta u up to 0.39, about mu_s), Newton from a perturbed
/// orbit still converges quadratically: the collocation Jacobian is exact for the
/// saturated law too (a Jacobian missing g'(u) would converge only linearly).
#[test]
fn newton_converges_quadratically_with_the_friction_limit() {
    let bot = BotParams {
        friction_limit: Some(0.4),
        ..BotParams::default()
    };
    assert_newton_returns_quadratically(&Groups::new(&bot, 10.0, 0.35), 2.0);
}

/// A starting point where the equations cannot be evaluated is a typed failure at
/// iteration 0, not a panic or a number.
#[test]
fn newton_reports_a_start_outside_the_domain() {
    let g = Groups::new(&BotParams::default(), 14.0, 0.1);
    let n = 2 * INITIAL_HARMONICS + 1;
    let x = Unknowns {
        dtheta: vec![f64::NAN; n],
        w: vec![0.0; n],
    };
    let theta_e = check_groups(&g).unwrap();
    let mut workspaces = Workspaces::new();
    let result = newton(workspaces.get(n), &Model::new(&g), theta_e, x, |_| {});
    assert_eq!(
        result.err(),
        Some(NewtonFailure::LeftDomain { iteration: 0 })
    );
}

/// The harmonic ladder from 8: strictly increasing, multiples of 4, each rung about 1.5
/// times the last (at least 1.5 k, at most 1.5 k + 4.5 from the rounding up to even then
/// to a multiple of 4), never above the maximum, and it reaches the maximum exactly.
#[test]
fn harmonic_ladder_grows_by_half_in_multiples_of_four_up_to_the_maximum() {
    for (max, rungs) in [
        (
            MAX_HARMONICS,
            vec![8, 12, 20, 32, 48, 72, 108, 164, 248, 256],
        ),
        (64, vec![8, 12, 20, 32, 48, 64]),
    ] {
        let mut ladder = vec![INITIAL_HARMONICS];
        while let Some(&k) = ladder.last().filter(|&&k| k < max) {
            let next = next_harmonics(k, max);
            assert!(next > k && next <= max, "{k} -> {next} (max {max})");
            if next < max {
                assert_eq!(next % 4, 0, "{k} -> {next}");
                let (lo, hi) = (1.5 * k as f64, 1.5 * k as f64 + 4.5);
                assert!((lo..=hi).contains(&(next as f64)), "{k} -> {next}");
            }
            ladder.push(next);
        }
        assert_eq!(ladder, rungs, "max {max}");
    }
}

/// Clamped to the maximum from any k below it, also for maxima off the ladder, and
/// monotone in k.
#[test]
fn harmonic_ladder_never_overshoots_the_maximum() {
    for max in [10, 50, 64, 100, MAX_HARMONICS] {
        let mut previous = 0;
        for k in 1..max {
            let next = next_harmonics(k, max);
            assert!(next > k && next <= max, "{k} -> {next} (max {max})");
            assert!(next >= previous, "not monotone at {k} (max {max})");
            previous = next;
        }
    }
}

/// Samples on the grid of K = 12 (N = 25) of a series with chosen coefficients: the top
/// third is k >= 2 K / 3 + 1 = 9, so the tail ratio is the largest of those amplitudes over
/// the largest oscillation amplitude (the mean does not count), the worse of the fields.
#[test]
fn spectral_tail_of_a_known_series_is_its_top_third_over_its_oscillation() {
    // The DFT of O(1) samples gives each coefficient to ~1e-16 absolute, so a ratio near
    // 1e-6 is exact to ~1e-15.
    const ROUNDING: f64 = 1e-13;
    let tau = grid(25);
    let samples = |f: &dyn Fn(f64) -> f64| tau.iter().map(|&t| f(t)).collect::<Vec<f64>>();
    let x = Unknowns {
        // tail 3e-7 (k = 10) and 1e-7 (k = 12) over 0.3 (k = 1): 1e-6
        dtheta: samples(&|t| {
            0.3 * t.cos() + 0.01 * (5.0 * t).sin() + 3e-7 * (10.0 * t).sin()
                - 1e-7 * (12.0 * t).cos()
        }),
        // 0.5 is the mean, not an oscillation: 2e-9 (k = 11) over 0.1 (k = 2): 2e-8
        w: samples(&|t| 0.5 + 0.1 * (2.0 * t).sin() - 2e-9 * (11.0 * t).cos()),
    };
    assert!(
        (spectral_tail(&x) - 1e-6).abs() < ROUNDING,
        "{:e}",
        spectral_tail(&x)
    );
    // The same fields swapped over give the same worst ratio.
    let swapped = Unknowns {
        dtheta: x.w.clone(),
        w: x.dtheta.clone(),
    };
    assert!((spectral_tail(&swapped) - 1e-6).abs() < ROUNDING);
    // A harmonic just below the top third (k = 8) does not count.
    let below = Unknowns {
        dtheta: samples(&|t| 0.3 * t.cos() + 1e-3 * (8.0 * t).cos()),
        w: vec![0.0; 25],
    };
    assert!(
        spectral_tail(&below) < ROUNDING,
        "{:e}",
        spectral_tail(&below)
    );
}

/// Harmonics below the rounding floor (1e-14 absolute) are noise and count as zero, even
/// when the whole oscillation is itself at rounding level (eta = 0): the tail is 0, not
/// noise over noise.
#[test]
fn spectral_tail_of_rounding_noise_is_zero() {
    let tau = grid(25);
    let noise = Unknowns {
        dtheta: tau
            .iter()
            .map(|t| 3e-16 * t.sin() + 2e-16 * (11.0 * t).cos())
            .collect(),
        w: tau.iter().map(|t| 1e-16 * (12.0 * t).sin()).collect(),
    };
    assert_eq!(spectral_tail(&noise), 0.0);
    let resting = Unknowns {
        dtheta: vec![0.0; 25],
        w: vec![0.0; 25],
    };
    assert_eq!(spectral_tail(&resting), 0.0);
    // Noise in the tail of a real oscillation is still zero.
    let clean = Unknowns {
        dtheta: tau
            .iter()
            .map(|t| 0.2 * t.cos() + 5e-16 * (10.0 * t).sin())
            .collect(),
        w: tau.iter().map(|t| 0.1 * t.sin()).collect(),
    };
    assert_eq!(spectral_tail(&clean), 0.0);
}

/// Newton allowed no LU factorisation ends before its first exact step, with the
/// residual at the start, and makes none (the solve's budget of LU work holds within a
/// level, not only between levels); allowed them all, it converges as before.
#[test]
fn newton_stops_at_its_factorisation_bound() {
    let g = Groups::new(&BotParams::default(), 14.0, 0.1);
    let theta_e = check_groups(&g).unwrap();
    let o = periodic_orbit(&g, None).unwrap();
    let x = Unknowns {
        dtheta: o.theta.iter().map(|t| t - o.theta_e).collect(),
        w: o.w.iter().map(|w| w + 1e-3).collect(),
    };
    let n = x.len();
    let m = Model::new(&g);
    let mut workspaces = Workspaces::new();
    let before = workspaces.factorisation_work();
    let stopped = newton_with(
        workspaces.get(n),
        &m,
        theta_e,
        x.clone(),
        Steps::Exact,
        0,
        |_| {},
    );
    match stopped {
        Err(NewtonFailure::WorkSpent {
            residual,
            iterations: 0,
        }) => assert!(residual > 1e-4, "{residual}"),
        other => panic!("{:?}", other.map(|c| c.iterations)),
    }
    assert_eq!(workspaces.factorisation_work(), before);
    let converged = newton_with(
        workspaces.get(n),
        &m,
        theta_e,
        x,
        Steps::Exact,
        usize::MAX,
        |_| {},
    );
    assert!(converged.is_ok_and(|c| c.residual <= super::RESIDUAL_TOLERANCE));
}

/// The harmonic ladder ends early only where the spectral tail, extrapolated
/// geometrically from the last two levels to the most harmonics, stays above
/// [`FORECAST_MARGIN`] times the tolerance, and only from [`FORECAST_FROM_HARMONICS`] on:
/// on the coverage sample's index 3996 (eta 0.552: tails 5.7e-5 at K = 108 and 9.0e-6 at
/// 164, forecast 4e-7 at 256) it ends; at its eta 0.538 (3.3e-8 at 164 from 1.6e-6 at
/// 108, forecast 5.6e-11; the orbit converged at K = 248) it climbs on.
#[test]
fn harmonic_ladder_stops_where_the_forecast_tail_cannot_pass() {
    let effort = Effort::REFERENCE;
    // 3996 at eta 0.552, and at 0.538 (which converged at K = 248).
    assert!(needs_more_harmonics(
        Some((108, 5.74e-5)),
        (164, 9.04e-6),
        effort
    ));
    assert!(!needs_more_harmonics(
        Some((108, 1.62e-6)),
        (164, 3.32e-8),
        effort
    ));
    // Exactly geometric: tail 1e-6 at 156 falling 10x every 20 harmonics reaches
    // 1e-11 at 256, below the tolerance: climb; falling 10x every 40, 1e-8.5: end.
    assert!(!needs_more_harmonics(
        Some((136, 1e-5)),
        (156, 1e-6),
        effort
    ));
    assert!(needs_more_harmonics(Some((116, 1e-5)), (156, 1e-6), effort));
    // Just below the margin (forecast 0.998 times 10 times the tolerance): climb.
    let at_margin = FORECAST_MARGIN * effort.tail;
    let k = 200;
    let tail = at_margin * 10f64.powf((256 - k) as f64 / 40.0);
    assert!(!needs_more_harmonics(
        Some((k - 40, 10.0 * tail)),
        (k, tail * 0.999),
        effort
    ));
    // Below the first forecast level, without a previous level, or a tail that does not
    // fall: no forecast, the ladder climbs.
    let below = FORECAST_FROM_HARMONICS - 1;
    assert!(!needs_more_harmonics(
        Some((below - 20, 1e-2)),
        (below, 1e-3),
        effort
    ));
    assert!(!needs_more_harmonics(None, (164, 1e-3), effort));
    assert!(!needs_more_harmonics(
        Some((108, 1e-6)),
        (164, 1e-5),
        effort
    ));
}
