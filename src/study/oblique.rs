//! The oblique sweep study (`kind = "oblique"`): particle-wall oblique impacts over
//! angles x speeds ([`crate::scene::oblique`]), with the tangential restitution, the
//! rebound angle and the rebound spin against the impact angle (docs/oblique.md).

use super::file::StudyFile;
use super::kind::{RunOptions, Study, StudyOutcome};
use super::sections::{impact_model, ContactSection, IntegratorSection, ParticleSection, PartnerSection};
use crate::error::{InvalidParam, Result};
use crate::io::{table, OutputDir, Provenance};
use crate::observe::Observer;
use crate::report::chart::{Chart, Series, Style};
use crate::scene::impact::Integrator;
use crate::scene::oblique::{check_angle, ObliqueImpact, ObliqueModel};
use serde::Deserialize;
use serde_json::json;

/// The study file of `kind = "oblique"`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct ObliqueStudy {
    // The header keys, read by `StudyFile`; here so that `deny_unknown_fields` accepts them.
    #[allow(dead_code)]
    kind: String,
    #[allow(dead_code)]
    name: String,
    #[allow(dead_code)]
    output: Option<String>,
    particle: ParticleSection,
    partner: PartnerSection,
    contact: ContactSection,
    integrator: Option<IntegratorSection>,
    oblique: ObliqueSpec,
}

/// `[oblique]`: the impacts.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct ObliqueSpec {
    /// Impact speeds \[m/s\].
    speeds: Vec<f64>,
    /// Angles [deg from the normal, in [0, 90)]: a list.
    angles: Option<Vec<f64>>,
    /// Or a range: `from`, `to` [deg], `count`.
    from: Option<f64>,
    to: Option<f64>,
    count: Option<usize>,
    /// Incident spin [rad/s] (default 0).
    spin: Option<f64>,
}

struct ObliquePlan {
    model: ObliqueModel,
    integ: Integrator,
    speeds: Vec<f64>,
    angles: Vec<f64>,
    spin: f64,
    prov: Provenance,
}

/// The largest number of impacts a study may ask for.
const MAX_IMPACTS: usize = 10_000_000;

/// Plan an oblique study: every section and value checked before anything runs.
pub fn plan(file: &StudyFile, _opts: &RunOptions) -> Result<Box<dyn Study>> {
    let s: ObliqueStudy = file.parse()?;
    let normal = impact_model(&s.particle, &s.partner, &s.contact, "oblique")?;
    let res = s.contact.resistance()?;
    let model = ObliqueModel::new(
        normal.particle,
        normal.partner,
        normal.pair.surface_energy,
        crate::contact::Damping::Alpha(normal.alpha),
        normal.rule,
        &res,
    )
    .map_err(|e| {
        let section = if e.field == "partner" { "partner" } else { "contact.resistance" };
        e.in_section(section)
    })?;
    let integ = IntegratorSection::build(s.integrator.as_ref())?;
    let o = &s.oblique;
    let angles = match (&o.angles, o.from, o.to, o.count) {
        (Some(a), None, None, None) => a.clone(),
        (None, Some(from), Some(to), Some(n)) => {
            if n < 1 {
                return Err(InvalidParam::new("oblique.count", n, ">= 1").into());
            }
            (0..n).map(|k| if n == 1 { from } else { from + (to - from) * k as f64 / (n - 1) as f64 }).collect()
        }
        _ => {
            return Err(InvalidParam::new(
                "oblique.angles",
                "missing or mixed",
                "either angles = [a1, a2, ...] or from, to and count [deg]",
            )
            .into())
        }
    };
    if angles.is_empty() || o.speeds.is_empty() {
        return Err(InvalidParam::new("oblique.speeds/angles", "empty", "at least one speed and one angle").into());
    }
    for &a in &angles {
        check_angle(a).map_err(|e| e.in_section("oblique"))?;
    }
    for &v in &o.speeds {
        model.normal.check_speed("oblique.speeds", v)?;
    }
    if angles.len() * o.speeds.len() > MAX_IMPACTS {
        return Err(InvalidParam::new(
            "oblique",
            angles.len() * o.speeds.len(),
            format!("at most {MAX_IMPACTS} impacts"),
        )
        .into());
    }
    let spin = o.spin.unwrap_or(0.0);
    if !spin.is_finite() {
        return Err(InvalidParam::new("oblique.spin", spin, "a finite number [rad/s]").into());
    }
    let prov = file.provenance(
        json!({"break_rule": model.normal.rule.name(), "damping_alpha": model.normal.alpha, "resistance": res,
               "integrator": integ, "scene": "oblique particle-wall, docs/oblique.md"}),
        vec![],
    )?;
    Ok(Box::new(ObliquePlan { model, integ, speeds: o.speeds.clone(), angles, spin, prov }))
}

