//! Typed errors of the solver core: each carries the data a user needs to fix the input.

use std::fmt;

/// A number as a person would write it (see [`crate::format::plain`]).
pub use crate::format::plain as num;

/// A physical parameter that failed validation, or a set of parameters that has no valid
/// model (the bristles collapse under the body's weight).
#[derive(Debug, Clone, PartialEq)]
pub enum ParamError {
    /// The value is NaN or infinite.
    NotFinite { name: &'static str, value: f64 },
    /// The value lies outside the documented range `[min, max]`.
    OutOfRange {
        name: &'static str,
        value: f64,
        min: f64,
        max: f64,
        unit: &'static str,
    },
    /// No stable loaded equilibrium exists: the weight M g L exceeds what the bristle spring
    /// can hold before the bristles lie flat, k (pi/2 - alpha) <= M g L.
    BristlesCollapse {
        /// Rotational stiffness given, N·m/rad.
        stiffness_nm: f64,
        /// The smallest stiffness that holds the body, M g L / (pi/2 - alpha), N·m/rad.
        min_stiffness_nm: f64,
    },
    /// The shaker amplitude was given both as eta and as A, or not at all.
    Amplitude(String),
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParamError::NotFinite { name, value } => {
                write!(f, "{name} = {} is not a finite number", num(*value))
            }
            ParamError::OutOfRange {
                name,
                value,
                min,
                max,
                unit,
            } => {
                let unit = if unit.is_empty() {
                    String::new()
                } else {
                    format!(" {unit}")
                };
                write!(
                    f,
                    "{name} = {}{unit} is out of range: allowed {} to {}{unit}",
                    num(*value),
                    num(*min),
                    num(*max)
                )
            }
            ParamError::BristlesCollapse {
                stiffness_nm,
                min_stiffness_nm,
            } => write!(
                f,
                "stiffness = {} mN·m is too soft: the bristles collapse under the body's weight \
                 (no stable loaded equilibrium); it must exceed M g L / (pi/2 - alpha) = {:.4} mN·m \
                 for this mass, length, angle and gravity",
                num(stiffness_nm * 1e3),
                min_stiffness_nm * 1e3
            ),
            ParamError::Amplitude(msg) => write!(f, "{msg}"),
        }
    }
}

impl std::error::Error for ParamError {}

/// A continuation in eta that ends with its last orbit's n_min below this has reached
/// the end of the family of orbits in contact (n_min falls to 0 within the next small
/// steps; `orbit::integrated` uses it so). A singular force balance named with n_min
/// below it says that contact loss is about as near ([`SolveError::ForceBalanceSingular`]'s
/// message): both boundaries end the family within a few per cent of eta there, and
/// which one a continuation names depends on where it stalls (docs/MODEL.md).
pub const NEAR_CONTACT_LOSS: f64 = 0.02;

/// The values at the point of an orbit where the jamming condition mu_s >= tan(alpha + phi)
/// was found to hold (see [`SolveError::Jamming`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JammingPoint {
    /// The bristle angle alpha + phi there (deg).
    pub angle_deg: f64,
    /// The friction limit mu_s.
    pub friction_limit: f64,
    /// tan(alpha + phi) there.
    pub tan_angle: f64,
    /// The tanh's argument mu dP/dt / mu_s there.
    pub tanh_argument: f64,
}

