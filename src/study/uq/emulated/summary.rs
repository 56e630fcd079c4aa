//! The results of an emulated study: each observable's emulator pushed through the pool.
//!
//! With `f` the latent (noise-free) observable and `s_w^2` the seed variance of one run,
//! a run at a pool point `x` is `y = f(x) + e`, `e ~ N(0, s_w^2)`. Over the pool:
//!
//! * `s_w^2` is the pooled within-sample variance of the runs, on `nu = n (R - 1)` degrees
//!   of freedom (`n` samples of `R` replicas), its 95% interval `nu s_w^2 / chi2_nu` at
//!   the 0.975 and 0.025 quantiles;
//! * every other statistic comes from `draws` joint posterior draws of `f` at
//!   `draw_points` pool points ([`Emulator::draws`]), each paired with a draw
//!   `nu s_w^2 / chi2_nu` of the seed variance: for draw `k`, the mean of `f_k`, its sd
//!   over the points (the parameter sd `s_p`), `sqrt(s_p^2 + s_w^2)` (the sd of one run),
//!   the share `s_p^2 / (s_p^2 + s_w^2)`, and the quantiles of one run (8 noise draws per
//!   point). The point estimate is the median over the draws, the 95% interval their 2.5
//!   and 97.5 percentiles: the emulator's uncertainty, the seed noise in its training
//!   means, and the subsample of the pool are all in them; the emulator's bias where it
//!   fits poorly is not (see the leave-one-out figures).

use super::{fit, training, training_rows, Round};
use crate::error::Result;
use crate::io::{OutputDir, Provenance};
use crate::numerics::emulator::{sobol_from_emulator, Emulator, Heteroscedasticity, Loo, NoiseModel};
use crate::numerics::hash::derive;
use crate::numerics::stats::{mean, quantile_sorted, sd};
use crate::observe::Observer;
use crate::report::bars::histogram_svg;
use crate::report::chart::{Chart, Series, Style};
use crate::study::store::Row;
use crate::study::uq::emulator_spec::EmulatorSettings;
use crate::study::uq::report::{bookkeeping, resolvable_bed_record};
use crate::study::uq::run::Plan;
use rand::SeedableRng;
use rand_distr::{ChiSquared, Distribution, StandardNormal};
use serde::Serialize;
use serde_json::{json, Value};
use statrs::distribution::{ChiSquared as ChiSquaredCdf, ContinuousCDF};
use std::path::PathBuf;

/// Noise draws per pool point behind the quantiles of one run.
const NOISE_PER_POINT: usize = 8;

/// A statistic with its 95% interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Estimate {
    /// Point estimate.
    pub value: f64,
    /// 95% interval.
    pub ci95: [f64; 2],
}

/// A quantile of one run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Quantile {
    /// Probability.
    pub p: f64,
    /// The quantile and its interval.
    #[serde(flatten)]
    pub estimate: Estimate,
}

/// How many direct Monte Carlo runs would give the emulated mean's interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Saved {
    /// Runs the emulated study made.
    pub runs: usize,
    /// Runs a direct Monte Carlo (same replicas) needs for a 95% interval of the mean as
    /// narrow: `R ceil(1.96^2 (s_p^2 + s_w^2 / R) / h^2)`, `h` the emulated half-width.
    pub direct_runs: f64,
    /// `direct_runs - runs` (negative where the emulator saved nothing).
    pub saved: f64,
}