/// The CSV columns.
const HEADER: [&str; 15] = [
    "speed",
    "angle",
    "v_n",
    "v_t",
    "e_n",
    "e_t",
    "beta",
    "rebound_angle",
    "spin_out",
    "spin_normalised",
    "slip_fraction",
    "sliding",
    "stuck",
    "contact_time",
    "max_overlap",
];

impl Study for ObliquePlan {
    fn run(&self, out: &OutputDir, obs: &dyn Observer) -> Result<StudyOutcome> {
        obs.begin("oblique impacts (speeds)", self.speeds.len() as u64);
        let mut all: Vec<(f64, Vec<ObliqueImpact>)> = vec![];
        for &v in &self.speeds {
            if obs.cancelled() {
                return Err(crate::Error::Cancelled);
            }
            all.push((v, self.model.sweep(v, &self.angles, self.spin, &self.integ)?));
            obs.advance(1);
        }
        obs.finish();
        let r = self.model.normal.particle.radius;
        let mut rows = vec![];
        for (v, imps) in &all {
            for (a, i) in self.angles.iter().zip(imps) {
                rows.push(vec![
                    *v,
                    *a,
                    i.v_n,
                    i.v_t,
                    i.normal.e,
                    i.e_t,
                    i.beta,
                    i.rebound_angle,
                    i.spin_out,
                    i.spin_out * r / v,
                    i.slip_fraction,
                    f64::from(u8::from(i.regime == crate::scene::oblique::Regime::Sliding)),
                    f64::from(u8::from(i.normal.stuck)),
                    i.normal.contact_time,
                    i.normal.max_overlap,
                ]);
            }
        }
        let mut files = vec![out.write("oblique.csv", table::render(Some(&self.prov), &HEADER, &rows).as_bytes())?];
        let series = |f: &dyn Fn(&ObliqueImpact, f64) -> f64| -> Vec<Series> {
            all.iter()
                .take(6)
                .map(|(v, imps)| {
                    let pts =
                        self.angles.iter().zip(imps).map(|(a, i)| (*a, f(i, *v))).filter(|p| p.1.is_finite()).collect();
                    Series::new(format!("v = {v} m/s"), pts, Style::Line)
                })
                .collect()
        };
        let mut rebound = series(&|i, _| i.rebound_angle);
        let amax = self.angles.iter().cloned().fold(0.0, f64::max);
        rebound.push(Series::new(
            "incidence angle (no friction, e_n = 1)",
            vec![(0.0, 0.0), (amax, amax)],
            Style::Dashed,
        ));
        let charts = [
            (
                "tangential_restitution.svg",
                "Tangential restitution of the centre of mass",
                "e_t = u_out / u_in [-]",
                series(&|i, _| i.e_t),
            ),
            ("rebound_angle.svg", "Rebound angle against impact angle", "rebound angle [deg from the normal]", rebound),
            ("spin.svg", "Rebound spin against impact angle", "spin_out r / v [-]", series(&|i, v| i.spin_out * r / v)),
        ];
        for (name, title, y, s) in charts {
            let svg = Chart {
                title: title.into(),
                x_label: "impact angle [deg from the normal]".into(),
                y_label: y.into(),
                log_x: false,
                log_y: false,
                series: s,
            }
            .to_svg(Some(&self.prov))?;
            files.push(out.write(name, svg.as_bytes())?);
        }
        let n = rows.len();
        files.push(out.write_json(
            "summary.json",
            &json!({"provenance": self.prov, "impacts": n, "speeds": self.speeds, "angles": self.angles, "spin": self.spin,
                    "gross_sliding_above_deg_without_adhesion": (3.5 * self.model.law.mu * (1.0 + crate::contact::damping::restitution_from_alpha(self.model.normal.alpha))).atan().to_degrees()}),
        )?);
        Ok(StudyOutcome {
            output: out.path().into(),
            files,
            summary: format!("{n} oblique impacts ({} speeds x {} angles)", self.speeds.len(), self.angles.len()),
            warnings: vec![],
        })
    }
}
