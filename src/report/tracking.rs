//! The tracking plot's data, as in the paper's Figs. 4-5: the horizontal positions of the
//! body's marker and of the shaker's marker against real time over some tens of periods,
//! and the mean drift line through the body's positions (docs/MODEL.md, "Tracking plot").
//!
//! The shaker moves only up and down, so its marker's horizontal position stays at 0: it
//! is the reference the body drifts away from. The body's position is
//! X(t) = eps L cos(alpha) x(tau), x = integral of w dtau (paper, definition of w above
//! eq. "norm"), from X(0) = 0. On the periodic orbit x = `<w>` tau + W(tau) - W(0) with W
//! the periodic antiderivative of w - `<w>`; from rest, x comes from the RK4 run of
//! [`crate::orbit::transient`].

use crate::model::params::BotParams;
use crate::numerics::fourier::Series;
use crate::orbit::collocation::PeriodicOrbit;
use crate::orbit::transient::{self, Transient, TransientError, SAMPLES_PER_PERIOD};
use crate::report::point::FullStatus;
use std::f64::consts::TAU;
use std::fmt;

/// Periods of the lowest frequency shown: the plot spans this many of them.
pub const TRACKING_PERIODS: usize = 40;

/// How a lane starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TrackingStart {
    /// Already on the periodic orbit (the steady state).
    OnOrbit,
    /// From rest on the loaded equilibrium, the shaker switched on at t = 0.
    FromRest,
}

impl TrackingStart {
    /// The token the page uses (`data-start` on `#tracking`): `orbit` or `from-rest`.
    pub fn token(self) -> &'static str {
        match self {
            TrackingStart::OnOrbit => "orbit",
            TrackingStart::FromRest => "from-rest",
        }
    }
}

/// One frequency's tracked positions.
#[derive(Debug, Clone)]
pub struct TrackingLane {
    /// Shaker frequency (Hz).
    pub f_hz: f64,
    /// On the orbit or from rest.
    pub start: TrackingStart,
    /// Sample times (s), [`SAMPLES_PER_PERIOD`] per period from 0.
    pub t_s: Vec<f64>,
    /// The body marker's horizontal position (mm) from where it started.
    pub body_mm: Vec<f64>,
    /// The shaker marker's horizontal position (mm): 0, it moves only vertically.
    pub shaker_mm: f64,
    /// The full model's mean speed `<v>` on the periodic orbit (mm/s), the read-out's.
    pub mean_velocity_mm_s: f64,
    /// Slope of the mean drift line (mm/s): on the orbit measured on `body_mm` over whole
    /// periods; from rest `<v>`, the slope the run settles onto.
    pub drift_slope_mm_s: f64,
    /// The drift line's position at t = 0 (mm): the line is offset + slope t, through the
    /// mean position over the last whole period shown.
    pub drift_offset_mm: f64,
    /// From rest: the settling time (s, see [`crate::orbit::transient`]), None if it did
    /// not settle within the longest run; on the orbit: None.
    pub settle_time_s: Option<f64>,
    /// mm of body travel per unit of the drift x = integral of w dtau (eps L cos alpha).
    pub position_scale_mm: f64,
    /// From rest: the run itself.
    pub transient: Option<Transient>,
}

/// Why a lane has no positions to show.
#[derive(Debug, Clone, PartialEq)]
pub enum TrackingError {
    /// The periodic orbit loses contact: the permanent-contact model does not apply.
    ContactLost {
        /// Shaker frequency (Hz).
        f_hz: f64,
    },
    /// The force balance at the bristle tip becomes singular at these settings (the
    /// normal force grows without bound): beyond the model's reach.
    ForceBalanceSingular {
        /// Shaker frequency (Hz).
        f_hz: f64,
    },
    /// With the friction limit, the bristles jam (the force balance becomes singular where
    /// mu_s >= tan(alpha + phi)): no motion in the model.
    Jamming {
        /// Shaker frequency (Hz).
        f_hz: f64,
    },
    /// The orbit's bristle angle alpha + phi reaches 90 deg (the body would reach the
    /// shaker): no motion in the model.
    BristleReachesShaker {
        /// Shaker frequency (Hz).
        f_hz: f64,
    },
    /// The full model's periodic orbit was not found (nothing is claimed about contact).
    NotConverged {
        /// Shaker frequency (Hz).
        f_hz: f64,
    },
    /// The run from rest stopped (contact lost on the way, left the domain, ...).
    Transient {
        /// Shaker frequency (Hz).
        f_hz: f64,
        /// What stopped it.
        error: TransientError,
    },
}

