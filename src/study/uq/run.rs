//! Running an uncertainty study: the list of runs a design implies, executing the
//! missing ones in parallel (rayon) with each finished run appended to the store at
//! once, and collecting a complete, checked, ordered set of rows.

use super::reduce::Reduction;
use super::scene::{ParamValues, Scene};
use crate::error::{Error, Result};
use crate::numerics::design::{Block, Design, DesignKind};
use crate::numerics::dist::JointDist;
use crate::numerics::hash::derive;
use crate::observe::Observer;
use crate::study::shard::Shard;
use crate::study::store::{self, run_key, Appender, Row};
use rayon::prelude::*;
use std::path::Path;
use std::sync::Mutex;

/// Replica-mean outputs of a Saltelli design: `(f_A, f_B, [f_AB_i])`.
pub type SaltelliOutputs = (Vec<f64>, Vec<f64>, Vec<Vec<f64>>);

/// Report settings.
#[derive(Debug, Clone, PartialEq)]
pub struct ReportSettings {
    /// Quantile probabilities.
    pub quantiles: Vec<f64>,
    /// Bootstrap resamples.
    pub bootstrap: usize,
    /// Histogram bins.
    pub bins: usize,
    /// Index of the primary observable.
    pub primary: usize,
}

/// A checked study, ready to run.
pub struct Plan {
    /// The scene each run calls.
    pub scene: Box<dyn Scene>,
    /// The reduction applied to the full parameter set before the scene runs.
    pub reduction: Box<dyn Reduction>,
    /// The parameter distribution.
    pub dist: JointDist,
    /// The design.
    pub design: Design,
    /// Replicas (seeds) per design run.
    pub replicas: usize,
    /// Report settings.
    pub report: ReportSettings,
    /// Scene + reduction fingerprint (enters every key).
    pub fingerprint: String,
    /// The data files the plan was made from (the posterior file), for the provenance.
    pub files_read: Vec<std::path::PathBuf>,
    /// The adaptive stop (`[design.stop]`), if any.
    pub stop: Option<super::stop::StopRule>,
    /// The emulator (`[emulator]`), if any.
    pub emulator: Option<super::emulator_spec::EmulatorSettings>,
    names: Vec<String>,
}

/// One planned run.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedRun {
    /// Design run index.
    pub sample: usize,
    /// Replica.
    pub replica: usize,
    /// Scene seed.
    pub seed: u64,
    /// Sampled parameter values (in [`Plan::parameter_names`] order).
    pub params: Vec<f64>,
    /// Store key.
    pub key: u64,
}

impl Plan {
    /// A plan; checks that the sampled parameters are scene parameters.
    pub fn new(
        scene: Box<dyn Scene>,
        reduction: Box<dyn Reduction>,
        dist: JointDist,
        design: Design,
        replicas: usize,
        report: ReportSettings,
    ) -> Result<Self> {
        let names = dist.parameter_names();
        let defaults = scene.defaults();
        if let Some(n) = names.iter().find(|n| defaults.get(n).is_none()) {
            return Err(crate::error::InvalidParam::new("parameter.name", n, defaults.names.join(", ")).into());
        }
        let fingerprint = format!("{};reduction={}", scene.fingerprint(), reduction.fingerprint());
        Ok(Self {
            scene,
            reduction,
            dist,
            design,
            replicas,
            report,
            fingerprint,
            files_read: vec![],
            stop: None,
            emulator: None,
            names,
        })
    }

    /// Names of the sampled parameters (store columns).
    pub fn parameter_names(&self) -> &[String] {
        &self.names
    }

    /// The store header.
    pub fn header(&self) -> String {
        store::header(&self.names, &self.scene.observable_names())
    }

    /// Run `(sample, replica)` of the design.
    pub fn planned(&self, sample: usize, replica: usize) -> PlannedRun {
        let params = self.dist.transform(&self.design.point(sample));
        let seed = derive(self.design.seed, &[sample as u64, replica as u64, 0x5eed]);
        let key = run_key(&self.fingerprint, &self.names, &params, seed);
        PlannedRun { sample, replica, seed, params, key }
    }

    /// Every run of the study, ordered by `(sample, replica)`.
    pub fn all_runs(&self) -> Vec<PlannedRun> {
        (0..self.design.runs())
            .flat_map(|s| (0..self.replicas).map(move |r| (s, r)))
            .map(|(s, r)| self.planned(s, r))
            .collect()
    }

