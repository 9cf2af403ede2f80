//! The full nonlinear model's periodic orbit: against an independent SciPy computation,
//! against the asymptotic limits, against RK4 shooting, and in the contact-loss regime.

use bristlebot::model::asymptotic::w_star;
use bristlebot::model::groups::Groups;
use bristlebot::model::loaded::w_star_loaded;
use bristlebot::model::rhs::Model;
use bristlebot::orbit::collocation::{periodic_orbit, RESIDUAL_TOLERANCE};
use bristlebot::orbit::shooting::rk4_integrate;
use bristlebot::orbit::shooting::{one_period, periodic_orbit_shooting};
use bristlebot::report::point::{evaluate_point, shooting_n_min, FullModel};
use bristlebot::report::point::{FullStatus, PointReport};
use bristlebot::report::sweep::{frequency_sweep, linear_frequencies, SweepJob};
use bristlebot::{Amplitude, BotParams, Drive, SolveError};
use std::f64::consts::TAU;

/// Agreement with the SciPy reference: that computation (DOP853 at rtol 1e-12, fsolve to
/// xtol 1e-14) is good to about 1e-10 relative in <w>, and the collocation's spectral tail
/// is below 1e-10; 1e-8 leaves room for both and is still 10^4 times tighter than the 1e-4
/// the solver promises.
const REFERENCE_MEAN: f64 = 1e-8;
/// n_min agreement with the reference (absolute): both are minimised to ~1e-12.
const REFERENCE_N_MIN: f64 = 1e-9;

fn bot(m_g: f64, l_mm: f64, mu: f64, k_mnm: f64, alpha_deg: f64, g: f64) -> BotParams {
    BotParams::from_ui(m_g, l_mm, mu, k_mnm, alpha_deg, g).unwrap()
}

/// Cases and numbers printed by `python3 tests/reference/full_model_scipy.py` (an
/// independent SciPy solution of the same ODE; see that file). Fields: bot (M g, L mm, mu,
/// k mN·m, alpha deg, g m/s²), f Hz, eta, reference <w>, reference n_min.
#[allow(clippy::type_complexity)]
const SCIPY_CASES: [(&str, (f64, f64, f64, f64, f64, f64), f64, f64, f64, f64); 6] = [
    (
        "prototype 7 Hz",
        (10.5, 8.0, 5.0, 3.5, 35.2, 9.81),
        7.0,
        0.05,
        0.0013952256312738695,
        0.9330814676267447,
    ),
    (
        "prototype 21 Hz",
        (10.5, 8.0, 5.0, 3.5, 35.2, 9.81),
        21.0,
        0.1,
        -0.0010948620733474087,
        0.9266859854297568,
    ),
    (
        "light steep bot 33 Hz",
        (4.0, 5.0, 12.0, 1.2, 50.0, 9.81),
        33.0,
        0.2,
        -0.00019863292776666267,
        0.9165371115720801,
    ),
    (
        "weakly damped, gamma 7.6",
        (10.5, 8.0, 0.3, 3.5, 35.2, 9.81),
        55.0,
        0.05,
        -1.1008202558598206e-06,
        0.9960120602270374,
    ),
    (
        "prototype 3 Hz, eta 0.8",
        (10.5, 8.0, 5.0, 3.5, 35.2, 9.81),
        3.0,
        0.8,
        0.2028661903858073,
        0.18043737644941363,
    ),
    (
        "moon gravity 12 Hz",
        (10.5, 8.0, 5.0, 3.5, 35.2, 1.62),
        12.0,
        0.4,
        0.006933774989135269,
        0.29064525020903215,
    ),
];

#[test]
fn matches_the_independent_scipy_solution() {
    for (name, b, f, eta, mean_ref, n_min_ref) in SCIPY_CASES {
        let bot = bot(b.0, b.1, b.2, b.3, b.4, b.5);
        let o = periodic_orbit(&Groups::new(&bot, f, eta), None)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let rel = (o.mean_w - mean_ref).abs() / mean_ref.abs();
        assert!(
            rel < REFERENCE_MEAN,
            "{name}: <w> {} vs {mean_ref} (rel {rel:e})",
            o.mean_w
        );
        assert!(
            (o.n_min - n_min_ref).abs() < REFERENCE_N_MIN,
            "{name}: n_min {} vs {n_min_ref}",
            o.n_min
        );
        assert!(o.residual < RESIDUAL_TOLERANCE);
    }
}

