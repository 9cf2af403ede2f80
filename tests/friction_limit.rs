//! The saturated friction law F = -mu_s N tanh(mu dP/dt / mu_s): its limit mu_s -> infinity
//! is the paper's law, its exact Jacobian agrees with differences, and its orbits found by
//! collocation agree with RK4 shooting of the same law.

mod common;

use bristlebot::model::groups::Groups;
use bristlebot::model::rhs::Model;
use bristlebot::orbit::collocation::periodic_orbit;
use bristlebot::orbit::shooting::periodic_orbit_shooting;
use bristlebot::orbit::variational::rhs_jacobian;
use bristlebot::report::sweep::frequency_sweep;
use bristlebot::{Amplitude, BotParams};

/// mu_s = 1e9 against the paper's law: g(u) = u (1 - (beta u / mu_s)² / 3 + ...) differs
/// from u by about 1e-19 relative at these slips, so what is left is the solvers'
/// rounding; 1e-9 relative is the promise.
const LARGE_LIMIT: f64 = 1e-9;
/// The exact Jacobian against central differences with step 1e-6: truncation about 1e-12,
/// rounding about 1e-10 of entries of order 1.
const DIFFERENCES: f64 = 1e-7;

fn prototype_with(mu_s: Option<f64>) -> BotParams {
    BotParams {
        friction_limit: mu_s,
        ..BotParams::default()
    }
}

