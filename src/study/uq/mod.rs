//! Uncertainty propagation and sensitivity (`kind = "uncertainty"`): parameter
//! distributions ([`crate::numerics::dist`]) sampled by a design
//! ([`crate::numerics::design`]), each sample run through a [`scene::Scene`] after the
//! study's reduction law ([`reduce`]), every finished run appended to a resumable store
//! ([`crate::study::store`], keyed by [`crate::study::store::run_key`]), shards ([`shard`]) merged into exactly the result of one
//! run, and the statistics ([`crate::numerics::stats`], [`crate::numerics::sobol`]) and
//! charts ([`report`]); [`emulated`] is the study that runs a few samples and emulates the
//! rest (`[emulator]`) with the Gaussian-process emulator of
//! [`crate::numerics::emulator`].
//!
//! Output folder: `samples.csv` (or `samples.shard-K-of-N.csv`), `summary.json`,
//! `histogram_<observable>.svg`, `convergence.svg`, `tornado.svg`.

pub mod emulated;
pub mod emulator_spec;
pub mod packing;
pub mod reduce;
pub mod report;
pub mod run;
pub mod scene;
pub mod spec;
pub mod stop;

use crate::error::Result;
use crate::io::{OutputDir, Provenance};
use crate::observe::Observer;
use crate::study::file::StudyFile;
use crate::study::interface::{RunOptions, Study, StudyOutcome};
use crate::study::shard::{self, Shard};
use crate::study::store;
use run::Plan;

/// The store of a single (unsharded) run.
pub const STORE: &str = "samples.csv";

/// Check a loaded study file and build its plan (reads the posterior file, if any).
pub fn plan_of(study: &StudyFile) -> Result<Plan> {
    let spec: spec::UncertaintyStudy = study.parse()?;
    spec.plan(&study.base_dir())
}

/// The provenance record of a study.
pub fn provenance(study: &StudyFile, plan: &Plan) -> Result<Provenance> {
    let mut p =
        study.provenance(serde_json::json!({"scene_and_reduction": plan.fingerprint}), vec![plan.design.seed])?;
    for f in &plan.files_read {
        p.read_file(f)?;
    }
    Ok(p)
}

/// Write the results of complete rows: `samples.csv` in `(sample, replica)` order,
/// `summary.json` (statistics, bootstrap intervals, Sobol' indices, the adaptive stop)
/// and the charts, reporting each of the three stages to `obs`. `stored`: every row of
/// the store, written to `samples.csv` (the same as `rows` but where an adaptive stop
/// found rows beyond the samples it used).
pub fn write_results(
    plan: &Plan,
    rows: &[store::Row],
    stored: &[store::Row],
    stop: Option<&report::StopRecord>,
    out: &OutputDir,
    prov: &Provenance,
    obs: &dyn Observer,
) -> Result<Vec<std::path::PathBuf>> {
    obs.begin(&format!("statistics of {} runs (store, summary, charts)", rows.len()), 3);
    let text = store::render(&prov.csv_comment(), &plan.header(), stored);
    let mut files = vec![out.write(STORE, text.as_bytes())?];
    obs.advance(1);
    files.push(out.write_json("summary.json", &report::summary(plan, rows, stop, prov))?);
    obs.advance(1);
    files.extend(report::charts(plan, rows, out, prov)?);
    obs.advance(1);
    obs.finish();
    Ok(files)
}

fn headline(plan: &Plan, rows: &[store::Row]) -> String {
    let p = plan.report.primary;
    let g: Vec<f64> = plan.groups(rows, p).into_iter().flatten().collect();
    format!(
        "{}: mean {:.6e}, sd {:.4e} over {} runs",
        plan.scene.observable_names()[p],
        crate::numerics::stats::mean(&g),
        crate::numerics::stats::sd(&g),
        g.len()
    )
}

