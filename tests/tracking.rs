//! The tracking plot and the start from rest: the drift line's slope is the full model's
//! `<v>` (the `#mean-velocity` read-out of the point report), the RK4 run from the loaded
//! equilibrium at rest converges onto the collocation orbit at fourth order in the step,
//! the settling time means what docs/MODEL.md says, and the plot's text is readable.

use bristlebot::draw::layout::first_problem;
use bristlebot::draw::time_series::draw_time_series_at;
use bristlebot::draw::tracking::draw_tracking;
use bristlebot::draw::ChartStyle;
use bristlebot::explorer::query::parse_query;
use bristlebot::explorer::Session;
use bristlebot::model::groups::Groups;
use bristlebot::orbit::collocation::{periodic_orbit, PeriodicOrbit};
use bristlebot::orbit::transient::{
    from_rest, from_rest_with, state_after, TransientError, SAMPLES_PER_PERIOD, SETTLE_TOLERANCE,
};
use bristlebot::report::evaluate_point;
use bristlebot::report::tracking::{
    drift_line, on_orbit, tracking, LaneInput, TrackingStart, TRACKING_PERIODS,
};
use bristlebot::{Amplitude, BotParams, Drive};
use plotters::prelude::*;
use std::f64::consts::TAU;

/// The steady drift line's slope against the point report's `<v>`: both are exact
/// consequences of the same collocation orbit (positions from its Fourier series sampled
/// at whole periods), so they agree to rounding.
const ON_ORBIT_SLOPE_TOLERANCE: f64 = 1e-9;
/// The run from rest, after 400 periods, against the collocation orbit at the same phase
/// (the distance of [`bristlebot::orbit::transient::Transient::distance`], relative to each
/// component's swing): what is left is RK4's discretisation error at 128 steps a period,
/// about 1e-8 to 1e-6 here (the step-halving study below shows it falls as h⁴).
const ORBIT_AGREEMENT: f64 = 1e-5;
/// The slope of the RK4 run's positions from 100 periods after settling to period 400,
/// against the collocation orbit's `<v>`: what is left is RK4's error in the drift at 128
/// steps a period (`<w>` is a small mean of a large oscillation, so relative to it the
/// error is larger than in the state) and the transient's remainder; at 512 steps it must
/// be 16 times smaller.
const FROM_REST_SLOPE_TOLERANCE: f64 = 2e-6;

/// The paper's prototype with mu = `mu` (0.5 is weakly damped).
fn bot(mu: f64) -> BotParams {
    BotParams {
        mu,
        ..BotParams::default()
    }
}

/// The operating points: the presets' (prototype at 21 Hz eta 0.1, the filmed runs, near
/// resonance) and the weakly damped bot's, slow to settle.
fn points() -> Vec<(BotParams, f64, f64)> {
    vec![
        (bot(5.0), 21.0, 0.1),
        (bot(5.0), 7.0, 0.2),
        (bot(5.0), 21.0, 0.3),
        (bot(5.0), 12.0, 0.15),
        (bot(0.5), 7.0, 0.2),
        (bot(0.5), 30.0, 0.1),
    ]
}

fn orbit(bot: &BotParams, f: f64, eta: f64) -> PeriodicOrbit {
    periodic_orbit(&Groups::new(bot, f, eta), None).unwrap()
}

/// On the orbit, the drift line's slope (measured on the plotted positions over whole
/// periods) equals the point report's mean velocity, the body starts at 0, the plot spans
/// at least 40 periods, and the positions one period apart lie on the drift line.
#[test]
fn steady_drift_slope_is_the_full_models_mean_velocity() {
    for (bot, f, eta) in points() {
        let drive = Drive {
            freq_hz: f,
            amplitude: Amplitude::Eta(eta),
        };
        let (report, orbit) = evaluate_point(&bot, &drive, None).unwrap();
        let (v, orbit) = (report.full.mean_velocity_mm_s.unwrap(), orbit.unwrap());
        let lane = on_orbit(&bot, f, &orbit, TRACKING_PERIODS as f64 / f);
        let rel = (lane.drift_slope_mm_s - v).abs() / v.abs();
        assert!(
            rel < ON_ORBIT_SLOPE_TOLERANCE,
            "{f} Hz: slope {} vs <v> {v}",
            lane.drift_slope_mm_s
        );
        assert_eq!(lane.body_mm[0], 0.0);
        assert!(lane.t_s.last().unwrap() * f >= TRACKING_PERIODS as f64 - 1e-9);
        let scale = lane.body_mm.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        let strobe: Vec<f64> = (0..lane.t_s.len())
            .step_by(SAMPLES_PER_PERIOD)
            .map(|i| lane.body_mm[i] - lane.drift_slope_mm_s * lane.t_s[i])
            .collect();
        for r in &strobe {
            assert!(
                (r - strobe[0]).abs() < 1e-9 * scale,
                "{f} Hz: {r} vs {}",
                strobe[0]
            );
        }
    }
}

