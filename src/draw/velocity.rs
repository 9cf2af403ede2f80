//! The mean-velocity chart w(f): the paper's curve, the loaded linearisation, the full model.

use super::{anchor, ChartError, ChartStyle, Palette, Pen, PlotGeometry, Units};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::ops::Range;

/// What the full model gave at one frequency of the sweep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FullSample {
    /// Mean velocity in the chart's units.
    Value(f64),
    /// The orbit loses contact: the model does not apply.
    ContactLost,
    /// Newton's method did not converge.
    Failed,
}

/// Everything the chart shows, in the chart's units.
#[derive(Debug, Clone)]
pub struct ChartData {
    /// Left end of the frequency axis (Hz).
    pub f_min_hz: f64,
    /// Right end of the frequency axis (Hz).
    pub f_max_hz: f64,
    /// Units of every velocity below (mm/s or the paper's normalised w).
    pub units: Units,
    /// (f, paper's eta² w*) on a dense grid.
    pub paper: Vec<(f64, f64)>,
    /// (f, eta² w*_loaded) on the same grid.
    pub loaded: Vec<(f64, f64)>,
    /// Full-model samples computed so far, in frequency order.
    pub full: Vec<(f64, FullSample)>,
    /// Number of full-model frequencies in the finished sweep.
    pub full_total: usize,
    /// The paper's inversion frequency f_inv (Hz).
    pub f_inv_hz: f64,
    /// The loaded linearisation's inversion frequency f_inv,loaded (Hz).
    pub f_inv_loaded_hz: f64,
    /// The shaker frequency currently selected (Hz).
    pub f_current_hz: f64,
    /// Frequency bands to shade as the paper's experimental finding: (from, to, label).
    pub bands: Vec<(f64, f64, &'static str)>,
}

/// The sample drawn in front of a legend label.
enum LegendMark {
    /// A solid line (a curve).
    Line(RGBColor),
    /// A dashed line (the paper's curve).
    Dashed(RGBColor),
    /// A shaded block (a region).
    Block(RGBColor),
}

/// Y range covering every finite value and zero, padded by 8%.
fn y_range(data: &ChartData) -> (f64, f64) {
    let values = data
        .paper
        .iter()
        .chain(data.loaded.iter())
        .map(|p| p.1)
        .chain(data.full.iter().filter_map(|(_, s)| match s {
            FullSample::Value(v) => Some(*v),
            _ => None,
        }))
        .filter(|v| v.is_finite());
    let (lo, hi) = values.fold((0.0_f64, 0.0_f64), |(lo, hi), v| (lo.min(v), hi.max(v)));
    if hi - lo <= f64::MIN_POSITIVE * 1e10 {
        return (-1.0, 1.0);
    }
    let pad = 0.08 * (hi - lo);
    (lo - pad, hi + pad)
}

/// Spans of the full sweep that lost contact, widened to midway to the neighbours.
pub fn lost_spans(full: &[(f64, FullSample)]) -> Vec<(f64, f64)> {
    let mut spans: Vec<(f64, f64)> = Vec::new();
    for (i, (f, s)) in full.iter().enumerate() {
        if *s != FullSample::ContactLost {
            continue;
        }
        let left = if i > 0 { 0.5 * (full[i - 1].0 + f) } else { *f };
        let right = full.get(i + 1).map_or(*f, |n| 0.5 * (n.0 + f));
        match spans.last_mut() {
            Some(last) if (last.1 - left).abs() <= 1e-12 * left.abs().max(1.0) => last.1 = right,
            _ => spans.push((left, right)),
        }
    }
    spans
}

fn format_hz(f: f64) -> String {
    format!("{f:.2} Hz")
}

/// Draw the chart onto `area`, filling it. Returns the plot geometry for pointer read-outs.
///
/// Back to front: the paper's experimental bands, the contact-lost shading, the zero line,
/// the inversion-frequency markers, the three models, the current frequency, the progress
/// note, then the legend over the plot's top right corner.
pub fn draw_chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    data: &ChartData,
    style: &ChartStyle,
) -> Result<PlotGeometry, ChartError> {
    let pen = Pen::new(style);
    area.fill(&pen.pal.background)?;
    let frame = Frame::of(data);
    let mut plot = Plot {
        chart: axes(area, &pen, &frame, data.units)?,
        pen: &pen,
        frame,
    };
    plot.experiment_bands(&data.bands)?;
    plot.contact_lost(&lost_spans(&data.full))?;
    plot.zero_line()?;
    plot.inversion_markers(data)?;
    plot.model_curves(data)?;
    plot.current_frequency(data.f_current_hz)?;
    plot.progress_note(data.full.len(), data.full_total)?;
    let geometry = plot.geometry();
    let entries = legend_entries(&pen.pal, style.compact);
    draw_legend(area, &pen, &entries, &geometry)?;
    area.present()?;
    Ok(geometry)
}

