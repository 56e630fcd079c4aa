//! The particle engine of the deposition: spheres in a box periodic in x and y
//! above a flat wall at `z = 0`, full JKR contacts ([`crate::contact::full`]),
//! velocity-Verlet integration of translation and rotation, Verlet pair list from
//! linked cells. The contacts are evaluated in a fixed number of parts (rayon tasks,
//! or a spinning [`super::team::Team`]), each summing into its own force buffer; the
//! buffers are added in part order, so the result does not depend on the number of
//! threads.

use super::cells::{min_image, pair_candidates, wrap};
use super::team::Team;
use crate::contact::full::{evaluate, normal_energy};
use crate::contact::{
    BreakRule, ContactHistory, ContactLaw, ContactLoad, Kinematics, Pair, Particle, Partner, Resistance,
};
use crate::error::{Error, Result};
use nalgebra::Vector3;
use rayon::prelude::*;

/// Default number of parts the contacts are cut into for the parallel evaluation.
pub const PARTITIONS: usize = 2;

/// Resolved engine settings (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EngineConfig {
    /// Material of the particles (its radius is the reference radius `r`).
    pub particle: Particle,
    /// Particle-particle surface energy [J/m^2].
    pub surface_energy: f64,
    /// The bottom wall.
    pub wall: Partner,
    /// Particle-wall surface energy [J/m^2].
    pub wall_surface_energy: f64,
    /// Normal damping coefficient `alpha` \[-\].
    pub alpha: f64,
    /// Break rule.
    pub rule: BreakRule,
    /// Sliding, twisting, rolling resistances.
    pub resistance: Resistance,
    /// Resistances of the particle-wall contacts; `None`: `resistance`.
    pub wall_resistance: Option<Resistance>,
    /// Box width in x and y \[m\].
    pub width: f64,
    /// Time step \[s\].
    pub dt: f64,
    /// Gravity [m/s^2] along -z.
    pub gravity: f64,
    /// Verlet skin \[m\].
    pub skin: f64,
    /// Largest allowed overlap / smaller radius \[-\].
    pub max_overlap: f64,
    /// Upper bound of the contact range `|delta_break|` \[m\].
    pub range: f64,
}

/// One entry of the Verlet pair list (16 bytes: the every-step check of an inactive
/// entry touches only this; the history of the contact is kept in `Engine::hists`).
#[derive(Debug, Clone, Copy)]
struct Slot {
    i: u32,
    j: u32,
    /// Index into `Engine::pair_laws` (0: the monodisperse law).
    law: u32,
    active: bool,
}

/// The part of a contact's loads the particles receive.
#[derive(Debug, Clone, Copy, Default)]
struct PairLoad {
    force: Vector3<f64>,
    torque_i: Vector3<f64>,
    torque_j: Vector3<f64>,
}

impl From<ContactLoad> for PairLoad {
    fn from(l: ContactLoad) -> Self {
        Self { force: l.force, torque_i: l.torque_i, torque_j: l.torque_j }
    }
}

/// The wall contact of one particle (its activity is kept apart, in
/// `Engine::wall_active`: the every-step check of a particle off the wall reads one byte).
#[derive(Debug, Clone, Copy)]
struct WallSlot {
    /// Index into `Engine::wall_laws` (0: the monodisperse law).
    law: u32,
    hist: ContactHistory,
    /// Force and torque on the particle (meaningful while active).
    load: PairLoad,
}

/// Energy budget of the system \[J\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Energy {
    /// Translational kinetic energy.
    pub translational: f64,
    /// Rotational kinetic energy.
    pub rotational: f64,
    /// Gravitational potential energy `m g z`.
    pub gravity: f64,
    /// Elastic energy of the normal JKR springs, from snap-in (see `normal_energy`).
    pub normal_elastic: f64,
    /// Energy in the sliding, twisting and rolling springs at the current contact
    /// radius: `k_T |xi|^2 / 2 + (k_T a^2 / 2) phi^2 / 2 + k_R |zeta|^2 / (2 R)`.
    pub springs: f64,
}

impl Energy {
    /// The sum of all terms.
    pub fn total(&self) -> f64 {
        self.translational + self.rotational + self.gravity + self.normal_elastic + self.springs
    }
}

