//! Stiffness-reduction laws (model.md §5): how a real parameter set becomes a
//! reduced one when the Young's modulus is reduced by `lambda = E_r / E < 1`.
//!
//! | law | `E` | `gamma` | `mu` | `theta_crit` | rolling spring `c_R` | what it keeps |
//! |---|---|---|---|---|---|---|
//! | `none` | `lambda E` | `gamma` | `mu` | `theta_crit` | 1 | nothing (the naive practice) |
//! | `sticking` | `lambda E` | `gamma lambda^(2/5)` | `mu` | `theta_crit` | 1 | binary normal impacts exactly: e(v), sticking velocity |
//! | `fast` | `lambda E` | `gamma lambda^(2/5)` | `mu lambda^(-2/5)` | `theta_crit lambda^(-2/5)` | `lambda^(-2/5)` | impacts; the sliding limit and the whole rolling resistance (spring, dashpot, limit) at their real values |
//! | `fast_limits` | `lambda E` | `gamma lambda^(2/5)` | `mu lambda^(-2/5)` | `theta_crit lambda^(-2/5)` | 1 | impacts, and the sliding and rolling limits at their real values |
//! | `linear` | `lambda E` | `gamma lambda` | `mu` | `theta_crit` | 1 | contact geometry: `a0`, `delta_C` and relative overlaps |
//!
//! `fast` is the paper's "modify rolling and sliding resistances simultaneously"
//! as we reconstruct it: every resistance term of the seed model that carries the
//! pull-off force `F_C` (sliding limit; rolling spring `4 F_C ah^(3/2)`, its dashpot and
//! its limit) is evaluated with the real `F_C`. model.md §5 (*derived*) keeps only the
//! two limits: that is `fast_limits`, kept for comparison; measured on packings
//! (docs/reduction.md), it reproduces the packing fraction but not the coordination
//! number at `lambda = 1e-2`, while `fast` reproduces both. The rolling spring
//! multiplier `c_R` is [`crate::contact::Resistance::rolling_stiffness_factor`].
//! Under both the twisting limit `3 pi a F_S,crit / 16` grows as `lambda^(-1/5)`
//! (the contact radius does).
//! `linear` scales adhesion with stiffness (constant `gamma / E`): it keeps overlaps
//! small but lowers the sticking velocity as `lambda^(1/2)`. A constant-pull-off-force
//! law (in the manner of Kobayashi et al. 2013 for force-based adhesion) is not listed
//! separately: the JKR pull-off force `3 pi gamma R` does not involve `E`, so keeping it
//! is exactly `none` here. Energy-conserving laws (keeping the pull-off work
//! `~ gamma^(5/3) R^(4/3) E^(-2/3)`) are exactly `sticking`.

use super::Resistance;
use crate::error::InvalidParam;
use serde::{Deserialize, Serialize};

/// A named reduction law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ReductionLaw {
    /// Modulus reduced, nothing else changed.
    None,
    /// `gamma_r = gamma lambda^(2/5)`: binary impacts reproduced exactly.
    Sticking,
    /// `fast_limits` plus the rolling spring (and its dashpot) at the real `F_C`:
    /// `c_R = lambda^(-2/5)`.
    Fast,
    /// `sticking` plus `mu_r = mu lambda^(-2/5)`, `theta_r = theta lambda^(-2/5)`.
    FastLimits,
    /// `gamma_r = gamma lambda`: contact geometry kept.
    Linear,
}

impl ReductionLaw {
    /// All laws, in report order.
    pub const ALL: [ReductionLaw; 5] = [
        ReductionLaw::None,
        ReductionLaw::Sticking,
        ReductionLaw::Fast,
        ReductionLaw::FastLimits,
        ReductionLaw::Linear,
    ];

    /// The name used in study files.
    pub fn name(self) -> &'static str {
        match self {
            ReductionLaw::None => "none",
            ReductionLaw::Sticking => "sticking",
            ReductionLaw::Fast => "fast",
            ReductionLaw::FastLimits => "fast_limits",
            ReductionLaw::Linear => "linear",
        }
    }

    /// Exponents `(p_gamma, p_mu, p_theta, p_roll)`: `gamma`, `mu`, `theta_crit` and the
    /// rolling spring multiplier `c_R` are each multiplied by `lambda^p`.
    pub fn exponents(self) -> (f64, f64, f64, f64) {
        match self {
            ReductionLaw::None => (0.0, 0.0, 0.0, 0.0),
            ReductionLaw::Sticking => (0.4, 0.0, 0.0, 0.0),
            ReductionLaw::Fast => (0.4, -0.4, -0.4, -0.4),
            ReductionLaw::FastLimits => (0.4, -0.4, -0.4, 0.0),
            ReductionLaw::Linear => (1.0, 0.0, 0.0, 0.0),
        }
    }
}

