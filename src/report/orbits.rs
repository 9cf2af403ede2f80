//! Every periodic orbit in contact at one operating point, with its stability: where the
//! resonance bends over, two stable orbits (and an unstable one between them) coexist at
//! the same frequency, and which one the bot settles on depends on where it came from.
//!
//! The orbits are found by pseudo-arclength continuation of the branch in f
//! ([`crate::orbit::arclength`]) from a frequency [`WINDOW_FACTOR`] times lower and from
//! one [`WINDOW_FACTOR`] times higher across the point, around any fold met on the way; each
//! orbit's stability comes from its Floquet multipliers ([`crate::orbit::floquet`]). An
//! orbit whose bristle angle alpha + phi reaches 90 deg is outside the model's geometry
//! (the body would reach the shaker; docs/MODEL.md, "Geometric validity") and is not
//! listed.
//!
//! [`all_motions`] adds the hybrid model's stable periodic motions with flight phases
//! (hopping): found from rest, from the point's own motion, and continued along f from both
//! ends of the same window (each start the previous frequency's motion), so that motions
//! which coexist at the point, each reached from one side, are all listed.

use crate::error::ParamError;
use crate::model::groups::{velocity_scale_mm_s, Groups};
use crate::model::params::{BotParams, Drive, FREQUENCY};
use crate::model::rhs::Model;
use crate::orbit::arclength::continue_branch;
use crate::orbit::collocation::PeriodicOrbit;
use crate::orbit::floquet::floquet;
use crate::orbit::hybrid::{
    hybrid_attractor, hybrid_attractor_continued, HybridOrbit, Regime, State,
};
use crate::orbit::integrated::{largest_bristle_angle_along, FINE_STEPS};
use crate::report::point::reaches_shaker;
use serde::Serialize;

/// The branches are continued from f / WINDOW_FACTOR and from f WINDOW_FACTOR (within
/// the frequency's range) to the other end: a fold of the resonance lies within a few
/// percent of it, and the two ends are far enough from it to have a single orbit.
pub const WINDOW_FACTOR: f64 = 1.5;
/// Two orbits are the same when their states at tau = 0 differ by less than this,
/// relative to 1 + the state's size (distinct orbits at one frequency are distinct
/// points of the one-period map; the solvers agree to 1e-9 or better).
const SAME_ORBIT: f64 = 1e-6;

/// Which regime an orbit is in. Serialised as `contact` or `hopping`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum OrbitRegime {
    /// The bristles stay on the shaker over the whole period (n > 0).
    Contact,
    /// The hybrid model's periodic motion with flight phases.
    Hopping,
}

/// Frequencies of each continuation of the hybrid model's motions along f from an end of
/// the window to the point ([`all_motions`]).
pub const MOTION_CONTINUATION_STEPS: usize = 16;

/// One periodic orbit in contact at the point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CoexistingOrbit {
    /// Mean velocity `<w>` (normalised).
    pub mean_w: f64,
    /// Mean velocity (mm/s).
    pub mean_velocity_mm_s: f64,
    /// Smallest normal force n = N / (M g) over the period.
    pub n_min: f64,
    /// Its regime.
    pub regime: OrbitRegime,
    /// Its period in shaker periods (1 for an orbit in contact).
    pub period_multiple: usize,
    /// The fraction of the time in flight (0 in contact).
    pub flight_fraction: f64,
    /// Whether it is linearly stable (every Floquet multiplier inside the unit circle).
    pub stable: bool,
    /// The largest |Floquet multiplier|: above 1 the orbit is unstable.
    pub floquet_max: f64,
    /// Its state (theta, p, w) at tau = 0.
    #[serde(skip)]
    pub state: [f64; 3],
}

/// The orbits in contact at one point and the folds met on the way there.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AllOrbits {
    /// Every orbit in contact, by increasing `mean_w`.
    pub orbits: Vec<CoexistingOrbit>,
    /// The folds of the branches followed (Hz), increasing, each once.
    pub folds_hz: Vec<f64>,
}

