//! Unit tests of the full-model curve: the record codec, shares against the main-thread
//! sweep, the key and its id.

use super::*;
use crate::draw::FullSample;
use crate::explorer::query::{parse_query, to_query};
use crate::explorer::AmplitudeMode;
use crate::jobs::vary::VariedParameter;
use crate::model::registry::SettingKey;

fn key_of(s: &Settings) -> FullCurveKey {
    FullCurveKey::of(s, &s.validate().unwrap())
}

/// The records of every point of `curve`'s grid, solved by `workers` shares taking
/// interleaved indices (worker i of N: i, i+N, ...).
fn records_from_shares(key: &FullCurveKey, total: usize, workers: usize) -> Vec<f64> {
    let mut numbers = Vec::new();
    for w in 0..workers {
        let indices: Vec<usize> = (w..total).step_by(workers).collect();
        let mut share = SweepShare::new(key, &indices).unwrap();
        assert_eq!(share.remaining(), indices.len());
        while let Some(r) = share.solve_next() {
            numbers.extend_from_slice(&r.to_numbers());
        }
        assert_eq!(share.remaining(), 0);
    }
    numbers
}

#[test]
fn a_record_crosses_as_numbers_and_back_unchanged() {
    let r = FullPointRecord {
        curve_id: 12345.0,
        index: 7,
        f_hz: 13.5,
        status: FullStatus::Ok,
        mean_w: Some(-0.0123),
        n_min: Some(0.4),
        residual: Some(1e-13),
        iterations: 9,
        harmonics: 24,
        n_min_method: Some(NMinMethod::Collocation),
        hopping: None,
    };
    assert_eq!(FullPointRecord::from_numbers(&r.to_numbers()), Ok(r));
    let lost = FullPointRecord {
        status: FullStatus::ContactLost,
        mean_w: None,
        residual: None,
        n_min_method: None,
        ..r
    };
    assert_eq!(FullPointRecord::from_numbers(&lost.to_numbers()), Ok(lost));
}

