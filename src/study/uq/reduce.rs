//! The reduction-law hook: a map applied to the full parameter set of every run before
//! its scene runs (the sampled, physical values are what the store records). The laws
//! themselves belong to the reduction module (issue: `reduce` laws `none`, `sticking`,
//! `fast`, ...); here only the identity and the sticking scaling of model.md §5 that
//! the impact scene needs.

use super::scene::ParamValues;
use crate::error::{InvalidParam, Result};

/// A reduction law applied to parameter values.
pub trait Reduction: Sync + std::fmt::Debug {
    /// A canonical text of the law and its settings (enters the store key).
    fn fingerprint(&self) -> String;
    /// Map the physical parameter set to the one the scene runs with.
    fn apply(&self, params: &mut ParamValues) -> Result<()>;
}

/// No reduction (`law = "none"`, the default).
#[derive(Debug, Clone, Copy, Default)]
pub struct Identity;

impl Reduction for Identity {
    fn fingerprint(&self) -> String {
        "none".into()
    }

    fn apply(&self, _params: &mut ParamValues) -> Result<()> {
        Ok(())
    }
}

/// The sticking scaling of model.md §5 (`law = "sticking"`): `E_r = lambda E`,
/// `gamma_r = gamma lambda^(2/5)`, and an elastic wall's modulus (`wall_youngs`, if the
/// scene has one) scaled by the same `lambda`: the effective modulus then scales by
/// `lambda`, which leaves e(v) and the sticking velocity of a normal impact exactly unchanged.
#[derive(Debug, Clone, Copy)]
pub struct StickingScaling {
    /// Stiffness ratio `lambda = E_r / E` in (0, 1].
    pub lambda: f64,
}

impl StickingScaling {
    /// A checked law (field `reduction.lambda`, in (0, 1]).
    pub fn new(lambda: f64) -> Result<Self, InvalidParam> {
        if lambda.is_finite() && lambda > 0.0 && lambda <= 1.0 {
            Ok(Self { lambda })
        } else {
            Err(InvalidParam::new("reduction.lambda", lambda, "in (0, 1]"))
        }
    }
}

impl Reduction for StickingScaling {
    fn fingerprint(&self) -> String {
        format!("sticking;lambda={}", self.lambda)
    }

    fn apply(&self, p: &mut ParamValues) -> Result<()> {
        let e = p.require("youngs")?;
        let g = p.require("surface_energy")?;
        p.set("youngs", self.lambda * e)?;
        p.set("surface_energy", g * self.lambda.powf(0.4))?;
        if let Some(w) = p.get("wall_youngs") {
            p.set("wall_youngs", self.lambda * w)?;
        }
        Ok(())
    }
}
