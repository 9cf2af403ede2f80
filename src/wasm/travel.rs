//! The bot canvas's travel view and its second lane, as exports of [`Explorer`]: the view
//! (`travel` or `slow`), the "compare with" frequency f2, the wall-clock time the page
//! lets pass each frame, and the drawing. The state (clock, odometers, trails, the f2
//! orbit) stays here; the page passes a number per frame and reads a short JSON.

use super::{js_error, to_json, Explorer};
use crate::draw::travel::{
    draw_travel_labelled, kept_time_lapse_factor, time_lapse_factor, Lane, TimeLapseKept,
    TravelClock, TravelOverlay,
};
use crate::draw::{ChartError, ChartStyle, LabelBox};
use crate::explorer::lanes::{compare_lane, main_lane};
use crate::explorer::query::{read_compare_frequency, view_options_query, BotView, ViewOptions};
use crate::explorer::{Session, Settings};
use crate::report::tracking::Tracking;
use plotters::coord::Shift;
use plotters::prelude::{DrawingArea, DrawingBackend};
use wasm_bindgen::prelude::*;

/// CSS px per mm assumed before the first drawing tells the real scale.
const DEFAULT_CSS_PX_PER_MM: f64 = 5.0;

/// The bot canvas's view and the travel view's state.
#[derive(Debug, Clone)]
pub(super) struct TravelState {
    /// Which view the canvas shows.
    pub(super) view: BotView,
    /// The second lane's frequency (Hz), None when off.
    compare_hz: Option<f64>,
    /// The lanes for `key`: the current f, then f2 when set.
    lanes: Vec<Lane>,
    /// The settings and f2 the lanes were built for (None: not built yet).
    key: Option<(Settings, Option<f64>)>,
    /// Real time shown, trails.
    clock: TravelClock,
    /// CSS px per mm of the last drawing.
    css_px_per_mm: f64,
    /// Each lane's body in the last drawing (CSS px).
    bodies: Vec<LabelBox>,
    /// Whether the last two drawings had the same scale: the layout has settled (no factor
    /// is chosen or checked on a drawing made while the canvas is being laid out).
    scale_known: bool,
    /// Whether the lanes are to be rebuilt for the same settings (their answer arrived).
    refresh: bool,
    /// The time-lapse factor in use (None until a lane moves): kept across settings and
    /// lanes ([`kept_time_lapse_factor`]).
    time_lapse: Option<f64>,
    /// Whether the user chose `time_lapse` (then it is never chosen again).
    time_lapse_chosen: bool,
    /// The factor before the last automatic change and whether it was too slow, told
    /// until the lanes change again with the factor kept.
    time_lapse_was: Option<(f64, bool)>,
}

impl TravelState {
    /// The "compare with" frequency f2 (Hz), None when off (the tracking plot's second lane).
    pub(super) fn compare_hz(&self) -> Option<f64> {
        self.compare_hz
    }
}

impl Default for TravelState {
    fn default() -> Self {
        TravelState {
            view: BotView::Travel,
            compare_hz: None,
            lanes: Vec::new(),
            key: None,
            clock: TravelClock::default(),
            css_px_per_mm: DEFAULT_CSS_PX_PER_MM,
            bodies: Vec::new(),
            scale_known: false,
            refresh: false,
            time_lapse: None,
            time_lapse_chosen: false,
            time_lapse_was: None,
        }
    }
}

impl TravelState {
    /// Rebuild the lanes when the settings or f2 changed: after a change of f or f2 alone
    /// (the same bot and amplitude, f2 still on or still off) each lane's odometer runs on
    /// from where it was; after any other change the clock restarts. Then settle the
    /// time-lapse factor.
    fn sync(&mut self, session: &Session) {
        let key = (session.settings().clone(), self.compare_hz);
        let same = self.key.as_ref() == Some(&key);
        if same && !self.refresh {
            return self.settle_time_lapse();
        }
        let real = self.clock.real_s();
        let run_on = self.key.as_ref().is_some_and(|(old, f2)| {
            old.differs_only_in_frequency(&key.0) && f2.is_some() == key.1.is_some()
        });
        let main = main_lane(session);
        let mut lanes: Vec<Lane> = std::iter::once(main)
            .chain(self.compare_hz.map(|f2| compare_lane(session, f2)))
            .collect();
        if same || run_on {
            for (lane, old) in lanes.iter_mut().zip(&self.lanes) {
                // The same settings (their answer arrived): the lane keeps its start.
                lane.start = if same { old.start } else { old.handover(real) };
            }
        } else {
            // New lanes start at zero (`LaneStart::default`), the clock with them.
            self.clock = TravelClock::default();
        }
        self.lanes = lanes;
        self.key = Some(key);
        self.refresh = false;
        let before = self.time_lapse;
        self.settle_time_lapse();
        if self.time_lapse == before {
            self.time_lapse_was = None;
        }
    }

