//! `--match sticking-velocity`: a law with Marshall's break at `-delta_C` written for
//! LAMMPS, which breaks at the tensile force peak. The normal impact is self-similar
//! (model.md §5): at fixed `alpha` the sticking velocity is `S(alpha, rule) V`, with
//! `V = sqrt(F_C (a0^2 / R) / m*) ∝ gamma^(5/6)`. So the surface energy
//! `gamma_L = gamma (S_marshall / S_lammps)^(6/5)` gives LAMMPS the same sticking
//! velocity; e(v) above it then differs a little (the break rules shape the
//! curve differently), and that residual is measured here and stated.

use super::coeffs::PairLaw;
use crate::contact::BreakRule;
use crate::error::{Error, Result};
use crate::scene::impact::sticking::scaled_sticking_velocity;
use crate::scene::impact::{scaled_impact, Integrator};
use serde::Serialize;

/// The surface energy change of a sticking-velocity match and what it leaves.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Matched {
    /// The law's own surface energy [J/m^2] (Marshall break).
    pub surface_energy: f64,
    /// The surface energy given to LAMMPS [J/m^2] (break at the force peak).
    pub lammps_surface_energy: f64,
    /// The sticking velocity both give \[m/s\].
    pub sticking_velocity: f64,
    /// LAMMPS's sticking velocity with the unchanged surface energy, over the target \[-\].
    pub unmatched_ratio: f64,
    /// Largest |e_lammps(v) - e_marshall(v)| over `v` in [v_s, 10 v_s] \[-\].
    pub max_restitution_difference: f64,
    /// The speed where it is largest, over `v_s` \[-\].
    pub at_speed_ratio: f64,
    /// |e_lammps - e_marshall| at 2 v_s \[-\].
    pub difference_at_twice: f64,
}

/// Scaled sticking velocity to the relative tolerance used here.
const REL_TOL: f64 = 1e-9;

/// The matched law: `law` (Marshall break) with the `lammps` rule and the surface
/// energy that keeps its sticking velocity, and the account of the match.
///
/// ```
/// use jkrdem::contact::{BreakRule, Pair, Particle, Resistance};
/// use jkrdem::peer::lammps::{coeffs::PairLaw, matching::match_sticking_velocity};
/// let p = Particle::new(5e-6, 2500.0, 7e10, 0.17).unwrap();
/// let law = PairLaw { pair: Pair::particles(&p, &p, 0.05).unwrap(), inertia: 1e-24, alpha: 0.0,
///     rule: BreakRule::Marshall, resistance: Resistance::default() };
/// let (l, m) = match_sticking_velocity(&law).unwrap();
/// assert_eq!(l.rule, BreakRule::Lammps);
/// // Undamped: W_marshall / W_lammps = (v ratio)^2, gamma as v^(6/5): about 1.42^(6/5).
/// assert!((m.lammps_surface_energy / 0.05 - m.unmatched_ratio.powf(-1.2)).abs() < 1e-6);
/// ```
pub fn match_sticking_velocity(law: &PairLaw) -> Result<(PairLaw, Matched)> {
    if law.rule != BreakRule::Marshall {
        return Err(Error::Input("--match sticking-velocity applies to a law with break_rule = \"marshall\"; this one breaks as LAMMPS does already".into()));
    }
    let integ = Integrator::default();
    let s_m = scaled_sticking_velocity(law.alpha, BreakRule::Marshall, &integ, REL_TOL)?;
    let s_l = scaled_sticking_velocity(law.alpha, BreakRule::Lammps, &integ, REL_TOL)?;
    let gamma = law.pair.surface_energy;
    let gamma_l = gamma * (s_m / s_l).powf(1.2);
    let v_scale = velocity_scale(law);
    let v_s = s_m * v_scale;
    // The matched LAMMPS law's velocity scale: V ∝ gamma^(5/6), so V_L = V s_m / s_l.
    let v_scale_l = v_scale * s_m / s_l;
    let (mut worst, mut at) = (0.0f64, 1.0f64);
    let de = |ratio: f64| -> Result<f64> {
        let v = ratio * v_s;
        let e_m = scaled_impact(law.alpha, BreakRule::Marshall, v / v_scale, &integ)?.e;
        let e_l = scaled_impact(law.alpha, BreakRule::Lammps, v / v_scale_l, &integ)?.e;
        Ok((e_l - e_m).abs())
    };
    for k in 0..=200 {
        let ratio = 10f64.powf(k as f64 / 200.0) * (1.0 + 1e-6);
        let d = de(ratio)?;
        if d > worst {
            worst = d;
            at = ratio;
        }
    }
    let mut matched = *law;
    matched.rule = BreakRule::Lammps;
    matched.pair.surface_energy = gamma_l;
    let m = Matched {
        surface_energy: gamma,
        lammps_surface_energy: gamma_l,
        sticking_velocity: v_s,
        unmatched_ratio: s_l / s_m,
        max_restitution_difference: worst,
        at_speed_ratio: at,
        difference_at_twice: de(2.0)?,
    };
    Ok((matched, m))
}

/// The velocity scale `V = sqrt(F_C (a0^2 / R) / m*)` \[m/s\] of the law's pair (the
/// scale of [`crate::scene::impact::ImpactModel`]).
pub fn velocity_scale(law: &PairLaw) -> f64 {
    let p = &law.pair;
    (p.pull_off_force() * p.a0().powi(2) / p.radius / p.mass).sqrt()
}

/// The sticking velocity \[m/s\] of a law, to relative tolerance 1e-9.
///
/// ```
/// use jkrdem::contact::{BreakRule, Pair, Particle, Partner, Resistance};
/// use jkrdem::peer::lammps::{coeffs::PairLaw, matching::sticking_velocity};
/// let p = Particle::new(5e-6, 2500.0, 7e10, 0.17).unwrap();
/// let law = PairLaw { pair: Pair::new(&p, &Partner::RigidWall, 0.05).unwrap(), inertia: 1e-24, alpha: 0.0,
///     rule: BreakRule::Marshall, resistance: Resistance::default() };
/// // Undamped, Marshall, a wall: 3.279 gamma^(5/6) rho^(-1/2) R^(-5/6) E^(-1/3) (model.md §6).
/// let e = 7e10 / (1.0 - 0.17f64 * 0.17);
/// let closed = 3.279 * 0.05f64.powf(5.0 / 6.0) / 2500f64.sqrt() / 5e-6f64.powf(5.0 / 6.0) / e.cbrt();
/// assert!((sticking_velocity(&law).unwrap() / closed - 1.0).abs() < 1e-3);
/// ```
pub fn sticking_velocity(law: &PairLaw) -> Result<f64> {
    Ok(scaled_sticking_velocity(law.alpha, law.rule, &Integrator::default(), REL_TOL)? * velocity_scale(law))
}

/// One impact of a law at incident speed `v` \[m/s\]: restitution (0 when stuck),
/// whether it stuck, contact time \[s\] (this model's accurate integrator).
pub fn law_impact(law: &PairLaw, v: f64) -> Result<(f64, bool, f64)> {
    let vs = velocity_scale(law);
    let r = scaled_impact(law.alpha, law.rule, v / vs, &Integrator::default())?;
    let time_scale = law.pair.a0().powi(2) / law.pair.radius / vs;
    Ok((if r.stuck { 0.0 } else { r.e }, r.stuck, r.time * time_scale))
}
