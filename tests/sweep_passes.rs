//! The full-model sweep's passes as state machines: every order of passes a worker's share
//! takes (`SweepShare`, `Pass`), with what it tells the page at each step, and every case a
//! record is for the page's curve (`FullCurve`, `Arrival`).

use bristlebot::explorer::full_curve::retry::{retried_point, RETRY_STRIDE};
use bristlebot::explorer::full_curve::{Arrival, Pass};
use bristlebot::explorer::hopping::{HoppingOutcome, HOPPING_STRIDE};
use bristlebot::explorer::{
    FullCurve, FullCurveError, FullCurveKey, FullPointRecord, Settings, SweepShare,
    FULL_CURVE_POINTS,
};
use bristlebot::model::registry::SettingKey;
use bristlebot::report::point::FullStatus;

/// `base` with `values` set.
fn with(base: Settings, values: &[(SettingKey, f64)]) -> Settings {
    let mut s = base;
    for &(key, value) in values {
        s.set(key, value);
    }
    s
}

/// The bot whose interactive sweep misses its orbits above about 14 Hz (tests/retry_page.rs):
/// a share there is all not converged, and no point loses contact.
fn not_converging_bot() -> Settings {
    with(
        Settings::default(),
        &[
            (SettingKey::Stiffness, 41.49),
            (SettingKey::Angle, 21.9),
            (SettingKey::Mass, 18.8),
            (SettingKey::Length, 8.2),
            (SettingKey::Friction, 30.84),
            (SettingKey::Eta, 0.97),
        ],
    )
}

/// The same bot driven harder (eta 2): contact lost below about 10 Hz, not converged
/// above about 15 Hz, so a share across both has every pass.
fn losing_and_not_converging_bot() -> Settings {
    with(not_converging_bot(), &[(SettingKey::Eta, 2.0)])
}

/// The bot that hops (tests/hopping_page.rs): contact lost at every point from 8 to 14 Hz.
fn hopping_bot() -> Settings {
    with(
        Settings::default(),
        &[(SettingKey::Friction, 1.0), (SettingKey::Eta, 1.0)],
    )
}

fn key_of(s: &Settings) -> FullCurveKey {
    FullCurveKey::of(s, &s.validate().unwrap())
}

/// The grid indices of every `step`-th grid frequency in `from`..=`to` Hz.
fn indices(key: &FullCurveKey, (from, to): (f64, f64), step: usize) -> Vec<usize> {
    let f = key.frequencies(FULL_CURVE_POINTS);
    (0..f.len())
        .filter(|&i| f[i] >= from && f[i] <= to)
        .step_by(step)
        .collect()
}

/// What the share tells the page after a step: (contact pass done, retry pass ahead,
/// hopping pass ahead, slow pass ahead, points left).
type Told = (bool, bool, bool, bool, usize);

fn told(share: &SweepShare) -> Told {
    (
        share.contact_pass_done(),
        share.retry_pass_ahead(),
        share.hopping_pass_ahead(),
        share.slow_pass_ahead(),
        share.remaining(),
    )
}

/// One record of a share with the pass it came from and what the share told after it.
struct Step {
    pass: &'static str,
    record: FullPointRecord,
    told: Told,
}

/// Every record of `share` to its end, each with its pass (the pass the share is in once
/// the record is out) and what the share told then; at the end the share is done and
/// stays done.
fn run(share: &mut SweepShare) -> Vec<Step> {
    let mut steps = Vec::new();
    while let Some(record) = share.solve_next() {
        steps.push(Step {
            pass: share.pass().name(),
            record,
            told: told(share),
        });
    }
    assert!(matches!(share.pass(), Pass::Done));
    assert_eq!(told(share), (true, false, false, false, 0));
    assert!(share.solve_next().is_none());
    steps
}

/// The passes in the order the records came from them, each once.
fn order(steps: &[Step]) -> Vec<&'static str> {
    let mut passes: Vec<&'static str> = steps.iter().map(|s| s.pass).collect();
    passes.dedup();
    passes
}

/// The records of `pass`.
fn of_pass<'a>(steps: &'a [Step], pass: &str) -> Vec<&'a FullPointRecord> {
    (steps.iter().filter(|s| s.pass == pass))
        .map(|s| &s.record)
        .collect()
}

/// The grid indices of `records`.
fn at(records: &[&FullPointRecord]) -> Vec<usize> {
    records.iter().map(|r| r.index).collect()
}