    /// Run one planned run: defaults, overridden by the sampled values, reduced, then the scene.
    pub fn evaluate(&self, p: &PlannedRun) -> Result<Vec<f64>> {
        let mut q: ParamValues = self.scene.defaults();
        for (n, v) in self.names.iter().zip(&p.params) {
            q.set(n, *v)?;
        }
        self.reduction.apply(&mut q)?;
        // A drawn value outside a parameter's range is an input problem: the distribution allows it.
        let out = self.scene.run(&q, p.seed).map_err(|e| match e {
            Error::Param(ip) => Error::Input(format!(
                "sample {} replica {} drew a value the scene refuses: {ip} (bound the distribution: lognormal, uniform or truncated_normal)",
                p.sample, p.replica
            )),
            o => o,
        })?;
        if out.len() != self.scene.observable_names().len() {
            return Err(Error::Scene(format!("scene {} returned {} observables", self.scene.kind(), out.len())));
        }
        Ok(out)
    }

    /// Check the rows of a store against the plan: every key must be a planned run at its
    /// `(sample, replica)`, and appear once. Returns them by `(sample, replica)`. The
    /// error is that of the first bad row in store order.
    pub fn check_rows(&self, mut rows: Vec<Row>, source: &Path) -> Result<Vec<Row>> {
        // Each row against its planned run (in parallel: each plans its run again).
        let bad = rows.par_iter().position_first(|r| self.check_row(r, source).is_err());
        // A repeat: a row whose `(sample, replica)` came earlier (before the first bad row,
        // every row is in the design). Sorted with the store position, a repeat follows
        // its first.
        let mut at: Vec<(usize, usize, usize)> =
            rows.iter().enumerate().map(|(i, r)| (r.sample, r.replica, i)).collect();
        at.sort_unstable();
        let repeat = at.windows(2).filter(|w| (w[0].0, w[0].1) == (w[1].0, w[1].1)).map(|w| w[1].2).min();
        match (bad, repeat) {
            (Some(b), _) if repeat.is_none_or(|p| b <= p) => self.check_row(&rows[b], source)?,
            (_, Some(p)) => {
                return Err(Error::Input(format!(
                    "{}: sample {} replica {} appears twice",
                    source.display(),
                    rows[p].sample,
                    rows[p].replica
                )))
            }
            _ => {}
        }
        rows.sort_unstable_by_key(|r| (r.sample, r.replica));
        Ok(rows)
    }

    /// One row of a store against the plan: in the design, with its planned key.
    fn check_row(&self, r: &Row, source: &Path) -> Result<()> {
        if r.sample >= self.design.runs() || r.replica >= self.replicas {
            return Err(Error::Input(format!(
                "{}: row for sample {} replica {} is outside this study's design ({} runs x {} replicas)",
                source.display(),
                r.sample,
                r.replica,
                self.design.runs(),
                self.replicas
            )));
        }
        let want = self.planned(r.sample, r.replica);
        if want.key != r.key || want.seed != r.seed || want.params != r.params {
            return Err(Error::Input(format!(
                "{}: row for sample {} replica {} has key {:016x}, this study expects {:016x} (inputs changed; use another output folder)",
                source.display(), r.sample, r.replica, r.key, want.key
            )));
        }
        Ok(())
    }

    /// Run every planned run (of `shard`, if given) not yet in the store at `path`,
    /// appending each as it finishes. Returns the number of runs executed.
    pub fn execute(&self, path: &Path, preamble: &str, shard: Option<Shard>, obs: &dyn Observer) -> Result<usize> {
        self.execute_upto(path, preamble, shard, self.design.runs(), obs)
    }

    /// [`execute`](Self::execute) for the design runs `0..limit` only.
    pub fn execute_upto(
        &self,
        path: &Path,
        preamble: &str,
        shard: Option<Shard>,
        limit: usize,
        obs: &dyn Observer,
    ) -> Result<usize> {
        self.execute_where(path, preamble, &|s| s < limit && shard.is_none_or(|sh| sh.owns(s)), obs)
    }

