//! The oblique sweep study (`kind = "oblique"`): oblique impacts over angles x speeds
//! x a grid of `[contact.resistance]` values ([`crate::scene::oblique`]), with the
//! tangential restitution, the rebound angle and the rebound spin against the impact
//! angle (docs/oblique.md).

use super::file::StudyFile;
use super::interface::{RunOptions, Study, StudyOutcome};
use super::sections::{
    impact_model, oblique_model, ContactSection, IntegratorSection, ObliqueGrid, ObliqueSection, ParticleSection,
    PartnerSection, MAX_OBLIQUE_IMPACTS,
};
use crate::contact::Resistance;
use crate::error::{InvalidParam, Result};
use crate::io::{OutputDir, Provenance};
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
    grid: Option<ResistanceGrid>,
}

/// `[grid]`: values of `[contact.resistance]` keys to sweep, in their spelling there;
/// every combination is run (a key left out keeps its `[contact.resistance]` value).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct ResistanceGrid {
    /// Friction coefficients `mu` \[-\].
    mu: Option<Vec<f64>>,
    /// Tangential damping coefficients `alpha_t` \[-\].
    damping: Option<Vec<f64>>,
    /// Critical rolling angles \[rad\].
    theta_crit: Option<Vec<f64>>,
    /// Multipliers of the seed's rolling spring \[-\].
    rolling_stiffness_factor: Option<Vec<f64>>,
}

/// Sets one `[contact.resistance]` value.
type Setter = fn(&mut Resistance, f64);

impl ResistanceGrid {
    /// Every combination of the listed values over `base`, each checked; errors name
    /// `grid.KEY`.
    fn points(&self, base: &Resistance) -> Result<Vec<Resistance>> {
        let mut points = vec![*base];
        let keys: [(&str, &Option<Vec<f64>>, Setter); 4] = [
            ("mu", &self.mu, |r, v| r.mu = v),
            ("damping", &self.damping, |r, v| r.damping = Some(v)),
            ("theta_crit", &self.theta_crit, |r, v| r.theta_crit = v),
            ("rolling_stiffness_factor", &self.rolling_stiffness_factor, |r, v| r.rolling_stiffness_factor = v),
        ];
        for (key, values, set) in keys {
            let Some(values) = values else { continue };
            if values.is_empty() {
                return Err(InvalidParam::new(format!("grid.{key}"), "[]", "at least one value").into());
            }
            points = points
                .iter()
                .flat_map(|p| values.iter().map(move |&v| (p, v)))
                .map(|(p, v)| {
                    let mut q = *p;
                    set(&mut q, v);
                    q.validate().map_err(|e| InvalidParam { field: format!("grid.{key}"), ..e })?;
                    Ok(q)
                })
                .collect::<Result<Vec<_>>>()?;
        }
        Ok(points)
    }
}

struct ObliquePlan {
    /// One model per grid point, with its resistance.
    models: Vec<(Resistance, ObliqueModel)>,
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
    let points = s.grid.unwrap_or_default().points(&res)?;
    let models = points
        .into_iter()
        .map(|r| Ok((r, oblique_model(&normal, &r)?)))
        .collect::<Result<Vec<(Resistance, ObliqueModel)>>>()?;
    let integ = IntegratorSection::build(s.integrator.as_ref())?;
    let ObliqueGrid { speeds, angles, spin } = s.oblique.grid(&normal)?;
    let total = models.len() * speeds.len() * angles.len();
    if total > MAX_OBLIQUE_IMPACTS {
        return Err(InvalidParam::new(
            "grid",
            format!("{} points x {} speeds x {} angles = {total} impacts", models.len(), speeds.len(), angles.len()),
            format!("at most {MAX_OBLIQUE_IMPACTS} impacts"),
        )
        .into());
    }
    let grid: Vec<&Resistance> = models.iter().map(|m| &m.0).collect();
    let scene = if normal.partner == crate::contact::Partner::Particle { "two particles" } else { "particle-wall" };
    let prov = file.provenance(
        json!({"break_rule": normal.rule.name(), "damping_alpha": normal.alpha, "resistance": res, "grid": grid,
               "integrator": integ, "scene": format!("oblique {scene}, docs/oblique.md")}),
        vec![],
    )?;
    Ok(Box::new(ObliquePlan { models, integ, speeds, angles, spin, prov }))
}

/// The CSV columns of oblique impacts: the oblique study's `oblique.csv` and the
/// output of `jkrdem oblique` alike (docs/oblique.md). `regime` is a word (`sliding`,
/// `sticking`, `partial`); `sliding` and `stuck` are 0 or 1.
pub const OBLIQUE_HEADER: [&str; 27] = [
    "speed",
    "angle",
    "v_n",
    "v_t",
    "spin_in",
    "partner_spin_in",
    "e_n",
    "e_t",
    "beta",
    "rebound_angle",
    "spin_out",
    "spin_normalised",
    "partner_spin_out",
    "v_t_out",
    "regime",
    "sliding",
    "slip_fraction",
    "stuck",
    "contact_time",
    "max_overlap",
    "turn",
    "steps",
    "point",
    "mu",
    "damping",
    "theta_crit",
    "rolling_stiffness_factor",
];

