//! The animated bot on its shaker: geometry from the full model's periodic orbit (glam), drawn with plotters.
//!
//! Geometry (docs/MODEL.md, "Drawing geometry"), in the lab frame, x to the right, y up, mm:
//! the shaker surface is at A sin(Omega t); each bristle's tip P touches it and its
//! attachment point sits L cos(alpha + phi) above it and L sin(alpha + phi) behind the tip,
//! so the tips point to +x, the "forward" direction (positive w). The body's horizontal
//! position is X(t) = eps L chi (`<w>` Omega t + W(tau)) with W the periodic antiderivative
//! of w - `<w>`. Real motions are tiny, so every displacement (shaker, bristle swing about the
//! loaded angle, body oscillation and drift) is multiplied by one exaggeration factor, and
//! time runs slowed by a slow-motion factor; both are drawn on the canvas.

use super::layout::{
    draw_key, draw_measured, flow_key, measure, text_key_items, LabelBox, Labels, Rect, RichText,
};
use super::{ChartError, ChartStyle, Pen};
use crate::model::params::BotParams;
use crate::model::rhs::Model;
use crate::numerics::fourier::Series;
use crate::orbit::collocation::PeriodicOrbit;
use crate::orbit::hybrid::{attachment_height, HybridOrbit, Phase};
use glam::DVec2;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::f64::consts::{PI, TAU};

/// Body length of the paper's prototype (mm) (Sec. 3.1: 55 x 35 x 17 mm).
pub const BODY_LENGTH_MM: f64 = 55.0;
/// Body height of the paper's prototype (mm) (Sec. 3.1: 55 x 35 x 17 mm).
pub const BODY_HEIGHT_MM: f64 = 17.0;
/// Width of the visible track (mm); the bot wraps around at its ends.
pub const TRACK_MM: f64 = 150.0;
/// The height (mm, as drawn) of a hopping bot's highest flight in the slow-motion view.
pub const SHOWN_LIFT_MM: f64 = 4.0;

/// The full model's motion at one operating point, ready to be sampled at any time.
#[derive(Debug, Clone)]
pub struct BotMotion {
    /// Bristle free length L (mm).
    length_mm: f64,
    /// Unloaded inclination alpha (rad).
    alpha: f64,
    /// Loaded deflection phi_e (rad).
    phi_e: f64,
    /// eps = M g L sin(alpha) / k.
    epsilon: f64,
    /// Omega (rad/s).
    omega: f64,
    /// Shaker amplitude A (mm).
    amplitude_mm: f64,
    /// theta(tau), if the orbit stays in contact.
    theta: Option<Series>,
    /// Periodic antiderivative of w - `<w>`.
    w_integral: Option<Series>,
    /// The period mean `<w>` (0 when contact is lost).
    mean_w: f64,
    /// Mean speed (mm/s) (0 when contact is lost).
    pub mean_speed_mm_s: f64,
    /// Whether the orbit stays in contact (otherwise the bot is drawn at rest).
    pub contact: bool,
    /// Half the peak-to-peak swing of the bristle angle phi over a period (rad).
    pub bristle_swing: f64,
    /// The hybrid model's motion (hopping), when the bot leaves the shaker
    /// ([`BotMotion::with_hybrid`]).
    hybrid: Option<HybridPath>,
    /// The normal force n = N / (M g) and the tips' sliding speed over the orbit in contact
    /// ([`TipForces`]).
    tip_forces: Option<TipForces>,
}

/// What acts at the bristle tips over an orbit in contact, as functions of tau: the normal
/// force n(tau) = N / (M g) and the tips' sliding speed relative to the shaker, the slip
/// velocity u = w + p C of the force balance ([`crate::model::rhs::Local::u`], the paper's
/// dP/dt = dX/dt + dphi/dt L cos(alpha + phi) in its units), negative while the tips slide
/// backward (so friction pushes the body forward).
#[derive(Debug, Clone, PartialEq)]
struct TipForces {
    /// n(tau).
    normal: Series,
    /// The tips' slip velocity u(tau).
    sliding: Series,
}

