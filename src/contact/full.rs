//! The full contact of the packing engine: JKR normal force (seed Eq. 1a) with
//! sliding, twisting and rolling spring-dashpot-sliders (seed Eqs. 1b-1d, limits
//! 3a-3c; model.md §3). Conventions are stated in docs/contact.md. The arithmetic is
//! that of the crate-internal `contact::law` (written once for one contact and for
//! the four lanes of `contact::batch`); here it is applied to one contact in
//! nalgebra's types.

use super::history::ContactHistory;
use super::law::{self, Kin, LawNumbers, Planar, Springs, Switches, T1};
pub use super::params::ContactLaw;
#[cfg(doc)]
use super::params::NormalLaw;
use nalgebra::Vector3;

/// The kernels of the full law on one contact's numbers (the law's numbers and its
/// constructor: [`ContactLaw::new`]).
impl ContactLaw {
    /// Tangential stiffness `k_T = 8 G a` \[N/m\] at contact radius `a` \[m\] (seed Eq. 1b).
    #[inline]
    pub fn tangential_stiffness(&self, a: f64) -> f64 {
        law::tangential_stiffness(self.shear, a)
    }

    /// Sliding limit `F_S,crit = mu F_L |4 (ah^3 - ah^(3/2)) + 2|` \[N\] (seed Eq. 3a) at
    /// normalised contact radius `ah`, `F_L` = [`ContactLaw::limit_force`]; without
    /// adhesion `mu |F_ne|` (`ah = a / a_u`, see [`NormalLaw`]).
    #[inline]
    pub fn sliding_limit(&self, ah: f64) -> f64 {
        let c = self.normal.adhesion();
        law::sliding_limit(self.mu * self.limit_force, law::scaled_force(ah * ah.sqrt(), c), 2.0 * c)
    }

    /// Twisting limit `M_T,crit = 3 pi a F_S,crit / 16` \[N m\] (seed Eq. 3b, `a = ah a0`);
    /// 0 without twisting resistance.
    #[inline]
    pub fn twisting_limit(&self, ah: f64) -> f64 {
        if !self.twisting {
            return 0.0;
        }
        law::twisting_limit(ah * self.normal.length_unit, self.sliding_limit(ah))
    }

    /// Rolling stiffness `k_R = c_R 4 F_C ah^(3/2)` \[N\] acting on the rolling
    /// displacement (seed Eq. 1d, `c_R` = [`ContactLaw::rolling_factor`], default 1; 0
    /// without adhesion), or `k_roll R` with a constant rolling spring; 0 without
    /// rolling resistance.
    #[inline]
    pub fn rolling_stiffness(&self, ah: f64) -> f64 {
        if !self.rolling {
            return 0.0;
        }
        law::rolling_stiffness(&LawNumbers::of(self), Switches::of(self), ah * ah.sqrt())
    }

