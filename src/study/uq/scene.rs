//! The seam between the uncertainty machinery and the models: a [`Scene`] maps named
//! parameter values and a seed to a vector of named observables. Implemented here:
//! [`ImpactScene`] (particle-wall / particle-particle impacts, `src/scene/impact.rs`)
//! and [`Ishigami`] (the analytic test function of Ishigami & Homma 1990).

use crate::contact::{BreakRule, Damping, Particle, Partner};
use crate::error::{Error, InvalidParam, Result};
use crate::numerics::hash::{derive, unit};
use crate::scene::impact::sticking::sticking_velocity;
use crate::scene::impact::{ImpactModel, Integrator};

/// Named parameter values (the full set a scene accepts).
#[derive(Debug, Clone, PartialEq)]
pub struct ParamValues {
    /// Names.
    pub names: Vec<String>,
    /// Values, one per name.
    pub values: Vec<f64>,
}

impl ParamValues {
    /// From `(name, value)` pairs.
    pub fn from_pairs(pairs: &[(&str, f64)]) -> Self {
        Self { names: pairs.iter().map(|p| p.0.to_string()).collect(), values: pairs.iter().map(|p| p.1).collect() }
    }

    /// The value of `name`, if present.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.names.iter().position(|n| n == name).map(|i| self.values[i])
    }

    /// The value of `name`, or an input error naming it.
    pub fn require(&self, name: &str) -> Result<f64> {
        self.get(name).ok_or_else(|| Error::Input(format!("scene parameter '{name}' missing")))
    }

    /// Set `name` (it must exist): `Err` with the allowed names otherwise.
    pub fn set(&mut self, name: &str, v: f64) -> Result<(), InvalidParam> {
        match self.names.iter().position(|n| n == name) {
            Some(i) => {
                self.values[i] = v;
                Ok(())
            }
            None => Err(InvalidParam::new("parameter.name", name, format!("one of {}", self.names.join(", ")))),
        }
    }
}

/// A model the uncertainty study can run: named parameters in, named observables out.
pub trait Scene: Sync {
    /// The scene kind as in the study file (`impact`, `ishigami`, `packing`).
    fn kind(&self) -> &'static str;
    /// A canonical text of every fixed setting (enters each run's store key, so a
    /// changed scene never reuses stale rows).
    fn fingerprint(&self) -> String;
    /// Every parameter the scene accepts, with its base value (used when not sampled).
    fn defaults(&self) -> ParamValues;
    /// The observables [`run`](Self::run) returns, in order.
    fn observable_names(&self) -> Vec<String>;
    /// The unit of each observable, in the order of
    /// [`observable_names`](Self::observable_names), for axis labels (`-`: none).
    fn observable_units(&self) -> Vec<&'static str> {
        vec!["-"; self.observable_names().len()]
    }
    /// Whether the result depends on the seed (then replicas measure seed-to-seed spread).
    fn stochastic(&self) -> bool;
    /// The deposition a run makes, for scenes that make one (its size is checked
    /// against the memory budget at plan time).
    fn packing_config(&self) -> Option<&crate::scene::packing::PackingConfig> {
        None
    }
    /// Run once with the full parameter set and a seed.
    fn run(&self, params: &ParamValues, seed: u64) -> Result<Vec<f64>>;
}

/// What an [`ImpactScene`] reports.
#[derive(Debug, Clone, PartialEq)]
pub enum ImpactObservable {
    /// The (damped) sticking velocity \[m/s\] from the engine's bisection.
    StickingVelocity,
    /// The undamped sticking velocity `v_c0` \[m/s\] (model.md §6, closed form).
    UndampedStickingVelocity,
    /// Restitution at an incident speed \[m/s\], with its name as written (`e_at_1.0`).
    Restitution(f64, String),
}

impl ImpactObservable {
    /// Parse `sticking_velocity`, `undamped_sticking_velocity` or `e_at_<speed>`.
    pub fn parse(s: &str) -> Result<Self, InvalidParam> {
        let allowed = "sticking_velocity, undamped_sticking_velocity or e_at_<speed in m/s>";
        match s {
            "sticking_velocity" => Ok(Self::StickingVelocity),
            "undamped_sticking_velocity" => Ok(Self::UndampedStickingVelocity),
            _ => match s.strip_prefix("e_at_").and_then(|v| v.parse::<f64>().ok()) {
                Some(v) if v.is_finite() && v > 0.0 => Ok(Self::Restitution(v, s.to_string())),
                _ => Err(InvalidParam::new("scene.observables", s, allowed)),
            },
        }
    }

