//! The browser boundary: every `#[wasm_bindgen]` export lives here; errors become `JsValue` only here.
//!
//! The page holds one opaque [`Explorer`] handle. Small results cross as numbers or short
//! JSON strings; orbits and curves stay inside and are drawn straight onto the canvases.
//! Each sweep Web Worker holds a [`SweepWorker`] in its own instance of the same compiled
//! module; its points cross back as small numeric records ([`FullPointRecord`]), which
//! [`Explorer::push_full_points`] takes.

use crate::draw::animation::{draw_scene_labelled, Overlay};
use crate::draw::{draw_chart_with, ChartDrawn, ChartOptions, ModelsShown, PlotGeometry, Units};
use crate::explorer::query::{parse_query, parse_view_options, to_query};
use crate::explorer::SweepShare;
use crate::explorer::{AmplitudeMode, FullCurveKey, FullPointRecord, Session, Settings};
use crate::model::params::BotUi;
use crate::model::registry::{SettingKey, SETTINGS};
use crate::report::point::BotSummary;
use crate::BotParams;
use plotters::coord::Shift;
use plotters::prelude::{DrawingArea, IntoDrawingArea};
use wasm_bindgen::prelude::*;
use web_sys::HtmlCanvasElement;

mod branches;
pub mod design;
mod hopping;
mod map;
mod measured_canvas;
mod pins;
mod retry;
use measured_canvas::{Measured, MeasuredCanvas};
mod tracking;
pub use tracking::FromRest;
mod travel;

/// The message of the last Rust panic, kept by the hook installed in [`Explorer::new`]. A
/// panic aborts the call with a `WebAssembly.RuntimeError`; the page then reads this
/// message for its error banner and starts a fresh `Explorer`.
static LAST_PANIC: std::sync::Mutex<Option<String>> = std::sync::Mutex::new(None);

fn install_panic_hook() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        std::panic::set_hook(Box::new(|info| {
            if let Ok(mut last) = LAST_PANIC.lock() {
                *last = Some(info.to_string());
            }
        }));
    });
}

/// The message of the last panic inside the solver, if any; reading it clears it, so a
/// later failure of another kind is not reported with an old message.
#[wasm_bindgen(js_name = lastPanic)]
pub fn last_panic() -> Option<String> {
    LAST_PANIC.lock().ok().and_then(|mut m| m.take())
}

/// Test hook: panic on purpose, so the end-to-end tests can check that the page shows its
/// error banner and keeps working (used only with `?debug=1`).
#[wasm_bindgen(js_name = debugPanic)]
pub fn debug_panic() {
    panic!("deliberate panic from the debug hook")
}

/// A drawing area on `canvas`, measuring text with the canvas itself.
fn canvas_area(
    canvas: HtmlCanvasElement,
    what: &str,
) -> Result<DrawingArea<MeasuredCanvas<'static>, Shift>, JsValue> {
    MeasuredCanvas::new(canvas)
        .map(|b| b.into_drawing_area())
        .ok_or_else(|| js_error(format!("the {what} canvas has no 2D context")))
}

fn js_error(e: impl std::fmt::Display) -> JsValue {
    JsValue::from_str(&e.to_string())
}

fn to_json<T: serde::Serialize>(value: &T) -> String {
    serde_json::to_string(value).unwrap_or_else(|e| format!("{{\"error\":\"{e}\"}}"))
}

/// Inversion frequencies of a bot given in UI units (g, mm, s/m, mN·m, deg, m/s²), as a
/// two-element array [f_inv_hz, f_inv_loaded_hz]. Bad input throws a message naming the
/// parameter, its value and the allowed range.
#[wasm_bindgen(js_name = inversionFrequencies)]
pub fn inversion_frequencies(
    mass_g: f64,
    length_mm: f64,
    mu: f64,
    stiffness_mnm: f64,
    alpha_deg: f64,
    gravity: f64,
) -> Result<Vec<f64>, JsValue> {
    let ui = BotUi {
        mass_g,
        length_mm,
        mu,
        stiffness_mnm,
        alpha_deg,
        gravity,
    };
    let bot = BotParams::from_ui_values(&ui).map_err(js_error)?;
    let s = BotSummary::new(&bot).map_err(js_error)?;
    Ok(vec![s.f_inv_hz, s.f_inv_loaded_hz])
}

/// The settings registry as JSON: for each setting its URL key, label, DOM ids, CLI flag,
/// unit, range, meaning, default and slider (the page binds its controls from it).
#[wasm_bindgen(js_name = parameterSpecs)]
pub fn parameter_specs() -> String {
    to_json(&SETTINGS)
}

/// The bot of the settings in `query` (as produced by `Explorer.query()`); the first
/// problem with the query is thrown as a message.
fn bot_from_query(query: &str) -> Result<BotParams, JsValue> {
    let (settings, warnings) = parse_query(query);
    if let Some(first) = warnings.first() {
        return Err(js_error(first));
    }
    settings.validate().map_err(js_error)
}

