//! The `uncertainty` study file: `[scene]`, `[reduction]`, `[[parameter]]`,
//! `[correlation]`, `[posterior]`, `[design]`, `[report]` (docs/uncertainty.md), checked
//! into a [`Plan`].

use super::reduce::{Identity, LawReduction, Reduction};
use super::run::{Plan, ReportSettings};
use super::scene::{ImpactObservable, ImpactScene, Ishigami, Scene};
use crate::error::{Error, InvalidParam, Result};
use crate::io::table;
use crate::numerics::design::{Design, DesignKind};
use crate::numerics::dist::{JointDist, Marginal, Posterior};
use crate::scene::packing::{DepositionParams, RunParams, StructureParams};
use crate::study::sections::{
    ContactSection, IntegratorSection, PackingSections, ParticleSection, PartnerSection, ReductionSection,
};
use nalgebra::DMatrix;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;

/// The whole study file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UncertaintyStudy {
    /// Always `uncertainty`.
    pub kind: String,
    /// Names the output folder.
    pub name: String,
    /// Output folder (default `out/<name>`).
    pub output: Option<String>,
    /// `[scene]`: what each sample runs; `kind` selects it.
    pub scene: SceneSection,
    /// `[particle]` (impact and packing scenes): the base values.
    pub particle: Option<ParticleSection>,
    /// `[partner]` (impact: needed; packing: the floor, default a rigid wall).
    pub partner: Option<PartnerSection>,
    /// `[contact]` (impact and packing scenes).
    pub contact: Option<ContactSection>,
    /// `[integrator]` (impact scene, optional).
    pub integrator: Option<IntegratorSection>,
    /// `[deposition]` (packing scene).
    pub deposition: Option<DepositionParams>,
    /// `[run]` (packing scene, optional).
    pub run: Option<RunParams>,
    /// `[structure]` (packing scene, optional).
    pub structure: Option<StructureParams>,
    /// `[reduction]`: the reduction law applied before the scene runs.
    pub reduction: Option<ReductionSection>,
    /// `[[parameter]]`: declared distributions.
    #[serde(default)]
    pub parameter: Vec<ParameterSpec>,
    /// `[correlation]`: normal-score correlations of declared parameters.
    pub correlation: Option<CorrelationSpec>,
    /// `[posterior]`: posterior samples of a fit, resampled as rows.
    pub posterior: Option<PosteriorSpec>,
    /// `[design]`: the sampling design.
    pub design: DesignSpec,
    /// `[report]`: statistics settings.
    pub report: Option<ReportSpec>,
    /// `[emulator]`: emulate the observables from a few of the design's samples.
    pub emulator: Option<super::emulator_spec::EmulatorSpec>,
}

/// `[[parameter]]`: one uncertain parameter.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParameterSpec {
    /// The scene parameter (`surface_energy`, `damping`, `youngs`, ...).
    pub name: String,
    /// `normal` (mean, sd), `lognormal` (median, sigma | mu, sigma | mean, cv),
    /// `uniform` (low, high), `truncated_normal` (mean, sd, low, high).
    pub dist: String,
    /// Mean.
    pub mean: Option<f64>,
    /// Standard deviation.
    pub sd: Option<f64>,
    /// Median (lognormal).
    pub median: Option<f64>,
    /// Mean of ln x (lognormal).
    pub mu: Option<f64>,
    /// Standard deviation of ln x (lognormal).
    pub sigma: Option<f64>,
    /// Coefficient of variation (lognormal, with mean).
    pub cv: Option<f64>,
    /// Lower bound.
    pub low: Option<f64>,
    /// Upper bound.
    pub high: Option<f64>,
}

/// `[correlation]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CorrelationSpec {
    /// The declared parameters the matrix is over, in its row order.
    pub parameters: Vec<String>,
    /// Symmetric, unit diagonal, positive definite.
    pub matrix: Vec<Vec<f64>>,
}

/// `[posterior]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PosteriorSpec {
    /// CSV file of posterior samples (relative to the study file); `#` comment lines allowed.
    pub file: String,
    /// Scene parameter -> CSV column (store columns follow in parameter-name order).
    pub columns: BTreeMap<String, String>,
    /// Leading rows to drop (burn-in), default 0.
    #[serde(default)]
    pub skip: usize,
}

