//! The calibration loop and its files: the space-filling start, the packings (through
//! the content-keyed store `depositions.csv`, so a rerun resumes), the emulators and
//! the posterior, the sequential rounds, then `calibration.json` and `posterior.csv`.

use super::observables::{of_summary, OBSERVABLES};
use super::posterior::{self, Emulated, Samples};
use super::spec::Spec;
use crate::error::{Error, Result};
use crate::io::{table, OutputDir, Provenance};
use crate::observe::Observer;
use crate::scene::packing::{deposit, summarize};
use crate::study::kind::{Study, StudyOutcome};
use crate::study::resume::{self, Depositions, Job, Record};
use crate::study::uq::design::{Design, DesignKind};
use crate::study::uq::emulated::initial_design;
use crate::study::uq::store::Row;
use serde::Serialize;

/// One finished deposition: the observables (NaN where the bed did not settle), and
/// why it failed (empty when it did not).
#[derive(Debug, Clone)]
pub struct CalRun {
    /// [`OBSERVABLES`] values.
    pub values: Vec<f64>,
    /// The reason the bed gave no structure, or empty.
    pub failure: String,
}

/// The store's numeric columns: the observables.
const COLUMNS: &[&str] = OBSERVABLES;

impl Record for CalRun {
    fn observable_names() -> &'static [&'static str] {
        COLUMNS
    }
    fn tail_names() -> &'static [&'static str] {
        &["failure"]
    }
    fn observables(&self) -> Vec<f64> {
        self.values.clone()
    }
    fn tail(&self) -> String {
        serde_json::Value::String(self.failure.clone()).to_string()
    }
    fn from_stored(row: &Row, tail: &str) -> Option<Self> {
        Some(Self { values: row.observables.clone(), failure: serde_json::from_str(tail).ok()? })
    }
}

/// A checked calibration, ready to run.
pub struct CalibratePlan {
    /// The checked file.
    pub spec: Spec,
    /// Its provenance.
    pub prov: Provenance,
}

/// One parameter of `calibration.json`.
#[derive(Debug, Serialize)]
pub struct ParameterResult {
    /// The dotted key.
    pub name: String,
    /// Posterior mean, the key's units.
    pub mean: f64,
    /// Posterior sd.
    pub sd: f64,
    /// 2.5% quantile.
    pub q025: f64,
    /// 97.5% quantile.
    pub q975: f64,
    /// Posterior sd of the unit coordinate below half the prior's (1 / sqrt 12).
    pub identifiable: bool,
    /// Posterior sd over prior sd, unit coordinate.
    pub sd_ratio: f64,
    /// `linear` or `log`.
    pub scale: &'static str,
    /// The bounds.
    pub low: f64,
    /// Upper bound.
    pub high: f64,
}

/// One target of `calibration.json`: the emulator's prediction over the posterior.
#[derive(Debug, Serialize)]
pub struct Predicted {
    /// The observable.
    pub observable: String,
    /// The scene variant.
    pub variant: String,
    /// Mean prediction over posterior draws.
    pub mean: f64,
    /// Its sd (spread over the draws and the emulator variance).
    pub sd: f64,
    /// Seed-to-seed sd of one packing.
    pub seed_sd: f64,
    /// The target.
    pub target: f64,
    /// Its sd.
    pub target_sd: f64,
    /// No point of the box within 3 combined sd of the target.
    pub unreachable: bool,
    /// The prediction nearest the target in the box (mean, sd) and its misfit in sd.
    pub nearest: [f64; 3],
}

/// The unit box's corners (up to 4 dimensions) and a Latin hypercube of `n` points.
fn pool(d: usize, n: usize, seed: u64) -> Result<Vec<Vec<f64>>> {
    let mut p: Vec<Vec<f64>> = vec![];
    if d <= 4 {
        for c in 0..(1usize << d) {
            p.push((0..d).map(|j| ((c >> j) & 1) as f64).collect());
        }
    }
    let des = Design::new(DesignKind::Lhs, n, seed, d)?;
    p.extend((0..n).map(|r| des.point(r)));
    Ok(p)
}

impl CalibratePlan {
    /// The physical values of unit point `u`.
    fn physical(&self, u: &[f64]) -> Vec<f64> {
        self.spec.parameters.iter().zip(u).map(|(p, v)| p.physical(*v)).collect()
    }