impl TipForces {
    /// From the collocation orbit's samples at tau_i of theta, p = theta', w and n.
    fn of(orbit: &PeriodicOrbit) -> Self {
        let m = Model::new(&orbit.groups);
        let sliding: Vec<f64> = (0..orbit.w.len())
            .map(|i| m.local(orbit.theta[i], orbit.p[i], orbit.w[i]).u)
            .collect();
        TipForces {
            normal: Series::from_samples(&orbit.n),
            sliding: Series::from_samples(&sliding),
        }
    }
}

/// The normal force as drawn under each bristle tip in the slow view ([`Scene::tip_force`]):
/// an arrow [`NORMAL_ARROW_MM`] long per unit of n = N / (M g), its oscillation about 1
/// multiplied by the view's exaggeration like every displacement (at small eta N varies by
/// a few per cent), at most [`NORMAL_SHOWN_MAX`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TipForce {
    /// The n drawn: 1 + exaggeration (n - 1), within 0 and [`NORMAL_SHOWN_MAX`].
    pub normal_shown: f64,
    /// The tips' normalised sliding speed (negative: sliding backward).
    pub sliding: f64,
}

/// Millimetres of the normal-force arrow per unit of n = N / (M g): the arrow is drawn up
/// through the platform (9 mm thick) and the shaker's base under it, pushing on the tip; a
/// tick across it marks n = 1, the bot's weight.
pub const NORMAL_ARROW_MM: f64 = 7.0;

/// The narrowest canvas (CSS px) whose status line names the normal-force arrows.
pub const TIP_FORCE_NOTE_MIN_PX: f64 = 640.0;

/// The largest n an arrow shows (2.2 units: 15.4 mm, down into the shaker's base).
pub const NORMAL_SHOWN_MAX: f64 = 2.2;

/// The hybrid model's orbit sampled for drawing: over its whole period (m shaker periods),
/// the bristle angle, the bristle tips' height above the shaker (0 in contact) and the
/// drift (docs/MODEL.md, "Hopping: the hybrid model").
#[derive(Debug, Clone, PartialEq)]
pub struct HybridPath {
    /// tau = Omega t of each sample, from 0 to 2 pi m.
    tau: Vec<f64>,
    /// The bristle angle's deviation phi = eps theta from alpha (0 in flight).
    phi: Vec<f64>,
    /// Height of the bristle tips above the shaker (mm, 0 in contact).
    lift_mm: Vec<f64>,
    /// Integral of w - `<w>` from tau = 0 (the drift less its mean).
    w_integral: Vec<f64>,
    /// The orbit's period in tau, 2 pi m.
    period: f64,
    /// The flight intervals, (from, to) in tau within the period.
    flights: Vec<(f64, f64)>,
}

impl HybridPath {
    /// The path of the hybrid orbit `orbit` of a bot with bristles `length_mm` long; None
    /// when its trajectory cannot be integrated again.
    pub fn of(orbit: &HybridOrbit, length_mm: f64) -> Option<Self> {
        let samples = orbit.trajectory().ok()?;
        let m = &orbit.flow.model;
        let period = TAU * orbit.period_multiple.unwrap_or(1) as f64;
        let mut path = HybridPath {
            tau: Vec::with_capacity(samples.len()),
            phi: Vec::with_capacity(samples.len()),
            lift_mm: Vec::with_capacity(samples.len()),
            w_integral: Vec::with_capacity(samples.len()),
            period,
            flights: Vec::new(),
        };
        let (mut drift, mut last): (f64, Option<(f64, f64)>) = (0.0, None);
        let mut flight_from: Option<f64> = None;
        for s in &samples {
            if let Some((t0, w0)) = last {
                drift += 0.5 * (w0 + s.state[2]) * (s.tau - t0);
            }
            last = Some((s.tau, s.state[2]));
            let flying = s.phase == Phase::Flight;
            match (flying, flight_from) {
                (true, None) => flight_from = Some(s.tau),
                (false, Some(from)) => {
                    path.flights.push((from, s.tau));
                    flight_from = None;
                }
                _ => {}
            }
            let height = attachment_height(m, &s.state) * length_mm;
            let phi = if flying { 0.0 } else { m.epsilon * s.state[0] };
            path.tau.push(s.tau);
            path.phi.push(phi);
            path.lift_mm
                .push((height - length_mm * (m.alpha + phi).cos()).max(0.0));
            path.w_integral.push(drift - orbit.mean_w * s.tau);
        }
        if let Some(from) = flight_from {
            path.flights.push((from, period));
        }
        (path.tau.len() > 1).then_some(path)
    }

