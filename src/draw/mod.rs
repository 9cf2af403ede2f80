//! Charts drawn with plotters on any backend (canvas in the page, SVG natively): one module
//! per plot, sharing units, style, palette and errors from here.

pub mod animation;
pub mod contact_limit;
pub mod time_series;
pub mod velocity;

pub use crate::report::Units;
pub use velocity::{draw_chart, lost_spans, ChartData, FullSample};

use plotters::prelude::*;
use serde::Serialize;
use std::fmt;

/// What the full model gave at one frequency of the sweep.
#[derive(Debug, Clone, Copy)]
pub struct ChartStyle {
    /// Device pixels per CSS pixel (sharp text and lines on high-DPI screens).
    pub scale: f64,
    pub dark: bool,
    /// Narrow canvas (phones): short legend labels.
    pub compact: bool,
}

/// Where the plot landed, so a pointer position can be turned into a frequency.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PlotGeometry {
    /// Left and right edge of the plotting area [device px].
    pub x_px: (i32, i32),
    /// Top and bottom edge [device px].
    pub y_px: (i32, i32),
    pub f_min_hz: f64,
    pub f_max_hz: f64,
    pub y_min: f64,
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

/// A drawing failure, with the backend's message.
#[derive(Debug, Clone, PartialEq)]
pub struct ChartError(pub String);

impl fmt::Display for ChartError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "chart drawing failed: {}", self.0)
    }
}

impl std::error::Error for ChartError {}

/// Device-pixel scale, palette and fonts, shared by every chart.
pub(crate) struct Pen {
    scale: f64,
    pub pal: Palette,
}

impl Pen {
    pub fn new(style: &ChartStyle) -> Self {
        Pen {
            scale: style.scale.clamp(0.5, 8.0),
            pal: Palette::new(style.dark),
        }
    }

    /// CSS pixels to device pixels.
    pub fn px(&self, v: f64) -> i32 {
        (v * self.scale).round() as i32
    }

    /// The sans-serif font at `size` CSS pixels.
    pub fn font(&self, size: f64) -> FontDesc<'static> {
        ("sans-serif", size * self.scale).into_font()
    }
}

/// A text anchor (where a label's reference point sits on the label).
pub(crate) fn anchor(
    h: plotters::style::text_anchor::HPos,
    v: plotters::style::text_anchor::VPos,
) -> plotters::style::text_anchor::Pos {
    plotters::style::text_anchor::Pos::new(h, v)
}

pub(crate) fn fail<E: fmt::Debug>(e: E) -> ChartError {
    ChartError(format!("{e:?}"))
}

/// Colours, chosen from the Okabe-Ito palette (distinguishable with colour-blindness).
#[derive(Debug, Clone, Copy)]
pub struct Palette {
    pub background: RGBColor,
    pub text: RGBColor,
    pub grid: RGBColor,
    pub paper: RGBColor,
    pub loaded: RGBColor,
    pub full: RGBColor,
    pub lost: RGBColor,
    pub current: RGBColor,
    pub band_forward: RGBColor,
    pub band_backward: RGBColor,
}

impl Palette {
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
