//! The tangential fit and its honest report: multi-start Nelder-Mead in the box of
//! the free parameters ([`lsq::minimise_in_box`]), the linearised covariance
//! `s^2 (J^T J)^-1` ([`lsq::jacobian_in_box`]), profiles, the ensemble posterior with
//! flat priors on the box ([`mcmc::sample_n`]), what the data identify, and the misfit
//! ([`assess_along`]) per observable.
//!
//! A parameter is reported **identified** when its linearised sd and (when sampled)
//! its posterior sd are both below half the sd of its flat prior `(hi - lo) /
//! sqrt(12)`; otherwise the data leave it to the bounds (prior-dominated) and the
//! report says so.

use super::data::{ObliqueData, Observable};
use super::problem::{FreeParam, Param, TangentialProblem};
use crate::contact::damping::restitution_from_alpha;
use crate::error::{Error, Result};
use crate::numerics::lsq::{self, BoxBounds};
use crate::numerics::mcmc::{self, Chain, Marginal, McmcSettings};
use crate::study::fit::misfit::{assess_along, Misfit};
use nalgebra::DMatrix;
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use rayon::prelude::*;
use serde::Serialize;

/// How to run the tangential fit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TangentialSettings {
    /// Nelder-Mead starts (the first at the `[contact.resistance]` values, clamped to
    /// the box; the others uniform in the box from `StdRng::seed_from_u64(seed + k)`).
    pub starts: usize,
    /// Seed of the starts and the sampler.
    pub seed: u64,
    /// Iteration cap per start.
    pub max_iters: u64,
    /// Whether to compute profiles.
    pub profiles: bool,
    /// The posterior sampler (`None`: least squares only).
    pub mcmc: Option<McmcSettings>,
}

impl Default for TangentialSettings {
    fn default() -> Self {
        Self { starts: 4, seed: 1, max_iters: 300, profiles: true, mcmc: Some(McmcSettings::default()) }
    }
}

/// A profile of `chi^2 / s^2` along one free parameter, the others minimised.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProfileN {
    /// Grid values of the parameter.
    pub value: Vec<f64>,
    /// `Δchi^2 / s^2` at each.
    pub delta_chi2: Vec<f64>,
    /// 68% interval (`Δchi^2 / s^2 <= 1`), a grid end where not crossed.
    pub interval_68: (f64, f64),
    /// Whether `Δchi^2 / s^2` exceeds 1 on both sides inside the bounds.
    pub closed: bool,
}

/// One free parameter's estimate.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Estimate {
    /// Its name (`mu`, ...).
    pub name: String,
    /// Its unit.
    pub unit: String,
    /// Bounds (the flat prior).
    pub bounds: (f64, f64),
    /// Least-squares value.
    pub value: f64,
    /// Linearised sd (infinite where `J^T J` is singular).
    pub sd: f64,
    /// Flat prior sd `(hi - lo) / sqrt(12)`.
    pub prior_sd: f64,
    /// Profile, when computed.
    pub profile: Option<ProfileN>,
    /// Posterior marginal, when sampled.
    pub posterior: Option<Marginal>,
    /// Posterior 95% interval (2.5/97.5% quantiles), when sampled.
    pub interval_95: Option<(f64, f64)>,
    /// Whether the data determine it (module docs).
    pub identified: bool,
    /// Why, in words.
    pub verdict: String,
}

/// One observable's fit at the data rows.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SeriesFit {
    /// Which.
    pub observable: Observable,
    /// Angles of its measured rows \[deg\].
    pub angle: Vec<f64>,
    /// Data.
    pub data: Vec<f64>,
    /// Model at the best fit.
    pub model: Vec<f64>,
    /// Weighted residuals `(model - data) / sd`; their squares are each point's chi^2.
    pub weighted_residuals: Vec<f64>,
    /// Runs test along the angle (its chi-square part is the overall one's).
    pub misfit: Misfit,
}

/// What the data identify.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Identifiability {
    /// Parameters the data determine.
    pub determined: Vec<String>,
    /// Parameters they leave to the bounds.
    pub not_determined: Vec<String>,
    /// Angle above which an impact slides throughout without adhesion,
    /// `atan((7/2) mu (1 + e_n))` at the fitted mu \[deg\].
    pub gross_sliding_above_deg: f64,
    /// Measured rows above / below that angle.
    pub rows_sliding: usize,
    /// Measured rows below it (micro-slip).
    pub rows_micro_slip: usize,
    /// The physics of what carries what, for these data.
    pub notes: Vec<String>,
}

