//! The `bristlebot` command line: output shape, agreement with the library, bad input.

mod common;

use common::{json, run};
use serde_json::Value;

#[test]
fn point_prints_every_documented_field() {
    let v = json(&["point", "--freq-hz", "7", "--eta", "0.05"]);
    for key in [
        "f_hz",
        "eta",
        "amplitude_mm",
        "epsilon",
        "xi",
        "lambda",
        "gamma",
        "f_inv_hz",
        "f_inv_loaded_hz",
        "loaded_angle_deg",
        "w_star",
        "w_star_loaded",
    ] {
        assert!(v[key].is_f64(), "{key} missing or not a number: {v}");
    }
    let full = &v["full"];
    for key in ["mean_w", "mean_velocity_mm_s", "n_min", "residual"] {
        assert!(full[key].is_f64(), "full.{key}: {full}");
    }
    assert_eq!(full["contact"], Value::Bool(true));
    assert!(full["iterations"].is_u64());
    // Same numbers as the SciPy reference of tests/full_model.rs (prototype, 7 Hz, 0.05).
    let mean_w = full["mean_w"].as_f64().unwrap();
    assert!((mean_w - 0.0013952256312738695).abs() < 1e-8 * mean_w);
    // A = eta g / Omega² = 0.05 * 9.81 / (14 pi)² m = 0.25344 mm (by hand).
    let a = v["amplitude_mm"].as_f64().unwrap();
    assert!((a - 0.05 * 9.81 / (14.0 * std::f64::consts::PI).powi(2) * 1e3).abs() < 1e-12);
    // mean speed = eps Omega L cos(alpha) <w>, in mm/s
    let eps = v["epsilon"].as_f64().unwrap();
    let scale = eps * 14.0 * std::f64::consts::PI * 8.0 * 35.2_f64.to_radians().cos();
    let speed = full["mean_velocity_mm_s"].as_f64().unwrap();
    assert!((speed - scale * mean_w).abs() < 1e-12 * scale);
}

#[test]
fn amplitude_in_mm_sets_eta() {
    // A = 0.1 mm at 20 Hz: eta = 1e-4 * (40 pi)² / 9.81 = 1.60954... (by hand).
    let v = json(&["point", "--freq-hz", "20", "--amplitude-mm", "0.1"]);
    let eta = v["eta"].as_f64().unwrap();
    assert!((eta - 1e-4 * (40.0 * std::f64::consts::PI).powi(2) / 9.81).abs() < 1e-12);
}

#[test]
fn contact_loss_gives_null_means() {
    let v = json(&["point", "--freq-hz", "2", "--eta", "1.2"]);
    let full = &v["full"];
    assert_eq!(full["contact"], Value::Bool(false));
    assert!(full["mean_w"].is_null() && full["mean_velocity_mm_s"].is_null());
    assert_eq!(full["status"], "contact_lost");
    if let Some(n) = full["n_min"].as_f64() {
        assert!(n <= 0.0);
    }
}

#[test]
fn curve_prints_csv_with_the_documented_header() {
    let out = run(&[
        "curve",
        "--f-min-hz",
        "1",
        "--f-max-hz",
        "60",
        "--points",
        "12",
        "--eta",
        "0.1",
    ]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    for col in [
        "f_hz",
        "w_star",
        "w_star_loaded",
        "mean_w",
        "mean_velocity_mm_s",
        "n_min",
        "contact",
    ] {
        assert!(header.contains(&col), "{col} not in {header:?}");
    }
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 12);
    let f_col = header.iter().position(|c| *c == "f_hz").unwrap();
    assert_eq!(rows[0][f_col], "1");
    assert_eq!(rows[11][f_col], "60");
    for r in &rows {
        assert_eq!(r.len(), header.len());
        for cell in r {
            assert!(!cell.contains("NaN") && !cell.contains("inf"), "{r:?}");
        }
    }
}

#[test]
fn help_documents_every_flag_with_units() {
    let out = run(&["--help"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    for flag in [
        "--mass-g [g]",
        "--length-mm",
        "--mu",
        "--stiffness-mnm",
        "--alpha-deg",
        "--gravity",
        "--freq-hz",
        "--eta",
        "--amplitude-mm",
        "--f-min-hz",
        "--f-max-hz",
        "--points",
    ] {
        let name = flag.split(' ').next().unwrap();
        assert!(text.contains(name), "{name} not in help");
    }
    for unit in ["[g]", "[mm]", "[s/m]", "[mN·m]", "[deg]", "[m/s²]", "[Hz]"] {
        assert!(text.contains(unit), "{unit} not in help");
    }
}

/// Each bad command line exits with status 2 and one line on stderr that names the
/// problem; nothing on stdout, no panic message or backtrace.
#[test]
fn bad_input_exits_2_with_one_clear_line() {
    let cases: [(&[&str], &str); 14] = [
        (
            &["point", "--mass-g", "-3", "--eta", "0.1"],
            "mass = -3 g is out of range",
        ),
        (
            &["point", "--mass-g", "abc", "--eta", "0.1"],
            "'abc' is not a number",
        ),
        (
            &["point", "--length-mm", "NaN", "--eta", "0.1"],
            "length = NaN",
        ),
        (
            &["point", "--alpha-deg", "inf", "--eta", "0.1"],
            "angle = inf",
        ),
        (
            &["point", "--stiffness-mnm", "0.5", "--eta", "0.1"],
            "collapse",
        ),
        (
            &["point", "--freq-hz", "0", "--eta", "0.1"],
            "frequency = 0 Hz",
        ),
        (&["point", "--eta", "7"], "eta = 7 is out of range"),
        (
            &["point", "--eta", "0.1", "--amplitude-mm", "0.1"],
            "not both",
        ),
        (&["point"], "amplitude is missing"),
        (&["point", "--eta"], "--eta needs a value"),
        (
            &["point", "--bogus", "1", "--eta", "0.1"],
            "unknown flag '--bogus'",
        ),
        (&["walk"], "unknown command 'walk'"),
        (
            &[
                "curve",
                "--f-min-hz",
                "10",
                "--f-max-hz",
                "5",
                "--points",
                "9",
                "--eta",
                "0.1",
            ],
            "f-max",
        ),
        (
            &[
                "curve",
                "--f-min-hz",
                "1",
                "--f-max-hz",
                "60",
                "--points",
                "2.5",
                "--eta",
                "0.1",
            ],
            "points = 2.5",
        ),
    ];
    for (args, expected) in cases {
        let out = run(args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(out.stdout.is_empty(), "{args:?}");
        assert_eq!(stderr.lines().count(), 1, "{args:?}: {stderr}");
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked") && !stderr.contains("backtrace"));
    }
}

/// A fixed shaker amplitude whose eta leaves the range somewhere in the sweep is refused.
#[test]
fn fixed_amplitude_sweep_outside_the_eta_range_is_refused() {
    let out = run(&[
        "curve",
        "--f-min-hz",
        "1",
        "--f-max-hz",
        "200",
        "--points",
        "5",
        "--amplitude-mm",
        "1",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("amplitude = 1 mm") && stderr.contains("eta"),
        "{stderr}"
    );
}
