//! The reduction-law hook: a map applied to the full parameter set of every run before
//! its scene runs (the sampled, physical values are what the store records). The laws
//! are those of [`crate::contact::reduction`] (`none`, `sticking`, `fast`, `linear`,
//! model.md §5); this module maps a scene's named parameters onto them.

use super::scene::ParamValues;
use crate::contact::reduction::{MaterialSet, Reduction as Law, ReductionLaw};
use crate::error::{InvalidParam, Result};

/// A reduction applied to parameter values.
pub trait Reduction: Sync + std::fmt::Debug {
    /// A canonical text of the law and its settings (enters the store key).
    fn fingerprint(&self) -> String;
    /// Map the physical parameter set to the one the scene runs with.
    fn apply(&self, params: &mut ParamValues) -> Result<()>;
}

/// No reduction (no `[reduction]` section): the scene runs the sampled values.
#[derive(Debug, Clone, Copy, Default)]
pub struct Identity;

impl Reduction for Identity {
    fn fingerprint(&self) -> String {
        "identity".into()
    }

    fn apply(&self, _params: &mut ParamValues) -> Result<()> {
        Ok(())
    }
}

/// A reduction law with its `lambda = E_r / E` ([`crate::contact::reduction::Reduction`]),
/// acting on the scene parameters `youngs`, `surface_energy` (required) and
/// `wall_youngs`, `friction`, `rolling_angle`, `rolling_stiffness` (where the scene has them).
#[derive(Debug, Clone, Copy)]
pub struct LawReduction(pub Law);

impl LawReduction {
    /// A checked reduction from `[reduction] law = "...", lambda = ...`.
    pub fn new(law: &str, lambda: f64) -> Result<Self, InvalidParam> {
        let law: ReductionLaw = law
            .parse()
            .map_err(|_| InvalidParam::new("reduction.law", law, "none, sticking, fast, fast_limits or linear"))?;
        Ok(Self(Law::new(law, lambda).map_err(|e| e.in_section("reduction"))?))
    }
}

impl Reduction for LawReduction {
    fn fingerprint(&self) -> String {
        format!("{};lambda={}", self.0.law.name(), self.0.lambda)
    }

    fn apply(&self, p: &mut ParamValues) -> Result<()> {
        let real = MaterialSet {
            youngs: p.require("youngs")?,
            wall_youngs: p.get("wall_youngs"),
            surface_energy: p.require("surface_energy")?,
            friction: p.get("friction").unwrap_or(0.0),
            rolling_angle: p.get("rolling_angle").unwrap_or(0.0),
            rolling_stiffness: p.get("rolling_stiffness").unwrap_or(1.0),
        };
        let r = self.0.apply(&real).set;
        p.set("youngs", r.youngs)?;
        p.set("surface_energy", r.surface_energy)?;
        for (name, v) in [
            ("wall_youngs", r.wall_youngs),
            ("friction", Some(r.friction)),
            ("rolling_angle", Some(r.rolling_angle)),
            ("rolling_stiffness", Some(r.rolling_stiffness)),
        ] {
            if let (Some(v), true) = (v, p.get(name).is_some()) {
                p.set(name, v)?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_law_scales_every_parameter_present() {
        let mut p = ParamValues::from_pairs(&[
            ("youngs", 7e10),
            ("wall_youngs", 2e11),
            ("surface_energy", 0.05),
            ("friction", 0.3),
            ("radius", 1e-6),
        ]);
        LawReduction::new("fast", 0.01).unwrap().apply(&mut p).unwrap();
        let l: f64 = 0.01;
        assert!((p.get("youngs").unwrap() / 7e8 - 1.0).abs() < 1e-14);
        assert!((p.get("wall_youngs").unwrap() / 2e9 - 1.0).abs() < 1e-14);
        assert!((p.get("surface_energy").unwrap() / (0.05 * l.powf(0.4)) - 1.0).abs() < 1e-14);
        assert!((p.get("friction").unwrap() / (0.3 * l.powf(-0.4)) - 1.0).abs() < 1e-14);
        assert_eq!(p.get("radius"), Some(1e-6));
        assert_eq!(p.get("rolling_angle"), None);
        assert!(LawReduction::new("fastest", 0.1).is_err());
        assert_eq!(LawReduction::new("fast", 2.0).unwrap_err().field, "reduction.lambda");
    }
}
