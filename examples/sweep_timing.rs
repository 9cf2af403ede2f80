//! Native timing of the interactive 256-point sweep (1-60 Hz, eta 0.1, the paper's
//! prototype) as one JSON line, for the wasm/native ratio printed by `make bench-web`.
use bristlebot::report::sweep::{linear_frequencies, SweepJob};
use bristlebot::{Amplitude, BotParams};
use std::time::Instant;

fn main() {
    let bot = BotParams::default();
    let freqs = linear_frequencies(1.0, 60.0, 256).expect("valid range");
    let mut times = Vec::new();
    for _ in 0..15 {
        let start = Instant::now();
        let job = SweepJob::new(&bot, Amplitude::Eta(0.1), freqs.clone()).expect("valid bot");
        let mut job = job.interactive();
        while job.step() {}
        times.push(start.elapsed().as_secs_f64() * 1e3);
    }
    times.sort_by(f64::total_cmp);
    println!("{{\"native_sweep_ms\":{:.3}}}", times[times.len() / 2]);
}
