//! What the command line and the page both run, without any browser type: the settings
//! they run on, one parameter varied over a range, curves against a parameter, the design
//! map over two parameters, the speed optimiser and the orbit family around the folds of a resonance.
//!
//! The CLI runs these on threads; the page runs them in Web Workers, one share at a time
//! (the records that cross to the page are encoded in `wasm::wire`).

pub mod axis;
pub mod branches;
pub mod map;
pub mod optimize;
pub mod settings;
pub mod vary;

pub use axis::{axis_csv, axis_points, AxisError};
pub use settings::{AmplitudeMode, ControlValues, FieldValue, Settings};
pub use vary::{settings_at, ParameterRange, VariedParameter, VaryError};
