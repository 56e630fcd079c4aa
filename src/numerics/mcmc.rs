//! Affine-invariant ensemble sampler (Goodman & Weare 2010, stretch move), written
//! on rand / rand_distr, seeded and reproducible whatever the number of threads.
//!
//! Walkers are split in two halves; each half moves in parallel given the other:
//! for walker `k`, a partner `j` from the other half, `z ~ g(z) ∝ z^(-1/2)` on
//! `[1/a, a]` (`z = ((a - 1) U + 1)^2 / a`), proposal `Y = X_j + z (X_k - X_j)`,
//! accepted with probability `min(1, z^(d-1) exp(ln p(Y) - ln p(X_k)))`, `d` the
//! dimension ([`sample_n`]: any `d`; [`sample`]: the normal fit's `d = 2`).
//! Walker `k` owns the stream `StdRng::seed_from_u64(seed + k)`.

use crate::error::{InvalidParam, Result};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use rand_distr::{Distribution, StandardNormal};
use rayon::prelude::*;
use serde::Serialize;

/// Sampler settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct McmcSettings {
    /// Walkers (even, >= 4; default 32).
    pub walkers: usize,
    /// Samples kept after burn-in, all walkers together (default 10000).
    pub samples: usize,
    /// Ensemble steps discarded first (default 500).
    pub burn_in: usize,
    /// Seed (default 1).
    pub seed: u64,
    /// Stretch scale `a` (default 2).
    pub stretch: f64,
}

impl Default for McmcSettings {
    fn default() -> Self {
        Self { walkers: 32, samples: 10_000, burn_in: 500, seed: 1, stretch: 2.0 }
    }
}

/// Posterior samples of `theta` (the normal fit: `(alpha, ln v_c0)`; the tangential
/// fit: its free parameters in their order).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Chain {
    /// Samples in order of (step, walker), each of the sampler's dimension.
    #[serde(skip)]
    pub samples: Vec<Vec<f64>>,
    /// `ln p` of each sample.
    #[serde(skip)]
    pub log_post: Vec<f64>,
    /// Walker of each sample.
    #[serde(skip)]
    pub walker: Vec<usize>,
    /// Step (after burn-in) of each sample.
    #[serde(skip)]
    pub step: Vec<usize>,
    /// Fraction of accepted proposals after burn-in.
    pub acceptance: f64,
    /// Log-density evaluations, burn-in included.
    pub evaluations: u64,
}

struct Walker {
    x: Vec<f64>,
    lp: f64,
    rng: StdRng,
    accepted: u64,
}

/// Sample `ln p` (`-inf` outside the support) of `theta = (alpha, ln v_c0)` with
/// walkers started at `init + init_sd * N(0, 1)` (restarted until finite): [`sample_n`]
/// in two dimensions.
pub fn sample<F>(log_p: F, init: [f64; 2], init_sd: [f64; 2], s: &McmcSettings) -> Result<Chain>
where
    F: Fn([f64; 2]) -> f64 + Sync,
{
    sample_n(|x| log_p([x[0], x[1]]), &init, &init_sd, s)
}

