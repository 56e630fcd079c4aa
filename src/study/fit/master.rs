//! The master table of the universal restitution function `e = Phi(alpha, u)`,
//! `u = v / v_c0` (model.md §5: e depends on `alpha`, the break rule and `v / V` only,
//! and `v_c0 = sqrt(2 W_hat) V`).
//!
//! Built once by the impact engine ([`scaled_impact`], [`damping_factor`]), in
//! coordinates where the function is smooth:
//!
//! - `u_s(alpha) = v_s / v_c0`, the damping factor, on a uniform `alpha` grid;
//! - `q = e^2` on a grid of `alpha` (uniform in `[0, alpha_max]`) times `z = ln s`,
//!   `s = u_s(alpha) / u` in `[s_min, 1]` (uniform in `z`). At `s = 1` (sticking)
//!   `q = 0`, and `q` is linear in `s` there (the rebound energy crosses zero
//!   linearly); undamped, `q = 1 - s^2` exactly.
//!
//! Lookup is 4-point (cubic Lagrange) tensor-product interpolation, `e = sqrt(max(q, 0))`,
//! `e = 0` for `u <= u_s` (stuck). Outside the table (`alpha` beyond the grid or
//! `s < s_min`) the engine is called directly. The interpolation error is measured
//! against direct evaluation at every cell centre, the worst place for an
//! interpolant, and recorded in [`TableError`].

use crate::contact::BreakRule;
use crate::error::{InvalidParam, Result};
use crate::scene::impact::sticking::damping_factor;
use crate::scene::impact::{scaled_impact, Integrator};
use rayon::prelude::*;
use serde::Serialize;
use std::sync::atomic::{AtomicU64, Ordering};

/// Relative tolerance of the sticking searches that build the table.
pub const STICK_TOL: f64 = 1e-10;

/// Grid of the master table.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TableSettings {
    /// Largest tabulated damping coefficient \[-\] (default 1.5: Hertz restitution 0.058).
    pub alpha_max: f64,
    /// Grid points in `alpha` (default 61).
    pub n_alpha: usize,
    /// Smallest tabulated `s = v_s / v` \[-\] (default 1e-3: speeds up to 1000 v_s).
    pub s_min: f64,
    /// Grid points in `ln s` (default 121).
    pub n_s: usize,
    /// Integrator of the impact engine (default step 0.05, a quarter of the engine's
    /// default: at 0.2 the `lammps` sticking velocity carries a ~0.3% step ripple).
    #[serde(skip)]
    pub integ: Integrator,
}

impl Default for TableSettings {
    fn default() -> Self {
        Self {
            alpha_max: 1.5,
            n_alpha: 61,
            s_min: 1e-3,
            n_s: 121,
            integ: Integrator { step: 0.05, ..Integrator::default() },
        }
    }
}

/// Measured interpolation error of a table against direct evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TableError {
    /// Largest `|e_table - e_direct|` \[-\] over all cell centres.
    pub max_abs_e: f64,
    /// Root mean square of the same.
    pub rms_e: f64,
    /// Largest relative error of the interpolated damping factor at the `alpha` mid-points.
    pub max_rel_damping_factor: f64,
    /// Cell centres checked.
    pub n_checked: usize,
}

/// The master table (module docs).
#[derive(Debug, Serialize)]
pub struct MasterTable {
    /// Break rule it was built for.
    pub rule: BreakRule,
    /// Its grid.
    pub settings: TableSettings,
    /// Impact evaluations spent building it (grid plus sticking searches).
    pub build_impacts: u64,
    /// Impact evaluations spent measuring its error.
    pub check_impacts: u64,
    /// The measured interpolation error.
    pub error: TableError,
    #[serde(skip)]
    us: Vec<f64>,
    #[serde(skip)]
    q: Vec<f64>,
    #[serde(skip)]
    fallback: AtomicU64,
}

/// Bisection steps of one sticking search (doubling once, then halving to `STICK_TOL`).
fn stick_impacts() -> u64 {
    (1.0 / STICK_TOL).log2().ceil() as u64 + 2
}

/// 4-point Lagrange weights and the first stencil index for position `t` (in grid
/// units) on a grid of `n >= 4` points.
#[inline]
fn stencil(t: f64, n: usize) -> (usize, [f64; 4]) {
    let i = (t.floor() as isize - 1).clamp(0, n as isize - 4) as usize;
    let x = t - i as f64; // position relative to node i, in [0, 3]
    let (a, b, c, d) = (x, x - 1.0, x - 2.0, x - 3.0);
    (i, [-b * c * d / 6.0, a * c * d / 2.0, -a * b * d / 2.0, a * b * c / 6.0])
}

impl MasterTable {
    /// Build the table for `rule` with `settings`, and measure its error.
    pub fn build(rule: BreakRule, settings: TableSettings) -> Result<Self> {
        if settings.n_alpha < 4 || settings.n_s < 4 {
            return Err(InvalidParam::new("table grid", settings.n_alpha.min(settings.n_s), ">= 4").into());
        }
        if !(settings.alpha_max > 0.0 && settings.alpha_max < 5f64.sqrt()) {
            return Err(InvalidParam::new("alpha_max", settings.alpha_max, "in (0, sqrt(5))").into());
        }
        if !(settings.s_min > 0.0 && settings.s_min < 1.0) {
            return Err(InvalidParam::new("s_min", settings.s_min, "in (0, 1)").into());
        }
        let integ = settings.integ;
        let na = settings.n_alpha;
        let ns = settings.n_s;
        let alphas: Vec<f64> = (0..na).map(|i| Self::alpha_node(&settings, i as f64)).collect();
        let us: Vec<f64> =
            alphas.par_iter().map(|&a| damping_factor(a, rule, &integ, STICK_TOL)).collect::<Result<_>>()?;
        let root = (2.0 * rule.scaled_pull_off_work()).sqrt();
        let rows: Vec<Vec<f64>> = (0..na)
            .into_par_iter()
            .map(|i| {
                (0..ns)
                    .map(|j| {
                        if j == ns - 1 {
                            return Ok(0.0);
                        }
                        let s = Self::s_node(&settings, j as f64);
                        let r = scaled_impact(alphas[i], rule, us[i] / s * root, &integ)?;
                        Ok(r.e * r.e)
                    })
                    .collect::<Result<Vec<f64>>>()
            })
            .collect::<Result<_>>()?;
        let mut t = Self {
            rule,
            settings,
            build_impacts: (na * (ns - 1)) as u64 + na as u64 * stick_impacts(),
            check_impacts: 0,
            error: TableError { max_abs_e: f64::NAN, rms_e: f64::NAN, max_rel_damping_factor: f64::NAN, n_checked: 0 },
            us,
            q: rows.concat(),
            fallback: AtomicU64::new(0),
        };
        t.measure_error()?;
        Ok(t)
    }