/// The particle system and its contacts.
pub struct Engine {
    cfg: EngineConfig,
    /// Positions \[m\] (x, y wrapped into `[0, width)`).
    pub x: Vec<Vector3<f64>>,
    /// Velocities \[m/s\].
    pub v: Vec<Vector3<f64>>,
    /// Angular velocities [rad/s].
    pub w: Vec<Vector3<f64>>,
    /// Radii \[m\].
    pub r: Vec<f64>,
    mass: Vec<f64>,
    inertia: Vec<f64>,
    f: Vec<Vector3<f64>>,
    t: Vec<Vector3<f64>>,
    disp: Vec<Vector3<f64>>,
    frozen: Vec<bool>,
    touched: Vec<bool>,
    slots: Vec<Slot>,
    /// Contact history per pair-list entry (meaningful where the entry is active).
    hists: Vec<ContactHistory>,
    /// One force buffer per part of the contact evaluation after the first.
    bufs: Vec<PartBuffer>,
    pair_laws: Vec<ContactLaw>,
    walls: Vec<WallSlot>,
    wall_active: Vec<bool>,
    /// Particle-wall laws (0: the monodisperse law; one more per other radius).
    wall_laws: Vec<ContactLaw>,
    mono_pp: ContactLaw,
    mono_pw: ContactLaw,
    need_rebuild: bool,
    partitions: usize,
    /// Simulated time \[s\].
    pub time: f64,
    /// Steps taken.
    pub steps: u64,
    /// Contacts broken so far (particle-particle and wall).
    pub breaks: u64,
    /// Pair-list rebuilds so far.
    pub rebuilds: u64,
}

impl Engine {
    /// An empty system.
    pub fn new(cfg: EngineConfig) -> Result<Self> {
        let r = cfg.particle.radius;
        let mono_pp = Self::law_pp(&cfg, r, r)?;
        let mono_pw = Self::law_pw(&cfg, r)?;
        Ok(Self {
            cfg,
            x: Vec::new(),
            v: Vec::new(),
            w: Vec::new(),
            r: Vec::new(),
            mass: Vec::new(),
            inertia: Vec::new(),
            f: Vec::new(),
            t: Vec::new(),
            disp: Vec::new(),
            frozen: Vec::new(),
            touched: Vec::new(),
            slots: Vec::new(),
            hists: Vec::new(),
            bufs: Vec::new(),
            pair_laws: vec![mono_pp],
            walls: Vec::new(),
            wall_active: Vec::new(),
            wall_laws: vec![mono_pw],
            mono_pp,
            mono_pw,
            need_rebuild: true,
            partitions: PARTITIONS,
            time: 0.0,
            steps: 0,
            breaks: 0,
            rebuilds: 0,
        })
    }

    /// The settings.
    pub fn config(&self) -> &EngineConfig {
        &self.cfg
    }

    fn particle(cfg: &EngineConfig, r: f64) -> Particle {
        Particle { radius: r, ..cfg.particle }
    }

    fn inertia_of(p: &Particle) -> f64 {
        0.4 * p.mass() * p.radius * p.radius
    }

    fn law_pp(cfg: &EngineConfig, ri: f64, rj: f64) -> Result<ContactLaw> {
        let (pi, pj) = (Self::particle(cfg, ri), Self::particle(cfg, rj));
        let pair = Pair::particles(&pi, &pj, cfg.surface_energy)?;
        let inertia = 1.0 / (1.0 / Self::inertia_of(&pi) + 1.0 / Self::inertia_of(&pj));
        Ok(ContactLaw::new(&pair, inertia, cfg.alpha, cfg.rule, &cfg.resistance))
    }

    fn law_pw(cfg: &EngineConfig, ri: f64) -> Result<ContactLaw> {
        let p = Self::particle(cfg, ri);
        let pair = Pair::new(&p, &cfg.wall, cfg.wall_surface_energy)?;
        let res = cfg.wall_resistance.unwrap_or(cfg.resistance);
        Ok(ContactLaw::new(&pair, Self::inertia_of(&p), cfg.alpha, cfg.rule, &res))
    }

    /// The particle-particle law of radii `ri`, `rj` \[m\].
    pub fn pair_law(&self, ri: f64, rj: f64) -> Result<ContactLaw> {
        let r0 = self.cfg.particle.radius;
        if ri == r0 && rj == r0 {
            Ok(self.mono_pp)
        } else {
            Self::law_pp(&self.cfg, ri, rj)
        }
    }

