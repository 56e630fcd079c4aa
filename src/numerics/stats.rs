//! Summary statistics of an observable over the samples of a study: moments, sample
//! quantiles, bootstrap confidence intervals, the split of the variance between
//! parameter uncertainty and seed-to-seed randomness, and convergence with sample count.
//!
//! The data are `groups[i]`: the replicas (seeds) of sample `i`.

use super::hash::derive;
use rand::{Rng, SeedableRng};
use rayon::prelude::*;
use serde::Serialize;
use statrs::statistics::Statistics;

/// A dimension (of an emulator's training points, of a design's pool) is log-scaled
/// when its values are all positive and `max / min > LOG_SPAN`.
pub const LOG_SPAN: f64 = 10.0;

/// Whether a dimension whose values span `[lo, hi]` is log-scaled: all positive and
/// `hi / lo > LOG_SPAN`.
///
/// ```
/// use jkrdem::numerics::stats::log_scaled_range;
/// assert!(log_scaled_range(1e-4, 1e-1) && !log_scaled_range(0.1, 0.4) && !log_scaled_range(-1.0, 100.0));
/// ```
pub fn log_scaled_range(lo: f64, hi: f64) -> bool {
    lo > 0.0 && hi > LOG_SPAN * lo
}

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

/// The resamples of a bootstrap over `n` items: `resamples` lists of `n` indices in
/// `0..n`, drawn in order (resample 0's `n` draws first) from one Xoshiro256++ stream
/// seeded by `seed` (`random_range(0..n)`), and `eval` on each batch of up to `lanes`
/// consecutive resamples (their indices concatenated; one result per resample). The
/// draws stay one sequential stream; the evaluations run in parallel (rayon, with a
/// per-job scratch from `init`) while the next batch is drawn, so the results are those
/// of a sequential loop whatever the thread count.
pub fn bootstrap_map<S, T: Send>(
    n: usize,
    resamples: usize,
    seed: u64,
    lanes: usize,
    init: impl Fn() -> S + Sync + Send,
    eval: impl Fn(&mut S, &[u32]) -> Vec<T> + Sync + Send,
) -> Vec<T> {
    assert!(n <= u32::MAX as usize, "bootstrap over {n} items");
    if n == 0 {
        // Nothing to draw: `eval` gets one empty resample per call.
        return (0..resamples).flat_map(|_| eval(&mut init(), &[])).collect();
    }
    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut draw = |k: usize, buf: &mut Vec<u32>| {
        buf.clear();
        buf.extend((0..k * n).map(|_| below(&mut rng, n as u32)));
    };
    // Resamples per batch: about 2^22 indices (16 MiB), a whole number of lanes if that
    // fits, else fewer (at least one).
    let per = match (1 << 22) / n {
        k if k >= lanes => k / lanes * lanes,
        k => k.max(1),
    };
    let (mut cur, mut next) = (Vec::new(), Vec::new());
    draw(per.min(resamples), &mut cur);
    let mut out = Vec::with_capacity(resamples);
    while out.len() < resamples {
        let left = resamples - out.len() - cur.len() / n;
        let (_, part) = rayon::join(
            || draw(per.min(left), &mut next),
            || cur.par_chunks(lanes * n).map_init(&init, |s, ix| eval(s, ix)).collect::<Vec<_>>(),
        );
        out.extend(part.into_iter().flatten());
        std::mem::swap(&mut cur, &mut next);
    }
    out
}

/// `rng.random_range(0..n)` (rand 0.10, `n` a `usize` up to `u32::MAX`) inlined, the
/// same draws at 60% of the cost: the high half of the widening product of a `u32` draw
/// and `n`, plus the carry from a second draw when the low half is within `n` of
/// wrapping (rand's `UniformInt::<u32>::sample_single_inclusive`).
#[inline(always)]
fn below(rng: &mut rand::rngs::Xoshiro256PlusPlus, n: u32) -> u32 {
    let m = rng.next_u32() as u64 * n as u64;
    let (hi, lo) = ((m >> 32) as u32, m as u32);
    if lo > n.wrapping_neg() {
        let carry = lo.checked_add(((rng.next_u32() as u64 * n as u64) >> 32) as u32).is_none();
        hi + carry as u32
    } else {
        hi
    }
}

/// A statistic of the runs with a bootstrap interval in [`observable_stats`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Moment {
    /// [`mean`].
    Mean,
    /// [`sd`].
    Sd,
}