    /// Its unit: m/s for the sticking velocities, none (`-`) for a restitution.
    pub fn unit(&self) -> &'static str {
        match self {
            Self::StickingVelocity | Self::UndampedStickingVelocity => "m/s",
            Self::Restitution(..) => "-",
        }
    }

    /// The name (as parsed).
    pub fn name(&self) -> String {
        match self {
            Self::StickingVelocity => "sticking_velocity".into(),
            Self::UndampedStickingVelocity => "undamped_sticking_velocity".into(),
            Self::Restitution(_, name) => name.clone(),
        }
    }
}

/// Impacts of one particle on its partner. Parameters (SI units): `surface_energy`
/// (J/m^2), `damping` (alpha), `youngs` (Pa), `poisson`, `radius` (m), `density`
/// (kg/m^3), and for an elastic wall `wall_youngs` (Pa).
#[derive(Debug, Clone)]
pub struct ImpactScene {
    /// Base particle.
    pub particle: Particle,
    /// Partner.
    pub partner: Partner,
    /// Base surface energy [J/m^2].
    pub surface_energy: f64,
    /// Base damping coefficient alpha.
    pub alpha: f64,
    /// Break rule.
    pub rule: BreakRule,
    /// Integrator.
    pub integrator: Integrator,
    /// Relative tolerance of the sticking-velocity search.
    pub rel_tol: f64,
    /// Observables.
    pub observables: Vec<ImpactObservable>,
}

/// The parameters an [`ImpactScene`] accepts.
pub const IMPACT_PARAMETERS: [&str; 6] = ["surface_energy", "damping", "youngs", "poisson", "radius", "density"];

impl Scene for ImpactScene {
    fn kind(&self) -> &'static str {
        "impact"
    }

    fn fingerprint(&self) -> String {
        let obs: Vec<String> = self.observables.iter().map(|o| o.name()).collect();
        format!(
            "impact;partner={};rule={};step={};max_steps={};rel_tol={};obs={}",
            match self.partner {
                Partner::RigidWall => "rigid_wall".to_string(),
                Partner::Particle => "particle".to_string(),
                Partner::Wall { youngs, poisson } => format!("wall(youngs={youngs},poisson={poisson})"),
            },
            self.rule.name(),
            self.integrator.step,
            self.integrator.max_steps,
            self.rel_tol,
            obs.join(",")
        )
    }

    fn defaults(&self) -> ParamValues {
        let p = &self.particle;
        let mut v = ParamValues::from_pairs(&[
            ("surface_energy", self.surface_energy),
            ("damping", self.alpha),
            ("youngs", p.youngs),
            ("poisson", p.poisson),
            ("radius", p.radius),
            ("density", p.density),
        ]);
        if let Partner::Wall { youngs, .. } = self.partner {
            v.names.push("wall_youngs".into());
            v.values.push(youngs);
        }
        v
    }

    fn observable_names(&self) -> Vec<String> {
        self.observables.iter().map(|o| o.name()).collect()
    }

    fn observable_units(&self) -> Vec<&'static str> {
        self.observables.iter().map(|o| o.unit()).collect()
    }

    fn stochastic(&self) -> bool {
        false
    }

    fn run(&self, q: &ParamValues, _seed: u64) -> Result<Vec<f64>> {
        let particle =
            Particle::new(q.require("radius")?, q.require("density")?, q.require("youngs")?, q.require("poisson")?)?;
        let partner = match self.partner {
            Partner::Wall { poisson, .. } => Partner::wall(q.require("wall_youngs")?, poisson)?,
            other => other,
        };
        let model = ImpactModel::new(
            particle,
            partner,
            q.require("surface_energy")?,
            Damping::Alpha(q.require("damping")?),
            self.rule,
        )?;
        self.observables
            .iter()
            .map(|o| match o {
                ImpactObservable::StickingVelocity => sticking_velocity(&model, &self.integrator, self.rel_tol),
                ImpactObservable::UndampedStickingVelocity => Ok(model.undamped_sticking_velocity()),
                ImpactObservable::Restitution(v, _) => Ok(model.impact(*v, &self.integrator)?.e),
            })
            .collect()
    }
}

