//! How hard the periodic-orbit solver may try: spectral tail, harmonics and Newton iterations.

use crate::orbit::collocation::{INTERACTIVE_TAIL_TOLERANCE, MAX_HARMONICS, TAIL_TOLERANCE};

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
    /// Try the half-period mirror problem when the direct path fails (doubles the cost of
    /// a failure, so the page does without it).
    pub use_symmetry: bool,
}

impl Effort {
    /// CLI and tests: reference accuracy, up to 256 harmonics, practically unbounded.
    pub const REFERENCE: Effort = Effort {
        tail: TAIL_TOLERANCE,
        max_harmonics: MAX_HARMONICS,
        max_iterations: 100_000,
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
        use_symmetry: false,
    };
    /// Root searches on n_min (the contact limit, run in a worker): interactive tail, but
    /// the full harmonic budget, since orbits near n = 0 can need many harmonics and a
    /// give-up must not be mistaken for contact loss.
    pub const CONTACT_SEARCH: Effort = Effort {
        tail: INTERACTIVE_TAIL_TOLERANCE,
        max_harmonics: MAX_HARMONICS,
        max_iterations: 100_000,
        use_symmetry: false,
    };
    /// The page's current point: reference accuracy (its read-outs are compared with the
    /// CLI) within the interactive bounds.
    pub const INTERACTIVE_REFERENCE: Effort = Effort {
        tail: TAIL_TOLERANCE,
        ..Effort::INTERACTIVE
    };
}
