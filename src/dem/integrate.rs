//! Velocity-Verlet integration of translation and rotation: the first half kick and
//! the drift of every particle, the force evaluation of all parts, the second half
//! kick; `advance(k)` fuses the end of a step (second half kick) with the start of
//! the next (first half kick, drift) in one pass over the particles.

use super::forces::PartContext;
use super::parts::{chunks_at, Part, Slices3};
use super::periodic::wrap;
use super::team::Team;
use super::{Engine, EngineConfig};
use crate::contact::batch::LawLanes;
use crate::error::DemError;
use nalgebra::Vector3;
use rayon::prelude::*;

impl Engine {
    /// Evaluate all contacts and sum forces and torques per particle.
    /// With `init`, first set every force to gravity and every torque to zero (else the
    /// drift did it, per part); with `kick`, finish the step's second half kick in the
    /// same pass; with `fuse` also the next step's drift (returns its largest squared
    /// displacement since the last rebuild, else 0).
    ///
    /// The particles are cut into parts (see [`super::parts`]); part `p` evaluates the
    /// pair-list entries whose first particle it owns and its particles' wall contacts,
    /// and sums the loads into the forces of the particles it owns. The load on a
    /// second particle owned by a later part goes into the part's overflow list; the
    /// lists are added, in part order and each in pair-list order, in the final pass.
    /// The arithmetic and its order depend on the state and the part count only, never
    /// on the number of threads or on which thread runs which part; with a team of as
    /// many threads as parts, the leader claims part 0 first in every pass and a helper
    /// that keeps up claims the same later part each pass (see [`super::Team`]).
    pub(super) fn forces(&mut self, kick: bool, init: bool, fuse: bool, team: Option<&Team>) -> Result<f64, DemError> {
        let n = self.len();
        let k = self.parts.count.max(1);
        if self.parts.cuts.len() != k + 1 || self.parts.cuts[k] != n {
            self.plan_parts();
        }
        let (dt, width, g) = (self.cfg.dt, self.cfg.width, self.cfg.gravity);
        let st = &mut self.state;
        if init {
            for ((f, t), m) in st.f.iter_mut().zip(&mut st.t).zip(&st.mass) {
                *f = Vector3::new(0.0, 0.0, -m * g);
                *t = Vector3::zeros();
            }
        }
        self.parts.overflow.resize_with(k, Vec::new);
        let cuts = &self.parts.cuts;
        let (x, v, w, r, frozen) = (&st.x, &st.v, &st.w, &st.r, &st.frozen);
        let mut parts = Vec::with_capacity(k);
        let (mut slots, mut hists) = (&mut self.list.slots[..], &mut self.list.hists[..]);
        let (mut walls, mut wall_active) = (&mut self.walls.slots[..], &mut self.walls.active[..]);
        let targets = chunks_at(cuts, (&mut st.f[..], &mut st.t[..], &mut [][..], &mut [][..]));
        for (((p, (start, (f, t, _, _))), overflow), s_end) in
            targets.into_iter().enumerate().zip(self.parts.overflow.iter_mut()).zip(&self.parts.slot_cuts[1..])
        {
            let cut = s_end - self.parts.slot_cuts[p];
            let owned = cuts[p + 1] - cuts[p];
            let (s_now, s_rest) = std::mem::take(&mut slots).split_at_mut(cut);
            let (h_now, h_rest) = std::mem::take(&mut hists).split_at_mut(cut);
            let (w_now, w_rest) = std::mem::take(&mut walls).split_at_mut(owned);
            let (a_now, a_rest) = std::mem::take(&mut wall_active).split_at_mut(owned);
            overflow.clear();
            parts.push(Part { slots: s_now, hists: h_now, walls: w_now, wall_active: a_now, start, f, t, overflow });
            (slots, hists, walls, wall_active) = (s_rest, h_rest, w_rest, a_rest);
        }
        let ctx = PartContext {
            laws: &self.list.laws,
            wall_laws: &self.walls.laws,
            x,
            v,
            w,
            r,
            frozen,
            touched: &st.touched,
            width,
            dt,
            batched: self.batched,
            mono: LawLanes::splat(&self.mono_pp),
        };
        let (breaks, max_ov) = match team {
            Some(team) => {
                team.map(parts, |p| ctx.run(p)).into_iter().fold((0u64, 0.0f64), |a, b| (a.0 + b.0, a.1.max(b.1)))
            }
            None => parts.into_par_iter().map(|p| ctx.run(p)).reduce(|| (0, 0.0), |a, b| (a.0 + b.0, a.1.max(b.1))),
        };
        self.breaks += breaks;
        if max_ov.is_nan() || max_ov > self.cfg.max_overlap {
            let (i, other) = self.worst_overlap();
            return Err(DemError::Overlap {
                i,
                other: other.into(),
                ratio: max_ov,
                limit: self.cfg.max_overlap,
                time: self.time,
                step: self.steps,
            });
        }
        // Add the loads the parts left for particles beyond their own (in part order,
        // each part's in the order of its pair list), then kick, per particle.
        // With `fuse`, go on with the next step's drift of the particle.
        let st = &mut self.state;
        let (overflow, frozen, kicks) = (&self.parts.overflow, &st.frozen, &st.kick);
        let drift = Drift::new(&st.mass, &st.kick, &st.frozen, &self.cfg);
        let finish = |p0: usize, (f, t, v): Slices3, (w, x, disp): Slices3| {
            let end = p0 + f.len();
            for list in overflow {
                for e in list.iter().filter(|e| (p0..end).contains(&(e.j as usize))) {
                    f[e.j as usize - p0] += e.force;
                    t[e.j as usize - p0] += e.torque;
                }
            }
            let (mut bad, mut max_disp2) = (false, 0.0f64);
            for q in 0..f.len() {
                let p = p0 + q;
                if kick && !frozen[p] {
                    v[q] += f[q] * kicks[p].0;
                    w[q] += t[q] * kicks[p].1;
                }
                bad |= !(f[q].iter().all(|c| c.is_finite()) && t[q].iter().all(|c| c.is_finite()));
            }
            // Only on a failure: the first particle with a load that is not finite
            // (before the drift below resets the loads).
            let bad = bad
                .then(|| {
                    (0..f.len()).find(|&q| !(f[q].iter().all(|c| c.is_finite()) && t[q].iter().all(|c| c.is_finite())))
                })
                .flatten()
                .map(|q| p0 + q);
            if fuse {
                // A loop of its own: measured faster than one loop doing both.
                for q in 0..f.len() {
                    let d = drift.one(p0 + q, (&mut x[q], &mut v[q], &mut w[q]), &mut disp[q], &mut f[q], &mut t[q]);
                    max_disp2 = max_disp2.max(d);
                }
            }
            (bad, max_disp2)
        };
        let fold = |a: (Option<usize>, f64), b: (Option<usize>, f64)| (a.0.or(b.0), a.1.max(b.1));
        let (bad, max_disp2) = match team {
            Some(team) if n > 0 => {
                let a = chunks_at(&self.parts.cuts, (&mut st.f[..], &mut st.t[..], &mut st.v[..], &mut st.w[..]));
                let b = chunks_at(&self.parts.cuts, (&mut st.x[..], &mut st.disp[..], &mut [][..], &mut [][..]));
                let items: Vec<_> = a.into_iter().zip(b).collect();
                team.map(items, |((p0, (f, t, v, w)), (_, (x, disp, _, _)))| finish(p0, (f, t, v), (w, x, disp)))
                    .into_iter()
                    .fold((None, 0.0), fold)
            }
            _ => finish(0, (&mut st.f, &mut st.t, &mut st.v), (&mut st.w, &mut st.x, &mut st.disp)),
        };
        if let Some(i) = bad {
            return Err(DemError::NonFinite { i, time: self.time, step: self.steps });
        }
        Ok(max_disp2)
    }