fn relative(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// A very large friction limit gives the paper's numbers, at a point and along a curve.
#[test]
fn a_very_large_friction_limit_gives_the_papers_law() {
    for (f, eta) in [(14.0, 0.1), (10.0, 0.35), (20.0, 0.5)] {
        let paper = periodic_orbit(&Groups::new(&prototype_with(None), f, eta), None).unwrap();
        let large = periodic_orbit(&Groups::new(&prototype_with(Some(1e9)), f, eta), None).unwrap();
        assert!(
            relative(large.mean_w, paper.mean_w) <= LARGE_LIMIT,
            "{f} Hz, eta {eta}"
        );
        assert!(
            relative(large.n_min, paper.n_min) <= LARGE_LIMIT,
            "{f} Hz, eta {eta}"
        );
    }
    let frequencies = [5.0, 10.0, 15.0, 20.0, 30.0];
    let amplitude = Amplitude::Eta(0.1);
    let paper = frequency_sweep(&prototype_with(None), amplitude, &frequencies).unwrap();
    let large = frequency_sweep(&prototype_with(Some(1e9)), amplitude, &frequencies).unwrap();
    for (a, b) in large.iter().zip(&paper) {
        let (a, b) = (a.full.mean_w.unwrap(), b.full.mean_w.unwrap());
        assert!(relative(a, b) <= LARGE_LIMIT, "{a} against {b}");
    }
}

/// The Jacobian of the right-hand side with the friction limit, against central
/// differences of the right-hand side, at states whose slip saturates (beta u / mu_s
/// from 0.3 to 3).
#[test]
fn the_saturated_jacobian_matches_differences() {
    let g = Groups {
        alpha: 0.6,
        epsilon: 0.3,
        xi: 0.4,
        lambda: 0.2,
        gamma: 0.7,
        eta: 0.3,
        friction_limit: Some(0.3),
    };
    let m = Model::new(&g);
    let h = 1e-6;
    for (tau, y) in [
        (1.1, [1.05, 0.2, -0.03]),
        (4.0, [0.8, -1.5, 0.4]),
        (0.3, [1.3, 2.5, 0.9]),
    ] {
        let jac = rhs_jacobian(&m, tau, y);
        for j in 0..3 {
            let (mut up, mut down) = (y, y);
            up[j] += h;
            down[j] -= h;
            let (a, b) = (m.rhs(tau, up), m.rhs(tau, down));
            for i in 0..3 {
                let difference = (a[i] - b[i]) / (2.0 * h);
                assert!(
                    (jac[i][j] - difference).abs() <= DIFFERENCES * (1.0 + difference.abs()),
                    "d{i}/d{j} at {y:?}: {} against {difference}",
                    jac[i][j]
                );
            }
        }
    }
}

/// The prototype at 10 Hz and eta = 0.35 with mu_s = 0.4 (paper on metal): the slip reaches
/// beta u = 0.39, about mu_s, so the friction saturates and the speed is 17% above the
/// paper's law. Collocation (residual below 1e-10, tail below 1e-8) against RK4 shooting
/// of the same law at 200 to 1600 steps: the shooting error falls by about 2^4 = 16 per
/// doubling (RK4's fourth order; at least 10 asked) and ends below 1e-9 relative.
#[test]
fn saturated_orbits_by_collocation_agree_with_rk4_shooting() {
    let g = Groups::new(&prototype_with(Some(0.4)), 10.0, 0.35);
    let paper = periodic_orbit(&Groups::new(&prototype_with(None), 10.0, 0.35), None).unwrap();
    let orbit = periodic_orbit(&g, None).unwrap();
    assert!(
        orbit.mean_w > 1.1 * paper.mean_w,
        "{} against {}",
        orbit.mean_w,
        paper.mean_w
    );
    let errors: Vec<f64> = [200, 400, 800, 1600]
        .into_iter()
        .map(|steps| {
            relative(
                periodic_orbit_shooting(&g, steps).unwrap().mean_w,
                orbit.mean_w,
            )
        })
        .collect();
    println!(
        "collocation <w> = {}, shooting errors {errors:?}",
        orbit.mean_w
    );
    for pair in errors.windows(2) {
        assert!(pair[0] / pair[1] >= 10.0, "errors {errors:?}");
    }
    assert!(errors[3] <= 1e-9, "errors {errors:?}");
}

/// The URL key `mus`: written only when the limit is there, read back as it was; `none`
/// is the paper's law, and a limit out of range is a warning that keeps the default.
#[test]
fn the_friction_limit_goes_through_the_url() {
    use bristlebot::explorer::query::{parse_query, to_query};
    use bristlebot::model::registry::{SettingKey, ABSENT};
    let (absent, warnings) = parse_query("mus=none");
    assert!(warnings.is_empty(), "{warnings:?}");
    assert_eq!(absent.get(SettingKey::FrictionLimit), ABSENT);
    assert!(!to_query(&absent).contains("mus"));
    assert_eq!(absent.validate().unwrap().friction_limit, None);
    let (set, warnings) = parse_query("mus=0.4");
    assert!(warnings.is_empty(), "{warnings:?}");
    let query = to_query(&set);
    assert!(query.contains("&mus=0.4&"), "{query}");
    assert_eq!(parse_query(&query).0, set);
    assert_eq!(set.validate().unwrap().friction_limit, Some(0.4));
    let (_, warnings) = parse_query("mus=0");
    assert!(
        warnings[0].contains("using the default none"),
        "{warnings:?}"
    );
}

/// The prototype at eta = 1.5, where the paper's law meets a singular touchdown: at 12 Hz
/// with mu_s = 0.4 (below tan(alpha + phi) at every landing, alpha + phi = alpha = 35.2
/// deg there, tan = 0.705) the hybrid model gives a motion; at 10 Hz with mu_s = 1.2 the
/// landing jams, named so, and the condition mu_s >= tan(alpha + phi) holds at the point
/// it names.
#[test]
fn a_friction_limit_above_tan_alpha_phi_is_reported_as_jamming() {
    use bristlebot::orbit::hybrid::{hybrid_attractor, HybridError};
    for f in [10.0, 12.0] {
        let paper = hybrid_attractor(&Groups::new(&prototype_with(None), f, 1.5), None);
        assert!(
            matches!(paper, Err(HybridError::SingularTouchdown { .. })),
            "{f} Hz: {paper:?}"
        );
    }
    let limited = hybrid_attractor(&Groups::new(&prototype_with(Some(0.4)), 12.0, 1.5), None)
        .unwrap_or_else(|e| panic!("no motion with mu_s = 0.4: {e}"));
    println!("mu_s = 0.4: {} <w> = {}", limited.regime, limited.mean_w);
    assert!(limited.mean_w.is_finite());
    let g = Groups::new(&prototype_with(Some(1.2)), 10.0, 1.5);
    match hybrid_attractor(&g, None) {
        Err(
            e @ HybridError::Jamming {
                friction_limit,
                tan_angle,
                angle_deg,
                at_touchdown,
                ..
            },
        ) => {
            assert!(at_touchdown);
            assert_eq!(friction_limit, 1.2);
            assert!(friction_limit >= tan_angle);
            assert!((angle_deg.to_radians().tan() - tan_angle).abs() <= 1e-12);
            assert!(angle_deg < 90.0 && angle_deg >= g.alpha.to_degrees() - 1e-9);
            assert!(
                e.to_string()
                    .starts_with("the bristles wedge against the shaker"),
                "{e}"
            );
        }
        other => panic!("not jamming: {other:?}"),
    }
}

/// The attachment point must stay above the tips (alpha + phi < 90 deg) on every reported
/// motion. A bot with alpha = 60 deg and soft, light-friction bristles (M 10 g, L 6 mm, mu
/// 0.2 s/m, k 15 mN·m) at 5 Hz and eta = 1 and at 15 Hz and eta = 1.5: the hybrid model's
/// motion there bends the bristle past 90 deg (an independent integration of the same
/// model finds 151 and 143 deg), so it is named, not reported; the same holds for both
/// friction laws.
#[test]
fn a_motion_whose_bristle_passes_90_degrees_is_not_reported() {
    use bristlebot::orbit::hybrid::{hybrid_attractor, HybridError};
    for mu_s in [None, Some(0.4)] {
        let bot = BotParams {
            friction_limit: mu_s,
            ..BotParams::from_ui(10.0, 6.0, 0.2, 15.0, 60.0, 9.81).unwrap()
        };
        for (f, eta) in [(5.0, 1.0), (15.0, 1.5)] {
            match hybrid_attractor(&Groups::new(&bot, f, eta), None) {
                Err(HybridError::BristleReachesShaker { angle_deg }) => {
                    println!("mu_s {mu_s:?}, {f} Hz, eta {eta}: {angle_deg:.1} deg");
                    assert!(angle_deg >= 90.0);
                }
                Err(e) => println!("mu_s {mu_s:?}, {f} Hz, eta {eta}: {e}"),
                Ok(o) => panic!("mu_s {mu_s:?}, {f} Hz, eta {eta}: reported {o:?}"),
            }
        }
    }
}

/// The stiff, strongly damped bot at a small angle of tests/edges.rs (alpha = 16.7 deg,
/// tan(alpha) = 0.300), whose orbits in contact at 14.15 Hz run into the singular force
/// balance near eta = 0.39 under the paper's law.
fn small_angle_bot(mu_s: Option<f64>) -> BotParams {
    BotParams {
        stiffness_nm: 20e-3,
        alpha_rad: 16.7_f64.to_radians(),
        mass_kg: 30e-3,
        length_m: 7e-3,
        mu: 36.6,
        friction_limit: mu_s,
        ..BotParams::default()
    }
}

/// Rounding of the margin written two ways at one state: (S - xi g(u) C) / S in the model
/// and 1 - mu_s tanh(.) / tan(alpha + phi) here (a few operations on numbers of order 1).
const IDENTITY: f64 = 1e-12;

/// The least force-balance margin 1 - mu_s tanh(beta u / mu_s) / tan(alpha + phi) over
/// the samples of `orbit` (beta = xi sin(alpha) / cos(alpha), u = w + p cos(alpha + phi) /
/// cos(alpha), phi = eps theta: docs/MODEL.md, "Friction that saturates"), written out
/// here from the orbit's own theta, p and w, with the angle (rad) where it is least.
fn least_margin(orbit: &bristlebot::orbit::collocation::PeriodicOrbit, mu_s: f64) -> (f64, f64) {
    let g = &orbit.groups;
    let (sigma, chi) = g.alpha.sin_cos();
    let beta = g.xi * sigma / chi;
    (0..orbit.theta.len())
        .map(|j| {
            let angle = g.alpha + g.epsilon * orbit.theta[j];
            let u = orbit.w[j] + orbit.p[j] * angle.cos() / chi;
            (1.0 - mu_s * (beta * u / mu_s).tanh() / angle.tan(), angle)
        })
        .fold((f64::INFINITY, 0.0), |a, b| if b.0 < a.0 { b } else { a })
}

/// With a friction limit well above tan(alpha) (mu_s = 3) and strong shaking (eta = 1),
/// the orbits in contact end where the bristles jam: the solver names it
/// SolveError::Jamming, with values at the point that satisfy the jamming condition
/// mu_s >= tan(alpha + phi) and the margin's closed form 1 - mu_s tanh(.) / tan(alpha +
/// phi); the orbit at the eta reached, solved again, has its own least margin (computed
/// here from its samples) below the solver's bound 0.1 at an angle where the condition
/// holds. The paper's law at the same point keeps ForceBalanceSingular. The CLI reports
/// the status `jamming` with the condition in its message.
#[test]
fn contact_orbits_that_jam_are_named_jamming() {
    use bristlebot::SolveError;
    let f = 14.15;
    let paper = periodic_orbit(&Groups::new(&small_angle_bot(None), f, 1.0), None);
    assert!(
        matches!(paper, Err(SolveError::ForceBalanceSingular { .. })),
        "{paper:?}"
    );
    let mu_s = 3.0;
    let g = Groups::new(&small_angle_bot(Some(mu_s)), f, 1.0);
    let e = periodic_orbit(&g, None).expect_err("no orbit at eta = 1");
    let SolveError::Jamming {
        angle_deg,
        friction_limit,
        tan_angle,
        tanh_argument,
        margin,
        eta_reached,
        eta_target,
        n_min,
    } = e
    else {
        panic!("not jamming: {e:?}");
    };
    println!("{e}");
    assert_eq!(friction_limit, mu_s);
    assert_eq!(eta_target, 1.0);
    assert!(!e.is_not_converged());
    assert!((angle_deg.to_radians().tan() - tan_angle).abs() <= IDENTITY);
    assert!(
        friction_limit >= tan_angle,
        "{friction_limit} < {tan_angle}"
    );
    assert!((0.0..90.0).contains(&angle_deg));
    let closed_form = 1.0 - mu_s * tanh_argument.tanh() / tan_angle;
    assert!(
        (closed_form - margin).abs() <= IDENTITY,
        "{closed_form} against {margin}"
    );
    assert!(margin > 0.0 && margin < 0.1, "{margin}");
    assert!(n_min > 0.0);
    let message = e.to_string();
    for words in [
        "jamming",
        "wedge against the shaker",
        "tan(alpha + phi)",
        "mu_s = 3",
    ] {
        assert!(message.contains(words), "{message}");
    }

    let reached = periodic_orbit(&g.with_eta(eta_reached), None).expect("the orbit reached");
    let (least, angle) = least_margin(&reached, mu_s);
    println!(
        "orbit at eta {eta_reached}: least margin {least} at {} deg",
        angle.to_degrees()
    );
    assert!(least > 0.0 && least < 0.1, "{least}");
    assert!(mu_s >= angle.tan(), "{mu_s} < tan {}", angle.to_degrees());

    let v = common::json(&[
        "point",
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
        "--eta",
        "1",
        "--friction-limit",
        "3",
    ]);
    assert_eq!(v["full"]["status"], "jamming", "{v}");
    let message = v["full"]["message"].as_str().unwrap_or_default();
    assert!(message.contains("tan(alpha + phi)"), "{message}");
}

/// RK4 steps a period for the independent check of the bristle angle: the step is then
/// 3e-4 in tau, and the largest theta of the samples is within (3e-4)² theta'' / 8 of the
/// orbit's, far below the 0.1 deg compared.
const ANGLE_STEPS: usize = 20_000;

/// The largest bristle angle (deg) over one period of the RK4 orbit from `y0`, from the
/// samples of a plain RK4 integration of the model's right-hand side.
fn largest_angle_by_rk4(g: &Groups, y0: [f64; 3]) -> f64 {
    let m = Model::new(g);
    let h = std::f64::consts::TAU / ANGLE_STEPS as f64;
    let (mut y, mut theta_max) = (y0, y0[0]);
    for i in 0..ANGLE_STEPS {
        let tau = i as f64 * h;
        let add = |y: [f64; 3], k: [f64; 3], s: f64| [0, 1, 2].map(|j| y[j] + s * k[j]);
        let k1 = m.rhs(tau, y);
        let k2 = m.rhs(tau + h / 2.0, add(y, k1, h / 2.0));
        let k3 = m.rhs(tau + h / 2.0, add(y, k2, h / 2.0));
        let k4 = m.rhs(tau + h, add(y, k3, h));
        y = [0, 1, 2].map(|j| y[j] + h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]));
        theta_max = theta_max.max(y[0]);
    }
    (g.alpha + g.epsilon * theta_max).to_degrees()
}

