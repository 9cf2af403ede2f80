//! `bristlebot curve --vary`: the curve against any parameter equals pointwise `point`
//! runs at the same values, has the varied column first with its unit in the header, and
//! bad input names the parameter.

mod common;

use common::{csv_table as table, error, stdout};
use serde_json::Value;

/// Agreement of `<w>` between the sweep (continued from the previous orbits, chord Newton)
/// and a fresh `point` solve at the reference effort: both converge to rounding and may end
/// on neighbouring rungs of the harmonic ladder (as in `report::sweep`'s tests).
const SAME_ORBIT: f64 = 1e-8;

/// Compare the rows of `curve --vary` at `picks` with `point` run at each row's value of
/// `flag`, with `rest` (the other flags) the same.
fn agrees_with_point(flag: &str, column: &str, range: [&str; 3], rest: &[&str], picks: &[usize]) {
    let mut args = vec![
        "curve", "--vary", flag, "--from", range[0], "--to", range[1], "--points", range[2],
    ];
    args.extend_from_slice(rest);
    let csv = stdout(&args);
    let (header, rows) = table(&csv);
    assert_eq!(header[0], column);
    assert_eq!(rows.len(), range[2].parse::<usize>().unwrap());
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let mut in_contact = 0;
    for &i in picks {
        let row = &rows[i];
        let value = &row[0];
        let flag_arg = format!("--{flag}");
        let mut point_args = vec!["point", flag_arg.as_str(), value.as_str()];
        point_args.extend_from_slice(rest);
        let v: Value = serde_json::from_str(&stdout(&point_args)).expect("JSON");
        // The closed forms are the same numbers (the same bot and drive), to the last
        // digit or two that serde_json's float parsing may round differently.
        for name in ["f_hz", "eta", "amplitude_mm", "w_star", "w_star_loaded"] {
            let csv_value: f64 = row[col(name)].parse().unwrap();
            let point_value = v[name].as_f64().unwrap();
            assert!(
                (csv_value - point_value).abs() <= 1e-14 * point_value.abs(),
                "{flag} = {value}: {name} {csv_value} vs {point_value}"
            );
        }
        assert_eq!(
            row[col("status")],
            v["full"]["status"].as_str().unwrap(),
            "{flag} = {value}"
        );
        match v["full"]["mean_w"].as_f64() {
            Some(w) => {
                let swept: f64 = row[col("mean_w")].parse().unwrap();
                assert!(
                    (swept - w).abs() <= SAME_ORBIT * w.abs(),
                    "{flag} = {value}: <w> {swept} swept, {w} pointwise"
                );
                in_contact += 1;
            }
            None => assert_eq!(row[col("mean_w")], "", "{flag} = {value}"),
        }
    }
    assert!(
        in_contact >= 2,
        "{flag}: too few points in contact to compare"
    );
}

#[test]
fn a_stiffness_sweep_equals_pointwise_runs() {
    agrees_with_point(
        "stiffness-mnm",
        "stiffness_mnm",
        ["1", "20", "20"],
        &["--freq-hz", "12", "--eta", "0.1"],
        &[0, 1, 5, 11, 19],
    );
}

#[test]
fn an_angle_sweep_with_a_fixed_amplitude_equals_pointwise_runs() {
    agrees_with_point(
        "alpha-deg",
        "alpha_deg",
        ["10", "70", "13"],
        &["--freq-hz", "18", "--amplitude-mm", "0.1", "--mass-g", "8"],
        &[0, 4, 7, 12],
    );
}

/// The friction limit mu_s varied like the others (the prototype at 10 Hz and eta = 0.35,
/// where mu_s = 0.4 saturates the friction: docs/MODEL.md, "Friction that saturates"):
/// the rows equal `point --friction-limit` at each value, and a '# friction law:' line
/// says that mu_s is varied.
#[test]
fn a_friction_limit_sweep_equals_pointwise_runs() {
    agrees_with_point(
        "friction-limit",
        "friction_limit",
        ["0.1", "2", "8"],
        &["--freq-hz", "10", "--eta", "0.35"],
        &[0, 2, 5, 7],
    );
    let csv = stdout(&[
        "curve",
        "--vary",
        "friction-limit",
        "--from",
        "0.2",
        "--to",
        "1",
        "--points",
        "2",
        "--freq-hz",
        "10",
        "--eta",
        "0.35",
    ]);
    let first = csv.lines().next().unwrap_or_default();
    assert!(
        first.starts_with("# friction law: F = -mu_s N tanh"),
        "{first}"
    );
    assert!(first.contains("varied"), "{first}");
}

