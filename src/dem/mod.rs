//! The particle engine of the deposition: spheres in a box periodic in x and y
//! above a flat wall at `z = 0`, full JKR contacts ([`crate::contact::full`]),
//! velocity-Verlet integration of translation and rotation, Verlet pair list from
//! linked cells. The particles are cut into a fixed number of index ranges, the parts
//! (rayon tasks, or the threads of a spinning [`team::Team`]); each part
//! evaluates the contacts of the particles it owns, four at a time
//! ([`crate::contact::batch`]), and sums their loads into its own particles' forces,
//! leaving a short list for the particles of later parts, added afterwards in part
//! order: the result does not depend on the number of threads.

pub mod cells;
pub mod team;

use crate::contact::batch::{evaluate_batch, LawLanes, PairBatch, Switches, LANES};
use crate::contact::full::{evaluate, normal_energy};
use crate::contact::{
    BreakRule, ContactHistory, ContactLaw, ContactLoad, Kinematics, Pair, Particle, Partner, Resistance,
};
use crate::error::{Error, Result};
use cells::{min_image, pair_candidates, wrap};
use nalgebra::Vector3;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use team::Team;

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

/// The loads of a wall contact on its particle.
#[derive(Debug, Clone, Copy, Default)]
struct PairLoad {
    force: Vector3<f64>,
    torque_i: Vector3<f64>,
}

impl From<ContactLoad> for PairLoad {
    fn from(l: ContactLoad) -> Self {
        Self { force: l.force, torque_i: l.torque_i }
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
    /// Half-kick factors `(dt/2) / m` \[s/kg\] and `(dt/2) / I` \[s/(kg m^2)\].
    kick: Vec<(f64, f64)>,
    f: Vec<Vector3<f64>>,
    t: Vec<Vector3<f64>>,
    disp: Vec<Vector3<f64>>,
    frozen: Vec<bool>,
    /// Whether a particle ever touched: set by any part (monotone, so the result does
    /// not depend on the order of the parts).
    touched: Vec<AtomicBool>,
    slots: Vec<Slot>,
    /// Contact history per pair-list entry (meaningful where the entry is active).
    hists: Vec<ContactHistory>,
    /// Per part: the loads it left for particles it does not own (see `forces`).
    overflow: Vec<Vec<Overflow>>,
    pair_laws: Vec<ContactLaw>,
    walls: Vec<WallSlot>,
    wall_active: Vec<bool>,
    /// Particle-wall laws (0: the monodisperse law; one more per other radius).
    wall_laws: Vec<ContactLaw>,
    mono_pp: ContactLaw,
    mono_pw: ContactLaw,
    need_rebuild: bool,
    partitions: usize,
    batched: bool,
    /// Particle index ranges of the parts: part `p` owns particles `cuts[p]..cuts[p+1]`,
    /// their wall contacts and the pair-list entries whose first particle it owns.
    cuts: Vec<usize>,
    /// Pair-list ranges of the parts (`slot_cuts[p]..slot_cuts[p+1]`).
    slot_cuts: Vec<usize>,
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
            kick: Vec::new(),
            f: Vec::new(),
            t: Vec::new(),
            disp: Vec::new(),
            frozen: Vec::new(),
            touched: Vec::new(),
            slots: Vec::new(),
            hists: Vec::new(),
            overflow: Vec::new(),
            pair_laws: vec![mono_pp],
            walls: Vec::new(),
            wall_active: Vec::new(),
            wall_laws: vec![mono_pw],
            mono_pp,
            mono_pw,
            need_rebuild: true,
            partitions: PARTITIONS,
            batched: true,
            cuts: Vec::new(),
            slot_cuts: Vec::new(),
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
        self.kick.push((0.5 * self.cfg.dt / p.mass(), 0.5 * self.cfg.dt / Self::inertia_of(&p)));
        self.f.push(Vector3::new(0.0, 0.0, -p.mass() * self.cfg.gravity));
        self.t.push(Vector3::zeros());
        self.disp.push(Vector3::zeros());
        self.frozen.push(false);
        self.touched.push(AtomicBool::new(false));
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
        self.touched[i].load(Ordering::Relaxed)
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
        self.plan_parts();
    }