/// From rest the run settles, and after 400 periods it sits on the collocation orbit: the
/// distance at the same phase is below [`ORBIT_AGREEMENT`]. Every sample from the
/// settling time on is within [`SETTLE_TOLERANCE`] and the one before is not (the
/// definition). The drift slope over the settled periods is `<v>`.
#[test]
fn from_rest_converges_to_the_collocation_orbit() {
    for (bot, f, eta) in points() {
        let orbit = orbit(&bot, f, eta);
        let run = from_rest_with(&orbit, 128, 400, 400).unwrap();
        assert_eq!(run.periods, 400);
        let end = *run.distance.last().unwrap();
        assert!(
            end < ORBIT_AGREEMENT,
            "{f} Hz mu {}: distance {end}",
            bot.mu
        );
        let settle = run.settle_tau.unwrap();
        let i = run.tau.partition_point(|&t| t < settle - 1e-9);
        assert!(i > 0, "starting at rest is not on the orbit");
        assert!(run.distance[i..].iter().all(|d| *d <= SETTLE_TOLERANCE));
        assert!(run.distance[i - 1] > SETTLE_TOLERANCE);
        assert!(run.distance[0] > 0.1, "rest is far from the orbit");
        // The run's own drift over its settled periods is the orbit's <v> (the read-out),
        // to RK4's error, which falls as the step is refined.
        let lane = bristlebot::report::tracking::from_rest(&bot, f, &orbit, 1.0).unwrap();
        let v = lane.mean_velocity_mm_s;
        assert_eq!(lane.drift_slope_mm_s, v);
        let slope_error = |steps: usize| {
            let r = from_rest_with(&orbit, steps, 400, 400).unwrap();
            let t: Vec<f64> = r.tau.iter().map(|tau| tau / (TAU * f)).collect();
            let x: Vec<f64> = r.x.iter().map(|x| x * lane.position_scale_mm).collect();
            // From 100 periods after settling: the transient's leftover has decayed further.
            let settled = r.tau.partition_point(|&t| t < r.settle_tau.unwrap());
            let (slope, _) = drift_line(&t, &x, settled + 100 * SAMPLES_PER_PERIOD);
            (slope - v).abs() / v.abs()
        };
        let (coarse, fine) = (slope_error(128), slope_error(512));
        assert!(
            coarse < FROM_REST_SLOPE_TOLERANCE,
            "{f} Hz mu {}: {coarse}",
            bot.mu
        );
        assert!(
            fine < FROM_REST_SLOPE_TOLERANCE / 16.0,
            "{f} Hz mu {}: {fine}",
            bot.mu
        );
    }
}

/// The weakly damped bot takes many more periods to settle than the prototype at the
/// same point, and the default run ends 20 quiet periods after settling.
#[test]
fn weak_damping_settles_slowly() {
    let periods = |mu: f64| {
        let run = from_rest(&orbit(&bot(mu), 21.0, 0.1), 1).unwrap();
        let settle = run.settle_tau.unwrap() / TAU;
        assert!(
            (run.periods as f64 - settle - 20.0).abs() < 1.0,
            "{} vs {settle}",
            run.periods
        );
        settle
    };
    let (damped, weak) = (periods(5.0), periods(0.5));
    assert!(weak > 4.0 * damped, "{weak} vs {damped}");
}

