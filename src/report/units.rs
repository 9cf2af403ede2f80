//! The units in which mean velocities are shown: the paper's normalised w or mm/s.

use crate::model::groups::velocity_scale_mm_s;
use crate::model::params::BotParams;
use serde::Serialize;

/// Units of a mean velocity on the charts and in exports. Serialised as the URL's and the
/// page's radio-button tokens, `mm` and `w`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Units {
    /// The paper's normalised mean velocity ⟨w⟩.
    #[serde(rename = "w")]
    Normalised,
    /// Dimensional mean speed (mm/s).
    #[serde(rename = "mm")]
    MmPerS,
}

impl Units {
    /// Both units.
    pub const ALL: [Units; 2] = [Units::Normalised, Units::MmPerS];

    /// A mean velocity in these units per unit of the normalised w, for `bot` at the
    /// frequency `freq_hz`: 1 in normalised units, eps Omega L chi in mm/s.
    pub fn per_normalised_w(self, bot: &BotParams, freq_hz: f64) -> f64 {
        match self {
            Units::Normalised => 1.0,
            Units::MmPerS => velocity_scale_mm_s(bot, freq_hz),
        }
    }

    /// The chart's y-axis title in these units.
    pub fn axis_title(self) -> &'static str {
        match self {
            Units::Normalised => "normalised mean velocity ⟨w⟩",
            Units::MmPerS => "mean speed (mm/s)",
        }
    }

    /// The token in the URL and on the page (`mm` or `w`), as serialised.
    pub fn token(self) -> &'static str {
        match self {
            Units::Normalised => "w",
            Units::MmPerS => "mm",
        }
    }

    /// The units whose token is `token`.
    pub fn from_token(token: &str) -> Option<Units> {
        Units::ALL.into_iter().find(|u| u.token() == token)
    }

    /// What follows a speed in these units in a read-out: " mm/s", or nothing for w.
    pub fn suffix(self) -> &'static str {
        match self {
            Units::Normalised => "",
            Units::MmPerS => " mm/s",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_are_the_serialised_names() {
        for u in Units::ALL {
            let json = serde_json::to_string(&u).unwrap_or_default();
            assert_eq!(json, format!("\"{}\"", u.token()));
            assert_eq!(Units::from_token(u.token()), Some(u));
        }
    }
}
