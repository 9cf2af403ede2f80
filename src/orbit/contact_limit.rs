//! Largest shaking amplitude that keeps contact: the root of n_min(eta) = 0 on the full model's orbits.
//!
//! n_min(0) = 1 and n_min falls as the shaker shakes harder; the first eta where it reaches
//! zero is where the bot starts to hop. The loaded linearisation gives a first estimate,
//! n = 1 + eta Re(N e^{i tau}) so n_min = 1 - eta |N| and eta_lin = 1 / |N|.
//!
//! Two ways to find the full model's root:
//!
//! - [`contact_limit`], at one frequency from scratch: the root is bracketed from 0.9 eta_lin
//!   and refined by the Illinois variant of regula falsi (bisection where the upper end has
//!   no orbit), one orbit solve per trial eta. Where the final upper end is a failure of
//!   the collocation that names no boundary (it ran out of harmonics, say), the limit is
//!   searched by RK4 shooting above it ([`crate::orbit::shooting_limit`]), and is an error
//!   ([`ContactLimitError::NotResolved`]) where shooting names no boundary either.
//! - [`ContactCurve`], the page's curve over many frequencies, by continuation in f: the
//!   orbit at the limit and eta are solved together by Newton's method on the collocation
//!   equations plus the extra equation n(tau*) = 0 at the orbit's minimum of n (tau*
//!   re-located each iteration), starting from the neighbouring frequency's limit orbit.
//!   Where that fails the point falls back on [`contact_limit`]. Each point spends at most
//!   a budget of LU work ([`POINT_MAX_WORK`]); a point that needs more is reported as not
//!   computed, with the budget and the largest eta found in contact. A point whose search
//!   ends at a failure naming no boundary is not computed either, with that failure as
//!   its cause (the curve does not spend the shooting search's seconds).

use crate::error::SolveError;
use crate::model::groups::Groups;
use crate::model::loaded::{loaded_equilibrium_groups, loaded_first_order};
use crate::model::params::{BotParams, ETA};
use crate::model::rhs::Model;
use crate::numerics::fourier::{grid, Series};
use crate::numerics::regula_falsi::{illinois, Trial};
use crate::orbit::collocation::{
    self, periodic_orbit_allowing_contact_loss_with, Effort, PeriodicOrbit, Unknowns, Workspace,
    Workspaces, MAX_HARMONICS, RESIDUAL_TOLERANCE,
};
use crate::orbit::shooting_limit::{limit_by_shooting, ShootingBoundary, ShootingUnresolved};
use serde::Serialize;
use std::fmt;

/// Relative width of the final bracket on eta, for the CLI-grade answer.
pub const ETA_TOLERANCE: f64 = 1e-6;
/// A coarser bracket for the page's curve: 0.1% is far below what a plot can show.
pub const DISPLAY_TOLERANCE: f64 = 1e-3;
const MAX_EVALUATIONS: usize = 40;

/// Which boundary ends the family of orbits in contact as eta grows. Serialised as
/// `contact_lost` or `force_balance_singular`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LimitKind {
    /// n_min reaches zero: past it the bot would hop.
    ContactLost,
    /// The force balance at the bristle tip becomes singular first (the denominator of n
    /// reaches 0, n grows without bound) while n_min is still positive: past it the model
    /// has no orbit.
    ForceBalanceSingular,
}

impl LimitKind {
    /// The serialised token, e.g. "force_balance_singular".
    pub fn as_str(self) -> &'static str {
        match self {
            LimitKind::ContactLost => "contact_lost",
            LimitKind::ForceBalanceSingular => "force_balance_singular",
        }
    }

    /// The number standing for it where limits cross to the page as numbers (the contact
    /// limit's points sent from a worker): the status codes of the full curve's records,
    /// 1 contact lost and 4 force balance singular.
    pub fn code(self) -> f64 {
        match self {
            LimitKind::ContactLost => 1.0,
            LimitKind::ForceBalanceSingular => 4.0,
        }
    }

    /// The kind a [`LimitKind::code`] stands for; None for any other number.
    pub fn from_code(code: f64) -> Option<Self> {
        match code {
            1.0 => Some(LimitKind::ContactLost),
            4.0 => Some(LimitKind::ForceBalanceSingular),
            _ => None,
        }
    }

    /// The boundary at the first eta past the family's end: an orbit with n_min <= 0
    /// (`error` None) or the solver's [`SolveError::ContactLost`] is contact loss, its
    /// [`SolveError::ForceBalanceSingular`] the singular force balance (and so is
    /// [`SolveError::Jamming`], the singular set under the friction limit); any other
    /// failure names no boundary (None).
    fn of_failure(error: Option<&SolveError>) -> Option<Self> {
        match error {
            None | Some(SolveError::ContactLost { .. }) => Some(LimitKind::ContactLost),
            Some(SolveError::ForceBalanceSingular { .. } | SolveError::Jamming { .. }) => {
                Some(LimitKind::ForceBalanceSingular)
            }
            Some(_) => None,
        }
    }
}

impl From<ShootingBoundary> for LimitKind {
    fn from(b: ShootingBoundary) -> Self {
        match b {
            ShootingBoundary::ContactLost => LimitKind::ContactLost,
            ShootingBoundary::ForceBalanceSingular => LimitKind::ForceBalanceSingular,
        }
    }
}

/// Which solver's orbits found a [`ContactLimit`]. Serialised as `collocation` or
/// `shooting`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LimitMethod {
    /// Fourier collocation (the orbit solver): the bracketing search's orbits.
    Collocation,
    /// RK4 shooting ([`crate::orbit::shooting_limit`]), where the collocation failed
    /// short of any boundary: the bracket's upper end, and above it both ends, are
    /// shooting's.
    Shooting,
}

/// Contact limit at one frequency.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ContactLimit {
    /// The eta where n_min reaches zero (midpoint of the final bracket, whose relative
    /// width is the requested tolerance), or where the force balance becomes singular
    /// first ([`ContactLimit::limit_kind`]); None if contact holds up to eta = 5.
    pub eta_max: Option<f64>,
    /// Which boundary `eta_max` is; None with it.
    pub limit_kind: Option<LimitKind>,
    /// The loaded linearisation's estimate 1 / |N| (infinite if N = 0).
    pub eta_linear: f64,
    /// Orbits solved (collocation and shooting together).
    pub evaluations: usize,
    /// Which solver's orbits the final bracket's upper end (and `limit_kind`) is from.
    pub method: LimitMethod,
}

/// No contact limit from [`contact_limit`].
#[derive(Debug, Clone, PartialEq)]
pub enum ContactLimitError {
    /// The bracketing search's own error: [`SolveError::NoStartingGuess`] or
    /// [`SolveError::ContactLimitNotBracketed`].
    Search(SolveError),
    /// The collocation found no orbit at `eta_failed` and named no boundary there, and RK4
    /// shooting above it named none either (`shooting`): where the family of orbits in
    /// contact ends is not resolved.
    NotResolved {
        /// Largest eta with an orbit in contact, by collocation.
        eta_in_contact: f64,
        /// The eta where the collocation failed.
        eta_failed: f64,
        /// The collocation's failure there.
        collocation: SolveError,
        /// What shooting found above (boxed: a fold's data is large).
        shooting: Box<ShootingUnresolved>,
    },
}