/// The emulated statistics of one observable.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EmulatedStats {
    /// Mean over the distribution.
    pub mean: Estimate,
    /// Spread of the latent mean over the parameters.
    pub parameter_sd: Estimate,
    /// Seed-to-seed sd of one run (pooled, chi-square interval).
    pub seed_sd: Estimate,
    /// Sd of one run over the distribution and the seeds.
    pub sd: Estimate,
    /// Parameter share of the variance of one run.
    pub parameter_fraction: Estimate,
    /// Quantiles of one run.
    pub quantiles: Vec<Quantile>,
    /// Plug-in mean of the predictive means over the whole pool.
    pub pool_mean: f64,
    /// Pool points outside the training box (extrapolations).
    pub extrapolated: usize,
    /// Leave-one-out validation.
    pub loo: Loo,
    /// The largest `Q^2` the seed noise allows: `1 - mean(noise variance) / var(replica
    /// means)` (the share of the replica means' variance that is not noise).
    pub loo_q2_ceiling: f64,
    /// Bartlett's test of equal seed variances.
    pub heteroscedasticity: Option<Heteroscedasticity>,
    /// How the nuggets were set: pooled, or a fitted noise model where the test rejects
    /// equal variances.
    pub noise_model: NoiseModel,
    /// Fitted length scales (standardised units) per parameter.
    pub length_scales: Vec<f64>,
    /// Log-scaled parameters.
    pub log_scaled: Vec<bool>,
    /// Runs made against a direct Monte Carlo.
    pub packings_saved: Saved,
    /// Sobol' indices of the emulated mean (`factor -> index`), or why there are none.
    pub sobol: Value,
    /// The smallest bed that resolves the parameter effect (packing scenes).
    pub resolvable_bed: Option<Value>,
}

/// One observable's emulator and statistics, or why it could not be fitted.
pub type Fitted = std::result::Result<(Emulator, EmulatedStats), String>;

/// Every observable's emulator and statistics, or why it could not be fitted.
pub struct Emulated {
    /// Per observable (in scene order).
    pub observables: Vec<(String, Fitted)>,
    /// Runs made (the store's, those left out included).
    pub runs: usize,
    /// The rows the emulators trained on ([`super::training_rows`]).
    pub train: Vec<Row>,
    /// Samples left out of them for an unsettled replica.
    pub dropped: Vec<usize>,
}

/// Statistics of one run over a set of points: latent values `f`, seed variance `w2`,
/// [`NOISE_PER_POINT`] standard normal draws per point in `z`.
struct OneRun {
    mean: f64,
    /// The sd of `f` over the points.
    sp: f64,
    /// Quantiles of `f + sqrt(w2) z` at the report's probabilities.
    quantiles: Vec<f64>,
}

impl OneRun {
    fn of(f: &[f64], w2: f64, z: &[f64], probs: &[f64]) -> OneRun {
        let w = w2.sqrt();
        let mut one: Vec<f64> = z.iter().enumerate().map(|(i, z)| f[i / NOISE_PER_POINT] + w * z).collect();
        one.sort_by(f64::total_cmp);
        OneRun { mean: mean(f), sp: sd(f), quantiles: probs.iter().map(|&p| quantile_sorted(&one, p)).collect() }
    }
}

fn normals(rng: &mut impl rand::Rng, k: usize) -> Vec<f64> {
    (0..k).map(|_| StandardNormal.sample(rng)).collect()
}

fn percentiles(mut v: Vec<f64>) -> Estimate {
    v.sort_by(f64::total_cmp);
    Estimate { value: quantile_sorted(&v, 0.5), ci95: [quantile_sorted(&v, 0.025), quantile_sorted(&v, 0.975)] }
}

