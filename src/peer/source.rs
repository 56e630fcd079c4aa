//! Where an exported parameter set comes from: a study file's `[particle]`,
//! `[partner]`, `[contact]` and `[reduction]` sections, or a fit's output folder
//! (its `fit.json`), or a calibration's output folder (its scene with the calibrated
//! set, read by `calibrated.rs` on this module). Each gives the contact laws of the
//! scene, one per pair of body kinds, as this model runs them; [`crate::peer::read`]
//! picks the source by what a path is.

use super::lammps::coeffs::{inertia, PairLaw};
use crate::contact::reduction::{MaterialSet, Reduction};
use crate::contact::{BreakRule, Pair, Particle, Partner, Resistance};
use crate::error::{Error, InvalidParam, Result};
use crate::study::sections::{ContactSection, ParticleSection, PartnerKind, PartnerSection, ReductionSection};
use serde::de::DeserializeOwned;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Which set to export when the source has a real and a reduced one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Which {
    /// The set the study (or fit) runs: reduced where it has a `[reduction]`.
    Reduced,
    /// The real (unreduced) set.
    Real,
}

/// One contact kind of the scene.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TypedLaw {
    /// `particle-particle` or `particle-wall`.
    pub label: &'static str,
    /// The LAMMPS atom types of the pair (particles are type 1, wall bodies type 2).
    pub types: (u32, u32),
    /// The law as this model runs it.
    pub law: PairLaw,
    /// The Poisson ratio written in the `jkr` slot (it enters only `E*`).
    pub poisson: f64,
    /// Why this law is not the source's own, when it is an assumption.
    pub assumed: Option<String>,
}

/// The scene's parameter set, ready to be written for a peer.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExportSource {
    /// What it was read from.
    pub path: PathBuf,
    /// `study file` or `fit folder`.
    pub origin: &'static str,
    /// Which set.
    pub which: Which,
    /// The particle of the set (its modulus the exported one).
    pub particle: Particle,
    /// The contact laws, particle-particle first.
    pub laws: Vec<TypedLaw>,
    /// The largest impact speed the source speaks of \[m/s\] (a fit's data, a
    /// deposition's velocity, a sweep's top speed), if any.
    pub max_speed: Option<f64>,
    /// The largest impact speed in units of the sticking velocity (a sweep with
    /// `relative = true`), if the source gives it so \[-\].
    pub relative_max_speed: Option<f64>,
    /// The reduction applied, as `(law, lambda)`.
    pub reduction: Option<(String, f64)>,
    /// What the source did not say and what was taken instead.
    pub notes: Vec<String>,
}

/// The top-level sections an export reads from a study file (all others ignored).
fn section<T: DeserializeOwned>(path: &Path, table: &toml::Table, name: &str) -> Result<Option<T>> {
    match table.get(name) {
        None => Ok(None),
        Some(v) => v.clone().try_into().map(Some).map_err(|e: toml::de::Error| {
            Error::Input(format!("{}: [{name}]: {}", path.display(), e.message().replace('\n', " ")))
        }),
    }
}

fn law_of(
    particle: &Particle,
    partner: &Partner,
    gamma: f64,
    alpha: f64,
    rule: BreakRule,
    res: Resistance,
) -> Result<PairLaw> {
    let pair: Pair = Pair::new(particle, partner, gamma)?;
    let i = inertia(particle.mass(), particle.radius, matches!(partner, Partner::Particle));
    Ok(PairLaw { pair, inertia: i, alpha, rule, resistance: res })
}

/// Read the set of a study file: `[particle]`, `[partner]` (absent: a rigid wall),
/// `[contact]` (needs `surface_energy` and `damping`), `[reduction]`. With a
/// `[deposition]` section the file describes a packing: `[contact]` is the
/// particle-particle law and the partner the floor (`partner.surface_energy`,
/// `partner.resistance`); without one it describes impacts on the partner, and the
/// particle-particle law of a wall impact is assumed to be the same as the
/// particle-wall one (said in the notes).
pub fn from_study(path: &Path, which: Which) -> Result<ExportSource> {
    from_study_file(&crate::study::file::load(path)?, which)
}

