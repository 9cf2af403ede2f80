//! Property-based tests over the documented parameter domain and beyond it: every public
//! solver function returns finite values or a typed error and never panics; returned
//! orbits meet their residual bound; the contact flag agrees with n_min; <w> is even in
//! eta; f_inv,loaded is the zero of w*_loaded; and the URL-query and CLI parsers accept any
//! string without panicking. (A cargo-fuzz target would need a nightly toolchain, which the
//! CI machines do not have, so the parsers are fuzzed here with proptest's arbitrary strings.)

use bristlebot::cli;
use bristlebot::explorer::query::{parse_query, to_query};
use bristlebot::model::asymptotic::{inversion_frequency, w_star};
use bristlebot::model::groups::Groups;
use bristlebot::model::loaded::{inversion_frequency_loaded, loaded_equilibrium, w_star_loaded};
use bristlebot::orbit::collocation::{periodic_orbit, RESIDUAL_TOLERANCE};
use bristlebot::report::point::evaluate_point;
use bristlebot::{Amplitude, BotParams, Drive, SolveError};
use proptest::prelude::*;

/// Fixed seeds keep CI deterministic; `PROPTEST_RANDOM=1 cargo test --release --test
/// robustness` explores new cases (two cases found that way are regular, named tests in
/// tests/full_model.rs, a weakly damped bot and soft short bristles under low gravity). No failure file is written or read
/// (`failure_persistence: None`): a case worth keeping becomes a named test with its
/// values written out, which does not depend on how proptest maps seeds to values.
fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        rng_seed: if std::env::var_os("PROPTEST_RANDOM").is_some() {
            proptest::test_runner::RngSeed::Random
        } else {
            proptest::test_runner::RngSeed::Fixed(0x00b2_1571_eb07)
        },
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// Any f64 at all: ordinary values, huge and tiny magnitudes, both signs, NaN and infinities.
fn any_number() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -1e3..1e3f64,
        2 => any::<f64>(),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(0.0),
    ]
}

/// Log-uniform in [lo, hi].
fn log_range(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo.ln()..hi.ln()).prop_map(f64::exp)
}

/// A bot from the documented ranges (stiffness above collapse), mass 0.1 g to 1 kg etc.
fn valid_bot() -> impl Strategy<Value = BotParams> {
    (
        log_range(0.1, 1000.0),
        log_range(0.5, 100.0),
        log_range(0.01, 100.0),
        5.0..80.0f64,
        log_range(1.05, 100.0),
        log_range(0.5, 30.0),
    )
        .prop_map(|(m_g, l_mm, mu, alpha, k_factor, g)| {
            let probe = BotParams {
                mass_kg: m_g * 1e-3,
                length_m: l_mm * 1e-3,
                mu,
                stiffness_nm: 1.0,
                alpha_rad: alpha.to_radians(),
                gravity: g,
                friction_limit: None,
            };
            BotParams {
                stiffness_nm: probe.collapse_stiffness_nm() * k_factor,
                ..probe
            }
        })
        .prop_filter("inside the UI ranges", |b| b.validate().is_ok())
}

fn check_finite(name: &str, v: f64) -> Result<(), TestCaseError> {
    prop_assert!(v.is_finite(), "{} = {} is not finite", name, v);
    Ok(())
}

proptest! {
    #![proptest_config(config(300))]

    /// Any six numbers give a bot or a typed error; a bot's closed forms are finite.
    #[test]
    fn any_numbers_give_a_bot_or_a_typed_error(
        m in any_number(), l in any_number(), mu in any_number(),
        k in any_number(), a in any_number(), g in any_number(),
    ) {
        match BotParams::from_ui(m, l, mu, k, a, g) {
            Ok(bot) => {
                check_finite("f_inv", inversion_frequency(&bot))?;
                let eq = loaded_equilibrium(&bot).unwrap();
                check_finite("phi_e", eq.phi_e)?;
                prop_assert!(eq.phi_e > 0.0 && eq.alpha_e < std::f64::consts::FRAC_PI_2);
                let f = inversion_frequency_loaded(&bot).unwrap();
                prop_assert!(f.is_finite() && f > 0.0);
            }
            Err(e) => {
                let msg = e.to_string();
                prop_assert!(!msg.is_empty() && !msg.contains('\n') && msg.len() < 400, "{}", msg);
            }
        }
    }

    /// The solver on arbitrary dimensionless groups: never a panic, never a NaN passed off
    /// as a result.
    #[test]
    fn periodic_orbit_on_arbitrary_groups_is_finite_or_an_error(
        alpha in any_number(), eps in any_number(), xi in any_number(),
        lambda in any_number(), gamma in any_number(), eta in any_number(),
    ) {
        let g = Groups { alpha, epsilon: eps, xi, lambda, gamma, eta, friction_limit: None };
        if let Ok(o) = periodic_orbit(&g, None) {
            check_finite("mean_w", o.mean_w)?;
            check_finite("n_min", o.n_min)?;
            prop_assert!(o.n_min > 0.0);
            prop_assert!(o.residual < RESIDUAL_TOLERANCE);
            prop_assert!(o.theta.iter().chain(&o.w).chain(&o.n).all(|v| v.is_finite()));
        }
    }
}

