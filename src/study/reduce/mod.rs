//! The reduction study (`kind = "reduce"`): for each reduction law and factor
//! `lambda`, the observables of a scene beside the real-property run, their error,
//! and the cost; the largest reduction that meets a tolerance; and the stability of
//! the integrator as its step grows.
//!
//! Scenes: binary impacts (`[impacts]`): e(v) on a grid of speeds and the sticking
//! velocity. The error of a reduced run is `max(max_v |e_r(v) - e(v)|, |v_s,r / v_s - 1|)`.
//! Oblique particle-wall impacts (`[oblique]`, `src/study/reduce/oblique.rs`): the tangential
//! restitution, rebound angle and spin over speeds x angles. Packings (`[packing]`).
//! With both binary scenes, a law's binary answer is the milder of the two answers
//! (both must hold).
//! Impacts are deterministic, so there is no seed-to-seed spread to measure errors in.
//! The cost of a DEM run at a fixed time-step factor `f_c` scales with `1 / t_c`,
//! `t_c = r (rho^2 / (E^2 U))^(1/5)` (model.md §4): the speed-up is `t_c(E_r) / t_c(E)
//! = lambda^(-2/5)`, whatever the law; the measured contact time is reported beside it.

use super::file::StudyFile;
use super::interface::{RunOptions, Study, StudyOutcome};
use super::sections::{
    ContactSection, IntegratorSection, ObliqueSection, PackingSections, ParticleSection, PartnerSection,
};
use crate::contact::reduction::{Reduction, ReductionLaw};
use crate::error::{check, InvalidParam, Result};
use crate::io::{OutputDir, Provenance};
use crate::observe::Observer;
use crate::scene::packing::{DepositionParams, RunParams, StructureParams};
use impacts::{impact_part, Plan};
use packing::packing_part;
use serde::{Deserialize, Serialize};

pub mod depositions;
mod impacts;
mod materials;
mod oblique;
mod packing;

pub use impacts::{answer, Answer, Graded, ReduceRow, StabilityPoint};
pub use oblique::{ObliquePoint, ObliqueRow};
pub use packing::{packing_answer, PackingAnswer, PackingStability};

/// The study file of a reduction study.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReduceStudy {
    /// Always `reduce`.
    pub kind: String,
    /// Names the output folder.
    pub name: String,
    /// Output folder (default `out/<name>`).
    pub output: Option<String>,
    /// The particle, with its real properties.
    pub particle: Option<ParticleSection>,
    /// What it hits (real properties; an elastic wall's modulus is reduced with the
    /// particle's). In the packing scene, the floor (absent: a rigid wall).
    pub partner: Option<PartnerSection>,
    /// The real contact law; `[contact.resistance]` holds the real friction and rolling
    /// angle the laws reduce (defaults `mu = 0.3`, `theta_crit = 0.01`).
    pub contact: Option<ContactSection>,
    /// The impact integrator (optional).
    pub integrator: Option<IntegratorSection>,
    /// Laws, factors, tolerance.
    pub reduce: ReduceSpec,
    /// The impact scene (needs `[particle]`, `[partner]`, `[contact]`).
    pub impacts: Option<ImpactSceneSpec>,
    /// The oblique impact scene (needs `[particle]`, `[partner]` (a wall), `[contact]`):
    /// speeds \[m/s\], angles \[deg\], spin [rad/s], spelt as in the `oblique` kind.
    pub oblique: Option<ObliqueSection>,
    /// The packing scene's seeds (`[packing] seeds = [...]`); the deposition is the
    /// `[particle]`, `[partner]`, `[contact]`, `[deposition]`, `[run]`, `[structure]`
    /// sections, with real properties (see [`depositions`]).
    pub packing: Option<PackingSeeds>,
    /// The packing scene's injection (needed with `[packing]`).
    pub deposition: Option<DepositionParams>,
    /// The packing scene's time stepping and stopping (optional).
    pub run: Option<RunParams>,
    /// The packing scene's structure analysis (optional).
    pub structure: Option<StructureParams>,
    /// Optional stability sweeps of the time step.
    pub stability: Option<StabilitySpec>,
}

