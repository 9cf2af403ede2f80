//! Dense LU factorisation with partial pivoting, for Newton steps on small systems.

use std::fmt;

/// Why [`solve_in_place`] has no solution to give.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LuError {
    /// The slices do not hold an `n x n` matrix and `n` right-hand-side entries.
    DimensionMismatch {
        /// The order asked for.
        n: usize,
        /// Entries in the matrix slice (should be n²).
        matrix_len: usize,
        /// Entries in the right-hand side (should be n).
        rhs_len: usize,
    },
    /// The pivot of this column is zero or not finite: the matrix is singular.
    SingularPivot {
        /// Column (from 0) where elimination found no usable pivot.
        column: usize,
    },
    /// Elimination went through but the solution is not finite (the matrix is
    /// numerically singular, or the right-hand side was not finite).
    NonFiniteSolution,
}

impl fmt::Display for LuError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LuError::DimensionMismatch {
                n,
                matrix_len,
                rhs_len,
            } => write!(
                f,
                "LU of order {n} needs {} matrix entries and {n} right-hand-side entries, \
                 got {matrix_len} and {rhs_len}",
                n.saturating_mul(*n)
            ),
            LuError::SingularPivot { column } => {
                write!(
                    f,
                    "singular matrix: no nonzero finite pivot in column {column}"
                )
            }
            LuError::NonFiniteSolution => {
                write!(f, "the solution of the linear system is not finite")
            }
        }
    }
}

impl std::error::Error for LuError {}

/// Factorise the row-major `n x n` matrix `a` in place (L below the diagonal with unit
/// diagonal, U on and above) and solve `a x = b` in place of `b`. Errors when the slices
/// do not match `n` (checked in every build), when a pivot is zero or not finite (the
/// matrix is singular), or when the solution is not finite.
pub fn solve_in_place(a: &mut [f64], b: &mut [f64], n: usize) -> Result<(), LuError> {
    if n.checked_mul(n) != Some(a.len()) || b.len() != n {
        return Err(LuError::DimensionMismatch {
            n,
            matrix_len: a.len(),
            rhs_len: b.len(),
        });
    }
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
            return Err(LuError::SingularPivot { column: col });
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
    if b.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(LuError::NonFiniteSolution)
    }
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
        assert_eq!(solve_in_place(&mut a, &mut b, 3), Ok(()));
        for (x, want) in b.iter().zip([1.0, -2.0, 3.0]) {
            assert!((x - want).abs() < 1e-14, "{x} vs {want}");
        }
    }

    #[test]
    fn reports_a_singular_matrix() {
        let mut a = vec![1.0, 2.0, 2.0, 4.0];
        let mut b = vec![1.0, 2.0];
        assert_eq!(
            solve_in_place(&mut a, &mut b, 2),
            Err(LuError::SingularPivot { column: 1 })
        );
    }

    /// Slices that do not match the order are an error in release builds too, not an
    /// out-of-bounds panic or a silently wrong answer.
    #[test]
    fn reports_mismatched_dimensions() {
        let mismatch = |a_len: usize, b_len: usize, n: usize| {
            let (mut a, mut b) = (vec![1.0; a_len], vec![1.0; b_len]);
            solve_in_place(&mut a, &mut b, n)
        };
        for (a_len, b_len, n) in [(4, 3, 2), (3, 2, 2), (9, 2, 2), (0, 0, usize::MAX)] {
            assert_eq!(
                mismatch(a_len, b_len, n),
                Err(LuError::DimensionMismatch {
                    n,
                    matrix_len: a_len,
                    rhs_len: b_len
                })
            );
        }
        assert_eq!(
            mismatch(0, 0, 0),
            Ok(()),
            "the empty system is solved trivially"
        );
    }
}
