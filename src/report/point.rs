//! All three models at one operating point, as one serialisable report.

use crate::error::{ParamError, SolveError};
use crate::model::asymptotic::{inversion_frequency, w_star};
use crate::model::groups::{velocity_scale_mm_s, Groups};
use crate::model::loaded::{inversion_frequency_loaded, loaded_equilibrium, w_star_loaded};
use crate::model::params::{BotParams, Drive};
use crate::orbit::collocation::{periodic_orbit_bounded, Effort, PeriodicOrbit};
use crate::report::regime::HybridReport;
use serde::Serialize;
use std::fmt;

/// What became of the full model at one point. Serialised (CLI JSON, CSV, the page's
/// `data-state`) as `ok`, `contact_lost`, `force_balance_singular`, `jamming`,
/// `bristle_reaches_shaker`, `not_converged` or `invalid`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FullStatus {
    /// A periodic orbit in permanent contact was found.
    Ok,
    /// The orbit loses contact (n <= 0): the model does not apply.
    ContactLost,
    /// The force balance at the bristle tip becomes singular (the denominator
    /// S - xi u C of n reaches 0, the normal force grows without bound) on the way to
    /// these settings while the bot is still in contact: beyond the model's reach.
    ForceBalanceSingular,
    /// With the friction limit mu_s, the force balance becomes singular where the jamming
    /// condition mu_s >= tan(alpha + phi) holds on the orbit: the bristles wedge against
    /// the shaker ([`SolveError::Jamming`]).
    Jamming,
    /// The orbit's bristle angle alpha + phi reaches 90 deg: the body would reach the
    /// shaker, outside the model's geometry (which needs the attachment point above the
    /// tips). Not a motion.
    BristleReachesShaker,
    /// Newton's method did not converge.
    NotConverged,
    /// The inputs were invalid.
    Invalid,
}

impl FullStatus {
    /// The serialised token, e.g. "contact_lost".
    pub fn as_str(self) -> &'static str {
        match self {
            FullStatus::Ok => "ok",
            FullStatus::ContactLost => "contact_lost",
            FullStatus::ForceBalanceSingular => "force_balance_singular",
            FullStatus::Jamming => "jamming",
            FullStatus::BristleReachesShaker => "bristle_reaches_shaker",
            FullStatus::NotConverged => "not_converged",
            FullStatus::Invalid => "invalid",
        }
    }
}

impl fmt::Display for FullStatus {
    /// The serialised token (as in the CSV's status column).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// How n_min was obtained. Serialised as `collocation` or `shooting`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum NMinMethod {
    /// From the Fourier-collocation orbit.
    Collocation,
    /// From RK4 shooting (see [`shooting_n_min`]).
    Shooting,
}

/// Outcome of the full nonlinear model at one point. `mean_w` and `mean_velocity_mm_s` are
/// `None` unless the orbit stays in contact; `n_min` is the orbit's minimum of n when an
/// orbit was found (it may be <= 0: that is what "contact lost" means).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FullModel {
    /// What became of the full model.
    pub status: FullStatus,
    /// The orbit's mean velocity `<w>` (normalised), when in contact.
    pub mean_w: Option<f64>,
    /// The mean velocity in mm/s, when in contact.
    pub mean_velocity_mm_s: Option<f64>,
    /// The orbit's smallest normal force n = N/(M g), when an orbit was found.
    pub n_min: Option<f64>,
    /// True when the orbit stays in contact.
    pub contact: bool,
    /// Newton's final residual, when known.
    pub residual: Option<f64>,
    /// Newton iterations used.
    pub iterations: usize,
    /// Fourier harmonics used.
    pub harmonics: usize,
    /// How n_min was obtained: collocation, shooting (RK4, for orbits past contact
    /// loss that collocation does not resolve; see [`shooting_n_min`]) or none.
    pub n_min_method: Option<NMinMethod>,
    /// Human-readable explanation when status is not "ok", or how an "ok" orbit was
    /// found when it was not by collocation (the fallback by integration).
    pub message: Option<String>,
    /// The hybrid model's regime (contact, hopping, irregular) with its mean velocity and
    /// flight fraction, serialised flat into `full` ([`HybridReport`]).
    #[serde(flatten)]
    pub hybrid: HybridReport,
}

