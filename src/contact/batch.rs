//! Four particle-particle contacts at once: [`super::full::evaluate`] lane by lane,
//! through the same law ([`super::law`]) over the four-lane [`F4`] (four lanes with
//! AVX, two and two with SSE2).
//!
//! Every lane performs exactly the floating-point operations of the scalar
//! [`evaluate`](super::full::evaluate) in the same order (no fused multiply-add; the
//! AVX build is chosen at run time and gives the same bits), so a contact gets the
//! same loads and history whichever path evaluates it (tested). What the common path
//! does not cover is left to the scalar function: a lane is marked `ok = false` when
//! its contact-radius solve needs more than two Newton steps or the closed form, when
//! the contact breaks, or when its law's switches differ from lane 0's.

use super::history::ContactHistory;
pub(crate) use super::lane::LANES;
use super::lane::{Lane, F4, M4};
pub(crate) use super::law::Switches;
use super::law::{self, Kin, LawNumbers, Springs};
use super::params::ContactLaw;
use super::vec3::V3;
use nalgebra::Vector3;

/// One 3-vector per lane (structure of arrays).
pub(crate) type V4 = V3<F4>;

impl V4 {
    /// Lane `l` as a vector.
    #[inline(always)]
    pub(crate) fn get(&self, l: usize) -> Vector3<f64> {
        Vector3::new(self.x.0[l], self.y.0[l], self.z.0[l])
    }
    /// Set lane `l` to `v`.
    #[inline(always)]
    pub(crate) fn set(&mut self, l: usize, v: &Vector3<f64>) {
        self.x.0[l] = v.x;
        self.y.0[l] = v.y;
        self.z.0[l] = v.z;
    }
}

/// The numbers of a [`ContactLaw`] the batch needs, one per lane.
pub(crate) type LawLanes = LawNumbers<F4>;

impl LawLanes {
    /// Lane `l` takes the numbers of `law`.
    pub(crate) fn set(&mut self, l: usize, law: &ContactLaw) {
        let s = LawNumbers::of(law);
        self.overlap_scale.0[l] = s.overlap_scale;
        self.scaled_break.0[l] = s.scaled_break;
        self.length_unit.0[l] = s.length_unit;
        self.force_unit.0[l] = s.force_unit;
        self.adhesion.0[l] = s.adhesion;
        self.adhesion_overlap.0[l] = s.adhesion_overlap;
        self.adhesion_limit.0[l] = s.adhesion_limit;
        self.x_warm.0[l] = s.x_warm;
        self.x_accept.0[l] = s.x_accept;
        self.eta_scale.0[l] = s.eta_scale;
        self.shear.0[l] = s.shear;
        self.eta_t_scale.0[l] = s.eta_t_scale;
        self.mu_limit.0[l] = s.mu_limit;
        self.limit_force.0[l] = s.limit_force;
        self.radius.0[l] = s.radius;
        self.rolling_k.0[l] = s.rolling_k;
        self.rolling_factor.0[l] = s.rolling_factor;
        self.eta_r_scale.0[l] = s.eta_r_scale;
        self.rolling_mu.0[l] = s.rolling_mu;
        self.theta_crit.0[l] = s.theta_crit;
    }

