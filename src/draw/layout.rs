//! Text layout for the charts: every text is measured first, then placed where it overlaps
//! no other text, no marker line and stays inside the canvas (greedy: the first free
//! candidate position wins), then drawn. The placed boxes are kept, in CSS pixels, for the
//! page's `data-labels` attribute.

use super::{anchor, ChartError, Pen};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};
use plotters::style::FontTransform;
use serde::Serialize;

/// A text box as drawn, in CSS pixels relative to the canvas's top left corner.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LabelBox {
    /// The text (subscripts written inline).
    pub text: String,
    /// Left edge (CSS px).
    pub x: f64,
    /// Top edge (CSS px).
    pub y: f64,
    /// Width (CSS px).
    pub w: f64,
    /// Height (CSS px).
    pub h: f64,
}

impl LabelBox {
    /// Whether the two boxes share any area (touching edges do not count).
    pub fn overlaps(&self, other: &LabelBox) -> bool {
        self.x < other.x + other.w
            && other.x < self.x + self.w
            && self.y < other.y + other.h
            && other.y < self.y + self.h
    }
}

/// An axis-aligned rectangle in device pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    /// Left edge.
    pub x0: f64,
    /// Top edge.
    pub y0: f64,
    /// Right edge.
    pub x1: f64,
    /// Bottom edge.
    pub y1: f64,
}

impl Rect {
    /// The rectangle with top left corner `(x, y)`, `w` wide and `h` high.
    pub fn at(x: f64, y: f64, w: f64, h: f64) -> Self {
        Rect {
            x0: x,
            y0: y,
            x1: x + w,
            y1: y + h,
        }
    }

    /// Width.
    pub fn w(&self) -> f64 {
        self.x1 - self.x0
    }

    /// Height.
    pub fn h(&self) -> f64 {
        self.y1 - self.y0
    }

    /// Whether the rectangles overlap once each is grown by `gap`/2 on every side.
    pub fn overlaps(&self, o: &Rect, gap: f64) -> bool {
        self.x0 < o.x1 + gap && o.x0 < self.x1 + gap && self.y0 < o.y1 + gap && o.y0 < self.y1 + gap
    }

    /// Whether `self` lies inside `outer`.
    pub fn inside(&self, outer: &Rect) -> bool {
        self.x0 >= outer.x0 - 0.01
            && self.x1 <= outer.x1 + 0.01
            && self.y0 >= outer.y0 - 0.01
            && self.y1 <= outer.y1 + 0.01
    }
}

/// One run of a text: normal or subscript.
#[derive(Debug, Clone, PartialEq)]
pub struct Span {
    /// The run's characters.
    pub text: String,
    /// Set smaller and lower (a real subscript).
    pub sub: bool,
}

/// A text made of runs (for real subscripts such as f with "inv" below the line).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RichText(pub Vec<Span>);

impl RichText {
    /// A text of one normal run.
    pub fn plain(text: impl Into<String>) -> Self {
        RichText(vec![Span {
            text: text.into(),
            sub: false,
        }])
    }

    /// This text followed by a subscript run.
    pub fn subscript(mut self, text: impl Into<String>) -> Self {
        self.0.push(Span {
            text: text.into(),
            sub: true,
        });
        self
    }

    /// This text followed by a normal run.
    pub fn then(mut self, text: impl Into<String>) -> Self {
        self.0.push(Span {
            text: text.into(),
            sub: false,
        });
        self
    }

    /// The characters of all runs in order.
    pub fn text(&self) -> String {
        self.0.iter().map(|s| s.text.as_str()).collect()
    }
}

/// Size of subscripts relative to the text.
const SUB_SIZE: f64 = 0.72;

/// A text measured for one font size: its runs and their widths (device px).
#[derive(Debug, Clone)]
pub struct Measured {
    /// The text.
    pub text: RichText,
    /// Font size (CSS px).
    pub size: f64,
    /// Width of each run (device px).
    pub run_w: Vec<f64>,
    /// Total width (device px).
    pub w: f64,
    /// Line height (device px).
    pub h: f64,
    /// Colour.
    pub colour: RGBColor,
}

