//! Chart text that people can read: on many parameter sets and canvas sizes, drawn into
//! plotters' SVG backend, no two text boxes overlap, none leaves the canvas, none is
//! crossed by a marker line; the legend uses the page's notation and lists only what is
//! drawn; tick labels are short, with a true minus and no trailing zeros.

use bristlebot::draw::contact_limit::draw_contact_limit_labelled;
use bristlebot::draw::layout::first_problem;
use bristlebot::draw::time_series::draw_time_series_labelled;
use bristlebot::draw::{draw_chart_with, ChartOptions, ChartStyle, LabelBox, ModelsShown};
use bristlebot::explorer::query::parse_query;
use bristlebot::explorer::Session;
use plotters::prelude::*;

/// The page's presets and further parameter sets: a wide frequency range, a large fixed
/// amplitude, contact loss, small eps, a drag to a steep angle, a current f outside the
/// chart, normalised units with tiny values, a not-converged case.
const QUERIES: [&str; 17] = [
    "mu=50&eta=0.7",
    "f=21&eta=0.1",
    "f=7&eta=0.2",
    "f=21&eta=0.3",
    "f=12&eta=0.15",
    "k=40&f=50&eta=0.1&fmax=120",
    "f=12&eta=0.4",
    "f=21&eta=0.1&fmax=2000",
    "f=21&A=2",
    "f=21&A=0.05&fmax=2000",
    "k=12.88&alpha=61&f=21&eta=0.1",
    "f=75&eta=0.1",
    "f=21&eta=0.1&fmin=30&fmax=40",
    "units=w&k=40&f=50&eta=0.01&fmax=120",
    "f=12&eta=0.9",
    "M=30&L=12&k=40&alpha=60&f=9&eta=0.5",
    "units=w&f=3&eta=1.2&fmin=0.5&fmax=30",
];

/// Canvas sizes (CSS px) of the chart at 1280x900, 1024x768, 390x844, the 640x480 embed and
/// a 1920 wide presentation, with the device-pixel scale.
const SIZES: [(u32, u32, f64); 6] = [
    (806, 442, 1.0),
    (918, 505, 1.0),
    (370, 300, 1.0),
    (370, 300, 3.0),
    (620, 140, 1.0),
    (1448, 560, 1.0),
];

fn session(query: &str) -> Session {
    let (settings, warnings) = parse_query(query);
    assert!(warnings.is_empty(), "{query}: {warnings:?}");
    let mut s = Session::new(settings).unwrap();
    while s.advance() {}
    s
}

/// The first problem with `labels` on a `w` x `h` canvas: overlap, outside, or crossed by
/// one of `lines`.
fn problem(labels: &[LabelBox], lines: &[LabelBox], w: f64, h: f64) -> Option<String> {
    if let Some(p) = first_problem(labels, w, h) {
        return Some(p);
    }
    for l in labels {
        for m in lines {
            if l.overlaps(m) {
                return Some(format!(
                    "{l:?} is crossed by the marker line at x = {}",
                    m.x
                ));
            }
        }
    }
    None
}

fn is_number(s: &str) -> bool {
    !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_digit() || c == '.' || c == '−')
}

#[test]
fn velocity_chart_text_never_overlaps_on_any_parameter_set_or_size() {
    let mut checked = 0;
    for q in QUERIES {
        let s = session(q);
        let data = s.chart_data();
        for (w, h, scale) in SIZES {
            for dark in [false, true] {
                for (show, caption) in [
                    (ModelsShown::ALL, None),
                    (ModelsShown::parse("full,loaded"), Some("bristlebot explorer: k = 3.5 mN·m, α = 35.2°, M = 10.5 g, L = 8 mm, μ = 5 s/m, g = 9.81 m/s², f = 21 Hz, η = 0.1 held fixed".to_string())),
                ] {
                    if caption.is_some() && h < 250 {
                        continue; // exports come from the full page, where the chart is taller
                    }
                    let (pw, ph) = ((w as f64 * scale) as u32, (h as f64 * scale) as u32);
                    let mut svg = String::new();
                    let drawn = {
                        let area = SVGBackend::with_string(&mut svg, (pw, ph)).into_drawing_area();
                        let style = ChartStyle {
                            scale,
                            dark,
                            compact: w < 560,
                        };
                        let options = ChartOptions { show, caption };
                        draw_chart_with(&area, &data, &style, &options)
                            .unwrap_or_else(|e| panic!("{q} at {w}x{h}: {e}"))
                    };
                    if let Some(p) = problem(&drawn.labels, &drawn.marker_lines, w as f64, h as f64) {
                        panic!("{q} at {w}x{h} (scale {scale}): {p}");
                    }
                    for l in &drawn.labels {
                        for bad in ["eta", "<w>", "w_star", "-"] {
                            assert!(
                                !l.text.contains(bad) || (bad == "-" && l.text.contains("equilibrium")),
                                "{q} at {w}x{h}: {:?} contains {bad:?}",
                                l.text
                            );
                        }
                        assert!(l.h >= 12.0, "{q} at {w}x{h}: {:?} is {} px high", l.text, l.h);
                        if is_number(&l.text) && l.text.contains('.') {
                            assert!(!l.text.ends_with('0'), "{q}: tick {:?}", l.text);
                        }
                    }
                    checked += 1;
                }
            }
        }
    }
    assert_eq!(checked, QUERIES.len() * (SIZES.len() * 4 - 2));
}

