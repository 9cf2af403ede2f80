//! The contact-limit curve by continuation in f (`ContactCurve`) against the bracketing
//! search at each frequency (`contact_limit`), the page's 30 frequencies over 1-60 Hz.
//!
//! The reference is `contact_limit(g, ETA_TOLERANCE)`: regula falsi on n_min(eta) with a
//! final bracket of relative width 1e-6, each n_min from the orbit solver (collocation at
//! the contact search's effort), a method independent of the continuation's Newton on the
//! orbit together with eta. The curve must agree to the display tolerance, 1e-3 relative,
//! and say "no limit" (contact holds up to eta = 5) exactly where the reference does.

use bristlebot::model::groups::Groups;
use bristlebot::orbit::collocation::periodic_orbit_allowing_contact_loss;
use bristlebot::orbit::contact_limit::{
    contact_limit, ContactCurve, CurveError, Method, DISPLAY_TOLERANCE, ETA_TOLERANCE,
};
use bristlebot::orbit::Effort;
use bristlebot::{BotParams, SolveError};

/// The page's contact-limit frequencies for the default chart range (1-60 Hz, 30 points).
fn page_frequencies() -> Vec<f64> {
    (0..30).map(|i| 1.0 + 59.0 * i as f64 / 29.0).collect()
}

fn bot(m_g: f64, l_mm: f64, mu: f64, k_mnm: f64, alpha_deg: f64, g: f64) -> BotParams {
    BotParams::from_ui(m_g, l_mm, mu, k_mnm, alpha_deg, g).unwrap()
}

/// Every point of the curve within [`DISPLAY_TOLERANCE`] of the bracketing search, the
/// same verdict where contact holds up to eta = 5, and at least `min_continued` of the
/// points found by continuation (so that the fallback alone cannot pass this test).
fn assert_curve_matches_reference(name: &str, bot: &BotParams, min_continued: usize) {
    let frequencies = page_frequencies();
    let curve: Vec<_> = ContactCurve::new(bot, frequencies.clone()).collect();
    assert_eq!(curve.len(), frequencies.len());
    let mut continued = 0;
    for (point, &f) in curve.iter().zip(&frequencies) {
        let point = point
            .as_ref()
            .unwrap_or_else(|e| panic!("{name} {f} Hz: {e}"));
        assert_eq!(point.f_hz, f);
        assert!(
            point.family_end.is_none(),
            "{name} {f} Hz: {:?}",
            point.family_end
        );
        if point.method == Method::Continuation {
            continued += 1;
        }
        let reference = contact_limit(&Groups::new(bot, f, 0.0), ETA_TOLERANCE).unwrap();
        assert_eq!(point.eta_linear, reference.eta_linear);
        match (point.eta_max, reference.eta_max) {
            (Some(eta), Some(want)) => assert!(
                (eta - want).abs() <= DISPLAY_TOLERANCE * want,
                "{name} {f} Hz: continuation {eta} vs bracketing {want}, {:?}",
                point.method
            ),
            (None, None) => {}
            (got, want) => panic!("{name} {f} Hz: continuation {got:?} vs bracketing {want:?}"),
        }
    }
    assert!(
        continued >= min_continued,
        "{name}: only {continued} of 30 points by continuation"
    );
}

/// The paper's prototype: the limit dips to 0.27 near the resonance (13 Hz) and rises past
/// eta = 5 from 39 Hz on, where contact holds over eta's whole range.
#[test]
fn prototype_curve_matches_the_bracketing_search() {
    assert_curve_matches_reference("prototype", &BotParams::default(), 25);
}

/// A stiff bot (k = 40 mN·m, eps = 0.012): resonance far above 60 Hz, eta_max falls
/// smoothly from 1 to 0.23.
#[test]
fn stiff_curve_matches_the_bracketing_search() {
    assert_curve_matches_reference("stiff", &bot(10.5, 8.0, 5.0, 40.0, 35.2, 9.81), 25);
}

/// A soft, weakly damped bot (k = 2 mN·m, mu = 0.5 s/m): a sharp resonance where eta_max
/// drops to 0.08 at 9 Hz and jumps back to 0.27 at 11 Hz.
#[test]
fn soft_weakly_damped_curve_matches_the_bracketing_search() {
    assert_curve_matches_reference(
        "soft weakly damped",
        &bot(10.5, 8.0, 0.5, 2.0, 35.2, 9.81),
        25,
    );
}

