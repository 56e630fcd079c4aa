//! Results of a complete study: the JSON summary (statistics, variance split,
//! convergence, sensitivity) and the charts (histograms, convergence, tornado).

use super::run::Plan;
use crate::error::Result;
use crate::io::{OutputDir, Provenance};
use crate::numerics::sobol::{sobol_indices, SobolIndex};
use crate::numerics::stats::{self, observable_stats};
use crate::report::bars::{histogram_svg, tornado_svg, Bar};
use crate::report::chart::{Chart, Series, Style};
use crate::study::store::Row;
use serde_json::{json, Value};
use std::path::PathBuf;

/// Ranks `1..n` of `x` (ties get the mean rank).
fn ranks(x: &[f64]) -> Vec<f64> {
    let mut idx: Vec<usize> = (0..x.len()).collect();
    idx.sort_by(|&a, &b| x[a].total_cmp(&x[b]));
    let mut r = vec![0.0; x.len()];
    let mut i = 0;
    while i < idx.len() {
        let mut j = i;
        while j + 1 < idx.len() && x[idx[j + 1]] == x[idx[i]] {
            j += 1;
        }
        for &k in &idx[i..=j] {
            r[k] = (i + j) as f64 / 2.0 + 1.0;
        }
        i = j + 1;
    }
    r
}

/// Spearman rank correlation: the Pearson correlation of the ranks (0 if either is constant).
pub fn spearman(x: &[f64], y: &[f64]) -> f64 {
    let (rx, ry) = (ranks(x), ranks(y));
    let (mx, my) = (stats::mean(&rx), stats::mean(&ry));
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in rx.iter().zip(&ry) {
        sxy += (a - mx) * (b - my);
        sxx += (a - mx) * (a - mx);
        syy += (b - my) * (b - my);
    }
    if sxx == 0.0 || syy == 0.0 {
        0.0
    } else {
        sxy / (sxx * syy).sqrt()
    }
}

/// Sensitivity of one observable: Sobol' indices per factor (sobol design) or Spearman
/// rank correlations of each sampled parameter with the replica-mean observable.
pub enum Sensitivity {
    /// `(factor, indices)`, and the point estimates' convergence `(n, [(S_i, ST_i)])`.
    Sobol(Vec<(String, SobolIndex)>, Vec<(usize, Vec<(f64, f64)>)>),
    /// `(parameter, rank correlation)`.
    RankCorrelation(Vec<(String, f64)>),
}

/// The sensitivity of observable `o`.
pub fn sensitivity(plan: &Plan, rows: &[Row], o: usize) -> Sensitivity {
    if let Some((fa, fb, fab)) = plan.saltelli_outputs(rows, o) {
        let seed = crate::numerics::hash::derive(plan.design.seed, &[0xb007, o as u64]);
        let idx = sobol_indices(&fa, &fb, &fab, plan.report.bootstrap, seed);
        let conv = crate::numerics::sobol::convergence(&fa, &fb, &fab);
        return Sensitivity::Sobol(plan.dist.factor_names().into_iter().zip(idx).collect(), conv);
    }
    let r = plan.replicas;
    let n = rows.len() / r;
    let y: Vec<f64> =
        (0..n).map(|s| rows[s * r..(s + 1) * r].iter().map(|x| x.observables[o]).sum::<f64>() / r as f64).collect();
    let rc = plan
        .parameter_names()
        .iter()
        .enumerate()
        .map(|(k, name)| {
            let x: Vec<f64> = (0..n).map(|s| rows[s * r].params[k]).collect();
            (name.clone(), spearman(&x, &y))
        })
        .collect();
    Sensitivity::RankCorrelation(rc)
}

/// Where and why an adaptive stop ended a study.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct StopRecord {
    /// The rule.
    pub rule: super::stop::StopRule,
    /// What ended it.
    #[serde(flatten)]
    pub reason: super::stop::StopReason,
    /// Samples used.
    pub samples: usize,
    /// Particle-steps the used runs spent (0 for scenes that do not count them).
    pub particle_steps: f64,
}

