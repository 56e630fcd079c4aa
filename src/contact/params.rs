//! The parameters the contact kernels read: the normal law of a pair ([`NormalLaw`])
//! and the full law of a pair type ([`ContactLaw`]), each built once from a
//! [`Pair`], a damping coefficient, a [`BreakRule`] and (for the full law) the
//! [`Resistance`]s, then evaluated per contact by the kernels of `normal`, `full` and
//! the crate-internal `law` and `batch`.
//!
//! Every field is derived from those inputs, so the fields are crate-private (a law
//! is consistent because only its constructor fills it) and read through accessors of
//! the same names.

use super::jkr::BreakRule;
use super::pair::Pair;
use super::resistance::{Resistance, SlipRule};
use serde::{Deserialize, Serialize};

/// The length unit `a_u / R` \[-\] of the law at surface energy 0 (any value gives the
/// same loads; this one keeps `x = (a / a_u)^(1/2)` of order 0.1-1 in contacts).
pub const HERTZ_LENGTH_UNIT: f64 = 1e-2;

/// The normal contact law of one pair: JKR elastic force, hysteresis, viscous damping
/// (the Hertz law at surface energy 0, see the documentation of the `normal` module).
/// A plain value: construct once per pair type, evaluate per contact.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct NormalLaw {
    /// Pull-off force `F_C = 3 pi gamma R` \[N\] (0 at `gamma = 0`).
    pub(crate) pull_off_force: f64,
    /// Zero-load contact radius `a0` \[m\] (0 at `gamma = 0`).
    pub(crate) a0: f64,
    /// Whether the pair adheres (`gamma > 0`, `c = 1`); false: the Hertz limit (`c = 0`).
    pub(crate) adhesive: bool,
    /// Length unit `a_u` \[m\]: `a0`, or `HERTZ_LENGTH_UNIT R` at `gamma = 0`.
    pub(crate) length_unit: f64,
    /// Force unit `F_u = E a_u^3 / (3 R)` \[N\]: `F_C` with adhesion.
    pub(crate) force_unit: f64,
    /// Overlap scale `a_u^2 / R` \[m\] (`a0^2 / R` with adhesion).
    pub(crate) overlap_scale: f64,
    /// `alpha sqrt(m* (4/3) E a_u)` [kg/s]: `eta_N = this * x`, `x = (a / a_u)^(1/2)`.
    pub(crate) eta_scale: f64,
    /// Damping coefficient `alpha` \[-\].
    pub(crate) alpha: f64,
    /// Break rule (without adhesion every rule breaks at `delta = 0`).
    pub(crate) rule: BreakRule,
}

impl NormalLaw {
    /// The law for `pair` with damping coefficient `alpha` and break rule `rule`.
    ///
    /// ```
    /// use jkrdem::contact::{BreakRule, NormalLaw, Pair, Particle};
    /// let p = Particle::new(5e-6, 2500.0, 7e10, 0.17).unwrap();
    /// let law = NormalLaw::new(&Pair::particles(&p, &p, 0.05).unwrap(), 0.0, BreakRule::Marshall);
    /// let c = law.attached(0.0).unwrap();                       // snap-in at delta = 0
    /// assert!((c.force / law.pull_off_force() + 8.0 / 9.0).abs() < 1e-12);
    /// assert!(law.attached(-1.01 * law.break_overlap().abs()).is_none());
    /// // No adhesion: Hertz, F = (4/3) E R^(1/2) delta^(3/2), lost at delta < 0.
    /// let pair = Pair::particles(&p, &p, 0.0).unwrap();
    /// let hertz = NormalLaw::new(&pair, 0.0, BreakRule::Marshall);
    /// let d = 1e-8;
    /// let f = 4.0 / 3.0 * pair.youngs * pair.radius.sqrt() * d * d.sqrt();
    /// assert!((hertz.attached(d).unwrap().force / f - 1.0).abs() < 1e-14);
    /// assert!(hertz.attached(-1e-30).is_none() && hertz.break_overlap() == 0.0);
    /// ```
    pub fn new(pair: &Pair, alpha: f64, rule: BreakRule) -> Self {
        let a0 = pair.a0();
        let adhesive = pair.surface_energy > 0.0;
        let length_unit = if adhesive { a0 } else { HERTZ_LENGTH_UNIT * pair.radius };
        let force_unit =
            if adhesive { pair.pull_off_force() } else { pair.youngs * length_unit.powi(3) / (3.0 * pair.radius) };
        Self {
            pull_off_force: pair.pull_off_force(),
            a0,
            adhesive,
            length_unit,
            force_unit,
            overlap_scale: length_unit * length_unit / pair.radius,
            eta_scale: alpha * (pair.mass * 4.0 / 3.0 * pair.youngs * length_unit).sqrt(),
            alpha,
            rule,
        }
    }

