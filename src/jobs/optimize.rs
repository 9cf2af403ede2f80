//! The speed optimiser: the fastest forward or backward drift at a frequency (or the
//! worst over a band of frequencies) over one to three parameters within ranges, with
//! constraints, from the full model (`bristlebot optimize`, the page's `#optimizer`).
//!
//! Global first, local after: the parameters are mapped to the unit box (log scale for k,
//! M and mu, [`VariedParameter::logarithmic`]), a grid over it is scanned (33 points for
//! one parameter, 17 x 17 for two, 8 x 8 x 8 for three; the cells visited in a snake
//! order so each orbit seeds the next), and the best few local maxima of the scan are each
//! refined by a Nelder–Mead simplex (`numerics::nelder_mead`), the constraints
//! acting as a barrier. The optimum is then solved again at reference accuracy, and its
//! speed is that solve's. A constraint is reported active where the refinement met a
//! point that breaks it within [`ACTIVE_DISTANCE`] of the optimum (or the optimum is on
//! a range's end).

use serde::Serialize;
use std::fmt;

use super::settings::Settings;
use super::vary::{settings_at, ParameterRange, VariedParameter, VaryError};
use crate::model::params::Drive;
use crate::numerics::nelder_mead::{minimize, Stopping};
use crate::orbit::collocation::{periodic_orbit_bounded_with, Effort, PeriodicOrbit, Workspaces};
use crate::orbit::hybrid::State;
use crate::report::hopping::complete_hopping;
use crate::report::point::{evaluate_point_with_solver, BotSummary, FullStatus, PointReport};

/// Frequencies at which a band objective is evaluated (evenly spaced, both ends included).
pub const BAND_POINTS: usize = 5;

/// The default contact margin: the smallest normal force n_min = N/(M g) an optimum in
/// contact must keep.
pub const DEFAULT_CONTACT_MARGIN: f64 = 0.05;

/// The default largest loaded bristle angle alpha + phi (deg): beyond it the bristles lie
/// nearly flat (the design tools' degenerate designs).
pub const DEFAULT_MAX_LOADED_ANGLE_DEG: f64 = 75.0;

/// Distance (unit-box coordinates, max norm) within which a point that breaks a
/// constraint makes the constraint active at the optimum; also how close to a range's end
/// makes that end active.
pub const ACTIVE_DISTANCE: f64 = 2e-3;

/// Size of the refining simplex (unit box) at which a local search stops: 1e-4 of each
/// range, finer than any map's cell.
const SIMPLEX_SIZE: f64 = 1e-4;

/// The effort of a solve again where the interactive one did not converge: the
/// reference solve's (every harmonic, then integration past its LU budget) without its
/// last resorts, the settling from rest by RK4 and the half-period mirror problem, which
/// cost seconds where the orbit is not there.
const RETRY_EFFORT: Effort = Effort {
    settling_periods: 0,
    use_symmetry: false,
    ..Effort::REFERENCE
};

/// Solves again at reference effort in one optimisation at most: such a solve costs 0.05-0.3
/// s natively where the orbit is sharp (tens of them where a search presses against the
/// end of a family of orbits), and past this budget a point the interactive solve leaves
/// not converged stays so (reported as the constraint `not_converged`).
const MAX_RETRIES: usize = 48;

/// Restarts of a local search at most, and the relative gain below which a restart ends it.
const RESTARTS: usize = 2;
const RESTART_GAIN: f64 = 1e-6;

/// Local searches from the scan's best local maxima.
const LOCAL_SEARCHES: usize = 3;

/// Orbits kept per frequency to seed the next solves (the nearest one is used).
const KEPT_ORBITS: usize = 24;

/// Which way the bot should go as fast as possible.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Objective {
    /// The largest forward mean velocity.
    MaxForwardSpeed,
    /// The largest backward mean velocity.
    MaxBackwardSpeed,
}

impl Objective {
    /// The objective named `max-forward-speed` or `max-backward-speed`.
    pub fn from_token(token: &str) -> Option<Objective> {
        match token {
            "max-forward-speed" => Some(Objective::MaxForwardSpeed),
            "max-backward-speed" => Some(Objective::MaxBackwardSpeed),
            _ => None,
        }
    }

    /// +1 forward, -1 backward: the score of a speed v is `sign() * v`.
    pub fn sign(self) -> f64 {
        match self {
            Objective::MaxForwardSpeed => 1.0,
            Objective::MaxBackwardSpeed => -1.0,
        }
    }
}

/// Where the speed is wanted.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FrequencyTarget {
    /// At one shaker frequency (Hz).
    At(f64),
    /// The worst over a band (Hz), sampled at [`BAND_POINTS`] frequencies.
    Band(f64, f64),
}

impl FrequencyTarget {
    /// The frequencies evaluated.
    pub fn frequencies(self) -> Vec<f64> {
        match self {
            FrequencyTarget::At(f) => vec![f],
            FrequencyTarget::Band(a, b) => (0..BAND_POINTS)
                .map(|i| a + (b - a) * i as f64 / (BAND_POINTS - 1) as f64)
                .collect(),
        }
    }
}

/// What the optimum must keep.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Constraints {
    /// The least n_min of an orbit in contact; `None` allows hopping (the hybrid model's
    /// mean velocity where contact is lost).
    pub contact_margin: Option<f64>,
    /// The largest loaded bristle angle alpha + phi (deg).
    pub max_loaded_angle_deg: f64,
}

