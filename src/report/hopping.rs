//! The hybrid model's regime at a point where the contact orbit loses contact: hopping,
//! irregular or (a coexisting orbit found by the integration) contact, with its mean
//! velocity and flight fraction (docs/MODEL.md, "Hopping: the hybrid model").

use crate::error::{ParamError, SolveError};
use crate::model::groups::{velocity_scale_mm_s, Groups};
use crate::model::loaded::loaded_equilibrium_groups;
use crate::model::params::{BotParams, Drive};
use crate::orbit::collocation::{periodic_orbit_allowing_contact_loss, Effort, PeriodicOrbit};
use crate::orbit::hybrid::{hybrid_attractor_continued_within, HybridError, State};
use crate::orbit::integrated::{
    contact_orbit_by_shooting, polished, ContactOrbitError, IntegratedOrbit,
};
use crate::report::point::{
    complete_contact_lost_n_min, evaluate_point, reaches_shaker, FullModel, FullStatus, NMinMethod,
    PointReport,
};
pub use crate::report::regime::{HybridReport, Regime};

/// How hard the hybrid model's search for a point's motion may try: the collocation
/// orbit allowing contact loss it starts from (its LU work) and its continuation in eta
/// (derivative evaluations; see [`hybrid_attractor_continued_within`]).
#[derive(Debug, Clone, Copy, PartialEq)]
struct HybridSearch {
    /// The LU work of the collocation orbit allowing contact loss (the first start), in
    /// the units of [`Effort::max_work`].
    start_max_work: f64,
    /// Derivative evaluations of the hybrid model's continuation in eta below the direct
    /// attempt.
    continuation_evaluations: usize,
}

impl HybridSearch {
    /// A point's regime after the reference collocation and the shooting
    /// ([`complete_regime`]) and the page's hopping pass ([`complete_hopping`]), bounded
    /// so that a point without motion costs a few searches from rest (docs/MODEL.md,
    /// "Effort budgets").
    const BOUNDED: HybridSearch = HybridSearch {
        start_max_work: POINT_START_MAX_WORK,
        continuation_evaluations: POINT_CONTINUATION_EVALUATIONS,
    };
    /// The direct attempt only (no continuation in eta), from the neighbour's motion or
    /// from rest (no collocation start: at a run of points without motion it costs more than
    /// the attempt): a sweep's point next to one whose search found no motion
    /// ([`complete_sweep_regimes`]).
    const DIRECT: HybridSearch = HybridSearch {
        start_max_work: 0.0,
        continuation_evaluations: 0,
    };
}

/// The LU work (factorisations of the largest grid's Newton matrix, about 0.1 s each)
/// that [`complete_regime`] gives the collocation orbit allowing contact loss, the hybrid
/// model's start: on the coverage sample (docs/MODEL.md, "Effort budgets") it is found
/// cheaply (within 0.01 s) where it is found at all, and where it is not the search
/// spent 0.2-0.7 s before failing.
pub const POINT_START_MAX_WORK: f64 = 1.0;

/// The derivative evaluations that [`complete_regime`] and [`complete_hopping`] give the
/// hybrid model's continuation in eta from rest or from the contact model's orbit (below
/// the direct attempt; [`crate::orbit::hybrid::MAX_CONTINUATION_EVALUATIONS`] for a single search, as the page's
/// current point makes it): a search from rest costs about 100 000, and on the costliest
/// bot of the domain sample (examples/domain_costs.rs, seed 1) the continuations that
/// found a motion spent 140 000-310 000, those that found none up to 1.6 million.
pub const POINT_CONTINUATION_EVALUATIONS: usize = 500_000;

