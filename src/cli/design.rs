//! Running the design commands: `inversion` (the full model's crossings) and `design`
//! (solve one parameter for a target crossing), each printing one JSON object.

use crate::model::params::{Amplitude, BotParams};
use crate::report::design::{solve_design, DesignError, DesignRequest};
use crate::report::inversion::{bracketing_grid, full_inversion, BRACKETING_POINTS};

/// What `design` gives: its JSON (the solved design), or the one-line reason why no value
/// does it (exit status 2).
#[derive(Debug, Clone, PartialEq)]
pub enum DesignOutcome {
    /// The design as pretty JSON, newline-terminated.
    Solved(String),
    /// No value of the parameter puts the first crossing at the target.
    Unsolved(DesignError),
}

/// `bristlebot inversion`: the full model's crossings over f_min to f_max (Hz) on the
/// page's bracketing grid, as pretty JSON ([`crate::report::inversion::InversionReport`]);
/// `Err` is the one-line reason for invalid input.
pub fn inversion_json(
    bot: &BotParams,
    amplitude: Amplitude,
    range: (f64, f64),
) -> Result<String, String> {
    let grid = bracketing_grid(bot, amplitude, range, BRACKETING_POINTS);
    let report = full_inversion(bot, amplitude, grid).map_err(|e| e.to_string())?;
    serde_json::to_string_pretty(&report)
        .map(|s| s + "\n")
        .map_err(|e| format!("internal error: {e}"))
}

/// `bristlebot design`: solve `request` ([`solve_design`]).
pub fn design_json(request: &DesignRequest) -> DesignOutcome {
    match solve_design(request, &mut |_| {}) {
        Ok(design) => match serde_json::to_string_pretty(&design) {
            Ok(s) => DesignOutcome::Solved(s + "\n"),
            Err(e) => DesignOutcome::Unsolved(DesignError::Param(
                crate::error::ParamError::Amplitude(format!("internal error: {e}")),
            )),
        },
        Err(e) => DesignOutcome::Unsolved(e),
    }
}
