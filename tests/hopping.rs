//! Hopping: the hybrid model's orbits with flight phases (docs/MODEL.md, "Hopping: the
//! hybrid model") against an independent event-located integration, joining the contact
//! branch at the contact limit, converging with the integrator's tolerance, and in the
//! CLI's output.

mod common;

use bristlebot::model::groups::Groups;
use bristlebot::orbit::collocation::periodic_orbit;
use bristlebot::orbit::contact_limit::{contact_limit, ETA_TOLERANCE};
use bristlebot::orbit::hybrid::flow::DEFAULT_TOLERANCE;
use bristlebot::orbit::hybrid::{
    attractor_of, default_flow, hybrid_attractor, HybridError, HybridFlow, HybridOrbit, Phase,
    Regime,
};
use bristlebot::report::hopping::complete_hopping;
use bristlebot::report::point::{evaluate_point, FullStatus};
use bristlebot::{Amplitude, BotParams, Drive};
use common::stdout as cli;
use serde_json::Value;

/// Reference values from `tests/reference/hopping_scipy.py` (SciPy DOP853 at rtol 1e-12
/// with event location for lift-off and touchdown, the flight integrated numerically,
/// fsolve on the m-period stroboscopic map), committed as that script's output: CI does
/// not run Python.
const SCIPY: &str = include_str!("reference/hopping_scipy.json");

/// Agreement in mean_w, relative to max(|mean_w|, 1e-3), and in the flight fraction,
/// absolute. The crate's DOP853 at its default tolerance is within 3e-11 relative of its
/// own converged value (the tolerance study below) and agrees with SciPy's DOP853 at rtol
/// 1e-12 to 3e-11 on every case (measured); both locate the switches to rounding, so 1e-9
/// leaves thirty-fold margin while meeting the 1e-8 accuracy target and catching any
/// modelling slip (a wrong saltation, a lost centripetal term, a touchdown velocity not
/// carried over change these numbers at the 1e-2 level).
const MEAN_W_TOLERANCE: f64 = 1e-9;
/// See [`MEAN_W_TOLERANCE`].
const FLIGHT_FRACTION_TOLERANCE: f64 = 1e-9;

/// A reference case's state (theta, p, w) at tau = 0, each component through `each`.
fn y0_of(case: &Value, each: impl Fn(f64) -> f64) -> [f64; 3] {
    let y: Vec<f64> = (case["y0"].as_array().unwrap().iter())
        .map(|v| each(v.as_f64().unwrap()))
        .collect();
    [y[0], y[1], y[2]]
}

fn bot_of(args: &[Value]) -> (BotParams, f64, f64) {
    let a: Vec<f64> = args.iter().map(|v| v.as_f64().unwrap()).collect();
    (
        BotParams::from_ui(a[0], a[1], a[2], a[3], a[4], a[5]).unwrap(),
        a[6],
        a[7],
    )
}

