//! The `sensitivities` command: how f_inv,loaded, the full model's first crossing and the
//! peak forward speed change for +10% of each of k, alpha, L, M and mu, as one JSON object
//! ([`crate::report::sensitivity`]).

use super::{CliError, DesignCommand, Given};
use crate::model::params::{Amplitude, BotParams};
use crate::model::registry::SettingKey;
use crate::report::sensitivity::{sensitivities, SensitivityRequest};

impl Given {
    /// `sensitivities`: the bot flags (a valid bot), the held amplitude and the range.
    pub(super) fn sensitivities(&self, amplitude: Amplitude) -> Result<DesignCommand, CliError> {
        let (f_min_hz, f_max_hz) = self.range()?;
        let bot = self.bot_ui()?;
        BotParams::from_ui_values(&bot).map_err(|error| CliError::Invalid {
            flag: SettingKey::Stiffness.cli_flag().into(),
            error,
        })?;
        Ok(DesignCommand::Sensitivities(SensitivityRequest {
            bot,
            amplitude,
            f_min_hz,
            f_max_hz,
        }))
    }
}

/// `bristlebot sensitivities`: the table of `request` as pretty JSON
/// ([`crate::report::sensitivity::SensitivityReport`]); `Err` is the one-line reason for
/// invalid input.
pub fn sensitivities_json(request: &SensitivityRequest) -> Result<String, String> {
    let report = sensitivities(request, &mut |_| {}).map_err(|e| e.to_string())?;
    serde_json::to_string_pretty(&report)
        .map(|s| s + "\n")
        .map_err(|e| format!("internal error: {e}"))
}
