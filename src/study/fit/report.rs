//! Running a fit: the report's struct tree ([`FitReport`]) and its assembly from the
//! three methods; the files and the stdout summary are written by `output.rs`, which
//! uses this module (never the other way).
//!
//! (Longer than 500 lines on purpose: the report's struct tree and its assembly from
//! the three methods change together; docs/architecture.md.)

use super::curve::Evaluator;
use super::data::{FitData, Measured};
use super::derive::{derive, DerivedSet, Reduction, Resistances};
use super::known::KnownProperties;
use super::lsq::{self, LsqFit, LsqSettings};
use super::master::{MasterTable, TableError, TableSettings};
use super::misfit::{assess, Misfit};
use super::problem::{Bounds, Problem};
use super::spec::{FitSpec, Methods};
use super::staged::{staged_inversion, StagedInversion};
use crate::contact::damping::restitution_from_alpha;
use crate::contact::BreakRule;
use crate::error::{Error, Result};
use crate::io::Provenance;
use crate::numerics::mcmc::{self, Chain, Marginal, McmcSettings};
use crate::scene::impact::Integrator;
use serde::Serialize;
use std::path::Path;
use std::sync::Arc;

/// How to run a fit.
#[derive(Debug, Clone, PartialEq)]
pub struct FitRun {
    /// Methods.
    pub methods: Methods,
    /// Least-squares settings.
    pub lsq: LsqSettings,
    /// Sampler settings.
    pub mcmc: McmcSettings,
    /// Upper bound of alpha \[-\].
    pub alpha_max: f64,
    /// Curve evaluation: `"table"` or `"direct"`.
    pub evaluator: String,
    /// Real properties and reduction, if the real modulus is known.
    pub reduction: Option<Reduction>,
    /// Real friction and rolling resistance.
    pub resistances: Resistances,
}

impl Default for FitRun {
    fn default() -> Self {
        Self {
            methods: Methods { staged: true, lsq: true, mcmc: false },
            lsq: LsqSettings::default(),
            mcmc: McmcSettings::default(),
            alpha_max: 1.5,
            evaluator: "table".into(),
            reduction: None,
            resistances: Resistances::default(),
        }
    }
}

/// The master table as used, with its measured error.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TableInfo {
    /// Grid.
    pub settings: TableSettings,
    /// Impact evaluations to build it.
    pub build_impacts: u64,
    /// Impact evaluations to measure its error.
    pub check_impacts: u64,
    /// Measured interpolation error.
    pub error: TableError,
}

/// How curves were evaluated, and the cost.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EvaluatorInfo {
    /// `"table"` or `"direct"`.
    pub kind: String,
    /// The master table, when used.
    pub table: Option<TableInfo>,
    /// Impact evaluations during fitting (direct calls; table: off-table fallbacks).
    pub fit_impacts: u64,
    /// Candidate curves evaluated (all methods).
    pub curve_evaluations: u64,
}

/// The data as used.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DataSummary {
    /// Source file.
    pub source: String,
    /// Points.
    pub n_points: usize,
    /// Rebounds.
    pub n_rebound: usize,
    /// Stuck points.
    pub n_stuck: usize,
    /// Measured sticking velocity \[m/s\].
    pub v_stick: Option<Measured>,
    /// Whether the data gave `e_sd`.
    pub has_e_sd: bool,
    /// Speeds \[m/s\].
    pub v_in: Vec<f64>,
    /// Restitution \[-\].
    pub e: Vec<f64>,
    /// Standard deviations of `e` \[-\], where the data gave them.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub e_sd: Option<Vec<f64>>,
}

/// Posterior summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PosteriorSummary {
    /// Settings.
    pub settings: McmcSettings,
    /// Acceptance and evaluation count.
    pub chain: Chain,
    /// `alpha` \[-\].
    pub alpha: Marginal,
    /// `v_c0` \[m/s\].
    pub v_c0: Marginal,
    /// Surface energy at the chosen modulus [J/m^2].
    pub surface_energy: Marginal,
    /// Correlation of `alpha` and `ln v_c0`.
    pub correlation: f64,
}

/// The best estimate.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Best {
    /// `"lsq"` or `"staged"`.
    pub source: String,
    /// Damping coefficient \[-\].
    pub alpha: f64,
    /// Its sd \[-\] (null for the staged inversion alone).
    pub sd_alpha: Option<f64>,
    /// Undamped sticking velocity \[m/s\].
    pub v_c0: f64,
    /// Its sd \[m/s\].
    pub sd_v_c0: Option<f64>,
    /// Sticking velocity `v_c0 f(alpha)` \[m/s\].
    pub sticking_velocity: f64,
    /// Its sd \[m/s\].
    pub sd_sticking_velocity: Option<f64>,
    /// Hertz restitution of `alpha`, the high-speed limit of e \[-\].
    pub hertz_restitution: f64,
}

