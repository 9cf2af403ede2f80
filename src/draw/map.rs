//! The design map: a grid of cells coloured by the full model's mean velocity over two
//! parameters, on any plotters backend.
//!
//! A diverging colour scale centred on 0 (forward blue, backward red: the ColorBrewer RdBu
//! ends, distinguishable with the common colour-vision deficiencies; a light and a dark
//! version), a colour bar in the chart's units, the zero contour (the inversion line, by
//! marching squares on the cell centres) drawn as a line, cells without a value in their
//! own styles (contact lost: grey with a diagonal hatch; the singular force balance: ochre
//! with the other diagonal; not converged: a solid dark
//! fill; invalid inputs: background with a cross-hatch), the current design as a ring, a
//! legend listing what is drawn, and axes with the parameters' names and units.

use super::axes::{Axes, AxisSpec};
use super::layout::{
    draw_measured, draw_rotated, measure, star_points, Labels, Mark, Rect, RichText,
};
use super::legend::{legend_items, legend_strip, wording, LEGEND_TEXT_PX};
use super::pinned::pin_colour;
use super::ticks::{nice_ticks, tick_labels, AxisExponent};
use super::{ChartError, ChartStyle, LabelBox, Pen, Units};
use plotters::coord::Shift;
use plotters::prelude::*;
use serde::Serialize;

/// What one cell shows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MapShade {
    /// The mean velocity, in the map's units (mm/s or normalised w).
    Value(f64),
    /// The orbit loses contact.
    ContactLost,
    /// The orbits end where the bristle tips' force balance is singular (the normal force
    /// grows without bound): beyond the model's reach.
    ForceBalanceSingular,
    /// The solver did not converge.
    NotConverged,
    /// The inputs are impossible (bristles that collapse).
    Invalid,
    /// Not computed yet.
    Pending,
}

/// One axis of the map: its range (the first and last cell's centres) and titles,
/// longest first.
#[derive(Debug, Clone, PartialEq)]
pub struct MapAxis {
    /// Value at the first cell's centre.
    pub from: f64,
    /// Value at the last cell's centre.
    pub to: f64,
    /// Titles, longest first (the first that fits is used), e.g. "shaker frequency f (Hz)".
    pub titles: Vec<String>,
    /// Whether the cells are spaced evenly in the logarithm (a log axis).
    pub log: bool,
}

impl MapAxis {
    /// A value's position along the axis: the value, or its log10 on a log axis.
    fn position(&self, v: f64) -> f64 {
        match self.log {
            true => v.log10(),
            false => v,
        }
    }
}

/// What a mark on the map is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MapMarkKind {
    /// The speed optimiser's answer: a star.
    Optimum,
    /// Pinned design number `index` (0-based): a diamond in its colour.
    Pin(usize),
}

/// A design marked on the map at (x, y).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapMark {
    /// What it is.
    pub kind: MapMarkKind,
    /// Its x parameter's value.
    pub x: f64,
    /// Its y parameter's value.
    pub y: f64,
}

/// Everything the map drawing needs.
#[derive(Debug, Clone, PartialEq)]
pub struct MapData {
    /// The parameter across.
    pub x: MapAxis,
    /// The parameter up.
    pub y: MapAxis,
    /// Cells along x.
    pub nx: usize,
    /// Cells along y.
    pub ny: usize,
    /// Cell (ix, iy) at `iy * nx + ix`.
    pub cells: Vec<MapShade>,
    /// The units of the values (the colour bar's title).
    pub units: Units,
    /// The current design (x, y), marked when inside the map.
    pub current: Option<(f64, f64)>,
    /// Other designs marked when inside the map: the optimiser's answer, the pins.
    pub marks: Vec<MapMark>,
    /// Fraction of the cells computed (a note while below 1).
    pub progress: f64,
}

impl MapData {
    fn shade(&self, ix: usize, iy: usize) -> MapShade {
        self.cells
            .get(iy * self.nx + ix)
            .copied()
            .unwrap_or(MapShade::Pending)
    }

    fn value(&self, ix: usize, iy: usize) -> Option<f64> {
        match self.shade(ix, iy) {
            MapShade::Value(v) if v.is_finite() => Some(v),
            _ => None,
        }
    }

    fn has(&self, what: MapShade) -> bool {
        self.cells.contains(&what)
    }
}

