//! The calibration loop: the space-filling start, the packings (through the
//! content-keyed store `depositions.csv`, so a rerun resumes), the emulators and the
//! posterior, the sequential rounds, then the validation packings and the emulators of
//! every observable; [`Calibrated`] holds it all and writes the files. The plan it runs
//! and the record of a packing are in [`planned`](super::planned).

use super::identify::Response;
use super::observables::{of_summary, OBSERVABLES};
use super::planned::{CalRun, CalibratePlan};
use super::posterior::{self, Emulated, Samples};
use super::results::Calibrated;
use super::validation::{self, Packed};
use crate::error::{Error, Result};
use crate::io::OutputDir;
use crate::numerics::design::{initial_design, Design, DesignKind};
use crate::observe::Observer;
use crate::scene::packing::{deposit, summarize, PlannedPacking};
use crate::study::interface::{Study, StudyOutcome};
use crate::study::resume::{self, Depositions, Job};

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
    fn jobs(&self, us: &[Vec<f64>], first: usize) -> Result<Vec<(Job, PlannedPacking)>> {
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
fn run_one(cfg: &PlannedPacking, seed: u64, obs: &dyn Observer) -> Result<CalRun> {
    // Checked when planned (a reduced set: here, once, by the deposition).
    let cfg = cfg.clone().with_seed(seed);
    let dep = deposit(&cfg, obs)?;
    let nan = || vec![f64::NAN; OBSERVABLES.len()];
    match summarize(&cfg, &dep) {
        Ok(sum) => match sum.shortfall(cfg.max_time()) {
            Some(why) => Ok(CalRun { values: nan(), failure: why }),
            None => Ok(CalRun { values: of_summary(&sum), failure: String::new() }),
        },
        Err(e) => Ok(CalRun { values: nan(), failure: e.failure().ok_or(e)? }),
    }
}

/// The design's end state.
struct Designed {
    points: Vec<Vec<f64>>,
    runs: Vec<Vec<CalRun>>,
    models: Vec<Emulated>,
    post: Samples,
    rounds: usize,
    stop: String,
}

impl Study for CalibratePlan {
    /// At most `budget.packings` depositions of the design and the validation's
    /// `(1 + draws) x variants x seeds` (outside the budget), each at the cost of the
    /// scene at the box's midpoint (the first variant the targets name); `rayon` threads
    /// of them at a time in memory.
    fn work(&self) -> crate::study::work::Work {
        let spec = &self.spec;
        let mid: Vec<f64> = spec.parameters.iter().map(|p| p.physical(0.5)).collect();
        let v = spec.used_variants().first().copied().unwrap_or(0);
        let val = spec.validation_packings();
        // The design's own need (its rounds may stop earlier, never later), not the
        // budget's ceiling, is what the time estimate counts.
        let design = ((spec.initial + spec.sequential * spec.batch) * spec.per_point()).min(spec.packings);
        let mut w = crate::study::work::Work::named(format!(
            "{} depositions: the design's {design} (at most; budget.packings = {}) and the validation's {val} ((1 + {} draws) x {} variant(s) x {} seed(s), outside the budget), the midpoint scene's cost each",
            design + val,
            spec.packings,
            spec.draws,
            spec.used_variants().len(),
            spec.seeds
        ));
        if let Ok(cfg) = spec.scene_config(v, &mid) {
            w.add_depositions(&cfg, (design + val) as u64);
            w.memory = cfg.deposition.count as f64
                * rayon::current_num_threads().max(1) as f64
                * crate::study::budget::BYTES_PER_PARTICLE;
        }
        w
    }

    fn run(&self, out: &OutputDir, obs: &dyn Observer) -> Result<StudyOutcome> {
        let spec = &self.spec;
        let names: Vec<&str> = spec.parameters.iter().map(|p| p.name.as_str()).collect();
        let store = Depositions::<CalRun>::open(out.path(), &self.prov.csv_comment(), &names)?;
        let box_pool = pool(names.len(), 200 * names.len(), spec.seed)?;
        let r = (|| -> Result<Calibrated<'_>> {
            let d = self.design(&store, &box_pool, obs)?;
            let vp = validation::points(&d.post, spec.draws);
            let us: Vec<Vec<f64>> = vp.iter().map(|p| p.1.clone()).collect();
            let vr = self.pack(&store, &us, d.points.len(), "calibration validation packings", obs)?;
            let validation = vp.into_iter().zip(vr).map(|((label, u), runs)| Packed { label, u, runs }).collect();
            let (responses, notes) = self.responses(&d.points, &d.runs);
            Ok(Calibrated {
                plan: self,
                box_pool: box_pool.clone(),
                points: d.points,
                runs: d.runs,
                models: d.models,
                post: d.post,
                rounds: d.rounds,
                stop: d.stop,
                validation,
                responses,
                notes,
                reused_ran: (0, 0),
            })
        })();
        let mut cal = store.conclude(r)?;
        cal.reused_ran = store.counts();
        let mut outcome = cal.write(out)?;
        outcome.files.extend(super::charts::write_results(out, &cal)?);
        Ok(outcome)
    }
}