/// Two points of the coverage sample (tests/common/coverage_sample.rs, indices 133 and
/// 241, the paper's law) whose orbit in contact bends the bristle past 90 deg: the report
/// names it `bristle_reaches_shaker` with no mean velocity and no orbit, and the angle it
/// gives agrees to 0.1 deg with RK4 shooting of the same bot, whose own integration
/// (written out here) passes 90 deg too. The CLI's `point` says the same.
#[test]
fn contact_orbits_whose_bristle_passes_90_degrees_are_not_motions() {
    use bristlebot::orbit::shooting::periodic_orbit_shooting;
    use bristlebot::report::point::{evaluate_point, FullStatus};
    for index in [133, 241] {
        let (bot, drive) = common::coverage_sample::sample_point(index);
        let (report, orbit) = evaluate_point(&bot, &drive, None).unwrap();
        let full = &report.full;
        assert_eq!(full.status, FullStatus::BristleReachesShaker, "{index}");
        assert!(orbit.is_none() && full.mean_w.is_none() && !full.contact);
        assert!(full.hybrid.regime.is_none());
        let message = full.message.clone().unwrap_or_default();
        assert!(
            message.contains("the body would reach the shaker"),
            "{message}"
        );
        let reported: f64 = message
            .split("reaches ")
            .nth(1)
            .and_then(|rest| rest.split(' ').next())
            .and_then(|number| number.parse().ok())
            .unwrap_or_else(|| panic!("no angle in {message}"));
        let g = Groups::new(&bot, drive.freq_hz, report.eta);
        let shot = periodic_orbit_shooting(&g, ANGLE_STEPS).expect("RK4 shooting converges");
        let by_rk4 = largest_angle_by_rk4(&g, shot.y0);
        println!("index {index}: reported {reported} deg, RK4 {by_rk4:.3} deg");
        assert!(by_rk4 >= 90.0, "{by_rk4}");
        assert!(
            (by_rk4 - reported).abs() <= 0.1,
            "{by_rk4} against {reported}"
        );
    }
    let (bot, drive) = common::coverage_sample::sample_point(133);
    let args: Vec<String> = [
        ("--mass-g", bot.mass_kg * 1e3),
        ("--length-mm", bot.length_m * 1e3),
        ("--mu", bot.mu),
        ("--stiffness-mnm", bot.stiffness_nm * 1e3),
        ("--alpha-deg", bot.alpha_rad.to_degrees()),
        ("--freq-hz", drive.freq_hz),
        ("--eta", drive.eta(&bot).unwrap()),
    ]
    .iter()
    .flat_map(|(flag, v)| [flag.to_string(), format!("{v:?}")])
    .collect();
    let v = common::json(&[vec!["point".to_string()], args].concat());
    assert_eq!(v["full"]["status"], "bristle_reaches_shaker", "{v}");
    assert!(v["full"]["mean_w"].is_null());
}

