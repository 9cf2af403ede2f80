//! The browser boundary of the speed optimiser ([`optimize_for`], run in a Web Worker of
//! the design tools): the page's request as short JSON in, progress and the optimum as
//! short JSON out.

use super::design::settings_from;
use super::{js_error, to_json};
use crate::jobs::optimize::{
    optimize, Constraints, FrequencyTarget, Objective, OptimizeProgress, OptimizeRequest,
    VariedRange,
};
use crate::jobs::{settings_at, VariedParameter};
use wasm_bindgen::prelude::*;

/// One varied parameter of the page's request.
#[derive(serde::Deserialize)]
struct VariedInput {
    /// Its URL key (`k`, `alpha`, ...).
    key: String,
    from: f64,
    to: f64,
}

/// The page's request (`#optimizer`).
#[derive(serde::Deserialize)]
struct OptimizeInput {
    /// `max-forward-speed` or `max-backward-speed`.
    objective: String,
    /// The frequency (Hz), or the band's ends.
    at_hz: Option<f64>,
    band_hz: Option<(f64, f64)>,
    vary: Vec<VariedInput>,
    /// The least n_min; null allows hopping.
    contact_margin: Option<f64>,
    max_loaded_angle_deg: f64,
}

/// The optimiser's request of `input` over the settings of `query`.
fn request_from(query: &str, input: &str) -> Result<OptimizeRequest, JsValue> {
    let settings = settings_from(query)?;
    let input: OptimizeInput =
        serde_json::from_str(input).map_err(|e| js_error(format!("a bad request: {e}")))?;
    let objective = Objective::from_token(&input.objective).ok_or_else(|| {
        js_error(format!(
            "'{}' is not max-forward-speed or max-backward-speed",
            input.objective
        ))
    })?;
    let frequency = match (input.at_hz, input.band_hz) {
        (Some(f), None) => FrequencyTarget::At(f),
        (None, Some((a, b))) => FrequencyTarget::Band(a, b),
        _ => return Err(js_error("give one frequency or one band")),
    };
    let vary = input
        .vary
        .iter()
        .map(|v| {
            let parameter = VariedParameter::from_url_key(&v.key)
                .ok_or_else(|| js_error(format!("'{}' is not a parameter to vary", v.key)))?;
            VariedRange::new(parameter, v.from, v.to).map_err(js_error)
        })
        .collect::<Result<Vec<_>, _>>()?;
    let first_hz = match frequency {
        FrequencyTarget::At(f) | FrequencyTarget::Band(f, _) => f,
    };
    let base = settings_at(&settings, VariedParameter::Frequency, first_hz);
    let constraints = Constraints {
        contact_margin: input.contact_margin,
        max_loaded_angle_deg: input.max_loaded_angle_deg,
    };
    OptimizeRequest::new(objective, frequency, vary, base, constraints).map_err(js_error)
}

/// The fastest design for the page's request `input` (JSON: {objective, at_hz or band_hz,
/// vary: [{key, from, to}], contact_margin (null: hopping allowed), max_loaded_angle_deg})
/// over the settings of `query` (as `Explorer.query()` gives them), in a Web Worker.
/// `progress` is called with a JSON `OptimizeProgress` after every design tried. Returns
/// JSON: {ok: true, optimum (`jobs::optimize::Optimum`), active (each active constraint in
/// words)} or {ok: false, reason} when no design keeps the constraints; a bad query or
/// request throws a message naming what is wrong.
#[wasm_bindgen(js_name = optimize)]
pub fn optimize_for(
    query: &str,
    input: &str,
    progress: &js_sys::Function,
) -> Result<String, JsValue> {
    super::install_panic_hook();
    let request = request_from(query, input)?;
    let mut observe = |p: OptimizeProgress| {
        let _ = progress.call1(&JsValue::NULL, &JsValue::from_str(&to_json(&p)));
    };
    Ok(match optimize(&request, &mut observe) {
        Ok(optimum) => {
            let active: Vec<String> = optimum
                .active_constraints
                .iter()
                .map(|c| c.text())
                .collect();
            to_json(&serde_json::json!({ "ok": true, "optimum": optimum, "active": active }))
        }
        Err(e) => to_json(&serde_json::json!({ "ok": false, "reason": e.to_string() })),
    })
}