impl fmt::Display for ContactLimitError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ContactLimitError::Search(e) => e.fmt(f),
            ContactLimitError::NotResolved {
                eta_in_contact,
                eta_failed,
                collocation,
                shooting,
            } => write!(
                f,
                "contact limit not resolved: collocation keeps contact up to eta = \
                 {eta_in_contact:.6} and fails at eta = {eta_failed:.6} without a boundary \
                 ({collocation}); {shooting}"
            ),
        }
    }
}

impl std::error::Error for ContactLimitError {}

impl From<SolveError> for ContactLimitError {
    fn from(e: SolveError) -> Self {
        ContactLimitError::Search(e)
    }
}

/// eta_lin = 1 / |N| from the loaded first-order solution (see module docs).
pub fn linear_contact_limit(g: &Groups) -> Option<f64> {
    let fo = loaded_first_order(g)?;
    let amp = fo.n.norm();
    Some(if amp > 0.0 { 1.0 / amp } else { f64::INFINITY })
}

/// The full model's contact limit at the frequency of `g` (its eta is ignored), bracketed
/// to `tolerance` relative ([`ETA_TOLERANCE`] or [`DISPLAY_TOLERANCE`]). Where the final
/// bracket's upper end is a collocation failure that names no boundary, the limit is
/// searched by RK4 shooting from there ([`limit_by_shooting`]; [`LimitMethod::Shooting`]).
/// Errors: [`SolveError::NoStartingGuess`] without a loaded equilibrium (no linear
/// estimate to start from); [`SolveError::ContactLimitNotBracketed`] when contact still
/// holds after the budget of orbit solves; [`ContactLimitError::NotResolved`] where
/// shooting names no boundary either. The collocation's orbits share one [`Workspaces`].
pub fn contact_limit(g: &Groups, tolerance: f64) -> Result<ContactLimit, ContactLimitError> {
    crate::orbit::cost::timed(crate::orbit::cost::Stage::ContactLimit, || {
        contact_limit_untimed(g, tolerance)
    })
}

/// [`contact_limit`] without its cost measured.
fn contact_limit_untimed(g: &Groups, tolerance: f64) -> Result<ContactLimit, ContactLimitError> {
    let found = bracketed_search(&mut Workspaces::new(), g, tolerance, f64::INFINITY)?;
    let Some((eta_failed, UpperEnd::NoOrbit(collocation))) = found.upper else {
        return Ok(found.limit);
    };
    if found.limit.limit_kind.is_some() {
        return Ok(found.limit);
    }
    match limit_by_shooting(g, found.lower, eta_failed, tolerance) {
        Ok(by_shooting) => Ok(ContactLimit {
            eta_max: by_shooting.eta_max,
            limit_kind: by_shooting.boundary.map(LimitKind::from),
            evaluations: found.limit.evaluations + by_shooting.trials,
            method: LimitMethod::Shooting,
            ..found.limit
        }),
        Err(shooting) => Err(ContactLimitError::NotResolved {
            eta_in_contact: found.lower.0,
            eta_failed,
            collocation,
            shooting: Box::new(shooting),
        }),
    }
}

/// What the bracketing search found, with what the curve needs to continue from it.
struct Bracketed {
    limit: ContactLimit,
    /// The last orbit in contact: the lower end of the final bracket (at eta = 5 when
    /// contact holds there); None if no orbit in contact was found.
    in_contact: Option<PeriodicOrbit>,
    /// The lower end of the final bracket: (eta, n_min) with n_min > 0.
    lower: (f64, f64),
    /// The upper end's eta, and why it is the upper end.
    upper: Option<(f64, UpperEnd)>,
}

/// Why the upper end of the final bracket is past the contact limit.
enum UpperEnd {
    /// The orbit there has n_min <= 0: a true sign change of n_min.
    ContactLost,
    /// The solver found no orbit there: the bracket may hold the end of the family of
    /// orbits in contact rather than a root of n_min.
    NoOrbit(SolveError),
}

/// The bracketing search behind [`contact_limit`] (see its docs), reusing `workspaces`,
/// within `max_work` of LU work (in factorisations of the largest grid's Newton matrix,
/// as [`Workspaces::factorisation_work`] counts; infinite for [`contact_limit`]): where a
/// solve would need more, the search ends with [`SolveError::WorkBudgetExhausted`] (its
/// `eta_reached` the largest eta found in contact, its `work` the search's).
fn bracketed_search(
    workspaces: &mut Workspaces,
    g: &Groups,
    tolerance: f64,
    max_work: f64,
) -> Result<Bracketed, SolveError> {
    let eta_linear = linear_contact_limit(g).ok_or(SolveError::NoStartingGuess {
        alpha: g.alpha,
        epsilon: g.epsilon,
    })?;
    let work_start = workspaces.factorisation_work();
    let mut search = Search {
        workspaces,
        g,
        guess: None,
        evaluations: 0,
        work_start,
        max_work,
        over_budget: None,
    };
    let bracket = search.bracket(eta_linear);
    if let Some(e) = search.over_budget_error(bracket.lower()) {
        return Err(e);
    }
    let (lower, upper) = match bracket {
        Bracket::Found { lower, upper } => (lower, upper),
        Bracket::HoldsAtTop { lower } => {
            return Ok(Bracketed {
                limit: ContactLimit {
                    eta_max: None,
                    limit_kind: None,
                    eta_linear,
                    evaluations: search.evaluations,
                    method: LimitMethod::Collocation,
                },
                in_contact: search.guess,
                lower,
                upper: None,
            });
        }
        Bracket::NotFound { lower } => {
            return Err(SolveError::ContactLimitNotBracketed {
                eta_in_contact: lower.0,
                evaluations: search.evaluations,
            });
        }
    };
    let (lower, (upper_eta, upper_result)) = search.refine(lower, upper, tolerance);
    if let Some(e) = search.over_budget_error(lower) {
        return Err(e);
    }
    Ok(Bracketed {
        limit: ContactLimit {
            eta_max: Some(0.5 * (lower.0 + upper_eta)),
            // None where the upper end's failure names no boundary (the caller decides).
            limit_kind: LimitKind::of_failure(upper_result.as_ref().err()),
            eta_linear,
            evaluations: search.evaluations,
            method: LimitMethod::Collocation,
        },
        in_contact: search.guess,
        lower,
        upper: Some((
            upper_eta,
            match upper_result {
                Ok(_) => UpperEnd::ContactLost,
                Err(e) => UpperEnd::NoOrbit(e),
            },
        )),
    })
}

/// The lower end of a bracket: (eta, n_min) of an orbit in contact (n_min > 0).
type LowerEnd = (f64, f64);
/// The upper end of a bracket: eta and the orbit's n_min there (<= 0), or why no orbit was
/// found.
type UpperTrial = (f64, Result<f64, SolveError>);

/// What growing eta from the linear estimate found.
enum Bracket {
    /// A sign change (or the end of the orbits in contact) between the two ends.
    Found { lower: LowerEnd, upper: UpperTrial },
    /// Contact holds at eta = 5 (the top of eta's range).
    HoldsAtTop { lower: LowerEnd },
    /// The budget of orbit solves was spent with contact holding.
    NotFound { lower: LowerEnd },
}

