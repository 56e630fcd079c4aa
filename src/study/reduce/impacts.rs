//! The impact scene of a reduction study: e(v) and the sticking velocity of every law
//! and factor against the real-property run, the answer per law, and the stability of
//! the impact integrator as its step grows.

use super::materials::Materials;
use super::{answer_line, ImpactSceneSpec, Part, ReduceStudy};
use crate::contact::reduction::{MaterialSet, Reduced, Reduction, ReductionLaw};
use crate::error::{check, InvalidParam, Result};
use crate::io::{table, Provenance};
use crate::observe::Observer;
use crate::report::chart::{Chart, Series, Style};
use crate::report::ticks;
use crate::scene::impact::batch::{grid, sweep};
use crate::scene::impact::sticking::{sticking_velocity, DEFAULT_REL_TOL};
use crate::scene::impact::{Impact, Integrator};
use serde::Serialize;
use serde_json::json;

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

pub(super) struct Plan {
    pub(super) m: Materials,
    pub(super) speeds_rel: Vec<f64>,
    pub(super) stability: Vec<f64>,
}

impl ReduceStudy {
    pub(super) fn plan(&self) -> Result<Plan> {
        let m = self.materials("[impacts]")?;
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
        Ok(Plan { m, speeds_rel: grid(from, to, count, true), stability })
    }
}

impl Plan {
    /// Run one parameter set over the speeds: (impacts, sticking velocity, wall time).
    fn run_set(&self, set: &MaterialSet, speeds: &[f64], integ: &Integrator) -> Result<(Vec<Impact>, f64, f64)> {
        let t0 = std::time::Instant::now();
        let m = self.m.model(set)?;
        let vs = sticking_velocity(&m, integ, DEFAULT_REL_TOL)?;
        let imp = sweep(&m, speeds, integ)?;
        Ok((imp, vs, t0.elapsed().as_secs_f64()))
    }
}