/// The smallest bed that resolves the parameter effect on observable `o`, from the
/// measured split: the seed-to-seed sd falls as `N^(-1/2)` with the bed's sphere count
/// (docs/performance.md, "Beds big enough"), so the seed sd equals the
/// parameter sd at `N* = N (s_w / s_p)^2`. `s_p` at the upper end of its 95% interval
/// gives the smallest bed that could: `N*` is then "at least". `None` unless the scene
/// is a packing and the study has replicas.
pub fn resolvable_bed(plan: &Plan, rows: &[Row], o: usize) -> Option<Value> {
    let n = plan.scene.packing_config()?.deposition.count as f64;
    let iv = crate::numerics::stats::split_intervals(&plan.groups(rows, o))?;
    let resolved = iv.parameter_fraction_ci95[0] > 0.0;
    Some(resolvable_bed_record(n, iv.seed_sd, iv.parameter_sd, iv.parameter_sd_ci95, resolved))
}

/// The `resolvable_bed` record of a bed of `count` spheres with seed sd `seed_sd` and
/// parameter sd `parameter_sd` (95% interval `parameter_sd_ci95`): `N* = N (s_w /
/// s_p)^2` at the estimate (`count_needed`, null where `s_p` is 0) and at the upper end
/// of the interval (`count_needed_at_least`); `resolved` as the caller judges it.
pub fn resolvable_bed_record(
    count: f64,
    seed_sd: f64,
    parameter_sd: f64,
    parameter_sd_ci95: [f64; 2],
    resolved: bool,
) -> Value {
    let need = |sp: f64| if sp > 0.0 { (count * (seed_sd / sp).powi(2)).ceil() } else { f64::INFINITY };
    json!({
        "rule": "N* = N (s_w / s_p)^2: the bed at which the seed sd (falling as N^-1/2) equals the parameter sd; measured slopes -0.53 (Z) and -0.41 (slab packing fraction), standard error 0.12, for beds of 500-10000 spheres widened at a fixed height (docs/performance.md, Beds big enough)",
        "count": count,
        "seed_sd": seed_sd,
        "parameter_sd": parameter_sd,
        "parameter_sd_ci95": parameter_sd_ci95,
        "resolved": resolved,
        "count_needed": if parameter_sd > 0.0 { json!(need(parameter_sd)) } else { Value::Null },
        "count_needed_at_least": json!(need(parameter_sd_ci95[1])),
    })
}

/// Whether observable `name` is bookkeeping (`settled`, `particle_steps`), not a
/// property of the bed: no resolvable bed, no emulator.
pub fn bookkeeping(name: &str) -> bool {
    matches!(name, "settled" | "particle_steps")
}

/// A warning when some runs of a scene with a `settled` observable did not settle
/// (they reached `run.max_time`): their structure numbers are those of a bed still
/// moving, and they are in the statistics.
pub fn unsettled_warning(plan: &Plan, rows: &[Row]) -> Option<String> {
    let k = plan.scene.observable_names().iter().position(|o| o == "settled")?;
    let bad: Vec<String> =
        rows.iter().filter(|r| r.observables[k] == 0.0).map(|r| format!("{}/{}", r.sample, r.replica)).collect();
    (!bad.is_empty()).then(|| {
        format!(
            "{} of {} runs did not settle by run.max_time (sample/replica {}): their structure numbers are of a bed still moving and are in the statistics; raise run.max_time or bound the parameters",
            bad.len(),
            rows.len(),
            listed(&bad)
        )
    })
}

/// The first 8 of `items`, comma-separated, with `, ...` when there are more.
///
/// ```
/// use jkrdem::study::uq::report::listed;
/// let ten: Vec<String> = (0..10).map(|i| i.to_string()).collect();
/// assert_eq!(listed(&ten[..2]), "0, 1");
/// assert_eq!(listed(&ten), "0, 1, 2, 3, 4, 5, 6, 7, ...");
/// ```
pub fn listed<T: ToString>(items: &[T]) -> String {
    let head: Vec<String> = items.iter().take(8).map(T::to_string).collect();
    head.join(", ") + if items.len() > 8 { ", ..." } else { "" }
}