/// Every reference case (four bots, eta 0.5 to 1.5, periods 1 and 2, one and two
/// lift-offs a period): the hybrid model's motion from the reference's state at tau = 0,
/// rounded to three digits (the orbit is then the crate's own fixed point), has the
/// reference's period, mean_w, flight fraction and stability (largest Floquet
/// multiplier); and the CLI's path (the point report says `contact_lost`, then
/// [`complete_hopping`] from the contact-lost collocation orbit) reports a hopping
/// motion. Hopping orbits can coexist: at 10 Hz and eta 0.5 the CLI's start for the
/// mu = 1 s/m bot reaches a second period-1 orbit (mean_w 0.043 against the reference's
/// 0.111; stable by its multipliers, not checked against SciPy), so which orbit the
/// CLI's start reaches is not part of this comparison (the test prints where it differs).
#[test]
fn hopping_orbits_agree_with_an_event_located_scipy_integration() {
    let cases: Value = serde_json::from_str(SCIPY).unwrap();
    let cases = cases.as_object().unwrap();
    assert!(cases.len() >= 8, "{} cases", cases.len());
    let round3 = |v: f64| format!("{v:.2e}").parse::<f64>().unwrap();
    for (name, case) in cases {
        let (bot, f_hz, eta) = bot_of(case["args"].as_array().unwrap());
        let g = Groups::new(&bot, f_hz, eta);
        let y0 = y0_of(case, round3);
        let orbit = match hybrid_attractor(&g, Some(y0)) {
            // The reference integrates past the model's geometry (alpha + phi >= 90 deg,
            // the body at the shaker): no motion to compare, the crate names it.
            Err(HybridError::BristleReachesShaker { angle_deg }) => {
                println!("{name}: the bristle reaches {angle_deg:.1} deg, no motion");
                assert!(angle_deg >= 90.0);
                continue;
            }
            other => other.unwrap(),
        };
        assert_eq!(orbit.regime, Regime::Hopping, "{name}: {orbit:?}");
        let want_m = case["period_multiple"].as_u64().unwrap() as usize;
        assert_eq!(orbit.period_multiple, Some(want_m), "{name}");
        let (w, want_w) = (orbit.mean_w, case["mean_w"].as_f64().unwrap());
        let rel = (w - want_w).abs() / want_w.abs().max(1e-3);
        println!(
            "{name}: mean_w {rel:e} relative, flight fraction {:e}",
            (orbit.flight_fraction - case["flight_fraction"].as_f64().unwrap()).abs()
        );
        assert!(
            rel < MEAN_W_TOLERANCE,
            "{name}: mean_w {w} vs {want_w} ({rel:e})"
        );
        let (ff, want_ff) = (
            orbit.flight_fraction,
            case["flight_fraction"].as_f64().unwrap(),
        );
        assert!(
            (ff - want_ff).abs() < FLIGHT_FRACTION_TOLERANCE,
            "{name}: flight fraction {ff} vs {want_ff}"
        );
        // Stability: SciPy's from central differences of its map (step 1e-6, so good to
        // about 1e-5), the crate's from the variational equations with the saltation terms.
        let (rho, want_rho) = (
            orbit.floquet_max.unwrap(),
            case["floquet_max"].as_f64().unwrap(),
        );
        assert!(
            (rho - want_rho).abs() < 1e-4,
            "{name}: floquet_max {rho} vs {want_rho}"
        );

        let drive = Drive {
            freq_hz: f_hz,
            amplitude: Amplitude::Eta(eta),
        };
        let (mut report, _) = evaluate_point(&bot, &drive, None).unwrap();
        assert_eq!(report.full.status, FullStatus::ContactLost, "{name}");
        assert!(report.full.mean_w.is_none());
        complete_hopping(&mut report, &bot, None);
        let h = &report.full.hybrid;
        assert_eq!(h.regime, Some(Regime::Hopping), "{name}: {h:?}");
        let (w, ff) = (h.regime_mean_w.unwrap(), h.flight_fraction.unwrap());
        assert!(ff > 0.0 && ff < 1.0, "{name}: {ff}");
        if (w - want_w).abs() > MEAN_W_TOLERANCE * want_w.abs().max(1e-3) {
            println!("{name}: the CLI's start reaches a coexisting orbit, mean_w {w}");
        }
        // The mm/s figure is the same mean in physical units.
        let scale = bristlebot::model::velocity_scale_mm_s(&bot, f_hz);
        let v = h.regime_mean_velocity_mm_s.unwrap();
        assert!((v - w * scale).abs() <= 1e-12 * v.abs().max(1e-12));
    }
}

