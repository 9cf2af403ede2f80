//! `bristlebot sensitivities` against computations made here by other routes: each
//! f_inv,loaded against `model::loaded`'s own function at the perturbed bot, each first
//! crossing against `bristlebot inversion` run at the perturbed bot, each peak forward
//! speed against the largest sample of a fine `bristlebot curve` about it.

mod common;

use bristlebot::model::loaded::inversion_frequency_loaded;
use bristlebot::model::params::BotUi;
use bristlebot::BotParams;
use common::{json, run};
use serde_json::Value;

fn strings(args: &[&str]) -> Vec<String> {
    args.iter().map(|s| s.to_string()).collect()
}

fn number(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("{v} is not a number"))
}

/// A case: the bot flags (flag, value) in the order given, and the drive and range flags.
struct Case {
    bot: Vec<(&'static str, f64)>,
    drive: Vec<&'static str>,
}

impl Case {
    /// The command line of `command` for this case with `flag` set to `value` (if any).
    fn args(&self, command: &str, changed: Option<(&str, f64)>) -> Vec<String> {
        let mut out = vec![command.to_string()];
        let mut bot = self.bot.clone();
        if let Some((flag, value)) = changed {
            match bot.iter_mut().find(|(f, _)| *f == flag) {
                Some(entry) => entry.1 = value,
                None => bot.push((flag_static(flag), value)),
            }
        }
        for (flag, value) in bot {
            out.push(flag.to_string());
            out.push(format!("{value}"));
        }
        out.extend(strings(&self.drive));
        out
    }

    /// The bot in UI units with `flag` set to `value`.
    fn ui(&self, changed: Option<(&str, f64)>) -> BotUi {
        let mut ui = BotUi {
            mass_g: 10.5,
            length_mm: 8.0,
            mu: 5.0,
            stiffness_mnm: 3.5,
            alpha_deg: 35.2,
            gravity: 9.81,
            friction_limit: bristlebot::model::params::ABSENT,
        };
        for (flag, value) in self.bot.iter().copied().chain(changed) {
            match flag {
                "--mass-g" => ui.mass_g = value,
                "--length-mm" => ui.length_mm = value,
                "--mu" => ui.mu = value,
                "--stiffness-mnm" => ui.stiffness_mnm = value,
                "--alpha-deg" => ui.alpha_deg = value,
                other => panic!("unexpected flag {other}"),
            }
        }
        ui
    }
}

fn flag_static(flag: &str) -> &'static str {
    [
        "--mass-g",
        "--length-mm",
        "--mu",
        "--stiffness-mnm",
        "--alpha-deg",
    ]
    .into_iter()
    .find(|f| *f == flag)
    .unwrap_or_else(|| panic!("unexpected flag {flag}"))
}

/// The largest mean velocity (mm/s) of a fine `curve` within `half_width` Hz of `f_hz`.
fn fine_maximum(case: &Case, changed: Option<(&str, f64)>, f_hz: f64) -> f64 {
    fine_extreme(case, changed, f_hz, 1.0)
}

