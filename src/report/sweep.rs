//! Frequency sweep of all three models, each full-model orbit seeding the next.

use crate::error::ParamError;
use crate::model::params::{Amplitude, BotParams, Drive, FREQUENCY};
use crate::orbit::collocation::{
    periodic_orbit_predicted_with, Effort, PeriodicOrbit, SweepPredictor, Workspaces,
};
use crate::report::point::{evaluate_point_with_solver, BotSummary, PointReport};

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
/// orbits at the last two frequencies predict the next one (continuation in frequency
/// with a secant predictor, [`periodic_orbit_predicted_with`]); after a point without an
/// orbit in contact, the next starts afresh. The job owns the solver's [`Workspaces`]
/// (with chord Newton steps) and reuses them, and their LU factorisations, at every
/// frequency.
#[derive(Debug, Clone)]
pub struct SweepJob {
    bot: BotParams,
    summary: BotSummary,
    amplitude: Amplitude,
    frequencies: Vec<f64>,
    /// The orbit at the last frequency solved, if it has one in contact.
    previous: Option<PeriodicOrbit>,
    /// The orbit at the frequency before that (Hz), if both have one in contact.
    before_previous: Option<(PeriodicOrbit, f64)>,
    reports: Vec<PointReport>,
    effort: Effort,
    workspaces: Workspaces,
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
            before_previous: None,
            effort: Effort::REFERENCE,
            workspaces: Workspaces::with_chord_steps(),
        })
    }

    /// The same sweep at interactive accuracy and bounded effort ([`Effort::INTERACTIVE`]:
    /// `<w>` to about 1e-6 relative), for live charts.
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
        let last_hz = self.reports.last().map(|r| r.f_hz);
        let predictor = predictor(
            self.previous.as_ref(),
            self.before_previous.as_ref(),
            last_hz,
            freq_hz,
        );
        let (workspaces, effort) = (&mut self.workspaces, self.effort);
        match evaluate_point_with_solver(&self.bot, &self.summary, &drive, |g| {
            periodic_orbit_predicted_with(workspaces, g, predictor, effort)
        }) {
            Ok((report, orbit)) => {
                self.before_previous = match (self.previous.take(), last_hz, &orbit) {
                    (Some(previous), Some(f), Some(_)) => Some((previous, f)),
                    _ => None,
                };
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

    /// LU factorisations of the Newton matrix spent so far (with the reports' Newton
    /// iterations, the solver's work: see `examples/sweep_timing.rs`).
    pub fn factorisations(&self) -> usize {
        self.workspaces.factorisations()
    }

    /// Whether every frequency has been solved.
    pub fn is_done(&self) -> bool {
        self.reports.len() >= self.frequencies.len()
    }

    /// Reports computed so far, in frequency order.
    pub fn reports(&self) -> &[PointReport] {
        &self.reports
    }

    /// The sweep's frequencies (Hz), in order.
    pub fn frequencies(&self) -> &[f64] {
        &self.frequencies
    }

    /// The reports computed so far, giving up the job.
    pub fn into_reports(self) -> Vec<PointReport> {
        self.reports
    }
}

/// The orbits that predict the one at `freq_hz`: the last one found (at `last_hz`) and the
/// one before it; none after a point without an orbit in contact.
fn predictor<'a>(
    previous: Option<&'a PeriodicOrbit>,
    before_previous: Option<&'a (PeriodicOrbit, f64)>,
    last_hz: Option<f64>,
    freq_hz: f64,
) -> Option<SweepPredictor<'a>> {
    let last = previous?;
    let last_hz = last_hz?;
    let before = before_previous
        .map(|(orbit, before_hz)| (orbit, (freq_hz - last_hz) / (last_hz - before_hz)));
    Some(SweepPredictor { last, before })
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::point::evaluate_point_with_effort;

    /// Agreement in `<w>` between the sweep (chord Newton, secant predictor) and a pointwise
    /// solve from the previous orbit (exact Newton): both converge to rounding with the
    /// same tail test, but may stop on neighbouring rungs of the harmonic ladder, so they
    /// differ by the tail's truncation error, measured below 2e-10 relative; 1e-8 is the
    /// interactive sweep's accuracy target (tests/full_model.rs).
    const SAME_ORBIT: f64 = 1e-8;

    /// The sweep's report at each frequency is, field for field, what
    /// `evaluate_point_with_solver` reports for the same solve (the job's solver state
    /// cloned before the step: its workspaces with their LU factors and the orbits that
    /// predict the point), so the sweep keeps no copy of the report's assembly; and it
    /// agrees with `evaluate_point_with_effort` from the previous orbit alone (fresh
    /// workspaces, exact Newton): the same verdict and closed forms, `<w>` and n_min to
    /// [`SAME_ORBIT`], at both efforts and in both amplitude modes, across in-contact,
    /// contact-lost and resonant points.
    #[test]
    fn sweep_reports_equal_pointwise_reports_from_the_same_guess() {
        let bot = BotParams::default();
        let freqs = linear_frequencies(2.0, 40.0, 20).unwrap();
        for amplitude in [Amplitude::Eta(0.1), Amplitude::ShakerMm(0.6)] {
            for interactive in [false, true] {
                let job = SweepJob::new(&bot, amplitude, freqs.clone()).unwrap();
                let mut job = if interactive { job.interactive() } else { job };
                let effort = job.effort;
                let summary = BotSummary::new(&bot).unwrap();
                let mut previous: Option<PeriodicOrbit> = None;
                loop {
                    let mut workspaces = job.workspaces.clone();
                    let (last, before) = (job.previous.clone(), job.before_previous.clone());
                    let last_hz = job.reports().last().map(|r| r.f_hz);
                    if !job.step() {
                        break;
                    }
                    let report = job.reports().last().unwrap();
                    let drive = Drive {
                        freq_hz: report.f_hz,
                        amplitude,
                    };
                    let predictor = predictor(last.as_ref(), before.as_ref(), last_hz, report.f_hz);
                    let (same_solve, _) = evaluate_point_with_solver(&bot, &summary, &drive, |g| {
                        periodic_orbit_predicted_with(&mut workspaces, g, predictor, effort)
                    })
                    .unwrap();
                    assert_eq!(report, &same_solve, "{} Hz", report.f_hz);
                    let (pointwise, orbit) = evaluate_point_with_effort(
                        &bot,
                        &summary,
                        &drive,
                        previous.as_ref(),
                        effort,
                    )
                    .unwrap();
                    let (full, point_full) = (&report.full, &pointwise.full);
                    let closed_forms = PointReport {
                        full: point_full.clone(),
                        ..report.clone()
                    };
                    assert_eq!(closed_forms, pointwise, "{} Hz", report.f_hz);
                    assert_eq!(full.status, point_full.status, "{} Hz", report.f_hz);
                    assert_eq!(full.contact, point_full.contact, "{} Hz", report.f_hz);
                    let close = |a: Option<f64>, b: Option<f64>| match (a, b) {
                        (Some(a), Some(b)) => (a - b).abs() <= SAME_ORBIT * b.abs(),
                        (a, b) => a.is_none() && b.is_none(),
                    };
                    assert!(close(full.mean_w, point_full.mean_w), "{} Hz", report.f_hz);
                    assert!(close(full.n_min, point_full.n_min), "{} Hz", report.f_hz);
                    previous = orbit;
                }
                assert!(job.is_done());
            }
        }
    }
}