/// The limit is where n_min crosses zero, checked with the orbit solver (not the Newton
/// on the orbit together with eta): just below eta_max the orbit keeps contact, just above
/// it loses it, at each frequency of a short curve crossing the resonance.
#[test]
fn orbits_either_side_of_the_limit_keep_and_lose_contact() {
    const SIDE: f64 = 1e-3;
    let bot = BotParams::default();
    for point in ContactCurve::new(&bot, vec![10.0, 11.0, 12.0, 13.0, 14.0]) {
        let point = point.unwrap();
        let eta = point.eta_max.unwrap();
        let g = Groups::new(&bot, point.f_hz, 0.0);
        let n_min = |eta: f64| {
            periodic_orbit_allowing_contact_loss(&g.with_eta(eta), None, Effort::REFERENCE)
                .unwrap()
                .n_min
        };
        let (below, above) = (n_min(eta * (1.0 - SIDE)), n_min(eta * (1.0 + SIDE)));
        assert!(
            below > 0.0 && below < 0.01,
            "{} Hz below: {below}",
            point.f_hz
        );
        assert!(
            above < 0.0 && above > -0.01,
            "{} Hz above: {above}",
            point.f_hz
        );
    }
}

/// Frequencies far apart and out of order (each step a big jump, some across the
/// resonance or across eta = 5) still give the bracketing search's answers: a continuation
/// step that fails falls back on the search at that frequency.
#[test]
fn jumps_between_distant_frequencies_still_give_the_reference() {
    let bot = bot(10.5, 8.0, 0.5, 2.0, 35.2, 9.81);
    let frequencies = [1.0, 40.0, 9.0, 11.0, 25.0, 3.0];
    for (point, f) in ContactCurve::new(&bot, frequencies.to_vec()).zip(frequencies) {
        let point = point.unwrap();
        let reference = contact_limit(&Groups::new(&bot, f, 0.0), ETA_TOLERANCE).unwrap();
        match (point.eta_max, reference.eta_max) {
            (Some(eta), Some(want)) => assert!(
                (eta - want).abs() <= DISPLAY_TOLERANCE * want,
                "{f} Hz: {eta} vs {want}"
            ),
            (None, None) => {}
            (got, want) => panic!("{f} Hz: {got:?} vs {want:?}"),
        }
    }
}

/// A bot whose bristles collapse under its weight has no loaded equilibrium: every point
/// is an error naming its frequency and the cause, and the curve still ends.
#[test]
fn a_collapsing_bot_gives_an_error_at_every_frequency() {
    let collapsing = BotParams {
        mass_kg: 1.0,
        ..BotParams::default()
    };
    let points: Vec<_> = ContactCurve::new(&collapsing, vec![5.0, 20.0]).collect();
    assert_eq!(points.len(), 2);
    for (point, f) in points.into_iter().zip([5.0, 20.0]) {
        match point {
            Err(e @ CurveError::NotFound { f_hz, .. }) => {
                assert_eq!(f_hz, f);
                let CurveError::NotFound { cause, .. } = &e;
                assert!(
                    matches!(cause, SolveError::NoStartingGuess { .. }),
                    "{cause}"
                );
                assert!(e.to_string().contains(&format!("{f} Hz")), "{e}");
            }
            Ok(p) => panic!("{f} Hz: a limit for a collapsing bot: {p:?}"),
        }
    }
}