    /// Rolling limit `M_R,crit = 4 F_L ah^(3/2) theta_crit R` \[N m\] (seed Eq. 3c), or
    /// `mu_r F_L |4 (ah^3 - ah^(3/2)) + 2| R` with a rolling friction `mu_r`; 0 without
    /// rolling resistance. Without adhesion: 0, or `mu_r |F_ne| R` with rolling friction.
    #[inline]
    pub fn rolling_limit(&self, ah: f64) -> f64 {
        if !self.rolling {
            return 0.0;
        }
        let x3 = ah * ah.sqrt();
        let f = law::scaled_force(x3, self.normal.adhesion());
        law::rolling_limit(&LawNumbers::of(self), Switches::of(self), f, x3)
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

impl Kinematics {
    /// The kinematics of particles `i` and `j` (radii \[m\], velocities \[m/s\], spins
    /// [rad/s]) at centre separation `d = x_j - x_i` \[m\], `d2 = |d|^2`: `n = d / |d|`,
    /// `delta = r_i + r_j - |d|`, levers `r - delta/2`. The same arithmetic as the
    /// four-lane kernel's (`law::pair_geometry`), so both paths give the same bits.
    ///
    /// ```
    /// use jkrdem::contact::Kinematics;
    /// use nalgebra::Vector3;
    /// let z = Vector3::zeros();
    /// let k = Kinematics::of_pair(Vector3::new(0.0, 0.0, 1.5), 2.25, (1.0, 1.0), (z, z), (z, z));
    /// assert_eq!((k.delta, k.lever_i, k.n.z), (0.5, 0.75, 1.0));
    /// ```
    #[inline(always)]
    pub fn of_pair(
        d: Vector3<f64>,
        d2: f64,
        (r_i, r_j): (f64, f64),
        (v_i, v_j): (Vector3<f64>, Vector3<f64>),
        (w_i, w_j): (Vector3<f64>, Vector3<f64>),
    ) -> Self {
        let (n, delta, lever_i, lever_j) = super::law::pair_geometry(d.into(), d2, r_i, r_j);
        Self { n: n.into(), delta, dv: v_i - v_j, w_i, w_j, lever_i, lever_j }
    }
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
    Some(evaluate_at(law, hist, k, x, dt))
}

/// [`evaluate`] where the contact state `x = ah^(1/2)` on the attached branch is
/// already known (the oblique impact integrates it: its overlap is `k.delta`), so no
/// solve is needed; `x` must lie on the branch at `k.delta` (not checked).
///
/// ```
/// use jkrdem::contact::full::{evaluate, evaluate_at, solve_x, ContactLaw, Kinematics};
/// use jkrdem::contact::{BreakRule, ContactHistory, Pair, Particle, Partner, Resistance};
/// use nalgebra::Vector3;
/// let p = Particle::new(5e-6, 2500.0, 7e10, 0.17).unwrap();
/// let pair = Pair::new(&p, &Partner::RigidWall, 0.05).unwrap();
/// let law = ContactLaw::new(&pair, 1e-21, 0.1, BreakRule::Marshall, &Resistance::default());
/// let k = Kinematics { n: -Vector3::z(), delta: 2.0 * law.normal().overlap_scale(), dv: Vector3::new(0.1, 0.0, -0.2),
///     w_i: Vector3::zeros(), w_j: Vector3::zeros(), lever_i: 5e-6, lever_j: 0.0 };
/// let (mut h1, mut h2) = (ContactHistory { x: 1.2, ..Default::default() }, ContactHistory { x: 1.2, ..Default::default() });
/// let a = evaluate(&law, &mut h1, &k, 1e-9).unwrap();
/// let x = solve_x(&law, 2.0, 1.2).unwrap();
/// assert_eq!(a, evaluate_at(&law, &mut h2, &k, x, 1e-9));
/// ```
#[inline(always)]
pub fn evaluate_at(law: &ContactLaw, hist: &mut ContactHistory, k: &Kinematics, x: f64, dt: f64) -> ContactLoad {
    hist.x = x;
    let (dv, w_i, w_j) = (k.dv.into(), k.w_i.into(), k.w_j.into());
    let kin = Kin { n: k.n.into(), dv: &dv, w_i: &w_i, w_j: &w_j, lever_i: k.lever_i, lever_j: k.lever_j };
    let mut s = Springs { slide: hist.slide.into(), twist: hist.twist, roll: hist.roll.into() };
    let l = law::contact(&LawNumbers::of(law), Switches::of(law), &kin, &mut s, x, dt);
    hist.slide = s.slide.into();
    hist.twist = s.twist;
    hist.roll = s.roll.into();
    ContactLoad {
        force: l.force.into(),
        torque_i: l.torque_i.into(),
        torque_j: l.torque_j.into(),
        normal_force: l.normal_force,
        ah: l.ah,
        sliding: l.sliding,
        twisting: l.twisting,
        rolling: l.rolling,
    }
}

/// The law of a [`ContactLaw`] in the form its planar evaluation ([`evaluate_planar`])
/// takes: its numbers gathered once.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PlanarLaw {
    numbers: LawNumbers<f64>,
    switches: Switches,
}

impl PlanarLaw {
    /// The numbers of `law`.
    pub(crate) fn of(law: &ContactLaw) -> Self {
        Self { numbers: LawNumbers::of(law), switches: Switches::of(law) }
    }
}

/// The kinematics of a planar contact (the oblique impact's): the unit normal `-e_z`,
/// the relative velocity `v_i - v_j = (u, 0, v_z)` \[m/s\], the spins `w_i e_y`, `w_j e_y`
/// [rad/s] and the lever arms \[m\] ([`Kinematics`] otherwise).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PlanarKinematics {
    pub(crate) u: f64,
    pub(crate) v_z: f64,
    pub(crate) w_i: f64,
    pub(crate) w_j: f64,
    pub(crate) lever_i: f64,
    pub(crate) lever_j: f64,
}

