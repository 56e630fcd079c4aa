//! Emulated uncertainty studies (`[emulator]`): a Gaussian-process emulator
//! ([`crate::numerics::emulator`]) of each observable over the sampled parameters stands in for
//! most of the runs.
//!
//! The design's samples are the *pool*: the whole parameter distribution as the study
//! would sample it (a posterior of thousands of rows, say). Only a few of them run, each
//! with its replicas:
//!
//! 1. `initial` samples, chosen space-filling ([`initial_design`]): for each parameter the
//!    pool's smallest and largest value (so that no pool point lies outside the training
//!    box), then greedy maximin in standardised coordinates;
//! 2. `sequential` more, `batch` at a time, where the primary observable's emulator is
//!    least certain ([`Emulator::select`], the kriging believer);
//! 3. the final emulators (one per observable: the replica means as outputs, the seed
//!    noise as the nugget) are pushed through the whole pool ([`summary`]).
//!
//! Every choice depends only on the rows in the store, so an interrupted study resumes
//! to the result of an uninterrupted one. Output folder: `samples.csv` (the store),
//! `summary.json`, `predictions.csv` (every pool point), `histogram_<primary>.svg`,
//! `emulator_loo.svg`.

pub mod summary;

use super::emulator_spec::EmulatorSettings;
use super::run::Plan;
use super::STORE;
use crate::error::{Error, Result};
use crate::io::{OutputDir, Provenance};
use crate::numerics::design::initial_design;
use crate::numerics::emulator::{Emulator, EmulatorOptions};
use crate::observe::Observer;
use crate::study::interface::StudyOutcome;
use crate::study::store::{self, Row};
use serde::Serialize;
use std::collections::HashSet;
use std::path::Path;

/// Training data of observable `o` from complete, ordered rows (`r` replicas per
/// sample): parameter vectors, replica means, and the variances of the replica means
/// (within variance / `r`).
pub fn training(rows: &[Row], r: usize, o: usize) -> (Vec<Vec<f64>>, Vec<f64>, Vec<f64>) {
    let mut x = vec![];
    let mut y = vec![];
    let mut nv = vec![];
    for g in rows.chunks(r) {
        let v: Vec<f64> = g.iter().map(|row| row.observables[o]).collect();
        x.push(g[0].params.clone());
        y.push(crate::numerics::stats::mean(&v));
        nv.push(crate::numerics::stats::sd(&v).powi(2) / r as f64);
    }
    (x, y, nv)
}

/// The rows the final emulators train on, and the samples left out: with
/// `drop_unsettled`, every sample one of whose replicas did not settle (its structure
/// numbers are of a bed still moving, not of a packing: one such corner pulls the
/// emulator off its settled neighbours). Complete, ordered rows in and out.
pub fn training_rows(plan: &Plan, set: &EmulatorSettings, rows: &[Row]) -> (Vec<Row>, Vec<usize>) {
    let k = plan.scene.observable_names().iter().position(|o| o == "settled");
    let Some(k) = k.filter(|_| set.drop_unsettled) else { return (rows.to_vec(), vec![]) };
    let (mut keep, mut dropped) = (vec![], vec![]);
    for g in rows.chunks(plan.replicas) {
        if g.iter().all(|r| r.observables[k] != 0.0) {
            keep.extend_from_slice(g);
        } else {
            dropped.push(g[0].sample);
        }
    }
    (keep, dropped)
}

/// Fit the emulator of observable `o` to complete, ordered rows.
pub fn fit(plan: &Plan, set: &EmulatorSettings, rows: &[Row], o: usize) -> Result<Emulator> {
    let (x, y, nv) = training(rows, plan.replicas, o);
    let opts = EmulatorOptions { kernel: set.kernel, replicas: plan.replicas, ..EmulatorOptions::default() };
    Emulator::fit(&x, &y, &nv, &opts)
}

/// The pool: the parameter vector of every design sample.
pub fn pool(plan: &Plan) -> Vec<Vec<f64>> {
    (0..plan.design.runs()).map(|s| plan.dist.transform(&plan.design.point(s))).collect()
}