/// The derivative evaluations that [`complete_regime`] gives the hybrid model's
/// continuation in eta from rest where shooting continued in eta named contact loss before the point (the
/// family of orbits in contact ends there, [`Integrated::ContactLost`] without an orbit):
/// none, the direct attempt's verdict stands. On the coverage sample (docs/MODEL.md,
/// "Effort budgets") the continuation found a motion at none of the 223 such points
/// among all the contact-lost points costlier than 0.05 s (each ended at a singular
/// touchdown, after 0.1-0.9 s of CPU).
pub const PAST_CONTACT_LOSS_CONTINUATION_EVALUATIONS: usize = 0;

/// The derivative evaluations that the hybrid model's continuation in eta gets past a fold of the
/// family of orbits in contact ([`complete_not_converged`], from the family's last orbit):
/// none, the direct attempt's verdict stands. On the 10,000-point coverage sample
/// (docs/MODEL.md, "Effort budgets") the family folds back at 4 points: at 2 the direct
/// attempt finds the motion (hopping; no continuation step spent), at the other 2 the
/// continuation (4 million steps, up to about 1 s of CPU) found none and ended with the
/// direct attempt's reason (a singular touchdown, the singular force balance).
pub const PAST_FOLD_CONTINUATION_EVALUATIONS: usize = 0;

/// The state (theta, p, w) at tau = 0 of the collocation orbit allowing contact loss,
/// the hybrid model's first start (docs/MODEL.md, "Hopping: the hybrid model"), its LU
/// work bounded by `max_work`.
fn contact_lost_start(g: &Groups, max_work: f64) -> Option<State> {
    let effort = Effort {
        max_work,
        ..Effort::REFERENCE
    };
    periodic_orbit_allowing_contact_loss(g, None, effort)
        .ok()
        .map(|o| [o.theta[0], o.p[0], o.w[0]])
}

/// Fill in the hybrid model's regime of a `contact_lost` report (CLI `point` and
/// `curve`): started from `previous` (a neighbouring point's motion) when given, else
/// from the contact-lost collocation orbit, else from rest, continued in eta where the
/// direct start fails. Reports of other statuses are left as they are. Returns the
/// motion's state at tau = 0, to start the next point of a sweep.
pub fn complete_hopping(
    report: &mut PointReport,
    bot: &BotParams,
    previous: Option<State>,
) -> Option<State> {
    complete_hopping_within(report, bot, previous, HybridSearch::BOUNDED)
}

/// [`complete_hopping`] without the continuation in eta (the direct attempt only): the
/// page's hopping pass next to a point whose search found no motion.
pub fn complete_hopping_directly(
    report: &mut PointReport,
    bot: &BotParams,
    previous: Option<State>,
) -> Option<State> {
    complete_hopping_within(report, bot, previous, HybridSearch::DIRECT)
}

/// The hybrid model's motion of a `contact_lost` report without motion so far, tried
/// again from a neighbouring point's motion `neighbour` (direct attempt only): the report
/// takes it only where a motion is found. Returns its state at tau = 0.
pub fn retry_from_neighbour(
    report: &mut PointReport,
    bot: &BotParams,
    neighbour: State,
) -> Option<State> {
    if !without_motion(report) {
        return None;
    }
    let mut retried = report.clone();
    let state = hopping_from(&mut retried, bot, Some(neighbour), 0)?;
    *report = retried;
    Some(state)
}

/// [`complete_hopping`] within the bounds `search`.
fn complete_hopping_within(
    report: &mut PointReport,
    bot: &BotParams,
    previous: Option<State>,
    search: HybridSearch,
) -> Option<State> {
    if report.full.status != FullStatus::ContactLost {
        return None;
    }
    let g = Groups::new(bot, report.f_hz, report.eta);
    let start = previous.or_else(|| {
        (search.start_max_work > 0.0)
            .then(|| contact_lost_start(&g, search.start_max_work))
            .flatten()
    });
    hopping_from(report, bot, start, search.continuation_evaluations)
}

