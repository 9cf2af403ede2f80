//! The browser boundary of the tracking plot and the start from rest, the time-series
//! panel's phase cursor, and the hooks that keep the page's text true (experimental bands
//! only for the prototype, what changed since a preset, the bot canvas's message, the cap
//! on the exaggeration that keeps the shaker on its canvas).

use super::{canvas_area, chart_style, js_error, to_json, Explorer, LabelsOut};
use crate::draw::tracking::{draw_tracking, TrackingDrawn};
use crate::explorer::presets::{changes_from, is_paper_prototype};
use crate::explorer::query::parse_query;
use crate::explorer::readouts::Readouts;
use crate::explorer::Direction;
use crate::model::params::Drive;
use crate::orbit::collocation::{Effort, PeriodicOrbit};
use crate::report::point::{evaluate_point_with_effort, FullStatus};
use crate::report::tracking::{tracking, LaneInput, Tracking, TrackingStart};
use wasm_bindgen::prelude::*;
use web_sys::HtmlCanvasElement;

/// The largest shaker excursion drawn on the bot canvas (mm): the canvas shows 20 mm below
/// the shaker's surface at rest and the platform is 9 mm deep, so an exaggerated amplitude
/// up to 10 mm keeps the whole shaker on the canvas.
pub const SHAKER_TRAVEL_MM: f64 = 10.0;

/// The largest exaggeration that keeps a shaker of amplitude `amplitude_mm` (mm) on its
/// canvas: [`SHAKER_TRAVEL_MM`] / |A|, rounded down, at least 1.
pub fn max_exaggeration_for(amplitude_mm: f64) -> f64 {
    let a = amplitude_mm.abs();
    if a > 0.0 {
        (SHAKER_TRAVEL_MM / a).floor().max(1.0)
    } else {
        f64::INFINITY
    }
}

/// What the bot canvas says over a bot drawn at rest, in the read-outs' words: a limit
/// of the model (an unbounded force, jamming, the body reaching the shaker) in its plain
/// sentence, broken after its colon; contact lost and not converged are different
/// statements; None while the bot moves.
pub fn bot_message(readouts: &Readouts) -> Option<String> {
    if let Some(limit) = &readouts.limit {
        return Some(limit.sentence.replacen(": ", ":\n", 1));
    }
    match readouts.direction {
        Direction::Forward | Direction::Backward | Direction::Hopping => None,
        Direction::ContactLost => Some(
            "Contact lost: at these settings the bot would hop off the shaker.\n\
             The permanent-contact model does not apply, so no motion is shown."
                .to_string(),
        ),
        Direction::ForceBalanceSingular => Some(
            "Force balance singular: at these settings the normal force at the bristle tips\n\
             would grow without bound, beyond the model's reach. No motion is shown."
                .to_string(),
        ),
        Direction::NotConverged => Some(
            "Not converged: the full model's periodic orbit was not found at these settings.\n\
             No motion is shown."
                .to_string(),
        ),
    }
}

/// A run from rest (the tracking plot's "Start from rest"), kept by the page until the
/// settings change. Its positions are also what the travel view can show.
#[wasm_bindgen]
pub struct FromRest {
    tracking: Tracking,
    caption: String,
}

#[wasm_bindgen]
impl FromRest {
    /// Draw the tracking plot of the run onto `canvas`; returns JSON {labels, markers,
    /// lanes, duration_s} like `Explorer.drawTracking`.
    #[wasm_bindgen(js_name = drawTracking)]
    pub fn draw_tracking(
        &self,
        canvas: HtmlCanvasElement,
        scale: f64,
        dark: bool,
    ) -> Result<String, JsValue> {
        draw_json(&self.tracking, canvas, scale, dark)
    }

    /// The run as CSV (see `Explorer.trackingCsv`).
    pub fn csv(&self) -> String {
        format!("# {}\n{}", self.caption, self.tracking.to_csv())
    }

