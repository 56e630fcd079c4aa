//! The contact law written once, over a [`Lane`] (`f64`: one contact,
//! [`F4`](super::lane::F4): four): the scalar `full::evaluate` and
//! the batch kernel (`batch`) both call these functions, so every lane
//! performs exactly the floating-point operations of the scalar path, in the same order.
//!
//! Formulas: seed Eqs. 1a-1d and limits 3a-3c (model.md §2-3, docs/contact.md), in
//! `x = ah^(1/2)` (so `ah^(3/2) = x^3`), written in the length and force units of
//! `normal` with the adhesion number `c` (1: JKR, `a_u = a0`, `F_u = F_C`;
//! 0: no adhesion, the Hertz limit): every adhesive term carries `c`, so one law
//! serves both, and with `c = 1` it performs the operations of the JKR forms exactly.
//! Units SI.

pub(crate) use super::jkr::scaled_force_of as scaled_force;
use super::jkr::X_END;
use super::lane::{Lane, Mask};
use super::params::ContactLaw;
use super::vec3::V3;
use std::f64::consts::PI;

/// The numbers of a [`ContactLaw`] the law needs, one per lane.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct LawNumbers<L> {
    /// `a_u^2 / R` \[m\] (`a0^2 / R` with adhesion).
    pub(crate) overlap_scale: L,
    /// Scaled break overlap \[-\] (0 without adhesion).
    pub(crate) scaled_break: L,
    /// Length unit `a_u` \[m\] (`a0` with adhesion).
    pub(crate) length_unit: L,
    /// Force unit `F_u` \[N\] (`F_C` with adhesion).
    pub(crate) force_unit: L,
    /// Adhesion number `c` \[-\]: 1, or 0 without adhesion.
    pub(crate) adhesion: L,
    /// `(2/3) c` \[-\]: the adhesive term of the scaled overlap.
    pub(crate) adhesion_overlap: L,
    /// `2 c` \[-\]: the adhesive term of the sliding limit.
    pub(crate) adhesion_limit: L,
    /// See [`warm_start`].
    pub(crate) x_warm: L,
    /// See [`accepted`].
    pub(crate) x_accept: L,
    /// `eta_N / x` [kg/s].
    pub(crate) eta_scale: L,
    /// `G` \[Pa\].
    pub(crate) shear: L,
    /// `eta_T / x` [kg/s].
    pub(crate) eta_t_scale: L,
    /// `mu F_L` \[N\].
    pub(crate) mu_limit: L,
    /// `F_L` \[N\] (`F_u` without adhesion).
    pub(crate) limit_force: L,
    /// `R` \[m\].
    pub(crate) radius: L,
    /// `k_roll` \[N/m\] (0 without a constant rolling spring).
    pub(crate) rolling_k: L,
    /// `c_R c` \[-\] (0 without adhesion: the seed's spring `4 F_C ah^(3/2)` vanishes).
    pub(crate) rolling_factor: L,
    /// See [`ContactLaw::eta_r_scale`].
    pub(crate) eta_r_scale: L,
    /// `mu_r` \[-\] (0 without rolling friction).
    pub(crate) rolling_mu: L,
    /// `theta_crit c` \[rad\] (0 without adhesion: the seed's limit
    /// `4 F_C ah^(3/2) theta_crit R` vanishes).
    pub(crate) theta_crit: L,
}

/// The constants of the branch solve for a law with (`true`) or without adhesion:
/// `((2/3) c, x_warm, x_accept)` (see [`newton_step`], [`warm_start`], [`accepted`]).
#[inline(always)]
pub(crate) fn solve_constants(adhesive: bool) -> (f64, f64, f64) {
    if adhesive {
        (2.0 / 3.0, X_END + 0.1, X_END + 0.05)
    } else {
        (0.0, 0.0, 0.0)
    }
}

