//! `bristlebot map` against `bristlebot point`: random cells of two maps agree with a
//! fresh solve at the same settings, the CSV's header follows the varied parameters'
//! names, bad axis specs are named, and a 16x16 map's time is printed.

mod common;

use common::run;
use std::time::Instant;

/// One CSV row of a map: x and y as printed, mean_w, status.
type CellRow = (String, String, Option<f64>, String);

/// The map's rows under its header, as (x, y, mean_w, status) of each cell.
fn map_cells(args: &[&str]) -> (String, Vec<CellRow>) {
    let out = run(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).expect("CSV is UTF-8");
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header = lines.next().expect("a header").to_string();
    let cells = lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            assert_eq!(f.len(), 6, "{l}");
            let mean_w = (!f[2].is_empty()).then(|| f[2].parse::<f64>().expect("mean_w"));
            (f[0].into(), f[1].into(), mean_w, f[5].into())
        })
        .collect();
    (header, cells)
}

/// The status and mean_w of `bristlebot point` at the cell's settings; "invalid" when the
/// point is refused (exit status 2: the bristles collapse).
fn point(flags: &[&str], x: (&str, &str), y: (&str, &str)) -> (String, Option<f64>) {
    let mut args = vec!["point"];
    args.extend_from_slice(flags);
    args.extend_from_slice(&[x.0, x.1, y.0, y.1]);
    let out = run(&args);
    if out.status.code() == Some(2) {
        return ("invalid".into(), None);
    }
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let full = &v["full"];
    (
        full["status"].as_str().expect("status").to_string(),
        full["mean_w"].as_f64(),
    )
}

/// Agreement of a map cell's `<w>` with `point`'s. The map's cell is a continued solve at
/// interactive effort (the previous cell of its row is the guess, spectral tail 1e-8, at
/// most 64 harmonics), `point` a fresh one at reference effort (tail 1e-10, linear
/// guess): the same orbit, resolved to different tails. tests/full_model.rs measures the
/// interactive sweep against the reference at 2e-10 relative and asserts 1e-8; the map's
/// continuation is that same sweep along its rows, so it is held to the same 1e-8.
const SAME_MEAN_W: f64 = 1e-8;

/// A small deterministic generator (64-bit LCG), so the "random" cells are reproducible.
fn picks(seed: u64, n: usize, below: usize) -> Vec<usize> {
    let mut state = seed;
    (0..n)
        .map(|_| {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 33) as usize) % below
        })
        .collect()
}

/// Random cells of `map` (flags `bot` besides `--x`, `--y`) against `point`; returns how
/// many of each status were compared.
fn check_random_cells(x: &str, y: &str, bot: &[&str], seed: u64, n: usize) -> Vec<String> {
    let mut args = vec!["map", "--x", x, "--y", y];
    args.extend_from_slice(bot);
    let (_, cells) = map_cells(&args);
    let flag = |spec: &str| format!("--{}", spec.split(':').next().unwrap_or(""));
    let (fx, fy) = (flag(x), flag(y));
    let mut seen = Vec::new();
    for i in picks(seed, n, cells.len()) {
        let (cx, cy, mean_w, status) = &cells[i];
        let (want_status, want_w) = point(bot, (&fx, cx), (&fy, cy));
        let at = format!("{fx} {cx} {fy} {cy}");
        assert_eq!(status, &want_status, "{at}");
        match (mean_w, want_w) {
            (Some(got), Some(want)) => assert!(
                (got - want).abs() <= SAME_MEAN_W * want.abs(),
                "{at}: map {got}, point {want}"
            ),
            (got, want) => assert_eq!(*got, want, "{at}"),
        }
        seen.push(status.clone());
    }
    seen
}

#[test]
fn random_cells_of_the_prototype_map_agree_with_point() {
    let seen = check_random_cells(
        "freq-hz:1:60:64",
        "alpha-deg:10:60:64",
        &["--eta", "0.1"],
        14,
        16,
    );
    assert!(seen.iter().filter(|s| *s == "ok").count() >= 8, "{seen:?}");
}

