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

use crate::model::params::BotParams;
use crate::numerics::fourier::Series;
use crate::orbit::collocation::PeriodicOrbit;
use glam::DVec2;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::f64::consts::{PI, TAU};

/// Body length and height of the paper's prototype [mm] (Sec. 3.1: 55 x 35 x 17 mm).
pub const BODY_LENGTH_MM: f64 = 55.0;
pub const BODY_HEIGHT_MM: f64 = 17.0;
/// Width of the visible track [mm]; the bot wraps around at its ends.
pub const TRACK_MM: f64 = 150.0;

/// The full model's motion at one operating point, ready to be sampled at any time.
#[derive(Debug, Clone)]
pub struct BotMotion {
    /// Bristle free length L [mm].
    length_mm: f64,
    /// Unloaded inclination alpha [rad].
    alpha: f64,
    /// Loaded deflection phi_e [rad].
    phi_e: f64,
    epsilon: f64,
    /// Omega [rad/s].
    omega: f64,
    /// Shaker amplitude A [mm].
    amplitude_mm: f64,
    /// theta(tau), if the orbit stays in contact.
    theta: Option<Series>,
    /// Periodic antiderivative of w - <w>.
    w_integral: Option<Series>,
    mean_w: f64,
    /// Mean speed [mm/s] (0 when contact is lost).
    pub mean_speed_mm_s: f64,
    pub contact: bool,
    /// Half the peak-to-peak swing of the bristle angle phi over a period [rad].
    pub bristle_swing: f64,
}

/// One frame's geometry in the lab frame [mm], displacements already exaggerated.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// Shaker surface height.
    pub surface_y: f64,
    /// Body centre (wrapped into the track).
    pub body_centre: DVec2,
    /// (attachment, tip) of the rear and front bristle strips.
    pub bristles: [(DVec2, DVec2); 2],
    /// Bristle angle from the vertical actually drawn [rad].
    pub bristle_angle: f64,
    /// Phase tau = Omega t mod 2 pi.
    pub phase: f64,
    /// The body's marker and the shaker's marker (as the paper's tracking markers).
    pub body_marker: DVec2,
    pub shaker_marker: DVec2,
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
                let w = Series::from_samples(&o.w);
                // integral of a cos(k tau) + b sin(k tau) is (a sin(k tau) - b cos(k tau)) / k
                let mut int = Series {
                    a: vec![0.0; w.a.len()],
                    b: vec![0.0; w.b.len()],
                };
                for k in 1..w.a.len() {
                    int.a[k] = -w.b[k] / k as f64;
                    int.b[k] = w.a[k] / k as f64;
                }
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

    /// Geometry at physical time `t_s` [s] with displacements multiplied by `exaggeration`.
    pub fn scene(&self, t_s: f64, exaggeration: f64) -> Scene {
        let e = exaggeration;
        let total_phase = self.omega * t_s;
        let phase = total_phase.rem_euclid(TAU);
        let surface_y = e * self.amplitude_mm * phase.sin();
        let (phi, x_body) = match (&self.theta, &self.w_integral) {
            (Some(theta), Some(w_int)) => {
                let phi = self.epsilon * theta.eval(phase);
                // X = eps L chi (<w> Omega t + W(tau)), in mm
                let scale = self.epsilon * self.length_mm * self.alpha.cos();
                (phi, scale * (self.mean_w * total_phase + w_int.eval(phase)))
            }
            _ => (self.phi_e, 0.0),
        };
        let angle = (self.alpha + self.phi_e + e * (phi - self.phi_e)).clamp(0.0, 0.5 * PI - 0.02);
        let height = self.length_mm * angle.cos();
        let reach = self.length_mm * angle.sin();
        let centre_x = (0.5 * TRACK_MM + e * x_body).rem_euclid(TRACK_MM);
        let body_bottom = surface_y + height;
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
        }
    }
}

/// What the overlay text says.
#[derive(Debug, Clone)]
pub struct Overlay {
    pub slow_motion: f64,
    pub exaggeration: f64,
    /// e.g. "backward 0.128 mm/s"; None when contact is lost.
    pub direction: Option<(i8, String)>,
    pub message: Option<String>,
    pub playing: bool,
}

