//! The study-file sections every kind of study shares, one spelling of each physical
//! input: `[particle]`, `[partner]`, `[contact]` (with `[contact.resistance]`),
//! `[reduction]`, `[integrator]`, `[oblique]` (the oblique impacts of the `oblique`
//! and `reduce` kinds), and the deposition's `[deposition]`, `[run]`,
//! `[structure]`. Each kind says which it needs; the conversions into model
//! parameters live here, once. Field errors name the section: `particle.radius`.
//! The table of spellings is in docs/study-files.md.

use crate::contact::reduction::ReductionLaw;
use crate::contact::{BreakRule, Damping, Particle, Partner, Resistance};
use crate::error::{check, InvalidParam, Result};
use crate::scene::impact::{ImpactModel, Integrator};
use crate::scene::oblique::ObliqueModel;
use crate::scene::packing::{CheckedPacking, DepositionParams, PackingConfig, RunParams, StructureParams};
use serde::{Deserialize, Serialize};

/// `[particle]`: the particle's size and material (SI units). With a `[reduction]`
/// section, `youngs` is the real modulus and the law reduces it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParticleSection {
    /// Radius \[m\] (the mean radius of a polydisperse packing).
    pub radius: f64,
    /// Density [kg/m^3].
    pub density: f64,
    /// Young's modulus \[Pa\].
    pub youngs: f64,
    /// Poisson ratio \[-\], in (-1, 0.5).
    pub poisson: f64,
    /// Packings only: radii uniform in `radius (1 -+ size_spread)`, in [0, 0.5).
    /// Default 0 (monodisperse).
    pub size_spread: Option<f64>,
}

impl ParticleSection {
    /// The checked particle.
    ///
    /// ```
    /// let s: jkrdem::study::sections::ParticleSection =
    ///     toml::from_str("radius = 5e-6\ndensity = 2500.0\nyoungs = 7e10\npoisson = 0.17").unwrap();
    /// assert_eq!(s.build().unwrap().radius, 5e-6);
    /// ```
    pub fn build(&self) -> Result<Particle, InvalidParam> {
        Particle::new(self.radius, self.density, self.youngs, self.poisson).map_err(|e| e.in_section("particle"))
    }

    /// Refuse `size_spread` where only one particle size makes sense (impacts).
    pub fn monodisperse(&self, kind: &str) -> Result<(), InvalidParam> {
        match self.size_spread {
            Some(s) if s != 0.0 => Err(InvalidParam::new(
                "particle.size_spread",
                s,
                format!("0 or absent in a {kind} study (one particle size)"),
            )),
            _ => Ok(()),
        }
    }
}

/// The kinds of partner.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PartnerKind {
    /// A flat wall that does not deform.
    RigidWall,
    /// An elastic flat wall (needs `youngs`, `poisson`).
    Wall,
    /// An identical particle, head-on (impacts only).
    Particle,
}

/// `[partner]`: what the particle hits. In a packing, the bed's floor (a wall), which
/// may have its own surface energy and resistances.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PartnerSection {
    /// `rigid_wall`, `wall` or `particle`.
    pub kind: PartnerKind,
    /// Wall Young's modulus \[Pa\] (kind `wall`; the real one when a `[reduction]` acts).
    pub youngs: Option<f64>,
    /// Wall Poisson ratio \[-\] (kind `wall`).
    pub poisson: Option<f64>,
    /// Packings only: particle-wall surface energy [J/m^2]; default the particles'.
    pub surface_energy: Option<f64>,
    /// Packings only: the resistances of the particle-wall contacts (a table like
    /// `[contact.resistance]`); default the particles'.
    pub resistance: Option<Resistance>,
}

impl PartnerSection {
    /// The checked partner.
    pub fn build(&self) -> Result<Partner, InvalidParam> {
        match self.kind {
            PartnerKind::RigidWall | PartnerKind::Particle => {
                if let Some(v) = self.youngs.or(self.poisson) {
                    return Err(InvalidParam::new("partner.youngs/poisson", v, "only with kind = \"wall\""));
                }
                Ok(if self.kind == PartnerKind::Particle { Partner::Particle } else { Partner::RigidWall })
            }
            PartnerKind::Wall => {
                let e = self.youngs.ok_or_else(|| {
                    InvalidParam::new("partner.youngs", "missing", "finite and > 0 (needed with kind = \"wall\")")
                })?;
                let nu = self.poisson.ok_or_else(|| {
                    InvalidParam::new("partner.poisson", "missing", "in (-1, 0.5) (needed with kind = \"wall\")")
                })?;
                Partner::wall_in("partner", e, nu)
            }
        }
    }

