//! The page's orbit family around folds (`jobs::branches`): the fold windows
//! found from the sweep, the branches followed across them with their stability,
//! the orbits at the current frequency against `report::orbits::all_orbits`, the current
//! point continued from the previous setting (hysteresis), and the cost.

use bristlebot::explorer::query::parse_query;
use bristlebot::explorer::Session;
use bristlebot::jobs::branches::{branches_at, coexistence, fold_windows, point_from, Branches};
use bristlebot::model::params::Drive;
use bristlebot::orbit::collocation::PeriodicOrbit;
use bristlebot::report::orbits::all_orbits;
use bristlebot::report::point::BotSummary;
use bristlebot::report::Units;
use std::time::Instant;

/// The soft weakly damped bot of tests/folds.rs (k 1.5 mN·m, mu 0.5, eta 0.02) at `f`, the chart
/// zoomed on its band.
fn soft(f: f64) -> String {
    format!("k=1.5&mu=0.5&eta=0.02&f={f}&fmin=6&fmax=10")
}

fn complete(query: &str) -> Session {
    let (settings, warnings) = parse_query(query);
    assert!(warnings.is_empty(), "{query}: {warnings:?}");
    let mut s = Session::new(settings).expect("valid settings");
    while s.advance() {}
    s
}

/// The branches of the session's bot over its chart, from its complete curve's windows,
/// and how long they took (s).
fn branches_of(s: &Session) -> (Branches, f64) {
    let windows = fold_windows(&s.full_curve().samples(Units::Normalised));
    let drive = Drive {
        freq_hz: s.settings().freq_hz(),
        amplitude: s.settings().amplitude(),
    };
    let range = (s.settings().f_min_hz, s.settings().f_max_hz);
    let start = Instant::now();
    let b = branches_at(s.bot(), &drive, range, &windows).expect("valid bot");
    (b, start.elapsed().as_secs_f64())
}

/// The cost of `b`, computed in `seconds`, in one line.
fn cost(b: &Branches, seconds: f64) -> String {
    format!(
        "{} window(s) {:?}, {} continuations, {} points, {:.1} ms",
        b.windows.len(),
        b.windows,
        b.continuations,
        b.points,
        seconds * 1e3
    )
}

/// The soft bot: one window around its band; the slow branch's fold at 7.5937 Hz (to the
/// tolerance of tests/folds.rs); unstable orbits between stable ones; at 7.65 Hz the same
/// three orbits as `all_orbits` (mean_w to 1e-6, the same stable/unstable labels), two of
/// them stable.
#[test]
fn soft_bot_fold_and_orbits_at_7_65_hz_match_all_orbits() {
    let s = complete(&soft(7.65));
    let (b, seconds) = branches_of(&s);
    println!("soft bot: {}; folds {}", cost(&b, seconds), b.folds_text());
    assert!(!b.windows.is_empty(), "no window for the soft bot");
    let fold = b
        .folds
        .iter()
        .find(|f| (7.58..7.61).contains(&f.f_hz))
        .unwrap_or_else(|| panic!("no fold near 7.594 Hz: {}", b.folds_text()));
    assert!((fold.f_hz - 7.5937).abs() < 0.015, "{fold:?}");
    assert!(b.runs.iter().any(|r| !r.stable) && b.runs.iter().any(|r| r.stable));
    let drive = Drive {
        freq_hz: 7.65,
        amplitude: s.settings().amplitude(),
    };
    let all = all_orbits(s.bot(), &drive, None).expect("valid bot");
    let labels = |stable: Vec<bool>| stable;
    assert_eq!(
        labels(b.at_f.iter().map(|o| o.stable).collect()),
        labels(all.orbits.iter().map(|o| o.stable).collect()),
        "{:?} vs {:?}",
        b.at_f,
        all.orbits
    );
    for (a, o) in b.at_f.iter().zip(&all.orbits) {
        assert!(
            (a.mean_w - o.mean_w).abs() < 1e-6 * o.mean_w.abs(),
            "{a:?} vs {o:?}"
        );
    }
    assert_eq!(b.stable_at_f().count(), 2);
    let c = coexistence(Some(&b), s.bot(), 7.65, None, false, false);
    assert_eq!(c.count, Some(2));
    assert!(
        c.text
            .starts_with("two stable motions coexist here: 0.192 mm/s and 1.29 mm/s"),
        "{}",
        c.text
    );
    // The overlay: a jump from the fold up to the fast branch.
    let overlay = b.overlay(s.bot(), Units::MmPerS);
    let jump = overlay
        .jumps
        .iter()
        .find(|j| (j.f_hz - fold.f_hz).abs() < 1e-9)
        .expect("a jump at the fold");
    assert!(jump.to.is_some_and(|to| to > jump.from), "{jump:?}");
}

