//! The explorer's state and everything it shows, computed without any browser type.
//!
//! [`Settings`] are what the user set (UI units). [`Session`] turns valid settings into the
//! read-outs, the closed-form curves, the full-model curve ([`FullCurve`]: advanced one
//! frequency at a time on the spot, or filled with points solved in workers), the chart
//! data and the bot's motion. [`Session::change`] recomputes only what new settings
//! change: the full-model and closed-form curves and the contact limits are kept when only
//! f, the units or the amplitude that is not held change. The chart's curves are against
//! f or, with [`Session::set_x`], against another parameter (the page's `#x-axis`), whose
//! current value then only moves the marker as f does.

use super::full_curve::{FullCurve, FullCurveError, FullCurveKey, ParameterAxis};
use super::readouts::{HoverStatus, HoverValues, Readouts};
use crate::draw::animation::BotMotion;
use crate::draw::axes::XQuantity;
use crate::draw::contact_limit::ContactLimitData;
use crate::draw::time_series::TimeSeries;
use crate::draw::validity::strong_shaking_spans;
use crate::draw::{ChartData, FullSample};
use crate::error::ParamError;
use crate::format::significant;
use crate::jobs::settings::{eta_from_a, AmplitudeMode, Settings};
use crate::jobs::vary::VariedParameter;
use crate::model::asymptotic::w_star;
use crate::model::groups::{velocity_scale_mm_s, Groups};
use crate::model::loaded::w_star_loaded;
use crate::model::params::{Amplitude, BotParams, Drive};
use crate::model::registry::{Part, SettingKey};
use crate::orbit::collocation::PeriodicOrbit;
use crate::orbit::contact_limit::{linear_contact_limit, LimitKind};
use crate::orbit::hybrid::HybridOrbit;
use crate::report::point::FullStatus;
use crate::report::point::{BotSummary, PointReport};
use crate::report::Units;
use serde::Serialize;
use std::f64::consts::TAU;

pub use super::full_curve::FULL_CURVE_POINTS;
/// Frequencies of the full model's contact-limit curve (each costs a root search).
pub const CONTACT_LIMIT_POINTS: usize = 30;
/// Samples of the time-series panel over one period.
pub const TIME_SERIES_POINTS: usize = 241;
/// Frequencies of the closed-form curves (cheap, so dense).
pub const CLOSED_FORM_POINTS: usize = 600;
/// The paper's experimental finding (Sec. 3.2): forward below 10 Hz, backward above 18 Hz.
pub const EXPERIMENT_BANDS: [(f64, f64, &str); 2] = [
    (0.0, 10.0, "experiment: forward"),
    (18.0, f64::INFINITY, "experiment: backward"),
];

/// Valid settings turned into everything the page shows.
#[derive(Debug, Clone)]
pub struct Session {
    settings: Settings,
    bot: BotParams,
    summary: BotSummary,
    readouts: Readouts,
    orbit: Option<PeriodicOrbit>,
    /// The orbit past contact loss, when it exists (for the time-series panel only).
    lost_orbit: Option<PeriodicOrbit>,
    /// The hybrid model's motion where contact is lost, when it has one (the bot hops).
    hybrid: Option<HybridOrbit>,
    /// Whether the point loses contact and its hybrid motion is still to come from a
    /// worker ([`Session::apply_hybrid`]).
    hybrid_pending: bool,
    /// Whether the point was not converged at the interactive effort and the CLI's answer
    /// is still to come from a worker ([`Session::apply_retry`]).
    retry_pending: bool,
    motion: BotMotion,
    /// Whether the orbit was continued from the previous setting's (`jobs::branches`).
    continued: bool,
    /// The full model's contact limits from the worker: (f, eta_max, which boundary).
    contact_samples: Vec<(f64, Option<f64>, LimitKind)>,
    /// Frequencies where the worker's contact-limit search gave no limit (Hz): over its
    /// budget, or failed with a named reason.
    contact_not_computed: Vec<f64>,
    /// The paper's formula and the loaded linearisation over the chart's range.
    closed: ClosedForms,
    /// The full-model curve (its key leaves out f and the units).
    curve: FullCurve,
    /// The parameter along the chart's horizontal axis.
    x: VariedParameter,
}

/// What the contact-limit curve depends on: the bot and the chart's range.
fn contact_key(s: &Session) -> (BotParams, f64, f64) {
    (s.bot, s.settings.f_min_hz, s.settings.f_max_hz)
}

/// Everything of a session that depends on the current frequency (the point, its orbit
/// and the bot's motion).
struct PointParts {
    readouts: Readouts,
    orbit: Option<PeriodicOrbit>,
    lost_orbit: Option<PeriodicOrbit>,
    hybrid_pending: bool,
    retry_pending: bool,
    motion: BotMotion,
    continued: bool,
}