/// The posterior.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PosteriorN {
    /// Settings.
    pub settings: McmcSettings,
    /// Acceptance and evaluations (samples in `posterior.csv`).
    pub chain: Chain,
    /// Correlation matrix of the free parameters.
    pub correlation: Vec<Vec<f64>>,
}

/// The tangential fit's report (`fit.json`).
#[derive(Debug, Clone, Serialize)]
pub struct TangentialFit {
    /// Free parameters in order.
    pub free: Vec<FreeParam>,
    /// Each start: `(from, to, chi2, iterations)`.
    pub starts: Vec<(Vec<f64>, Vec<f64>, f64, u64)>,
    /// Best `theta`.
    pub best: Vec<f64>,
    /// The estimates.
    pub parameters: Vec<Estimate>,
    /// Linearised covariance (NaN where singular).
    pub covariance: Vec<Vec<f64>>,
    /// Linearised correlation.
    pub correlation: Vec<Vec<f64>>,
    /// The posterior.
    pub posterior: Option<PosteriorN>,
    /// `chi^2`, dof, reduced, p-value (overall).
    pub misfit: Misfit,
    /// The variance scale `s^2` (1 with sd columns, else `chi^2 / dof`).
    pub s2: f64,
    /// Per observable.
    pub series: Vec<SeriesFit>,
    /// What is identified.
    pub identifiability: Identifiability,
    /// Flags: misfit, parameters not identified, at a bound, points beyond 3 sd.
    pub flags: Vec<String>,
    /// Forward oblique impacts run (all starts, Jacobian, profiles, posterior).
    pub impacts: u64,
}

