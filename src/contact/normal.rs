//! The dimensional JKR normal law of one pair (model.md §2), for the 3D engines,
//! total at surface energy 0 (the Hertz limit).
//!
//! The law is written in a length unit `a_u` and a force unit `F_u = E a_u^3 / (3 R)`,
//! with `x = (a / a_u)^(1/2)` and the adhesion number `c = (a0 / a_u)^(3/2)`:
//!
//! - overlap `delta = (a_u^2 / R) (x^4 - (2/3) c x)`
//! - elastic force `F_ne = 4 F_u x^3 (x^3 - c)`
//!
//! With adhesion (`gamma > 0`) `a_u = a0`, so `c = 1`, `F_u = F_C` and these are the
//! JKR forms of [`super::jkr`] exactly (`E a0^3 / (3 R) = 3 pi gamma R`). At
//! `gamma = 0` (`a0 = F_C = 0`) the law takes `c = 0` and the fixed unit
//! `a_u =` [`HERTZ_LENGTH_UNIT`](super::params::HERTZ_LENGTH_UNIT) `R`: `delta = a^2 / R`, `F_ne = (4/3) E a^3 / R
//! = (4/3) E R^(1/2) delta^(3/2)`, Hertz; the contact forms and breaks at `delta = 0`
//! (no neck). No other value of `c` is used.

use super::jkr;
use super::law;
use super::params::NormalLaw;

/// The state of an attached contact at one overlap.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NormalContact {
    /// Contact radius in the law's length unit, `ah = a / a_u` \[-\] (`a / a0` with adhesion).
    pub ah: f64,
    /// Contact radius `a` \[m\].
    pub a: f64,
    /// Elastic normal force `F_ne`, repulsive positive \[N\].
    pub force: f64,
    /// Damping coefficient `eta_N` [kg/s]; the damping force is `-eta_N v_n`.
    pub eta: f64,
}

/// The kernels of the normal law: the branch solve, the stored energy and the attached
/// contact at an overlap (the law's numbers and its constructor: [`NormalLaw::new`]).
impl NormalLaw {
    /// The attached-branch solve at scaled overlap `d = delta / overlap_scale`: `x` with
    /// `x^4 - (2/3) c x = d` ([`jkr::branch_x`] with adhesion; `d^(1/4)` for `d >= 0`
    /// without), or `None` below the end of the branch.
    #[inline(always)]
    pub fn branch_x(&self, d: f64) -> Option<f64> {
        if self.adhesive {
            jkr::branch_x(d)
        } else {
            (d >= 0.0).then(|| d.sqrt().sqrt())
        }
    }

    /// Scaled stored energy `U / (F_u a_u^2 / R)` at `x`, zero at first touch
    /// (`delta = 0`): [`jkr::scaled_energy`] with adhesion, `(8/5) x^10` without
    /// (`U = (8/15) E R^(1/2) delta^(5/2)`).
    #[inline]
    pub fn scaled_energy(&self, x: f64) -> f64 {
        if self.adhesive {
            jkr::scaled_energy(x)
        } else {
            let x5 = x * x * x * x * x;
            1.6 * x5 * x5
        }
    }

    /// Overlap \[m\] at which an existing contact is lost (negative): `-delta_C` for
    /// `marshall`, the overlap of the force minimum for `lammps`; 0 without adhesion.
    pub fn break_overlap(&self) -> f64 {
        self.scaled_break() * self.overlap_scale
    }

    /// Whether a new contact forms at overlap `delta` \[m\]: on approach at `delta >= 0`.
    #[inline]
    pub fn forms(&self, delta: f64) -> bool {
        delta >= 0.0
    }

    /// The attached contact at overlap `delta` \[m\], or `None` where it is lost
    /// (`delta` below [`NormalLaw::break_overlap`]).
    #[inline]
    pub fn attached(&self, delta: f64) -> Option<NormalContact> {
        let x = self.branch_x(delta / self.overlap_scale)?;
        if x < self.x_break() {
            return None;
        }
        let c = law::normal(self.force_unit, self.adhesion(), self.length_unit, self.eta_scale, x);
        Some(NormalContact { ah: c.ah, a: c.a, force: c.force, eta: c.eta })
    }
}