impl Default for Constraints {
    fn default() -> Self {
        Constraints {
            contact_margin: Some(DEFAULT_CONTACT_MARGIN),
            max_loaded_angle_deg: DEFAULT_MAX_LOADED_ANGLE_DEG,
        }
    }
}

/// One varied parameter and its range (the unit box's axis).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VariedRange {
    /// The parameter.
    pub parameter: VariedParameter,
    /// Lowest value, in its unit.
    pub from: f64,
    /// Highest value, in its unit.
    pub to: f64,
}

impl VariedRange {
    /// The range of `parameter` from `from` to `to`, checked as a sweep's range is.
    pub fn new(parameter: VariedParameter, from: f64, to: f64) -> Result<Self, OptimizeError> {
        let range = ParameterRange::new(parameter, from.min(to), from.max(to), 2)
            .map_err(OptimizeError::Range)?;
        if parameter.logarithmic() && range.from <= 0.0 {
            return Err(OptimizeError::Range(VaryError::EmptyRange {
                parameter,
                value: range.from,
            }));
        }
        Ok(VariedRange {
            parameter,
            from: range.from,
            to: range.to,
        })
    }

    /// The slider's range of `parameter` (the page's), cut to what a log scale allows.
    pub fn slider(parameter: VariedParameter) -> Result<Self, OptimizeError> {
        let (from, to) = parameter.key().setting().page_range();
        VariedRange::new(parameter, from, to)
    }

    /// The value at unit coordinate `u` (0 at `from`, 1 at `to`; geometric on a log axis).
    pub fn value_at(&self, u: f64) -> f64 {
        match self.parameter.logarithmic() {
            true => self.from * (self.to / self.from).powf(u),
            false => self.from + (self.to - self.from) * u,
        }
    }

    /// `{NAME}` or `{NAME}:{FROM}:{TO}` (a CLI `--vary` item): the slider's range when
    /// none is given.
    pub fn parse(item: &str) -> Result<Self, OptimizeError> {
        let parts: Vec<&str> = item.split(':').collect();
        let unknown = || OptimizeError::UnknownParameter(item.to_string());
        let parameter = VariedParameter::from_flag_name(parts[0].trim()).ok_or_else(unknown)?;
        match parts[..] {
            [_] => VariedRange::slider(parameter),
            [_, from, to] => {
                let number = |t: &str| {
                    t.trim()
                        .parse::<f64>()
                        .map_err(|_| OptimizeError::Malformed(item.to_string()))
                };
                VariedRange::new(parameter, number(from)?, number(to)?)
            }
            _ => Err(OptimizeError::Malformed(item.to_string())),
        }
    }
}

/// What to optimise.
#[derive(Debug, Clone, PartialEq)]
pub struct OptimizeRequest {
    /// Forward or backward.
    pub objective: Objective,
    /// At a frequency or over a band.
    pub frequency: FrequencyTarget,
    /// One to three parameters and their ranges.
    pub vary: Vec<VariedRange>,
    /// Every other setting (and the held amplitude: eta or A).
    pub base: Settings,
    /// What the optimum must keep.
    pub constraints: Constraints,
}

impl OptimizeRequest {
    /// A checked request: one to three distinct parameters, none of them f (the objective
    /// fixes it), the frequencies in range and a band of two distinct ends.
    pub fn new(
        objective: Objective,
        frequency: FrequencyTarget,
        vary: Vec<VariedRange>,
        base: Settings,
        constraints: Constraints,
    ) -> Result<Self, OptimizeError> {
        if vary.is_empty() || vary.len() > 3 {
            return Err(OptimizeError::ParameterCount(vary.len()));
        }
        for (i, v) in vary.iter().enumerate() {
            if v.parameter == VariedParameter::Frequency {
                return Err(OptimizeError::FrequencyVaried);
            }
            if vary[..i].iter().any(|w| w.parameter == v.parameter) {
                return Err(OptimizeError::Repeated(v.parameter));
            }
        }
        for f in frequency.frequencies() {
            crate::model::params::FREQUENCY
                .check(f)
                .map_err(OptimizeError::Frequency)?;
        }
        if let FrequencyTarget::Band(a, b) = frequency {
            if !(b > a) {
                return Err(OptimizeError::Band(a, b));
            }
        }
        if let Some(m) = constraints.contact_margin {
            if !(0.0..1.0).contains(&m) {
                return Err(OptimizeError::Margin(m));
            }
        }
        let angle = constraints.max_loaded_angle_deg;
        if !(angle > 0.0 && angle <= 90.0) {
            return Err(OptimizeError::MaxAngle(angle));
        }
        Ok(OptimizeRequest {
            objective,
            frequency,
            vary,
            base,
            constraints,
        })
    }

    /// The settings at unit coordinates `u` (unchecked).
    pub fn settings_at(&self, u: &[f64]) -> Settings {
        self.vary
            .iter()
            .zip(u)
            .fold(self.base.clone(), |s, (v, &u)| {
                settings_at(&s, v.parameter, v.value_at(u))
            })
    }

    /// Grid points along each axis of the scan.
    pub fn scan_points(&self) -> usize {
        match self.vary.len() {
            1 => 33,
            2 => 17,
            _ => 8,
        }
    }
}

