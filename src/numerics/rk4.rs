//! Classical fourth-order Runge-Kutta with fixed steps, for the shooting cross-check.

/// Advance `y` from `t0` over `steps` equal steps of size `h` with the classical RK4 scheme
///
///   k1 = f(t, y), k2 = f(t + h/2, y + h k1/2), k3 = f(t + h/2, y + h k2/2),
///   k4 = f(t + h, y + h k3),  y <- y + h (k1 + 2 k2 + 2 k3 + k4) / 6
///
/// (global error O(h⁴)). `observe(t, y)` is called at the start and after every step.
pub fn integrate<const D: usize>(
    f: impl Fn(f64, &[f64; D]) -> [f64; D],
    t0: f64,
    mut y: [f64; D],
    h: f64,
    steps: usize,
    mut observe: impl FnMut(f64, &[f64; D]),
) -> [f64; D] {
    let axpy = |y: &[f64; D], a: f64, k: &[f64; D]| -> [f64; D] {
        let mut out = *y;
        for i in 0..D {
            out[i] += a * k[i];
        }
        out
    };
    let mut t = t0;
    observe(t, &y);
    for step in 0..steps {
        let k1 = f(t, &y);
        let k2 = f(t + 0.5 * h, &axpy(&y, 0.5 * h, &k1));
        let k3 = f(t + 0.5 * h, &axpy(&y, 0.5 * h, &k2));
        let k4 = f(t + h, &axpy(&y, h, &k3));
        for i in 0..D {
            y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        t = t0 + h * (step + 1) as f64;
        observe(t, &y);
    }
    y
}

#[cfg(test)]
mod tests {
    use super::*;

    /// y' = -y from y(0) = 1 has y(1) = e^{-1}; the error must shrink 16-fold when the
    /// step is halved (fourth order), within 10% since the asymptotic regime is reached.
    #[test]
    fn converges_at_fourth_order() {
        let exact = (-1.0_f64).exp();
        let err = |steps: usize| {
            let y = integrate(
                |_, y: &[f64; 1]| [-y[0]],
                0.0,
                [1.0],
                1.0 / steps as f64,
                steps,
                |_, _| {},
            );
            (y[0] - exact).abs()
        };
        let ratio = err(20) / err(40);
        assert!((ratio - 16.0).abs() < 1.6, "ratio {ratio}");
    }
}
