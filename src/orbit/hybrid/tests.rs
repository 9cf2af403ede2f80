use super::*;
use crate::model::params::BotParams;

/// The prototype with mu = 1 s/m at 15 Hz and eta = 1: a period-1 hopping orbit, in the
/// air 44% of the time (at the prototype's mu = 5 s/m the landing meets the singular
/// force balance).
fn hopping_groups() -> Groups {
    let bot = BotParams::from_ui(10.5, 8.0, 1.0, 3.5, 35.2, 9.81).unwrap();
    Groups::new(&bot, 15.0, 1.0)
}

/// The Jacobian of the stroboscopic map with the saltation terms equals central
/// differences of the map itself (steps 1e-6, so the differences' truncation error is
/// about 1e-12 and their rounding error about 1e-10), on a state that hops during the
/// period; without the saltation terms it would not.
#[test]
fn saltation_jacobian_matches_finite_differences() {
    let g = hopping_groups();
    let (flow, _) = default_flow(&g).unwrap();
    let orbit = hybrid_attractor(&g, None).unwrap();
    assert_eq!(orbit.regime, Regime::Hopping, "{orbit:?}");
    for y in [
        orbit.y0,
        [orbit.y0[0] + 0.01, orbit.y0[1] - 0.02, orbit.y0[2]],
    ] {
        let run = flow.run(0.0, y, 1, true, None).unwrap();
        assert!(run.lift_offs >= 1);
        let jac = run.jacobian.unwrap();
        let mut worst: f64 = 0.0;
        for j in 0..3 {
            let d = 1e-6 * (1.0 + y[j].abs());
            let (mut a, mut b) = (y, y);
            a[j] += d;
            b[j] -= d;
            let ea = flow.run(0.0, a, 1, false, None).unwrap().end;
            let eb = flow.run(0.0, b, 1, false, None).unwrap().end;
            for i in 0..3 {
                let fd = (ea[i] - eb[i]) / (2.0 * d);
                let err = (fd - jac[i][j]).abs() / (1.0 + jac[i][j].abs());
                worst = worst.max(err);
            }
        }
        assert!(worst < 1e-5, "Jacobian vs central differences: {worst:e}");
    }
}

/// The closed-form flight solves q'' = (1 - eta sin tau) / gamma with v = q'.
#[test]
fn flight_is_the_free_fall_relative_to_the_shaker() {
    let g = hopping_groups();
    let (flow, _) = default_flow(&g).unwrap();
    let (tau0, q0, v0) = (0.7, -0.3, -2.0);
    for s in [0.1, 1.0, 3.0] {
        let e = 1e-4;
        let (qp, _) = flow.flight(tau0, q0, v0, s + e);
        let (q, v) = flow.flight(tau0, q0, v0, s);
        let (qm, _) = flow.flight(tau0, q0, v0, s - e);
        let acc = (qp - 2.0 * q + qm) / (e * e);
        let want = (1.0 - g.eta * (tau0 + s).sin()) / g.gamma;
        assert!(
            (acc - want).abs() < 1e-5 * (1.0 + want.abs()),
            "{acc} vs {want}"
        );
        assert!(((qp - qm) / (2.0 * e) - v).abs() < 1e-6 * (1.0 + v.abs()));
    }
}

/// The spectral radius of matrices with known eigenvalues.
#[test]
fn spectral_radius_of_known_matrices() {
    let diag = [[0.5, 0.0, 0.0], [0.0, -0.9, 0.0], [0.0, 0.0, 0.1]];
    assert!((spectral_radius(&diag) - 0.9).abs() < 1e-12);
    // A rotation by 60 degrees scaled by 0.8, and 0.3.
    let (c, s) = (0.8 * 0.5, 0.8 * 3f64.sqrt() / 2.0);
    let rot = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 0.3]];
    assert!((spectral_radius(&rot) - 0.8).abs() < 1e-12);
}