/// [`from_study`] of a study file already read (with any `--set` overrides put in: a
/// calibration's set, as `calibrated.rs` reads it).
pub fn from_study_file(f: &crate::study::file::StudyFile, which: Which) -> Result<ExportSource> {
    let path = f.path.as_path();
    let t = &f.table;
    let p: ParticleSection = section(path, t, "particle")?.ok_or_else(|| {
        Error::Input(format!("{}: no [particle] section: an export needs the particle", path.display()))
    })?;
    let c: ContactSection = section(path, t, "contact")?.ok_or_else(|| {
        Error::Input(format!(
            "{}: no [contact] section: an export needs the surface energy and the damping (export a fit's output folder instead)",
            path.display()
        ))
    })?;
    let w: Option<PartnerSection> = section(path, t, "partner")?;
    let red: Option<ReductionSection> = section(path, t, "reduction")?;
    let packing = t.contains_key("deposition");
    if packing && w.as_ref().is_some_and(|s| s.kind == PartnerKind::Particle) {
        return Err(InvalidParam::new(
            "partner.kind",
            "\"particle\"",
            "\"wall\" or \"rigid_wall\" in a packing (the floor the bed grows on)",
        )
        .into());
    }
    let mut particle = p.build()?;
    let gamma = c.surface_energy()?;
    let alpha = c.damping()?.alpha()?;
    let mut res = c.resistance()?;
    let mut partner = match &w {
        None => Partner::RigidWall,
        Some(s) => s.build()?,
    };
    let mut wall_gamma = w.as_ref().and_then(|s| s.surface_energy).unwrap_or(gamma);
    let mut wall_res = w.as_ref().and_then(|s| s.resistance).unwrap_or(res);
    let mut gamma_set = gamma;
    let mut notes = vec![];
    if p.size_spread.unwrap_or(0.0) != 0.0 {
        notes.push(format!(
            "particle.size_spread = {}: the laws are written for the mean radius; LAMMPS takes each pair's radii from the atoms",
            p.size_spread.unwrap_or(0.0)
        ));
    }
    let mut reduction = None;
    if let (Some(r), Which::Reduced) = (&red, which) {
        let law = Reduction::new(r.law()?, r.lambda()?).map_err(|e| e.in_section("reduction"))?;
        let real = MaterialSet {
            youngs: particle.youngs,
            wall_youngs: match partner {
                Partner::Wall { youngs, .. } => Some(youngs),
                _ => None,
            },
            surface_energy: gamma,
            friction: res.mu,
            rolling_angle: res.theta_crit,
            rolling_stiffness: res.rolling_stiffness_factor,
        };
        let set = law.apply(&real).set;
        particle.youngs = set.youngs;
        if let (Partner::Wall { poisson, .. }, Some(e)) = (partner, set.wall_youngs) {
            partner = Partner::Wall { youngs: e, poisson };
        }
        gamma_set = set.surface_energy;
        set.scale_like(&real, &mut wall_gamma, &mut wall_res);
        res.mu = set.friction;
        res.theta_crit = set.rolling_angle;
        res.rolling_stiffness_factor = set.rolling_stiffness;
        reduction = Some((law.law.name().to_string(), law.lambda));
    }
    let rule = c.break_rule;
    let mut laws = vec![];
    let is_particle = w.as_ref().is_some_and(|s| s.kind == PartnerKind::Particle);
    if packing {
        laws.push(typed_pp(law_of(&particle, &Partner::Particle, gamma_set, alpha, rule, res)?, &particle, None));
        laws.push(typed_pw(law_of(&particle, &partner, wall_gamma, alpha, rule, wall_res)?, &particle));
    } else if is_particle {
        laws.push(typed_pp(law_of(&particle, &Partner::Particle, gamma_set, alpha, rule, res)?, &particle, None));
    } else {
        let pw = law_of(&particle, &partner, gamma_set, alpha, rule, res)?;
        let pp = law_of(&particle, &Partner::Particle, gamma_set, alpha, rule, res)?;
        laws.push(typed_pp(
            pp,
            &particle,
            Some("the study describes particle-wall impacts: the particle-particle law takes the same surface energy, damping and resistances (pass --pp-surface-energy to set its surface energy)".into()),
        ));
        laws.push(typed_pw(pw, &particle));
    }
    let relative = t.get("sweep").and_then(|s| s.get("relative")).and_then(|v| v.as_bool()).unwrap_or(false);
    let (max_speed, relative_max_speed) = if relative { (None, speed_of(t)) } else { (speed_of(t), None) };
    Ok(ExportSource {
        path: path.to_path_buf(),
        origin: "study file",
        which,
        particle,
        laws,
        max_speed,
        relative_max_speed,
        reduction,
        notes,
    })
}

