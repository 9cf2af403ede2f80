//! The settings registry: complete (every setting has its symbol, names, units, ranges,
//! URL key, CLI flag and CSV column) and consistent (keys, flags and columns unique), the
//! one source of what the page, the CLI, the map and the CSV exports call a setting; and
//! against the page: every slider and number field of `www/index.html` has the registry's
//! id, URL key (`name`), range, step and default, so the page is right before its script
//! runs. And the registry drives the URL both ways.

use bristlebot::explorer::full_curve::axis_csv_header;
use bristlebot::explorer::query::{parse_query, to_query};
use bristlebot::explorer::{x_quantity, Settings, VariedParameter};
use bristlebot::jobs::map::{axis_titles, page_range, MapSpec};
use bristlebot::model::registry::{MapRange, Part, SettingKey, SETTINGS};
use std::collections::{HashMap, HashSet};

/// The attributes of every `<input>` of the page, by id.
fn inputs(html: &str) -> HashMap<String, HashMap<String, String>> {
    let mut out = HashMap::new();
    for chunk in html.split("<input").skip(1) {
        let tag = chunk.split('>').next().unwrap_or("");
        let mut attrs = HashMap::new();
        let mut rest = tag;
        while let Some(eq) = rest.find("=\"") {
            let name = rest[..eq]
                .rsplit(' ')
                .next()
                .unwrap_or("")
                .trim()
                .to_string();
            let after = &rest[eq + 2..];
            let end = after.find('"').unwrap_or(after.len());
            attrs.insert(name, after[..end].to_string());
            rest = &after[(end + 1).min(after.len())..];
        }
        if let Some(id) = attrs.get("id").cloned() {
            out.insert(id, attrs);
        }
    }
    out
}

fn number(attrs: &HashMap<String, String>, name: &str, id: &str) -> f64 {
    let text = attrs
        .get(name)
        .unwrap_or_else(|| panic!("#{id} has no {name}"));
    text.parse()
        .unwrap_or_else(|_| panic!("#{id} {name}={text:?} is not a number"))
}

/// The page's initial value agrees with the explorer's default: exactly where the registry
/// gives one, within half a slider step where it follows from other settings (A from eta).
fn check_default(key: SettingKey, shown: f64, id: &str) {
    let setting = key.setting();
    let default = Settings::default().get(key);
    if setting.optional {
        assert!(
            setting.is_absent(default),
            "#{id}: an optional setting starts absent"
        );
        return;
    }
    match setting.default {
        Some(d) => {
            assert_eq!(shown, d, "#{id}: value {shown}, registry default {d}");
            assert_eq!(default, d);
        }
        None => {
            let step = setting.slider.map_or(1e-3, |s| s.step);
            assert!(
                (shown - default).abs() <= step / 2.0,
                "#{id}: value {shown}, derived default {default}"
            );
        }
    }
}

#[test]
fn every_slider_and_number_field_agrees_with_the_registry() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/www/index.html");
    let html = std::fs::read_to_string(path).expect("www/index.html is readable");
    let inputs = inputs(&html);
    for setting in &SETTINGS {
        let field = inputs
            .get(setting.field_id)
            .unwrap_or_else(|| panic!("#{} missing", setting.field_id));
        let id = setting.field_id;
        assert_eq!(
            field.get("type").map(String::as_str),
            Some("number"),
            "#{id}"
        );
        assert_eq!(number(field, "min", id), setting.range.min, "#{id} min");
        assert_eq!(number(field, "max", id), setting.range.max, "#{id} max");
        assert_eq!(field.get("step").map(String::as_str), Some("any"), "#{id}");
        if setting.optional {
            // Absent at first: an empty number field.
            assert_eq!(field.get("value").map(String::as_str), Some(""), "#{id}");
            check_default(setting.key, f64::NAN, id);
        } else {
            check_default(setting.key, number(field, "value", id), id);
        }
        let main = inputs
            .get(setting.dom_id)
            .unwrap_or_else(|| panic!("#{} missing", setting.dom_id));
        assert_eq!(
            main.get("name").map(String::as_str),
            Some(setting.url_key),
            "#{} is named by its URL key",
            setting.dom_id
        );
        let log_box = inputs.get(&format!("{}-log", setting.dom_id));
        match setting.slider {
            Some(slider) => {
                let id = setting.dom_id;
                assert_eq!(main.get("type").map(String::as_str), Some("range"), "#{id}");
                assert_eq!(number(main, "min", id), slider.min, "#{id} min");
                assert_eq!(number(main, "max", id), slider.max, "#{id} max");
                assert_eq!(number(main, "step", id), slider.step, "#{id} step");
                check_default(setting.key, number(main, "value", id), id);
                assert_eq!(
                    log_box.is_some(),
                    slider.log_step.is_some(),
                    "#{id}-log checkbox exactly when the slider has a log scale"
                );
            }
            None => {
                assert_eq!(setting.dom_id, setting.field_id);
                assert!(log_box.is_none());
            }
        }
    }
}