    /// The jobs of unit points `us` (indices from `first`): each variant the targets use,
    /// each seed.
    fn jobs(&self, us: &[Vec<f64>], first: usize) -> Result<Vec<(Job, crate::scene::packing::PackingConfig)>> {
        let names: Vec<&str> = self.spec.parameters.iter().map(|p| p.name.as_str()).collect();
        let mut out = vec![];
        for (i, u) in us.iter().enumerate() {
            let x = self.physical(u);
            for v in self.spec.used_variants() {
                let cfg = self.spec.scene_config(v, &x)?;
                let fp = resume::fingerprint("calibrate", &cfg)?;
                for s in 0..self.spec.seeds {
                    let seed = cfg.deposition.seed + s as u64;
                    out.push((Job::new(&fp, &names, x.clone(), first + i, v * self.spec.seeds + s, seed), cfg.clone()));
                }
            }
        }
        Ok(out)
    }
}

/// One deposition; a bed that did not settle is a row with its reason.
fn run_one(cfg: &crate::scene::packing::PackingConfig, seed: u64, obs: &dyn Observer) -> Result<CalRun> {
    let mut cfg = cfg.clone();
    cfg.deposition.seed = seed;
    let dep = deposit(&cfg, obs)?;
    let nan = || vec![f64::NAN; OBSERVABLES.len()];
    match summarize(&cfg, &dep) {
        Ok(sum) => match sum.shortfall(cfg.max_time()) {
            Some(why) => Ok(CalRun { values: nan(), failure: why }),
            None => Ok(CalRun { values: of_summary(&sum), failure: String::new() }),
        },
        Err(Error::Simulation(why)) => Ok(CalRun { values: nan(), failure: why }),
        Err(e) => Err(e),
    }
}

impl Study for CalibratePlan {
    /// At most `budget.packings` depositions of the scene at the box's midpoint (the
    /// first variant the targets name); `rayon` threads of them at a time in memory.
    fn work(&self) -> crate::study::work::Work {
        let spec = &self.spec;
        let mid: Vec<f64> = spec.parameters.iter().map(|p| p.physical(0.5)).collect();
        let v = spec.used_variants().first().copied().unwrap_or(0);
        let mut w = crate::study::work::Work::named(format!(
            "at most {} depositions (budget.packings; the design asks {}), the midpoint scene's cost each",
            spec.packings,
            ((spec.initial + spec.sequential * spec.batch) * spec.per_point()).min(spec.packings)
        ));
        if let Ok(cfg) = spec.scene_config(v, &mid) {
            w.add_depositions(&cfg, spec.packings as u64);
            w.memory = cfg.deposition.count as f64
                * rayon::current_num_threads().max(1) as f64
                * crate::study::budget::BYTES_PER_PARTICLE;
        }
        w
    }

