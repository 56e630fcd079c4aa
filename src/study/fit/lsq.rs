//! The full fit: weighted least squares over `theta = (alpha, ln v_c0)` by
//! multi-start Nelder-Mead (argmin, [`crate::numerics::lsq`]) in unbounded logistic
//! coordinates ([`Bounds::from_unbounded`]); covariance from the Jacobian; profiles.
//!
//! - Covariance: `cov = s^2 (J^T J)^-1`, `J_ik = d r_i / d theta_k` by central finite
//!   differences of the weighted residuals; `s^2 = 1` when the data give `e_sd`,
//!   otherwise `s^2 = chi^2 / (n - 2)` (unit weights, noise estimated from the residuals).
//! - Profile of parameter k: on a grid of `theta_k` over `best ± 4 sd_k`, the other
//!   parameter minimised (golden section), reported as `Δchi^2 / s^2`; the 68%
//!   profile interval is where `Δchi^2 / s^2 <= 1`.

use super::problem::{Bounds, Problem};
use crate::error::{Error, Result};
use crate::numerics::lsq::{golden, jacobian_in_box, minimise_in_box, BoxBounds};
use nalgebra::{DMatrix, Matrix2};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use rayon::prelude::*;
use serde::Serialize;

/// Settings of the least-squares fit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LsqSettings {
    /// Number of Nelder-Mead starts (the first from the staged result if given; default 8).
    pub starts: usize,
    /// Seed of the random starts: start k draws from `StdRng::seed_from_u64(seed + k)`.
    pub seed: u64,
    /// Iteration cap per start (default 400).
    pub max_iters: u64,
    /// Whether to compute profiles (default true).
    pub profiles: bool,
}

impl Default for LsqSettings {
    fn default() -> Self {
        Self { starts: 8, seed: 1, max_iters: 400, profiles: true }
    }
}

/// One Nelder-Mead start.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StartResult {
    /// Seed of its starting point (`None`: the staged result).
    pub seed: Option<u64>,
    /// Starting `(alpha, v_c0 \[m/s\])`.
    pub from: [f64; 2],
    /// Final `(alpha, v_c0 \[m/s\])`.
    pub to: [f64; 2],
    /// Final `chi^2`.
    pub chi2: f64,
    /// Iterations used.
    pub iterations: u64,
}

/// A profile along one parameter.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Profile {
    /// `"alpha"` or `"ln_v_c0"`.
    pub parameter: String,
    /// Grid values of the parameter.
    pub value: Vec<f64>,
    /// `Δchi^2 / s^2` at each value, the other parameter minimised.
    pub delta_chi2: Vec<f64>,
    /// The minimising other parameter at each value.
    pub other: Vec<f64>,
    /// 68% profile interval `(lo, hi)` (`Δchi^2 / s^2 <= 1`; a grid end if not crossed).
    pub interval_68: (f64, f64),
}

/// Result of the least-squares fit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LsqFit {
    /// All starts.
    pub starts: Vec<StartResult>,
    /// Best damping coefficient \[-\].
    pub alpha: f64,
    /// Best `ln v_c0` (v_c0 in m/s).
    pub ln_v_c0: f64,
    /// Best undamped sticking velocity \[m/s\].
    pub v_c0: f64,
    /// `chi^2` at the best fit.
    pub chi2: f64,
    /// Degrees of freedom `n_obs - 2`.
    pub dof: usize,
    /// `chi^2 / dof` (NaN for dof = 0).
    pub reduced_chi2: f64,
    /// The variance scale `s^2` used in the covariance (module docs).
    pub s2: f64,
    /// Whether `s^2` was estimated from the residuals (no `e_sd` in the data).
    pub noise_from_residuals: bool,
    /// Model restitution at the data speeds \[-\].
    pub model_e: Vec<f64>,
    /// Raw residuals `e_model - e` at the data points \[-\].
    pub residuals: Vec<f64>,
    /// Weighted residuals (points, then the sticking velocity if measured).
    pub weighted_residuals: Vec<f64>,
    /// Covariance of `(alpha, ln v_c0)`.
    pub covariance: [[f64; 2]; 2],
    /// Correlation of `alpha` and `ln v_c0`.
    pub correlation: f64,
    /// Standard deviation of `alpha` \[-\].
    pub sd_alpha: f64,
    /// Standard deviation of `ln v_c0` (relative sd of v_c0).
    pub sd_ln_v_c0: f64,
    /// Profiles along `alpha` and `ln v_c0`.
    pub profiles: Vec<Profile>,
    /// Candidate curves evaluated (all starts, Jacobian and profiles).
    pub curve_evaluations: u64,
}

