//! How hard may you shake: the largest eta that keeps contact against frequency, from the
//! loaded linearisation (dense) and the full model (computed progressively), with the
//! current drive eta(f) for comparison.

use super::axes::{frequency_titles, Axes, AxisSpec};
use super::dashes::dashed_polyline;
use super::layout::{
    beside_line, draw_cross, draw_diamond, draw_key, draw_measured, draw_up_arrow, measure, rows,
    LabelBox, Labels, Mark, Rect, RichText,
};
use super::legend::{legend_items, legend_strip, wording, LEGEND_TEXT_PX};
use super::ticks::AxisExponent;
use super::{ChartError, ChartStyle, Pen};
use crate::orbit::contact_limit::LimitKind;
use plotters::coord::Shift;
use plotters::prelude::*;
use serde::Serialize;

/// The largest eta the contact search tries; a frequency where contact holds up to it has
/// no limit on the chart ("beyond").
pub const ETA_SEARCH_MAX: f64 = 5.0;

/// Everything the contact-limit chart shows.
#[derive(Debug, Clone)]
pub struct ContactLimitData {
    /// Left end of the frequency axis (Hz).
    pub f_min_hz: f64,
    /// Right end of the frequency axis (Hz).
    pub f_max_hz: f64,
    /// (f, 1/|N|) of the loaded linearisation.
    pub linear: Vec<(f64, f64)>,
    /// (f, eta_max) of the full model; None where contact holds up to eta = 5.
    pub full: Vec<(f64, Option<f64>)>,
    /// Which boundary each limit of `full` is, entry by entry (None where it has none);
    /// a limit without an entry here is contact loss.
    pub full_kinds: Vec<Option<LimitKind>>,
    /// Frequencies of the full model's search that gave no limit (Hz, in order): the
    /// search ran out of its budget there, or failed with a named reason; drawn as gaps
    /// with a cross under the plot.
    pub not_computed: Vec<f64>,
    /// Number of full-model frequencies once the search is complete.
    pub full_total: usize,
    /// (f, eta) of the current drive (flat for fixed eta, rising as f² for fixed A).
    pub drive: Vec<(f64, f64)>,
    /// The shaker frequency currently selected (Hz).
    pub f_current_hz: f64,
}

/// The full model's contact limit at the current frequency, from the frequencies
/// computed so far.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EtaMaxAtCurrent {
    /// The largest eta that keeps contact, if known.
    pub value: Option<f64>,
    /// How it was found: "computed" (at this very frequency), "interpolated" (linearly
    /// between the two computed neighbours `from_hz`, `to_hz`), "beyond" (contact holds up
    /// to eta = 5 there), "not-computed" (the search gave no limit at f or at the
    /// neighbour next to it: `from_hz`/`to_hz` say which), "pending" (neighbours not
    /// computed yet) or "outside" (f is
    /// outside the chart's range).
    pub how: &'static str,
    /// Which boundary the value is: "contact_lost", "force_balance_singular", or "mixed"
    /// when interpolated between neighbours that end at different boundaries; None
    /// without a value.
    pub limit_kind: Option<&'static str>,
    /// The computed frequency below (Hz), when interpolated.
    pub from_hz: Option<f64>,
    /// The computed frequency above (Hz), when interpolated.
    pub to_hz: Option<f64>,
}

impl ContactLimitData {
    /// Whether every frequency of the full model's search is in (with a limit or not
    /// computed).
    pub fn is_complete(&self) -> bool {
        self.full.len() + self.not_computed.len() >= self.full_total
    }

    /// Whether `f` is one of the frequencies not computed (to 1e-9 relative).
    fn is_not_computed(&self, f: f64) -> bool {
        let tol = 1e-9 * f.abs().max(1.0);
        self.not_computed.iter().any(|g| (g - f).abs() <= tol)
    }

