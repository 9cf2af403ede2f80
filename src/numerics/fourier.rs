//! Trigonometric interpolation on an odd equispaced grid: spectral derivatives, coefficients, evaluation.
//!
//! A grid of N = 2K + 1 points tau_j = 2 pi j / N carries the unique trigonometric polynomial
//! of degree K through the samples; odd N avoids the ambiguous Nyquist mode.

use crate::numerics::{dot, dot_pair};
use std::f64::consts::TAU;

/// Grid points tau_j = 2 pi j / N.
pub fn grid(n: usize) -> Vec<f64> {
    (0..n).map(|j| TAU * j as f64 / n as f64).collect()
}

/// Circulant kernels of the first and second spectral derivative on an odd grid of `n`
/// points: (D f)_i = sum_j d1[(i - j) mod n] f_j, likewise d2, with
///
///   d1\[m\] = -(2/N) sum_{k=1..K} k sin(k m h),  d2\[m\] = -(2/N) sum_{k=1..K} k² cos(k m h)
///
/// (h = 2 pi / N), the exact derivatives of the interpolating trigonometric polynomial.
pub fn derivative_kernels(n: usize) -> (Vec<f64>, Vec<f64>) {
    debug_assert!(n % 2 == 1);
    let k_max = n / 2;
    let h = TAU / n as f64;
    let scale = -2.0 / n as f64;
    let mut d1 = vec![0.0; n];
    let mut d2 = vec![0.0; n];
    for m in 0..n {
        let (mut s1, mut s2) = (0.0, 0.0);
        for k in 1..=k_max {
            // k m mod n keeps the argument small, so sin/cos stay accurate.
            let (s, c) = (h * ((k * m) % n) as f64).sin_cos();
            let kf = k as f64;
            s1 += kf * s;
            s2 += kf * kf * c;
        }
        d1[m] = scale * s1;
        d2[m] = scale * s2;
    }
    (d1, d2)
}

/// A circulant matrix (D f)_i = sum_j kernel[(i - j) mod n] f_j stored so that each row is
/// one contiguous slice: the kernel reversed, twice over (2n entries), row i being entries
/// n - i to 2n - i. Products and the Jacobian's rows are then plain slice loops, which the
/// compiler vectorises, with no index arithmetic or bounds checks in the inner loop.
#[derive(Debug, Clone, PartialEq)]
pub struct Circulant {
    n: usize,
    rows: Vec<f64>,
}

impl Circulant {
    /// The circulant matrix of `kernel` (its first column).
    pub fn new(kernel: &[f64]) -> Self {
        let n = kernel.len();
        // rows[t] = kernel[(n - t) mod n]: row i, column j is rows[n - i + j].
        let reversed: Vec<f64> = (0..n).map(|t| kernel[(n - t) % n]).collect();
        let mut rows = reversed.clone();
        rows.extend_from_slice(&reversed);
        Circulant { n, rows }
    }

    /// The `n` entries of row `i` (i < n), columns 0 to n - 1.
    #[inline]
    pub fn row(&self, i: usize) -> &[f64] {
        &self.rows[self.n - i..2 * self.n - i]
    }

    /// out = D f (`f` and `out` of length n).
    pub fn apply(&self, f: &[f64], out: &mut [f64]) {
        for (i, o) in out.iter_mut().enumerate().take(self.n) {
            *o = dot(self.row(i), f);
        }
    }

    /// out = D f and other_out = E f for two circulants D (`self`) and E of the same order,
    /// in one pass over f per row.
    pub fn apply_pair(&self, other: &Circulant, f: &[f64], out: &mut [f64], other_out: &mut [f64]) {
        for (i, (o, e)) in out.iter_mut().zip(other_out).enumerate().take(self.n) {
            (*o, *e) = dot_pair(self.row(i), other.row(i), f);
        }
    }
}

/// Apply a circulant kernel once: out_i = sum_j kernel[(i - j) mod n] f_j (solvers keep a
/// [`Circulant`] instead of building one per product).
#[cfg(test)]
pub fn apply_circulant(kernel: &[f64], f: &[f64], out: &mut [f64]) {
    Circulant::new(kernel).apply(f, out);
}

/// Real Fourier coefficients of the interpolant f(tau) = a\[0\] + sum_k a\[k\] cos(k tau) +
/// b\[k\] sin(k tau), k = 1..K (b\[0\] = 0).
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    pub a: Vec<f64>,
    pub b: Vec<f64>,
}