impl PointParts {
    /// The point at `settings`, its orbit continued from `previous` (the previous
    /// setting's orbit and frequency, same bot and amplitude) where two orbits coexist.
    fn new(
        settings: &Settings,
        bot: &BotParams,
        summary: &BotSummary,
        previous: Option<(&PeriodicOrbit, f64)>,
    ) -> Result<Self, ParamError> {
        let drive = Drive {
            freq_hz: settings.freq_hz(),
            amplitude: settings.amplitude(),
        };
        let (mut point, orbit, continued) =
            crate::jobs::branches::point_from(bot, summary, &drive, previous)?;
        let motion = BotMotion::new(
            bot,
            settings.freq_hz(),
            point.amplitude_mm,
            orbit.as_ref(),
            velocity_scale_mm_s(bot, settings.freq_hz()),
        );
        let lost_orbit = if orbit.is_none() && point.full.status == FullStatus::ContactLost {
            super::hopping::lost_contact_orbit(bot, &mut point)
        } else {
            None
        };
        // The hybrid model's motion comes later, from a worker (explorer::current_hybrid).
        let hybrid_pending = orbit.is_none() && point.full.status == FullStatus::ContactLost;
        // Not converged at the interactive effort: solved again as the CLI does, in a
        // worker (explorer::current_retry); the read-outs say so meanwhile.
        let retry_pending = point.full.status == FullStatus::NotConverged;
        let mut readouts = Readouts::new(point, bot.friction_limit);
        if retry_pending {
            readouts.solving_again();
        }
        Ok(PointParts {
            readouts,
            retry_pending,
            orbit,
            lost_orbit,
            hybrid_pending,
            motion,
            continued,
        })
    }
}

impl Session {
    /// Validate and compute everything but the full-model curve (which
    /// [`Session::advance`] computes one frequency at a time, or
    /// [`Session::push_full_points`] receives from elsewhere).
    pub fn new(settings: Settings) -> Result<Self, ParamError> {
        let bot = settings.validate()?;
        let summary = BotSummary::new(&bot)?;
        let key = FullCurveKey::of(&settings, &bot);
        let curve = FullCurve::new(key)?;
        let parts = PointParts::new(&settings, &bot, &summary, None)?;
        let closed = closed_form_curves(&key, settings.units);
        Ok(Session {
            continued: parts.continued,
            lost_orbit: parts.lost_orbit,
            hybrid: None,
            hybrid_pending: parts.hybrid_pending,
            retry_pending: parts.retry_pending,
            contact_samples: Vec::new(),
            contact_not_computed: Vec::new(),
            readouts: parts.readouts,
            settings,
            bot,
            summary,
            orbit: parts.orbit,
            motion: parts.motion,
            closed,
            curve,
            x: VariedParameter::Frequency,
        })
    }

    /// Draw the chart against `x` (f, k, alpha, L, M, mu or eta) with the other settings
    /// fixed: a new full-model curve and closed forms unless `x` is already the axis. On
    /// an error (no valid point in the whole range) the session stays as it was.
    pub fn set_x(&mut self, x: VariedParameter) -> Result<(), ParamError> {
        if x == self.x {
            return Ok(());
        }
        let key = FullCurveKey::against(&self.settings, &self.bot, x);
        let curve = FullCurve::new(key)?;
        self.closed = closed_form_curves(&key, self.settings.units);
        self.x = x;
        self.curve = curve;
        Ok(())
    }

    /// The parameter along the chart's horizontal axis.
    pub fn x(&self) -> VariedParameter {
        self.x
    }

    /// Move to new `settings`, recomputing only what they change: the current point
    /// always; the full-model curve only when the bot, the held amplitude or the chart's
    /// range changed (not for f or the units: the sweep holds the amplitude, units only
    /// rescale); the closed-form curves when that or the units changed; the contact
    /// limits are kept while the bot and the range stay. Invalid settings leave the
    /// session as it was.
    pub fn change(&mut self, settings: Settings) -> Result<(), ParamError> {
        let bot = settings.validate()?;
        let summary = BotSummary::new(&bot)?;
        let key = FullCurveKey::against(&settings, &bot, self.x);
        let same_curve = *self.curve.key() == key;
        let new_curve = if same_curve {
            None
        } else {
            Some(FullCurve::new(key)?)
        };
        let previous = (bot == self.bot && settings.amplitude() == self.settings.amplitude())
            .then(|| self.orbit.as_ref().map(|o| (o, self.settings.freq_hz())))
            .flatten();
        let parts = PointParts::new(&settings, &bot, &summary, previous)?;
        let closed_forms = (!same_curve || settings.units != self.settings.units)
            .then(|| closed_form_curves(&key, settings.units));
        let old_contact = contact_key(self);
        // Nothing below can fail: the session changes as a whole.
        self.settings = settings;
        self.bot = bot;
        self.summary = summary;
        self.readouts = parts.readouts;
        self.orbit = parts.orbit;
        self.lost_orbit = parts.lost_orbit;
        self.hybrid = None;
        self.hybrid_pending = parts.hybrid_pending;
        self.retry_pending = parts.retry_pending;
        self.motion = parts.motion;
        self.continued = parts.continued;
        if let Some(curve) = new_curve {
            self.curve = curve;
        }
        if let Some(closed) = closed_forms {
            self.closed = closed;
        }
        if contact_key(self) != old_contact {
            self.contact_samples.clear();
            self.contact_not_computed.clear();
        }
        Ok(())
    }

    /// Whether a worker's answer for frequency `f_hz` (Hz) and `eta` is for the current
    /// point (the same numbers, bit for bit), not for an older setting.
    fn is_current_point(&self, f_hz: f64, eta: f64) -> bool {
        let point = &self.readouts.point;
        f_hz.to_bits() == point.f_hz.to_bits() && eta.to_bits() == point.eta.to_bits()
    }

