//! Oblique particle-wall impacts: the normal impact with the tangential contact, the
//! spin about the axis normal to the plane of impact, and the rolling resistance
//! (docs/oblique.md).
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

use super::impact::{scaled_impact_with, Impact, ImpactModel, Integrator, StepHook};
use crate::contact::full::{evaluate, ContactLaw, Kinematics};
use crate::contact::jkr::{scaled_overlap, X_SNAP};
use crate::contact::{BreakRule, ContactHistory, Damping, Particle, Partner, Resistance};
use crate::error::{check, InvalidParam, Result};
use nalgebra::Vector3;
use rayon::prelude::*;
use serde::Serialize;

/// An oblique particle-wall impact problem.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ObliqueModel {
    /// The normal impact (particle, wall, normal law).
    pub normal: ImpactModel,
    /// The full contact law of the pair (the packing engine's).
    pub law: ContactLaw,
}

/// What the tangential contact did during an impact.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Regime {
    /// The sliding limit held at every step in contact (gross slip).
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
    /// Incident spin [rad/s].
    pub spin_in: f64,
    /// The normal impact (restitution, sticking, maximum overlap, contact time, steps):
    /// the normal impact engine's, bit for bit.
    pub normal: Impact,
    /// Rebound tangential velocity of the centre of mass \[m/s\].
    pub v_t_out: f64,
    /// Rebound spin [rad/s].
    pub spin_out: f64,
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
}

impl ObliqueModel {
    /// The model of `particle` on `partner` (a rigid or elastic wall) with surface
    /// energy `gamma` [J/m^2], damping, break rule and resistances.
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
        if partner == Partner::Particle {
            return Err(InvalidParam::new(
                "partner",
                "particle",
                "a rigid or elastic wall (oblique particle-particle impacts are not built yet)",
            ));
        }
        res.validate()?;
        let normal = ImpactModel::new(particle, partner, gamma, damping, rule)?;
        let inertia = 0.4 * particle.mass() * particle.radius * particle.radius;
        let law = ContactLaw::new(&normal.pair, inertia, normal.alpha, rule, res);
        Ok(Self { normal, law })
    }

    /// One impact at normal speed `v_n` > 0, tangential speed `v_t` \[m/s\] and spin
    /// `spin` [rad/s] about `e_y`.
    pub fn impact(&self, v_n: f64, v_t: f64, spin: f64, integ: &Integrator) -> Result<ObliqueImpact> {
        let v_n = self.normal.check_speed("normal speed", v_n)?;
        for (field, v) in [("tangential speed", v_t), ("spin", spin)] {
            if !v.is_finite() {
                return Err(InvalidParam::new(field, v, "a finite number").into());
            }
        }
        let m = &self.normal;
        let r = m.particle.radius;
        let mut hook = Tangential {
            model: m,
            law: &self.law,
            mass: m.particle.mass(),
            hist: ContactHistory { x: X_SNAP, ..ContactHistory::default() },
            u: v_t,
            w: spin,
            force: 0.0,
            torque: 0.0,
            slip_time: 0.0,
            time: 0.0,
        };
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
        let slip_in = v_t - r * spin;
        let slip_out = hook.u - r * hook.w;
        // Every step's duration went into `time`, the slipping ones' also into
        // `slip_time`, in the same order: equal sums mean every step slipped.
        let regime = match (hook.slip_time > 0.0, hook.slip_time < hook.time) {
            (true, false) => Regime::Sliding,
            (false, _) => Regime::Sticking,
            (true, true) => Regime::Partial,
        };
        Ok(ObliqueImpact {
            v_n,
            v_t,
            spin_in: spin,
            normal,
            v_t_out: hook.u,
            spin_out: hook.w,
            e_t: if v_t != 0.0 { hook.u / v_t } else { f64::NAN },
            beta: if slip_in != 0.0 { -slip_out / slip_in } else { f64::NAN },
            rebound_angle: if s.stuck { f64::NAN } else { hook.u.atan2(normal.v_out).to_degrees() },
            regime,
            slip_fraction: if hook.time > 0.0 { hook.slip_time / hook.time } else { 0.0 },
        })
    }

    /// Impacts at speed `speed` \[m/s\] and angles `angles` [deg from the normal, in
    /// [0, 90)], spin `spin` [rad/s], in parallel, in input order.
    pub fn sweep(&self, speed: f64, angles: &[f64], spin: f64, integ: &Integrator) -> Result<Vec<ObliqueImpact>> {
        let speed = check::positive("speed", speed)?;
        for &a in angles {
            check_angle(a)?;
        }
        let results: Vec<Result<ObliqueImpact>> = angles
            .par_iter()
            .map(|&a| {
                let (s, c) = a.to_radians().sin_cos();
                self.impact(speed * c, speed * s, spin, integ)
            })
            .collect();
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
    /// The particle's mass \[kg\], computed once.
    mass: f64,
    hist: ContactHistory,
    /// Tangential velocity of the centre \[m/s\].
    u: f64,
    /// Spin about `e_y` [rad/s].
    w: f64,
    /// Tangential force on the particle (x) \[N\].
    force: f64,
    /// Torque on the particle about `e_y` \[N m\].
    torque: f64,
    /// Time in contact at the sliding limit \[s\].
    slip_time: f64,
    /// Time in contact \[s\].
    time: f64,
}