    /// The nearest frequency of the search below (`below`) or above `fc` that is not
    /// computed, when it is nearer than every computed one on that side.
    fn gap_next_to(&self, fc: f64, below: bool) -> Option<f64> {
        let side = |f: &f64| if below { *f < fc } else { *f > fc };
        let nearest = |fs: &mut dyn Iterator<Item = f64>| {
            fs.filter(side)
                .min_by(|a, b| (a - fc).abs().total_cmp(&(b - fc).abs()))
        };
        let gap = nearest(&mut self.not_computed.iter().copied())?;
        match nearest(&mut self.full.iter().map(|(f, _)| *f)) {
            Some(f) if (f - fc).abs() < (gap - fc).abs() => None,
            _ => Some(gap),
        }
    }

    /// Which boundary the `i`-th limit of `full` is (None where it has no limit).
    pub fn kind_at(&self, i: usize) -> Option<LimitKind> {
        self.full.get(i)?.1?;
        Some(
            self.full_kinds
                .get(i)
                .copied()
                .flatten()
                .unwrap_or(LimitKind::ContactLost),
        )
    }

    /// The full model's limit at the current frequency (see [`EtaMaxAtCurrent`]).
    pub fn eta_max_at_current(&self) -> EtaMaxAtCurrent {
        let fc = self.f_current_hz;
        let out = |value, how, from_hz, to_hz, kind: Option<&'static str>| EtaMaxAtCurrent {
            value,
            how,
            from_hz,
            to_hz,
            limit_kind: kind,
        };
        if !(fc >= self.f_min_hz && fc <= self.f_max_hz) {
            return out(None, "outside", None, None, None);
        }
        let tol = 1e-9 * fc.abs().max(1.0);
        let name = |i: usize| self.kind_at(i).map(LimitKind::as_str);
        if self.is_not_computed(fc) {
            return out(None, "not-computed", None, None, None);
        }
        let (gap_below, gap_above) = (self.gap_next_to(fc, true), self.gap_next_to(fc, false));
        if gap_below.is_some() || gap_above.is_some() {
            return out(None, "not-computed", gap_below, gap_above, None);
        }
        if let Some(i) = self.full.iter().position(|(f, _)| (f - fc).abs() <= tol) {
            return match self.full[i].1 {
                Some(v) => out(Some(v), "computed", None, None, name(i)),
                None => out(None, "beyond", None, None, None),
            };
        }
        let (Some(ia), Some(ib)) = (
            self.full.iter().rposition(|(f, _)| *f < fc),
            self.full.iter().position(|(f, _)| *f > fc),
        ) else {
            return out(None, "pending", None, None, None);
        };
        let ((fa, a), (fb, b)) = (self.full[ia], self.full[ib]);
        // Only neighbours that are next to each other on the search grid bracket fc.
        let grid = (self.f_max_hz - self.f_min_hz) / (self.full_total.max(2) - 1) as f64;
        if fb - fa > grid * 1.0001 {
            return out(None, "pending", None, None, None);
        }
        match (a, b) {
            (Some(a), Some(b)) => {
                let kind = if name(ia) == name(ib) {
                    name(ia)
                } else {
                    Some("mixed")
                };
                let value = a + (b - a) * (fc - fa) / (fb - fa);
                out(Some(value), "interpolated", Some(fa), Some(fb), kind)
            }
            (None, None) => out(None, "beyond", Some(fa), Some(fb), None),
            _ => out(None, "pending", Some(fa), Some(fb), None),
        }
    }

    /// The chart's curves as CSV: one row per frequency of the loaded limit, and the
    /// full model's limit at its own frequencies.
    pub fn to_csv(&self) -> String {
        let mut out = String::from(
            "# columns: f_hz [Hz], eta_max_loaded [1, loaded linearisation 1/|N|], \
             eta_max_full [1, full model; empty where not computed, 'beyond 5' where contact \
             holds up to eta = 5], eta_drive [1, the shaker's eta at f]\n",
        );
        if !self.is_complete() {
            out.push_str(&format!(
                "# partial: {} of {} full-model frequencies\n",
                self.full.len(),
                self.full_total
            ));
        }
        out.push_str("f_hz,eta_max_loaded,eta_max_full,eta_drive\n");
        let mut rows: Vec<(f64, String, String, String)> = Vec::new();
        for (i, (f, l)) in self.linear.iter().enumerate() {
            let drive = self
                .drive
                .get(i)
                .filter(|d| d.0 == *f)
                .map_or(String::new(), |d| d.1.to_string());
            rows.push((*f, l.to_string(), String::new(), drive));
        }
        for (f, v) in &self.full {
            let value = v.map_or("beyond 5".to_string(), |v| v.to_string());
            rows.push((*f, String::new(), value, String::new()));
        }
        rows.sort_by(|a, b| a.0.total_cmp(&b.0));
        for (f, l, v, d) in rows {
            out.push_str(&format!("{f},{l},{v},{d}\n"));
        }
        out
    }
}