/// Why the full nonlinear model has no valid periodic solution to report.
#[derive(Debug, Clone, PartialEq)]
pub enum SolveError {
    /// The inputs were invalid.
    Param(ParamError),
    /// The periodic orbit leaves the model's domain: the normal force n drops to zero or
    /// below (the bot hops), or the bristle-tip force balance becomes singular.
    /// `n_min` is the orbit's minimum of n where that orbit was solved; otherwise the
    /// branch of orbits followed up from eta = 0 already lost contact at `eta_reached`
    /// (below the requested amplitude), where the model no longer applies.
    ContactLost {
        /// Minimum of n over the solved orbit (<= 0), when that orbit was solved.
        n_min: Option<f64>,
        /// Amplitude eta at which contact was found lost.
        eta_reached: f64,
        /// Whether the last orbit was near the singular force balance as well (its margin
        /// falling towards 0 with n_min): both boundaries end the family within a few per cent
        /// of eta there, and which one a continuation names depends on where it stalls
        /// (see [`NEAR_CONTACT_LOSS`]).
        singular_as_near: bool,
    },
    /// The branch of orbits in contact, followed up in eta from 0, runs into the singular
    /// set of the bristle-tip force balance: the denominator S(theta) - xi u C(theta) of
    /// n = theta / (S - xi u C) falls towards 0 on the orbit, so the normal force grows
    /// without bound, while n stays positive. The model has no orbit past that point: it
    /// is a limit of the model (rigid friction law, massless bristles), not contact loss.
    ForceBalanceSingular {
        /// Largest amplitude eta at which an orbit was solved, just short of the singular set.
        eta_reached: f64,
        /// The amplitude eta asked for.
        eta_target: f64,
        /// The least of (S - xi u C) / S over that orbit (1 without slip, 0 at the singular
        /// set).
        margin: f64,
        /// The largest normal force n = N / (M g) on that orbit.
        n_max: f64,
        /// The smallest normal force on that orbit (positive: still in contact).
        n_min: f64,
    },
    /// With the friction limit mu_s, the branch of orbits in contact runs into the singular
    /// set of the force balance, and the jamming condition holds where the orbit is nearest
    /// to it: there the denominator of n is (sin(alpha + phi) - mu_s tanh(mu dP/dt / mu_s)
    /// cos(alpha + phi)) / sigma, which can reach 0 only where mu_s >= tan(alpha + phi). The
    /// bristles wedge against the shaker (jamming, Painlevé's paradox of dry friction on an
    /// inclined leg): the normal force grows without bound. The values are those of the
    /// orbit at `eta_reached` at its point of least margin, where the condition was checked.
    /// The paper's law keeps [`SolveError::ForceBalanceSingular`].
    Jamming {
        /// The bristle angle alpha + phi at the point (deg).
        angle_deg: f64,
        /// The friction limit mu_s.
        friction_limit: f64,
        /// tan(alpha + phi) at the point, at most mu_s.
        tan_angle: f64,
        /// The argument mu dP/dt / mu_s of the tanh at the point (the slip speed over the
        /// speed at which friction saturates).
        tanh_argument: f64,
        /// The margin (S - xi g(u) C) / S = 1 - mu_s tanh(.) / tan(alpha + phi) at the point
        /// (0 at the singular set).
        margin: f64,
        /// Largest amplitude eta at which an orbit was solved, just short of the singular set.
        eta_reached: f64,
        /// The amplitude eta asked for.
        eta_target: f64,
        /// The smallest normal force on that orbit (positive: still in contact).
        n_min: f64,
    },
    /// Newton's method on the periodic-orbit equations stopped without converging (no
    /// decrease along the Newton direction, too many slow iterations, or the spectrum still
    /// not decayed at the most harmonics allowed). `residual` is the max-norm of the
    /// equations at the last iterate, `iterations` the Newton iterations spent in total,
    /// `harmonics` the collocation grid's K (0 for shooting, which has no grid).
    NotConverged {
        /// Max-norm of the residual at the last iterate.
        residual: f64,
        /// Newton iterations spent in total.
        iterations: usize,
        /// Harmonics K of the last collocation grid (0 for shooting).
        harmonics: usize,
    },
    /// The solve spent its whole budget of Newton iterations ([`crate::orbit::Effort`]'s
    /// `max_iterations`) before it reached an orbit at the requested amplitude.
    IterationBudgetExhausted {
        /// Newton iterations spent.
        iterations: usize,
        /// The budget.
        max_iterations: usize,
        /// Largest amplitude eta at which an orbit was solved on the way (0 if none).
        eta_reached: f64,
        /// Harmonics K of the last orbit solved on the way (0 if none).
        harmonics: usize,
    },
    /// The solve spent its budget of LU work (the costly part of Newton's method on the
    /// large grids) before reaching the orbit: a bound on the cost, not a verdict on the
    /// model (the reference solve then looks for the orbit by integration).
    WorkBudgetExhausted {
        /// LU work spent, in factorisations of the largest grid's Newton matrix (513
        /// points, 1026 unknowns).
        work: f64,
        /// The budget, in the same unit.
        max_work: f64,
        /// Largest amplitude eta at which an orbit was solved on the way (0 if none).
        eta_reached: f64,
        /// Harmonics K of the last orbit solved on the way (0 if none).
        harmonics: usize,
        /// Newton iterations spent.
        iterations: usize,
    },
    /// Continuation in eta from 0 stalled: Newton failed from the previous orbit even after
    /// the step in eta was halved below the smallest step allowed, so the branch of orbits
    /// could not be followed past `eta_reached` (a fold, or orbits Newton cannot resolve).
    ContinuationStalled {
        /// Largest amplitude eta at which an orbit was solved (0 if none).
        eta_reached: f64,
        /// The amplitude eta asked for.
        eta_target: f64,
        /// The last step tried, as a fraction of `eta_target`.
        step: f64,
        /// The smallest step allowed, as a fraction of `eta_target`.
        min_step: f64,
        /// Newton iterations spent in total.
        iterations: usize,
        /// Harmonics K of the last orbit reached (0 if none, and for shooting).
        harmonics: usize,
    },
    /// Continuation in eta from 0 stopped because the orbits ahead need more harmonics than
    /// the solver's effort allows: Newton converged on the largest grid, but the spectrum
    /// had not decayed there, at several steps in a row (the orbit sharpens faster than
    /// smaller steps in eta help). A bound on the cost, not a verdict on the model.
    HarmonicsExhausted {
        /// Largest amplitude eta at which an orbit was solved (0 if none).
        eta_reached: f64,
        /// The amplitude eta asked for.
        eta_target: f64,
        /// The most harmonics K allowed.
        harmonics: usize,
        /// Newton iterations spent in total.
        iterations: usize,
    },
    /// No starting guess exists: the first guess is built from the loaded equilibrium,
    /// and there is none for these groups (the bristles collapse under the weight).
    NoStartingGuess {
        /// Bristle angle alpha (rad).
        alpha: f64,
        /// eps = M g L sin(alpha) / k.
        epsilon: f64,
    },
    /// The Newton matrix (the Jacobian of the periodic-orbit equations) is singular: a
    /// zero or non-finite pivot in its LU factorisation.
    SingularNewtonMatrix {
        /// Order of the matrix (2N for collocation on N points, 3 for shooting).
        size: usize,
        /// Newton iteration at which it happened (from 1).
        iteration: usize,
    },
    /// A Newton iterate (or, for shooting, the trajectory from it) left the model's domain:
    /// the bristle-tip force balance became singular or a value stopped being finite, so
    /// the equations cannot be evaluated there.
    LeftDomain {
        /// Which iterate: the number of Newton steps taken to reach it (0: the starting
        /// guess itself).
        iteration: usize,
    },
    /// The contact-limit search found no amplitude at which contact is lost within its
    /// budget of orbit solves, so it has no bracket to refine.
    ContactLimitNotBracketed {
        /// Largest eta tried, where the orbit still kept contact.
        eta_in_contact: f64,
        /// Orbits solved.
        evaluations: usize,
    },
}

