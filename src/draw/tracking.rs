//! The tracking plot, as in the paper's Figs. 4-5: the horizontal positions (mm) of the
//! body's and the shaker's markers against real time (s), with the mean drift line and its
//! slope, and, from rest, when the motion settles onto the periodic orbit.

use super::axes::{Axes, AxisSpec};
use super::dashes::dashed_polyline;
use super::layout::{
    beside_line, draw_key, draw_measured, flow_key, measure, rows, text_key_items, KeyItem,
    LabelBox, Labels, Mark, Rect, RichText,
};
use super::ticks::AxisExponent;
use super::{ChartError, ChartStyle, Pen};
use crate::format::chart_significant;

/// Dash length of the drift line (CSS px; the gaps are those of every dashed line).
const DRIFT_DASH_PX: f64 = 7.0;
use crate::report::tracking::{Tracking, TrackingLane, TrackingStart};
use plotters::coord::Shift;
use plotters::prelude::*;
use serde::Serialize;

/// What one lane of the drawing shows, for the page's `data-` attributes and the tests.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LaneDrawn {
    /// Shaker frequency (Hz).
    pub f_hz: f64,
    /// `orbit` or `from-rest`.
    pub start: &'static str,
    /// The drift line's slope as drawn and labelled (mm/s), None when the lane has no data.
    pub drift_slope_mm_s: Option<f64>,
    /// The full model's `<v>` on the periodic orbit (mm/s).
    pub mean_velocity_mm_s: Option<f64>,
    /// From rest: the settling time (s).
    pub settle_time_s: Option<f64>,
    /// Why the lane has no data, as written on the plot.
    pub problem: Option<String>,
}

/// What [`draw_tracking`] drew.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrackingDrawn {
    /// Every text box (CSS px from the canvas's top left).
    pub labels: Vec<LabelBox>,
    /// The markers whose positions are drawn: `body` and `shaker` (none without data).
    pub markers: Vec<&'static str>,
    /// One entry per lane.
    pub lanes: Vec<LaneDrawn>,
}

/// The colour of lane `i`'s body marker and drift line.
fn lane_colour(pen: &Pen, i: usize) -> RGBColor {
    if i == 0 {
        pen.pal.current
    } else {
        pen.pal.loaded
    }
}

/// A speed or a time with three significant digits and a true minus sign.
fn short(v: f64) -> String {
    chart_significant(v, 3, 9)
}

/// Draw `tracking` filling `area`: a key above the plot, then the shaker's line at 0, each
/// lane's body positions and drift line, the settling times; a lane without data is
/// explained in the key.
pub fn draw_tracking<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    tracking: &Tracking,
    style: &ChartStyle,
) -> Result<TrackingDrawn, ChartError> {
    let size = area.dim_in_pixel();
    let pen = Pen::sized(style, size.0);
    area.fill(&pen.pal.background)?;
    let mut labels = Labels::new(size, &pen);
    let (w, h) = (size.0 as f64, size.1 as f64);
    let pad = pen.px_f(6.0);
    let key = flow_key(key_items(area, &pen, tracking)?, pad, w - pad, pad, &pen);
    draw_key(area, &pen, &key, &mut labels)?;
    let drawn: Vec<(usize, &TrackingLane)> = tracking
        .lanes
        .iter()
        .enumerate()
        .filter_map(|(i, l)| l.as_ref().ok().map(|l| (i, l)))
        .collect();
    let markers = if drawn.is_empty() {
        Vec::new()
    } else {
        let outer = Rect {
            x0: 0.0,
            y0: key.height + pad * 1.5,
            x1: w,
            y1: h,
        };
        draw_plot(area, &pen, tracking, &drawn, outer, &mut labels)?;
        vec!["body", "shaker"]
    };
    area.present()?;
    Ok(TrackingDrawn {
        labels: labels.boxes(),
        markers,
        lanes: tracking.lanes.iter().map(lane_drawn).collect(),
    })
}

