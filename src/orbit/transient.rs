//! The full model switched on from rest: RK4 from the loaded equilibrium at rest into the
//! periodic orbit, and the time it takes to settle (docs/MODEL.md, "Start from rest").
//!
//! At tau = 0 the bot sits at its loaded equilibrium (theta = theta_e, p = 0, w = 0, where
//! n = 1 and nothing moves) and the shaker starts moving as A sin(Omega t). The state
//! (theta, p, w) and the drift x = integral of w dtau (the body's position is
//! X = eps L cos(alpha) x) are integrated with fixed-step RK4 until the state has stayed
//! close to the periodic orbit at the same phase for [`SETTLED_PERIODS`] periods.
//!
//! **Settling time**: the first time after which the bristle angle theta, its rate p and
//! the body's velocity w all stay within [`SETTLE_TOLERANCE`] (1%) of their peak-to-peak
//! swing on the periodic orbit, compared at the same phase, for the rest of the run.

use crate::model::loaded::loaded_equilibrium_groups;
use crate::model::rhs::Model;
use crate::numerics::fourier::Series;
use crate::numerics::rk4;
use crate::orbit::collocation::PeriodicOrbit;
use std::f64::consts::TAU;
use std::fmt;

/// Settled means every state component within this fraction of its peak-to-peak swing on
/// the periodic orbit at the same phase (1%).
pub const SETTLE_TOLERANCE: f64 = 0.01;
/// Whole periods the state must stay within [`SETTLE_TOLERANCE`] before the run ends.
pub const SETTLED_PERIODS: usize = 20;
/// The longest run, in shaker periods: a bot not settled by then is reported as such.
pub const MAX_TRANSIENT_PERIODS: usize = 4000;
/// Samples recorded per period (positions and distances to the orbit).
pub const SAMPLES_PER_PERIOD: usize = 32;
/// Fewest RK4 steps per period (a multiple of [`SAMPLES_PER_PERIOD`]).
pub const MIN_STEPS_PER_PERIOD: usize = 128;
/// Most RK4 steps per period (a multiple of [`SAMPLES_PER_PERIOD`]).
pub const MAX_STEPS_PER_PERIOD: usize = 4096;
/// RK4 steps are chosen so that h times the fastest rate of the linearised model is at
/// most this (well inside RK4's stability interval, about 2.8 on the imaginary axis).
const STEP_RATE_PRODUCT: f64 = 0.5;

/// Why a start from rest has no transient to show.
#[derive(Debug, Clone, PartialEq)]
pub enum TransientError {
    /// The groups have no loaded equilibrium (the bristles collapse).
    NoEquilibrium {
        /// Bristle inclination alpha (rad).
        alpha: f64,
        /// eps = M g L sin(alpha) / k.
        epsilon: f64,
    },
    /// The normal force became negative on the way: the bot would hop when the shaker is
    /// switched on, so the permanent-contact model no longer applies there.
    ContactLost {
        /// tau = Omega t where n first went negative.
        tau: f64,
        /// The normal force n = N / (M g) there.
        n: f64,
    },
    /// The integration left the model's domain (a non-finite state).
    LeftDomain {
        /// tau where the state stopped being finite.
        tau: f64,
    },
    /// The RK4 resolution asked for is outside what the integrator accepts.
    Resolution {
        /// Steps per period asked for.
        steps_per_period: usize,
        /// Fewest accepted.
        min: usize,
        /// Most accepted.
        max: usize,
    },
}

impl fmt::Display for TransientError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TransientError::NoEquilibrium { alpha, epsilon } => write!(
                f,
                "no loaded equilibrium to start from (alpha = {alpha} rad, eps = {epsilon}): \
                 the bristles collapse"
            ),
            TransientError::ContactLost { tau, n } => write!(
                f,
                "contact lost on the way: n = {n:.3} < 0 after {:.2} periods of shaking",
                tau / TAU
            ),
            TransientError::LeftDomain { tau } => write!(
                f,
                "the integration left the model's domain after {:.2} periods",
                tau / TAU
            ),
            TransientError::Resolution {
                steps_per_period,
                min,
                max,
            } => write!(
                f,
                "steps per period = {steps_per_period} is outside {min} to {max} (and must \
                 be a multiple of {SAMPLES_PER_PERIOD})"
            ),
        }
    }
}