#[test]
fn the_url_is_written_and_read_by_the_registry() {
    let s = Settings::default();
    let q = to_query(&s);
    assert_eq!(
        q,
        "k=3.5&alpha=35.2&f=21&M=10.5&L=8&mu=5&eta=0.1&g=9.81&fmin=1&fmax=60&units=mm"
    );
    for setting in &SETTINGS {
        let (parsed, warnings) = parse_query(&format!("{}=not-a-number", setting.url_key));
        assert_eq!(parsed, s);
        assert!(
            warnings[0].starts_with(&format!(
                "{} = 'not-a-number' is not a number",
                setting.url_key
            )),
            "{warnings:?}"
        );
    }
}

/// `values` has no repeated item.
fn unique<'a>(what: &str, values: impl IntoIterator<Item = &'a str>) {
    let mut seen = HashSet::new();
    for v in values {
        assert!(seen.insert(v), "{what} {v:?} is used twice");
    }
}

#[test]
fn every_setting_is_complete_and_its_names_are_unique() {
    for (i, s) in SETTINGS.iter().enumerate() {
        let key = s.url_key;
        assert_eq!(SettingKey::ALL[i], s.key, "{key}: out of order");
        for (what, text) in [
            ("symbol", s.symbol),
            ("name", s.name),
            ("short name", s.short_name),
            ("label", s.label),
            ("URL key", s.url_key),
            ("DOM id", s.dom_id),
            ("field id", s.field_id),
            ("CSV column", s.csv_column),
            ("range name", s.range.name),
            ("meaning", s.range.meaning),
        ] {
            assert!(!text.trim().is_empty(), "{key}: no {what}");
        }
        let flag = s.cli_flag.unwrap_or_else(|| panic!("{key}: no CLI flag"));
        assert!(flag.starts_with("--"), "{key}: flag {flag}");
        assert_eq!(
            s.csv_column,
            flag.trim_start_matches('-').replace('-', "_"),
            "{key}: the CSV column is the CLI flag with underscores"
        );
        assert_eq!(
            s.unit_sign.is_empty(),
            s.range.unit.is_empty(),
            "{key}: a unit sign exactly when it has a unit"
        );
        assert!(s.range.min < s.range.max, "{key}: range");
        assert!(
            (s.range.min..=s.range.max).contains(&s.range.default),
            "{key}: the CLI's default in range"
        );
        match s.default {
            Some(d) => {
                assert!(!s.optional, "{key}: an optional setting has no default");
                assert!((s.range.min..=s.range.max).contains(&d), "{key}: default");
            }
            None => assert!(
                s.optional || s.part == Part::Drive,
                "{key}: only a held amplitude follows from other settings"
            ),
        }
        let (lo, hi) = s.page_range();
        assert!(
            s.range.min <= lo && lo < hi && hi <= s.range.max,
            "{key}: page range"
        );
        if let Some(MapRange::Between(from, to)) = s.map_range {
            assert!(
                s.range.min <= from && from < to && to <= s.range.max,
                "{key}: map range"
            );
        }
        assert_eq!(
            s.map_range == Some(MapRange::ChartFrequencies),
            s.key == SettingKey::Frequency,
            "{key}: only f is mapped over the chart's range"
        );
    }
    unique("URL key", SETTINGS.iter().map(|s| s.url_key));
    unique("CLI flag", SETTINGS.iter().filter_map(|s| s.cli_flag));
    unique("CSV column", SETTINGS.iter().map(|s| s.csv_column));
    unique("symbol", SETTINGS.iter().map(|s| s.symbol));
    unique("DOM id", SETTINGS.iter().map(|s| s.dom_id));
    for p in VariedParameter::ALL {
        assert!(
            p.key().setting().map_range.is_some(),
            "{}: varied, so it needs a map range",
            p.url_key()
        );
    }
}

