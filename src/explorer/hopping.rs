//! The hybrid model (hopping) on the page: what crosses from a sweep worker about the
//! motion past contact loss, and the worker's hopping pass over its contact-lost points
//! (docs/MODEL.md, "Hopping: the hybrid model").
//!
//! A share of the sweep first solves all its points with the contact model; then, in the
//! same job (so the contact curve is not slowed and a newer job still cancels it between
//! points), it finds the hybrid model's motion at each of its points that lose contact,
//! with the CLI's own [`complete_hopping`], each started from the motion of its nearest
//! neighbour already solved in the same run of contact-lost points (the CLI's `curve`
//! starts each from the previous one). A hybrid solve from rest costs a few ms to tens of
//! ms (over a hundred periods), one from the next point's motion a tenth of that, so the
//! pass takes them in order ([`HOPPING_STRIDE`] 1), each from its neighbour's motion. As in the
//! CLI's sweep ([`crate::report::hopping::complete_sweep_regimes`]), a point next to one
//! whose search found no motion gets the direct attempt only, and a point without motion
//! next to one that has a motion is tried again from it.

use crate::draw::time_series::TimeSeries;
use crate::model::groups::{velocity_scale_mm_s, Groups};
use crate::model::params::BotParams;
use crate::orbit::collocation::{periodic_orbit_allowing_contact_loss, Effort, PeriodicOrbit};
use crate::orbit::hybrid::{hybrid_attractor_continued, HybridOrbit, Phase, Sample};
use crate::orbit::hybrid::{Regime, State, MAX_PERIOD_MULTIPLE};
use crate::report::hopping::{
    complete_hopping, complete_hopping_directly, retry_from_neighbour, without_motion, HybridReport,
};
use crate::report::point::NMinMethod;
use crate::report::point::{FullStatus, PointReport};
use std::f64::consts::TAU;
use std::fmt;

/// The hopping pass takes every this-many-th contact-lost point of a share first, then
/// the rest: 1, in order. A search started from the next point's motion settles at once;
/// one started from a motion four points away often does not (on the domain sample's
/// seed-1 bot 0, examples/domain_costs.rs, a 256-point share took 3.7 s natively with
/// every 4th point first and 0.15 s in order), and the curve fills in as calmly.
pub const HOPPING_STRIDE: usize = 1;

/// Why the hybrid model gave no motion, as it crosses from a worker (the solver's message
/// stays there; this names its kind).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NoMotion {
    /// No loaded equilibrium: the bristles collapse.
    NoEquilibrium,
    /// The force balance at the tips became singular (at a touchdown: a Painlevé-type
    /// paradox).
    ForceBalanceSingular,
    /// The integration left the model's domain.
    LeftDomain,
    /// The bot chatters on the shaker faster than the integration resolves.
    Chattering,
    /// A flight lasted longer than the model allows.
    EndlessFlight,
    /// Any other failure.
    Other,
    /// Under a friction limit mu_s >= tan(alpha + phi) the bristles wedge against the
    /// shaker (jamming, `HybridError::Jamming`).
    Jamming,
    /// The bristle angle alpha + phi reaches 90 deg on the motion found: the body would
    /// reach the shaker (`HybridError::BristleReachesShaker`).
    BristleReachesShaker,
}

impl NoMotion {
    /// Every kind, in the order of their codes (1, 2, ...).
    pub const ALL: [NoMotion; 8] = [
        NoMotion::NoEquilibrium,
        NoMotion::ForceBalanceSingular,
        NoMotion::LeftDomain,
        NoMotion::Chattering,
        NoMotion::EndlessFlight,
        NoMotion::Other,
        NoMotion::Jamming,
        NoMotion::BristleReachesShaker,
    ];

    /// The number it crosses as (1 to 8).
    pub fn code(self) -> f64 {
        (NoMotion::ALL.iter().position(|k| *k == self).unwrap_or(5) + 1) as f64
    }

    /// The kind of code `c`, if it is one.
    pub fn from_code(c: f64) -> Option<Self> {
        NoMotion::ALL
            .iter()
            .copied()
            .find(|k| k.code().to_bits() == c.to_bits())
    }

