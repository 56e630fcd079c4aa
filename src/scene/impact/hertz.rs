//! The non-adhesive limit of the impact (`gamma = 0`): the damped Hertz contact.
//!
//! At `gamma = 0` the JKR scales vanish (`a0 = 0`, `F_C = 0`) and the scaled JKR
//! variable `x = (a/a0)^(1/2)` of [`super::scaled_impact`] is undefined, so the impact
//! is integrated in the overlap directly:
//!
//! `m* d^2 delta / dt^2 = -(4/3) E* R*^(1/2) delta^(3/2) - eta_N d delta / dt`,
//! `eta_N = alpha sqrt(m* (4/3) E* a)`, `a = (R* delta)^(1/2)`,
//!
//! the JKR model's elastic force and damping law with `a0 -> 0` (model.md §2). With
//! `k = (4/3) E* R*^(1/2)`, the overlap scale `delta_s = (m* v^2 / k)^(2/5)` and the time
//! scale `delta_s / v` (`v` the incident speed) it reads
//!
//! `y'' = -y^(3/2) - alpha y^(1/4) y'`, `y(0) = 0`, `y'(0) = 1`,
//!
//! which depends on `alpha` only: the restitution of a damped Hertz impact does not
//! depend on the speed. As in the JKR integration the state is `x = y^(1/4)`
//! (`x^2` is the scaled contact radius) with the Sundman variable `s`, `dt/ds = 4 x^3`:
//!
//! `dx/ds = v`, `dv/ds = 4 x^3 (-x^6 - alpha x v)`, `dt/ds = 4 x^3`,
//!
//! polynomial, so free of the `y^(1/4)` singularity at first touch and separation that
//! would cost RK4 its order in `t`. Classical RK4 with the step
//! `h_s = (h/4) / (1 + (12 + 8 alpha) x^4)` (`h` the [`Integrator`] step parameter); the
//! undamped scaled contact time is 3.218. The maximum overlap (`y' = 0`) and the separation
//! (`y = 0`, moving apart) are located inside their steps by an Illinois search on the
//! RK4 step length; beyond `y = 0` the force is zero (free flight). No contact sticks:
//! without adhesion nothing holds the particle. A contact so heavily damped that it
//! has not separated by scaled time [`MAX_SCALED_TIME`] is an error naming the
//! damping (the overlap then creeps back to zero, never releasing the particle at a
//! finite speed), as is energy growth beyond [`super::ENERGY_GROWTH_LIMIT`].

use super::{Integrator, StepHook, ENERGY_GROWTH_LIMIT};
use crate::error::{Error, Result};

/// The scaled time (units `delta_s / v`, the undamped contact time being 3.218)
/// within which a damped Hertz contact must separate.
pub const MAX_SCALED_TIME: f64 = 1000.0;

/// The largest damping coefficient accepted at surface energy 0. Measured (bisection
/// with this integrator): the restitution falls from 0.0019 at `alpha = 2` to 6.8e-5 at
/// 2.125 and 5.6e-7 at 2.1847, and above about 2.1848 the contact never separates (the
/// overlap creeps back to zero); near that edge an impact costs 10^5-10^6 steps. 2.15
/// (restitution about 2e-5) keeps every impact cheap.
pub const ALPHA_MAX: f64 = 2.15;

/// Result of one Hertz impact in its scaled units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScaledHertz {
    /// Restitution `v_out / v_in`.
    pub e: f64,
    /// Largest scaled overlap `delta_max / delta_s`.
    pub y_max: f64,
    /// Scaled contact time `t_c v / delta_s`.
    pub time: f64,
    /// RK4 steps taken.
    pub steps: u64,
}

/// The right-hand side with a constant extra scaled load `c` (units `m* v^2 / delta_s`)
/// resisting the approach (0 in the normal impact).
#[inline(always)]
fn rhs(alpha: f64, c: f64, x: f64, v: f64) -> (f64, f64, f64) {
    let x3 = x * x * x;
    let gp = 4.0 * x3;
    (v, gp * (-x3 * x3 - alpha * x * v - c), gp)
}

/// One RK4 step of the scaled Hertz impact.
#[inline(always)]
fn rk4((alpha, c): (f64, f64), y: (f64, f64, f64), h: f64) -> (f64, f64, f64) {
    super::root::rk4_step(|x, v| rhs(alpha, c, x, v), y, h)
}

/// Scaled energy `v^2/2 + (2/5) y^(5/2)` (units `m* v_in^2`), `y = x^4`.
#[inline(always)]
fn energy(x: f64, v: f64) -> f64 {
    let x2 = x * x;
    let x4 = x2 * x2;
    0.5 * v * v + 0.4 * x4 * x4 * x2
}

/// Zero of `z(rk4(y0, s))` for `s` in `(0, h]`, `z` going from `z0` to `z1`: Illinois
/// on the step length. Returns the state there.
fn locate(
    alpha: (f64, f64),
    y0: (f64, f64, f64),
    h: f64,
    z0: f64,
    z1: f64,
    z: impl Fn((f64, f64, f64)) -> f64,
) -> (f64, f64, f64) {
    let at = |s: f64| {
        let y = rk4(alpha, y0, s);
        (y, z(y))
    };
    super::root::illinois(h, z0, z1, 80, 1e-15, at, |_, fs| fs.abs() <= 1e-16).1
}

