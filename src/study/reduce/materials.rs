//! The real parameter set of the binary scenes of a reduction study (the normal
//! impacts and the oblique impacts): the particle, the wall, the contact law and its
//! resistances, the laws and factors and the tolerances, and the models of a reduced set.

use super::{Common, ReduceStudy};
use crate::contact::reduction::{MaterialSet, ReductionLaw};
use crate::contact::{Particle, Partner, Resistance};
use crate::error::{check, InvalidParam, Result};
use crate::scene::impact::{ImpactModel, Integrator};
use crate::scene::oblique::ObliqueModel;
use crate::study::sections::{ContactSection, IntegratorSection};

/// The real properties and the settings both binary scenes share.
pub(super) struct Materials {
    /// The particle, real modulus.
    pub(super) particle: Particle,
    /// The wall (or particle) it hits, real modulus.
    pub(super) partner: Partner,
    /// The real contact law (surface energy, damping, break rule, resistances).
    pub(super) contact: ContactSection,
    /// The real resistances (`[contact.resistance]`, or its defaults).
    pub(super) resistance: Resistance,
    /// The impact integrator.
    pub(super) integ: Integrator,
    /// Laws to compare.
    pub(super) laws: Vec<ReductionLaw>,
    /// Factors, 1 first, decreasing.
    pub(super) lambdas: Vec<f64>,
    /// Largest acceptable error \[-\].
    pub(super) tolerance: f64,
    /// Largest acceptable overlap / radius \[-\].
    pub(super) overlap_limit: f64,
    /// The real parameter set the laws reduce.
    pub(super) real: MaterialSet,
}

impl ReduceStudy {
    /// The real set of the binary scenes; `scene` (`[impacts]`, `[oblique]`) names the
    /// section that needs the missing ones.
    pub(super) fn materials(&self, scene: &str) -> Result<Materials> {
        let missing = |f: &str| InvalidParam::new(f, "missing", format!("needed with {scene}"));
        let ps = self.particle.as_ref().ok_or_else(|| missing("particle"))?;
        let ws = self.partner.as_ref().ok_or_else(|| missing("partner"))?;
        let contact = self.contact.ok_or_else(|| missing("contact"))?;
        let model = crate::study::sections::impact_model(ps, ws, &contact, "reduce")?;
        let (particle, partner) = (model.particle, model.partner);
        let integ = IntegratorSection::build(self.integrator.as_ref())?;
        let sec = |e: InvalidParam| e.in_section("reduce");
        let Common { laws, lambdas, overlap_limit, .. } = self.common()?;
        let tolerance = check::positive("tolerance", self.reduce.tolerance.unwrap_or(0.01)).map_err(sec)?;
        let resistance = contact.resistance()?;
        let wall_youngs = match partner {
            Partner::Wall { youngs, .. } => Some(youngs),
            _ => None,
        };
        let real = MaterialSet {
            youngs: particle.youngs,
            wall_youngs,
            surface_energy: contact.surface_energy()?,
            friction: resistance.mu,
            rolling_angle: resistance.theta_crit,
            rolling_stiffness: 1.0,
        };
        Ok(Materials { particle, partner, contact, resistance, integ, laws, lambdas, tolerance, overlap_limit, real })
    }
}

impl Materials {
    /// The normal impact model of a (real or reduced) set.
    pub(super) fn model(&self, set: &MaterialSet) -> Result<ImpactModel> {
        let particle = Particle { youngs: set.youngs, ..self.particle };
        let partner = match (self.partner, set.wall_youngs) {
            (Partner::Wall { poisson, .. }, Some(e)) => Partner::Wall { youngs: e, poisson },
            (p, _) => p,
        };
        let damping = self.contact.damping()?;
        Ok(ImpactModel::new(particle, partner, set.surface_energy, damping, self.contact.break_rule)?)
    }

    /// The oblique impact model of a (real or reduced) set: the normal model with the
    /// real resistances scaled as the set scales the real one
    /// ([`MaterialSet::scale_like`]: `mu`, `theta_crit`, the rolling spring factor).
    pub(super) fn oblique_model(&self, set: &MaterialSet) -> Result<ObliqueModel> {
        let mut res = self.resistance;
        let mut gamma = self.real.surface_energy;
        set.scale_like(&self.real, &mut gamma, &mut res);
        crate::study::sections::oblique_model(&self.model(set)?, &res)
    }
}