/// A lane's summary for [`TrackingDrawn`].
fn lane_drawn(lane: &Result<TrackingLane, crate::report::tracking::TrackingError>) -> LaneDrawn {
    match lane {
        Ok(l) => LaneDrawn {
            f_hz: l.f_hz,
            start: l.start.token(),
            drift_slope_mm_s: Some(l.drift_slope_mm_s),
            mean_velocity_mm_s: Some(l.mean_velocity_mm_s),
            settle_time_s: l.settle_time_s,
            problem: None,
        },
        Err(e) => {
            use crate::report::tracking::TrackingError as E;
            let (E::ContactLost { f_hz }
            | E::ForceBalanceSingular { f_hz }
            | E::Jamming { f_hz }
            | E::BristleReachesShaker { f_hz }
            | E::NotConverged { f_hz }
            | E::Transient { f_hz, .. }) = e;
            LaneDrawn {
                f_hz: *f_hz,
                start: "none",
                drift_slope_mm_s: None,
                mean_velocity_mm_s: None,
                settle_time_s: None,
                problem: Some(e.to_string()),
            }
        }
    }
}

/// The key's entries: per lane its body marker and drift line (or why it has none), the
/// shaker's marker, and from rest the settling time with its definition.
fn key_items<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    tracking: &Tracking,
) -> Result<Vec<KeyItem>, ChartError> {
    let two = tracking.lanes.len() > 1;
    let item = |mark, text: String| -> Result<KeyItem, ChartError> {
        Ok(KeyItem {
            mark,
            label: measure(area, pen, RichText::plain(text), 13.0, pen.pal.text)?,
        })
    };
    let mut items = Vec::new();
    let mut any = false;
    let mut settles = Vec::new();
    for (i, lane) in tracking.lanes.iter().enumerate() {
        let colour = lane_colour(pen, i);
        match lane {
            Ok(l) => {
                any = true;
                let at = if two {
                    format!(" at {} Hz", short(l.f_hz))
                } else {
                    String::new()
                };
                items.push(item(Mark::Line(colour), format!("body marker{at}"))?);
                let slope = format!("mean drift {} mm/s", short(l.drift_slope_mm_s));
                items.push(item(Mark::Dashed(colour), slope)?);
                if l.start == TrackingStart::FromRest {
                    settles.push((l.settle_time_s, at));
                }
            }
            Err(e) => items.extend(text_key_items(area, pen, &capitalised(e), pen.pal.lost)?),
        }
    }
    if any {
        items.push(item(
            Mark::Line(pen.pal.lost),
            "shaker marker (moves only up and down)".into(),
        )?);
    }
    if !settles.is_empty() {
        let each: Vec<String> = settles
            .iter()
            .map(|(settle, at)| match settle {
                Some(t) => format!("{} s{at}", short(*t)),
                None => format!("not within the run{at}"),
            })
            .collect();
        let text = format!(
            "Started from rest: settled after {} (from then on within 1% of the periodic \
             orbit at the same phase)",
            each.join(", ")
        );
        items.extend(text_key_items(area, pen, &text, pen.pal.text)?);
    }
    Ok(items)
}

/// `e` as a sentence starting with a capital.
fn capitalised(e: &impl std::fmt::Display) -> String {
    let s = e.to_string();
    let mut chars = s.chars();
    match chars.next() {
        Some(c) => c.to_uppercase().chain(chars).collect::<String>() + ".",
        None => s,
    }
}