/// A weakly damped high-frequency case (gamma = 7.6 >> 1, damping ratio about 0.02, and
/// lambda = 0.0085 so w relaxes over ~100 periods): a transient simulation would need
/// thousands of periods, the direct solve does not. The returned orbit, integrated for one
/// period by RK4, comes back to itself.
#[test]
fn weakly_damped_orbit_is_periodic_when_integrated() {
    // RK4 with 20000 steps over one period: error ~ (3e-4)^4 times the solution's
    // derivatives, so 1e-9 bounds the return mismatch with wide margin.
    const RETURN: f64 = 1e-9;
    let bot = bot(10.5, 8.0, 0.3, 3.5, 35.2, 9.81);
    let g = Groups::new(&bot, 55.0, 0.05);
    assert!(g.gamma > 7.0 && g.lambda < 0.01);
    let o = periodic_orbit(&g, None).unwrap();
    let m = Model::new(&g);
    let y0 = [o.theta[0], o.p[0], o.w[0]];
    let (end, mean_w, _) = one_period(&m, y0, 20_000);
    for i in 0..3 {
        assert!(
            (end[i] - y0[i]).abs() < RETURN,
            "component {i}: {} vs {}",
            end[i],
            y0[i]
        );
    }
    assert!((mean_w - o.mean_w).abs() < RETURN * 1e-2);
}

/// <w>/eta² -> w* when eps is made tiny (1e-9) at the prototype's xi, lambda, gamma. The
/// deviation is O(eta²) (<w> is even in eta), so Richardson extrapolation from eta and
/// eta/2, (4 m(eta/2) - m(eta)) / 3, removes it; what is left is O(eta⁴) + O(eps).
#[test]
fn tiny_eps_reproduces_the_papers_w_star() {
    // Left after extrapolation: O(eta⁴) ~ 1e-6 relative at eta = 0.04 (the O(eta²) term is
    // below 1e-3 there), O(eps) ~ 1e-8, rounding in <w> ~ 1e-10; 1e-5 covers all three.
    const EXTRAPOLATED: f64 = 1e-5;
    for f in [2.0, 8.0, 25.0, 50.0] {
        let mut g = Groups::new(&BotParams::default(), f, 0.0);
        g.epsilon = 1e-9;
        let ws = w_star(&g);
        let m = |eta: f64| periodic_orbit(&g.with_eta(eta), None).unwrap().mean_w / (eta * eta);
        let (coarse, fine) = (m(4e-2), m(2e-2));
        let deviation_ratio = (coarse - ws) / (fine - ws);
        assert!(
            (deviation_ratio - 4.0).abs() < 0.2,
            "{f} Hz: O(eta²) ratio {deviation_ratio}"
        );
        let extrapolated = (4.0 * fine - coarse) / 3.0;
        let rel = (extrapolated - ws).abs() / ws.abs();
        assert!(
            rel < EXTRAPOLATED,
            "{f} Hz: {extrapolated} vs w* {ws} (rel {rel:e})"
        );
    }
}

