//! The explorer's state and everything it shows, computed without any browser type.
//!
//! [`Settings`] are what the user set (UI units). [`Session`] turns valid settings into the
//! read-outs, the closed-form curves, a full-model sweep that advances one frequency at a
//! time (so the page stays responsive), the chart data and the bot's motion.

use super::readouts::{HoverStatus, HoverValues, Readouts};
use super::settings::{eta_from_a, AmplitudeMode, Settings};
use crate::draw::animation::BotMotion;
use crate::draw::contact_limit::ContactLimitData;
use crate::draw::time_series::TimeSeries;
use crate::draw::{ChartData, FullSample};
use crate::error::ParamError;
use crate::model::asymptotic::w_star;
use crate::model::groups::{velocity_scale_mm_s, Groups};
use crate::model::loaded::w_star_loaded;
use crate::model::params::{Amplitude, BotParams, Drive};
use crate::orbit::collocation::Effort;
use crate::orbit::collocation::{periodic_orbit_allowing_contact_loss, PeriodicOrbit};
use crate::orbit::contact_limit::linear_contact_limit;
use crate::report::point::{evaluate_point_with_effort, BotSummary, PointReport};
use crate::report::point::{FullStatus, NMinMethod};
use crate::report::sweep::SweepJob;
use crate::report::Units;
use serde::Serialize;
use std::f64::consts::TAU;

/// Frequencies of the full-model sweep shown on the chart.
pub const FULL_CURVE_POINTS: usize = 256;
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
    motion: BotMotion,
    contact_samples: Vec<(f64, Option<f64>)>,
    paper: Vec<(f64, f64)>,
    loaded: Vec<(f64, f64)>,
    job: SweepJob,
    /// Full samples already converted to chart units (kept in step with the job).
    full: Vec<(f64, FullSample)>,
}

impl Session {
    /// Validate and compute everything but the full sweep (which [`Session::advance`]
    /// computes one frequency at a time).
    pub fn new(settings: Settings) -> Result<Self, ParamError> {
        let bot = settings.validate()?;
        let summary = BotSummary::new(&bot)?;
        let amplitude = settings.amplitude();
        let drive = Drive {
            freq_hz: settings.freq_hz(),
            amplitude,
        };
        let (point, orbit) = evaluate_point_with_effort(
            &bot,
            &summary,
            &drive,
            None,
            Effort::INTERACTIVE_REFERENCE,
        )?;
        let motion = BotMotion::new(
            &bot,
            settings.freq_hz(),
            point.amplitude_mm,
            orbit.as_ref(),
            velocity_scale_mm_s(&bot, settings.freq_hz()),
        );
        let (paper, loaded) = closed_form_curves(&bot, &settings);
        let grid = usable_frequencies(&bot, &settings, FULL_CURVE_POINTS);
        let job = SweepJob::new(&bot, amplitude, grid)?.interactive();
        let mut point = point;
        let lost_orbit = if orbit.is_none() && point.full.status == FullStatus::ContactLost {
            lost_contact_orbit(&bot, &mut point)
        } else {
            None
        };
        Ok(Session {
            lost_orbit,
            contact_samples: Vec::new(),
            readouts: Readouts::new(point),
            settings,
            bot,
            summary,
            orbit,
            motion,
            paper,
            loaded,
            job,
            full: Vec::with_capacity(FULL_CURVE_POINTS),
        })
    }

    /// mm/s per unit of normalised w at `f` (1 in normalised units).
    pub(crate) fn unit_factor(bot: &BotParams, f: f64, units: Units) -> f64 {
        match units {
            Units::Normalised => 1.0,
            Units::MmPerS => velocity_scale_mm_s(bot, f),
        }
    }

    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    pub fn bot(&self) -> &BotParams {
        &self.bot
    }

    pub fn summary(&self) -> &BotSummary {
        &self.summary
    }

    pub fn readouts(&self) -> &Readouts {
        &self.readouts
    }

    pub fn orbit(&self) -> Option<&PeriodicOrbit> {
        self.orbit.as_ref()
    }

    pub fn motion(&self) -> &BotMotion {
        &self.motion
    }