impl Bracket {
    /// The lower end reached (in contact).
    fn lower(&self) -> LowerEnd {
        match self {
            Bracket::Found { lower, .. }
            | Bracket::HoldsAtTop { lower }
            | Bracket::NotFound { lower } => *lower,
        }
    }
}

/// The state the bracketing search's phases share: the orbit solves at one frequency.
struct Search<'a> {
    workspaces: &'a mut Workspaces,
    g: &'a Groups,
    /// The last orbit in contact: the next solve's guess.
    guess: Option<PeriodicOrbit>,
    /// Orbits solved.
    evaluations: usize,
    /// [`Workspaces::factorisation_work`] when the search began.
    work_start: f64,
    /// The search's budget of LU work (see [`bracketed_search`]).
    max_work: f64,
    /// Set when a solve ran out of the budget: that solve's error. The search then ends:
    /// its upper end is not known to be past the limit.
    over_budget: Option<SolveError>,
}

impl Search<'_> {
    /// LU work spent by the search so far.
    fn work_spent(&self) -> f64 {
        self.workspaces.factorisation_work() - self.work_start
    }

    /// The search's [`SolveError::WorkBudgetExhausted`] when a solve ran out of its
    /// budget, with the largest eta in contact (`lower`) as `eta_reached`.
    fn over_budget_error(&self, lower: LowerEnd) -> Option<SolveError> {
        let iterations = match self.over_budget.as_ref()? {
            SolveError::WorkBudgetExhausted { iterations, .. } => *iterations,
            _ => 0,
        };
        Some(SolveError::WorkBudgetExhausted {
            work: self.work_spent(),
            max_work: self.max_work,
            eta_reached: lower.0,
            harmonics: self.guess.as_ref().map_or(0, |o| o.tau.len() / 2),
            iterations,
        })
    }

    /// Grow eta by 1.25x from 0.9 eta_lin until contact is lost, it holds at eta = 5, or
    /// the budget is spent.
    fn bracket(&mut self, eta_linear: f64) -> Bracket {
        // lower: in contact (n > 0); upper: contact lost (n <= 0, or no orbit).
        let mut lower = (0.0_f64, 1.0_f64);
        let mut eta = (0.9 * eta_linear).min(ETA.max);
        loop {
            match self.n_min_at(eta) {
                Ok(n) if n > 0.0 => {
                    lower = (eta, n);
                    if eta >= ETA.max {
                        return Bracket::HoldsAtTop { lower };
                    }
                    eta = (eta * 1.25).min(ETA.max);
                }
                other => {
                    return Bracket::Found {
                        lower,
                        upper: (eta, other),
                    }
                }
            }
            if self.evaluations > MAX_EVALUATIONS || self.over_budget.is_some() {
                return Bracket::NotFound { lower };
            }
        }
    }

    /// Shrink the bracket to `tolerance` relative by the Illinois variant of regula falsi
    /// (halving the retained end's value when the same end is kept twice), bisecting while
    /// the upper end has no orbit: the final (lower, upper) ends.
    fn refine(&mut self, lo: LowerEnd, hi: UpperTrial, tolerance: f64) -> (LowerEnd, UpperTrial) {
        let hi_value = hi.1.as_ref().ok().copied();
        illinois(lo, hi, hi_value, tolerance, |eta| {
            if self.evaluations >= MAX_EVALUATIONS || self.over_budget.is_some() {
                return None;
            }
            Some(match self.n_min_at(eta) {
                Ok(n) if n > 0.0 => Trial::Below(n),
                other => Trial::Above {
                    value: other.as_ref().ok().copied(),
                    end: other,
                },
            })
        })
    }

    /// n_min of the orbit at `eta` (the solver's error if no orbit is found), solved
    /// within what is left of the budget of LU work (a solve that runs out of it sets
    /// `over_budget`); keeps in-contact orbits as the next guess.
    fn n_min_at(&mut self, eta: f64) -> Result<f64, SolveError> {
        self.evaluations += 1;
        let effort = Effort {
            max_work: self.max_work - self.work_spent(),
            ..Effort::CONTACT_SEARCH
        };
        let solved = if effort.max_work > 0.0 {
            periodic_orbit_allowing_contact_loss_with(
                self.workspaces,
                &self.g.with_eta(eta),
                self.guess.as_ref(),
                effort,
            )
        } else {
            Err(SolveError::WorkBudgetExhausted {
                work: self.work_spent(),
                max_work: self.max_work,
                eta_reached: 0.0,
                harmonics: 0,
                iterations: 0,
            })
        };
        if let Err(e @ SolveError::WorkBudgetExhausted { .. }) = &solved {
            self.over_budget = Some(e.clone());
        }
        let o = solved?;
        let n = o.n_min;
        if n > 0.0 {
            self.guess = Some(o);
        }
        Ok(n)
    }
}

// ---- the curve by continuation in frequency ----------------------------------------------

/// Spectral tail the limit orbits are resolved to (relative top-third amplitude, as
/// [`crate::orbit::collocation::TAIL_TOLERANCE`]). The resolution error it leaves in n_min
/// is of the same order, so eta_max is off by about 1e-6 relative, a thousand times below
/// [`DISPLAY_TOLERANCE`]; the sharp orbits at large eta need 1.5-2x fewer harmonics than at
/// the contact search's 1e-8 (and 3-8x cheaper Newton iterations).
const LIMIT_TAIL: f64 = 1e-6;
/// A continuation step starts on the coarsest grid whose dropped harmonics are below this
/// fraction of [`LIMIT_TAIL`] in the neighbour's orbit, leaving room for the orbit to
/// sharpen a little without a second, finer Newton solve.
const COARSENING_MARGIN: f64 = 0.1;
/// Rungs of the harmonic ladder below the neighbour's resolution where a continuation step
/// starts (each rung about 1.5x fewer harmonics, 3.4x cheaper Newton iterations).
const COARSE_START_RUNGS: usize = 1;
/// ... but never below this many harmonics, which every limit orbit needs.
const MIN_START_HARMONICS: usize = 32;
/// Newton step and residual tolerances on the rungs below the neighbour's resolution: the
/// next rung corrects the rest (and an under-resolved orbit near n = 0 may not get its
/// residual to [`RESIDUAL_TOLERANCE`]).
const STEPPING_STONE: Tolerance = Tolerance {
    step: 1e-6,
    residual: 1e-6,
};
/// Newton's tolerances on the final rung.
const FINAL: Tolerance = Tolerance {
    step: LIMIT_STEP_TOLERANCE,
    residual: RESIDUAL_TOLERANCE,
};