    /// The settling time of lane `lane` (0: f, 1: the compared frequency) in s; NaN when
    /// it did not settle or has no run.
    #[wasm_bindgen(js_name = settleTimeS)]
    pub fn settle_time_s(&self, lane: usize) -> f64 {
        self.tracking
            .lanes
            .get(lane)
            .and_then(|l| l.as_ref().ok())
            .and_then(|l| l.settle_time_s)
            .unwrap_or(f64::NAN)
    }

    /// The body's horizontal position (mm) in lane `lane` at `t_s` seconds of real time
    /// after the shaker was switched on (continued on the periodic orbit after the run),
    /// for the travel view; NaN when the lane has no run.
    #[wasm_bindgen(js_name = bodyPositionMm)]
    pub fn body_position_mm(&self, lane: usize, t_s: f64) -> f64 {
        self.tracking
            .lanes
            .get(lane)
            .and_then(|l| l.as_ref().ok())
            .and_then(|l| l.body_position_mm(t_s))
            .unwrap_or(f64::NAN)
    }

    /// Real time the run covers (s).
    #[wasm_bindgen(js_name = durationS)]
    pub fn duration_s(&self) -> f64 {
        self.tracking.duration_s
    }
}

/// Draw `t` onto `canvas` and report it as JSON.
fn draw_json(
    t: &Tracking,
    canvas: HtmlCanvasElement,
    scale: f64,
    dark: bool,
) -> Result<String, JsValue> {
    let area = canvas_area(canvas, "tracking")?;
    let drawn: TrackingDrawn =
        draw_tracking(&area, t, &chart_style(scale, dark, false)).map_err(js_error)?;
    #[derive(serde::Serialize)]
    struct Out<'a> {
        #[serde(flatten)]
        drawn: &'a TrackingDrawn,
        duration_s: f64,
    }
    Ok(to_json(&Out {
        drawn: &drawn,
        duration_s: t.duration_s,
    }))
}

#[wasm_bindgen]
impl Explorer {
    /// Draw the tracking plot on the periodic orbit at f (and at the "compare with"
    /// frequency f2 too when it is set, see `setCompareFrequency`) onto `canvas`. Returns
    /// JSON {labels, markers, lanes: [{f_hz, start, drift_slope_mm_s, mean_velocity_mm_s,
    /// settle_time_s, problem}], duration_s}.
    #[wasm_bindgen(js_name = drawTracking)]
    pub fn draw_tracking(
        &self,
        canvas: HtmlCanvasElement,
        scale: f64,
        dark: bool,
    ) -> Result<String, JsValue> {
        draw_json(
            &self.tracking_of(TrackingStart::OnOrbit),
            canvas,
            scale,
            dark,
        )
    }

    /// The tracking plot's positions on the periodic orbit (f, and f2 when set) as CSV,
    /// with the parameters.
    #[wasm_bindgen(js_name = trackingCsv)]
    pub fn tracking_csv(&self) -> String {
        let t = self.tracking_of(TrackingStart::OnOrbit);
        format!("# {}\n{}", self.export_caption(), t.to_csv())
    }

    /// Switch the shaker on with the bot at rest on its loaded equilibrium: integrate the
    /// full model until it settles on the periodic orbit (at f, and at f2 when set).
    /// The travel view shows the same run (from the moment the shaker is switched on)
    /// until [`Explorer::show_steady_state`] or a change of settings.
    #[wasm_bindgen(js_name = startFromRest)]
    pub fn start_from_rest(&mut self) -> FromRest {
        let tracking = self.tracking_of(TrackingStart::FromRest);
        self.travel.show_from_rest(&self.session, Some(&tracking));
        FromRest {
            tracking,
            caption: self.export_caption(),
        }
    }

    /// Back to the periodic orbits in the travel view after [`Explorer::start_from_rest`].
    #[wasm_bindgen(js_name = showSteadyState)]
    pub fn show_steady_state(&mut self) {
        self.travel.show_from_rest(&self.session, None);
    }

