//! The packing scene of an uncertainty study: one deposition (`src/scene/packing/`)
//! per run, with the sampled parameters copied into a base [`PackingSpec`] and the
//! run's seed as the deposition seed.

use super::scene::{ParamValues, Scene};
use crate::contact::Damping;
use crate::error::{Error, Result};
use crate::scene::packing::{deposit, output::summarize, PackingSpec};

/// `[scene] kind = "packing"`: the rest of `[scene]` is a packing study's sections
/// (`particle`, `contact`, `wall`, `deposition`, `run`, `structure`), the base value of
/// every parameter.
#[derive(Debug, Clone)]
pub struct PackingScene {
    /// The base deposition (its seed is replaced by each run's).
    pub base: PackingSpec,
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
    "wall_youngs",       // wall.youngs [Pa] (only with an elastic wall)
];

/// Observables of a packing run.
pub const PACKING_OBSERVABLES: [&str; 6] = [
    "packing_fraction",
    "coordination_number",
    "packing_fraction_voronoi",
    "coordination_number_no_rattlers",
    "rattler_fraction",
    "settled",
];

impl PackingScene {
    /// From the `[scene]` table (without a `name`, the base is named `uq_sample`).
    pub fn from_table(table: &toml::Table) -> Result<Self> {
        let mut t = table.clone();
        t.entry("name").or_insert_with(|| toml::Value::String("uq_sample".into()));
        let base: PackingSpec = toml::Value::Table(t)
            .try_into()
            .map_err(|e: toml::de::Error| Error::Input(format!("[scene]: {}", e.message().replace('\n', " "))))?;
        base.validate().map_err(|e| e.in_section("scene"))?;
        base.contact.damping.alpha().map_err(|e| e.in_section("scene.contact"))?;
        Ok(Self { base })
    }

    /// The base spec with `q` copied in and `seed` as the deposition seed.
    pub fn spec(&self, q: &ParamValues, seed: u64) -> Result<PackingSpec> {
        let mut s = self.base.clone();
        for (name, &v) in q.names.iter().zip(&q.values) {
            match name.as_str() {
                "surface_energy" => s.contact.surface_energy = v,
                "damping" => s.contact.damping = Damping::Alpha(v),
                "youngs" => s.particle.youngs = v,
                "poisson" => s.particle.poisson = v,
                "radius" => s.particle.radius = v,
                "density" => s.particle.density = v,
                "size_spread" => s.particle.size_spread = v,
                "friction" => s.contact.resistance.mu = v,
                "rolling_angle" => s.contact.resistance.theta_crit = v,
                "rolling_stiffness" => s.contact.resistance.rolling_stiffness_factor = v,
                "velocity" => s.deposition.velocity = v,
                "wall_youngs" if s.wall.youngs.is_some() => s.wall.youngs = Some(v),
                other => {
                    return Err(Error::Input(format!(
                        "packing scene: unknown parameter '{other}' (allowed: {})",
                        PACKING_PARAMETERS.join(", ")
                    )))
                }
            }
        }
        s.deposition.seed = seed;
        s.validate()?;
        Ok(s)
    }
}

impl Scene for PackingScene {
    fn kind(&self) -> &'static str {
        "packing"
    }

    fn fingerprint(&self) -> String {
        let mut b = self.base.clone();
        b.deposition.seed = 0;
        format!("packing;{}", serde_json::to_string(&b).unwrap_or_default())
    }

    fn defaults(&self) -> ParamValues {
        let b = &self.base;
        let alpha = b.contact.damping.alpha().unwrap_or(0.0);
        let mut v = ParamValues::from_pairs(&[
            ("surface_energy", b.contact.surface_energy),
            ("damping", alpha),
            ("youngs", b.particle.youngs),
            ("poisson", b.particle.poisson),
            ("radius", b.particle.radius),
            ("density", b.particle.density),
            ("size_spread", b.particle.size_spread),
            ("friction", b.contact.resistance.mu),
            ("rolling_angle", b.contact.resistance.theta_crit),
            ("rolling_stiffness", b.contact.resistance.rolling_stiffness_factor),
            ("velocity", b.deposition.velocity),
        ]);
        if let Some(e) = b.wall.youngs {
            v.names.push("wall_youngs".into());
            v.values.push(e);
        }
        v
    }

    fn observable_names(&self) -> Vec<String> {
        PACKING_OBSERVABLES.iter().map(|s| s.to_string()).collect()
    }

    fn stochastic(&self) -> bool {
        true
    }

    fn run(&self, q: &ParamValues, seed: u64) -> Result<Vec<f64>> {
        let s = self.spec(q, seed)?;
        let dep = deposit(&s, false)?;
        let sum = summarize(&s, &dep)?;
        Ok(vec![
            sum.packing_fraction,
            sum.coordination_number,
            sum.packing_fraction_voronoi,
            sum.coordination_number_no_rattlers,
            sum.rattler_fraction,
            sum.settled as u8 as f64,
        ])
    }
}
