//! The reduction study (`kind = "reduce"`): for each reduction law and factor
//! `lambda`, the observables of a scene beside the real-property run, their error,
//! and the cost; the largest reduction that meets a tolerance; and the stability of
//! the integrator as its step grows.
//!
//! Scene: binary impacts (`[impacts]`): e(v) on a grid of speeds and the sticking
//! velocity. The error of a reduced run is `max(max_v |e_r(v) - e(v)|, |v_s,r / v_s - 1|)`.
//! Impacts are deterministic, so there is no seed-to-seed spread to measure errors in.
//! The cost of a DEM run at a fixed time-step factor `f_c` scales with `1 / t_c`,
//! `t_c = r (rho^2 / (E^2 U))^(1/5)` (model.md §4): the speed-up is `t_c(E_r) / t_c(E)
//! = lambda^(-2/5)`, whatever the law; the measured contact time is reported beside it.

use super::file::StudyFile;
use super::kind::{RunOptions, Study, StudyOutcome};
use super::sections::{ContactSection, IntegratorSection, PackingSections, ParticleSection, PartnerSection};
use crate::contact::reduction::{MaterialSet, Reduced, Reduction, ReductionLaw};
use crate::contact::{Particle, Partner};
use crate::error::{check, InvalidParam, Result};
use crate::io::{table, OutputDir, Provenance};
use crate::observe::Observer;
use crate::report::chart::{Chart, Series, Style};
use crate::scene::impact::batch::{grid, sweep};
use crate::scene::impact::sticking::{sticking_velocity, DEFAULT_REL_TOL};
use crate::scene::impact::{Impact, ImpactModel, Integrator};
use crate::scene::packing::{DepositionParams, RunParams, StructureParams};
use serde::{Deserialize, Serialize};
use serde_json::json;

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
    /// The packing scene's seeds (`[packing] seeds = [...]`); the deposition is the
    /// `[particle]`, `[partner]`, `[contact]`, `[deposition]`, `[run]`, `[structure]`
    /// sections, with real properties (see [`super::reduce_packing`]).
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

/// One (law, lambda) row of the results.
#[derive(Debug, Clone, Serialize)]
pub struct ReduceRow {
    /// Law name.
    pub law: &'static str,
    /// Factor.
    pub lambda: f64,
    /// Speed-up of a fixed-`f_c` DEM run: `lambda^(-2/5)`.
    pub speedup: f64,
    /// Measured contact-time ratio at the highest speed (reduced / real).
    pub contact_time_ratio: f64,
    /// `max_v |e_r - e|`.
    pub error_restitution: f64,
    /// `|v_s,r / v_s - 1|`.
    pub error_sticking: f64,
    /// The larger of the two.
    pub error: f64,
    /// Largest overlap / radius at the highest speed.
    pub max_relative_overlap: f64,
    /// Sticking velocity \[m/s\].
    pub sticking_velocity: f64,
    /// Wall time of the run \[s\].
    pub wall_time_s: f64,
    /// Integration steps of the run (the impact engine works in scaled units, so this
    /// does not change with lambda).
    pub steps: u64,
}

struct Plan {
    particle: Particle,
    partner: Partner,
    contact: ContactSection,
    integ: Integrator,
    laws: Vec<ReductionLaw>,
    lambdas: Vec<f64>,
    tolerance: f64,
    overlap_limit: f64,
    real: MaterialSet,
    speeds_rel: Vec<f64>,
    stability: Vec<f64>,
}

