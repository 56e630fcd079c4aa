//! Sampling designs over the unit cube: plain Monte Carlo, Latin hypercube, and the
//! Saltelli scheme on an Owen-scrambled Sobol' sequence for variance-based sensitivity.
//!
//! Every point is a pure function of `(seed, run index)`, so any subset of runs (a
//! shard, a resumed study) sees exactly the points of a single straight run.
//!
//! * `mc`: `u_ij = unit(derive(seed, [i, j]))`.
//! * `lhs`: `u_ij = (pi_j(i) + v_ij) / N`, `pi_j` a random permutation of `0..N` per
//!   dimension (Fisher-Yates, Xoshiro256++ seeded from `seed`), `v_ij` uniform in (0, 1)
//!   (McKay, Beckman & Conover 1979).
//! * `sobol`: base matrices `A` (Sobol' dimensions `0..d`) and `B` (`d..2d`) of `N` rows
//!   (`sobol_burley`, Burley 2020, scrambled by `seed`), and for each factor `i` the
//!   matrix `AB_i`: `A` with column `i` taken from `B` (Saltelli et al. 2010). Run
//!   `r = j (d + 2) + b` is row `j` of block `b` (`0` = A, `1` = B, `2 + i` = AB_i);
//!   there are `N (d + 2)` runs.
//!
//! And a space-filling choice from a given pool of points ([`initial_design`]: extremes,
//! then greedy maximin).

use super::hash::{derive, unit};
use super::stats::{log_scaled_range, mean, sd};
use crate::error::{InvalidParam, Result};
use rand::seq::SliceRandom;
use rand::SeedableRng;

/// The kind of design.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DesignKind {
    /// Plain Monte Carlo.
    Mc,
    /// Latin hypercube.
    Lhs,
    /// Saltelli scheme on a scrambled Sobol' sequence.
    Sobol,
}

impl DesignKind {
    /// Parse `mc`, `lhs` or `sobol` (field `design.kind`).
    pub fn parse(s: &str) -> Result<Self, InvalidParam> {
        match s {
            "mc" => Ok(Self::Mc),
            "lhs" => Ok(Self::Lhs),
            "sobol" => Ok(Self::Sobol),
            o => Err(InvalidParam::new("design.kind", o, "mc, lhs or sobol")),
        }
    }

    /// The name as in the study file.
    pub fn name(self) -> &'static str {
        match self {
            Self::Mc => "mc",
            Self::Lhs => "lhs",
            Self::Sobol => "sobol",
        }
    }
}

/// Where a run sits in a Saltelli design.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Block {
    /// Row `j` of a plain (mc or lhs) design.
    Plain(usize),
    /// Row `j` of `A`.
    A(usize),
    /// Row `j` of `B`.
    B(usize),
    /// Row `j` of `AB_i`: `(i, j)`.
    AB(usize, usize),
}

/// The largest Sobol' base sample count (`sobol_burley` supports 2^16 points).
pub const SOBOL_MAX_SAMPLES: usize = 1 << 16;

/// A checked design.
#[derive(Debug, Clone)]
pub struct Design {
    /// The kind.
    pub kind: DesignKind,
    /// Base sample count `N`.
    pub samples: usize,
    /// Seed.
    pub seed: u64,
    /// Dimensions (factors) `d`.
    pub factors: usize,
    perms: Vec<Vec<u32>>,
}

impl Design {
    /// A design of `samples` base points in `factors` dimensions.
    ///
    /// ```
    /// use jkrdem::numerics::design::{Design, DesignKind};
    /// // A Latin hypercube: in each dimension one point per stratum [k/N, (k+1)/N).
    /// let d = Design::new(DesignKind::Lhs, 8, 1, 2).unwrap();
    /// let mut strata: Vec<usize> = (0..d.runs()).map(|r| (d.point(r)[1] * 8.0) as usize).collect();
    /// strata.sort();
    /// assert_eq!(strata, (0..8).collect::<Vec<_>>());
    /// ```
    pub fn new(kind: DesignKind, samples: usize, seed: u64, factors: usize) -> Result<Self> {
        if factors == 0 {
            return Err(InvalidParam::new("parameter", "none", "at least one uncertain parameter").into());
        }
        let max = match kind {
            DesignKind::Sobol => SOBOL_MAX_SAMPLES,
            _ => 100_000_000,
        };
        if !(2..=max).contains(&samples) {
            return Err(InvalidParam::new("design.samples", samples, format!("in [2, {max}]")).into());
        }
        if kind == DesignKind::Sobol && 2 * factors > sobol_burley::NUM_DIMENSIONS as usize {
            return Err(InvalidParam::new(
                "parameter",
                format!("{factors} factors"),
                format!("at most {} factors for a sobol design", sobol_burley::NUM_DIMENSIONS / 2),
            )
            .into());
        }
        let perms = if kind == DesignKind::Lhs {
            (0..factors)
                .map(|j| {
                    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(derive(seed, &[u64::MAX, j as u64]));
                    let mut p: Vec<u32> = (0..samples as u32).collect();
                    p.shuffle(&mut rng);
                    p
                })
                .collect()
        } else {
            vec![]
        };
        Ok(Self { kind, samples, seed, factors, perms })
    }

    /// Total number of runs (model evaluations per replica): `N`, or `N (d + 2)` for sobol.
    pub fn runs(&self) -> usize {
        match self.kind {
            DesignKind::Sobol => self.samples * (self.factors + 2),
            _ => self.samples,
        }
    }