/// Whether a bristle angle alpha + phi (rad) is outside the model's geometry: at 90 deg
/// or more the attachment point is no longer above the tips (the body would reach the
/// shaker).
pub fn reaches_shaker(angle: f64) -> bool {
    !(angle < std::f64::consts::FRAC_PI_2)
}

/// The message of a report whose orbit in contact reaches the shaker (`angle`, rad).
pub fn reaches_shaker_message(angle: f64, how: &str) -> String {
    format!(
        "the bristle angle alpha + phi reaches {:.1} deg (at least 90) on the orbit in contact \
         {how}: the body would reach the shaker, outside the model's geometry (it needs the \
         attachment point above the tips), so this is not a motion",
        angle.to_degrees()
    )
}

impl FullModel {
    /// The report of an orbit in contact whose bristle angle reaches `angle` >= 90 deg
    /// ([`reaches_shaker`]): status `bristle_reaches_shaker`, no mean velocity, the
    /// orbit's n_min and solver figures kept, `how` (how it was found) in the message.
    pub fn reaching_shaker(
        angle: f64,
        n_min: f64,
        residual: f64,
        iterations: usize,
        harmonics: usize,
        method: NMinMethod,
        how: &str,
    ) -> Self {
        FullModel {
            status: FullStatus::BristleReachesShaker,
            mean_w: None,
            mean_velocity_mm_s: None,
            n_min: Some(n_min),
            contact: false,
            residual: Some(residual),
            iterations,
            harmonics,
            n_min_method: Some(method),
            message: Some(reaches_shaker_message(angle, how)),
            hybrid: HybridReport::default(),
        }
    }

    /// Summarise a solver outcome; `velocity_scale` converts w to mm/s. An orbit whose
    /// bristle angle reaches 90 deg anywhere ([`PeriodicOrbit::largest_bristle_angle`]) is
    /// `bristle_reaches_shaker`, not a motion.
    pub fn from_result(result: &Result<PeriodicOrbit, SolveError>, velocity_scale: f64) -> Self {
        match result {
            Ok(o) if reaches_shaker(o.largest_bristle_angle()) => FullModel::reaching_shaker(
                o.largest_bristle_angle(),
                o.n_min,
                o.residual,
                o.iterations,
                o.harmonics,
                NMinMethod::Collocation,
                "found by collocation",
            ),
            Ok(o) => FullModel {
                status: FullStatus::Ok,
                mean_w: Some(o.mean_w),
                mean_velocity_mm_s: Some(o.mean_w * velocity_scale),
                n_min: Some(o.n_min),
                contact: true,
                residual: Some(o.residual),
                iterations: o.iterations,
                harmonics: o.harmonics,
                n_min_method: Some(NMinMethod::Collocation),
                message: None,
                hybrid: HybridReport::of_contact_orbit(Some(o.mean_w), velocity_scale),
            },
            Err(e) => {
                let (status, n_min, iterations, harmonics, residual) = error_summary(e);
                FullModel {
                    status,
                    mean_w: None,
                    mean_velocity_mm_s: None,
                    n_min,
                    contact: false,
                    residual,
                    iterations,
                    harmonics,
                    n_min_method: n_min.map(|_| NMinMethod::Collocation),
                    message: Some(e.to_string()),
                    hybrid: HybridReport::default(),
                }
            }
        }
    }
}

