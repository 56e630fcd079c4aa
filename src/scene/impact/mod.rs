//! Two-body normal impact, particle-wall or head-on particle-particle, solved as a
//! one-dimensional problem in the overlap (model.md §2, §6).
//!
//! # Method
//!
//! In the scales of [`crate::contact::jkr`] (overlap `a0^2/R`, force `F_C`, velocity
//! `V = sqrt(F_C a0^2 / (R m*))`, time `a0^2 / (R V)`) the impact is universal:
//!
//! `d^2 g(x) / dt^2 = -f(x) - 2 alpha x dg/dt`
//!
//! with `g`, `f` the scaled overlap and force and `x = ah^(1/2)`; the damping term is
//! `eta_N = alpha sqrt(m* (4/3) E a)` scaled (`2 alpha x`). It depends on `alpha`, the
//! break rule and `v / V` only: self-similarity (model.md §5) holds by construction.
//!
//! The contact radius `x`, not the overlap, is the state: with the Sundman-type
//! independent variable `s`, `dt/ds = g'(x)`, the system
//!
//! `dx/ds = v`, `dv/ds = g'(x) (-f(x) - 2 alpha x v)`, `dt/ds = g'(x)`
//!
//! (`v` the scaled approach velocity `d delta / dt`) is polynomial in `x`: no quartic
//! solve in the loop, and no square-root singularity of `F(delta)` at the Marshall
//! break, where `g'(x) = 0`. It is integrated with the classical fourth-order
//! Runge-Kutta method (global order 4) with step
//! `h_s = h / (1 + (12 + 8 alpha) x^4 + |v| / x)`, which keeps the number of steps per
//! impact about constant over speeds (the `s`-frequency of the Hertzian part grows as
//! `12 x^4`; the last term limits the relative change of `x` in one step). Free flight is analytic: the integration
//! starts at first touch (`delta = 0`, snap-in to `x = (2/3)^(1/3)`).
//!
//! The maximum overlap (`v = 0`) and the separation (`x = x_break`, moving apart) are
//! located inside their steps by an Illinois root search on the RK4 step length.
//! It ends either at separation, or as soon as
//! the particle provably cannot escape: the mechanical energy `v^2/2 + u(x)` is at
//! or below the pull-off work `u(x_break)` (damping only removes energy) and the
//! first compression is over. A step cap guards against a defect and is an error,
//! never a result. So is energy growth beyond [`ENERGY_GROWTH_LIMIT`] (the mechanical
//! energy has no source) and any non-finite state: a too large step is diagnosed, not
//! reported as numbers.

//!
//! Batches of impacts in parallel: [`batch`]; the sticking-velocity search: [`sticking`];
//! the non-adhesive limit (surface energy 0, damped Hertz): [`hertz`].

pub mod batch;
pub mod hertz;
pub mod root;
pub mod sticking;

use crate::contact::jkr::{self, BreakRule};
use crate::contact::{Damping, Pair, Particle, Partner};
use crate::error::{check, Error, InvalidParam, Result};
use serde::{Deserialize, Serialize};

/// Largest allowed growth of the mechanical energy in an impact, as a fraction of
/// `max(initial energy, pull-off work)`: energy has no source, so growth beyond
/// integration error means the step is too large, and the impact fails with a diagnosis.
pub const ENERGY_GROWTH_LIMIT: f64 = 1e-3;

/// Fixed-step integrator settings (the step is dimensionless, see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Integrator {
    /// Step parameter `h`: `h_s = h / (1 + (12 + 8 alpha) x^4 + |v| / x)`. Default 0.2
    /// (about 40-50 steps per impact, `|e - e_exact| < 1e-5`; see docs/performance.md).
    pub step: f64,
    /// Safety cap on steps per impact; reaching it is an error. Default 10^7.
    pub max_steps: u64,
}

impl Default for Integrator {
    fn default() -> Self {
        Self { step: 0.2, max_steps: 10_000_000 }
    }
}

impl Integrator {
    /// An integrator with step parameter `step` (field `step`, in (0, 1]).
    pub fn with_step(step: f64) -> Result<Self, InvalidParam> {
        if !(step.is_finite() && step > 0.0 && step <= 1.0) {
            return Err(InvalidParam::new("step", step, "in (0, 1]"));
        }
        Ok(Self { step, ..Self::default() })
    }
}