/// What the drawn contact-limit chart reports.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContactDrawn {
    /// Every text drawn (CSS px).
    pub labels: Vec<LabelBox>,
    /// "computing" while the full model's search runs, then "ready".
    pub state: &'static str,
    /// The full model's limit at the current frequency.
    pub eta_max: EtaMaxAtCurrent,
    /// Frequencies of the search without a limit (over its budget), Hz.
    pub not_computed_hz: Vec<f64>,
}

/// Draw the contact-limit chart onto `area`, filling it: the two limits, the current
/// drive, the current frequency, a legend and, while the search runs, its progress.
pub fn draw_contact_limit<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    data: &ContactLimitData,
    style: &ChartStyle,
) -> Result<(), ChartError> {
    draw_contact_limit_labelled(area, data, style).map(|_| ())
}

/// A curve cut where it leaves the axis at `top`: the runs inside, and the frequencies
/// where it crosses the top edge.
fn clip_at_top(points: &[(f64, f64)], top: f64) -> (Vec<Vec<(f64, f64)>>, Vec<f64>) {
    let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    let mut crossings = Vec::new();
    let finite: Vec<(f64, f64)> = points
        .iter()
        .copied()
        .filter(|p| p.1.is_finite() || p.1 == f64::INFINITY)
        .collect();
    for (i, &(f, v)) in finite.iter().enumerate() {
        if i > 0 {
            let (fp, vp) = finite[i - 1];
            if (vp <= top) != (v <= top) {
                let fx = if v.is_finite() && vp.is_finite() {
                    fp + (f - fp) * (top - vp) / (v - vp)
                } else if v > top {
                    f
                } else {
                    fp
                };
                crossings.push(fx);
                if let Some(run) = runs.last_mut() {
                    run.push((fx, top));
                }
                if v > top {
                    runs.push(Vec::new());
                }
            }
        }
        if v <= top {
            if let Some(run) = runs.last_mut() {
                run.push((f, v));
            }
        }
    }
    runs.retain(|r| r.len() > 1);
    (runs, crossings)
}

/// The full model's limits of `data` (f, eta_max) in runs that no frequency of the search's
/// grid without a result (a point not computed) interrupts: no line is drawn across such a
/// gap. Frequencies where contact holds up to eta = 5 (no limit) do not interrupt a run.
fn runs_between_gaps(data: &ContactLimitData) -> Vec<Vec<(f64, f64)>> {
    let step = (data.f_max_hz - data.f_min_hz) / (data.full_total.max(2) - 1) as f64;
    let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    let mut last_f: Option<f64> = None;
    for &(f, v) in &data.full {
        if last_f.is_some_and(|fp| f - fp > step * 1.0001) {
            runs.push(Vec::new());
        }
        last_f = Some(f);
        if let (Some(v), Some(run)) = (v, runs.last_mut()) {
            run.push((f, v));
        }
    }
    runs
}

/// Each of `runs` cut where it leaves the axis at `top` ([`clip_at_top`]), together.
fn clip_runs_at_top(runs: &[Vec<(f64, f64)>], top: f64) -> (Vec<Vec<(f64, f64)>>, Vec<f64>) {
    let (mut inside, mut crossings) = (Vec::new(), Vec::new());
    for run in runs {
        let (i, c) = clip_at_top(run, top);
        inside.extend(i);
        crossings.extend(c);
    }
    (inside, crossings)
}

