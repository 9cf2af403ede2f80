//! Sweeps of all three models in frequency or along any parameter, each full-model orbit
//! seeding the next.

use crate::error::ParamError;
use crate::model::params::{Amplitude, BotParams, Drive, FREQUENCY};
use crate::orbit::collocation::{
    periodic_orbit_predicted_with, Effort, PeriodicOrbit, SweepPredictor, Workspaces,
};
use crate::report::point::{evaluate_point_with_solver, BotSummary, FullStatus, PointReport};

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
            unit: FREQUENCY.unit,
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
/// orbit in contact, the next starts afresh, and after one that collocation left not
/// converged its LU work is bounded further ([`Effort::after_not_converged`]). The job owns the solver's [`Workspaces`]
/// (with chord Newton steps) and reuses them, and their LU factorisations, at every
/// frequency.
#[derive(Debug, Clone)]
pub struct SweepJob {
    /// Each point's bot and its closed-form summary (one bot for a frequency sweep).
    bots: Vec<(BotParams, BotSummary)>,
    /// Each point's drive.
    drives: Vec<Drive>,
    /// The varied parameter's value at each point, in its own unit (f in Hz for a
    /// frequency sweep): the secant predictor's step ratio is taken in it.
    values: Vec<f64>,
    /// Each point's frequency (Hz).
    frequencies: Vec<f64>,
    /// The orbit at the last point solved, if it has one in contact.
    previous: Option<PeriodicOrbit>,
    /// The orbit at the point before that and its value, if both have one in contact.
    before_previous: Option<(PeriodicOrbit, f64)>,
    /// The orbit at the point before that and its value, if all three have one in contact.
    earlier: Option<(PeriodicOrbit, f64)>,
    reports: Vec<PointReport>,
    effort: Effort,
    workspaces: Workspaces,
}

/// One point of a sweep along any parameter: the bot and the drive there, and the varied
/// parameter's value (in its own unit).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepPoint {
    /// The bot at this point.
    pub bot: BotParams,
    /// The shaker's frequency and amplitude at this point.
    pub drive: Drive,
    /// The varied parameter's value here.
    pub value: f64,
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
        let drives = frequencies
            .iter()
            .map(|&freq_hz| {
                let drive = Drive { freq_hz, amplitude };
                drive.eta(bot).map(|_| drive)
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self::unchecked(
            vec![(*bot, summary); frequencies.len()],
            drives,
            frequencies,
        ))
    }

    /// A sweep along any parameter: `points` in order, each orbit continued from the
    /// previous points' as in a frequency sweep. Every point is validated up front (its
    /// bot, amplitude and eta), naming the first invalid one's parameter.
    pub fn along(points: &[SweepPoint]) -> Result<Self, ParamError> {
        let mut bots = Vec::with_capacity(points.len());
        for p in points {
            p.drive.amplitude.validate()?;
            p.drive.eta(&p.bot)?;
            bots.push((p.bot, BotSummary::new(&p.bot)?));
        }
        let drives = points.iter().map(|p| p.drive).collect();
        Ok(Self::unchecked(
            bots,
            drives,
            points.iter().map(|p| p.value).collect(),
        ))
    }

    fn unchecked(bots: Vec<(BotParams, BotSummary)>, drives: Vec<Drive>, values: Vec<f64>) -> Self {
        SweepJob {
            frequencies: drives.iter().map(|d: &Drive| d.freq_hz).collect(),
            reports: Vec::with_capacity(drives.len()),
            bots,
            drives,
            values,
            previous: None,
            before_previous: None,
            earlier: None,
            effort: Effort::REFERENCE,
            workspaces: Workspaces::with_chord_steps(),
        }
    }

    /// The same sweep at interactive accuracy and bounded effort ([`Effort::INTERACTIVE`]:
    /// `<w>` to about 1e-6 relative), for live charts.
    pub fn interactive(mut self) -> Self {
        self.effort = Effort::INTERACTIVE;
        self
    }

    /// Solve the next point; `false` once every point is done.
    pub fn step(&mut self) -> bool {
        let i = self.reports.len();
        let (Some((bot, summary)), Some(drive), Some(&value)) =
            (self.bots.get(i), self.drives.get(i), self.values.get(i))
        else {
            return false;
        };
        let last_value = i.checked_sub(1).map(|j| self.values[j]);
        let predictor = predictor(
            self.previous.as_ref(),
            self.before_previous.as_ref(),
            self.earlier.as_ref(),
            last_value,
            value,
        );
        let after_not_converged = self
            .reports
            .last()
            .is_some_and(|r| r.full.status == FullStatus::NotConverged);
        let effort = if after_not_converged {
            self.effort.after_not_converged()
        } else {
            self.effort
        };
        let workspaces = &mut self.workspaces;
        match evaluate_point_with_solver(bot, summary, drive, |g| {
            periodic_orbit_predicted_with(workspaces, g, predictor, effort)
        }) {
            Ok((report, orbit)) => {
                let before_previous = self.before_previous.take();
                self.before_previous = match (self.previous.take(), last_value, &orbit) {
                    (Some(previous), Some(v), Some(_)) => Some((previous, v)),
                    _ => None,
                };
                self.earlier = before_previous.filter(|_| self.before_previous.is_some());
                self.previous = orbit;
                self.reports.push(report);
                true
            }
            // Unreachable after the validation in `new` and `along`; end rather than loop.
            Err(_) => {
                let done = self.reports.len();
                self.bots.truncate(done);
                self.drives.truncate(done);
                self.values.truncate(done);
                self.frequencies.truncate(done);
                false
            }
        }
    }

    /// LU factorisations of the Newton matrix spent so far (with the reports' Newton
    /// iterations, the solver's work: see `examples/sweep_timing.rs`).
    pub fn factorisations(&self) -> usize {
        self.workspaces.factorisations()
    }

    /// Whether every point has been solved.
    pub fn is_done(&self) -> bool {
        self.reports.len() >= self.values.len()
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

/// The orbits that predict the one at `value` of the varied parameter: the last one found
/// (at `last_value`) and the one before it; none after a point without an orbit in contact.
fn predictor<'a>(
    previous: Option<&'a PeriodicOrbit>,
    before_previous: Option<&'a (PeriodicOrbit, f64)>,
    earlier: Option<&'a (PeriodicOrbit, f64)>,
    last_value: Option<f64>,
    value: f64,
) -> Option<SweepPredictor<'a>> {
    let last = previous?;
    let last_value = last_value?;
    let before = before_previous
        .map(|(orbit, before)| (orbit, (value - last_value) / (last_value - before)));
    let earlier = before_previous.zip(earlier).map(|((_, v1), (orbit, v2))| {
        let (v0, v1, v2) = (last_value, *v1, *v2);
        (
            orbit,
            [
                (value - v1) * (value - v2) / ((v0 - v1) * (v0 - v2)),
                (value - v0) * (value - v2) / ((v1 - v0) * (v1 - v2)),
                (value - v0) * (value - v1) / ((v2 - v0) * (v2 - v1)),
            ],
        )
    });
    Some(SweepPredictor {
        last,
        before,
        earlier,
    })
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

