//! One period of the full model's orbit: bristle angle phi(t), normal force n(t) with the
//! contact limit n = 0, and the body's horizontal velocity, stacked over a shared time axis.

use super::axes::{Axes, AxisSpec};
use super::layout::{
    draw_key, draw_measured, flow_key, measure, text_key_items, LabelBox, Labels, Rect, RichText,
};
use super::ticks::AxisExponent;
use super::{ChartError, ChartStyle, Pen};
use plotters::coord::Shift;
use plotters::prelude::*;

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
    /// The flight intervals (from, to) in ms within the period, where the bot hops (the
    /// hybrid model, n = 0 there); empty in contact.
    pub flights_ms: Vec<(f64, f64)>,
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

impl TimeSeries {
    /// The period as CSV: one row per sample, with a header naming the columns and units.
    pub fn to_csv(&self) -> String {
        let mut out = format!(
            "# one shaker period of the full model's orbit at f = {} Hz; contact {}; mean \
             velocity {} mm/s\n# columns: t_ms [ms], phi_deg [deg], n [1, N/(Mg)], \
             velocity_mm_s [mm/s]\nt_ms,phi_deg,n,velocity_mm_s\n",
            self.f_hz,
            if self.contact { "kept" } else { "lost" },
            self.mean_velocity_mm_s
        );
        if !self.flights_ms.is_empty() {
            let spans: Vec<String> = self
                .flights_ms
                .iter()
                .map(|(a, b)| format!("{a}-{b}"))
                .collect();
            out.insert_str(
                out.find('\n').map_or(0, |i| i + 1),
                &format!(
                    "# hopping (hybrid model): flight (no contact, n = 0) in t_ms {}\n",
                    spans.join(", ")
                ),
            );
        }
        for i in 0..self.t_ms.len() {
            let at = |v: &[f64]| v.get(i).map_or(String::new(), |x| x.to_string());
            out.push_str(&format!(
                "{},{},{},{}\n",
                self.t_ms[i],
                at(&self.phi_deg),
                at(&self.n),
                at(&self.velocity_mm_s)
            ));
        }
        out
    }
}

/// Draw the three panels; `series` None draws an explanation instead.
pub fn draw_time_series<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    series: Option<&TimeSeries>,
    style: &ChartStyle,
) -> Result<(), ChartError> {
    draw_time_series_labelled(area, series, style).map(|_| ())
}

/// Draw as [`draw_time_series`] does; returns every text box drawn (CSS px).
pub fn draw_time_series_labelled<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    series: Option<&TimeSeries>,
    style: &ChartStyle,
) -> Result<Vec<LabelBox>, ChartError> {
    draw_time_series_at(area, series, style, None)
}

/// Draw as [`draw_time_series`] does, with a phase cursor: a vertical line across the
/// three panels at the shaker phase `cursor_phase` (rad, tau = Omega t mod 2 pi, the
/// animation's phase), none for None. Returns every text box drawn (CSS px).
pub fn draw_time_series_at<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    series: Option<&TimeSeries>,
    style: &ChartStyle,
    cursor_phase: Option<f64>,
) -> Result<Vec<LabelBox>, ChartError> {
    let size = area.dim_in_pixel();
    let pen = Pen::sized(style, size.0);
    area.fill(&pen.pal.background)?;
    let mut labels = Labels::new(size, &pen);
    let (w, h) = (size.0 as f64, size.1 as f64);
    let pad = pen.px_f(6.0);
    match series {
        Some(ts) => {
            let mut top = 0.0;
            if !ts.contact {
                let text = if ts.flights_ms.is_empty() {
                    "Contact lost: n < 0 on part of this orbit, so the model does not apply here \
                     (shown for reference, no drift claimed)"
                } else {
                    HOPPING_NOTE
                };
                let items = text_key_items(area, &pen, text, pen.pal.lost)?;
                let key = flow_key(items, pad, w - pad, pad, &pen);
                draw_key(area, &pen, &key, &mut labels)?;
                top = key.height + pad;
            }
            let panels = Panel::all(ts, &pen);
            // The bottom panel also carries the time axis: give it that much more room.
            let axis_room = pen.font_px(13.0) * 2.6;
            let panel_h = (h - top - axis_room) / 3.0;
            let mut outers = Vec::with_capacity(3);
            let mut y0 = top;
            for panel in &panels {
                let bottom = panel.quantity == Quantity::Velocity;
                let y1 = if bottom { h } else { y0 + panel_h };
                outers.push(Rect {
                    x0: 0.0,
                    y0,
                    x1: w,
                    y1,
                });
                y0 = y1;
            }
            // Lay out once to find each panel's left margin, then line the plots up.
            let mut lefts = Vec::with_capacity(3);
            for (panel, outer) in panels.iter().zip(&outers) {
                lefts.push(panel_axes(area, &pen, ts, panel, *outer)?.0.plot.x0);
            }
            let left = lefts.iter().fold(0.0_f64, |m, l| m.max(*l));
            for ((panel, outer), own) in panels.iter().zip(&outers).zip(&lefts) {
                let shifted = Rect {
                    x0: outer.x0 + (left - own),
                    ..*outer
                };
                let cursor_ms = cursor_phase.filter(|p| p.is_finite()).map(|p| {
                    p.rem_euclid(std::f64::consts::TAU) / std::f64::consts::TAU * 1e3 / ts.f_hz
                });
                draw_panel(area, &pen, ts, panel, shifted, cursor_ms, &mut labels)?;
            }
        }
        None => draw_no_orbit(area, &pen, &mut labels)?,
    }
    area.present()?;
    Ok(labels.boxes())
}