    /// Cut the particles into `partitions` index ranges of about equal work (a cost
    /// per particle, per pair-list entry it owns and per active contact it owns), and
    /// the pair list at the same particles. Called at every rebuild: the cuts depend on
    /// the state only, never on the number of threads.
    fn plan_parts(&mut self) {
        const PER_PARTICLE: u64 = 3;
        const PER_SLOT: u64 = 1;
        const PER_CONTACT: u64 = 10;
        let (n, k) = (self.len(), self.partitions);
        let mut cost: Vec<u64> = self.wall_active.iter().map(|&a| PER_PARTICLE + PER_CONTACT * a as u64).collect();
        for s in &self.slots {
            cost[s.i as usize] += PER_SLOT + PER_CONTACT * s.active as u64;
        }
        let total: u64 = cost.iter().sum();
        self.cuts.clear();
        self.cuts.push(0);
        let mut acc = 0u64;
        for (i, c) in cost.iter().enumerate() {
            // Cut before particle i once the parts so far hold their share.
            while self.cuts.len() < k && acc * k as u64 >= total * self.cuts.len() as u64 && acc > 0 {
                self.cuts.push(i);
            }
            acc += c;
        }
        while self.cuts.len() < k + 1 {
            self.cuts.push(n);
        }
        self.cuts[k] = n;
        self.slot_cuts = self.cuts.iter().map(|&c| self.slots.partition_point(|s| (s.i as usize) < c)).collect();
    }

