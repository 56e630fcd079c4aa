//! The contact laws the engine builds from its settings: particle-particle laws of
//! two radii and particle-wall laws of one radius (the particles share the material
//! of [`EngineConfig::particle`], their radii may differ).

use super::EngineConfig;
use crate::contact::{ContactLaw, Pair, Particle};
use crate::error::{check, InvalidParam};

/// The material of the settings with radius `r` \[m\].
pub(super) fn particle(cfg: &EngineConfig, r: f64) -> Particle {
    Particle { radius: r, ..cfg.particle }
}

/// The particle-particle law of radii `ri`, `rj` \[m\] (reduced moment of inertia); the
/// settings' surface energies are checked once, by [`check`].
pub(super) fn law_pp(cfg: &EngineConfig, ri: f64, rj: f64) -> ContactLaw {
    let (pi, pj) = (particle(cfg, ri), particle(cfg, rj));
    let pair = Pair::particles_checked(&pi, &pj, cfg.surface_energy);
    let inertia = 1.0 / (1.0 / pi.inertia() + 1.0 / pj.inertia());
    ContactLaw::new(&pair, inertia, cfg.alpha, cfg.rule, &cfg.resistance)
}

/// The particle-wall law of radius `ri` \[m\] (the wall resistances where set).
pub(super) fn law_pw(cfg: &EngineConfig, ri: f64) -> ContactLaw {
    let p = particle(cfg, ri);
    let pair = Pair::new_checked(&p, &cfg.wall, cfg.wall_surface_energy);
    let res = cfg.wall_resistance.unwrap_or(cfg.resistance);
    ContactLaw::new(&pair, p.inertia(), cfg.alpha, cfg.rule, &res)
}

/// Check what the laws of `cfg` take as given, once per engine: the particle-particle
/// and the particle-wall surface energies, finite and `>= 0` (the errors of
/// [`Pair::particles`] and [`Pair::new`]).
pub(super) fn check(cfg: &EngineConfig) -> Result<(), InvalidParam> {
    check::non_negative("surface_energy", cfg.surface_energy)?;
    check::non_negative("surface_energy", cfg.wall_surface_energy)?;
    Ok(())
}