/// Stiffness against eta (varying eta holds eta, so no amplitude flag is given): small k
/// collapses the bristles (invalid cells) and large eta loses contact, so every status
/// but "not converged" turns up.
#[test]
fn random_cells_of_a_map_with_collapse_and_contact_loss_agree_with_point() {
    let seen = check_random_cells(
        "stiffness-mnm:0.3:6:12",
        "eta:0.05:0.8:12",
        &["--freq-hz", "12"],
        3,
        20,
    );
    for status in ["ok", "invalid", "contact_lost"] {
        assert!(seen.iter().any(|s| s == status), "no {status} in {seen:?}");
    }
}

#[test]
fn the_header_names_the_varied_parameters_and_every_cell_has_a_row() {
    let (header, cells) = map_cells(&[
        "map",
        "--x",
        "mass-g:5:20:3",
        "--y",
        "mu:1:9:4",
        "--amplitude-mm",
        "0.05",
    ]);
    assert_eq!(header, "mass_g,mu,mean_w,mean_velocity_mm_s,n_min,status");
    assert_eq!(cells.len(), 12);
    // Rows of increasing y, each of increasing x.
    assert_eq!((cells[0].0.as_str(), cells[0].1.as_str()), ("5", "1"));
    assert_eq!((cells[1].0.as_str(), cells[1].1.as_str()), ("12.5", "1"));
    assert_eq!(
        (cells[3].0.as_str(), cells[3].1.as_str()),
        ("5", "3.6666666666666665")
    );
    let (header, _) = map_cells(&[
        "map",
        "--x",
        "freq-hz:1:60:2",
        "--y",
        "alpha-deg:10:60:2",
        "--eta",
        "0.1",
    ]);
    assert_eq!(
        header,
        "freq_hz,alpha_deg,mean_w,mean_velocity_mm_s,n_min,status"
    );
}