    /// The flight intervals (from, to) in tau within the orbit's period.
    pub fn flights(&self) -> &[(f64, f64)] {
        &self.flights
    }

    /// The orbit's period in tau (2 pi m).
    pub fn period(&self) -> f64 {
        self.period
    }

    /// (phi, lift (mm), W) at `tau` (any real: taken modulo the period), linearly
    /// interpolated between samples.
    pub fn at(&self, tau: f64) -> (f64, f64, f64) {
        let t = tau.rem_euclid(self.period);
        let i = self
            .tau
            .partition_point(|&x| x <= t)
            .clamp(1, self.tau.len() - 1);
        let (t0, t1) = (self.tau[i - 1], self.tau[i]);
        let u = if t1 > t0 {
            ((t - t0) / (t1 - t0)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let lerp = |v: &[f64]| v[i - 1] + u * (v[i] - v[i - 1]);
        (lerp(&self.phi), lerp(&self.lift_mm), lerp(&self.w_integral))
    }

    /// The largest height of the bristle tips above the shaker over the orbit (mm).
    pub fn max_lift_mm(&self) -> f64 {
        self.lift_mm.iter().fold(0.0, |a, &b| a.max(b))
    }
}

/// One frame's geometry in the lab frame (mm), displacements already exaggerated.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// Shaker surface height.
    pub surface_y: f64,
    /// Body centre (wrapped into the track).
    pub body_centre: DVec2,
    /// (attachment, tip) of the rear and front bristle strips.
    pub bristles: [(DVec2, DVec2); 2],
    /// Bristle angle from the vertical actually drawn (rad).
    pub bristle_angle: f64,
    /// Phase tau = Omega t mod 2 pi.
    pub phase: f64,
    /// The body's tracking marker (as in the paper's videos).
    pub body_marker: DVec2,
    /// The shaker's tracking marker.
    pub shaker_marker: DVec2,
    /// The normal force on the tips and their sliding, on an orbit in contact (None while
    /// contact is lost or on the hybrid model's motion).
    pub tip_force: Option<TipForce>,
}

impl BotMotion {
    /// Build from an orbit (None when contact is lost: the bot is drawn at rest).
    pub fn new(
        bot: &BotParams,
        freq_hz: f64,
        amplitude_mm: f64,
        orbit: Option<&PeriodicOrbit>,
        velocity_scale_mm_s: f64,
    ) -> Self {
        let epsilon =
            bot.mass_kg * bot.gravity * bot.length_m * bot.alpha_rad.sin() / bot.stiffness_nm;
        let phi_e = crate::model::loaded::loaded_equilibrium(bot).map_or(0.0, |e| e.phi_e);
        let (theta, w_integral, mean_w) = match orbit {
            Some(o) => {
                let int = Series::from_samples(&o.w).periodic_antiderivative();
                (Some(Series::from_samples(&o.theta)), Some(int), o.mean_w)
            }
            None => (None, None, 0.0),
        };
        let bristle_swing = orbit.map_or(0.0, |o| {
            let (lo, hi) = o
                .theta
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &t| {
                    (lo.min(t), hi.max(t))
                });
            0.5 * epsilon * (hi - lo)
        });
        BotMotion {
            bristle_swing,
            length_mm: bot.length_m * 1e3,
            alpha: bot.alpha_rad,
            phi_e,
            epsilon,
            omega: TAU * freq_hz,
            amplitude_mm,
            contact: theta.is_some(),
            theta,
            w_integral,
            mean_w,
            mean_speed_mm_s: mean_w * velocity_scale_mm_s,
            hybrid: None,
            tip_forces: orbit.map(TipForces::of),
        }
    }