impl ReduceStudy {
    fn plan(&self) -> Result<Plan> {
        let missing = |f: &str| InvalidParam::new(f, "missing", "needed with [impacts]");
        let ps = self.particle.as_ref().ok_or_else(|| missing("particle"))?;
        let ws = self.partner.as_ref().ok_or_else(|| missing("partner"))?;
        let contact = self.contact.ok_or_else(|| missing("contact"))?;
        let model = super::sections::impact_model(ps, ws, &contact, "reduce")?;
        let (particle, partner) = (model.particle, model.partner);
        let integ = IntegratorSection::build(self.integrator.as_ref())?;
        let r = &self.reduce;
        let sec = |e: InvalidParam| e.in_section("reduce");
        let Common { laws, lambdas, overlap_limit, .. } = self.common()?;
        let tolerance = check::positive("tolerance", r.tolerance.unwrap_or(0.01)).map_err(sec)?;
        let res = contact.resistance()?;
        let (friction, rolling_angle) = (res.mu, res.theta_crit);
        let wall_youngs = match partner {
            Partner::Wall { youngs, .. } => Some(youngs),
            _ => None,
        };
        let real = MaterialSet {
            youngs: particle.youngs,
            wall_youngs,
            surface_energy: contact.surface_energy()?,
            friction,
            rolling_angle,
            rolling_stiffness: 1.0,
        };
        let default_impacts = ImpactSceneSpec { from: None, to: None, count: None };
        let i = self.impacts.as_ref().unwrap_or(&default_impacts);
        let isec = |e: InvalidParam| e.in_section("impacts");
        let from = check::positive("from", i.from.unwrap_or(0.5)).map_err(isec)?;
        let to = check::positive("to", i.to.unwrap_or(100.0)).map_err(isec)?;
        if to <= from {
            return Err(InvalidParam::new("impacts.to", to, format!("> impacts.from = {from}")).into());
        }
        let count = i.count.unwrap_or(60);
        if !(2..=100_000).contains(&count) {
            return Err(InvalidParam::new("impacts.count", count, "in [2, 100000]").into());
        }
        let stability = match self.stability.as_ref().and_then(|s| s.steps.as_ref()) {
            None => vec![],
            Some(steps) => {
                for &h in steps {
                    check::positive("steps", h).map_err(|e| e.in_section("stability"))?;
                }
                steps.clone()
            }
        };
        Ok(Plan {
            particle,
            partner,
            contact,
            integ,
            laws,
            lambdas,
            tolerance,
            overlap_limit,
            real,
            speeds_rel: grid(from, to, count, true),
            stability,
        })
    }
}

impl Plan {
    fn model(&self, set: &MaterialSet) -> Result<ImpactModel> {
        let particle = Particle { youngs: set.youngs, ..self.particle };
        let partner = match (self.partner, set.wall_youngs) {
            (Partner::Wall { poisson, .. }, Some(e)) => Partner::Wall { youngs: e, poisson },
            (p, _) => p,
        };
        let damping = self.contact.damping()?;
        Ok(ImpactModel::new(particle, partner, set.surface_energy, damping, self.contact.break_rule)?)
    }

    /// Run one parameter set over the speeds: (impacts, sticking velocity, wall time).
    fn run_set(&self, set: &MaterialSet, speeds: &[f64], integ: &Integrator) -> Result<(Vec<Impact>, f64, f64)> {
        let t0 = std::time::Instant::now();
        let m = self.model(set)?;
        let vs = sticking_velocity(&m, integ, DEFAULT_REL_TOL)?;
        let imp = sweep(&m, speeds, integ)?;
        Ok((imp, vs, t0.elapsed().as_secs_f64()))
    }
}

/// What one scene of a reduction study produced: files to write, JSON, summary text.
struct Part {
    files: Vec<(String, Vec<u8>)>,
    json: serde_json::Value,
    text: String,
}

/// A checked reduction study: its scenes, settings and provenance.
pub struct ReducePlan {
    impacts: Option<Plan>,
    packing: Option<super::reduce_packing::PackingScene>,
    common: Common,
    time_step_factors: Vec<f64>,
    prov: Provenance,
}

/// Plan a reduction study file: every scene's inputs checked, nothing run.
pub fn plan(file: &StudyFile, _opts: &RunOptions) -> Result<Box<dyn Study>> {
    let study: ReduceStudy = file.parse()?;
    if study.impacts.is_none() && study.packing.is_none() {
        return Err(
            InvalidParam::new("impacts/packing", "missing", "at least one scene: [impacts] or [packing]").into()
        );
    }
    let impacts = if study.impacts.is_some() { Some(study.plan()?) } else { None };
    let packing = study.packing_scene()?;
    let common = study.common()?;
    let mut options = serde_json::Map::new();
    if let Some(p) = &impacts {
        options.insert("impacts".into(), super::sweep::contact_options(&p.model(&p.real)?, &p.integ));
    }
    if let Some(p) = &packing {
        options.insert("packing".into(), super::packing::contact_options(&p.base));
    }
    let seeds = packing.as_ref().map(|p| p.seeds.clone()).unwrap_or_default();
    let prov = file.provenance(serde_json::Value::Object(options), seeds)?;
    let time_step_factors = study.stability.as_ref().and_then(|s| s.time_step_factors.clone()).unwrap_or_default();
    Ok(Box::new(ReducePlan { impacts, packing, common, time_step_factors, prov }))
}