impl LawNumbers<f64> {
    /// The numbers of `law`.
    #[inline(always)]
    pub(crate) fn of(law: &ContactLaw) -> Self {
        let n = &law.normal;
        let c = n.adhesion();
        let (adhesion_overlap, x_warm, x_accept) = solve_constants(n.adhesive);
        Self {
            overlap_scale: n.overlap_scale,
            scaled_break: law.scaled_break,
            length_unit: n.length_unit,
            force_unit: n.force_unit,
            adhesion: c,
            adhesion_overlap,
            adhesion_limit: 2.0 * c,
            x_warm,
            x_accept,
            eta_scale: n.eta_scale,
            shear: law.shear,
            eta_t_scale: law.eta_t_scale,
            mu_limit: law.mu * law.limit_force,
            limit_force: law.limit_force,
            radius: law.radius,
            rolling_k: law.rolling_k.unwrap_or(0.0),
            rolling_factor: law.rolling_factor * c,
            eta_r_scale: law.eta_r_scale,
            rolling_mu: law.rolling_mu.unwrap_or(0.0),
            theta_crit: law.theta_crit * c,
        }
    }
}

/// The switches of a law; a batch runs lanes with the switches of its lane 0.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Switches {
    rolling: bool,
    twisting: bool,
    constant_rolling_spring: bool,
    rolling_friction: bool,
    /// [`super::resistance::SlipRule::Total`]: a slipping spring is reset so that spring
    /// and dashpot together carry the limit.
    slip_total: bool,
}

impl Switches {
    /// The switches of `law`.
    #[inline(always)]
    pub(crate) fn of(law: &ContactLaw) -> Self {
        Self {
            rolling: law.rolling,
            twisting: law.twisting,
            constant_rolling_spring: law.rolling_k.is_some(),
            rolling_friction: law.rolling_mu.is_some(),
            slip_total: law.slip_total,
        }
    }
}

/// One Newton step on `g(x) = x^4 - (2/3) c x = d` from `x` (model.md §2), with
/// `third2 = (2/3) c`: the new `x`, and whether the step was at most `1e-8` of it.
#[inline(always)]
pub(crate) fn newton_step<L: Lane>(x: L, d: L, third2: L) -> (L, L::Mask) {
    let x3 = x * x * x;
    let step = (x * (x3 - third2) - d) / (L::splat(4.0) * x3 - third2);
    let x = x - step;
    (x, step.abs().less_eq(L::splat(1e-8) * x))
}

/// Whether `x_prev` is far enough from the branch end (`x_warm`: `X_END + 0.1` with
/// adhesion; 0 without, where `g = x^4` has no double root) to warm-start Newton
/// steps from it.
#[inline(always)]
pub(crate) fn warm_start<L: Lane>(x_prev: L, x_warm: L) -> L::Mask {
    x_prev.greater(x_warm)
}

/// Whether a converged Newton iterate `x` is accepted: above `x_accept` (`X_END + 0.05`
/// from the branch end with adhesion, see `full::solve_x`; 0 without: on
/// `x^4 = d` the error left after a step of `1e-8 x` is below `1.5e-16 x` at any `x`).
#[inline(always)]
pub(crate) fn accepted<L: Lane>(x: L, x_accept: L) -> L::Mask {
    x.greater(x_accept)
}

/// The normal state of an attached contact at `x = ah^(1/2)` (model.md §2).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Normal<L> {
    /// `x^3 = ah^(3/2)`.
    pub(crate) x3: L,
    /// `ah = x^2` \[-\].
    pub(crate) ah: L,
    /// Contact radius `a = ah a0` \[m\].
    pub(crate) a: L,
    /// `F_ne / F_u` \[-\].
    pub(crate) f_scaled: L,
    /// Elastic normal force `F_ne = F_u f(x)`, repulsive positive \[N\].
    pub(crate) force: L,
    /// Normal damping `eta_N = (alpha sqrt(m* (4/3) E a_u)) x` [kg/s].
    pub(crate) eta: L,
}

/// [`Normal`] at `x` for force unit `F_u` \[N\] (`F_C` with adhesion), adhesion number
/// `c`, length unit `a_u` \[m\] (`a0`) and `eta_N / x` [kg/s].
#[inline(always)]
pub(crate) fn normal<L: Lane>(force_unit: L, c: L, length_unit: L, eta_scale: L, x: L) -> Normal<L> {
    let x3 = x * x * x;
    let ah = x * x;
    let f_scaled = scaled_force(x3, c);
    Normal { x3, ah, a: ah * length_unit, f_scaled, force: force_unit * f_scaled, eta: eta_scale * x }
}

