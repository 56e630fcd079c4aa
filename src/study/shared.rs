//! What several study kinds share, so that no kind imports another: the packing study
//! file ([`PackingStudy`]: the `packing` kind's file, the `calibrate` kind's scene, each
//! point of an `adhesion_sweep`), the size check of a deposition ([`check_size`]) and the
//! contact-law records of provenance ([`packing_contact_options`] for a deposition,
//! [`impact_contact_options`] for an impact model).

use super::interface::RunOptions;
use super::sections::{ContactSection, PackingSections, ParticleSection, PartnerSection, ReductionSection};
use crate::contact::reduction::{Reduced, Reduction};
use crate::error::Result;
use crate::scene::impact::{ImpactModel, Integrator};
use crate::scene::packing::{
    CheckedPacking, DepositionParams, PackingConfig, PlannedPacking, RunParams, StructureParams,
};
use serde::Deserialize;
use serde_json::json;

/// A packing study file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PackingStudy {
    /// Always `packing`.
    pub kind: String,
    /// Names the output folder.
    pub name: String,
    /// Output folder (default `out/<name>`).
    pub output: Option<String>,
    /// The particles (`size_spread` for a polydisperse bed).
    pub particle: ParticleSection,
    /// The floor: `rigid_wall` (default) or `wall`, with its own surface energy and
    /// resistances if they differ from the particles'.
    pub partner: Option<PartnerSection>,
    /// The contact law.
    pub contact: ContactSection,
    /// Box, injection, seed.
    pub deposition: DepositionParams,
    /// Time stepping, stopping, limits.
    pub run: Option<RunParams>,
    /// Structure analysis.
    pub structure: Option<StructureParams>,
    /// A stiffness reduction of the real set in `[particle]`, `[partner]` and
    /// `[contact]` (model.md §5), the scene's durations kept in seconds.
    pub reduction: Option<ReductionSection>,
}

impl PackingStudy {
    /// The checked deposition scene, reduced if the file asks.
    pub fn config(&self) -> Result<PackingConfig> {
        Ok(self.reduced_config()?.0)
    }

    /// The scene that runs, and what `[reduction]` did to the real set (if the file
    /// has one).
    pub fn reduced_config(&self) -> Result<(PackingConfig, Option<Reduced>)> {
        let (scene, reduced, _) = self.planned()?;
        Ok((scene.into_config(), reduced))
    }

    /// The scene that runs, checked once: the real set, checked here
    /// ([`PlannedPacking::Checked`]), or its reduction, checked when it runs
    /// ([`PlannedPacking::Unchecked`]: its contact range is the reduction's); what
    /// `[reduction]` did (if the file has one); and the real set's adhesion number.
    pub fn planned(&self) -> Result<(PlannedPacking, Option<Reduced>, f64)> {
        let real = self.real_scene()?;
        let ad = real.adhesion_number();
        match &self.reduction {
            None => Ok((PlannedPacking::Checked(real), None, ad)),
            Some(r) => {
                let law = Reduction::new(r.law()?, r.lambda()?).map_err(|e| e.in_section("reduction"))?;
                let reduced = law.apply(&real.material());
                Ok((PlannedPacking::Unchecked(real.with_material(&reduced.set)), Some(reduced), ad))
            }
        }
    }

    /// The deposition scene of the real (unreduced) sections, checked.
    pub fn real_scene(&self) -> Result<CheckedPacking> {
        PackingSections {
            particle: &self.particle,
            partner: self.partner.as_ref(),
            contact: &self.contact,
            deposition: &self.deposition,
            run: self.run.as_ref(),
            structure: self.structure.as_ref(),
        }
        .check()
    }

    /// The deposition scene of the real (unreduced) sections, checked, as a plain config.
    pub fn real_config(&self) -> Result<PackingConfig> {
        Ok(self.real_scene()?.into_inner())
    }