/// One oblique impact `i` at `speed` \[m/s\] and `angle` \[deg\] as a CSV line (with its
/// newline) in the columns of [`OBLIQUE_HEADER`]: `radius` \[m\] normalises the spin
/// (`spin_out r / speed`), `point` is the grid point of the resistance `res`, whose
/// tangential damping in force is `alpha_t`.
pub fn oblique_line(
    speed: f64,
    angle: f64,
    i: &ObliqueImpact,
    radius: f64,
    point: usize,
    res: &Resistance,
    alpha_t: f64,
) -> String {
    let regime = match i.regime {
        crate::scene::oblique::Regime::Sliding => "sliding",
        crate::scene::oblique::Regime::Sticking => "sticking",
        crate::scene::oblique::Regime::Partial => "partial",
    };
    let head = [speed, angle, i.v_n, i.v_t, i.spin_in, i.partner_spin_in, i.normal.e, i.e_t, i.beta];
    let mid = [i.rebound_angle, i.spin_out, i.spin_out * radius / speed, i.partner_spin_out, i.v_t_out];
    let tail = [
        f64::from(u8::from(i.regime == crate::scene::oblique::Regime::Sliding)),
        i.slip_fraction,
        f64::from(u8::from(i.normal.stuck)),
        i.normal.contact_time,
        i.normal.max_overlap,
        i.turn,
        i.normal.steps as f64,
        point as f64,
        res.mu,
        alpha_t,
        res.theta_crit,
        res.rolling_stiffness_factor,
    ];
    // `head,mid,regime,tail`, each number as `{}` writes it, into one string.
    let mut s = String::with_capacity(512);
    for x in head.iter().chain(&mid) {
        crate::io::table::push_number(&mut s, *x);
        s.push(',');
    }
    s.push_str(regime);
    for x in &tail {
        s.push(',');
        crate::io::table::push_number(&mut s, *x);
    }
    s.push('\n');
    s
}

impl Study for ObliquePlan {
    fn work(&self) -> super::work::Work {
        let n = self.models.len() * self.speeds.len() * self.angles.len();
        super::work::Work {
            what: format!(
                "{} grid point(s) x {} speeds x {} angles = {n} oblique impacts",
                self.models.len(),
                self.speeds.len(),
                self.angles.len()
            ),
            impacts: n as u64,
            memory: n as f64 * super::budget::BYTES_PER_IMPACT,
            ..Default::default()
        }
    }

    fn run(&self, out: &OutputDir, obs: &dyn Observer) -> Result<StudyOutcome> {
        obs.begin("oblique impacts (grid points x speeds)", (self.models.len() * self.speeds.len()) as u64);
        // (point, speed, impacts)
        let mut all: Vec<(usize, f64, Vec<ObliqueImpact>)> = vec![];
        for (k, (_, model)) in self.models.iter().enumerate() {
            for &v in &self.speeds {
                if obs.cancelled() {
                    return Err(crate::Error::Cancelled);
                }
                all.push((k, v, model.sweep(v, &self.angles, self.spin, &self.integ)?));
                obs.advance(1);
            }
        }
        obs.finish();
        let normal = &self.models[0].1.normal;
        let r = normal.particle.radius;
        let mut csv = self.prov.csv_comment();
        csv.push_str(&OBLIQUE_HEADER.join(","));
        csv.push('\n');
        for (k, v, imps) in &all {
            let (res, model) = &self.models[*k];
            for (a, i) in self.angles.iter().zip(imps) {
                csv.push_str(&oblique_line(*v, *a, i, r, *k, res, model.law.alpha_t));
            }
        }
        let mut files = vec![out.write("oblique.csv", csv.as_bytes())?];
        let several = self.models.len() > 1;
        let series = |f: &dyn Fn(&ObliqueImpact, f64) -> f64| -> Vec<Series> {
            all.iter()
                .take(8)
                .map(|(k, v, imps)| {
                    let pts =
                        self.angles.iter().zip(imps).map(|(a, i)| (*a, f(i, *v))).filter(|p| p.1.is_finite()).collect();
                    let res = &self.models[*k].0;
                    let label = if several {
                        format!(
                            "v = {v} m/s, mu = {}, alpha_t = {:.3}, theta_crit = {}",
                            res.mu, self.models[*k].1.law.alpha_t, res.theta_crit
                        )
                    } else {
                        format!("v = {v} m/s")
                    };
                    Series::new(label, pts, Style::Line)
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
        let n: usize = all.iter().map(|(_, _, imps)| imps.len()).sum();
        files.push(out.write_json(
            "summary.json",
            &json!({"provenance": self.prov, "impacts": n, "speeds": self.speeds, "angles": self.angles, "spin": self.spin,
                    "grid_points": self.models.len(),
                    "gross_sliding_above_deg_without_adhesion": self.models.iter().map(|(_, m)| (3.5 * m.law.mu * (1.0 + crate::contact::damping::restitution_from_alpha(m.normal.alpha))).atan().to_degrees()).collect::<Vec<f64>>()}),
        )?);
        Ok(StudyOutcome {
            output: out.path().into(),
            files,
            summary: format!(
                "{n} oblique impacts ({} grid points x {} speeds x {} angles)",
                self.models.len(),
                self.speeds.len(),
                self.angles.len()
            ),
            warnings: vec![],
        })
    }
}