/// Why a point is outside what the optimum may be.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Infeasible {
    /// The settings are impossible (the bristles collapse, eta out of range).
    Invalid,
    /// The loaded bristle angle exceeds the limit.
    LoadedAngle,
    /// The orbit in contact keeps less than the contact margin.
    ContactMargin,
    /// Contact is lost (and hopping is not allowed, or the hybrid model found no motion).
    ContactLost,
    /// The full model has no valid motion here (singular, jamming, beyond the geometry).
    NoMotion,
    /// The solver did not converge.
    NotConverged,
}

/// One evaluated design.
#[derive(Debug, Clone, PartialEq)]
struct Candidate {
    u: Vec<f64>,
    /// The objective: `sign * speed`, worst over the frequencies.
    score: f64,
    /// The signed speed (mm/s) at the worst frequency.
    speed_mm_s: f64,
    worst_freq_hz: f64,
    /// Every frequency's (f, speed mm/s).
    speeds: Vec<(f64, f64)>,
    /// The least n_min over the frequencies (none where hopping).
    n_min: Option<f64>,
    hopping: bool,
}

/// Solves the full model at the points the search asks for, seeding each solve from the
/// nearest orbit solved before at the same frequency.
struct Evaluator<'a> {
    request: &'a OptimizeRequest,
    frequencies: Vec<f64>,
    workspaces: Workspaces,
    effort: Effort,
    kept: Vec<Vec<(Vec<f64>, PeriodicOrbit)>>,
    hopping_state: Vec<Option<State>>,
    orbits_solved: usize,
    /// Solves again at reference effort so far ([`MAX_RETRIES`] at most).
    retries: usize,
    /// The nearest point met that broke each constraint, per reason.
    broken: Vec<(Infeasible, Vec<f64>)>,
}

/// Max-norm distance of two points of the box.
fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

impl<'a> Evaluator<'a> {
    fn new(request: &'a OptimizeRequest, effort: Effort) -> Self {
        let frequencies = request.frequency.frequencies();
        Evaluator {
            kept: vec![Vec::new(); frequencies.len()],
            hopping_state: vec![None; frequencies.len()],
            frequencies,
            request,
            workspaces: Workspaces::new(),
            effort,
            orbits_solved: 0,
            retries: 0,
            broken: Vec::new(),
        }
    }

    /// The design at `u`, or why it is outside the constraints.
    fn evaluate(&mut self, u: &[f64]) -> Result<Candidate, Infeasible> {
        let result = self.evaluate_unrecorded(u);
        if let Err(reason) = result {
            self.broken.push((reason, u.to_vec()));
        }
        result
    }

    fn evaluate_unrecorded(&mut self, u: &[f64]) -> Result<Candidate, Infeasible> {
        let settings = self.request.settings_at(u);
        let bot = settings.validate().map_err(|_| Infeasible::Invalid)?;
        let summary = BotSummary::new(&bot).map_err(|_| Infeasible::Invalid)?;
        if summary.loaded_angle_deg > self.request.constraints.max_loaded_angle_deg {
            return Err(Infeasible::LoadedAngle);
        }
        let sign = self.request.objective.sign();
        let mut speeds = Vec::with_capacity(self.frequencies.len());
        let (mut n_min, mut hopping) = (None::<f64>, false);
        for i in 0..self.frequencies.len() {
            let drive = Drive {
                freq_hz: self.frequencies[i],
                amplitude: settings.amplitude(),
            };
            let report = self.solve(i, u, &bot, &summary, &drive)?;
            let (speed, n) = self.speed_of(i, &report, &bot)?;
            hopping |= n.is_none();
            n_min = match (n_min, n) {
                (Some(a), Some(b)) => Some(a.min(b)),
                (a, b) => a.or(b),
            };
            speeds.push((drive.freq_hz, speed));
        }
        let worst = speeds
            .iter()
            .copied()
            .min_by(|a, b| (sign * a.1).total_cmp(&(sign * b.1)))
            .ok_or(Infeasible::Invalid)?;
        Ok(Candidate {
            u: u.to_vec(),
            score: sign * worst.1,
            speed_mm_s: worst.1,
            worst_freq_hz: worst.0,
            speeds,
            n_min,
            hopping,
        })
    }

    /// The full model's report at frequency `i`, its orbit kept to seed later solves.
    fn solve(
        &mut self,
        i: usize,
        u: &[f64],
        bot: &crate::BotParams,
        summary: &BotSummary,
        drive: &Drive,
    ) -> Result<PointReport, Infeasible> {
        let guess = self.kept[i]
            .iter()
            .min_by(|a, b| distance(&a.0, u).total_cmp(&distance(&b.0, u)))
            .map(|(_, o)| o.clone());
        let effort = self.effort;
        let (mut report, mut orbit) =
            self.solve_from(bot, summary, drive, guess.as_ref(), effort)?;
        // Started from a neighbour's orbit, the solve may follow a family that folds back
        // (or ends) where the orbit the bot settles into from rest (the point's own solve,
        // continued in eta from zero) exists: without it, solved afresh.
        let not_converged = report.full.status == FullStatus::NotConverged;
        if report.full.status != FullStatus::Ok && guess.is_some() && !not_converged {
            (report, orbit) = self.solve_from(bot, summary, drive, None, effort)?;
        }
        // Where the interactive bounds (64 harmonics) do not resolve a sharp orbit, solved
        // afresh as `bristlebot point` solves it (the map retries such cells so too), within
        // a budget of such solves.
        if report.full.status == FullStatus::NotConverged
            && effort != Effort::REFERENCE
            && self.retries < MAX_RETRIES
        {
            self.retries += 1;
            (report, orbit) = self.solve_from(bot, summary, drive, None, RETRY_EFFORT)?;
        }
        if let Some(orbit) = orbit {
            if self.kept[i].len() >= KEPT_ORBITS {
                self.kept[i].remove(0);
            }
            self.kept[i].push((u.to_vec(), orbit));
        }
        Ok(report)
    }

