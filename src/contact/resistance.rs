//! Parameters of the sliding, twisting and rolling resistances (model.md §3, seed
//! Eqs. 1b-1d, 3a-3c), separate from the geometry so that a stiffness-reduction
//! law can override the limits.

use crate::error::{check, InvalidParam};
use serde::{Deserialize, Serialize};

/// Friction and rolling parameters of a contact.
///
/// Limits (seed Eqs. 3a-3c, with `F_L` the *limit* pull-off force, by default the
/// pair's own `F_C`):
/// - sliding `F_S,crit = mu F_L |4 (ah^3 - ah^(3/2)) + 2|`
/// - twisting `M_T,crit = 3 pi a F_S,crit / 16`
/// - rolling `M_R,crit = 4 F_L ah^(3/2) theta_crit R`
///
/// The `fast_limits` law (model.md §5) evaluates the sliding and rolling limits with
/// the unreduced pull-off force: set [`Resistance::limit_pull_off_force`] to it (or
/// scale `mu` and `theta_crit` by `lambda^(-2/5)`, which is equivalent); the `fast`
/// law also the rolling spring ([`Resistance::rolling_stiffness_factor`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Resistance {
    /// Sliding friction coefficient `mu` \[-\], >= 0. Default 0.3 (Marshall 2009).
    #[serde(default = "default_mu")]
    pub mu: f64,
    /// Critical rolling angle `theta_crit` \[rad\], >= 0. Default 0.01 (Marshall 2009).
    #[serde(default = "default_theta")]
    pub theta_crit: f64,
    /// Pull-off force `F_L` \[N\] used in the sliding and rolling limits instead of the
    /// pair's `F_C`; `None` (default) uses `F_C`. Stiffnesses always use the pair's `F_C`.
    #[serde(default)]
    pub limit_pull_off_force: Option<f64>,
    /// Damping coefficient `alpha_t` \[-\] of the tangential, twisting and rolling
    /// dashpots; `None` (default) uses the normal `alpha`. See docs/contact.md.
    #[serde(default)]
    pub damping: Option<f64>,
    /// Damping coefficient of the rolling dashpot alone \[-\]; `None` (default) uses
    /// `damping` (or the normal `alpha`).
    #[serde(default)]
    pub rolling_damping: Option<f64>,
    /// Peer-mapping option, off by default: a constant rolling spring `k_roll` \[N/m\]
    /// (LAMMPS `rolling sds`), i.e. `k_R = k_roll R` \[N\] instead of the seed's
    /// `4 F_C ah^(3/2)`; the rolling dashpot is then the constant
    /// `alpha_r sqrt(I* k_roll)` [kg m/s]. `None` (default): the seed law (Eq. 1d).
    #[serde(default)]
    pub rolling_stiffness: Option<f64>,
    /// Peer-mapping option, off by default: a rolling friction coefficient `mu_r` \[-\]
    /// (LAMMPS `sds`): rolling limit `M_R,crit = mu_r F_L |4 (ah^3 - ah^(3/2)) + 2| R`
    /// \[N m\] instead of the seed's `4 F_L ah^(3/2) theta_crit R`. `None` (default):
    /// the seed limit (Eq. 3c).
    #[serde(default)]
    pub rolling_friction: Option<f64>,
    /// Multiplier `c_R` \[-\], > 0, of the seed's rolling spring: `k_R = c_R 4 F_C ah^(3/2)`
    /// (and the rolling dashpot by `c_R^(1/2)`). Default 1. The `similar` reduction law
    /// sets it to `lambda^(2/5)` (docs/reduction.md).
    #[serde(default = "one")]
    pub rolling_stiffness_factor: f64,
    /// Whether the rolling resistance acts at all. Default true; false (a peer-mapping
    /// option, e.g. a LAMMPS `wall/gran` wall, which has none): no rolling couple.
    #[serde(default = "yes")]
    pub rolling: bool,
    /// Whether the twisting resistance acts at all. Default true; false (a peer-mapping
    /// option, e.g. a LAMMPS `wall/gran` wall without a twisting model): no twisting
    /// couple.
    #[serde(default = "yes")]
    pub twisting: bool,
    /// How a spring at its limit is reset: `total` (default: spring and dashpot
    /// together carry it, as LAMMPS does) or `spring` (the spring alone holds the
    /// limit; the default before 2026-12-15). docs/contact.md; docs/oblique.md for why
    /// `total` converges where `spring` does not.
    #[serde(default)]
    pub slip_rule: SlipRule,
}

