//! Sensitivities of a design: how the loaded inversion frequency f_inv,loaded, the full
//! model's first crossing and the peak forward and backward speeds change when one of k,
//! alpha, L, M or mu is raised by 10% (alpha in degrees), the others and the held
//! amplitude kept.
//!
//! For each bot (the design itself, then each perturbed one):
//!
//! - f_inv,loaded is the closed form of [`crate::model::loaded::inversion_frequency_loaded`];
//! - the first crossing is found as `bristlebot inversion` and the page's `#f-inv-full` find
//!   it ([`crate::report::inversion`]): the page's interactive sweep over the chart's range
//!   on [`BRACKETING_POINTS`] frequencies brackets the sign changes of `<w>`(f), a
//!   [`CrossingSearch`] refines them on the full model;
//! - the peak forward speed is the largest mean velocity `<v>` (mm/s) of the full model over
//!   the same range: the sweep's largest positive sample, refined beyond the grid by a
//!   golden-section search for the maximum of f -> `<v>`(f) between the sample's two
//!   neighbours, each evaluation an orbit solved at reference accuracy; the peak
//!   backward speed likewise, the most negative `<v>`.
//!
//! A row whose +10% leaves the parameter's range, or makes the bristles collapse under the
//! body's weight, says so ([`RowOutcome`]) instead of giving numbers.

use crate::error::ParamError;
use crate::model::groups::velocity_scale_mm_s;
use crate::model::params::{Amplitude, BotParams, BotUi};
use crate::model::registry::SettingKey;
use crate::report::inversion::{
    bracketing_grid, sign_changes, CrossingSearch, InversionReport, BRACKETING_POINTS,
};
use crate::report::point::PointReport;
use crate::report::sweep::SweepJob;
use serde::{Serialize, Serializer};
use std::fmt;

/// The factor every row applies to its parameter: +10%.
pub const STEP_FACTOR: f64 = 1.1;

/// The step of every row in percent.
pub const STEP_PERCENT: f64 = 10.0;

/// Width (relative, of f) at which the golden-section search for the peak ends: the
/// speed there is flat, so its value is then known to about 1e-14 relative.
pub const PEAK_TOLERANCE: f64 = 1e-7;

/// Most orbits the peak's golden-section search solves (it needs about 30 for a grid
/// cell of 0.5 Hz).
pub const MAX_PEAK_EVALUATIONS: usize = 80;

/// The parameters a row raises by 10%.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SensitivityParameter {
    /// Total rotational bristle stiffness k (mN·m).
    Stiffness,
    /// Unloaded bristle angle alpha (deg).
    Angle,
    /// Bristle free length L (mm).
    Length,
    /// Body mass M (g).
    Mass,
    /// Friction coefficient mu (s/m).
    Friction,
}

impl SensitivityParameter {
    /// Every row, in the table's order.
    pub const ALL: [SensitivityParameter; 5] = [
        SensitivityParameter::Stiffness,
        SensitivityParameter::Angle,
        SensitivityParameter::Length,
        SensitivityParameter::Mass,
        SensitivityParameter::Friction,
    ];

    /// Its setting in the registry.
    pub const fn key(self) -> SettingKey {
        match self {
            SensitivityParameter::Stiffness => SettingKey::Stiffness,
            SensitivityParameter::Angle => SettingKey::Angle,
            SensitivityParameter::Length => SettingKey::Length,
            SensitivityParameter::Mass => SettingKey::Mass,
            SensitivityParameter::Friction => SettingKey::Friction,
        }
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
}

impl Serialize for SensitivityParameter {
    /// As its URL key (`k`, `alpha`, `L`, `M`, `mu`).
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.key().url_key())
    }
}

/// What to compute the sensitivities of.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensitivityRequest {
    /// The design (UI units).
    pub bot: BotUi,
    /// The held shaker amplitude (eta or A).
    pub amplitude: Amplitude,
    /// Lowest frequency of the range searched for crossings and the peak (Hz): the chart's.
    pub f_min_hz: f64,
    /// Highest frequency of that range (Hz).
    pub f_max_hz: f64,
}