/// The springs of a planar contact, along `e_x` \[m\] (the twisting spring stays at
/// rest: the spins are normal to `n`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct PlanarHistory {
    pub(crate) slide: f64,
    pub(crate) roll: f64,
}

/// The loads of a planar contact: force on `i` along `e_x` \[N\], torques on `i` and
/// `j` about `e_y` \[N m\], whether the sliding and the rolling springs are at their
/// limits ([`ContactLoad`]'s other components are zero).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PlanarLoad {
    pub(crate) force: f64,
    pub(crate) torque_i: f64,
    pub(crate) torque_j: f64,
    pub(crate) sliding: bool,
    pub(crate) rolling: bool,
}

/// [`evaluate_at`] on a planar contact: the same law (`contact::law`, over its planar
/// frame), computing only the components that are not zero, to the bits of
/// [`evaluate_at`] on the kinematics in space (a zero may differ in sign; tested).
#[inline(always)]
pub(crate) fn evaluate_planar(
    law: &PlanarLaw,
    hist: &mut PlanarHistory,
    k: &PlanarKinematics,
    x: f64,
    dt: f64,
) -> PlanarLoad {
    let kin = Planar { u: k.u, v_z: k.v_z, w_i: k.w_i, w_j: k.w_j, lever_i: k.lever_i, lever_j: k.lever_j };
    let mut s = Springs { slide: T1(hist.slide), twist: 0.0, roll: T1(hist.roll) };
    let l = law::contact(&law.numbers, law.switches, &kin, &mut s, x, dt);
    hist.slide = s.slide.0;
    hist.roll = s.roll.0;
    PlanarLoad { force: l.force, torque_i: l.torque_i, torque_j: l.torque_j, sliding: l.sliding, rolling: l.rolling }
}

/// `x = ah^(1/2)` on the attached branch at scaled overlap `d` (model.md §2), or `None`
/// below the break overlap. Warm start from the previous `x_prev` (> 0): Newton steps
/// on `x^4 - (2/3) c x = d`, accepted once a step is below `1e-8 x` and (with
/// adhesion) `x` is at least `X_END + 0.05` from the branch end (there the Newton
/// constant `g''/(2 g')` is at most 11, so the error left after the step is below
/// `1.1e-15 x`; tested against [`super::jkr::branch_x`]; without adhesion `g = x^4` and the
/// error is below `1.5e-16 x` at any `x > 0`); otherwise the closed-form solve
/// [`NormalLaw::branch_x`].
#[inline(always)]
pub fn solve_x(law: &ContactLaw, d: f64, x_prev: f64) -> Option<f64> {
    if d < law.scaled_break {
        return None;
    }
    let (third2, x_warm, x_accept) = law::solve_constants(law.normal.adhesive);
    if law::warm_start(x_prev, x_warm) {
        let mut x = x_prev;
        for _ in 0..4 {
            let (next, converged) = law::newton_step(x, d, third2);
            x = next;
            if converged {
                if law::accepted(x, x_accept) {
                    return Some(x);
                }
                break;
            }
        }
    }
    let x = law.normal.branch_x(d)?;
    (x >= law.normal.x_break()).then_some(x)
}