    /// Whether the current point loses contact and its hybrid-model motion has not yet
    /// arrived from a worker.
    pub fn hybrid_pending(&self) -> bool {
        self.hybrid_pending
    }

    /// Take the hybrid model's motion at the current point, found by a worker
    /// ([`super::current_hybrid::current_hybrid_for`] of these settings): the read-outs,
    /// the bot's motion and the time series then show it. Returns false, changing nothing,
    /// when nothing is pending or `found` is for another point (an older setting).
    pub fn apply_hybrid(&mut self, found: &super::current_hybrid::CurrentHybrid) -> bool {
        if !self.hybrid_pending || !self.is_current_point(found.f_hz, found.eta) {
            return false;
        }
        let mut point = self.readouts.point.clone();
        let scale = velocity_scale_mm_s(&self.bot, point.f_hz);
        match found.orbit(&self.bot) {
            Some(orbit) => {
                point.full.hybrid =
                    crate::report::hopping::HybridReport::of_hybrid_orbit(&orbit, scale);
                self.motion = self.motion.clone().with_hybrid(&orbit, scale);
                self.hybrid = Some(orbit);
            }
            None => point.full.hybrid.regime_message = found.message.clone(),
        }
        self.readouts = Readouts::new(point, self.bot.friction_limit);
        self.hybrid_pending = false;
        true
    }

    /// Whether the current point was not converged at the interactive effort and the
    /// CLI's answer has not yet arrived from a worker.
    pub fn retry_pending(&self) -> bool {
        self.retry_pending
    }

    /// Take the current point as the CLI's `point` solves it, found by a worker
    /// ([`super::current_retry::current_retry_for`] of these settings): the read-outs
    /// then show the CLI's status, messages, `<w>` and regime, and where the orbit keeps
    /// contact the bot and the time series show it. Returns false, changing nothing, when
    /// nothing is pending or `found` is for another point (an older setting) or does not
    /// read.
    pub fn apply_retry(&mut self, found: &super::current_retry::CurrentRetry) -> bool {
        let same = self.is_current_point(found.f_hz, found.eta);
        let record = found.full_record();
        let Some(record) = record.filter(|_| self.retry_pending && same) else {
            return false;
        };
        let mut point = self.readouts.point.clone();
        let f = point.f_hz;
        let scale = velocity_scale_mm_s(&self.bot, f);
        point.full = record.full_model(scale);
        point.full.message = found.message.clone();
        point.full.hybrid.regime_message = found.regime_message.clone();
        if let Some(orbit) = found.orbit(&self.bot) {
            self.motion = BotMotion::new(&self.bot, f, point.amplitude_mm, Some(&orbit), scale);
            self.orbit = Some(orbit);
            self.lost_orbit = None;
        } else if let Some(hybrid) = found.hybrid_orbit(&self.bot) {
            // Contact lost: the bot hops as the hybrid model moves.
            self.motion = self.motion.clone().with_hybrid(&hybrid, scale);
            self.hybrid = Some(hybrid);
        }
        self.readouts = Readouts::new(point, self.bot.friction_limit);
        self.retry_pending = false;
        true
    }

    /// mm/s per unit of normalised w at `f` (1 in normalised units).
    pub(crate) fn unit_factor(bot: &BotParams, f: f64, units: Units) -> f64 {
        super::full_curve::unit_factor(bot, f, units)
    }

    /// The settings (UI units).
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// The validated bot (SI units).
    pub fn bot(&self) -> &BotParams {
        &self.bot
    }

    /// What depends on the bot only (inversion frequencies, loaded angle).
    pub fn summary(&self) -> &BotSummary {
        &self.summary
    }

    /// The read-outs at the current frequency.
    pub fn readouts(&self) -> &Readouts {
        &self.readouts
    }

    /// The full model's orbit at the current frequency, when it stays in contact.
    pub fn orbit(&self) -> Option<&PeriodicOrbit> {
        self.orbit.as_ref()
    }

    /// Whether the current orbit was continued from the previous setting's (where two
    /// stable orbits coexist, the bot stays on the branch it was on).
    pub fn orbit_continued(&self) -> bool {
        self.continued
    }

    /// The bot's motion at the current frequency, for the animation.
    pub fn motion(&self) -> &BotMotion {
        &self.motion
    }

    /// Solve the next frequency of the full-model curve on the spot (the page's
    /// fallback when it has no workers); false when the curve is complete.
    pub fn advance(&mut self) -> bool {
        self.curve.advance()
    }

    /// Record full-model points solved elsewhere (see [`FullCurve::push`]); returns how
    /// many were new. Points of another curve (older settings) are refused.
    pub fn push_full_points(&mut self, numbers: &[f64]) -> Result<usize, FullCurveError> {
        self.curve.push(numbers)
    }

    /// The full-model curve.
    pub fn full_curve(&self) -> &FullCurve {
        &self.curve
    }

    /// True when every frequency of the full sweep has been solved.
    pub fn is_complete(&self) -> bool {
        self.curve.is_complete()
    }

    /// (done, total) frequencies of the full sweep.
    pub fn progress(&self) -> (usize, usize) {
        self.curve.progress()
    }

    /// Full-sweep reports computed so far, in frequency order (for export).
    pub fn full_reports(&self) -> impl Iterator<Item = &PointReport> {
        self.curve.reports()
    }

