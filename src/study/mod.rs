//! Studies: jobs described by a TOML study file, run by `jkrdem run STUDY.toml`.
//! Each kind reads its own sections (see docs/study-files.md) and writes its
//! results into an output folder.

pub mod file;
pub mod reduce;
pub mod spec;
pub mod sweep;

pub use file::{load, run_study, StudyOutcome};
