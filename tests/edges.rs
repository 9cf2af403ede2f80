//! The edges of the model's domain: the singular force balance named as such (not "not
//! converged", not contact loss), in `point`, the contact limit and the CLI; folds of the
//! family of orbits in eta; the coverage sample's not-converged fraction and the points
//! that bound its cost. The diagnostics over the whole sample are examples
//! (`cargo run --release --example coverage_sample`, see tests/common/coverage_sample.rs).

mod common;

use bristlebot::model::groups::Groups;
use bristlebot::orbit::collocation::periodic_orbit;
use bristlebot::orbit::contact_limit::{contact_limit, LimitKind, ETA_TOLERANCE};
use bristlebot::orbit::shooting::periodic_orbit_shooting_continued;
use bristlebot::report::hopping::complete_regime;
use bristlebot::report::point::{evaluate_point, FullStatus};
use bristlebot::{Amplitude, BotParams, Drive, SolveError};
use common::coverage_sample::{coverage, describe_indices, sample_point, NOT_CONVERGED_TARGET};

/// A stiff, strongly damped bot at a small angle (a random bot of the sliders' ranges,
/// its values rounded): as eta grows at 14.15 Hz the orbit's force-balance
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
    let v = common::json(&args);
    assert_eq!(v["full"]["status"], "force_balance_singular");
    assert!(v["full"]["mean_w"].is_null());
    assert_eq!(v["contact_limit"]["limit_kind"], "force_balance_singular");

    let v = common::json(&[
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

/// A soft, weakly damped bot whose branch of orbits in eta folds back (near eta = 0.013 at
/// 7.5 Hz) before the requested eta = 0.02, so a continuation in eta from 0 cannot reach
/// them. `point` finds the orbit at 7.50-7.58 Hz (n_min about 0.24-0.33, far from contact
/// loss), each within a second, and it is the orbit RK4 shooting of the same bot finds from
/// the state the bot settles into from rest (1500 periods of plain RK4, then Newton on the
/// period map).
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

/// The coverage figure on a CI-sized sample: the first 300 points of the coverage sample
/// (tests/common/coverage_sample.rs: random bots over the sliders' ranges with eta 0-2).
/// Every point gives a number or a named status with its message, and none of the 239
/// valid points may be left not converged (the target, < 0.1%, allows none of them). The
/// cost is printed, not asserted: the costliest points take about 1 s of CPU, near the
/// bound aimed at, and a loaded machine doubles it. About 15 s of CPU; the whole sample is
/// `cargo run --release --example coverage_sample`.
#[test]
fn coverage_of_random_points() {
    let indices: Vec<usize> = (0..300).collect();
    let (share, _) = coverage(&indices, false);
    assert!(
        share < NOT_CONVERGED_TARGET,
        "not converged in {:.3}% of the points ({})",
        100.0 * share,
        describe_indices(&indices.iter().copied().collect())
    );
}

/// The continuation at `FINE_STEPS` with the variational Newton matrix only
/// ([`FineStage::Variational`]; `point` runs it first and keeps its verdict where it is
/// decisive) against central differences only ([`FineStage::CentralDifferences`], the
/// reference), at two of the coverage sample's costliest points, where the coarse
/// continuation stalls short of any boundary: index 4911 (eta 1.81), where both end the
/// family at the singular force balance, and index 6809 (eta 0.554), where both find it
/// folding back. The verdicts are the same kind, their last orbits' eta within [`SAME_END`]
/// of each other, and at the singular set both margins below `SINGULAR_MARGIN`. About 4 s
/// of CPU, most of it the central differences.
///
/// [`FineStage::Variational`]: bristlebot::orbit::integrated::FineStage::Variational
/// [`FineStage::CentralDifferences`]: bristlebot::orbit::integrated::FineStage::CentralDifferences
#[test]
fn fine_stage_with_variational_matrix_ends_the_family_as_central_differences() {
    use bristlebot::orbit::integrated::{
        contact_orbit_by_rk4_shooting_with, ContactOrbitError, FineStage, SINGULAR_MARGIN,
    };
    /// The largest relative difference allowed between the two last orbits' eta.
    const SAME_END: f64 = 1e-3;
    let groups_at = |index| {
        let (bot, drive) = sample_point(index);
        let Amplitude::Eta(eta) = drive.amplitude else {
            panic!("the sample gives eta")
        };
        Groups::new(&bot, drive.freq_hz, eta)
    };
    let end = |e: &ContactOrbitError| match e {
        ContactOrbitError::Solve(SolveError::ForceBalanceSingular {
            eta_reached,
            margin,
            ..
        }) => ("singular", *eta_reached, *margin),
        ContactOrbitError::Fold { eta_reached, .. } => ("fold", *eta_reached, f64::NAN),
        other => panic!("{other}"),
    };
    for (index, kind) in [(4911, "singular"), (6809, "fold")] {
        let g = groups_at(index);
        let ends = [FineStage::Variational, FineStage::CentralDifferences].map(|fine| {
            match contact_orbit_by_rk4_shooting_with(&g, fine) {
                Ok(o) => panic!("index {index}, {fine:?}: an orbit {o:?}"),
                Err(e) => end(&e),
            }
        });
        let [(variational, eta_v, margin_v), (central, eta_c, margin_c)] = ends;
        assert_eq!((variational, central), (kind, kind), "index {index}");
        assert!(
            (eta_v - eta_c).abs() <= SAME_END * eta_c,
            "index {index}: eta {eta_v} and {eta_c}"
        );
        if kind == "singular" {
            assert!(
                margin_v < SINGULAR_MARGIN && margin_c < SINGULAR_MARGIN,
                "index {index}: margins {margin_v}, {margin_c}"
            );
        }
    }
}

/// Where the variational stage names the singular force balance with its
/// last orbit far from contact loss (n_min at least `FAR_FROM_CONTACT_LOSS`), its verdict
/// is kept without the central differences (`decisive_end`): on the coverage sample's
/// index 7853 (eta 1.77, the margin 0.149 named by its extrapolation, n_min 0.52) the
/// central differences alone end the family the same way, at the same eta (within
/// [`SAME_END`]), their last orbit also far from contact loss. About 1.3 s of CPU.
#[test]
fn variational_verdict_far_from_contact_loss_is_the_central_differences_one() {
    use bristlebot::orbit::integrated::{
        contact_orbit_by_rk4_shooting_with, ContactOrbitError, FineStage, FAR_FROM_CONTACT_LOSS,
    };
    /// The largest relative difference allowed between the two last orbits' eta.
    const SAME_END: f64 = 1e-3;
    let (bot, drive) = sample_point(7853);
    let g = Groups::new(&bot, drive.freq_hz, drive.eta(&bot).unwrap());
    let ends = [FineStage::VariationalFirst, FineStage::CentralDifferences].map(|fine| {
        match contact_orbit_by_rk4_shooting_with(&g, fine) {
            Err(ContactOrbitError::Solve(SolveError::ForceBalanceSingular {
                eta_reached,
                n_min,
                ..
            })) => (eta_reached, n_min),
            other => panic!("{fine:?}: {other:?}"),
        }
    });
    let [(eta_v, n_min_v), (eta_c, n_min_c)] = ends;
    assert!(
        (eta_v - eta_c).abs() <= SAME_END * eta_c,
        "eta {eta_v} and {eta_c}"
    );
    assert!(
        n_min_v >= FAR_FROM_CONTACT_LOSS && n_min_c >= FAR_FROM_CONTACT_LOSS,
        "n_min {n_min_v}, {n_min_c}"
    );
}

/// Where the orbit stiffens (the force balance nearing its singular set), the adaptive map
/// follows it where a fixed step loses stability: on the coverage sample's index 7853 at
/// eta 0.4515 (where the fixed-step continuation stalls) shooting on the adaptive map finds
/// the orbit in contact, and RK4 shooting at 320 000 steps a period started from it (an
/// independent, much finer fixed step) converges to the same orbit: `<w>` within
/// `SAME_MEAN_W` (the adaptive map's tolerance 1e-12 per step, accumulated over a period,
/// and RK4's h⁴ error at h = 2e-5, both far below it) and n_min within `SAME_N_MIN` (the
/// Hermite probes' and RK4's parabola's interpolation). RK4 at 20 000 steps a period blows
/// up along the same orbit (its n_min below 0 or not a number). About 0.2 s of CPU.
#[test]
fn adaptive_map_follows_an_orbit_where_the_fixed_step_loses_stability() {
    use bristlebot::model::rhs::Model;
    use bristlebot::orbit::integrated::contact_orbit_by_shooting;
    use bristlebot::orbit::shooting::{one_period, shoot_with, PeriodJacobian};
    const SAME_MEAN_W: f64 = 1e-9;
    const SAME_N_MIN: f64 = 1e-5;
    let (bot, drive) = sample_point(7853);
    let g = Groups::new(&bot, drive.freq_hz, 0.4515);
    let adaptive = contact_orbit_by_shooting(&g).unwrap_or_else(|e| panic!("{e}"));
    assert!(adaptive.orbit.n_min > 0.5, "{adaptive:?}");
    let fine = shoot_with(
        &g,
        320_000,
        adaptive.orbit.y0,
        8,
        PeriodJacobian::Variational,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert!(
        (fine.mean_w - adaptive.orbit.mean_w).abs() <= SAME_MEAN_W,
        "{} {}",
        fine.mean_w,
        adaptive.orbit.mean_w
    );
    assert!(
        (fine.n_min - adaptive.orbit.n_min).abs() <= SAME_N_MIN,
        "{} {}",
        fine.n_min,
        adaptive.orbit.n_min
    );
    let (_, _, coarse_n_min) = one_period(&Model::new(&g), adaptive.orbit.y0, 20_000);
    assert!(
        coarse_n_min <= 0.0 || coarse_n_min.is_nan(),
        "{coarse_n_min}"
    );
}

/// Where the family of orbits in contact ends near both boundaries at once, the fixed-step
/// RK4 path's variational stage is not decisive and its central differences get a budget
/// of RK4 steps (`FINE_CENTRAL_DIFFERENCES_RK4_STEPS`): on the coverage sample's index
/// 6930 (eta 1.50) it runs out (they needed about 1.9 s of CPU to name contact loss at eta
/// 1.1809). The adaptive map's continuation (the default) gets further, past the eta the
/// RK4 stages reached, and names the singular force balance with contact loss as near
/// (n_min below `NEAR_CONTACT_LOSS`, the margin below `SINGULAR_MARGIN`), as `point` then
/// reports (status `force_balance_singular`, the message saying contact loss is about as
/// near). About 1.2 s of CPU.
#[test]
fn central_differences_out_of_budget_are_named() {
    use bristlebot::orbit::integrated::{
        contact_orbit_by_rk4_shooting_with, contact_orbit_by_shooting, ContactOrbitError,
        FineStage, FINE_CENTRAL_DIFFERENCES_RK4_STEPS, NEAR_CONTACT_LOSS, SINGULAR_MARGIN,
    };
    let (bot, drive) = sample_point(6930);
    let g = Groups::new(&bot, drive.freq_hz, drive.eta(&bot).unwrap());
    let rk4_reached = match contact_orbit_by_rk4_shooting_with(&g, FineStage::VariationalFirst) {
        Err(ContactOrbitError::FineBudgetSpent {
            rk4_steps,
            max_rk4_steps,
            eta_reached,
            variational,
            ..
        }) => {
            assert_eq!(max_rk4_steps, FINE_CENTRAL_DIFFERENCES_RK4_STEPS);
            assert!(rk4_steps >= max_rk4_steps, "{rk4_steps}");
            assert!(eta_reached > 1.1 && eta_reached < g.eta, "{eta_reached}");
            assert!(
                matches!(
                    *variational,
                    ContactOrbitError::Solve(SolveError::ForceBalanceSingular { .. })
                ),
                "{variational}"
            );
            eta_reached
        }
        other => panic!("{other:?}"),
    };
    match contact_orbit_by_shooting(&g) {
        Err(ContactOrbitError::Solve(SolveError::ForceBalanceSingular {
            eta_reached,
            margin,
            n_min,
            ..
        })) => {
            assert!(
                eta_reached >= rk4_reached,
                "{eta_reached} below {rk4_reached}"
            );
            assert!(
                n_min < NEAR_CONTACT_LOSS && margin < SINGULAR_MARGIN,
                "{n_min} {margin}"
            );
        }
        other => panic!("{other:?}"),
    }
    let (mut report, _) = evaluate_point(&bot, &drive, None).unwrap();
    complete_regime(&mut report, &bot, None);
    let message = report.full.message.clone().unwrap_or_default();
    assert_eq!(
        report.full.status,
        FullStatus::ForceBalanceSingular,
        "{message}"
    );
    assert!(
        message.contains("contact loss is about as near"),
        "{message}"
    );
}

/// The reference collocation's budget of LU work bounds a Newton solve too, not only the
/// levels it starts: on the coverage sample's index 2344 (eta 1.60), where a failing Newton
/// solve at K = 248 begins with 5.9 factorisations' worth spent and would spend 11.4 in all
/// without the bound, the solve ends within the budget and its overshoot
/// (`OVERSHOOT_WORK`), and says so. About 0.8 s of CPU.
#[test]
fn collocation_ends_within_its_budget_of_lu_work() {
    use bristlebot::orbit::collocation::OVERSHOOT_WORK;
    let (bot, drive) = sample_point(2344);
    let g = Groups::new(&bot, drive.freq_hz, drive.eta(&bot).unwrap());
    match periodic_orbit(&g, None) {
        Err(SolveError::WorkBudgetExhausted { work, max_work, .. }) => {
            assert!(work <= max_work + OVERSHOOT_WORK, "{work} of {max_work}")
        }
        other => panic!("{other:?}"),
    }
}

/// Index 5846 of the coverage sample (k 9.97 mN·m, alpha 60.4°, M 55.5 g, L 5.8 mm, mu
/// 10.46 s/m, 11.88 Hz, eta 0.271), which collocation leaves not converged: the family of
/// orbits in contact from rest folds back at eta ≈ 0.0477 (a stable orbit, n_min 0.19,
/// whose Floquet multiplier reaches +1). `point` names the fold and reports the hybrid
/// model's motion from the family's end (hopping). Checked by an independent method:
/// Fourier collocation converges just below the fold, and the Floquet multipliers of its
/// orbit (variational equations at 8 times the flow's step) have one within [`NEAR_ONE`] of
/// +1; collocation's own continuation in eta stalls within [`SAME_FOLD`] of the same eta.
#[test]
fn a_fold_of_the_family_in_eta_is_named_and_the_bot_leaves_it() {
    use bristlebot::orbit::floquet::floquet;
    use bristlebot::orbit::integrated::{contact_orbit_by_shooting, ContactOrbitError};
    /// A multiplier this near +1 just below a fold (0.5% in eta below it).
    const NEAR_ONE: f64 = 0.1;
    /// Collocation's stall and the fold named by shooting agree to this relative to eta
    /// (the continuation stalls within its smallest steps of the fold).
    const SAME_FOLD: f64 = 0.01;
    let (bot, drive) = sample_point(5846);
    let eta = drive.eta(&bot).unwrap();
    let g = Groups::new(&bot, drive.freq_hz, eta);
    let Err(ContactOrbitError::Fold { eta_fold, .. }) = contact_orbit_by_shooting(&g) else {
        panic!("no fold named");
    };
    let (mut report, _) = evaluate_point(&bot, &drive, None).unwrap();
    complete_regime(&mut report, &bot, None);
    let message = report.full.message.clone().unwrap_or_default();
    // The hybrid model's motion from the family's end bends the bristle past 90 deg
    // (alpha = 60.4 deg): the body would reach the shaker, so it is named, not reported,
    // and that is the point's status.
    assert_eq!(
        report.full.status,
        FullStatus::BristleReachesShaker,
        "{message}"
    );
    assert!(message.contains("folds back"), "{message}");
    let regime_message = report
        .full
        .hybrid
        .regime_message
        .clone()
        .unwrap_or_default();
    println!("{regime_message}");
    assert_eq!(report.full.hybrid.regime, None, "{regime_message}");
    assert!(
        regime_message.contains("the body would reach the shaker"),
        "{regime_message}"
    );
    let below = g.with_eta(0.995 * eta_fold);
    let orbit = periodic_orbit(&below, None).expect("the family exists below the fold");
    let multipliers = floquet(&below, [orbit.theta[0], orbit.p[0], orbit.w[0]])
        .unwrap()
        .multipliers;
    let nearest = multipliers
        .iter()
        .map(|m| (m.re - 1.0).hypot(m.im))
        .fold(f64::INFINITY, f64::min);
    assert!(nearest <= NEAR_ONE, "{multipliers:?}");
    match periodic_orbit(&g, None) {
        Err(SolveError::ContinuationStalled { eta_reached, .. }) => {
            assert!(
                (eta_reached - eta_fold).abs() <= SAME_FOLD * eta_fold,
                "{eta_reached}"
            )
        }
        other => panic!("collocation: {other:?}"),
    }
}

/// Where the singular force balance is named with n_min below [`NEAR_CONTACT_LOSS`], or
/// contact loss with the force balance's margin near 0 too, the two boundaries end the
/// family of orbits in contact within a few per cent of eta of each other, and which one
/// a continuation names depends on where it stalls (docs/MODEL.md): the message says the
/// other is about as near. The threshold is the
/// one the continuation uses to call contact loss reached; a singular verdict far from
/// contact loss (n_min 0.55, the bot of [`singular_force_balance_is_its_own_status`])
/// does not say it.
#[test]
fn a_boundary_named_with_the_other_as_near_says_both() {
    use bristlebot::error::NEAR_CONTACT_LOSS;
    let singular = |n_min: f64| SolveError::ForceBalanceSingular {
        eta_reached: 1.17,
        eta_target: 1.2,
        margin: 0.09,
        n_max: 3.0,
        n_min,
    };
    const AS_NEAR: &str = "contact loss is about as near";
    let tie = singular(0.9 * NEAR_CONTACT_LOSS).to_string();
    assert!(tie.contains(AS_NEAR), "{tie}");
    assert!(tie.contains("not resolved"), "{tie}");
    let apart = singular(0.55).to_string();
    assert!(!apart.contains(AS_NEAR), "{apart}");
    assert!(apart.contains("beyond the model's reach"), "{apart}");
    let lost_near = SolveError::ContactLost {
        n_min: None,
        eta_reached: 1.1,
        singular_as_near: true,
    }
    .to_string();
    const SINGULAR_AS_NEAR: &str = "the singular force balance is about as near";
    assert!(lost_near.contains(SINGULAR_AS_NEAR), "{lost_near}");
    // Two of the coverage sample's points where the two boundaries are within a few per
    // cent of eta of each other, so the one named depends on where the continuation
    // stalls (docs/MODEL.md): 3515 (named singular at eta 1.184 with n_min 0.0177) and
    // 5264 (named contact loss at eta 1.116). Whichever boundary is named, the message
    // names the other as about as near.
    for index in [3515, 5264] {
        let (bot, drive) = sample_point(index);
        let (mut report, _) = evaluate_point(&bot, &drive, None).unwrap();
        complete_regime(&mut report, &bot, None);
        let message = report.full.message.clone().unwrap_or_default();
        match report.full.status {
            FullStatus::ForceBalanceSingular => assert!(message.contains(AS_NEAR), "{message}"),
            FullStatus::ContactLost => assert!(message.contains(SINGULAR_AS_NEAR), "{message}"),
            other => panic!("{index}: {other} ({message})"),
        }
    }
}

/// A fold of the family in eta whose Floquet multiplier is still far from +1 at the last
/// orbit the continuation reaches (a random bot of the domain sample: M 26.4 g, L 5.9 mm,
/// mu 0.82 s/m, k 1.55 mN·m, alpha 20.3 deg at 7.94 Hz, eta 1.184; collocation runs out of
/// harmonics there): near a fold det(M - I) and the multiplier's distance from +1 fall
/// like the square root of the distance in eta, so within the continuation's smallest
/// step the nearest multiplier is a complex pair about 0.79 ± 0.32i. The adaptive map
/// names the fold. Checked by an independent integration: fixed-step RK4 at
/// [`RK4_STEPS`] steps a period converges at the last orbit's eta and one thousandth below
/// it, and det(M - I) of its monodromy matrices, extrapolated by the square-root law of a
/// fold (det² linear in eta), reaches 0 past the last orbit, within [`FOLD_NEAR`] of it
/// and no further than the fold named (the linear extrapolation, an upper bound).
#[test]
fn a_fold_with_its_multiplier_still_far_from_one_is_named() {
    use bristlebot::orbit::floquet::monodromy;
    use bristlebot::orbit::integrated::{contact_orbit_by_shooting, ContactOrbitError};
    use bristlebot::orbit::shooting::{shoot_with, PeriodJacobian};
    /// RK4 steps a period of the independent check (four times the fine stage's).
    const RK4_STEPS: usize = 80_000;
    /// The fold lies within this of the last orbit, relative to its eta: the continuation
    /// stops within its smallest steps of it (at most 2e-4 in eta there).
    const FOLD_NEAR: f64 = 5e-3;
    /// The square-root extrapolation may pass the linear one by this, relative to eta
    /// (RK4 at 80 000 steps and the adaptive map agree to about 1e-9 in state; det(M - I)
    /// is about 0.1 there).
    const EXTRAPOLATIONS_AGREE: f64 = 1e-6;
    let bot = BotParams {
        mass_kg: 26.4e-3,
        length_m: 5.9e-3,
        mu: 0.82,
        stiffness_nm: 1.55e-3,
        alpha_rad: 20.3_f64.to_radians(),
        ..BotParams::default()
    };
    let g = Groups::new(&bot, 7.94, 1.184);
    let found = contact_orbit_by_shooting(&g);
    let Err(ContactOrbitError::Fold {
        eta_fold,
        eta_reached,
        multiplier,
        state,
        ..
    }) = found
    else {
        panic!("no fold named: {found:?}");
    };
    println!("fold at {eta_fold} past {eta_reached}, nearest multiplier {multiplier:?}");
    let det_at = |eta: f64| {
        let g = g.with_eta(eta);
        let orbit = shoot_with(&g, RK4_STEPS, state, 20, PeriodJacobian::Variational)
            .expect("RK4 converges below the fold");
        let (_, mut a) = monodromy(&g, orbit.y0, RK4_STEPS).expect("monodromy");
        for (i, row) in a.iter_mut().enumerate() {
            row[i] -= 1.0;
        }
        a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
            - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
            + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
    };
    let eta_below = eta_reached * (1.0 - 1e-3);
    let (det_last, det_below) = (det_at(eta_reached), det_at(eta_below));
    let eta_square_root = eta_reached
        + det_last.powi(2) * (eta_reached - eta_below) / (det_below.powi(2) - det_last.powi(2));
    println!("det(M - I) {det_below:.4e} -> {det_last:.4e}; square-root law: {eta_square_root}");
    assert!(det_last * det_below > 0.0 && det_last.abs() < det_below.abs());
    assert!(eta_square_root > eta_reached, "{eta_square_root}");
    assert!(
        eta_square_root - eta_reached <= FOLD_NEAR * eta_reached,
        "{eta_square_root}"
    );
    assert!(
        eta_square_root <= eta_fold + EXTRAPOLATIONS_AGREE * eta_fold,
        "{eta_square_root} past {eta_fold}"
    );
}
