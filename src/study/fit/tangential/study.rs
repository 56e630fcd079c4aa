//! The study kind `fit_oblique`: planned (study file, data file and every setting
//! checked, nothing run), run (the tangential fit), written (`fit.json`,
//! `posterior.csv`, `fit_curve.csv`, one chart per observable `fit_e_t.svg`,
//! `fit_rebound_angle.svg`, `fit_spin.svg`).

use super::analysis::{fit, TangentialFit, TangentialSettings};
use super::data::{ObliqueData, Observable};
use super::problem::{FixedLaw, FreeParam, Param, TangentialProblem};
use crate::error::{Error, InvalidParam, Result};
use crate::io::{table, OutputDir, Provenance};
use crate::numerics::mcmc::{self, Chain, McmcSettings};
use crate::observe::Observer;
use crate::report::chart::{Chart, Series, Style};
use crate::scene::impact::Integrator;
use crate::study::file::StudyFile;
use crate::study::fit::spec::{
    default_burn_in, default_method, default_samples, default_seed, default_starts, default_walkers,
};
use crate::study::interface::{RunOptions, Study, StudyOutcome};
use crate::study::sections::{impact_model, ContactSection, IntegratorSection, ParticleSection, PartnerSection};
use serde::{Deserialize, Serialize};
use serde_json::json;

/// The study file of `kind = "fit_oblique"`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct FitObliqueStudy {
    // The header keys, read by `StudyFile`; here so that `deny_unknown_fields` accepts them.
    #[allow(dead_code)]
    kind: String,
    #[allow(dead_code)]
    name: String,
    #[allow(dead_code)]
    output: Option<String>,
    data: String,
    particle: ParticleSection,
    partner: PartnerSection,
    contact: ContactSection,
    integrator: Option<IntegratorSection>,
    fit: TangentialOptions,
}

/// `[fit]` of a tangential fit: the normal fit's spellings where they mean the same.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TangentialOptions {
    /// `"lsq"` (least squares, covariance, profiles) or `"all"` (and the posterior;
    /// default).
    #[serde(default = "default_method")]
    pub method: String,
    /// Nelder-Mead starts (default 8).
    #[serde(default = "default_starts")]
    pub starts: usize,
    /// Seed of the starts and the sampler (default 1).
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// Posterior samples kept, all walkers together (default 10000).
    #[serde(default = "default_samples")]
    pub samples: usize,
    /// Ensemble walkers, even, >= 4 (default 32).
    #[serde(default = "default_walkers")]
    pub walkers: usize,
    /// Ensemble steps discarded (default 500).
    #[serde(default = "default_burn_in")]
    pub burn_in: usize,
    /// Whether to compute the profiles (default true).
    #[serde(default = "yes")]
    pub profiles: bool,
    /// The free parameters and their bounds `[lo, hi]`.
    pub free: FreeSection,
}

/// `[fit.free]`: which tangential parameters to fit, each with its bounds `[lo, hi]`
/// in its unit; the others stay at their `[contact.resistance]` values.
#[derive(Debug, Clone, Copy, PartialEq, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct FreeSection {
    /// Sliding friction `mu` \[-\].
    pub mu: Option<[f64; 2]>,
    /// Tangential damping coefficient `alpha_t` \[-\].
    pub tangential_damping: Option<[f64; 2]>,
    /// Rolling stiffness factor `c_R` \[-\].
    pub rolling_stiffness_factor: Option<[f64; 2]>,
    /// Critical rolling angle `theta_crit` \[rad\].
    pub theta_crit: Option<[f64; 2]>,
}

fn yes() -> bool {
    true
}

impl FreeSection {
    /// The checked free parameters, in the order of [`Param::ALL`].
    pub fn params(&self) -> Result<Vec<FreeParam>> {
        let given = [self.mu, self.tangential_damping, self.rolling_stiffness_factor, self.theta_crit];
        let free: Vec<FreeParam> = Param::ALL
            .iter()
            .zip(given)
            .filter_map(|(&p, b)| b.map(|[lo, hi]| FreeParam::new(p, lo, hi)))
            .collect::<Result<_, InvalidParam>>()?;
        if free.is_empty() {
            return Err(InvalidParam::new(
                "fit.free",
                "empty",
                "at least one of mu, tangential_damping, rolling_stiffness_factor, theta_crit = [lo, hi]",
            )
            .into());
        }
        Ok(free)
    }
}