#[test]
fn impossible_records_are_refused_with_the_field_named() {
    let good = FullPointRecord {
        curve_id: 1.0,
        index: 0,
        f_hz: 1.0,
        status: FullStatus::Ok,
        mean_w: Some(0.1),
        n_min: Some(0.5),
        residual: None,
        iterations: 3,
        harmonics: 8,
        n_min_method: None,
        hopping: None,
    }
    .to_numbers();
    for (field, position, value) in [
        ("index", 1, -1.0),
        ("index", 1, 0.5),
        ("status", 3, 7.0),
        ("mean_w", 4, f64::NAN),
        ("mean_w", 4, f64::INFINITY),
        ("iterations", 7, f64::NAN),
        ("harmonics", 8, 1e300),
        ("n_min_method", 9, 2.0),
    ] {
        let mut n = good;
        n[position] = value;
        match FullPointRecord::from_numbers(&n) {
            Err(FullCurveError::BadField { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{field} = {value}: {other:?}"),
        }
    }
}

/// One share over the whole grid in order is the main-thread sweep: every report
/// rebuilt from its record equals the sweep's own, bit for bit, except for the
/// solver's message (which stays in the worker).
#[test]
fn one_share_in_order_gives_the_main_thread_reports() {
    for amplitude_mode in [AmplitudeMode::Eta, AmplitudeMode::ShakerMm] {
        let mut s = Settings::default();
        s.set_mode(amplitude_mode);
        let key = key_of(&s);
        let mut main = FullCurve::new(key).unwrap();
        while main.advance() {}
        assert!(main.is_complete());
        let mut pushed = FullCurve::new(key).unwrap();
        let total = pushed.frequencies().len();
        assert_eq!(total, main.frequencies().len());
        let numbers = records_from_shares(&key, total, 1);
        assert_eq!(pushed.push(&numbers), Ok(total));
        assert!(pushed.is_complete());
        let statuses: Vec<FullStatus> = main.reports().map(|r| r.full.status).collect();
        assert!(statuses.contains(&FullStatus::Ok));
        for (a, b) in main.reports().zip(pushed.reports()) {
            let mut b = b.clone();
            b.full.message = a.full.message.clone();
            assert_eq!(a, &b, "{} Hz", a.f_hz);
            assert_eq!(a.csv_row(), b.csv_row());
        }
        for units in Units::ALL {
            assert_eq!(main.samples(units), pushed.samples(units));
        }
    }
}

/// Three shares with interleaved points (each continuing along its own points) give
/// the main-thread curve at interactive accuracy: `<w>` to 1e-6 of the curve's scale,
/// the same status at every frequency.
#[test]
fn interleaved_shares_give_the_main_thread_curve_at_interactive_accuracy() {
    let key = key_of(&Settings::default());
    let mut main = FullCurve::new(key).unwrap();
    while main.advance() {}
    let mut pushed = FullCurve::new(key).unwrap();
    let total = pushed.frequencies().len();
    let numbers = records_from_shares(&key, total, 3);
    assert_eq!(pushed.push(&numbers), Ok(total));
    let scale = main
        .reports()
        .filter_map(|r| r.full.mean_w)
        .fold(0.0_f64, |m, w| m.max(w.abs()));
    assert!(scale > 0.0);
    for (a, b) in main.reports().zip(pushed.reports()) {
        assert_eq!(a.f_hz, b.f_hz);
        assert_eq!(a.full.status, b.full.status, "{} Hz", a.f_hz);
        if let (Some(wa), Some(wb)) = (a.full.mean_w, b.full.mean_w) {
            assert!(
                (wa - wb).abs() <= 1e-6 * scale,
                "{} Hz: {wa} vs {wb}",
                a.f_hz
            );
        }
    }
}

#[test]
fn records_of_another_curve_or_frequency_are_refused_whole() {
    let s = Settings::default();
    let key = key_of(&s);
    let mut other = s.clone();
    other.set(SettingKey::Stiffness, 4.0);
    let other_key = key_of(&other);
    assert_ne!(key.id(), other_key.id());
    let mut share = SweepShare::new(&other_key, &[0, 1]).unwrap();
    let mut numbers = Vec::new();
    while let Some(r) = share.solve_next() {
        numbers.extend_from_slice(&r.to_numbers());
    }
    let mut curve = FullCurve::new(key).unwrap();
    assert!(matches!(
        curve.push(&numbers),
        Err(FullCurveError::OtherCurve { .. })
    ));
    assert_eq!(curve.progress().0, 0);
    // Right curve, wrong frequency: refused; a good record before it is not taken.
    let mut share = SweepShare::new(&key, &[0, 1]).unwrap();
    let first = share.solve_next().unwrap();
    let mut second = share.solve_next().unwrap();
    second.f_hz += 1e-9;
    let mut numbers = first.to_numbers().to_vec();
    numbers.extend_from_slice(&second.to_numbers());
    assert!(matches!(
        curve.push(&numbers),
        Err(FullCurveError::FrequencyMismatch { index: 1, .. })
    ));
    assert_eq!(curve.progress().0, 0);
    assert!(matches!(
        curve.push(&numbers[..5]),
        Err(FullCurveError::RecordLength { len: 5 })
    ));
    // A repeated point is kept once.
    assert_eq!(curve.push(&first.to_numbers()), Ok(1));
    assert_eq!(curve.push(&first.to_numbers()), Ok(0));
    assert_eq!(curve.missing().first(), Some(&1));
    assert!(SweepShare::new(&key, &[FULL_CURVE_POINTS]).is_err());
}

/// A worker rebuilds the settings from the page's query: it must find the same curve
/// (same id, same grid) in both amplitude modes and for values that do not print
/// short.
#[test]
fn the_query_round_trip_names_the_same_curve() {
    for mode in [AmplitudeMode::Eta, AmplitudeMode::ShakerMm] {
        let mut s = Settings::default();
        s.set_mode(mode);
        s.set(SettingKey::Stiffness, 3.0 + 1.0 / 3.0);
        s.set(SettingKey::Frequency, 17.0 + 1.0 / 7.0);
        s.set(SettingKey::ChartMaxFrequency, 45.1);
        let (back, warnings) = parse_query(&to_query(&s));
        assert!(warnings.is_empty(), "{warnings:?}");
        let (a, b) = (key_of(&s), key_of(&back));
        assert_eq!(a, b);
        assert_eq!(a.id(), b.id());
        assert_eq!(
            a.frequencies(FULL_CURVE_POINTS),
            b.frequencies(FULL_CURVE_POINTS)
        );
    }
}

/// What the key leaves out: f (with either amplitude held) and the units.
#[test]
fn the_key_ignores_f_and_units_but_not_the_held_amplitude() {
    for mode in [AmplitudeMode::Eta, AmplitudeMode::ShakerMm] {
        let mut s = Settings::default();
        s.set_mode(mode);
        let before = key_of(&s);
        s.set(SettingKey::Frequency, 9.0);
        s.units = Units::Normalised;
        assert_eq!(key_of(&s), before);
        assert_eq!(key_of(&s).id(), before.id());
        let held = mode.held();
        s.set(held, s.get(held) * 1.1);
        assert_ne!(key_of(&s), before);
        assert_ne!(key_of(&s).id(), before.id());
    }
}

/// The friction limit names another curve: with and without it, and at two values, the
/// keys and their ids differ (the page starts a new sweep job only when the id changes),
/// while the paper's law keeps the id it has without the friction limit's term.
#[test]
fn the_friction_limit_is_part_of_the_curve_id() {
    let paper = Settings::default();
    let mut limited = paper.clone();
    limited.set(SettingKey::FrictionLimit, 1.11);
    let mut other = paper.clone();
    other.set(SettingKey::FrictionLimit, 0.4);
    let ids = [&paper, &limited, &other].map(|s| key_of(s).id());
    assert_ne!(ids[0], ids[1]);
    assert_ne!(ids[1], ids[2]);
    assert_ne!(ids[0], ids[2]);
    assert_eq!(key_of(&paper.clone()).id(), ids[0]);
}

/// Against the stiffness, with a heavy bot whose soft end collapses: the invalid
/// values are one gap with its reason, the current k is not in the key, and
/// interleaved shares give the main thread's curve at interactive accuracy.
#[test]
fn a_curve_against_k_has_its_collapse_gap_and_shares_like_the_frequency_sweep() {
    let mut s = Settings::default();
    s.set(SettingKey::Mass, 30.0);
    s.set(SettingKey::Stiffness, 12.0);
    let bot = s.validate().unwrap();
    let key = FullCurveKey::against(&s, &bot, VariedParameter::Stiffness);
    let mut moved = s.clone();
    moved.set(SettingKey::Stiffness, 20.0);
    let moved_key = FullCurveKey::against(&moved, &moved.validate().unwrap(), key.x());
    assert_eq!((key, key.id()), (moved_key, moved_key.id()));
    assert_ne!(key.id(), key_of(&s).id());
    let mut main = FullCurve::new(key).unwrap();
    assert_eq!(main.gaps().len(), 1);
    let gap = &main.gaps()[0];
    assert_eq!(gap.from, 0.5);
    assert!(gap.reason.contains("collapse"), "{}", gap.reason);
    let total = main.frequencies().len();
    assert!(total < FULL_CURVE_POINTS && total > FULL_CURVE_POINTS / 2);
    assert!(main.values().iter().all(|&k| k > gap.to));
    while main.advance() {}
    let mut pushed = FullCurve::new(key).unwrap();
    assert_eq!(pushed.push(&records_from_shares(&key, total, 3)), Ok(total));
    let (a, b) = (main.samples(Units::MmPerS), pushed.samples(Units::MmPerS));
    assert_eq!(a.len(), total);
    for ((ka, sa), (kb, sb)) in a.iter().zip(&b) {
        assert_eq!(ka, kb);
        match (sa, sb) {
            (FullSample::Value(x), FullSample::Value(y)) => {
                assert!(
                    (x - y).abs() <= 1e-6 * x.abs().max(1e-3),
                    "k = {ka}: {x} vs {y}"
                )
            }
            _ => assert_eq!(sa, sb, "k = {ka}"),
        }
    }
}
