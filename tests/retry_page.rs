//! The page's full curve without missed orbits: the sweep workers' retry pass (each share,
//! after its contact points, solves the points it left not converged again as the CLI's
//! `point` solves them: the reference effort, then `complete_regime`'s fallbacks) ends
//! with the CLI's status and `<w>` at every one of them (docs/MODEL.md, "The page's retry
//! pass").

use bristlebot::explorer::full_curve::retry::RETRY_STRIDE;
use bristlebot::explorer::{FullCurve, FullCurveKey, FullPointRecord, Settings, SweepShare};
use bristlebot::model::params::Drive;
use bristlebot::model::registry::SettingKey;
use bristlebot::report::hopping::complete_regime;
use bristlebot::report::point::{evaluate_point, FullStatus, PointReport};
use std::time::Instant;

/// Agreement of a retried point's `<w>` with the CLI's, relative to max(|`<w>`|, 1e-3):
/// the worker runs the very code the CLI runs (`evaluate_point` from no guess, then
/// `complete_regime` from no previous motion) on the same bot and drive, and the record
/// carries the numbers as f64, so natively they are equal bit for bit; 1e-12 leaves room
/// only for a different floating-point evaluation order in another build, far below any
/// solver tolerance (Newton converges to residuals of about 1e-10).
const SAME_CODE_PATH: f64 = 1e-12;

/// The bot whose interactive sweep misses most orbits above about 14 Hz (found in a random
/// sample; the e2e tests' not-converged case): the CLI's `curve` solves them all.
fn known_bot() -> Settings {
    let mut s = Settings::default();
    for (key, value) in [
        (SettingKey::Stiffness, 41.49),
        (SettingKey::Angle, 21.9),
        (SettingKey::Mass, 18.8),
        (SettingKey::Length, 8.2),
        (SettingKey::Friction, 30.84),
        (SettingKey::Eta, 0.97),
        (SettingKey::Frequency, 45.46),
    ] {
        s.set(key, value);
    }
    s
}

/// The CLI's `point` at `f_hz`: `evaluate_point` then `complete_regime` (src/bin).
fn cli_point(key: &FullCurveKey, f_hz: f64) -> PointReport {
    let drive = Drive {
        freq_hz: f_hz,
        amplitude: key.amplitude,
    };
    let (mut report, _) = evaluate_point(&key.bot, &drive, None).unwrap();
    complete_regime(&mut report, &key.bot, None);
    report
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= SAME_CODE_PATH * a.abs().max(1e-3)
}