/// Measure `text` at `size` CSS px with the backend of `area` (the canvas's measureText in
/// the page).
pub fn measure<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    text: RichText,
    size: f64,
    colour: RGBColor,
) -> Result<Measured, ChartError> {
    let mut run_w = Vec::with_capacity(text.0.len());
    for span in &text.0 {
        let font = pen.font(if span.sub { size * SUB_SIZE } else { size });
        let (w, _) = area.estimate_text_size(&span.text, &font.into_text_style(area))?;
        run_w.push(w as f64);
    }
    let size_px = pen.font_px(size);
    let has_sub = text.0.iter().any(|s| s.sub);
    Ok(Measured {
        w: run_w.iter().sum(),
        h: size_px * if has_sub { 1.35 } else { 1.2 },
        run_w,
        text,
        size,
        colour,
    })
}

/// Draw `m` in the box `r` (device px; only its left edge and vertical centre matter).
pub fn draw_measured<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    m: &Measured,
    r: &Rect,
) -> Result<(), ChartError> {
    let size_px = pen.font_px(m.size);
    let has_sub = m.text.0.iter().any(|s| s.sub);
    let centre = if has_sub {
        r.y0 + 0.5 * size_px * 1.2
    } else {
        0.5 * (r.y0 + r.y1)
    };
    let mut x = r.x0;
    for (span, w) in m.text.0.iter().zip(&m.run_w) {
        let (size, dy) = if span.sub {
            (m.size * SUB_SIZE, 0.3 * size_px)
        } else {
            (m.size, 0.0)
        };
        let font = pen.font(size);
        // A run after a space starts with it; SVG drops leading white space, so the run is
        // drawn without it, moved right by the space's width.
        let text = span.text.trim_start();
        let lead = if text.len() < span.text.len() {
            let (trimmed_w, _) =
                area.estimate_text_size(text, &font.clone().into_text_style(area))?;
            w - trimmed_w as f64
        } else {
            0.0
        };
        area.draw(&Text::new(
            text.to_string(),
            ((x + lead).round() as i32, (centre + dy).round() as i32),
            font.color(&m.colour).pos(anchor(HPos::Left, VPos::Center)),
        ))?;
        x += w;
    }
    Ok(())
}

/// The texts of one drawing: what is placed, what must not be covered, and where text may go.
#[derive(Debug, Clone)]
pub struct Labels {
    /// Placed text boxes and their text (device px).
    placed: Vec<(Rect, String)>,
    /// Marker lines and other marks no text may cross (device px).
    obstacles: Vec<Rect>,
    /// The canvas (device px).
    bounds: Rect,
    /// Space kept between boxes (device px).
    gap: f64,
    /// Device px per CSS px.
    scale: f64,
}

impl Labels {
    /// No text yet on a canvas of `size` device px.
    pub fn new(size: (u32, u32), pen: &Pen) -> Self {
        Labels {
            placed: Vec::new(),
            obstacles: Vec::new(),
            bounds: Rect::at(0.0, 0.0, size.0 as f64, size.1 as f64),
            gap: pen.px_f(2.0),
            scale: pen.scale(),
        }
    }

    /// Whether `r` is free: inside the canvas and `within`, clear of every placed box and
    /// obstacle.
    pub fn fits(&self, r: &Rect, within: &Rect) -> bool {
        r.inside(&self.bounds)
            && r.inside(within)
            && self.placed.iter().all(|(p, _)| !p.overlaps(r, self.gap))
            && self.obstacles.iter().all(|o| !o.overlaps(r, self.gap))
    }

    /// Whether `r` is inside the canvas and clear of every placed text box (marks and
    /// lines may cross it).
    pub fn clear_of_text(&self, r: &Rect) -> bool {
        r.inside(&self.bounds) && self.placed.iter().all(|(p, _)| !p.overlaps(r, self.gap))
    }

    /// Take the first free candidate box within `within`, record it for `text`, return it.
    pub fn place(
        &mut self,
        text: &str,
        candidates: impl IntoIterator<Item = Rect>,
        within: &Rect,
    ) -> Option<Rect> {
        let found = candidates.into_iter().find(|r| self.fits(r, within))?;
        self.placed.push((found, text.to_string()));
        Some(found)
    }

    /// Record a box whose place is fixed by construction (axis ticks and titles).
    pub fn fixed(&mut self, text: &str, r: Rect) {
        self.placed.push((r, text.to_string()));
    }