/// Tangential stiffness `k_T = 8 G a` \[N/m\] (seed Eq. 1b).
#[inline(always)]
pub(crate) fn tangential_stiffness<L: Lane>(shear: L, a: L) -> L {
    L::splat(8.0) * shear * a
}

/// Sliding limit `F_S,crit = mu F_L |F_ne/F_u + 2 c|` \[N\] (seed Eq. 3a,
/// `mu F_L |F_ne/F_C + 2|`, with `c = 1`; `mu |F_ne|` without adhesion, where `F_L = F_u`)
/// from `mu_limit = mu F_L`, `f_scaled = F_ne / F_u` and `adhesion_limit = 2 c`.
#[inline(always)]
pub(crate) fn sliding_limit<L: Lane>(mu_limit: L, f_scaled: L, adhesion_limit: L) -> L {
    mu_limit * (f_scaled + adhesion_limit).abs()
}

/// Twisting limit `M_T,crit = 3 pi a F_S,crit / 16` \[N m\] (seed Eq. 3b).
#[inline(always)]
pub(crate) fn twisting_limit<L: Lane>(a: L, fs_crit: L) -> L {
    L::splat(3.0 * PI) * a * fs_crit / L::splat(16.0)
}

/// Rolling stiffness \[N\]: `k_roll R` with a constant rolling spring, else
/// `c_R 4 F_C ah^(3/2)` (seed Eq. 1d; 0 without adhesion), from `x3 = ah^(3/2)`.
#[inline(always)]
pub(crate) fn rolling_stiffness<L: Lane>(p: &LawNumbers<L>, sw: Switches, x3: L) -> L {
    if sw.constant_rolling_spring {
        p.rolling_k * p.radius
    } else {
        L::splat(4.0) * p.rolling_factor * p.force_unit * x3
    }
}

/// Rolling damping `eta_R` [kg/s]: [`ContactLaw::eta_r_scale`] with a constant
/// rolling spring, else `eta_r_scale ah^(3/4)` (`ah^(3/4) = x x^(1/2)`).
#[inline(always)]
pub(crate) fn rolling_damping<L: Lane>(p: &LawNumbers<L>, sw: Switches, x: L) -> L {
    if sw.constant_rolling_spring {
        p.eta_r_scale
    } else {
        p.eta_r_scale * x * x.sqrt()
    }
}

/// Rolling limit \[N m\]: `mu_r F_L |F_ne/F_C + 2| R` with rolling friction
/// (`mu_r |F_ne| R` without adhesion), else `4 F_L ah^(3/2) theta_crit R` (seed Eq. 3c;
/// 0 without adhesion).
#[inline(always)]
pub(crate) fn rolling_limit<L: Lane>(p: &LawNumbers<L>, sw: Switches, f_scaled: L, x3: L) -> L {
    if sw.rolling_friction {
        sliding_limit(p.rolling_mu * p.limit_force, f_scaled, p.adhesion_limit) * p.radius
    } else {
        L::splat(4.0) * p.limit_force * x3 * p.theta_crit * p.radius
    }
}

/// A vector of a contact's tangent plane (springs, tangential velocities and
/// resistances) with the operations of the sliders: a [`V3`] in space, [`T1`] in a
/// [`Planar`] contact.
pub(crate) trait Tangent<L: Lane>: Copy {
    /// `self + o`.
    fn add(self, o: Self) -> Self;
    /// `self - o`.
    fn sub(self, o: Self) -> Self;
    /// `self s`.
    fn scale(self, s: L) -> Self;
    /// `self / s`.
    fn unscale(self, s: L) -> Self;
    /// `-self`.
    fn neg(self) -> Self;
    /// `|self|^2`.
    fn norm2(self) -> L;
    /// `|self|` from `len2 = self.norm2()`: `len2^(1/2)`.
    fn norm(self, len2: L) -> L;
    /// `a` where `m`, else `b`.
    fn select(m: L::Mask, a: Self, b: Self) -> Self;
}

