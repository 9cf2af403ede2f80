//! The explorer's settings as a URL query string, both ways; parsing treats the URL as untrusted.

use crate::explorer::{AmplitudeMode, Settings};
use crate::model::params::ParamSpec;
use crate::model::registry::{SettingKey, ABSENT_TEXT, SETTINGS};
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

/// Keys that other parts of the page read (layout options, and the bot's view read by
/// [`parse_view_options`]); accepted without a warning by [`parse_query`].
pub const PAGE_KEYS: [&str; 15] = [
    "embed",
    "controls",
    "debug",
    "theme",
    // The embed's height mode and the host's origin, read by the page's embed script.
    "fit",
    "origin",
    // The design map's axes and cells a side, read by the page's map script.
    "mapx",
    "mapy",
    "mapn",
    "show",
    "present",
    VIEW_KEY,
    COMPARE_KEY,
    PIN_KEY,
    // The chart's x axis, read by `explorer::session::parse_x`.
    "x",
];

/// The URL key of the bot's view (`travel` or `slow`).
pub const VIEW_KEY: &str = "view";
/// The URL key of the "compare with" frequency f2 (Hz; empty or absent: off).
pub const COMPARE_KEY: &str = "f2";
/// The URL key of the pinned designs (read by `explorer::pins`).
pub const PIN_KEY: &str = "pin";

/// How the bot canvas shows the motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BotView {
    /// Time-lapse through a stroboscope: the drift made visible (the default).
    #[default]
    Travel,
    /// Slow motion within a period: the bristles swinging, exaggerated.
    Slow,
}

impl BotView {
    /// The URL token, `travel` or `slow`.
    pub fn token(self) -> &'static str {
        match self {
            BotView::Travel => "travel",
            BotView::Slow => "slow",
        }
    }

    /// The view named by `token`, if any.
    pub fn from_token(token: &str) -> Option<BotView> {
        match token {
            "travel" => Some(BotView::Travel),
            "slow" => Some(BotView::Slow),
            _ => None,
        }
    }
}

/// The bot canvas's options from the URL: the view, if given, and the compared frequency
/// f2 (None: off).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ViewOptions {
    /// The view given by `view=`, None when the query does not say.
    pub view: Option<BotView>,
    /// The second lane's frequency (Hz) given by `f2=`, None when off.
    pub compare_hz: Option<f64>,
}

/// Read `view` and `f2` from a query (untrusted, with or without '?'): the first value of
/// each counts (repeats are reported by [`parse_query`]). An unknown view or an f2 that
/// is not a frequency in range yields a warning and is left out.
pub fn parse_view_options(query: &str) -> (ViewOptions, Vec<String>) {
    let query = query.strip_prefix('?').unwrap_or(query);
    let mut options = ViewOptions::default();
    let mut warnings = Vec::new();
    let (mut seen_view, mut seen_compare) = (false, false);
    for pair in query.split('&').filter(|p| !p.is_empty()).take(MAX_PAIRS) {
        let (raw_key, raw_value) = pair.split_once('=').unwrap_or((pair, ""));
        let key = decode_component(raw_key);
        let value = decode_component(raw_value);
        if key == VIEW_KEY && !std::mem::replace(&mut seen_view, true) {
            match BotView::from_token(value.trim()) {
                Some(v) => options.view = Some(v),
                None => warnings.push(format!(
                    "view = {} is not 'travel' or 'slow'; using the travel view",
                    quote(&value)
                )),
            }
        } else if key == COMPARE_KEY && !std::mem::replace(&mut seen_compare, true) {
            match read_compare_frequency(&value) {
                Ok(f) => options.compare_hz = f,
                Err(warning) => warnings.push(warning),
            }
        }
    }
    (options, warnings)
}

/// The compared frequency f2 from its text: empty is off; otherwise a frequency in the
/// range of f, or a warning naming the problem.
pub fn read_compare_frequency(text: &str) -> Result<Option<f64>, String> {
    let text = text.trim();
    if text.is_empty() {
        return Ok(None);
    }
    let spec = SettingKey::Frequency.range();
    match text.parse::<f64>() {
        Err(_) => Err(format!(
            "{COMPARE_KEY} = {} is not a number; the second lane is off",
            quote(text)
        )),
        Ok(v) => spec
            .check(v)
            .map(Some)
            .map_err(|e| format!("{COMPARE_KEY}: {e}; the second lane is off")),
    }
}