    /// The kind of a hybrid model's message (`HybridError`'s Display, as
    /// [`complete_hopping`] keeps it in `regime_message`) or of a kind's own Display (as a
    /// sweep's record puts it back into its report).
    pub fn of_message(message: &str) -> Self {
        if message.contains("(jamming)") {
            NoMotion::Jamming
        } else if message.contains("would reach the shaker") {
            NoMotion::BristleReachesShaker
        } else if message.contains("force balance") {
            NoMotion::ForceBalanceSingular
        } else if message.contains("no loaded equilibrium") {
            NoMotion::NoEquilibrium
        } else if message.contains("left the model's domain") {
            NoMotion::LeftDomain
        } else if message.contains("chatters on the shaker") {
            NoMotion::Chattering
        } else if message.contains("a flight from") || message.contains("a flight lasts") {
            NoMotion::EndlessFlight
        } else {
            NoMotion::Other
        }
    }
}

impl NoMotion {
    /// The reason in plain words, as the read-outs' sentence and the hover say it (the
    /// [`fmt::Display`] text, which [`NoMotion::of_message`] reads back, goes in their
    /// details).
    pub fn plain(self) -> &'static str {
        match self {
            NoMotion::NoEquilibrium => "the bristles collapse under the body's weight",
            NoMotion::ForceBalanceSingular => {
                "shaken this hard, the paper's friction law asks for an unbounded force on \
                 landing: the model has no answer here"
            }
            NoMotion::LeftDomain => "the motion leaves what the model can describe",
            NoMotion::Chattering => {
                "the bot bounces on the shaker faster than the model can follow"
            }
            NoMotion::EndlessFlight => "the bot would fly for longer than the model allows",
            NoMotion::Other => "the model found no steady motion",
            NoMotion::Jamming => "the bristles wedge against the shaker (jamming)",
            NoMotion::BristleReachesShaker => {
                "the bristle would tip past horizontal: the body would reach the shaker"
            }
        }
    }
}

impl fmt::Display for NoMotion {
    /// The reason as the hover and the read-outs say it.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            NoMotion::NoEquilibrium => "no loaded equilibrium: the bristles collapse",
            NoMotion::ForceBalanceSingular => {
                "the paper's friction law asks for an unbounded force on landing (the force \
                 balance at the tips is singular): the model has no answer here"
            }
            NoMotion::LeftDomain => "the hybrid integration left the model's domain",
            NoMotion::Chattering => "the bot chatters on the shaker faster than resolved",
            NoMotion::EndlessFlight => "a flight lasts longer than the model allows",
            NoMotion::Other => "the hybrid model found no motion",
            NoMotion::Jamming => {
                "the bristles wedge against the shaker (jamming): the friction limit is at \
                 least tan of the bristle angle"
            }
            NoMotion::BristleReachesShaker => {
                "the bristle would tip past horizontal: the body would reach the shaker"
            }
        })
    }
}

/// What the hopping pass found at one contact-lost point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum HoppingOutcome {
    /// The hybrid model's motion.
    Motion {
        /// Contact (a coexisting orbit in contact), hopping or irregular.
        regime: Regime,
        /// The motion's mean of w (normalised).
        mean_w: f64,
        /// Standard error of the long-time mean (irregular only).
        mean_w_std_error: Option<f64>,
        /// Fraction of the time in flight (0 to 1).
        flight_fraction: f64,
        /// The motion's period in shaker periods (None when irregular).
        period_multiple: Option<usize>,
    },
    /// No motion, and why.
    NoMotion(NoMotion),
}