/// What a solver error says for the report: its status, n_min, Newton iterations,
/// harmonics and final residual, where the error knows them.
fn error_summary(e: &SolveError) -> (FullStatus, Option<f64>, usize, usize, Option<f64>) {
    match e {
        SolveError::ContactLost { n_min, .. } => (FullStatus::ContactLost, *n_min, 0, 0, None),
        SolveError::NotConverged {
            residual,
            iterations,
            harmonics,
        } => (
            FullStatus::NotConverged,
            None,
            *iterations,
            *harmonics,
            residual.is_finite().then_some(*residual),
        ),
        SolveError::ForceBalanceSingular { .. } => {
            (FullStatus::ForceBalanceSingular, None, 0, 0, None)
        }
        SolveError::Jamming { .. } => (FullStatus::Jamming, None, 0, 0, None),
        SolveError::Param(_) => (FullStatus::Invalid, None, 0, 0, None),
        SolveError::IterationBudgetExhausted {
            iterations,
            harmonics,
            ..
        }
        | SolveError::ContinuationStalled {
            iterations,
            harmonics,
            ..
        }
        | SolveError::HarmonicsExhausted {
            iterations,
            harmonics,
            ..
        }
        | SolveError::WorkBudgetExhausted {
            iterations,
            harmonics,
            ..
        } => (
            FullStatus::NotConverged,
            None,
            *iterations,
            *harmonics,
            None,
        ),
        SolveError::NoStartingGuess { .. }
        | SolveError::SingularNewtonMatrix { .. }
        | SolveError::LeftDomain { .. }
        | SolveError::ContactLimitNotBracketed { .. } => {
            (FullStatus::NotConverged, None, 0, 0, None)
        }
    }
}

/// RK4 steps per period for [`shooting_n_min`]: the step is then 3e-4 in tau, and RK4's
/// error (h⁴) is far below the 1e-4 to which n_min is reported.
pub const SHOOTING_STEPS: usize = 20_000;

/// n_min of an orbit past contact loss, by RK4 shooting ([`crate::orbit::shooting`]). Past contact
/// loss the orbit sharpens and Fourier collocation would need many harmonics to resolve
/// it; the model no longer applies there, so this is only a diagnostic (how far n goes
/// below zero). Costs tens of milliseconds natively; `None` if shooting does not converge.
pub fn shooting_n_min(g: &Groups) -> Option<f64> {
    crate::orbit::shooting::periodic_orbit_shooting_continued(g, SHOOTING_STEPS)
        .ok()
        .map(|s| s.n_min)
}

/// Fill in a missing n_min of a contact-lost report by shooting (CLI point reports).
pub fn complete_contact_lost_n_min(report: &mut PointReport, bot: &BotParams) {
    if report.full.status == FullStatus::ContactLost && report.full.n_min.is_none() {
        let g = Groups::new(bot, report.f_hz, report.eta);
        if let Some(n_min) = shooting_n_min(&g) {
            report.full.n_min = Some(n_min);
            report.full.n_min_method = Some(NMinMethod::Shooting);
        }
    }
}

/// Quantities that depend on the bot only, not on the drive.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BotSummary {
    /// Paper's inversion frequency (Hz) (eq. "inver").
    pub f_inv_hz: f64,
    /// Loaded-equilibrium inversion frequency (Hz).
    pub f_inv_loaded_hz: f64,
    /// Loaded bristle angle alpha_e = alpha + phi_e (deg).
    pub loaded_angle_deg: f64,
    /// eps = M g L sin(alpha) / k.
    pub epsilon: f64,
}

impl BotSummary {
    pub fn new(bot: &BotParams) -> Result<Self, ParamError> {
        bot.validate()?;
        let eq = loaded_equilibrium(bot)?;
        Ok(BotSummary {
            f_inv_hz: inversion_frequency(bot),
            f_inv_loaded_hz: inversion_frequency_loaded(bot)?,
            loaded_angle_deg: eq.alpha_e.to_degrees(),
            epsilon: Groups::new(bot, 1.0, 0.0).epsilon,
        })
    }
}

