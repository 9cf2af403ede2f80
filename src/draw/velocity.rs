//! The mean-velocity chart w(f): the paper's curve, the loaded linearisation, the full model;
//! or the same against another parameter ([`ChartData::x`]).

use super::axes::{Axes, AxesTextBoxes, AxisSpec, XQuantity};
use super::dashes::dashed_polyline;
use super::layout::{
    beside_line, draw_cross, draw_key, draw_measured, flow_key, measure, rows, Key, KeyItem,
    LabelBox, Labels, Mark, Measured, Rect, RichText,
};
use super::leaders::{Leader, LeaderLine, Stack};
use super::legend::{legend_items, legend_strip, wording, LEGEND_TEXT_PX};
use super::ticks::AxisExponent;
use super::validity::valid_values;
use super::{ChartError, ChartStyle, Pen, PlotGeometry, Units};
use plotters::coord::Shift;
use plotters::prelude::*;

/// What the full model gave at one frequency of the sweep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FullSample {
    /// Mean velocity in the chart's units.
    Value(f64),
    /// The orbit loses contact: the model does not apply.
    ContactLost,
    /// The force balance at the bristle tip becomes singular (n grows without bound)
    /// before these settings are reached: beyond the model's reach.
    ForceBalanceSingular,
    /// Newton's method did not converge.
    Failed,
    /// Not converged at the interactive effort, and being solved again as the CLI solves
    /// it (the workers' retry pass): the curve is drawn through it meanwhile, without a
    /// mark.
    Pending,
}

/// Everything the chart shows, in the chart's units. Against another parameter than f
/// ([`ChartData::x`]) every "frequency" below is a value of that parameter, in its unit.
#[derive(Debug, Clone)]
pub struct ChartData {
    /// The quantity along the horizontal axis (the shaker frequency unless a sweep varies
    /// another parameter).
    pub x: XQuantity,
    /// Left end of the frequency axis (Hz).
    pub f_min_hz: f64,
    /// Right end of the frequency axis (Hz).
    pub f_max_hz: f64,
    /// Units of every velocity below (mm/s or the paper's normalised w).
    pub units: Units,
    /// (f, paper's eta² w*) on a dense grid.
    pub paper: Vec<(f64, f64)>,
    /// (f, eta² w*_loaded) on the same grid.
    pub loaded: Vec<(f64, f64)>,
    /// Spans of the horizontal axis where the shaking is too strong for the paper's
    /// formula and the loaded linearisation (eta >= [`super::validity::SMALL_SHAKING_ETA_LIMIT`]):
    /// they are dimmed there ([`super::validity`]).
    pub strong_shaking: Vec<(f64, f64)>,
    /// Full-model samples computed so far, in frequency order.
    pub full: Vec<(f64, FullSample)>,
    /// Number of full-model frequencies in the finished sweep.
    pub full_total: usize,
    /// The paper's inversion frequency f_inv (Hz).
    pub f_inv_hz: f64,
    /// The loaded linearisation's inversion frequency f_inv,loaded (Hz).
    pub f_inv_loaded_hz: f64,
    /// The shaker frequency currently selected (Hz).
    pub f_current_hz: f64,
    /// Frequency bands to shade as the paper's experimental finding: (from, to, label).
    pub bands: Vec<(f64, f64, &'static str)>,
    /// The full model's own inversion frequencies (Hz), root-found on the full model
    /// (`report::inversion`), each marked by a ring on the zero line; empty until known.
    /// Against another parameter, the sign changes of the full model's curve in it.
    pub full_crossings_hz: Vec<f64>,
    /// Pinned designs' full-model curves, each in its own colour (`draw::pinned`).
    pub pinned: Vec<super::pinned::PinnedCurve>,
    /// Pinned designs not drawn because the chart is against another parameter than f
    /// (their curves are against f): the notes say so.
    pub pins_hidden: usize,
    /// Runs of values of the varied parameter without a valid bot (from, to, why), shown
    /// as gaps; always empty for the frequency axis.
    pub x_gaps: Vec<(f64, f64, String)>,
    /// The hybrid model's points where contact is lost (`draw::hopping`), in order.
    pub hopping: Vec<super::hopping::HoppingSample>,
    /// The orbit family around the folds (`draw::branches`): unstable orbits, a second
    /// stable branch and the jumps; empty until the page's branch job has run.
    pub branches: super::branches::BranchOverlay,
}

/// How far the paper's curve may widen the velocity axis beyond what the other curves
/// need: at most this factor of their span. Beyond it (the asymptotic formula far outside
/// its small-eta validity, e.g. -176 mm/s against the full model's few mm/s at eta = 1) the
/// scale follows the other curves and the paper's curve is clipped at the plot's edge, with
/// a note ([`paper_off_scale`]). At the paper's own small amplitudes the factor is about
/// 1.3 (the prototype at eta 0.1-0.5), so the paper's curve is then always drawn whole.
const PAPER_SCALE_LIMIT: f64 = 2.0;

/// The finite values of every curve shown but the paper's: the full model (with its
/// hopping points and branches), the loaded linearisation, the pinned designs.
impl ChartData {
    /// The points still to be solved again ([`FullSample::Pending`]) as not converged:
    /// where no retry pass runs.
    pub fn mark_pending_not_converged(&mut self) {
        for (_, s) in &mut self.full {
            if *s == FullSample::Pending {
                *s = FullSample::Failed;
            }
        }
    }
}

fn values_without_paper<'a>(
    data: &'a ChartData,
    show: &'a ModelsShown,
    invalid: &'a [(f64, f64)],
) -> impl Iterator<Item = f64> + 'a {
    let none: &[(f64, f64)] = &[];
    let loaded = if show.loaded { &data.loaded[..] } else { none };
    valid_values(loaded, invalid)
        .chain(data.full.iter().filter_map(|(_, s)| match s {
            FullSample::Value(v) if show.full => Some(*v),
            _ => None,
        }))
        .chain(super::pinned::values(&data.pinned))
        .chain(hopping_values(data, show))
        .chain(super::branches::values(&data.branches).filter(|_| show.full))
        .filter(|v| v.is_finite())
}

/// The smallest and largest of `values` and zero.
fn span_with_zero(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values.fold((0.0_f64, 0.0_f64), |(lo, hi), v| (lo.min(v), hi.max(v)))
}

/// The spans of the horizontal axis where the paper's formula and the loaded
/// linearisation are outside their validity ([`super::validity`]): eta >= 1
/// (`data.strong_shaking`), the full model's contact-lost spans (with or without a hopping
/// motion) and its singular ones; sorted and merged.
pub fn outside_validity(data: &ChartData) -> Vec<(f64, f64)> {
    super::validity::merged(
        (data.strong_shaking.iter().copied())
            .chain(lost_spans(&data.full))
            .chain(singular_spans(&data.full)),
    )
}

/// The paper's values when shown, where it applies (finite ones outside `invalid`).
fn paper_values<'a>(
    data: &'a ChartData,
    show: &ModelsShown,
    invalid: &'a [(f64, f64)],
) -> impl Iterator<Item = f64> + 'a {
    let none: &[(f64, f64)] = &[];
    valid_values(if show.paper { &data.paper[..] } else { none }, invalid)
}

/// Every finite value of the small-shaking curves shown, also where they do not apply.
fn small_shaking_values<'a>(
    data: &'a ChartData,
    show: &ModelsShown,
) -> impl Iterator<Item = f64> + 'a {
    let none: &[(f64, f64)] = &[];
    let paper = if show.paper { &data.paper[..] } else { none };
    let loaded = if show.loaded { &data.loaded[..] } else { none };
    valid_values(paper, none).chain(valid_values(loaded, none))
}