/// `points` (in share order) as a pass over them solves them: every `stride`-th first.
fn coarse_first(points: &[usize], stride: usize) -> Vec<usize> {
    let (coarse, rest): (Vec<_>, Vec<_>) =
        (points.iter().enumerate()).partition(|(k, _)| k % stride == 0);
    coarse.into_iter().chain(rest).map(|(_, &i)| i).collect()
}

/// A record's numbers as bits (a missing number is NaN), to compare records bit for bit.
fn bits(records: &[&FullPointRecord]) -> Vec<Vec<u64>> {
    (records.iter())
        .map(|r| r.to_numbers().iter().map(|v| v.to_bits()).collect())
        .collect()
}

/// The contact pass's records of a share with `indices`: each point once, in order, the
/// share telling at each step that the contact pass runs, and after the last one that it
/// is done and which slow passes follow.
fn check_contact_pass(steps: &[Step], indices: &[usize], retry: bool, hopping: bool) {
    let contact = of_pass(steps, "contact");
    assert_eq!(at(&contact), indices);
    for (k, step) in steps[..indices.len()].iter().enumerate() {
        let left = indices.len() - k - 1;
        let last = left == 0;
        let slow = last && (retry || hopping);
        assert_eq!(
            step.told,
            (last, last && retry, last && hopping, slow, left),
            "after contact point {k}"
        );
    }
}

/// The default bot at 5-40 Hz: every point in contact, so the retry pass, though asked
/// for, and the hopping pass have nothing to solve: contact only.
#[test]
fn a_share_in_contact_everywhere_has_the_contact_pass_only() {
    let key = key_of(&Settings::default());
    let indices = indices(&key, (5.0, 40.0), 20);
    let mut share = SweepShare::new(&key, &indices).unwrap().with_retry_pass();
    assert!(matches!(share.pass(), Pass::Contact { retry_after: true }));
    assert_eq!(told(&share), (false, false, false, false, indices.len()));
    let steps = run(&mut share);
    assert_eq!(order(&steps), ["contact"]);
    assert!(steps.iter().all(|s| s.record.status == FullStatus::Ok));
    check_contact_pass(&steps, &indices, false, false);
}

/// Not converged everywhere and never contact-lost: contact, then retry, each retried point
/// the CLI's `point` bit for bit, every RETRY_STRIDE-th first; without the retry pass
/// asked for, contact only.
#[test]
fn a_share_not_converged_has_contact_then_retry() {
    let key = key_of(&not_converging_bot());
    let indices = indices(&key, (14.0, 60.0), 40);
    assert!(indices.len() > RETRY_STRIDE, "{indices:?}");
    let mut share = SweepShare::new(&key, &indices).unwrap().with_retry_pass();
    let steps = run(&mut share);
    assert_eq!(order(&steps), ["contact", "retry"]);
    check_contact_pass(&steps, &indices, true, false);
    let contact = of_pass(&steps, "contact");
    assert!(contact.iter().all(|r| r.status == FullStatus::NotConverged));
    let retried = of_pass(&steps, "retry");
    assert_eq!(at(&retried), coarse_first(&indices, RETRY_STRIDE));
    let (grid, _) = key.grid(FULL_CURVE_POINTS);
    for (k, step) in steps[indices.len()..].iter().enumerate() {
        let r = &step.record;
        let cli = FullPointRecord::of(key.id(), r.index, &retried_point(&grid[r.index]).unwrap());
        assert_eq!(bits(&[r]), bits(&[&cli]), "{} Hz", r.f_hz);
        let left = indices.len() - k - 1;
        assert_eq!(step.told, (true, left > 0, false, left > 0, left));
    }
    // Not asked for: the contact pass is all.
    let mut without = SweepShare::new(&key, &indices).unwrap();
    let steps_without = run(&mut without);
    assert_eq!(order(&steps_without), ["contact"]);
    check_contact_pass(&steps_without, &indices, false, false);
    assert_eq!(bits(&of_pass(&steps_without, "contact")), bits(&contact));
}