    /// Everything the chart shows, in the chart's units.
    pub fn chart_data(&self) -> ChartData {
        if let Some(axis) = self.curve.key().along {
            return self.axis_chart_data(&axis);
        }
        ChartData {
            x: XQuantity::FREQUENCY,
            f_min_hz: self.settings.f_min_hz,
            f_max_hz: self.settings.f_max_hz,
            units: self.settings.units,
            paper: self.closed.paper.clone(),
            loaded: self.closed.loaded.clone(),
            strong_shaking: self.closed.strong_shaking.clone(),
            full: self.curve.progressive_samples(self.settings.units),
            full_total: self.curve.frequencies().len(),
            f_inv_hz: self.summary.f_inv_hz,
            f_inv_loaded_hz: self.summary.f_inv_loaded_hz,
            f_current_hz: self.settings.freq_hz(),
            bands: if super::presets::is_paper_prototype(&self.bot) {
                EXPERIMENT_BANDS.to_vec()
            } else {
                Vec::new()
            },
            full_crossings_hz: Vec::new(),
            x_gaps: Vec::new(),
            pinned: Vec::new(),
            pins_hidden: 0,
            hopping: self.curve.hopping_samples(self.settings.units),
            branches: Default::default(),
        }
    }

    /// The chart against another parameter: its slider range across, a marker at its
    /// current value and rings at the full model's sign changes in it; no f-only markers
    /// (the inversion frequencies, the experimental bands).
    fn axis_chart_data(&self, axis: &ParameterAxis) -> ChartData {
        let units = self.settings.units;
        let full = self.curve.progressive_samples(units);
        let step = (axis.to - axis.from) / (FULL_CURVE_POINTS - 1) as f64;
        let widen = |a: f64, b: f64| {
            let (lo, hi) = (axis.from.min(axis.to), axis.from.max(axis.to));
            ((a - 0.5 * step).max(lo), (b + 0.5 * step).min(hi))
        };
        ChartData {
            x: x_quantity(axis.parameter),
            f_min_hz: axis.from,
            f_max_hz: axis.to,
            units,
            paper: self.closed.paper.clone(),
            loaded: self.closed.loaded.clone(),
            strong_shaking: self.closed.strong_shaking.clone(),
            full_crossings_hz: sign_changes(&full),
            full,
            full_total: self.curve.frequencies().len(),
            f_inv_hz: f64::NAN,
            f_inv_loaded_hz: f64::NAN,
            f_current_hz: self.settings.get(axis.parameter.key()),
            bands: Vec::new(),
            x_gaps: self
                .curve
                .gaps()
                .iter()
                .map(|g| {
                    let (a, b) = widen(g.from, g.to);
                    (a, b, g.reason.clone())
                })
                .collect(),
            pinned: Vec::new(),
            pins_hidden: 0,
            hopping: self.curve.hopping_samples(units),
            branches: Default::default(),
        }
    }

    /// One period of the current orbit in physical units (also past contact loss, when
    /// that orbit exists), or None.
    pub fn time_series(&self) -> Option<TimeSeries> {
        if let Some(h) = &self.hybrid {
            return super::hopping::hybrid_time_series(h, &self.bot, self.settings.freq_hz());
        }
        let o = self.orbit.as_ref().or(self.lost_orbit.as_ref())?;
        let [theta, _, w, n] = o.series();
        let f = self.settings.freq_hz();
        let scale = velocity_scale_mm_s(&self.bot, f);
        let eps = o.groups.epsilon;
        let m = TIME_SERIES_POINTS;
        let taus: Vec<f64> = (0..m).map(|j| TAU * j as f64 / (m - 1) as f64).collect();
        Some(TimeSeries {
            t_ms: taus.iter().map(|t| t / (TAU * f) * 1e3).collect(),
            phi_deg: taus
                .iter()
                .map(|&t| (eps * theta.eval(t)).to_degrees())
                .collect(),
            n: taus.iter().map(|&t| n.eval(t)).collect(),
            velocity_mm_s: taus.iter().map(|&t| scale * w.eval(t)).collect(),
            mean_velocity_mm_s: scale * o.mean_w,
            contact: o.n_min > 0.0,
            f_hz: f,
            flights_ms: Vec::new(),
        })
    }

    /// Frequencies at which the page asks for the full model's contact limit.
    pub fn contact_frequencies(&self) -> Vec<f64> {
        let (f0, f1) = (self.settings.f_min_hz, self.settings.f_max_hz);
        let n = CONTACT_LIMIT_POINTS;
        (0..n)
            .map(|i| f0 + (f1 - f0) * i as f64 / (n - 1) as f64)
            .collect()
    }

    /// Record a contact limit computed elsewhere (a worker) for frequency `f`, where
    /// contact is lost.
    pub fn push_contact_limit(&mut self, f: f64, eta_max: Option<f64>) {
        self.push_contact_limit_of_kind(f, eta_max, LimitKind::ContactLost);
    }

    /// Record a contact limit computed elsewhere (a worker) for frequency `f`, with the
    /// boundary that ends the family of orbits there (ignored without `eta_max`).
    pub fn push_contact_limit_of_kind(&mut self, f: f64, eta_max: Option<f64>, kind: LimitKind) {
        if f.is_finite() && eta_max.is_none_or(|e| e.is_finite() && e >= 0.0) {
            // One sample per frequency: a repeated report replaces the earlier one.
            self.contact_samples.retain(|(g, _, _)| *g != f);
            self.contact_not_computed.retain(|g| *g != f);
            self.contact_samples.push((f, eta_max, kind));
            self.contact_samples.sort_by(|a, b| a.0.total_cmp(&b.0));
        }
    }