impl SolveError {
    /// True for every way the solver can give up without a verdict on the model (all but
    /// [`SolveError::Param`], [`SolveError::ContactLost`] and
    /// [`SolveError::ForceBalanceSingular`] and [`SolveError::Jamming`]): what the CLI and
    /// the page report as status "not_converged".
    pub fn is_not_converged(&self) -> bool {
        !matches!(
            self,
            SolveError::Param(_)
                | SolveError::ContactLost { .. }
                | SolveError::ForceBalanceSingular { .. }
                | SolveError::Jamming { .. }
        )
    }

    /// The singular force balance of an orbit as the friction law names it: where the
    /// friction limit is set and the jamming condition mu_s >= tan(alpha + phi) holds at
    /// the orbit's point of least margin (`at`, checked there by the caller's model and
    /// given as [`JammingPoint`]), [`SolveError::Jamming`]; else `singular` itself (the
    /// paper's law, unchanged).
    pub fn jamming_or(singular: SolveError, at: Option<JammingPoint>) -> SolveError {
        match (singular, at) {
            (
                SolveError::ForceBalanceSingular {
                    eta_reached,
                    eta_target,
                    margin,
                    n_min,
                    ..
                },
                Some(j),
            ) => SolveError::Jamming {
                angle_deg: j.angle_deg,
                friction_limit: j.friction_limit,
                tan_angle: j.tan_angle,
                tanh_argument: j.tanh_argument,
                margin,
                eta_reached,
                eta_target,
                n_min,
            },
            (singular, _) => singular,
        }
    }