/// Result of one impact in scaled units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScaledImpact {
    /// Restitution coefficient `v_out / v_in` (0 when stuck).
    pub e: f64,
    /// Whether the particle stays attached.
    pub stuck: bool,
    /// Largest `x = ah^(1/2)` reached (the maximum overlap is `g(x_max)`).
    pub x_max: f64,
    /// Scaled time from first touch to separation (or to the proof of sticking).
    pub time: f64,
    /// Runge-Kutta steps taken (the root search inside the last step not counted).
    pub steps: u64,
}

#[inline(always)]
fn rhs(a2: f64, c: f64, x: f64, v: f64) -> (f64, f64, f64) {
    let x3 = x * x * x;
    let gp = 4.0 * x3 - 2.0 / 3.0;
    let f = 4.0 * x3 * (x3 - 1.0);
    (v, gp * (-f - a2 * x * v - c), gp)
}

/// One classical RK4 step of length `h` from `(x, v, t)`, with a constant extra
/// scaled load `c` resisting the approach (0 in the normal impact).
#[inline(always)]
fn rk4(a2: f64, c: f64, x: f64, v: f64, t: f64, h: f64) -> (f64, f64, f64) {
    root::rk4_step(|x, v| rhs(a2, c, x, v), (x, v, t), h)
}

/// Scaled mechanical energy `v^2/2 + u(x)`.
#[inline(always)]
fn energy(x: f64, v: f64) -> f64 {
    0.5 * v * v + jkr::scaled_energy(x)
}

/// Solve one impact in scaled form: damping `alpha >= 0`, break rule, scaled
/// incident speed `v_hat > 0` (see the module docs).
///
/// ```
/// use jkrdem::contact::BreakRule;
/// use jkrdem::scene::impact::{scaled_impact, Integrator};
/// let r = scaled_impact(0.0, BreakRule::Marshall, 2.0, &Integrator::default()).unwrap();
/// let vc0 = (2.0 * BreakRule::Marshall.scaled_pull_off_work()).sqrt();
/// assert!((r.e - (1.0 - (vc0 / 2.0f64).powi(2)).sqrt()).abs() < 1e-6);
/// ```
pub fn scaled_impact(alpha: f64, rule: BreakRule, v_hat: f64, integ: &Integrator) -> Result<ScaledImpact> {
    scaled_impact_with(alpha, rule, v_hat, integ, &mut ())
}

/// What rides along the normal integration: called with the scaled states
/// `(x, v, t)` before and after every accepted Runge-Kutta step, the last one ending at
/// the located separation. The oblique impact integrates its tangential motion here;
/// the normal impact passes `()`, which does nothing, so the normal arithmetic is the
/// same either way.
pub trait StepHook {
    /// One step from `y0` to `y1`.
    fn step(&mut self, y0: (f64, f64, f64), y1: (f64, f64, f64));

    /// An extra scaled load (in units of `F_C`) resisting the approach, held over the
    /// next step: the centrifugal load `m* u^2 / (rho F_C)` of a particle pair whose
    /// line of centres turns (the oblique particle-particle impact). Default 0.
    #[inline(always)]
    fn normal_load(&self) -> f64 {
        0.0
    }

    /// Scaled energy (units `F_C a0^2 / R`) that the hook's motion could still give
    /// the normal motion on its way out: added to the mechanical energy in the proof
    /// of sticking. Default 0.
    #[inline(always)]
    fn escape_energy(&self) -> f64 {
        0.0
    }
}

impl StepHook for () {
    #[inline(always)]
    fn step(&mut self, _: (f64, f64, f64), _: (f64, f64, f64)) {}
}

