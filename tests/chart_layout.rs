//! Chart text that people can read: on many parameter sets and canvas sizes, drawn into
//! plotters' SVG backend, no two text boxes overlap, none leaves the canvas, none is
//! crossed by a marker line; the legend uses the page's notation and lists only what is
//! drawn; tick labels are short, with a true minus and no trailing zeros.

use bristlebot::draw::contact_limit::draw_contact_limit_labelled;
use bristlebot::draw::layout::first_problem;
use bristlebot::draw::time_series::draw_time_series_labelled;
use bristlebot::draw::validity;
use bristlebot::draw::velocity::outside_validity;
use bristlebot::draw::{
    draw_chart_with, ChartData, ChartDrawn, ChartOptions, ChartStyle, FullSample, LabelBox,
    ModelsShown, Palette,
};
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

/// Canvas sizes (CSS px) of the chart at 1280x900, 1024x768, 390x844, the 640x480 embed, a
/// 1920 wide presentation and a narrow embed crowded with sliders (too low for the key
/// under the plot), with the device-pixel scale.
const SIZES: [(u32, u32, f64); 7] = [
    (806, 442, 1.0),
    (918, 505, 1.0),
    (370, 300, 1.0),
    (370, 300, 3.0),
    (620, 140, 1.0),
    (1448, 560, 1.0),
    (300, 120, 1.0),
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
    // Every size in both themes, with and without a caption (none on canvases under 250).
    let low = SIZES.iter().filter(|s| s.1 < 250).count();
    assert_eq!(checked, QUERIES.len() * (SIZES.len() * 4 - 2 * low));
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

/// The chart of `data` with every model, drawn into SVG on a `w` x `h` CSS px canvas at
/// `scale` device px per CSS px, light.
fn drawn_at(data: &ChartData, size: (u32, u32, f64)) -> ChartDrawn {
    drawn_with_svg(data, size).0
}

/// The chart as [`drawn_at`] draws it, and its SVG text.
fn drawn_with_svg(data: &ChartData, (w, h, scale): (u32, u32, f64)) -> (ChartDrawn, String) {
    let mut svg = String::new();
    let device = ((w as f64 * scale) as u32, (h as f64 * scale) as u32);
    let drawn = {
        let area = SVGBackend::with_string(&mut svg, device).into_drawing_area();
        let style = ChartStyle {
            scale,
            dark: false,
            compact: w < 560,
        };
        draw_chart_with(&area, data, &style, &ChartOptions::default()).unwrap()
    };
    (drawn, svg)
}

/// Three marker lines within 0.1 Hz (f_inv, the current f, f_inv,loaded) on a 12-17 Hz
/// axis: the middle label cannot sit beside its line (either side crosses a neighbour), so
/// it is stacked above the plot with a leader line down to its marker line; the leader
/// crosses no text and no text crosses it.
#[test]
fn a_marker_label_without_room_beside_its_line_is_stacked_with_a_leader_line() {
    let s = session("f=14&eta=0.1&fmin=12&fmax=17");
    let mut data = s.chart_data();
    data.f_inv_loaded_hz = data.f_inv_hz + 0.1;
    data.f_current_hz = data.f_inv_hz + 0.05;
    let markers = [
        ("finv (paper) = ", data.f_inv_hz),
        ("f = ", data.f_current_hz),
        ("finv, loaded = ", data.f_inv_loaded_hz),
    ];
    for (w, h, scale) in [
        (806, 442, 1.0),
        (918, 505, 1.0),
        (1448, 560, 1.0),
        (806, 442, 2.0),
    ] {
        let drawn = drawn_at(&data, (w, h, scale));
        let at = format!("{w}x{h} (scale {scale})");
        if let Some(p) = problem(&drawn.labels, &drawn.marker_lines, w as f64, h as f64) {
            panic!("{at}: {p}");
        }
        let g = drawn.geometry;
        let (plot_top, plot_bottom) = (g.y_px.0 as f64 / scale, g.y_px.1 as f64 / scale);
        let line_x = |f: f64| {
            let (l, r) = (g.x_px.0 as f64, g.x_px.1 as f64);
            (l + (f - g.f_min_hz) / (g.f_max_hz - g.f_min_hz) * (r - l)) / scale
        };
        assert!(
            !drawn.leaders.is_empty(),
            "{at}: no label was stacked: {:?}",
            drawn.labels
        );
        for (prefix, f) in markers {
            let label = drawn
                .labels
                .iter()
                .find(|l| l.text.starts_with(prefix))
                .unwrap_or_else(|| panic!("{at}: no label {prefix:?}"));
            assert!(
                label.y + label.h <= plot_bottom,
                "{at}: {label:?} went to the key under the chart"
            );
            let Some(leader) = drawn.leaders.iter().find(|l| l.text == label.text) else {
                // Beside its line, inside the plot.
                assert!(
                    label.y >= plot_top,
                    "{at}: {label:?} above the plot without a leader"
                );
                continue;
            };
            assert!(
                label.y + label.h <= plot_top,
                "{at}: stacked {label:?} not above the plot"
            );
            let (from, to) = (leader.from, leader.to);
            assert!(
                (to.0 - line_x(f)).abs() <= 1.0 && (to.1 - plot_top).abs() <= 1.0,
                "{at}: the leader of {:?} ends at {to:?}, not on its line's top ({}, {plot_top})",
                label.text,
                line_x(f)
            );
            assert!(
                from.0 >= label.x && from.0 <= label.x + label.w,
                "{at}: the leader of {:?} starts at {from:?}, not under its label {label:?}",
                label.text
            );
            let below = from.1 - (label.y + label.h);
            assert!(
                (0.0..=6.0).contains(&below),
                "{at}: the leader of {:?} starts {below} px below its label",
                label.text
            );
            // The leader is among the lines no text may cross: its middle is covered.
            let mid = (0.5 * (from.0 + to.0), 0.5 * (from.1 + to.1));
            assert!(
                drawn.marker_lines.iter().any(|m| m.x <= mid.0
                    && mid.0 <= m.x + m.w
                    && m.y <= mid.1
                    && mid.1 <= m.y + m.h),
                "{at}: the leader of {:?} is not in marker_lines",
                label.text
            );
        }
    }
}

/// The contact-limit chart labels the two boundaries that end the full model's orbits
/// differently: on the bot of `tests/edges.rs` whose family ends at the singular force
/// balance near 14 Hz, with the limits from 9 to 20 Hz singular and the others contact
/// loss, the legend names both ("full model: force balance singular (n unbounded)", short
/// on a narrow canvas), each singular point is an open diamond (one polygon more per
/// point, and one in the legend), the read-out at the current f says which boundary it is,
/// and no text overlaps. With contact loss only, the legend says nothing of the singular
/// force balance.
#[test]
fn contact_chart_labels_the_singular_force_balance_apart_from_contact_loss() {
    use bristlebot::model::registry::SettingKey;
    use bristlebot::orbit::contact_limit::LimitKind;
    let query = "k=20&alpha=16.7&M=30&L=7&mu=36.6&eta=0.1&fmin=5&fmax=25";
    let (settings, warnings) = parse_query(query);
    assert!(warnings.is_empty(), "{warnings:?}");
    let mut s = Session::new(settings).unwrap();
    let frequencies = s.contact_frequencies();
    let singular_at = |f: f64| (9.0..20.0).contains(&f);
    let mut lost_only = s.clone();
    for (i, &f) in frequencies.iter().enumerate() {
        let eta = Some(0.3 + 0.02 * i as f64);
        let kind = if singular_at(f) {
            LimitKind::ForceBalanceSingular
        } else {
            LimitKind::ContactLost
        };
        s.push_contact_limit_of_kind(f, eta, kind);
        lost_only.push_contact_limit(f, eta);
    }
    let singular = frequencies.iter().filter(|f| singular_at(**f)).count();
    assert!(singular >= 2, "{frequencies:?}");
    let at = |s: &mut Session, f: f64| {
        let mut t = s.settings().clone();
        t.set(SettingKey::Frequency, f);
        s.change(t).unwrap();
        s.contact_limit_data().eta_max_at_current()
    };
    let f_singular = *frequencies.iter().find(|f| singular_at(**f)).unwrap();
    at(&mut s, f_singular);
    at(&mut lost_only, f_singular);
    let draw = |s: &Session, (w, h, scale): (u32, u32, f64)| {
        let style = ChartStyle {
            scale,
            dark: false,
            compact: false,
        };
        let mut svg = String::new();
        let drawn = {
            let device = ((w as f64 * scale) as u32, (h as f64 * scale) as u32);
            let area = SVGBackend::with_string(&mut svg, device).into_drawing_area();
            draw_contact_limit_labelled(&area, &s.contact_limit_data(), &style).unwrap()
        };
        if let Some(p) = first_problem(&drawn.labels, w as f64, h as f64) {
            panic!("contact chart at {w}x{h}: {p}");
        }
        let texts: Vec<String> = drawn.labels.iter().map(|l| l.text.clone()).collect();
        (drawn, texts, svg.matches("<polygon").count())
    };
    for size in [
        (806, 321, 1.0),
        (1448, 420, 1.0),
        (370, 260, 1.0),
        (370, 260, 3.0),
    ] {
        let (drawn, texts, polygons) = draw(&s, size);
        let (lost, lost_texts, lost_polygons) = draw(&lost_only, size);
        let (singular_label, lost_label) = if size.0 >= 560 {
            (
                "full model: force balance singular (n unbounded)",
                "full model: contact lost (the bot hops)",
            )
        } else {
            ("full: n unbounded", "full: contact lost")
        };
        assert!(texts.iter().any(|t| t == singular_label), "{texts:?}");
        assert!(texts.iter().any(|t| t == lost_label), "{texts:?}");
        assert!(!texts.iter().any(|t| t == "full model"), "{texts:?}");
        assert!(
            lost_texts.iter().any(|t| t == "full model"),
            "{lost_texts:?}"
        );
        for t in &lost_texts {
            assert!(!t.contains("singular") && !t.contains("unbounded"), "{t}");
        }
        assert_eq!(polygons, lost_polygons + singular + 1, "{size:?}");
        assert_eq!(drawn.eta_max.how, "computed");
        assert_eq!(drawn.eta_max.limit_kind, Some("force_balance_singular"));
        assert_eq!(lost.eta_max.limit_kind, Some("contact_lost"));
    }
    // Below the singular run, contact loss; between it and the singular run, mixed.
    let last_lost = *frequencies.iter().rfind(|f| **f < 9.0).unwrap();
    assert_eq!(at(&mut s, last_lost).limit_kind, Some("contact_lost"));
    let e = at(&mut s, 0.5 * (last_lost + f_singular));
    assert_eq!((e.how, e.limit_kind), ("interpolated", Some("mixed")));
    let e = at(&mut s, f_singular + 0.1);
    assert_eq!(
        (e.how, e.limit_kind),
        ("interpolated", Some("force_balance_singular"))
    );
}

/// The soft weakly damped bot zoomed on its band, with its branches drawn (unstable orbits
/// dashed, the jump at the fold): no text overlaps at any size, and the legend names the
/// unstable orbits and the jump (short wording on narrow canvases).
#[test]
fn branches_and_their_legend_entries_never_overlap() {
    use bristlebot::jobs::branches::{branches_at, fold_windows};
    use bristlebot::model::params::Drive;
    use bristlebot::report::Units;
    let s = session("k=1.5&mu=0.5&eta=0.02&f=7.65&fmin=6&fmax=10");
    let windows = fold_windows(&s.full_curve().samples(Units::Normalised));
    let drive = Drive {
        freq_hz: 7.65,
        amplitude: s.settings().amplitude(),
    };
    let b = branches_at(s.bot(), &drive, (6.0, 10.0), &windows).unwrap();
    let mut data = s.chart_data();
    data.branches = b.overlay(s.bot(), s.settings().units);
    assert!(data.branches.has_unstable() && !data.branches.jumps.is_empty());
    for (w, h, scale) in SIZES {
        let drawn = drawn_at(&data, (w, h, scale));
        if let Some(p) = problem(&drawn.labels, &drawn.marker_lines, w as f64, h as f64) {
            panic!("soft bot at {w}x{h} (scale {scale}): {p}");
        }
        let texts: Vec<&str> = drawn.labels.iter().map(|l| l.text.as_str()).collect();
        let (jump, unstable) = if w < 560 {
            ("jump at a fold", "unstable orbit")
        } else {
            (
                "jump: the orbit disappears at a fold; the bot jumps to the other branch",
                "full model: unstable orbit (never settled on)",
            )
        };
        if h >= 260 {
            assert!(texts.contains(&jump), "{w}x{h}: {texts:?}");
            assert!(texts.contains(&unstable), "{w}x{h}: {texts:?}");
        }
    }
}

/// The smallest and largest finite value of a curve.
fn extent(curve: &[(f64, f64)]) -> (f64, f64) {
    (curve.iter().map(|p| p.1).filter(|v| v.is_finite()))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        })
}

