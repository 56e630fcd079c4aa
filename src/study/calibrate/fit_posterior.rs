//! A normal fit's posterior read from its output folder (`fit.json`, and the samples of
//! `posterior.csv` beside it) as a Gaussian in the fit's sampling coordinate
//! `theta = (alpha, ln v_c0)`, with the constants of the fitted pair that put
//! `ln v_c0 = ln C + (5/6) ln gamma - (1/3) ln E*` on a surface energy and a modulus
//! (docs/fit.md; used by `prior.rs`).

use crate::error::{Error, InvalidParam, Result};
use crate::io::FileRecord;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The fit's posterior, Gaussian in `(alpha, ln v_c0)`, and its pair's constants.
#[derive(Debug, Clone, Serialize)]
pub struct FitPosterior {
    /// Mean of `(alpha, ln v_c0)` (`v_c0` in m/s).
    pub mean: [f64; 2],
    /// Their covariance.
    pub covariance: [[f64; 2]; 2],
    /// Where they come from.
    pub source: String,
    /// `C` of `v_c0 = C gamma^(5/6) E*^(-1/3)` [m/s per J^(5/6) m^(-5/3) Pa^(-1/3)].
    pub prefactor: f64,
    /// The fitted pair's effective modulus `E*` \[Pa\] at the fit's chosen particle modulus.
    pub effective_modulus: f64,
    /// The fit's chosen particle modulus \[Pa\].
    pub youngs: f64,
    /// The fit's partner (`rigid_wall`, `wall`, `particle`).
    pub partner: String,
}

impl FitPosterior {
    /// `ln v_c0` of the fit's pair with surface energy `gamma` [J/m^2] at particle modulus
    /// `youngs` \[Pa\]: `ln C + (5/6) ln gamma - (1/3) ln(E*_fit youngs / E_fit)`.
    pub fn ln_v_c0(&self, gamma: f64, youngs: f64) -> f64 {
        self.prefactor.ln() + gamma.ln() * 5.0 / 6.0 - (self.effective_modulus * youngs / self.youngs).ln() / 3.0
    }

    /// The surface energy [J/m^2] that gives `ln v_c0` at particle modulus `youngs` \[Pa\].
    pub fn surface_energy(&self, ln_v: f64, youngs: f64) -> f64 {
        ((ln_v - self.prefactor.ln() + (self.effective_modulus * youngs / self.youngs).ln() / 3.0) * 1.2).exp()
    }

    /// The particle modulus \[Pa\] that gives `ln v_c0` at surface energy `gamma`.
    pub fn youngs_at(&self, ln_v: f64, gamma: f64) -> f64 {
        self.youngs / self.effective_modulus * (3.0 * (self.prefactor.ln() + gamma.ln() * 5.0 / 6.0 - ln_v)).exp()
    }

    /// The sd of coordinate `k`.
    pub fn sd(&self, k: usize) -> f64 {
        self.covariance[k][k].sqrt()
    }
}

/// A number of fit.json at `pointer`, or the refusal naming the field.
fn number(j: &serde_json::Value, pointer: &str, bad: &dyn Fn(String) -> Error) -> Result<f64> {
    j.pointer(pointer)
        .and_then(serde_json::Value::as_f64)
        .filter(|v| v.is_finite())
        .ok_or_else(|| bad(format!("no number {}", pointer.trim_start_matches('/').replace('/', "."))))
}

/// Read the fit's posterior from `path` (`written`: the path as the study file gives it).
pub fn read(path: &Path, written: &str) -> Result<(FitPosterior, FileRecord, Vec<PathBuf>)> {
    let allowed = "the fit.json of a kind = \"fit\" study's output folder (a normal fit: alpha and v_c0)";
    let bad = |why: String| Error::from(InvalidParam::new("prior", format!("\"{written}\" ({why})"), allowed));
    let bytes = std::fs::read(path).map_err(|e| bad(format!("cannot read {}: {e}", path.display())))?;
    let j: serde_json::Value = serde_json::from_slice(&bytes).map_err(|e| bad(format!("not JSON: {e}")))?;
    let job = j.pointer("/provenance/job").and_then(|v| v.as_str()).unwrap_or("");
    if job != "fit" || j.get("known").is_none() {
        return Err(bad(format!("written by job \"{job}\", not by a normal fit")));
    }
    let (prefactor, effective_modulus) =
        (number(&j, "/derived/prefactor", &bad)?, number(&j, "/derived/effective_modulus", &bad)?);
    let youngs = number(&j, "/known/particle/youngs", &bad)?;
    let partner = j.pointer("/known/partner/kind").and_then(|v| v.as_str()).unwrap_or("?").to_string();
    let mut files = vec![path.to_path_buf()];
    let (mean, covariance, source) = if j.get("posterior").is_some_and(|p| !p.is_null()) {
        let csv = path.with_file_name("posterior.csv");
        let t = crate::io::table::read_numeric(&csv).map_err(|e| bad(format!("its posterior samples: {e}")))?;
        let (ia, iv) = match (t.column("alpha"), t.column("v_c0")) {
            (Some(a), Some(v)) => (a, v),
            _ => return Err(bad(format!("{} has no alpha and v_c0 columns", csv.display()))),
        };
        let rows: Vec<[f64; 2]> =
            t.rows.iter().map(|r| [r[ia], r[iv].ln()]).filter(|r| r.iter().all(|v| v.is_finite())).collect();
        if rows.len() < 10 {
            return Err(bad(format!("{} holds {} usable samples (at least 10)", csv.display(), rows.len())));
        }
        files.push(csv.clone());
        let n = rows.len() as f64;
        let m = [rows.iter().map(|r| r[0]).sum::<f64>() / n, rows.iter().map(|r| r[1]).sum::<f64>() / n];
        let cv = |a: usize, b: usize| rows.iter().map(|r| (r[a] - m[a]) * (r[b] - m[b])).sum::<f64>() / (n - 1.0);
        (
            m,
            [[cv(0, 0), cv(0, 1)], [cv(1, 0), cv(1, 1)]],
            format!("{} MCMC samples of the fit (posterior.csv)", rows.len()),
        )
    } else if j.get("lsq").is_some_and(|p| !p.is_null()) {
        let m = [number(&j, "/lsq/alpha", &bad)?, number(&j, "/lsq/ln_v_c0", &bad)?];
        let c = |a: usize, b: usize| number(&j, &format!("/lsq/covariance/{a}/{b}"), &bad);
        (m, [[c(0, 0)?, c(0, 1)?], [c(1, 0)?, c(1, 1)?]], "the fit's least-squares covariance (it ran no MCMC)".into())
    } else {
        return Err(bad(
            "the fit has neither a posterior nor a least-squares covariance: run it with method = \"all\"".into(),
        ));
    };
    let c = covariance;
    if !(c[0][0] > 0.0 && c[1][1] > 0.0 && c[0][0] * c[1][1] - c[0][1] * c[1][0] > 0.0) {
        return Err(bad(format!("its covariance {c:?} is not positive definite")));
    }
    let fit = FitPosterior { mean, covariance, source, prefactor, effective_modulus, youngs, partner };
    Ok((fit, FileRecord::of_bytes(path, &bytes), files))
}
