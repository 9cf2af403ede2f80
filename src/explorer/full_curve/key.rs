//! What the full-model curve depends on ([`FullCurveKey`]): its id, and its grid.

use super::{AxisGap, ParameterAxis, Settings};
use crate::jobs::vary::VariedParameter;
use crate::model::params::{Amplitude, BotParams, Drive};
use crate::report::sweep::SweepPoint;
use std::hash::{Hash, Hasher};

/// What the full-model curve depends on: the bot, the held amplitude and the chart's
/// frequency range; or, against another parameter, its [`ParameterAxis`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FullCurveKey {
    /// The bot (SI units); against another parameter, the current bot with that
    /// parameter's field at 0 (the curve does not depend on its current value).
    pub bot: BotParams,
    /// The amplitude held fixed along the sweep (`Eta(0)` against eta).
    pub amplitude: Amplitude,
    /// Lowest frequency of the chart (Hz); against another parameter, the fixed f.
    pub f_min_hz: f64,
    /// Highest frequency of the chart (Hz); against another parameter, the fixed f.
    pub f_max_hz: f64,
    /// None for the frequency sweep; else the parameter the curve is against.
    pub along: Option<ParameterAxis>,
}

impl FullCurveKey {
    /// The key of `settings`, whose validated bot is `bot`.
    pub fn of(settings: &Settings, bot: &BotParams) -> Self {
        FullCurveKey {
            bot: *bot,
            amplitude: settings.amplitude(),
            f_min_hz: settings.f_min_hz,
            f_max_hz: settings.f_max_hz,
            along: None,
        }
    }

    /// The key of the chart of `settings` (validated bot `bot`) against `x`: the
    /// frequency sweep ([`FullCurveKey::of`]) for f, else the sweep over `x`'s slider range.
    pub fn against(settings: &Settings, bot: &BotParams, x: VariedParameter) -> Self {
        if x == VariedParameter::Frequency {
            return FullCurveKey::of(settings, bot);
        }
        let axis = ParameterAxis::of(settings, x);
        let mut ui = settings.bot_ui();
        let bot = if ui.set(x.key(), 0.0) {
            BotParams::from_ui_unchecked(&ui)
        } else {
            *bot
        };
        FullCurveKey {
            bot,
            amplitude: axis.amplitude,
            f_min_hz: axis.freq_hz,
            f_max_hz: axis.freq_hz,
            along: Some(axis),
        }
    }

    /// The parameter the curve is against.
    pub fn x(&self) -> VariedParameter {
        self.along
            .map_or(VariedParameter::Frequency, |a| a.parameter)
    }

    /// A number naming this curve, the same for equal keys in every instance of the same
    /// build: a 52-bit hash of the key's bits, exact as an f64, so that it can tag the
    /// records crossing from a worker (a record of another curve is refused).
    pub fn id(&self) -> f64 {
        let mut h = std::collections::hash_map::DefaultHasher::new();
        let b = &self.bot;
        for v in [
            b.mass_kg,
            b.length_m,
            b.mu,
            b.stiffness_nm,
            b.alpha_rad,
            b.gravity,
            self.f_min_hz,
            self.f_max_hz,
        ] {
            v.to_bits().hash(&mut h);
        }
        match self.amplitude {
            Amplitude::Eta(e) => (0u8, e.to_bits()).hash(&mut h),
            Amplitude::ShakerMm(a) => (1u8, a.to_bits()).hash(&mut h),
        }
        // The friction limit where it is set (the paper's law keeps the ids it had): a
        // curve that differs from the last only in mu_s is another curve, its own job.
        if let Some(mu_s) = b.friction_limit {
            (2u8, mu_s.to_bits()).hash(&mut h);
        }
        // Nothing more for the frequency sweep: its ids stay what they were.
        if let Some(axis) = &self.along {
            axis.bits().hash(&mut h);
        }
        (h.finish() & ((1u64 << 52) - 1)) as f64
    }

    /// The `n`-point grid of the curve: its valid points in order and the gaps between
    /// them. For the frequency sweep the gaps (where a fixed A gives an eta out of range)
    /// are left out, as the chart always has.
    pub fn grid(&self, n: usize) -> (Vec<SweepPoint>, Vec<AxisGap>) {
        let Some(axis) = &self.along else {
            let points = self
                .frequencies(n)
                .into_iter()
                .map(|freq_hz| SweepPoint {
                    bot: self.bot,
                    drive: Drive {
                        freq_hz,
                        amplitude: self.amplitude,
                    },
                    value: freq_hz,
                })
                .collect();
            return (points, Vec::new());
        };
        let mut points = Vec::with_capacity(n);
        let mut gaps: Vec<AxisGap> = Vec::new();
        let mut in_gap = false;
        for v in axis.values(n) {
            match axis.point_at(v) {
                Ok(p) => {
                    points.push(p);
                    in_gap = false;
                }
                Err(e) => {
                    match gaps.last_mut() {
                        Some(gap) if in_gap => gap.to = v,
                        _ => gaps.push(AxisGap {
                            from: v,
                            to: v,
                            reason: e.to_string(),
                        }),
                    }
                    in_gap = true;
                }
            }
        }
        (points, gaps)
    }

    /// Frequencies of an `n`-point grid over the chart where the held amplitude gives an
    /// eta in range (a fixed A raises eta as f²).
    pub fn frequencies(&self, n: usize) -> Vec<f64> {
        let (f0, f1) = (self.f_min_hz, self.f_max_hz);
        (0..n)
            .map(|i| f0 + (f1 - f0) * i as f64 / (n - 1) as f64)
            .filter(|&f| self.amplitude.eta_at(f, self.bot.gravity).is_ok())
            .collect()
    }
}
