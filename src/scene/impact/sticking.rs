//! The sticking velocity: the incident speed above which the particle rebounds.

use crate::contact::BreakRule;
use crate::error::{Error, InvalidParam, Result};
use crate::scene::impact::{scaled_impact, ImpactModel, Integrator};

/// Default relative tolerance of the sticking-velocity search.
pub const DEFAULT_REL_TOL: f64 = 1e-6;

/// Scaled sticking velocity `v_s / V` for damping `alpha` and break rule `rule`.
///
/// Bracketing from the undamped value `sqrt(2 W)` (always stuck: damping only raises
/// the sticking velocity), doubling until a rebound, then bisection on stuck/rebound
/// to `hi - lo <= rel_tol * hi`. Returns the midpoint of the final bracket.
///
/// ```
/// use jkrdem::contact::BreakRule;
/// use jkrdem::scene::impact::sticking::scaled_sticking_velocity;
/// use jkrdem::scene::impact::Integrator;
/// // Undamped, it is the analytic sqrt(2 W) up to the integration error (~1e-6).
/// let v = scaled_sticking_velocity(0.0, BreakRule::Marshall, &Integrator::default(), 1e-8).unwrap();
/// assert!((v / (2.0 * BreakRule::Marshall.scaled_pull_off_work()).sqrt() - 1.0).abs() < 2e-6);
/// ```
pub fn scaled_sticking_velocity(alpha: f64, rule: BreakRule, integ: &Integrator, rel_tol: f64) -> Result<f64> {
    let mut lo = (2.0 * rule.scaled_pull_off_work()).sqrt();
    let mut hi = lo;
    let rebounds = |v: f64| -> Result<bool> { Ok(!scaled_impact(alpha, rule, v, integ)?.stuck) };
    let mut k = 0;
    loop {
        hi *= 2.0;
        if rebounds(hi)? {
            break;
        }
        lo = hi;
        k += 1;
        if k > 60 {
            return Err(Error::Scene(format!("no rebound found for alpha = {alpha}")));
        }
    }
    while hi - lo > rel_tol * hi {
        let mid = 0.5 * (lo + hi);
        if rebounds(mid)? {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Ok(0.5 * (lo + hi))
}

/// The answer to a sticking-velocity question at surface energy 0: there is none.
/// The field is `surface_energy` (callers rename it to their flag or key).
pub fn no_sticking_without_adhesion() -> InvalidParam {
    InvalidParam::new(
        "surface_energy",
        0,
        "> 0 [J/m^2] for a sticking velocity: without adhesion (the Hertz limit) every impact rebounds, so there is none",
    )
}

/// Sticking velocity \[m/s\] of an impact model. In the Hertz limit (surface energy
/// 0, [`ImpactModel::is_hertz`]) there is none: an error from
/// [`no_sticking_without_adhesion`] (exit code 2).
pub fn sticking_velocity(model: &ImpactModel, integ: &Integrator, rel_tol: f64) -> Result<f64> {
    if model.is_hertz() {
        return Err(no_sticking_without_adhesion().into());
    }
    Ok(scaled_sticking_velocity(model.alpha, model.rule, integ, rel_tol)? * model.velocity_scale)
}

/// Damping factor `v_s(alpha) / v_c0`: how much damping raises the sticking velocity
/// above the undamped one (a function of `alpha` and the break rule only).
pub fn damping_factor(alpha: f64, rule: BreakRule, integ: &Integrator, rel_tol: f64) -> Result<f64> {
    Ok(scaled_sticking_velocity(alpha, rule, integ, rel_tol)? / (2.0 * rule.scaled_pull_off_work()).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::{Damping, Particle, Partner};

    #[test]
    fn undamped_marshall_sticks_below_the_closed_form_v_c0() {
        // v_c0 = 3.279 gamma^(5/6) rho^(-1/2) R^(-5/6) E^(-1/3), E effective (model.md §6).
        let (gamma, rho, r) = (0.05, 2500.0, 5e-6);
        let p = Particle::new(r, rho, 7e10, 0.17).unwrap();
        let m = ImpactModel::new(p, Partner::RigidWall, gamma, Damping::Alpha(0.0), BreakRule::Marshall).unwrap();
        let integ = Integrator::default();
        let v = sticking_velocity(&m, &integ, 1e-7).unwrap();
        let closed = 3.279 * gamma.powf(5.0 / 6.0) / rho.sqrt() / r.powf(5.0 / 6.0) / m.pair.youngs.cbrt();
        assert!((v / closed - 1.0).abs() < 2e-4, "{v} vs {closed}");
        assert!((v / m.undamped_sticking_velocity() - 1.0).abs() < 1e-5);
        assert!((damping_factor(0.0, BreakRule::Marshall, &integ, 1e-7).unwrap() - 1.0).abs() < 1e-5);
    }

    #[test]
    fn damping_raises_the_sticking_velocity_and_hertz_has_none() {
        let integ = Integrator::default();
        let f: Vec<f64> =
            [0.1, 0.3].iter().map(|&a| damping_factor(a, BreakRule::Marshall, &integ, 1e-6).unwrap()).collect();
        assert!(f[0] > 1.0 && f[1] > f[0], "{f:?}");
        let p = Particle::new(5e-6, 2500.0, 7e10, 0.17).unwrap();
        let hertz = ImpactModel::new(p, Partner::RigidWall, 0.0, Damping::Alpha(0.0), BreakRule::Marshall).unwrap();
        assert_eq!(
            sticking_velocity(&hertz, &integ, 1e-6).unwrap_err().to_string(),
            crate::Error::from(no_sticking_without_adhesion()).to_string()
        );
    }
}