/// The statistics of observable `o` (see the module documentation).
fn stats_of(
    plan: &Plan,
    set: &EmulatorSettings,
    rows: &[Row],
    runs: usize,
    pool: &[Vec<f64>],
    o: usize,
) -> Result<(Emulator, EmulatedStats)> {
    let em = fit(plan, set, rows, o)?;
    let r = plan.replicas;
    let (_, y, nv) = training(rows, r, o);
    let n = nv.len();
    let nu = (n * (r - 1)) as f64;
    // The seed variance of one run over the pool: the pooled one, or with a fitted noise
    // model (heteroscedastic seed noise) its mean over the pool, where the design's runs
    // may sit where the noise is larger or smaller than over the distribution.
    let sw2 = em.seed_variance(pool).map_or(mean(&nv) * r as f64, |v| mean(&v));
    let bad = |e: String| crate::error::Error::Analysis(format!("chi-square({nu}): {e}"));
    let chi = ChiSquared::new(nu).map_err(|e| bad(e.to_string()))?;
    let cdf = ChiSquaredCdf::new(nu).map_err(|e| bad(e.to_string()))?;
    let seed_sd = Estimate {
        value: sw2.sqrt(),
        ci95: [(nu * sw2 / cdf.inverse_cdf(0.975)).sqrt(), (nu * sw2 / cdf.inverse_cdf(0.025)).sqrt()],
    };
    let big_m = pool.len();
    let m = set.draw_points.min(big_m);
    let sub: Vec<usize> = (0..m).map(|i| i * big_m / m).collect();
    let pts: Vec<Vec<f64>> = sub.iter().map(|&i| pool[i].clone()).collect();
    let seed = derive(plan.design.seed, &[0xe3a1, o as u64]);
    let draws = em.draws(&pts, set.draws, seed)?;
    let (pm, _) = em.predict(pool);
    let pm_sub: Vec<f64> = sub.iter().map(|&i| pm[i]).collect();
    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(derive(seed, &[1]));
    let probs = &plan.report.quantiles;
    // The plug-in statistics of the whole pool, corrected draw by draw by the draw's
    // deviation from the plug-in on the subsample (same noise draws: the deviation is the
    // emulator's and the seed variance's uncertainty, not the subsample's).
    let full = OneRun::of(&pm, sw2, &normals(&mut rng, big_m * NOISE_PER_POINT), probs);
    let (mut means, mut sps, mut sds, mut shares) = (vec![], vec![], vec![], vec![]);
    let mut qs: Vec<Vec<f64>> = vec![vec![]; probs.len()];
    for f in &draws {
        let w2 = nu * sw2 / chi.sample(&mut rng);
        let z = normals(&mut rng, m * NOISE_PER_POINT);
        let (dk, d0) = (OneRun::of(f, w2, &z, probs), OneRun::of(&pm_sub, sw2, &z, probs));
        let sp = (full.sp + dk.sp - d0.sp).max(0.0);
        // The pool is itself a sample of the distribution: its mean's sampling error.
        means.push(full.mean + dk.mean - d0.mean + sp / (big_m as f64).sqrt() * normals(&mut rng, 1)[0]);
        sps.push(sp);
        sds.push((sp * sp + w2).sqrt());
        shares.push(if sp * sp + w2 > 0.0 { sp * sp / (sp * sp + w2) } else { 0.0 });
        for (j, q) in qs.iter_mut().enumerate() {
            q.push(full.quantiles[j] + dk.quantiles[j] - d0.quantiles[j]);
        }
    }
    let mean_e = percentiles(means);
    let sp_e = percentiles(sps);
    let h = 0.5 * (mean_e.ci95[1] - mean_e.ci95[0]);
    let direct = if h > 0.0 {
        r as f64 * (1.96f64.powi(2) * (sp_e.value.powi(2) + sw2 / r as f64) / (h * h)).ceil()
    } else {
        f64::INFINITY
    };
    let sobol = if plan.dist.posterior.is_none() && plan.dist.cholesky.is_none() {
        let s = sobol_from_emulator(
            &em,
            |u| plan.dist.transform(u),
            plan.dist.factors(),
            set.sobol_samples,
            derive(seed, &[2]),
            plan.report.bootstrap,
        )?;
        let map: serde_json::Map<String, Value> = plan
            .dist
            .factor_names()
            .into_iter()
            .zip(s)
            .map(|(k, i)| (k, serde_json::to_value(i).unwrap_or(Value::Null)))
            .collect();
        json!({"method": "Saltelli 2010 / Jansen 1999 on the emulator's predictive mean; intervals: Monte Carlo error only", "indices": map})
    } else {
        json!({"method": null, "reason": "not computed: the parameters come from a posterior or are correlated (Sobol' indices need independent factors)"})
    };
    let name = &plan.scene.observable_names()[o];
    let resolvable_bed = plan.scene.packing_config().filter(|_| !bookkeeping(name)).map(|p| {
        let count = p.deposition.count as f64;
        resolvable_bed_record(count, seed_sd.value, sp_e.value, sp_e.ci95, sp_e.value >= seed_sd.value)
    });
    let stats = EmulatedStats {
        mean: mean_e,
        parameter_sd: sp_e,
        seed_sd,
        sd: percentiles(sds),
        parameter_fraction: percentiles(shares),
        quantiles: probs.iter().zip(qs).map(|(&p, v)| Quantile { p, estimate: percentiles(v) }).collect(),
        pool_mean: mean(&pm),
        extrapolated: em.count_outside(pool),
        loo: em.loo().clone(),
        loo_q2_ceiling: 1.0 - mean(&nv) / sd(&y).powi(2),
        heteroscedasticity: em.heteroscedasticity().copied(),
        noise_model: em.noise_model().clone(),
        length_scales: em.length_scales().to_vec(),
        log_scaled: em.log_scaled().to_vec(),
        packings_saved: Saved { runs, direct_runs: direct, saved: direct - runs as f64 },
        sobol,
        resolvable_bed,
    };
    Ok((em, stats))
}

