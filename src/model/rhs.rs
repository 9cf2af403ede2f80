//! The full nonlinear model (paper, system "norm") as an explicit ODE right-hand side.

use crate::error::JammingPoint;
use crate::model::groups::Groups;

/// Constants of the right-hand side, precomputed once from the groups.
#[derive(Debug, Clone, Copy)]
pub struct Model {
    pub alpha: f64,
    pub sigma: f64,
    pub chi: f64,
    pub epsilon: f64,
    pub xi: f64,
    pub lambda: f64,
    pub gamma: f64,
    pub eta: f64,
    /// kappa = eps gamma chi / sigma, the coefficient of the centripetal term.
    pub kappa: f64,
    /// The friction limit mu_s of the saturated law F = -mu_s N tanh(mu dP/dt / mu_s)
    /// (docs/MODEL.md, "Friction that saturates"); `None` for the paper's law F = -mu N dP/dt.
    pub friction_limit: Option<f64>,
    /// beta / mu_s with beta = xi sigma / chi (mu dP/dt = beta u), the rate of the tanh;
    /// `None` for the paper's law (and for xi = 0, where both laws give no friction).
    friction_rate: Option<f64>,
}

/// Point values of the model's algebraic quantities and their partial derivatives with
/// respect to (theta, p, w), as needed by Newton's method.
#[derive(Debug, Clone, Copy)]
pub struct Local {
    /// S(theta) = sin(alpha + eps theta) / sigma.
    pub s: f64,
    /// dS/dtheta.
    pub s_theta: f64,
    /// C(theta) = cos(alpha + eps theta) / chi.
    pub c: f64,
    /// dC/dtheta.
    pub c_theta: f64,
    /// Slip velocity u = w + p C.
    pub u: f64,
    /// The slip velocity as it enters the friction force, g(u): u itself for the paper's
    /// law, (mu_s / beta) tanh(beta u / mu_s) with the friction limit (beta = xi sigma /
    /// chi), so that mu dP/dt = beta u becomes mu_s tanh(mu dP/dt / mu_s) = beta g(u).
    pub friction: f64,
    /// g'(u): 1 for the paper's law, 1 - tanh²(beta u / mu_s) with the limit. The partials
    /// of g are g'(u) (p C_theta, C, 1) in (theta, p, w).
    pub friction_slope: f64,
    /// Denominator of n: S - xi g(u) C (must stay positive).
    pub den: f64,
    /// Normal force n = theta / den.
    pub n: f64,
    pub n_theta: f64,
    pub n_p: f64,
    pub n_w: f64,
}

impl Model {
    pub fn new(g: &Groups) -> Self {
        let (sigma, chi) = g.alpha.sin_cos();
        Model {
            alpha: g.alpha,
            sigma,
            chi,
            epsilon: g.epsilon,
            xi: g.xi,
            lambda: g.lambda,
            gamma: g.gamma,
            eta: g.eta,
            kappa: g.epsilon * g.gamma * chi / sigma,
            friction_limit: g.friction_limit,
            friction_rate: g
                .friction_limit
                .map(|mu_s| g.xi * sigma / chi / mu_s)
                .filter(|rate| *rate != 0.0),
        }
    }

    /// The algebraic third equation of "norm" solved for n (docs/MODEL.md, "The full model as
    /// an explicit ODE"):
    ///
    ///   theta = n S(theta) - xi n u C(theta),  u = w + p C(theta)
    ///   =>  n = theta / (S(theta) - xi u C(theta))
    ///
    /// with S(theta) = sin(alpha + eps theta)/sigma, C(theta) = cos(alpha + eps theta)/chi,
    /// p = dtheta/dtau; all dimensionless. Also returns the partial derivatives of n.
    ///
    /// With the friction limit mu_s, u is replaced wherever it enters as friction by
    /// g(u) = (mu_s / beta) tanh(beta u / mu_s), beta = xi sigma / chi:
    /// n = theta / (S - xi g(u) C). Without it (the paper's law) the very same operations
    /// as for g(u) = u are done, so its numbers are unchanged bit for bit.
    #[inline]
    pub fn local(&self, theta: f64, p: f64, w: f64) -> Local {
        let (sa, ca) = (self.alpha + self.epsilon * theta).sin_cos();
        let s = sa / self.sigma;
        let c = ca / self.chi;
        let s_theta = self.epsilon * ca / self.sigma;
        let c_theta = -self.epsilon * sa / self.chi;
        let u = w + p * c;
        let u_theta = p * c_theta;
        let (den, den_theta, den_p, den_w, friction, friction_slope) = match self.friction_rate {
            None => (
                s - self.xi * u * c,
                s_theta - self.xi * (u_theta * c + u * c_theta),
                -self.xi * c * c,
                -self.xi * c,
                u,
                1.0,
            ),
            Some(rate) => {
                let t = (rate * u).tanh();
                let g = t / rate;
                let slope = 1.0 - t * t;
                (
                    s - self.xi * g * c,
                    s_theta - self.xi * (slope * u_theta * c + g * c_theta),
                    -self.xi * slope * c * c,
                    -self.xi * slope * c,
                    g,
                    slope,
                )
            }
        };
        let n = theta / den;
        let q = n / den;
        Local {
            s,
            s_theta,
            c,
            c_theta,
            u,
            friction,
            friction_slope,
            den,
            n,
            n_theta: 1.0 / den - q * den_theta,
            n_p: -q * den_p,
            n_w: -q * den_w,
        }
    }

