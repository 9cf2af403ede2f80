//! Axes drawn by hand so that every text box is known: nice ticks, tick labels sized by
//! the canvas, axis titles that never touch the tick labels, grid lines.

use super::layout::{draw_measured, draw_rotated, measure, Labels, Measured, Rect, RichText};
use super::ticks::{log_ticks, nice_ticks, tick_labels, AxisExponent, Ticks};
use super::{ChartError, Pen};
use crate::model::registry::SettingKey;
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
    /// Whether the axis is logarithmic: `lo` and `hi` are then log10 of the quantity, and
    /// the ticks are at 1, 2, 5 times its powers of ten ([`log_ticks`]).
    pub log: bool,
}

impl<'a> AxisSpec<'a> {
    /// An axis over `lo..=hi` with tick labels and a title from `titles`.
    pub fn labelled(lo: f64, hi: f64, titles: &'a dyn Fn(AxisExponent) -> Vec<String>) -> Self {
        AxisSpec {
            lo,
            hi,
            titles,
            labelled: true,
            log: false,
        }
    }

    /// This axis on a log scale (`lo`, `hi` in decades).
    pub fn logarithmic(self, log: bool) -> Self {
        AxisSpec { log, ..self }
    }
}

/// Nice ticks of an axis, linear or logarithmic.
fn axis_ticks(lo: f64, hi: f64, count: usize, log: bool) -> Ticks {
    match log {
        true => log_ticks(lo, hi, count),
        false => nice_ticks(lo, hi, count),
    }
}

/// The shaker-frequency axis's titles, longest first, in Hz (kHz when the ticks are in
/// thousands).
pub fn frequency_titles(e: AxisExponent) -> Vec<String> {
    let f = XQuantity::FREQUENCY;
    let unit = if e.0 == 3 {
        format!("k{}", f.unit)
    } else {
        f.unit.to_string()
    };
    vec![
        format!("{} {} ({unit})", f.name, f.symbol),
        format!("{} {} ({unit})", f.short_name, f.symbol),
        format!("{} ({unit})", f.symbol),
    ]
}

/// The quantity along a chart's horizontal axis: the shaker frequency, or another
/// parameter a sweep varies (the explorer's `#x-axis`), with its symbol and unit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct XQuantity {
    /// Its symbol as the page writes it (`f`, `k`, `α`, `η`, ...).
    pub symbol: &'static str,
    /// Its unit (`Hz`, `mN·m`, `°`; empty for eta).
    pub unit: &'static str,
    /// What it is, in words (`shaker frequency`, `bristle stiffness`).
    pub name: &'static str,
    /// A shorter name for narrow charts (`frequency`, `stiffness`).
    pub short_name: &'static str,
}

impl XQuantity {
    /// The shaker frequency f (Hz), the default axis.
    pub const FREQUENCY: XQuantity = XQuantity::of(SettingKey::Frequency);

    /// The axis of setting `key`, named as the registry names it.
    pub const fn of(key: SettingKey) -> XQuantity {
        let setting = key.setting();
        XQuantity {
            symbol: setting.symbol,
            unit: setting.unit_sign,
            name: setting.name,
            short_name: setting.short_name,
        }
    }

    /// Whether this is the frequency axis.
    pub fn is_frequency(&self) -> bool {
        *self == XQuantity::FREQUENCY
    }

    /// The axis's titles, longest first, for the power of ten `e` taken out of the ticks
    /// ([`frequency_titles`] for f).
    pub fn titles(&self, e: AxisExponent) -> Vec<String> {
        if self.is_frequency() {
            return frequency_titles(e);
        }
        let unit = match (e.0, self.unit.is_empty()) {
            (0, true) => String::new(),
            (0, false) => format!(" ({})", self.unit),
            (_, true) => format!(" ({})", e.times_ten()),
            (_, false) => format!(" ({} {})", e.times_ten(), self.unit),
        };
        vec![
            format!("{} {}{unit}", self.name, self.symbol),
            format!("{} {}{unit}", self.short_name, self.symbol),
            format!("{}{unit}", self.symbol),
        ]
    }