/// Y range covering every finite value of the models shown and zero, padded by 8%; the
/// small-shaking curves only where they apply ([`super::validity`]), and the paper's curve
/// left out when it would widen the span the other curves need (when they have one) by
/// more than [`PAPER_SCALE_LIMIT`]. With nothing else to follow (no other curve has a
/// value yet) the small-shaking curves set the scale whole.
fn y_range(data: &ChartData, show: &ModelsShown) -> (f64, f64) {
    let tiny = |(lo, hi): (f64, f64)| hi - lo <= f64::MIN_POSITIVE * 1e10;
    let invalid = outside_validity(data);
    let others = span_with_zero(values_without_paper(data, show, &invalid));
    let paper = span_with_zero(paper_values(data, show, &invalid));
    if tiny(others) && tiny(paper) {
        return pad(span_with_zero(small_shaking_values(data, show)));
    }
    let with_paper = (others.0.min(paper.0), others.1.max(paper.1));
    let paper_beyond_scale =
        !tiny(others) && with_paper.1 - with_paper.0 > PAPER_SCALE_LIMIT * (others.1 - others.0);
    let (lo, hi) = if paper_beyond_scale {
        others
    } else {
        with_paper
    };
    pad((lo, hi))
}

/// `(lo, hi)` padded by 8% on both sides; (-1, 1) when it has no width.
fn pad((lo, hi): (f64, f64)) -> (f64, f64) {
    if hi - lo <= f64::MIN_POSITIVE * 1e10 {
        return (-1.0, 1.0);
    }
    let pad = 0.08 * (hi - lo);
    (lo - pad, hi + pad)
}

/// Where the paper's curve leaves the velocity axis `y_range` where it applies
/// ([`super::validity`]): the runs of its frequency grid outside it, merged into (from, to)
/// spans, and its farthest value; None when it stays on the scale.
fn paper_off_scale(data: &ChartData, y_range: (f64, f64)) -> Option<(Vec<(f64, f64)>, f64)> {
    let outside = |v: f64| v < y_range.0 || v > y_range.1;
    let invalid = outside_validity(data);
    let mut spans: Vec<(f64, f64)> = Vec::new();
    let mut farthest: Option<f64> = None;
    let mut previous_outside = false;
    let applies = |p: &&(f64, f64)| p.1.is_finite() && !super::validity::inside(&invalid, p.0);
    for &(f, v) in data.paper.iter().filter(applies) {
        let out = outside(v);
        if out {
            match spans.last_mut() {
                Some(span) if previous_outside => span.1 = f,
                _ => spans.push((f, f)),
            }
            if farthest.is_none_or(|w| v.abs() > w.abs()) {
                farthest = Some(v);
            }
        }
        previous_outside = out;
    }
    farthest.map(|v| (spans, v))
}

/// The hopping points' values (with their error bars) when the full model is shown.
fn hopping_values<'a>(data: &'a ChartData, show: &ModelsShown) -> impl Iterator<Item = f64> + 'a {
    let hopping = if show.full { &data.hopping[..] } else { &[] };
    super::hopping::values(hopping)
}

/// The legend entries of the hybrid model's points (`draw::hopping`).
fn hopping_legend(pen: &Pen, data: &ChartData, compact: bool) -> Vec<(Mark, RichText)> {
    let lost = (data.full.iter())
        .filter(|(_, s)| *s == FullSample::ContactLost)
        .count();
    super::hopping::legend_entries(pen, &data.hopping, lost, compact)
}

/// Whether contact is lost at a sample where the hybrid model has no motion either.
fn lost_without_motion_anywhere(data: &ChartData) -> bool {
    (lost_without_motion(data).iter()).any(|(_, s)| *s == FullSample::ContactLost)
}

/// The full model's samples with every contact-lost one where the hybrid model has a motion
/// (`draw::hopping`) marked as not lost (`Value(NaN)`), for the contact-lost shading: it
/// stays only where the hybrid model has no motion either. While the hopping pass is
/// still refining (fewer hybrid points than lost ones) the samples are kept as they are:
/// the whole lost span stays shaded under the hopping curve drawn so far, instead of
/// stripes at the points not reached yet, which would read as "no motion here".
fn lost_without_motion(data: &ChartData) -> Vec<(f64, FullSample)> {
    let lost = (data.full.iter())
        .filter(|(_, s)| *s == FullSample::ContactLost)
        .count();
    if data.hopping.len() < lost {
        return data.full.clone();
    }
    (data.full.iter())
        .map(|&(x, s)| {
            let moves = s == FullSample::ContactLost && super::hopping::moves_at(&data.hopping, x);
            (
                x,
                if moves {
                    FullSample::Value(f64::NAN)
                } else {
                    s
                },
            )
        })
        .collect()
}

/// The spans the chart shades as "contact lost": where the full model loses contact and
/// the hybrid model has no motion either (all of them while its pass is still refining).
pub fn shaded_lost_spans(data: &ChartData) -> Vec<(f64, f64)> {
    lost_spans(&lost_without_motion(data))
}

/// Spans of the full sweep that lost contact, widened to midway to the neighbours.
pub fn lost_spans(full: &[(f64, FullSample)]) -> Vec<(f64, f64)> {
    spans_of(full, FullSample::ContactLost)
}

/// Spans of the full sweep where the force balance is singular, widened to midway to the
/// neighbours.
pub fn singular_spans(full: &[(f64, FullSample)]) -> Vec<(f64, f64)> {
    spans_of(full, FullSample::ForceBalanceSingular)
}

/// Spans of the full sweep whose samples are `want`, widened to midway to the neighbours.
fn spans_of(full: &[(f64, FullSample)], want: FullSample) -> Vec<(f64, f64)> {
    let mut spans: Vec<(f64, f64)> = Vec::new();
    for (i, (f, s)) in full.iter().enumerate() {
        if *s != want {
            continue;
        }
        let left = if i > 0 { 0.5 * (full[i - 1].0 + f) } else { *f };
        let right = full.get(i + 1).map_or(*f, |n| 0.5 * (n.0 + f));
        match spans.last_mut() {
            Some(last) if (last.1 - left).abs() <= 1e-12 * left.abs().max(1.0) => last.1 = right,
            _ => spans.push((left, right)),
        }
    }
    spans
}

/// Spans of consecutive frequencies where the full model did not converge: (first, last, count).
pub fn failed_spans(full: &[(f64, FullSample)]) -> Vec<(f64, f64, usize)> {
    let mut spans: Vec<(f64, f64, usize)> = Vec::new();
    let mut previous_failed = false;
    for (f, s) in full {
        let failed = *s == FullSample::Failed;
        if failed {
            match spans.last_mut() {
                Some(last) if previous_failed => {
                    last.1 = *f;
                    last.2 += 1;
                }
                _ => spans.push((*f, *f, 1)),
            }
        }
        previous_failed = failed;
    }
    spans
}

/// Which models' curves the chart draws (URL key `show`, e.g. `show=full,loaded`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ModelsShown {
    /// The paper's asymptotic formula.
    pub paper: bool,
    /// The loaded-equilibrium linearisation.
    pub loaded: bool,
    /// The full nonlinear model (with its contact-lost and not-converged marks).
    pub full: bool,
}

impl Default for ModelsShown {
    fn default() -> Self {
        ModelsShown::ALL
    }
}

impl ModelsShown {
    /// Every model shown.
    pub const ALL: ModelsShown = ModelsShown {
        paper: true,
        loaded: true,
        full: true,
    };

    /// From a comma-separated list of `paper`, `loaded`, `full`; unknown names are
    /// ignored, and a list naming none of them shows everything.
    pub fn parse(list: &str) -> Self {
        let names: Vec<&str> = list.split(',').map(str::trim).collect();
        let shown = ModelsShown {
            paper: names.contains(&"paper"),
            loaded: names.contains(&"loaded"),
            full: names.contains(&"full"),
        };
        if shown
            == (ModelsShown {
                paper: false,
                loaded: false,
                full: false,
            })
        {
            ModelsShown::ALL
        } else {
            shown
        }
    }

    /// The comma-separated list of the models shown (as `parse` reads it).
    pub fn to_list(self) -> String {
        [
            (self.paper, "paper"),
            (self.loaded, "loaded"),
            (self.full, "full"),
        ]
        .iter()
        .filter(|(on, _)| *on)
        .map(|(_, name)| *name)
        .collect::<Vec<_>>()
        .join(",")
    }
}

