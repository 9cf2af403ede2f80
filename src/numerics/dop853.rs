//! DOP853: Dormand and Prince's explicit Runge-Kutta method of order 8, one adaptive step.
//!
//! The step carries embedded error estimates of orders 5 and 3 for the step-size control.
//!
//! The coefficients are those of Hairer, Norsett and Wanner, "Solving Ordinary Differential
//! Equations I" (2nd ed., Springer 1993), section II.10, as in Hairer's code `dop853.f`;
//! the error estimate combines the fifth- and third-order embedded solutions as that code
//! does:
//!
//!   err = |h| e5² / sqrt(e5² + 0.01 e3²) / sqrt(n),
//!
//! e5 and e3 the two estimates' norms over the controlled components, each scaled by
//! atol + rtol max(|y|, |y_new|). A step is accepted when err <= 1 and the next step is
//! h (0.9 err^(-1/8)), clamped to a factor 0.2..5 (0.2..1 after a rejection).

/// Stages of one step (the derivative at the step's end is the next step's first stage).
pub const STAGES: usize = 12;

/// Nodes c_i.
const C: [f64; 12] = [
    0.0,
    0.05260015195876773,
    0.0789002279381516,
    0.1183503419072274,
    0.2816496580927726,
    0.3333333333333333,
    0.25,
    0.3076923076923077,
    0.6512820512820513,
    0.6,
    0.8571428571428571,
    1.0,
];
/// The Runge-Kutta matrix a_ij, row i the stage's weights of stages 0..i.
const A: [[f64; 12]; 12] = [
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [
        0.05260015195876773,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.0197250569845379,
        0.0591751709536137,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.02958758547680685,
        0.0,
        0.08876275643042054,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.2413651341592667,
        0.0,
        -0.8845494793282861,
        0.924834003261792,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.037037037037037035,
        0.0,
        0.0,
        0.17082860872947386,
        0.12546768756682242,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.037109375,
        0.0,
        0.0,
        0.17025221101954405,
        0.06021653898045596,
        -0.017578125,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.03709200011850479,
        0.0,
        0.0,
        0.17038392571223998,
        0.10726203044637328,
        -0.015319437748624402,
        0.008273789163814023,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.6241109587160757,
        0.0,
        0.0,
        -3.3608926294469414,
        -0.868219346841726,
        27.59209969944671,
        20.154067550477894,
        -43.48988418106996,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.47766253643826434,
        0.0,
        0.0,
        -2.4881146199716677,
        -0.590290826836843,
        21.230051448181193,
        15.279233632882423,
        -33.28821096898486,
        -0.020331201708508627,
        0.0,
        0.0,
        0.0,
    ],
    [
        -0.9371424300859873,
        0.0,
        0.0,
        5.186372428844064,
        1.0914373489967295,
        -8.149787010746927,
        -18.52006565999696,
        22.739487099350505,
        2.4936055526796523,
        -3.0467644718982196,
        0.0,
        0.0,
    ],
    [
        2.273310147516538,
        0.0,
        0.0,
        -10.53449546673725,
        -2.0008720582248625,
        -17.9589318631188,
        27.94888452941996,
        -2.8589982771350235,
        -8.87285693353063,
        12.360567175794303,
        0.6433927460157636,
        0.0,
    ],
];
/// The eighth-order weights b_i.
const B: [f64; 12] = [
    0.054293734116568765,
    0.0,
    0.0,
    0.0,
    0.0,
    4.450312892752409,
    1.8915178993145003,
    -5.801203960010585,
    0.3111643669578199,
    -0.1521609496625161,
    0.20136540080403034,
    0.04471061572777259,
];
/// The fifth-order error estimate's weights.
const E5: [f64; 12] = [
    0.01312004499419488,
    0.0,
    0.0,
    0.0,
    0.0,
    -1.2251564463762044,
    -0.4957589496572502,
    1.6643771824549864,
    -0.35032884874997366,
    0.3341791187130175,
    0.08192320648511571,
    -0.022355307863886294,
];
/// The third-order error estimate's weights.
const E3: [f64; 12] = [
    -0.18980075407240762,
    0.0,
    0.0,
    0.0,
    0.0,
    4.450312892752409,
    1.8915178993145003,
    -5.801203960010585,
    -0.4226823213237919,
    -0.1521609496625161,
    0.20136540080403034,
    0.02265179219836082,
];

/// Safety factor of the step-size controller.
const SAFETY: f64 = 0.9;
/// Smallest and largest factors by which one step may change the next.
const MIN_FACTOR: f64 = 0.2;
const MAX_FACTOR: f64 = 5.0;

/// What one step of [`step`] gives: the state at the step's end and its scaled error norm
/// (<= 1: acceptable). The step spends `STAGES - 1` evaluations of f.
#[derive(Debug, Clone, Copy)]
pub struct Step<const D: usize> {
    /// The eighth-order solution at t + h.
    pub end: [f64; D],
    /// The scaled error norm of the first `controlled` components.
    pub error: f64,
}