/// The note over the panels of a hopping orbit.
const HOPPING_NOTE: &str = "Hopping (hybrid model, beyond the paper's assumption): the bot \
                            leaves the shaker in the shaded flight intervals, n = 0 there";

/// The label of the flight bands.
pub const FLIGHT_LABEL: &str = "flight (no contact)";

/// The flight intervals `flights_ms` shaded across the plot of `axes`, and with `labels`
/// (the normal-force panel) their label [`FLIGHT_LABEL`] over the first band where it fits.
fn draw_flight_bands<DB: DrawingBackend>(
    (area, pen): (&DrawingArea<DB, Shift>, &Pen),
    axes: &Axes,
    flights_ms: &[(f64, f64)],
    labels: Option<&mut Labels>,
) -> Result<(), ChartError> {
    let plot = axes.plot;
    for &(a, b) in flights_ms {
        let (xa, xb) = (axes.x.px(a).round() as i32, axes.x.px(b).round() as i32);
        area.draw(&Rectangle::new(
            [
                (xa, plot.y0.round() as i32),
                (xb.max(xa + 1), plot.y1.round() as i32),
            ],
            pen.pal.current.mix(0.12).filled(),
        ))?;
    }
    let (Some(&(a, b)), Some(labels)) = (flights_ms.first(), labels) else {
        return Ok(());
    };
    let m = measure(area, pen, RichText::plain(FLIGHT_LABEL), 13.0, pen.pal.text)?;
    let (xa, xb) = (axes.x.px(a), axes.x.px(b));
    let y = plot.y0 + pen.px_f(2.0);
    let candidates = [
        Rect::at(0.5 * (xa + xb - m.w), y, m.w, m.h),
        Rect::at(xa + pen.px_f(2.0), y, m.w, m.h),
        Rect::at(xb - m.w - pen.px_f(2.0), y, m.w, m.h),
        Rect::at(plot.x1 - m.w - pen.px_f(4.0), y, m.w, m.h),
    ];
    if let Some(r) = labels.place(&m.text.text(), candidates, &plot) {
        draw_measured(area, pen, &m, &r)?;
    }
    Ok(())
}

/// The explanation drawn instead of the panels when there is no orbit to show.
fn draw_no_orbit<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    labels: &mut Labels,
) -> Result<(), ChartError> {
    let (w, h) = area.dim_in_pixel();
    let (w, h) = (w as f64, h as f64);
    let pad = pen.px_f(6.0);
    let items = text_key_items(
        area,
        pen,
        "No periodic orbit to show: the full model has no valid solution here.",
        pen.pal.text,
    )?;
    let probe = flow_key(items.clone(), pad * 2.0, w - pad * 2.0, 0.0, pen);
    let key = flow_key(
        items,
        pad * 2.0,
        w - pad * 2.0,
        0.5 * (h - probe.height),
        pen,
    );
    draw_key(area, pen, &key, labels)
}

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

/// A panel's title (measured, with its box) and axes in `outer`.
fn panel_axes<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    ts: &TimeSeries,
    panel: &Panel,
    outer: Rect,
) -> Result<(Axes, super::layout::Measured, Rect, Rect), ChartError> {
    let period_ms = 1e3 / ts.f_hz;
    let (lo, hi) = range(panel.values, panel.baseline());
    let title = measure(area, pen, RichText::plain(panel.title), 13.0, pen.pal.text)?;
    let bottom = panel.quantity == Quantity::Velocity;
    let title_y = outer.y0 + pen.px_f(3.0);
    let inner = Rect {
        y0: title_y + title.h + pen.px_f(2.0),
        ..outer
    };
    let x_titles = |_: AxisExponent| {
        vec![
            "time within one shaker period (ms)".to_string(),
            "time (ms)".to_string(),
            "t (ms)".to_string(),
        ]
    };
    let no_title = |e: AxisExponent| {
        if e.0 == 0 {
            Vec::new()
        } else {
            vec![e.times_ten()]
        }
    };
    let axes = Axes::layout(
        area,
        pen,
        inner,
        &AxisSpec {
            lo: 0.0,
            hi: period_ms,
            titles: &x_titles,
            labelled: bottom,
            log: false,
        },
        &AxisSpec {
            lo,
            hi,
            titles: &no_title,
            labelled: true,
            log: false,
        },
        13.0,
    )?;
    let p = axes.plot;
    let title_box = Rect::at(
        0.5 * (p.x0 + p.x1) - 0.5 * title.w,
        title_y,
        title.w,
        title.h,
    );
    Ok((axes, title, title_box, inner))
}

