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

use crate::error::ParamError;
use crate::model::groups::{velocity_scale_mm_s, Groups};
use crate::model::params::{BotParams, Drive, FREQUENCY};
use crate::model::rhs::Model;
use crate::orbit::arclength::continue_branch;
use crate::orbit::collocation::PeriodicOrbit;
use crate::orbit::floquet::floquet;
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

/// Which regime an orbit is in. Serialised as `contact`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum OrbitRegime {
    /// The bristles stay on the shaker over the whole period (n > 0).
    Contact,
}

/// One periodic orbit in contact at the point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CoexistingOrbit {
    /// Mean velocity `<w>` (normalised).
    pub mean_w: f64,
    /// Mean velocity (mm/s).
    pub mean_velocity_mm_s: f64,
    /// Smallest normal force n = N / (M g) over the period.
    pub n_min: f64,
    /// Its regime (always contact here).
    pub regime: OrbitRegime,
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
    /// How many of the orbits are stable.
    pub fn stable_count(&self) -> usize {
        self.orbits.iter().filter(|o| o.stable).count()
    }

    /// Add `orbit` unless an orbit with the same state is already listed.
    fn add(&mut self, orbit: CoexistingOrbit) {
        let same = |o: &CoexistingOrbit| {
            (0..3).all(|i| {
                (o.state[i] - orbit.state[i]).abs() <= SAME_ORBIT * (1.0 + orbit.state[i].abs())
            })
        };
        if orbit.n_min > 0.0 && !self.orbits.iter().any(same) {
            self.orbits.push(orbit);
        }
    }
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
        stable: f.stable,
        floquet_max: f.floquet_max,
        state,
    })
}