    /// A value with its unit as the chart's labels write it: "21.00 Hz" for f, else three
    /// significant digits ("3.5 mN·m", "35.2°", "0.1"); "none" for an optional setting that
    /// is absent.
    pub fn value_text(&self, v: f64) -> String {
        if self.is_frequency() {
            return format!("{v:.2} Hz");
        }
        if v == crate::model::registry::ABSENT {
            // An optional setting that is not there (the friction limit: the paper's law).
            return crate::model::registry::ABSENT_TEXT.to_string();
        }
        let number = crate::format::chart_significant(v, 3, 6);
        crate::model::registry::with_unit_sign(&number, self.unit)
    }

    /// A range of values in a sentence: "41.200–43.500 Hz" (one value when both agree).
    pub fn span_text(&self, a: f64, b: f64) -> String {
        if self.is_frequency() {
            return if (b - a).abs() < 1e-9 {
                format!("{a:.3} Hz")
            } else {
                format!("{a:.3}–{b:.3} Hz")
            };
        }
        if (b - a).abs() <= 1e-12 * a.abs().max(1.0) {
            return self.value_text(a);
        }
        let (lo, hi) = (self.value_text(a), self.value_text(b));
        match self.unit {
            "" | "°" => format!("{lo}–{hi}"),
            unit => format!("{}–{hi}", lo.trim_end_matches(unit).trim_end()),
        }
    }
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

/// The fixed spacings of an axis layout (device px), from the tick label size.
#[derive(Debug, Clone, Copy)]
struct Spacing {
    /// Height of one line of tick label text.
    line: f64,
    /// Length of a tick mark.
    tick_len: f64,
    /// Space between a tick and its label, and between labels and titles.
    gap: f64,
    /// Space kept at the edges of the outer rectangle.
    pad: f64,
}

impl Spacing {
    fn new(pen: &Pen, size: f64) -> Self {
        Spacing {
            line: pen.font_px(size) * 1.2,
            tick_len: pen.px_f(4.0),
            gap: pen.px_f(4.0),
            pad: pen.px_f(6.0),
        }
    }
}

/// The ticks, tick labels and titles of one layout pass.
struct AxesText {
    x_ticks: Ticks,
    x_labels: Vec<Measured>,
    x_title: Option<Measured>,
    y_ticks: Ticks,
    y_labels: Vec<Measured>,
    y_title: Option<Measured>,
}

/// What one layout pass found: the texts, and the left margin and title placement they
/// ask for (the next pass uses them).
struct Pass {
    text: AxesText,
    left: f64,
    across: bool,
}

/// The plot rectangle inside `outer` for a left margin `left`, the y title set `across`
/// or not, and tick labels under the x axis when `x_labelled`.
fn plot_rect(
    pen: &Pen,
    s: Spacing,
    outer: Rect,
    left: f64,
    across: bool,
    x_labelled: bool,
) -> Rect {
    let bottom = if x_labelled {
        s.tick_len + s.line + s.gap + s.line + s.pad * 0.5
    } else {
        s.pad
    };
    let top = 0.5 * s.line + s.pad * 0.5 + if across { s.line } else { 0.0 };
    let right = pen.px_f(14.0);
    Rect {
        x0: outer.x0 + left,
        y0: outer.y0 + top,
        x1: outer.x1 - right,
        y1: outer.y1 - bottom,
    }
}

/// Nice ticks on `lo..=hi` for a vertical axis `height` px high, about one per 2.2 lines
/// (2 to 10), and at least two, so that the axis has a scale.
fn vertical_ticks(lo: f64, hi: f64, height: f64, line: f64, log: bool) -> Ticks {
    let mut count = (height / (line * 2.2)).floor().clamp(2.0, 10.0) as usize;
    let mut ticks = axis_ticks(lo, hi, count, log);
    while ticks.values.len() < 2 && count < 12 {
        count += 1;
        ticks = axis_ticks(lo, hi, count, log);
    }
    ticks
}

/// Nice ticks on `lo..=hi` for a horizontal axis `width` px wide: as many as fit with a gap
/// of 1.2 lines between labels (down to two); with their measured labels.
fn horizontal_ticks<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    (lo, hi, log): (f64, f64, bool),
    width: f64,
    (line, size): (f64, f64),
) -> Result<(Ticks, Vec<Measured>), ChartError> {
    let mut count = 10usize;
    loop {
        let t = axis_ticks(lo, hi, count, log);
        let e = AxisExponent::for_ticks(&t);
        let l = measured_ticks(area, pen, &t, e, size)?;
        let widest = l.iter().fold(0.0_f64, |m, l| m.max(l.w));
        let spacing = width / (t.values.len().max(2) - 1) as f64;
        if spacing >= widest + line * 1.2 || count <= 2 {
            return Ok((t, l));
        }
        count -= 1;
    }
}

