//! The animated bot: its view, drawn onto a canvas or exported as SVG.

use super::{canvas_area, chart_style, js_error, tracking, AnimationView, Explorer, Measured};
use crate::draw::animation::{draw_scene_labelled, Overlay};
use plotters::coord::Shift;
use plotters::prelude::{DrawingArea, IntoDrawingArea};
use wasm_bindgen::prelude::*;
use web_sys::HtmlCanvasElement;

#[wasm_bindgen]
impl Explorer {
    /// The exaggeration that shows a bristle swing of about 8 degrees at the current state.
    #[wasm_bindgen(js_name = suggestedExaggeration)]
    pub fn suggested_exaggeration(&self) -> f64 {
        self.session
            .motion()
            .suggested_exaggeration(8f64.to_radians())
            .min(self.max_exaggeration())
    }

    /// How the bot is animated: time slowed `slow_motion` times (at least 1), displacements
    /// multiplied by `exaggeration` (at least 1), and whether the animation is playing (shown
    /// on the canvas). Kept until changed; [`Explorer::draw_bot`] uses it.
    #[wasm_bindgen(js_name = setAnimationView)]
    pub fn set_animation_view(&mut self, slow_motion: f64, exaggeration: f64, playing: bool) {
        let at_least_one = |v: f64| if v.is_finite() && v >= 1.0 { v } else { 1.0 };
        self.animation = AnimationView {
            slow_motion: at_least_one(slow_motion),
            exaggeration: at_least_one(exaggeration),
            playing,
        };
    }

    /// Draw the bot: in the slow view at animation time `t` seconds with the view set by
    /// [`Explorer::set_animation_view`]; in the travel view at the real time its clock
    /// shows (`t` unused, see `advanceTravel`). Returns JSON {labels, travel}: the text
    /// boxes drawn (CSS px), and `travel` {view, speedup, travel_mm, travel_px, elapsed_s,
    /// travel_mm_2, travel_px_2, moving} for the canvas's data attributes.
    #[wasm_bindgen(js_name = drawBot)]
    pub fn draw_bot(
        &mut self,
        canvas: HtmlCanvasElement,
        t: f64,
        scale: f64,
        dark: bool,
    ) -> Result<String, JsValue> {
        let area = canvas_area(canvas, "bot")?;
        let labels = self
            .draw_bot_on(&area, t, &chart_style(scale, dark, false), false)
            .map_err(js_error)?;
        Ok(self.bot_drawn_json(labels, self.animation.slow_motion))
    }

    /// Draw the bot as `drawBot` does, with the parameters in a caption under it (for
    /// exported images).
    #[wasm_bindgen(js_name = drawBotWithCaption)]
    pub fn draw_bot_with_caption(
        &mut self,
        canvas: HtmlCanvasElement,
        t: f64,
        scale: f64,
        dark: bool,
    ) -> Result<(), JsValue> {
        let area = canvas_area(canvas, "bot")?;
        self.draw_bot_on(&area, t, &chart_style(scale, dark, false), true)
            .map(|_| ())
            .map_err(js_error)
    }

    /// The bot as an SVG document `width` x `height` px at animation time `t` (with the
    /// view set by [`Explorer::set_animation_view`]), with the parameters in a caption.
    #[wasm_bindgen(js_name = botSvg)]
    pub fn bot_svg(
        &mut self,
        width: u32,
        height: u32,
        t: f64,
        dark: bool,
    ) -> Result<String, JsValue> {
        let mut out = String::new();
        {
            let backend =
                Measured::svg(&mut out, (width.clamp(200, 8000), height.clamp(100, 8000)))
                    .ok_or_else(|| js_error("no document to measure the SVG's text with"))?;
            let area = backend.into_drawing_area();
            self.draw_bot_on(&area, t, &chart_style(1.0, dark, false), true)
                .map_err(js_error)?;
        }
        Ok(out)
    }
}

impl Explorer {
    /// Draw the bot onto `area` in the current view; with `caption`, the parameters in a
    /// strip under it.
    fn draw_bot_on<DB: plotters::prelude::DrawingBackend>(
        &mut self,
        area: &DrawingArea<DB, Shift>,
        t: f64,
        style: &crate::draw::ChartStyle,
        caption: bool,
    ) -> Result<Vec<crate::draw::LabelBox>, crate::draw::ChartError> {
        if !caption {
            return self.draw_view_on(area, t, style, false);
        }
        let pen = crate::draw::Pen::sized(style, area.dim_in_pixel().0);
        area.fill(&pen.pal.background)?;
        let mut labels = crate::draw::layout::Labels::new(area.dim_in_pixel(), &pen);
        let strip =
            crate::draw::layout::draw_caption(area, &pen, &self.export_caption(), &mut labels)?;
        let (w, h) = area.dim_in_pixel();
        let scene_area = area
            .clone()
            .shrink((0, 0), (w, h.saturating_sub(strip as u32)));
        self.draw_view_on(&scene_area, t, style, true)
    }

    /// Draw the current view (travel or slow motion) filling `area`; `export` for an image
    /// (the travel view then keeps its scale).
    fn draw_view_on<DB: plotters::prelude::DrawingBackend>(
        &mut self,
        area: &DrawingArea<DB, Shift>,
        t: f64,
        style: &crate::draw::ChartStyle,
        export: bool,
    ) -> Result<Vec<crate::draw::LabelBox>, crate::draw::ChartError> {
        if self.shows_travel() {
            let playing = self.animation.playing;
            return self.draw_travel_on(area, style, playing, export);
        }
        self.draw_slow_motion_on(area, t, style)
    }

    /// The slow-motion view at animation time `t` (s) filling `area`.
    fn draw_slow_motion_on<DB: plotters::prelude::DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        t: f64,
        style: &crate::draw::ChartStyle,
    ) -> Result<Vec<crate::draw::LabelBox>, crate::draw::ChartError> {
        let AnimationView {
            slow_motion: slow,
            exaggeration,
            playing,
        } = self.animation;
        // Capped so that the shaker stays on its canvas.
        let exaggeration = exaggeration.min(self.max_exaggeration());
        let motion = self.session.motion();
        let scene = motion.scene(t / slow, exaggeration);
        let readouts = self.session.readouts();
        let speed = readouts.point.full.mean_velocity_mm_s;
        let hopping = crate::explorer::readouts::hopping_speed(&readouts.point);
        let direction = speed.or(hopping).map(|v| {
            (
                if v >= 0.0 { 1 } else { -1 },
                format!(
                    "{} at {} mm/s",
                    readouts.direction,
                    crate::explorer::speak_speed(v)
                ),
            )
        });
        let lift = motion.lift_exaggeration(exaggeration);
        let message = tracking::bot_message(readouts).or_else(|| {
            (motion.hybrid().is_some() && lift > exaggeration).then(|| {
                format!(
                    "Hopping (hybrid model): the flights' height is exaggerated {lift:.0}× to be \
                     seen."
                )
            })
        });
        let overlay = Overlay {
            slow_motion: slow,
            exaggeration,
            direction,
            message,
            playing,
        };
        draw_scene_labelled(area, &scene, &overlay, style)
    }
}