/// At the prototype's physical eps (0.136) the small-eta limit is w*_loaded, at low, middle
/// and high frequency; the paper's w* is off by a factor 2 or more there.
#[test]
fn physical_eps_reproduces_w_star_loaded_not_w_star() {
    const EXTRAPOLATED: f64 = 1e-5;
    for f in [2.0, 8.0, 25.0, 50.0] {
        let g = Groups::new(&BotParams::default(), f, 0.0);
        let wsl = w_star_loaded(&g).unwrap();
        let m = |eta: f64| periodic_orbit(&g.with_eta(eta), None).unwrap().mean_w / (eta * eta);
        let (coarse, fine) = (m(1e-2), m(5e-3));
        let deviation_ratio = (coarse - wsl) / (fine - wsl);
        assert!(
            (deviation_ratio - 4.0).abs() < 0.2,
            "{f} Hz: O(eta²) ratio {deviation_ratio}"
        );
        let extrapolated = (4.0 * fine - coarse) / 3.0;
        let rel = (extrapolated - wsl).abs() / wsl.abs();
        assert!(
            rel < EXTRAPOLATED,
            "{f} Hz: {extrapolated} vs {wsl} (rel {rel:e})"
        );
        // docs/MODEL.md, "Checks made by the tests": at eta = 0.02 the full model matches
        // w*_loaded to about 1e-3.
        let at_002 = m(0.02);
        assert!((at_002 - wsl).abs() / wsl.abs() < 2e-3);
        if f >= 8.0 {
            // away from the crossing the paper's formula is off by a factor 2 to 3 (at
            // 2 Hz the two differ by a smaller 23%)
            let ratio = w_star(&g) / at_002;
            assert!(!(0.67..=1.5).contains(&ratio), "{f} Hz: w*/full = {ratio}");
        }
    }
}

/// The collocation orbit against RK4 shooting, a different method (time integration),
/// over a grid of bots, frequencies and amplitudes.
#[test]
fn collocation_agrees_with_rk4_shooting() {
    // RK4 at 4000 steps per period: <w> error ~ h⁴ ~ 6e-12 times derivative bounds;
    // relative to <w> (>= 1e-5 here) 1e-6 is safe.
    const SHOOTING: f64 = 1e-6;
    let bots = [BotParams::default(), bot(25.0, 12.0, 2.0, 8.0, 25.0, 9.81)];
    for bot in bots {
        for f in [1.5, 9.0, 17.0, 40.0] {
            for eta in [0.05, 0.15] {
                let g = Groups::new(&bot, f, eta);
                let o = periodic_orbit(&g, None).unwrap();
                let s = periodic_orbit_shooting(&g, 4000).unwrap();
                let rel = (o.mean_w - s.mean_w).abs() / o.mean_w.abs();
                assert!(
                    rel < SHOOTING,
                    "{f} Hz eta {eta}: {} vs {} ({rel:e})",
                    o.mean_w,
                    s.mean_w
                );
                assert!((o.n_min - s.n_min).abs() < 1e-6);
            }
        }
    }
}

/// Shooting's RK4 error falls 16-fold per halving of the step: a convergence check of the
/// cross-check itself, against the collocation value as the limit.
#[test]
fn shooting_converges_at_fourth_order() {
    let g = Groups::new(&BotParams::default(), 5.0, 0.1);
    let exact = periodic_orbit(&g, None).unwrap().mean_w;
    let err = |steps| (periodic_orbit_shooting(&g, steps).unwrap().mean_w - exact).abs();
    let ratio = err(100) / err(200);
    assert!((ratio - 16.0).abs() < 2.0, "ratio {ratio}");
}

/// <w> is even in eta: tau -> tau + pi maps the solution for eta onto the one for -eta.
#[test]
fn mean_velocity_is_even_in_eta() {
    const EVEN: f64 = 1e-10;
    for f in [3.0, 14.0, 30.0] {
        let g = Groups::new(&BotParams::default(), f, 0.15);
        let plus = periodic_orbit(&g, None).unwrap();
        let minus = periodic_orbit(&g.with_eta(-0.15), None).unwrap();
        assert!((plus.mean_w - minus.mean_w).abs() < EVEN * plus.mean_w.abs());
        assert!((plus.n_min - minus.n_min).abs() < EVEN);
    }
}

