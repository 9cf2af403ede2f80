//! Solve for a target: the value of one bot parameter (k, alpha, L or M) that puts the
//! full model's first inversion frequency at a chosen frequency, the other parameters and
//! the held amplitude kept (docs/MODEL.md, "Solving for a target inversion frequency").
//!
//! With f_T the target, the full model crosses zero at f_T exactly when its mean velocity
//! h(X) = `<w>`(f_T; X) vanishes, so the search is a root search in the parameter X alone,
//! one orbit per evaluation: bracketed by marching out from the loaded formula's answer
//! (steps doubling in u = ln X, or in alpha itself), refined by the Illinois method, and
//! checked by refining the solved bot's crossing next to f_T and sweeping below it for an
//! earlier one. The paper's and the loaded formula's answers are given beside it.

use crate::error::ParamError;
use crate::format::plain as num;
use crate::model::asymptotic::inversion_frequency;
use crate::model::groups::Groups;
use crate::model::loaded::inversion_frequency_loaded;
use crate::model::params::{Amplitude, BotParams, BotUi, COLLAPSE_MARGIN, FREQUENCY};
use crate::model::registry::SettingKey;
use crate::orbit::collocation::Effort;
use crate::report::inversion::{
    bracketing_grid, illinois, sign_changes, CrossingSearch, OrbitChain, Outcome, RootError,
    BRACKETING_POINTS,
};
use crate::report::point::FullStatus;
use crate::report::sweep::SweepJob;
use serde::Serialize;
use std::f64::consts::{FRAC_PI_2, PI};
use std::fmt;

/// How close to the target (Hz) the solved bot's crossing must be: 1e-4 Hz.
pub const TARGET_TOLERANCE_HZ: f64 = 1e-4;

/// Width in u (ln X, or alpha in degrees) at which the root in the parameter counts as
/// refined: away from collapse the crossing moves by about f_T/2 per unit of ln X, so
/// 1e-13 keeps it within 1e-12 f_T; near the collapse limit, where the crossing is far
/// more sensitive, the check against [`TARGET_TOLERANCE_HZ`] decides.
const PARAMETER_TOLERANCE: f64 = 1e-13;

/// Relative distance kept from the collapse limit beyond [`COLLAPSE_MARGIN`], so that the
/// end of a search interval is itself a valid bot.
const COLLAPSE_SAFETY: f64 = 1e-6;

/// First step of the bracketing march in u: 2% of X (log parameters) or 0.5 deg (alpha).
const FIRST_STEP_LOG: f64 = 0.02;
/// First step of the bracketing march for alpha (deg).
const FIRST_STEP_DEG: f64 = 0.5;

/// Points of the scan of `<w>`(f_T) across the parameter's whole valid interval (evenly
/// in u) for every value that crosses at the target, besides the one the march from the
/// loaded formula's answer finds.
const SCAN_POINTS: usize = 33;

/// Where each solution's speed is given: the target times 0.8 and 1.2 (f_T -/+ 20%).
const SPEED_FACTORS: [f64; 2] = [0.8, 1.2];

/// Loaded bristle angle alpha + phi (deg) beyond which the bristles lie nearly flat under
/// the weight: a degenerate design.
pub const FLAT_ANGLE_DEG: f64 = 75.0;

/// Speed (mm/s) below which a design barely moves near its target: 1 um/s.
pub const STANDSTILL_MM_S: f64 = 1e-3;

/// The parameters the target solver can set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum DesignParameter {
    /// Total rotational bristle stiffness k (mN·m).
    #[serde(rename = "k")]
    Stiffness,
    /// Unloaded bristle angle alpha (deg).
    #[serde(rename = "alpha")]
    Angle,
    /// Bristle length L (mm).
    #[serde(rename = "L")]
    Length,
    /// Body mass M (g).
    #[serde(rename = "M")]
    Mass,
}

impl DesignParameter {
    /// Every parameter the solver can set.
    pub const ALL: [DesignParameter; 4] = [
        DesignParameter::Stiffness,
        DesignParameter::Angle,
        DesignParameter::Length,
        DesignParameter::Mass,
    ];