/// Each point of the curve names the boundary at its eta_max, as the page's panel draws
/// it: for the bot of `tests/edges.rs` (k 20 mN·m, alpha 16.7°, M 30 g, L 7 mm, mu 36.6)
/// over the page's 30 frequencies of a 5-25 Hz chart, the family ends where contact is
/// lost below about 8 Hz and at the singular force balance from 9 Hz on, each point with
/// the bracketing search's kind, and the kind's numeric code for the page (1 contact lost,
/// 4 force balance singular) reads back as the kind.
#[test]
fn each_point_names_the_boundary_that_ends_the_family() {
    use bristlebot::orbit::contact_limit::LimitKind;
    let bot = bot(30.0, 7.0, 36.6, 20.0, 16.7, 9.81);
    let frequencies: Vec<f64> = (0..30).map(|i| 5.0 + 20.0 * i as f64 / 29.0).collect();
    // The bracketing search at each frequency (independent of the continuation) on a
    // thread of its own, beside the continued curve.
    let references = std::thread::scope(|scope| {
        let searches = scope.spawn(|| {
            (frequencies.iter())
                .map(|&f| contact_limit(&Groups::new(&bot, f, 0.0), DISPLAY_TOLERANCE))
                .collect::<Vec<_>>()
        });
        let curve: Vec<_> = ContactCurve::new(&bot, frequencies.clone()).collect();
        (curve, searches.join())
    });
    let (curve, Ok(searches)) = references else {
        panic!("the bracketing searches panicked")
    };
    let mut kinds = Vec::new();
    for ((point, reference), &f) in curve.into_iter().zip(searches).zip(&frequencies) {
        let point = point.unwrap_or_else(|e| panic!("{f} Hz: {e}"));
        let kind = point
            .limit_kind
            .unwrap_or_else(|| panic!("{f} Hz: no kind"));
        assert!(point.eta_max.is_some(), "{f} Hz");
        let reference = reference.unwrap();
        assert_eq!(Some(kind), reference.limit_kind, "{f} Hz");
        assert_eq!(LimitKind::from_code(kind.code()), Some(kind));
        kinds.push((f, kind));
    }
    for (f, kind) in &kinds {
        if *f < 8.0 {
            assert_eq!(*kind, LimitKind::ContactLost, "{f} Hz");
        } else if *f > 9.0 {
            assert_eq!(*kind, LimitKind::ForceBalanceSingular, "{f} Hz");
        }
    }
    assert_eq!(LimitKind::from_code(0.0), None);
    assert_eq!(LimitKind::from_code(f64::NAN), None);
}

/// A hard bot, the default with mu = 50 s/m (the page's `?mu=50&eta=0.7`): from 5 Hz on
/// its family of orbits in contact ends at the singular force balance, and above 17 Hz the
/// orbits near that end are so sharp (100-256 harmonics) that the bracketing search spends
/// 10-300 factorisations of the largest Newton matrix per frequency (3-40 s natively;
/// 275 s for the whole curve before the budget). Each point of the curve spends at most
/// about `POINT_MAX_WORK` (`AFTER_GAP_MAX_WORK` right after a point over budget; a
/// solve's last level may overshoot it by a few factorisations): a point that needs more
/// is an error naming the budget, the frequency and the largest eta found in contact, and
/// every point with a value agrees with the CLI-grade bracketing search (`contact_limit`
/// at `ETA_TOLERANCE`, computed here beside the curve, for those points only: the
/// reference at the frequencies over budget costs 7-40 s each).
#[test]
fn a_hard_bot_curve_is_bounded_in_cost_and_its_values_match_the_reference() {
    use bristlebot::orbit::contact_limit::{AFTER_GAP_MAX_WORK, POINT_MAX_WORK};
    let bot = bot(10.5, 8.0, 50.0, 3.5, 35.2, 9.81);
    let frequencies = page_frequencies();
    let curve: Vec<_> = ContactCurve::new(&bot, frequencies.clone()).collect();
    assert_eq!(curve.len(), frequencies.len());
    let mut computed = Vec::new();
    let mut over_budget = Vec::new();
    let mut previous = f64::NAN;
    for (point, &f) in curve.iter().zip(&frequencies) {
        match point {
            Ok(p) => {
                assert_eq!(p.f_hz, f);
                computed.push((f, p.eta_max));
            }
            Err(e @ CurveError::NotFound { f_hz, cause }) => {
                assert_eq!(*f_hz, f);
                let SolveError::WorkBudgetExhausted {
                    work,
                    max_work,
                    eta_reached,
                    ..
                } = cause
                else {
                    panic!("{f} Hz: {e}")
                };
                // The full budget, or the smaller one right after a point over budget.
                let budget = if over_budget.last() == Some(&previous) {
                    AFTER_GAP_MAX_WORK
                } else {
                    POINT_MAX_WORK
                };
                assert_eq!(*max_work, budget, "{f} Hz");
                // A solve checks the budget between its levels: its last level may overshoot
                // it by a few factorisations (at most 6 seen).
                let overshoot = 0.5 * POINT_MAX_WORK;
                assert!(
                    *work <= budget + overshoot,
                    "{f} Hz: {work} spent of {budget}"
                );
                assert!(*eta_reached < 5.0, "{f} Hz: {eta_reached}");
                let message = e.to_string();
                assert!(message.contains(&format!("{f} Hz")), "{message}");
                assert!(message.contains("budget of LU work"), "{message}");
                over_budget.push(f);
            }
        }
        previous = f;
    }
    // The frequencies up to 17 Hz but 3 Hz, and 60 Hz (contact holds to eta = 5).
    assert!(computed.len() >= 9, "{computed:?}");
    assert!(over_budget.iter().all(|&f| f > 2.0), "{over_budget:?}");
    let search = |part: &[(f64, Option<f64>)]| {
        (part.iter())
            .map(|&(f, _)| contact_limit(&Groups::new(&bot, f, 0.0), ETA_TOLERANCE))
            .collect::<Vec<_>>()
    };
    let half = computed.len() / 2;
    let references = std::thread::scope(|scope| {
        let first = scope.spawn(|| search(&computed[..half]));
        let mut rest = search(&computed[half..]);
        let Ok(mut all) = first.join() else {
            panic!("the bracketing searches panicked")
        };
        all.append(&mut rest);
        all
    });
    for (&(f, eta), reference) in computed.iter().zip(references) {
        let want = reference.unwrap_or_else(|e| panic!("{f} Hz: {e}")).eta_max;
        match (eta, want) {
            (Some(eta), Some(want)) => assert!(
                (eta - want).abs() <= DISPLAY_TOLERANCE * want,
                "{f} Hz: curve {eta} vs bracketing {want}"
            ),
            (None, None) => {}
            (got, want) => panic!("{f} Hz: curve {got:?} vs bracketing {want:?}"),
        }
    }
}