fn typed_pp(law: PairLaw, p: &Particle, assumed: Option<String>) -> TypedLaw {
    TypedLaw { label: "particle-particle", types: (1, 1), law, poisson: p.poisson, assumed }
}

fn typed_pw(law: PairLaw, p: &Particle) -> TypedLaw {
    TypedLaw { label: "particle-wall", types: (1, 2), law, poisson: p.poisson, assumed: None }
}

/// The top speed a study file names: `deposition.velocity`, else the largest of
/// `sweep.velocities` / `sweep.to` / `impacts.to`.
fn speed_of(t: &toml::Table) -> Option<f64> {
    let num = |v: &toml::Value| v.as_float().or_else(|| v.as_integer().map(|i| i as f64));
    let get = |sec: &str, key: &str| t.get(sec).and_then(|s| s.get(key)).cloned();
    if let Some(v) = get("deposition", "velocity").as_ref().and_then(num) {
        return Some(v);
    }
    let mut best: Option<f64> = None;
    for sec in ["sweep", "impacts"] {
        for key in ["to", "velocities", "speeds", "max"] {
            match get(sec, key) {
                Some(toml::Value::Array(a)) => {
                    a.iter().filter_map(num).for_each(|v| best = Some(best.map_or(v, |b| b.max(v))))
                }
                Some(v) => {
                    if let Some(x) = num(&v) {
                        best = Some(best.map_or(x, |b| b.max(x)));
                    }
                }
                None => {}
            }
        }
    }
    best
}

/// A field of `fit.json`, named in the error when missing.
fn field<'a>(j: &'a serde_json::Value, path: &Path, pointer: &str) -> Result<&'a serde_json::Value> {
    j.pointer(pointer).filter(|v| !v.is_null()).ok_or_else(|| {
        Error::Input(format!(
            "{}: no field {} in fit.json: not the output folder of a finished jkrdem fit",
            path.display(),
            pointer.trim_start_matches('/').replace('/', ".")
        ))
    })
}

fn number(j: &serde_json::Value, path: &Path, pointer: &str) -> Result<f64> {
    field(j, path, pointer)?.as_f64().ok_or_else(|| {
        Error::Input(format!(
            "{}: fit.json field {} is not a number",
            path.display(),
            pointer.trim_start_matches('/').replace('/', ".")
        ))
    })
}

