//! The full model's own inversion frequencies and the target solver, against references
//! computed here by other means: RK4 shooting (`orbit::shooting`, a time integration, not
//! harmonic balance) with bisection on the sign of its `<w>`, and pointwise collocation
//! solves at the target.

mod common;

use bristlebot::model::groups::Groups;
use bristlebot::model::params::BotUi;
use bristlebot::orbit::shooting::{periodic_orbit_shooting, periodic_orbit_shooting_continued};
use bristlebot::report::design::{
    solve_design, DesignError, DesignParameter, DesignRequest, TARGET_TOLERANCE_HZ,
};
use bristlebot::report::inversion::{bracketing_grid, full_inversion, Outcome, BRACKETING_POINTS};
use bristlebot::report::point::evaluate_point;
use bristlebot::{Amplitude, BotParams, Drive};
use common::{json, run};

/// RK4 steps per period of the reference: h = 2 pi / 20 000 = 3e-4, RK4's error (h⁴ ~
/// 1e-14) far below the `<w>` differences (above 1e-9) the bisection resolves.
const REFERENCE_STEPS: usize = 20_000;

/// The accuracy promised for each crossing: 1e-6 relative.
const CROSSING_ACCURACY: f64 = 1e-6;

/// Width of the reference bisection: 1e-8 relative, a hundredth of [`CROSSING_ACCURACY`].
const REFERENCE_WIDTH: f64 = 1e-8;

/// Bots in UI units (M g, L mm, mu s/m, k mN·m, alpha deg): the paper's prototype and four
/// made up here (heavier and longer, light and steep, stiff, short and flat), each with one
/// crossing in 1 to 60 Hz that keeps contact up to eta = 0.3.
const BOTS: [[f64; 5]; 5] = [
    [10.5, 8.0, 5.0, 3.5, 35.2],
    [20.0, 12.0, 3.0, 8.0, 25.0],
    [5.0, 5.0, 10.0, 1.2, 45.0],
    [15.0, 10.0, 2.0, 20.0, 30.0],
    [8.0, 6.0, 4.0, 2.5, 20.0],
];

fn ui(b: [f64; 5]) -> BotUi {
    BotUi {
        mass_g: b[0],
        length_mm: b[1],
        mu: b[2],
        stiffness_mnm: b[3],
        alpha_deg: b[4],
        gravity: 9.81,
        friction_limit: bristlebot::model::params::ABSENT,
    }
}

fn bot(b: [f64; 5]) -> BotParams {
    BotParams::from_ui_values(&ui(b)).expect("a valid bot")
}

/// `<w>` at f by RK4 shooting (continued in eta when the linear guess is too far).
fn shooting_mean_w(bot: &BotParams, f_hz: f64, eta: f64) -> f64 {
    let g = Groups::new(bot, f_hz, eta);
    periodic_orbit_shooting(&g, REFERENCE_STEPS)
        .or_else(|_| periodic_orbit_shooting_continued(&g, REFERENCE_STEPS))
        .map(|o| o.mean_w)
        .unwrap_or_else(|e| panic!("shooting at {f_hz} Hz, eta {eta}: {e}"))
}