    /// Refuse the packing-only fields in an impact study (an impact's surface energy is
    /// the pair's, `contact.surface_energy`).
    pub fn impact_only(&self, kind: &str) -> Result<(), InvalidParam> {
        if let Some(g) = self.surface_energy {
            return Err(InvalidParam::new(
                "partner.surface_energy",
                g,
                format!("absent in a {kind} study (the pair's surface energy is contact.surface_energy)"),
            ));
        }
        if self.resistance.is_some() {
            return Err(InvalidParam::new(
                "partner.resistance",
                "given",
                format!("absent in a {kind} study (head-on impacts have no tangential contact)"),
            ));
        }
        Ok(())
    }
}

/// `[contact]`: the contact law.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactSection {
    /// Surface energy `gamma` of the pair [J/m^2] (work of adhesion `2 gamma`), > 0, or
    /// 0 (no adhesion, the Hertz limit) in impact sweeps, oblique studies and packings
    /// (absent in a fit, which finds it).
    pub surface_energy: Option<f64>,
    /// Normal damping, `{ alpha = a }` or `{ restitution = e }` (absent in a fit).
    pub damping: Option<Damping>,
    /// `marshall` (default) or `lammps`.
    #[serde(default)]
    pub break_rule: BreakRule,
    /// `[contact.resistance]`: sliding friction `mu`, critical rolling angle
    /// `theta_crit` and the other resistances ([`Resistance`]); default `mu = 0.3`,
    /// `theta_crit = 0.01`.
    pub resistance: Option<Resistance>,
}

impl ContactSection {
    /// The surface energy, required and > 0: for the studies whose model needs
    /// adhesion (sticking velocities, fits, reductions, peer exports).
    pub fn surface_energy(&self) -> Result<f64, InvalidParam> {
        let g =
            self.surface_energy.ok_or_else(|| InvalidParam::new("contact.surface_energy", "missing", "> 0 [J/m^2]"))?;
        if g == 0.0 {
            return Err(InvalidParam::new(
                "contact.surface_energy",
                g,
                "> 0 [J/m^2] in this study: it needs adhesion (sticking velocities, fits, reductions and exports are written in the JKR scales, which vanish at 0); 0, the Hertz limit, is accepted by impact_sweep, oblique and packing studies and by `jkrdem impact` and `jkrdem oblique`",
            ));
        }
        check::positive("contact.surface_energy", g)
    }

    /// The surface energy, required and >= 0: 0 is the non-adhesive (Hertz) limit,
    /// for the impact, oblique and packing studies, whose models are total there.
    pub fn surface_energy_or_zero(&self) -> Result<f64, InvalidParam> {
        let g = self
            .surface_energy
            .ok_or_else(|| InvalidParam::new("contact.surface_energy", "missing", ">= 0 [J/m^2]"))?;
        check::non_negative("contact.surface_energy", g)
    }

    /// The damping, required and checked.
    pub fn damping(&self) -> Result<Damping, InvalidParam> {
        let d = self.damping.ok_or_else(|| {
            InvalidParam::new(
                "contact.damping",
                "missing",
                "{ alpha = A } (A >= 0) or { restitution = E } (E in (0, 1])",
            )
        })?;
        d.alpha().map_err(|e| e.in_section("contact"))?;
        Ok(d)
    }

    /// The resistances: the section's, or the defaults.
    pub fn resistance(&self) -> Result<Resistance, InvalidParam> {
        let r = self.resistance.unwrap_or_default();
        r.validate().map_err(|e| e.in_section("contact.resistance"))?;
        Ok(r)
    }
}

/// `[reduction]`: the reduced-stiffness set the study runs (model.md §5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReductionSection {
    /// `none`, `sticking`, `fast`, `fast_limits` or `linear`.
    pub law: Option<ReductionLaw>,
    /// Stiffness ratio `lambda = E_r / E`, in (0, 1].
    pub lambda: f64,
}

impl ReductionSection {
    /// The factor, checked to lie in (0, 1].
    pub fn lambda(&self) -> Result<f64, InvalidParam> {
        if self.lambda.is_finite() && self.lambda > 0.0 && self.lambda <= 1.0 {
            Ok(self.lambda)
        } else {
            Err(InvalidParam::new("reduction.lambda", self.lambda, "in (0, 1]"))
        }
    }

    /// The law, required.
    pub fn law(&self) -> Result<ReductionLaw, InvalidParam> {
        self.law
            .ok_or_else(|| InvalidParam::new("reduction.law", "missing", "none, sticking, fast, fast_limits or linear"))
    }
}

