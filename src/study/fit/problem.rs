//! The weighted least-squares problem in the identifiable parameters
//! `theta = (alpha, ln v_c0)` (alpha \[-\], v_c0 \[m/s\]).
//!
//! Residuals: `r_i = (Phi(alpha, v_i / v_c0) - e_i) / sd_i` for every point (stuck
//! points have `e_i = 0`), and, with a measured sticking velocity,
//! `r = (v_c0 u_s(alpha) - v_stick) / sd_stick`. `chi^2 = sum r_i^2`.

use super::curve::Evaluator;
use super::data::FitData;
use serde::Serialize;
use std::sync::atomic::{AtomicU64, Ordering};

/// Box bounds of the fitted parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Bounds {
    /// `alpha` range \[-\].
    pub alpha: (f64, f64),
    /// `ln v_c0` range (v_c0 in m/s).
    pub ln_v_c0: (f64, f64),
}

impl Bounds {
    /// Bounds for `data`: `alpha` in `[0, alpha_max]`, `v_c0` from 1/1000 to 2 times the
    /// smallest rebound speed (no rebound happens below `v_s >= v_c0`; the factor 2
    /// leaves room for noise).
    pub fn for_data(data: &FitData, alpha_max: f64) -> Self {
        let v = data.smallest_rebound();
        Self { alpha: (0.0, alpha_max), ln_v_c0: ((v / 1000.0).ln(), (2.0 * v).ln()) }
    }

    /// Whether `theta` is inside.
    pub fn contains(&self, theta: [f64; 2]) -> bool {
        theta[0] >= self.alpha.0 && theta[0] <= self.alpha.1 && theta[1] >= self.ln_v_c0.0 && theta[1] <= self.ln_v_c0.1
    }

    /// Map unbounded coordinates `p` to `theta` (logistic in each coordinate).
    pub fn from_unbounded(&self, p: &[f64]) -> [f64; 2] {
        let sig = |x: f64| 1.0 / (1.0 + (-x).exp());
        [
            self.alpha.0 + (self.alpha.1 - self.alpha.0) * sig(p[0]),
            self.ln_v_c0.0 + (self.ln_v_c0.1 - self.ln_v_c0.0) * sig(p[1]),
        ]
    }

    /// The inverse of [`Bounds::from_unbounded`] (clamped just inside the box).
    pub fn to_unbounded(&self, theta: [f64; 2]) -> Vec<f64> {
        let logit = |f: f64| {
            let f = f.clamp(1e-9, 1.0 - 1e-9);
            (f / (1.0 - f)).ln()
        };
        vec![
            logit((theta[0] - self.alpha.0) / (self.alpha.1 - self.alpha.0)),
            logit((theta[1] - self.ln_v_c0.0) / (self.ln_v_c0.1 - self.ln_v_c0.0)),
        ]
    }
}

/// The fit problem: data, curve evaluator and bounds.
#[derive(Debug)]
pub struct Problem<'a> {
    /// The data.
    pub data: &'a FitData,
    /// The curve evaluator.
    pub eval: &'a Evaluator,
    /// Parameter bounds.
    pub bounds: Bounds,
    evals: AtomicU64,
}

impl<'a> Problem<'a> {
    /// A problem.
    pub fn new(data: &'a FitData, eval: &'a Evaluator, bounds: Bounds) -> Self {
        Self { data, eval, bounds, evals: AtomicU64::new(0) }
    }

    /// Model restitution \[-\] at the data speeds.
    pub fn model(&self, theta: [f64; 2]) -> Vec<f64> {
        self.evals.fetch_add(1, Ordering::Relaxed);
        self.eval.curve(theta[0], theta[1].exp(), &self.data.v_in)
    }

    /// Model sticking velocity `v_s = v_c0 u_s(alpha)` \[m/s\].
    pub fn sticking_velocity(&self, theta: [f64; 2]) -> f64 {
        theta[1].exp() * self.eval.damping_factor(theta[0])
    }

    /// Weighted residuals (module docs); the last one is the sticking velocity's if measured.
    pub fn residuals(&self, theta: [f64; 2]) -> Vec<f64> {
        let m = self.model(theta);
        let mut r: Vec<f64> =
            m.iter().zip(&self.data.e).enumerate().map(|(i, (m, e))| (m - e) / self.data.sd(i)).collect();
        if let Some(vs) = self.data.v_stick {
            r.push((self.sticking_velocity(theta) - vs.value) / vs.sd);
        }
        r
    }

    /// `chi^2(theta) = sum r_i^2`; infinite outside the bounds or for a failed evaluation.
    pub fn chi2(&self, theta: [f64; 2]) -> f64 {
        if !self.bounds.contains(theta) {
            return f64::INFINITY;
        }
        let c: f64 = self.residuals(theta).iter().map(|r| r * r).sum();
        if c.is_finite() {
            c
        } else {
            f64::INFINITY
        }
    }

    /// Number of candidate curves evaluated so far.
    pub fn curve_evaluations(&self) -> u64 {
        self.evals.load(Ordering::Relaxed)
    }
}
