//! Command-line argument parsing into validated parameters (pure: no I/O, no exit). The
//! setting flags, their ranges and defaults come from the registry
//! ([`crate::model::registry`]).

mod design;
mod error;
mod help;
mod map;
mod optimize;
mod sensitivity;
mod vary;

pub use design::{design_json, inversion_json, DesignOutcome};
pub use error::CliError;
pub use help::help;
pub use map::{MapCommand, X_FLAG, Y_FLAG};
pub use optimize::{OptimizeCommand, OptimizeFrequency};
pub use sensitivity::sensitivities_json;
pub use vary::{VaryRequest, FROM_FLAG, TO_FLAG, VARY_FLAG};

use crate::error::ParamError;
use crate::model::params::{Amplitude, BotParams, BotUi, FREQUENCY};
use crate::model::registry::{SettingKey, ABSENT};
use crate::report::design::{DesignParameter, DesignRequest};
use crate::report::sweep::{linear_frequencies, MAX_SWEEP_POINTS};

/// What the user asked for.
#[derive(Debug, Clone, PartialEq)]
pub enum Command {
    /// Print the help text.
    Help,
    /// All three models at one operating point, as JSON.
    Point {
        /// The bot.
        bot: BotParams,
        /// Shaker frequency f (Hz).
        freq_hz: f64,
        /// The shaker amplitude as given.
        amplitude: Amplitude,
        /// Also solve by shooting (RK4) and report both.
        check: bool,
        /// Include the orbit samples.
        orbit: bool,
        /// Also compute the largest eta that keeps contact at this frequency.
        contact_limit: bool,
        /// Also list every orbit in contact and every stable hopping motion at this
        /// frequency with its stability
        /// (`--all-orbits`, [`crate::report::orbits::all_motions`]).
        all_orbits: bool,
    },
    /// A frequency sweep, as CSV.
    Curve {
        /// The bot.
        bot: BotParams,
        /// The shaker amplitude held along the sweep.
        amplitude: Amplitude,
        /// The sweep's frequencies (Hz).
        frequencies: Vec<f64>,
    },
}

/// A design command: `inversion`, `design` or `sensitivities` (kept apart from [`Command`], whose variants
/// callers match exhaustively).
#[derive(Debug, Clone, PartialEq)]
pub enum DesignCommand {
    /// The full model's inversion frequencies over a frequency range, as JSON.
    Inversion {
        /// The bot.
        bot: BotParams,
        /// The shaker amplitude held along the range.
        amplitude: Amplitude,
        /// Lowest frequency searched (Hz).
        f_min_hz: f64,
        /// Highest frequency searched (Hz).
        f_max_hz: f64,
    },
    /// Solve one parameter for a target first crossing, as JSON.
    Design(DesignRequest),
    /// The changes of f_inv,loaded, the first crossing and the peak speed for +10% of
    /// each of k, alpha, L, M, mu, as JSON.
    Sensitivities(crate::report::sensitivity::SensitivityRequest),
}

/// Any command line: one of [`Command`] or of [`DesignCommand`].
#[derive(Debug, Clone, PartialEq)]
pub enum Invocation {
    /// `point`, `curve` or help.
    Run(Command),
    /// `inversion`, `design` or `sensitivities`.
    Design(DesignCommand),
    /// `curve --vary`: the curve against any parameter.
    Vary(VaryRequest),
    /// `map`: the full model over two parameters, as CSV.
    Map(MapCommand),
    /// `optimize`: the fastest drift over one to three parameters, as JSON.
    Optimize(OptimizeCommand),
}

/// The flag giving the target of `design` (Hz).
pub const TARGET_FLAG: &str = "--target-f-inv-hz";
/// The flag naming the parameter `design` solves for.
pub const SOLVE_FOR_FLAG: &str = "--solve-for";

/// The `point` flag that adds `orbits`: every orbit in contact with its stability.
pub const ALL_ORBITS_FLAG: &str = "--all-orbits";

/// The flag giving the number of frequencies of a curve.
pub const POINTS_FLAG: &str = "--points";

/// Which command runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Point,
    Curve,
    Inversion,
    Design,
    Sensitivities,
    Map,
    Optimize,
}

impl Kind {
    /// Whether the command takes the chart range flags (`--f-min-hz`, `--f-max-hz`).
    fn takes_range(self) -> bool {
        !matches!(self, Kind::Point | Kind::Map | Kind::Optimize)
    }
}