/// The hybrid model's motion of a `contact_lost` report from `start` (rest when None),
/// its continuation in eta within `continuation_evaluations` derivative evaluations.
/// Where the hybrid model finds none, `regime_message` says why: at a singular touchdown
/// (`HybridError::SingularTouchdown`) "singular at a touchdown". The status stays
/// `contact_lost`, the permanent-contact model's verdict, as in the page's records and
/// the design map, which do not run the hybrid model.
fn hopping_from(
    report: &mut PointReport,
    bot: &BotParams,
    start: Option<State>,
    continuation_evaluations: usize,
) -> Option<State> {
    let g = Groups::new(bot, report.f_hz, report.eta);
    let scale = velocity_scale_mm_s(bot, report.f_hz);
    match hybrid_attractor_continued_within(&g, start, continuation_evaluations).0 {
        Ok(orbit) => {
            report.full.hybrid = HybridReport::of_hybrid_orbit(&orbit, scale);
            Some(orbit.y0)
        }
        Err(e) => {
            report.full.hybrid = HybridReport {
                regime_message: Some(e.to_string()),
                ..HybridReport::default()
            };
            None
        }
    }
}

/// One point as the CLI's `point` reports it ([`cli_point_report`]).
#[derive(Debug, Clone)]
pub struct CliPoint {
    /// The point's report, as the CLI prints it.
    pub report: PointReport,
    /// The collocation orbit, where one was found (in contact, or the orbit a contact-lost
    /// report came from).
    pub solved: Option<PeriodicOrbit>,
    /// The hybrid model's motion's state (theta, p, w) at tau = 0, where contact is lost
    /// and the hybrid model found a motion ([`complete_regime`]'s answer).
    pub hybrid_start: Option<State>,
}

/// One point as the CLI's `point` reports it: [`evaluate_point`] at the reference effort
/// from no guess, the n_min of a contact-lost point by shooting
/// ([`complete_contact_lost_n_min`]), then [`complete_regime`] from no previous motion.
/// The CLI (src/bin) and the page's current point solved again (`explorer::current_retry`)
/// both call it, so that the page's answer is the CLI's by construction.
pub fn cli_point_report(bot: &BotParams, drive: &Drive) -> Result<CliPoint, ParamError> {
    let (mut report, solved) = evaluate_point(bot, drive, None)?;
    complete_contact_lost_n_min(&mut report, bot);
    let hybrid_start = complete_regime(&mut report, bot, None);
    Ok(CliPoint {
        report,
        solved,
        hybrid_start,
    })
}

/// Complete a point's report where the collocation left it open (CLI `point` and
/// `curve`): a `not_converged` point gets the orbit by integration
/// ([`complete_not_converged`]), and a `contact_lost` point (also one that the integration
/// finds to lose contact) the hybrid model's regime ([`complete_hopping`], its search
/// bounded by [`POINT_START_MAX_WORK`] and [`POINT_CONTINUATION_EVALUATIONS`] so that a
/// failure is decided within a bounded cost). Returns the
/// hybrid motion's state at tau = 0 (for the next point of a sweep), if there is one. Past
/// a fold of the family of orbits in contact the hybrid model starts from the family's end
/// instead ([`Integrated::LeftFamily`]).
pub fn complete_regime(
    report: &mut PointReport,
    bot: &BotParams,
    previous: Option<State>,
) -> Option<State> {
    complete_regime_within(report, bot, previous, HybridSearch::BOUNDED)
}

/// [`complete_regime`] within the bounds `search`.
fn complete_regime_within(
    report: &mut PointReport,
    bot: &BotParams,
    previous: Option<State>,
    search: HybridSearch,
) -> Option<State> {
    match complete_not_converged(report, bot) {
        Some(Integrated::ContactLost(start)) => {
            let start = previous.or(start);
            // From rest past the end of the family that the shooting named: the direct
            // attempt only ([`PAST_CONTACT_LOSS_CONTINUATION_EVALUATIONS`]).
            let evaluations = match start {
                Some(_) => search.continuation_evaluations,
                None => PAST_CONTACT_LOSS_CONTINUATION_EVALUATIONS,
            };
            hopping_from(report, bot, start, evaluations)
        }
        Some(Integrated::InContact | Integrated::OutsideGeometry) => None,
        Some(Integrated::LeftFamily(state)) => state,
        None => complete_hopping_within(report, bot, previous, search),
    }
}