/// The largest time-lapse factor the travel view's control takes (real seconds per
/// wall-clock second): a day in under 9 s.
pub const MAX_TIME_LAPSE: f64 = 1e4;

/// A time-lapse factor chosen by the user from its text: a number from 1 to
/// [`MAX_TIME_LAPSE`], or an error naming the value and the range.
pub fn read_time_lapse(text: &str) -> Result<f64, String> {
    let text = text.trim();
    match text.parse::<f64>() {
        Ok(v) if (1.0..=MAX_TIME_LAPSE).contains(&v) => Ok(v),
        _ => Err(format!(
            "time-lapse = {} is not 'auto' or a factor from 1 to {MAX_TIME_LAPSE}",
            quote(text)
        )),
    }
}

/// The view options as query pairs to append to [`to_query`]'s (each starting with '&'),
/// only where they differ from the defaults (travel view, no f2).
pub fn view_options_query(view: BotView, compare_hz: Option<f64>) -> String {
    let mut out = String::new();
    if view != BotView::Travel {
        out.push_str(&format!("&{VIEW_KEY}={}", view.token()));
    }
    if let Some(f) = compare_hz {
        out.push_str(&format!("&{COMPARE_KEY}={f}"));
    }
    out
}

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
    let value = crate::format::csv(value);
    if spec.unit.is_empty() {
        value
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
    let setting = key.setting();
    let default = match defaults.get(key) {
        v if setting.is_absent(v) => ABSENT_TEXT.to_string(),
        v => format_default(&spec, v),
    };
    match setting.read(value) {
        None => Err(format!(
            "{name} = {} is not a number; using the default {default}",
            quote(value)
        )),
        Some(v) => setting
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
/// amplitude only and an optional setting only when it is there, then the units.
pub fn to_query(s: &Settings) -> String {
    let not_held = match s.mode() {
        AmplitudeMode::Eta => SettingKey::Amplitude,
        AmplitudeMode::ShakerMm => SettingKey::Eta,
    };
    let mut pairs: Vec<String> = SETTINGS
        .iter()
        .filter(|setting| setting.key != not_held && !setting.is_absent(s.get(setting.key)))
        .map(|setting| format!("{}={}", setting.url_key, s.get(setting.key)))
        .collect();
    pairs.push(format!("{UNITS_KEY}={}", s.units.token()));
    pairs.join("&")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn view_and_compare_frequency_are_read_checked_and_written_back() {
        let (o, w) = parse_view_options("?f=7&view=slow&f2=21");
        assert_eq!(o.view, Some(BotView::Slow));
        assert_eq!(o.compare_hz, Some(21.0));
        assert!(w.is_empty(), "{w:?}");
        assert_eq!(
            view_options_query(BotView::Slow, Some(21.0)),
            "&view=slow&f2=21"
        );
        assert_eq!(view_options_query(BotView::Travel, None), "");
        let (o, w) = parse_view_options("view=sideways&f2=abc");
        assert_eq!(o, ViewOptions::default());
        assert_eq!(w.len(), 2, "{w:?}");
        assert!(w[0].starts_with("view = 'sideways' is not"), "{w:?}");
        assert!(w[1].starts_with("f2 = 'abc' is not a number"), "{w:?}");
        let (o, w) = parse_view_options("f2=&view=travel");
        assert_eq!(o.compare_hz, None);
        assert_eq!(o.view, Some(BotView::Travel));
        assert!(w.is_empty());
        let (o, w) = parse_view_options("f2=1e9");
        assert_eq!(o.compare_hz, None);
        assert!(w[0].contains("out of range"), "{w:?}");
        // the settings parser accepts the keys without a warning
        let (_, w) = parse_query("f=7&view=slow&f2=21&present=1");
        assert!(w.is_empty(), "{w:?}");
    }
}
