//! The impact-sweep study (`kind = "impact_sweep"`): e(v) over a list or grid of
//! speeds, the sticking velocity, and a chart beside the analytic undamped curve.

use super::file::StudyFile;
use super::interface::{RunOptions, Study, StudyOutcome};
use super::sections::{impact_model, ContactSection, IntegratorSection, ParticleSection, PartnerSection};
use super::shared::impact_contact_options;
use crate::contact::damping::restitution_from_alpha;
use crate::contact::Damping;
use crate::error::{check, InvalidParam, Result};
use crate::io::{table, OutputDir, Provenance};
use crate::observe::Observer;
use crate::report::chart::{Chart, Series, Style};
use crate::scene::impact::batch::{grid, run_jobs_observed, ImpactJob};
use crate::scene::impact::sticking::{sticking_velocity, DEFAULT_REL_TOL};
use crate::scene::impact::{Impact, ImpactModel, Integrator};
use serde::{Deserialize, Serialize};
use serde_json::json;

/// The study file of an impact sweep.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepStudy {
    /// Always `impact_sweep`.
    pub kind: String,
    /// Names the output folder.
    pub name: String,
    /// Output folder (default `out/<name>`).
    pub output: Option<String>,
    /// The particle.
    pub particle: ParticleSection,
    /// What it hits.
    pub partner: PartnerSection,
    /// The contact law.
    pub contact: ContactSection,
    /// The integrator (optional).
    pub integrator: Option<IntegratorSection>,
    /// The speeds.
    pub sweep: SweepSpec,
    /// Optional parameter grid: every combination runs every speed.
    pub grid: Option<GridSpec>,
}

/// `[sweep]`: the incident speeds, as a list or as a grid.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// Explicit speeds \[m/s\] (or multiples of the sticking velocity if `relative`).
    pub velocities: Option<Vec<f64>>,
    /// Grid start \[m/s\] (or multiple of the sticking velocity).
    pub from: Option<f64>,
    /// Grid end.
    pub to: Option<f64>,
    /// Grid points (default 100).
    pub count: Option<usize>,
    /// `log` (default) or `linear`.
    pub spacing: Option<String>,
    /// Speeds given in units of each set's sticking velocity (default false).
    #[serde(default)]
    pub relative: bool,
}

/// `[grid]`: lists of values that replace the base parameters; the sets are their
/// Cartesian product (in the order radius, density, youngs, poisson, surface_energy,
/// damping, restitution; the last key varies fastest).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridSpec {
    /// Particle radii \[m\].
    pub radius: Option<Vec<f64>>,
    /// Densities [kg/m^3].
    pub density: Option<Vec<f64>>,
    /// Particle Young's moduli \[Pa\].
    pub youngs: Option<Vec<f64>>,
    /// Particle Poisson ratios \[-\].
    pub poisson: Option<Vec<f64>>,
    /// Surface energies [J/m^2].
    pub surface_energy: Option<Vec<f64>>,
    /// Damping coefficients alpha (replaces the base damping or restitution).
    pub damping: Option<Vec<f64>>,
    /// Hertzian restitutions (replaces the base damping or restitution).
    pub restitution: Option<Vec<f64>>,
}

