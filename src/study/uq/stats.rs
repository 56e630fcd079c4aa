//! Summary statistics of an observable over the samples of a study: moments, sample
//! quantiles, bootstrap confidence intervals, the split of the variance between
//! parameter uncertainty and seed-to-seed randomness, and convergence with sample count.
//!
//! The data are `groups[i]`: the replicas (seeds) of sample `i`.

use super::key::derive;
use rand::{RngExt, SeedableRng};
use serde::Serialize;
use statrs::statistics::Statistics;

/// Sample mean (statrs).
pub fn mean(x: &[f64]) -> f64 {
    x.iter().mean()
}

/// Sample standard deviation with the `n - 1` divisor (statrs); 0 for one value.
pub fn sd(x: &[f64]) -> f64 {
    if x.len() < 2 {
        0.0
    } else {
        x.iter().std_dev()
    }
}

/// Sample quantile at probability `p` of *sorted* data, Hyndman & Fan (1996) type 7
/// (linear interpolation between order statistics, `h = (n - 1) p`; R's default).
pub fn quantile_sorted(sorted: &[f64], p: f64) -> f64 {
    let n = sorted.len();
    if n == 1 {
        return sorted[0];
    }
    let h = (n - 1) as f64 * p.clamp(0.0, 1.0);
    let (lo, frac) = (h.floor() as usize, h - h.floor());
    if lo + 1 >= n {
        sorted[n - 1]
    } else {
        sorted[lo] + frac * (sorted[lo + 1] - sorted[lo])
    }
}

/// Percentile bootstrap (Efron & Tibshirani 1993, §13.3): `resamples` draws of the
/// groups with replacement (Xoshiro256++ seeded by `seed`), `stat` on each; returns the
/// `(1 - level)/2` and `(1 + level)/2` quantiles of the bootstrap distribution.
pub fn bootstrap_ci(
    groups: &[Vec<f64>],
    stat: impl Fn(&[f64]) -> f64,
    resamples: usize,
    level: f64,
    seed: u64,
) -> [f64; 2] {
    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(seed);
    let n = groups.len();
    let mut buf = Vec::new();
    let mut stats: Vec<f64> = (0..resamples)
        .map(|_| {
            buf.clear();
            for _ in 0..n {
                buf.extend_from_slice(&groups[rng.random_range(0..n)]);
            }
            stat(&buf)
        })
        .collect();
    stats.sort_by(f64::total_cmp);
    [quantile_sorted(&stats, 0.5 * (1.0 - level)), quantile_sorted(&stats, 0.5 * (1.0 + level))]
}

/// The variance split by one-way random-effects analysis of variance (method of
/// moments): with `R` replicas per sample, seed variance `s_w^2` = mean within-sample
/// variance, parameter variance `s_b^2 - s_w^2 / R` (clamped at 0), `s_b^2` the variance
/// of the sample means; by the law of total variance they add to the total.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct VarianceSplit {
    /// Replicas per sample.
    pub replicas: usize,
    /// Variance due to the uncertain parameters.
    pub parameter_variance: f64,
    /// Variance due to the seed (seed-to-seed randomness).
    pub seed_variance: f64,
    /// `parameter_variance / (parameter_variance + seed_variance)`.
    pub parameter_fraction: f64,
}

/// The variance split of groups with equal replica counts `>= 2`; `None` otherwise.
pub fn variance_split(groups: &[Vec<f64>]) -> Option<VarianceSplit> {
    let r = groups.first()?.len();
    if r < 2 || groups.len() < 2 || groups.iter().any(|g| g.len() != r) {
        return None;
    }
    let within: Vec<f64> = groups.iter().map(|g| sd(g).powi(2)).collect();
    let means: Vec<f64> = groups.iter().map(|g| mean(g)).collect();
    let sw2 = mean(&within);
    let sp2 = (sd(&means).powi(2) - sw2 / r as f64).max(0.0);
    let tot = sp2 + sw2;
    Some(VarianceSplit {
        replicas: r,
        parameter_variance: sp2,
        seed_variance: sw2,
        parameter_fraction: if tot > 0.0 { sp2 / tot } else { 0.0 },
    })
}

/// One point of a convergence curve: estimates from the first `n` samples.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ConvergencePoint {
    /// Samples used.
    pub n: usize,
    /// Mean.
    pub mean: f64,
    /// Standard deviation (all runs).
    pub sd: f64,
    /// Standard error of the mean: sd of the sample means / sqrt(n).
    pub se_mean: f64,
}