    /// The shaker phase tau = Omega t mod 2 pi (rad) of the bot animation at animation
    /// time `t` (s), with the slow motion of [`Explorer::set_animation_view`].
    #[wasm_bindgen(js_name = animationPhase)]
    pub fn animation_phase(&self, t: f64) -> f64 {
        self.session
            .motion()
            .scene(t / self.animation.slow_motion, 1.0)
            .phase
    }

    /// Draw one period of the orbit as `drawTimeSeries` does, with a phase cursor at
    /// `phase` (rad; NaN for none). Returns JSON {labels}.
    #[wasm_bindgen(js_name = drawTimeSeriesAt)]
    pub fn draw_time_series_at(
        &self,
        canvas: HtmlCanvasElement,
        scale: f64,
        dark: bool,
        phase: f64,
    ) -> Result<String, JsValue> {
        let area = canvas_area(canvas, "time-series")?;
        let labels = crate::draw::time_series::draw_time_series_at(
            &area,
            self.session.time_series().as_ref(),
            &chart_style(scale, dark, false),
            phase.is_finite().then_some(phase),
        )
        .map_err(js_error)?;
        Ok(to_json(&LabelsOut { labels }))
    }

    /// Whether the chart shows the paper's experimental bands: only for the paper's
    /// prototype (every bot parameter within 1% of it).
    #[wasm_bindgen(js_name = experimentBandsShown)]
    pub fn experiment_bands_shown(&self) -> bool {
        is_paper_prototype(self.session.bot())
    }

    /// What differs between the settings of `preset_query` (a URL query, as
    /// `Explorer.query()` gives) and the current ones, as a JSON array of phrases such as
    /// "bristle stiffness k 3.5 → 4.2 mN·m" (empty when nothing does).
    #[wasm_bindgen(js_name = changesFromPreset)]
    pub fn changes_from_preset(&self, preset_query: &str) -> String {
        let (preset, _) = parse_query(preset_query);
        to_json(&changes_from(&preset, self.session.settings()))
    }

    /// The largest exaggeration the bot canvas draws at the current amplitude (the shaker
    /// stays on its canvas).
    #[wasm_bindgen(js_name = maxExaggeration)]
    pub fn max_exaggeration(&self) -> f64 {
        max_exaggeration_for(self.session.readouts().point.amplitude_mm)
    }
}

impl Explorer {
    /// The tracking lanes at f (the session's orbit) and, when the "compare with"
    /// frequency f2 is set and differs from f, at f2 with the same held amplitude.
    fn tracking_of(&self, start: TrackingStart) -> Tracking {
        let s = self.session.settings();
        let bot = self.session.bot();
        let compare = self
            .travel
            .compare_hz()
            .and_then(|f2| self.compare_orbit(f2));
        let mut inputs = vec![LaneInput {
            f_hz: s.freq_hz(),
            orbit: self.session.orbit(),
            status: self.session.readouts().point.full.status,
        }];
        if let Some((f_hz, orbit, status)) = &compare {
            inputs.push(LaneInput {
                f_hz: *f_hz,
                orbit: orbit.as_ref(),
                status: *status,
            });
        }
        tracking(bot, &inputs, start)
    }

    /// The full model at `compare_hz` with the held amplitude: (f, orbit, status), None
    /// when `compare_hz` is not a valid frequency or equals f.
    fn compare_orbit(&self, compare_hz: f64) -> Option<(f64, Option<PeriodicOrbit>, FullStatus)> {
        let s = self.session.settings();
        crate::model::params::FREQUENCY.check(compare_hz).ok()?;
        if (compare_hz - s.freq_hz()).abs() < 1e-9 {
            return None;
        }
        let drive = Drive {
            freq_hz: compare_hz,
            amplitude: s.amplitude(),
        };
        let (report, orbit) = evaluate_point_with_effort(
            self.session.bot(),
            self.session.summary(),
            &drive,
            None,
            Effort::INTERACTIVE_REFERENCE,
        )
        .ok()?;
        Some((compare_hz, orbit, report.full.status))
    }
}