/// The chart's curves cut where they leave the eta axis at `top`.
struct ContactCurves {
    /// Top of the eta axis.
    top: f64,
    /// The loaded limit's runs inside the axis, and where it leaves it (Hz).
    linear: (Vec<Vec<(f64, f64)>>, Vec<f64>),
    /// The full model's computed limits (f, eta_max).
    full_points: Vec<(f64, f64)>,
    /// Which of `full_points` are where the force balance becomes singular (the others
    /// are where contact is lost).
    singular: Vec<bool>,
    /// The full model's runs inside the axis (interrupted where a point was not
    /// computed), and where they leave it (Hz).
    full: (Vec<Vec<(f64, f64)>>, Vec<f64>),
    /// Frequencies where the full model keeps contact above the axis (Hz).
    beyond: Vec<f64>,
    /// The current drive's runs inside the axis, and where it leaves it (Hz).
    drive: (Vec<Vec<(f64, f64)>>, Vec<f64>),
    /// Frequencies of the search without a limit (Hz): a cross under the plot.
    not_computed: Vec<f64>,
}

impl ContactCurves {
    /// The curves of `data`, cut at the top of its eta axis.
    fn new(data: &ContactLimitData) -> Self {
        let top = eta_axis_top(data);
        let limits = data.full.iter().enumerate();
        let (full_points, singular): (Vec<(f64, f64)>, Vec<bool>) = limits
            .filter_map(|(i, &(f, v))| {
                let kind = data.kind_at(i);
                v.map(|v| ((f, v), kind == Some(LimitKind::ForceBalanceSingular)))
            })
            .unzip();
        let beyond = data
            .full
            .iter()
            .filter(|(_, v)| v.is_none_or(|v| v > top))
            .map(|(f, _)| *f)
            .collect();
        ContactCurves {
            top,
            linear: clip_at_top(&data.linear, top),
            full: clip_runs_at_top(&runs_between_gaps(data), top),
            full_points,
            singular,
            beyond,
            drive: clip_at_top(&data.drive, top),
            not_computed: data.not_computed.clone(),
        }
    }

    /// The legend's entries, only for what is drawn, in the line styles of the curves;
    /// short on `narrow` canvases.
    fn legend(&self, data: &ContactLimitData, pen: &Pen, narrow: bool) -> Vec<(Mark, RichText)> {
        let pal = &pen.pal;
        let t = |long: &str, short: &str| wording(narrow, long, short);
        let mut items: Vec<(Mark, RichText)> = Vec::new();
        if !data.linear.is_empty() {
            items.push((
                Mark::Dashed(pal.loaded),
                t("loaded linearisation 1/|N|", "loaded 1/|N|"),
            ));
        }
        let singular = self.singular.iter().filter(|s| **s).count();
        if !self.full_points.is_empty() {
            let label = if singular == 0 || singular == self.singular.len() {
                RichText::plain("full model")
            } else {
                t(
                    "full model: contact lost (the bot hops)",
                    "full: contact lost",
                )
            };
            items.push((Mark::LineDots(pal.full), label));
        }
        if singular > 0 {
            items.push((
                Mark::Diamond(pal.paper),
                t(
                    "full model: force balance singular (n unbounded)",
                    "full: n unbounded",
                ),
            ));
        }
        items.push((
            Mark::Line(pal.current),
            t("your shaker's η at each f", "your η"),
        ));
        if !self.linear.1.is_empty() || !self.drive.1.is_empty() {
            items.push((
                Mark::UpArrow(pal.loaded),
                t("continues above the axis", "continues above"),
            ));
        }
        if !self.beyond.is_empty() || !self.full.1.is_empty() {
            let long =
                format!("full model: contact kept above the axis (η = {ETA_SEARCH_MAX} or more)");
            items.push((
                Mark::UpArrow(pal.full),
                t(&long, "full: contact kept above"),
            ));
        }
        if !data.not_computed.is_empty() {
            let n = data.not_computed.len();
            let long = format!(
                "full model: not computed at {n} of {} frequencies (over the search's budget)",
                data.full_total
            );
            let short = format!("not computed ({n})");
            items.push((Mark::Cross(pal.lost), t(&long, &short)));
        }
        if !data.is_complete() {
            items.push((
                Mark::Nothing,
                RichText::plain(format!(
                    "full model: {} of {} frequencies",
                    data.full.len() + data.not_computed.len(),
                    data.full_total
                )),
            ));
        }
        items
    }