/// RK4 from rest converges at fourth order: over 5 periods the differences between runs
/// at 128, 256 and 512 steps a period shrink 16-fold (within 10%, as the integrator's own
/// test), in the drift x and the velocity w.
#[test]
fn rk4_from_rest_converges_at_fourth_order() {
    for (f, eta) in [(21.0, 0.1), (7.0, 0.2)] {
        let orbit = orbit(&bot(5.0), f, eta);
        let [a, b, c] = [128, 256, 512].map(|n| state_after(&orbit, 5, n).unwrap());
        for i in [2, 3] {
            let ratio = (a[i] - b[i]) / (b[i] - c[i]);
            assert!(
                (ratio - 16.0).abs() < 1.6,
                "{f} Hz component {i}: ratio {ratio}"
            );
        }
    }
}

/// Resolutions outside the accepted range, or not a multiple of the samples per period,
/// are errors naming the value.
#[test]
fn bad_resolutions_are_errors() {
    let orbit = orbit(&bot(5.0), 21.0, 0.1);
    for steps in [0, 100, 130, 1 << 20] {
        assert!(matches!(
            from_rest_with(&orbit, steps, 1, 1),
            Err(TransientError::Resolution { steps_per_period, .. }) if steps_per_period == steps
        ));
    }
}

/// The position the travel view reads is continuous at the end of the run and keeps
/// drifting at `<v>` after it.
#[test]
fn positions_continue_past_the_run() {
    let (b, f) = (bot(5.0), 21.0);
    let orbit = orbit(&b, f, 0.1);
    let lane = bristlebot::report::tracking::from_rest(&b, f, &orbit, 2.0).unwrap();
    let end = *lane.t_s.last().unwrap();
    let (x_end, x_in) = (
        lane.body_position_mm(end).unwrap(),
        *lane.body_mm.last().unwrap(),
    );
    let swing = lane.body_mm.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    assert!((x_end - x_in).abs() < 1e-12 * swing);
    let speed = lane
        .t_s
        .windows(2)
        .zip(lane.body_mm.windows(2))
        .fold(0.0_f64, |m, (t, x)| {
            m.max(((x[1] - x[0]) / (t[1] - t[0])).abs())
        });
    let after = lane.body_position_mm(end + 1e-7).unwrap();
    assert!(
        (after - x_end).abs() < 2.0 * speed * 1e-7,
        "{after} vs {x_end}"
    );
    let periods = 100.0;
    let later = lane.body_position_mm(end + periods / f).unwrap();
    let v = lane.mean_velocity_mm_s;
    assert!(((later - x_end) - v * periods / f).abs() < 1e-9 * swing.max(1.0));
}

/// Two lanes share the span of 40 periods of the lower frequency; the CSV names both,
/// with the settling time's definition, and has a row per sample.
#[test]
fn two_lanes_and_the_csv() {
    let b = bot(5.0);
    let (o7, o21) = (orbit(&b, 7.0, 0.2), orbit(&b, 21.0, 0.2));
    let inputs = [
        LaneInput {
            f_hz: 21.0,
            orbit: Some(&o21),
            status: bristlebot::report::FullStatus::Ok,
        },
        LaneInput {
            f_hz: 7.0,
            orbit: Some(&o7),
            status: bristlebot::report::FullStatus::Ok,
        },
    ];
    let t = tracking(&b, &inputs, TrackingStart::OnOrbit);
    assert!((t.duration_s - 40.0 / 7.0).abs() < 1e-9);
    let csv = t.to_csv();
    assert!(csv.contains("# lane 1: f = 21 Hz") && csv.contains("# lane 2: f = 7 Hz"));
    assert!(csv.contains("within 1% of their swing"));
    let rows = csv.lines().filter(|l| !l.starts_with('#')).count() - 1;
    let samples: usize = t.lanes.iter().flatten().map(|l| l.t_s.len()).sum();
    assert_eq!(rows, samples);
    let slopes: Vec<f64> = t
        .lanes
        .iter()
        .flatten()
        .map(|l| l.drift_slope_mm_s)
        .collect();
    assert!(
        slopes[0] < 0.0 && slopes[1] > 0.0,
        "backward at 21 Hz, forward at 7 Hz"
    );
    let lost = tracking(
        &b,
        &[LaneInput {
            f_hz: 12.0,
            orbit: None,
            status: bristlebot::report::FullStatus::NotConverged,
        }],
        TrackingStart::FromRest,
    );
    let message = lost.lanes[0].as_ref().unwrap_err().to_string();
    assert!(
        message.contains("not found") && !message.contains("contact"),
        "{message}"
    );
}