    /// Where the friction limit mu_s is set and the force balance at `theta` can be
    /// singular: `Some((mu_s, tan(alpha + phi), alpha + phi in deg))` with phi = eps theta
    /// when mu_s >= tan(alpha + phi) (the jamming condition: den = (sin(alpha + phi) -
    /// mu_s tanh(.) cos(alpha + phi)) / sigma > 0 otherwise); `None` for the paper's law
    /// or below the condition.
    pub fn jamming(&self, theta: f64) -> Option<(f64, f64, f64)> {
        let mu_s = self.friction_limit?;
        let angle = self.alpha + self.epsilon * theta;
        let tan = angle.tan();
        (angle.cos() <= 0.0 || mu_s >= tan).then_some((mu_s, tan, angle.to_degrees()))
    }

    /// The jamming condition checked at the state (theta, p, w) of an orbit: with the
    /// friction limit set, alpha + phi between 0 and 90 deg and mu_s >= tan(alpha + phi)
    /// there ([`Model::jamming`]), the values at the point, with the tanh's argument
    /// mu dP/dt / mu_s = beta u / mu_s; `None` for the paper's law, without friction
    /// (xi = 0), outside those angles or below the condition.
    pub fn jamming_point(&self, theta: f64, p: f64, w: f64) -> Option<JammingPoint> {
        let rate = self.friction_rate?;
        let (friction_limit, tan_angle, angle_deg) = self.jamming(theta)?;
        if !(tan_angle > 0.0 && angle_deg < 90.0) {
            return None;
        }
        let u = self.local(theta, p, w).u;
        Some(JammingPoint {
            angle_deg,
            friction_limit,
            tan_angle,
            tanh_argument: rate * u,
        })
    }

    /// Right-hand side of "norm" (Cicconofri et al.) as an explicit ODE in tau = Omega t for
    /// y = (theta, p, w), p = dtheta/dtau (docs/MODEL.md, "The full model as an explicit ODE"):
    ///
    ///   dtheta/dtau = p
    ///   dp/dtau = -(n - 1 + eta sin(tau) + kappa p² C(theta)) / (gamma S(theta))
    ///   dw/dtau = -lambda n g(u)
    ///
    /// with n and g(u) (u itself for the paper's law) from [`Model::local`], kappa = eps
    /// gamma chi / sigma; all dimensionless.
    #[inline]
    pub fn rhs(&self, tau: f64, y: [f64; 3]) -> [f64; 3] {
        self.rhs_and_local(tau, y).0
    }

    /// As [`Model::rhs`], with the force balance [`Model::local`] at the state and the
    /// numerator F = n - 1 + eta sin(tau) + kappa p² C of dp/dtau it was computed from
    /// (the variational equations need both).
    #[inline]
    pub fn rhs_and_local(&self, tau: f64, y: [f64; 3]) -> ([f64; 3], Local, f64) {
        let [theta, p, w] = y;
        let l = self.local(theta, p, w);
        let force = l.n - 1.0 + self.eta * tau.sin() + self.kappa * p * p * l.c;
        let dy = [
            p,
            -force / (self.gamma * l.s),
            -self.lambda * l.n * l.friction,
        ];
        (dy, l, force)
    }
}