/// A field of a record's hopping part that holds an impossible value: (name, value).
pub type BadHoppingField = (&'static str, f64);

impl HoppingOutcome {
    /// Numbers of the hopping part of a record: outcome code (NaN none, 0 contact, 1
    /// hopping, 2 irregular, 3 no motion), regime_mean_w, its standard error,
    /// flight_fraction, period_multiple, the no-motion reason's code (NaN where absent).
    pub const LEN: usize = 6;

    /// The outcome in a report's hybrid part: None when the hybrid model was not run.
    pub fn of_report(h: &HybridReport) -> Option<Self> {
        match (h.regime, h.regime_mean_w, h.flight_fraction) {
            (Some(regime), Some(mean_w), Some(flight_fraction)) => Some(HoppingOutcome::Motion {
                regime,
                mean_w,
                mean_w_std_error: h.regime_mean_w_std_error,
                flight_fraction,
                period_multiple: h.period_multiple,
            }),
            _ => h
                .regime_message
                .as_deref()
                .map(|m| HoppingOutcome::NoMotion(NoMotion::of_message(m))),
        }
    }

    /// The report's hybrid part for this outcome, `velocity_scale` mm/s per unit of w.
    pub fn to_report(&self, velocity_scale: f64) -> HybridReport {
        match *self {
            HoppingOutcome::Motion {
                regime,
                mean_w,
                mean_w_std_error,
                flight_fraction,
                period_multiple,
            } => HybridReport {
                regime: Some(regime),
                flight_fraction: Some(flight_fraction),
                period_multiple,
                regime_mean_w: Some(mean_w),
                regime_mean_velocity_mm_s: Some(mean_w * velocity_scale),
                regime_mean_w_std_error: mean_w_std_error,
                regime_message: None,
            },
            HoppingOutcome::NoMotion(why) => HybridReport {
                regime_message: Some(why.to_string()),
                ..HybridReport::default()
            },
        }
    }

    /// The hopping part of a record as [`HoppingOutcome::LEN`] numbers (all NaN for None).
    pub fn to_numbers(outcome: Option<&Self>) -> [f64; HoppingOutcome::LEN] {
        let nan = f64::NAN;
        let opt = |v: Option<f64>| v.unwrap_or(nan);
        match outcome {
            None => [nan; HoppingOutcome::LEN],
            Some(HoppingOutcome::NoMotion(why)) => [3.0, nan, nan, nan, nan, why.code()],
            Some(HoppingOutcome::Motion {
                regime,
                mean_w,
                mean_w_std_error,
                flight_fraction,
                period_multiple,
            }) => [
                match regime {
                    Regime::Contact => 0.0,
                    Regime::Hopping => 1.0,
                    Regime::Irregular => 2.0,
                },
                *mean_w,
                opt(*mean_w_std_error),
                *flight_fraction,
                opt(period_multiple.map(|m| m as f64)),
                nan,
            ],
        }
    }

    /// Read the hopping part of a record (untrusted: every field is checked, and must be
    /// NaN where the outcome has no such field).
    pub fn from_numbers(n: &[f64; HoppingOutcome::LEN]) -> Result<Option<Self>, BadHoppingField> {
        let regime = match n[0] {
            c if c.is_nan() => return all_nan(n, &[]).map(|_| None),
            0.0 => Regime::Contact,
            1.0 => Regime::Hopping,
            2.0 => Regime::Irregular,
            3.0 => {
                all_nan(n, &[0, 5])?;
                let why = NoMotion::from_code(n[5]).ok_or(("no_motion", n[5]))?;
                return Ok(Some(HoppingOutcome::NoMotion(why)));
            }
            c => return Err(("regime", c)),
        };
        let finite = |field: &'static str, v: f64| v.is_finite().then_some(v).ok_or((field, v));
        let mean_w = finite("regime_mean_w", n[1])?;
        let flight_fraction = finite("flight_fraction", n[3]).and_then(|v| {
            (0.0..=1.0)
                .contains(&v)
                .then_some(v)
                .ok_or(("flight_fraction", v))
        })?;
        let irregular = regime == Regime::Irregular;
        let mean_w_std_error = match n[2] {
            e if e.is_nan() && !irregular => None,
            e if irregular && e.is_finite() && e >= 0.0 => Some(e),
            e => return Err(("regime_mean_w_std_error", e)),
        };
        let period_multiple = match n[4] {
            m if m.is_nan() && irregular => None,
            m if !irregular
                && m.fract() == 0.0
                && (1.0..=MAX_PERIOD_MULTIPLE as f64).contains(&m) =>
            {
                Some(m as usize)
            }
            m => return Err(("period_multiple", m)),
        };
        all_nan(n, &[0, 1, 2, 3, 4])?;
        Ok(Some(HoppingOutcome::Motion {
            regime,
            mean_w,
            mean_w_std_error,
            flight_fraction,
            period_multiple,
        }))
    }
}

/// Check that every number of `n` whose position is not in `used` is NaN.
fn all_nan(n: &[f64; HoppingOutcome::LEN], used: &[usize]) -> Result<(), BadHoppingField> {
    const NAMES: [&str; HoppingOutcome::LEN] = [
        "regime",
        "regime_mean_w",
        "regime_mean_w_std_error",
        "flight_fraction",
        "period_multiple",
        "no_motion",
    ];
    match (0..HoppingOutcome::LEN).find(|i| !used.contains(i) && !n[*i].is_nan()) {
        Some(i) => Err((NAMES[i], n[i])),
        None => Ok(()),
    }
}

/// The order in which a pass over `n` points solves them: every `stride`-th first (0,
/// stride, 2 stride, ...), then the rest in order, so that a wide run fills in evenly.
pub(crate) fn coarse_first(n: usize, stride: usize) -> Vec<usize> {
    let coarse = (0..n).filter(|k| k % stride == 0);
    coarse.chain((0..n).filter(|k| k % stride != 0)).collect()
}

/// The hopping pass of one share: its contact-lost points (positions in the share, in
/// order), solved every [`HOPPING_STRIDE`]-th first, then the rest (in order), each
/// started from the motion of its nearest solved neighbour in the same run of consecutive
/// contact-lost positions.
#[derive(Debug, Clone)]
pub struct HoppingPass {
    /// (position in the share, its report, its bot) of each contact-lost point.
    points: Vec<(usize, PointReport, BotParams)>,
    /// The order of solving: indices into `points`.
    order: Vec<usize>,
    /// The motion's state at tau = 0 of each point solved with a motion.
    states: Vec<Option<State>>,
    /// How many of `order` are done.
    next: usize,
    /// Points to try again from a neighbour's motion (index into `points`, the
    /// neighbour's index), before the rest of `order`.
    retries: Vec<(usize, usize)>,
    /// Whether each point was tried again from a neighbour's motion already.
    retried: Vec<bool>,
    /// Whether each point has been solved (its turn in `order` has come).
    solved: Vec<bool>,
}

impl HoppingPass {
    /// The pass over the contact-lost points among `reports` (a share's reports, in order),
    /// the bot of position i being `bot_at(i)`.
    pub fn new(reports: &[PointReport], bot_at: impl Fn(usize) -> BotParams) -> Self {
        let points: Vec<(usize, PointReport, BotParams)> = reports
            .iter()
            .enumerate()
            .filter(|(_, r)| r.full.status == FullStatus::ContactLost)
            .map(|(i, r)| (i, r.clone(), bot_at(i)))
            .collect();
        Self::at(points)
    }

    /// The pass over given contact-lost points: (position in the share, its report, its
    /// bot), in order of position (a run of consecutive positions shares its motions).
    pub fn at(points: Vec<(usize, PointReport, BotParams)>) -> Self {
        let n = points.len();
        HoppingPass {
            order: coarse_first(n, HOPPING_STRIDE),
            states: vec![None; n],
            points,
            next: 0,
            retries: Vec::new(),
            retried: vec![false; n],
            solved: vec![false; n],
        }
    }

    /// Points of the pass not solved yet (the points queued to be tried again from a
    /// neighbour's motion are solved already: they may still give records, after these).
    pub fn remaining(&self) -> usize {
        self.order.len() - self.next
    }

    /// The neighbours of point `k` in the same run of consecutive positions (left, right).
    fn run_neighbours(&self, k: usize) -> impl Iterator<Item = usize> + '_ {
        let adjacent = move |j: usize| {
            let (a, b) = (j.min(k), j.max(k));
            self.points[b].0 - self.points[a].0 == 1
        };
        let left = k.checked_sub(1).filter(|&j| adjacent(j));
        let right = Some(k + 1).filter(|&j| j < self.points.len() && adjacent(j));
        left.into_iter().chain(right)
    }

    /// After point `k` got a motion: queue its solved neighbours without motion to be
    /// tried again from it (a band of motions entered from its far side).
    fn queue_retries(&mut self, k: usize) {
        let queued: Vec<usize> = self
            .run_neighbours(k)
            .filter(|&j| !self.retried[j] && self.solved[j] && without_motion(&self.points[j].1))
            .collect();
        for j in queued {
            self.retried[j] = true;
            self.retries.push((j, k));
        }
    }

    /// Whether the nearest solved point of `k`'s run searched in vain (no motion after its
    /// search): `k` then gets the direct attempt only (as the CLI's sweep gives it to the
    /// points after the first of a run without motion).
    fn neighbour_searched_in_vain(&self, k: usize) -> bool {
        self.run_by_distance(k)
            .filter(|&(_, j)| self.solved[j])
            .min_by_key(|&(d, _)| d)
            .is_some_and(|(_, j)| without_motion(&self.points[j].1))
    }

    /// (distance, index) of every other point of `k`'s run of consecutive positions.
    fn run_by_distance(&self, k: usize) -> impl Iterator<Item = (usize, usize)> + '_ {
        let run = move |a: usize, b: usize| self.points[b].0 - self.points[a].0 == b - a;
        let left = (0..k).rev().take_while(move |&j| run(j, k));
        let right = (k + 1..self.points.len()).take_while(move |&j| run(k, j));
        left.map(move |j| (k - j, j))
            .chain(right.map(move |j| (j - k, j)))
    }

    /// The nearest solved point's state in the same run of consecutive positions as
    /// point `k`.
    fn neighbour_state(&self, k: usize) -> Option<State> {
        self.run_by_distance(k)
            .filter_map(|(d, j)| self.states[j].map(|s| (d, s)))
            .min_by_key(|(d, _)| *d)
            .map(|(_, s)| s)
    }

    /// Solve the next point: its position in the share and its report with the hybrid
    /// model's part filled in; once every point is solved, the next point without motion
    /// that a neighbour's motion gives one when tried again from it (a second report for
    /// the same position: the first said no motion); None once all are done.
    pub fn solve_next(&mut self) -> Option<(usize, &PointReport)> {
        let Some(&k) = self.order.get(self.next) else {
            return self.retry_next();
        };
        let start = self.neighbour_state(k);
        let direct = start.is_none() && self.neighbour_searched_in_vain(k);
        self.next += 1;
        self.solved[k] = true;
        let (_, report, bot) = &mut self.points[k];
        self.states[k] = if direct {
            complete_hopping_directly(report, bot, start)
        } else {
            complete_hopping(report, bot, start)
        };
        name_missing_motion(report);
        if self.states[k].is_some() {
            self.queue_retries(k);
        }
        let (position, report, _) = &self.points[k];
        Some((*position, report))
    }

    /// Once every point is solved: the points queued to be tried again from a neighbour's
    /// motion, in turn, up to the first that gets a motion (its report); None when none
    /// is left.
    fn retry_next(&mut self) -> Option<(usize, &PointReport)> {
        loop {
            let (j, from) = self.retries.pop()?;
            let Some(neighbour) = self.states[from] else {
                continue;
            };
            let (_, report, bot) = &mut self.points[j];
            self.states[j] = retry_from_neighbour(report, bot, neighbour);
            if self.states[j].is_some() {
                self.queue_retries(j);
                let (position, report, _) = &self.points[j];
                return Some((*position, report));
            }
        }
    }
}