/// A flag that takes a number.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum ValueFlag {
    Setting(SettingKey),
    Points,
    Target,
    /// `curve --vary`'s first value.
    From,
    /// `curve --vary`'s last value.
    To,
    /// `optimize --at-freq-hz`.
    AtFrequency,
    /// `optimize --min-n`.
    MinN,
    /// `optimize --max-loaded-angle-deg`.
    MaxLoadedAngle,
}

impl ValueFlag {
    /// The flag called `name`, if `kind` takes it: a setting's flag (the chart range only
    /// for `curve`), or `--points` for `curve`.
    fn named(kind: Kind, name: &str) -> Option<ValueFlag> {
        if kind == Kind::Curve && name == POINTS_FLAG {
            return Some(ValueFlag::Points);
        }
        if kind == Kind::Curve && name == FROM_FLAG {
            return Some(ValueFlag::From);
        }
        if kind == Kind::Curve && name == TO_FLAG {
            return Some(ValueFlag::To);
        }
        if kind == Kind::Design && name == TARGET_FLAG {
            return Some(ValueFlag::Target);
        }
        if kind == Kind::Optimize {
            match name {
                optimize::AT_FREQ_FLAG => return Some(ValueFlag::AtFrequency),
                optimize::MIN_N_FLAG => return Some(ValueFlag::MinN),
                optimize::MAX_ANGLE_FLAG => return Some(ValueFlag::MaxLoadedAngle),
                _ => {}
            }
        }
        let key = SettingKey::from_cli_flag(name)?;
        let chart_range = matches!(
            key,
            SettingKey::ChartMinFrequency | SettingKey::ChartMaxFrequency
        );
        let frequency = key == SettingKey::Frequency;
        let allowed = if chart_range {
            kind.takes_range()
        } else {
            !frequency || matches!(kind, Kind::Point | Kind::Curve | Kind::Map)
        };
        allowed.then_some(ValueFlag::Setting(key))
    }

    fn text(self) -> &'static str {
        match self {
            ValueFlag::Setting(key) => key.cli_flag(),
            ValueFlag::Points => POINTS_FLAG,
            ValueFlag::Target => TARGET_FLAG,
            ValueFlag::From => FROM_FLAG,
            ValueFlag::To => TO_FLAG,
            ValueFlag::AtFrequency => optimize::AT_FREQ_FLAG,
            ValueFlag::MinN => optimize::MIN_N_FLAG,
            ValueFlag::MaxLoadedAngle => optimize::MAX_ANGLE_FLAG,
        }
    }
}

/// The flags of one command line, read but not yet checked against their ranges.
#[derive(Debug, Default)]
struct Given {
    values: Vec<(ValueFlag, f64)>,
    check: bool,
    orbit: bool,
    contact_limit: bool,
    all_orbits: bool,
    solve_for: Option<String>,
    /// `curve --vary NAME`.
    vary: Option<String>,
    /// `map`'s `--x` and `--y` specs, as given.
    map_axes: (Option<String>, Option<String>),
    /// `optimize --objective NAME`.
    objective: Option<String>,
    /// `optimize --band-hz FROM:TO`.
    band: Option<String>,
    /// `optimize --allow-hopping`.
    allow_hopping: bool,
}

/// The name after `flag` (as `--solve-for NAME`) into `slot`: missing or repeated is an error.
fn read_name<'a>(
    rest: &mut impl Iterator<Item = &'a &'a str>,
    flag: &str,
    slot: &mut Option<String>,
) -> Result<(), CliError> {
    let name = rest
        .next()
        .ok_or_else(|| CliError::MissingValue(flag.into()))?;
    if slot.replace(name.to_string()).is_some() {
        return Err(CliError::Repeated(flag.into()));
    }
    Ok(())
}

fn parse_number(flag: &str, text: &str) -> Result<f64, CliError> {
    text.trim()
        .parse::<f64>()
        .map_err(|_| CliError::NotANumber {
            flag: flag.to_string(),
            text: text.to_string(),
        })
}

fn invalid(flag: &str) -> impl FnOnce(ParamError) -> CliError + '_ {
    move |error| CliError::Invalid {
        flag: flag.to_string(),
        error,
    }
}