/// When Newton on one rung ends: a full step below `step` (relative to 1 + |x|, eta)
/// with a residual (max-norm) below `residual`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Tolerance {
    step: f64,
    residual: f64,
}
/// Harmonic amplitudes below this are rounding noise (as in the orbit solver).
const ROUNDING_FLOOR: f64 = 1e-14;
/// Newton on the augmented system from a continuation predictor converges in a few
/// iterations; more means the predictor is outside the basin.
const MAX_LIMIT_ITERATIONS: usize = 16;
/// Full Newton steps below this (relative to 1 + |x|, eta) end the iteration: convergence is
/// at least linear with a rate below [`CHORD_CONTRACTION`], so the error left is smaller
/// still, 1e-5 of [`DISPLAY_TOLERANCE`].
const LIMIT_STEP_TOLERANCE: f64 = 1e-8;
/// A chord step (old LU factors) is kept only while it cuts the residual at least this much.
const CHORD_CONTRACTION: f64 = 0.25;
/// Most halvings of the step in the line search.
const MAX_HALVINGS: usize = 10;
/// Armijo constant of the line search.
const SUFFICIENT_DECREASE: f64 = 1e-4;
/// Most halvings of a frequency step whose Newton solve failed before the point falls back
/// on the bracketing search (a step is cut to at most 1/4).
const MAX_STEP_HALVINGS: usize = 2;
/// The predicted eta_max / eta_lin may change by at most this factor from the neighbour's.
const MAX_RATIO_CHANGE: f64 = 2.0;
/// Oversampling of the grid when the minimum of n is located (as the orbit solver does).
const MINIMUM_OVERSAMPLING: usize = 4;
/// Most LU work one point of a [`ContactCurve`] may spend (continuation, bracketing search
/// and polish together), in factorisations of the largest grid's Newton matrix (about
/// 0.1 s each natively, see [`Workspaces::factorisation_work`]); a solve checks it between
/// its levels, so its last level may overshoot it by a few. Ordinary points spend 0.01-2
/// of it, the costliest point of the bots of `tests/contact_limit.rs` 11; the sharp orbits
/// near a hard bot's family end (mu = 50 s/m above 20 Hz: 100-256 harmonics) need 20-300,
/// and such a point is reported as not computed ([`SolveError::WorkBudgetExhausted`] in
/// [`CurveError::NotFound`]) rather than holding the panel for up to 40 s.
pub const POINT_MAX_WORK: f64 = 16.0;
/// The budget of a point right after one that ran out of its budget: the sharp orbits that
/// cost it hold over a range of frequencies, so the next point gets less before it is
/// given up too, and a hard bot's curve ends in seconds (the points of ordinary orbits
/// that follow, as for mu = 50 s/m from 5 to 19 Hz after 3 Hz, need less than this).
pub const AFTER_GAP_MAX_WORK: f64 = 2.0;

/// How a point of the [`ContactCurve`] was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Followed from the neighbouring frequency (Newton on the orbit together with eta, or
    /// one orbit solve at eta = 5 when contact holds up to there).
    Continuation,
    /// The bracketing search of [`contact_limit`] (the first point, or after a failed
    /// continuation step), polished by Newton on the orbit together with eta when it found
    /// a sign change of n_min.
    BracketingSearch,
}

/// The family of orbits in contact ended (the solver found no orbit past `eta_reached`)
/// before n_min reached zero: the reported eta_max is then where the family ends, not a
/// root of n_min.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FamilyEnd {
    /// Largest eta with an orbit in contact.
    pub eta_reached: f64,
    /// n_min of that orbit (positive).
    pub n_min: f64,
    /// Why the orbit solver found no orbit just above.
    #[serde(serialize_with = "display")]
    pub reason: SolveError,
}

fn display<S: serde::Serializer>(e: &SolveError, s: S) -> Result<S::Ok, S::Error> {
    s.collect_str(e)
}

/// One point of the contact-limit curve.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CurvePoint {
    /// Frequency f (Hz).
    pub f_hz: f64,
    /// The largest eta keeping contact, n_min(f, eta_max) = 0; None if contact holds up to
    /// eta = 5 (the top of eta's range).
    pub eta_max: Option<f64>,
    /// The loaded linearisation's estimate 1 / |N| (infinite if N = 0).
    pub eta_linear: f64,
    /// Calls of the orbit solver (the bracketing search's trial etas, the check at eta = 5).
    pub evaluations: usize,
    /// Newton iterations on the orbit together with eta.
    pub newton_iterations: usize,
    /// How it was found.
    pub method: Method,
    /// Set when the family of orbits in contact ends before n_min reaches zero.
    pub family_end: Option<FamilyEnd>,
    /// Which boundary `eta_max` is: `force_balance_singular` when the family ends at the
    /// singular set of the force balance, else `contact_lost`; None with `eta_max`.
    pub limit_kind: Option<LimitKind>,
}

/// No contact limit at one frequency of a [`ContactCurve`].
#[derive(Debug, Clone, PartialEq)]
pub enum CurveError {
    /// Neither continuation nor the bracketing search found the limit at `f_hz`; a
    /// `cause` [`SolveError::WorkBudgetExhausted`] says the point was given up at its
    /// budget of LU work ([`POINT_MAX_WORK`]), its `eta_reached` the largest eta found in
    /// contact.
    NotFound {
        /// Frequency f (Hz).
        f_hz: f64,
        /// The bracketing search's error.
        cause: SolveError,
    },
}

impl fmt::Display for CurveError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CurveError::NotFound { f_hz, cause } => {
                write!(f, "no contact limit at {f_hz} Hz: {cause}")
            }
        }
    }
}

impl std::error::Error for CurveError {}

/// The contact-limit curve over a list of frequencies, one point per call of `next`, by
/// continuation in f (module docs). Each point agrees with [`contact_limit`] at
/// [`ETA_TOLERANCE`] to within [`DISPLAY_TOLERANCE`] (`tests/contact_limit.rs`).
///
/// ```
/// use bristlebot::orbit::contact_limit::ContactCurve;
/// let mut curve = ContactCurve::new(&bristlebot::BotParams::default(), vec![5.0, 6.0]);
/// let first = curve.next().unwrap().unwrap();
/// assert!(first.eta_max.unwrap() > 0.0);
/// ```
#[derive(Debug)]
pub struct ContactCurve {
    bot: BotParams,
    frequencies: std::vec::IntoIter<f64>,
    workspaces: Workspaces,
    grids: Grids,
    previous: Previous,
    /// Whether the last point ran out of its budget of LU work (the next one then gets
    /// [`AFTER_GAP_MAX_WORK`]).
    after_gap: bool,
}

/// What the next frequency continues from.
#[derive(Debug)]
enum Previous {
    /// Nothing: bracketing search.
    Nothing,
    /// A limit orbit (n_min = 0).
    Limit(LimitOrbit),
    /// Contact held at eta = 5: the orbit there.
    HoldsAtTop(Unknowns),
}

/// An orbit at the contact limit: the unknowns and eta solved together.
#[derive(Debug, Clone)]
struct LimitOrbit {
    f_hz: f64,
    eta: f64,
    eta_linear: f64,
    /// d(eta_max / eta_lin)/df from the previous continuation step, when there was one.
    ratio_slope: Option<f64>,
    x: Unknowns,
    /// The limit orbit this one was continued from (frequency and unknowns), for the secant
    /// predictor of the next step.
    before: Option<(f64, Unknowns)>,
    /// Newton iterations spent on it.
    iterations: usize,
}

impl LimitOrbit {
    /// A limit orbit found without continuation (no slope or orbit before it to extrapolate
    /// from): at (f (Hz), eta, eta_lin), with unknowns `x` found in `iterations`.
    fn without_history(
        (f_hz, eta, eta_linear): (f64, f64, f64),
        x: Unknowns,
        iterations: usize,
    ) -> Self {
        LimitOrbit {
            f_hz,
            eta,
            eta_linear,
            ratio_slope: None,
            x,
            before: None,
            iterations,
        }
    }
}