    /// The same bot moving on the hybrid model's orbit `orbit` (it leaves the shaker in
    /// the flight intervals) with mean speed `<w>` times `velocity_scale_mm_s`; unchanged
    /// when the orbit's path cannot be drawn.
    pub fn with_hybrid(mut self, orbit: &HybridOrbit, velocity_scale_mm_s: f64) -> Self {
        let Some(path) = HybridPath::of(orbit, self.length_mm) else {
            return self;
        };
        let (lo, hi) = path
            .phi
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &p| {
                (lo.min(p), hi.max(p))
            });
        self.bristle_swing = 0.5 * (hi - lo);
        self.mean_w = orbit.mean_w;
        self.mean_speed_mm_s = orbit.mean_w * velocity_scale_mm_s;
        self.hybrid = Some(path);
        self.tip_forces = None;
        self
    }

    /// The factor the flights' height is multiplied by when displacements are multiplied by
    /// `exaggeration`: at least that, and enough to lift the tips [`SHOWN_LIFT_MM`] at the
    /// highest (at most 200): a true flight is a fraction of a millimetre.
    pub fn lift_exaggeration(&self, exaggeration: f64) -> f64 {
        let lift = self.hybrid.as_ref().map_or(0.0, HybridPath::max_lift_mm);
        if lift > 0.0 {
            exaggeration.max((SHOWN_LIFT_MM / lift).clamp(1.0, 200.0).round())
        } else {
            exaggeration
        }
    }

    /// The hybrid model's path, when the bot hops.
    pub fn hybrid(&self) -> Option<&HybridPath> {
        self.hybrid.as_ref()
    }

    /// The bot's height above the shaker at physical time `t_s`: the attachment point's
    /// height above the shaker surface (mm, true size), L cos(alpha + phi) in contact,
    /// more in flight.
    pub fn attachment_height_mm(&self, t_s: f64) -> f64 {
        let tau = self.omega * t_s;
        match (&self.hybrid, &self.theta) {
            (Some(path), _) => {
                let (phi, lift, _) = path.at(tau);
                self.length_mm * (self.alpha + phi).cos() + lift
            }
            (None, Some(theta)) => {
                let phi = self.epsilon * theta.eval(tau.rem_euclid(TAU));
                self.length_mm * (self.alpha + phi).cos()
            }
            (None, None) => self.bristle_height_mm(),
        }
    }

    /// An exaggeration that makes the bristle swing about `target` radians, within 1-500.
    pub fn suggested_exaggeration(&self, target: f64) -> f64 {
        if self.bristle_swing > 0.0 {
            (target / self.bristle_swing).clamp(1.0, 500.0).round()
        } else {
            10.0
        }
    }

    /// Height of the bristles at the loaded angle, L cos(alpha + phi_e) (mm).
    pub fn bristle_height_mm(&self) -> f64 {
        self.length_mm * (self.alpha + self.phi_e).cos()
    }

    /// Shaker frequency f (Hz).
    pub fn freq_hz(&self) -> f64 {
        self.omega / TAU
    }

    /// The body's horizontal position X(t) (mm, true size, not wrapped) at physical time
    /// `t_s`: eps L chi (`<w>` Omega t + W(tau)); 0 when contact is lost.
    pub fn body_position_mm(&self, t_s: f64) -> f64 {
        let total_phase = self.omega * t_s;
        if let Some(path) = &self.hybrid {
            let scale = self.epsilon * self.length_mm * self.alpha.cos();
            return scale * (self.mean_w * total_phase + path.at(total_phase).2);
        }
        match &self.w_integral {
            Some(w_int) => {
                let scale = self.epsilon * self.length_mm * self.alpha.cos();
                scale * (self.mean_w * total_phase + w_int.eval(total_phase.rem_euclid(TAU)))
            }
            None => 0.0,
        }
    }

    /// Geometry at physical time `t_s` (s) with displacements multiplied by `exaggeration`.
    pub fn scene(&self, t_s: f64, exaggeration: f64) -> Scene {
        let e = exaggeration;
        let phase = (self.omega * t_s).rem_euclid(TAU);
        let surface_y = e * self.amplitude_mm * phase.sin();
        let (phi, lift, x_body) = match (&self.hybrid, &self.theta) {
            (Some(path), _) => {
                let (phi, lift, _) = path.at(self.omega * t_s);
                (phi, lift, self.body_position_mm(t_s))
            }
            (None, Some(theta)) => (
                self.epsilon * theta.eval(phase),
                0.0,
                self.body_position_mm(t_s),
            ),
            (None, None) => (self.phi_e, 0.0, 0.0),
        };
        let angle = (self.alpha + self.phi_e + e * (phi - self.phi_e)).clamp(0.0, 0.5 * PI - 0.02);
        let height = self.length_mm * angle.cos();
        let reach = self.length_mm * angle.sin();
        let centre_x = (0.5 * TRACK_MM + e * x_body).rem_euclid(TRACK_MM);
        // In flight the tips are `lift` above the shaker, exaggerated enough to be seen.
        let body_bottom = surface_y + height + self.lift_exaggeration(e) * lift;
        let body_centre = DVec2::new(centre_x, body_bottom + 0.5 * BODY_HEIGHT_MM);
        let strip_offset = 0.5 * BODY_LENGTH_MM - 8.0;
        let bristle = |dx: f64| {
            let attach = DVec2::new(centre_x + dx, body_bottom);
            (attach, attach + DVec2::new(reach, -height))
        };
        Scene {
            surface_y,
            body_centre,
            bristles: [bristle(-strip_offset), bristle(strip_offset)],
            bristle_angle: angle,
            phase,
            body_marker: body_centre + DVec2::new(0.0, 0.15 * BODY_HEIGHT_MM),
            shaker_marker: DVec2::new(0.12 * TRACK_MM, surface_y - 5.0),
            tip_force: self.tip_force(phase, e),
        }
    }

    /// The normal force and the tips' sliding at phase `tau`, the force's oscillation
    /// multiplied by `exaggeration` ([`TipForce`]); None without an orbit in contact (also
    /// on the hybrid model's motion, [`BotMotion::with_hybrid`]).
    fn tip_force(&self, tau: f64, exaggeration: f64) -> Option<TipForce> {
        let forces = self.tip_forces.as_ref()?;
        let n = forces.normal.eval(tau);
        Some(TipForce {
            normal_shown: (1.0 + exaggeration * (n - 1.0)).clamp(0.0, NORMAL_SHOWN_MAX),
            sliding: forces.sliding.eval(tau),
        })
    }
}