impl Series {
    /// Coefficients from samples on the odd grid [`grid`]`(values.len())`:
    /// a0 = mean, a_k = (2/N) sum f_j cos(k tau_j), b_k = (2/N) sum f_j sin(k tau_j).
    pub fn from_samples(values: &[f64]) -> Self {
        let n = values.len();
        let k_max = n / 2;
        let h = TAU / n as f64;
        let mut a = vec![0.0; k_max + 1];
        let mut b = vec![0.0; k_max + 1];
        a[0] = values.iter().sum::<f64>() / n as f64;
        for k in 1..=k_max {
            let (mut sa, mut sb) = (0.0, 0.0);
            // (cos, sin) of k tau_j by rotation from j = 0: one sin_cos per harmonic
            // instead of one per sample; the rounding drift over N <= 513 steps is ~1e-14.
            let (step_s, step_c) = (h * k as f64).sin_cos();
            let (mut c, mut s) = (1.0_f64, 0.0_f64);
            for v in values {
                sa += v * c;
                sb += v * s;
                let next_c = c * step_c - s * step_s;
                s = s * step_c + c * step_s;
                c = next_c;
            }
            a[k] = 2.0 * sa / n as f64;
            b[k] = 2.0 * sb / n as f64;
        }
        Series { a, b }
    }

    /// Highest harmonic K.
    pub fn degree(&self) -> usize {
        self.a.len() - 1
    }

    /// Value and first two derivatives at `tau`.
    pub fn eval3(&self, tau: f64) -> (f64, f64, f64) {
        let (mut v, mut d1, mut d2) = (self.a[0], 0.0, 0.0);
        let (s1, c1) = tau.sin_cos();
        let (mut s, mut c) = (s1, c1);
        for k in 1..self.a.len() {
            let kf = k as f64;
            let term = self.a[k] * c + self.b[k] * s;
            v += term;
            d1 += kf * (self.b[k] * c - self.a[k] * s);
            d2 -= kf * kf * term;
            // angle addition: (k+1) tau from k tau and tau
            let next_s = s * c1 + c * s1;
            c = c * c1 - s * s1;
            s = next_s;
        }
        (v, d1, d2)
    }

    /// Value at `tau`.
    pub fn eval(&self, tau: f64) -> f64 {
        self.eval3(tau).0
    }

    /// Largest amplitude sqrt(a_k² + b_k²) among harmonics k >= `from`.
    pub fn tail_amplitude(&self, from: usize) -> f64 {
        self.band_amplitude(from, self.degree())
    }

    /// Largest amplitude sqrt(a_k² + b_k²) among harmonics `from` <= k <= `to` (k >= 1,
    /// and at most the degree).
    pub fn band_amplitude(&self, from: usize, to: usize) -> f64 {
        (from.max(1)..=to.min(self.degree()))
            .map(|k| self.a[k].hypot(self.b[k]))
            .fold(0.0, f64::max)
    }

    /// Largest amplitude among all harmonics k >= 1.
    pub fn oscillation_amplitude(&self) -> f64 {
        self.tail_amplitude(1)
    }

    /// Samples of the interpolant on an odd grid of `n` points (n may differ from the
    /// original grid: harmonics above the new degree are dropped, missing ones are zero).
    pub fn resample(&self, n: usize) -> Vec<f64> {
        grid(n).into_iter().map(|t| self.eval(t)).collect()
    }

    /// The periodic antiderivative of the oscillating part (zero mean, the mean a0 left out):
    /// the integral of a_k cos(k tau) + b_k sin(k tau) is (a_k sin(k tau) - b_k cos(k tau)) / k.
    pub fn periodic_antiderivative(&self) -> Series {
        let mut int = Series {
            a: vec![0.0; self.a.len()],
            b: vec![0.0; self.b.len()],
        };
        for k in 1..self.a.len() {
            int.a[k] = -self.b[k] / k as f64;
            int.b[k] = self.a[k] / k as f64;
        }
        int
    }

