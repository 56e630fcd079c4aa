//! The energy budget of the system: kinetic (translation, rotation), gravitational,
//! and the elastic energy stored in the contacts (normal JKR springs from snap-in,
//! sliding, twisting and rolling springs).

use super::periodic::min_image;
use super::Engine;
use crate::contact::full::normal_energy;
use crate::contact::{ContactHistory, ContactLaw};

/// Energy budget of the system \[J\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Energy {
    /// Translational kinetic energy \[J\].
    pub translational: f64,
    /// Rotational kinetic energy \[J\].
    pub rotational: f64,
    /// Gravitational potential energy `m g z` \[J\].
    pub gravity: f64,
    /// Elastic energy of the normal JKR springs, from snap-in (see
    /// [`crate::contact::full::normal_energy`]) \[J\].
    pub normal_elastic: f64,
    /// Energy in the sliding, twisting and rolling springs at the current contact
    /// radius: `k_T |xi|^2 / 2 + (k_T a^2 / 2) phi^2 / 2 + k_R |zeta|^2 / (2 R)` \[J\].
    pub springs: f64,
}

impl Energy {
    /// The sum of all terms \[J\].
    pub fn total(&self) -> f64 {
        self.translational + self.rotational + self.gravity + self.normal_elastic + self.springs
    }
}

impl Engine {
    /// Kinetic energy (translation + rotation) \[J\].
    pub fn kinetic_energy(&self) -> f64 {
        (0..self.len()).map(|i| self.particle_kinetic_energy(i, true)).sum()
    }

    /// Translational kinetic energy \[J\].
    pub fn translational_energy(&self) -> f64 {
        (0..self.len()).map(|i| self.particle_kinetic_energy(i, false)).sum()
    }

    /// Kinetic energy of particle `i` \[J\]: `m v^2 / 2`, plus `I w^2 / 2` when
    /// `rotation`.
    pub fn particle_kinetic_energy(&self, i: usize, rotation: bool) -> f64 {
        let st = &self.state;
        if rotation {
            0.5 * (st.mass[i] * st.v[i].norm_squared() + st.inertia[i] * st.w[i].norm_squared())
        } else {
            0.5 * st.mass[i] * st.v[i].norm_squared()
        }
    }

    /// The energy budget \[J\].
    pub fn energy(&self) -> Energy {
        let st = &self.state;
        let mut e = Energy { translational: 0.0, rotational: 0.0, gravity: 0.0, normal_elastic: 0.0, springs: 0.0 };
        for i in 0..self.len() {
            e.translational += 0.5 * st.mass[i] * st.v[i].norm_squared();
            e.rotational += 0.5 * st.inertia[i] * st.w[i].norm_squared();
            e.gravity += st.mass[i] * self.cfg.gravity * st.x[i].z;
            let ws = &self.walls.slots[i];
            if self.walls.active[i] {
                let delta = st.r[i] - st.x[i].z;
                let law = &self.walls.laws[ws.law as usize];
                e.normal_elastic += normal_energy(law, delta).unwrap_or(0.0);
                e.springs += spring_energy(law, &ws.hist, delta);
            }
        }
        for (s, h) in self.list.slots.iter().zip(&self.list.hists).filter(|(s, _)| s.active) {
            let (i, j) = (s.i as usize, s.j as usize);
            let delta = st.r[i] + st.r[j] - min_image(st.x[j] - st.x[i], self.cfg.width).norm();
            let law = &self.list.laws[s.law as usize];
            e.normal_elastic += normal_energy(law, delta).unwrap_or(0.0);
            e.springs += spring_energy(law, h, delta);
        }
        e
    }
}

/// Spring energy of one contact \[J\] (see [`Energy::springs`]).
fn spring_energy(law: &ContactLaw, h: &ContactHistory, delta: f64) -> f64 {
    match law.normal.attached(delta) {
        None => 0.0,
        Some(c) => {
            let kt = law.tangential_stiffness(c.a);
            0.5 * kt * h.slide.norm_squared()
                + 0.25 * kt * c.a * c.a * h.twist * h.twist
                + 0.5 * law.rolling_stiffness(c.ah) * h.roll.norm_squared() / law.radius
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::dem::tests::{config, R};
    use crate::dem::Engine;
    use nalgebra::Vector3;

    /// The budget of a known state: `m v^2 / 2`, `I w^2 / 2` with `I = (2/5) m r^2`,
    /// `m g z`, no contact energy (relative 1e-12: sums of a few exact products).
    #[test]
    fn the_energy_of_free_particles_is_kinetic_and_gravitational() {
        let g = 9.81;
        let mut e = Engine::new(config(0.05, 0.0, g)).unwrap();
        let s = [
            (Vector3::new(R, R, 10.0 * R), Vector3::new(0.1, -0.2, 0.3), Vector3::new(1e3, 0.0, 0.0), R),
            (
                Vector3::new(5.0 * R, 5.0 * R, 20.0 * R),
                Vector3::new(0.0, 0.0, -0.5),
                Vector3::new(0.0, 2e3, -1e3),
                0.5 * R,
            ),
        ];
        let (mut kin, mut rot, mut pot) = (0.0, 0.0, 0.0);
        for (k, (x, v, w, r)) in s.iter().enumerate() {
            e.add(*x, *v, *r).unwrap();
            e.set_spin(k, *w);
            let m = e.mass(k);
            kin += 0.5 * m * v.norm_squared();
            rot += 0.5 * 0.4 * m * r * r * w.norm_squared();
            pot += m * g * x.z;
        }
        let b = e.energy();
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
        assert!(rel(b.translational, kin) < 1e-12 && rel(b.rotational, rot) < 1e-12 && rel(b.gravity, pot) < 1e-12);
        assert_eq!((b.normal_elastic, b.springs), (0.0, 0.0));
        assert!(rel(b.total(), kin + rot + pot) < 1e-12);
        assert!(rel(e.kinetic_energy(), kin + rot) < 1e-12 && rel(e.translational_energy(), kin) < 1e-12);
        assert!(rel(e.particle_kinetic_energy(1, false), 0.5 * e.mass(1) * 0.25) < 1e-12);
    }

    /// A sphere pressed on the wall without adhesion stores the Hertz energy
    /// `(8/15) E R^(1/2) delta^(5/2)` at its current overlap, and nothing in its
    /// tangential springs (it moves along z only).
    #[test]
    fn a_sphere_on_the_wall_stores_the_hertz_energy() {
        let mut e = Engine::new(config(0.0, 0.0, 0.0)).unwrap();
        e.add(Vector3::new(R, R, R * (1.0 - 1e-3)), Vector3::new(0.0, 0.0, -0.01), R).unwrap();
        e.advance(3, None).unwrap();
        assert_eq!(e.contact_count(), (0, 1));
        let delta = R - e.position(0).z;
        let p = e.config().particle;
        let youngs = p.youngs / (1.0 - p.poisson * p.poisson);
        let want = 8.0 / 15.0 * youngs * R.sqrt() * delta.powf(2.5);
        let b = e.energy();
        assert!((b.normal_elastic / want - 1.0).abs() < 1e-12, "{} vs {want}", b.normal_elastic);
        assert_eq!(b.springs, 0.0);
    }
}
