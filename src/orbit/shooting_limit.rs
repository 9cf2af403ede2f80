//! The contact limit by RK4 shooting: the end of the family of orbits in contact found with
//! [`contact_orbit_by_shooting`] where Fourier collocation runs out of harmonics first.
//!
//! Each trial eta is one [`contact_orbit_by_shooting`] (continued in eta from rest), whose
//! answer is an orbit in contact (n_min > 0 and force-balance margin > 0), an orbit that
//! loses contact (n_min <= 0), the end of the family named by its continuation
//! ([`SolveError::ContactLost`] or [`SolveError::ForceBalanceSingular`]), or a failure that
//! names no boundary (a "not converged" kind, or a fold: [`ContactOrbitError::Fold`]).
//! From an eta in contact, eta grows 1.25x (capped at 5) until a trial is not in contact;
//! the bracket is then narrowed by the Illinois variant of regula falsi on n_min where its
//! upper end is an orbit with n_min <= 0, by bisection where it has no orbit, to the
//! relative width asked. The boundary is the verdict at the final upper end; a failure
//! there that names none leaves the limit unresolved.

use crate::error::SolveError;
use crate::model::groups::Groups;
use crate::model::params::ETA;
use crate::numerics::regula_falsi::{self, illinois};
use crate::orbit::integrated::{contact_orbit_by_shooting, ContactOrbitError};
use std::fmt;

/// Most shooting solves of one search (each 0.01-0.1 s natively for the hard bot of
/// `tests/contact_limit.rs`).
pub const MAX_SHOOTING_TRIALS: usize = 40;

/// Which boundary ends the family of orbits in contact, as shooting finds it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShootingBoundary {
    /// n_min reaches zero: an orbit with n_min <= 0, or the continuation's
    /// [`SolveError::ContactLost`].
    ContactLost,
    /// The force balance becomes singular with n_min still positive: the continuation's
    /// [`SolveError::ForceBalanceSingular`] (or an orbit whose margin reaches 0).
    ForceBalanceSingular,
}

/// The contact limit found by shooting.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShootingLimit {
    /// Midpoint of the final bracket; None if contact holds up to eta = 5.
    pub eta_max: Option<f64>,
    /// The boundary at the bracket's upper end; None with `eta_max`.
    pub boundary: Option<ShootingBoundary>,
    /// The final bracket's lower end (an orbit in contact) and its n_min.
    pub in_contact: (f64, f64),
    /// Shooting solves spent.
    pub trials: usize,
}

/// Shooting found no boundary where the search ended: the limit is not resolved.
#[derive(Debug, Clone, PartialEq)]
pub enum ShootingUnresolved {
    /// At `eta_unresolved` shooting found neither an orbit nor a boundary.
    Failed {
        /// Largest eta with an orbit in contact (by shooting, or the caller's `in_contact`).
        eta_in_contact: f64,
        /// The eta of the failed trial, the final bracket's upper end.
        eta_unresolved: f64,
        /// Shooting's failure there (a "not converged" kind or a fold).
        reason: ContactOrbitError,
        /// Shooting solves spent.
        trials: usize,
    },
    /// The search spent its [`MAX_SHOOTING_TRIALS`] with contact holding.
    TrialsSpent {
        /// Largest eta with an orbit in contact.
        eta_in_contact: f64,
        /// Shooting solves spent.
        trials: usize,
    },
}

impl fmt::Display for ShootingUnresolved {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ShootingUnresolved::Failed {
                eta_in_contact,
                eta_unresolved,
                reason,
                trials,
            } => write!(
                f,
                "the contact limit is not resolved above eta = {eta_in_contact:.6}: at eta = \
                 {eta_unresolved:.6} RK4 shooting finds neither an orbit nor the boundary \
                 ending the family of orbits in contact ({reason}; {trials} shooting solves)"
            ),
            ShootingUnresolved::TrialsSpent {
                eta_in_contact,
                trials,
            } => write!(
                f,
                "the contact limit is not resolved above eta = {eta_in_contact:.6}: RK4 \
                 shooting still finds orbits in contact there after {trials} shooting solves"
            ),
        }
    }
}

impl std::error::Error for ShootingUnresolved {}

/// What one shooting solve at an eta says.
#[derive(Debug, Clone)]
enum Trial {
    /// An orbit in contact: n_min > 0, margin > 0.
    InContact { n_min: f64 },
    /// Past the end of the family of orbits in contact, or no verdict.
    Past(PastEnd),
}

/// What a trial above the family of orbits in contact says: the upper end of a bracket.
#[derive(Debug, Clone)]
enum PastEnd {
    /// An orbit that loses contact: its n_min (<= 0).
    Lost { n_min: f64 },
    /// No orbit: the continuation names the boundary that ends the family.
    Boundary(ShootingBoundary),
    /// No orbit and no boundary named.
    Failed(ContactOrbitError),
}