/// Elastic energy stored in the normal spring of an attached contact \[J\]: the work
/// from first touch (`delta = 0`), `F_u (a_u^2/R) u(x)` (see
/// [`NormalLaw::scaled_energy`]: `F_C (a0^2/R)` times [`super::jkr::scaled_energy`]
/// with adhesion, `(8/15) E R^(1/2) delta^(5/2)` without).
pub fn normal_energy(law: &ContactLaw, delta: f64) -> Option<f64> {
    let n = &law.normal;
    let x = n.branch_x(delta / n.overlap_scale)?;
    Some(n.force_unit * n.overlap_scale * n.scaled_energy(x))
}

#[cfg(test)]
mod tests {
    use crate::contact::full::{evaluate, normal_energy, solve_x};
    use crate::contact::jkr::{branch_x, scaled_energy, scaled_force, scaled_overlap, X_END};
    use crate::contact::{
        BreakRule, ContactHistory, ContactLaw, ContactLoad, Kinematics, Pair, Particle, Partner, Resistance, SlipRule,
    };
    use nalgebra::Vector3;
    use std::f64::consts::PI;

    const R: f64 = 5e-6;

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    fn wall_law(gamma: f64, alpha: f64, res: &Resistance) -> (Pair, ContactLaw) {
        let p = Particle::new(R, 2500.0, 7e10, 0.17).unwrap();
        let pair = Pair::new(&p, &Partner::RigidWall, gamma).unwrap();
        (pair, ContactLaw::new(&pair, 0.4 * p.mass() * R * R, alpha, BreakRule::Marshall, res))
    }

    /// A wall contact (`n = -z`) at `x = ah^(1/2)` on the branch, with velocity `dv`
    /// and spin `w`, evaluated once from a fresh history over `dt`.
    fn at_wall(law: &ContactLaw, x: f64, dv: Vector3<f64>, w: Vector3<f64>, dt: f64) -> (ContactLoad, ContactHistory) {
        let n = law.normal();
        let delta = n.overlap_scale() * if n.adhesive() { scaled_overlap(x) } else { x.powi(4) };
        let k =
            Kinematics { n: -Vector3::z(), delta, dv, w_i: w, w_j: Vector3::zeros(), lever_i: R - delta, lever_j: 0.0 };
        let mut h = ContactHistory::default();
        let l = evaluate(law, &mut h, &k, dt).unwrap();
        (l, h)
    }