/// The rows of the chosen samples, every replica present, ordered by `(sample, replica)`.
fn chosen_rows(plan: &Plan, path: &Path, keep: &HashSet<usize>) -> Result<(Vec<Row>, Vec<Row>)> {
    let n_obs = plan.scene.observable_names().len();
    let stored = plan.check_rows(store::read(path, &plan.header(), plan.parameter_names().len(), n_obs)?, path)?;
    let rows: Vec<Row> = stored.iter().filter(|r| keep.contains(&r.sample)).cloned().collect();
    if rows.len() != keep.len() * plan.replicas {
        return Err(Error::Input(format!(
            "{}: {} of the {} runs of the chosen samples present",
            path.display(),
            rows.len(),
            keep.len() * plan.replicas
        )));
    }
    Ok((rows, stored))
}

/// One round of the sequential design.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Round {
    /// Samples run before the round.
    pub samples: usize,
    /// Leave-one-out `Q^2` of the primary observable's emulator.
    pub loo_q2: f64,
    /// Largest predictive sd (latent) of the primary observable over the pool points not
    /// yet run.
    pub max_sd: f64,
    /// The samples it added.
    pub added: Vec<usize>,
}

/// Run an emulated study into `out` (unsharded): the chosen samples, then the results.
pub fn run_emulated(
    plan: &Plan,
    set: &EmulatorSettings,
    out: &OutputDir,
    prov: &Provenance,
    obs: &dyn Observer,
) -> Result<StudyOutcome> {
    let t0 = std::time::Instant::now();
    let path = out.file(STORE);
    let pool = pool(plan);
    let p = plan.report.primary;
    let pname = plan.scene.observable_names()[p].clone();
    let total = set.initial + set.sequential;
    let mut chosen = initial_design(&pool, set.initial);
    let mut rounds = vec![];
    let mut ran = 0;
    let (rows, stored) = loop {
        let keep: HashSet<usize> = chosen.iter().copied().collect();
        ran += plan.execute_where(&path, &prov.csv_comment(), &|s| keep.contains(&s), obs)?;
        let (rows, stored) = chosen_rows(plan, &path, &keep)?;
        if chosen.len() >= total {
            break (rows, stored);
        }
        let em = fit(plan, set, &rows, p)
            .map_err(|e| Error::Analysis(format!("emulator of {pname} at {} samples: {e}", chosen.len())))?;
        let rest: Vec<usize> = (0..pool.len()).filter(|s| !keep.contains(s)).collect();
        let cand: Vec<Vec<f64>> = rest.iter().map(|&s| pool[s].clone()).collect();
        let (_, var) = em.predict(&cand);
        let max_sd = var.iter().copied().filter(|v| v.is_finite()).fold(0.0, f64::max).sqrt();
        let added: Vec<usize> =
            em.select(&cand, set.batch.min(total - chosen.len())).into_iter().map(|i| rest[i]).collect();
        obs.message(&format!(
            "{} samples: {pname} emulator LOO Q^2 {:.3}, largest sd off the runs {max_sd:.3e}; adding {}",
            chosen.len(),
            em.loo().q2,
            added.len()
        ));
        rounds.push(Round { samples: chosen.len(), loo_q2: em.loo().q2, max_sd, added: added.clone() });
        if added.is_empty() {
            let keep: HashSet<usize> = chosen.iter().copied().collect();
            break chosen_rows(plan, &path, &keep)?;
        }
        chosen.extend(added);
    };
    let mut sorted = chosen.clone();
    sorted.sort_unstable();
    let result = summary::emulate(plan, set, &rows, &pool, obs)?;
    obs.begin("results (store, summary, predictions, charts)", 1);
    let text = store::render(&prov.csv_comment(), &plan.header(), &stored);
    let mut files = vec![out.write(STORE, text.as_bytes())?];
    files.extend(summary::write(plan, set, &result, &rows, &pool, &chosen, &rounds, out, prov)?);
    obs.advance(1);
    obs.finish();
    let wall = t0.elapsed().as_secs_f64();
    Ok(StudyOutcome {
        output: out.path().to_path_buf(),
        files,
        summary: format!(
            "{ran} runs in {wall:.2} s ({} already done); {} samples of {} emulated; {}",
            rows.len().saturating_sub(ran),
            chosen.len(),
            pool.len(),
            result.headline(plan)
        ),
        warnings: result.warnings(plan, &rows),
    })
}