#[cfg(test)]
mod tests {
    use crate::contact::{BreakRule, NormalLaw, Pair, Particle, Partner};
    use std::f64::consts::PI;

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    fn pair(gamma: f64) -> Pair {
        let p = Particle::new(5e-6, 2500.0, 7e10, 0.17).unwrap();
        Pair::new(&p, &Partner::wall(2e11, 0.3).unwrap(), gamma).unwrap()
    }

    /// The dimensional JKR relations at contact radius `a` (model.md §2 with `w = 2 gamma`):
    /// `delta = a^2/R - (4 pi gamma a / E)^(1/2)`,
    /// `F_ne = 4 E a^3 / (3 R) - (16 pi gamma E a^3)^(1/2)`,
    /// `eta_N = alpha (m* (4/3) E a)^(1/2)`; the law, given the overlap, returns that `a`
    /// and that force (relative 1e-12: a few roundings of the solve and of the terms,
    /// away from the cancellation at `a = a0`).
    #[test]
    fn the_law_is_the_dimensional_jkr_relation_between_overlap_radius_and_force() {
        let gamma = 0.05;
        let pr = pair(gamma);
        let (r, e) = (pr.radius, pr.youngs);
        let law = NormalLaw::new(&pr, 0.3, BreakRule::Marshall);
        assert!(law.adhesive() && law.adhesion() == 1.0);
        assert_eq!((law.pull_off_force(), law.a0()), (pr.pull_off_force(), pr.a0()));
        for ah in [0.45, 0.7, 0.8, 1.5, 3.0, 10.0] {
            let a = ah * pr.a0();
            let delta = a * a / r - (4.0 * PI * gamma * a / e).sqrt();
            let c = law.attached(delta).unwrap();
            let f = 4.0 * e * a.powi(3) / (3.0 * r) - (16.0 * PI * gamma * e * a.powi(3)).sqrt();
            assert!(rel(c.a, a) < 1e-12 && rel(c.ah, ah) < 1e-12, "ah = {ah}: {}", c.ah);
            assert!(rel(c.force, f) < 1e-12, "ah = {ah}: {} vs {f}", c.force);
            let eta = 0.3 * (pr.mass * 4.0 / 3.0 * e * a).sqrt();
            assert!(rel(c.eta, eta) < 1e-12);
        }
    }

    /// Zero load at `a = a0` (overlap `a0^2 / (3 R)`); pull-off `-F_C = -3 pi gamma R` at
    /// the force minimum, where the `lammps` rule breaks; `marshall` breaks at
    /// `-delta_C` with `-5/9 F_C`; snap-in at `delta = 0` with `-8/9 F_C`.
    #[test]
    fn zero_load_radius_pull_off_force_and_break_points() {
        let gamma = 0.02;
        let pr = pair(gamma);
        let fc = 3.0 * PI * gamma * pr.radius;
        let a0 = (9.0 * PI * gamma * pr.radius.powi(2) / pr.youngs).cbrt();
        let m = NormalLaw::new(&pr, 0.0, BreakRule::Marshall);
        let c = m.attached(a0 * a0 / (3.0 * pr.radius)).unwrap();
        assert!(rel(c.a, a0) < 1e-12 && c.force.abs() < 1e-12 * fc, "{c:?}");
        assert!(rel(m.attached(0.0).unwrap().force, -8.0 / 9.0 * fc) < 1e-12);
        assert!(rel(m.break_overlap(), -pr.critical_overlap()) < 1e-12);
        // Just inside the branch end (exactly at it the solve may round below): the force
        // moves as the square root of the distance to that double root, 1e-12 of the
        // overlap giving ~2e-6 of the force.
        let inside = m.break_overlap() * (1.0 - 1e-12);
        assert!(rel(m.attached(inside).unwrap().force, -5.0 / 9.0 * fc) < 1e-5);
        assert!(m.attached(m.break_overlap() * (1.0 + 1e-9)).is_none());
        let l = NormalLaw::new(&pr, 0.0, BreakRule::Lammps);
        // The force is flat at its minimum: just inside, -F_C to rounding.
        let at_min = l.attached(l.break_overlap() * (1.0 - 1e-12)).unwrap();
        assert!(rel(at_min.force, -fc) < 1e-12, "{}", at_min.force / fc);
        assert!(l.break_overlap() > m.break_overlap() && l.attached(l.break_overlap() * 1.001).is_none());
        // The minimum: no overlap on the branch pulls harder than F_C.
        let mut worst = f64::INFINITY;
        for k in 1..=1000 {
            let d = m.break_overlap() * (1.0 - k as f64 / 1000.0);
            worst = worst.min(m.attached(d).unwrap().force);
        }
        assert!(worst >= -fc * (1.0 + 1e-12) && worst < -0.999 * fc, "{}", worst / fc);
        assert!(m.forms(0.0) && !m.forms(-1e-30));
    }

