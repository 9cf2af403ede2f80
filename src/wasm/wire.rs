//! Every record that crosses between Rust and JavaScript as a Float64Array, encoded and
//! decoded here; the page's scripts only pass records on and ask this module for their
//! lengths and grid indices, never reading a position inside one.
//!
//! # Layout of the records
//!
//! | record | from -> to | numbers | fields, by position |
//! |---|---|---|---|
//! | full-model point | sweep worker -> `Explorer.pushFullPoints` | [`sweepRecordLength`](sweep_record_length) | as [`FullPointRecord::to_numbers`] writes them (curve id, grid index, frequency, the report's numbers, then the hopping motion's fields of [`crate::explorer::hopping::HoppingOutcome::to_numbers`]); the grid index read by [`sweepRecordIndices`](sweep_record_indices) through [`FullPointRecord::grid_index_of`] |
//! | map cell | map worker -> `MapView.push` | [`mapRecordLength`](map_record_length) | 0 ix, 1 iy, 2 `<w>`, 3 mm/s, 4 n_min (NaN where none), 5 status code (0 ok, 1 contact lost, 2 not converged, 3 invalid, 4 force balance singular) ([`MapCell::to_record`]) |
//! | branches | branches worker -> `Explorer.setBranches` | variable | f_hz, counts (windows, runs, folds, orbits), points, continuations; each window (from, to); each run (stable, length, then f and `<w>` of each point); each fold (f, `<w>`); each orbit (`<w>`, n_min, stable, largest Floquet multiplier) ([`Branches::to_numbers`]) |
//! | sign change | page -> `CrossingRefiner` | [`SIGN_CHANGE_LEN`] | 0 kind (0 bracket, 1 gap), 1 lower and 2 upper frequency (Hz), 3 status code of a gap (1 contact lost, 2 not converged, 3 force balance singular; NaN for a bracket) |
//! | crossing outcome | `CrossingRefiner` -> `Explorer.setFullCrossings` | [`OUTCOME_LEN`] | 0 kind (0 crossing, 1 interrupted), 1 the crossing (Hz) or the interval's lower end, 2 its upper end, 3 where the model failed (Hz), 4 status code (as for sign changes); NaN where a crossing has none |
//!
//! Every decoder treats its record as untrusted: lengths, kinds, indices and codes are
//! checked and a bad record is an error naming what is wrong, never a panic.

use super::js_error;
use crate::explorer::FullPointRecord;
use crate::jobs::branches::{Branches, BranchesError};
use crate::jobs::map::{MapCell, MapSpec, RECORD_LEN};
use crate::report::inversion::{Outcome, SignChange};
use crate::report::point::FullStatus;
use wasm_bindgen::prelude::*;

/// Numbers per sign-change record: kind (0 bracket, 1 gap), lower and upper frequency
/// (Hz), status code of the gap (1 contact lost, 2 not converged; NaN for a bracket).
pub(super) const SIGN_CHANGE_LEN: usize = 4;

/// Numbers per outcome record: kind (0 crossing, 1 interrupted), the crossing (Hz) or the
/// interval's lower end, its upper end, where the model failed (Hz; NaN for a crossing),
/// status code (as for sign changes; NaN for a crossing).
pub(super) const OUTCOME_LEN: usize = 5;

/// The status code of a design record (1 contact lost, 2 not converged, 3 force balance
/// singular, 4 jamming, 5 the bristle reaching the shaker).
fn design_status_code(status: FullStatus) -> f64 {
    match status {
        FullStatus::ContactLost => 1.0,
        FullStatus::ForceBalanceSingular => 3.0,
        FullStatus::Jamming => 4.0,
        FullStatus::BristleReachesShaker => 5.0,
        _ => 2.0,
    }
}

/// The status of a design record's code (see [`design_status_code`]).
fn design_status_from(code: f64) -> Result<FullStatus, JsValue> {
    match code {
        1.0 => Ok(FullStatus::ContactLost),
        2.0 => Ok(FullStatus::NotConverged),
        3.0 => Ok(FullStatus::ForceBalanceSingular),
        4.0 => Ok(FullStatus::Jamming),
        5.0 => Ok(FullStatus::BristleReachesShaker),
        c => Err(js_error(format!("status code {c} is not 1 to 5"))),
    }
}

/// A sign change as a record ([`SIGN_CHANGE_LEN`] numbers).
pub(super) fn sign_change_record(c: &SignChange) -> [f64; SIGN_CHANGE_LEN] {
    match *c {
        SignChange::Bracket { lo_hz, hi_hz } => [0.0, lo_hz, hi_hz, f64::NAN],
        SignChange::Gap {
            from_hz,
            to_hz,
            status,
        } => [1.0, from_hz, to_hz, design_status_code(status)],
    }
}