/// Where the map's plot landed (device px) and the values at its edges, so a pointer
/// position can be turned into a cell.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MapGeometry {
    /// Left and right edge of the plot (device px).
    pub x_px: (f64, f64),
    /// Top and bottom edge of the plot (device px).
    pub y_px: (f64, f64),
    /// Cells along x and along y.
    pub cells: (usize, usize),
}

impl MapGeometry {
    /// The cell (ix, iy) under device pixel (px, py), if inside the plot.
    pub fn cell_at(&self, px: f64, py: f64) -> Option<(usize, usize)> {
        let (l, r) = self.x_px;
        let (t, b) = self.y_px;
        if !(px >= l && px <= r && py >= t && py <= b) || r <= l || b <= t {
            return None;
        }
        let (nx, ny) = self.cells;
        let ix = (((px - l) / (r - l)) * nx as f64).floor() as usize;
        let iy = (((b - py) / (b - t)) * ny as f64).floor() as usize;
        Some((ix.min(nx.saturating_sub(1)), iy.min(ny.saturating_sub(1))))
    }
}

/// What drawing the map produced: every text box (CSS px), the plot's geometry and the
/// colour scale's half-range (values beyond it are drawn at the ends).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MapDrawn {
    /// Every text drawn.
    pub labels: Vec<LabelBox>,
    /// The plot, for pointer look-ups.
    pub geometry: MapGeometry,
    /// The colour scale runs from -`scale_max` to `scale_max`.
    pub scale_max: f64,
    /// The marks drawn inside the plot, by kind (`optimum`, `pin`).
    pub marked: Vec<&'static str>,
}

/// The cells' colours of one scheme.
#[derive(Debug, Clone, Copy)]
struct MapColours {
    backward: [RGBColor; 2],
    centre: RGBColor,
    forward: [RGBColor; 2],
    lost: RGBColor,
    lost_hatch: RGBColor,
    singular: RGBColor,
    not_converged: RGBColor,
    invalid_hatch: RGBColor,
}

impl MapColours {
    fn new(dark: bool) -> Self {
        if dark {
            MapColours {
                backward: [RGBColor(0xb4, 0x55, 0x4a), RGBColor(0xff, 0x8a, 0x6e)],
                centre: RGBColor(0x2c, 0x2f, 0x36),
                forward: [RGBColor(0x3f, 0x7c, 0xb5), RGBColor(0x8c, 0xc8, 0xff)],
                lost: RGBColor(0x6a, 0x6a, 0x6a),
                lost_hatch: RGBColor(0xa8, 0xa8, 0xa8),
                singular: RGBColor(0x7a, 0x68, 0x36),
                not_converged: RGBColor(0xe6, 0xe6, 0xe6),
                invalid_hatch: RGBColor(0x80, 0x80, 0x80),
            }
        } else {
            MapColours {
                backward: [RGBColor(0xef, 0x8a, 0x62), RGBColor(0xb2, 0x18, 0x2b)],
                centre: RGBColor(0xf7, 0xf7, 0xf7),
                forward: [RGBColor(0x67, 0xa9, 0xcf), RGBColor(0x21, 0x66, 0xac)],
                lost: RGBColor(0xbd, 0xbd, 0xbd),
                lost_hatch: RGBColor(0x73, 0x73, 0x73),
                singular: RGBColor(0xdf, 0xc2, 0x7d),
                not_converged: RGBColor(0x25, 0x25, 0x25),
                invalid_hatch: RGBColor(0x9a, 0x9a, 0x9a),
            }
        }
    }

    /// The colour of value `v` on the scale -`max`..`max` (clamped at the ends).
    fn of(&self, v: f64, max: f64) -> RGBColor {
        let t = (v / max).clamp(-1.0, 1.0);
        let ends = if t >= 0.0 {
            self.forward
        } else {
            self.backward
        };
        let a = t.abs();
        if a <= 0.5 {
            mix(self.centre, ends[0], a / 0.5)
        } else {
            mix(ends[0], ends[1], (a - 0.5) / 0.5)
        }
    }
}

fn mix(a: RGBColor, b: RGBColor, t: f64) -> RGBColor {
    let c = |x: u8, y: u8| (x as f64 + (y as f64 - x as f64) * t).round() as u8;
    RGBColor(c(a.0, b.0), c(a.1, b.1), c(a.2, b.2))
}