    /// [`execute`](Self::execute) for the design runs `s` with `keep(s)` only (an
    /// emulator's chosen samples). Returns the number of runs executed.
    pub fn execute_where(
        &self,
        path: &Path,
        preamble: &str,
        keep: &(dyn Fn(usize) -> bool + Sync),
        obs: &dyn Observer,
    ) -> Result<usize> {
        let header = self.header();
        let n_obs = self.scene.observable_names().len();
        let existing = self.check_rows(store::read(path, &header, self.names.len(), n_obs)?, path)?;
        let done: std::collections::HashSet<u64> = existing.iter().map(|r| r.key).collect();
        let todo: Vec<PlannedRun> = (0..self.design.runs())
            .filter(|&s| keep(s))
            .flat_map(|s| (0..self.replicas).map(move |r| (s, r)))
            .map(|(s, r)| self.planned(s, r))
            .filter(|p| !done.contains(&p.key))
            .collect();
        let total = todo.len() + existing.iter().filter(|r| keep(r.sample)).count();
        let appender = Appender::open(path, preamble, &header)?;
        let dir = path.parent().unwrap_or(Path::new("."));
        let store_name = path.file_name().and_then(|f| f.to_str()).unwrap_or("samples.csv");
        // samples.csv: run_state.json; samples.shard-K-of-N.csv: run_state.shard-K-of-N.json.
        let shard = store_name.strip_prefix("samples").and_then(|r| r.strip_suffix(".csv")).unwrap_or("");
        let file = format!("run_state{shard}.json");
        let state = crate::study::resume::RunState { dir, store: store_name, what: "runs", file };
        state.write("running", None, existing.len())?;
        obs.begin("runs", total as u64);
        obs.resumed((total - todo.len()) as u64);
        let primary = self.report.primary;
        let pname = self.scene.observable_names()[primary].clone();
        // Welford running mean and variance of the primary observable, over the runs
        // already in the store and the new ones.
        let welford = |w: &mut (usize, f64, f64), y: f64| {
            w.0 += 1;
            let d = y - w.1;
            w.1 += d / w.0 as f64;
            w.2 += d * (y - w.1);
        };
        let mut start = (0usize, 0.0f64, 0.0f64);
        for r in &existing {
            welford(&mut start, r.observables[primary]);
        }
        let running = Mutex::new(start);
        let done_now = std::sync::atomic::AtomicUsize::new(0);
        let result = todo.par_iter().try_for_each(|p| -> Result<()> {
            if obs.cancelled() {
                return Err(Error::Cancelled);
            }
            let out = self.evaluate(p)?;
            let y = out[primary];
            appender.append(&Row {
                key: p.key,
                sample: p.sample,
                replica: p.replica,
                seed: p.seed,
                params: p.params.clone(),
                observables: out,
            })?;
            done_now.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            let mut w = running.lock().unwrap_or_else(|e| e.into_inner());
            welford(&mut w, y);
            let sd = if w.0 > 1 { (w.2 / (w.0 - 1) as f64).sqrt() } else { 0.0 };
            obs.message(&format!("{pname}: mean {:.5e} sd {:.3e} over {} runs", w.1, sd, w.0));
            drop(w);
            obs.advance(1);
            Ok(())
        });
        obs.finish();
        let ran = done_now.into_inner();
        state.conclude(result, existing.len() + ran)?;
        Ok(ran)
    }

    /// The rows of a complete study: all planned runs present, else an input error
    /// counting what is missing.
    pub fn complete_rows(&self, rows: Vec<Row>, source: &Path) -> Result<Vec<Row>> {
        let rows = self.check_rows(rows, source)?;
        let want = self.design.runs() * self.replicas;
        if rows.len() != want {
            return Err(Error::Input(format!(
                "{}: {} of {want} runs present; run the missing samples (or shards) first",
                source.display(),
                rows.len()
            )));
        }
        Ok(rows)
    }

    /// The rows of the first `samples` design runs, all present (an adaptive stop's
    /// results), else an input error counting what is missing.
    pub fn prefix_rows(&self, rows: Vec<Row>, samples: usize, source: &Path) -> Result<Vec<Row>> {
        let mut rows = self.check_rows(rows, source)?;
        rows.retain(|r| r.sample < samples);
        let want = samples * self.replicas;
        if rows.len() != want {
            return Err(Error::Input(format!(
                "{}: {} of the {want} runs of the first {samples} samples present",
                source.display(),
                rows.len()
            )));
        }
        Ok(rows)
    }