/// The fastest forward (or backward) drift of the full model over the range.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Peak {
    /// The largest mean velocity `<v>` (mm/s, positive: forward), or for the backward peak
    /// the most negative.
    pub speed_mm_s: f64,
    /// Where it is (Hz).
    pub f_hz: f64,
    /// Whether the peak is at the edge of the frequencies where the full model keeps
    /// contact (an orbit of the refinement next to it lost contact or did not converge).
    pub at_contact_edge: bool,
}

/// The three quantities of one bot.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Quantities {
    /// The loaded linearisation's inversion frequency f_inv,loaded (Hz).
    pub f_inv_loaded_hz: f64,
    /// The full model's first crossing of zero in the range (Hz), if any.
    pub first_crossing_hz: Option<f64>,
    /// The peak forward speed, if the bot moves forward anywhere in the range.
    pub peak: Option<Peak>,
    /// The peak backward speed (its `speed_mm_s` negative), if the bot moves backward
    /// anywhere in the range.
    pub peak_backward: Option<Peak>,
}

/// One quantity at the perturbed bot against the design.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Change {
    /// Its value at the perturbed bot (null when it has none).
    pub value: Option<f64>,
    /// The value minus the design's (null when either has none).
    pub change: Option<f64>,
    /// The change in percent of the design's value.
    pub percent: Option<f64>,
}

impl Change {
    /// `perturbed` against `base`.
    pub fn of(base: Option<f64>, perturbed: Option<f64>) -> Self {
        let change = base.zip(perturbed).map(|(b, p)| p - b);
        Change {
            value: perturbed,
            change,
            percent: base.zip(change).map(|(b, d)| 100.0 * d / b),
        }
    }
}

/// What became of one row.
// Five rows a report: the computed variant's size (four changes) costs nothing worth a box.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "outcome", rename_all = "snake_case")]
pub enum RowOutcome {
    /// The perturbed bot is valid: its three quantities against the design's.
    Computed {
        /// The change of f_inv,loaded (Hz).
        f_inv_loaded_hz: Change,
        /// The change of the full model's first crossing (Hz).
        first_crossing_hz: Change,
        /// The change of the peak forward speed (mm/s).
        peak_speed_mm_s: Change,
        /// Where the perturbed bot's peak is (Hz).
        peak_f_hz: Option<f64>,
        /// The change of the peak backward speed (mm/s, negative values).
        peak_backward_speed_mm_s: Change,
        /// Where the perturbed bot's backward peak is (Hz).
        peak_backward_f_hz: Option<f64>,
    },
    /// +10% leaves the registry's range of the parameter.
    OutOfRange {
        /// The value +10% asks for (UI units).
        value: f64,
        /// The range's upper end (UI units).
        max: f64,
    },
    /// +10% makes the bristles collapse under the body's weight: k (pi/2 - alpha) no longer
    /// exceeds M g L (with the model's margin).
    Collapses {
        /// The stiffness the design has (mN·m).
        stiffness_mnm: f64,
        /// The stiffness the perturbed bot would need (mN·m).
        min_stiffness_mnm: f64,
    },
}

impl fmt::Display for RowOutcome {
    /// The row's reason in words, or "computed".
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RowOutcome::Computed { .. } => f.write_str("computed"),
            RowOutcome::OutOfRange { value, max } => write!(
                f,
                "+10% is {}, above the end of its range {}",
                crate::format::plain(*value),
                crate::format::plain(*max)
            ),
            RowOutcome::Collapses {
                stiffness_mnm,
                min_stiffness_mnm,
            } => write!(
                f,
                "+10% collapses the bristles: k = {} {unit} would have to exceed {:.4} {unit}",
                crate::format::plain(*stiffness_mnm),
                min_stiffness_mnm,
                unit = SettingKey::Stiffness.range().unit
            ),
        }
    }
}

/// One row of the table: a parameter raised by 10%.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SensitivityRow {
    /// The parameter (its URL key).
    pub parameter: SensitivityParameter,
    /// Its CLI flag, e.g. `--stiffness-mnm`.
    pub flag: &'static str,
    /// Its unit, e.g. "mN·m".
    pub unit: &'static str,
    /// The design's value (UI units).
    pub from: f64,
    /// The perturbed value, 1.1 times `from`.
    pub to: f64,
    /// The row's numbers, or why there are none.
    #[serde(flatten)]
    pub outcome: RowOutcome,
    /// The outcome in words (`computed`, or the reason).
    pub text: String,
}

