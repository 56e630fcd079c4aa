//! The measurement file: restitution against impact speed (docs/fit.md).
//!
//! Format: CSV with header `v_in,e` or `v_in,e,e_sd`; `v_in` the normal incident
//! speed \[m/s\] (> 0), `e` the restitution coefficient \[-\] in `[0, 1]` (`e = 0`: the
//! particle stuck), `e_sd` its standard deviation \[-\] (> 0). Lines starting with `#`
//! are comments; one of them may give a measured sticking velocity \[m/s\] and its
//! standard deviation as `# v_stick = 1.2 +- 0.1`.

use crate::error::{Error, InvalidParam, Result};
use crate::io::table::parse_numeric;
use serde::Serialize;
use std::path::Path;

/// A measured value with its standard deviation (same units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Measured {
    /// The value.
    pub value: f64,
    /// Its standard deviation (> 0).
    pub sd: f64,
}

/// Measured restitution data, validated (see the module docs).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FitData {
    /// Incident speeds \[m/s\], each > 0.
    pub v_in: Vec<f64>,
    /// Restitution coefficients \[-\] in `[0, 1]`; 0 marks a stuck particle.
    pub e: Vec<f64>,
    /// Standard deviations of `e` \[-\], if given.
    pub e_sd: Option<Vec<f64>>,
    /// A measured sticking velocity \[m/s\] with its standard deviation, if given.
    pub v_stick: Option<Measured>,
    /// Where the data came from (file name), for messages.
    pub source: String,
}

/// The text of a data file, or `Error::Input` naming it (exit code 2).
pub(crate) fn read_text(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|e| Error::Input(format!("cannot read data file {}: {e}", path.display())))
}

/// Number of fitted parameters (`alpha`, `ln v_c0`).
pub const N_PARAMS: usize = 2;

impl FitData {
    /// Read and validate a data file (module docs). Malformed files and unusable
    /// data are `Error::Input` or `Error::Param` (exit code 2).
    pub fn read(path: &Path) -> Result<Self> {
        Self::parse(&read_text(path)?, &path.display().to_string())
    }

    /// Parse and validate data-file text; `source` names it in messages.
    ///
    /// ```
    /// use jkrdem::study::fit::FitData;
    /// let d = FitData::parse("# v_stick = 0.5 +- 0.05\nv_in,e\n1,0.5\n2,0.7\n4,0.8\n", "x").unwrap();
    /// assert_eq!(d.v_stick.unwrap().value, 0.5);
    /// assert!(FitData::parse("v_in,e\n1,1.5\n2,0.5\n", "x").is_err());
    /// ```
    pub fn parse(text: &str, source: &str) -> Result<Self> {
        let table = parse_numeric(text, source)?;
        let h: Vec<&str> = table.header.iter().map(String::as_str).collect();
        let with_sd = match h.as_slice() {
            ["v_in", "e"] => false,
            ["v_in", "e", "e_sd"] => true,
            _ => {
                return Err(Error::Input(format!(
                    "{source}: header must be 'v_in,e' or 'v_in,e,e_sd', found '{}'",
                    h.join(",")
                )))
            }
        };
        let ncol = if with_sd { 3 } else { 2 };
        let mut v_in = Vec::new();
        let mut e = Vec::new();
        let mut sd = Vec::new();
        for (i, r) in table.rows.iter().enumerate() {
            if r.len() != ncol {
                return Err(Error::Input(format!("{source}: row {} has {} fields, expected {ncol}", i + 1, r.len())));
            }
            v_in.push(r[0]);
            e.push(r[1]);
            if with_sd {
                sd.push(r[2]);
            }
        }
        let v_stick = parse_v_stick(text, source)?;
        Self::new(v_in, e, with_sd.then_some(sd), v_stick, source)
    }

    /// Validated data from columns. Refuses (with a message naming the row): fewer
    /// informative points than parameters, all points stuck, `e` outside `[0, 1]`,
    /// speeds not positive, `e_sd` not positive, and a sticking velocity
    /// inconsistent with the points (a rebound more than 3 sd below it, or a stuck
    /// point more than 3 sd above it).
    pub fn new(
        v_in: Vec<f64>,
        e: Vec<f64>,
        e_sd: Option<Vec<f64>>,
        v_stick: Option<Measured>,
        source: &str,
    ) -> Result<Self> {
        for (i, &v) in v_in.iter().enumerate() {
            if !(v.is_finite() && v > 0.0) {
                return Err(
                    InvalidParam::new(format!("{source}: v_in (row {})", i + 1), v, "finite and > 0 (m/s)").into()
                );
            }
        }
        for (i, &x) in e.iter().enumerate() {
            if !(x.is_finite() && (0.0..=1.0).contains(&x)) {
                return Err(InvalidParam::new(format!("{source}: e (row {})", i + 1), x, "in [0, 1]").into());
            }
        }
        if let Some(s) = &e_sd {
            for (i, &x) in s.iter().enumerate() {
                if !(x.is_finite() && x > 0.0) {
                    return Err(
                        InvalidParam::new(format!("{source}: e_sd (row {})", i + 1), x, "finite and > 0").into()
                    );
                }
            }
        }
        if let Some(m) = v_stick {
            if !(m.value.is_finite() && m.value > 0.0) {
                return Err(InvalidParam::new("v_stick", m.value, "finite and > 0 (m/s)").into());
            }
            if !(m.sd.is_finite() && m.sd > 0.0) {
                return Err(InvalidParam::new("v_stick sd", m.sd, "finite and > 0 (m/s)").into());
            }
        }
        let d = Self { v_in, e, e_sd, v_stick, source: source.to_string() };
        d.validate()?;
        Ok(d)
    }