    /// Sliding (seed Eqs. 1b, 3a): below the limit a spring `k_T = 8 G a` on `v_t dt`
    /// plus the dashpot `eta_T = alpha_t (m* k_T)^(1/2)`; above it the force is the
    /// Coulomb limit `mu F_C |4 (ah^3 - ah^(3/2)) + 2|` (relative 1e-12: a few roundings).
    #[test]
    fn sliding_is_a_spring_below_the_coulomb_limit_and_the_limit_above() {
        let (pair, law) = wall_law(0.05, 0.3, &Resistance::default());
        let (fc, g, m) = (pair.pull_off_force(), pair.shear, pair.mass);
        let x = 1.2;
        let a = x * x * pair.a0();
        let dt = 1e-10;
        // Below: a slow tangential velocity.
        let (l, h) = at_wall(&law, x, Vector3::new(1e-6, 0.0, 0.0), Vector3::zeros(), dt);
        let (kt, eta_t) = (8.0 * g * a, 0.3 * (m * 8.0 * g * a).sqrt());
        assert!(!l.sliding && rel(l.force.x, -(kt * 1e-6 * dt + eta_t * 1e-6)) < 1e-12, "{l:?}");
        assert!(rel(h.slide.x, 1e-6 * dt) < 1e-15 && h.slide.y == 0.0 && h.slide.z == 0.0);
        assert!(rel(l.force.z, fc * scaled_force(x)) < 1e-12 && rel(l.normal_force, fc * scaled_force(x)) < 1e-12);
        assert!(rel(l.ah, x * x) < 1e-15);
        // Above: the limit, along -v_t.
        let limit = 0.3 * fc * (scaled_force(x) + 2.0).abs();
        assert!(rel(law.sliding_limit(x * x), limit) < 1e-12);
        let u = Vector3::new(3.0, -4.0, 0.0);
        let (l, h) = at_wall(&law, x, u, Vector3::zeros(), dt);
        let ft = Vector3::new(l.force.x, l.force.y, 0.0);
        assert!(l.sliding && rel(ft.norm(), limit) < 1e-12, "{} vs {limit}", ft.norm());
        assert!((ft.normalize() + u.normalize()).norm() < 1e-15);
        // `total`: spring and dashpot together carry the limit.
        assert!(rel((kt * h.slide + eta_t * u).norm(), limit) < 1e-12);
        let spring = Resistance { slip_rule: SlipRule::Spring, ..Resistance::default() };
        let (_, law_s) = wall_law(0.05, 0.3, &spring);
        let (l, h) = at_wall(&law_s, x, u, Vector3::zeros(), dt);
        assert!(l.sliding && rel(kt * h.slide.norm(), limit) < 1e-12);
        // The limit pull-off force replaces F_C in the limit only.
        let fl = Resistance { limit_pull_off_force: Some(10.0 * fc), ..Resistance::default() };
        let (_, law_l) = wall_law(0.05, 0.3, &fl);
        assert!(rel(law_l.sliding_limit(x * x), 10.0 * limit) < 1e-12 && law_l.limit_force() == 10.0 * fc);
        assert_eq!(
            at_wall(&law_l, x, u, Vector3::zeros(), dt).0.normal_force,
            at_wall(&law, x, u, Vector3::zeros(), dt).0.normal_force
        );
    }

    /// Without adhesion the limits are Coulomb's: sliding `mu |F_ne|`, twisting
    /// `3 pi a mu |F_ne| / 16`, and no rolling resistance from the seed's law.
    #[test]
    fn without_adhesion_the_sliding_limit_is_mu_times_the_hertz_force() {
        let (pair, law) = wall_law(0.0, 0.0, &Resistance::default());
        let (l, _) = at_wall(&law, 0.9, Vector3::new(2.0, 0.0, 0.0), Vector3::zeros(), 1e-10);
        let delta = law.normal().overlap_scale() * 0.9f64.powi(4);
        let hertz = 4.0 / 3.0 * pair.youngs * R.sqrt() * delta.powf(1.5);
        assert!(rel(l.normal_force, hertz) < 1e-12 && l.sliding);
        assert!(rel(-l.force.x, 0.3 * hertz) < 1e-12, "{} vs {}", -l.force.x, 0.3 * hertz);
        let ah = l.ah;
        let a = (R * delta).sqrt();
        assert!(rel(law.twisting_limit(ah), 3.0 * PI * a * 0.3 * hertz / 16.0) < 1e-12);
        assert_eq!((law.rolling_stiffness(ah), law.rolling_limit(ah)), (0.0, 0.0));
    }

    /// Twisting (Eqs. 1c, 3b): a spin about the normal meets `-(k_T a^2 / 2) Omega dt`
    /// below the limit and `3 pi a F_S,crit / 16` above, opposing the spin.
    #[test]
    fn twisting_torque_is_a_spring_below_its_limit_and_capped_above() {
        let (pair, law) = wall_law(0.05, 0.0, &Resistance::default());
        let x = 1.1;
        let a = x * x * pair.a0();
        let dt = 1e-10;
        let n = -Vector3::z();
        let (l, _) = at_wall(&law, x, Vector3::zeros(), n * 10.0, dt);
        let kt = 8.0 * pair.shear * a;
        assert!(!l.twisting && rel(l.torque_i.dot(&n), -0.5 * kt * a * a * 10.0 * dt) < 1e-12, "{l:?}");
        assert!(l.torque_i.x == 0.0 && l.torque_i.y == 0.0 && !l.sliding && !l.rolling);
        let (l, _) = at_wall(&law, x, Vector3::zeros(), n * 1e9, dt);
        let cap = 3.0 * PI * a * law.sliding_limit(x * x) / 16.0;
        assert!(rel(law.twisting_limit(x * x), cap) < 1e-12);
        assert!(l.twisting && rel(-l.torque_i.dot(&n), cap) < 1e-12);
        let off = Resistance { twisting: false, ..Resistance::default() };
        let (_, law_off) = wall_law(0.05, 0.0, &off);
        assert_eq!(at_wall(&law_off, x, Vector3::zeros(), n * 1e9, dt).0.torque_i, Vector3::zeros());
        assert_eq!(law_off.twisting_limit(x * x), 0.0);
    }

