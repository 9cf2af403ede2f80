//! The travel view of the bot (a time-lapse seen through a stroboscope): the bot is drawn at
//! the same phase of every shaker period, as a strobe flashing at the shaker frequency shows
//! it, so the shaking stands still and only the drift remains; real time runs sped up by a
//! time-lapse factor chosen per bot so that the body visibly travels.
//!
//! The distance is exact: after n periods (T = 1/f) the body has moved n T `<v>`, with
//! `<v>` the full model's mean speed of its periodic orbit
//! ([`BotMotion::body_position_mm`]). Displacements are drawn at true size on a ruler in
//! mm; the body wraps around at the canvas edge. With a second ("compare with") frequency
//! the canvas has a second lane: the same bot at f2, at the same time-lapse factor.

use super::animation::{draw_bot, BotMotion, Stage, BODY_HEIGHT_MM, BODY_LENGTH_MM};
use super::layout::{
    draw_key, flow_key, measure, text_key_items, Key, KeyItem, LabelBox, Labels, Rect,
};
use super::layout::{draw_measured, RichText};
use super::{ChartError, ChartStyle, Pen};
use crate::format;
use crate::report::tracking::TrackingLane;
use glam::DVec2;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::collections::VecDeque;

/// On-screen speed of the faster lane's body the time-lapse factor aims at (CSS px per
/// wall-clock second); rounding the factor to 1, 2, 5 x 10^n keeps it within 22-55.
pub const TARGET_SCREEN_SPEED_PX_S: f64 = 35.0;
/// Past positions kept for the fading trail.
pub const TRAIL_LENGTH: usize = 14;
/// Wall-clock seconds between two positions of the trail.
pub const TRAIL_INTERVAL_S: f64 = 0.2;
/// Height of the scene above the shaker surface at rest, besides the bristles (mm): the
/// body and some air.
const ABOVE_BRISTLES_MM: f64 = BODY_HEIGHT_MM + 4.0;
/// Depth of the scene below the shaker surface: platform and base (mm).
const BELOW_SURFACE_MM: f64 = 13.0;
/// Thickness of the moving platform (mm), on which the ruler is drawn.
const PLATFORM_MM: f64 = 9.0;
/// The shortest stretch of track shown (mm): at least this much of the ruler is visible.
const MIN_TRACK_MM: f64 = 90.0;

/// Why a lane's bot does not travel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Standstill {
    /// The orbit would lose contact: the model does not apply.
    ContactLost,
    /// The paper's friction law asks for an unbounded force (its force balance at the
    /// bristle tips is singular, in contact or at a touchdown).
    ForceBalanceSingular,
    /// Under a friction limit the bristles wedge against the shaker (jamming).
    Jamming,
    /// The bristle would tip past horizontal: the body would reach the shaker.
    BristleReachesShaker,
    /// The full model's Newton iteration did not converge.
    NotConverged,
    /// The drive is outside the model's range at this frequency (e.g. the held A gives
    /// |eta| > 5).
    OutOfRange,
}

impl Standstill {
    /// What the lane says instead of a speed.
    pub fn explanation(self) -> &'static str {
        match self {
            Standstill::ContactLost => {
                "contact lost: the bot would hop off the shaker, so it is not moved"
            }
            Standstill::ForceBalanceSingular => {
                "the paper's friction law asks for an unbounded force here: the model has no \
                 answer, so the bot is not moved"
            }
            Standstill::Jamming => {
                "the bristles wedge against the shaker (jamming): the model has no motion, so \
                 the bot is not moved"
            }
            Standstill::BristleReachesShaker => {
                "the bristle would tip past horizontal (the body would reach the shaker), so \
                 the bot is not moved"
            }
            Standstill::NotConverged => {
                "the full model did not converge here, so the bot is not moved"
            }
            Standstill::OutOfRange => {
                "the shaking is outside the model's range here, so the bot is not moved"
            }
        }
    }
}

/// One shaker lane: the bot at one frequency, with the full model's mean speed there.
#[derive(Debug, Clone)]
pub struct Lane {
    /// The bot's motion at the lane's frequency (its geometry at the strobe phase).
    pub motion: BotMotion,
    /// The full model's mean speed `<v>` (mm/s, positive forward), or why there is none.
    pub speed_mm_s: Result<f64, Standstill>,
    /// The lane's name on the canvas, e.g. "f" or "f₂".
    pub name: &'static str,
    /// "Start from rest": the run from the loaded equilibrium at rest whose positions the
    /// lane shows instead of n T `<v>` (None: the bot is on its periodic orbit).
    pub from_rest: Option<TrackingLane>,
    /// Where the lane's odometer took over from the lane before it: zero at a restart of
    /// the view; after a change of f or f2 alone the odometer runs on from there.
    pub start: LaneStart,
}

/// The moment a lane took over its odometer: the clock's real time then (s), the time shown
/// then (s) and the distance travelled until then (mm).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LaneStart {
    /// The clock's real time when the lane started (s).
    pub clock_s: f64,
    /// The real time the view had shown until then (s).
    pub shown_s: f64,
    /// The distance travelled until then (mm).
    pub distance_mm: f64,
}