/// The full model's contact limit (largest eta keeping contact) at `f_hz` for the settings
/// in `query` (as produced by `Explorer.query()`), as JSON {f_hz, eta_max, eta_linear,
/// evaluations}; eta_max is null when contact holds up to eta = 5. Meant for a Web Worker:
/// one call can take a large fraction of a second. The page's curve uses [`ContactCurve`].
#[wasm_bindgen(js_name = contactLimitFor)]
pub fn contact_limit_for(query: &str, f_hz: f64) -> Result<String, JsValue> {
    let bot = bot_from_query(query)?;
    crate::model::params::FREQUENCY
        .check(f_hz)
        .map_err(js_error)?;
    let g = crate::model::groups::Groups::new(&bot, f_hz, 0.0);
    let limit = crate::orbit::contact_limit::contact_limit(
        &g,
        crate::orbit::contact_limit::DISPLAY_TOLERANCE,
    )
    .map_err(js_error)?;
    #[derive(serde::Serialize)]
    struct Out {
        f_hz: f64,
        eta_max: Option<f64>,
        eta_linear: f64,
        evaluations: usize,
    }
    Ok(to_json(&Out {
        f_hz,
        eta_max: limit.eta_max,
        eta_linear: limit.eta_linear,
        evaluations: limit.evaluations,
    }))
}

/// The contact-limit curve computed one frequency at a time, by continuation in f (see
/// `orbit::contact_limit::ContactCurve`), for a Web Worker that posts each point as soon
/// as it is known: the whole curve takes a fraction of what one [`contact_limit_for`] call
/// per frequency does.
#[wasm_bindgen]
pub struct ContactCurve {
    curve: crate::orbit::contact_limit::ContactCurve,
}

#[wasm_bindgen]
impl ContactCurve {
    /// The curve for the settings in `query` (as produced by `Explorer.query()`) at
    /// `frequencies` (Hz, in the order given, usually `Explorer.contactFrequencies()`).
    /// Throws a message naming the problem for a bad query or frequency.
    #[wasm_bindgen(constructor)]
    pub fn new(query: &str, frequencies: Vec<f64>) -> Result<ContactCurve, JsValue> {
        let bot = bot_from_query(query)?;
        for &f in &frequencies {
            crate::model::params::FREQUENCY.check(f).map_err(js_error)?;
        }
        Ok(ContactCurve {
            curve: crate::orbit::contact_limit::ContactCurve::new(&bot, frequencies),
        })
    }

    /// The next point as JSON {f_hz, eta_max, eta_linear, evaluations, newton_iterations,
    /// method, family_end, limit_kind, limit_code} (eta_max null when contact holds up to
    /// eta = 5; family_end {eta_reached, n_min, reason} when the family of orbits in
    /// contact ends before n_min reaches zero; limit_kind `contact_lost` or
    /// `force_balance_singular`, null with eta_max; limit_code its number for
    /// `Explorer.pushContactLimit`), or {f_hz, error} when there is no limit at that
    /// frequency; `undefined` when the curve is complete.
    #[wasm_bindgen(js_name = next)]
    pub fn next_point(&mut self) -> Option<String> {
        let point = self.curve.next()?;
        Some(match point {
            Ok(p) => {
                #[derive(serde::Serialize)]
                struct Point<'a> {
                    #[serde(flatten)]
                    point: &'a crate::orbit::contact_limit::CurvePoint,
                    limit_code: Option<f64>,
                }
                to_json(&Point {
                    point: &p,
                    limit_code: p.limit_kind.map(|k| k.code()),
                })
            }
            Err(e) => {
                let crate::orbit::contact_limit::CurveError::NotFound { f_hz, .. } = &e;
                #[derive(serde::Serialize)]
                struct Failed {
                    f_hz: f64,
                    error: String,
                }
                to_json(&Failed {
                    f_hz: *f_hz,
                    error: e.to_string(),
                })
            }
        })
    }
}

/// Numbers in one record of a full-model point as it crosses from a sweep worker (see
/// [`SweepWorker::solve_next`]).
#[wasm_bindgen(js_name = sweepRecordLength)]
pub fn sweep_record_length() -> usize {
    FullPointRecord::LEN
}

/// The grid index of each full-model point record in `records` (back-to-back records of
/// [`sweepRecordLength`](sweep_record_length) numbers, as a sweep worker posts them), so
/// that the page never reads a position inside a record. A trailing partial record is
/// ignored.
#[wasm_bindgen(js_name = sweepRecordIndices)]
pub fn sweep_record_indices(records: &[f64]) -> Vec<u32> {
    records
        .chunks_exact(FullPointRecord::LEN)
        .map(FullPointRecord::grid_index_of)
        .collect()
}

