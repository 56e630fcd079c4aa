//! The packing scene of a reduction study (`[packing]` in a `kind = "reduce"` file):
//! for each law and `lambda`, depositions over the study's seeds, compared with the
//! real-property depositions in units of their seed-to-seed spread, with two-sample
//! Kolmogorov-Smirnov distances for the contact-number and local-packing-fraction
//! distributions, and the cost (steps, wall time).

use crate::contact::reduction::{MaterialSet, Reduction, ReductionLaw};
use crate::error::{InvalidParam, Result};
use crate::observe::Silent;
use crate::scene::packing::{deposit, summarize, PackingConfig};
use rayon::prelude::*;
use serde::Serialize;

/// The packing scene: a base deposition with real properties, and the seeds.
#[derive(Debug, Clone)]
pub struct PackingScene {
    /// The base deposition (real properties); its seed is replaced by each of `seeds`.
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

/// Run one deposition.
pub fn run_one(scene: &PackingScene, set: &MaterialSet, seed: u64) -> Result<PackingRun> {
    let s = scene.spec(set, seed);
    s.validate()?;
    let dep = deposit(&s, &Silent)?;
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

/// Run every law and factor (the real runs first) and compare.
pub fn compare(
    scene: &PackingScene,
    laws: &[ReductionLaw],
    lambdas: &[f64],
    obs: &dyn crate::observe::Observer,
) -> Result<Vec<PackingComparison>> {
    let real_set = scene.real();
    let runs_of = |set: &MaterialSet| -> Result<Vec<PackingRun>> {
        scene.seeds.par_iter().map(|&s| run_one(scene, set, s)).collect()
    };
    obs.begin("law and factor sets (each over the seeds)", (laws.len() * lambdas.len()) as u64);
    let real = runs_of(&real_set)?;
    let pool = |rs: &[PackingRun], f: fn(&PackingRun) -> &Vec<f64>| {
        rs.iter().flat_map(|r| f(r).iter().copied()).collect::<Vec<f64>>()
    };
    let real_cn = pool(&real, |r| &r.contact_numbers);
    let real_lf = pool(&real, |r| &r.local_fractions);
    let (phi0, sphi0) = mean_sd(&real.iter().map(|r| r.packing_fraction).collect::<Vec<_>>());
    let (z0, sz0) = mean_sd(&real.iter().map(|r| r.coordination_number).collect::<Vec<_>>());
    let steps0 = real.iter().map(|r| r.steps as f64).sum::<f64>() / real.len() as f64;
    let mut rows = Vec::new();
    for &law in laws {
        for &lambda in lambdas {
            let runs =
                if lambda == 1.0 { real.clone() } else { runs_of(&Reduction::new(law, lambda)?.apply(&real_set).set)? };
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
            obs.advance(1);
            if obs.cancelled() {
                return Err(crate::Error::Cancelled);
            }
        }
    }
    obs.finish();
    Ok(rows)
}