impl CalibratePlan {
    /// Run unit points `us` (indices from `first`) through the store, `what` naming the
    /// phase to `obs`; per point its records (variant slot `i`, seed `s` at `i seeds + s`).
    fn pack(
        &self,
        store: &Depositions<CalRun>,
        us: &[Vec<f64>],
        first: usize,
        what: &str,
        obs: &dyn Observer,
    ) -> Result<Vec<Vec<CalRun>>> {
        let jobs = self.jobs(us, first)?;
        obs.begin(what, jobs.len() as u64);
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
        let per = self.spec.per_point();
        Ok((0..us.len()).map(|k| recs[k * per..(k + 1) * per].to_vec()).collect())
    }

    /// The space-filling start and the sequential rounds, until the stop.
    fn design(&self, store: &Depositions<CalRun>, box_pool: &[Vec<f64>], obs: &dyn Observer) -> Result<Designed> {
        let spec = &self.spec;
        let d = spec.parameters.len();
        let per = spec.per_point();
        let mut next: Vec<Vec<f64>> =
            initial_design(box_pool, spec.initial).into_iter().map(|i| box_pool[i].clone()).collect();
        let (mut points, mut runs): (Vec<Vec<f64>>, Vec<Vec<CalRun>>) = (vec![], vec![]);
        let mut previous: Option<Vec<(f64, f64)>> = None;
        let mut rounds = 0;
        loop {
            runs.extend(self.pack(store, &next, points.len(), "calibration packings", obs)?);
            points.append(&mut next);
            let models = self.fit(&points, &runs)?;
            let seed = spec.seed.wrapping_add(rounds as u64 * 1000);
            let post = posterior::sample_with_prior(&models, &|u| spec.log_prior(u), box_pool, seed)?;
            let ms: Vec<(f64, f64)> = (0..d).map(|j| post.mean_sd(j)).collect();
            let moved = previous
                .as_ref()
                .map(|p| p.iter().zip(&ms).map(|(a, b)| (a.0 - b.0).abs() / b.1.max(1e-12)).fold(0.0, f64::max));
            previous = Some(ms);
            let used = points.len() * per;
            let mut stop = String::new();
            if moved.is_some_and(|m| m < 0.1) {
                stop = format!("the posterior mean moved less than 0.1 sd in round {rounds}");
            } else if rounds >= spec.sequential {
                stop = format!("the design's {} sequential rounds are done", spec.sequential);
            } else if used + spec.batch * per > spec.packings {
                stop = format!("budget.packings = {} reached ({used} run or reused)", spec.packings);
            } else {
                next = posterior::pick(&models, &post, &points, spec.batch);
                if next.is_empty() {
                    stop = "no candidate point left in the posterior".into();
                }
            }
            if !stop.is_empty() {
                return Ok(Designed { points, runs, models, post, rounds, stop });
            }
            rounds += 1;
        }
    }

