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
//! depend on the speed. Classical RK4 with a fixed step `h / 100` (`h` the
//! [`Integrator`] step parameter: about 1600 steps per impact at the default 0.2; the
//! scaled contact time is about 3.2). The maximum overlap (`y' = 0`) and the separation
//! (`y = 0`, moving apart) are located inside their steps by an Illinois search on the
//! RK4 step length; beyond `y = 0` the force is zero (free flight). No contact sticks:
//! without adhesion nothing holds the particle. A contact so heavily damped that it
//! has not separated by scaled time [`MAX_SCALED_TIME`] is an error naming the
//! damping (the overlap then creeps back to zero, never releasing the particle at a
//! finite speed), as is energy growth beyond [`super::ENERGY_GROWTH_LIMIT`].

use super::{Integrator, ENERGY_GROWTH_LIMIT};
use crate::error::{Error, Result};

/// The scaled time (units `delta_s / v`, the undamped contact time being about 3.22)
/// within which a damped Hertz contact must separate.
pub const MAX_SCALED_TIME: f64 = 1000.0;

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

#[inline(always)]
fn rhs(alpha: f64, y: f64, v: f64) -> (f64, f64) {
    let p = y.max(0.0);
    let s = p.sqrt();
    (v, -p * s - alpha * s.sqrt() * v)
}

#[inline(always)]
fn rk4(alpha: f64, y: f64, v: f64, h: f64) -> (f64, f64) {
    let (k1y, k1v) = rhs(alpha, y, v);
    let (k2y, k2v) = rhs(alpha, y + 0.5 * h * k1y, v + 0.5 * h * k1v);
    let (k3y, k3v) = rhs(alpha, y + 0.5 * h * k2y, v + 0.5 * h * k2v);
    let (k4y, k4v) = rhs(alpha, y + h * k3y, v + h * k3v);
    let w = h / 6.0;
    (y + w * (k1y + 2.0 * (k2y + k3y) + k4y), v + w * (k1v + 2.0 * (k2v + k3v) + k4v))
}

/// Scaled energy `v^2/2 + (2/5) y^(5/2)` (units `m* v_in^2`).
#[inline(always)]
fn energy(y: f64, v: f64) -> f64 {
    let p = y.max(0.0);
    0.5 * v * v + 0.4 * p * p * p.sqrt()
}

/// Zero of `z(rk4(y0, s))` for `s` in `(0, h]`, `z` going from `z0` to `z1`: Illinois
/// on the step length. Returns `(s, state)`.
fn locate(alpha: f64, y0: (f64, f64), h: f64, z0: f64, z1: f64, z: impl Fn((f64, f64)) -> f64) -> (f64, (f64, f64)) {
    let (mut lo, mut flo) = (0.0, z0);
    let (mut hi, mut fhi) = (h, z1);
    let mut side = 0i8;
    let mut best = (h, rk4(alpha, y0.0, y0.1, h));
    for _ in 0..80 {
        if flo == fhi {
            break;
        }
        let s = (lo * fhi - hi * flo) / (fhi - flo);
        let y = rk4(alpha, y0.0, y0.1, s);
        best = (s, y);
        let fs = z(y);
        if fs == 0.0 || (hi - lo) <= 1e-15 * h {
            break;
        }
        if (fs > 0.0) == (flo > 0.0) {
            lo = s;
            flo = fs;
            if side == 1 {
                fhi *= 0.5;
            }
            side = 1;
        } else {
            hi = s;
            fhi = fs;
            if side == -1 {
                flo *= 0.5;
            }
            side = -1;
        }
        if fs.abs() <= 1e-16 {
            break;
        }
    }
    best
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
    let h = integ.step / 100.0;
    let (mut y, mut v, mut t) = (0.0f64, 1.0f64, 0.0f64);
    let mut y_max = 0.0f64;
    let mut steps = 0u64;
    let e_limit = 0.5 * (1.0 + ENERGY_GROWTH_LIMIT);
    loop {
        if steps >= integ.max_steps || t > MAX_SCALED_TIME {
            return Err(Error::Simulation(format!(
                "a Hertz (surface energy 0) impact with damping alpha = {alpha} did not separate within {MAX_SCALED_TIME} contact-time units ({steps} steps): the contact is overdamped, the overlap creeps back without releasing the particle; use a smaller damping"
            )));
        }
        let (yn, vn) = rk4(alpha, y, v, h);
        steps += 1;
        if v > 0.0 && vn <= 0.0 {
            let (_, ym) = locate(alpha, (y, v), h, v, vn, |s| s.1);
            y_max = y_max.max(ym.0).max(y).max(yn);
        }
        if vn < 0.0 && yn <= 0.0 && t > 0.0 {
            let (s, ys) = locate(alpha, (y, v), h, y, yn, |s| s.0);
            return Ok(ScaledHertz { e: (-ys.1).max(0.0), y_max, time: t + s, steps });
        }
        (y, v, t) = (yn, vn, t + h);
        let en = energy(y, v);
        if !en.is_finite() || en > e_limit {
            return Err(Error::Simulation(format!(
                "energy grew without a source in a Hertz impact (alpha = {alpha}): the step h = {} is too large",
                integ.step
            )));
        }
        if v > 0.0 || y > 0.0 {
            y_max = y_max.max(y);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn undamped_hertz_is_elastic_with_the_closed_form_contact_time() {
        let r = scaled_hertz(0.0, &Integrator::default()).unwrap();
        assert!((r.e - 1.0).abs() < 1e-6, "e = {}", r.e);
        // t_c = 2.94367 (m/k)^(2/5) v^(-1/5) = 2.94367 (5/4)^(... ) in these units:
        // t_c v / delta_s with delta_s = (m v^2/k)^(2/5) is 2.943 67 exactly.
        assert!((r.time / 2.943_67 - 1.0).abs() < 1e-4, "t = {}", r.time);
    }

    #[test]
    fn damping_lowers_restitution_monotonically() {
        let integ = Integrator::default();
        let e: Vec<f64> = [0.1, 0.3, 0.6].iter().map(|&a| scaled_hertz(a, &integ).unwrap().e).collect();
        assert!(e[0] < 1.0 && e[1] < e[0] && e[2] < e[1], "{e:?}");
    }

    #[test]
    fn halving_the_step_changes_the_damped_restitution_below_1e_7() {
        let a = scaled_hertz(0.4, &Integrator::default()).unwrap().e;
        let b = scaled_hertz(0.4, &Integrator::with_step(0.1).unwrap()).unwrap().e;
        assert!((a - b).abs() < 1e-7, "{a} vs {b}");
    }
}
