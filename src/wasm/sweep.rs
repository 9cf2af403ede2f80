//! The full-model sweep: a share solved in a Web Worker ([`SweepWorker`]), and the
//! explorer's side, which takes the shares' records or solves on the main thread.

use super::{install_panic_hook, js_error, Explorer};
use crate::explorer::query::parse_query;
use crate::explorer::FullCurveKey;
use crate::explorer::SweepShare;
use wasm_bindgen::prelude::*;

/// A share of the full-model sweep, solved in a Web Worker: the grid indices given, in
/// order, each orbit the starting guess at the next (continuation along its own points),
/// with exactly the main-thread sweep's effort and code; then its retry pass (the points
/// left not converged, solved as the CLI solves them) and its hopping pass.
#[wasm_bindgen]
pub struct SweepWorker {
    share: SweepShare,
}

#[wasm_bindgen]
impl SweepWorker {
    /// The share of the curve of the settings in `query` (as `Explorer.query()` gives
    /// them, with the chart's axis `x`) at grid `indices`. A query with any problem, or an index outside the grid,
    /// throws a message.
    #[wasm_bindgen(constructor)]
    pub fn new(query: &str, indices: &[u32]) -> Result<SweepWorker, JsValue> {
        install_panic_hook();
        let (settings, warnings) = parse_query(query);
        if let Some(first) = warnings.first() {
            return Err(js_error(first));
        }
        let bot = settings.validate().map_err(js_error)?;
        let (x, x_warnings) = crate::explorer::parse_x(query);
        if let Some(first) = x_warnings.first() {
            return Err(js_error(first));
        }
        let x = x.unwrap_or(crate::explorer::VariedParameter::Frequency);
        let key = FullCurveKey::against(&settings, &bot, x);
        let indices: Vec<usize> = indices.iter().map(|&i| i as usize).collect();
        let share = SweepShare::new(&key, &indices).map_err(js_error)?;
        Ok(SweepWorker { share })
    }

    /// The id of the curve this share belongs to (`Explorer.fullCurveId()` of the page
    /// for the same settings).
    #[wasm_bindgen(js_name = curveId)]
    pub fn curve_id(&self) -> f64 {
        self.share.curve_id()
    }

    /// Points of the share not solved yet.
    pub fn remaining(&self) -> usize {
        self.share.remaining()
    }

    /// Whether the share's contact pass is complete (its retry and hopping passes, 50 ms
    /// to seconds a point, come next): the worker posts what it has at once then, so that the curve is
    /// complete on the page without waiting for the first hopping point.
    #[wasm_bindgen(js_name = contactPassDone)]
    pub fn contact_pass_done(&self) -> bool {
        self.share.contact_pass_done()
    }

    /// Whether the hopping pass follows (the contact pass is done and some point lost
    /// contact): the worker says so, since a hopping point is not interrupted.
    #[wasm_bindgen(js_name = hoppingPassAhead)]
    pub fn hopping_pass_ahead(&self) -> bool {
        self.share.hopping_pass_ahead()
    }

    /// Run the retry pass after the contact pass (the page's sweep workers ask for it):
    /// each point left not converged is solved again as the CLI's `point` solves it (0.1 s
    /// to seconds a point), its record replacing the not-converged one. Call it before the
    /// contact pass ends.
    #[wasm_bindgen(js_name = enableRetryPass)]
    pub fn enable_retry_pass(&mut self) {
        self.share.enable_retry_pass();
    }

    /// Make the share (the same share as the worker's that trapped) the slow passes it
    /// left undone: the retries at grid indices `retry`, and the hopping pass over the
    /// contact-lost points whose records are `records` (`Explorer.fullCurveRecordsAt`);
    /// no contact pass. A bad index or record throws a message.
    pub fn redo(&mut self, retry: &[u32], records: &[f64]) -> Result<(), JsValue> {
        let retry: Vec<usize> = retry.iter().map(|&i| i as usize).collect();
        self.share.redo(&retry, records).map_err(js_error)
    }

    /// Whether points that are not interrupted follow the contact pass: the retry pass
    /// (some point did not converge; tenths of a second to seconds a point) or the hopping
    /// pass. The worker says so, and the page keeps a standby worker for the next curve
    /// meanwhile.
    #[wasm_bindgen(js_name = slowPassAhead)]
    pub fn slow_pass_ahead(&self) -> bool {
        self.share.slow_pass_ahead()
    }

    /// Solve the next point of the share and return its record (a `Float64Array` of
    /// `sweepRecordLength()` numbers), or undefined when the share is done.
    #[wasm_bindgen(js_name = solveNext)]
    pub fn solve_next(&mut self) -> Option<Vec<f64>> {
        self.share.solve_next().map(|r| r.to_numbers().to_vec())
    }
}

#[wasm_bindgen]
impl Explorer {
    /// Solve the next frequency of the full-model curve on the main thread (the page's
    /// fallback when it has no sweep workers); false when it is complete.
    pub fn advance(&mut self) -> bool {
        self.session.advance()
    }

    /// The id of the current full-model curve (see [`FullCurveKey::id`]): it changes
    /// exactly when the curve must be computed again (bot, held amplitude or chart range
    /// changed), not when only f or the units do. Sweep workers tag their records with it.
    #[wasm_bindgen(js_name = fullCurveId)]
    pub fn full_curve_id(&self) -> f64 {
        self.session.full_curve().id()
    }

    /// Points on the full-model curve's grid (what the sweep workers share out).
    #[wasm_bindgen(js_name = fullCurvePoints)]
    pub fn full_curve_points(&self) -> usize {
        self.session.full_curve().frequencies().len()
    }

    /// Grid indices of the full-model curve not solved yet.
    #[wasm_bindgen(js_name = fullCurveMissing)]
    pub fn full_curve_missing(&self) -> Vec<u32> {
        let missing = self.session.full_curve().missing();
        missing.into_iter().map(|i| i as u32).collect()
    }

    /// Take full-model points solved by sweep workers: `records` is a run of records of
    /// [`sweepRecordLength`](super::wire::sweep_record_length) numbers, as `SweepWorker.solveNext`
    /// returns them. Returns how many points were new; records of another curve (older
    /// settings) or with impossible values throw a message and none of the batch is taken.
    #[wasm_bindgen(js_name = pushFullPoints)]
    pub fn push_full_points(&mut self, records: &[f64]) -> Result<usize, JsValue> {
        self.session.push_full_points(records).map_err(js_error)
    }

    /// True when every frequency of the full-model curve has been solved.
    #[wasm_bindgen(js_name = isComplete)]
    pub fn is_complete(&self) -> bool {
        self.session.is_complete()
    }

    /// Fraction of the full-model curve computed, 0 to 1.
    pub fn progress(&self) -> f64 {
        let (done, total) = self.session.progress();
        if total == 0 {
            1.0
        } else {
            done as f64 / total as f64
        }
    }
}
