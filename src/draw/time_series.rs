//! One period of the full model's orbit: bristle angle phi(t), normal force n(t) with the
//! contact limit n = 0, and the body's horizontal velocity, stacked over a shared time axis.

use super::{anchor, ChartError, ChartStyle, Pen};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

/// Samples of one period, in physical units.
#[derive(Debug, Clone)]
pub struct TimeSeries {
    /// Time since the shaker's upward zero crossing (ms).
    pub t_ms: Vec<f64>,
    /// Bristle deflection phi = eps theta from the unloaded angle (deg).
    pub phi_deg: Vec<f64>,
    /// Normal force n = N / (M g).
    pub n: Vec<f64>,
    /// Horizontal velocity dX/dt (mm/s).
    pub velocity_mm_s: Vec<f64>,
    /// Period mean of the velocity (mm/s).
    pub mean_velocity_mm_s: f64,
    /// Whether n stays positive (the model applies).
    pub contact: bool,
    /// Shaker frequency (Hz): the period is 1/f.
    pub f_hz: f64,
}

/// A y range covering the finite values of `v` and `include`, padded by 10%.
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
    area.fill(&pen.pal.background)?;
    match series {
        Some(ts) => {
            let panels = area.split_evenly((3, 1));
            for (panel_area, panel) in panels.iter().zip(Panel::all(ts, &pen)) {
                draw_panel(panel_area, &pen, ts, &panel)?;
            }
            if !ts.contact {
                contact_lost_caption(area, &pen)?;
            }
        }
        None => no_orbit_note(area, &pen)?,
    }
    area.present()?;
    Ok(())
}

/// One panel's coordinates: time in the period (ms) across, the quantity up.
type PanelChart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Which quantity a panel shows, top to bottom.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Quantity {
    /// The bristle angle phi (deg); its range includes the period's first value.
    BristleAngle,
    /// The normal force n, with the contact limit n = 0 shaded below.
    NormalForce,
    /// The body's horizontal velocity (mm/s), with its period mean; the bottom panel,
    /// which carries the time axis.
    Velocity,
}

/// One panel: its quantity, samples, title and curve colour.
struct Panel<'s> {
    quantity: Quantity,
    values: &'s [f64],
    title: &'static str,
    colour: RGBColor,
}

impl<'s> Panel<'s> {
    /// The three panels of `ts`, top to bottom.
    fn all(ts: &'s TimeSeries, pen: &Pen) -> [Panel<'s>; 3] {
        let pal = &pen.pal;
        [
            Panel {
                quantity: Quantity::BristleAngle,
                values: &ts.phi_deg,
                title: "bristle angle φ (deg)",
                colour: pal.paper,
            },
            Panel {
                quantity: Quantity::NormalForce,
                values: &ts.n,
                title: "normal force n = N/(Mg)",
                colour: pal.loaded,
            },
            Panel {
                quantity: Quantity::Velocity,
                values: &ts.velocity_mm_s,
                title: "velocity dX/dt (mm/s)",
                colour: pal.full,
            },
        ]
    }

    /// The value the y range must include: the first sample for the angle, else zero.
    fn baseline(&self) -> f64 {
        match self.quantity {
            Quantity::BristleAngle => self.values.first().copied().unwrap_or(0.0),
            Quantity::NormalForce | Quantity::Velocity => 0.0,
        }
    }
}

/// One panel: axes and caption, its quantity's reference marks, then the curve.
fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    ts: &TimeSeries,
    panel: &Panel,
) -> Result<(), ChartError> {
    let period_ms = 1e3 / ts.f_hz;
    let (y0, y1) = range(panel.values, panel.baseline());
    let mut chart = panel_axes(area, pen, panel, period_ms, y0..y1)?;
    match panel.quantity {
        Quantity::BristleAngle => {}
        Quantity::NormalForce => contact_limit(&mut chart, pen, period_ms, y0)?,
        Quantity::Velocity => {
            if ts.contact {
                mean_velocity_line(&mut chart, pen, period_ms, ts.mean_velocity_mm_s)?;
            }
        }
    }
    chart.draw_series(LineSeries::new(
        ts.t_ms.iter().copied().zip(panel.values.iter().copied()),
        panel.colour.stroke_width(pen.stroke(2.0)),
    ))?;
    Ok(())
}

