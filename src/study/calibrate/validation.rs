//! Validation of a calibration: direct packings at the posterior mean and at a few
//! posterior draws (each variant the targets use, `budget.seeds` seeds each, through the
//! same store as the design), their observables against the emulators' predictions and
//! against the targets.

use super::planned::CalRun;
use super::posterior::{Emulated, Samples};
use super::spec::Spec;
use serde::Serialize;
use std::collections::BTreeMap;

/// `|z_emulator|` above which a direct packing disagrees with the emulator.
pub const DISAGREE: f64 = 3.0;

/// The validation points in the unit box: `("posterior mean", mean of u)` and
/// `("draw k", u)` for `draws` samples evenly spaced through the chain (the sample at
/// `k n / (draws + 1)`, `k = 1 ..= draws`), so a rerun with the same posterior packs the
/// same points.
pub fn points(post: &Samples, draws: usize) -> Vec<(String, Vec<f64>)> {
    let n = post.u.len();
    let d = post.u.first().map_or(0, Vec::len);
    let mean: Vec<f64> = (0..d).map(|j| post.mean_sd(j).0).collect();
    let mut out = vec![("posterior mean".to_string(), mean)];
    for k in 1..=draws {
        if let Some(u) = post.u.get(k * n / (draws + 1)) {
            out.push((format!("draw {k}"), u.clone()));
        }
    }
    out
}

/// One validation point's packings: its label, unit point and records (variant slot
/// `i` of the used variants, seed `s`: record `i seeds + s`).
#[derive(Debug, Clone)]
pub struct Packed {
    /// `posterior mean` or `draw k`.
    pub label: String,
    /// The unit point.
    pub u: Vec<f64>,
    /// Its depositions.
    pub runs: Vec<CalRun>,
}

/// One targeted observable at a validation point.
#[derive(Debug, Clone, Serialize)]
pub struct Check {
    /// The observable.
    pub observable: String,
    /// The variant.
    pub variant: String,
    /// The mean over the settled seeds (null if none settled).
    pub direct: Option<f64>,
    /// Their sd (null with fewer than two settled seeds).
    pub direct_sd: Option<f64>,
    /// Seeds that settled.
    pub settled: usize,
    /// The emulator's mean there.
    pub emulator_mean: f64,
    /// Its sd (emulator uncertainty).
    pub emulator_sd: f64,
    /// The target.
    pub target: f64,
    /// Its sd.
    pub target_sd: f64,
    /// `(direct - emulator_mean) / sqrt(emulator var + s^2 / settled)`, `s^2` the
    /// emulator's seed variance of one bed.
    pub z_emulator: Option<f64>,
    /// `(direct - target) / sqrt(target_sd^2 + s^2 (1 + 1 / settled))`: the measured bed
    /// is one bed, the direct value a mean of `settled`.
    pub z_target: Option<f64>,
}

/// One validation point of `calibration.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Point {
    /// `posterior mean` or `draw k`.
    pub point: String,
    /// The parameters' physical values.
    pub parameters: BTreeMap<String, f64>,
    /// The targeted observables.
    pub observables: Vec<Check>,
}

/// Compare each packed point with the emulators of the targets (`models`).
pub fn assess(spec: &Spec, models: &[Emulated], packed: &[Packed]) -> Vec<Point> {
    let vs = spec.used_variants();
    packed
        .iter()
        .map(|p| Point {
            point: p.label.clone(),
            parameters: spec.parameters.iter().zip(&p.u).map(|(q, u)| (q.name.clone(), q.physical(*u))).collect(),
            observables: models
                .iter()
                .map(|m| {
                    let t = &m.target;
                    let slot = vs.iter().position(|v| *v == t.variant).unwrap_or(0);
                    let vals: Vec<f64> = p.runs[slot * spec.seeds..(slot + 1) * spec.seeds]
                        .iter()
                        .map(|r| r.values[t.observable])
                        .filter(|v| v.is_finite())
                        .collect();
                    let k = vals.len();
                    let direct = (k > 0).then(|| vals.iter().sum::<f64>() / k as f64);
                    let direct_sd = direct
                        .filter(|_| k >= 2)
                        .map(|mean| (vals.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (k as f64 - 1.0)).sqrt());
                    let (em, ev) = m.predict(&p.u);
                    let z = |diff: f64, var: f64| Some(diff / var.sqrt()).filter(|z| z.is_finite());
                    Check {
                        observable: t.name().into(),
                        variant: spec.variants[t.variant].0.clone(),
                        direct,
                        direct_sd,
                        settled: k,
                        emulator_mean: em,
                        emulator_sd: ev.max(0.0).sqrt(),
                        target: t.value,
                        target_sd: t.sd,
                        z_emulator: direct.and_then(|x| z(x - em, ev.max(0.0) + m.seed_var / k as f64)),
                        z_target: direct
                            .and_then(|x| z(x - t.value, t.sd.powi(2) + m.seed_var * (1.0 + 1.0 / k as f64))),
                    }
                })
                .collect(),
        })
        .collect()
}

/// The verdict: a line for the summary, and a warning for each direct value more than
/// [`DISAGREE`] sd from the emulator (or a point with no settled bed).
pub fn verdict(points: &[Point]) -> (String, Vec<String>) {
    let mut warnings = vec![];
    let (mut worst, mut bad, mut unsettled) = (0.0f64, 0, 0);
    for p in points {
        for c in &p.observables {
            match c.z_emulator {
                Some(z) => {
                    worst = worst.max(z.abs());
                    if z.abs() > DISAGREE {
                        bad += 1;
                        warnings.push(format!(
                            "validation at the {}: the direct {} (variant {}) is {:.4}, the emulator predicted {:.4} +- {:.4} ({z:+.1} sd): the emulator is wrong there, the posterior is not to be trusted; raise budget.packings",
                            p.point,
                            c.observable,
                            c.variant,
                            c.direct.unwrap_or(f64::NAN),
                            c.emulator_mean,
                            c.emulator_sd
                        ));
                    }
                }
                None => {
                    unsettled += 1;
                    warnings.push(format!(
                        "validation at the {}: no bed settled for {} (variant {}); not validated there",
                        p.point, c.observable, c.variant
                    ));
                }
            }
        }
    }
    let line = if points.is_empty() {
        "no validation packings".to_string()
    } else if bad > 0 {
        format!("validation FAILED: {bad} direct value(s) more than {DISAGREE} sd from the emulator (largest |z| {worst:.1})")
    } else {
        format!(
            "validation: the direct packings at {} point(s) agree with the emulator within {DISAGREE} sd (largest |z| {worst:.1}){}",
            points.len(),
            if unsettled > 0 { format!(", {unsettled} value(s) not settled") } else { String::new() }
        )
    };
    (line, warnings)
}