/// A share of the full-model sweep, solved in a Web Worker: the grid indices given, in
/// order, each orbit the starting guess at the next (continuation along its own points),
/// with exactly the main-thread sweep's effort and code; then its retry pass (the points
/// left not converged, solved as the CLI solves them) and its hopping pass.
#[wasm_bindgen]
pub struct SweepWorker {
    share: SweepShare,
}

#[wasm_bindgen]
impl SweepWorker {
    /// The share of the curve of the settings in `query` (as `Explorer.query()` gives
    /// them, with the chart's axis `x`) at grid `indices`. A query with any problem, or an index outside the grid,
    /// throws a message.
    #[wasm_bindgen(constructor)]
    pub fn new(query: &str, indices: &[u32]) -> Result<SweepWorker, JsValue> {
        install_panic_hook();
        let (settings, warnings) = parse_query(query);
        if let Some(first) = warnings.first() {
            return Err(js_error(first));
        }
        let bot = settings.validate().map_err(js_error)?;
        let (x, x_warnings) = crate::explorer::parse_x(query);
        if let Some(first) = x_warnings.first() {
            return Err(js_error(first));
        }
        let x = x.unwrap_or(crate::explorer::VariedParameter::Frequency);
        let key = FullCurveKey::against(&settings, &bot, x);
        let indices: Vec<usize> = indices.iter().map(|&i| i as usize).collect();
        let share = SweepShare::new(&key, &indices).map_err(js_error)?;
        Ok(SweepWorker { share })
    }

    /// The id of the curve this share belongs to (`Explorer.fullCurveId()` of the page
    /// for the same settings).
    #[wasm_bindgen(js_name = curveId)]
    pub fn curve_id(&self) -> f64 {
        self.share.curve_id()
    }

    /// Points of the share not solved yet.
    pub fn remaining(&self) -> usize {
        self.share.remaining()
    }

    /// Whether the share's contact pass is complete (its retry and hopping passes, 50 ms
    /// to seconds a point, come next): the worker posts what it has at once then, so that the curve is
    /// complete on the page without waiting for the first hopping point.
    #[wasm_bindgen(js_name = contactPassDone)]
    pub fn contact_pass_done(&self) -> bool {
        self.share.contact_pass_done()
    }

    /// Whether the hopping pass follows (the contact pass is done and some point lost
    /// contact): the worker says so, since a hopping point is not interrupted.
    #[wasm_bindgen(js_name = hoppingPassAhead)]
    pub fn hopping_pass_ahead(&self) -> bool {
        self.share.hopping_pass_ahead()
    }

    /// Run the retry pass after the contact pass (the page's sweep workers ask for it):
    /// each point left not converged is solved again as the CLI's `point` solves it (0.1 s
    /// to seconds a point), its record replacing the not-converged one. Call it before the
    /// contact pass ends.
    #[wasm_bindgen(js_name = enableRetryPass)]
    pub fn enable_retry_pass(&mut self) {
        self.share.enable_retry_pass();
    }

    /// Make the share (the same share as the worker's that trapped) the slow passes it
    /// left undone: the retries at grid indices `retry`, and the hopping pass over the
    /// contact-lost points whose records are `records` (`Explorer.fullCurveRecordsAt`);
    /// no contact pass. A bad index or record throws a message.
    pub fn redo(&mut self, retry: &[u32], records: &[f64]) -> Result<(), JsValue> {
        let retry: Vec<usize> = retry.iter().map(|&i| i as usize).collect();
        self.share.redo(&retry, records).map_err(js_error)
    }

    /// Whether points that are not interrupted follow the contact pass: the retry pass
    /// (some point did not converge; 0.1 s to seconds a point) or the hopping pass. The
    /// worker says so, and the page keeps a standby worker for the next curve meanwhile.
    #[wasm_bindgen(js_name = slowPassAhead)]
    pub fn slow_pass_ahead(&self) -> bool {
        self.share.slow_pass_ahead()
    }

    /// Solve the next point of the share and return its record (a `Float64Array` of
    /// `sweepRecordLength()` numbers), or undefined when the share is done.
    #[wasm_bindgen(js_name = solveNext)]
    pub fn solve_next(&mut self) -> Option<Vec<f64>> {
        self.share.solve_next().map(|r| r.to_numbers().to_vec())
    }
}

/// The explorer's state: settings, read-outs, curves, the bot's motion.
#[wasm_bindgen]
pub struct Explorer {
    session: Session,
    geometry: Option<PlotGeometry>,
    animation: AnimationView,
    /// The bot canvas's view, the travel view's clock and lanes (see `travel.rs`).
    travel: travel::TravelState,
    full_crossings: design::CrossingsShown,
    pins: pins::PinsShown,
    branches: branches::BranchesShown,
}