    /// Where run `r` sits.
    pub fn block(&self, r: usize) -> Block {
        match self.kind {
            DesignKind::Sobol => {
                let (j, b) = (r / (self.factors + 2), r % (self.factors + 2));
                match b {
                    0 => Block::A(j),
                    1 => Block::B(j),
                    i => Block::AB(i - 2, j),
                }
            }
            _ => Block::Plain(r),
        }
    }

    /// Sobol' coordinate `dim` of row `j`, in the open unit interval.
    fn sobol(&self, j: usize, dim: usize) -> f64 {
        let s = sobol_burley::sample(j as u32, dim as u32, (self.seed ^ (self.seed >> 32)) as u32);
        s as f64 + 1.0 / (1u64 << 24) as f64
    }

    /// The design point of run `r` in the open unit cube.
    pub fn point(&self, r: usize) -> Vec<f64> {
        let d = self.factors;
        match self.block(r) {
            Block::Plain(i) => match self.kind {
                DesignKind::Lhs => (0..d)
                    .map(|j| {
                        (self.perms[j][i] as f64 + unit(derive(self.seed, &[i as u64, j as u64]))) / self.samples as f64
                    })
                    .collect(),
                _ => (0..d).map(|j| unit(derive(self.seed, &[i as u64, j as u64]))).collect(),
            },
            Block::A(j) => (0..d).map(|k| self.sobol(j, k)).collect(),
            Block::B(j) => (0..d).map(|k| self.sobol(j, d + k)).collect(),
            Block::AB(i, j) => (0..d).map(|k| if k == i { self.sobol(j, d + k) } else { self.sobol(j, k) }).collect(),
        }
    }
}

/// Standardised coordinates of the pool: per dimension `ln` where the emulator would
/// log-scale it ([`log_scaled_range`]), then centred and
/// divided by the sd (a constant dimension is left at 0).
fn standardised(pool: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let d = pool.first().map_or(0, Vec::len);
    let mut t: Vec<Vec<f64>> = pool.to_vec();
    for j in 0..d {
        let (lo, hi) = pool.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), r| (a.min(r[j]), b.max(r[j])));
        let log = log_scaled_range(lo, hi);
        let h: Vec<f64> = pool.iter().map(|r| if log { r[j].ln() } else { r[j] }).collect();
        let m = mean(&h);
        let s = sd(&h);
        for (row, v) in t.iter_mut().zip(&h) {
            row[j] = if s > 0.0 { (v - m) / s } else { 0.0 };
        }
    }
    t
}

/// `k` pool indices, space-filling: the smallest and the largest value of each dimension
/// first (in dimension order, repeats skipped), then, one at a time, the pool point
/// farthest (Euclidean, standardised coordinates, see above) from all chosen so far;
/// ties go to the lower index. Deterministic. The start of the emulated uncertainty
/// study (`study::uq::emulated`) and of the calibration's design (`study::calibrate`).
///
/// ```
/// use jkrdem::numerics::design::initial_design;
/// let pool: Vec<Vec<f64>> = (0..101).map(|i| vec![i as f64]).collect();
/// assert_eq!(initial_design(&pool, 3), vec![0, 100, 50]);
/// ```
pub fn initial_design(pool: &[Vec<f64>], k: usize) -> Vec<usize> {
    let t = standardised(pool);
    let d = t.first().map_or(0, Vec::len);
    let mut chosen: Vec<usize> = vec![];
    for j in 0..d {
        let by = |a: &usize, b: &usize| t[*a][j].total_cmp(&t[*b][j]).then(b.cmp(a));
        let lo = (0..t.len()).min_by(|a, b| by(a, b).then(a.cmp(b)));
        let hi = (0..t.len()).max_by(by);
        for i in [lo, hi].into_iter().flatten() {
            if chosen.len() < k && !chosen.contains(&i) {
                chosen.push(i);
            }
        }
    }
    let dist2 = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(p, q)| (p - q).powi(2)).sum::<f64>();
    let mut near: Vec<f64> =
        (0..t.len()).map(|i| chosen.iter().map(|&c| dist2(&t[i], &t[c])).fold(f64::INFINITY, f64::min)).collect();
    while chosen.len() < k.min(t.len()) {
        let Some(best) =
            (0..t.len()).filter(|i| !chosen.contains(i)).max_by(|&a, &b| near[a].total_cmp(&near[b]).then(b.cmp(&a)))
        else {
            break;
        };
        chosen.push(best);
        for (i, n) in near.iter_mut().enumerate() {
            *n = n.min(dist2(&t[i], &t[best]));
        }
    }
    chosen
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lhs_has_one_point_per_stratum() {
        let d = Design::new(DesignKind::Lhs, 50, 3, 3).unwrap();
        for j in 0..3 {
            let mut strata: Vec<usize> = (0..50).map(|i| (d.point(i)[j] * 50.0) as usize).collect();
            strata.sort();
            assert_eq!(strata, (0..50).collect::<Vec<_>>());
        }
    }

    #[test]
    fn saltelli_blocks_share_columns() {
        let d = Design::new(DesignKind::Sobol, 16, 9, 3).unwrap();
        assert_eq!(d.runs(), 16 * 5);
        let (a, b, ab1) = (d.point(5 * 5), d.point(5 * 5 + 1), d.point(5 * 5 + 3));
        assert_eq!(ab1, vec![a[0], b[1], a[2]]);
        assert!(a.iter().chain(&b).all(|&x| x > 0.0 && x < 1.0));
        // Points depend on the seed only through the design, not on which runs were asked.
        assert_eq!(Design::new(DesignKind::Sobol, 16, 9, 3).unwrap().point(77), d.point(77));
        assert!(Design::new(DesignKind::Sobol, 1 << 17, 9, 3).is_err());
    }
}
