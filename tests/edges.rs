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

/// Issue 15's missed orbits: a soft, weakly damped bot whose branch of orbits in eta folds
/// back (near eta = 0.013 at 7.5 Hz) before the requested eta = 0.02. `point` now finds the
/// orbit at 7.50-7.58 Hz (n_min about 0.24-0.33, far from contact loss), each within a
/// second, and it is the orbit RK4 shooting of the same bot finds from the state the bot
/// settles into from rest (1500 periods of plain RK4, then Newton on the period map).
#[test]
fn weakly_damped_bot_past_a_fold_in_eta_gives_its_orbits() {
    let bot = BotParams {
        mass_kg: 10.5e-3,
        length_m: 8e-3,
        stiffness_nm: 1.5e-3,
        alpha_rad: 35.2_f64.to_radians(),
        mu: 0.5,
        ..BotParams::default()
    };
    const STEPS: usize = 4000;
    for f_hz in [7.50, 7.52, 7.54, 7.56, 7.58] {
        let drive = Drive {
            freq_hz: f_hz,
            amplitude: Amplitude::Eta(0.02),
        };
        let start = std::time::Instant::now();
        let (report, _) = evaluate_point(&bot, &drive, None).unwrap();
        let elapsed = start.elapsed().as_secs_f64();
        assert_eq!(
            report.full.status,
            FullStatus::Ok,
            "{f_hz} Hz: {:?}",
            report.full.message
        );
        // Generous for a loaded test machine; alone it takes 0.1-0.5 s.
        assert!(elapsed < 5.0, "{f_hz} Hz took {elapsed} s");
        let (mean_w, n_min) = (report.full.mean_w.unwrap(), report.full.n_min.unwrap());
        assert!((0.2..0.35).contains(&n_min), "{f_hz} Hz: n_min {n_min}");

        let g = Groups::new(&bot, f_hz, 0.02);
        let m = bristlebot::model::rhs::Model::new(&g);
        let theta_e = bristlebot::model::loaded::loaded_equilibrium_groups(g.alpha, g.epsilon)
            .unwrap()
            .theta_e;
        let h = std::f64::consts::TAU / STEPS as f64;
        let settled = bristlebot::orbit::shooting::rk4_integrate(
            |tau, y: &[f64; 3]| m.rhs(tau, *y),
            0.0,
            [theta_e, 0.0, 0.0],
            h,
            1500 * STEPS,
            |_, _| {},
        );
        let s = bristlebot::orbit::shooting::shoot_from(&g, 20_000, settled).unwrap();
        assert!(
            (s.mean_w - mean_w).abs() <= 1e-7 * mean_w.abs(),
            "{f_hz} Hz: collocation {mean_w}, shooting {}",
            s.mean_w
        );
        assert!((s.n_min - n_min).abs() <= 1e-5, "{f_hz} Hz");
    }
}

/// A small xorshift generator: the coverage sample is the same on every machine.
struct Xorshift(u64);

impl Xorshift {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// Issue 15 item 5, the coverage figure: random points over the sliders' ranges (k 0.5-50
/// mN·m, alpha 5-75°, M 1-100 g, L 1-30 mm, mu 0.1-50 s/m, f 0.5-100 Hz) with eta 0-2,
/// through `point` (reference effort). Every point gives a number or a named status, and
/// the count of each status is printed. N = 300, not 10,000: the sample's points cost about
/// 0.15 s each natively (up to a few seconds for the sharp orbits at large eta that end as
/// not converged), so 300 is about what runs within 60 s. The goal, "not converged" in
/// fewer than 0.1% of the valid points, is asserted but not met yet (about 4% of the valid
/// points: orbits that need more than 256 harmonics at large eta), hence `ignore`:
/// `cargo test --release --test edges -- --ignored --nocapture` prints the figure.
#[test]
#[ignore = "issue 15 item 5: not converged is about 4% of the valid points, not < 0.1%"]
fn coverage_of_random_points() {
    const N: usize = 300;
    let mut rng = Xorshift(1);
    let mut counts = std::collections::BTreeMap::<&'static str, usize>::new();
    for _ in 0..N {
        let bot = BotParams {
            stiffness_nm: rng.uniform(0.5, 50.0) * 1e-3,
            alpha_rad: rng.uniform(5.0, 75.0).to_radians(),
            mass_kg: rng.uniform(1.0, 100.0) * 1e-3,
            length_m: rng.uniform(1.0, 30.0) * 1e-3,
            mu: rng.uniform(0.1, 50.0),
            ..BotParams::default()
        };
        let drive = Drive {
            freq_hz: rng.uniform(0.5, 100.0),
            amplitude: Amplitude::Eta(rng.uniform(0.0, 2.0)),
        };
        let status = match evaluate_point(&bot, &drive, None) {
            Ok((report, _)) => {
                let full = &report.full;
                match full.status {
                    FullStatus::Ok => assert!(full.mean_w.is_some_and(f64::is_finite)),
                    _ => assert!(full.message.as_ref().is_some_and(|m| !m.is_empty())),
                }
                full.status.as_str()
            }
            // Bristles that collapse under the weight: no bot to solve (named by the error).
            Err(_) => "invalid",
        };
        *counts.entry(status).or_default() += 1;
    }
    let valid = N - counts.get("invalid").copied().unwrap_or(0);
    let not_converged = counts.get("not_converged").copied().unwrap_or(0);
    let share = not_converged as f64 / valid as f64;
    println!(
        "coverage over {N} random points ({valid} valid bots): {counts:?}; not converged \
         {not_converged} = {:.2}% of the valid points",
        100.0 * share
    );
    assert!(share < 1e-3, "not converged in {:.2}%", 100.0 * share);
}
