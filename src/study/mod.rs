//! Studies: jobs described by a TOML study file, run by `jkrdem run STUDY.toml`.
//! Each kind reads its own sections (see docs/study-files.md) and writes its
//! results into an output folder.

pub mod file;
pub mod spec;
pub mod sweep;
pub mod uq;

pub use file::{load, run_study, StudyOutcome};
