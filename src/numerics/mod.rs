//! Numerical building blocks, one method per file, private to the crate: Fourier grids and
//! spectral differentiation, dense LU, complex arithmetic, classical RK4.

pub(crate) mod complex;
pub(crate) mod fourier;
pub(crate) mod lu;
pub(crate) mod rk4;