/// The chart's coordinates: shaker frequency (Hz) across, mean velocity up.
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The value ranges the plot spans: frequency (Hz) across, velocity (chart units) up.
#[derive(Debug, Clone, Copy)]
struct Frame {
    f_min: f64,
    f_max: f64,
    y_min: f64,
    y_max: f64,
}

impl Frame {
    /// The data's frequency range, and a velocity range covering every value and zero.
    fn of(data: &ChartData) -> Self {
        let (y_min, y_max) = y_range(data);
        Frame {
            f_min: data.f_min_hz,
            f_max: data.f_max_hz,
            y_min,
            y_max,
        }
    }

    /// Width of the frequency range (Hz).
    fn f_span(&self) -> f64 {
        self.f_max - self.f_min
    }

    /// Height of the velocity range (chart units).
    fn y_span(&self) -> f64 {
        self.y_max - self.y_min
    }

    /// The frequency a fraction `t` of the way from the left edge.
    fn f_at(&self, t: f64) -> f64 {
        self.f_min + t * self.f_span()
    }

    /// The velocity a fraction `t` of the way up from the bottom edge.
    fn y_at(&self, t: f64) -> f64 {
        self.y_min + t * self.y_span()
    }
}

/// Build the plot on `area`: margins, label areas, the axes with their titles, ticks and grid.
fn axes<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    pen: &Pen,
    frame: &Frame,
    units: Units,
) -> Result<Chart<'a, DB>, ChartError> {
    let pal = &pen.pal;
    let (y_min, y_max) = (frame.y_min, frame.y_max);
    let mut chart = ChartBuilder::on(area)
        .margin(pen.px(12.0))
        .margin_right(pen.px(18.0))
        .x_label_area_size(pen.px(44.0))
        .y_label_area_size(pen.px(70.0))
        .build_cartesian_2d(frame.f_min..frame.f_max, y_min..y_max)?;
    chart
        .configure_mesh()
        .x_desc("shaker frequency f (Hz)")
        .y_desc(units.axis_title())
        .label_style(pen.font(13.0).color(&pal.text))
        .axis_desc_style(pen.font(14.0).color(&pal.text))
        .axis_style(pal.text.stroke_width(pen.hairline()))
        .bold_line_style(pal.grid.stroke_width(pen.hairline()))
        .light_line_style(pal.background)
        .x_labels(10)
        .y_labels(8)
        .y_label_formatter(&|v| velocity_tick_label(*v, y_max - y_min))
        .draw()?;
    Ok(chart)
}

/// A velocity tick label. Ticks are multiples of a round step; rounding noise near zero
/// (relative to the axis height `y_span`) shows as 0.
fn velocity_tick_label(v: f64, y_span: f64) -> String {
    if v.abs() <= 1e-9 * y_span {
        "0".to_string()
    } else if v.abs() >= 1e-2 {
        format!("{v:.3}")
    } else {
        format!("{v:.1e}")
    }
}

/// The plot being drawn: its coordinates, pen and value ranges.
struct Plot<'a, 'p, DB: DrawingBackend> {
    chart: Chart<'a, DB>,
    pen: &'p Pen,
    frame: Frame,
}