    /// The minimum of the interpolant over one period: (tau, value). Scans `oversample`
    /// points per grid cell, then polishes with Newton's method on f'(tau) = 0.
    pub fn minimum(&self, oversample: usize) -> (f64, f64) {
        let m = (2 * self.degree() + 1) * oversample.max(1);
        let (mut best_tau, mut best) = (0.0, f64::INFINITY);
        for j in 0..m {
            let t = TAU * j as f64 / m as f64;
            let v = self.eval(t);
            if v < best {
                best = v;
                best_tau = t;
            }
        }
        let step = TAU / m as f64;
        let mut t = best_tau;
        for _ in 0..8 {
            let (_, d1, d2) = self.eval3(t);
            if !(d2 > 0.0) {
                break;
            }
            let next = t - d1 / d2;
            if (next - best_tau).abs() > step {
                break;
            }
            t = next;
        }
        let v = self.eval(t);
        if v < best {
            (t.rem_euclid(TAU), v)
        } else {
            (best_tau, best)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// f = 0.3 + sin(tau) - 0.5 cos(3 tau): the zero-mean antiderivative of its oscillating
    /// part is -cos(tau) - (0.5 / 3) sin(3 tau), exact to rounding on an odd grid of 11.
    #[test]
    fn periodic_antiderivative_of_a_trig_polynomial() {
        const ROUNDING: f64 = 1e-12;
        let f: Vec<f64> = grid(11)
            .iter()
            .map(|t| 0.3 + t.sin() - 0.5 * (3.0 * t).cos())
            .collect();
        let int = Series::from_samples(&f).periodic_antiderivative();
        for t in [0.0, 0.4, 2.0, 5.5] {
            let exact = -f64::cos(t) - 0.5 / 3.0 * (3.0 * t).sin();
            assert!((int.eval(t) - exact).abs() < ROUNDING, "tau = {t}");
        }
    }

    /// f = 0.3 + sin(tau) - 0.5 cos(3 tau) is a degree-3 trigonometric polynomial, so on an
    /// odd grid of 9 or more points its spectral derivatives are exact to rounding:
    /// f' = cos(tau) + 1.5 sin(3 tau), f'' = -sin(tau) + 4.5 cos(3 tau).
    #[test]
    fn spectral_derivatives_are_exact_for_a_trig_polynomial() {
        const ROUNDING: f64 = 1e-12;
        let n = 11;
        let tau = grid(n);
        let f: Vec<f64> = tau
            .iter()
            .map(|t| 0.3 + t.sin() - 0.5 * (3.0 * t).cos())
            .collect();
        let (d1, d2) = derivative_kernels(n);
        let mut df = vec![0.0; n];
        let mut ddf = vec![0.0; n];
        apply_circulant(&d1, &f, &mut df);
        apply_circulant(&d2, &f, &mut ddf);
        for (i, t) in tau.iter().enumerate() {
            assert!((df[i] - (t.cos() + 1.5 * (3.0 * t).sin())).abs() < ROUNDING);
            assert!((ddf[i] - (-t.sin() + 4.5 * (3.0 * t).cos())).abs() < ROUNDING);
        }
        let series = Series::from_samples(&f);
        assert!((series.a[0] - 0.3).abs() < ROUNDING);
        assert!((series.b[1] - 1.0).abs() < ROUNDING);
        assert!((series.a[3] + 0.5).abs() < ROUNDING);
        assert!(series.tail_amplitude(4) < ROUNDING);
        // Between grid points the interpolant is the polynomial itself.
        let t = 0.123;
        assert!((series.eval(t) - (0.3 + t.sin() - 0.5 * (3.0 * t).cos())).abs() < ROUNDING);
    }

    /// Each stored row of a circulant is the kernel read at (i - j) mod n, and its product
    /// is the naive double sum (to rounding: the partial sums add in another order).
    #[test]
    fn circulant_rows_are_the_kernel_read_cyclically() {
        let n = 11;
        let kernel: Vec<f64> = (0..n)
            .map(|m| (m as f64 * 0.7).sin() + 0.1 * m as f64)
            .collect();
        let f: Vec<f64> = (0..n).map(|j| (j as f64 * 1.3).cos()).collect();
        let d = Circulant::new(&kernel);
        let mut out = vec![0.0; n];
        d.apply(&f, &mut out);
        for i in 0..n {
            let row = d.row(i);
            assert_eq!(row.len(), n);
            let mut naive = 0.0;
            for j in 0..n {
                assert_eq!(row[j], kernel[(n + i - j) % n], "row {i} column {j}");
                naive += kernel[(n + i - j) % n] * f[j];
            }
            assert!((out[i] - naive).abs() < 1e-14, "{} vs {naive}", out[i]);
        }
    }

    /// The minimum of 2 + cos(tau - 1) is 1 at tau = 1 + pi (closed form).
    #[test]
    fn finds_the_minimum_between_grid_points() {
        let f: Vec<f64> = grid(7).iter().map(|t| 2.0 + (t - 1.0).cos()).collect();
        let (tau, value) = Series::from_samples(&f).minimum(4);
        assert!((value - 1.0).abs() < 1e-14);
        assert!((tau - (1.0 + std::f64::consts::PI)).abs() < 1e-7);
    }
}