#[test]
fn the_retry_pass_leaves_no_point_not_converged_where_the_cli_has_a_number() {
    let s = known_bot();
    let key = FullCurveKey::of(&s, &s.validate().unwrap());
    let f = key.frequencies(bristlebot::explorer::FULL_CURVE_POINTS);
    let indices: Vec<usize> = (0..f.len())
        .filter(|&i| f[i] >= 14.0 && f[i] <= 60.0)
        .step_by(10)
        .collect();
    assert!(indices.len() >= 18, "{}", indices.len());
    let mut share = SweepShare::new(&key, &indices).unwrap().with_retry_pass();
    let started = Instant::now();
    let mut records: Vec<FullPointRecord> = Vec::new();
    while !share.contact_pass_done() {
        records.extend(share.solve_next());
    }
    let contact_s = started.elapsed().as_secs_f64();
    let missed: Vec<usize> = (records.iter())
        .filter(|r| r.status == FullStatus::NotConverged)
        .map(|r| r.index)
        .collect();
    // The case is real: the interactive pass misses orbits here, and a retry pass follows.
    assert!(missed.len() >= RETRY_STRIDE, "{missed:?}");
    assert!(share.retry_pass_ahead() && share.slow_pass_ahead());
    let mut curve = FullCurve::new(key).unwrap();
    let numbers: Vec<f64> = records.iter().flat_map(|r| r.to_numbers()).collect();
    assert_eq!(curve.push(&numbers), Ok(indices.len()));
    assert_eq!(curve.retry_progress(), (0, missed.len(), missed.len()));
    // The retry pass: one record per missed point, every RETRY_STRIDE-th first.
    let mut retried = Vec::new();
    while share.retry_pass_ahead() {
        let r = share.solve_next().unwrap();
        assert_eq!(
            curve.push(&r.to_numbers()),
            Ok(0),
            "a retry record is not a new point"
        );
        retried.push(r);
    }
    let retry_s = started.elapsed().as_secs_f64() - contact_s;
    eprintln!(
        "{} points: contact pass {contact_s:.2} s, retry of {} points {retry_s:.2} s",
        indices.len(),
        missed.len()
    );
    let order: Vec<usize> = retried.iter().map(|r| r.index).collect();
    let coarse = missed.len().div_ceil(RETRY_STRIDE);
    let expected: Vec<usize> = (missed.iter().step_by(RETRY_STRIDE))
        .chain(
            missed
                .iter()
                .enumerate()
                .filter(|(k, _)| k % RETRY_STRIDE != 0)
                .map(|(_, i)| i),
        )
        .copied()
        .collect();
    assert_eq!(order, expected, "{coarse} coarse points first");
    assert_eq!(curve.retry_progress().0, missed.len());
    // The hopping pass follows for the contact-lost points of the contact pass only: a
    // retried point that loses contact carries its hopping part already.
    while share.solve_next().is_some() {}
    assert_eq!(share.remaining(), 0);
    for (&i, &f_hz) in indices.iter().zip(indices.iter().map(|&i| &f[i])) {
        let page = curve.reports().find(|r| r.f_hz == f_hz).unwrap();
        if !missed.contains(&i) {
            continue;
        }
        let cli = cli_point(&key, f_hz);
        assert_eq!(page.full.status, cli.full.status, "{f_hz} Hz");
        assert!(
            page.full.status != FullStatus::NotConverged,
            "{f_hz} Hz: the CLI leaves it not converged too"
        );
        match (page.full.mean_w, cli.full.mean_w) {
            (Some(a), Some(b)) => assert!(close(a, b), "{f_hz} Hz: page {a}, CLI {b}"),
            (a, b) => assert_eq!(a, b, "{f_hz} Hz"),
        }
        let (h, c) = (&page.full.hybrid, &cli.full.hybrid);
        assert_eq!(h.regime, c.regime, "{f_hz} Hz");
        match (h.regime_mean_w, c.regime_mean_w) {
            (Some(a), Some(b)) => assert!(close(a, b), "{f_hz} Hz: page {a}, CLI {b}"),
            (a, b) => assert_eq!(a, b, "{f_hz} Hz"),
        }
    }
    assert_eq!(curve.retry_progress(), (missed.len(), missed.len(), 0));
}

/// Without the retry pass asked for (the design worker's pinned curves), a share ends with
/// its contact pass and hopping pass, its not-converged points left as they are.
#[test]
fn a_share_retries_only_when_asked_to() {
    let s = known_bot();
    let key = FullCurveKey::of(&s, &s.validate().unwrap());
    let f = key.frequencies(bristlebot::explorer::FULL_CURVE_POINTS);
    let indices: Vec<usize> = (0..f.len()).filter(|&i| f[i] >= 30.0).step_by(40).collect();
    let mut share = SweepShare::new(&key, &indices).unwrap();
    let mut records = Vec::new();
    while let Some(r) = share.solve_next() {
        records.push(r);
    }
    assert!(!share.retry_pass_ahead());
    assert!(records.iter().any(|r| r.status == FullStatus::NotConverged));
    let mut seen = std::collections::HashSet::new();
    assert!(
        (records.iter()).all(|r| r.status == FullStatus::ContactLost || seen.insert(r.index)),
        "only a hopping record repeats a point"
    );
}