/// Contact lost everywhere: contact, then hopping over every point, every
/// HOPPING_STRIDE-th first, each record repeating its point's with the hopping part; the
/// same with the retry pass asked for (nothing to retry).
#[test]
fn a_share_losing_contact_has_contact_then_hopping() {
    let key = key_of(&hopping_bot());
    let indices = indices(&key, (8.0, 14.0), 6);
    assert!(indices.len() > HOPPING_STRIDE, "{indices:?}");
    let mut runs = Vec::new();
    for retry in [false, true] {
        let mut share = SweepShare::new(&key, &indices).unwrap();
        if retry {
            share.enable_retry_pass();
        }
        let steps = run(&mut share);
        assert_eq!(order(&steps), ["contact", "hopping"]);
        check_contact_pass(&steps, &indices, false, true);
        let contact = of_pass(&steps, "contact");
        let hopping = of_pass(&steps, "hopping");
        assert!(contact
            .iter()
            .all(|r| r.status == FullStatus::ContactLost && r.hopping.is_none()));
        // One record per point in the pass's order, then the second records of the points
        // without motion tried again from a neighbour's motion (each now with a motion).
        let (first_records, retried) = hopping.split_at(indices.len());
        assert_eq!(at(first_records), coarse_first(&indices, HOPPING_STRIDE));
        for r in retried {
            assert!(
                matches!(r.hopping, Some(HoppingOutcome::Motion { .. })),
                "{} Hz",
                r.f_hz
            );
        }
        for r in &hopping {
            assert!(r.hopping.is_some(), "{} Hz", r.f_hz);
            let first = contact.iter().find(|c| c.index == r.index).unwrap();
            let without_hopping = FullPointRecord {
                hopping: None,
                ..**r
            };
            assert_eq!(bits(&[&without_hopping]), bits(&[first]));
        }
        for (k, step) in steps[indices.len()..].iter().enumerate() {
            let left = indices.len().saturating_sub(k + 1);
            assert_eq!(step.told, (true, false, left > 0, left > 0, left));
        }
        runs.push(bits(&steps.iter().map(|s| &s.record).collect::<Vec<_>>()));
    }
    assert_eq!(runs[0], runs[1], "the retry pass asked for changes nothing");
}

/// Both: contact, then retry over the not-converged points, then hopping over the
/// contact pass's contact-lost points (a retried point that loses contact carries its
/// hopping part already, and is not in the hopping pass).
#[test]
fn a_share_with_both_has_contact_retry_then_hopping() {
    let key = key_of(&losing_and_not_converging_bot());
    let indices: Vec<usize> = (20..=100).step_by(16).collect();
    let mut share = SweepShare::new(&key, &indices).unwrap().with_retry_pass();
    let steps = run(&mut share);
    assert_eq!(order(&steps), ["contact", "retry", "hopping"]);
    check_contact_pass(&steps, &indices, true, true);
    let contact = of_pass(&steps, "contact");
    let with_status = |status| {
        (contact.iter().filter(|r| r.status == status))
            .map(|r| r.index)
            .collect::<Vec<_>>()
    };
    let (missed, lost) = (
        with_status(FullStatus::NotConverged),
        with_status(FullStatus::ContactLost),
    );
    assert!(
        !missed.is_empty() && !lost.is_empty(),
        "{missed:?} {lost:?}"
    );
    assert_eq!(missed.len() + lost.len(), indices.len());
    assert_eq!(
        at(&of_pass(&steps, "retry")),
        coarse_first(&missed, RETRY_STRIDE)
    );
    assert_eq!(
        at(&of_pass(&steps, "hopping")),
        coarse_first(&lost, HOPPING_STRIDE)
    );
    // During the retry pass the hopping pass is ahead, and its points are counted.
    let retry_steps = steps.iter().filter(|s| s.pass == "retry");
    for (k, step) in retry_steps.enumerate() {
        let left = missed.len() - k - 1;
        assert_eq!(step.told, (true, left > 0, true, true, left + lost.len()));
    }
}

/// The redo of a worker that trapped in its retry pass, with its retries only: a share
/// of the same points made to `redo` them goes straight to the retry pass (its contact
/// pass counts as done), and gives the records the first share's retry pass gave, bit
/// for bit.
#[test]
fn a_redo_with_retries_only_has_the_retry_pass_only() {
    let key = key_of(&not_converging_bot());
    let indices = indices(&key, (14.0, 60.0), 40);
    let mut first = SweepShare::new(&key, &indices).unwrap().with_retry_pass();
    let first_steps = run(&mut first);
    let mut redo = SweepShare::new(&key, &indices).unwrap();
    redo.redo(&indices, &[]).unwrap();
    assert!(matches!(redo.pass(), Pass::Retry { .. }));
    assert_eq!(told(&redo), (true, true, false, true, indices.len()));
    let steps = run(&mut redo);
    assert_eq!(order(&steps), ["retry"]);
    assert_eq!(
        bits(&of_pass(&steps, "retry")),
        bits(&of_pass(&first_steps, "retry"))
    );
}

