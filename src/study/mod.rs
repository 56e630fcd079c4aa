//! Studies: jobs described by a TOML study file, run by `jkrdem run STUDY.toml`.
//! Each kind reads its own sections (see docs/study-files.md) and writes its
//! results into an output folder. [`fit`]: the inversion of measured restitution
//! curves into DEM parameters; [`reduce`]: stiffness-reduction studies; [`sweep`]:
//! impact sweeps.

pub mod file;
pub mod fit;
pub mod reduce;
pub mod reduce_packing;
pub mod spec;
pub mod sweep;
pub mod uq;

pub use file::{load, run_study, StudyOutcome};
