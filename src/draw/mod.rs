//! Charts drawn with plotters on any backend (canvas in the page, SVG natively): one module
//! per plot, sharing units, style, palette and errors from here.

pub mod animation;
pub mod axes;
pub mod branches;
pub mod contact_limit;
pub mod dashes;
pub mod hopping;
pub mod layout;
pub mod leaders;
pub mod legend;
pub mod map;
pub mod pinned;
pub mod ticks;
pub mod time_series;
pub mod tracking;
pub mod travel;
pub mod validity;
pub mod velocity;

pub use crate::report::Units;
pub use layout::LabelBox;
pub use velocity::{
    draw_chart, draw_chart_with, lost_spans, shaded_lost_spans, ChartData, ChartDrawn,
    ChartOptions, FullSample, ModelsShown,
};

use plotters::prelude::*;
use plotters_backend::DrawingErrorKind;
use serde::Serialize;
use std::fmt;

/// How a drawing is rendered: pixel density, colour scheme, legend length. Shared by the
/// charts and the animated bot.
#[derive(Debug, Clone, Copy)]
pub struct ChartStyle {
    /// Device pixels per CSS pixel (sharp text and lines on high-DPI screens).
    pub scale: f64,
    /// Dark colour scheme (`prefers-color-scheme: dark`).
    pub dark: bool,
    /// Narrow canvas (phones): short legend labels.
    pub compact: bool,
}

/// Where the plot landed, so a pointer position can be turned into a frequency.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PlotGeometry {
    /// Left and right edge of the plotting area (device px).
    pub x_px: (i32, i32),
    /// Top and bottom edge (device px).
    pub y_px: (i32, i32),
    /// Shaker frequency at the left edge (Hz).
    pub f_min_hz: f64,
    /// Shaker frequency at the right edge (Hz).
    pub f_max_hz: f64,
    /// Mean velocity at the bottom edge, in the chart's units.
    pub y_min: f64,
    /// Mean velocity at the top edge, in the chart's units.
    pub y_max: f64,
}

impl PlotGeometry {
    /// Frequency under the device-pixel column `x`, if inside the plot.
    pub fn frequency_at(&self, x: f64) -> Option<f64> {
        let (l, r) = (self.x_px.0 as f64, self.x_px.1 as f64);
        if !(x >= l && x <= r) || r <= l {
            return None;
        }
        Some(self.f_min_hz + (x - l) / (r - l) * (self.f_max_hz - self.f_min_hz))
    }
}

/// A drawing failure, as plotters reported it (any backend: canvas, SVG, bitmap).
#[derive(Debug, Clone, PartialEq)]
pub enum ChartError {
    /// The backend could not draw; its message.
    Backend(String),
    /// A font could not be loaded or measured; its message.
    Font(String),
    /// The drawing area was already borrowed by another drawing operation.
    AreaInUse,
    /// The layout leaves no room to draw (margins larger than the area).
    Layout,
}

impl fmt::Display for ChartError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "chart drawing failed: ")?;
        match self {
            ChartError::Backend(message) => write!(f, "backend error: {message}"),
            ChartError::Font(message) => write!(f, "font error: {message}"),
            ChartError::AreaInUse => write!(f, "the drawing area is in use by another drawing"),
            ChartError::Layout => write!(f, "the layout leaves no room to draw"),
        }
    }
}

impl std::error::Error for ChartError {}

/// Lets `?` turn any plotters failure, whatever the backend's error type `E`, into a
/// [`ChartError`].
impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for ChartError {
    fn from(e: DrawingAreaErrorKind<E>) -> Self {
        match e {
            DrawingAreaErrorKind::BackendError(DrawingErrorKind::DrawingError(e)) => {
                ChartError::Backend(e.to_string())
            }
            DrawingAreaErrorKind::BackendError(DrawingErrorKind::FontError(e)) => {
                ChartError::Font(e.to_string())
            }
            DrawingAreaErrorKind::SharingError => ChartError::AreaInUse,
            DrawingAreaErrorKind::LayoutError => ChartError::Layout,
        }
    }
}

/// The smallest chart text (CSS px), whatever the canvas size.
pub const MIN_TEXT_PX: f64 = 14.0;

/// Canvas width (CSS px) up to which chart text and lines keep their base size; wider
/// canvases scale them up in proportion (up to [`MAX_ZOOM`] times).
pub const BASE_WIDTH_PX: f64 = 900.0;

/// The largest factor by which chart text and lines grow on a wide canvas.
pub const MAX_ZOOM: f64 = 2.2;

/// Device-pixel scale, palette and fonts, shared by every drawing.
pub struct Pen {
    scale: f64,
    /// Text and line size factor for the canvas width (1 up to [`BASE_WIDTH_PX`]).
    zoom: f64,
    /// The colours of the chosen scheme.
    pub pal: Palette,
}

