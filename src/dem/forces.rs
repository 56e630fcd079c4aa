//! The particle-particle contacts of one part: its pair-list entries walked in order,
//! active contacts evaluated four at a time (`crate::contact::batch`) or one at a
//! time ([`crate::contact::full::evaluate`]), the same bits either way; then the wall
//! contacts of its particles. Loads are summed into the part's own particles' forces
//! and torques, those on particles of later parts into its overflow list.

use super::neighbours::Slot;
use super::parts::{Overflow, Part};
use super::periodic::min_image;
use super::state::touch;
use super::wall::wall_step;
use super::Engine;
use crate::contact::batch::{evaluate_batch, LawLanes, PairBatch, Switches, LANES};
use crate::contact::full::evaluate;
use crate::contact::{ContactHistory, ContactLaw, Kinematics};
use nalgebra::Vector3;
use std::sync::atomic::AtomicBool;

/// What every part reads.
pub(super) struct PartContext<'a> {
    pub(super) laws: &'a [ContactLaw],
    pub(super) wall_laws: &'a [ContactLaw],
    pub(super) x: &'a [Vector3<f64>],
    pub(super) v: &'a [Vector3<f64>],
    pub(super) w: &'a [Vector3<f64>],
    pub(super) r: &'a [f64],
    pub(super) frozen: &'a [bool],
    pub(super) touched: &'a [AtomicBool],
    pub(super) width: f64,
    pub(super) dt: f64,
    /// Whether particle-particle contacts go through [`evaluate_batch`].
    pub(super) batched: bool,
    /// The monodisperse particle-particle law in every lane.
    pub(super) mono: LawLanes,
}

impl PartContext<'_> {
    /// Evaluate one part; returns (contacts broken, largest overlap ratio).
    ///
    /// Pair-list entries are walked in order; an entry that is (or becomes) an active
    /// contact is evaluated at once (scalar path) or queued into a batch of [`LANES`]
    /// (batched path), whose loads are summed in entry order when it is full: the sums
    /// and their order are the same on both paths.
    pub(super) fn run(&self, part: Part) -> (u64, f64) {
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
                let kin = Kinematics::of_pair(d, d2, (r[i], r[j]), (v[i], v[j]), (w[i], w[j]));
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
                let (v, w, r) = (self.v, self.w, self.r);
                let kin = Kinematics::of_pair(b.d.get(l), b.d2.0[l], (r[i], r[j]), (v[i], v[j]), (w[i], w[j]));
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

impl Engine {
    /// The contact of the largest overlap ratio (`overlap / smaller radius`; a ratio
    /// that is not a number counts as the largest), as (particle, `Some(other
    /// particle)` or `None` for the wall); read after an evaluation found a ratio beyond
    /// the limit, at the positions it saw. Frozen pairs and frozen particles on the
    /// wall are left out, as the evaluation leaves them out.
    pub(super) fn worst_overlap(&self) -> (usize, Option<usize>) {
        let st = &self.state;
        let key = |q: f64| if q.is_nan() { f64::INFINITY } else { q };
        let mut best: Option<(f64, usize, Option<usize>)> = None;
        let mut offer = |q: f64, i: usize, j: Option<usize>| {
            if best.is_none_or(|b| key(q) > b.0) {
                best = Some((key(q), i, j));
            }
        };
        for s in self.list.slots.iter().filter(|s| s.active) {
            let (i, j) = (s.i as usize, s.j as usize);
            if !(st.frozen[i] && st.frozen[j]) {
                let d = min_image(st.x[j] - st.x[i], self.cfg.width).norm();
                offer((st.r[i] + st.r[j] - d) / st.r[i].min(st.r[j]), i, Some(j));
            }
        }
        for (i, _) in self.walls.active.iter().enumerate().filter(|(i, &a)| a && !st.frozen[*i]) {
            offer((st.r[i] - st.x[i].z) / st.r[i], i, None);
        }
        best.map_or((0, None), |b| (b.1, b.2))
    }
}

#[cfg(test)]
mod tests {
    use crate::dem::tests::{config, R};
    use crate::dem::Engine;
    use nalgebra::Vector3;

    /// A small adhesive bed with pair and wall contacts: the four-lane and the scalar
    /// paths give the same bits (positions, velocities, spins and loads).
    #[test]
    fn batched_and_scalar_contacts_give_the_same_bits() {
        let run = |batched: bool| {
            let mut e = Engine::new(config(0.05, 0.3, 9.81e3)).unwrap();
            e.set_batched(batched);
            for k in 0..12 {
                let (a, b) = ((k % 4) as f64, (k / 4) as f64);
                let x = Vector3::new((1.0 + 1.97 * a) * R, (1.0 + 1.97 * b) * R + 0.1 * a * R, (1.0 + 0.3 * b) * R);
                e.add(x, Vector3::new(0.01 * a, -0.01 * b, -0.02), R).unwrap();
            }
            e.advance(200, None).unwrap();
            assert!(e.contact_count().0 >= 8 && e.contact_count().1 > 0, "{:?}", e.contact_count());
            let loads: Vec<_> = (0..e.len()).map(|i| e.load(i)).collect();
            (e.positions().to_vec(), e.velocities().to_vec(), e.spins().to_vec(), loads)
        };
        assert_eq!(run(true), run(false));
    }
}