    /// Rolling (Eqs. 1d, 3c) without slip (`dv` cancels the contact-point velocity):
    /// the couple is `k_R R |w| dt` with `k_R = 4 F_C ah^(3/2)` below the limit and
    /// `4 F_L ah^(3/2) theta_crit R` above, opposing the spin.
    #[test]
    fn rolling_couple_is_a_spring_below_its_limit_and_capped_above() {
        let (pair, law) = wall_law(0.05, 0.0, &Resistance::default());
        let fc = pair.pull_off_force();
        let x = 1.3;
        let dt = 1e-10;
        let delta = law.normal().overlap_scale() * scaled_overlap(x);
        for (w, capped) in [(1e2, false), (1e9, true)] {
            let spin = Vector3::new(w, 0.0, 0.0);
            // Contact point velocity (R - delta) w x n = (R - delta) w y: cancel it.
            let dv = Vector3::new(0.0, -(R - delta) * w, 0.0);
            let (l, _) = at_wall(&law, x, dv, spin, dt);
            assert!(!l.sliding && l.rolling == capped, "{l:?}");
            let kr = 4.0 * fc * x.powi(3);
            assert!(rel(law.rolling_stiffness(x * x), kr) < 1e-12);
            let want = if capped { 4.0 * fc * x.powi(3) * 0.01 * R } else { kr * R * w * dt };
            assert!(rel(l.torque_i.norm(), want) < 1e-12, "{} vs {want}", l.torque_i.norm());
            assert!((l.torque_i.normalize() + spin.normalize()).norm() < 1e-12);
        }
        assert!(rel(law.rolling_limit(x * x), 4.0 * fc * x.powi(3) * 0.01 * R) < 1e-12);
        let off = Resistance { rolling: false, ..Resistance::default() };
        assert_eq!(wall_law(0.05, 0.0, &off).1.rolling_stiffness(1.0), 0.0);
    }

    /// The contact conserves angular momentum: with levers `r - delta/2` the torques on
    /// both particles and the moment of the force pair sum to zero (up to rounding).
    #[test]
    fn a_pair_contact_conserves_angular_momentum() {
        let (pi, pj) =
            (Particle::new(4e-6, 2500.0, 7e10, 0.17).unwrap(), Particle::new(6e-6, 2500.0, 7e10, 0.17).unwrap());
        let pair = Pair::particles(&pi, &pj, 0.05).unwrap();
        let inertia = 1.0 / (1.0 / (0.4 * pi.mass() * 16e-12) + 1.0 / (0.4 * pj.mass() * 36e-12));
        let law = ContactLaw::new(&pair, inertia, 0.2, BreakRule::Marshall, &Resistance::default());
        let dir = Vector3::new(0.3, -0.5, 0.8).normalize();
        let d = dir * (1e-5 - 2.0 * law.normal().overlap_scale());
        let mut h = ContactHistory::default();
        for (dv, wi, wj) in [
            (Vector3::new(0.01, 0.02, -0.03), Vector3::new(1e3, -2e3, 5e2), Vector3::new(-3e2, 1e2, 4e3)),
            (Vector3::new(2.0, -1.0, 0.5), Vector3::new(1e6, 0.0, 3e5), Vector3::new(0.0, -2e6, 0.0)),
        ] {
            let k = Kinematics::of_pair(d, d.norm_squared(), (4e-6, 6e-6), (dv, Vector3::zeros()), (wi, wj));
            assert!(rel(k.lever_i + k.lever_j, d.norm()) < 1e-15);
            let l = evaluate(&law, &mut h, &k, 1e-10).unwrap();
            let sum = l.torque_i + l.torque_j - d.cross(&l.force);
            let scale = l.torque_i.norm() + l.torque_j.norm() + d.norm() * l.force.norm();
            assert!(sum.norm() < 1e-14 * scale, "{} of {scale}", sum.norm());
        }
    }

