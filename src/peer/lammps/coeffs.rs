//! This model's contact law as LAMMPS `pair_style granular` coefficients, and back
//! (LAMMPS 29 Sep 2021, `jkr` + `damping tsuji` + `tangential mindlin` +
//! `rolling sds` + `twisting marshall`; docs/lammps.md, "The map").
//!
//! What maps exactly: the JKR normal force (`E* = E_L / (2 (1 - nu_L^2))`,
//! `F_C = 3 pi gamma R*`), the normal dashpot (LAMMPS's `tsuji` is
//! `poly(e_L) sqrt(m* (4/3) E* a)`, ours `alpha sqrt(m* (4/3) E* a)`: give it the
//! `e_L` with `poly(e_L) = alpha`), the tangential spring `8 G* a` and dashpot
//! (`x_gamma eta_N`), the sliding limit `mu |F_ne + 2 F_C|`, the twisting spring and
//! dashpot, and the `lammps` break rule. What only approximately: the seed's rolling
//! law (a spring `4 F_C ah^(3/2)` that stiffens with the contact) against `sds`'s
//! constant spring, matched at the zero-load equilibrium `ah = 1`; the twisting
//! limit (LAMMPS `(2/3) a`, ours `3 pi a / 16`: 13 % higher in LAMMPS); LAMMPS
//! counts the dashpot inside the sliding limit where we hold the spring alone.

use crate::contact::{BreakRule, ContactLaw, Pair, Resistance, SlipRule};
use crate::error::{Error, Result};
use serde::Serialize;

/// Coefficients of LAMMPS's `tsuji` polynomial, lowest power first: LAMMPS turns the
/// restitution `e_L` it is given into `alpha_L = sum c_k e_L^k` (its `pair_granular`
/// and `fix wall/gran` both).
pub const TSUJI: [f64; 7] = [1.2728, -4.2783, 11.087, -22.348, 27.467, -18.022, 4.8218];

/// LAMMPS's `tsuji` damping coefficient for the restitution `e_L` it is given \[-\]:
/// `alpha_L = 1.2728 - 4.2783 e + 11.087 e^2 - 22.348 e^3 + 27.467 e^4 - 18.022 e^5
/// + 4.8218 e^6` (Marshall 2009 Eq. 53, used by LAMMPS with the effective mass, so
/// that its `alpha_L` is this model's `alpha`, not `alpha / sqrt(2)`).
///
/// ```
/// use jkrdem::peer::lammps::coeffs::tsuji_alpha;
/// // LAMMPS asked for e = 0.86212 damps as this model's alpha for e = 0.9.
/// let a = jkrdem::contact::damping::alpha_from_restitution(0.9);
/// assert!((tsuji_alpha(0.86212) - a).abs() < 1e-4);
/// ```
pub fn tsuji_alpha(e: f64) -> f64 {
    TSUJI.iter().rev().fold(0.0, |acc, c| acc * e + c)
}