proptest! {
    #![proptest_config(config(64))]

    /// A valid bot anywhere in the domain, any frequency, any eta up to 1.5: a report with
    /// finite numbers; the contact flag agrees with n_min; residual below the bound.
    #[test]
    fn every_point_in_the_domain_is_reported_honestly(
        bot in valid_bot(), f in log_range(0.1, 2000.0), eta in -1.5..1.5f64,
    ) {
        let drive = Drive { freq_hz: f, amplitude: Amplitude::Eta(eta) };
        let (r, orbit) = evaluate_point(&bot, &drive, None).unwrap();
        check_finite("w_star direct", w_star(&Groups::new(&bot, f, eta)))?;
        for (name, v) in [("xi", r.xi), ("lambda", r.lambda), ("gamma", r.gamma),
                          ("w_star", r.w_star), ("w_star_loaded", r.w_star_loaded),
                          ("amplitude_mm", r.amplitude_mm)] {
            check_finite(name, v)?;
        }
        match r.full.status.as_str() {
            "ok" => {
                prop_assert!(r.full.contact);
                let o = orbit.unwrap();
                prop_assert!(o.n_min > 0.0 && r.full.n_min == Some(o.n_min));
                prop_assert!(o.residual < RESIDUAL_TOLERANCE, "residual {}", o.residual);
                check_finite("mean_w", r.full.mean_w.unwrap())?;
                check_finite("mean_velocity", r.full.mean_velocity_mm_s.unwrap())?;
            }
            "contact_lost" => {
                prop_assert!(!r.full.contact && r.full.mean_w.is_none());
                prop_assert!(r.full.mean_velocity_mm_s.is_none());
                if let Some(n) = r.full.n_min { prop_assert!(n <= 0.0); }
            }
            // The singular force balance: no value, and the message names it.
            "force_balance_singular" => {
                prop_assert!(!r.full.contact && r.full.mean_w.is_none());
                prop_assert!(r.full.mean_velocity_mm_s.is_none());
                let message = r.full.message.clone().unwrap_or_default();
                prop_assert!(message.contains("grows without bound"), "{}", message);
            }
            // An orbit in contact whose bristle angle reaches 90 deg: no value and no
            // orbit, the message names it.
            "bristle_reaches_shaker" => {
                prop_assert!(!r.full.contact && r.full.mean_w.is_none() && orbit.is_none());
                prop_assert!(r.full.n_min.is_some_and(|n| n > 0.0));
                let message = r.full.message.clone().unwrap_or_default();
                prop_assert!(message.contains("would reach the shaker"), "{}", message);
            }
            other => {
                prop_assert_eq!(other, "not_converged");
                prop_assert!(!r.full.contact && r.full.mean_w.is_none());
            }
        }
    }
}

