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

/// The parts of the polyline `pts` (device px) between the rows `top` and `bottom`
/// (top < bottom): each run of it inside, with the points where it crosses the two rows
/// interpolated on its segments; a curve that leaves the plot is cut at the plot's edge
/// instead of being drawn over the axes.
pub fn clip_to_rows(pts: &[(f64, f64)], top: f64, bottom: f64) -> Vec<Vec<(f64, f64)>> {
    let inside = |p: (f64, f64)| (top..=bottom).contains(&p.1);
    let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    if let Some(&first) = pts.first() {
        if inside(first) {
            current.push(first);
        }
    }
    for pair in pts.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        // Where the segment a-b meets the row at height y (a fraction t of the way along).
        let at = |y: f64| {
            let t = (y - a.1) / (b.1 - a.1);
            (a.0 + t * (b.0 - a.0), y)
        };
        // The parts of the segment a-b inside: its entry and exit points in order.
        let (t0, t1) = if a.1 == b.1 {
            if inside(a) {
                (0.0, 1.0)
            } else {
                (1.0, 0.0)
            }
        } else {
            let (ta, tb) = ((top - a.1) / (b.1 - a.1), (bottom - a.1) / (b.1 - a.1));
            (ta.min(tb).max(0.0), ta.max(tb).min(1.0))
        };
        if t0 > t1 {
            // Wholly outside: whatever ran inside ended before.
            if !current.is_empty() {
                runs.push(std::mem::take(&mut current));
            }
            continue;
        }
        let point = |t: f64| match t {
            t if t <= 0.0 => a,
            t if t >= 1.0 => b,
            t => at(a.1 + t * (b.1 - a.1)),
        };
        if t0 > 0.0 {
            // Entering from outside: a new run starts at the edge.
            if !current.is_empty() {
                runs.push(std::mem::take(&mut current));
            }
            current.push(point(t0));
        } else if current.is_empty() {
            current.push(a);
        }
        current.push(point(t1));
        if t1 < 1.0 {
            runs.push(std::mem::take(&mut current));
        }
    }
    if current.len() > 1 {
        runs.push(current);
    }
    runs.retain(|r| r.len() > 1);
    runs
}

#[cfg(test)]
mod clip_tests {
    use super::clip_to_rows;

    /// Rows 0 and 10: a zigzag that dips to 20 between x = 1 and 3 is cut at y = 10 at
    /// x = 1.5 and 2.5 (the segments' own straight-line crossings, exact in binary).
    #[test]
    fn a_curve_leaving_the_plot_is_cut_at_its_edge() {
        let pts = [(0.0, 0.0), (1.0, 0.0), (2.0, 20.0), (3.0, 0.0), (4.0, 5.0)];
        let runs = clip_to_rows(&pts, 0.0, 10.0);
        assert_eq!(
            runs,
            vec![
                vec![(0.0, 0.0), (1.0, 0.0), (1.5, 10.0)],
                vec![(2.5, 10.0), (3.0, 0.0), (4.0, 5.0)],
            ]
        );
    }

    /// A curve inside throughout is one run, unchanged; one outside throughout is none.
    #[test]
    fn inside_is_kept_whole_and_outside_dropped() {
        let pts = [(0.0, 1.0), (1.0, 2.0), (2.0, 3.0)];
        assert_eq!(clip_to_rows(&pts, 0.0, 10.0), vec![pts.to_vec()]);
        assert!(clip_to_rows(&pts, 5.0, 10.0).is_empty());
        // Crossing the band from above to below in one segment: only its middle.
        let through = [(0.0, -10.0), (4.0, 30.0)];
        assert_eq!(
            clip_to_rows(&through, 0.0, 10.0),
            vec![vec![(1.0, 0.0), (2.0, 10.0)]]
        );
    }
}