/// What the data determine and what they do not.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Identifiability {
    /// Determined quantities.
    pub determined: Vec<String>,
    /// Not determined.
    pub not_determined: Vec<String>,
    /// The E-gamma ridge: `(particle youngs \[Pa\], surface energy [J/m^2])` pairs that
    /// all reproduce the fitted curve.
    pub ridge: Vec<(f64, f64)>,
    /// In words.
    pub statement: String,
}

/// The full fit report (written as `fit.json`).
#[derive(Debug, Clone, Serialize)]
pub struct FitReport {
    /// Study name.
    pub name: String,
    /// Data.
    pub data: DataSummary,
    /// Known properties (chosen set).
    pub known: KnownProperties,
    /// Real properties and reduction.
    pub reduction: Option<Reduction>,
    /// Parameter bounds.
    pub bounds: Bounds,
    /// Curve evaluation.
    pub evaluator: EvaluatorInfo,
    /// The staged inversion.
    pub staged: Option<StagedInversion>,
    /// Parameter set from the staged inversion.
    pub staged_derived: Option<DerivedSet>,
    /// The least-squares fit.
    pub lsq: Option<LsqFit>,
    /// The posterior.
    pub posterior: Option<PosteriorSummary>,
    /// Best estimate.
    pub best: Best,
    /// The DEM parameter set from the best estimate.
    pub derived: DerivedSet,
    /// Identifiability.
    pub identifiability: Identifiability,
    /// Misfit assessment.
    pub misfit: Misfit,
    /// Warnings about the method (not the data): staged inversion on a bound, table error.
    pub warnings: Vec<String>,
    /// Provenance.
    pub provenance: Option<Provenance>,
}

/// A finished fit: the report, the posterior chain, and the evaluator state.
pub struct FitOutcome {
    /// The report.
    pub report: FitReport,
    /// The posterior chain, if sampled.
    pub chain: Option<Chain>,
    evaluator: Evaluator,
}

impl FitOutcome {
    /// Model restitution \[-\] at speeds `v` \[m/s\] for `(alpha, v_c0 \[m/s\])`.
    pub fn curve(&self, alpha: f64, v_c0: f64, v: &[f64]) -> Vec<f64> {
        self.evaluator.curve(alpha, v_c0, v)
    }
}

/// Build the evaluator for `known` (`"table"` or `"direct"`).
pub fn evaluator(kind: &str, known: &KnownProperties, alpha_max: f64) -> Result<Evaluator> {
    match kind {
        "table" => Ok(Evaluator::Table(master_table(known.rule, alpha_max)?)),
        "direct" => Ok(Evaluator::direct(*known, Integrator::default())),
        other => Err(crate::error::InvalidParam::new("fit.evaluator", other, "table or direct").into()),
    }
}

/// The master table for `rule` and `alpha_max`, built once per process and shared.
pub fn master_table(rule: BreakRule, alpha_max: f64) -> Result<Arc<MasterTable>> {
    use std::sync::Mutex;
    static CACHE: Mutex<Vec<(BreakRule, u64, Arc<MasterTable>)>> = Mutex::new(Vec::new());
    let key = alpha_max.to_bits();
    if let Some(t) = CACHE.lock().ok().and_then(|c| c.iter().find(|x| x.0 == rule && x.1 == key).map(|x| x.2.clone())) {
        return Ok(t);
    }
    let t = Arc::new(MasterTable::build(rule, TableSettings { alpha_max, ..TableSettings::default() })?);
    if let Ok(mut c) = CACHE.lock() {
        c.push((rule, key, t.clone()));
    }
    Ok(t)
}

