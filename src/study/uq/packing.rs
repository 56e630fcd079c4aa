//! The packing scene of an uncertainty study: one deposition (`src/scene/packing/`)
//! per run, with the sampled parameters copied into a base [`PackingConfig`] and the
//! run's seed as the deposition seed.

use super::scene::{ParamValues, Scene};
use crate::contact::Damping;
use crate::contact::Partner;
use crate::error::{Error, Result};
use crate::observe::Silent;
use crate::scene::packing::{deposit, summarize, CheckedPacking, PackingConfig};

/// `[scene] kind = "packing"`: the deposition of the study's `[particle]`, `[partner]`,
/// `[contact]`, `[deposition]`, `[run]`, `[structure]` sections, the base value of every
/// parameter.
#[derive(Debug, Clone)]
pub struct PackingScene {
    /// The base deposition, checked when planned (its seed is replaced by each run's).
    pub base: CheckedPacking,
    fingerprint: String,
}

/// Parameters a packing run accepts (and the field each sets).
pub const PACKING_PARAMETERS: [&str; 12] = [
    "surface_energy",    // contact.surface_energy [J/m^2]
    "damping",           // contact.damping = alpha [-]
    "youngs",            // particle.youngs [Pa]
    "poisson",           // particle.poisson [-]
    "radius",            // particle.radius [m]
    "density",           // particle.density [kg/m^3]
    "size_spread",       // particle.size_spread [-]
    "friction",          // contact.resistance.mu [-]
    "rolling_angle",     // contact.resistance.theta_crit [rad]
    "rolling_stiffness", // contact.resistance.rolling_stiffness_factor c_R [-]
    "velocity",          // deposition.velocity U0 [m/s]
    "wall_youngs",       // partner.youngs [Pa] (only with an elastic wall)
];

/// Observables of a packing run.
pub const PACKING_OBSERVABLES: [&str; 7] = [
    "packing_fraction",
    "coordination_number",
    "packing_fraction_voronoi",
    "coordination_number_no_rattlers",
    "rattler_fraction",
    "settled",
    "particle_steps", // the work of the run (the budget of an adaptive stop)
];

impl PackingScene {
    /// The scene of a checked deposition.
    pub fn new(base: CheckedPacking) -> Result<Self> {
        base.damping.alpha().map_err(|e| e.in_section("contact"))?;
        let mut b = base.config().clone();
        b.deposition.seed = 0;
        let text = serde_json::to_string(&b).map_err(|e| Error::Report(format!("packing scene fingerprint: {e}")))?;
        Ok(Self { base, fingerprint: format!("packing;{text}") })
    }

    /// The base spec with `q` copied in and `seed` as the deposition seed, checked (once:
    /// the deposition takes it as it is).
    pub fn spec(&self, q: &ParamValues, seed: u64) -> Result<CheckedPacking> {
        let mut s = self.base.config().clone();
        for (name, &v) in q.names.iter().zip(&q.values) {
            match name.as_str() {
                "surface_energy" => s.surface_energy = v,
                "damping" => s.damping = Damping::Alpha(v),
                "youngs" => s.particle.youngs = v,
                "poisson" => s.particle.poisson = v,
                "radius" => s.particle.radius = v,
                "density" => s.particle.density = v,
                "size_spread" => s.size_spread = v,
                "friction" => s.resistance.mu = v,
                "rolling_angle" => s.resistance.theta_crit = v,
                "rolling_stiffness" => s.resistance.rolling_stiffness_factor = v,
                "velocity" => s.deposition.velocity = v,
                "wall_youngs" if matches!(s.wall, Partner::Wall { .. }) => {
                    if let Partner::Wall { poisson, .. } = s.wall {
                        s.wall = Partner::Wall { youngs: v, poisson };
                    }
                }
                other => {
                    return Err(Error::Input(format!(
                        "packing scene: unknown parameter '{other}' (allowed: {})",
                        PACKING_PARAMETERS.join(", ")
                    )))
                }
            }
        }
        s.deposition.seed = seed;
        Ok(s.check()?)
    }
}

impl Scene for PackingScene {
    fn kind(&self) -> &'static str {
        "packing"
    }

    fn fingerprint(&self) -> String {
        self.fingerprint.clone()
    }

    fn defaults(&self) -> ParamValues {
        let b = &self.base;
        // Checked in `new`.
        let alpha = b.damping.alpha().unwrap_or(0.0);
        let mut v = ParamValues::from_pairs(&[
            ("surface_energy", b.surface_energy),
            ("damping", alpha),
            ("youngs", b.particle.youngs),
            ("poisson", b.particle.poisson),
            ("radius", b.particle.radius),
            ("density", b.particle.density),
            ("size_spread", b.size_spread),
            ("friction", b.resistance.mu),
            ("rolling_angle", b.resistance.theta_crit),
            ("rolling_stiffness", b.resistance.rolling_stiffness_factor),
            ("velocity", b.deposition.velocity),
        ]);
        if let Partner::Wall { youngs: e, .. } = b.wall {
            v.names.push("wall_youngs".into());
            v.values.push(e);
        }
        v
    }

    fn observable_names(&self) -> Vec<String> {
        PACKING_OBSERVABLES.iter().map(|s| s.to_string()).collect()
    }

    fn observable_units(&self) -> Vec<&'static str> {
        // Fractions and contact numbers are plain numbers; `settled` is 1 or 0.
        PACKING_OBSERVABLES
            .iter()
            .map(|s| match *s {
                "settled" => "1 = yes",
                "particle_steps" => "particle-steps",
                _ => "-",
            })
            .collect()
    }

    fn stochastic(&self) -> bool {
        true
    }

    fn packing_config(&self) -> Option<&PackingConfig> {
        Some(self.base.config())
    }

    fn run(&self, q: &ParamValues, seed: u64) -> Result<Vec<f64>> {
        let s = self.spec(q, seed)?;
        let dep = deposit(&s, &Silent)?;
        let sum = summarize(&s, &dep)?;
        let st = &sum.structure;
        Ok(vec![
            st.packing_fraction,
            st.coordination_number,
            st.packing_fraction_voronoi,
            st.coordination_number_no_rattlers,
            st.rattler_fraction,
            sum.settled as u8 as f64,
            sum.particle_steps as f64,
        ])
    }
}