/// Fit and push through the pool every observable (in parallel), reporting each to `obs`.
pub fn emulate(
    plan: &Plan,
    set: &EmulatorSettings,
    rows: &[Row],
    pool: &[Vec<f64>],
    obs: &dyn Observer,
) -> Result<Emulated> {
    use rayon::prelude::*;
    let names = plan.scene.observable_names();
    let (train, dropped) = training_rows(plan, set, rows);
    obs.begin("emulators (fit, draws, Sobol' indices)", names.len() as u64);
    let observables = names
        .par_iter()
        .enumerate()
        .map(|(o, name)| {
            let r = if bookkeeping(name) {
                Err("not emulated: a bookkeeping observable (each run's value is in samples.csv)".to_string())
            } else {
                stats_of(plan, set, &train, rows.len(), pool, o).map_err(|e| e.to_string())
            };
            obs.advance(1);
            (name.clone(), r)
        })
        .collect();
    obs.finish();
    Ok(Emulated { observables, runs: rows.len(), train, dropped })
}

impl Emulated {
    fn primary<'a>(&'a self, plan: &Plan) -> &'a (String, Fitted) {
        &self.observables[plan.report.primary]
    }

    /// One line on the primary observable.
    pub fn headline(&self, plan: &Plan) -> String {
        match self.primary(plan) {
            (name, Ok((_, s))) => format!(
                "{name}: mean {:.6e} [{:.6e}, {:.6e}], sd {:.4e}, parameter sd {:.3e} [{:.3e}, {:.3e}], seed sd {:.3e}, parameter share {:.3} [{:.3}, {:.3}] (emulated over the pool)",
                s.mean.value, s.mean.ci95[0], s.mean.ci95[1], s.sd.value, s.parameter_sd.value, s.parameter_sd.ci95[0],
                s.parameter_sd.ci95[1], s.seed_sd.value, s.parameter_fraction.value, s.parameter_fraction.ci95[0],
                s.parameter_fraction.ci95[1]
            ),
            (name, Err(e)) => format!("{name}: no emulator ({e})"),
        }
    }

    /// What the user must see: a failed primary fit, extrapolations, a poor
    /// out-of-sample fit, unequal seed noise, a bed too small to resolve the effect.
    pub fn warnings(&self, plan: &Plan, rows: &[Row]) -> Vec<String> {
        let mut w = vec![];
        if self.dropped.is_empty() {
            w.extend(crate::study::uq::report::unsettled_warning(plan, rows));
        } else {
            w.push(format!(
                "{} of the samples run (sample {}) have a replica that did not settle by run.max_time: they are left out of the emulators (emulator.unsettled = \"drop\"), whose predictions near them come from settled neighbours (summary.json, unsettled_samples_dropped)",
                self.dropped.len(),
                crate::study::uq::report::listed(&self.dropped)
            ));
        }
        let (name, r) = self.primary(plan);
        match r {
            Err(e) => w.push(format!("the emulator of {name} failed: {e}; no emulated statistics for it")),
            Ok((_, s)) => {
                // Seed noise alone caps Q^2 (at `loo_q2_ceiling`): a low Q^2 under a low
                // ceiling is a weak effect, not a poor fit; residuals beyond their predicted
                // spread, or no better than the mean, are.
                if s.loo.coverage95 < 0.8 || s.loo.q2 < 0.0 {
                    w.push(format!(
                        "the emulator of {name} predicts poorly out of sample (leave-one-out Q^2 {:.3} of at most {:.3} under the seed noise, 95% coverage {:.2}): its statistics are doubtful; raise emulator.sequential",
                        s.loo.q2, s.loo_q2_ceiling, s.loo.coverage95
                    ));
                }
                if let Some(h) = s.heteroscedasticity.filter(|h| h.heteroscedastic) {
                    let what = if s.noise_model.kind == "fitted" {
                        format!(
                            "the emulator's nugget follows a fitted noise model ({:.2e} to {:.2e}); the seed sd reported is the model's mean over the pool",
                            s.noise_model.range[0], s.noise_model.range[1]
                        )
                    } else {
                        format!("the pooled nugget misstates it at some points ({})", s.noise_model.note)
                    };
                    w.push(format!(
                        "the seed noise of {name} differs between samples more than sampling explains (Bartlett p = {:.2e}, largest/smallest variance {:.1}): {what}",
                        h.p_value, h.ratio
                    ));
                }
                if let Some(b) = s.resolvable_bed.as_ref().filter(|b| b["resolved"] == json!(false)) {
                    w.push(format!(
                        "the bed is too small to resolve the parameter effect on {name}: seed sd {:.3e} above the parameter sd {:.3e} at {:.0} spheres; a bed of about {:.0} spheres would resolve it (at least {:.0}; summary.json, resolvable_bed)",
                        s.seed_sd.value, s.parameter_sd.value, b["count"].as_f64().unwrap_or(f64::NAN), b["count_needed"].as_f64().unwrap_or(f64::INFINITY), b["count_needed_at_least"].as_f64().unwrap_or(f64::INFINITY)
                    ));
                }
            }
        }
        for (name, r) in &self.observables {
            if let Some((_, s)) = r.as_ref().ok().filter(|(_, s)| s.extrapolated > 0) {
                w.push(format!(
                    "{} pool points lie outside the training box of {name}: its predictions there are extrapolations (predictions.csv, outside_{name})",
                    s.extrapolated
                ));
            }
        }
        w
    }
}