/// How the bot canvas is animated (see [`Explorer::set_animation_view`]).
#[derive(Debug, Clone, Copy)]
struct AnimationView {
    slow_motion: f64,
    exaggeration: f64,
    playing: bool,
}

impl Default for AnimationView {
    fn default() -> Self {
        AnimationView {
            slow_motion: 20.0,
            exaggeration: 10.0,
            playing: true,
        }
    }
}

#[wasm_bindgen]
impl Explorer {
    /// The paper's prototype with the default drive.
    #[wasm_bindgen(constructor)]
    pub fn new() -> Result<Explorer, JsValue> {
        install_panic_hook();
        Ok(Explorer {
            session: Session::new(Settings::default()).map_err(js_error)?,
            geometry: None,
            animation: AnimationView::default(),
            travel: travel::TravelState::default(),
            full_crossings: Default::default(),
            pins: Default::default(),
            branches: Default::default(),
        })
    }

    /// Apply a URL query (untrusted). Returns a JSON array of warnings, one per ignored or
    /// invalid value; those settings keep their defaults. The bot's view changes only when
    /// the query gives `view`, the chart's axis only when it gives `x`; the compared
    /// frequency is `f2`, off when absent.
    #[wasm_bindgen(js_name = loadQuery)]
    pub fn load_query(&mut self, query: &str) -> String {
        let (settings, mut warnings) = parse_query(query);
        if let Err(e) = self.session.change(settings) {
            warnings.push(format!("{e}; using the defaults"));
        }
        let (options, view_warnings) = parse_view_options(query);
        self.apply_view_options(options);
        warnings.extend(view_warnings);
        let (x, x_warnings) = crate::explorer::parse_x(query);
        warnings.extend(x_warnings);
        if let Some(Err(e)) = x.map(|x| self.session.set_x(x)) {
            warnings.push(format!("x: {e}; using the axis f"));
        }
        self.geometry = None;
        to_json(&warnings)
    }

    /// The current settings as a query string (without '?'), with the chart's axis `x`
    /// when it is not f.
    pub fn query(&self) -> String {
        to_query(self.session.settings()) + &crate::explorer::x_query(self.session.x())
    }

    /// Draw the chart against the parameter with URL key `key` (f, k, alpha, L, M, mu,
    /// eta), the others fixed; a new full-model curve unless it is the axis already. An
    /// unknown key, or a range without any valid bot, throws a message.
    #[wasm_bindgen(js_name = setX)]
    pub fn set_x(&mut self, key: &str) -> Result<(), JsValue> {
        let x = crate::explorer::VariedParameter::from_url_key(key)
            .ok_or_else(|| js_error(format!("'{key}' is not one of f, k, alpha, L, M, mu, eta")))?;
        self.session.set_x(x).map_err(js_error)
    }

    /// The URL key of the parameter along the chart's horizontal axis (`f` unless set).
    #[wasm_bindgen(js_name = xAxis)]
    pub fn x_axis(&self) -> String {
        self.session.x().url_key().to_string()
    }

    /// The current settings as JSON (UI units).
    #[wasm_bindgen(js_name = settingsJson)]
    pub fn settings_json(&self) -> String {
        to_json(self.session.settings())
    }

    /// What the controls show, as JSON: `fields` (each setting's URL key, value and number
    /// field text), `mode` (`eta` or `A`) and `units` (`mm` or `w`).
    #[wasm_bindgen(js_name = controlValues)]
    pub fn control_values(&self) -> String {
        to_json(&self.session.settings().control_values())
    }

    /// Set one setting by its URL key (k, alpha, f, M, L, mu, eta, A, g, fmin, fmax).
    /// Invalid values throw a message naming the parameter and its range; the explorer
    /// then keeps its previous, valid state.
    pub fn set(&mut self, key: &str, value: f64) -> Result<(), JsValue> {
        let setting = SettingKey::from_url_key(key)
            .ok_or_else(|| js_error(format!("unknown setting '{key}'")))?;
        let mut settings = self.session.settings().clone();
        settings.set(setting, value);
        self.session.change(settings).map_err(js_error)
    }

    /// Hold "eta" or "A" fixed when the frequency changes and along the sweep.
    #[wasm_bindgen(js_name = setMode)]
    pub fn set_mode(&mut self, mode: &str) -> Result<(), JsValue> {
        let mut settings = self.session.settings().clone();
        let held = AmplitudeMode::from_token(mode)
            .ok_or_else(|| js_error(format!("mode '{mode}' is not 'eta' or 'A'")))?;
        settings.set_mode(held);
        self.session.change(settings).map_err(js_error)
    }

