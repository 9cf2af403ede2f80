//! The mean-velocity chart w(f): the paper's curve, the loaded linearisation, the full model.

use super::{anchor, fail, ChartError, ChartStyle, Pen, PlotGeometry, Units};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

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
    pub f_min_hz: f64,
    pub f_max_hz: f64,
    pub units: Units,
    /// (f, paper's eta² w*) on a dense grid.
    pub paper: Vec<(f64, f64)>,
    /// (f, eta² w*_loaded) on the same grid.
    pub loaded: Vec<(f64, f64)>,
    /// Full-model samples computed so far, in frequency order.
    pub full: Vec<(f64, FullSample)>,
    /// Number of full-model frequencies in the finished sweep.
    pub full_total: usize,
    pub f_inv_hz: f64,
    pub f_inv_loaded_hz: f64,
    pub f_current_hz: f64,
    /// Frequency bands to shade as the paper's experimental finding: (from, to, label).
    pub bands: Vec<(f64, f64, &'static str)>,
}

/// Pixel scale and colour scheme.
enum LegendMark {
    Line(RGBColor),
    Dashed(RGBColor),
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
pub fn draw_chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    data: &ChartData,
    style: &ChartStyle,
) -> Result<PlotGeometry, ChartError> {
    let pen = Pen::new(style);
    let (px, font, pal) = (|v: f64| pen.px(v), |size: f64| pen.font(size), pen.pal);
    area.fill(&pal.background).map_err(fail)?;
    let (y_min, y_max) = y_range(data);
    let (f_min, f_max) = (data.f_min_hz, data.f_max_hz);
    let mut chart = ChartBuilder::on(area)
        .margin(px(12.0))
        .margin_right(px(18.0))
        .x_label_area_size(px(44.0))
        .y_label_area_size(px(70.0))
        .build_cartesian_2d(f_min..f_max, y_min..y_max)
        .map_err(fail)?;
    chart
        .configure_mesh()
        .x_desc("shaker frequency f (Hz)")
        .y_desc(data.units.axis_title())
        .label_style(font(13.0).color(&pal.text))
        .axis_desc_style(font(14.0).color(&pal.text))
        .axis_style(pal.text.stroke_width(px(1.0).max(1) as u32))
        .bold_line_style(pal.grid.stroke_width(px(1.0).max(1) as u32))
        .light_line_style(pal.background)
        .x_labels(10)
        .y_labels(8)
        .y_label_formatter(&|v| {
            // Ticks are multiples of a round step; rounding noise near zero shows as 0.
            if v.abs() <= 1e-9 * (y_max - y_min) {
                "0".to_string()
            } else if v.abs() >= 1e-2 {
                format!("{v:.3}")
            } else {
                format!("{v:.1e}")
            }
        })
        .draw()
        .map_err(fail)?;

    let thin = px(1.0).max(1) as u32;
    // The paper's experimental finding, as bands behind everything else.
    for (from, to, label) in &data.bands {
        let (a, b) = (from.max(f_min), to.min(f_max));
        if b <= a {
            continue;
        }
        let colour = if label.contains("forward") {
            pal.band_forward
        } else {
            pal.band_backward
        };
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(a, y_min), (b, y_max)],
                colour.mix(0.10).filled(),
            )))
            .map_err(fail)?;
        chart
            .draw_series(std::iter::once(Text::new(
                label.to_string(),
                (a, y_min),
                font(11.0)
                    .color(&colour)
                    .pos(anchor(HPos::Left, VPos::Bottom)),
            )))
            .map_err(fail)?;
    }
    // Contact lost: shaded, and labelled in the legend.
    let spans = lost_spans(&data.full);
    chart
        .draw_series(
            spans.iter().map(|(a, b)| {
                Rectangle::new([(*a, y_min), (*b, y_max)], pal.lost.mix(0.18).filled())
            }),
        )
        .map_err(fail)?;

    // Zero line.
    chart
        .draw_series(LineSeries::new(
            [(f_min, 0.0), (f_max, 0.0)],
            pal.text.mix(0.6).stroke_width(thin),
        ))
        .map_err(fail)?;

    // Inversion-frequency markers with their values.
    let markers = [
        (data.f_inv_hz, pal.paper, "f_inv (paper)", 0.96),
        (data.f_inv_loaded_hz, pal.loaded, "f_inv,loaded", 0.88),
    ];
    for (f, colour, name, height) in markers {
        if !(f > f_min && f < f_max) {
            continue;
        }
        chart
            .draw_series(DashedLineSeries::new(
                [(f, y_min), (f, y_max)],
                px(6.0),
                px(4.0),
                colour.stroke_width(px(1.5) as u32),
            ))
            .map_err(fail)?;
        let anchor_left = f < f_min + 0.7 * (f_max - f_min);
        let pos = Pos::new(
            if anchor_left { HPos::Left } else { HPos::Right },
            VPos::Center,
        );
        let dx = (f_max - f_min) * 0.012 * if anchor_left { 1.0 } else { -1.0 };
        chart
            .draw_series(std::iter::once(Text::new(
                format!("{name} = {}", format_hz(f)),
                (f + dx, y_min + height * (y_max - y_min)),
                font(12.0).color(&colour).pos(pos),
            )))
            .map_err(fail)?;
    }

    // The three models.
    chart
        .draw_series(DashedLineSeries::new(
            data.paper.iter().copied().filter(|p| p.1.is_finite()),
            px(7.0),
            px(4.0),
            pal.paper.stroke_width(px(2.0) as u32),
        ))
        .map_err(fail)?;
    chart
        .draw_series(LineSeries::new(
            data.loaded.iter().copied().filter(|p| p.1.is_finite()),
            pal.loaded.stroke_width(px(2.0) as u32),
        ))
        .map_err(fail)?;
    // Full model: a line broken wherever there is no valid value.
    let mut segments: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for (f, sample) in &data.full {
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
    let full_width = px(2.5) as u32;
    for seg in &segments {
        if seg.len() == 1 {
            chart
                .draw_series(std::iter::once(Circle::new(
                    seg[0],
                    px(2.5),
                    pal.full.filled(),
                )))
                .map_err(fail)?;
        }
    }
    chart
        .draw_series(
            segments
                .iter()
                .filter(|seg| seg.len() > 1)
                .map(|seg| PathElement::new(seg.clone(), pal.full.stroke_width(full_width))),
        )
        .map_err(fail)?;

    // Current frequency.
    let fc = data.f_current_hz;
    if fc >= f_min && fc <= f_max {
        chart
            .draw_series(LineSeries::new(
                [(fc, y_min), (fc, y_max)],
                pal.current.stroke_width(px(2.0) as u32),
            ))
            .map_err(fail)?;
        let anchor_left = fc < f_min + 0.8 * (f_max - f_min);
        let dx = (f_max - f_min) * 0.006 * if anchor_left { 1.0 } else { -1.0 };
        chart
            .draw_series(std::iter::once(Text::new(
                format!("f = {}", format_hz(fc)),
                (fc + dx, y_min + 0.05 * (y_max - y_min)),
                font(12.0).color(&pal.current).pos(Pos::new(
                    if anchor_left { HPos::Left } else { HPos::Right },
                    VPos::Center,
                )),
            )))
            .map_err(fail)?;
    }

    if data.full.len() < data.full_total {
        let pct = 100 * data.full.len() / data.full_total.max(1);
        chart
            .draw_series(std::iter::once(Text::new(
                format!("full model: computing… {pct}%"),
                (
                    f_min + 0.01 * (f_max - f_min),
                    y_max - 0.02 * (y_max - y_min),
                ),
                font(13.0).color(&pal.text),
            )))
            .map_err(fail)?;
    }

    let (xr, yr) = chart.plotting_area().get_pixel_range();
    // Legend, drawn by hand: plotters' own legend measures text through the page DOM.
    let labels = if style.compact {
        ["paper", "loaded", "full model", "contact lost"]
    } else {
        [
            "paper's asymptotic formula, eta² w*",
            "loaded-equilibrium linearisation, eta² w*_loaded",
            "full nonlinear model, <w>",
            "full model: contact lost (bot hops)",
        ]
    };
    let entries = [
        (LegendMark::Dashed(pal.paper), labels[0]),
        (LegendMark::Line(pal.loaded), labels[1]),
        (LegendMark::Line(pal.full), labels[2]),
        (LegendMark::Block(pal.lost), labels[3]),
    ];
    let label_font = font(12.0).color(&pal.text);
    let mut text_w = 0;
    for (_, label) in &entries {
        text_w = text_w.max(area.estimate_text_size(label, &label_font).map_err(fail)?.0 as i32);
    }
    let (pad, mark_w, row_h) = (px(6.0), px(22.0), px(17.0));
    let box_w = pad * 3 + mark_w + text_w;
    let box_h = pad * 2 + row_h * entries.len() as i32;
    let x0 = (xr.end - box_w - px(6.0)).max(xr.start);
    let y0 = yr.start + px(6.0);
    area.draw(&Rectangle::new(
        [(x0, y0), (x0 + box_w, y0 + box_h)],
        pal.background.mix(0.88).filled(),
    ))
    .map_err(fail)?;
    area.draw(&Rectangle::new(
        [(x0, y0), (x0 + box_w, y0 + box_h)],
        pal.grid.stroke_width(thin),
    ))
    .map_err(fail)?;
    for (i, (mark, label)) in entries.iter().enumerate() {
        let cy = y0 + pad + row_h * i as i32 + row_h / 2;
        let (mx0, mx1) = (x0 + pad, x0 + pad + mark_w);
        match mark {
            LegendMark::Line(c) => area
                .draw(&PathElement::new(
                    vec![(mx0, cy), (mx1, cy)],
                    c.stroke_width(px(2.5) as u32),
                ))
                .map_err(fail)?,
            LegendMark::Dashed(c) => {
                for k in 0..3 {
                    let a = mx0 + k * mark_w / 3;
                    area.draw(&PathElement::new(
                        vec![(a, cy), (a + mark_w / 5, cy)],
                        c.stroke_width(px(2.0) as u32),
                    ))
                    .map_err(fail)?;
                }
            }
            LegendMark::Block(c) => area
                .draw(&Rectangle::new(
                    [(mx0, cy - px(5.0)), (mx1, cy + px(5.0))],
                    c.mix(0.35).filled(),
                ))
                .map_err(fail)?,
        }
        area.draw(&Text::new(
            label.to_string(),
            (mx1 + pad, cy),
            label_font.pos(anchor(HPos::Left, VPos::Center)),
        ))
        .map_err(fail)?;
    }
    area.present().map_err(fail)?;
    Ok(PlotGeometry {
        x_px: (xr.start, xr.end),
        y_px: (yr.start, yr.end),
        f_min_hz: f_min,
        f_max_hz: f_max,
        y_min,
        y_max,
    })
}
