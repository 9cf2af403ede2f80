//! Backends that measure text with a canvas (measureText): the page's canvases, and the
//! SVG exports (measured with a detached canvas, so the layout matches the fonts the
//! browser has).
//!
//! Both are one type, [`Measured`]`<`[`Surface`]`>`: a canvas or an SVG document behind
//! one enum. The drawing code is generic over the backend, so with two backend types every
//! chart would be compiled twice into the wasm module (about a fifth of its size); with one
//! it is compiled once, and the enum's match per drawing call costs nothing measurable.
//!
//! plotters' browser font code measures text by inserting a styled `<span>` into the page,
//! which a strict Content-Security-Policy (no inline styles) blocks, and which forces a page
//! layout for every label. This wrapper delegates all drawing to plotters-canvas and answers
//! `estimate_text_size` from `CanvasRenderingContext2d::measureText` instead.
//!
//! The charts are laid out afresh on every redraw and measure the same few dozen texts
//! (ticks, titles, legend) each time; each measurement crosses into JS twice (font, then
//! text). The answers are kept in a small memo: for one font string and one text,
//! `measureText` answers the same width for the whole life of the document.

use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind,
};
use plotters_canvas::CanvasBackend;

use plotters::prelude::SVGBackend;
use std::cell::RefCell;
use std::collections::HashMap;
use wasm_bindgen::JsCast;
use web_sys::{CanvasRenderingContext2d, HtmlCanvasElement};

/// Entries kept in the memo of text widths before it is emptied (a chart draws fewer than
/// a hundred distinct texts; dragging a slider makes new tick and marker texts).
const TEXT_WIDTH_MEMO_ENTRIES: usize = 2048;

thread_local! {
    /// Width (px) that `measureText` answered for (font string, text).
    static TEXT_WIDTHS: RefCell<HashMap<(String, String), f64>> = RefCell::new(HashMap::new());
}

/// The width of `text` in `font` as `context.measureText` gives it, from the memo when it
/// was measured before; None when the browser does not answer.
fn measured_width(context: &CanvasRenderingContext2d, font: String, text: &str) -> Option<f64> {
    let key = (font, text.to_owned());
    if let Some(width) = TEXT_WIDTHS.with(|m| m.borrow().get(&key).copied()) {
        return Some(width);
    }
    context.set_font(&key.0);
    let width = context.measure_text(text).ok()?.width();
    TEXT_WIDTHS.with(|m| {
        let mut memo = m.borrow_mut();
        if memo.len() >= TEXT_WIDTH_MEMO_ENTRIES {
            memo.clear();
        }
        memo.insert(key, width);
    });
    Some(width)
}

/// A backend `B` whose text is measured with a canvas's 2D context.
pub struct Measured<B> {
    inner: B,
    context: CanvasRenderingContext2d,
}

/// The page's canvas or an SVG export, measuring with a canvas.
pub type MeasuredCanvas<'a> = Measured<Surface<'a>>;

/// Where a drawing goes: the page's canvas, or an SVG document being written.
pub enum Surface<'a> {
    /// A `<canvas>` of the page.
    Canvas(CanvasBackend),
    /// An SVG document written into a string.
    Svg(SVGBackend<'a>),
}

/// A drawing call that failed on a [`Surface`], with the backend's own message.
#[derive(Debug)]
pub struct SurfaceError(String);

impl std::fmt::Display for SurfaceError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for SurfaceError {}

/// The same failure with the backend's error as text.
fn unify<E: std::error::Error + Send + Sync>(
    e: DrawingErrorKind<E>,
) -> DrawingErrorKind<SurfaceError> {
    match e {
        DrawingErrorKind::DrawingError(e) => {
            DrawingErrorKind::DrawingError(SurfaceError(e.to_string()))
        }
        DrawingErrorKind::FontError(e) => DrawingErrorKind::FontError(e),
    }
}

/// Call `$method` on whichever backend the surface is, with the error made common.
macro_rules! on_surface {
    ($surface:expr, $b:ident => $call:expr) => {
        match $surface {
            Surface::Canvas($b) => $call.map_err(unify),
            Surface::Svg($b) => $call.map_err(unify),
        }
    };
}