/// `[design]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DesignSpec {
    /// `mc`, `lhs` or `sobol`.
    pub kind: String,
    /// Base samples `N` (sobol: `N (d + 2)` runs).
    pub samples: usize,
    /// Seed (default 1).
    #[serde(default = "one")]
    pub seed: u64,
    /// Replicas (seeds) per sample (default 1).
    #[serde(default = "one_usize")]
    pub replicas: usize,
    /// `[design.stop]`: stop adaptively once the variance split is resolved (`mc` only;
    /// `samples` is then the most that run).
    pub stop: Option<super::stop::StopSpec>,
}

fn one() -> u64 {
    1
}
fn one_usize() -> usize {
    1
}

/// `[report]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReportSpec {
    /// Quantile probabilities (default 0.025, 0.05, 0.25, 0.5, 0.75, 0.95, 0.975).
    pub quantiles: Option<Vec<f64>>,
    /// Bootstrap resamples (default 1000).
    pub bootstrap: Option<usize>,
    /// Histogram bins (default 30).
    pub bins: Option<usize>,
    /// The observable shown in the progress bar, convergence and tornado charts (default the first).
    pub primary: Option<String>,
}

/// `[scene]`: which scene each sample runs, and its own settings.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneSection {
    /// `impact`, `packing` or `ishigami`.
    pub kind: String,
    /// Impact scene: the observables (`sticking_velocity`, `e_at_<v>`, ...).
    pub observables: Option<Vec<String>>,
    /// Impact scene: relative tolerance of the sticking-velocity search.
    pub rel_tol: Option<f64>,
    /// Ishigami: `a` (default 7).
    pub a: Option<f64>,
    /// Ishigami: `b` (default 0.1).
    pub b: Option<f64>,
    /// Ishigami: noise sd (default 0).
    pub noise: Option<f64>,
}

impl UncertaintyStudy {
    fn scene(&self) -> Result<Box<dyn Scene>> {
        let sc = &self.scene;
        let only = |allowed: &[&str]| -> Result<()> {
            let given = [
                ("observables", sc.observables.is_some()),
                ("rel_tol", sc.rel_tol.is_some()),
                ("a", sc.a.is_some()),
                ("b", sc.b.is_some()),
                ("noise", sc.noise.is_some()),
            ];
            match given.iter().find(|(k, g)| *g && !allowed.contains(k)) {
                Some((k, _)) => Err(InvalidParam::new(
                    format!("scene.{k}"),
                    "given",
                    format!("absent for scene.kind = \"{}\"", sc.kind),
                )
                .into()),
                None => Ok(()),
            }
        };
        let missing =
            |f: &str, kind: &str| InvalidParam::new(f, "missing", format!("needed with scene.kind = \"{kind}\""));
        match sc.kind.as_str() {
            "impact" => {
                only(&["observables", "rel_tol"])?;
                let ps = self.particle.as_ref().ok_or_else(|| missing("particle", "impact"))?;
                let ws = self.partner.as_ref().ok_or_else(|| missing("partner", "impact"))?;
                let cs = self.contact.as_ref().ok_or_else(|| missing("contact", "impact"))?;
                cs.normal_only("uncertainty impact")?;
                let model = crate::study::sections::impact_model(ps, ws, cs, "uncertainty")?;
                let integrator = IntegratorSection::build(self.integrator.as_ref())?;
                let rel_tol = sc.rel_tol.unwrap_or(crate::scene::impact::sticking::DEFAULT_REL_TOL);
                if !(rel_tol > 0.0 && rel_tol < 0.1) {
                    return Err(InvalidParam::new("scene.rel_tol", rel_tol, "in (0, 0.1)").into());
                }
                let names = sc.observables.clone().unwrap_or_default();
                if names.is_empty() {
                    return Err(InvalidParam::new("scene.observables", "[]", "at least one observable").into());
                }
                let observables = names.iter().map(|o| ImpactObservable::parse(o)).collect::<Result<Vec<_>, _>>()?;
                Ok(Box::new(ImpactScene {
                    particle: model.particle,
                    partner: model.partner,
                    surface_energy: cs.surface_energy()?,
                    alpha: model.alpha,
                    rule: cs.break_rule,
                    integrator,
                    rel_tol,
                    observables,
                }))
            }
            "ishigami" => {
                only(&["a", "b", "noise"])?;
                let noise = sc.noise.unwrap_or(0.0);
                crate::error::check::non_negative("scene.noise", noise)?;
                Ok(Box::new(Ishigami { a: sc.a.unwrap_or(7.0), b: sc.b.unwrap_or(0.1), noise }))
            }
            "packing" => {
                only(&[])?;
                let sections = PackingSections {
                    particle: self.particle.as_ref().ok_or_else(|| missing("particle", "packing"))?,
                    partner: self.partner.as_ref(),
                    contact: self.contact.as_ref().ok_or_else(|| missing("contact", "packing"))?,
                    deposition: self.deposition.as_ref().ok_or_else(|| missing("deposition", "packing"))?,
                    run: self.run.as_ref(),
                    structure: self.structure.as_ref(),
                };
                Ok(Box::new(super::packing::PackingScene::new(sections.check()?)?))
            }
            k => Err(InvalidParam::new("scene.kind", format!("\"{k}\""), "impact, ishigami or packing").into()),
        }
    }
}