/// The restitution value to give LAMMPS's `tsuji` so that its polynomial yields the
/// damping coefficient `alpha` \[-\]: the root in [0, 1] of `tsuji_alpha(e) = alpha`
/// (the polynomial falls monotonically there, from 1.2728 to 3.0e-4), by bisection to
/// machine precision. `None` where `alpha` is outside that range.
///
/// ```
/// use jkrdem::peer::lammps::coeffs::{tsuji_alpha, tsuji_restitution};
/// let e = tsuji_restitution(0.3).unwrap();
/// assert!((tsuji_alpha(e) - 0.3).abs() < 1e-14);
/// assert!(tsuji_restitution(2.0).is_none());
/// ```
pub fn tsuji_restitution(alpha: f64) -> Option<f64> {
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    if !(tsuji_alpha(hi)..=tsuji_alpha(lo)).contains(&alpha) {
        return None;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if tsuji_alpha(mid) > alpha {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(if (tsuji_alpha(lo) - alpha).abs() <= (tsuji_alpha(hi) - alpha).abs() { lo } else { hi })
}

/// LAMMPS's normal damping of a `pair_coeff` (`damping ...` and the second `jkr` number).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "model", rename_all = "snake_case")]
pub enum NormalDamping {
    /// `damping tsuji` with restitution `e_L`: `eta_N = tsuji_alpha(e_L) sqrt(m* (4/3) E* a)`.
    Tsuji {
        /// The value given to LAMMPS \[-\].
        restitution: f64,
    },
    /// `damping velocity` with a constant `eta_N` [kg/s]; only 0 is this model's (undamped).
    Velocity {
        /// The constant dashpot [kg/s].
        eta: f64,
    },
}

/// LAMMPS `rolling sds k_roll gamma_roll mu_roll`: couple `R* (k_roll xi + gamma_roll v_L)`,
/// limited to `R* mu_roll |F_ne + 2 F_C|`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Sds {
    /// Rolling spring `k_roll` \[N/m\].
    pub stiffness: f64,
    /// Rolling dashpot `gamma_roll` [kg/s].
    pub damping: f64,
    /// Rolling friction `mu_roll` \[-\].
    pub friction: f64,
}

/// One LAMMPS `pair_coeff I J jkr ... ` set, SI units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PairCoeff {
    /// `jkr E`: Young's modulus given to LAMMPS \[Pa\]; `E* = E / (2 (1 - nu^2))`.
    pub youngs: f64,
    /// `jkr nu`: Poisson ratio given to LAMMPS \[-\] (enters only `E*`: the tangential
    /// stiffness is given explicitly).
    pub poisson: f64,
    /// `jkr gamma` (LAMMPS's "cohesion"): surface energy [J/m^2], `F_C = 3 pi gamma R*`.
    pub surface_energy: f64,
    /// The normal dashpot.
    pub damping: NormalDamping,
    /// `tangential mindlin k_t`: `8 G*` \[Pa\] (LAMMPS: `k_t a` \[N/m\]).
    pub tangential_stiffness: f64,
    /// `tangential mindlin x_gamma`: tangential dashpot over normal dashpot \[-\].
    pub tangential_damping: f64,
    /// `tangential mindlin mu_s`: sliding friction \[-\], limit `mu_s |F_ne + 2 F_C|`.
    pub friction: f64,
    /// `rolling sds ...`, or `rolling none`.
    pub rolling: Option<Sds>,
    /// `twisting marshall` (true) or `twisting none`.
    pub twisting: bool,
}

/// This model's law of one contact kind: the pair's effective quantities, the normal
/// damping, the break rule and the resistances (docs/contact.md).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PairLaw {
    /// Effective quantities: `R*`, `m*`, `E*`, `G*`, `gamma` (model.md §1).
    pub pair: Pair,
    /// Effective moment of inertia `I*` [kg m^2] (wall: the particle's `(2/5) m r^2`).
    pub inertia: f64,
    /// Normal damping coefficient `alpha` \[-\].
    pub alpha: f64,
    /// How contacts break.
    pub rule: BreakRule,
    /// Sliding, twisting and rolling resistance.
    pub resistance: Resistance,
}

/// How one coefficient relates to this model's law.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Mapping {
    /// The LAMMPS keyword and slot (`jkr E`, `rolling sds k_roll`).
    pub keyword: &'static str,
    /// The value written.
    pub value: f64,
    /// `exact` or `approximate`.
    pub fidelity: &'static str,
    /// What it is in this model's terms.
    pub meaning: String,
}

/// A coefficient set with the account of every number in it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Mapped {
    /// The coefficients.
    pub coeff: PairCoeff,
    /// One entry per number, in `pair_coeff` order.
    pub mappings: Vec<Mapping>,
}

impl PairLaw {
    /// The engine's contact law of this pair ([`ContactLaw`]: the packing engine
    /// evaluates exactly this), whose numbers the export reads.
    pub fn contact_law(&self) -> ContactLaw {
        ContactLaw::new(&self.pair, self.inertia, self.alpha, self.rule, &self.resistance)
    }