impl fmt::Display for TrackingError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TrackingError::ContactLost { f_hz } => write!(
                f,
                "at {f_hz} Hz the bot loses contact (it would hop): no drift is claimed"
            ),
            TrackingError::ForceBalanceSingular { f_hz } => write!(
                f,
                "at {f_hz} Hz the force balance at the bristle tips is singular (the normal \
                 force grows without bound), beyond the model's reach: nothing to track"
            ),
            TrackingError::Jamming { f_hz } => write!(
                f,
                "at {f_hz} Hz the bristles jam against the shaker (the friction limit holds any \
                 normal force there): nothing to track"
            ),
            TrackingError::BristleReachesShaker { f_hz } => write!(
                f,
                "at {f_hz} Hz the bristle angle reaches 90 deg (the body would reach the \
                 shaker), outside the model's geometry: nothing to track"
            ),
            TrackingError::NotConverged { f_hz } => write!(
                f,
                "at {f_hz} Hz the full model's periodic orbit was not found: nothing to track"
            ),
            TrackingError::Transient { f_hz, error } => {
                write!(f, "started from rest at {f_hz} Hz: {error}")
            }
        }
    }
}

impl std::error::Error for TrackingError {}

/// A lane to build: the frequency, the orbit found there (if any) and the full model's
/// status there.
#[derive(Debug, Clone, Copy)]
pub struct LaneInput<'a> {
    /// Shaker frequency (Hz).
    pub f_hz: f64,
    /// The periodic orbit in contact, when there is one.
    pub orbit: Option<&'a PeriodicOrbit>,
    /// The full model's status at this point (says why there is no orbit).
    pub status: FullStatus,
}

/// The tracking plot's lanes (one per frequency shown) over a common time span.
#[derive(Debug, Clone)]
pub struct Tracking {
    /// Each lane's positions, or why it has none.
    pub lanes: Vec<Result<TrackingLane, TrackingError>>,
    /// Time span shown (s): [`TRACKING_PERIODS`] periods of the lowest frequency, longer
    /// when a run from rest takes longer to settle.
    pub duration_s: f64,
}

/// mm of body travel per unit of x = integral of w dtau: eps L cos(alpha) in mm.
fn position_scale_mm(bot: &BotParams, orbit: &PeriodicOrbit) -> f64 {
    orbit.groups.epsilon * bot.length_m * 1e3 * orbit.groups.chi()
}

/// The drift line through `x` sampled at `t`: the slope over whole periods from sample
/// `from` (rounded up to a period's start) to the last sample, the offset through the mean
/// of the last period. Samples are [`SAMPLES_PER_PERIOD`] per period from t = 0.
pub fn drift_line(t: &[f64], x: &[f64], from: usize) -> (f64, f64) {
    let per = SAMPLES_PER_PERIOD;
    let last = (t.len().min(x.len()).saturating_sub(1) / per) * per;
    if last == 0 {
        return (0.0, x.first().copied().unwrap_or(0.0));
    }
    let start = from.div_ceil(per).saturating_mul(per).min(last - per);
    let slope = (x[last] - x[start]) / (t[last] - t[start]);
    let window = last - per..last;
    let mean = window.clone().map(|i| x[i] - slope * t[i]).sum::<f64>() / per as f64;
    (slope, mean)
}

