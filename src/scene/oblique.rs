//! Oblique impacts, particle-wall and particle-particle: the normal impact with the
//! tangential contact, the spins about the axis normal to the plane of impact, and the
//! rolling resistance (docs/oblique.md).
//!
//! # Method
//!
//! In this contact model the normal force does not depend on the tangential state,
//! so the normal motion is exactly the normal impact's: it is integrated by the same
//! Runge-Kutta loop ([`super::impact::scaled_impact_with`]), step for step and bit for
//! bit. The tangential velocity `u` and the spin `w` ride along it as a [`StepHook`]:
//! per normal step of duration `dt`, a velocity-Verlet step (half kick, the law
//! evaluated at the step's end with the half-step velocities, half kick), the scheme
//! of the packing engine, with the packing engine's contact law itself
//! ([`crate::contact::full::evaluate`]: Mindlin sliding `k_T = 8 G a` with the
//! adhesion-set limit `mu F_L |F_ne/F_C + 2|`, rolling `4 F_C ah^(3/2)` with its limit,
//! their dashpots; model.md §3). The last, located step ends exactly at separation.
//!
//! Axes: the wall normal `e_z` points into the particle, the plane of impact is
//! `x`-`z`, the spin is about `e_y`; the contact-point slip velocity is
//! `v_s = u - l w` (`l = r - delta`, the lever of docs/contact.md), so a positive
//! `w` (topspin for a particle moving in `+x`) reduces the slip.
//!
//! # Two particles
//!
//! A particle `i` hits an identical particle `j`. The relative motion is a planar
//! problem in the frame that turns with the line of centres (`e_z` from `j` to `i`,
//! distance `rho = 2 r - delta`, turning at `u / rho`): `u` is the relative tangential
//! velocity, the mass is `m* = m / 2`, the spins `w_i`, `w_j` are absolute (about
//! `e_y`) and the slip is `v_s = u - l_i w_i - l_j w_j` with levers `r - delta / 2`.
//! The turning frame adds two terms (polar coordinates): the centrifugal load
//! `m* u^2 / rho` against the approach (the normal loop's [`StepHook::normal_load`],
//! held over a step) and `du/dt = F_t / m* + (d delta / dt) u / rho`. The springs live in
//! the turning frame (the packing engine's rotation onto the tangent plane). The total
//! angular momentum `m* rho u + I (w_i + w_j)` is conserved (tested). The proof of
//! sticking counts the energy the centrifugal load could still give the normal motion
//! on its way out, `2 m* u^2 (delta - delta_break) / rho` ([`StepHook::escape_energy`]).

use super::impact::{scaled_impact_with, Impact, ImpactModel, Integrator, StepHook};
use crate::contact::full::{evaluate_at, ContactLaw, Kinematics};
use crate::contact::jkr::{scaled_overlap, X_SNAP};
use crate::contact::{BreakRule, ContactHistory, Damping, Particle, Partner, Resistance};
use crate::error::{check, InvalidParam, Result};
use nalgebra::Vector3;
use rayon::prelude::*;
use serde::Serialize;

/// An oblique impact problem: a particle on a wall or on an identical particle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ObliqueModel {
    /// The normal impact (particle, partner, normal law).
    pub normal: ImpactModel,
    /// The full contact law of the pair (the packing engine's).
    pub law: ContactLaw,
    /// Moment of inertia of the particle `(2/5) m r^2` \[kg m^2\].
    pub inertia: f64,
    /// Moment of inertia of the partner particle \[kg m^2\]; 0 for a wall (no spin).
    pub partner_inertia: f64,
}

/// The fraction of the contact time at the sliding limit from which an impact counts
/// as sliding throughout \[-\]: a step or two after first touch may fall below the
/// limit, a transient of the discrete slider (the trial load of a spring reset against
/// the dashpot, in a stiffness that grows fast).
pub const SLIDING_FRACTION: f64 = 0.99;

/// What the tangential contact did during an impact.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Regime {
    /// At the sliding limit for at least [`SLIDING_FRACTION`] of the contact time
    /// (gross slip).
    Sliding,
    /// The limit was never reached (stick, elastic tangential spring).
    Sticking,
    /// Both: micro-slip, stick-slip.
    Partial,
}