/// Fit `p` (module docs); a posterior chain with the report when sampled.
pub fn fit(p: &TangentialProblem, s: &TangentialSettings) -> Result<(TangentialFit, Option<Chain>)> {
    let b = p.bounds();
    let d = p.free.len();
    let n = p.data.n_obs();
    check_counts(p.data, d)?;
    let chi2 = |t: &[f64]| p.chi2(t);
    // Starts: the given values, then uniform draws.
    let base: Vec<f64> = p
        .free
        .iter()
        .map(|f| {
            f.param.get(&p.law.resistance, p.law.alpha).clamp(f.lo + 0.05 * (f.hi - f.lo), f.hi - 0.05 * (f.hi - f.lo))
        })
        .collect();
    let mut from = vec![base];
    for k in 1..s.starts.max(1) {
        let mut rng = StdRng::seed_from_u64(s.seed.wrapping_add(k as u64));
        from.push(p.free.iter().map(|f| rng.random_range(f.lo..f.hi)).collect());
    }
    let starts: Vec<(Vec<f64>, Vec<f64>, f64, u64)> = from
        .into_par_iter()
        .map(|t| lsq::minimise_in_box(&chi2, &b, &t, s.max_iters).map(|(x, c, it)| (t, x, c, it)))
        .collect::<Result<_>>()?;
    let first = starts.iter().min_by(|x, y| x.2.total_cmp(&y.2)).ok_or_else(|| Error::Analysis("no start".into()))?;
    if !first.2.is_finite() {
        return Err(Error::Analysis(format!("{}: no start gave a finite chi-square", p.data.source)));
    }
    let (best, chi2_best, _) = lsq::minimise_in_box(&chi2, &b, &first.1, s.max_iters)?;
    let dof = n.saturating_sub(d);
    let has_sd = p.data.has_sd();
    let s2 = if has_sd { 1.0 } else { chi2_best / dof.max(1) as f64 };
    // Linearised covariance, the Jacobian taken in coordinates scaled to the box (a
    // step of 1e-3 of each box); a parameter with no effect at all (a zero column) gets
    // an infinite sd and the others are inverted without it.
    let scaled = |u: &[f64]| -> Vec<f64> {
        let x: Vec<f64> = u.iter().zip(b.lo.iter().zip(&b.hi)).map(|(u, (l, hi))| l + u * (hi - l)).collect();
        p.residuals(&x)
    };
    let unit = BoxBounds { lo: vec![0.0; d], hi: vec![1.0; d] };
    let u0: Vec<f64> = best.iter().zip(b.lo.iter().zip(&b.hi)).map(|(x, (l, hi))| (x - l) / (hi - l)).collect();
    let j = lsq::jacobian_in_box(&scaled, &u0, &unit, 1e-3);
    let jtj = j.transpose() * &j;
    let dmax = (0..d).map(|k| jtj[(k, k)]).fold(0.0, f64::max);
    let keep: Vec<usize> = (0..d).filter(|&k| jtj[(k, k)] > 1e-12 * dmax && jtj[(k, k)].is_finite()).collect();
    let sub = DMatrix::from_fn(keep.len(), keep.len(), |a, c| jtj[(keep[a], keep[c])]);
    let inv = sub.try_inverse().filter(|c| c.iter().all(|x| x.is_finite()) && (0..keep.len()).all(|k| c[(k, k)] > 0.0));
    let width = |k: usize| b.hi[k] - b.lo[k];
    let cov: Option<DMatrix<f64>> = inv.map(|c| {
        DMatrix::from_fn(d, d, |i, k| match (keep.iter().position(|&x| x == i), keep.iter().position(|&x| x == k)) {
            (Some(a), Some(z)) => c[(a, z)] * width(i) * width(k) * s2,
            (Some(_), None) | (None, Some(_)) => 0.0,
            (None, None) if i == k => f64::INFINITY,
            _ => 0.0,
        })
    });
    let sd: Vec<f64> = (0..d).map(|k| cov.as_ref().map_or(f64::INFINITY, |c| c[(k, k)].sqrt())).collect();
    let covariance: Vec<Vec<f64>> =
        (0..d).map(|i| (0..d).map(|k| cov.as_ref().map_or(f64::NAN, |c| c[(i, k)])).collect()).collect();
    let correlation: Vec<Vec<f64>> =
        (0..d).map(|i| (0..d).map(|k| covariance[i][k] / (sd[i] * sd[k])).collect()).collect();
    // Profiles.
    let profiles: Vec<Option<ProfileN>> =
        (0..d).map(|k| s.profiles.then(|| profile(p, &b, &best, &sd, k, chi2_best, s2, s.max_iters))).collect();
    // Posterior.
    let chain = match s.mcmc {
        Some(m) => {
            let init_sd: Vec<f64> = (0..d).map(|k| 0.1 * sd[k].min(0.25 * (b.hi[k] - b.lo[k]))).collect();
            Some(mcmc::sample_n(|t| -0.5 * p.chi2(t) / s2, &best, &init_sd, &m)?)
        }
        None => None,
    };
    let column = |c: &Chain, k: usize| -> Vec<f64> { c.samples.iter().map(|x| x[k]).collect() };
    let posterior = chain.as_ref().map(|c| {
        let cols: Vec<Vec<f64>> = (0..d).map(|k| column(c, k)).collect();
        let ms: Vec<Marginal> = cols.iter().map(|x| mcmc::marginal(x)).collect();
        let corr = (0..d)
            .map(|i| {
                (0..d)
                    .map(|k| {
                        let cv =
                            cols[i].iter().zip(&cols[k]).map(|(x, y)| (x - ms[i].mean) * (y - ms[k].mean)).sum::<f64>()
                                / (cols[i].len() as f64 - 1.0).max(1.0);
                        cv / (ms[i].sd * ms[k].sd)
                    })
                    .collect()
            })
            .collect();
        PosteriorN { settings: m_settings(s), chain: c.clone(), correlation: corr }
    });
    let mut flags = Vec::new();
    let mut parameters = Vec::new();
    for (k, f) in p.free.iter().enumerate() {
        let prior = f.prior_sd();
        let post = chain.as_ref().map(|c| {
            let mut x = column(c, k);
            let m = mcmc::marginal(&x);
            x.sort_by(f64::total_cmp);
            (m, (mcmc::quantile(&x, 0.025), mcmc::quantile(&x, 0.975)))
        });
        let lin_ok = sd[k] < 0.5 * prior;
        let post_ok = post.as_ref().is_none_or(|(m, _)| m.sd < 0.5 * prior);
        let identified = lin_ok && post_ok;
        let verdict = if identified {
            format!("determined: sd {:.3e} against the prior's {prior:.3e}", post.as_ref().map_or(sd[k], |x| x.0.sd))
        } else {
            format!(
                "NOT determined by these data: linearised sd {:.3e}{}, flat prior on [{}, {}] has sd {prior:.3e}; \
                 its value is the bounds' choice",
                sd[k],
                post.as_ref().map_or(String::new(), |(m, _)| format!(", posterior sd {:.3e}", m.sd)),
                f.lo,
                f.hi
            )
        };
        if !identified {
            flags.push(format!("{} is not identifiable from these data ({verdict})", f.param.name()));
        } else if (best[k] - f.lo).min(f.hi - best[k]) < 1e-3 * (f.hi - f.lo) {
            flags.push(format!("{} = {} is at a bound of [{}, {}]: widen it", f.param.name(), best[k], f.lo, f.hi));
        }
        parameters.push(Estimate {
            name: f.param.name().into(),
            unit: f.param.unit().into(),
            bounds: (f.lo, f.hi),
            value: best[k],
            sd: sd[k],
            prior_sd: prior,
            profile: profiles[k].clone(),
            posterior: post.as_ref().map(|x| x.0),
            interval_95: post.map(|x| x.1),
            identified,
            verdict,
        });
    }
    // Misfit: overall chi-square test, runs test per observable along the angle.
    let misfit = assess_along(&[], chi2_best, dof, has_sd, "angle", "the sd columns");
    flags.extend(misfit.flags.iter().cloned());
    let pred = p.predict(&best);
    let mut series = Vec::new();
    for (x, m) in p.data.series.iter().zip(&pred) {
        let mut rows: Vec<usize> = x.measured().collect();
        rows.sort_by(|&i, &k| p.data.angle[i].total_cmp(&p.data.angle[k]));
        let w: Vec<f64> = rows.iter().map(|&i| (m[i] - x.value[i]) / x.sd_at(i)).collect();
        let chi2_k: f64 = w.iter().map(|r| r * r).sum();
        let mf = assess_along(&w, chi2_k, rows.len(), false, "angle", x.observable.sd_column());
        for fl in &mf.flags {
            flags.push(format!("{}: {fl}", x.observable.column()));
        }
        if has_sd {
            for (&i, r) in rows.iter().zip(&w) {
                if r.abs() > 3.0 {
                    flags.push(format!(
                        "{} at {} deg is {r:.1} sd from the fit (chi^2 of the point {:.1})",
                        x.observable.column(),
                        p.data.angle[i],
                        r * r
                    ));
                }
            }
        }
        series.push(SeriesFit {
            observable: x.observable,
            angle: rows.iter().map(|&i| p.data.angle[i]).collect(),
            data: rows.iter().map(|&i| x.value[i]).collect(),
            model: rows.iter().map(|&i| m[i]).collect(),
            weighted_residuals: w,
            misfit: mf,
        });
    }
    let identifiability = identifiability(p, &best, &parameters);
    Ok((
        TangentialFit {
            free: p.free.clone(),
            starts,
            best,
            parameters,
            covariance,
            correlation,
            posterior,
            misfit,
            s2,
            series,
            identifiability,
            flags,
            impacts: p.impacts_run(),
        },
        chain,
    ))
}

