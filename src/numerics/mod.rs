//! General numerics, importing nothing physical (only [`crate::error`] and one
//! another): stable hashes and seeds ([`hash`]), parameter distributions ([`dist`]),
//! sampling designs ([`design`]), summary statistics ([`stats`]), Sobol' indices
//! ([`sobol`]), a Gaussian-process emulator ([`emulator`]), bounded least squares
//! ([`lsq`]) and an ensemble MCMC sampler ([`mcmc`]). The calibration, fit and
//! uncertainty study kinds build on them.

pub mod design;
pub mod dist;
pub mod emulator;
pub mod hash;
pub mod lsq;
pub mod mcmc;
pub mod sobol;
pub mod stats;