    /// Keep the time-lapse factor, or choose it again where it no longer shows the faster
    /// body travel ([`kept_time_lapse_factor`]); nothing is kept while nothing moves or
    /// while the canvas's scale is still settling.
    fn settle_time_lapse(&mut self) {
        let fastest = self.fastest_mm_s();
        if !(fastest > 0.0) || !self.scale_known {
            return;
        }
        let next = kept_time_lapse_factor(
            fastest,
            self.css_px_per_mm,
            self.time_lapse,
            self.time_lapse_chosen,
        );
        if let Some(was) = self.time_lapse.filter(|&k| k != next) {
            self.time_lapse_was = Some((was, was < next));
        }
        self.time_lapse = Some(next);
    }

    /// The faster lane's mean speed (mm/s, absolute; 0 when no lane moves).
    fn fastest_mm_s(&self) -> f64 {
        (self.lanes.iter())
            .filter_map(|l| l.speed_mm_s.ok())
            .fold(0.0, |a: f64, v| a.max(v.abs()))
    }

    /// Rebuild the lanes at the next frame although the settings stay (the current
    /// point's hybrid motion arrived from its worker).
    pub(super) fn invalidate(&mut self) {
        self.refresh = true;
    }

    /// Show the runs from rest of `tracking` (lane i of the tracking plot in lane i) from
    /// now on, with the clock restarted at the moment the shaker is switched on; `None`
    /// goes back to the periodic orbits. The lanes are rebuilt (on the orbits) when the
    /// settings or f2 change.
    pub(super) fn show_from_rest(&mut self, session: &Session, tracking: Option<&Tracking>) {
        self.sync(session);
        for (i, lane) in self.lanes.iter_mut().enumerate() {
            lane.from_rest = tracking
                .and_then(|t| t.lanes.get(i))
                .and_then(|l| l.as_ref().ok())
                .filter(|l| l.transient.is_some())
                .cloned();
        }
        self.clock = TravelClock::default();
    }

    /// Real seconds per wall-clock second: the factor kept ([`TravelState::sync`]), or
    /// the one that puts the faster body at about 35 CSS px per second.
    fn speedup(&self) -> f64 {
        self.time_lapse
            .unwrap_or_else(|| time_lapse_factor(self.fastest_mm_s(), self.css_px_per_mm))
    }

    /// The numbers the page puts on `#bot` (see [`Explorer::draw_bot`]).
    fn readout(&self) -> TravelReadout {
        let real = self.clock.real_s();
        let lane = |i: usize| self.lanes.get(i).map(|l| l.distance_mm(real));
        let px = |mm: Option<f64>| mm.map(|d| d * self.css_px_per_mm);
        TravelReadout {
            view: self.view.token(),
            speedup: self.speedup(),
            travel_mm: lane(0),
            travel_px: px(lane(0)),
            elapsed_s: self.lanes.first().map(|l| l.shown_time_s(real)),
            travel_mm_2: lane(1),
            travel_px_2: px(lane(1)),
            moving: self.lanes.first().is_some_and(|l| l.speed_mm_s.is_ok()),
            bodies: self.bodies.clone(),
        }
    }
}

/// What the page writes on `#bot` after a drawing: `data-view`, `data-speedup`,
/// `data-travel-mm`, `data-travel-px`, `data-elapsed-s`, `data-travel-mm-2`,
/// `data-travel-px-2` (the lane values null in the slow view or without f2), `data-bodies`.
#[derive(Debug, Clone, serde::Serialize)]
pub(super) struct TravelReadout {
    view: &'static str,
    speedup: f64,
    travel_mm: Option<f64>,
    travel_px: Option<f64>,
    elapsed_s: Option<f64>,
    travel_mm_2: Option<f64>,
    travel_px_2: Option<f64>,
    moving: bool,
    /// Each lane's body as last drawn (CSS px; none in the slow view).
    bodies: Vec<LabelBox>,
}

/// A drawing of the bot canvas as JSON: its text boxes and the travel numbers.
#[derive(serde::Serialize)]
pub(super) struct BotDrawn {
    labels: Vec<LabelBox>,
    travel: TravelReadout,
}

#[wasm_bindgen]
impl Explorer {
    /// Show the bot in the `travel` (time-lapse, stroboscopic) or `slow` (slow motion)
    /// view; anything else throws a message.
    #[wasm_bindgen(js_name = setView)]
    pub fn set_view(&mut self, view: &str) -> Result<(), JsValue> {
        self.travel.view = BotView::from_token(view)
            .ok_or_else(|| js_error(format!("view '{view}' is not 'travel' or 'slow'")))?;
        Ok(())
    }

    /// Set the "compare with" frequency f2 from the text of its field (Hz; empty turns the
    /// second lane off). Text that is not a frequency in the range of f throws a message
    /// and leaves f2 as it was.
    #[wasm_bindgen(js_name = setCompareFrequency)]
    pub fn set_compare_frequency(&mut self, text: &str) -> Result<(), JsValue> {
        self.travel.compare_hz = read_compare_frequency(text).map_err(js_error)?;
        Ok(())
    }