/// The result of one oblique impact (SI units, angles in degrees from the normal).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ObliqueImpact {
    /// Incident normal speed \[m/s\].
    pub v_n: f64,
    /// Incident tangential speed \[m/s\].
    pub v_t: f64,
    /// Incident spin of the particle [rad/s].
    pub spin_in: f64,
    /// Incident spin of the partner particle [rad/s] (0 for a wall).
    pub partner_spin_in: f64,
    /// The normal impact (restitution, sticking, maximum overlap, contact time, steps):
    /// the normal impact engine's, bit for bit.
    pub normal: Impact,
    /// Rebound tangential velocity of the centre of mass \[m/s\].
    pub v_t_out: f64,
    /// Rebound spin of the particle [rad/s].
    pub spin_out: f64,
    /// Rebound spin of the partner particle [rad/s] (0 for a wall).
    pub partner_spin_out: f64,
    /// Tangential restitution of the centre of mass `u_out / u_in` \[-\] (NaN at
    /// normal incidence).
    pub e_t: f64,
    /// Tangential restitution of the contact point `beta = -v_s,out / v_s,in` \[-\]
    /// (`v_s = u - r w`; -1: the slip velocity kept, 1: reversed; NaN without slip).
    pub beta: f64,
    /// Rebound angle of the centre of mass from the normal \[deg\] (NaN when stuck).
    pub rebound_angle: f64,
    /// What the tangential contact did.
    pub regime: Regime,
    /// Fraction of the contact time spent at the sliding limit \[-\].
    pub slip_fraction: f64,
    /// Angle the line of centres turned from first touch to separation \[rad\]
    /// (positive towards `u`; 0 for a wall): the frame of `e_n`, `e_t` and the rebound
    /// angle is the one at separation.
    pub turn: f64,
}

impl ObliqueModel {
    /// The model of `particle` on `partner` (a rigid or elastic wall, or an identical
    /// particle) with surface energy `gamma` [J/m^2], damping, break rule and
    /// resistances.
    ///
    /// ```
    /// use jkrdem::contact::{BreakRule, Damping, Particle, Partner, Resistance};
    /// use jkrdem::scene::impact::Integrator;
    /// use jkrdem::scene::oblique::ObliqueModel;
    /// let p = Particle::new(5e-6, 2500.0, 7e10, 0.17).unwrap();
    /// let m = ObliqueModel::new(p, Partner::RigidWall, 0.05, Damping::Restitution(0.9), BreakRule::Marshall,
    ///     &Resistance::default()).unwrap();
    /// let i = m.impact(1.0, 1.0, 0.0, &Integrator::default()).unwrap();
    /// assert!(i.e_t > 0.0 && i.e_t < 1.0 && i.spin_out > 0.0);
    /// ```
    pub fn new(
        particle: Particle,
        partner: Partner,
        gamma: f64,
        damping: Damping,
        rule: BreakRule,
        res: &Resistance,
    ) -> Result<Self, InvalidParam> {
        res.validate()?;
        let normal = ImpactModel::new(particle, partner, gamma, damping, rule)?;
        let inertia = 0.4 * particle.mass() * particle.radius * particle.radius;
        let partner_inertia = if partner == Partner::Particle { inertia } else { 0.0 };
        // I* = (1/I_i + 1/I_j)^-1; a wall: I_i.
        let effective = if partner_inertia > 0.0 { 0.5 * inertia } else { inertia };
        // The scene is planar: the spins are normal to the contact normal, so the
        // twisting rate and spring are zero throughout; the law goes without them.
        let planar = Resistance { twisting: false, ..*res };
        let law = ContactLaw::new(&normal.pair, effective, normal.alpha, rule, &planar);
        Ok(Self { normal, law, inertia, partner_inertia })
    }

    /// Whether the partner is a particle (the turning line of centres, two spins).
    pub fn two_particles(&self) -> bool {
        self.partner_inertia > 0.0
    }

    /// One impact at normal speed `v_n` > 0, tangential speed `v_t` \[m/s\] and spin
    /// `spin` [rad/s] about `e_y` (a particle partner without spin).
    pub fn impact(&self, v_n: f64, v_t: f64, spin: f64, integ: &Integrator) -> Result<ObliqueImpact> {
        self.impact_spins(v_n, v_t, (spin, 0.0), integ)
    }