/// The chart drawn into SVG as in [`drawn_at`], its text.
fn svg_at(data: &ChartData, size: (u32, u32, f64)) -> String {
    drawn_with_svg(data, size).1
}

/// The SVG colour of the paper's curve drawn faint (light palette).
fn faint_paper_colour() -> String {
    let pal = Palette::new(false);
    let c = validity::dimmed(pal.paper, pal.background);
    format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
}

/// The paper's formula far outside its validity (eta >= 1, the paper assumes eta < 1):
/// for mu = 1 s/m at eta = 1 its eta² w* dips to about -177 mm/s near 20 Hz and the loaded
/// linearisation reaches about ±28 mm/s while the full model stays within a few mm/s (the
/// CLI's `curve --mu 1 --eta 1`). Both are drawn faint everywhere, the scale follows the
/// full model (with its hopping points) and the notes say why and how far they reach. At
/// the paper's own small amplitude (the prototype at eta 0.1, in contact at every
/// frequency: the CLI's `curve --eta 0.1`) nothing is faint, the scale holds the paper's
/// curve whole and no note is added.
#[test]
fn a_curve_far_outside_its_validity_is_faint_clipped_and_said() {
    let data = session("mu=1&eta=1&f=20").chart_data();
    let d = drawn_at(&data, SIZES[0]);
    let (y_min, y_max) = (d.geometry.y_min, d.geometry.y_max);
    let (paper_lo, _) = extent(&data.paper);
    let (loaded_lo, loaded_hi) = extent(&data.loaded);
    assert!(paper_lo < -100.0, "the paper's dip: {paper_lo} mm/s");
    assert!(
        loaded_hi - loaded_lo > 40.0,
        "loaded {loaded_lo}..{loaded_hi}"
    );
    let full: Vec<f64> = (data.full.iter())
        .filter_map(|(_, s)| match s {
            FullSample::Value(v) => Some(*v),
            _ => None,
        })
        .chain(data.hopping.iter().map(|h| h.value))
        .collect();
    assert!(!full.is_empty());
    let (lo, hi) = full
        .iter()
        .fold((0.0_f64, 0.0_f64), |(a, b), v| (a.min(*v), b.max(*v)));
    assert!(
        y_min <= lo && hi <= y_max,
        "full {lo}..{hi} on the scale {y_min}..{y_max}"
    );
    assert!(
        y_max - y_min < 0.5 * (loaded_hi - loaded_lo),
        "the scale {y_min}..{y_max} follows the loaded linearisation {loaded_lo}..{loaded_hi}"
    );
    let invalid = outside_validity(&data);
    assert!(validity::runs(&data.paper, &invalid)
        .iter()
        .all(|(valid, _)| !valid));
    assert!(
        d.notes.iter().any(|n| n.contains("drawn faint everywhere")
            && n.contains("the scale follows the full model")
            && n.contains("leave the scale")),
        "{:?}",
        d.notes
    );
    assert!(svg_at(&data, SIZES[0]).contains(&faint_paper_colour()));
    let data = session("f=21&eta=0.1").chart_data();
    let d = drawn_at(&data, SIZES[0]);
    let (paper_lo, paper_hi) = extent(&data.paper);
    assert!(d.geometry.y_min <= paper_lo && paper_hi <= d.geometry.y_max);
    assert!(outside_validity(&data).is_empty());
    assert!(
        !d.notes
            .iter()
            .any(|n| n.contains("the scale") || n.contains("faint")),
        "{:?}",
        d.notes
    );
    assert!(!svg_at(&data, SIZES[0]).contains(&faint_paper_colour()));
}

