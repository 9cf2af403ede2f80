//! The dimensionless groups of the model (paper, eq. "xilambda" and the line above it).

use crate::model::params::BotParams;
use serde::Serialize;
use std::f64::consts::PI;

/// Dimensionless description of one operating point. All solvers work on this, so tests can
/// set groups (eps tiny, say) that no physical parameter set in range would give.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Groups {
    /// Unloaded bristle inclination alpha (rad).
    pub alpha: f64,
    /// eps = M g L sin(alpha) / k: bristle deflection under the weight, scale of phi (1).
    pub epsilon: f64,
    /// xi = mu M g L² cos²(alpha) Omega / k: friction torque over spring torque (1).
    pub xi: f64,
    /// lambda = mu g / Omega: friction relaxation rate of the body per unit tau (1).
    pub lambda: f64,
    /// gamma = (L sin(alpha) Omega)² M / k: (forcing over bristle natural frequency)² (1).
    pub gamma: f64,
    /// eta = A Omega² / g: shaker acceleration over gravity (1).
    pub eta: f64,
    /// The friction limit mu_s (1) of the saturated law F = -mu_s N tanh(mu dP/dt / mu_s);
    /// `None` for the paper's law F = -mu N dP/dt.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub friction_limit: Option<f64>,
}

impl Groups {
    /// The groups of the paper (Cicconofri et al., eq. "xilambda"):
    ///
    ///   sigma = sin(alpha), chi = cos(alpha), Omega = 2 pi f
    ///   eps = M g L sigma / k,  xi = mu M g L² chi² Omega / k,  lambda = mu g / Omega,
    ///   gamma = (L sigma Omega)² M / k
    ///
    /// with M (kg), g (m/s²), L (m), k (N·m/rad), mu [s/m], f (Hz).
    pub fn new(bot: &BotParams, freq_hz: f64, eta: f64) -> Self {
        let omega = 2.0 * PI * freq_hz;
        let (sigma, chi) = bot.alpha_rad.sin_cos();
        let (m, g, l, k, mu) = (
            bot.mass_kg,
            bot.gravity,
            bot.length_m,
            bot.stiffness_nm,
            bot.mu,
        );
        Groups {
            alpha: bot.alpha_rad,
            epsilon: m * g * l * sigma / k,
            xi: mu * m * g * l * l * chi * chi * omega / k,
            lambda: mu * g / omega,
            gamma: (l * sigma * omega).powi(2) * m / k,
            eta,
            friction_limit: bot.friction_limit,
        }
    }

    /// sin(alpha).
    pub fn sigma(&self) -> f64 {
        self.alpha.sin()
    }

    /// cos(alpha).
    pub fn chi(&self) -> f64 {
        self.alpha.cos()
    }

    /// The same groups with another eta.
    pub fn with_eta(&self, eta: f64) -> Self {
        Groups { eta, ..*self }
    }
}

/// Scale of the horizontal speed: dX/dt = eps Omega L cos(alpha) w (paper, definition of w
/// above eq. "norm"). Returns eps Omega L chi in mm/s per unit w.
pub fn velocity_scale_mm_s(bot: &BotParams, freq_hz: f64) -> f64 {
    let g = Groups::new(bot, freq_hz, 0.0);
    g.epsilon * 2.0 * PI * freq_hz * bot.length_m * g.chi() * 1e3
}
