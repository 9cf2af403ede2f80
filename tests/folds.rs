//! Floquet stability, pseudo-arclength continuation in f around folds, and the coexisting
//! orbits of a soft weakly damped bot (issue 15, item 2).

use bristlebot::model::groups::Groups;
use bristlebot::orbit::collocation::periodic_orbit;
use bristlebot::orbit::floquet::{
    eigenvalues_3x3, finite_difference_monodromy, floquet, floquet_steps, monodromy,
};
use bristlebot::BotParams;

/// The soft weakly damped bot: M 10.5 g, L 8 mm, k 1.5 mN·m, alpha 35.2°, mu 0.5.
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
    }
}
