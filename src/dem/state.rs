//! The particles as a structure of arrays: positions, velocities, spins, radii,
//! masses, inertia, the half-kick factors, forces and torques of the last evaluation,
//! displacements since the last neighbour rebuild, frozen and touched flags.
//!
//! The fields are visible inside [`crate::dem`] only (the integrator and the contact
//! parts borrow them side by side); outside, the engine's accessors read them.

use super::periodic::wrap;
use super::EngineConfig;
use crate::contact::Particle;
use nalgebra::Vector3;
use std::sync::atomic::{AtomicBool, Ordering};

/// The particles (index `i` in every array).
#[derive(Debug, Default)]
pub(super) struct State {
    /// Positions \[m\] (x, y wrapped into `[0, width)`).
    pub(super) x: Vec<Vector3<f64>>,
    /// Velocities \[m/s\].
    pub(super) v: Vec<Vector3<f64>>,
    /// Angular velocities \[rad/s\].
    pub(super) w: Vec<Vector3<f64>>,
    /// Radii \[m\].
    pub(super) r: Vec<f64>,
    /// Masses \[kg\].
    pub(super) mass: Vec<f64>,
    /// Moments of inertia \[kg m^2\].
    pub(super) inertia: Vec<f64>,
    /// Half-kick factors `(dt/2) / m` \[s/kg\] and `(dt/2) / I` \[s/(kg m^2)\].
    pub(super) kick: Vec<(f64, f64)>,
    /// Forces \[N\] (after an evaluation: its sums; after a drift: gravity).
    pub(super) f: Vec<Vector3<f64>>,
    /// Torques \[N m\] (after an evaluation: its sums; after a drift: zero).
    pub(super) t: Vec<Vector3<f64>>,
    /// Displacements since the last neighbour rebuild \[m\].
    pub(super) disp: Vec<Vector3<f64>>,
    /// Frozen particles: not integrated, still obstacles.
    pub(super) frozen: Vec<bool>,
    /// Whether a particle ever touched: set by any part (monotone, so the result does
    /// not depend on the order of the parts).
    pub(super) touched: Vec<AtomicBool>,
}

impl State {
    /// Number of particles.
    pub(super) fn len(&self) -> usize {
        self.x.len()
    }

    /// Append a particle of material `p` at `x` \[m\] (x, y wrapped) with velocity `v`
    /// \[m/s\], no spin, its force set to gravity.
    pub(super) fn push(&mut self, x: Vector3<f64>, v: Vector3<f64>, p: &Particle, cfg: &EngineConfig) {
        let mut x = x;
        x.x = wrap(x.x, cfg.width);
        x.y = wrap(x.y, cfg.width);
        self.x.push(x);
        self.v.push(v);
        self.w.push(Vector3::zeros());
        self.r.push(p.radius);
        self.mass.push(p.mass());
        self.inertia.push(p.inertia());
        self.kick.push((0.5 * cfg.dt / p.mass(), 0.5 * cfg.dt / p.inertia()));
        self.f.push(Vector3::new(0.0, 0.0, -p.mass() * cfg.gravity));
        self.t.push(Vector3::zeros());
        self.disp.push(Vector3::zeros());
        self.frozen.push(false);
        self.touched.push(AtomicBool::new(false));
    }

    /// Whether particle `i` has ever touched another particle or the wall.
    pub(super) fn touched(&self, i: usize) -> bool {
        self.touched[i].load(Ordering::Relaxed)
    }
}

/// Mark particle `i` as touched (a store only the first time).
#[inline(always)]
pub(super) fn touch(touched: &[AtomicBool], i: usize) {
    if !touched[i].load(Ordering::Relaxed) {
        touched[i].store(true, Ordering::Relaxed);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dem::tests::{config, R};

    #[test]
    fn a_pushed_particle_is_wrapped_at_rest_and_under_gravity() {
        let cfg = config(0.0, 0.0, 9.81);
        let p = Particle { radius: 2.0 * R, ..cfg.particle };
        let mut st = State::default();
        st.push(Vector3::new(-R, cfg.width + R, 3.0 * R), Vector3::new(0.1, 0.0, 0.0), &p, &cfg);
        assert_eq!(st.len(), 1);
        assert!((st.x[0] - Vector3::new(cfg.width - R, R, 3.0 * R)).norm() < 1e-15 * cfg.width);
        let (m, i) = (p.mass(), 0.4 * p.mass() * 4.0 * R * R);
        assert!((st.inertia[0] / i - 1.0).abs() < 1e-15 && (st.mass[0] / m - 1.0).abs() < 1e-15 && st.r[0] == 2.0 * R);
        assert!((st.kick[0].0 * m / (0.5 * cfg.dt) - 1.0).abs() < 1e-15);
        assert!((st.kick[0].1 * i / (0.5 * cfg.dt) - 1.0).abs() < 1e-15);
        assert!((st.f[0].z / (-m * 9.81) - 1.0).abs() < 1e-15 && st.f[0].x == 0.0);
        assert_eq!((st.w[0], st.t[0], st.disp[0]), (Vector3::zeros(), Vector3::zeros(), Vector3::zeros()));
        assert!(!st.frozen[0] && !st.touched(0));
        touch(&st.touched, 0);
        touch(&st.touched, 0);
        assert!(st.touched(0));
    }
}