/// The hard bot (the default with mu = 50 s/m) above 25 Hz: the collocation's bracketing
/// search ends where the orbit solver runs out of its 256 harmonics (eta 2.789 at
/// 29.48 Hz), which names no boundary, so the limit is searched by shooting above it.
/// At 29.48 Hz (one of the page's frequencies; 31.52 Hz, eta about 3.8, was checked the
/// same way) the limit is shooting's, at the singular force balance (eta about 3.59: at
/// 3.58 the margin is down to 0.0036 with n_min 0.023, an orbit RK4 shooting at 20 000,
/// 100 000 and 400 000 steps a period confirms to 1e-10 in `<w>`; the fixed-step
/// continuation stalled at 3.49), and is
/// checked independently by shooting either side of it: at eta_max (1 - 1e-3) the orbit
/// keeps contact (n_min > 0, margin > 0), at eta_max (1 + 1e-3) shooting's continuation
/// ends at the singular force balance. At 39.66 Hz shooting keeps contact up to eta = 5:
/// no limit (where the collocation alone said `contact_lost` at its harmonic end).
#[test]
fn a_hard_bot_limit_past_the_harmonics_is_found_by_shooting() {
    use bristlebot::orbit::contact_limit::{LimitKind, LimitMethod};
    use bristlebot::orbit::integrated::{contact_orbit_by_shooting, ContactOrbitError};
    const SIDE: f64 = 1e-3;
    let bot = bot(10.5, 8.0, 50.0, 3.5, 35.2, 9.81);
    // 29.48 Hz and 39.66 Hz (31.52 Hz, the same case as 29.48 Hz, is left out: each
    // CLI-grade search here takes 20-30 s of CPU, and the curve's test checks 25.41 Hz too).
    let frequencies = [14, 19].map(|i| page_frequencies()[i]);
    let search = |f: f64| contact_limit(&Groups::new(&bot, f, 0.0), ETA_TOLERANCE);
    let limits = std::thread::scope(|scope| {
        let threads = frequencies.map(|f| scope.spawn(move || search(f)));
        threads.map(|t| t.join().unwrap_or_else(|_| panic!("a search panicked")))
    });
    let [singular @ .., holds] = limits;
    for (limit, f) in singular.into_iter().zip(frequencies) {
        let limit = limit.unwrap_or_else(|e| panic!("{f} Hz: {e}"));
        assert_eq!(limit.method, LimitMethod::Shooting, "{f} Hz: {limit:?}");
        assert_eq!(
            limit.limit_kind,
            Some(LimitKind::ForceBalanceSingular),
            "{f} Hz: {limit:?}"
        );
        let eta = limit.eta_max.unwrap_or_else(|| panic!("{f} Hz: no limit"));
        // Above where the collocation ran out of harmonics (2.79 at 29.48 Hz).
        assert!(eta > 2.8 && eta < 5.0, "{f} Hz: {eta}");
        let g = Groups::new(&bot, f, 0.0);
        let below = contact_orbit_by_shooting(&g.with_eta(eta * (1.0 - SIDE)))
            .unwrap_or_else(|e| panic!("{f} Hz below {eta}: {e}"));
        assert!(
            below.orbit.n_min > 0.0 && below.margin > 0.0,
            "{f} Hz below {eta}: n_min {} margin {}",
            below.orbit.n_min,
            below.margin
        );
        let above = contact_orbit_by_shooting(&g.with_eta(eta * (1.0 + SIDE)));
        assert!(
            matches!(
                above,
                Err(ContactOrbitError::Solve(
                    SolveError::ForceBalanceSingular { .. }
                ))
            ),
            "{f} Hz above {eta}: {above:?}"
        );
    }
    let f = frequencies[1];
    let holds = holds.unwrap_or_else(|e| panic!("{f} Hz: {e}"));
    assert_eq!(holds.method, LimitMethod::Shooting, "{f} Hz: {holds:?}");
    assert_eq!((holds.eta_max, holds.limit_kind), (None, None), "{f} Hz");
    let top = contact_orbit_by_shooting(&Groups::new(&bot, f, 5.0))
        .unwrap_or_else(|e| panic!("{f} Hz at eta = 5: {e}"));
    assert!(top.orbit.n_min > 0.0 && top.margin > 0.0, "{f} Hz: {top:?}");
}

