//! Floquet stability, pseudo-arclength continuation in f around folds, and the coexisting
//! orbits of a soft weakly damped bot.

mod common;

use bristlebot::model::groups::Groups;
use bristlebot::model::rhs::Model;
use bristlebot::orbit::collocation::periodic_orbit;
use bristlebot::orbit::floquet::{
    eigenvalues_3x3, finite_difference_monodromy, floquet, floquet_steps, monodromy,
};
use bristlebot::orbit::shooting::one_period;
use bristlebot::report::orbits::all_orbits;
use bristlebot::{Amplitude, BotParams, Drive};
use serde_json::Value;

/// A soft weakly damped bot: M 10.5 g, L 8 mm, k 1.5 mN·m, alpha 35.2°, mu 0.5.
fn soft_bot() -> BotParams {
    BotParams {
        stiffness_nm: 1.5e-3,
        mu: 0.5,
        ..BotParams::default()
    }
}

/// The monodromy matrix from the variational equations equals the central-difference
/// Jacobian of the same RK4 one-period map (both are derivatives of one map), entry by
/// entry to 1e-7 of its largest entry; its eigenvalues' sum and product are its trace and
/// determinant; the orbit's state comes back after one period.
#[test]
fn monodromy_matches_finite_differences() {
    let bots = [(BotParams::default(), 7.0, 0.05), (soft_bot(), 7.0, 0.02)];
    for (bot, f_hz, eta) in bots {
        let g = Groups::new(&bot, f_hz, eta);
        let orbit = periodic_orbit(&g, None).expect("orbit in contact");
        let y0 = [orbit.theta[0], orbit.p[0], orbit.w[0]];
        let steps = floquet_steps(&g).expect("steps");
        let (end, m) = monodromy(&g, y0, steps).expect("monodromy");
        for i in 0..3 {
            assert!(
                (end[i] - y0[i]).abs() < 1e-7 * (1.0 + y0[i].abs()),
                "{end:?} {y0:?}"
            );
        }
        let fd = finite_difference_monodromy(&g, y0, steps, 1e-6);
        let scale = m.iter().flatten().fold(0.0_f64, |a, v| a.max(v.abs()));
        for i in 0..3 {
            for j in 0..3 {
                let diff = (m[i][j] - fd[i][j]).abs();
                assert!(
                    diff < 1e-7 * scale,
                    "M[{i}][{j}] {} vs {}",
                    m[i][j],
                    fd[i][j]
                );
            }
        }
        let e = eigenvalues_3x3(&fd);
        let trace: f64 = (0..3).map(|i| fd[i][i]).sum();
        let sum: f64 = e.iter().map(|l| l.re).sum();
        assert!((sum - trace).abs() < 1e-9 * (1.0 + trace.abs()), "{e:?}");
        let det = fd[0][0] * (fd[1][1] * fd[2][2] - fd[1][2] * fd[2][1])
            - fd[0][1] * (fd[1][0] * fd[2][2] - fd[1][2] * fd[2][0])
            + fd[0][2] * (fd[1][0] * fd[2][1] - fd[1][1] * fd[2][0]);
        let product = e.iter().map(|l| l.modulus()).product::<f64>() * det.signum();
        assert!((product - det).abs() < 1e-9 * det.abs(), "{e:?} det {det}");
        let fl = floquet(&g, y0).expect("floquet");
        assert!(fl.stable && fl.floquet_max < 1.0, "{fl:?}");
        assert!(
            (fl.floquet_max - e[0].modulus()).abs() < 1e-6,
            "{fl:?} {e:?}"
        );
        // Converged in the steps: four times as many change floquet_max by under 1e-6.
        let finer = eigenvalues_3x3(&monodromy(&g, y0, 4 * steps).expect("monodromy").1);
        let change = (finer[0].modulus() - fl.floquet_max).abs();
        assert!(change < 1e-6 * fl.floquet_max, "{change} {fl:?}");
    }
}

/// `point --all-orbits` for the soft bot at `f_hz` (eta 0.02): the whole JSON.
fn soft_point_all_orbits(f_hz: f64) -> Value {
    let f = f_hz.to_string();
    let args = [
        "point",
        "--stiffness-mnm",
        "1.5",
        "--mu",
        "0.5",
        "--eta",
        "0.02",
        "--freq-hz",
        f.as_str(),
        "--all-orbits",
    ];
    common::json(&args)
}

/// (mean_w, n_min, stable, floquet_max) of each entry of `orbits`, checking its fields.
fn entries(v: &Value) -> Vec<(f64, f64, bool, f64)> {
    let orbits = v["orbits"].as_array().expect("orbits is a list");
    orbits
        .iter()
        .map(|o| {
            assert_eq!(o["regime"], "contact", "{o}");
            let number = |key: &str| o[key].as_f64().unwrap_or(f64::NAN);
            let stable = o["stable"].as_bool().expect("stable is a boolean");
            assert!(number("mean_velocity_mm_s").is_finite(), "{o}");
            (
                number("mean_w"),
                number("n_min"),
                stable,
                number("floquet_max"),
            )
        })
        .collect()
}

