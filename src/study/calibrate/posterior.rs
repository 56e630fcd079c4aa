//! The calibration posterior: one emulator per target (observable and scene variant)
//! over the unit box of the free parameters, the Gaussian likelihood of the targets, its
//! sampling by the ensemble sampler of the fits ([`crate::numerics::mcmc`]), the
//! sequential-design rule and the reachability check.
//!
//! In the unit coordinates `u` (each parameter mapped to [0, 1], log-scaled where the
//! file asks) the prior is uniform on the box, and
//!
//! `ln p(u) = sum_t [ -(y_t - m_t(u))^2 / (2 V_t(u)) - ln V_t(u) / 2 ]`,
//! `V_t(u) = sd_t^2 + v_t(u) + s_t^2`,
//!
//! with `y_t`, `sd_t` the target and its measurement sd, `m_t`, `v_t` the emulator's mean
//! and variance of the seed-averaged observable, and `s_t^2` the seed-to-seed variance
//! of one packing (the measured packing is one bed too).

use super::targets::Target;
use crate::error::{Error, Result};
use crate::numerics::emulator::{Emulator, EmulatorOptions};
use crate::numerics::mcmc::{marginal, quantile, sample_n, McmcSettings};

/// Nugget levels tried when there is one seed per point (no measured seed noise), as
/// fractions of the variance of the outputs; the one of the largest marginal likelihood
/// is kept.
pub const NUGGET_GRID: [f64; 7] = [1e-6, 1e-4, 1e-3, 1e-2, 3e-2, 0.1, 0.3];

/// What predicts one target's observable over the unit box.
pub enum Model {
    /// A Gaussian-process emulator.
    Gp(Box<Emulator>),
    /// Every training value equal: the observable does not respond to the parameters
    /// (in the box and at the points run); its value.
    Constant(f64),
}

/// One target with its model.
pub struct Emulated {
    /// The target.
    pub target: Target,
    /// Its model.
    pub model: Model,
    /// The seed-to-seed variance of one packing, the observable's units squared.
    pub seed_var: f64,
}

impl Emulated {
    /// Fit the model of `target` to the seed means `y` at unit points `u` (`noise_var`:
    /// the variance of each mean from its `seeds` replicas, used where `seeds >= 2`; with
    /// one seed the nugget is chosen from [`NUGGET_GRID`] by marginal likelihood): see
    /// [`fit_model`].
    pub fn fit(target: Target, u: &[Vec<f64>], y: &[f64], noise_var: &[f64], seeds: usize) -> Result<Self> {
        let (model, seed_var) = fit_model(target.name(), u, y, noise_var, seeds)?;
        Ok(Self { target, model, seed_var })
    }

    /// The model's mean and variance (emulator uncertainty only) at unit point `u`.
    pub fn predict(&self, u: &[f64]) -> (f64, f64) {
        predict_model(&self.model, u)
    }

    /// The likelihood variance `V_t(u)` and the standardised misfit `(y_t - m_t) / sqrt(V_t)`.
    pub fn misfit(&self, u: &[f64]) -> (f64, f64) {
        let (m, v) = self.predict(u);
        let var = self.target.sd.powi(2) + v + self.seed_var;
        (var, (self.target.value - m) / var.sqrt())
    }
}

