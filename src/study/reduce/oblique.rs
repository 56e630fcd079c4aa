//! The oblique scene of a reduction study (`[oblique]`): particle-wall oblique impacts
//! ([`crate::scene::oblique`]) of every law and factor against the real-property run,
//! over speeds x angles: the tangential restitution `e_t`, the rebound angle and the
//! rebound spin, the answer per law, and the cost.
//!
//! Errors of a reduced run (all maxima over speeds and angles):
//! - `error_tangential = max |e_t,r - e_t|` \[-\] (normal incidence, where `e_t` is
//!   undefined, is left out);
//! - `error_rebound_angle_deg = max |theta_r - theta|` \[deg\] (impacts that stick in
//!   both runs, where there is no rebound, are left out);
//! - `error_spin = max |w_r - w| / max_angles |w|` \[-\]: the spin error at one speed in
//!   units of the largest real rebound spin at that speed (a pointwise relative error
//!   is undefined at normal incidence and where the spin changes sign in micro-slip;
//!   `v / r` would make the tolerance mean a different thing for every `mu`);
//! - `error = max(error_tangential, error_rebound_angle_deg in radians, error_spin)`,
//!   graded against `[reduce] tolerance` as the normal impacts' error is.
//!
//! An impact that sticks in one run and rebounds in the other is counted
//! (`stuck_differs`) and fails the row whatever its error.

use super::impacts::{answer, tradeoff_chart, Graded};
use super::materials::Materials;
use super::{answer_line, Part, ReduceStudy};
use crate::contact::reduction::{MaterialSet, Reduction};
use crate::error::Result;
use crate::io::{table, Provenance};
use crate::observe::Observer;
use crate::report::chart::{Chart, Series, Style};
use crate::report::ticks;
use crate::scene::impact::sticking::{sticking_velocity, DEFAULT_REL_TOL};
use crate::scene::oblique::{ObliqueImpact, Regime};
use crate::study::sections::ObliqueGrid;
use serde::Serialize;
use serde_json::json;

/// One (law, lambda) row of the oblique scene.
#[derive(Debug, Clone, Serialize)]
pub struct ObliqueRow {
    /// Law name.
    pub law: &'static str,
    /// Factor `lambda = E_r / E` \[-\].
    pub lambda: f64,
    /// Speed-up of a fixed-`f_c` DEM run: `lambda^(-2/5)` \[-\].
    pub speedup: f64,
    /// Measured contact-time ratio (reduced / real) of the fastest, most nearly normal
    /// impact \[-\] (NaN if it sticks).
    pub contact_time_ratio: f64,
    /// `max |e_t,r - e_t|` over speeds and angles \[-\].
    pub error_tangential: f64,
    /// `max |rebound angle_r - rebound angle|` \[deg\].
    pub error_rebound_angle_deg: f64,
    /// `max |w_r - w|` over angles, in units of the largest real rebound spin at that
    /// speed, maximised over speeds \[-\].
    pub error_spin: f64,
    /// `max(error_tangential, error_rebound_angle_deg` in radians`, error_spin)` \[-\].
    pub error: f64,
    /// Impacts that stick in one run and rebound in the other.
    pub stuck_differs: usize,
    /// Impacts sliding throughout (real run: the row of `lambda = 1`).
    pub sliding: usize,
    /// Largest overlap / radius over the impacts \[-\].
    pub max_relative_overlap: f64,
    /// Wall time of the run \[s\].
    pub wall_time_s: f64,
    /// Impacts of the run.
    pub impacts: usize,
    /// Normal integration steps of the run (scaled units: independent of lambda).
    pub steps: u64,
}

impl Graded for ObliqueRow {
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
    fn own_failure(&self) -> Option<String> {
        (self.stuck_differs > 0).then(|| format!("{} impacts stick in one run only", self.stuck_differs))
    }
}

/// One impact of one (law, lambda) beside the real one (angles in degrees from the normal).
#[derive(Debug, Clone, Serialize)]
pub struct ObliquePoint {
    /// Law name.
    pub law: &'static str,
    /// Factor \[-\].
    pub lambda: f64,
    /// Impact speed \[m/s\].
    pub speed: f64,
    /// Impact angle \[deg\].
    pub angle: f64,
    /// Normal restitution \[-\].
    pub e_n: f64,
    /// Tangential restitution of the centre of mass \[-\] (NaN at normal incidence).
    pub e_t: f64,
    /// The real run's \[-\].
    pub e_t_real: f64,
    /// Rebound angle \[deg\] (NaN when stuck).
    pub rebound_angle: f64,
    /// The real run's \[deg\].
    pub rebound_angle_real: f64,
    /// Rebound spin [rad/s].
    pub spin_out: f64,
    /// The real run's [rad/s].
    pub spin_out_real: f64,
    /// What the tangential contact did.
    pub regime: Regime,
    /// Fraction of the contact time at the sliding limit \[-\].
    pub slip_fraction: f64,
    /// Whether the particle stuck (adhesion), written 0 or 1 as in every CSV.
    #[serde(serialize_with = "crate::io::table::zero_one")]
    pub stuck: bool,
}

