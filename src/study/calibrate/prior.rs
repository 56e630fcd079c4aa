//! A normal fit's posterior as the prior of a calibration (`prior = "FIT/fit.json"`,
//! docs/calibration.md, "Combining impact and bulk data"): impact data and bulk data
//! in one posterior.
//!
//! A fit (`kind = "fit"`) samples `theta = (alpha, ln v_c0)`: the damping coefficient
//! and the undamped sticking velocity `v_c0 = C gamma^(5/6) E*^(-1/3)` of the fitted
//! pair, i.e. the identifiable combination `gamma^(5/6) E^(-1/3)`, never `gamma` and `E`
//! apart. The prior is a Gaussian in `theta` (mean and covariance of the fit's
//! `posterior.csv`, or its least-squares covariance when it ran no sampler), put on
//! the calibration's keys by
//!
//! - `alpha` -> `contact.damping.alpha` (the same coefficient for every pair), or
//!   `contact.damping.restitution` through `alpha = -sqrt5 ln e / sqrt(pi^2 + ln^2 e)`;
//! - `ln v_c0` -> `contact.surface_energy` (and `particle.youngs`) through
//!   `ln v_c0 = ln C + (5/6) ln gamma - (1/3) ln(E*_fit E / E_fit)`: the fit's pair moved
//!   along its ridge to the scene's particle modulus `E` (the pair's moduli scaled by
//!   `E / E_fit`, as the fit's own ridge); solved for the surface energy when it is free,
//!   else for the modulus.
//!
//! In the calibration's unit coordinates the density is
//! `ln p(u) = -(theta(u) - m)^T S^-1 (theta(u) - m) / 2 + sum_k ln |d theta_k / d u_k|`
//! (the Jacobian of each coordinate on the parameter it is solved for); a second free
//! parameter on the ridge (the modulus next to the surface energy) keeps its uniform
//! prior. A fit parameter no calibration parameter takes is fixed in the scene at the
//! fit's posterior mean ([`Prior::fixed`]).

pub use super::fit_posterior::FitPosterior;
use super::parameter::{Parameter, Scale};
use crate::contact::damping::{alpha_from_restitution, restitution_from_alpha};
use crate::error::{Error, InvalidParam, Result};
use crate::study::file::StudyFile;
use crate::study::overrides::Override;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// One calibration parameter with the fit's prior, as `calibration.json` records it.
#[derive(Debug, Clone, Serialize)]
pub struct Mapped {
    /// The calibration parameter.
    pub name: String,
    /// The fit's coordinate it carries: `alpha` or `ln_v_c0`.
    pub fit_parameter: &'static str,
    /// The fit's posterior mean in the parameter's units.
    pub mean: f64,
    /// The fit's 95% interval (mean -+ 1.96 sd of the coordinate), the parameter's units.
    pub q025: f64,
    /// Upper end.
    pub q975: f64,
    /// The prior's sd in the calibration's unit coordinate (linearised at the mean):
    /// compare with the posterior's `sd_ratio / sqrt(12)`.
    pub unit_sd: f64,
    /// The other value the mapping used (`the scene's particle.youngs = ...`; empty for alpha).
    pub at: String,
}

/// A fit parameter no calibration parameter takes, fixed in the scene.
#[derive(Debug, Clone, Serialize)]
pub struct Fixed {
    /// The scene key set.
    pub name: String,
    /// The value set (the fit's posterior mean).
    pub value: f64,
    /// The scene's own value, replaced (null where the scene spells the key otherwise).
    pub scene_value: Option<f64>,
    /// The fit's coordinate: `alpha` or `ln_v_c0`.
    pub fit_parameter: &'static str,
}

/// The prior as `calibration.json` records it (`prior`).
#[derive(Debug, Clone, Serialize)]
pub struct PriorRecord {
    /// The fit.json as written in the study file, and its SHA-256.
    pub file: String,
    /// SHA-256 of fit.json.
    pub sha256: String,
    /// The fit's posterior (mean, covariance, source, the pair's constants).
    pub fit: FitPosterior,
    /// The parameters with the fit's prior.
    pub parameters: Vec<Mapped>,
    /// The fit parameters fixed in the scene.
    pub fixed: Vec<Fixed>,
    /// The assumptions of the mapping, in words.
    pub notes: Vec<String>,
}

/// A checked prior, ready to evaluate.
#[derive(Debug, Clone)]
pub struct Prior {
    fit: FitPosterior,
    params: Vec<Parameter>,
    /// `(index, true for restitution)` of the damping parameter.
    damping: Option<(usize, bool)>,
    gamma: Option<usize>,
    youngs: Option<usize>,
    scene_gamma: f64,
    scene_youngs: f64,
    /// Overrides put in front of every variant's (the unmatched fit parameters).
    pub fixed: Vec<Override>,
    /// The record of `calibration.json`.
    pub record: PriorRecord,
    /// The files read (fit.json, and posterior.csv where used), for the provenance.
    pub files: Vec<PathBuf>,
    /// The box cuts the fit's 95% interval of these parameters.
    pub warnings: Vec<String>,
}