/// Refuse data with fewer measured values than free parameters (or no more than
/// them without sd columns, when the noise is estimated from the residuals).
pub fn check_counts(data: &ObliqueData, free: usize) -> Result<()> {
    let n = data.n_obs();
    if n < free || (n <= free && !data.has_sd()) {
        return Err(Error::Input(format!(
            "{}: {n} measured values for {free} free parameters: allowed at least as many values as parameters \
             (more without sd columns)",
            data.source
        )));
    }
    Ok(())
}

fn m_settings(s: &TangentialSettings) -> McmcSettings {
    s.mcmc.unwrap_or_default()
}

/// The profile of parameter `k` on 13 points over `best -+ 4 sd` (the whole box when
/// the sd is not finite or wider), the others minimised from the best fit.
#[allow(clippy::too_many_arguments)]
fn profile(
    p: &TangentialProblem,
    b: &BoxBounds,
    best: &[f64],
    sd: &[f64],
    k: usize,
    chi2_best: f64,
    s2: f64,
    max_iters: u64,
) -> ProfileN {
    let (lo, hi) = (b.lo[k], b.hi[k]);
    let (a, z) = if sd[k].is_finite() && 8.0 * sd[k] < hi - lo {
        ((best[k] - 4.0 * sd[k]).max(lo), (best[k] + 4.0 * sd[k]).min(hi))
    } else {
        (lo, hi)
    };
    let npts = 13;
    let others: Vec<usize> = (0..best.len()).filter(|&i| i != k).collect();
    let sub =
        BoxBounds { lo: others.iter().map(|&i| b.lo[i]).collect(), hi: others.iter().map(|&i| b.hi[i]).collect() };
    let value: Vec<f64> = (0..npts).map(|i| a + (z - a) * i as f64 / (npts - 1) as f64).collect();
    let dc: Vec<f64> = value
        .par_iter()
        .map(|&v| {
            let full = |o: &[f64]| {
                let mut t = best.to_vec();
                t[k] = v;
                for (j, &i) in others.iter().enumerate() {
                    t[i] = o[j];
                }
                t
            };
            let c = if others.is_empty() {
                p.chi2(&full(&[]))
            } else {
                let start: Vec<f64> = others.iter().map(|&i| best[i]).collect();
                let f = |o: &[f64]| p.chi2(&full(o));
                lsq::minimise_in_box(&f, &sub, &start, max_iters / 3).map_or(f64::INFINITY, |r| r.1.min(f(&start)))
            };
            ((c - chi2_best) / s2).max(0.0)
        })
        .collect();
    let im = dc.iter().enumerate().min_by(|x, y| x.1.total_cmp(y.1)).map_or(0, |x| x.0);
    let mut lo68 = value[0];
    let mut closed_lo = false;
    for i in (1..=im).rev() {
        if dc[i - 1] > 1.0 {
            lo68 = value[i] + (1.0 - dc[i]) / (dc[i - 1] - dc[i]) * (value[i - 1] - value[i]);
            closed_lo = true;
            break;
        }
    }
    let mut hi68 = value[npts - 1];
    let mut closed_hi = false;
    for i in im..npts - 1 {
        if dc[i + 1] > 1.0 {
            hi68 = value[i] + (1.0 - dc[i]) / (dc[i + 1] - dc[i]) * (value[i + 1] - value[i]);
            closed_hi = true;
            break;
        }
    }
    ProfileN { value, delta_chi2: dc, interval_68: (lo68, hi68), closed: closed_lo && closed_hi }
}