    /// The particle-wall law of radius `ri` \[m\].
    pub fn wall_law(&self, ri: f64) -> Result<ContactLaw> {
        if ri == self.cfg.particle.radius {
            Ok(self.mono_pw)
        } else {
            Self::law_pw(&self.cfg, ri)
        }
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether there are no particles.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Add a particle at `x` \[m\] with velocity `v` \[m/s\], radius `r` \[m\]; returns its index.
    pub fn add(&mut self, x: Vector3<f64>, v: Vector3<f64>, r: f64) -> Result<usize> {
        let p = Self::particle(&self.cfg, r);
        let law = if r == self.cfg.particle.radius {
            0
        } else {
            self.wall_laws.push(Self::law_pw(&self.cfg, r)?);
            (self.wall_laws.len() - 1) as u32
        };
        let mut x = x;
        x.x = wrap(x.x, self.cfg.width);
        x.y = wrap(x.y, self.cfg.width);
        self.x.push(x);
        self.v.push(v);
        self.w.push(Vector3::zeros());
        self.r.push(r);
        self.mass.push(p.mass());
        self.inertia.push(Self::inertia_of(&p));
        self.f.push(Vector3::new(0.0, 0.0, -p.mass() * self.cfg.gravity));
        self.t.push(Vector3::zeros());
        self.disp.push(Vector3::zeros());
        self.frozen.push(false);
        self.touched.push(false);
        self.walls.push(WallSlot { law, hist: ContactHistory::default(), load: PairLoad::default() });
        self.wall_active.push(false);
        self.need_rebuild = true;
        Ok(self.x.len() - 1)
    }

    /// Set the angular velocity of particle `i` [rad/s].
    pub fn set_spin(&mut self, i: usize, w: Vector3<f64>) {
        self.w[i] = w;
    }

    /// Mass of particle `i` \[kg\].
    pub fn mass(&self, i: usize) -> f64 {
        self.mass[i]
    }

    /// Whether particle `i` has ever touched another particle or the wall.
    pub fn touched(&self, i: usize) -> bool {
        self.touched[i]
    }

    /// Whether particle `i` is frozen.
    pub fn is_frozen(&self, i: usize) -> bool {
        self.frozen[i]
    }

    /// Freeze particle `i`: zero velocities, no further integration (still an obstacle).
    pub fn freeze(&mut self, i: usize) {
        self.frozen[i] = true;
        self.v[i] = Vector3::zeros();
        self.w[i] = Vector3::zeros();
    }

    /// Number of parts (at least 1, default 2) the contacts are cut into, one rayon task
    /// each: at most this many threads work on the forces. Results depend on it (the
    /// order of the force sums), never on the number of threads.
    pub fn set_partitions(&mut self, parts: usize) {
        self.partitions = parts.max(1);
    }

    /// Number of parts the contacts are cut into (see [`Engine::set_partitions`]).
    pub fn partitions(&self) -> usize {
        self.partitions
    }

    /// Force the pair list to be rebuilt before the next step.
    pub fn request_rebuild(&mut self) {
        self.need_rebuild = true;
    }

    /// Number of active particle-particle and particle-wall contacts.
    pub fn contact_count(&self) -> (usize, usize) {
        (self.slots.iter().filter(|s| s.active).count(), self.wall_active.iter().filter(|&&a| a).count())
    }

    /// Active particle-particle contacts as `(i, j, overlap \[m\])`.
    pub fn contacts(&self) -> Vec<(usize, usize, f64)> {
        self.slots
            .iter()
            .filter(|s| s.active)
            .map(|s| {
                let (i, j) = (s.i as usize, s.j as usize);
                let d = min_image(self.x[j] - self.x[i], self.cfg.width).norm();
                (i, j, self.r[i] + self.r[j] - d)
            })
            .collect()
    }

    /// Whether particle `i` touches the wall.
    pub fn wall_contact(&self, i: usize) -> bool {
        self.wall_active[i]
    }

    /// Per-particle numbers of particle-particle and of wall contacts.
    pub fn contact_numbers(&self) -> (Vec<u32>, Vec<u32>) {
        let mut pp = vec![0u32; self.len()];
        for s in self.slots.iter().filter(|s| s.active) {
            pp[s.i as usize] += 1;
            pp[s.j as usize] += 1;
        }
        let pw = self.wall_active.iter().map(|&a| a as u32).collect();
        (pp, pw)
    }

    /// The history of the contact `i`-`j` if it is active.
    pub fn history(&self, i: usize, j: usize) -> Option<ContactHistory> {
        let (a, b) = (i.min(j) as u32, i.max(j) as u32);
        self.slots
            .binary_search_by(|s| (s.i, s.j).cmp(&(a, b)))
            .ok()
            .filter(|&k| self.slots[k].active)
            .map(|k| self.hists[k])
    }

    /// Total force and torque on particle `i` from the last evaluation.
    pub fn load(&self, i: usize) -> (Vector3<f64>, Vector3<f64>) {
        (self.f[i], self.t[i])
    }

    /// Kinetic energy (translation + rotation) \[J\].
    pub fn kinetic_energy(&self) -> f64 {
        (0..self.len())
            .map(|i| 0.5 * (self.mass[i] * self.v[i].norm_squared() + self.inertia[i] * self.w[i].norm_squared()))
            .sum()
    }

    /// Translational kinetic energy \[J\].
    pub fn translational_energy(&self) -> f64 {
        (0..self.len()).map(|i| 0.5 * self.mass[i] * self.v[i].norm_squared()).sum()
    }

    /// The energy budget \[J\].
    pub fn energy(&self) -> Energy {
        let mut e = Energy { translational: 0.0, rotational: 0.0, gravity: 0.0, normal_elastic: 0.0, springs: 0.0 };
        for i in 0..self.len() {
            e.translational += 0.5 * self.mass[i] * self.v[i].norm_squared();
            e.rotational += 0.5 * self.inertia[i] * self.w[i].norm_squared();
            e.gravity += self.mass[i] * self.cfg.gravity * self.x[i].z;
            let ws = &self.walls[i];
            if self.wall_active[i] {
                let delta = self.r[i] - self.x[i].z;
                let law = &self.wall_laws[ws.law as usize];
                e.normal_elastic += normal_energy(law, delta).unwrap_or(0.0);
                e.springs += spring_energy(law, &ws.hist, delta);
            }
        }
        for (s, h) in self.slots.iter().zip(&self.hists).filter(|(s, _)| s.active) {
            let (i, j) = (s.i as usize, s.j as usize);
            let delta = self.r[i] + self.r[j] - min_image(self.x[j] - self.x[i], self.cfg.width).norm();
            let law = &self.pair_laws[s.law as usize];
            e.normal_elastic += normal_energy(law, delta).unwrap_or(0.0);
            e.springs += spring_energy(law, h, delta);
        }
        e
    }

    /// Rebuild the pair list now (it is otherwise rebuilt when a particle moved half the
    /// skin, or after insertions), carrying every contact history over.
    pub fn rebuild_neighbours(&mut self) -> Result<()> {
        self.rebuild()
    }

    fn rebuild(&mut self) -> Result<()> {
        let extra = self.cfg.range + self.cfg.skin;
        let cand = pair_candidates(&self.x, &self.r, self.cfg.width, extra);
        let old = std::mem::take(&mut self.slots);
        let old_hists = std::mem::take(&mut self.hists);
        let old_laws = std::mem::replace(&mut self.pair_laws, vec![self.mono_pp]);
        let r0 = self.cfg.particle.radius;
        let mut slots = Vec::with_capacity(cand.len());
        let mut hists = Vec::with_capacity(cand.len());
        let mut k = 0;
        for &(i, j) in &cand {
            while k < old.len() && (old[k].i, old[k].j) < (i, j) {
                if old[k].active {
                    return Err(self.lost(&old[k]));
                }
                k += 1;
            }
            if k < old.len() && (old[k].i, old[k].j) == (i, j) {
                let mut s = old[k];
                if s.law != 0 {
                    self.pair_laws.push(old_laws[s.law as usize]);
                    s.law = (self.pair_laws.len() - 1) as u32;
                }
                slots.push(s);
                hists.push(old_hists[k]);
                k += 1;
            } else {
                let (ri, rj) = (self.r[i as usize], self.r[j as usize]);
                let law = if ri == r0 && rj == r0 {
                    0
                } else {
                    self.pair_laws.push(Self::law_pp(&self.cfg, ri, rj)?);
                    (self.pair_laws.len() - 1) as u32
                };
                slots.push(Slot { i, j, law, active: false });
                hists.push(ContactHistory::default());
            }
        }
        if let Some(s) = old[k..].iter().find(|s| s.active) {
            return Err(self.lost(s));
        }
        self.slots = slots;
        self.hists = hists;
        for d in &mut self.disp {
            *d = Vector3::zeros();
        }
        self.need_rebuild = false;
        self.rebuilds += 1;
        Ok(())
    }

    fn lost(&self, s: &Slot) -> Error {
        Error::Simulation(format!(
            "the active contact {}-{} fell out of the neighbour list (skin {:.3e} m too small for the motion)",
            s.i, s.j, self.cfg.skin
        ))
    }

    /// Evaluate all contacts and sum forces and torques per particle.
    /// With `kick`, finish the step's second half kick in the same pass.
    ///
    /// The pair list and the wall slots are each cut into `partitions` equal parts; each part is evaluated by one task (rayon),
    /// scattering its loads into a force buffer of its own as it goes (gravity in the
    /// first). The buffers are then summed in part order. The arithmetic and its order
    /// depend on the partition count only, never on the number of threads.
    fn forces(&mut self, kick: bool, team: Option<&Team>) -> Result<()> {
        let n = self.len();
        let k = self.partitions.max(1);
        if self.bufs.len() != k - 1 {
            self.bufs = (1..k).map(|_| PartBuffer::default()).collect();
        }
        let (dt, width, g) = (self.cfg.dt, self.cfg.width, self.cfg.gravity);
        let (x, v, w, r, frozen, mass) = (&self.x, &self.v, &self.w, &self.r, &self.frozen, &self.mass);
        let laws = &self.pair_laws;
        // Cut everything at particle indices n p / k.
        let mut parts = Vec::with_capacity(k);
        let n_slots = self.slots.len();
        let (mut slots, mut hists, mut walls) = (&mut self.slots[..], &mut self.hists[..], &mut self.walls[..]);
        let mut wall_active = &mut self.wall_active[..];
        let mut wall_start = 0;
        // Part 0 sums straight into `f`, `t`, `touched`; parts 1.. into their buffers.
        let mut targets = vec![(&mut self.f[..], &mut self.t[..], &mut self.touched[..])];
        targets.extend(self.bufs.iter_mut().map(|b| {
            b.resize(n);
            (&mut b.f[..], &mut b.t[..], &mut b.touched[..])
        }));
        for (p, buf) in targets.into_iter().enumerate() {
            let end = if p + 1 == k { n } else { n * (p + 1) / k };
            let cut = if p + 1 == k { slots.len() } else { n_slots * (p + 1) / k - n_slots * p / k };
            let (s_now, s_rest) = std::mem::take(&mut slots).split_at_mut(cut);
            let (h_now, h_rest) = std::mem::take(&mut hists).split_at_mut(cut);
            let (w_now, w_rest) = std::mem::take(&mut walls).split_at_mut(end - wall_start);
            let (a_now, a_rest) = std::mem::take(&mut wall_active).split_at_mut(end - wall_start);
            wall_active = a_rest;
            let (f, t, touched) = buf;
            parts.push(Part {
                slots: s_now,
                hists: h_now,
                walls: w_now,
                wall_active: a_now,
                wall_start,
                first: p == 0,
                f,
                t,
                touched,
            });
            (slots, hists, walls) = (s_rest, h_rest, w_rest);
            wall_start = end;
        }
        let ctx = PartContext { laws, wall_laws: &self.wall_laws, x, v, w, r, frozen, mass, g, width, dt };
        let (breaks, max_ov) = match team {
            Some(team) => {
                team.map(parts, |p| ctx.run(p)).into_iter().fold((0u64, 0.0f64), |a, b| (a.0 + b.0, a.1.max(b.1)))
            }
            None => parts.into_par_iter().map(|p| ctx.run(p)).reduce(|| (0, 0.0), |a, b| (a.0 + b.0, a.1.max(b.1))),
        };
        self.breaks += breaks;
        if max_ov.is_nan() || max_ov > self.cfg.max_overlap {
            return Err(Error::Simulation(format!(
                "overlap {:.4} of the radius exceeds the limit max_overlap = {} at t = {:.6e} s (step {}): reduce run.time_step_factor or check the material",
                max_ov, self.cfg.max_overlap, self.time, self.steps
            )));
        }
        // Sum the part buffers (in part order) and kick, per particle.
        let (bufs, frozen, mass, inertia) = (&self.bufs, &self.frozen, &self.mass, &self.inertia);
        let finish = |p0: usize,
                      f: &mut [Vector3<f64>],
                      t: &mut [Vector3<f64>],
                      touched: &mut [bool],
                      v: &mut [Vector3<f64>],
                      w: &mut [Vector3<f64>]| {
            let mut bad = false;
            for q in 0..f.len() {
                let p = p0 + q;
                for b in bufs {
                    f[q] += b.f[p];
                    t[q] += b.t[p];
                    touched[q] |= b.touched[p];
                }
                if kick && !frozen[p] {
                    v[q] += f[q] * (0.5 * dt / mass[p]);
                    w[q] += t[q] * (0.5 * dt / inertia[p]);
                }
                bad |= !(f[q].iter().all(|c| c.is_finite()) && t[q].iter().all(|c| c.is_finite()));
            }
            bad
        };
        let bad = match team {
            Some(team) if n > 0 => {
                let c = n.div_ceil(team.size());
                let items: Vec<_> = self
                    .f
                    .chunks_mut(c)
                    .zip(self.t.chunks_mut(c))
                    .zip(self.touched.chunks_mut(c))
                    .zip(self.v.chunks_mut(c))
                    .zip(self.w.chunks_mut(c))
                    .enumerate()
                    .map(|(k, ((((f, t), touched), v), w))| (k * c, f, t, touched, v, w))
                    .collect();
                team.map(items, |(p0, f, t, touched, v, w)| finish(p0, f, t, touched, v, w)).into_iter().any(|b| b)
            }
            _ => finish(0, &mut self.f, &mut self.t, &mut self.touched, &mut self.v, &mut self.w),
        };
        if bad {
            return Err(Error::Simulation(format!(
                "non-finite force or torque at t = {:.6e} s (step {})",
                self.time, self.steps
            )));
        }
        Ok(())
    }

    /// Advance one velocity-Verlet step of `dt`: half kick, drift, forces, half kick
    /// (translation and rotation alike; the forces see the half-step velocities).
    ///
    /// Stops with `Error::Simulation` on non-finite values, an overlap beyond
    /// `max_overlap` of the radius, or a particle moving more than half the skin in
    /// one step (contacts could be missed).
    ///
    /// The contact parts run as rayon tasks; see [`Engine::step_in`] for a team.
    pub fn step(&mut self) -> Result<()> {
        self.step_with(None)
    }

    /// [`Engine::step`] with the contact parts spread over a spinning [`Team`]
    /// (same results, bit for bit: they depend on the partition count only).
    pub fn step_in(&mut self, team: &Team) -> Result<()> {
        self.step_with(Some(team))
    }

    fn step_with(&mut self, team: Option<&Team>) -> Result<()> {
        if self.need_rebuild {
            self.rebuild()?;
            self.forces(false, team)?;
        }
        let dt = self.cfg.dt;
        let width = self.cfg.width;
        let half_skin = 0.5 * self.cfg.skin;
        let (mass, inertia, frozen, f, t) = (&self.mass, &self.inertia, &self.frozen, &self.f, &self.t);
        let drift =
            |i: usize, x: &mut Vector3<f64>, v: &mut Vector3<f64>, w: &mut Vector3<f64>, disp: &mut Vector3<f64>| {
                if frozen[i] {
                    return 0.0;
                }
                *v += f[i] * (0.5 * dt / mass[i]);
                *w += t[i] * (0.5 * dt / inertia[i]);
                let dx = *v * dt;
                *x += dx;
                x.x = wrap(x.x, width);
                x.y = wrap(x.y, width);
                *disp += dx;
                let step2 = dx.norm_squared();
                if step2.is_nan() || step2 > half_skin * half_skin {
                    return f64::INFINITY;
                }
                disp.norm_squared()
            };
        let drift_range = |i0: usize,
                           x: &mut [Vector3<f64>],
                           v: &mut [Vector3<f64>],
                           w: &mut [Vector3<f64>],
                           disp: &mut [Vector3<f64>]| {
            let mut m = 0.0f64;
            for q in 0..x.len() {
                m = m.max(drift(i0 + q, &mut x[q], &mut v[q], &mut w[q], &mut disp[q]));
            }
            m
        };
        let n = self.x.len();
        let max_disp2 = match team {
            Some(team) if n > 0 => {
                let c = n.div_ceil(team.size());
                let items: Vec<_> = self
                    .x
                    .chunks_mut(c)
                    .zip(self.v.chunks_mut(c))
                    .zip(self.w.chunks_mut(c))
                    .zip(self.disp.chunks_mut(c))
                    .enumerate()
                    .map(|(k, (((x, v), w), disp))| (k * c, x, v, w, disp))
                    .collect();
                team.map(items, |(i0, x, v, w, disp)| drift_range(i0, x, v, w, disp)).into_iter().fold(0.0, f64::max)
            }
            _ => drift_range(0, &mut self.x, &mut self.v, &mut self.w, &mut self.disp),
        };
        if max_disp2 == f64::INFINITY {
            let i = (0..self.len())
                .find(|&i| {
                    let s = (self.v[i] * dt).norm();
                    s.is_nan() || s > half_skin
                })
                .unwrap_or(0);
            return Err(Error::Simulation(format!(
                "particle {i} moved {:.3e} m in one step, more than half the skin ({:.3e} m): contacts could be missed (t = {:.6e} s, step {}); reduce run.time_step_factor or raise run.skin",
                (self.v[i] * dt).norm(),
                half_skin,
                self.time,
                self.steps
            )));
        }
        if max_disp2 > half_skin * half_skin {
            self.rebuild()?;
        }
        self.forces(true, team)?;
        self.time += dt;
        self.steps += 1;
        Ok(())
    }
}

/// Advance one pair-list entry by `dt` \[s\]: activate it on touching, evaluate
/// the contact, break it below the break overlap. Returns its load (zero for a pair of
/// two frozen particles), 1 if it broke, and its overlap / smaller radius.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn pair_step(
    laws: &[ContactLaw],
    s: &mut Slot,
    h: &mut ContactHistory,
    x: &[Vector3<f64>],
    v: &[Vector3<f64>],
    w: &[Vector3<f64>],
    r: &[f64],
    frozen: &[bool],
    width: f64,
    dt: f64,
) -> (PairLoad, u64, f64) {
    let (i, j) = (s.i as usize, s.j as usize);
    if frozen[i] && frozen[j] {
        return (PairLoad::default(), 0, 0.0);
    }
    let d = min_image(x[j] - x[i], width);
    let d2 = d.norm_squared();
    let rs = r[i] + r[j];
    if !s.active {
        if d2 <= rs * rs {
            s.active = true;
            *h = ContactHistory::default();
        } else {
            return (PairLoad::default(), 0, 0.0);
        }
    }
    let dist = d2.sqrt();
    let delta = rs - dist;
    let k = Kinematics {
        n: d * (1.0 / dist),
        delta,
        dv: v[i] - v[j],
        w_i: w[i],
        w_j: w[j],
        lever_i: r[i] - 0.5 * delta,
        lever_j: r[j] - 0.5 * delta,
    };
    match evaluate(&laws[s.law as usize], h, &k, dt) {
        Some(l) => (l.into(), 0, delta / r[i].min(r[j])),
        None => {
            s.active = false;
            *h = ContactHistory::default();
            (PairLoad::default(), 1, 0.0)
        }
    }
}