    /// Every lane takes the numbers of `law`.
    pub(crate) fn splat(law: &ContactLaw) -> Self {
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
pub(crate) struct PairBatch {
    /// Separation `x_j - x_i` (minimum image) \[m\].
    pub(crate) d: V4,
    /// `|d|^2` \[m^2\].
    pub(crate) d2: F4,
    /// Radii `r_i`, `r_j` \[m\].
    pub(crate) ri: F4,
    /// See `ri`.
    pub(crate) rj: F4,
    /// Relative velocity `v_i - v_j` \[m/s\].
    pub(crate) dv: V4,
    /// Angular velocities [rad/s] of `i` and `j`.
    pub(crate) wi: V4,
    /// See `wi`.
    pub(crate) wj: V4,
    /// Sliding spring (history in, history out) \[m\].
    pub(crate) slide: V4,
    /// Twisting angle (in, out) \[rad\].
    pub(crate) twist: F4,
    /// Rolling spring (in, out) \[m\].
    pub(crate) roll: V4,
    /// `x = ah^(1/2)` (in: the last one, out: the new one).
    pub(crate) x: F4,
    /// Out: force on `i` \[N\].
    pub(crate) force: V4,
    /// Out: torque on `i` \[N m\].
    pub(crate) torque_i: V4,
    /// Out: torque on `j` \[N m\].
    pub(crate) torque_j: V4,
    /// Out: overlap `delta` \[m\].
    pub(crate) delta: F4,
    /// Out: overlap over the smaller radius, `delta / min(r_i, r_j)` \[-\].
    pub(crate) overlap_ratio: F4,
    /// Out: whether the lane was evaluated (else: use the scalar `evaluate`).
    pub(crate) ok: M4,
}

impl PairBatch {
    /// Copy every input and history of lane `src` into lane `dst` (padding a batch).
    pub(crate) fn copy_lane(&mut self, src: usize, dst: usize) {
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
    pub(crate) fn set_history(&mut self, l: usize, h: &ContactHistory) {
        self.slide.set(l, &h.slide);
        self.twist.0[l] = h.twist;
        self.roll.set(l, &h.roll);
        self.x.0[l] = h.x;
    }

    /// The history of lane `l`.
    #[inline(always)]
    pub(crate) fn history(&self, l: usize) -> ContactHistory {
        ContactHistory { slide: self.slide.get(l), twist: self.twist.0[l], roll: self.roll.get(l), x: self.x.0[l] }
    }
}

/// Evaluate the four contacts of `b` with the laws `law` (switches `sw`) over `dt` \[s\]
/// (see the module documentation for which lanes are left to the scalar path).
pub(crate) fn evaluate_batch(b: &mut PairBatch, law: &LawLanes, sw: Switches, dt: f64) {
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

/// `pair_step` + [`super::full::evaluate`], four lanes at once: the law of
/// [`super::law`] after two warm-started Newton steps of the contact-radius solve
/// ([`super::full::solve_x`]).
#[inline(always)]
fn kernel(b: &mut PairBatch, law: &LawLanes, sw: Switches, dt: f64) {
    let (n, delta, lever_i, lever_j) = law::pair_geometry(b.d, b.d2, b.ri, b.rj);
    // Contact radius: two warm-started Newton steps (solve_x).
    let d = delta / law.overlap_scale;
    let warm = law::warm_start(b.x, law.x_warm) & d.greater_eq(law.scaled_break);
    let (x1, c1) = law::newton_step(b.x, d, law.adhesion_overlap);
    let (x2, c2) = law::newton_step(x1, d, law.adhesion_overlap);
    let ok1 = c1 & law::accepted(x1, law.x_accept);
    let ok2 = !c1 & c2 & law::accepted(x2, law.x_accept);
    let x = F4::select(ok1, x1, x2);
    let kin = Kin { n, dv: &b.dv, w_i: &b.wi, w_j: &b.wj, lever_i, lever_j };
    let mut s = Springs { slide: b.slide, twist: b.twist, roll: b.roll };
    let loads = law::contact(law, sw, &kin, &mut s, x, F4::splat(dt));
    b.slide = s.slide;
    b.twist = s.twist;
    b.roll = s.roll;
    b.force = loads.force;
    b.torque_i = loads.torque_i;
    b.torque_j = loads.torque_j;
    b.x = x;
    b.delta = delta;
    b.overlap_ratio = delta / b.ri.min(b.rj);
    b.ok = warm & (ok1 | ok2);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::full::{evaluate, Kinematics};
    use crate::contact::{BreakRule, Pair, Particle, Resistance};
    use rand::{RngExt, SeedableRng};

    fn law(res: &Resistance, rule: BreakRule) -> ContactLaw {
        law_at(0.05, res, rule)
    }

    fn law_at(gamma: f64, res: &Resistance, rule: BreakRule) -> ContactLaw {
        let p = Particle { radius: 5e-6, density: 2500.0, youngs: 7e8, poisson: 0.17 };
        let pair = Pair::particles(&p, &p, gamma).unwrap();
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
            // No adhesion (Hertz-Mindlin, Coulomb limits), with the sds rolling resistance.
            law_at(
                0.0,
                &Resistance { rolling_stiffness: Some(200.0), rolling_friction: Some(0.1), ..Resistance::default() },
                BreakRule::Marshall,
            ),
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
                    let x_true = law.normal.branch_x(ds).unwrap_or(0.6);
                    let x_prev = x_true * (1.0 + 1e-4 * (rng.random::<f64>() - 0.5));
                    let a_prev = x_prev * x_prev * law.normal.length_unit;
                    let stretch = law.sliding_limit(x_prev * x_prev) / law.tangential_stiffness(a_prev);
                    let h = ContactHistory {
                        slide: random_vec(&mut rng, 2.0 * stretch),
                        twist: (rng.random::<f64>() - 0.5) * 4.0 * stretch / a_prev,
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