    /// Its setting in the registry.
    pub fn key(self) -> SettingKey {
        match self {
            DesignParameter::Stiffness => SettingKey::Stiffness,
            DesignParameter::Angle => SettingKey::Angle,
            DesignParameter::Length => SettingKey::Length,
            DesignParameter::Mass => SettingKey::Mass,
        }
    }

    /// The parameter whose URL key (`k`, `alpha`, `L`, `M`) or CLI flag without its dashes
    /// (`stiffness-mnm`, `alpha-deg`, `length-mm`, `mass-g`) is `token`.
    pub fn from_token(token: &str) -> Option<DesignParameter> {
        DesignParameter::ALL.into_iter().find(|p| {
            let key = p.key();
            key.url_key() == token || key.cli_flag().trim_start_matches("--") == token
        })
    }

    /// Its value in `ui` (UI units).
    pub fn value(self, ui: &BotUi) -> f64 {
        ui.get(self.key()).unwrap_or(f64::NAN)
    }

    /// `ui` with this parameter set to `value` (UI units).
    pub fn with(self, ui: &BotUi, value: f64) -> BotUi {
        let mut out = *ui;
        out.set(self.key(), value);
        out
    }

    /// Whether the search runs in u = ln X (every parameter but the angle).
    fn logarithmic(self) -> bool {
        self != DesignParameter::Angle
    }

    fn to_u(self, x: f64) -> f64 {
        if self.logarithmic() {
            x.ln()
        } else {
            x
        }
    }

    fn value_at_u(self, u: f64) -> f64 {
        if self.logarithmic() {
            u.exp()
        } else {
            u
        }
    }

    /// The values (UI units) at which the bristles hold the body, the others as in `ui`:
    /// the registry's range cut at the collapse limit k (pi/2 - alpha) = M g L (1 + margin)
    /// (docs/MODEL.md, "Collapse condition"), solved for this parameter. Also returns the
    /// collapse limit when it cuts the range. `None` when no value is valid.
    pub fn valid_interval(self, ui: &BotUi) -> Option<((f64, f64), Option<f64>)> {
        let spec = self.key().range();
        let margin = (1.0 + COLLAPSE_MARGIN) * (1.0 + COLLAPSE_SAFETY);
        let (k, m, l) = (
            ui.stiffness_mnm * 1e-3,
            ui.mass_g * 1e-3,
            ui.length_mm * 1e-3,
        );
        let (g, free) = (ui.gravity, FRAC_PI_2 - ui.alpha_deg.to_radians());
        // The collapse limit of this parameter in UI units, and whether it is a lower bound.
        let (limit, lower) = match self {
            DesignParameter::Stiffness => (m * g * l / free * margin * 1e3, true),
            DesignParameter::Mass => (k * free / (g * l * margin) * 1e3, false),
            DesignParameter::Length => (k * free / (m * g * margin) * 1e3, false),
            DesignParameter::Angle => ((FRAC_PI_2 - m * g * l * margin / k).to_degrees(), false),
        };
        let (lo, hi) = if lower {
            (spec.min.max(limit), spec.max)
        } else {
            (spec.min, spec.max.min(limit))
        };
        let cut = if lower {
            limit > spec.min
        } else {
            limit < spec.max
        };
        (lo < hi).then_some(((lo, hi), cut.then_some(limit)))
    }

    /// What the paper's formula f_inv = sqrt(k/M) / (2 pi L cos alpha) (eq. "inver")
    /// asks for to put f_inv at `target_hz`, solved in closed form:
    ///
    ///   k = M (2 pi f L cos alpha)²,  M = k / (2 pi f L cos alpha)²,
    ///   L = sqrt(k/M) / (2 pi f cos alpha),  alpha = arccos(sqrt(k/M) / (2 pi f L))
    ///
    /// (SI inside, UI units returned); `None` outside the registry's range (alpha: when
    /// the arccos has no argument in [0, 1]).
    pub fn paper_value(self, ui: &BotUi, target_hz: f64) -> Option<f64> {
        let (k, m, l) = (
            ui.stiffness_mnm * 1e-3,
            ui.mass_g * 1e-3,
            ui.length_mm * 1e-3,
        );
        let omega = 2.0 * PI * target_hz;
        let cos_a = ui.alpha_deg.to_radians().cos();
        let value = match self {
            DesignParameter::Stiffness => m * (omega * l * cos_a).powi(2) * 1e3,
            DesignParameter::Mass => k / (omega * l * cos_a).powi(2) * 1e3,
            DesignParameter::Length => (k / m).sqrt() / (omega * cos_a) * 1e3,
            DesignParameter::Angle => {
                let c = (k / m).sqrt() / (omega * l);
                if !(0.0..=1.0).contains(&c) {
                    return None;
                }
                c.acos().to_degrees()
            }
        };
        self.key().range().check(value).ok()
    }