/// The table (the CLI's `sensitivities` JSON).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SensitivityReport {
    /// The step of every row (percent).
    pub step_percent: f64,
    /// The design's own quantities.
    pub base: Quantities,
    /// One row per parameter, in [`SensitivityParameter::ALL`]'s order.
    pub rows: Vec<SensitivityRow>,
    /// Lowest frequency of the range (Hz).
    pub f_min_hz: f64,
    /// Highest frequency of the range (Hz).
    pub f_max_hz: f64,
    /// Orbits solved at reference accuracy (crossings and peaks), over all bots.
    pub evaluations: usize,
}

/// How far the computation is: bots done of the total (the design and one per row).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct SensitivityProgress {
    /// Bots whose quantities are known.
    pub done: usize,
    /// Bots in all.
    pub total: usize,
}

/// The quantities of `bot`, and the orbits solved at reference accuracy for them.
pub fn quantities(
    bot: &BotParams,
    amplitude: Amplitude,
    range: (f64, f64),
) -> Result<(Quantities, usize), ParamError> {
    let grid = bracketing_grid(bot, amplitude, range, BRACKETING_POINTS);
    let mut job = SweepJob::new(bot, amplitude, grid)?.interactive();
    while job.step() {}
    let changes = sign_changes(job.reports());
    let mut search = CrossingSearch::new(bot, amplitude)?;
    let outcomes = search.refine_all(&changes);
    let crossings = InversionReport::new(bot, outcomes, range, search.evaluations())?;
    let peak = peak_speed(bot, job.reports(), &mut search, Way::Forward);
    let peak_backward = peak_speed(bot, job.reports(), &mut search, Way::Backward);
    Ok((
        Quantities {
            f_inv_loaded_hz: crossings.f_inv_loaded_hz,
            first_crossing_hz: crossings.first_crossing_hz,
            peak,
            peak_backward,
        },
        search.evaluations(),
    ))
}

/// Which way a peak speed is sought.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Way {
    /// The largest positive `<v>`.
    Forward,
    /// The most negative `<v>`.
    Backward,
}

impl Way {
    /// +1 forward, -1 backward: `<v>` times it is maximised.
    fn sign(self) -> f64 {
        match self {
            Way::Forward => 1.0,
            Way::Backward => -1.0,
        }
    }
}

/// The peak speed `way` from a sweep's `reports` (frequency order), refined on the full
/// model by `search`; `None` when no sample moves that way.
fn peak_speed(
    bot: &BotParams,
    reports: &[PointReport],
    search: &mut CrossingSearch,
    way: Way,
) -> Option<Peak> {
    let sign = way.sign();
    let speed = |r: &PointReport| {
        (r.full.mean_velocity_mm_s)
            .filter(|v| v.is_finite())
            .map(|v| sign * v)
    };
    let (i, grid_speed) = reports
        .iter()
        .enumerate()
        .filter_map(|(i, r)| speed(r).map(|v| (i, v)))
        .max_by(|a, b| a.1.total_cmp(&b.1))?;
    if !(grid_speed > 0.0) {
        return None;
    }
    // The bracket: the neighbouring grid frequencies (the sample's own at an end of the
    // grid), in contact or not: where the curve rises to the edge of contact loss, the
    // peak is at that edge.
    let f_at = |j: Option<usize>| {
        j.and_then(|j| reports.get(j))
            .map_or(reports[i].f_hz, |r| r.f_hz)
    };
    let bracket = (f_at(i.checked_sub(1)), f_at(Some(i + 1)));
    let mut v = |f: f64| (search.mean_w_at(f)).map(|w| sign * w * velocity_scale_mm_s(bot, f));
    let f_mid = reports[i].f_hz;
    let Ok(v_mid) = v(f_mid) else {
        return Some(Peak {
            speed_mm_s: sign * grid_speed,
            f_hz: f_mid,
            at_contact_edge: false,
        });
    };
    let (f_hz, speed, at_contact_edge) = golden_max(bracket, (f_mid, v_mid), &mut v);
    Some(Peak {
        speed_mm_s: sign * speed,
        f_hz,
        at_contact_edge,
    })
}