/// How a spring-dashpot-slider at its limit resets its spring (docs/contact.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SlipRule {
    /// The spring alone is reset to the limit, `limit / k` (the default before
    /// 2026-12-15; it stores the dashpot's share in the spring, which does not converge
    /// with the step and can create energy in weakly adhesive micro-slip,
    /// docs/oblique.md).
    Spring,
    /// The spring is reset to `(limit - eta v) / k`: spring and dashpot together carry
    /// the limit (LAMMPS's rule); converges with the time step. The default.
    #[default]
    Total,
}

fn one() -> f64 {
    1.0
}
fn yes() -> bool {
    true
}

fn default_mu() -> f64 {
    0.3
}
fn default_theta() -> f64 {
    0.01
}

impl Default for Resistance {
    fn default() -> Self {
        Self {
            mu: default_mu(),
            theta_crit: default_theta(),
            limit_pull_off_force: None,
            damping: None,
            rolling_damping: None,
            rolling_stiffness: None,
            rolling_friction: None,
            rolling_stiffness_factor: 1.0,
            rolling: true,
            twisting: true,
            slip_rule: SlipRule::Total,
        }
    }
}

impl Resistance {
    /// No sliding, twisting or rolling resistance (`mu = theta_crit = 0`).
    pub fn none() -> Self {
        Self { mu: 0.0, theta_crit: 0.0, ..Self::default() }
    }

    /// Check the fields (`mu`, `theta_crit`, `limit_pull_off_force`, `damping`,
    /// `rolling_damping`, `rolling_stiffness`, `rolling_friction`).
    ///
    /// ```
    /// use jkrdem::contact::Resistance;
    /// assert!(Resistance::default().validate().is_ok());
    /// let bad = Resistance { mu: -1.0, ..Resistance::default() };
    /// assert_eq!(bad.validate().unwrap_err().field, "mu");
    /// let off = Resistance { rolling: false, rolling_stiffness: Some(200.0), ..Resistance::default() };
    /// assert_eq!(off.validate().unwrap_err().field, "rolling");
    /// ```
    pub fn validate(&self) -> Result<(), InvalidParam> {
        check::non_negative("mu", self.mu)?;
        check::non_negative("theta_crit", self.theta_crit)?;
        if let Some(f) = self.limit_pull_off_force {
            check::positive("limit_pull_off_force", f)?;
        }
        if let Some(a) = self.damping {
            check::non_negative("damping", a)?;
        }
        if let Some(a) = self.rolling_damping {
            check::non_negative("rolling_damping", a)?;
        }
        if let Some(k) = self.rolling_stiffness {
            check::positive("rolling_stiffness", k)?;
        }
        check::positive("rolling_stiffness_factor", self.rolling_stiffness_factor)?;
        if let Some(m) = self.rolling_friction {
            check::non_negative("rolling_friction", m)?;
        }
        // `rolling = false` turns off what these three set: taking them would be silent.
        let given = [
            ("rolling_stiffness", self.rolling_stiffness),
            ("rolling_friction", self.rolling_friction),
            ("rolling_damping", self.rolling_damping),
        ];
        if let (false, Some((name, _))) = (self.rolling, given.iter().find(|(_, v)| v.is_some())) {
            return Err(InvalidParam::new(
                "rolling",
                false,
                format!("true when {name} is given (rolling = false turns off the rolling resistance it sets; remove one of the two)"),
            ));
        }
        Ok(())
    }

