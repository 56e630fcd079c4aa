//! Provenance: what produced an output, recorded in every JSON report, as the first
//! comment line of every CSV and SVG file, and in the header of `packing.xyz`.

use crate::error::{Error, Result};
use serde::Serialize;
use sha2::{Digest, Sha256};
use std::path::Path;

/// The commit the tool was built from (`git rev-parse HEAD` at build time), if it was
/// built from a git checkout.
pub const COMMIT: Option<&str> = option_env!("JKRDEM_GIT_COMMIT");

/// A file that was read, with its SHA-256 checksum.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct FileRecord {
    /// The path as given (relative paths as the user wrote them).
    pub path: String,
    /// SHA-256 of its bytes, hexadecimal.
    pub sha256: String,
}

impl FileRecord {
    /// Record the file at `path` (read to checksum it).
    pub fn of(path: &Path) -> Result<Self> {
        let bytes = std::fs::read(path).map_err(|e| Error::Input(format!("cannot read {}: {e}", path.display())))?;
        Ok(Self::of_bytes(path, &bytes))
    }

    /// Record `bytes` read from `path`.
    ///
    /// ```
    /// let r = jkrdem::io::FileRecord::of_bytes("a.csv".as_ref(), b"abc");
    /// assert_eq!(r.sha256, "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    /// ```
    pub fn of_bytes(path: &Path, bytes: &[u8]) -> Self {
        let digest = Sha256::digest(bytes);
        let sha256 = digest.iter().map(|b| format!("{b:02x}")).collect();
        Self { path: path.display().to_string(), sha256 }
    }
}

/// What produced an output.
#[derive(Debug, Clone, Serialize)]
pub struct Provenance {
    /// Always `jkrdem`.
    pub tool: &'static str,
    /// Tool version.
    pub version: &'static str,
    /// The git commit of the build, when built from a checkout.
    pub commit: Option<&'static str>,
    /// When the job was planned, UTC, RFC 3339.
    pub created_utc: String,
    /// The study kind or command that ran.
    pub job: String,
    /// The study file, with its checksum (absent for command-line jobs).
    pub study_file: Option<FileRecord>,
    /// Every data, posterior or other file the job read, with its checksum.
    pub files_read: Vec<FileRecord>,
    /// The inputs as read (study file contents, or command-line parameters).
    pub inputs: serde_json::Value,
    /// Contact-law options in force (break rule, damping convention, integrator).
    pub contact_options: serde_json::Value,
    /// Random seeds used (empty for deterministic jobs).
    pub seeds: Vec<u64>,
    /// The study file's values replaced on the command line (`--set KEY=VALUE`), in
    /// order; `inputs` already holds them.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub overrides: Vec<String>,
    /// Threads of the run (rayon's pool, `--threads`; a packing's team takes at most
    /// its part count of them). Recorded only: results do not depend on it, and it
    /// enters no store key.
    pub threads: usize,
}

impl Provenance {
    /// A record for `job` with its inputs and contact options, created now.
    pub fn new(
        job: impl Into<String>,
        inputs: serde_json::Value,
        contact_options: serde_json::Value,
        seeds: Vec<u64>,
    ) -> Self {
        Self {
            tool: "jkrdem",
            version: crate::VERSION,
            commit: COMMIT,
            created_utc: humantime::format_rfc3339_seconds(std::time::SystemTime::now()).to_string(),
            job: job.into(),
            study_file: None,
            files_read: vec![],
            inputs,
            contact_options,
            seeds,
            overrides: vec![],
            threads: rayon::current_num_threads(),
        }
    }

    /// The same record, naming the study file it came from.
    pub fn with_study_file(mut self, f: FileRecord) -> Self {
        self.study_file = Some(f);
        self
    }

    /// Record the `--set` overrides of the study file.
    pub fn with_overrides(mut self, overrides: Vec<String>) -> Self {
        self.overrides = overrides;
        self
    }

    /// Record one more file read.
    pub fn read_file(&mut self, path: &Path) -> Result<()> {
        self.files_read.push(FileRecord::of(path)?);
        Ok(())
    }

    /// One line of JSON, for a `# provenance: ...` comment.
    pub fn one_line(&self) -> String {
        // Strings, integers and a `serde_json::Value` tree (which holds no NaN): this
        // cannot fail.
        serde_json::to_string(self).expect("provenance is plain JSON")
    }

    /// The CSV comment line `# provenance: {...}\n`.
    pub fn csv_comment(&self) -> String {
        format!("# provenance: {}\n", self.one_line())
    }
}