/// `dx / du` of parameter `p` at physical value `x`.
fn dx_du(p: &Parameter, x: f64) -> f64 {
    match p.scale {
        Scale::Linear => p.high - p.low,
        Scale::Log => x * (p.high / p.low).ln(),
    }
}

/// `d alpha / d e` of `alpha(e) = -sqrt5 ln e / sqrt(pi^2 + ln^2 e)`.
fn dalpha_de(e: f64) -> f64 {
    let (l, pi2) = (e.ln(), std::f64::consts::PI.powi(2));
    -(5f64.sqrt()) * pi2 / (e * (pi2 + l * l).powf(1.5))
}

impl Prior {
    /// The log prior density at unit point `u` (module docs), up to a constant; `-inf`
    /// where it is not finite.
    pub fn log_density(&self, u: &[f64]) -> f64 {
        let x = |j: usize| self.params[j].physical(u[j]);
        let (mut d, mut k, mut jac) = (vec![], vec![], 0.0);
        if let Some((j, rest)) = self.damping {
            let v = x(j);
            let (a, da) = if rest { (alpha_from_restitution(v), dalpha_de(v)) } else { (v, 1.0) };
            d.push(a - self.fit.mean[0]);
            k.push(0);
            jac += (da * dx_du(&self.params[j], v)).abs().ln();
        }
        if self.gamma.is_some() || self.youngs.is_some() {
            let g = self.gamma.map_or(self.scene_gamma, x);
            let e = self.youngs.map_or(self.scene_youngs, x);
            d.push(self.fit.ln_v_c0(g, e) - self.fit.mean[1]);
            k.push(1);
            jac += match self.gamma {
                Some(j) => (5.0 / 6.0 / g * dx_du(&self.params[j], g)).abs().ln(),
                None => (dx_du(&self.params[self.youngs.unwrap_or(0)], e) / (3.0 * e)).abs().ln(),
            };
        }
        let c = &self.fit.covariance;
        let q = if d.len() == 2 {
            let det = c[0][0] * c[1][1] - c[0][1] * c[1][0];
            (c[1][1] * d[0] * d[0] - 2.0 * c[0][1] * d[0] * d[1] + c[0][0] * d[1] * d[1]) / det
        } else {
            d[0] * d[0] / c[k[0]][k[0]]
        };
        let lp = -0.5 * q + jac;
        if lp.is_finite() {
            lp
        } else {
            f64::NEG_INFINITY
        }
    }
}

/// The scene's number at `section.key`.
fn scene_number(scene: &StudyFile, section: &str, key: &str) -> Option<f64> {
    let v = scene.table.get(section)?.get(key)?;
    v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
}