impl std::error::Error for TransientError {}

/// The run from rest, sampled [`SAMPLES_PER_PERIOD`] times per period, in the model's
/// dimensionless time tau = Omega t.
#[derive(Debug, Clone)]
pub struct Transient {
    /// Sample times tau (from 0, uniform).
    pub tau: Vec<f64>,
    /// Drift x = integral of w dtau from the start (1); the body is at X = eps L cos(alpha) x.
    pub x: Vec<f64>,
    /// Distance to the periodic orbit at the same phase: the largest of |theta - theta*|,
    /// |p - p*|, |w - w*|, each over that component's peak-to-peak swing on the orbit.
    pub distance: Vec<f64>,
    /// tau from which the distance stays within [`SETTLE_TOLERANCE`]; None when the run
    /// reached [`MAX_TRANSIENT_PERIODS`] without settling.
    pub settle_tau: Option<f64>,
    /// The smallest normal force met on the way.
    pub n_min: f64,
    /// RK4 steps per period used.
    pub steps_per_period: usize,
    /// Whole periods integrated.
    pub periods: usize,
    /// The final state (theta, p, w, x) at tau = 2 pi `periods`.
    pub end: [f64; 4],
    /// The orbit's period mean `<w>`, for positions past the end of the run.
    mean_w: f64,
    /// Periodic antiderivative of the orbit's w - `<w>`, for positions past the run.
    w_integral: Series,
}

/// RK4 steps per period for `g`: h times the fastest rate of the model linearised about
/// the loaded equilibrium (the bristle's natural frequency 1 / (sqrt(gamma) S_e), the
/// friction rate lambda, and the friction damping of the bristle xi C_e² / (gamma S_e²))
/// is at most 0.5, rounded up to a multiple of [`SAMPLES_PER_PERIOD`], within
/// [`MIN_STEPS_PER_PERIOD`] to [`MAX_STEPS_PER_PERIOD`].
pub fn steps_per_period(m: &Model, theta_e: f64) -> usize {
    let angle = m.alpha + m.epsilon * theta_e;
    let s_e = angle.sin() / m.sigma;
    let c_e = angle.cos() / m.chi;
    let rate = [
        1.0,
        1.0 / (m.gamma.sqrt() * s_e),
        m.lambda,
        m.xi * c_e * c_e / (m.gamma * s_e * s_e),
    ]
    .into_iter()
    .filter(|r| r.is_finite())
    .fold(1.0_f64, f64::max);
    let wanted = (TAU * rate / STEP_RATE_PRODUCT).ceil() as usize;
    let rounded = wanted.div_ceil(SAMPLES_PER_PERIOD) * SAMPLES_PER_PERIOD;
    rounded.clamp(MIN_STEPS_PER_PERIOD, MAX_STEPS_PER_PERIOD)
}

/// The model's right-hand side with the drift x = integral of w as a fourth component.
fn rhs4(m: &Model) -> impl Fn(f64, &[f64; 4]) -> [f64; 4] + '_ {
    move |tau, y| {
        let d = m.rhs(tau, [y[0], y[1], y[2]]);
        [d[0], d[1], d[2], y[2]]
    }
}

/// The state at rest on the loaded equilibrium, or the error naming the groups.
fn rest_state(m: &Model) -> Result<[f64; 4], TransientError> {
    loaded_equilibrium_groups(m.alpha, m.epsilon)
        .map(|eq| [eq.theta_e, 0.0, 0.0, 0.0])
        .ok_or(TransientError::NoEquilibrium {
            alpha: m.alpha,
            epsilon: m.epsilon,
        })
}