    /// Record that the worker's contact-limit search gave no limit at frequency `f` (it
    /// ran out of its budget, or failed with a named reason): the chart shows a gap there.
    pub fn push_contact_not_computed(&mut self, f: f64) {
        if f.is_finite() {
            self.contact_samples.retain(|(g, _, _)| *g != f);
            if !self.contact_not_computed.contains(&f) {
                self.contact_not_computed.push(f);
                self.contact_not_computed.sort_by(f64::total_cmp);
            }
        }
    }

    /// The contact-limit chart's data: the loaded linearisation's limit (dense), the full
    /// model's limits received so far and the drive's eta, over the chart's range.
    pub fn contact_limit_data(&self) -> ContactLimitData {
        let (f0, f1) = (self.settings.f_min_hz, self.settings.f_max_hz);
        let n = 300;
        let amplitude = self.settings.amplitude();
        let mut linear = Vec::with_capacity(n);
        let mut drive = Vec::with_capacity(n);
        for i in 0..n {
            let f = f0 + (f1 - f0) * i as f64 / (n - 1) as f64;
            let g = Groups::new(&self.bot, f, 0.0);
            if let Some(l) = linear_contact_limit(&g) {
                linear.push((f, l));
            }
            let eta = match amplitude {
                Amplitude::Eta(e) => e,
                Amplitude::ShakerMm(a) => eta_from_a(a, f, self.bot.gravity),
            };
            drive.push((f, eta.abs()));
        }
        ContactLimitData {
            f_min_hz: f0,
            f_max_hz: f1,
            linear,
            full: self.contact_samples.iter().map(|s| (s.0, s.1)).collect(),
            full_kinds: self
                .contact_samples
                .iter()
                .map(|s| s.1.map(|_| s.2))
                .collect(),
            not_computed: self.contact_not_computed.clone(),
            full_total: CONTACT_LIMIT_POINTS,
            drive,
            f_current_hz: self.settings.freq_hz(),
        }
    }

    /// The three models' curves as CSV, with a header naming units and parameters;
    /// against another parameter, its column first.
    pub fn curves_csv(&self) -> String {
        if self.x != VariedParameter::Frequency {
            return self.axis_csv();
        }
        let s = &self.settings;
        let mut out = format!(
            "# bristlebot explorer export: mean velocity of a bristle bot against shaker frequency\n\
             # parameters: {}, {}\n\
             # f_inv = {} Hz (paper), f_inv_loaded = {} Hz\n\
             # columns: f_hz [Hz], eta [1], amplitude_mm [mm], w_star and w_star_loaded [1, the \
             coefficients of eta²], mean_w [1, full model <w>], mean_velocity_mm_s [mm/s, full \
             model], w_star_velocity_mm_s and w_star_loaded_velocity_mm_s [mm/s, eta² w* and \
             eta² w*_loaded scaled], n_min [1], contact, status, then the hybrid model's regime, \
             flight_fraction [1], period_multiple, regime_mean_w [1], regime_mean_velocity_mm_s \
             [mm/s] (contact where the orbit keeps contact; past contact loss the hybrid \
             model's, from the sweep workers' hopping pass, empty until it arrives)\n",
            SettingKey::of_part(Part::Bot)
                .filter(|key| !key.setting().is_absent(s.get(*key)))
                .map(|key| stated(s, key))
                .collect::<Vec<_>>()
                .join(", "),
            match s.mode() {
                AmplitudeMode::Eta => format!("eta = {} held fixed", s.eta()),
                AmplitudeMode::ShakerMm => format!("A = {} mm held fixed", s.amplitude_mm()),
            },
            self.summary.f_inv_hz,
            self.summary.f_inv_loaded_hz,
        );
        out.push_str(crate::report::point::CSV_HEADER);
        out.push('\n');
        for r in self.curve.reports() {
            out.push_str(&r.csv_row());
            out.push('\n');
        }
        out
    }

    /// The curves against another parameter as CSV: what is held, the units, the
    /// varied column first (as `bristlebot curve --vary` writes it).
    fn axis_csv(&self) -> String {
        use super::full_curve::{axis_csv_header, axis_csv_row, axis_csv_units};
        let s = &self.settings;
        let x = self.x;
        let fixed: Vec<String> = SettingKey::of_part(Part::Bot)
            .chain([SettingKey::Frequency])
            .filter(|key| *key != x.key() && !key.setting().is_absent(s.get(*key)))
            .map(|key| stated(s, key))
            .collect();
        let held = match (s.mode(), x) {
            (_, VariedParameter::Eta) => "eta varied".to_string(),
            (AmplitudeMode::Eta, _) => format!("eta = {} held fixed", s.eta()),
            (AmplitudeMode::ShakerMm, _) => format!("A = {} mm held fixed", s.amplitude_mm()),
        };
        let mut out = format!(
            "# bristlebot explorer export: mean velocity of a bristle bot against {} ({})\n\
             # fixed: {}, {held}\n{}\n{}\n",
            x.flag_name(),
            x.label(),
            fixed.join(", "),
            axis_csv_units(x),
            axis_csv_header(x),
        );
        for (v, r) in self.curve.reports_with_values() {
            out.push_str(&axis_csv_row(v, r));
            out.push('\n');
        }
        out
    }

