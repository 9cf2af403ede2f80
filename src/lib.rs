//! bristlebot: locomotion of a bristle bot on a vertically vibrating shaker.
//!
//! A pure solver core (no browser types) for the model of Cicconofri, Becker, Noselli,
//! DeSimone and Zimmermann, "The inversion of motion of bristle bots: analytical and
//! experimental analysis": the paper's asymptotic mean velocity w* and inversion frequency
//! ([`asymptotic`]), the linearisation about the loaded equilibrium that holds at finite eps
//! ([`loaded`]), and the full nonlinear model's periodic orbit ([`collocation`], checked
//! against [`shooting`]). The only browser-facing module is [`wasm`].

// `!(x > 0.0)` is used on purpose throughout: unlike `x <= 0.0` it is also true for NaN,
// which is how every check here rejects NaN along with out-of-range values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod animation;
pub mod asymptotic;
pub mod chart;
pub mod cli;
pub mod collocation;
pub mod complex;
pub mod contact;
pub mod error;
pub mod explorer;
pub mod fourier;
pub mod groups;
pub mod loaded;
pub mod lu;
pub mod model;
pub mod params;
pub mod point;
pub mod query;
pub mod rk4;
pub mod shooting;
pub mod sweep;
pub mod wasm;

pub use error::{ParamError, SolveError};
pub use params::{Amplitude, BotParams, Drive};