/// Advance the wall contact of one particle (at `x`, velocity `v`, spin `w`, radius
/// `r`) by `dt` \[s\]; its load is left in the slot. Returns (1 if it broke, overlap / radius).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn wall_step(
    laws: &[ContactLaw],
    s: &mut WallSlot,
    active: &mut bool,
    x: Vector3<f64>,
    v: Vector3<f64>,
    w: Vector3<f64>,
    r: f64,
    frozen: bool,
    dt: f64,
) -> (u64, f64) {
    if frozen {
        s.load = PairLoad::default();
        return (0, 0.0);
    }
    let delta = r - x.z;
    if !*active {
        if delta >= 0.0 {
            *active = true;
            s.hist = ContactHistory::default();
        } else {
            return (0, 0.0);
        }
    }
    let k =
        Kinematics { n: -Vector3::z(), delta, dv: v, w_i: w, w_j: Vector3::zeros(), lever_i: r - delta, lever_j: 0.0 };
    match evaluate(&laws[s.law as usize], &mut s.hist, &k, dt) {
        Some(l) => {
            s.load = l.into();
            (0, delta / r)
        }
        None => {
            *active = false;
            s.hist = ContactHistory::default();
            s.load = PairLoad::default();
            (1, 0.0)
        }
    }
}

/// One part of the contact evaluation: a range of the pair list and of the wall
/// slots, and the buffers its loads are summed into.
struct Part<'a> {
    slots: &'a mut [Slot],
    hists: &'a mut [ContactHistory],
    walls: &'a mut [WallSlot],
    wall_active: &'a mut [bool],
    /// Particle index of `walls[0]`.
    wall_start: usize,
    /// Whether the buffers start with gravity (part 0) or zero.
    first: bool,
    f: &'a mut [Vector3<f64>],
    t: &'a mut [Vector3<f64>],
    touched: &'a mut [bool],
}

