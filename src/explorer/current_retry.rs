//! The current point solved again as the CLI's `point` solves it, off the main thread,
//! where the page's interactive effort leaves it not converged (docs/MODEL.md, "The page's
//! retry pass").
//!
//! The session solves the current point at the interactive effort (a few ms); where that
//! gives up, the read-outs say "solving again…" and a worker ([`current_retry_for`], the
//! page's `retriedPointFor`) solves it at the reference effort from no guess, with the
//! CLI's fallbacks (`evaluate_point`, `complete_contact_lost_n_min`, `complete_regime`:
//! 0.1 s to a few seconds, far over one frame). It sends back a [`CurrentRetry`]: the full
//! model's numbers as a sweep record, the CLI's messages and, where the orbit stays in
//! contact by collocation, its samples, from which the session rebuilds the orbit for the
//! bot and the time series ([`CurrentRetry::orbit`]).

use super::full_curve::FullPointRecord;
use super::settings::Settings;
use crate::error::ParamError;
use crate::model::groups::Groups;
use crate::model::params::Drive;
use crate::orbit::collocation::PeriodicOrbit;
use crate::report::hopping::complete_regime;
use crate::report::point::{complete_contact_lost_n_min, evaluate_point, FullStatus, PointReport};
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
    /// The collocation orbit's samples, where the point keeps contact (status `ok` by
    /// collocation; None where the orbit was found by shooting or there is none).
    pub orbit: Option<OrbitSamples>,
}

/// The fields of a [`PeriodicOrbit`] but its groups (rebuilt from the bot, f and eta).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OrbitSamples {
    /// Loaded equilibrium theta_e.
    pub theta_e: f64,
    /// Sample times tau over one period.
    pub tau: Vec<f64>,
    /// theta = phi / eps at the samples.
    pub theta: Vec<f64>,
    /// p = dtheta/dtau at the samples.
    pub p: Vec<f64>,
    /// Normalised horizontal velocity w at the samples.
    pub w: Vec<f64>,
    /// Normalised normal force n at the samples.
    pub n: Vec<f64>,
    /// Period mean `<w>`.
    pub mean_w: f64,
    /// Minimum of n over the period.
    pub n_min: f64,
    /// Where n is smallest.
    pub tau_n_min: f64,
    /// Collocation residual.
    pub residual: f64,
    /// Newton iterations spent.
    pub iterations: usize,
    /// Harmonics K.
    pub harmonics: usize,
    /// Relative amplitude of the spectrum's top third.
    pub spectral_tail: f64,
}

impl OrbitSamples {
    fn of(o: &PeriodicOrbit) -> Self {
        OrbitSamples {
            theta_e: o.theta_e,
            tau: o.tau.clone(),
            theta: o.theta.clone(),
            p: o.p.clone(),
            w: o.w.clone(),
            n: o.n.clone(),
            mean_w: o.mean_w,
            n_min: o.n_min,
            tau_n_min: o.tau_n_min,
            residual: o.residual,
            iterations: o.iterations,
            harmonics: o.harmonics,
            spectral_tail: o.spectral_tail,
        }
    }

    /// Whether the samples can be an orbit's (they cross from a worker): as many of each,
    /// an odd number of at least 3, all finite, n positive (in contact).
    fn plausible(&self) -> bool {
        let len = self.tau.len();
        let same = [&self.theta, &self.p, &self.w, &self.n]
            .iter()
            .all(|v| v.len() == len);
        let finite = [&self.tau, &self.theta, &self.p, &self.w, &self.n]
            .iter()
            .all(|v| v.iter().all(|x| x.is_finite()));
        same && finite && len >= 3 && len % 2 == 1 && self.mean_w.is_finite() && self.n_min > 0.0
    }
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

    /// The orbit these samples describe for `bot` at their f and eta; None without
    /// samples or when a number is impossible.
    pub fn orbit(&self, bot: &crate::model::params::BotParams) -> Option<PeriodicOrbit> {
        let s = self.orbit.as_ref().filter(|s| s.plausible())?;
        Some(PeriodicOrbit {
            groups: Groups::new(bot, self.f_hz, self.eta),
            theta_e: s.theta_e,
            tau: s.tau.clone(),
            theta: s.theta.clone(),
            p: s.p.clone(),
            w: s.w.clone(),
            n: s.n.clone(),
            mean_w: s.mean_w,
            n_min: s.n_min,
            tau_n_min: s.tau_n_min,
            residual: s.residual,
            iterations: s.iterations,
            harmonics: s.harmonics,
            spectral_tail: s.spectral_tail,
        })
    }
}

/// The current point of `settings` as the CLI's `point` reports it, with its orbit where
/// collocation found one in contact: `evaluate_point` at the reference effort from no
/// guess, `complete_contact_lost_n_min`, then `complete_regime` from no previous motion.
pub fn cli_point(
    settings: &Settings,
) -> Result<(PointReport, Option<PeriodicOrbit>), ParamError> {
    let bot = settings.validate()?;
    let drive = Drive {
        freq_hz: settings.freq_hz(),
        amplitude: settings.amplitude(),
    };
    let (mut report, solved) = evaluate_point(&bot, &drive, None)?;
    complete_contact_lost_n_min(&mut report, &bot);
    complete_regime(&mut report, &bot, None);
    let orbit = solved.filter(|_| report.full.status == FullStatus::Ok && report.full.harmonics > 0);
    Ok((report, orbit))
}

/// The current point of `settings` solved as the CLI's `point` solves it ([`cli_point`]),
/// as the [`CurrentRetry`] a worker sends back. Meant for a Web Worker
/// (www/hopping-worker.js): one call takes 0.1 s to a few seconds.
pub fn current_retry_for(settings: &Settings) -> Result<CurrentRetry, ParamError> {
    let (report, orbit) = cli_point(settings)?;
    Ok(CurrentRetry {
        f_hz: report.f_hz,
        eta: report.eta,
        record: (FullPointRecord::of(0.0, 0, &report).to_numbers().iter())
            .map(|v| (!v.is_nan()).then_some(*v))
            .collect(),
        message: report.full.message.clone(),
        regime_message: report.full.hybrid.regime_message.clone(),
        orbit: orbit.as_ref().map(OrbitSamples::of),
    })
}
