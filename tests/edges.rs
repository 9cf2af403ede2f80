//! The edges of the model's domain (issue 15): the singular force balance named as such
//! (not "not converged", not contact loss), in `point`, the contact limit and the CLI.

use bristlebot::model::groups::Groups;
use bristlebot::orbit::collocation::periodic_orbit;
use bristlebot::orbit::contact_limit::{contact_limit, LimitKind, ETA_TOLERANCE};
use bristlebot::orbit::shooting::periodic_orbit_shooting_continued;
use bristlebot::report::point::{evaluate_point, FullStatus};
use bristlebot::{Amplitude, BotParams, Drive, SolveError};
use serde_json::Value;
use std::process::Command;

/// A stiff, strongly damped bot at a small angle (one of the random bots of issue 15's
/// audit, its values rounded): as eta grows at 14.15 Hz the orbit's force-balance
/// denominator S - xi u C falls to 0 near eta = 0.3907 while n_min is still about 0.55.
fn singular_bot() -> BotParams {
    BotParams {
        stiffness_nm: 20e-3,
        alpha_rad: 16.7_f64.to_radians(),
        mass_kg: 30e-3,
        length_m: 7e-3,
        mu: 36.6,
        ..BotParams::default()
    }
}
const SINGULAR_F_HZ: f64 = 14.15;

fn drive(eta: f64) -> Drive {
    Drive {
        freq_hz: SINGULAR_F_HZ,
        amplitude: Amplitude::Eta(eta),
    }
}

/// Past the singular set `point` reports `force_balance_singular` with its message, not
/// `not_converged` and not `contact_lost`; just below it the orbit exists, keeps contact
/// (n_min > 0.5) and agrees with RK4 shooting of the same bot.
#[test]
fn singular_force_balance_is_its_own_status() {
    let bot = singular_bot();
    let (report, orbit) = evaluate_point(&bot, &drive(1.0), None).unwrap();
    assert_eq!(report.full.status, FullStatus::ForceBalanceSingular);
    assert!(orbit.is_none());
    assert!(!report.full.contact);
    let message = report.full.message.unwrap_or_default();
    assert!(message.contains("grows without bound"), "{message}");
    assert!(message.contains("beyond the model's reach"), "{message}");
    assert!(message.contains("S(theta) - xi u C(theta)"), "{message}");

    let g = Groups::new(&bot, SINGULAR_F_HZ, 1.0);
    match periodic_orbit(&g, None) {
        Err(SolveError::ForceBalanceSingular {
            eta_reached,
            eta_target,
            margin,
            n_min,
            ..
        }) => {
            assert!((0.38..0.392).contains(&eta_reached), "{eta_reached}");
            assert_eq!(eta_target, 1.0);
            assert!(margin > 0.0 && margin < 0.1, "{margin}");
            assert!(n_min > 0.5, "{n_min}");
        }
        other => panic!("expected ForceBalanceSingular, got {other:?}"),
    }
    assert!(!SolveError::ForceBalanceSingular {
        eta_reached: 0.39,
        eta_target: 1.0,
        margin: 1e-3,
        n_max: 2.0,
        n_min: 0.55
    }
    .is_not_converged());

    let below = Groups::new(&bot, SINGULAR_F_HZ, 0.35);
    let o = periodic_orbit(&below, None).unwrap();
    assert!(o.n_min > 0.5, "{}", o.n_min);
    let s = periodic_orbit_shooting_continued(&below, 20_000).unwrap();
    assert!(
        (s.mean_w - o.mean_w).abs() <= 1e-6 * o.mean_w.abs(),
        "collocation {} shooting {}",
        o.mean_w,
        s.mean_w
    );
}

/// The contact limit there is the singular set, labelled `force_balance_singular`; at the
/// prototype's 25 Hz it is a true contact loss, labelled `contact_lost`.
#[test]
fn contact_limit_names_the_boundary_that_ends_the_family() {
    let g = Groups::new(&singular_bot(), SINGULAR_F_HZ, 0.0);
    let limit = contact_limit(&g, ETA_TOLERANCE).unwrap();
    let eta_max = limit.eta_max.unwrap();
    assert!((0.385..0.395).contains(&eta_max), "{eta_max}");
    assert_eq!(limit.limit_kind, Some(LimitKind::ForceBalanceSingular));

    let g = Groups::new(&BotParams::default(), 25.0, 0.0);
    let limit = contact_limit(&g, ETA_TOLERANCE).unwrap();
    assert!(limit.eta_max.is_some());
    assert_eq!(limit.limit_kind, Some(LimitKind::ContactLost));
}

fn cli_json(args: &[&str]) -> Value {
    let out = Command::new(env!("CARGO_BIN_EXE_bristlebot"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// The CLI's `point --contact-limit` carries the status and `limit_kind`.
#[test]
fn cli_reports_status_and_limit_kind() {
    let bot = [
        "--stiffness-mnm",
        "20",
        "--alpha-deg",
        "16.7",
        "--mass-g",
        "30",
        "--length-mm",
        "7",
        "--mu",
        "36.6",
        "--freq-hz",
        "14.15",
    ];
    let mut args = vec!["point"];
    args.extend(bot);
    args.extend(["--eta", "1", "--contact-limit"]);
    let v = cli_json(&args);
    assert_eq!(v["full"]["status"], "force_balance_singular");
    assert!(v["full"]["mean_w"].is_null());
    assert_eq!(v["contact_limit"]["limit_kind"], "force_balance_singular");

    let v = cli_json(&[
        "point",
        "--freq-hz",
        "25",
        "--eta",
        "0.5",
        "--contact-limit",
    ]);
    assert_eq!(v["full"]["status"], "ok");
    assert_eq!(v["contact_limit"]["limit_kind"], "contact_lost");
}
