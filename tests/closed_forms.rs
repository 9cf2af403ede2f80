//! Closed forms: the paper's f_inv, w* and first-order coefficients, the loaded equilibrium,
//! w*_loaded and f_inv_loaded, and parameter validation.

use bristlebot::model::asymptotic::{first_order, inversion_frequency, w_star};
use bristlebot::model::groups::Groups;
use bristlebot::model::loaded::{
    inversion_frequency_loaded, loaded_equilibrium, loaded_first_order, w_star_loaded,
};
use bristlebot::model::Complex;
use bristlebot::{BotParams, ParamError};

/// Closed forms evaluated in f64: a handful of operations, so agreement to 1e-12 relative
/// with a 30-digit evaluation is expected (a few ulps times the condition number).
const CLOSED_FORM: f64 = 1e-12;
/// Roots found by bisection to 1e-14 Hz; the function's rounding noise near its root
/// limits the root to about 1e-11 relative.
const ROOT: f64 = 1e-10;
/// The coefficient identities are exact algebra; residuals are rounding only.
const IDENTITY: f64 = 1e-12;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Bots that nobody tuned: the prototype and four others across the parameter ranges.
fn bots() -> Vec<BotParams> {
    vec![
        BotParams::default(),
        BotParams::from_ui(25.0, 12.0, 2.0, 8.0, 25.0, 9.81).unwrap(),
        BotParams::from_ui(4.0, 5.0, 12.0, 1.2, 50.0, 9.81).unwrap(),
        BotParams::from_ui(10.5, 8.0, 5.0, 3.5, 35.2, 1.62).unwrap(),
        BotParams::from_ui(150.0, 20.0, 0.7, 90.0, 15.0, 9.81).unwrap(),
    ]
}