/// What to draw besides the data: which models, and a caption (for exports).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ChartOptions {
    /// Which models' curves are drawn.
    pub show: ModelsShown,
    /// A caption under the chart (the parameters, on exported images), if any.
    pub caption: Option<String>,
}

/// What a drawn chart reports: the plot's geometry, every text box, the marker lines and
/// the sentences that belong under the chart.
#[derive(Debug, Clone, PartialEq)]
pub struct ChartDrawn {
    /// Where the plot landed, for pointer read-outs.
    pub geometry: PlotGeometry,
    /// Every text drawn (CSS px).
    pub labels: Vec<LabelBox>,
    /// The vertical marker lines (f_inv, f_inv,loaded, current f) and the leader lines of
    /// stacked labels (as boxes along them), which no text crosses (CSS px).
    pub marker_lines: Vec<LabelBox>,
    /// The leader lines from labels stacked above the plot to their marker lines (CSS px).
    pub leaders: Vec<LeaderLine>,
    /// Plain sentences about gaps in the curves (where, and why), for under the chart.
    pub notes: Vec<String>,
}

/// Draw the chart onto `area`, filling it, with every model shown. Returns the plot
/// geometry for pointer read-outs.
pub fn draw_chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    data: &ChartData,
    style: &ChartStyle,
) -> Result<PlotGeometry, ChartError> {
    draw_chart_with(area, data, style, &ChartOptions::default()).map(|d| d.geometry)
}

/// A label that belongs beside a vertical marker line at `x` (device px) or in a band.
struct Placeable {
    /// The measured text.
    text: Measured,
    /// Where it may go: beside a line, or inside a band.
    kind: PlaceKind,
    /// The key entry it becomes when it cannot be placed in the plot.
    key_mark: Mark,
}

/// Where a [`Placeable`] may go.
enum PlaceKind {
    /// Beside the vertical line at this frequency, stacked from the top.
    BesideLine(f64),
    /// Inside the band between these frequencies, from the bottom.
    InBand(f64, f64),
    /// At the left (`false`) or right (`true`) edge of the plot, at the bottom.
    AtEdge(bool),
}

/// Everything of the chart that has a place: axes, keys, placed labels.
struct Plan {
    /// The axes and the plot.
    axes: Axes,
    /// The legend above the plot.
    legend: Key,
    /// The key under the chart: labels that did not fit, and the caption.
    bottom_key: Key,
    /// Where the axes' tick labels and titles go.
    axis_texts: AxesTextBoxes,
    /// The labels placed in the plot or stacked above it, with their boxes.
    placed: Vec<(Measured, Rect)>,
    /// The leader lines of the stacked labels, with their labels' text.
    leaders: Vec<(String, Leader)>,
    /// The placeables (indices) that found no place, beside their line or in the stack.
    missed: Vec<usize>,
    /// Every text box so far, and the marker and leader lines.
    labels: Labels,
}

/// Where the labels that cannot sit in the plot go: stacked above the plot with a leader
/// line (marker labels only), or to the key under the chart.
#[derive(Debug, Clone, Default)]
struct Placement {
    /// Placeables (indices) tried only in the stack above the plot.
    stacked: Vec<usize>,
    /// Placeables (indices) put in the key under the chart.
    overflow: Vec<usize>,
}

impl Placement {
    /// Move the placeables that found no place one step on: a marker label from beside
    /// its line to the stack (while there are fewer than `max_rows` stacked), anything
    /// else to the key. Whether anything moved.
    fn demote(&mut self, missed: &[usize], placeables: &[Placeable], max_rows: usize) -> bool {
        let mut moved = false;
        for &i in missed {
            if self.overflow.contains(&i) {
                continue;
            }
            let marker = matches!(
                placeables.get(i).map(|p| &p.kind),
                Some(PlaceKind::BesideLine(_))
            );
            if marker && !self.stacked.contains(&i) && self.stacked.len() < max_rows {
                self.stacked.push(i);
            } else {
                self.stacked.retain(|s| *s != i);
                self.overflow.push(i);
            }
            moved = true;
        }
        moved
    }

    /// Give up the stack: its labels go to the key.
    fn unstack(&mut self) {
        self.overflow.append(&mut self.stacked);
    }
}

/// The texts the chart lays out, measured once.
struct ChartTexts {
    /// The legend's entries.
    legend: Vec<KeyItem>,
    /// The labels that need a place in the plot.
    placeables: Vec<Placeable>,
    /// The caption's words.
    caption: Vec<KeyItem>,
}

/// What one layout of the chart is made from.
struct PlanInput<'a> {
    /// What is plotted.
    data: &'a ChartData,
    /// The velocity axis's range.
    y_range: (f64, f64),
    /// The legend's entries (none when the canvas is too small for them).
    legend: &'a [KeyItem],
    /// The labels that need a place in the plot.
    placeables: &'a [Placeable],
    /// The caption's words.
    caption: &'a [KeyItem],
}

/// Draw the chart onto `area`, filling it, with `options`; returns the geometry, every
/// text box and the notes on gaps.
///
/// Back to front: the paper's experimental bands, the contact-lost shading, the grid and
/// zero line, the inversion-frequency markers, the models, the current frequency, then the
/// texts: axes, legend above the plot, marker and band labels where they overlap nothing,
/// and a key under the chart for what did not fit (and the caption).
pub fn draw_chart_with<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    data: &ChartData,
    style: &ChartStyle,
    options: &ChartOptions,
) -> Result<ChartDrawn, ChartError> {
    let size = area.dim_in_pixel();
    let pen = Pen::sized(style, size.0);
    area.fill(&pen.pal.background)?;
    let show = options.show;
    let y_range = y_range(data, &show);
    // Short legend labels on narrow or short canvases (phones, the embed).
    let compact = style.compact || (size.1 as f64) / pen.scale() < 260.0;
    let mut legend = legend_entries(&pen, data, &show, compact);
    legend.extend(super::branches::legend_entries(
        &pen,
        &data.branches,
        show.full,
        compact,
    ));
    let texts = ChartTexts {
        legend: legend_items(area, &pen, legend)?,
        placeables: placeables(area, &pen, data)?,
        caption: caption_items(area, &pen, options.caption.as_deref())?,
    };
    let mut plan = settle_plan(area, &pen, data, y_range, &texts)?;
    let frame = Frame {
        axes: &plan.axes,
        f_min: data.f_min_hz,
        f_max: data.f_max_hz,
    };
    frame.draw_data(area, &pen, data, &show)?;
    draw_plan_texts(area, &pen, &mut plan)?;
    area.present()?;
    let plot = plan.axes.plot;
    let geometry = PlotGeometry {
        x_px: (plot.x0.round() as i32, plot.x1.round() as i32),
        y_px: (plot.y0.round() as i32, plot.y1.round() as i32),
        f_min_hz: data.f_min_hz,
        f_max_hz: data.f_max_hz,
        y_min: y_range.0,
        y_max: y_range.1,
    };
    Ok(ChartDrawn {
        geometry,
        labels: plan.labels.boxes(),
        marker_lines: plan.labels.obstacle_boxes(),
        leaders: plan
            .leaders
            .iter()
            .map(|(text, l)| l.in_css_px(text, pen.scale()))
            .collect(),
        notes: gap_notes(data, &show, y_range),
    })
}