/// The maximum of `v` on (a, b) by golden-section search to [`PEAK_TOLERANCE`], starting
/// from the best point known, `best`: (f, v(f), whether an evaluation failed). A failed
/// evaluation (the orbit lost contact or did not converge) counts as minus infinity, so
/// the search closes in on the edge of the frequencies with an orbit in contact.
fn golden_max<E>(
    (mut a, mut b): (f64, f64),
    mut best: (f64, f64),
    v: &mut impl FnMut(f64) -> Result<f64, E>,
) -> (f64, f64, bool) {
    const INV_PHI: f64 = 0.618_033_988_749_894_8;
    let tolerance = PEAK_TOLERANCE * b.abs().max(a.abs());
    let mut failed = false;
    let mut probe = |f: f64, best: &mut (f64, f64), failed: &mut bool| match v(f) {
        Ok(value) => {
            if value > best.1 {
                *best = (f, value);
            }
            value
        }
        Err(_) => {
            *failed = true;
            f64::NEG_INFINITY
        }
    };
    let mut c = b - INV_PHI * (b - a);
    let mut d = a + INV_PHI * (b - a);
    let mut vc = probe(c, &mut best, &mut failed);
    let mut vd = probe(d, &mut best, &mut failed);
    for _ in 0..MAX_PEAK_EVALUATIONS {
        if (b - a).abs() <= tolerance {
            break;
        }
        if vc >= vd {
            (b, d, vd) = (d, c, vc);
            c = b - INV_PHI * (b - a);
            vc = probe(c, &mut best, &mut failed);
        } else {
            (a, c, vc) = (c, d, vd);
            d = a + INV_PHI * (b - a);
            vd = probe(d, &mut best, &mut failed);
        }
    }
    (best.0, best.1, failed)
}

/// The row of `parameter`: its outcome, and the orbits solved for it.
fn row(
    request: &SensitivityRequest,
    parameter: SensitivityParameter,
    base: &Quantities,
) -> Result<(SensitivityRow, usize), ParamError> {
    let from = parameter.value(&request.bot);
    let to = from * STEP_FACTOR;
    let (outcome, evaluations) = match BotParams::from_ui_values(&parameter.with(&request.bot, to))
    {
        Ok(bot) => {
            let range = (request.f_min_hz, request.f_max_hz);
            let (q, evaluations) = quantities(&bot, request.amplitude, range)?;
            let peak = |q: &Quantities| q.peak.map(|p| p.speed_mm_s);
            let backward = |q: &Quantities| q.peak_backward.map(|p| p.speed_mm_s);
            let outcome = RowOutcome::Computed {
                f_inv_loaded_hz: Change::of(Some(base.f_inv_loaded_hz), Some(q.f_inv_loaded_hz)),
                first_crossing_hz: Change::of(base.first_crossing_hz, q.first_crossing_hz),
                peak_speed_mm_s: Change::of(peak(base), peak(&q)),
                peak_f_hz: q.peak.map(|p| p.f_hz),
                peak_backward_speed_mm_s: Change::of(backward(base), backward(&q)),
                peak_backward_f_hz: q.peak_backward.map(|p| p.f_hz),
            };
            (outcome, evaluations)
        }
        Err(ParamError::OutOfRange { max, .. }) => (RowOutcome::OutOfRange { value: to, max }, 0),
        Err(ParamError::BristlesCollapse {
            stiffness_nm,
            min_stiffness_nm,
        }) => (
            RowOutcome::Collapses {
                stiffness_mnm: stiffness_nm * 1e3,
                min_stiffness_mnm: min_stiffness_nm * 1e3,
            },
            0,
        ),
        Err(e) => return Err(e),
    };
    let key = parameter.key();
    Ok((
        SensitivityRow {
            parameter,
            flag: key.cli_flag(),
            unit: key.range().unit,
            from,
            to,
            text: outcome.to_string(),
            outcome,
        },
        evaluations,
    ))
}