/// At a contact-lost point whose hybrid part is still empty, say that no motion was found
/// ([`NoMotion::Other`]): the solvers always fill it in there, so a record never crosses
/// the boundary with neither a regime nor a reason.
pub fn name_missing_motion(report: &mut PointReport) {
    if report.full.status == FullStatus::ContactLost
        && report.full.hybrid == HybridReport::default()
    {
        report.full.hybrid.regime_message = Some(NoMotion::Other.to_string());
    }
}

/// The hybrid model's motion at the page's current point when it loses contact, started
/// from `start` (the contact-lost collocation orbit's state at tau = 0, when there is
/// one) and continued in eta where that fails, as the CLI's `point` finds it: fills in
/// the report's hybrid part (its regime, or why there is none) and returns the orbit for
/// the animation and the time series. Reports of other statuses are left as they are.
pub fn current_hybrid_orbit(
    bot: &BotParams,
    point: &mut PointReport,
    start: Option<State>,
) -> Option<HybridOrbit> {
    if point.full.status != FullStatus::ContactLost {
        return None;
    }
    let g = Groups::new(bot, point.f_hz, point.eta);
    let scale = velocity_scale_mm_s(bot, point.f_hz);
    match hybrid_attractor_continued(&g, start) {
        Ok(orbit) => {
            point.full.hybrid = HybridReport::of_hybrid_orbit(&orbit, scale);
            Some(orbit)
        }
        Err(e) => {
            point.full.hybrid.regime_message = Some(e.to_string());
            None
        }
    }
}