/// The one-pass moments of statrs' [`mean`] and [`sd`] (`OnlineMoments<2>::push`,
/// Welford 1962): the same operations in the same order, so the same bits.
#[derive(Debug, Clone, Copy, Default)]
struct Welford {
    count: u64,
    mean: f64,
    m2: f64,
}

impl Welford {
    #[inline(always)]
    fn push(&mut self, x: f64) {
        self.count += 1;
        let delta = x - self.mean;
        let new_mean = self.mean + delta / self.count as f64;
        self.m2 += delta * (x - new_mean);
        self.mean = new_mean;
    }

    fn get(&self, m: Moment) -> f64 {
        match m {
            Moment::Mean if self.count == 0 => f64::NAN,
            Moment::Mean => self.mean,
            Moment::Sd if self.count < 2 => 0.0,
            Moment::Sd => (self.m2 / (self.count - 1) as f64).sqrt(),
        }
    }
}

/// Resamples evaluated in lockstep by [`lockstep`].
const LANES: usize = 8;

/// [`Welford`] on `LANES` resamples at once (`ix`: their indices, one after the other),
/// of groups `flat[i r..(i + 1) r]`: independent chains, so the divisions overlap (one
/// chain alone waits on each division in turn), and one count for all.
fn lockstep(flat: &[f64], r: usize, ix: &[u32]) -> [Welford; LANES] {
    let n = ix.len() / LANES;
    let (mut mean, mut m2, mut count) = ([0.0; LANES], [0.0; LANES], 0u64);
    for j in 0..n {
        let at: [usize; LANES] = std::array::from_fn(|l| ix[l * n + j] as usize * r);
        for q in 0..r {
            count += 1;
            let c = count as f64;
            for l in 0..LANES {
                let x = flat[at[l] + q];
                let delta = x - mean[l];
                let new_mean = mean[l] + delta / c;
                m2[l] += delta * (x - new_mean);
                mean[l] = new_mean;
            }
        }
    }
    std::array::from_fn(|l| Welford { count, mean: mean[l], m2: m2[l] })
}

/// Percentile bootstrap (Efron & Tibshirani 1993, §13.3): `resamples` draws of the
/// groups with replacement (Xoshiro256++ seeded by `seed`, [`bootstrap_map`]), the
/// statistic on the runs of each; returns the `(1 - level)/2` and `(1 + level)/2`
/// quantiles of the bootstrap distribution.
pub fn bootstrap_ci(groups: &[Vec<f64>], stat: Moment, resamples: usize, level: f64, seed: u64) -> [f64; 2] {
    let flat: Vec<f64> = groups.iter().flatten().copied().collect();
    let mut starts = Vec::with_capacity(groups.len() + 1);
    starts.push(0);
    starts.extend(groups.iter().scan(0, |s, g| {
        *s += g.len();
        Some(*s)
    }));
    let n = groups.len();
    // Groups of one length `r` (the usual case): group `i` is `flat[i r..(i + 1) r]`.
    let r = groups.first().map_or(0, Vec::len);
    let even = groups.iter().all(|g| g.len() == r);
    let mut stats = bootstrap_map(
        n,
        resamples,
        seed,
        LANES,
        || (),
        |_, ix| {
            if even && ix.len() == LANES * n {
                return lockstep(&flat, r, ix).iter().map(|w| w.get(stat)).collect();
            }
            let mut w = vec![Welford::default(); ix.len().checked_div(n).unwrap_or(1)];
            for (w, ix) in w.iter_mut().zip(ix.chunks(n.max(1))) {
                for &i in ix {
                    flat[starts[i as usize]..starts[i as usize + 1]].iter().for_each(|&x| w.push(x));
                }
            }
            w.iter().map(|w| w.get(stat)).collect()
        },
    );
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

/// The 95% intervals of a [`VarianceSplit`]: how well the replicas resolve the
/// parameter share.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SplitIntervals {
    /// 95% interval of the parameter share `s_p^2 / (s_p^2 + s_w^2)` (the intraclass
    /// correlation): the exact normal-theory interval of the balanced one-way random
    /// effects model (Searle 1971, §9.6): with `F = MS_between / MS_within` on
    /// `(n - 1, n (R - 1))` degrees of freedom, `F_lo = F / F_{0.975}`, `F_hi = F / F_{0.025}`,
    /// and the share's bounds `(F_x - 1) / (F_x + R - 1)`, clamped to [0, 1].
    pub parameter_fraction_ci95: [f64; 2],
    /// Parameter standard deviation `s_p` (the spread of the mean over the parameters).
    pub parameter_sd: f64,
    /// Its 95% interval, `s_w sqrt(q / (1 - q))` at the share's bounds `q` (the seed sd
    /// taken as known; conservative: 97.5% coverage at 20 samples x 3 replicas).
    pub parameter_sd_ci95: [f64; 2],
    /// Seed-to-seed standard deviation `s_w`.
    pub seed_sd: f64,
}