    /// Mark `r` as a mark no text may cover (a marker line, an arrow).
    pub fn obstacle(&mut self, r: Rect) {
        self.obstacles.push(r);
    }

    /// The placed boxes in CSS px.
    pub fn boxes(&self) -> Vec<LabelBox> {
        let s = self.scale;
        self.placed
            .iter()
            .map(|(r, text)| LabelBox {
                text: text.clone(),
                x: r.x0 / s,
                y: r.y0 / s,
                w: r.w() / s,
                h: r.h() / s,
            })
            .collect()
    }

    /// The obstacles (marker lines) in CSS px, for tests.
    pub fn obstacle_boxes(&self) -> Vec<LabelBox> {
        let s = self.scale;
        self.obstacles
            .iter()
            .map(|r| LabelBox {
                text: String::new(),
                x: r.x0 / s,
                y: r.y0 / s,
                w: r.w() / s,
                h: r.h() / s,
            })
            .collect()
    }
}

/// Draw `text` rotated to read upwards, centred at `(cx, cy)` (device px); its box is
/// returned (as laid out: the text's height across, its width up).
pub fn draw_rotated<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    m: &Measured,
    (cx, cy): (f64, f64),
) -> Result<Rect, ChartError> {
    area.draw(&Text::new(
        m.text.text(),
        (cx.round() as i32, cy.round() as i32),
        pen.font(m.size)
            .transform(FontTransform::Rotate270)
            .color(&m.colour)
            .pos(anchor(HPos::Center, VPos::Center)),
    ))?;
    Ok(Rect::at(cx - 0.5 * m.h, cy - 0.5 * m.w, m.h, m.w))
}

/// Candidate boxes `w` x `h` beside a vertical line at `x`: right of it then left of it,
/// at each of the rows starting at `y_top`, `y_top + step`, ... up to `y_max`.
pub fn beside_line(x: f64, gap: f64, w: f64, h: f64, rows: &[f64]) -> Vec<Rect> {
    let mut out = Vec::with_capacity(rows.len() * 2);
    for &y in rows {
        out.push(Rect::at(x + gap, y, w, h));
        out.push(Rect::at(x - gap - w, y, w, h));
    }
    out
}

/// Every row position from `from` to `to` (device px) at spacing `step`.
pub fn rows(from: f64, to: f64, step: f64) -> Vec<f64> {
    let mut out = Vec::new();
    let mut y = from;
    while y <= to && out.len() < 200 {
        out.push(y);
        y += step.max(1.0);
    }
    out
}

/// Whether any two boxes overlap, or one leaves a `width` x `height` canvas: the first
/// problem found, for tests.
pub fn first_problem(boxes: &[LabelBox], width: f64, height: f64) -> Option<String> {
    for (i, a) in boxes.iter().enumerate() {
        if a.x < -0.5 || a.y < -0.5 || a.x + a.w > width + 0.5 || a.y + a.h > height + 0.5 {
            return Some(format!("{a:?} leaves the {width}x{height} canvas"));
        }
        for b in &boxes[i + 1..] {
            if a.overlaps(b) {
                return Some(format!("{a:?} overlaps {b:?}"));
            }
        }
    }
    None
}

/// The sample drawn in front of a key entry, in the style of what it names.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mark {
    /// A solid line (a curve).
    Line(RGBColor),
    /// A dashed line (a dashed curve or marker).
    Dashed(RGBColor),
    /// A solid line with dots on it (computed points joined).
    LineDots(RGBColor),
    /// A shaded block (a region).
    Block(RGBColor),
    /// A cross (a point without a value).
    Cross(RGBColor),
    /// An arrow pointing up (a curve continuing above the axis).
    UpArrow(RGBColor),
    /// An open diamond (a computed point at another boundary than the filled dots').
    Diamond(RGBColor),
    /// A filled five-pointed star (a design found by a search).
    Star(RGBColor),
    /// No mark (a caption or a note).
    Nothing,
}

/// The vertices of a five-pointed star of outer radius `r` centred at `c` (device px).
pub fn star_points(c: (f64, f64), r: f64) -> Vec<(i32, i32)> {
    (0..10)
        .map(|i| {
            let radius = if i % 2 == 0 { r } else { 0.45 * r };
            let a = std::f64::consts::PI * (i as f64 / 5.0 - 0.5);
            (
                (c.0 + radius * a.cos()).round() as i32,
                (c.1 + radius * a.sin()).round() as i32,
            )
        })
        .collect()
}