/// The hopping branch joins the contact branch continuously where n_min reaches 0: at
/// eta_c (1 -+ d) the contact orbit's mean_w (collocation, below) and the hopping
/// motion's (above) differ by an amount that falls with d (at least fivefold per tenfold
/// smaller d, from d = 1e-2 to 1e-4, as a continuous branch with a finite slope must, a
/// jump would not, to below 1% at d = 1e-4); and
/// just below eta_c the hybrid model's own motion is the contact orbit (no flight, the
/// same mean_w to 1e-7 relative).
#[test]
fn the_hopping_branch_joins_the_contact_branch_at_the_contact_limit() {
    for (bot, f_hz) in [
        (
            BotParams::from_ui(10.5, 8.0, 1.0, 3.5, 35.2, 9.81).unwrap(),
            15.0,
        ),
        (
            BotParams::from_ui(10.5, 6.0, 1.0, 6.0, 35.2, 9.81).unwrap(),
            20.0,
        ),
    ] {
        let g = Groups::new(&bot, f_hz, 0.1);
        let eta_c = contact_limit(&g, ETA_TOLERANCE).unwrap().eta_max.unwrap();
        let mut jumps = Vec::new();
        for d in [1e-2, 1e-3, 1e-4] {
            let below = g.with_eta(eta_c * (1.0 - d));
            let above = g.with_eta(eta_c * (1.0 + d));
            let contact = periodic_orbit(&below, None).unwrap();
            let hybrid_below = hybrid_attractor(&below, None).unwrap();
            assert_eq!(hybrid_below.regime, Regime::Contact, "f {f_hz}, d {d}");
            assert_eq!(hybrid_below.flight_fraction, 0.0);
            let rel = (hybrid_below.mean_w - contact.mean_w).abs() / contact.mean_w.abs();
            assert!(
                rel < 1e-7,
                "f {f_hz} d {d}: hybrid in contact off by {rel:e}"
            );
            let start = [contact.theta[0], contact.p[0], contact.w[0]];
            let hop = hybrid_attractor(&above, Some(start)).unwrap();
            assert_eq!(hop.regime, Regime::Hopping, "f {f_hz}, d {d}: {hop:?}");
            assert!(hop.flight_fraction > 0.0 && hop.flight_fraction < 0.2);
            jumps.push((hop.mean_w - contact.mean_w).abs() / contact.mean_w.abs());
        }
        println!("f {f_hz} Hz, eta_c {eta_c}: relative jumps {jumps:?}");
        assert!(jumps[1] < 0.2 * jumps[0], "f {f_hz}: jumps {jumps:?}");
        assert!(jumps[2] < 0.2 * jumps[1], "f {f_hz}: jumps {jumps:?}");
        assert!(jumps[2] < 1e-2, "f {f_hz}: jumps {jumps:?}");
    }
}

/// Agreement between the motion at the default tolerance and at one a hundred times
/// tighter, relative in mean_w and absolute in the flight fraction: the tolerance study
/// behind [`DEFAULT_TOLERANCE`] (docs/MODEL.md). DOP853's global error scales about
/// linearly with the tolerance, so the difference measures the default's own error; the
/// target is mean_w within 1e-8 of the converged value, and 1e-9 keeps a decade of margin.
const TOLERANCE_STUDY: f64 = 1e-9;

/// Tolerance study on every reference case: the motion from the reference's state at the
/// default tolerance, at 100 times looser and at 100 times tighter. The tightest is the
/// converged value: the default is within [`TOLERANCE_STUDY`] of it, and the looser one's
/// difference is larger (the error falls with the tolerance).
#[test]
fn the_motion_converges_as_the_tolerance_tightens() {
    let cases: Value = serde_json::from_str(SCIPY).unwrap();
    for (name, case) in cases.as_object().unwrap() {
        let (bot, f_hz, eta) = bot_of(case["args"].as_array().unwrap());
        let y0 = y0_of(case, |v| v);
        let (flow, _) = default_flow(&Groups::new(&bot, f_hz, eta)).unwrap();
        let at = |tolerance: f64| attractor_of(&HybridFlow::new(flow.model, tolerance), y0);
        let (Ok(loose), Ok(default), Ok(tight)) = (
            at(1e4 * DEFAULT_TOLERANCE),
            at(DEFAULT_TOLERANCE),
            at(0.01 * DEFAULT_TOLERANCE),
        ) else {
            // Past the geometry: no motion at any tolerance (see the reference test).
            continue;
        };
        assert_eq!(default.period_multiple, tight.period_multiple, "{name}");
        let rel = |o: &HybridOrbit| (o.mean_w - tight.mean_w).abs() / tight.mean_w.abs();
        let dff = (default.flight_fraction - tight.flight_fraction).abs();
        println!(
            "{name}: mean_w {:e} (loose {:e}) relative, flight fraction {dff:e}",
            rel(&default),
            rel(&loose)
        );
        assert!(
            rel(&default) < TOLERANCE_STUDY && dff < TOLERANCE_STUDY,
            "{name}"
        );
        // The looser tolerance is further off, unless both are at the level of Newton's
        // tolerance on the fixed point (1e-10 of the state), which moves mean_w as much.
        assert!(rel(&loose) > rel(&default) || rel(&loose) < 1e-10, "{name}");
    }
}

