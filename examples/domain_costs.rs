//! Where the time of a whole frequency curve goes across the sliders' domain, not at the
//! prototype: a seeded random sample of bots (M 2-50 g, L 3-20 mm, mu 0.5-20 s/m and k
//! 0.5-20 mN·m log-uniform, alpha 10-60 deg, eta 0.02-1.5), each bot's curve as the CLI's
//! `curve` computes it (256 points, 1-60 Hz, `frequency_sweep_with_hopping`) under the
//! paper's friction law and with a friction limit mu_s (log-uniform 0.2-2). Prints one line
//! per curve (CPU seconds, verdicts, the costliest stages), then per stage
//! (`bristlebot::orbit::cost`) its share of all the time and the distribution of its cost
//! per curve, the verdicts, and each law's median and largest curve cost.
//!
//! Run: `cargo run --release --example domain_costs` (seed 1, 20 bots, both laws);
//! `-- --seed 7 --bots 30 --points 128` for others.

#[allow(dead_code)]
#[path = "../tests/common/coverage_sample.rs"]
mod coverage_sample;

use bristlebot::model::params::{Amplitude, BotParams};
use bristlebot::orbit::cost::{stage_times, Stage, StageTimes};
use bristlebot::orbit::hybrid::flow::thread_evaluations;
use bristlebot::report::point::BotSummary;
use bristlebot::report::sweep::{frequency_sweep_with_hopping, linear_frequencies};
use coverage_sample::{cost_of, Xorshift};
use std::collections::BTreeMap;
use std::process::ExitCode;

/// What to sample.
struct Arguments {
    seed: u64,
    bots: usize,
    points: usize,
}

fn parse(args: impl Iterator<Item = String>) -> Result<Arguments, String> {
    let mut out = Arguments {
        seed: 1,
        bots: 20,
        points: 256,
    };
    let args: Vec<String> = args.collect();
    for pair in args.chunks(2) {
        let value = |name: &str| -> Result<u64, String> {
            pair.get(1)
                .and_then(|v| v.parse().ok())
                .ok_or_else(|| format!("{name} needs a whole number"))
        };
        match pair[0].as_str() {
            "--seed" => out.seed = value("--seed")?,
            "--bots" => out.bots = value("--bots")? as usize,
            "--points" => out.points = (value("--points")? as usize).max(2),
            other => {
                return Err(format!(
                    "unknown argument {other} (--seed, --bots, --points)"
                ))
            }
        }
    }
    Ok(out)
}

/// A log-uniform number in [lo, hi).
fn log_uniform(rng: &mut Xorshift, lo: f64, hi: f64) -> f64 {
    rng.uniform(lo.ln(), hi.ln()).exp()
}

/// The next valid bot of the domain, its eta and its friction limit (a bot whose bristles
/// collapse under its weight is drawn again).
fn next_bot(rng: &mut Xorshift) -> (BotParams, f64, f64) {
    loop {
        let bot = BotParams {
            mass_kg: rng.uniform(2.0, 50.0) * 1e-3,
            length_m: rng.uniform(3.0, 20.0) * 1e-3,
            mu: log_uniform(rng, 0.5, 20.0),
            stiffness_nm: log_uniform(rng, 0.5, 20.0) * 1e-3,
            alpha_rad: rng.uniform(10.0, 60.0).to_radians(),
            ..BotParams::default()
        };
        let eta = rng.uniform(0.02, 1.5);
        let friction_limit = log_uniform(rng, 0.2, 2.0);
        if BotSummary::new(&bot).is_ok() {
            return (bot, eta, friction_limit);
        }
    }
}

/// The per-stage difference of two profiles.
fn since(after: &StageTimes, before: &StageTimes) -> StageTimes {
    let mut d = StageTimes::default();
    for i in 0..d.seconds.len() {
        d.seconds[i] = after.seconds[i] - before.seconds[i];
        d.entries[i] = after.entries[i] - before.entries[i];
    }
    d
}

/// The q-quantile of sorted values.
fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    sorted[((sorted.len() - 1) as f64 * q).round() as usize]
}

