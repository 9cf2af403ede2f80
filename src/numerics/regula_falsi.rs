//! The Illinois variant of regula falsi, bisecting while the bracket's upper end has no value.
//!
//! The bracket (lo, hi) holds the end of a positive quantity (n_min of the orbits in contact,
//! in the contact-limit searches): at `lo` it has a positive value, past `hi` it has a value
//! <= 0 or none at all (no orbit there). While both ends have values the next trial is the
//! secant's zero, kept 1% inside the bracket, and the end kept twice in a row has its value
//! halved (the Illinois rule, against the one-sided convergence of plain regula falsi); while
//! the upper end has no value the bracket is bisected.

/// What one evaluation at a trial point says.
pub(crate) enum Trial<U> {
    /// Below the end: the quantity's value there (> 0).
    Below(f64),
    /// At or past the end: its value there when there is one, and what the caller keeps
    /// of the trial as the bracket's upper end.
    Above {
        /// The quantity's value (<= 0), or None where it has none.
        value: Option<f64>,
        /// The caller's record of the trial.
        end: U,
    },
}

/// Shrink the bracket `lo` = (x, value > 0), `hi` = (x, the caller's record) whose value is
/// `hi_value`, to the relative width `tolerance` (of the upper end), evaluating `trial` at
/// each new point; `trial` returns None when the search may not go on (a budget of
/// evaluations or of work spent), which ends it there. Returns the final ends.
pub(crate) fn illinois<U>(
    mut lo: (f64, f64),
    mut hi: (f64, U),
    hi_value: Option<f64>,
    tolerance: f64,
    mut trial: impl FnMut(f64) -> Option<Trial<U>>,
) -> ((f64, f64), (f64, U)) {
    let mut side = 0i8;
    let mut lo_n = lo.1;
    let mut hi_n = hi_value;
    while hi.0 - lo.0 > tolerance * hi.0 {
        let mid = match hi_n {
            Some(hn) if hn < 0.0 && lo_n > 0.0 => {
                let x = lo.0 + (hi.0 - lo.0) * lo_n / (lo_n - hn);
                // keep strictly inside the bracket
                x.clamp(lo.0 + 0.01 * (hi.0 - lo.0), hi.0 - 0.01 * (hi.0 - lo.0))
            }
            _ => 0.5 * (lo.0 + hi.0),
        };
        match trial(mid) {
            None => break,
            Some(Trial::Below(n)) => {
                lo = (mid, n);
                lo_n = n;
                if side == 1 {
                    hi_n = hi_n.map(|v| 0.5 * v);
                }
                side = 1;
            }
            Some(Trial::Above { value, end }) => {
                hi_n = value;
                hi = (mid, end);
                if side == -1 {
                    lo_n *= 0.5;
                }
                side = -1;
            }
        }
    }
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The end of sqrt(1 - x) (its zero at x = 1, no value beyond) from (0, 1) and (2, none):
    /// bisection first, then the Illinois steps; the bracket shrinks to the tolerance around 1.
    #[test]
    fn finds_the_end_of_a_quantity_with_no_value_past_it() {
        let f = |x: f64| (x <= 1.0).then(|| (1.0 - x).sqrt());
        let mut evaluations = 0;
        let (lo, hi) = illinois((0.0, 1.0), (2.0, ()), None, 1e-9, |x| {
            evaluations += 1;
            Some(match f(x) {
                Some(v) if v > 0.0 => Trial::Below(v),
                value => Trial::Above {
                    value: value.map(|v| -v),
                    end: (),
                },
            })
        });
        assert!(
            lo.0 < 1.0 && hi.0 >= 1.0 && hi.0 - lo.0 <= 1e-9 * hi.0,
            "{lo:?} {hi:?}"
        );
        assert!(evaluations < 60, "{evaluations} evaluations");
    }

    /// A trial that may not run ends the search with the bracket as it is.
    #[test]
    fn stops_when_the_trial_may_not_run() {
        let (lo, hi) = illinois((0.0, 1.0), (2.0, ()), None, 1e-9, |_| None);
        assert_eq!((lo, hi.0), ((0.0, 1.0), 2.0));
    }
}