/// [`scaled_impact`] with a [`StepHook`] called along the way.
pub fn scaled_impact_with<H: StepHook>(
    alpha: f64,
    rule: BreakRule,
    v_hat: f64,
    integ: &Integrator,
    hook: &mut H,
) -> Result<ScaledImpact> {
    let a2 = 2.0 * alpha;
    let xb = rule.x_break();
    let w_break = rule.scaled_pull_off_work();
    let omega = 12.0 + 8.0 * alpha;
    let (mut x, mut v, mut t) = (jkr::X_SNAP, v_hat, 0.0);
    let mut x_max = x;
    let mut steps = 0u64;
    let e0 = energy(x, v);
    let e_limit = e0 + ENERGY_GROWTH_LIMIT * e0.max(w_break);
    let mut stuck = e0 + hook.escape_energy() <= w_break;
    let mut load_work = 0.0;
    loop {
        if stuck && v <= 0.0 {
            return Ok(ScaledImpact { e: 0.0, stuck: true, x_max, time: t, steps });
        }
        if steps >= integ.max_steps {
            return Err(Error::Scene(format!(
                "impact at v/V = {v_hat} (alpha = {alpha}) did not end within max_steps = {}",
                integ.max_steps
            )));
        }
        let x2 = x * x;
        let h = integ.step / (1.0 + omega * x2 * x2 + v.abs() / x);
        let c = hook.normal_load();
        let (xn, vn, tn) = rk4(a2, c, x, v, t, h);
        steps += 1;
        if v > 0.0 && vn <= 0.0 {
            // Maximum of x inside the step: where v = 0.
            let (_, ym) = locate((a2, c), (x, v, t), h, v, vn, |y| y.1);
            x_max = x_max.max(ym.0).max(x).max(xn);
        }
        if vn < 0.0 && xn <= xb {
            let (_, yb) = locate((a2, c), (x, v, t), h, x - xb, xn - xb, |y| y.0 - xb);
            hook.step((x, v, t), yb);
            return Ok(ScaledImpact { e: -yb.1 / v_hat, stuck: false, x_max, time: yb.2, steps });
        }
        if v < 0.0 && vn >= 0.0 {
            // A minimum of x inside the step: the break may lie before it (a turning point
            // at or beyond x_break, possible where the break force is not zero, `lammps`).
            let (sm, ym) = locate((a2, c), (x, v, t), h, v, vn, |y| y.1);
            if ym.0 <= xb {
                let (_, yb) = locate((a2, c), (x, v, t), sm, x - xb, ym.0 - xb, |y| y.0 - xb);
                hook.step((x, v, t), yb);
                let e = (-yb.1).max(0.0) / v_hat;
                return Ok(ScaledImpact { e, stuck: false, x_max, time: yb.2, steps });
            }
        }
        hook.step((x, v, t), (xn, vn, tn));
        if c != 0.0 {
            // The extra load's work on the normal motion, out of the energy balance.
            load_work += c * (jkr::scaled_overlap(xn) - jkr::scaled_overlap(x));
        }
        (x, v, t) = (xn, vn, tn);
        let en = energy(x, v);
        if !en.is_finite() {
            return Err(Error::Scene(format!(
                "non-finite state in impact at v/V = {v_hat} after {steps} steps: the step h = {} is too large",
                integ.step
            )));
        }
        if en + load_work > e_limit {
            return Err(Error::Scene(format!(
                "energy grew by {:.3e} of the initial energy without a source (limit {ENERGY_GROWTH_LIMIT:e}) in impact at v/V = {v_hat}: the step h = {} is too large",
                (en + load_work - e0) / e0.max(w_break),
                integ.step
            )));
        }
        if !stuck && en + hook.escape_energy() <= w_break {
            stuck = true;
        }
    }
}

/// Locate the zero of `z(rk4(y0, sigma))` inside the step `(0, h]`, where `z` changes
/// sign from `z0` (at 0) to `z1` (at `h`): Illinois method on the RK4 step length, so
/// the located state is a fourth-order solution. Returns the step length and the state there.
fn locate(
    (a2, c): (f64, f64),
    y0: (f64, f64, f64),
    h: f64,
    z0: f64,
    z1: f64,
    z: impl Fn((f64, f64, f64)) -> f64,
) -> (f64, (f64, f64, f64)) {
    let (x0, v0, t0) = y0;
    let at = |s: f64| {
        let y = rk4(a2, c, x0, v0, t0, s);
        (y, z(y))
    };
    root::illinois(h, z0, z1, 60, 1e-14, at, |y, fs| fs.abs() <= 1e-15 * (1.0 + y.0.abs() + y.1.abs()))
}