    /// Chart units: "w" (normalised `<w>`) or "mm" (mm/s).
    #[wasm_bindgen(js_name = setUnits)]
    pub fn set_units(&mut self, units: &str) -> Result<(), JsValue> {
        let mut settings = self.session.settings().clone();
        settings.units = Units::from_token(units)
            .ok_or_else(|| js_error(format!("units '{units}' are not 'w' or 'mm'")))?;
        self.session.change(settings).map_err(js_error)
    }

    /// Back to the paper's prototype, the default drive and the default animation view,
    /// without a second lane (the full-model curve is kept if it is the default's; the
    /// view, travel or slow, stays).
    pub fn reset(&mut self) -> Result<(), JsValue> {
        self.session.change(Settings::default()).map_err(js_error)?;
        self.geometry = None;
        self.animation = AnimationView::default();
        self.reset_travel();
        Ok(())
    }

    /// The read-outs at the current frequency, as JSON; `shown` lists every read-out
    /// element's id, `data-value`, text and `data-state`, `announcement` the live region's
    /// sentence.
    pub fn readouts(&self) -> String {
        to_json(self.session.readouts())
    }

    /// Solve the next frequency of the full-model curve on the main thread (the page's
    /// fallback when it has no sweep workers); false when it is complete.
    pub fn advance(&mut self) -> bool {
        self.session.advance()
    }

    /// The id of the current full-model curve (see [`FullCurveKey::id`]): it changes
    /// exactly when the curve must be computed again (bot, held amplitude or chart range
    /// changed), not when only f or the units do. Sweep workers tag their records with it.
    #[wasm_bindgen(js_name = fullCurveId)]
    pub fn full_curve_id(&self) -> f64 {
        self.session.full_curve().id()
    }

    /// Points on the full-model curve's grid (what the sweep workers share out).
    #[wasm_bindgen(js_name = fullCurvePoints)]
    pub fn full_curve_points(&self) -> usize {
        self.session.full_curve().frequencies().len()
    }

    /// Grid indices of the full-model curve not solved yet.
    #[wasm_bindgen(js_name = fullCurveMissing)]
    pub fn full_curve_missing(&self) -> Vec<u32> {
        let missing = self.session.full_curve().missing();
        missing.into_iter().map(|i| i as u32).collect()
    }

    /// Take full-model points solved by sweep workers: `records` is a run of records of
    /// [`sweepRecordLength`](sweep_record_length) numbers, as `SweepWorker.solveNext`
    /// returns them. Returns how many points were new; records of another curve (older
    /// settings) or with impossible values throw a message and none of the batch is taken.
    #[wasm_bindgen(js_name = pushFullPoints)]
    pub fn push_full_points(&mut self, records: &[f64]) -> Result<usize, JsValue> {
        self.session.push_full_points(records).map_err(js_error)
    }

    /// True when every frequency of the full-model curve has been solved.
    #[wasm_bindgen(js_name = isComplete)]
    pub fn is_complete(&self) -> bool {
        self.session.is_complete()
    }

    /// Fraction of the full-model curve computed, 0 to 1.
    pub fn progress(&self) -> f64 {
        let (done, total) = self.session.progress();
        if total == 0 {
            1.0
        } else {
            done as f64 / total as f64
        }
    }

    /// Draw the chart onto `canvas` (its width/height are device pixels; `scale` is the
    /// device-pixel ratio, so text and lines keep their CSS size), every model shown.
    /// Returns JSON {labels, marker_lines, notes}: every text box drawn and the marker
    /// lines (CSS px from the canvas's top left), and the sentences on gaps in the curves.
    #[wasm_bindgen(js_name = drawChart)]
    pub fn draw_chart(
        &mut self,
        canvas: HtmlCanvasElement,
        scale: f64,
        dark: bool,
        compact: bool,
    ) -> Result<String, JsValue> {
        self.draw_chart_with(canvas, scale, dark, compact, "", false)
    }

    /// Like `drawChart`, showing only the models in `show` (comma-separated `paper`,
    /// `loaded`, `full`; empty for all) and, with `caption`, the parameters under the chart
    /// (for exported images).
    #[wasm_bindgen(js_name = drawChartWith)]
    pub fn draw_chart_with(
        &mut self,
        canvas: HtmlCanvasElement,
        scale: f64,
        dark: bool,
        compact: bool,
        show: &str,
        caption: bool,
    ) -> Result<String, JsValue> {
        let area = canvas_area(canvas, "chart")?;
        let style = chart_style(scale, dark, compact);
        let drawn = draw_chart_with(
            &area,
            &self.chart_data(),
            &style,
            &self.chart_options(show, caption),
        )
        .map_err(js_error)?;
        if !caption {
            self.geometry = Some(drawn.geometry);
        }
        Ok(drawn_json(&drawn))
    }

