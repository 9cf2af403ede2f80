//! The physics: parameters and their ranges (one registry of every setting), dimensionless
//! groups, the paper's asymptotic result, the loaded-equilibrium linearisation and the full
//! model's right-hand side.
//!
//! Everything here is closed form or a plain function; the periodic orbit itself is solved
//! in [`crate::orbit`]. The equations are those of `docs/MODEL.md`, sections "Parameters and
//! units" to "Contact condition".

pub mod asymptotic;
pub mod groups;
pub mod loaded;
pub mod params;
pub mod registry;
pub mod rhs;

pub use crate::numerics::complex::Complex;
pub use asymptotic::{inversion_frequency, w_star};
pub use groups::{velocity_scale_mm_s, Groups};
pub use loaded::{inversion_frequency_loaded, loaded_equilibrium, w_star_loaded};
pub use params::{Amplitude, BotParams, BotUi, Drive, ParamSpec};
pub use registry::{Setting, SettingKey, Slider, SETTINGS};
pub use rhs::Model;
