//! Calibration of DEM parameters to bulk packing measurements (`kind = "calibrate"`,
//! docs/calibration.md): the inverse of the packing study. A packing scene, free
//! parameters (dotted keys of the scene file, put in as `--set` overrides), measured
//! targets (packing fraction, coordination number, ... of one or more scene variants):
//! a space-filling start, Gaussian-process emulators of each targeted observable, the
//! posterior by MCMC with the emulator variance, the seed noise and the measurement sd
//! in the likelihood, and packings added where the posterior is and the emulators are
//! unsure, until the budget is spent or the posterior stops moving.
//!
//! [`spec`] reads and checks the file, [`targets`] the measurements, [`observables`]
//! names what a packing gives, [`posterior`] the likelihood and its sampling.

pub mod observables;
pub mod posterior;
pub mod spec;
pub mod targets;
