//! The coverage of the friction limit mu_s = 0.4 over a random sample of the sliders'
//! domain (k 0.5-50 mN·m, alpha 5-75°, M 1-100 g, L 1-30 mm, mu 0.1-50 s/m, f 0.5-100 Hz,
//! eta 0-2) through the CLI's `point` path: the fraction of the valid points with a mean
//! velocity (in contact, hopping or irregular), and every other point with its verdict,
//! which must be jamming with its condition mu_s >= tan(alpha + phi) holding at the point
//! or the bristle reaching 90 deg (tests/common/friction_coverage.rs). Exits with status 1
//! when a point is neither, or when fewer than 90% of the valid points move.
//!
//! Run: `cargo run --release --example coverage_friction_limit -- SEED [POINTS]`
//! (POINTS 150 by default; `--every` prints every point).

#[allow(dead_code)]
#[path = "../tests/common/coverage_sample.rs"]
mod coverage_sample;
#[allow(dead_code)]
#[path = "../tests/common/friction_coverage.rs"]
mod friction_coverage;

use friction_coverage::{run, FRICTION_LIMIT};
use std::process::ExitCode;

/// The fewest of the valid points that must move.
const MOTION_TARGET: f64 = 0.9;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let every = args.iter().any(|a| a == "--every");
    let numbers: Vec<&String> = args.iter().filter(|a| *a != "--every").collect();
    let seed = match numbers.first().map(|s| s.parse::<u64>()) {
        Some(Ok(seed)) if seed != 0 => seed,
        _ => {
            eprintln!(
                "coverage_friction_limit: give the seed (a whole number above 0) first, then \
                 optionally the number of points"
            );
            return ExitCode::from(2);
        }
    };
    let points = match numbers.get(1).map(|s| s.parse::<usize>()) {
        None => 150,
        Some(Ok(n)) if n > 0 => n,
        Some(_) => {
            eprintln!(
                "coverage_friction_limit: the number of points must be a whole number above 0"
            );
            return ExitCode::from(2);
        }
    };
    println!("seed {seed}, {points} points, friction limit mu_s = {FRICTION_LIMIT}");
    let f = run(seed, points, every);
    println!(
        "seed {seed}: {} of {} valid points move ({:.1}%); jamming {}, bristle reaching 90 deg \
         {}, other {}; {} without a bot (the bristles collapse); the costliest point took \
         {:.2} s of CPU",
        f.motion,
        f.valid(),
        100.0 * f.motion_fraction(),
        f.jamming,
        f.reaches_shaker,
        f.other,
        f.invalid,
        f.costliest_seconds
    );
    if f.other == 0 && f.motion_fraction() >= MOTION_TARGET {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
