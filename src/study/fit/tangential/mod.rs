//! Calibration of the tangential contact parameters from oblique impacts (issue 14):
//! friction `mu`, the tangential damping `alpha_t`, the rolling stiffness factor and
//! the critical rolling angle, fitted to measured tangential restitution, rebound
//! angle and/or rebound spin against the impact angle, with the normal law fixed
//! (docs/fit.md, "The tangential fit").
//!
//! What the data can carry: without adhesion an impact slides throughout above
//! `atan((7/2) mu (1 + e_n))`, where `e_t = 1 - mu (1 + e_n) / tan(angle)` depends on
//! `mu` alone: the plateau fixes `mu`. The micro-slip region at smaller angles carries
//! the tangential spring and dashpot. The rolling couple scales with the pull-off
//! force and acts on the spin only weakly (not at all without adhesion). The fit
//! reports this per parameter (linearised sd, profile, posterior against the flat
//! prior) and flags what the data leave to the bounds.
//!
//! Modules: [`data`] (the measurement file), [`problem`] (free parameters, residuals
//! through [`crate::scene::oblique`]), [`analysis`] (least squares, covariance,
//! profiles, posterior, identifiability, misfit: the normal fit's
//! [`super::lsq`], [`crate::numerics::mcmc`] and [`super::misfit`] in any dimension), [`synth`]
//! (the shipped synthetic set), [`study`] (the study kind `fit_oblique` and its
//! outputs).

pub mod analysis;
pub mod data;
pub mod problem;
pub mod study;
pub mod synth;

pub use analysis::{fit, TangentialFit, TangentialSettings};
pub use data::{ObliqueData, Observable, Series};
pub use problem::{FixedLaw, FreeParam, Param, TangentialProblem};
pub use study::plan;