/// Fit `data` for `known` (module docs of [`super`]).
pub fn fit_data(data: &FitData, known: &KnownProperties, run: &FitRun) -> Result<FitOutcome> {
    let ev = evaluator(&run.evaluator, known, run.alpha_max)?;
    let fallback0 = ev.impacts();
    let bounds = Bounds::for_data(data, run.alpha_max);
    let (staged, lsqf, chain, curve_evals) = {
        let p = Problem::new(data, &ev, bounds);
        let staged = staged_inversion(&p)?;
        let lsqf =
            if run.methods.lsq { Some(lsq::fit(&p, Some([staged.alpha, staged.v_c0.ln()]), &run.lsq)?) } else { None };
        let chain = match (&lsqf, run.methods.mcmc) {
            (Some(l), true) if !(l.s2 > 0.0 && l.s2.is_finite()) => {
                return Err(Error::Input(format!(
                    "{}: the residuals are exactly zero and the data give no e_sd: there is no \
                     noise level to sample a posterior with (add an e_sd column)",
                    data.source
                )))
            }
            (Some(l), true) => {
                let s2 = l.s2;
                Some(mcmc::sample(
                    |t| -0.5 * p.chi2(t) / s2,
                    [l.alpha, l.ln_v_c0],
                    [l.sd_alpha.max(1e-6) * 0.1, l.sd_ln_v_c0.max(1e-6) * 0.1],
                    &run.mcmc,
                )?)
            }
            _ => None,
        };
        (staged, lsqf, chain, p.curve_evaluations())
    };
    let f = |a: f64| ev.damping_factor(a);
    let best = match &lsqf {
        Some(l) => {
            let vs = l.v_c0 * f(l.alpha);
            let h = 1e-4;
            let dlnf =
                ((f(l.alpha + h)).ln() - (f((l.alpha - h).max(0.0))).ln()) / (l.alpha + h - (l.alpha - h).max(0.0));
            let c = l.covariance;
            let var_lnvs = dlnf * dlnf * c[0][0] + 2.0 * dlnf * c[0][1] + c[1][1];
            Best {
                source: "lsq".into(),
                alpha: l.alpha,
                sd_alpha: Some(l.sd_alpha),
                v_c0: l.v_c0,
                sd_v_c0: Some(l.v_c0 * l.sd_ln_v_c0),
                sticking_velocity: vs,
                sd_sticking_velocity: Some(vs * var_lnvs.max(0.0).sqrt()),
                hertz_restitution: restitution_from_alpha(l.alpha),
            }
        }
        None => Best {
            source: "staged".into(),
            alpha: staged.alpha,
            sd_alpha: None,
            v_c0: staged.v_c0,
            sd_v_c0: None,
            sticking_velocity: staged.v_s,
            sd_sticking_velocity: None,
            hertz_restitution: restitution_from_alpha(staged.alpha),
        },
    };
    let sd_ln = lsqf.as_ref().map_or(f64::NAN, |l| l.sd_ln_v_c0);
    let derived = derive(known, run.reduction.as_ref(), run.resistances, best.alpha, best.v_c0, sd_ln)?;
    let staged_derived =
        Some(derive(known, run.reduction.as_ref(), run.resistances, staged.alpha, staged.v_c0, f64::NAN)?);
    let posterior = match &chain {
        Some(c) => {
            let a: Vec<f64> = c.samples.iter().map(|s| s[0]).collect();
            let l: Vec<f64> = c.samples.iter().map(|s| s[1]).collect();
            let v: Vec<f64> = l.iter().map(|x| x.exp()).collect();
            let unit = known.unit_v_c0()?;
            let g: Vec<f64> = v.iter().map(|x| (x / unit).powf(1.2)).collect();
            let (ma, ml) = (mcmc::marginal(&a), mcmc::marginal(&l));
            let cov = a.iter().zip(&l).map(|(x, y)| (x - ma.mean) * (y - ml.mean)).sum::<f64>()
                / (a.len() as f64 - 1.0).max(1.0);
            Some(PosteriorSummary {
                settings: run.mcmc,
                chain: c.clone(),
                alpha: ma,
                v_c0: mcmc::marginal(&v),
                surface_energy: mcmc::marginal(&g),
                correlation: cov / (ma.sd * ml.sd),
            })
        }
        None => None,
    };
    // Misfit on the point residuals ordered by speed.
    let model_e = match &lsqf {
        Some(l) => l.model_e.clone(),
        None => ev.curve(staged.alpha, staged.v_c0, &data.v_in),
    };
    let mut order: Vec<usize> = (0..data.v_in.len()).collect();
    order.sort_by(|&a, &b| data.v_in[a].total_cmp(&data.v_in[b]));
    let res: Vec<f64> = order.iter().map(|&i| model_e[i] - data.e[i]).collect();
    let (chi2, dof) = match &lsqf {
        Some(l) => (l.chi2, l.dof),
        None => (staged.chi2, data.n_obs() - 2),
    };
    let mut misfit = assess(&res, chi2, dof, data.e_sd.is_some());
    if best.alpha >= run.alpha_max * 0.999 {
        misfit.flags.push(format!(
            "alpha is at its upper bound {}: the data want more damping than the bound allows",
            run.alpha_max
        ));
    }
    let table = match &ev {
        Evaluator::Table(t) => Some(TableInfo {
            settings: t.settings,
            build_impacts: t.build_impacts,
            check_impacts: t.check_impacts,
            error: t.error,
        }),
        Evaluator::Direct { .. } => None,
    };
    let mut warnings = Vec::new();
    {
        let b = bounds;
        let lv = staged.v_c0.ln();
        let tol = 1e-6;
        if staged.alpha <= b.alpha.0 + tol
            || staged.alpha >= b.alpha.1 - tol
            || lv <= b.ln_v_c0.0 + tol
            || lv >= b.ln_v_c0.1 - tol
        {
            warnings.push(format!(
                "the staged inversion ended on a parameter bound (alpha = {:.4}, v_c0 = {:.4e} m/s): \
                 its branch equations have no joint solution, a sign that the model cannot follow \
                 the curve's shape; do not use its result",
                staged.alpha, staged.v_c0
            ));
        }
        if !staged.converged {
            warnings.push("the staged inversion did not converge in 200 iterations".into());
        }
    }
    if let Some(v) = data.v_in.iter().copied().find(|v| (v / best.sticking_velocity - 1.0).abs() < 0.01) {
        warnings.push(format!(
            "the fitted sticking velocity {:.4e} m/s sits on the data point at {v:.4e} m/s: \
             chi-square has a kink there, so the Jacobian standard deviations are unreliable; \
             read the profiles and the posterior",
            best.sticking_velocity
        ));
    }
    if let (Some(t), Some(sd)) = (&table, &data.e_sd) {
        let min_sd = sd.iter().copied().fold(f64::INFINITY, f64::min);
        if t.error.max_abs_e > 0.1 * min_sd {
            warnings.push(format!(
                "master-table error {:.1e} exceeds a tenth of the smallest e_sd {min_sd}: use evaluator = \"direct\"",
                t.error.max_abs_e
            ));
        }
    }
    let identifiability = identifiability(known, &best, &derived, sd_ln)?;
    let report = FitReport {
        name: String::new(),
        data: DataSummary {
            source: data.source.clone(),
            n_points: data.v_in.len(),
            n_rebound: data.n_rebound(),
            n_stuck: data.v_in.len() - data.n_rebound(),
            v_stick: data.v_stick,
            has_e_sd: data.e_sd.is_some(),
            e_sd: data.e_sd.clone(),
            v_in: data.v_in.clone(),
            e: data.e.clone(),
        },
        known: *known,
        reduction: run.reduction,
        bounds,
        evaluator: EvaluatorInfo {
            kind: ev.kind().into(),
            table,
            fit_impacts: ev.impacts() - fallback0,
            curve_evaluations: curve_evals,
        },
        staged: Some(staged),
        staged_derived,
        lsq: lsqf,
        posterior,
        best,
        derived,
        identifiability,
        misfit,
        warnings,
        provenance: None,
    };
    Ok(FitOutcome { report, chain, evaluator: ev })
}