/// The parameters a reduction acts on (SI units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MaterialSet {
    /// Particle Young's modulus \[Pa\].
    pub youngs: f64,
    /// Wall Young's modulus \[Pa\], if there is an elastic wall (reduced with the particle's).
    pub wall_youngs: Option<f64>,
    /// Surface energy [J/m^2].
    pub surface_energy: f64,
    /// Sliding friction coefficient `mu` \[-\].
    pub friction: f64,
    /// Critical rolling angle `theta_crit` \[rad\] (critical rolling displacement / R).
    pub rolling_angle: f64,
    /// Multiplier `c_R` \[-\] of the seed's rolling spring (1 for the real material).
    pub rolling_stiffness: f64,
}

impl MaterialSet {
    /// Scale the surface energy `gamma` [J/m^2] and the resistance `r` of another
    /// contact kind (a floor's own) as this reduced set scales `real`: by the ratios of
    /// reduced to real surface energy, `mu`, `theta_crit` and `c_R` (a real value of 0
    /// keeps the other's).
    ///
    /// ```
    /// use jkrdem::contact::reduction::{MaterialSet, Reduction, ReductionLaw};
    /// use jkrdem::contact::Resistance;
    /// let real = MaterialSet { youngs: 7e10, wall_youngs: None, surface_energy: 0.05, friction: 0.3,
    ///     rolling_angle: 0.01, rolling_stiffness: 1.0 };
    /// let set = Reduction::new(ReductionLaw::Fast, 0.01).unwrap().apply(&real).set;
    /// let (mut g, mut r) = (0.02, Resistance { mu: 0.5, ..Resistance::default() });
    /// set.scale_like(&real, &mut g, &mut r);
    /// assert!((r.mu / 0.5 - set.friction / 0.3).abs() < 1e-12 && (g / 0.02 - set.surface_energy / 0.05).abs() < 1e-12);
    /// ```
    pub fn scale_like(&self, real: &MaterialSet, gamma: &mut f64, r: &mut Resistance) {
        let ratio = |reduced: f64, real: f64| if real > 0.0 { reduced / real } else { 1.0 };
        *gamma *= ratio(self.surface_energy, real.surface_energy);
        r.mu *= ratio(self.friction, real.friction);
        r.theta_crit *= ratio(self.rolling_angle, real.rolling_angle);
        r.rolling_stiffness_factor *= ratio(self.rolling_stiffness, real.rolling_stiffness);
    }
}

/// One parameter's change, for the record.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Change {
    /// Parameter name.
    pub name: &'static str,
    /// Real value.
    pub real: f64,
    /// Reduced value.
    pub reduced: f64,
}

/// A reduced parameter set and what was done to get it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Reduced {
    /// The law.
    pub law: ReductionLaw,
    /// `lambda = E_r / E`.
    pub lambda: f64,
    /// The reduced parameters.
    pub set: MaterialSet,
    /// Every parameter, real and reduced.
    pub changes: Vec<Change>,
    /// Consequences that are not parameters (time-step gain, limit scalings).
    pub notes: Vec<String>,
}

/// A reduction: a law and a factor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Reduction {
    /// The law.
    pub law: ReductionLaw,
    /// `lambda = E_r / E`, in (0, 1].
    pub lambda: f64,
}

impl Reduction {
    /// A checked reduction (field `lambda`, in (0, 1]).
    pub fn new(law: ReductionLaw, lambda: f64) -> Result<Self, InvalidParam> {
        if !(lambda.is_finite() && lambda > 0.0 && lambda <= 1.0) {
            return Err(InvalidParam::new("lambda", lambda, "in (0, 1]"));
        }
        Ok(Self { law, lambda })
    }