/// The largest harmonic amplitude of `x` from `from` up, relative to the oscillation, the
/// worse of the two fields (the orbit solver's spectral tail when `from` = 2K/3 + 1).
fn relative_tail(x: &Unknowns, from: usize) -> f64 {
    let mut worst = 0.0_f64;
    for v in [&x.dtheta, &x.w] {
        let s = Series::from_samples(v);
        let tail = s.tail_amplitude(from);
        if tail > ROUNDING_FLOOR {
            worst = worst.max(tail / s.oscillation_amplitude().max(ROUNDING_FLOOR));
        }
    }
    worst
}

/// The orbit solver's ladder of harmonics: about 1.5x more each level (multiples of 4).
fn next_harmonics(k: usize) -> usize {
    collocation::next_harmonics(k, MAX_HARMONICS)
}

/// The rung of the ladder below `k` (the largest whose next is at least `k`), at least the
/// first rung.
fn previous_harmonics(k: usize) -> usize {
    let mut rung = crate::orbit::collocation::INITIAL_HARMONICS;
    while next_harmonics(rung) < k {
        rung = next_harmonics(rung);
    }
    rung.min(k)
}

/// The spectral tail at K harmonics, as the orbit solver measures it.
fn tail_from(k: usize) -> usize {
    2 * k / 3 + 1
}

impl ContactCurve {
    /// The curve of `bot` at `frequencies` (Hz, computed in the order given; neighbours
    /// should be close for continuation to pay off, as in an increasing list).
    pub fn new(bot: &BotParams, frequencies: Vec<f64>) -> Self {
        ContactCurve {
            bot: *bot,
            frequencies: frequencies.into_iter(),
            workspaces: Workspaces::new(),
            grids: Grids::new(),
            previous: Previous::Nothing,
            after_gap: false,
        }
    }

    /// The point at `f_hz`, continuing from the previous one where possible.
    fn point(&mut self, f_hz: f64) -> Result<CurvePoint, CurveError> {
        let max_work = if self.after_gap {
            AFTER_GAP_MAX_WORK
        } else {
            POINT_MAX_WORK
        };
        let work_limit = self.work_done() + max_work;
        self.grids.allow_work(max_work);
        let g = Groups::new(&self.bot, f_hz, 0.0);
        let not_found = |cause| CurveError::NotFound { f_hz, cause };
        let eta_linear = linear_contact_limit(&g).ok_or_else(|| {
            not_found(SolveError::NoStartingGuess {
                alpha: g.alpha,
                epsilon: g.epsilon,
            })
        })?;
        let theta_e = loaded_equilibrium_groups(g.alpha, g.epsilon)
            .map(|e| e.theta_e)
            .ok_or_else(|| {
                not_found(SolveError::NoStartingGuess {
                    alpha: g.alpha,
                    epsilon: g.epsilon,
                })
            })?;
        let point = |eta_max, evaluations, newton_iterations| CurvePoint {
            f_hz,
            eta_max,
            eta_linear,
            evaluations,
            newton_iterations,
            method: Method::Continuation,
            family_end: None,
            limit_kind: None,
        };
        let top_seed = match std::mem::replace(&mut self.previous, Previous::Nothing) {
            Previous::Limit(from) => {
                let predicted = predict_eta(&from, f_hz, eta_linear);
                if predicted <= ETA.max {
                    match self.follow(&from, f_hz, MAX_STEP_HALVINGS, theta_e) {
                        Ok(limit) if limit.eta <= ETA.max => {
                            let (eta, iterations) = (limit.eta, limit.iterations);
                            self.previous = Previous::Limit(limit);
                            return Ok(point(Some(eta), 0, iterations));
                        }
                        // Found above eta = 5: does contact hold at 5?
                        Ok(limit) => Some(limit.x.resampled(limit.x.len(), ETA.max / limit.eta)),
                        // A failed step: the bracketing search below.
                        Err(_) => None,
                    }
                } else {
                    let x = predict_orbit(&from, f_hz, predicted);
                    Some(x.resampled(x.len(), ETA.max / predicted))
                }
            }
            Previous::HoldsAtTop(x) => Some(x),
            Previous::Nothing => None,
        };
        if let Some(x) = top_seed {
            if let Some(p) = self.check_top(&g, f_hz, theta_e, x, eta_linear) {
                return Ok(p);
            }
        }
        let work_start = work_limit - max_work;
        self.bracketing(&g, (f_hz, theta_e, eta_linear), work_limit)
            .map_err(|e| not_found(of_point_budget(e, self.work_done() - work_start, max_work)))
    }

    /// Contact at eta = 5 from the guess `x` there: holds (a point with no limit), or is
    /// lost and the limit is found by Newton from that orbit; None when neither settles it.
    fn check_top(
        &mut self,
        g: &Groups,
        f_hz: f64,
        theta_e: f64,
        x: Unknowns,
        eta_linear: f64,
    ) -> Option<CurvePoint> {
        let top = g.with_eta(ETA.max);
        let (x, _, mut iterations) = self
            .grids
            .solve(
                &LimitSystem::new(&top, theta_e, Extra::FixedEta),
                x,
                ETA.max,
            )
            .ok()?;
        let mut point = CurvePoint {
            f_hz,
            eta_max: None,
            eta_linear,
            evaluations: 0,
            newton_iterations: iterations,
            method: Method::Continuation,
            family_end: None,
            limit_kind: None,
        };
        if self.grids.n_min(&top, theta_e, &x)? > 0.0 {
            self.previous = Previous::HoldsAtTop(x);
            return Some(point);
        }
        let (x, eta, limit_iterations) = self
            .grids
            .solve(
                &LimitSystem::new(g, theta_e, Extra::ContactLimit),
                x,
                ETA.max,
            )
            .ok()
            .filter(|(_, eta, _)| *eta <= ETA.max)?;
        iterations += limit_iterations;
        point.eta_max = Some(eta);
        point.newton_iterations = iterations;
        self.previous = Previous::Limit(LimitOrbit::without_history(
            (f_hz, eta, eta_linear),
            x,
            iterations,
        ));
        Some(point)
    }

    /// Follow the limit from `from` to `f_hz`, halving the step up to `halvings` times.
    fn follow(
        &mut self,
        from: &LimitOrbit,
        f_hz: f64,
        halvings: usize,
        theta_e: f64,
    ) -> Result<LimitOrbit, LimitFailure> {
        match self.step(from, f_hz, theta_e) {
            Ok(limit) => Ok(limit),
            Err(e) if halvings == 0 => Err(e),
            Err(_) => {
                let middle = 0.5 * (from.f_hz + f_hz);
                let mid = self.follow(from, middle, halvings - 1, theta_e)?;
                let mut end = self.follow(&mid, f_hz, halvings - 1, theta_e)?;
                end.iterations += mid.iterations;
                Ok(end)
            }
        }
    }