fn marginal(p: &ParameterSpec) -> Result<Marginal, InvalidParam> {
    let f = format!("parameter.{}", p.name);
    let need = |k: &str, v: Option<f64>| v.ok_or_else(|| InvalidParam::new(format!("{f}.{k}"), "missing", "a number"));
    let given: Vec<&str> = [
        ("mean", p.mean),
        ("sd", p.sd),
        ("median", p.median),
        ("mu", p.mu),
        ("sigma", p.sigma),
        ("cv", p.cv),
        ("low", p.low),
        ("high", p.high),
    ]
    .iter()
    .filter(|x| x.1.is_some())
    .map(|x| x.0)
    .collect();
    let only = |allowed: &[&str]| -> Result<(), InvalidParam> {
        match given.iter().find(|g| !allowed.contains(g)) {
            Some(g) => Err(InvalidParam::new(
                format!("{f}.{g}"),
                "given",
                format!("only {} for dist = {}", allowed.join(", "), p.dist),
            )),
            None => Ok(()),
        }
    };
    let m = match p.dist.as_str() {
        "normal" => {
            only(&["mean", "sd"])?;
            Marginal::Normal { mean: need("mean", p.mean)?, sd: need("sd", p.sd)? }
        }
        "uniform" => {
            only(&["low", "high"])?;
            Marginal::Uniform { low: need("low", p.low)?, high: need("high", p.high)? }
        }
        "truncated_normal" => {
            only(&["mean", "sd", "low", "high"])?;
            Marginal::TruncatedNormal {
                mean: need("mean", p.mean)?,
                sd: need("sd", p.sd)?,
                low: need("low", p.low)?,
                high: need("high", p.high)?,
            }
        }
        "lognormal" => match (p.median, p.mu, p.mean) {
            (Some(md), None, None) => {
                only(&["median", "sigma"])?;
                crate::error::check::positive(&format!("{f}.median"), md)?;
                Marginal::LogNormal { mu: md.ln(), sigma: need("sigma", p.sigma)? }
            }
            (None, Some(mu), None) => {
                only(&["mu", "sigma"])?;
                Marginal::LogNormal { mu, sigma: need("sigma", p.sigma)? }
            }
            (None, None, Some(mean)) => {
                only(&["mean", "cv"])?;
                crate::error::check::positive(&format!("{f}.mean"), mean)?;
                let cv = crate::error::check::positive(&format!("{f}.cv"), need("cv", p.cv)?)?;
                Marginal::lognormal_mean_cv(mean, cv)
            }
            _ => return Err(InvalidParam::new(f, "lognormal", "exactly one of median + sigma, mu + sigma, mean + cv")),
        },
        o => return Err(InvalidParam::new(format!("{f}.dist"), o, "normal, lognormal, uniform or truncated_normal")),
    };
    m.check(&f)?;
    Ok(m)
}