/// Integrate from rest over `periods` whole periods with `steps_per_period` RK4 steps
/// each; returns the final (theta, p, w, x). For convergence studies; errors as
/// [`from_rest_with`].
pub fn state_after(
    orbit: &PeriodicOrbit,
    periods: usize,
    steps_per_period: usize,
) -> Result<[f64; 4], TransientError> {
    check_resolution(steps_per_period)?;
    let m = Model::new(&orbit.groups);
    let y0 = rest_state(&m)?;
    let h = TAU / steps_per_period as f64;
    Ok(rk4::integrate(
        rhs4(&m),
        0.0,
        y0,
        h,
        periods * steps_per_period,
        |_, _| {},
    ))
}

/// `steps_per_period` within the accepted range and a multiple of the samples per period.
fn check_resolution(steps_per_period: usize) -> Result<(), TransientError> {
    let ok = (MIN_STEPS_PER_PERIOD..=MAX_STEPS_PER_PERIOD).contains(&steps_per_period)
        && steps_per_period % SAMPLES_PER_PERIOD == 0;
    if ok {
        Ok(())
    } else {
        Err(TransientError::Resolution {
            steps_per_period,
            min: MIN_STEPS_PER_PERIOD,
            max: MAX_STEPS_PER_PERIOD,
        })
    }
}

/// The orbit at the sample phases 2 pi j / [`SAMPLES_PER_PERIOD`], as (theta, p, w), and
/// each component's peak-to-peak swing over those samples (at least 1e-12).
fn orbit_reference(orbit: &PeriodicOrbit) -> (Vec<[f64; 3]>, [f64; 3]) {
    let [theta, p, w, _] = orbit.series();
    let at: Vec<[f64; 3]> = (0..SAMPLES_PER_PERIOD)
        .map(|j| {
            let tau = TAU * j as f64 / SAMPLES_PER_PERIOD as f64;
            [theta.eval(tau), p.eval(tau), w.eval(tau)]
        })
        .collect();
    let mut swing = [0.0; 3];
    for (i, s) in swing.iter_mut().enumerate() {
        let (lo, hi) = at
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v[i]), hi.max(v[i]))
            });
        *s = (hi - lo).max(1e-12);
    }
    (at, swing)
}

/// Start from rest into `orbit` (the periodic orbit at the same groups) with the
/// resolution of [`steps_per_period`], running at least `min_periods` periods.
pub fn from_rest(orbit: &PeriodicOrbit, min_periods: usize) -> Result<Transient, TransientError> {
    let m = Model::new(&orbit.groups);
    from_rest_with(
        orbit,
        steps_per_period(&m, orbit.theta_e),
        min_periods,
        MAX_TRANSIENT_PERIODS,
    )
}

/// Start from rest into `orbit` with `steps_per_period` RK4 steps per period, running at
/// least `min_periods` and at most `max_periods` periods: it ends once the state has
/// stayed within [`SETTLE_TOLERANCE`] of the orbit for [`SETTLED_PERIODS`] periods.
/// Errors: a resolution out of range, no loaded equilibrium, the normal force going
/// negative on the way, a non-finite state.
pub fn from_rest_with(
    orbit: &PeriodicOrbit,
    steps_per_period: usize,
    min_periods: usize,
    max_periods: usize,
) -> Result<Transient, TransientError> {
    check_resolution(steps_per_period)?;
    let m = Model::new(&orbit.groups);
    let mut y = rest_state(&m)?;
    let (reference, swing) = orbit_reference(orbit);
    let h = TAU / steps_per_period as f64;
    let stride = steps_per_period / SAMPLES_PER_PERIOD;
    let mut run = Run::new(max_periods);
    run.record(0.0, &y, &reference[0], &swing);
    let mut periods = 0;
    while periods < max_periods.max(1) {
        let tau0 = TAU * periods as f64;
        let mut failure = None;
        let mut step = 0usize;
        y = rk4::integrate(rhs4(&m), tau0, y, h, steps_per_period, |tau, s| {
            // Called at the period's start (step 0, recorded already) and after each step.
            if failure.is_none() {
                failure = check_state(&m, tau, s, &mut run.n_min);
                if step > 0 && step % stride == 0 {
                    let j = (step / stride) % SAMPLES_PER_PERIOD;
                    run.record(tau, s, &reference[j], &swing);
                }
            }
            step += 1;
        });
        if let Some(e) = failure {
            return Err(e);
        }
        periods += 1;
        let quiet = TAU * periods as f64 - run.last_outside.unwrap_or(0.0);
        if periods >= min_periods && quiet >= TAU * SETTLED_PERIODS as f64 {
            break;
        }
    }
    let settle_tau = settle_time(&run, periods);
    let w = Series::from_samples(&orbit.w);
    Ok(Transient {
        tau: run.tau,
        x: run.x,
        distance: run.distance,
        settle_tau,
        n_min: run.n_min,
        steps_per_period,
        periods,
        end: y,
        mean_w: orbit.mean_w,
        w_integral: w.periodic_antiderivative(),
    })
}

