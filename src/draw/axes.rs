//! Axes drawn by hand so that every text box is known: nice ticks, tick labels sized by
//! the canvas, axis titles that never touch the tick labels, grid lines.

use super::layout::{draw_measured, draw_rotated, measure, Labels, Measured, Rect, RichText};
use super::ticks::{nice_ticks, tick_labels, AxisExponent, Ticks};
use super::{ChartError, Pen};
use plotters::coord::Shift;
use plotters::prelude::*;

/// A linear map from axis values to device pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisMap {
    /// Value at pixel `p0`.
    pub lo: f64,
    /// Value at pixel `p1`.
    pub hi: f64,
    /// Pixel of `lo`.
    pub p0: f64,
    /// Pixel of `hi`.
    pub p1: f64,
}

impl AxisMap {
    /// The pixel of value `v` (not clamped).
    pub fn px(&self, v: f64) -> f64 {
        self.p0 + (v - self.lo) / (self.hi - self.lo) * (self.p1 - self.p0)
    }

    /// The value at pixel `p`.
    pub fn value(&self, p: f64) -> f64 {
        self.lo + (p - self.p0) / (self.p1 - self.p0) * (self.hi - self.lo)
    }
}

/// One axis to lay out: its range and its titles, longest first (the first that fits is
/// used); a title is made for the power of ten taken out of the tick labels.
pub struct AxisSpec<'a> {
    /// Value range.
    pub lo: f64,
    /// Value range.
    pub hi: f64,
    /// Titles for a given power of ten, longest first.
    pub titles: &'a dyn Fn(AxisExponent) -> Vec<String>,
    /// Whether tick labels and the title are drawn (the upper panels share the time axis).
    pub labelled: bool,
}

/// A laid-out plot: where the data goes and the two axes' maps and ticks.
#[derive(Debug, Clone)]
pub struct Axes {
    /// The plotting area (device px).
    pub plot: Rect,
    /// Horizontal map.
    pub x: AxisMap,
    /// Vertical map (pixel rows grow downwards).
    pub y: AxisMap,
    x_ticks: Ticks,
    y_ticks: Ticks,
    x_labels: Vec<Measured>,
    y_labels: Vec<Measured>,
    x_title: Option<Measured>,
    y_title: Option<Measured>,
    /// Whether the y title is set across, above the plot (it is longer than the axis).
    y_title_across: bool,
}

/// Tick labels of `ticks` measured at `size`.
fn measured_ticks<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    ticks: &Ticks,
    exponent: AxisExponent,
    size: f64,
) -> Result<Vec<Measured>, ChartError> {
    tick_labels(ticks, exponent)
        .into_iter()
        .map(|t| measure(area, pen, RichText::plain(t), size, pen.pal.text))
        .collect()
}

/// The first title of `titles` no longer than `room` device px, else the shortest.
fn fitting_title<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    titles: Vec<String>,
    size: f64,
    room: f64,
) -> Result<Option<Measured>, ChartError> {
    let mut best: Option<Measured> = None;
    for t in titles {
        let m = measure(area, pen, RichText::plain(t), size, pen.pal.text)?;
        if m.w <= room {
            return Ok(Some(m));
        }
        if best.as_ref().is_none_or(|b| m.w < b.w) {
            best = Some(m);
        }
    }
    Ok(best)
}