    fn run(&self, out: &OutputDir, obs: &dyn Observer) -> Result<StudyOutcome> {
        let spec = &self.spec;
        let d = spec.parameters.len();
        let names: Vec<&str> = spec.parameters.iter().map(|p| p.name.as_str()).collect();
        let store = Depositions::<CalRun>::open(out.path(), &self.prov.csv_comment(), &names)?;
        let box_pool = pool(d, 200 * d, spec.seed)?;
        let start: Vec<Vec<f64>> =
            initial_design(&box_pool, spec.initial).into_iter().map(|i| box_pool[i].clone()).collect();
        let mut points: Vec<Vec<f64>> = vec![];
        let mut runs: Vec<Vec<CalRun>> = vec![];
        let mut next = start;
        let mut previous: Option<Vec<(f64, f64)>> = None;
        let mut rounds = 0;
        let mut stop = String::new();
        let mut warnings = vec![];
        let per = spec.per_point();
        let r = (|| -> Result<(Vec<Emulated>, Samples)> {
            loop {
                let jobs = self.jobs(&next, points.len())?;
                obs.begin("calibration packings", jobs.len() as u64);
                let cfgs: Vec<_> = jobs.iter().map(|(_, c)| c.clone()).collect();
                let js: Vec<Job> = jobs.into_iter().map(|(j, _)| j).collect();
                let recs = store.run(
                    &js,
                    obs,
                    &|j: &Job, o: &dyn Observer| {
                        let i = js.iter().position(|k| k.key == j.key).unwrap_or(0);
                        run_one(&cfgs[i], j.seed, o)
                    },
                    &|_, r: &CalRun| format!("packing fraction {:.4}", r.values[0]),
                )?;
                obs.finish();
                for (k, _) in next.iter().enumerate() {
                    runs.push(recs[k * per..(k + 1) * per].to_vec());
                }
                points.append(&mut next);
                let models = self.fit(&points, &runs)?;
                let post = posterior::sample(&models, &box_pool, spec.seed.wrapping_add(rounds as u64 * 1000))?;
                let ms: Vec<(f64, f64)> = (0..d).map(|j| post.mean_sd(j)).collect();
                let moved = previous
                    .as_ref()
                    .map(|p| p.iter().zip(&ms).map(|(a, b)| (a.0 - b.0).abs() / b.1.max(1e-12)).fold(0.0, f64::max));
                previous = Some(ms);
                let used = points.len() * per;
                if moved.is_some_and(|m| m < 0.1) {
                    stop = format!("the posterior mean moved less than 0.1 sd in round {rounds}");
                } else if rounds >= spec.sequential {
                    stop = format!("the design's {} sequential rounds are done", spec.sequential);
                } else if used + spec.batch * per > spec.packings {
                    stop = format!("budget.packings = {} reached ({used} run or reused)", spec.packings);
                }
                if !stop.is_empty() {
                    return Ok((models, post));
                }
                next = posterior::pick(&models, &post, &points, spec.batch);
                if next.is_empty() {
                    stop = "no candidate point left in the posterior".into();
                    return Ok((models, post));
                }
                rounds += 1;
            }
        })();
        let (models, post) = store.conclude(r)?;
        // Results.
        let prior_sd = 1.0 / 12f64.sqrt();
        let params: Vec<ParameterResult> = spec
            .parameters
            .iter()
            .enumerate()
            .map(|(j, p)| {
                let x: Vec<f64> = post.u.iter().map(|u| p.physical(u[j])).collect();
                let (mean, sd, q025, q975) = posterior::summary(&x);
                let ratio = post.mean_sd(j).1 / prior_sd;
                ParameterResult {
                    name: p.name.clone(),
                    mean,
                    sd,
                    q025,
                    q975,
                    identifiable: ratio < 0.5,
                    sd_ratio: ratio,
                    scale: if p.scale == super::spec::Scale::Log { "log" } else { "linear" },
                    low: p.low,
                    high: p.high,
                }
            })
            .collect();
        let draws = post.thinned(500);
        let predicted: Vec<Predicted> = models
            .iter()
            .map(|m| {
                let pr: Vec<(f64, f64)> = draws.iter().map(|(u, _)| m.predict(u)).collect();
                let n = pr.len() as f64;
                let mean = pr.iter().map(|p| p.0).sum::<f64>() / n;
                let var = pr.iter().map(|p| (p.0 - mean).powi(2) + p.1).sum::<f64>() / n;
                let (z, nm, ns) = posterior::reach(m, &box_pool);
                let t = &m.target;
                Predicted {
                    observable: t.name().into(),
                    variant: spec.variants[t.variant].0.clone(),
                    mean,
                    sd: var.sqrt(),
                    seed_sd: m.seed_var.sqrt(),
                    target: t.value,
                    target_sd: t.sd,
                    unreachable: z > 3.0,
                    nearest: [nm, ns, z],
                }
            })
            .collect();
        for p in predicted.iter().filter(|p| p.unreachable) {
            warnings.push(format!(
                "target {} = {} (variant {}) is unreachable within the bounds: the nearest prediction is {:.4} +- {:.4} ({:.1} combined sd away); the posterior is not a fit of it",
                p.observable, p.target, p.variant, p.nearest[0], p.nearest[1], p.nearest[2]
            ));
        }
        for p in params.iter().filter(|p| !p.identifiable) {
            warnings.push(format!(
                "{} is not identifiable from these targets: its posterior sd is {:.2} of the prior's",
                p.name, p.sd_ratio
            ));
        }
        let failed = runs.iter().flatten().filter(|r| !r.failure.is_empty()).count();
        if failed > 0 {
            warnings.push(format!("{failed} deposition(s) gave no settled bed and were left out of the emulators"));
        }
        let (reused, ran) = store.counts();
        #[derive(Serialize)]
        struct Json<'a> {
            provenance: &'a Provenance,
            name: &'a str,
            parameters: &'a [ParameterResult],
            predicted: &'a [Predicted],
            packings_run: usize,
            packings_reused: usize,
            points: usize,
            sequential_rounds: usize,
            stop: &'a str,
            mcmc_acceptance: f64,
            unreachable: bool,
            warnings: &'a [String],
            method: &'static str,
        }
        let files = vec![
            out.write_json(
                "calibration.json",
                &Json {
                    provenance: &self.prov,
                    name: &spec.name,
                    parameters: &params,
                    predicted: &predicted,
                    packings_run: ran,
                    packings_reused: reused,
                    points: points.len(),
                    sequential_rounds: rounds,
                    stop: &stop,
                    mcmc_acceptance: post.acceptance,
                    unreachable: predicted.iter().any(|p| p.unreachable),
                    warnings: &warnings,
                    method: "docs/calibration.md",
                },
            )?,
            {
                let mut header: Vec<&str> = names.clone();
                header.push("log_posterior");
                let rows: Vec<Vec<f64>> = post
                    .u
                    .iter()
                    .zip(&post.log_post)
                    .map(|(u, l)| {
                        let mut r = self.physical(u);
                        r.push(*l);
                        r
                    })
                    .collect();
                out.write("posterior.csv", table::render(Some(&self.prov), &header, &rows).as_bytes())?
            },
            out.file(resume::STORE),
        ];
        let summary = params
            .iter()
            .map(|p| {
                format!(
                    "{} = {:.4e} +- {:.2e} (95%: {:.4e} .. {:.4e}{})",
                    p.name,
                    p.mean,
                    p.sd,
                    p.q025,
                    p.q975,
                    if p.identifiable { "" } else { ", not identifiable" }
                )
            })
            .collect::<Vec<_>>()
            .join("; ");
        Ok(StudyOutcome {
            output: out.path().to_path_buf(),
            files,
            summary: format!(
                "{}{summary}; {} points, {ran} packings run, {reused} reused; stop: {stop}",
                if predicted.iter().any(|p| p.unreachable) {
                    "NOT A FIT (a target is unreachable within the bounds, see the warnings): "
                } else {
                    ""
                },
                points.len()
            ),
            warnings,
        })
    }
}