    /// Pull-off force `F_C = 3 pi gamma R` \[N\] (0 at `gamma = 0`).
    #[inline]
    pub fn pull_off_force(&self) -> f64 {
        self.pull_off_force
    }

    /// Zero-load contact radius `a0` \[m\] (0 at `gamma = 0`).
    #[inline]
    pub fn a0(&self) -> f64 {
        self.a0
    }

    /// Whether the pair adheres (`gamma > 0`, `c = 1`); false: the Hertz limit (`c = 0`).
    #[inline]
    pub fn adhesive(&self) -> bool {
        self.adhesive
    }

    /// Length unit `a_u` \[m\]: `a0`, or [`HERTZ_LENGTH_UNIT`] `R` at `gamma = 0`.
    #[inline]
    pub fn length_unit(&self) -> f64 {
        self.length_unit
    }

    /// Force unit `F_u = E a_u^3 / (3 R)` \[N\]: `F_C` with adhesion.
    #[inline]
    pub fn force_unit(&self) -> f64 {
        self.force_unit
    }

    /// Overlap scale `a_u^2 / R` \[m\] (`a0^2 / R` with adhesion).
    #[inline]
    pub fn overlap_scale(&self) -> f64 {
        self.overlap_scale
    }

    /// `alpha sqrt(m* (4/3) E a_u)` [kg/s]: `eta_N = this * x`, `x = (a / a_u)^(1/2)`.
    #[inline]
    pub fn eta_scale(&self) -> f64 {
        self.eta_scale
    }

    /// Damping coefficient `alpha` \[-\].
    #[inline]
    pub fn alpha(&self) -> f64 {
        self.alpha
    }

    /// Break rule (without adhesion every rule breaks at `delta = 0`).
    #[inline]
    pub fn rule(&self) -> BreakRule {
        self.rule
    }

    /// The adhesion number `c = (a0 / a_u)^(3/2)` \[-\]: 1 with adhesion, 0 without.
    #[inline(always)]
    pub fn adhesion(&self) -> f64 {
        if self.adhesive {
            1.0
        } else {
            0.0
        }
    }

    /// `x = (a / a_u)^(1/2)` at which the contact is lost: the break rule's, or 0 without
    /// adhesion.
    #[inline(always)]
    pub fn x_break(&self) -> f64 {
        if self.adhesive {
            self.rule.x_break()
        } else {
            0.0
        }
    }

    /// Scaled overlap `delta / overlap_scale` at which the contact is lost: the break
    /// rule's (negative), or 0 without adhesion.
    #[inline(always)]
    pub fn scaled_break(&self) -> f64 {
        if self.adhesive {
            self.rule.scaled_break_overlap()
        } else {
            0.0
        }
    }
}

