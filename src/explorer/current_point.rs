//! The current point solved elsewhere: where the session's own solve of the current point
//! is not the last word (contact lost: the hybrid model's motion; not converged at the
//! interactive effort: the CLI's answer), the session waits for an answer found by a worker
//! or, without workers, on the calling thread. One [`CurrentPointAnswer`] per such answer:
//! whether the session waits for it, how it is found, and how the session takes it.

use super::current_hybrid::{current_hybrid_for, CurrentHybrid};
use super::current_retry::{current_retry_for, CurrentRetry};
use super::session::Session;
use crate::error::ParamError;
use crate::jobs::settings::Settings;
use serde::de::DeserializeOwned;
use serde::Serialize;

/// An answer about the current point found away from the session (it crosses as JSON),
/// taken only for the point it was found at.
pub trait CurrentPointAnswer: Serialize + DeserializeOwned {
    /// What the answer is, for messages about one that does not read ("hybrid motion").
    const WHAT: &'static str;

    /// Whether `session`'s current point waits for this answer.
    fn pending(session: &Session) -> bool;

    /// Find the answer at the current point of `settings` (a worker's job: from a tenth
    /// of a second to seconds).
    fn find(settings: &Settings) -> Result<Self, ParamError>;

    /// Give the answer to `session`: true when taken (it was pending and is for the
    /// current point), false, changing nothing, otherwise.
    fn give_to(&self, session: &mut Session) -> bool;

    /// Find the answer for `session`'s current point here, on the calling thread, and give
    /// it to the session: true when taken; false, solving nothing, when none is pending.
    fn solve_here(session: &mut Session) -> Result<bool, ParamError> {
        if !Self::pending(session) {
            return Ok(false);
        }
        let found = Self::find(session.settings())?;
        Ok(found.give_to(session))
    }
}

/// The hybrid model's motion where the current point loses contact.
impl CurrentPointAnswer for CurrentHybrid {
    const WHAT: &'static str = "hybrid motion";

    fn pending(session: &Session) -> bool {
        session.hybrid_pending()
    }

    fn find(settings: &Settings) -> Result<Self, ParamError> {
        current_hybrid_for(settings)
    }

    fn give_to(&self, session: &mut Session) -> bool {
        session.apply_hybrid(self)
    }
}

/// The CLI's answer where the current point is not converged at the interactive effort.
impl CurrentPointAnswer for CurrentRetry {
    const WHAT: &'static str = "retried point";

    fn pending(session: &Session) -> bool {
        session.retry_pending()
    }

    fn find(settings: &Settings) -> Result<Self, ParamError> {
        current_retry_for(settings)
    }

    fn give_to(&self, session: &mut Session) -> bool {
        session.apply_retry(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::explorer::query::parse_query;

    /// The hopping bot of the page's hopping tests (mu 1 s/m, eta 1) at `f` Hz.
    fn hopping_session(f: &str) -> Session {
        let (settings, warnings) = parse_query(&format!("?mu=1&eta=1&f={f}"));
        assert!(warnings.is_empty(), "{warnings:?}");
        Session::new(settings).expect("valid settings")
    }

    /// Solved here, the pending answer is taken once; found for another point, it is not.
    #[test]
    fn an_answer_is_taken_once_and_only_at_its_point() {
        let mut session = hopping_session("20");
        assert!(CurrentHybrid::pending(&session));
        let found = CurrentHybrid::find(session.settings()).expect("valid settings");
        let mut other = hopping_session("22");
        assert!(
            !found.give_to(&mut other),
            "an answer for f = 20 Hz at 22 Hz"
        );
        assert_eq!(CurrentHybrid::solve_here(&mut session).ok(), Some(true));
        assert!(!CurrentHybrid::pending(&session));
        assert_eq!(CurrentHybrid::solve_here(&mut session).ok(), Some(false));
        assert!(!found.give_to(&mut session), "nothing is pending any more");
    }
}
