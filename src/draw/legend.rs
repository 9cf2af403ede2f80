//! The legend strip across the top of a chart: entries (a mark in the style of what it
//! names, and its label) flowed left to right, wrapping at the canvas edge, with the chart
//! below it. Shared by the velocity and the contact-limit charts.

use super::layout::{flow_key, measure, Key, KeyItem, Mark, RichText};
use super::{ChartError, Pen};
use plotters::coord::Shift;
use plotters::prelude::*;

/// Size of legend text (CSS px, before the pen's zoom).
pub const LEGEND_TEXT_PX: f64 = 13.0;

/// The long wording, or the short one on a narrow canvas.
pub fn wording(narrow: bool, long: &str, short: &str) -> RichText {
    RichText::plain(if narrow { short } else { long })
}

/// Measure the `entries` (mark and text) as key items in the text colour.
pub fn legend_items<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    entries: Vec<(Mark, RichText)>,
) -> Result<Vec<KeyItem>, ChartError> {
    entries
        .into_iter()
        .map(|(mark, text)| {
            Ok(KeyItem {
                mark,
                label: measure(area, pen, text, LEGEND_TEXT_PX, pen.pal.text)?,
            })
        })
        .collect()
}

/// A legend laid out across the top of a canvas.
#[derive(Debug, Clone)]
pub struct LegendStrip {
    /// The entries with their boxes (device px).
    pub key: Key,
    /// Where the chart below the legend begins (device px from the top).
    pub bottom: f64,
}

/// Lay `items` out across the top of a canvas `width` device px wide, inside a padding of
/// 8 CSS px; the chart begins half a padding under the last row (one padding down when
/// there are no items).
pub fn legend_strip(items: Vec<KeyItem>, width: f64, pen: &Pen) -> LegendStrip {
    let pad = pen.px_f(8.0);
    let key = flow_key(items, pad, width - pad, pad, pen);
    let below = if key.height > 0.0 { pad * 0.5 } else { 0.0 };
    LegendStrip {
        bottom: pad + key.height + below,
        key,
    }
}