/// A checked tangential fit.
struct FitObliquePlan {
    name: String,
    data: ObliqueData,
    law: FixedLaw,
    free: Vec<FreeParam>,
    integ: Integrator,
    settings: TangentialSettings,
    prov: Provenance,
}

/// Plan a `fit_oblique` study: the data file is read and every setting checked.
pub fn plan(file: &StudyFile, opts: &RunOptions) -> Result<Box<dyn Study>> {
    let s: FitObliqueStudy = file.parse()?;
    let normal = impact_model(&s.particle, &s.partner, &s.contact, "fit_oblique")?;
    let res = s.contact.resistance()?;
    let law = FixedLaw {
        particle: normal.particle,
        partner: normal.partner,
        surface_energy: normal.pair.surface_energy,
        alpha: normal.alpha,
        rule: normal.rule,
        resistance: res,
    };
    law.model(&res).map_err(|e| match e {
        Error::Param(p) => {
            let section = if p.field == "partner" { "partner" } else { "contact.resistance" };
            Error::Param(p.in_section(section))
        }
        other => other,
    })?;
    let free = s.fit.free.params()?;
    for f in &free {
        let name = f.param.name();
        let unused = match f.param {
            Param::RollingStiffnessFactor | Param::ThetaCrit if !res.rolling => {
                Some("contact.resistance.rolling = false")
            }
            Param::RollingStiffnessFactor if res.rolling_stiffness.is_some() => {
                Some("contact.resistance.rolling_stiffness (a constant spring) replaces the factor's spring")
            }
            Param::ThetaCrit if res.rolling_friction.is_some() => {
                Some("contact.resistance.rolling_friction replaces the theta_crit limit")
            }
            _ => None,
        };
        if let Some(why) = unused {
            return Err(InvalidParam::new(
                format!("fit.free.{name}"),
                "given",
                format!("absent: {why}, so it has no effect"),
            )
            .into());
        }
    }
    let integ = IntegratorSection::build(s.integrator.as_ref())?;
    let data_path = file.base_dir().join(&s.data);
    let data = ObliqueData::read(&data_path)?;
    super::analysis::check_counts(&data, free.len())?;
    let o = &s.fit;
    let sample = match o.method.as_str() {
        "lsq" => false,
        "all" => true,
        other => return Err(InvalidParam::new("fit.method", other, "lsq or all").into()),
    };
    if o.starts == 0 {
        return Err(InvalidParam::new("fit.starts", 0, ">= 1").into());
    }
    let m = McmcSettings {
        walkers: o.walkers,
        samples: o.samples,
        burn_in: o.burn_in,
        seed: o.seed,
        ..McmcSettings::default()
    };
    if sample {
        if m.walkers < 4 || !m.walkers.is_multiple_of(2) {
            return Err(InvalidParam::new("fit.walkers", m.walkers, "even and >= 4").into());
        }
        if m.samples == 0 {
            return Err(InvalidParam::new("fit.samples", 0, ">= 1").into());
        }
        let n = m.samples;
        opts.budget.check(
            "fit.samples",
            n,
            n as f64 * crate::study::budget::BYTES_PER_SAMPLE,
            "posterior samples kept",
        )?;
    }
    let settings = TangentialSettings {
        starts: o.starts,
        seed: o.seed,
        profiles: o.profiles,
        mcmc: sample.then_some(m),
        ..TangentialSettings::default()
    };
    let options = json!({
        "break_rule": law.rule.name(),
        "damping_alpha": law.alpha,
        "damping": "eta_N = alpha sqrt(m* (4/3) E a); tangential dashpot alpha_t (resistance.damping, default alpha)",
        "resistance": res,
        "integrator": integ,
        "fit": o,
        "scene": "oblique particle-wall impacts, no incident spin (docs/oblique.md, docs/fit.md)",
    });
    let mut prov = file.provenance(options, vec![o.seed])?;
    prov.read_file(&data_path)?;
    Ok(Box::new(FitObliquePlan { name: file.name.clone(), data, law, free, integ, settings, prov }))
}