/// Whether `report` loses contact and the hybrid model found no motion there.
pub fn without_motion(report: &PointReport) -> bool {
    report.full.status == FullStatus::ContactLost && report.full.hybrid.regime.is_none()
}

/// [`complete_regime`] at every row of a sweep (`rows` in order of the swept value, all of
/// `bot`; the CLI's `curve`), the hybrid model's search continued along the sweep: each
/// point starts from the previous point's motion where it has one. The continuation in eta
/// runs at the first point of a run of points without motion, not again at the next ones
/// of the run (its neighbour's search found nothing at nearly the same settings; those
/// get the direct attempt). Then, backwards, a point without motion whose next
/// neighbour has one is tried again from that motion (a band of motions entered from
/// its far side, where the continuation in eta from rest does not reach it). A point
/// without motion so costs at most one direct attempt after the run's first, and the
/// motions found do not depend on the sweep's direction.
pub fn complete_sweep_regimes(rows: &mut [PointReport], bot: &BotParams) {
    let mut states: Vec<Option<State>> = Vec::with_capacity(rows.len());
    let mut previous = None;
    let mut searched_in_vain = false;
    for row in rows.iter_mut() {
        let search = if searched_in_vain {
            HybridSearch::DIRECT
        } else {
            HybridSearch::BOUNDED
        };
        let state = complete_regime_within(row, bot, previous, search);
        searched_in_vain = without_motion(row);
        states.push(state);
        previous = state;
    }
    for i in (0..rows.len().saturating_sub(1)).rev() {
        if let Some(next) = states[i + 1] {
            if let Some(state) = retry_from_neighbour(&mut rows[i], bot, next) {
                states[i] = Some(state);
            }
        }
    }
}

/// What [`complete_not_converged`] made of a report.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Integrated {
    /// An orbit in contact, now the report's (status `ok`).
    InContact,
    /// An orbit in contact whose bristle angle reaches 90 deg (status
    /// `bristle_reaches_shaker`): not a motion, and nothing to continue from.
    OutsideGeometry,
    /// The branch of orbits in contact ends before the point (status `contact_lost`), with
    /// the contact model's orbit at the point when the integration found one (n_min <= 0).
    ContactLost(Option<State>),
    /// The family of orbits in contact folds back before the point and the bot leaves it
    /// for a motion that is not an orbit in contact (status `contact_lost`, or where the
    /// hybrid model finds no motion the status its reason gives): the hybrid model's
    /// regime is filled in already, with the motion's state at tau = 0 when it found one.
    LeftFamily(Option<State>),
}

impl Integrated {
    /// What an orbit in contact found by integration made of the report (its `status`).
    fn of_status(status: FullStatus) -> Self {
        if status == FullStatus::BristleReachesShaker {
            Integrated::OutsideGeometry
        } else {
            Integrated::InContact
        }
    }
}

