//! A calibration's output folder as an export source (`jkrdem export lammps CAL_FOLDER`):
//! the calibration's scene with each free parameter at its posterior mean, put in by
//! the same `--set` path the calibration ran its packings through
//! ([`crate::study::file::StudyFile::with_overrides`]), then read as a study file's set
//! ([`super::source::from_study_file`]).
//!
//! The folder holds `calibration.json` (`name`, `parameters[].name/mean/sd/q025/q975`,
//! `unreachable`, `provenance`). The scene is the folder's `scene.toml` where the
//! calibration copied it there, else the file the provenance names: the study file's
//! folder (`provenance.study_file.path`, as given when it ran) joined with
//! `provenance.inputs.scene`. The set is the scene as written (variant `base`); a
//! calibration flagged unreachable is refused unless forced.

use super::source::{from_study_file, with_pp_surface_energy, ExportSource, Which};
use crate::error::{Error, InvalidParam, Result};
use crate::study::overrides::Override;
use std::path::{Path, PathBuf};

/// The file that makes a folder a calibration's output.
pub const FILE: &str = "calibration.json";

/// Whether `path` is a calibration's output folder (holds [`FILE`]).
pub fn is_calibration(path: &Path) -> bool {
    path.is_dir() && path.join(FILE).is_file()
}

/// One calibrated parameter: the scene key and its posterior summary (the key's units).
#[derive(Debug, Clone, PartialEq)]
pub struct Calibrated {
    /// The dotted key of the scene.
    pub name: String,
    /// Posterior mean: the value exported.
    pub mean: f64,
    /// Posterior sd.
    pub sd: Option<f64>,
    /// 95% interval.
    pub ci95: Option<(f64, f64)>,
    /// `false` where the calibration flagged it not identifiable (its posterior about
    /// its prior); absent: `true`.
    pub identifiable: bool,
}

fn bad(file: &Path, what: String) -> Error {
    Error::Input(format!("{}: {what}: not the output folder of a finished jkrdem calibration", file.display()))
}

/// The calibrated parameters of `calibration.json` (`j`, read from `file`); each mean
/// finite, each name a dotted key.
pub fn parameters(j: &serde_json::Value, file: &Path) -> Result<Vec<Calibrated>> {
    let ps = j.get("parameters").and_then(|p| p.as_array()).filter(|a| !a.is_empty());
    let ps = ps.ok_or_else(|| bad(file, "no parameters".into()))?;
    ps.iter()
        .enumerate()
        .map(|(i, p)| {
            let name =
                p.get("name").and_then(|v| v.as_str()).ok_or_else(|| bad(file, format!("no parameters.{i}.name")))?;
            let mean = p.get("mean").and_then(|v| v.as_f64()).filter(|v| v.is_finite()).ok_or_else(|| {
                let value = p.get("mean").map_or("(absent)".into(), |v| v.to_string());
                InvalidParam::as_written(format!("parameters.{i}.mean"), value, "a finite number")
                    .in_file(file.display())
            })?;
            let f = |k: &str| p.get(k).and_then(|v| v.as_f64()).filter(|v| v.is_finite());
            let ci95 = f("q025").zip(f("q975"));
            let identifiable = p.get("identifiable").and_then(|v| v.as_bool()).unwrap_or(true);
            Ok(Calibrated { name: name.to_string(), mean, sd: f("sd"), ci95, identifiable })
        })
        .collect()
}

/// Where the scene of the calibration in `dir` is: `dir/scene.toml`, else the study
/// file's folder joined with the recorded `scene`.
pub fn scene_path(dir: &Path, j: &serde_json::Value, file: &Path) -> Result<PathBuf> {
    let copy = dir.join("scene.toml");
    if copy.is_file() {
        return Ok(copy);
    }
    let scene = j.pointer("/provenance/inputs/scene").and_then(|v| v.as_str());
    let scene = scene.ok_or_else(|| bad(file, "no provenance.inputs.scene".into()))?;
    let study = j.pointer("/provenance/study_file/path").and_then(|v| v.as_str()).unwrap_or("");
    let path = Path::new(study).parent().unwrap_or(Path::new("")).join(scene);
    if !path.is_file() {
        return Err(Error::Input(format!(
            "{}: the calibration's scene {} (provenance.inputs.scene = \"{scene}\" beside provenance.study_file.path = \"{study}\") cannot be read from here, and the folder holds no scene.toml: run the export from the folder the calibration ran in",
            file.display(),
            path.display()
        )));
    }
    Ok(path)
}