/// The colour scale's half-range: the 95th percentile of |value| (so that one sharp
/// resonance does not wash the rest out), at least the largest value's 1e-3 and never 0.
fn scale_max(data: &MapData) -> f64 {
    let mut mags: Vec<f64> = data
        .cells
        .iter()
        .filter_map(|c| match c {
            MapShade::Value(v) if v.is_finite() => Some(v.abs()),
            _ => None,
        })
        .collect();
    if mags.is_empty() {
        return 1.0;
    }
    mags.sort_by(f64::total_cmp);
    let top = mags[mags.len() - 1];
    let p95 = mags[((mags.len() - 1) as f64 * 0.95).round() as usize];
    let m = p95.max(top * 1e-3);
    if m > 0.0 {
        m
    } else {
        1.0
    }
}

/// Paints the cells' colours at once as an image `nx` x `ny` (RGBA bytes, rows from the
/// top) stretched over the plot (device px), without smoothing: a canvas does that in one
/// call where thousands of rectangles take long.
pub type CellImagePainter<'a> =
    &'a mut dyn FnMut(&Rect, usize, usize, &[u8]) -> Result<(), ChartError>;

/// Draw the map onto `area`, filling it; returns its text boxes and geometry.
pub fn draw_map<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    data: &MapData,
    style: &ChartStyle,
) -> Result<MapDrawn, ChartError> {
    draw_map_painted(area, data, style, None)
}

/// [`draw_map`], with the cells' colours painted as one image by `painter` (the page's
/// canvas); the hatching of cells without a value is drawn over it as usual.
pub fn draw_map_with_image<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    data: &MapData,
    style: &ChartStyle,
    painter: CellImagePainter,
) -> Result<MapDrawn, ChartError> {
    draw_map_painted(area, data, style, Some(painter))
}

fn draw_map_painted<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    data: &MapData,
    style: &ChartStyle,
    painter: Option<CellImagePainter>,
) -> Result<MapDrawn, ChartError> {
    let (w, h) = area.dim_in_pixel();
    let pen = Pen::sized(style, w);
    let colours = MapColours::new(style.dark);
    area.fill(&pen.pal.background)?;
    let mut labels = Labels::new((w, h), &pen);
    let narrow = (w as f64) / pen.scale() < 560.0;
    let items = legend_items(area, &pen, legend_entries(data, &pen, &colours, narrow))?;
    let legend = legend_strip(items, w as f64, &pen);
    draw_legend(area, &pen, &colours, &legend.key, &mut labels)?;
    let max = scale_max(data);
    let bar = ColourBar::measure(area, &pen, data.units, max)?;
    let outer = Rect {
        x0: 0.0,
        y0: legend.bottom,
        x1: w as f64 - bar.width,
        y1: h as f64,
    };
    let axes = map_axes(area, &pen, data, outer)?;
    match painter {
        Some(paint) => {
            paint(
                &axes.plot,
                data.nx,
                data.ny,
                &cell_image(&pen, &colours, data, max),
            )?;
            draw_hatches(area, &pen, &colours, data, &axes)?;
        }
        None => draw_cells(area, &pen, &colours, data, &axes, max)?,
    }
    draw_zero_contour(area, &pen, data, &axes)?;
    let marked = draw_current(area, &pen, data, &axes)?;
    axes.draw_labels(area, &pen, &mut labels, &outer)?;
    bar.draw(area, &pen, &colours, &axes.plot, w as f64, &mut labels)?;
    let p = axes.plot;
    Ok(MapDrawn {
        labels: labels.boxes(),
        geometry: MapGeometry {
            x_px: (p.x0, p.x1),
            y_px: (p.y0, p.y1),
            cells: (data.nx, data.ny),
        },
        scale_max: max,
        marked,
    })
}

/// The axes: each parameter from the edge of its first cell to the edge of its last.
fn map_axes<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    data: &MapData,
    outer: Rect,
) -> Result<Axes, ChartError> {
    let edges = |a: &MapAxis, n: usize| {
        let (from, to) = (a.position(a.from), a.position(a.to));
        let half = 0.5 * (to - from) / (n.max(2) - 1) as f64;
        (from - half, to + half)
    };
    let titled = |a: &MapAxis| {
        let titles = a.titles.clone();
        move |e: AxisExponent| {
            let suffix = if e.0 == 0 {
                String::new()
            } else {
                format!(" ({})", e.times_ten())
            };
            titles.iter().map(|t| format!("{t}{suffix}")).collect()
        }
    };
    let (x_titles, y_titles) = (titled(&data.x), titled(&data.y));
    let (x0, x1) = edges(&data.x, data.nx);
    let (y0, y1) = edges(&data.y, data.ny);
    let x = AxisSpec::labelled(x0, x1, &x_titles).logarithmic(data.x.log);
    let y = AxisSpec::labelled(y0, y1, &y_titles).logarithmic(data.y.log);
    Axes::layout(area, pen, outer, &x, &y, LEGEND_TEXT_PX)
}

