//! Oblique impacts, particle-wall and particle-particle: the normal impact with the
//! tangential contact, the spins about the axis normal to the plane of impact, and the
//! rolling resistance (docs/oblique.md).
//!
//! # Method
//!
//! In this contact model the normal force does not depend on the tangential state,
//! so the normal motion is exactly the normal impact's: it is integrated by the same
//! Runge-Kutta loop ([`super::impact::scaled_impact_with`]), step for step and bit for
//! bit. The tangential velocity `u` and the spin `w` ride along it as a [`StepHook`](super::impact::StepHook):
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
//! `m* u^2 / rho` against the approach (the normal loop's [`StepHook::normal_load`](super::impact::StepHook::normal_load),
//! held over a step) and `du/dt = F_t / m* + (d delta / dt) u / rho`. The springs live in
//! the turning frame (the packing engine's rotation onto the tangent plane). The total
//! angular momentum `m* rho u + I (w_i + w_j)` is conserved (tested). The proof of
//! sticking counts the energy the centrifugal load could still give the normal motion
//! on its way out, `2 m* u^2 (delta - delta_break) / rho` ([`StepHook::escape_energy`](super::impact::StepHook::escape_energy)).

mod tangential;

use super::impact::{hertz, scaled_impact_with, Impact, ImpactModel, Integrator};
use crate::contact::jkr::scaled_overlap;
use crate::contact::{BreakRule, ContactLaw, Damping, Particle, Partner, Resistance};
use crate::error::{check, InvalidParam, Result};
use rayon::prelude::*;
use serde::Serialize;
use tangential::{Scales, Tangential};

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
    /// particle) with surface energy `gamma` >= 0 [J/m^2] (0: no adhesion, the Hertz
    /// limit: the normal loop is the damped Hertz impact's, the law Hertz-Mindlin with
    /// Coulomb limits, [`ContactLaw::new`]; the options that lose their meaning there
    /// are refused, [`Resistance::check_surface_energy`]), damping, break rule and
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
        res.check_surface_energy(gamma)?;
        let normal = ImpactModel::new(particle, partner, gamma, damping, rule)?;
        Ok(Self::assemble(normal, res))
    }

    /// The model of the checked normal impact model `normal` (its particle, partner,
    /// surface energy, damping and break rule, taken as they are) with the resistances
    /// `res`, checked as in [`ObliqueModel::new`].
    ///
    /// ```
    /// use jkrdem::contact::{BreakRule, Damping, Particle, Partner, Resistance};
    /// use jkrdem::scene::impact::ImpactModel;
    /// use jkrdem::scene::oblique::ObliqueModel;
    /// let p = Particle::new(5e-6, 2500.0, 7e10, 0.17).unwrap();
    /// let normal = ImpactModel::new(p, Partner::RigidWall, 0.05, Damping::Alpha(0.1), BreakRule::Marshall).unwrap();
    /// let m = ObliqueModel::with_normal(normal, &Resistance::default()).unwrap();
    /// let n = ObliqueModel::new(p, Partner::RigidWall, 0.05, Damping::Alpha(0.1), BreakRule::Marshall,
    ///     &Resistance::default()).unwrap();
    /// assert_eq!(m, n);
    /// ```
    pub fn with_normal(normal: ImpactModel, res: &Resistance) -> Result<Self, InvalidParam> {
        res.validate()?;
        res.check_surface_energy(normal.pair.surface_energy)?;
        Ok(Self::assemble(normal, res))
    }

    /// The model of `normal` and `res`, both checked.
    fn assemble(normal: ImpactModel, res: &Resistance) -> Self {
        let inertia = normal.particle.inertia();
        let partner_inertia = if normal.partner == Partner::Particle { inertia } else { 0.0 };
        // I* = (1/I_i + 1/I_j)^-1; a wall: I_i.
        let effective = if partner_inertia > 0.0 { 0.5 * inertia } else { inertia };
        // The scene is planar: the spins are normal to the contact normal, so the
        // twisting rate and spring are zero throughout; the law goes without them.
        let planar = Resistance { twisting: false, ..*res };
        let law = ContactLaw::new(&normal.pair, effective, normal.alpha, normal.rule, &planar);
        Self { normal, law, inertia, partner_inertia }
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
        let scales = Scales::of(m, &self.law, v_n);
        let mut hook = Tangential::new(self, scales, v_t, (w_i, w_j));
        // The loads at first touch (delta = 0, springs at rest).
        hook.loads(scales.x_touch(), v_n / scales.velocity, 0.0);
        let normal = if scales.hertz {
            // The normal impact engine's Hertz branch (`ImpactModel::impact`), with the hook.
            let s = hertz::scaled_hertz_with(m.alpha, integ, &mut hook)?;
            Impact {
                v_in: v_n,
                v_out: s.e * v_n,
                e: s.e,
                stuck: false,
                max_overlap: s.y_max * scales.overlap,
                contact_time: s.time * scales.overlap / v_n,
                steps: s.steps,
            }
        } else {
            let s = scaled_impact_with(m.alpha, m.rule, v_n / m.velocity_scale, integ, &mut hook)?;
            Impact {
                v_in: v_n,
                v_out: s.e * v_n,
                e: s.e,
                stuck: s.stuck,
                max_overlap: scaled_overlap(s.x_max) * m.overlap_scale,
                contact_time: s.time * m.time_scale,
                steps: s.steps,
            }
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
            rebound_angle: if normal.stuck { f64::NAN } else { hook.u.atan2(normal.v_out).to_degrees() },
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

#[cfg(test)]
mod tests;
