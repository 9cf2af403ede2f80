//! The hybrid flow: contact phases by the adaptive eighth-order DOP853 method with the
//! lift-off located within its step, flight phases in closed form with the touchdown found
//! by a root search on the height, and the Jacobian of the whole with the jump (saltation)
//! terms at each switch (docs/MODEL.md, "Hopping: the hybrid model").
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
use crate::numerics::dop853;
use crate::orbit::variational::contact_rhs_with_x;
use std::cell::Cell;
use std::f64::consts::TAU;

/// The unified state's components: (q, v, w).
pub type State = [f64; 3];
/// A 3x3 matrix, row by row: `m[i][j]` = d(state_i at the end) / d(state_j at the start).
pub type Matrix3 = [[f64; 3]; 3];

/// The identity matrix.
pub const IDENTITY: Matrix3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// The contact phases' relative and absolute error tolerance per step (on theta, p, w and
/// the drift x): mean_w is then within 1e-10 of the converged value on the reference cases
/// of tests/hopping.rs (docs/MODEL.md, "Hopping: the hybrid model", tolerance study).
pub const DEFAULT_TOLERANCE: f64 = 1e-11;
/// The tolerance of the runs whose end state only has to approach an attractor or whose
/// mean is a statistical estimate (the transient before Newton's method, the long-time
/// mean of an irregular motion, [`HybridFlow::for_transients`]): Newton's method then
/// polishes the orbit at the flow's own tolerance, and an irregular motion's standard
/// error is orders of magnitude above this tolerance's error.
pub const TRANSIENT_TOLERANCE: f64 = 1e-8;
/// The loosest and tightest tolerances a flow accepts (a flow's numbers cross from a
/// worker: [`crate::explorer::current_hybrid`]).
pub const TOLERANCE_RANGE: (f64, f64) = (1e-14, 1e-4);
/// Longest contact step: a lift-off and touchdown within one step are found by the cubic
/// Hermite interpolant's dip below theta = 0, which needs the
/// step short against the period.
pub const MAX_STEP: f64 = TAU / 32.0;
/// Longest contact step when the run is observed (drawn): samples at least this dense.
pub const OBSERVED_MAX_STEP: f64 = TAU / 512.0;
/// Shortest contact step: below it a step is taken whatever its error estimate (the
/// force balance's checks then decide).
pub const MIN_STEP: f64 = 1e-12;
/// Most derivative evaluations per shaker period before the run is called too stiff to
/// follow (a period normally costs 300 to 3,000).
pub const MAX_EVALUATIONS_PER_PERIOD: usize = 50_000;
/// Most lift-offs per shaker period before the run is called chattering and stopped.
pub const MAX_LIFT_OFFS_PER_PERIOD: usize = 64;
/// Longest single flight, in shaker periods: the mean relative acceleration in flight is
/// -1/gamma, so every flight ends; one this long means the state left the model's range.
pub const MAX_FLIGHT_PERIODS: f64 = 64.0;

thread_local! {
    /// Derivative evaluations of the contact phases on this thread, all flows together.
    static THREAD_EVALUATIONS: Cell<usize> = const { Cell::new(0) };
}

/// Derivative evaluations of the hybrid flow's contact phases spent on this thread so far
/// (the cost measure of the hybrid model's budgets).
pub fn thread_evaluations() -> usize {
    THREAD_EVALUATIONS.with(Cell::get)
}

/// Count `n` more derivative evaluations.
fn count_evaluations(n: usize) {
    THREAD_EVALUATIONS.with(|c| c.set(c.get().saturating_add(n)));
}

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

/// The hybrid flow of one set of groups at one error tolerance.
#[derive(Debug, Clone, Copy)]
pub struct HybridFlow {
    /// The contact right-hand side's constants.
    pub model: Model,
    /// The contact phases' relative and absolute error tolerance per step.
    pub tolerance: f64,
}

/// The contact state with the drift and, optionally, the 3x3 Jacobian (row by row).
type Augmented = [f64; 13];

impl HybridFlow {
    /// The flow at `tolerance` (clamped to [`TOLERANCE_RANGE`]).
    pub fn new(model: Model, tolerance: f64) -> Self {
        let (tightest, loosest) = TOLERANCE_RANGE;
        HybridFlow {
            model,
            tolerance: if tolerance.is_nan() {
                DEFAULT_TOLERANCE
            } else {
                tolerance.clamp(tightest, loosest)
            },
        }
    }

    /// The same flow at [`TRANSIENT_TOLERANCE`] (or its own, if looser), for transients.
    pub fn for_transients(&self) -> HybridFlow {
        HybridFlow::new(self.model, self.tolerance.max(TRANSIENT_TOLERANCE))
    }