    /// The chart as an SVG document `width` x `height` px, with the parameters in a
    /// caption (same drawing code as the canvas).
    #[wasm_bindgen(js_name = chartSvg)]
    pub fn chart_svg(
        &self,
        width: u32,
        height: u32,
        dark: bool,
        compact: bool,
        show: &str,
    ) -> Result<String, JsValue> {
        let mut out = String::new();
        {
            let backend =
                Measured::svg(&mut out, (width.clamp(200, 8000), height.clamp(150, 8000)))
                    .ok_or_else(|| js_error("no document to measure the SVG's text with"))?;
            let area = backend.into_drawing_area();
            draw_chart_with(
                &area,
                &self.chart_data(),
                &chart_style(1.0, dark, compact),
                &self.chart_options(show, true),
            )
            .map_err(js_error)?;
        }
        Ok(out)
    }

    /// The parameters of the current state in one line, as written under exported images.
    #[wasm_bindgen(js_name = exportCaption)]
    pub fn export_caption(&self) -> String {
        let s = self.session.settings();
        let p = &self.session.readouts().point;
        let drive = match s.mode() {
            AmplitudeMode::Eta => format!(
                "η = {} held fixed (A = {} mm at f)",
                s.eta(),
                short(p.amplitude_mm)
            ),
            AmplitudeMode::ShakerMm => {
                format!(
                    "A = {} mm held fixed (η = {} at f)",
                    s.amplitude_mm(),
                    short(p.eta)
                )
            }
        };
        format!(
            "bristlebot explorer: {}, {drive}",
            crate::explorer::session::caption_of(s)
        )
    }

    /// The curves' values under device-pixel column `x` of the chart, as JSON (`lines` is
    /// the hover box's text), or "null" outside the plot.
    pub fn hover(&self, x: f64) -> String {
        let values = self
            .geometry
            .and_then(|g| g.frequency_at(x))
            .and_then(|f| self.session.values_at(f));
        to_json(&values)
    }

    /// Plot-area geometry of the last chart drawn, as JSON (device pixels).
    #[wasm_bindgen(js_name = plotGeometry)]
    pub fn plot_geometry(&self) -> String {
        to_json(&self.geometry)
    }

    /// Draw one period of the orbit (phi, n, velocity) onto `canvas`; returns the text
    /// boxes drawn as JSON {labels} (CSS px).
    #[wasm_bindgen(js_name = drawTimeSeries)]
    pub fn draw_time_series(
        &self,
        canvas: HtmlCanvasElement,
        scale: f64,
        dark: bool,
    ) -> Result<String, JsValue> {
        let area = canvas_area(canvas, "time-series")?;
        let labels = crate::draw::time_series::draw_time_series_labelled(
            &area,
            self.session.time_series().as_ref(),
            &chart_style(scale, dark, false),
        )
        .map_err(js_error)?;
        Ok(to_json(&LabelsOut { labels }))
    }

    /// One period of the orbit as CSV (t, phi, n, velocity), with the parameters.
    #[wasm_bindgen(js_name = timeSeriesCsv)]
    pub fn time_series_csv(&self) -> String {
        let header = format!("# {}\n", self.export_caption());
        match self.session.time_series() {
            Some(ts) => header + &ts.to_csv(),
            None => header + "# no periodic orbit at these settings\n",
        }
    }

    /// Frequencies (JSON array) at which the page should compute contact limits.
    #[wasm_bindgen(js_name = contactFrequencies)]
    pub fn contact_frequencies(&self) -> String {
        to_json(&self.session.contact_frequencies())
    }

    /// Record a contact limit from the worker; `eta_max` NaN means "holds up to eta = 5".
    /// `limit_code` is the boundary there (`LimitKind::code`: 1 contact lost, 4 force
    /// balance singular; any other number, or none, counts as contact lost).
    #[wasm_bindgen(js_name = pushContactLimit)]
    pub fn push_contact_limit(&mut self, f_hz: f64, eta_max: f64, limit_code: Option<f64>) {
        use crate::orbit::contact_limit::LimitKind;
        let kind = limit_code
            .and_then(LimitKind::from_code)
            .unwrap_or(LimitKind::ContactLost);
        self.session
            .push_contact_limit_of_kind(f_hz, eta_max.is_finite().then_some(eta_max), kind);
    }

    /// Record that the worker's contact-limit search gave no limit at `f_hz` (its
    /// `{f_hz, error}` message: over its budget, or failed with a named reason).
    #[wasm_bindgen(js_name = pushContactNotComputed)]
    pub fn push_contact_not_computed(&mut self, f_hz: f64) {
        self.session.push_contact_not_computed(f_hz);
    }