/// `[reduce]`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReduceSpec {
    /// Laws to compare (default all: none, sticking, fast, fast_limits, linear).
    pub laws: Option<Vec<ReductionLaw>>,
    /// Factors `lambda = E_r / E` in (0, 1]; 1 is always added as the reference.
    pub lambdas: Vec<f64>,
    /// Largest acceptable error (default 0.01).
    pub tolerance: Option<f64>,
    /// Packing scene: largest acceptable difference of the mean packing fraction and
    /// coordination number from the real runs, in units of the real runs' seed-to-seed
    /// standard deviation (default 2).
    pub packing_tolerance: Option<f64>,
    /// Largest acceptable overlap / radius at the highest speed (default 0.05: JKR is a
    /// small-strain theory, and deep overlaps make spurious multi-body contacts).
    pub overlap_limit: Option<f64>,
}

/// `[packing]`: the seeds of the packing scene.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PackingSeeds {
    /// Seeds, at least 2 (the real runs' seed-to-seed spread is the error unit).
    pub seeds: Vec<u64>,
}

/// `[impacts]`: speeds in units of the real sticking velocity.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImpactSceneSpec {
    /// Lowest speed / real sticking velocity (default 0.5).
    pub from: Option<f64>,
    /// Highest speed / real sticking velocity (default 100).
    pub to: Option<f64>,
    /// Number of speeds, log spaced (default 60).
    pub count: Option<usize>,
}

/// `[stability]`: integrator step parameters to try, on the real-property impacts.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StabilitySpec {
    /// Impact integrator step parameters `h` (> 0; the default integrator uses 0.2),
    /// tried in increasing order until the engine reports a failure.
    pub steps: Option<Vec<f64>>,
    /// Packing time-step factors `f_c` (`dt = f_c t_c`), tried in increasing order on the
    /// real-property deposition (first seed) until the engine reports a failure.
    pub time_step_factors: Option<Vec<f64>>,
}

/// What one scene of a reduction study produced: files to write, JSON, summary text.
struct Part {
    files: Vec<(String, Vec<u8>)>,
    json: serde_json::Value,
    text: String,
    /// A binary scene's answer per law (combined across the binary scenes).
    answers: Option<Vec<Answer>>,
}

/// A checked reduction study: its scenes, settings and provenance.
pub struct ReducePlan {
    impacts: Option<Plan>,
    oblique: Option<oblique::ObliquePlan>,
    packing: Option<depositions::PackingScene>,
    common: Common,
    time_step_factors: Vec<f64>,
    prov: Provenance,
}

/// Plan a reduction study file: every scene's inputs checked, nothing run.
pub fn plan(file: &StudyFile, opts: &RunOptions) -> Result<Box<dyn Study>> {
    let study: ReduceStudy = file.parse()?;
    if study.impacts.is_none() && study.oblique.is_none() && study.packing.is_none() {
        return Err(InvalidParam::new(
            "impacts/oblique/packing",
            "missing",
            "at least one scene: [impacts], [oblique] or [packing]",
        )
        .into());
    }
    let impacts = if study.impacts.is_some() { Some(study.plan()?) } else { None };
    let oblique = study.oblique_plan()?;
    let packing = study.packing_scene()?;
    if let Some(p) = &packing {
        crate::study::shared::check_size(&p.base, p.seeds.len().min(rayon::current_num_threads()), opts)?;
    }
    let common = study.common()?;
    let mut options = serde_json::Map::new();
    if let Some(p) = &impacts {
        options
            .insert("impacts".into(), crate::study::shared::impact_contact_options(&p.m.model(&p.m.real)?, &p.m.integ));
    }
    if let Some(p) = &oblique {
        let mut o = crate::study::shared::impact_contact_options(&p.m.model(&p.m.real)?, &p.m.integ);
        o["resistance"] = serde_json::to_value(p.m.resistance).map_err(|e| crate::Error::Report(e.to_string()))?;
        o["scene"] = "oblique particle-wall, docs/oblique.md".into();
        options.insert("oblique".into(), o);
    }
    if let Some(p) = &packing {
        options.insert("packing".into(), crate::study::shared::packing_contact_options(&p.base));
    }
    let seeds = packing.as_ref().map(|p| p.seeds.clone()).unwrap_or_default();
    let prov = file.provenance(serde_json::Value::Object(options), seeds)?;
    let time_step_factors = study.stability.as_ref().and_then(|s| s.time_step_factors.clone()).unwrap_or_default();
    for &f in &time_step_factors {
        if !(f.is_finite() && f > 0.0 && f <= 0.5) {
            return Err(InvalidParam::new("stability.time_step_factors", f, "in (0, 0.5]").into());
        }
    }
    crate::error::check::distinct("stability.time_step_factors", &time_step_factors)?;
    if let Some(p) = &study.packing {
        let seeds: Vec<f64> = p.seeds.iter().map(|&s| s as f64).collect();
        crate::error::check::distinct("packing.seeds", &seeds)?;
    }
    Ok(Box::new(ReducePlan { impacts, oblique, packing, common, time_step_factors, prov }))
}