    /// One solve of the full model from `guess` (none: the point's own start) at `effort`.
    fn solve_from(
        &mut self,
        bot: &crate::BotParams,
        summary: &BotSummary,
        drive: &Drive,
        guess: Option<&PeriodicOrbit>,
        effort: Effort,
    ) -> Result<(PointReport, Option<PeriodicOrbit>), Infeasible> {
        let workspaces = &mut self.workspaces;
        self.orbits_solved += 1;
        evaluate_point_with_solver(bot, summary, drive, |g| {
            periodic_orbit_bounded_with(workspaces, g, guess, effort)
        })
        .map_err(|_| Infeasible::Invalid)
    }

    /// The speed (mm/s) of a report and its n_min (`None` for a hopping motion), or why
    /// it does not count.
    fn speed_of(
        &mut self,
        i: usize,
        report: &PointReport,
        bot: &crate::BotParams,
    ) -> Result<(f64, Option<f64>), Infeasible> {
        let margin = self.request.constraints.contact_margin;
        match report.full.status {
            FullStatus::Ok => {
                let n_min = report.full.n_min.unwrap_or(f64::NAN);
                if margin.is_some_and(|m| !(n_min >= m)) {
                    return Err(Infeasible::ContactMargin);
                }
                let v = report.full.mean_velocity_mm_s.ok_or(Infeasible::NoMotion)?;
                Ok((v, Some(n_min)))
            }
            FullStatus::ContactLost if margin.is_none() => {
                let mut hopped = report.clone();
                let state = complete_hopping(&mut hopped, bot, self.hopping_state[i]);
                self.orbits_solved += 1;
                let v = hopped.full.hybrid.regime_mean_velocity_mm_s;
                match (state, v) {
                    (Some(state), Some(v)) => {
                        self.hopping_state[i] = Some(state);
                        Ok((v, None))
                    }
                    _ => Err(Infeasible::ContactLost),
                }
            }
            FullStatus::ContactLost => Err(Infeasible::ContactLost),
            FullStatus::NotConverged => Err(Infeasible::NotConverged),
            FullStatus::Invalid => Err(Infeasible::Invalid),
            _ => Err(Infeasible::NoMotion),
        }
    }
}

/// What the optimiser is doing, for progress reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum OptimizePhase {
    /// Scanning the grid.
    Scanning,
    /// Refining the best local maxima.
    Refining,
    /// Solving the optimum again at reference accuracy.
    Checking,
}

/// One progress report.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct OptimizeProgress {
    /// What the optimiser is doing.
    pub phase: OptimizePhase,
    /// Grid points scanned so far, and of how many.
    pub scanned: usize,
    /// Grid points in the scan.
    pub scan_total: usize,
    /// Local searches finished, of [`OptimizeProgress::local_total`].
    pub refined: usize,
    /// Local searches to run (known once the scan ends).
    pub local_total: usize,
    /// Orbits solved so far.
    pub orbits_solved: usize,
    /// The best signed speed (mm/s) so far, when any point is feasible.
    pub best_speed_mm_s: Option<f64>,
}

/// One optimised parameter.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OptimizedValue {
    /// Its CLI flag without dashes (`stiffness-mnm`).
    pub parameter: String,
    /// Its URL key (`k`).
    pub key: String,
    /// The optimum's value, in its unit.
    pub value: f64,
    /// The range searched.
    pub from: f64,
    /// The range searched.
    pub to: f64,
    /// Its unit.
    pub unit: String,
}

/// A constraint the optimum presses against.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "constraint", rename_all = "snake_case")]
pub enum ActiveConstraint {
    /// A parameter at the low end of its range.
    LowerBound {
        /// The parameter's CLI flag without dashes.
        parameter: String,
        /// The end's value.
        value: f64,
    },
    /// A parameter at the high end of its range.
    UpperBound {
        /// The parameter's CLI flag without dashes.
        parameter: String,
        /// The end's value.
        value: f64,
    },
    /// Slightly beyond, the orbit keeps less than the contact margin.
    ContactMargin {
        /// The margin.
        n_min: f64,
    },
    /// Slightly beyond, contact is lost.
    ContactLost,
    /// Slightly beyond, the loaded bristle angle exceeds the limit.
    LoadedAngle {
        /// The limit (deg).
        limit_deg: f64,
    },
    /// Slightly beyond, the bristles collapse or the settings leave their ranges.
    Invalid,
    /// Slightly beyond, the full model has no valid motion.
    NoMotion,
    /// Slightly beyond, the solver does not converge (an orbit too sharp for its bounds).
    NotConverged,
}

impl ActiveConstraint {
    /// The constraint in words.
    pub fn text(&self) -> String {
        match self {
            ActiveConstraint::LowerBound { parameter, value } => {
                format!("{parameter} at the low end of its range ({value})")
            }
            ActiveConstraint::UpperBound { parameter, value } => {
                format!("{parameter} at the high end of its range ({value})")
            }
            ActiveConstraint::ContactMargin { n_min } => {
                format!("the contact margin: n_min would fall below {n_min}")
            }
            ActiveConstraint::ContactLost => "contact: the bot would start to hop".into(),
            ActiveConstraint::LoadedAngle { limit_deg } => {
                format!("the loaded bristle angle would pass {limit_deg} deg")
            }
            ActiveConstraint::Invalid => "the bristles would collapse".into(),
            ActiveConstraint::NoMotion => "the full model would have no valid motion".into(),
            ActiveConstraint::NotConverged => {
                "the solver would not converge (the orbit grows too sharp)".into()
            }
        }
    }
}

