//! The hybrid flow: contact phases by fixed-step RK4 with the lift-off located on the
//! step, flight phases in closed form with the touchdown found by a root search on the
//! height, and the Jacobian of the whole with the jump (saltation) terms at each switch
//! (docs/MODEL.md, "Hopping: the hybrid model").
//!
//! The state is one vector (q, v, w) in both phases, continuous across the switches:
//!
//! - in contact (q >= 0): q = theta, v = p = dtheta/dtau;
//! - in flight (q < 0): q = -z, v = -dz/dtau, with z = (h - L cos alpha) / (eps L sin alpha)
//!   the height h of the bristles' attachment above the shaker, less its touchdown value,
//!   in the units of theta. At theta = 0, dz/dtheta = -1 and dz/dtau = -p, so (q, v) is
//!   continuous at lift-off and at touchdown.
//!
//! In flight the bristles carry no load and stay at alpha, the body falls freely and the
//! shaker moves under it: z'' = (-1 + eta sin tau) / gamma, and w is constant.

use super::HybridError;
use crate::model::rhs::Model;
use crate::orbit::variational::jacobian_of_local;
use std::f64::consts::TAU;

/// The unified state's components: (q, v, w).
pub type State = [f64; 3];
/// A 3x3 matrix, row by row: `m[i][j]` = d(state_i at the end) / d(state_j at the start).
pub type Matrix3 = [[f64; 3]; 3];

/// The identity matrix.
pub const IDENTITY: Matrix3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// RK4 steps are chosen so that h times the fastest rate of the model linearised about
/// the loaded equilibrium and about theta = 0 (lift-off) is at most this (and see
/// [`MIN_STEPS_PER_PERIOD`]).
pub const STEP_RATE_PRODUCT: f64 = 0.05;
/// Fewest RK4 steps per shaker period of the contact phases. The rates above miss the
/// stiffness of fast landings (n rises steeply after a touchdown at high speed), so the
/// floor matters: with it mean_w is within 4e-7 relative of the converged value on the
/// reference cases of tests/hopping.rs, 1e-8 on most (512 steps gave 8e-6).
pub const MIN_STEPS_PER_PERIOD: usize = 2048;
/// Most RK4 steps per shaker period of the contact phases.
pub const MAX_STEPS_PER_PERIOD: usize = 16_384;
/// Most lift-offs per shaker period before the run is called chattering and stopped.
pub const MAX_LIFT_OFFS_PER_PERIOD: usize = 64;
/// Longest single flight, in shaker periods: the mean relative acceleration in flight is
/// -1/gamma, so every flight ends; one this long means the state left the model's range.
pub const MAX_FLIGHT_PERIODS: f64 = 64.0;

/// The phase the state is in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// The bristle tips on the shaker (n >= 0).
    Contact,
    /// The bot in the air, n = 0, bristles at alpha.
    Flight,
}

/// The phase of a unified state: flight below q = 0, or at q = 0 while still rising.
pub fn phase_of(y: &State) -> Phase {
    if y[0] < 0.0 || (y[0] == 0.0 && y[1] < 0.0) {
        Phase::Flight
    } else {
        Phase::Contact
    }
}

/// What a run of the hybrid flow over whole shaker periods gives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Run {
    /// The state at the end.
    pub end: State,
    /// d(end)/d(start), with the saltation terms, when asked for.
    pub jacobian: Option<Matrix3>,
    /// Integral of w over the run (the drift x; the body moves eps L cos(alpha) x).
    pub drift: f64,
    /// Time spent in flight (in tau).
    pub flight_time: f64,
    /// Lift-offs during the run.
    pub lift_offs: usize,
    /// The smallest normal force n met in the contact phases (0 once the bot has flown).
    pub n_min: f64,
    /// The largest theta at the contact steps' ends (-infinity without one): the largest
    /// bristle angle is alpha + eps theta_max.
    pub theta_max: f64,
}

/// One sample of a run, for drawing: the phase, the state and the normal force.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// tau = Omega t.
    pub tau: f64,
    /// The unified state (q, v, w).
    pub state: State,
    /// Contact or flight.
    pub phase: Phase,
    /// The normal force n = N / (M g) (0 in flight).
    pub n: f64,
}