/// The redo of a worker that trapped in its hopping pass, with its hopping points only
/// (from the page's curve: the contact-lost points without a hopping record and their
/// records): retry (nothing to solve, passed through), then hopping, giving the first
/// share's hopping records bit for bit.
#[test]
fn a_redo_with_hopping_points_only_has_the_hopping_pass_only() {
    let key = key_of(&hopping_bot());
    let indices = indices(&key, (8.0, 14.0), 6);
    let mut first = SweepShare::new(&key, &indices).unwrap().with_retry_pass();
    let first_steps = run(&mut first);
    let mut curve = FullCurve::new(key).unwrap();
    for r in of_pass(&first_steps, "contact") {
        curve.push(&r.to_numbers()).unwrap();
    }
    assert_eq!(curve.retry_waiting(), Vec::<usize>::new());
    let waiting = curve.hopping_waiting();
    assert_eq!(waiting, indices);
    let mut redo = SweepShare::new(&key, &indices).unwrap();
    redo.enable_retry_pass();
    redo.redo(&curve.retry_waiting(), &curve.records_at(&waiting))
        .unwrap();
    assert_eq!(told(&redo), (true, false, true, true, indices.len()));
    let steps = run(&mut redo);
    assert_eq!(order(&steps), ["hopping"]);
    let hopping = of_pass(&steps, "hopping");
    assert_eq!(bits(&hopping), bits(&of_pass(&first_steps, "hopping")));
    for r in &hopping {
        curve.push(&r.to_numbers()).unwrap();
    }
    assert!(curve.hopping_waiting().is_empty());
}

/// A newer job is no transition of the old share: the worker drops it and starts a share
/// of the newer curve at its contact pass. Whatever the old share still sends is refused
/// by the newer curve whole (it belongs to another curve), and so is a redo of the newer
/// share with the old curve's records, which leaves that share as it was.
#[test]
fn a_newer_job_refuses_what_the_older_share_sends() {
    let old_key = key_of(&not_converging_bot());
    let new_key = key_of(&with(
        not_converging_bot(),
        &[(SettingKey::Stiffness, 40.0)],
    ));
    assert_ne!(old_key.id(), new_key.id());
    let indices = indices(&old_key, (14.0, 60.0), 40);
    let mut old = SweepShare::new(&old_key, &indices)
        .unwrap()
        .with_retry_pass();
    let mut old_records = Vec::new();
    while !old.contact_pass_done() {
        old_records.extend(old.solve_next());
    }
    assert!(old.slow_pass_ahead());
    old_records.extend(old.solve_next()); // one retry point, then the job is dropped
    assert_eq!(old.pass().name(), "retry");
    let mut newer = SweepShare::new(&new_key, &indices)
        .unwrap()
        .with_retry_pass();
    let mut curve = FullCurve::new(new_key).unwrap();
    let first = newer.solve_next().unwrap();
    assert_eq!(curve.push(&first.to_numbers()), Ok(1));
    for r in &old_records {
        assert!(matches!(
            curve.push(&r.to_numbers()),
            Err(FullCurveError::OtherCurve { .. })
        ));
    }
    assert_eq!(curve.progress().0, 1);
    assert_eq!(
        curve.retry_progress().1,
        usize::from(first.status == FullStatus::NotConverged)
    );
    let lost = FullPointRecord {
        status: FullStatus::ContactLost,
        mean_w: None,
        ..old_records[1]
    };
    assert!(newer.redo(&[], &lost.to_numbers()).is_err());
    assert!(matches!(newer.pass(), Pass::Contact { retry_after: true }));
    assert_eq!(newer.remaining(), indices.len() - 1);
}