    /// One continuation step: predictor from `from`, Newton on the orbit with eta at `f_hz`.
    fn step(
        &mut self,
        from: &LimitOrbit,
        f_hz: f64,
        theta_e: f64,
    ) -> Result<LimitOrbit, LimitFailure> {
        let g = Groups::new(&self.bot, f_hz, 0.0);
        let eta_linear = linear_contact_limit(&g).ok_or(LimitFailure::NoLinearEstimate)?;
        let eta = predict_eta(from, f_hz, eta_linear);
        let x = predict_orbit(from, f_hz, eta);
        let (x, eta, iterations) =
            self.grids
                .solve(&LimitSystem::new(&g, theta_e, Extra::ContactLimit), x, eta)?;
        let ratio = |e: f64, lin: f64| e / lin;
        let ratio_slope = (eta_linear.is_finite() && from.eta_linear.is_finite())
            .then(|| {
                (ratio(eta, eta_linear) - ratio(from.eta, from.eta_linear)) / (f_hz - from.f_hz)
            })
            .filter(|s| s.is_finite());
        Ok(LimitOrbit {
            f_hz,
            eta,
            eta_linear,
            ratio_slope,
            x,
            before: Some((from.f_hz, from.x.clone())),
            iterations,
        })
    }

    /// LU work done by both caches so far.
    fn work_done(&self) -> f64 {
        self.workspaces.factorisation_work() + self.grids.workspaces.factorisation_work()
    }

    /// The bracketing search at `g` (at f (Hz), about theta_e, with eta_lin), then Newton
    /// on the orbit with eta from its last orbit in contact, so that the next frequency
    /// can continue from a limit orbit; both until [`ContactCurve::work_done`] reaches
    /// `work_limit` ([`SolveError::WorkBudgetExhausted`] when the search needs more; an
    /// unfinished polish leaves the search's answer).
    fn bracketing(
        &mut self,
        g: &Groups,
        (f_hz, theta_e, eta_linear): (f64, f64, f64),
        work_limit: f64,
    ) -> Result<CurvePoint, SolveError> {
        let max_work = work_limit - self.work_done();
        let found = bracketed_search(&mut self.workspaces, g, DISPLAY_TOLERANCE, max_work)?;
        self.grids.allow_work(work_limit - self.work_done());
        let mut point = CurvePoint {
            f_hz,
            eta_max: found.limit.eta_max,
            eta_linear,
            evaluations: found.limit.evaluations,
            newton_iterations: 0,
            method: Method::BracketingSearch,
            family_end: None,
            limit_kind: None,
        };
        match (found.upper, found.in_contact) {
            (None, Some(orbit)) => self.previous = Previous::HoldsAtTop(Unknowns::of_orbit(&orbit)),
            (Some((_, UpperEnd::NoOrbit(reason))), _) => {
                if found.limit.limit_kind.is_none() {
                    // The search's solver failed short of any boundary: no limit known.
                    return Err(reason);
                }
                point.family_end = Some(FamilyEnd {
                    eta_reached: found.lower.0,
                    n_min: found.lower.1,
                    reason,
                });
            }
            (Some((upper, UpperEnd::ContactLost)), Some(orbit)) => {
                let lower = found.lower.0;
                let start = found.limit.eta_max.unwrap_or(upper);
                let x = Unknowns::of_orbit(&orbit);
                let x = x.resampled(x.len(), start / orbit.groups.eta);
                // The polished root must lie in the bracket (with a little slack for the
                // resolution of the orbits at its ends).
                let slack = DISPLAY_TOLERANCE * upper;
                let system = LimitSystem::new(g, theta_e, Extra::ContactLimit);
                if let Ok((x, eta, iterations)) = self.grids.solve(&system, x, start) {
                    point.newton_iterations = iterations;
                    if eta >= lower - slack && eta <= upper + slack {
                        point.eta_max = Some(eta);
                        self.previous = Previous::Limit(LimitOrbit::without_history(
                            (f_hz, eta, eta_linear),
                            x,
                            iterations,
                        ));
                    }
                }
            }
            (_, None) => {}
        }
        Ok(point)
    }
}

impl Iterator for ContactCurve {
    type Item = Result<CurvePoint, CurveError>;

    fn next(&mut self) -> Option<Self::Item> {
        let f_hz = self.frequencies.next()?;
        let r = self.point(f_hz);
        self.after_gap = matches!(
            r,
            Err(CurveError::NotFound {
                cause: SolveError::WorkBudgetExhausted { .. },
                ..
            })
        );
        Some(r.map(|mut p| {
            let reason = p.family_end.as_ref().map(|end| &end.reason);
            // The bracketing search's points whose failure names no boundary are errors
            // (ContactCurve::bracketing): every family end here names one.
            p.limit_kind = p.eta_max.and_then(|_| LimitKind::of_failure(reason));
            p
        }))
    }
}

/// The search's error with, where it ran out of LU work, the point's `work` and budget
/// `max_work` in place of the search's own.
fn of_point_budget(error: SolveError, work: f64, max_work: f64) -> SolveError {
    match error {
        SolveError::WorkBudgetExhausted {
            eta_reached,
            harmonics,
            iterations,
            ..
        } => SolveError::WorkBudgetExhausted {
            work,
            max_work,
            eta_reached,
            harmonics,
            iterations,
        },
        other => other,
    }
}

/// eta_max at `f_hz` predicted from the limit `from`: its ratio to the linear estimate,
/// extrapolated with the last step's slope, times the linear estimate at `f_hz` (the linear
/// estimate carries the resonance, so the ratio varies slowly).
fn predict_eta(from: &LimitOrbit, f_hz: f64, eta_linear: f64) -> f64 {
    if !(eta_linear.is_finite() && from.eta_linear.is_finite()) {
        return from.eta;
    }
    let ratio = from.eta / from.eta_linear;
    let extrapolated = ratio + from.ratio_slope.unwrap_or(0.0) * (f_hz - from.f_hz);
    let ratio = extrapolated.clamp(ratio / MAX_RATIO_CHANGE, ratio * MAX_RATIO_CHANGE);
    ratio * eta_linear
}

/// The limit orbit at `f_hz` predicted from `from`: by the secant through the orbit before
/// it when there is one (it follows the change of shape and phase with f), else `from`'s
/// orbit with its oscillation scaled to the predicted `eta`.
fn predict_orbit(from: &LimitOrbit, f_hz: f64, eta: f64) -> Unknowns {
    let n = from.x.len();
    match &from.before {
        Some((f0, x0)) if *f0 != from.f_hz => {
            let s = (f_hz - from.f_hz) / (from.f_hz - f0);
            let x0 = x0.resampled(n, 1.0);
            let extrapolate = |a: &[f64], b: &[f64]| -> Vec<f64> {
                a.iter().zip(b).map(|(a, b)| a + s * (a - b)).collect()
            };
            Unknowns {
                dtheta: extrapolate(&from.x.dtheta, &x0.dtheta),
                w: extrapolate(&from.x.w, &x0.w),
            }
        }
        _ => from.x.resampled(n, eta / from.eta),
    }
}

/// Why Newton on the orbit together with eta gave no limit orbit (the caller falls back).
#[derive(Debug, Clone, Copy, PartialEq)]
enum LimitFailure {
    /// No linear estimate at the frequency (no loaded first-order solution).
    NoLinearEstimate,
    /// No acceptable decrease, or too many iterations: `residual` at the last iterate.
    Stopped { residual: f64 },
    /// The Newton matrix was singular.
    Singular,
    /// The equations could not be evaluated at the start (den <= 0, or eta <= 0).
    LeftDomain,
    /// The spectrum had not decayed with the most harmonics allowed.
    Unresolved { harmonics: usize },
    /// The point's budget of LU work ([`POINT_MAX_WORK`], or [`AFTER_GAP_MAX_WORK`]) was
    /// spent.
    OverBudget,
}