/// Warnings for a packing study: runs that did not settle ([`unsettled_warning`]), and a
/// bed too small to resolve the parameter share of the primary observable (the share's
/// 95% interval reaches 0).
pub fn resolution_warnings(plan: &Plan, rows: &[Row]) -> Vec<String> {
    let unsettled: Vec<String> = unsettled_warning(plan, rows).into_iter().collect();
    let p = plan.report.primary;
    let Some(r) = resolvable_bed(plan, rows, p) else { return unsettled };
    if r["resolved"].as_bool() == Some(true) {
        return unsettled;
    }
    let name = &plan.scene.observable_names()[p];
    let at_least = r["count_needed_at_least"].as_f64().unwrap_or(f64::INFINITY);
    unsettled.into_iter().chain([format!(
        "the parameter share of the {name} variance is not resolved (its 95% interval reaches 0): seed sd {:.3e} at {:.0} spheres, parameter sd below {:.3e}; a bed of at least {at_least:.0} spheres would resolve it (summary.json, resolvable_bed)",
        r["seed_sd"].as_f64().unwrap_or(f64::NAN),
        r["count"].as_f64().unwrap_or(f64::NAN),
        r["parameter_sd_ci95"][1].as_f64().unwrap_or(f64::NAN),
    )])
    .collect()
}

/// The summary JSON of a complete, ordered set of rows (a pure function of them and of
/// the adaptive stop's record, if any).
pub fn summary(plan: &Plan, rows: &[Row], stop: Option<&StopRecord>, prov: &Provenance) -> Value {
    let obs_names = plan.scene.observable_names();
    let mut obs = serde_json::Map::new();
    for (o, name) in obs_names.iter().enumerate() {
        let groups = plan.groups(rows, o);
        let seed = crate::numerics::hash::derive(plan.design.seed, &[0xb0, o as u64]);
        let st = observable_stats(&groups, &plan.report.quantiles, plan.report.bootstrap, seed);
        let mut v = serde_json::to_value(&st).unwrap_or(Value::Null);
        v["sensitivity"] = match sensitivity(plan, rows, o) {
            Sensitivity::Sobol(s, conv) => {
                let indices: serde_json::Map<_, _> =
                    s.iter().map(|(n, i)| (n.clone(), serde_json::to_value(i).unwrap_or(Value::Null))).collect();
                let convergence: Vec<Value> = conv
                    .iter()
                    .map(|(n, e)| {
                        json!({"n": n, "first": e.iter().map(|x| x.0).collect::<Vec<_>>(),
                               "total": e.iter().map(|x| x.1).collect::<Vec<_>>()})
                    })
                    .collect();
                json!({"method": "sobol (Saltelli 2010 first order, centred; Jansen 1999 total; percentile bootstrap 95% CI)",
                       "factors": plan.dist.factor_names(), "indices": indices, "convergence": convergence})
            }
            Sensitivity::RankCorrelation(r) => {
                json!({"method": "spearman rank correlation with the replica-mean observable",
                "rank_correlation": r.iter().map(|(n, x)| (n.clone(), json!(x))).collect::<serde_json::Map<_, _>>()})
            }
        };
        if let Some(r) = resolvable_bed(plan, rows, o).filter(|_| !bookkeeping(name)) {
            v["resolvable_bed"] = r;
        }
        obs.insert(name.clone(), v);
    }
    json!({
        "provenance": prov,
        "scene": plan.scene.kind(),
        "reduction_and_scene": plan.fingerprint,
        "design": {"kind": plan.design.kind.name(), "samples": plan.design.samples, "runs": plan.design.runs(),
                    "replicas": plan.replicas, "seed": plan.design.seed, "factors": plan.dist.factor_names()},
        "parameters": plan.parameter_names(),
        "stop": stop,
        "observables": obs,
    })
}

