//! The hybrid model's regime at a point where the contact orbit loses contact: hopping,
//! irregular or (a coexisting orbit found by the integration) contact, with its mean
//! velocity and flight fraction (docs/MODEL.md, "Hopping: the hybrid model").

use crate::model::groups::Groups;
use crate::model::params::BotParams;
use crate::orbit::collocation::{periodic_orbit_allowing_contact_loss, Effort};
use crate::orbit::hybrid::{hybrid_attractor_continued, State};
use crate::report::point::{FullStatus, PointReport};
pub use crate::report::regime::{HybridReport, Regime};

/// The state (theta, p, w) at tau = 0 of the collocation orbit allowing contact loss,
/// the hybrid model's first start (docs/MODEL.md, "Hopping: the hybrid model").
fn contact_lost_start(g: &Groups) -> Option<State> {
    periodic_orbit_allowing_contact_loss(g, None, Effort::REFERENCE)
        .ok()
        .map(|o| [o.theta[0], o.p[0], o.w[0]])
}

/// Fill in the hybrid model's regime of a `contact_lost` report (CLI `point` and
/// `curve`): started from `previous` (a neighbouring point's motion) when given, else
/// from the contact-lost collocation orbit, else from rest, continued in eta where the
/// direct start fails. Reports of other statuses are left as they are. Returns the
/// motion's state at tau = 0, to start the next point of a sweep.
pub fn complete_hopping(
    report: &mut PointReport,
    bot: &BotParams,
    previous: Option<State>,
) -> Option<State> {
    if report.full.status != FullStatus::ContactLost {
        return None;
    }
    let g = Groups::new(bot, report.f_hz, report.eta);
    let scale = crate::model::groups::velocity_scale_mm_s(bot, report.f_hz);
    let start = previous.or_else(|| contact_lost_start(&g));
    match hybrid_attractor_continued(&g, start) {
        Ok(orbit) => {
            report.full.hybrid = HybridReport::of_hybrid_orbit(&orbit, scale);
            Some(orbit.y0)
        }
        Err(e) => {
            report.full.hybrid = HybridReport {
                regime_message: Some(e.to_string()),
                ..HybridReport::default()
            };
            None
        }
    }
}