/// `point --all-orbits` lists no orbit past the model's geometry: at coverage index 133
/// (above: its orbit in contact bends the bristle to about 94 deg) the RK4-shot orbit is
/// not among the listed ones, and every listed orbit's bristle angle, integrated here over
/// one period from its listed state, stays below 90 deg.
#[test]
fn the_list_of_coexisting_orbits_leaves_out_those_past_90_degrees() {
    use bristlebot::report::orbits::all_orbits;
    let (bot, drive) = common::coverage_sample::sample_point(133);
    let eta = drive.eta(&bot).unwrap();
    let g = Groups::new(&bot, drive.freq_hz, eta);
    let shot = periodic_orbit_shooting(&g, ANGLE_STEPS).expect("RK4 shooting converges");
    assert!(largest_angle_by_rk4(&g, shot.y0) >= 90.0);
    let listed = all_orbits(&bot, &drive, None).unwrap();
    for o in &listed.orbits {
        let angle = largest_angle_by_rk4(&g, o.state);
        assert!(angle < 90.0, "listed orbit {o:?} reaches {angle} deg");
        let apart =
            (0..3).all(|i| (o.state[i] - shot.y0[i]).abs() > 1e-6 * (1.0 + shot.y0[i].abs()));
        assert!(apart, "the orbit past 90 deg is listed: {o:?}");
    }
}

