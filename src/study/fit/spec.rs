//! The fit study file (TOML, `kind = "fit"`); every field with units and defaults in
//! docs/fit.md.

use super::derive::{Reduction, Resistances};
use super::known::KnownProperties;
use super::lsq::LsqSettings;
use super::mcmc::McmcSettings;
use crate::contact::{BreakRule, Particle, Partner};
use crate::error::{check, Error, InvalidParam, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// `[particle]`: known particle properties and the modulus choice.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ParticleSpec {
    /// Radius \[m\].
    pub radius: f64,
    /// Density [kg/m^3].
    pub density: f64,
    /// Poisson ratio \[-\].
    pub poisson: f64,
    /// The Young's modulus the user CHOOSES for the DEM set \[Pa\] (optional with
    /// `real_youngs`: default the real one, or `reduction * real_youngs`).
    pub youngs: Option<f64>,
    /// The real Young's modulus \[Pa\], if known.
    pub real_youngs: Option<f64>,
    /// Reduction factor `lambda = E_r / E` in (0, 1] (needs `real_youngs`; not with `youngs`).
    pub reduction: Option<f64>,
}

/// `[partner]`: what the particle hits.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PartnerSpec {
    /// `"rigid_wall"`, `"wall"` or `"particle"`.
    pub kind: String,
    /// Wall Young's modulus \[Pa\] (`wall` only; real value, scaled by lambda when known).
    pub youngs: Option<f64>,
    /// Wall Poisson ratio \[-\] (`wall` only).
    pub poisson: Option<f64>,
}

/// `[contact]`: contact-law options.
#[derive(Debug, Clone, PartialEq, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ContactSpec {
    /// `"marshall"` (default) or `"lammps"`.
    #[serde(default)]
    pub break_rule: BreakRule,
    /// Real sliding friction coefficient \[-\] (optional; reported reduced).
    pub friction: Option<f64>,
    /// Real critical rolling angle \[rad\] (optional; reported reduced).
    pub rolling: Option<f64>,
}

/// `[fit]`: what to fit and how.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct FitOptions {
    /// `"staged"`, `"lsq"`, `"mcmc"` or `"all"` (default `"all"`).
    #[serde(default = "default_method")]
    pub method: String,
    /// Nelder-Mead starts (default 8).
    #[serde(default = "default_starts")]
    pub starts: usize,
    /// Seed of starts and sampler (default 1).
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// Posterior samples kept (default 10000).
    #[serde(default = "default_samples")]
    pub samples: usize,
    /// Ensemble walkers (default 32).
    #[serde(default = "default_walkers")]
    pub walkers: usize,
    /// Ensemble steps discarded (default 500).
    #[serde(default = "default_burn_in")]
    pub burn_in: usize,
    /// Upper bound of alpha \[-\] (default 1.5).
    #[serde(default = "default_alpha_max")]
    pub alpha_max: f64,
    /// `"table"` (default) or `"direct"` curve evaluation.
    #[serde(default = "default_evaluator")]
    pub evaluator: String,
    /// Measured sticking velocity \[m/s\] (overrides a `# v_stick` line of the data file).
    pub v_stick: Option<f64>,
    /// Its standard deviation \[m/s\] (required with `v_stick`).
    pub v_stick_sd: Option<f64>,
}

fn default_method() -> String {
    "all".into()
}
fn default_starts() -> usize {
    8
}
fn default_seed() -> u64 {
    1
}
fn default_samples() -> usize {
    10_000
}
fn default_walkers() -> usize {
    32
}
fn default_burn_in() -> usize {
    500
}
fn default_alpha_max() -> f64 {
    1.5
}
fn default_evaluator() -> String {
    "table".into()
}

impl Default for FitOptions {
    fn default() -> Self {
        toml::from_str("").expect("defaults")
    }
}

/// A fit study (module docs, docs/fit.md).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct FitSpec {
    /// Must be `"fit"`.
    pub kind: String,
    /// Study name.
    pub name: String,
    /// Data file, relative to the study file's folder.
    pub data: String,
    /// Known particle properties.
    pub particle: ParticleSpec,
    /// What it hits.
    pub partner: PartnerSpec,
    /// Contact options.
    #[serde(default)]
    pub contact: ContactSpec,
    /// Fit options.
    #[serde(default)]
    pub fit: FitOptions,
}

/// The fit methods to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Methods {
    /// Staged inversion.
    pub staged: bool,
    /// Least squares.
    pub lsq: bool,
    /// Posterior sampling.
    pub mcmc: bool,
}

impl FitSpec {
    /// Parse study-file text.
    pub fn from_toml(text: &str, source: &str) -> Result<Self> {
        let s: Self = toml::from_str(text).map_err(|e| Error::Input(format!("{source}: {e}")))?;
        if s.kind != "fit" {
            return Err(InvalidParam::new("kind", &s.kind, "\"fit\"").into());
        }
        Ok(s)
    }

