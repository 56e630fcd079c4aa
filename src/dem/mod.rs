//! The DEM engine: spheres in a box periodic in x and y above a flat wall at `z = 0`,
//! full JKR contacts ([`crate::contact::full`]), velocity-Verlet integration of
//! translation and rotation, a Verlet pair list from linked cells.
//!
//! The particles are cut into a fixed number of index ranges, the parts (rayon tasks,
//! or the threads of a spinning [`Team`]); each part evaluates the contacts of the
//! particles it owns, four at a time (`crate::contact::batch`), and sums their loads
//! into its own particles' forces, leaving a short list for the particles of later
//! parts, added afterwards in part order: the result does not depend on the number of
//! threads.
//!
//! One concept per file: the particles (`state.rs`), the box (`periodic.rs`), the
//! contact laws (`laws.rs`), the neighbours (`neighbours.rs`: linked cells, the pair
//! list, the rebuild criterion), the parts (`parts.rs`) and the thread team
//! (`team.rs`), the contacts of a part (`forces.rs`), the wall (`wall.rs`), the
//! integrator (`integrate.rs`), the energy budget (`energy.rs`) and the failures
//! (`error.rs`); this file holds the [`Engine`] facade and its [`EngineConfig`].

mod energy;
mod forces;
mod integrate;
mod laws;
mod neighbours;
mod parts;
mod periodic;
mod state;
mod team;
mod wall;

pub use crate::error::{Counterpart, DemError};
pub use energy::Energy;
pub(crate) use neighbours::pair_candidates;
pub use parts::PARTITIONS;
pub use periodic::{min_image, wrap};
pub use team::{Team, TeamPolicy, TeamUse};

use crate::contact::{BreakRule, ContactHistory, ContactLaw, Particle, Partner, Resistance};
use nalgebra::Vector3;
use neighbours::PairList;
use parts::Parts;
use state::State;
use wall::Walls;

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

/// The particle system and its contacts.
///
/// Particles are added with [`Engine::add`] and advanced with [`Engine::step`] /
/// [`Engine::advance`]; their state is read with the accessors ([`Engine::position`],
/// [`Engine::positions`], ...). Indices are those of insertion.
pub struct Engine {
    cfg: EngineConfig,
    /// The particle-particle law of two particles of the reference radius.
    mono_pp: ContactLaw,
    /// The particle-wall law of the reference radius.
    mono_pw: ContactLaw,
    state: State,
    list: PairList,
    walls: Walls,
    parts: Parts,
    /// Whether particle-particle contacts are evaluated four at a time.
    batched: bool,
    /// Simulated time \[s\].
    time: f64,
    /// Steps taken.
    steps: u64,
    /// Contacts broken so far (particle-particle and wall).
    breaks: u64,
    /// Pair-list rebuilds so far.
    rebuilds: u64,
}

