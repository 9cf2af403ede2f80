//! Orbits under the saturated friction law F = -mu_s N tanh(mu dP/dt / mu_s) (docs/MODEL.md,
//! "Friction that saturates") against an independent SciPy computation of the same law, in
//! contact (collocation) and hopping (the hybrid model), through the path the CLI takes.

mod common;

use bristlebot::orbit::hybrid::Regime;
use bristlebot::report::hopping::complete_hopping;
use bristlebot::report::point::{evaluate_point, FullStatus};
use bristlebot::{Amplitude, BotParams, Drive};
use serde_json::Value;

/// Reference values from `tests/reference/friction_limit_scipy.py`: the saturated law
/// written from the model with no code shared with the crate; contact orbits by DOP853
/// (rtol 1e-12) and fsolve on the period map, hopping motions by the event-located
/// hybrid integration of `hopping_scipy.py` with the saturated contact phase, its start
/// found by its own transient from rest (not taken from the crate). Committed as that
/// script's output: CI does not run Python.
const SCIPY: &str = include_str!("reference/friction_limit_scipy.json");

/// Contact orbits: the collocation solution is converged to about 1e-12 and SciPy's
/// DOP853 at rtol 1e-12 and atol 1e-14 is good to about 1e-11 in mean_w; 1e-9 relative
/// (to max(|mean_w|, 1e-3)) leaves two orders of margin, while the difference between the
/// saturated and the paper's law at these points is 1e-1 to 10 relative.
const CONTACT_TOLERANCE: f64 = 1e-9;
/// Hopping motions: the crate's RK4 at its default step carries a global error near 1e-8
/// and up to 4e-7 on fast landings (tests/hopping.rs, where the same tolerance is
/// argued); 1e-6 in mean_w (relative to max(|mean_w|, 1e-3)) and in the flight fraction.
const HOPPING_TOLERANCE: f64 = 1e-6;

fn case_of(case: &Value) -> (BotParams, Drive) {
    let a: Vec<f64> = case["args"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let mut bot = BotParams::from_ui(a[0], a[1], a[2], a[3], a[4], a[5]).unwrap();
    bot.friction_limit = Some(case["friction_limit"].as_f64().unwrap());
    let drive = Drive {
        freq_hz: a[6],
        amplitude: Amplitude::Eta(a[7]),
    };
    (bot, drive)
}

fn relative(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-3)
}

/// Every reference case: in contact, the point's collocation orbit has SciPy's mean_w and
/// n_min; hopping, the point report says contact is lost and the hybrid model's motion
/// (as the CLI completes it) has SciPy's period, mean_w and flight fraction.
#[test]
fn saturated_orbits_agree_with_an_independent_scipy_integration() {
    let cases: Value = serde_json::from_str(SCIPY).unwrap();
    let cases = cases.as_object().unwrap();
    let kinds = |k: &str| cases.values().filter(|c| c["kind"] == k).count();
    assert!(kinds("contact") >= 3 && kinds("hopping") >= 2, "{cases:?}");
    for (name, case) in cases {
        let (bot, drive) = case_of(case);
        let (mut report, _) = evaluate_point(&bot, &drive, None).unwrap();
        let want_w = case["mean_w"].as_f64().unwrap();
        if case["kind"] == "contact" {
            assert_eq!(report.full.status, FullStatus::Ok, "{name}");
            let w = report.full.mean_w.unwrap();
            assert!(
                relative(w, want_w) < CONTACT_TOLERANCE,
                "{name}: mean_w {w} vs {want_w}"
            );
            let (n, want_n) = (report.full.n_min.unwrap(), case["n_min"].as_f64().unwrap());
            assert!(
                (n - want_n).abs() < CONTACT_TOLERANCE,
                "{name}: n_min {n} vs {want_n}"
            );
            // The law matters at these points: the paper's law gives another drift.
            let paper = BotParams {
                friction_limit: None,
                ..bot
            };
            let (paper_report, _) = evaluate_point(&paper, &drive, None).unwrap();
            if let Some(paper_w) = paper_report.full.mean_w {
                assert!(relative(paper_w, want_w) > 1e-2, "{name}: {paper_w}");
            }
        } else {
            assert_eq!(report.full.status, FullStatus::ContactLost, "{name}");
            complete_hopping(&mut report, &bot, None);
            let h = &report.full.hybrid;
            assert_eq!(h.regime, Some(Regime::Hopping), "{name}: {h:?}");
            let want_m = case["period_multiple"].as_u64().unwrap() as usize;
            assert_eq!(h.period_multiple, Some(want_m), "{name}");
            let w = h.regime_mean_w.unwrap();
            assert!(
                relative(w, want_w) < HOPPING_TOLERANCE,
                "{name}: mean_w {w} vs {want_w}"
            );
            let (ff, want_ff) = (
                h.flight_fraction.unwrap(),
                case["flight_fraction"].as_f64().unwrap(),
            );
            assert!(
                (ff - want_ff).abs() < HOPPING_TOLERANCE,
                "{name}: flight fraction {ff} vs {want_ff}"
            );
        }
    }
}
