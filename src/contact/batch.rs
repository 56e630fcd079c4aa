//! Four particle-particle contacts at once: [`super::full::evaluate`] lane by lane,
//! in a form the compiler turns into SIMD (four lanes with AVX, two and two with SSE2).
//!
//! Every lane performs exactly the floating-point operations of the scalar
//! [`evaluate`](super::full::evaluate) in the same order (no fused multiply-add; the
//! AVX build is chosen at run time and gives the same bits), so a contact gets the
//! same loads and history whichever path evaluates it (tested). What the common path
//! does not cover is left to the scalar function: a lane is marked `ok = false` when
//! its contact-radius solve needs more than two Newton steps or the closed form, when
//! the contact breaks, or when its law's switches differ from lane 0's.

use super::full::ContactLaw;
use super::history::ContactHistory;
use super::jkr::X_END;
use nalgebra::Vector3;
use std::f64::consts::PI;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// Number of contacts per batch.
pub const LANES: usize = 4;

/// One `f64` per lane.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct F4(pub [f64; LANES]);

impl F4 {
    /// All lanes `v`.
    #[inline(always)]
    pub fn splat(v: f64) -> Self {
        Self([v; LANES])
    }
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        let a = self.0;
        Self(std::array::from_fn(|l| f(a[l])))
    }
    #[inline(always)]
    fn zip(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        let (a, b) = (self.0, o.0);
        Self(std::array::from_fn(|l| f(a[l], b[l])))
    }
    #[inline(always)]
    fn cmp(self, o: Self, f: impl Fn(f64, f64) -> bool) -> M4 {
        let (a, b) = (self.0, o.0);
        M4(std::array::from_fn(|l| f(a[l], b[l])))
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        self.map(f64::sqrt)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        self.map(f64::abs)
    }
}

macro_rules! lane_op {
    ($tr:ident, $m:ident, $op:tt) => {
        impl $tr for F4 {
            type Output = F4;
            #[inline(always)]
            fn $m(self, o: F4) -> F4 {
                self.zip(o, |a, b| a $op b)
            }
        }
    };
}
lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);
lane_op!(Div, div, /);

impl Neg for F4 {
    type Output = F4;
    #[inline(always)]
    fn neg(self) -> F4 {
        self.map(|a| -a)
    }
}

/// One flag per lane.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct M4(pub [bool; LANES]);

impl M4 {
    #[inline(always)]
    fn and(self, o: Self) -> Self {
        let (a, b) = (self.0, o.0);
        M4(std::array::from_fn(|l| a[l] & b[l]))
    }
    #[inline(always)]
    fn or(self, o: Self) -> Self {
        let (a, b) = (self.0, o.0);
        M4(std::array::from_fn(|l| a[l] | b[l]))
    }
    /// Whether any lane is set.
    #[inline(always)]
    fn any(self) -> bool {
        self.0.iter().any(|&a| a)
    }
    #[inline(always)]
    fn not(self) -> Self {
        let a = self.0;
        M4(std::array::from_fn(|l| !a[l]))
    }
    /// Per lane: `a` where set, else `b`.
    #[inline(always)]
    fn select(self, a: F4, b: F4) -> F4 {
        let (m, a, b) = (self.0, a.0, b.0);
        F4(std::array::from_fn(|l| if m[l] { a[l] } else { b[l] }))
    }
    #[inline(always)]
    fn select3(self, a: V4, b: V4) -> V4 {
        V4 { x: self.select(a.x, b.x), y: self.select(a.y, b.y), z: self.select(a.z, b.z) }
    }
}

/// One 3-vector per lane (structure of arrays).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct V4 {
    /// x components.
    pub x: F4,
    /// y components.
    pub y: F4,
    /// z components.
    pub z: F4,
}