impl From<Bounds> for BoxBounds {
    fn from(b: Bounds) -> Self {
        Self { lo: vec![b.alpha.0, b.ln_v_c0.0], hi: vec![b.alpha.1, b.ln_v_c0.1] }
    }
}

fn nelder_mead(p: &Problem, theta0: [f64; 2], max_iters: u64) -> Result<([f64; 2], f64, u64)> {
    let (t, c, it) = minimise_in_box(&|t: &[f64]| p.chi2([t[0], t[1]]), &p.bounds.into(), &theta0, max_iters)?;
    Ok(([t[0], t[1]], c, it))
}

/// Jacobian `d r_i / d theta_k` of the weighted residuals by central differences
/// (one-sided at a bound).
pub fn jacobian(p: &Problem, theta: [f64; 2]) -> DMatrix<f64> {
    jacobian_in_box(&|t: &[f64]| p.residuals([t[0], t[1]]), &theta, &p.bounds.into(), 1e-4)
}

/// Covariance `s2 (J^T J)^-1` at `theta` (module docs); an error if singular.
pub fn covariance(p: &Problem, theta: [f64; 2], s2: f64) -> Result<Matrix2<f64>> {
    let j = jacobian(p, theta);
    let jtj = j.transpose() * &j;
    let m = Matrix2::new(jtj[(0, 0)], jtj[(0, 1)], jtj[(1, 0)], jtj[(1, 1)]);
    m.try_inverse().map(|c| c * s2).ok_or_else(|| {
        Error::Input(format!("{}: the data do not constrain both alpha and v_c0 (singular Jacobian)", p.data.source))
    })
}

fn profile(p: &Problem, best: [f64; 2], sd: [f64; 2], k: usize, chi2_best: f64, s2: f64) -> Profile {
    let o = 1 - k;
    let lo = [p.bounds.alpha.0, p.bounds.ln_v_c0.0];
    let hi = [p.bounds.alpha.1, p.bounds.ln_v_c0.1];
    let n = 25;
    let (a, b) = ((best[k] - 4.0 * sd[k]).max(lo[k]), (best[k] + 4.0 * sd[k]).min(hi[k]));
    let (oa, ob) = ((best[o] - 10.0 * sd[o]).max(lo[o]), (best[o] + 10.0 * sd[o]).min(hi[o]));
    let rows: Vec<(f64, f64, f64)> = (0..n)
        .into_par_iter()
        .map(|i| {
            let v = a + (b - a) * i as f64 / (n - 1) as f64;
            let f = |x: f64| {
                let mut t = [0.0; 2];
                t[k] = v;
                t[o] = x;
                p.chi2(t)
            };
            let (x, c) = golden(f, oa, ob, 1e-7 * (ob - oa));
            (v, ((c - chi2_best) / s2).max(0.0), x)
        })
        .collect();
    let value: Vec<f64> = rows.iter().map(|r| r.0).collect();
    let dc: Vec<f64> = rows.iter().map(|r| r.1).collect();
    let im = dc.iter().enumerate().min_by(|x, y| x.1.total_cmp(y.1)).map_or(0, |x| x.0);
    let cross = |range: &mut dyn Iterator<Item = usize>, step: isize| -> f64 {
        for i in range {
            let jn = (i as isize + step) as usize;
            if dc[jn] > 1.0 {
                let t = (1.0 - dc[i]) / (dc[jn] - dc[i]);
                return value[i] + t * (value[jn] - value[i]);
            }
        }
        if step < 0 {
            value[0]
        } else {
            value[n - 1]
        }
    };
    let lo68 = cross(&mut (1..=im).rev(), -1);
    let hi68 = cross(&mut (im..n - 1), 1);
    Profile {
        parameter: if k == 0 { "alpha" } else { "ln_v_c0" }.to_string(),
        value,
        delta_chi2: dc,
        other: rows.iter().map(|r| r.2).collect(),
        interval_68: (lo68, hi68),
    }
}

