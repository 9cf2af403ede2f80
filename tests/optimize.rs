//! The speed optimiser against independent scans of the full model: it beats the best
//! cell of a 64 x 64 design map over the same ranges (two bots, both directions), its
//! optimum's speed is that of a fresh reference solve, where the speed grows until the
//! contact margin it stops at the margin that a bisection of n_min finds, and the CLI
//! prints the library's answer and names bad flags.

mod common;

use bristlebot::jobs::map::{solve_map, MapSpec};
use bristlebot::jobs::optimize::{
    optimize, ActiveConstraint, Constraints, FrequencyTarget, Objective, OptimizeRequest, Optimum,
    VariedRange,
};
use bristlebot::jobs::{settings_at, ParameterRange, Settings, VariedParameter};
use bristlebot::model::registry::SettingKey;
use bristlebot::report::point::{evaluate_point, BotSummary, FullModel, FullStatus};
use bristlebot::Drive;

/// Points along each axis of the comparison map (the page's map).
const MAP_POINTS: usize = 64;

/// How far a map cell may beat the optimum (mm/s, relative to the best cell's speed): the
/// map's cells are solved at interactive accuracy (spectral tail 1e-8, about 1e-6 of
/// `<w>`), the optimum at reference accuracy; anything larger would be a cell the
/// optimiser missed.
const MAP_AGREEMENT: f64 = 1e-5;

/// Agreement of the optimum's reported speed with a fresh reference solve at its values:
/// both are reference solves of the same settings (tail 1e-10), from different guesses.
const RESOLVE_AGREEMENT: f64 = 1e-8;

fn settings(values: &[(SettingKey, f64)]) -> Settings {
    let mut s = Settings::default();
    for &(k, v) in values {
        s.set(k, v);
    }
    s
}

fn request(
    objective: Objective,
    freq_hz: f64,
    vary: &[(VariedParameter, f64, f64)],
    base: Settings,
) -> OptimizeRequest {
    let vary = vary
        .iter()
        .map(|&(p, a, b)| VariedRange::new(p, a, b).expect("range"))
        .collect();
    let mut base = base;
    base.set(SettingKey::Frequency, freq_hz);
    OptimizeRequest::new(
        objective,
        FrequencyTarget::At(freq_hz),
        vary,
        base,
        Constraints::default(),
    )
    .expect("request")
}

/// The best cell of a 64 x 64 map over the request's two ranges that keeps the
/// request's constraints (n_min at least the margin, the loaded angle at most the
/// limit): its signed speed and position.
fn best_map_cell(r: &OptimizeRequest) -> (f64, f64, f64) {
    let axis = |i: usize| {
        let v = r.vary[i];
        ParameterRange::new(v.parameter, v.from, v.to, MAP_POINTS).expect("axis")
    };
    let spec = MapSpec::new(axis(0), axis(1), r.base.clone()).expect("map");
    let grid = solve_map(&spec, 2, &|_| {});
    let margin = r.constraints.contact_margin.expect("a margin");
    let sign = r.objective.sign();
    let mut best: Option<(f64, f64, f64)> = None;
    for cell in grid.solved_cells() {
        let (Some(v), Some(n)) = (cell.mean_velocity_mm_s, cell.n_min) else {
            continue;
        };
        if cell.status != FullStatus::Ok || n < margin {
            continue;
        }
        let s = settings_at(
            &settings_at(&r.base, r.vary[0].parameter, cell.x),
            r.vary[1].parameter,
            cell.y,
        );
        let bot = s.validate().expect("a solved cell is valid");
        let angle = BotSummary::new(&bot).expect("summary").loaded_angle_deg;
        if angle > r.constraints.max_loaded_angle_deg {
            continue;
        }
        if best.is_none_or(|b| sign * v > sign * b.0) {
            best = Some((v, cell.x, cell.y));
        }
    }
    best.expect("a feasible cell")
}