fn main() -> ExitCode {
    let args = match parse(std::env::args().skip(1)) {
        Ok(a) => a,
        Err(e) => {
            eprintln!("domain_costs: {e}");
            return ExitCode::from(2);
        }
    };
    let Ok(frequencies) = linear_frequencies(1.0, 60.0, args.points) else {
        return ExitCode::from(2);
    };
    let mut rng = Xorshift::seeded(args.seed);
    let mut per_stage: BTreeMap<Stage, Vec<f64>> = BTreeMap::new();
    let mut totals = StageTimes::default();
    let mut curve_costs: BTreeMap<&str, Vec<f64>> = BTreeMap::new();
    let mut verdicts: BTreeMap<String, usize> = BTreeMap::new();
    println!(
        "seed {}, {} bots, {} points a curve (1-60 Hz), both friction laws",
        args.seed, args.bots, args.points
    );
    for index in 0..args.bots {
        let (bot, eta, mu_s) = next_bot(&mut rng);
        for (law, bot) in [
            ("paper", bot),
            (
                "limited",
                BotParams {
                    friction_limit: Some(mu_s),
                    ..bot
                },
            ),
        ] {
            let before = stage_times();
            let evaluations_before = thread_evaluations();
            let (rows, seconds) =
                cost_of(|| frequency_sweep_with_hopping(&bot, Amplitude::Eta(eta), &frequencies));
            let stages = since(&stage_times(), &before);
            let evaluations = thread_evaluations() - evaluations_before;
            let Ok(rows) = rows else { continue };
            let mut counts: BTreeMap<String, usize> = BTreeMap::new();
            for r in &rows {
                let verdict = match (r.full.status.as_str(), r.full.hybrid.regime) {
                    ("contact_lost", Some(regime)) => format!("contact_lost/{regime}"),
                    ("contact_lost", None) => "contact_lost/no motion".to_string(),
                    (s, _) => s.to_string(),
                };
                *counts.entry(verdict.clone()).or_default() += 1;
                *verdicts.entry(verdict).or_default() += 1;
            }
            let mut costliest: Vec<(f64, Stage)> =
                Stage::ALL.iter().map(|&s| (stages.of(s), s)).collect();
            costliest.sort_by(|a, b| b.0.total_cmp(&a.0));
            let top: Vec<String> = costliest
                .iter()
                .take(2)
                .filter(|(t, _)| *t > 0.005)
                .map(|(t, s)| format!("{} {t:.2} s", s.name()))
                .collect();
            println!(
                "bot {index:2} {law:7} {seconds:6.2} s  M {:.1} g L {:.1} mm mu {:.2} k {:.2} \
                 alpha {:.1} eta {eta:.3}{}  {counts:?}  [{}; hybrid {:.1}M evaluations]",
                bot.mass_kg * 1e3,
                bot.length_m * 1e3,
                bot.mu,
                bot.stiffness_nm * 1e3,
                bot.alpha_rad.to_degrees(),
                bot.friction_limit
                    .map_or(String::new(), |m| format!(" mu_s {m:.2}")),
                top.join(", "),
                evaluations as f64 * 1e-6
            );
            curve_costs.entry(law).or_default().push(seconds);
            for s in Stage::ALL {
                per_stage.entry(s).or_default().push(stages.of(s));
            }
            for i in 0..totals.seconds.len() {
                totals.seconds[i] += stages.seconds[i];
                totals.entries[i] += stages.entries[i];
            }
        }
    }
    let all = totals.total().max(1e-12);
    println!("\nstage: share of all stage time; per curve median / p90 / max CPU s; entries");
    for s in Stage::ALL {
        let mut v = per_stage.remove(&s).unwrap_or_default();
        v.sort_by(f64::total_cmp);
        println!(
            "  {:48} {:5.1}%  {:7.3} / {:7.3} / {:7.3}  {}",
            s.name(),
            100.0 * totals.of(s) / all,
            quantile(&v, 0.5),
            quantile(&v, 0.9),
            quantile(&v, 1.0),
            totals.entries[Stage::ALL.iter().position(|&x| x == s).unwrap_or(0)]
        );
    }
    println!("\nverdicts (all points): {verdicts:?}");
    for (law, mut v) in curve_costs {
        v.sort_by(f64::total_cmp);
        println!(
            "curve CPU, {law} law: median {:.2} s, p90 {:.2} s, max {:.2} s over {} bots; \
             at most 1 s: {}",
            quantile(&v, 0.5),
            quantile(&v, 0.9),
            quantile(&v, 1.0),
            v.len(),
            v.iter().filter(|&&t| t <= 1.0).count()
        );
    }
    ExitCode::SUCCESS
}
