//! Where the small-shaking curves (the paper's formula, the loaded linearisation) apply.
//!
//! Both expand the motion in eta about a bot whose bristles never leave the ground
//! (docs/MODEL.md, "The paper's result" and "Loaded equilibrium"): they say nothing where
//! the full model loses contact or its force balance is singular, and the paper assumes
//! eta < 1. There the chart draws them dimmed, keeps them out of the velocity scale (which
//! then follows the full model) and clips them at the plot's edge.

use plotters::style::RGBColor;

/// How much of its own colour a curve outside its validity keeps, the rest being the
/// background's: enough to follow it, faint beside the curves that apply.
const DIMMED_SHARE: f64 = 0.38;

/// `colour` faded towards `background` (38% of it left).
pub fn dimmed(colour: RGBColor, background: RGBColor) -> RGBColor {
    let mix =
        |c: u8, b: u8| (DIMMED_SHARE * c as f64 + (1.0 - DIMMED_SHARE) * b as f64).round() as u8;
    RGBColor(
        mix(colour.0, background.0),
        mix(colour.1, background.1),
        mix(colour.2, background.2),
    )
}

/// The shaker acceleration over gravity from which the expansions in eta are not used:
/// the paper's expansion assumes eta < 1 (docs/MODEL.md, "The paper's result"). At eta = 1
/// the shaker's acceleration equals gravity's, and on a stiff support the bot would leave
/// the ground.
pub const SMALL_SHAKING_ETA_LIMIT: f64 = 1.0;

/// `spans` sorted and merged where they overlap or touch: the spans of the chart's
/// horizontal axis where the small-shaking curves are outside their validity, from where
/// eta >= [`SMALL_SHAKING_ETA_LIMIT`], where the full model loses contact and where its
/// force balance is singular (`velocity::outside_validity`).
pub fn merged(spans: impl Iterator<Item = (f64, f64)>) -> Vec<(f64, f64)> {
    let mut spans: Vec<(f64, f64)> = spans.collect();
    spans.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut merged: Vec<(f64, f64)> = Vec::with_capacity(spans.len());
    for (a, b) in spans {
        match merged.last_mut() {
            Some(last) if a <= last.1 => last.1 = last.1.max(b),
            _ => merged.push((a, b)),
        }
    }
    merged
}

/// Whether `x` lies in one of `spans` (ends included).
pub fn inside(spans: &[(f64, f64)], x: f64) -> bool {
    spans.iter().any(|&(a, b)| x >= a && x <= b)
}

/// The finite points of `points` cut into runs that are all inside `spans` or all outside
/// them, in order, each with `true` when it is outside (valid); neighbouring runs share
/// their boundary point, so the curve stays unbroken where its style changes. NaN values
/// break the runs.
pub fn runs(points: &[(f64, f64)], spans: &[(f64, f64)]) -> Vec<(bool, Vec<(f64, f64)>)> {
    let mut out: Vec<(bool, Vec<(f64, f64)>)> = Vec::new();
    let mut previous: Option<(f64, f64)> = None;
    for &(x, v) in points {
        if !v.is_finite() {
            previous = None;
            continue;
        }
        let valid = !inside(spans, x);
        match out.last_mut() {
            Some((was, run)) if previous.is_some() && *was == valid => run.push((x, v)),
            _ => {
                let mut run = Vec::new();
                run.extend(previous);
                run.push((x, v));
                out.push((valid, run));
            }
        }
        previous = Some((x, v));
    }
    out
}

/// The values of `points` where the curve applies (finite, outside `spans`).
pub fn valid_values<'a>(
    points: &'a [(f64, f64)],
    spans: &'a [(f64, f64)],
) -> impl Iterator<Item = f64> + 'a {
    (points.iter())
        .filter(move |p| p.1.is_finite() && !inside(spans, p.0))
        .map(|p| p.1)
}

/// The values of `points` where the curve does not apply (finite, inside `spans`): the
/// parts drawn faint.
pub fn faint_values<'a>(
    points: &'a [(f64, f64)],
    spans: &'a [(f64, f64)],
) -> impl Iterator<Item = f64> + 'a {
    (points.iter())
        .filter(move |p| p.1.is_finite() && inside(spans, p.0))
        .map(|p| p.1)
}

/// The spans of `grid` (x and eta at each point, in order) where eta >=
/// [`SMALL_SHAKING_ETA_LIMIT`], each widened by half a grid step on both sides (within the
/// grid's ends).
pub fn strong_shaking_spans(grid: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut spans: Vec<(f64, f64)> = Vec::new();
    let (Some(first), Some(last)) = (grid.first(), grid.last()) else {
        return spans;
    };
    let (lo, hi) = (first.0.min(last.0), first.0.max(last.0));
    let half_step = 0.5 * (hi - lo) / (grid.len().max(2) - 1) as f64;
    let mut open = false;
    for &(x, eta) in grid {
        let strong = eta >= SMALL_SHAKING_ETA_LIMIT;
        let (a, b) = ((x - half_step).max(lo), (x + half_step).min(hi));
        match spans.last_mut() {
            Some(span) if strong && open => span.1 = b,
            _ if strong => spans.push((a, b)),
            _ => {}
        }
        open = strong;
    }
    spans
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_share_their_boundary_point_and_break_at_nan() {
        let points = [
            (0.0, 1.0),
            (1.0, 2.0),
            (2.0, 3.0),
            (3.0, f64::NAN),
            (4.0, 5.0),
        ];
        let spans = [(1.5, 2.5)];
        let r = runs(&points, &spans);
        assert_eq!(
            r,
            vec![
                (true, vec![(0.0, 1.0), (1.0, 2.0)]),
                (false, vec![(1.0, 2.0), (2.0, 3.0)]),
                (true, vec![(4.0, 5.0)]),
            ]
        );
    }

    #[test]
    fn strong_shaking_spans_cover_the_grid_points_at_or_above_the_limit() {
        let grid = [(0.0, 0.5), (1.0, 1.0), (2.0, 1.2), (3.0, 0.9), (4.0, 1.5)];
        assert_eq!(strong_shaking_spans(&grid), vec![(0.5, 2.5), (3.5, 4.0)]);
        assert!(strong_shaking_spans(&[]).is_empty());
    }
}
