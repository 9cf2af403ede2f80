//! What the speed optimiser costs across the sliders' domain and whether it beats the best
//! cell of a 64 x 64 design map over the same ranges: a seeded random sample of cases (a
//! bot of the domain as in `domain_costs`, a frequency 2-62 Hz, forward or backward, two
//! parameters among k, alpha, L, M, mu, eta over their sliders' ranges), each optimised
//! (`jobs::optimize::optimize`, CPU seconds and orbits solved) and mapped
//! (`jobs::map::solve_map` on the same ranges, k, M and mu on log axes as the page spaces
//! them). Prints one line per case, then the optimiser's median / p90 / max CPU and how many
//! cases it matched or beat the map's best feasible cell in.
//!
//! Run: `cargo run --release --example optimize_costs` (seed 1, 16 cases); `-- --seed 7
//! --cases 30` for others, `-- --only 4` for one case of the sample.

use bristlebot::jobs::map::{solve_map, MapSpec};
use bristlebot::jobs::optimize::{
    optimize, Constraints, FrequencyTarget, Objective, OptimizeRequest, VariedRange,
};
use bristlebot::jobs::{settings_at, ParameterRange, Settings, VariedParameter};
use bristlebot::model::registry::SettingKey;
use bristlebot::report::point::{BotSummary, FullStatus};
use std::process::ExitCode;
use std::time::Instant;

/// A small deterministic generator (xorshift64*).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }

    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }

    fn log_uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.uniform(lo.ln(), hi.ln()).exp()
    }
}

/// The parameters a case may vary.
const VARIED: [VariedParameter; 6] = [
    VariedParameter::Stiffness,
    VariedParameter::Angle,
    VariedParameter::Length,
    VariedParameter::Mass,
    VariedParameter::Friction,
    VariedParameter::Eta,
];

/// The next case: a valid bot of the domain, a frequency, an objective and two parameters.
fn next_case(rng: &mut Rng) -> OptimizeRequest {
    loop {
        let mut base = Settings::default();
        for (key, value) in [
            (SettingKey::Mass, rng.uniform(2.0, 50.0)),
            (SettingKey::Length, rng.uniform(3.0, 20.0)),
            (SettingKey::Friction, rng.log_uniform(0.5, 20.0)),
            (SettingKey::Stiffness, rng.log_uniform(0.5, 20.0)),
            (SettingKey::Angle, rng.uniform(10.0, 60.0)),
            (SettingKey::Eta, rng.uniform(0.02, 1.5)),
        ] {
            base.set(key, value);
        }
        let f = rng.uniform(2.0, 62.0);
        base.set(SettingKey::Frequency, f);
        let objective = match rng.next() < 0.5 {
            true => Objective::MaxForwardSpeed,
            false => Objective::MaxBackwardSpeed,
        };
        let i = (rng.next() * 6.0) as usize % 6;
        let j = (i + 1 + (rng.next() * 5.0) as usize % 5) % 6;
        let vary = [VARIED[i], VARIED[j]]
            .iter()
            .filter_map(|&p| VariedRange::slider(p).ok())
            .collect();
        if let Ok(r) = OptimizeRequest::new(
            objective,
            FrequencyTarget::At(f),
            vary,
            base,
            Constraints::default(),
        ) {
            return r;
        }
    }
}

/// The best feasible cell of the 64 x 64 map over the request's ranges (signed speed).
fn best_cell(r: &OptimizeRequest) -> Option<f64> {
    let axis = |v: &VariedRange| {
        ParameterRange::new(v.parameter, v.from, v.to, 64)
            .and_then(|a| a.spaced(v.parameter.logarithmic()))
            .ok()
    };
    let spec = MapSpec::new(axis(&r.vary[0])?, axis(&r.vary[1])?, r.base.clone()).ok()?;
    let grid = solve_map(&spec, 2, &|_| {});
    let margin = r.constraints.contact_margin.unwrap_or(0.0);
    let sign = r.objective.sign();
    grid.solved_cells()
        .filter(|c| c.status == FullStatus::Ok && c.n_min.is_some_and(|n| n >= margin))
        .filter(|c| {
            let s = settings_at(
                &settings_at(&r.base, r.vary[0].parameter, c.x),
                r.vary[1].parameter,
                c.y,
            );
            s.validate()
                .ok()
                .and_then(|bot| BotSummary::new(&bot).ok())
                .is_some_and(|b| b.loaded_angle_deg <= r.constraints.max_loaded_angle_deg)
        })
        .filter_map(|c| c.mean_velocity_mm_s)
        .max_by(|a, b| (sign * a).total_cmp(&(sign * b)))
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut seed = 1u64;
    let mut cases = 16usize;
    let mut only = None;
    for pair in args.chunks(2) {
        match (
            pair[0].as_str(),
            pair.get(1).and_then(|v| v.parse::<u64>().ok()),
        ) {
            ("--seed", Some(v)) => seed = v.max(1),
            ("--cases", Some(v)) => cases = v as usize,
            ("--only", Some(v)) => only = Some(v as usize),
            _ => {
                eprintln!("usage: optimize_costs [--seed N] [--cases N] [--only CASE]");
                return ExitCode::from(2);
            }
        }
    }
    let mut rng = Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1);
    let (mut times, mut beaten_by_map) = (Vec::new(), Vec::new());
    println!("seed {seed}, {cases} cases: optimiser against the best cell of a 64x64 map");
    for case in 0..cases {
        let r = next_case(&mut rng);
        if only.is_some_and(|o| o != case) {
            continue;
        }
        let names: Vec<&str> = r.vary.iter().map(|v| v.parameter.flag_name()).collect();
        let start = Instant::now();
        let optimum = optimize(&r, &mut |_| {});
        let seconds = start.elapsed().as_secs_f64();
        times.push(seconds);
        let cell = best_cell(&r);
        let sign = r.objective.sign();
        let line = match (&optimum, cell) {
            (Ok(o), Some(c)) => {
                let beaten = sign * c > sign * o.speed_mm_s + 1e-5 * c.abs();
                if beaten {
                    beaten_by_map.push(case);
                    println!("  bot {:?}, eta {}", r.base.bot_ui(), r.base.eta());
                }
                format!(
                    "{:.3} mm/s ({} orbits), best cell {c:.3} mm/s{}",
                    o.speed_mm_s,
                    o.orbits_solved,
                    if beaten { "  MAP BETTER" } else { "" }
                )
            }
            (Ok(o), None) => format!("{:.3} mm/s, no feasible cell", o.speed_mm_s),
            (Err(e), _) => format!("no optimum: {e}"),
        };
        println!(
            "case {case:2}: {:?} at {:.1} Hz over {}: {seconds:.2} s, {line}",
            r.objective,
            r.base.freq_hz(),
            names.join(" x ")
        );
    }
    times.sort_by(f64::total_cmp);
    let q = |p: f64| times[((times.len() - 1) as f64 * p).round() as usize];
    println!(
        "optimiser CPU median / p90 / max: {:.2} / {:.2} / {:.2} s; the map's best cell beats it in {} of {cases} cases {beaten_by_map:?}",
        q(0.5),
        q(0.9),
        q(1.0),
        beaten_by_map.len()
    );
    ExitCode::SUCCESS
}
