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

use super::file::StudyOutcome;
use super::spec::{ContactSpec, IntegratorSpec, ParticleSpec, PartnerSpec};
use crate::contact::reduction::{MaterialSet, Reduced, Reduction, ReductionLaw};
use crate::contact::{Particle, Partner};
use crate::engine::batch::{grid, sweep};
use crate::engine::sticking::{sticking_velocity, DEFAULT_REL_TOL};
use crate::error::{check, InvalidParam, Result};
use crate::io::{table, OutputDir, Provenance};
use crate::report::chart::{Chart, Series, Style};
use crate::scene::impact::{Impact, ImpactModel, Integrator};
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
    pub particle: ParticleSpec,
    /// What it hits (real properties; an elastic wall's modulus is reduced with the particle's).
    pub partner: PartnerSpec,
    /// The real contact law.
    pub contact: ContactSpec,
    /// Integrator (optional).
    pub integrator: Option<IntegratorSpec>,
    /// Laws, factors, tolerance.
    pub reduce: ReduceSpec,
    /// The impact scene.
    pub impacts: ImpactSceneSpec,
    /// Optional stability sweep of the integrator step.
    pub stability: Option<StabilitySpec>,
}

/// `[reduce]`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReduceSpec {
    /// Laws to compare (default all: none, sticking, fast, linear).
    pub laws: Option<Vec<ReductionLaw>>,
    /// Factors `lambda = E_r / E` in (0, 1]; 1 is always added as the reference.
    pub lambdas: Vec<f64>,
    /// Largest acceptable error (default 0.01).
    pub tolerance: Option<f64>,
    /// Largest acceptable overlap / radius at the highest speed (default 0.05: JKR is a
    /// small-strain theory, and deep overlaps make spurious multi-body contacts).
    pub overlap_limit: Option<f64>,
    /// Real sliding friction coefficient, recorded and reduced (default 0.3).
    pub friction: Option<f64>,
    /// Real critical rolling angle \[rad\], recorded and reduced (default 0.01).
    pub rolling_angle: Option<f64>,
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
    /// Step parameters `h` (> 0; the default integrator uses 0.2). Larger values are tried
    /// until the engine reports a failure.
    pub steps: Vec<f64>,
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
    /// Sticking velocity [m/s].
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
    contact: ContactSpec,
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
        let particle = self.particle.build()?;
        let partner = self.partner.build()?;
        self.contact.damping()?.alpha().map_err(|e| e.in_section("contact"))?;
        check::positive("surface_energy", self.contact.surface_energy).map_err(|e| e.in_section("contact"))?;
        let integ = IntegratorSpec::build(self.integrator.as_ref())?;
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
        let tolerance = check::positive("tolerance", r.tolerance.unwrap_or(0.01)).map_err(sec)?;
        let overlap_limit = check::positive("overlap_limit", r.overlap_limit.unwrap_or(0.05)).map_err(sec)?;
        let friction = check::non_negative("friction", r.friction.unwrap_or(0.3)).map_err(sec)?;
        let rolling_angle = check::non_negative("rolling_angle", r.rolling_angle.unwrap_or(0.01)).map_err(sec)?;
        let laws = r.laws.clone().unwrap_or_else(|| ReductionLaw::ALL.to_vec());
        if laws.is_empty() {
            return Err(InvalidParam::new("reduce.laws", "[]", "at least one of none, sticking, fast, linear").into());
        }
        let wall_youngs = match partner {
            Partner::Wall { youngs, .. } => Some(youngs),
            _ => None,
        };
        let real = MaterialSet {
            youngs: particle.youngs,
            wall_youngs,
            surface_energy: self.contact.surface_energy,
            friction,
            rolling_angle,
        };
        let i = &self.impacts;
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
        let stability = match &self.stability {
            None => vec![],
            Some(s) => {
                for &h in &s.steps {
                    check::positive("steps", h).map_err(|e| e.in_section("stability"))?;
                }
                s.steps.clone()
            }
        };
        Ok(Plan {
            particle,
            partner,
            contact: self.contact,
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

/// Run a reduction study from its parsed file.
pub fn run(study: &ReduceStudy, out_dir: &std::path::Path, prov_inputs: serde_json::Value) -> Result<StudyOutcome> {
    let plan = study.plan()?;
    let real_model = plan.model(&plan.real)?;
    let options = super::sweep::contact_options(&real_model, &plan.integ);
    let out = OutputDir::create(out_dir)?;
    let prov = Provenance::new("reduce", prov_inputs, options, vec![]);

    let v_s_real = sticking_velocity(&real_model, &plan.integ, DEFAULT_REL_TOL)?;
    let speeds: Vec<f64> = plan.speeds_rel.iter().map(|k| k * v_s_real).collect();
    let (real_imp, _, real_wall) = plan.run_set(&plan.real, &speeds, &plan.integ)?;
    let radius = plan.particle.radius;

    let mut rows = Vec::new();
    let mut records: Vec<Reduced> = Vec::new();
    for &law in &plan.laws {
        for &lambda in &plan.lambdas {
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

    // Tables.
    let header = [
        "law",
        "lambda",
        "speedup",
        "contact_time_ratio",
        "error_restitution",
        "error_sticking",
        "error",
        "max_relative_overlap",
        "sticking_velocity",
        "wall_time_s",
        "steps",
    ];
    let mut csv = prov.csv_comment();
    csv.push_str(&header.join(","));
    csv.push('\n');
    for r in &rows {
        csv.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{}\n",
            r.law,
            r.lambda,
            r.speedup,
            r.contact_time_ratio,
            r.error_restitution,
            r.error_sticking,
            r.error,
            r.max_relative_overlap,
            r.sticking_velocity,
            r.wall_time_s,
            r.steps
        ));
    }
    let mut files = vec![out.write("reduce.csv", csv.as_bytes())?];

    // Stability sweep of the integrator step on the real-property impacts.
    let stability = stability_sweep(&plan, &speeds)?;
    if !stability.is_empty() {
        let rows_s: Vec<Vec<f64>> = stability.iter().map(|s| vec![s.step, s.error.unwrap_or(f64::NAN)]).collect();
        files.push(out.write("stability.csv", table::render(Some(&prov), &["step", "error"], &rows_s).as_bytes())?);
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
        files.push(out.write("stability.svg", chart.to_svg(Some(&prov))?.as_bytes())?);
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
    files.push(out.write("tradeoff.svg", chart.to_svg(Some(&prov))?.as_bytes())?);

    let summary = json!({
        "provenance": prov,
        "real_sticking_velocity": v_s_real,
        "speeds_over_sticking_velocity": plan.speeds_rel,
        "tolerance": plan.tolerance,
        "overlap_limit": plan.overlap_limit,
        "rows": rows,
        "answer": answer,
        "reductions": records,
        "stability": stability,
    });
    files.push(out.write_json("reduce.json", &summary)?);
    let text = answer
        .iter()
        .map(|a| match a.smallest_lambda {
            Some(l) => format!(
                "{}: safe down to lambda = {l:e} (speed-up {:.2}){}",
                a.law,
                l.powf(-0.4),
                a.first_failure.as_ref().map(|f| format!("; at {:e}: {}", f.0, f.1)).unwrap_or_default()
            ),
            None => format!(
                "{}: no tested reduction is safe{}",
                a.law,
                a.first_failure.as_ref().map(|f| format!(" (at {:e}: {})", f.0, f.1)).unwrap_or_default()
            ),
        })
        .collect::<Vec<_>>()
        .join("\n");
    Ok(StudyOutcome { output: out.path().to_path_buf(), files, summary: text })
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
