//! The full contact of the packing engine: JKR normal force (seed Eq. 1a) with
//! sliding, twisting and rolling spring-dashpot-sliders (seed Eqs. 1b-1d, limits
//! 3a-3c; model.md §3). Conventions are stated in docs/contact.md.

use super::history::{to_tangent_plane, ContactHistory};
use super::jkr::{self, BreakRule, X_END};
use super::normal::NormalLaw;
use super::pair::Pair;
use super::resistance::Resistance;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Everything needed to evaluate one contact of a pair type: a plain value.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ContactLaw {
    /// Normal JKR law (force, hysteresis, damping).
    pub normal: NormalLaw,
    /// Effective radius `R` \[m\].
    pub radius: f64,
    /// Effective mass `m*` \[kg\].
    pub mass: f64,
    /// Effective moment of inertia `I* = (1/I_i + 1/I_j)^-1` \[kg m^2\] (wall: `I_i`).
    pub inertia: f64,
    /// Effective shear modulus `G` \[Pa\].
    pub shear: f64,
    /// Damping coefficient `alpha_t` \[-\] of the tangential, twisting and rolling dashpots.
    pub alpha_t: f64,
    /// Friction coefficient `mu` \[-\].
    pub mu: f64,
    /// Critical rolling angle `theta_crit` \[rad\].
    pub theta_crit: f64,
    /// Pull-off force used in the sliding and rolling limits \[N\].
    pub limit_force: f64,
    /// `alpha_t sqrt(m* 8 G a0)` [kg/s]: `eta_T = this * ah^(1/2)`.
    pub eta_t_scale: f64,
    /// `alpha_r sqrt(I* 4 F_C / R)` [kg m/s] (`alpha_r`: `Resistance::rolling_damping`,
    /// default `alpha_t`): `eta_R = this * ah^(3/4)`; with a constant rolling spring
    /// `k_roll`, `alpha_r sqrt(I* k_roll)`, and `eta_R = this`.
    pub eta_r_scale: f64,
    /// Scaled overlap `delta R / a0^2` at which the contact breaks.
    pub scaled_break: f64,
    /// Constant rolling spring `k_roll` \[N/m\] (`Resistance::rolling_stiffness`), or
    /// `None`: the seed's `k_R = 4 F_C ah^(3/2)`.
    pub rolling_k: Option<f64>,
    /// Multiplier `c_R` of the seed's rolling spring (`Resistance::rolling_stiffness_factor`).
    pub rolling_factor: f64,
    /// Rolling friction `mu_r` \[-\] (`Resistance::rolling_friction`), or `None`: the
    /// seed's rolling limit.
    pub rolling_mu: Option<f64>,
    /// Whether the rolling resistance acts.
    pub rolling: bool,
    /// Whether the twisting resistance acts.
    pub twisting: bool,
}

impl ContactLaw {
    /// The law of `pair` (with moment of inertia `inertia` \[kg m^2\] as above), normal
    /// damping `alpha`, break rule `rule` and resistances `res`.
    pub fn new(pair: &Pair, inertia: f64, alpha: f64, rule: BreakRule, res: &Resistance) -> Self {
        let normal = NormalLaw::new(pair, alpha, rule);
        let alpha_t = res.damping.unwrap_or(alpha);
        Self {
            eta_t_scale: alpha_t * (pair.mass * 8.0 * pair.shear * normal.a0).sqrt(),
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
            scaled_break: rule.scaled_break_overlap(),
            normal,
            radius: pair.radius,
            mass: pair.mass,
            inertia,
            shear: pair.shear,
            alpha_t,
            mu: res.mu,
            theta_crit: res.theta_crit,
            limit_force: res.limit_pull_off_force.unwrap_or(normal.pull_off_force),
        }
    }

    /// Tangential stiffness `k_T = 8 G a` \[N/m\] (seed Eq. 1b).
    #[inline]
    pub fn tangential_stiffness(&self, a: f64) -> f64 {
        8.0 * self.shear * a
    }

    /// Sliding limit `F_S,crit = mu F_L |4 (ah^3 - ah^(3/2)) + 2|` \[N\] (seed Eq. 3a),
    /// `F_L` = [`ContactLaw::limit_force`].
    #[inline]
    pub fn sliding_limit(&self, ah: f64) -> f64 {
        let s = ah * ah.sqrt();
        self.mu * self.limit_force * (4.0 * (s * s - s) + 2.0).abs()
    }

    /// Twisting limit `M_T,crit = 3 pi a F_S,crit / 16` \[N m\] (seed Eq. 3b); 0 without
    /// twisting resistance.
    #[inline]
    pub fn twisting_limit(&self, ah: f64) -> f64 {
        if !self.twisting {
            return 0.0;
        }
        3.0 * PI * ah * self.normal.a0 * self.sliding_limit(ah) / 16.0
    }