impl V4 {
    /// Lane `l` as a vector.
    #[inline(always)]
    pub fn get(&self, l: usize) -> Vector3<f64> {
        Vector3::new(self.x.0[l], self.y.0[l], self.z.0[l])
    }
    /// Set lane `l` to `v`.
    #[inline(always)]
    pub fn set(&mut self, l: usize, v: &Vector3<f64>) {
        self.x.0[l] = v.x;
        self.y.0[l] = v.y;
        self.z.0[l] = v.z;
    }
    /// nalgebra's `dot`: `(a.x b.x + a.y b.y) + a.z b.z`.
    #[inline(always)]
    fn dot(self, o: Self) -> F4 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    /// nalgebra's `cross`.
    #[inline(always)]
    fn cross(self, o: Self) -> Self {
        V4 { x: self.y * o.z - self.z * o.y, y: self.z * o.x - self.x * o.z, z: self.x * o.y - self.y * o.x }
    }
    #[inline(always)]
    fn scale(self, s: F4) -> Self {
        V4 { x: self.x * s, y: self.y * s, z: self.z * s }
    }
    #[inline(always)]
    fn unscale(self, s: F4) -> Self {
        V4 { x: self.x / s, y: self.y / s, z: self.z / s }
    }
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        V4 { x: self.x + o.x, y: self.y + o.y, z: self.z + o.z }
    }
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        V4 { x: self.x - o.x, y: self.y - o.y, z: self.z - o.z }
    }
    #[inline(always)]
    fn neg(self) -> Self {
        V4 { x: -self.x, y: -self.y, z: -self.z }
    }
    /// [`super::history::to_tangent_plane`], lane by lane.
    #[inline(always)]
    fn to_tangent_plane(self, n: V4) -> Self {
        let len2 = self.dot(self);
        let p = self.sub(n.scale(self.dot(n)));
        let p2 = p.dot(p);
        let rotated = p.scale((len2 / p2).sqrt());
        let zero = F4::splat(0.0);
        let kept = len2.cmp(zero, |a, b| a == b);
        let dropped = p2.cmp(F4::splat(1e-300), |a, b| a <= b);
        kept.select3(self, dropped.select3(V4 { x: zero, y: zero, z: zero }, rotated))
    }
}

/// The numbers of a [`ContactLaw`] the batch needs, one per lane.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LawLanes {
    overlap_scale: F4,
    scaled_break: F4,
    a0: F4,
    pull_off: F4,
    eta_scale: F4,
    shear: F4,
    eta_t_scale: F4,
    mu_limit: F4,
    limit_force: F4,
    radius: F4,
    rolling_k: F4,
    rolling_factor: F4,
    eta_r_scale: F4,
    rolling_mu: F4,
    theta_crit: F4,
}

/// The switches of a law; a batch runs lanes with the switches of its lane 0.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Switches {
    rolling: bool,
    twisting: bool,
    constant_rolling_spring: bool,
    rolling_friction: bool,
}

impl Switches {
    /// The switches of `law`.
    pub fn of(law: &ContactLaw) -> Self {
        Self {
            rolling: law.rolling,
            twisting: law.twisting,
            constant_rolling_spring: law.rolling_k.is_some(),
            rolling_friction: law.rolling_mu.is_some(),
        }
    }
}

impl LawLanes {
    /// Lane `l` takes the numbers of `law`.
    pub fn set(&mut self, l: usize, law: &ContactLaw) {
        let n = &law.normal;
        self.overlap_scale.0[l] = n.overlap_scale;
        self.scaled_break.0[l] = law.scaled_break;
        self.a0.0[l] = n.a0;
        self.pull_off.0[l] = n.pull_off_force;
        self.eta_scale.0[l] = n.eta_scale;
        self.shear.0[l] = law.shear;
        self.eta_t_scale.0[l] = law.eta_t_scale;
        self.mu_limit.0[l] = law.mu * law.limit_force;
        self.limit_force.0[l] = law.limit_force;
        self.radius.0[l] = law.radius;
        self.rolling_k.0[l] = law.rolling_k.unwrap_or(0.0);
        self.rolling_factor.0[l] = law.rolling_factor;
        self.eta_r_scale.0[l] = law.eta_r_scale;
        self.rolling_mu.0[l] = law.rolling_mu.unwrap_or(0.0);
        self.theta_crit.0[l] = law.theta_crit;
    }

    /// Every lane takes the numbers of `law`.
    pub fn splat(law: &ContactLaw) -> Self {
        let mut s = Self::default();
        for l in 0..LANES {
            s.set(l, law);
        }
        s
    }
}

/// Inputs, history and results of four contacts `i`-`j` (as for
/// [`super::full::evaluate`] through the packing engine's pair step).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PairBatch {
    /// Separation `x_j - x_i` (minimum image) \[m\].
    pub d: V4,
    /// `|d|^2` \[m^2\].
    pub d2: F4,
    /// Radii `r_i`, `r_j` \[m\].
    pub ri: F4,
    /// See `ri`.
    pub rj: F4,
    /// Relative velocity `v_i - v_j` \[m/s\].
    pub dv: V4,
    /// Angular velocities [rad/s] of `i` and `j`.
    pub wi: V4,
    /// See `wi`.
    pub wj: V4,
    /// Sliding spring (history in, history out) \[m\].
    pub slide: V4,
    /// Twisting angle (in, out) \[rad\].
    pub twist: F4,
    /// Rolling spring (in, out) \[m\].
    pub roll: V4,
    /// `x = ah^(1/2)` (in: the last one, out: the new one).
    pub x: F4,
    /// Out: force on `i` \[N\].
    pub force: V4,
    /// Out: torque on `i` \[N m\].
    pub torque_i: V4,
    /// Out: torque on `j` \[N m\].
    pub torque_j: V4,
    /// Out: overlap `delta` \[m\].
    pub delta: F4,
    /// Out: overlap over the smaller radius, `delta / min(r_i, r_j)` \[-\].
    pub overlap_ratio: F4,
    /// Out: whether the lane was evaluated (else: use the scalar `evaluate`).
    pub ok: M4,
}