/// Everything needed to evaluate one contact of a pair type: a plain value.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ContactLaw {
    /// Normal JKR law (force, hysteresis, damping).
    pub(crate) normal: NormalLaw,
    /// Effective radius `R` \[m\].
    pub(crate) radius: f64,
    /// Effective mass `m*` \[kg\].
    pub(crate) mass: f64,
    /// Effective moment of inertia `I* = (1/I_i + 1/I_j)^-1` \[kg m^2\] (wall: `I_i`).
    pub(crate) inertia: f64,
    /// Effective shear modulus `G` \[Pa\].
    pub(crate) shear: f64,
    /// Damping coefficient `alpha_t` \[-\] of the tangential, twisting and rolling dashpots.
    pub(crate) alpha_t: f64,
    /// Friction coefficient `mu` \[-\].
    pub(crate) mu: f64,
    /// Critical rolling angle `theta_crit` \[rad\].
    pub(crate) theta_crit: f64,
    /// Pull-off force used in the sliding and rolling limits \[N\]; without adhesion
    /// the force unit `F_u` of [`NormalLaw`] (the limits' adhesive terms are then 0).
    pub(crate) limit_force: f64,
    /// `alpha_t sqrt(m* 8 G a_u)` [kg/s] (`a_u` = [`NormalLaw::length_unit`], `a0` with
    /// adhesion): `eta_T = this * ah^(1/2)`.
    pub(crate) eta_t_scale: f64,
    /// `alpha_r sqrt(I* 4 F_C / R)` [kg m/s] (`alpha_r`: `Resistance::rolling_damping`,
    /// default `alpha_t`): `eta_R = this * ah^(3/4)`; with a constant rolling spring
    /// `k_roll`, `alpha_r sqrt(I* k_roll)`, and `eta_R = this`.
    pub(crate) eta_r_scale: f64,
    /// Scaled overlap `delta / overlap_scale` at which the contact breaks (0 without
    /// adhesion).
    pub(crate) scaled_break: f64,
    /// Constant rolling spring `k_roll` \[N/m\] (`Resistance::rolling_stiffness`), or
    /// `None`: the seed's `k_R = 4 F_C ah^(3/2)`.
    pub(crate) rolling_k: Option<f64>,
    /// Multiplier `c_R` of the seed's rolling spring (`Resistance::rolling_stiffness_factor`).
    pub(crate) rolling_factor: f64,
    /// Rolling friction `mu_r` \[-\] (`Resistance::rolling_friction`), or `None`: the
    /// seed's rolling limit.
    pub(crate) rolling_mu: Option<f64>,
    /// Whether the rolling resistance acts.
    pub(crate) rolling: bool,
    /// Whether the twisting resistance acts.
    pub(crate) twisting: bool,
    /// Whether a slipping spring is reset so that spring and dashpot together carry the
    /// limit (`Resistance::slip_rule = total`), not the spring alone.
    pub(crate) slip_total: bool,
}

impl ContactLaw {
    /// The law of `pair` (with moment of inertia `inertia` \[kg m^2\] as above), normal
    /// damping `alpha`, break rule `rule` and resistances `res`.
    ///
    /// Without adhesion (surface energy 0) it is the Hertz-Mindlin law with Coulomb
    /// limits: Hertz normal force, `k_T = 8 G a`, sliding limit `mu |F_ne|`, twisting
    /// limit `3 pi a mu |F_ne| / 16`; the seed's rolling resistance (spring
    /// `4 F_C ah^(3/2)`, its dashpot and limit) vanishes with `F_C`, so only a constant
    /// rolling spring with rolling friction (`mu_r |F_ne| R`) resists rolling there.
    /// `res.limit_pull_off_force` scales the adhesive limit terms and has no meaning
    /// without adhesion: it is not used there (the study layer refuses it,
    /// [`Resistance::check_surface_energy`]).
    ///
    /// ```
    /// use jkrdem::contact::{BreakRule, ContactLaw, Pair, Particle, Partner, Resistance};
    /// let p = Particle::new(5e-6, 2500.0, 7e10, 0.17).unwrap();
    /// let pair = Pair::new(&p, &Partner::RigidWall, 0.05).unwrap();
    /// let law = ContactLaw::new(&pair, p.inertia(), 0.1, BreakRule::Marshall, &Resistance::default());
    /// assert_eq!((law.radius(), law.inertia()), (5e-6, p.inertia()));
    /// assert_eq!(law.limit_force(), law.normal().pull_off_force());
    /// ```
    pub fn new(pair: &Pair, inertia: f64, alpha: f64, rule: BreakRule, res: &Resistance) -> Self {
        let normal = NormalLaw::new(pair, alpha, rule);
        let alpha_t = res.damping.unwrap_or(alpha);
        let limit_force =
            if normal.adhesive { res.limit_pull_off_force.unwrap_or(normal.pull_off_force) } else { normal.force_unit };
        Self {
            eta_t_scale: alpha_t * (pair.mass * 8.0 * pair.shear * normal.length_unit).sqrt(),
            eta_r_scale: res.rolling_damping.unwrap_or(alpha_t)
                * match res.rolling_stiffness {
                    Some(k) => (inertia * k).sqrt(),
                    None => (inertia * 4.0 * res.rolling_stiffness_factor * normal.pull_off_force / pair.radius).sqrt(),
                },
            rolling_factor: res.rolling_stiffness_factor,
            rolling_k: res.rolling_stiffness,
            rolling_mu: res.rolling_friction,
            rolling: res.rolling,
            twisting: res.twisting,
            slip_total: res.slip_rule == SlipRule::Total,
            scaled_break: normal.scaled_break(),
            normal,
            radius: pair.radius,
            mass: pair.mass,
            inertia,
            shear: pair.shear,
            alpha_t,
            mu: res.mu,
            theta_crit: res.theta_crit,
            limit_force,
        }
    }