/// A frequency (Hz) from a record: finite and in the frequency range.
fn hz(v: f64) -> Result<f64, JsValue> {
    crate::model::params::FREQUENCY.check(v).map_err(js_error)
}

/// A sign change from a record (untrusted: kinds, frequencies and codes checked).
pub(super) fn sign_change_from(n: &[f64]) -> Result<SignChange, JsValue> {
    let (lo_hz, hi_hz) = (hz(n[1])?, hz(n[2])?);
    match n[0] {
        0.0 => Ok(SignChange::Bracket { lo_hz, hi_hz }),
        1.0 => Ok(SignChange::Gap {
            from_hz: lo_hz,
            to_hz: hi_hz,
            status: design_status_from(n[3])?,
        }),
        k => Err(js_error(format!("sign-change kind {k} is not 0 or 1"))),
    }
}

/// A refined outcome as a record ([`OUTCOME_LEN`] numbers).
pub(super) fn outcome_record(o: &Outcome) -> [f64; OUTCOME_LEN] {
    match *o {
        Outcome::Crossing { f_hz, .. } => [0.0, f_hz, f64::NAN, f64::NAN, f64::NAN],
        Outcome::Interrupted {
            from_hz,
            to_hz,
            at_hz,
            status,
        } => [1.0, from_hz, to_hz, at_hz, design_status_code(status)],
    }
}

/// An outcome from a record (untrusted: kinds, frequencies and codes checked).
pub(super) fn outcome_from(n: &[f64]) -> Result<Outcome, JsValue> {
    match n[0] {
        0.0 => Ok(Outcome::Crossing {
            f_hz: hz(n[1])?,
            evaluations: 0,
        }),
        1.0 => Ok(Outcome::Interrupted {
            from_hz: hz(n[1])?,
            to_hz: hz(n[2])?,
            at_hz: hz(n[3])?,
            status: design_status_from(n[4])?,
        }),
        k => Err(js_error(format!("outcome kind {k} is not 0 or 1"))),
    }
}

/// Records of `len` numbers each from `numbers`, read by `read` (untrusted input).
pub(super) fn records<T>(
    numbers: &[f64],
    len: usize,
    read: impl Fn(&[f64]) -> Result<T, JsValue>,
) -> Result<Vec<T>, JsValue> {
    if numbers.len() % len != 0 {
        return Err(js_error(format!(
            "{} numbers are not whole records of {len}",
            numbers.len()
        )));
    }
    numbers.chunks(len).map(read).collect()
}

/// Numbers in one record of a full-model point as it crosses from a sweep worker (see
/// [`super::SweepWorker::solve_next`]).
#[wasm_bindgen(js_name = sweepRecordLength)]
pub fn sweep_record_length() -> usize {
    FullPointRecord::LEN
}

/// The grid index of each full-model point record in `records` (back-to-back records of
/// [`sweepRecordLength`](sweep_record_length) numbers, as a sweep worker posts them), so
/// that the page never reads a position inside a record. A trailing partial record is
/// ignored.
#[wasm_bindgen(js_name = sweepRecordIndices)]
pub fn sweep_record_indices(records: &[f64]) -> Vec<u32> {
    records
        .chunks_exact(FullPointRecord::LEN)
        .map(FullPointRecord::grid_index_of)
        .collect()
}

/// Numbers in one map cell record (see the layout table).
#[wasm_bindgen(js_name = mapRecordLength)]
pub fn map_record_length() -> usize {
    RECORD_LEN
}

/// Map cells as records one after the other.
pub(super) fn map_cell_records<'a>(cells: impl Iterator<Item = &'a MapCell>) -> Vec<f64> {
    cells.flat_map(MapCell::to_record).collect()
}

/// The cells of a batch of map records from a worker (untrusted): whole records, each in
/// the grid of `spec` with a known status; the first bad one is the error.
pub(super) fn map_cells_from(spec: &MapSpec, records: &[f64]) -> Result<Vec<MapCell>, JsValue> {
    if records.len() % RECORD_LEN != 0 {
        return Err(js_error("a map batch is not whole records"));
    }
    records
        .chunks(RECORD_LEN)
        .map(|r| spec.cell_from_record(r))
        .collect::<Result<Vec<_>, _>>()
        .map_err(js_error)
}

/// The orbit family around the folds as one record (see the layout table).
pub(super) fn branches_record(branches: &Branches) -> Vec<f64> {
    branches.to_numbers()
}

/// The orbit family from a worker's record (untrusted: every count, flag and value is
/// checked).
pub(super) fn branches_from(numbers: &[f64]) -> Result<Branches, BranchesError> {
    Branches::from_numbers(numbers)
}
