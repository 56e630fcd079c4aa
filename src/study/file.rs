//! Reading a study file: its header keys (`kind`, `name`, `output`), a check for old
//! spellings, and typed parsing of the whole file with one-line errors.

use crate::error::{Error, InvalidParam, Result};
use crate::io::{FileRecord, Provenance};
use serde::de::DeserializeOwned;
use std::path::{Path, PathBuf};

/// A study file read from disk, not yet interpreted beyond its header keys.
#[derive(Debug, Clone)]
pub struct StudyFile {
    /// Where it was read from.
    pub path: PathBuf,
    /// Its text.
    pub text: String,
    /// The `kind` key: which job it describes.
    pub kind: String,
    /// The `name` key: names the output folder.
    pub name: String,
    /// The `output` key, if any: the output folder.
    pub output: Option<PathBuf>,
    /// The whole file as a TOML table.
    pub table: toml::Table,
    /// The `--set KEY=VALUE` overrides in force (already in `table` and `text`).
    pub overrides: Vec<String>,
    /// The file as read from disk, with its checksum (before any override).
    pub record: FileRecord,
}

/// Turn a TOML error into one line: file, line, the key the user wrote there
/// (`section.key`, when the line is `key = value`), message.
fn toml_error(path: &Path, text: &str, e: &toml::de::Error) -> Error {
    let start = e.span().map(|s| s.start.min(text.len()));
    let line = start.map(|s| text.get(..s).map_or(1, |t| t.lines().count().max(1)));
    let msg = e.message().replace('\n', " ");
    let key = line.and_then(|l| key_at(text, l)).map(|k| format!("invalid {k}: ")).unwrap_or_default();
    match line {
        Some(l) => Error::Input(format!("{}:{l}: {key}{msg}", path.display())),
        None => Error::Input(format!("{}: {msg}", path.display())),
    }
}

/// The dotted key set on line `line` (1-based) of `text`, if that line is `key = value`:
/// the key prefixed with the last `[section]` header above it.
fn key_at(text: &str, line: usize) -> Option<String> {
    let lines: Vec<&str> = text.lines().collect();
    let here = lines.get(line.checked_sub(1)?)?;
    let (k, _) = here.split_once('=')?;
    let k = k.trim();
    if k.is_empty() || k.starts_with('#') || k.starts_with('[') || k.contains(char::is_whitespace) {
        return None;
    }
    let section = lines[..line - 1].iter().rev().find_map(|l| {
        let t = l.trim();
        (t.starts_with('[') && !t.starts_with("[["))
            .then(|| t.trim_matches(|c| c == '[' || c == ']').trim().to_string())
    });
    Some(match section {
        Some(s) if !s.is_empty() => format!("{s}.{k}"),
        _ => k.to_string(),
    })
}

/// Read a study file, check its header keys and refuse old spellings.
pub fn load(path: &Path) -> Result<StudyFile> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::Input(format!("cannot read study file {}: {e}", path.display())))?;
    parse(path, text)
}

/// [`load`] for text already read (`path` names it in errors and anchors relative paths).
pub fn parse(path: &Path, text: String) -> Result<StudyFile> {
    let table: toml::Table = toml::from_str(&text).map_err(|e| toml_error(path, &text, &e))?;
    let key = |k: &str| -> Result<String> {
        match table.get(k) {
            Some(toml::Value::String(s)) => Ok(s.clone()),
            Some(v) => Err(InvalidParam::as_written(k, v, "a string").in_file(path.display()).into()),
            None => Err(Error::Input(format!("{}: missing key '{k}'", path.display()))),
        }
    };
    let kind = key("kind")?;
    let name = key("name")?;
    if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c)) || name.starts_with('.')
    {
        let allowed = "letters, digits, '-', '_', '.' (not first)";
        return Err(InvalidParam::as_written("name", format!("\"{name}\""), allowed).in_file(path.display()).into());
    }
    let output = match table.get("output") {
        None => None,
        Some(toml::Value::String(s)) => Some(PathBuf::from(s)),
        Some(v) => {
            return Err(InvalidParam::as_written("output", v, "a string (a folder)").in_file(path.display()).into())
        }
    };
    super::legacy::check(&table, &path.display().to_string())?;
    let record = FileRecord::of_bytes(path, text.as_bytes());
    Ok(StudyFile { path: path.to_path_buf(), text, kind, name, output, table, overrides: vec![], record })
}

impl StudyFile {
    /// The file with `overrides` put in (`--set`): the table and the text the kind parses
    /// both carry them, and the provenance records them. No overrides: the file as it is.
    pub fn with_overrides(mut self, overrides: &[super::overrides::Override]) -> Result<Self> {
        if overrides.is_empty() {
            return Ok(self);
        }
        for o in overrides {
            o.apply(&mut self.table)?;
        }
        let text = toml::to_string(&self.table)
            .map_err(|e| Error::Input(format!("{}: cannot apply --set: {e}", self.path.display())))?;
        let mut out = parse(&self.path, text)?;
        out.overrides = overrides.iter().map(super::overrides::Override::text).collect();
        out.record = self.record;
        Ok(out)
    }

    /// Deserialize the whole file as `T` (errors as one line with the line number).
    pub fn parse<T: DeserializeOwned>(&self) -> Result<T> {
        toml::from_str(&self.text).map_err(|e| toml_error(&self.path, &self.text, &e))
    }

    /// The folder the study file lives in (relative paths inside it resolve there).
    pub fn base_dir(&self) -> PathBuf {
        self.path.parent().map(Path::to_path_buf).unwrap_or_default()
    }

    /// The inputs as JSON, for provenance records.
    pub fn inputs_json(&self) -> Result<serde_json::Value> {
        serde_json::to_value(&self.table)
            .map_err(|e| Error::Report(format!("cannot record the inputs of {}: {e}", self.path.display())))
    }

    /// The provenance record of a study of this file.
    pub fn provenance(&self, contact_options: serde_json::Value, seeds: Vec<u64>) -> Result<Provenance> {
        Ok(Provenance::new(self.kind.clone(), self.inputs_json()?, contact_options, seeds)
            .with_study_file(self.record.clone())
            .with_overrides(self.overrides.clone()))
    }

    /// The output folder: `override_dir`, else the `output` key, else `out/<name>`.
    pub fn output_dir(&self, override_dir: Option<&Path>) -> PathBuf {
        override_dir
            .map(Path::to_path_buf)
            .or_else(|| self.output.clone())
            .unwrap_or_else(|| PathBuf::from("out").join(&self.name))
    }
}