fn posterior(spec: &PosteriorSpec, base: &Path) -> Result<Posterior> {
    let path = base.join(&spec.file);
    let t = table::read_numeric(&path)?;
    let mut names = vec![];
    let mut cols = vec![];
    for (param, col) in &spec.columns {
        let c = t.column(col).ok_or_else(|| {
            InvalidParam::new(
                format!("posterior.columns.{param}"),
                format!("\"{col}\""),
                format!("a column of {} ({})", path.display(), t.header.join(", ")),
            )
        })?;
        names.push(param.clone());
        cols.push(c);
    }
    if names.is_empty() {
        return Err(InvalidParam::new("posterior.columns", "{}", "at least one parameter = \"column\"").into());
    }
    let rows: Vec<Vec<f64>> = t.rows.iter().skip(spec.skip).map(|r| cols.iter().map(|&c| r[c]).collect()).collect();
    if rows.is_empty() {
        return Err(InvalidParam::new(
            "posterior.skip",
            spec.skip,
            format!("< {} (the rows of {})", t.rows.len(), path.display()),
        )
        .into());
    }
    if let Some(v) = rows.iter().flatten().find(|v| !v.is_finite()) {
        return Err(Error::Input(format!("{}: non-finite posterior value {v}", path.display())));
    }
    Ok(Posterior { names, rows })
}

