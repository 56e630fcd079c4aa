//! The tangential fit's parameters and weighted residuals: the normal law fixed,
//! the free tangential parameters `theta` mapped into a [`Resistance`], each data row
//! run as one oblique impact ([`ObliqueModel::impact`]), the residuals
//! `r = (model - data) / sd` of every measured value.

use super::data::ObliqueData;
use crate::contact::{BreakRule, Damping, Particle, Partner, Resistance};
use crate::error::{InvalidParam, Result};
use crate::numerics::lsq::BoxBounds;
use crate::scene::impact::Integrator;
use crate::scene::oblique::{ObliqueImpact, ObliqueModel};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicU64, Ordering};

/// A tangential parameter the fit may free (the fields of [`Resistance`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Param {
    /// Sliding friction coefficient `mu` \[-\] (`Resistance::mu`).
    Mu,
    /// Damping coefficient `alpha_t` \[-\] of the tangential dashpot (`Resistance::damping`;
    /// default the normal alpha).
    TangentialDamping,
    /// Multiplier `c_R` \[-\] of the rolling spring (`Resistance::rolling_stiffness_factor`).
    RollingStiffnessFactor,
    /// Critical rolling angle `theta_crit` \[rad\] (`Resistance::theta_crit`).
    ThetaCrit,
}

impl Param {
    /// Every parameter, in the order the fit lists them.
    pub const ALL: [Param; 4] = [Param::Mu, Param::TangentialDamping, Param::RollingStiffnessFactor, Param::ThetaCrit];

    /// Its key in `[fit.free]` and the outputs.
    pub fn name(self) -> &'static str {
        match self {
            Param::Mu => "mu",
            Param::TangentialDamping => "tangential_damping",
            Param::RollingStiffnessFactor => "rolling_stiffness_factor",
            Param::ThetaCrit => "theta_crit",
        }
    }

    /// Its unit.
    pub fn unit(self) -> &'static str {
        match self {
            Param::ThetaCrit => "rad",
            _ => "-",
        }
    }

    /// Its value in `res` (`alpha_n`: the normal damping, the tangential default).
    pub fn get(self, res: &Resistance, alpha_n: f64) -> f64 {
        match self {
            Param::Mu => res.mu,
            Param::TangentialDamping => res.damping.unwrap_or(alpha_n),
            Param::RollingStiffnessFactor => res.rolling_stiffness_factor,
            Param::ThetaCrit => res.theta_crit,
        }
    }

    /// Set it in `res` to `x`.
    pub fn set(self, res: &mut Resistance, x: f64) {
        match self {
            Param::Mu => res.mu = x,
            Param::TangentialDamping => res.damping = Some(x),
            Param::RollingStiffnessFactor => res.rolling_stiffness_factor = x,
            Param::ThetaCrit => res.theta_crit = x,
        }
    }

    /// The smallest lower bound it may have (its physical range: `c_R > 0`, the others >= 0).
    fn check_bounds(self, lo: f64, hi: f64) -> Result<(), InvalidParam> {
        let field = format!("fit.free.{}", self.name());
        let ok_lo = if self == Param::RollingStiffnessFactor { lo > 0.0 } else { lo >= 0.0 };
        if !(lo.is_finite() && hi.is_finite() && ok_lo && hi > lo) {
            return Err(InvalidParam::new(
                field,
                format!("[{lo}, {hi}]"),
                format!(
                    "[lo, hi] with {} lo < hi, finite",
                    if self == Param::RollingStiffnessFactor { "0 <" } else { "0 <=" }
                ),
            ));
        }
        Ok(())
    }
}

/// A free parameter and its bounds (the box of the least squares and the flat prior
/// of the posterior), in its unit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FreeParam {
    /// Which.
    pub param: Param,
    /// Lower bound.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
}

impl FreeParam {
    /// A checked free parameter (`0 <= lo < hi`; `0 < lo` for `rolling_stiffness_factor`).
    ///
    /// ```
    /// use jkrdem::study::fit::tangential::{FreeParam, Param};
    /// assert!(FreeParam::new(Param::Mu, 0.0, 0.5).is_ok());
    /// assert_eq!(FreeParam::new(Param::Mu, 0.5, 0.1).unwrap_err().field, "fit.free.mu");
    /// ```
    pub fn new(param: Param, lo: f64, hi: f64) -> Result<Self, InvalidParam> {
        param.check_bounds(lo, hi)?;
        Ok(Self { param, lo, hi })
    }

