//! The Gaussian-process posterior at fixed hyperparameters: the factorised training
//! covariance and what it predicts (Rasmussen & Williams 2006, Algorithm 2.1).
//!
//! Inputs are the standardised inputs divided by the length scales (`t_j / l_j`), so the
//! covariance is `k(a, b) = s2 c(|a - b|^2)` with `c` of [`super::hyper::corr`]; the
//! training covariance is `K = k(X, X) + diag(g)`, `g_i` the nugget of point `i` (one
//! value for all, or a per-point noise model: [`super::noise`]). With `K = L L^T` and
//! `alpha = K^-1 y`, at points `X*`: mean `k(X, X*)^T alpha`, latent variance
//! `s2 - |L^-1 k(X, x*)|^2` (the nugget not included).

use super::hyper::corr;
use super::KernelKind;
use nalgebra::{Cholesky, DMatrix, DVector, Dyn};

/// A factorised posterior.
pub(super) struct Posterior {
    kind: KernelKind,
    s2: f64,
    xs: Vec<Vec<f64>>,
    chol: Cholesky<f64, Dyn>,
    alpha: DVector<f64>,
}

impl Posterior {
    /// The posterior of outputs `ys` at `xs` (point `i` with nugget `nugget[i]`), all in
    /// standardised units; `None` where `K` is not positive definite.
    pub fn new(kind: KernelKind, s2: f64, xs: &[Vec<f64>], nugget: &[f64], ys: &[f64]) -> Option<Self> {
        let n = xs.len();
        let mut k = DMatrix::from_fn(n, n, |a, b| cov(kind, s2, &xs[a], &xs[b]));
        for (a, g) in nugget.iter().enumerate() {
            k[(a, a)] += g;
        }
        let chol = k.cholesky()?;
        let alpha = chol.solve(&DVector::from_column_slice(ys));
        Some(Posterior { kind, s2, xs: xs.to_vec(), chol, alpha })
    }

    /// The training inputs `X`.
    pub fn inputs(&self) -> &[Vec<f64>] {
        &self.xs
    }

    /// The cross-covariance `k(X, X*)` (`n x m`) to the points `t`.
    pub fn cross(&self, t: &[Vec<f64>]) -> DMatrix<f64> {
        DMatrix::from_fn(self.xs.len(), t.len(), |a, b| cov(self.kind, self.s2, &self.xs[a], &t[b]))
    }

    /// `L^-1 k(X, X*)`: its column norms squared are what the data explain of the prior
    /// variance.
    pub fn whiten(&self, ks: &DMatrix<f64>) -> DMatrix<f64> {
        self.chol.l().solve_lower_triangular(ks).unwrap_or_else(|| DMatrix::zeros(ks.nrows(), ks.ncols()))
    }

    /// The predictive mean `k(X, X*)^T alpha` from the cross-covariance `ks`.
    pub fn mean(&self, ks: &DMatrix<f64>) -> DVector<f64> {
        ks.transpose() * &self.alpha
    }

    /// Predictive mean and latent variance (floored at 0) at the points `t`.
    pub fn mean_var(&self, t: &[Vec<f64>]) -> (Vec<f64>, Vec<f64>) {
        let ks = self.cross(t);
        let mean = self.mean(&ks);
        let v = self.whiten(&ks);
        let var = v.column_iter().map(|c| (self.s2 - c.norm_squared()).max(0.0)).collect();
        (mean.iter().copied().collect(), var)
    }

    /// The prior covariance `k(a, b)` of two points.
    pub fn prior(&self, a: &[f64], b: &[f64]) -> f64 {
        cov(self.kind, self.s2, a, b)
    }
}

/// `s2 c(|a - b|^2)`.
fn cov(kind: KernelKind, s2: f64, a: &[f64], b: &[f64]) -> f64 {
    let r2: f64 = a.iter().zip(b).map(|(p, q)| (p - q).powi(2)).sum();
    s2 * corr(kind, r2).0
}