/// Lay the chart out until every label has its place: a marker label that cannot sit
/// beside its line is stacked above the plot with a leader line, and what still cannot be
/// placed goes to the key under the chart; each time the layout is repeated with the room
/// of the stack and the key taken from the plot (six layouts at most). When the stack
/// leaves no room for the plot its labels go to the key; on a canvas too small for the
/// legend, the plot comes first, and on one too small for the key as well, the labels
/// without a place in the plot are left out.
fn settle_plan<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    data: &ChartData,
    y_range: (f64, f64),
    texts: &ChartTexts,
) -> Result<Plan, ChartError> {
    let mut placement = Placement::default();
    let max_rows = stack_rows_allowed(area, pen);
    let mut plan = None;
    for _ in 0..6 {
        let input = |legend| PlanInput {
            data,
            y_range,
            legend,
            placeables: &texts.placeables,
            caption: &texts.caption,
        };
        let p = match plan_chart(area, pen, &input(&texts.legend), &placement) {
            Err(ChartError::Layout) if !placement.stacked.is_empty() => {
                placement.unstack();
                continue;
            }
            Err(ChartError::Layout) => match plan_chart(area, pen, &input(&[]), &placement) {
                Err(ChartError::Layout) if !placement.overflow.is_empty() => {
                    // Too low even for the key under the plot: the labels that found no
                    // place in the plot are left out (the read-outs give their numbers).
                    plan = Some(plan_chart(area, pen, &input(&[]), &Placement::default())?);
                    break;
                }
                other => other?,
            },
            other => other?,
        };
        let moved = placement.demote(&p.missed, &texts.placeables, max_rows);
        plan = Some(p);
        if !moved {
            break;
        }
    }
    plan.ok_or(ChartError::Layout)
}

/// How many rows of stacked labels a canvas may give from its plot: none below 240 CSS
/// px of height, then one per 80 px, at most three.
fn stack_rows_allowed<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, pen: &Pen) -> usize {
    let h_css = area.dim_in_pixel().1 as f64 / pen.scale();
    ((h_css - 160.0) / 80.0).floor().clamp(0.0, 3.0) as usize
}

/// How opaque the halo behind a label placed in the plot is: the curves under it fade to
/// a trace, an experimental band's tint still shows.
const LABEL_HALO_OPACITY: f64 = 0.8;

/// Draw the texts of `plan`: axes, legend, the key under the chart, the placed labels (on
/// a halo) and the leader lines of the stacked ones.
fn draw_plan_texts<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    plan: &mut Plan,
) -> Result<(), ChartError> {
    plan.axes.draw_texts(area, pen, &plan.axis_texts)?;
    draw_key(area, pen, &plan.legend, &mut plan.labels)?;
    draw_key(area, pen, &plan.bottom_key, &mut plan.labels)?;
    // Each label placed in the plot on a halo of the background, so that no curve runs
    // through its text (the curves are drawn before the texts).
    let halo = pen.px_f(2.0);
    for (m, r) in &plan.placed {
        area.draw(&Rectangle::new(
            [
                (
                    (r.x0 - halo).round() as i32,
                    (r.y0 - 0.5 * halo).round() as i32,
                ),
                (
                    (r.x1 + halo).round() as i32,
                    (r.y1 + 0.5 * halo).round() as i32,
                ),
            ],
            pen.pal.background.mix(LABEL_HALO_OPACITY).filled(),
        ))?;
        draw_measured(area, pen, m, r)?;
    }
    for (_, leader) in &plan.leaders {
        leader.draw(area, pen)?;
    }
    Ok(())
}

/// The legend's entries, only for what is drawn: each model shown, contact lost and not
/// converged when there are such frequencies, the progress while the sweep runs.
fn legend_entries(
    pen: &Pen,
    data: &ChartData,
    show: &ModelsShown,
    compact: bool,
) -> Vec<(Mark, RichText)> {
    let pal = &pen.pal;
    let finite = |v: &[(f64, f64)]| v.iter().any(|p| p.1.is_finite());
    let has = |want: FullSample| data.full.iter().any(|(_, s)| *s == want);
    let has_value = data
        .full
        .iter()
        .any(|(_, s)| matches!(s, FullSample::Value(_)));
    let t = |long: &str, short: &str| wording(compact, long, short);
    let mut wanted: Vec<(Mark, RichText)> = Vec::new();
    if show.paper && finite(&data.paper) {
        wanted.push((
            Mark::Dashed(pal.paper),
            t("paper's asymptotic formula η²w*", "paper η²w*"),
        ));
    }
    if show.loaded && finite(&data.loaded) {
        wanted.push((
            Mark::Line(pal.loaded),
            t("loaded-equilibrium linearisation η²w*", "loaded η²w*").subscript("loaded"),
        ));
    }
    if show.full && has_value {
        wanted.push((
            Mark::Line(pal.full),
            t("full nonlinear model ⟨w⟩", "full model ⟨w⟩"),
        ));
    }
    if show.full {
        wanted.extend(hopping_legend(pen, data, compact));
    }
    if show.full && lost_without_motion_anywhere(data) {
        wanted.push((
            Mark::Block(pal.lost),
            t("full model: contact lost (the bot hops)", "contact lost"),
        ));
    }
    if show.full && has(FullSample::ForceBalanceSingular) {
        wanted.push((
            Mark::Block(pal.paper),
            t(
                "full model: force balance singular (beyond the model)",
                "singular force",
            ),
        ));
    }
    if show.full && has(FullSample::Failed) {
        wanted.push((
            Mark::Cross(pal.lost),
            t("full model: not converged (no value)", "not converged"),
        ));
    }
    wanted.extend(super::pinned::legend_entries(pen, &data.pinned));
    if !data.x_gaps.is_empty() {
        wanted.push((
            Mark::Block(pal.text),
            t("no valid bot there (see below)", "no valid bot"),
        ));
    }
    if show.full && !data.x.is_frequency() && !data.full_crossings_hz.is_empty() {
        wanted.push((
            Mark::Nothing,
            RichText::plain(format!("○ ⟨w⟩ = 0: sign change in {}", data.x.symbol)),
        ));
    }
    if data.full.len() < data.full_total {
        let pct = 100 * data.full.len() / data.full_total.max(1);
        wanted.push((
            Mark::Nothing,
            RichText::plain(format!("full model: computing… {pct}%")),
        ));
    }
    wanted
}

/// The caption (for exports) as key entries without marks.
fn caption_items<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    caption: Option<&str>,
) -> Result<Vec<KeyItem>, ChartError> {
    match caption {
        Some(c) => super::layout::caption_key_items(area, pen, c),
        None => Ok(Vec::new()),
    }
}

/// The labels that need a place in the plot: the inversion frequencies, the current
/// frequency (or an arrow to it at the edge), the experimental bands; the full model's
/// crossing too ([`inversion_marks`]).
fn placeables<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    data: &ChartData,
) -> Result<Vec<Placeable>, ChartError> {
    let pal = &pen.pal;
    let (f0, f1) = (data.f_min_hz, data.f_max_hz);
    let mut out = Vec::new();
    let mut add = |text: RichText, colour: RGBColor, kind: PlaceKind, key_mark: Mark| {
        measure(area, pen, text, 13.0, colour).map(|text| {
            out.push(Placeable {
                text,
                kind,
                key_mark,
            })
        })
    };
    let x = data.x;
    for (text, colour, kind, mark) in inversion_marks(pen, data) {
        add(text, colour, kind, mark)?;
    }
    let fc = data.f_current_hz;
    let label = format!("{} = {}", x.symbol, x.value_text(fc));
    if fc >= f0 && fc <= f1 {
        add(
            RichText::plain(label),
            pal.current,
            PlaceKind::BesideLine(fc),
            Mark::Line(pal.current),
        )?;
    } else if fc.is_finite() {
        let right = fc > f1;
        let text = if right {
            format!("{label} →")
        } else {
            format!("← {label}")
        };
        add(
            RichText::plain(text),
            pal.current,
            PlaceKind::AtEdge(right),
            Mark::Nothing,
        )?;
    }
    for (from, to, label) in &data.bands {
        let (a, b) = (from.max(f0), to.min(f1));
        if b <= a {
            continue;
        }
        let colour = band_colour(pen, label);
        add(
            RichText::plain(label.to_string()),
            colour,
            PlaceKind::InBand(a, b),
            Mark::Block(colour),
        )?;
    }
    Ok(out)
}

