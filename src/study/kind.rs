//! The table of study kinds and the dispatch: the one file that knows every kind.
//! A kind *plans* a study file (every input checked, data files read, nothing run), the
//! planned [`Study`] (the shared interface, [`interface`](super::interface)) *runs* with
//! an [`Observer`] (progress, cancellation) and *writes* its results into an output
//! folder that was checked writable before any work. One table, [`KINDS`], maps the
//! `kind` key to its planner; every study ends in [`finish`], which writes its page.
//!
//! ```no_run
//! use jkrdem::observe::Silent;
//! use jkrdem::study::{run_study, RunOptions};
//! let outcome = run_study("studies/quickstart.toml".as_ref(), &RunOptions::default(), &Silent).unwrap();
//! println!("{}", outcome.summary);
//! ```

use super::file::{load, StudyFile};
use super::interface::{RunOptions, Study, StudyOutcome};
use crate::error::{InvalidParam, Result};
use crate::io::OutputDir;
use crate::observe::Observer;
use std::path::Path;

/// One kind of study: its `kind` key, a line of help, and its planner.
pub struct Kind {
    /// The `kind` key.
    pub name: &'static str,
    /// What it does, in a line.
    pub about: &'static str,
    /// Check a study file of this kind (nothing is run or written).
    pub plan: fn(&StudyFile, &RunOptions) -> Result<Box<dyn Study>>,
}

/// Every study kind `jkrdem run` knows.
pub const KINDS: &[Kind] = &[
    Kind { name: "impact_sweep", about: "e(v) over a grid of speeds and parameters", plan: super::sweep::plan },
    Kind { name: "fit", about: "damping and adhesion fitted to restitution data", plan: super::fit::plan },
    Kind {
        name: "fit_oblique",
        about: "friction and rolling fitted to oblique-impact data",
        plan: super::fit::tangential::plan,
    },
    Kind { name: "packing", about: "one deposition packing and its structure", plan: super::packing::plan },
    Kind { name: "oblique", about: "oblique particle-wall impacts over angles and speeds", plan: super::oblique::plan },
    Kind { name: "reduce", about: "how far the stiffness can be reduced", plan: super::reduce::plan },
    Kind {
        name: "adhesion_sweep",
        about: "packing fraction and coordination number against the adhesion number",
        plan: super::adhesion::plan,
    },
    Kind { name: "uncertainty", about: "parameter uncertainty propagated to observables", plan: super::uq::plan },
    Kind {
        name: "calibrate",
        about: "DEM parameters calibrated to bulk packing measurements",
        plan: super::calibrate::plan,
    },
];

/// A planned study and its output folder (created and checked writable).
pub struct Planned {
    /// The study file.
    pub file: StudyFile,
    /// The checked study.
    pub study: Box<dyn Study>,
    /// Where its results go.
    pub out: OutputDir,
}

/// Read and check the study file at `path`, then prepare its output folder: every
/// input error is found here, before any computation.
pub fn plan_study(path: &Path, opts: &RunOptions) -> Result<Planned> {
    let (file, study) = plan_only(path, opts)?;
    let out = OutputDir::prepare_for(file.output_dir(opts.output.as_deref()), &file.kind, &file.name, opts.overwrite)?;
    Ok(Planned { file, study, out })
}

/// Read and check the study file at `path` and plan it, creating and writing nothing
/// (the output folder is neither created nor checked): what `jkrdem check` runs.
pub fn plan_only(path: &Path, opts: &RunOptions) -> Result<(StudyFile, Box<dyn Study>)> {
    let file = load(path)?.with_overrides(&opts.overrides)?;
    if let Some(k) = opts.expect_kind {
        if file.kind != k {
            let allowed = format!("\"{k}\" for this command (use jkrdem run for any kind)");
            return Err(InvalidParam::as_written("kind", format!("\"{}\"", file.kind), allowed)
                .in_file(path.display())
                .into());
        }
    }
    let kind = KINDS.iter().find(|k| k.name == file.kind).ok_or_else(|| {
        let names: Vec<&str> = KINDS.iter().map(|k| k.name).collect();
        InvalidParam::new("kind", format!("\"{}\"", file.kind), names.join(", "))
    })?;
    if (opts.shard.is_some() || opts.merge) && kind.name != "uncertainty" {
        return Err(InvalidParam::new(
            "kind",
            format!("\"{}\"", file.kind),
            "\"uncertainty\" (shards and merge are for uncertainty studies)",
        )
        .into());
    }
    let study = (kind.plan)(&file, opts)?;
    Ok((file, study))
}

/// Plan and run the study file at `path`. All inputs and the output folder are checked
/// before the work starts, and every file is written atomically.
/// Every study finishes here: its page, `report.html`, is written last
/// ([`finish`]).
pub fn run_study(path: &Path, opts: &RunOptions, obs: &dyn Observer) -> Result<StudyOutcome> {
    let p = plan_study(path, opts)?;
    finish(p.study.run(&p.out, obs)?)
}

/// Write the page of a finished study (`report.html`, crate::report::page), with the
/// run's summary, warnings and file order recorded beside it, and list it last.
pub fn finish(mut outcome: StudyOutcome) -> Result<StudyOutcome> {
    use crate::report::page;
    let note = page::RunNote {
        summary: outcome.summary.clone(),
        warnings: outcome.warnings.clone(),
        files: outcome
            .files
            .iter()
            .filter_map(|f| f.file_name().map(|n| n.to_string_lossy().into_owned()))
            .filter(|n| n != page::PAGE)
            .collect(),
    };
    outcome.files.retain(|f| !f.ends_with(page::PAGE));
    outcome.files.push(page::write(&outcome.output, Some(&note))?);
    Ok(outcome)
}