/// One parameter set of a sweep: its grid values and its model.
#[derive(Debug, Clone)]
pub struct SweepSet {
    /// `(name, value)` of each grid parameter (empty without a grid).
    pub params: Vec<(&'static str, f64)>,
    /// The checked model.
    pub model: ImpactModel,
}

/// A checked sweep, ready to run.
#[derive(Debug, Clone)]
pub struct SweepPlan {
    sets: Vec<SweepSet>,
    integ: Integrator,
    speeds: Vec<f64>,
    relative: bool,
    prov: Provenance,
}

impl GridSpec {
    fn axes(&self) -> Vec<(&'static str, &Vec<f64>)> {
        [
            ("radius", &self.radius),
            ("density", &self.density),
            ("youngs", &self.youngs),
            ("poisson", &self.poisson),
            ("surface_energy", &self.surface_energy),
            ("damping", &self.damping),
            ("restitution", &self.restitution),
        ]
        .into_iter()
        .filter_map(|(n, v)| v.as_ref().map(|v| (n, v)))
        .collect()
    }
}

/// Replace one parameter of the base sections with a grid value.
fn set_param(p: &mut ParticleSection, c: &mut ContactSection, name: &str, v: f64) {
    match name {
        "radius" => p.radius = v,
        "density" => p.density = v,
        "youngs" => p.youngs = v,
        "poisson" => p.poisson = v,
        "surface_energy" => c.surface_energy = Some(v),
        "damping" => c.damping = Some(Damping::Alpha(v)),
        "restitution" => c.damping = Some(Damping::Restitution(v)),
        _ => unreachable!("grid axes are fixed"),
    }
}

impl SweepStudy {
    /// The parameter sets: the base sections, or every combination of the grid.
    fn sets(&self) -> Result<Vec<SweepSet>> {
        let grid = self.grid.clone().unwrap_or_default();
        let axes = grid.axes();
        if grid.damping.is_some() && grid.restitution.is_some() {
            return Err(InvalidParam::new("grid.damping", "given", "either grid.damping or grid.restitution").into());
        }
        let mut total = 1usize;
        for (name, vals) in &axes {
            if vals.is_empty() {
                return Err(InvalidParam::new(format!("grid.{name}"), "[]", "at least one value").into());
            }
            total = total.saturating_mul(vals.len());
        }
        if total > 100_000 {
            return Err(InvalidParam::new("grid", total, "at most 100000 parameter sets").into());
        }
        let mut sets = Vec::with_capacity(total);
        for k in 0..total {
            let (mut p, mut c) = (self.particle, self.contact);
            let mut params = Vec::new();
            let mut rest = k;
            for (name, vals) in axes.iter().rev() {
                let v = vals[rest % vals.len()];
                rest /= vals.len();
                set_param(&mut p, &mut c, name, v);
                params.push((*name, v));
            }
            params.reverse();
            let model =
                impact_model(&p, &self.partner, &c, "impact_sweep").map_err(|e| match (e, axes.is_empty()) {
                    (crate::Error::Param(ip), false) => {
                        let short = ip.field.rsplit('.').next().unwrap_or("").to_string();
                        if params.iter().any(|(n, _)| *n == short) {
                            crate::Error::Param(InvalidParam { field: format!("grid.{short}"), ..ip })
                        } else {
                            crate::Error::Param(ip)
                        }
                    }
                    (e, _) => e,
                })?;
            sets.push(SweepSet { params, model });
        }
        Ok(sets)
    }

