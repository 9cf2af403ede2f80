//! Typed errors of the solver core: each carries the data a user needs to fix the input.

use std::fmt;

/// A number as a person would write it: plain for ordinary magnitudes, exponent notation
/// for huge or tiny ones (so 1e308 is not printed with 309 digits).
pub fn num(v: f64) -> String {
    let a = v.abs();
    if v.is_finite() && a != 0.0 && !(1e-4..1e7).contains(&a) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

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

/// Why the full nonlinear model has no valid periodic solution to report.
#[derive(Debug, Clone, PartialEq)]
pub enum SolveError {
    /// The inputs were invalid.
    Param(ParamError),
    /// The periodic orbit leaves the model's domain: the normal force n drops to zero or
    /// below (the bot hops), or the bristle-tip force balance becomes singular.
    /// `n_min` is the orbit's minimum of n where that orbit was solved; otherwise the
    /// branch of orbits followed up from eta = 0 already lost contact at `eta_reached`
    /// (below the requested amplitude), where the model stops applying.
    ContactLost {
        n_min: Option<f64>,
        eta_reached: f64,
    },
    /// Newton's method on the periodic-orbit equations did not converge.
    NotConverged {
        residual: f64,
        iterations: usize,
        harmonics: usize,
    },
}

impl fmt::Display for SolveError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SolveError::Param(e) => e.fmt(f),
            SolveError::ContactLost { n_min, eta_reached } => match n_min {
                Some(n) => write!(
                    f,
                    "contact lost: the normal force falls to n_min = {n:.6} (<= 0); the \
                     permanent-contact model does not apply"
                ),
                None => write!(
                    f,
                    "contact lost: the periodic orbit already loses contact (n <= 0) at \
                     eta = {eta_reached:.6}, below the requested amplitude; the bot would hop"
                ),
            },
            SolveError::NotConverged {
                residual,
                iterations,
                harmonics,
            } => write!(
                f,
                "periodic orbit not converged: residual {residual:.3e} after {iterations} \
                 Newton iterations with {harmonics} harmonics"
            ),
        }
    }
}

impl std::error::Error for SolveError {}

impl From<ParamError> for SolveError {
    fn from(e: ParamError) -> Self {
        SolveError::Param(e)
    }
}
