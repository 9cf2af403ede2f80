//! The full model's periodic orbit: Fourier collocation with Newton's method (the solver),
//! RK4 shooting (the independent cross-check), the solver's effort budget, the largest
//! shaking amplitude that keeps contact, the hybrid model with flight phases, and the
//! solver's cost by stage.

pub mod adaptive_map;
pub mod arclength;
pub mod collocation;
pub mod contact_limit;
pub mod cost;
pub mod effort;
pub mod floquet;
pub mod hybrid;
pub mod integrated;
pub mod shooting;
pub mod shooting_limit;
pub mod transient;
pub mod variational;

pub use collocation::{periodic_orbit, periodic_orbit_bounded, PeriodicOrbit, Workspaces};
pub use contact_limit::{contact_limit, linear_contact_limit, ContactLimit};
pub use effort::Effort;
pub use shooting::{periodic_orbit_shooting, ShootingOrbit};
