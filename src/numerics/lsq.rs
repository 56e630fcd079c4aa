//! Bounded least squares and minimisation: a box in parameter space and its logistic
//! map to unbounded coordinates ([`BoxBounds`]), Nelder-Mead (argmin) in those
//! coordinates ([`minimise_in_box`]), Jacobians of a residual function by central
//! differences ([`jacobian_in_box`]) and a golden-section line minimum ([`golden`]).

use crate::error::{Error, Result};
use argmin::core::{CostFunction, Executor, State};
use argmin::solver::neldermead::NelderMead;
use nalgebra::DMatrix;
use serde::Serialize;

/// A box in parameter space, `lo[k] <= theta[k] <= hi[k]`, and its logistic map to
/// unbounded coordinates, in which the Nelder-Mead searches run (the normal fit's
/// bounds and the tangential fit's free parameters alike).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BoxBounds {
    /// Lower bounds.
    pub lo: Vec<f64>,
    /// Upper bounds (each > its lower bound).
    pub hi: Vec<f64>,
}

impl BoxBounds {
    /// Whether `theta` is inside.
    pub fn contains(&self, theta: &[f64]) -> bool {
        theta.iter().zip(self.lo.iter().zip(&self.hi)).all(|(t, (l, h))| t >= l && t <= h)
    }

    /// Map unbounded coordinates `p` into the box (logistic in each coordinate).
    pub fn from_unbounded(&self, p: &[f64]) -> Vec<f64> {
        let sig = |x: f64| 1.0 / (1.0 + (-x).exp());
        p.iter().zip(self.lo.iter().zip(&self.hi)).map(|(x, (l, h))| l + (h - l) * sig(*x)).collect()
    }

    /// The inverse of [`BoxBounds::from_unbounded`] (clamped just inside the box).
    pub fn to_unbounded(&self, theta: &[f64]) -> Vec<f64> {
        let logit = |f: f64| {
            let f = f.clamp(1e-9, 1.0 - 1e-9);
            (f / (1.0 - f)).ln()
        };
        theta.iter().zip(self.lo.iter().zip(&self.hi)).map(|(t, (l, h))| logit((t - l) / (h - l))).collect()
    }
}

struct Cost<'a, F> {
    f: &'a F,
    b: &'a BoxBounds,
}

impl<F: Fn(&[f64]) -> f64> CostFunction for Cost<'_, F> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, x: &Vec<f64>) -> std::result::Result<f64, argmin::core::Error> {
        Ok((self.f)(&self.b.from_unbounded(x)))
    }
}

/// Minimise `cost` over the box `b` by Nelder-Mead (argmin) in its unbounded
/// coordinates, from `theta0` (a simplex of steps 0.5 along each unbounded axis),
/// for at most `max_iters` iterations: `(theta, cost, iterations)`.
///
/// ```
/// use jkrdem::numerics::lsq::{minimise_in_box, BoxBounds};
/// let b = BoxBounds { lo: vec![0.0, -1.0, 0.0], hi: vec![1.0, 1.0, 5.0] };
/// let f = |t: &[f64]| (t[0] - 0.3).powi(2) + (t[1] + 0.2).powi(2) + (t[2] - 2.0).powi(2);
/// let (t, c, _) = minimise_in_box(&f, &b, &[0.5, 0.0, 1.0], 1000).unwrap();
/// assert!(c < 1e-10 && (t[0] - 0.3).abs() < 1e-5 && (t[2] - 2.0).abs() < 1e-5);
/// ```
pub fn minimise_in_box<F: Fn(&[f64]) -> f64>(
    cost: &F,
    b: &BoxBounds,
    theta0: &[f64],
    max_iters: u64,
) -> Result<(Vec<f64>, f64, u64)> {
    let x0 = b.to_unbounded(theta0);
    let mut simplex = vec![x0.clone()];
    for k in 0..x0.len() {
        let mut x = x0.clone();
        x[k] += 0.5;
        simplex.push(x);
    }
    let solver = NelderMead::new(simplex)
        .with_sd_tolerance(1e-13)
        .map_err(|e| Error::Analysis(format!("Nelder-Mead setup: {e}")))?;
    let res = Executor::new(Cost { f: cost, b }, solver)
        .configure(|s| s.max_iters(max_iters))
        .run()
        .map_err(|e| Error::Analysis(format!("Nelder-Mead: {e}")))?;
    let st = res.state();
    let best =
        st.get_best_param().cloned().ok_or_else(|| Error::Analysis("Nelder-Mead returned no parameters".into()))?;
    Ok((b.from_unbounded(&best), st.get_best_cost(), st.get_iter()))
}