/// `dir/calibration.json`: its path and its contents.
fn load(dir: &Path) -> Result<(PathBuf, serde_json::Value)> {
    let file = dir.join(FILE);
    let text = std::fs::read_to_string(&file).map_err(|e| {
        Error::Input(format!("cannot read {}: {e} (a calibration's output folder holds it)", file.display()))
    })?;
    let j = serde_json::from_str(&text).map_err(|e| Error::Input(format!("{}: not JSON: {e}", file.display())))?;
    Ok((file, j))
}

/// The files an export of the calibration in `dir` reads, for its provenance:
/// `calibration.json` and the scene ([`scene_path`]).
pub fn files_read(dir: &Path) -> Result<Vec<PathBuf>> {
    let (file, j) = load(dir)?;
    let scene = scene_path(dir, &j, &file)?;
    Ok(vec![file, scene])
}

/// Read the set of the calibration in `dir`: its scene with each parameter at its
/// posterior mean, `which` set, `pp_surface_energy` as for a study file. A calibration
/// whose `unreachable` is true (a target no point of the box reaches: its posterior
/// piles at a bound and is no fit) is refused unless `force`.
pub fn read(dir: &Path, which: Which, pp_surface_energy: Option<f64>, force: bool) -> Result<ExportSource> {
    let (file, j) = load(dir)?;
    let unreachable = j.get("unreachable").and_then(|v| v.as_bool()).unwrap_or(false);
    if unreachable && !force {
        return Err(Error::Input(format!(
            "{}: invalid unreachable = true: a target is unreachable within the bounds, so the posterior mean is not a fit (see its warnings); allowed a calibration that reaches every target, or pass --force to export it anyway",
            file.display()
        )));
    }
    let params = parameters(&j, &file)?;
    let scene = scene_path(dir, &j, &file)?;
    let overrides: Vec<Override> =
        params.iter().map(|p| Override { key: p.name.clone(), value: toml::Value::Float(p.mean) }).collect();
    let f = crate::study::file::load(&scene)?;
    if f.kind != "packing" {
        return Err(Error::Input(format!(
            "{}: invalid kind = \"{}\": a calibration's scene is a study file of kind = \"packing\"",
            scene.display(),
            f.kind
        )));
    }
    let f = f.with_overrides(&overrides)?;
    let mut s = from_study_file(&f, which)?;
    with_pp_surface_energy(&mut s, pp_surface_energy)?;
    let name = j.get("name").and_then(|v| v.as_str()).unwrap_or("?");
    let created = j.pointer("/provenance/created_utc").and_then(|v| v.as_str()).unwrap_or("?");
    let values: Vec<String> = params
        .iter()
        .map(|p| {
            let mut v = format!("{} = {:e}", p.name, p.mean);
            if let (Some(sd), Some((lo, hi))) = (p.sd, p.ci95) {
                v.push_str(&format!(" (sd {sd:.3e}, 95% {lo:.4e} .. {hi:.4e})"));
            }
            v
        })
        .collect();
    let mut notes = vec![format!(
        "calibrated set: calibration '{name}' ({}, created {created}{}), posterior means put into the scene {} as --set: {}",
        file.display(),
        if unreachable { ", flagged UNREACHABLE, exported with --force" } else { "" },
        scene.display(),
        values.join("; ")
    )];
    for p in params.iter().filter(|p| !p.identifiable) {
        notes.push(format!(
            "{} is not identifiable from the calibration's targets (its posterior is about its prior): {:e} is the posterior mean over the bounds, not a measurement of it",
            p.name, p.mean
        ));
    }
    if let Some(v) = j.pointer("/provenance/inputs/variant").and_then(|v| v.as_array()).filter(|a| !a.is_empty()) {
        let names: Vec<&str> = v.iter().filter_map(|x| x.get("name").and_then(|n| n.as_str())).collect();
        notes.push(format!(
            "the scene as written (variant base); the calibration's variants {} and their --set values are not in this set",
            names.join(", ")
        ));
    }
    notes.append(&mut s.notes);
    s.notes = notes;
    s.origin = "calibration folder";
    s.path = dir.to_path_buf();
    Ok(s)
}
