//! The dimensional JKR normal law of one pair (model.md §2), for the 3D engines.

use super::jkr::{self, BreakRule};
use super::law;
use super::pair::Pair;
use serde::{Deserialize, Serialize};

/// The normal contact law of one pair: JKR elastic force, hysteresis, viscous damping.
/// A plain value: construct once per pair type, evaluate per contact.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct NormalLaw {
    /// Pull-off force `F_C = 3 pi gamma R` \[N\].
    pub pull_off_force: f64,
    /// Zero-load contact radius `a0` \[m\].
    pub a0: f64,
    /// Overlap scale `a0^2 / R` \[m\].
    pub overlap_scale: f64,
    /// `alpha sqrt(m* (4/3) E a0)` [kg/s]: `eta_N = this * ah^(1/2)`.
    pub eta_scale: f64,
    /// Damping coefficient `alpha` \[-\].
    pub alpha: f64,
    /// Break rule.
    pub rule: BreakRule,
}

/// The state of an attached contact at one overlap.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NormalContact {
    /// Normalised contact radius `ah = a / a0` \[-\].
    pub ah: f64,
    /// Contact radius `a` \[m\].
    pub a: f64,
    /// Elastic normal force `F_ne`, repulsive positive \[N\].
    pub force: f64,
    /// Damping coefficient `eta_N` [kg/s]; the damping force is `-eta_N v_n`.
    pub eta: f64,
}

impl NormalLaw {
    /// The law for `pair` with damping coefficient `alpha` and break rule `rule`.
    ///
    /// ```
    /// use jkrdem::contact::{BreakRule, NormalLaw, Pair, Particle};
    /// let p = Particle::new(5e-6, 2500.0, 7e10, 0.17).unwrap();
    /// let law = NormalLaw::new(&Pair::particles(&p, &p, 0.05).unwrap(), 0.0, BreakRule::Marshall);
    /// let c = law.attached(0.0).unwrap();                       // snap-in at delta = 0
    /// assert!((c.force / law.pull_off_force + 8.0 / 9.0).abs() < 1e-12);
    /// assert!(law.attached(-1.01 * law.break_overlap().abs()).is_none());
    /// ```
    pub fn new(pair: &Pair, alpha: f64, rule: BreakRule) -> Self {
        let a0 = pair.a0();
        Self {
            pull_off_force: pair.pull_off_force(),
            a0,
            overlap_scale: a0 * a0 / pair.radius,
            eta_scale: alpha * (pair.mass * 4.0 / 3.0 * pair.youngs * a0).sqrt(),
            alpha,
            rule,
        }
    }

    /// Overlap \[m\] at which an existing contact is lost (negative): `-delta_C` for
    /// `marshall`, the overlap of the force minimum for `lammps`.
    pub fn break_overlap(&self) -> f64 {
        self.rule.scaled_break_overlap() * self.overlap_scale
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
        let x = jkr::branch_x(delta / self.overlap_scale)?;
        if x < self.rule.x_break() {
            return None;
        }
        let c = law::normal(self.pull_off_force, self.a0, self.eta_scale, x);
        Some(NormalContact { ah: c.ah, a: c.a, force: c.force, eta: c.eta })
    }
}
