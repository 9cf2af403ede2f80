//! Text that stays true after an edit: whether the bot is still the paper's prototype (the
//! experimental bands belong to that bot alone), and what changed since a preset was
//! chosen (its note no longer applies then).

use crate::format::field_text;
use crate::jobs::settings::Settings;
use crate::model::params::BotParams;
use crate::model::registry::{SettingKey, SETTINGS};

/// How close (relative) every bot parameter must be to the paper's prototype for the
/// paper's experimental bands to be drawn: 1%.
pub const PROTOTYPE_TOLERANCE: f64 = 0.01;

/// Whether every parameter of `bot` (M, L, mu, k, alpha, g) is within
/// [`PROTOTYPE_TOLERANCE`] of the paper's prototype ([`BotParams::default`]): the paper's
/// experiment (forward below 10 Hz, backward above 18 Hz) was done with that bot only.
pub fn is_paper_prototype(bot: &BotParams) -> bool {
    let p = BotParams::default();
    [
        (bot.mass_kg, p.mass_kg),
        (bot.length_m, p.length_m),
        (bot.mu, p.mu),
        (bot.stiffness_nm, p.stiffness_nm),
        (bot.alpha_rad, p.alpha_rad),
        (bot.gravity, p.gravity),
    ]
    .iter()
    .all(|(v, reference)| (v - reference).abs() <= PROTOTYPE_TOLERANCE * reference.abs())
}

/// The settings that differ between `preset` and `now`, in registry order, each as
/// "bristle stiffness k 3.5 → 4.2 mN·m" (the held amplitude only; "held amplitude η → A"
/// when the held one changed). The chart's units are not a parameter and are left out.
pub fn changes_from(preset: &Settings, now: &Settings) -> Vec<String> {
    let mut out = Vec::new();
    if preset.mode() != now.mode() {
        out.push(format!(
            "held amplitude {} → {}",
            preset.mode().held().url_key(),
            now.mode().held().url_key()
        ));
    }
    for setting in &SETTINGS {
        let key = setting.key;
        let derived =
            matches!(key, SettingKey::Eta | SettingKey::Amplitude) && key != now.mode().held();
        let (a, b) = (preset.get(key), now.get(key));
        if derived || a == b || (a - b).abs() <= 1e-9 * a.abs().max(b.abs()) {
            continue;
        }
        let name = setting.label.split(" (").next().unwrap_or(setting.label);
        let unit = setting.range.unit;
        let unit = if unit.is_empty() {
            String::new()
        } else {
            format!(" {unit}")
        };
        out.push(format!(
            "{} {} → {}{unit}",
            lower_first(name),
            field_text(a),
            field_text(b)
        ));
    }
    out
}

/// `s` with its first letter in lower case (labels start a sentence; here they do not).
fn lower_first(s: &str) -> String {
    let mut chars = s.chars();
    match chars.next() {
        Some(c) => c.to_lowercase().chain(chars).collect(),
        None => String::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The prototype and anything within 1% of it shows the bands; 2% off in any one
    /// parameter does not.
    #[test]
    fn prototype_within_one_percent() {
        let p = BotParams::default();
        assert!(is_paper_prototype(&p));
        assert!(is_paper_prototype(&BotParams {
            mass_kg: p.mass_kg * 1.009,
            ..p
        }));
        let off = [
            BotParams {
                mass_kg: p.mass_kg * 1.02,
                ..p
            },
            BotParams {
                length_m: p.length_m * 0.98,
                ..p
            },
            BotParams {
                mu: p.mu * 1.02,
                ..p
            },
            BotParams {
                stiffness_nm: p.stiffness_nm * 1.02,
                ..p
            },
            BotParams {
                alpha_rad: p.alpha_rad * 0.98,
                ..p
            },
            BotParams {
                gravity: p.gravity * 1.02,
                ..p
            },
        ];
        for bot in off {
            assert!(!is_paper_prototype(&bot), "{bot:?}");
        }
    }

    /// Moving k away from a preset names k with both values and its unit; moving f only
    /// names f (the derived amplitude is left out); moving back names nothing.
    #[test]
    fn changes_name_the_setting_and_both_values() {
        let preset = Settings::default();
        let mut now = preset.clone();
        now.set(SettingKey::Stiffness, 4.2);
        assert_eq!(
            changes_from(&preset, &now),
            vec!["bristle stiffness k 3.5 → 4.2 mN·m".to_string()]
        );
        let mut f = preset.clone();
        f.set(SettingKey::Frequency, 18.0);
        assert_eq!(
            changes_from(&preset, &f),
            vec!["shaker frequency f 21 → 18 Hz".to_string()]
        );
        now.set(SettingKey::Stiffness, 3.5);
        assert!(changes_from(&preset, &now).is_empty());
    }
}