impl<L: Lane> Tangent<L> for V3<L> {
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        V3::add(self, o)
    }
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        V3::sub(self, o)
    }
    #[inline(always)]
    fn scale(self, s: L) -> Self {
        V3::scale(self, s)
    }
    #[inline(always)]
    fn unscale(self, s: L) -> Self {
        V3::unscale(self, s)
    }
    #[inline(always)]
    fn neg(self) -> Self {
        V3::neg(self)
    }
    #[inline(always)]
    fn norm2(self) -> L {
        self.dot(self)
    }
    #[inline(always)]
    fn norm(self, len2: L) -> L {
        len2.sqrt()
    }
    #[inline(always)]
    fn select(m: L::Mask, a: Self, b: Self) -> Self {
        V3::select(m, a, b)
    }
}

/// A tangent vector of a [`Planar`] contact: its `x` component (the others are zero).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct T1<L>(pub(crate) L);

impl Tangent<f64> for T1<f64> {
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        T1(self.0 + o.0)
    }
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        T1(self.0 - o.0)
    }
    #[inline(always)]
    fn scale(self, s: f64) -> Self {
        T1(self.0 * s)
    }
    #[inline(always)]
    fn unscale(self, s: f64) -> Self {
        T1(self.0 / s)
    }
    #[inline(always)]
    fn neg(self) -> Self {
        T1(-self.0)
    }
    #[inline(always)]
    fn norm2(self) -> f64 {
        self.0 * self.0
    }
    /// `|x|`, which is `(x^2)^(1/2)` to the bit where the rounded square is a normal
    /// number (in binary floating point with rounding to nearest; tested), without
    /// the square root's latency; else the square root.
    #[inline(always)]
    fn norm(self, len2: f64) -> f64 {
        if (f64::MIN_POSITIVE..f64::INFINITY).contains(&len2) {
            self.0.abs()
        } else {
            len2.sqrt()
        }
    }
    #[inline(always)]
    fn select(m: bool, a: Self, b: Self) -> Self {
        if m {
            a
        } else {
            b
        }
    }
}

/// The spring-dashpot-slider rule on a vector spring (docs/contact.md): `s` is the
/// spring already in the tangent plane and advanced by `v dt`; the resistance is
/// `k s + eta v`; where its magnitude exceeds `limit` it is scaled down to the limit
/// and the spring reset to the critical stretch `resistance / k` (`total`: to
/// `(resistance - eta v) / k`, spring and dashpot together at the limit). Stores the
/// spring in `spring`; returns the resistance and where the limit was reached.
#[inline(always)]
fn slider<L: Lane, T: Tangent<L>>(spring: &mut T, s: T, v: T, k: L, eta: L, limit: L, total: bool) -> (T, L::Mask) {
    let mut r = s.scale(k).add(v.scale(eta));
    let len2 = r.norm2();
    let over = len2.greater(limit * limit);
    *spring = s;
    if over.any() {
        let r_lim = r.scale(limit / r.norm(len2));
        r = T::select(over, r_lim, r);
        let elastic = if total { r_lim.sub(v.scale(eta)) } else { r_lim };
        *spring = T::select(over, elastic.unscale(k), s);
    }
    (r, over)
}

/// Relative kinematics of a contact (see [`Kinematics`](crate::contact::Kinematics)); the vectors
/// by reference, so that a batch reads them where they are used.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Kin<'a, L> {
    /// Unit normal from `i` towards `j`.
    pub(crate) n: V3<L>,
    /// `v_i - v_j` \[m/s\].
    pub(crate) dv: &'a V3<L>,
    /// Angular velocity of `i` [rad/s].
    pub(crate) w_i: &'a V3<L>,
    /// Angular velocity of `j` [rad/s].
    pub(crate) w_j: &'a V3<L>,
    /// Lever arm of `i` \[m\].
    pub(crate) lever_i: L,
    /// Lever arm of `j` \[m\].
    pub(crate) lever_j: L,
}

