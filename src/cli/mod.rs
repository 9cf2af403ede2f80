//! Command-line argument parsing into validated parameters (pure: no I/O, no exit).

use crate::error::ParamError;
use crate::model::params::{Amplitude, BotParams, ParamSpec, AMPLITUDE, ANGLE, ETA, FREQUENCY};
use crate::model::params::{FRICTION, GRAVITY, LENGTH, MASS, STIFFNESS};
use crate::report::sweep::{linear_frequencies, MAX_SWEEP_POINTS};
use std::fmt;

/// What the user asked for.
#[derive(Debug, Clone, PartialEq)]
pub enum Command {
    Help,
    Point {
        bot: BotParams,
        freq_hz: f64,
        amplitude: Amplitude,
        /// Also solve by shooting (RK4) and report both.
        check: bool,
        /// Include the orbit samples.
        orbit: bool,
        /// Also compute the largest eta that keeps contact at this frequency.
        contact_limit: bool,
    },
    Curve {
        bot: BotParams,
        amplitude: Amplitude,
        frequencies: Vec<f64>,
    },
}

/// A command line that cannot be run; the message is one line.
#[derive(Debug, Clone, PartialEq)]
pub enum CliError {
    UnknownCommand(String),
    UnknownFlag { command: String, flag: String },
    MissingValue(String),
    NotANumber { flag: String, text: String },
    Repeated(String),
    Invalid { flag: String, error: ParamError },
    Amplitude(String),
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CliError::UnknownCommand(c) => write!(
                f,
                "unknown command '{}': expected 'point' or 'curve' (see --help)",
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
            CliError::Amplitude(msg) => write!(f, "{msg}"),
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

/// A numeric flag: its name on the command line and the parameter it sets.
struct Flag {
    flag: &'static str,
    spec: Option<ParamSpec>,
}

const BOT_FLAGS: [Flag; 9] = [
    Flag {
        flag: "--mass-g",
        spec: Some(MASS),
    },
    Flag {
        flag: "--length-mm",
        spec: Some(LENGTH),
    },
    Flag {
        flag: "--mu",
        spec: Some(FRICTION),
    },
    Flag {
        flag: "--stiffness-mnm",
        spec: Some(STIFFNESS),
    },
    Flag {
        flag: "--alpha-deg",
        spec: Some(ANGLE),
    },
    Flag {
        flag: "--gravity",
        spec: Some(GRAVITY),
    },
    Flag {
        flag: "--freq-hz",
        spec: Some(FREQUENCY),
    },
    Flag {
        flag: "--eta",
        spec: Some(ETA),
    },
    Flag {
        flag: "--amplitude-mm",
        spec: Some(AMPLITUDE),
    },
];

const CURVE_FLAGS: [Flag; 3] = [
    Flag {
        flag: "--f-min-hz",
        spec: None,
    },
    Flag {
        flag: "--f-max-hz",
        spec: None,
    },
    Flag {
        flag: "--points",
        spec: None,
    },
];

/// The help text: every flag with its unit, range and default.
pub fn help() -> String {
    let mut s = String::from(
        "bristlebot: mean drift of a bristle bot on a vertically vibrating shaker\n\
         \n\
         USAGE:\n\
         \x20 bristlebot point [BOT FLAGS] [--freq-hz F] (--eta E | --amplitude-mm A) [--check] [--orbit]\n\
         \x20 bristlebot curve --f-min-hz F1 --f-max-hz F2 --points N [BOT FLAGS] (--eta E | --amplitude-mm A)\n\
         \x20 bristlebot --help\n\
         \n\
         point prints one JSON object: the dimensionless groups, both inversion frequencies, the\n\
         paper's w* and the loaded linearisation's w*_loaded at f, and the full nonlinear model's\n\
         periodic orbit under \"full\" (mean_w and mean_velocity_mm_s are null when contact is lost).\n\
         curve prints CSV, one row per frequency, holding eta or A fixed as given.\n\
         mean_w is <w> in the paper's normalisation: mean_w / eta^2 -> w_star_loaded as eta -> 0.\n\
         \n\
         FLAGS (ranges inclusive; default = the paper's prototype):\n",
    );
    for f in &BOT_FLAGS {
        if let Some(spec) = f.spec {
            let default = match spec.name {
                "eta" | "amplitude" => "one of --eta / --amplitude-mm is required".to_string(),
                _ => format!("default {}", spec.default),
            };
            let unit = if spec.unit.is_empty() {
                String::new()
            } else {
                format!(" [{}]", spec.unit)
            };
            s.push_str(&format!(
                "  {:<17} {}{unit}; {} to {}; {default}\n",
                f.flag, spec.meaning, spec.min, spec.max
            ));
        }
    }
    s.push_str(&format!(
        "  {:<17} lowest frequency of the curve [Hz]; {} to {}\n\
         \x20 {:<17} highest frequency of the curve [Hz]; above --f-min-hz, up to {}\n\
         \x20 {:<17} number of evenly spaced frequencies; 2 to {}\n\
         \x20 {:<17} point only: also solve by RK4 shooting and report it under \"check\"\n\
         \x20 {:<17} point only: include the orbit samples (tau, theta, p, w, n) under \"orbit\"\n\
         \x20 {:<17} point only: also find the largest eta (and A) that keeps contact at this f\n\
         \n\
         Exit status: 0 on success, 2 on bad input (one line on stderr).\n",
        "--f-min-hz",
        FREQUENCY.min,
        FREQUENCY.max,
        "--f-max-hz",
        FREQUENCY.max,
        "--points",
        MAX_SWEEP_POINTS,
        "--check",
        "--orbit",
        "--contact-limit",
    ));
    s
}

fn parse_number(flag: &str, text: &str) -> Result<f64, CliError> {
    text.trim()
        .parse::<f64>()
        .map_err(|_| CliError::NotANumber {
            flag: flag.to_string(),
            text: text.to_string(),
        })
}

/// Parse the arguments after the program name.
pub fn parse<S: AsRef<str>>(args: &[S]) -> Result<Command, CliError> {
    let args: Vec<&str> = args.iter().map(|a| a.as_ref()).collect();
    let Some(&command) = args.first() else {
        return Ok(Command::Help);
    };
    if matches!(command, "--help" | "-h" | "help") {
        return Ok(Command::Help);
    }
    let is_curve = match command {
        "point" => false,
        "curve" => true,
        other => return Err(CliError::UnknownCommand(other.to_string())),
    };
    let mut values: Vec<(&'static str, f64)> = Vec::new();
    let (mut check, mut orbit, mut contact_limit) = (false, false, false);
    let mut i = 1;
    while i < args.len() {
        let arg = args[i];
        if matches!(arg, "--help" | "-h") {
            return Ok(Command::Help);
        }
        if !is_curve && matches!(arg, "--check" | "--orbit" | "--contact-limit") {
            match arg {
                "--check" => check = true,
                "--orbit" => orbit = true,
                _ => contact_limit = true,
            }
            i += 1;
            continue;
        }
        let (name, inline) = match arg.split_once('=') {
            Some((n, v)) if n.starts_with("--") => (n, Some(v)),
            _ => (arg, None),
        };
        let known = BOT_FLAGS
            .iter()
            .chain(if is_curve { &CURVE_FLAGS[..] } else { &[] })
            .find(|f| f.flag == name)
            .ok_or_else(|| CliError::UnknownFlag {
                command: command.to_string(),
                flag: name.to_string(),
            })?;
        let text = match inline {
            Some(v) => v,
            None => {
                i += 1;
                *args
                    .get(i)
                    .ok_or_else(|| CliError::MissingValue(known.flag.to_string()))?
            }
        };
        if values.iter().any(|(f, _)| *f == known.flag) {
            return Err(CliError::Repeated(known.flag.to_string()));
        }
        values.push((known.flag, parse_number(known.flag, text)?));
        i += 1;
    }
    let get = |flag: &str| values.iter().find(|(f, _)| *f == flag).map(|(_, v)| *v);
    let checked = |flag: &'static str, spec: ParamSpec| -> Result<f64, CliError> {
        spec.check(get(flag).unwrap_or(spec.default))
            .map_err(|error| CliError::Invalid {
                flag: flag.to_string(),
                error,
            })
    };
    let mass = checked("--mass-g", MASS)?;
    let length = checked("--length-mm", LENGTH)?;
    let mu = checked("--mu", FRICTION)?;
    let stiffness = checked("--stiffness-mnm", STIFFNESS)?;
    let alpha = checked("--alpha-deg", ANGLE)?;
    let gravity = checked("--gravity", GRAVITY)?;
    let bot = BotParams::from_ui(mass, length, mu, stiffness, alpha, gravity).map_err(|error| {
        CliError::Invalid {
            flag: "--stiffness-mnm".to_string(),
            error,
        }
    })?;
    let amplitude = match (get("--eta"), get("--amplitude-mm")) {
        (Some(_), Some(_)) => {
            return Err(CliError::Amplitude(
                "give the shaker amplitude once: either --eta or --amplitude-mm, not both".into(),
            ))
        }
        (None, None) => {
            return Err(CliError::Amplitude(
                "the shaker amplitude is missing: give --eta E (dimensionless, -5 to 5) or \
                 --amplitude-mm A (mm)"
                    .into(),
            ))
        }
        (Some(_), None) => Amplitude::Eta(checked("--eta", ETA)?),
        (None, Some(_)) => Amplitude::ShakerMm(checked("--amplitude-mm", AMPLITUDE)?),
    };
    if is_curve {
        if get("--freq-hz").is_some() {
            return Err(CliError::UnknownFlag {
                command: "curve".into(),
                flag: "--freq-hz (use --f-min-hz/--f-max-hz)".into(),
            });
        }
        let need =
            |flag: &'static str| get(flag).ok_or_else(|| CliError::MissingValue(flag.into()));
        let f_min = need("--f-min-hz")?;
        let f_max = need("--f-max-hz")?;
        let points = need("--points")?;
        if !(points.fract() == 0.0 && (2.0..=MAX_SWEEP_POINTS as f64).contains(&points)) {
            return Err(CliError::Invalid {
                flag: "--points".into(),
                error: ParamError::OutOfRange {
                    name: "points",
                    value: points,
                    min: 2.0,
                    max: MAX_SWEEP_POINTS as f64,
                    unit: "",
                },
            });
        }
        let frequencies = linear_frequencies(f_min, f_max, points as usize).map_err(|error| {
            CliError::Invalid {
                flag: if !(FREQUENCY.min..=FREQUENCY.max).contains(&f_min) {
                    "--f-min-hz".into()
                } else {
                    "--f-max-hz".into()
                },
                error,
            }
        })?;
        // Each frequency's eta must be in range too (fixed A raises eta as f²).
        for &f in &frequencies {
            amplitude
                .eta_at(f, bot.gravity)
                .map_err(|error| CliError::Invalid {
                    flag: "--amplitude-mm".into(),
                    error,
                })?;
        }
        Ok(Command::Curve {
            bot,
            amplitude,
            frequencies,
        })
    } else {
        let freq_hz = checked("--freq-hz", FREQUENCY)?;
        amplitude
            .eta_at(freq_hz, bot.gravity)
            .map_err(|error| CliError::Invalid {
                flag: "--amplitude-mm".into(),
                error,
            })?;
        Ok(Command::Point {
            bot,
            freq_hz,
            amplitude,
            check,
            orbit,
            contact_limit,
        })
    }
}