    /// The contact right-hand side for (q, v, w, x) and, when `with_jacobian`, the
    /// variational equations J' = A J (A the Jacobian of [`Model::rhs`]).
    fn contact_rhs(&self, tau: f64, s: &Augmented, with_jacobian: bool) -> Augmented {
        contact_rhs_with_x(&self.model, tau, s, with_jacobian).0
    }

    /// One DOP853 step of length `h` from `tau` (the Jacobian part only when asked), `k1`
    /// the derivative at the start; the error is measured on (q, v, w, x). Without the
    /// Jacobian only those four components are integrated.
    fn dop_step(
        &self,
        tau: f64,
        s: &Augmented,
        k1: &Augmented,
        h: f64,
        with_jacobian: bool,
    ) -> dop853::Step<13> {
        count_evaluations(dop853::STAGES - 1);
        let tolerances = (self.tolerance, self.tolerance);
        if with_jacobian {
            let mut f = |t: f64, y: &Augmented| self.contact_rhs(t, y, true);
            return dop853::step(&mut f, tau, s, k1, h, 4, tolerances);
        }
        let mut f = |t: f64, y: &[f64; 4]| {
            let mut full = [0.0; 13];
            full[..4].copy_from_slice(y);
            let d = self.contact_rhs(t, &full, false);
            [d[0], d[1], d[2], d[3]]
        };
        let four = |a: &Augmented| [a[0], a[1], a[2], a[3]];
        let step = dop853::step(&mut f, tau, &four(s), &four(k1), h, 4, tolerances);
        let mut end = *s;
        end[..4].copy_from_slice(&step.end);
        dop853::Step {
            end,
            error: step.error,
        }
    }

