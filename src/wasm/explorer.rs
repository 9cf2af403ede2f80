//! The explorer's handle: construction, the URL query, the settings and the read-outs.

use super::{install_panic_hook, js_error, to_json, travel, AnimationView, Explorer};
use crate::draw::Units;
use crate::explorer::query::{parse_query, parse_view_options, to_query};
use crate::explorer::{AmplitudeMode, Session, Settings};
use crate::model::registry::SettingKey;
use wasm_bindgen::prelude::*;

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
            retry_pass_runs: true,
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

    /// Settings and read-outs as JSON.
    #[wasm_bindgen(js_name = stateJson)]
    pub fn state_json(&self) -> String {
        self.session.state_json()
    }
}