    /// The planar evaluation is the law in space on planar kinematics (normal `-e_z`,
    /// velocity in `x`-`z`, spins about `e_y`), to the bit where not zero, over many
    /// steps of random states (springs carried, limits reached and left) and laws
    /// (adhesive and not, both slip rules, the rolling variants, twisting on and off).
    #[test]
    fn the_planar_evaluation_is_the_law_in_space_on_planar_kinematics() {
        use crate::contact::full::{evaluate_at, evaluate_planar, PlanarHistory, PlanarKinematics, PlanarLaw};
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut uniform = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let same = |a: f64, b: f64| a == b || (a.is_nan() && b.is_nan());
        let laws = [
            (0.05, Resistance::default()),
            (0.0, Resistance::default()),
            (0.05, Resistance { slip_rule: SlipRule::Spring, twisting: false, ..Resistance::default() }),
            (0.05, Resistance { rolling_stiffness: Some(5e3), rolling_friction: Some(0.02), ..Resistance::default() }),
            (0.05, Resistance { rolling: false, mu: 0.05, ..Resistance::default() }),
            (0.0, Resistance { rolling_friction: Some(0.1), slip_rule: SlipRule::Spring, ..Resistance::default() }),
        ];
        let mut checked = (0, 0, 0);
        for (gamma, res) in laws {
            let (_, law) = wall_law(gamma, 0.3, &res);
            let planar = PlanarLaw::of(&law);
            for _ in 0..40 {
                let (mut h3, mut h2) = (ContactHistory::default(), PlanarHistory::default());
                let two = uniform() < 0.5;
                for step in 0..60 {
                    let x = if law.normal().adhesive() { 0.5 + 1.5 * uniform() } else { 0.05 + 1.5 * uniform() };
                    let delta = law.normal().overlap_scale()
                        * if law.normal().adhesive() { scaled_overlap(x) } else { x.powi(4) };
                    let scale = if uniform() < 0.2 { 1e-4 } else { 1.0 };
                    let (u, v_z) = (scale * (uniform() - 0.5), uniform() - 0.5);
                    let (w_i, w_j) = (scale * 4e5 * (uniform() - 0.5), if two { 4e5 * (uniform() - 0.5) } else { 0.0 });
                    let (lever_i, lever_j) = if two { (R - 0.5 * delta, R - 0.5 * delta) } else { (R - delta, 0.0) };
                    let dt = if step == 0 { 0.0 } else { 1e-9 * uniform() };
                    let k = Kinematics {
                        n: Vector3::new(0.0, 0.0, -1.0),
                        delta,
                        dv: Vector3::new(u, 0.0, v_z),
                        w_i: Vector3::new(0.0, w_i, 0.0),
                        w_j: Vector3::new(0.0, w_j, 0.0),
                        lever_i,
                        lever_j,
                    };
                    let l3 = evaluate_at(&law, &mut h3, &k, x, dt);
                    let kp = PlanarKinematics { u, v_z, w_i, w_j, lever_i, lever_j };
                    let l2 = evaluate_planar(&planar, &mut h2, &kp, x, dt);
                    let what = format!("gamma {gamma}, {res:?}, step {step}: {l3:?} vs {l2:?}");
                    assert!(same(l3.force.x, l2.force), "{what}");
                    assert!(same(l3.torque_i.y, l2.torque_i) && same(l3.torque_j.y, l2.torque_j), "{what}");
                    assert!(l3.sliding == l2.sliding && l3.rolling == l2.rolling && !l3.twisting, "{what}");
                    assert!(same(h3.slide.x, h2.slide) && same(h3.roll.x, h2.roll), "{what}");
                    // The components the planar form leaves out are zero.
                    let out = [l3.force.y, l3.torque_i.x, l3.torque_i.z, l3.torque_j.x, l3.torque_j.z];
                    assert!(out
                        .iter()
                        .chain(&[h3.slide.y, h3.slide.z, h3.roll.y, h3.roll.z, h3.twist])
                        .all(|&c| c == 0.0));
                    checked.0 += 1;
                    checked.1 += usize::from(l2.sliding);
                    checked.2 += usize::from(l2.rolling);
                }
            }
        }
        // Both sides of both limits were met.
        assert!(checked.1 > checked.0 / 10 && checked.1 < checked.0 * 9 / 10, "{checked:?}");
        assert!(checked.2 > checked.0 / 20 && checked.2 < checked.0 * 9 / 10, "{checked:?}");
    }