/// One DOP853 step of length `h` from (`t`, `y`), `k1` = f(t, y) given. The error is
/// measured on the first `controlled` components only (the others, such as variational
/// equations, ride along), each scaled by `atol + rtol max(|y_i|, |end_i|)`.
pub fn step<const D: usize>(
    f: &mut impl FnMut(f64, &[f64; D]) -> [f64; D],
    t: f64,
    y: &[f64; D],
    k1: &[f64; D],
    h: f64,
    controlled: usize,
    (rtol, atol): (f64, f64),
) -> Step<D> {
    let mut k = [[0.0; D]; STAGES];
    k[0] = *k1;
    for i in 1..STAGES {
        let mut yi = *y;
        for (j, kj) in k.iter().enumerate().take(i) {
            let a = A[i][j];
            if a != 0.0 {
                for (v, d) in yi.iter_mut().zip(kj) {
                    *v += h * a * d;
                }
            }
        }
        k[i] = f(t + C[i] * h, &yi);
    }
    let mut end = *y;
    let (mut e5, mut e3) = (0.0, 0.0);
    for c in 0..D {
        let (mut sb, mut s5, mut s3) = (0.0, 0.0, 0.0);
        for (i, ki) in k.iter().enumerate() {
            sb += B[i] * ki[c];
            s5 += E5[i] * ki[c];
            s3 += E3[i] * ki[c];
        }
        end[c] += h * sb;
        if c < controlled {
            let scale = atol + rtol * y[c].abs().max(end[c].abs());
            e5 += (s5 / scale).powi(2);
            e3 += (s3 / scale).powi(2);
        }
    }
    let denominator = e5 + 0.01 * e3;
    let error = if denominator > 0.0 {
        h.abs() * e5 / (denominator * controlled.max(1) as f64).sqrt()
    } else {
        0.0
    };
    Step { end, error }
}

/// The next step length after a step of length `h` with error norm `error`: grown or
/// shrunk by 0.9 error^(-1/8) within 0.2..5 (at most 1 right after a rejection, as
/// `rejected` says).
pub fn next_step_length(h: f64, error: f64, rejected: bool) -> f64 {
    let factor = if error > 0.0 && error.is_finite() {
        SAFETY * error.powf(-1.0 / 8.0)
    } else if error == 0.0 {
        MAX_FACTOR
    } else {
        MIN_FACTOR
    };
    let max = if rejected { 1.0 } else { MAX_FACTOR };
    h * factor.clamp(MIN_FACTOR, max)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Integrate y' = f over [0, t_end] with fixed steps h = t_end / n.
    fn fixed<const D: usize>(
        mut f: impl FnMut(f64, &[f64; D]) -> [f64; D],
        y0: [f64; D],
        t_end: f64,
        n: usize,
    ) -> [f64; D] {
        let h = t_end / n as f64;
        let mut y = y0;
        for i in 0..n {
            let t = h * i as f64;
            let k1 = f(t, &y);
            y = step(&mut f, t, &y, &k1, h, D, (1e-10, 1e-10)).end;
        }
        y
    }

    /// The order conditions of the weights up to order 8 for the quadrature part
    /// (sum b_i c_i^(q-1) = 1/q) and the row sums c_i = sum_j a_ij hold to rounding:
    /// the table is the method's.
    #[test]
    fn weights_and_nodes_satisfy_the_quadrature_order_conditions() {
        for q in 1..=8 {
            let sum: f64 = (0..STAGES).map(|i| B[i] * C[i].powi(q - 1)).sum();
            assert!((sum - 1.0 / q as f64).abs() < 1e-14, "q = {q}: {sum}");
        }
        for i in 0..STAGES {
            let row: f64 = A[i].iter().sum();
            assert!((row - C[i]).abs() < 1e-14, "row {i}: {row} vs {}", C[i]);
        }
        // The embedded estimates vanish on constants (they are differences of solutions).
        assert!(E5.iter().sum::<f64>().abs() < 1e-14);
        assert!(E3.iter().sum::<f64>().abs() < 1e-14);
    }

    /// On y'' = -y (closed form cos t) the global error at t = 2 pi falls at the method's
    /// order: halving h from 2 pi / 8 to 2 pi / 16 divides it by 2^8 = 256 within a
    /// factor 2 (the asymptotic regime; finer steps reach rounding).
    #[test]
    fn the_global_error_falls_at_order_eight() {
        let tau = std::f64::consts::TAU;
        let f = |_t: f64, y: &[f64; 2]| [y[1], -y[0]];
        let error = |n| {
            let y = fixed(f, [1.0, 0.0], tau, n);
            (y[0] - 1.0).abs().max(y[1].abs())
        };
        let (coarse, fine) = (error(8), error(16));
        let ratio = coarse / fine;
        assert!(
            (128.0..=512.0).contains(&ratio),
            "errors {coarse:e}, {fine:e}: ratio {ratio}"
        );
    }

    /// A time-dependent right-hand side (y' = cos t, closed form sin t) checks the nodes:
    /// one step of 0.5 is off by 1.3e-12 (measured), one of 0.25 by 2^9 = 512 times less
    /// (the local error of an eighth-order quadrature falls as h^9), below 1e-13.
    #[test]
    fn nodes_enter_the_time_argument() {
        let mut f = |t: f64, _y: &[f64; 1]| [t.cos()];
        let k1 = f(0.0, &[0.0]);
        let s = step(&mut f, 0.0, &[0.0], &k1, 0.25, 1, (1e-10, 1e-10));
        assert!((s.end[0] - 0.25_f64.sin()).abs() < 1e-13, "{}", s.end[0]);
    }

    /// The controller shrinks after a large error and grows after a small one, within
    /// its bounds.
    #[test]
    fn the_controller_keeps_within_its_factors() {
        assert_eq!(next_step_length(1.0, 1e30, false), MIN_FACTOR);
        assert_eq!(next_step_length(1.0, 0.0, false), MAX_FACTOR);
        assert_eq!(next_step_length(1.0, 1e-30, true), 1.0);
        let h = next_step_length(1.0, 2.0, false);
        assert!(h < 1.0 && h > MIN_FACTOR);
    }
}