    /// What the loaded formula f_inv,loaded (docs/MODEL.md, "Loaded inversion frequency")
    /// asks for: the value in the valid interval where f_inv,loaded = `target_hz`. It has
    /// no closed form (alpha_e depends on the parameter through
    /// k phi_e = M g L sin(alpha + phi_e)), so it is inverted numerically: sign changes of f_inv,loaded - f_T on a
    /// 256-point grid in u, the one nearest the current value refined by Illinois.
    /// `None` when no valid value reaches the target.
    pub fn loaded_value(self, ui: &BotUi, target_hz: f64) -> Option<f64> {
        let ((lo, hi), _) = self.valid_interval(ui)?;
        let h = |u: f64| -> Result<f64, ParamError> {
            let bot = BotParams::from_ui_values(&self.with(ui, self.value_at_u(u)))?;
            Ok(inversion_frequency_loaded(&bot)? - target_hz)
        };
        let (u_lo, u_hi) = (self.to_u(lo), self.to_u(hi));
        let n = 256;
        let grid: Vec<(f64, f64)> = (0..=n)
            .map(|i| u_lo + (u_hi - u_lo) * i as f64 / n as f64)
            .filter_map(|u| h(u).ok().map(|v| (u, v)))
            .collect();
        let u_now = self.to_u(self.value(ui));
        let bracket = grid
            .windows(2)
            .filter(|w| w[0].1.signum() != w[1].1.signum())
            .min_by(|a, b| (a[0].0 - u_now).abs().total_cmp(&(b[0].0 - u_now).abs()))?;
        let u = illinois(bracket[0], bracket[1], PARAMETER_TOLERANCE, 200, h).ok()?;
        Some(self.value_at_u(u))
    }
}

impl fmt::Display for DesignParameter {
    /// The setting's meaning, e.g. "total rotational bristle stiffness k".
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.key().range().meaning)
    }
}

/// What to solve for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DesignRequest {
    /// The bot as it is now (UI units); all but `parameter` are kept.
    pub bot: BotUi,
    /// The held shaker amplitude (eta or A).
    pub amplitude: Amplitude,
    /// The parameter to set.
    pub parameter: DesignParameter,
    /// Where the full model's first crossing should be (Hz).
    pub target_hz: f64,
    /// Lowest frequency of the range in which "first" is meant (Hz): the chart's.
    pub f_min_hz: f64,
    /// Highest frequency of that range (Hz): the chart's.
    pub f_max_hz: f64,
}

/// The solved design (the CLI's `design` JSON).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Design {
    /// The parameter set (its URL key).
    pub parameter: DesignParameter,
    /// Its CLI flag, e.g. `--stiffness-mnm`.
    pub flag: &'static str,
    /// Its unit, e.g. "mN·m".
    pub unit: &'static str,
    /// The value found (the flag's unit): of [`Design::solutions`], one without warnings
    /// nearest the loaded formula's answer (else the current value).
    pub value: f64,
    /// The solved bot's full-model crossing next to the target (Hz), refined on its own.
    pub crossing_hz: f64,
    /// The target (Hz).
    pub target_hz: f64,
    /// What the paper's f_inv formula asks for (closed form), if in range.
    pub paper_value: Option<f64>,
    /// What the loaded f_inv,loaded formula asks for, if any valid value reaches it.
    pub loaded_value: Option<f64>,
    /// Orbits solved in all.
    pub evaluations: usize,
    /// Every value in the parameter's valid interval whose first crossing is at the target,
    /// in increasing order, `value` among them, each with its caveats.
    pub solutions: Vec<DesignSolution>,
    /// Values where `<w>`(f_T) vanishes that are no solution (the bot crosses earlier, or
    /// its crossing next to the target was not confirmed), with why.
    pub rejected: Vec<RejectedValue>,
}