/// As [`frequency_sweep`], with the hybrid model's regime filled in at every point that
/// loses contact (the CLI's `curve`), its search continued along the sweep
/// ([`crate::report::hopping::complete_sweep_regimes`]), and the orbit by integration at
/// every point that collocation leaves not converged
/// ([`crate::report::hopping::complete_not_converged`]).
pub fn frequency_sweep_with_hopping(
    bot: &BotParams,
    amplitude: Amplitude,
    frequencies: &[f64],
) -> Result<Vec<PointReport>, ParamError> {
    let mut rows = frequency_sweep(bot, amplitude, frequencies)?;
    crate::report::hopping::complete_sweep_regimes(&mut rows, bot);
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::point::{evaluate_point, evaluate_point_with_effort};

    /// Agreement in `<w>` between the sweep (chord Newton, secant predictor) and a pointwise
    /// solve from the previous orbit (exact Newton): both converge to rounding with the
    /// same tail test, but may end on neighbouring rungs of the harmonic ladder, so they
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
                    let (last, before, earlier) = (
                        job.previous.clone(),
                        job.before_previous.clone(),
                        job.earlier.clone(),
                    );
                    let last_hz = job.reports().last().map(|r| r.f_hz);
                    if !job.step() {
                        break;
                    }
                    let report = job.reports().last().unwrap();
                    let drive = Drive {
                        freq_hz: report.f_hz,
                        amplitude,
                    };
                    let predictor = predictor(
                        last.as_ref(),
                        before.as_ref(),
                        earlier.as_ref(),
                        last_hz,
                        report.f_hz,
                    );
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

    /// `along` with the frequency sweep's own points is the frequency sweep, bit for bit;
    /// along the stiffness (the bot changing from point to point) each report agrees with
    /// a fresh reference solve of that bot alone (no guess) to [`SAME_ORBIT`]: the
    /// continuation changes the starting guess, never the orbit found.
    #[test]
    fn sweeps_along_any_parameter_continue_to_the_pointwise_orbits() {
        let bot = BotParams::default();
        let amplitude = Amplitude::Eta(0.1);
        let freqs = linear_frequencies(2.0, 40.0, 12).unwrap();
        let points: Vec<SweepPoint> = freqs
            .iter()
            .map(|&freq_hz| SweepPoint {
                bot,
                drive: Drive { freq_hz, amplitude },
                value: freq_hz,
            })
            .collect();
        let by_frequency = frequency_sweep(&bot, amplitude, &freqs).unwrap();
        let mut along = SweepJob::along(&points).unwrap();
        while along.step() {}
        assert_eq!(along.reports(), &by_frequency[..]);

        let drive = Drive {
            freq_hz: 12.0,
            amplitude,
        };
        let stiffness: Vec<SweepPoint> = (0..10)
            .map(|i| {
                let k_nm = bot.stiffness_nm * (0.6 + 0.1 * i as f64);
                SweepPoint {
                    bot: BotParams {
                        stiffness_nm: k_nm,
                        ..bot
                    },
                    drive,
                    value: k_nm,
                }
            })
            .collect();
        let mut job = SweepJob::along(&stiffness).unwrap();
        while job.step() {}
        assert_eq!(job.reports().len(), stiffness.len());
        for (p, report) in stiffness.iter().zip(job.reports()) {
            let (fresh, _) = evaluate_point(&p.bot, &p.drive, None).unwrap();
            assert_eq!(
                report.full.status, fresh.full.status,
                "k = {}",
                p.bot.stiffness_nm
            );
            match (report.full.mean_w, fresh.full.mean_w) {
                (Some(a), Some(b)) => {
                    assert!(
                        (a - b).abs() <= SAME_ORBIT * b.abs(),
                        "k = {}",
                        p.bot.stiffness_nm
                    )
                }
                (a, b) => assert_eq!(a, b, "k = {}", p.bot.stiffness_nm),
            }
        }
    }
}