/// The paper's prototype (the page's default) over the default chart: no window, so no
/// continuation and no fold, for nothing; the figure is printed.
#[test]
fn default_bot_has_no_folds_and_costs_nothing() {
    for q in [
        "",
        "f=21&eta=0.1",
        "f=12&eta=0.4",
        "k=40&f=50&eta=0.1&fmax=120",
    ] {
        let s = complete(q);
        let (b, seconds) = branches_of(&s);
        println!("{q:?}: {}", cost(&b, seconds));
        assert!(b.folds.is_empty(), "{q}: {}", b.folds_text());
        assert!(
            b.at_f.is_empty() || b.stable_at_f().count() == 1,
            "{q}: {:?}",
            b.at_f
        );
        let c = coexistence(
            Some(&b),
            s.bot(),
            s.settings().freq_hz(),
            s.orbit().map(|o| o.mean_w),
            false,
            false,
        );
        assert!(c.text.is_empty() && c.count.unwrap_or(0) <= 1, "{q}: {c:?}");
    }
    let s = complete("");
    let (b, _) = branches_of(&s);
    assert_eq!((b.windows.len(), b.continuations), (0, 0));
    // The current point continued from the previous f costs a second, well-guessed solve.
    let bot = *s.bot();
    let summary = BotSummary::new(&bot).expect("valid bot");
    let drive = |f: f64| Drive {
        freq_hz: f,
        amplitude: s.settings().amplitude(),
    };
    let (_, previous, _) = point_from(&bot, &summary, &drive(7.0), None).expect("valid");
    let previous = previous.expect("an orbit in contact at 7 Hz");
    let time = |prev: Option<(&PeriodicOrbit, f64)>| {
        let start = Instant::now();
        for _ in 0..20 {
            let (p, _, _) = point_from(&bot, &summary, &drive(7.1), prev).expect("valid");
            assert!(p.full.mean_w.is_some());
        }
        start.elapsed().as_secs_f64() / 20.0 * 1e3
    };
    let (fresh, continued) = (time(None), time(Some((&previous, 7.0))));
    println!("default bot, f 7 -> 7.1 Hz: point {fresh:.2} ms fresh, {continued:.2} ms with the continued orbit");
    let (a, _, c) = point_from(&bot, &summary, &drive(7.1), Some((&previous, 7.0))).expect("valid");
    let (b, _, _) = point_from(&bot, &summary, &drive(7.1), None).expect("valid");
    assert!(c, "the continued orbit is the same one");
    assert_eq!(a.full.mean_w, b.full.mean_w, "number for number");
}

/// Moving f up across the band in small steps keeps the bot on the fast branch (the one
/// continued from below the fold), moving it down keeps it on the slow one: at 7.65 Hz the
/// two sweeps show different orbits, each one of the two stable orbits of `all_orbits`.
#[test]
fn sweeping_f_up_then_down_shows_hysteresis() {
    let mut s = complete(&soft(7.4));
    let (settings, _) = parse_query(&soft(7.4));
    let mut at_765 = Vec::new();
    let up: Vec<f64> = (0..=10).map(|i| 7.4 + 0.05 * i as f64).collect();
    let down: Vec<f64> = up.iter().rev().copied().collect();
    for path in [&up, &down] {
        for &f in path.iter() {
            let mut t = settings.clone();
            t.set(bristlebot::model::registry::SettingKey::Frequency, f);
            s.change(t).expect("valid");
            if (f - 7.65).abs() < 1e-9 {
                let w = s
                    .orbit()
                    .map(|o| o.mean_w)
                    .expect("an orbit in contact at 7.65 Hz");
                at_765.push((w, s.orbit_continued()));
            }
        }
    }
    let drive = Drive {
        freq_hz: 7.65,
        amplitude: s.settings().amplitude(),
    };
    let all = all_orbits(s.bot(), &drive, None).expect("valid bot");
    let stable: Vec<f64> = all
        .orbits
        .iter()
        .filter(|o| o.stable)
        .map(|o| o.mean_w)
        .collect();
    assert_eq!(stable.len(), 2);
    assert_eq!(at_765.len(), 2, "{at_765:?}");
    let close = |a: f64, b: f64| (a - b).abs() < 1e-6 * b.abs();
    assert!(
        close(at_765[0].0, stable[1]),
        "up: fast expected, {at_765:?} {stable:?}"
    );
    assert!(
        close(at_765[1].0, stable[0]),
        "down: slow expected, {at_765:?} {stable:?}"
    );
    assert!(at_765[0].1, "the fast orbit was continued");
}