impl Lane {
    /// Whole shaker periods of this lane shown after `real_s` seconds of real time on the
    /// clock (the strobe's flashes since the lane started).
    pub fn periods(&self, real_s: f64) -> f64 {
        ((real_s - self.start.clock_s).max(0.0) * self.motion.freq_hz()).floor()
    }

    /// Real time of the frame shown after `real_s` seconds on the clock: the time shown
    /// when the lane started, then n T.
    pub fn shown_time_s(&self, real_s: f64) -> f64 {
        self.start.shown_s + self.periods(real_s) / self.motion.freq_hz()
    }

    /// Signed distance travelled after `real_s` seconds of real time on the clock (mm): the
    /// distance when the lane started, then n T `<v>` (nothing more when the lane has no
    /// valid orbit); from rest, the run's body position at n T (the transient, then the
    /// periodic orbit it settled on).
    pub fn distance_mm(&self, real_s: f64) -> f64 {
        let since = self.periods(real_s) / self.motion.freq_hz();
        self.start.distance_mm
            + match (&self.speed_mm_s, &self.from_rest) {
                (Ok(_), Some(run)) => run.body_position_mm(since).unwrap_or(0.0),
                (Ok(v), None) => since * v,
                (Err(_), _) => 0.0,
            }
    }

    /// The start a lane replacing this one takes at `real_s` on the clock: its odometer
    /// and time shown there.
    pub fn handover(&self, real_s: f64) -> LaneStart {
        LaneStart {
            clock_s: real_s,
            shown_s: self.shown_time_s(real_s),
            distance_mm: self.distance_mm(real_s),
        }
    }
}

/// The slowest and fastest on-screen speed (CSS px per wall-clock second) at which a
/// time-lapse factor kept from earlier settings still shows the faster body travel: below,
/// it would seem to stand still; above, it would cross a phone's screen in a few seconds.
/// Outside them the factor is chosen again ([`time_lapse_factor`]).
pub const KEPT_SCREEN_SPEED_PX_S: (f64, f64) = (8.0, 160.0);

/// The time-lapse factor to use for a body moving at `speed_mm_s` with `css_px_per_mm`,
/// given the factor `kept` from before (None: none yet) and whether the user chose it:
/// a chosen factor always stays; a kept one stays while its on-screen speed is within
/// [`KEPT_SCREEN_SPEED_PX_S`] (or nothing moves); otherwise [`time_lapse_factor`].
pub fn kept_time_lapse_factor(
    speed_mm_s: f64,
    css_px_per_mm: f64,
    kept: Option<f64>,
    chosen: bool,
) -> f64 {
    let screen = speed_mm_s.abs() * css_px_per_mm;
    match kept {
        Some(k) if chosen => k,
        Some(k) if !(screen > 0.0) || !screen.is_finite() => k,
        Some(k)
            if (KEPT_SCREEN_SPEED_PX_S.0..=KEPT_SCREEN_SPEED_PX_S.1).contains(&(screen * k)) =>
        {
            k
        }
        _ => time_lapse_factor(speed_mm_s, css_px_per_mm),
    }
}

/// The time-lapse factor (real seconds per wall-clock second) at which a body moving at
/// `speed_mm_s` crosses the screen at about [`TARGET_SCREEN_SPEED_PX_S`] with
/// `css_px_per_mm` CSS px per mm: rounded to 1, 2 or 5 times a power of ten; 1 when nothing
/// moves.
pub fn time_lapse_factor(speed_mm_s: f64, css_px_per_mm: f64) -> f64 {
    let screen = speed_mm_s.abs() * css_px_per_mm;
    if !(screen > 0.0) || !screen.is_finite() {
        return 1.0;
    }
    let raw = (TARGET_SCREEN_SPEED_PX_S / screen).clamp(1e-4, 1e12);
    let decade = 10f64.powf(raw.log10().floor());
    let mantissa = raw / decade;
    // Nearest of 1, 2, 5, 10 on a log scale.
    let nice = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .min_by(|a: &f64, b: &f64| {
            let da = (mantissa.ln() - a.ln()).abs();
            let db = (mantissa.ln() - b.ln()).abs();
            da.total_cmp(&db)
        })
        .unwrap_or(1.0);
    nice * decade
}

/// The clock of the travel view: real time shown so far and the trails of past positions.
#[derive(Debug, Clone, Default)]
pub struct TravelClock {
    /// Real (model) time since the view started (s).
    real_s: f64,
    /// Wall-clock time since the last trail position was taken (s).
    since_trail_s: f64,
    /// Past distances (mm) of each lane, oldest first.
    trails: [VecDeque<f64>; 2],
}

impl TravelClock {
    /// Real time since the view started (s), before the strobe's rounding to whole periods.
    pub fn real_s(&self) -> f64 {
        self.real_s
    }