/// The best grid point of the scan.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScanSummary {
    /// Grid points scanned.
    pub points: usize,
    /// Of them, those within the constraints.
    pub feasible: usize,
    /// The best one's signed speed (mm/s).
    pub best_speed_mm_s: f64,
    /// The best one's values, in the order of `vary`.
    pub best_values: Vec<f64>,
}

/// The optimiser's answer.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Optimum {
    /// The objective.
    pub objective: Objective,
    /// The optimum's values.
    pub values: Vec<OptimizedValue>,
    /// Its signed mean velocity (mm/s) at the frequency (band: at the worst frequency),
    /// solved again at reference accuracy.
    pub speed_mm_s: f64,
    /// The frequency of `speed_mm_s` (Hz).
    pub worst_freq_hz: f64,
    /// Each evaluated frequency's (Hz, mm/s), reference accuracy.
    pub speeds: Vec<(f64, f64)>,
    /// The least n_min over the frequencies, when in contact at all.
    pub n_min: Option<f64>,
    /// Whether the optimum hops at some frequency (allowed by the request).
    pub hopping: bool,
    /// Its loaded bristle angle alpha + phi (deg).
    pub loaded_angle_deg: f64,
    /// Its eps = M g L sin(alpha) / k.
    pub epsilon: f64,
    /// The constraints it presses against.
    pub active_constraints: Vec<ActiveConstraint>,
    /// Orbits solved (scan, refinement and the final check).
    pub orbits_solved: usize,
    /// Local searches run.
    pub local_searches: usize,
    /// The scan's best point, for comparison.
    pub scan: ScanSummary,
    /// What the answer means, in one plain sentence.
    pub text: String,
    /// Caveats: no design in the ranges moves the wanted way; the fresh check refused it.
    pub warnings: Vec<String>,
}

/// The optimum's values as the page writes them: `k = 17.51 mN·m, α = 28.53 deg`.
fn values_text(values: &[OptimizedValue], vary: &[VariedRange]) -> String {
    values
        .iter()
        .zip(vary)
        .map(|(v, r)| {
            let setting = r.parameter.key().setting();
            let value = crate::format::significant(v.value, 4);
            match setting.unit_sign {
                "" => format!("{} = {value}", setting.symbol),
                "°" => format!("{} = {value}°", setting.symbol),
                unit => format!("{} = {value} {unit}", setting.symbol),
            }
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// Where the speed is wanted, in words: "at 50 Hz", "over 40-60 Hz (its slowest point)".
fn frequency_text(target: FrequencyTarget) -> String {
    let hz = |f: f64| {
        let text = crate::format::significant(f, 4);
        match text.contains('.') {
            true => text.trim_end_matches('0').trim_end_matches('.').to_string(),
            false => text,
        }
    };
    match target {
        FrequencyTarget::At(f) => format!("at {} Hz", hz(f)),
        FrequencyTarget::Band(a, b) => {
            format!("over {}-{} Hz (at its slowest frequency)", hz(a), hz(b))
        }
    }
}

/// Maximise the request's objective; `observe` hears of every orbit solved.
pub fn optimize(
    request: &OptimizeRequest,
    observe: &mut dyn FnMut(OptimizeProgress),
) -> Result<Optimum, OptimizeError> {
    let mut evaluator = Evaluator::new(request, Effort::INTERACTIVE);
    let n = request.scan_points();
    let d = request.vary.len();
    let total = n.pow(d as u32);
    let mut progress = OptimizeProgress {
        phase: OptimizePhase::Scanning,
        scanned: 0,
        scan_total: total,
        refined: 0,
        local_total: 0,
        orbits_solved: 0,
        best_speed_mm_s: None,
    };
    let scan = scan(&mut evaluator, n, d, &mut progress, observe);
    let feasible = scan.iter().flatten().count();
    let best_scanned = best_of(scan.iter().flatten())
        .cloned()
        .ok_or_else(|| OptimizeError::NoFeasiblePoint(reasons(&evaluator.broken)))?;
    let starts = local_maxima(&scan, n, d);
    progress.phase = OptimizePhase::Refining;
    progress.local_total = starts.len();
    let mut best = best_scanned.clone();
    for start in &starts {
        let found = refine(
            &mut evaluator,
            start,
            1.0 / (n - 1) as f64,
            &mut progress,
            observe,
        );
        if found.as_ref().is_some_and(|c| c.score > best.score) {
            best = found.unwrap_or(best);
        }
        progress.refined += 1;
    }
    progress.phase = OptimizePhase::Checking;
    observe(progress);
    let scan_summary = ScanSummary {
        points: total,
        feasible,
        best_speed_mm_s: best_scanned.speed_mm_s,
        best_values: values_at(request, &best_scanned.u),
    };
    finish(request, evaluator, best, starts.len(), scan_summary)
}

/// The best candidate (largest score).
fn best_of<'c>(candidates: impl Iterator<Item = &'c Candidate>) -> Option<&'c Candidate> {
    candidates.max_by(|a, b| a.score.total_cmp(&b.score))
}

/// The parameters' values at `u`.
fn values_at(request: &OptimizeRequest, u: &[f64]) -> Vec<f64> {
    request
        .vary
        .iter()
        .zip(u)
        .map(|(v, &u)| v.value_at(u))
        .collect()
}

/// The grid index `k` (0..n^d) as coordinates, in a snake order: each axis runs back on
/// every other pass of the axes above it, so consecutive indices are grid neighbours.
fn snake(k: usize, n: usize, d: usize) -> Vec<usize> {
    let digits = grid_coords(k, n, d);
    // Reverse an axis when the sum of the digits of the axes above it is odd.
    let mut out = digits.clone();
    for i in 0..d {
        let above: usize = digits[i + 1..].iter().sum();
        if above % 2 == 1 {
            out[i] = n - 1 - digits[i];
        }
    }
    out
}

/// The linear index of grid coordinates.
fn index_of(c: &[usize], n: usize) -> usize {
    c.iter().rev().fold(0, |acc, &i| acc * n + i)
}

/// Every grid point, in snake order; `None` where outside the constraints.
fn scan(
    evaluator: &mut Evaluator,
    n: usize,
    d: usize,
    progress: &mut OptimizeProgress,
    observe: &mut dyn FnMut(OptimizeProgress),
) -> Vec<Option<Candidate>> {
    let total = n.pow(d as u32);
    let mut cells = vec![None; total];
    for k in 0..total {
        let c = snake(k, n, d);
        let u: Vec<f64> = c.iter().map(|&i| i as f64 / (n - 1) as f64).collect();
        let found = evaluator.evaluate(&u).ok();
        if let Some(f) = &found {
            if progress.best_speed_mm_s.is_none() || f.score > evaluator.score_of(progress) {
                progress.best_speed_mm_s = Some(f.speed_mm_s);
            }
        }
        cells[index_of(&c, n)] = found;
        progress.scanned = k + 1;
        progress.orbits_solved = evaluator.orbits_solved;
        observe(*progress);
    }
    cells
}

impl Evaluator<'_> {
    /// The score of the best speed a progress report holds.
    fn score_of(&self, progress: &OptimizeProgress) -> f64 {
        progress
            .best_speed_mm_s
            .map_or(f64::NEG_INFINITY, |v| self.request.objective.sign() * v)
    }
}