    /// Rolling stiffness `k_R = c_R 4 F_C ah^(3/2)` \[N\] acting on the rolling
    /// displacement (seed Eq. 1d, `c_R` = [`ContactLaw::rolling_factor`], default 1), or
    /// `k_roll R` with a constant rolling spring; 0 without rolling resistance.
    #[inline]
    pub fn rolling_stiffness(&self, ah: f64) -> f64 {
        if !self.rolling {
            return 0.0;
        }
        match self.rolling_k {
            Some(k) => k * self.radius,
            None => 4.0 * self.rolling_factor * self.normal.pull_off_force * ah * ah.sqrt(),
        }
    }

    /// Rolling limit `M_R,crit = 4 F_L ah^(3/2) theta_crit R` \[N m\] (seed Eq. 3c), or
    /// `mu_r F_L |4 (ah^3 - ah^(3/2)) + 2| R` with a rolling friction `mu_r`; 0 without
    /// rolling resistance.
    #[inline]
    pub fn rolling_limit(&self, ah: f64) -> f64 {
        if !self.rolling {
            return 0.0;
        }
        let s = ah * ah.sqrt();
        match self.rolling_mu {
            Some(mu_r) => mu_r * self.limit_force * (4.0 * (s * s - s) + 2.0).abs() * self.radius,
            None => 4.0 * self.limit_force * s * self.theta_crit * self.radius,
        }
    }
}

/// Relative kinematics of a contact, particle `i` against `j` (or a wall).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kinematics {
    /// Unit normal from the centre of `i` towards `j` (wall: towards the wall).
    pub n: Vector3<f64>,
    /// Overlap `delta` \[m\] (negative in a neck).
    pub delta: f64,
    /// Relative translational velocity `v_i - v_j` \[m/s\].
    pub dv: Vector3<f64>,
    /// Angular velocity of `i` [rad/s].
    pub w_i: Vector3<f64>,
    /// Angular velocity of `j` [rad/s] (wall: zero).
    pub w_j: Vector3<f64>,
    /// Lever arm of `i`, centre to contact plane \[m\]: `r_i - delta/2` (wall: `r_i - delta`).
    pub lever_i: f64,
    /// Lever arm of `j` \[m\]: `r_j - delta/2` (wall: 0).
    pub lever_j: f64,
}

/// Loads of one contact: on `i`; `j` gets `-force` and `torque_j`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContactLoad {
    /// Force on `i` \[N\].
    pub force: Vector3<f64>,
    /// Torque on `i` \[N m\].
    pub torque_i: Vector3<f64>,
    /// Torque on `j` \[N m\].
    pub torque_j: Vector3<f64>,
    /// Normal force on `i` along `-n`, repulsive positive (elastic + damping) \[N\].
    pub normal_force: f64,
    /// Normalised contact radius `ah` \[-\].
    pub ah: f64,
    /// Whether the sliding spring is at its limit this step.
    pub sliding: bool,
    /// Whether the twisting spring is at its limit this step.
    pub twisting: bool,
    /// Whether the rolling spring is at its limit this step.
    pub rolling: bool,
}