/// Parse the arguments after the program name: `point`, `curve` or help (the design
/// commands are read by [`parse_invocation`]).
pub fn parse<S: AsRef<str>>(args: &[S]) -> Result<Command, CliError> {
    match parse_invocation(args)? {
        Invocation::Run(command) => Ok(command),
        Invocation::Design(_)
        | Invocation::Vary(_)
        | Invocation::Map(_)
        | Invocation::Optimize(_) => Err(CliError::UnknownCommand(
            args.first()
                .map(|a| a.as_ref().to_string())
                .unwrap_or_default(),
        )),
    }
}

/// Parse the arguments after the program name, any command.
pub fn parse_invocation<S: AsRef<str>>(args: &[S]) -> Result<Invocation, CliError> {
    let args: Vec<&str> = args.iter().map(|a| a.as_ref()).collect();
    let Some(&command) = args.first() else {
        return Ok(Invocation::Run(Command::Help));
    };
    let kind = match command {
        "--help" | "-h" | "help" => return Ok(Invocation::Run(Command::Help)),
        "point" => Kind::Point,
        "curve" => Kind::Curve,
        "inversion" => Kind::Inversion,
        "design" => Kind::Design,
        "sensitivities" => Kind::Sensitivities,
        "map" => Kind::Map,
        "optimize" => Kind::Optimize,
        other => return Err(CliError::UnknownCommand(other.to_string())),
    };
    let Some(given) = Given::read(kind, command, &args[1..])? else {
        return Ok(Invocation::Run(Command::Help));
    };
    if kind == Kind::Map {
        return given.map().map(Invocation::Map);
    }
    if kind == Kind::Optimize {
        return given.optimize().map(Invocation::Optimize);
    }
    if kind == Kind::Design {
        // The bot may collapse as given: the solved parameter is what changes.
        return given.design(given.amplitude()?).map(Invocation::Design);
    }
    if let Some(name) = &given.vary {
        // Likewise: the bot is checked at each value of the varied parameter.
        return given.vary(name).map(Invocation::Vary);
    }
    let bot = given.bot()?;
    let amplitude = given.amplitude()?;
    match kind {
        Kind::Curve => given.curve(bot, amplitude).map(Invocation::Run),
        Kind::Point => given.point(bot, amplitude).map(Invocation::Run),
        Kind::Sensitivities => given.sensitivities(amplitude).map(Invocation::Design),
        _ => given.inversion(bot, amplitude).map(Invocation::Design),
    }
}

impl Given {
    /// Read the flags after the command; `None` when help is asked for.
    fn read(kind: Kind, command: &str, args: &[&str]) -> Result<Option<Given>, CliError> {
        let mut given = Given::default();
        let mut rest = args.iter();
        while let Some(&arg) = rest.next() {
            match arg {
                "--help" | "-h" => return Ok(None),
                "--check" if kind == Kind::Point => given.check = true,
                "--orbit" if kind == Kind::Point => given.orbit = true,
                "--contact-limit" if kind == Kind::Point => given.contact_limit = true,
                ALL_ORBITS_FLAG if kind == Kind::Point => given.all_orbits = true,
                VARY_FLAG if matches!(kind, Kind::Curve | Kind::Optimize) => {
                    read_name(&mut rest, VARY_FLAG, &mut given.vary)?
                }
                optimize::OBJECTIVE_FLAG if kind == Kind::Optimize => {
                    read_name(&mut rest, optimize::OBJECTIVE_FLAG, &mut given.objective)?
                }
                optimize::BAND_FLAG if kind == Kind::Optimize => {
                    read_name(&mut rest, optimize::BAND_FLAG, &mut given.band)?
                }
                optimize::ALLOW_HOPPING_FLAG if kind == Kind::Optimize => {
                    given.allow_hopping = true
                }
                X_FLAG if kind == Kind::Map => read_name(&mut rest, X_FLAG, &mut given.map_axes.0)?,
                Y_FLAG if kind == Kind::Map => read_name(&mut rest, Y_FLAG, &mut given.map_axes.1)?,
                SOLVE_FOR_FLAG if kind == Kind::Design => {
                    read_name(&mut rest, SOLVE_FOR_FLAG, &mut given.solve_for)?
                }
                _ => {
                    let (name, inline) = match arg.split_once('=') {
                        Some((n, v)) if n.starts_with("--") => (n, Some(v)),
                        _ => (arg, None),
                    };
                    let flag =
                        ValueFlag::named(kind, name).ok_or_else(|| CliError::UnknownFlag {
                            command: command.to_string(),
                            flag: name.to_string(),
                        })?;
                    let text = match inline {
                        Some(v) => v,
                        None => rest
                            .next()
                            .ok_or_else(|| CliError::MissingValue(flag.text().to_string()))?,
                    };
                    if given.get(flag).is_some() {
                        return Err(CliError::Repeated(flag.text().to_string()));
                    }
                    let value = match flag {
                        ValueFlag::Setting(key) => {
                            key.setting()
                                .read(text)
                                .ok_or_else(|| CliError::NotANumber {
                                    flag: flag.text().to_string(),
                                    text: text.to_string(),
                                })?
                        }
                        _ => parse_number(flag.text(), text)?,
                    };
                    given.values.push((flag, value));
                }
            }
        }
        Ok(Some(given))
    }