/// The scan's local maxima (no feasible axis neighbour scores higher), best first, at
/// most [`LOCAL_SEARCHES`].
fn local_maxima(cells: &[Option<Candidate>], n: usize, d: usize) -> Vec<Candidate> {
    let mut maxima: Vec<&Candidate> = Vec::new();
    for k in 0..cells.len() {
        let Some(c) = &cells[k] else { continue };
        let coords = grid_coords(k, n, d);
        let beaten = (0..d).any(|axis| {
            [-1i64, 1].iter().any(|&step| {
                let j = coords[axis] as i64 + step;
                if j < 0 || j >= n as i64 {
                    return false;
                }
                let mut other = coords.clone();
                other[axis] = j as usize;
                cells[index_of(&other, n)]
                    .as_ref()
                    .is_some_and(|o| o.score > c.score)
            })
        });
        if !beaten {
            maxima.push(c);
        }
    }
    maxima.sort_by(|a, b| b.score.total_cmp(&a.score));
    maxima.into_iter().take(LOCAL_SEARCHES).cloned().collect()
}

/// The grid coordinates of linear index `k` ([`index_of`]'s inverse).
fn grid_coords(k: usize, n: usize, d: usize) -> Vec<usize> {
    let mut rest = k;
    (0..d)
        .map(|_| {
            let i = rest % n;
            rest /= n;
            i
        })
        .collect()
}

/// A Nelder–Mead search from `start`, its first simplex one grid step wide.
fn refine(
    evaluator: &mut Evaluator,
    start: &Candidate,
    step: f64,
    progress: &mut OptimizeProgress,
    observe: &mut dyn FnMut(OptimizeProgress),
) -> Option<Candidate> {
    let d = start.u.len();
    let mut best: Option<Candidate> = None;
    let mut objective = |u: &[f64]| {
        let found = evaluator.evaluate(u);
        let score = found.as_ref().map_or(f64::NEG_INFINITY, |c| c.score);
        if let Ok(c) = found {
            if best.as_ref().is_none_or(|b| c.score > b.score) {
                best = Some(c);
            }
        }
        progress.orbits_solved = evaluator.orbits_solved;
        if let Some(b) = &best {
            if evaluator.score_of(progress) < b.score {
                progress.best_speed_mm_s = Some(b.speed_mm_s);
            }
        }
        observe(*progress);
        -score
    };
    let stopping = Stopping {
        size: SIMPLEX_SIZE,
        max_evaluations: 30 + 30 * d,
    };
    // Restarted from its own answer with a fresh simplex until a restart gains nothing:
    // a simplex that slides along a curved barrier can stop short of the optimum, and a
    // fresh one sets off along the direction it had lost.
    let mut from = start.u.clone();
    let mut last = f64::INFINITY;
    for _ in 0..=RESTARTS {
        let m = minimize(&mut objective, &from, step, stopping);
        if !(m.value < last - RESTART_GAIN * m.value.abs()) {
            break;
        }
        last = m.value;
        from = m.x;
    }
    best
}

