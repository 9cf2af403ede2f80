//! The cost of the interactive 256-point sweep (1-60 Hz, eta 0.1) point by point, for bots
//! whose vertical resonance lies inside the chart's range: the paper's prototype at several
//! stiffnesses k and angles alpha. Per bot, and split into the resonance band (the
//! frequencies where the loaded linear response |theta_1| is at least half its peak on the
//! sweep's grid) and the rest: Newton iterations (chord and exact), LU factorisations,
//! harmonics K, and the solve time, each summed over the points of the band, the time the
//! median of `ROUNDS` sweeps point by point (the machine may be loaded: the counts are
//! exact, the times are not).
//!
//! Run: `cargo run --release --example sweep_bands` (one line per bot and band, then the
//! totals; `--json` prints one JSON object per bot instead).
use bristlebot::model::groups::Groups;
use bristlebot::model::loaded::loaded_first_order;
use bristlebot::report::sweep::{linear_frequencies, SweepJob};
use bristlebot::{Amplitude, BotParams};
use std::time::Instant;

/// The stiffness (k, mN·m) and angle (alpha, deg) sliders' ranges on the page, and the
/// values `tests/bench/web.mjs` sets them to (40 inputs each, the other one at the
/// prototype's): min + (0.2 + 0.5 ((7 i) mod 40) / 40) (max - min).
const STIFFNESS_SLIDER: (f64, f64) = (0.5, 50.0);
const ANGLE_SLIDER: (f64, f64) = (5.0, 75.0);
const PAGE_INPUTS: usize = 40;

fn page_input(range: (f64, f64), i: usize) -> f64 {
    range.0 + (0.2 + 0.5 * ((i * 7) % 40) as f64 / 40.0) * (range.1 - range.0)
}

/// Sweeps per bot; each point's time is the median over them.
const ROUNDS: usize = 7;
/// Shaker acceleration over gravity held along the sweep.
const ETA: f64 = 0.1;

/// The bots: the prototype (M 10.5 g, L 8 mm, mu 5) at stiffness k (mN·m) and angle alpha
/// (deg).
const BOTS: [(f64, f64); 12] = [
    (1.0, 35.2),
    (2.0, 35.2),
    (3.5, 35.2),
    (6.0, 35.2),
    (10.0, 35.2),
    (20.0, 35.2),
    (35.0, 35.2),
    (3.5, 20.0),
    (3.5, 30.0),
    (3.5, 40.0),
    (3.5, 50.0),
    (3.5, 60.0),
];

/// One point's work: Newton iterations, LU factorisations, harmonics K, time (ms).
#[derive(Debug, Clone, Copy, Default)]
struct PointCost {
    iterations: usize,
    factorisations: usize,
    harmonics: usize,
    ms: f64,
}

/// Sums over the points of a band.
#[derive(Debug, Clone, Copy, Default)]
struct BandCost {
    points: usize,
    iterations: usize,
    factorisations: usize,
    harmonics: usize,
    ms: f64,
}

impl BandCost {
    fn add(&mut self, c: &PointCost) {
        self.points += 1;
        self.iterations += c.iterations;
        self.factorisations += c.factorisations;
        self.harmonics += c.harmonics;
        self.ms += c.ms;
    }

    fn line(&self, label: &str) -> String {
        let per = |v: usize| v as f64 / self.points.max(1) as f64;
        format!(
            "{label:<9} {:>3} pts  iters {:>5} ({:>5.2}/pt)  LU {:>4} ({:>4.2}/pt)  mean K {:>5.1}  {:>7.3} ms",
            self.points,
            self.iterations,
            per(self.iterations),
            self.factorisations,
            per(self.factorisations),
            per(self.harmonics),
            self.ms
        )
    }

    fn json(&self) -> String {
        format!(
            "{{\"points\":{},\"iterations\":{},\"factorisations\":{},\"harmonics_sum\":{},\"ms\":{:.3}}}",
            self.points, self.iterations, self.factorisations, self.harmonics, self.ms
        )
    }
}

/// Which points of `freqs` are in the resonance band of `bot`: |theta_1| of the loaded
/// linearisation at least half its largest value on the grid (none if the peak is at an
/// end of the range, where there is no resonance inside it).
fn resonance_band(bot: &BotParams, freqs: &[f64]) -> Vec<bool> {
    let response: Vec<f64> = freqs
        .iter()
        .map(|&f| {
            loaded_first_order(&Groups::new(bot, f, ETA))
                .map_or(0.0, |fo| fo.theta.re.hypot(fo.theta.im))
        })
        .collect();
    let (peak_at, peak) =
        response.iter().enumerate().fold(
            (0, 0.0_f64),
            |best, (i, &r)| if r > best.1 { (i, r) } else { best },
        );
    let interior = peak_at > 0 && peak_at + 1 < freqs.len();
    response
        .iter()
        .map(|&r| interior && r >= 0.5 * peak)
        .collect()
}