impl Pen {
    /// The pen for `style`, its scale clamped to 0.5-8 device pixels per CSS pixel; text
    /// and lines at their base size.
    pub fn new(style: &ChartStyle) -> Self {
        Pen {
            scale: style.scale.clamp(0.5, 8.0),
            zoom: 1.0,
            pal: Palette::new(style.dark),
        }
    }

    /// The pen for a canvas `width_px` device pixels wide: text and lines grow with the
    /// width beyond [`BASE_WIDTH_PX`] CSS px, up to [`MAX_ZOOM`] times.
    pub fn sized(style: &ChartStyle, width_px: u32) -> Self {
        let mut pen = Pen::new(style);
        pen.zoom = (width_px as f64 / pen.scale / BASE_WIDTH_PX).clamp(1.0, MAX_ZOOM);
        pen
    }

    /// Device pixels per CSS pixel (clamped).
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// CSS pixels (at base size) to device pixels, rounded.
    pub fn px(&self, v: f64) -> i32 {
        self.px_f(v).round() as i32
    }

    /// CSS pixels (at base size) to device pixels.
    pub fn px_f(&self, v: f64) -> f64 {
        v * self.scale * self.zoom
    }

    /// The font size (device px) of text set at `size` CSS px (base size), never below
    /// [`MIN_TEXT_PX`] CSS px.
    pub fn font_px(&self, size: f64) -> f64 {
        (size * self.zoom).max(MIN_TEXT_PX) * self.scale
    }

    /// A stroke width of `v` CSS pixels, in device pixels.
    pub fn stroke(&self, v: f64) -> u32 {
        self.px(v) as u32
    }

    /// A one-CSS-pixel stroke, never thinner than one device pixel.
    pub fn hairline(&self) -> u32 {
        self.px(1.0).max(1) as u32
    }

    /// The sans-serif font at `size` CSS pixels (base size; see [`Pen::font_px`]).
    pub fn font(&self, size: f64) -> FontDesc<'static> {
        // The family as a variant, not the string "sans-serif": plotters parses family
        // names with `str::to_lowercase`, which links Unicode case tables into the wasm.
        FontDesc::new(FontFamily::SansSerif, self.font_px(size), FontStyle::Normal)
    }
}

/// A text anchor (where a label's reference point sits on the label).
pub(crate) fn anchor(
    h: plotters::style::text_anchor::HPos,
    v: plotters::style::text_anchor::VPos,
) -> plotters::style::text_anchor::Pos {
    plotters::style::text_anchor::Pos::new(h, v)
}

/// Colours, chosen from the Okabe-Ito palette (distinguishable with colour-blindness).
#[derive(Debug, Clone, Copy)]
pub struct Palette {
    /// Canvas background.
    pub background: RGBColor,
    /// Labels, axes, captions.
    pub text: RGBColor,
    /// Grid lines, legend frame, the shaker's base, the bot when it lost contact.
    pub grid: RGBColor,
    /// The paper's asymptotic formula (and the bristles).
    pub paper: RGBColor,
    /// The loaded-equilibrium linearisation (and the bot's body).
    pub loaded: RGBColor,
    /// The full nonlinear model.
    pub full: RGBColor,
    /// Contact lost (n < 0), and the shaker's marker.
    pub lost: RGBColor,
    /// The current frequency and drive, and the body's marker.
    pub current: RGBColor,
    /// The paper's experimental band of forward motion, and the forward arrow.
    pub band_forward: RGBColor,
    /// The paper's experimental band of backward motion, and the backward arrow.
    pub band_backward: RGBColor,
}

impl Palette {
    /// The light palette, or the dark one when `dark`.
    pub fn new(dark: bool) -> Self {
        if dark {
            Palette {
                background: RGBColor(0x16, 0x18, 0x1d),
                text: RGBColor(0xe8, 0xe8, 0xe8),
                grid: RGBColor(0x3a, 0x3e, 0x47),
                paper: RGBColor(0xf0, 0xb0, 0x30),
                loaded: RGBColor(0x56, 0xb4, 0xe9),
                full: RGBColor(0xf5, 0xf5, 0xf5),
                lost: RGBColor(0xff, 0x6e, 0x40),
                current: RGBColor(0x2e, 0xd3, 0xa0),
                band_forward: RGBColor(0x2e, 0xd3, 0xa0),
                band_backward: RGBColor(0xcc, 0x79, 0xa7),
            }
        } else {
            Palette {
                background: RGBColor(0xff, 0xff, 0xff),
                text: RGBColor(0x1a, 0x1a, 0x1a),
                grid: RGBColor(0xdd, 0xdd, 0xdd),
                paper: RGBColor(0xb0, 0x6c, 0x00),
                loaded: RGBColor(0x00, 0x5a, 0x9c),
                full: RGBColor(0x11, 0x11, 0x11),
                lost: RGBColor(0xd5, 0x5e, 0x00),
                current: RGBColor(0x00, 0x7a, 0x5a),
                band_forward: RGBColor(0x00, 0x9e, 0x73),
                band_backward: RGBColor(0xcc, 0x79, 0xa7),
            }
        }
    }
}
