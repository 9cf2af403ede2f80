//! Marker labels stacked above the plot: a label that cannot sit beside its marker line
//! goes into a strip of rows above the plot, joined to the top of its line by a thin leader
//! line that crosses no text (and no later text crosses it).

use super::layout::{Labels, Measured, Rect};
use super::{ChartError, Pen};
use plotters::coord::Shift;
use plotters::prelude::*;
use serde::Serialize;

/// A thin line from a stacked label down to the top of its marker line (device px).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Leader {
    /// Where it leaves the label (on the label's bottom edge, a little below it).
    pub from: (f64, f64),
    /// Where it meets the marker line (the line's top, at the plot's top edge).
    pub to: (f64, f64),
    /// The colour of the label and its marker line.
    pub colour: RGBColor,
}

/// A leader line in CSS px, as a drawn chart reports it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LeaderLine {
    /// The text of the label it belongs to.
    pub text: String,
    /// Start on the label (x, y in CSS px).
    pub from: (f64, f64),
    /// End on the marker line (x, y in CSS px).
    pub to: (f64, f64),
}

impl Leader {
    /// This leader in CSS px, for the label `text`, at `scale` device px per CSS px.
    pub fn in_css_px(&self, text: &str, scale: f64) -> LeaderLine {
        LeaderLine {
            text: text.to_string(),
            from: (self.from.0 / scale, self.from.1 / scale),
            to: (self.to.0 / scale, self.to.1 / scale),
        }
    }

    /// Draw the leader as a one-CSS-pixel line.
    pub fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        pen: &Pen,
    ) -> Result<(), ChartError> {
        let p = |(x, y): (f64, f64)| (x.round() as i32, y.round() as i32);
        let style = self.colour.stroke_width(pen.hairline());
        area.draw(&PathElement::new(vec![p(self.from), p(self.to)], style))?;
        Ok(())
    }
}

/// The boxes (device px) that cover the segment from `a` to `b` drawn `2 half` wide: one
/// box for a vertical segment, else squares every `half` along it.
pub fn segment_boxes(a: (f64, f64), b: (f64, f64), half: f64) -> Vec<Rect> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    if dx.abs() < 0.5 {
        let x = 0.5 * (a.0 + b.0);
        return vec![Rect {
            x0: x - half,
            y0: a.1.min(b.1),
            x1: x + half,
            y1: a.1.max(b.1),
        }];
    }
    let n = (dx.hypot(dy) / half.max(0.5)).ceil().max(1.0) as usize;
    (0..=n)
        .map(|i| {
            let t = i as f64 / n as f64;
            let (x, y) = (a.0 + dx * t, a.1 + dy * t);
            Rect::at(x - half, y - half, 2.0 * half, 2.0 * half)
        })
        .collect()
}

/// The strip of rows above the plot where labels stack (device px).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stack {
    /// The strip: its left and right edges are the canvas's, its bottom the row nearest
    /// the plot.
    pub strip: Rect,
    /// Number of rows.
    pub rows: usize,
    /// Height of one row (text and spacing).
    pub step: f64,
    /// The plot's top edge, where the marker lines begin.
    pub plot_top: f64,
}

impl Stack {
    /// Put `m` in the first free spot of the stack for the marker line at `line_x`: the
    /// lowest row first, the label over its line first, then beside it with a slanting
    /// leader. A spot counts as free when the label fits and its leader crosses no text.
    /// The label and its leader are recorded in `labels`; `None` when no spot is free.
    pub fn place(
        &self,
        labels: &mut Labels,
        pen: &Pen,
        m: &Measured,
        line_x: f64,
    ) -> Option<(Rect, Leader)> {
        let half = pen.px_f(2.0);
        let inset = pen.px_f(6.0).min(0.5 * m.w);
        let gap = pen.px_f(5.0);
        for row in 0..self.rows {
            let y = self.strip.y1 - (row + 1) as f64 * self.step + 0.5 * (self.step - m.h);
            for x in self.lefts(m.w, line_x, inset, gap) {
                let r = Rect::at(x, y, m.w, m.h);
                if !labels.fits(&r, &self.strip) {
                    continue;
                }
                let anchor = line_x.clamp(r.x0 + inset, r.x1 - inset);
                let leader = Leader {
                    from: (anchor, r.y1 + half + pen.px_f(1.0)),
                    to: (line_x, self.plot_top),
                    colour: m.colour,
                };
                let boxes = segment_boxes(leader.from, leader.to, half);
                if boxes.iter().all(|b| labels.clear_of_text(b)) {
                    labels.fixed(&m.text.text(), r);
                    for b in boxes {
                        labels.obstacle(b);
                    }
                    return Some((r, leader));
                }
            }
        }
        None
    }

    /// Left edges to try for a label `w` wide over the line at `x`: centred, to the right,
    /// to the left of it (its leader straight down), then further away on either side.
    fn lefts(&self, w: f64, x: f64, inset: f64, gap: f64) -> Vec<f64> {
        let mut out = vec![x - 0.5 * w, x - inset, x + inset - w];
        for k in 0..4 {
            let shift = gap + k as f64 * 0.5 * w;
            out.push(x + shift);
            out.push(x - shift - w);
        }
        out
    }
}