/// Contact loss: for this heavy, shallow bot at 9 Hz the SciPy orbit at eta = 0.27 has
/// n_min = -0.12481882659115309 and at eta = 0.3 n_min = -0.6170394782989865
/// (tests/reference/full_model_scipy.py). The solver must say "contact lost", never give a
/// mean; the shooting diagnostic recovers those n_min values.
#[test]
fn contact_loss_is_reported_not_a_number() {
    // RK4 with 20000 steps on an orbit that sharpens past contact loss: 1e-6 absolute.
    const SHOOTING_N_MIN: f64 = 1e-6;
    let bot = bot(25.0, 12.0, 2.0, 8.0, 25.0, 9.81);
    for (eta, n_min_ref) in [
        (0.27, -0.124_818_826_591_153_09),
        (0.3, -0.617_039_478_298_986_5),
    ] {
        let g = Groups::new(&bot, 9.0, eta);
        match periodic_orbit(&g, None) {
            Err(SolveError::ContactLost { n_min, .. }) => {
                if let Some(n) = n_min {
                    assert!(n <= 0.0);
                }
            }
            other => panic!("eta {eta}: expected contact lost, got {other:?}"),
        }
        let n = shooting_n_min(&g).unwrap();
        assert!(
            (n - n_min_ref).abs() < SHOOTING_N_MIN,
            "eta {eta}: {n} vs {n_min_ref}"
        );
    }
    // The prototype on a shaker accelerating beyond g (eta = 1.2 at 2 Hz) lifts off.
    let g = Groups::new(&BotParams::default(), 2.0, 1.2);
    assert!(matches!(
        periodic_orbit(&g, None),
        Err(SolveError::ContactLost { .. })
    ));
}

/// Groups that cannot describe a bot are errors, not numbers.
#[test]
fn invalid_groups_are_errors() {
    let g = Groups::new(&BotParams::default(), 10.0, 0.1);
    let bad = [
        Groups { epsilon: 5.0, ..g },
        Groups {
            gamma: f64::NAN,
            ..g
        },
        Groups { lambda: 0.0, ..g },
        Groups {
            eta: f64::INFINITY,
            ..g
        },
    ];
    for b in bad {
        assert!(
            matches!(periodic_orbit(&b, None), Err(SolveError::Param(_))),
            "{b:?}"
        );
    }
}

/// A continuation sweep gives the same orbits as solving each frequency from scratch, in
/// both amplitude modes, and reports contact loss where fixed A drives eta up.
#[test]
fn sweep_matches_pointwise_solves() {
    const SAME_ORBIT: f64 = 1e-9;
    let bot = BotParams::default();
    let freqs = linear_frequencies(1.0, 40.0, 40).unwrap();
    for amplitude in [Amplitude::Eta(0.1), Amplitude::ShakerMm(0.6)] {
        let rows = frequency_sweep(&bot, amplitude, &freqs).unwrap();
        assert_eq!(rows.len(), freqs.len());
        for r in &rows {
            let g = Groups::new(&bot, r.f_hz, r.eta);
            match (periodic_orbit(&g, None), r.full.mean_w) {
                (Ok(o), Some(m)) => assert!((o.mean_w - m).abs() <= SAME_ORBIT * m.abs()),
                (Err(SolveError::ContactLost { .. }), None) => assert!(!r.full.contact),
                (a, b) => panic!("{} Hz: pointwise {a:?}, sweep {b:?}", r.f_hz),
            }
        }
    }
    // A = 0.6 mm is eta = 0.35 to 0.97 at 12-20 Hz, near the bristle resonance, where the
    // amplified oscillation of n lifts the bot off; at 5 Hz it is eta = 0.06 and above 22 Hz
    // the bristles isolate the body well enough to keep contact even at eta > 1.
    let rows = frequency_sweep(&bot, Amplitude::ShakerMm(0.6), &freqs).unwrap();
    let contact_at = |f: f64| rows.iter().find(|r| r.f_hz == f).map(|r| r.full.contact);
    assert_eq!(contact_at(5.0), Some(true));
    assert_eq!(contact_at(16.0), Some(false));
    assert_eq!(contact_at(30.0), Some(true));
}