/// The equation added to the collocation equations, with eta as the extra unknown.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Extra {
    /// n(tau*) = 0 at the orbit's minimum of n: the orbit at the contact limit.
    ContactLimit,
    /// eta = the model's eta: the plain periodic orbit (the check at eta = 5).
    FixedEta,
}

/// The augmented collocation system at one frequency: unknowns dtheta, w (N each) and eta;
/// equations R1, R2 (N each, the orbit solver's, on a [`Workspace`] with the extra unknown)
/// and the [`Extra`] one.
struct LimitSystem {
    m: Model,
    theta_e: f64,
    extra: Extra,
}

impl LimitSystem {
    /// The system of `g` (its eta is only the target of [`Extra::FixedEta`]) about the
    /// loaded equilibrium `theta_e`.
    fn new(g: &Groups, theta_e: f64, extra: Extra) -> Self {
        LimitSystem {
            m: Model::new(g),
            theta_e,
            extra,
        }
    }

    /// Residuals (and, if asked, the Jacobian) at (`x`, `eta`) in `ws`; the max-norm, or
    /// None outside the model's domain.
    fn evaluate(&self, ws: &mut Workspace, x: &Unknowns, eta: f64, jacobian: bool) -> Option<f64> {
        if !(eta > 0.0) {
            return None;
        }
        let norm = ws.evaluate_at_eta(&self.m, self.theta_e, x, eta, jacobian)?;
        let (residual, row) = match self.extra {
            // eta - m.eta = 0: the plain orbit at the eta of the model.
            Extra::FixedEta => (eta - self.m.eta, jacobian.then(|| fixed_eta_row(ws.n))),
            Extra::ContactLimit => {
                // n at its minimum over the period is zero.
                let (tau_star, n_min) =
                    Series::from_samples(&ws.normal.n).minimum(MINIMUM_OVERSAMPLING);
                if !n_min.is_finite() {
                    return None;
                }
                (n_min, jacobian.then(|| contact_limit_row(ws, tau_star)))
            }
        };
        ws.set_extra_equation(residual, row.as_deref())?;
        Some(norm.max(residual.abs()))
    }
}

/// The Jacobian row of eta - m.eta = 0: zero but for d/d eta = 1.
fn fixed_eta_row(n: usize) -> Vec<f64> {
    let mut row = vec![0.0; 2 * n + 1];
    row[2 * n] = 1.0;
    row
}

/// The Jacobian row of n(tau*) = 0 from the normal force of the last evaluation in `ws`:
/// n(tau*) = sum_j c_j(tau*) n_j with the cardinal functions c_j of the grid; tau* is a
/// minimum, so moving it changes n(tau*) only to second order (d/d eta = 0).
fn contact_limit_row(ws: &Workspace, tau_star: f64) -> Vec<f64> {
    let n = ws.n;
    let normal = &ws.normal;
    let cardinal: Vec<f64> = grid(n).iter().map(|t| cardinal(n, tau_star - t)).collect();
    let mut row = vec![0.0; 2 * n + 1];
    for k in 0..n {
        // d n_j / d dtheta_k = n_theta_j delta_jk + n_p_j D1_jk
        let mut sum = cardinal[k] * normal.n_theta[k];
        for (j, c) in cardinal.iter().enumerate() {
            sum += c * normal.n_p[j] * ws.derivative_row(j)[k];
        }
        row[k] = sum;
        row[n + k] = cardinal[k] * normal.n_w[k];
    }
    row
}

/// Cardinal function of the trigonometric interpolant on an odd grid of `n` points, at an
/// offset `delta` from its node: sin(N delta / 2) / (N sin(delta / 2)), 1 at the node.
fn cardinal(n: usize, delta: f64) -> f64 {
    let half = 0.5 * delta;
    let den = n as f64 * half.sin();
    if den.abs() < 1e-12 {
        // Near a node (delta a multiple of 2 pi, N odd): the limit is 1.
        1.0
    } else {
        (n as f64 * half).sin() / den
    }
}

/// Workspaces of the augmented system by grid size, made on first use.
#[derive(Debug)]
struct Grids {
    workspaces: Workspaces,
    /// The [`Workspaces::factorisation_work`] of `workspaces` past which Newton ends
    /// ([`LimitFailure::OverBudget`]): the current point's budget.
    work_limit: f64,
}

impl Grids {
    fn new() -> Self {
        Grids {
            workspaces: Workspaces::with_extra_unknown(),
            work_limit: f64::INFINITY,
        }
    }

    /// Allow `max_work` more LU work from now on.
    fn allow_work(&mut self, max_work: f64) {
        self.work_limit = self.workspaces.factorisation_work() + max_work;
    }

    /// Newton on the orbit together with eta of `system` from (`x`, `eta`), on the
    /// coarsest ladder grid that resolves `x`, refined until the spectral tail is below
    /// [`LIMIT_TAIL`]: (unknowns, eta_max, Newton iterations).
    fn solve(
        &mut self,
        system: &LimitSystem,
        x: Unknowns,
        eta: f64,
    ) -> Result<(Unknowns, f64, usize), LimitFailure> {
        let resolved = coarsened(x);
        let k_resolved = resolved.len() / 2;
        // Start a few rungs lower still: iterations there are cheap, and the finer levels
        // then need one or two each.
        let mut k_start = k_resolved;
        for _ in 0..COARSE_START_RUNGS {
            k_start = previous_harmonics(k_start).max(k_start.min(MIN_START_HARMONICS));
        }
        let mut x = resolved.resampled(2 * k_start + 1, 1.0);
        let mut eta = eta;
        let mut iterations = 0;
        loop {
            if self.workspaces.factorisation_work() > self.work_limit {
                return Err(LimitFailure::OverBudget);
            }
            let k = x.len() / 2;
            // Below the neighbour's resolution the level is a stepping stone: converge loosely.
            let tolerance = if k < k_resolved {
                STEPPING_STONE
            } else {
                FINAL
            };
            let (converged, e, its) = self.newton(system, x, eta, tolerance)?;
            iterations += its;
            eta = e;
            if relative_tail(&converged, tail_from(k)) <= LIMIT_TAIL {
                if tolerance == FINAL {
                    return Ok((converged, eta, iterations));
                }
                let (converged, e, its) = self.newton(system, converged, eta, FINAL)?;
                return Ok((converged, e, iterations + its));
            }
            if k >= MAX_HARMONICS {
                return Err(LimitFailure::Unresolved { harmonics: k });
            }
            x = converged.resampled(2 * next_harmonics(k) + 1, 1.0);
        }
    }

