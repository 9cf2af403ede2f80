//! The retry pass across the browser boundary: how far the sweep workers' pass has come on
//! the page's full curve, the curve's revision after it, and the current point solved again
//! as the CLI solves it in a worker of its own (docs/MODEL.md, "The page's retry pass").

use super::Explorer;
use crate::explorer::current_retry::CurrentRetry;
use wasm_bindgen::prelude::*;

#[wasm_bindgen]
impl Explorer {
    /// The retry pass on the full-model curve: [points retried, points to retry (those the
    /// contact pass left not converged), points not converged now] so far (the sweep
    /// workers run it after their contact points, each point solved as the CLI solves it;
    /// without workers it is not run), for `#chart[data-retry-state]` and
    /// `#chart[data-not-converged]`.
    #[wasm_bindgen(js_name = retryProgress)]
    pub fn retry_progress(&self) -> Vec<f64> {
        let (done, total, not_converged) = self.session.full_curve().retry_progress();
        vec![done as f64, total as f64, not_converged as f64]
    }

    /// Say whether the sweep workers' retry pass runs (not where the page sweeps on the
    /// main thread): while it runs, the chart draws its curve through the points still to
    /// be retried, with one note; otherwise they are marked not converged.
    #[wasm_bindgen(js_name = setRetryPassRuns)]
    pub fn set_retry_pass_runs(&mut self, runs: bool) {
        self.retry_pass_runs = runs;
    }
}

/// The current point of the settings in `query` (as produced by `Explorer.query()`) solved
/// as the CLI's `point` solves it, as the JSON of
/// [`CurrentRetry`](crate::explorer::current_retry::CurrentRetry) for
/// `Explorer.setRetriedPoint`. Meant for a Web Worker (www/hopping-worker.js): one call
/// takes 0.1 s to a few seconds. The first problem with the query is thrown.
#[wasm_bindgen(js_name = retriedPointFor)]
pub fn retried_point_for(query: &str) -> Result<String, JsValue> {
    super::current_point::answer_for::<CurrentRetry>(query)
}

#[wasm_bindgen]
impl Explorer {
    /// Whether the current point was not converged at the page's interactive effort and
    /// waits for the CLI's answer (`retriedPointFor` in a worker, then `setRetriedPoint`).
    #[wasm_bindgen(js_name = retryPending)]
    pub fn retry_pending(&self) -> bool {
        self.session.retry_pending()
    }

    /// Take the JSON of `retriedPointFor` for the current point: true when taken (the
    /// read-outs, and where the orbit keeps contact the bot and the time series, changed),
    /// false when it is for an older setting. Unreadable JSON is an error.
    #[wasm_bindgen(js_name = setRetriedPoint)]
    pub fn set_retried_point(&mut self, json: &str) -> Result<bool, JsValue> {
        self.set_answer::<CurrentRetry>(json)
    }

    /// Solve the current point as the CLI does here, on the calling thread (the page
    /// without workers; tenths of a second to seconds): true when it changed what is
    /// shown.
    #[wasm_bindgen(js_name = solveRetryHere)]
    pub fn solve_retry_here(&mut self) -> Result<bool, JsValue> {
        self.solve_answer_here::<CurrentRetry>()
    }

    /// Grid indices of the full-model curve whose retry record has not arrived (they
    /// arrived not converged): a sweep worker that trapped in its retry pass leaves them
    /// to its replacement.
    #[wasm_bindgen(js_name = fullCurveRetryWaiting)]
    pub fn full_curve_retry_waiting(&self) -> Vec<u32> {
        (self.session.full_curve().retry_waiting().into_iter())
            .filter_map(|i| u32::try_from(i).ok())
            .collect()
    }

    /// Grid indices of the full-model curve's contact-lost points whose hopping record
    /// has not arrived: a sweep worker that trapped in its hopping pass leaves them to
    /// its replacement.
    #[wasm_bindgen(js_name = fullCurveHoppingWaiting)]
    pub fn full_curve_hopping_waiting(&self) -> Vec<u32> {
        (self.session.full_curve().hopping_waiting().into_iter())
            .filter_map(|i| u32::try_from(i).ok())
            .collect()
    }

    /// The records of the full-model curve's solved points among grid `indices` (numbers,
    /// one record after another), for a sweep worker's `redo`.
    #[wasm_bindgen(js_name = fullCurveRecordsAt)]
    pub fn full_curve_records_at(&self, indices: &[u32]) -> Vec<f64> {
        let indices: Vec<usize> = indices.iter().map(|&i| i as usize).collect();
        self.session.full_curve().records_at(&indices)
    }

    /// The full-model curve's revision ([`FullCurve::revision`](crate::explorer::FullCurve::revision)):
    /// 0 until the retry pass is over, then how many retried points it changed; the
    /// crossings and the branches are found again when it changes.
    #[wasm_bindgen(js_name = fullCurveRevision)]
    pub fn full_curve_revision(&self) -> f64 {
        self.session.full_curve().revision() as f64
    }
}