    /// `count` velocity-Verlet steps (see [`Engine::advance`]).
    pub(super) fn step_with(&mut self, count: u64, team: Option<&Team>) -> Result<(), DemError> {
        if count == 0 {
            return Ok(());
        }
        if self.list.need_rebuild {
            self.rebuild()?;
            self.forces(false, true, false, team)?;
        }
        let mut max_disp2 = self.drift(team);
        for s in 0..count {
            self.check_drift(max_disp2)?;
            max_disp2 = self.forces(true, false, s + 1 < count, team)?;
            self.time += self.cfg.dt;
            self.steps += 1;
        }
        Ok(())
    }

    /// First half kick and drift of every particle (see [`Drift::one`]); returns the
    /// largest squared displacement since the last rebuild (infinite: a step too long).
    fn drift(&mut self, team: Option<&Team>) -> f64 {
        let st = &mut self.state;
        let n = st.x.len();
        let ctx = Drift::new(&st.mass, &st.kick, &st.frozen, &self.cfg);
        let range = |i0: usize, (x, v, w): Slices3, (disp, f, t): Slices3| {
            let mut m = 0.0f64;
            for q in 0..x.len() {
                m = m.max(ctx.one(i0 + q, (&mut x[q], &mut v[q], &mut w[q]), &mut disp[q], &mut f[q], &mut t[q]));
            }
            m
        };
        match team {
            Some(team) if n > 0 => {
                let cuts = &self.parts.cuts;
                let a = chunks_at(cuts, (&mut st.x[..], &mut st.v[..], &mut st.w[..], &mut st.disp[..]));
                let b = chunks_at(cuts, (&mut st.f[..], &mut st.t[..], &mut [][..], &mut [][..]));
                let items: Vec<_> = a.into_iter().zip(b).collect();
                team.map(items, |((i0, (x, v, w, disp)), (_, (f, t, _, _)))| range(i0, (x, v, w), (disp, f, t)))
                    .into_iter()
                    .fold(0.0, f64::max)
            }
            _ => range(0, (&mut st.x, &mut st.v, &mut st.w), (&mut st.disp, &mut st.f, &mut st.t)),
        }
    }
}

