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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_map_and_its_inverse_agree_and_are_monotone() {
        assert_eq!(alpha_from_restitution(1.0), 0.0);
        assert_eq!(restitution_from_alpha(0.0), 1.0);
        // ln e = -pi: alpha = sqrt(5) pi / sqrt(2 pi^2) = sqrt(5/2).
        assert!((alpha_from_restitution((-PI).exp()) - 2.5f64.sqrt()).abs() < 1e-15);
        let mut last = -1.0;
        for k in (1..=200).rev() {
            let e = k as f64 / 200.0;
            let a = alpha_from_restitution(e);
            assert!(a > last && a < 5f64.sqrt(), "e = {e}: alpha = {a}");
            assert!((restitution_from_alpha(a) - e).abs() < 1e-14 * (1.0 + e), "e = {e}");
            last = a;
        }
        // e -> 0: alpha -> sqrt(5), where the inverse gives 0 (and above it).
        assert!((alpha_from_restitution(1e-300) - 5f64.sqrt()).abs() < 1e-3);
        assert_eq!(restitution_from_alpha(5f64.sqrt()), 0.0);
        assert_eq!(restitution_from_alpha(3.0), 0.0);
    }

    /// The map is the restitution of the damped Hertz impact it is derived for
    /// (model.md §2): with `eta_N = alpha sqrt(m* (4/3) E a)`, in scaled units
    /// `s'' = -s^(3/2) - alpha s^(1/4) s'`, `s(0) = 0`, `s'(0) = 1`, and `e = -s'` when
    /// `s` returns to 0. RK4 at `h = 2e-4`; the error (dominated by the `s^(1/4)` at both
    /// ends and the linear end interpolation) was measured below 1e-6 at `h = 5e-4`.
    #[test]
    fn the_map_is_the_restitution_of_a_damped_hertz_impact() {
        let rhs = |alpha: f64, s: f64, v: f64| {
            let s = s.max(0.0);
            (v, -s * s.sqrt() - alpha * s.sqrt().sqrt() * v)
        };
        for e in [0.95, 0.7, 0.4, 0.15] {
            let alpha = alpha_from_restitution(e);
            let (mut s, mut v, h) = (0.0f64, 1.0f64, 2e-4);
            let got = loop {
                let k1 = rhs(alpha, s, v);
                let k2 = rhs(alpha, s + 0.5 * h * k1.0, v + 0.5 * h * k1.1);
                let k3 = rhs(alpha, s + 0.5 * h * k2.0, v + 0.5 * h * k2.1);
                let k4 = rhs(alpha, s + h * k3.0, v + h * k3.1);
                let sn = s + h / 6.0 * (k1.0 + 2.0 * (k2.0 + k3.0) + k4.0);
                let vn = v + h / 6.0 * (k1.1 + 2.0 * (k2.1 + k3.1) + k4.1);
                if sn < 0.0 && v < 0.0 {
                    break -(v + s / (s - sn) * (vn - v));
                }
                (s, v) = (sn, vn);
            };
            assert!((got - e).abs() < 1e-5, "e = {e}: impact gives {got}");
        }
    }

    #[test]
    fn damping_settings_are_checked() {
        assert_eq!(Damping::Alpha(0.0).alpha().unwrap(), 0.0);
        assert_eq!(Damping::Alpha(-0.1).alpha().unwrap_err().field, "damping");
        assert_eq!(Damping::Restitution(1.0).alpha().unwrap(), 0.0);
        assert_eq!(Damping::Restitution(0.5).alpha().unwrap(), alpha_from_restitution(0.5));
        for bad in [0.0, -0.5, 1.0 + 1e-12, f64::NAN] {
            assert_eq!(Damping::Restitution(bad).alpha().unwrap_err().field, "restitution");
        }
    }
}
