//! The current point solved again as the CLI's `point` solves it, off the main thread,
//! where the page's interactive effort leaves it not converged (docs/MODEL.md, "The page's
//! retry pass").
//!
//! The session solves the current point at the interactive effort (a few ms); where that
//! gives up, the read-outs say "solving again…" and a worker ([`current_retry_for`]) solves
//! it at the reference effort from no guess, with the
//! CLI's fallbacks (`evaluate_point`, `complete_contact_lost_n_min`, `complete_regime`:
//! 0.1 s to a few seconds, far over one frame). It sends back a [`CurrentRetry`]: the full
//! model's numbers as a sweep record, the CLI's messages and, where the orbit stays in
//! contact by collocation, the orbit as it serialises, from which the session rebuilds it
//! for the bot and the time series ([`CurrentRetry::orbit`]).

use super::current_hybrid::{CurrentHybrid, MotionNumbers};
use super::full_curve::FullPointRecord;
use super::hopping::current_hybrid_orbit;
use crate::error::ParamError;
use crate::jobs::settings::Settings;
use crate::model::groups::Groups;
use crate::model::params::{BotParams, Drive};
use crate::orbit::collocation::PeriodicOrbit;
use crate::orbit::hybrid::HybridOrbit;
use crate::report::hopping::cli_point_report;
use crate::report::point::{FullStatus, PointReport};
use serde::{Deserialize, Serialize};

/// What a worker found at one setting by the CLI's `point`: the frequency (Hz) and eta it
/// belongs to (the session takes it only for the same point), the full model's numbers and
/// messages, and the orbit's samples where it stays in contact.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CurrentRetry {
    /// Shaker frequency f (Hz) of the point.
    pub f_hz: f64,
    /// Dimensionless shaking amplitude eta of the point.
    pub eta: f64,
    /// The full model's numbers as [`FullPointRecord::to_numbers`] gives them, None for
    /// NaN (JSON has no NaN).
    pub record: Vec<Option<f64>>,
    /// The CLI's message on the full model (why it is not `ok`, or how it was found).
    pub message: Option<String>,
    /// The CLI's message on the hybrid model's regime (why there is no motion).
    pub regime_message: Option<String>,
    /// The collocation orbit as [`PeriodicOrbit`] serialises, where the point keeps
    /// contact (status `ok` by collocation; None where the orbit was found by shooting or
    /// there is none).
    pub orbit: Option<serde_json::Value>,
    /// Where the CLI's answer is that contact is lost and the hybrid model moves: that
    /// motion's numbers, found again by the page's hybrid search from the CLI's own state
    /// at tau = 0 (so the bot is animated hopping as at any contact-lost point).
    pub hybrid: Option<MotionNumbers>,
}

/// The samples (theta, p, w, n) of the orbit in `v` (a [`PeriodicOrbit`]'s JSON), when they
/// can be an orbit's (they cross from a worker): as many of each as of tau, an odd number
/// of at least 3, all finite.
fn samples(v: &serde_json::Value) -> Option<[Vec<f64>; 5]> {
    let series = |key: &str| -> Option<Vec<f64>> {
        let values = v.get(key)?.as_array()?;
        values
            .iter()
            .map(|x| x.as_f64().filter(|x| x.is_finite()))
            .collect()
    };
    let all = [
        series("tau")?,
        series("theta")?,
        series("p")?,
        series("w")?,
        series("n")?,
    ];
    let len = all[0].len();
    (len >= 3 && len % 2 == 1 && all.iter().all(|s| s.len() == len)).then_some(all)
}

impl CurrentRetry {
    /// The record of the full model's numbers, when it reads (untrusted: every field is
    /// checked by [`FullPointRecord::from_numbers`]).
    pub fn full_record(&self) -> Option<FullPointRecord> {
        let numbers: Vec<f64> = (self.record.iter())
            .map(|v| v.unwrap_or(f64::NAN))
            .collect();
        let numbers: [f64; FullPointRecord::LEN] = numbers.as_slice().try_into().ok()?;
        FullPointRecord::from_numbers(&numbers).ok()
    }

    /// The hybrid model's motion these numbers describe for `bot` at their f and eta;
    /// None without a motion or when a number is impossible ([`CurrentHybrid::orbit`]).
    pub fn hybrid_orbit(&self, bot: &BotParams) -> Option<HybridOrbit> {
        let motion = self.hybrid.clone()?;
        CurrentHybrid {
            f_hz: self.f_hz,
            eta: self.eta,
            motion: Some(motion),
            message: None,
        }
        .orbit(bot)
    }

    /// The orbit these samples describe for `bot` at their f and eta (its groups rebuilt
    /// from them); None without samples or when a number is impossible (n_min must be
    /// positive: in contact).
    pub fn orbit(&self, bot: &BotParams) -> Option<PeriodicOrbit> {
        let v = self.orbit.as_ref()?;
        let [tau, theta, p, w, n] = samples(v)?;
        let number = |key: &str| v.get(key)?.as_f64().filter(|x| x.is_finite());
        let count = |key: &str| usize::try_from(v.get(key)?.as_u64()?).ok();
        Some(PeriodicOrbit {
            groups: Groups::new(bot, self.f_hz, self.eta),
            theta_e: number("theta_e")?,
            tau,
            theta,
            p,
            w,
            n,
            mean_w: number("mean_w")?,
            n_min: number("n_min").filter(|n| *n > 0.0)?,
            tau_n_min: number("tau_n_min")?,
            residual: number("residual")?,
            iterations: count("iterations")?,
            harmonics: count("harmonics")?,
            spectral_tail: number("spectral_tail")?,
        })
    }
}

/// The current point of `settings` as the CLI's `point` reports it ([`cli_point_report`],
/// the CLI's own sequence), with its orbit where collocation found one in contact, and the
/// hybrid model's motion where contact is lost: the page's hybrid search
/// ([`current_hybrid_orbit`]) started from the CLI's motion's state at tau = 0, on a copy
/// of the report (the read-outs keep the CLI's numbers).
fn cli_point(
    settings: &Settings,
) -> Result<(PointReport, Option<PeriodicOrbit>, Option<HybridOrbit>), ParamError> {
    let bot = settings.validate()?;
    let drive = Drive {
        freq_hz: settings.freq_hz(),
        amplitude: settings.amplitude(),
    };
    let point = cli_point_report(&bot, &drive)?;
    let report = point.report;
    let orbit = (point.solved)
        .filter(|_| report.full.status == FullStatus::Ok && report.full.harmonics > 0);
    let hybrid = (point.hybrid_start)
        .and_then(|start| current_hybrid_orbit(&bot, &mut report.clone(), Some(start)));
    Ok((report, orbit, hybrid))
}

/// The current point of `settings` solved as the CLI's `point` solves it (`cli_point`),
/// as the [`CurrentRetry`] a worker sends back. Meant for a Web Worker:
/// one call takes 0.1 s to a few seconds.
pub fn current_retry_for(settings: &Settings) -> Result<CurrentRetry, ParamError> {
    let (report, orbit, hybrid) = cli_point(settings)?;
    Ok(CurrentRetry {
        f_hz: report.f_hz,
        eta: report.eta,
        record: (FullPointRecord::of(0.0, 0, &report).to_numbers().iter())
            .map(|v| (!v.is_nan()).then_some(*v))
            .collect(),
        message: report.full.message.clone(),
        regime_message: report.full.hybrid.regime_message.clone(),
        orbit: orbit.and_then(|o| serde_json::to_value(o).ok()),
        hybrid: hybrid.as_ref().map(MotionNumbers::of),
    })
}