impl Scene {
    /// The same frame with the bot (body, bristles, body marker) moved `dx` mm along the
    /// track, for drawing its wrapped-around copy.
    pub(super) fn bot_shifted(&self, dx: f64) -> Scene {
        let shift = DVec2::new(dx, 0.0);
        Scene {
            body_centre: self.body_centre + shift,
            bristles: self
                .bristles
                .map(|(attach, tip)| (attach + shift, tip + shift)),
            body_marker: self.body_marker + shift,
            ..self.clone()
        }
    }
}

/// What the overlay text says.
#[derive(Debug, Clone)]
pub struct Overlay {
    /// How many times slower than real time the animation runs.
    pub slow_motion: f64,
    /// The factor every displacement is multiplied by.
    pub exaggeration: f64,
    /// The drift's sign (+1 forward, -1 backward) and its label, e.g. "backward 0.128
    /// mm/s"; None when contact is lost.
    pub direction: Option<(i8, String)>,
    /// A message over the scene (lines separated by `\n`), e.g. why nothing moves.
    pub message: Option<String>,
    /// Whether the animation runs (otherwise "paused" is shown).
    pub playing: bool,
}

/// Draw the scene, filling `area`: the shaker, the bot (and its wrapped-around copy near
/// the track's ends), then the overlay. `style.compact` is not used.
pub fn draw_scene<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    scene: &Scene,
    overlay: &Overlay,
    style: &ChartStyle,
) -> Result<(), ChartError> {
    draw_scene_labelled(area, scene, overlay, style).map(|_| ())
}