fn identifiability(known: &KnownProperties, best: &Best, d: &DerivedSet, sd_ln: f64) -> Result<Identifiability> {
    let pm = |x: Option<f64>| x.map_or(String::new(), |s| format!(" +- {s:.3e}"));
    let mut ridge = Vec::new();
    for f in [1.0, 0.1, 0.01, 0.001] {
        let mut k = *known;
        k.particle.youngs *= f;
        if let crate::contact::Partner::Wall { youngs, poisson } = k.partner {
            k.partner = crate::contact::Partner::Wall { youngs: youngs * f, poisson };
        }
        ridge.push((k.particle.youngs, k.surface_energy(best.v_c0)?));
    }
    let determined = vec![
        format!("alpha = {:.4}{}", best.alpha, pm(best.sd_alpha)),
        format!("v_c0 = {:.4e}{} m/s (undamped sticking velocity)", best.v_c0, pm(best.sd_v_c0)),
        format!(
            "gamma^(5/6) E^(-1/3) = {:.4e}{} J^(5/6) m^(-5/3) Pa^(-1/3) (E the effective modulus)",
            d.combination,
            pm(sd_ln.is_finite().then_some(d.combination * sd_ln))
        ),
    ];
    let not_determined = vec!["surface energy gamma and Young's modulus E separately".to_string()];
    let statement = format!(
        "The restitution curve determines alpha and the undamped sticking velocity v_c0, i.e. the \
         combination gamma^(5/6) E^(-1/3); it does NOT determine gamma and E separately: every pair \
         on the ridge gamma ∝ E^(2/5) reproduces the same e(v) exactly (model.md §5, §6). The surface \
         energy {:.4e} J/m^2 is the value for the modulus you chose (particle E = {:.4e} Pa), not a \
         measurement of gamma.",
        d.surface_energy, d.youngs
    );
    Ok(Identifiability { determined, not_determined, ridge, statement })
}

