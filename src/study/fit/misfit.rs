//! Honest reporting of misfit: the chi-square test and a runs test for systematic
//! residuals.
//!
//! - chi-square (only with `e_sd` given): `P(chi^2_dof >= chi^2)`; flagged below 0.001
//!   (misfit or underestimated `e_sd`) or above 0.999 (`e_sd` overestimated).
//! - runs test (Wald-Wolfowitz) on the signs of the rebound residuals ordered by speed:
//!   with `n+` and `n-` signs, `R` runs, `mu = 2 n+ n- / n + 1`,
//!   `var = (mu - 1)(mu - 2) / (n - 1)`, `z = (R - mu) / sqrt(var)`; flagged for
//!   `z < -2.5` (too few runs: the model misses the curve's shape).

use serde::Serialize;
use statrs::distribution::{ChiSquared, ContinuousCDF};

/// Misfit statistics and flags.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Misfit {
    /// `chi^2` at the best fit.
    pub chi2: f64,
    /// Degrees of freedom.
    pub dof: usize,
    /// `chi^2 / dof`.
    pub reduced_chi2: f64,
    /// Upper-tail probability of `chi^2` (null without `e_sd`: not testable).
    pub chi2_p_value: Option<f64>,
    /// Runs of equal residual sign along speed.
    pub runs: usize,
    /// Expected runs for random signs.
    pub runs_expected: f64,
    /// Runs-test z score (negative: systematic residuals).
    pub runs_z: f64,
    /// Human-readable flags; empty when the fit looks adequate.
    pub flags: Vec<String>,
}

/// Assess residuals `res` (rebound points, ordered by speed), `chi2` with `dof`
/// degrees of freedom; `sd_known`: whether the data gave `e_sd`.
pub fn assess(res: &[f64], chi2: f64, dof: usize, sd_known: bool) -> Misfit {
    assess_along(res, chi2, dof, sd_known, "speed", "e_sd")
}

/// [`assess`] for residuals ordered along `axis` (`"speed"`, `"angle"`), whose stated
/// standard deviations are the column `sd_name` (`"e_sd"`), both named in the flags.
///
/// ```
/// use jkrdem::study::fit::misfit::assess_along;
/// let blocks: Vec<f64> = (0..20).map(|i| if i < 10 { 1.0 } else { -1.0 }).collect();
/// let m = assess_along(&blocks, 18.0, 18, true, "angle", "e_t_sd");
/// assert!(m.flags[0].contains("along angle"));
/// ```
pub fn assess_along(res: &[f64], chi2: f64, dof: usize, sd_known: bool, axis: &str, sd_name: &str) -> Misfit {
    let reduced = if dof > 0 { chi2 / dof as f64 } else { f64::NAN };
    let mut flags = Vec::new();
    let p = if sd_known && dof > 0 { ChiSquared::new(dof as f64).ok().map(|d| d.sf(chi2)) } else { None };
    if let Some(p) = p {
        if p < 1e-3 {
            flags.push(format!(
                "chi-square too large: reduced chi-square {reduced:.3} (p = {p:.2e}): the model \
                 does not fit these data within their stated uncertainty, or {sd_name} is underestimated"
            ));
        } else if p > 0.999 {
            flags.push(format!(
                "chi-square too small: reduced chi-square {reduced:.3} (p(lower) = {:.2e}): \
                 {sd_name} looks overestimated",
                1.0 - p
            ));
        }
    }
    let signs: Vec<bool> = res.iter().filter(|r| **r != 0.0).map(|r| *r > 0.0).collect();
    let n = signs.len();
    let np = signs.iter().filter(|s| **s).count() as f64;
    let nm = n as f64 - np;
    let runs = if n == 0 { 0 } else { 1 + signs.windows(2).filter(|w| w[0] != w[1]).count() };
    let mu = if n > 0 { 2.0 * np * nm / n as f64 + 1.0 } else { f64::NAN };
    let var = if n > 1 { (mu - 1.0) * (mu - 2.0) / (n as f64 - 1.0) } else { f64::NAN };
    let z = if var > 0.0 { (runs as f64 - mu) / var.sqrt() } else { f64::NAN };
    if z < -2.5 {
        flags.push(format!(
            "systematic residuals: {runs} runs of equal sign along {axis} where {mu:.1} are \
             expected (runs-test z = {z:.2}): the model misses the shape of the curve"
        ));
    }
    Misfit { chi2, dof, reduced_chi2: reduced, chi2_p_value: p, runs, runs_expected: mu, runs_z: z, flags }
}