/// One damped Hertz impact in scaled form (see the module docs): damping `alpha >= 0`.
///
/// ```
/// use jkrdem::scene::impact::{hertz::scaled_hertz, Integrator};
/// let r = scaled_hertz(0.0, &Integrator::default()).unwrap();
/// assert!((r.e - 1.0).abs() < 1e-6);                       // undamped: elastic
/// assert!((r.y_max - 1.25f64.powf(0.4)).abs() < 1e-6);     // (2/5) y^(5/2) = 1/2
/// ```
pub fn scaled_hertz(alpha: f64, integ: &Integrator) -> Result<ScaledHertz> {
    scaled_hertz_with(alpha, integ, &mut ())
}

/// [`scaled_hertz`] with a [`StepHook`] called with the scaled states `(x, v, t)`
/// (`x = y^(1/4)`, `v = dy/dt`, units of the module docs) before and after every step,
/// the last one ending at the located separation; its
/// [`StepHook::normal_load`] is in units of `m* v^2 / delta_s` (the oblique impact's
/// tangential motion rides along here at surface energy 0). With `()` the arithmetic
/// is that of [`scaled_hertz`].
pub fn scaled_hertz_with<H: StepHook>(alpha: f64, integ: &Integrator, hook: &mut H) -> Result<ScaledHertz> {
    let omega = 12.0 + 8.0 * alpha;
    let mut y = (0.0f64, 1.0f64, 0.0f64);
    let mut x_max = 0.0f64;
    let mut steps = 0u64;
    let e_limit = 0.5 * (1.0 + ENERGY_GROWTH_LIMIT);
    let mut load_work = 0.0;
    loop {
        if steps >= integ.max_steps || y.2 > MAX_SCALED_TIME {
            return Err(Error::Scene(format!(
                "a Hertz (surface energy 0) impact with damping alpha = {alpha} did not separate within {MAX_SCALED_TIME} contact-time units ({steps} steps): the contact is overdamped, the overlap creeps back without releasing the particle; use a smaller damping"
            )));
        }
        let x2 = y.0 * y.0;
        let h = 0.25 * integ.step / (1.0 + omega * x2 * x2);
        let c = hook.normal_load();
        let yn = rk4((alpha, c), y, h);
        steps += 1;
        if y.1 > 0.0 && yn.1 <= 0.0 {
            let ym = locate((alpha, c), y, h, y.1, yn.1, |s| s.1);
            x_max = x_max.max(ym.0).max(y.0).max(yn.0);
        }
        if yn.1 < 0.0 && yn.0 <= 0.0 && steps > 1 {
            let ys = locate((alpha, c), y, h, y.0, yn.0, |s| s.0);
            hook.step(y, ys);
            let y_max = (x_max * x_max) * (x_max * x_max);
            return Ok(ScaledHertz { e: (-ys.1).max(0.0), y_max, time: ys.2, steps });
        }
        hook.step(y, yn);
        if c != 0.0 {
            // The extra load's work on the normal motion, out of the energy balance.
            load_work += c * ((yn.0 * yn.0) * (yn.0 * yn.0) - (y.0 * y.0) * (y.0 * y.0));
        }
        y = yn;
        let en = energy(y.0, y.1) + load_work;
        if !en.is_finite() || en > e_limit {
            return Err(Error::Scene(format!(
                "energy grew without a source in a Hertz impact (alpha = {alpha}): the step h = {} is too large",
                integ.step
            )));
        }
        x_max = x_max.max(y.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn undamped_hertz_is_elastic_with_the_closed_form_contact_time() {
        let r = scaled_hertz(0.0, &Integrator::default()).unwrap();
        assert!((r.e - 1.0).abs() < 1e-6, "e = {}", r.e);
        // t_c v / delta_s = 2 int_0^y_max dy / (1 - (4/5) y^(5/2))^(1/2) = 3.218 07
        // (quadrature), i.e. 2.8683 (m*^2 / (R* E*^2 v))^(1/5).
        assert!((r.time / 3.218_07 - 1.0).abs() < 1e-5, "t = {}", r.time);
    }

    #[test]
    fn damping_lowers_restitution_monotonically() {
        let integ = Integrator::default();
        let e: Vec<f64> = [0.1, 0.3, 0.6].iter().map(|&a| scaled_hertz(a, &integ).unwrap().e).collect();
        assert!(e[0] < 1.0 && e[1] < e[0] && e[2] < e[1], "{e:?}");
    }

    #[test]
    fn the_most_damped_accepted_contact_still_rebounds_cheaply() {
        let r = scaled_hertz(ALPHA_MAX, &Integrator::default()).unwrap();
        assert!(r.e > 0.0 && r.e < 1e-4, "e = {}", r.e);
        assert!(r.steps < 200_000, "{} steps", r.steps);
        let capped = Integrator { max_steps: 2_000_000, ..Integrator::default() };
        assert!(scaled_hertz(2.19, &capped).is_err());
    }

    #[test]
    fn halving_the_step_changes_the_damped_restitution_below_1e_7() {
        let a = scaled_hertz(0.4, &Integrator::default()).unwrap().e;
        let b = scaled_hertz(0.4, &Integrator::with_step(0.1).unwrap()).unwrap().e;
        assert!((a - b).abs() < 1e-7, "{a} vs {b}");
    }
}