    /// One impact at normal speed `v_n` > 0, tangential speed `v_t` \[m/s\] (relative,
    /// for two particles) and spins `(w_i, w_j)` [rad/s] about `e_y` of the particle and
    /// of the partner particle (`w_j` must be 0 for a wall).
    ///
    /// ```
    /// use jkrdem::contact::{BreakRule, Damping, Particle, Partner, Resistance};
    /// use jkrdem::scene::impact::Integrator;
    /// use jkrdem::scene::oblique::ObliqueModel;
    /// let p = Particle::new(5e-6, 2500.0, 7e10, 0.17).unwrap();
    /// let m = ObliqueModel::new(p, Partner::Particle, 0.05, Damping::Restitution(0.9), BreakRule::Marshall,
    ///     &Resistance::default()).unwrap();
    /// let i = m.impact_spins(1.0, 1.0, (0.0, 0.0), &Integrator::default()).unwrap();
    /// // Both spin up the same way: the friction turns both contact points back.
    /// assert!(i.spin_out > 0.0 && (i.partner_spin_out - i.spin_out).abs() < 1e-9 * i.spin_out);
    /// ```
    pub fn impact_spins(
        &self,
        v_n: f64,
        v_t: f64,
        (w_i, w_j): (f64, f64),
        integ: &Integrator,
    ) -> Result<ObliqueImpact> {
        let v_n = self.normal.check_speed("normal speed", v_n)?;
        for (field, v) in [("tangential speed", v_t), ("spin", w_i), ("partner spin", w_j)] {
            if !v.is_finite() {
                return Err(InvalidParam::new(field, v, "a finite number").into());
            }
        }
        if w_j != 0.0 && !self.two_particles() {
            return Err(InvalidParam::new("partner spin", w_j, "0 for a wall").into());
        }
        let m = &self.normal;
        let r = m.particle.radius;
        let mut hook = Tangential::new(self, v_t, (w_i, w_j));
        // The loads at first touch (x = X_SNAP, springs at rest).
        hook.loads(X_SNAP, v_n / m.velocity_scale, 0.0);
        let s = scaled_impact_with(m.alpha, m.rule, v_n / m.velocity_scale, integ, &mut hook)?;
        let normal = Impact {
            v_in: v_n,
            v_out: s.e * v_n,
            e: s.e,
            stuck: s.stuck,
            max_overlap: scaled_overlap(s.x_max) * m.overlap_scale,
            contact_time: s.time * m.time_scale,
            steps: s.steps,
        };
        // The slip at first touch (levers r) and at separation (levers r).
        let slip = |u: f64, wi: f64, wj: f64| u - r * wi - if self.two_particles() { r * wj } else { 0.0 };
        let slip_in = slip(v_t, w_i, w_j);
        let slip_out = slip(hook.u, hook.w_i, hook.w_j);
        let slip_fraction = if hook.time > 0.0 { hook.slip_time / hook.time } else { 0.0 };
        let regime = if hook.slip_time == 0.0 {
            Regime::Sticking
        } else if slip_fraction >= SLIDING_FRACTION {
            Regime::Sliding
        } else {
            Regime::Partial
        };
        Ok(ObliqueImpact {
            v_n,
            v_t,
            spin_in: w_i,
            partner_spin_in: w_j,
            normal,
            v_t_out: hook.u,
            spin_out: hook.w_i,
            partner_spin_out: hook.w_j,
            e_t: if v_t != 0.0 { hook.u / v_t } else { f64::NAN },
            beta: if slip_in != 0.0 { -slip_out / slip_in } else { f64::NAN },
            rebound_angle: if s.stuck { f64::NAN } else { hook.u.atan2(normal.v_out).to_degrees() },
            regime,
            slip_fraction,
            turn: hook.turn,
        })
    }

    /// Impacts at speed `speed` \[m/s\] and angles `angles` [deg from the normal, in
    /// [0, 90)], spin `spin` [rad/s], in parallel, in input order.
    pub fn sweep(&self, speed: f64, angles: &[f64], spin: f64, integ: &Integrator) -> Result<Vec<ObliqueImpact>> {
        let speed = check::positive("speed", speed)?;
        for &a in angles {
            check_angle(a)?;
        }
        let speeds: Vec<(f64, f64)> = angles
            .iter()
            .map(|a| {
                let (s, c) = a.to_radians().sin_cos();
                (speed * c, speed * s)
            })
            .collect();
        self.batch(&speeds, (spin, 0.0), integ)
    }

