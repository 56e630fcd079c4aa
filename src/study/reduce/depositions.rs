//! The packing scene of a reduction study (`[packing]` in a `kind = "reduce"` file):
//! for each law and `lambda`, depositions over the study's seeds, compared with the
//! real-property depositions in units of their seed-to-seed spread, with two-sample
//! Kolmogorov-Smirnov distances for the contact-number and local-packing-fraction
//! distributions, and the cost (steps, wall time). Each finished deposition is kept in
//! the output folder's `depositions.csv` ([`crate::study::resume`]): a rerun runs only
//! the missing ones.

use crate::contact::reduction::{MaterialSet, Reduction, ReductionLaw};
use crate::error::{InvalidParam, Result};
use crate::observe::{Observer, Silent};
use crate::scene::packing::{deposit, summarize, PackingConfig};
use crate::study::resume::{self, count, join_numbers, split_numbers, Depositions, Job, Record};
use crate::study::store::Row;
use serde::Serialize;

/// The packing scene: a base deposition with real properties, and the seeds.
#[derive(Debug, Clone)]
pub struct PackingScene {
    /// The base deposition (real properties), checked when planned; its seed is replaced
    /// by each of `seeds`. The scene of each run is made from it ([`spec`](Self::spec))
    /// and checked once when it runs.
    pub base: PackingConfig,
    /// Seeds (at least 2: the real runs' spread is the error unit).
    pub seeds: Vec<u64>,
}

impl PackingScene {
    /// A scene of `base` over `seeds` (at least 2).
    pub fn new(base: PackingConfig, seeds: Vec<u64>) -> Result<Self> {
        if seeds.len() < 2 {
            return Err(InvalidParam::new(
                "packing.seeds",
                seeds.len(),
                "at least 2 seeds (the spread is the error unit)",
            )
            .into());
        }
        Ok(Self { base, seeds })
    }

    /// The real parameter set the laws act on.
    pub fn real(&self) -> MaterialSet {
        self.base.material()
    }

    /// The base scene with a (reduced) parameter set and a seed (durations those of
    /// the real material: [`PackingConfig::with_material`]).
    pub fn spec(&self, set: &MaterialSet, seed: u64) -> PackingConfig {
        let mut s = self.base.with_material(set);
        s.deposition.seed = seed;
        s
    }
}

/// One deposition's observables.
#[derive(Debug, Clone, Serialize)]
pub struct PackingRun {
    /// Seed.
    pub seed: u64,
    /// Bulk packing fraction.
    pub packing_fraction: f64,
    /// Mean coordination number.
    pub coordination_number: f64,
    /// Largest overlap / smaller radius among the contacts of the final packing.
    pub max_relative_overlap: f64,
    /// Steps.
    pub steps: u64,
    /// Particle-steps (the work: the sum over steps of the particles present).
    pub particle_steps: u64,
    /// Wall time \[s\].
    pub wall_time_s: f64,
    /// Whether it met the rest criterion.
    pub settled: bool,
    /// Contact numbers of the slab particles.
    #[serde(skip)]
    pub contact_numbers: Vec<f64>,
    /// Local packing fractions of the slab particles.
    #[serde(skip)]
    pub local_fractions: Vec<f64>,
}

/// The parameter columns of the reduction study's rows in `depositions.csv`: the factor
/// (1 for the real set) and the time-step factor of the deposition.
pub const PARAMS: [&str; 2] = ["lambda", "time_step_factor"];

impl Record for PackingRun {
    fn observable_names() -> &'static [&'static str] {
        &[
            "packing_fraction",
            "coordination_number",
            "max_relative_overlap",
            "steps",
            "particle_steps",
            "wall_time_s",
            "settled",
        ]
    }

    fn tail_names() -> &'static [&'static str] {
        &["contact_numbers", "local_fractions"]
    }

    fn observables(&self) -> Vec<f64> {
        vec![
            self.packing_fraction,
            self.coordination_number,
            self.max_relative_overlap,
            self.steps as f64,
            self.particle_steps as f64,
            self.wall_time_s,
            self.settled as u8 as f64,
        ]
    }

    fn tail(&self) -> String {
        format!("{},{}", join_numbers(&self.contact_numbers), join_numbers(&self.local_fractions))
    }

    fn from_stored(row: &Row, tail: &str) -> Option<Self> {
        let o = &row.observables;
        let (cn, lf) = tail.split_once(',')?;
        Some(Self {
            seed: row.seed,
            packing_fraction: o[0],
            coordination_number: o[1],
            max_relative_overlap: o[2],
            steps: count(o[3])?,
            particle_steps: count(o[4])?,
            wall_time_s: o[5],
            settled: match count(o[6])? {
                0 => false,
                1 => true,
                _ => return None,
            },
            contact_numbers: split_numbers(cn)?,
            local_fractions: split_numbers(lf)?,
        })
    }
}