    /// Settings, read-outs and the URL query as one JSON document.
    pub fn state_json(&self) -> String {
        #[derive(Serialize)]
        struct State<'a> {
            tool: &'static str,
            query: String,
            settings: &'a Settings,
            readouts: &'a Readouts,
        }
        serde_json::to_string_pretty(&State {
            tool: "bristlebot explorer",
            query: crate::explorer::query::to_query(&self.settings),
            settings: &self.settings,
            readouts: &self.readouts,
        })
        .unwrap_or_default()
    }

    /// The curves' values at frequency `f` in the chart's units; against another
    /// parameter, at value `f` of it (the box's first line then names it).
    pub fn values_at(&self, f: f64) -> Option<HoverValues> {
        let (f0, f1, bot, freq_hz, amplitude) = match &self.curve.key().along {
            None => (
                self.settings.f_min_hz,
                self.settings.f_max_hz,
                self.bot,
                f,
                self.settings.amplitude(),
            ),
            Some(axis) => {
                let p = axis.point_at(f).ok()?;
                let (lo, hi) = (axis.from.min(axis.to), axis.from.max(axis.to));
                (lo, hi, p.bot, p.drive.freq_hz, p.drive.amplitude)
            }
        };
        if !(f >= f0 && f <= f1) {
            return None;
        }
        let eta = amplitude.eta_at(freq_hz, bot.gravity).ok()?;
        let g = Groups::new(&bot, freq_hz, eta);
        let unit = Self::unit_factor(&bot, freq_hz, self.settings.units);
        let samples = self.curve.samples(self.settings.units);
        let i = samples.partition_point(|(fi, _)| *fi < f);
        let full = if i == 0 || i >= samples.len() {
            match samples.get(i) {
                Some((fi, FullSample::Value(v))) if (*fi - f).abs() < 1e-12 => {
                    (Some(*v), HoverStatus::Ok)
                }
                _ if !self.is_complete() => (None, HoverStatus::Computing),
                _ => (None, HoverStatus::OutsideSweep),
            }
        } else {
            match (samples[i - 1], samples[i]) {
                ((fa, FullSample::Value(a)), (fb, FullSample::Value(b))) => {
                    (Some(a + (b - a) * (f - fa) / (fb - fa)), HoverStatus::Ok)
                }
                ((_, FullSample::ContactLost), _) | (_, (_, FullSample::ContactLost)) => {
                    (None, HoverStatus::ContactLost)
                }
                ((_, FullSample::ForceBalanceSingular), _)
                | (_, (_, FullSample::ForceBalanceSingular)) => {
                    (None, HoverStatus::ForceBalanceSingular)
                }
                _ => (None, HoverStatus::NotConverged),
            }
        };
        let paper = eta * eta * w_star(&g) * unit;
        let loaded = eta * eta * w_star_loaded(&g)? * unit;
        let mut values = HoverValues::new(freq_hz, (paper, loaded), full, self.settings.units);
        if values.full_status == HoverStatus::ContactLost {
            if let Some(line) = hopping_hover_line(&self.curve, f, self.settings.units) {
                values.lines[3] = line;
            }
        }
        if self.x != VariedParameter::Frequency {
            let x = x_quantity(self.x);
            values.lines[0] = format!("{} = {}", x.symbol, x.value_text(f));
        }
        Some(values)
    }
}

/// The hover's line on the full model at `x` (a frequency, or a value of the chart's
/// parameter) between contact-lost points: the hybrid model's motion there (interpolated
/// between two neighbours with one), or why it has none; None before the hopping pass
/// reached the nearest point.
fn hopping_hover_line(curve: &FullCurve, x: f64, units: Units) -> Option<String> {
    use super::hopping::HoppingOutcome;
    let reports = curve.reports_with_values();
    let i = reports.partition_point(|(xi, _)| *xi < x);
    let neighbours = [i.checked_sub(1), Some(i)].map(|j| j.and_then(|j| reports.get(j)));
    let nearest = neighbours
        .iter()
        .flatten()
        .filter(|(_, r)| r.full.status == FullStatus::ContactLost)
        .min_by(|a, b| (a.0 - x).abs().total_cmp(&(b.0 - x).abs()))?;
    let unit = |r: &PointReport| {
        r.full
            .hybrid
            .regime_mean_velocity_mm_s
            .zip(r.full.hybrid.regime_mean_w)
            .map_or(1.0, |(v, w)| {
                if units == Units::MmPerS && w != 0.0 {
                    v / w
                } else {
                    1.0
                }
            })
    };
    let suffix = units.suffix();
    let h = &nearest.1.full.hybrid;
    if let HoppingOutcome::NoMotion(why) = HoppingOutcome::of_report(h)? {
        return Some(format!("full: hops off, no steady motion: {}", why.plain()));
    }
    let own = h.regime_mean_w? * unit(nearest.1);
    let value = match neighbours {
        [Some((xa, a)), Some((xb, b))] if xb > xa => {
            match (a.full.hybrid.regime_mean_w, b.full.hybrid.regime_mean_w) {
                (Some(wa), Some(wb)) => {
                    let (va, vb) = (wa * unit(a), wb * unit(b));
                    va + (vb - va) * (x - xa) / (xb - xa)
                }
                _ => own,
            }
        }
        _ => own,
    };
    let how = match (h.period_multiple, h.regime_mean_w_std_error) {
        (None, Some(e)) => format!(
            "irregular, ± {}{suffix}",
            significant(e * unit(nearest.1), 2)
        ),
        (Some(m), _) => format!("period {m}"),
        (None, None) => "irregular".to_string(),
    };
    Some(format!(
        "full, hopping: {}{suffix} ({how}, in flight {:.0}%)",
        significant(value, 3),
        100.0 * h.flight_fraction.unwrap_or(0.0)
    ))
}

