//! The browser boundary of pinned designs ([`crate::explorer::pins`]): pin the current
//! design (a copy of its complete curve), remove a pin, the pins as the page lists them,
//! their `pin` URL value, and the pins of a link, computed once in a worker (a
//! `SweepWorker` over every index of the pin's grid) and taken back as records.

use super::{js_error, to_json, Explorer};
use crate::draw::pinned::{pin_css_colour, PinnedCurve};
use crate::draw::FullSample;
use crate::explorer::pins::{parse_pins, Pins, MAX_PINS};
use crate::explorer::query::to_query;
use wasm_bindgen::prelude::*;

/// The pinned designs and whether the chart shows them (not while its axis is not f).
#[derive(Debug, Clone)]
pub(super) struct PinsShown {
    pins: Pins,
    shown: bool,
}

impl Default for PinsShown {
    fn default() -> Self {
        PinsShown {
            pins: Pins::default(),
            shown: true,
        }
    }
}

/// One pin as `#pins` lists it.
#[derive(serde::Serialize)]
struct PinItem {
    /// The pin's id (for `removePin`, `pushPinPoints`).
    id: u32,
    /// Its legend text.
    label: String,
    /// Its colour (`#rrggbb`) in the page's scheme.
    colour: String,
    /// Whether its curve is complete.
    complete: bool,
    /// Frequencies solved.
    done: usize,
    /// Frequencies in all.
    total: usize,
    /// Its settings as a query (the design map marks it there).
    query: String,
}

/// The list `#pins` shows.
#[derive(serde::Serialize)]
struct PinsOut {
    pins: Vec<PinItem>,
    max: usize,
    shown: bool,
}

/// A pin of a link still to compute: its id, the query of its design and the number of
/// points of its grid.
#[derive(serde::Serialize)]
struct PinJob {
    id: u32,
    query: String,
    points: usize,
}

#[wasm_bindgen]
impl Explorer {
    /// Pin the current design: a copy of its complete full-model curve (nothing is solved
    /// again). Returns the pin's id; throws the reason when the curve is still computing,
    /// the design is pinned already, or [`MAX_PINS`] designs are.
    #[wasm_bindgen(js_name = pinCurrent)]
    pub fn pin_current(&mut self) -> Result<u32, JsValue> {
        let settings = self.session.settings().clone();
        self.pins
            .pins
            .pin_copy(&settings, self.session.full_curve())
            .map_err(js_error)
    }

    /// Remove pin `id` (throws when there is none).
    #[wasm_bindgen(js_name = removePin)]
    pub fn remove_pin(&mut self, id: u32) -> Result<(), JsValue> {
        self.pins.pins.remove(id).map_err(js_error)
    }

    /// The pins as JSON {pins: [{id, label, colour, complete, done, total}], max, shown},
    /// colours for the dark scheme when `dark`.
    #[wasm_bindgen(js_name = pinsJson)]
    pub fn pins_json(&self, dark: bool) -> String {
        let labels = self.pins.pins.labels(self.session.settings());
        let pins = self
            .pins
            .pins
            .list()
            .iter()
            .zip(labels)
            .enumerate()
            .map(|(i, (p, label))| {
                let (done, total) = p.curve.progress();
                PinItem {
                    id: p.id,
                    label,
                    colour: pin_css_colour(dark, i),
                    complete: p.curve.is_complete(),
                    done,
                    total,
                    query: to_query(&p.settings),
                }
            })
            .collect();
        to_json(&PinsOut {
            pins,
            max: MAX_PINS,
            shown: self.pins.shown,
        })
    }

    /// The URL's `pin` value (empty without pins): see `explorer::pins`.
    #[wasm_bindgen(js_name = pinsUrlValue)]
    pub fn pins_url_value(&self) -> String {
        self.pins.pins.url_value()
    }

    /// Replace the pins by those of a link's `pin` value (decoded, untrusted); their
    /// curves are empty until `pushPinPoints` fills them. Returns a JSON array of the
    /// problems (each pin left out named).
    #[wasm_bindgen(js_name = loadPins)]
    pub fn load_pins(&mut self, text: &str) -> String {
        self.pins.pins.clear();
        let (designs, mut problems): (_, Vec<String>) = {
            let (d, p) = parse_pins(text);
            (d, p.iter().map(|e| e.to_string()).collect())
        };
        for settings in designs {
            if let Err(e) = self.pins.pins.pin_empty(&settings) {
                problems.push(format!("pin: {e}"));
            }
        }
        to_json(&problems)
    }

    /// The pins whose curves are still to compute, as JSON [{id, query, points}]: the
    /// query of each design and the size of its grid (for a `SweepWorker` over every
    /// index of it).
    #[wasm_bindgen(js_name = pinJobs)]
    pub fn pin_jobs(&self) -> String {
        let jobs: Vec<PinJob> = self
            .pins
            .pins
            .list()
            .iter()
            .filter(|p| !p.curve.is_complete())
            .map(|p| PinJob {
                id: p.id,
                query: to_query(&p.settings),
                points: p.curve.frequencies().len(),
            })
            .collect();
        to_json(&jobs)
    }

    /// Take records for pin `id` (as `SweepWorker.solveNext` returns them); whether its
    /// curve is now complete. Records of another curve or impossible ones throw.
    #[wasm_bindgen(js_name = pushPinPoints)]
    pub fn push_pin_points(&mut self, id: u32, records: &[f64]) -> Result<bool, JsValue> {
        self.pins.pins.push(id, records).map_err(js_error)
    }

    /// Whether the chart draws the pinned curves (off while its axis is not f).
    #[wasm_bindgen(js_name = setPinsShown)]
    pub fn set_pins_shown(&mut self, shown: bool) {
        self.pins.shown = shown;
    }

    /// The curves as CSV (as `curvesCsv`) followed by one block per pinned design (its
    /// own header line, documented in the file's header comment).
    #[wasm_bindgen(js_name = curvesCsvWithPins)]
    pub fn curves_csv_with_pins(&self) -> String {
        let csv = self.curves_csv();
        let blocks = self.pins.pins.csv_blocks(self.session.settings());
        if blocks.is_empty() {
            return csv;
        }
        let note = "# pinned designs: after the curves, one block per pin: a line '# pin N: \
                    what differs from this design (pin token; frequencies solved)', then \
                    pin,f_hz [Hz],mean_w [1, full model <w>],mean_velocity_mm_s [mm/s],status\n";
        // The note goes after the header comment, before the column names.
        match csv.find(&format!("\n{}", crate::report::point::CSV_HEADER)) {
            Some(i) => format!("{}\n{note}{}{blocks}", &csv[..i], &csv[i + 1..]),
            None => format!("{note}{csv}{blocks}"),
        }
    }
}

impl Explorer {
    /// How many designs are pinned (drawn on a chart against f only).
    pub(super) fn pins_count(&self) -> usize {
        self.pins.pins.list().len()
    }

    /// The pinned curves the chart draws, in its units (none while they are hidden).
    pub(super) fn pinned_curves(&self) -> Vec<PinnedCurve> {
        if !self.pins.shown {
            return Vec::new();
        }
        let s = self.session.settings();
        self.pins
            .pins
            .samples(s, s.units)
            .into_iter()
            .map(|(label, samples)| PinnedCurve {
                label,
                samples: samples
                    .into_iter()
                    .map(|(f, s)| match s {
                        FullSample::Value(v) => (f, Some(v)),
                        _ => (f, None),
                    })
                    .collect(),
            })
            .collect()
    }
}