/// Check `prior = written` (relative to `base`) against the calibration's `params` and
/// its `scene`: the fit's parameters mapped (module docs), the unmatched ones fixed, and
/// the refusals: a file that is not a normal fit's fit.json, no calibration parameter the
/// fit informs, a fit mean outside a parameter's bounds.
pub fn check(written: &str, base: &Path, params: &[Parameter], scene: &StudyFile) -> Result<Prior> {
    let (fit, record, files) = super::fit_posterior::read(&base.join(written), written)?;
    let find = |n: &str| params.iter().position(|p| p.name == n);
    let damping =
        find("contact.damping.alpha").map(|j| (j, false)).or(find("contact.damping.restitution").map(|j| (j, true)));
    let (gamma, youngs) = (find("contact.surface_energy"), find("particle.youngs"));
    if damping.is_none() && gamma.is_none() && youngs.is_none() {
        return Err(InvalidParam::new(
            "prior",
            format!("\"{written}\" (the calibration frees none of the fit's parameters)"),
            "a calibration parameter the fit informs: contact.damping.alpha or contact.damping.restitution (its alpha), contact.surface_energy or particle.youngs (its gamma^(5/6) E^(-1/3))",
        )
        .into());
    }
    let missing = |k: &str| Error::Input(format!("invalid scene: no {k} (the prior needs it)"));
    let scene_gamma =
        scene_number(scene, "contact", "surface_energy").ok_or_else(|| missing("contact.surface_energy"))?;
    let scene_youngs = scene_number(scene, "particle", "youngs").ok_or_else(|| missing("particle.youngs"))?;
    let (m, s) = (fit.mean, [fit.sd(0), fit.sd(1)]);
    let (mut mapped, mut warnings) = (vec![], vec![]);
    // Parameter j carries coordinate k through x = f(theta_k), slope d theta_k / d x at
    // the mean; `reach`: the range of the mean's x over the other free ridge parameter.
    let mut add = |j: usize, k: usize, f: &dyn Fn(f64) -> f64, at: String, slope: f64, reach: (f64, f64)| {
        let p = &params[j];
        let (mean, a, b) = (f(m[k]), f(m[k] - 1.96 * s[k]), f(m[k] + 1.96 * s[k]));
        let (q025, q975) = (a.min(b), a.max(b));
        if !(mean.is_finite() && reach.1 >= p.low && reach.0 <= p.high) {
            return Err(Error::from(InvalidParam::new(
                "prior",
                format!("\"{written}\" (the fit's posterior mean gives {} = {mean:.4e}{})", p.name, if at.is_empty() { String::new() } else { format!(" at {at}") }),
                format!(
                    "a fit mean inside parameter.{j} [{}, {}]: widen the bounds to hold the fit's 95% interval {q025:.4e} .. {q975:.4e}",
                    p.low, p.high
                ),
            )));
        }
        if q025 < p.low || q975 > p.high {
            warnings.push(format!(
                "the bounds of {} [{}, {}] cut the fit's 95% interval {q025:.4e} .. {q975:.4e}: its prior is truncated there",
                p.name, p.low, p.high
            ));
        }
        let unit_sd = s[k] / (slope * dx_du(p, mean)).abs();
        let fit_parameter = if k == 0 { "alpha" } else { "ln_v_c0" };
        mapped.push(Mapped { name: p.name.clone(), fit_parameter, mean, q025, q975, unit_sd, at });
        Ok(())
    };
    let (mut fixed, mut over) = (vec![], vec![]);
    match damping {
        Some((j, true)) => {
            let e = restitution_from_alpha(m[0]);
            add(j, 0, &restitution_from_alpha, String::new(), dalpha_de(e), (e, e))?
        }
        Some((j, false)) => add(j, 0, &|a| a, String::new(), 1.0, (m[0], m[0]))?,
        None => {
            let table = scene.table.get("contact").and_then(|c| c.get("damping"));
            let spelled = |k: &str| {
                table.and_then(|d| d.get(k)).and_then(|v| v.as_float().or_else(|| v.as_integer().map(|i| i as f64)))
            };
            let (key, value, was) = match spelled("alpha") {
                Some(a) => ("contact.damping.alpha", m[0], Some(a)),
                None => ("contact.damping.restitution", restitution_from_alpha(m[0]), spelled("restitution")),
            };
            over.push(Override { key: key.into(), value: toml::Value::Float(value) });
            fixed.push(Fixed { name: key.into(), value, scene_value: was, fit_parameter: "alpha" });
        }
    }
    match (gamma, youngs) {
        (Some(j), _) => {
            let e_at = youngs.map_or(scene_youngs, |i| params[i].physical(0.5));
            let at = match youngs {
                Some(_) => format!("particle.youngs = {e_at:.4e}, the middle of its box"),
                None => format!("the scene's particle.youngs = {e_at:.4e}"),
            };
            let g = fit.surface_energy(m[1], e_at);
            // gamma grows with E along the ridge: its range over the modulus box.
            let reach = youngs.map_or((g, g), |i| {
                (fit.surface_energy(m[1], params[i].low), fit.surface_energy(m[1], params[i].high))
            });
            add(j, 1, &|l| fit.surface_energy(l, e_at), at, 5.0 / 6.0 / g, reach)?
        }
        (None, Some(j)) => {
            let e = fit.youngs_at(m[1], scene_gamma);
            let at = format!("the scene's contact.surface_energy = {scene_gamma:.4e}");
            add(j, 1, &|l| fit.youngs_at(l, scene_gamma), at, 1.0 / (3.0 * e), (e, e))?
        }
        (None, None) => {
            let value = fit.surface_energy(m[1], scene_youngs);
            over.push(Override { key: "contact.surface_energy".into(), value: toml::Value::Float(value) });
            let name = "contact.surface_energy".to_string();
            fixed.push(Fixed { name, value, scene_value: Some(scene_gamma), fit_parameter: "ln_v_c0" });
        }
    }
    let mut notes = vec![
        "a Gaussian in the fit's (alpha, ln v_c0); the surface energy's prior is on the fit's identifiable gamma^(5/6) E^(-1/3), moved along its ridge to the scene's particle modulus".to_string(),
        "the unmatched fit parameters are fixed in the scene at the fit's posterior mean (fixed), before each variant's own settings".to_string(),
    ];
    notes.push("parameters[].identifiable and sd_ratio compare with the uniform box, so a pin may be the fit's: compare the posterior's unit sd (sd_ratio / sqrt 12) with prior.parameters[].unit_sd".into());
    if fit.partner != "particle" {
        notes.push(format!("the fit's pair is a particle on a {}: its surface energy and damping stand for the scene's contacts (contact.surface_energy, and the floor's unless partner.surface_energy)", fit.partner.replace('_', " ")));
    }
    if gamma.is_some() && youngs.is_some() {
        notes.push("particle.youngs keeps its uniform prior; given it, the surface energy has the fit's".into());
    }
    let record =
        PriorRecord { file: written.into(), sha256: record.sha256, fit: fit.clone(), parameters: mapped, fixed, notes };
    Ok(Prior {
        fit,
        params: params.to_vec(),
        damping,
        gamma,
        youngs,
        scene_gamma,
        scene_youngs,
        fixed: over,
        record,
        files,
        warnings,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fit(mean: [f64; 2], sd: [f64; 2]) -> FitPosterior {
        let covariance = [[sd[0] * sd[0], 0.0], [0.0, sd[1] * sd[1]]];
        let (prefactor, effective_modulus, youngs) = (3000.0, 5e8, 7e8);
        FitPosterior {
            mean,
            covariance,
            source: "test".into(),
            prefactor,
            effective_modulus,
            youngs,
            partner: "wall".into(),
        }
    }

    fn prior(f: FitPosterior, p: Parameter, damping: bool) -> Prior {
        let record = PriorRecord {
            file: String::new(),
            sha256: String::new(),
            fit: f.clone(),
            parameters: vec![],
            fixed: vec![],
            notes: vec![],
        };
        let (d, g) = if damping { (Some((0, true)), None) } else { (None, Some(0)) };
        let (files, warnings) = (vec![], vec![]);
        Prior {
            fit: f,
            params: vec![p],
            damping: d,
            gamma: g,
            youngs: None,
            scene_gamma: 1e-3,
            scene_youngs: 1e7,
            fixed: vec![],
            record,
            files,
            warnings,
        }
    }

    /// Mean and sd of `theta(u)` under `exp(log_density)` on a fine grid of the unit box.
    fn moments(pr: &Prior, theta: &dyn Fn(f64) -> f64) -> (f64, f64) {
        let n = 200_000;
        let (mut w, mut m1, mut m2) = (0.0, 0.0, 0.0);
        for i in 0..n {
            let u = (i as f64 + 0.5) / n as f64;
            let p = pr.log_density(&[u]).exp();
            let t = theta(pr.params[0].physical(u));
            (w, m1, m2) = (w + p, m1 + p * t, m2 + p * t * t);
        }
        (m1 / w, (m2 / w - (m1 / w).powi(2)).sqrt())
    }

    #[test]
    fn the_ridge_maps_back_and_forth() {
        let f = fit([0.2, -2.7], [0.01, 0.01]);
        let g = f.surface_energy(-2.7, 7e8);
        assert!((f.ln_v_c0(g, 7e8) + 2.7).abs() < 1e-12);
        assert!((f.youngs_at(-2.7, g) / 7e8 - 1.0).abs() < 1e-12);
        // gamma ~ E^(2/5) along the ridge.
        assert!((f.surface_energy(-2.7, 7e6) / g - 0.01f64.powf(0.4)).abs() < 1e-12);
    }

    #[test]
    fn the_density_carries_the_fit_posterior_through_the_jacobian() {
        // alpha = 0.5 +- 0.05 on a restitution parameter, linear in e: the density in u
        // gives alpha the fit's mean and sd (e(alpha) is far from linear here).
        let rest = Parameter { name: "contact.damping.restitution".into(), low: 0.2, high: 0.95, scale: Scale::Linear };
        let pr = prior(fit([0.5, -2.7], [0.05, 0.01]), rest, true);
        let (m, s) = moments(&pr, &alpha_from_restitution);
        assert!((m - 0.5).abs() < 1e-4 && (s / 0.05 - 1.0).abs() < 1e-3, "{m} {s}");
        // ln v_c0 +- 0.2 on a surface energy linear in gamma: ln v_c0 keeps the fit's.
        let f = fit([0.5, -2.7], [0.05, 0.2]);
        let g = f.surface_energy(-2.7, 1e7);
        let gamma =
            Parameter { name: "contact.surface_energy".into(), low: g / 4.0, high: g * 4.0, scale: Scale::Linear };
        let pr = prior(f.clone(), gamma, false);
        let (m, s) = moments(&pr, &|x| f.ln_v_c0(x, 1e7));
        assert!((m + 2.7).abs() < 1e-3 && (s / 0.2 - 1.0).abs() < 1e-2, "{m} {s}");
    }
}