/// The legend's entries, only for what is drawn; the marks are drawn by [`draw_legend`]
/// in the cells' own styles (the colours here only tell the entries apart).
fn legend_entries(
    data: &MapData,
    pen: &Pen,
    colours: &MapColours,
    narrow: bool,
) -> Vec<(Mark, RichText)> {
    let t = |long: &str, short: &str| wording(narrow, long, short);
    let mut items = vec![
        (Mark::Block(colours.forward[1]), t("forward", "forward")),
        (Mark::Block(colours.backward[1]), t("backward", "backward")),
        (
            Mark::Line(pen.pal.text),
            t("⟨v⟩ = 0 (inversion)", "⟨v⟩ = 0"),
        ),
    ];
    let statuses = [
        (MapShade::ContactLost, "contact lost (hops)", "contact lost"),
        (
            MapShade::ForceBalanceSingular,
            "force balance singular (n unbounded)",
            "n unbounded",
        ),
        (MapShade::NotConverged, "not converged", "not converged"),
        (
            MapShade::Invalid,
            "impossible (bristles collapse)",
            "collapse",
        ),
    ];
    for (shade, long, short) in statuses {
        if data.has(shade) {
            items.push((Mark::Block(status_key(shade)), t(long, short)));
        }
    }
    if data.current.is_some() {
        items.push((Mark::Cross(pen.pal.text), t("current design", "current")));
    }
    if data.marks.iter().any(|m| m.kind == MapMarkKind::Optimum) {
        items.push((Mark::Star(pen.pal.text), t("fastest design", "fastest")));
    }
    if let Some(first) = data.marks.iter().find_map(|m| match m.kind {
        MapMarkKind::Pin(i) => Some(i),
        MapMarkKind::Optimum => None,
    }) {
        items.push((
            Mark::Diamond(pin_colour(pen, first)),
            t("pinned designs", "pinned"),
        ));
    }
    if data.progress < 1.0 {
        let pct = (data.progress * 100.0).floor();
        items.push((Mark::Nothing, RichText::plain(format!("computing… {pct}%"))));
    }
    items
}

/// A colour that names a status in the legend's entries (only compared, never drawn).
fn status_key(shade: MapShade) -> RGBColor {
    match shade {
        MapShade::ContactLost => RGBColor(1, 0, 0),
        MapShade::NotConverged => RGBColor(2, 0, 0),
        MapShade::ForceBalanceSingular => RGBColor(4, 0, 0),
        _ => RGBColor(3, 0, 0),
    }
}

/// The legend: each entry's swatch in the style of the cells it names, then its label.
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    colours: &MapColours,
    key: &super::layout::Key,
    labels: &mut Labels,
) -> Result<(), ChartError> {
    for (item, mark, label) in &key.entries {
        let cy = 0.5 * (mark.y0 + mark.y1);
        let swatch = Rect {
            x0: mark.x0,
            y0: cy - pen.px_f(6.0),
            x1: mark.x1,
            y1: cy + pen.px_f(6.0),
        };
        match item.mark {
            Mark::Block(c) if c == colours.forward[1] => fill(area, &swatch, c)?,
            Mark::Block(c) if c == colours.backward[1] => fill(area, &swatch, c)?,
            Mark::Block(c) if c == status_key(MapShade::ContactLost) => {
                draw_status(area, pen, colours, MapShade::ContactLost, &swatch)?
            }
            Mark::Block(c) if c == status_key(MapShade::NotConverged) => {
                draw_status(area, pen, colours, MapShade::NotConverged, &swatch)?
            }
            Mark::Block(c) if c == status_key(MapShade::ForceBalanceSingular) => {
                draw_status(area, pen, colours, MapShade::ForceBalanceSingular, &swatch)?
            }
            Mark::Block(_) => draw_status(area, pen, colours, MapShade::Invalid, &swatch)?,
            Mark::Line(c) => {
                let y = cy.round() as i32;
                let style = c.stroke_width(pen.stroke(2.0).max(1));
                area.draw(&PathElement::new(
                    vec![(mark.x0 as i32, y), (mark.x1 as i32, y)],
                    style,
                ))?;
            }
            Mark::Cross(_) => draw_ring(area, pen, (0.5 * (mark.x0 + mark.x1), cy))?,
            Mark::Star(_) => draw_star(area, pen, (0.5 * (mark.x0 + mark.x1), cy))?,
            Mark::Diamond(c) => draw_pin_mark(area, pen, (0.5 * (mark.x0 + mark.x1), cy), c)?,
            _ => {}
        }
        draw_measured(area, pen, &item.label, label)?;
        labels.fixed(&item.label.text.text(), *label);
    }
    Ok(())
}

