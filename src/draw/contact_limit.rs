//! How hard may you shake: the largest eta that keeps contact against frequency, from the
//! loaded linearisation (dense) and the full model (computed progressively), with the
//! current drive eta(f) for comparison.

use super::{anchor, fail, ChartError, ChartStyle, Pen};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

#[derive(Debug, Clone)]
pub struct ContactLimitData {
    pub f_min_hz: f64,
    pub f_max_hz: f64,
    /// (f, 1/|N|) of the loaded linearisation.
    pub linear: Vec<(f64, f64)>,
    /// (f, eta_max) of the full model; None where contact holds up to eta = 5.
    pub full: Vec<(f64, Option<f64>)>,
    pub full_total: usize,
    /// (f, eta) of the current drive (flat for fixed eta, rising as f² for fixed A).
    pub drive: Vec<(f64, f64)>,
    pub f_current_hz: f64,
}

pub fn draw_contact_limit<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    data: &ContactLimitData,
    style: &ChartStyle,
) -> Result<(), ChartError> {
    let pen = Pen::new(style);
    let (px, font, pal) = (|v: f64| pen.px(v), |size: f64| pen.font(size), pen.pal);
    area.fill(&pal.background).map_err(fail)?;
    let top = data
        .linear
        .iter()
        .map(|p| p.1)
        .chain(data.full.iter().filter_map(|p| p.1))
        .filter(|v| v.is_finite())
        .fold(0.0_f64, f64::max)
        .clamp(0.1, 5.0)
        * 1.1;
    let (f0, f1) = (data.f_min_hz, data.f_max_hz);
    let mut chart = ChartBuilder::on(area)
        .margin(px(10.0))
        .margin_right(px(16.0))
        .x_label_area_size(px(40.0))
        .y_label_area_size(px(56.0))
        .build_cartesian_2d(f0..f1, 0.0..top)
        .map_err(fail)?;
    chart
        .configure_mesh()
        .x_desc("shaker frequency f (Hz)")
        .y_desc("largest η keeping contact")
        .label_style(font(12.0).color(&pal.text))
        .axis_desc_style(font(13.0).color(&pal.text))
        .bold_line_style(pal.grid)
        .light_line_style(pal.background)
        .draw()
        .map_err(fail)?;
    let clip = |v: f64| v.min(top);
    chart
        .draw_series(DashedLineSeries::new(
            data.linear.iter().map(|&(f, v)| (f, clip(v))),
            px(6.0),
            px(4.0),
            pal.loaded.stroke_width(px(2.0) as u32),
        ))
        .map_err(fail)?;
    chart
        .draw_series(LineSeries::new(
            data.full
                .iter()
                .filter_map(|&(f, v)| v.map(|v| (f, clip(v)))),
            pal.full.stroke_width(px(2.5) as u32),
        ))
        .map_err(fail)?;
    chart
        .draw_series(
            data.full.iter().filter_map(|&(f, v)| {
                v.map(|v| Circle::new((f, clip(v)), px(2.5), pal.full.filled()))
            }),
        )
        .map_err(fail)?;
    chart
        .draw_series(LineSeries::new(
            data.drive.iter().map(|&(f, v)| (f, clip(v))),
            pal.current.stroke_width(px(2.0) as u32),
        ))
        .map_err(fail)?;
    let fc = data.f_current_hz;
    if fc >= f0 && fc <= f1 {
        chart
            .draw_series(LineSeries::new(
                [(fc, 0.0), (fc, top)],
                pal.current.mix(0.5).stroke_width(px(1.0) as u32),
            ))
            .map_err(fail)?;
    }
    let (xr, yr) = chart.plotting_area().get_pixel_range();
    let legend = [
        (pal.full, "full model (computed progressively)"),
        (pal.loaded, "loaded linearisation, 1/|N|"),
        (pal.current, "your shaker's η at each f"),
    ];
    for (i, (colour, label)) in legend.iter().enumerate() {
        let y = yr.start + px(10.0) + i as i32 * px(16.0);
        let x = xr.end - px(250.0);
        area.draw(&PathElement::new(
            vec![(x, y), (x + px(18.0), y)],
            colour.stroke_width(px(2.5) as u32),
        ))
        .map_err(fail)?;
        area.draw(&Text::new(
            label.to_string(),
            (x + px(24.0), y),
            font(12.0)
                .color(&pal.text)
                .pos(anchor(HPos::Left, VPos::Center)),
        ))
        .map_err(fail)?;
    }
    if data.full.len() < data.full_total {
        area.draw(&Text::new(
            format!(
                "full model: {} of {} frequencies",
                data.full.len(),
                data.full_total
            ),
            (xr.start + px(8.0), yr.start + px(8.0)),
            font(12.0).color(&pal.text),
        ))
        .map_err(fail)?;
    }
    area.present().map_err(fail)?;
    Ok(())
}