/// Write `summary.json`, `predictions.csv`, `histogram_<primary>.svg` and
/// `emulator_loo.svg`.
#[allow(clippy::too_many_arguments)]
pub fn write(
    plan: &Plan,
    set: &EmulatorSettings,
    res: &Emulated,
    rows: &[Row],
    pool: &[Vec<f64>],
    chosen: &[usize],
    rounds: &[Round],
    out: &OutputDir,
    prov: &Provenance,
) -> Result<Vec<PathBuf>> {
    let mut obs = serde_json::Map::new();
    for (name, r) in &res.observables {
        let v = match r {
            Ok((_, s)) => serde_json::to_value(s).unwrap_or(Value::Null),
            Err(e) => json!({"error": e}),
        };
        obs.insert(name.clone(), v);
    }
    let summary = json!({
        "provenance": prov,
        "scene": plan.scene.kind(),
        "reduction_and_scene": plan.fingerprint,
        "design": {"kind": plan.design.kind.name(), "pool": pool.len(), "replicas": plan.replicas,
                   "seed": plan.design.seed, "factors": plan.dist.factor_names()},
        "emulator": set,
        "samples_run": chosen,
        "runs": res.runs,
        "particle_steps": plan.scene.observable_names().iter().position(|o| o == "particle_steps")
            .map(|k| rows.iter().map(|r| r.observables[k]).sum::<f64>()),
        "unsettled_runs": plan.scene.observable_names().iter().position(|o| o == "settled")
            .map(|k| rows.iter().filter(|r| r.observables[k] == 0.0).count()),
        "unsettled_samples_dropped": res.dropped,
        "rounds": rounds,
        "parameters": plan.parameter_names(),
        "observables": obs,
    });
    let mut files = vec![out.write_json("summary.json", &summary)?];
    // predictions.csv: every pool point, each fitted observable's mean, sd, outside flag.
    let fitted: Vec<(&String, &Emulator)> =
        res.observables.iter().filter_map(|(n, r)| r.as_ref().ok().map(|(e, _)| (n, e))).collect();
    let preds: Vec<(Vec<f64>, Vec<f64>)> = fitted.iter().map(|(_, e)| e.predict(pool)).collect();
    let ran: std::collections::HashSet<usize> = chosen.iter().copied().collect();
    let mut text = prov.csv_comment();
    let mut head = vec!["sample".to_string(), "ran".into()];
    head.extend(plan.parameter_names().iter().cloned());
    for (n, _) in &fitted {
        head.extend([format!("{n}_mean"), format!("{n}_sd"), format!("outside_{n}")]);
    }
    text.push_str(&head.join(","));
    text.push('\n');
    for (s, x) in pool.iter().enumerate() {
        let mut line = vec![s.to_string(), ran.contains(&s).to_string()];
        line.extend(x.iter().map(|v| format!("{v:e}")));
        for ((_, e), (m, v)) in fitted.iter().zip(&preds) {
            line.extend([format!("{:e}", m[s]), format!("{:e}", v[s].sqrt()), e.outside(x).to_string()]);
        }
        text.push_str(&line.join(","));
        text.push('\n');
    }
    files.push(out.write("predictions.csv", text.as_bytes())?);
    let p = plan.report.primary;
    let (name, unit) = (&plan.scene.observable_names()[p], &plan.scene.observable_units()[p]);
    if let Ok((em, s)) = &res.observables[p].1 {
        // One run over the pool: predictive mean + (latent variance + seed variance) noise.
        let (m, v) = &preds[fitted.iter().position(|(n, _)| *n == name).unwrap_or(0)];
        let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(derive(plan.design.seed, &[0x415]));
        let w2 = s.seed_sd.value.powi(2);
        let one: Vec<f64> = m
            .iter()
            .zip(v)
            .flat_map(|(a, b)| (0..NOISE_PER_POINT).map(move |_| (*a, (b + w2).sqrt())))
            .map(|(a, sdv)| {
                a + sdv * {
                    let z: f64 = StandardNormal.sample(&mut rng);
                    z
                }
            })
            .collect();
        let (e, c) = crate::study::uq::report::histogram(&one, plan.report.bins);
        let t = format!("{name}: one run over the pool of {} (emulated from {} runs)", pool.len(), res.runs);
        let svg = histogram_svg(&t, &format!("{name} [{unit}]"), "fraction [-]", &e, &c, Some(prov))?;
        files.push(out.write(&format!("histogram_{name}.svg"), svg.as_bytes())?);
        let (_, y, _) = training(&res.train, plan.replicas, p);
        let loo = em.loo();
        let pts: Vec<(f64, f64)> = y.iter().zip(&loo.residuals).map(|(a, r)| (*a, a - r)).collect();
        let err: Vec<f64> = loo
            .residuals
            .iter()
            .zip(&loo.standardised)
            .map(|(r, z)| if *z != 0.0 { 1.96 * (r / z).abs() } else { 0.0 })
            .collect();
        let lo = y.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = y.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let chart = Chart {
            title: format!(
                "Leave-one-out check of the {name} emulator: Q^2 {:.3}, 95% coverage {:.2}",
                loo.q2, loo.coverage95
            ),
            x_label: format!("replica mean run [{unit}]"),
            y_label: format!("predicted without it [{unit}]"),
            log_x: false,
            log_y: false,
            series: vec![
                Series::new("prediction +- 1.96 sd (seed noise included)", pts, Style::ErrorBars).with_errors(err),
                Series::new("y = x", vec![(lo, lo), (hi, hi)], Style::Dashed),
            ],
        };
        files.push(out.write("emulator_loo.svg", chart.to_svg(Some(prov))?.as_bytes())?);
    }
    Ok(files)
}
