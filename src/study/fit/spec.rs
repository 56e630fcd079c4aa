//! The fit study file (TOML, `kind = "fit"`); every field with units and defaults in
//! docs/fit.md.

use super::derive::{Reduction, Resistances};
use super::known::KnownProperties;
use super::lsq::LsqSettings;
use crate::contact::Partner;
use crate::error::{Error, InvalidParam, Result};
use crate::numerics::mcmc::McmcSettings;
use crate::study::sections::{ContactSection, ParticleSection, PartnerSection, ReductionSection};
use serde::{Deserialize, Serialize};
use std::path::Path;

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

/// The `[fit]` default (shared with the tangential fit).
pub(crate) fn default_method() -> String {
    "all".into()
}
/// The `[fit]` default (shared with the tangential fit).
pub(crate) fn default_starts() -> usize {
    8
}
/// The `[fit]` default (shared with the tangential fit).
pub(crate) fn default_seed() -> u64 {
    1
}
/// The `[fit]` default (shared with the tangential fit).
pub(crate) fn default_samples() -> usize {
    10_000
}
/// The `[fit]` default (shared with the tangential fit).
pub(crate) fn default_walkers() -> usize {
    32
}
/// The `[fit]` default (shared with the tangential fit).
pub(crate) fn default_burn_in() -> usize {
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
    /// Output folder (default `out/<name>`).
    pub output: Option<String>,
    /// Data file, relative to the study file's folder.
    pub data: String,
    /// Known particle properties; `youngs` is the modulus of the DEM set, or the real
    /// modulus when `[reduction]` gives the factor.
    pub particle: ParticleSection,
    /// What it hits (its real modulus when `[reduction]` gives the factor).
    pub partner: PartnerSection,
    /// Contact options: the break rule, and the real resistances to report reduced
    /// (`[contact.resistance]` `mu`, `theta_crit`); not the fitted surface energy and damping.
    #[serde(default)]
    pub contact: ContactSection,
    /// The factor `lambda = E_chosen / E_real` of the DEM set (absent: the DEM set is at
    /// `particle.youngs`, whose real value is unknown).
    pub reduction: Option<ReductionSection>,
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
        let table: toml::Table = toml::from_str(text).map_err(|e| Error::Input(format!("{source}: {e}")))?;
        crate::study::legacy::check(&table, source)?;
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
        p.monodisperse("fit")?;
        self.partner.impact_only("fit")?;
        let real_partner = self.partner.build()?;
        for (field, given) in
            [("surface_energy", self.contact.surface_energy.is_some()), ("damping", self.contact.damping.is_some())]
        {
            if given {
                return Err(InvalidParam::new(
                    format!("contact.{field}"),
                    "given",
                    "absent in a fit study (the fit finds the damping and the surface energy)",
                )
                .into());
            }
        }
        let rule = self.contact.break_rule;
        let real_p = p.build()?;
        match &self.reduction {
            Some(r) => {
                if let Some(law) = r.law {
                    return Err(InvalidParam::new(
                        "reduction.law",
                        law.name(),
                        "absent in a fit study (the DEM set is derived at lambda by the scaling of docs/fit.md)",
                    )
                    .into());
                }
                let lambda = r.lambda()?;
                let mut chosen = real_p;
                chosen.youngs = real_p.youngs * lambda;
                let chosen_partner = match real_partner {
                    Partner::Wall { youngs, poisson } => Partner::Wall { youngs: youngs * lambda, poisson },
                    x => x,
                };
                Ok((
                    KnownProperties::new(chosen, chosen_partner, rule),
                    Some(Reduction { real: KnownProperties::new(real_p, real_partner, rule), lambda }),
                ))
            }
            None => Ok((KnownProperties::new(real_p, real_partner, rule), None)),
        }
    }

    /// Real friction and rolling resistance, if `[contact.resistance]` gives them.
    pub fn resistances(&self) -> Result<Resistances> {
        match self.contact.resistance {
            None => Ok(Resistances { friction: None, rolling: None }),
            Some(_) => {
                let r = self.contact.resistance()?;
                Ok(Resistances { friction: Some(r.mu), rolling: Some(r.theta_crit) })
            }
        }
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