/// Run a planned study into `out`: the missing runs (of `shard`, if given) are executed
/// and appended; an unsharded run then writes the results.
pub fn run_plan(
    plan: &Plan,
    out: &OutputDir,
    prov: &Provenance,
    shard: Option<Shard>,
    obs: &dyn Observer,
) -> Result<StudyOutcome> {
    if let Some(set) = &plan.emulator {
        return emulated::run_emulated(plan, set, out, prov, obs);
    }
    let t0 = std::time::Instant::now();
    let name = shard.map_or(STORE.to_string(), |s| s.file_name());
    let path = out.file(&name);
    let ran = plan.execute(&path, &prov.csv_comment(), shard, obs)?;
    let wall = t0.elapsed().as_secs_f64();
    if let Some(s) = shard {
        return Ok(StudyOutcome {
            output: out.path().to_path_buf(),
            files: vec![path],
            summary: format!("shard {}/{}: {ran} runs in {wall:.2} s; merge the shards with `jkrdem merge`", s.k, s.n),
            warnings: vec![],
        });
    }
    let n_obs = plan.scene.observable_names().len();
    let read = || store::read(&path, &plan.header(), plan.parameter_names().len(), n_obs);
    let (rows, stored, stop, ran) = match &plan.stop {
        None => {
            let rows = plan.complete_rows(read()?, &path)?;
            (rows.clone(), rows, None, ran)
        }
        Some(rule) => {
            let mut ran = ran;
            let p = plan.report.primary;
            let steps = plan.scene.observable_names().iter().position(|o| o == "particle_steps");
            let mut at = None;
            for n in rule.checkpoints(plan.design.samples) {
                ran += plan.execute_upto(&path, &prov.csv_comment(), None, n, obs)?;
                let rows = plan.prefix_rows(read()?, n, &path)?;
                let spent: f64 = steps.map_or(0.0, |k| rows.iter().map(|r| r.observables[k]).sum());
                let groups = plan.groups(&rows, p);
                if let Some(reason) = rule.decide(&groups, n, plan.design.samples, spent) {
                    at = Some((n, reason, rows, spent));
                    break;
                }
                if let (_, Some(iv)) = rule.met(&groups) {
                    obs.message(&format!(
                        "{n} samples: share in [{:.3}, {:.3}], parameter sd in [{:.3e}, {:.3e}]",
                        iv.parameter_fraction_ci95[0],
                        iv.parameter_fraction_ci95[1],
                        iv.parameter_sd_ci95[0],
                        iv.parameter_sd_ci95[1]
                    ));
                }
            }
            let (n, reason, rows, spent) =
                at.ok_or_else(|| crate::error::Error::Input("design.stop: no checkpoint was reached".into()))?;
            let mut stored = plan.check_rows(read()?, &path)?;
            stored.sort_by_key(|r| (r.sample, r.replica));
            let rec = report::StopRecord { rule: rule.clone(), reason, samples: n, particle_steps: spent };
            (rows, stored, Some(rec), ran)
        }
    };
    let files = write_results(plan, &rows, &stored, stop.as_ref(), out, prov, obs)?;
    let warnings = report::resolution_warnings(plan, &rows);
    let stopped = stop
        .as_ref()
        .map(|s| format!("; stopped after {} samples: {}", s.samples, s.reason.describe()))
        .unwrap_or_default();
    Ok(StudyOutcome {
        output: out.path().to_path_buf(),
        files,
        summary: format!(
            "{ran} runs in {wall:.2} s ({} already done); {}{stopped}",
            rows.len().saturating_sub(ran),
            headline(plan, &rows)
        ),
        warnings,
    })
}

