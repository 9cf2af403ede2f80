//! Dashed lines along polylines (the paper's curve, the loaded contact limit).

use super::{ChartError, Pen};
use plotters::coord::Shift;
use plotters::prelude::*;

/// Draw the polyline `pts` (device px) dashed: `dash` CSS px on, 4 off (each at least two
/// device px), 2 CSS px wide, in `colour`. The dashes run on across the polyline's corners.
pub fn dashed_polyline<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    pts: &[(i32, i32)],
    colour: RGBColor,
    dash: f64,
) -> Result<(), ChartError> {
    let style = colour.stroke_width(pen.stroke(2.0).max(1));
    let (dash, space) = (pen.px_f(dash).max(2.0), pen.px_f(4.0).max(2.0));
    let mut on = true;
    let mut left = dash;
    let mut current: Vec<(i32, i32)> = Vec::new();
    for pair in pts.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        let (dx, dy) = ((b.0 - a.0) as f64, (b.1 - a.1) as f64);
        let len = dx.hypot(dy);
        let at = |t: f64| {
            (
                (a.0 as f64 + dx * t / len).round() as i32,
                (a.1 as f64 + dy * t / len).round() as i32,
            )
        };
        let mut t = 0.0;
        while t < len {
            let step = (len - t).min(left);
            if on {
                if current.is_empty() {
                    current.push(at(t));
                }
                current.push(at(t + step));
            }
            left -= step;
            t += step;
            if left <= 1e-9 {
                if on && current.len() > 1 {
                    area.draw(&PathElement::new(std::mem::take(&mut current), style))?;
                }
                current.clear();
                on = !on;
                left = if on { dash } else { space };
            }
        }
    }
    if on && current.len() > 1 {
        area.draw(&PathElement::new(current, style))?;
    }
    Ok(())
}
