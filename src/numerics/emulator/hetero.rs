//! Bartlett's test of equal within-sample variances (is one nugget enough?).
//!
//! With `k` samples, sample `i` of within variance `s_i^2` on `nu_i = R - 1` degrees of
//! freedom, `N = sum nu_i` and the pooled variance `s_p^2 = sum nu_i s_i^2 / N`
//! (Bartlett 1937; Snedecor & Cochran 1989, sec. 13.10):
//!
//! `T = (N ln s_p^2 - sum nu_i ln s_i^2) / (1 + (sum 1/nu_i - 1/N) / (3 (k - 1)))`,
//!
//! about chi-square with `k - 1` degrees of freedom when the variances are equal and the
//! replicas normal. The statistic is scale-free, so the variances of the replica means
//! (`s_i^2 / R`) give the same `T`. The test is sensitive to heavy tails: a rejection may
//! mean non-normal seed noise as well as unequal variances.

use serde::Serialize;
use statrs::distribution::{ChiSquared, ContinuousCDF};

/// The result of [`bartlett`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Heteroscedasticity {
    /// Whether equal variances are rejected at level [`alpha`](Self::alpha): one pooled
    /// nugget then misstates the noise of some points.
    pub heteroscedastic: bool,
    /// Bartlett's statistic `T` (infinite where some variances are zero and others not).
    pub statistic: f64,
    /// Its degrees of freedom `k - 1`.
    pub dof: usize,
    /// `P(chi2_{k-1} > T)`.
    pub p_value: f64,
    /// The level of the test.
    pub alpha: f64,
    /// `max s_i^2 / min s_i^2` (for a report; its null distribution depends on `k` and `R`).
    pub ratio: f64,
}

/// Bartlett's test of the within variances `var` (of `replicas` replicas each, or of their
/// means) at level `alpha`; `None` with fewer than two variances, fewer than two
/// replicas, or a variance negative or not finite.
///
/// ```
/// use jkrdem::numerics::emulator::bartlett;
/// let h = bartlett(&[1.0, 1.1, 0.9, 1.05], 10, 0.01).unwrap();
/// assert!(!h.heteroscedastic && h.p_value > 0.9);
/// ```
pub fn bartlett(var: &[f64], replicas: usize, alpha: f64) -> Option<Heteroscedasticity> {
    let k = var.len();
    if k < 2 || replicas < 2 || var.iter().any(|v| !v.is_finite() || *v < 0.0) {
        return None;
    }
    let nu = (replicas - 1) as f64;
    let big_n = nu * k as f64;
    let (min, max) = var.iter().fold((f64::INFINITY, 0f64), |(lo, hi), &v| (lo.min(v), hi.max(v)));
    let ratio = if max == 0.0 { 1.0 } else { max / min };
    let (statistic, p_value) = if max == 0.0 {
        (0.0, 1.0)
    } else if min == 0.0 {
        (f64::INFINITY, 0.0)
    } else {
        let sp2 = var.iter().sum::<f64>() / k as f64;
        let num = big_n * sp2.ln() - nu * var.iter().map(|v| v.ln()).sum::<f64>();
        let c = 1.0 + (k as f64 / nu - 1.0 / big_n) / (3.0 * (k - 1) as f64);
        let t = (num / c).max(0.0);
        let p = ChiSquared::new((k - 1) as f64).map(|chi| chi.sf(t)).unwrap_or(f64::NAN);
        (t, p)
    };
    Some(Heteroscedasticity { heteroscedastic: p_value < alpha, statistic, dof: k - 1, p_value, alpha, ratio })
}
