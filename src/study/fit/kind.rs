//! The fit study kind (`kind = "fit"`): planned (study file, data file and settings
//! checked), run (the fit), written (`fit.json`, `fit_curve.csv`, `fit.svg`,
//! `posterior.csv`).

use super::output::write_outputs;
use super::report::{fit_data, study_data, study_run, FitRun};
use super::{FitData, FitSpec, KnownProperties};
use crate::error::Result;
use crate::io::{OutputDir, Provenance};
use crate::observe::Observer;
use crate::study::file::StudyFile;
use crate::study::interface::{RunOptions, Study, StudyOutcome};

/// A checked fit study.
pub struct FitStudy {
    spec: FitSpec,
    data: FitData,
    known: KnownProperties,
    run: FitRun,
    prov: Provenance,
}

/// Plan a fit study file: the data file is read and every setting checked.
pub fn plan(file: &StudyFile, opts: &RunOptions) -> Result<Box<dyn Study>> {
    let spec: FitSpec = file.parse()?;
    let data = study_data(&spec, &file.base_dir())?;
    let (known, run) = study_run(&spec)?;
    let n = spec.fit.samples;
    opts.budget.check("fit.samples", n, n as f64 * crate::study::budget::BYTES_PER_SAMPLE, "posterior samples kept")?;
    let options = serde_json::json!({
        "break_rule": known.rule.name(),
        "damping": "eta_N = alpha sqrt(m* (4/3) E a)",
        "fit": spec.fit,
        "model": "e = Phi(alpha, v / v_c0) of the impact engine (docs/fit.md)",
    });
    let mut prov = file.provenance(options, vec![spec.fit.seed])?;
    prov.read_file(&file.base_dir().join(&spec.data))?;
    Ok(Box::new(FitStudy { spec, data, known, run, prov }))
}

impl Study for FitStudy {
    fn work(&self) -> crate::study::work::Work {
        let n = self.spec.fit.samples;
        crate::study::work::Work {
            what: format!(
                "a fit ({}) of {} data points: master table, staged and least-squares fits, up to {n} posterior samples",
                self.spec.fit.method,
                self.data.v_in.len()
            ),
            memory: n as f64 * crate::study::budget::BYTES_PER_SAMPLE,
            ..Default::default()
        }
    }

    fn run(&self, out: &OutputDir, obs: &dyn Observer) -> Result<StudyOutcome> {
        obs.begin("fit", 1);
        let mut o = fit_data(&self.data, &self.known, &self.run)?;
        obs.finish();
        o.report.name = self.spec.name.clone();
        o.report.provenance = Some(self.prov.clone());
        write_outputs(&o, out, &self.prov)?;
        let files = ["fit.json", "fit_curve.csv", "fit.svg", "posterior.csv"]
            .iter()
            .map(|f| out.file(f))
            .filter(|f| f.exists())
            .collect();
        Ok(StudyOutcome {
            output: out.path().to_path_buf(),
            files,
            summary: super::summary_text(&o.report),
            warnings: super::report::notices(&o.report.misfit.flags, &o.report.warnings),
        })
    }
}