/// The lane on the periodic orbit at `f_hz` over at least `duration_s`.
pub fn on_orbit(
    bot: &BotParams,
    f_hz: f64,
    orbit: &PeriodicOrbit,
    duration_s: f64,
) -> TrackingLane {
    let periods = ((duration_s * f_hz).ceil() as usize).max(1);
    let w_integral = Series::from_samples(&orbit.w).periodic_antiderivative();
    let scale = position_scale_mm(bot, orbit);
    let w0 = w_integral.eval(0.0);
    let count = periods * SAMPLES_PER_PERIOD + 1;
    let taus: Vec<f64> = (0..count)
        .map(|j| TAU * j as f64 / SAMPLES_PER_PERIOD as f64)
        .collect();
    let body_mm: Vec<f64> = taus
        .iter()
        .map(|&tau| scale * (orbit.mean_w * tau + w_integral.eval(tau) - w0))
        .collect();
    let t_s: Vec<f64> = taus.iter().map(|tau| tau / (TAU * f_hz)).collect();
    let (slope, offset) = drift_line(&t_s, &body_mm, 0);
    TrackingLane {
        f_hz,
        start: TrackingStart::OnOrbit,
        t_s,
        body_mm,
        shaker_mm: 0.0,
        mean_velocity_mm_s: scale * orbit.mean_w * TAU * f_hz,
        drift_slope_mm_s: slope,
        drift_offset_mm: offset,
        settle_time_s: None,
        position_scale_mm: scale,
        transient: None,
    }
}

/// The lane started from rest at `f_hz` into `orbit`, over at least `duration_s` and
/// until it has settled (see [`transient::from_rest`]).
pub fn from_rest(
    bot: &BotParams,
    f_hz: f64,
    orbit: &PeriodicOrbit,
    duration_s: f64,
) -> Result<TrackingLane, TransientError> {
    let min_periods = ((duration_s * f_hz).ceil() as usize).max(1);
    let run = transient::from_rest(orbit, min_periods)?;
    let scale = position_scale_mm(bot, orbit);
    let to_s = |tau: f64| tau / (TAU * f_hz);
    let t_s: Vec<f64> = run.tau.iter().map(|&tau| to_s(tau)).collect();
    let body_mm: Vec<f64> = run.x.iter().map(|x| scale * x).collect();
    // The line the motion settles onto: slope <v> of the orbit, through the mean
    // position over the last period (tests/tracking.rs checks that the run's own slope
    // over its settled periods is <v>).
    let v = scale * orbit.mean_w * TAU * f_hz;
    let per = SAMPLES_PER_PERIOD;
    let last = ((t_s.len().saturating_sub(1)) / per) * per;
    let window = last.saturating_sub(per)..last.max(1);
    let count = window.len().max(1) as f64;
    let offset = window.map(|i| body_mm[i] - v * t_s[i]).sum::<f64>() / count;
    Ok(TrackingLane {
        f_hz,
        start: TrackingStart::FromRest,
        t_s,
        body_mm,
        shaker_mm: 0.0,
        mean_velocity_mm_s: v,
        drift_slope_mm_s: v,
        drift_offset_mm: offset,
        settle_time_s: run.settle_tau.map(to_s),
        position_scale_mm: scale,
        transient: Some(run),
    })
}

impl TrackingLane {
    /// From rest: the body's horizontal position (mm) at any time `t_s` >= 0 (s) since
    /// the shaker was switched on, continued on the periodic orbit after the run (for the
    /// travel view); None on a lane that starts on the orbit.
    pub fn body_position_mm(&self, t_s: f64) -> Option<f64> {
        let run = self.transient.as_ref()?;
        Some(self.position_scale_mm * run.x_at(TAU * self.f_hz * t_s))
    }

    /// The drift line's position (mm) at `t_s`.
    pub fn drift_at(&self, t_s: f64) -> f64 {
        self.drift_offset_mm + self.drift_slope_mm_s * t_s
    }
}