impl Tangential<'_> {
    /// The loads at scaled state `(x, v)` with the current velocities, advancing the
    /// springs by `dt` \[s\] (none where the contact no longer exists).
    fn loads(&mut self, x: f64, v: f64, dt: f64) {
        let m = self.model;
        let delta = scaled_overlap(x) * m.overlap_scale;
        // Particle i above the wall: n from i towards the wall, -e_z.
        let k = Kinematics {
            n: Vector3::new(0.0, 0.0, -1.0),
            delta,
            dv: Vector3::new(self.u, 0.0, -v * m.velocity_scale),
            w_i: Vector3::new(0.0, self.w, 0.0),
            w_j: Vector3::zeros(),
            lever_i: m.particle.radius - delta,
            lever_j: 0.0,
        };
        let load = evaluate(self.law, &mut self.hist, &k, dt);
        self.force = load.map_or(0.0, |l| l.force.x);
        self.torque = load.map_or(0.0, |l| l.torque_i.y);
        if let (Some(l), true) = (load, dt > 0.0) {
            self.time += dt;
            if l.sliding {
                self.slip_time += dt;
            }
        }
    }

    /// A velocity-Verlet step of `dt` \[s\] ending at scaled state `(x, v)`.
    fn verlet(&mut self, x: f64, v: f64, dt: f64) {
        let inertia = self.law.inertia;
        self.u += 0.5 * dt * self.force / self.mass;
        self.w += 0.5 * dt * self.torque / inertia;
        self.loads(x, v, dt);
        self.u += 0.5 * dt * self.force / self.mass;
        self.w += 0.5 * dt * self.torque / inertia;
    }
}

impl StepHook for Tangential<'_> {
    /// One step; the last ends at the break overlap, where the law may already report
    /// the contact gone.
    fn step(&mut self, y0: (f64, f64, f64), y1: (f64, f64, f64)) {
        self.verlet(y1.0, y1.1, (y1.2 - y0.2) * self.model.time_scale);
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
        for rule in [BreakRule::Marshall, BreakRule::Lammps] {
            let m =
                ObliqueModel::new(p, Partner::RigidWall, 0.05, Damping::Restitution(0.8), rule, &Resistance::default())
                    .unwrap();
            for v in [0.02, 0.05, 0.3, 3.0] {
                let o = m.impact(v, 0.0, 0.0, &Integrator::default()).unwrap();
                let n = m.normal.impact(v, &Integrator::default()).unwrap();
                assert_eq!(o.normal, n);
                assert_eq!((o.v_t_out, o.spin_out), (0.0, 0.0));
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
}
