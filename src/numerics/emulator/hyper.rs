//! Hyperparameters by maximum penalised marginal likelihood, the nugget held fixed.
//!
//! Standardised inputs `x` (n x d), standardised outputs `y`, the covariance
//! `K = s2 c(r) + diag(g)` with the anisotropic (ARD) distance
//! `r^2 = sum_j (x_aj - x_bj)^2 / l_j^2`, `c` the squared exponential `exp(-r^2/2)` or
//! the Matérn 5/2 `(1 + sqrt5 r + 5 r^2/3) exp(-sqrt5 r)`, and `g_i` the fixed nugget of
//! point `i` (all equal, or a fitted noise model: `noise.rs`).
//! Parameters `theta = (ln l_1, .., ln l_d, ln s2)`; the objective (Rasmussen & Williams
//! 2006, eq. 2.30 and 5.9) is
//!
//! `L(theta) = -y^T K^-1 y / 2 - ln|K| / 2 - n ln(2 pi) / 2 - sum_k (theta_k - m_k)^2 / (2 s_k^2)`
//!
//! with weak normal priors on the logarithms ([`PRIOR_LN_L`], [`PRIOR_LN_S2`]) that keep
//! the optimum finite when the data cannot fix a length scale (a factor without effect),
//! and gradient `dL/dtheta_k = tr((alpha alpha^T - K^-1) dK/dtheta_k) / 2 - (theta_k - m_k) / s_k^2`,
//! `alpha = K^-1 y`. It is maximised by L-BFGS (argmin) from a few starting length
//! scales, inside a box of the logarithms ([`LN_L_BOX`], [`LN_S2_BOX`]).

use super::KernelKind;
use crate::error::{Error, Result};
use argmin::core::{CostFunction, Executor, Gradient};
use argmin::solver::linesearch::MoreThuenteLineSearch;
use argmin::solver::quasinewton::LBFGS;
use nalgebra::{DMatrix, DVector};
use std::sync::Mutex;

/// Prior `(mean, sd)` of each `ln l_j` (standardised input units: the training values
/// of a factor have sd 1, so `l` in about `[0.02, 55]` at two sd).
pub const PRIOR_LN_L: (f64, f64) = (0.0, 2.0);
/// Prior `(mean, sd)` of `ln s2` (standardised output units: the outputs have variance 1).
pub const PRIOR_LN_S2: (f64, f64) = (0.0, 3.0);

/// The correlation `c` and `dc/d(r^2)` times `-2` (the factor of `q_j = dx_j^2 / l_j^2` in
/// `dc/d ln l_j`) at squared distance `r2`.
pub(super) fn corr(kind: KernelKind, r2: f64) -> (f64, f64) {
    match kind {
        KernelKind::SquaredExp => {
            let c = (-0.5 * r2).exp();
            (c, c)
        }
        KernelKind::Matern52 => {
            let r = r2.sqrt();
            let s5 = 5f64.sqrt();
            let e = (-s5 * r).exp();
            ((1.0 + s5 * r + 5.0 * r2 / 3.0) * e, 5.0 / 3.0 * (1.0 + s5 * r) * e)
        }
    }
}

/// A factorised covariance matrix at one `theta`.
pub(super) struct Factor {
    /// `alpha = K^-1 y`.
    pub alpha: DVector<f64>,
    /// `K^-1`.
    pub kinv: DMatrix<f64>,
    /// The log marginal likelihood (without the priors).
    pub loglik: f64,
}

/// `(theta, -L, -dL/dtheta)`.
type Evaluation = (Vec<f64>, f64, Vec<f64>);

/// The training data of the fit.
pub(super) struct Problem<'a> {
    /// Standardised inputs, one row per point.
    pub x: &'a [Vec<f64>],
    /// Standardised outputs.
    pub y: &'a [f64],
    /// Nugget variance `g_i` of each point (standardised output units).
    pub nugget: &'a [f64],
    /// Kernel.
    pub kind: KernelKind,
    /// The best `(theta, -L)` evaluated so far (the optimiser's result, whatever it returns).
    best: Mutex<Option<(Vec<f64>, f64)>>,
    /// The last `(theta, -L, -dL/dtheta)` (cost and gradient are asked separately).
    last: Mutex<Option<Evaluation>>,
}