proptest! {
    #![proptest_config(config(48))]

    /// <w> is even in eta: the half-period shift maps the orbit for eta onto that for -eta.
    #[test]
    fn mean_velocity_is_even_in_eta(bot in valid_bot(), f in log_range(0.5, 200.0), eta in 0.01..0.3f64) {
        const EVEN: f64 = 1e-8;
        let g = Groups::new(&bot, f, eta);
        match (periodic_orbit(&g, None), periodic_orbit(&g.with_eta(-eta), None)) {
            (Ok(a), Ok(b)) => {
                prop_assert!((a.mean_w - b.mean_w).abs() <= EVEN * a.mean_w.abs() + 1e-14,
                    "{} vs {}", a.mean_w, b.mean_w);
                prop_assert!((a.n_min - b.n_min).abs() <= 1e-8);
            }
            // Both without a valid orbit (contact lost, or past a fold of the branch where
            // Newton cannot follow): nothing to compare, and nothing claimed.
            (Err(SolveError::ContactLost { .. } | SolveError::NotConverged { .. }
                 | SolveError::ContinuationStalled { .. } | SolveError::IterationBudgetExhausted { .. }),
             Err(SolveError::ContactLost { .. } | SolveError::NotConverged { .. }
                 | SolveError::ContinuationStalled { .. } | SolveError::IterationBudgetExhausted { .. })) => {}
            (a, b) => prop_assert!(false, "eta and -eta disagree: {:?} / {:?}", a.map(|o| o.mean_w), b.map(|o| o.mean_w)),
        }
    }

    /// f_inv,loaded (closed form) is where w*_loaded(f) changes sign, from + to -.
    #[test]
    fn loaded_inversion_frequency_is_the_zero_of_w_star_loaded(bot in valid_bot()) {
        let f = inversion_frequency_loaded(&bot).unwrap();
        let at = |f: f64| w_star_loaded(&Groups::new(&bot, f, 0.0)).unwrap();
        let (below, above) = (at(f * (1.0 - 1e-6)), at(f * (1.0 + 1e-6)));
        prop_assert!(below > 0.0 && above < 0.0, "w*_loaded {} / {} around {} Hz", below, above, f);
        let scale = at(f * 0.5).abs().max(at(f * 2.0).abs());
        prop_assert!(at(f).abs() <= 1e-9 * scale, "w*_loaded(f_inv) = {}", at(f));
    }
}

proptest! {
    #![proptest_config(config(2000))]

    /// Fuzzing the URL parser: any string gives valid settings and short, one-line warnings.
    #[test]
    fn any_query_string_gives_valid_settings(q in any::<String>()) {
        let (s, warnings) = parse_query(&q);
        prop_assert!(s.validate().is_ok());
        for w in &warnings {
            prop_assert!(w.len() < 400 && !w.contains('\n'), "{}", w);
        }
        let (again, w2) = parse_query(&to_query(&s));
        prop_assert!(w2.is_empty(), "{:?}", w2);
        prop_assert_eq!(again, s);
    }

    /// Key=value pairs with hostile values (markup, huge, empty, repeated keys).
    #[test]
    fn hostile_values_for_known_keys(
        pairs in proptest::collection::vec((
            prop_oneof![Just("k"), Just("alpha"), Just("f"), Just("M"), Just("L"), Just("mu"),
                        Just("eta"), Just("A"), Just("g"), Just("fmin"), Just("fmax"), Just("units")],
            prop_oneof![
                Just("NaN".to_string()), Just("Infinity".to_string()), Just("-1".to_string()),
                Just("1e308".to_string()), Just(String::new()), Just("%3Cimg%20src%3Dx%20onerror%3Dalert(1)%3E".to_string()),
                Just("9".repeat(10_000)), any::<f64>().prop_map(|v| v.to_string()), any::<String>(),
            ],
        ), 0..12),
    ) {
        let q: Vec<String> = pairs.iter().map(|(k, v)| format!("{k}={v}")).collect();
        let (s, warnings) = parse_query(&q.join("&"));
        prop_assert!(s.validate().is_ok());
        for w in &warnings {
            prop_assert!(w.len() < 400 && !w.contains('\n'));
        }
    }

    /// Fuzzing the CLI parser: any argument list gives a command or a one-line error.
    #[test]
    fn any_arguments_give_a_command_or_a_one_line_error(
        args in proptest::collection::vec(prop_oneof![
            3 => prop_oneof![Just("point"), Just("curve"), Just("--eta"), Just("--amplitude-mm"),
                             Just("--freq-hz"), Just("--mass-g"), Just("--stiffness-mnm"),
                             Just("--f-min-hz"), Just("--f-max-hz"), Just("--points"),
                             Just("--check"), Just("0.1"), Just("12"), Just("NaN"), Just("-3"),
                             Just("1e308"), Just("--mu=2")].prop_map(String::from),
            1 => any::<String>(),
        ], 0..10),
    ) {
        match cli::parse(&args) {
            Ok(cli::Command::Point { bot, .. }) | Ok(cli::Command::Curve { bot, .. }) => {
                prop_assert!(bot.validate().is_ok());
            }
            Ok(cli::Command::Help) => {}
            Err(e) => {
                let msg = e.to_string();
                prop_assert!(!msg.contains('\n') && msg.len() < 400, "{}", msg);
            }
        }
    }
}
