//! Parameter distributions: marginals, their correlation through a Gaussian copula
//! (Cholesky factor of the normal-score correlation matrix), and resampling of a fit's
//! posterior samples.
//!
//! A design point is a vector `u` in the open unit cube, one coordinate per *factor*
//! (a declared parameter, or the whole posterior as one factor). [`JointDist::transform`]
//! maps it to parameter values:
//!
//! 1. declared parameters: `z_i = Phi^-1(u_i)`; with a correlation matrix `C = L L^T`
//!    (Cholesky, nalgebra) `z <- L z`; then `x_i = F_i^-1(Phi(z_i))` (the Nataf /
//!    Gaussian-copula transform; `C` is the correlation of the normal scores, equal to
//!    the Pearson correlation of `x` for normal marginals);
//! 2. the posterior: row `floor(u * n_rows)` of the samples, all its columns at once
//!    (this keeps the posterior's own correlations).

use crate::error::{Error, InvalidParam, Result};
use nalgebra::DMatrix;
use statrs::distribution::{ContinuousCDF, Normal};

/// One marginal distribution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Marginal {
    /// Normal with mean and standard deviation.
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation (> 0).
        sd: f64,
    },
    /// Lognormal: `ln x ~ N(mu, sigma^2)`.
    LogNormal {
        /// Mean of `ln x`.
        mu: f64,
        /// Standard deviation of `ln x` (> 0).
        sigma: f64,
    },
    /// Uniform on `[low, high]`.
    Uniform {
        /// Lower bound.
        low: f64,
        /// Upper bound (> low).
        high: f64,
    },
    /// Normal(mean, sd) restricted to `[low, high]`.
    TruncatedNormal {
        /// Mean of the parent normal.
        mean: f64,
        /// Standard deviation of the parent normal (> 0).
        sd: f64,
        /// Lower bound.
        low: f64,
        /// Upper bound (> low).
        high: f64,
    },
}

fn std_normal() -> Normal {
    Normal::standard()
}

/// Standard normal quantile `Phi^-1(u)`, `u` in (0, 1).
///
/// ```
/// use jkrdem::numerics::dist::{phi, phi_inv};
/// assert!((phi_inv(0.975) - 1.959963984540054).abs() < 1e-12);
/// assert!((phi(phi_inv(0.3)) - 0.3).abs() < 1e-14);
/// ```
pub fn phi_inv(u: f64) -> f64 {
    std_normal().inverse_cdf(u)
}

/// Standard normal CDF `Phi(z)`.
pub fn phi(z: f64) -> f64 {
    std_normal().cdf(z)
}

impl Marginal {
    /// Lognormal from its mean and coefficient of variation:
    /// `sigma^2 = ln(1 + cv^2)`, `mu = ln(mean) - sigma^2 / 2`.
    pub fn lognormal_mean_cv(mean: f64, cv: f64) -> Self {
        let s2 = (1.0 + cv * cv).ln();
        Marginal::LogNormal { mu: mean.ln() - 0.5 * s2, sigma: s2.sqrt() }
    }

    /// The quantile function `F^-1(u)` for `u` in (0, 1). For the truncated normal,
    /// `F^-1(u) = mean + sd Phi^-1(Phi(a) + u (Phi(b) - Phi(a)))`, with `a`, `b` the
    /// standardised bounds.
    pub fn quantile(&self, u: f64) -> f64 {
        match *self {
            Marginal::Normal { mean, sd } => mean + sd * phi_inv(u),
            Marginal::LogNormal { mu, sigma } => (mu + sigma * phi_inv(u)).exp(),
            Marginal::Uniform { low, high } => low + u * (high - low),
            Marginal::TruncatedNormal { mean, sd, low, high } => {
                let (pa, pb) = (phi((low - mean) / sd), phi((high - mean) / sd));
                let p = (pa + u * (pb - pa)).clamp(f64::MIN_POSITIVE, 1.0 - f64::EPSILON / 2.0);
                (mean + sd * phi_inv(p)).clamp(low, high)
            }
        }
    }