    /// Let `wall_s` wall-clock seconds pass at `speedup` real seconds per wall-clock second,
    /// and take a trail position of each lane every [`TRAIL_INTERVAL_S`].
    pub fn advance(&mut self, wall_s: f64, speedup: f64, lanes: &[Lane]) {
        if !(wall_s > 0.0) || !wall_s.is_finite() || !(speedup > 0.0) {
            return;
        }
        self.real_s += wall_s * speedup;
        self.since_trail_s += wall_s;
        if self.since_trail_s >= TRAIL_INTERVAL_S {
            self.since_trail_s = 0.0;
            for (trail, lane) in self.trails.iter_mut().zip(lanes) {
                trail.push_back(lane.distance_mm(self.real_s));
                while trail.len() > TRAIL_LENGTH {
                    trail.pop_front();
                }
            }
        }
    }

    /// The past distances (mm) of lane `index`, oldest first.
    pub fn trail(&self, index: usize) -> Vec<f64> {
        self.trails
            .get(index)
            .map_or_else(Vec::new, |t| t.iter().copied().collect())
    }
}

/// What the travel view's text says besides each lane's odometer.
#[derive(Debug, Clone)]
pub struct TravelOverlay {
    /// Real seconds per wall-clock second.
    pub speedup: f64,
    /// Whether the view runs (otherwise "paused" is shown).
    pub playing: bool,
    /// How the factor came about, for the status line.
    pub kept: TimeLapseKept,
}

/// How the travel view's time-lapse factor came about ([`kept_time_lapse_factor`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TimeLapseKept {
    /// Chosen for the bots shown, and kept when the settings change.
    Kept,
    /// Chosen again for these settings: the factor before (it showed the faster body at
    /// less than 8 CSS px a second when `true`, more than 160 when `false`).
    ChangedFrom(f64, bool),
    /// Chosen by the user: kept whatever the settings.
    Chosen,
}

/// What a drawing of the travel view reports.
#[derive(Debug, Clone)]
pub struct TravelDrawn {
    /// Every text box (CSS px).
    pub labels: Vec<LabelBox>,
    /// Each lane's body as drawn (text "body"; CSS px, within the canvas's width): where
    /// the bot is, for checks that it is drawn clear of the text.
    pub bodies: Vec<LabelBox>,
    /// CSS px per mm of the lanes (what the time-lapse factor is chosen for).
    pub css_px_per_mm: f64,
}

/// How the lanes sit on the canvas (device px).
struct LaneLayout {
    /// Device px per mm, the same in every lane.
    px_per_mm: f64,
    /// For each lane: its header key (placed) and the row of its shaker surface at rest.
    lanes: Vec<(Key, f64, f64)>,
    /// The status line's key.
    status: Key,
}

/// Draw the travel view filling `area`: the status line (time-lapse factor), then for each
/// lane its odometer line, its shaker with a ruler in mm, the fading trail and the bot at
/// the strobe phase (wrapped around at the canvas edge). `clock` gives the time shown;
/// returns the text boxes and where each lane's body was drawn.
pub fn draw_travel_labelled<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    lanes: &[Lane],
    clock: &TravelClock,
    overlay: &TravelOverlay,
    style: &ChartStyle,
) -> Result<TravelDrawn, ChartError> {
    let pen = Pen::sized(style, area.dim_in_pixel().0);
    area.fill(&pen.pal.background)?;
    let layout = lay_out_lanes(area, &pen, lanes, clock, overlay)?;
    let mut labels = Labels::new(area.dim_in_pixel(), &pen);
    draw_key(area, &pen, &layout.status, &mut labels)?;
    let width = area.dim_in_pixel().0 as f64;
    let scale = pen.scale();
    let mut bodies = Vec::with_capacity(lanes.len());
    for (index, (lane, (header, rest_y, bottom))) in lanes.iter().zip(&layout.lanes).enumerate() {
        draw_key(area, &pen, header, &mut labels)?;
        let stage = Stage::lane(width, *rest_y, *bottom, layout.px_per_mm, style);
        let track_mm = width / layout.px_per_mm;
        draw_platform(area, &stage, track_mm, &mut labels)?;
        let start = 0.5 * track_mm;
        draw_trail(area, &stage, lane, &clock.trail(index), start, track_mm)?;
        bodies.push(draw_lane_bot(
            area,
            &stage,
            lane,
            start + lane.distance_mm(clock.real_s()),
            track_mm,
        )?);
    }
    area.present()?;
    Ok(TravelDrawn {
        labels: labels.boxes(),
        bodies,
        css_px_per_mm: layout.px_per_mm / scale,
    })
}