#[test]
fn bad_specs_are_named() {
    let cases: [(&[&str], &str); 7] = [
        (
            &["--x", "freq:1:60:4", "--y", "alpha-deg:10:60:4"],
            "--x: 'freq' is not a parameter",
        ),
        (
            &["--x", "freq-hz:1:60:4", "--y", "alpha-deg:10:60"],
            "--y: 'alpha-deg:10:60' is not NAME:FROM:TO:POINTS",
        ),
        (
            &["--x", "freq-hz:1:60:1", "--y", "alpha-deg:10:60:4"],
            "--x: freq-hz has 1 points",
        ),
        (
            &["--x", "freq-hz:1:60:4", "--y", "alpha-deg:10:100:4"],
            "--y: ",
        ),
        (
            &["--x", "freq-hz:5:5:4", "--y", "alpha-deg:10:60:4"],
            "--x: freq-hz runs from 5 to 5",
        ),
        (
            &["--x", "eta:0.1:0.2:4", "--y", "eta:0.1:0.3:4"],
            "--x and --y both vary eta",
        ),
        (&["--x", "freq-hz:1:60:4"], "--y needs a value"),
    ];
    for (flags, message) in cases {
        let mut args = vec!["map"];
        args.extend_from_slice(flags);
        args.extend_from_slice(&["--eta", "0.1"]);
        let out = run(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(message), "{args:?}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
        assert!(out.stdout.is_empty());
    }
    let out = run(&["map", "--x", "freq-hz:1:60:4", "--y", "mu:1:3:3"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("amplitude is missing"));
}

/// The target is a 16x16 CLI map in under 1 s; the machine's load varies, so the
/// time is printed (`cargo test --release --test map -- --nocapture`), not asserted.
#[test]
fn a_16_by_16_map_is_timed() {
    let start = Instant::now();
    let (_, cells) = map_cells(&[
        "map",
        "--x",
        "freq-hz:1:60:16",
        "--y",
        "alpha-deg:10:60:16",
        "--eta",
        "0.1",
    ]);
    let elapsed = start.elapsed();
    assert_eq!(cells.len(), 256);
    println!(
        "16x16 map (f 1-60 Hz x alpha 10-60 deg, eta 0.1): {elapsed:.2?} wall, process included"
    );
}

/// The map drawn (into plotters' SVG backend) from 320 to 1600 px wide, light and dark,
/// in both units, while computing and complete: no two text boxes overlap, none leaves
/// the canvas, text is at least 12 px high, and the plot keeps room for the cells.
#[test]
fn the_map_drawing_is_readable_from_320_to_1600_px() {
    use bristlebot::draw::layout::first_problem;
    use bristlebot::draw::map::draw_map;
    use bristlebot::draw::{ChartStyle, Units};
    use bristlebot::explorer::Settings;
    use bristlebot::jobs::map::{solve_map, MapGrid, MapSpec};
    use plotters::prelude::*;

    let spec = MapSpec::page(&Settings::default(), "f", "alpha", 16).expect("a map of f and alpha");
    let complete = solve_map(&spec, 2, &|_| {});
    let mut partial = MapGrid::new(spec.clone());
    for cell in complete.solved_cells().take(100) {
        partial.insert(cell.clone());
    }
    let out_dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"));
    for (w, h) in [(320, 300), (390, 340), (640, 420), (1000, 520), (1600, 700)] {
        for dark in [false, true] {
            for (grid, units) in [(&complete, Units::MmPerS), (&partial, Units::Normalised)] {
                let data = grid.draw_data(units, Some((21.0, 35.2)));
                let mut svg = String::new();
                let drawn = {
                    let area = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
                    let style = ChartStyle {
                        scale: 1.0,
                        dark,
                        compact: w < 560,
                    };
                    draw_map(&area, &data, &style).expect("the map draws")
                };
                let at = format!("{w}x{h} dark {dark} {units:?}");
                if let Some(p) = first_problem(&drawn.labels, w as f64, h as f64) {
                    panic!("{at}: {p}");
                }
                for l in &drawn.labels {
                    assert!(l.h >= 12.0, "{at}: {:?} is {} px high", l.text, l.h);
                }
                let g = drawn.geometry;
                assert!(g.x_px.1 - g.x_px.0 >= 0.5 * w as f64, "{at}: {g:?}");
                assert!(g.y_px.1 - g.y_px.0 >= 0.4 * h as f64, "{at}: {g:?}");
                let texts: Vec<&str> = drawn.labels.iter().map(|l| l.text.as_str()).collect();
                assert!(texts.iter().any(|t| t.contains("(Hz)")), "{at}: {texts:?}");
                assert!(texts.iter().any(|t| t.contains("(deg)")), "{at}: {texts:?}");
                let file = format!(
                    "map-{w}x{h}-{}-{units:?}.svg",
                    if dark { "dark" } else { "light" }
                );
                std::fs::write(out_dir.join(file), &svg).expect("the SVG is written");
            }
        }
    }
}

/// The friction limit mapped against f (at the prototype, eta = 0.3): random cells agree
/// with `point --friction-limit` at the same settings, and the CSV says the law before its
/// header; a map with the limit held names its value, one without it has no such line (its
/// CSV is as before the limit existed: the header first).
#[test]
fn the_friction_limit_maps_like_the_other_parameters() {
    let seen = check_random_cells(
        "friction-limit:0.1:2:8",
        "freq-hz:5:30:8",
        &["--eta", "0.3"],
        26,
        8,
    );
    assert!(seen.iter().filter(|s| *s == "ok").count() >= 4, "{seen:?}");
    let first_line = |args: &[&str]| {
        let out = run(args);
        assert!(out.status.success());
        let text = String::from_utf8(out.stdout).expect("CSV is UTF-8");
        text.lines().next().unwrap_or_default().to_string()
    };
    let varied = first_line(&[
        "map",
        "--x",
        "friction-limit:0.1:2:2",
        "--y",
        "freq-hz:5:30:2",
        "--eta",
        "0.3",
    ]);
    assert!(
        varied.starts_with("# friction law: F = -mu_s N tanh"),
        "{varied}"
    );
    assert!(varied.contains("varied"), "{varied}");
    let held = first_line(&[
        "map",
        "--x",
        "alpha-deg:20:40:2",
        "--y",
        "freq-hz:5:30:2",
        "--eta",
        "0.3",
        "--friction-limit",
        "0.4",
    ]);
    assert!(held.contains("mu_s = 0.4"), "{held}");
    let paper = first_line(&[
        "map",
        "--x",
        "alpha-deg:20:40:2",
        "--y",
        "freq-hz:5:30:2",
        "--eta",
        "0.3",
    ]);
    assert_eq!(
        paper,
        "alpha_deg,freq_hz,mean_w,mean_velocity_mm_s,n_min,status"
    );
}
