//! The impact-sweep study (`kind = "impact_sweep"`): e(v) over a list or grid of
//! speeds, the sticking velocity, and a chart beside the analytic undamped curve.

use super::file::StudyOutcome;
use super::spec::{impact_model, ContactSpec, IntegratorSpec, ParticleSpec, PartnerSpec};
use crate::contact::damping::restitution_from_alpha;
use crate::engine::batch::{grid, sweep};
use crate::engine::sticking::{sticking_velocity, DEFAULT_REL_TOL};
use crate::error::{check, InvalidParam, Result};
use crate::io::{table, OutputDir, Provenance};
use crate::report::chart::{Chart, Series, Style};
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
    pub particle: ParticleSpec,
    /// What it hits.
    pub partner: PartnerSpec,
    /// The contact law.
    pub contact: ContactSpec,
    /// The integrator (optional).
    pub integrator: Option<IntegratorSpec>,
    /// The speeds.
    pub sweep: SweepSpec,
}

/// `[sweep]`: the incident speeds, as a list or as a grid.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// Explicit speeds [m/s] (or multiples of the sticking velocity if `relative`).
    pub velocities: Option<Vec<f64>>,
    /// Grid start [m/s] (or multiple of the sticking velocity).
    pub from: Option<f64>,
    /// Grid end.
    pub to: Option<f64>,
    /// Grid points (default 100).
    pub count: Option<usize>,
    /// `log` (default) or `linear`.
    pub spacing: Option<String>,
    /// Speeds given in units of the sticking velocity (default false).
    #[serde(default)]
    pub relative: bool,
}

/// A checked sweep, ready to run.
#[derive(Debug, Clone)]
pub struct SweepPlan {
    model: ImpactModel,
    integ: Integrator,
    speeds: Vec<f64>,
    relative: bool,
}

impl SweepStudy {
    /// Check everything and build the plan; nothing is written yet.
    pub fn plan(&self) -> Result<SweepPlan> {
        let model = impact_model(&self.particle, &self.partner, &self.contact)?;
        let integ = IntegratorSpec::build(self.integrator.as_ref())?;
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
        Ok(SweepPlan { model, integ, speeds, relative: s.relative })
    }
}

impl SweepPlan {
    /// The contact-law options in force, for provenance.
    pub fn contact_options(&self) -> serde_json::Value {
        contact_options(&self.model, &self.integ)
    }

    /// Run the sweep and write `impacts.csv`, `summary.json`, `restitution.svg` into `out`.
    pub fn run(&self, out: &OutputDir, prov: &Provenance) -> Result<StudyOutcome> {
        let t0 = std::time::Instant::now();
        let v_crit = sticking_velocity(&self.model, &self.integ, DEFAULT_REL_TOL)?;
        let scale = if self.relative { v_crit } else { 1.0 };
        let speeds: Vec<f64> = self.speeds.iter().map(|v| v * scale).collect();
        let impacts = sweep(&self.model, &speeds, &self.integ)?;
        let wall = t0.elapsed().as_secs_f64();
        let v_c0 = self.model.undamped_sticking_velocity();
        let e_hertz = restitution_from_alpha(self.model.alpha);

        let rows: Vec<Vec<f64>> = impacts.iter().map(impact_row).collect();
        let mut files = vec![out.write("impacts.csv", table::render(Some(prov), &IMPACT_HEADER, &rows).as_bytes())?];

        let stuck = impacts.iter().filter(|i| i.stuck).count();
        let steps: u64 = impacts.iter().map(|i| i.steps).sum();
        let summary = json!({
            "provenance": prov,
            "sticking_velocity": v_crit,
            "sticking_velocity_rel_tol": DEFAULT_REL_TOL,
            "undamped_sticking_velocity": v_c0,
            "damping_factor": v_crit / v_c0,
            "alpha": self.model.alpha,
            "hertz_restitution": e_hertz,
            "pair": self.model.pair,
            "scales": {"velocity": self.model.velocity_scale, "time": self.model.time_scale, "overlap": self.model.overlap_scale},
            "impacts": impacts.len(),
            "stuck": stuck,
            "mean_steps": steps as f64 / impacts.len() as f64,
            "wall_time_s": wall,
        });
        files.push(out.write_json("summary.json", &summary)?);

        let engine: Vec<(f64, f64)> = impacts.iter().map(|i| (i.v_in, i.e)).collect();
        let (lo, hi) =
            (speeds.iter().cloned().fold(f64::INFINITY, f64::min), speeds.iter().cloned().fold(0.0, f64::max));
        let analytic: Vec<(f64, f64)> = grid(lo.max(v_c0 * 1.0001), hi.max(v_c0 * 1.01), 400, true)
            .into_iter()
            .map(|v| (v, undamped_restitution(v, v_c0)))
            .collect();
        let mut series = vec![
            Series::new(format!("jkrdem, alpha = {:.4}", self.model.alpha), engine, Style::Line),
            Series::new("undamped analytic sqrt(1 - (v_c0/v)^2)", analytic, Style::Dashed),
        ];
        if self.model.alpha > 0.0 {
            series.push(Series::new(
                format!("Hertz limit e = {e_hertz:.4}"),
                vec![(lo, e_hertz), (hi, e_hertz)],
                Style::Dashed,
            ));
        }
        series.push(Series::new(format!("sticking velocity {v_crit:.4e} m/s"), vec![(v_crit, 0.0)], Style::Points));
        let chart = Chart {
            title: "Normal restitution against impact speed".into(),
            x_label: "impact speed v [m/s]".into(),
            y_label: "restitution e".into(),
            log_x: true,
            log_y: false,
            series,
        };
        files.push(out.write("restitution.svg", chart.to_svg(Some(prov))?.as_bytes())?);
        let text = format!(
            "{} impacts ({} stuck) in {:.3} s; sticking velocity {:.6e} m/s (undamped {:.6e} m/s, alpha = {:.5})",
            impacts.len(),
            stuck,
            wall,
            v_crit,
            v_c0,
            self.model.alpha
        );
        Ok(StudyOutcome { output: out.path().to_path_buf(), files, summary: text })
    }
}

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

/// The contact-law options of an impact model, for provenance records.
pub fn contact_options(model: &ImpactModel, integ: &Integrator) -> serde_json::Value {
    json!({
        "normal": "JKR (Marshall 2009 form), model.md §2",
        "break_rule": model.rule.name(),
        "damping": "eta_N = alpha sqrt(m* (4/3) E a); alpha(e) = -sqrt(5) ln e / sqrt(pi^2 + ln^2 e)",
        "alpha": model.alpha,
        "partner": model.partner,
        "integrator": {"method": "RK4 in x = (a/a0)^(1/2), Sundman time dt/ds = g'(x)", "order": 4, "step": integ.step},
    })
}
