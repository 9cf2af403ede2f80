//! What a user asks for, assembled from the models: all three at one operating point, and
//! frequency sweeps with continuation.

pub mod design;
pub mod hopping;
pub mod inversion;
pub mod orbits;
pub mod point;
pub mod regime;
pub mod sensitivity;
pub mod sweep;
pub mod tracking;
pub mod units;

pub use point::{evaluate_point, BotSummary, FullModel, FullStatus, NMinMethod, PointReport};
pub use sweep::{
    frequency_sweep, frequency_sweep_with_hopping, linear_frequencies, SweepJob, SweepPoint,
};
pub use units::Units;
