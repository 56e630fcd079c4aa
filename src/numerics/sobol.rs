//! Variance-based sensitivity (Sobol') indices from a Saltelli design, with bootstrap
//! confidence intervals.
//!
//! With `f_A`, `f_B`, `f_ABi` the model outputs on the rows of `A`, `B`, `AB_i`
//! (see [`super::design`]) and `V` the variance of all outputs on `A` and `B`:
//!
//! * first order (Saltelli et al. 2010, Table 2 (b)): `S_i = (1/N) sum_j (f_B(j) - m) (f_ABi(j) - f_A(j)) / V`,
//!   with the outputs centred by their mean `m` over `A` and `B` (as SALib does; the
//!   centring leaves the expectation unchanged and removes the estimator's `m^2` variance)
//! * total (Jansen 1999; Saltelli et al. 2010, Table 2 (f)): `ST_i = (1/2N) sum_j (f_A(j) - f_ABi(j))^2 / V`
//!
//! Confidence intervals: percentile bootstrap over the rows `j` (the same resampled rows
//! for `V` and the sums).

use super::stats::{bootstrap_map, quantile_sorted};
use serde::Serialize;

/// The indices of one factor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SobolIndex {
    /// First-order index `S_i`.
    pub first: f64,
    /// 95% bootstrap confidence interval of `S_i`.
    pub first_ci95: [f64; 2],
    /// Total index `ST_i`.
    pub total: f64,
    /// 95% bootstrap confidence interval of `ST_i`.
    pub total_ci95: [f64; 2],
}

/// The outputs row by row: `f_A(j) + f_B(j)` for the mean, and row `j` of the table
/// `f_A(j), f_B(j), f_AB0(j), ..` (one cache line per resampled row).
struct Table {
    sums: Vec<f64>,
    rows: Vec<f64>,
    d: usize,
}

impl Table {
    fn new(fa: &[f64], fb: &[f64], fab: &[Vec<f64>]) -> Self {
        Table {
            sums: fa.iter().zip(fb).map(|(a, b)| a + b).collect(),
            rows: (0..fa.len()).flat_map(|j| [fa[j], fb[j]].into_iter().chain(fab.iter().map(move |f| f[j]))).collect(),
            d: fab.len(),
        }
    }

    /// `(S_i, ST_i)` of every factor from rows `rows`.
    fn estimate(&self, rows: &[u32]) -> Vec<(f64, f64)> {
        // Up to 8 factors the sums are arrays of a known length (kept in registers).
        match self.d {
            1 => self.estimate_in(rows, [0.0; 1], [0.0; 1]),
            2 => self.estimate_in(rows, [0.0; 2], [0.0; 2]),
            3 => self.estimate_in(rows, [0.0; 3], [0.0; 3]),
            4 => self.estimate_in(rows, [0.0; 4], [0.0; 4]),
            5 => self.estimate_in(rows, [0.0; 5], [0.0; 5]),
            6 => self.estimate_in(rows, [0.0; 6], [0.0; 6]),
            7 => self.estimate_in(rows, [0.0; 7], [0.0; 7]),
            8 => self.estimate_in(rows, [0.0; 8], [0.0; 8]),
            d => self.estimate_in(rows, vec![0.0; d], vec![0.0; d]),
        }
    }

    /// [`estimate`](Self::estimate) summing into `first` and `total` (`d` zeros each).
    #[inline(always)]
    fn estimate_in(&self, rows: &[u32], mut first: impl AsMut<[f64]>, mut total: impl AsMut<[f64]>) -> Vec<(f64, f64)> {
        let (first, total) = (first.as_mut(), total.as_mut());
        let (d, n) = (first.len(), rows.len());
        // The rows come in random order: each loop asks for the one `PREFETCH` ahead.
        let m = (0..n)
            .map(|k| {
                if let Some(&a) = rows.get(k + PREFETCH) {
                    prefetch(&self.sums[a as usize]);
                }
                self.sums[rows[k] as usize]
            })
            .sum::<f64>()
            / (2 * n) as f64;
        let mut v = 0.0;
        for (k, &j) in rows.iter().enumerate() {
            if let Some(&a) = rows.get(k + PREFETCH) {
                // A row may span two cache lines.
                prefetch(&self.rows[a as usize * (d + 2)]);
                prefetch(&self.rows[a as usize * (d + 2) + d + 1]);
            }
            let r = &self.rows[j as usize * (d + 2)..][..d + 2];
            let (fa, fb) = (r[0], r[1]);
            v += (fa - m).powi(2) + (fb - m).powi(2);
            for i in 0..d {
                let dab = r[2 + i] - fa;
                first[i] += (fb - m) * dab;
                total[i] += dab * dab;
            }
        }
        let v = v / (2 * n - 1) as f64;
        (0..d).map(|i| (first[i] / n as f64 / v, total[i] / (2 * n) as f64 / v)).collect()
    }
}

