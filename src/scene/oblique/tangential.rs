//! The tangential motion of an oblique impact, riding along the normal integration as
//! its [`StepHook`]: velocity Verlet with the packing engine's law, and for two
//! particles the turning frame's terms (the module docs of [`super`]).

use super::ObliqueModel;
use crate::contact::full::{evaluate_at, ContactLaw, Kinematics};
use crate::contact::jkr::{scaled_overlap, X_SNAP};
use crate::contact::ContactHistory;
use crate::scene::impact::{ImpactModel, StepHook};
use nalgebra::Vector3;

/// The tangential motion riding along the normal integration.
pub(super) struct Tangential<'a> {
    /// The normal impact (its scales, the particle).
    pub(super) model: &'a ImpactModel,
    pub(super) law: &'a ContactLaw,
    /// `1 / I_i`, `1 / I_j` \[1/(kg m^2)\] (a wall: `inv_j = 0`).
    pub(super) inv_i: f64,
    pub(super) inv_j: f64,
    /// Distance of the centres at first touch `2 r` \[m\] (a wall: infinite, no turning).
    pub(super) centres: f64,
    /// The force scale `F_C = V^2 m* R / a0^2` of the scaled normal problem \[N\].
    pub(super) force_scale: f64,
    /// Overlap at the break \[m\].
    pub(super) break_overlap: f64,
    pub(super) hist: ContactHistory,
    /// Relative tangential velocity of the centres \[m/s\].
    pub(super) u: f64,
    /// Spins about `e_y` [rad/s].
    pub(super) w_i: f64,
    pub(super) w_j: f64,
    /// Overlap at the last evaluation \[m\].
    pub(super) delta: f64,
    /// Tangential force on the particle (x) \[N\].
    pub(super) force: f64,
    /// Torques about `e_y` \[N m\].
    pub(super) torque_i: f64,
    pub(super) torque_j: f64,
    /// Time in contact at the sliding limit \[s\].
    pub(super) slip_time: f64,
    /// Time in contact \[s\].
    pub(super) time: f64,
    /// Angle turned by the line of centres \[rad\].
    pub(super) turn: f64,
}

impl<'a> Tangential<'a> {
    /// The tangential state of `model` at first touch: relative tangential velocity `u`
    /// \[m/s\], spins `(w_i, w_j)` [rad/s], springs at rest.
    pub(super) fn new(model: &'a ObliqueModel, u: f64, (w_i, w_j): (f64, f64)) -> Self {
        let m = &model.normal;
        Self {
            model: m,
            law: &model.law,
            inv_i: 1.0 / model.inertia,
            inv_j: if model.two_particles() { 1.0 / model.partner_inertia } else { 0.0 },
            centres: if model.two_particles() { 2.0 * m.particle.radius } else { f64::INFINITY },
            force_scale: m.velocity_scale * m.velocity_scale * model.law.mass / m.overlap_scale,
            break_overlap: scaled_overlap(m.rule.x_break()) * m.overlap_scale,
            hist: ContactHistory { x: X_SNAP, ..ContactHistory::default() },
            u,
            w_i,
            w_j,
            delta: 0.0,
            force: 0.0,
            torque_i: 0.0,
            torque_j: 0.0,
            slip_time: 0.0,
            time: 0.0,
            turn: 0.0,
        }
    }

    /// The loads at scaled state `(x, v)` with the current velocities, advancing the
    /// springs by `dt` \[s\].
    pub(super) fn loads(&mut self, x: f64, v: f64, dt: f64) {
        let m = self.model;
        let delta = scaled_overlap(x) * m.overlap_scale;
        self.delta = delta;
        let r = m.particle.radius;
        // Particle i above its partner: n from i towards the partner, -e_z.
        let (lever_i, lever_j) = if self.inv_j > 0.0 { (r - 0.5 * delta, r - 0.5 * delta) } else { (r - delta, 0.0) };
        let k = Kinematics {
            n: Vector3::new(0.0, 0.0, -1.0),
            delta,
            dv: Vector3::new(self.u, 0.0, -v * m.velocity_scale),
            w_i: Vector3::new(0.0, self.w_i, 0.0),
            w_j: Vector3::new(0.0, self.w_j, 0.0),
            lever_i,
            lever_j,
        };
        let l = evaluate_at(self.law, &mut self.hist, &k, x, dt);
        self.force = l.force.x;
        self.torque_i = l.torque_i.y;
        self.torque_j = l.torque_j.y;
        if dt > 0.0 {
            self.time += dt;
            if l.sliding {
                self.slip_time += dt;
            }
        }
    }

    /// Half a velocity-Verlet kick of `dt` \[s\] with the current loads, at scaled
    /// approach velocity `v` and the overlap of the last evaluation; for two particles
    /// with the turning frame's `(d delta / dt) u / rho`.
    fn kick(&mut self, v: f64, dt: f64) {
        let c =
            if self.inv_j > 0.0 { v * self.model.velocity_scale / (self.centres - self.delta) * self.u } else { 0.0 };
        self.u += 0.5 * dt * (self.force / self.law.mass + c);
        self.w_i += 0.5 * dt * self.torque_i * self.inv_i;
        self.w_j += 0.5 * dt * self.torque_j * self.inv_j;
    }
}

impl StepHook for Tangential<'_> {
    /// One velocity-Verlet step from `y0` to `y1`: half kick, the law at the step's
    /// end with the half-step velocities, half kick. The last step ends at the located
    /// break.
    fn step(&mut self, y0: (f64, f64, f64), y1: (f64, f64, f64)) {
        let dt = (y1.2 - y0.2) * self.model.time_scale;
        // `delta` is y0's here (the last evaluation ended there), y1's after `loads`.
        self.kick(y0.1, dt);
        let d0 = self.delta;
        self.loads(y1.0, y1.1, dt);
        if self.inv_j > 0.0 {
            // The frame turns at u / rho (u at the half step, rho at the midpoint).
            self.turn += dt * self.u / (self.centres - 0.5 * (d0 + self.delta));
        }
        self.kick(y1.1, dt);
    }

    /// The centrifugal load `m* u^2 / (rho F_C)` of two particles (0 for a wall).
    fn normal_load(&self) -> f64 {
        if self.inv_j > 0.0 {
            self.law.mass * self.u * self.u / ((self.centres - self.delta) * self.force_scale)
        } else {
            0.0
        }
    }

    /// At most `2 m* u^2 (delta - delta_break) / rho`, scaled (0 for a wall): the
    /// centrifugal work on the way out with the orbital angular momentum held, doubled.
    fn escape_energy(&self) -> f64 {
        if self.inv_j > 0.0 {
            let rho = self.centres - self.delta;
            2.0 * self.law.mass * self.u * self.u * (self.delta - self.break_overlap).max(0.0)
                / rho
                / (self.force_scale * self.model.overlap_scale)
        } else {
            0.0
        }
    }
}