/// Sample `ln p` (`-inf` outside the support) in `d = init.len()` dimensions with
/// walkers started at `init + init_sd * N(0, 1)` coordinate by coordinate (restarted
/// until finite).
///
/// ```
/// use jkrdem::numerics::mcmc::{marginal, sample_n, McmcSettings};
/// let s = McmcSettings { walkers: 16, samples: 4000, burn_in: 200, ..McmcSettings::default() };
/// // A standard normal in 3 dimensions.
/// let c = sample_n(|x| -0.5 * x.iter().map(|v| v * v).sum::<f64>(), &[0.0; 3], &[1.0; 3], &s).unwrap();
/// let m = marginal(&c.samples.iter().map(|x| x[2]).collect::<Vec<_>>());
/// assert!(m.mean.abs() < 0.2 && (m.sd - 1.0).abs() < 0.2);
/// ```
pub fn sample_n<F>(log_p: F, init: &[f64], init_sd: &[f64], s: &McmcSettings) -> Result<Chain>
where
    F: Fn(&[f64]) -> f64 + Sync,
{
    if s.walkers < 4 || !s.walkers.is_multiple_of(2) {
        return Err(InvalidParam::new("fit.walkers", s.walkers, "even and >= 4").into());
    }
    if s.samples == 0 {
        return Err(InvalidParam::new("fit.samples", s.samples, ">= 1").into());
    }
    if s.stretch.is_nan() || s.stretch <= 1.0 {
        return Err(InvalidParam::new("stretch", s.stretch, "> 1").into());
    }
    let d = init.len();
    if d == 0 || init_sd.len() != d {
        return Err(InvalidParam::new("sampler dimension", d, ">= 1, with one init_sd per coordinate").into());
    }
    let mut ws: Vec<Walker> = (0..s.walkers)
        .into_par_iter()
        .map(|k| {
            let mut rng = StdRng::seed_from_u64(s.seed.wrapping_add(k as u64));
            let mut x = init.to_vec();
            let mut lp = f64::NEG_INFINITY;
            for _ in 0..1000 {
                for i in 0..d {
                    let z: f64 = StandardNormal.sample(&mut rng);
                    x[i] = init[i] + init_sd[i] * z;
                }
                lp = log_p(&x);
                if lp.is_finite() {
                    break;
                }
            }
            if !lp.is_finite() {
                x = init.to_vec();
                lp = log_p(&x);
            }
            Walker { x, lp, rng, accepted: 0 }
        })
        .collect();
    let half = s.walkers / 2;
    let steps = s.burn_in + s.samples.div_ceil(s.walkers);
    let a = s.stretch;
    let dm1 = (d - 1) as f64;
    let mut chain = Chain {
        samples: Vec::with_capacity(steps * s.walkers),
        log_post: Vec::new(),
        walker: Vec::new(),
        step: Vec::new(),
        acceptance: 0.0,
        evaluations: s.walkers as u64,
    };
    for step in 0..steps {
        for h in 0..2 {
            let (first, second) = ws.split_at_mut(half);
            let (moving, other) = if h == 0 { (first, &*second) } else { (second, &*first) };
            let others: Vec<&[f64]> = other.iter().map(|w| w.x.as_slice()).collect();
            moving.par_iter_mut().for_each(|w| {
                let j = w.rng.random_range(0..others.len());
                let u: f64 = w.rng.random();
                let z = ((a - 1.0) * u + 1.0).powi(2) / a;
                let xj = others[j];
                let y: Vec<f64> = (0..d).map(|i| xj[i] + z * (w.x[i] - xj[i])).collect();
                let lpy = log_p(&y);
                let ln_acc = dm1 * z.ln() + lpy - w.lp; // z^(d-1)
                let r: f64 = w.rng.random();
                if lpy.is_finite() && r.ln() < ln_acc {
                    w.x = y;
                    w.lp = lpy;
                    if step >= s.burn_in {
                        w.accepted += 1;
                    }
                }
            });
        }
        chain.evaluations += s.walkers as u64;
        if step >= s.burn_in {
            for (k, w) in ws.iter().enumerate() {
                if chain.samples.len() < s.samples {
                    chain.samples.push(w.x.clone());
                    chain.log_post.push(w.lp);
                    chain.walker.push(k);
                    chain.step.push(step - s.burn_in);
                }
            }
        }
    }
    let kept_steps = (steps - s.burn_in) as f64;
    chain.acceptance = ws.iter().map(|w| w.accepted).sum::<u64>() as f64 / (kept_steps * s.walkers as f64);
    Ok(chain)
}

/// Mean, standard deviation and the 16/50/84% quantiles of one coordinate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Marginal {
    /// Mean.
    pub mean: f64,
    /// Standard deviation.
    pub sd: f64,
    /// 16% quantile.
    pub q16: f64,
    /// Median.
    pub q50: f64,
    /// 84% quantile.
    pub q84: f64,
}

/// Summary of values `x`.
pub fn marginal(x: &[f64]) -> Marginal {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    let mut s = x.to_vec();
    s.sort_by(f64::total_cmp);
    Marginal { mean, sd: var.sqrt(), q16: quantile(&s, 0.16), q50: quantile(&s, 0.5), q84: quantile(&s, 0.84) }
}

/// Quantile `p` of sorted values (linear interpolation).
pub fn quantile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let t = p * (sorted.len() - 1) as f64;
    let i = t.floor() as usize;
    let j = (i + 1).min(sorted.len() - 1);
    sorted[i] + (t - i as f64) * (sorted[j] - sorted[i])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_one_dimensional_gaussian_is_recovered() {
        // N(3, 0.5^2). 32 walkers x 625 steps; the stretch move's autocorrelation time on
        // a Gaussian is a few tens of steps, so the 20000 samples hold about 1000
        // independent ones: standard errors of about 0.016 (mean) and 0.011 (sd); the
        // tolerance is 4 of them.
        let s = McmcSettings { samples: 20_000, burn_in: 300, seed: 7, ..McmcSettings::default() };
        let c = sample_n(|x| -0.5 * ((x[0] - 3.0) / 0.5).powi(2), &[0.0], &[1.0], &s).unwrap();
        assert_eq!(c.samples.len(), 20_000);
        let m = marginal(&c.samples.iter().map(|x| x[0]).collect::<Vec<_>>());
        assert!((m.mean - 3.0).abs() < 0.065, "{m:?}");
        assert!((m.sd - 0.5).abs() < 0.045, "{m:?}");
        // The 16/84% quantiles of a normal are mean -/+ sd.
        assert!((m.q84 - m.q16 - 1.0).abs() < 0.1, "{m:?}");
        assert!(c.acceptance > 0.3 && c.acceptance < 0.95, "{}", c.acceptance);
        // Seeded: the same chain again, bit for bit.
        let again = sample_n(|x| -0.5 * ((x[0] - 3.0) / 0.5).powi(2), &[0.0], &[1.0], &s).unwrap();
        assert_eq!(c, again);
    }

    #[test]
    fn quantiles_interpolate_and_bad_settings_are_named() {
        assert_eq!(quantile(&[0.0, 1.0, 2.0, 3.0, 4.0], 0.5), 2.0);
        assert_eq!(quantile(&[0.0, 10.0], 0.25), 2.5);
        assert!(quantile(&[], 0.5).is_nan());
        let bad = McmcSettings { walkers: 5, ..McmcSettings::default() };
        let e = sample_n(|_| 0.0, &[0.0], &[1.0], &bad).unwrap_err();
        assert!(e.to_string().contains("fit.walkers"), "{e}");
    }
}