/// The checked oblique scene.
pub(super) struct ObliquePlan {
    pub(super) m: Materials,
    pub(super) grid: ObliqueGrid,
}

impl ReduceStudy {
    /// The oblique scene of `[oblique]`, if the study has one: its speeds and angles
    /// checked against the real-property model.
    pub(super) fn oblique_plan(&self) -> Result<Option<ObliquePlan>> {
        let Some(section) = &self.oblique else { return Ok(None) };
        let m = self.materials("[oblique]")?;
        let real = m.oblique_model(&m.real)?;
        let grid = section.grid(&real.normal)?;
        Ok(Some(ObliquePlan { m, grid }))
    }
}

impl ObliquePlan {
    /// Every impact of one set, per speed in input order: (impacts, wall time \[s\]).
    fn run_set(&self, set: &MaterialSet) -> Result<(Vec<Vec<ObliqueImpact>>, f64)> {
        let t0 = std::time::Instant::now();
        let model = self.m.oblique_model(set)?;
        let g = &self.grid;
        let all = g.speeds.iter().map(|&v| model.sweep(v, &g.angles, g.spin, &self.m.integ)).collect::<Result<_>>()?;
        Ok((all, t0.elapsed().as_secs_f64()))
    }

    /// The number of impacts of one set.
    pub(super) fn impacts(&self) -> usize {
        self.grid.speeds.len() * self.grid.angles.len()
    }
}

/// `|a - b|` where both are defined; `None` where both are not (NaN), or one is not.
fn gap(a: f64, b: f64) -> Option<f64> {
    (a.is_finite() && b.is_finite()).then(|| (a - b).abs())
}

/// The errors of one set against the real one, and its points.
fn compare(
    law: &'static str,
    lambda: f64,
    runs: &[Vec<ObliqueImpact>],
    real: &[Vec<ObliqueImpact>],
    plan: &ObliquePlan,
    points: &mut Vec<ObliquePoint>,
) -> ObliqueRow {
    let g = &plan.grid;
    let (mut de, mut da, mut dw, mut stuck_differs, mut sliding, mut ov) = (0.0f64, 0.0f64, 0.0f64, 0, 0, 0.0f64);
    for ((&v, run), refe) in g.speeds.iter().zip(runs).zip(real) {
        let scale = refe.iter().map(|i| i.spin_out.abs()).fold(0.0, f64::max);
        let scale = if scale > 0.0 { scale } else { v / plan.m.particle.radius };
        for ((&a, i), r) in g.angles.iter().zip(run).zip(refe) {
            if i.normal.stuck != r.normal.stuck {
                stuck_differs += 1;
            }
            de = de.max(gap(i.e_t, r.e_t).unwrap_or(0.0));
            da = da.max(gap(i.rebound_angle, r.rebound_angle).unwrap_or(0.0));
            dw = dw.max(gap(i.spin_out, r.spin_out).map_or(f64::NAN, |d| d / scale));
            sliding += usize::from(i.regime == Regime::Sliding);
            ov = ov.max(i.normal.max_overlap / plan.m.particle.radius);
            points.push(ObliquePoint {
                law,
                lambda,
                speed: v,
                angle: a,
                e_n: i.normal.e,
                e_t: i.e_t,
                e_t_real: r.e_t,
                rebound_angle: i.rebound_angle,
                rebound_angle_real: r.rebound_angle,
                spin_out: i.spin_out,
                spin_out_real: r.spin_out,
                regime: i.regime,
                slip_fraction: i.slip_fraction,
                stuck: i.normal.stuck,
            });
        }
    }
    // The fastest speed's most nearly normal impact: the contact time of the cost.
    let top = |runs: &[Vec<ObliqueImpact>]| {
        let k = (0..g.speeds.len()).max_by(|&a, &b| g.speeds[a].total_cmp(&g.speeds[b])).unwrap_or(0);
        let j = (0..g.angles.len()).min_by(|&a, &b| g.angles[a].total_cmp(&g.angles[b])).unwrap_or(0);
        runs[k][j].normal
    };
    let (t, tr) = (top(runs), top(real));
    ObliqueRow {
        law,
        lambda,
        speedup: lambda.powf(-0.4),
        contact_time_ratio: if t.stuck || tr.stuck { f64::NAN } else { t.contact_time / tr.contact_time },
        error_tangential: de,
        error_rebound_angle_deg: da,
        error_spin: dw,
        error: de.max(da.to_radians()).max(dw),
        stuck_differs,
        sliding,
        max_relative_overlap: ov,
        wall_time_s: 0.0,
        impacts: plan.impacts(),
        steps: runs.iter().flatten().map(|i| i.normal.steps).sum(),
    }
}

