//! A Gaussian-process emulator of a study observable (replica means over parameter
//! vectors), on nalgebra's Cholesky factorisation, for validation, sequential design and
//! Sobol' indices.
//!
//! Model (standardised units): `y_i = f(t(x_i)) + e_i`, `f ~ GP(0, s2 c(r))`,
//! `e_i ~ N(0, g)`, with
//!
//! * inputs `t_j(x) = (h_j(x_j) - mean_j) / sd_j` per dimension over the training points,
//!   `h_j = ln` where the training values of dimension `j` are all positive and span
//!   more than a factor [`LOG_SPAN`] (a surface energy over 1e-4..1e-1 J/m^2), the
//!   identity otherwise;
//! * outputs standardised by their mean and sd over the training points;
//! * `c` isotropic in `r^2 = sum_j (t_j - t'_j)^2 / l_j^2`: one length scale per
//!   dimension (ARD), applied by dividing the inputs by `l_j`;
//! * the nugget `g_i` of each point fixed from the measured seed noise (floored at
//!   [`NUGGET_FLOOR`]): the pooled variance of the replica means,
//!   `mean_i(noise_var_i) / sd_y^2`, at every point, unless Bartlett's test
//!   ([`bartlett`]) says the within variances differ more than sampling explains; then
//!   a fitted model of the log variance over the inputs (`noise.rs`): heteroscedastic.
//!
//! The hyperparameters `l_j`, `s2` are fitted here ([`hyper`]: penalised marginal
//! likelihood, L-BFGS, the nuggets held fixed); `posterior.rs` then predicts. The
//! `friedrich` crate did these jobs in earlier versions and was dropped: its process has
//! one noise level for all points (no per-point nugget), its own fit (`fit_kernel`)
//! multiplies the noise by the amplitude's scale at every step for its rescalable kernels,
//! and its `likelihood()` penalises with `sum ln K_ii` instead of `ln |K|`; a kernel of
//! ours carrying the nugget could not be plugged in either, since its `Kernel` trait is
//! on another nalgebra than this crate's (docs/uncertainty.md, "Why no Gaussian-process crate").

mod draws;
mod hetero;
pub mod hyper;
mod noise;
mod posterior;
mod sensitivity;

pub use hetero::{bartlett, Heteroscedasticity};
pub use noise::{log_variance_law, trigamma, NoiseModel};
pub use sensitivity::sobol_from_emulator;

use crate::error::{Error, Result};
use posterior::Posterior;
use serde::Serialize;

/// The emulator's log scale of a dimension (in [`stats`](super::stats): the space-filling
/// design standardises its pool by the same rule).
pub use super::stats::{log_scaled_range, LOG_SPAN};

/// The smallest nugget, as a fraction of the output variance (keeps `K` well conditioned
/// for a deterministic or nearly noise-free observable).
pub const NUGGET_FLOOR: f64 = 1e-8;

/// Relative tolerance of [`Emulator::outside`]: a coordinate is outside when it lies more
/// than `OUTSIDE_TOL * (max - min)` beyond the training range of its dimension.
pub const OUTSIDE_TOL: f64 = 1e-9;

/// The covariance function.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum KernelKind {
    /// `exp(-r^2 / 2)`: infinitely smooth.
    SquaredExp,
    /// `(1 + sqrt5 r + 5 r^2 / 3) exp(-sqrt5 r)`: twice differentiable, less prone to
    /// overshoot than the squared exponential.
    Matern52,
}

/// Options of [`Emulator::fit`].
#[derive(Debug, Clone, PartialEq)]
pub struct EmulatorOptions {
    /// The covariance function (default Matérn 5/2).
    pub kernel: KernelKind,
    /// The most L-BFGS iterations of each start of the hyperparameter fit (default 200).
    pub max_iters: u64,
    /// Starting length scales, standardised input units, all dimensions alike; the best
    /// fit of all starts is kept (default `[1.0, 0.3]`).
    pub starts: Vec<f64>,
    /// The replicas behind each replica mean, for the heteroscedasticity test (`R - 1`
    /// degrees of freedom per sample); below 2 the test is skipped (default 0).
    pub replicas: usize,
    /// The level of the heteroscedasticity test (default 0.01).
    pub hetero_alpha: f64,
}

impl Default for EmulatorOptions {
    fn default() -> Self {
        EmulatorOptions {
            kernel: KernelKind::Matern52,
            max_iters: 200,
            starts: vec![1.0, 0.3],
            replicas: 0,
            hetero_alpha: 0.01,
        }
    }
}

