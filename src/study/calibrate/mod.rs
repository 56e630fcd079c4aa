//! Calibration of DEM parameters to bulk packing measurements (`kind = "calibrate"`,
//! docs/calibration.md): the inverse of the packing study. A packing scene, free
//! parameters (dotted keys of the scene file, put in as `--set` overrides), measured
//! targets (packing fraction, coordination number, ... of one or more scene variants):
//! a space-filling start, Gaussian-process emulators of each targeted observable, the
//! posterior by MCMC with the emulator variance, the seed noise and the measurement sd
//! in the likelihood, and packings added where the posterior is and the emulators are
//! unsure, until the budget is spent or the posterior stops moving.
//!
//! [`spec`] reads and checks the file ([`parameter`] a free parameter and its scale),
//! [`targets`] the measurements, [`observables`] names what a packing gives,
//! [`posterior`] the likelihood and its sampling, [`prior`] a fit's posterior as the
//! prior (`prior = "FIT/fit.json"`), [`planned`] the checked calibration and the record
//! of one packing, [`run`] the loop, [`validation`] the direct packings at the
//! posterior, [`identify`] correlations, ridges and which observable would pin a
//! parameter, [`real`] real or reduced values, [`results`] everything a finished
//! calibration holds and its files, [`charts`] its SVG charts. No circles: `run` uses
//! `charts`, `results`, `validation` and `planned`, which use `spec`, which uses
//! `prior`, `targets` and `parameter`.

pub mod charts;
pub mod fit_posterior;
pub mod identify;
pub mod observables;
pub mod parameter;
pub mod planned;
pub mod posterior;
pub mod prior;
pub mod real;
pub mod results;
pub mod run;
pub mod spec;
pub mod targets;
pub mod validation;

use crate::error::Result;
use crate::study::file::StudyFile;
use crate::study::interface::{RunOptions, Study};

/// Plan a calibration study file: [`spec::check`] (every input, the scene planned at
/// the bounds of every parameter in every variant), the memory check of the scene at the
/// box's midpoint, and the provenance. Nothing runs.
pub fn plan(file: &StudyFile, opts: &RunOptions) -> Result<Box<dyn Study>> {
    let spec = spec::check(file)?;
    let mid: Vec<f64> = spec.parameters.iter().map(|p| p.physical(0.5)).collect();
    let cfg = spec.scene_config(0, &mid)?;
    crate::study::shared::check_size(&cfg, rayon::current_num_threads().max(1), opts)?;
    let seeds: Vec<u64> = (0..spec.seeds as u64).map(|s| cfg.deposition.seed + s).collect();
    let mut prov = file.provenance(crate::study::shared::packing_contact_options(&cfg), seeds)?;
    // A fit's posterior as the prior: its fit.json (and posterior.csv) in files_read.
    for f in spec.prior.iter().flat_map(|p| &p.files) {
        prov.read_file(f)?;
    }
    Ok(Box::new(planned::CalibratePlan { spec, prov }))
}