impl CalibratePlan {
    /// One model per target over the points run: the mean of each point's seeds in the
    /// target's variant (beds that did not settle left out), and the variance of that
    /// mean: within variance / settled seeds, the within variance pooled over the points
    /// with two or more settled seeds for a point with one.
    fn fit(&self, points: &[Vec<f64>], runs: &[Vec<CalRun>]) -> Result<Vec<Emulated>> {
        let seeds = self.spec.seeds;
        let vs = self.spec.used_variants();
        self.spec
            .targets
            .iter()
            .map(|t| {
                let slot = vs.iter().position(|v| *v == t.variant).unwrap_or(0);
                let (mut u, mut y, mut within, mut n) = (vec![], vec![], vec![], vec![]);
                for (p, r) in points.iter().zip(runs) {
                    let vals: Vec<f64> = r[slot * seeds..(slot + 1) * seeds]
                        .iter()
                        .map(|c| c.values[t.observable])
                        .filter(|v| v.is_finite())
                        .collect();
                    if vals.is_empty() {
                        continue;
                    }
                    let k = vals.len() as f64;
                    let m = vals.iter().sum::<f64>() / k;
                    u.push(p.clone());
                    y.push(m);
                    n.push(k);
                    within.push((vals.len() >= 2).then(|| vals.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (k - 1.0)));
                }
                if u.len() < self.spec.parameters.len() + 2 {
                    return Err(Error::Simulation(format!(
                        "calibration: only {} points with settled beds for {} (at least {} needed); raise run.max_time of the scene",
                        u.len(),
                        t.name(),
                        self.spec.parameters.len() + 2
                    )));
                }
                let measured: Vec<f64> = within.iter().flatten().copied().collect();
                let pooled =
                    if measured.is_empty() { 0.0 } else { measured.iter().sum::<f64>() / measured.len() as f64 };
                let nv: Vec<f64> = within.iter().zip(&n).map(|(w, k)| w.unwrap_or(pooled) / k).collect();
                Emulated::fit(t.clone(), &u, &y, &nv, seeds)
            })
            .collect()
    }
}
