//! Numerical building blocks, one method per file, private to the crate: Fourier grids and
//! spectral differentiation, dense LU, complex arithmetic, classical RK4, adaptive DOP853, the Illinois
//! variant of regula falsi, Nelder–Mead's simplex; and the
//! vectorisable dot products they share.

pub(crate) mod complex;
pub(crate) mod dop853;
pub(crate) mod fourier;
pub(crate) mod lu;
pub(crate) mod nelder_mead;
pub(crate) mod regula_falsi;
pub(crate) mod rk4;

/// Partial sums in the dot products: eight independent running sums, so that the compiler
/// vectorises the loop and the additions do not wait on one another (a single running sum
/// must be added in order and cannot be vectorised).
const PARTIAL_SUMS: usize = 8;

/// Dot product of two slices of the same length (the shorter one's length otherwise).
#[inline]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    let len = a.len().min(b.len());
    let (a, b) = (&a[..len], &b[..len]);
    let mut sums = [0.0_f64; PARTIAL_SUMS];
    let (a_chunks, b_chunks) = (a.chunks_exact(PARTIAL_SUMS), b.chunks_exact(PARTIAL_SUMS));
    let (a_rest, b_rest) = (a_chunks.remainder(), b_chunks.remainder());
    for (x, y) in a_chunks.zip(b_chunks) {
        for ((sum, xk), yk) in sums.iter_mut().zip(x).zip(y) {
            *sum += xk * yk;
        }
    }
    let mut rest = 0.0;
    for (x, y) in a_rest.iter().zip(b_rest) {
        rest += x * y;
    }
    add_partial_sums(&sums) + rest
}

/// The dot products of `a` and of `b` with the same `f`, in one pass over `f`.
#[inline]
pub(crate) fn dot_pair(a: &[f64], b: &[f64], f: &[f64]) -> (f64, f64) {
    let len = a.len().min(b.len()).min(f.len());
    let (a, b, f) = (&a[..len], &b[..len], &f[..len]);
    let mut sums_a = [0.0_f64; PARTIAL_SUMS];
    let mut sums_b = [0.0_f64; PARTIAL_SUMS];
    let chunks = a
        .chunks_exact(PARTIAL_SUMS)
        .zip(b.chunks_exact(PARTIAL_SUMS))
        .zip(f.chunks_exact(PARTIAL_SUMS));
    for ((x, y), z) in chunks {
        for k in 0..PARTIAL_SUMS {
            sums_a[k] += x[k] * z[k];
            sums_b[k] += y[k] * z[k];
        }
    }
    let tail = len - len % PARTIAL_SUMS;
    let (mut rest_a, mut rest_b) = (0.0, 0.0);
    for ((x, y), z) in a[tail..].iter().zip(&b[tail..]).zip(&f[tail..]) {
        rest_a += x * z;
        rest_b += y * z;
    }
    (
        add_partial_sums(&sums_a) + rest_a,
        add_partial_sums(&sums_b) + rest_b,
    )
}

/// The partial sums added pairwise.
#[inline]
fn add_partial_sums(s: &[f64; PARTIAL_SUMS]) -> f64 {
    ((s[0] + s[1]) + (s[2] + s[3])) + ((s[4] + s[5]) + (s[6] + s[7]))
}