/// Draw as [`draw_scene`] does; returns the text boxes drawn (CSS px): the status line and
/// the message wrap at the canvas edge, the direction's label sits under them.
pub fn draw_scene_labelled<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    scene: &Scene,
    overlay: &Overlay,
    style: &ChartStyle,
) -> Result<Vec<LabelBox>, ChartError> {
    let stage = Stage::new(area.dim_in_pixel(), style);
    area.fill(&stage.pen.pal.background)?;
    draw_shaker(area, &stage, scene)?;
    let body_colour = if overlay.direction.is_some() {
        stage.pen.pal.loaded
    } else {
        stage.pen.pal.grid
    };
    for dx in [-TRACK_MM, 0.0, TRACK_MM] {
        let x = scene.body_centre.x + dx;
        if x + BODY_LENGTH_MM > 0.0 && x - BODY_LENGTH_MM < TRACK_MM {
            let shifted = scene.bot_shifted(dx);
            draw_bot(area, &stage, &shifted, body_colour)?;
            draw_tip_forces(area, &stage, &shifted)?;
        }
    }
    let mut labels = Labels::new(area.dim_in_pixel(), &stage.pen);
    let mut below = draw_status_line(area, &stage, scene, overlay, &mut labels)?;
    if let Some(message) = &overlay.message {
        below = draw_message(area, &stage, message, below, &mut labels)?;
    }
    if let Some((sign, label)) = &overlay.direction {
        draw_direction_arrow(area, &stage, *sign, label, below, &mut labels)?;
    }
    area.present()?;
    Ok(labels.boxes())
}

/// How the scene's millimetres land on the canvas: the track fills the width, or, on a
/// short canvas, 60 mm fill the height and the track is centred; the shaker surface rests
/// 20 mm above the bottom.
pub(super) struct Stage {
    /// Canvas width (device px).
    pub(super) width: f64,
    /// Canvas height (device px).
    pub(super) height: f64,
    /// Bottom of the shaker's base (device px): the canvas's bottom, or a lane's.
    pub(super) bottom: f64,
    /// Device px per mm.
    pub(super) px_per_mm: f64,
    /// Canvas column of the track's left end (device px).
    pub(super) x_offset: f64,
    /// Canvas row of the shaker surface at rest (device px).
    pub(super) rest_y: f64,
    /// Scale, palette and fonts.
    pub(super) pen: Pen,
    /// Dark colour scheme (the platform's colour depends on it).
    pub(super) dark: bool,
}

impl Stage {
    /// The stage for a canvas of `(width, height)` device pixels.
    fn new((width, height): (u32, u32), style: &ChartStyle) -> Self {
        let (w, h) = (width as f64, height as f64);
        let px_per_mm = (w / TRACK_MM).min(h / 60.0);
        Stage {
            width: w,
            height: h,
            bottom: h,
            px_per_mm,
            x_offset: 0.5 * (w - TRACK_MM * px_per_mm),
            rest_y: h - 20.0 * px_per_mm,
            pen: Pen::new(style),
            dark: style.dark,
        }
    }

    /// A lane of the travel view: `width` device px wide, the shaker surface at row
    /// `rest_y`, its base down to row `bottom`, `px_per_mm` device px per mm, the track's
    /// left end at the canvas's left edge; text grows with the width as on the charts.
    pub(super) fn lane(
        width: f64,
        rest_y: f64,
        bottom: f64,
        px_per_mm: f64,
        style: &ChartStyle,
    ) -> Self {
        Stage {
            width,
            height: bottom,
            bottom,
            px_per_mm,
            x_offset: 0.0,
            rest_y,
            pen: Pen::sized(style, width as u32),
            dark: style.dark,
        }
    }

    /// The moving platform's colour.
    pub(super) fn platform_colour(&self) -> RGBColor {
        if self.dark {
            RGBColor(0x5a, 0x60, 0x6b)
        } else {
            RGBColor(0x8a, 0x93, 0xa0)
        }
    }

    /// A lab-frame point (mm) in device pixels.
    pub(super) fn to_px(&self, p: DVec2) -> (i32, i32) {
        (
            (self.x_offset + p.x * self.px_per_mm).round() as i32,
            (self.rest_y - p.y * self.px_per_mm).round() as i32,
        )
    }

    /// `v` CSS pixels in device pixels, truncated.
    pub(super) fn css(&self, v: f64) -> i32 {
        (v * self.pen.scale()) as i32
    }
}

/// The shaker: its static base, the moving platform at the surface height, its marker.
fn draw_shaker<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    stage: &Stage,
    scene: &Scene,
) -> Result<(), ChartError> {
    let (w, h) = (stage.width as i32, stage.bottom as i32);
    let base_top = stage.rest_y + 13.0 * stage.px_per_mm;
    area.draw(&Rectangle::new(
        [(0, base_top.round() as i32), (w, h)],
        stage.pen.pal.grid.filled(),
    ))?;
    let surface = stage.to_px(DVec2::new(0.0, scene.surface_y));
    let platform_bottom = stage.to_px(DVec2::new(0.0, scene.surface_y - 9.0));
    area.draw(&Rectangle::new(
        [(0, surface.1), (w, platform_bottom.1)],
        stage.platform_colour().filled(),
    ))?;
    draw_marker(area, stage, scene.shaker_marker, stage.pen.pal.lost)
}