    /// Evaluate the particle-particle contacts four at a time (`true`, the default) or one
    /// at a time with the scalar [`evaluate`]: the same bits either way (the switch is
    /// there to test and time that).
    pub fn set_batched(&mut self, batched: bool) {
        self.batched = batched;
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

    /// Number of entries in the pair list (active contacts and candidate pairs).
    pub fn pair_list_len(&self) -> usize {
        self.slots.len()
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
        self.plan_parts();
        Ok(())
    }

    fn lost(&self, s: &Slot) -> Error {
        Error::Simulation(format!(
            "the active contact {}-{} fell out of the neighbour list (skin {:.3e} m too small for the motion)",
            s.i, s.j, self.cfg.skin
        ))
    }

    /// Evaluate all contacts and sum forces and torques per particle.
    /// With `init`, first set every force to gravity and every torque to zero (else the
    /// drift did it, per part); with `kick`, finish the step's second half kick in the
    /// same pass; with `fuse` also the next step's drift (returns its largest squared
    /// displacement since the last rebuild, else 0).
    ///
    /// The particles are cut into `partitions` index ranges (see `plan_parts`); part `p`
    /// evaluates the pair-list entries whose first particle it owns and its particles'
    /// wall contacts, and sums the loads into the forces of the particles it owns. The
    /// load on a second particle owned by a later part goes into the part's overflow
    /// list; the lists are added, in part order and each in pair-list order, in the
    /// final pass. The arithmetic and its order depend on the state and the partition
    /// count only, never on the number of threads; with a team of as many threads as
    /// parts, each thread works on the particles it owns in every pass.
    fn forces(&mut self, kick: bool, init: bool, fuse: bool, team: Option<&Team>) -> Result<f64> {
        let n = self.len();
        let k = self.partitions.max(1);
        if self.cuts.len() != k + 1 || self.cuts[k] != n {
            self.plan_parts();
        }
        let (dt, width, g) = (self.cfg.dt, self.cfg.width, self.cfg.gravity);
        if init {
            for ((f, t), m) in self.f.iter_mut().zip(&mut self.t).zip(&self.mass) {
                *f = Vector3::new(0.0, 0.0, -m * g);
                *t = Vector3::zeros();
            }
        }
        self.overflow.resize_with(k, Vec::new);
        let cuts = &self.cuts;
        let (x, v, w, r, frozen) = (&self.x, &self.v, &self.w, &self.r, &self.frozen);
        let mut parts = Vec::with_capacity(k);
        let (mut slots, mut hists) = (&mut self.slots[..], &mut self.hists[..]);
        let (mut walls, mut wall_active) = (&mut self.walls[..], &mut self.wall_active[..]);
        let targets = chunks_at(cuts, (&mut self.f[..], &mut self.t[..], &mut [][..], &mut [][..]));
        for (((p, (start, (f, t, _, _))), overflow), s_end) in
            targets.into_iter().enumerate().zip(self.overflow.iter_mut()).zip(&self.slot_cuts[1..])
        {
            let cut = s_end - self.slot_cuts[p];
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
            laws: &self.pair_laws,
            wall_laws: &self.wall_laws,
            x,
            v,
            w,
            r,
            frozen,
            touched: &self.touched,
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
            return Err(Error::Simulation(format!(
                "overlap {:.4} of the radius exceeds the limit max_overlap = {} at t = {:.6e} s (step {}): reduce run.time_step_factor or check the material",
                max_ov, self.cfg.max_overlap, self.time, self.steps
            )));
        }
        // Add the loads the parts left for particles beyond their own (in part order,
        // each part's in the order of its pair list), then kick, per particle.
        // With `fuse`, go on with the next step's drift of the particle.
        let (overflow, frozen, kicks) = (&self.overflow, &self.frozen, &self.kick);
        let drift = Drift::new(&self.mass, &self.kick, &self.frozen, &self.cfg);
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
            if fuse {
                // A loop of its own: measured faster than one loop doing both.
                for q in 0..f.len() {
                    let d = drift.one(p0 + q, (&mut x[q], &mut v[q], &mut w[q]), &mut disp[q], &mut f[q], &mut t[q]);
                    max_disp2 = max_disp2.max(d);
                }
            }
            (bad, max_disp2)
        };
        let fold = |a: (bool, f64), b: (bool, f64)| (a.0 | b.0, a.1.max(b.1));
        let (bad, max_disp2) = match team {
            Some(team) if n > 0 => {
                let a = chunks_at(cuts, (&mut self.f[..], &mut self.t[..], &mut self.v[..], &mut self.w[..]));
                let b = chunks_at(cuts, (&mut self.x[..], &mut self.disp[..], &mut [][..], &mut [][..]));
                let items: Vec<_> = a.into_iter().zip(b).collect();
                team.map(items, |((p0, (f, t, v, w)), (_, (x, disp, _, _)))| finish(p0, (f, t, v), (w, x, disp)))
                    .into_iter()
                    .fold((false, 0.0), fold)
            }
            _ => finish(0, (&mut self.f, &mut self.t, &mut self.v), (&mut self.w, &mut self.x, &mut self.disp)),
        };
        if bad {
            return Err(Error::Simulation(format!(
                "non-finite force or torque at t = {:.6e} s (step {})",
                self.time, self.steps
            )));
        }
        Ok(max_disp2)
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
        self.step_with(1, None)
    }

    /// [`Engine::step`] with the contact parts spread over a spinning [`Team`]
    /// (same results, bit for bit: they depend on the partition count only).
    pub fn step_in(&mut self, team: &Team) -> Result<()> {
        self.step_with(1, Some(team))
    }

    /// [`Engine::step`] `count` times (rayon tasks, or the team): the same arithmetic, with
    /// the end of each step (second half kick) and the start of the next (first half
    /// kick, drift) done in one pass over the particles. Nothing may change the system
    /// between these steps, so this is for callers with nothing to do in between (a
    /// deposition advances to its next injection or check this way). On an error the
    /// state is that of the failing step, possibly with the next drift applied.
    pub fn advance(&mut self, count: u64, team: Option<&Team>) -> Result<()> {
        self.step_with(count, team)
    }

