//! Why a command line cannot be run, in one line.

use crate::error::ParamError;
use std::fmt;

/// A command line that cannot be run; the message is one line.
#[derive(Debug, Clone, PartialEq)]
pub enum CliError {
    /// The first argument is not `point`, `curve`, `inversion`, `design`, `sensitivities`,
    /// `map`, `optimize` or `--help`.
    UnknownCommand(String),
    /// A flag the command does not take.
    UnknownFlag {
        /// The command (`point` or `curve`).
        command: String,
        /// The flag as given.
        flag: String,
    },
    /// The flag needs a value and none follows.
    MissingValue(String),
    /// The flag's value does not parse as a number.
    NotANumber {
        /// The flag.
        flag: String,
        /// Its value as given.
        text: String,
    },
    /// The flag is given more than once.
    Repeated(String),
    /// The flag's value is out of range or impossible.
    Invalid {
        /// The flag.
        flag: String,
        /// What is wrong with its value.
        error: ParamError,
    },
    /// The shaker amplitude is given twice (as eta and A) or not at all.
    Amplitude(String),
    /// The optimiser's request is unusable (its message names the flag).
    Optimize(String),
    /// A flag names a parameter the command cannot take (`design --solve-for`).
    UnknownParameter {
        /// The flag.
        flag: String,
        /// The name as given.
        name: String,
    },
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CliError::UnknownCommand(c) => write!(
                f,
                "unknown command '{}': expected 'point', 'curve', 'inversion', 'design', 'sensitivities', 'map' or 'optimize' (see --help)",
                one_line(c)
            ),
            CliError::UnknownFlag { command, flag } => write!(
                f,
                "unknown flag '{}' for '{command}' (see --help)",
                one_line(flag)
            ),
            CliError::MissingValue(flag) => write!(f, "{flag} needs a value"),
            CliError::NotANumber { flag, text } => {
                write!(f, "{flag}: '{}' is not a number", one_line(text))
            }
            CliError::Repeated(flag) => write!(f, "{flag} is given more than once"),
            CliError::Invalid { flag, error } => write!(f, "{flag}: {error}"),
            CliError::Amplitude(msg) | CliError::Optimize(msg) => write!(f, "{msg}"),
            CliError::UnknownParameter { flag, name } => write!(
                f,
                "{flag}: '{}' is not one of stiffness-mnm, alpha-deg, length-mm, mass-g",
                one_line(name)
            ),
        }
    }
}

impl std::error::Error for CliError {}

/// Shorten and flatten user text quoted in an error so the message stays one short line.
fn one_line(text: &str) -> String {
    let flat: String = text
        .chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect();
    if flat.chars().count() > 60 {
        format!("{}...", flat.chars().take(60).collect::<String>())
    } else {
        flat
    }
}
