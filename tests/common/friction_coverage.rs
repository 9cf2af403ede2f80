//! The coverage of the friction limit: random bots and drives over the sliders' ranges
//! (as the coverage sample, tests/common/coverage_sample.rs, with eta up to 2) with the
//! friction limit mu_s = 0.4, each solved through the CLI's `point` path, and each
//! outcome classified: a motion (a mean velocity in contact, hopping or irregular), or
//! jamming with the condition mu_s >= tan(alpha + phi) checked on the values the verdict
//! gives at its point, or the bristle reaching 90 deg; anything else is a failure of the
//! coverage. Used by examples/coverage_friction_limit.rs and tests/friction_limit.rs.

use super::coverage_sample::{cost_of, Xorshift};
use bristlebot::report::hopping::complete_regime;
use bristlebot::report::point::{complete_contact_lost_n_min, evaluate_point, FullStatus};
use bristlebot::{BotParams, Drive};

/// The friction limit of the sample: a dry friction coefficient of paper on metal
/// (docs/MODEL.md, "Friction that saturates").
pub const FRICTION_LIMIT: f64 = 0.4;

/// The rounding of a verdict's printed tan(alpha + phi) (4 decimals) and angle (2
/// decimals of a degree): half a unit of the last digit of each, the angle's through the
/// derivative sec² of tan at it.
fn printed_rounding(angle_deg: f64) -> f64 {
    let sec2 = 1.0 / angle_deg.to_radians().cos().powi(2);
    0.5e-4 + sec2 * (0.5e-2_f64).to_radians()
}

/// What became of one point.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// A mean velocity: the orbit in contact, or the hybrid model's regime (`ok`,
    /// `contact`, `hopping`, `irregular`), with `<w>`.
    Motion { regime: &'static str, mean_w: f64 },
    /// Jamming, with the values its verdict gives at its point: mu_s, tan(alpha + phi)
    /// and the angle (deg), which satisfy mu_s >= tan(alpha + phi) (checked).
    Jamming {
        friction_limit: f64,
        tan_angle: f64,
        angle_deg: f64,
    },
    /// The bristle angle alpha + phi reaches 90 deg (the angle, deg).
    ReachesShaker { angle_deg: f64 },
    /// Bristles that collapse under the weight: no bot to solve.
    Invalid,
    /// Anything else: the status and its message (a failure of the coverage).
    Other { status: String, message: String },
}

impl Outcome {
    /// Whether the outcome is one the coverage allows: a motion, jamming with its
    /// condition, the bristle reaching 90 deg, or no bot at all.
    pub fn is_accounted_for(&self) -> bool {
        !matches!(self, Outcome::Other { .. })
    }
}

/// The number after `key` in `text` (up to the next space, comma or parenthesis).
fn number_after(text: &str, key: &str) -> Option<f64> {
    let rest = &text[text.find(key)? + key.len()..];
    let end = rest.find([' ', ',', ')', ';']).unwrap_or(rest.len());
    rest[..end].parse().ok()
}

/// A jamming verdict's values read from its message, checked: the angle's tangent is the
/// tan(alpha + phi) given (to the printed rounding) and mu_s is at least it.
fn jamming_in(message: &str) -> Option<Outcome> {
    if !message.contains("jamming") {
        return None;
    }
    let friction_limit = number_after(message, "mu_s = ")?;
    let tan_angle = number_after(message, "tan(alpha + phi) = ")?;
    let angle_deg = number_after(message, "alpha + phi = ")?;
    let consistent =
        (angle_deg.to_radians().tan() - tan_angle).abs() <= printed_rounding(angle_deg);
    // alpha + phi between 0 and 90 deg, the model's geometry, and the condition there.
    let condition = (0.0..90.0).contains(&angle_deg) && friction_limit >= tan_angle;
    (consistent && condition).then_some(Outcome::Jamming {
        friction_limit,
        tan_angle,
        angle_deg,
    })
}

/// A 90-degree verdict read from its message: the angle it gives, at least 90 deg.
fn reaches_shaker_in(message: &str) -> Option<Outcome> {
    if !message.contains("the body would reach the shaker") {
        return None;
    }
    let angle_deg = number_after(message, "alpha + phi reaches ")?;
    (angle_deg >= 90.0).then_some(Outcome::ReachesShaker { angle_deg })
}