    /// Solve the next frequency of the full sweep; false when the sweep is complete.
    pub fn advance(&mut self) -> bool {
        if !self.job.step() {
            return false;
        }
        if let Some(r) = self.job.reports().last() {
            let sample = match (r.full.status, r.full.mean_w) {
                (FullStatus::Ok, Some(w)) => {
                    FullSample::Value(w * Self::unit_factor(&self.bot, r.f_hz, self.settings.units))
                }
                (FullStatus::ContactLost, _) => FullSample::ContactLost,
                _ => FullSample::Failed,
            };
            self.full.push((r.f_hz, sample));
        }
        !self.job.is_done()
    }

    /// True when every frequency of the full sweep has been solved.
    pub fn is_complete(&self) -> bool {
        self.job.is_done()
    }

    /// (done, total) frequencies of the full sweep.
    pub fn progress(&self) -> (usize, usize) {
        (self.full.len(), self.job.frequencies().len())
    }

    /// Full-sweep reports computed so far (for export).
    pub fn full_reports(&self) -> &[PointReport] {
        self.job.reports()
    }

    pub fn chart_data(&self) -> ChartData {
        ChartData {
            f_min_hz: self.settings.f_min_hz,
            f_max_hz: self.settings.f_max_hz,
            units: self.settings.units,
            paper: self.paper.clone(),
            loaded: self.loaded.clone(),
            full: self.full.clone(),
            full_total: self.job.frequencies().len(),
            f_inv_hz: self.summary.f_inv_hz,
            f_inv_loaded_hz: self.summary.f_inv_loaded_hz,
            f_current_hz: self.settings.freq_hz(),
            bands: EXPERIMENT_BANDS.to_vec(),
        }
    }