impl AllOrbits {
    /// Add the hybrid model's motion `orbit` (its `entry`) unless the same motion is
    /// listed: an entry of the same period whose state is one of this motion's strobe
    /// states (its state after 0, ..., m - 1 periods).
    fn add_motion(&mut self, orbit: &HybridOrbit, entry: CoexistingOrbit) {
        let mut strobe = vec![orbit.y0];
        for _ in 1..entry.period_multiple {
            let Some(&last) = strobe.last() else { break };
            match orbit.flow.run(0.0, last, 1, false, None) {
                Ok(run) => strobe.push(run.end),
                Err(_) => return,
            }
        }
        let same = |o: &CoexistingOrbit| {
            o.regime == OrbitRegime::Hopping
                && o.period_multiple == entry.period_multiple
                && strobe.iter().any(|y| same_state(&o.state, y))
        };
        if !self.orbits.iter().any(same) {
            self.orbits.push(entry);
        }
    }

    /// How many of the orbits are stable.
    pub fn stable_count(&self) -> usize {
        self.orbits.iter().filter(|o| o.stable).count()
    }

    /// Add `orbit` unless an orbit with the same state is already listed.
    fn add(&mut self, orbit: CoexistingOrbit) {
        let same = |o: &CoexistingOrbit| same_state(&o.state, &orbit.state);
        if orbit.n_min > 0.0 && !self.orbits.iter().any(same) {
            self.orbits.push(orbit);
        }
    }
}

/// Whether the state `a` at tau = 0 is `b`'s, to [`SAME_ORBIT`] relative to 1 + |b_i|.
fn same_state(a: &[f64; 3], b: &[f64; 3]) -> bool {
    (0..3).all(|i| (a[i] - b[i]).abs() <= SAME_ORBIT * (1.0 + b[i].abs()))
}

/// Every orbit in contact at `drive` ([`all_orbits`]) and every stable periodic motion of
/// the hybrid model with flight phases found there (see the module's description; `motion`
/// the point's own, its state at tau = 0), by increasing `mean_w`. A motion is listed once
/// whatever its phase: the states of a period-m motion at its m strobe times are one motion.
pub fn all_motions(
    bot: &BotParams,
    drive: &Drive,
    known: Option<&PeriodicOrbit>,
    motion: Option<State>,
) -> Result<AllOrbits, ParamError> {
    let mut all = all_orbits(bot, drive, known)?;
    let eta = drive.eta(bot)?;
    let f_hz = drive.freq_hz;
    let g = Groups::new(bot, f_hz, eta);
    let scale = velocity_scale_mm_s(bot, f_hz);
    let mut found: Vec<HybridOrbit> = Vec::new();
    found.extend(hybrid_attractor_continued(&g, None).ok());
    if let Some(start) = motion {
        found.extend(hybrid_attractor(&g, Some(start)).ok());
    }
    let low = (f_hz / WINDOW_FACTOR).max(FREQUENCY.min);
    let high = (f_hz * WINDOW_FACTOR).min(FREQUENCY.max);
    for from in [low, high] {
        let mut state = None;
        let mut last = None;
        for i in 0..=MOTION_CONTINUATION_STEPS {
            let f = from + (f_hz - from) * i as f64 / MOTION_CONTINUATION_STEPS as f64;
            let at = Drive {
                freq_hz: f,
                ..*drive
            };
            let Ok(eta_f) = at.eta(bot) else {
                break;
            };
            last = hybrid_attractor(&Groups::new(bot, f, eta_f), state).ok();
            state = last.as_ref().map(|o| o.y0);
        }
        found.extend(last);
    }
    for orbit in found {
        if let Some(entry) = motion_entry(&orbit, scale) {
            all.add_motion(&orbit, entry);
        }
    }
    all.orbits.sort_by(|a, b| a.mean_w.total_cmp(&b.mean_w));
    Ok(all)
}

