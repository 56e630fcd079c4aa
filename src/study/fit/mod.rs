//! Inversion of a measured normal restitution curve `e(v)` into JKR-DEM parameters
//! (issue 3; model.md §5, §6).
//!
//! By the self-similarity of model.md §5 the impact problem in scaled form depends on
//! the damping coefficient `alpha`, the break rule and `v / V` only, so
//!
//! `e(v) = Phi(alpha, v / v_c0)`, with `v_c0 = sqrt(2 W / m*) = C gamma^(5/6) E^(-1/3)`
//!
//! the undamped sticking velocity (`C` set by `rho`, `R` and the partner). The data
//! therefore determine `alpha` and `v_c0` (equivalently the combination
//! `K = gamma^(5/6) E^(-1/3)`), never `gamma` and `E` apart: the user chooses the
//! modulus (or a reduction `lambda`) and the surface energy follows.
//!
//! Modules: [`data`] (the measurement file), [`known`] (known properties and the
//! `v_c0 <-> gamma` map), [`master`] (the master table of `Phi`), [`curve`] (the
//! curve evaluator: table or direct), [`problem`] (weighted residuals), [`staged`]
//! (the paper's step-by-step inversion), [`lsq`] (multi-start Nelder-Mead, covariance,
//! profiles, on [`crate::numerics::lsq`]), the ensemble sampler
//! [`crate::numerics::mcmc`], [`derive`](mod@derive) (the reduced parameter set),
//! [`misfit`] (honest reporting), [`thornton_ning`] (the pseudo-experiment),
//! [`synth`] (the shipped synthetic sets), [`spec`] (the study file), [`report`]
//! (outputs), [`kind`] (the study kind); [`tangential`]: the tangential fit from
//! oblique impacts (study kind `fit_oblique`), on the same least squares, sampler and
//! misfit tests.

pub mod curve;
pub mod data;
pub mod derive;
pub mod kind;
pub mod known;
pub mod lsq;
pub mod master;
pub mod misfit;
pub mod output;
pub mod problem;
pub mod report;
pub mod spec;
pub mod staged;
pub mod synth;
pub mod tangential;
pub mod thornton_ning;

pub use data::{FitData, Measured};
pub use kind::plan;
pub use known::KnownProperties;
pub use output::{quick_fit_into, run_fit_study, summary_text};
pub use report::{quick_fit, FitReport};
pub use spec::FitSpec;