/// The optimum solved again at reference accuracy, with its caveats and active
/// constraints.
fn finish(
    request: &OptimizeRequest,
    evaluator: Evaluator,
    best: Candidate,
    local_searches: usize,
    scan: ScanSummary,
) -> Result<Optimum, OptimizeError> {
    // Solved afresh, as `bristlebot point` solves it; a point the interactive solve
    // accepted and the fresh reference solve refuses (rare: at a constraint's edge) keeps
    // the interactive figures.
    let mut check = Evaluator::new(request, Effort::REFERENCE);
    check.hopping_state = evaluator.hopping_state.clone();
    let fresh = check.evaluate_unrecorded(&best.u);
    let fresh_refused = fresh.is_err();
    let checked = fresh.unwrap_or(best.clone());
    let settings = request.settings_at(&best.u);
    let bot = settings.validate().map_err(OptimizeError::Invalid)?;
    let summary = BotSummary::new(&bot).map_err(OptimizeError::Invalid)?;
    let active = active_constraints(request, &evaluator.broken, &best.u);
    let values: Vec<OptimizedValue> = request
        .vary
        .iter()
        .zip(&best.u)
        .map(|(v, &u)| OptimizedValue {
            parameter: v.parameter.flag_name().to_string(),
            key: v.parameter.url_key().to_string(),
            value: v.value_at(u),
            from: v.from,
            to: v.to,
            unit: v.parameter.unit().to_string(),
        })
        .collect();
    let way = match request.objective {
        Objective::MaxForwardSpeed => "forward",
        Objective::MaxBackwardSpeed => "backward",
    };
    let mut warnings = Vec::new();
    if !(checked.score > 0.0) {
        warnings.push(format!(
            "no design in these ranges goes {way} {}: the best one found stands still or goes the other way",
            frequency_text(request.frequency)
        ));
    }
    if fresh_refused {
        warnings.push(
            "solved afresh, the full model does not confirm this design (it sits at the edge of a constraint): the figures are those of the search".into(),
        );
    }
    let text = format!(
        "Fastest {way} {}: {} mm/s with {}",
        frequency_text(request.frequency),
        crate::format::significant(checked.speed_mm_s.abs(), 4),
        values_text(&values, &request.vary)
    );
    Ok(Optimum {
        objective: request.objective,
        values,
        text,
        warnings,
        speed_mm_s: checked.speed_mm_s,
        worst_freq_hz: checked.worst_freq_hz,
        speeds: checked.speeds,
        n_min: checked.n_min,
        hopping: checked.hopping,
        loaded_angle_deg: summary.loaded_angle_deg,
        epsilon: summary.epsilon,
        active_constraints: active,
        orbits_solved: evaluator.orbits_solved + check.orbits_solved,
        local_searches,
        scan,
    })
}

/// The constraints active at `u`: ranges' ends within [`ACTIVE_DISTANCE`], and each kind
/// of broken constraint met that close.
fn active_constraints(
    request: &OptimizeRequest,
    broken: &[(Infeasible, Vec<f64>)],
    u: &[f64],
) -> Vec<ActiveConstraint> {
    let mut active = Vec::new();
    for (v, &ui) in request.vary.iter().zip(u) {
        let parameter = v.parameter.flag_name().to_string();
        if ui <= ACTIVE_DISTANCE {
            active.push(ActiveConstraint::LowerBound {
                parameter,
                value: v.from,
            });
        } else if ui >= 1.0 - ACTIVE_DISTANCE {
            active.push(ActiveConstraint::UpperBound {
                parameter,
                value: v.to,
            });
        }
    }
    let mut near: Vec<Infeasible> = Vec::new();
    for (reason, at) in broken {
        if distance(at, u) <= ACTIVE_DISTANCE && !near.contains(reason) {
            near.push(*reason);
        }
    }
    for reason in near {
        let c = match reason {
            Infeasible::ContactMargin => ActiveConstraint::ContactMargin {
                n_min: request.constraints.contact_margin.unwrap_or(0.0),
            },
            Infeasible::ContactLost => ActiveConstraint::ContactLost,
            Infeasible::LoadedAngle => ActiveConstraint::LoadedAngle {
                limit_deg: request.constraints.max_loaded_angle_deg,
            },
            Infeasible::Invalid => ActiveConstraint::Invalid,
            Infeasible::NoMotion => ActiveConstraint::NoMotion,
            Infeasible::NotConverged => ActiveConstraint::NotConverged,
        };
        if !active.contains(&c) {
            active.push(c);
        }
    }
    active
}

/// How many points broke each constraint.
fn reasons(broken: &[(Infeasible, Vec<f64>)]) -> Vec<(Infeasible, usize)> {
    let mut counts: Vec<(Infeasible, usize)> = Vec::new();
    for (reason, _) in broken {
        match counts.iter_mut().find(|(r, _)| r == reason) {
            Some(c) => c.1 += 1,
            None => counts.push((*reason, 1)),
        }
    }
    counts
}

/// An optimisation that cannot be made.
#[derive(Debug, Clone, PartialEq)]
pub enum OptimizeError {
    /// Not one to three parameters.
    ParameterCount(usize),
    /// f among the varied parameters.
    FrequencyVaried,
    /// A parameter given twice.
    Repeated(VariedParameter),
    /// A `--vary` item naming no parameter.
    UnknownParameter(String),
    /// A `--vary` item that is not `NAME` or `NAME:FROM:TO`.
    Malformed(String),
    /// A range that is unusable.
    Range(VaryError),
    /// A frequency out of range.
    Frequency(crate::error::ParamError),
    /// A band whose ends are not increasing.
    Band(f64, f64),
    /// A contact margin outside [0, 1).
    Margin(f64),
    /// A bristle-angle limit outside (0, 90].
    MaxAngle(f64),
    /// The optimum's settings are invalid (cannot happen: it was evaluated).
    Invalid(crate::error::ParamError),
    /// No scanned point keeps the constraints; how many broke each.
    NoFeasiblePoint(Vec<(Infeasible, usize)>),
}