/// The entry of a stable periodic motion of the hybrid model with flight phases (None for
/// an irregular motion, or one that never flies: the orbits in contact are the contact
/// model's).
fn motion_entry(orbit: &HybridOrbit, scale: f64) -> Option<CoexistingOrbit> {
    let m = orbit.period_multiple?;
    (orbit.regime == Regime::Hopping).then_some(CoexistingOrbit {
        mean_w: orbit.mean_w,
        mean_velocity_mm_s: orbit.mean_w * scale,
        n_min: 0.0,
        regime: OrbitRegime::Hopping,
        period_multiple: m,
        flight_fraction: orbit.flight_fraction,
        stable: orbit.floquet_max.is_some_and(|r| r < 1.0),
        floquet_max: orbit.floquet_max.unwrap_or(f64::NAN),
        state: orbit.y0,
    })
}

/// Every periodic orbit in contact at `drive` (see the module's description), and the
/// point solver's own orbit `known` if the branches missed it. Errors: an invalid bot or
/// amplitude. A branch that cannot be started at its end of the window is left out.
pub fn all_orbits(
    bot: &BotParams,
    drive: &Drive,
    known: Option<&PeriodicOrbit>,
) -> Result<AllOrbits, ParamError> {
    bot.validate()?;
    let f_hz = drive.freq_hz;
    drive.eta(bot)?;
    let low = (f_hz / WINDOW_FACTOR).max(FREQUENCY.min);
    let high = (f_hz * WINDOW_FACTOR).min(FREQUENCY.max);
    let scale = velocity_scale_mm_s(bot, f_hz);
    let mut all = AllOrbits {
        orbits: Vec::new(),
        folds_hz: Vec::new(),
    };
    for (from, to) in [(low, high), (high, low)] {
        let Ok(branch) = continue_branch(bot, drive.amplitude, from, to, &[f_hz]) else {
            continue;
        };
        for fold in &branch.folds {
            let known_fold = all
                .folds_hz
                .iter()
                .any(|f| (f - fold.f_hz).abs() <= SAME_ORBIT * fold.f_hz);
            if !known_fold {
                all.folds_hz.push(fold.f_hz);
            }
        }
        for orbit in &branch.orbits {
            if let Some(o) = entry(&orbit.groups, orbit.state, orbit.mean_w, orbit.n_min, scale) {
                all.add(o);
            }
        }
    }
    if let Some(o) = known {
        let state = [o.theta[0], o.p[0], o.w[0]];
        if let Some(entry) = entry(&o.groups, state, o.mean_w, o.n_min, scale) {
            all.add(entry);
        }
    }
    all.orbits.sort_by(|a, b| a.mean_w.total_cmp(&b.mean_w));
    all.folds_hz.sort_by(f64::total_cmp);
    Ok(all)
}

/// The entry of the orbit through `state` at tau = 0 for the groups `g`, with its
/// stability; `None` when its Floquet multipliers cannot be computed or when its bristle
/// angle reaches 90 deg along one period (RK4 at [`FINE_STEPS`] from `state`).
fn entry(
    g: &Groups,
    state: [f64; 3],
    mean_w: f64,
    n_min: f64,
    scale: f64,
) -> Option<CoexistingOrbit> {
    if reaches_shaker(largest_bristle_angle_along(
        &Model::new(g),
        state,
        FINE_STEPS,
    )) {
        return None;
    }
    let f = floquet(g, state).ok()?;
    Some(CoexistingOrbit {
        mean_w,
        mean_velocity_mm_s: mean_w * scale,
        n_min,
        regime: OrbitRegime::Contact,
        period_multiple: 1,
        flight_fraction: 0.0,
        stable: f.stable,
        floquet_max: f.floquet_max,
        state,
    })
}