/// Where the texts of the axes go (device px): one box per tick label (none for a label
/// left out because it would touch its neighbour), the titles.
#[derive(Debug, Clone)]
pub struct AxesTextBoxes {
    /// The box of each x tick label, in tick order.
    pub x_ticks: Vec<Option<Rect>>,
    /// The box of each y tick label, in tick order.
    pub y_ticks: Vec<Option<Rect>>,
    /// The x title's box.
    pub x_title: Option<Rect>,
    /// The y title's box (across above the plot, or upright left of the ticks).
    pub y_title: Option<Rect>,
    /// The upright y title's centre, where its rotated text is anchored.
    y_title_centre: Option<(f64, f64)>,
}

/// What to lay out: the room, the two axes and the tick label size (CSS px).
struct LayoutRequest<'a> {
    outer: Rect,
    x: &'a AxisSpec<'a>,
    y: &'a AxisSpec<'a>,
    size: f64,
}

/// One layout pass for a guessed left margin and y title placement: the plot rectangle
/// and what its ticks and titles ask for.
fn layout_pass<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    req: &LayoutRequest,
    (left, across): (f64, bool),
) -> Result<(Rect, Pass), ChartError> {
    let s = Spacing::new(pen, req.size);
    let plot = plot_rect(pen, s, req.outer, left, across, req.x.labelled);
    if plot.w() < pen.px_f(20.0) || plot.h() < pen.px_f(10.0) {
        return Err(ChartError::Layout);
    }
    let y_ticks = vertical_ticks(req.y.lo, req.y.hi, plot.h(), s.line, req.y.log);
    let y_exp = AxisExponent::for_ticks(&y_ticks);
    let y_labels = measured_ticks(area, pen, &y_ticks, y_exp, req.size)?;
    let widest = y_labels.iter().fold(0.0_f64, |m, l| m.max(l.w));
    // A y title longer than the axis is high is set across, above the plot.
    let room = req.outer.h() - 2.0;
    let y_title = fitting_title(area, pen, (req.y.titles)(y_exp), req.size, room)?;
    let across = y_title.as_ref().is_some_and(|t| t.w > room);
    let title_column = if across { 0.0 } else { s.line + s.gap };
    let left = s.pad + title_column + widest + s.gap + s.tick_len;
    let (x_ticks, x_labels) = horizontal_ticks(
        area,
        pen,
        (req.x.lo, req.x.hi, req.x.log),
        plot.w(),
        (s.line, req.size),
    )?;
    let x_exp = AxisExponent::for_ticks(&x_ticks);
    let x_title = if req.x.labelled {
        let room = req.outer.w() - 2.0 * s.pad;
        fitting_title(area, pen, (req.x.titles)(x_exp), req.size, room)?
    } else {
        None
    };
    let text = AxesText {
        x_ticks,
        x_labels,
        x_title,
        y_ticks,
        y_labels,
        y_title,
    };
    Ok((plot, Pass { text, left, across }))
}

impl Axes {
    /// Lay out the axes in `outer` (device px) with tick labels of `size` CSS px: a first
    /// pass with a guess of the margins, then passes with the measured labels until the
    /// margins settle (three at most).
    pub fn layout<DB: DrawingBackend>(
        area: &DrawingArea<DB, Shift>,
        pen: &Pen,
        outer: Rect,
        x: &AxisSpec,
        y: &AxisSpec,
        size: f64,
    ) -> Result<Axes, ChartError> {
        let s = Spacing::new(pen, size);
        let req = LayoutRequest { outer, x, y, size };
        let mut guess = (s.pad + s.line + s.gap + pen.px_f(40.0) + s.tick_len, false);
        let mut result = None;
        for _ in 0..3 {
            let (plot, pass) = layout_pass(area, pen, &req, guess)?;
            let settled = (pass.left - guess.0).abs() < 0.5 && pass.across == guess.1;
            guess = (pass.left, pass.across);
            result = Some((plot, pass.text));
            if settled {
                break;
            }
        }
        let Some((plot, text)) = result else {
            return Err(ChartError::Layout);
        };
        Ok(Axes::assemble(plot, x, y, text, guess.1))
    }