/// Below eta = 1 the small-shaking curves are faint only where the full model loses
/// contact: the prototype at eta 0.5 loses it over part of 1-60 Hz (the CLI's `curve
/// --eta 0.5`: 10 of 64 points contact_lost), and exactly the paper's grid points inside
/// those spans are faint; the note names them.
#[test]
fn below_eta_one_the_curves_are_faint_only_where_contact_is_lost() {
    let data = session("eta=0.5&f=10").chart_data();
    assert!(data.strong_shaking.is_empty());
    let lost = bristlebot::draw::lost_spans(&data.full);
    assert!(
        !lost.is_empty(),
        "the prototype at eta 0.5 loses contact somewhere"
    );
    let invalid = outside_validity(&data);
    for &(f, v) in data.paper.iter().filter(|p| p.1.is_finite()) {
        let in_lost = lost.iter().any(|&(a, b)| f >= a && f <= b);
        assert_eq!(validity::inside(&invalid, f), in_lost, "{f} Hz, {v}");
    }
    let runs = validity::runs(&data.paper, &invalid);
    assert!(runs.iter().any(|r| r.0) && runs.iter().any(|r| !r.0));
    let d = drawn_at(&data, SIZES[0]);
    assert!(
        d.notes
            .iter()
            .any(|n| n.contains("drawn faint where the bot leaves the ground")),
        "{:?}",
        d.notes
    );
    assert!(svg_at(&data, SIZES[0]).contains(&faint_paper_colour()));
}

