//! The browser boundary: every `#[wasm_bindgen]` export lives here; errors become `JsValue` only here.

use crate::point::BotSummary;
use crate::BotParams;
use wasm_bindgen::prelude::*;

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
    let bot = BotParams::from_ui(mass_g, length_mm, mu, stiffness_mnm, alpha_deg, gravity)
        .map_err(|e| JsValue::from_str(&e.to_string()))?;
    let s = BotSummary::new(&bot).map_err(|e| JsValue::from_str(&e.to_string()))?;
    Ok(vec![s.f_inv_hz, s.f_inv_loaded_hz])
}