/// The oblique scene: every law and factor against the real run.
pub(super) fn oblique_part(plan: &ObliquePlan, prov: &Provenance, obs: &dyn Observer) -> Result<Part> {
    let m = &plan.m;
    let (real, real_wall) = plan.run_set(&m.real)?;
    let v_s_real = sticking_velocity(&m.model(&m.real)?, &m.integ, DEFAULT_REL_TOL)?;
    let (mut rows, mut points, mut records) = (Vec::new(), Vec::new(), Vec::new());
    let mut curves = Vec::new();
    obs.begin("reduced oblique sets", (m.laws.len() * m.lambdas.len()) as u64);
    for &law in &m.laws {
        for &lambda in &m.lambdas {
            if obs.cancelled() {
                return Err(crate::Error::Cancelled);
            }
            obs.advance(1);
            let red = Reduction::new(law, lambda)?.apply(&m.real);
            let (runs, wall) = plan.run_set(&red.set)?;
            let mut row = compare(law.name(), lambda, &runs, &real, plan, &mut points);
            row.wall_time_s = if lambda == 1.0 { real_wall.min(wall) } else { wall };
            rows.push(row);
            curves.push((law.name(), lambda, runs));
            records.push(red);
        }
    }
    obs.finish();
    let answer = answer(&rows, &m.laws, m.tolerance, m.overlap_limit);
    let mut files = vec![
        ("reduce_oblique.csv".to_string(), table::render_records(Some(prov), &rows)?.into_bytes()),
        ("reduce_oblique_impacts.csv".to_string(), table::render_records(Some(prov), &points)?.into_bytes()),
    ];
    let chart = tradeoff_chart(
        &rows,
        m,
        "Oblique impacts: error against speed-up",
        "error max(|de_t|, |d rebound angle| [rad], |dw| / max |w|) [-]",
        "fails: sticks in one run only, or overlap",
    );
    files.push(("tradeoff_oblique.svg".into(), chart.to_svg(Some(prov))?.into_bytes()));

    // e_t and the spin against the angle at the highest speed: the real run, and each
    // law at its mildest and strongest reduction.
    let k =
        (0..plan.grid.speeds.len()).max_by(|&a, &b| plan.grid.speeds[a].total_cmp(&plan.grid.speeds[b])).unwrap_or(0);
    let v = plan.grid.speeds[k];
    let reduced: Vec<f64> = m.lambdas.iter().copied().filter(|l| *l < 1.0).collect();
    let shown = [reduced.first().copied(), reduced.last().copied()];
    let r = m.particle.radius;
    let angle_chart = |f: &dyn Fn(&ObliqueImpact) -> f64, title: &str, y: &str| -> Chart {
        let curve = |imps: &[ObliqueImpact]| -> Vec<(f64, f64)> {
            plan.grid.angles.iter().zip(imps).map(|(a, i)| (*a, f(i))).filter(|p| p.1.is_finite()).collect()
        };
        let mut series = vec![Series::new("real (lambda 1)", curve(&real[k]), Style::Dashed)];
        for (law, lambda, runs) in &curves {
            if *lambda < 1.0 && shown.contains(&Some(*lambda)) {
                series.push(Series::new(
                    format!("{law}, lambda {}", ticks::log(*lambda)),
                    curve(&runs[k]),
                    Style::Line,
                ));
            }
        }
        Chart {
            title: format!("{title}, v = {v} m/s"),
            x_label: "impact angle [deg from the normal]".into(),
            y_label: y.into(),
            log_x: false,
            log_y: false,
            series,
        }
    };
    let charts = [
        (
            "oblique_tangential.svg",
            angle_chart(&|i| i.e_t, "Tangential restitution under reduction", "e_t = u_out / u_in [-]"),
        ),
        (
            "oblique_spin.svg",
            angle_chart(&|i| i.spin_out * r / v, "Rebound spin under reduction", "spin_out r / v [-]"),
        ),
    ];
    for (name, c) in charts {
        files.push((name.into(), c.to_svg(Some(prov))?.into_bytes()));
    }
    let json = json!({
        "speeds": plan.grid.speeds,
        "angles": plan.grid.angles,
        "spin": plan.grid.spin,
        "real_sticking_velocity": v_s_real,
        "speeds_over_sticking_velocity": plan.grid.speeds.iter().map(|s| s / v_s_real).collect::<Vec<_>>(),
        "resistance": m.resistance,
        "tolerance": m.tolerance,
        "overlap_limit": m.overlap_limit,
        "error": "max(max |de_t|, max |d rebound angle| [rad], max |dw| / max_angles |w_real|)",
        "rows": rows,
        "answer": answer,
        "reductions": records,
    });
    let text = answer
        .iter()
        .map(|a| answer_line(a.law, a.smallest_lambda, a.smallest_lambda.map(|l| l.powf(-0.4)), "", &a.first_failure))
        .collect::<Vec<_>>()
        .join("\n");
    Ok(Part { files, json, text, answers: Some(answer) })
}
