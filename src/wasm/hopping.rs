//! The hybrid model (hopping) across the browser boundary: how far the sweep workers'
//! hopping pass has come, and what the bot's animation shows of a flight.

use super::Explorer;
use wasm_bindgen::prelude::*;

#[wasm_bindgen]
impl Explorer {
    /// The hopping pass on the full-model curve: [points with the hybrid model's outcome,
    /// contact-lost points] so far (the sweep workers compute it after their contact points;
    /// without workers it is not computed).
    #[wasm_bindgen(js_name = hoppingProgress)]
    pub fn hopping_progress(&self) -> Vec<f64> {
        let (done, total) = self.session.full_curve().hopping_progress();
        vec![done as f64, total as f64]
    }

    /// The hopping points the chart draws (with a motion) as JSON [{x, value, std_error,
    /// regime, period_multiple}] in the chart's units, for `#chart[data-hopping-points]`.
    #[wasm_bindgen(js_name = hoppingPoints)]
    pub fn hopping_points(&self) -> String {
        #[derive(serde::Serialize)]
        struct Point {
            x: f64,
            value: f64,
            std_error: Option<f64>,
            regime: &'static str,
            period_multiple: Option<usize>,
        }
        let units = self.session.settings().units;
        let points: Vec<Point> = self
            .session
            .full_curve()
            .hopping_samples(units)
            .into_iter()
            .filter_map(|h| {
                Some(Point {
                    x: h.x,
                    value: h.value,
                    std_error: h.std_error,
                    regime: h.regime?.as_str(),
                    period_multiple: h.period_multiple,
                })
            })
            .collect();
        super::to_json(&points)
    }
}