/// What every part reads.
struct PartContext<'a> {
    laws: &'a [ContactLaw],
    wall_laws: &'a [ContactLaw],
    x: &'a [Vector3<f64>],
    v: &'a [Vector3<f64>],
    w: &'a [Vector3<f64>],
    r: &'a [f64],
    frozen: &'a [bool],
    mass: &'a [f64],
    g: f64,
    width: f64,
    dt: f64,
}

impl PartContext<'_> {
    /// Evaluate one part; returns (contacts broken, largest overlap ratio).
    fn run(&self, part: Part) -> (u64, f64) {
        let Part { slots, hists, walls, wall_active, wall_start: w0, first, f: bf, t: bt, touched: btouched } = part;
        let PartContext { laws, wall_laws, x, v, w, r, frozen, mass, g, width, dt } = *self;
        if first {
            bf.iter_mut().zip(mass).for_each(|(f, m)| *f = Vector3::new(0.0, 0.0, -m * g));
        } else {
            bf.fill(Vector3::zeros());
            btouched.fill(false);
        }
        bt.fill(Vector3::zeros());
        let (mut breaks, mut max_ov) = (0u64, 0.0f64);
        for (s, h) in slots.iter_mut().zip(hists.iter_mut()) {
            let (load, b, ov) = pair_step(laws, s, h, x, v, w, r, frozen, width, dt);
            breaks += b;
            max_ov = max_ov.max(ov);
            if s.active {
                let (i, j) = (s.i as usize, s.j as usize);
                btouched[i] = true;
                btouched[j] = true;
                bf[i] += load.force;
                bt[i] += load.torque_i;
                bf[j] -= load.force;
                bt[j] += load.torque_j;
            }
        }
        for (q, (ws, active)) in walls.iter_mut().zip(wall_active.iter_mut()).enumerate() {
            let i = w0 + q;
            if !*active && x[i].z > r[i] {
                continue; // off the wall: nothing to do (the common case)
            }
            let (b, ov) = wall_step(wall_laws, ws, active, x[i], v[i], w[i], r[i], frozen[i], dt);
            breaks += b;
            max_ov = max_ov.max(ov);
            if *active {
                btouched[i] = true;
                bf[i] += ws.load.force;
                bt[i] += ws.load.torque_i;
            }
        }
        (breaks, max_ov)
    }
}

/// The force, torque and touched flags one part of the evaluation sums into.
#[derive(Debug, Default)]
struct PartBuffer {
    f: Vec<Vector3<f64>>,
    t: Vec<Vector3<f64>>,
    touched: Vec<bool>,
}

impl PartBuffer {
    fn resize(&mut self, n: usize) {
        self.f.resize(n, Vector3::zeros());
        self.t.resize(n, Vector3::zeros());
        self.touched.resize(n, false);
    }
}

/// Spring energy of one contact \[J\] (see [`Energy::springs`]).
fn spring_energy(law: &ContactLaw, h: &ContactHistory, delta: f64) -> f64 {
    match law.normal.attached(delta) {
        None => 0.0,
        Some(c) => {
            let kt = law.tangential_stiffness(c.a);
            0.5 * kt * h.slide.norm_squared()
                + 0.25 * kt * c.a * c.a * h.twist * h.twist
                + 0.5 * law.rolling_stiffness(c.ah) * h.roll.norm_squared() / law.radius
        }
    }
}