/// The orbit samples are consistent: p is dtheta/dtau (checked by finite differences of
/// the RK4-integrated trajectory from the orbit's first sample).
#[test]
fn orbit_samples_follow_the_ode() {
    let g = Groups::new(&BotParams::default(), 12.0, 0.15);
    let o = periodic_orbit(&g, None).unwrap();
    let m = Model::new(&g);
    let n = o.tau.len();
    let steps_per_sample = 200;
    let h = TAU / (n * steps_per_sample) as f64;
    let mut samples = Vec::new();
    rk4_integrate(
        |t, y: &[f64; 3]| m.rhs(t, *y),
        0.0,
        [o.theta[0], o.p[0], o.w[0]],
        h,
        n * steps_per_sample,
        |_, y| samples.push(*y),
    );
    for j in 0..n {
        let y = samples[j * steps_per_sample];
        assert!((y[0] - o.theta[j]).abs() < 1e-9, "theta at sample {j}");
        assert!((y[1] - o.p[j]).abs() < 1e-9, "p at sample {j}");
        assert!((y[2] - o.w[j]).abs() < 1e-9, "w at sample {j}");
        assert!((m.local(y[0], y[1], y[2]).n - o.n[j]).abs() < 1e-9);
    }
}

/// The contact limit is where n_min crosses zero: just below it RK4 shooting (a method the
/// search does not use) finds an orbit with small positive n_min, just above a negative one.
#[test]
fn contact_limit_is_where_n_min_crosses_zero() {
    use bristlebot::orbit::contact_limit::{contact_limit, ETA_TOLERANCE};
    // 0.1% either side of a root bracketed to 1e-6: n_min changes by about 1e-3 * eta * |dn/deta|.
    const SIDE: f64 = 1e-3;
    for f in [7.0, 14.0, 21.0] {
        let g = Groups::new(&BotParams::default(), f, 0.0);
        let limit = contact_limit(&g, ETA_TOLERANCE).unwrap();
        let eta = limit.eta_max.unwrap();
        let below = periodic_orbit_shooting(&g.with_eta(eta * (1.0 - SIDE)), 8000).unwrap();
        let above = periodic_orbit_shooting(&g.with_eta(eta * (1.0 + SIDE)), 8000).unwrap();
        assert!(
            below.n_min > 0.0 && below.n_min < 0.01,
            "{f} Hz below: {}",
            below.n_min
        );
        assert!(
            above.n_min < 0.0 && above.n_min > -0.01,
            "{f} Hz above: {}",
            above.n_min
        );
    }
}

/// Found by tests/robustness.rs: a light, weakly damped bot (lambda ~ 0.006) at 0.9 Hz where
/// Newton's path reaches the orbit for +eta but not for -eta. The solver falls back on the
/// half-period symmetry, so both are found and agree.
#[test]
fn weakly_damped_low_frequency_orbit_is_found_for_both_signs_of_eta() {
    let bot = BotParams {
        mass_kg: 0.001,
        length_m: 0.086_750_698_277_137_88,
        mu: 0.012_822_844_544_903_842,
        stiffness_nm: 0.000_587_436_388_602_159_8,
        alpha_rad: 0.142_299_996_993_551_23,
        gravity: 2.815_357_393_665_476,
        friction_limit: None,
    };
    let g = Groups::new(&bot, 0.915_530_741_264_801_3, 0.209_370_387_745_954_57);
    let plus = periodic_orbit(&g, None).unwrap();
    let minus = periodic_orbit(&g.with_eta(-g.eta), None).unwrap();
    assert!((plus.mean_w - minus.mean_w).abs() < 1e-9 * plus.mean_w.abs());
    // and the orbit for +eta is independently periodic under RK4 shooting
    let s = periodic_orbit_shooting(&g, 8000).unwrap();
    assert!(
        (s.mean_w - plus.mean_w).abs() < 1e-6 * plus.mean_w.abs(),
        "{} vs {}",
        s.mean_w,
        plus.mean_w
    );
}

/// Found in review: with eta = 0 (or tiny) the oscillation itself is rounding noise, and a
/// purely relative spectral tail never looked converged. The orbit is then the loaded
/// equilibrium: <w> = 0 to rounding (the true eta² w*_loaded is below 1e-18 here, under
/// the ~1e-16 rounding level of the samples of w) and n = 1 (theta_e / S(theta_e) = 1).
#[test]
fn zero_and_tiny_amplitude_give_the_resting_bot() {
    for k in [3.0, 3.5, 12.0] {
        let bot = BotParams::from_ui(10.5, 8.0, 5.0, k, 35.2, 9.81).unwrap();
        for eta in [0.0, 1e-12, -1e-9] {
            let o = periodic_orbit(&Groups::new(&bot, 14.0, eta), None).unwrap();
            assert!(o.mean_w.abs() < 1e-15, "k {k} eta {eta}: {}", o.mean_w);
            assert!((o.n_min - 1.0).abs() < 1e-8, "n_min {}", o.n_min);
            assert!(
                o.harmonics <= 12,
                "no refinement needed: K = {}",
                o.harmonics
            );
        }
    }
}

