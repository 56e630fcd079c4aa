//! Loading a study file and running it: `kind` selects the job, `name` the output
//! folder (`out/<name>` unless `output` or `--output` says otherwise).

use crate::error::{Error, Result};
use crate::io::{OutputDir, Provenance};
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
}

/// Turn a TOML error into one line: file, line, message.
fn toml_error(path: &Path, text: &str, e: &toml::de::Error) -> Error {
    let line = e.span().map(|s| text[..s.start.min(text.len())].lines().count().max(1));
    let msg = e.message().replace('\n', " ");
    match line {
        Some(l) => Error::Input(format!("{}:{l}: {msg}", path.display())),
        None => Error::Input(format!("{}: {msg}", path.display())),
    }
}

/// Read and check the header keys of a study file.
pub fn load(path: &Path) -> Result<StudyFile> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::Input(format!("cannot read study file {}: {e}", path.display())))?;
    let table: toml::Table = toml::from_str(&text).map_err(|e| toml_error(path, &text, &e))?;
    let key = |k: &str| -> Result<String> {
        match table.get(k) {
            Some(toml::Value::String(s)) => Ok(s.clone()),
            Some(v) => Err(Error::Input(format!("{}: invalid {k} = {v}: allowed a string", path.display()))),
            None => Err(Error::Input(format!("{}: missing key '{k}'", path.display()))),
        }
    };
    let kind = key("kind")?;
    let name = key("name")?;
    if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c)) || name.starts_with('.')
    {
        return Err(Error::Input(format!(
            "{}: invalid name = \"{name}\": allowed letters, digits, '-', '_', '.' (not first)",
            path.display()
        )));
    }
    let output = match table.get("output") {
        None => None,
        Some(toml::Value::String(s)) => Some(PathBuf::from(s)),
        Some(v) => {
            return Err(Error::Input(format!("{}: invalid output = {v}: allowed a string (a folder)", path.display())))
        }
    };
    Ok(StudyFile { path: path.to_path_buf(), text, kind, name, output, table })
}

impl StudyFile {
    /// Deserialize the whole file as `T` (errors as one line with the line number).
    pub fn parse<T: DeserializeOwned>(&self) -> Result<T> {
        toml::from_str(&self.text).map_err(|e| toml_error(&self.path, &self.text, &e))
    }

    /// The folder the study file lives in (relative paths inside it resolve there).
    pub fn base_dir(&self) -> PathBuf {
        self.path.parent().map(Path::to_path_buf).unwrap_or_default()
    }

    /// The inputs as JSON, for provenance records.
    pub fn inputs_json(&self) -> serde_json::Value {
        serde_json::to_value(&self.table).unwrap_or(serde_json::Value::Null)
    }

    /// The output folder: `override_dir`, else the `output` key, else `out/<name>`.
    pub fn output_dir(&self, override_dir: Option<&Path>) -> PathBuf {
        override_dir
            .map(Path::to_path_buf)
            .or_else(|| self.output.clone())
            .unwrap_or_else(|| PathBuf::from("out").join(&self.name))
    }
}

/// What a finished study reports back to the command line.
#[derive(Debug, Clone)]
pub struct StudyOutcome {
    /// The output folder.
    pub output: PathBuf,
    /// Files written.
    pub files: Vec<PathBuf>,
    /// A short human summary.
    pub summary: String,
}

/// Refuse a study file whose `kind` is not `kind` (for `jkrdem reduce`, `jkrdem pack`, ...).
pub fn expect_kind(path: &Path, kind: &str) -> Result<()> {
    let study = load(path)?;
    if study.kind != kind {
        return Err(Error::Input(format!(
            "{}: invalid kind = \"{}\": allowed \"{kind}\" for this command (use jkrdem run for any kind)",
            path.display(),
            study.kind
        )));
    }
    Ok(())
}

/// The study kinds `jkrdem run` knows.
pub const KINDS: &[&str] = &["impact_sweep", "fit", "packing", "reduce", "uncertainty"];

