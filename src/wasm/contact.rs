//! The contact limit: one frequency's limit for a worker, the curve by continuation in f
//! ([`ContactCurve`]), and the explorer's side (its points, chart and CSV).

use super::{bot_from_query, canvas_area, chart_style, js_error, to_json, Explorer};
use wasm_bindgen::prelude::*;
use web_sys::HtmlCanvasElement;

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

#[wasm_bindgen]
impl Explorer {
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
}
