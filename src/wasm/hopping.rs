//! The hybrid model (hopping) across the browser boundary: how far the sweep workers'
//! hopping pass has come, and what the bot's animation shows of a flight.

use super::Explorer;
use crate::explorer::current_hybrid::CurrentHybrid;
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

    /// What the bot's animation shows of the hybrid model's flights at the current point,
    /// as JSON {hopping, rest_height_mm, max_attachment_height_mm, max_lift_mm, flights}:
    /// whether the bot hops, L cos(alpha) (the bristles' height at touchdown), the largest
    /// height of the bristles' attachment above the shaker over the orbit and of the tips
    /// (mm, true size), and the flight intervals in shaker phase (rad, over the orbit's
    /// period).
    #[wasm_bindgen(js_name = botFlight)]
    pub fn bot_flight(&self) -> String {
        #[derive(serde::Serialize)]
        struct Flight {
            hopping: bool,
            rest_height_mm: f64,
            max_attachment_height_mm: f64,
            max_lift_mm: f64,
            flights: Vec<(f64, f64)>,
        }
        let motion = self.session.motion();
        let bot = self.session.bot();
        let rest_height_mm = bot.length_m * 1e3 * bot.alpha_rad.cos();
        let out = match motion.hybrid() {
            Some(path) => {
                let f = motion.freq_hz();
                let n = 2000;
                let period_s = path.period() / (std::f64::consts::TAU * f);
                let max_height = (0..n)
                    .map(|i| motion.attachment_height_mm(period_s * i as f64 / n as f64))
                    .fold(0.0_f64, f64::max);
                Flight {
                    hopping: !path.flights().is_empty(),
                    rest_height_mm,
                    max_attachment_height_mm: max_height,
                    max_lift_mm: path.max_lift_mm(),
                    flights: path.flights().to_vec(),
                }
            }
            None => Flight {
                hopping: false,
                rest_height_mm,
                max_attachment_height_mm: motion.bristle_height_mm(),
                max_lift_mm: 0.0,
                flights: Vec::new(),
            },
        };
        super::to_json(&out)
    }
}

/// The hybrid model's motion at the current point of the settings in `query` (as produced
/// by `Explorer.query()`), as the JSON of [`CurrentHybrid`] for `Explorer.setHybridPoint`.
/// Meant for a Web Worker (www/hopping-worker.js): one call takes tens to hundreds of ms,
/// longer where the search continues in eta. The first problem with the query is thrown.
#[wasm_bindgen(js_name = hybridPointFor)]
pub fn hybrid_point_for(query: &str) -> Result<String, JsValue> {
    super::current_point::answer_for::<CurrentHybrid>(query)
}

#[wasm_bindgen]
impl Explorer {
    /// Whether the current point loses contact and waits for its hybrid-model motion
    /// (`hybridPointFor` in a worker, then `setHybridPoint`).
    #[wasm_bindgen(js_name = hybridPending)]
    pub fn hybrid_pending(&self) -> bool {
        self.session.hybrid_pending()
    }

    /// Take the JSON of `hybridPointFor` for the current point: true when taken (the
    /// read-outs, the bot and the time series changed), false when it is for an older
    /// setting. Unreadable JSON is an error.
    #[wasm_bindgen(js_name = setHybridPoint)]
    pub fn set_hybrid_point(&mut self, json: &str) -> Result<bool, JsValue> {
        self.set_answer::<CurrentHybrid>(json)
    }

    /// Find the current point's hybrid motion here, on the calling thread (the page without
    /// workers; tens to hundreds of ms): true when it changed what is shown.
    #[wasm_bindgen(js_name = solveHybridHere)]
    pub fn solve_hybrid_here(&mut self) -> Result<bool, JsValue> {
        self.solve_answer_here::<CurrentHybrid>()
    }
}
