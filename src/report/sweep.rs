//! Frequency sweep of all three models, each full-model orbit seeding the next.

use crate::error::ParamError;
use crate::model::params::{Amplitude, BotParams, Drive, FREQUENCY};
use crate::orbit::collocation::{Effort, PeriodicOrbit};
use crate::report::point::{evaluate_point_with_effort, BotSummary, PointReport};

/// Largest number of frequencies in one sweep.
pub const MAX_SWEEP_POINTS: usize = 100_000;

/// `points` frequencies evenly spaced from `f_min_hz` to `f_max_hz` inclusive.
pub fn linear_frequencies(
    f_min_hz: f64,
    f_max_hz: f64,
    points: usize,
) -> Result<Vec<f64>, ParamError> {
    FREQUENCY.check(f_min_hz)?;
    FREQUENCY.check(f_max_hz)?;
    if !(f_max_hz > f_min_hz) {
        return Err(ParamError::OutOfRange {
            name: "f-max",
            value: f_max_hz,
            min: f_min_hz,
            max: FREQUENCY.max,
            unit: "Hz",
        });
    }
    if !(2..=MAX_SWEEP_POINTS).contains(&points) {
        return Err(ParamError::OutOfRange {
            name: "points",
            value: points as f64,
            min: 2.0,
            max: MAX_SWEEP_POINTS as f64,
            unit: "",
        });
    }
    let step = (f_max_hz - f_min_hz) / (points - 1) as f64;
    Ok((0..points)
        .map(|i| {
            if i + 1 == points {
                f_max_hz
            } else {
                f_min_hz + step * i as f64
            }
        })
        .collect())
}

/// A sweep that can be advanced one frequency at a time, so an interactive caller can
/// spread it over several frames. Holds the amplitude (eta or A) fixed; the full model's
/// orbit at each frequency is the starting guess at the next (continuation in frequency);
/// after a point without an orbit in contact, the next starts afresh.
#[derive(Debug, Clone)]
pub struct SweepJob {
    bot: BotParams,
    summary: BotSummary,
    amplitude: Amplitude,
    frequencies: Vec<f64>,
    previous: Option<PeriodicOrbit>,
    reports: Vec<PointReport>,
    effort: Effort,
}

impl SweepJob {
    /// Validate the bot, the amplitude and every frequency's eta up front, so that each
    /// step can only fail in the solver (which is reported per point, not as an error).
    pub fn new(
        bot: &BotParams,
        amplitude: Amplitude,
        frequencies: Vec<f64>,
    ) -> Result<Self, ParamError> {
        let summary = BotSummary::new(bot)?;
        amplitude.validate()?;
        for &freq_hz in &frequencies {
            Drive { freq_hz, amplitude }.eta(bot)?;
        }
        Ok(SweepJob {
            bot: *bot,
            summary,
            amplitude,
            reports: Vec::with_capacity(frequencies.len()),
            frequencies,
            previous: None,
            effort: Effort::REFERENCE,
        })
    }

    /// The same sweep at interactive accuracy and bounded effort ([`Effort::INTERACTIVE`]:
    /// <w> to about 1e-6 relative), for live charts.
    pub fn interactive(mut self) -> Self {
        self.effort = Effort::INTERACTIVE;
        self
    }

    /// Solve the next frequency; `false` once every frequency is done.
    pub fn step(&mut self) -> bool {
        let Some(&freq_hz) = self.frequencies.get(self.reports.len()) else {
            return false;
        };
        let drive = Drive {
            freq_hz,
            amplitude: self.amplitude,
        };
        match evaluate_point_with_effort(
            &self.bot,
            &self.summary,
            &drive,
            self.previous.as_ref(),
            self.effort,
        ) {
            Ok((report, orbit)) => {
                self.previous = orbit;
                self.reports.push(report);
                true
            }
            // Unreachable after the validation in `new`; stop rather than loop.
            Err(_) => {
                self.frequencies.truncate(self.reports.len());
                false
            }
        }
    }

    pub fn is_done(&self) -> bool {
        self.reports.len() >= self.frequencies.len()
    }

    /// Reports computed so far, in frequency order.
    pub fn reports(&self) -> &[PointReport] {
        &self.reports
    }

    pub fn frequencies(&self) -> &[f64] {
        &self.frequencies
    }

    pub fn into_reports(self) -> Vec<PointReport> {
        self.reports
    }
}

/// Evaluate every model at each frequency, holding `amplitude` (eta or A) fixed.
pub fn frequency_sweep(
    bot: &BotParams,
    amplitude: Amplitude,
    frequencies: &[f64],
) -> Result<Vec<PointReport>, ParamError> {
    let mut job = SweepJob::new(bot, amplitude, frequencies.to_vec())?;
    while job.step() {}
    Ok(job.into_reports())
}