/// At 7.65 Hz the soft weakly damped bot has three orbits in contact: two stable ones (the
/// slow one the point solver finds, and one about 6.7 times faster) and an unstable one
/// between them, with floquet_max > 1.
#[test]
fn two_stable_orbits_coexist_at_7_65_hz() {
    let v = soft_point_all_orbits(7.65);
    let orbits = entries(&v);
    assert_eq!(orbits.len(), 3, "{}", v["orbits"]);
    let stable: Vec<bool> = orbits.iter().map(|o| o.2).collect();
    assert_eq!(stable, [true, false, true], "{}", v["orbits"]);
    for &(mean_w, n_min, stable, floquet_max) in &orbits {
        assert!(n_min > 0.0 && mean_w > 0.0);
        assert_eq!(stable, floquet_max < 1.0);
    }
    assert!(orbits[1].3 > 1.05, "middle orbit {:?}", orbits[1]);
    assert!(orbits[2].0 > 5.0 * orbits[0].0, "{orbits:?}");
    // The slow orbit is the point solver's own.
    let full = v["full"]["mean_w"].as_f64().expect("full.mean_w");
    assert!(
        (orbits[0].0 - full).abs() < 1e-9 * full,
        "{orbits:?} {full}"
    );
}

/// The Floquet multipliers of each of the three orbits against the central-difference
/// monodromy matrix; each stable orbit attracts the states near it: 300 periods of RK4
/// from its state perturbed by 1e-3 return (stroboscopically) to it, while the unstable
/// orbit's perturbed state leaves it for one of the stable ones.
#[test]
fn stable_orbits_attract_and_the_middle_one_repels() {
    let bot = soft_bot();
    let drive = Drive {
        freq_hz: 7.65,
        amplitude: Amplitude::Eta(0.02),
    };
    let all = all_orbits(&bot, &drive, None).expect("valid bot");
    assert_eq!(all.orbits.len(), 3);
    let g = Groups::new(&bot, 7.65, 0.02);
    let steps = floquet_steps(&g).expect("steps");
    let m = Model::new(&g);
    let distance =
        |a: [f64; 3], b: [f64; 3]| (0..3).map(|i| (a[i] - b[i]).abs()).fold(0.0, f64::max);
    let stable_states: Vec<[f64; 3]> = all
        .orbits
        .iter()
        .filter(|o| o.stable)
        .map(|o| o.state)
        .collect();
    for orbit in &all.orbits {
        let fd = finite_difference_monodromy(&g, orbit.state, steps, 1e-6);
        let fd_max = eigenvalues_3x3(&fd)[0].modulus();
        assert!(
            (fd_max - orbit.floquet_max).abs() < 1e-6,
            "{fd_max} vs {orbit:?}"
        );
        let mut y = orbit.state;
        for (i, v) in y.iter_mut().enumerate() {
            *v += if i == 1 { -1e-3 } else { 1e-3 };
        }
        for _ in 0..300 {
            y = one_period(&m, y, steps).0;
        }
        if orbit.stable {
            assert!(distance(y, orbit.state) < 1e-6, "{y:?} vs {orbit:?}");
        } else {
            assert!(distance(y, orbit.state) > 1e-2, "{y:?} vs {orbit:?}");
            let nearest = stable_states
                .iter()
                .map(|s| distance(y, *s))
                .fold(f64::INFINITY, f64::min);
            assert!(nearest < 1e-6, "{y:?} ends on no stable orbit");
        }
    }
}

/// The fold where the slow branch turns back (about 7.594 Hz) is where the orbits appear:
/// 0.01 Hz below it one orbit in contact (the fast one), 0.01 Hz above it three. The
/// coexistence of two stable orbits ends where the fast one loses contact (near 7.77 Hz):
/// at 7.74 Hz two stable orbits, at 7.82 Hz one (beside the unstable one, still in contact).
#[test]
fn folds_bracket_the_coexistence() {
    let bot = soft_bot();
    let drive = |f_hz: f64| Drive {
        freq_hz: f_hz,
        amplitude: Amplitude::Eta(0.02),
    };
    let at = all_orbits(&bot, &drive(7.65), None).expect("valid bot");
    let fold = at
        .folds_hz
        .iter()
        .copied()
        .find(|f| (7.5..7.65).contains(f))
        .expect("a fold below 7.65 Hz");
    assert!((7.58..7.61).contains(&fold), "{:?}", at.folds_hz);
    let below = entries(&soft_point_all_orbits(fold - 0.01));
    let above = entries(&soft_point_all_orbits(fold + 0.01));
    assert_eq!(below.len(), 1, "{below:?}");
    assert!(below[0].2 && below[0].1 < 0.3, "the fast orbit: {below:?}");
    assert_eq!(above.len(), 3, "{above:?}");
    let stable_count = |o: &[(f64, f64, bool, f64)]| o.iter().filter(|e| e.2).count();
    assert_eq!(stable_count(&above), 2, "{above:?}");
    let late = entries(&soft_point_all_orbits(7.74));
    assert_eq!((late.len(), stable_count(&late)), (3, 2), "{late:?}");
    let past = entries(&soft_point_all_orbits(7.82));
    assert_eq!((past.len(), stable_count(&past)), (2, 1), "{past:?}");
}

/// The paper's prototype has a unique stable orbit: exactly one entry, the point solver's.
#[test]
fn prototype_has_exactly_one_orbit() {
    for (f, eta) in [("7", "0.05"), ("21", "0.1"), ("14", "0.2")] {
        let v = common::json(&["point", "--freq-hz", f, "--eta", eta, "--all-orbits"]);
        let orbits = entries(&v);
        assert_eq!(orbits.len(), 1, "{f} Hz: {}", v["orbits"]);
        let full = v["full"]["mean_w"].as_f64().expect("full.mean_w");
        assert!(
            (orbits[0].0 - full).abs() < 1e-9 * full.abs(),
            "{orbits:?} {full}"
        );
        assert!(orbits[0].2 && orbits[0].3 < 1.0, "{orbits:?}");
    }
}