/// The impact scene: every law and factor against the real run.
pub(super) fn impact_part(plan: &Plan, prov: &Provenance, obs: &dyn Observer) -> Result<Part> {
    let real_model = plan.m.model(&plan.m.real)?;
    let v_s_real = sticking_velocity(&real_model, &plan.m.integ, DEFAULT_REL_TOL)?;
    let speeds: Vec<f64> = plan.speeds_rel.iter().map(|k| k * v_s_real).collect();
    let (real_imp, _, real_wall) = plan.run_set(&plan.m.real, &speeds, &plan.m.integ)?;
    let radius = plan.m.particle.radius;

    let mut rows = Vec::new();
    let mut records: Vec<Reduced> = Vec::new();
    obs.begin("reduced impact sets", (plan.m.laws.len() * plan.m.lambdas.len()) as u64);
    for &law in &plan.m.laws {
        for &lambda in &plan.m.lambdas {
            if obs.cancelled() {
                return Err(crate::Error::Cancelled);
            }
            obs.advance(1);
            let red = Reduction::new(law, lambda)?.apply(&plan.m.real);
            let (imp, vs, wall) = plan.run_set(&red.set, &speeds, &plan.m.integ)?;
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
    let answer = answer(&rows, &plan.m.laws, plan.m.tolerance, plan.m.overlap_limit);

    let csv = table::render_records(Some(prov), &rows)?;
    let mut files = vec![("reduce.csv".to_string(), csv.into_bytes())];

    // Stability sweep of the integrator step on the real-property impacts.
    let stability = stability_sweep(plan, &speeds)?;
    if !stability.is_empty() {
        let rows_s: Vec<Vec<f64>> = stability.iter().map(|s| vec![s.step, s.error.unwrap_or(f64::NAN)]).collect();
        files.push(("stability.csv".into(), table::render(Some(prov), &["step", "error"], &rows_s).into_bytes()));
        let pts: Vec<(f64, f64)> = stability.iter().filter_map(|s| s.error.map(|e| (s.step, e.max(1e-16)))).collect();
        let mut series = vec![Series::new("max |e - e_ref| (reference: step / 16)", pts, Style::LinePoints)];
        let failed = stability.iter().find(|s| s.failure.is_some());
        if let Some(f) = failed {
            series.push(Series::vline(format!("engine failure at h = {}", f.step), f.step));
        }
        let title = if failed.is_some() {
            "Impact integrator: error against step, up to failure"
        } else {
            "Impact integrator: error against step (no failure in the swept range)"
        };
        let chart = Chart::log_log(title, "step parameter h [-]", "max |e - e_ref| [-]", series);
        files.push(("stability.svg".into(), chart.to_svg(Some(prov))?.into_bytes()));
    }

    let chart = tradeoff_chart(
        &rows,
        &plan.m,
        "Stiffness reduction: error against speed-up",
        "error max(|de|, |dv_s|/v_s) [-]",
        "fails: overlap",
    );
    files.push(("tradeoff.svg".into(), chart.to_svg(Some(prov))?.into_bytes()));

    let summary = json!({
        "real_sticking_velocity": v_s_real,
        "speeds_over_sticking_velocity": plan.speeds_rel,
        "tolerance": plan.m.tolerance,
        "overlap_limit": plan.m.overlap_limit,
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
    Ok(Part { files, json: summary, text, answers: Some(answer) })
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

/// A row of a reduction scene that the answer grades: one law and factor, its error and
/// its largest overlap.
pub trait Graded {
    /// Law name.
    fn law(&self) -> &str;
    /// Factor `lambda` \[-\].
    fn lambda(&self) -> f64;
    /// The row's error \[-\] (the scene says what it is).
    fn error(&self) -> f64;
    /// Largest overlap / radius \[-\].
    fn max_relative_overlap(&self) -> f64;
    /// A failure of the row's own kind, checked before the tolerance (default none).
    fn own_failure(&self) -> Option<String> {
        None
    }
}

impl Graded for ReduceRow {
    fn law(&self) -> &str {
        self.law
    }
    fn lambda(&self) -> f64 {
        self.lambda
    }
    fn error(&self) -> f64 {
        self.error
    }
    fn max_relative_overlap(&self) -> f64 {
        self.max_relative_overlap
    }
}

/// The largest safe reduction per law (rows sorted by decreasing lambda per law): every
/// tested lambda down to it has no failure of its own kind ([`Graded::own_failure`]),
/// `error <= tol` and `max_relative_overlap <= overlap_limit`.
pub fn answer<R: Graded>(rows: &[R], laws: &[ReductionLaw], tol: f64, overlap_limit: f64) -> Vec<Answer> {
    laws.iter()
        .map(|l| {
            let mut best = None;
            let mut fail = None;
            for r in rows.iter().filter(|r| r.law() == l.name() && r.lambda() < 1.0) {
                let (err, ov) = (r.error(), r.max_relative_overlap());
                let why = if let Some(w) = r.own_failure() {
                    Some(w)
                } else if err.is_nan() || err > tol {
                    Some(format!("error {err:.3e} > tolerance {tol}"))
                } else if ov.is_nan() || ov > overlap_limit {
                    Some(format!("overlap/radius {ov:.4} > limit {overlap_limit}"))
                } else {
                    None
                };
                match why {
                    None => best = Some((r.lambda(), err)),
                    Some(w) => {
                        fail = Some((r.lambda(), w));
                        break;
                    }
                }
            }
            Answer { law: l.name(), smallest_lambda: best.map(|b| b.0), error: best.map(|b| b.1), first_failure: fail }
        })
        .collect()
}

/// The trade-off chart of a binary scene: error against speed-up `lambda^(-2/5)`, one
/// line per law, the lambda of each speed-up along the top, the tolerance dashed, and
/// every point that fails for a reason other than its error (its overlap, or
/// its own failure) ringed, under the label `flag`.
pub(super) fn tradeoff_chart<R: Graded>(rows: &[R], m: &Materials, title: &str, y_label: &str, flag: &str) -> Chart {
    const FLOOR: f64 = 1e-12;
    let mut series: Vec<Series> = m
        .laws
        .iter()
        .map(|l| {
            let mine = rows.iter().filter(|r| r.law() == l.name() && r.lambda() < 1.0);
            let pts = mine.map(|r| (r.lambda().powf(-0.4), r.error().max(FLOOR))).collect();
            Series::new(l.name(), pts, Style::LinePoints)
        })
        .collect();
    // The speed-up lambda^(-2/5) is the same for every law: one lambda scale on top.
    let marks = m.lambdas.iter().filter(|l| **l < 1.0).map(|l| (l.powf(-0.4), format!("lambda {}", ticks::log(*l))));
    series.push(Series::x_marks("lambda of each speed-up", marks.collect()));
    series.push(Series::hline(format!("tolerance {}", m.tolerance), m.tolerance));
    let flagged: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.lambda() < 1.0 && (r.max_relative_overlap() > m.overlap_limit || r.own_failure().is_some()))
        .map(|r| (r.lambda().powf(-0.4), r.error().max(FLOOR)))
        .collect();
    series.extend(Series::flags(format!("{flag} > {} radius", m.overlap_limit), flagged));
    Chart::log_log(
        format!("{title} (errors below {FLOOR:e} drawn at {FLOOR:e})"),
        "speed-up lambda^(-2/5) [-]",
        y_label,
        series,
    )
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
        let fine = Integrator { step: h / 16.0, ..plan.m.integ };
        let integ = Integrator { step: h, ..plan.m.integ };
        let m = plan.m.model(&plan.m.real)?;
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