    fn get(&self, flag: ValueFlag) -> Option<f64> {
        self.values
            .iter()
            .find(|(f, _)| *f == flag)
            .map(|(_, v)| *v)
    }

    /// A setting's value (its default when not given, absent for an optional setting),
    /// checked against its range.
    fn checked(&self, key: SettingKey) -> Result<f64, CliError> {
        let setting = key.setting();
        let default = if setting.optional {
            ABSENT
        } else {
            setting.range.default
        };
        setting
            .check(self.get(ValueFlag::Setting(key)).unwrap_or(default))
            .map_err(invalid(key.cli_flag()))
    }

    /// The bot flags, each checked against its range (defaults: the paper's prototype).
    fn bot_ui(&self) -> Result<BotUi, CliError> {
        BotUi::try_from_fn(|key| self.checked(key))
    }

    fn bot(&self) -> Result<BotParams, CliError> {
        let ui = self.bot_ui()?;
        BotParams::from_ui_values(&ui).map_err(invalid(SettingKey::Stiffness.cli_flag()))
    }

    fn amplitude(&self) -> Result<Amplitude, CliError> {
        let eta = self.get(ValueFlag::Setting(SettingKey::Eta));
        let a = self.get(ValueFlag::Setting(SettingKey::Amplitude));
        match (eta, a) {
            (Some(_), Some(_)) => Err(CliError::Amplitude(
                "give the shaker amplitude once: either --eta or --amplitude-mm, not both".into(),
            )),
            (None, None) => Err(CliError::Amplitude(
                "the shaker amplitude is missing: give --eta E (dimensionless, -5 to 5) or \
                 --amplitude-mm A (mm)"
                    .into(),
            )),
            (Some(_), None) => Ok(Amplitude::Eta(self.checked(SettingKey::Eta)?)),
            (None, Some(_)) => Ok(Amplitude::ShakerMm(self.checked(SettingKey::Amplitude)?)),
        }
    }

    fn point(&self, bot: BotParams, amplitude: Amplitude) -> Result<Command, CliError> {
        let freq_hz = self.checked(SettingKey::Frequency)?;
        amplitude
            .eta_at(freq_hz, bot.gravity)
            .map_err(invalid(SettingKey::Amplitude.cli_flag()))?;
        Ok(Command::Point {
            bot,
            freq_hz,
            amplitude,
            check: self.check,
            orbit: self.orbit,
            contact_limit: self.contact_limit,
            all_orbits: self.all_orbits,
        })
    }

    /// `curve --vary NAME`: the flags read and checked on their own (see `vary.rs`).
    fn vary(&self, name: &str) -> Result<VaryRequest, CliError> {
        let own_flag_given =
            vary::VaryFlags::key(name).is_some_and(|k| self.get(ValueFlag::Setting(k)).is_some());
        let amplitude_given = [SettingKey::Eta, SettingKey::Amplitude]
            .iter()
            .any(|k| self.get(ValueFlag::Setting(*k)).is_some());
        let flags = vary::VaryFlags {
            name,
            from: self.get(ValueFlag::From),
            to: self.get(ValueFlag::To),
            points: self.get(ValueFlag::Points),
            freq_hz: self
                .get(ValueFlag::Setting(SettingKey::Frequency))
                .map(|_| self.checked(SettingKey::Frequency))
                .transpose()?,
            bot: self.bot_ui_except(name)?,
            own_flag_given,
            amplitude_given,
        };
        flags.request(|| self.amplitude())
    }