#[test]
fn the_page_specs_the_cli_help_the_map_and_the_csv_derive_from_the_registry() {
    // The page's parameter specs (`parameterSpecs`) are the registry serialised.
    let specs = serde_json::to_value(SETTINGS).expect("the registry serialises");
    let specs = specs.as_array().expect("an array");
    assert_eq!(specs.len(), SETTINGS.len());
    for (json, s) in specs.iter().zip(&SETTINGS) {
        for (field, value) in [
            ("key", s.url_key),
            ("symbol", s.symbol),
            ("name", s.name),
            ("short_name", s.short_name),
            ("unit_sign", s.unit_sign),
            ("csv_column", s.csv_column),
            ("url_key", s.url_key),
            ("label", s.label),
        ] {
            assert_eq!(json[field], value, "{}: {field}", s.url_key);
        }
        assert_eq!(json["range"]["unit"], s.range.unit);
        assert_eq!(json["optional"], s.optional);
    }

    // The CLI's help lists every flag of the bot and the drive with its meaning, unit and
    // range.
    let help = bristlebot::cli::help();
    for s in SETTINGS.iter().filter(|s| s.part != Part::Chart) {
        let flag = s.cli_flag.unwrap_or(s.url_key);
        let line = help
            .lines()
            .find(|l| l.trim_start().starts_with(&format!("{flag} ")))
            .unwrap_or_else(|| panic!("{flag} is not in the help"));
        assert!(line.contains(s.range.meaning), "{line}");
        assert!(
            line.contains(&format!("; {} to {};", s.range.min, s.range.max)),
            "{line}"
        );
        if !s.range.unit.is_empty() {
            assert!(line.contains(&format!("[{}]", s.range.unit)), "{line}");
        }
    }

    // The map's and the chart's axis names, the map's ranges and every CSV header.
    let settings = Settings::default();
    let json = serde_json::to_value(&settings).expect("settings serialise");
    for s in &SETTINGS {
        let value = settings.get(s.key);
        if s.is_absent(value) {
            assert!(
                json[s.csv_column].is_null(),
                "{}: absent is null",
                s.url_key
            );
            continue;
        }
        assert_eq!(
            json[s.csv_column], value,
            "the explorer's state names {} by its CSV column",
            s.url_key
        );
    }
    for p in VariedParameter::ALL {
        let s = p.key().setting();
        let titles = axis_titles(p);
        assert_eq!(titles, s.map_titles());
        assert!(titles[0].starts_with(&format!("{} {}", s.name, s.symbol)));
        assert_eq!(titles.last().map(|t| t.starts_with(s.symbol)), Some(true));
        let x = x_quantity(p);
        assert_eq!(
            (x.symbol, x.unit, x.name, x.short_name),
            (s.symbol, s.unit_sign, s.name, s.short_name)
        );
        assert_eq!(p.column_name(), s.csv_column);
        assert!(axis_csv_header(p).starts_with(&format!("{},f_hz,", s.csv_column)));
        let range = page_range(p, &settings, 4);
        match s.map_range {
            Some(MapRange::Between(from, to)) => {
                assert_eq!((range.from, range.to), (from, to));
                // The map spans the slider.
                assert_eq!(s.page_range(), (from, to));
            }
            _ => assert_eq!(
                (range.from, range.to),
                (settings.f_min_hz, settings.f_max_hz)
            ),
        }
    }
    let map = MapSpec::page(&settings, "k", "alpha", 4);
    let header = map.map(|m| m.csv_header()).unwrap_or_default();
    assert!(header.starts_with("stiffness_mnm,alpha_deg,"), "{header}");
}

#[test]
fn messages_that_list_settings_list_them_from_the_registry() {
    let (_, warnings) = bristlebot::explorer::parse_x("x=q");
    assert_eq!(
        warnings,
        vec!["x = 'q' is not one of f, k, alpha, L, M, mu, eta, mus; using the axis f".to_string()]
    );
    let (_, problems) = bristlebot::explorer::pins::parse_pins("z:1");
    assert_eq!(
        problems.iter().map(|p| p.to_string()).collect::<Vec<_>>(),
        vec![
            "pin: pin 1 has 'z:1', not a setting as key:value (k, alpha, L, M, mu, g, mus, eta, \
             A, fmin, fmax); that pin is left out"
                .to_string()
        ]
    );
}
