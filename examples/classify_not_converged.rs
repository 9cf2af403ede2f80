//! The points of the coverage sample (tests/common/coverage_sample.rs) that collocation
//! leaves not converged, one row each: the bot, the drive, the harmonics K and Newton
//! iterations reached, the CPU time, and what two independent methods say there: RK4
//! shooting of the contact model continued in eta (`contact_orbit_by_shooting`: its `<w>`,
//! n_min, periodicity defect and force-balance margin, or why it ends) and the hybrid
//! model's attractor; then what `point` and `curve` report there. A diagnostic for the
//! fallback by integration (docs/MODEL.md).
//!
//! Run: `cargo run --release --example classify_not_converged` (the first 300 indices);
//! `-- --indices 1257,2896,4911` classifies those indices, `-- --indices 0..1000` a range.

#[allow(dead_code)]
#[path = "../tests/common/coverage_sample.rs"]
mod coverage_sample;

use bristlebot::model::groups::Groups;
use bristlebot::report::hopping::complete_regime;
use bristlebot::report::point::evaluate_point;
use bristlebot::SolveError;
use coverage_sample::{cost_of, DiagnosticArguments, Xorshift};
use std::process::ExitCode;

fn main() -> ExitCode {
    match DiagnosticArguments::parse(std::env::args().skip(1), &["--indices"]) {
        Ok(args) => {
            classify(&args.indices.unwrap_or_else(|| (0..300).collect()));
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("classify_not_converged: {e}");
            ExitCode::from(2)
        }
    }
}

/// Prints the table over the sample's `indices`.
fn classify(indices: &[usize]) {
    use bristlebot::orbit::collocation::{periodic_orbit_bounded, Effort};
    use bristlebot::orbit::hybrid::hybrid_attractor_continued;
    use bristlebot::orbit::integrated::contact_orbit_by_shooting;
    let last = indices.iter().copied().max().unwrap_or(0);
    let mut rng = Xorshift::at_start();
    println!(
        "k_mNm alpha_deg M_g L_mm mu f_hz eta | K iterations CPU-seconds error | shooting: \
         mean_w n_min residual | hybrid: regime mean_w flight_fraction"
    );
    for i in 0..=last {
        let (bot, drive) = rng.point();
        if !indices.contains(&i) {
            continue;
        }
        let Ok(eta) = drive.eta(&bot) else { continue };
        let g = Groups::new(&bot, drive.freq_hz, eta);
        if bristlebot::model::loaded::loaded_equilibrium_groups(g.alpha, g.epsilon).is_none() {
            continue;
        }
        let (result, seconds) = cost_of(|| periodic_orbit_bounded(&g, None, Effort::REFERENCE));
        let Err(e) = &result else { continue };
        if !e.is_not_converged() {
            continue;
        }
        let (k_reached, iterations) = match e {
            SolveError::NotConverged {
                harmonics,
                iterations,
                ..
            }
            | SolveError::IterationBudgetExhausted {
                harmonics,
                iterations,
                ..
            }
            | SolveError::ContinuationStalled {
                harmonics,
                iterations,
                ..
            }
            | SolveError::HarmonicsExhausted {
                harmonics,
                iterations,
                ..
            }
            | SolveError::WorkBudgetExhausted {
                harmonics,
                iterations,
                ..
            } => (*harmonics, *iterations),
            _ => (0, 0),
        };
        let (by_shooting, shooting_seconds) = cost_of(|| contact_orbit_by_shooting(&g));
        let shooting = match by_shooting {
            Ok(s) => format!(
                "{:.6e} {:.4} {:.1e} margin {:.3} ({:.2} s)",
                s.orbit.mean_w, s.orbit.n_min, s.orbit.residual, s.margin, shooting_seconds
            ),
            Err(e) => format!("fails ({e}) ({shooting_seconds:.2} s)"),
        };
        let (by_hybrid, hybrid_seconds) = cost_of(|| hybrid_attractor_continued(&g, None));
        let hybrid = match by_hybrid {
            Ok(h) => format!("{} {:.6e} {:.3}", h.regime, h.mean_w, h.flight_fraction),
            Err(e) => format!("fails ({e})"),
        };
        let hybrid = format!("{hybrid} ({hybrid_seconds:.2} s)");
        let verdict = evaluate_point(&bot, &drive, None).map(|(mut report, _)| {
            complete_regime(&mut report, &bot, None);
            format!(
                "{} {:?} ({})",
                report.full.status,
                report.full.mean_w,
                report.full.message.unwrap_or_default()
            )
        });
        println!("index {i}, point and curve: {verdict:?}");
        println!(
            "{:.2} {:.1} {:.1} {:.1} {:.2} {:.2} {:.3} | {k_reached} {iterations} {seconds:.2} \
             {e} | {shooting} | {hybrid}",
            bot.stiffness_nm * 1e3,
            bot.alpha_rad.to_degrees(),
            bot.mass_kg * 1e3,
            bot.length_m * 1e3,
            bot.mu,
            drive.freq_hz,
            eta
        );
    }
}