/// The trajectory for drawing covers the period, starts and ends on the orbit's state,
/// and has flight samples with n = 0 and q < 0 (the bot above the shaker) between a
/// lift-off and a touchdown.
#[test]
fn the_trajectory_shows_the_flight() {
    let bot = BotParams::from_ui(10.5, 8.0, 1.0, 3.5, 35.2, 9.81).unwrap();
    let g = Groups::new(&bot, 15.0, 1.0);
    let orbit = hybrid_attractor(&g, None).unwrap();
    let samples = orbit.trajectory().unwrap();
    let (first, last) = (samples[0], samples[samples.len() - 1]);
    assert_eq!(first.tau, 0.0);
    assert!((last.tau - std::f64::consts::TAU).abs() < 1e-12);
    for i in 0..3 {
        assert!((last.state[i] - first.state[i]).abs() < 1e-8 * (1.0 + first.state[i].abs()));
    }
    let flying: Vec<_> = samples
        .iter()
        .filter(|s| s.phase == Phase::Flight)
        .collect();
    assert!(flying.len() > 10);
    assert!(flying.iter().all(|s| s.n == 0.0 && s.state[0] <= 0.0));
    let m = bristlebot::model::Model::new(&g);
    let highest = flying
        .iter()
        .map(|s| bristlebot::orbit::hybrid::attachment_height(&m, &s.state))
        .fold(0.0_f64, f64::max);
    assert!(highest > g.alpha.cos(), "{highest}");
}

/// A violent irregular motion (M 10.5 g, L 10 mm, mu 0.3 s/m, k 2 mN·m, alpha 35.2 deg at
/// 10 Hz and eta = 2) bends the bristle far past 90 deg over the periods it would be
/// measured on: the body would reach the shaker, so it is named, not reported.
#[test]
fn an_irregular_motion_past_the_geometry_is_named() {
    let bot = BotParams::from_ui(10.5, 10.0, 0.3, 2.0, 35.2, 9.81).unwrap();
    let (flow, theta_e) = default_flow(&Groups::new(&bot, 10.0, 2.0)).unwrap();
    match attractor_of(&flow, [theta_e, 0.0, 0.0]) {
        Err(HybridError::BristleReachesShaker { angle_deg }) => assert!(angle_deg >= 90.0),
        other => panic!("{other:?}"),
    }
}

const HOPPING_BOT: [&str; 10] = [
    "--mass-g",
    "10.5",
    "--length-mm",
    "8",
    "--mu",
    "1",
    "--stiffness-mnm",
    "3.5",
    "--alpha-deg",
    "35.2",
];

/// `point` keeps `contact_lost` with null mean_w and adds the regime, its mean velocity
/// and flight fraction; an in-contact point says `contact` with its own mean_w.
#[test]
fn point_json_reports_the_regime() {
    let mut args = vec!["point", "--freq-hz", "15", "--eta", "1"];
    args.extend(HOPPING_BOT);
    let v: Value = serde_json::from_str(&cli(&args)).unwrap();
    let full = &v["full"];
    assert_eq!(full["status"], "contact_lost");
    assert!(full["mean_w"].is_null());
    assert_eq!(full["regime"], "hopping");
    assert_eq!(full["period_multiple"], 1);
    let ff = full["flight_fraction"].as_f64().unwrap();
    assert!(ff > 0.3 && ff < 0.6, "{ff}");
    assert!(full["regime_mean_w"].as_f64().unwrap() < 0.0);
    assert!(full["regime_mean_velocity_mm_s"].as_f64().unwrap() < 0.0);

    let mut args = vec!["point", "--freq-hz", "15", "--eta", "0.05"];
    args.extend(HOPPING_BOT);
    let v: Value = serde_json::from_str(&cli(&args)).unwrap();
    assert_eq!(v["full"]["status"], "ok");
    assert_eq!(v["full"]["regime"], "contact");
    assert_eq!(v["full"]["flight_fraction"], 0.0);
    assert_eq!(v["full"]["regime_mean_w"], v["full"]["mean_w"]);
}