    fn alpha_node(s: &TableSettings, t: f64) -> f64 {
        s.alpha_max * t / (s.n_alpha - 1) as f64
    }

    fn s_node(s: &TableSettings, t: f64) -> f64 {
        (s.s_min.ln() * (1.0 - t / (s.n_s - 1) as f64)).exp()
    }

    /// Compare with direct evaluation at every cell centre.
    fn measure_error(&mut self) -> Result<()> {
        let st = self.settings;
        let root = (2.0 * self.rule.scaled_pull_off_work()).sqrt();
        let rule = self.rule;
        let us_mid: Vec<f64> = (0..st.n_alpha - 1)
            .into_par_iter()
            .map(|i| damping_factor(Self::alpha_node(&st, i as f64 + 0.5), rule, &st.integ, STICK_TOL))
            .collect::<Result<_>>()?;
        let df: Vec<f64> = us_mid
            .iter()
            .enumerate()
            .map(|(i, d)| (self.damping_factor(Self::alpha_node(&st, i as f64 + 0.5)) - d).abs() / d)
            .collect();
        let cells: Vec<(usize, f64)> =
            (0..st.n_alpha - 1).flat_map(|i| (0..st.n_s - 1).map(move |j| (i, j as f64 + 0.5))).collect();
        let errs: Vec<f64> = cells
            .par_iter()
            .map(|&(i, tj)| {
                let a = Self::alpha_node(&st, i as f64 + 0.5);
                // A speed at the cell-centre s of the exact sticking velocity.
                let u = us_mid[i] / Self::s_node(&st, tj);
                let e_dir = scaled_impact(a, rule, u * root, &st.integ)?.e;
                Ok((self.e(a, u) - e_dir).abs())
            })
            .collect::<Result<_>>()?;
        self.check_impacts = cells.len() as u64 + us_mid.len() as u64 * stick_impacts();
        self.error = TableError {
            max_abs_e: errs.iter().copied().fold(0.0, f64::max),
            rms_e: (errs.iter().map(|e| e * e).sum::<f64>() / errs.len() as f64).sqrt(),
            max_rel_damping_factor: df.iter().copied().fold(0.0, f64::max),
            n_checked: errs.len(),
        };
        self.fallback.store(0, Ordering::Relaxed);
        Ok(())
    }

    /// Whether `alpha` \[-\] lies on the table.
    pub fn covers_alpha(&self, alpha: f64) -> bool {
        (0.0..=self.settings.alpha_max).contains(&alpha)
    }

    /// Damping factor `u_s(alpha) = v_s / v_c0` \[-\], interpolated (direct off the table).
    pub fn damping_factor(&self, alpha: f64) -> f64 {
        if !self.covers_alpha(alpha) {
            self.fallback.fetch_add(stick_impacts(), Ordering::Relaxed);
            return damping_factor(alpha, self.rule, &self.settings.integ, STICK_TOL).unwrap_or(f64::NAN);
        }
        let st = &self.settings;
        let t = alpha / st.alpha_max * (st.n_alpha - 1) as f64;
        let (i, w) = stencil(t, st.n_alpha);
        (0..4).map(|k| w[k] * self.us[i + k]).sum()
    }

    /// `e = Phi(alpha, u)` \[-\] at `u = v / v_c0` (module docs); 0 when stuck.
    pub fn e(&self, alpha: f64, u: f64) -> f64 {
        let us = self.damping_factor(alpha);
        if u <= us {
            return 0.0;
        }
        let s = us / u;
        let st = &self.settings;
        if !self.covers_alpha(alpha) || s < st.s_min {
            self.fallback.fetch_add(1, Ordering::Relaxed);
            let root = (2.0 * self.rule.scaled_pull_off_work()).sqrt();
            return scaled_impact(alpha, self.rule, u * root, &st.integ).map(|r| r.e).unwrap_or(f64::NAN);
        }
        let ta = alpha / st.alpha_max * (st.n_alpha - 1) as f64;
        let tz = (1.0 - s.ln() / st.s_min.ln()) * (st.n_s - 1) as f64;
        let (i, wa) = stencil(ta, st.n_alpha);
        let (j, wz) = stencil(tz, st.n_s);
        let mut q = 0.0;
        for (a, wa) in wa.iter().enumerate() {
            let row = &self.q[(i + a) * st.n_s + j..];
            q += wa * (wz[0] * row[0] + wz[1] * row[1] + wz[2] * row[2] + wz[3] * row[3]);
        }
        q.max(0.0).sqrt()
    }

    /// Impact evaluations made by off-table fallbacks since the table was built.
    pub fn fallback_impacts(&self) -> u64 {
        self.fallback.load(Ordering::Relaxed)
    }
}