impl PackingScene {
    /// The store job of the deposition of `set` (`lambda`: its factor, 1 for the real
    /// set) with seed number `k`; `sample` numbers the set in the study.
    pub fn job(&self, set: &MaterialSet, lambda: f64, sample: usize, k: usize) -> Result<Job> {
        let seed = self.seeds[k];
        let fp = resume::fingerprint("reduce.packing", &self.spec(set, seed))?;
        Ok(Job::new(&fp, &PARAMS, vec![lambda, self.base.run.time_step_factor], sample, k, seed))
    }
}

/// Run one deposition.
pub fn run_one(scene: &PackingScene, set: &MaterialSet, seed: u64) -> Result<PackingRun> {
    run_observed(scene, set, seed, &Silent)
}

/// [`run_one`], stopping when `obs` is cancelled.
pub fn run_observed(scene: &PackingScene, set: &MaterialSet, seed: u64, obs: &dyn Observer) -> Result<PackingRun> {
    // Checked once, here: the scene of a set is made when it runs.
    let s = scene.spec(set, seed).check()?;
    let dep = deposit(&s, obs)?;
    let sum = summarize(&s, &dep)?;
    let e = &dep.engine;
    let (pp, _) = e.contact_numbers();
    let st = &sum.structure;
    let slab: Vec<usize> = (0..e.len()).filter(|&i| st.in_slab.get(i).copied().unwrap_or(false)).collect();
    let max_rel = e.contacts().iter().map(|&(i, j, d)| d / e.radius(i).min(e.radius(j))).fold(0.0, f64::max);
    Ok(PackingRun {
        seed,
        packing_fraction: st.packing_fraction,
        coordination_number: st.coordination_number,
        max_relative_overlap: max_rel,
        steps: sum.steps,
        particle_steps: sum.particle_steps,
        wall_time_s: sum.wall_time,
        settled: sum.settled,
        contact_numbers: slab.iter().map(|&i| pp[i] as f64).collect(),
        local_fractions: slab.iter().filter_map(|&i| st.local_fraction.get(i).copied()).collect(),
    })
}

/// Two-sample Kolmogorov-Smirnov statistic `D = sup |F_a - F_b|` of two samples.
///
/// ```
/// use jkrdem::study::reduce::depositions::ks_distance;
/// assert_eq!(ks_distance(&[1.0, 2.0, 3.0], &[1.0, 2.0, 3.0]), 0.0);
/// assert_eq!(ks_distance(&[1.0, 2.0], &[3.0, 4.0]), 1.0);
/// ```
pub fn ks_distance(a: &[f64], b: &[f64]) -> f64 {
    if a.is_empty() || b.is_empty() {
        return f64::NAN;
    }
    let mut a = a.to_vec();
    let mut b = b.to_vec();
    a.sort_by(f64::total_cmp);
    b.sort_by(f64::total_cmp);
    let (mut i, mut j, mut d) = (0usize, 0usize, 0.0f64);
    while i < a.len() && j < b.len() {
        let x = a[i].min(b[j]);
        while i < a.len() && a[i] <= x {
            i += 1;
        }
        while j < b.len() && b[j] <= x {
            j += 1;
        }
        d = d.max((i as f64 / a.len() as f64 - j as f64 / b.len() as f64).abs());
    }
    d
}

/// The 5% critical value of the two-sample KS statistic, `1.358 sqrt((n + m) / (n m))`.
pub fn ks_critical(n: usize, m: usize) -> f64 {
    1.358 * ((n + m) as f64 / (n as f64 * m as f64)).sqrt()
}

/// One (law, lambda) row of the packing comparison.
#[derive(Debug, Clone, Serialize)]
pub struct PackingRow {
    /// Law name.
    pub law: &'static str,
    /// Factor.
    pub lambda: f64,
    /// Mean packing fraction over seeds.
    pub packing_fraction: f64,
    /// Its seed-to-seed standard deviation.
    pub packing_fraction_sd: f64,
    /// Mean coordination number over seeds.
    pub coordination_number: f64,
    /// Its seed-to-seed standard deviation.
    pub coordination_number_sd: f64,
    /// `|phi - phi_real| / sd_real(phi)`.
    pub error_packing_fraction: f64,
    /// `|Z - Z_real| / sd_real(Z)`.
    pub error_coordination: f64,
    /// KS distance of the pooled contact-number distributions to the real one.
    pub ks_contact_number: f64,
    /// KS distance of the pooled local-packing-fraction distributions to the real one.
    pub ks_local_fraction: f64,
    /// 5% critical KS value for the local-packing-fraction samples.
    pub ks_critical: f64,
    /// Largest relative overlap in the final packings.
    pub max_relative_overlap: f64,
    /// Mean steps per deposition.
    pub steps: f64,
    /// Measured speed-up in steps against the real runs.
    pub speedup_steps: f64,
    /// `lambda^(-2/5)`, the expected speed-up.
    pub speedup_expected: f64,
    /// Particle-steps of all the depositions (the work).
    pub particle_steps: f64,
    /// Total wall time of the depositions \[s\] (one thread each, run side by side).
    pub wall_time_s: f64,
    /// All seeds settled.
    pub settled: bool,
}