/// The inversion frequencies' labels, each beside its line: the paper's and the loaded
/// formula's f_inv, and the full model's own first crossing (its ring on the zero line,
/// on a frequency axis), inside the range.
fn inversion_marks(pen: &Pen, data: &ChartData) -> Vec<(RichText, RGBColor, PlaceKind, Mark)> {
    let pal = &pen.pal;
    let x = data.x;
    let inside = |f: f64| f > data.f_min_hz && f < data.f_max_hz;
    // f with "inv" as a real subscript, as on the page; data-labels read "finv (paper) = …".
    let mut out: Vec<(RichText, RGBColor, PlaceKind, Mark)> = [
        (data.f_inv_hz, pal.paper, "inv", " (paper)"),
        (data.f_inv_loaded_hz, pal.loaded, "inv, loaded", ""),
    ]
    .into_iter()
    .filter(|(f, ..)| inside(*f))
    .map(|(f, colour, sub, after)| {
        (
            RichText::plain("f")
                .subscript(sub)
                .then(format!("{after} = {}", x.value_text(f))),
            colour,
            PlaceKind::BesideLine(f),
            Mark::Dashed(colour),
        )
    })
    .collect();
    // The full model's crossing, named like the other two: the inversion frequency a user
    // reads off the full model.
    if let Some(&f) = data
        .full_crossings_hz
        .iter()
        .find(|&&f| x.is_frequency() && inside(f))
    {
        out.push((
            RichText::plain("f")
                .subscript("inv")
                .then(format!(" (full model) = {}", x.value_text(f))),
            pal.full,
            PlaceKind::BesideLine(f),
            Mark::Nothing,
        ));
    }
    out
}

/// The colour of an experimental band: forward or backward.
fn band_colour(pen: &Pen, label: &str) -> RGBColor {
    if label.contains("forward") {
        pen.pal.band_forward
    } else {
        pen.pal.band_backward
    }
}

/// Lay out the chart: legend on top, the stack of marker labels under it, the key of
/// overflowing labels and the caption at the bottom, the axes in between (their texts
/// recorded first), then each placeable label in the first free spot.
fn plan_chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    input: &PlanInput,
    placement: &Placement,
) -> Result<Plan, ChartError> {
    let (w, h) = area.dim_in_pixel();
    let (w, h) = (w as f64, h as f64);
    let legend = legend_strip(input.legend.to_vec(), w, pen);
    let (bottom_key, bottom_h) = bottom_strip(pen, input, &placement.overflow, (w, h));
    let stack_step = stack_step(pen, input.placeables, &placement.stacked);
    let stack_h = stack_step * placement.stacked.len() as f64;
    let outer = Rect {
        x0: 0.0,
        y0: legend.bottom + stack_h,
        x1: w,
        y1: h - bottom_h,
    };
    let axes = chart_axes(area, pen, input.data, input.y_range, outer)?;
    let mut labels = Labels::new((w as u32, h as u32), pen);
    let axis_texts = axes.text_boxes(pen, &outer);
    axes.record_texts(&axis_texts, &mut labels);
    mark_marker_lines(&mut labels, pen, &axes, input.data);
    let mut plan = Plan {
        axes,
        legend: legend.key,
        bottom_key,
        axis_texts,
        placed: Vec::new(),
        leaders: Vec::new(),
        missed: Vec::new(),
        labels,
    };
    let stack = Stack {
        strip: Rect::at(0.0, legend.bottom, w, stack_h),
        rows: placement.stacked.len(),
        step: stack_step,
        plot_top: plan.axes.plot.y0,
    };
    for (i, p) in input.placeables.iter().enumerate() {
        if placement.overflow.contains(&i) {
            continue;
        }
        if placement.stacked.contains(&i) {
            plan.stack(p, i, &stack, pen);
        } else {
            plan.place(p, i, pen);
        }
    }
    Ok(plan)
}

impl Plan {
    /// Place placeable `i` in the plot (its first free candidate), or note it as missed.
    fn place(&mut self, p: &Placeable, i: usize, pen: &Pen) {
        let (candidates, within) = candidates_for(p, &self.axes, pen);
        match self.labels.place(&p.text.text.text(), candidates, &within) {
            Some(r) => self.placed.push((p.text.clone(), r)),
            None => self.missed.push(i),
        }
    }

    /// Place the marker label `i` in `stack` with a leader to its line, or note it as missed.
    fn stack(&mut self, p: &Placeable, i: usize, stack: &Stack, pen: &Pen) {
        let PlaceKind::BesideLine(f) = p.kind else {
            self.missed.push(i);
            return;
        };
        match stack.place(&mut self.labels, pen, &p.text, self.axes.x.px(f)) {
            Some((r, leader)) => {
                self.placed.push((p.text.clone(), r));
                self.leaders.push((p.text.text.text(), leader));
            }
            None => self.missed.push(i),
        }
    }
}

/// The height of one row of the stack: the tallest stacked label and a spacing of 3 CSS px.
fn stack_step(pen: &Pen, placeables: &[Placeable], stacked: &[usize]) -> f64 {
    let tallest = stacked
        .iter()
        .filter_map(|i| placeables.get(*i))
        .fold(0.0_f64, |h, p| h.max(p.text.h));
    tallest + pen.px_f(3.0)
}

/// The key under a `w` x `h` chart: the `overflow` labels' entries, then the caption; with
/// the height it takes from the bottom (device px, 0 when empty).
fn bottom_strip(
    pen: &Pen,
    input: &PlanInput,
    overflow: &[usize],
    (w, h): (f64, f64),
) -> (Key, f64) {
    let pad = pen.px_f(8.0);
    let mut items: Vec<KeyItem> = overflow
        .iter()
        .filter_map(|i| input.placeables.get(*i))
        .map(|p| KeyItem {
            mark: p.key_mark,
            label: p.text.clone(),
        })
        .collect();
    items.extend(input.caption.iter().cloned());
    let probe = flow_key(items.clone(), pad, w - pad, 0.0, pen);
    let height = if probe.height > 0.0 {
        probe.height + pad
    } else {
        0.0
    };
    let key = flow_key(items, pad, w - pad, h - pad * 0.5 - probe.height, pen);
    (key, height)
}

/// The chart's axes in `outer`: frequency across, mean velocity up (`y_range`), titled
/// with a unit prefix or power of ten when numbers get long.
fn chart_axes<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    data: &ChartData,
    (y_min, y_max): (f64, f64),
    outer: Rect,
) -> Result<Axes, ChartError> {
    let units = data.units;
    let y_titles = move |e: AxisExponent| velocity_titles(units, e);
    let quantity = data.x;
    let x_titles = move |e: AxisExponent| quantity.titles(e);
    let x = AxisSpec::labelled(data.f_min_hz, data.f_max_hz, &x_titles);
    let y = AxisSpec::labelled(y_min, y_max, &y_titles);
    Axes::layout(area, pen, outer, &x, &y, LEGEND_TEXT_PX)
}

/// Record the marker lines (f_inv, f_inv,loaded, the current f, where inside the chart)
/// as obstacles no text may cross.
fn mark_marker_lines(labels: &mut Labels, pen: &Pen, axes: &Axes, data: &ChartData) {
    let half = pen.px_f(2.0);
    let plot = axes.plot;
    for f in [data.f_inv_hz, data.f_inv_loaded_hz, data.f_current_hz] {
        if f >= data.f_min_hz && f <= data.f_max_hz {
            let x = axes.x.px(f);
            labels.obstacle(Rect {
                x0: x - half,
                y0: plot.y0,
                x1: x + half,
                y1: plot.y1,
            });
        }
    }
    mark_crossing_rings(labels, pen, axes, data);
}

/// Record the full model's crossing rings on the zero line (drawn by
/// `Frame::crossing_rings`) as obstacles: no text may cover them either.
fn mark_crossing_rings(labels: &mut Labels, pen: &Pen, axes: &Axes, data: &ChartData) {
    let ring = pen.px_f(6.0);
    let (zero, plot) = (axes.y.px(0.0), axes.plot);
    if !(zero >= plot.y0 && zero <= plot.y1) {
        return;
    }
    for &f in &data.full_crossings_hz {
        if f > data.f_min_hz && f < data.f_max_hz {
            let x = axes.x.px(f);
            labels.obstacle(Rect {
                x0: x - ring,
                y0: zero - ring,
                x1: x + ring,
                y1: zero + ring,
            });
        }
    }
}

