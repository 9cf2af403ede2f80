//! Linearisation about the loaded equilibrium (finite eps): alpha_e, w*_loaded, f_inv_loaded.

use crate::error::ParamError;
use crate::model::groups::Groups;
use crate::model::params::BotParams;
use crate::numerics::complex::Complex;
use serde::Serialize;
use std::f64::consts::{FRAC_PI_2, PI};

/// The static equilibrium under the body's weight (eta = 0).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LoadedEquilibrium {
    /// Bristle deflection under load phi_e (rad).
    pub phi_e: f64,
    /// Loaded inclination alpha_e = alpha + phi_e (rad).
    pub alpha_e: f64,
    /// theta_e = phi_e / eps (1).
    pub theta_e: f64,
}

/// Loaded equilibrium from the dimensionless groups (docs/MODEL.md, "Static equilibrium"):
/// the smallest root phi_e in (0, pi/2 - alpha) of
///
///   h(phi) = phi sin(alpha) / eps - sin(alpha + phi) = 0
///
/// which is k phi = M g L sin(alpha + phi) divided by k eps / sin(alpha). h is convex there
/// with h(0) < 0, so the root exists iff h(pi/2 - alpha) > 0 and Newton's method started at
/// the right end converges monotonically. `Err` means the bristles collapse.
pub fn loaded_equilibrium_groups(alpha: f64, epsilon: f64) -> Option<LoadedEquilibrium> {
    let sigma = alpha.sin();
    let h = |phi: f64| phi * sigma / epsilon - (alpha + phi).sin();
    let dh = |phi: f64| sigma / epsilon - (alpha + phi).cos();
    let right = FRAC_PI_2 - alpha;
    if !(epsilon > 0.0) || !(h(right) > 0.0) {
        return None;
    }
    let (mut lo, mut hi) = (0.0_f64, right);
    let mut phi = right;
    for _ in 0..100 {
        let value = h(phi);
        if value > 0.0 {
            hi = phi;
        } else {
            lo = phi;
        }
        let mut next = phi - value / dh(phi);
        if !(next > lo && next < hi) {
            next = 0.5 * (lo + hi);
        }
        if (next - phi).abs() <= 4.0 * f64::EPSILON * phi.abs().max(f64::MIN_POSITIVE) {
            phi = next;
            break;
        }
        phi = next;
    }
    Some(LoadedEquilibrium {
        phi_e: phi,
        alpha_e: alpha + phi,
        theta_e: phi / epsilon,
    })
}

/// Loaded equilibrium of a physical bot: k phi_e = M g L sin(alpha + phi_e)
/// (docs/MODEL.md, "Static equilibrium"), phi_e (rad).
pub fn loaded_equilibrium(bot: &BotParams) -> Result<LoadedEquilibrium, ParamError> {
    let eps = bot.mass_kg * bot.gravity * bot.length_m * bot.alpha_rad.sin() / bot.stiffness_nm;
    loaded_equilibrium_groups(bot.alpha_rad, eps).ok_or(ParamError::BristlesCollapse {
        stiffness_nm: bot.stiffness_nm,
        min_stiffness_nm: bot.collapse_stiffness_nm(),
    })
}

/// Complex amplitudes of the first-order periodic solution about the loaded equilibrium:
/// theta1 = Re(theta e^{i tau}), w1 = Re(w e^{i tau}), n1 = Re(n e^{i tau}).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadedFirstOrder {
    pub equilibrium: LoadedEquilibrium,
    pub theta: Complex,
    pub w: Complex,
    pub n: Complex,
    /// Slip velocity amplitude u1 = w1 + C_e theta1'.
    pub u: Complex,
}

/// First-order harmonic balance about theta_e (docs/MODEL.md, "First-order system" and
/// "Harmonic balance"). With
/// S_e = sin(alpha_e)/sigma, C_e = cos(alpha_e)/chi, E = eps cos(alpha_e)/sigma the system
///
///   -gamma S_e theta1'' = n1 + sin(tau)
///   w1' = -lambda (w1 + C_e theta1')
///   (1 - E) theta1 = S_e n1 - xi C_e (w1 + C_e theta1')
///
/// becomes, for amplitudes of e^{i tau} (sin tau = Re(-i e^{i tau})), the 3x3 complex system
///
///   gamma S_e Th - N = -i,  (i + lambda) W + i lambda C_e Th = 0,
///   (1 - E + i xi C_e²) Th - S_e N + xi C_e W = 0,
///
/// solved here by elimination: Th = i S_e / (1 - E - gamma S_e² - xi C_e² / (i + lambda)).
pub fn loaded_first_order(g: &Groups) -> Option<LoadedFirstOrder> {
    let eq = loaded_equilibrium_groups(g.alpha, g.epsilon)?;
    let (sigma, chi) = (g.sigma(), g.chi());
    let s_e = eq.alpha_e.sin() / sigma;
    let c_e = eq.alpha_e.cos() / chi;
    let e = g.epsilon * eq.alpha_e.cos() / sigma;
    let i_plus_lambda = Complex::new(g.lambda, 1.0);
    let denominator = Complex::real(1.0 - e - g.gamma * s_e * s_e)
        - Complex::real(g.xi * c_e * c_e) / i_plus_lambda;
    let theta = Complex::new(0.0, s_e) / denominator;
    let n = theta * (g.gamma * s_e) + Complex::I;
    let w = -(Complex::new(0.0, g.lambda * c_e) * theta) / i_plus_lambda;
    let u = w + Complex::I * theta * c_e;
    Some(LoadedFirstOrder {
        equilibrium: eq,
        theta,
        w,
        n,
        u,
    })
}

/// Mean velocity of the loaded-equilibrium linearisation (docs/MODEL.md, "Loaded mean
/// velocity"):
///
///   w*_loaded = `<w2>` = -`<n1 (w1 + C_e theta1')>` = -(1/2) Re(N conj(U))
///
/// so that `<w>` = eta² w*_loaded + O(eta⁴) at finite eps. Dimensionless; NaN-free for valid
/// groups, `None` when the bristles collapse.
pub fn w_star_loaded(g: &Groups) -> Option<f64> {
    let fo = loaded_first_order(g)?;
    Some(-0.5 * (fo.n * fo.u.conj()).re)
}

/// Inversion frequency of the loaded linearisation (docs/MODEL.md, "Loaded inversion
/// frequency"):
///
///   f_inv,loaded = (1 / 2 pi) sqrt((k - M g L cos alpha_e) / M) / (L cos alpha_e)   (Hz)
///
/// with k (N·m/rad), M (kg), g (m/s²), L (m) and alpha_e the loaded angle.
pub fn inversion_frequency_loaded(bot: &BotParams) -> Result<f64, ParamError> {
    let eq = loaded_equilibrium(bot)?;
    let cos_e = eq.alpha_e.cos();
    let restoring = bot.stiffness_nm - bot.mass_kg * bot.gravity * bot.length_m * cos_e;
    Ok((restoring / bot.mass_kg).sqrt() / (bot.length_m * cos_e) / (2.0 * PI))
}