    fn step_with(&mut self, count: u64, team: Option<&Team>) -> Result<()> {
        if count == 0 {
            return Ok(());
        }
        if self.need_rebuild {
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
        let n = self.x.len();
        let ctx = Drift::new(&self.mass, &self.kick, &self.frozen, &self.cfg);
        let range = |i0: usize, (x, v, w): Slices3, (disp, f, t): Slices3| {
            let mut m = 0.0f64;
            for q in 0..x.len() {
                m = m.max(ctx.one(i0 + q, (&mut x[q], &mut v[q], &mut w[q]), &mut disp[q], &mut f[q], &mut t[q]));
            }
            m
        };
        match team {
            Some(team) if n > 0 => {
                let a = chunks_at(&self.cuts, (&mut self.x[..], &mut self.v[..], &mut self.w[..], &mut self.disp[..]));
                let b = chunks_at(&self.cuts, (&mut self.f[..], &mut self.t[..], &mut [][..], &mut [][..]));
                let items: Vec<_> = a.into_iter().zip(b).collect();
                team.map(items, |((i0, (x, v, w, disp)), (_, (f, t, _, _)))| range(i0, (x, v, w), (disp, f, t)))
                    .into_iter()
                    .fold(0.0, f64::max)
            }
            _ => range(0, (&mut self.x, &mut self.v, &mut self.w), (&mut self.disp, &mut self.f, &mut self.t)),
        }
    }

    /// After a drift: stop on a step longer than half the skin, rebuild the pair list
    /// once a particle moved half the skin since the last rebuild.
    fn check_drift(&mut self, max_disp2: f64) -> Result<()> {
        let dt = self.cfg.dt;
        let half_skin = 0.5 * self.cfg.skin;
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
        Ok(())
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

/// The kinematics of the contact `i`-`j` at separation `d = x_j - x_i` (minimum
/// image), `d2 = |d|^2`, `rs = r_i + r_j` (the arithmetic [`PairBatch`] repeats).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn pair_kinematics(
    d: Vector3<f64>,
    d2: f64,
    rs: f64,
    i: usize,
    j: usize,
    v: &[Vector3<f64>],
    w: &[Vector3<f64>],
    r: &[f64],
) -> Kinematics {
    let dist = d2.sqrt();
    let delta = rs - dist;
    Kinematics {
        n: d * (1.0 / dist),
        delta,
        dv: v[i] - v[j],
        w_i: w[i],
        w_j: w[j],
        lever_i: r[i] - 0.5 * delta,
        lever_j: r[j] - 0.5 * delta,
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

/// Four slices cut at the particle indices `cuts` (empty slices stay empty), each
/// piece with the index of its first particle.
type Chunk<'a> = (&'a mut [Vector3<f64>], &'a mut [Vector3<f64>], &'a mut [Vector3<f64>], &'a mut [Vector3<f64>]);

/// Three per-particle slices (of one part).
type Slices3<'a> = (&'a mut [Vector3<f64>], &'a mut [Vector3<f64>], &'a mut [Vector3<f64>]);

fn chunks_at<'a>(cuts: &[usize], mut rest: Chunk<'a>) -> Vec<(usize, Chunk<'a>)> {
    fn take<'b>(s: &mut &'b mut [Vector3<f64>], len: usize) -> &'b mut [Vector3<f64>] {
        let len = len.min(s.len());
        let (a, b) = std::mem::take(s).split_at_mut(len);
        *s = b;
        a
    }
    cuts.windows(2)
        .map(|c| {
            let len = c[1] - c[0];
            (c[0], (take(&mut rest.0, len), take(&mut rest.1, len), take(&mut rest.2, len), take(&mut rest.3, len)))
        })
        .collect()
}