/// One panel in `outer`: its title, axes, its quantity's reference marks, the curve, then
/// the phase cursor at `cursor_ms` (ms into the period), if any.
fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    ts: &TimeSeries,
    panel: &Panel,
    outer: Rect,
    cursor_ms: Option<f64>,
    labels: &mut Labels,
) -> Result<(), ChartError> {
    let period_ms = 1e3 / ts.f_hz;
    let (lo, _) = range(panel.values, panel.baseline());
    let (axes, title, title_box, inner) = panel_axes(area, pen, ts, panel, outer)?;
    draw_measured(area, pen, &title, &title_box)?;
    labels.fixed(&title.text.text(), title_box);
    axes.draw_grid(area, pen)?;
    let labelled = panel.quantity == Quantity::NormalForce;
    let band_labels = if labelled { Some(&mut *labels) } else { None };
    draw_flight_bands((area, pen), &axes, &ts.flights_ms, band_labels)?;
    let px = |t: f64, v: f64| (axes.x.px(t).round() as i32, axes.y.px(v).round() as i32);
    match panel.quantity {
        Quantity::BristleAngle => {}
        Quantity::NormalForce => {
            let lost = pen.pal.lost;
            if lo < 0.0 {
                area.draw(&Rectangle::new(
                    [px(0.0, lo), px(period_ms, 0.0)],
                    lost.mix(0.18).filled(),
                ))?;
            }
            area.draw(&PathElement::new(
                vec![px(0.0, 0.0), px(period_ms, 0.0)],
                lost.stroke_width(pen.stroke(1.5).max(1)),
            ))?;
            let m = measure(
                area,
                pen,
                RichText::plain("n = 0: contact lost below"),
                13.0,
                lost,
            )?;
            let y0 = axes.y.px(0.0);
            let plot = axes.plot;
            let x_left = plot.x0 + pen.px_f(4.0);
            let x_right = plot.x1 - pen.px_f(4.0) - m.w;
            let gap = pen.px_f(2.0);
            let candidates = [
                Rect::at(x_left, y0 - gap - m.h, m.w, m.h),
                Rect::at(x_right, y0 - gap - m.h, m.w, m.h),
                Rect::at(x_left, y0 + gap, m.w, m.h),
                Rect::at(x_right, y0 + gap, m.w, m.h),
            ];
            if let Some(r) = labels.place(&m.text.text(), candidates, &plot) {
                draw_measured(area, pen, &m, &r)?;
            }
        }
        Quantity::Velocity => {
            if ts.contact || !ts.flights_ms.is_empty() {
                draw_mean_line(area, pen, &axes, period_ms, ts.mean_velocity_mm_s)?;
            }
        }
    }
    area.draw(&PathElement::new(
        ts.t_ms
            .iter()
            .zip(panel.values.iter())
            .filter(|(_, v)| v.is_finite())
            .map(|(&t, &v)| px(t, v))
            .collect::<Vec<_>>(),
        panel.colour.stroke_width(pen.stroke(2.0).max(1)),
    ))?;
    if let Some(t) = cursor_ms {
        draw_cursor(area, pen, &axes, t)?;
    }
    axes.draw_labels(area, pen, labels, &inner)?;
    Ok(())
}

/// The phase cursor: a vertical line across the plot of `axes` at `t_ms`.
fn draw_cursor<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    axes: &Axes,
    t_ms: f64,
) -> Result<(), ChartError> {
    let x = axes.x.px(t_ms).round() as i32;
    let plot = axes.plot;
    area.draw(&PathElement::new(
        vec![(x, plot.y0 as i32), (x, plot.y1 as i32)],
        pen.pal.current.stroke_width(pen.stroke(2.0).max(1)),
    ))?;
    Ok(())
}

/// The period mean `mean` (mm/s) as a dashed line across the velocity panel.
fn draw_mean_line<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    axes: &Axes,
    period_ms: f64,
    mean: f64,
) -> Result<(), ChartError> {
    let px = |t: f64, v: f64| (axes.x.px(t).round() as i32, axes.y.px(v).round() as i32);
    let (dash, space) = (pen.px(5.0).max(2), pen.px(4.0).max(2));
    let (xa, y) = px(0.0, mean);
    let (xb, _) = px(period_ms, mean);
    let mut x = xa;
    while x < xb {
        area.draw(&PathElement::new(
            vec![(x, y), ((x + dash).min(xb), y)],
            pen.pal.current.stroke_width(pen.stroke(1.5).max(1)),
        ))?;
        x += dash + space;
    }
    Ok(())
}