    fn validate(&self) -> Result<()> {
        let src = &self.source;
        let n = self.v_in.len();
        let rebounds = self.n_rebound();
        let informative = rebounds + usize::from(self.v_stick.is_some());
        if n == 0 {
            return Err(Error::Input(format!("{src}: no data rows (a header only): at least 2 rows of v_in,e")));
        }
        if rebounds == 0 {
            return Err(Error::Input(format!(
                "{src}: all {n} points are stuck (e = 0): the data carry no restitution to fit"
            )));
        }
        if informative < N_PARAMS {
            return Err(Error::Input(format!(
                "{src}: {n} points ({rebounds} rebounds{}) are fewer than the {N_PARAMS} fitted \
                 parameters (alpha, v_c0): at least {N_PARAMS} rebounds, or one rebound and a \
                 measured v_stick, are needed",
                if self.v_stick.is_some() { ", plus v_stick" } else { "" }
            )));
        }
        if self.e_sd.is_none() && self.n_obs() <= N_PARAMS {
            return Err(Error::Input(format!(
                "{src}: without an e_sd column the noise is estimated from the residuals, which \
                 needs more observations ({}) than parameters ({N_PARAMS})",
                self.n_obs()
            )));
        }
        if let Some(m) = self.v_stick {
            let lo = m.value - 3.0 * m.sd;
            let hi = m.value + 3.0 * m.sd;
            for (i, (&v, &e)) in self.v_in.iter().zip(&self.e).enumerate() {
                if e > 0.0 && v < lo {
                    return Err(Error::Input(format!(
                        "{src}: measured v_stick = {} +- {} m/s is inconsistent with the points: \
                         row {} rebounds (e = {e}) at v_in = {v} m/s, more than 3 sd below it",
                        m.value,
                        m.sd,
                        i + 1
                    )));
                }
                if e == 0.0 && v > hi {
                    return Err(Error::Input(format!(
                        "{src}: measured v_stick = {} +- {} m/s is inconsistent with the points: \
                         row {} sticks at v_in = {v} m/s, more than 3 sd above it",
                        m.value,
                        m.sd,
                        i + 1
                    )));
                }
            }
        }
        Ok(())
    }

    /// Number of points with a rebound (`e > 0`).
    pub fn n_rebound(&self) -> usize {
        self.e.iter().filter(|&&e| e > 0.0).count()
    }

    /// Number of observations in the fit: the points plus the sticking velocity if measured.
    pub fn n_obs(&self) -> usize {
        self.v_in.len() + usize::from(self.v_stick.is_some())
    }

    /// Standard deviation of point `i` (1 when the file gives none: unit weights).
    pub fn sd(&self, i: usize) -> f64 {
        self.e_sd.as_ref().map_or(1.0, |s| s[i])
    }

    /// Largest speed at which a particle stuck \[m/s\] (`None` if none stuck).
    pub fn largest_stuck(&self) -> Option<f64> {
        self.v_in.iter().zip(&self.e).filter(|p| *p.1 == 0.0).map(|p| *p.0).reduce(f64::max)
    }

    /// Smallest speed with a rebound \[m/s\].
    pub fn smallest_rebound(&self) -> f64 {
        self.v_in.iter().zip(&self.e).filter(|p| *p.1 > 0.0).map(|p| *p.0).fold(f64::INFINITY, f64::min)
    }

    /// Render as a data file with the given header comment lines (without `# `).
    pub fn to_csv(&self, comments: &[String]) -> String {
        let mut s = String::new();
        for c in comments {
            s.push_str(&format!("# {c}\n"));
        }
        if let Some(m) = self.v_stick {
            s.push_str(&format!("# v_stick = {:.6e} +- {:.6e}\n", m.value, m.sd));
        }
        s.push_str(if self.e_sd.is_some() { "v_in,e,e_sd\n" } else { "v_in,e\n" });
        for i in 0..self.v_in.len() {
            s.push_str(&format!("{:.6e},{:.6}", self.v_in[i], self.e[i]));
            if let Some(sd) = &self.e_sd {
                s.push_str(&format!(",{:.6}", sd[i]));
            }
            s.push('\n');
        }
        s
    }
}

/// Find a `# v_stick = VALUE +- SD` comment line (units m/s).
fn parse_v_stick(text: &str, source: &str) -> Result<Option<Measured>> {
    let mut found = None;
    for line in text.lines() {
        let Some(c) = line.trim_start().strip_prefix('#') else {
            continue;
        };
        let Some(rest) = c.trim_start().strip_prefix("v_stick") else {
            continue;
        };
        let bad = || {
            Error::Input(format!("{source}: cannot read '{}': expected '# v_stick = VALUE +- SD' (m/s)", line.trim()))
        };
        let rest = rest.trim_start().strip_prefix('=').ok_or_else(bad)?;
        let (v, sd) = rest.split_once("+-").ok_or_else(bad)?;
        let value: f64 = v.trim().parse().map_err(|_| bad())?;
        let sd: f64 = sd.trim().parse().map_err(|_| bad())?;
        if found.is_some() {
            return Err(Error::Input(format!("{source}: more than one '# v_stick' line")));
        }
        found = Some(Measured { value, sd });
    }
    Ok(found)
}