/// One value that puts the full model's first crossing at the target, and its caveats.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DesignSolution {
    /// The value (the flag's unit).
    pub value: f64,
    /// Its full model's crossing next to the target (Hz).
    pub crossing_hz: f64,
    /// The loaded bristle angle alpha + phi under the weight (deg from vertical).
    pub loaded_angle_deg: f64,
    /// eps = M g L sin(alpha) / k of the solved bot.
    pub epsilon: f64,
    /// The full model's mean speed `<v>` (mm/s) at 0.8 f_T and 1.2 f_T (null where it has
    /// none: contact lost, not converged, or out of the frequency range).
    pub speed_mm_s: [Option<f64>; 2],
    /// The frequencies of `speed_mm_s` (Hz).
    pub speed_f_hz: [f64; 2],
    /// The smallest normal force n_min over the orbit at the target.
    pub n_min: Option<f64>,
    /// What makes it a poor design: the bristles nearly flat (alpha + phi >
    /// [`FLAT_ANGLE_DEG`]), hardly any motion near the target (|v| <
    /// [`STANDSTILL_MM_S`]), contact lost next to it.
    pub warnings: Vec<String>,
}

/// A value where `<w>`(f_T) vanishes that is no solution.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RejectedValue {
    /// The value (the flag's unit).
    pub value: f64,
    /// Why it is no solution.
    pub reason: String,
}

/// Why no value of the parameter does it.
#[derive(Debug, Clone, PartialEq)]
pub enum DesignError {
    /// The request is invalid (the bot, the amplitude, the target).
    Param(ParamError),
    /// The bristles collapse for every value of the parameter in its range.
    NoValidValue {
        /// The parameter.
        parameter: DesignParameter,
    },
    /// No value in the searched interval puts a crossing at the target.
    Unreachable {
        /// The parameter.
        parameter: DesignParameter,
        /// The target (Hz).
        target_hz: f64,
        /// The parameter values searched, from and to (UI units).
        searched: (f64, f64),
        /// The values at which the bristles hold the body (UI units): where `searched`
        /// ends inside it, the full model has no orbit in contact at the target beyond.
        valid: (f64, f64),
        /// The full model's crossing at each end of `searched` (Hz), where there is one:
        /// the reachable interval of the target lies between them.
        reachable_hz: (Option<f64>, Option<f64>),
        /// The collapse limit of the parameter, when it bounds the search.
        collapse_limit: Option<f64>,
    },
    /// A value puts a crossing at the target, but the full model crosses zero earlier.
    EarlierCrossing {
        /// The parameter.
        parameter: DesignParameter,
        /// The value found (UI units).
        value: f64,
        /// The earlier crossing (Hz).
        first_hz: f64,
        /// The target (Hz).
        target_hz: f64,
    },
    /// A value makes `<w>`(f_T) vanish, but refining the solved bot's crossing on its own
    /// did not land within [`TARGET_TOLERANCE_HZ`] of the target.
    CrossingNotConfirmed {
        /// The parameter.
        parameter: DesignParameter,
        /// The value found (UI units).
        value: f64,
        /// The crossing found next to the target (Hz), if any.
        found_hz: Option<f64>,
        /// The target (Hz).
        target_hz: f64,
    },
}

impl From<ParamError> for DesignError {
    fn from(e: ParamError) -> Self {
        DesignError::Param(e)
    }
}