    /// Check everything and build the plan; nothing is written yet.
    pub fn plan(&self, file: &StudyFile) -> Result<SweepPlan> {
        self.contact.normal_only("impact_sweep")?;
        let sets = self.sets()?;
        let integ = IntegratorSection::build(self.integrator.as_ref())?;
        let s = &self.sweep;
        let sec = |e: InvalidParam| e.in_section("sweep");
        let speeds = match (&s.velocities, s.from, s.to) {
            (Some(v), None, None) => {
                if v.is_empty() {
                    return Err(InvalidParam::new("sweep.velocities", "[]", "at least one speed > 0").into());
                }
                for &x in v {
                    check::positive("velocities", x).map_err(sec)?;
                }
                check::distinct("sweep.velocities", v)?;
                v.clone()
            }
            (None, Some(from), Some(to)) => {
                let from = check::positive("from", from).map_err(sec)?;
                let to = check::positive("to", to).map_err(sec)?;
                if to <= from {
                    return Err(InvalidParam::new("sweep.to", to, format!("> sweep.from = {from}")).into());
                }
                let count = s.count.unwrap_or(100);
                if !(2..=10_000_000).contains(&count) {
                    return Err(InvalidParam::new("sweep.count", count, "in [2, 10000000]").into());
                }
                let log = match s.spacing.as_deref().unwrap_or("log") {
                    "log" => true,
                    "linear" => false,
                    o => return Err(InvalidParam::new("sweep.spacing", o, "log or linear").into()),
                };
                grid(from, to, count, log)
            }
            _ => {
                return Err(InvalidParam::new(
                    "sweep",
                    "incomplete",
                    "either velocities = [...] or from, to (and count, spacing)",
                )
                .into())
            }
        };
        if s.relative {
            if let Some(set) = sets.iter().find(|set| set.model.is_hertz()) {
                let at = if set.params.is_empty() { String::new() } else { format!(" (set {:?})", set.params) };
                return Err(InvalidParam::new(
                    "sweep.relative",
                    true,
                    format!("false with contact.surface_energy = 0{at}: relative speeds are in units of the sticking velocity, and without adhesion there is none (every impact rebounds); give the speeds in m/s"),
                )
                .into());
            }
        }
        if !s.relative {
            let top = speeds.iter().copied().fold(0.0, f64::max);
            for set in &sets {
                set.model.check_speed("sweep (highest speed)", top)?;
            }
        }
        let prov = file.provenance(impact_contact_options(&sets[0].model, &integ), vec![])?;
        Ok(SweepPlan { sets, integ, speeds, relative: s.relative, prov })
    }
}

/// Per-set results.
#[derive(Debug, Clone, Serialize)]
struct SetSummary {
    set: usize,
    params: serde_json::Map<String, serde_json::Value>,
    sticking_velocity: f64,
    undamped_sticking_velocity: f64,
    /// `v_s / v_c0`; absent without adhesion (no sticking velocity).
    damping_factor: Option<f64>,
    /// A note where the set has no adhesion (surface energy 0).
    #[serde(skip_serializing_if = "Option::is_none")]
    note: Option<&'static str>,
    alpha: f64,
    hertz_restitution: f64,
    stuck: usize,
    mean_steps: f64,
}

impl SweepPlan {
    /// The contact-law options in force, for provenance (those of the first set; the
    /// grid values are in the inputs).
    pub fn contact_options(&self) -> serde_json::Value {
        impact_contact_options(&self.sets[0].model, &self.integ)
    }

    /// The number of impacts the sweep runs.
    pub fn impacts(&self) -> usize {
        self.sets.len() * self.speeds.len()
    }
}

/// Plan an impact-sweep study file.
pub fn plan(file: &StudyFile, opts: &RunOptions) -> Result<Box<dyn Study>> {
    let spec: SweepStudy = file.parse()?;
    let plan = spec.plan(file)?;
    let n = plan.impacts();
    opts.budget.check(
        "sweep (speeds x parameter sets)",
        format!("{} x {}", plan.speeds.len(), plan.sets.len()),
        n as f64 * super::budget::BYTES_PER_IMPACT,
        &format!("{n} impacts"),
    )?;
    Ok(Box::new(plan))
}

impl Study for SweepPlan {
    fn work(&self) -> super::work::Work {
        let n = self.impacts();
        super::work::Work {
            what: format!(
                "{} parameter set(s) x {} speeds = {n} impacts, and a sticking-velocity search per set",
                self.sets.len(),
                self.speeds.len()
            ),
            impacts: n as u64,
            memory: n as f64 * super::budget::BYTES_PER_IMPACT,
            ..Default::default()
        }
    }