/// The orbit past contact loss at the point's drive, for the time-series panel; it also
/// fills in the point's missing n_min (how far n would dip below zero).
pub(crate) fn lost_contact_orbit(
    bot: &BotParams,
    point: &mut PointReport,
) -> Option<PeriodicOrbit> {
    let lost = periodic_orbit_allowing_contact_loss(
        &Groups::new(bot, point.f_hz, point.eta),
        None,
        Effort::INTERACTIVE,
    )
    .ok()?;
    if point.full.n_min.is_none() {
        point.full.n_min = Some(lost.n_min);
        point.full.n_min_method = Some(NMinMethod::Collocation);
    }
    Some(lost)
}

/// The first shaker period of the hybrid orbit `orbit` (of `bot` at `f_hz`) for the
/// time-series panel: the bristle angle (0 in flight), n (0 in flight), the velocity, and
/// the flight intervals; about [`TIME_SERIES_SAMPLES`] samples, with every lift-off and
/// touchdown.
pub fn hybrid_time_series(orbit: &HybridOrbit, bot: &BotParams, f_hz: f64) -> Option<TimeSeries> {
    let samples = orbit.trajectory().ok()?;
    let eps = orbit.flow.model.epsilon;
    let scale = velocity_scale_mm_s(bot, f_hz);
    let ms = |tau: f64| tau / (TAU * f_hz) * 1e3;
    let first: Vec<&Sample> = samples.iter().filter(|s| s.tau <= TAU + 1e-12).collect();
    let stride = (first.len() / TIME_SERIES_SAMPLES).max(1);
    let mut ts = TimeSeries {
        t_ms: Vec::new(),
        phi_deg: Vec::new(),
        n: Vec::new(),
        velocity_mm_s: Vec::new(),
        mean_velocity_mm_s: orbit.mean_w * scale,
        contact: orbit.regime == Regime::Contact,
        f_hz,
        flights_ms: Vec::new(),
    };
    let mut flight_from = None;
    for (i, s) in first.iter().enumerate() {
        let flying = s.phase == Phase::Flight;
        let switch = i > 0 && (first[i - 1].phase == Phase::Flight) != flying;
        match (flying, flight_from) {
            (true, None) => flight_from = Some(ms(s.tau)),
            (false, Some(a)) => {
                ts.flights_ms.push((a, ms(s.tau)));
                flight_from = None;
            }
            _ => {}
        }
        if i % stride == 0 || switch || i + 1 == first.len() {
            ts.t_ms.push(ms(s.tau));
            ts.phi_deg.push(if flying {
                0.0
            } else {
                (eps * s.state[0]).to_degrees()
            });
            ts.n.push(s.n);
            ts.velocity_mm_s.push(scale * s.state[2]);
        }
    }
    if let Some(a) = flight_from {
        ts.flights_ms.push((a, ms(TAU)));
    }
    Some(ts)
}