fn bisect(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    let f_lo = f(lo);
    assert!(f_lo * f(hi) < 0.0, "no sign change in [{lo}, {hi}]");
    while hi - lo > 1e-14 {
        let mid = 0.5 * (lo + hi);
        if (f(mid) > 0.0) == (f_lo > 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// f_inv = sqrt(k/M) / (2 pi L cos alpha) for M = 10.5 g, L = 8 mm, k = 3.5e-3 N·m,
/// alpha = 35.2°. Hand computation, checked with mpmath at 30 digits:
/// sqrt(1/3) / (2 pi 0.008 cos(35.2°)) = 14.0562814233100762... Hz (the paper says ~14 Hz).
#[test]
fn paper_inversion_frequency_of_the_prototype() {
    let f = inversion_frequency(&BotParams::default());
    assert!(rel(f, 14.056_281_423_310_076) < CLOSED_FORM, "{f}");
}

/// Loaded equilibrium of the prototype: k phi = M g L sin(alpha + phi) solved with mpmath's
/// findroot at 30 digits: phi_e = 0.165567240939278866 rad, alpha_e = 44.6863041314462986°;
/// then f_inv,loaded = sqrt((k - M g L cos alpha_e)/M) / (2 pi L cos alpha_e)
/// = 14.7414590164252495 Hz.
#[test]
fn loaded_equilibrium_and_inversion_frequency_of_the_prototype() {
    let bot = BotParams::default();
    let eq = loaded_equilibrium(&bot).unwrap();
    assert!(rel(eq.phi_e, 0.165_567_240_939_278_87) < CLOSED_FORM);
    assert!(rel(eq.alpha_e.to_degrees(), 44.686_304_131_446_3) < CLOSED_FORM);
    let f = inversion_frequency_loaded(&bot).unwrap();
    assert!(rel(f, 14.741_459_016_425_25) < CLOSED_FORM, "{f}");
}

/// The zero of the paper's w*(f), found by bisection, is the closed-form f_inv; the zero of
/// w*_loaded(f), found the same way from the harmonic-balance solution, is f_inv,loaded.
#[test]
fn roots_of_the_mean_velocity_curves_are_the_inversion_frequencies() {
    for bot in bots() {
        let f_inv = inversion_frequency(&bot);
        let root = bisect(
            |f| w_star(&Groups::new(&bot, f, 0.0)),
            f_inv / 3.0,
            f_inv * 3.0,
        );
        assert!(rel(root, f_inv) < ROOT, "{bot:?}: {root} vs {f_inv}");
        let f_inv_loaded = inversion_frequency_loaded(&bot).unwrap();
        let root = bisect(
            |f| w_star_loaded(&Groups::new(&bot, f, 0.0)).unwrap(),
            f_inv_loaded / 3.0,
            f_inv_loaded * 3.0,
        );
        assert!(
            rel(root, f_inv_loaded) < ROOT,
            "{bot:?}: {root} vs {f_inv_loaded}"
        );
        // Positive (forward) below the inversion, negative above (paper, Sec. 2.3).
        assert!(w_star_loaded(&Groups::new(&bot, f_inv_loaded * 0.5, 0.0)).unwrap() > 0.0);
        assert!(w_star_loaded(&Groups::new(&bot, f_inv_loaded * 2.0, 0.0)).unwrap() < 0.0);
    }
}

/// The paper's six printed coefficients satisfy its first-order system (eq. "firstord")
/// matched on sin and cos, and -<n1 (w1 + theta1')> equals the printed w* (eq. "meanv").
#[test]
fn paper_first_order_coefficients_solve_the_first_order_system() {
    for bot in bots() {
        for f in [1.0, 7.0, 14.0, 21.0, 60.0] {
            let g = Groups::new(&bot, f, 0.0);
            let c = first_order(&g);
            let (gam, lam, xi) = (g.gamma, g.lambda, g.xi);
            let residuals = [
                gam * c.theta_s - (c.n_s + 1.0),
                gam * c.theta_c - c.n_c,
                c.w_s + lam * (c.w_c + c.theta_s),
                -c.w_c + lam * (c.w_s - c.theta_c),
                c.theta_s - (c.n_s - xi * (c.w_s - c.theta_c)),
                c.theta_c - (c.n_c - xi * (c.w_c + c.theta_s)),
            ];
            let scale = 1.0 + c.theta_s.abs() + c.n_s.abs() + c.w_s.abs();
            for r in residuals {
                assert!(r.abs() < IDENTITY * scale, "residual {r} at {f} Hz");
            }
            let mean = -0.5 * (c.n_s * (c.w_s - c.theta_c) + c.n_c * (c.w_c + c.theta_s));
            assert!((mean - w_star(&g)).abs() < IDENTITY * (1.0 + mean.abs()));
        }
    }
}

/// The harmonic-balance amplitudes satisfy the loaded first-order system (docs/MODEL.md,
/// "First-order system" and "Harmonic balance") exactly (complex residuals of the three equations).
#[test]
fn loaded_first_order_amplitudes_solve_their_system() {
    for bot in bots() {
        for f in [1.0, 7.0, 14.0, 21.0, 60.0] {
            let g = Groups::new(&bot, f, 0.0);
            let fo = loaded_first_order(&g).unwrap();
            let eq = fo.equilibrium;
            let s_e = eq.alpha_e.sin() / g.sigma();
            let c_e = eq.alpha_e.cos() / g.chi();
            let e = g.epsilon * eq.alpha_e.cos() / g.sigma();
            let i = Complex::I;
            // -gamma S_e theta1'' = n1 + sin tau  ->  gamma S_e Th = N - i
            let r1 = fo.theta * (g.gamma * s_e) - fo.n + i;
            // w1' = -lambda (w1 + C_e theta1')  ->  i W = -lambda U
            let r2 = i * fo.w + fo.u * g.lambda;
            // (1 - E) theta1 = S_e n1 - xi C_e u1
            let r3 = fo.theta * (1.0 - e) - fo.n * s_e + fo.u * (g.xi * c_e);
            let scale = 1.0 + fo.theta.norm() + fo.n.norm();
            for r in [r1, r2, r3] {
                assert!(r.norm() < IDENTITY * scale, "{r:?} at {f} Hz");
            }
        }
    }
}

/// As eps -> 0 the loaded linearisation reduces to the paper's: theta_e -> 1, S_e, C_e -> 1,
/// E -> 0, so w*_loaded -> w* with an O(eps) difference.
#[test]
fn loaded_mean_velocity_tends_to_the_papers_as_eps_vanishes() {
    // Relative difference allowed at eps = 1e-9: O(eps) times a modest constant.
    const SMALL_EPS: f64 = 1e-7;
    for f in [2.0, 8.0, 25.0, 50.0] {
        let mut g = Groups::new(&BotParams::default(), f, 0.0);
        g.epsilon = 1e-9;
        let (a, b) = (w_star_loaded(&g).unwrap(), w_star(&g));
        assert!(rel(a, b) < SMALL_EPS, "{f} Hz: {a} vs {b}");
    }
}

/// The collapse threshold k_c = M g L / (pi/2 - alpha): just above it the bot stands, well
/// below it the bristles collapse and the error names the stiffness and the bound.
#[test]
fn collapsed_bristles_are_rejected_with_the_threshold() {
    let bot = BotParams::default();
    let k_c_mnm = bot.collapse_stiffness_nm() * 1e3;
    // For the prototype, by hand: k_c = 0.0105 * 9.81 * 0.008 / (pi/2 - 35.2 pi/180) N·m
    // = 0.000824040 / 0.956440 = 0.8615696 mN·m.
    assert!((k_c_mnm - 0.861_569_6).abs() < 1e-6, "{k_c_mnm}");
    assert!(BotParams::from_ui(10.5, 8.0, 5.0, k_c_mnm * 1.01, 35.2, 9.81).is_ok());
    let err = BotParams::from_ui(10.5, 8.0, 5.0, 0.5, 35.2, 9.81).unwrap_err();
    assert!(
        matches!(err, ParamError::BristlesCollapse { .. }),
        "{err:?}"
    );
    let msg = err.to_string();
    assert!(msg.contains("stiffness = 0.5 mN·m"), "{msg}");
    assert!(msg.contains("collapse"), "{msg}");
    assert!(loaded_equilibrium(&BotParams {
        stiffness_nm: 0.5e-3,
        ..bot
    })
    .is_err());
}

/// Non-finite and out-of-range values name the parameter, the value and the range.
#[test]
fn bad_values_name_parameter_value_and_range() {
    let err = BotParams::from_ui(f64::NAN, 8.0, 5.0, 3.5, 35.2, 9.81).unwrap_err();
    assert!(matches!(err, ParamError::NotFinite { name: "mass", value } if value.is_nan()));
    assert!(err.to_string().contains("mass = NaN"), "{err}");
    let err = BotParams::from_ui(10.5, 8.0, 5.0, 3.5, 95.0, 9.81).unwrap_err();
    let msg = err.to_string();
    assert!(
        msg.contains("angle = 95 deg") && msg.contains("0.5 to 89 deg"),
        "{msg}"
    );
    let err = BotParams::from_ui(10.5, -8.0, 5.0, 3.5, 35.2, 9.81).unwrap_err();
    assert!(
        err.to_string()
            .starts_with("length = -8 mm is out of range"),
        "{err}"
    );
    let err = BotParams::from_ui(10.5, 8.0, 0.0, 3.5, 35.2, 9.81).unwrap_err();
    assert!(err.to_string().starts_with("friction = 0 s/m"), "{err}");
}