/// The drift line of a short or empty series is defined (no panic, no NaN).
#[test]
fn drift_line_of_short_series() {
    assert_eq!(drift_line(&[], &[], 0), (0.0, 0.0));
    assert_eq!(drift_line(&[0.0, 1.0], &[2.0, 3.0], 0), (0.0, 2.0));
}

/// Drawn into the SVG backend at the page's sizes, steady and from rest, with one and two
/// lanes and for a bot without an orbit, no text overlaps or leaves the canvas; both
/// markers are drawn and named in the key with the slope; the settling time is written.
#[test]
fn tracking_plot_text_is_readable() {
    for query in [
        "f=21&eta=0.1",
        "f=7&eta=0.2&mu=0.5",
        "f=12&eta=0.4",
        "mu=50&eta=0.7&f=40",
    ] {
        let (settings, _) = parse_query(query);
        let s = Session::new(settings).unwrap();
        let input = LaneInput {
            f_hz: s.settings().freq_hz(),
            orbit: s.orbit(),
            status: s.readouts().point.full.status,
        };
        for start in [TrackingStart::OnOrbit, TrackingStart::FromRest] {
            let t = tracking(s.bot(), &[input], start);
            for (w, h, scale) in [
                (806, 340, 1.0),
                (370, 260, 1.0),
                (370, 260, 3.0),
                (1448, 440, 1.0),
            ] {
                let (pw, ph) = ((w as f64 * scale) as u32, (h as f64 * scale) as u32);
                let mut svg = String::new();
                let drawn = {
                    let area = SVGBackend::with_string(&mut svg, (pw, ph)).into_drawing_area();
                    let style = ChartStyle {
                        scale,
                        dark: false,
                        compact: w < 560,
                    };
                    draw_tracking(&area, &t, &style).unwrap()
                };
                let at = format!("{query} {start:?} {w}x{h}@{scale}");
                assert_eq!(
                    first_problem(&drawn.labels, w as f64, h as f64),
                    None,
                    "{at}"
                );
                let texts: Vec<&str> = drawn.labels.iter().map(|l| l.text.as_str()).collect();
                match &t.lanes[0] {
                    Ok(lane) => {
                        assert_eq!(drawn.markers, vec!["body", "shaker"], "{at}");
                        assert!(texts.contains(&"body marker"), "{at}: {texts:?}");
                        assert!(texts.iter().any(|t| t.starts_with("shaker marker")), "{at}");
                        assert!(texts.iter().any(|t| t.starts_with("mean drift")), "{at}");
                        assert_eq!(drawn.lanes[0].drift_slope_mm_s, Some(lane.drift_slope_mm_s));
                        if start == TrackingStart::FromRest {
                            assert!(texts.contains(&"settled"), "{at}: {texts:?}");
                        }
                    }
                    Err(e) => {
                        assert!(drawn.markers.is_empty(), "{at}");
                        let said = texts.join(" ");
                        assert!(!said.is_empty() && drawn.lanes[0].problem == Some(e.to_string()));
                        if s.readouts().point.full.status
                            != bristlebot::report::FullStatus::ContactLost
                        {
                            assert!(!said.contains("contact"), "{at}: {said}");
                        }
                    }
                }
            }
        }
    }
}

/// The time series with a phase cursor keeps its text readable, and the cursor changes
/// the drawing.
#[test]
fn time_series_phase_cursor_is_drawn() {
    let (settings, _) = parse_query("f=21&eta=0.1");
    let s = Session::new(settings).unwrap();
    let ts = s.time_series();
    let draw = |phase: Option<f64>| {
        let mut svg = String::new();
        let labels = {
            let area = SVGBackend::with_string(&mut svg, (806, 403)).into_drawing_area();
            let style = ChartStyle {
                scale: 1.0,
                dark: false,
                compact: false,
            };
            draw_time_series_at(&area, ts.as_ref(), &style, phase).unwrap()
        };
        assert_eq!(first_problem(&labels, 806.0, 403.0), None);
        svg
    };
    let (none, a, b) = (draw(None), draw(Some(1.0)), draw(Some(4.0)));
    assert!(none != a && a != b);
}