/// The value range of the plot: every lane's positions and drift line, and 0 (the shaker).
fn y_range(lanes: &[(usize, &TrackingLane)], duration_s: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (0.0_f64, 0.0_f64);
    for (_, l) in lanes {
        for v in l
            .body_mm
            .iter()
            .copied()
            .chain([l.drift_at(0.0), l.drift_at(duration_s)])
            .filter(|v| v.is_finite())
        {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    let pad = ((hi - lo) * 0.08).max(1e-6);
    (lo - pad, hi + pad)
}

/// The plot's axes in `outer`: real time 0 to `duration` (s) across, position `lo` to `hi`
/// (mm) up.
fn plot_axes<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    outer: Rect,
    duration: f64,
    (lo, hi): (f64, f64),
) -> Result<Axes, ChartError> {
    let x_titles = |_: AxisExponent| {
        vec![
            "real time since the start (s)".to_string(),
            "time (s)".to_string(),
            "t (s)".to_string(),
        ]
    };
    let y_titles = |e: AxisExponent| {
        let unit = match e.0 {
            0 => "mm".to_string(),
            -3 => "µm".to_string(),
            -6 => "nm".to_string(),
            _ => format!("{} mm", e.times_ten()),
        };
        vec![
            format!("horizontal position ({unit})"),
            format!("position ({unit})"),
            format!("x ({unit})"),
        ]
    };
    Axes::layout(
        area,
        pen,
        outer,
        &AxisSpec {
            lo: 0.0,
            hi: duration,
            titles: &x_titles,
            labelled: true,
            log: false,
        },
        &AxisSpec {
            lo,
            hi,
            titles: &y_titles,
            labelled: true,
            log: false,
        },
        13.0,
    )
}

/// The axes, the shaker's line, the lanes and the settling marks in `outer`.
fn draw_plot<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    tracking: &Tracking,
    lanes: &[(usize, &TrackingLane)],
    outer: Rect,
    labels: &mut Labels,
) -> Result<(), ChartError> {
    let duration = tracking.duration_s;
    let (lo, hi) = y_range(lanes, duration);
    let axes = plot_axes(area, pen, outer, duration, (lo, hi))?;
    axes.draw_grid(area, pen)?;
    let px = |t: f64, v: f64| (axes.x.px(t), axes.y.px(v));
    let (x0, y0) = px(0.0, 0.0);
    let (x1, _) = px(duration, 0.0);
    let shaker = pen.pal.lost.stroke_width(pen.stroke(2.5).max(1));
    area.draw(&PathElement::new(
        vec![(x0 as i32, y0 as i32), (x1 as i32, y0 as i32)],
        shaker,
    ))?;
    for (i, lane) in lanes {
        let colour = lane_colour(pen, *i);
        let points: Vec<(f64, f64)> = lane
            .t_s
            .iter()
            .zip(&lane.body_mm)
            .filter(|(t, v)| v.is_finite() && **t <= duration)
            .map(|(&t, &v)| px(t, v))
            .collect();
        area.draw(&PathElement::new(
            envelope(&points),
            colour.stroke_width(pen.stroke(1.8).max(1)),
        ))?;
        let a = px(0.0, lane.drift_at(0.0));
        let b = px(duration, lane.drift_at(duration));
        let ends = [(a.0 as i32, a.1 as i32), (b.0 as i32, b.1 as i32)];
        dashed_polyline(area, pen, &ends, colour, DRIFT_DASH_PX)?;
    }
    for (i, lane) in lanes {
        if let Some(t) = lane.settle_time_s {
            settle_mark(area, pen, &axes, t, lane_colour(pen, *i), labels)?;
        }
    }
    axes.draw_labels(area, pen, labels, &outer)?;
    Ok(())
}

/// `points` (device px, in time order) thinned to at most four per pixel column: where the
/// line enters and leaves the column and its extremes there, so that a dense oscillation
/// keeps its envelope.
fn envelope(points: &[(f64, f64)]) -> Vec<(i32, i32)> {
    let mut out: Vec<(i32, i32)> = Vec::with_capacity(points.len().min(8192));
    let mut i = 0;
    while i < points.len() {
        let column = points[i].0.round() as i32;
        let mut j = i;
        let (mut lo, mut hi) = (points[i].1, points[i].1);
        while j + 1 < points.len() && points[j + 1].0.round() as i32 == column {
            j += 1;
            lo = lo.min(points[j].1);
            hi = hi.max(points[j].1);
        }
        let first = points[i].1;
        let last = points[j].1;
        let (a, b) = if first <= last { (lo, hi) } else { (hi, lo) };
        for y in [first, a, b, last] {
            let p = (column, y.round() as i32);
            if out.last() != Some(&p) {
                out.push(p);
            }
        }
        i = j + 1;
    }
    out
}

/// A thin vertical line at the settling time `t` with the label "settled" beside it.
fn settle_mark<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    axes: &Axes,
    t: f64,
    colour: RGBColor,
    labels: &mut Labels,
) -> Result<(), ChartError> {
    let plot = axes.plot;
    let x = axes.x.px(t);
    if !(x >= plot.x0 && x <= plot.x1) {
        return Ok(());
    }
    let half = pen.px_f(1.5);
    let line = colour
        .mix(0.7)
        .stroke_width(pen.hairline().max(pen.stroke(1.5)));
    area.draw(&PathElement::new(
        vec![(x as i32, plot.y0 as i32), (x as i32, plot.y1 as i32)],
        line,
    ))?;
    labels.obstacle(Rect {
        x0: x - half,
        y0: plot.y0,
        x1: x + half,
        y1: plot.y1,
    });
    let m = measure(area, pen, RichText::plain("settled"), 13.0, colour)?;
    let candidates = beside_line(
        x,
        pen.px_f(4.0),
        m.w,
        m.h,
        &rows(plot.y0 + pen.px_f(4.0), plot.y1 - m.h, m.h),
    );
    if let Some(r) = labels.place("settled", candidates, &plot) {
        draw_measured(area, pen, &m, &r)?;
    }
    Ok(())
}