impl PastEnd {
    /// n_min of the orbit there, if one was found (the regula falsi's value).
    fn n_min(&self) -> Option<f64> {
        match self {
            PastEnd::Lost { n_min } => Some(*n_min),
            _ => None,
        }
    }
}

/// One shooting solve at `eta`.
fn trial(g: &Groups, eta: f64) -> Trial {
    match contact_orbit_by_shooting(&g.with_eta(eta)) {
        Ok(o) if o.orbit.n_min > 0.0 && o.margin > 0.0 => Trial::InContact {
            n_min: o.orbit.n_min,
        },
        Ok(o) if o.orbit.n_min <= 0.0 => Trial::Past(PastEnd::Lost {
            n_min: o.orbit.n_min,
        }),
        Ok(_) => Trial::Past(PastEnd::Boundary(ShootingBoundary::ForceBalanceSingular)),
        Err(ContactOrbitError::Solve(SolveError::ContactLost { .. })) => {
            Trial::Past(PastEnd::Boundary(ShootingBoundary::ContactLost))
        }
        Err(ContactOrbitError::Solve(
            SolveError::ForceBalanceSingular { .. } | SolveError::Jamming { .. },
        )) => Trial::Past(PastEnd::Boundary(ShootingBoundary::ForceBalanceSingular)),
        Err(e) => Trial::Past(PastEnd::Failed(e)),
    }
}

/// The contact limit at the frequency of `g` by shooting (module docs), from
/// `in_contact` = (eta, n_min) of an orbit known in contact and `above`, an eta past it
/// where the caller's solver found no orbit and named no boundary; the final bracket's
/// relative width is `tolerance`. Shooting at `above` is the first trial: where it finds
/// the orbit in contact the search goes on above it; where it says contact is lost or
/// the force balance singular, the limit is between the two (the caller's bracket).
pub fn limit_by_shooting(
    g: &Groups,
    in_contact: (f64, f64),
    above: f64,
    tolerance: f64,
) -> Result<ShootingLimit, ShootingUnresolved> {
    let mut trials = 0;
    let mut lo = in_contact;
    let mut eta = above;
    // Grow eta until a trial is not in contact, or contact holds at eta = 5.
    let hi = loop {
        trials += 1;
        match trial(g, eta) {
            Trial::InContact { n_min } => {
                lo = (eta, n_min);
                if eta >= ETA.max {
                    return Ok(ShootingLimit {
                        eta_max: None,
                        boundary: None,
                        in_contact: lo,
                        trials,
                    });
                }
                eta = (eta * 1.25).min(ETA.max);
            }
            Trial::Past(end) => break (eta, end),
        }
        if trials >= MAX_SHOOTING_TRIALS {
            return Err(ShootingUnresolved::TrialsSpent {
                eta_in_contact: lo.0,
                trials,
            });
        }
    };
    let (lo, hi) = refine(g, (lo, hi), tolerance, &mut trials);
    let boundary = match hi.1 {
        PastEnd::Lost { .. } => ShootingBoundary::ContactLost,
        PastEnd::Boundary(b) => b,
        PastEnd::Failed(reason) => {
            return Err(ShootingUnresolved::Failed {
                eta_in_contact: lo.0,
                eta_unresolved: hi.0,
                reason,
                trials,
            })
        }
    };
    Ok(ShootingLimit {
        eta_max: Some(0.5 * (lo.0 + hi.0)),
        boundary: Some(boundary),
        in_contact: lo,
        trials,
    })
}

/// Shrink the bracket (`lo` in contact: eta and n_min; `hi` past the family's end) to
/// `tolerance` relative by the Illinois variant of regula falsi on n_min (bisection while
/// the upper end has no orbit), counting shooting solves in `trials` (at most
/// [`MAX_SHOOTING_TRIALS`] in all): the final ends.
fn refine(
    g: &Groups,
    (lo, hi): ((f64, f64), (f64, PastEnd)),
    tolerance: f64,
    trials: &mut usize,
) -> ((f64, f64), (f64, PastEnd)) {
    let hi_value = hi.1.n_min();
    illinois(lo, hi, hi_value, tolerance, |eta| {
        if *trials >= MAX_SHOOTING_TRIALS {
            return None;
        }
        *trials += 1;
        Some(match trial(g, eta) {
            Trial::InContact { n_min } => regula_falsi::Trial::Below(n_min),
            Trial::Past(end) => regula_falsi::Trial::Above {
                value: end.n_min(),
                end,
            },
        })
    })
}