/// The current point that the page's interactive effort leaves not converged: the
/// read-outs say it is being solved again, and the worker's answer (through JSON, as it
/// crosses) gives the session the CLI's `point` there, its status, messages and `<w>`,
/// with the orbit for the bot and the time series where collocation finds it in contact;
/// an answer for another setting is refused.
#[test]
fn the_current_point_not_converged_is_solved_again_as_the_cli_point() {
    use bristlebot::explorer::current_retry::current_retry_for;
    use bristlebot::explorer::readouts::SOLVING_AGAIN;
    use bristlebot::explorer::Session;
    for f_hz in [45.46, 14.9] {
        let mut s = known_bot();
        s.set(SettingKey::Frequency, f_hz);
        let mut session = Session::new(s.clone()).unwrap();
        assert!(
            session.retry_pending(),
            "{f_hz} Hz: not converged at the page's effort"
        );
        let shown = &session.readouts().shown;
        let text = |id: &str| shown.iter().find(|r| r.id == id).map(|r| r.text.clone());
        assert_eq!(text("mean-velocity").as_deref(), Some(SOLVING_AGAIN));
        assert_eq!(text("direction").as_deref(), Some(SOLVING_AGAIN));
        let found = current_retry_for(&s).unwrap();
        let json = serde_json::to_string(&found).unwrap();
        let back = serde_json::from_str(&json).unwrap();
        // An answer for an older setting is not taken.
        let mut other = found.clone();
        other.f_hz += 0.01;
        assert!(!session.apply_retry(&other));
        assert!(session.apply_retry(&back));
        assert!(!session.retry_pending());
        assert!(!session.apply_retry(&back), "taken once");
        let key = FullCurveKey::of(&s, &s.validate().unwrap());
        let cli = cli_point(&key, f_hz);
        let page = &session.readouts().point.full;
        assert_eq!(page.status, cli.full.status, "{f_hz} Hz");
        assert_eq!(page.message, cli.full.message, "{f_hz} Hz");
        assert_eq!(page.hybrid.regime, cli.full.hybrid.regime, "{f_hz} Hz");
        assert_eq!(
            page.hybrid.regime_message, cli.full.hybrid.regime_message,
            "{f_hz} Hz"
        );
        match (page.mean_w, cli.full.mean_w) {
            (Some(a), Some(b)) => assert!(close(a, b), "{f_hz} Hz: page {a}, CLI {b}"),
            (a, b) => assert_eq!(a, b, "{f_hz} Hz"),
        }
        let in_contact = cli.full.status == FullStatus::Ok && cli.full.harmonics > 0;
        assert_eq!(session.orbit().is_some(), in_contact, "{f_hz} Hz");
        if in_contact {
            let ts = session.time_series().unwrap();
            assert!((ts.mean_velocity_mm_s - cli.full.mean_velocity_mm_s.unwrap()).abs() <= 1e-9);
        }
        let shown = &session.readouts().shown;
        assert!(
            shown.iter().all(|r| r.text != SOLVING_AGAIN),
            "{f_hz} Hz: {:?}",
            session.readouts().sentence
        );
    }
}

/// The curve's revision: 0 while retry records are still to come, then the number of
/// retried points whose status or `<w>` changed (a retry that repeats the contact pass's
/// answer changes nothing).
#[test]
fn the_revision_counts_the_retried_points_that_changed_once_the_pass_is_over() {
    let s = known_bot();
    let key = FullCurveKey::of(&s, &s.validate().unwrap());
    let f = key.frequencies(bristlebot::explorer::FULL_CURVE_POINTS);
    let record = |index: usize, status: FullStatus, mean_w: Option<f64>| {
        FullPointRecord {
            curve_id: key.id(),
            index,
            f_hz: f[index],
            status,
            mean_w,
            n_min: None,
            residual: None,
            iterations: 1,
            harmonics: 8,
            n_min_method: None,
            hopping: None,
        }
        .to_numbers()
    };
    let mut curve = FullCurve::new(key).unwrap();
    for i in 0..f.len() {
        let status = if i < 3 {
            FullStatus::NotConverged
        } else {
            FullStatus::Ok
        };
        let w = (status == FullStatus::Ok).then_some(0.1);
        curve.push(&record(i, status, w)).unwrap();
    }
    assert!(curve.is_complete());
    assert_eq!(curve.revision(), 0);
    curve.push(&record(0, FullStatus::Ok, Some(0.2))).unwrap();
    curve
        .push(&record(1, FullStatus::NotConverged, None))
        .unwrap();
    assert_eq!(curve.revision(), 0, "a retry is still to come");
    curve
        .push(&record(2, FullStatus::NotConverged, None))
        .unwrap();
    assert_eq!(curve.retry_progress(), (3, 3, 2));
    assert_eq!(curve.revision(), 1, "one retried point changed");
}