fn fill<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    r: &Rect,
    c: RGBColor,
) -> Result<(), ChartError> {
    area.draw(&Rectangle::new(
        [
            (r.x0.floor() as i32, r.y0.floor() as i32),
            (r.x1.ceil() as i32, r.y1.ceil() as i32),
        ],
        c.filled(),
    ))?;
    Ok(())
}

/// A cell (or a legend swatch) `r` in the style of a status without a value.
fn draw_status<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    colours: &MapColours,
    shade: MapShade,
    r: &Rect,
) -> Result<(), ChartError> {
    fill(area, r, cell_colour(pen, colours, shade, 1.0))?;
    hatch(area, pen, colours, shade, r)
}

/// The hatch of a cell (or swatch) `r` without a value: one diagonal for contact lost,
/// the other for the singular force balance, both for invalid inputs, none for the others.
fn hatch<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    colours: &MapColours,
    shade: MapShade,
    r: &Rect,
) -> Result<(), ChartError> {
    let line = |c: RGBColor| c.stroke_width(pen.hairline());
    let (a, b) = ((r.x0, r.y1), (r.x1, r.y0));
    let diagonal = |p: (f64, f64), q: (f64, f64)| {
        vec![
            (p.0.round() as i32, p.1.round() as i32),
            (q.0.round() as i32, q.1.round() as i32),
        ]
    };
    match shade {
        MapShade::ContactLost => {
            area.draw(&PathElement::new(diagonal(a, b), line(colours.lost_hatch)))?;
        }
        MapShade::ForceBalanceSingular => {
            let other = diagonal((r.x0, r.y0), (r.x1, r.y1));
            area.draw(&PathElement::new(other, line(colours.lost_hatch)))?;
        }
        MapShade::Invalid => {
            let style = line(colours.invalid_hatch);
            area.draw(&PathElement::new(diagonal(a, b), style))?;
            area.draw(&PathElement::new(
                diagonal((r.x0, r.y0), (r.x1, r.y1)),
                style,
            ))?;
        }
        _ => {}
    }
    Ok(())
}

/// Every cell: its colour, or its status's style.
fn draw_cells<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    colours: &MapColours,
    data: &MapData,
    axes: &Axes,
    max: f64,
) -> Result<(), ChartError> {
    for iy in 0..data.ny {
        for ix in 0..data.nx {
            let r = cell_rect(&axes.plot, data, ix, iy);
            match data.shade(ix, iy) {
                MapShade::Value(v) => fill(area, &r, colours.of(v, max))?,
                MapShade::Pending => fill(area, &r, pen.pal.grid)?,
                status => draw_status(area, pen, colours, status, &r)?,
            }
        }
    }
    Ok(())
}

/// The fill colour of a cell.
fn cell_colour(pen: &Pen, colours: &MapColours, shade: MapShade, max: f64) -> RGBColor {
    match shade {
        MapShade::Value(v) => colours.of(v, max),
        MapShade::Pending => pen.pal.grid,
        MapShade::ContactLost => colours.lost,
        MapShade::ForceBalanceSingular => colours.singular,
        MapShade::NotConverged => colours.not_converged,
        MapShade::Invalid => pen.pal.background,
    }
}

/// The cells' fill colours as RGBA bytes, `nx` x `ny`, the top row (largest y) first.
fn cell_image(pen: &Pen, colours: &MapColours, data: &MapData, max: f64) -> Vec<u8> {
    let mut out = Vec::with_capacity(data.nx * data.ny * 4);
    for iy in (0..data.ny).rev() {
        for ix in 0..data.nx {
            let c = cell_colour(pen, colours, data.shade(ix, iy), max);
            out.extend_from_slice(&[c.0, c.1, c.2, 255]);
        }
    }
    out
}

