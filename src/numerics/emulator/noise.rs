//! The nugget of each training point: the pooled seed noise, or, where Bartlett's test
//! ([`super::bartlett`]) rejects equal variances, a fitted noise model.
//!
//! Noise model (a two-stage fit of the log variance, as in stochastic kriging; Ankenman,
//! Nelson & Staum 2010, Sec. 4; Goldberg, Williams & Bishop 1998): with `R` replicas the
//! within variance `s_i^2` of point `i` is `sigma_i^2 chi2_nu / nu`, `nu = R - 1`, so
//!
//! `ln s_i^2 = ln sigma_i^2 + b_nu + e_i`, `b_nu = psi(nu/2) + ln(2/nu)`,
//! `Var e_i = psi_1(nu/2)`
//!
//! (`psi` digamma, `psi_1` trigamma; Bartlett & Kendall 1946). A Gaussian-process
//! emulator of `ln(noise_var_i)` with that known noise as its nugget smooths the log
//! variances over the inputs; the nugget of point `i` is `exp(m_i - b_nu)`, `m_i` its
//! predictive mean there. With two replicas (`nu = 1`) one log variance has sd 2.2
//! (a factor 9): the model pools neighbours and resolves only broad trends, a corner ten
//! times noisier than the rest but not a single noisy point.

use super::{Emulator, EmulatorOptions, Heteroscedasticity};
use serde::Serialize;
use statrs::function::gamma::digamma;

/// The trigamma function `psi_1(x) = d^2 ln Gamma(x) / dx^2`, `x > 0`: the recurrence
/// `psi_1(x) = psi_1(x + 1) + 1/x^2` up to `x >= 16`, then the asymptotic series
/// `1/x + 1/(2x^2) + 1/(6x^3) - 1/(30x^5) + 1/(42x^7) - 1/(30x^9)` (Abramowitz & Stegun
/// 6.4.12), relative error below 1e-12.
///
/// ```
/// use jkrdem::numerics::emulator::trigamma;
/// use std::f64::consts::PI;
/// assert!((trigamma(1.0) - PI * PI / 6.0).abs() < 1e-12);
/// assert!((trigamma(0.5) - PI * PI / 2.0).abs() < 1e-12);
/// ```
pub fn trigamma(x: f64) -> f64 {
    let (mut x, mut acc) = (x, 0.0);
    while x < 16.0 {
        acc += 1.0 / (x * x);
        x += 1.0;
    }
    let (i, i2) = (1.0 / x, 1.0 / (x * x));
    acc + i + 0.5 * i2 + i * i2 * (1.0 / 6.0 - i2 * (1.0 / 30.0 - i2 * (1.0 / 42.0 - i2 / 30.0)))
}

/// Mean and variance of `ln(chi2_nu / nu)` \[-\]: `(psi(nu/2) + ln(2/nu), psi_1(nu/2))`.
///
/// ```
/// use jkrdem::numerics::emulator::log_variance_law;
/// // One degree of freedom: E ln chi2_1 = -ln 2 - gamma_Euler, Var = pi^2 / 2.
/// let (b, v) = log_variance_law(1.0);
/// assert!((b + 2f64.ln() + 0.5772156649).abs() < 1e-9);
/// assert!((v - std::f64::consts::PI.powi(2) / 2.0).abs() < 1e-12);
/// ```
pub fn log_variance_law(nu: f64) -> (f64, f64) {
    (digamma(0.5 * nu) + (2.0 / nu).ln(), trigamma(0.5 * nu))
}

/// How the nuggets were set.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NoiseModel {
    /// `"pooled"` (one nugget, the mean noise variance) or `"fitted"` (the log-variance
    /// model of the module text).
    pub kind: String,
    /// Smallest and largest nugget over the training points, observable units squared.
    pub range: [f64; 2],
    /// Why a heteroscedastic case kept the pooled nugget ("" otherwise).
    pub note: String,
}

/// The fitted log-variance model: `ln noise_var(x) = m(x) - bias`.
pub(super) struct LogVariance {
    /// The emulator of `ln(noise_var_i)`.
    pub em: Emulator,
    /// `b_nu = psi(nu/2) + ln(2/nu)`.
    pub bias: f64,
}

impl LogVariance {
    /// The noise variance of a replica mean at each point of `x` (physical units).
    pub fn at(&self, x: &[Vec<f64>]) -> Vec<f64> {
        self.em.predict(x).0.iter().map(|m| (m - self.bias).exp()).collect()
    }
}

/// The nugget of each point (observable units squared) from the noise variances
/// `noise_var` of the replica means at `x`, how it was set, and the fitted model where
/// there is one: pooled unless Bartlett's test of those variances (`hetero`, `None`
/// below two replicas) rejects equal variances and every variance is positive; then the
/// fitted model.
pub(super) fn nuggets(
    x: &[Vec<f64>],
    noise_var: &[f64],
    opts: &EmulatorOptions,
    hetero: Option<&Heteroscedasticity>,
) -> (Vec<f64>, NoiseModel, Option<LogVariance>) {
    let n = noise_var.len();
    let pooled = noise_var.iter().sum::<f64>() / n as f64;
    let keep =
        |note: String| (vec![pooled; n], NoiseModel { kind: "pooled".into(), range: [pooled, pooled], note }, None);
    if !hetero.is_some_and(|h| h.heteroscedastic) {
        return keep(String::new());
    }
    if noise_var.iter().any(|v| *v <= 0.0) {
        return keep("a noise variance is 0: no log-variance model".into());
    }
    let (bias, var) = log_variance_law((opts.replicas - 1) as f64);
    let z: Vec<f64> = noise_var.iter().map(|v| v.ln()).collect();
    let inner = EmulatorOptions { replicas: 0, ..opts.clone() };
    match Emulator::fit(x, &z, &vec![var; n], &inner) {
        Ok(em) => {
            let model = LogVariance { em, bias };
            let g = model.at(x);
            let lo = g.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = g.iter().copied().fold(0.0, f64::max);
            (g, NoiseModel { kind: "fitted".into(), range: [lo, hi], note: String::new() }, Some(model))
        }
        Err(e) => keep(format!("the log-variance model failed ({e})")),
    }
}