    /// [`SolveError::Jamming`]'s message: what happens, the values at the point and the
    /// condition that holds there.
    fn fmt_jamming(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let SolveError::Jamming {
            angle_deg,
            friction_limit,
            tan_angle,
            tanh_argument,
            margin,
            eta_reached,
            eta_target,
            n_min,
        } = self
        else {
            return Ok(());
        };
        write!(
            f,
            "jamming: the bristles wedge against the shaker and the normal force grows \
             without bound at these settings; the orbit at eta = {eta_reached:.6} (of \
             {eta_target:.6} asked) is nearest to it where the bristle angle alpha + phi = \
             {angle_deg:.2} deg, and there the friction limit mu_s = {} is at least \
             tan(alpha + phi) = {tan_angle:.4}, the condition for jamming (the slip gives \
             the friction mu_s tanh({tanh_argument:.3}), and the force balance is at {} of \
             its value at rest, with n_min = {n_min:.4}, still in contact)",
            num(*friction_limit),
            num(*margin),
        )
    }

    /// [`SolveError::WorkBudgetExhausted`]'s reason, after "periodic orbit not converged: ".
    fn fmt_work_budget(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let SolveError::WorkBudgetExhausted {
            work,
            max_work,
            eta_reached,
            harmonics,
            iterations,
        } = self
        else {
            return Ok(());
        };
        write!(
            f,
            "the budget of LU work ({max_work} factorisations of the largest grid's Newton \
             matrix) was spent ({work:.1} used, {iterations} Newton iterations) after \
             reaching eta = {eta_reached:.6} with {harmonics} harmonics"
        )
    }

    /// Why the solver gave up, after "periodic orbit not converged: " (every variant for
    /// which Newton's method or the continuation in eta stopped short of the orbit).
    fn fmt_why_not_converged(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SolveError::NotConverged {
                residual,
                iterations,
                harmonics,
            } => write!(
                f,
                "residual {residual:.3e} after {iterations} Newton iterations with {harmonics} \
                 harmonics"
            ),
            SolveError::IterationBudgetExhausted {
                iterations,
                max_iterations,
                eta_reached,
                harmonics,
            } => write!(
                f,
                "the budget of {max_iterations} Newton iterations was spent ({iterations} used) \
                 after reaching eta = {eta_reached:.6} with {harmonics} harmonics"
            ),
            SolveError::WorkBudgetExhausted { .. } => self.fmt_work_budget(f),
            SolveError::ContinuationStalled {
                eta_reached,
                eta_target,
                step,
                min_step,
                iterations,
                ..
            } => write!(
                f,
                "continuation in eta stalled at eta = {eta_reached:.6} of {eta_target:.6} (step \
                 {step:.2e} of the target, below the smallest allowed {min_step:.2e}) after \
                 {iterations} Newton iterations"
            ),
            SolveError::HarmonicsExhausted {
                eta_reached,
                eta_target,
                harmonics,
                iterations,
            } => write!(
                f,
                "past eta = {eta_reached:.6} (of {eta_target:.6}) the orbit needs more than \
                 {harmonics} harmonics (its spectrum has not decayed there), the most this solve \
                 allows; {iterations} Newton iterations spent"
            ),
            SolveError::NoStartingGuess { alpha, epsilon } => write!(
                f,
                "no starting guess, since there is no loaded equilibrium for alpha = {} rad and \
                 eps = {} (the bristles collapse)",
                num(*alpha),
                num(*epsilon)
            ),
            SolveError::SingularNewtonMatrix { size, iteration } => write!(
                f,
                "the {size}x{size} Newton matrix is singular at iteration {iteration}"
            ),
            SolveError::LeftDomain { iteration } => write!(
                f,
                "Newton's iterate {iteration} (0 is the starting guess) left the model's domain, \
                 where the bristle-tip force balance is singular"
            ),
            SolveError::Param(_)
            | SolveError::ContactLost { .. }
            | SolveError::ForceBalanceSingular { .. }
            | SolveError::Jamming { .. }
            | SolveError::ContactLimitNotBracketed { .. } => {
                unreachable!("SolveError::fmt writes {self:?} itself")
            }
        }
    }
}