    /// LAMMPS coefficients for this law (`poisson`: the `nu` to write; it enters only
    /// `E*`). The numbers are read off the engine's [`ContactLaw`]: the dashpot ratio
    /// `eta_T / eta_N`, the sliding limit, and the rolling spring, dashpot and limit at
    /// the zero-load equilibrium contact `ah = 1` (where the seed's rolling law is
    /// matched). Fails, naming the input, where LAMMPS cannot represent the law: the
    /// `marshall` break rule (use `matching::match_sticking_velocity` first),
    /// `alpha` outside `tsuji`'s range, tangential damping without normal damping.
    ///
    /// ```
    /// use jkrdem::contact::{BreakRule, Pair, Particle, Resistance};
    /// use jkrdem::peer::lammps::coeffs::PairLaw;
    /// let p = Particle::new(5e-6, 2500.0, 7e10, 0.17).unwrap();
    /// let law = PairLaw { pair: Pair::particles(&p, &p, 0.05).unwrap(), inertia: 0.2 * p.mass() * 25e-12,
    ///     alpha: 0.1, rule: BreakRule::Lammps, resistance: Resistance::default() };
    /// let m = law.to_lammps(0.17).unwrap();
    /// assert!((m.coeff.youngs / 7e10 - 1.0).abs() < 1e-12); // the particle's own E for a like pair
    /// ```
    pub fn to_lammps(&self, poisson: f64) -> Result<Mapped> {
        let p = &self.pair;
        let r = &self.resistance;
        if self.rule != BreakRule::Lammps {
            return Err(Error::Input(format!(
                "contact.break_rule = \"{}\" cannot be written for LAMMPS, whose contacts break at the tensile force peak: export with --match sticking-velocity (a surface energy that gives LAMMPS this law's sticking velocity), or use break_rule = \"lammps\"",
                self.rule.name()
            )));
        }
        let law = self.contact_law();
        let f_c = law.normal.pull_off_force;
        let mut maps = Vec::new();
        let mut add = |keyword, value, exact: bool, meaning: String| {
            maps.push(Mapping { keyword, value, fidelity: if exact { "exact" } else { "approximate" }, meaning });
            value
        };
        let e_l = add(
            "jkr E",
            2.0 * (1.0 - poisson * poisson) * p.youngs,
            true,
            format!("2 (1 - nu^2) E*, E* = {:e} Pa the pair's effective modulus (model.md §1)", p.youngs),
        );
        let damping = if self.alpha == 0.0 {
            add("jkr damping (velocity)", 0.0, true, "undamped: alpha = 0".into());
            NormalDamping::Velocity { eta: 0.0 }
        } else {
            let e = tsuji_restitution(self.alpha).ok_or_else(|| {
                Error::Input(format!(
                    "contact.damping: alpha = {} cannot be written for LAMMPS's tsuji damping, whose polynomial spans alpha in [{:.4e}, {:.4}] (Hertz restitution about 0.114 to 0.99987)",
                    self.alpha,
                    tsuji_alpha(1.0),
                    tsuji_alpha(0.0)
                ))
            })?;
            add(
                "jkr damping (tsuji e)",
                e,
                true,
                format!(
                    "NOT a restitution: the e whose tsuji polynomial gives this model's alpha = {} (Hertz restitution {:.6}); docs/lammps.md",
                    self.alpha,
                    crate::contact::damping::restitution_from_alpha(self.alpha)
                ),
            );
            NormalDamping::Tsuji { restitution: e }
        };
        let gamma = add("jkr gamma", p.surface_energy, true, "surface energy, F_C = 3 pi gamma R*, w = 2 gamma".into());
        let kt = add(
            "tangential mindlin k_t",
            8.0 * law.shear,
            true,
            format!("8 G*, G* = {:e} Pa (k_T = 8 G* a)", law.shear),
        );
        // Both dashpots grow as sqrt(a): their ratio is the law's eta_T / eta_N at any a.
        let xg = if law.alpha_t == 0.0 {
            0.0
        } else if law.normal.eta_scale == 0.0 {
            return Err(Error::Input(format!(
                "contact.resistance.damping = {}: LAMMPS sets the tangential dashpot as a multiple of the normal one, which is 0 here (alpha = 0)",
                law.alpha_t
            )));
        } else {
            law.eta_t_scale / law.normal.eta_scale
        };
        add(
            "tangential mindlin x_gamma",
            xg,
            true,
            format!("eta_T / eta_N = (alpha_t / alpha) sqrt(8 G* / ((4/3) E*)), alpha_t = {}", law.alpha_t),
        );
        let mu = add(
            "tangential mindlin mu_s",
            law.mu * law.limit_force / f_c,
            true,
            format!("mu F_L / F_C = {} x {}: limit mu_s |F_ne + 2 F_C| (Eq. 3a)", law.mu, law.limit_force / f_c),
        );
        add(
            "slip rule",
            0.0,
            r.slip_rule == SlipRule::Total,
            match r.slip_rule {
                SlipRule::Total => "slip_rule = total: spring and dashpot together carry the limit, as LAMMPS".into(),
                SlipRule::Spring => "slip_rule = spring: this model resets the spring alone to the limit, LAMMPS spring and dashpot together (about 1 % in sliding impacts of adhesive fines; set slip_rule = \"total\" to match: docs/oblique.md)".into(),
            },
        );
        let rolling = if !r.rolling { None } else { Some(Self::rolling(&law, r, &mut add)) };
        if r.twisting {
            add(
                "twisting marshall",
                0.0,
                false,
                "spring k_T a^2 / 2 and dashpot eta_T a^2 / 2 exact; limit (2/3) a mu_s |F_ne + 2 F_C| against the seed's (3 pi / 16) a: 13.2 % higher in LAMMPS".into(),
            );
        }
        let coeff = PairCoeff {
            youngs: e_l,
            poisson,
            surface_energy: gamma,
            damping,
            tangential_stiffness: kt,
            tangential_damping: xg,
            friction: mu,
            rolling,
            twisting: r.twisting,
        };
        Ok(Mapped { coeff, mappings: maps })
    }

