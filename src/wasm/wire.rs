//! The records that cross between Rust and JavaScript as Float64Arrays.

use crate::explorer::FullPointRecord;
use wasm_bindgen::prelude::*;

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
