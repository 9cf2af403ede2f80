//! The page's full curve through hopping: the sweep workers' hopping pass (each share, after
//! its contact points, finds the hybrid model's motion at its contact-lost points) gives the
//! CLI's `curve` values at the same frequencies, and its records cross to the page's curve
//! with every new field intact (docs/MODEL.md, "Hopping: the hybrid model").

use bristlebot::explorer::hopping::{HoppingOutcome, NoMotion, HOPPING_STRIDE};
use bristlebot::explorer::{FullCurve, FullCurveKey, FullPointRecord, Settings, SweepShare};
use bristlebot::model::registry::SettingKey;
use bristlebot::orbit::hybrid::Regime;
use bristlebot::report::point::FullStatus;
use bristlebot::report::sweep::frequency_sweep_with_hopping;
use bristlebot::report::Units;

/// Agreement of the page's hopping mean_w with the CLI's, relative to max(|mean_w|,
/// 1e-3): both converge Newton's method on the same stroboscopic map at the same RK4
/// resolution to |P(y) - y| <= 1e-10 (1 + |y|), from different starts (the worker's own
/// neighbour, the CLI's previous frequency), so they agree far below this.
const SAME_MOTION: f64 = 1e-8;

/// The bot that hops: mu = 1 s/m, eta = 1 held (the CLI: `curve --mu 1 --eta 1`): periodic
/// hopping from about 11 to 22.6 Hz, the singular force balance at touchdown below.
fn hopping_settings() -> Settings {
    let mut s = Settings::default();
    s.set(SettingKey::Friction, 1.0);
    s.set(SettingKey::Eta, 1.0);
    s
}

/// The key and the grid indices of every `step`-th grid frequency in `from`..`to` Hz.
fn share_indices(s: &Settings, from: f64, to: f64, step: usize) -> (FullCurveKey, Vec<usize>) {
    let key = FullCurveKey::of(s, &s.validate().unwrap());
    let f = key.frequencies(bristlebot::explorer::FULL_CURVE_POINTS);
    let indices = (0..f.len())
        .filter(|&i| f[i] >= from && f[i] <= to)
        .step_by(step)
        .collect();
    (key, indices)
}

/// All records of a share, in the order it posts them.
fn run(share: &mut SweepShare) -> Vec<FullPointRecord> {
    let mut out = Vec::new();
    while let Some(r) = share.solve_next() {
        out.push(r);
    }
    out
}

#[test]
fn the_workers_hopping_pass_gives_the_clis_curve_values() {
    let s = hopping_settings();
    let (key, indices) = share_indices(&s, 11.5, 21.0, 9);
    let frequencies: Vec<f64> = {
        let f = key.frequencies(bristlebot::explorer::FULL_CURVE_POINTS);
        indices.iter().map(|&i| f[i]).collect()
    };
    assert!(frequencies.len() >= 4, "{frequencies:?}");
    let mut share = SweepShare::new(&key, &indices).unwrap();
    // The share says when its contact pass is complete: exactly after its last point, not
    // before (the worker then posts at once instead of after the first hopping point).
    let mut records = Vec::new();
    while !share.contact_pass_done() {
        records.extend(share.solve_next());
        assert!(records.len() <= indices.len(), "the contact pass ran over");
    }
    assert_eq!(records.len(), indices.len());
    // Every point of this share lost contact: the hopping pass is ahead until it has run.
    assert!(share.hopping_pass_ahead());
    records.extend(run(&mut share));
    assert!(share.contact_pass_done() && !share.hopping_pass_ahead());
    // The contact pass first (every point once), then the hopping pass over the lost ones.
    let (contact, hopping) = records.split_at(indices.len());
    assert!(contact.iter().all(|r| r.hopping.is_none()));
    assert!(contact.iter().all(|r| r.status == FullStatus::ContactLost));
    assert_eq!(hopping.len(), indices.len());
    let cli = frequency_sweep_with_hopping(&key.bot, key.amplitude, &frequencies).unwrap();
    for r in hopping {
        let at = indices.iter().position(|&i| i == r.index).unwrap();
        let h = &cli[at].full.hybrid;
        match r.hopping {
            Some(HoppingOutcome::Motion {
                regime,
                mean_w,
                flight_fraction,
                period_multiple,
                ..
            }) => {
                assert_eq!(Some(regime), h.regime, "{} Hz", r.f_hz);
                assert_eq!(regime, Regime::Hopping, "{} Hz", r.f_hz);
                assert_eq!(period_multiple, h.period_multiple);
                let cli_w = h.regime_mean_w.unwrap();
                let scale = cli_w.abs().max(1e-3);
                assert!(
                    (mean_w - cli_w).abs() <= SAME_MOTION * scale,
                    "{} Hz: page {mean_w}, CLI {cli_w}",
                    r.f_hz
                );
                let cli_flight = h.flight_fraction.unwrap();
                assert!(
                    (flight_fraction - cli_flight).abs() <= SAME_MOTION,
                    "{} Hz: flight {flight_fraction} vs {cli_flight}",
                    r.f_hz
                );
            }
            other => panic!("{} Hz: {other:?}, CLI {h:?}", r.f_hz),
        }
    }
}