/// The status line at the top, the lanes' header lines and the scale in mm that lets
/// every lane's scene fit its share of the height.
fn lay_out_lanes<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    lanes: &[Lane],
    clock: &TravelClock,
    overlay: &TravelOverlay,
) -> Result<LaneLayout, ChartError> {
    let (w, h) = area.dim_in_pixel();
    let (w, h) = (w as f64, h as f64);
    let pad = pen.px_f(8.0);
    let gap = pen.px_f(4.0);
    let line = (pad, w - pad);
    let status_items = one_line_items(area, pen, &status_texts(overlay), pen.pal.text, line)?;
    let status = flow_key(status_items, pad, w - pad, pad, pen);
    let mut headers = Vec::with_capacity(lanes.len());
    for lane in lanes {
        let colour = match lane.speed_mm_s {
            Ok(_) => pen.pal.text,
            Err(_) => pen.pal.lost,
        };
        let texts = [lane_text(lane, clock, false), lane_text(lane, clock, true)];
        headers.push(one_line_items(area, pen, &texts, colour, line)?);
    }
    let probes: Vec<f64> = headers
        .iter()
        .map(|items| flow_key(items.clone(), pad, w - pad, 0.0, pen).height)
        .collect();
    let n = lanes.len().max(1) as f64;
    let text_h: f64 = probes.iter().map(|p| p + gap).sum();
    let scenes_h = (h - pad - status.height - gap - text_h - 0.5 * pad).max(n * pen.px_f(30.0));
    let scene_h = scenes_h / n;
    let tallest = lanes
        .iter()
        .map(|l| l.motion.bristle_height_mm())
        .fold(0.0, f64::max);
    let above_mm = tallest + ABOVE_BRISTLES_MM;
    let mut px_per_mm = (scene_h / (above_mm + BELOW_SURFACE_MM)).min(w / MIN_TRACK_MM);
    let below = |ppm: f64| (BELOW_SURFACE_MM * ppm).max(platform_px(pen, ppm) + pen.px_f(4.0));
    if below(px_per_mm) > BELOW_SURFACE_MM * px_per_mm {
        // The ruler needs a thicker platform than its 9 mm: the bot gets what is left.
        px_per_mm = ((scene_h - below(px_per_mm)) / above_mm).min(px_per_mm);
    }
    let px_per_mm = px_per_mm.max(0.05);
    let mut y = pad + status.height + gap;
    let mut placed = Vec::with_capacity(lanes.len());
    for (items, probe) in headers.into_iter().zip(probes) {
        let key = flow_key(items, pad, w - pad, y, pen);
        y += probe + gap;
        let bottom = y + scene_h;
        let rest_y = bottom - below(px_per_mm);
        placed.push((key, rest_y, bottom));
        y = bottom;
    }
    Ok(LaneLayout {
        px_per_mm,
        lanes: placed,
        status,
    })
}

/// The words of the first of `wordings` (longest first) that keeps to one line between
/// `x0` and `x1` (device px), as key items in `colour`, else of the last: on a phone or in a
/// small embed the status and lane lines keep to one line each, leaving the bot its room.
fn one_line_items<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pen: &Pen,
    wordings: &[String],
    colour: RGBColor,
    (x0, x1): (f64, f64),
) -> Result<Vec<KeyItem>, ChartError> {
    let mut items = Vec::new();
    for text in wordings {
        items = text_key_items(area, pen, text, colour)?;
        let key = flow_key(items.clone(), x0, x1, 0.0, pen);
        if key.entries.iter().all(|(_, _, label)| label.y0 <= 0.5) {
            break;
        }
    }
    Ok(items)
}

/// The status line in three wordings, longest first: the time-lapse factor and how it
/// came about, what the strobe shows, the ruler's unit, whether paused; then in short;
/// then the factor alone (with "paused").
fn status_texts(overlay: &TravelOverlay) -> [String; 3] {
    let named = |v: f64| {
        if v >= 1.0 {
            format!("time-lapse ×{}", format_factor(v))
        } else {
            format!("slowed ×{}", format_factor(1.0 / v))
        }
    };
    let factor = named(overlay.speedup);
    let (long, short) = match overlay.kept {
        TimeLapseKept::Kept => (
            format!("{factor}, kept when settings change"),
            format!("{factor}, kept"),
        ),
        TimeLapseKept::Chosen => (format!("{factor} (your choice)"), factor.clone()),
        TimeLapseKept::ChangedFrom(was, slow) => {
            let was = named(was).replace("time-lapse ", "");
            (
                format!(
                    "{factor} (at {was} this bot would {})",
                    if slow { "hardly move" } else { "race across" }
                ),
                format!(
                    "{factor} ({was} {})",
                    if slow { "hardly moved" } else { "raced" }
                ),
            )
        }
    };
    let paused = if overlay.playing { "" } else { "  ·  paused" };
    [
        format!("{long}  ·  one image per shaker period (strobe)  ·  ruler in mm{paused}"),
        format!("{short}  ·  one image per period{paused}"),
        format!("{short}{paused}"),
    ]
}

/// A time-lapse factor as text: a whole number with thin spaces between thousands, or
/// its significant digits when below 10.
fn format_factor(v: f64) -> String {
    if v < 10.0 {
        return format::chart_number(v, 1);
    }
    let digits = format!("{:.0}", v);
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i) % 3 == 0 {
            out.push('\u{2009}');
        }
        out.push(c);
    }
    out
}

/// A lane's header: its frequency, direction and speed, and the odometer (`narrow`: without
/// "of real time").
fn lane_text(lane: &Lane, clock: &TravelClock, narrow: bool) -> String {
    let f = format::chart_number(lane.motion.freq_hz(), 2);
    match lane.speed_mm_s {
        Ok(v) => {
            let (arrow, word) = if v >= 0.0 {
                ("→", "forward")
            } else {
                ("←", "backward")
            };
            let real = clock.real_s();
            format!(
                "{} = {f} Hz:  {arrow} {word} {} mm/s  ·  {} in {}{}",
                lane.name,
                significant(v.abs(), 3),
                distance_text(lane.distance_mm(real)),
                duration_text(lane.shown_time_s(real)),
                if narrow { "" } else { " of real time" },
            )
        }
        Err(why) => format!("{} = {f} Hz:  {}", lane.name, why.explanation()),
    }
}