impl fmt::Display for OptimizeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            OptimizeError::ParameterCount(n) => write!(
                f,
                "--vary: give one to three parameters to vary (got {n})"
            ),
            OptimizeError::FrequencyVaried => write!(
                f,
                "--vary: the frequency is fixed by the objective (--at-freq-hz or --band-hz); vary other parameters"
            ),
            OptimizeError::Repeated(p) => write!(f, "--vary: {} is given twice", p.flag_name()),
            OptimizeError::UnknownParameter(given) => write!(
                f,
                "--vary: '{given}' names no parameter; use stiffness-mnm, alpha-deg, length-mm, mass-g, mu, eta or friction-limit"
            ),
            OptimizeError::Malformed(given) => write!(
                f,
                "--vary: '{given}' should be NAME or NAME:FROM:TO (e.g. stiffness-mnm:5:30)"
            ),
            OptimizeError::Range(e) => write!(f, "--vary: {e}"),
            OptimizeError::Frequency(e) => write!(f, "the objective's frequency: {e}"),
            OptimizeError::Band(a, b) => write!(
                f,
                "--band-hz: the band {a}:{b} Hz must go from a lower to a higher frequency"
            ),
            OptimizeError::Margin(m) => write!(
                f,
                "--min-n: the contact margin {m} must be at least 0 and below 1"
            ),
            OptimizeError::MaxAngle(a) => write!(
                f,
                "--max-loaded-angle-deg: {a} must be above 0 and at most 90"
            ),
            OptimizeError::Invalid(e) => write!(f, "the optimum is invalid: {e}"),
            OptimizeError::NoFeasiblePoint(counts) => {
                write!(f, "no design in the ranges keeps the constraints")?;
                let parts: Vec<String> = counts
                    .iter()
                    .map(|(r, n)| format!("{n} {}", infeasible_words(*r)))
                    .collect();
                if !parts.is_empty() {
                    write!(f, " (of the points tried: {})", parts.join(", "))?;
                }
                Ok(())
            }
        }
    }
}

/// What a kind of infeasible point is, in words (plural).
fn infeasible_words(reason: Infeasible) -> &'static str {
    match reason {
        Infeasible::Invalid => "impossible (the bristles collapse)",
        Infeasible::LoadedAngle => "with bristles too flat",
        Infeasible::ContactMargin => "below the contact margin",
        Infeasible::ContactLost => "losing contact",
        Infeasible::NoMotion => "without a valid motion",
        Infeasible::NotConverged => "not converged",
    }
}

impl std::error::Error for OptimizeError {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_snake_order_visits_every_cell_once_through_neighbours() {
        for (n, d) in [(5usize, 1usize), (4, 2), (3, 3)] {
            let total = n.pow(d as u32);
            let mut seen = vec![false; total];
            let mut last: Option<Vec<usize>> = None;
            for k in 0..total {
                let c = snake(k, n, d);
                let i = index_of(&c, n);
                assert!(!seen[i]);
                seen[i] = true;
                assert_eq!(grid_coords(i, n, d), c);
                if let Some(l) = &last {
                    let steps: usize = l.iter().zip(&c).map(|(a, b)| a.abs_diff(*b)).sum();
                    assert_eq!(steps, 1, "{l:?} -> {c:?}");
                }
                last = Some(c);
            }
        }
    }

    #[test]
    fn bad_requests_name_what_is_wrong() {
        let k = VariedRange::slider(VariedParameter::Stiffness).unwrap();
        let new = |vary: Vec<VariedRange>, f| {
            OptimizeRequest::new(
                Objective::MaxBackwardSpeed,
                f,
                vary,
                Settings::default(),
                Constraints::default(),
            )
        };
        assert_eq!(
            new(vec![], FrequencyTarget::At(50.0)).unwrap_err(),
            OptimizeError::ParameterCount(0)
        );
        assert_eq!(
            new(vec![k, k], FrequencyTarget::At(50.0)).unwrap_err(),
            OptimizeError::Repeated(VariedParameter::Stiffness)
        );
        let f = VariedRange::slider(VariedParameter::Frequency).unwrap();
        assert_eq!(
            new(vec![f], FrequencyTarget::At(50.0)).unwrap_err(),
            OptimizeError::FrequencyVaried
        );
        let band = new(vec![k], FrequencyTarget::Band(60.0, 40.0)).unwrap_err();
        assert!(band.to_string().contains("60:40"), "{band}");
        let e = VariedRange::parse("stiffness-mnm:0:30").unwrap_err();
        assert!(e.to_string().contains("stiffness"), "{e}");
        assert!(VariedRange::parse("wobble").is_err());
        assert!(VariedRange::parse("alpha-deg:10").is_err());
    }

    #[test]
    fn a_log_axis_is_geometric() {
        let k = VariedRange::new(VariedParameter::Stiffness, 0.5, 50.0).unwrap();
        assert!((k.value_at(0.5) - 5.0).abs() < 1e-12);
        let a = VariedRange::new(VariedParameter::Angle, 10.0, 70.0).unwrap();
        assert!((a.value_at(0.5) - 40.0).abs() < 1e-12);
    }
}