/// The largest overlap / particle radius \[-\] an impact may reach and stay inside the
/// contact model (JKR is a small-strain theory; beyond half a radius the geometry of
/// the contact is meaningless).
pub const MAX_OVERLAP_RATIO: f64 = 0.5;

/// One dimensional impact problem: a particle and its partner with a contact law.
/// Precomputes the scales that map the universal scaled problem to SI units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ImpactModel {
    /// The particle.
    pub particle: Particle,
    /// What it hits.
    pub partner: Partner,
    /// Effective pair quantities.
    pub pair: Pair,
    /// Damping coefficient `alpha` \[-\].
    pub alpha: f64,
    /// Break rule.
    pub rule: BreakRule,
    /// Velocity scale `V = sqrt(F_C a0^2 / (R m*))` \[m/s\] (0 in the Hertz limit, as the
    /// two scales below).
    pub velocity_scale: f64,
    /// Time scale `a0^2 / (R V)` \[s\].
    pub time_scale: f64,
    /// Overlap scale `a0^2 / R` \[m\].
    pub overlap_scale: f64,
}

/// One impact's observables (SI units). For a particle partner, velocities are
/// relative velocities.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Impact {
    /// Incident normal (relative) speed \[m/s\].
    pub v_in: f64,
    /// Rebound speed \[m/s\] (0 when stuck).
    pub v_out: f64,
    /// Restitution coefficient `v_out / v_in`.
    pub e: f64,
    /// Whether the particle stays attached.
    pub stuck: bool,
    /// Largest overlap \[m\].
    pub max_overlap: f64,
    /// Time from first touch to separation, or to the proof of sticking \[s\].
    pub contact_time: f64,
    /// Integration steps.
    pub steps: u64,
}

impl ImpactModel {
    /// A checked impact model; errors name the field.
    ///
    /// ```
    /// use jkrdem::contact::{BreakRule, Damping, Particle, Partner};
    /// use jkrdem::scene::impact::{ImpactModel, Integrator};
    /// let p = Particle::new(5e-6, 2500.0, 7e10, 0.17).unwrap();
    /// let m = ImpactModel::new(p, Partner::RigidWall, 0.05, Damping::Alpha(0.0), BreakRule::Marshall).unwrap();
    /// let r = m.impact(2.0 * m.undamped_sticking_velocity(), &Integrator::default()).unwrap();
    /// assert!((r.e - 0.75f64.sqrt()).abs() < 1e-4);
    /// ```
    pub fn new(
        particle: Particle,
        partner: Partner,
        surface_energy: f64,
        damping: Damping,
        rule: BreakRule,
    ) -> Result<Self, InvalidParam> {
        let pair = Pair::new(&particle, &partner, surface_energy)?;
        let alpha = damping.alpha()?;
        if pair.surface_energy == 0.0 {
            // The Hertz limit: no JKR scales (they are all 0); see [`hertz`].
            let k = 4.0 / 3.0 * pair.youngs * pair.radius.sqrt();
            if !(k.is_finite() && k > 0.0 && pair.mass.is_finite() && pair.mass > 0.0) {
                return Err(InvalidParam::new(
                    "radius, density, youngs",
                    format!("{:e} m, {:e} kg/m^3, {:e} Pa", particle.radius, particle.density, particle.youngs),
                    "values whose Hertz stiffness and mass are finite and > 0 in double precision",
                ));
            }
            if alpha > hertz::ALPHA_MAX {
                return Err(InvalidParam::new(
                    "damping",
                    alpha,
                    format!(
                        "alpha in [0, {}] at surface energy 0 (restitution down to about 2e-5; a more damped Hertz contact creeps apart and above about 2.185 never releases the particle)",
                        hertz::ALPHA_MAX
                    ),
                ));
            }
            return Ok(Self {
                particle,
                partner,
                pair,
                alpha,
                rule,
                velocity_scale: 0.0,
                time_scale: 0.0,
                overlap_scale: 0.0,
            });
        }
        let overlap_scale = pair.a0().powi(2) / pair.radius;
        let velocity_scale = (pair.pull_off_force() * overlap_scale / pair.mass).sqrt();
        let time_scale = overlap_scale / velocity_scale;
        if ![overlap_scale, velocity_scale, time_scale].iter().all(|s| s.is_finite() && *s > 0.0) {
            return Err(InvalidParam::new(
                "radius, density, youngs, surface_energy",
                format!(
                    "{:e} m, {:e} kg/m^3, {:e} Pa, {:e} J/m^2",
                    particle.radius, particle.density, particle.youngs, surface_energy
                ),
                "values whose JKR scales (overlap, speed, time) are finite and > 0 in double precision",
            ));
        }
        Ok(Self { particle, partner, pair, alpha, rule, velocity_scale, time_scale, overlap_scale })
    }