impl<'a> Problem<'a> {
    /// The fit of `y` at `x` with the nugget `nugget[i]` at point `i`.
    pub fn new(x: &'a [Vec<f64>], y: &'a [f64], nugget: &'a [f64], kind: KernelKind) -> Self {
        Problem { x, y, nugget, kind, best: Mutex::new(None), last: Mutex::new(None) }
    }

    /// `K` at `theta`.
    fn covariance(&self, theta: &[f64]) -> DMatrix<f64> {
        let (n, d) = (self.x.len(), theta.len() - 1);
        let inv_l2: Vec<f64> = theta[..d].iter().map(|t| (-2.0 * t).exp()).collect();
        let s2 = theta[d].exp();
        let mut k = DMatrix::zeros(n, n);
        for a in 0..n {
            for b in 0..a {
                let r2: f64 = (0..d).map(|j| (self.x[a][j] - self.x[b][j]).powi(2) * inv_l2[j]).sum();
                let c = s2 * corr(self.kind, r2).0;
                k[(a, b)] = c;
                k[(b, a)] = c;
            }
            k[(a, a)] = s2 + self.nugget[a];
        }
        k
    }

    /// Factorise `K` at `theta`; `None` where it is not positive definite.
    pub fn factor(&self, theta: &[f64]) -> Option<Factor> {
        let n = self.x.len();
        let chol = self.covariance(theta).cholesky()?;
        let y = DVector::from_column_slice(self.y);
        let alpha = chol.solve(&y);
        let logdet: f64 = 2.0 * chol.l_dirty().diagonal().iter().map(|v| v.ln()).sum::<f64>();
        let loglik = -0.5 * y.dot(&alpha) - 0.5 * logdet - 0.5 * n as f64 * (2.0 * std::f64::consts::PI).ln();
        let kinv = chol.inverse();
        loglik.is_finite().then_some(Factor { alpha, kinv, loglik })
    }

    /// `(-L, -dL/dtheta)` at `theta`, `None` where `K` is not positive definite.
    pub(super) fn evaluate(&self, theta: &[f64]) -> Option<(f64, Vec<f64>)> {
        if let Some((t, c, g)) = &*self.last.lock().unwrap_or_else(|e| e.into_inner()) {
            if t == theta {
                return Some((*c, g.clone()));
            }
        }
        if theta.iter().any(|t| !t.is_finite() || t.abs() > 50.0) {
            return None;
        }
        let f = self.factor(theta)?;
        let (n, d) = (self.x.len(), theta.len() - 1);
        let inv_l2: Vec<f64> = theta[..d].iter().map(|t| (-2.0 * t).exp()).collect();
        let s2 = theta[d].exp();
        // W = alpha alpha^T - K^-1; dL/dtheta_k = sum_ab W_ab dK_ab / 2.
        let w = |a: usize, b: usize| f.alpha[a] * f.alpha[b] - f.kinv[(a, b)];
        let mut grad = vec![0.0; d + 1];
        let mut q = vec![0.0; d];
        for a in 0..n {
            for b in 0..a {
                for j in 0..d {
                    q[j] = (self.x[a][j] - self.x[b][j]).powi(2) * inv_l2[j];
                }
                let (c, dc) = corr(self.kind, q.iter().sum());
                // Both triangles: 2 W_ab dK_ab / 2.
                let wab = w(a, b);
                for j in 0..d {
                    grad[j] += wab * s2 * dc * q[j];
                }
                grad[d] += wab * s2 * c;
            }
            grad[d] += 0.5 * w(a, a) * s2;
        }
        let prior = |t: f64, (m, s): (f64, f64)| ((t - m) / s, 1.0 / s);
        let mut cost = -f.loglik;
        for (k, g) in grad.iter_mut().enumerate() {
            let (z, inv_s) = prior(theta[k], if k < d { PRIOR_LN_L } else { PRIOR_LN_S2 });
            cost += 0.5 * z * z;
            *g = -*g + z * inv_s;
        }
        *self.last.lock().unwrap_or_else(|e| e.into_inner()) = Some((theta.to_vec(), cost, grad.clone()));
        let mut best = self.best.lock().unwrap_or_else(|e| e.into_inner());
        if best.as_ref().is_none_or(|(_, c)| cost < *c) {
            *best = Some((theta.to_vec(), cost));
        }
        Some((cost, grad))
    }
}