    /// The axes of `plot` with the texts of the last layout pass.
    fn assemble(plot: Rect, x: &AxisSpec, y: &AxisSpec, text: AxesText, across: bool) -> Axes {
        Axes {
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
            x_ticks: text.x_ticks,
            y_ticks: text.y_ticks,
            x_labels: if x.labelled {
                text.x_labels
            } else {
                Vec::new()
            },
            y_labels: text.y_labels,
            x_title: text.x_title,
            y_title: text.y_title,
            y_title_across: across,
        }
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
        let boxes = self.text_boxes(pen, outer);
        self.draw_texts(area, pen, &boxes)?;
        self.record_texts(&boxes, labels);
        Ok(())
    }

    /// Where the tick labels and titles go in `outer` (device px), without drawing them.
    pub fn text_boxes(&self, pen: &Pen, outer: &Rect) -> AxesTextBoxes {
        let s = Spacing::new(pen, 0.0);
        let (x_ticks, x_bottom) = self.x_tick_boxes(s, outer);
        let (y_ticks, y_left) = self.y_tick_boxes(s, outer);
        let x_title = self.x_title.as_ref().map(|t| {
            let p = self.plot;
            let cx = fit(
                0.5 * (p.x0 + p.x1),
                outer.x0 + 0.5 * t.w,
                outer.x1 - 0.5 * t.w,
            );
            Rect::at(cx - 0.5 * t.w, x_bottom + s.gap, t.w, t.h)
        });
        let (y_title, y_title_centre) = match self.y_title.as_ref() {
            Some(t) => self.y_title_box(t, s, outer, y_left),
            None => (None, None),
        };
        AxesTextBoxes {
            x_ticks,
            y_ticks,
            x_title,
            y_title,
            y_title_centre,
        }
    }

    /// The x tick labels' boxes, centred under their ticks and kept inside `outer` (one
    /// that would touch its neighbour is left out), and the lowest bottom edge among them.
    fn x_tick_boxes(&self, s: Spacing, outer: &Rect) -> (Vec<Option<Rect>>, f64) {
        let p = self.plot;
        let mut last_right = f64::NEG_INFINITY;
        let mut x_bottom = p.y1 + s.tick_len;
        let mut boxes = Vec::with_capacity(self.x_labels.len());
        for (v, m) in self.x_ticks.values.iter().zip(&self.x_labels) {
            let x = self.x.px(*v);
            let left = fit(x - 0.5 * m.w, outer.x0, outer.x1 - m.w);
            if left < last_right + s.gap {
                boxes.push(None);
                continue;
            }
            let r = Rect::at(left, p.y1 + s.tick_len + 0.5 * s.gap, m.w, m.h);
            last_right = r.x1;
            x_bottom = r.y1;
            boxes.push(Some(r));
        }
        (boxes, x_bottom)
    }

    /// The y tick labels' boxes, right-aligned left of their ticks (ticks run upwards: a
    /// label that would touch the one below is left out), and their leftmost edge.
    fn y_tick_boxes(&self, s: Spacing, outer: &Rect) -> (Vec<Option<Rect>>, f64) {
        let p = self.plot;
        let mut y_left = p.x0;
        let mut last_top = f64::INFINITY;
        let mut boxes = Vec::with_capacity(self.y_labels.len());
        for (v, m) in self.y_ticks.values.iter().zip(&self.y_labels) {
            let y = self.y.px(*v);
            let top = fit(y - 0.5 * m.h, outer.y0, outer.y1 - m.h);
            if top + m.h > last_top - 0.5 * s.gap {
                boxes.push(None);
                continue;
            }
            last_top = top;
            let r = Rect::at(p.x0 - s.tick_len - s.gap - m.w, top, m.w, m.h);
            y_left = y_left.min(r.x0);
            boxes.push(Some(r));
        }
        (boxes, y_left)
    }

