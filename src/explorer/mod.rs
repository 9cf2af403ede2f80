//! The explorer's state and everything it shows, computed without any browser type: the
//! settings, the URL query both ways, the read-outs with their text, and the session that
//! turns valid settings into curves, read-outs and the bot's motion.

pub mod current_hybrid;
pub mod current_point;
pub mod current_retry;
pub mod full_curve;
pub mod hopping;
pub mod lanes;
pub mod map_key;
pub mod pins;
pub mod presets;
pub mod query;
pub mod readouts;
pub mod session;

pub use crate::format::speak_speed;
pub use full_curve::{
    AxisGap, FullCurve, FullCurveError, FullCurveKey, FullPointRecord, ParameterAxis, SweepShare,
};
pub use readouts::{Direction, HoverStatus, HoverValues, Readout, ReadoutValue, Readouts};
pub use session::*;
// The settings every page state is made of, which the jobs layer owns (the CLI runs on
// them too).
pub use crate::jobs::settings::{AmplitudeMode, ControlValues, FieldValue, Settings};
pub use crate::jobs::settings::{DEFAULT_ETA, DEFAULT_FREQ_HZ};
pub use crate::jobs::vary::{settings_at, ParameterRange, VariedParameter, VaryError};