/// `v` to `digits` significant digits, without trailing zeros ("0" when not finite).
fn significant(v: f64, digits: i32) -> String {
    if v == 0.0 || !v.is_finite() {
        return "0".to_string();
    }
    format::trimmed(v, format::significant_decimals(v, digits, 12))
}

/// A signed distance (mm or m) with a true minus sign.
fn distance_text(mm: f64) -> String {
    let sign = if mm < 0.0 { "−" } else { "" };
    let a = mm.abs();
    if a >= 1000.0 {
        format!("{sign}{} m", significant(a / 1000.0, 3))
    } else if a >= 10.0 {
        format!("{sign}{a:.0} mm")
    } else {
        format!("{sign}{a:.1} mm")
    }
}

/// A duration in s, min or h.
fn duration_text(s: f64) -> String {
    if s < 100.0 {
        format!("{s:.0} s")
    } else if s < 6000.0 {
        format!("{:.0} min", s / 60.0)
    } else {
        format!("{} h", significant(s / 3600.0, 3))
    }
}

/// Thickness of the platform (device px): [`PLATFORM_MM`], or more when the ruler's ticks
/// and numbers need it.
fn platform_px(pen: &Pen, px_per_mm: f64) -> f64 {
    let text = pen.font_px(RULER_TEXT_PX) * 1.2;
    (PLATFORM_MM * px_per_mm).max(2.0 * pen.px_f(RULER_TICK_PX) + text + pen.px_f(3.0))
}

/// Size of the ruler's numbers (CSS px, base size).
const RULER_TEXT_PX: f64 = 12.0;
/// Length of the ruler's short ticks (CSS px, base size); numbered ticks are twice as long.
const RULER_TICK_PX: f64 = 4.0;

/// The platform at the strobe phase (it stands still) across the canvas, its base, and
/// the ruler on it: ticks every 10 mm from the start, numbered where there is room.
fn draw_platform<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    stage: &Stage,
    track_mm: f64,
    labels: &mut Labels,
) -> Result<(), ChartError> {
    let w = stage.width.round() as i32;
    let surface = stage.rest_y.round() as i32;
    let platform_bottom = (stage.rest_y + platform_px(&stage.pen, stage.px_per_mm)).round() as i32;
    area.draw(&Rectangle::new(
        [(0, platform_bottom), (w, stage.bottom.round() as i32)],
        stage.pen.pal.grid.filled(),
    ))?;
    area.draw(&Rectangle::new(
        [(0, surface), (w, platform_bottom)],
        stage.platform_colour().filled(),
    ))?;
    let start = 0.5 * track_mm;
    let widest = measure(
        area,
        &stage.pen,
        RichText::plain(format!("−{:.0}", start)),
        RULER_TEXT_PX,
        stage.pen.pal.text,
    )?;
    let label_step = ruler_label_step(stage.px_per_mm, widest.w + stage.pen.px_f(14.0));
    let tick = stage.pen.px(RULER_TICK_PX).max(2);
    let ink = stage.pen.pal.text.stroke_width(stage.pen.hairline());
    let reach = (start / 10.0).floor() as i64;
    // From the start outwards, so that "0 mm" is placed first.
    let order = std::iter::once(0).chain((1..=reach).flat_map(|i| [-i, i]));
    for i in order {
        let mm = 10.0 * i as f64;
        let x = (stage.x_offset + (start + mm) * stage.px_per_mm).round() as i32;
        let numbered = (mm / label_step).fract().abs() < 1e-9;
        let len = if numbered { 2 * tick } else { tick };
        area.draw(&PathElement::new(
            vec![(x, surface), (x, surface + len)],
            ink,
        ))?;
        if numbered {
            draw_ruler_label(area, stage, mm, x as f64, surface + len, labels)?;
        }
    }
    Ok(())
}

/// Spacing of the ruler's numbers (mm) at `px_per_mm`: 10, 20, 50, 100, ... mm, the first
/// at least `room` device px apart.
fn ruler_label_step(px_per_mm: f64, room: f64) -> f64 {
    [
        10.0, 20.0, 50.0, 100.0, 200.0, 500.0, 1000.0, 2000.0, 5000.0,
    ]
    .into_iter()
    .find(|step| step * px_per_mm >= room)
    .unwrap_or(10_000.0)
}

/// One number of the ruler, centred under its tick at column `x`, below row `top`; left
/// out where it would not fit on the platform or inside the canvas.
fn draw_ruler_label<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    stage: &Stage,
    mm: f64,
    x: f64,
    top: i32,
    labels: &mut Labels,
) -> Result<(), ChartError> {
    let pen = &stage.pen;
    let text = if mm == 0.0 {
        "0 mm".to_string()
    } else if mm < 0.0 {
        format!("−{:.0}", -mm)
    } else {
        format!("{mm:.0}")
    };
    let m = measure(area, pen, RichText::plain(text.clone()), 12.0, pen.pal.text)?;
    let r = Rect::at(x - 0.5 * m.w, top as f64 + pen.px_f(1.0), m.w, m.h);
    let within = Rect::at(0.0, stage.rest_y, stage.width, stage.bottom - stage.rest_y);
    if labels.fits(&r, &within) {
        draw_measured(area, pen, &m, &r)?;
        labels.fixed(&text, r);
    }
    Ok(())
}