/// A search whose collocation and shooting both fail short of any boundary is an error
/// that says the limit is not resolved, carrying both etas and both reasons, never a
/// `contact_lost` limit.
#[test]
fn an_unresolved_limit_is_an_error_naming_both_failures() {
    use bristlebot::orbit::contact_limit::ContactLimitError;
    use bristlebot::orbit::integrated::ContactOrbitError;
    use bristlebot::orbit::shooting_limit::ShootingUnresolved;
    let stalled = SolveError::ContinuationStalled {
        eta_reached: 2.9,
        eta_target: 3.0,
        step: 1e-3,
        min_step: 1.0 / 64.0,
        iterations: 12,
        harmonics: 0,
    };
    let error = ContactLimitError::NotResolved {
        eta_in_contact: 2.7,
        eta_failed: 2.8,
        collocation: SolveError::HarmonicsExhausted {
            eta_reached: 2.7,
            eta_target: 2.8,
            harmonics: 256,
            iterations: 40,
        },
        shooting: Box::new(ShootingUnresolved::Failed {
            eta_in_contact: 2.9,
            eta_unresolved: 3.0,
            reason: ContactOrbitError::Solve(stalled),
            trials: 3,
        }),
    };
    let message = error.to_string();
    assert!(
        message.starts_with("contact limit not resolved"),
        "{message}"
    );
    for part in [
        "2.700000",
        "2.800000",
        "256 harmonics",
        "2.900000",
        "3.000000",
    ] {
        assert!(message.contains(part), "{part}: {message}");
    }
    assert!(!message.contains("contact lost"), "{message}");
    let spent = ShootingUnresolved::TrialsSpent {
        eta_in_contact: 4.5,
        trials: 40,
    }
    .to_string();
    assert!(
        spent.contains("not resolved above eta = 4.500000"),
        "{spent}"
    );
    assert!(spent.contains("40 shooting solves"), "{spent}");
}