impl PairBatch {
    /// Copy every input and history of lane `src` into lane `dst` (padding a batch).
    pub fn copy_lane(&mut self, src: usize, dst: usize) {
        for v in [&mut self.d, &mut self.dv, &mut self.wi, &mut self.wj, &mut self.slide, &mut self.roll] {
            v.x.0[dst] = v.x.0[src];
            v.y.0[dst] = v.y.0[src];
            v.z.0[dst] = v.z.0[src];
        }
        for f in [&mut self.d2, &mut self.ri, &mut self.rj, &mut self.twist, &mut self.x] {
            f.0[dst] = f.0[src];
        }
    }

    /// Lane `l` takes the history `h`.
    #[inline(always)]
    pub fn set_history(&mut self, l: usize, h: &ContactHistory) {
        self.slide.set(l, &h.slide);
        self.twist.0[l] = h.twist;
        self.roll.set(l, &h.roll);
        self.x.0[l] = h.x;
    }

    /// The history of lane `l`.
    #[inline(always)]
    pub fn history(&self, l: usize) -> ContactHistory {
        ContactHistory { slide: self.slide.get(l), twist: self.twist.0[l], roll: self.roll.get(l), x: self.x.0[l] }
    }
}

/// Evaluate the four contacts of `b` with the laws `law` (switches `sw`) over `dt` \[s\]
/// (see the module documentation for which lanes are left to the scalar path).
pub fn evaluate_batch(b: &mut PairBatch, law: &LawLanes, sw: Switches, dt: f64) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: the CPU has AVX (checked just above).
            unsafe { evaluate_batch_avx(b, law, sw, dt) };
            return;
        }
    }
    kernel(b, law, sw, dt);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
fn evaluate_batch_avx(b: &mut PairBatch, law: &LawLanes, sw: Switches, dt: f64) {
    kernel(b, law, sw, dt);
}

