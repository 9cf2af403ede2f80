//! How hard the periodic-orbit solver may try: spectral tail, harmonics and Newton iterations.

/// Largest number of harmonics tried before giving up (N = 2K + 1 = 513 points).
pub const MAX_HARMONICS: usize = 256;

/// Required decay of the spectrum: the largest amplitude among the top third of the
/// harmonics, relative to the largest oscillation amplitude of theta and of w. At 1e-10 the
/// aliasing error of every returned quantity is far below the 1e-4 relative accuracy the
/// solver promises for `<w>`, even when `<w>` is only eta times the oscillation of w.
pub const TAIL_TOLERANCE: f64 = 1e-10;

/// A looser tail for interactive sweeps: the relative error it leaves in `<w>` is about
/// tail / eta (the harmonics of w are O(eta) and `<w>` is O(eta²)), so 1e-8 keeps `<w>` to
/// 1e-6 relative for eta >= 0.01; below that the spectrum decays like eta^k and the tail
/// is far smaller anyway. Checked against the reference accuracy by the benchmarks and by
/// `tests/full_model.rs`.
pub const INTERACTIVE_TAIL_TOLERANCE: f64 = 1e-8;

/// The reference solve's budget of LU work, in factorisations of the largest grid's
/// Newton matrix: about 0.1 s natively. An orbit that needs the largest grids is sharp
/// (near the singular force balance or contact loss): past this budget it is looked for by
/// integration instead (`orbit::integrated`), which costs 0.03-0.1 s there and whose cost
/// follows the orbit rather than the harmonic count (with 6 factorisations, a 256-point
/// curve of such a bot took twice as long for the same verdicts and mean_w to 1e-11). A Newton solve begun within it ends at most
/// [`crate::orbit::collocation::OVERSHOOT_WORK`] past it.
pub const REFERENCE_MAX_WORK: f64 = 1.0;

/// The LU work (in the units of [`Effort::max_work`]) of a sweep's point right after one
/// that collocation left not converged: its neighbour's orbit needed more than the
/// budget, so this one most likely does too and goes to the fallback by integration
/// (`orbit::integrated`), which decides it for a tenth of the cost; an ordinary orbit
/// still converges within it from the sweep's prediction.
pub const AFTER_NOT_CONVERGED_MAX_WORK: f64 = 0.1;

/// How hard the solver may try: the spectral tail to reach, the most harmonics, and the
/// most Newton iterations over all levels and continuation steps of one solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Effort {
    /// Required decay of the spectrum's top third, relative to the oscillation (see
    /// [`TAIL_TOLERANCE`]).
    pub tail: f64,
    /// Most harmonics K tried before giving up.
    pub max_harmonics: usize,
    /// Most Newton iterations over all harmonic levels and continuation steps of one solve.
    pub max_iterations: usize,
    /// Most shaker periods the last fallback integrates from rest to find the orbit the
    /// bot settles into (0: no such fallback); see `collocation::settling`.
    pub settling_periods: usize,
    /// Most LU work of one solve, in factorisations of the largest grid's Newton matrix
    /// (about 0.1 s each natively; see [`super::collocation::Workspaces::factorisation_work`]);
    /// infinite where the harmonics are few or the caller bounds the cost otherwise.
    pub max_work: f64,
    /// Try the half-period mirror problem when the direct path fails (doubles the cost of
    /// a failure, so the page does without it).
    pub use_symmetry: bool,
}

impl Effort {
    /// This effort at a sweep's point right after one left not converged: the LU work at
    /// most [`AFTER_NOT_CONVERGED_MAX_WORK`] (an unbounded effort, the page's, stays so:
    /// its not-converged points are solved again in a worker).
    pub fn after_not_converged(self) -> Effort {
        if self.max_work.is_finite() {
            Effort {
                max_work: self.max_work.min(AFTER_NOT_CONVERGED_MAX_WORK),
                ..self
            }
        } else {
            self
        }
    }

    /// CLI and tests: reference accuracy, up to 256 harmonics, practically unbounded.
    pub const REFERENCE: Effort = Effort {
        tail: TAIL_TOLERANCE,
        max_harmonics: MAX_HARMONICS,
        max_iterations: 100_000,
        settling_periods: 1600,
        max_work: REFERENCE_MAX_WORK,
        use_symmetry: true,
    };
    /// The page: interactive accuracy, at most 64 harmonics (a 258x258 Newton matrix, about
    /// 10 ms per iteration in wasm) and 120 Newton iterations (ordinary points need 3 to 30),
    /// so that no single solve blocks the page for long; beyond that the point is reported
    /// as not converged.
    pub const INTERACTIVE: Effort = Effort {
        tail: INTERACTIVE_TAIL_TOLERANCE,
        max_harmonics: 64,
        max_iterations: 120,
        settling_periods: 400,
        max_work: f64::INFINITY,
        use_symmetry: false,
    };
    /// Root searches on n_min (the contact limit, run in a worker): interactive tail, but
    /// the full harmonic budget, since orbits near n = 0 can need many harmonics and a
    /// give-up must not be mistaken for contact loss.
    pub const CONTACT_SEARCH: Effort = Effort {
        tail: INTERACTIVE_TAIL_TOLERANCE,
        max_harmonics: MAX_HARMONICS,
        max_iterations: 100_000,
        settling_periods: 0,
        max_work: f64::INFINITY,
        use_symmetry: false,
    };
    /// The page's current point: reference accuracy (its read-outs are compared with the
    /// CLI) within the interactive bounds.
    pub const INTERACTIVE_REFERENCE: Effort = Effort {
        tail: TAIL_TOLERANCE,
        ..Effort::INTERACTIVE
    };
    /// The page's current point on the main thread: [`Effort::INTERACTIVE_REFERENCE`]
    /// with at most 0.08 of LU work per solve (about five Newton iterations on the
    /// 64-harmonic grid; checked between harmonic levels and continuation steps, so a solve
    /// can end up to one level's Newton past it) and no settling by RK4 (work that budget
    /// does not count; without it an input that does not converge fails sooner). Ordinary
    /// orbits converge within it, number for number as without it; where it runs out the
    /// point is solved again as the CLI does, in a worker (`explorer::current_retry`).
    /// Measured in BENCHMARKS.md.
    pub const PAGE_POINT: Effort = Effort {
        max_work: 0.08,
        settling_periods: 0,
        ..Effort::INTERACTIVE_REFERENCE
    };
}
