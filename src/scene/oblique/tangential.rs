//! The tangential motion of an oblique impact, riding along the normal integration as
//! its [`StepHook`]: velocity Verlet with the packing engine's law, and for two
//! particles the turning frame's terms (the module docs of [`super`]).

use super::ObliqueModel;
use crate::contact::full::{evaluate_planar, PlanarHistory, PlanarKinematics, PlanarLaw};
use crate::contact::jkr::{scaled_overlap, X_SNAP};
use crate::contact::ContactLaw;
use crate::scene::impact::{ImpactModel, StepHook};

/// The scales of the normal integration the tangential motion rides along: the JKR
/// loop's (`x = ah^(1/2)`, units `a0^2/R`, `V`, `a0^2/(R V)`), or at surface energy 0
/// the Hertz loop's (`x = (delta/delta_s)^(1/4)`, units `delta_s`, the normal speed
/// `v_n`, `delta_s / v_n`; [`crate::scene::impact::hertz`]).
#[derive(Debug, Clone, Copy)]
pub(super) struct Scales {
    /// Whether the normal loop is the Hertz one.
    pub(super) hertz: bool,
    /// Velocity unit \[m/s\].
    pub(super) velocity: f64,
    /// Time unit \[s\].
    pub(super) time: f64,
    /// Overlap unit \[m\].
    pub(super) overlap: f64,
    /// Hertz: the contact law's `x` per loop `x`, `(delta_s / overlap_scale)^(1/4)`.
    x_law: f64,
}

impl Scales {
    /// The scales of `m`'s normal loop for an impact at normal speed `v_n` \[m/s\].
    pub(super) fn of(m: &ImpactModel, law: &ContactLaw, v_n: f64) -> Self {
        if m.is_hertz() {
            let ds = m.hertz_overlap_scale(v_n);
            let x_law = (ds / law.normal.overlap_scale).sqrt().sqrt();
            Self { hertz: true, velocity: v_n, time: ds / v_n, overlap: ds, x_law }
        } else {
            Self { hertz: false, velocity: m.velocity_scale, time: m.time_scale, overlap: m.overlap_scale, x_law: 1.0 }
        }
    }

    /// The loop's `x` at first touch (`delta = 0`).
    pub(super) fn x_touch(&self) -> f64 {
        if self.hertz {
            0.0
        } else {
            X_SNAP
        }
    }

    /// Overlap \[m\] at the loop's `x`.
    fn overlap_at(&self, x: f64) -> f64 {
        if self.hertz {
            let x = x.max(0.0);
            (x * x) * (x * x) * self.overlap
        } else {
            scaled_overlap(x) * self.overlap
        }
    }

    /// The contact law's `x` at the loop's `x`.
    fn law_x(&self, x: f64) -> f64 {
        if self.hertz {
            x.max(0.0) * self.x_law
        } else {
            x
        }
    }
}

/// The tangential motion riding along the normal integration.
pub(super) struct Tangential<'a> {
    /// The normal impact (the particle).
    pub(super) model: &'a ImpactModel,
    /// The scales of its normal loop.
    pub(super) scales: Scales,
    pub(super) law: &'a ContactLaw,
    /// Its numbers for the planar evaluation.
    pub(super) planar: PlanarLaw,
    /// `1 / I_i`, `1 / I_j` \[1/(kg m^2)\] (a wall: `inv_j = 0`).
    pub(super) inv_i: f64,
    pub(super) inv_j: f64,
    /// Distance of the centres at first touch `2 r` \[m\] (a wall: infinite, no turning).
    pub(super) centres: f64,
    /// The force scale `V^2 m* / overlap unit` of the scaled normal problem \[N\]
    /// (`F_C` in the JKR loop).
    pub(super) force_scale: f64,
    /// Overlap at the break \[m\].
    pub(super) break_overlap: f64,
    /// The springs (along `e_x`).
    pub(super) hist: PlanarHistory,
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
    /// The tangential state of `model` at first touch, its normal loop in `scales`:
    /// relative tangential velocity `u` \[m/s\], spins `(w_i, w_j)` [rad/s], springs at rest.
    pub(super) fn new(model: &'a ObliqueModel, scales: Scales, u: f64, (w_i, w_j): (f64, f64)) -> Self {
        let m = &model.normal;
        Self {
            model: m,
            scales,
            law: &model.law,
            planar: PlanarLaw::of(&model.law),
            inv_i: 1.0 / model.inertia,
            inv_j: if model.two_particles() { 1.0 / model.partner_inertia } else { 0.0 },
            centres: if model.two_particles() { 2.0 * m.particle.radius } else { f64::INFINITY },
            force_scale: scales.velocity * scales.velocity * model.law.mass / scales.overlap,
            break_overlap: model.law.normal.break_overlap(),
            hist: PlanarHistory::default(),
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
        let sc = self.scales;
        let delta = sc.overlap_at(x);
        self.delta = delta;
        let r = m.particle.radius;
        // Particle i above its partner: n from i towards the partner, -e_z.
        let (lever_i, lever_j) = if self.inv_j > 0.0 { (r - 0.5 * delta, r - 0.5 * delta) } else { (r - delta, 0.0) };
        let k = PlanarKinematics { u: self.u, v_z: -v * sc.velocity, w_i: self.w_i, w_j: self.w_j, lever_i, lever_j };
        let l = evaluate_planar(&self.planar, &mut self.hist, &k, sc.law_x(x), dt);
        self.force = l.force;
        self.torque_i = l.torque_i;
        self.torque_j = l.torque_j;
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
        let c = if self.inv_j > 0.0 { v * self.scales.velocity / (self.centres - self.delta) * self.u } else { 0.0 };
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
        let dt = (y1.2 - y0.2) * self.scales.time;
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

    /// The centrifugal load `m* u^2 / (rho F)` of two particles (0 for a wall), `F` the
    /// loop's force scale.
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
                / (self.force_scale * self.scales.overlap)
        } else {
            0.0
        }
    }
}
