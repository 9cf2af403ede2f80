//! The explorer's settings as a URL query string, both ways; parsing treats the URL as untrusted.

use crate::explorer::{AmplitudeMode, Settings};
use crate::model::params::{ParamSpec, AMPLITUDE, ANGLE, ETA, FREQUENCY, FRICTION, GRAVITY};
use crate::model::params::{LENGTH, MASS, STIFFNESS};
use crate::report::Units;

/// URL keys of the numeric settings, their specs, and how to read/write them.
pub const NUMERIC_KEYS: [(&str, ParamSpec); 11] = [
    ("k", STIFFNESS),
    ("alpha", ANGLE),
    ("f", FREQUENCY),
    ("M", MASS),
    ("L", LENGTH),
    ("mu", FRICTION),
    ("eta", ETA),
    ("A", AMPLITUDE),
    ("g", GRAVITY),
    ("fmin", FREQUENCY),
    ("fmax", FREQUENCY),
];

/// Keys that other parts of the page read (layout options); accepted without a warning.
pub const PAGE_KEYS: [&str; 5] = ["embed", "controls", "debug", "theme", "show"];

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

/// Parse a query string (with or without the leading '?') into settings, starting from
/// the defaults. Every unknown key, unparsable or out-of-range value, repeated key or
/// impossible combination yields a warning and leaves that setting at its default.
pub fn parse_query(query: &str) -> (Settings, Vec<String>) {
    let mut settings = Settings::default();
    let mut warnings = Vec::new();
    let query = query.strip_prefix('?').unwrap_or(query);
    let mut seen = std::collections::HashSet::new();
    let mut values: Vec<(&'static str, f64)> = Vec::new();
    let mut units: Option<Units> = None;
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
        if PAGE_KEYS.contains(&key.as_str()) {
            continue;
        }
        if key == "units" {
            match value.as_str() {
                "w" => units = Some(Units::Normalised),
                "mm" => units = Some(Units::MmPerS),
                _ => warnings.push(format!(
                    "units = {} is not 'w' or 'mm'; using the default",
                    quote(&value)
                )),
            }
            continue;
        }
        let Some((name, spec)) = NUMERIC_KEYS.iter().find(|(k, _)| *k == key) else {
            warnings.push(format!("unknown URL parameter {} ignored", quote(&key)));
            continue;
        };
        let default = settings.get(name).unwrap_or(spec.default);
        let parsed = value.trim().parse::<f64>();
        match parsed {
            Err(_) => warnings.push(format!(
                "{name} = {} is not a number; using the default {}",
                quote(&value),
                format_default(spec, default)
            )),
            Ok(v) => match spec.check(v) {
                Ok(v) => values.push((name, v)),
                Err(e) => warnings.push(format!(
                    "{name}: {e}; using the default {}",
                    format_default(spec, default)
                )),
            },
        }
    }
    if let Some(u) = units {
        settings.units = u;
    }
    let has = |values: &[(&str, f64)], k: &str| values.iter().any(|(n, _)| *n == k);
    if has(&values, "eta") && has(&values, "A") {
        warnings.push("both eta and A are given; eta is used and held fixed".to_string());
        values.retain(|(n, _)| *n != "A");
    }
    if has(&values, "A") {
        settings.mode = AmplitudeMode::ShakerMm;
    }
    // A link written by `to_query` is valid as a whole even where a single value would not
    // be on top of the defaults (k below the default bot's collapse stiffness with a light
    // bot, fmin above the default fmax): apply everything, validate once.
    let mut all = settings.clone();
    for (name, v) in &values {
        all.set(name, *v);
    }
    if all.validate().is_ok() {
        return (all, warnings);
    }
    // Otherwise apply one by one, so one bad combination does not discard the others.
    for (name, v) in values {
        let before = settings.clone();
        settings.set(name, v);
        if let Err(e) = settings.validate() {
            warnings.push(format!("{name} = {v}: {e}; using the default"));
            settings = before;
        }
    }
    (settings, warnings)
}

/// The settings as a query string (without '?'): every key, the held amplitude only.
pub fn to_query(s: &Settings) -> String {
    let amplitude = match s.mode {
        AmplitudeMode::Eta => format!("eta={}", s.eta),
        AmplitudeMode::ShakerMm => format!("A={}", s.amplitude_mm),
    };
    let units = match s.units {
        Units::Normalised => "w",
        Units::MmPerS => "mm",
    };
    format!(
        "k={}&alpha={}&f={}&M={}&L={}&mu={}&{amplitude}&g={}&fmin={}&fmax={}&units={units}",
        s.stiffness_mnm,
        s.alpha_deg,
        s.freq_hz,
        s.mass_g,
        s.length_mm,
        s.mu,
        s.gravity,
        s.f_min_hz,
        s.f_max_hz
    )
}