impl Axes {
    /// Lay out the axes in `outer` (device px) with tick labels of `size` CSS px.
    pub fn layout<DB: DrawingBackend>(
        area: &DrawingArea<DB, Shift>,
        pen: &Pen,
        outer: Rect,
        x: &AxisSpec,
        y: &AxisSpec,
        size: f64,
    ) -> Result<Axes, ChartError> {
        let line = pen.font_px(size) * 1.2;
        let (tick_len, gap, pad) = (pen.px_f(4.0), pen.px_f(4.0), pen.px_f(6.0));
        // First pass with a guess of the margins, second with the measured labels.
        let mut left = pad + line + gap + pen.px_f(40.0) + tick_len;
        let mut plot = outer;
        // A y title longer than the axis is high is set across, above the plot.
        let mut across = false;
        let mut result = None;
        for _ in 0..3 {
            let bottom = if x.labelled {
                tick_len + line + gap + line + pad * 0.5
            } else {
                pad
            };
            let top = 0.5 * line + pad * 0.5 + if across { line } else { 0.0 };
            let right = pen.px_f(14.0);
            plot = Rect {
                x0: outer.x0 + left,
                y0: outer.y0 + top,
                x1: outer.x1 - right,
                y1: outer.y1 - bottom,
            };
            if plot.w() < pen.px_f(20.0) || plot.h() < pen.px_f(10.0) {
                return Err(ChartError::Layout);
            }
            let mut y_count = (plot.h() / (line * 2.2)).floor().clamp(2.0, 10.0) as usize;
            let mut y_ticks = nice_ticks(y.lo, y.hi, y_count);
            // At least two ticks, so that the axis has a scale.
            while y_ticks.values.len() < 2 && y_count < 12 {
                y_count += 1;
                y_ticks = nice_ticks(y.lo, y.hi, y_count);
            }
            let y_exp = AxisExponent::for_ticks(&y_ticks);
            let y_labels = measured_ticks(area, pen, &y_ticks, y_exp, size)?;
            let widest = y_labels.iter().fold(0.0_f64, |m, l| m.max(l.w));
            let y_title = fitting_title(area, pen, (y.titles)(y_exp), size, outer.h() - 2.0)?;
            let new_across = y_title.as_ref().is_some_and(|t| t.w > outer.h() - 2.0);
            let title_column = if new_across { 0.0 } else { line + gap };
            let new_left = pad + title_column + widest + gap + tick_len;
            // x ticks: as many as fit with a gap of 1.5 em between labels.
            let mut x_count = 10usize;
            let (x_ticks, x_labels) = loop {
                let t = nice_ticks(x.lo, x.hi, x_count);
                let e = AxisExponent::for_ticks(&t);
                let l = measured_ticks(area, pen, &t, e, size)?;
                let widest = l.iter().fold(0.0_f64, |m, l| m.max(l.w));
                let spacing = plot.w() / (t.values.len().max(2) - 1) as f64;
                if spacing >= widest + line * 1.2 || x_count <= 2 {
                    break (t, l);
                }
                x_count -= 1;
            };
            let x_exp = AxisExponent::for_ticks(&x_ticks);
            let x_title = if x.labelled {
                fitting_title(area, pen, (x.titles)(x_exp), size, outer.w() - 2.0 * pad)?
            } else {
                None
            };
            let settled = (new_left - left).abs() < 0.5 && new_across == across;
            left = new_left;
            across = new_across;
            result = Some((x_ticks, x_labels, x_title, y_ticks, y_labels, y_title));
            if settled {
                break;
            }
        }
        let Some((x_ticks, x_labels, x_title, y_ticks, y_labels, y_title)) = result else {
            return Err(ChartError::Layout);
        };
        Ok(Axes {
            plot,
            x: AxisMap {
                lo: x.lo,
                hi: x.hi,
                p0: plot.x0,
                p1: plot.x1,
            },
            y: AxisMap {
                lo: y.lo,
                hi: y.hi,
                p0: plot.y1,
                p1: plot.y0,
            },
            x_ticks,
            y_ticks,
            x_labels: if x.labelled { x_labels } else { Vec::new() },
            y_labels,
            x_title,
            y_title,
            y_title_across: across,
        })
    }