    /// Refuse the options that lose their meaning at surface energy `gamma` = 0 (no
    /// adhesion, the Hertz limit), where the sliding limit is `mu |F_ne|` and the seed's
    /// rolling resistance (spring `4 F_C ah^(3/2)`, dashpot and limit
    /// `4 F_C ah^(3/2) theta_crit R`) vanishes with `F_C`: `limit_pull_off_force`
    /// (it replaces `F_C` in the adhesive terms of the limits), and a constant
    /// `rolling_stiffness` without `rolling_friction` (its limit would be 0). Nothing is
    /// refused for `gamma > 0`. `theta_crit` and `rolling_stiffness_factor` are accepted
    /// and act on nothing at 0 (docs/contact.md).
    ///
    /// ```
    /// use jkrdem::contact::Resistance;
    /// let r = Resistance { limit_pull_off_force: Some(1e-7), ..Resistance::default() };
    /// assert!(r.check_surface_energy(0.05).is_ok());
    /// assert_eq!(r.check_surface_energy(0.0).unwrap_err().field, "limit_pull_off_force");
    /// assert!(Resistance::default().check_surface_energy(0.0).is_ok());
    /// ```
    pub fn check_surface_energy(&self, gamma: f64) -> Result<(), InvalidParam> {
        if gamma != 0.0 {
            return Ok(());
        }
        if let Some(f) = self.limit_pull_off_force {
            return Err(InvalidParam::new(
                "limit_pull_off_force",
                f,
                "absent at surface energy 0: it replaces the pull-off force F_C in the adhesive terms of the sliding and rolling limits, and there are none without adhesion (the sliding limit is mu |F_ne|)",
            ));
        }
        if let (true, Some(k), None) = (self.rolling, self.rolling_stiffness, self.rolling_friction) {
            return Err(InvalidParam::new(
                "rolling_stiffness",
                k,
                "absent at surface energy 0 unless rolling_friction is set: the seed's rolling limit 4 F_C ah^(3/2) theta_crit R is 0 without adhesion, so the spring would carry nothing",
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use crate::contact::{Resistance, SlipRule};

    #[test]
    fn defaults_are_marshall_2009_and_the_lammps_slip_rule() {
        let r = Resistance::default();
        assert_eq!((r.mu, r.theta_crit, r.rolling_stiffness_factor), (0.3, 0.01, 1.0));
        assert_eq!(r.slip_rule, SlipRule::Total);
        assert!(r.rolling && r.twisting);
        assert!(r.limit_pull_off_force.is_none() && r.damping.is_none() && r.rolling_damping.is_none());
        assert!(r.rolling_stiffness.is_none() && r.rolling_friction.is_none());
        let none = Resistance::none();
        assert_eq!((none.mu, none.theta_crit), (0.0, 0.0));
        assert_eq!(Resistance { mu: 0.3, theta_crit: 0.01, ..none }, r);
        // An empty study-file table is the default; unknown keys are refused.
        assert_eq!(toml::from_str::<Resistance>("").unwrap(), r);
        let t: Resistance = toml::from_str("mu = 0.5\nslip_rule = \"spring\"").unwrap();
        assert_eq!((t.mu, t.slip_rule, t.theta_crit), (0.5, SlipRule::Spring, 0.01));
        assert!(toml::from_str::<Resistance>("friction = 0.5").is_err());
    }

    #[test]
    fn validate_names_the_first_bad_field() {
        let d = Resistance::default();
        for (r, field) in [
            (Resistance { mu: f64::NAN, ..d }, "mu"),
            (Resistance { theta_crit: -1e-3, ..d }, "theta_crit"),
            (Resistance { limit_pull_off_force: Some(0.0), ..d }, "limit_pull_off_force"),
            (Resistance { damping: Some(-0.1), ..d }, "damping"),
            (Resistance { rolling_damping: Some(-0.1), ..d }, "rolling_damping"),
            (Resistance { rolling_stiffness: Some(0.0), ..d }, "rolling_stiffness"),
            (Resistance { rolling_stiffness_factor: 0.0, ..d }, "rolling_stiffness_factor"),
            (Resistance { rolling_friction: Some(-1.0), ..d }, "rolling_friction"),
            (Resistance { rolling: false, rolling_friction: Some(0.1), ..d }, "rolling"),
            (Resistance { rolling: false, rolling_damping: Some(0.1), ..d }, "rolling"),
        ] {
            assert_eq!(r.validate().unwrap_err().field, field);
        }
        let ok = Resistance {
            mu: 0.0,
            damping: Some(0.0),
            rolling_stiffness: Some(100.0),
            rolling_friction: Some(0.0),
            ..d
        };
        assert!(ok.validate().is_ok());
        assert!(Resistance { rolling: false, twisting: false, ..d }.validate().is_ok());
    }

    #[test]
    fn surface_energy_zero_refuses_only_the_options_that_lose_their_meaning() {
        let d = Resistance::default();
        let spring = Resistance { rolling_stiffness: Some(100.0), ..d };
        assert_eq!(spring.check_surface_energy(0.0).unwrap_err().field, "rolling_stiffness");
        assert!(spring.check_surface_energy(1e-12).is_ok());
        assert!(Resistance { rolling_friction: Some(0.1), ..spring }.check_surface_energy(0.0).is_ok());
        assert!(Resistance { rolling: false, ..spring }.check_surface_energy(0.0).is_ok());
        let fl = Resistance { limit_pull_off_force: Some(1e-7), ..d };
        assert_eq!(fl.check_surface_energy(0.0).unwrap_err().field, "limit_pull_off_force");
    }
}