/// One entry of a key: its mark and its measured label.
#[derive(Debug, Clone)]
pub struct KeyItem {
    /// What the entry names, drawn in front of the label.
    pub mark: Mark,
    /// The label.
    pub label: Measured,
}

/// A key laid out in rows that wrap at the canvas edge.
#[derive(Debug, Clone, Default)]
pub struct Key {
    /// Each entry with the box of its mark and of its label (device px).
    pub entries: Vec<(KeyItem, Rect, Rect)>,
    /// Height taken from the top `y0` (device px), 0 when empty.
    pub height: f64,
}

/// Lay `items` out left to right from `(x0, y0)`, wrapping before `x1` (device px).
pub fn flow_key(items: Vec<KeyItem>, x0: f64, x1: f64, y0: f64, pen: &Pen) -> Key {
    let (mark_w, gap, spacing) = (pen.px_f(22.0), pen.px_f(5.0), pen.px_f(16.0));
    let word_space = pen.px_f(4.0);
    let mut key = Key::default();
    let (mut x, mut y, mut row_h) = (x0, y0, 0.0_f64);
    for item in items {
        let lead = if item.mark == Mark::Nothing {
            0.0
        } else {
            mark_w + gap
        };
        let w = lead + item.label.w;
        // Words of a caption sit a space apart; key entries further.
        let spacing = if item.mark == Mark::Nothing {
            word_space
        } else {
            spacing
        };
        if x > x0 && x + w > x1 {
            x = x0;
            y += row_h + pen.px_f(3.0);
            row_h = 0.0;
        }
        let h = item.label.h;
        let mark = Rect::at(x, y, lead - gap.min(lead), h);
        let label = Rect::at(x + lead, y, item.label.w, h);
        row_h = row_h.max(h);
        x += w + spacing;
        key.entries.push((item, mark, label));
    }
    if !key.entries.is_empty() {
        key.height = y + row_h - y0;
    }
    key
}

/// Draw `key`: each mark, then its label (recorded in `labels`).
pub fn draw_key<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    key: &Key,
    labels: &mut Labels,
) -> Result<(), ChartError> {
    for (item, mark, label) in &key.entries {
        draw_mark(area, pen, &item.mark, mark)?;
        draw_measured(area, pen, &item.label, label)?;
        labels.fixed(&item.label.text.text(), *label);
    }
    Ok(())
}

/// Draw `mark` in the box `r` (device px), centred vertically.
pub fn draw_mark<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    mark: &Mark,
    r: &Rect,
) -> Result<(), ChartError> {
    let (x0, x1) = (r.x0.round() as i32, r.x1.round() as i32);
    let cy = (0.5 * (r.y0 + r.y1)).round() as i32;
    let line = |c: &RGBColor, w: f64| c.stroke_width(pen.stroke(w).max(1));
    match mark {
        Mark::Line(c) => area.draw(&PathElement::new(vec![(x0, cy), (x1, cy)], line(c, 2.5)))?,
        Mark::Dashed(c) => {
            let w = x1 - x0;
            for k in 0..3 {
                let a = x0 + k * w / 3;
                area.draw(&PathElement::new(
                    vec![(a, cy), (a + w / 5, cy)],
                    line(c, 2.0),
                ))?;
            }
        }
        Mark::LineDots(c) => {
            area.draw(&PathElement::new(vec![(x0, cy), (x1, cy)], line(c, 2.5)))?;
            for x in [x0 + (x1 - x0) / 5, x1 - (x1 - x0) / 5] {
                area.draw(&Circle::new((x, cy), pen.px(2.8), c.filled()))?;
            }
        }
        Mark::Block(c) => area.draw(&Rectangle::new(
            [(x0, cy - pen.px(5.0)), (x1, cy + pen.px(5.0))],
            c.mix(0.35).filled(),
        ))?,
        Mark::Cross(c) => draw_cross(area, pen, (0.5 * (r.x0 + r.x1), cy as f64), *c)?,
        Mark::UpArrow(c) => draw_up_arrow(area, pen, (0.5 * (r.x0 + r.x1), cy as f64), *c)?,
        Mark::Diamond(c) => {
            area.draw(&PathElement::new(vec![(x0, cy), (x1, cy)], line(c, 1.5)))?;
            draw_diamond(area, pen, (0.5 * (r.x0 + r.x1), cy as f64), *c)?;
        }
        Mark::Star(c) => area.draw(&Polygon::new(
            star_points((0.5 * (r.x0 + r.x1), cy as f64), pen.px_f(7.0)),
            c.filled(),
        ))?,
        Mark::Nothing => {}
    }
    Ok(())
}