/// A frequency curve names the friction law when the limit is given, and without it the
/// CSV is as before the limit existed (the header its first line).
#[test]
fn a_curve_says_which_friction_law_it_used() {
    let curve = |limit: &[&str]| {
        let mut args = vec![
            "curve",
            "--f-min-hz",
            "5",
            "--f-max-hz",
            "20",
            "--points",
            "2",
            "--eta",
            "0.3",
        ];
        args.extend_from_slice(limit);
        stdout(&args)
    };
    let limited = curve(&["--friction-limit", "0.4"]);
    let mut lines = limited.lines();
    assert_eq!(
        lines.next(),
        Some(
            "# friction law: F = -mu_s N tanh(mu dP/dt / mu_s), the friction limit mu_s = 0.4 \
             (the paper's F = -mu N dP/dt without it)"
        )
    );
    assert_eq!(lines.next(), Some(bristlebot::report::point::CSV_HEADER));
    let paper = curve(&[]);
    assert_eq!(
        paper.lines().next(),
        Some(bristlebot::report::point::CSV_HEADER)
    );
    assert_eq!(paper, curve(&["--friction-limit", "none"]));
}

#[test]
fn the_header_has_the_varied_column_first_and_the_units() {
    let csv = stdout(&[
        "curve",
        "--vary",
        "stiffness-mnm",
        "--from",
        "2",
        "--to",
        "20",
        "--points",
        "3",
        "--freq-hz",
        "12",
        "--eta",
        "0.1",
    ]);
    let plain = stdout(&[
        "curve",
        "--f-min-hz",
        "10",
        "--f-max-hz",
        "12",
        "--points",
        "2",
        "--eta",
        "0.1",
    ]);
    let mut lines = csv.lines();
    let units = lines.next().unwrap();
    assert!(
        units.starts_with("# columns: stiffness_mnm [mN·m, varied], f_hz [Hz]"),
        "{units}"
    );
    assert!(units.contains("mean_velocity_mm_s [mm/s"), "{units}");
    assert_eq!(
        lines.next().unwrap(),
        format!("stiffness_mnm,{}", plain.lines().next().unwrap())
    );
    assert_eq!(lines.count(), 3);
    // The first values are the range's ends, exactly.
    let (_, rows) = table(&csv);
    assert_eq!(rows[0][0], "2");
    assert_eq!(rows[2][0], "20");
    // eta has no unit: [1].
    let csv = stdout(&[
        "curve",
        "--vary",
        "eta",
        "--from",
        "0.05",
        "--to",
        "0.2",
        "--points",
        "2",
        "--freq-hz",
        "12",
    ]);
    assert!(csv.starts_with("# columns: eta [1, varied]"), "{csv}");
    let (header, rows) = table(&csv);
    assert_eq!(header[0], "eta");
    assert_eq!((rows[0][0].as_str(), rows[0][2].as_str()), ("0.05", "0.05"));
}

#[test]
fn bad_input_names_the_parameter() {
    let base = ["curve", "--freq-hz", "12", "--eta", "0.1", "--points", "8"];
    let with = |extra: &[&str]| {
        let mut a: Vec<&str> = base.to_vec();
        a.extend_from_slice(extra);
        error(&a)
    };
    // A value where the bristles collapse (heavy bot, soft bristles).
    let e = with(&[
        "--vary",
        "stiffness-mnm",
        "--from",
        "0.5",
        "--to",
        "10",
        "--mass-g",
        "40",
    ]);
    assert!(
        e.contains("--vary stiffness-mnm = 0.5") && e.contains("collapse"),
        "{e}"
    );
    // An end outside the parameter's range.
    let e = with(&["--vary", "alpha-deg", "--from", "10", "--to", "120"]);
    assert!(e.contains("--vary alpha-deg") && e.contains("120"), "{e}");
    // Not a parameter that can be varied.
    let e = with(&["--vary", "gravity", "--from", "1", "--to", "10"]);
    assert!(
        e.contains("'gravity'") && e.contains("stiffness-mnm"),
        "{e}"
    );
    // The varied parameter given as a flag too.
    let e = with(&[
        "--vary", "mass-g", "--from", "5", "--to", "20", "--mass-g", "10",
    ]);
    assert!(e.contains("--mass-g"), "{e}");
    // A missing end, equal ends.
    let e = with(&["--vary", "length-mm", "--from", "5"]);
    assert!(e.contains("--to"), "{e}");
    let e = with(&["--vary", "length-mm", "--from", "5", "--to", "5"]);
    assert!(e.contains("length-mm") && e.contains("differ"), "{e}");
    // No frequency, or an amplitude flag when eta is varied.
    let e = error(&[
        "curve", "--vary", "mu", "--from", "1", "--to", "9", "--points", "4", "--eta", "0.1",
    ]);
    assert!(e.contains("--freq-hz"), "{e}");
    let e = error(&[
        "curve",
        "--vary",
        "eta",
        "--from",
        "0.1",
        "--to",
        "0.3",
        "--points",
        "4",
        "--freq-hz",
        "12",
        "--eta",
        "0.1",
    ]);
    assert!(e.contains("eta"), "{e}");
}