/// The box of `theta`: `ln l_j` in [`LN_L_BOX`], `ln s2` in [`LN_S2_BOX`]. The optimiser
/// works in `phi`, `theta = mid + half tanh(phi)`, so that no step leaves the box (a long
/// first step of L-BFGS would otherwise reach a covariance that cannot be factorised).
fn box_of(k: usize, d: usize) -> (f64, f64) {
    let (lo, hi) = if k < d { LN_L_BOX } else { LN_S2_BOX };
    (0.5 * (lo + hi), 0.5 * (hi - lo))
}

/// Bounds of `ln l_j`: `l` in `[0.01, 100]` standardised input units.
pub const LN_L_BOX: (f64, f64) = (-4.605170185988091, 4.605170185988091);
/// Bounds of `ln s2`: `s2` in `[1e-6, 100]` standardised output units.
pub const LN_S2_BOX: (f64, f64) = (-13.815510557964274, 4.605170185988091);

/// `theta` of `phi`.
fn theta_of(phi: &[f64]) -> Vec<f64> {
    let d = phi.len() - 1;
    phi.iter().enumerate().map(|(k, p)| box_of(k, d).0 + box_of(k, d).1 * p.tanh()).collect()
}

/// The objective in `phi`: `(-L / n, -dL/dphi / n)`.
struct Boxed<'p, 'a>(&'p Problem<'a>);

impl Boxed<'_, '_> {
    fn eval(&self, phi: &[f64]) -> std::result::Result<(f64, Vec<f64>), argmin::core::Error> {
        let d = phi.len() - 1;
        let n = self.0.x.len() as f64;
        let (c, g) = self
            .0
            .evaluate(&theta_of(phi))
            .ok_or_else(|| argmin::core::Error::msg("covariance not positive definite"))?;
        let g = g.iter().enumerate().map(|(k, g)| g * box_of(k, d).1 * (1.0 - phi[k].tanh().powi(2)) / n).collect();
        Ok((c / n, g))
    }
}

impl CostFunction for Boxed<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, phi: &Vec<f64>) -> std::result::Result<f64, argmin::core::Error> {
        self.eval(phi).map(|(c, _)| c)
    }
}

impl Gradient for Boxed<'_, '_> {
    type Param = Vec<f64>;
    type Gradient = Vec<f64>;
    fn gradient(&self, phi: &Vec<f64>) -> std::result::Result<Vec<f64>, argmin::core::Error> {
        self.eval(phi).map(|(_, g)| g)
    }
}

/// Maximise the penalised likelihood from each starting length scale `starts` (all
/// factors alike, clamped into the box) with signal variance `s2_0`, at most `max_iters`
/// L-BFGS iterations each: the best `theta` evaluated. A run that stops on an error (a
/// covariance that cannot be factorised) is resumed once from the best point so far.
pub(super) fn optimise(p: &Problem, starts: &[f64], s2_0: f64, max_iters: u64) -> Result<Vec<f64>> {
    let d = p.x[0].len();
    let phi_of = |theta: &[f64]| -> Vec<f64> {
        theta
            .iter()
            .enumerate()
            .map(|(k, t)| {
                let (mid, half) = box_of(k, d);
                ((t - mid) / half).clamp(-0.999, 0.999).atanh()
            })
            .collect()
    };
    for &l0 in starts {
        let theta0: Vec<f64> = std::iter::repeat_n(l0.ln(), d).chain([s2_0.ln()]).collect();
        let mut phi0 = phi_of(&theta0);
        for _ in 0..2 {
            if p.evaluate(&theta_of(&phi0)).is_none() {
                break;
            }
            let solver = LBFGS::new(MoreThuenteLineSearch::new(), 7)
                .with_tolerance_grad(1e-6)
                .and_then(|s| s.with_tolerance_cost(1e-12))
                .map_err(|e| Error::Analysis(format!("emulator: L-BFGS setup: {e}")))?;
            // The best point is recorded by `evaluate`, whatever the run returns.
            let run = Executor::new(Boxed(p), solver).configure(|s| s.param(phi0.clone()).max_iters(max_iters)).run();
            if run.is_ok() {
                break;
            }
            match &*p.best.lock().unwrap_or_else(|e| e.into_inner()) {
                Some((t, _)) => phi0 = phi_of(t),
                None => break,
            }
        }
    }
    let best = p.best.lock().unwrap_or_else(|e| e.into_inner()).take();
    best.map(|(t, _)| t)
        .ok_or_else(|| Error::Input("emulator: the covariance matrix is not positive definite at any start".into()))
}