/// What carries what (module docs of [`super`]).
fn identifiability(p: &TangentialProblem, best: &[f64], est: &[Estimate]) -> Identifiability {
    let mu = p.free.iter().position(|f| f.param == Param::Mu).map_or(p.law.resistance.mu, |k| best[k]);
    let e_n = restitution_from_alpha(p.law.alpha);
    let a_gs = (3.5 * mu * (1.0 + e_n)).atan().to_degrees();
    let rows: Vec<usize> = (0..p.data.angle.len())
        .filter(|&i| p.data.series.iter().any(|s| s.value[i].is_finite()) && p.data.angle[i] > 0.0)
        .collect();
    let sliding = rows.iter().filter(|&&i| p.data.angle[i] > a_gs).count();
    let micro = rows.len() - sliding;
    let fc = p.law.model(&p.law.resistance).map_or(f64::NAN, |m| m.normal.pair.pull_off_force());
    let mut notes = vec![format!(
        "without adhesion an impact slides throughout above atan((7/2) mu (1 + e_n)) = {a_gs:.1} deg (mu = {mu:.4}, \
         e_n = {e_n:.4}); there e_t = 1 - mu (1 + e_n) / tan(angle) whatever the other tangential parameters: \
         these {sliding} rows fix mu"
    )];
    notes.push(format!(
        "the {micro} rows at smaller angles (micro-slip, stick) carry the tangential spring k_T = 8 G a and the \
         tangential dashpot alpha_t, and mu only jointly with them"
    ));
    notes.push(format!(
        "the rolling couple (its spring 4 F_C ah^(3/2) and limit 4 F_L ah^(3/2) theta_crit R) scales with the \
         pull-off force F_C = {fc:.3e} N: with no incident spin it acts on the spin only through the contact, \
         weakly; without adhesion it has no effect"
    ));
    if sliding < 2 && p.free.iter().any(|f| f.param == Param::Mu) {
        notes.push("fewer than two rows slide throughout: mu is determined only through the micro-slip model".into());
    }
    Identifiability {
        determined: est.iter().filter(|e| e.identified).map(|e| e.name.clone()).collect(),
        not_determined: est.iter().filter(|e| !e.identified).map(|e| e.name.clone()).collect(),
        gross_sliding_above_deg: a_gs,
        rows_sliding: sliding,
        rows_micro_slip: micro,
        notes,
    }
}