/// The lanes of `inputs` started as `start`, over a common span: [`TRACKING_PERIODS`]
/// periods of the lowest frequency, longer if a run from rest needs it to settle.
pub fn tracking(bot: &BotParams, inputs: &[LaneInput], start: TrackingStart) -> Tracking {
    let f_low = inputs
        .iter()
        .map(|l| l.f_hz)
        .filter(|f| *f > 0.0 && f.is_finite())
        .fold(f64::INFINITY, f64::min);
    let span = if f_low.is_finite() {
        TRACKING_PERIODS as f64 / f_low
    } else {
        1.0
    };
    let lanes: Vec<_> = inputs
        .iter()
        .map(|input| lane(bot, input, start, span))
        .collect();
    let duration_s = lanes
        .iter()
        .flatten()
        .filter_map(|l| l.t_s.last().copied())
        .fold(span, f64::max);
    Tracking { lanes, duration_s }
}

/// One lane of [`tracking`] over at least `span` seconds.
fn lane(
    bot: &BotParams,
    input: &LaneInput,
    start: TrackingStart,
    span: f64,
) -> Result<TrackingLane, TrackingError> {
    let f_hz = input.f_hz;
    let Some(orbit) = input.orbit else {
        return Err(match input.status {
            FullStatus::ContactLost => TrackingError::ContactLost { f_hz },
            FullStatus::ForceBalanceSingular => TrackingError::ForceBalanceSingular { f_hz },
            FullStatus::Jamming => TrackingError::Jamming { f_hz },
            FullStatus::BristleReachesShaker => TrackingError::BristleReachesShaker { f_hz },
            _ => TrackingError::NotConverged { f_hz },
        });
    };
    match start {
        TrackingStart::OnOrbit => Ok(on_orbit(bot, f_hz, orbit, span)),
        TrackingStart::FromRest => from_rest(bot, f_hz, orbit, span)
            .map_err(|error| TrackingError::Transient { f_hz, error }),
    }
}

impl Tracking {
    /// The lanes as CSV: a header per lane (frequency, start, `<v>`, the drift line's
    /// slope, the settling time and its definition), then one row per sample.
    pub fn to_csv(&self) -> String {
        let mut out = String::from(
            "# tracking plot: horizontal positions of the body's and the shaker's markers \
             against real time (full model)\n# the shaker moves only vertically: its marker \
             stays at x = 0\n# settling time: the first time after which theta, dtheta/dtau \
             and w all stay within 1% of their swing on the periodic orbit at the same phase\n",
        );
        for (i, lane) in self.lanes.iter().enumerate() {
            match lane {
                Ok(l) => out.push_str(&format!(
                    "# lane {}: f = {} Hz, start {}, mean velocity <v> = {} mm/s, drift line \
                     slope = {} mm/s, offset = {} mm, settling time = {} s\n",
                    i + 1,
                    l.f_hz,
                    l.start.token(),
                    l.mean_velocity_mm_s,
                    l.drift_slope_mm_s,
                    l.drift_offset_mm,
                    l.settle_time_s.map_or("-".to_string(), |t| t.to_string()),
                )),
                Err(e) => out.push_str(&format!("# lane {}: {e}\n", i + 1)),
            }
        }
        out.push_str(
            "# columns: lane, t_s [s], body_x_mm [mm], shaker_x_mm [mm], drift_line_mm [mm]\n\
             lane,t_s,body_x_mm,shaker_x_mm,drift_line_mm\n",
        );
        for (i, lane) in self.lanes.iter().enumerate() {
            let Ok(l) = lane else { continue };
            for (t, x) in l.t_s.iter().zip(&l.body_mm) {
                out.push_str(&format!(
                    "{},{t},{x},{},{}\n",
                    i + 1,
                    l.shaker_mm,
                    l.drift_at(*t)
                ));
            }
        }
        out
    }
}
