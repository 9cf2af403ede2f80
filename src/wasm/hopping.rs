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