/// A curve: (frequency in Hz, value in the chart's units) pairs.
type Curve = Vec<(f64, f64)>;

/// The small-shaking curves of a chart: the paper's formula, the loaded linearisation, and
/// where the shaking is too strong for both (`draw::validity`).
#[derive(Debug, Clone)]
struct ClosedForms {
    paper: Curve,
    loaded: Curve,
    strong_shaking: Vec<(f64, f64)>,
}

/// The paper's and the loaded linearisation's curves (eta² w* and eta² w*_loaded) in
/// `units`, over the grid of `key`, and the spans of it where eta is too large for them.
fn closed_form_curves(key: &FullCurveKey, units: Units) -> ClosedForms {
    if let Some(axis) = &key.along {
        return axis_closed_forms(axis, units);
    }
    let (bot, amplitude) = (&key.bot, key.amplitude);
    let mut paper = Vec::with_capacity(CLOSED_FORM_POINTS);
    let mut loaded = Vec::with_capacity(CLOSED_FORM_POINTS);
    let mut etas = Vec::with_capacity(CLOSED_FORM_POINTS);
    for f in key.frequencies(CLOSED_FORM_POINTS) {
        let eta = amplitude.eta_at(f, bot.gravity).unwrap_or(0.0);
        etas.push((f, eta));
        let g = Groups::new(bot, f, eta);
        let unit = Session::unit_factor(bot, f, units);
        paper.push((f, eta * eta * w_star(&g) * unit));
        if let Some(wl) = w_star_loaded(&g) {
            loaded.push((f, eta * eta * wl * unit));
        }
    }
    ClosedForms {
        paper,
        loaded,
        strong_shaking: strong_shaking_spans(&etas),
    }
}

/// The closed-form curves against another parameter, each point at its own bot and drive;
/// values without a valid bot (or without a loaded equilibrium) break the curves (NaN).
fn axis_closed_forms(axis: &ParameterAxis, units: Units) -> ClosedForms {
    let mut paper = Vec::with_capacity(CLOSED_FORM_POINTS);
    let mut loaded = Vec::with_capacity(CLOSED_FORM_POINTS);
    let mut etas = Vec::with_capacity(CLOSED_FORM_POINTS);
    for v in axis.values(CLOSED_FORM_POINTS) {
        let Ok(p) = axis.point_at(v) else {
            paper.push((v, f64::NAN));
            loaded.push((v, f64::NAN));
            continue;
        };
        let (bot, f) = (&p.bot, p.drive.freq_hz);
        let eta = p.drive.amplitude.eta_at(f, bot.gravity).unwrap_or(0.0);
        etas.push((v, eta));
        let g = Groups::new(bot, f, eta);
        let unit = Session::unit_factor(bot, f, units);
        paper.push((v, eta * eta * w_star(&g) * unit));
        loaded.push((
            v,
            w_star_loaded(&g).map_or(f64::NAN, |wl| eta * eta * wl * unit),
        ));
    }
    ClosedForms {
        paper,
        loaded,
        strong_shaking: strong_shaking_spans(&etas),
    }
}

/// Where the full model's samples change sign between two neighbouring values (the zero
/// of the straight line between them): the rings of a chart against another parameter.
fn sign_changes(full: &[(f64, FullSample)]) -> Vec<f64> {
    full.windows(2)
        .filter_map(|pair| match (pair[0], pair[1]) {
            ((xa, FullSample::Value(a)), (xb, FullSample::Value(b)))
                if a != 0.0 && (a < 0.0) != (b < 0.0) =>
            {
                Some(xa + (xb - xa) * a / (a - b))
            }
            _ => None,
        })
        .collect()
}

/// A setting stated in an export's header: "k = 3.5 mN·m" (its URL key, value and
/// plain-text unit).
fn stated(settings: &Settings, key: SettingKey) -> String {
    format!(
        "{} = {} {}",
        key.url_key(),
        crate::format::csv(settings.get(key)),
        key.range().unit
    )
}