/// Cell (ix, iy)'s rectangle on the plot `p` (device px; rows grow upwards).
fn cell_rect(p: &Rect, data: &MapData, ix: usize, iy: usize) -> Rect {
    let (cw, ch) = (p.w() / data.nx as f64, p.h() / data.ny as f64);
    Rect {
        x0: p.x0 + ix as f64 * cw,
        x1: p.x0 + (ix + 1) as f64 * cw,
        y0: p.y1 - (iy + 1) as f64 * ch,
        y1: p.y1 - iy as f64 * ch,
    }
}

/// The hatching of the cells without a value, over their fill.
fn draw_hatches<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    colours: &MapColours,
    data: &MapData,
    axes: &Axes,
) -> Result<(), ChartError> {
    for iy in 0..data.ny {
        for ix in 0..data.nx {
            let shade = data.shade(ix, iy);
            if matches!(
                shade,
                MapShade::ContactLost | MapShade::ForceBalanceSingular | MapShade::Invalid
            ) {
                hatch(
                    area,
                    pen,
                    colours,
                    shade,
                    &cell_rect(&axes.plot, data, ix, iy),
                )?;
            }
        }
    }
    Ok(())
}

/// The zero contour's segments (device px): marching squares on the cell centres, over
/// squares whose four corners all have a value; a saddle is split by the mean of the four.
pub fn zero_contour(data: &MapData, axes_plot: &Rect) -> Vec<[(f64, f64); 2]> {
    let p = axes_plot;
    let (cw, ch) = (p.w() / data.nx as f64, p.h() / data.ny as f64);
    let centre = |ix: f64, iy: f64| (p.x0 + (ix + 0.5) * cw, p.y1 - (iy + 0.5) * ch);
    let mut out = Vec::new();
    for iy in 0..data.ny.saturating_sub(1) {
        for ix in 0..data.nx.saturating_sub(1) {
            let corners = [(ix, iy), (ix + 1, iy), (ix + 1, iy + 1), (ix, iy + 1)];
            let v: Vec<f64> = corners
                .iter()
                .filter_map(|&(i, j)| data.value(i, j))
                .collect();
            if v.len() < 4 {
                continue;
            }
            // Where the zero crosses each edge (in cell units), corner k to corner k + 1.
            let cross = |k: usize| {
                let (a, b) = (v[k], v[(k + 1) % 4]);
                ((a > 0.0) != (b > 0.0)).then(|| {
                    let t = a / (a - b);
                    let (i0, j0) = corners[k];
                    let (i1, j1) = corners[(k + 1) % 4];
                    let lerp = |u: usize, w: usize| u as f64 + (w as f64 - u as f64) * t;
                    centre(lerp(i0, i1), lerp(j0, j1))
                })
            };
            let hits: Vec<(f64, f64)> = (0..4).filter_map(cross).collect();
            match hits.len() {
                2 => out.push([hits[0], hits[1]]),
                4 => {
                    let mean = v.iter().sum::<f64>() / 4.0;
                    // Pair the crossings so that the centre's sign stays with corner 0's.
                    if (mean > 0.0) == (v[0] > 0.0) {
                        out.push([hits[0], hits[1]]);
                        out.push([hits[2], hits[3]]);
                    } else {
                        out.push([hits[3], hits[0]]);
                        out.push([hits[1], hits[2]]);
                    }
                }
                _ => {}
            }
        }
    }
    out
}

/// The zero contour as a line in the text colour over a background halo.
fn draw_zero_contour<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    data: &MapData,
    axes: &Axes,
) -> Result<(), ChartError> {
    let segments = zero_contour(data, &axes.plot);
    let px = |q: (f64, f64)| (q.0.round() as i32, q.1.round() as i32);
    for (colour, width) in [(pen.pal.background, 4.0), (pen.pal.text, 2.0)] {
        let style = colour.stroke_width(pen.stroke(width).max(1));
        for [a, b] in &segments {
            area.draw(&PathElement::new(vec![px(*a), px(*b)], style))?;
        }
    }
    Ok(())
}

/// A ring (the current design) centred at `c` (device px): text colour on a halo.
fn draw_ring<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    c: (f64, f64),
) -> Result<(), ChartError> {
    let at = (c.0.round() as i32, c.1.round() as i32);
    let r = pen.px(6.0);
    let halo = pen.pal.background.stroke_width(pen.stroke(4.5).max(2));
    area.draw(&Circle::new(at, r, halo))?;
    area.draw(&Circle::new(
        at,
        r,
        pen.pal.text.stroke_width(pen.stroke(2.0).max(1)),
    ))?;
    area.draw(&Circle::new(at, pen.px(1.5).max(1), pen.pal.text.filled()))?;
    Ok(())
}