/// Everything known at one operating point: groups, the paper's and the loaded
/// linearisation's mean velocities, and the full model.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PointReport {
    pub f_hz: f64,
    pub eta: f64,
    pub amplitude_mm: f64,
    pub epsilon: f64,
    pub xi: f64,
    pub lambda: f64,
    pub gamma: f64,
    pub f_inv_hz: f64,
    pub f_inv_loaded_hz: f64,
    pub loaded_angle_deg: f64,
    /// Paper's w* (eq. "meanv"); `<w>` ~ eta² w* as eps -> 0.
    pub w_star: f64,
    /// Loaded linearisation's w*_loaded; `<w>` ~ eta² w*_loaded at finite eps.
    pub w_star_loaded: f64,
    /// eta² w* in mm/s: the paper's prediction of the mean speed.
    pub w_star_velocity_mm_s: f64,
    /// eta² w*_loaded in mm/s.
    pub w_star_loaded_velocity_mm_s: f64,
    pub full: FullModel,
}

/// Evaluate all three models at one point. `guess` seeds the full model's Newton method
/// (a neighbouring orbit in a sweep). Returns the report and the orbit, if one in contact
/// was found.
pub fn evaluate_point(
    bot: &BotParams,
    drive: &Drive,
    guess: Option<&PeriodicOrbit>,
) -> Result<(PointReport, Option<PeriodicOrbit>), ParamError> {
    let summary = BotSummary::new(bot)?;
    evaluate_point_with(bot, &summary, drive, guess)
}

/// As [`evaluate_point`], with the bot's summary already computed (sweeps).
pub fn evaluate_point_with(
    bot: &BotParams,
    summary: &BotSummary,
    drive: &Drive,
    guess: Option<&PeriodicOrbit>,
) -> Result<(PointReport, Option<PeriodicOrbit>), ParamError> {
    evaluate_point_with_effort(bot, summary, drive, guess, Effort::REFERENCE)
}

/// As [`evaluate_point_with`], with the full model's effort chosen (see [`Effort`]).
pub fn evaluate_point_with_effort(
    bot: &BotParams,
    summary: &BotSummary,
    drive: &Drive,
    guess: Option<&PeriodicOrbit>,
    effort: Effort,
) -> Result<(PointReport, Option<PeriodicOrbit>), ParamError> {
    evaluate_point_with_solver(bot, summary, drive, |g| {
        periodic_orbit_bounded(g, guess, effort)
    })
}

/// As [`evaluate_point_with_effort`], with the full model's orbit found by `solve` from
/// the point's groups: a sweep solves it with its own workspaces and predictor
/// ([`crate::report::sweep::SweepJob`]).
pub fn evaluate_point_with_solver(
    bot: &BotParams,
    summary: &BotSummary,
    drive: &Drive,
    solve: impl FnOnce(&Groups) -> Result<PeriodicOrbit, SolveError>,
) -> Result<(PointReport, Option<PeriodicOrbit>), ParamError> {
    let mut orbit = None;
    let report = point_report(bot, summary, drive, |g, scale| {
        let result = solve(g);
        let full = FullModel::from_result(&result, scale);
        // An orbit outside the geometry is no orbit in contact of the model: not returned
        // (nor drawn, nor continued from).
        orbit = result.ok().filter(|_| full.status == FullStatus::Ok);
        full
    })?;
    Ok((report, orbit))
}