    /// Run the sweep and write `impacts.csv`, `summary.json`, `restitution.svg` into `out`.
    fn run(&self, out: &OutputDir, obs: &dyn Observer) -> Result<StudyOutcome> {
        use rayon::prelude::*;
        let prov = &self.prov;
        let t0 = std::time::Instant::now();
        obs.begin("sticking velocities", self.sets.len() as u64);
        let v_crit: Vec<f64> = self
            .sets
            .par_iter()
            .map(|s| {
                // Without adhesion every impact rebounds: the sticking velocity is 0.
                let v = if s.model.is_hertz() {
                    Ok(0.0)
                } else {
                    sticking_velocity(&s.model, &self.integ, DEFAULT_REL_TOL)
                };
                obs.advance(1);
                v
            })
            .collect::<Result<_>>()?;
        obs.finish();
        let jobs: Vec<ImpactJob> = self
            .sets
            .iter()
            .zip(&v_crit)
            .flat_map(|(s, &vc)| {
                let scale = if self.relative { vc } else { 1.0 };
                self.speeds.iter().map(move |v| ImpactJob { model: s.model, v_in: v * scale })
            })
            .collect();
        if self.relative {
            // Relative speeds are known once the sticking velocities are.
            let top = self.speeds.iter().copied().fold(0.0, f64::max);
            for (s, &vc) in self.sets.iter().zip(&v_crit) {
                s.model.check_speed("sweep (highest speed x sticking velocity)", top * vc)?;
            }
        }
        let impacts = run_jobs_observed(&jobs, &self.integ, obs)?;
        let wall = t0.elapsed().as_secs_f64();
        let n = self.speeds.len();

        let names: Vec<&str> = self.sets[0].params.iter().map(|p| p.0).collect();
        let mut header: Vec<&str> = if names.is_empty() { vec![] } else { [&["set"][..], &names[..]].concat() };
        header.extend(IMPACT_HEADER);
        let rows: Vec<Vec<f64>> = impacts
            .iter()
            .enumerate()
            .map(|(k, i)| {
                let set = &self.sets[k / n];
                let mut r: Vec<f64> = if names.is_empty() {
                    vec![]
                } else {
                    std::iter::once((k / n) as f64).chain(set.params.iter().map(|p| p.1)).collect()
                };
                r.extend(impact_row(i));
                r
            })
            .collect();
        let mut files = vec![out.write("impacts.csv", table::render(Some(prov), &header, &rows).as_bytes())?];

        let summaries: Vec<SetSummary> = self
            .sets
            .iter()
            .enumerate()
            .map(|(k, s)| {
                let chunk = &impacts[k * n..(k + 1) * n];
                let v_c0 = s.model.undamped_sticking_velocity();
                SetSummary {
                    set: k,
                    params: s.params.iter().map(|(a, b)| (a.to_string(), json!(b))).collect(),
                    sticking_velocity: v_crit[k],
                    undamped_sticking_velocity: v_c0,
                    damping_factor: (!s.model.is_hertz()).then(|| v_crit[k] / v_c0),
                    note: s.model.is_hertz().then_some(HERTZ_NOTE),
                    alpha: s.model.alpha,
                    hertz_restitution: restitution_from_alpha(s.model.alpha),
                    stuck: chunk.iter().filter(|i| i.stuck).count(),
                    mean_steps: chunk.iter().map(|i| i.steps).sum::<u64>() as f64 / n as f64,
                }
            })
            .collect();
        let first = &summaries[0];
        let m0 = &self.sets[0].model;
        let mut summary = json!({
            "provenance": prov,
            "sticking_velocity_rel_tol": DEFAULT_REL_TOL,
            "impacts": impacts.len(),
            "stuck": impacts.iter().filter(|i| i.stuck).count(),
            "wall_time_s": wall,
            "sets": summaries,
        });
        if self.sets.len() == 1 {
            let extra = json!({
                "sticking_velocity": first.sticking_velocity,
                "undamped_sticking_velocity": first.undamped_sticking_velocity,
                "damping_factor": first.damping_factor,
                "alpha": first.alpha,
                "hertz_restitution": first.hertz_restitution,
                "mean_steps": first.mean_steps,
                "pair": m0.pair,
                "scales": {"velocity": m0.velocity_scale, "time": m0.time_scale, "overlap": m0.overlap_scale},
            });
            if let (Some(a), Some(b)) = (summary.as_object_mut(), extra.as_object()) {
                a.extend(b.clone());
            }
        }
        files.push(out.write_json("summary.json", &summary)?);
        files.push(out.write("restitution.svg", self.chart(&impacts, &summaries, prov)?.as_bytes())?);
        let text = format!(
            "{} impacts ({} stuck) over {} parameter set(s) in {:.3} s; sticking velocity {:.6e} m/s (undamped {:.6e} m/s, alpha = {:.5}){}",
            impacts.len(),
            impacts.iter().filter(|i| i.stuck).count(),
            self.sets.len(),
            wall,
            first.sticking_velocity,
            first.undamped_sticking_velocity,
            first.alpha,
            if self.sets.len() > 1 { " for set 0" } else { "" }
        );
        Ok(StudyOutcome { output: out.path().to_path_buf(), files, summary: text, warnings: vec![] })
    }
}

impl SweepPlan {
    fn chart(&self, impacts: &[Impact], sums: &[SetSummary], prov: &Provenance) -> Result<String> {
        const MAX_SETS: usize = 6;
        let n = self.speeds.len();
        let mut series = Vec::new();
        let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
        for (k, s) in self.sets.iter().enumerate().take(MAX_SETS) {
            let chunk = &impacts[k * n..(k + 1) * n];
            lo = chunk.iter().map(|i| i.v_in).fold(lo, f64::min);
            hi = chunk.iter().map(|i| i.v_in).fold(hi, f64::max);
            let label = if s.params.is_empty() {
                format!("jkrdem, alpha = {:.4}", s.model.alpha)
            } else {
                s.params.iter().map(|(a, b)| format!("{a} = {b:.3e}")).collect::<Vec<_>>().join(", ")
            };
            series.push(Series::new(label, chunk.iter().map(|i| (i.v_in, i.e)).collect(), Style::Line));
        }
        if self.sets.len() == 1 {
            let (v_c0, e_h, vs) =
                (sums[0].undamped_sticking_velocity, sums[0].hertz_restitution, sums[0].sticking_velocity);
            let analytic = grid(lo.max(v_c0 * 1.0001), hi.max(v_c0 * 1.01), 400, true)
                .into_iter()
                .map(|v| (v, undamped_restitution(v, v_c0)))
                .collect();
            series.push(Series::new("undamped analytic sqrt(1 - (v_c0/v)^2)", analytic, Style::Dashed));
            if sums[0].alpha > 0.0 {
                series.push(Series::hline(format!("Hertz limit e = {e_h:.4}"), e_h));
            }
            if vs > 0.0 {
                series.push(Series::vline(format!("sticking velocity {vs:.4e} m/s"), vs));
            }
        }
        let title = if self.sets.len() > MAX_SETS {
            format!("Normal restitution against impact speed (first {MAX_SETS} of {} sets)", self.sets.len())
        } else {
            "Normal restitution against impact speed".to_string()
        };
        Chart {
            title,
            x_label: "impact speed v [m/s]".into(),
            y_label: "restitution e [-]".into(),
            log_x: true,
            log_y: false,
            series,
        }
        .to_svg(Some(prov))
    }
}

/// The note of a set without adhesion, in `summary.json`.
const HERTZ_NOTE: &str =
    "surface energy 0: the damped Hertz limit, no sticking velocity (reported as 0: every impact rebounds)";

/// Columns of an impact table.
pub const IMPACT_HEADER: [&str; 7] = ["v_in", "v_out", "e", "stuck", "max_overlap", "contact_time", "steps"];

/// One impact as a CSV row (stuck as 0/1).
pub fn impact_row(i: &Impact) -> Vec<f64> {
    vec![i.v_in, i.v_out, i.e, i.stuck as u8 as f64, i.max_overlap, i.contact_time, i.steps as f64]
}

/// Undamped restitution `sqrt(1 - (v_c0/v)^2)` above `v_c0`, 0 below (model.md §6).
///
/// ```
/// assert_eq!(jkrdem::study::sweep::undamped_restitution(0.5, 1.0), 0.0);
/// assert!((jkrdem::study::sweep::undamped_restitution(2.0, 1.0) - 0.75f64.sqrt()).abs() < 1e-15);
/// ```
pub fn undamped_restitution(v: f64, v_c0: f64) -> f64 {
    if v <= v_c0 {
        0.0
    } else {
        (1.0 - (v_c0 / v).powi(2)).sqrt()
    }
}
