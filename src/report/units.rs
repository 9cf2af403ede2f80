//! The units in which mean velocities are shown: the paper's normalised w or mm/s.

use serde::Serialize;

/// Units of a mean velocity on the charts and in exports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Units {
    /// The paper's normalised mean velocity ⟨w⟩.
    Normalised,
    /// Dimensional mean speed [mm/s].
    MmPerS,
}

impl Units {
    pub fn axis_title(self) -> &'static str {
        match self {
            Units::Normalised => "normalised mean velocity ⟨w⟩",
            Units::MmPerS => "mean speed (mm/s)",
        }
    }
}
