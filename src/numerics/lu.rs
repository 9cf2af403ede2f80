//! Dense LU factorisation with partial pivoting, for Newton steps on small systems.

/// Factorise the row-major `n x n` matrix `a` in place (L below the diagonal with unit
/// diagonal, U on and above) and solve `a x = b` in place of `b`.
/// Returns `false` when a pivot is zero or not finite (the matrix is singular).
pub fn solve_in_place(a: &mut [f64], b: &mut [f64], n: usize) -> bool {
    debug_assert_eq!(a.len(), n * n);
    debug_assert_eq!(b.len(), n);
    for col in 0..n {
        let mut pivot_row = col;
        let mut pivot_abs = a[col * n + col].abs();
        for row in col + 1..n {
            let v = a[row * n + col].abs();
            if v > pivot_abs {
                pivot_abs = v;
                pivot_row = row;
            }
        }
        if !(pivot_abs > 0.0 && pivot_abs.is_finite()) {
            return false;
        }
        if pivot_row != col {
            for k in 0..n {
                a.swap(col * n + k, pivot_row * n + k);
            }
            b.swap(col, pivot_row);
        }
        let inv = 1.0 / a[col * n + col];
        let (upper, lower) = a.split_at_mut((col + 1) * n);
        let pivot = &upper[col * n..col * n + n];
        for (r, row) in lower.chunks_exact_mut(n).enumerate() {
            let factor = row[col] * inv;
            if factor != 0.0 {
                row[col] = factor;
                for k in col + 1..n {
                    row[k] -= factor * pivot[k];
                }
                b[col + 1 + r] -= factor * b[col];
            }
        }
    }
    for row in (0..n).rev() {
        let mut sum = b[row];
        for k in row + 1..n {
            sum -= a[row * n + k] * b[k];
        }
        b[row] = sum / a[row * n + row];
    }
    b.iter().all(|v| v.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 3x3 system whose solution (1, -2, 3) was chosen first and the right-hand side
    /// computed from it by hand; a pivot swap is needed at the first column.
    #[test]
    fn solves_a_system_needing_a_pivot() {
        let mut a = vec![0.0, 2.0, 1.0, 1.0, 1.0, 1.0, 4.0, -1.0, 2.0];
        // b = A (1, -2, 3)
        let mut b = vec![-4.0 + 3.0, 1.0 - 2.0 + 3.0, 4.0 + 2.0 + 6.0];
        assert!(solve_in_place(&mut a, &mut b, 3));
        for (x, want) in b.iter().zip([1.0, -2.0, 3.0]) {
            assert!((x - want).abs() < 1e-14, "{x} vs {want}");
        }
    }

    #[test]
    fn reports_a_singular_matrix() {
        let mut a = vec![1.0, 2.0, 2.0, 4.0];
        let mut b = vec![1.0, 2.0];
        assert!(!solve_in_place(&mut a, &mut b, 2));
    }
}