/// The largest `sign` times the mean velocity (mm/s) of a fine `curve` within `half_width`
/// Hz of `f_hz` (sign -1: the fastest backward drift, as a positive number).
fn fine_extreme(case: &Case, changed: Option<(&str, f64)>, f_hz: f64, sign: f64) -> f64 {
    let half_width = 0.02;
    let mut args = case.args("curve", changed);
    // The curve takes the drive but not the range of the sensitivities' case; its window
    // stays inside that range (1-60 Hz unless the case sets its top), where the peaks are
    // sought: a peak at the range's end is its end value.
    let mut f_max = 60.0;
    if let Some(i) = args.iter().position(|a| a == "--f-max-hz") {
        f_max = args[i + 1].parse().expect("a number");
        args.drain(i..i + 2);
    }
    args.extend(strings(&["--points", "401"]));
    args.push("--f-min-hz".into());
    args.push(format!("{}", (f_hz - half_width).max(1.0)));
    args.push("--f-max-hz".into());
    args.push(format!("{}", (f_hz + half_width).min(f_max)));
    let out = run(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let column = header
        .iter()
        .position(|c| *c == "mean_velocity_mm_s")
        .expect("a mean_velocity_mm_s column");
    lines
        .filter_map(|l| l.split(',').nth(column)?.parse::<f64>().ok())
        .map(|v| sign * v)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Check every computed row of `case` against the independent computations.
fn check(case: &Case) {
    let report = json(&case.args("sensitivities", None));
    let base_crossing = json(&case.args("inversion", None))["first_crossing_hz"].as_f64();
    let base = &report["base"];
    assert_eq!(base["first_crossing_hz"].as_f64(), base_crossing);
    let base_loaded = number(&base["f_inv_loaded_hz"]);
    let base_bot = BotParams::from_ui_values(&case.ui(None)).expect("a valid bot");
    assert_eq!(
        inversion_frequency_loaded(&base_bot).ok(),
        Some(base_loaded)
    );
    let base_peak = number(&base["peak"]["speed_mm_s"]);
    let fine = fine_maximum(case, None, number(&base["peak"]["f_hz"]));
    check_peak(base_peak, fine, "the design");
    // The backward peak likewise, against the fine sweep's most negative sample.
    let back = number(&base["peak_backward"]["speed_mm_s"]);
    let fine_back = fine_extreme(case, None, number(&base["peak_backward"]["f_hz"]), -1.0);
    check_peak(-back, fine_back, "the design, backward");
    let rows = report["rows"].as_array().expect("rows");
    let keys: Vec<&str> = rows
        .iter()
        .filter_map(|r| r["parameter"].as_str())
        .collect();
    assert_eq!(keys, ["k", "alpha", "L", "M", "mu"]);
    // The rows' independent computations (each runs the CLI a few times; the fine curve
    // at a peak on the contact edge runs the hybrid model at half its 401 points) side by
    // side, one thread per row: a failed check panics its thread, and the scope with it.
    let base_values = BaseValues {
        crossing: base_crossing,
        loaded: base_loaded,
        peak: base_peak,
    };
    let base_values = &base_values;
    std::thread::scope(|scope| {
        for row in rows {
            scope.spawn(move || check_row(case, row, base_values));
        }
    });
}

/// The design's own values the rows' changes are taken from.
struct BaseValues {
    crossing: Option<f64>,
    loaded: f64,
    peak: f64,
}

/// Check one row of the sensitivities report against the independent computations.
fn check_row(case: &Case, row: &Value, base: &BaseValues) {
    let (base_crossing, base_loaded, base_peak) = (base.crossing, base.loaded, base.peak);
    let flag = row["flag"].as_str().expect("a flag");
    let (from, to) = (number(&row["from"]), number(&row["to"]));
    // (serde_json reads numbers to within an ulp, not always exactly)
    assert!(
        (to - from * 1.1).abs() <= 4.0 * f64::EPSILON * to,
        "{flag}: {to}"
    );
    assert_eq!(row["outcome"], "computed", "{flag}: {row}");
    let changed = Some((flag, to));
    // f_inv,loaded: the library's own closed form at the perturbed bot.
    let bot = BotParams::from_ui_values(&case.ui(changed)).expect("a valid bot");
    let loaded = inversion_frequency_loaded(&bot).expect("f_inv,loaded");
    let f = &row["f_inv_loaded_hz"];
    assert!(
        (number(&f["value"]) - loaded).abs() <= 1e-12 * loaded,
        "{flag}: {f}"
    );
    assert!((number(&f["change"]) - (loaded - base_loaded)).abs() <= 1e-12 * loaded);
    let percent = 100.0 * (loaded - base_loaded) / base_loaded;
    assert!(
        (number(&f["percent"]) - percent).abs() <= 1e-9,
        "{flag}: {f}"
    );
    // The first crossing: `bristlebot inversion` at the perturbed bot.
    let inversion = json(&case.args("inversion", changed));
    let crossing = number(&inversion["first_crossing_hz"]);
    let c = &row["first_crossing_hz"];
    assert!(
        (number(&c["value"]) - crossing).abs() <= 1e-12 * crossing,
        "{flag}: {c}"
    );
    let base_crossing = base_crossing.expect("the design crosses");
    let change = crossing - base_crossing;
    assert!(
        (number(&c["change"]) - change).abs() <= 1e-12 * crossing,
        "{flag}: {c}"
    );
    // The peak: the largest sample of a fine independent sweep about it.
    let p = &row["peak_speed_mm_s"];
    let peak = number(&p["value"]);
    let fine = fine_maximum(case, changed, number(&row["peak_f_hz"]));
    check_peak(peak, fine, flag);
    assert!((number(&p["change"]) - (peak - base_peak)).abs() <= 1e-12 * peak.abs());
    let back = &row["peak_backward_speed_mm_s"];
    assert!(number(&back["value"]) < 0.0, "{flag}: {back}");
    assert!(row["peak_backward_f_hz"].as_f64().is_some(), "{flag}");
}

/// The refined peak is at least the fine sweep's largest sample (up to the sweep's own
/// accuracy, 1e-8 relative) and within 1e-6 of it (the sweep's spacing, 1e-4 Hz, costs
/// less than that at a smooth maximum).
fn check_peak(peak: f64, fine: f64, what: &str) {
    assert!(peak > 0.0 && fine.is_finite(), "{what}: {peak} {fine}");
    assert!(
        peak >= fine - 1e-8 * peak,
        "{what}: peak {peak} below the sweep's {fine}"
    );
    assert!(
        peak - fine <= 1e-6 * peak,
        "{what}: peak {peak}, sweep's maximum {fine}"
    );
}

#[test]
fn the_prototype_at_eta_0_3_against_inversion_loaded_and_a_fine_sweep() {
    check(&Case {
        bot: Vec::new(),
        drive: vec!["--eta", "0.3"],
    });
}

#[test]
fn another_bot_with_the_amplitude_held_against_the_same() {
    check(&Case {
        bot: vec![
            ("--mass-g", 20.0),
            ("--length-mm", 12.0),
            ("--mu", 3.0),
            ("--stiffness-mnm", 8.0),
            ("--alpha-deg", 25.0),
        ],
        drive: vec!["--amplitude-mm", "0.2", "--f-max-hz", "40"],
    });
}

#[test]
fn rows_beyond_the_range_or_collapsing_say_so_and_bad_input_is_one_line() {
    // alpha = 85 deg: +10% is 93.5 deg, beyond the range's 89 deg; M at 95% of what the
    // bristles hold: +10% of M (and of L) collapses them.
    let report = json(&strings(&[
        "sensitivities",
        "--alpha-deg",
        "85",
        "--stiffness-mnm",
        "60",
        "--eta",
        "0.1",
        "--f-max-hz",
        "20",
    ]));
    let alpha = &report["rows"][1];
    assert_eq!(alpha["outcome"], "out_of_range", "{alpha}");
    assert_eq!(number(&alpha["max"]), 89.0);
    assert!(alpha["text"].as_str().unwrap_or_default().contains("89"));
    let free = std::f64::consts::FRAC_PI_2 - 35.2f64.to_radians();
    let mass_g = 0.95 * 3.5e-3 * free / (9.81 * 8e-3) * 1e3;
    let report = json(&[
        "sensitivities".to_string(),
        "--mass-g".into(),
        format!("{mass_g}"),
        "--eta".into(),
        "0.05".into(),
        "--f-max-hz".into(),
        "20".into(),
    ]);
    for i in [2, 3] {
        let row = &report["rows"][i];
        assert_eq!(row["outcome"], "collapses", "{row}");
        assert!(number(&row["min_stiffness_mnm"]) > 3.5, "{row}");
    }
    for args in [
        strings(&["sensitivities"]),
        strings(&["sensitivities", "--eta", "0.1", "--freq-hz", "10"]),
        strings(&["sensitivities", "--eta", "0.1", "--stiffness-mnm", "0.1"]),
    ] {
        let out = run(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{args:?}: {stderr}");
        assert!(out.stdout.is_empty());
    }
}
