//! Native benchmarks (criterion): single periodic orbits, the 256-point sweeps, the closed
//! forms, and one chart redraw into an in-memory (SVG string) plotters backend.
//! Run: `make bench` (`cargo bench -p bristlebot-bench`). Figures are recorded in BENCHMARKS.md.

use bristlebot::draw::{draw_chart, ChartStyle};
use bristlebot::explorer::{Session, Settings};
use bristlebot::model::asymptotic::w_star;
use bristlebot::model::groups::Groups;
use bristlebot::model::loaded::w_star_loaded;
use bristlebot::orbit::collocation::periodic_orbit;
use bristlebot::report::sweep::{linear_frequencies, SweepJob};
use bristlebot::{Amplitude, BotParams};
use criterion::{criterion_group, criterion_main, Criterion};
use plotters::prelude::*;
use std::hint::black_box;

fn orbits(c: &mut Criterion) {
    let bot = BotParams::default();
    for f in [3.0, 14.0, 45.0] {
        let g = Groups::new(&bot, f, 0.1);
        c.bench_function(
            &format!("orbit from the linear guess, {f} Hz, eta 0.1"),
            |b| b.iter(|| periodic_orbit(black_box(&g), None).unwrap().mean_w),
        );
    }
}

fn sweeps(c: &mut Criterion) {
    let bot = BotParams::default();
    let freqs = linear_frequencies(1.0, 60.0, 256).unwrap();
    // Accuracy of the interactive sweep against the reference one (tail 1e-10), checked
    // here so the timed sweep is known to meet the 1e-8 target of tests/full_model.rs; and
    // the solver's work per point (Newton iterations, chord and exact; LU factorisations).
    let run = |job: SweepJob| {
        let mut job = job;
        while job.step() {}
        job.into_reports()
    };
    for (label, job) in [
        (
            "reference",
            SweepJob::new(&bot, Amplitude::Eta(0.1), freqs.clone()).unwrap(),
        ),
        (
            "interactive",
            SweepJob::new(&bot, Amplitude::Eta(0.1), freqs.clone())
                .unwrap()
                .interactive(),
        ),
    ] {
        let mut job = job;
        while job.step() {}
        let points = job.reports().len() as f64;
        let iterations: usize = job.reports().iter().map(|r| r.full.iterations).sum();
        println!(
            "{label} 256-point sweep: {:.2} Newton iterations and {:.2} LU factorisations per point",
            iterations as f64 / points,
            job.factorisations() as f64 / points
        );
    }
    let reference = run(SweepJob::new(&bot, Amplitude::Eta(0.1), freqs.clone()).unwrap());
    let fast = run(SweepJob::new(&bot, Amplitude::Eta(0.1), freqs.clone())
        .unwrap()
        .interactive());
    let worst = reference
        .iter()
        .zip(&fast)
        .filter_map(|(a, b)| Some(((a.full.mean_w? - b.full.mean_w?) / a.full.mean_w?).abs()))
        .fold(0.0_f64, f64::max);
    assert!(worst < 1e-8, "interactive sweep off by {worst:e}");
    println!(
        "interactive 256-point sweep: worst relative difference from the reference {worst:.2e}"
    );
    c.bench_function(
        "full-model sweep, 256 points 1-60 Hz, eta 0.1 (interactive)",
        |b| {
            b.iter(|| {
                run(SweepJob::new(&bot, Amplitude::Eta(0.1), freqs.clone())
                    .unwrap()
                    .interactive())
                .len()
            })
        },
    );
    c.bench_function(
        "full-model sweep, 256 points 1-60 Hz, eta 0.1 (reference)",
        |b| b.iter(|| run(SweepJob::new(&bot, Amplitude::Eta(0.1), freqs.clone()).unwrap()).len()),
    );
    c.bench_function("closed-form sweeps w* and w*_loaded, 256 points", |b| {
        b.iter(|| {
            freqs
                .iter()
                .map(|&f| {
                    let g = Groups::new(&bot, f, 0.1);
                    w_star(&g) + w_star_loaded(&g).unwrap()
                })
                .sum::<f64>()
        })
    });
}

fn chart(c: &mut Criterion) {
    let mut session = Session::new(Settings::default()).unwrap();
    while session.advance() {}
    let data = session.chart_data();
    let style = ChartStyle {
        scale: 1.0,
        dark: false,
        compact: false,
    };
    c.bench_function(
        "chart redraw into an in-memory SVG backend (900x500)",
        |b| {
            b.iter(|| {
                let mut svg = String::with_capacity(200_000);
                {
                    let area = SVGBackend::with_string(&mut svg, (900, 500)).into_drawing_area();
                    draw_chart(&area, &data, &style).unwrap();
                }
                svg.len()
            })
        },
    );
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(3));
    targets = orbits, sweeps, chart
}
criterion_main!(benches);
