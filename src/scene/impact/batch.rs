//! Parallel batches of impacts (rayon). Output order is the input order, whatever
//! the number of threads.

use crate::error::Result;
use crate::observe::Observer;
use crate::scene::impact::{Impact, ImpactModel, Integrator};
use rayon::prelude::*;

/// One impact to run: a model and an incident speed \[m/s\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImpactJob {
    /// The impact problem.
    pub model: ImpactModel,
    /// Incident speed \[m/s\].
    pub v_in: f64,
}

/// Run all `jobs` in parallel; results in input order.
///
/// ```
/// use jkrdem::contact::{BreakRule, Damping, Particle, Partner};
/// use jkrdem::scene::impact::batch::{run_jobs, ImpactJob};
/// use jkrdem::scene::impact::{ImpactModel, Integrator};
/// let p = Particle::new(5e-6, 2500.0, 7e10, 0.17).unwrap();
/// let m = ImpactModel::new(p, Partner::Particle, 0.05, Damping::Alpha(0.3), BreakRule::Marshall).unwrap();
/// let jobs: Vec<_> = [0.1, 1.0, 10.0].iter().map(|&v| ImpactJob { model: m, v_in: v }).collect();
/// let out = run_jobs(&jobs, &Integrator::default()).unwrap();
/// assert_eq!(out[2].v_in, 10.0);
/// ```
pub fn run_jobs(jobs: &[ImpactJob], integ: &Integrator) -> Result<Vec<Impact>> {
    first_error(jobs.par_iter().map(|j| j.model.impact(j.v_in, integ)).collect())
}

/// The results, or the failure of the first impact (in input order) that failed: the
/// same error whatever the number of threads. (Collecting a parallel iterator of
/// `Result`s directly returns whichever failure a thread met first.)
fn first_error(results: Vec<Result<Impact>>) -> Result<Vec<Impact>> {
    results.into_iter().collect()
}

/// [`run_jobs`] in chunks, telling `obs` of each chunk done (phase "impacts") and
/// stopping between chunks when it asks to. Results in input order, the same as
/// [`run_jobs`].
pub fn run_jobs_observed(jobs: &[ImpactJob], integ: &Integrator, obs: &dyn Observer) -> Result<Vec<Impact>> {
    const CHUNK: usize = 4096;
    obs.begin("impacts", jobs.len() as u64);
    let mut out = Vec::with_capacity(jobs.len());
    for chunk in jobs.chunks(CHUNK) {
        if obs.cancelled() {
            return Err(crate::Error::Cancelled);
        }
        out.extend(run_jobs(chunk, integ)?);
        obs.advance(chunk.len() as u64);
    }
    obs.finish();
    Ok(out)
}

/// Run one model over a list of speeds \[m/s\] in parallel; results in input order.
pub fn sweep(model: &ImpactModel, velocities: &[f64], integ: &Integrator) -> Result<Vec<Impact>> {
    first_error(velocities.par_iter().map(|&v| model.impact(v, integ)).collect())
}

/// A grid of speeds: `count` points from `from` to `to` \[m/s\], linear or logarithmic.
///
/// ```
/// let v = jkrdem::scene::impact::batch::grid(1.0, 100.0, 3, true);
/// assert!((v[1] - 10.0).abs() < 1e-12);
/// ```
pub fn grid(from: f64, to: f64, count: usize, log: bool) -> Vec<f64> {
    if count == 1 {
        return vec![from];
    }
    (0..count)
        .map(|i| {
            let f = i as f64 / (count - 1) as f64;
            if log {
                (from.ln() + f * (to.ln() - from.ln())).exp()
            } else {
                from + f * (to - from)
            }
        })
        .collect()
}