/// Found by tests/robustness.rs (formerly the first seed in its unread
/// `robustness.proptest-regressions` file): a light bot on short, very soft bristles under
/// low gravity (eps = 0.19, gamma = 0.43, lambda = 0.016) at 9.7 Hz, eta = 0.154, where
/// continuation in eta stalls for both signs of eta. Both properties that case exercised
/// must hold: eta and -eta get the same verdict (the same orbit, or no orbit for either),
/// and the point's report is honest (no number without an orbit in contact).
#[test]
fn soft_short_bristles_under_low_gravity_give_the_same_verdict_for_both_signs_of_eta() {
    // As in tests/robustness.rs (mean_velocity_is_even_in_eta): <w> of the two orbits, if
    // found, agree to 1e-8 relative, n_min to 1e-8.
    const EVEN: f64 = 1e-8;
    let bot = BotParams {
        mass_kg: 0.001,
        length_m: 0.001_128_131_580_299_748_5,
        mu: 1.0,
        stiffness_nm: 3.158_518_399_717_444_4e-6,
        alpha_rad: 0.561_410_290_294_453_2,
        gravity: 1.0,
        friction_limit: None,
    };
    let (f, eta) = (9.725_075_532_152_784, 0.154_430_855_358_813_85);
    let g = Groups::new(&bot, f, eta);
    match (
        periodic_orbit(&g, None),
        periodic_orbit(&g.with_eta(-eta), None),
    ) {
        (Ok(a), Ok(b)) => {
            assert!((a.mean_w - b.mean_w).abs() <= EVEN * a.mean_w.abs() + 1e-14);
            assert!((a.n_min - b.n_min).abs() <= EVEN);
        }
        (Err(a), Err(b)) => {
            for e in [&a, &b] {
                assert!(
                    e.is_not_converged() || matches!(e, SolveError::ContactLost { .. }),
                    "{e:?}"
                );
                assert!(!e.to_string().is_empty());
            }
        }
        (a, b) => panic!(
            "eta and -eta disagree: {:?} / {:?}",
            a.map(|o| o.mean_w),
            b.map(|o| o.mean_w)
        ),
    }
    for e in [eta, -eta] {
        let drive = Drive {
            freq_hz: f,
            amplitude: Amplitude::Eta(e),
        };
        let (r, orbit) = evaluate_point(&bot, &drive, None).unwrap();
        match r.full.status.as_str() {
            "ok" => {
                let o = orbit.unwrap();
                assert!(r.full.contact && o.n_min > 0.0 && r.full.n_min == Some(o.n_min));
                assert!(o.residual < RESIDUAL_TOLERANCE);
            }
            "contact_lost" | "not_converged" => {
                assert!(!r.full.contact && r.full.mean_w.is_none() && orbit.is_none());
                assert!(r.full.mean_velocity_mm_s.is_none());
                assert!(r.full.message.is_some());
            }
            other => panic!("eta {e}: status {other}"),
        }
    }
}