    /// Standard deviation of the flat prior on `[lo, hi]`: `(hi - lo) / sqrt(12)`.
    pub fn prior_sd(&self) -> f64 {
        (self.hi - self.lo) / 12f64.sqrt()
    }
}

/// The fixed normal law and the base resistances: everything the tangential fit does
/// not change (SI units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FixedLaw {
    /// The particle.
    pub particle: Particle,
    /// What it hits (a wall).
    pub partner: Partner,
    /// Surface energy [J/m^2].
    pub surface_energy: f64,
    /// Normal damping coefficient alpha \[-\].
    pub alpha: f64,
    /// Break rule.
    pub rule: BreakRule,
    /// The resistances; the free parameters are overwritten.
    pub resistance: Resistance,
}

impl FixedLaw {
    /// The oblique model with `res`.
    pub fn model(&self, res: &Resistance) -> Result<ObliqueModel> {
        Ok(ObliqueModel::new(
            self.particle,
            self.partner,
            self.surface_energy,
            Damping::Alpha(self.alpha),
            self.rule,
            res,
        )?)
    }
}

/// The fit problem: data, fixed law, free parameters, integrator.
#[derive(Debug)]
pub struct TangentialProblem<'a> {
    /// The data.
    pub data: &'a ObliqueData,
    /// The fixed normal law and base resistances.
    pub law: FixedLaw,
    /// The free parameters, in the order of `theta`.
    pub free: Vec<FreeParam>,
    /// The impact integrator.
    pub integ: Integrator,
    impacts: AtomicU64,
}

impl<'a> TangentialProblem<'a> {
    /// A problem.
    pub fn new(data: &'a ObliqueData, law: FixedLaw, free: Vec<FreeParam>, integ: Integrator) -> Self {
        Self { data, law, free, integ, impacts: AtomicU64::new(0) }
    }

    /// The box of the free parameters.
    pub fn bounds(&self) -> BoxBounds {
        BoxBounds { lo: self.free.iter().map(|f| f.lo).collect(), hi: self.free.iter().map(|f| f.hi).collect() }
    }

    /// The resistances at `theta`.
    pub fn resistance(&self, theta: &[f64]) -> Resistance {
        let mut r = self.law.resistance;
        for (f, &x) in self.free.iter().zip(theta) {
            f.param.set(&mut r, x);
        }
        r
    }

    /// The impacts at `theta` for rows `(angle [deg], speed [m/s])`, in parallel.
    pub fn impacts(&self, theta: &[f64], rows: &[(f64, f64)]) -> Result<Vec<ObliqueImpact>> {
        let m = self.law.model(&self.resistance(theta))?;
        self.impacts.fetch_add(rows.len() as u64, Ordering::Relaxed);
        rows.par_iter()
            .map(|&(a, v)| {
                let (s, c) = a.to_radians().sin_cos();
                m.impact(v * c, v * s, 0.0, &self.integ)
            })
            .collect()
    }

    /// The model's value of each series at each data row (NaN where an impact failed).
    pub fn predict(&self, theta: &[f64]) -> Vec<Vec<f64>> {
        let rows: Vec<(f64, f64)> = self.data.angle.iter().copied().zip(self.data.speed.iter().copied()).collect();
        match self.impacts(theta, &rows) {
            Ok(imps) => self.data.series.iter().map(|s| imps.iter().map(|i| s.observable.of(i)).collect()).collect(),
            Err(_) => self.data.series.iter().map(|_| vec![f64::NAN; rows.len()]).collect(),
        }
    }

    /// Weighted residuals of every measured value, series by series in row order.
    pub fn residuals(&self, theta: &[f64]) -> Vec<f64> {
        let m = self.predict(theta);
        let mut r = Vec::with_capacity(self.data.n_obs());
        for (s, ms) in self.data.series.iter().zip(&m) {
            r.extend(s.measured().map(|i| (ms[i] - s.value[i]) / s.sd_at(i)));
        }
        r
    }

    /// `chi^2(theta)`; infinite outside the box or for a failed evaluation.
    pub fn chi2(&self, theta: &[f64]) -> f64 {
        if !self.bounds().contains(theta) {
            return f64::INFINITY;
        }
        let c: f64 = self.residuals(theta).iter().map(|r| r * r).sum();
        if c.is_finite() {
            c
        } else {
            f64::INFINITY
        }
    }

    /// Forward impacts run so far.
    pub fn impacts_run(&self) -> u64 {
        self.impacts.load(Ordering::Relaxed)
    }
}