/// The arithmetic of `pair_step` + [`super::full::evaluate`], four lanes at once.
#[inline(always)]
fn kernel(b: &mut PairBatch, law: &LawLanes, sw: Switches, dt: f64) {
    let dt = F4::splat(dt);
    let half = F4::splat(0.5);
    // Kinematics.
    let dist = b.d2.sqrt();
    let delta = (b.ri + b.rj) - dist;
    let n = b.d.scale(F4::splat(1.0) / dist);
    let dv = b.dv;
    let lever_i = b.ri - half * delta;
    let lever_j = b.rj - half * delta;
    // Contact radius: two warm-started Newton steps (solve_x).
    let d = delta / law.overlap_scale;
    let third2 = F4::splat(2.0 / 3.0);
    let newton = |x: F4| {
        let x3 = x * x * x;
        let step = (x * (x3 - third2) - d) / (F4::splat(4.0) * x3 - third2);
        let x = x - step;
        (x, step.abs().cmp(F4::splat(1e-8) * x, |a, b| a <= b))
    };
    let x_end_ok = |x: F4| x.cmp(F4::splat(X_END + 0.05), |a, b| a > b);
    let warm = b.x.cmp(F4::splat(X_END + 0.1), |a, b| a > b).and(d.cmp(law.scaled_break, |a, b| a >= b));
    let (x1, c1) = newton(b.x);
    let (x2, c2) = newton(x1);
    let ok1 = c1.and(x_end_ok(x1));
    let ok2 = c1.not().and(c2).and(x_end_ok(x2));
    let ok = warm.and(ok1.or(ok2));
    let x = ok1.select(x1, x2);
    // Normal force.
    let x3 = x * x * x;
    let ah = x * x;
    let a = ah * law.a0;
    let f_scaled = F4::splat(4.0) * x3 * (x3 - F4::splat(1.0));
    let fn_elastic = law.pull_off * f_scaled;
    let eta_n = law.eta_scale * x;
    let vc = dv.add(b.wi.scale(lever_i).add(b.wj.scale(lever_j)).cross(n));
    let vn = vc.dot(n);
    let vt = vc.sub(n.scale(vn));
    let fn_total = fn_elastic + eta_n * vn;
    let mut force = n.neg().scale(fn_total);
    // Sliding.
    let kt = F4::splat(8.0) * law.shear * a;
    let eta_t = law.eta_t_scale * x;
    let two = F4::splat(2.0);
    let fs_crit = law.mu_limit * (f_scaled + two).abs();
    let s = b.slide.to_tangent_plane(n).add(vt.scale(dt));
    let ft = s.scale(kt).add(vt.scale(eta_t)).neg();
    let ft_len2 = ft.dot(ft);
    let slips = ft_len2.cmp(fs_crit * fs_crit, |a, b| a > b);
    let mut ft = ft;
    b.slide = s;
    if slips.any() {
        let ft_lim = ft.scale(fs_crit / ft_len2.sqrt());
        ft = slips.select3(ft_lim, ft);
        b.slide = slips.select3(ft_lim.neg().unscale(kt), s);
    }
    force = force.add(ft);
    let ti = n.scale(lever_i).cross(ft);
    let tj = n.scale(lever_j).cross(ft);
    // Twisting.
    let mut mt = F4::splat(0.0);
    if sw.twisting {
        let omega_t = b.wi.sub(b.wj).dot(n);
        let ktw = half * kt * a * a;
        let etw = half * eta_t * a * a;
        let mt_crit = F4::splat(3.0 * PI) * a * fs_crit / F4::splat(16.0);
        let phi = b.twist + omega_t * dt;
        let m = -(ktw * phi + etw * omega_t);
        let turns = m.abs().cmp(mt_crit, |a, b| a > b);
        mt = m;
        b.twist = phi;
        if turns.any() {
            let m_lim = mt_crit.zip(m, f64::copysign);
            mt = turns.select(m_lim, m);
            b.twist = turns.select(-m_lim / ktw, phi);
        }
    }
    // Rolling.
    let mut mr = V4::default();
    if sw.rolling {
        let vl = b.wi.sub(b.wj).cross(n).neg().scale(law.radius);
        let (kr, eta_r) = if sw.constant_rolling_spring {
            (law.rolling_k * law.radius, law.eta_r_scale)
        } else {
            (F4::splat(4.0) * law.rolling_factor * law.pull_off * x3, law.eta_r_scale * x * x.sqrt())
        };
        let mr_crit = if sw.rolling_friction {
            law.rolling_mu * law.limit_force * (f_scaled + two).abs() * law.radius
        } else {
            F4::splat(4.0) * law.limit_force * x3 * law.theta_crit * law.radius
        };
        let z = b.roll.to_tangent_plane(n).add(vl.scale(dt));
        let fr = z.scale(kr).add(vl.scale(eta_r));
        let fr_len2 = fr.dot(fr);
        let rolls = fr_len2.cmp(mr_crit * mr_crit, |a, b| a > b);
        let mut fr = fr;
        b.roll = z;
        if rolls.any() {
            let fr_lim = fr.scale(mr_crit / fr_len2.sqrt());
            fr = rolls.select3(fr_lim, fr);
            b.roll = rolls.select3(fr_lim.unscale(kr), z);
        }
        mr = n.cross(fr);
    }
    let nm = n.scale(mt);
    b.force = force;
    b.torque_i = ti.add(nm).add(mr);
    b.torque_j = tj.sub(nm).sub(mr);
    b.x = x;
    b.delta = delta;
    b.overlap_ratio = delta / b.ri.zip(b.rj, f64::min);
    b.ok = ok;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::full::{evaluate, Kinematics};
    use crate::contact::{BreakRule, Pair, Particle, Resistance};
    use rand::{RngExt, SeedableRng};

    fn law(res: &Resistance, rule: BreakRule) -> ContactLaw {
        let p = Particle { radius: 5e-6, density: 2500.0, youngs: 7e8, poisson: 0.17 };
        let pair = Pair::particles(&p, &p, 0.05).unwrap();
        let inertia = 0.5 * 0.4 * p.mass() * p.radius * p.radius;
        ContactLaw::new(&pair, inertia, 0.3, rule, res)
    }

    fn random_vec(rng: &mut impl RngExt, scale: f64) -> Vector3<f64> {
        Vector3::new(rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5) * (2.0 * scale)
    }

    /// Random contacts through the batch and through the scalar `evaluate`: every lane
    /// the batch evaluates has the same loads and history, to the bit.
    #[test]
    fn batch_lanes_equal_the_scalar_evaluation_bitwise() {
        let laws = [
            law(&Resistance::default(), BreakRule::Marshall),
            law(
                &Resistance {
                    rolling_stiffness: Some(200.0),
                    rolling_friction: Some(0.1),
                    damping: Some(0.06),
                    ..Resistance::default()
                },
                BreakRule::Lammps,
            ),
            law(&Resistance { rolling: false, twisting: false, ..Resistance::default() }, BreakRule::Marshall),
        ];
        let mut rng = rand::rngs::StdRng::seed_from_u64(11);
        let dt = 1e-9;
        for law in &laws {
            let (mut ok, mut limited, mut total) = (0, [0usize; 3], 0);
            for _ in 0..2000 {
                let mut b = PairBatch::default();
                let mut kins = Vec::new();
                let mut hists = Vec::new();
                for l in 0..LANES {
                    let r = 5e-6;
                    // Scaled overlap anywhere on the attached branch (and a little past it).
                    let ds = law.scaled_break - 0.01 + rng.random::<f64>() * 2.0;
                    let delta = ds * law.normal.overlap_scale;
                    let dir = random_vec(&mut rng, 1.0).normalize();
                    let d = dir * (2.0 * r - delta);
                    let x_true = crate::contact::jkr::branch_x(ds).unwrap_or(0.6);
                    let x_prev = x_true * (1.0 + 1e-4 * (rng.random::<f64>() - 0.5));
                    let stretch =
                        law.sliding_limit(x_prev * x_prev) / law.tangential_stiffness(x_prev * x_prev * law.normal.a0);
                    let h = ContactHistory {
                        slide: random_vec(&mut rng, 2.0 * stretch),
                        twist: (rng.random::<f64>() - 0.5) * 4.0 * stretch / (x_prev * x_prev * law.normal.a0),
                        roll: random_vec(&mut rng, 0.05 * r),
                        x: x_prev,
                    };
                    let (vi, vj) = (random_vec(&mut rng, 0.01), random_vec(&mut rng, 0.01));
                    let (wi, wj) = (random_vec(&mut rng, 1e3), random_vec(&mut rng, 1e3));
                    b.d.set(l, &d);
                    b.d2.0[l] = d.norm_squared();
                    b.ri.0[l] = r;
                    b.rj.0[l] = r;
                    b.dv.set(l, &(vi - vj));
                    b.wi.set(l, &wi);
                    b.wj.set(l, &wj);
                    b.set_history(l, &h);
                    let d2 = d.norm_squared();
                    let dist = d2.sqrt();
                    let delta = 2.0 * r - dist;
                    kins.push(Kinematics {
                        n: d * (1.0 / dist),
                        delta,
                        dv: vi - vj,
                        w_i: wi,
                        w_j: wj,
                        lever_i: r - 0.5 * delta,
                        lever_j: r - 0.5 * delta,
                    });
                    hists.push(h);
                }
                // The portable build (SSE2) gives the bits of the dispatched one (AVX here).
                let mut portable = b;
                kernel(&mut portable, &LawLanes::splat(law), Switches::of(law), dt);
                evaluate_batch(&mut b, &LawLanes::splat(law), Switches::of(law), dt);
                // (compared as text: a lane the batch leaves out may hold NaN in both)
                assert_eq!(format!("{portable:?}"), format!("{b:?}"));
                for l in 0..LANES {
                    total += 1;
                    let mut h = hists[l];
                    let load = evaluate(law, &mut h, &kins[l], dt);
                    if !b.ok.0[l] {
                        continue;
                    }
                    ok += 1;
                    let load = load.expect("a lane the batch evaluates does not break");
                    assert_eq!(b.history(l), h);
                    assert_eq!(b.force.get(l), load.force);
                    assert_eq!(b.torque_i.get(l), load.torque_i);
                    assert_eq!(b.torque_j.get(l), load.torque_j);
                    assert_eq!(b.delta.0[l], kins[l].delta);
                    assert_eq!(b.overlap_ratio.0[l], kins[l].delta / 5e-6);
                    limited[0] += load.sliding as usize;
                    limited[1] += load.twisting as usize;
                    limited[2] += load.rolling as usize;
                }
            }
            // Most lanes go through the batch, and the limits are exercised.
            assert!(ok > total * 3 / 4, "{ok} of {total}");
            assert!(limited[0] > 100, "{limited:?}");
            if law.twisting {
                assert!(limited[1] > 100, "{limited:?}");
            }
            if law.rolling {
                assert!(limited[2] > 100, "{limited:?}");
            }
        }
    }
}
