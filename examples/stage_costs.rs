//! Where the CPU time of the listed points of the coverage sample
//! (tests/common/coverage_sample.rs) goes: per point, `evaluate_point` and its status, then
//! the stages of `complete_regime` run one by one: RK4 shooting continued in eta (where
//! collocation did not converge) and its verdict, the collocation allowing contact loss
//! (the hybrid model's start where collocation lost contact) and the hybrid model's search
//! from the start `complete_regime` gives it (and the RK4 steps its continuation in eta
//! spent), each with its CPU seconds. A diagnostic for the effort budgets (docs/MODEL.md).
//!
//! Run: `cargo run --release --example stage_costs` (the first 300 indices);
//! `-- --indices 5292,6930,6809` or `-- --indices 0..1000` for others.

#[allow(dead_code)]
#[path = "../tests/common/coverage_sample.rs"]
mod coverage_sample;

use bristlebot::model::groups::Groups;
use bristlebot::report::point::{evaluate_point, FullStatus};
use coverage_sample::{cost_of, DiagnosticArguments, Xorshift};
use std::collections::BTreeSet;
use std::process::ExitCode;

fn main() -> ExitCode {
    match DiagnosticArguments::parse(std::env::args().skip(1), &["--indices"]) {
        Ok(args) => {
            stage_costs(&args.indices.unwrap_or_else(|| (0..300).collect()));
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("stage_costs: {e}");
            ExitCode::from(2)
        }
    }
}

/// Prints one line per point of the sample's `indices`.
fn stage_costs(indices: &[usize]) {
    use bristlebot::orbit::collocation::{periodic_orbit_allowing_contact_loss, Effort};
    use bristlebot::orbit::hybrid::{
        hybrid_attractor_continued_within, MAX_CONTINUATION_EVALUATIONS,
    };
    use bristlebot::orbit::integrated::contact_orbit_by_shooting;
    let listed: BTreeSet<usize> = indices.iter().copied().collect();
    let mut rng = Xorshift::at_start();
    for i in 0..listed.last().map_or(0, |l| l + 1) {
        let (bot, drive) = rng.point();
        if !listed.contains(&i) {
            continue;
        }
        let (evaluated, evaluate_s) = cost_of(|| evaluate_point(&bot, &drive, None));
        let Ok((report, _)) = evaluated else { continue };
        let g = Groups::new(&bot, report.f_hz, report.eta);
        let mut line = format!(
            "stages at index {i} (eta {:.3}): evaluate_point {evaluate_s:.2} s {}",
            report.eta, report.full.status
        );
        let mut start = None;
        match report.full.status {
            FullStatus::NotConverged => {
                let (shot, s) = cost_of(|| contact_orbit_by_shooting(&g));
                let verdict = match &shot {
                    Ok(o) => {
                        start = Some(o.orbit.y0);
                        format!("orbit n_min {:.3}", o.orbit.n_min)
                    }
                    Err(e) => e.to_string().chars().take(60).collect(),
                };
                line += &format!("; shooting {s:.2} s: {verdict}");
            }
            FullStatus::ContactLost => {
                let (o, s) =
                    cost_of(|| periodic_orbit_allowing_contact_loss(&g, None, Effort::REFERENCE));
                start = o.as_ref().ok().map(|o| [o.theta[0], o.p[0], o.w[0]]);
                line += &format!(
                    "; collocation allowing contact loss {s:.2} s ({})",
                    o.is_ok()
                );
            }
            _ => {}
        }
        if report.full.status != FullStatus::Ok {
            let ((h, spent), s) = cost_of(|| {
                hybrid_attractor_continued_within(&g, start, MAX_CONTINUATION_EVALUATIONS)
            });
            let verdict = match &h {
                Ok(o) => o.regime.to_string(),
                Err(e) => e.to_string().chars().take(50).collect(),
            };
            let from = if start.is_some() { "orbit" } else { "rest" };
            line += &format!(
                "; hybrid from {from} {s:.2} s, continuation {spent} RK4 steps: {verdict}"
            );
        }
        println!("{line}");
    }
}