/// One interactive sweep, point by point.
fn sweep_costs(bot: &BotParams, freqs: &[f64]) -> Vec<PointCost> {
    let mut job = SweepJob::new(bot, Amplitude::Eta(ETA), freqs.to_vec())
        .expect("valid bot")
        .interactive();
    let mut costs = Vec::with_capacity(freqs.len());
    let mut factorisations = 0;
    loop {
        let start = Instant::now();
        if !job.step() {
            break;
        }
        let ms = start.elapsed().as_secs_f64() * 1e3;
        let full = &job.reports()[costs.len()].full;
        costs.push(PointCost {
            iterations: full.iterations,
            factorisations: job.factorisations() - factorisations,
            harmonics: full.harmonics,
            ms,
        });
        factorisations = job.factorisations();
    }
    costs
}

fn main() {
    let json = std::env::args().any(|a| a == "--json");
    let points = std::env::args().any(|a| a == "--points");
    if std::env::args().any(|a| a == "--page-inputs") {
        page_inputs();
        return;
    }
    let freqs = linear_frequencies(1.0, 60.0, 256).expect("valid range");
    let (mut all_band, mut all_rest) = (BandCost::default(), BandCost::default());
    for (k_mnm, alpha_deg) in BOTS {
        let bot = BotParams::from_ui(10.5, 8.0, 5.0, k_mnm, alpha_deg, 9.81).expect("valid bot");
        let band = resonance_band(&bot, &freqs);
        let rounds: Vec<Vec<PointCost>> = (0..ROUNDS).map(|_| sweep_costs(&bot, &freqs)).collect();
        let (mut in_band, mut rest) = (BandCost::default(), BandCost::default());
        for (i, &inside) in band.iter().enumerate() {
            let mut times: Vec<f64> = rounds.iter().map(|r| r[i].ms).collect();
            times.sort_by(f64::total_cmp);
            let cost = PointCost {
                ms: times[times.len() / 2],
                ..rounds[0][i]
            };
            if inside {
                in_band.add(&cost);
            } else {
                rest.add(&cost);
            }
        }
        let band_hz: Vec<f64> = freqs
            .iter()
            .zip(&band)
            .filter_map(|(&f, &b)| b.then_some(f))
            .collect();
        let (lo, hi) = (
            band_hz.first().copied().unwrap_or(f64::NAN),
            band_hz.last().copied().unwrap_or(f64::NAN),
        );
        if points {
            for (i, &f) in freqs.iter().enumerate() {
                let c = &rounds[0][i];
                println!(
                    "  {f:6.2} Hz {} iters {:>3} LU {:>2} K {:>3} {:7.3} ms",
                    if band[i] { "*" } else { " " },
                    c.iterations,
                    c.factorisations,
                    c.harmonics,
                    c.ms
                );
            }
        }
        if json {
            println!(
                "{{\"k_mnm\":{k_mnm},\"alpha_deg\":{alpha_deg},\"band_hz\":[{lo:.2},{hi:.2}],\"band\":{},\"rest\":{}}}",
                in_band.json(),
                rest.json()
            );
        } else {
            println!("k {k_mnm} mN·m, alpha {alpha_deg} deg, band {lo:.2}-{hi:.2} Hz:");
            println!("  {}", in_band.line("band"));
            println!("  {}", rest.line("rest"));
        }
        for (total, part) in [(&mut all_band, &in_band), (&mut all_rest, &rest)] {
            total.points += part.points;
            total.iterations += part.iterations;
            total.factorisations += part.factorisations;
            total.harmonics += part.harmonics;
            total.ms += part.ms;
        }
    }
    if !json {
        println!("all bots:");
        println!("  {}", all_band.line("band"));
        println!("  {}", all_rest.line("rest"));
    }
}

/// The sweeps of the page benchmark's 40 stiffness and 40 angle inputs: per input the
/// sweep's median time over [`ROUNDS`] and its work, then per slider the median and p95.
fn page_inputs() {
    let freqs = linear_frequencies(1.0, 60.0, 256).expect("valid range");
    for (slider, range) in [("k", STIFFNESS_SLIDER), ("alpha", ANGLE_SLIDER)] {
        let mut totals = Vec::with_capacity(PAGE_INPUTS);
        for i in 0..PAGE_INPUTS {
            let value = page_input(range, i);
            let (k_mnm, alpha_deg) = if slider == "k" {
                (value, 35.2)
            } else {
                (3.5, value)
            };
            let bot =
                BotParams::from_ui(10.5, 8.0, 5.0, k_mnm, alpha_deg, 9.81).expect("valid bot");
            let rounds: Vec<Vec<PointCost>> =
                (0..ROUNDS).map(|_| sweep_costs(&bot, &freqs)).collect();
            let mut times: Vec<f64> = rounds
                .iter()
                .map(|r| r.iter().map(|c| c.ms).sum())
                .collect();
            times.sort_by(f64::total_cmp);
            let ms = times[times.len() / 2];
            let mut work = BandCost::default();
            for c in &rounds[0] {
                work.add(&PointCost { ms: 0.0, ..*c });
            }
            work.ms = ms;
            println!("{slider} {value:7.3}: {}", work.line("sweep"));
            totals.push(ms);
        }
        totals.sort_by(f64::total_cmp);
        let at = |q: f64| totals[((totals.len() - 1) as f64 * q).round() as usize];
        println!(
            "{slider}: sweep median {:.3} ms, p95 {:.3} ms, max {:.3} ms",
            at(0.5),
            at(0.95),
            at(1.0)
        );
    }
}