    /// Draw the curves onto the plot of `axes`: the loaded limit dashed, the full model's
    /// runs and points, the drive, and an arrow under the top edge where a curve leaves it.
    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        pen: &Pen,
        axes: &Axes,
    ) -> Result<(), ChartError> {
        let pal = &pen.pal;
        let px = |f: f64, v: f64| (axes.x.px(f).round() as i32, axes.y.px(v).round() as i32);
        let path = |run: &Vec<(f64, f64)>| run.iter().map(|&(f, v)| px(f, v)).collect::<Vec<_>>();
        for run in &self.linear.0 {
            dashed_polyline(area, pen, &path(run), pal.loaded, 6.0)?;
        }
        for run in &self.full.0 {
            let style = pal.full.stroke_width(pen.stroke(2.5).max(1));
            area.draw(&PathElement::new(path(run), style))?;
        }
        for (&(f, v), &singular) in self.full_points.iter().zip(&self.singular) {
            if v > self.top {
                continue;
            }
            if singular {
                let c = (axes.x.px(f), axes.y.px(v));
                draw_diamond(area, pen, c, pal.paper)?;
            } else {
                area.draw(&Circle::new(px(f, v), pen.px(2.8), pal.full.filled()))?;
            }
        }
        for run in &self.drive.0 {
            let style = pal.current.stroke_width(pen.stroke(2.0).max(1));
            area.draw(&PathElement::new(path(run), style))?;
        }
        let arrow_y = axes.plot.y0 + pen.px_f(7.0);
        for f in self.linear.1.iter().chain(&self.drive.1) {
            draw_up_arrow(area, pen, (axes.x.px(*f), arrow_y), pal.loaded)?;
        }
        for f in self.full.1.iter().chain(&self.beyond) {
            draw_up_arrow(area, pen, (axes.x.px(*f), arrow_y), pal.full)?;
        }
        let cross_y = axes.plot.y1 - pen.px_f(6.0);
        for f in &self.not_computed {
            draw_cross(area, pen, (axes.x.px(*f), cross_y), pal.lost)?;
        }
        Ok(())
    }
}

/// The axes of the contact-limit chart in `outer`: frequency across, eta from 0 to `top` up.
fn contact_axes<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    data: &ContactLimitData,
    top: f64,
    outer: Rect,
) -> Result<Axes, ChartError> {
    let y_titles = |e: AxisExponent| {
        let suffix = if e.0 == 0 {
            String::new()
        } else {
            format!(" ({})", e.times_ten())
        };
        vec![
            format!("largest η keeping contact{suffix}"),
            format!("largest η{suffix}"),
            format!("η{suffix}"),
        ]
    };
    let x = AxisSpec::labelled(data.f_min_hz, data.f_max_hz, &frequency_titles);
    let y = AxisSpec::labelled(0.0, top, &y_titles);
    Axes::layout(area, pen, outer, &x, &y, LEGEND_TEXT_PX)
}

/// The current frequency's marker on the plot of `axes`: a thin vertical line, which no
/// text may cross, and its label "f = … Hz" beside it.
struct CurrentMarker<'a> {
    /// The laid-out axes.
    axes: &'a Axes,
    /// The current frequency (Hz), inside the axis.
    fc: f64,
}

