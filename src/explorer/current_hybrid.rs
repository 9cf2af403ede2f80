//! The current point's hybrid-model motion (the bot hops), found off the main thread and
//! rebuilt on it from a few numbers (docs/MODEL.md, "Hopping: the hybrid model").
//!
//! Finding the motion past contact loss costs tens to hundreds of ms (RK4 over more than
//! 100 periods, Newton on the stroboscopic map, and where that fails a continuation in
//! eta), far over one frame: solved with every input on the main thread it froze f drags
//! at contact-lost settings. So a worker finds it ([`current_hybrid_for`]) and sends back
//! a [`CurrentHybrid`]: the motion's numbers, its state y0 at tau = 0 and the flow's
//! resolution; the session rebuilds the orbit from them
//! ([`CurrentHybrid::orbit`]), whose one-period trajectory for the animation and the time
//! series then costs a few milliseconds.

use crate::error::ParamError;
use crate::jobs::settings::Settings;
use crate::model::groups::Groups;
use crate::model::params::{BotParams, Drive};
use crate::model::rhs::Model;
use crate::orbit::hybrid::flow::TOLERANCE_RANGE;
use crate::orbit::hybrid::{HybridFlow, HybridOrbit, Regime, MAX_PERIOD_MULTIPLE};
use crate::report::point::{BotSummary, FullStatus};
use serde::{Deserialize, Serialize};

/// What a worker found about the hybrid model's motion at one setting: the frequency
/// (Hz) and eta it belongs to (the session takes it only for the same point), and either
/// the motion's numbers or, when there is none, the hybrid model's reason. Both are None
/// where the point keeps contact (nothing to find).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CurrentHybrid {
    /// Shaker frequency f (Hz) of the point.
    pub f_hz: f64,
    /// Dimensionless shaking amplitude eta of the point.
    pub eta: f64,
    /// The motion, when the hybrid model has one.
    pub motion: Option<MotionNumbers>,
    /// Why there is no motion (the hybrid model's error), when there is none.
    pub message: Option<String>,
}

/// The fields of a [`HybridOrbit`] but its flow, with the flow's RK4 resolution.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MotionNumbers {
    /// `contact`, `hopping` or `irregular`.
    pub regime: String,
    /// The period in shaker periods (None when irregular).
    pub period_multiple: Option<usize>,
    /// Mean horizontal velocity `<w>` (normalised).
    pub mean_w: f64,
    /// Standard error of `<w>` of an irregular motion.
    pub mean_w_std_error: Option<f64>,
    /// Fraction of the time in flight.
    pub flight_fraction: f64,
    /// Lift-offs per shaker period.
    pub lift_offs_per_period: f64,
    /// The state (theta, p, w) at tau = 0.
    pub y0: [f64; 3],
    /// Largest Floquet multiplier modulus of a periodic motion.
    pub floquet_max: Option<f64>,
    /// Newton's final residual of a periodic motion.
    pub residual: Option<f64>,
    /// Newton iterations spent.
    pub newton_iterations: usize,
    /// Shaker periods integrated.
    pub periods_integrated: usize,
    /// The flow's error tolerance in contact.
    pub tolerance: f64,
}

impl MotionNumbers {
    /// The numbers of `orbit`.
    pub(crate) fn of(orbit: &HybridOrbit) -> Self {
        MotionNumbers {
            regime: orbit.regime.as_str().to_string(),
            period_multiple: orbit.period_multiple,
            mean_w: orbit.mean_w,
            mean_w_std_error: orbit.mean_w_std_error,
            flight_fraction: orbit.flight_fraction,
            lift_offs_per_period: orbit.lift_offs_per_period,
            y0: orbit.y0,
            floquet_max: orbit.floquet_max,
            residual: orbit.residual,
            newton_iterations: orbit.newton_iterations,
            periods_integrated: orbit.periods_integrated,
            tolerance: orbit.flow.tolerance,
        }
    }

    /// Whether every number is one a hybrid orbit can have (they cross from a worker).
    fn plausible(&self) -> bool {
        let finite = self.y0.iter().all(|v| v.is_finite()) && self.mean_w.is_finite();
        let fraction = (0.0..=1.0).contains(&self.flight_fraction);
        let (tightest, loosest) = TOLERANCE_RANGE;
        let tolerance = (tightest..=loosest).contains(&self.tolerance);
        let period = self
            .period_multiple
            .is_none_or(|m| (1..=MAX_PERIOD_MULTIPLE).contains(&m));
        finite && fraction && tolerance && period && self.lift_offs_per_period >= 0.0
    }
}

/// The regime of its serialised token.
fn regime_of(token: &str) -> Option<Regime> {
    [Regime::Contact, Regime::Hopping, Regime::Irregular]
        .into_iter()
        .find(|r| r.as_str() == token)
}

