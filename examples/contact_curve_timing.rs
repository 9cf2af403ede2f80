//! Native timing of the page's 30-point contact-limit curve over 1-60 Hz: the bracketing
//! search at each frequency (what the page did before, at the display tolerance) against
//! the curve by continuation (median of 3), for the default bot, a stiff bot, a soft weakly
//! damped one, a hard case (k = 2.5 mN·m: sharp orbits up to eta = 5) and a hard bot (the
//! default with mu = 50 s/m, whose points above 20 Hz run out of their budget of LU work:
//! its bracketing search takes minutes, run it with `--curve-only`). One JSON line per
//! bot with the worst relative difference from the bracketing search and the points not
//! computed; `--reference` compares
//! with the CLI-grade search (`ETA_TOLERANCE`) instead, `--verbose` lists the points,
//! `--curve-only` skips the bracketing search, `BOT=name` runs one bot.
//!
//! `cargo run --release --example contact_curve_timing`
use bristlebot::model::groups::Groups;
use bristlebot::orbit::contact_limit::{
    contact_limit, ContactCurve, DISPLAY_TOLERANCE, ETA_TOLERANCE,
};
use bristlebot::BotParams;
use std::time::Instant;

fn main() {
    let verbose = std::env::args().any(|a| a == "--verbose");
    let skip_bracketing = std::env::args().any(|a| a == "--curve-only");
    let tolerance = if std::env::args().any(|a| a == "--reference") {
        ETA_TOLERANCE
    } else {
        DISPLAY_TOLERANCE
    };
    let bot = |m, l, mu, k, a, g| BotParams::from_ui(m, l, mu, k, a, g).expect("valid bot");
    let bots = [
        ("prototype", BotParams::default()),
        ("stiff", bot(10.5, 8.0, 5.0, 40.0, 35.2, 9.81)),
        ("soft_weakly_damped", bot(10.5, 8.0, 0.5, 2.0, 35.2, 9.81)),
        ("hard_k2.5", bot(10.5, 8.0, 5.0, 2.5, 35.2, 9.81)),
        ("hard_mu50", bot(10.5, 8.0, 50.0, 3.5, 35.2, 9.81)),
    ];
    let frequencies: Vec<f64> = (0..30).map(|i| 1.0 + 59.0 * i as f64 / 29.0).collect();
    let only = std::env::var("BOT").ok();
    for (name, bot) in bots {
        if only.as_deref().is_some_and(|o| o != name) {
            continue;
        }
        let mut fresh_ms = f64::NAN;
        let mut fresh = Vec::new();
        if !skip_bracketing {
            let start = Instant::now();
            for &f in &frequencies {
                fresh.push(contact_limit(&Groups::new(&bot, f, 0.0), tolerance).ok());
            }
            fresh_ms = start.elapsed().as_secs_f64() * 1e3;
        }
        let mut times = Vec::new();
        let mut points = Vec::new();
        for _ in 0..3 {
            let start = Instant::now();
            points.clear();
            let mut last = Instant::now();
            for p in ContactCurve::new(&bot, frequencies.clone()) {
                points.push((p, last.elapsed().as_secs_f64() * 1e3));
                last = Instant::now();
            }
            times.push(start.elapsed().as_secs_f64() * 1e3);
        }
        times.sort_by(f64::total_cmp);
        let mut worst = 0.0_f64;
        let not_computed = points.iter().filter(|(p, _)| p.is_err()).count();
        let slowest_ms = points.iter().map(|(_, ms)| *ms).fold(0.0_f64, f64::max);
        for (i, (p, ms)) in points.iter().enumerate() {
            let old = fresh.get(i).copied().flatten().and_then(|l| l.eta_max);
            if let (Ok(p), Some(old)) = (p, old) {
                if let Some(e) = p.eta_max {
                    worst = worst.max((e - old).abs() / old);
                }
            }
            if verbose {
                match p {
                    Ok(p) => eprintln!(
                        "{name} {:7.3} Hz: {:?} (bracketing {:?}) {:?} solves {} newton {} {ms:.1} ms {}",
                        p.f_hz,
                        p.eta_max,
                        old,
                        p.method,
                        p.evaluations,
                        p.newton_iterations,
                        p.family_end.as_ref().map(|e| e.reason.to_string()).unwrap_or_default()
                    ),
                    Err(e) => eprintln!("{name}: {e}"),
                }
            }
        }
        println!(
            "{{\"bot\":\"{name}\",\"bracketing_ms\":{fresh_ms:.1},\"continuation_ms\":{:.1},\"slowest_point_ms\":{slowest_ms:.1},\"not_computed\":{not_computed},\"worst_relative_difference\":{worst:.2e}}}",
            times[1]
        );
    }
}