/// The model of one observable (`name`, for errors) from its seed means `y` at unit
/// points `u`, and the seed-to-seed variance of one packing (the observable's units
/// squared): a [`Model::Constant`] where every mean is equal (its within-point variance
/// from the replicas where `seeds >= 2`); otherwise a Gaussian process whose nugget is
/// the measured variance of each mean `noise_var` (`seeds >= 2`) or, with one seed, the
/// level of [`NUGGET_GRID`] (times the outputs' variance) of the largest marginal
/// likelihood. The seed variance is the nugget times `seeds`.
pub fn fit_model(name: &str, u: &[Vec<f64>], y: &[f64], noise_var: &[f64], seeds: usize) -> Result<(Model, f64)> {
    let (lo, hi) = y.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
    if hi - lo <= 1e-12 * lo.abs().max(1e-300) {
        let within =
            if seeds >= 2 { noise_var.iter().sum::<f64>() / noise_var.len() as f64 * seeds as f64 } else { 0.0 };
        return Ok((Model::Constant(lo), within));
    }
    let opts = EmulatorOptions::default();
    let em = if seeds >= 2 {
        Emulator::fit(u, y, noise_var, &EmulatorOptions { replicas: seeds, ..opts })?
    } else {
        let n = y.len() as f64;
        let m = y.iter().sum::<f64>() / n;
        let var = y.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0);
        let mut best: Option<Emulator> = None;
        for g in NUGGET_GRID {
            let Ok(e) = Emulator::fit(u, y, &vec![g * var; y.len()], &opts) else { continue };
            if best.as_ref().is_none_or(|b| e.log_likelihood() > b.log_likelihood()) {
                best = Some(e);
            }
        }
        best.ok_or_else(|| Error::Analysis(format!("emulator of {name}: no nugget level fits")))?
    };
    let seed_var = em.nugget() * seeds as f64;
    Ok((Model::Gp(Box::new(em)), seed_var))
}

/// The mean and variance (emulator uncertainty only) of `model` at unit point `u`.
pub fn predict_model(model: &Model, u: &[f64]) -> (f64, f64) {
    match model {
        Model::Constant(c) => (*c, 0.0),
        Model::Gp(e) => {
            let (m, v) = e.predict(&[u.to_vec()]);
            (m[0], v[0])
        }
    }
}

/// The log posterior at unit point `u` (up to a constant): `-inf` outside the box or
/// where a prediction is not finite.
pub fn log_posterior(models: &[Emulated], u: &[f64]) -> f64 {
    if u.iter().any(|v| !(0.0..=1.0).contains(v)) {
        return f64::NEG_INFINITY;
    }
    let mut lp = 0.0;
    for m in models {
        let (var, z) = m.misfit(u);
        if !(var.is_finite() && z.is_finite() && var > 0.0) {
            return f64::NEG_INFINITY;
        }
        lp -= 0.5 * (z * z + var.ln());
    }
    lp
}

/// Posterior samples in the unit box.
pub struct Samples {
    /// The samples, unit coordinates.
    pub u: Vec<Vec<f64>>,
    /// `ln p` of each.
    pub log_post: Vec<f64>,
    /// The sampler's acceptance fraction.
    pub acceptance: f64,
}

impl Samples {
    /// Mean and sd of unit coordinate `j`.
    pub fn mean_sd(&self, j: usize) -> (f64, f64) {
        let m = marginal(&self.u.iter().map(|r| r[j]).collect::<Vec<_>>());
        (m.mean, m.sd)
    }

    /// Every `n`-th sample (about `k` of them).
    pub fn thinned(&self, k: usize) -> Vec<(Vec<f64>, f64)> {
        let step = (self.u.len() / k.max(1)).max(1);
        self.u.iter().zip(&self.log_post).step_by(step).map(|(u, l)| (u.clone(), *l)).collect()
    }
}

/// Sample the posterior in `d` dimensions: 32 walkers, 6000 samples after 400 burn-in
/// steps, started around the best point of `pool` (unit coordinates).
pub fn sample(models: &[Emulated], pool: &[Vec<f64>], seed: u64) -> Result<Samples> {
    sample_with_prior(models, &|_| 0.0, pool, seed)
}

