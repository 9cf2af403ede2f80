//! The coverage figure over the whole coverage sample (10,000 random bots and drives over
//! the sliders' ranges, tests/common/coverage_sample.rs) through the CLI's `point` path:
//! the count of each outcome (ok, hopping, irregular, contact_lost, singular,
//! not_converged, invalid), the not-converged fraction of the valid points against the
//! target (< 0.1%), how many points cost more than 0.25, 0.5, 1 and 2 s of CPU and the
//! costliest. Each not-converged or costly point is printed with its index as it is found,
//! so a long run is useful before it ends. Exits with status 1 when the target is missed.
//!
//! Run: `cargo run --release --example coverage_sample` (over ten minutes of CPU);
//! `-- --indices 0..5000` or `-- --indices 1257,2896` solves only those indices (each
//! index is the same point in every run), `-- --every-outcome` prints each valid point's
//! status, `<w>` and cost, to compare two runs point by point.

#[allow(dead_code)]
#[path = "../tests/common/coverage_sample.rs"]
mod coverage_sample;

use coverage_sample::{coverage, DiagnosticArguments, NOT_CONVERGED_TARGET, SAMPLE_SIZE};
use std::process::ExitCode;

fn main() -> ExitCode {
    let args = match DiagnosticArguments::parse(
        std::env::args().skip(1),
        &["--indices", "--every-outcome"],
    ) {
        Ok(args) => args,
        Err(e) => {
            eprintln!("coverage_sample: {e}");
            return ExitCode::from(2);
        }
    };
    let indices = args.indices.unwrap_or_else(|| (0..SAMPLE_SIZE).collect());
    let (share, _) = coverage(&indices, args.every_outcome);
    if share < NOT_CONVERGED_TARGET {
        ExitCode::SUCCESS
    } else {
        println!(
            "not converged in {:.3}% of the valid points: over the target of {:.1}%",
            100.0 * share,
            100.0 * NOT_CONVERGED_TARGET
        );
        ExitCode::FAILURE
    }
}