/// Every case a record is for the page's curve, one after another at the same points:
/// new (in contact, not converged, contact-lost), the retry of a not-converged point
/// (whatever its status), the hopping part of a contact-lost point, and a repeat (the
/// same point again, or a hopping record of a point not contact-lost); a batch with a bad
/// record is refused whole.
#[test]
fn each_record_is_taken_as_what_it_is_for_its_point() {
    let key = key_of(&hopping_bot());
    let f = key.frequencies(FULL_CURVE_POINTS);
    let record =
        |index: usize, status: FullStatus, hopping: Option<HoppingOutcome>| FullPointRecord {
            curve_id: key.id(),
            index,
            f_hz: f[index],
            status,
            mean_w: (status == FullStatus::Ok).then_some(0.1 * index as f64),
            n_min: None,
            residual: None,
            iterations: 1,
            harmonics: 8,
            n_min_method: None,
            hopping,
        };
    let motion = HoppingOutcome::Motion {
        regime: bristlebot::orbit::hybrid::Regime::Hopping,
        mean_w: -0.02,
        mean_w_std_error: None,
        flight_fraction: 0.3,
        period_multiple: Some(1),
    };
    let (ok, missed, lost) = (1, 2, 3);
    let mut curve = FullCurve::new(key).unwrap();
    let push = |curve: &mut FullCurve, r: FullPointRecord, arrival: Arrival| {
        assert_eq!(curve.arrival(&r), Some(arrival), "{r:?}");
        curve.push(&r.to_numbers()).unwrap()
    };
    // New points.
    assert_eq!(
        push(&mut curve, record(ok, FullStatus::Ok, None), Arrival::New),
        1
    );
    assert_eq!(
        push(
            &mut curve,
            record(missed, FullStatus::NotConverged, None),
            Arrival::New
        ),
        1
    );
    assert_eq!(
        push(
            &mut curve,
            record(lost, FullStatus::ContactLost, None),
            Arrival::New
        ),
        1
    );
    assert_eq!(curve.retry_waiting(), [missed]);
    assert_eq!(curve.hopping_waiting(), [lost]);
    assert_eq!(curve.hopping_progress(), (0, 1));
    assert_eq!(curve.revision(), 0, "a retry is awaited");
    // Repeats: kept as they were.
    let again = FullPointRecord {
        mean_w: Some(0.5),
        ..record(ok, FullStatus::Ok, None)
    };
    assert_eq!(push(&mut curve, again, Arrival::Repeat), 0);
    assert_eq!(
        push(
            &mut curve,
            record(lost, FullStatus::ContactLost, None),
            Arrival::Repeat
        ),
        0
    );
    let at =
        |curve: &FullCurve, i: usize| curve.reports().find(|r| r.f_hz == f[i]).unwrap().clone();
    assert_eq!(at(&curve, ok).full.mean_w, Some(0.1));
    // The retry of the not-converged point replaces it, even with a hopping part.
    assert_eq!(
        push(
            &mut curve,
            record(missed, FullStatus::ContactLost, Some(motion)),
            Arrival::Retry
        ),
        0
    );
    assert_eq!(at(&curve, missed).full.status, FullStatus::ContactLost);
    assert_eq!(curve.retry_progress(), (1, 1, 0));
    assert_eq!(curve.revision(), 1, "the retry changed the point");
    // After its retry, a point is known: a hopping record of it is its hopping part.
    let hopping_again = record(
        missed,
        FullStatus::ContactLost,
        Some(HoppingOutcome::NoMotion(
            bristlebot::explorer::hopping::NoMotion::Chattering,
        )),
    );
    assert_eq!(push(&mut curve, hopping_again, Arrival::Hopping), 0);
    // The hopping part of the contact-lost point; the rest of its report unchanged.
    let before = at(&curve, lost);
    assert_eq!(
        push(
            &mut curve,
            record(lost, FullStatus::ContactLost, Some(motion)),
            Arrival::Hopping
        ),
        0
    );
    let after = at(&curve, lost);
    assert_eq!(HoppingOutcome::of_report(&after.full.hybrid), Some(motion));
    assert_eq!(
        (after.full.status, after.full.n_min),
        (before.full.status, before.full.n_min)
    );
    assert!(curve.hopping_waiting().is_empty());
    // A hopping record of a point in contact is a repeat.
    let other = record(ok, FullStatus::ContactLost, Some(motion));
    assert_eq!(push(&mut curve, other, Arrival::Repeat), 0);
    assert_eq!(at(&curve, ok).full.status, FullStatus::Ok);
    // A batch with a bad record: refused whole, nothing taken.
    let state = (
        curve.progress(),
        curve.retry_progress(),
        curve.hopping_progress(),
    );
    let mut batch = record(7, FullStatus::Ok, None).to_numbers().to_vec();
    let mut bad = record(8, FullStatus::Ok, None);
    bad.f_hz += 1e-9;
    batch.extend_from_slice(&bad.to_numbers());
    assert!(matches!(
        curve.push(&batch),
        Err(FullCurveError::FrequencyMismatch { index: 8, .. })
    ));
    assert_eq!(
        state,
        (
            curve.progress(),
            curve.retry_progress(),
            curve.hopping_progress()
        )
    );
    // Two records of one point in one batch are taken in turn: new, then its retry.
    let mut batch = record(9, FullStatus::NotConverged, None)
        .to_numbers()
        .to_vec();
    batch.extend_from_slice(&record(9, FullStatus::Ok, None).to_numbers());
    assert_eq!(curve.push(&batch), Ok(1));
    assert_eq!(curve.retry_progress(), (2, 2, 0));
    let outside = FullPointRecord {
        index: f.len(),
        ..record(0, FullStatus::Ok, None)
    };
    assert_eq!(curve.arrival(&outside), None);
}