/// The settling time of a finished run: the sample after the last one outside the
/// tolerance, provided the run ended settled.
fn settle_time(run: &Run, periods: usize) -> Option<f64> {
    let end = TAU * periods as f64;
    match run.last_outside {
        None => Some(0.0),
        Some(t) if end - t >= TAU * SETTLED_PERIODS as f64 => {
            Some(t + TAU / SAMPLES_PER_PERIOD as f64)
        }
        Some(_) => None,
    }
}

/// A non-finite state or a negative normal force at `tau`, as the error to end with.
/// Also lowers `n_min` to the normal force there.
fn check_state(m: &Model, tau: f64, s: &[f64; 4], n_min: &mut f64) -> Option<TransientError> {
    if !s.iter().all(|v| v.is_finite()) {
        return Some(TransientError::LeftDomain { tau });
    }
    let n = m.local(s[0], s[1], s[2]).n;
    *n_min = n_min.min(n);
    (!(n > 0.0)).then_some(TransientError::ContactLost { tau, n })
}

/// What a run records as it goes.
struct Run {
    tau: Vec<f64>,
    x: Vec<f64>,
    distance: Vec<f64>,
    last_outside: Option<f64>,
    n_min: f64,
}

impl Run {
    fn new(max_periods: usize) -> Self {
        let capacity = (max_periods.min(200) * SAMPLES_PER_PERIOD) + 1;
        Run {
            tau: Vec::with_capacity(capacity),
            x: Vec::with_capacity(capacity),
            distance: Vec::with_capacity(capacity),
            last_outside: None,
            n_min: f64::INFINITY,
        }
    }

    /// Record the state `y` at `tau` against the orbit's `reference` state there.
    fn record(&mut self, tau: f64, y: &[f64; 4], reference: &[f64; 3], swing: &[f64; 3]) {
        let d = (0..3).fold(0.0_f64, |d, i| {
            d.max((y[i] - reference[i]).abs() / swing[i])
        });
        if !(d <= SETTLE_TOLERANCE) {
            self.last_outside = Some(tau);
        }
        self.tau.push(tau);
        self.x.push(y[3]);
        self.distance.push(d);
    }
}

impl Transient {
    /// The drift x (1) at any tau >= 0: interpolated between the samples within the run,
    /// continued on the periodic orbit after it (x_end + `<w>` (tau - tau_end) + W(tau) -
    /// W(tau_end)), 0 before the start.
    pub fn x_at(&self, tau: f64) -> f64 {
        let (Some(&first), Some(&last)) = (self.tau.first(), self.tau.last()) else {
            return 0.0;
        };
        if !(tau > first) {
            return 0.0;
        }
        if tau >= last {
            let x_end = self.x.last().copied().unwrap_or(0.0);
            return x_end + self.mean_w * (tau - last) + self.w_integral.eval(tau)
                - self.w_integral.eval(last);
        }
        let i = self.tau.partition_point(|&t| t <= tau).max(1);
        let (t0, t1) = (self.tau[i - 1], self.tau[i]);
        let (x0, x1) = (self.x[i - 1], self.x[i]);
        x0 + (x1 - x0) * (tau - t0) / (t1 - t0)
    }
}
