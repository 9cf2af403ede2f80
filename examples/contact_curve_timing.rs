//! Native timing of the page's 30-point contact-limit curve over 1-60 Hz: the bracketing
//! search at each frequency (what the page did before) against the curve by continuation,
//! for the default bot and harder ones. One JSON line per bot; `--verbose` lists the points.
use bristlebot::model::groups::Groups;
use bristlebot::orbit::contact_limit::{contact_limit, ContactCurve, DISPLAY_TOLERANCE};
use bristlebot::BotParams;
use std::time::Instant;

fn main() {
    let verbose = std::env::args().any(|a| a == "--verbose");
    let skip_bracketing = std::env::args().any(|a| a == "--curve-only");
    let bot = |m, l, mu, k, a, g| BotParams::from_ui(m, l, mu, k, a, g).expect("valid bot");
    let mut bots = vec![
        ("prototype", BotParams::default()),
        ("stiff", bot(10.5, 8.0, 5.0, 40.0, 35.2, 9.81)),
        ("soft_weakly_damped", bot(10.5, 8.0, 0.5, 2.0, 35.2, 9.81)),
    ];
    if let Ok(spec) = std::env::var("BOTSPEC") {
        let v: Vec<f64> = spec
            .split(',')
            .map(|x| x.parse().expect("number"))
            .collect();
        bots.push(("custom", bot(v[0], v[1], v[2], v[3], v[4], v[5])));
    }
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
                fresh.push(contact_limit(&Groups::new(&bot, f, 0.0), DISPLAY_TOLERANCE).ok());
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
            "{{\"bot\":\"{name}\",\"bracketing_ms\":{fresh_ms:.1},\"continuation_ms\":{:.1},\"worst_relative_difference\":{worst:.2e}}}",
            times[1]
        );
    }
}