/// The kinematics of a particle-particle contact at separation `d = x_j - x_i` with
/// `d2 = |d|^2`, radii `ri`, `rj`: normal `d / |d|`, overlap `r_i + r_j - |d|`, lever
/// arms `r - delta/2` (docs/contact.md). Returns the normal, the overlap and the levers.
#[inline(always)]
pub(crate) fn pair_geometry<L: Lane>(d: V3<L>, d2: L, ri: L, rj: L) -> (V3<L>, L, L, L) {
    let dist = d2.sqrt();
    let delta = (ri + rj) - dist;
    let half = L::splat(0.5);
    (d.scale(L::splat(1.0) / dist), delta, ri - half * delta, rj - half * delta)
}

/// The springs of a contact (see [`super::history::ContactHistory`]), the sliding
/// and rolling ones in the tangent vectors `T` of its [`Frame`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct Springs<L, T = V3<L>> {
    /// Sliding spring \[m\].
    pub(crate) slide: T,
    /// Twisting angle \[rad\].
    pub(crate) twist: L,
    /// Rolling spring \[m\].
    pub(crate) roll: T,
}

/// The loads of a contact (see [`ContactLoad`](crate::contact::ContactLoad)).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Loads<L: Lane> {
    /// Force on `i` \[N\].
    pub(crate) force: V3<L>,
    /// Torque on `i` \[N m\].
    pub(crate) torque_i: V3<L>,
    /// Torque on `j` \[N m\].
    pub(crate) torque_j: V3<L>,
    /// Normal force, repulsive positive \[N\].
    pub(crate) normal_force: L,
    /// `ah` \[-\].
    pub(crate) ah: L,
    /// Sliding at its limit.
    pub(crate) sliding: L::Mask,
    /// Twisting at its limit.
    pub(crate) twisting: L::Mask,
    /// Rolling at its limit.
    pub(crate) rolling: L::Mask,
}

/// What the law gives a [`Frame`] to assemble its loads from.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Resisted<L: Lane, T> {
    /// Normal force, repulsive positive (elastic + damping) \[N\].
    pub(crate) normal_force: L,
    /// `ah` \[-\].
    pub(crate) ah: L,
    /// Tangential force on `i` at its contact point \[N\].
    pub(crate) ft: T,
    /// Twisting torque on `i` about `n` \[N m\] (0 without twisting).
    pub(crate) mt: L,
    /// The rolling resistance `F_R` (its couple `n x F_R` on `i`), none without rolling.
    pub(crate) fr: Option<T>,
    /// Sliding at its limit.
    pub(crate) sliding: L::Mask,
    /// Twisting at its limit.
    pub(crate) twisting: L::Mask,
    /// Rolling at its limit.
    pub(crate) rolling: L::Mask,
}

/// The geometry of a contact as the law meets it: its kinematics resolved along the
/// normal and in the tangent plane, a stored spring turned onto the current tangent
/// plane, and the loads from the law's resistances. The law ([`contact`]) is written
/// once over it: [`Kin`] in space (the packing engine's), [`Planar`] in a plane.
pub(crate) trait Frame<L: Lane> {
    /// The tangent vectors.
    type T: Tangent<L>;
    /// The loads.
    type Loads;
    /// `(v_n, v_t)`: the relative velocity of the contact points, `i` against `j`,
    /// `v_c = v_i - v_j + (l_i w_i + l_j w_j) x n`: its part `v_c . n` and the rest.
    fn contact_velocity(&self) -> (L, Self::T);
    /// A stored spring rotated into the current tangent plane (projected, rescaled).
    fn to_tangent_plane(&self, s: Self::T) -> Self::T;
    /// The twisting rate `Omega = (w_i - w_j) . n` [rad/s].
    fn twisting_rate(&self) -> L;
    /// The rolling velocity `v_L = -R (w_i - w_j) x n` \[m/s\] at radius `R` \[m\].
    fn rolling_velocity(&self, radius: L) -> Self::T;
    /// The loads: force `-n F_n + F_t` on `i`, torques `l n x F_t + M_T n + n x F_R`
    /// on `i` and `l_j n x F_t - M_T n - n x F_R` on `j`.
    fn loads(&self, r: Resisted<L, Self::T>) -> Self::Loads;
}