impl Study for ReducePlan {
    fn work(&self) -> super::work::Work {
        use super::work::Work;
        let c = &self.common;
        let reduced: Vec<(ReductionLaw, f64)> =
            c.laws.iter().flat_map(|&l| c.lambdas.iter().filter(|&&x| x != 1.0).map(move |&x| (l, x))).collect();
        let sets = 1 + reduced.len();
        let mut w = Work::default();
        if let Some(p) = &self.impacts {
            let n = sets * p.speeds_rel.len();
            w.add(Work {
                what: format!("impacts: {sets} sets x {} speeds = {n} impacts and a step sweep", p.speeds_rel.len()),
                impacts: n as u64,
                memory: n as f64 * super::budget::BYTES_PER_IMPACT,
                ..Work::default()
            });
        }
        if let Some(p) = &self.oblique {
            let n = sets * p.grid.speeds.len() * p.grid.angles.len();
            w.add(Work {
                what: format!("oblique: {n} impacts"),
                impacts: n as u64,
                memory: n as f64 * super::budget::BYTES_PER_IMPACT,
                ..Work::default()
            });
        }
        if let Some(p) = &self.packing {
            let seeds = p.seeds.len() as u64;
            let mut d = Work::named(format!(
                "packing: {sets} sets x {seeds} seeds + {} time-step factors = {} depositions of {} spheres",
                self.time_step_factors.len(),
                sets as u64 * seeds + self.time_step_factors.len() as u64,
                p.base.deposition.count
            ));
            let real = p.real();
            d.add_depositions(&p.base, seeds);
            for &(law, lambda) in &reduced {
                if let Ok(r) = Reduction::new(law, lambda) {
                    d.add_depositions(&p.spec(&r.apply(&real).set, p.seeds[0]), seeds);
                }
            }
            for &f in &self.time_step_factors {
                let mut cfg = p.base.clone();
                cfg.run.time_step_factor = f;
                d.add_depositions(&cfg, 1);
            }
            d.memory = seeds.min(rayon::current_num_threads() as u64) as f64
                * p.base.deposition.count as f64
                * super::budget::BYTES_PER_PARTICLE;
            w.add(d);
        }
        w
    }

    /// Every scene is computed first, then every file is written atomically.
    fn run(&self, out: &OutputDir, obs: &dyn Observer) -> Result<StudyOutcome> {
        let prov = &self.prov;
        let mut parts = Vec::new();
        if let Some(p) = &self.impacts {
            parts.push(("impacts", impact_part(p, prov, obs)?));
        }
        if let Some(p) = &self.oblique {
            parts.push(("oblique", oblique::oblique_part(p, prov, obs)?));
        }
        if let Some(p) = &self.packing {
            parts.push(("packing", packing_part(p, &self.common, &self.time_step_factors, out.path(), prov, obs)?));
        }
        let mut files = Vec::new();
        let mut summary = serde_json::Map::new();
        summary.insert(
            "provenance".into(),
            serde_json::to_value(prov).map_err(|e| crate::Error::Report(format!("provenance: {e}")))?,
        );
        let mut text = Vec::new();
        let binary: Vec<&Vec<Answer>> = parts.iter().filter_map(|(_, p)| p.answers.as_ref()).collect();
        if let [a, b] = binary[..] {
            let both = binary_answer(a, b);
            text.push(format!("impacts and oblique (both must hold):\n{}", both.1));
            summary.insert("binary_answer".into(), both.0);
        }
        for (name, part) in parts {
            for (f, bytes) in &part.files {
                files.push(out.write(f, bytes)?);
            }
            summary.insert(name.into(), part.json);
            text.push(format!("{name}:\n{}", part.text));
        }
        files.push(out.write_json("reduce.json", &serde_json::Value::Object(summary))?);
        Ok(StudyOutcome { output: out.path().to_path_buf(), files, summary: text.join("\n"), warnings: vec![] })
    }
}

/// The settings every scene shares.
pub struct Common {
    /// Laws.
    pub laws: Vec<ReductionLaw>,
    /// Factors, 1 first, decreasing.
    pub lambdas: Vec<f64>,
    /// Packing tolerance in units of the real runs' seed-to-seed sd.
    pub packing_tolerance: f64,
    /// Overlap limit.
    pub overlap_limit: f64,
}

