//! The browser boundary: every `#[wasm_bindgen]` export lives in this module and its
//! files; errors become `JsValue` only here.
//!
//! The page holds one opaque [`Explorer`] handle. Small results cross as numbers or short
//! JSON strings; orbits and curves stay inside and are drawn straight onto the canvases.
//! Each sweep Web Worker holds a [`SweepWorker`] in its own instance of the same compiled
//! module; its points cross back as small numeric records
//! ([`crate::explorer::FullPointRecord`]), which [`Explorer::push_full_points`] takes.
//!
//! The `Explorer`'s methods are written by concern: `explorer.rs` (construction, the URL
//! query, settings, read-outs), `sweep.rs` (the full-model sweep and its workers),
//! `charts.rs` (the velocity chart and the time series), `contact.rs` (the contact limit),
//! `bot.rs` (the animated bot), `travel.rs`, `tracking.rs`, `design.rs`, `map.rs`,
//! `branches.rs`, `pins.rs`, `hopping.rs` and `retry.rs`; `wire.rs` holds the numeric
//! records that cross to JavaScript.
use crate::draw::PlotGeometry;
use crate::explorer::query::parse_query;
use crate::explorer::Session;
use crate::model::params::BotUi;
use crate::model::registry::SETTINGS;
use crate::report::point::BotSummary;
use crate::BotParams;
use plotters::coord::Shift;
use plotters::prelude::{DrawingArea, IntoDrawingArea};
use wasm_bindgen::prelude::*;
use web_sys::HtmlCanvasElement;

mod bot;
mod branches;
mod charts;
mod contact;
mod current_point;
pub mod design;
mod explorer;
mod hopping;
mod map;
mod measured_canvas;
mod optimize;
mod pins;
mod retry;
mod sweep;
mod tracking;
mod travel;
mod wire;

pub use contact::{contact_limit_for, ContactCurve};
use measured_canvas::{Measured, MeasuredCanvas};
pub use sweep::SweepWorker;
pub use tracking::FromRest;
pub use wire::{map_record_length, sweep_record_indices, sweep_record_length};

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
        // The inversion frequencies are linear theory: the friction limit does not enter.
        friction_limit: crate::model::params::ABSENT,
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
    /// Whether the sweep workers' retry pass runs (false where the page sweeps on the main
    /// thread): the chart then draws its curve through the points still to be retried.
    retry_pass_runs: bool,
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

/// The drawing style for a canvas at `scale` device px per CSS px.
fn chart_style(scale: f64, dark: bool, compact: bool) -> crate::draw::ChartStyle {
    crate::draw::ChartStyle {
        scale,
        dark,
        compact,
    }
}

/// Text boxes of a drawing, for JSON.
#[derive(serde::Serialize)]
struct LabelsOut {
    labels: Vec<crate::draw::LabelBox>,
}