    /// Rows grouped for statistics of observable `o`: one group (its replicas) per
    /// sample; for a sobol design only the `A` and `B` rows (independent draws of the
    /// joint distribution). `rows`: complete groups, ordered, from sample 0 (all of the
    /// design, or the prefix an adaptive stop ran).
    pub fn groups(&self, rows: &[Row], o: usize) -> Vec<Vec<f64>> {
        let r = self.replicas;
        (0..(rows.len() / r).min(self.design.runs()))
            .filter(|&s| !matches!(self.design.block(s), Block::AB(..)))
            .map(|s| rows[s * r..(s + 1) * r].iter().map(|x| x.observables[o]).collect())
            .collect()
    }

    /// For a sobol design: replica means of observable `o` on `A`, `B` and each `AB_i`.
    pub fn saltelli_outputs(&self, rows: &[Row], o: usize) -> Option<SaltelliOutputs> {
        if self.design.kind != DesignKind::Sobol {
            return None;
        }
        let (n, d, r) = (self.design.samples, self.design.factors, self.replicas);
        let m = |s: usize| rows[s * r..(s + 1) * r].iter().map(|x| x.observables[o]).sum::<f64>() / r as f64;
        let fa = (0..n).map(|j| m(j * (d + 2))).collect();
        let fb = (0..n).map(|j| m(j * (d + 2) + 1)).collect();
        let fab = (0..d).map(|i| (0..n).map(|j| m(j * (d + 2) + 2 + i)).collect()).collect();
        Some((fa, fb, fab))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numerics::dist::Marginal;
    use crate::study::uq::reduce::Identity;
    use crate::study::uq::scene::Ishigami;

    /// The check `check_rows` replaced: row by row in store order, into a map.
    fn check_rows_reference(plan: &Plan, rows: Vec<Row>, source: &Path) -> Result<Vec<Row>> {
        let mut by = std::collections::HashMap::new();
        for r in rows {
            plan.check_row(&r, source)?;
            let k = (r.sample, r.replica);
            if by.insert(k, r).is_some() {
                return Err(Error::Input(format!(
                    "{}: sample {} replica {} appears twice",
                    source.display(),
                    k.0,
                    k.1
                )));
            }
        }
        let mut v: Vec<Row> = by.into_values().collect();
        v.sort_by_key(|r| (r.sample, r.replica));
        Ok(v)
    }

    #[test]
    fn check_rows_reports_the_first_bad_row_in_store_order() {
        let u = Marginal::Uniform { low: -1.0, high: 1.0 };
        let dist = JointDist::new(vec![("x1".into(), u), ("x2".into(), u)], None, None).unwrap();
        let report = ReportSettings { quantiles: vec![0.5], bootstrap: 10, bins: 10, primary: 0 };
        let design = Design::new(DesignKind::Mc, 50, 3, 2).unwrap();
        let plan = Plan::new(Box::new(Ishigami::default()), Box::new(Identity), dist, design, 2, report).unwrap();
        let row = |s: usize, r: usize| {
            let p = plan.planned(s, r);
            Row { key: p.key, sample: s, replica: r, seed: p.seed, params: p.params, observables: vec![s as f64] }
        };
        // A complete store, written in reverse order.
        let good: Vec<Row> = (0..100).rev().map(|k| row(k / 2, k % 2)).collect();
        let src = Path::new("s.csv");
        let ok = plan.check_rows(good.clone(), src).unwrap();
        assert_eq!(ok, check_rows_reference(&plan, good.clone(), src).unwrap());
        assert_eq!(ok[3], row(1, 1));
        // Every pair of faults at every pair of places: the same error as row by row.
        let mut faults = vec![row(7, 1), row(0, 0), row(0, 0), row(3, 0)];
        faults[1].sample = 50;
        faults[2].replica = 2;
        faults[3].key ^= 1;
        faults.push(faults[3].clone());
        for (a, fa) in faults.iter().enumerate() {
            for fb in &faults[a..] {
                for (i, j) in [(0, 0), (0, 40), (20, 60), (99, 100), (100, 100)] {
                    let mut rows = good.clone();
                    rows.insert(j, fb.clone());
                    rows.insert(i, fa.clone());
                    let got = plan.check_rows(rows.clone(), src).unwrap_err().to_string();
                    assert_eq!(got, check_rows_reference(&plan, rows, src).unwrap_err().to_string());
                }
            }
        }
    }
}