/// Leave-one-out validation at the fitted hyperparameters (not refitted), by the exact
/// formulas of Rasmussen & Williams (2006, eq. 5.12): with `K` the covariance of the
/// training outputs (nugget included) and `alpha = K^-1 y`, the prediction of `y_i` from
/// the other points has residual `y_i - mu_-i = alpha_i / [K^-1]_ii` and variance
/// `1 / [K^-1]_ii` (of the noisy replica mean, nugget included).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Loo {
    /// Residuals `y_i - mu_-i`, observable units.
    pub residuals: Vec<f64>,
    /// Standardised residuals `z_i = (y_i - mu_-i) / sd_-i`: about N(0, 1) for a good
    /// emulator (with the pooled nugget: heteroscedastic noise widens their spread).
    pub standardised: Vec<f64>,
    /// Root mean square residual, observable units (seed noise included).
    pub rmse: f64,
    /// `Q^2 = 1 - sum (y_i - mu_-i)^2 / sum (y_i - mean y)^2`: the fraction of the output
    /// variance predicted out of sample.
    pub q2: f64,
    /// The fraction of points with `|z_i| < 1.96` (0.95 for a calibrated emulator).
    pub coverage95: f64,
}

/// A fitted emulator.
pub struct Emulator {
    kernel: KernelKind,
    /// Per dimension: log-scaled, centre and sd of `h_j(x_j)`, length scale `l_j`.
    log: Vec<bool>,
    centre: Vec<f64>,
    scale: Vec<f64>,
    length: Vec<f64>,
    /// Training range per dimension, physical units.
    lo: Vec<f64>,
    hi: Vec<f64>,
    /// Signal variance `s2` and the nugget `g_i` of each point, standardised output units.
    s2: f64,
    nugget: Vec<f64>,
    noise: NoiseModel,
    /// The fitted log-variance model (heteroscedastic case) and the replicas behind it.
    log_variance: Option<Box<noise::LogVariance>>,
    replicas: usize,
    y_mean: f64,
    y_sd: f64,
    /// The factorised posterior on the inputs `t_j / l_j`.
    post: Posterior,
    loo: Loo,
    hetero: Option<Heteroscedasticity>,
    loglik: f64,
}

/// The posterior at fixed hyperparameters, or an error where `K` does not factorise.
fn build_gp(kind: KernelKind, s2: f64, nugget: &[f64], xs: &[Vec<f64>], ys: &[f64]) -> Result<Posterior> {
    Posterior::new(kind, s2, xs, nugget, ys)
        .ok_or_else(|| Error::Analysis("emulator: the covariance matrix is not positive definite".into()))
}

/// Check the shapes and values of the training data: the dimension `d`.
fn check(x: &[Vec<f64>], y: &[f64], noise_var: &[f64]) -> Result<usize> {
    let n = x.len();
    let d = x.first().map_or(0, Vec::len);
    let bad = |m: String| Err(Error::Input(format!("emulator: {m}")));
    if d == 0 {
        return bad("no training inputs (or inputs of dimension 0)".into());
    }
    if y.len() != n || noise_var.len() != n {
        return bad(format!("{n} input rows but {} outputs and {} noise variances", y.len(), noise_var.len()));
    }
    if n < d + 2 {
        return bad(format!("{n} training points in {d} dimensions: at least {} needed", d + 2));
    }
    if let Some(i) = x.iter().position(|r| r.len() != d) {
        return bad(format!("input row {i} has {} values, row 0 has {d}", x[i].len()));
    }
    if let Some(i) = x.iter().position(|r| r.iter().any(|v| !v.is_finite())) {
        return bad(format!("input row {i} has a value that is not finite"));
    }
    if let Some(i) = y.iter().position(|v| !v.is_finite()) {
        return bad(format!("output {i} is not finite"));
    }
    if let Some(i) = noise_var.iter().position(|v| !v.is_finite() || *v < 0.0) {
        return bad(format!("noise variance {i} is {}: it must be finite and >= 0", noise_var[i]));
    }
    Ok(d)
}