/// Jacobian `d r_i / d theta_k` of the residual function `res` at `theta` by central
/// differences of step `h` (one-sided where a step would leave the box `b`).
pub fn jacobian_in_box(res: &dyn Fn(&[f64]) -> Vec<f64>, theta: &[f64], b: &BoxBounds, h: f64) -> DMatrix<f64> {
    let r0 = res(theta);
    let mut j = DMatrix::zeros(r0.len(), theta.len());
    for k in 0..theta.len() {
        let mut tp = theta.to_vec();
        let mut tm = theta.to_vec();
        tp[k] = (theta[k] + h).min(b.hi[k]);
        tm[k] = (theta[k] - h).max(b.lo[k]);
        let (rp, rm) = (res(&tp), res(&tm));
        for i in 0..r0.len() {
            j[(i, k)] = (rp[i] - rm[i]) / (tp[k] - tm[k]);
        }
    }
    j
}

/// Golden-section minimum of `f` on `[a, b]`, the bracket shrunk until it is shorter
/// than `tol`: `(x, f(x))` at its midpoint.
///
/// ```
/// use jkrdem::numerics::lsq::golden;
/// let (x, fx) = golden(|x| (x - 0.7).powi(2), 0.0, 2.0, 1e-9);
/// assert!((x - 0.7).abs() < 1e-8 && fx < 1e-16);
/// ```
pub fn golden(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64, tol: f64) -> (f64, f64) {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let mut c = b - g * (b - a);
    let mut d = a + g * (b - a);
    let (mut fc, mut fd) = (f(c), f(d));
    while (b - a).abs() > tol {
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = f(d);
        }
    }
    let x = 0.5 * (a + b);
    (x, f(x))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `y = 1.5 + 0.8 x` at `x = 0..10`, perturbed by a fixed zero-free pattern.
    fn line_data() -> (Vec<f64>, Vec<f64>) {
        let x: Vec<f64> = (0..10).map(|i| i as f64).collect();
        let y = x.iter().enumerate().map(|(i, x)| 1.5 + 0.8 * x + 0.1 * ((i * 7 % 5) as f64 - 2.0)).collect();
        (x, y)
    }

    #[test]
    fn nelder_mead_finds_the_normal_equations_solution_of_a_line() {
        let (x, y) = line_data();
        let n = x.len() as f64;
        // Exact least squares: slope = Sxy / Sxx, intercept = ybar - slope xbar.
        let (xb, yb) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
        let sxy: f64 = x.iter().zip(&y).map(|(x, y)| (x - xb) * (y - yb)).sum();
        let sxx: f64 = x.iter().map(|x| (x - xb).powi(2)).sum();
        let (b, a) = (sxy / sxx, yb - sxy / sxx * xb);
        let chi2 = |t: &[f64]| x.iter().zip(&y).map(|(x, y)| (t[0] + t[1] * x - y).powi(2)).sum::<f64>();
        let bx = BoxBounds { lo: vec![-10.0, -10.0], hi: vec![10.0, 10.0] };
        let (t, c, it) = minimise_in_box(&chi2, &bx, &[0.0, 0.0], 2000).unwrap();
        assert!((t[0] - a).abs() < 1e-6 && (t[1] - b).abs() < 1e-6, "{t:?} vs ({a}, {b})");
        assert!((c - chi2(&[a, b])).abs() < 1e-10 && it < 2000);
    }

    #[test]
    fn jacobian_of_a_linear_residual_is_its_design_matrix() {
        let (x, y) = line_data();
        let res = |t: &[f64]| x.iter().zip(&y).map(|(x, y)| t[0] + t[1] * x - y).collect::<Vec<f64>>();
        let bx = BoxBounds { lo: vec![0.0, 0.0], hi: vec![2.0, 1.0] };
        // At the upper bound of the slope the difference is one-sided, still exact.
        for theta in [[1.0, 0.5], [1.0, 1.0]] {
            let j = jacobian_in_box(&res, &theta, &bx, 1e-3);
            for (i, xi) in x.iter().enumerate() {
                assert!((j[(i, 0)] - 1.0).abs() < 1e-9 && (j[(i, 1)] - xi).abs() < 1e-9, "{j}");
            }
        }
    }

    #[test]
    fn the_logistic_map_round_trips_and_stays_in_the_box() {
        let bx = BoxBounds { lo: vec![-1.0, 2.0], hi: vec![1.0, 5.0] };
        let t = [0.25, 4.5];
        let back = bx.from_unbounded(&bx.to_unbounded(&t));
        assert!((back[0] - t[0]).abs() < 1e-12 && (back[1] - t[1]).abs() < 1e-12);
        assert!(bx.contains(&bx.from_unbounded(&[-50.0, 50.0])));
        assert!(!bx.contains(&[1.5, 3.0]));
        let (x, fx) = golden(|x| (x - 0.3).abs(), -1.0, 1.0, 1e-10);
        assert!((x - 0.3).abs() < 1e-9 && fx < 1e-9);
    }
}