/// Estimates from the first `n` samples for `n = 8, 16, 32, ...` and the total.
pub fn convergence(groups: &[Vec<f64>]) -> Vec<ConvergencePoint> {
    let mut ns = vec![];
    let mut n = 8;
    while n < groups.len() {
        ns.push(n);
        n *= 2;
    }
    ns.push(groups.len());
    ns.into_iter()
        .filter(|&n| n >= 2)
        .map(|n| {
            let flat: Vec<f64> = groups[..n].iter().flatten().copied().collect();
            let means: Vec<f64> = groups[..n].iter().map(|g| mean(g)).collect();
            ConvergencePoint { n, mean: mean(&flat), sd: sd(&flat), se_mean: sd(&means) / (n as f64).sqrt() }
        })
        .collect()
}

/// The statistics of one observable.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ObservableStats {
    /// Samples (parameter draws).
    pub samples: usize,
    /// Runs (samples times replicas).
    pub runs: usize,
    /// Mean over all runs.
    pub mean: f64,
    /// Standard deviation over all runs.
    pub sd: f64,
    /// Standard error of the mean (from the sample means).
    pub se_mean: f64,
    /// `(p, quantile)` pairs.
    pub quantiles: Vec<(f64, f64)>,
    /// Bootstrap 95% confidence interval of the mean.
    pub mean_ci95: [f64; 2],
    /// Bootstrap 95% confidence interval of the standard deviation.
    pub sd_ci95: [f64; 2],
    /// Parameter/seed split (with replicas >= 2).
    pub split: Option<VarianceSplit>,
    /// Convergence of the estimates with sample count.
    pub convergence: Vec<ConvergencePoint>,
}

/// All statistics of one observable: `probs` the quantile probabilities, `resamples`
/// bootstrap draws, `seed` for the bootstrap.
pub fn observable_stats(groups: &[Vec<f64>], probs: &[f64], resamples: usize, seed: u64) -> ObservableStats {
    let flat: Vec<f64> = groups.iter().flatten().copied().collect();
    let mut sorted = flat.clone();
    sorted.sort_by(f64::total_cmp);
    let means: Vec<f64> = groups.iter().map(|g| mean(g)).collect();
    ObservableStats {
        samples: groups.len(),
        runs: flat.len(),
        mean: mean(&flat),
        sd: sd(&flat),
        se_mean: sd(&means) / (groups.len() as f64).sqrt(),
        quantiles: probs.iter().map(|&p| (p, quantile_sorted(&sorted, p))).collect(),
        mean_ci95: bootstrap_ci(groups, mean, resamples, 0.95, derive(seed, &[1])),
        sd_ci95: bootstrap_ci(groups, sd, resamples, 0.95, derive(seed, &[2])),
        split: variance_split(groups),
        convergence: convergence(groups),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_type7() {
        let x = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(quantile_sorted(&x, 0.5), 2.5);
        assert_eq!(quantile_sorted(&x, 0.0), 1.0);
        assert_eq!(quantile_sorted(&x, 1.0), 4.0);
        assert!((quantile_sorted(&x, 0.9) - 3.7).abs() < 1e-12);
    }

    #[test]
    fn variance_split_recovers_components() {
        // x_ij = p_i + s_ij: p_i spread with variance 4, seed noise with variance 1.
        let groups: Vec<Vec<f64>> = (0..4000)
            .map(|i| {
                let p = 2.0 * super::super::dist::phi_inv(super::super::key::unit(derive(1, &[i])));
                (0..4).map(|r| p + super::super::dist::phi_inv(super::super::key::unit(derive(2, &[i, r])))).collect()
            })
            .collect();
        let s = variance_split(&groups).unwrap();
        assert!((s.parameter_variance - 4.0).abs() < 0.3, "{s:?}");
        assert!((s.seed_variance - 1.0).abs() < 0.06, "{s:?}");
        let st = observable_stats(&groups, &[0.5], 200, 3);
        assert!(st.mean_ci95[0] < st.mean && st.mean < st.mean_ci95[1]);
        assert!((st.sd - 5f64.sqrt()).abs() < 0.1);
        assert_eq!(st.convergence.last().unwrap().n, 4000);
    }
}