/// The hybrid flow of one set of groups at a fixed RK4 resolution.
#[derive(Debug, Clone, Copy)]
pub struct HybridFlow {
    /// The contact right-hand side's constants.
    pub model: Model,
    /// RK4 steps per shaker period in contact.
    pub steps_per_period: usize,
}

/// The contact state with the drift and, optionally, the 3x3 Jacobian (row by row).
type Augmented = [f64; 13];

impl HybridFlow {
    /// The flow with `steps_per_period` RK4 steps per period (clamped to
    /// [`MIN_STEPS_PER_PERIOD`]..=[`MAX_STEPS_PER_PERIOD`] by [`steps_per_period`]'s
    /// callers; any positive number works here).
    pub fn new(model: Model, steps_per_period: usize) -> Self {
        HybridFlow {
            model,
            steps_per_period: steps_per_period.max(1),
        }
    }

    /// The contact right-hand side for (q, v, w, x) and, when `with_jacobian`, the
    /// variational equations J' = A J (A the Jacobian of [`Model::rhs`]).
    fn contact_rhs(&self, tau: f64, s: &Augmented, with_jacobian: bool) -> Augmented {
        let m = &self.model;
        let (theta, p, w) = (s[0], s[1], s[2]);
        let l = m.local(theta, p, w);
        let den2 = m.gamma * l.s;
        let num = l.n - 1.0 + m.eta * tau.sin() + m.kappa * p * p * l.c;
        let mut out = [0.0; 13];
        out[0] = p;
        out[1] = -num / den2;
        out[2] = -m.lambda * l.n * l.friction;
        out[3] = w;
        if with_jacobian {
            let a = jacobian_of_local(m, &l, p, num);
            for i in 0..3 {
                for j in 0..3 {
                    out[4 + 3 * i + j] = (0..3).map(|k| a[i][k] * s[4 + 3 * k + j]).sum();
                }
            }
        }
        out
    }