    /// Apply the law to a real parameter set.
    ///
    /// ```
    /// use jkrdem::contact::reduction::{MaterialSet, Reduction, ReductionLaw};
    /// let real = MaterialSet {
    ///     youngs: 7e10, wall_youngs: None, surface_energy: 0.05, friction: 0.3, rolling_angle: 0.01,
    ///     rolling_stiffness: 1.0,
    /// };
    /// let r = Reduction::new(ReductionLaw::Fast, 1e-2).unwrap().apply(&real);
    /// assert!((r.set.youngs - 7e8).abs() < 1e-3);
    /// assert!((r.set.surface_energy - 0.05 * 1e-2f64.powf(0.4)).abs() < 1e-15);
    /// assert!((r.set.friction - 0.3 * 1e-2f64.powf(-0.4)).abs() < 1e-12);
    /// assert!((r.set.rolling_stiffness - 1e-2f64.powf(-0.4)).abs() < 1e-12);
    /// ```
    pub fn apply(&self, real: &MaterialSet) -> Reduced {
        let l = self.lambda;
        let (pg, pm, pt, pr) = self.law.exponents();
        let set = MaterialSet {
            youngs: real.youngs * l,
            wall_youngs: real.wall_youngs.map(|e| e * l),
            surface_energy: real.surface_energy * l.powf(pg),
            friction: real.friction * l.powf(pm),
            rolling_angle: real.rolling_angle * l.powf(pt),
            rolling_stiffness: real.rolling_stiffness * l.powf(pr),
        };
        let mut changes = vec![
            Change { name: "youngs", real: real.youngs, reduced: set.youngs },
            Change { name: "surface_energy", real: real.surface_energy, reduced: set.surface_energy },
            Change { name: "friction", real: real.friction, reduced: set.friction },
            Change { name: "rolling_angle", real: real.rolling_angle, reduced: set.rolling_angle },
            Change { name: "rolling_stiffness_factor", real: real.rolling_stiffness, reduced: set.rolling_stiffness },
        ];
        if let (Some(a), Some(b)) = (real.wall_youngs, set.wall_youngs) {
            changes.insert(1, Change { name: "wall_youngs", real: a, reduced: b });
        }
        // a0 ~ (gamma / E)^(1/3); F_C ~ gamma; t_c ~ E^(-2/5).
        let a0 = (l.powf(pg) / l).cbrt();
        let fc = l.powf(pg);
        let notes = vec![
            format!("collision time and time step grow by lambda^(-2/5) = {:.6}", l.powf(-0.4)),
            format!("contact radius a0 scales by {a0:.6}, pull-off force F_C by {fc:.6}"),
            format!(
                "sliding limit mu F_C scales by {:.6}, rolling limit F_C theta R by {:.6}",
                fc * l.powf(pm),
                fc * l.powf(pt)
            ),
            format!("rolling spring c_R 4 F_C ah^(3/2) scales by {:.6}", fc * l.powf(pr)),
            format!("twisting limit 3 pi a F_S,crit / 16 scales by {:.6}", a0 * fc * l.powf(pm)),
            format!("undamped sticking velocity scales by {:.6}", l.powf(pg * 5.0 / 6.0 - 1.0 / 3.0)),
        ];
        Reduced { law: self.law, lambda: l, set, changes, notes }
    }
}

impl std::str::FromStr for ReductionLaw {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        ReductionLaw::ALL
            .into_iter()
            .find(|l| l.name() == s)
            .ok_or_else(|| format!("'{s}' (allowed: none, sticking, fast, fast_limits, linear)"))
    }
}

#[cfg(test)]
mod tests {
    use crate::contact::reduction::{MaterialSet, Reduction, ReductionLaw};
    use crate::contact::{Pair, Particle, Partner, Resistance};

    fn real() -> MaterialSet {
        MaterialSet {
            youngs: 7e10,
            wall_youngs: Some(2e11),
            surface_energy: 0.05,
            friction: 0.3,
            rolling_angle: 0.01,
            rolling_stiffness: 1.0,
        }
    }

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    /// The exponents of the module table (model.md §5: gamma by lambda^(2/5); the
    /// limits of `fast` and `fast_limits` by lambda^(-2/5); `linear` keeps gamma / E).
    #[test]
    fn exponents_are_those_of_the_table() {
        use ReductionLaw::*;
        assert_eq!(None.exponents(), (0.0, 0.0, 0.0, 0.0));
        assert_eq!(Sticking.exponents(), (0.4, 0.0, 0.0, 0.0));
        assert_eq!(Fast.exponents(), (0.4, -0.4, -0.4, -0.4));
        assert_eq!(FastLimits.exponents(), (0.4, -0.4, -0.4, 0.0));
        assert_eq!(Linear.exponents(), (1.0, 0.0, 0.0, 0.0));
        for law in ReductionLaw::ALL {
            assert_eq!(law.name().parse::<ReductionLaw>().unwrap(), law);
        }
        assert!("similar".parse::<ReductionLaw>().is_err());
    }

    #[test]
    fn lambda_one_is_the_identity_for_every_law() {
        for law in ReductionLaw::ALL {
            let r = Reduction::new(law, 1.0).unwrap().apply(&real());
            assert_eq!(r.set, real(), "{}", law.name());
            assert!(r.changes.iter().all(|c| c.real == c.reduced));
            assert_eq!(r.changes.len(), 6);
            assert_eq!(r.changes[1].name, "wall_youngs");
        }
    }

