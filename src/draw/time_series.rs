//! One period of the full model's orbit: bristle angle phi(t), normal force n(t) with the
//! contact limit n = 0, and the body's horizontal velocity, stacked over a shared time axis.

use super::{anchor, fail, ChartError, ChartStyle, Pen};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

/// Samples of one period, in physical units.
#[derive(Debug, Clone)]
pub struct TimeSeries {
    /// Time since the shaker's upward zero crossing [ms].
    pub t_ms: Vec<f64>,
    /// Bristle deflection phi = eps theta from the unloaded angle [deg].
    pub phi_deg: Vec<f64>,
    /// Normal force n = N / (M g).
    pub n: Vec<f64>,
    /// Horizontal velocity dX/dt [mm/s].
    pub velocity_mm_s: Vec<f64>,
    /// Period mean of the velocity [mm/s].
    pub mean_velocity_mm_s: f64,
    /// Whether n stays positive (the model applies).
    pub contact: bool,
    pub f_hz: f64,
}

fn range(v: &[f64], include: f64) -> (f64, f64) {
    let (lo, hi) = v
        .iter()
        .filter(|x| x.is_finite())
        .fold((include, include), |(lo, hi), &x| (lo.min(x), hi.max(x)));
    let pad = ((hi - lo) * 0.1).max(1e-9 * hi.abs().max(1e-12));
    (lo - pad, hi + pad)
}

/// Draw the three panels; `series` None draws an explanation instead.
pub fn draw_time_series<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    series: Option<&TimeSeries>,
    style: &ChartStyle,
) -> Result<(), ChartError> {
    let pen = Pen::new(style);
    let (px, font, pal) = (|v: f64| pen.px(v), |size: f64| pen.font(size), pen.pal);
    area.fill(&pal.background).map_err(fail)?;
    let Some(ts) = series else {
        let (w, h) = area.dim_in_pixel();
        area.draw(&Text::new(
            "No periodic orbit to show: the full model has no valid solution here.",
            (px(12.0), (h / 2) as i32),
            font(14.0).color(&pal.text),
        ))
        .map_err(fail)?;
        let _ = w;
        area.present().map_err(fail)?;
        return Ok(());
    };
    let period_ms = 1e3 / ts.f_hz;
    let panels = area.split_evenly((3, 1));
    let specs: [(&[f64], &str, RGBColor, f64); 3] = [
        (&ts.phi_deg, "bristle angle φ (deg)", pal.paper, f64::NAN),
        (&ts.n, "normal force n = N/(Mg)", pal.loaded, 0.0),
        (&ts.velocity_mm_s, "velocity dX/dt (mm/s)", pal.full, 0.0),
    ];
    for (i, (panel, (values, title, colour, include))) in panels.iter().zip(specs).enumerate() {
        let base = if include.is_nan() {
            values.first().copied().unwrap_or(0.0)
        } else {
            include
        };
        let (y0, y1) = range(values, base);
        let last = i == 2;
        let mut chart = ChartBuilder::on(panel)
            .margin(px(6.0))
            .margin_right(px(14.0))
            .x_label_area_size(if last { px(34.0) } else { px(4.0) })
            .y_label_area_size(px(64.0))
            .caption(title, font(13.0).color(&pal.text))
            .build_cartesian_2d(0.0..period_ms, y0..y1)
            .map_err(fail)?;
        let mut mesh = chart.configure_mesh();
        mesh.label_style(font(11.0).color(&pal.text))
            .axis_desc_style(font(12.0).color(&pal.text))
            .bold_line_style(pal.grid)
            .light_line_style(pal.background)
            .y_labels(4)
            .x_labels(8);
        if last {
            mesh.x_desc("time within one shaker period (ms)");
        } else {
            mesh.x_label_formatter(&|_| String::new());
        }
        mesh.draw().map_err(fail)?;
        if i == 1 {
            // The contact limit: below n = 0 the bot would leave the shaker.
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(0.0, y0.min(0.0)), (period_ms, 0.0)],
                    pal.lost.mix(0.18).filled(),
                )))
                .map_err(fail)?;
            chart
                .draw_series(LineSeries::new(
                    [(0.0, 0.0), (period_ms, 0.0)],
                    pal.lost.stroke_width(px(1.5) as u32),
                ))
                .map_err(fail)?;
            chart
                .draw_series(std::iter::once(Text::new(
                    "n = 0: contact lost below",
                    (0.01 * period_ms, 0.0),
                    font(11.0)
                        .color(&pal.lost)
                        .pos(anchor(HPos::Left, VPos::Bottom)),
                )))
                .map_err(fail)?;
        }
        if i == 2 && ts.contact {
            chart
                .draw_series(DashedLineSeries::new(
                    [
                        (0.0, ts.mean_velocity_mm_s),
                        (period_ms, ts.mean_velocity_mm_s),
                    ],
                    px(5.0),
                    px(4.0),
                    pal.current.stroke_width(px(1.5) as u32),
                ))
                .map_err(fail)?;
        }
        chart
            .draw_series(LineSeries::new(
                ts.t_ms.iter().copied().zip(values.iter().copied()),
                colour.stroke_width(px(2.0) as u32),
            ))
            .map_err(fail)?;
    }
    if !ts.contact {
        let (w, _) = area.dim_in_pixel();
        area.draw(&Text::new(
            "Contact lost: n < 0 on part of this orbit, so the model does not apply here (shown for reference, no drift claimed)",
            ((w / 2) as i32, px(2.0)),
            font(12.0)
                .color(&pal.lost)
                .pos(anchor(HPos::Center, VPos::Top)),
        ))
        .map_err(fail)?;
    }
    area.present().map_err(fail)?;
    Ok(())
}