/// How far ahead of the row being summed [`Table::estimate_in`] prefetches.
const PREFETCH: usize = 16;

/// A hint that `x` is read soon: a prefetch on x86-64 (it halves the time of the random
/// row reads of a bootstrap), nothing elsewhere.
#[inline(always)]
fn prefetch(x: &f64) {
    // SAFETY: a prefetch loads nothing into registers and never faults; `x` is valid anyway.
    #[cfg(target_arch = "x86_64")]
    unsafe {
        std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T0 }>((x as *const f64).cast())
    };
    #[cfg(not(target_arch = "x86_64"))]
    let _ = x;
}

/// Sobol' indices of every factor from the outputs on `A`, `B` and `AB_i` (`fab[i]`),
/// with `resamples` bootstrap draws seeded by `seed` ([`bootstrap_map`]).
///
/// ```
/// use jkrdem::numerics::hash::{derive, unit};
/// use jkrdem::numerics::sobol::sobol_indices;
/// // One factor that explains everything: f = x, so `AB_0` is `B` and S = ST = 1.
/// let fa: Vec<f64> = (0..1000).map(|j| unit(derive(1, &[j]))).collect();
/// let fb: Vec<f64> = (0..1000).map(|j| unit(derive(2, &[j]))).collect();
/// let s = sobol_indices(&fa, &fb, &[fb.clone()], 100, 1);
/// assert!((s[0].first - 1.0).abs() < 0.1 && (s[0].total - 1.0).abs() < 0.1);
/// ```
pub fn sobol_indices(fa: &[f64], fb: &[f64], fab: &[Vec<f64>], resamples: usize, seed: u64) -> Vec<SobolIndex> {
    let n = fa.len();
    let t = Table::new(fa, fb, fab);
    let all: Vec<u32> = (0..n as u32).collect();
    let point = t.estimate(&all);
    let boot = bootstrap_map(n, resamples, seed, 1, || (), |_, idx| vec![t.estimate(idx)]);
    let ci = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        [quantile_sorted(&v, 0.025), quantile_sorted(&v, 0.975)]
    };
    point
        .iter()
        .enumerate()
        .map(|(i, &(first, total))| SobolIndex {
            first,
            first_ci95: ci(boot.iter().map(|b| b[i].0).collect()),
            total,
            total_ci95: ci(boot.iter().map(|b| b[i].1).collect()),
        })
        .collect()
}