/// Where collocation left `report` `not_converged` (typically an orbit that needs more
/// harmonics than the solve allows), find the contact model's orbit by shooting
/// continued in eta ([`contact_orbit_by_shooting`]). The report then carries its verdict:
/// `ok` with mean_w, mean velocity and n_min from the integration (`n_min_method`
/// `shooting`, `residual` the periodicity defect, `harmonics` 0, the method in
/// `message`); `contact_lost` (n_min <= 0 at the point, or the family of orbits in
/// contact ending on the way), `force_balance_singular` or `jamming`, each with its message; past a
/// fold of the family ([`ContactOrbitError::Fold`]) the hybrid model's motion from the
/// family's end decides (see [`Integrated::LeftFamily`]). A point that the integration
/// does not settle either stays `not_converged`, both reasons in its message. Returns None
/// (and changes nothing) for reports of other statuses.
pub fn complete_not_converged(report: &mut PointReport, bot: &BotParams) -> Option<Integrated> {
    if report.full.status != FullStatus::NotConverged {
        return None;
    }
    let g = Groups::new(bot, report.f_hz, report.eta);
    let scale = velocity_scale_mm_s(bot, report.f_hz);
    let collocation = report.full.message.take().unwrap_or_default();
    match contact_orbit_by_shooting(&g) {
        Ok(found) if found.orbit.n_min > 0.0 => {
            report.full = integrated_full_model(&found, scale, &collocation);
            Some(Integrated::of_status(report.full.status))
        }
        Ok(found) => {
            let lost = SolveError::ContactLost {
                n_min: Some(found.orbit.n_min),
                eta_reached: g.eta,
                singular_as_near: false,
            };
            report.full = FullModel::from_result(&Err(lost), scale);
            report.full.n_min_method = Some(NMinMethod::Shooting);
            Some(Integrated::ContactLost(Some(found.orbit.y0)))
        }
        Err(ContactOrbitError::Solve(
            e @ (SolveError::ContactLost { .. }
            | SolveError::ForceBalanceSingular { .. }
            | SolveError::Jamming { .. }),
        )) => {
            let lost = matches!(e, SolveError::ContactLost { .. });
            report.full = FullModel::from_result(&Err(e), scale);
            report.full.message = report
                .full
                .message
                .take()
                .map(|m| format!("{m} (found by shooting continued in eta; {collocation})"));
            lost.then_some(Integrated::ContactLost(None))
        }
        Err(fold @ ContactOrbitError::Fold { state, .. }) => Some(leave_folded_family(
            report,
            &g,
            scale,
            &fold,
            Departure::FromTheFold(state),
            &collocation,
        )),
        // Near both boundaries at once the integration does not say which one ends the
        // family, but the point lies past its end either way: the bot's motion there is
        // the hybrid model's, from rest (an orbit in contact where that settles on one).
        Err(spent @ ContactOrbitError::FineBudgetSpent { .. }) => {
            match loaded_equilibrium_groups(g.alpha, g.epsilon) {
                Some(e) => Some(leave_folded_family(
                    report,
                    &g,
                    scale,
                    &spent,
                    Departure::FromRest([e.theta_e, 0.0, 0.0]),
                    &collocation,
                )),
                None => {
                    report.full.message =
                        Some(format!("{collocation}; shooting continued in eta: {spent}"));
                    None
                }
            }
        }
        Err(e) => {
            report.full.message = Some(format!("{collocation}; shooting continued in eta: {e}"));
            None
        }
    }
}

/// Where the hybrid model starts when the family of orbits in contact ends before the
/// point.
#[derive(Debug, Clone, Copy)]
enum Departure {
    /// From the last orbit's state below a fold of the family.
    FromTheFold(State),
    /// From rest (the loaded equilibrium), where the family's end is near both boundaries
    /// at once and the integration ran out of its budget before naming one.
    FromRest(State),
}