/// A retry-only share (the retries a worker that trapped left undone, given to its
/// replacement: [`SweepShare::redo`] with every point of the share and no hopping records)
/// solves each of its points once, as the CLI's `point`, with no contact or hopping pass.
#[test]
fn a_retry_only_share_retries_each_of_its_points_as_the_cli() {
    let s = known_bot();
    let key = FullCurveKey::of(&s, &s.validate().unwrap());
    let f = key.frequencies(bristlebot::explorer::FULL_CURVE_POINTS);
    let indices: Vec<usize> = (0..f.len()).filter(|&i| f[i] >= 20.0).step_by(60).collect();
    let mut share = SweepShare::new(&key, &indices).unwrap();
    share.redo(&indices, &[]).unwrap();
    assert!(share.contact_pass_done() && share.retry_pass_ahead());
    assert!(!share.hopping_pass_ahead());
    assert_eq!(share.remaining(), indices.len());
    let mut records = Vec::new();
    while let Some(r) = share.solve_next() {
        records.push(r);
    }
    let mut seen: Vec<usize> = records.iter().map(|r| r.index).collect();
    seen.sort_unstable();
    assert_eq!(seen, indices, "each point once");
    assert_eq!(share.remaining(), 0);
    for r in &records {
        let cli = cli_point(&key, f[r.index]);
        assert_eq!(r.status, cli.full.status, "{} Hz", f[r.index]);
        match (r.mean_w, cli.full.mean_w) {
            (Some(a), Some(b)) => assert!(close(a, b), "{} Hz: page {a}, CLI {b}", f[r.index]),
            (a, b) => assert_eq!(a, b),
        }
    }
}

/// LU work (factorisations of the largest grid's matrix) a solve of the page's current point
/// may spend past [`Effort::PAGE_POINT`]'s budget: the budget is checked between harmonic
/// levels and continuation steps, so one level's Newton can run past it (a few iterations
/// on the 48- or 64-harmonic grid, 0.006-0.016 each).
///
/// [`Effort::PAGE_POINT`]: bristlebot::orbit::collocation::Effort::PAGE_POINT
const ONE_LEVEL_PAST: f64 = 0.1;

/// The page's main-thread solve of the current point is bounded: where it does not
/// converge (the known bot at 40-46 Hz) it gives up within [`Effort::PAGE_POINT`]'s LU work
/// (and [`ONE_LEVEL_PAST`]), well below what the unbounded interactive effort spent there,
/// with the same answer (not converged: the worker solves it again); and the presets'
/// points and the e2e tests' costly ones, which converge (or lose contact) within the
/// budget, are the same number for number.
///
/// [`Effort::PAGE_POINT`]: bristlebot::orbit::collocation::Effort::PAGE_POINT
#[test]
fn the_main_thread_solve_of_the_current_point_gives_up_within_its_work_budget() {
    use bristlebot::explorer::query::parse_query;
    use bristlebot::jobs::branches::point_from_with;
    use bristlebot::orbit::collocation::{Effort, Workspaces};
    use bristlebot::report::point::BotSummary;
    let solve = |s: &Settings, effort: Effort| {
        let bot = s.validate().unwrap();
        let summary = BotSummary::new(&bot).unwrap();
        let drive = Drive {
            freq_hz: s.freq_hz(),
            amplitude: s.amplitude(),
        };
        let mut workspaces = Workspaces::new();
        let (point, _, _) =
            point_from_with(&mut workspaces, &bot, &summary, &drive, None, effort).unwrap();
        (point, workspaces.factorisation_work())
    };
    let budget = Effort::PAGE_POINT.max_work;
    let (mut most, mut most_unbounded) = (0.0_f64, 0.0_f64);
    for f_hz in [40.0, 41.0, 42.0, 43.0, 44.0, 45.0, 45.46, 46.0] {
        let mut s = known_bot();
        s.set(SettingKey::Frequency, f_hz);
        let (point, work) = solve(&s, Effort::PAGE_POINT);
        let (unbounded, work_unbounded) = solve(&s, Effort::INTERACTIVE_REFERENCE);
        assert_eq!(point.full.status, FullStatus::NotConverged, "{f_hz} Hz");
        assert_eq!(unbounded.full.status, FullStatus::NotConverged, "{f_hz} Hz");
        assert!(
            work <= budget + ONE_LEVEL_PAST,
            "{f_hz} Hz: {work} of LU work, budget {budget}"
        );
        println!("{f_hz} Hz: LU work {work:.4} (unbounded {work_unbounded:.4})");
        (most, most_unbounded) = (most.max(work), most_unbounded.max(work_unbounded));
    }
    assert!(
        most < 0.75 * most_unbounded,
        "the budget bounds the solve: at most {most} of LU work, {most_unbounded} without it"
    );
    // The presets, and the e2e tests' costliest points in contact or losing it.
    for query in [
        "f=7&eta=0.2",
        "f=21&eta=0.1",
        "f=21&eta=0.3",
        "f=12&eta=0.15",
        "f=12&eta=0.4",
        "k=40&f=50&eta=0.1&fmax=120",
        "f=13&eta=0.35",
        "f=12&A=0.4",
        "f=21&A=2",
        "mu=1&eta=1&f=20",
        "mu=50&eta=0.7",
    ] {
        let (s, _) = parse_query(query);
        let (point, work) = solve(&s, Effort::PAGE_POINT);
        let (unbounded, _) = solve(&s, Effort::INTERACTIVE_REFERENCE);
        assert_ne!(point.full.status, FullStatus::NotConverged, "{query}");
        assert_eq!(
            point, unbounded,
            "{query}: the same point within the budget"
        );
        assert!(work <= budget, "{query}: {work} of LU work");
    }
}

