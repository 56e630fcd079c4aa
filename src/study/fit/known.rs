//! The known properties of a fit and the map between the identifiable undamped
//! sticking velocity `v_c0` and the surface energy at a chosen modulus (model.md §6).

use crate::contact::{BreakRule, Damping, Particle, Partner};
use crate::error::Result;
use crate::scene::impact::ImpactModel;
use serde::Serialize;

/// What is known (not fitted): the particle (its `youngs` is the modulus the user
/// CHOOSES for the DEM set), the partner, and the break rule.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct KnownProperties {
    /// The particle: radius \[m\], density [kg/m^3], chosen Young's modulus \[Pa\], Poisson ratio.
    pub particle: Particle,
    /// What it hits (a wall's modulus as used in the DEM set).
    pub partner: Partner,
    /// How the contact breaks.
    pub rule: BreakRule,
}

impl KnownProperties {
    /// The properties.
    pub fn new(particle: Particle, partner: Partner, rule: BreakRule) -> Self {
        Self { particle, partner, rule }
    }

    /// An impact model with surface energy `gamma` [J/m^2] and damping `alpha` \[-\].
    pub fn model(&self, gamma: f64, alpha: f64) -> Result<ImpactModel> {
        Ok(ImpactModel::new(self.particle, self.partner, gamma, Damping::Alpha(alpha), self.rule)?)
    }

    /// `v_c0` \[m/s\] at `gamma = 1 J/m^2`: `v_c0(gamma) = unit_v_c0 * gamma^(5/6)`.
    pub fn unit_v_c0(&self) -> Result<f64> {
        Ok(self.model(1.0, 0.0)?.undamped_sticking_velocity())
    }

    /// Effective pair modulus `E` \[Pa\] (model.md §1).
    pub fn effective_modulus(&self) -> Result<f64> {
        Ok(self.model(1.0, 0.0)?.pair.youngs)
    }

    /// Surface energy [J/m^2] giving undamped sticking velocity `v_c0` \[m/s\] at
    /// this modulus: `gamma = (v_c0 / unit_v_c0)^(6/5)` (model.md §6,
    /// `v_c0 = sqrt(2 W / m*) ∝ gamma^(5/6) E^(-1/3)`).
    ///
    /// ```
    /// use jkrdem::contact::{BreakRule, Particle, Partner};
    /// use jkrdem::study::fit::KnownProperties;
    /// let k = KnownProperties::new(Particle::new(5e-6, 2500.0, 7e10, 0.17).unwrap(), Partner::RigidWall, BreakRule::Marshall);
    /// let v = k.model(0.05, 0.0).unwrap().undamped_sticking_velocity();
    /// assert!((k.surface_energy(v).unwrap() - 0.05).abs() < 1e-14);
    /// ```
    pub fn surface_energy(&self, v_c0: f64) -> Result<f64> {
        Ok((v_c0 / self.unit_v_c0()?).powf(1.2))
    }

    /// The prefactor `C` [m/s per J^(5/6) m^(-5/3) Pa^(-1/3)] of
    /// `v_c0 = C gamma^(5/6) E^(-1/3)` (E effective); set by density, radius, partner
    /// and break rule only (3.279 rho^(-1/2) R^(-5/6) for a wall and `marshall`).
    pub fn prefactor(&self) -> Result<f64> {
        Ok(self.unit_v_c0()? * self.effective_modulus()?.cbrt())
    }

    /// The identifiable combination `K = gamma^(5/6) E^(-1/3) = v_c0 / C`
    /// [J^(5/6) m^(-5/3) Pa^(-1/3)] for undamped sticking velocity `v_c0` \[m/s\].
    pub fn combination(&self, v_c0: f64) -> Result<f64> {
        Ok(v_c0 / self.prefactor()?)
    }
}