impl Study for ReducePlan {
    /// Every scene is computed first, then every file is written atomically.
    fn run(&self, out: &OutputDir, obs: &dyn Observer) -> Result<StudyOutcome> {
        let prov = &self.prov;
        let mut parts = Vec::new();
        if let Some(p) = &self.impacts {
            parts.push(("impacts", impact_part(p, prov, obs)?));
        }
        if let Some(p) = &self.packing {
            parts.push(("packing", packing_part(p, &self.common, &self.time_step_factors, prov, obs)?));
        }
        let mut files = Vec::new();
        let mut summary = serde_json::Map::new();
        summary.insert(
            "provenance".into(),
            serde_json::to_value(prov).map_err(|e| crate::Error::Report(format!("provenance: {e}")))?,
        );
        let mut text = Vec::new();
        for (name, part) in parts {
            for (f, bytes) in &part.files {
                files.push(out.write(f, bytes)?);
            }
            summary.insert(name.into(), part.json);
            text.push(format!("{name}:\n{}", part.text));
        }
        files.push(out.write_json("reduce.json", &serde_json::Value::Object(summary))?);
        Ok(StudyOutcome { output: out.path().to_path_buf(), files, summary: text.join("\n") })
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
    pub fn packing_scene(&self) -> Result<Option<super::reduce_packing::PackingScene>> {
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
                Some(super::reduce_packing::PackingScene::new(sections.build()?, seeds.seeds.clone())?)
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

/// The impact scene: every law and factor against the real run.
fn impact_part(plan: &Plan, prov: &Provenance, obs: &dyn Observer) -> Result<Part> {
    let real_model = plan.model(&plan.real)?;
    let v_s_real = sticking_velocity(&real_model, &plan.integ, DEFAULT_REL_TOL)?;
    let speeds: Vec<f64> = plan.speeds_rel.iter().map(|k| k * v_s_real).collect();
    let (real_imp, _, real_wall) = plan.run_set(&plan.real, &speeds, &plan.integ)?;
    let radius = plan.particle.radius;

    let mut rows = Vec::new();
    let mut records: Vec<Reduced> = Vec::new();
    obs.begin("reduced impact sets", (plan.laws.len() * plan.lambdas.len()) as u64);
    for &law in &plan.laws {
        for &lambda in &plan.lambdas {
            if obs.cancelled() {
                return Err(crate::Error::Cancelled);
            }
            obs.advance(1);
            let red = Reduction::new(law, lambda)?.apply(&plan.real);
            let (imp, vs, wall) = plan.run_set(&red.set, &speeds, &plan.integ)?;
            let err_e = imp.iter().zip(&real_imp).map(|(a, b)| (a.e - b.e).abs()).fold(0.0, f64::max);
            let err_s = (vs / v_s_real - 1.0).abs();
            let (top, top_real) = (imp.last().copied(), real_imp.last().copied());
            let ct_ratio = match (top, top_real) {
                (Some(a), Some(b)) if !a.stuck && !b.stuck => a.contact_time / b.contact_time,
                _ => f64::NAN,
            };
            rows.push(ReduceRow {
                law: law.name(),
                lambda,
                speedup: lambda.powf(-0.4),
                contact_time_ratio: ct_ratio,
                error_restitution: err_e,
                error_sticking: err_s,
                error: err_e.max(err_s),
                max_relative_overlap: top.map(|t| t.max_overlap / radius).unwrap_or(f64::NAN),
                sticking_velocity: vs,
                wall_time_s: if lambda == 1.0 { real_wall.min(wall) } else { wall },
                steps: imp.iter().map(|i| i.steps).sum(),
            });
            records.push(red);
        }
    }
    let answer = answer(&rows, &plan.laws, plan.tolerance, plan.overlap_limit);

    let csv = table::render_records(Some(prov), &rows)?;
    let mut files = vec![("reduce.csv".to_string(), csv.into_bytes())];

    // Stability sweep of the integrator step on the real-property impacts.
    let stability = stability_sweep(plan, &speeds)?;
    if !stability.is_empty() {
        let rows_s: Vec<Vec<f64>> = stability.iter().map(|s| vec![s.step, s.error.unwrap_or(f64::NAN)]).collect();
        files.push(("stability.csv".into(), table::render(Some(prov), &["step", "error"], &rows_s).into_bytes()));
        let pts: Vec<(f64, f64)> = stability.iter().filter_map(|s| s.error.map(|e| (s.step, e.max(1e-16)))).collect();
        let mut series = vec![Series::new("max |e - e_ref| (reference: step / 16)", pts, Style::Line)];
        if let Some(f) = stability.iter().find(|s| s.failure.is_some()) {
            series.push(Series::new(format!("failure at step {}", f.step), vec![(f.step, 1.0)], Style::Points));
        }
        let chart = Chart {
            title: "Impact integrator: error against step, up to failure".into(),
            x_label: "step parameter h".into(),
            y_label: "max |e - e_ref|".into(),
            log_x: true,
            log_y: true,
            series,
        };
        files.push(("stability.svg".into(), chart.to_svg(Some(prov))?.into_bytes()));
    }

    // Trade-off chart: error against speed-up, one line per law.
    let series: Vec<Series> = plan
        .laws
        .iter()
        .map(|l| {
            let pts = rows
                .iter()
                .filter(|r| r.law == l.name() && r.lambda < 1.0)
                .map(|r| (r.speedup, r.error.max(1e-12)))
                .collect();
            Series::new(l.name(), pts, Style::Line)
        })
        .chain(std::iter::once(Series::new(
            format!("tolerance {}", plan.tolerance),
            vec![(1.0, plan.tolerance), (plan.lambdas.last().copied().unwrap_or(1.0).powf(-0.4), plan.tolerance)],
            Style::Dashed,
        )))
        .collect();
    let chart = Chart {
        title: "Stiffness reduction: error against speed-up (floor 1e-12)".into(),
        x_label: "speed-up lambda^(-2/5)".into(),
        y_label: "error: max(|de|, |dv_s|/v_s)".into(),
        log_x: true,
        log_y: true,
        series,
    };
    files.push(("tradeoff.svg".into(), chart.to_svg(Some(prov))?.into_bytes()));

    let summary = json!({
        "real_sticking_velocity": v_s_real,
        "speeds_over_sticking_velocity": plan.speeds_rel,
        "tolerance": plan.tolerance,
        "overlap_limit": plan.overlap_limit,
        "rows": rows,
        "answer": answer,
        "reductions": records,
        "stability": stability,
    });
    let text = answer
        .iter()
        .map(|a| answer_line(a.law, a.smallest_lambda, a.smallest_lambda.map(|l| l.powf(-0.4)), "", &a.first_failure))
        .collect::<Vec<_>>()
        .join("\n");
    Ok(Part { files, json: summary, text })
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

/// For one law: the largest reduction meeting the tolerance.
#[derive(Debug, Clone, Serialize)]
pub struct Answer {
    /// Law name.
    pub law: &'static str,
    /// Smallest tested lambda such that it and every larger tested lambda meet both the
    /// error tolerance and the overlap limit; `None` if even the mildest reduction fails.
    pub smallest_lambda: Option<f64>,
    /// Its error.
    pub error: Option<f64>,
    /// The first failing lambda below it and why (the evidence of the limit).
    pub first_failure: Option<(f64, String)>,
}

/// The largest safe reduction per law (rows sorted by decreasing lambda per law): every
/// tested lambda down to it has `error <= tol` and `max_relative_overlap <= overlap_limit`.
pub fn answer(rows: &[ReduceRow], laws: &[ReductionLaw], tol: f64, overlap_limit: f64) -> Vec<Answer> {
    laws.iter()
        .map(|l| {
            let mut best = None;
            let mut fail = None;
            for r in rows.iter().filter(|r| r.law == l.name() && r.lambda < 1.0) {
                let why = if r.error.is_nan() || r.error > tol {
                    Some(format!("error {:.3e} > tolerance {tol}", r.error))
                } else if r.max_relative_overlap.is_nan() || r.max_relative_overlap > overlap_limit {
                    Some(format!("overlap/radius {:.4} > limit {overlap_limit}", r.max_relative_overlap))
                } else {
                    None
                };
                match why {
                    None => best = Some((r.lambda, r.error)),
                    Some(w) => {
                        fail = Some((r.lambda, w));
                        break;
                    }
                }
            }
            Answer { law: l.name(), smallest_lambda: best.map(|b| b.0), error: best.map(|b| b.1), first_failure: fail }
        })
        .collect()
}

/// One step of the stability sweep.
#[derive(Debug, Clone, Serialize)]
pub struct StabilityPoint {
    /// Step parameter.
    pub step: f64,
    /// `max |e - e_ref|` against a 16 times smaller step, if the run succeeded.
    pub error: Option<f64>,
    /// The engine's diagnosis, if it failed.
    pub failure: Option<String>,
}

fn stability_sweep(plan: &Plan, speeds: &[f64]) -> Result<Vec<StabilityPoint>> {
    let mut steps = plan.stability.clone();
    steps.sort_by(|a, b| a.total_cmp(b));
    let mut out = Vec::new();
    for h in steps {
        let fine = Integrator { step: h / 16.0, ..plan.integ };
        let integ = Integrator { step: h, ..plan.integ };
        let m = plan.model(&plan.real)?;
        let refe = sweep(&m, speeds, &fine)?;
        match sweep(&m, speeds, &integ) {
            Ok(r) => {
                let err = r.iter().zip(&refe).map(|(a, b)| (a.e - b.e).abs()).fold(0.0, f64::max);
                out.push(StabilityPoint { step: h, error: Some(err), failure: None });
            }
            Err(e) => {
                out.push(StabilityPoint { step: h, error: None, failure: Some(e.to_string()) });
                break;
            }
        }
    }
    Ok(out)
}

/// The answer of the packing scene for one law.
#[derive(Debug, Clone, Serialize)]
pub struct PackingAnswer {
    /// Law name.
    pub law: &'static str,
    /// Smallest tested lambda such that it and every larger tested lambda keep the packing
    /// fraction and coordination number within the tolerance (in real seed-to-seed sd),
    /// the final overlaps within the limit, and every run settled.
    pub smallest_lambda: Option<f64>,
    /// Measured speed-up in steps there.
    pub speedup_steps: Option<f64>,
    /// The first failing lambda and why.
    pub first_failure: Option<(f64, String)>,
}

/// The packing answer per law (rows per law in decreasing lambda).
pub fn packing_answer(
    rows: &[super::reduce_packing::PackingRow],
    laws: &[ReductionLaw],
    tol: f64,
    overlap_limit: f64,
) -> Vec<PackingAnswer> {
    laws.iter()
        .map(|l| {
            let (mut best, mut fail) = (None, None);
            for r in rows.iter().filter(|r| r.law == l.name() && r.lambda < 1.0) {
                let why = if !r.settled {
                    Some("a run did not settle".to_string())
                } else if r.error_packing_fraction.is_nan() || r.error_packing_fraction > tol {
                    Some(format!("packing fraction off by {:.2} sd > {tol}", r.error_packing_fraction))
                } else if r.error_coordination.is_nan() || r.error_coordination > tol {
                    Some(format!("coordination number off by {:.2} sd > {tol}", r.error_coordination))
                } else if r.max_relative_overlap > overlap_limit {
                    Some(format!("overlap/radius {:.4} > limit {overlap_limit}", r.max_relative_overlap))
                } else {
                    None
                };
                match why {
                    None => best = Some((r.lambda, r.speedup_steps)),
                    Some(w) => {
                        fail = Some((r.lambda, w));
                        break;
                    }
                }
            }
            PackingAnswer {
                law: l.name(),
                smallest_lambda: best.map(|b| b.0),
                speedup_steps: best.map(|b| b.1),
                first_failure: fail,
            }
        })
        .collect()
}

/// One point of the packing time-step sweep.
#[derive(Debug, Clone, Serialize)]
pub struct PackingStability {
    /// Time-step factor `f_c`.
    pub time_step_factor: f64,
    /// Packing fraction and coordination number, if the run succeeded.
    pub result: Option<(f64, f64)>,
    /// Steps, if it succeeded.
    pub steps: Option<u64>,
    /// The engine's diagnosis, if it failed.
    pub failure: Option<String>,
}

/// The packing scene: every law and factor over the seeds, against the real runs.
fn packing_part(
    scene: &super::reduce_packing::PackingScene,
    c: &Common,
    factors: &[f64],
    prov: &Provenance,
    obs: &dyn Observer,
) -> Result<Part> {
    use super::reduce_packing::{compare, run_one};
    for &f in factors {
        if !(f.is_finite() && f > 0.0 && f <= 0.5) {
            return Err(InvalidParam::new("stability.time_step_factors", f, "in (0, 0.5]").into());
        }
    }
    let compared = compare(scene, &c.laws, &c.lambdas, obs)?;
    let rows: Vec<super::reduce_packing::PackingRow> = compared.iter().map(|r| r.row.clone()).collect();
    let answer = packing_answer(&rows, &c.laws, c.packing_tolerance, c.overlap_limit);
    let csv = table::render_records(Some(prov), &rows)?;
    let mut files = vec![("reduce_packing.csv".to_string(), csv.into_bytes())];
    let max_speedup = rows.iter().map(|r| r.speedup_steps).fold(1.0, f64::max);
    let series: Vec<Series> = c
        .laws
        .iter()
        .map(|l| {
            let pts = rows
                .iter()
                .filter(|r| r.law == l.name() && r.lambda < 1.0)
                .map(|r| (r.speedup_steps, r.error_packing_fraction.max(r.error_coordination).max(1e-3)))
                .collect();
            Series::new(l.name(), pts, Style::Line)
        })
        .chain(std::iter::once(Series::new(
            format!("tolerance {} sd", c.packing_tolerance),
            vec![(1.0, c.packing_tolerance), (max_speedup, c.packing_tolerance)],
            Style::Dashed,
        )))
        .collect();
    let chart = Chart {
        title: "Packings: error against measured speed-up (floor 1e-3)".into(),
        x_label: "speed-up in steps (real / reduced)".into(),
        y_label: "max(|d phi|, |d Z|) / real seed-to-seed sd".into(),
        log_x: true,
        log_y: true,
        series,
    };
    files.push(("tradeoff_packing.svg".into(), chart.to_svg(Some(prov))?.into_bytes()));

    // Time-step sweep on the real-property deposition (first seed), up to the failure.
    let mut stab = Vec::new();
    let mut fs = factors.to_vec();
    fs.sort_by(f64::total_cmp);
    let real = scene.real();
    obs.begin("time-step factors", fs.len() as u64);
    for f in fs {
        obs.advance(1);
        let mut sc = scene.clone();
        sc.base.run.time_step_factor = f;
        match run_one(&sc, &real, scene.seeds[0]) {
            Ok(r) => stab.push(PackingStability {
                time_step_factor: f,
                result: Some((r.packing_fraction, r.coordination_number)),
                steps: Some(r.steps),
                failure: None,
            }),
            Err(crate::Error::Simulation(m)) => {
                stab.push(PackingStability { time_step_factor: f, result: None, steps: None, failure: Some(m) });
                break;
            }
            Err(e) => return Err(e),
        }
    }
    if let Some(first) = stab.first().and_then(|s| s.result) {
        let pts: Vec<(f64, f64)> = stab
            .iter()
            .filter_map(|s| s.result.map(|(p, _)| (s.time_step_factor, (p - first.0).abs().max(1e-6))))
            .collect();
        let mut series = vec![Series::new("|phi - phi(smallest f_c)|", pts, Style::Line)];
        if let Some(f) = stab.iter().find(|s| s.failure.is_some()) {
            series.push(Series::new(
                format!("failure at f_c = {}", f.time_step_factor),
                vec![(f.time_step_factor, 0.1)],
                Style::Points,
            ));
        }
        let chart = Chart {
            title: "Packing: error against time-step factor, up to failure (floor 1e-6)".into(),
            x_label: "time-step factor f_c".into(),
            y_label: "|d phi|".into(),
            log_x: true,
            log_y: true,
            series,
        };
        files.push(("stability_packing.svg".into(), chart.to_svg(Some(prov))?.into_bytes()));
    }
    let text = answer
        .iter()
        .map(|a| answer_line(a.law, a.smallest_lambda, a.speedup_steps, " in steps", &a.first_failure))
        .collect::<Vec<_>>()
        .join("\n");
    let json = json!({
        "tolerance_sd": c.packing_tolerance,
        "overlap_limit": c.overlap_limit,
        "seeds": scene.seeds,
        "rows": compared,
        "answer": answer,
        "stability": stab,
    });
    Ok(Part { files, json, text })
}