/// The full model at `s`, solved afresh at reference accuracy (no guess, as `point`
/// solves it); `None` for settings without a valid bot.
fn fresh_full(s: &Settings) -> Option<FullModel> {
    let bot = s.validate().ok()?;
    let drive = Drive {
        freq_hz: s.freq_hz(),
        amplitude: s.amplitude(),
    };
    evaluate_point(&bot, &drive, None).ok().map(|(r, _)| r.full)
}

/// The optimum's settings solved afresh at reference accuracy (no guess): its speed.
fn resolved_speed(r: &OptimizeRequest, optimum: &Optimum) -> (f64, f64) {
    let s = optimum
        .values
        .iter()
        .zip(&r.vary)
        .fold(r.base.clone(), |s, (v, range)| {
            settings_at(&s, range.parameter, v.value)
        });
    let full = fresh_full(&s).expect("the optimum is valid");
    assert_eq!(full.status, FullStatus::Ok);
    (
        full.mean_velocity_mm_s.expect("a speed"),
        full.n_min.expect("n_min"),
    )
}

fn check_against_map(r: &OptimizeRequest) {
    let optimum = optimize(r, &mut |_| {}).expect("an optimum");
    let (cell_speed, cx, cy) = best_map_cell(r);
    let sign = r.objective.sign();
    println!(
        "{:?} at {} Hz: optimum {:.6} mm/s at {:?} ({} orbits); best map cell {cell_speed:.6} mm/s at ({cx:.4}, {cy:.4})",
        r.objective,
        r.base.freq_hz(),
        optimum.speed_mm_s,
        optimum.values.iter().map(|v| v.value).collect::<Vec<_>>(),
        optimum.orbits_solved
    );
    assert!(
        sign * optimum.speed_mm_s >= sign * cell_speed - MAP_AGREEMENT * cell_speed.abs(),
        "the optimiser's {} mm/s is beaten by the map's {cell_speed} mm/s at ({cx}, {cy})",
        optimum.speed_mm_s
    );
    let (speed, n_min) = resolved_speed(r, &optimum);
    assert!(
        (speed - optimum.speed_mm_s).abs() <= RESOLVE_AGREEMENT * speed.abs(),
        "reported {} mm/s, a fresh solve {speed}",
        optimum.speed_mm_s
    );
    assert!(n_min >= r.constraints.contact_margin.unwrap_or(0.0));
    assert!(optimum.loaded_angle_deg <= r.constraints.max_loaded_angle_deg);
}

#[test]
fn the_fastest_backward_prototype_at_50_hz_beats_every_cell_of_a_64_by_64_map() {
    // The student's question: k and alpha over their sliders' ranges, eta 0.1.
    let r = request(
        Objective::MaxBackwardSpeed,
        50.0,
        &[
            (VariedParameter::Stiffness, 0.5, 50.0),
            (VariedParameter::Angle, 5.0, 75.0),
        ],
        settings(&[(SettingKey::Eta, 0.1)]),
    );
    check_against_map(&r);
}

#[test]
fn another_bot_forward_over_mass_and_length_beats_every_cell_of_a_64_by_64_map() {
    // A heavier, softer bot driven harder at 12 Hz, forward, over M and L: the speed
    // grows towards the contact margin, so the optimum sits on a constraint.
    let r = request(
        Objective::MaxForwardSpeed,
        12.0,
        &[
            (VariedParameter::Mass, 2.0, 40.0),
            (VariedParameter::Length, 2.0, 20.0),
        ],
        settings(&[
            (SettingKey::Stiffness, 6.0),
            (SettingKey::Angle, 25.0),
            (SettingKey::Friction, 3.0),
            (SettingKey::Eta, 0.4),
        ]),
    );
    check_against_map(&r);
}

/// n_min of the prototype at `freq_hz` and `eta` (reference solve).
fn n_min_at(freq_hz: f64, eta: f64) -> Option<f64> {
    let full = fresh_full(&settings(&[
        (SettingKey::Frequency, freq_hz),
        (SettingKey::Eta, eta),
    ]))?;
    (full.status == FullStatus::Ok)
        .then_some(full.n_min)
        .flatten()
}