impl<DB: DrawingBackend> Plot<'_, '_, DB> {
    /// The paper's experimental finding, as labelled bands behind everything else.
    fn experiment_bands(&mut self, bands: &[(f64, f64, &'static str)]) -> Result<(), ChartError> {
        let (pen, fr) = (self.pen, self.frame);
        for (from, to, label) in bands {
            let (a, b) = (from.max(fr.f_min), to.min(fr.f_max));
            if b <= a {
                continue;
            }
            let colour = if label.contains("forward") {
                pen.pal.band_forward
            } else {
                pen.pal.band_backward
            };
            self.chart.draw_series(std::iter::once(Rectangle::new(
                [(a, fr.y_min), (b, fr.y_max)],
                colour.mix(0.10).filled(),
            )))?;
            self.chart.draw_series(std::iter::once(Text::new(
                label.to_string(),
                (a, fr.y_min),
                pen.font(11.0)
                    .color(&colour)
                    .pos(anchor(HPos::Left, VPos::Bottom)),
            )))?;
        }
        Ok(())
    }

    /// Shade the frequency spans where the full model's orbit loses contact.
    fn contact_lost(&mut self, spans: &[(f64, f64)]) -> Result<(), ChartError> {
        let (fr, lost) = (self.frame, self.pen.pal.lost);
        self.chart.draw_series(spans.iter().map(|(a, b)| {
            Rectangle::new([(*a, fr.y_min), (*b, fr.y_max)], lost.mix(0.18).filled())
        }))?;
        Ok(())
    }

    /// The line of zero mean velocity, where the drift changes direction.
    fn zero_line(&mut self) -> Result<(), ChartError> {
        let fr = self.frame;
        self.chart.draw_series(LineSeries::new(
            [(fr.f_min, 0.0), (fr.f_max, 0.0)],
            self.pen.pal.text.mix(0.6).stroke_width(self.pen.hairline()),
        ))?;
        Ok(())
    }

    /// Dashed verticals at f_inv (paper) and f_inv,loaded, labelled with their values.
    fn inversion_markers(&mut self, data: &ChartData) -> Result<(), ChartError> {
        let pal = self.pen.pal;
        let markers = [
            (data.f_inv_hz, pal.paper, "f_inv (paper)", 0.96),
            (data.f_inv_loaded_hz, pal.loaded, "f_inv,loaded", 0.88),
        ];
        for (f, colour, name, height) in markers {
            if f > self.frame.f_min && f < self.frame.f_max {
                self.inversion_marker(f, colour, &format!("{name} = {}", format_hz(f)), height)?;
            }
        }
        Ok(())
    }

    /// One inversion marker at `f`, its label at fraction `height` of the plot's height,
    /// beside the line (on its left in the rightmost 30% of the plot).
    fn inversion_marker(
        &mut self,
        f: f64,
        colour: RGBColor,
        label: &str,
        height: f64,
    ) -> Result<(), ChartError> {
        let (pen, fr) = (self.pen, self.frame);
        self.chart.draw_series(DashedLineSeries::new(
            [(f, fr.y_min), (f, fr.y_max)],
            pen.px(6.0),
            pen.px(4.0),
            colour.stroke_width(pen.stroke(1.5)),
        ))?;
        let anchor_left = f < fr.f_at(0.7);
        let pos = Pos::new(
            if anchor_left { HPos::Left } else { HPos::Right },
            VPos::Center,
        );
        let dx = fr.f_span() * 0.012 * if anchor_left { 1.0 } else { -1.0 };
        self.chart.draw_series(std::iter::once(Text::new(
            label.to_string(),
            (f + dx, fr.y_at(height)),
            pen.font(12.0).color(&colour).pos(pos),
        )))?;
        Ok(())
    }

    /// The three models: the paper's (dashed), the loaded linearisation, the full model.
    fn model_curves(&mut self, data: &ChartData) -> Result<(), ChartError> {
        let (pen, pal) = (self.pen, self.pen.pal);
        self.chart.draw_series(DashedLineSeries::new(
            data.paper.iter().copied().filter(|p| p.1.is_finite()),
            pen.px(7.0),
            pen.px(4.0),
            pal.paper.stroke_width(pen.stroke(2.0)),
        ))?;
        self.chart.draw_series(LineSeries::new(
            data.loaded.iter().copied().filter(|p| p.1.is_finite()),
            pal.loaded.stroke_width(pen.stroke(2.0)),
        ))?;
        self.full_model_curve(&full_segments(&data.full))
    }

    /// The full model: isolated valid samples as dots, runs of them as lines.
    fn full_model_curve(&mut self, segments: &[Vec<(f64, f64)>]) -> Result<(), ChartError> {
        let (pen, full) = (self.pen, self.pen.pal.full);
        for seg in segments {
            if seg.len() == 1 {
                self.chart.draw_series(std::iter::once(Circle::new(
                    seg[0],
                    pen.px(2.5),
                    full.filled(),
                )))?;
            }
        }
        let width = pen.stroke(2.5);
        self.chart.draw_series(
            segments
                .iter()
                .filter(|seg| seg.len() > 1)
                .map(|seg| PathElement::new(seg.clone(), full.stroke_width(width))),
        )?;
        Ok(())
    }

    /// A vertical at the current frequency `fc`, labelled near the bottom.
    fn current_frequency(&mut self, fc: f64) -> Result<(), ChartError> {
        let (pen, fr) = (self.pen, self.frame);
        if !(fc >= fr.f_min && fc <= fr.f_max) {
            return Ok(());
        }
        self.chart.draw_series(LineSeries::new(
            [(fc, fr.y_min), (fc, fr.y_max)],
            pen.pal.current.stroke_width(pen.stroke(2.0)),
        ))?;
        let anchor_left = fc < fr.f_at(0.8);
        let dx = fr.f_span() * 0.006 * if anchor_left { 1.0 } else { -1.0 };
        self.chart.draw_series(std::iter::once(Text::new(
            format!("f = {}", format_hz(fc)),
            (fc + dx, fr.y_at(0.05)),
            pen.font(12.0).color(&pen.pal.current).pos(Pos::new(
                if anchor_left { HPos::Left } else { HPos::Right },
                VPos::Center,
            )),
        )))?;
        Ok(())
    }

    /// While the sweep runs, how much of the full model is done (`done` of `total`).
    fn progress_note(&mut self, done: usize, total: usize) -> Result<(), ChartError> {
        if done >= total {
            return Ok(());
        }
        let (pen, fr) = (self.pen, self.frame);
        let pct = 100 * done / total.max(1);
        self.chart.draw_series(std::iter::once(Text::new(
            format!("full model: computing… {pct}%"),
            (fr.f_at(0.01), fr.y_max - 0.02 * fr.y_span()),
            pen.font(13.0).color(&pen.pal.text),
        )))?;
        Ok(())
    }

    /// Where the plotting area landed on the canvas, with its value ranges.
    fn geometry(&self) -> PlotGeometry {
        let (xr, yr) = self.chart.plotting_area().get_pixel_range();
        PlotGeometry {
            x_px: (xr.start, xr.end),
            y_px: (yr.start, yr.end),
            f_min_hz: self.frame.f_min,
            f_max_hz: self.frame.f_max,
            y_min: self.frame.y_min,
            y_max: self.frame.y_max,
        }
    }
}

/// The full model's valid samples as runs, broken wherever there is no valid value.
fn full_segments(full: &[(f64, FullSample)]) -> Vec<Vec<(f64, f64)>> {
    let mut segments: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for (f, sample) in full {
        match sample {
            FullSample::Value(v) if v.is_finite() => {
                if let Some(seg) = segments.last_mut() {
                    seg.push((*f, *v));
                }
            }
            _ => {
                if segments.last().is_some_and(|seg| !seg.is_empty()) {
                    segments.push(Vec::new());
                }
            }
        }
    }
    segments
}

/// The legend's rows: each curve's mark and label, short labels when `compact`.
fn legend_entries(pal: &Palette, compact: bool) -> [(LegendMark, &'static str); 4] {
    let labels = if compact {
        ["paper", "loaded", "full model", "contact lost"]
    } else {
        [
            "paper's asymptotic formula, eta² w*",
            "loaded-equilibrium linearisation, eta² w*_loaded",
            "full nonlinear model, <w>",
            "full model: contact lost (bot hops)",
        ]
    };
    [
        (LegendMark::Dashed(pal.paper), labels[0]),
        (LegendMark::Line(pal.loaded), labels[1]),
        (LegendMark::Line(pal.full), labels[2]),
        (LegendMark::Block(pal.lost), labels[3]),
    ]
}

/// The legend, drawn by hand in the plot's top right corner (plotters' own legend measures
/// text through the page DOM): a framed box sized to its longest label.
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    entries: &[(LegendMark, &'static str)],
    plot: &PlotGeometry,
) -> Result<(), ChartError> {
    let pal = &pen.pal;
    let label_font = pen.font(12.0).color(&pal.text);
    let mut text_w = 0;
    for (_, label) in entries {
        text_w = text_w.max(area.estimate_text_size(label, &label_font)?.0 as i32);
    }
    let (pad, mark_w, row_h) = (pen.px(6.0), pen.px(22.0), pen.px(17.0));
    let box_w = pad * 3 + mark_w + text_w;
    let box_h = pad * 2 + row_h * entries.len() as i32;
    let x0 = (plot.x_px.1 - box_w - pen.px(6.0)).max(plot.x_px.0);
    let y0 = plot.y_px.0 + pen.px(6.0);
    let corners = [(x0, y0), (x0 + box_w, y0 + box_h)];
    area.draw(&Rectangle::new(corners, pal.background.mix(0.88).filled()))?;
    area.draw(&Rectangle::new(
        corners,
        pal.grid.stroke_width(pen.hairline()),
    ))?;
    for (i, (mark, label)) in entries.iter().enumerate() {
        let row = LegendRow {
            mark_x: x0 + pad..x0 + pad + mark_w,
            centre_y: y0 + pad + row_h * i as i32 + row_h / 2,
        };
        draw_legend_mark(area, pen, mark, &row)?;
        area.draw(&Text::new(
            label.to_string(),
            (row.mark_x.end + pad, row.centre_y),
            label_font.pos(anchor(HPos::Left, VPos::Center)),
        ))?;
    }
    Ok(())
}

/// Where one legend row's mark goes (device px).
struct LegendRow {
    /// Left and right end of the mark.
    mark_x: Range<i32>,
    /// Vertical centre of the row.
    centre_y: i32,
}

/// A legend row's mark: a solid line, three dashes, or a shaded block.
fn draw_legend_mark<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    mark: &LegendMark,
    row: &LegendRow,
) -> Result<(), ChartError> {
    let (mx0, mx1, cy) = (row.mark_x.start, row.mark_x.end, row.centre_y);
    match mark {
        LegendMark::Line(c) => area.draw(&PathElement::new(
            vec![(mx0, cy), (mx1, cy)],
            c.stroke_width(pen.stroke(2.5)),
        ))?,
        LegendMark::Dashed(c) => {
            let mark_w = mx1 - mx0;
            for k in 0..3 {
                let a = mx0 + k * mark_w / 3;
                area.draw(&PathElement::new(
                    vec![(a, cy), (a + mark_w / 5, cy)],
                    c.stroke_width(pen.stroke(2.0)),
                ))?;
            }
        }
        LegendMark::Block(c) => area.draw(&Rectangle::new(
            [(mx0, cy - pen.px(5.0)), (mx1, cy + pen.px(5.0))],
            c.mix(0.35).filled(),
        ))?,
    }
    Ok(())
}
