//! What every study kind shares: the planned [`Study`] it returns, the [`RunOptions`]
//! it is planned with and the [`StudyOutcome`] it reports. A leaf: it knows no kind;
//! the table of kinds ([`KINDS`](crate::study::KINDS)) and the dispatch live in
//! `kind.rs`, the one file that knows every kind.

use super::shard::Shard;
use crate::error::Result;
use crate::io::OutputDir;
use crate::observe::Observer;
use std::path::PathBuf;

/// What a finished study reports back.
#[derive(Debug, Clone)]
pub struct StudyOutcome {
    /// The output folder.
    pub output: PathBuf,
    /// Files written.
    pub files: Vec<PathBuf>,
    /// A short human summary.
    pub summary: String,
    /// Warnings the user must see (the command line prints them on stderr).
    pub warnings: Vec<String>,
}

/// How to run a study file: options of the run, not of the study.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// The output folder (default: the file's `output`, else `out/<name>`).
    pub output: Option<PathBuf>,
    /// Run only one share of the samples (uncertainty studies).
    pub shard: Option<Shard>,
    /// Merge the shards in the output folder instead of running (uncertainty studies).
    pub merge: bool,
    /// Refuse a file of any other kind (for `jkrdem fit`, `pack`, `reduce`).
    pub expect_kind: Option<&'static str>,
    /// Replace the results of another study in the output folder (default: refuse).
    pub overwrite: bool,
    /// The memory limit studies are checked against at plan time.
    pub budget: super::budget::Budget,
    /// Values of the study file replaced by dotted key before planning (`--set`).
    pub overrides: Vec<super::overrides::Override>,
}

impl RunOptions {
    /// Options that write into the folder `dir`.
    ///
    /// ```
    /// let o = jkrdem::study::RunOptions::into_dir("out/x");
    /// assert_eq!(o.output.as_deref(), Some(std::path::Path::new("out/x")));
    /// ```
    pub fn into_dir(dir: impl Into<PathBuf>) -> Self {
        Self { output: Some(dir.into()), ..Self::default() }
    }
}

/// A checked study, ready to run.
pub trait Study {
    /// Run it, telling `obs` of the progress, and write the results into `out`.
    fn run(&self, out: &OutputDir, obs: &dyn Observer) -> Result<StudyOutcome>;

    /// What the run will compute and need, estimated without running (`jkrdem check`).
    /// Default: the work is not estimated for this kind.
    fn work(&self) -> super::work::Work {
        super::work::Work::named("not estimated for this kind")
    }
}