    /// The warm-started solve gives the closed-form root (to 1.1e-15 x, as documented),
    /// from any previous `x`, and nothing below the break overlap.
    #[test]
    fn the_warm_started_solve_agrees_with_the_closed_form() {
        let (_, law) = wall_law(0.05, 0.0, &Resistance::default());
        for d in [-0.27, -0.2, -0.05, 0.0, 0.3, 2.0, 40.0] {
            let want = branch_x(d).unwrap();
            for prev in [0.0, X_END + 0.11, 0.9, want, 1.5, 3.0] {
                let x = solve_x(&law, d, prev).unwrap();
                assert!((x - want).abs() <= 1.1e-15 * want, "d = {d}, prev = {prev}: {x} vs {want}");
            }
        }
        assert!(solve_x(&law, law.scaled_break() - 1e-12, 1.0).is_none());
        let (_, hertz) = wall_law(0.0, 0.0, &Resistance::default());
        for d in [1e-6f64, 0.5, 3.0] {
            let x = solve_x(&hertz, d, 0.8).unwrap();
            assert!((x - d.powf(0.25)).abs() <= 8e-16 * x, "{d}");
        }
        assert!(solve_x(&hertz, -1e-300, 0.8).is_none());
    }

    /// The stored normal energy: `F_C (a0^2 / R) u(x)` with adhesion, its derivative
    /// in the overlap the elastic force (central differences, O(h^2)); Hertz
    /// `(8/15) E R^(1/2) delta^(5/2)` without.
    #[test]
    fn normal_energy_is_the_work_of_the_normal_force() {
        let (pair, law) = wall_law(0.05, 0.0, &Resistance::default());
        let (fc, s) = (pair.pull_off_force(), law.normal().overlap_scale());
        for x in [0.7, 1.0, 1.4] {
            let delta = s * scaled_overlap(x);
            assert!(rel(normal_energy(&law, delta).unwrap(), fc * s * scaled_energy(x)) < 1e-12);
            let h = 1e-6 * s;
            let f = (normal_energy(&law, delta + h).unwrap() - normal_energy(&law, delta - h).unwrap()) / (2.0 * h);
            assert!((f - fc * scaled_force(x)).abs() < 1e-7 * fc, "x = {x}: {f} vs {}", fc * scaled_force(x));
        }
        assert!(normal_energy(&law, 1.01 * law.normal().break_overlap()).is_none());
        let (pair, hertz) = wall_law(0.0, 0.0, &Resistance::default());
        let delta = 3e-9f64;
        let want = 8.0 / 15.0 * pair.youngs * R.sqrt() * delta.powf(2.5);
        assert!(rel(normal_energy(&hertz, delta).unwrap(), want) < 1e-12);
    }
}