    /// Parse and check a packing study from TOML text (`source` names it in errors).
    ///
    /// ```
    /// let text = std::fs::read_to_string("studies/pack_small.toml").unwrap();
    /// let cfg = jkrdem::study::packing::PackingStudy::from_toml(&text, "pack_small").unwrap();
    /// assert_eq!(cfg.deposition.count, 1000);
    /// ```
    pub fn from_toml(text: &str, source: &str) -> Result<PackingConfig> {
        let file = super::file::parse(std::path::Path::new(source), text.to_string())?;
        if file.kind != "packing" {
            return Err(crate::error::InvalidParam::new("kind", format!("\"{}\"", file.kind), "\"packing\"").into());
        }
        let s: Self = file.parse()?;
        s.config()
    }
}

/// The contact-law options of a deposition, for provenance records.
pub fn packing_contact_options(cfg: &PackingConfig) -> serde_json::Value {
    serde_json::json!({
        "normal": if cfg.surface_energy == 0.0 {
            "Hertz (surface energy 0: the JKR law's no-adhesion limit), docs/contact.md"
        } else {
            "JKR (Marshall 2009 form), model.md §2"
        },
        "wall_normal": if cfg.wall_surface_energy.unwrap_or(cfg.surface_energy) == 0.0 {
            "Hertz (particle-wall surface energy 0)"
        } else {
            "JKR (Marshall 2009 form)"
        },
        "break_rule": cfg.break_rule.name(),
        "damping": cfg.damping,
        "normal_damping": "eta_N = alpha sqrt(m* (4/3) E a)",
        "resistance": cfg.resistance,
        "conventions": "docs/contact.md",
        "time_step_factor": cfg.run.time_step_factor,
        "time_step": cfg.time_step(),
    })
}

/// The most time steps a deposition may be allowed up to `run.max_time` (about 1e4 times
/// the longest shipped deposition).
pub const MAX_STEPS: f64 = 1e10;

/// Refuse a deposition whose `copies` runs at once would not fit in memory, or whose
/// steps up to `run.max_time` exceed [`MAX_STEPS`]; the error gives the estimate and the
/// work (particle-steps up to `run.max_time`).
pub fn check_size(cfg: &PackingConfig, copies: usize, opts: &RunOptions) -> Result<()> {
    let n = cfg.deposition.count;
    let steps = (cfg.max_time() / cfg.time_step()).ceil();
    // A run that could take more steps than any machine will do is a typo (a time step
    // factor of 1e-300, a max_time of 1e300 s), not a study: refuse it before it hangs.
    if !(steps.is_finite() && steps <= MAX_STEPS) {
        return Err(crate::error::InvalidParam::new(
            "run.time_step_factor / run.max_time",
            format!("{:.3e} / {:.3e} s", cfg.run.time_step_factor, cfg.max_time()),
            format!(
                "at most {MAX_STEPS:.0e} steps of dt = {:.3e} s up to run.max_time (this gives {steps:.3e})",
                cfg.time_step()
            ),
        )
        .into());
    }
    opts.budget.check(
        "deposition.count",
        n,
        n as f64 * copies as f64 * super::budget::BYTES_PER_PARTICLE,
        &format!("{copies} deposition(s) at a time of up to {:.3e} particle-steps each", n as f64 * steps),
    )
}

/// The contact-law options of an impact model, for provenance records.
pub fn impact_contact_options(model: &ImpactModel, integ: &Integrator) -> serde_json::Value {
    if model.is_hertz() {
        return json!({
            "normal": "Hertz (surface energy 0: the JKR law's non-adhesive limit), model.md §2",
            "damping": "eta_N = alpha sqrt(m* (4/3) E a); alpha(e) = -sqrt(5) ln e / sqrt(pi^2 + ln^2 e)",
            "alpha": model.alpha,
            "partner": model.partner,
            "integrator": {"method": "RK4 in x = (delta / delta_s)^(1/4), Sundman time dt/ds = 4 x^3", "order": 4, "step": integ.step},
        });
    }
    json!({
        "normal": "JKR (Marshall 2009 form), model.md §2",
        "break_rule": model.rule.name(),
        "damping": "eta_N = alpha sqrt(m* (4/3) E a); alpha(e) = -sqrt(5) ln e / sqrt(pi^2 + ln^2 e)",
        "alpha": model.alpha,
        "partner": model.partner,
        "integrator": {"method": "RK4 in x = (a/a0)^(1/2), Sundman time dt/ds = g'(x)", "order": 4, "step": integ.step},
    })
}