/// The Ishigami function `f = sin x1 + a sin^2 x2 + b x3^4 sin x1` (Ishigami & Homma
/// 1990), plus optional Gaussian noise of standard deviation `noise` drawn from the seed
/// (to exercise the replica split). With `x_i ~ U(-pi, pi)`, `a = 7`, `b = 0.1`:
/// `S1 = 0.3139`, `S2 = 0.4424`, `S3 = 0`, `ST1 = 0.5576`, `ST2 = 0.4424`, `ST3 = 0.2437`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ishigami {
    /// Coefficient `a` (7).
    pub a: f64,
    /// Coefficient `b` (0.1).
    pub b: f64,
    /// Noise standard deviation (0: deterministic).
    pub noise: f64,
}

impl Default for Ishigami {
    fn default() -> Self {
        Self { a: 7.0, b: 0.1, noise: 0.0 }
    }
}

impl Ishigami {
    /// Analytic first-order and total Sobol' indices for `x_i ~ U(-pi, pi)` (Sobol' &
    /// Levitan 1999): `V1 = (1 + b pi^4 / 5)^2 / 2`, `V2 = a^2 / 8`,
    /// `V13 = b^2 pi^8 (1/18 - 1/50)`, `V = V1 + V2 + V13`; `S3 = 0`, `ST1 = (V1 + V13)/V`,
    /// `ST2 = S2`, `ST3 = V13 / V`. Returns `([S1, S2, S3], [ST1, ST2, ST3])`.
    pub fn analytic_indices(&self) -> ([f64; 3], [f64; 3]) {
        let pi4 = std::f64::consts::PI.powi(4);
        let v1 = 0.5 * (1.0 + self.b * pi4 / 5.0).powi(2);
        let v2 = self.a * self.a / 8.0;
        let v13 = self.b * self.b * pi4 * pi4 * (1.0 / 18.0 - 1.0 / 50.0);
        let v = v1 + v2 + v13;
        ([v1 / v, v2 / v, 0.0], [(v1 + v13) / v, v2 / v, v13 / v])
    }
}

impl Scene for Ishigami {
    fn kind(&self) -> &'static str {
        "ishigami"
    }

    fn fingerprint(&self) -> String {
        format!("ishigami;a={};b={};noise={}", self.a, self.b, self.noise)
    }

    fn defaults(&self) -> ParamValues {
        ParamValues::from_pairs(&[("x1", 0.0), ("x2", 0.0), ("x3", 0.0)])
    }

    fn observable_names(&self) -> Vec<String> {
        vec!["f".into()]
    }

    fn stochastic(&self) -> bool {
        self.noise > 0.0
    }

    fn run(&self, q: &ParamValues, seed: u64) -> Result<Vec<f64>> {
        let (x1, x2, x3) = (q.require("x1")?, q.require("x2")?, q.require("x3")?);
        let mut f = x1.sin() + self.a * x2.sin().powi(2) + self.b * x3.powi(4) * x1.sin();
        if self.noise > 0.0 {
            f += self.noise * crate::numerics::dist::phi_inv(unit(derive(seed, &[0])));
        }
        Ok(vec![f])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ishigami_analytic_values() {
        let (s, st) = Ishigami::default().analytic_indices();
        for (a, b) in s.iter().zip([0.3139, 0.4424, 0.0]) {
            assert!((a - b).abs() < 1e-4, "{a} vs {b}");
        }
        for (a, b) in st.iter().zip([0.5576, 0.4424, 0.2437]) {
            assert!((a - b).abs() < 1e-4, "{a} vs {b}");
        }
    }

    #[test]
    fn impact_scene_reproduces_the_closed_form() {
        let p = Particle::new(5e-6, 2500.0, 7e10, 0.17).unwrap();
        let s = ImpactScene {
            particle: p,
            partner: Partner::RigidWall,
            surface_energy: 0.05,
            alpha: 0.0,
            rule: BreakRule::Marshall,
            integrator: Integrator::default(),
            rel_tol: 1e-7,
            observables: vec![ImpactObservable::UndampedStickingVelocity, ImpactObservable::StickingVelocity],
        };
        let v = s.run(&s.defaults(), 0).unwrap();
        let e_star = 7e10 / (1.0 - 0.17f64 * 0.17);
        let closed = 3.279 * 0.05f64.powf(5.0 / 6.0) / 2500f64.sqrt() / 5e-6f64.powf(5.0 / 6.0) / e_star.cbrt();
        assert!((v[0] / closed - 1.0).abs() < 1e-3, "{} vs {closed}", v[0]);
        assert!((v[1] / v[0] - 1.0).abs() < 1e-5);
        assert!(ImpactObservable::parse("e_at_x").is_err());
        assert_eq!(ImpactObservable::parse("e_at_2.5").unwrap(), ImpactObservable::Restitution(2.5, "e_at_2.5".into()));
    }
}