/// Read the set of a fit's output folder (`fit.json`): the known particle and
/// partner at the chosen modulus, the fitted `alpha` and surface energy, the break
/// rule, and the resistances the fit study gave (reduced with it; jkrdem's defaults
/// where it gave none). The fitted pair is the particle and its partner; for a wall
/// fit the particle-particle law is assumed to share its surface energy and damping
/// (`pp_surface_energy` overrides the surface energy).
pub fn from_fit(dir: &Path, which: Which, pp_surface_energy: Option<f64>) -> Result<ExportSource> {
    let file = dir.join("fit.json");
    let text = std::fs::read_to_string(&file).map_err(|e| {
        Error::Input(format!("cannot read {}: {e} (a fit's output folder holds fit.json)", file.display()))
    })?;
    let j: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| Error::Input(format!("{}: not JSON: {e}", file.display())))?;
    let known: crate::contact::Particle = serde_json::from_value(field(&j, &file, "/known/particle")?.clone())
        .map_err(|e| Error::Input(format!("{}: known.particle: {e}", file.display())))?;
    let partner: Partner = serde_json::from_value(field(&j, &file, "/known/partner")?.clone())
        .map_err(|e| Error::Input(format!("{}: known.partner: {e}", file.display())))?;
    let rule: BreakRule = serde_json::from_value(field(&j, &file, "/known/rule")?.clone())
        .map_err(|e| Error::Input(format!("{}: known.rule: {e}", file.display())))?;
    let alpha = number(&j, &file, "/derived/alpha")?;
    let mut gamma = number(&j, &file, "/derived/surface_energy")?;
    let lambda = j.pointer("/derived/lambda").and_then(|v| v.as_f64());
    let mut particle = Particle::new(known.radius, known.density, known.youngs, known.poisson)?;
    let mut partner = partner;
    let mut notes = vec![];
    let res_key = match (which, lambda) {
        (Which::Real, Some(l)) => {
            gamma = number(&j, &file, "/derived/real_surface_energy")?;
            particle.youngs /= l;
            if let Partner::Wall { youngs, poisson } = partner {
                partner = Partner::Wall { youngs: youngs / l, poisson };
            }
            "/derived/real_resistances"
        }
        (Which::Real, None) => {
            notes.push("the fit gives no real modulus: its set at the chosen modulus is exported".into());
            "/derived/real_resistances"
        }
        (Which::Reduced, Some(_)) => "/derived/reduced_resistances",
        (Which::Reduced, None) => "/derived/real_resistances",
    };
    let mut res = Resistance::default();
    let fr = j.pointer(&format!("{res_key}/friction")).and_then(|v| v.as_f64());
    let th = j.pointer(&format!("{res_key}/rolling")).and_then(|v| v.as_f64());
    match fr {
        Some(m) => res.mu = m,
        None => notes.push(format!("the fit study gives no friction: jkrdem's default mu = {}", res.mu)),
    }
    match th {
        Some(t) => res.theta_crit = t,
        None => notes
            .push(format!("the fit study gives no rolling angle: jkrdem's default theta_crit = {}", res.theta_crit)),
    }
    let max_speed = j
        .pointer("/data/v_in")
        .and_then(|v| v.as_array())
        .map(|a| a.iter().filter_map(|x| x.as_f64()).fold(0.0, f64::max))
        .filter(|v| *v > 0.0);
    let mut laws = vec![];
    let fitted = law_of(&particle, &partner, gamma, alpha, rule, res)?;
    if matches!(partner, Partner::Particle) {
        laws.push(typed_pp(fitted, &particle, None));
    } else {
        let (g, assumed) = match pp_surface_energy {
            Some(g) => {
                let g = crate::error::check::positive("--pp-surface-energy", g)?;
                (g, Some(format!("particle-particle surface energy {g} J/m^2 from --pp-surface-energy; damping and resistances as fitted on the wall")))
            }
            None => (gamma, Some("the fit is of particle-wall impacts: the particle-particle law takes the fitted surface energy and damping (pass --pp-surface-energy to set its surface energy)".into())),
        };
        laws.push(typed_pp(law_of(&particle, &Partner::Particle, g, alpha, rule, res)?, &particle, assumed));
        laws.push(typed_pw(fitted, &particle));
    }
    Ok(ExportSource {
        path: dir.to_path_buf(),
        origin: "fit folder",
        which,
        particle,
        laws,
        max_speed,
        relative_max_speed: None,
        reduction: lambda.filter(|_| which == Which::Reduced).map(|l| ("fit (sticking scaling)".to_string(), l)),
        notes,
    })
}

/// Put `--pp-surface-energy` into the particle-particle law of a study's set, where the
/// study does not give that law itself (else refused).
pub(crate) fn with_pp_surface_energy(s: &mut ExportSource, pp_surface_energy: Option<f64>) -> Result<()> {
    if let Some(g) = pp_surface_energy {
        let g = crate::error::check::positive("--pp-surface-energy", g)?;
        let pp = &mut s.laws[0];
        if pp.assumed.is_none() {
            return Err(InvalidParam::new(
                "--pp-surface-energy",
                g,
                "absent here: the study file gives the particle-particle law itself",
            )
            .into());
        }
        pp.law.pair.surface_energy = g;
        pp.assumed = Some(format!("particle-particle surface energy {g} J/m^2 from --pp-surface-energy"));
    }
    Ok(())
}