/// The fading trail: the body's marker at its past positions, the oldest faintest.
fn draw_trail<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    stage: &Stage,
    lane: &Lane,
    trail: &[f64],
    start_mm: f64,
    track_mm: f64,
) -> Result<(), ChartError> {
    if lane.speed_mm_s.is_err() {
        return Ok(());
    }
    let height = lane.motion.bristle_height_mm() + 0.65 * BODY_HEIGHT_MM;
    let r = (1.2 * stage.px_per_mm).max(2.0 * stage.pen.scale()) as i32;
    let n = trail.len().max(1) as f64;
    for (i, d) in trail.iter().enumerate() {
        let x = (start_mm + d).rem_euclid(track_mm);
        let c = stage.to_px(DVec2::new(x, height));
        let alpha = 0.08 + 0.5 * (i as f64 + 1.0) / n;
        area.draw(&Circle::new(
            c,
            r,
            stage.pen.pal.current.mix(alpha).filled(),
        ))?;
    }
    Ok(())
}

/// The lane's bot at the strobe phase with its body centred at `x_mm` along the track
/// (wrapped, with its copy at the other edge while it crosses), true size; grey when the
/// lane has no valid orbit. Returns the body's box as drawn: of the copy most on the canvas.
fn draw_lane_bot<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    stage: &Stage,
    lane: &Lane,
    x_mm: f64,
    track_mm: f64,
) -> Result<LabelBox, ChartError> {
    let scene = lane.motion.scene(0.0, 1.0);
    let x = x_mm.rem_euclid(track_mm);
    let colour = if lane.speed_mm_s.is_ok() {
        stage.pen.pal.loaded
    } else {
        stage.pen.pal.grid
    };
    let mut body = body_box(stage, x, scene.body_centre.y);
    for copy in [-track_mm, 0.0, track_mm] {
        let centre = x + copy;
        if centre + BODY_LENGTH_MM > 0.0 && centre - BODY_LENGTH_MM < track_mm {
            let shifted = scene.bot_shifted(centre - scene.body_centre.x);
            draw_bot(area, stage, &shifted, colour)?;
            let seen = body_box(stage, centre, scene.body_centre.y);
            if seen.w > body.w {
                body = seen;
            }
        }
    }
    Ok(body)
}