    /// The mean of the distribution (closed forms).
    pub fn mean(&self) -> f64 {
        match *self {
            Marginal::Normal { mean, .. } => mean,
            Marginal::LogNormal { mu, sigma } => (mu + 0.5 * sigma * sigma).exp(),
            Marginal::Uniform { low, high } => 0.5 * (low + high),
            Marginal::TruncatedNormal { mean, sd, low, high } => {
                let n = std_normal();
                let (a, b) = ((low - mean) / sd, (high - mean) / sd);
                let z = n.cdf(b) - n.cdf(a);
                let pdf = |x: f64| (-0.5 * x * x).exp() / (2.0 * std::f64::consts::PI).sqrt();
                mean + sd * (pdf(a) - pdf(b)) / z
            }
        }
    }

    /// Check the parameters; `field` names the parameter in errors.
    pub fn check(&self, field: &str) -> Result<(), InvalidParam> {
        let pos = |k: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(InvalidParam::new(format!("{field}.{k}"), v, "finite and > 0"))
            }
        };
        let fin = |k: &str, v: f64| {
            if v.is_finite() {
                Ok(())
            } else {
                Err(InvalidParam::new(format!("{field}.{k}"), v, "finite"))
            }
        };
        let order = |low: f64, high: f64| {
            fin("low", low)?;
            fin("high", high)?;
            if high > low {
                Ok(())
            } else {
                Err(InvalidParam::new(format!("{field}.high"), high, format!("> low = {low}")))
            }
        };
        match *self {
            Marginal::Normal { mean, sd } => fin("mean", mean).and(pos("sd", sd)),
            Marginal::LogNormal { mu, sigma } => fin("mu", mu).and(pos("sigma", sigma)),
            Marginal::Uniform { low, high } => order(low, high),
            Marginal::TruncatedNormal { mean, sd, low, high } => {
                fin("mean", mean)?;
                pos("sd", sd)?;
                order(low, high)?;
                let (pa, pb) = (phi((low - mean) / sd), phi((high - mean) / sd));
                if pb - pa < 1e-12 {
                    return Err(InvalidParam::new(
                        format!("{field}.low/high"),
                        format!("[{low}, {high}]"),
                        "an interval holding probability > 1e-12 of the parent normal",
                    ));
                }
                Ok(())
            }
        }
    }
}

/// Posterior samples: rows of named columns, resampled whole.
#[derive(Debug, Clone, PartialEq)]
pub struct Posterior {
    /// The model parameter each column feeds.
    pub names: Vec<String>,
    /// The rows (one value per name).
    pub rows: Vec<Vec<f64>>,
}

impl Posterior {
    /// The row for design coordinate `u` in [0, 1): `floor(u n)`.
    pub fn row(&self, u: f64) -> &[f64] {
        let n = self.rows.len();
        &self.rows[((u * n as f64) as usize).min(n - 1)]
    }
}

/// The joint distribution of the uncertain parameters.
#[derive(Debug, Clone)]
pub struct JointDist {
    /// Declared parameters and their marginals, in factor order.
    pub declared: Vec<(String, Marginal)>,
    /// Lower Cholesky factor of the normal-score correlation of the declared parameters.
    pub cholesky: Option<DMatrix<f64>>,
    /// Posterior samples (one more factor, after the declared ones).
    pub posterior: Option<Posterior>,
}

impl JointDist {
    /// A joint distribution; `correlation` is a full symmetric matrix over the declared
    /// parameters (unit diagonal, positive definite).
    pub fn new(
        declared: Vec<(String, Marginal)>,
        correlation: Option<DMatrix<f64>>,
        posterior: Option<Posterior>,
    ) -> Result<Self> {
        let mut seen = std::collections::HashSet::new();
        for (n, m) in &declared {
            m.check(&format!("parameter.{n}"))?;
            if !seen.insert(n.clone()) {
                return Err(InvalidParam::new("parameter.name", n, "each name once").into());
            }
        }
        if let Some(p) = &posterior {
            if p.rows.is_empty() {
                return Err(Error::Input("posterior: no sample rows".into()));
            }
            for n in &p.names {
                if !seen.insert(n.clone()) {
                    return Err(InvalidParam::new("posterior.columns", n, "a parameter not also declared").into());
                }
            }
        }
        let cholesky = match correlation {
            None => None,
            Some(c) => Some(cholesky_of_correlation(&c, declared.len())?),
        };
        Ok(Self { declared, cholesky, posterior })
    }

    /// Number of design dimensions (factors).
    pub fn factors(&self) -> usize {
        self.declared.len() + usize::from(self.posterior.is_some())
    }

