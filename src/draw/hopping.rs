//! The full curve continued through hopping on the velocity chart: where the contact model
//! loses contact, the hybrid model's mean velocity (docs/MODEL.md, "Hopping: the hybrid
//! model"), in the full model's colour, dotted (a dot alone where a point has no
//! neighbour), a square at a period-m orbit (m > 1), an open circle with a bar of plus or
//! minus one standard error at an irregular point.

use super::dashes::dashed_polyline;
use super::layout::{Mark, RichText};
use super::legend::wording;
use super::{ChartError, Pen};
use crate::orbit::hybrid::Regime;
use plotters::coord::Shift;
use plotters::prelude::*;

/// One point of the hybrid model's curve, in the chart's units: a contact-lost point the
/// hopping pass has reached, with or without a motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HoppingSample {
    /// The frequency (or value of the chart's parameter).
    pub x: f64,
    /// The motion's mean velocity (NaN without a motion).
    pub value: f64,
    /// Its standard error (irregular points only).
    pub std_error: Option<f64>,
    /// Contact, hopping or irregular; None where the hybrid model has no motion.
    pub regime: Option<Regime>,
    /// The motion's period in shaker periods (None when irregular).
    pub period_multiple: Option<usize>,
}

/// The values the hopping points need room for on the y axis (with their error bars).
pub fn values(hopping: &[HoppingSample]) -> impl Iterator<Item = f64> + '_ {
    hopping.iter().filter(|h| h.regime.is_some()).flat_map(|h| {
        let e = h.std_error.unwrap_or(0.0);
        [h.value - e, h.value + e]
    })
}

/// Whether the hybrid model has a motion at `x` (a contact-lost point of the curve).
pub fn moves_at(hopping: &[HoppingSample], x: f64) -> bool {
    hopping.iter().any(|h| h.x == x && h.regime.is_some())
}

/// Whether the hybrid model has a motion at any point of the curve.
pub fn moves_anywhere(hopping: &[HoppingSample]) -> bool {
    hopping.iter().any(|h| h.regime.is_some())
}

/// The chart's note on contact loss when the hybrid model has a motion somewhere: `at`
/// ("" or "k = " and the like) and `spans` the contact-lost spans' text.
pub fn lost_note(at: &str, spans: &str) -> String {
    format!(
        "The bot loses contact at {at}{spans}: the permanent-contact model does not apply. \
         Where the hybrid model finds a motion the bot hops, and its mean velocity is drawn \
         dotted (beyond the paper's assumption of permanent contact); where it finds none \
         (the reason is in the read-out under the pointer) the span stays shaded."
    )
}

/// The legend entries of the hopping points: the curve, irregular points' bars, and while
/// the hopping pass has reached fewer than all `lost` contact-lost points, how far it is.
pub fn legend_entries(
    pen: &Pen,
    hopping: &[HoppingSample],
    lost: usize,
    compact: bool,
) -> Vec<(Mark, RichText)> {
    let mut out = Vec::new();
    if !hopping.iter().any(|h| h.regime.is_some()) {
        return out;
    }
    out.push((
        Mark::Dashed(pen.pal.full),
        wording(
            compact,
            "full model, hopping: beyond the paper's assumption",
            "hopping (beyond the paper)",
        ),
    ));
    if hopping.iter().any(|h| h.regime == Some(Regime::Irregular)) {
        out.push((
            Mark::Cross(pen.pal.full),
            wording(
                compact,
                "hopping, irregular: mean ± standard error",
                "irregular ± s.e.",
            ),
        ));
    }
    if hopping.len() < lost {
        let pct = 100 * hopping.len() / lost.max(1);
        out.push((
            Mark::Nothing,
            wording(
                compact,
                &format!("hopping: computing… {pct}%"),
                &format!("hopping… {pct}%"),
            ),
        ));
    }
    out
}

/// Runs of hopping points with a motion, broken at a point without one and wherever a
/// full-model sample between two of them is not contact-lost (a contact curve between);
/// `full` is (x, contact lost) of every full-model sample.
fn runs(full: &[(f64, bool)], hopping: &[HoppingSample]) -> Vec<Vec<HoppingSample>> {
    let mut runs: Vec<Vec<HoppingSample>> = Vec::new();
    let mut last: Option<usize> = None;
    for h in hopping {
        let at = full.iter().position(|(x, _)| *x == h.x);
        if h.regime.is_none() {
            last = None;
            continue;
        }
        let joined = match (last, at) {
            (Some(a), Some(b)) if a < b => full[a + 1..b].iter().all(|(_, lost)| *lost),
            _ => false,
        };
        match runs.last_mut() {
            Some(run) if joined => run.push(*h),
            _ => runs.push(vec![*h]),
        }
        last = at;
    }
    runs
}

/// Draw the hopping points through `px` (x and value to device px): a dotted line through
/// each run (`full`: (x, contact lost) of every full-model sample), a dot at a period-1
/// point alone, a square at period-m ones, an open circle with its error bar at irregular
/// ones.
pub fn draw_hopping<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    full: &[(f64, bool)],
    hopping: &[HoppingSample],
    px: &dyn Fn(f64, f64) -> (i32, i32),
) -> Result<(), ChartError> {
    let colour = pen.pal.full;
    let runs = runs(full, hopping);
    for run in &runs {
        let pts: Vec<(i32, i32)> = run.iter().map(|h| px(h.x, h.value)).collect();
        dashed_polyline(area, pen, &pts, colour, 2.0)?;
    }
    let isolated = |h: &HoppingSample| runs.iter().any(|r| r.len() == 1 && r[0].x == h.x);
    let r = pen.px(2.0).max(1);
    for h in hopping {
        let Some(regime) = h.regime else { continue };
        let (x, y) = px(h.x, h.value);
        match (regime, h.period_multiple) {
            (Regime::Irregular, _) => {
                let e = h.std_error.unwrap_or(0.0);
                let (top, bottom) = (px(h.x, h.value + e).1, px(h.x, h.value - e).1);
                let stroke = colour.stroke_width(pen.stroke(1.5).max(1));
                let cap = pen.px(3.0).max(2);
                for path in [
                    vec![(x, top), (x, bottom)],
                    vec![(x - cap, top), (x + cap, top)],
                    vec![(x - cap, bottom), (x + cap, bottom)],
                ] {
                    area.draw(&PathElement::new(path, stroke))?;
                }
                area.draw(&Circle::new((x, y), r + 1, pen.pal.background.filled()))?;
                area.draw(&Circle::new((x, y), r + 1, stroke))?;
            }
            (_, Some(m)) if m > 1 => {
                let s = r + 1;
                area.draw(&Rectangle::new(
                    [(x - s, y - s), (x + s, y + s)],
                    colour.filled(),
                ))?;
            }
            _ if !isolated(h) => {}
            _ => {
                area.draw(&Circle::new((x, y), r, colour.filled()))?;
            }
        }
    }
    Ok(())
}