    /// Newton's method with a backtracking line search on the augmented system on the grid
    /// of `x`, stopping as `tolerance` says:
    /// (unknowns, eta, iterations). The LU factors of the Newton matrix are reused (chord
    /// steps) while each step cuts the residual at least [`CHORD_CONTRACTION`]-fold, and
    /// refreshed otherwise: from a close predictor most levels need one factorisation.
    fn newton(
        &mut self,
        system: &LimitSystem,
        x: Unknowns,
        eta: f64,
        tolerance: Tolerance,
    ) -> Result<(Unknowns, f64, usize), LimitFailure> {
        let work_left = self.work_limit - self.workspaces.factorisation_work();
        let ws = self.workspaces.get(x.len());
        let mut newton = LimitNewton::start(system, ws, (x, eta), tolerance, work_left)?;
        for iteration in 1..=MAX_LIMIT_ITERATIONS {
            if newton.iteration()? == Progress::Converged {
                return Ok((newton.x, newton.eta, iteration));
            }
        }
        Err(LimitFailure::Stopped {
            residual: newton.res,
        })
    }

    /// n_min of the orbit `x` at `g` (None outside the model's domain).
    fn n_min(&mut self, g: &Groups, theta_e: f64, x: &Unknowns) -> Option<f64> {
        let ws = self.workspaces.get(x.len());
        LimitSystem::new(g, theta_e, Extra::FixedEta).evaluate(ws, x, g.eta, false)?;
        Some(
            Series::from_samples(&ws.normal.n)
                .minimum(MINIMUM_OVERSAMPLING)
                .1,
        )
    }
}

/// Where an iteration of [`LimitNewton`] left the solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Progress {
    /// Converged at the current iterate.
    Converged,
    /// Not yet: iterate again.
    Continue,
}

/// The state of Newton's method on the augmented system (see [`Grids::newton`]): the
/// iterate (unknowns and eta) and its residual, the trial buffers, and whether the LU
/// factors in the workspace are those at the current iterate.
struct LimitNewton<'a> {
    system: &'a LimitSystem,
    ws: &'a mut Workspace,
    tolerance: Tolerance,
    x: Unknowns,
    eta: f64,
    /// Max-norm of the residual at (`x`, `eta`).
    res: f64,
    trial: Unknowns,
    /// The Newton step (length 2N + 1), solved in place of the negated residual.
    step: Vec<f64>,
    /// Whether the factors are those of the Newton matrix at the current iterate.
    fresh: bool,
    /// LU work this solve may still spend (in factorisations of the largest grid's matrix).
    work_left: f64,
}

impl<'a> LimitNewton<'a> {
    /// The residual and factorised Jacobian at (`x`, `eta`), with `work_left` of LU work to
    /// spend.
    fn start(
        system: &'a LimitSystem,
        ws: &'a mut Workspace,
        (x, eta): (Unknowns, f64),
        tolerance: Tolerance,
        work_left: f64,
    ) -> Result<Self, LimitFailure> {
        let size = 2 * x.len() + 1;
        let mut newton = LimitNewton {
            system,
            ws,
            tolerance,
            trial: x.clone(),
            x,
            eta,
            // Set by the refresh below.
            res: f64::INFINITY,
            step: vec![0.0; size],
            fresh: true,
            work_left,
        };
        newton.refresh()?;
        Ok(newton)
    }

    /// A fresh residual and LU-factorised Jacobian at the current iterate, if the budget
    /// allows one more factorisation.
    fn refresh(&mut self) -> Result<(), LimitFailure> {
        if !(self.work_left > 0.0) {
            return Err(LimitFailure::OverBudget);
        }
        // The unit of Workspaces::factorisation_work: the largest grid's 1026 unknowns.
        self.work_left -= (self.step.len() as f64 / 1026.0).powi(3);
        self.res = self
            .system
            .evaluate(self.ws, &self.x, self.eta, true)
            .ok_or(LimitFailure::LeftDomain)?;
        self.ws.factor().map_err(|_| LimitFailure::Singular)?;
        self.fresh = true;
        Ok(())
    }

    /// The Newton step with the kept factors into `step`, and its max-norm.
    fn newton_step(&mut self) -> Result<f64, LimitFailure> {
        for (s, r) in self.step.iter_mut().zip(&self.ws.residual) {
            *s = -r;
        }
        self.ws
            .solve(&mut self.step)
            .ok_or(LimitFailure::Singular)?;
        let step_norm = self.step.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        if !step_norm.is_finite() {
            return Err(LimitFailure::Singular);
        }
        Ok(step_norm)
    }

    /// Backtracking from the full step: (t, residual, eta) at the first trial x + t step
    /// with sufficient decrease (or at rounding level); only the full step with factors
    /// that are not fresh (a chord step); `None` if none qualifies.
    fn line_search(&mut self) -> Option<(f64, f64, f64)> {
        let n = self.x.len();
        let mut t = 1.0;
        for _ in 0..=MAX_HALVINGS {
            for i in 0..n {
                self.trial.dtheta[i] = self.x.dtheta[i] + t * self.step[i];
                self.trial.w[i] = self.x.w[i] + t * self.step[n + i];
            }
            let trial_eta = self.eta + t * self.step[2 * n];
            if let Some(r) = self.system.evaluate(self.ws, &self.trial, trial_eta, false) {
                if r <= (1.0 - SUFFICIENT_DECREASE * t) * self.res || r <= ROUNDING_FLOOR {
                    return Some((t, r, trial_eta));
                }
            }
            t *= 0.5;
            if !self.fresh {
                // A chord step that does not decrease the residual: refresh instead.
                break;
            }
        }
        None
    }

    /// One iteration: a step, the convergence test, and keeping or refreshing the factors.
    fn iteration(&mut self) -> Result<Progress, LimitFailure> {
        let step_norm = self.newton_step()?;
        let accepted = self.line_search();
        let scale = 1.0 + self.x.max_abs().max(self.eta);
        let tolerance = self.tolerance;
        let Some((t, new_res, new_eta)) = accepted else {
            if !self.fresh {
                self.refresh()?;
                return Ok(Progress::Continue);
            }
            // No decrease along the Newton direction: at rounding level that is success.
            if step_norm <= 10.0 * tolerance.step * scale && self.res <= tolerance.residual {
                return Ok(Progress::Converged);
            }
            return Err(LimitFailure::Stopped { residual: self.res });
        };
        std::mem::swap(&mut self.x, &mut self.trial);
        self.eta = new_eta;
        let contraction = new_res / self.res;
        self.res = new_res;
        if t == 1.0 && step_norm <= tolerance.step * scale && self.res <= tolerance.residual {
            return Ok(Progress::Converged);
        }
        if t == 1.0 && contraction <= CHORD_CONTRACTION {
            // Keep the factors; the residual at x is already in the workspace (the
            // accepted trial was evaluated last).
            self.fresh = false;
        } else {
            self.refresh()?;
        }
        Ok(Progress::Continue)
    }
}

/// `x` on the coarsest grid of the harmonic ladder whose dropped and top-third harmonics
/// are below [`COARSENING_MARGIN`] times [`LIMIT_TAIL`] (unchanged if none is coarser).
fn coarsened(x: Unknowns) -> Unknowns {
    let k_now = x.len() / 2;
    let mut k = crate::orbit::collocation::INITIAL_HARMONICS;
    while k < k_now {
        if relative_tail(&x, tail_from(k)) <= COARSENING_MARGIN * LIMIT_TAIL {
            return x.resampled(2 * k + 1, 1.0);
        }
        k = next_harmonics(k);
    }
    x
}