/// The candidate boxes for `p` in the plot of `axes`, in order of preference, and the
/// rectangle it must stay in.
fn candidates_for(p: &Placeable, axes: &Axes, pen: &Pen) -> (Vec<Rect>, Rect) {
    let plot = axes.plot;
    let (tw, th) = (p.text.w, p.text.h);
    let gap = pen.px_f(5.0);
    let inner = Rect {
        x0: plot.x0 + pen.px_f(2.0),
        y0: plot.y0 + pen.px_f(3.0),
        x1: plot.x1 - pen.px_f(2.0),
        y1: plot.y1 - pen.px_f(3.0),
    };
    let step = th + pen.px_f(3.0);
    match p.kind {
        PlaceKind::BesideLine(f) => {
            let x = axes.x.px(f);
            let r = rows(inner.y0, inner.y0 + 3.0 * step, step);
            (beside_line(x, gap, tw, th, &r), inner)
        }
        PlaceKind::InBand(a, b) => {
            let (xa, xb) = (axes.x.px(a), axes.x.px(b));
            let band = Rect {
                x0: xa.max(inner.x0),
                y0: inner.y0,
                x1: xb.min(inner.x1),
                y1: inner.y1,
            };
            let mut c = Vec::new();
            for k in 0..2 {
                let y = inner.y1 - th - k as f64 * step;
                c.push(Rect::at(band.x0 + gap, y, tw, th));
                c.push(Rect::at(band.x1 - gap - tw, y, tw, th));
            }
            (c, band)
        }
        PlaceKind::AtEdge(right) => {
            let x = if right { inner.x1 - tw } else { inner.x0 };
            let c = (0..3)
                .map(|k| Rect::at(x, inner.y1 - th - k as f64 * step, tw, th))
                .collect();
            (c, inner)
        }
    }
}

/// The velocity axis's titles, longest first, for the power of ten `e` taken out of the
/// ticks: a unit prefix for mm/s, "×10ⁿ" for the normalised w.
fn velocity_titles(units: Units, e: AxisExponent) -> Vec<String> {
    match units {
        Units::MmPerS => {
            let unit = match e.0 {
                0 => "mm/s".to_string(),
                -3 => "µm/s".to_string(),
                -6 => "nm/s".to_string(),
                3 => "m/s".to_string(),
                6 => "km/s".to_string(),
                _ => format!("{} mm/s", e.times_ten()),
            };
            vec![
                format!("mean speed ({unit})"),
                format!("speed ({unit})"),
                unit,
            ]
        }
        Units::Normalised => {
            let suffix = if e.0 == 0 {
                String::new()
            } else {
                format!(" ({})", e.times_ten())
            };
            vec![
                format!("{}{suffix}", units.axis_title()),
                format!("mean velocity ⟨w⟩{suffix}"),
                format!("⟨w⟩{suffix}"),
            ]
        }
    }
}

/// Most ranges of not-converged points a note lists one by one (more are summed up as
/// their number and the range they lie in).
const MAX_SPANS_LISTED: usize = 4;

/// Sentences on the gaps of the curves: where the full model is still being solved again,
/// did not converge or lost contact, and why; where the paper's curve leaves the velocity
/// axis `y_range`; a current frequency outside the chart.
fn gap_notes(data: &ChartData, show: &ModelsShown, y_range: (f64, f64)) -> Vec<String> {
    let x = data.x;
    let (points, at) = if x.is_frequency() {
        ("frequencies", String::new())
    } else {
        ("values", format!("{} = ", x.symbol))
    };
    let mut notes = axis_notes(data, show);
    if show.full {
        notes.extend(unsolved_notes(data, points, &at));
        notes.extend(lost_and_singular_notes(data, &at));
    }
    notes.extend(paper_note(data, show, &at, y_range));
    notes.extend(validity_note(data, show, &at, y_range));
    let fc = data.f_current_hz;
    if fc < data.f_min_hz || fc > data.f_max_hz {
        notes.push(format!(
            "The current {} = {} is outside the chart's {} (arrow at the {} edge).",
            x.symbol,
            x.value_text(fc),
            if x.is_frequency() {
                format!(
                    "{}–{} Hz",
                    crate::format::chart_number(data.f_min_hz, 3),
                    crate::format::chart_number(data.f_max_hz, 3)
                )
            } else {
                x.span_text(data.f_min_hz, data.f_max_hz)
            },
            if fc > data.f_max_hz { "right" } else { "left" }
        ));
    }
    notes
}

/// The notes on the full model's points still being solved again and those not converged
/// (`points` names them: "frequencies" or "values"; `at` is "" or "k = " and the like).
fn unsolved_notes(data: &ChartData, points: &str, at: &str) -> Vec<String> {
    let format_span = |a: f64, b: f64| data.x.span_text(a, b);
    let mut notes = Vec::new();
    let pending = (data.full.iter())
        .filter(|(_, s)| *s == FullSample::Pending)
        .count();
    if pending > 0 {
        notes.push(format!(
            "Solving the full model again at {pending} of {} {points}, where the quick \
             first pass did not converge; the curve is drawn through them meanwhile.",
            data.full.len()
        ));
    }
    let failed = failed_spans(&data.full);
    if !failed.is_empty() {
        let count: usize = failed.iter().map(|s| s.2).sum();
        let wher = match (failed.first(), failed.last()) {
            (Some(first), Some(last)) if failed.len() > MAX_SPANS_LISTED => format!(
                "{} ranges between {}",
                failed.len(),
                format_span(first.0, last.1)
            ),
            _ => failed
                .iter()
                .map(|(a, b, _)| format_span(*a, *b))
                .collect::<Vec<_>>()
                .join(", "),
        };
        notes.push(format!(
            "The full model did not converge at {count} of {} {points} ({at}{wher}, marked ×): \
             its search for the steady motion did not settle there, usually because the bot \
             is close to hopping off, so no value is shown (details: Newton's method found \
             no periodic orbit within its effort budget).",
            data.full.len()
        ));
    }
    notes
}

