//! The explorer's settings as a URL query string, both ways; parsing treats the URL as untrusted.

use crate::explorer::{AmplitudeMode, Settings};
use crate::model::params::ParamSpec;
use crate::model::registry::{SettingKey, SETTINGS};
use crate::report::Units;

/// The URL key of the chart units (`mm` or `w`).
pub const UNITS_KEY: &str = "units";

/// What a key of the URL query names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UrlKey {
    /// A numeric setting of the registry.
    Setting(SettingKey),
    /// The chart units.
    Units,
    /// A layout option read by the page's script (see [`PAGE_KEYS`]).
    Page,
}

impl UrlKey {
    /// What `key` names, if anything (the one lookup of URL key text).
    pub fn from_url_key(key: &str) -> Option<UrlKey> {
        if key == UNITS_KEY {
            Some(UrlKey::Units)
        } else if PAGE_KEYS.contains(&key) {
            Some(UrlKey::Page)
        } else {
            SettingKey::from_url_key(key).map(UrlKey::Setting)
        }
    }
}

/// Keys that other parts of the page read (layout options); accepted without a warning.
pub const PAGE_KEYS: [&str; 3] = ["embed", "controls", "debug"];

/// At most this many key=value pairs are read (the page has fewer than 20 keys); a longer
/// query is cut with a warning, so a crafted link cannot flood the page with messages.
pub const MAX_PAIRS: usize = 64;

/// Longest piece of a user's value quoted back in a warning.
const QUOTE_MAX: usize = 40;

/// Decode one application/x-www-form-urlencoded component ('+' is a space, %XX a byte).
/// Invalid escapes are kept literally; invalid UTF-8 is replaced.
pub fn decode_component(s: &str) -> String {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        match bytes[i] {
            b'+' => out.push(b' '),
            b'%' if i + 2 < bytes.len() => {
                let hex = |b: u8| (b as char).to_digit(16);
                match (hex(bytes[i + 1]), hex(bytes[i + 2])) {
                    (Some(h), Some(l)) => {
                        out.push((h * 16 + l) as u8);
                        i += 2;
                    }
                    _ => out.push(b'%'),
                }
            }
            b => out.push(b),
        }
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Quote user text safely and briefly for a message (the page inserts messages as text).
pub fn quote(text: &str) -> String {
    let flat: String = text
        .chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect();
    if flat.chars().count() > QUOTE_MAX {
        format!("'{}…'", flat.chars().take(QUOTE_MAX).collect::<String>())
    } else {
        format!("'{flat}'")
    }
}

fn format_default(spec: &ParamSpec, value: f64) -> String {
    if spec.unit.is_empty() {
        format!("{value}")
    } else {
        format!("{value} {}", spec.unit)
    }
}

/// Read the pairs of a query into checked values (in the order given) and the units,
/// with a warning for each pair that cannot be used.
fn read_pairs(
    query: &str,
    defaults: &Settings,
) -> (Vec<(SettingKey, f64)>, Option<Units>, Vec<String>) {
    let mut warnings = Vec::new();
    let mut seen = std::collections::HashSet::new();
    let mut values = Vec::new();
    let mut units = None;
    for (index, pair) in query.split('&').filter(|p| !p.is_empty()).enumerate() {
        if index >= MAX_PAIRS {
            warnings.push(format!(
                "the link has more than {MAX_PAIRS} parameters; the rest are ignored"
            ));
            break;
        }
        let (raw_key, raw_value) = pair.split_once('=').unwrap_or((pair, ""));
        let key = decode_component(raw_key);
        let value = decode_component(raw_value);
        if !seen.insert(key.clone()) {
            warnings.push(format!(
                "{} is given more than once; the first value is used",
                quote(&key)
            ));
            continue;
        }
        match UrlKey::from_url_key(&key) {
            Some(UrlKey::Page) => {}
            Some(UrlKey::Units) => match Units::from_token(&value) {
                Some(u) => units = Some(u),
                None => warnings.push(format!(
                    "units = {} is not 'w' or 'mm'; using the default",
                    quote(&value)
                )),
            },
            Some(UrlKey::Setting(setting)) => match read_value(setting, &value, defaults) {
                Ok(v) => values.push((setting, v)),
                Err(warning) => warnings.push(warning),
            },
            None => warnings.push(format!("unknown URL parameter {} ignored", quote(&key))),
        }
    }
    (values, units, warnings)
}

/// One setting's value, parsed and checked against its range; the warning otherwise.
fn read_value(key: SettingKey, value: &str, defaults: &Settings) -> Result<f64, String> {
    let name = key.url_key();
    let spec = key.range();
    let default = format_default(&spec, defaults.get(key));
    match value.trim().parse::<f64>() {
        Err(_) => Err(format!(
            "{name} = {} is not a number; using the default {default}",
            quote(value)
        )),
        Ok(v) => spec
            .check(v)
            .map_err(|e| format!("{name}: {e}; using the default {default}")),
    }
}

/// Parse a query string (with or without the leading '?') into settings, starting from
/// the defaults. Every unknown key, unparsable or out-of-range value, repeated key or
/// impossible combination yields a warning and leaves that setting at its default.
pub fn parse_query(query: &str) -> (Settings, Vec<String>) {
    let mut settings = Settings::default();
    let query = query.strip_prefix('?').unwrap_or(query);
    let (mut values, units, mut warnings) = read_pairs(query, &settings);
    if let Some(u) = units {
        settings.units = u;
    }
    let has = |values: &[(SettingKey, f64)], k: SettingKey| values.iter().any(|(n, _)| *n == k);
    if has(&values, SettingKey::Eta) && has(&values, SettingKey::Amplitude) {
        warnings.push("both eta and A are given; eta is used and held fixed".to_string());
        values.retain(|(n, _)| *n != SettingKey::Amplitude);
    }
    if has(&values, SettingKey::Amplitude) {
        settings.set_mode(AmplitudeMode::ShakerMm);
    }
    // A link written by `to_query` is valid as a whole even where a single value would not
    // be on top of the defaults (k below the default bot's collapse stiffness with a light
    // bot, fmin above the default fmax): apply everything, validate once.
    let mut all = settings.clone();
    for (key, v) in &values {
        all.set(*key, *v);
    }
    if all.validate().is_ok() {
        return (all, warnings);
    }
    // Otherwise apply one by one, so one bad combination does not discard the others.
    for (key, v) in values {
        let before = settings.clone();
        settings.set(key, v);
        if let Err(e) = settings.validate() {
            warnings.push(format!("{} = {v}: {e}; using the default", key.url_key()));
            settings = before;
        }
    }
    (settings, warnings)
}

/// The settings as a query string (without '?'): every key in registry order, the held
/// amplitude only, then the units.
pub fn to_query(s: &Settings) -> String {
    let not_held = match s.mode() {
        AmplitudeMode::Eta => SettingKey::Amplitude,
        AmplitudeMode::ShakerMm => SettingKey::Eta,
    };
    let mut pairs: Vec<String> = SETTINGS
        .iter()
        .filter(|setting| setting.key != not_held)
        .map(|setting| format!("{}={}", setting.url_key, s.get(setting.key)))
        .collect();
    pairs.push(format!("{UNITS_KEY}={}", s.units.token()));
    pairs.join("&")
}
