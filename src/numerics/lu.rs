//! Dense LU factorisation with partial pivoting, for Newton steps on small systems.
//!
//! [`factor_in_place`] computes P A = L U once and [`solve_factored`] solves with those
//! factors for any number of right-hand sides, so a Newton solver can reuse one
//! factorisation for several (chord) steps; [`solve_in_place`] does both at once.

use crate::numerics::dot;
use std::fmt;

/// Why a factorisation or a solve has no result to give.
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
    /// The pivot record does not have one entry per column of the `n x n` matrix.
    PivotCountMismatch {
        /// The order asked for.
        n: usize,
        /// Entries in the pivot slice (should be n).
        pivots_len: usize,
    },
    /// The pivot record names a row outside the matrix (it did not come from
    /// [`factor_in_place`] for this order).
    InvalidPivot {
        /// Column whose pivot entry is wrong.
        column: usize,
        /// The row it names.
        row: usize,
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
            LuError::PivotCountMismatch { n, pivots_len } => write!(
                f,
                "LU of order {n} records {n} pivots, got a pivot slice of {pivots_len}"
            ),
            LuError::InvalidPivot { column, row } => write!(
                f,
                "pivot record of column {column} names row {row}, outside the matrix"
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

/// Check that `a` holds an `n x n` matrix and `rhs_len` is `n`.
fn check_dimensions(a: &[f64], rhs_len: usize, n: usize) -> Result<(), LuError> {
    if n.checked_mul(n) != Some(a.len()) || rhs_len != n {
        return Err(LuError::DimensionMismatch {
            n,
            matrix_len: a.len(),
            rhs_len,
        });
    }
    Ok(())
}

/// Columns eliminated together by [`factor_in_place`]: their updates of the rest of the
/// matrix are applied row by row while the row is in cache, two columns per pass.
const PANEL: usize = 8;

/// Factorise the row-major `n x n` matrix `a` in place with partial pivoting, P A = L U:
/// L below the diagonal (unit diagonal not stored), U on and above it, and in `pivots[c]`
/// the row swapped with row `c` at column `c` (LAPACK's convention). Errors when the slices
/// do not match `n` (checked in every build) or when a pivot is zero or not finite (the
/// matrix is singular; `a` is then partly eliminated and must not be solved with).
///
/// Right-looking elimination in panels of [`PANEL`] columns: within a panel each column is
/// eliminated as in the textbook algorithm, but only the panel's own columns are updated
/// at once; the updates of the columns to its right are delayed and then applied row by row
/// (each row read once per panel instead of once per column, two columns' updates per pass
/// over it), and a row that becomes a pivot row is brought up to date first. Every entry
/// receives the same updates in the same order as in the column-by-column algorithm, so the
/// factors are the same bit for bit (tested; the one exception would be a multiplier that
/// underflows to zero from a nonzero subnormal entry, whose skipped update the delayed pass
/// cannot tell from a zero entry's); only the memory traffic, the O(n³) part's bottleneck,
/// is lower. The row updates run over contiguous slices with `zip`, so the
/// compiler vectorises them (SSE2 natively, simd128 in wasm when enabled).
pub fn factor_in_place(a: &mut [f64], pivots: &mut [usize], n: usize) -> Result<(), LuError> {
    check_dimensions(a, n, n)?;
    if pivots.len() != n {
        return Err(LuError::PivotCountMismatch {
            n,
            pivots_len: pivots.len(),
        });
    }
    let mut first = 0;
    while first < n {
        let end = (first + PANEL).min(n);
        for col in first..end {
            eliminate_panel_column(a, pivots, n, first, end, col)?;
        }
        // The delayed updates of the columns right of the panel, in the rows below it.
        let (panel_rows, below) = a.split_at_mut(end * n);
        for row in below.chunks_exact_mut(n) {
            update_row(row, panel_rows, n, first, end);
        }
        first = end;
    }
    Ok(())
}

/// Partial pivoting at column `col`: the row at or below `col` with the largest entry in
/// that column (the first of equals) is swapped with row `col` and recorded in `pivots`;
/// an error when that entry is zero or not finite (the matrix is singular).
fn swap_in_pivot(a: &mut [f64], pivots: &mut [usize], n: usize, col: usize) -> Result<(), LuError> {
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
    pivots[col] = pivot_row;
    if pivot_row != col {
        let (top, bottom) = a.split_at_mut(pivot_row * n);
        top[col * n..col * n + n].swap_with_slice(&mut bottom[..n]);
    }
    Ok(())
}

/// Column `col` of the panel `first..end` of [`factor_in_place`]: choose and swap in its
/// pivot row, bring that row's part right of the panel up to date (the panel's earlier
/// columns), store the multipliers below the pivot and update the panel's columns right of
/// `col` in those rows.
fn eliminate_panel_column(
    a: &mut [f64],
    pivots: &mut [usize],
    n: usize,
    first: usize,
    end: usize,
    col: usize,
) -> Result<(), LuError> {
    swap_in_pivot(a, pivots, n, col)?;
    // The pivot row's delayed updates from the panel's columns before this one.
    let (done, rest) = a.split_at_mut(col * n);
    update_row(&mut rest[..n], &done[..], n, first, col);
    let inv = 1.0 / rest[col];
    let (pivot, lower) = rest.split_at_mut(n);
    let pivot_panel = &pivot[col + 1..end];
    for row in lower.chunks_exact_mut(n) {
        let factor = row[col] * inv;
        if factor != 0.0 {
            row[col] = factor;
            for (r, p) in row[col + 1..end].iter_mut().zip(pivot_panel) {
                *r -= factor * p;
            }
        }
    }
    Ok(())
}

/// Apply to `row`, right of column `end`, the updates of the eliminated columns
/// `first..upto` (whose pivot rows, up to date, are rows `first..upto` of `rows`), in
/// column order: r_j -= l_t u_tj for t = first, first + 1, ..., skipping zero multipliers,
/// two columns per pass where both are nonzero (the same operations in the same order as
/// one at a time).
fn update_row(row: &mut [f64], rows: &[f64], n: usize, first: usize, upto: usize) {
    let end = (first + PANEL).min(n);
    if end == n {
        return;
    }
    let pivot_tail = |t: usize| &rows[t * n + end..t * n + n];
    let (multipliers, tail) = row.split_at_mut(end);
    let mut t = first;
    while t < upto {
        let f0 = multipliers[t];
        if t + 1 < upto && f0 != 0.0 && multipliers[t + 1] != 0.0 {
            let f1 = multipliers[t + 1];
            for ((r, u0), u1) in tail.iter_mut().zip(pivot_tail(t)).zip(pivot_tail(t + 1)) {
                *r = (*r - f0 * u0) - f1 * u1;
            }
            t += 2;
        } else {
            if f0 != 0.0 {
                for (r, u) in tail.iter_mut().zip(pivot_tail(t)) {
                    *r -= f0 * u;
                }
            }
            t += 1;
        }
    }
}

/// Solve `A x = b` in place of `b` with the factors of A from [`factor_in_place`] (`lu`
/// and `pivots` exactly as it left them). Errors when the slices do not match `n`, or
/// when the solution is not finite.
pub fn solve_factored(
    lu: &[f64],
    pivots: &[usize],
    b: &mut [f64],
    n: usize,
) -> Result<(), LuError> {
    check_dimensions(lu, b.len(), n)?;
    if pivots.len() != n {
        return Err(LuError::PivotCountMismatch {
            n,
            pivots_len: pivots.len(),
        });
    }
    for (col, &p) in pivots.iter().enumerate() {
        if p != col {
            if p >= n {
                return Err(LuError::InvalidPivot {
                    column: col,
                    row: p,
                });
            }
            b.swap(col, p);
        }
    }
    if n == 0 {
        return Ok(());
    }
    // Forward substitution with the unit lower triangle, then back substitution, each row
    // a dot product with the part of x already solved for.
    for (row, l) in lu.chunks_exact(n).enumerate().skip(1) {
        let (solved, rest) = b.split_at_mut(row);
        rest[0] -= dot(&l[..row], solved);
    }
    for (row, u) in lu.chunks_exact(n).enumerate().rev() {
        let (head, solved) = b.split_at_mut(row + 1);
        head[row] = (head[row] - dot(&u[row + 1..], solved)) / u[row];
    }
    if b.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(LuError::NonFiniteSolution)
    }
}

/// Factorise the row-major `n x n` matrix `a` in place (L below the diagonal with unit
/// diagonal, U on and above) and solve `a x = b` in place of `b`. Errors when the slices
/// do not match `n` (checked in every build), when a pivot is zero or not finite (the
/// matrix is singular), or when the solution is not finite.
pub fn solve_in_place(a: &mut [f64], b: &mut [f64], n: usize) -> Result<(), LuError> {
    check_dimensions(a, b.len(), n)?;
    let mut pivots = vec![0; n];
    factor_in_place(a, &mut pivots, n)?;
    solve_factored(a, &pivots, b, n)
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

    /// One factorisation solves several right-hand sides: the same 3x3 matrix as above
    /// with the solutions (1, -2, 3) and (0.5, 0, -1) (right-hand sides computed from them
    /// by hand); the factors are left unchanged by each solve.
    #[test]
    fn one_factorisation_solves_several_right_hand_sides() {
        let mut a = vec![0.0, 2.0, 1.0, 1.0, 1.0, 1.0, 4.0, -1.0, 2.0];
        let mut pivots = vec![0; 3];
        assert_eq!(factor_in_place(&mut a, &mut pivots, 3), Ok(()));
        assert_eq!(pivots[0], 2, "column 0 pivots on the row with 4");
        let factors = a.clone();
        for (rhs, want) in [
            ([-1.0, 2.0, 12.0], [1.0, -2.0, 3.0]),
            ([-1.0, -0.5, 0.0], [0.5, 0.0, -1.0]),
        ] {
            let mut b = rhs.to_vec();
            assert_eq!(solve_factored(&a, &pivots, &mut b, 3), Ok(()));
            for (x, w) in b.iter().zip(want) {
                assert!((x - w).abs() < 1e-14, "{x} vs {w}");
            }
            assert_eq!(a, factors);
        }
    }

    /// Factor then solve gives bit for bit what the one-shot solve gives (the same
    /// operations in the same order), on a 7x7 matrix that needs several row swaps.
    #[test]
    fn factor_then_solve_equals_the_one_shot_solve() {
        let n = 7;
        let a: Vec<f64> = (0..n * n)
            .map(|i| ((i * 37 % 11) as f64 - 5.0) / (1.0 + (i % 5) as f64))
            .collect();
        let b: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
        let (mut a1, mut b1) = (a.clone(), b.clone());
        assert_eq!(solve_in_place(&mut a1, &mut b1, n), Ok(()));
        let (mut a2, mut b2) = (a, b);
        let mut pivots = vec![0; n];
        assert_eq!(factor_in_place(&mut a2, &mut pivots, n), Ok(()));
        assert_eq!(solve_factored(&a2, &pivots, &mut b2, n), Ok(()));
        assert_eq!(b1, b2);
    }

    /// The column-by-column elimination that [`factor_in_place`] reorganises in panels
    /// (the code it replaced, with the same pivoting): each column's update of every entry
    /// to its right at once.
    fn factor_column_by_column(
        a: &mut [f64],
        pivots: &mut [usize],
        n: usize,
    ) -> Result<(), LuError> {
        for col in 0..n {
            swap_in_pivot(a, pivots, n, col)?;
            let inv = 1.0 / a[col * n + col];
            let (upper, lower) = a.split_at_mut((col + 1) * n);
            let pivot_tail = &upper[col * n + col + 1..col * n + n];
            for row in lower.chunks_exact_mut(n) {
                let factor = row[col] * inv;
                if factor != 0.0 {
                    row[col] = factor;
                    for (r, p) in row[col + 1..].iter_mut().zip(pivot_tail) {
                        *r -= factor * p;
                    }
                }
            }
        }
        Ok(())
    }

    /// The panels change the order of the loops, not of the operations on any entry: the
    /// factors and pivots are those of column-by-column elimination bit for bit, for orders
    /// below, at and across panel boundaries, on matrices needing many row swaps, with zero
    /// entries (skipped updates) and with a block structure like the Newton matrix's (a
    /// diagonal block); and a singular matrix fails at the same column.
    #[test]
    fn panels_give_the_column_by_column_factors_bit_for_bit() {
        for n in [1, 2, 7, 8, 9, 16, 17, 46, 83] {
            let mut a: Vec<f64> = (0..n * n)
                .map(|i| ((i * 7919 % 1009) as f64 - 504.0) / (1.0 + (i % 13) as f64))
                .collect();
            // Zeros in a block (as in the Newton matrix's R1 rows on w) and a zero column
            // start below the diagonal.
            for r in 0..n / 2 {
                for c in n / 2..n {
                    if c != r + n / 2 {
                        a[r * n + c] = 0.0;
                    }
                }
            }
            if n > 3 {
                for r in 1..n {
                    a[r * n + 1] = 0.0;
                }
                a[n + 1] = 3.0;
            }
            let (mut blocked, mut plain) = (a.clone(), a.clone());
            let (mut p_blocked, mut p_plain) = (vec![0; n], vec![0; n]);
            assert_eq!(factor_in_place(&mut blocked, &mut p_blocked, n), Ok(()));
            assert_eq!(factor_column_by_column(&mut plain, &mut p_plain, n), Ok(()));
            assert_eq!(p_blocked, p_plain, "n = {n}");
            for (i, (x, y)) in blocked.iter().zip(&plain).enumerate() {
                assert_eq!(x.to_bits(), y.to_bits(), "n = {n}, entry {i}: {x} vs {y}");
            }
        }
        let n = 12;
        let mut singular: Vec<f64> = (0..n * n)
            .map(|i| (i % n) as f64 + (i / n) as f64)
            .collect();
        let mut copy = singular.clone();
        let (mut p1, mut p2) = (vec![0; n], vec![0; n]);
        let blocked = factor_in_place(&mut singular, &mut p1, n);
        assert!(
            matches!(blocked, Err(LuError::SingularPivot { .. })),
            "{blocked:?}"
        );
        assert_eq!(blocked, factor_column_by_column(&mut copy, &mut p2, n));
    }

    /// A pivot record of the wrong length, or one naming a row outside the matrix, is an
    /// error, not a panic.
    #[test]
    fn reports_a_wrong_pivot_record() {
        let mut a = vec![2.0, 1.0, 1.0, 3.0];
        assert_eq!(
            factor_in_place(&mut a, &mut [0; 3], 2),
            Err(LuError::PivotCountMismatch {
                n: 2,
                pivots_len: 3
            })
        );
        let mut b = vec![1.0, 1.0];
        assert_eq!(
            solve_factored(&a, &[0], &mut b, 2),
            Err(LuError::PivotCountMismatch {
                n: 2,
                pivots_len: 1
            })
        );
        assert_eq!(
            solve_factored(&a, &[5, 1], &mut b, 2),
            Err(LuError::InvalidPivot { column: 0, row: 5 })
        );
    }
}