/// The report of one point: the groups, the closed forms w* and w*_loaded and their speeds
/// at the drive's frequency, with the full model's part made by `full` from the point's
/// groups and its velocity scale (mm/s per unit of w). The closed forms are checked first:
/// bristles that collapse under the load are an error before `full` is called. The page's
/// full curve turns a sweep worker's numeric records back into reports through the same
/// function.
pub fn point_report(
    bot: &BotParams,
    summary: &BotSummary,
    drive: &Drive,
    full: impl FnOnce(&Groups, f64) -> FullModel,
) -> Result<PointReport, ParamError> {
    let eta = drive.eta(bot)?;
    let g = Groups::new(bot, drive.freq_hz, eta);
    let scale = velocity_scale_mm_s(bot, drive.freq_hz);
    let ws = w_star(&g);
    let wsl = w_star_loaded(&g).ok_or(ParamError::BristlesCollapse {
        stiffness_nm: bot.stiffness_nm,
        min_stiffness_nm: bot.collapse_stiffness_nm(),
    })?;
    Ok(PointReport {
        f_hz: drive.freq_hz,
        eta,
        amplitude_mm: drive.amplitude.amplitude_mm_at(drive.freq_hz, bot.gravity),
        epsilon: g.epsilon,
        xi: g.xi,
        lambda: g.lambda,
        gamma: g.gamma,
        f_inv_hz: summary.f_inv_hz,
        f_inv_loaded_hz: summary.f_inv_loaded_hz,
        loaded_angle_deg: summary.loaded_angle_deg,
        w_star: ws,
        w_star_loaded: wsl,
        w_star_velocity_mm_s: eta * eta * ws * scale,
        w_star_loaded_velocity_mm_s: eta * eta * wsl * scale,
        full: full(&g, scale),
    })
}

/// Column names of [`PointReport::csv_row`] (the CLI's `curve` output and the page's
/// export); the hybrid model's columns ([`HybridReport::CSV_COLUMNS`]) come last.
pub const CSV_HEADER: &str =
    "f_hz,eta,amplitude_mm,w_star,w_star_loaded,mean_w,mean_velocity_mm_s,\
     w_star_velocity_mm_s,w_star_loaded_velocity_mm_s,n_min,contact,status,\
     regime,flight_fraction,period_multiple,regime_mean_w,regime_mean_velocity_mm_s";

/// The friction law of a CSV's rows, as a comment line before its header.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FrictionLaw {
    /// The paper's F = -mu N dP/dt: no comment line (the CSV is as it was before the
    /// friction limit existed).
    Paper,
    /// The saturated law with the friction limit mu_s held at this value.
    Limited(f64),
    /// The saturated law with mu_s varied along the rows (the `friction_limit` column).
    LimitVaried,
}

impl FrictionLaw {
    /// The law of a bot whose friction limit is `friction_limit` (None: the paper's).
    pub fn of(friction_limit: Option<f64>) -> Self {
        friction_limit.map_or(FrictionLaw::Paper, FrictionLaw::Limited)
    }

    /// The comment line naming the law, with its newline; empty for the paper's law.
    pub fn csv_comment(self) -> String {
        let law = "F = -mu_s N tanh(mu dP/dt / mu_s), the friction limit mu_s";
        match self {
            FrictionLaw::Paper => String::new(),
            FrictionLaw::Limited(mu_s) => format!(
                "# friction law: {law} = {} (the paper's F = -mu N dP/dt without it)\n",
                crate::format::plain(mu_s)
            ),
            FrictionLaw::LimitVaried => format!(
                "# friction law: {law} varied (column friction_limit; the paper's F = -mu N \
                 dP/dt without it)\n"
            ),
        }
    }
}

impl PointReport {
    /// One CSV row in the order of [`CSV_HEADER`]; values without a number are empty.
    pub fn csv_row(&self) -> String {
        use crate::format::{csv, csv_opt as opt};
        format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{}",
            csv(self.f_hz),
            csv(self.eta),
            csv(self.amplitude_mm),
            csv(self.w_star),
            csv(self.w_star_loaded),
            opt(self.full.mean_w),
            opt(self.full.mean_velocity_mm_s),
            csv(self.w_star_velocity_mm_s),
            csv(self.w_star_loaded_velocity_mm_s),
            opt(self.full.n_min),
            self.full.contact,
            self.full.status,
            self.full.hybrid.csv_cells()
        )
    }
}