/// Merge the shard stores in `out` into the results of a single run (every shard
/// present, every run exactly once).
pub fn merge_plan(plan: &Plan, out: &OutputDir, prov: &Provenance, obs: &dyn Observer) -> Result<StudyOutcome> {
    let n_obs = plan.scene.observable_names().len();
    let mut all = vec![];
    for (s, path) in shard::shard_files(out.path())? {
        let rows = store::read(&path, &plan.header(), plan.parameter_names().len(), n_obs)?;
        if let Some(r) = rows.iter().find(|r| !s.owns(r.sample)) {
            return Err(crate::error::Error::Input(format!(
                "{}: sample {} does not belong to shard {}/{}",
                path.display(),
                r.sample,
                s.k,
                s.n
            )));
        }
        all.extend(plan.check_rows(rows, &path)?);
    }
    let rows = plan.complete_rows(all, out.path())?;
    let files = write_results(plan, &rows, &rows, None, out, prov, obs)?;
    Ok(StudyOutcome {
        output: out.path().to_path_buf(),
        files,
        summary: format!("merged; {}", headline(plan, &rows)),
        warnings: vec![],
    })
}

/// A checked uncertainty study, with the run options that concern it.
pub struct UncertaintyPlan {
    plan: Plan,
    prov: Provenance,
    shard: Option<Shard>,
    merge: bool,
}

/// Plan an uncertainty study file (reads the posterior file, if any).
pub fn plan(file: &StudyFile, opts: &RunOptions) -> Result<Box<dyn Study>> {
    let plan = plan_of(file)?;
    let runs = plan.design.runs() * plan.replicas;
    let row = (plan.parameter_names().len() + plan.scene.observable_names().len() + 4) as f64 * 8.0;
    // The rows, their groups and the bootstrap copies: about 8 copies of the store.
    opts.budget.check("design.samples", plan.design.samples, runs as f64 * row * 8.0, &format!("{runs} runs"))?;
    if let Some(p) = plan.scene.packing_config() {
        crate::study::shared::check_size(p, rayon::current_num_threads(), opts)?;
    }
    if plan.emulator.is_some() && (opts.shard.is_some() || opts.merge) {
        return Err(crate::error::InvalidParam::new(
            "emulator",
            "given",
            "absent for --shard / merge (the emulator chooses its samples from the runs so far)",
        )
        .into());
    }
    if plan.stop.is_some() && (opts.shard.is_some() || opts.merge) {
        return Err(crate::error::InvalidParam::new(
            "design.stop",
            "given",
            "absent for --shard / merge (shards cannot stop adaptively: give a fixed design.samples)",
        )
        .into());
    }
    let prov = provenance(file, &plan)?;
    Ok(Box::new(UncertaintyPlan { plan, prov, shard: opts.shard, merge: opts.merge }))
}

impl Study for UncertaintyPlan {
    fn work(&self) -> crate::study::work::Work {
        let p = &self.plan;
        let runs = p.emulator.as_ref().map_or(p.design.runs(), |e| e.initial + e.sequential) * p.replicas;
        let row = (p.parameter_names().len() + p.scene.observable_names().len() + 4) as f64 * 8.0;
        let up_to = if p.stop.is_some() { "up to " } else { "" };
        let mut w = crate::study::work::Work::named(format!(
            "{up_to}{runs} runs ({} replica(s) each{}) of {} observables",
            p.replicas,
            if p.emulator.is_some() { ", emulated" } else { "" },
            p.scene.observable_names().len()
        ));
        w.memory = runs as f64 * row * 8.0;
        if let Some(base) = p.scene.packing_config() {
            // The deposition that runs: the base values through the reduction.
            let mut q = p.scene.defaults();
            let mut cfg = base.clone();
            if p.reduction.apply(&mut q).is_ok() {
                if let Some(e) = q.get("youngs") {
                    cfg.particle.youngs = e;
                }
            }
            w.add_depositions(&cfg, runs as u64);
            w.memory += rayon::current_num_threads().min(runs) as f64
                * cfg.deposition.count as f64
                * crate::study::budget::BYTES_PER_PARTICLE;
        }
        w
    }

    /// Run the missing runs (of the shard, if one is given) and, unsharded, write the
    /// results; or merge the shards in `out`.
    fn run(&self, out: &OutputDir, obs: &dyn Observer) -> Result<StudyOutcome> {
        if self.merge {
            merge_plan(&self.plan, out, &self.prov, obs)
        } else {
            run_plan(&self.plan, out, &self.prov, self.shard, obs)
        }
    }
}