/// [`sample`] with `log_prior(u)` (the log density beyond the uniform box, e.g. a fit's
/// posterior, [`super::prior`]) added to [`log_posterior`].
pub fn sample_with_prior(
    models: &[Emulated],
    log_prior: &(dyn Fn(&[f64]) -> f64 + Sync),
    pool: &[Vec<f64>],
    seed: u64,
) -> Result<Samples> {
    let lp = |u: &[f64]| log_posterior(models, u) + log_prior(u);
    let best = pool
        .iter()
        .map(|u| (lp(u), u))
        .filter(|(l, _)| l.is_finite())
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, u)| u.clone())
        .ok_or_else(|| Error::Analysis("calibration: the posterior is zero everywhere in the box".into()))?;
    let d = best.len();
    let s = McmcSettings { walkers: 32, samples: 6000, burn_in: 400, seed, stretch: 2.0 };
    let chain = sample_n(lp, &best, &vec![0.05; d], &s)?;
    Ok(Samples { u: chain.samples, log_post: chain.log_post, acceptance: chain.acceptance })
}

/// The marginal of physical values `x`: mean, sd, 2.5% and 97.5% quantiles.
pub fn summary(x: &[f64]) -> (f64, f64, f64, f64) {
    let m = marginal(x);
    let mut s = x.to_vec();
    s.sort_by(f64::total_cmp);
    (m.mean, m.sd, quantile(&s, 0.025), quantile(&s, 0.975))
}

/// The next `k` unit points: among posterior draws (about 400, thinned), the largest
/// score `w(u) sum_t v_t(u) / (sd_t^2 + s_t^2)`, the emulator variance relative to the
/// rest of the likelihood variance weighted by the posterior density relative to its
/// largest, `w = exp(ln p - max ln p)`. Picked one at a time; after each pick (and for
/// each point already run) the scores are multiplied by `1 - exp(-|u - u_p|^2 / (2 l^2))`,
/// `l` half the mean posterior sd of the unit coordinates (at least 0.005), so a batch
/// spreads over the posterior and never repeats a point.
pub fn pick(models: &[Emulated], post: &Samples, run: &[Vec<f64>], k: usize) -> Vec<Vec<f64>> {
    let cand = post.thinned(400);
    let top = cand.iter().map(|c| c.1).fold(f64::NEG_INFINITY, f64::max);
    let d = run.first().map_or(1, Vec::len);
    let l = ((0..d).map(|j| post.mean_sd(j).1).sum::<f64>() / d as f64 * 0.5).max(0.005);
    let mut score: Vec<f64> = cand
        .iter()
        .map(|(u, lp)| {
            let rel: f64 = models.iter().map(|m| m.predict(u).1 / (m.target.sd.powi(2) + m.seed_var)).sum();
            (lp - top).exp() * rel
        })
        .collect();
    let repel = |score: &mut [f64], p: &[f64]| {
        for (s, (u, _)) in score.iter_mut().zip(&cand) {
            let r2: f64 = u.iter().zip(p).map(|(a, b)| (a - b).powi(2)).sum();
            *s *= 1.0 - (-r2 / (2.0 * l * l)).exp();
        }
    };
    for p in run {
        repel(&mut score, p);
    }
    let mut out = vec![];
    while out.len() < k {
        let Some(i) = (0..cand.len())
            .filter(|&i| score[i].is_finite() && score[i] > 0.0)
            .max_by(|&a, &b| score[a].total_cmp(&score[b]))
        else {
            break;
        };
        let p = cand[i].0.clone();
        repel(&mut score, &p);
        out.push(p);
    }
    out
}

/// Whether a target is reachable in the box: the smallest `|y_t - m_t(u)| / sqrt(V_t(u))`
/// over the unit points `pool`, and the prediction there (mean, sd of `v_t + s_t^2`).
/// A target whose smallest misfit exceeds 3 is "unreachable within the bounds".
pub fn reach(m: &Emulated, pool: &[Vec<f64>]) -> (f64, f64, f64) {
    let mut best = (f64::INFINITY, f64::NAN, f64::NAN);
    for u in pool {
        let (_, z) = m.misfit(u);
        if z.abs() < best.0 {
            let (mean, v) = m.predict(u);
            best = (z.abs(), mean, (v + m.seed_var).sqrt());
        }
    }
    best
}