    /// Grid lines at the ticks, then the axis lines (drawn first, behind the data).
    pub fn draw_grid<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        pen: &Pen,
    ) -> Result<(), ChartError> {
        let grid = pen.pal.grid.stroke_width(pen.hairline());
        let p = self.plot;
        for v in &self.x_ticks.values {
            let x = self.x.px(*v).round() as i32;
            area.draw(&PathElement::new(
                vec![(x, p.y0 as i32), (x, p.y1 as i32)],
                grid,
            ))?;
        }
        for v in &self.y_ticks.values {
            let y = self.y.px(*v).round() as i32;
            area.draw(&PathElement::new(
                vec![(p.x0 as i32, y), (p.x1 as i32, y)],
                grid,
            ))?;
        }
        Ok(())
    }

    /// The axis lines, ticks, tick labels and titles; their boxes go into `labels`.
    pub fn draw_labels<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        pen: &Pen,
        labels: &mut Labels,
        outer: &Rect,
    ) -> Result<(), ChartError> {
        let axis = pen.pal.text.stroke_width(pen.hairline());
        let p = self.plot;
        let (tick_len, gap, pad) = (pen.px_f(4.0), pen.px_f(4.0), pen.px_f(6.0));
        area.draw(&PathElement::new(
            vec![
                (p.x0 as i32, p.y0 as i32),
                (p.x0 as i32, p.y1 as i32),
                (p.x1 as i32, p.y1 as i32),
            ],
            axis,
        ))?;
        // x tick labels, centred under their ticks, kept inside `outer`; one that would
        // touch its neighbour is left out.
        let mut last_right = f64::NEG_INFINITY;
        let mut x_bottom = p.y1 + tick_len;
        for (v, m) in self.x_ticks.values.iter().zip(&self.x_labels) {
            let x = self.x.px(*v);
            area.draw(&PathElement::new(
                vec![
                    (x.round() as i32, p.y1 as i32),
                    (x.round() as i32, (p.y1 + tick_len) as i32),
                ],
                axis,
            ))?;
            let left = fit(x - 0.5 * m.w, outer.x0, outer.x1 - m.w);
            if left < last_right + gap {
                continue;
            }
            let r = Rect::at(left, p.y1 + tick_len + 0.5 * gap, m.w, m.h);
            draw_measured(area, pen, m, &r)?;
            labels.fixed(&m.text.text(), r);
            last_right = r.x1;
            x_bottom = r.y1;
        }
        let mut y_left = p.x0;
        let mut last_top = f64::INFINITY;
        for (v, m) in self.y_ticks.values.iter().zip(&self.y_labels) {
            let y = self.y.px(*v);
            area.draw(&PathElement::new(
                vec![
                    ((p.x0 - tick_len) as i32, y.round() as i32),
                    (p.x0 as i32, y.round() as i32),
                ],
                axis,
            ))?;
            let top = fit(y - 0.5 * m.h, outer.y0, outer.y1 - m.h);
            // Ticks run upwards: a label that would touch the one below is left out.
            if top + m.h > last_top - 0.5 * gap {
                continue;
            }
            last_top = top;
            let r = Rect::at(p.x0 - tick_len - gap - m.w, top, m.w, m.h);
            draw_measured(area, pen, m, &r)?;
            labels.fixed(&m.text.text(), r);
            y_left = y_left.min(r.x0);
        }
        if let Some(t) = &self.x_title {
            let cx = fit(
                0.5 * (p.x0 + p.x1),
                outer.x0 + 0.5 * t.w,
                outer.x1 - 0.5 * t.w,
            );
            let r = Rect::at(cx - 0.5 * t.w, x_bottom + gap, t.w, t.h);
            draw_measured(area, pen, t, &r)?;
            labels.fixed(&t.text.text(), r);
        }
        if let (Some(t), true) = (&self.y_title, self.y_title_across) {
            let r = Rect::at(
                fit(p.x0 - 0.5 * t.w, outer.x0 + pad * 0.5, outer.x1 - t.w),
                p.y0 - 0.5 * t.h - t.h,
                t.w,
                t.h,
            );
            draw_measured(area, pen, t, &r)?;
            labels.fixed(&t.text.text(), r);
        } else if let Some(t) = &self.y_title {
            let cx = (y_left - gap - 0.5 * t.h).max(outer.x0 + 0.5 * t.h + 0.5 * pad);
            let cy = fit(
                0.5 * (p.y0 + p.y1),
                outer.y0 + 0.5 * t.w,
                outer.y1 - 0.5 * t.w,
            );
            let r = draw_rotated(area, pen, t, (cx, cy))?;
            labels.fixed(&t.text.text(), r);
        }
        Ok(())
    }
}

/// `v` moved into `lo..=hi`; when the range is empty (a text longer than its room), `lo`.
fn fit(v: f64, lo: f64, hi: f64) -> f64 {
    v.min(hi).max(lo)
}