    /// Set the travel view's time-lapse factor from its control: "auto" (chosen for the
    /// bots shown and kept while it shows them travel) or a factor of real seconds per
    /// wall-clock second, kept whatever the settings. Anything else throws a message.
    #[wasm_bindgen(js_name = setTimeLapse)]
    pub fn set_time_lapse(&mut self, text: &str) -> Result<(), JsValue> {
        let t = &mut self.travel;
        if text.trim() == "auto" {
            (t.time_lapse, t.time_lapse_chosen, t.time_lapse_was) = (None, false, None);
            return Ok(());
        }
        let factor = crate::explorer::query::read_time_lapse(text).map_err(js_error)?;
        (t.time_lapse, t.time_lapse_chosen, t.time_lapse_was) = (Some(factor), true, None);
        Ok(())
    }

    /// The bot canvas's options as JSON {view, f2 (null when off), time_lapse (the factor
    /// when the user chose it, else null), query (the URL pairs to append to `query()`,
    /// empty for the defaults)}.
    #[wasm_bindgen(js_name = viewOptions)]
    pub fn view_options(&self) -> String {
        #[derive(serde::Serialize)]
        struct Out {
            view: &'static str,
            f2: Option<f64>,
            time_lapse: Option<f64>,
            query: String,
        }
        to_json(&Out {
            view: self.travel.view.token(),
            f2: self.travel.compare_hz,
            time_lapse: self
                .travel
                .time_lapse
                .filter(|_| self.travel.time_lapse_chosen),
            query: view_options_query(self.travel.view, self.travel.compare_hz),
        })
    }

    /// Let `wall_s` seconds of wall-clock time pass in the travel view (the time since the
    /// last frame; the page calls it only while playing). Restarts the odometers first
    /// when the settings or f2 changed.
    #[wasm_bindgen(js_name = advanceTravel)]
    pub fn advance_travel(&mut self, wall_s: f64) {
        self.travel.sync(&self.session);
        let speedup = self.travel.speedup();
        let TravelState { clock, lanes, .. } = &mut self.travel;
        clock.advance(wall_s.min(1.0), speedup, lanes);
    }
}

impl Explorer {
    /// Apply the view options of a loaded query: the view when it is given, f2 always
    /// (off when absent).
    pub(super) fn apply_view_options(&mut self, options: ViewOptions) {
        if let Some(view) = options.view {
            self.travel.view = view;
        }
        self.travel.compare_hz = options.compare_hz;
    }

    /// Turn the second lane off and restart the travel view (on reset).
    pub(super) fn reset_travel(&mut self) {
        let view = self.travel.view;
        self.travel = TravelState {
            view,
            ..TravelState::default()
        };
    }

    /// Whether the bot canvas shows the travel view.
    pub(super) fn shows_travel(&self) -> bool {
        self.travel.view == BotView::Travel
    }

    /// Draw the travel view onto `area` (lanes brought up to date first); keeps the scale
    /// for the time-lapse factor unless `export`.
    pub(super) fn draw_travel_on<DB: DrawingBackend>(
        &mut self,
        area: &DrawingArea<DB, Shift>,
        style: &ChartStyle,
        playing: bool,
        export: bool,
    ) -> Result<Vec<LabelBox>, ChartError> {
        self.travel.sync(&self.session);
        let overlay = TravelOverlay {
            speedup: self.travel.speedup(),
            playing,
            kept: match (self.travel.time_lapse_chosen, self.travel.time_lapse_was) {
                (true, _) => TimeLapseKept::Chosen,
                (false, Some((was, slow))) => TimeLapseKept::ChangedFrom(was, slow),
                (false, None) => TimeLapseKept::Kept,
            },
        };
        let drawn = draw_travel_labelled(
            area,
            &self.travel.lanes,
            &self.travel.clock,
            &overlay,
            style,
        )?;
        if !export {
            let t = &mut self.travel;
            t.scale_known = (drawn.css_px_per_mm - t.css_px_per_mm).abs() <= 1e-9 * t.css_px_per_mm;
            t.css_px_per_mm = drawn.css_px_per_mm;
            t.bodies = drawn.bodies;
        }
        Ok(drawn.labels)
    }

    /// The drawing's text boxes with the travel numbers, as the JSON `drawBot` returns.
    pub(super) fn bot_drawn_json(&self, labels: Vec<LabelBox>, slow_motion: f64) -> String {
        let mut travel = self.travel.readout();
        if !self.shows_travel() {
            travel = TravelReadout {
                view: BotView::Slow.token(),
                speedup: 1.0 / slow_motion,
                travel_mm: None,
                travel_px: None,
                elapsed_s: None,
                travel_mm_2: None,
                travel_px_2: None,
                moving: false,
                bodies: Vec::new(),
            };
        }
        to_json(&BotDrawn { labels, travel })
    }
}
