//! The settings registry against the page: every slider and number field of
//! `www/index.html` has the registry's id, URL key (`name`), range, step and default, so
//! the page is right before its script runs. And the registry drives the URL both ways.

use bristlebot::explorer::query::{parse_query, to_query};
use bristlebot::explorer::Settings;
use bristlebot::model::registry::{SettingKey, SETTINGS};
use std::collections::HashMap;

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
        check_default(setting.key, number(field, "value", id), id);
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