impl Study for FitObliquePlan {
    fn work(&self) -> crate::study::work::Work {
        let n = self.settings.mcmc.as_ref().map_or(0, |m| m.samples);
        crate::study::work::Work {
            what: format!(
                "a fit of {} free parameter(s) to {} oblique data rows ({} starts{})",
                self.free.len(),
                self.data.angle.len(),
                self.settings.starts,
                if n > 0 { format!(", {n} posterior samples") } else { String::new() }
            ),
            memory: n as f64 * crate::study::budget::BYTES_PER_SAMPLE,
            ..Default::default()
        }
    }

    fn run(&self, out: &OutputDir, obs: &dyn Observer) -> Result<StudyOutcome> {
        obs.begin("tangential fit", 1);
        let t0 = std::time::Instant::now();
        let p = TangentialProblem::new(&self.data, self.law, self.free.clone(), self.integ);
        let (report, chain) = fit(&p, &self.settings)?;
        let fit_s = t0.elapsed().as_secs_f64();
        let curves = fitted_curves(&p, &report, chain.as_ref())?;
        obs.finish();
        let total_impacts = p.impacts_run();
        let wall = t0.elapsed().as_secs_f64();
        let timing = json!({"fit_impacts": report.impacts, "impacts_with_curves": total_impacts, "fit_wall_s": fit_s,
            "wall_s": wall, "impacts_per_s": total_impacts as f64 / wall});
        let mut files = vec![out.write_json(
            "fit.json",
            &json!({"name": self.name, "provenance": self.prov, "data": self.data, "fixed_law": self.law,
                    "fit": report, "timing": timing}),
        )?];
        files.extend(write_outputs(out, &self.prov, &self.name, &self.data, &report, chain.as_ref(), &curves)?);
        Ok(StudyOutcome {
            output: out.path().into(),
            files,
            summary: summary_text(&self.name, &self.data, &report, total_impacts, wall),
            warnings: crate::study::fit::report::notices(&report.flags, &[]),
        })
    }
}

/// The fitted curves on an angle grid per data speed: rows
/// `speed, angle, e_t, e_t_lo, e_t_hi, rebound_angle, .._lo, .._hi, spin, spin_lo, spin_hi`;
/// the 68% band from the posterior's 16/84% quantiles (of at most 200 samples), NaN
/// without a posterior.
fn fitted_curves(p: &TangentialProblem, r: &TangentialFit, chain: Option<&Chain>) -> Result<Vec<Vec<f64>>> {
    let amax = (p.data.angle.iter().copied().fold(0.0, f64::max) + 5.0).min(89.0);
    let n = 61;
    let mut rows = Vec::new();
    for v in p.data.speeds() {
        let grid: Vec<(f64, f64)> = (0..n).map(|k| (amax * k as f64 / (n - 1) as f64, v)).collect();
        let best = p.impacts(&r.best, &grid)?;
        let samples: Vec<Vec<crate::scene::oblique::ObliqueImpact>> = match chain {
            Some(c) => {
                let stride = (c.samples.len() / 200).max(1);
                c.samples.iter().step_by(stride).map(|t| p.impacts(t, &grid)).collect::<Result<_>>()?
            }
            None => Vec::new(),
        };
        for (k, &(a, _)) in grid.iter().enumerate() {
            let mut row = vec![v, a];
            for o in Observable::ALL {
                let mut col: Vec<f64> = samples.iter().map(|s| o.of(&s[k])).filter(|x| x.is_finite()).collect();
                col.sort_by(f64::total_cmp);
                row.extend([o.of(&best[k]), mcmc::quantile(&col, 0.16), mcmc::quantile(&col, 0.84)]);
            }
            rows.push(row);
        }
    }
    Ok(rows)
}