    /// Draw the contact-limit chart onto `canvas`. Returns JSON {labels, state, eta_max}:
    /// the text boxes (CSS px), "computing" or "ready", and the largest eta keeping contact
    /// at the current f from the frequencies computed so far (full model).
    #[wasm_bindgen(js_name = drawContactChart)]
    pub fn draw_contact_chart(
        &self,
        canvas: HtmlCanvasElement,
        scale: f64,
        dark: bool,
    ) -> Result<String, JsValue> {
        let area = canvas_area(canvas, "contact-limit")?;
        let data = self.session.contact_limit_data();
        let drawn = crate::draw::contact_limit::draw_contact_limit_labelled(
            &area,
            &data,
            &chart_style(scale, dark, false),
        )
        .map_err(js_error)?;
        Ok(to_json(&drawn))
    }

    /// The contact limit against frequency as CSV (loaded 1/|N| and the full model's
    /// values computed so far), with the parameters.
    #[wasm_bindgen(js_name = contactLimitCsv)]
    pub fn contact_limit_csv(&self) -> String {
        format!(
            "# {}\n{}",
            self.export_caption(),
            self.session.contact_limit_data().to_csv()
        )
    }

    /// The curves computed so far as CSV (header with units and parameters); while the
    /// sweep runs, a line says how many of its frequencies the file holds.
    #[wasm_bindgen(js_name = curvesCsv)]
    pub fn curves_csv(&self) -> String {
        let csv = self.session.curves_csv();
        let (done, total) = self.session.progress();
        if done >= total {
            return csv;
        }
        match csv.split_once('\n') {
            Some((first, rest)) => format!(
                "{first}\n# partial: {done} of {total} frequencies (the full model was still computing)\n{rest}"
            ),
            None => csv,
        }
    }

    /// Settings and read-outs as JSON.
    #[wasm_bindgen(js_name = stateJson)]
    pub fn state_json(&self) -> String {
        self.session.state_json()
    }

    /// The exaggeration that shows a bristle swing of about 8 degrees at the current state.
    #[wasm_bindgen(js_name = suggestedExaggeration)]
    pub fn suggested_exaggeration(&self) -> f64 {
        self.session
            .motion()
            .suggested_exaggeration(8f64.to_radians())
            .min(self.max_exaggeration())
    }

    /// How the bot is animated: time slowed `slow_motion` times (at least 1), displacements
    /// multiplied by `exaggeration` (at least 1), and whether the animation is playing (shown
    /// on the canvas). Kept until changed; [`Explorer::draw_bot`] uses it.
    #[wasm_bindgen(js_name = setAnimationView)]
    pub fn set_animation_view(&mut self, slow_motion: f64, exaggeration: f64, playing: bool) {
        let at_least_one = |v: f64| if v.is_finite() && v >= 1.0 { v } else { 1.0 };
        self.animation = AnimationView {
            slow_motion: at_least_one(slow_motion),
            exaggeration: at_least_one(exaggeration),
            playing,
        };
    }

    /// Draw the bot: in the slow view at animation time `t` seconds with the view set by
    /// [`Explorer::set_animation_view`]; in the travel view at the real time its clock
    /// shows (`t` unused, see `advanceTravel`). Returns JSON {labels, travel}: the text
    /// boxes drawn (CSS px), and `travel` {view, speedup, travel_mm, travel_px, elapsed_s,
    /// travel_mm_2, travel_px_2, moving} for the canvas's data attributes.
    #[wasm_bindgen(js_name = drawBot)]
    pub fn draw_bot(
        &mut self,
        canvas: HtmlCanvasElement,
        t: f64,
        scale: f64,
        dark: bool,
    ) -> Result<String, JsValue> {
        let area = canvas_area(canvas, "bot")?;
        let labels = self
            .draw_bot_on(&area, t, &chart_style(scale, dark, false), false)
            .map_err(js_error)?;
        Ok(self.bot_drawn_json(labels, self.animation.slow_motion))
    }

    /// Draw the bot as `drawBot` does, with the parameters in a caption under it (for
    /// exported images).
    #[wasm_bindgen(js_name = drawBotWithCaption)]
    pub fn draw_bot_with_caption(
        &mut self,
        canvas: HtmlCanvasElement,
        t: f64,
        scale: f64,
        dark: bool,
    ) -> Result<(), JsValue> {
        let area = canvas_area(canvas, "bot")?;
        self.draw_bot_on(&area, t, &chart_style(scale, dark, false), true)
            .map(|_| ())
            .map_err(js_error)
    }

    /// The bot as an SVG document `width` x `height` px at animation time `t` (with the
    /// view set by [`Explorer::set_animation_view`]), with the parameters in a caption.
    #[wasm_bindgen(js_name = botSvg)]
    pub fn bot_svg(
        &mut self,
        width: u32,
        height: u32,
        t: f64,
        dark: bool,
    ) -> Result<String, JsValue> {
        let mut out = String::new();
        {
            let backend =
                Measured::svg(&mut out, (width.clamp(200, 8000), height.clamp(100, 8000)))
                    .ok_or_else(|| js_error("no document to measure the SVG's text with"))?;
            let area = backend.into_drawing_area();
            self.draw_bot_on(&area, t, &chart_style(1.0, dark, false), true)
                .map_err(js_error)?;
        }
        Ok(out)
    }
}

