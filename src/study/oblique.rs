//! The oblique sweep study (`kind = "oblique"`): particle-wall oblique impacts over
//! angles x speeds ([`crate::scene::oblique`]), with the tangential restitution, the
//! rebound angle and the rebound spin against the impact angle (docs/oblique.md).

use super::file::StudyFile;
use super::kind::{RunOptions, Study, StudyOutcome};
use super::sections::{
    impact_model, oblique_model, ContactSection, IntegratorSection, ObliqueGrid, ObliqueSection, ParticleSection,
    PartnerSection,
};
use crate::error::Result;
use crate::io::{table, OutputDir, Provenance};
use crate::observe::Observer;
use crate::report::chart::{Chart, Series, Style};
use crate::scene::impact::Integrator;
use crate::scene::oblique::{ObliqueImpact, ObliqueModel};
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
    oblique: ObliqueSection,
}

struct ObliquePlan {
    model: ObliqueModel,
    integ: Integrator,
    speeds: Vec<f64>,
    angles: Vec<f64>,
    spin: f64,
    prov: Provenance,
}

/// Plan an oblique study: every section and value checked before anything runs.
pub fn plan(file: &StudyFile, _opts: &RunOptions) -> Result<Box<dyn Study>> {
    let s: ObliqueStudy = file.parse()?;
    let normal = impact_model(&s.particle, &s.partner, &s.contact, "oblique")?;
    let res = s.contact.resistance()?;
    let model = oblique_model(&normal, &res)?;
    let integ = IntegratorSection::build(s.integrator.as_ref())?;
    let ObliqueGrid { speeds, angles, spin } = s.oblique.grid(&model.normal)?;
    let prov = file.provenance(
        json!({"break_rule": model.normal.rule.name(), "damping_alpha": model.normal.alpha, "resistance": res,
               "integrator": integ, "scene": "oblique particle-wall, docs/oblique.md"}),
        vec![],
    )?;
    Ok(Box::new(ObliquePlan { model, integ, speeds, angles, spin, prov }))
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