/// Fit `p` by multi-start Nelder-Mead (module docs); `first` is an optional start
/// `(alpha, ln v_c0)` (the staged result).
pub fn fit(p: &Problem, first: Option<[f64; 2]>, s: &LsqSettings) -> Result<LsqFit> {
    let b: Bounds = p.bounds;
    let mut starts: Vec<(Option<u64>, [f64; 2])> = Vec::new();
    if let Some(t) = first {
        starts.push((None, t));
    }
    for k in 0..s.starts.saturating_sub(starts.len()).max(1) {
        let seed = s.seed.wrapping_add(k as u64);
        let mut rng = StdRng::seed_from_u64(seed);
        let t = [rng.random_range(b.alpha.0..b.alpha.1), rng.random_range(b.ln_v_c0.0..b.ln_v_c0.1)];
        starts.push((Some(seed), t));
    }
    let results: Vec<StartResult> = starts
        .par_iter()
        .map(|&(seed, t)| {
            let (theta, c, it) = nelder_mead(p, t, s.max_iters)?;
            Ok(StartResult { seed, from: [t[0], t[1].exp()], to: [theta[0], theta[1].exp()], chi2: c, iterations: it })
        })
        .collect::<Result<_>>()?;
    let best = results
        .iter()
        .min_by(|x, y| x.chi2.total_cmp(&y.chi2))
        .copied()
        .ok_or_else(|| Error::Analysis("no fit start".into()))?;
    let theta = [best.to[0], best.to[1].ln()];
    // Polish from the best vertex.
    let (theta, chi2, _) = nelder_mead(p, theta, s.max_iters)?;
    let n = p.data.n_obs();
    let dof = n - 2;
    let noise_from_residuals = p.data.e_sd.is_none();
    let reduced = if dof > 0 { chi2 / dof as f64 } else { f64::NAN };
    let s2 = if noise_from_residuals { reduced } else { 1.0 };
    let cov = covariance(p, theta, s2)?;
    let sd = [cov[(0, 0)].sqrt(), cov[(1, 1)].sqrt()];
    let model_e = p.model(theta);
    let residuals: Vec<f64> = model_e.iter().zip(&p.data.e).map(|(m, e)| m - e).collect();
    let profiles = if s.profiles { (0..2).map(|k| profile(p, theta, sd, k, chi2, s2)).collect() } else { Vec::new() };
    Ok(LsqFit {
        starts: results,
        alpha: theta[0],
        ln_v_c0: theta[1],
        v_c0: theta[1].exp(),
        chi2,
        dof,
        reduced_chi2: reduced,
        s2,
        noise_from_residuals,
        model_e,
        residuals,
        weighted_residuals: p.residuals(theta),
        covariance: [[cov[(0, 0)], cov[(0, 1)]], [cov[(1, 0)], cov[(1, 1)]]],
        correlation: cov[(0, 1)] / (sd[0] * sd[1]),
        sd_alpha: sd[0],
        sd_ln_v_c0: sd[1],
        profiles,
        curve_evaluations: p.curve_evaluations(),
    })
}