/// The hopping pass solves every HOPPING_STRIDE-th contact-lost point first (1: in order),
/// then the rest, then tries again the points without motion next to one with a motion, from it (their
/// second records, each now with a motion); a point without motion (the singular force
/// balance at touchdown, below 11 Hz here) crosses as such, and the page's curve takes
/// each record's hopping part, keeps it in the report (CSV) and draws the points.
#[test]
fn hopping_records_reach_the_page_curve_coarse_first() {
    let s = hopping_settings();
    let (key, indices) = share_indices(&s, 8.0, 14.0, 3);
    let mut share = SweepShare::new(&key, &indices).unwrap();
    let records = run(&mut share);
    let (hopping, retried) = records[indices.len()..].split_at(indices.len());
    for r in retried {
        let first = hopping.iter().find(|h| h.index == r.index).unwrap();
        assert!(matches!(first.hopping, Some(HoppingOutcome::NoMotion(_))));
        assert!(matches!(r.hopping, Some(HoppingOutcome::Motion { .. })));
    }
    // The page's curve keeps the last record of each point.
    fn last<'a>(retried: &'a [FullPointRecord], r: &'a FullPointRecord) -> &'a FullPointRecord {
        retried
            .iter()
            .rev()
            .find(|x| x.index == r.index)
            .unwrap_or(r)
    }
    let positions: Vec<usize> = hopping
        .iter()
        .map(|r| indices.iter().position(|&i| i == r.index).unwrap())
        .collect();
    // Every HOPPING_STRIDE-th position first, then the rest, each run in order.
    let first: Vec<usize> = (0..indices.len()).step_by(HOPPING_STRIDE).collect();
    let rest = (0..indices.len()).filter(|k| !first.contains(k));
    let order: Vec<usize> = first.iter().copied().chain(rest).collect();
    assert_eq!(positions, order);
    let outcomes: Vec<HoppingOutcome> = hopping.iter().filter_map(|r| r.hopping).collect();
    assert_eq!(outcomes.len(), hopping.len());
    assert!(outcomes.contains(&HoppingOutcome::NoMotion(NoMotion::ForceBalanceSingular)));
    assert!(outcomes.iter().any(|o| matches!(
        o,
        HoppingOutcome::Motion {
            regime: Regime::Hopping,
            ..
        }
    )));

    let mut curve = FullCurve::new(key).unwrap();
    let numbers: Vec<f64> = records.iter().flat_map(|r| r.to_numbers()).collect();
    assert_eq!(curve.push(&numbers), Ok(indices.len()));
    assert_eq!(curve.hopping_progress(), (indices.len(), indices.len()));
    let samples = curve.hopping_samples(Units::Normalised);
    assert_eq!(samples.len(), indices.len());
    for r in hopping.iter().map(|r| last(retried, r)) {
        let back = FullPointRecord::from_numbers(&r.to_numbers()).unwrap();
        assert_eq!(&back, r);
        let report = curve.reports().find(|p| p.f_hz == r.f_hz).unwrap();
        assert_eq!(HoppingOutcome::of_report(&report.full.hybrid), r.hopping);
        let sample = samples.iter().find(|h| h.x == r.f_hz).unwrap();
        match r.hopping {
            Some(HoppingOutcome::Motion { mean_w, regime, .. }) => {
                assert_eq!(sample.value, mean_w);
                assert_eq!(sample.regime, Some(regime));
                assert!(report.csv_row().contains(&format!(",{mean_w},")));
                assert!(report.csv_row().contains(",hopping,"));
            }
            _ => assert_eq!(sample.regime, None),
        }
    }
}