/// A setting whose quick solve on the main thread gives up within `Effort::PAGE_POINT`'s
/// budget where the CLI says contact lost (the bristles at 60°, 12 Hz, eta 0.15; found in a
/// scan of alpha 5-75° at 9-15 Hz, where alpha 58-64° at 12 Hz are such points, hopping):
/// the answer taken from the retry carries the hybrid model's motion, found again by the
/// page's hybrid search from the CLI's own state at tau = 0, so the bot is animated hopping
/// as at a point whose quick solve said contact lost at once, and its mean speed is the
/// CLI's regime mean.
#[test]
fn a_retried_point_that_loses_contact_is_animated_hopping() {
    use bristlebot::explorer::current_retry::current_retry_for;
    use bristlebot::explorer::Session;
    // Both are Newton-converged on the same stroboscopic map to |P(y) - y| <= 1e-10 (1 + |y|)
    // at the same RK4 resolution, the page's from the CLI's converged state
    // (tests/hopping_page.rs's SAME_MOTION, relative to max(|w|, 1e-3)).
    const SAME_MOTION: f64 = 1e-8;
    let mut s = Settings::default();
    for (key, value) in [
        (SettingKey::Angle, 60.0),
        (SettingKey::Frequency, 12.0),
        (SettingKey::Eta, 0.15),
    ] {
        s.set(key, value);
    }
    let mut session = Session::new(s.clone()).unwrap();
    assert!(
        session.retry_pending(),
        "given up within the main thread's budget"
    );
    assert!(session.motion().hybrid().is_none());
    let found = current_retry_for(&s).unwrap();
    let back = serde_json::from_str(&serde_json::to_string(&found).unwrap()).unwrap();
    assert!(session.apply_retry(&back));
    let key = FullCurveKey::of(&s, &s.validate().unwrap());
    let cli = cli_point(&key, 12.0);
    assert_eq!(cli.full.status, FullStatus::ContactLost);
    let page = &session.readouts().point.full;
    assert_eq!(page.status, cli.full.status);
    assert_eq!(page.hybrid.regime, cli.full.hybrid.regime);
    assert!(session.motion().hybrid().is_some(), "animated hopping");
    let (a, b) = (
        found.hybrid.as_ref().unwrap().mean_w,
        cli.full.hybrid.regime_mean_w.unwrap(),
    );
    assert!(
        (a - b).abs() <= SAME_MOTION * b.abs().max(1e-3),
        "{a} vs {b}"
    );
}