/// `posterior.csv`, `fit_curve.csv` and the charts.
fn write_outputs(
    out: &OutputDir,
    prov: &Provenance,
    name: &str,
    data: &ObliqueData,
    r: &TangentialFit,
    chain: Option<&Chain>,
    curves: &[Vec<f64>],
) -> Result<Vec<std::path::PathBuf>> {
    let mut files = Vec::new();
    if let Some(c) = chain {
        let mut head: Vec<&str> = r.free.iter().map(|f| f.param.name()).collect();
        head.extend(["log_posterior", "walker", "step"]);
        let rows: Vec<Vec<f64>> = (0..c.samples.len())
            .map(|i| {
                let mut row = c.samples[i].clone();
                row.extend([c.log_post[i], c.walker[i] as f64, c.step[i] as f64]);
                row
            })
            .collect();
        files.push(out.write("posterior.csv", table::render(Some(prov), &head, &rows).as_bytes())?);
    }
    let head = [
        "speed",
        "angle",
        "e_t",
        "e_t_lo",
        "e_t_hi",
        "rebound_angle",
        "rebound_angle_lo",
        "rebound_angle_hi",
        "spin",
        "spin_lo",
        "spin_hi",
    ];
    let mut csv = prov.csv_comment();
    csv.push_str(&format!(
        "# fitted curves of '{name}' (speed m/s, angle deg, e_t -, rebound_angle deg, spin rad/s); _lo/_hi: 68% band, {}; an empty cell: undefined there (e_t at normal incidence, where the tangential speed is 0)\n",
        if chain.is_some() { "posterior 16/84% quantiles" } else { "not sampled (empty)" }
    ));
    csv.push_str(&table::render_with_gaps(None, &head, curves));
    files.push(out.write("fit_curve.csv", csv.as_bytes())?);
    for s in &data.series {
        let o = s.observable;
        let k = Observable::ALL.iter().position(|&x| x == o).unwrap_or(0);
        let mut series = Vec::new();
        for v in data.speeds() {
            let rows: Vec<usize> = s.measured().filter(|&i| data.speed[i] == v).collect();
            let pts: Vec<(f64, f64)> = rows.iter().map(|&i| (data.angle[i], s.value[i])).collect();
            let label = format!("data at {v} m/s");
            series.push(match &s.sd {
                Some(sd) => Series::new(format!("{label} (bars: 1 sd)"), pts, Style::ErrorBars)
                    .with_errors(rows.iter().map(|&i| sd[i]).collect()),
                None => Series::new(label, pts, Style::Points),
            });
            let c: Vec<&Vec<f64>> = curves.iter().filter(|c| c[0] == v).collect();
            let col = 2 + 3 * k;
            series.push(Series::new(
                format!("fit at {v} m/s"),
                c.iter().filter(|c| c[col].is_finite()).map(|c| (c[1], c[col])).collect(),
                Style::Line,
            ));
            if chain.is_some() {
                series.push(Series::band(
                    "68% posterior band",
                    c.iter().filter(|c| c[col + 1].is_finite()).map(|c| (c[1], c[col + 1], c[col + 2])).collect(),
                ));
            }
        }
        let chart = Chart {
            title: format!("{name}: {} against impact angle", o.column()),
            x_label: "impact angle [deg from the normal]".into(),
            y_label: format!("{} [{}]", o.column(), o.unit()),
            log_x: false,
            log_y: false,
            series,
        };
        files.push(out.write(&format!("fit_{}.svg", o.column()), chart.to_svg(Some(prov))?.as_bytes())?);
    }
    Ok(files)
}

/// The short stdout summary.
fn summary_text(name: &str, data: &ObliqueData, r: &TangentialFit, impacts: u64, wall: f64) -> String {
    let cols: Vec<&str> = data.series.iter().map(|s| s.observable.column()).collect();
    let mut s = format!(
        "fit_oblique '{name}': {} values ({}) at {} angles from {}\n",
        data.n_obs(),
        cols.join(", "),
        data.angle.len(),
        data.source
    );
    for e in &r.parameters {
        let interval = e.interval_95.map_or(String::new(), |(a, b)| format!(", 95% [{a:.4e}, {b:.4e}]"));
        s.push_str(&format!(
            "  {} = {:.5e} +- {:.2e} [{}]{interval}: {}\n",
            e.name,
            e.value,
            e.sd,
            e.unit,
            if e.identified { "determined" } else { "NOT determined by these data" }
        ));
    }
    s.push_str(&format!(
        "  chi2 = {:.3}, dof = {}, reduced chi2 = {:.3}; gross sliding above {:.1} deg ({} rows), micro-slip {} rows\n",
        r.misfit.chi2,
        r.misfit.dof,
        r.misfit.reduced_chi2,
        r.identifiability.gross_sliding_above_deg,
        r.identifiability.rows_sliding,
        r.identifiability.rows_micro_slip
    ));
    s.push_str(&format!("  {impacts} oblique impacts in {wall:.2} s ({:.3e} impacts/s)\n", impacts as f64 / wall));
    if r.flags.is_empty() {
        s.push_str("  flags: none\n");
    }
    for f in &r.flags {
        s.push_str(&format!("  FLAG: {f}\n"));
    }
    s
}