/// Advance the springs of an existing contact by `dt` \[s\] and return its loads, or
/// `None` where the contact breaks (overlap below the break overlap).
///
/// Per spring (model.md §3; docs/contact.md): rotate the stored spring into the
/// current tangent plane (project and rescale), add `velocity * dt`, form the trial
/// load `-(k s + eta v)`; above the limit the load is the limit in the trial
/// direction and the spring is reset to the critical stretch `limit / k`.
/// - sliding (Eq. 1b): `v_t` = tangential part of `v_i - v_j + (l_i w_i + l_j w_j) x n`,
///   `k_T = 8 G a`, `eta_T = alpha_t sqrt(m* k_T)`; force on `i` at its contact point.
/// - twisting (Eq. 1c): `Omega = (w_i - w_j) . n`, stiffness `k_T a^2/2`, damping
///   `eta_T a^2/2`; torque on `i` `M n`, on `j` `-M n`.
/// - rolling (Eq. 1d): `v_L = -R (w_i - w_j) x n` (Kuhn & Bagi; Marshall 2009),
///   `k_R = 4 F_C ah^(3/2)`, `eta_R = alpha_t sqrt(I* k_R / R)`; the rolling
///   resistance `F_R = k_R zeta + eta_R v_L` gives the couple `n x F_R` on `i` and its
///   opposite on `j`, `|M_R| = |F_R|`.
#[inline(always)]
pub fn evaluate(law: &ContactLaw, hist: &mut ContactHistory, k: &Kinematics, dt: f64) -> Option<ContactLoad> {
    let x = solve_x(law, k.delta / law.normal.overlap_scale, hist.x)?;
    hist.x = x;
    let n = k.n;
    let x3 = x * x * x;
    let ah = x * x;
    let a = ah * law.normal.a0;
    let f_scaled = 4.0 * x3 * (x3 - 1.0);
    let nc = super::normal::NormalContact {
        ah,
        a,
        force: law.normal.pull_off_force * f_scaled,
        eta: law.normal.eta_scale * x,
    };
    // Relative velocity of the contact points, i against j.
    let vc = k.dv + (k.w_i * k.lever_i + k.w_j * k.lever_j).cross(&n);
    let vn = vc.dot(&n);
    let vt = vc - n * vn;
    let fn_total = nc.force + nc.eta * vn;
    let mut load = ContactLoad { force: -n * fn_total, normal_force: fn_total, ah, ..ContactLoad::default() };
    // Sliding.
    let kt = law.tangential_stiffness(a);
    let eta_t = law.eta_t_scale * x;
    let fs_crit = law.mu * law.limit_force * (f_scaled + 2.0).abs();
    let mut s = to_tangent_plane(hist.slide, &n) + vt * dt;
    let mut ft = -(s * kt + vt * eta_t);
    let ft_len2 = ft.norm_squared();
    if ft_len2 > fs_crit * fs_crit {
        ft *= fs_crit / ft_len2.sqrt();
        s = -ft / kt;
        load.sliding = true;
    }
    hist.slide = s;
    load.force += ft;
    let ti = (n * k.lever_i).cross(&ft);
    let tj = (n * k.lever_j).cross(&ft);
    // Twisting.
    let mut mt = 0.0;
    if law.twisting {
        let omega_t = (k.w_i - k.w_j).dot(&n);
        let ktw = 0.5 * kt * a * a;
        let etw = 0.5 * eta_t * a * a;
        let mt_crit = 3.0 * PI * a * fs_crit / 16.0;
        let mut phi = hist.twist + omega_t * dt;
        mt = -(ktw * phi + etw * omega_t);
        if mt.abs() > mt_crit {
            mt = mt_crit.copysign(mt);
            phi = -mt / ktw;
            load.twisting = true;
        }
        hist.twist = phi;
    }
    // Rolling.
    let mut mr = Vector3::zeros();
    if law.rolling {
        let vl = -(k.w_i - k.w_j).cross(&n) * law.radius;
        let (kr, eta_r) = match law.rolling_k {
            Some(k_roll) => (k_roll * law.radius, law.eta_r_scale),
            None => (4.0 * law.rolling_factor * law.normal.pull_off_force * x3, law.eta_r_scale * x * x.sqrt()),
        };
        let mr_crit = match law.rolling_mu {
            Some(mu_r) => mu_r * law.limit_force * (f_scaled + 2.0).abs() * law.radius,
            None => 4.0 * law.limit_force * x3 * law.theta_crit * law.radius,
        };
        let mut z = to_tangent_plane(hist.roll, &n) + vl * dt;
        let mut fr = z * kr + vl * eta_r;
        let fr_len2 = fr.norm_squared();
        if fr_len2 > mr_crit * mr_crit {
            fr *= mr_crit / fr_len2.sqrt();
            z = fr / kr;
            load.rolling = true;
        }
        hist.roll = z;
        mr = n.cross(&fr);
    }
    load.torque_i = ti + n * mt + mr;
    load.torque_j = tj - n * mt - mr;
    Some(load)
}

/// `x = ah^(1/2)` on the attached branch at scaled overlap `d` (model.md §2), or `None`
/// below the break overlap. Warm start from the previous `x_prev` (> 0): Newton steps
/// on `x^4 - (2/3) x = d`, accepted once a step is below `1e-8 x` and `x` is at least
/// `X_END + 0.05` from the branch end (there the Newton constant `g''/(2 g')` is at
/// most 11, so the error left after the step is below `1.1e-15 x`; tested against
/// [`jkr::branch_x`]); otherwise the closed-form solve [`jkr::branch_x`].
#[inline(always)]
pub fn solve_x(law: &ContactLaw, d: f64, x_prev: f64) -> Option<f64> {
    if d < law.scaled_break {
        return None;
    }
    if x_prev > X_END + 0.1 {
        let mut x = x_prev;
        for _ in 0..4 {
            let x3 = x * x * x;
            let step = (x * (x3 - 2.0 / 3.0) - d) / (4.0 * x3 - 2.0 / 3.0);
            x -= step;
            if step.abs() <= 1e-8 * x {
                if x > X_END + 0.05 {
                    return Some(x);
                }
                break;
            }
        }
    }
    let x = jkr::branch_x(d)?;
    (x >= law.normal.rule.x_break()).then_some(x)
}

/// Elastic energy stored in the normal spring of an attached contact \[J\]: the work
/// from snap-in (`delta = 0`), `F_C (a0^2/R) u(x)` (see [`super::jkr::scaled_energy`]).
pub fn normal_energy(law: &ContactLaw, delta: f64) -> Option<f64> {
    let x = super::jkr::branch_x(delta / law.normal.overlap_scale)?;
    Some(law.normal.pull_off_force * law.normal.overlap_scale * super::jkr::scaled_energy(x))
}