/// Histogram bin edges and fractions of `x` over `bins` equal bins.
pub fn histogram(x: &[f64], bins: usize) -> (Vec<f64>, Vec<f64>) {
    let mut lo = x.iter().copied().fold(f64::INFINITY, f64::min);
    let mut hi = x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if hi <= lo {
        // One value: a window around it (the value in the middle bin).
        (lo, hi) = crate::report::ticks::around(lo);
    }
    let w = (hi - lo) / bins as f64;
    let edges: Vec<f64> = (0..=bins).map(|i| lo + w * i as f64).collect();
    let mut c = vec![0.0; bins];
    for &v in x {
        c[(((v - lo) / w) as usize).min(bins - 1)] += 1.0 / x.len() as f64;
    }
    (edges, c)
}

/// Write `histogram_<observable>.svg`, `convergence.svg` and `tornado.svg` (primary observable).
pub fn charts(plan: &Plan, rows: &[Row], out: &OutputDir, prov: &Provenance) -> Result<Vec<PathBuf>> {
    let names = plan.scene.observable_names();
    let units = plan.scene.observable_units();
    let label = |o: usize| format!("{} [{}]", names[o], units[o]);
    let mut files = vec![];
    for (o, name) in names.iter().enumerate() {
        let flat: Vec<f64> = plan.groups(rows, o).into_iter().flatten().collect();
        let (e, c) = histogram(&flat, plan.report.bins);
        let t = format!("{name}: {} runs ({} design)", flat.len(), plan.design.kind.name());
        let svg = histogram_svg(&t, &label(o), "fraction of runs [-]", &e, &c, Some(prov))?;
        files.push(out.write(&format!("histogram_{name}.svg"), svg.as_bytes())?);
    }
    let p = plan.report.primary;
    let conv = stats::convergence(&plan.groups(rows, p));
    let mean: Vec<(f64, f64)> = conv.iter().map(|c| (c.n as f64, c.mean)).collect();
    let se: Vec<(f64, f64, f64)> =
        conv.iter().map(|c| (c.n as f64, c.mean - 1.96 * c.se_mean, c.mean + 1.96 * c.se_mean)).collect();
    let sd: Vec<(f64, f64, f64)> = conv.iter().map(|c| (c.n as f64, c.mean - c.sd, c.mean + c.sd)).collect();
    let chart = Chart {
        title: format!("Convergence of the {} estimates", names[p]),
        x_label: "samples N [-]".into(),
        y_label: label(p),
        log_x: true,
        log_y: false,
        series: vec![
            Series::band("mean +- standard deviation", sd),
            Series::band("95% interval of the mean (+-1.96 se)", se),
            Series::new("mean", mean, Style::Line),
        ],
    };
    files.push(out.write("convergence.svg", chart.to_svg(Some(prov))?.as_bytes())?);
    let (title, xlab, mut bars) = match sensitivity(plan, rows, p) {
        Sensitivity::Sobol(s, _) => (
            format!("Sobol' indices of {} (first order: dark, total: light; line: 95% interval of total)", names[p]),
            "Sobol' index [-]",
            s.into_iter()
                .map(|(n, i)| Bar { name: n, first: i.first, total: i.total, ci95: i.total_ci95 })
                .collect::<Vec<_>>(),
        ),
        Sensitivity::RankCorrelation(r) => (
            format!("Spearman rank correlation of {} with each parameter", names[p]),
            "Spearman rank correlation rho [-]",
            r.into_iter().map(|(n, x)| Bar { name: n, first: x, total: x, ci95: [x, x] }).collect(),
        ),
    };
    bars.sort_by(|a, b| a.total.abs().total_cmp(&b.total.abs()));
    files.push(out.write("tornado.svg", tornado_svg(&title, xlab, &bars, Some(prov))?.as_bytes())?);
    Ok(files)
}