/// A panel's caption, axes and grid over one period; only the bottom panel labels time.
fn panel_axes<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    pen: &Pen,
    panel: &Panel,
    period_ms: f64,
    y: std::ops::Range<f64>,
) -> Result<PanelChart<'a, DB>, ChartError> {
    let pal = &pen.pal;
    let bottom = panel.quantity == Quantity::Velocity;
    let mut chart = ChartBuilder::on(area)
        .margin(pen.px(6.0))
        .margin_right(pen.px(14.0))
        .x_label_area_size(if bottom { pen.px(34.0) } else { pen.px(4.0) })
        .y_label_area_size(pen.px(64.0))
        .caption(panel.title, pen.font(13.0).color(&pal.text))
        .build_cartesian_2d(0.0..period_ms, y)?;
    let mut mesh = chart.configure_mesh();
    mesh.label_style(pen.font(11.0).color(&pal.text))
        .axis_desc_style(pen.font(12.0).color(&pal.text))
        .bold_line_style(pal.grid)
        .light_line_style(pal.background)
        .y_labels(4)
        .x_labels(8);
    if bottom {
        mesh.x_desc("time within one shaker period (ms)");
    } else {
        mesh.x_label_formatter(&|_| String::new());
    }
    mesh.draw()?;
    Ok(chart)
}

/// The contact limit: below n = 0 the bot would leave the shaker (shaded, from `y0`).
fn contact_limit<DB: DrawingBackend>(
    chart: &mut PanelChart<'_, DB>,
    pen: &Pen,
    period_ms: f64,
    y0: f64,
) -> Result<(), ChartError> {
    let lost = pen.pal.lost;
    chart.draw_series(std::iter::once(Rectangle::new(
        [(0.0, y0.min(0.0)), (period_ms, 0.0)],
        lost.mix(0.18).filled(),
    )))?;
    chart.draw_series(LineSeries::new(
        [(0.0, 0.0), (period_ms, 0.0)],
        lost.stroke_width(pen.stroke(1.5)),
    ))?;
    chart.draw_series(std::iter::once(Text::new(
        "n = 0: contact lost below",
        (0.01 * period_ms, 0.0),
        pen.font(11.0)
            .color(&lost)
            .pos(anchor(HPos::Left, VPos::Bottom)),
    )))?;
    Ok(())
}

/// The period mean of the velocity `mean_mm_s`, dashed across the period.
fn mean_velocity_line<DB: DrawingBackend>(
    chart: &mut PanelChart<'_, DB>,
    pen: &Pen,
    period_ms: f64,
    mean_mm_s: f64,
) -> Result<(), ChartError> {
    chart.draw_series(DashedLineSeries::new(
        [(0.0, mean_mm_s), (period_ms, mean_mm_s)],
        pen.px(5.0),
        pen.px(4.0),
        pen.pal.current.stroke_width(pen.stroke(1.5)),
    ))?;
    Ok(())
}

/// Across the top: this orbit loses contact, so it is shown for reference only.
fn contact_lost_caption<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
) -> Result<(), ChartError> {
    let (w, _) = area.dim_in_pixel();
    area.draw(&Text::new(
        "Contact lost: n < 0 on part of this orbit, so the model does not apply here (shown for reference, no drift claimed)",
        ((w / 2) as i32, pen.px(2.0)),
        pen.font(12.0)
            .color(&pen.pal.lost)
            .pos(anchor(HPos::Center, VPos::Top)),
    ))?;
    Ok(())
}

/// In place of the panels: there is no periodic orbit to show.
fn no_orbit_note<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
) -> Result<(), ChartError> {
    let (_, h) = area.dim_in_pixel();
    area.draw(&Text::new(
        "No periodic orbit to show: the full model has no valid solution here.",
        (pen.px(12.0), (h / 2) as i32),
        pen.font(14.0).color(&pen.pal.text),
    ))?;
    Ok(())
}
