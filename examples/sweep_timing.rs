//! Native timing of the interactive 256-point sweep (1-60 Hz, eta 0.1, the paper's
//! prototype) as one JSON line, for the wasm/native ratio printed by `make bench-web`: the
//! median time of 15 sweeps, and the solver's work per point (Newton iterations, chord and
//! exact, and LU factorisations of the Newton matrix).
use bristlebot::report::sweep::{linear_frequencies, SweepJob};
use bristlebot::{Amplitude, BotParams};
use std::time::Instant;

fn main() {
    let bot = BotParams::default();
    let freqs = linear_frequencies(1.0, 60.0, 256).expect("valid range");
    let mut times = Vec::new();
    let (mut iterations, mut factorisations) = (0, 0);
    for _ in 0..15 {
        let start = Instant::now();
        let job = SweepJob::new(&bot, Amplitude::Eta(0.1), freqs.clone()).expect("valid bot");
        let mut job = job.interactive();
        while job.step() {}
        times.push(start.elapsed().as_secs_f64() * 1e3);
        factorisations = job.factorisations();
        iterations = job.reports().iter().map(|r| r.full.iterations).sum();
    }
    times.sort_by(f64::total_cmp);
    let per_point = |count: usize| count as f64 / freqs.len() as f64;
    println!(
        "{{\"native_sweep_ms\":{:.3},\"newton_iterations_per_point\":{:.2},\"lu_factorisations_per_point\":{:.2}}}",
        times[times.len() / 2],
        per_point(iterations),
        per_point(factorisations)
    );
}