/// One part of the contact evaluation: a range of the pair list and of the wall
/// slots, and where its loads are summed.
struct Part<'a> {
    slots: &'a mut [Slot],
    hists: &'a mut [ContactHistory],
    walls: &'a mut [WallSlot],
    wall_active: &'a mut [bool],
    /// Index of the first particle the part owns (of `walls[0]`, `f[0]`, `t[0]`).
    start: usize,
    /// Forces and torques of the particles the part owns.
    f: &'a mut [Vector3<f64>],
    t: &'a mut [Vector3<f64>],
    /// Loads for particles beyond the part's own, in pair-list order.
    overflow: &'a mut Vec<Overflow>,
}

/// A load a part leaves for a particle it does not own (the second particle of one of
/// its contacts), added after all parts are done.
#[derive(Debug, Clone, Copy)]
struct Overflow {
    j: u32,
    force: Vector3<f64>,
    torque: Vector3<f64>,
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
    touched: &'a [AtomicBool],
    width: f64,
    dt: f64,
    /// Whether particle-particle contacts go through [`evaluate_batch`].
    batched: bool,
    /// The monodisperse particle-particle law in every lane.
    mono: LawLanes,
}

/// Mark particle `i` as touched (a store only the first time).
#[inline(always)]
fn touch(touched: &[AtomicBool], i: usize) {
    if !touched[i].load(Ordering::Relaxed) {
        touched[i].store(true, Ordering::Relaxed);
    }
}