    /// One classical RK4 step of length `h` from `tau` (the Jacobian part only when asked).
    fn rk4_step(&self, tau: f64, s: &Augmented, h: f64, with_jacobian: bool) -> Augmented {
        let dim = if with_jacobian { 13 } else { 4 };
        let axpy = |a: f64, k: &Augmented| {
            let mut out = *s;
            for i in 0..dim {
                out[i] += a * k[i];
            }
            out
        };
        let k1 = self.contact_rhs(tau, s, with_jacobian);
        let k2 = self.contact_rhs(tau + 0.5 * h, &axpy(0.5 * h, &k1), with_jacobian);
        let k3 = self.contact_rhs(tau + 0.5 * h, &axpy(0.5 * h, &k2), with_jacobian);
        let k4 = self.contact_rhs(tau + h, &axpy(h, &k3), with_jacobian);
        let mut out = *s;
        for i in 0..dim {
            out[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        out
    }

    /// The flight from (q, v) at `tau0` after a time `s`, in closed form:
    ///
    ///   q(s) = q0 + v0 s + (s²/2 - eta (sin tau0 - sin(tau0 + s) + s cos tau0)) / gamma
    ///   v(s) = v0 + (s - eta (cos tau0 - cos(tau0 + s))) / gamma
    ///
    /// (q = -z, so q'' = (1 - eta sin tau) / gamma).
    pub fn flight(&self, tau0: f64, q0: f64, v0: f64, s: f64) -> (f64, f64) {
        let m = &self.model;
        let (sin0, cos0) = tau0.sin_cos();
        let (sin1, cos1) = (tau0 + s).sin_cos();
        let q = q0 + v0 * s + (0.5 * s * s - m.eta * (sin0 - sin1 + s * cos0)) / m.gamma;
        let v = v0 + (s - m.eta * (cos0 - cos1)) / m.gamma;
        (q, v)
    }

    /// The first touchdown (q back to 0) of the flight from (q0 <= 0, v0) at `tau0`
    /// within `horizon`, or None. Since q'' <= c = (1 + |eta|) / gamma, q stays below
    /// q + v s + c s²/2; stepping by the root of that bound never passes a root, so the
    /// root found is the first one, approached from below at a quadratic rate near a
    /// transversal touchdown, then polished by Newton's method.
    fn touchdown(&self, tau0: f64, q0: f64, v0: f64, horizon: f64) -> Option<f64> {
        let c = (1.0 + self.model.eta.abs()) / self.model.gamma;
        let scale = 1e-14 * (1.0 + q0.abs() + v0.abs());
        let mut s = 0.0;
        let (mut q, mut v) = (q0, v0);
        for _ in 0..100_000 {
            if s > 0.0 && q >= -scale {
                break;
            }
            let safe = (-v + (v * v - 2.0 * c * q).sqrt()) / c;
            s += safe.max(1e-15);
            if s > horizon {
                return None;
            }
            (q, v) = self.flight(tau0, q0, v0, s);
        }
        for _ in 0..3 {
            if v > 0.0 && q.abs() > 0.0 {
                let next = s - q / v;
                if next > 0.0 && next <= horizon {
                    s = next;
                    (q, v) = self.flight(tau0, q0, v0, s);
                }
            }
        }
        (s <= horizon).then_some(s)
    }

    /// Run the hybrid flow from `y0` at `tau0` over `periods` shaker periods. The
    /// Jacobian is propagated when `with_jacobian`; `observe` gets the state at every RK4
    /// grid point and switch (for drawing). Errors: a singular force balance or a
    /// non-finite state in contact, chattering, an endless flight.
    pub fn run(
        &self,
        tau0: f64,
        y0: State,
        periods: usize,
        with_jacobian: bool,
        observe: Option<&mut dyn FnMut(Sample)>,
    ) -> Result<Run, HybridError> {
        let mut motion = Motion::start(self, tau0, y0, periods, with_jacobian, observe);
        while motion.tau < motion.tau_end {
            match motion.phase {
                Phase::Contact => motion.contact_step()?,
                Phase::Flight => motion.flight()?,
            }
        }
        Ok(motion.finish())
    }

    /// The length se in (0, hi] of the RK4 step from `s` at `tau` that ends on theta = 0,
    /// by the Illinois variant of regula falsi (theta > 0 at 0, < 0 at `hi`).
    fn locate_lift_off(&self, tau: f64, s: &Augmented, hi: f64) -> f64 {
        let theta_at = |len: f64| self.rk4_step(tau, s, len, false)[0];
        let (mut a, mut fa) = (0.0, s[0]);
        let (mut b, mut fb) = (hi, theta_at(hi));
        if !(fb < 0.0) {
            return hi;
        }
        let mut side = 0;
        for _ in 0..100 {
            let c = (a * fb - b * fa) / (fb - fa);
            let c = if c > a && c < b { c } else { 0.5 * (a + b) };
            let fc = theta_at(c);
            if fc == 0.0 || (b - a) < 1e-15 * hi.max(1e-300) {
                return c;
            }
            if fc < 0.0 {
                b = c;
                fb = fc;
                if side == -1 {
                    fa *= 0.5;
                }
                side = -1;
            } else {
                a = c;
                fa = fc;
                if side == 1 {
                    fb *= 0.5;
                }
                side = 1;
            }
            if fa.abs() < 1e-15 || fb.abs() < 1e-15 {
                break;
            }
        }
        if fb.abs() < fa.abs() {
            b
        } else {
            a
        }
    }
}

/// A run of the hybrid flow in progress: the contact phases step by step on the RK4 grid
/// (tau0 + k h) up to each lift-off, the flights whole up to each touchdown, the state
/// (with the drift and the Jacobian) carried across the switches.
struct Motion<'f, 'o> {
    /// The flow being run.
    flow: &'f HybridFlow,
    /// Whether the Jacobian part of `s` is propagated.
    with_jacobian: bool,
    /// Where the samples go, when drawing.
    observe: Option<&'o mut dyn FnMut(Sample)>,
    /// The start of the run.
    tau0: f64,
    /// The RK4 step of the contact phases.
    h: f64,
    /// RK4 grid steps in the whole run.
    total_steps: usize,
    /// The end of the run.
    tau_end: f64,
    /// Shaker periods of the run.
    periods: usize,
    /// Most lift-offs before the run is called chattering.
    max_lift_offs: usize,
    /// The state (q, v, w), the drift x and the Jacobian.
    s: Augmented,
    /// The phase the state is in.
    phase: Phase,
    /// The current time.
    tau: f64,
    /// The index of the RK4 grid point the contact phase last reached (or, after a
    /// touchdown, the one before it).
    k: usize,
    /// Time in flight so far.
    flight_time: f64,
    /// Lift-offs so far.
    lift_offs: usize,
    /// The smallest normal force met in contact so far.
    n_min: f64,
    /// The largest theta at a contact step's end so far.
    theta_max: f64,
}

impl<'f, 'o> Motion<'f, 'o> {
    /// The run from `y0` at `tau0` (the Jacobian the identity), its first sample emitted.
    fn start(
        flow: &'f HybridFlow,
        tau0: f64,
        y0: State,
        periods: usize,
        with_jacobian: bool,
        observe: Option<&'o mut dyn FnMut(Sample)>,
    ) -> Self {
        let mut s: Augmented = [0.0; 13];
        s[..3].copy_from_slice(&y0);
        for i in 0..3 {
            s[4 + 4 * i] = 1.0;
        }
        let phase = phase_of(&y0);
        let mut motion = Motion {
            flow,
            with_jacobian,
            observe,
            tau0,
            h: TAU / flow.steps_per_period as f64,
            total_steps: flow.steps_per_period * periods,
            tau_end: tau0 + TAU * periods as f64,
            periods,
            max_lift_offs: MAX_LIFT_OFFS_PER_PERIOD * periods.max(1),
            s,
            phase,
            tau: tau0,
            k: 0,
            flight_time: 0.0,
            lift_offs: 0,
            n_min: f64::INFINITY,
            theta_max: f64::NEG_INFINITY,
        };
        let n = if phase == Phase::Contact {
            flow.model.local(s[0], s[1], s[2]).n
        } else {
            0.0
        };
        motion.emit_here(n);
        motion
    }

    /// The time of RK4 grid point `k` (the run's end from the last one on).
    fn grid(&self, k: usize) -> f64 {
        if k >= self.total_steps {
            self.tau_end
        } else {
            self.tau0 + self.h * k as f64
        }
    }

    /// The unified state (q, v, w).
    fn state(&self) -> State {
        [self.s[0], self.s[1], self.s[2]]
    }

    /// A sample to the observer, if any.
    fn emit(&mut self, tau: f64, state: State, phase: Phase, n: f64) {
        if let Some(f) = self.observe.as_mut() {
            f(Sample {
                tau,
                state,
                phase,
                n,
            });
        }
    }

    /// The current state as a sample, with the normal force `n`.
    fn emit_here(&mut self, n: f64) {
        self.emit(self.tau, self.state(), self.phase, n);
    }

    /// The jump (saltation) of the Jacobian at a switch: row v gains `jump` times row q.
    fn saltation(&mut self, jump: f64) {
        for j in 0..3 {
            self.s[4 + 3 + j] += jump * self.s[4 + j];
        }
    }

    /// One RK4 step of the contact phase to the next grid point, or up to the lift-off
    /// where theta turns negative within it.
    fn contact_step(&mut self) -> Result<(), HybridError> {
        let t_next = self.grid(self.k + 1);
        let step = t_next - self.tau;
        if !(step > 0.0) {
            self.k += 1;
            return Ok(());
        }
        let full = self
            .flow
            .rk4_step(self.tau, &self.s, step, self.with_jacobian);
        match lift_off_bracket(&self.s, &full, step) {
            None => self.stay_in_contact(full, t_next),
            Some(hi) => self.lift_off(hi),
        }
    }

    /// Accept the contact step to `end` at grid time `t_next`, checking that the state is
    /// finite and the force balance regular.
    fn stay_in_contact(&mut self, end: Augmented, t_next: f64) -> Result<(), HybridError> {
        self.s = end;
        self.tau = t_next;
        self.k += 1;
        let s = &self.s;
        let l = self.flow.model.local(s[0], s[1], s[2]);
        if !s[..4].iter().all(|x| x.is_finite()) {
            // Where the bristle had passed 90 deg before, that is what ended the run.
            let m = &self.flow.model;
            let angle = m.alpha + m.epsilon * self.theta_max;
            return Err(if angle >= std::f64::consts::FRAC_PI_2 {
                HybridError::BristleReachesShaker {
                    angle_deg: angle.to_degrees(),
                }
            } else {
                HybridError::LeftDomain { tau: self.tau }
            });
        }
        if !(l.den > 0.0) {
            return Err(self
                .jamming(s[0], false)
                .unwrap_or(HybridError::ForceBalanceSingular { tau: self.tau }));
        }
        self.n_min = self.n_min.min(l.n);
        self.theta_max = self.theta_max.max(s[0]);
        self.emit_here(l.n);
        Ok(())
    }

    /// The lift-off within (0, `hi`] of the current step: the step to theta = 0, the
    /// saltation, and the switch to flight.
    fn lift_off(&mut self, hi: f64) -> Result<(), HybridError> {
        let se = self.flow.locate_lift_off(self.tau, &self.s, hi);
        self.s = self
            .flow
            .rk4_step(self.tau, &self.s, se, self.with_jacobian);
        self.s[0] = 0.0;
        self.tau += se;
        self.n_min = self.n_min.min(0.0);
        self.lift_offs += 1;
        if self.lift_offs > self.max_lift_offs {
            return Err(HybridError::Chattering {
                tau: self.tau,
                lift_offs: self.lift_offs,
                periods: self.periods,
            });
        }
        // Saltation at lift-off (theta = 0, n = 0, S = C = 1): the flight field differs
        // from the contact field only in v' by kappa p² / gamma, and theta' = p, so row v
        // gains (kappa p / gamma) times row q.
        if self.with_jacobian {
            let m = &self.flow.model;
            let jump = m.kappa * self.s[1] / m.gamma;
            self.saltation(jump);
        }
        self.phase = Phase::Flight;
        self.emit_here(0.0);
        Ok(())
    }

    /// The whole flight, in closed form, to the touchdown or to the run's end.
    fn flight(&mut self) -> Result<(), HybridError> {
        let (q0, v0) = (self.s[0], self.s[1]);
        let horizon = self.tau_end - self.tau;
        let touchdown = self.flow.touchdown(self.tau, q0, v0, horizon);
        let span = touchdown.unwrap_or(horizon);
        if span > MAX_FLIGHT_PERIODS * TAU {
            return Err(HybridError::EndlessFlight { tau: self.tau });
        }
        if self.observe.is_some() {
            self.emit_flight_samples(q0, v0, span);
        }
        let (q, v) = self.flow.flight(self.tau, q0, v0, span);
        self.s[0] = q;
        self.s[1] = v;
        self.s[3] += self.s[2] * span;
        if self.with_jacobian {
            // The flight over a fixed time: q gains s times v.
            for j in 0..3 {
                self.s[4 + j] += span * self.s[4 + 3 + j];
            }
        }
        self.flight_time += span;
        self.tau += span;
        if touchdown.is_some() {
            self.touchdown()?;
        } else {
            self.tau = self.tau_end;
            self.emit_here(0.0);
        }
        Ok(())
    }

    /// Samples of the flight from (`q0`, `v0`) over `span`, on the RK4 grid's spacing,
    /// for drawing.
    fn emit_flight_samples(&mut self, q0: f64, v0: f64, span: f64) {
        let pieces = (span / self.h).ceil().max(1.0) as usize;
        for i in 1..pieces {
            let t = span * i as f64 / pieces as f64;
            let (q, v) = self.flow.flight(self.tau, q0, v0, t);
            self.emit(self.tau + t, [q, v, self.s[2]], Phase::Flight, 0.0);
        }
    }

    /// With the friction limit, a singular force balance at `theta` now is jamming
    /// ([`HybridError::Jamming`]) when the condition mu_s >= tan(alpha + phi) holds there,
    /// with alpha + phi below 90 deg; at 90 deg or more (either law) the bristle has
    /// reached the shaker on the way ([`HybridError::BristleReachesShaker`]).
    fn jamming(&self, theta: f64, at_touchdown: bool) -> Option<HybridError> {
        let m = &self.flow.model;
        let angle = m.alpha + m.epsilon * theta;
        if !(angle < std::f64::consts::FRAC_PI_2) {
            return Some(HybridError::BristleReachesShaker {
                angle_deg: angle.to_degrees(),
            });
        }
        let (friction_limit, tan_angle, angle_deg) = m.jamming(theta)?;
        Some(HybridError::Jamming {
            tau: self.tau,
            at_touchdown,
            friction_limit,
            tan_angle,
            angle_deg,
        })
    }

    /// The touchdown at the current time: the saltation, the switch to contact and the
    /// way back onto the RK4 grid. A landing whose force balance is singular at once
    /// (den = S - xi u C <= 0 at theta = 0 with the landing's velocity) is
    /// [`HybridError::SingularTouchdown`].
    fn touchdown(&mut self) -> Result<(), HybridError> {
        self.s[0] = 0.0;
        let den = self.flow.model.local(0.0, self.s[1], self.s[2]).den;
        if !(den > 0.0) {
            return Err(self
                .jamming(0.0, true)
                .unwrap_or(HybridError::SingularTouchdown {
                    tau: self.tau,
                    landing_velocity: self.s[1],
                }));
        }
        // Saltation at touchdown: the contact field at theta = 0 differs from the flight
        // field in v' by -kappa v² / gamma, and q' = v.
        if self.with_jacobian {
            let m = &self.flow.model;
            let jump = -m.kappa * self.s[1] / m.gamma;
            self.saltation(jump);
        }
        self.phase = Phase::Contact;
        // Back onto the RK4 grid: the next step ends at the next grid point.
        self.k =
            (((self.tau - self.tau0) / self.h).floor().max(0.0) as usize).min(self.total_steps);
        self.emit_here(0.0);
        Ok(())
    }

    /// What the run gave, once at its end.
    fn finish(self) -> Run {
        let s = &self.s;
        let jacobian = self.with_jacobian.then(|| {
            let mut j = [[0.0; 3]; 3];
            for (r, row) in j.iter_mut().enumerate() {
                for (c, v) in row.iter_mut().enumerate() {
                    *v = s[4 + 3 * r + c];
                }
            }
            j
        });
        let mut n_min = self.n_min;
        if self.phase == Phase::Flight || self.lift_offs > 0 {
            n_min = n_min.min(0.0);
        }
        Run {
            end: self.state(),
            jacobian,
            drift: s[3],
            flight_time: self.flight_time,
            lift_offs: self.lift_offs,
            n_min,
            theta_max: self.theta_max,
        }
    }
}

/// The end of an interval (0, hi] of the step from `a` to `b` (length `step`) where theta
/// is negative: at the step's end, or where the cubic Hermite interpolant through theta
/// and p at both ends first dips below zero (a lift-off and touchdown within one step).
fn lift_off_bracket(a: &Augmented, b: &Augmented, step: f64) -> Option<f64> {
    if b[0] < 0.0 {
        return Some(step);
    }
    if !(a[1] < 0.0 && b[1] > 0.0) {
        return None;
    }
    const PROBES: usize = 8;
    (1..PROBES).find_map(|i| {
        let t = i as f64 / PROBES as f64;
        let (h00, h10) = (
            (1.0 + 2.0 * t) * (1.0 - t) * (1.0 - t),
            t * (1.0 - t) * (1.0 - t),
        );
        let (h01, h11) = (t * t * (3.0 - 2.0 * t), t * t * (t - 1.0));
        let theta = h00 * a[0] + h10 * step * a[1] + h01 * b[0] + h11 * step * b[1];
        (theta < 0.0).then_some(t * step)
    })
}

/// RK4 steps per period for the hybrid flow of `m`: h times the fastest rate of the model
/// linearised about the loaded equilibrium `theta_e` and about lift-off theta = 0 (the
/// bristle's natural frequency 1 / (sqrt(gamma) S), the friction rate lambda and the
/// bristle's friction damping xi C² / (gamma S²)) at most [`STEP_RATE_PRODUCT`], rounded
/// up to a multiple of 64 within [`MIN_STEPS_PER_PERIOD`]..=[`MAX_STEPS_PER_PERIOD`].
pub fn steps_per_period(m: &Model, theta_e: f64) -> usize {
    let rate = [theta_e, 0.0]
        .into_iter()
        .flat_map(|theta| {
            let angle = m.alpha + m.epsilon * theta;
            let s = angle.sin() / m.sigma;
            let c = angle.cos() / m.chi;
            [
                1.0 / (m.gamma.sqrt() * s),
                m.lambda,
                m.xi * c * c / (m.gamma * s * s),
            ]
        })
        .filter(|r| r.is_finite())
        .fold(1.0_f64, f64::max);
    let wanted = (TAU * rate / STEP_RATE_PRODUCT).ceil();
    let wanted = if wanted.is_finite() {
        wanted.min(MAX_STEPS_PER_PERIOD as f64) as usize
    } else {
        MAX_STEPS_PER_PERIOD
    };
    (wanted.div_ceil(64) * 64).clamp(MIN_STEPS_PER_PERIOD, MAX_STEPS_PER_PERIOD)
}