/// `[integrator]`: the impact integrator (optional section).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IntegratorSection {
    /// Step parameter `h` in (0, 1] (default 0.2, see [`Integrator`]).
    pub step: f64,
}

impl IntegratorSection {
    /// The checked integrator (the default without a section).
    pub fn build(spec: Option<&Self>) -> Result<Integrator, InvalidParam> {
        match spec {
            None => Ok(Integrator::default()),
            Some(s) => Integrator::with_step(s.step).map_err(|e| e.in_section("integrator")),
        }
    }
}

impl ContactSection {
    /// Refuse `[contact.resistance]` where nothing uses it (head-on impacts have no
    /// tangential contact, so no value there could change a result).
    pub fn normal_only(&self, kind: &str) -> Result<(), InvalidParam> {
        match self.resistance {
            Some(_) => Err(InvalidParam::new(
                "contact.resistance",
                "given",
                format!("absent in a {kind} study (head-on impacts have no tangential contact)"),
            )),
            None => Ok(()),
        }
    }
}

/// The impact model of `[particle]`, `[partner]`, `[contact]` (a study of `kind`).
pub fn impact_model(p: &ParticleSection, w: &PartnerSection, c: &ContactSection, kind: &str) -> Result<ImpactModel> {
    let particle = p.build()?;
    p.monodisperse(kind)?;
    let partner = w.build()?;
    w.impact_only(kind)?;
    // Impact sweeps and oblique studies take gamma = 0 (the Hertz limit); the others need adhesion.
    let gamma =
        if matches!(kind, "impact_sweep" | "oblique") { c.surface_energy_or_zero()? } else { c.surface_energy()? };
    let damping = c.damping()?;
    Ok(ImpactModel::new(particle, partner, gamma, damping, c.break_rule).map_err(|e| e.in_section("contact"))?)
}

/// `[oblique]`: oblique impacts, speeds x angles (the `oblique` and `reduce` kinds).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObliqueSection {
    /// Impact speeds \[m/s\], each > 0.
    pub speeds: Vec<f64>,
    /// Angles [deg from the normal, each in [0, 90)]: a list ...
    pub angles: Option<Vec<f64>>,
    /// ... or a range, evenly spaced: first angle \[deg\],
    pub from: Option<f64>,
    /// last angle \[deg\],
    pub to: Option<f64>,
    /// and the number of angles (>= 1).
    pub count: Option<usize>,
    /// Incident spin [rad/s] about the axis normal to the plane of impact (default 0).
    pub spin: Option<f64>,
}

/// The impacts of an `[oblique]` section, checked.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ObliqueGrid {
    /// Speeds \[m/s\], as given.
    pub speeds: Vec<f64>,
    /// Angles [deg from the normal], as given or from the range.
    pub angles: Vec<f64>,
    /// Incident spin [rad/s].
    pub spin: f64,
}

/// The largest number of impacts (speeds x angles) an `[oblique]` section may ask for.
pub const MAX_OBLIQUE_IMPACTS: usize = 10_000_000;

impl ObliqueSection {
    /// The checked impacts: every angle in [0, 90) degrees, every speed > 0 and within
    /// `normal`'s valid range (its overlap), at least one of each, a finite spin. Errors
    /// name the field (`oblique.angle`, `oblique.speeds`, ...) and its allowed range.
    pub fn grid(&self, normal: &ImpactModel) -> Result<ObliqueGrid, InvalidParam> {
        /// The most angles a grid takes (`oblique.count`): a degree in a thousand steps.
        const MAX_ANGLES: usize = 90_001;
        // Errors name the key the user wrote: `oblique.from`/`to`/`count`, or `oblique.angles`.
        let angle_in = |key: &str, a: f64| {
            crate::scene::oblique::check_angle(a).map_err(|e| InvalidParam { field: format!("oblique.{key}"), ..e })
        };
        let angles = match (&self.angles, self.from, self.to, self.count) {
            (Some(a), None, None, None) => {
                for &x in a {
                    angle_in("angles", x)?;
                }
                a.clone()
            }
            (None, Some(from), Some(to), Some(n)) => {
                angle_in("from", from)?;
                angle_in("to", to)?;
                if !(2..=MAX_ANGLES).contains(&n) {
                    return Err(InvalidParam::new(
                        "oblique.count",
                        n,
                        format!(
                            "in [2, {MAX_ANGLES}] (the charts are against the angle; one angle: jkrdem oblique --angle A)"
                        ),
                    ));
                }
                (0..n).map(|k| from + (to - from) * k as f64 / (n - 1) as f64).collect()
            }
            _ => {
                return Err(InvalidParam::new(
                    "oblique.angles",
                    "missing or mixed",
                    "either angles = [a1, a2, ...] or from, to and count [deg]",
                ))
            }
        };
        if angles.is_empty() || self.speeds.is_empty() {
            return Err(InvalidParam::new("oblique.speeds/angles", "empty", "at least one speed and one angle"));
        }
        if angles.len() < 2 {
            return Err(InvalidParam::new(
                "oblique.angles",
                format!("{angles:?}"),
                "at least two angles (the charts are against the angle; one angle: jkrdem oblique --angle A)",
            ));
        }
        crate::error::check::distinct("oblique.angles", &angles)?;
        crate::error::check::distinct("oblique.speeds", &self.speeds)?;
        for &v in &self.speeds {
            normal.check_speed("oblique.speeds", v)?;
        }
        let n = angles.len() * self.speeds.len();
        if n > MAX_OBLIQUE_IMPACTS {
            return Err(InvalidParam::new("oblique", n, format!("at most {MAX_OBLIQUE_IMPACTS} impacts")));
        }
        let spin = self.spin.unwrap_or(0.0);
        if !spin.is_finite() {
            return Err(InvalidParam::new("oblique.spin", spin, "a finite number [rad/s]"));
        }
        Ok(ObliqueGrid { speeds: self.speeds.clone(), angles, spin })
    }
}