impl fmt::Display for DesignError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DesignError::Param(e) => e.fmt(f),
            DesignError::NoValidValue { parameter } => write!(
                f,
                "no {parameter} in its range holds the body: the bristles collapse for all of them"
            ),
            DesignError::Unreachable {
                parameter,
                target_hz,
                searched,
                valid,
                reachable_hz,
                collapse_limit,
            } => {
                let unit = parameter.key().range().unit;
                write!(
                    f,
                    "no {parameter} from {} to {} {unit} puts the full model's first crossing at \
                     {} Hz; {}",
                    num(searched.0),
                    num(searched.1),
                    num(*target_hz),
                    reachable_text(*reachable_hz)
                )?;
                let (lo, hi) = (searched.0.min(searched.1), searched.0.max(searched.1));
                if lo > valid.0 || hi < valid.1 {
                    write!(
                        f,
                        "; beyond that the full model loses contact or does not converge at {} Hz",
                        num(*target_hz)
                    )?;
                }
                if let Some(limit) = collapse_limit {
                    write!(f, "; beyond {} {unit} the bristles collapse", num(*limit))?;
                }
                Ok(())
            }
            DesignError::EarlierCrossing {
                parameter,
                value,
                first_hz,
                target_hz,
            } => write!(
                f,
                "{parameter} = {} {} puts a crossing at {} Hz, but the full model already \
                 crosses zero at {first_hz:.4} Hz",
                num(*value),
                parameter.key().range().unit,
                num(*target_hz)
            ),
            DesignError::CrossingNotConfirmed {
                parameter,
                value,
                found_hz,
                target_hz,
            } => write!(
                f,
                "{parameter} = {} {} makes <w> vanish at {} Hz, but the crossing refined on its \
                 own is {}",
                num(*value),
                parameter.key().range().unit,
                num(*target_hz),
                found_hz.map_or("not found".to_string(), |x| format!("at {x} Hz"))
            ),
        }
    }
}

impl std::error::Error for DesignError {}

/// "reachable: first crossings from A to B Hz" in words.
fn reachable_text(reachable: (Option<f64>, Option<f64>)) -> String {
    match reachable {
        (Some(a), Some(b)) => format!(
            "reachable: first crossings from {:.4} to {:.4} Hz",
            a.min(b),
            a.max(b)
        ),
        (Some(a), None) | (None, Some(a)) => {
            format!("the only end with a crossing has it at {a:.4} Hz")
        }
        (None, None) => "the full model has no crossing in contact next to f_inv,loaded at \
                         either end"
            .to_string(),
    }
}

/// What the search is doing, for progress reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DesignPhase {
    /// Marching out for a sign change of `<w>`(f_T) in the parameter.
    Bracketing,
    /// Refining the root in the parameter.
    Refining,
    /// Checking the solved bot's crossings.
    Checking,
    /// Finding the crossings at the ends of the searched interval (unreachable target).
    Reachable,
}

/// One progress report: the phase and the orbits solved so far.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DesignProgress {
    /// What the search is doing.
    pub phase: DesignPhase,
    /// Orbits solved so far.
    pub evaluations: usize,
}

/// A point of the search: u and h(u).
type Sample = (f64, f64);

/// The root search in the parameter: h(u) = `<w>`(f_T; X(u)) by orbits in a chain.
struct TargetSearch<'a> {
    request: &'a DesignRequest,
    chain: OrbitChain,
    observe: &'a mut dyn FnMut(DesignProgress),
    phase: DesignPhase,
}

impl TargetSearch<'_> {
    /// The bot with the parameter at X(u).
    fn bot(&self, u: f64) -> Result<BotParams, ParamError> {
        let r = self.request;
        BotParams::from_ui_values(&r.parameter.with(&r.bot, r.parameter.value_at_u(u)))
    }

    /// h(u) = `<w>`(f_T) of the bot with X(u); `Err` when the orbit fails or is invalid.
    fn h(&mut self, u: f64) -> Result<f64, ()> {
        let bot = self.bot(u).map_err(|_| ())?;
        let r = self.request;
        let eta = r
            .amplitude
            .eta_at(r.target_hz, bot.gravity)
            .map_err(|_| ())?;
        let w = self.chain.mean_w(u, &Groups::new(&bot, r.target_hz, eta));
        (self.observe)(DesignProgress {
            phase: self.phase,
            evaluations: self.chain.evaluations,
        });
        w.map_err(|_| ())
    }

    /// March out from u0 on both sides, steps doubling, for a sign change of h. Returns
    /// the bracket, or the last u solved on each side (the searched interval).
    fn bracket(
        &mut self,
        u0: f64,
        (u_lo, u_hi): (f64, f64),
    ) -> Result<(Sample, Sample), (f64, f64)> {
        let first = if self.request.parameter.logarithmic() {
            FIRST_STEP_LOG
        } else {
            FIRST_STEP_DEG
        };
        let Ok(h0) = self.h(u0) else {
            return Err((u0, u0));
        };
        // Each side: the last u solved, h there, and whether it may go on.
        let mut sides = [(u0, h0, true), (u0, h0, true)];
        let mut step = first;
        while sides.iter().any(|s| s.2) {
            for (side, sign) in [(0usize, 1.0), (1, -1.0)] {
                let (u_last, h_last, alive) = sides[side];
                if !alive {
                    continue;
                }
                let u = (u0 + sign * step).clamp(u_lo, u_hi);
                if u == u_last {
                    sides[side].2 = false;
                    continue;
                }
                match self.h(u) {
                    Ok(h) if h == 0.0 || h.signum() != h_last.signum() => {
                        return Ok(((u_last, h_last), (u, h)));
                    }
                    Ok(h) => sides[side] = (u, h, true),
                    Err(()) => sides[side].2 = false,
                }
            }
            step *= 2.0;
        }
        Err((sides[1].0, sides[0].0))
    }
}