/// A small random sample of the sliders' domain with mu_s = 0.4 (20 points of seed 12,
/// tests/common/friction_coverage.rs; the figures over larger samples are in
/// BENCHMARKS.md): every point is a motion, or jamming whose verdict's values satisfy
/// mu_s >= tan(alpha + phi) at an angle between 0 and 90 deg, or the bristle reaching 90
/// deg, or a bot whose bristles collapse; nothing not converged and nothing beyond the
/// model's reach. The seed is one whose sample has both motions and jamming, so that both
/// checks run.
#[test]
fn every_point_of_a_sample_with_the_friction_limit_is_a_motion_or_named() {
    use common::friction_coverage::{outcome, sample, Outcome};
    let (mut moving, mut jamming) = (0, 0);
    for (i, (bot, drive)) in sample(12, 20).into_iter().enumerate() {
        let o = outcome(&bot, &drive);
        println!("point {i}: {o:?}");
        assert!(o.is_accounted_for(), "point {i}: {bot:?} {drive:?}: {o:?}");
        moving += usize::from(matches!(o, Outcome::Motion { .. }));
        jamming += usize::from(matches!(o, Outcome::Jamming { .. }));
    }
    assert!(
        moving > 0 && jamming > 0,
        "{moving} motions, {jamming} jamming"
    );
}
