//! The orbit family around the folds on the velocity chart (`jobs::branches`): the
//! unstable orbits dashed in the full model's colour, the stable ones solid (where a second
//! stable branch lies beside the sweep's curve it shows there), and at each fold, where an
//! orbit disappears and the bot jumps, an open diamond with a dotted jump line to the
//! branch it lands on.

use super::dashes::dashed_polyline;
use super::layout::{draw_diamond, Mark, RichText};
use super::legend::wording;
use super::{ChartError, Pen};
use plotters::coord::Shift;
use plotters::prelude::*;

/// A run of a branch of one stability, in the chart's units.
#[derive(Debug, Clone, PartialEq)]
pub struct BranchPiece {
    /// Whether its orbits are stable (drawn solid) or unstable (dashed).
    pub stable: bool,
    /// (f in Hz, mean velocity in the chart's units), in order along the branch.
    pub points: Vec<(f64, f64)>,
}

/// A jump at a fold, in the chart's units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jump {
    /// The fold's frequency (Hz).
    pub f_hz: f64,
    /// The mean velocity where the orbit disappears.
    pub from: f64,
    /// The mean velocity of the stable branch the bot lands on, if the chart has one there.
    pub to: Option<f64>,
}

/// Everything the chart draws of the branches; empty for an ordinary bot.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BranchOverlay {
    /// The runs of the branches.
    pub pieces: Vec<BranchPiece>,
    /// The jumps, one per fold.
    pub jumps: Vec<Jump>,
}

impl BranchOverlay {
    /// Whether any orbit drawn is unstable.
    pub fn has_unstable(&self) -> bool {
        self.pieces.iter().any(|p| !p.stable)
    }
}

/// The legend entries of the branches when the full model is `shown`: the unstable orbits
/// (when drawn) and the jumps (when there are folds).
pub fn legend_entries(
    pen: &Pen,
    overlay: &BranchOverlay,
    shown: bool,
    compact: bool,
) -> Vec<(Mark, RichText)> {
    let mut entries = Vec::new();
    if !shown {
        return entries;
    }
    if overlay.has_unstable() {
        entries.push((
            Mark::Dashed(pen.pal.full),
            wording(
                compact,
                "full model: unstable orbit (never settled on)",
                "unstable orbit",
            ),
        ));
    }
    if !overlay.jumps.is_empty() {
        entries.push((
            Mark::Diamond(pen.pal.full),
            wording(
                compact,
                "jump: the orbit disappears at a fold; the bot jumps to the other branch",
                "jump at a fold",
            ),
        ));
    }
    entries
}

/// Every finite value of the branches (for the chart's y range).
pub fn values(overlay: &BranchOverlay) -> impl Iterator<Item = f64> + '_ {
    overlay
        .pieces
        .iter()
        .flat_map(|p| p.points.iter().map(|(_, v)| *v))
        .filter(|v| v.is_finite())
}

/// Draw the branches through `px` (frequency and value to device px), only within
/// `f_range` (Hz): stable runs solid, unstable ones dashed, in the full model's colour, then
/// the jumps (a dotted line from the fold to the branch landed on, and an open diamond at
/// the fold).
pub fn draw_branches<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    overlay: &BranchOverlay,
    f_range: (f64, f64),
    px: &dyn Fn(f64, f64) -> (i32, i32),
) -> Result<(), ChartError> {
    let colour = pen.pal.full;
    let inside = |f: f64| f >= f_range.0 && f <= f_range.1;
    for piece in &overlay.pieces {
        for run in piece
            .points
            .split(|(f, v)| !inside(*f) || !v.is_finite())
            .filter(|r| r.len() > 1)
        {
            let pts: Vec<(i32, i32)> = run.iter().map(|&(f, v)| px(f, v)).collect();
            if piece.stable {
                area.draw(&PathElement::new(
                    pts,
                    colour.stroke_width(pen.stroke(2.0).max(1)),
                ))?;
            } else {
                dashed_polyline(area, pen, &pts, colour, 5.0)?;
            }
        }
    }
    for jump in overlay.jumps.iter().filter(|j| inside(j.f_hz)) {
        let (x, y0) = px(jump.f_hz, jump.from);
        if let Some(to) = jump.to.filter(|v| v.is_finite()) {
            // Dotted: dashes of 2 CSS px, 4 apart.
            let y1 = px(jump.f_hz, to).1;
            dashed_polyline(area, pen, &[(x, y0), (x, y1)], colour, 2.0)?;
        }
        draw_diamond(area, pen, (x as f64, y0 as f64), colour)?;
    }
    Ok(())
}
