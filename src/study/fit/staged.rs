//! The paper's inversion, automated and transparent: damping from the high-velocity
//! branch, the sticking velocity (measured, or located from the points) turned into
//! the undamped sticking velocity through the damping factor that the engine computes
//! for the fitted `alpha`, iterated to a fixed point.
//!
//! Stages, every number kept in [`StagedInversion`]:
//!
//! 1. Split the rebounds (sorted by speed) into a high branch (the faster half,
//!    rounded up) and a low branch (the rest); weighted means `ē = sum w e / sum w`,
//!    `w = 1/sd^2`.
//! 2. First damping: the Hertz value `alpha_H = -sqrt(5) ln ē_high / sqrt(pi^2 + ln^2 ē_high)`
//!    (model.md §2), the limit of e far above sticking.
//! 3. Sticking velocity `v_s`: measured; or located by extrapolating
//!    `e^2 = A + B / v^2` (exact undamped: `e^2 = 1 - v_c0^2 / v^2`) through the two
//!    slowest rebounds to `e = 0`, clamped to `[largest stuck speed, slowest rebound]`.
//! 4. `v_c0 = v_s / f(alpha)`, `f` the damping factor `v_s / v_c0` of the engine.
//! 5. Fixed point: alternately (a) `alpha` such that the model's weighted mean over the
//!    high branch equals ē_high at the current `v_c0`, (b) `v_c0` from the measured
//!    `v_s` (stage 4), or, without one, such that the model's mean over the low branch
//!    equals ē_low; until both change by less than 1e-10.
//!
//! Noise-free data satisfy both equations at the true parameters, so the fixed point
//! is the truth there (and agrees with the least-squares fit).

use super::problem::Problem;
use crate::contact::damping::alpha_from_restitution;
use crate::error::{Error, Result};
use serde::Serialize;

/// One iteration of stage 5.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StagedStep {
    /// Iteration (0: the starting point of stages 2-4).
    pub iteration: usize,
    /// Damping coefficient \[-\].
    pub alpha: f64,
    /// Damping factor `v_s / v_c0` \[-\] at this `alpha`.
    pub damping_factor: f64,
    /// Undamped sticking velocity \[m/s\].
    pub v_c0: f64,
    /// Sticking velocity `v_c0 f(alpha)` \[m/s\].
    pub v_s: f64,
}

/// The staged inversion and all its intermediate numbers (module docs).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StagedInversion {
    /// Speeds of the high branch \[m/s\].
    pub high_branch_v: Vec<f64>,
    /// Weighted mean restitution of the high branch \[-\].
    pub high_branch_e_mean: f64,
    /// Speeds of the low branch \[m/s\] (unused with a measured `v_s`).
    pub low_branch_v: Vec<f64>,
    /// Weighted mean restitution of the low branch \[-\] (NaN if empty).
    pub low_branch_e_mean: f64,
    /// Stage 2: the Hertz damping coefficient of the high-branch mean \[-\].
    pub alpha_hertz: f64,
    /// Stage 3: `"measured"` or `"located from the points"`.
    pub sticking_source: String,
    /// Largest speed at which a particle stuck \[m/s\], if any.
    pub largest_stuck: Option<f64>,
    /// Smallest speed with a rebound \[m/s\].
    pub smallest_rebound: f64,
    /// Stage 3: the sticking velocity \[m/s\].
    pub v_s_stage3: f64,
    /// Stage 4: the damping factor at `alpha_hertz` \[-\].
    pub damping_factor_stage4: f64,
    /// Stage 4: `v_c0 = v_s / f(alpha_hertz)` \[m/s\].
    pub v_c0_stage4: f64,
    /// Stage 5 iterations.
    pub iterations: Vec<StagedStep>,
    /// Whether stage 5 converged.
    pub converged: bool,
    /// Result: damping coefficient \[-\].
    pub alpha: f64,
    /// Result: undamped sticking velocity \[m/s\].
    pub v_c0: f64,
    /// Result: damping factor \[-\].
    pub damping_factor: f64,
    /// Result: sticking velocity \[m/s\].
    pub v_s: f64,
    /// `chi^2` of the result.
    pub chi2: f64,
}

/// Weighted mean of `e` over `idx`, weights `1/sd^2`.
fn wmean(p: &Problem, idx: &[usize], e: &[f64]) -> f64 {
    let (mut s, mut w) = (0.0, 0.0);
    for &i in idx {
        let wi = 1.0 / p.data.sd(i).powi(2);
        s += wi * e[i];
        w += wi;
    }
    s / w
}