    /// The training data of `observable` in variant slot `slot`: the points with a
    /// settled bed, each one's seed mean, and the variance of that mean (within variance
    /// / settled seeds, the within variance pooled over the points with two or more
    /// settled seeds for a point with one).
    fn series(
        &self,
        points: &[Vec<f64>],
        runs: &[Vec<CalRun>],
        observable: usize,
        slot: usize,
    ) -> (Vec<Vec<f64>>, Vec<f64>, Vec<f64>) {
        let seeds = self.spec.seeds;
        let (mut u, mut y, mut within, mut n) = (vec![], vec![], vec![], vec![]);
        for (p, r) in points.iter().zip(runs) {
            let vals: Vec<f64> = r[slot * seeds..(slot + 1) * seeds]
                .iter()
                .map(|c| c.values[observable])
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
        let measured: Vec<f64> = within.iter().flatten().copied().collect();
        let pooled = if measured.is_empty() { 0.0 } else { measured.iter().sum::<f64>() / measured.len() as f64 };
        let nv: Vec<f64> = within.iter().zip(&n).map(|(w, k)| w.unwrap_or(pooled) / k).collect();
        (u, y, nv)
    }

    /// One model per target over the points run ([`Self::series`] of its observable and
    /// variant); an error where fewer than `d + 2` points have a settled bed.
    fn fit(&self, points: &[Vec<f64>], runs: &[Vec<CalRun>]) -> Result<Vec<Emulated>> {
        let vs = self.spec.used_variants();
        let need = self.spec.parameters.len() + 2;
        self.spec
            .targets
            .iter()
            .map(|t| {
                let slot = vs.iter().position(|v| *v == t.variant).unwrap_or(0);
                let (u, y, nv) = self.series(points, runs, t.observable, slot);
                if u.len() < need {
                    return Err(Error::Scene(format!(
                        "calibration: only {} points with settled beds for {} (at least {need} needed); raise run.max_time of the scene",
                        u.len(),
                        t.name()
                    )));
                }
                Emulated::fit(t.clone(), &u, &y, &nv, self.spec.seeds)
            })
            .collect()
    }

    /// An emulator of every observable in every variant run (the store holds them all),
    /// for the identifiability advice; a note for each that cannot be fitted.
    fn responses(&self, points: &[Vec<f64>], runs: &[Vec<CalRun>]) -> (Vec<Response>, Vec<String>) {
        let (mut out, mut notes) = (vec![], vec![]);
        let need = self.spec.parameters.len() + 2;
        for (slot, &variant) in self.spec.used_variants().iter().enumerate() {
            for (observable, name) in OBSERVABLES.iter().enumerate() {
                let (u, y, nv) = self.series(points, runs, observable, slot);
                let vname = &self.spec.variants[variant].0;
                if u.len() < need {
                    notes.push(format!(
                        "no emulator of {name} (variant {vname}) for the advice: {} settled points",
                        u.len()
                    ));
                    continue;
                }
                match posterior::fit_model(name, &u, &y, &nv, self.spec.seeds) {
                    Ok((model, seed_var)) => {
                        // One seed a point measures no seed noise: the nugget may be fitted
                        // far below it, so take the leave-one-out mean square residual where
                        // it is larger (it holds the noise and the emulator's error).
                        let seed_var = match &model {
                            posterior::Model::Gp(e) if self.spec.seeds == 1 => {
                                seed_var.max(e.loo().rmse.powi(2)).max(f64::MIN_POSITIVE)
                            }
                            _ => seed_var,
                        };
                        out.push(Response { observable, variant, model, seed_var })
                    }
                    Err(e) => notes.push(format!("no emulator of {name} (variant {vname}) for the advice: {e}")),
                }
            }
        }
        (out, notes)
    }
}