fn mean_sd(v: impl Iterator<Item = f64> + Clone) -> (f64, f64) {
    let n = v.clone().count() as f64;
    let m = v.clone().sum::<f64>() / n;
    (m, (v.map(|a| (a - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt())
}

impl Emulator {
    /// Fit an emulator to replica means `y` at parameter vectors `x` (physical units, `n`
    /// rows of `d`), `noise_var[i]` the variance of `y[i]` from the seed noise (within
    /// variance / replicas): they set the fixed nuggets (pooled, or a fitted noise model
    /// where [`EmulatorOptions::replicas`] >= 2 and Bartlett's test rejects equal
    /// variances: `noise.rs`).
    ///
    /// Errors ([`Error::Input`]): fewer than `d + 2` points, mismatched lengths, values
    /// not finite, a negative noise variance, a dimension or the outputs constant over the
    /// training points; [`Error::Analysis`] where the covariance cannot be factorised.
    ///
    /// ```
    /// use jkrdem::numerics::emulator::{Emulator, EmulatorOptions};
    /// let x: Vec<Vec<f64>> = (0..12).map(|i| vec![i as f64 / 11.0]).collect();
    /// let y: Vec<f64> = x.iter().map(|r| (3.0 * r[0]).sin()).collect();
    /// let em = Emulator::fit(&x, &y, &[1e-6; 12], &EmulatorOptions::default()).unwrap();
    /// let (m, v) = em.predict(&[vec![0.5]]);
    /// assert!((m[0] - 1.5f64.sin()).abs() < 0.01 && v[0] < 1e-4);
    /// ```
    pub fn fit(x: &[Vec<f64>], y: &[f64], noise_var: &[f64], opts: &EmulatorOptions) -> Result<Emulator> {
        let d = check(x, y, noise_var)?;
        if opts.starts.is_empty() || opts.starts.iter().any(|l| !(l.is_finite() && *l > 0.0)) {
            return Err(Error::Input("emulator: starting length scales must be positive and finite".into()));
        }
        if !(opts.hetero_alpha > 0.0 && opts.hetero_alpha < 1.0) {
            return Err(Error::Input(format!("emulator: test level {} not in (0, 1)", opts.hetero_alpha)));
        }
        let n = x.len();
        let col = |j: usize| x.iter().map(move |r| r[j]);
        let lo: Vec<f64> = (0..d).map(|j| col(j).fold(f64::INFINITY, f64::min)).collect();
        let hi: Vec<f64> = (0..d).map(|j| col(j).fold(f64::NEG_INFINITY, f64::max)).collect();
        let log: Vec<bool> = (0..d).map(|j| log_scaled_range(lo[j], hi[j])).collect();
        let mut centre = vec![0.0; d];
        let mut scale = vec![0.0; d];
        for j in 0..d {
            let h = col(j).map(|v| if log[j] { v.ln() } else { v });
            (centre[j], scale[j]) = mean_sd(h);
            if scale[j] <= 1e-12 * centre[j].abs().max(f64::MIN_POSITIVE) {
                return Err(Error::Input(format!(
                    "emulator: input dimension {j} is constant over the training points"
                )));
            }
        }
        let (y_mean, y_sd) = mean_sd(y.iter().copied());
        if y_sd <= 1e-12 * y_mean.abs().max(f64::MIN_POSITIVE) {
            return Err(Error::Input("emulator: the outputs are all equal: nothing to emulate".into()));
        }
        let t: Vec<Vec<f64>> = x
            .iter()
            .map(|r| (0..d).map(|j| ((if log[j] { r[j].ln() } else { r[j] }) - centre[j]) / scale[j]).collect())
            .collect();
        let ys: Vec<f64> = y.iter().map(|v| (v - y_mean) / y_sd).collect();
        let hetero = bartlett(noise_var, opts.replicas, opts.hetero_alpha);
        let (g, noise, log_variance) = noise::nuggets(x, noise_var, opts, hetero.as_ref());
        let nugget: Vec<f64> = g.iter().map(|v| (v / (y_sd * y_sd)).max(NUGGET_FLOOR)).collect();
        let mean_nugget = nugget.iter().sum::<f64>() / n as f64;
        let p = hyper::Problem::new(&t, &ys, &nugget, opts.kernel);
        let theta = hyper::optimise(&p, &opts.starts, (1.0 - mean_nugget).max(0.1), opts.max_iters)?;
        let f = p.factor(&theta).ok_or_else(|| {
            Error::Analysis("emulator: the covariance matrix is not positive definite at the fit".into())
        })?;
        let length: Vec<f64> = theta[..d].iter().map(|v| v.exp()).collect();
        let s2 = theta[d].exp();
        let xs: Vec<Vec<f64>> = t.iter().map(|r| r.iter().zip(&length).map(|(v, l)| v / l).collect()).collect();
        let post = build_gp(opts.kernel, s2, &nugget, &xs, &ys)?;
        let loo = loo(&f, &ys, y_sd);
        Ok(Emulator {
            kernel: opts.kernel,
            log,
            centre,
            scale,
            length,
            lo,
            hi,
            s2,
            nugget,
            noise,
            log_variance: log_variance.map(Box::new),
            replicas: opts.replicas,
            y_mean,
            y_sd,
            post,
            loo,
            hetero,
            loglik: f.loglik,
        })
    }

    /// The input `t_j / l_j` of the physical point `x`; `None` for a wrong length, a value
    /// not finite or a non-positive value in a log-scaled dimension.
    fn input(&self, x: &[f64]) -> Option<Vec<f64>> {
        if x.len() != self.log.len() {
            return None;
        }
        let v: Vec<f64> = (0..x.len())
            .map(|j| {
                let h = if self.log[j] { x[j].ln() } else { x[j] };
                (h - self.centre[j]) / self.scale[j] / self.length[j]
            })
            .collect();
        v.iter().all(|a| a.is_finite()).then_some(v)
    }

    /// Predictive mean and variance of the latent (noise-free replica-mean) observable at
    /// each point of `x` (physical units), in the observable's units: the variance does
    /// not include the nugget. A point of the wrong length, with a value not finite, or
    /// not positive in a log-scaled dimension gets `NaN` for both.
    pub fn predict(&self, x: &[Vec<f64>]) -> (Vec<f64>, Vec<f64>) {
        let rows: Vec<Option<Vec<f64>>> = x.iter().map(|r| self.input(r)).collect();
        let valid: Vec<Vec<f64>> = rows.iter().flatten().cloned().collect();
        let (mut m, mut v) = (vec![f64::NAN; x.len()], vec![f64::NAN; x.len()]);
        if valid.is_empty() {
            return (m, v);
        }
        // Blocks of rows bound the n x rows cross-covariance.
        let (mut pm, mut pv) = (Vec::with_capacity(valid.len()), Vec::with_capacity(valid.len()));
        for block in valid.chunks(2048) {
            let (a, b) = self.post.mean_var(block);
            pm.extend(a);
            pv.extend(b);
        }
        let mut k = 0;
        for (i, r) in rows.iter().enumerate() {
            if r.is_some() {
                m[i] = self.y_mean + self.y_sd * pm[k];
                v[i] = self.y_sd * self.y_sd * pv[k].max(0.0);
                k += 1;
            }
        }
        (m, v)
    }

    /// Whether `x` lies outside the training box: some coordinate more than
    /// [`OUTSIDE_TOL`] times its dimension's training range below the smallest or above
    /// the largest training value (a point of the wrong length or not finite is outside).
    pub fn outside(&self, x: &[f64]) -> bool {
        x.len() != self.lo.len()
            || x.iter().enumerate().any(|(j, &v)| {
                let tol = OUTSIDE_TOL * (self.hi[j] - self.lo[j]);
                !v.is_finite() || v < self.lo[j] - tol || v > self.hi[j] + tol
            })
    }

    /// How many points of `x` are [`outside`](Self::outside) the training box.
    pub fn count_outside(&self, x: &[Vec<f64>]) -> usize {
        x.iter().filter(|r| self.outside(r)).count()
    }

    /// Indices of `k` candidates (physical units) for the next runs, chosen one at a time
    /// by the largest predictive variance, each chosen point then added to the training
    /// set as a noisy pseudo-observation at its predicted mean (the kriging believer;
    /// Ginsbourger et al. 2010; its nugget the mean of the training nuggets), so that the
    /// variance near it falls and the next pick goes elsewhere (the pseudo-observation
    /// leaves the mean unchanged: only the variances are recomputed). Never the same
    /// candidate twice; fewer than `k` where fewer candidates are valid (see
    /// [`predict`](Self::predict)).
    pub fn select(&self, candidates: &[Vec<f64>], k: usize) -> Vec<usize> {
        let rows: Vec<(usize, Vec<f64>)> =
            candidates.iter().enumerate().filter_map(|(i, r)| self.input(r).map(|v| (i, v))).collect();
        let k = k.min(rows.len());
        let inputs: Vec<Vec<f64>> = rows.iter().map(|(_, v)| v.clone()).collect();
        let g_mean = self.nugget.iter().sum::<f64>() / self.nugget.len() as f64;
        let (mut xs, mut g) = (self.post.inputs().to_vec(), self.nugget.clone());
        let mut taken = vec![false; rows.len()];
        let mut picks = Vec::with_capacity(k);
        while picks.len() < k {
            // The outputs do not enter the variances: zeros stand in for them.
            let Ok(post) = build_gp(self.kernel, self.s2, &g, &xs, &vec![0.0; xs.len()]) else {
                break;
            };
            let var = post.mean_var(&inputs).1;
            let Some(best) = (0..rows.len()).filter(|&i| !taken[i]).max_by(|&a, &b| var[a].total_cmp(&var[b])) else {
                break;
            };
            taken[best] = true;
            picks.push(rows[best].0);
            xs.push(inputs[best].clone());
            g.push(g_mean);
        }
        picks
    }

    /// The leave-one-out validation of the fit.
    pub fn loo(&self) -> &Loo {
        &self.loo
    }

    /// The heteroscedasticity test of the noise variances (`None` where
    /// [`EmulatorOptions::replicas`] is below 2).
    pub fn heteroscedasticity(&self) -> Option<&Heteroscedasticity> {
        self.hetero.as_ref()
    }

    /// The mean nugget over the training points (with the pooled model, the pooled
    /// variance of a replica mean), observable units squared.
    pub fn nugget(&self) -> f64 {
        self.nugget.iter().sum::<f64>() / self.nugget.len() as f64 * self.y_sd * self.y_sd
    }

    /// The nugget of each training point, observable units squared.
    pub fn nuggets(&self) -> Vec<f64> {
        self.nugget.iter().map(|g| g * self.y_sd * self.y_sd).collect()
    }

    /// How the nuggets were set (pooled or a fitted noise model).
    pub fn noise_model(&self) -> &NoiseModel {
        &self.noise
    }

    /// The seed variance of one run (replicas times the variance of a replica mean) at
    /// each point of `x`, from the fitted noise model; `None` with the pooled nugget.
    pub fn seed_variance(&self, x: &[Vec<f64>]) -> Option<Vec<f64>> {
        let r = self.replicas as f64;
        self.log_variance.as_ref().map(|m| m.at(x).iter().map(|v| v * r).collect())
    }

    /// The prior (signal) variance `s2` of the latent observable, observable units
    /// squared: the predictive variance far from the training points.
    pub fn prior_variance(&self) -> f64 {
        self.s2 * self.y_sd * self.y_sd
    }

    /// The fitted length scale of each dimension, in standardised units (sd of the
    /// training values of `h_j(x_j)` = 1): a long one marks a factor of little effect.
    pub fn length_scales(&self) -> &[f64] {
        &self.length
    }

    /// Which dimensions are log-scaled (see [`LOG_SPAN`]).
    pub fn log_scaled(&self) -> &[bool] {
        &self.log
    }

    /// The log marginal likelihood of the standardised outputs at the fit.
    pub fn log_likelihood(&self) -> f64 {
        self.loglik
    }

    /// The number of input dimensions.
    pub fn dimensions(&self) -> usize {
        self.log.len()
    }

    /// The kernel.
    pub fn kernel(&self) -> KernelKind {
        self.kernel
    }
}

/// The leave-one-out residuals from the factorised fit (standardised outputs `ys`,
/// output sd `y_sd`).
fn loo(f: &hyper::Factor, ys: &[f64], y_sd: f64) -> Loo {
    let n = ys.len();
    let mut residuals = Vec::with_capacity(n);
    let mut standardised = Vec::with_capacity(n);
    for (i, _) in ys.iter().enumerate() {
        let kii = f.kinv[(i, i)];
        residuals.push(f.alpha[i] / kii * y_sd);
        standardised.push(f.alpha[i] / kii.sqrt());
    }
    let ss: f64 = residuals.iter().map(|r| r * r).sum();
    let tot: f64 = ys.iter().map(|v| (v * y_sd).powi(2)).sum();
    Loo {
        rmse: (ss / n as f64).sqrt(),
        q2: 1.0 - ss / tot,
        coverage95: standardised.iter().filter(|z| z.abs() < 1.96).count() as f64 / n as f64,
        residuals,
        standardised,
    }
}

#[cfg(test)]
mod tests;