    /// One period of the current orbit in physical units (also past contact loss, when
    /// that orbit exists), or None.
    pub fn time_series(&self) -> Option<TimeSeries> {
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

    /// Record a contact limit computed elsewhere (a worker) for frequency `f`.
    pub fn push_contact_limit(&mut self, f: f64, eta_max: Option<f64>) {
        if f.is_finite() && eta_max.is_none_or(|e| e.is_finite() && e >= 0.0) {
            // One sample per frequency: a repeated report replaces the earlier one.
            self.contact_samples.retain(|(g, _)| *g != f);
            self.contact_samples.push((f, eta_max));
            self.contact_samples.sort_by(|a, b| a.0.total_cmp(&b.0));
        }
    }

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
            full: self.contact_samples.clone(),
            full_total: CONTACT_LIMIT_POINTS,
            drive,
            f_current_hz: self.settings.freq_hz(),
        }
    }

    /// The three models' curves as CSV, with a header naming units and parameters.
    pub fn curves_csv(&self) -> String {
        let s = &self.settings;
        let mut out = format!(
            "# bristlebot explorer export: mean velocity of a bristle bot against shaker frequency\n\
             # parameters: k = {} mN·m, alpha = {} deg, M = {} g, L = {} mm, mu = {} s/m, g = {} m/s², {}\n\
             # f_inv = {} Hz (paper), f_inv_loaded = {} Hz\n\
             # columns: f_hz [Hz], eta [1], amplitude_mm [mm], w_star and w_star_loaded [1, the \
             coefficients of eta²], mean_w [1, full model <w>], mean_velocity_mm_s [mm/s, full \
             model], w_star_velocity_mm_s and w_star_loaded_velocity_mm_s [mm/s, eta² w* and \
             eta² w*_loaded scaled], n_min [1], contact, status\n",
            s.stiffness_mnm,
            s.alpha_deg,
            s.mass_g,
            s.length_mm,
            s.mu,
            s.gravity(),
            match s.mode() {
                AmplitudeMode::Eta => format!("eta = {} held fixed", s.eta()),
                AmplitudeMode::ShakerMm => format!("A = {} mm held fixed", s.amplitude_mm()),
            },
            self.summary.f_inv_hz,
            self.summary.f_inv_loaded_hz,
        );
        out.push_str(crate::report::point::CSV_HEADER);
        out.push('\n');
        for r in self.job.reports() {
            out.push_str(&r.csv_row());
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

    /// The curves' values at frequency `f` in the chart's units.
    pub fn values_at(&self, f: f64) -> Option<HoverValues> {
        let (f0, f1) = (self.settings.f_min_hz, self.settings.f_max_hz);
        if !(f >= f0 && f <= f1) {
            return None;
        }
        let amplitude = self.settings.amplitude();
        let eta = amplitude.eta_at(f, self.bot.gravity).ok()?;
        let g = Groups::new(&self.bot, f, eta);
        let unit = Self::unit_factor(&self.bot, f, self.settings.units);
        let i = self.full.partition_point(|(fi, _)| *fi < f);
        let full = if i == 0 || i >= self.full.len() {
            match self.full.get(i) {
                Some((fi, FullSample::Value(v))) if (*fi - f).abs() < 1e-12 => {
                    (Some(*v), HoverStatus::Ok)
                }
                _ if !self.is_complete() => (None, HoverStatus::Computing),
                _ => (None, HoverStatus::OutsideSweep),
            }
        } else {
            match (self.full[i - 1], self.full[i]) {
                ((fa, FullSample::Value(a)), (fb, FullSample::Value(b))) => {
                    (Some(a + (b - a) * (f - fa) / (fb - fa)), HoverStatus::Ok)
                }
                ((_, FullSample::ContactLost), _) | (_, (_, FullSample::ContactLost)) => {
                    (None, HoverStatus::ContactLost)
                }
                _ => (None, HoverStatus::NotConverged),
            }
        };
        let paper = eta * eta * w_star(&g) * unit;
        let loaded = eta * eta * w_star_loaded(&g)? * unit;
        Some(HoverValues::new(
            f,
            (paper, loaded),
            full,
            self.settings.units,
        ))
    }
}

/// Frequencies of an `n`-point grid over the chart where the held amplitude gives an eta
/// in range (a fixed A raises eta as f²).
fn usable_frequencies(bot: &BotParams, settings: &Settings, n: usize) -> Vec<f64> {
    let (f0, f1) = (settings.f_min_hz, settings.f_max_hz);
    let amplitude = settings.amplitude();
    (0..n)
        .map(|i| f0 + (f1 - f0) * i as f64 / (n - 1) as f64)
        .filter(|&f| amplitude.eta_at(f, bot.gravity).is_ok())
        .collect()
}

/// A curve: (frequency in Hz, value in the chart's units) pairs.
type Curve = Vec<(f64, f64)>;

/// The paper's and the loaded linearisation's curves (eta² w* and eta² w*_loaded) in the
/// chart's units.
fn closed_form_curves(bot: &BotParams, settings: &Settings) -> (Curve, Curve) {
    let amplitude = settings.amplitude();
    let mut paper = Vec::with_capacity(CLOSED_FORM_POINTS);
    let mut loaded = Vec::with_capacity(CLOSED_FORM_POINTS);
    for f in usable_frequencies(bot, settings, CLOSED_FORM_POINTS) {
        let eta = amplitude.eta_at(f, bot.gravity).unwrap_or(0.0);
        let g = Groups::new(bot, f, eta);
        let unit = Session::unit_factor(bot, f, settings.units);
        paper.push((f, eta * eta * w_star(&g) * unit));
        if let Some(wl) = w_star_loaded(&g) {
            loaded.push((f, eta * eta * wl * unit));
        }
    }
    (paper, loaded)
}

/// The orbit past contact loss at the point's drive, for the time-series panel; it also
/// fills in the point's missing n_min (how far n would dip below zero).
fn lost_contact_orbit(bot: &BotParams, point: &mut PointReport) -> Option<PeriodicOrbit> {
    let lost = periodic_orbit_allowing_contact_loss(
        &Groups::new(bot, point.f_hz, point.eta),
        None,
        Effort::INTERACTIVE,
    )
    .ok()?;
    if point.full.n_min.is_none() {
        point.full.n_min = Some(lost.n_min);
        point.full.n_min_method = Some(NMinMethod::Collocation);
    }
    Some(lost)
}