impl Engine {
    /// An empty system; fails where the settings give no valid contact law.
    pub fn new(cfg: EngineConfig) -> Result<Self, DemError> {
        laws::check(&cfg)?;
        let r = cfg.particle.radius;
        let mono_pp = laws::law_pp(&cfg, r, r);
        let mono_pw = laws::law_pw(&cfg, r);
        Ok(Self {
            cfg,
            mono_pp,
            mono_pw,
            state: State::default(),
            list: PairList::new(mono_pp),
            walls: Walls::new(mono_pw),
            parts: Parts::new(PARTITIONS),
            batched: true,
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

    /// The particle-particle law of radii `ri`, `rj` \[m\].
    pub fn pair_law(&self, ri: f64, rj: f64) -> Result<ContactLaw, DemError> {
        let r0 = self.cfg.particle.radius;
        if ri == r0 && rj == r0 {
            Ok(self.mono_pp)
        } else {
            Ok(laws::law_pp(&self.cfg, ri, rj))
        }
    }

    /// The particle-wall law of radius `ri` \[m\].
    pub fn wall_law(&self, ri: f64) -> Result<ContactLaw, DemError> {
        if ri == self.cfg.particle.radius {
            Ok(self.mono_pw)
        } else {
            Ok(laws::law_pw(&self.cfg, ri))
        }
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.state.len()
    }

    /// Whether there are no particles.
    pub fn is_empty(&self) -> bool {
        self.state.len() == 0
    }

    /// Add a particle at `x` \[m\] (x, y wrapped into the box) with velocity `v` \[m/s\],
    /// radius `r` \[m\], no spin; returns its index. The pair list is rebuilt before
    /// the next step.
    pub fn add(&mut self, x: Vector3<f64>, v: Vector3<f64>, r: f64) -> Result<usize, DemError> {
        let p = laws::particle(&self.cfg, r);
        let law = if r == self.cfg.particle.radius { None } else { Some(laws::law_pw(&self.cfg, r)) };
        self.state.push(x, v, &p, &self.cfg);
        self.walls.push(law);
        self.list.need_rebuild = true;
        Ok(self.state.len() - 1)
    }

    /// Move particle `i` to `x` \[m\] (x, y wrapped into the box). The move counts
    /// towards the rebuild criterion of the pair list as a drift does (its minimum
    /// image is added to the displacement since the last rebuild); contacts and their
    /// histories are kept.
    pub fn set_position(&mut self, i: usize, x: Vector3<f64>) {
        let w = self.cfg.width;
        let x = Vector3::new(wrap(x.x, w), wrap(x.y, w), x.z);
        let st = &mut self.state;
        st.disp[i] += min_image(x - st.x[i], w);
        st.x[i] = x;
    }

    /// Set the velocity of particle `i` \[m/s\].
    pub fn set_velocity(&mut self, i: usize, v: Vector3<f64>) {
        self.state.v[i] = v;
    }

    /// Set the angular velocity of particle `i` \[rad/s\].
    pub fn set_spin(&mut self, i: usize, w: Vector3<f64>) {
        self.state.w[i] = w;
    }

    /// Position of particle `i` \[m\] (x, y in `[0, width)`).
    pub fn position(&self, i: usize) -> Vector3<f64> {
        self.state.x[i]
    }

    /// Velocity of particle `i` \[m/s\].
    pub fn velocity(&self, i: usize) -> Vector3<f64> {
        self.state.v[i]
    }

    /// Angular velocity of particle `i` \[rad/s\].
    pub fn spin(&self, i: usize) -> Vector3<f64> {
        self.state.w[i]
    }

    /// Radius of particle `i` \[m\].
    pub fn radius(&self, i: usize) -> f64 {
        self.state.r[i]
    }

    /// Mass of particle `i` \[kg\].
    pub fn mass(&self, i: usize) -> f64 {
        self.state.mass[i]
    }

    /// All positions \[m\], by index.
    pub fn positions(&self) -> &[Vector3<f64>] {
        &self.state.x
    }

    /// All velocities \[m/s\], by index.
    pub fn velocities(&self) -> &[Vector3<f64>] {
        &self.state.v
    }

    /// All angular velocities \[rad/s\], by index.
    pub fn spins(&self) -> &[Vector3<f64>] {
        &self.state.w
    }

    /// All radii \[m\], by index.
    pub fn radii(&self) -> &[f64] {
        &self.state.r
    }

    /// Whether particle `i` has ever touched another particle or the wall.
    pub fn touched(&self, i: usize) -> bool {
        self.state.touched(i)
    }

    /// Whether particle `i` is frozen.
    pub fn is_frozen(&self, i: usize) -> bool {
        self.state.frozen[i]
    }

    /// Freeze particle `i`: zero velocities, no further integration (still an obstacle).
    pub fn freeze(&mut self, i: usize) {
        let st = &mut self.state;
        st.frozen[i] = true;
        st.v[i] = Vector3::zeros();
        st.w[i] = Vector3::zeros();
    }

    /// Number of parts (at least 1, default [`PARTITIONS`]) the contacts are cut into,
    /// one rayon task or team thread each: at most this many threads work on the
    /// forces. Results depend on it (the order of the force sums), never on the number
    /// of threads.
    pub fn set_partitions(&mut self, parts: usize) {
        self.parts.count = parts.max(1);
        self.plan_parts();
    }

    /// Evaluate the particle-particle contacts four at a time (`true`, the default) or
    /// one at a time with the scalar [`crate::contact::full::evaluate`]: the same bits
    /// either way (the switch is there to test and time that).
    pub fn set_batched(&mut self, batched: bool) {
        self.batched = batched;
    }

    /// Simulated time \[s\].
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Contacts broken so far (particle-particle and wall).
    pub fn breaks(&self) -> u64 {
        self.breaks
    }

    /// Pair-list rebuilds so far.
    pub fn rebuilds(&self) -> u64 {
        self.rebuilds
    }

    /// Number of active particle-particle and particle-wall contacts.
    pub fn contact_count(&self) -> (usize, usize) {
        (self.list.slots.iter().filter(|s| s.active).count(), self.walls.active.iter().filter(|&&a| a).count())
    }

    /// Number of entries in the pair list (active contacts and candidate pairs).
    pub fn pair_list_len(&self) -> usize {
        self.list.slots.len()
    }

    /// Active particle-particle contacts as `(i, j, overlap [m])`, `i < j`.
    pub fn contacts(&self) -> Vec<(usize, usize, f64)> {
        let st = &self.state;
        self.list
            .slots
            .iter()
            .filter(|s| s.active)
            .map(|s| {
                let (i, j) = (s.i as usize, s.j as usize);
                let d = min_image(st.x[j] - st.x[i], self.cfg.width).norm();
                (i, j, st.r[i] + st.r[j] - d)
            })
            .collect()
    }

    /// Active particle-particle contacts as `(i, j)`, `i < j`, without their geometry
    /// (cheaper than [`contacts`](Self::contacts): the contact network alone).
    pub fn contact_pairs(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        self.list.slots.iter().filter(|s| s.active).map(|s| (s.i as usize, s.j as usize))
    }

    /// Whether particle `i` touches the wall.
    pub fn wall_contact(&self, i: usize) -> bool {
        self.walls.active[i]
    }

    /// Per-particle numbers of particle-particle and of wall contacts.
    pub fn contact_numbers(&self) -> (Vec<u32>, Vec<u32>) {
        let mut pp = vec![0u32; self.len()];
        for s in self.list.slots.iter().filter(|s| s.active) {
            pp[s.i as usize] += 1;
            pp[s.j as usize] += 1;
        }
        let pw = self.walls.active.iter().map(|&a| a as u32).collect();
        (pp, pw)
    }

    /// The history of the contact `i`-`j` if it is active.
    pub fn history(&self, i: usize, j: usize) -> Option<ContactHistory> {
        self.list.active(i, j).map(|k| self.list.hists[k])
    }

    /// Total force \[N\] and torque \[N m\] on particle `i` from the last evaluation.
    pub fn load(&self, i: usize) -> (Vector3<f64>, Vector3<f64>) {
        (self.state.f[i], self.state.t[i])
    }

    /// Rebuild the pair list now (it is otherwise rebuilt when a particle moved half the
    /// skin, or after insertions), carrying every contact history over.
    pub fn rebuild_neighbours(&mut self) -> Result<(), DemError> {
        self.rebuild()
    }

    /// Advance one velocity-Verlet step of `dt`: half kick, drift, forces, half kick
    /// (translation and rotation alike; the forces see the half-step velocities).
    ///
    /// Stops with a [`DemError`] on non-finite loads, an overlap beyond `max_overlap`
    /// of the radius, a particle moving more than half the skin in one step (contacts
    /// could be missed) or an active contact lost from the pair list.
    ///
    /// The contact parts run as rayon tasks; see [`Engine::step_in`] for a team.
    pub fn step(&mut self) -> Result<(), DemError> {
        self.step_with(1, None)
    }

    /// [`Engine::step`] with the contact parts spread over a spinning [`Team`]
    /// (same results, bit for bit: they depend on the partition count only).
    pub fn step_in(&mut self, team: &Team) -> Result<(), DemError> {
        self.step_with(1, Some(team))
    }

    /// [`Engine::step`] `count` times (rayon tasks, or the team): the same arithmetic, with
    /// the end of each step (second half kick) and the start of the next (first half
    /// kick, drift) done in one pass over the particles. Nothing may change the system
    /// between these steps, so this is for callers with nothing to do in between (a
    /// deposition advances to its next injection or check this way). On an error the
    /// state is that of the failing step, possibly with the next drift applied.
    pub fn advance(&mut self, count: u64, team: Option<&Team>) -> Result<(), DemError> {
        self.step_with(count, team)
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Reference radius of the unit tests of `dem` \[m\].
    pub(crate) const R: f64 = 5e-6;

    /// Settings of the unit tests: spheres of radius `R` (soft, `E = 1e7` Pa), a rigid
    /// wall, surface energy `gamma` on both, damping `alpha`, gravity `g`, a box of
    /// `12 R`, a step of `1e-9` s.
    pub(crate) fn config(gamma: f64, alpha: f64, g: f64) -> EngineConfig {
        EngineConfig {
            particle: Particle::new(R, 2500.0, 1e7, 0.2).unwrap(),
            surface_energy: gamma,
            wall: Partner::RigidWall,
            wall_surface_energy: gamma,
            alpha,
            rule: BreakRule::Marshall,
            resistance: Resistance::default(),
            wall_resistance: None,
            width: 12.0 * R,
            dt: 1e-9,
            gravity: g,
            skin: 0.3 * R,
            max_overlap: 0.2,
            range: 0.05 * R,
        }
    }

    #[test]
    fn particles_are_added_wrapped_and_read_back() {
        let mut e = Engine::new(config(0.0, 0.0, 9.81)).unwrap();
        assert!(e.is_empty());
        let w = e.config().width;
        let i = e.add(Vector3::new(-0.25 * w, 2.5 * w, 3.0 * R), Vector3::new(1.0, 0.0, 0.0), R).unwrap();
        let j = e.add(Vector3::new(0.5 * w, 0.5 * w, 8.0 * R), Vector3::zeros(), 0.5 * R).unwrap();
        assert_eq!((i, j, e.len()), (0, 1, 2));
        assert!((e.position(0) - Vector3::new(0.75 * w, 0.5 * w, 3.0 * R)).norm() < 1e-15 * w);
        assert_eq!(e.radii(), &[R, 0.5 * R]);
        let m = 2500.0 * 4.0 / 3.0 * std::f64::consts::PI * R.powi(3);
        assert!((e.mass(0) / m - 1.0).abs() < 1e-15 && (e.mass(1) / (m / 8.0) - 1.0).abs() < 1e-15);
        e.set_spin(1, Vector3::new(0.0, 0.0, 3.0));
        e.set_velocity(1, Vector3::new(0.0, 2.0, 0.0));
        e.freeze(1);
        assert!(e.is_frozen(1) && e.velocity(1) == Vector3::zeros() && e.spin(1) == Vector3::zeros());
        assert_eq!(e.contact_count(), (0, 0));
        assert!(!e.touched(0) && e.history(0, 1).is_none());
        // The laws: effective radius, mass and inertia of two spheres (I* = I / 2 for
        // equal ones, I = (2/5) m r^2), and of a sphere on the wall (I* = I).
        let cfg = *e.config();
        let (p, i) = (cfg.particle, 0.4 * m * R * R);
        let pp = ContactLaw::new(
            &crate::contact::Pair::particles(&p, &p, 0.0).unwrap(),
            i / 2.0,
            0.0,
            cfg.rule,
            &cfg.resistance,
        );
        let law = e.pair_law(R, R).unwrap();
        assert!((law.inertia() / pp.inertia() - 1.0).abs() < 1e-15 && (law.radius() / (R / 2.0) - 1.0).abs() < 1e-15);
        assert!((law.mass() / (m / 2.0) - 1.0).abs() < 1e-15);
        let pw = e.wall_law(R).unwrap();
        assert!((pw.inertia() / i - 1.0).abs() < 1e-15 && pw.radius() == R && (pw.mass() / m - 1.0).abs() < 1e-15);
        let small = e.pair_law(R, 0.5 * R).unwrap();
        assert!((small.radius() / (R / 3.0) - 1.0).abs() < 1e-15);
        assert!((small.inertia() / (1.0 / (1.0 / i + 32.0 / i)) - 1.0).abs() < 1e-14);
        assert!(Engine::new(config(-1.0, 0.0, 0.0)).is_err());
    }

    /// Newton's third law, and the count and numbers of contacts, for two spheres
    /// pressed together (no adhesion, no gravity, no wall contact).
    #[test]
    fn a_pair_contact_pushes_both_spheres_apart_equally() {
        let mut e = Engine::new(config(0.0, 0.0, 0.0)).unwrap();
        let z = 5.0 * R;
        e.add(Vector3::new(3.0 * R, 3.0 * R, z), Vector3::new(1e-3, 0.0, 0.0), R).unwrap();
        e.add(Vector3::new(3.0 * R + 1.99 * R, 3.0 * R, z), Vector3::zeros(), R).unwrap();
        e.step().unwrap();
        assert_eq!(e.contact_count(), (1, 0));
        assert_eq!(e.contact_pairs().collect::<Vec<_>>(), vec![(0, 1)]);
        assert_eq!(e.contact_numbers(), (vec![1, 1], vec![0, 0]));
        let c = e.contacts();
        assert!(c.len() == 1 && (c[0].2 / (0.01 * R) - 1.0).abs() < 1e-3, "{c:?}");
        let ((f0, t0), (f1, t1)) = (e.load(0), e.load(1));
        assert_eq!(f0, -f1);
        assert!(f0.x < 0.0 && f0.y == 0.0 && f0.z == 0.0, "{f0:?}");
        assert!(t0.norm() == 0.0 && t1.norm() == 0.0);
        assert!(e.touched(0) && e.touched(1) && e.history(1, 0).is_some());
    }
}
