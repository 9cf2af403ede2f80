//! The sweep workers' retry pass across the browser boundary: how far it has come on the
//! page's full curve (docs/MODEL.md, "The page's retry pass").

use super::Explorer;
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
}
