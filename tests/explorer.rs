//! The explorer's pure core: URL state, the session's curves and read-outs, the chart
//! (rendered natively to SVG) and the animation's geometry.

use bristlebot::draw::animation::{BotMotion, TRACK_MM};
use bristlebot::draw::{draw_chart, ChartStyle, FullSample};
use bristlebot::explorer::query::{parse_query, to_query};
use bristlebot::explorer::{AmplitudeMode, Session, Settings, FULL_CURVE_POINTS};
use bristlebot::model::groups::{velocity_scale_mm_s, Groups};
use bristlebot::orbit::collocation::periodic_orbit;
use plotters::prelude::*;

#[test]
fn query_round_trips_and_reports_bad_values() {
    let (s, warnings) = parse_query("?k=5.2&alpha=28&f=17.5&M=14&L=9.5&mu=3.3&eta=0.15&units=w");
    assert!(warnings.is_empty(), "{warnings:?}");
    assert_eq!(
        (s.stiffness_mnm, s.alpha_deg, s.freq_hz()),
        (5.2, 28.0, 17.5)
    );
    let (again, w2) = parse_query(&to_query(&s));
    assert!(w2.is_empty());
    assert_eq!(again, s);

    // Links valid as a whole are taken whole, whatever the order of their keys.
    for q in [
        "k=0.5&M=1",
        "fmin=80&fmax=200&f=100",
        "f=200&A=0.001",
        "f=0.1&eta=0.1",
    ] {
        let (s, warnings) = parse_query(q);
        assert!(warnings.is_empty(), "{q}: {warnings:?}");
        let (again, w2) = parse_query(&to_query(&s));
        assert!(
            w2.is_empty() && again == s,
            "{q} does not round-trip: {w2:?}"
        );
    }

    let (s, warnings) = parse_query("A=0.08&f=12");
    assert_eq!(s.mode(), AmplitudeMode::ShakerMm);
    assert_eq!(s.amplitude_mm(), 0.08);
    assert!(warnings.is_empty());

    let hostile = "k=NaN&alpha=Infinity&f=-3&M=1e308&L=&mu=%3Cimg%20src%3Dx%20onerror%3Dalert(1)%3E&k=4&zz=1&eta=0.1&A=0.2";
    let (s, warnings) = parse_query(hostile);
    assert_eq!(
        s,
        Settings::default(),
        "every bad value falls back to its default"
    );
    let all = warnings.join("\n");
    for needle in [
        "stiffness = NaN is not a finite number",
        "angle = inf is not a finite number",
        "frequency = -3 Hz is out of range",
        "mass = 1e308 g is out of range",
        "L = '' is not a number",
        "mu = '<img src=x onerror=alert(1)>' is not a number",
        "'k' is given more than once",
        "unknown URL parameter 'zz'",
        "both eta and A are given",
    ] {
        assert!(all.contains(needle), "{needle:?} not in\n{all}");
    }
    // A 10 kB value is quoted briefly.
    let long = format!("k={}", "9".repeat(10_000));
    let (_, warnings) = parse_query(&long);
    assert!(warnings[0].len() < 200, "{}", warnings[0]);
    // Collapse is a combination error: reported, that setting falls back.
    let (s, warnings) = parse_query("k=0.6");
    assert_eq!(s.stiffness_mnm, 3.5);
    assert!(warnings[0].contains("collapse"), "{warnings:?}");
}

#[test]
fn session_curves_and_readouts() {
    let mut session = Session::new(Settings::default()).unwrap();
    let r = session.readouts();
    assert_eq!(r.direction, "backward");
    assert_eq!(r.sentence, "At 21 Hz this bot moves backward at 0.13 mm/s.");
    while session.advance() {}
    assert!(session.is_complete());
    let data = session.chart_data();
    assert_eq!(data.full.len(), FULL_CURVE_POINTS);
    assert_eq!(data.paper.len(), data.loaded.len());
    // Each full sample is the library's orbit for that frequency, in mm/s.
    let bot = *session.bot();
    for &(f, sample) in data.full.iter().step_by(37) {
        let o = periodic_orbit(&Groups::new(&bot, f, 0.1), None).unwrap();
        let FullSample::Value(v) = sample else {
            panic!("{f} Hz lost contact at eta 0.1")
        };
        let expected = o.mean_w * velocity_scale_mm_s(&bot, f);
        assert!(
            (v - expected).abs() <= 1e-9 * expected.abs(),
            "{f}: {v} vs {expected}"
        );
        // the hover value at a sample frequency is the sample itself
        let hover = session.values_at(f).unwrap();
        assert!((hover.full.unwrap() - v).abs() <= 1e-12 * v.abs().max(1e-300));
    }
    assert!(session.values_at(0.5).is_none(), "outside the chart range");
}