/// Run the study file at `path`. All inputs are checked before the output folder
/// is created, and every file is written atomically.
pub fn run_study(path: &Path, output_override: Option<&Path>, progress: bool) -> Result<StudyOutcome> {
    let study = load(path)?;
    let _ = progress;
    match study.kind.as_str() {
        "impact_sweep" => {
            let spec: super::sweep::SweepStudy = study.parse()?;
            let plan = spec.plan()?;
            let out = OutputDir::create(study.output_dir(output_override))?;
            let prov = Provenance::new(study.kind.clone(), study.inputs_json(), plan.contact_options(), vec![]);
            plan.run(&out, &prov)
        }
        "fit" => run_fit(&study, output_override),
        "packing" => run_pack(&study, output_override, progress),
        "reduce" => {
            let spec: super::reduce::ReduceStudy = study.parse()?;
            super::reduce::run(&spec, &study.output_dir(output_override), study.inputs_json())
        }
        "uncertainty" => super::uq::run_file(path, output_override, progress, None),
        k => Err(Error::Input(format!("{}: invalid kind = \"{k}\": allowed {}", path.display(), KINDS.join(", ")))),
    }
}

/// A fit study: data and settings are checked, and the fit is done, before the output
/// folder is created; then every file is written atomically.
fn run_fit(study: &StudyFile, output_override: Option<&Path>) -> Result<StudyOutcome> {
    use super::fit::report::{fit_data, study_data, study_run, write_outputs};
    let spec = super::fit::FitSpec::from_toml(&study.text, &study.path.display().to_string())?;
    let data = study_data(&spec, &study.base_dir())?;
    let (known, run) = study_run(&spec)?;
    let mut o = fit_data(&data, &known, &run)?;
    let options = serde_json::json!({
        "break_rule": known.rule.name(),
        "damping": "eta_N = alpha sqrt(m* (4/3) E a)",
        "fit": spec.fit,
        "model": "e = Phi(alpha, v / v_c0) of the impact engine (docs/fit.md)",
    });
    let prov = Provenance::new("fit", study.inputs_json(), options, vec![spec.fit.seed]);
    let out = OutputDir::create(study.output_dir(output_override))?;
    o.report.name = spec.name.clone();
    o.report.provenance = Some(prov.clone());
    write_outputs(&o, &out, &prov)?;
    let files = ["fit.json", "fit_curve.csv", "fit.svg", "posterior.csv"]
        .iter()
        .map(|f| out.file(f))
        .filter(|f| f.exists())
        .collect();
    Ok(StudyOutcome { output: out.path().to_path_buf(), files, summary: super::fit::summary_text(&o.report) })
}

/// A packing study: checked, run, then the output folder is created and every file
/// written atomically (a failed run leaves nothing behind).
fn run_pack(study: &StudyFile, output_override: Option<&Path>, progress: bool) -> Result<StudyOutcome> {
    use crate::scene::packing::{deposit, output::summarize, output::write_outputs, PackingSpec};
    let spec: PackingSpec = study.parse()?;
    spec.validate()?;
    let options = packing_contact_options(&spec);
    let prov = Provenance::new("packing", study.inputs_json(), options, vec![spec.deposition.seed]);
    let dep = deposit(&spec, progress)?;
    let sum = summarize(&spec, &dep)?;
    let out = OutputDir::create(study.output_dir(output_override))?;
    write_outputs(&dep, &sum, &out, &prov)?;
    let files = std::fs::read_dir(out.path())
        .map(|d| {
            let mut v: Vec<PathBuf> = d.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.is_file()).collect();
            v.sort();
            v
        })
        .unwrap_or_default();
    let summary = format!(
        "{} particles, Ad = {:.4}: packing fraction {:.4}, coordination number {:.3} ({:.3} without rattlers), {} steps in {:.1} s ({:.3e} particle-steps/s){}",
        sum.count,
        sum.adhesion_number,
        sum.packing_fraction,
        sum.coordination_number,
        sum.coordination_number_no_rattlers,
        sum.steps,
        sum.wall_time,
        sum.particle_steps_per_s,
        if sum.settled { "" } else { "; NOT settled by max_time" }
    );
    Ok(StudyOutcome { output: out.path().to_path_buf(), files, summary })
}

/// The contact-law options of a packing spec, for provenance records.
pub fn packing_contact_options(spec: &crate::scene::packing::PackingSpec) -> serde_json::Value {
    serde_json::json!({
        "normal": "JKR (Marshall 2009 form), model.md §2",
        "break_rule": spec.contact.break_rule.name(),
        "damping": spec.contact.damping,
        "normal_damping": "eta_N = alpha sqrt(m* (4/3) E a)",
        "resistance": spec.contact.resistance,
        "conventions": "docs/contact.md",
        "time_step_factor": spec.run.time_step_factor,
        "time_step": spec.time_step(),
    })
}
