//! The partition of the particles into parts: a fixed number of index ranges of about
//! equal work, one rayon task or one thread of a [`super::Team`] each. Part `p` owns
//! the particles `cuts[p]..cuts[p+1]`, their wall contacts and the pair-list entries
//! whose first particle it owns; it sums its contacts' loads into its own particles'
//! forces and leaves those on particles of later parts in its overflow list, added
//! afterwards in part order. The cuts depend on the state and the part count only,
//! never on the number of threads, and so do the results.

use super::neighbours::Slot;
use super::wall::WallSlot;
use super::Engine;
use crate::contact::ContactHistory;
use nalgebra::Vector3;

/// Default number of parts the contacts are cut into for the parallel evaluation.
pub const PARTITIONS: usize = 2;

/// The parts and their overflow lists.
#[derive(Debug)]
pub(super) struct Parts {
    /// Number of parts (at least 1).
    pub(super) count: usize,
    /// Particle index ranges of the parts: part `p` owns particles `cuts[p]..cuts[p+1]`.
    pub(super) cuts: Vec<usize>,
    /// Pair-list ranges of the parts (`slot_cuts[p]..slot_cuts[p+1]`).
    pub(super) slot_cuts: Vec<usize>,
    /// Per part: the loads it left for particles it does not own.
    pub(super) overflow: Vec<Vec<Overflow>>,
}

impl Parts {
    /// `count` parts, not yet planned.
    pub(super) fn new(count: usize) -> Self {
        Self { count, cuts: Vec::new(), slot_cuts: Vec::new(), overflow: Vec::new() }
    }

    /// Cut the particles (one per entry of `wall_active`) into `count` index ranges of
    /// about equal work (a cost per particle, per pair-list entry it owns and per
    /// active contact it owns), and the pair list `slots` at the same particles.
    pub(super) fn plan(&mut self, wall_active: &[bool], slots: &[Slot]) {
        const PER_PARTICLE: u64 = 3;
        const PER_SLOT: u64 = 1;
        const PER_CONTACT: u64 = 10;
        let (n, k) = (wall_active.len(), self.count);
        let mut cost: Vec<u64> = wall_active.iter().map(|&a| PER_PARTICLE + PER_CONTACT * a as u64).collect();
        for s in slots {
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
        self.slot_cuts = self.cuts.iter().map(|&c| slots.partition_point(|s| (s.i as usize) < c)).collect();
    }
}

impl Engine {
    /// Re-plan the parts for the current state (at every rebuild, and when the part
    /// count or the number of particles changed).
    pub(super) fn plan_parts(&mut self) {
        self.parts.plan(&self.walls.active, &self.list.slots);
    }
}

/// One part of the contact evaluation: a range of the pair list and of the wall
/// slots, and where its loads are summed.
pub(super) struct Part<'a> {
    /// Its pair-list entries.
    pub(super) slots: &'a mut [Slot],
    /// Their histories.
    pub(super) hists: &'a mut [ContactHistory],
    /// The wall slots of the particles it owns.
    pub(super) walls: &'a mut [WallSlot],
    /// Their activity.
    pub(super) wall_active: &'a mut [bool],
    /// Index of the first particle the part owns (of `walls[0]`, `f[0]`, `t[0]`).
    pub(super) start: usize,
    /// Forces of the particles the part owns.
    pub(super) f: &'a mut [Vector3<f64>],
    /// Torques of the particles the part owns.
    pub(super) t: &'a mut [Vector3<f64>],
    /// Loads for particles beyond the part's own, in pair-list order.
    pub(super) overflow: &'a mut Vec<Overflow>,
}

/// A load a part leaves for a particle it does not own (the second particle of one of
/// its contacts), added after all parts are done.
#[derive(Debug, Clone, Copy)]
pub(super) struct Overflow {
    /// The particle.
    pub(super) j: u32,
    /// Force \[N\].
    pub(super) force: Vector3<f64>,
    /// Torque \[N m\].
    pub(super) torque: Vector3<f64>,
}

/// Four per-particle slices (empty slices stay empty).
pub(super) type Chunk<'a> =
    (&'a mut [Vector3<f64>], &'a mut [Vector3<f64>], &'a mut [Vector3<f64>], &'a mut [Vector3<f64>]);

/// Three per-particle slices (of one part).
pub(super) type Slices3<'a> = (&'a mut [Vector3<f64>], &'a mut [Vector3<f64>], &'a mut [Vector3<f64>]);

/// Four slices cut at the particle indices `cuts` (empty slices stay empty), each
/// piece with the index of its first particle.
pub(super) fn chunks_at<'a>(cuts: &[usize], mut rest: Chunk<'a>) -> Vec<(usize, Chunk<'a>)> {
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

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    /// The parts cover every particle once, in order, and each pair-list range holds
    /// exactly the entries whose first particle its part owns.
    #[test]
    fn parts_cover_every_particle_and_entry_once() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(9);
        for (n, k) in [(0usize, 2usize), (1, 3), (7, 1), (100, 2), (100, 7), (5, 16)] {
            let wall: Vec<bool> = (0..n).map(|_| rng.random::<f64>() < 0.3).collect();
            let mut slots = Vec::new();
            for i in 0..n {
                for j in i + 1..n.min(i + 1 + (rng.random::<f64>() * 6.0) as usize) {
                    slots.push(Slot { i: i as u32, j: j as u32, law: 0, active: rng.random::<f64>() < 0.5 });
                }
            }
            let mut parts = Parts::new(k);
            parts.plan(&wall, &slots);
            let c = &parts.cuts;
            assert_eq!((c.len(), c[0], c[k]), (k + 1, 0, n), "n = {n}, k = {k}");
            assert!(c.windows(2).all(|w| w[0] <= w[1]));
            let sc = &parts.slot_cuts;
            assert_eq!((sc.len(), sc[0], sc[k]), (k + 1, 0, slots.len()));
            for p in 0..k {
                assert!(slots[sc[p]..sc[p + 1]].iter().all(|s| (c[p]..c[p + 1]).contains(&(s.i as usize))));
            }
            // Work is spread: with many particles no part is empty.
            if n >= 10 * k {
                assert!(c.windows(2).all(|w| w[1] > w[0]), "{c:?}");
            }
        }
    }

    #[test]
    fn chunks_are_cut_at_the_part_boundaries() {
        let mut a: Vec<Vector3<f64>> = (0..10).map(|i| Vector3::new(i as f64, 0.0, 0.0)).collect();
        let mut b = a.clone();
        let cuts = [0, 3, 3, 10];
        let pieces = chunks_at(&cuts, (&mut a[..], &mut b[..], &mut [][..], &mut [][..]));
        assert_eq!(pieces.len(), 3);
        let mut seen = Vec::new();
        for (start, (x, y, e1, e2)) in pieces {
            assert!(x.len() == y.len() && e1.is_empty() && e2.is_empty());
            for (q, v) in x.iter().enumerate() {
                assert_eq!(v.x as usize, start + q);
                seen.push(start + q);
            }
        }
        assert_eq!(seen, (0..10).collect::<Vec<_>>());
    }
}