    /// The `sds` rolling coefficients: the law's rolling spring, dashpot and limit at
    /// the zero-load equilibrium contact `ah = 1` (where `F_ne = 0`), over `R*`: exact
    /// for the peer-mapping options (`rolling_stiffness`, `rolling_friction`), which
    /// do not change with the contact; the seed law's (Eqs. 1d, 3c) otherwise.
    fn rolling(law: &ContactLaw, r: &Resistance, add: &mut impl FnMut(&'static str, f64, bool, String) -> f64) -> Sds {
        let rs = law.radius;
        let f_c = law.normal.pull_off_force;
        let k_exact = r.rolling_stiffness.is_some();
        let k_text = if k_exact {
            "rolling_stiffness as given (couple k_roll R* xi)".to_string()
        } else {
            format!(
                "the seed's k_R / R* = 4 c_R F_C ah^(3/2) / R* at ah = 1 (zero load), c_R = {}: LAMMPS's spring does not stiffen with the contact",
                r.rolling_stiffness_factor
            )
        };
        let k = add("rolling sds k_roll", law.rolling_stiffness(1.0) / rs, k_exact, k_text);
        // eta_R = eta_r_scale ah^(3/4) (seed) or eta_r_scale (constant spring): at ah = 1 both eta_r_scale.
        let g = add(
            "rolling sds gamma_roll",
            law.eta_r_scale / rs,
            k_exact,
            format!(
                "eta_R / R* at ah = 1, eta_R = alpha_r sqrt(I* k_R / R*), alpha_r = {}",
                r.rolling_damping.unwrap_or(law.alpha_t)
            ),
        );
        // |F_ne + 2 F_C| = 2 F_C at ah = 1.
        let mu = law.rolling_limit(1.0) / (rs * 2.0 * f_c);
        let (exact, text) = match r.rolling_friction {
            Some(m) => (true, format!("rolling_friction x F_L / F_C = {m} x {}", law.limit_force / f_c)),
            None => (
                false,
                format!(
                    "2 theta_crit F_L / F_C (theta_crit = {}): the seed's limit 4 F_L ah^(3/2) theta_crit R at ah = 1",
                    law.theta_crit
                ),
            ),
        };
        let mu = add("rolling sds mu_roll", mu, exact, text);
        Sds { stiffness: k, damping: g, friction: mu }
    }
}

impl PairCoeff {
    /// The `pair_coeff` arguments after the two type fields, numbers in shortest
    /// round-trip form.
    ///
    /// ```
    /// use jkrdem::peer::lammps::coeffs::{NormalDamping, PairCoeff};
    /// let c = PairCoeff { youngs: 7e10, poisson: 0.17, surface_energy: 0.05,
    ///     damping: NormalDamping::Velocity { eta: 0.0 }, tangential_stiffness: 1e11,
    ///     tangential_damping: 0.0, friction: 0.3, rolling: None, twisting: false };
    /// assert_eq!(c.args(), "jkr 7e10 0e0 0.17 0.05 damping velocity tangential mindlin 1e11 0e0 0.3 rolling none twisting none");
    /// ```
    pub fn args(&self) -> String {
        let (d, model) = match self.damping {
            NormalDamping::Tsuji { restitution } => (restitution, "tsuji"),
            NormalDamping::Velocity { eta } => (eta, "velocity"),
        };
        let mut s = format!(
            "jkr {:e} {:e} {} {} damping {model} tangential mindlin {:e} {:e} {}",
            self.youngs,
            d,
            self.poisson,
            self.surface_energy,
            self.tangential_stiffness,
            self.tangential_damping,
            self.friction
        );
        match self.rolling {
            Some(r) => s.push_str(&format!(" rolling sds {:e} {:e} {}", r.stiffness, r.damping, r.friction)),
            None => s.push_str(" rolling none"),
        }
        s.push_str(if self.twisting { " twisting marshall" } else { " twisting none" });
        s
    }