impl CurrentMarker<'_> {
    /// The line, recorded in `labels` as an obstacle.
    fn draw_line<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        pen: &Pen,
        labels: &mut Labels,
    ) -> Result<(), ChartError> {
        let (x, plot) = (self.axes.x.px(self.fc), self.axes.plot);
        area.draw(&PathElement::new(
            vec![
                (x.round() as i32, plot.y0 as i32),
                (x.round() as i32, plot.y1 as i32),
            ],
            pen.pal
                .current
                .mix(0.6)
                .stroke_width(pen.stroke(1.0).max(1)),
        ))?;
        labels.obstacle(Rect {
            x0: x - pen.px_f(1.5),
            y0: plot.y0,
            x1: x + pen.px_f(1.5),
            y1: plot.y1,
        });
        Ok(())
    }

    /// The label beside the line, in the first free row from the top; left out when no
    /// row is free.
    fn draw_label<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        pen: &Pen,
        labels: &mut Labels,
    ) -> Result<(), ChartError> {
        let text = RichText::plain(format!("f = {:.2} Hz", self.fc));
        let m = measure(area, pen, text, LEGEND_TEXT_PX, pen.pal.current)?;
        let plot = self.axes.plot;
        let inner = Rect {
            x0: plot.x0 + pen.px_f(2.0),
            y0: plot.y0 + pen.px_f(14.0),
            x1: plot.x1 - pen.px_f(2.0),
            y1: plot.y1 - pen.px_f(3.0),
        };
        let step = m.h + pen.px_f(3.0);
        let rows = rows(inner.y0, inner.y1 - m.h, step);
        let x = self.axes.x.px(self.fc);
        let candidates = beside_line(x, pen.px_f(5.0), m.w, m.h, &rows);
        if let Some(r) = labels.place(&m.text.text(), candidates, &inner) {
            draw_measured(area, pen, &m, &r)?;
        }
        Ok(())
    }
}

/// Draw as [`draw_contact_limit`] does; returns the text boxes, the state and the limit at
/// the current frequency.
pub fn draw_contact_limit_labelled<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    data: &ContactLimitData,
    style: &ChartStyle,
) -> Result<ContactDrawn, ChartError> {
    let size = area.dim_in_pixel();
    let pen = Pen::sized(style, size.0);
    area.fill(&pen.pal.background)?;
    let curves = ContactCurves::new(data);
    let narrow = (size.0 as f64) / pen.scale() < 560.0;
    let items = legend_items(area, &pen, curves.legend(data, &pen, narrow))?;
    let legend = legend_strip(items, size.0 as f64, &pen);
    let outer = Rect {
        x0: 0.0,
        y0: legend.bottom,
        x1: size.0 as f64,
        y1: size.1 as f64,
    };
    let axes = contact_axes(area, &pen, data, curves.top, outer)?;
    axes.draw_grid(area, &pen)?;
    curves.draw(area, &pen, &axes)?;
    let mut labels = Labels::new(size, &pen);
    let fc = data.f_current_hz;
    let current =
        (fc >= data.f_min_hz && fc <= data.f_max_hz).then_some(CurrentMarker { axes: &axes, fc });
    if let Some(c) = &current {
        c.draw_line(area, &pen, &mut labels)?;
    }
    axes.draw_labels(area, &pen, &mut labels, &outer)?;
    draw_key(area, &pen, &legend.key, &mut labels)?;
    if let Some(c) = &current {
        c.draw_label(area, &pen, &mut labels)?;
    }
    area.present()?;
    Ok(ContactDrawn {
        labels: labels.boxes(),
        state: if data.is_complete() {
            "ready"
        } else {
            "computing"
        },
        eta_max: data.eta_max_at_current(),
        not_computed_hz: data.not_computed.clone(),
    })
}