    /// The bot flags as [`Given::bot_ui`] reads them, except that the varied parameter
    /// `name` (whose own flag is refused) is not checked.
    fn bot_ui_except(&self, name: &str) -> Result<BotUi, CliError> {
        let varied = vary::VaryFlags::key(name);
        let value = |key: SettingKey| {
            if Some(key) == varied {
                Ok(key.range().default)
            } else {
                self.checked(key)
            }
        };
        BotUi::try_from_fn(value)
    }

    fn curve(&self, bot: BotParams, amplitude: Amplitude) -> Result<Command, CliError> {
        if self
            .get(ValueFlag::Setting(SettingKey::Frequency))
            .is_some()
        {
            return Err(CliError::UnknownFlag {
                command: "curve".into(),
                flag: "--freq-hz (use --f-min-hz/--f-max-hz)".into(),
            });
        }
        let need = |flag: ValueFlag| {
            self.get(flag)
                .ok_or_else(|| CliError::MissingValue(flag.text().into()))
        };
        let f_min = need(ValueFlag::Setting(SettingKey::ChartMinFrequency))?;
        let f_max = need(ValueFlag::Setting(SettingKey::ChartMaxFrequency))?;
        let points = need(ValueFlag::Points)?;
        if !(points.fract() == 0.0 && (2.0..=MAX_SWEEP_POINTS as f64).contains(&points)) {
            return Err(CliError::Invalid {
                flag: POINTS_FLAG.into(),
                error: ParamError::OutOfRange {
                    name: "points",
                    value: points,
                    min: 2.0,
                    max: MAX_SWEEP_POINTS as f64,
                    unit: "",
                },
            });
        }
        let bad_end = if !(FREQUENCY.min..=FREQUENCY.max).contains(&f_min) {
            SettingKey::ChartMinFrequency
        } else {
            SettingKey::ChartMaxFrequency
        };
        let frequencies = linear_frequencies(f_min, f_max, points as usize)
            .map_err(invalid(bad_end.cli_flag()))?;
        // Each frequency's eta must be in range too (fixed A raises eta as f²).
        for &f in &frequencies {
            amplitude
                .eta_at(f, bot.gravity)
                .map_err(invalid(SettingKey::Amplitude.cli_flag()))?;
        }
        Ok(Command::Curve {
            bot,
            amplitude,
            frequencies,
        })
    }

    /// The range of `inversion` and `design` (Hz): the chart's, defaults 1 to 60 Hz.
    fn range(&self) -> Result<(f64, f64), CliError> {
        let end = |key: SettingKey| {
            let spec = key.range();
            let given = self.get(ValueFlag::Setting(key));
            spec.check(given.or(key.setting().default).unwrap_or(spec.default))
                .map_err(invalid(key.cli_flag()))
        };
        let f_min = end(SettingKey::ChartMinFrequency)?;
        let f_max = end(SettingKey::ChartMaxFrequency)?;
        if !(f_max > f_min) {
            return Err(CliError::Invalid {
                flag: SettingKey::ChartMaxFrequency.cli_flag().into(),
                error: ParamError::OutOfRange {
                    name: "f-max",
                    value: f_max,
                    min: f_min,
                    max: FREQUENCY.max,
                    unit: FREQUENCY.unit,
                },
            });
        }
        Ok((f_min, f_max))
    }

    fn inversion(&self, bot: BotParams, amplitude: Amplitude) -> Result<DesignCommand, CliError> {
        let (f_min_hz, f_max_hz) = self.range()?;
        Ok(DesignCommand::Inversion {
            bot,
            amplitude,
            f_min_hz,
            f_max_hz,
        })
    }

    fn design(&self, amplitude: Amplitude) -> Result<DesignCommand, CliError> {
        let (f_min_hz, f_max_hz) = self.range()?;
        let target_hz = self
            .get(ValueFlag::Target)
            .ok_or_else(|| CliError::MissingValue(TARGET_FLAG.into()))?;
        let target_hz = FREQUENCY.check(target_hz).map_err(invalid(TARGET_FLAG))?;
        let name = self
            .solve_for
            .as_deref()
            .ok_or_else(|| CliError::MissingValue(SOLVE_FOR_FLAG.into()))?;
        let parameter =
            DesignParameter::from_token(name).ok_or_else(|| CliError::UnknownParameter {
                flag: SOLVE_FOR_FLAG.into(),
                name: name.to_string(),
            })?;
        let bot = self.bot_ui()?;
        Ok(DesignCommand::Design(DesignRequest {
            bot,
            amplitude,
            parameter,
            target_hz,
            f_min_hz,
            f_max_hz,
        }))
    }
}