    /// Impacts at normal and tangential speeds `(v_n, v_t)` \[m/s\] with spins
    /// `(w_i, w_j)` [rad/s] ([`ObliqueModel::impact_spins`]), in parallel, in input order.
    ///
    /// ```
    /// use jkrdem::contact::{BreakRule, Damping, Particle, Partner, Resistance};
    /// use jkrdem::scene::impact::Integrator;
    /// use jkrdem::scene::oblique::ObliqueModel;
    /// let p = Particle::new(5e-6, 2500.0, 7e10, 0.17).unwrap();
    /// let m = ObliqueModel::new(p, Partner::RigidWall, 0.05, Damping::Restitution(0.9), BreakRule::Marshall,
    ///     &Resistance::default()).unwrap();
    /// let v = m.batch(&[(1.0, 0.5), (1.0, 2.0)], (0.0, 0.0), &Integrator::default()).unwrap();
    /// assert!(v[1].rebound_angle > v[0].rebound_angle);
    /// ```
    pub fn batch(&self, speeds: &[(f64, f64)], spins: (f64, f64), integ: &Integrator) -> Result<Vec<ObliqueImpact>> {
        let results: Vec<Result<ObliqueImpact>> =
            speeds.par_iter().map(|&(v_n, v_t)| self.impact_spins(v_n, v_t, spins, integ)).collect();
        results.into_iter().collect()
    }
}

/// An impact angle [deg from the normal], checked to lie in [0, 90).
///
/// ```
/// use jkrdem::scene::oblique::check_angle;
/// assert_eq!(check_angle(45.0).unwrap(), 45.0);
/// assert_eq!(check_angle(90.0).unwrap_err().field, "angle");
/// ```
pub fn check_angle(a: f64) -> Result<f64, InvalidParam> {
    if a.is_finite() && (0.0..90.0).contains(&a) {
        Ok(a)
    } else {
        Err(InvalidParam::new("angle", a, "in [0, 90) degrees from the normal"))
    }
}

/// The tangential motion riding along the normal integration.
struct Tangential<'a> {
    /// The normal impact (its scales, the particle).
    model: &'a ImpactModel,
    law: &'a ContactLaw,
    /// `1 / I_i`, `1 / I_j` \[1/(kg m^2)\] (a wall: `inv_j = 0`).
    inv_i: f64,
    inv_j: f64,
    /// Distance of the centres at first touch `2 r` \[m\] (a wall: infinite, no turning).
    centres: f64,
    /// The force scale `F_C = V^2 m* R / a0^2` of the scaled normal problem \[N\].
    force_scale: f64,
    /// Overlap at the break \[m\].
    break_overlap: f64,
    hist: ContactHistory,
    /// Relative tangential velocity of the centres \[m/s\].
    u: f64,
    /// Spins about `e_y` [rad/s].
    w_i: f64,
    w_j: f64,
    /// Overlap at the last evaluation \[m\].
    delta: f64,
    /// Tangential force on the particle (x) \[N\].
    force: f64,
    /// Torques about `e_y` \[N m\].
    torque_i: f64,
    torque_j: f64,
    /// Time in contact at the sliding limit \[s\].
    slip_time: f64,
    /// Time in contact \[s\].
    time: f64,
    /// Angle turned by the line of centres \[rad\].
    turn: f64,
}