/// The box (CSS px, cut to the canvas's width) of a body centred at `x_mm` along the track
/// and `y_mm` above the shaker at rest.
fn body_box(stage: &Stage, x_mm: f64, y_mm: f64) -> LabelBox {
    let half = DVec2::new(0.5 * BODY_LENGTH_MM, 0.5 * BODY_HEIGHT_MM);
    let centre = DVec2::new(x_mm, y_mm);
    let (x0, y0) = stage.to_px(centre - half);
    let (x1, y1) = stage.to_px(centre + half);
    let (scale, width) = (stage.pen.scale(), stage.width);
    let left = (x0.min(x1) as f64).clamp(0.0, width);
    let right = (x0.max(x1) as f64).clamp(0.0, width);
    LabelBox {
        text: "body".to_string(),
        x: left / scale,
        y: y0.min(y1) as f64 / scale,
        w: (right - left) / scale,
        h: (y0 - y1).abs() as f64 / scale,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::groups::velocity_scale_mm_s;
    use crate::model::params::{Amplitude, BotParams, Drive};
    use crate::report::point::evaluate_point;

    fn lane_at(freq_hz: f64, eta: f64) -> (Lane, f64) {
        let bot = BotParams::default();
        let drive = Drive {
            freq_hz,
            amplitude: Amplitude::Eta(eta),
        };
        let (point, orbit) = evaluate_point(&bot, &drive, None).expect("valid point");
        let orbit = orbit.expect("the orbit stays in contact");
        let v = point.full.mean_velocity_mm_s.expect("a mean speed");
        let motion = BotMotion::new(
            &bot,
            freq_hz,
            point.amplitude_mm,
            Some(&orbit),
            velocity_scale_mm_s(&bot, freq_hz),
        );
        let lane = Lane {
            motion,
            speed_mm_s: Ok(v),
            name: "f",
            from_rest: None,
            start: LaneStart::default(),
        };
        (lane, v)
    }

    /// On a canvas of a small embed (368x96 CSS px, the ruler's numbers 12 px) the status
    /// and the lane's line each keep to one row, in their short wording, and the body is
    /// drawn below them inside the canvas; on a wide one the long wording is kept.
    #[test]
    fn a_narrow_travel_view_keeps_its_lines_to_one_row_and_the_body_in_view() {
        let (lane, _) = lane_at(21.0, 0.1);
        let overlay = TravelOverlay {
            speedup: 5000.0,
            playing: true,
            kept: TimeLapseKept::ChangedFrom(500.0, true),
        };
        let style = ChartStyle {
            scale: 1.0,
            dark: false,
            compact: false,
        };
        let draw = |w: u32, h: u32| {
            let mut svg = String::new();
            let area = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
            let lanes = [lane.clone()];
            draw_travel_labelled(&area, &lanes, &TravelClock::default(), &overlay, &style)
                .expect("drawn")
        };
        let narrow = draw(368, 96);
        let body = &narrow.bodies[0];
        let above: Vec<&LabelBox> = narrow
            .labels
            .iter()
            .filter(|l| l.y + l.h <= body.y)
            .collect();
        let mut rows: Vec<i64> = above.iter().map(|l| l.y.round() as i64).collect();
        rows.dedup();
        assert_eq!(rows.len(), 2, "status and lane rows: {above:?}");
        let text: Vec<&str> = above.iter().map(|l| l.text.as_str()).collect();
        assert!(!text.contains(&"(strobe)"), "the short status: {text:?}");
        assert!(body.h >= 6.0 && body.y + body.h <= 96.0, "{body:?}");
        let wide = draw(1200, 200);
        assert!(wide.labels.iter().any(|l| l.text == "(strobe)"));
    }

    /// A lane that takes over at a change of f runs its odometer on: the distance and the
    /// time shown are continuous at the handover (to the strobe's rounding, under one
    /// period of either lane), then grow at the new lane's own `<v>`.
    #[test]
    fn a_lane_taking_over_runs_the_odometer_on_at_its_own_speed() {
        let (slow, v7) = lane_at(7.0, 0.2);
        let (mut fast, v21) = lane_at(21.0, 0.3);
        let at = 12.34;
        fast.start = slow.handover(at);
        let period = (1.0 / 7.0_f64).max(1.0 / 21.0);
        assert!((fast.shown_time_s(at) - slow.shown_time_s(at)).abs() <= period);
        assert_eq!(fast.distance_mm(at), slow.distance_mm(at));
        // Whole periods of the new lane later: exactly n T <v> more.
        let n = 420.0;
        let later = at + n / 21.0 + 1e-9;
        let gained = fast.distance_mm(later) - fast.distance_mm(at);
        assert!(
            (gained - n / 21.0 * v21).abs() <= 1e-9 * v21.abs() * n,
            "{gained} mm after {n} periods at <v> = {v21} mm/s"
        );
        assert!(v7 * v21 < 0.0, "the two lanes drive apart: {v7}, {v21}");
    }

    /// A kept factor stays while it shows the faster body at 8-160 CSS px a second, is
    /// chosen again outside, and a factor the user chose stays whatever the speed.
    #[test]
    fn a_kept_time_lapse_factor_stays_while_the_body_visibly_travels() {
        let px_per_mm = 5.0;
        // 1 mm/s at x10: 50 px/s, kept.
        assert_eq!(
            kept_time_lapse_factor(1.0, px_per_mm, Some(10.0), false),
            10.0
        );
        // 0.1 mm/s at x10: 5 px/s, too slow: chosen again (x100: 50 px/s).
        assert_eq!(
            kept_time_lapse_factor(0.1, px_per_mm, Some(10.0), false),
            time_lapse_factor(0.1, px_per_mm)
        );
        // 10 mm/s at x10: 500 px/s, too fast: chosen again (slowed x2: 25 px/s).
        assert_eq!(
            kept_time_lapse_factor(10.0, px_per_mm, Some(10.0), false),
            0.5
        );
        // Chosen by the user: kept.
        assert_eq!(
            kept_time_lapse_factor(10.0, px_per_mm, Some(10.0), true),
            10.0
        );
        // Nothing moves: kept; none yet: chosen.
        assert_eq!(
            kept_time_lapse_factor(0.0, px_per_mm, Some(10.0), false),
            10.0
        );
        assert_eq!(
            kept_time_lapse_factor(1.0, px_per_mm, None, false),
            time_lapse_factor(1.0, px_per_mm)
        );
    }

    #[test]
    fn the_strobe_distance_after_n_periods_is_n_t_mean_v_of_the_orbit() {
        for (f, eta) in [(7.0, 0.2), (21.0, 0.3), (12.0, 0.15)] {
            let (lane, v) = lane_at(f, eta);
            let period = 1.0 / f;
            for n in [1u32, 7, 100, 12_345] {
                let n_f = n as f64;
                // The body's own position from the orbit (eps L chi (<w> Omega t + W)) at the
                // strobe's flashes t = 0 and t = n T.
                let moved =
                    lane.motion.body_position_mm(n_f * period) - lane.motion.body_position_mm(0.0);
                let closed_form = n_f * period * v;
                assert!(
                    (moved - closed_form).abs() <= 1e-9 * closed_form.abs().max(1e-12),
                    "f = {f}, n = {n}: orbit {moved} mm, n T <v> = {closed_form} mm"
                );
                // The view's odometer a little after the n-th flash shows the same.
                let real = (n_f + 0.25) * period;
                assert_eq!(lane.periods(real), n_f);
                let shown = lane.distance_mm(real);
                assert!(
                    (shown - closed_form).abs() <= 1e-12 * closed_form.abs(),
                    "f = {f}, n = {n}: odometer {shown} mm, n T <v> = {closed_form} mm"
                );
            }
        }
    }

    /// "Start from rest" in the travel view: the odometer at the n-th flash is the run's own
    /// body position at n T (the RK4 transient of report::tracking), which starts at 0 and,
    /// once the run has settled, advances by T `<v>` per period like the periodic orbit.
    #[test]
    fn from_rest_the_odometer_follows_the_run_and_settles_on_n_t_mean_v() {
        use crate::report::tracking::{tracking, LaneInput, TrackingStart};
        // Relative difference allowed between the settled run's drift per period and T <v>:
        // the run is RK4 at the tracking plot's step, whose drift matches <v> to ~1e-6
        // (tests/tracking.rs), so 1e-4 leaves room without hiding a wrong slope.
        const SETTLED_DRIFT: f64 = 1e-4;
        let bot = BotParams::default();
        let (freq_hz, eta) = (21.0, 0.3);
        let drive = Drive {
            freq_hz,
            amplitude: Amplitude::Eta(eta),
        };
        let (point, orbit) = evaluate_point(&bot, &drive, None).expect("valid point");
        let orbit = orbit.expect("the orbit stays in contact");
        let input = LaneInput {
            f_hz: freq_hz,
            orbit: Some(&orbit),
            status: point.full.status,
        };
        let run = tracking(&bot, &[input], TrackingStart::FromRest);
        let run_lane = run.lanes[0].clone().expect("a run from rest");
        let (mut lane, v) = lane_at(freq_hz, eta);
        lane.from_rest = Some(run_lane.clone());
        let period = 1.0 / freq_hz;
        assert_eq!(
            lane.distance_mm(0.5 * period),
            0.0,
            "at rest when switched on"
        );
        for n in [1.0, 3.0, 10.0] {
            let expected = run_lane.body_position_mm(n * period).expect("position");
            assert_eq!(lane.distance_mm((n + 0.25) * period), expected);
        }
        let settled = run_lane.settle_time_s.expect("the run settles") / period;
        let n0 = settled.ceil() + 50.0;
        let per_period =
            lane.distance_mm((n0 + 100.25) * period) - lane.distance_mm((n0 + 0.25) * period);
        let closed_form = 100.0 * period * v;
        assert!(
            (per_period - closed_form).abs() <= SETTLED_DRIFT * closed_form.abs(),
            "100 periods after settling: {per_period} mm, 100 T <v> = {closed_form} mm"
        );
    }

    #[test]
    fn the_clock_runs_at_the_time_lapse_factor_and_keeps_a_short_trail() {
        let (lane, v) = lane_at(21.0, 0.3);
        let mut clock = TravelClock::default();
        let lanes = [lane];
        for _ in 0..300 {
            clock.advance(1.0 / 60.0, 50.0, &lanes);
        }
        assert!((clock.real_s() - 250.0).abs() < 1e-9, "{}", clock.real_s());
        let d = lanes[0].distance_mm(clock.real_s());
        assert!((d / lanes[0].shown_time_s(clock.real_s()) - v).abs() <= 1e-12 * v.abs());
        assert_eq!(clock.trail(0).len(), TRAIL_LENGTH);
        assert!(clock.trail(1).is_empty());
        // Nothing happens for a zero, negative or NaN step.
        for dt in [0.0, -1.0, f64::NAN] {
            clock.advance(dt, 50.0, &lanes);
        }
        assert!((clock.real_s() - 250.0).abs() < 1e-9);
    }

    #[test]
    fn the_time_lapse_factor_puts_every_speed_at_20_to_60_px_per_second() {
        for speed in [1e-4, 0.0131, 0.128, 0.3, 0.91, 2.15, 7.7, 45.0, 900.0] {
            for px_per_mm in [2.4, 5.9, 12.0] {
                let factor = time_lapse_factor(speed, px_per_mm);
                let screen = speed * px_per_mm * factor;
                assert!(
                    (20.0..=60.0).contains(&screen),
                    "{speed} mm/s at {px_per_mm} px/mm: x{factor} gives {screen} px/s"
                );
                let mantissa = factor / 10f64.powf(factor.log10().floor());
                assert!(
                    [1.0, 2.0, 5.0].iter().any(|m| (mantissa - m).abs() < 1e-9),
                    "{factor} is 1, 2 or 5 x 10^n"
                );
            }
        }
        assert_eq!(time_lapse_factor(0.0, 5.0), 1.0);
        assert_eq!(time_lapse_factor(f64::NAN, 5.0), 1.0);
    }

    #[test]
    fn texts_read_as_numbers_people_use() {
        assert_eq!(format_factor(50.0), "50");
        assert_eq!(format_factor(20_000.0), "20\u{2009}000");
        assert_eq!(format_factor(2.0), "2");
        assert_eq!(distance_text(-3.21), "−3.2 mm");
        assert_eq!(distance_text(1234.0), "1.23 m");
        assert_eq!(duration_text(14.2), "14 s");
        assert_eq!(duration_text(720.0), "12 min");
        assert_eq!(significant(0.12812, 3), "0.128");
    }
}