/// Draw the scene, filling `area`; `scale` is device pixels per CSS pixel.
pub fn draw_scene<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    scene: &Scene,
    overlay: &Overlay,
    scale: f64,
    dark: bool,
) -> Result<(), String> {
    let fail = |e: DrawingAreaErrorKind<DB::ErrorType>| format!("{e:?}");
    let pal = crate::draw::Palette::new(dark);
    let (w, h) = area.dim_in_pixel();
    let (w, h) = (w as f64, h as f64);
    let s = scale.clamp(0.5, 8.0);
    // mm -> device px: the track fills the width, or, on a short canvas, 60 mm fill the
    // height and the track is centred; the shaker surface rests 20 mm above the bottom.
    let k = (w / TRACK_MM).min(h / 60.0);
    let x_offset = 0.5 * (w - TRACK_MM * k);
    let rest_y = h - 20.0 * k;
    let to_px = |p: DVec2| -> (i32, i32) {
        (
            (x_offset + p.x * k).round() as i32,
            (rest_y - p.y * k).round() as i32,
        )
    };
    let font = |size: f64| ("sans-serif", size * s).into_font();
    area.fill(&pal.background).map_err(fail)?;

    // Static frame of the shaker and the moving platform.
    let base_top = rest_y + 13.0 * k;
    area.draw(&Rectangle::new(
        [(0, base_top.round() as i32), (w as i32, h as i32)],
        pal.grid.filled(),
    ))
    .map_err(fail)?;
    let surface = to_px(DVec2::new(0.0, scene.surface_y));
    let platform_bottom = to_px(DVec2::new(0.0, scene.surface_y - 9.0));
    let platform_colour = if dark {
        RGBColor(0x5a, 0x60, 0x6b)
    } else {
        RGBColor(0x8a, 0x93, 0xa0)
    };
    area.draw(&Rectangle::new(
        [(0, surface.1), (w as i32, platform_bottom.1)],
        platform_colour.filled(),
    ))
    .map_err(fail)?;
    // Shaker's tracking marker.
    let marker = |centre: DVec2, colour: RGBColor| -> Vec<DynElement<'static, DB, (i32, i32)>> {
        let c = to_px(centre);
        let r = (2.2 * k).max(3.0 * s) as i32;
        vec![
            Circle::new(c, r, colour.filled()).into_dyn(),
            PathElement::new(
                vec![(c.0 - r, c.1), (c.0 + r, c.1)],
                WHITE.stroke_width(s.max(1.0) as u32),
            )
            .into_dyn(),
            PathElement::new(
                vec![(c.0, c.1 - r), (c.0, c.1 + r)],
                WHITE.stroke_width(s.max(1.0) as u32),
            )
            .into_dyn(),
        ]
    };
    for el in marker(scene.shaker_marker, pal.lost) {
        area.draw(&el).map_err(fail)?;
    }

    // The body (drawn twice near the ends of the track so it wraps around).
    let shifts: Vec<f64> = [-TRACK_MM, 0.0, TRACK_MM]
        .into_iter()
        .filter(|dx| {
            let x = scene.body_centre.x + dx;
            x + BODY_LENGTH_MM > 0.0 && x - BODY_LENGTH_MM < TRACK_MM
        })
        .collect();
    let body_colour = if overlay.direction.is_some() {
        pal.loaded
    } else {
        pal.grid
    };
    let bristle_colour = pal.paper;
    for dx in shifts {
        let shift = DVec2::new(dx, 0.0);
        for (attach, tip) in scene.bristles {
            area.draw(&PathElement::new(
                vec![to_px(attach + shift), to_px(tip + shift)],
                bristle_colour.stroke_width((1.2 * k).max(2.0) as u32),
            ))
            .map_err(fail)?;
        }
        let half = DVec2::new(0.5 * BODY_LENGTH_MM, 0.5 * BODY_HEIGHT_MM);
        let c = scene.body_centre + shift;
        area.draw(&Rectangle::new(
            [
                to_px(c + DVec2::new(-half.x, half.y)),
                to_px(c + DVec2::new(half.x, -half.y)),
            ],
            body_colour.filled(),
        ))
        .map_err(fail)?;
        for el in marker(scene.body_marker + shift, pal.current) {
            area.draw(&el).map_err(fail)?;
        }
    }

    // Overlay: the factors, the phase, the direction arrow or the contact message.
    let text = pal.text;
    area.draw(&Text::new(
        format!(
            "time slowed {:.0}×  ·  motions exaggerated {:.0}×  ·  phase {:3.0}°{}",
            overlay.slow_motion,
            overlay.exaggeration,
            scene.phase.to_degrees(),
            if overlay.playing { "" } else { "  ·  paused" }
        ),
        ((8.0 * s) as i32, (8.0 * s) as i32),
        font(13.0).color(&text),
    ))
    .map_err(fail)?;
    if let Some((sign, label)) = &overlay.direction {
        // Top right, clear of the overlay text and (mostly) of the body.
        let y = (26.0 * s).max(0.16 * h).round() as i32;
        let cx = (w - 0.14 * w.min(900.0 * s)).round() as i32;
        let len = (0.12 * w) as i32;
        let dir = if *sign >= 0 { 1 } else { -1 };
        let tip = cx + dir * len / 2;
        let tail = cx - dir * len / 2;
        let head = (9.0 * s) as i32;
        let colour = if *sign >= 0 {
            pal.band_forward
        } else {
            pal.band_backward
        };
        area.draw(&PathElement::new(
            vec![(tail, y), (tip, y)],
            colour.stroke_width((3.0 * s) as u32),
        ))
        .map_err(fail)?;
        area.draw(&Polygon::new(
            vec![(tip + dir * head, y), (tip, y - head), (tip, y + head)],
            colour.filled(),
        ))
        .map_err(fail)?;
        area.draw(&Text::new(
            label.clone(),
            (cx, y + (14.0 * s) as i32),
            font(14.0)
                .color(&text)
                .pos(Pos::new(HPos::Center, VPos::Top)),
        ))
        .map_err(fail)?;
    }
    if let Some(msg) = &overlay.message {
        let y0 = (0.12 * h) as i32;
        for (i, line) in msg.split('\n').enumerate() {
            area.draw(&Text::new(
                line.to_string(),
                ((0.5 * w) as i32, y0 + i as i32 * (18.0 * s) as i32),
                font(14.0)
                    .color(&pal.lost)
                    .pos(Pos::new(HPos::Center, VPos::Top)),
            ))
            .map_err(fail)?;
        }
    }
    area.present().map_err(fail)?;
    Ok(())
}