#[test]
fn the_legend_lists_only_what_is_drawn_in_the_pages_notation() {
    let texts = |q: &str, show: ModelsShown| -> Vec<String> {
        let s = session(q);
        let mut svg = String::new();
        let area = SVGBackend::with_string(&mut svg, (900, 500)).into_drawing_area();
        let style = ChartStyle {
            scale: 1.0,
            dark: false,
            compact: false,
        };
        let options = ChartOptions {
            show,
            caption: None,
        };
        let d = draw_chart_with(&area, &s.chart_data(), &style, &options).unwrap();
        d.labels.into_iter().map(|l| l.text).collect()
    };
    let all = texts("f=21&eta=0.1", ModelsShown::ALL);
    for t in [
        "paper's asymptotic formula η²w*",
        "loaded-equilibrium linearisation η²w*loaded",
        "full nonlinear model ⟨w⟩",
    ] {
        assert!(all.iter().any(|l| l == t), "{t:?} not in {all:?}");
    }
    assert!(
        !all.iter().any(|l| l.contains("contact lost")),
        "nothing is lost at eta 0.1: {all:?}"
    );
    let lost = texts("f=12&eta=0.4", ModelsShown::ALL);
    assert!(lost.iter().any(|l| l.contains("contact lost")), "{lost:?}");
    let only_full = texts("f=21&eta=0.1", ModelsShown::parse("full"));
    assert!(!only_full
        .iter()
        .any(|l| l.contains("paper's asymptotic") || l.contains("loaded-equilibrium")));
    assert!(only_full.iter().any(|l| l.contains("full nonlinear model")));
}

#[test]
fn y_ticks_are_short_and_exact() {
    let s = session("f=21&eta=0.1");
    let mut svg = String::new();
    let area = SVGBackend::with_string(&mut svg, (806, 442)).into_drawing_area();
    let style = ChartStyle {
        scale: 1.0,
        dark: false,
        compact: false,
    };
    let d = draw_chart_with(&area, &s.chart_data(), &style, &ChartOptions::default()).unwrap();
    let ticks: Vec<&str> = d
        .labels
        .iter()
        .map(|l| l.text.as_str())
        .filter(|t| is_number(t))
        .collect();
    for t in ["0", "0.2", "−0.2", "10", "60"] {
        assert!(ticks.contains(&t), "{t} not among {ticks:?}");
    }
    for t in &ticks {
        assert!(
            !t.ends_with(".0") && !t.ends_with("00") || t.len() <= 4,
            "{t}"
        );
    }
}

#[test]
fn contact_and_time_series_text_never_overlaps() {
    for q in QUERIES {
        let mut s = session(q);
        // Half of the contact limits in, as while the worker computes them.
        for (i, f) in s.contact_frequencies().into_iter().enumerate() {
            if i % 2 == 0 {
                s.push_contact_limit(f, Some(0.3 + 0.05 * i as f64));
            } else if i % 7 == 1 {
                s.push_contact_limit(f, None);
            }
        }
        for (w, h, scale) in [
            (806, 321, 1.0),
            (918, 367, 1.0),
            (370, 260, 1.0),
            (370, 260, 3.0),
            (1448, 420, 1.0),
        ] {
            let style = ChartStyle {
                scale,
                dark: false,
                compact: false,
            };
            let (pw, ph) = ((w as f64 * scale) as u32, (h as f64 * scale) as u32);
            let mut svg = String::new();
            let drawn = {
                let area = SVGBackend::with_string(&mut svg, (pw, ph)).into_drawing_area();
                draw_contact_limit_labelled(&area, &s.contact_limit_data(), &style).unwrap()
            };
            if let Some(p) = first_problem(&drawn.labels, w as f64, h as f64) {
                panic!("contact chart, {q} at {w}x{h}: {p}");
            }
            assert_eq!(drawn.state, "computing");
            let ts_h = (h as f64 * 1.25) as u32;
            let mut svg = String::new();
            let labels = {
                let area = SVGBackend::with_string(&mut svg, (pw, (ts_h as f64 * scale) as u32))
                    .into_drawing_area();
                draw_time_series_labelled(&area, s.time_series().as_ref(), &style).unwrap()
            };
            if let Some(p) = first_problem(&labels, w as f64, ts_h as f64) {
                panic!("time series, {q} at {w}x{ts_h}: {p}");
            }
        }
    }
}