/// A tracking marker: a disc of `colour` with a white cross, centred at `centre` (mm).
pub(super) fn draw_marker<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    stage: &Stage,
    centre: DVec2,
    colour: RGBColor,
) -> Result<(), ChartError> {
    let s = stage.pen.scale();
    let c = stage.to_px(centre);
    let r = (2.2 * stage.px_per_mm).max(3.0 * s) as i32;
    let cross = WHITE.stroke_width(s.max(1.0) as u32);
    area.draw(&Circle::new(c, r, colour.filled()))?;
    area.draw(&PathElement::new(
        vec![(c.0 - r, c.1), (c.0 + r, c.1)],
        cross,
    ))?;
    area.draw(&PathElement::new(
        vec![(c.0, c.1 - r), (c.0, c.1 + r)],
        cross,
    ))?;
    Ok(())
}

/// The bot of `scene`: both bristle strips, the body in `body_colour`, the body's marker.
pub(super) fn draw_bot<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    stage: &Stage,
    scene: &Scene,
    body_colour: RGBColor,
) -> Result<(), ChartError> {
    let bristle_width = (1.2 * stage.px_per_mm).max(2.0) as u32;
    for (attach, tip) in scene.bristles {
        area.draw(&PathElement::new(
            vec![stage.to_px(attach), stage.to_px(tip)],
            stage.pen.pal.paper.stroke_width(bristle_width),
        ))?;
    }
    let half = DVec2::new(0.5 * BODY_LENGTH_MM, 0.5 * BODY_HEIGHT_MM);
    let c = scene.body_centre;
    area.draw(&Rectangle::new(
        [
            stage.to_px(c + DVec2::new(-half.x, half.y)),
            stage.to_px(c + DVec2::new(half.x, -half.y)),
        ],
        body_colour.filled(),
    ))?;
    draw_marker(area, stage, scene.body_marker, stage.pen.pal.current)
}

/// The normal force under each bristle tip ([`Scene::tip_force`]): an arrow up through the
/// shaker pushing on the tip, [`NORMAL_ARROW_MM`] per unit of the n shown (a tick at the
/// weight, n = 1), in the
/// forward colour while the tips slide backward (friction then pushes the body forward)
/// and in the backward colour while they slide forward: the bot drifts the way of the
/// colour that has the long arrows (docs/MODEL.md, "Why the bot drifts").
fn draw_tip_forces<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    stage: &Stage,
    scene: &Scene,
) -> Result<(), ChartError> {
    let Some(force) = scene.tip_force else {
        return Ok(());
    };
    let pal = &stage.pen.pal;
    let colour = if force.sliding < 0.0 {
        pal.band_forward
    } else {
        pal.band_backward
    };
    let s = stage.pen.scale();
    let head = stage.css(7.0).max(4);
    let length = NORMAL_ARROW_MM * force.normal_shown;
    let weight_tick = stage.css(6.0).max(3);
    for (_, tip) in scene.bristles {
        // Canvas rows grow downwards: the tail, under the tip, has the larger row.
        let top = stage.to_px(DVec2::new(tip.x, scene.surface_y - 0.2));
        let tail = stage.to_px(DVec2::new(tip.x, scene.surface_y - 0.2 - length));
        if tail.1 - top.1 > head {
            area.draw(&PathElement::new(
                vec![tail, (top.0, top.1 + head)],
                colour.stroke_width((3.0 * s).max(2.0) as u32),
            ))?;
        }
        area.draw(&Polygon::new(
            vec![
                top,
                (top.0 - head, top.1 + head),
                (top.0 + head, top.1 + head),
            ],
            colour.filled(),
        ))?;
        let one = stage.to_px(DVec2::new(tip.x, scene.surface_y - 0.2 - NORMAL_ARROW_MM));
        area.draw(&PathElement::new(
            vec![(one.0 - weight_tick, one.1), (one.0 + weight_tick, one.1)],
            stage.pen.pal.text.stroke_width(s.max(1.0) as u32),
        ))?;
    }
    Ok(())
}