/// Every way the solver gives up without a verdict on contact is reported as status
/// "not_converged" (the token the CLI and the page use), with no number, and with the
/// error's own Display as the message; the iteration and harmonic counts it carries are
/// reported too.
#[test]
fn every_kind_of_non_convergence_is_reported_as_not_converged() {
    let cases = [
        (
            SolveError::NotConverged {
                residual: 1e-3,
                iterations: 7,
                harmonics: 32,
            },
            7,
            32,
        ),
        (
            SolveError::IterationBudgetExhausted {
                iterations: 121,
                max_iterations: 120,
                eta_reached: 0.05,
                harmonics: 48,
            },
            121,
            48,
        ),
        (
            SolveError::ContinuationStalled {
                eta_reached: 0.025,
                eta_target: 0.15,
                step: 5e-5,
                min_step: 1e-4,
                iterations: 160,
                harmonics: 32,
            },
            160,
            32,
        ),
        (
            SolveError::NoStartingGuess {
                alpha: 0.6,
                epsilon: 5.0,
            },
            0,
            0,
        ),
        (
            SolveError::SingularNewtonMatrix {
                size: 34,
                iteration: 2,
            },
            0,
            0,
        ),
        (SolveError::LeftDomain { iteration: 0 }, 0, 0),
        (
            SolveError::ContactLimitNotBracketed {
                eta_in_contact: 5.0,
                evaluations: 41,
            },
            0,
            0,
        ),
    ];
    for (error, iterations, harmonics) in cases {
        assert!(error.is_not_converged(), "{error:?}");
        let message = error.to_string();
        assert!(!message.is_empty() && !message.contains('\n'), "{message}");
        let full = FullModel::from_result(&Err(error), 1.0);
        assert_eq!(full.status.as_str(), "not_converged");
        assert!(!full.contact && full.mean_w.is_none() && full.mean_velocity_mm_s.is_none());
        assert_eq!(full.message.as_deref(), Some(message.as_str()));
        assert_eq!((full.iterations, full.harmonics), (iterations, harmonics));
    }
    for verdict in [
        SolveError::ContactLost {
            n_min: Some(-0.1),
            eta_reached: 0.3,
            singular_as_near: false,
        },
        SolveError::Param(bristlebot::ParamError::NotFinite {
            name: "eta",
            value: f64::NAN,
        }),
    ] {
        assert!(!verdict.is_not_converged());
    }
}

/// The bots of the sweep accuracy tests: name, bot (M g, L mm, mu, k mN·m, alpha deg,
/// g m/s²) and the amplitude held fixed. The prototype; a stiff light bot (eps 0.01); a
/// soft weakly damped bot (mu 0.5: a sharp resonance near 7.5 Hz where orbits coexist);
/// the prototype at fixed A (eta grows as f², to 7.2 at 60 Hz); and a steep bot.
#[allow(clippy::type_complexity)]
const SWEEP_BOTS: [(&str, (f64, f64, f64, f64, f64, f64), Amplitude); 5] = [
    (
        "prototype, eta 0.1",
        (10.5, 8.0, 5.0, 3.5, 35.2, 9.81),
        Amplitude::Eta(0.1),
    ),
    (
        "stiff light bot, eta 0.1",
        (4.0, 5.0, 12.0, 12.0, 50.0, 9.81),
        Amplitude::Eta(0.1),
    ),
    (
        "soft weakly damped bot, eta 0.02",
        (10.5, 8.0, 0.5, 1.5, 35.2, 9.81),
        Amplitude::Eta(0.02),
    ),
    (
        "prototype, A 0.05 mm",
        (10.5, 8.0, 5.0, 3.5, 35.2, 9.81),
        Amplitude::ShakerMm(0.05),
    ),
    (
        "steep bot, alpha 60 deg, eta 0.1",
        (10.5, 8.0, 5.0, 3.5, 60.0, 9.81),
        Amplitude::Eta(0.1),
    ),
];

/// Every report of a sweep, run to the end.
fn run_sweep(job: SweepJob) -> Vec<PointReport> {
    let mut job = job;
    while job.step() {}
    job.into_reports()
}