    /// At `gamma = 0` the law is Hertz: `F = (4/3) E R^(1/2) delta^(3/2)`, `a = (R delta)^(1/2)`,
    /// no neck; and JKR tends to it as the surface energy goes to 0.
    #[test]
    fn without_adhesion_the_law_is_hertz() {
        let pr = pair(0.0);
        let (r, e) = (pr.radius, pr.youngs);
        let law = NormalLaw::new(&pr, 0.2, BreakRule::Lammps);
        assert!(!law.adhesive() && law.adhesion() == 0.0 && law.pull_off_force() == 0.0);
        assert_eq!((law.break_overlap(), law.x_break(), law.scaled_break()), (0.0, 0.0, 0.0));
        for delta in [1e-12, 1e-10, 3e-9, 1e-7] {
            let c = law.attached(delta).unwrap();
            assert!(rel(c.force, 4.0 / 3.0 * e * r.sqrt() * delta.powf(1.5)) < 1e-12, "delta = {delta}");
            assert!(rel(c.a, (r * delta).sqrt()) < 1e-12);
            assert!(rel(c.eta, 0.2 * (pr.mass * 4.0 / 3.0 * e * c.a).sqrt()) < 1e-12);
        }
        assert_eq!(law.attached(0.0).unwrap().force, 0.0);
        assert!(law.attached(-1e-300).is_none());
        // JKR tends to it as gamma -> 0, at a fixed overlap.
        let delta = 1e-8;
        let hertz = law.attached(delta).unwrap().force;
        let mut last = f64::INFINITY;
        for gamma in [1e-2, 1e-4, 1e-6, 1e-8] {
            let jkr = NormalLaw::new(&pair(gamma), 0.2, BreakRule::Lammps).attached(delta).unwrap().force;
            let d = rel(jkr, hertz);
            assert!(jkr < hertz && d < last, "gamma = {gamma}: {d}");
            last = d;
        }
        assert!(last < 1e-4, "{last}");
    }

    #[test]
    fn scaled_energy_of_the_hertz_limit_is_the_hertz_energy() {
        let law = NormalLaw::new(&pair(0.0), 0.0, BreakRule::Marshall);
        // U = (8/15) E R^(1/2) delta^(5/2) = F_u (a_u^2 / R) (8/5) x^10 with x^4 = d.
        let pr = pair(0.0);
        let delta = 2e-9;
        let x = law.branch_x(delta / law.overlap_scale()).unwrap();
        let u = law.force_unit() * law.overlap_scale() * law.scaled_energy(x);
        assert!(rel(u, 8.0 / 15.0 * pr.youngs * pr.radius.sqrt() * delta.powf(2.5)) < 1e-12);
        assert!(law.branch_x(-1e-300).is_none());
    }
}