/// A sweep worker that traps in its hopping pass is replaced by one with the same share,
/// made to redo what it left ([`SweepShare::redo`], from the page's `FullCurve`: the
/// contact-lost points without a hopping record and their contact-pass records). Where it
/// left the whole pass, the new one gives the very records the first gave (the same points
/// at the same positions, so each is started from the same neighbour's motion), number for
/// number; where it left part of it, the points that remain, each with a motion or a
/// reason. An index outside the share, or a record that is not contact-lost, is refused.
#[test]
fn a_redone_hopping_pass_gives_the_records_the_first_gave() {
    let s = hopping_settings();
    let (key, indices) = share_indices(&s, 8.0, 14.0, 3);
    let mut first = SweepShare::new(&key, &indices).unwrap();
    let records = run(&mut first);
    let (contact, hopping) = records.split_at(indices.len());
    assert!(hopping.len() >= 4, "{} hopping records", hopping.len());
    // The page's curve after the contact pass alone: every lost point waits.
    let mut curve = FullCurve::new(key).unwrap();
    for r in contact {
        curve.push(&r.to_numbers()).unwrap();
    }
    let waiting = curve.hopping_waiting();
    // One record per point, then the second records of points tried again from a
    // neighbour's motion (after every point is solved).
    let mut distinct: Vec<usize> = hopping.iter().map(|r| r.index).collect();
    distinct.sort_unstable();
    distinct.dedup();
    assert_eq!(waiting.len(), distinct.len());
    let mut redo = SweepShare::new(&key, &indices).unwrap();
    redo.redo(&[], &curve.records_at(&waiting)).unwrap();
    assert!(redo.contact_pass_done() && redo.hopping_pass_ahead());
    let again = run(&mut redo);
    // Bit for bit (a record's missing numbers are NaN).
    let numbers = |rs: &[FullPointRecord]| {
        (rs.iter())
            .map(|r| r.to_numbers().map(f64::to_bits))
            .collect::<Vec<_>>()
    };
    assert_eq!(numbers(&again), numbers(hopping));
    // After the first half of the points' first records arrived, the rest is left.
    let half = waiting.len() / 2;
    for r in &hopping[..half] {
        curve.push(&r.to_numbers()).unwrap();
    }
    let left = curve.hopping_waiting();
    assert_eq!(left.len(), waiting.len() - half);
    let mut rest = SweepShare::new(&key, &indices).unwrap();
    rest.redo(&[], &curve.records_at(&left)).unwrap();
    let rest_records = run(&mut rest);
    let got: Vec<usize> = rest_records.iter().map(|r| r.index).collect();
    let mut want = left.clone();
    let mut got_sorted = got.clone();
    got_sorted.sort_unstable();
    got_sorted.dedup();
    want.sort_unstable();
    assert_eq!(got_sorted, want);
    for r in &rest_records {
        curve.push(&r.to_numbers()).unwrap();
    }
    assert!(curve.hopping_waiting().is_empty());
    // Refused: an index that is not the share's, a record that is not contact-lost.
    let mut bad = SweepShare::new(&key, &indices).unwrap();
    assert!(bad.redo(&[indices[0] + 1], &[]).is_err());
    let in_contact = FullPointRecord {
        status: FullStatus::Ok,
        mean_w: Some(0.1),
        hopping: None,
        ..contact[0]
    };
    assert!(bad.redo(&[], &in_contact.to_numbers()).is_err());
}