/// Root of a decreasing function `g` on `[lo, hi]` by bisection to `tol`; the
/// nearer end when there is no sign change.
fn bisect_decreasing(g: impl Fn(f64) -> f64, lo: f64, hi: f64, tol: f64) -> f64 {
    let (glo, ghi) = (g(lo), g(hi));
    if glo <= 0.0 {
        return lo;
    }
    if ghi >= 0.0 {
        return hi;
    }
    let (mut a, mut b) = (lo, hi);
    while b - a > tol {
        let m = 0.5 * (a + b);
        if g(m) > 0.0 {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

/// Run the staged inversion on `p` (module docs).
pub fn staged_inversion(p: &Problem) -> Result<StagedInversion> {
    let d = p.data;
    let mut reb: Vec<usize> = (0..d.v_in.len()).filter(|&i| d.e[i] > 0.0).collect();
    reb.sort_by(|&a, &b| d.v_in[a].total_cmp(&d.v_in[b]));
    let n_high = reb.len().div_ceil(2);
    let high: Vec<usize> = reb[reb.len() - n_high..].to_vec();
    let low: Vec<usize> = reb[..reb.len() - n_high].to_vec();
    let e_high = wmean(p, &high, &d.e);
    let e_low = if low.is_empty() { f64::NAN } else { wmean(p, &low, &d.e) };
    let alpha_hertz = alpha_from_restitution(e_high).clamp(p.bounds.alpha.0, p.bounds.alpha.1);
    let largest_stuck = d.largest_stuck();
    let smallest_rebound = d.smallest_rebound();
    let (source, v_s3) = match d.v_stick {
        Some(m) => ("measured", m.value),
        None => {
            if reb.len() < 2 {
                return Err(Error::Input(format!("{}: locating the sticking velocity needs two rebounds", d.source)));
            }
            let (v1, e1, v2, e2) = (d.v_in[reb[0]], d.e[reb[0]], d.v_in[reb[1]], d.e[reb[1]]);
            let (x1, x2) = (1.0 / (v1 * v1), 1.0 / (v2 * v2));
            let b = (e1 * e1 - e2 * e2) / (x1 - x2);
            let a = e1 * e1 - b * x1;
            let mut vs = if b < 0.0 && a > 0.0 { (-b / a).sqrt() } else { v1 };
            vs = vs.min(v1);
            if let Some(s) = largest_stuck {
                vs = vs.max(s);
            }
            ("located from the points", vs)
        }
    };
    let f4 = p.eval.damping_factor(alpha_hertz);
    let v_c04 = v_s3 / f4;
    let (amin, amax) = p.bounds.alpha;
    let (llo, lhi) = p.bounds.ln_v_c0;
    let mut alpha = alpha_hertz;
    let mut lv = v_c04.ln().clamp(llo, lhi);
    let mut iters = vec![StagedStep { iteration: 0, alpha, damping_factor: f4, v_c0: lv.exp(), v_s: v_s3 }];
    let mut converged = false;
    for it in 1..=200 {
        let a_new = bisect_decreasing(|a| wmean(p, &high, &p.model([a, lv])) - e_high, amin, amax, 1e-12);
        let f = p.eval.damping_factor(a_new);
        let lv_new = match d.v_stick {
            Some(m) => (m.value / f).ln().clamp(llo, lhi),
            None => bisect_decreasing(|l| wmean(p, &low, &p.model([a_new, l])) - e_low, llo, lhi, 1e-12),
        };
        let done = (a_new - alpha).abs() < 1e-10 && (lv_new - lv).abs() < 1e-10;
        alpha = a_new;
        lv = lv_new;
        iters.push(StagedStep { iteration: it, alpha, damping_factor: f, v_c0: lv.exp(), v_s: lv.exp() * f });
        if done {
            converged = true;
            break;
        }
    }
    let f = p.eval.damping_factor(alpha);
    Ok(StagedInversion {
        high_branch_v: high.iter().map(|&i| d.v_in[i]).collect(),
        high_branch_e_mean: e_high,
        low_branch_v: low.iter().map(|&i| d.v_in[i]).collect(),
        low_branch_e_mean: e_low,
        alpha_hertz,
        sticking_source: source.to_string(),
        largest_stuck,
        smallest_rebound,
        v_s_stage3: v_s3,
        damping_factor_stage4: f4,
        v_c0_stage4: v_c04,
        iterations: iters,
        converged,
        alpha,
        v_c0: lv.exp(),
        damping_factor: f,
        v_s: lv.exp() * f,
        chi2: p.chi2([alpha, lv]),
    })
}