/// `spans` of the horizontal axis as the notes write them: "7.131–16.386 Hz, 20–21 Hz".
fn spans_text(data: &ChartData, spans: &[(f64, f64)]) -> String {
    (spans.iter())
        .map(|(a, b)| data.x.span_text(*a, *b))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The notes on where the bot loses contact and where the force balance is singular (`at`
/// is "" or "k = " and the like).
fn lost_and_singular_notes(data: &ChartData, at: &str) -> Vec<String> {
    let mut notes = Vec::new();
    let lost = lost_spans(&data.full);
    if !lost.is_empty() && super::hopping::moves_anywhere(&data.hopping) {
        notes.push(super::hopping::lost_note(at, &spans_text(data, &lost)));
    } else if !lost.is_empty() {
        let wher = spans_text(data, &lost);
        notes.push(format!(
            "The bot loses contact at {at}{wher} (shaded): it would hop off the shaker (the \
             ground would have to pull on the bristles to keep them down), so the contact \
             model does not apply and no value is shown."
        ));
    }
    let singular = singular_spans(&data.full);
    if !singular.is_empty() {
        let wher = spans_text(data, &singular);
        notes.push(format!(
            "At {at}{wher} (shaded) the friction law asks for an unbounded force while the \
             bot is still in contact (details: its force balance at the bristle tips is \
             singular): the model has no answer there, so no value is shown."
        ));
    }
    notes
}

/// The note on the paper's curve when it leaves the scale ([`PAPER_SCALE_LIMIT`]): where,
/// and how far it goes; `at` is "" or "k = " and the like.
/// `y_range` is the chart's velocity axis ([`y_range`]), which holds the paper's curve
/// whole unless it is left off the scale.
fn paper_note(
    data: &ChartData,
    show: &ModelsShown,
    at: &str,
    y_range: (f64, f64),
) -> Option<String> {
    if !show.paper {
        return None;
    }
    let (spans, farthest) = paper_off_scale(data, y_range)?;
    let wher = spans_text(data, &spans);
    Some(format!(
        "The paper's asymptotic formula leaves the scale at {at}{wher} (clipped; it reaches \
         {}{}): at this amplitude it is far outside its small-η validity, so the scale follows \
         the other curves.",
        crate::format::chart_significant(farthest, 3, 6),
        data.units.suffix()
    ))
}

/// How far the faint parts of the small-shaking curves (`curves`: the paper's, the loaded
/// one; empty when not shown) reach beyond the velocity axis `y_range`, as the end of
/// [`validity_note`]'s sentence ("" when they stay on it); `leave` is "it leaves" or "they
/// leave".
fn off_scale_reach(
    data: &ChartData,
    y_range: (f64, f64),
    invalid: &[(f64, f64)],
    [paper, loaded]: [&[(f64, f64)]; 2],
    leave: &str,
) -> String {
    let off = |c: &[(f64, f64)]| {
        super::validity::faint_values(c, invalid)
            .filter(|v| *v < y_range.0 || *v > y_range.1)
            .max_by(|a, b| a.abs().total_cmp(&b.abs()))
    };
    match (off(paper), off(loaded)) {
        (None, None) => String::new(),
        (p, l) => {
            let value = |v: f64| {
                format!(
                    "{}{}",
                    crate::format::chart_significant(v, 3, 6),
                    data.units.suffix()
                )
            };
            let parts: Vec<String> = [(p, "the paper's formula"), (l, "the loaded one")]
                .into_iter()
                .filter_map(|(v, name)| v.map(|v| format!("{name} reaches {}", value(v))))
                .collect();
            format!("; cut where {leave} the scale ({})", parts.join(", "))
        }
    }
}

/// The note on the small-shaking curves where they do not apply (drawn faint,
/// [`super::validity`]): why, where, and how far they reach off the scale; None when no
/// point of a curve shown is outside its validity. `at` is "" or "k = " and the like.
fn validity_note(
    data: &ChartData,
    show: &ModelsShown,
    at: &str,
    y_range: (f64, f64),
) -> Option<String> {
    let invalid = outside_validity(data);
    let none: &[(f64, f64)] = &[];
    let paper = if show.paper { &data.paper[..] } else { none };
    let loaded = if show.loaded { &data.loaded[..] } else { none };
    let faint = |c: &[(f64, f64)]| super::validity::faint_values(c, &invalid).next().is_some();
    let (paper_faint, loaded_faint) = (faint(paper), faint(loaded));
    let (names, they, leave) = match (paper_faint, loaded_faint) {
        (true, true) => (
            "The paper's formula and the loaded linearisation assume",
            "they are",
            "they leave",
        ),
        (true, false) => ("The paper's formula assumes", "it is", "it leaves"),
        (false, true) => ("The loaded linearisation assumes", "it is", "it leaves"),
        (false, false) => return None,
    };
    let whole_axis = |spans: &[(f64, f64)]| {
        let step = 1e-9 * (data.f_max_hz - data.f_min_hz).abs();
        matches!(spans, [(a, b)] if *a <= data.f_min_hz + step && *b >= data.f_max_hz - step)
    };
    let mut wher = Vec::new();
    if whole_axis(&data.strong_shaking) {
        wher.push("everywhere here, the shaking being that strong (η ≥ 1)".to_string());
    } else if !data.strong_shaking.is_empty() {
        wher.push(format!(
            "at {at}{} (η ≥ 1)",
            spans_text(data, &data.strong_shaking)
        ));
    }
    let lost: Vec<(f64, f64)> = (lost_spans(&data.full).into_iter())
        .chain(singular_spans(&data.full))
        .collect();
    if !lost.is_empty() && !whole_axis(&data.strong_shaking) {
        wher.push(format!(
            "where the bot leaves the ground or the model has no answer ({at}{})",
            spans_text(data, &lost)
        ));
    }
    let reach = off_scale_reach(data, y_range, &invalid, [paper, loaded], leave);
    Some(format!(
        "{names} gentle shaking (η below 1) and bristles that stay on the ground, so \
         {they} drawn faint {}, and the scale follows the full model{reach}.",
        wher.join(" and ")
    ))
}

/// Against another parameter than f: what the chart holds fixed and what its rings are,
/// and the values without a valid bot with the reason (none for the frequency axis).
fn axis_notes(data: &ChartData, show: &ModelsShown) -> Vec<String> {
    let x = data.x;
    let mut notes = Vec::new();
    if x.is_frequency() {
        return notes;
    }
    if data.pins_hidden > 0 {
        let (n, them) = match data.pins_hidden {
            1 => ("The pinned design is".to_string(), "it is"),
            n => (format!("The {n} pinned designs are"), "they are"),
        };
        notes.push(format!(
            "{n} compared against the shaker frequency: {them} drawn when the chart is \
             against f again."
        ));
    }
    for (a, b, why) in &data.x_gaps {
        notes.push(format!(
            "No valid bot at {} = {} (shaded grey): {why}.",
            x.symbol,
            x.span_text(*a, *b)
        ));
    }
    if show.full && !data.full_crossings_hz.is_empty() {
        let at = data
            .full_crossings_hz
            .iter()
            .map(|v| x.value_text(*v))
            .collect::<Vec<_>>()
            .join(", ");
        notes.push(format!(
            "The full model's ⟨w⟩ changes sign in {} at about {at} (rings, between two \
             computed points): crossings in {}, not inversion frequencies.",
            x.symbol, x.symbol
        ));
    }
    notes
}

/// The plot's data coordinates on the canvas.
struct Frame<'a> {
    axes: &'a Axes,
    f_min: f64,
    f_max: f64,
}

impl Frame<'_> {
    /// Everything but the texts, back to front: the paper's experimental bands, the
    /// contact-lost shading, the grid and zero line, the inversion-frequency markers, the
    /// models shown, the current frequency.
    fn draw_data<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        pen: &Pen,
        data: &ChartData,
        show: &ModelsShown,
    ) -> Result<(), ChartError> {
        self.bands(area, pen, &data.bands)?;
        let invalid: Vec<(f64, f64)> = data.x_gaps.iter().map(|g| (g.0, g.1)).collect();
        self.shade(area, pen, &invalid, pen.pal.text.mix(0.10))?;
        if show.full {
            self.shade(area, pen, &shaded_lost_spans(data), pen.pal.lost.mix(0.18))?;
            self.shade(
                area,
                pen,
                &singular_spans(&data.full),
                pen.pal.paper.mix(0.18),
            )?;
        }
        self.axes.draw_grid(area, pen)?;
        self.zero_line(area, pen)?;
        self.inversion_lines(area, pen, data)?;
        let px = |f: f64, v: f64| self.px(f, v);
        super::pinned::draw_pinned(area, pen, &data.pinned, (self.f_min, self.f_max), &px)?;
        let invalid = outside_validity(data);
        let shown = [
            (show.paper, &data.paper, pen.pal.paper, true),
            (show.loaded, &data.loaded, pen.pal.loaded, false),
        ];
        for (_, points, colour, dashed) in shown.into_iter().filter(|c| c.0) {
            for (valid, run) in super::validity::runs(points, &invalid) {
                let colour = if valid {
                    colour
                } else {
                    super::validity::dimmed(colour, pen.pal.background)
                };
                self.clipped_curve(area, pen, &run, colour, dashed)?;
            }
        }
        if show.full {
            self.full_model(area, pen, &data.full)?;
            let lost: Vec<(f64, bool)> = (data.full.iter())
                .map(|(x, s)| (*x, *s == FullSample::ContactLost))
                .collect();
            super::hopping::draw_hopping(area, pen, &lost, &data.hopping, &px)?;
            let range = (self.f_min, self.f_max);
            super::branches::draw_branches(area, pen, &data.branches, range, &px)?;
            self.crossing_rings(area, pen, &data.full_crossings_hz)?;
        }
        self.current_frequency(area, pen, data.f_current_hz)
    }

    /// A data point in device px.
    fn px(&self, f: f64, v: f64) -> (i32, i32) {
        (
            self.axes.x.px(f).round() as i32,
            self.axes.y.px(v).round() as i32,
        )
    }

    /// A full-height rectangle between frequencies `a` and `b` (clipped to the plot).
    fn span_rect(&self, a: f64, b: f64) -> Option<[(i32, i32); 2]> {
        let (a, b) = (a.max(self.f_min), b.min(self.f_max));
        if b <= a {
            return None;
        }
        let p = self.axes.plot;
        Some([
            (self.axes.x.px(a).round() as i32, p.y0.round() as i32),
            (self.axes.x.px(b).round() as i32, p.y1.round() as i32),
        ])
    }

    /// Shade each span of `spans` in `colour`.
    fn shade<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        _pen: &Pen,
        spans: &[(f64, f64)],
        colour: RGBAColor,
    ) -> Result<(), ChartError> {
        for (a, b) in spans {
            if let Some(r) = self.span_rect(*a, *b) {
                area.draw(&Rectangle::new(r, colour.filled()))?;
            }
        }
        Ok(())
    }

    /// The paper's experimental finding, as shaded bands behind everything else.
    fn bands<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        pen: &Pen,
        bands: &[(f64, f64, &'static str)],
    ) -> Result<(), ChartError> {
        for (from, to, label) in bands {
            if let Some(r) = self.span_rect(*from, *to) {
                area.draw(&Rectangle::new(
                    r,
                    band_colour(pen, label).mix(0.10).filled(),
                ))?;
            }
        }
        Ok(())
    }

    /// The line of zero mean velocity, where the drift changes direction.
    fn zero_line<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        pen: &Pen,
    ) -> Result<(), ChartError> {
        area.draw(&PathElement::new(
            vec![self.px(self.f_min, 0.0), self.px(self.f_max, 0.0)],
            pen.pal.text.mix(0.6).stroke_width(pen.hairline()),
        ))?;
        Ok(())
    }

    /// A dashed vertical line at `f` in `colour`.
    fn dashed_vertical<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        pen: &Pen,
        f: f64,
        colour: RGBColor,
    ) -> Result<(), ChartError> {
        let x = self.axes.x.px(f).round() as i32;
        let p = self.axes.plot;
        let (dash, space) = (pen.px(6.0).max(2), pen.px(4.0).max(2));
        let style = colour.stroke_width(pen.stroke(1.5).max(1));
        let mut y = p.y0.round() as i32;
        let bottom = p.y1.round() as i32;
        while y < bottom {
            area.draw(&PathElement::new(
                vec![(x, y), (x, (y + dash).min(bottom))],
                style,
            ))?;
            y += dash + space;
        }
        Ok(())
    }

    /// Dashed verticals at f_inv (paper) and f_inv,loaded.
    fn inversion_lines<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        pen: &Pen,
        data: &ChartData,
    ) -> Result<(), ChartError> {
        for (f, colour) in [
            (data.f_inv_hz, pen.pal.paper),
            (data.f_inv_loaded_hz, pen.pal.loaded),
        ] {
            if f > self.f_min && f < self.f_max {
                self.dashed_vertical(area, pen, f, colour)?;
            }
        }
        Ok(())
    }

    /// A curve through the finite points of `points`, broken at the others.
    fn curve<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        pen: &Pen,
        points: &[(f64, f64)],
        colour: RGBColor,
        width: f64,
    ) -> Result<(), ChartError> {
        let style = colour.stroke_width(pen.stroke(width).max(1));
        for run in points.split(|p| !p.1.is_finite()) {
            if run.len() > 1 {
                area.draw(&PathElement::new(
                    run.iter().map(|&(f, v)| self.px(f, v)).collect::<Vec<_>>(),
                    style,
                ))?;
            }
        }
        Ok(())
    }

    /// A small-shaking curve cut at the plot's top and bottom edges: dashed along its length
    /// (7 CSS px on, 4 off) for the paper's formula, solid 2 CSS px for the loaded
    /// linearisation.
    fn clipped_curve<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        pen: &Pen,
        points: &[(f64, f64)],
        colour: RGBColor,
        dashed: bool,
    ) -> Result<(), ChartError> {
        let pts: Vec<(f64, f64)> = points
            .iter()
            .filter(|p| p.1.is_finite())
            .map(|&(f, v)| (self.axes.x.px(f), self.axes.y.px(v)))
            .collect();
        let plot = self.axes.plot;
        let style = colour.stroke_width(pen.stroke(2.0).max(1));
        for run in super::dashes::clip_to_rows(&pts, plot.y0.min(plot.y1), plot.y0.max(plot.y1)) {
            let run: Vec<(i32, i32)> = (run.iter())
                .map(|&(x, y)| (x.round() as i32, y.round() as i32))
                .collect();
            if dashed {
                dashed_polyline(area, pen, &run, colour, 7.0)?;
            } else if run.len() > 1 {
                area.draw(&PathElement::new(run, style))?;
            }
        }
        Ok(())
    }

    /// The full model: runs of valid samples as lines, isolated ones as dots, and a cross
    /// on the zero line at each frequency that did not converge.
    fn full_model<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        pen: &Pen,
        full: &[(f64, FullSample)],
    ) -> Result<(), ChartError> {
        let colour = pen.pal.full;
        for seg in full_segments(full) {
            if seg.len() == 1 {
                area.draw(&Circle::new(
                    self.px(seg[0].0, seg[0].1),
                    pen.px(2.5),
                    colour.filled(),
                ))?;
            } else if seg.len() > 1 {
                self.curve(area, pen, &seg, colour, 2.5)?;
            }
        }
        for (f, s) in full {
            if *s == FullSample::Failed {
                let (x, y) = self.px(*f, 0.0);
                draw_cross(area, pen, (x as f64, y as f64), pen.pal.lost)?;
            }
        }
        Ok(())
    }

    /// A ring on the zero line at each of the full model's crossings inside the range.
    fn crossing_rings<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        pen: &Pen,
        crossings_hz: &[f64],
    ) -> Result<(), ChartError> {
        for &f in crossings_hz
            .iter()
            .filter(|&&f| f > self.f_min && f < self.f_max)
        {
            let at = self.px(f, 0.0);
            area.draw(&Circle::new(at, pen.px(4.5), pen.pal.background.filled()))?;
            let ring = pen.pal.full.stroke_width(pen.stroke(2.0).max(1));
            area.draw(&Circle::new(at, pen.px(4.5), ring))?;
        }
        Ok(())
    }

    /// A vertical at the current frequency `fc` or, outside the range, an arrow at the edge.
    fn current_frequency<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        pen: &Pen,
        fc: f64,
    ) -> Result<(), ChartError> {
        let colour = pen.pal.current;
        let p = self.axes.plot;
        if fc >= self.f_min && fc <= self.f_max {
            let x = self.axes.x.px(fc).round() as i32;
            area.draw(&PathElement::new(
                vec![(x, p.y0 as i32), (x, p.y1 as i32)],
                colour.stroke_width(pen.stroke(2.0).max(1)),
            ))?;
            return Ok(());
        }
        if !fc.is_finite() {
            return Ok(());
        }
        // An arrow on the frequency axis pointing out of the plot, toward fc.
        let right = fc > self.f_max;
        let y = p.y1 - pen.px_f(1.0);
        let (tip, dir) = if right { (p.x1, -1.0) } else { (p.x0, 1.0) };
        let (len, half) = (pen.px_f(10.0), pen.px_f(6.0));
        area.draw(&Polygon::new(
            vec![
                (tip.round() as i32, (y - half).round() as i32),
                (
                    (tip + dir * len).round() as i32,
                    (y - 2.0 * half).round() as i32,
                ),
                ((tip + dir * len).round() as i32, y.round() as i32),
            ],
            colour.filled(),
        ))?;
        Ok(())
    }
}

/// The full model's valid samples as runs, broken wherever there is no valid value.
fn full_segments(full: &[(f64, FullSample)]) -> Vec<Vec<(f64, f64)>> {
    let mut segments: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for (f, sample) in full {
        match sample {
            FullSample::Value(v) if v.is_finite() => {
                if let Some(seg) = segments.last_mut() {
                    seg.push((*f, *v));
                }
            }
            // Drawn through: its value is still to come.
            FullSample::Pending => {}
            _ => {
                if segments.last().is_some_and(|seg| !seg.is_empty()) {
                    segments.push(Vec::new());
                }
            }
        }
    }
    segments
}
