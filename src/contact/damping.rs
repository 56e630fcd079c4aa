//! Normal viscous damping, model.md §2: `eta_N = alpha sqrt(m* k_N)`, `k_N = (4/3) E a`.

use crate::error::{check, InvalidParam};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Damping coefficient `alpha` \[-\] that gives Hertzian restitution `e` (model.md §2, *derived*):
/// `alpha = -sqrt(5) ln(e) / sqrt(pi^2 + ln(e)^2)`.
///
/// ```
/// use jkrdem::contact::damping::{alpha_from_restitution, restitution_from_alpha};
/// assert_eq!(alpha_from_restitution(1.0), 0.0);
/// let a = alpha_from_restitution(0.9);
/// assert!((restitution_from_alpha(a) - 0.9).abs() < 1e-14);
/// ```
pub fn alpha_from_restitution(e: f64) -> f64 {
    let l = e.ln();
    -(5f64.sqrt()) * l / (PI * PI + l * l).sqrt()
}

/// Hertzian restitution for damping coefficient `alpha` in `[0, sqrt(5))`; the inverse of
/// [`alpha_from_restitution`]: `ln e = -pi alpha / sqrt(5 - alpha^2)`. Returns 0 for `alpha >= sqrt(5)`.
pub fn restitution_from_alpha(alpha: f64) -> f64 {
    if alpha * alpha >= 5.0 {
        return 0.0;
    }
    (-PI * alpha / (5.0 - alpha * alpha).sqrt()).exp()
}

/// How the user specifies normal damping.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Damping {
    /// The damping coefficient `alpha >= 0` given directly.
    Alpha(f64),
    /// A target Hertzian restitution in (0, 1], turned into `alpha`.
    Restitution(f64),
}

impl Damping {
    /// The checked damping coefficient `alpha` (fields `damping` or `restitution`).
    ///
    /// ```
    /// use jkrdem::contact::damping::Damping;
    /// assert_eq!(Damping::Alpha(0.3).alpha().unwrap(), 0.3);
    /// assert!(Damping::Restitution(1.5).alpha().is_err());
    /// ```
    pub fn alpha(self) -> Result<f64, InvalidParam> {
        match self {
            Damping::Alpha(a) => check::non_negative("damping", a),
            Damping::Restitution(e) => Ok(alpha_from_restitution(check::restitution("restitution", e)?)),
        }
    }
}
