//! The current point solved elsewhere across the browser boundary, written once for every
//! [`CurrentPointAnswer`] (the hybrid model's motion, the CLI's retried point): found in a
//! worker from the page's query, taken from its JSON, or solved here without workers.

use super::{js_error, to_json, Explorer};
use crate::explorer::current_point::CurrentPointAnswer;
use wasm_bindgen::JsValue;

/// The answer at the current point of the settings in `query` (as `Explorer.query()`
/// gives them), as JSON, for a worker; the first problem with the query is thrown.
pub(super) fn answer_for<A: CurrentPointAnswer>(query: &str) -> Result<String, JsValue> {
    let settings = super::design::settings_from(query)?;
    let found = A::find(&settings).map_err(js_error)?;
    Ok(to_json(&found))
}

impl Explorer {
    /// Take a worker's answer from its JSON: true when taken, false when it is for an
    /// older setting (or none is pending). Unreadable JSON is an error.
    pub(super) fn set_answer<A: CurrentPointAnswer>(
        &mut self,
        json: &str,
    ) -> Result<bool, JsValue> {
        let found: A = serde_json::from_str(json)
            .map_err(|e| js_error(format!("{} from the worker: {e}", A::WHAT)))?;
        let taken = found.give_to(&mut self.session);
        Ok(self.lanes_rebuilt_if(taken))
    }

    /// Find the pending answer here, on the calling thread: true when it changed what is
    /// shown; false, solving nothing, when none is pending.
    pub(super) fn solve_answer_here<A: CurrentPointAnswer>(&mut self) -> Result<bool, JsValue> {
        let taken = A::solve_here(&mut self.session).map_err(js_error)?;
        Ok(self.lanes_rebuilt_if(taken))
    }

    /// `taken`, after rebuilding the travel view's lanes when an answer was taken (it
    /// changes the bot's motion).
    fn lanes_rebuilt_if(&mut self, taken: bool) -> bool {
        if taken {
            self.travel.invalidate();
        }
        taken
    }
}