/// The intervals of the variance split of groups with equal replica counts `>= 2` (at
/// least 3 groups); `None` otherwise.
///
/// ```
/// use jkrdem::numerics::stats::split_intervals;
/// // Three samples far apart, replicas close: the share is near 1.
/// let g = vec![vec![0.0, 0.1], vec![5.0, 5.1], vec![10.0, 9.9]];
/// let iv = split_intervals(&g).unwrap();
/// assert!(iv.parameter_fraction_ci95[0] > 0.9);
/// ```
pub fn split_intervals(groups: &[Vec<f64>]) -> Option<SplitIntervals> {
    use statrs::distribution::{ContinuousCDF, FisherSnedecor};
    let split = variance_split(groups)?;
    let (n, r) = (groups.len(), split.replicas);
    if n < 3 {
        return None;
    }
    let means: Vec<f64> = groups.iter().map(|g| mean(g)).collect();
    let (msb, msw) = (r as f64 * sd(&means).powi(2), split.seed_variance);
    let share = |f: f64| ((f - 1.0) / (f + r as f64 - 1.0)).clamp(0.0, 1.0);
    let fd = FisherSnedecor::new((n - 1) as f64, (n * (r - 1)) as f64).ok()?;
    let q = if msw > 0.0 {
        let f = msb / msw;
        [share(f / fd.inverse_cdf(0.975)), share(f / fd.inverse_cdf(0.025))]
    } else {
        [1.0, 1.0]
    };
    let sw = msw.sqrt();
    let sp = |q: f64| if q >= 1.0 { f64::INFINITY } else { sw * (q / (1.0 - q)).sqrt() };
    Some(SplitIntervals {
        parameter_fraction_ci95: q,
        parameter_sd: split.parameter_variance.sqrt(),
        parameter_sd_ci95: [sp(q[0]), sp(q[1])],
        seed_sd: sw,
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
    /// Its 95% intervals (with replicas >= 2 and at least 3 samples).
    pub split_ci95: Option<SplitIntervals>,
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
    // Two independent streams: drawn side by side.
    let (mean_ci95, sd_ci95) = rayon::join(
        || bootstrap_ci(groups, Moment::Mean, resamples, 0.95, derive(seed, &[1])),
        || bootstrap_ci(groups, Moment::Sd, resamples, 0.95, derive(seed, &[2])),
    );
    ObservableStats {
        samples: groups.len(),
        runs: flat.len(),
        mean: mean(&flat),
        sd: sd(&flat),
        se_mean: sd(&means) / (groups.len() as f64).sqrt(),
        quantiles: probs.iter().map(|&p| (p, quantile_sorted(&sorted, p))).collect(),
        mean_ci95,
        sd_ci95,
        split: variance_split(groups),
        split_ci95: split_intervals(groups),
        convergence: convergence(groups),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt;

    #[test]
    fn quantiles_type7() {
        let x = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(quantile_sorted(&x, 0.5), 2.5);
        assert_eq!(quantile_sorted(&x, 0.0), 1.0);
        assert_eq!(quantile_sorted(&x, 1.0), 4.0);
        assert!((quantile_sorted(&x, 0.9) - 3.7).abs() < 1e-12);
    }

    /// The sequential bootstrap `bootstrap_ci` replaced: one buffer per resample, statrs
    /// on it.
    fn bootstrap_reference(
        groups: &[Vec<f64>],
        stat: impl Fn(&[f64]) -> f64,
        resamples: usize,
        level: f64,
        seed: u64,
    ) -> [f64; 2] {
        let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(seed);
        let n = groups.len();
        let mut stats: Vec<f64> = (0..resamples)
            .map(|_| {
                let buf: Vec<f64> = (0..n).flat_map(|_| groups[rng.random_range(0..n)].clone()).collect();
                stat(&buf)
            })
            .collect();
        stats.sort_by(f64::total_cmp);
        [quantile_sorted(&stats, 0.5 * (1.0 - level)), quantile_sorted(&stats, 0.5 * (1.0 + level))]
    }

    #[test]
    fn inlined_draws_equal_random_range() {
        for n in [1usize, 2, 3, 1000, 131_072, 100_000_000, (1 << 31) + 1, u32::MAX as usize] {
            let mut a = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(n as u64);
            let mut b = a.clone();
            for _ in 0..100_000 {
                assert_eq!(below(&mut a, n as u32) as usize, b.random_range(0..n), "n = {n}");
            }
            assert_eq!(a.next_u64(), b.next_u64());
        }
    }

    #[test]
    fn parallel_bootstrap_equals_the_sequential_one_bit_for_bit() {
        let x = |i: u64, r: u64| 1e3 + super::super::dist::phi_inv(super::super::hash::unit(derive(8, &[i, r])));
        // Groups of one run, of two (in lockstep) and of one to three (one by one); several
        // batches, the last with a partial set of lanes.
        for len in [(|_| 1) as fn(u64) -> u64, |_| 2, |i| 1 + i % 3] {
            let groups: Vec<Vec<f64>> = (0..3000).map(|i| (0..len(i)).map(|r| x(i, r)).collect()).collect();
            let flat: Vec<f64> = groups.iter().flatten().copied().collect();
            for (stat, f) in [(Moment::Mean, mean as fn(&[f64]) -> f64), (Moment::Sd, sd)] {
                let mut w = Welford::default();
                flat.iter().for_each(|&v| w.push(v));
                assert_eq!(w.get(stat).to_bits(), f(&flat).to_bits());
                for (b, level) in [(2003, 0.95), (37, 0.5)] {
                    let want = bootstrap_reference(&groups, f, b, level, 11);
                    assert_eq!(bootstrap_ci(&groups, stat, b, level, 11).map(f64::to_bits), want.map(f64::to_bits));
                }
                let one = vec![vec![2.0]];
                assert_eq!(bootstrap_ci(&one, stat, 10, 0.9, 1), bootstrap_reference(&one, f, 10, 0.9, 1));
            }
        }
        // More groups than a batch of `LANES` resamples holds: fewer per batch, one by one.
        let big: Vec<Vec<f64>> = (0..600_000).map(|i| vec![x(i, 0)]).collect();
        assert_eq!(bootstrap_ci(&big, Moment::Sd, 11, 0.9, 5), bootstrap_reference(&big, sd, 11, 0.9, 5));
    }

    #[test]
    fn the_share_interval_covers_the_true_share_about_95_percent_of_the_time() {
        // Share 0.2 (s_p^2 = 0.25, s_w^2 = 1), 20 samples x 3 replicas, 400 studies.
        let normal = |k: &[u64]| super::super::dist::phi_inv(super::super::hash::unit(derive(3, k)));
        let (mut hit, mut sd_hit, trials) = (0, 0, 400);
        for t in 0..trials {
            let groups: Vec<Vec<f64>> = (0..20)
                .map(|i| {
                    let p = 0.5 * normal(&[t, i]);
                    (0..3).map(|r| p + normal(&[t, i, r + 1])).collect()
                })
                .collect();
            let iv = split_intervals(&groups).unwrap();
            let [lo, hi] = iv.parameter_fraction_ci95;
            hit += (lo <= 0.2 && 0.2 <= hi) as usize;
            sd_hit += (iv.parameter_sd_ci95[0] <= 0.5 && 0.5 <= iv.parameter_sd_ci95[1]) as usize;
            assert!(lo <= hi && (0.0..=1.0).contains(&lo) && hi <= 1.0);
        }
        let cover = hit as f64 / trials as f64;
        // Binomial sd of the coverage at 400 trials: 0.011.
        assert!((cover - 0.95).abs() < 0.035, "share coverage {cover}");
        // The seed sd taken as known: conservative, not short.
        let sd_cover = sd_hit as f64 / trials as f64;
        assert!((0.93..=0.995).contains(&sd_cover), "parameter sd coverage {sd_cover}");
        assert!(split_intervals(&[vec![1.0, 2.0], vec![1.0, 3.0]]).is_none());
    }

    #[test]
    fn variance_split_recovers_components() {
        // x_ij = p_i + s_ij: p_i spread with variance 4, seed noise with variance 1.
        let groups: Vec<Vec<f64>> = (0..4000)
            .map(|i| {
                let p = 2.0 * super::super::dist::phi_inv(super::super::hash::unit(derive(1, &[i])));
                (0..4).map(|r| p + super::super::dist::phi_inv(super::super::hash::unit(derive(2, &[i, r])))).collect()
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
