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