impl CurrentHybrid {
    /// The orbit these numbers describe, for `bot` at their f and eta: the flow rebuilt
    /// from the groups and the resolution. None when there is no motion or a number is
    /// impossible.
    pub fn orbit(&self, bot: &BotParams) -> Option<HybridOrbit> {
        let m = self.motion.as_ref().filter(|m| m.plausible())?;
        let g = Groups::new(bot, self.f_hz, self.eta);
        Some(HybridOrbit {
            regime: regime_of(&m.regime)?,
            period_multiple: m.period_multiple,
            mean_w: m.mean_w,
            mean_w_std_error: m.mean_w_std_error,
            flight_fraction: m.flight_fraction,
            lift_offs_per_period: m.lift_offs_per_period,
            y0: m.y0,
            floquet_max: m.floquet_max,
            residual: m.residual,
            newton_iterations: m.newton_iterations,
            periods_integrated: m.periods_integrated,
            flow: HybridFlow::new(Model::new(&g), m.tolerance),
        })
    }
}

/// The hybrid model's motion at the current point of `settings`, as the page showed it
/// when the main thread solved it: the point solved as the session solves it (without a
/// previous orbit), and where it loses contact the hybrid model started from the orbit
/// allowing contact loss ([`super::hopping::current_hybrid_orbit`]).
pub fn current_hybrid_for(settings: &Settings) -> Result<CurrentHybrid, ParamError> {
    let bot = settings.validate()?;
    let summary = BotSummary::new(&bot)?;
    let drive = Drive {
        freq_hz: settings.freq_hz(),
        amplitude: settings.amplitude(),
    };
    let (mut point, orbit, _) = crate::jobs::branches::point_from(&bot, &summary, &drive, None)?;
    let mut out = CurrentHybrid {
        f_hz: point.f_hz,
        eta: point.eta,
        motion: None,
        message: None,
    };
    if orbit.is_some() || point.full.status != FullStatus::ContactLost {
        return Ok(out);
    }
    let lost = super::hopping::lost_contact_orbit(&bot, &mut point);
    let start = lost.as_ref().map(|o| [o.theta[0], o.p[0], o.w[0]]);
    match super::hopping::current_hybrid_orbit(&bot, &mut point, start) {
        Some(h) => out.motion = Some(MotionNumbers::of(&h)),
        None => out.message = point.full.hybrid.regime_message.clone(),
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::orbit::hybrid::hybrid_attractor_continued;

    /// Periodicity defect allowed after one period of the rebuilt flow: ten times the
    /// hybrid Newton's convergence test (1e-10 of the state's size), for the rounding of a
    /// fresh run of hundreds of integrator steps.
    const PERIODICITY: f64 = 1e-9;

    /// The hopping bot of tests/e2e/hopping.test.mjs (mu 1 s/m, eta 1) at 20 Hz.
    fn hopping_settings() -> Settings {
        let (settings, warnings) = crate::explorer::query::parse_query("?mu=1&eta=1&f=20");
        assert!(warnings.is_empty(), "{warnings:?}");
        settings
    }

    /// Through JSON (as it crosses from the worker) the rebuilt orbit is the one the search
    /// found, bit for bit, and so is its trajectory: the same flow from the same state.
    #[test]
    fn the_rebuilt_orbit_is_the_found_one() {
        let settings = hopping_settings();
        let found = current_hybrid_for(&settings).expect("valid settings");
        let json = serde_json::to_string(&found).expect("serialisable");
        let back: CurrentHybrid = serde_json::from_str(&json).expect("readable");
        assert_eq!(back, found);
        let bot = settings.validate().expect("valid");
        let rebuilt = back.orbit(&bot).expect("a hopping motion");
        assert_eq!(rebuilt.regime, Regime::Hopping);
        // The independent path: the hybrid model's search called directly from rest.
        let g = Groups::new(&bot, found.f_hz, found.eta);
        let direct = hybrid_attractor_continued(&g, None).expect("a motion");
        // Different starts settle on the same stable orbit: <w> to Newton's tolerance.
        assert!((rebuilt.mean_w - direct.mean_w).abs() <= 1e-8 * direct.mean_w.abs());
        // The rebuilt flow carries y0 around its period back to y0 (Newton's tolerance,
        // 1e-10 of the state's size, with room for the rebuilt flow's rounding) with the
        // mean velocity the search reported.
        let m = rebuilt.period_multiple.expect("periodic");
        let run = rebuilt
            .flow
            .run(0.0, rebuilt.y0, m, false, None)
            .expect("a run");
        let size = 1.0 + rebuilt.y0.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        let defect = (0..3).fold(0.0_f64, |a, i| a.max((run.end[i] - rebuilt.y0[i]).abs()));
        assert!(defect <= PERIODICITY * size, "defect {defect}");
        let mean_w = run.drift / (std::f64::consts::TAU * m as f64);
        assert!((mean_w - rebuilt.mean_w).abs() <= 1e-12 * rebuilt.mean_w.abs());
    }

    /// A point in contact has nothing to find; impossible numbers give no orbit.
    #[test]
    fn contact_points_and_impossible_numbers() {
        let (settings, _) = crate::explorer::query::parse_query("?f=21&eta=0.1");
        let found = current_hybrid_for(&settings).expect("valid");
        assert_eq!(
            (found.motion.is_none(), found.message.is_none()),
            (true, true)
        );
        let mut hop = current_hybrid_for(&hopping_settings()).expect("valid");
        let bot = hopping_settings().validate().expect("valid");
        if let Some(m) = hop.motion.as_mut() {
            m.tolerance = 3.0;
        }
        assert!(hop.orbit(&bot).is_none());
    }
}