impl fmt::Display for SolveError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SolveError::Param(e) => e.fmt(f),
            SolveError::ContactLost {
                n_min,
                eta_reached,
                singular_as_near,
            } => {
                match n_min {
                    Some(n) => write!(
                        f,
                        "contact lost: the normal force falls to n_min = {n:.6} (<= 0); the \
                         permanent-contact model does not apply"
                    )?,
                    None => write!(
                        f,
                        "contact lost: the periodic orbit already loses contact (n <= 0) at \
                         eta = {eta_reached:.6}, below the requested amplitude; the bot would hop"
                    )?,
                }
                if *singular_as_near {
                    f.write_str(
                        "; the singular force balance is about as near (the margin of the \
                         last orbit falls towards 0 too), so which of the two boundaries ends \
                         the family of orbits in contact is not resolved here",
                    )?;
                }
                Ok(())
            }
            SolveError::ForceBalanceSingular {
                eta_reached,
                eta_target,
                margin,
                n_min,
                ..
            } => {
                write!(
                    f,
                    "force balance singular: the normal force grows without bound at these \
                     settings (the denominator S(theta) - xi u C(theta) of n reaches 0): the \
                     orbit at eta = {eta_reached:.6} (of {eta_target:.6} asked) already has it \
                     at {} of its value at rest, with n_min = {n_min:.4} (still in contact); \
                     this is beyond the model's reach",
                    num(*margin),
                )?;
                if *n_min < NEAR_CONTACT_LOSS {
                    // Both boundaries at once (docs/MODEL.md, "Fallback by integration"):
                    // which one a continuation names depends on where it stalls.
                    write!(
                        f,
                        "; contact loss is about as near (n_min below {}), so which of the two \
                         boundaries ends the family of orbits in contact is not resolved here",
                        num(NEAR_CONTACT_LOSS),
                    )?;
                }
                Ok(())
            }
            SolveError::Jamming { .. } => self.fmt_jamming(f),
            SolveError::ContactLimitNotBracketed {
                eta_in_contact,
                evaluations,
            } => write!(
                f,
                "contact limit not found: the orbit still keeps contact at eta = \
                 {eta_in_contact:.6} after {evaluations} orbit solves"
            ),
            SolveError::NotConverged { .. }
            | SolveError::IterationBudgetExhausted { .. }
            | SolveError::WorkBudgetExhausted { .. }
            | SolveError::ContinuationStalled { .. }
            | SolveError::HarmonicsExhausted { .. }
            | SolveError::NoStartingGuess { .. }
            | SolveError::SingularNewtonMatrix { .. }
            | SolveError::LeftDomain { .. } => {
                f.write_str("periodic orbit not converged: ")?;
                self.fmt_why_not_converged(f)
            }
        }
    }
}

impl std::error::Error for SolveError {}

impl From<ParamError> for SolveError {
    fn from(e: ParamError) -> Self {
        SolveError::Param(e)
    }
}
