//! Thornton & Ning (1998, Powder Technol. 99:154) closed forms for the normal impact
//! of an elastic-plastic adhesive sphere: the pseudo-experiment that an elastic JKR +
//! viscous model cannot fit exactly.
//!
//! - adhesive sticking velocity `V_s = 1.84 (Gamma^5 / (rho^3 E*^2 R^5))^(1/6)`
//!   (`Gamma` the work of adhesion, `= 2 gamma`);
//! - yield velocity `V_y = 1.56 (p_y^5 / (E*^4 rho))^(1/2)`;
//! - plastic restitution, for `V > V_y`, with `r = V_y / V`, in the widely quoted form
//!   of their Eq. 44 (not checked against the original paper):
//!   `e_p = (6 sqrt(3) / 5)^(1/2) (1 - r^2 / 6)^(1/2) (r / (r + 2 sqrt(6/5 - r^2 / 5)))^(1/4)`,
//!   `e_p = 1` for `V <= V_y` (it is continuous there);
//! - combined: `1 - e^2 = (1 - e_p^2) + (1 - e_a^2)`, `e_a = sqrt(1 - (V_s / V)^2)`,
//!   i.e. `e^2 = e_p^2 - (V_s / V)^2`; stuck (`e = 0`) where that is `<= 0`.

use crate::error::{Error, Result};
use serde::Serialize;
use std::path::Path;

/// Thornton-Ning particle-wall properties (SI).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ThorntonNing {
    /// Particle radius `R` \[m\].
    pub radius: f64,
    /// Particle density `rho` [kg/m^3].
    pub density: f64,
    /// Effective modulus `E*` \[Pa\], `1/E* = (1 - nu_p^2)/E_p + (1 - nu_w^2)/E_w`.
    pub e_star: f64,
    /// Work of adhesion `Gamma` [J/m^2].
    pub work_of_adhesion: f64,
    /// Limiting contact (yield) pressure `p_y` \[Pa\].
    pub yield_pressure: f64,
}

impl ThorntonNing {
    /// Read the property table `af_on_si.csv` (columns `quantity,symbol,value,unit`,
    /// symbols `R, rho, E_p, nu_p, Gamma, p_y, E_w, nu_w`).
    pub fn from_property_table(path: &Path) -> Result<Self> {
        let text =
            std::fs::read_to_string(path).map_err(|e| Error::io(format!("cannot read {}", path.display()), e))?;
        let mut rdr = csv::ReaderBuilder::new().comment(Some(b'#')).trim(csv::Trim::All).from_reader(text.as_bytes());
        let mut vals = std::collections::HashMap::new();
        for rec in rdr.records() {
            let rec = rec.map_err(|e| Error::Input(format!("{}: {e}", path.display())))?;
            let (Some(sym), Some(v)) = (rec.get(1), rec.get(2)) else {
                continue;
            };
            let v: f64 = v.parse().map_err(|_| Error::Input(format!("{}: '{v}' is not a number", path.display())))?;
            vals.insert(sym.to_string(), v);
        }
        let get = |s: &str| {
            vals.get(s).copied().ok_or_else(|| Error::Input(format!("{}: symbol '{s}' missing", path.display())))
        };
        let e_star = 1.0 / ((1.0 - get("nu_p")?.powi(2)) / get("E_p")? + (1.0 - get("nu_w")?.powi(2)) / get("E_w")?);
        Ok(Self {
            radius: get("R")?,
            density: get("rho")?,
            e_star,
            work_of_adhesion: get("Gamma")?,
            yield_pressure: get("p_y")?,
        })
    }

    /// `V_s = 1.84 (Gamma^5 / (rho^3 E*^2 R^5))^(1/6)` \[m/s\].
    pub fn sticking_velocity(&self) -> f64 {
        1.84 * (self.work_of_adhesion.powi(5) / (self.density.powi(3) * self.e_star.powi(2) * self.radius.powi(5)))
            .powf(1.0 / 6.0)
    }

    /// `V_y = 1.56 (p_y^5 / (E*^4 rho))^(1/2)` \[m/s\].
    pub fn yield_velocity(&self) -> f64 {
        1.56 * (self.yield_pressure.powi(5) / (self.e_star.powi(4) * self.density)).sqrt()
    }

    /// Plastic restitution `e_p` \[-\] at speed `v` \[m/s\] (module docs).
    ///
    /// ```
    /// use jkrdem::study::fit::thornton_ning::ThorntonNing;
    /// let t = ThorntonNing { radius: 2.45e-6, density: 1350.0, e_star: 1.31e9, work_of_adhesion: 0.2, yield_pressure: 35.3e6 };
    /// assert!((t.plastic_restitution(t.yield_velocity()) - 1.0).abs() < 1e-3);
    /// assert!(t.plastic_restitution(100.0) < 0.3);
    /// ```
    pub fn plastic_restitution(&self, v: f64) -> f64 {
        let vy = self.yield_velocity();
        if v <= vy {
            return 1.0;
        }
        let r = vy / v;
        (6.0 * 3f64.sqrt() / 5.0).sqrt()
            * (1.0 - r * r / 6.0).sqrt()
            * (r / (r + 2.0 * (1.2 - r * r / 5.0).sqrt())).powf(0.25)
    }

    /// Restitution `e` \[-\] at speed `v` \[m/s\]: `e^2 = e_p^2 - (V_s/V)^2`, 0 if stuck.
    pub fn restitution(&self, v: f64) -> f64 {
        let ep = self.plastic_restitution(v);
        let s = self.sticking_velocity() / v;
        (ep * ep - s * s).max(0.0).sqrt()
    }

    /// The combined sticking velocity \[m/s\], where `e_p(V) = V_s / V` (bisection).
    pub fn combined_sticking_velocity(&self) -> f64 {
        let (mut lo, mut hi) = (self.sticking_velocity(), 1e3 * self.sticking_velocity());
        if self.restitution(hi) == 0.0 {
            return f64::INFINITY;
        }
        while hi - lo > 1e-12 * hi {
            let m = 0.5 * (lo + hi);
            if self.restitution(m) > 0.0 {
                hi = m;
            } else {
                lo = m;
            }
        }
        0.5 * (lo + hi)
    }
}