/// A cross of `colour` centred at `c` (device px): a point where a model has no value.
pub fn draw_cross<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    c: (f64, f64),
    colour: RGBColor,
) -> Result<(), ChartError> {
    let r = pen.px_f(4.0);
    let style = colour.stroke_width(pen.stroke(2.0).max(1));
    let (x, y) = c;
    for (dx, dy) in [(r, r), (r, -r)] {
        area.draw(&PathElement::new(
            vec![
                ((x - dx).round() as i32, (y - dy).round() as i32),
                ((x + dx).round() as i32, (y + dy).round() as i32),
            ],
            style,
        ))?;
    }
    Ok(())
}

/// An open diamond of `colour` centred at `c` (device px), its inside the background's
/// colour so that a curve through it does not show.
pub fn draw_diamond<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    c: (f64, f64),
    colour: RGBColor,
) -> Result<(), ChartError> {
    let r = pen.px_f(4.5);
    let (x, y) = c;
    let at = |dx: f64, dy: f64| ((x + dx).round() as i32, (y + dy).round() as i32);
    let corners = vec![at(0.0, -r), at(r, 0.0), at(0.0, r), at(-r, 0.0)];
    area.draw(&Polygon::new(corners.clone(), pen.pal.background.filled()))?;
    let mut outline = corners;
    outline.push(at(0.0, -r));
    area.draw(&PathElement::new(
        outline,
        colour.stroke_width(pen.stroke(2.0).max(1)),
    ))?;
    Ok(())
}

/// A small filled arrow pointing up, its tip at `tip` (device px) minus half its height.
pub fn draw_up_arrow<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    c: (f64, f64),
    colour: RGBColor,
) -> Result<(), ChartError> {
    let (x, y) = c;
    let (hw, hh) = (pen.px_f(4.5), pen.px_f(5.0));
    area.draw(&Polygon::new(
        vec![
            (x.round() as i32, (y - hh).round() as i32),
            ((x - hw).round() as i32, (y + hh).round() as i32),
            ((x + hw).round() as i32, (y + hh).round() as i32),
        ],
        colour.filled(),
    ))?;
    Ok(())
}

/// Draw `caption` in a strip at the bottom of `area` (wrapping between words), recording its
/// boxes in `labels`; returns the strip's height (device px), 0 for no caption.
pub fn draw_caption<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    caption: &str,
    labels: &mut Labels,
) -> Result<f64, ChartError> {
    let (w, h) = area.dim_in_pixel();
    let (w, h) = (w as f64, h as f64);
    let pad = pen.px_f(8.0);
    let items = caption_key_items(area, pen, caption)?;
    let probe = flow_key(items.clone(), pad, w - pad, 0.0, pen);
    if probe.height <= 0.0 {
        return Ok(0.0);
    }
    let key = flow_key(items, pad, w - pad, h - pad * 0.5 - probe.height, pen);
    draw_key(area, pen, &key, labels)?;
    Ok(probe.height + pad)
}

/// A caption as key entries without marks, one per word, so that it wraps.
pub fn caption_key_items<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    caption: &str,
) -> Result<Vec<KeyItem>, ChartError> {
    text_key_items(area, pen, caption, pen.pal.text)
}

/// `text` in `colour` as key entries without marks, one per word, so that it wraps.
pub fn text_key_items<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    text: &str,
    colour: RGBColor,
) -> Result<Vec<KeyItem>, ChartError> {
    let caption = text;
    caption
        .split(' ')
        .filter(|part| !part.trim().is_empty())
        .map(|part| {
            Ok(KeyItem {
                mark: Mark::Nothing,
                label: measure(area, pen, RichText::plain(part.trim_end()), 13.0, colour)?,
            })
        })
        .collect()
}