impl DrawingBackend for Surface<'_> {
    type ErrorType = SurfaceError;

    fn get_size(&self) -> (u32, u32) {
        match self {
            Surface::Canvas(b) => b.get_size(),
            Surface::Svg(b) => b.get_size(),
        }
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<SurfaceError>> {
        on_surface!(self, b => b.ensure_prepared())
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<SurfaceError>> {
        on_surface!(self, b => b.present())
    }

    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<SurfaceError>> {
        on_surface!(self, b => b.draw_pixel(point, color))
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<SurfaceError>> {
        on_surface!(self, b => b.draw_line(from, to, style))
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<SurfaceError>> {
        on_surface!(self, b => b.draw_rect(upper_left, bottom_right, style, fill))
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<SurfaceError>> {
        on_surface!(self, b => b.draw_path(path, style))
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<SurfaceError>> {
        on_surface!(self, b => b.draw_circle(center, radius, style, fill))
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<SurfaceError>> {
        on_surface!(self, b => b.fill_polygon(vert, style))
    }

    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<SurfaceError>> {
        match self {
            Surface::Canvas(b) => b.draw_text(text, style, pos).map_err(unify),
            Surface::Svg(b) => b.draw_text(text, &SvgTextSize(style), pos).map_err(unify),
        }
    }
}

/// plotters' SVG backend writes `font-size` as the style's size divided by this factor.
const PLOTTERS_SVG_FONT_DIVISOR: f64 = 1.24;

/// A text style whose size is multiplied by [`PLOTTERS_SVG_FONT_DIVISOR`], so that the SVG
/// backend writes the size the text was measured and laid out at (without it every SVG
/// text came out 1/1.24 of its measured width: gaps after subscripts and between words).
struct SvgTextSize<'s, S>(&'s S);

impl<S: BackendTextStyle> BackendTextStyle for SvgTextSize<'_, S> {
    type FontError = S::FontError;

    fn color(&self) -> BackendColor {
        self.0.color()
    }

    fn size(&self) -> f64 {
        self.0.size() * PLOTTERS_SVG_FONT_DIVISOR
    }

    fn transform(&self) -> plotters_backend::FontTransform {
        self.0.transform()
    }

    fn style(&self) -> plotters_backend::FontStyle {
        self.0.style()
    }

    fn anchor(&self) -> plotters_backend::text_anchor::Pos {
        self.0.anchor()
    }

    fn family(&self) -> plotters_backend::FontFamily<'_> {
        self.0.family()
    }

    fn layout_box(&self, text: &str) -> Result<((i32, i32), (i32, i32)), Self::FontError> {
        self.0.layout_box(text)
    }

    fn draw<E, DrawFunc: FnMut(i32, i32, BackendColor) -> Result<(), E>>(
        &self,
        text: &str,
        pos: BackendCoord,
        draw: DrawFunc,
    ) -> Result<Result<(), E>, Self::FontError> {
        self.0.draw(text, pos, draw)
    }
}

/// The 2D context of `canvas`, if it has one.
fn context_of(canvas: &HtmlCanvasElement) -> Option<CanvasRenderingContext2d> {
    canvas
        .get_context("2d")
        .ok()??
        .dyn_into::<CanvasRenderingContext2d>()
        .ok()
}

impl MeasuredCanvas<'static> {
    /// None if the canvas has no 2D context.
    pub fn new(canvas: HtmlCanvasElement) -> Option<Self> {
        let context = context_of(&canvas)?;
        let inner = Surface::Canvas(CanvasBackend::with_canvas_object(canvas)?);
        Some(Measured { inner, context })
    }
}

impl<'a> MeasuredCanvas<'a> {
    /// An SVG drawing of `size` px into `out`, measured with a detached canvas; None
    /// without a document or a 2D context.
    pub fn svg(out: &'a mut String, size: (u32, u32)) -> Option<Self> {
        let canvas: HtmlCanvasElement = web_sys::window()?
            .document()?
            .create_element("canvas")
            .ok()?
            .dyn_into()
            .ok()?;
        let context = context_of(&canvas)?;
        Some(Measured {
            inner: Surface::Svg(SVGBackend::with_string(out, size)),
            context,
        })
    }
}

impl<B: DrawingBackend> DrawingBackend for Measured<B> {
    type ErrorType = B::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.inner.get_size()
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.ensure_prepared()
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.present()
    }

    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.draw_pixel(point, color)
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.draw_line(from, to, style)
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.draw_rect(upper_left, bottom_right, style, fill)
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.draw_path(path, style)
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.draw_circle(center, radius, style, fill)
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.fill_polygon(vert, style)
    }

    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.draw_text(text, style, pos)
    }

    fn estimate_text_size<S: BackendTextStyle>(
        &self,
        text: &str,
        style: &S,
    ) -> Result<(u32, u32), DrawingErrorKind<B::ErrorType>> {
        let font = format!(
            "{} {}px {}",
            style.style().as_str(),
            style.size(),
            style.family().as_str()
        );
        let width = measured_width(&self.context, font, text)
            .unwrap_or(0.6 * style.size() * text.chars().count() as f64);
        Ok((
            width.ceil().max(0.0) as u32,
            style.size().ceil().max(0.0) as u32,
        ))
    }
}
