//! The travel view's lanes from the session: the bot at its current frequency and at the
//! "compare with" frequency f2, each with its full model's mean speed or why it has none.

use super::readouts::LimitKind;
use super::Session;
use crate::draw::animation::BotMotion;
use crate::draw::travel::{Lane, LaneStart, Standstill};
use crate::model::groups::velocity_scale_mm_s;
use crate::model::params::Drive;
use crate::orbit::collocation::Effort;
use crate::report::point::{evaluate_point_with_effort, FullStatus, PointReport};

/// Why there is no speed, from a point's full-model status (solved with the friction
/// limit `friction_limit`, None for the paper's law).
fn standstill(point: &PointReport, friction_limit: Option<f64>) -> Result<f64, Standstill> {
    if let Some(kind) = LimitKind::of(point, friction_limit) {
        return Err(match kind {
            LimitKind::UnboundedForce => Standstill::ForceBalanceSingular,
            LimitKind::Jamming => Standstill::Jamming,
            LimitKind::BristleReachesShaker => Standstill::BristleReachesShaker,
        });
    }
    match (point.full.status, point.full.mean_velocity_mm_s) {
        (FullStatus::Ok, Some(v)) if v.is_finite() => Ok(v),
        (FullStatus::ContactLost, _) => {
            crate::explorer::readouts::hopping_speed(point).ok_or(Standstill::ContactLost)
        }
        (FullStatus::Invalid, _) => Err(Standstill::OutOfRange),
        (FullStatus::ForceBalanceSingular | FullStatus::Jamming, _) => {
            Err(Standstill::ForceBalanceSingular)
        }
        _ => Err(Standstill::NotConverged),
    }
}

/// The lane at the session's own frequency, from its current point.
pub fn main_lane(session: &Session) -> Lane {
    Lane {
        motion: session.motion().clone(),
        speed_mm_s: standstill(&session.readouts().point, session.bot().friction_limit),
        name: "f",
        from_rest: None,
        start: LaneStart::default(),
    }
}

/// The lane at f2 for the session's bot and held amplitude: one full-model point.
pub fn compare_lane(session: &Session, f2: f64) -> Lane {
    let bot = session.bot();
    let drive = Drive {
        freq_hz: f2,
        amplitude: session.settings().amplitude(),
    };
    let evaluated = evaluate_point_with_effort(
        bot,
        session.summary(),
        &drive,
        None,
        Effort::INTERACTIVE_REFERENCE,
    );
    let (motion, speed) = match evaluated {
        Ok((point, orbit)) => (
            BotMotion::new(
                bot,
                f2,
                point.amplitude_mm,
                orbit.as_ref(),
                velocity_scale_mm_s(bot, f2),
            ),
            standstill(&point, bot.friction_limit),
        ),
        Err(_) => (
            BotMotion::new(bot, f2, 0.0, None, velocity_scale_mm_s(bot, f2)),
            Err(Standstill::OutOfRange),
        ),
    };
    Lane {
        motion,
        speed_mm_s: speed,
        name: "f₂",
        from_rest: None,
        start: LaneStart::default(),
    }
}