#[test]
fn where_speed_grows_until_contact_the_optimum_stops_at_the_margin() {
    // The prototype at 10 Hz goes forward faster with eta until n_min reaches the margin.
    // Independent reference: bisection of n_min(eta) = margin by fresh reference solves.
    let r = request(
        Objective::MaxForwardSpeed,
        10.0,
        &[(VariedParameter::Eta, 0.0, 1.5)],
        Settings::default(),
    );
    let optimum = optimize(&r, &mut |_| {}).expect("an optimum");
    let margin = r.constraints.contact_margin.expect("a margin");
    let (mut lo, mut hi) = (0.1, 1.5);
    assert!(n_min_at(10.0, lo).is_some_and(|n| n > margin));
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        match n_min_at(10.0, mid) {
            Some(n) if n >= margin => lo = mid,
            _ => hi = mid,
        }
    }
    let eta = optimum.values[0].value;
    println!("optimum eta {eta}, margin reached at {lo} by bisection");
    // The simplex stops at 1e-4 of the range (1.5e-4 in eta) and stays on the feasible
    // side.
    assert!(eta <= lo + 1e-12 && lo - eta < 3e-4, "eta {eta} vs {lo}");
    assert!(optimum
        .active_constraints
        .contains(&ActiveConstraint::ContactMargin { n_min: margin }));
}

#[test]
fn the_cli_prints_the_library_s_optimum_and_names_bad_flags() {
    // The CLI runs the same search: the same numbers, bit for bit, on the same machine.
    let out = common::run(&[
        "optimize",
        "--objective",
        "max-backward-speed",
        "--at-freq-hz",
        "50",
        "--vary",
        "stiffness-mnm,alpha-deg",
        "--eta",
        "0.1",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let r = request(
        Objective::MaxBackwardSpeed,
        50.0,
        &[
            (VariedParameter::Stiffness, 0.5, 50.0),
            (VariedParameter::Angle, 5.0, 75.0),
        ],
        settings(&[(SettingKey::Eta, 0.1)]),
    );
    let optimum = optimize(&r, &mut |_| {}).expect("an optimum");
    assert_eq!(json["speed_mm_s"].as_f64(), Some(optimum.speed_mm_s));
    assert_eq!(json["values"][0]["parameter"], "stiffness-mnm");
    assert_eq!(
        json["values"][1]["value"].as_f64(),
        Some(optimum.values[1].value)
    );
    assert_eq!(
        json["orbits_solved"].as_u64(),
        Some(optimum.orbits_solved as u64)
    );
    assert!(json["active_constraints"].is_array());
    // Bad input: exit status 2 and one line naming the flag, the value and what is allowed.
    let base = ["optimize", "--at-freq-hz", "50", "--eta", "0.1"];
    for (extra, expected) in [
        (
            vec!["--objective", "sideways", "--vary", "alpha-deg"],
            "--objective: 'sideways' is not max-forward-speed or max-backward-speed",
        ),
        (
            vec![
                "--objective",
                "max-forward-speed",
                "--vary",
                "stiffness-mnm:0:30",
            ],
            "--vary: stiffness = 0 mN·m is out of range: allowed 0.001 to 100000 mN·m",
        ),
        (
            vec!["--objective", "max-forward-speed", "--vary", "freq-hz"],
            "--vary: the frequency is fixed by the objective",
        ),
        (
            vec!["--objective", "max-forward-speed", "--vary", "k,alpha-deg"],
            "--vary: 'k' names no parameter",
        ),
        (
            vec!["--objective", "max-forward-speed"],
            "--vary needs a value",
        ),
        (
            vec![
                "--objective",
                "max-forward-speed",
                "--vary",
                "eta",
                "--min-n",
                "1.5",
            ],
            "--min-n: the contact margin 1.5 must be at least 0 and below 1",
        ),
    ] {
        let mut args: Vec<&str> = base.to_vec();
        args.extend(extra);
        let out = common::run(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
    }
}
