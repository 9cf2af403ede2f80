//! Frequency sweep of all three models, each full-model orbit seeding the next.

use crate::collocation::PeriodicOrbit;
use crate::error::ParamError;
use crate::params::{Amplitude, BotParams, Drive, FREQUENCY};
use crate::point::{evaluate_point_with, BotSummary, PointReport};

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

/// Largest number of frequencies in one sweep.
pub const MAX_SWEEP_POINTS: usize = 100_000;

/// Evaluate every model at each frequency, holding `amplitude` (eta or A) fixed. The full
/// model's orbit at each frequency is the starting guess at the next (continuation in
/// frequency); after a point without an orbit in contact, the next starts afresh.
pub fn frequency_sweep(
    bot: &BotParams,
    amplitude: Amplitude,
    frequencies: &[f64],
) -> Result<Vec<PointReport>, ParamError> {
    let summary = BotSummary::new(bot)?;
    amplitude.validate()?;
    let mut previous: Option<PeriodicOrbit> = None;
    let mut reports = Vec::with_capacity(frequencies.len());
    for &freq_hz in frequencies {
        let drive = Drive { freq_hz, amplitude };
        let (report, orbit) = evaluate_point_with(bot, &summary, &drive, previous.as_ref())?;
        previous = orbit;
        reports.push(report);
    }
    Ok(reports)
}