    /// Whether this is the non-adhesive (Hertz) limit, surface energy exactly 0: impacts
    /// are then integrated by [`hertz`] (in the overlap: the JKR variable `x = (a/a0)^(1/2)`
    /// is undefined at `a0 = 0`), never stick, and the JKR scales
    /// (`velocity_scale`, `time_scale`, `overlap_scale`) are 0. A tiny `gamma > 0` takes
    /// the JKR path, whose scales are checked in [`ImpactModel::new`].
    pub fn is_hertz(&self) -> bool {
        self.pair.surface_energy == 0.0
    }

    /// The undamped sticking velocity `v_c0 = sqrt(2 W / m*)` \[m/s\] of this rule
    /// (model.md §6; `3.279 gamma^(5/6) rho^(-1/2) R^(-5/6) E^(-1/3)` for `marshall`
    /// and a wall); 0 in the Hertz limit.
    pub fn undamped_sticking_velocity(&self) -> f64 {
        (2.0 * self.rule.scaled_pull_off_work()).sqrt() * self.velocity_scale
    }

    /// The largest overlap of an elastic, non-adhesive, undamped (Hertz) impact at `v`
    /// \[m\]: `delta_H = (15 m* v^2 / (16 E* R^(1/2)))^(2/5)` (model.md §1 quantities). An
    /// adhesive impact overlaps a little more; damping, a little less.
    ///
    /// ```
    /// use jkrdem::prelude::*;
    /// let p = Particle::new(5e-6, 2500.0, 7e10, 0.17).unwrap();
    /// let m = ImpactModel::new(p, Partner::RigidWall, 1e-9, Damping::Alpha(0.0), BreakRule::Marshall).unwrap();
    /// let i = m.impact(10.0, &Integrator::default()).unwrap();
    /// assert!((i.max_overlap / m.hertz_max_overlap(10.0) - 1.0).abs() < 1e-3);
    /// ```
    pub fn hertz_max_overlap(&self, v: f64) -> f64 {
        let p = &self.pair;
        (15.0 * p.mass * v * v / (16.0 * p.youngs * p.radius.sqrt())).powf(0.4)
    }

    /// The overlap scale of the Hertz impact at speed `v` \[m\] ([`hertz`]):
    /// `delta_s = (m* v^2 / k)^(2/5)`, `k = (4/3) E* R^(1/2)`.
    pub fn hertz_overlap_scale(&self, v: f64) -> f64 {
        let p = &self.pair;
        let k = 4.0 / 3.0 * p.youngs * p.radius.sqrt();
        (p.mass * v * v / k).powf(0.4)
    }

    /// Refuse speeds whose impact would overlap more than [`MAX_OVERLAP_RATIO`] of the
    /// particle radius (by the Hertz estimate): outside the small-strain contact model.
    pub fn check_speed(&self, field: &str, v: f64) -> Result<f64, InvalidParam> {
        let v = check::positive(field, v)?;
        let ratio = self.hertz_max_overlap(v) / self.particle.radius;
        if ratio.is_nan() || ratio > MAX_OVERLAP_RATIO {
            return Err(InvalidParam::new(
                field,
                v,
                format!(
                    "speeds whose overlap stays below {MAX_OVERLAP_RATIO} radii (this one: {ratio:.3} radii by the Hertz estimate; below about {:.3e} m/s)",
                    self.max_valid_speed()
                ),
            ));
        }
        Ok(v)
    }

    /// The speed at which the Hertz overlap reaches [`MAX_OVERLAP_RATIO`] radii \[m/s\].
    pub fn max_valid_speed(&self) -> f64 {
        let p = &self.pair;
        let d = MAX_OVERLAP_RATIO * self.particle.radius;
        (d.powf(2.5) * 16.0 * p.youngs * p.radius.sqrt() / (15.0 * p.mass)).sqrt()
    }