/// The contact-lost shading while the hopping pass refines: with motions known at only some
/// of the lost points the whole lost span stays shaded (no stripes at the points not
/// reached yet); once every lost point has its hybrid answer, the shading stays only where
/// there is no motion. The hopping samples are set here by hand (every lost point moving),
/// the full curve is the prototype's at eta = 1 with mu = 1 s/m (contact lost over most of
/// 1-22 Hz, `curve --mu 1 --eta 1`).
#[test]
fn the_lost_shading_is_whole_until_the_hopping_pass_is_done() {
    use bristlebot::draw::hopping::HoppingSample;
    use bristlebot::draw::{lost_spans, shaded_lost_spans, FullSample};
    use bristlebot::orbit::hybrid::Regime;
    let mut data = session("mu=1&eta=1&f=20").chart_data();
    let lost: Vec<f64> = (data.full.iter())
        .filter(|(_, s)| *s == FullSample::ContactLost)
        .map(|(x, _)| *x)
        .collect();
    assert!(lost.len() > 20, "{} lost points", lost.len());
    let moving = |x: f64| HoppingSample {
        x,
        value: -0.01,
        std_error: None,
        regime: Some(Regime::Hopping),
        period_multiple: Some(1),
    };
    data.hopping = lost.iter().step_by(4).map(|&x| moving(x)).collect();
    assert_eq!(
        shaded_lost_spans(&data),
        lost_spans(&data.full),
        "refining: all shaded"
    );
    data.hopping = lost.iter().map(|&x| moving(x)).collect();
    assert!(
        shaded_lost_spans(&data).is_empty(),
        "every lost point moves: nothing shaded"
    );
    data.hopping[0].regime = None;
    data.hopping[0].value = f64::NAN;
    assert_eq!(
        shaded_lost_spans(&data).len(),
        1,
        "one point without motion, one span"
    );
}

