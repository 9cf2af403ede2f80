//! bristlebot: locomotion of a bristle bot on a vertically vibrating shaker.
//!
//! A pure solver core (no browser types) for the model of Cicconofri, Becker, Noselli,
//! DeSimone and Zimmermann, "The inversion of motion of bristle bots: analytical and
//! experimental analysis", in layers that depend only downward:
//!
//! - [`model`]: parameters, dimensionless groups, the paper's asymptotic w* and f_inv, the
//!   loaded-equilibrium linearisation, the full model's right-hand side;
//! - [`error`] and [`mod@format`], below every layer: the typed errors, and the one number
//!   formatter (CSV cells, messages, read-outs, chart labels);
//! - `numerics` (crate-private): Fourier grids, LU, complex numbers, RK4;
//! - [`orbit`]: the full model's periodic orbit (collocation, checked by shooting), the
//!   contact limit;
//! - [`report`]: all three models at a point, frequency sweeps;
//! - [`draw`]: the charts and the animated bot, with plotters on any backend;
//! - [`jobs`]: what the command line and the page both run: the settings, curves against
//!   any parameter, the design map, the orbit family around the folds;
//! - [`cli`]: command-line parsing;
//! - [`explorer`]: the page's state, URL query and read-outs;
//! - `wasm` (wasm32 only): the one browser-facing module.
//!
//! The equations are stated in `docs/MODEL.md`, the way they are solved in its section
//! "Numerical method".

// `!(x > 0.0)` is used on purpose throughout: unlike `x <= 0.0` it is also true for NaN,
// which is how every check here rejects NaN along with out-of-range values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod cli;
pub mod draw;
pub mod error;
pub mod explorer;
pub mod format;
pub mod jobs;
pub mod model;
pub(crate) mod numerics;
pub mod orbit;
pub mod report;
#[cfg(target_arch = "wasm32")]
pub mod wasm;

pub use error::{ParamError, SolveError};
pub use model::params::{Amplitude, BotParams, Drive};