/// The reference crossing next to `f_hz`: a bracket of ±1e-4 relative about it (both ends
/// shot, opposite signs required), bisected on the sign of the shooting `<w>` to
/// [`REFERENCE_WIDTH`].
fn reference_crossing(bot: &BotParams, f_hz: f64, eta: f64) -> f64 {
    let (mut lo, mut hi) = (f_hz * (1.0 - 1e-4), f_hz * (1.0 + 1e-4));
    let w_lo = shooting_mean_w(bot, lo, eta);
    let w_hi = shooting_mean_w(bot, hi, eta);
    assert!(
        w_lo * w_hi < 0.0,
        "no sign change about {f_hz} Hz: {w_lo}, {w_hi}"
    );
    while hi - lo > REFERENCE_WIDTH * f_hz {
        let mid = 0.5 * (lo + hi);
        if shooting_mean_w(bot, mid, eta).signum() == w_lo.signum() {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn crossings_match_an_independent_shooting_reference_up_to_eta_0_3() {
    // Each bot's three amplitudes in a thread of their own (the shooting reference is
    // the slow part): a failed check panics its thread, and the scope with it.
    std::thread::scope(|scope| {
        for b in BOTS {
            scope.spawn(move || crossings_match_the_shooting_reference(b));
        }
    });
}

/// The full model's crossing of bot `b` at eta 0.1, 0.2 and 0.3 against the shooting
/// reference, and the sign change of the shooting's `<w>` about it.
fn crossings_match_the_shooting_reference(b: [f64; 5]) {
    let bot = bot(b);
    for eta in [0.1, 0.2, 0.3] {
        let amplitude = Amplitude::Eta(eta);
        let grid = bracketing_grid(&bot, amplitude, (1.0, 60.0), BRACKETING_POINTS);
        let report = full_inversion(&bot, amplitude, grid).expect("valid input");
        assert_eq!(report.crossings_hz.len(), 1, "{b:?} eta {eta}: {report:?}");
        let f = report.crossings_hz[0];
        let reference = reference_crossing(&bot, f, eta);
        assert!(
            (f - reference).abs() <= CROSSING_ACCURACY * reference,
            "{b:?} eta {eta}: {f} Hz against the shooting reference {reference} Hz"
        );
        // And as promised: <w> changes sign within ±1e-6 of it.
        let below = shooting_mean_w(&bot, f * (1.0 - CROSSING_ACCURACY), eta);
        let above = shooting_mean_w(&bot, f * (1.0 + CROSSING_ACCURACY), eta);
        assert!(below * above < 0.0, "{b:?} eta {eta}: {below}, {above}");
    }
}

#[test]
fn the_prototype_crosses_at_14_53_hz_at_eta_0_3_between_the_closed_forms() {
    // At eta = 0.3 the prototype's full model crosses at about 14.53 Hz, while
    // the paper says 14.06 Hz and the loaded linearisation 14.74 Hz (eta -> 0 limits).
    let bot = BotParams::default();
    let amplitude = Amplitude::Eta(0.3);
    let grid = bracketing_grid(&bot, amplitude, (1.0, 60.0), BRACKETING_POINTS);
    let report = full_inversion(&bot, amplitude, grid).expect("valid input");
    let first = report.first_crossing_hz.expect("a crossing");
    assert!((first - 14.53).abs() < 0.005, "{first}");
    assert!(report.f_inv_hz < first && first < report.f_inv_loaded_hz);
}

#[test]
fn a_sign_change_inside_contact_loss_is_an_interruption_not_a_crossing() {
    // L = 6.817 mm at eta = 0.3: the curve is forward below 14.4 Hz and backward above
    // 17.4 Hz, and loses contact in between (`bristlebot curve` shows the gap).
    let mut b = BOTS[0];
    b[1] = 6.817;
    let bot = bot(b);
    let amplitude = Amplitude::Eta(0.3);
    let grid = bracketing_grid(&bot, amplitude, (1.0, 60.0), BRACKETING_POINTS);
    let report = full_inversion(&bot, amplitude, grid).expect("valid input");
    assert!(report.crossings_hz.is_empty(), "{report:?}");
    assert!(report.outcomes.iter().any(|o| matches!(
        o,
        Outcome::Interrupted { from_hz, to_hz, status, .. }
            if *from_hz < 15.0 && *to_hz > 17.0 && status.as_str() == "contact_lost"
    )));
}

/// The full model's `<w>` at `f_hz` for `ui` (pointwise collocation from no guess).
fn mean_w(ui: &BotUi, f_hz: f64, amplitude: Amplitude) -> f64 {
    let bot = BotParams::from_ui_values(ui).expect("a valid bot");
    let (report, _) = evaluate_point(
        &bot,
        &Drive {
            freq_hz: f_hz,
            amplitude,
        },
        None,
    )
    .expect("valid");
    report
        .full
        .mean_w
        .unwrap_or_else(|| panic!("no orbit in contact at {f_hz} Hz: {:?}", report.full))
}

#[test]
fn design_round_trips_for_each_parameter() {
    // Solve, then the full model's <w> (solved pointwise, from no guess) changes sign
    // within TARGET_TOLERANCE_HZ of the target, and the paper's closed form gives the
    // target back through f_inv.
    let cases = [
        (DesignParameter::Stiffness, 18.0, 0.3),
        (DesignParameter::Angle, 18.0, 0.3),
        (DesignParameter::Length, 18.0, 0.1),
        (DesignParameter::Mass, 16.0, 0.3),
    ];
    for (parameter, target_hz, eta) in cases {
        let amplitude = Amplitude::Eta(eta);
        let request = DesignRequest {
            bot: ui(BOTS[0]),
            amplitude,
            parameter,
            target_hz,
            f_min_hz: 1.0,
            f_max_hz: 60.0,
        };
        let design = solve_design(&request, &mut |_| {}).unwrap_or_else(|e| panic!("{e}"));
        assert!(
            (design.crossing_hz - target_hz).abs() <= TARGET_TOLERANCE_HZ,
            "{design:?}"
        );
        let solved = parameter.with(&request.bot, design.value);
        let below = mean_w(&solved, target_hz - TARGET_TOLERANCE_HZ, amplitude);
        let above = mean_w(&solved, target_hz + TARGET_TOLERANCE_HZ, amplitude);
        assert!(below * above < 0.0, "{parameter:?}: {below}, {above}");
        let paper = design.paper_value.expect("the paper's formula reaches it");
        let paper_bot = BotParams::from_ui_values(&parameter.with(&request.bot, paper));
        if let Ok(paper_bot) = paper_bot {
            let f = bristlebot::model::asymptotic::inversion_frequency(&paper_bot);
            assert!(
                (f - target_hz).abs() < 1e-9 * target_hz,
                "{parameter:?}: {f}"
            );
        }
        let loaded = design.loaded_value.expect("the loaded formula reaches it");
        let loaded_bot = BotParams::from_ui_values(&parameter.with(&request.bot, loaded)).unwrap();
        let f = bristlebot::model::loaded::inversion_frequency_loaded(&loaded_bot).unwrap();
        assert!(
            (f - target_hz).abs() < 1e-6 * target_hz,
            "{parameter:?}: {f}"
        );
    }
}

/// Every solution: the prototype at eta 0.1 crosses zero at 50 Hz for two stiffnesses,
/// a soft one whose bristles lie nearly flat under the weight (about 0.97 mN·m, alpha +
/// phi about 83 deg) and a stiff one (about 44 mN·m). An independent scan of `<w>`(50 Hz)
/// over the whole valid interval of k (200 values evenly in ln k, each orbit solved
/// pointwise from no guess) changes sign exactly twice; the design lists one solution in
/// each bracket of that scan, the soft one warned as degenerate, and answers the stiff
/// one, which has no warning.
#[test]
fn design_lists_every_stiffness_that_crosses_at_the_target_with_its_caveats() {
    let (target_hz, amplitude) = (50.0, Amplitude::Eta(0.1));
    let request = DesignRequest {
        bot: ui(BOTS[0]),
        amplitude,
        parameter: DesignParameter::Stiffness,
        target_hz,
        f_min_hz: 1.0,
        f_max_hz: 60.0,
    };
    let design = solve_design(&request, &mut |_| {}).unwrap_or_else(|e| panic!("{e}"));
    let ((lo, hi), _) = DesignParameter::Stiffness
        .valid_interval(&request.bot)
        .expect("valid values");
    // Next to the collapse limit the bristle tips past 90 deg: no orbit there (None).
    let n = 200;
    let scan: Vec<(f64, Option<f64>)> = (0..n)
        .map(|i| {
            let k = (lo.ln() + (hi.ln() - lo.ln()) * i as f64 / (n - 1) as f64).exp();
            let bot = BotParams::from_ui_values(&DesignParameter::Stiffness.with(&request.bot, k));
            let drive = Drive {
                freq_hz: target_hz,
                amplitude,
            };
            let w = bot
                .ok()
                .and_then(|bot| evaluate_point(&bot, &drive, None).ok());
            (k, w.and_then(|(report, _)| report.full.mean_w))
        })
        .collect();
    assert!(scan.iter().filter(|p| p.1.is_some()).count() > n / 2);
    let brackets: Vec<(f64, f64)> = scan
        .windows(2)
        .filter_map(|w| match (w[0], w[1]) {
            ((ka, Some(a)), (kb, Some(b))) if a.signum() != b.signum() => Some((ka, kb)),
            _ => None,
        })
        .collect();
    assert_eq!(brackets.len(), 2, "{brackets:?}");
    assert_eq!(design.solutions.len(), 2, "{:?}", design.solutions);
    assert!(design.rejected.is_empty(), "{:?}", design.rejected);
    for (s, (a, b)) in design.solutions.iter().zip(&brackets) {
        assert!(
            s.value >= *a && s.value <= *b,
            "{} not in {a}..{b}",
            s.value
        );
        assert!((s.crossing_hz - target_hz).abs() <= TARGET_TOLERANCE_HZ);
    }
    let (soft, stiff) = (&design.solutions[0], &design.solutions[1]);
    assert!(soft.loaded_angle_deg > 80.0, "{soft:?}");
    assert!(
        soft.warnings.iter().any(|w| w.contains("nearly flat")),
        "{soft:?}"
    );
    assert!(stiff.warnings.is_empty(), "{stiff:?}");
    assert_eq!(
        design.value, stiff.value,
        "the answer is the solution without warnings"
    );
}

#[test]
fn unreachable_targets_give_the_typed_error_with_the_reachable_interval() {
    // alpha is at least 0.5 deg, where the prototype's first crossing is at about 10 Hz
    // (f_inv,loaded grows like 1/cos(alpha_e) with alpha); towards steep bristles the
    // range ends where they collapse, M g L = k (pi/2 - alpha) at alpha = 76.5 deg. A
    // first crossing at 5 Hz is out of reach.
    let request = DesignRequest {
        bot: ui(BOTS[0]),
        amplitude: Amplitude::Eta(0.1),
        parameter: DesignParameter::Angle,
        target_hz: 5.0,
        f_min_hz: 1.0,
        f_max_hz: 60.0,
    };
    match solve_design(&request, &mut |_| {}) {
        Err(DesignError::Unreachable {
            parameter,
            searched,
            reachable_hz,
            collapse_limit,
            ..
        }) => {
            assert_eq!(parameter, DesignParameter::Angle);
            let limit = collapse_limit.expect("collapse bounds alpha from above");
            assert!((limit - 76.5).abs() < 0.05, "{limit}");
            assert_eq!(searched.0.min(searched.1), 0.5, "{searched:?}");
            // The lowest reachable crossing is the flattest bot's, above the target.
            let lowest = [reachable_hz.0, reachable_hz.1]
                .into_iter()
                .flatten()
                .fold(f64::INFINITY, f64::min);
            assert!(lowest > 5.0 && lowest < 12.0, "{reachable_hz:?}");
        }
        other => panic!("expected Unreachable, got {other:?}"),
    }
    // Short bristles at eta = 0.3 lose contact at 18 Hz before the crossing gets there.
    let request = DesignRequest {
        parameter: DesignParameter::Length,
        target_hz: 18.0,
        amplitude: Amplitude::Eta(0.3),
        ..request
    };
    let err = solve_design(&request, &mut |_| {}).expect_err("out of reach");
    assert!(matches!(err, DesignError::Unreachable { .. }), "{err:?}");
    let text = err.to_string();
    assert!(
        text.contains("loses contact") && !text.contains('\n'),
        "{text}"
    );
}

#[test]
fn cli_inversion_prints_the_crossings_and_both_closed_forms() {
    let v = json(&["inversion", "--eta", "0.3"]);
    let crossings = v["crossings_hz"].as_array().expect("a list");
    assert_eq!(crossings.len(), 1, "{v}");
    // The same number as the library's (tests above): 14.53 Hz, to 1e-12 relative.
    let bot = BotParams::default();
    let amplitude = Amplitude::Eta(0.3);
    let grid = bracketing_grid(&bot, amplitude, (1.0, 60.0), BRACKETING_POINTS);
    let lib = full_inversion(&bot, amplitude, grid).expect("valid");
    let f = crossings[0].as_f64().expect("a number");
    assert!((f - lib.crossings_hz[0]).abs() <= 1e-12 * f);
    assert!((v["f_inv_hz"].as_f64().unwrap_or(0.0) - 14.0563).abs() < 1e-4);
    assert!((v["f_inv_loaded_hz"].as_f64().unwrap_or(0.0) - 14.7415).abs() < 1e-4);
    // A held A: eta grows as f², the range ends where it leaves [-5, 5].
    let v = json(&[
        "inversion",
        "--amplitude-mm",
        "0.2",
        "--f-min-hz",
        "5",
        "--f-max-hz",
        "30",
    ]);
    assert!(v["crossings_hz"].is_array(), "{v}");
}

#[test]
fn cli_design_round_trips_through_point() {
    let v = json(&[
        "design",
        "--target-f-inv-hz",
        "18",
        "--solve-for",
        "stiffness-mnm",
        "--eta",
        "0.3",
    ]);
    let k = v["value"].as_f64().expect("value");
    assert!((v["crossing_hz"].as_f64().unwrap_or(0.0) - 18.0).abs() <= TARGET_TOLERANCE_HZ);
    assert!(
        v["paper_value"].is_f64() && v["loaded_value"].is_f64(),
        "{v}"
    );
    // Checked by the CLI's own `point`: <w> changes sign within 1e-4 Hz of the target.
    let k_text = format!("{k}");
    let w_at = |f: f64| {
        let f_text = format!("{f}");
        let p = json(&[
            "point",
            "--stiffness-mnm",
            &k_text,
            "--freq-hz",
            &f_text,
            "--eta",
            "0.3",
        ]);
        p["full"]["mean_w"].as_f64().expect("in contact")
    };
    assert!(w_at(18.0 - 1e-4) * w_at(18.0 + 1e-4) < 0.0);
}

#[test]
fn cli_design_out_of_reach_exits_2_with_one_line() {
    let out = run(&[
        "design",
        "--target-f-inv-hz",
        "5",
        "--solve-for",
        "alpha-deg",
        "--eta",
        "0.1",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains("5 Hz") && err.contains("collapse"), "{err}");
    assert!(out.stdout.is_empty());
    // And bad input: an unknown parameter, a missing target.
    for args in [
        &[
            "design",
            "--target-f-inv-hz",
            "5",
            "--solve-for",
            "mu",
            "--eta",
            "0.1",
        ][..],
        &["design", "--solve-for", "mass-g", "--eta", "0.1"][..],
        &["inversion", "--eta", "0.1", "--freq-hz", "3"][..],
    ] {
        let out = run(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert_eq!(
            String::from_utf8_lossy(&out.stderr)
                .trim_end()
                .lines()
                .count(),
            1
        );
    }
}