    /// The derivative at (`tau`, `s`), counted.
    fn derivative(&self, tau: f64, s: &Augmented, with_jacobian: bool) -> Augmented {
        count_evaluations(1);
        self.contact_rhs(tau, s, with_jacobian)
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
    /// Jacobian is propagated when `with_jacobian`; `observe` gets the state at every contact
    /// step's end and switch (for drawing; the steps then at most [`OBSERVED_MAX_STEP`]).
    /// Errors: a singular force balance or a non-finite state in contact, a motion too
    /// stiff to follow, chattering, an endless flight.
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

    /// The length se in (0, hi] of the DOP853 step from `s` at `tau` (derivative `k1`)
    /// that ends on theta = 0, by the Illinois variant of regula falsi (theta > 0 at 0, < 0
    /// at `hi`).
    fn locate_lift_off(&self, tau: f64, s: &Augmented, k1: &Augmented, hi: f64) -> f64 {
        let theta_at = |len: f64| self.dop_step(tau, s, k1, len, false).end[0];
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

/// A run of the hybrid flow in progress: the contact phases step by adaptive step up to
/// each lift-off, the flights whole up to each touchdown, the state (with the drift and the
/// Jacobian) carried across the switches.
struct Motion<'f, 'o> {
    /// The flow being run.
    flow: &'f HybridFlow,
    /// Whether the Jacobian part of `s` is propagated.
    with_jacobian: bool,
    /// Where the samples go, when drawing.
    observe: Option<&'o mut dyn FnMut(Sample)>,
    /// The next contact step's length (the controller's proposal).
    h: f64,
    /// The longest contact step.
    max_step: f64,
    /// Whether the last contact step tried was rejected.
    rejected: bool,
    /// The derivative at the current state, when known (the last step's end).
    k1: Option<Augmented>,
    /// Derivative evaluations of this run, and the most it may spend.
    evaluations: usize,
    max_evaluations: usize,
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
    /// Time in flight so far.
    flight_time: f64,
    /// Lift-offs so far.
    lift_offs: usize,
    /// The smallest normal force met at the contact steps' ends so far.
    n_min: f64,
    /// The largest theta in contact so far (at the steps' ends and their interpolants'
    /// maxima).
    theta_max: f64,
}

/// The first contact step's length, and the one after a touchdown (the controller adapts
/// it within a few steps).
const FIRST_STEP: f64 = TAU / 1024.0;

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
        let max_step = if observe.is_some() {
            OBSERVED_MAX_STEP
        } else {
            MAX_STEP
        };
        let mut motion = Motion {
            flow,
            with_jacobian,
            observe,
            h: FIRST_STEP,
            max_step,
            rejected: false,
            k1: None,
            evaluations: 0,
            max_evaluations: MAX_EVALUATIONS_PER_PERIOD.saturating_mul(periods.max(1)),
            tau_end: tau0 + TAU * periods as f64,
            periods,
            max_lift_offs: MAX_LIFT_OFFS_PER_PERIOD * periods.max(1),
            s,
            phase,
            tau: tau0,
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

    /// One accepted DOP853 step of the contact phase (rejected trials repeated shorter),
    /// ending at the run's end or, where theta turns negative within it, at the lift-off.
    fn contact_step(&mut self) -> Result<(), HybridError> {
        let remaining = self.tau_end - self.tau;
        let k1 = match self.k1 {
            Some(k) => k,
            None => self.flow.derivative(self.tau, &self.s, self.with_jacobian),
        };
        loop {
            if self.evaluations > self.max_evaluations {
                return Err(HybridError::TooStiff {
                    tau: self.tau,
                    evaluations_per_period: MAX_EVALUATIONS_PER_PERIOD,
                });
            }
            let to_end = self.h.min(self.max_step) >= remaining;
            let step = if to_end {
                remaining
            } else {
                self.h.min(self.max_step)
            };
            let trial = self
                .flow
                .dop_step(self.tau, &self.s, &k1, step, self.with_jacobian);
            self.evaluations += dop853::STAGES - 1;
            let acceptable = trial.error <= 1.0;
            if !acceptable && step > MIN_STEP {
                self.h = dop853::next_step_length(step, trial.error, true).max(MIN_STEP);
                self.rejected = true;
                continue;
            }
            self.h = dop853::next_step_length(step, trial.error, self.rejected).max(MIN_STEP);
            self.rejected = false;
            let end = trial.end;
            return match lift_off_bracket(&self.s, &end, step) {
                None => {
                    // The next step's first stage (a lift-off changes the state first).
                    let k_end = self
                        .flow
                        .derivative(self.tau + step, &end, self.with_jacobian);
                    self.evaluations += 1;
                    self.theta_max = self.theta_max.max(hermite_maximum(&self.s, &end, step));
                    let t_next = if to_end {
                        self.tau_end
                    } else {
                        self.tau + step
                    };
                    self.k1 = Some(k_end);
                    self.stay_in_contact(end, t_next)
                }
                Some(hi) => self.lift_off(&k1, hi),
            };
        }
    }

    /// Accept the contact step to `end` at time `t_next`, checking that the state is finite
    /// and the force balance regular.
    fn stay_in_contact(&mut self, end: Augmented, t_next: f64) -> Result<(), HybridError> {
        self.s = end;
        self.tau = t_next;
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
    fn lift_off(&mut self, k1: &Augmented, hi: f64) -> Result<(), HybridError> {
        let se = self.flow.locate_lift_off(self.tau, &self.s, k1, hi);
        self.s = self
            .flow
            .dop_step(self.tau, &self.s, k1, se, self.with_jacobian)
            .end;
        self.s[0] = 0.0;
        self.k1 = None;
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

    /// Samples of the flight from (`q0`, `v0`) over `span`, [`OBSERVED_MAX_STEP`] apart,
    /// for drawing.
    fn emit_flight_samples(&mut self, q0: f64, v0: f64, span: f64) {
        let pieces = (span / OBSERVED_MAX_STEP).ceil().max(1.0) as usize;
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

    /// The touchdown at the current time: the saltation and the switch to contact, the
    /// next contact step short again. A landing whose force balance is singular at once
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
        self.k1 = None;
        self.h = self.h.min(FIRST_STEP);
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
    (1..HERMITE_PROBES).find_map(|i| {
        let t = i as f64 / HERMITE_PROBES as f64;
        (hermite_theta(a, b, step, t) < 0.0).then_some(t * step)
    })
}

/// The largest theta on the step from `a` to `b` (length `step`): the larger end, or the
/// cubic Hermite interpolant's maximum through theta and p at both ends where p turns
/// from positive to negative within the step (probed at [`HERMITE_PROBES`] points).
fn hermite_maximum(a: &Augmented, b: &Augmented, step: f64) -> f64 {
    let ends = a[0].max(b[0]);
    if !(a[1] > 0.0 && b[1] < 0.0) {
        return ends;
    }
    (1..HERMITE_PROBES).fold(ends, |m, i| {
        m.max(hermite_theta(a, b, step, i as f64 / HERMITE_PROBES as f64))
    })
}

/// The fractions i / HERMITE_PROBES (0 < i < HERMITE_PROBES) of a contact step at which
/// its cubic Hermite interpolant is probed for a dip below theta = 0 or a maximum.
const HERMITE_PROBES: usize = 8;

/// The cubic Hermite interpolant through theta and p = dtheta/dtau at both ends of a step
/// from `a` to `b` of length `step`, at the fraction `t` of the step.
fn hermite_theta(a: &Augmented, b: &Augmented, step: f64, t: f64) -> f64 {
    let (h00, h10) = (
        (1.0 + 2.0 * t) * (1.0 - t) * (1.0 - t),
        t * (1.0 - t) * (1.0 - t),
    );
    let (h01, h11) = (t * t * (3.0 - 2.0 * t), t * t * (t - 1.0));
    h00 * a[0] + h10 * step * a[1] + h01 * b[0] + h11 * step * b[1]
}