/// `curve` appends the regime's columns to the header and to every row: `contact` with
/// mean_w repeated where the orbit keeps contact, `hopping` with its own mean where it
/// does not.
#[test]
fn curve_csv_appends_the_regime_columns() {
    let mut args = vec![
        "curve",
        "--f-min-hz",
        "14",
        "--f-max-hz",
        "16",
        "--points",
        "3",
        "--eta",
        "1",
    ];
    args.extend(HOPPING_BOT);
    let text = cli(&args);
    let mut lines = text.lines();
    let header: Vec<_> = lines.next().unwrap().split(',').collect();
    assert_eq!(
        header[header.len() - 5..],
        [
            "regime",
            "flight_fraction",
            "period_multiple",
            "regime_mean_w",
            "regime_mean_velocity_mm_s"
        ]
    );
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    for line in lines {
        let cells: Vec<_> = line.split(',').collect();
        assert_eq!(cells.len(), header.len());
        assert_eq!(cells[col("status")], "contact_lost", "{line}");
        assert_eq!(cells[col("regime")], "hopping", "{line}");
        assert!(cells[col("mean_w")].is_empty());
        let w: f64 = cells[col("regime_mean_w")].parse().unwrap();
        assert!(w.is_finite());
    }
}

/// `point --all-orbits` lists the hybrid model's coexisting stable motions as it lists
/// orbits in contact: for the mu = 1 s/m bot at 10 Hz and eta 0.5 the point's own motion
/// (mean_w 0.043) and a second period-1 orbit, the SciPy reference's (mean_w to
/// [`MEAN_W_TOLERANCE`], its flight fraction and Floquet multiplier as in the reference
/// test); at 15 Hz and eta 1.5 the period-2 orbit once, not once per phase.
#[test]
fn all_orbits_lists_the_coexisting_hopping_motions() {
    let cases: Value = serde_json::from_str(SCIPY).unwrap();
    let hopping = |args: &[&str]| -> Vec<Value> {
        let mut full = vec!["point", "--mu", "1", "--all-orbits"];
        full.extend_from_slice(args);
        let json: Value = serde_json::from_str(&cli(&full)).unwrap();
        (json["orbits"].as_array().unwrap().iter())
            .filter(|o| o["regime"] == "hopping")
            .cloned()
            .collect()
    };
    let two = hopping(&["--freq-hz", "10", "--eta", "0.5"]);
    assert_eq!(two.len(), 2, "{two:?}");
    assert!(two
        .iter()
        .all(|o| o["stable"] == true && o["period_multiple"] == 1));
    let reference = &cases["mu1_10hz_eta05"];
    let want_w = reference["mean_w"].as_f64().unwrap();
    let near = |o: &&Value| {
        (o["mean_w"].as_f64().unwrap() - want_w).abs() < MEAN_W_TOLERANCE * want_w.abs()
    };
    let found = two.iter().find(near).expect("the reference's orbit");
    let want_ff = reference["flight_fraction"].as_f64().unwrap();
    assert!(
        (found["flight_fraction"].as_f64().unwrap() - want_ff).abs() < FLIGHT_FRACTION_TOLERANCE
    );
    let other = two.iter().find(|o| !near(o)).expect("a second motion");
    assert!(
        (other["mean_w"].as_f64().unwrap() - want_w).abs() > 0.01,
        "{other}"
    );

    let period_two = hopping(&["--freq-hz", "15", "--eta", "1.5"]);
    assert_eq!(period_two.len(), 1, "{period_two:?}");
    let want_w = cases["mu1_15hz_eta15_period2"]["mean_w"].as_f64().unwrap();
    let w = period_two[0]["mean_w"].as_f64().unwrap();
    assert_eq!(period_two[0]["period_multiple"], 2);
    assert!(
        (w - want_w).abs() < MEAN_W_TOLERANCE * want_w.abs(),
        "{w} vs {want_w}"
    );
}