impl ReduceStudy {
    /// The packing scene of `[packing]` and the deposition sections, if the study has one.
    pub fn packing_scene(&self) -> Result<Option<depositions::PackingScene>> {
        Ok(match &self.packing {
            Some(seeds) => {
                let missing = |f: &str| InvalidParam::new(f, "missing", "needed with [packing]");
                let sections = PackingSections {
                    particle: self.particle.as_ref().ok_or_else(|| missing("particle"))?,
                    partner: self.partner.as_ref(),
                    contact: self.contact.as_ref().ok_or_else(|| missing("contact"))?,
                    deposition: self.deposition.as_ref().ok_or_else(|| missing("deposition"))?,
                    run: self.run.as_ref(),
                    structure: self.structure.as_ref(),
                };
                Some(depositions::PackingScene::new(sections.build()?, seeds.seeds.clone())?)
            }
            None => None,
        })
    }

    fn common(&self) -> Result<Common> {
        let r = &self.reduce;
        let sec = |e: InvalidParam| e.in_section("reduce");
        let mut lambdas = vec![1.0];
        if r.lambdas.is_empty() {
            return Err(InvalidParam::new("reduce.lambdas", "[]", "at least one factor in (0, 1]").into());
        }
        crate::error::check::distinct("reduce.lambdas", &r.lambdas)?;
        for &l in &r.lambdas {
            Reduction::new(ReductionLaw::None, l).map_err(|e| e.in_section("reduce"))?;
            if !lambdas.contains(&l) {
                lambdas.push(l);
            }
        }
        lambdas.sort_by(|a, b| b.total_cmp(a));
        let laws = r.laws.clone().unwrap_or_else(|| ReductionLaw::ALL.to_vec());
        if laws.is_empty() {
            return Err(InvalidParam::new(
                "reduce.laws",
                "[]",
                "at least one of none, sticking, fast, fast_limits, linear",
            )
            .into());
        }
        Ok(Common {
            laws,
            lambdas,
            packing_tolerance: check::positive("packing_tolerance", r.packing_tolerance.unwrap_or(2.0)).map_err(sec)?,
            overlap_limit: check::positive("overlap_limit", r.overlap_limit.unwrap_or(0.05)).map_err(sec)?,
        })
    }
}

/// The binary answer of two binary scenes' answers (same laws, same order): per law the
/// milder of the two smallest safe lambdas (none if either has none); JSON and text.
fn binary_answer(a: &[Answer], b: &[Answer]) -> (serde_json::Value, String) {
    let mut lines = Vec::new();
    let rows: Vec<serde_json::Value> = a
        .iter()
        .zip(b)
        .map(|(x, y)| {
            let l = match (x.smallest_lambda, y.smallest_lambda) {
                (Some(p), Some(q)) => Some(p.max(q)),
                _ => None,
            };
            // The failure that sets the limit: the scene whose answer is the milder one.
            let limit = if y.smallest_lambda.unwrap_or(f64::INFINITY) > x.smallest_lambda.unwrap_or(f64::INFINITY) {
                y
            } else {
                x
            };
            lines.push(answer_line(x.law, l, l.map(|l| l.powf(-0.4)), "", &limit.first_failure));
            serde_json::json!({"law": x.law, "smallest_lambda": l, "impacts": x.smallest_lambda, "oblique": y.smallest_lambda})
        })
        .collect();
    (serde_json::Value::Array(rows), lines.join("\n"))
}

/// One summary line of a law's answer: its largest safe reduction and speed-up, or that
/// none is safe, with the first failure as evidence.
fn answer_line(
    law: &str,
    lambda: Option<f64>,
    speedup: Option<f64>,
    unit: &str,
    fail: &Option<(f64, String)>,
) -> String {
    match lambda {
        Some(l) => format!(
            "{law}: safe down to lambda = {l:e} (speed-up {:.2}{unit}){}",
            speedup.unwrap_or(f64::NAN),
            fail.as_ref().map(|f| format!("; at {:e}: {}", f.0, f.1)).unwrap_or_default()
        ),
        None => format!(
            "{law}: no tested reduction is safe{}",
            fail.as_ref().map(|f| format!(" (at {:e}: {})", f.0, f.1)).unwrap_or_default()
        ),
    }
}