    /// The effective modulus LAMMPS uses, `E* = E / (2 (1 - nu^2))` \[Pa\].
    pub fn effective_modulus(&self) -> f64 {
        self.youngs / (2.0 * (1.0 - self.poisson * self.poisson))
    }

    /// The damping coefficient LAMMPS applies, in this model's convention \[-\]; `None`
    /// for a nonzero constant (`velocity`) dashpot, which this model does not have.
    pub fn alpha(&self) -> Option<f64> {
        match self.damping {
            NormalDamping::Tsuji { restitution } => Some(tsuji_alpha(restitution)),
            NormalDamping::Velocity { eta } => (eta == 0.0).then_some(0.0),
        }
    }

    /// This model's law of the contact these coefficients describe, for a pair of
    /// effective radius `radius` \[m\], mass `mass` \[kg\] and moment of inertia
    /// `inertia` [kg m^2]: the `lammps` break rule, the sliding limit with the pair's
    /// `F_C`, the `sds` rolling as the peer-mapping options (`rolling_stiffness`,
    /// `rolling_friction`, `rolling_damping`), and `twisting marshall` as the seed's
    /// twisting. The inverse of [`PairLaw::to_lammps`] where that is exact.
    pub fn to_law(&self, radius: f64, mass: f64, inertia: f64) -> Result<PairLaw> {
        let alpha = self.alpha().ok_or_else(|| {
            Error::Input(format!(
                "damping velocity {}: a constant normal dashpot is not this model's (allowed: damping tsuji, or velocity with 0)",
                match self.damping {
                    NormalDamping::Velocity { eta } => eta,
                    NormalDamping::Tsuji { restitution } => restitution,
                }
            ))
        })?;
        let e_star = self.effective_modulus();
        let pair = Pair {
            radius,
            mass,
            youngs: e_star,
            shear: self.tangential_stiffness / 8.0,
            surface_energy: self.surface_energy,
        };
        let alpha_t =
            if alpha == 0.0 { 0.0 } else { self.tangential_damping * alpha / (6.0 * pair.shear / e_star).sqrt() };
        let mut resistance = Resistance {
            mu: self.friction,
            theta_crit: 0.0,
            damping: Some(alpha_t),
            rolling: self.rolling.is_some(),
            twisting: self.twisting,
            slip_rule: SlipRule::Total,
            ..Resistance::default()
        };
        if let Some(r) = self.rolling {
            resistance.rolling_stiffness = Some(r.stiffness);
            resistance.rolling_friction = Some(r.friction);
            resistance.rolling_damping = Some(r.damping * radius / (inertia * r.stiffness).sqrt());
            // The seed law's angle at the equilibrium contact, for the record.
            resistance.theta_crit = r.friction / 2.0;
        }
        Ok(PairLaw { pair, inertia, alpha, rule: BreakRule::Lammps, resistance })
    }
}

/// Effective moment of inertia `I* = (1/I_i + 1/I_j)^-1` [kg m^2] of spheres of mass
/// `m` \[kg\] and radius `r` \[m\] (`I = (2/5) m r^2`): `pair_particle` true for two
/// identical spheres, false for a sphere on a wall (`I* = I`).
///
/// ```
/// let i = jkrdem::peer::lammps::coeffs::inertia(1.0, 1.0, true);
/// assert!((i - 0.2).abs() < 1e-15);
/// ```
pub fn inertia(m: f64, r: f64, pair_particle: bool) -> f64 {
    let i = crate::contact::pair::sphere_inertia(m, r);
    if pair_particle {
        0.5 * i
    } else {
        i
    }
}

/// The Hertz contact duration `2.868 (m*^2 / (R* E*^2 v))^(1/5)` \[s\] of a pair at
/// impact speed `v` \[m/s\] (model.md §4).
pub fn hertz_time(pair: &Pair, v: f64) -> f64 {
    2.868 * (pair.mass * pair.mass / (pair.radius * pair.youngs * pair.youngs * v)).powf(0.2)
}

/// The adhesive time scale `delta_C / v` \[s\]: the time to cross the neck at speed `v`
/// \[m/s\]. A fixed-step code finds the snap-in and the break each up to one step late,
/// an energy error of about `F_C v dt` (docs/performance.md): this scale sets the step.
pub fn neck_time(pair: &Pair, v: f64) -> f64 {
    pair.critical_overlap() / v
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::Particle;

    #[test]
    fn tsuji_falls_monotonically_on_the_unit_interval() {
        let mut last = f64::INFINITY;
        for k in 0..=10_000 {
            let a = tsuji_alpha(k as f64 / 10_000.0);
            assert!(a < last, "not falling at e = {}", k as f64 / 1e4);
            last = a;
        }
        assert!((tsuji_alpha(0.0) - 1.2728).abs() < 1e-15);
    }

    #[test]
    fn the_coefficients_come_back_to_the_law() {
        let p = Particle::new(5e-6, 2500.0, 7e10, 0.17).unwrap();
        let pair = Pair::particles(&p, &p, 0.05).unwrap();
        let res = Resistance {
            mu: 0.4,
            damping: Some(0.2),
            rolling_stiffness: Some(200.0),
            rolling_friction: Some(0.1),
            rolling_damping: Some(0.7),
            ..Resistance::default()
        };
        let law = PairLaw {
            pair,
            inertia: inertia(p.mass(), p.radius, true),
            alpha: 0.3,
            rule: BreakRule::Lammps,
            resistance: res,
        };
        let back = law.to_lammps(0.17).unwrap().coeff.to_law(pair.radius, pair.mass, law.inertia).unwrap();
        let rel = |a: f64, b: f64| (a / b - 1.0).abs();
        assert!(rel(back.pair.youngs, pair.youngs) < 1e-14);
        assert!(rel(back.pair.shear, pair.shear) < 1e-14);
        assert!(rel(back.alpha, 0.3) < 1e-13);
        assert!(rel(back.resistance.damping.unwrap(), 0.2) < 1e-12);
        assert!(rel(back.resistance.rolling_damping.unwrap(), 0.7) < 1e-12);
        assert_eq!(back.resistance.rolling_stiffness, Some(200.0));
        assert_eq!(back.resistance.mu, 0.4);
    }

    #[test]
    fn marshall_and_out_of_range_damping_are_refused() {
        let p = Particle::new(5e-6, 2500.0, 7e10, 0.17).unwrap();
        let pair = Pair::particles(&p, &p, 0.05).unwrap();
        let law =
            PairLaw { pair, inertia: 1.0, alpha: 0.3, rule: BreakRule::Marshall, resistance: Resistance::default() };
        assert!(law.to_lammps(0.17).unwrap_err().to_string().contains("--match sticking-velocity"));
        let law = PairLaw { rule: BreakRule::Lammps, alpha: 1.5, ..law };
        assert!(law.to_lammps(0.17).unwrap_err().to_string().contains("tsuji"));
    }
}