impl PartContext<'_> {
    /// Evaluate one part; returns (contacts broken, largest overlap ratio).
    ///
    /// Pair-list entries are walked in order; an entry that is (or becomes) an active
    /// contact is evaluated at once (scalar path) or queued into a batch of [`LANES`]
    /// (batched path), whose loads are summed in entry order when it is full: the sums
    /// and their order are the same on both paths.
    fn run(&self, part: Part) -> (u64, f64) {
        let Part { slots, hists, walls, wall_active, start: w0, f: bf, t: bt, overflow } = part;
        let PartContext { wall_laws, x, v, w, r, frozen, touched, width, dt, batched, .. } = *self;
        let o = w0;
        let mut acc = Sums { bf, bt, o, overflow, breaks: 0, max_ov: 0.0 };
        let mut batch = PairBatch::default();
        let mut queued = [0usize; LANES];
        let mut nq = 0;
        for k in 0..slots.len() {
            let s = &mut slots[k];
            let (i, j) = (s.i as usize, s.j as usize);
            if frozen[i] && frozen[j] {
                if s.active {
                    touch(touched, i);
                    touch(touched, j);
                }
                continue;
            }
            let d = min_image(x[j] - x[i], width);
            let d2 = d.norm_squared();
            let rs = r[i] + r[j];
            if !s.active {
                if d2 <= rs * rs {
                    s.active = true;
                    hists[k] = ContactHistory::default();
                } else {
                    continue;
                }
            }
            if !batched {
                let kin = pair_kinematics(d, d2, rs, i, j, v, w, r);
                self.scalar(s, &mut hists[k], &kin, &mut acc);
                continue;
            }
            batch.d.set(nq, &d);
            batch.d2.0[nq] = d2;
            batch.ri.0[nq] = r[i];
            batch.rj.0[nq] = r[j];
            batch.dv.set(nq, &(v[i] - v[j]));
            batch.wi.set(nq, &w[i]);
            batch.wj.set(nq, &w[j]);
            batch.set_history(nq, &hists[k]);
            queued[nq] = k;
            nq += 1;
            if nq == LANES {
                self.flush(&mut batch, &queued, slots, hists, &mut acc);
                nq = 0;
            }
        }
        if nq > 0 {
            for l in nq..LANES {
                batch.copy_lane(0, l);
            }
            self.flush(&mut batch, &queued[..nq], slots, hists, &mut acc);
        }
        let Sums { bf, bt, mut breaks, mut max_ov, .. } = acc;
        for (q, (ws, active)) in walls.iter_mut().zip(wall_active.iter_mut()).enumerate() {
            let i = w0 + q;
            if !*active && x[i].z > r[i] {
                continue; // off the wall: nothing to do (the common case)
            }
            let (b, ov) = wall_step(wall_laws, ws, active, x[i], v[i], w[i], r[i], frozen[i], dt);
            breaks += b;
            max_ov = max_ov.max(ov);
            if *active {
                touch(touched, i);
                bf[i - o] += ws.load.force;
                bt[i - o] += ws.load.torque_i;
            }
        }
        (breaks, max_ov)
    }

    /// Evaluate one active contact with the scalar [`evaluate`] and sum its loads
    /// (or break it).
    #[inline(always)]
    fn scalar(&self, s: &mut Slot, h: &mut ContactHistory, kin: &Kinematics, acc: &mut Sums) {
        let (i, j) = (s.i as usize, s.j as usize);
        match evaluate(&self.laws[s.law as usize], h, kin, self.dt) {
            Some(l) => {
                acc.max_ov = acc.max_ov.max(kin.delta / self.r[i].min(self.r[j]));
                acc.add(self.touched, i, j, &l.force, &l.torque_i, &l.torque_j);
            }
            None => {
                s.active = false;
                *h = ContactHistory::default();
                acc.breaks += 1;
            }
        }
    }

    /// Evaluate a full batch (lanes past `queued.len()` are padding) and sum the loads of
    /// its contacts in lane order; lanes the batch leaves out go through [`Self::scalar`].
    fn flush(
        &self,
        b: &mut PairBatch,
        queued: &[usize],
        slots: &mut [Slot],
        hists: &mut [ContactHistory],
        acc: &mut Sums,
    ) {
        let law0 = slots[queued[0]].law;
        let sw = Switches::of(&self.laws[law0 as usize]);
        let mut same_switches = [true; LANES];
        if queued.iter().all(|&k| slots[k].law == 0) {
            evaluate_batch(b, &self.mono, sw, self.dt);
        } else {
            let mut lanes = LawLanes::default();
            for l in 0..LANES {
                let law = &self.laws[slots[queued[l.min(queued.len() - 1)]].law as usize];
                lanes.set(l, law);
                same_switches[l] = Switches::of(law) == sw;
            }
            evaluate_batch(b, &lanes, sw, self.dt);
        }
        for (l, &k) in queued.iter().enumerate() {
            let s = &mut slots[k];
            let (i, j) = (s.i as usize, s.j as usize);
            if b.ok.0[l] && same_switches[l] {
                hists[k] = b.history(l);
                acc.max_ov = acc.max_ov.max(b.overlap_ratio.0[l]);
                acc.add(self.touched, i, j, &b.force.get(l), &b.torque_i.get(l), &b.torque_j.get(l));
            } else {
                let kin = pair_kinematics(b.d.get(l), b.d2.0[l], b.ri.0[l] + b.rj.0[l], i, j, self.v, self.w, self.r);
                self.scalar(s, &mut hists[k], &kin, acc);
            }
        }
    }
}

/// Where one part sums its loads, and its tallies.
struct Sums<'a> {
    bf: &'a mut [Vector3<f64>],
    bt: &'a mut [Vector3<f64>],
    /// Particle index of `bf[0]`.
    o: usize,
    overflow: &'a mut Vec<Overflow>,
    breaks: u64,
    max_ov: f64,
}

impl Sums<'_> {
    /// Add the loads of the contact `i`-`j`: `force` and `torque_i` on `i`, `-force`
    /// and `torque_j` on `j`.
    #[inline(always)]
    fn add(
        &mut self,
        touched: &[AtomicBool],
        i: usize,
        j: usize,
        force: &Vector3<f64>,
        torque_i: &Vector3<f64>,
        torque_j: &Vector3<f64>,
    ) {
        touch(touched, i);
        touch(touched, j);
        let o = self.o;
        self.bf[i - o] += force;
        self.bt[i - o] += torque_i;
        if j - o < self.bf.len() {
            self.bf[j - o] -= force;
            self.bt[j - o] += torque_j;
        } else {
            self.overflow.push(Overflow { j: j as u32, force: -force, torque: *torque_j });
        }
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