impl UncertaintyStudy {
    /// Check everything (reading the posterior file relative to `base`) and build the plan.
    pub fn plan(&self, base: &Path) -> Result<Plan> {
        let scene = self.scene()?;
        if self.scene.kind != "impact" && self.integrator.is_some() {
            return Err(InvalidParam::new("integrator", "given", "only with scene.kind = \"impact\"").into());
        }
        if self.scene.kind == "ishigami" {
            for (name, given) in [
                ("particle", self.particle.is_some()),
                ("partner", self.partner.is_some()),
                ("contact", self.contact.is_some()),
                ("deposition", self.deposition.is_some()),
            ] {
                if given {
                    return Err(InvalidParam::new(name, "given", "absent with scene.kind = \"ishigami\"").into());
                }
            }
        }
        let defaults = scene.defaults();
        let reduction: Box<dyn Reduction> = match &self.reduction {
            None => Box::new(Identity),
            Some(r) => Box::new(LawReduction::new(r.law()?.name(), r.lambda)?),
        };
        let mut declared = vec![];
        for p in &self.parameter {
            if defaults.get(&p.name).is_none() {
                return Err(InvalidParam::new(
                    "parameter.name",
                    &p.name,
                    format!("a {} scene parameter: {}", scene.kind(), defaults.names.join(", ")),
                )
                .into());
            }
            declared.push((p.name.clone(), marginal(p)?));
        }
        let post = match &self.posterior {
            None => None,
            Some(s) => {
                for n in s.columns.keys() {
                    if defaults.get(n).is_none() {
                        return Err(InvalidParam::new(
                            "posterior.columns",
                            n,
                            format!("a {} scene parameter: {}", scene.kind(), defaults.names.join(", ")),
                        )
                        .into());
                    }
                }
                Some(posterior(s, base)?)
            }
        };
        let corr = match &self.correlation {
            None => None,
            Some(c) => {
                let k = declared.len();
                let idx: Vec<usize> = c
                    .parameters
                    .iter()
                    .map(|n| {
                        declared.iter().position(|d| &d.0 == n).ok_or_else(|| {
                            InvalidParam::new("correlation.parameters", n, "names of declared [[parameter]]s")
                        })
                    })
                    .collect::<Result<_, _>>()?;
                let m = c.parameters.len();
                if c.matrix.len() != m || c.matrix.iter().any(|r| r.len() != m) {
                    return Err(InvalidParam::new(
                        "correlation.matrix",
                        "shape",
                        format!("{m}x{m} (one row per correlation.parameters entry)"),
                    )
                    .into());
                }
                // Entries named by the user's rows and columns (the parameters), before
                // the matrix is embedded in the full one over every declared parameter.
                for (a, na) in c.parameters.iter().enumerate() {
                    for (b, nb) in c.parameters.iter().enumerate() {
                        let v = c.matrix[a][b];
                        let ok = if a == b { v == 1.0 } else { v.is_finite() && v.abs() <= 1.0 && v == c.matrix[b][a] };
                        if !ok {
                            return Err(InvalidParam::new(
                                format!("correlation.matrix row {} ({na}), column {} ({nb})", a + 1, b + 1),
                                v,
                                "a symmetric matrix with 1 on the diagonal and entries in [-1, 1]",
                            )
                            .into());
                        }
                    }
                }
                let mut full = DMatrix::<f64>::identity(k, k);
                for (a, &ia) in idx.iter().enumerate() {
                    for (b, &ib) in idx.iter().enumerate() {
                        full[(ia, ib)] = c.matrix[a][b];
                    }
                }
                Some(full)
            }
        };
        let dist = JointDist::new(declared, corr, post)?;
        let kind = DesignKind::parse(&self.design.kind)?;
        if kind == DesignKind::Sobol && dist.cholesky.is_some() {
            return Err(InvalidParam::new(
                "design.kind",
                "sobol",
                "mc or lhs with a [correlation] (Sobol' indices need independent factors)",
            )
            .into());
        }
        if !(1..=10_000).contains(&self.design.replicas) {
            return Err(InvalidParam::new("design.replicas", self.design.replicas, "in [1, 10000]").into());
        }
        let design = Design::new(kind, self.design.samples, self.design.seed, dist.factors())?;
        let r =
            self.report.clone().unwrap_or(ReportSpec { quantiles: None, bootstrap: None, bins: None, primary: None });
        let quantiles = r.quantiles.unwrap_or_else(|| vec![0.025, 0.05, 0.25, 0.5, 0.75, 0.95, 0.975]);
        if let Some(q) = quantiles.iter().find(|q| !(**q >= 0.0 && **q <= 1.0)) {
            return Err(InvalidParam::new("report.quantiles", q, "probabilities in [0, 1]").into());
        }
        let bootstrap = r.bootstrap.unwrap_or(1000);
        if !(10..=100_000).contains(&bootstrap) {
            return Err(InvalidParam::new("report.bootstrap", bootstrap, "in [10, 100000]").into());
        }
        let bins = r.bins.unwrap_or(30);
        if !(1..=1000).contains(&bins) {
            return Err(InvalidParam::new("report.bins", bins, "in [1, 1000]").into());
        }
        let obs = scene.observable_names();
        let primary = match r.primary {
            None => 0,
            Some(p) => obs
                .iter()
                .position(|o| *o == p)
                .ok_or_else(|| InvalidParam::new("report.primary", &p, format!("one of {}", obs.join(", "))))?,
        };
        let mut plan = Plan::new(
            scene,
            reduction,
            dist,
            design,
            self.design.replicas,
            ReportSettings { quantiles, bootstrap, bins, primary },
        )?;
        plan.files_read = self.posterior.iter().map(|p| base.join(&p.file)).collect();
        if let Some(stop) = &self.design.stop {
            if kind != DesignKind::Mc {
                return Err(InvalidParam::new(
                    "design.kind",
                    kind.name(),
                    "mc with [design.stop] (a prefix of an lhs or sobol design is not one)",
                )
                .into());
            }
            let rule = stop.rule(self.design.samples, self.design.replicas)?;
            if rule.budget_particle_steps.is_some() && self.scene.kind != "packing" {
                return Err(InvalidParam::new(
                    "design.stop.budget_particle_steps",
                    "given",
                    "only with scene.kind = \"packing\"",
                )
                .into());
            }
            if let (Some(b), Some(cfg)) = (rule.budget_particle_steps, plan.scene.packing_config()) {
                // No deposition ends before it has been at rest for rest_time collision
                // times, dt = time_step_factor t_c: at least count * rest_time /
                // time_step_factor particle-steps each.
                let each = cfg.deposition.count as f64 * cfg.run.rest_time / cfg.run.time_step_factor;
                let first = each * (rule.min_samples * self.design.replicas) as f64;
                if b < first {
                    return Err(InvalidParam::new(
                        "design.stop.budget_particle_steps",
                        format!("{b:e}"),
                        format!(
                            ">= {first:.3e}: the first check needs {} depositions of at least {each:.3e} particle-steps each ({} spheres at rest for {} t_c at dt = {} t_c; typically 10-100x more)",
                            rule.min_samples * self.design.replicas,
                            cfg.deposition.count,
                            cfg.run.rest_time,
                            cfg.run.time_step_factor
                        ),
                    )
                    .into());
                }
            }
            plan.stop = Some(rule);
        }
        if let Some(e) = &self.emulator {
            if kind == DesignKind::Sobol {
                return Err(InvalidParam::new(
                    "design.kind",
                    "sobol",
                    "mc or lhs with [emulator] (the design's samples are the pool the emulator predicts)",
                )
                .into());
            }
            if self.design.stop.is_some() {
                return Err(InvalidParam::new("design.stop", "given", "absent with [emulator]").into());
            }
            plan.emulator =
                Some(e.settings(plan.parameter_names().len(), self.design.samples, self.design.replicas)?);
        }
        Ok(plan)
    }
}