/// The report of a point past the end of the family of orbits in contact (`fold`: a fold,
/// its last orbit's state below it the start; or the end near both boundaries, the start
/// from rest, see [`Departure`]): the bot's motion is the hybrid model's from there. Where that motion never flies and its
/// state is an orbit of the contact model (shooting on the adaptive map converges from
/// it with n_min > 0, [`polished`]), it is the point's orbit in contact (`ok`, a coexisting family);
/// otherwise the status is `contact_lost` with the hybrid model's regime, or, where the
/// hybrid model finds no motion, its reason: `contact_lost` past a lift-off (a singular
/// touchdown), `force_balance_singular` in contact, `not_converged` where its integration
/// is no longer finite.
fn leave_folded_family(
    report: &mut PointReport,
    g: &Groups,
    scale: f64,
    fold: &ContactOrbitError,
    departure: Departure,
    collocation: &str,
) -> Integrated {
    let (state, leaves) = match departure {
        Departure::FromTheFold(state) => (state, "the bot leaves it, and its motion from there"),
        Departure::FromRest(state) => (state, "the bot's motion from rest"),
    };
    let motion =
        hybrid_attractor_continued_within(g, Some(state), PAST_FOLD_CONTINUATION_EVALUATIONS).0;
    let in_contact = motion
        .as_ref()
        .ok()
        .filter(|h| h.regime == Regime::Contact)
        .and_then(|h| polished(g, h.y0).ok())
        .filter(|o| o.orbit.n_min > 0.0);
    if let Some(found) = in_contact {
        let why = format!("{fold}; the bot settles on a coexisting orbit; {collocation}");
        report.full = integrated_full_model(&found, scale, &why);
        return Integrated::of_status(report.full.status);
    }
    let lost = SolveError::ContactLost {
        n_min: None,
        eta_reached: g.eta,
        singular_as_near: false,
    };
    report.full = FullModel::from_result(&Err(lost), scale);
    match motion {
        Ok(orbit) => {
            report.full.message = Some(format!(
                "{fold}: {leaves} is the hybrid model's {} (flight fraction {:.3}); \
                 {collocation}",
                orbit.regime, orbit.flight_fraction
            ));
            report.full.hybrid = HybridReport::of_hybrid_orbit(&orbit, scale);
            Integrated::LeftFamily(Some(orbit.y0))
        }
        Err(e) => {
            // Past a lift-off the hybrid model's own verdict (a singular touchdown, say)
            // stays under `contact_lost`, as everywhere; in contact it is the singular
            // force balance; an integration that is no longer finite is not converged.
            report.full.status = match e {
                HybridError::ForceBalanceSingular { .. } => FullStatus::ForceBalanceSingular,
                HybridError::Jamming {
                    at_touchdown: false,
                    ..
                } => FullStatus::Jamming,
                HybridError::BristleReachesShaker { .. } => FullStatus::BristleReachesShaker,
                HybridError::LeftDomain { .. } | HybridError::NoEquilibrium { .. } => {
                    FullStatus::NotConverged
                }
                _ => FullStatus::ContactLost,
            };
            report.full.message = Some(format!(
                "{fold}: {leaves} (the hybrid model's): {e}; {collocation}"
            ));
            report.full.hybrid = HybridReport {
                regime_message: Some(e.to_string()),
                ..HybridReport::default()
            };
            Integrated::LeftFamily(None)
        }
    }
}

/// The report of an orbit in contact found by integration (`collocation`: why collocation
/// did not resolve it); `bristle_reaches_shaker` where the orbit's bristle angle reaches 90
/// deg along it ([`IntegratedOrbit::largest_bristle_angle`]).
fn integrated_full_model(found: &IntegratedOrbit, scale: f64, collocation: &str) -> FullModel {
    let o = &found.orbit;
    let angle = found.largest_bristle_angle;
    if reaches_shaker(angle) {
        let how = format!("found by {} ({collocation})", found.integration);
        return FullModel::reaching_shaker(
            angle,
            o.n_min,
            o.residual,
            found.iterations,
            0,
            NMinMethod::Shooting,
            &how,
        );
    }
    FullModel {
        status: FullStatus::Ok,
        mean_w: Some(o.mean_w),
        mean_velocity_mm_s: Some(o.mean_w * scale),
        n_min: Some(o.n_min),
        contact: true,
        residual: Some(o.residual),
        iterations: found.iterations,
        harmonics: 0,
        n_min_method: Some(NMinMethod::Shooting),
        message: Some(format!(
            "orbit found by {} (periodicity defect {:.1e}, force-balance margin {:.3}): \
             {collocation}",
            found.integration, o.residual, found.margin
        )),
        hybrid: HybridReport::of_contact_orbit(Some(o.mean_w), scale),
    }
}