impl<L: Lane> Frame<L> for Kin<'_, L> {
    type T = V3<L>;
    type Loads = Loads<L>;
    #[inline(always)]
    fn contact_velocity(&self) -> (L, V3<L>) {
        let n = self.n;
        let vc = self.dv.add(self.w_i.scale(self.lever_i).add(self.w_j.scale(self.lever_j)).cross(n));
        let vn = vc.dot(n);
        (vn, vc.sub(n.scale(vn)))
    }
    #[inline(always)]
    fn to_tangent_plane(&self, s: V3<L>) -> V3<L> {
        s.to_tangent_plane(self.n)
    }
    #[inline(always)]
    fn twisting_rate(&self) -> L {
        self.w_i.sub(*self.w_j).dot(self.n)
    }
    #[inline(always)]
    fn rolling_velocity(&self, radius: L) -> V3<L> {
        self.w_i.sub(*self.w_j).cross(self.n).neg().scale(radius)
    }
    #[inline(always)]
    fn loads(&self, r: Resisted<L, V3<L>>) -> Loads<L> {
        let n = self.n;
        let force = n.neg().scale(r.normal_force).add(r.ft);
        let ti = n.scale(self.lever_i).cross(r.ft);
        let tj = n.scale(self.lever_j).cross(r.ft);
        let mr = match r.fr {
            Some(fr) => n.cross(fr),
            None => V3::zero(),
        };
        let nm = n.scale(r.mt);
        Loads {
            force,
            torque_i: ti.add(nm).add(mr),
            torque_j: tj.sub(nm).sub(mr),
            normal_force: r.normal_force,
            ah: r.ah,
            sliding: r.sliding,
            twisting: r.twisting,
            rolling: r.rolling,
        }
    }
}

/// A planar contact (the oblique impact's): normal `n = -e_z`, relative velocity
/// `v_i - v_j = (u, 0, v_z)`, spins `w_i e_y`, `w_j e_y`, springs along `e_x`. The
/// nonzero components of [`Kin`]'s arithmetic on these kinematics, operation for
/// operation, so the loads are the space law's to the bit (where not zero; a zero may
/// differ in sign), without the products of zeros and the rotation of the springs
/// (a spring along `e_x` is in the tangent plane already). The spins are normal to
/// `n`: the twisting rate is 0 and the twisting spring stays at rest.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Planar<L> {
    /// `(v_i - v_j) . e_x` \[m/s\].
    pub(crate) u: L,
    /// `(v_i - v_j) . e_z` \[m/s\].
    pub(crate) v_z: L,
    /// Spins about `e_y` [rad/s].
    pub(crate) w_i: L,
    pub(crate) w_j: L,
    /// Lever arms \[m\].
    pub(crate) lever_i: L,
    pub(crate) lever_j: L,
}

/// The loads of a [`Planar`] contact: its nonzero components.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PlanarLoads<L: Lane> {
    /// Force on `i` along `e_x` \[N\].
    pub(crate) force: L,
    /// Torques on `i` and `j` about `e_y` \[N m\].
    pub(crate) torque_i: L,
    pub(crate) torque_j: L,
    /// Sliding at its limit.
    pub(crate) sliding: L::Mask,
    /// Rolling at its limit.
    pub(crate) rolling: L::Mask,
}

impl Frame<f64> for Planar<f64> {
    type T = T1<f64>;
    type Loads = PlanarLoads<f64>;
    #[inline(always)]
    fn contact_velocity(&self) -> (f64, T1<f64>) {
        // v_c . e_x = u + (-(w_i l_i + w_j l_j)); v_n = v_c . n = -v_z (the zeros
        // added as `Kin` adds them); v_t . e_x = v_c . e_x - 0 v_n.
        let zero = 0.0;
        let vcx = self.u + -(self.w_i * self.lever_i + self.w_j * self.lever_j);
        let vn = zero + -(self.v_z + zero);
        (vn, T1(vcx - zero * vn))
    }
    #[inline(always)]
    fn to_tangent_plane(&self, s: T1<f64>) -> T1<f64> {
        // `V3::to_tangent_plane` of (s, 0, 0) on -e_z: itself (the rescaling is by
        // sqrt(len2 / len2) = 1), a square below 1e-300 dropped.
        let len2 = s.0 * s.0;
        T1(if len2 <= 1e-300 && len2 != 0.0 { 0.0 } else { s.0 })
    }
    #[inline(always)]
    fn twisting_rate(&self) -> f64 {
        0.0
    }
    #[inline(always)]
    fn rolling_velocity(&self, radius: f64) -> T1<f64> {
        T1((self.w_i - self.w_j) * radius)
    }
    #[inline(always)]
    fn loads(&self, r: Resisted<f64, T1<f64>>) -> PlanarLoads<f64> {
        let ft = r.ft.0;
        // (l n x F_t) . e_y = -l F_t,x; (n x F_R) . e_y = -F_R,x.
        let (ti, tj) = (-self.lever_i * ft, -self.lever_j * ft);
        let (torque_i, torque_j) = match r.fr {
            Some(fr) => (ti + -fr.0, tj - -fr.0),
            None => (ti, tj),
        };
        PlanarLoads { force: -0.0 * r.normal_force + ft, torque_i, torque_j, sliding: r.sliding, rolling: r.rolling }
    }
}