    /// Read a study file.
    pub fn read(path: &Path) -> Result<Self> {
        let text =
            std::fs::read_to_string(path).map_err(|e| Error::io(format!("cannot read study {}", path.display()), e))?;
        Self::from_toml(&text, &path.display().to_string())
    }

    /// The methods requested.
    pub fn methods(&self) -> Result<Methods> {
        let m = match self.fit.method.as_str() {
            "staged" => (true, false, false),
            "lsq" => (true, true, false),
            "mcmc" => (true, true, true),
            "all" => (true, true, true),
            other => return Err(InvalidParam::new("fit.method", other, "staged, lsq, mcmc or all").into()),
        };
        Ok(Methods { staged: m.0, lsq: m.1, mcmc: m.2 })
    }

    /// The known properties of the chosen DEM set, and the reduction if the real
    /// modulus is known.
    pub fn known(&self) -> Result<(KnownProperties, Option<Reduction>)> {
        let p = &self.particle;
        let sec = |e: InvalidParam, s: &str| Error::from(e.in_section(s));
        let real_partner = match self.partner.kind.as_str() {
            "rigid_wall" => Partner::RigidWall,
            "particle" => Partner::Particle,
            "wall" => Partner::wall(
                self.partner
                    .youngs
                    .ok_or_else(|| Error::from(InvalidParam::new("partner.youngs", "missing", "> 0 for a wall")))?,
                self.partner.poisson.ok_or_else(|| {
                    Error::from(InvalidParam::new("partner.poisson", "missing", "in (-1, 0.5) for a wall"))
                })?,
            )
            .map_err(|e| sec(e, "partner"))?,
            other => return Err(InvalidParam::new("partner.kind", other, "rigid_wall, wall or particle").into()),
        };
        let rule = self.contact.break_rule;
        match p.real_youngs {
            Some(real) => {
                let real = check::positive("real_youngs", real).map_err(|e| sec(e, "particle"))?;
                let lambda = match (p.youngs, p.reduction) {
                    (Some(_), Some(_)) => {
                        return Err(Error::Input(
                            "particle: give youngs (the chosen modulus) or reduction, not both".into(),
                        ))
                    }
                    (Some(y), None) => check::positive("youngs", y).map_err(|e| sec(e, "particle"))? / real,
                    (None, Some(l)) => l,
                    (None, None) => 1.0,
                };
                if !(lambda > 0.0 && lambda <= 1.0) {
                    return Err(InvalidParam::new(
                        "particle.reduction",
                        lambda,
                        "in (0, 1] (chosen youngs / real_youngs)",
                    )
                    .into());
                }
                let real_p = Particle::new(p.radius, p.density, real, p.poisson).map_err(|e| sec(e, "particle"))?;
                let mut chosen = real_p;
                chosen.youngs = real * lambda;
                let chosen_partner = match real_partner {
                    Partner::Wall { youngs, poisson } => Partner::Wall { youngs: youngs * lambda, poisson },
                    x => x,
                };
                Ok((
                    KnownProperties::new(chosen, chosen_partner, rule),
                    Some(Reduction { real: KnownProperties::new(real_p, real_partner, rule), lambda }),
                ))
            }
            None => {
                if p.reduction.is_some() {
                    return Err(Error::Input("particle.reduction needs particle.real_youngs".into()));
                }
                let y = p.youngs.ok_or_else(|| {
                    Error::Input("particle: give youngs (the modulus chosen for the DEM set) or real_youngs".into())
                })?;
                let chosen = Particle::new(p.radius, p.density, y, p.poisson).map_err(|e| sec(e, "particle"))?;
                Ok((KnownProperties::new(chosen, real_partner, rule), None))
            }
        }
    }

    /// Real friction and rolling resistance, if given.
    pub fn resistances(&self) -> Result<Resistances> {
        if let Some(m) = self.contact.friction {
            check::non_negative("contact.friction", m)?;
        }
        if let Some(t) = self.contact.rolling {
            check::non_negative("contact.rolling", t)?;
        }
        Ok(Resistances { friction: self.contact.friction, rolling: self.contact.rolling })
    }

    /// Least-squares settings.
    pub fn lsq_settings(&self) -> Result<LsqSettings> {
        if self.fit.starts == 0 {
            return Err(InvalidParam::new("fit.starts", 0, ">= 1").into());
        }
        Ok(LsqSettings { starts: self.fit.starts, seed: self.fit.seed, ..LsqSettings::default() })
    }

    /// Sampler settings.
    pub fn mcmc_settings(&self) -> McmcSettings {
        McmcSettings {
            walkers: self.fit.walkers,
            samples: self.fit.samples,
            burn_in: self.fit.burn_in,
            seed: self.fit.seed,
            ..McmcSettings::default()
        }
    }
}