    /// Solve one impact at incident speed `v_in` \[m/s\] (field `velocity`, > 0): the JKR
    /// integration, or the damped Hertz one ([`hertz`]) at surface energy 0.
    pub fn impact(&self, v_in: f64, integ: &Integrator) -> Result<Impact> {
        let v_in = check::positive("velocity", v_in)?;
        if self.is_hertz() {
            let delta_s = self.hertz_overlap_scale(v_in);
            let r = hertz::scaled_hertz(self.alpha, integ)?;
            return Ok(Impact {
                v_in,
                v_out: r.e * v_in,
                e: r.e,
                stuck: false,
                max_overlap: r.y_max * delta_s,
                contact_time: r.time * delta_s / v_in,
                steps: r.steps,
            });
        }
        let r = scaled_impact(self.alpha, self.rule, v_in / self.velocity_scale, integ)?;
        let v_out = r.e * v_in;
        Ok(Impact {
            v_in,
            v_out,
            e: r.e,
            stuck: r.stuck,
            max_overlap: jkr::scaled_overlap(r.x_max) * self.overlap_scale,
            contact_time: r.time * self.time_scale,
            steps: r.steps,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Silica against a rigid wall (docs/model.md §6 conventions: `E` effective).
    fn silica(gamma: f64) -> ImpactModel {
        let p = Particle::new(5e-6, 2500.0, 7e10, 0.17).unwrap();
        ImpactModel::new(p, Partner::RigidWall, gamma, Damping::Alpha(0.0), BreakRule::Marshall).unwrap()
    }

    #[test]
    fn undamped_rebound_keeps_all_but_the_pull_off_work() {
        // Scaled problem, alpha = 0: e = sqrt(1 - (v_c0 / v)^2), v_c0 = sqrt(2 W).
        let integ = Integrator::default();
        let vc0 = (2.0 * BreakRule::Marshall.scaled_pull_off_work()).sqrt();
        for k in [1.2, 2.0, 5.0] {
            let r = scaled_impact(0.0, BreakRule::Marshall, k * vc0, &integ).unwrap();
            let e = (1.0 - 1.0 / (k * k)).sqrt();
            assert!(!r.stuck && (r.e - e).abs() < 2e-4, "v = {k} v_c0: e = {} vs {e}", r.e);
        }
        assert!(scaled_impact(0.0, BreakRule::Marshall, 0.9 * vc0, &integ).unwrap().stuck);
    }

    #[test]
    fn undamped_sticking_velocity_is_the_closed_form() {
        // v_c0 = 3.279 gamma^(5/6) rho^(-1/2) R^(-5/6) E^(-1/3) (model.md §6, 4 digits).
        let m = silica(0.05);
        let closed = 3.279 * 0.05f64.powf(5.0 / 6.0) / 2500f64.sqrt() / 5e-6f64.powf(5.0 / 6.0) / m.pair.youngs.cbrt();
        let v = m.undamped_sticking_velocity();
        assert!((v / closed - 1.0).abs() < 2e-4, "{v} vs {closed}");
    }

    #[test]
    fn hertz_limit_is_elastic_with_the_hertz_contact_time() {
        // gamma = 0, alpha = 0: e = 1, t = 2.87 (m*^2 / (R* E*^2 v))^(1/5), the largest
        // overlap delta_H; in SI units through the model's scales.
        let m = silica(0.0);
        assert!(m.is_hertz() && m.undamped_sticking_velocity() == 0.0);
        let v = 0.7;
        let i = m.impact(v, &Integrator::default()).unwrap();
        assert!(!i.stuck && (i.e - 1.0).abs() < 1e-6, "e = {}", i.e);
        let p = &m.pair;
        let t = (p.mass.powi(2) / (p.radius * p.youngs.powi(2) * v)).powf(0.2);
        assert!((i.contact_time / (2.8683 * t) - 1.0).abs() < 1e-4, "{} vs {}", i.contact_time, 2.87 * t);
        assert!((i.max_overlap / m.hertz_max_overlap(v) - 1.0).abs() < 1e-6);
    }
}