/// The sensitivities of `request`'s design; `observe` is told after each bot. Errors only
/// for an invalid design or amplitude.
pub fn sensitivities(
    request: &SensitivityRequest,
    observe: &mut dyn FnMut(SensitivityProgress),
) -> Result<SensitivityReport, ParamError> {
    let bot = BotParams::from_ui_values(&request.bot)?;
    request.amplitude.validate()?;
    let range = (request.f_min_hz, request.f_max_hz);
    let total = 1 + SensitivityParameter::ALL.len();
    let (base, mut evaluations) = quantities(&bot, request.amplitude, range)?;
    observe(SensitivityProgress { done: 1, total });
    let mut rows = Vec::with_capacity(SensitivityParameter::ALL.len());
    for (i, parameter) in SensitivityParameter::ALL.into_iter().enumerate() {
        let (r, n) = row(request, parameter, &base)?;
        evaluations += n;
        rows.push(r);
        observe(SensitivityProgress { done: 2 + i, total });
    }
    Ok(SensitivityReport {
        step_percent: STEP_PERCENT,
        base,
        rows,
        f_min_hz: request.f_min_hz,
        f_max_hz: request.f_max_hz,
        evaluations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn golden_section_finds_the_maximum_of_a_parabola() {
        let mut v = |f: f64| Ok::<f64, ()>(3.0 - (f - 12.345).powi(2));
        let (f, value, failed) = golden_max((12.0, 12.5), (12.25, 2.99), &mut v);
        assert!(!failed);
        assert!((f - 12.345).abs() < 1e-5, "{f}");
        assert!((value - 3.0).abs() < 1e-10, "{value}");
    }

    #[test]
    fn golden_section_closes_in_on_the_edge_where_evaluations_fail() {
        let mut v = |f: f64| {
            if f > 12.3 {
                Err(())
            } else {
                Ok(3.0 - (f - 12.345).powi(2))
            }
        };
        let (f, _, failed) = golden_max((12.0, 12.5), (12.1, 2.9), &mut v);
        assert!(failed);
        assert!(f <= 12.3 && f > 12.3 - 1e-5, "{f}");
    }

    #[test]
    fn changes_are_value_difference_and_percent() {
        let c = Change::of(Some(10.0), Some(11.0));
        assert_eq!(c.value, Some(11.0));
        assert!((c.change.unwrap_or(0.0) - 1.0).abs() < 1e-12);
        assert!((c.percent.unwrap_or(0.0) - 10.0).abs() < 1e-10);
        let none = Change::of(None, Some(11.0));
        assert_eq!(
            (none.value, none.change, none.percent),
            (Some(11.0), None, None)
        );
    }

    #[test]
    fn rows_outside_the_range_or_collapsing_say_so() {
        let near_top = BotUi {
            mass_g: 10.5,
            length_mm: 8.0,
            mu: 5.0,
            stiffness_mnm: 3.5,
            alpha_deg: 85.0,
            gravity: 9.81,
            friction_limit: crate::model::params::ABSENT,
        };
        let request = SensitivityRequest {
            bot: BotUi {
                stiffness_mnm: 100.0,
                ..near_top
            },
            amplitude: Amplitude::Eta(0.1),
            f_min_hz: 1.0,
            f_max_hz: 60.0,
        };
        let base = Quantities {
            f_inv_loaded_hz: 1.0,
            first_crossing_hz: None,
            peak: None,
            peak_backward: None,
        };
        let (r, _) = row(&request, SensitivityParameter::Angle, &base).expect("a row");
        assert!(matches!(r.outcome, RowOutcome::OutOfRange { max, .. } if max == 89.0));
        // M g L just below k (pi/2 - alpha): 10% more mass collapses the bristles.
        let light = BotUi {
            alpha_deg: 35.2,
            ..near_top
        };
        let k = light.stiffness_mnm * 1e-3;
        let free = std::f64::consts::FRAC_PI_2 - 35.2f64.to_radians();
        let mass_g = 0.95 * k * free / (9.81 * 8e-3) * 1e3;
        let request = SensitivityRequest {
            bot: BotUi { mass_g, ..light },
            ..request
        };
        let (r, _) = row(&request, SensitivityParameter::Mass, &base).expect("a row");
        assert!(matches!(r.outcome, RowOutcome::Collapses { .. }), "{r:?}");
        assert!(r.text.contains("collapses"), "{}", r.text);
    }
}