/// The run options of a study.
pub fn study_run(spec: &FitSpec) -> Result<(KnownProperties, FitRun)> {
    let (known, reduction) = spec.known()?;
    Ok((
        known,
        FitRun {
            methods: spec.methods()?,
            lsq: spec.lsq_settings()?,
            mcmc: spec.mcmc_settings(),
            alpha_max: spec.fit.alpha_max,
            evaluator: spec.fit.evaluator.clone(),
            reduction,
            resistances: spec.resistances()?,
        },
    ))
}

/// Read a study's data file (relative to `base_dir`), with the study's `v_stick` if given.
pub fn study_data(spec: &FitSpec, base_dir: &Path) -> Result<FitData> {
    let d = FitData::read(&base_dir.join(&spec.data))?;
    match (spec.fit.v_stick, spec.fit.v_stick_sd) {
        (None, None) => Ok(d),
        (Some(v), Some(sd)) => FitData::new(d.v_in, d.e, d.e_sd, Some(Measured { value: v, sd }), &d.source),
        _ => Err(Error::Input("fit.v_stick and fit.v_stick_sd must be given together".into())),
    }
}

/// What `jkrdem fit --data` reports: the rows, and the misfit flags and warnings that a
/// study-file fit reports too.
#[derive(Debug, Clone, PartialEq)]
pub struct QuickFit {
    /// `(name, value, sd)` for `alpha` \[-\], `v_c0` \[m/s\], `surface_energy`
    /// [J/m^2] at the chosen modulus, `combination` \[SI\], `sticking_velocity` \[m/s\],
    /// `reduced_chi2` and `misfit_flags` (their count; sd 0).
    pub rows: Vec<(String, f64, f64)>,
    /// Misfit flags (docs/fit.md), each a sentence.
    pub misfit: Vec<String>,
    /// Other warnings.
    pub warnings: Vec<String>,
    /// What the data determine (the damping, the combination) and what they do not
    /// (the surface energy and the modulus each), with the E-gamma ridge.
    pub identifiability: Identifiability,
}

impl QuickFit {
    /// The flags and warnings as the lines printed on stderr (`MISFIT: ...`, `WARNING: ...`),
    /// the same as a study-file fit's.
    pub fn notices(&self) -> Vec<String> {
        notices(&self.misfit, &self.warnings)
    }
}

/// `MISFIT: ...` and `WARNING: ...` lines of a fit.
pub fn notices(misfit: &[String], warnings: &[String]) -> Vec<String> {
    misfit.iter().map(|f| format!("MISFIT: {f}")).chain(warnings.iter().map(|w| format!("WARNING: {w}"))).collect()
}

/// The quick fit of `jkrdem fit --data`: staged inversion then least squares.
pub fn quick_fit(data: &FitData, known: &KnownProperties) -> Result<QuickFit> {
    Ok(quick_rows(&quick_outcome(data, known)?))
}

/// The fit of `jkrdem fit --data`: staged inversion then least squares, no profiles.
pub(crate) fn quick_outcome(data: &FitData, known: &KnownProperties) -> Result<FitOutcome> {
    let run = FitRun { lsq: LsqSettings { profiles: false, ..LsqSettings::default() }, ..FitRun::default() };
    fit_data(data, known, &run)
}

/// The rows, flags and warnings of a quick fit's outcome.
pub(crate) fn quick_rows(o: &FitOutcome) -> QuickFit {
    let r = &o.report;
    let b = &r.best;
    let d = &r.derived;
    let nan = f64::NAN;
    let rows = vec![
        ("alpha".into(), b.alpha, b.sd_alpha.unwrap_or(nan)),
        ("v_c0".into(), b.v_c0, b.sd_v_c0.unwrap_or(nan)),
        ("surface_energy".into(), d.surface_energy, d.surface_energy_sd),
        ("combination".into(), d.combination, d.combination_sd),
        ("sticking_velocity".into(), b.sticking_velocity, b.sd_sticking_velocity.unwrap_or(nan)),
        ("reduced_chi2".into(), r.misfit.reduced_chi2, 0.0),
        ("misfit_flags".into(), r.misfit.flags.len() as f64, 0.0),
    ];
    QuickFit {
        rows,
        misfit: r.misfit.flags.clone(),
        warnings: r.warnings.clone(),
        identifiability: r.identifiability.clone(),
    }
}