    /// Normal JKR law (force, hysteresis, damping).
    #[inline]
    pub fn normal(&self) -> &NormalLaw {
        &self.normal
    }

    /// Effective radius `R` \[m\].
    #[inline]
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// Effective mass `m*` \[kg\].
    #[inline]
    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// Effective moment of inertia `I*` \[kg m^2\] (wall: `I_i`).
    #[inline]
    pub fn inertia(&self) -> f64 {
        self.inertia
    }

    /// Effective shear modulus `G` \[Pa\].
    #[inline]
    pub fn shear(&self) -> f64 {
        self.shear
    }

    /// Damping coefficient `alpha_t` \[-\] of the tangential, twisting and rolling dashpots.
    #[inline]
    pub fn alpha_t(&self) -> f64 {
        self.alpha_t
    }

    /// Friction coefficient `mu` \[-\].
    #[inline]
    pub fn mu(&self) -> f64 {
        self.mu
    }

    /// Critical rolling angle `theta_crit` \[rad\].
    #[inline]
    pub fn theta_crit(&self) -> f64 {
        self.theta_crit
    }

    /// Pull-off force used in the sliding and rolling limits \[N\] (`F_u` without adhesion).
    #[inline]
    pub fn limit_force(&self) -> f64 {
        self.limit_force
    }

    /// `alpha_t sqrt(m* 8 G a_u)` [kg/s]: `eta_T = this * ah^(1/2)`.
    #[inline]
    pub fn eta_t_scale(&self) -> f64 {
        self.eta_t_scale
    }

    /// `alpha_r sqrt(I* 4 F_C / R)` [kg m/s] (`eta_R = this * ah^(3/4)`), or
    /// `alpha_r sqrt(I* k_roll)` with a constant rolling spring (`eta_R = this`).
    #[inline]
    pub fn eta_r_scale(&self) -> f64 {
        self.eta_r_scale
    }

    /// Scaled overlap `delta / overlap_scale` at which the contact breaks (0 without
    /// adhesion).
    #[inline]
    pub fn scaled_break(&self) -> f64 {
        self.scaled_break
    }

    /// Constant rolling spring `k_roll` \[N/m\], or `None`: the seed's `k_R = 4 F_C ah^(3/2)`.
    #[inline]
    pub fn rolling_k(&self) -> Option<f64> {
        self.rolling_k
    }

    /// Multiplier `c_R` of the seed's rolling spring.
    #[inline]
    pub fn rolling_factor(&self) -> f64 {
        self.rolling_factor
    }

    /// Rolling friction `mu_r` \[-\], or `None`: the seed's rolling limit.
    #[inline]
    pub fn rolling_mu(&self) -> Option<f64> {
        self.rolling_mu
    }

    /// Whether the rolling resistance acts.
    #[inline]
    pub fn rolling(&self) -> bool {
        self.rolling
    }

    /// Whether the twisting resistance acts.
    #[inline]
    pub fn twisting(&self) -> bool {
        self.twisting
    }

    /// Whether a slipping spring is reset so that spring and dashpot together carry the
    /// limit (`Resistance::slip_rule = total`).
    #[inline]
    pub fn slip_total(&self) -> bool {
        self.slip_total
    }
}
