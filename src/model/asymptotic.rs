//! The paper's asymptotic solution (eps -> 0, then eta -> 0): first-order coefficients, w*, f_inv.

use crate::model::groups::Groups;
use crate::model::params::BotParams;
use serde::Serialize;
use std::f64::consts::PI;

/// Coefficients of the first-order periodic solution
/// theta1 = ts sin(tau) + tc cos(tau), likewise w1 and n1
/// (paper, the six formulas after eq. "sincos").
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FirstOrder {
    pub theta_s: f64,
    pub theta_c: f64,
    pub w_s: f64,
    pub w_c: f64,
    pub n_s: f64,
    pub n_c: f64,
}

/// Common denominator D = (gamma - 1)² + ((gamma - 1) lambda + xi)² of the paper's
/// first-order coefficients and of w* (paper, after eq. "sincos" and eq. "meanv").
fn paper_denominator(g: &Groups) -> f64 {
    let gm1 = g.gamma - 1.0;
    gm1 * gm1 + (gm1 * g.lambda + g.xi).powi(2)
}

/// The paper's first-order coefficients (after eq. "sincos"), with D as in
/// `paper_denominator`, D = (gamma - 1)² + ((gamma - 1) lambda + xi)²:
///
///   theta1s = ((gamma-1)(1+lambda²) + lambda xi) / D,  theta1c = xi / D
///   w1s = -(gamma-1) lambda / D,  w1c = (-(gamma-1) lambda² - lambda xi) / D
///   n1s = ((gamma-1)(1+lambda²) - (gamma-2) lambda xi - xi²) / D,  n1c = gamma xi / D
///
/// All symbols are dimensionless ([`Groups`]).
pub fn first_order(g: &Groups) -> FirstOrder {
    let d = paper_denominator(g);
    let (gm1, l, x) = (g.gamma - 1.0, g.lambda, g.xi);
    FirstOrder {
        theta_s: (gm1 * (1.0 + l * l) + l * x) / d,
        theta_c: x / d,
        w_s: -gm1 * l / d,
        w_c: (-gm1 * l * l - l * x) / d,
        n_s: (gm1 * (1.0 + l * l) - (g.gamma - 2.0) * l * x - x * x) / d,
        n_c: g.gamma * x / d,
    }
}

/// The paper's normalised mean velocity (eq. "meanv"):
///
///   w* = -(1/2) (xi - lambda) / ((gamma - 1)² + ((gamma - 1) lambda + xi)²)
///
/// so that `<w>` = eta² w* + O(eta³) as eps -> 0. Dimensionless; eta is not used.
pub fn w_star(g: &Groups) -> f64 {
    -0.5 * (g.xi - g.lambda) / paper_denominator(g)
}

/// The paper's inversion frequency (eq. "inver"), the zero of w*(f) where xi = lambda:
///
///   f_inv = (1 / 2 pi) sqrt(k / M) / (L cos alpha)   (Hz)
///
/// with k (N·m/rad), M (kg), L (m).
pub fn inversion_frequency(bot: &BotParams) -> f64 {
    (bot.stiffness_nm / bot.mass_kg).sqrt() / (bot.length_m * bot.alpha_rad.cos()) / (2.0 * PI)
}