/// Solve `request`: the value of its parameter that puts the full model's first crossing
/// at the target, to [`TARGET_TOLERANCE_HZ`]; `observe` is told of every orbit solved.
/// Errors: invalid input, no valid value, the target out of reach (with the reachable
/// interval), an earlier crossing.
pub fn solve_design(
    request: &DesignRequest,
    observe: &mut dyn FnMut(DesignProgress),
) -> Result<Design, DesignError> {
    let r = request;
    FREQUENCY.check(r.target_hz)?;
    r.amplitude.eta_at(r.target_hz, r.bot.gravity)?;
    let p = r.parameter;
    let ((lo, hi), collapse_limit) = p
        .valid_interval(&r.bot)
        .ok_or(DesignError::NoValidValue { parameter: p })?;
    let loaded_value = p.loaded_value(&r.bot, r.target_hz);
    let mut search = TargetSearch {
        request: r,
        chain: OrbitChain::new(Effort::REFERENCE),
        observe,
        phase: DesignPhase::Bracketing,
    };
    let (u_lo, u_hi) = (p.to_u(lo), p.to_u(hi));
    // From the loaded formula's answer, else from the current value.
    let starts = loaded_value.into_iter().chain([p.value(&r.bot)]);
    let u_now = p.to_u(p.value(&r.bot).clamp(lo, hi));
    let mut found = Err((u_now, u_now));
    for start in starts {
        found = search.bracket(p.to_u(start.clamp(lo, hi)), (u_lo, u_hi));
        // Go on to the next start only when this one's own orbit failed.
        if !matches!(found, Err((a, b)) if a == b) {
            break;
        }
    }
    let (a, b) = match found {
        Ok(bracket) => bracket,
        Err(searched) => {
            return Err(unreachable(
                &mut search,
                searched,
                ((lo, hi), collapse_limit),
            ))
        }
    };
    search.phase = DesignPhase::Refining;
    let u = match illinois(a, b, PARAMETER_TOLERANCE, 100, |u| search.h(u)) {
        Ok(u) => u,
        // An orbit of the refinement failed: the reachable side ends there.
        Err(RootError::Failed(u, ())) => {
            return Err(unreachable(
                &mut search,
                (a.0.min(u), a.0.max(u)),
                ((lo, hi), collapse_limit),
            ))
        }
    };
    let value = p.value_at_u(u);
    search.phase = DesignPhase::Checking;
    let crossing_hz = check_design(&mut search, value)?;
    let (solutions, rejected) = every_solution(&mut search, (u, crossing_hz), (u_lo, u_hi));
    let aim = loaded_value.unwrap_or(p.value(&r.bot)).clamp(lo, hi);
    let (value, crossing_hz) = answer(p, &solutions, aim).unwrap_or((value, crossing_hz));
    let spec = p.key().range();
    Ok(Design {
        parameter: p,
        flag: p.key().cli_flag(),
        unit: spec.unit,
        value,
        crossing_hz,
        target_hz: r.target_hz,
        paper_value: p.paper_value(&r.bot, r.target_hz),
        loaded_value,
        evaluations: search.chain.evaluations,
        solutions,
        rejected,
    })
}

/// The answer among `solutions`: (value, crossing) of the one without warnings nearest
/// `aim` in u (the loaded formula's answer, else the current value); None when every
/// solution has warnings (the march's own answer is kept then).
fn answer(p: DesignParameter, solutions: &[DesignSolution], aim: f64) -> Option<(f64, f64)> {
    let distance = |s: &DesignSolution| (p.to_u(s.value) - p.to_u(aim)).abs();
    (solutions.iter())
        .filter(|s| s.warnings.is_empty())
        .min_by(|a, b| distance(a).total_cmp(&distance(b)))
        .map(|s| (s.value, s.crossing_hz))
}