/// What the drift of a particle needs besides its own state.
struct Drift<'a> {
    mass: &'a [f64],
    kick: &'a [(f64, f64)],
    frozen: &'a [bool],
    g: f64,
    dt: f64,
    width: f64,
    half_skin: f64,
}

impl<'a> Drift<'a> {
    fn new(mass: &'a [f64], kick: &'a [(f64, f64)], frozen: &'a [bool], cfg: &EngineConfig) -> Self {
        Self { mass, kick, frozen, g: cfg.gravity, dt: cfg.dt, width: cfg.width, half_skin: 0.5 * cfg.skin }
    }

    /// Particle `i`: half kick with its last force `f` and torque `t`, drift by `v dt`
    /// (x, y wrapped), then `f` reset to gravity and `t` to zero for the coming
    /// evaluation. Returns its squared displacement since the last rebuild, or
    /// infinity for a step longer than half the skin (or not finite).
    #[inline(always)]
    fn one(
        &self,
        i: usize,
        (x, v, w): (&mut Vector3<f64>, &mut Vector3<f64>, &mut Vector3<f64>),
        disp: &mut Vector3<f64>,
        f: &mut Vector3<f64>,
        t: &mut Vector3<f64>,
    ) -> f64 {
        let (fi, ti) = (*f, *t);
        *f = Vector3::new(0.0, 0.0, -self.mass[i] * self.g);
        *t = Vector3::zeros();
        if self.frozen[i] {
            return 0.0;
        }
        *v += fi * self.kick[i].0;
        *w += ti * self.kick[i].1;
        let dx = *v * self.dt;
        *x += dx;
        x.x = wrap(x.x, self.width);
        x.y = wrap(x.y, self.width);
        *disp += dx;
        let step2 = dx.norm_squared();
        if step2.is_nan() || step2 > self.half_skin * self.half_skin {
            return f64::INFINITY;
        }
        disp.norm_squared()
    }
}

#[cfg(test)]
mod tests {
    use crate::dem::tests::{config, R};
    use crate::dem::Engine;
    use nalgebra::Vector3;