/// The oblique particle-wall model of a normal impact model with the resistances `res`
/// (errors named in the file's sections: `partner`, `contact.resistance.*`).
pub fn oblique_model(normal: &ImpactModel, res: &Resistance) -> Result<ObliqueModel> {
    let m = ObliqueModel::with_normal(*normal, res);
    Ok(m.map_err(|e| if e.field == "partner" { e } else { e.in_section("contact.resistance") })?)
}

/// The sections of a deposition, as a study file has them.
#[derive(Debug, Clone, Copy)]
pub struct PackingSections<'a> {
    /// `[particle]`.
    pub particle: &'a ParticleSection,
    /// `[partner]` (absent: a rigid wall).
    pub partner: Option<&'a PartnerSection>,
    /// `[contact]`.
    pub contact: &'a ContactSection,
    /// `[deposition]`.
    pub deposition: &'a DepositionParams,
    /// `[run]` (absent: the defaults).
    pub run: Option<&'a RunParams>,
    /// `[structure]` (absent: the defaults).
    pub structure: Option<&'a StructureParams>,
}

impl PackingSections<'_> {
    /// The checked deposition scene, as a plain config (to change; [`check`](Self::check)
    /// keeps the proof of the check).
    pub fn build(&self) -> Result<PackingConfig> {
        Ok(self.check()?.into_inner())
    }

    /// The checked deposition scene: the sections' fields converted, then the scene
    /// checked once ([`PackingConfig::check`]).
    pub fn check(&self) -> Result<CheckedPacking> {
        Ok(self.assemble(None)?.check()?)
    }

    /// The deposition scene of the sections, each field converted and checked as its
    /// section reads it (`[particle]`, `[partner]`, `[contact]`), the scene not yet
    /// checked as a whole ([`PackingConfig::check`]). `surface_energy`: the
    /// particle-particle surface energy [J/m^2] to take instead of the file's
    /// `contact.surface_energy` (which is then not read: a sweep sets it), or `None`.
    pub fn assemble(&self, surface_energy: Option<f64>) -> Result<PackingConfig> {
        let wall = match self.partner {
            None => Partner::RigidWall,
            Some(w) => {
                if w.kind == PartnerKind::Particle {
                    return Err(InvalidParam::new(
                        "partner.kind",
                        "\"particle\"",
                        "\"wall\" or \"rigid_wall\" (the floor the bed grows on)",
                    )
                    .into());
                }
                w.build()?
            }
        };
        Ok(PackingConfig {
            particle: self.particle.build()?,
            size_spread: self.particle.size_spread.unwrap_or(0.0),
            surface_energy: match surface_energy {
                Some(g) => g,
                None => self.contact.surface_energy_or_zero()?,
            },
            damping: self.contact.damping()?,
            break_rule: self.contact.break_rule,
            resistance: self.contact.resistance()?,
            wall,
            wall_surface_energy: self.partner.and_then(|w| w.surface_energy),
            wall_resistance: self.partner.and_then(|w| w.resistance),
            deposition: *self.deposition,
            run: self.run.copied().unwrap_or_default(),
            structure: self.structure.copied().unwrap_or_default(),
        })
    }
}