/// The other designs' marks and the current design's ring, those inside the map; returns
/// the kinds of the marks drawn.
fn draw_current<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    data: &MapData,
    axes: &Axes,
) -> Result<Vec<&'static str>, ChartError> {
    let inside = |(x, y): (f64, f64)| {
        let (px, py) = (axes.x.px(data.x.position(x)), axes.y.px(data.y.position(y)));
        let p = axes.plot;
        (px >= p.x0 && px <= p.x1 && py >= p.y0 && py <= p.y1).then_some((px, py))
    };
    let mut marked = Vec::new();
    for mark in &data.marks {
        if let Some(at) = inside((mark.x, mark.y)) {
            match mark.kind {
                MapMarkKind::Optimum => draw_star(area, pen, at)?,
                MapMarkKind::Pin(i) => draw_pin_mark(area, pen, at, pin_colour(pen, i))?,
            }
            marked.push(match mark.kind {
                MapMarkKind::Optimum => "optimum",
                MapMarkKind::Pin(_) => "pin",
            });
        }
    }
    if let Some(at) = data.current.and_then(inside) {
        draw_ring(area, pen, at)?;
    }
    Ok(marked)
}

/// The optimiser's answer: a star in the text colour on a halo, centred at `c`.
fn draw_star<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    c: (f64, f64),
) -> Result<(), ChartError> {
    let r = pen.px_f(9.0);
    let mut outline = star_points(c, r);
    outline.push(outline[0]);
    let halo = pen.pal.background.stroke_width(pen.stroke(4.0).max(2));
    area.draw(&PathElement::new(outline, halo))?;
    area.draw(&Polygon::new(star_points(c, r), pen.pal.text.filled()))?;
    Ok(())
}

/// A pinned design: a diamond in its colour on a halo, centred at `c`.
fn draw_pin_mark<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    c: (f64, f64),
    colour: RGBColor,
) -> Result<(), ChartError> {
    let r = pen.px_f(6.0);
    let diamond = |r: f64| {
        [(0.0, -r), (r, 0.0), (0.0, r), (-r, 0.0)]
            .iter()
            .map(|(dx, dy)| ((c.0 + dx).round() as i32, (c.1 + dy).round() as i32))
            .collect::<Vec<_>>()
    };
    area.draw(&Polygon::new(
        diamond(r + pen.px_f(2.0)),
        pen.pal.background.filled(),
    ))?;
    area.draw(&Polygon::new(diamond(r), colour.filled()))?;
    Ok(())
}

/// The colour bar right of the plot: a strip from -max (bottom) to max (top), ticks, and
/// a title across its side.
struct ColourBar {
    ticks: Vec<f64>,
    labels: Vec<super::layout::Measured>,
    title: super::layout::Measured,
    max: f64,
    /// The width it takes at the canvas's right edge (device px).
    width: f64,
}