/// While the retry pass runs, the points it will solve again are drawn through: no "not
/// converged" mark or legend entry, one note with their number. Where no retry pass runs
/// they are marked and explained, and more than four ranges of them are summed up in one
/// phrase instead of a list (the note stays short).
#[test]
fn points_to_be_solved_again_are_drawn_through_with_one_note() {
    use bristlebot::draw::velocity::FullSample;
    let mut data = session("f=21&eta=0.1").chart_data();
    let n = data.full.len();
    for i in (10..n - 10).step_by(20) {
        data.full[i].1 = FullSample::Pending;
    }
    let pending = data
        .full
        .iter()
        .filter(|s| s.1 == FullSample::Pending)
        .count();
    assert!(pending > 4, "{pending}");
    let d = drawn_at(&data, SIZES[0]);
    let texts: Vec<&str> = d.labels.iter().map(|l| l.text.as_str()).collect();
    assert!(
        !texts.iter().any(|t| t.contains("not converged")),
        "{texts:?}"
    );
    let note = format!("Solving the full model again at {pending} of {n} frequencies");
    assert!(
        d.notes.iter().any(|s| s.starts_with(&note)),
        "{:?}",
        d.notes
    );
    assert!(!d.notes.iter().any(|s| s.contains("did not converge at")));

    data.mark_pending_not_converged();
    let d = drawn_at(&data, SIZES[0]);
    let texts: Vec<&str> = d.labels.iter().map(|l| l.text.as_str()).collect();
    assert!(
        texts.iter().any(|t| t.contains("not converged")),
        "{texts:?}"
    );
    let summed =
        format!("did not converge at {pending} of {n} frequencies ({pending} ranges between");
    assert!(d.notes.iter().any(|s| s.contains(&summed)), "{:?}", d.notes);
}
