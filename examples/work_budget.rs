//! What a smaller budget of LU work for the reference collocation would change at the
//! listed points of the coverage sample (tests/common/coverage_sample.rs): per point, the
//! status, `<w>` and CPU seconds of `evaluate_point` at `Effort::REFERENCE` and with its
//! `max_work` set smaller, and whether they differ; then how many differ. A diagnostic for
//! the effort budgets (docs/MODEL.md).
//!
//! Run: `cargo run --release --example work_budget` (the first 300 indices, a budget of 3
//! factorisations of the largest grid's Newton matrix); `-- --max-work 2` sets the budget,
//! `-- --indices 2344,5292` or `-- --indices 0..1000` the points.

#[allow(dead_code)]
#[path = "../tests/common/coverage_sample.rs"]
mod coverage_sample;

use bristlebot::orbit::collocation::Effort;
use bristlebot::report::point::{evaluate_point_with_effort, BotSummary};
use coverage_sample::{cost_of, DiagnosticArguments, Xorshift};
use std::collections::BTreeSet;
use std::process::ExitCode;

/// The smaller budget compared with the reference's when none is given.
const DEFAULT_MAX_WORK: f64 = 3.0;

fn main() -> ExitCode {
    match DiagnosticArguments::parse(std::env::args().skip(1), &["--indices", "--max-work"]) {
        Ok(args) => {
            compare_budgets(
                &args.indices.unwrap_or_else(|| (0..300).collect()),
                args.max_work.unwrap_or(DEFAULT_MAX_WORK),
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("work_budget: {e}");
            ExitCode::from(2)
        }
    }
}

/// Prints one line per point of the sample's `indices`, then how many differ.
fn compare_budgets(indices: &[usize], max_work: f64) {
    let smaller = Effort {
        max_work,
        ..Effort::REFERENCE
    };
    let listed: BTreeSet<usize> = indices.iter().copied().collect();
    let mut rng = Xorshift::at_start();
    let (mut points, mut differ) = (0, 0);
    for i in 0..listed.last().map_or(0, |l| l + 1) {
        let (bot, drive) = rng.point();
        if !listed.contains(&i) {
            continue;
        }
        let Ok(summary) = BotSummary::new(&bot) else {
            continue;
        };
        let run = |effort| {
            cost_of(|| {
                evaluate_point_with_effort(&bot, &summary, &drive, None, effort)
                    .map(|(r, _)| (r.full.status, r.full.mean_w))
            })
        };
        let (reference, reference_s) = run(Effort::REFERENCE);
        let (bounded, bounded_s) = run(smaller);
        let same = reference == bounded;
        points += 1;
        differ += usize::from(!same);
        println!(
            "budget at index {i}: reference {reference:?} {reference_s:.2} s, max_work \
             {max_work} {bounded:?} {bounded_s:.2} s{}",
            if same { "" } else { ": DIFFERS" }
        );
    }
    println!("{differ} of {points} points differ at max_work {max_work}");
}
