//! Study-file sections shared by several kinds of study, and their checked
//! conversion into model parameters. Field errors name the section: `particle.radius`.

use crate::contact::{BreakRule, Damping, Particle, Partner};
use crate::error::{InvalidParam, Result};
use crate::scene::impact::{ImpactModel, Integrator};
use serde::{Deserialize, Serialize};

/// `[particle]`: the particle's size and material (SI units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParticleSpec {
    /// Radius \[m\].
    pub radius: f64,
    /// Density [kg/m^3].
    pub density: f64,
    /// Young's modulus \[Pa\].
    pub youngs: f64,
    /// Poisson ratio \[-\], in (-1, 0.5).
    pub poisson: f64,
}

impl ParticleSpec {
    /// The checked particle.
    pub fn build(&self) -> Result<Particle, InvalidParam> {
        Particle::new(self.radius, self.density, self.youngs, self.poisson).map_err(|e| e.in_section("particle"))
    }
}

/// `[partner]`: what the particle hits.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PartnerSpec {
    /// `rigid_wall`, `wall` (needs `youngs`, `poisson`) or `particle` (an identical particle, head-on).
    pub kind: PartnerKind,
    /// Wall Young's modulus \[Pa\] (kind `wall`).
    pub youngs: Option<f64>,
    /// Wall Poisson ratio \[-\] (kind `wall`).
    pub poisson: Option<f64>,
}

/// The kinds of impact partner.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PartnerKind {
    /// A wall that does not deform.
    RigidWall,
    /// An elastic wall.
    Wall,
    /// An identical particle.
    Particle,
}

impl PartnerSpec {
    /// The checked partner.
    pub fn build(&self) -> Result<Partner, InvalidParam> {
        let sec = |e: InvalidParam| e.in_section("partner");
        match self.kind {
            PartnerKind::RigidWall | PartnerKind::Particle => {
                if let Some(v) = self.youngs.or(self.poisson) {
                    return Err(InvalidParam::new("partner.youngs/poisson", v, "only with kind = \"wall\""));
                }
                Ok(if self.kind == PartnerKind::Particle { Partner::Particle } else { Partner::RigidWall })
            }
            PartnerKind::Wall => {
                let e = self.youngs.ok_or_else(|| InvalidParam::new("partner.youngs", "missing", "finite and > 0"))?;
                let nu = self.poisson.ok_or_else(|| InvalidParam::new("partner.poisson", "missing", "in (-1, 0.5)"))?;
                Partner::wall(e, nu).map_err(|e| {
                    let f = e.field.trim_start_matches("wall_").to_string();
                    sec(InvalidParam { field: f, ..e })
                })
            }
        }
    }
}

/// `[contact]`: the normal contact law.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactSpec {
    /// Surface energy `gamma` of the pair [J/m^2] (work of adhesion `2 gamma`), > 0.
    pub surface_energy: f64,
    /// Damping coefficient `alpha >= 0` (give this or `restitution`).
    pub damping: Option<f64>,
    /// Target Hertzian restitution in (0, 1] (give this or `damping`).
    pub restitution: Option<f64>,
    /// `marshall` (default) or `lammps`.
    #[serde(default)]
    pub break_rule: BreakRule,
}

impl ContactSpec {
    /// The damping specification (exactly one of `damping`, `restitution`).
    pub fn damping(&self) -> Result<Damping, InvalidParam> {
        match (self.damping, self.restitution) {
            (Some(a), None) => Ok(Damping::Alpha(a)),
            (None, Some(e)) => Ok(Damping::Restitution(e)),
            (Some(a), Some(_)) => {
                Err(InvalidParam::new("contact.damping", a, "either damping or restitution, not both"))
            }
            (None, None) => Err(InvalidParam::new(
                "contact.damping",
                "missing",
                "give damping (alpha >= 0) or restitution (in (0, 1])",
            )),
        }
    }
}

/// `[integrator]`: the impact integrator (optional section).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IntegratorSpec {
    /// Step parameter `h` in (0, 1] (default 0.2, see [`Integrator`]).
    pub step: f64,
}

impl IntegratorSpec {
    /// The checked integrator.
    pub fn build(spec: Option<&Self>) -> Result<Integrator, InvalidParam> {
        match spec {
            None => Ok(Integrator::default()),
            Some(s) => Integrator::with_step(s.step).map_err(|e| e.in_section("integrator")),
        }
    }
}

/// The impact model from the three sections.
pub fn impact_model(p: &ParticleSpec, w: &PartnerSpec, c: &ContactSpec) -> Result<ImpactModel> {
    let particle = p.build()?;
    let partner = w.build()?;
    let damping = c.damping()?;
    Ok(ImpactModel::new(particle, partner, c.surface_energy, damping, c.break_rule)
        .map_err(|e| e.in_section("contact"))?)
}