    /// A free particle keeps its velocity and spin; velocity Verlet moves it by `v t`
    /// (x, y wrapped), to rounding (`n` additions of `v dt`: relative `n eps`).
    #[test]
    fn a_free_particle_moves_at_constant_velocity() {
        let mut e = Engine::new(config(0.0, 0.0, 0.0)).unwrap();
        let (x0, v) = (Vector3::new(R, 2.0 * R, 20.0 * R), Vector3::new(0.3, -0.2, 0.1));
        e.add(x0, v, R).unwrap();
        e.set_spin(0, Vector3::new(1e3, 0.0, -2e3));
        let n = 1000;
        e.advance(n, None).unwrap();
        let t = n as f64 * e.config().dt;
        assert!((e.time() / t - 1.0).abs() < n as f64 * f64::EPSILON);
        assert_eq!(e.steps(), n);
        assert_eq!((e.velocity(0), e.spin(0)), (v, Vector3::new(1e3, 0.0, -2e3)));
        let w = e.config().width;
        let want = x0 + v * t;
        let d = crate::dem::min_image(e.position(0) - want, w);
        assert!(d.norm() < 1e-12 * want.norm(), "{d:?}");
        assert!((0.0..w).contains(&e.position(0).y));
    }

    /// Under gravity alone velocity Verlet is exact for the constant acceleration:
    /// `z = z0 + v0 t - g t^2 / 2`, `v = v0 - g t` (to the rounding of `n` steps).
    #[test]
    fn a_falling_particle_follows_the_parabola() {
        let g = 9.81e4;
        let mut e = Engine::new(config(0.0, 0.0, g)).unwrap();
        let (z0, v0) = (50.0 * R, 0.2);
        e.add(Vector3::new(R, R, z0), Vector3::new(0.0, 0.0, v0), R).unwrap();
        let n = 2000;
        for _ in 0..n / 2 {
            e.step().unwrap();
        }
        e.advance(n / 2, None).unwrap();
        let t = n as f64 * e.config().dt;
        let (z, v) = (e.position(0).z, e.velocity(0).z);
        assert!((z - (z0 + v0 * t - 0.5 * g * t * t)).abs() < 1e-12 * z0, "{z}");
        assert!((v - (v0 - g * t)).abs() < 1e-12 * v0.abs().max(g * t), "{v}");
        assert_eq!(e.load(0).0, Vector3::new(0.0, 0.0, -e.mass(0) * g));
    }

    /// `advance(k)` fuses the steps: the same bits as `k` calls of `step`.
    #[test]
    fn advance_is_repeated_step_bit_for_bit() {
        let run = |fused: bool| {
            let mut e = Engine::new(config(0.05, 0.3, 9.81e3)).unwrap();
            for k in 0..6 {
                let x = Vector3::new((1.0 + 1.98 * k as f64) * R, 2.0 * R, (1.0 - 0.002 * k as f64) * R);
                e.add(x, Vector3::new(0.01, -0.02, -0.05), R).unwrap();
            }
            if fused {
                e.advance(300, None).unwrap();
            } else {
                for _ in 0..300 {
                    e.step().unwrap();
                }
            }
            assert!(e.contact_count().0 > 0 && e.contact_count().1 > 0);
            (e.positions().to_vec(), e.velocities().to_vec(), e.spins().to_vec())
        };
        assert_eq!(run(true), run(false));
    }

    #[test]
    fn a_step_longer_than_half_the_skin_stops_the_run() {
        let mut e = Engine::new(config(0.0, 0.0, 0.0)).unwrap();
        e.add(Vector3::new(R, R, 20.0 * R), Vector3::new(0.0, 0.0, 0.16 * R / 1e-9), R).unwrap();
        let err = e.step().unwrap_err();
        assert!(matches!(err, crate::dem::DemError::StepTooLong { i: 0, .. }), "{err:?}");
    }

    #[test]
    fn a_frozen_particle_does_not_move() {
        let mut e = Engine::new(config(0.0, 0.0, 9.81)).unwrap();
        e.add(Vector3::new(R, R, 10.0 * R), Vector3::new(0.1, 0.0, 0.0), R).unwrap();
        e.freeze(0);
        let x = e.position(0);
        e.advance(50, None).unwrap();
        assert_eq!((e.position(0), e.velocity(0)), (x, Vector3::zeros()));
    }
}