impl Explorer {
    /// The chart options for `show` (comma list, empty for all), with the parameters as
    /// caption when `caption`.
    fn chart_options(&self, show: &str, caption: bool) -> ChartOptions {
        ChartOptions {
            show: ModelsShown::parse(show),
            caption: caption.then(|| self.export_caption()),
        }
    }

    /// Draw the bot onto `area` in the current view; with `caption`, the parameters in a
    /// strip under it.
    fn draw_bot_on<DB: plotters::prelude::DrawingBackend>(
        &mut self,
        area: &DrawingArea<DB, Shift>,
        t: f64,
        style: &crate::draw::ChartStyle,
        caption: bool,
    ) -> Result<Vec<crate::draw::LabelBox>, crate::draw::ChartError> {
        if !caption {
            return self.draw_view_on(area, t, style, false);
        }
        let pen = crate::draw::Pen::sized(style, area.dim_in_pixel().0);
        area.fill(&pen.pal.background)?;
        let mut labels = crate::draw::layout::Labels::new(area.dim_in_pixel(), &pen);
        let strip =
            crate::draw::layout::draw_caption(area, &pen, &self.export_caption(), &mut labels)?;
        let (w, h) = area.dim_in_pixel();
        let scene_area = area
            .clone()
            .shrink((0, 0), (w, h.saturating_sub(strip as u32)));
        self.draw_view_on(&scene_area, t, style, true)
    }

    /// Draw the current view (travel or slow motion) filling `area`; `export` for an image
    /// (the travel view then keeps its scale).
    fn draw_view_on<DB: plotters::prelude::DrawingBackend>(
        &mut self,
        area: &DrawingArea<DB, Shift>,
        t: f64,
        style: &crate::draw::ChartStyle,
        export: bool,
    ) -> Result<Vec<crate::draw::LabelBox>, crate::draw::ChartError> {
        if self.shows_travel() {
            let playing = self.animation.playing;
            return self.draw_travel_on(area, style, playing, export);
        }
        self.draw_slow_motion_on(area, t, style)
    }

    /// The slow-motion view at animation time `t` (s) filling `area`.
    fn draw_slow_motion_on<DB: plotters::prelude::DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        t: f64,
        style: &crate::draw::ChartStyle,
    ) -> Result<Vec<crate::draw::LabelBox>, crate::draw::ChartError> {
        let AnimationView {
            slow_motion: slow,
            exaggeration,
            playing,
        } = self.animation;
        // Capped so that the shaker stays on its canvas.
        let exaggeration = exaggeration.min(self.max_exaggeration());
        let motion = self.session.motion();
        let scene = motion.scene(t / slow, exaggeration);
        let readouts = self.session.readouts();
        let speed = readouts.point.full.mean_velocity_mm_s;
        let hopping = crate::explorer::readouts::hopping_speed(&readouts.point);
        let direction = speed.or(hopping).map(|v| {
            (
                if v >= 0.0 { 1 } else { -1 },
                format!(
                    "{} at {} mm/s",
                    readouts.direction,
                    crate::explorer::speak_speed(v)
                ),
            )
        });
        let lift = motion.lift_exaggeration(exaggeration);
        let message = tracking::bot_message(readouts.direction).or_else(|| {
            (motion.hybrid().is_some() && lift > exaggeration).then(|| {
                format!(
                    "Hopping (hybrid model): the flights' height is exaggerated {lift:.0}× to be \
                     seen."
                )
            })
        });
        let overlay = Overlay {
            slow_motion: slow,
            exaggeration,
            direction,
            message,
            playing,
        };
        draw_scene_labelled(area, &scene, &overlay, style)
    }
}

/// The drawing style for a canvas at `scale` device px per CSS px.
fn chart_style(scale: f64, dark: bool, compact: bool) -> crate::draw::ChartStyle {
    crate::draw::ChartStyle {
        scale,
        dark,
        compact,
    }
}

/// A number for a caption: four significant digits at most, no trailing zeros.
fn short(v: f64) -> String {
    crate::format::chart_significant(v, 4, 8)
}

/// Text boxes of a drawing, for JSON.
#[derive(serde::Serialize)]
struct LabelsOut {
    labels: Vec<crate::draw::LabelBox>,
}

/// A drawn chart's boxes and notes as JSON.
fn drawn_json(drawn: &ChartDrawn) -> String {
    #[derive(serde::Serialize)]
    struct Out<'a> {
        labels: &'a [crate::draw::LabelBox],
        marker_lines: &'a [crate::draw::LabelBox],
        notes: &'a [String],
    }
    to_json(&Out {
        labels: &drawn.labels,
        marker_lines: &drawn.marker_lines,
        notes: &drawn.notes,
    })
}