/// Top of the eta axis: 10% above the largest finite limit, that limit kept within 0.1-5.
fn eta_axis_top(data: &ContactLimitData) -> f64 {
    data.linear
        .iter()
        .map(|p| p.1)
        .chain(data.full.iter().filter_map(|p| p.1))
        .filter(|v| v.is_finite())
        .fold(0.0_f64, f64::max)
        .clamp(0.1, ETA_SEARCH_MAX)
        * 1.1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_curve_leaving_the_axis_is_cut_where_it_crosses() {
        let (runs, cross) = clip_at_top(&[(0.0, 1.0), (1.0, 3.0), (2.0, 1.0)], 2.0);
        assert_eq!(cross, vec![0.5, 1.5]);
        assert_eq!(runs.len(), 2);
        assert_eq!(runs[0], vec![(0.0, 1.0), (0.5, 2.0)]);
        assert_eq!(runs[1], vec![(1.5, 2.0), (2.0, 1.0)]);
    }

    /// A frequency of the search's grid without a result (a point not computed) cuts the
    /// full model's line; one where contact holds up to eta = 5 does not.
    #[test]
    fn a_point_not_computed_leaves_a_gap_in_the_full_model_line() {
        let data = ContactLimitData {
            f_min_hz: 0.0,
            f_max_hz: 5.0,
            linear: vec![],
            full: vec![
                (0.0, Some(1.0)),
                (1.0, Some(1.2)),
                (3.0, Some(1.4)),
                (4.0, None),
                (5.0, Some(1.5)),
            ],
            full_kinds: vec![],
            not_computed: Vec::new(),
            full_total: 6,
            drive: vec![],
            f_current_hz: 0.0,
        };
        let runs = runs_between_gaps(&data);
        assert_eq!(
            runs,
            vec![vec![(0.0, 1.0), (1.0, 1.2)], vec![(3.0, 1.4), (5.0, 1.5)]]
        );
        let (inside, crossings) = clip_runs_at_top(&runs, 1.45);
        assert_eq!(inside.len(), 2, "{inside:?}");
        assert_eq!(inside[0], vec![(0.0, 1.0), (1.0, 1.2)]);
        assert_eq!(crossings.len(), 1);
        assert!((crossings[0] - 4.0).abs() < 1e-12, "{crossings:?}");
    }

    #[test]
    fn eta_max_at_current_f_is_interpolated_between_computed_neighbours() {
        let mut data = ContactLimitData {
            f_min_hz: 0.0,
            f_max_hz: 3.0,
            linear: vec![],
            full: vec![(0.0, Some(1.0)), (1.0, Some(2.0))],
            full_kinds: vec![],
            not_computed: Vec::new(),
            full_total: 4,
            drive: vec![],
            f_current_hz: 0.25,
        };
        let e = data.eta_max_at_current();
        assert_eq!((e.value, e.how), (Some(1.25), "interpolated"));
        data.f_current_hz = 1.0;
        assert_eq!(data.eta_max_at_current().how, "computed");
        data.f_current_hz = 2.5;
        assert_eq!(data.eta_max_at_current().how, "pending");
        data.f_current_hz = 7.0;
        assert_eq!(data.eta_max_at_current().how, "outside");
        data.full.push((2.0, None));
        data.full.push((3.0, None));
        data.f_current_hz = 2.5;
        assert_eq!(data.eta_max_at_current().how, "beyond");
    }

    /// A search over its budget at a frequency: the curve counts as complete with it, and
    /// the current f there, or between it and a computed neighbour, has no value
    /// ("not-computed", naming the gap's side), while f between two computed neighbours
    /// is interpolated as before.
    #[test]
    fn a_frequency_not_computed_completes_the_curve_without_a_value() {
        let mut data = ContactLimitData {
            f_min_hz: 0.0,
            f_max_hz: 3.0,
            linear: vec![],
            full: vec![(0.0, Some(1.0)), (1.0, Some(2.0)), (3.0, Some(2.5))],
            full_kinds: vec![],
            not_computed: vec![2.0],
            full_total: 4,
            drive: vec![],
            f_current_hz: 2.0,
        };
        assert!(data.is_complete());
        let at = |d: &ContactLimitData| d.eta_max_at_current();
        assert_eq!((at(&data).value, at(&data).how), (None, "not-computed"));
        data.f_current_hz = 1.5;
        let e = at(&data);
        assert_eq!(
            (e.how, e.from_hz, e.to_hz),
            ("not-computed", None, Some(2.0))
        );
        data.f_current_hz = 2.5;
        let e = at(&data);
        assert_eq!(
            (e.how, e.from_hz, e.to_hz),
            ("not-computed", Some(2.0), None)
        );
        data.f_current_hz = 0.5;
        assert_eq!(
            (at(&data).value, at(&data).how),
            (Some(1.5), "interpolated")
        );
        data.not_computed.clear();
        assert!(!data.is_complete());
    }
}
