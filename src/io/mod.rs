//! Files in and out: an output folder whose every file is written atomically
//! (temporary file, then rename), provenance records, and CSV readers.

use crate::error::{Error, Result};
use serde::Serialize;
use std::path::{Path, PathBuf};

pub mod provenance;
pub mod table;

pub use provenance::{FileRecord, Provenance};

/// Where a run's results go. Files appear whole or not at all.
#[derive(Debug, Clone)]
pub struct OutputDir {
    path: PathBuf,
}

impl OutputDir {
    /// Create (or reuse) the folder `path`.
    pub fn create(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref().to_path_buf();
        std::fs::create_dir_all(&path)
            .map_err(|e| Error::io(format!("cannot create output folder {}", path.display()), e))?;
        Ok(Self { path })
    }

    /// Create (or reuse) the folder `path` and check that a file can be written in it
    /// (a probe file is written and removed), before any work is done.
    pub fn prepare(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref().to_path_buf();
        std::fs::create_dir_all(&path)
            .map_err(|e| Error::Input(format!("cannot create output folder {}: {e}", path.display())))?;
        let out = Self { path };
        let probe = out.file(&format!(".jkrdem-probe{}", std::process::id()));
        std::fs::write(&probe, b"probe")
            .and_then(|_| std::fs::remove_file(&probe))
            .map_err(|e| Error::Input(format!("cannot write into output folder {}: {e}", out.path.display())))?;
        Ok(out)
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Path of file `name` inside the folder.
    pub fn file(&self, name: &str) -> PathBuf {
        self.path.join(name)
    }

    /// Write `contents` to `name` atomically.
    pub fn write(&self, name: &str, contents: &[u8]) -> Result<PathBuf> {
        let target = self.file(name);
        write_atomic(&target, contents)?;
        Ok(target)
    }

    /// Write `value` as pretty JSON to `name`.
    pub fn write_json<T: Serialize>(&self, name: &str, value: &T) -> Result<PathBuf> {
        let text =
            serde_json::to_string_pretty(value).map_err(|e| Error::Report(format!("cannot serialise {name}: {e}")))?;
        self.write(name, text.as_bytes())
    }
}

/// Write a file atomically: to a temporary sibling, flushed, then renamed over `target`.
pub fn write_atomic(target: &Path, contents: &[u8]) -> Result<()> {
    use std::io::Write;
    let dir = target.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let name = target.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp{}", std::process::id()));
    let ctx = |what: &str| format!("cannot {what} {}", target.display());
    let mut f = std::fs::File::create(&tmp).map_err(|e| Error::io(ctx("write"), e))?;
    f.write_all(contents).map_err(|e| Error::io(ctx("write"), e))?;
    f.sync_all().map_err(|e| Error::io(ctx("flush"), e))?;
    drop(f);
    std::fs::rename(&tmp, target).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        Error::io(ctx("rename into"), e)
    })
}
