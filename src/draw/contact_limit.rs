//! How hard may you shake: the largest eta that keeps contact against frequency, from the
//! loaded linearisation (dense) and the full model (computed progressively), with the
//! current drive eta(f) for comparison.

use super::{anchor, ChartError, ChartStyle, Pen};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

/// Everything the contact-limit chart shows.
#[derive(Debug, Clone)]
pub struct ContactLimitData {
    /// Left end of the frequency axis (Hz).
    pub f_min_hz: f64,
    /// Right end of the frequency axis (Hz).
    pub f_max_hz: f64,
    /// (f, 1/|N|) of the loaded linearisation.
    pub linear: Vec<(f64, f64)>,
    /// (f, eta_max) of the full model; None where contact holds up to eta = 5.
    pub full: Vec<(f64, Option<f64>)>,
    /// Number of full-model frequencies once the search is complete.
    pub full_total: usize,
    /// (f, eta) of the current drive (flat for fixed eta, rising as f² for fixed A).
    pub drive: Vec<(f64, f64)>,
    /// The shaker frequency currently selected (Hz).
    pub f_current_hz: f64,
}

/// Draw the contact-limit chart onto `area`, filling it: the two limits, the current
/// drive, the current frequency, a legend and, while the search runs, its progress.
pub fn draw_contact_limit<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    data: &ContactLimitData,
    style: &ChartStyle,
) -> Result<(), ChartError> {
    let pen = Pen::new(style);
    area.fill(&pen.pal.background)?;
    let top = eta_axis_top(data);
    let mut chart = axes(area, &pen, data, top)?;
    curves(&mut chart, &pen, data, top)?;
    let plot = chart.plotting_area().get_pixel_range();
    legend(area, &pen, &plot)?;
    if data.full.len() < data.full_total {
        let (xr, yr) = &plot;
        area.draw(&Text::new(
            format!(
                "full model: {} of {} frequencies",
                data.full.len(),
                data.full_total
            ),
            (xr.start + pen.px(8.0), yr.start + pen.px(8.0)),
            pen.font(12.0).color(&pen.pal.text),
        ))?;
    }
    area.present()?;
    Ok(())
}

/// The chart's coordinates: shaker frequency (Hz) across, eta up.
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Top of the eta axis: 10% above the largest finite limit, that limit kept within 0.1-5.
fn eta_axis_top(data: &ContactLimitData) -> f64 {
    data.linear
        .iter()
        .map(|p| p.1)
        .chain(data.full.iter().filter_map(|p| p.1))
        .filter(|v| v.is_finite())
        .fold(0.0_f64, f64::max)
        .clamp(0.1, 5.0)
        * 1.1
}

/// Build the plot on `area` over the data's frequencies and eta from 0 to `top`.
fn axes<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    pen: &Pen,
    data: &ContactLimitData,
    top: f64,
) -> Result<Chart<'a, DB>, ChartError> {
    let pal = &pen.pal;
    let mut chart = ChartBuilder::on(area)
        .margin(pen.px(10.0))
        .margin_right(pen.px(16.0))
        .x_label_area_size(pen.px(40.0))
        .y_label_area_size(pen.px(56.0))
        .build_cartesian_2d(data.f_min_hz..data.f_max_hz, 0.0..top)?;
    chart
        .configure_mesh()
        .x_desc("shaker frequency f (Hz)")
        .y_desc("largest η keeping contact")
        .label_style(pen.font(12.0).color(&pal.text))
        .axis_desc_style(pen.font(13.0).color(&pal.text))
        .bold_line_style(pal.grid)
        .light_line_style(pal.background)
        .draw()?;
    Ok(chart)
}

/// The loaded limit (dashed), the full model's limit (line and dots), the drive, and the
/// current frequency; values above `top` are clipped to it.
fn curves<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    pen: &Pen,
    data: &ContactLimitData,
    top: f64,
) -> Result<(), ChartError> {
    let pal = &pen.pal;
    let clip = |v: f64| v.min(top);
    chart.draw_series(DashedLineSeries::new(
        data.linear.iter().map(|&(f, v)| (f, clip(v))),
        pen.px(6.0),
        pen.px(4.0),
        pal.loaded.stroke_width(pen.stroke(2.0)),
    ))?;
    chart.draw_series(LineSeries::new(
        data.full
            .iter()
            .filter_map(|&(f, v)| v.map(|v| (f, clip(v)))),
        pal.full.stroke_width(pen.stroke(2.5)),
    ))?;
    chart.draw_series(data.full.iter().filter_map(|&(f, v)| {
        v.map(|v| Circle::new((f, clip(v)), pen.px(2.5), pal.full.filled()))
    }))?;
    chart.draw_series(LineSeries::new(
        data.drive.iter().map(|&(f, v)| (f, clip(v))),
        pal.current.stroke_width(pen.stroke(2.0)),
    ))?;
    let fc = data.f_current_hz;
    if fc >= data.f_min_hz && fc <= data.f_max_hz {
        chart.draw_series(LineSeries::new(
            [(fc, 0.0), (fc, top)],
            pal.current.mix(0.5).stroke_width(pen.stroke(1.0)),
        ))?;
    }
    Ok(())
}

/// The legend, in the plot's top right corner (`plot` is its pixel range).
fn legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    plot: &(std::ops::Range<i32>, std::ops::Range<i32>),
) -> Result<(), ChartError> {
    let pal = &pen.pal;
    let (xr, yr) = plot;
    let entries = [
        (pal.full, "full model (computed progressively)"),
        (pal.loaded, "loaded linearisation, 1/|N|"),
        (pal.current, "your shaker's η at each f"),
    ];
    for (i, (colour, label)) in entries.iter().enumerate() {
        let y = yr.start + pen.px(10.0) + i as i32 * pen.px(16.0);
        let x = xr.end - pen.px(250.0);
        area.draw(&PathElement::new(
            vec![(x, y), (x + pen.px(18.0), y)],
            colour.stroke_width(pen.stroke(2.5)),
        ))?;
        area.draw(&Text::new(
            label.to_string(),
            (x + pen.px(24.0), y),
            pen.font(12.0)
                .color(&pal.text)
                .pos(anchor(HPos::Left, VPos::Center)),
        ))?;
    }
    Ok(())
}