    #[test]
    fn lambda_outside_zero_one_is_refused() {
        for bad in [0.0, -0.1, 1.0 + 1e-15, f64::NAN, f64::INFINITY] {
            assert_eq!(Reduction::new(ReductionLaw::Fast, bad).unwrap_err().field, "lambda");
        }
        assert!(Reduction::new(ReductionLaw::Fast, f64::MIN_POSITIVE).is_ok());
    }

    /// What each law keeps, at `lambda = 1e-3` (relative 1e-12: a handful of `powf`,
    /// each correctly rounded to about an ulp).
    #[test]
    fn each_law_keeps_what_it_claims() {
        let l = 1e-3;
        let set = |law| Reduction::new(law, l).unwrap().apply(&real()).set;
        let real = real();
        // The impact invariant gamma^(5/6) E^(-1/3) (model.md §6): kept by every law
        // with gamma ~ lambda^(2/5), which also reduces F_C and keeps mu F_C, theta F_C
        // under `fast` and `fast_limits`.
        let inv = |s: &MaterialSet| s.surface_energy.powf(5.0 / 6.0) * s.youngs.powf(-1.0 / 3.0);
        for law in [ReductionLaw::Sticking, ReductionLaw::Fast, ReductionLaw::FastLimits] {
            let s = set(law);
            assert!(rel(s.youngs, l * real.youngs) < 1e-15 && rel(s.wall_youngs.unwrap(), l * 2e11) < 1e-15);
            assert!(rel(inv(&s), inv(&real)) < 1e-12, "{}", law.name());
            assert!(rel(s.surface_energy, real.surface_energy * l.powf(0.4)) < 1e-12);
        }
        for law in [ReductionLaw::Fast, ReductionLaw::FastLimits] {
            let s = set(law);
            let fc_ratio = s.surface_energy / real.surface_energy;
            assert!(rel(s.friction * fc_ratio, real.friction) < 1e-12);
            assert!(rel(s.rolling_angle * fc_ratio, real.rolling_angle) < 1e-12);
        }
        assert!(rel(set(ReductionLaw::Fast).rolling_stiffness * l.powf(0.4), 1.0) < 1e-12);
        assert_eq!(set(ReductionLaw::FastLimits).rolling_stiffness, 1.0);
        // `linear` keeps gamma / E, hence a0 and delta_C / R; `none` keeps gamma.
        let s = set(ReductionLaw::Linear);
        assert!(rel(s.surface_energy / s.youngs, real.surface_energy / real.youngs) < 1e-12);
        assert_eq!(set(ReductionLaw::None).surface_energy, real.surface_energy);
        assert_eq!((s.friction, s.rolling_angle), (real.friction, real.rolling_angle));
    }

    /// The notes' scalings are those of the pair quantities computed from the reduced
    /// set: a0 by (lambda^(p_gamma) / lambda)^(1/3), F_C by lambda^(p_gamma) (relative
    /// 1e-12).
    #[test]
    fn the_reduced_pair_scales_as_the_notes_say() {
        let l = 1e-2;
        let real = real();
        for law in ReductionLaw::ALL {
            let r = Reduction::new(law, l).unwrap().apply(&real);
            let pair = |s: &MaterialSet| {
                let p = Particle::new(5e-6, 2500.0, s.youngs, 0.2).unwrap();
                Pair::new(&p, &Partner::RigidWall, s.surface_energy).unwrap()
            };
            let (a, b) = (pair(&real), pair(&r.set));
            let pg = law.exponents().0;
            assert!(rel(b.a0() / a.a0(), (l.powf(pg) / l).cbrt()) < 1e-12, "{}", law.name());
            assert!(rel(b.pull_off_force() / a.pull_off_force(), l.powf(pg)) < 1e-12);
            let note = format!("pull-off force F_C by {:.6}", l.powf(pg));
            assert!(r.notes.iter().any(|n| n.contains(&note)), "{:?}", r.notes);
        }
    }

    #[test]
    fn scale_like_applies_the_ratios_and_keeps_what_the_real_set_lacks() {
        let real = MaterialSet { friction: 0.0, ..real() };
        let set = Reduction::new(ReductionLaw::Fast, 1e-2).unwrap().apply(&real).set;
        let (mut g, mut r) = (0.02, Resistance { mu: 0.5, theta_crit: 0.02, ..Resistance::default() });
        set.scale_like(&real, &mut g, &mut r);
        assert_eq!(r.mu, 0.5); // a real friction of 0 scales nothing
        assert!(rel(g, 0.02 * set.surface_energy / real.surface_energy) < 1e-15);
        assert!(rel(r.theta_crit, 0.02 * set.rolling_angle / real.rolling_angle) < 1e-15);
        assert!(rel(r.rolling_stiffness_factor, set.rolling_stiffness) < 1e-15);
    }
}