impl<'a> Tangential<'a> {
    /// The tangential state of `model` at first touch: relative tangential velocity `u`
    /// \[m/s\], spins `(w_i, w_j)` [rad/s], springs at rest.
    fn new(model: &'a ObliqueModel, u: f64, (w_i, w_j): (f64, f64)) -> Self {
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
    fn loads(&mut self, x: f64, v: f64, dt: f64) {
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
        let c = if self.inv_j > 0.0 {
            v * self.model.velocity_scale / (self.centres - self.delta) * self.u
        } else {
            0.0
        };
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

#[cfg(test)]
mod tests {
    use super::*;

    fn alumina() -> (Particle, Partner) {
        (Particle::new(2.5e-3, 4000.0, 3.8e11, 0.23).unwrap(), Partner::Wall { youngs: 7e10, poisson: 0.25 })
    }

    #[test]
    fn normal_incidence_is_the_normal_impact_bit_for_bit() {
        let p = Particle::new(5e-6, 2500.0, 7e10, 0.17).unwrap();
        let partners = [Partner::RigidWall, Partner::Particle, Partner::Wall { youngs: 2e11, poisson: 0.29 }];
        for (rule, partner) in
            [BreakRule::Marshall, BreakRule::Lammps].into_iter().flat_map(|r| partners.map(|p| (r, p)))
        {
            let m =
                ObliqueModel::new(p, partner, 0.05, Damping::Restitution(0.8), rule, &Resistance::default()).unwrap();
            for v in [0.02, 0.05, 0.3, 3.0] {
                let o = m.impact(v, 0.0, 0.0, &Integrator::default()).unwrap();
                let n = m.normal.impact(v, &Integrator::default()).unwrap();
                assert_eq!(o.normal, n);
                assert_eq!((o.v_t_out, o.spin_out, o.partner_spin_out), (0.0, 0.0, 0.0));
            }
        }
    }

    /// Gross sliding throughout (no adhesion, tan(angle) > (7/2) mu (1 + e_n)): the
    /// tangential impulse is `mu` times the elastic normal impulse, which for a
    /// non-adhesive contact is the whole normal impulse `m v_n (1 + e_n)` (the dashpot's
    /// impulse `int eta(delta) d delta` vanishes over a path that returns to
    /// `delta = 0`): `u_out = u_in - mu (1 + e_n) v_n`, `w_out = w_in + (5/2) mu (1 + e_n)
    /// v_n / r` (lever `r`, to `delta_max / r`; the quadrature of the impulse over the
    /// normal steps to 1e-3), `beta = -(1 - (7/2) mu (1 + e_n) v_n / v_s,in)`.
    #[test]
    fn gross_sliding_follows_the_impulse_closed_form() {
        let (p, w) = alumina();
        let res = Resistance { mu: 0.092, rolling: false, twisting: false, ..Resistance::default() };
        let m = ObliqueModel::new(p, w, 1e-9, Damping::Restitution(0.98), BreakRule::Marshall, &res).unwrap();
        for a in [40.0f64, 45.0, 60.0, 70.0] {
            let (s, c) = a.to_radians().sin_cos();
            let (vn, vt) = (3.9 * c, 3.9 * s);
            let i = m.impact(vn, vt, 0.0, &Integrator::default()).unwrap();
            assert_eq!(i.regime, Regime::Sliding, "{a} deg");
            let j = 0.092 * (1.0 + i.normal.e) * vn;
            let du = (vt - i.v_t_out) / j;
            let dw = i.spin_out * p.radius / (2.5 * j);
            let lever = i.normal.max_overlap / p.radius;
            assert!((du - 1.0).abs() < 1e-3, "{a} deg: tangential impulse / closed form = {du}");
            // the spin: the lever r - delta (to delta_max / r) and the impulse's quadrature (1e-3)
            assert!((dw - 1.0).abs() < lever + 1e-3, "{a} deg: spin / closed form = {dw} (delta_max / r = {lever})");
            // beta carries the spin's error (2.5 j / v_t times delta_max / r + 1e-3) and
            // the impulse's (j / v_t times 1e-3).
            let beta = -(1.0 - 3.5 * j / vt);
            let tol = 2.5 * j / vt * (lever + 1e-3) + j / vt * 1e-3;
            assert!((i.beta - beta).abs() < tol, "{a} deg: beta {} vs {beta} (allowed {tol:.2e})", i.beta);
        }
    }

    /// The tangential restitution converges with the normal step: the least-squares
    /// order over h = 0.2 ... 0.025 against h = 0.0015625 is at least 1 (Verlet is second
    /// order between the stick-slip switches, which are not located: first order there).
    /// Without the tangential dashpot, or with it and `slip_rule = total`; with the
    /// dashpot and the default `spring` rule it does not converge for weakly adhesive
    /// contacts (docs/oblique.md, "A finding").
    #[test]
    fn the_tangential_restitution_converges_with_the_step() {
        let (p, w) = alumina();
        let no_dashpot = Resistance { mu: 0.092, damping: Some(0.0), ..Resistance::default() };
        let total = Resistance { mu: 0.092, slip_rule: crate::contact::SlipRule::Total, ..Resistance::default() };
        for (res, a) in [5.0f64, 10.0, 20.0, 45.0].iter().flat_map(|&a| [(no_dashpot, a), (total, a)]) {
            let m = ObliqueModel::new(p, w, 1e-9, Damping::Restitution(0.98), BreakRule::Marshall, &res).unwrap();
            let (s, c) = a.to_radians().sin_cos();
            let e = |h: f64| m.impact(3.9 * c, 3.9 * s, 0.0, &Integrator::with_step(h).unwrap()).unwrap().e_t;
            let reference = e(0.0015625);
            let pts: Vec<(f64, f64)> = [0.2, 0.1, 0.05, 0.025]
                .iter()
                .map(|&h: &f64| (h.ln(), (e(h) - reference).abs().max(1e-15).ln()))
                .collect();
            let n = pts.len() as f64;
            let (mx, my) = (pts.iter().map(|p| p.0).sum::<f64>() / n, pts.iter().map(|p| p.1).sum::<f64>() / n);
            let order = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>()
                / pts.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
            assert!(order >= 1.0, "{a} deg, {:?}: order {order}", res.slip_rule);
        }
    }

    #[test]
    fn an_impact_never_gains_energy_beyond_the_normal_integration_error() {
        // Without the tangential dashpot, or with it and slip_rule = total (see
        // docs/oblique.md, "A finding"), at the default and a 16 times finer step.
        let (p, w) = alumina();
        let no_dashpot = Resistance { mu: 0.092, damping: Some(0.0), ..Resistance::default() };
        let total = Resistance { mu: 0.092, slip_rule: crate::contact::SlipRule::Total, ..Resistance::default() };
        for (e, h, res) in [
            (0.98, 0.2, no_dashpot),
            (1.0, 0.2, no_dashpot),
            (1.0, 0.0125, no_dashpot),
            (0.98, 0.2, total),
            (0.98, 0.0125, total),
        ] {
            let m = ObliqueModel::new(p, w, 1e-9, Damping::Restitution(e), BreakRule::Marshall, &res).unwrap();
            for a in (0..45).map(|k| 2.0 * k as f64) {
                let (s, c) = a.to_radians().sin_cos();
                for spin in [0.0, 500.0, -500.0] {
                    let i = m.impact(3.9 * c, 3.9 * s, spin, &Integrator::with_step(h).unwrap()).unwrap();
                    let ke =
                        |vn: f64, vt: f64, w: f64| 0.5 * p.mass() * (vn * vn + vt * vt) + 0.5 * m.law.inertia * w * w;
                    let (before, after) = (ke(3.9 * c, 3.9 * s, spin), ke(i.normal.v_out, i.v_t_out, i.spin_out));
                    // The normal integration's own error is below 1e-5 in e (docs/impact.md).
                    assert!(after <= before * (1.0 + 2e-5), "{a} deg, spin {spin}: {after} > {before}");
                }
            }
        }
    }

    /// The same two-particle impact in the lab frame, written here from the packing
    /// engine's pieces only: two bodies in 3D, the pair geometry of
    /// `Kinematics::of_pair` (the normal turns, the springs are rotated onto the tangent
    /// plane by the law), velocity Verlet at a fixed step `dt` \[s\]. Returns
    /// `(e_n, u_out / u_in, w_i, w_j, turn)` in the frame of the line of centres at
    /// separation, and the angle it turned.
    fn lab_frame_pair(m: &ObliqueModel, v_n: f64, v_t: f64, spins: (f64, f64), dt: f64) -> (f64, f64, f64, f64, f64) {
        use crate::contact::full::evaluate;
        let (r, mass, inertia) = (m.normal.particle.radius, m.normal.particle.mass(), m.inertia);
        let (mut pi, mut pj) = (Vector3::new(0.0, 0.0, 2.0 * r), Vector3::zeros());
        let (mut vi, mut vj) = (Vector3::new(0.5 * v_t, 0.0, -0.5 * v_n), Vector3::new(-0.5 * v_t, 0.0, 0.5 * v_n));
        let (mut wi, mut wj) = (Vector3::new(0.0, spins.0, 0.0), Vector3::new(0.0, spins.1, 0.0));
        let mut hist = ContactHistory { x: X_SNAP, ..ContactHistory::default() };
        let load = |hist: &mut ContactHistory, pi: Vector3<f64>, pj: Vector3<f64>, v, w, dt| {
            let d: Vector3<f64> = pj - pi;
            evaluate(&m.law, hist, &Kinematics::of_pair(d, d.norm_squared(), (r, r), v, w), dt)
        };
        let mut l = load(&mut hist, pi, pj, (vi, vj), (wi, wj), 0.0).unwrap();
        loop {
            vi += 0.5 * dt * l.force / mass;
            vj -= 0.5 * dt * l.force / mass;
            wi += 0.5 * dt * l.torque_i / inertia;
            wj += 0.5 * dt * l.torque_j / inertia;
            pi += dt * vi;
            pj += dt * vj;
            match load(&mut hist, pi, pj, (vi, vj), (wi, wj), dt) {
                Some(next) => l = next,
                None => break,
            }
            vi += 0.5 * dt * l.force / mass;
            vj -= 0.5 * dt * l.force / mass;
            wi += 0.5 * dt * l.torque_i / inertia;
            wj += 0.5 * dt * l.torque_j / inertia;
        }
        let n = (pi - pj).normalize();
        let t = Vector3::new(n.z, 0.0, -n.x);
        let dv = vi - vj;
        (dv.dot(&n) / v_n, dv.dot(&t) / v_t, wi.y, wj.y, n.x.atan2(n.z))
    }

    /// Two alumina spheres, no adhesion, 5-70 degrees: the turning-frame scene against
    /// the lab-frame reference (`dt = 0.25 ns`, about 80,000 steps in contact). At the
    /// default step and at h = 0.0125; spins relative to the gross-sliding spin
    /// `(5/4) mu (1 + e_n) v_n / r`. The total angular momentum `m* rho u + I (w_i + w_j)`
    /// (rho at touch `2 r`, at separation `2 r - delta_break`) is kept.
    #[test]
    fn two_particles_match_the_lab_frame_and_keep_the_angular_momentum() {
        let (p, _) = alumina();
        let total = Resistance { mu: 0.092, slip_rule: crate::contact::SlipRule::Total, ..Resistance::default() };
        let m = ObliqueModel::new(p, Partner::Particle, 1e-9, Damping::Restitution(0.98), BreakRule::Marshall, &total)
            .unwrap();
        let r = p.radius;
        let rho_out = 2.0 * r - scaled_overlap(m.normal.rule.x_break()) * m.normal.overlap_scale;
        for (a, spins) in [(5.0f64, (0.0, 0.0)), (20.0, (0.0, 0.0)), (45.0, (0.0, 0.0)), (70.0, (300.0, -200.0))] {
            let (s, c) = a.to_radians().sin_cos();
            let (vn, vt) = (3.9 * c, 3.9 * s);
            let (en, et, wi, wj, turn) = lab_frame_pair(&m, vn, vt, spins, 2.5e-10);
            let w_scale = 1.25 * 0.092 * 1.98 * vn / r;
            // (step, e_n, e_t, spin / w_scale, angular momentum) allowances
            for (h, tol_n, tol_t, tol_w, tol_l) in [(0.2, 1e-5, 5e-3, 4e-3, 1e-4), (0.0125, 1e-6, 2e-4, 2e-4, 1e-5)] {
                let i = m.impact_spins(vn, vt, spins, &Integrator::with_step(h).unwrap()).unwrap();
                let l_in = m.law.mass * 2.0 * r * vt + m.inertia * (spins.0 + spins.1);
                let l_out = m.law.mass * rho_out * i.v_t_out + m.inertia * (i.spin_out + i.partner_spin_out);
                let errs = [
                    (i.normal.e - en).abs() / tol_n,
                    (i.e_t - et).abs() / tol_t,
                    (i.spin_out - wi).abs().max((i.partner_spin_out - wj).abs()) / w_scale / tol_w,
                    (l_out / l_in - 1.0).abs() / tol_l,
                    (i.turn - turn).abs() / (tol_t * turn.abs()),
                ];
                assert!(
                    errs.iter().all(|&e| e < 1.0),
                    "{a} deg, h = {h}: errors / allowances (e_n, e_t, spin, L, turn) {errs:?}"
                );
            }
        }
    }

    /// Without the turning frame's terms the same impacts miss the lab-frame reference:
    /// the terms are needed (alumina, 40 degrees, h = 0.0125: e_t off by 5.7e-4 without
    /// them, by less than 5e-5 with).
    #[test]
    fn the_turning_frame_terms_matter() {
        let (p, _) = alumina();
        let total = Resistance { mu: 0.092, slip_rule: crate::contact::SlipRule::Total, ..Resistance::default() };
        let m = ObliqueModel::new(p, Partner::Particle, 1e-9, Damping::Restitution(0.98), BreakRule::Marshall, &total)
            .unwrap();
        let (s, c) = 40f64.to_radians().sin_cos();
        let (_, et, _, _, _) = lab_frame_pair(&m, 3.9 * c, 3.9 * s, (0.0, 0.0), 2.5e-10);
        let integ = Integrator::with_step(0.0125).unwrap();
        let with = m.impact(3.9 * c, 3.9 * s, 0.0, &integ).unwrap().e_t;
        // The same hook with the frame held still (centres infinitely far apart).
        let without = {
            let mut t = Tangential { centres: f64::INFINITY, ..Tangential::new(&m, 3.9 * s, (0.0, 0.0)) };
            t.loads(X_SNAP, 3.9 * c / m.normal.velocity_scale, 0.0);
            scaled_impact_with(m.normal.alpha, m.normal.rule, 3.9 * c / m.normal.velocity_scale, &integ, &mut t)
                .unwrap();
            t.u / (3.9 * s)
        };
        assert!((with - et).abs() < 5e-5, "with the terms: {with} vs {et}");
        assert!((without - et).abs() > 4e-4, "without the terms: {without} vs {et}");
    }

    /// Two adhesive 5 um silica spheres, 0.005-2 m/s (below and above the sticking
    /// velocity), 0-85 degrees: every impact ends (stuck or apart, none runs to the
    /// step cap), and none gains energy, counting the spins and the stored adhesion
    /// (the kinetic energy at separation, or of a stuck pair at the proof of sticking,
    /// is at most the incident one).
    #[test]
    fn adhesive_pairs_end_and_gain_no_energy() {
        let p = Particle::new(5e-6, 2500.0, 7e10, 0.17).unwrap();
        let res = Resistance { mu: 0.3, slip_rule: crate::contact::SlipRule::Total, ..Resistance::default() };
        let m = ObliqueModel::new(p, Partner::Particle, 0.05, Damping::Restitution(0.9), BreakRule::Marshall, &res)
            .unwrap();
        let ke = |vn: f64, vt: f64, wi: f64, wj: f64| {
            0.5 * m.law.mass * (vn * vn + vt * vt) + 0.5 * m.inertia * (wi * wi + wj * wj)
        };
        let (mut stuck, mut apart) = (0, 0);
        for v in [0.005, 0.02, 0.1, 0.5, 2.0] {
            for a in [0.0f64, 10.0, 30.0, 60.0, 85.0] {
                let (s, c) = a.to_radians().sin_cos();
                let i = m.impact_spins(v * c, v * s, (0.0, 0.0), &Integrator::default()).unwrap();
                let after = ke(i.normal.v_out, i.v_t_out, i.spin_out, i.partner_spin_out);
                assert!(after <= ke(v * c, v * s, 0.0, 0.0) * (1.0 + 2e-5), "{v} m/s, {a} deg: energy gained");
                if i.normal.stuck {
                    stuck += 1;
                } else {
                    apart += 1;
                }
            }
        }
        assert!(stuck > 0 && apart > 0, "stuck {stuck}, apart {apart}");
    }

    /// An undamped constant rolling spring returns its energy: at normal incidence with
    /// spin and no friction (adhesive silica on a rigid wall, rebounding), the spin's
    /// energy at separation plus the spring's `k_roll |zeta|^2 / 2` is the incident spin
    /// energy (the spin's equation `I dw/dt = -k_roll R zeta`, `d zeta/dt = R w`) to the
    /// integration error, which falls at second order; with the rolling dashpot on,
    /// energy is lost. (The seed's spring `4 F_C ah^(3/2)`
    /// changes with the contact and is not conservative by construction.)
    #[test]
    fn an_undamped_rolling_spring_returns_its_energy() {
        let p = Particle::new(5e-6, 2500.0, 7e10, 0.17).unwrap();
        let k_roll = 5e3;
        let run = |damping: f64, h: f64| {
            let res = Resistance {
                mu: 0.0,
                theta_crit: 1e3,
                damping: Some(0.0),
                rolling_damping: Some(damping),
                rolling_stiffness: Some(k_roll),
                ..Resistance::default()
            };
            let m =
                ObliqueModel::new(p, Partner::RigidWall, 0.05, Damping::Alpha(0.0), BreakRule::Marshall, &res).unwrap();
            let n = &m.normal;
            let (v, w0) = (0.5, 2e5);
            let mut hook = Tangential::new(&m, 0.0, (w0, 0.0));
            hook.loads(X_SNAP, v / n.velocity_scale, 0.0);
            let integ = Integrator::with_step(h).unwrap();
            let s = scaled_impact_with(n.alpha, n.rule, v / n.velocity_scale, &integ, &mut hook).unwrap();
            assert!(!s.stuck);
            let e_in = 0.5 * m.inertia * w0 * w0;
            let stored = 0.5 * k_roll * hook.hist.roll.norm_squared();
            // the spin did turn: the spring matters here
            assert!((hook.w_i - w0).abs() > 0.05 * w0, "{} vs {w0}", hook.w_i);
            (0.5 * m.inertia * hook.w_i * hook.w_i + stored) / e_in
        };
        // The balance closes as the step shrinks, at second order (Verlet): measured
        // 4.8e-4 at the default step, 7.0e-7 at h = 0.0125.
        let errs: Vec<f64> = [0.2, 0.1, 0.05, 0.025, 0.0125].iter().map(|&h| (run(0.0, h) - 1.0).abs()).collect();
        assert!(errs[0] < 1e-3 && errs[4] < 2e-6, "{errs:?}");
        for w in errs.windows(2) {
            assert!(w[1] < w[0] / 3.5, "halving the step: {errs:?}");
        }
        let damped = run(0.3, 0.2);
        assert!(damped < 1.0 - 1e-2, "damped: energy out / in = {damped}");
    }
}
