//! From the identifiable pair `(alpha, v_c0)` to a DEM parameter set at the modulus
//! the user chooses (model.md §5, §6).
//!
//! - surface energy at the chosen modulus: `gamma = (v_c0 / v_c0(gamma = 1))^(6/5)`
//!   ([`KnownProperties::surface_energy`]), `sd(gamma) / gamma = (6/5) sd(ln v_c0)`;
//! - with the real modulus known, `lambda = E_r / E` applied to every modulus of the
//!   pair (particle and elastic wall), the real surface energy, and the §5 identities
//!   `gamma_r = gamma lambda^(2/5)`, `mu_r = mu lambda^(-2/5)`,
//!   `theta_crit,r = theta_crit lambda^(-2/5)`, twisting limit `x lambda^(-1/5)`,
//!   time-step gain `lambda^(-2/5)`.

use super::known::KnownProperties;
use crate::error::Result;
use serde::Serialize;

/// The real (unreduced) properties and the reduction factor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Reduction {
    /// Real particle and wall moduli.
    pub real: KnownProperties,
    /// `lambda = E_r / E` in (0, 1] (1: no reduction).
    pub lambda: f64,
}

/// Real and reduced particle-scale resistances (model.md §3, §5), if given.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Resistances {
    /// Sliding friction coefficient `mu` \[-\].
    pub friction: Option<f64>,
    /// Critical rolling angle `theta_crit` \[rad\].
    pub rolling: Option<f64>,
}

/// The DEM parameter set derived from a fit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DerivedSet {
    /// Damping coefficient \[-\] (the same at every modulus).
    pub alpha: f64,
    /// Undamped sticking velocity \[m/s\] (the same at every modulus).
    pub v_c0: f64,
    /// Particle Young's modulus of the chosen set \[Pa\].
    pub youngs: f64,
    /// Effective pair modulus of the chosen set \[Pa\].
    pub effective_modulus: f64,
    /// Surface energy of the chosen set [J/m^2].
    pub surface_energy: f64,
    /// Its standard deviation [J/m^2].
    pub surface_energy_sd: f64,
    /// `C` of `v_c0 = C gamma^(5/6) E^(-1/3)` [m/s per J^(5/6) m^(-5/3) Pa^(-1/3)].
    pub prefactor: f64,
    /// `K = gamma^(5/6) E^(-1/3)` [J^(5/6) m^(-5/3) Pa^(-1/3)], E effective.
    pub combination: f64,
    /// Its standard deviation.
    pub combination_sd: f64,
    /// Reduction factor `lambda = E_r / E` (null without a real modulus).
    pub lambda: Option<f64>,
    /// Real effective modulus \[Pa\].
    pub real_effective_modulus: Option<f64>,
    /// Real surface energy [J/m^2] (from `v_c0` at the real modulus).
    pub real_surface_energy: Option<f64>,
    /// `gamma_real lambda^(2/5)` [J/m^2]: model.md §5, equal to `surface_energy`.
    pub surface_energy_by_scaling: Option<f64>,
    /// Real friction coefficient and rolling angle as given.
    pub real_resistances: Resistances,
    /// Reduced `mu_r = mu lambda^(-2/5)`, `theta_crit,r = theta_crit lambda^(-2/5)`.
    pub reduced_resistances: Resistances,
    /// Factor on the twisting limit, `lambda^(-1/5)`.
    pub twisting_limit_factor: Option<f64>,
    /// Time-step gain `lambda^(-2/5)`.
    pub time_step_gain: Option<f64>,
}

/// Derive the parameter set for `known` (chosen modulus) from `alpha`, `v_c0` \[m/s\]
/// and `sd(ln v_c0)`.
pub fn derive(
    known: &KnownProperties,
    reduction: Option<&Reduction>,
    res: Resistances,
    alpha: f64,
    v_c0: f64,
    sd_ln_v_c0: f64,
) -> Result<DerivedSet> {
    let gamma = known.surface_energy(v_c0)?;
    let k = known.combination(v_c0)?;
    let mut d = DerivedSet {
        alpha,
        v_c0,
        youngs: known.particle.youngs,
        effective_modulus: known.effective_modulus()?,
        surface_energy: gamma,
        surface_energy_sd: 1.2 * gamma * sd_ln_v_c0,
        prefactor: known.prefactor()?,
        combination: k,
        combination_sd: k * sd_ln_v_c0,
        lambda: None,
        real_effective_modulus: None,
        real_surface_energy: None,
        surface_energy_by_scaling: None,
        real_resistances: res,
        reduced_resistances: Resistances::default(),
        twisting_limit_factor: None,
        time_step_gain: None,
    };
    if let Some(r) = reduction {
        let l = r.lambda;
        let g_real = r.real.surface_energy(v_c0)?;
        d.lambda = Some(l);
        d.real_effective_modulus = Some(r.real.effective_modulus()?);
        d.real_surface_energy = Some(g_real);
        d.surface_energy_by_scaling = Some(g_real * l.powf(0.4));
        d.reduced_resistances = Resistances {
            friction: res.friction.map(|m| m * l.powf(-0.4)),
            rolling: res.rolling.map(|t| t * l.powf(-0.4)),
        };
        d.twisting_limit_factor = Some(l.powf(-0.2));
        d.time_step_gain = Some(l.powf(-0.4));
    }
    Ok(d)
}
