//! The contact laws the engine builds from its settings: particle-particle laws of
//! two radii and particle-wall laws of one radius (the particles share the material
//! of [`EngineConfig::particle`], their radii may differ).

use super::EngineConfig;
use crate::contact::{ContactLaw, Pair, Particle};
use crate::error::InvalidParam;

/// The material of the settings with radius `r` \[m\].
pub(super) fn particle(cfg: &EngineConfig, r: f64) -> Particle {
    Particle { radius: r, ..cfg.particle }
}

/// Moment of inertia of a solid sphere \[kg m^2\].
pub(super) fn inertia_of(p: &Particle) -> f64 {
    0.4 * p.mass() * p.radius * p.radius
}

/// The particle-particle law of radii `ri`, `rj` \[m\] (reduced moment of inertia).
pub(super) fn law_pp(cfg: &EngineConfig, ri: f64, rj: f64) -> Result<ContactLaw, InvalidParam> {
    let (pi, pj) = (particle(cfg, ri), particle(cfg, rj));
    let pair = Pair::particles(&pi, &pj, cfg.surface_energy)?;
    let inertia = 1.0 / (1.0 / inertia_of(&pi) + 1.0 / inertia_of(&pj));
    Ok(ContactLaw::new(&pair, inertia, cfg.alpha, cfg.rule, &cfg.resistance))
}

/// The particle-wall law of radius `ri` \[m\] (the wall resistances where set).
pub(super) fn law_pw(cfg: &EngineConfig, ri: f64) -> Result<ContactLaw, InvalidParam> {
    let p = particle(cfg, ri);
    let pair = Pair::new(&p, &cfg.wall, cfg.wall_surface_energy)?;
    let res = cfg.wall_resistance.unwrap_or(cfg.resistance);
    Ok(ContactLaw::new(&pair, inertia_of(&p), cfg.alpha, cfg.rule, &res))
}