    /// The y title's box: across, above the plot's top left corner, or upright left of the
    /// tick labels (then also its centre, where the rotated text is anchored).
    fn y_title_box(
        &self,
        t: &Measured,
        s: Spacing,
        outer: &Rect,
        y_left: f64,
    ) -> (Option<Rect>, Option<(f64, f64)>) {
        let p = self.plot;
        if self.y_title_across {
            let r = Rect::at(
                fit(p.x0 - 0.5 * t.w, outer.x0 + s.pad * 0.5, outer.x1 - t.w),
                p.y0 - 0.5 * t.h - t.h,
                t.w,
                t.h,
            );
            return (Some(r), None);
        }
        let cx = (y_left - s.gap - 0.5 * t.h).max(outer.x0 + 0.5 * t.h + 0.5 * s.pad);
        let cy = fit(
            0.5 * (p.y0 + p.y1),
            outer.y0 + 0.5 * t.w,
            outer.y1 - 0.5 * t.w,
        );
        let r = Rect::at(cx - 0.5 * t.h, cy - 0.5 * t.w, t.h, t.w);
        (Some(r), Some((cx, cy)))
    }

    /// Draw the axis lines, the tick marks and the texts at `boxes` (nothing recorded).
    pub fn draw_texts<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        pen: &Pen,
        boxes: &AxesTextBoxes,
    ) -> Result<(), ChartError> {
        let axis = pen.pal.text.stroke_width(pen.hairline());
        let p = self.plot;
        let tick_len = Spacing::new(pen, 0.0).tick_len;
        area.draw(&PathElement::new(
            vec![
                (p.x0 as i32, p.y0 as i32),
                (p.x0 as i32, p.y1 as i32),
                (p.x1 as i32, p.y1 as i32),
            ],
            axis,
        ))?;
        let x_ticks = self.x_ticks.values.iter().zip(&self.x_labels);
        for ((v, m), r) in x_ticks.zip(&boxes.x_ticks) {
            let x = self.x.px(*v).round() as i32;
            let tick = vec![(x, p.y1 as i32), (x, (p.y1 + tick_len) as i32)];
            area.draw(&PathElement::new(tick, axis))?;
            if let Some(r) = r {
                draw_measured(area, pen, m, r)?;
            }
        }
        let y_ticks = self.y_ticks.values.iter().zip(&self.y_labels);
        for ((v, m), r) in y_ticks.zip(&boxes.y_ticks) {
            let y = self.y.px(*v).round() as i32;
            let tick = vec![((p.x0 - tick_len) as i32, y), (p.x0 as i32, y)];
            area.draw(&PathElement::new(tick, axis))?;
            if let Some(r) = r {
                draw_measured(area, pen, m, r)?;
            }
        }
        if let (Some(t), Some(r)) = (&self.x_title, &boxes.x_title) {
            draw_measured(area, pen, t, r)?;
        }
        match (&self.y_title, &boxes.y_title, boxes.y_title_centre) {
            (Some(t), _, Some(centre)) => {
                draw_rotated(area, pen, t, centre)?;
            }
            (Some(t), Some(r), None) => draw_measured(area, pen, t, r)?,
            _ => {}
        }
        Ok(())
    }

    /// Record the boxes of the texts at `boxes` in `labels` (ticks, then titles).
    pub fn record_texts(&self, boxes: &AxesTextBoxes, labels: &mut Labels) {
        let ticks = self.x_labels.iter().zip(&boxes.x_ticks);
        for (m, r) in ticks.chain(self.y_labels.iter().zip(&boxes.y_ticks)) {
            if let Some(r) = r {
                labels.fixed(&m.text.text(), *r);
            }
        }
        for (t, r) in [
            (&self.x_title, boxes.x_title),
            (&self.y_title, boxes.y_title),
        ] {
            if let (Some(t), Some(r)) = (t, r) {
                labels.fixed(&t.text.text(), r);
            }
        }
    }
}

/// `v` moved into `lo..=hi`; when the range is empty (a text longer than its room), `lo`.
fn fit(v: f64, lo: f64, hi: f64) -> f64 {
    v.min(hi).max(lo)
}