/// Every value of the parameter over (u_lo, u_hi) that puts the first crossing at the
/// target: `found` (u and its crossing), and each further sign change of `<w>`(f_T) on a
/// scan of [`SCAN_POINTS`] in u refined and checked as `found` was; each with its caveats
/// ([`caveats`]), in increasing order of the value. The sign changes that are no solution
/// are returned apart, with why.
fn every_solution(
    search: &mut TargetSearch<'_>,
    found: (f64, f64),
    (u_lo, u_hi): (f64, f64),
) -> (Vec<DesignSolution>, Vec<RejectedValue>) {
    let p = search.request.parameter;
    let mut roots = vec![(found.0, Ok(found.1))];
    let samples: Vec<(f64, Result<f64, ()>)> = (0..SCAN_POINTS)
        .map(|i| {
            let u = u_lo + (u_hi - u_lo) * i as f64 / (SCAN_POINTS - 1) as f64;
            (u, search.h(u))
        })
        .collect();
    for pair in samples.windows(2) {
        let ((ua, Ok(ha)), (ub, Ok(hb))) = (pair[0], pair[1]) else {
            continue;
        };
        let holds_found = found.0 >= ua.min(ub) && found.0 <= ua.max(ub);
        if holds_found || ha.signum() == hb.signum() || ha == 0.0 {
            continue;
        }
        search.phase = DesignPhase::Refining;
        let Ok(u) = illinois((ua, ha), (ub, hb), PARAMETER_TOLERANCE, 100, |u| {
            search.h(u)
        }) else {
            continue;
        };
        search.phase = DesignPhase::Checking;
        roots.push((u, check_design(search, p.value_at_u(u))));
    }
    let mut solutions = Vec::new();
    let mut rejected = Vec::new();
    for (u, checked) in roots {
        let value = p.value_at_u(u);
        match checked {
            Ok(crossing_hz) => solutions.extend(caveats(search, value, crossing_hz)),
            Err(e) => rejected.push(RejectedValue {
                value,
                reason: e.to_string(),
            }),
        }
    }
    solutions.sort_by(|a, b| a.value.total_cmp(&b.value));
    rejected.sort_by(|a, b| a.value.total_cmp(&b.value));
    (solutions, rejected)
}

/// The solution `value` (crossing at `crossing_hz`) with its caveats: the loaded bristle
/// angle, eps, the full model's speed at f_T -/+ 20% and n_min at f_T, and the warnings
/// they give; None when the bot is not valid (it was solved, so it is).
fn caveats(search: &mut TargetSearch<'_>, value: f64, crossing_hz: f64) -> Option<DesignSolution> {
    let r = search.request;
    let bot = BotParams::from_ui_values(&r.parameter.with(&r.bot, value)).ok()?;
    let loaded = crate::model::loaded::loaded_equilibrium(&bot).ok()?;
    let eta = r.amplitude.eta_at(r.target_hz, bot.gravity).ok()?;
    let epsilon = Groups::new(&bot, r.target_hz, eta).epsilon;
    let mut point = |f: f64| {
        search.chain.evaluations += 1;
        let drive = crate::model::params::Drive {
            freq_hz: f,
            amplitude: r.amplitude,
        };
        crate::report::point::evaluate_point(&bot, &drive, None)
            .ok()
            .map(|(report, _)| report.full)
    };
    let speed_f_hz = SPEED_FACTORS.map(|k| k * r.target_hz);
    let near = speed_f_hz.map(&mut point);
    let speed_mm_s = near
        .clone()
        .map(|full| full.and_then(|full| full.mean_velocity_mm_s));
    let n_min = point(r.target_hz).and_then(|full| full.n_min);
    let loaded_angle_deg = loaded.alpha_e.to_degrees();
    let mut warnings = Vec::new();
    if loaded_angle_deg > FLAT_ANGLE_DEG {
        warnings.push(format!(
            "the bristles lie nearly flat under the weight (α + φ = {loaded_angle_deg:.1}°, \
             over {FLAT_ANGLE_DEG}°): a degenerate design"
        ));
    }
    if speed_mm_s
        .iter()
        .flatten()
        .any(|v| v.abs() < STANDSTILL_MM_S)
    {
        warnings.push(format!(
            "it barely moves near the target (|v| below {} µm/s at 0.8 or 1.2 times it)",
            STANDSTILL_MM_S * 1e3
        ));
    }
    let lost = (near.iter().zip(speed_f_hz))
        .filter(|(full, _)| {
            full.as_ref()
                .is_some_and(|f| f.status == FullStatus::ContactLost)
        })
        .map(|(_, f)| f)
        .chain(n_min.filter(|n| *n <= 0.0).map(|_| r.target_hz));
    let lost: Vec<String> = lost.map(|f| format!("{f:.4} Hz")).collect();
    if !lost.is_empty() {
        warnings.push(format!(
            "contact is lost next to the target (at {})",
            lost.join(", ")
        ));
    }
    Some(DesignSolution {
        value,
        crossing_hz,
        loaded_angle_deg,
        epsilon,
        speed_mm_s,
        speed_f_hz,
        n_min,
        warnings,
    })
}