/// Advance the springs `s` of an attached contact at `x = ah^(1/2)` by `dt` \[s\] and
/// return its loads: the body of `full::evaluate` (whose documentation
/// states the law), lane by lane, in the geometry of the frame `k`.
#[inline(always)]
pub(crate) fn contact<L: Lane, F: Frame<L>>(
    p: &LawNumbers<L>,
    sw: Switches,
    k: &F,
    s: &mut Springs<L, F::T>,
    x: L,
    dt: L,
) -> F::Loads {
    let c = normal(p.force_unit, p.adhesion, p.length_unit, p.eta_scale, x);
    let a = c.a;
    // Relative velocity of the contact points, i against j.
    let (vn, vt) = k.contact_velocity();
    let fn_total = c.force + c.eta * vn;
    // Sliding: F_t = -(k_T xi + eta_T v_t).
    let kt = tangential_stiffness(p.shear, a);
    let eta_t = p.eta_t_scale * x;
    let fs_crit = sliding_limit(p.mu_limit, c.f_scaled, p.adhesion_limit);
    let slide = k.to_tangent_plane(s.slide).add(vt.scale(dt));
    let (r, sliding) = slider(&mut s.slide, slide, vt, kt, eta_t, fs_crit, sw.slip_total);
    let ft = r.neg();
    // Twisting: M = -(k_T a^2/2 phi + eta_T a^2/2 Omega).
    let mut mt = L::splat(0.0);
    let mut twisting = L::Mask::splat(false);
    if sw.twisting {
        let omega_t = k.twisting_rate();
        let half = L::splat(0.5);
        let ktw = half * kt * a * a;
        let etw = half * eta_t * a * a;
        let mt_crit = twisting_limit(a, fs_crit);
        let phi = s.twist + omega_t * dt;
        let m = -(ktw * phi + etw * omega_t);
        twisting = m.abs().greater(mt_crit);
        mt = m;
        s.twist = phi;
        if twisting.any() {
            let m_lim = mt_crit.copysign(m);
            mt = L::select(twisting, m_lim, m);
            // m = -(ktw phi + etw Omega): the spring alone at the limit, or (total) the
            // spring and the dashpot together.
            let elastic = if sw.slip_total { m_lim + etw * omega_t } else { m_lim };
            s.twist = L::select(twisting, -elastic / ktw, phi);
        }
    }
    // Rolling: F_R = k_R zeta + eta_R v_L, couple n x F_R.
    let mut fr = None;
    let mut rolling = L::Mask::splat(false);
    if sw.rolling {
        let vl = k.rolling_velocity(p.radius);
        let kr = rolling_stiffness(p, sw, c.x3);
        let eta_r = rolling_damping(p, sw, x);
        let mr_crit = rolling_limit(p, sw, c.f_scaled, c.x3);
        let roll = k.to_tangent_plane(s.roll).add(vl.scale(dt));
        let (f, limited) = slider(&mut s.roll, roll, vl, kr, eta_r, mr_crit, sw.slip_total);
        rolling = limited;
        fr = Some(f);
    }
    k.loads(Resisted { normal_force: fn_total, ah: c.ah, ft, mt, fr, sliding, twisting, rolling })
}

#[cfg(test)]
mod tests;