/// The bot and f of `settings` as a caption writes them: "k = 3.5 mN·m, α = 35.2°, ...,
/// f = 21 Hz" (symbols and unit signs of the registry).
pub fn caption_of(settings: &Settings) -> String {
    SettingKey::of_part(Part::Bot)
        .chain([SettingKey::Frequency])
        .filter(|key| !key.setting().is_absent(settings.get(*key)))
        .map(|key| {
            let setting = key.setting();
            let value = crate::format::csv(settings.get(key));
            format!("{} = {}", setting.symbol, setting.with_unit(&value))
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// The URL key of the chart's horizontal axis (`f`, `k`, `alpha`, `L`, `M`, `mu`, `eta`;
/// absent for f).
pub const X_KEY: &str = "x";

/// Read the chart's axis `x` from a query (untrusted, with or without '?'): None when the
/// query does not give it; an unknown value is a warning (and None). The first `x` counts.
pub fn parse_x(query: &str) -> (Option<VariedParameter>, Vec<String>) {
    let query = query.strip_prefix('?').unwrap_or(query);
    for pair in query
        .split('&')
        .filter(|p| !p.is_empty())
        .take(super::query::MAX_PAIRS)
    {
        let (raw_key, raw_value) = pair.split_once('=').unwrap_or((pair, ""));
        if super::query::decode_component(raw_key) != X_KEY {
            continue;
        }
        let value = super::query::decode_component(raw_value);
        return match VariedParameter::from_url_key(value.trim()) {
            Some(x) => (Some(x), Vec::new()),
            None => (
                None,
                vec![format!(
                    "x = {} is not one of {}; using the axis f",
                    super::query::quote(&value),
                    VariedParameter::ALL.map(|p| p.url_key()).join(", ")
                )],
            ),
        };
    }
    (None, Vec::new())
}

/// The query pair of the chart's axis to append to the settings' query: `&x=k`, nothing
/// for f (the default).
pub fn x_query(x: VariedParameter) -> String {
    if x == VariedParameter::Frequency {
        String::new()
    } else {
        format!("&{X_KEY}={}", x.url_key())
    }
}

/// The chart's horizontal quantity for `x`: symbol, unit and name as the page writes them.
pub fn x_quantity(x: VariedParameter) -> XQuantity {
    XQuantity::of(x.key())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::explorer::AmplitudeMode;
    use crate::model::registry::SettingKey;

    fn complete(settings: Settings) -> Session {
        let mut s = Session::new(settings).unwrap();
        while s.advance() {}
        s
    }

    /// A frequency whose contact-limit search gave no limit is kept as not computed, is
    /// replaced by a limit reported later for it, and goes with the bot's limits when the
    /// bot changes.
    #[test]
    fn contact_frequencies_not_computed_are_kept_until_the_bot_changes() {
        let mut session = complete(Settings::default());
        session.push_contact_not_computed(30.0);
        session.push_contact_not_computed(30.0);
        session.push_contact_limit(10.0, Some(0.5));
        let data = session.contact_limit_data();
        assert_eq!(
            (data.not_computed.clone(), data.full.clone()),
            (vec![30.0], vec![(10.0, Some(0.5))])
        );
        session.push_contact_limit(30.0, Some(0.8));
        assert!(session.contact_limit_data().not_computed.is_empty());
        session.push_contact_not_computed(40.0);
        let mut s = Settings::default();
        s.set(SettingKey::Stiffness, 5.0);
        session.change(s).unwrap();
        let data = session.contact_limit_data();
        assert!(data.not_computed.is_empty() && data.full.is_empty());
    }

    /// With either amplitude held, moving f or switching units keeps the finished curve
    /// (and the contact limits) and gives the same read-outs and chart as a fresh session;
    /// changing k, the held amplitude or the range starts a new curve.
    #[test]
    fn change_recomputes_only_what_the_settings_change() {
        for mode in [AmplitudeMode::Eta, AmplitudeMode::ShakerMm] {
            let mut base = Settings::default();
            base.set_mode(mode);
            let mut session = complete(base.clone());
            session.push_contact_limit(10.0, Some(0.5));
            let id = session.full_curve().id();
            let mut s = base.clone();
            s.set(SettingKey::Frequency, 9.5);
            s.units = Units::Normalised;
            session.change(s.clone()).unwrap();
            assert!(session.is_complete());
            assert_eq!(session.full_curve().id(), id);
            assert_eq!(session.contact_limit_data().full, vec![(10.0, Some(0.5))]);
            let fresh = complete(s.clone());
            let json = |s: &Session| serde_json::to_string(s.readouts()).unwrap_or_default();
            assert_eq!(json(&session), json(&fresh));
            assert_eq!(session.curves_csv(), fresh.curves_csv());
            let (a, b) = (session.chart_data(), fresh.chart_data());
            assert_eq!((a.full, a.paper, a.loaded), (b.full, b.paper, b.loaded));
            let hover = |s: &Session| serde_json::to_string(&s.values_at(20.0)).unwrap_or_default();
            assert_eq!(hover(&session), hover(&fresh));
            for (key, factor) in [
                (SettingKey::Stiffness, 1.1),
                (mode.held(), 1.1),
                (SettingKey::ChartMaxFrequency, 0.9),
            ] {
                let mut t = s.clone();
                t.set(key, s.get(key) * factor);
                let mut changed = session.clone();
                changed.change(t).unwrap();
                assert_ne!(changed.full_curve().id(), id, "{key:?}");
                assert_eq!(changed.progress().0, 0, "{key:?}");
            }
        }
    }

    #[test]
    fn invalid_settings_leave_the_session_as_it_was() {
        let mut session = complete(Settings::default());
        let json = |s: &Session| serde_json::to_string(s.readouts()).unwrap_or_default();
        let before = json(&session);
        let mut bad = Settings::default();
        bad.set(SettingKey::Stiffness, -1.0);
        assert!(session.change(bad).is_err());
        assert_eq!(json(&session), before);
        assert!(session.is_complete());
    }
}