    /// Factor names: the declared parameters, then `posterior` if any.
    pub fn factor_names(&self) -> Vec<String> {
        let mut v: Vec<String> = self.declared.iter().map(|d| d.0.clone()).collect();
        if self.posterior.is_some() {
            v.push("posterior".into());
        }
        v
    }

    /// Names of the parameter values [`transform`](Self::transform) returns.
    pub fn parameter_names(&self) -> Vec<String> {
        let mut v: Vec<String> = self.declared.iter().map(|d| d.0.clone()).collect();
        if let Some(p) = &self.posterior {
            v.extend(p.names.iter().cloned());
        }
        v
    }

    /// Parameter values for design point `u` (open unit cube, one coordinate per factor).
    pub fn transform(&self, u: &[f64]) -> Vec<f64> {
        let k = self.declared.len();
        let mut z: Vec<f64> = u[..k].iter().map(|&x| phi_inv(x)).collect();
        let mut out = Vec::with_capacity(self.parameter_names().len());
        match &self.cholesky {
            Some(l) => {
                let zz = l * nalgebra::DVector::from_vec(z.clone());
                z = zz.iter().copied().collect();
                for (i, (_, m)) in self.declared.iter().enumerate() {
                    out.push(m.quantile(phi(z[i]).clamp(1e-300, 1.0 - 1e-16)));
                }
            }
            None => {
                for (i, (_, m)) in self.declared.iter().enumerate() {
                    out.push(m.quantile(u[i]));
                }
            }
        }
        if let Some(p) = &self.posterior {
            out.extend_from_slice(p.row(u[k]));
        }
        out
    }
}

/// Cholesky factor of a correlation matrix, after checking it is `k x k`, symmetric,
/// with unit diagonal, entries in [-1, 1], and positive definite.
pub fn cholesky_of_correlation(c: &DMatrix<f64>, k: usize) -> Result<DMatrix<f64>, InvalidParam> {
    if c.nrows() != k || c.ncols() != k {
        return Err(InvalidParam::new(
            "correlation.matrix",
            format!("{}x{}", c.nrows(), c.ncols()),
            format!("{k}x{k} (one row per declared parameter)"),
        ));
    }
    for i in 0..k {
        for j in 0..k {
            let v = c[(i, j)];
            let ok = if i == j { v == 1.0 } else { v.is_finite() && v.abs() <= 1.0 && v == c[(j, i)] };
            if !ok {
                return Err(InvalidParam::new(
                    format!("correlation.matrix[{i}][{j}]"),
                    v,
                    "a symmetric matrix, unit diagonal, entries in [-1, 1]",
                ));
            }
        }
    }
    c.clone().cholesky().map(|ch| ch.l()).ok_or_else(|| {
        InvalidParam::new("correlation.matrix", "not positive definite", "a positive definite correlation matrix")
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_match_closed_forms() {
        let n = Marginal::Normal { mean: 2.0, sd: 3.0 };
        assert!((n.quantile(0.975) - (2.0 + 3.0 * 1.959963984540054)).abs() < 1e-9);
        let l = Marginal::lognormal_mean_cv(5.0, 0.2);
        assert!((l.mean() - 5.0).abs() < 1e-12);
        assert!((l.quantile(0.5) - 5.0 / (1.04f64).sqrt()).abs() < 1e-9);
        let t = Marginal::TruncatedNormal { mean: 0.0, sd: 1.0, low: 0.0, high: 10.0 };
        // Half-normal: median sqrt(2) erf^-1(1/2) = 0.6744897501960817.
        assert!((t.quantile(0.5) - 0.6744897501960817).abs() < 1e-9);
        assert!((t.mean() - (2.0 / std::f64::consts::PI).sqrt()).abs() < 1e-12);
        assert!(t.quantile(1e-12) >= 0.0 && t.quantile(1.0 - 1e-12) <= 10.0);
    }

    #[test]
    fn bad_parameters_are_named() {
        let e = Marginal::Uniform { low: 1.0, high: 0.0 }.check("parameter.x").unwrap_err();
        assert_eq!(e.to_string(), "invalid parameter.x.high = 0: allowed > low = 1");
        let c = DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 1.0, 1.0]);
        assert!(cholesky_of_correlation(&c, 2).is_err());
        let c = DMatrix::from_row_slice(2, 2, &[1.0, 0.5, 0.4, 1.0]);
        assert!(cholesky_of_correlation(&c, 2).unwrap_err().field.starts_with("correlation.matrix["));
    }
}