/// Top left: the slow-motion and exaggeration factors, the phase, and whether paused,
/// wrapping at the canvas edge; returns the bottom of the text (device px).
fn draw_status_line<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    stage: &Stage,
    scene: &Scene,
    overlay: &Overlay,
    labels: &mut Labels,
) -> Result<f64, ChartError> {
    let text = format!(
        "time slowed {:.0}×  ·  motions exaggerated {:.0}×  ·  phase {:3.0}°{}{}",
        overlay.slow_motion,
        overlay.exaggeration,
        scene.phase.to_degrees(),
        if overlay.playing { "" } else { "  ·  paused" },
        // Where it fits on the status line's one row (a wrapped row pushes the drift arrow
        // onto the body on a phone).
        if scene.tip_force.is_some() && stage.width / stage.pen.scale() >= TIP_FORCE_NOTE_MIN_PX {
            "  ·  arrows: the shaker's push N (tick: the weight)"
        } else {
            ""
        }
    );
    let pen = &stage.pen;
    let pad = stage.css(8.0) as f64;
    let items = text_key_items(area, pen, &text, pen.pal.text)?;
    let key = flow_key(items, pad, stage.width - pad, pad, pen);
    draw_key(area, pen, &key, labels)?;
    Ok(pad + key.height)
}

/// Top right, under the status line and (mostly) clear of the body: an arrow pointing the
/// way the bot drifts (`sign` >= 0 forward), with `label` under it; `below` is the bottom
/// of the text above (device px).
fn draw_direction_arrow<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    stage: &Stage,
    sign: i8,
    label: &str,
    below: f64,
    labels: &mut Labels,
) -> Result<(), ChartError> {
    let (s, w) = (stage.pen.scale(), stage.width);
    let head = stage.css(9.0);
    let y = ((26.0 * s)
        .max(0.16 * stage.height)
        .max(below + head as f64 + 2.0 * s))
    .round() as i32;
    let pen = &stage.pen;
    let m = measure(area, pen, RichText::plain(label), 14.0, pen.pal.text)?;
    let pad = stage.css(8.0) as f64;
    let cx_wanted = w - 0.14 * w.min(900.0 * s);
    // The label centred under the arrow, kept inside the canvas.
    let cx = cx_wanted.min(w - pad - 0.5 * m.w).max(pad + 0.5 * m.w);
    let len = (0.12 * w) as i32;
    let dir = if sign >= 0 { 1 } else { -1 };
    let cxi = cx.round() as i32;
    let tip = cxi + dir * len / 2;
    let tail = cxi - dir * len / 2;
    let pal = &pen.pal;
    let colour = if sign >= 0 {
        pal.band_forward
    } else {
        pal.band_backward
    };
    area.draw(&PathElement::new(
        vec![(tail, y), (tip, y)],
        colour.stroke_width((3.0 * s) as u32),
    ))?;
    area.draw(&Polygon::new(
        vec![(tip + dir * head, y), (tip, y - head), (tip, y + head)],
        colour.filled(),
    ))?;
    let r = Rect::at(cx - 0.5 * m.w, y as f64 + stage.css(12.0) as f64, m.w, m.h);
    draw_measured(area, pen, &m, &r)?;
    labels.fixed(label, r);
    Ok(())
}

/// `message` near the top under the status line, one paragraph per line, wrapping at the
/// canvas edge, in the contact-lost colour; returns the bottom of the text (device px).
fn draw_message<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    stage: &Stage,
    message: &str,
    below: f64,
    labels: &mut Labels,
) -> Result<f64, ChartError> {
    let pen = &stage.pen;
    let pad = stage.css(8.0) as f64;
    let mut y = below.max(0.12 * stage.height);
    for line in message.split('\n') {
        let items = text_key_items(area, pen, line, pen.pal.lost)?;
        let key = flow_key(items, pad, stage.width - pad, y, pen);
        draw_key(area, pen, &key, labels)?;
        y += key.height + stage.css(3.0) as f64;
    }
    Ok(y)
}
