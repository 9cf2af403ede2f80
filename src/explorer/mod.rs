//! The explorer's state and everything it shows, computed without any browser type: the
//! settings, the URL query both ways, the read-outs, and the session that turns valid
//! settings into curves, read-outs and the bot's motion.

pub mod query;
pub mod readouts;
pub mod session;
pub mod settings;

pub use readouts::{speak_speed, HoverValues, Readouts};
pub use session::*;
pub use settings::{AmplitudeMode, Settings, DEFAULT_ETA, DEFAULT_FREQ_HZ};