/// A row of the comparison with its individual runs (as `reduce.json` has it).
#[derive(Debug, Clone, Serialize)]
pub struct PackingComparison {
    /// The row.
    #[serde(flatten)]
    pub row: PackingRow,
    /// The individual runs.
    pub runs: Vec<PackingRun>,
}

fn mean_sd(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = if v.len() > 1 { v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0) } else { 0.0 };
    (m, var.sqrt())
}

/// Run every law and factor (the real runs too) over the seeds, every deposition in
/// parallel, each kept in `store` as it finishes (those it holds are not run again),
/// and compare.
pub fn compare(
    scene: &PackingScene,
    laws: &[ReductionLaw],
    lambdas: &[f64],
    store: &Depositions<PackingRun>,
    obs: &dyn Observer,
) -> Result<Vec<PackingComparison>> {
    let real_set = scene.real();
    // The sets: the real one first, then each law's reduced ones.
    let mut sets = vec![(1.0, real_set)];
    for &law in laws {
        for &lambda in lambdas.iter().filter(|&&l| l != 1.0) {
            sets.push((lambda, Reduction::new(law, lambda)?.apply(&real_set).set));
        }
    }
    let n = scene.seeds.len();
    let mut jobs = Vec::with_capacity(sets.len() * n);
    for (i, (lambda, set)) in sets.iter().enumerate() {
        for k in 0..n {
            jobs.push(scene.job(set, *lambda, i, k)?);
        }
    }
    obs.begin("depositions (every law and factor over the seeds)", jobs.len() as u64);
    let describe = |j: &Job, r: &PackingRun| {
        format!(
            "lambda {:e}, seed {}: phi {:.4}, Z {:.3}",
            j.params[0], j.seed, r.packing_fraction, r.coordination_number
        )
    };
    let all = store.run(&jobs, obs, &|j, inner| run_observed(scene, &sets[j.sample].1, j.seed, inner), &describe)?;
    obs.finish();
    let mut by_set = all.chunks(n).map(<[PackingRun]>::to_vec);
    let real = by_set.next().unwrap_or_default();
    let pool = |rs: &[PackingRun], f: fn(&PackingRun) -> &Vec<f64>| {
        rs.iter().flat_map(|r| f(r).iter().copied()).collect::<Vec<f64>>()
    };
    let real_cn = pool(&real, |r| &r.contact_numbers);
    let real_lf = pool(&real, |r| &r.local_fractions);
    let (phi0, sphi0) = mean_sd(&real.iter().map(|r| r.packing_fraction).collect::<Vec<_>>());
    let (z0, sz0) = mean_sd(&real.iter().map(|r| r.coordination_number).collect::<Vec<_>>());
    let steps0 = real.iter().map(|r| r.steps as f64).sum::<f64>() / real.len() as f64;
    let reduced: Vec<Vec<PackingRun>> = by_set.collect();
    let mut reduced = reduced.into_iter();
    let mut rows = Vec::new();
    for &law in laws {
        for &lambda in lambdas {
            let runs = if lambda == 1.0 { real.clone() } else { reduced.next().unwrap_or_default() };
            let (phi, sphi) = mean_sd(&runs.iter().map(|r| r.packing_fraction).collect::<Vec<_>>());
            let (z, sz) = mean_sd(&runs.iter().map(|r| r.coordination_number).collect::<Vec<_>>());
            let cn = pool(&runs, |r| &r.contact_numbers);
            let lf = pool(&runs, |r| &r.local_fractions);
            let steps = runs.iter().map(|r| r.steps as f64).sum::<f64>() / runs.len() as f64;
            rows.push(PackingComparison {
                row: PackingRow {
                    law: law.name(),
                    lambda,
                    packing_fraction: phi,
                    packing_fraction_sd: sphi,
                    coordination_number: z,
                    coordination_number_sd: sz,
                    error_packing_fraction: (phi - phi0).abs() / sphi0,
                    error_coordination: (z - z0).abs() / sz0,
                    ks_contact_number: ks_distance(&cn, &real_cn),
                    ks_local_fraction: ks_distance(&lf, &real_lf),
                    ks_critical: ks_critical(lf.len().max(1), real_lf.len().max(1)),
                    max_relative_overlap: runs.iter().map(|r| r.max_relative_overlap).fold(0.0, f64::max),
                    steps,
                    speedup_steps: steps0 / steps,
                    speedup_expected: lambda.powf(-0.4),
                    particle_steps: runs.iter().map(|r| r.particle_steps as f64).sum(),
                    wall_time_s: runs.iter().map(|r| r.wall_time_s).sum(),
                    settled: runs.iter().all(|r| r.settled),
                },
                runs,
            });
        }
    }
    Ok(rows)
}