/// One point through the CLI's `point` path (`evaluate_point`, the n_min of a contact-lost
/// point by shooting, `complete_regime`), classified.
pub fn outcome(bot: &BotParams, drive: &Drive) -> Outcome {
    let Ok((mut report, _)) = evaluate_point(bot, drive, None) else {
        return Outcome::Invalid;
    };
    complete_contact_lost_n_min(&mut report, bot);
    complete_regime(&mut report, bot, None);
    let full = &report.full;
    match (full.status, full.mean_w, full.hybrid.regime) {
        (FullStatus::Ok, Some(w), _) => {
            return Outcome::Motion {
                regime: "contact",
                mean_w: w,
            }
        }
        (FullStatus::ContactLost, _, Some(regime)) => {
            if let Some(w) = full.hybrid.regime_mean_w {
                return Outcome::Motion {
                    regime: regime.as_str(),
                    mean_w: w,
                };
            }
        }
        _ => {}
    }
    let messages = [
        full.message.as_deref(),
        full.hybrid.regime_message.as_deref(),
    ];
    let named = match full.status {
        FullStatus::Jamming => messages.iter().flatten().find_map(|m| jamming_in(m)),
        FullStatus::BristleReachesShaker => {
            messages.iter().flatten().find_map(|m| reaches_shaker_in(m))
        }
        // No regime past contact loss: the hybrid model's reason.
        FullStatus::ContactLost => full
            .hybrid
            .regime_message
            .as_deref()
            .and_then(|m| jamming_in(m).or_else(|| reaches_shaker_in(m))),
        _ => None,
    };
    named.unwrap_or_else(|| Outcome::Other {
        status: full.status.to_string(),
        message: messages
            .iter()
            .flatten()
            .copied()
            .collect::<Vec<_>>()
            .join(" | "),
    })
}

/// The sample of seed `seed`: random bots and drives over the sliders' ranges
/// ([`Xorshift::point`]) with the friction limit [`FRICTION_LIMIT`].
pub fn sample(seed: u64, size: usize) -> Vec<(BotParams, Drive)> {
    let mut rng = Xorshift::seeded(seed);
    (0..size)
        .map(|_| {
            let (bot, drive) = rng.point();
            let bot = BotParams {
                friction_limit: Some(FRICTION_LIMIT),
                ..bot
            };
            (bot, drive)
        })
        .collect()
}

/// The figures of a run: points with a motion, jamming, the bristle reaching 90 deg, no
/// bot, and the others (each printed), with the CPU time of the costliest point.
#[derive(Debug, Default)]
pub struct Figures {
    pub motion: usize,
    pub jamming: usize,
    pub reaches_shaker: usize,
    pub invalid: usize,
    pub other: usize,
    pub costliest_seconds: f64,
}

impl Figures {
    /// The valid points (those with a bot).
    pub fn valid(&self) -> usize {
        self.motion + self.jamming + self.reaches_shaker + self.other
    }

    /// The fraction of the valid points with a motion.
    pub fn motion_fraction(&self) -> f64 {
        self.motion as f64 / self.valid().max(1) as f64
    }
}

/// Run the sample of `seed` and `size`, printing every point that is not a motion (its
/// index, bot, drive and verdict) and, with `every`, every point; returns the figures.
pub fn run(seed: u64, size: usize, every: bool) -> Figures {
    let mut figures = Figures::default();
    for (i, (bot, drive)) in sample(seed, size).into_iter().enumerate() {
        let (outcome, seconds) = cost_of(|| outcome(&bot, &drive));
        figures.costliest_seconds = figures.costliest_seconds.max(seconds);
        match &outcome {
            Outcome::Motion { .. } => figures.motion += 1,
            Outcome::Jamming { .. } => figures.jamming += 1,
            Outcome::ReachesShaker { .. } => figures.reaches_shaker += 1,
            Outcome::Invalid => figures.invalid += 1,
            Outcome::Other { .. } => figures.other += 1,
        }
        let shown = every || !matches!(outcome, Outcome::Motion { .. } | Outcome::Invalid);
        if shown {
            println!("point {i} ({seconds:.2} s): {bot:?} {drive:?}: {outcome:?}");
        }
    }
    figures
}
