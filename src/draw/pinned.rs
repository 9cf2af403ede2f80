//! Pinned designs on the velocity chart: each pinned full-model curve in its own colour,
//! with a legend entry naming what differs from the current design.
//!
//! The four colours differ from the three models' (orange, blue, black or white), from
//! the contact-lost orange and the current-frequency green, and each has a light and a
//! dark-scheme variant readable on that background.

use super::layout::{Mark, RichText};
use super::{ChartError, Pen};
use plotters::coord::Shift;
use plotters::prelude::*;

/// One pinned design's curve as the chart shows it.
#[derive(Debug, Clone, PartialEq)]
pub struct PinnedCurve {
    /// Its legend text, e.g. "pin 1: k 2.5 mN·m, α 40°".
    pub label: String,
    /// Its full-model samples in the chart's units, in frequency order: (f in Hz, the
    /// mean velocity, or `None` where the orbit lost contact or did not converge).
    pub samples: Vec<(f64, Option<f64>)>,
}

/// The pins' colours on a light background: purple, crimson, brown, olive.
const LIGHT: [RGBColor; 4] = [
    RGBColor(0x7b, 0x3f, 0xb5),
    RGBColor(0xc2, 0x18, 0x5b),
    RGBColor(0x8d, 0x5a, 0x3c),
    RGBColor(0x7a, 0x7a, 0x00),
];

/// The pins' colours on a dark background: lilac, pink, tan, yellow-green.
const DARK: [RGBColor; 4] = [
    RGBColor(0xc3, 0x9b, 0xff),
    RGBColor(0xff, 0x7e, 0xb6),
    RGBColor(0xd9, 0xa8, 0x7e),
    RGBColor(0xd4, 0xe1, 0x57),
];

/// The colour of pin `index` (from 0) for `pen`'s scheme.
pub fn pin_colour(pen: &Pen, index: usize) -> RGBColor {
    let bg = pen.pal.background;
    let dark = u32::from(bg.0) + u32::from(bg.1) + u32::from(bg.2) < 3 * 0x80;
    let colours = if dark { &DARK } else { &LIGHT };
    colours[index % colours.len()]
}

/// The CSS colour (`#rrggbb`) of pin `index` in the light or dark scheme, for the page's
/// swatches.
pub fn pin_css_colour(dark: bool, index: usize) -> String {
    let colours = if dark { &DARK } else { &LIGHT };
    let RGBColor(r, g, b) = colours[index % colours.len()];
    format!("#{r:02x}{g:02x}{b:02x}")
}

/// The legend entries of the pins, in order.
pub fn legend_entries(pen: &Pen, pinned: &[PinnedCurve]) -> Vec<(Mark, RichText)> {
    pinned
        .iter()
        .enumerate()
        .map(|(i, p)| {
            (
                Mark::Line(pin_colour(pen, i)),
                RichText::plain(p.label.clone()),
            )
        })
        .collect()
}

/// Every finite value of the pinned curves (for the chart's y range).
pub fn values(pinned: &[PinnedCurve]) -> impl Iterator<Item = f64> + '_ {
    pinned.iter().flat_map(|p| {
        p.samples
            .iter()
            .filter_map(|(_, v)| v.filter(|v| v.is_finite()))
    })
}

/// Draw each pinned curve in its colour through `px` (frequency and value to device px),
/// only its samples within `f_range` (Hz): runs of values as lines, single ones as dots.
pub fn draw_pinned<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    pinned: &[PinnedCurve],
    f_range: (f64, f64),
    px: &dyn Fn(f64, f64) -> (i32, i32),
) -> Result<(), ChartError> {
    for (i, p) in pinned.iter().enumerate() {
        let colour = pin_colour(pen, i);
        let inside: Vec<(f64, Option<f64>)> = p
            .samples
            .iter()
            .copied()
            .filter(|(f, _)| *f >= f_range.0 && *f <= f_range.1)
            .collect();
        for run in inside.split(|(_, v)| !v.is_some_and(f64::is_finite)) {
            let points: Vec<(i32, i32)> = run
                .iter()
                .filter_map(|&(f, v)| v.map(|v| px(f, v)))
                .collect();
            match points.len() {
                0 => {}
                1 => area.draw(&Circle::new(points[0], pen.px(2.0), colour.filled()))?,
                _ => area.draw(&PathElement::new(
                    points,
                    colour.stroke_width(pen.stroke(2.0).max(1)),
                ))?,
            }
        }
    }
    Ok(())
}