/// The solved bot's crossing next to the target, refined on its own from a bracket of
/// ±1e-5 relative about it; and no earlier crossing on the chart's grid below it.
fn check_design(search: &mut TargetSearch<'_>, value: f64) -> Result<f64, DesignError> {
    let r = search.request;
    let p = r.parameter;
    let bot = BotParams::from_ui_values(&p.with(&r.bot, value))?;
    let mut crossings = CrossingSearch::new(&bot, r.amplitude)?;
    let near = crossings.crossing_near(r.target_hz);
    let below: Vec<f64> = bracketing_grid(
        &bot,
        r.amplitude,
        (r.f_min_hz, r.f_max_hz),
        BRACKETING_POINTS,
    )
    .into_iter()
    .filter(|&f| f < r.target_hz - TARGET_TOLERANCE_HZ)
    .collect();
    let mut earlier = None;
    if below.len() >= 2 {
        let mut job = SweepJob::new(&bot, r.amplitude, below)?.interactive();
        while job.step() {}
        let changes = sign_changes(job.reports());
        earlier = crossings
            .refine_all(&changes)
            .into_iter()
            .find_map(|o| match o {
                Outcome::Crossing { f_hz, .. } if f_hz < r.target_hz - TARGET_TOLERANCE_HZ => {
                    Some(f_hz)
                }
                _ => None,
            });
    }
    search.chain.evaluations += crossings.evaluations();
    if let Some(first_hz) = earlier {
        return Err(DesignError::EarlierCrossing {
            parameter: p,
            value,
            first_hz,
            target_hz: r.target_hz,
        });
    }
    match near {
        Some(f) if (f - r.target_hz).abs() <= TARGET_TOLERANCE_HZ => Ok(f),
        found_hz => Err(DesignError::CrossingNotConfirmed {
            parameter: p,
            value,
            found_hz,
            target_hz: r.target_hz,
        }),
    }
}

/// The error for a target out of reach over the searched u interval, with the full
/// model's crossing at each end (nearest each end's f_inv,loaded).
fn unreachable(
    search: &mut TargetSearch<'_>,
    (u_a, u_b): (f64, f64),
    (valid, collapse_limit): ((f64, f64), Option<f64>),
) -> DesignError {
    search.phase = DesignPhase::Reachable;
    let r = search.request;
    let p = r.parameter;
    let mut crossing_at = |u: f64| -> Option<f64> {
        let bot = search.bot(u).ok()?;
        let guess = inversion_frequency_loaded(&bot).unwrap_or(inversion_frequency(&bot));
        let mut crossings = CrossingSearch::new(&bot, r.amplitude).ok()?;
        let f = crossings.crossing_near(guess);
        search.chain.evaluations += crossings.evaluations();
        (search.observe)(DesignProgress {
            phase: DesignPhase::Reachable,
            evaluations: search.chain.evaluations,
        });
        f
    };
    let reachable_hz = (crossing_at(u_a), crossing_at(u_b));
    DesignError::Unreachable {
        parameter: p,
        target_hz: r.target_hz,
        searched: (p.value_at_u(u_a), p.value_at_u(u_b)),
        valid,
        reachable_hz,
        collapse_limit,
    }
}