/// The page's live sweep (256 points over 1-60 Hz at interactive effort: spectral tail
/// 1e-8, chord Newton steps reusing LU factors across points, the secant predictor) keeps
/// the accuracy of the reference sweep: `frequency_sweep`, the CLI's `curve`, at reference
/// effort (tail 1e-10, up to 256 harmonics; its orbits agree with one-off solves from the
/// linear guess to rounding, see `sweep_matches_pointwise_solves`), on five different
/// bots. Where both are in contact `<w>` agrees to 1e-8 relative: with the chord steps and
/// the predictor the two agree to 2e-10 on these bots (1.4e-11 without them; the worst
/// at grid points near a zero crossing of `<w>`, where the relative difference is rounding
/// over a small `<w>`); 1e-8 leaves a margin of 50 over that and is 100 times tighter than
/// the 1e-6 the interactive tail promises. Both sweeps find an orbit in contact at the same
/// frequencies, nearly everywhere.
#[test]
fn interactive_sweep_keeps_the_reference_accuracy_on_several_bots() {
    const SAME_MEAN: f64 = 1e-8;
    let freqs = linear_frequencies(1.0, 60.0, 256).unwrap();
    for (name, b, amplitude) in SWEEP_BOTS {
        let bot = bot(b.0, b.1, b.2, b.3, b.4, b.5);
        let reference = frequency_sweep(&bot, amplitude, &freqs).unwrap();
        let fast = run_sweep(
            SweepJob::new(&bot, amplitude, freqs.clone())
                .unwrap()
                .interactive(),
        );
        assert_eq!(fast.len(), freqs.len(), "{name}");
        let mut compared = 0;
        for (r, i) in reference.iter().zip(&fast) {
            assert_eq!(r.f_hz, i.f_hz);
            if let (Some(want), Some(got)) = (r.full.mean_w, i.full.mean_w) {
                let rel = (got - want).abs() / want.abs();
                assert!(
                    rel <= SAME_MEAN,
                    "{name}, {} Hz: interactive {got} vs reference {want} (rel {rel:e})",
                    r.f_hz
                );
                compared += 1;
            }
            assert_eq!(r.full.contact, i.full.contact, "{name}, {} Hz", r.f_hz);
        }
        assert!(
            compared >= 240,
            "{name}: only {compared} points in contact in both"
        );
    }
}

/// The soft weakly damped bot above (eta 0.02) has a sharp resonance near 7.5 Hz where two
/// orbits coexist, and the upper one rises steeply with f. On the page's 256-point grid
/// (and on a 512-point one) the points at 7.48 Hz (7.58 Hz) are hard: cut to 8 harmonics,
/// the neighbouring orbit is no guess, and continuation in eta from zero stalls at the fold
/// of the amplitude response. Kept at its own resolution, and continued in smaller
/// frequency steps where one step is too far along the branch, every point of the sweep
/// converges or is a clear contact loss;
/// from 7.40 to 7.60 Hz each is an orbit in contact on the branch the sweep follows, with
/// the `<w>` that a fine sweep (steps of at most 0.005 Hz from 7 Hz) finds there, to the
/// 1e-8 relative of the interactive accuracy test above.
#[test]
fn soft_weakly_damped_bot_converges_through_its_resonance() {
    const SAME_MEAN: f64 = 1e-8;
    const FINE_STEP_HZ: f64 = 0.005;
    let bot = bot(10.5, 8.0, 0.5, 1.5, 35.2, 9.81);
    let amplitude = Amplitude::Eta(0.02);
    for points in [256, 512] {
        let freqs = linear_frequencies(1.0, 60.0, points).unwrap();
        let rows = run_sweep(SweepJob::new(&bot, amplitude, freqs).unwrap().interactive());
        for r in &rows {
            assert_ne!(r.full.status, FullStatus::NotConverged, "{} Hz", r.f_hz);
        }
        let resonance: Vec<&PointReport> = rows
            .iter()
            .filter(|r| (7.4..=7.6).contains(&r.f_hz))
            .collect();
        assert!(!resonance.is_empty(), "{points} points");
        for r in resonance {
            assert_eq!(
                r.full.status,
                FullStatus::Ok,
                "{points} points, {} Hz",
                r.f_hz
            );
            let steps = ((r.f_hz - 7.0) / FINE_STEP_HZ).ceil() as usize + 1;
            let fine_freqs = linear_frequencies(7.0, r.f_hz, steps).unwrap();
            let fine = run_sweep(
                SweepJob::new(&bot, amplitude, fine_freqs)
                    .unwrap()
                    .interactive(),
            );
            let want = fine.last().and_then(|f| f.full.mean_w).unwrap();
            let got = r.full.mean_w.unwrap();
            assert!(
                (got - want).abs() <= SAME_MEAN * want.abs(),
                "{points} points, {} Hz: {got} vs fine sweep {want}",
                r.f_hz
            );
        }
    }
}