/// Point estimates `(n, [(S_i, ST_i)])` from the first `n` rows, `n = 16, 32, 64, ...`
/// and all rows: the convergence of the indices with sample count.
pub fn convergence(fa: &[f64], fb: &[f64], fab: &[Vec<f64>]) -> Vec<(usize, Vec<(f64, f64)>)> {
    let t = Table::new(fa, fb, fab);
    let all: Vec<u32> = (0..fa.len() as u32).collect();
    let mut ns = vec![];
    let mut n = 16;
    while n < fa.len() {
        ns.push(n);
        n *= 2;
    }
    ns.push(fa.len());
    ns.into_iter().map(|n| (n, t.estimate(&all[..n]))).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parallel_bootstrap_equals_the_sequential_one_bit_for_bit() {
        use rand::{RngExt, SeedableRng};
        // The sequential estimator and bootstrap `sobol_indices` replaced.
        fn estimate_ref(fa: &[f64], fb: &[f64], fab: &[Vec<f64>], rows: &[usize]) -> Vec<(f64, f64)> {
            let (d, n) = (fab.len(), rows.len());
            let m = rows.iter().map(|&j| fa[j] + fb[j]).sum::<f64>() / (2 * n) as f64;
            let (mut v, mut first, mut total) = (0.0, vec![0.0; d], vec![0.0; d]);
            for &j in rows {
                v += (fa[j] - m).powi(2) + (fb[j] - m).powi(2);
                for i in 0..d {
                    let dab = fab[i][j] - fa[j];
                    first[i] += (fb[j] - m) * dab;
                    total[i] += dab * dab;
                }
            }
            let v = v / (2 * n - 1) as f64;
            (0..d).map(|i| (first[i] / n as f64 / v, total[i] / (2 * n) as f64 / v)).collect()
        }
        let u = |j: usize, k: u64| super::super::hash::unit(super::super::hash::derive(6, &[j as u64, k]));
        let n = 5000;
        // 3 factors (sums in arrays) and 9 (in vectors).
        for d in [3, 9] {
            let fa: Vec<f64> = (0..n).map(|j| u(j, 0).sin() + 7.0 * u(j, 1)).collect();
            let fb: Vec<f64> = (0..n).map(|j| u(j, 2).sin() + 7.0 * u(j, 3)).collect();
            let fab: Vec<Vec<f64>> = (0..d).map(|i| (0..n).map(|j| fa[j] * u(j, 4 + i as u64)).collect()).collect();
            let (resamples, seed) = (1001, 9);
            let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(seed);
            let boot: Vec<Vec<(f64, f64)>> = (0..resamples)
                .map(|_| estimate_ref(&fa, &fb, &fab, &(0..n).map(|_| rng.random_range(0..n)).collect::<Vec<_>>()))
                .collect();
            let ci = |mut v: Vec<f64>| {
                v.sort_by(f64::total_cmp);
                [quantile_sorted(&v, 0.025), quantile_sorted(&v, 0.975)]
            };
            let all: Vec<usize> = (0..n).collect();
            let got = sobol_indices(&fa, &fb, &fab, resamples, seed);
            assert_eq!(got.len(), d);
            for (i, &(first, total)) in estimate_ref(&fa, &fb, &fab, &all).iter().enumerate() {
                let want = SobolIndex {
                    first,
                    first_ci95: ci(boot.iter().map(|b| b[i].0).collect()),
                    total,
                    total_ci95: ci(boot.iter().map(|b| b[i].1).collect()),
                };
                assert_eq!(format!("{:?}", got[i]), format!("{want:?}"));
            }
            let conv = convergence(&fa, &fb, &fab);
            assert_eq!(conv.len(), 10);
            for (m, e) in &conv {
                assert_eq!(format!("{e:?}"), format!("{:?}", estimate_ref(&fa, &fb, &fab, &all[..*m])));
            }
        }
    }

    #[test]
    fn additive_model_has_exact_indices() {
        // f = x0 + 2 x1 on independent columns: S = ST = (1/5, 4/5) up to sampling error.
        let n = 4000;
        let u = |j: usize, k: u64| super::super::hash::unit(super::super::hash::derive(5, &[j as u64, k]));
        let a: Vec<[f64; 2]> = (0..n).map(|j| [u(j, 0), u(j, 1)]).collect();
        let b: Vec<[f64; 2]> = (0..n).map(|j| [u(j, 2), u(j, 3)]).collect();
        let f = |x: [f64; 2]| x[0] + 2.0 * x[1];
        let fa: Vec<f64> = a.iter().map(|&x| f(x)).collect();
        let fb: Vec<f64> = b.iter().map(|&x| f(x)).collect();
        let fab: Vec<Vec<f64>> = (0..2)
            .map(|i| {
                (0..n)
                    .map(|j| {
                        let mut x = a[j];
                        x[i] = b[j][i];
                        f(x)
                    })
                    .collect()
            })
            .collect();
        let s = sobol_indices(&fa, &fb, &fab, 300, 1);
        // Centred estimators: a constant offset (a large mean) changes nothing.
        let shift = |v: &[f64]| v.iter().map(|x| x + 1e4).collect::<Vec<f64>>();
        let fab_s: Vec<Vec<f64>> = fab.iter().map(|v| shift(v)).collect();
        let t = sobol_indices(&shift(&fa), &shift(&fb), &fab_s, 300, 1);
        for (a, b) in s.iter().zip(&t) {
            assert!((a.first - b.first).abs() < 1e-6 && (a.total - b.total).abs() < 1e-6, "{a:?} vs {b:?}");
            assert!((a.first_ci95[1] - b.first_ci95[1]).abs() < 1e-6);
        }
        // Plain Monte Carlo: the error is within about 4 standard errors, i.e. two
        // widths of the 95% interval (which spans about 4 standard errors).
        for (k, want) in [0.2, 0.8].iter().enumerate() {
            let (w1, wt) = (s[k].first_ci95[1] - s[k].first_ci95[0], s[k].total_ci95[1] - s[k].total_ci95[0]);
            assert!((s[k].first - want).abs() < 2.0 * w1 && w1 < 0.3, "{:?}", s[k]);
            assert!((s[k].total - want).abs() < 2.0 * wt && wt < 0.1, "{:?}", s[k]);
            assert!(s[k].first_ci95[0] < s[k].first && s[k].first < s[k].first_ci95[1]);
        }
    }

    #[test]
    fn ishigami_indices_match_their_closed_forms() {
        // f = sin x1 + a sin^2 x2 + b x3^4 sin x1, x_i ~ U(-pi, pi), a = 7, b = 0.1
        // (Ishigami & Homma 1990): V1 = (1 + b pi^4 / 5)^2 / 2, V2 = a^2 / 8, V3 = 0,
        // V13 = 8 b^2 pi^8 / 225, V = V1 + V2 + V13.
        use super::super::design::{Block, Design, DesignKind};
        use std::f64::consts::PI;
        let (a, b) = (7.0, 0.1);
        let v1 = 0.5 * (1.0 + b * PI.powi(4) / 5.0).powi(2);
        let (v2, v13) = (a * a / 8.0, 8.0 * b * b * PI.powi(8) / 225.0);
        let v = v1 + v2 + v13;
        let want = [(v1 / v, (v1 + v13) / v), (v2 / v, v2 / v), (0.0, v13 / v)];
        let f = |u: &[f64]| {
            let x: Vec<f64> = u.iter().map(|u| PI * (2.0 * u - 1.0)).collect();
            x[0].sin() + a * x[1].sin().powi(2) + b * x[2].powi(4) * x[0].sin()
        };
        // 2^12 base rows of the scrambled Sobol' design: 20480 evaluations.
        let n = 4096;
        let design = Design::new(DesignKind::Sobol, n, 11, 3).unwrap();
        let (mut fa, mut fb, mut fab) = (vec![0.0; n], vec![0.0; n], vec![vec![0.0; n]; 3]);
        for r in 0..design.runs() {
            let y = f(&design.point(r));
            match design.block(r) {
                Block::A(j) => fa[j] = y,
                Block::B(j) => fb[j] = y,
                Block::AB(i, j) => fab[i][j] = y,
                Block::Plain(_) => unreachable!(),
            }
        }
        let s = sobol_indices(&fa, &fb, &fab, 200, 3);
        // The bootstrap treats the rows as independent, so its 95% interval (about 4
        // standard errors wide) measures the error that plain Monte Carlo rows would
        // have: at N = 4096 the widths here are 0.026-0.083, standard errors of
        // 0.007-0.021. The scrambled Sobol' rows do better (errors below 0.008 at this
        // seed): each index is asked to be within 0.02 of its closed form.
        for (k, &(first, total)) in want.iter().enumerate() {
            let (w1, wt) = (s[k].first_ci95[1] - s[k].first_ci95[0], s[k].total_ci95[1] - s[k].total_ci95[0]);
            assert!(w1 < 0.1 && wt < 0.1, "{:?}", s[k]);
            assert!((s[k].first - first).abs() < 0.02, "S{k}: {:?} vs {first}", s[k]);
            assert!((s[k].total - total).abs() < 0.02, "ST{k}: {:?} vs {total}", s[k]);
        }
    }
}