impl ColourBar {
    fn measure<DB: DrawingBackend>(
        area: &DrawingArea<DB, Shift>,
        pen: &Pen,
        units: Units,
        max: f64,
    ) -> Result<Self, ChartError> {
        let ticks = nice_ticks(-max, max, 5);
        let e = AxisExponent::for_ticks(&ticks);
        let suffix = if e.0 == 0 {
            String::new()
        } else {
            format!(" {}", e.times_ten())
        };
        let title = match units {
            Units::MmPerS => format!("mean speed ⟨v⟩ (mm/s{suffix})"),
            Units::Normalised => format!("normalised ⟨w⟩{suffix}"),
        };
        let labels = tick_labels(&ticks, e)
            .into_iter()
            .map(|t| measure(area, pen, RichText::plain(t), LEGEND_TEXT_PX, pen.pal.text))
            .collect::<Result<Vec<_>, _>>()?;
        let title = measure(
            area,
            pen,
            RichText::plain(title),
            LEGEND_TEXT_PX,
            pen.pal.text,
        )?;
        let widest = labels.iter().fold(0.0_f64, |m, l| m.max(l.w));
        let width = pen.px_f(14.0 + 4.0 + 3.0) + widest + pen.px_f(6.0) + title.h + pen.px_f(4.0);
        Ok(ColourBar {
            ticks: ticks.values,
            labels,
            title,
            max,
            width,
        })
    }

    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        pen: &Pen,
        colours: &MapColours,
        plot: &Rect,
        canvas_w: f64,
        labels: &mut Labels,
    ) -> Result<(), ChartError> {
        let x0 = canvas_w - self.width + pen.px_f(4.0);
        let x1 = x0 + pen.px_f(14.0);
        let (top, bottom) = (plot.y0, plot.y1);
        let steps = ((bottom - top) / pen.px_f(3.0)).ceil().max(1.0) as usize;
        for k in 0..steps {
            let (a, b) = (k as f64 / steps as f64, (k + 1) as f64 / steps as f64);
            let v = self.max * (1.0 - (a + b));
            let r = Rect {
                x0,
                x1,
                y0: top + a * (bottom - top),
                y1: top + b * (bottom - top),
            };
            fill(area, &r, colours.of(v, self.max))?;
        }
        let frame = pen.pal.text.stroke_width(pen.hairline());
        area.draw(&Rectangle::new(
            [(x0 as i32, top as i32), (x1 as i32, bottom as i32)],
            frame,
        ))?;
        let y_of = |v: f64| bottom - (v + self.max) / (2.0 * self.max) * (bottom - top);
        let mut right = x1;
        for (v, m) in self.ticks.iter().zip(&self.labels) {
            let y = y_of(*v);
            let tick = vec![
                (x1 as i32, y.round() as i32),
                ((x1 + pen.px_f(4.0)) as i32, y.round() as i32),
            ];
            area.draw(&PathElement::new(tick, frame))?;
            let r = Rect::at(x1 + pen.px_f(7.0), y - 0.5 * m.h, m.w, m.h);
            if labels.clear_of_text(&r) {
                draw_measured(area, pen, m, &r)?;
                labels.fixed(&m.text.text(), r);
                right = right.max(r.x1);
            }
        }
        let centre = (
            right + pen.px_f(4.0) + 0.5 * self.title.h,
            0.5 * (top + bottom),
        );
        if self.title.w <= bottom - top {
            let r = draw_rotated(area, pen, &self.title, centre)?;
            labels.fixed(&self.title.text.text(), r);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn data(values: Vec<MapShade>, nx: usize, ny: usize) -> MapData {
        MapData {
            x: MapAxis {
                from: 0.0,
                to: 1.0,
                titles: vec!["x".into()],
                log: false,
            },
            y: MapAxis {
                from: 0.0,
                to: 1.0,
                titles: vec!["y".into()],
                log: false,
            },
            nx,
            ny,
            cells: values,
            units: Units::MmPerS,
            current: None,
            marks: Vec::new(),
            progress: 1.0,
        }
    }

    #[test]
    fn the_zero_contour_runs_between_the_signs_and_skips_cells_without_values() {
        use MapShade::Value;
        // Two rows of -1, -0.5, 0.5, 1: the zero lies halfway between columns 1 and 2.
        let row = [Value(-1.0), Value(-0.5), Value(0.5), Value(1.0)];
        let d = data([row, row].concat(), 4, 2);
        let plot = Rect::at(0.0, 0.0, 40.0, 20.0);
        let segs = zero_contour(&d, &plot);
        assert_eq!(segs.len(), 1);
        for p in segs[0] {
            // Halfway between the centres of columns 1 (x = 15) and 2 (x = 25).
            assert!((p.0 - 20.0).abs() < 1e-9, "{p:?}");
        }
        let mut holed = d.clone();
        holed.cells[2] = MapShade::ContactLost;
        assert!(zero_contour(&holed, &plot).is_empty());
    }

    #[test]
    fn the_scale_is_centred_on_zero_and_cells_are_found_under_the_pointer() {
        let c = MapColours::new(false);
        assert_eq!(c.of(0.0, 1.0), c.centre);
        assert_eq!(c.of(5.0, 1.0), c.forward[1]);
        assert_eq!(c.of(-5.0, 1.0), c.backward[1]);
        let g = MapGeometry {
            x_px: (10.0, 110.0),
            y_px: (0.0, 50.0),
            cells: (10, 5),
        };
        assert_eq!(g.cell_at(10.0, 50.0), Some((0, 0)));
        assert_eq!(g.cell_at(109.9, 0.1), Some((9, 4)));
        assert_eq!(g.cell_at(5.0, 10.0), None);
    }
}