#[test]
fn chart_renders_natively_to_svg() {
    let mut session = Session::new(Settings::default()).unwrap();
    while session.advance() {}
    let mut svg = String::new();
    {
        let area = SVGBackend::with_string(&mut svg, (900, 500)).into_drawing_area();
        let g = draw_chart(
            &area,
            &session.chart_data(),
            &ChartStyle {
                scale: 1.0,
                dark: false,
                compact: false,
            },
        )
        .unwrap();
        assert!(g.x_px.0 < g.x_px.1 && g.y_px.0 < g.y_px.1);
        assert!(g.y_min < 0.0 && g.y_max > 0.0, "the curve crosses zero");
        let f = g.frequency_at(0.5 * (g.x_px.0 + g.x_px.1) as f64).unwrap();
        assert!((f - 30.5).abs() < 0.5, "middle of 1-60 Hz: {f}");
    }
    for text in [
        "shaker frequency f (Hz)",
        "mean speed (mm/s)",
        // f with "inv" (and "inv, loaded") as a subscript: the SVG has the runs apart.
        "(paper) = 14.06 Hz",
        "inv, loaded",
        "= 14.74 Hz",
        "f = 21.00 Hz",
        "full nonlinear model",
    ] {
        assert!(svg.contains(text), "{text:?} missing from the SVG");
    }
}

/// Bristle tips stay on the shaker surface at every phase, and after one period the body
/// has moved by exaggeration x mean speed x period (the drift), exactly.
#[test]
fn animation_geometry_follows_the_orbit() {
    let session = Session::new(Settings::default()).unwrap();
    let bot = *session.bot();
    let f = 21.0;
    let orbit = periodic_orbit(&Groups::new(&bot, f, 0.1), None).unwrap();
    let scale = velocity_scale_mm_s(&bot, f);
    let amplitude_mm = session.readouts().point.amplitude_mm;
    let motion = BotMotion::new(&bot, f, amplitude_mm, Some(&orbit), scale);
    let e = 30.0;
    let period = 1.0 / f;
    for i in 0..20 {
        let t = 0.37 + period * i as f64 / 20.0;
        let s = motion.scene(t, e);
        for (attach, tip) in s.bristles {
            assert!((tip.y - s.surface_y).abs() < 1e-9, "tip off the surface");
            let length = (tip - attach).length();
            assert!((length - 8.0).abs() < 1e-9, "bristle length {length}");
        }
        let a = motion.scene(t + period, e);
        let drift = (a.body_centre.x - s.body_centre.x).rem_euclid(TRACK_MM);
        let expected = (e * orbit.mean_w * scale * period).rem_euclid(TRACK_MM);
        assert!(
            (drift - expected).abs() < 1e-9,
            "drift {drift} vs {expected}"
        );
        assert!(
            (a.body_centre.y - s.body_centre.y).abs() < 1e-9,
            "periodic height"
        );
    }
    // Without an orbit (contact lost) nothing drifts.
    let still = BotMotion::new(&bot, f, amplitude_mm, None, scale);
    assert_eq!(
        still.scene(0.1, e).body_centre.x,
        still.scene(2.3, e).body_centre.x
    );
}

/// The slow view's normal-force cue tells the drift's direction, as docs/MODEL.md ("Why the
/// bot drifts") says: over an orbit of the paper's friction law the body's momentum comes
/// back after a period, so the mean of n (w + theta' cos(alpha + eps theta) / chi) vanishes
/// and `<w>` = -mean((n - 1) x sliding) exactly (the full model's form of the paper's
/// eq. "meanv"); checked on the cue's own numbers to [`SAME_MEAN`], and the arrows are
/// longer on average while the tips slide the way opposite to the drift (7 Hz forward,
/// 21 Hz backward, either side of f_inv = 14.06 Hz).
#[test]
fn the_normal_force_cue_shows_why_the_bot_drifts() {
    /// Phases sampled over one period: far more than twice the orbit's harmonics, so the
    /// mean of the product of the two trigonometric interpolants is exact up to rounding.
    const PHASES: usize = 4096;
    /// The identity holds to the orbit's own accuracy (collocation residual about 1e-12;
    /// `<w>` is about 1e-3 at eta 0.1).
    const SAME_MEAN: f64 = 1e-9;
    let session = Session::new(Settings::default()).unwrap();
    let bot = *session.bot();
    for (f, forward) in [(7.0, true), (21.0, false)] {
        let orbit = periodic_orbit(&Groups::new(&bot, f, 0.1), None).unwrap();
        let scale = velocity_scale_mm_s(&bot, f);
        let motion = BotMotion::new(&bot, f, 1.0, Some(&orbit), scale);
        let (mut product, mut when_back, mut when_fore) = (0.0, (0.0, 0), (0.0, 0));
        for i in 0..PHASES {
            let t = i as f64 / (PHASES as f64 * f);
            let force = motion.scene(t, 1.0).tip_force.expect("an orbit in contact");
            product += (force.normal_shown - 1.0) * force.sliding / PHASES as f64;
            let side = if force.sliding < 0.0 {
                &mut when_back
            } else {
                &mut when_fore
            };
            side.0 += force.normal_shown;
            side.1 += 1;
        }
        assert!(
            (-product - orbit.mean_w).abs() <= SAME_MEAN,
            "{f} Hz: -mean((n - 1) sliding) {} vs <w> {}",
            -product,
            orbit.mean_w
        );
        assert_eq!(orbit.mean_w > 0.0, forward, "{f} Hz");
        let (back, fore) = (
            when_back.0 / when_back.1 as f64,
            when_fore.0 / when_fore.1 as f64,
        );
        assert_eq!(
            back > fore,
            forward,
            "{f} Hz: mean n {back} sliding back, {fore} forward"
        );
    }
}