/// Samples of the time-series panel of a hybrid orbit (about; every switch is kept).
pub const TIME_SERIES_SAMPLES: usize = 600;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::orbit::hybrid::HybridError;

    #[test]
    fn every_hybrid_error_is_named_by_its_kind() {
        for (e, kind) in [
            (
                HybridError::NoEquilibrium {
                    alpha: 1.0,
                    epsilon: 2.0,
                },
                NoMotion::NoEquilibrium,
            ),
            (
                HybridError::ForceBalanceSingular { tau: 3.0 },
                NoMotion::ForceBalanceSingular,
            ),
            (HybridError::LeftDomain { tau: 3.0 }, NoMotion::LeftDomain),
            (
                HybridError::Chattering {
                    tau: 3.0,
                    lift_offs: 70,
                    periods: 1,
                },
                NoMotion::Chattering,
            ),
            (
                HybridError::EndlessFlight { tau: 3.0 },
                NoMotion::EndlessFlight,
            ),
            (
                HybridError::SingularTouchdown {
                    tau: 3.0,
                    landing_velocity: -0.2,
                },
                NoMotion::ForceBalanceSingular,
            ),
            (
                HybridError::Jamming {
                    tau: 3.0,
                    at_touchdown: true,
                    friction_limit: 0.8,
                    tan_angle: 0.7,
                    angle_deg: 35.0,
                },
                NoMotion::Jamming,
            ),
            (
                HybridError::BristleReachesShaker { angle_deg: 143.0 },
                NoMotion::BristleReachesShaker,
            ),
        ] {
            assert_eq!(NoMotion::of_message(&e.to_string()), kind, "{e}");
            assert_eq!(NoMotion::from_code(kind.code()), Some(kind));
        }
        // The sweep's records carry the kind, and the report's message is its Display:
        // read back, it names the same kind.
        for kind in NoMotion::ALL {
            assert_eq!(NoMotion::of_message(&kind.to_string()), kind, "{kind}");
        }
        assert_eq!(NoMotion::from_code(0.0), None);
        assert_eq!(NoMotion::from_code(1.5), None);
    }

    #[test]
    fn outcomes_cross_as_numbers_and_back_and_bad_ones_are_named() {
        let hop = HoppingOutcome::Motion {
            regime: Regime::Hopping,
            mean_w: -0.03,
            mean_w_std_error: None,
            flight_fraction: 0.43,
            period_multiple: Some(2),
        };
        let irregular = HoppingOutcome::Motion {
            regime: Regime::Irregular,
            mean_w: 0.01,
            mean_w_std_error: Some(1e-4),
            flight_fraction: 0.2,
            period_multiple: None,
        };
        let none = HoppingOutcome::NoMotion(NoMotion::ForceBalanceSingular);
        for o in [hop, irregular, none] {
            let n = HoppingOutcome::to_numbers(Some(&o));
            assert_eq!(HoppingOutcome::from_numbers(&n), Ok(Some(o)));
        }
        let n = HoppingOutcome::to_numbers(None);
        assert_eq!(HoppingOutcome::from_numbers(&n), Ok(None));
        let good = HoppingOutcome::to_numbers(Some(&hop));
        for (field, position, value) in [
            ("regime", 0, 7.0),
            ("regime_mean_w", 1, f64::INFINITY),
            ("regime_mean_w_std_error", 2, 0.1),
            ("flight_fraction", 3, 1.5),
            ("period_multiple", 4, 0.0),
            ("period_multiple", 4, 9.0),
            ("no_motion", 5, 2.0),
        ] {
            let mut n = good;
            n[position] = value;
            match HoppingOutcome::from_numbers(&n) {
                Err((f, _)) => assert_eq!(f, field),
                other => panic!("{field} = {value}: {other:?}"),
            }
        }
        let mut n = HoppingOutcome::to_numbers(Some(&none));
        n[5] = 9.0;
        assert_eq!(HoppingOutcome::from_numbers(&n), Err(("no_motion", 9.0)));
    }
}
