//! The neighbours of every particle: linked cells (periodic in x and y, open in z,
//! cost linear in the number of particles) give the candidate pairs within the
//! contact range plus the Verlet skin; the pair list keeps one entry per candidate
//! pair, carrying the history of its contact from rebuild to rebuild.
//!
//! Rebuild criterion (checked after every drift): the list is rebuilt once a
//! particle moved half the skin since the last rebuild; a single step longer than
//! half the skin stops the run (a contact could be missed in between).

use super::laws::law_pp;
use super::periodic::min_image;
use super::Engine;
use crate::contact::{ContactHistory, ContactLaw};
use crate::error::DemError;
use nalgebra::Vector3;
use rayon::prelude::*;

/// One entry of the Verlet pair list (16 bytes: the every-step check of an inactive
/// entry touches only this; the history of the contact is kept in [`PairList::hists`]).
#[derive(Debug, Clone, Copy)]
pub(super) struct Slot {
    /// First particle (`i < j`).
    pub(super) i: u32,
    /// Second particle.
    pub(super) j: u32,
    /// Index into [`PairList::laws`] (0: the monodisperse law).
    pub(super) law: u32,
    /// Whether the pair is in contact.
    pub(super) active: bool,
}

/// The Verlet pair list, sorted by `(i, j)`.
#[derive(Debug)]
pub(super) struct PairList {
    /// The entries.
    pub(super) slots: Vec<Slot>,
    /// Contact history per entry (meaningful where the entry is active).
    pub(super) hists: Vec<ContactHistory>,
    /// Particle-particle laws (0: the monodisperse law; one more per entry of other radii).
    pub(super) laws: Vec<ContactLaw>,
    /// Whether the list must be rebuilt before the next step (after insertions).
    pub(super) need_rebuild: bool,
}

impl PairList {
    /// An empty list, to be built before the first step.
    pub(super) fn new(mono: ContactLaw) -> Self {
        Self { slots: Vec::new(), hists: Vec::new(), laws: vec![mono], need_rebuild: true }
    }

    /// The index of the entry `i`-`j` if it is an active contact.
    pub(super) fn active(&self, i: usize, j: usize) -> Option<usize> {
        let (a, b) = (i.min(j) as u32, i.max(j) as u32);
        self.slots.binary_search_by(|s| (s.i, s.j).cmp(&(a, b))).ok().filter(|&k| self.slots[k].active)
    }
}

impl Engine {
    /// Rebuild the pair list from linked cells, carrying every contact history over;
    /// then re-plan the parts. An active contact that is no longer a candidate stops
    /// the run ([`DemError::LostContact`]).
    pub(super) fn rebuild(&mut self) -> Result<(), DemError> {
        let extra = self.cfg.range + self.cfg.skin;
        let cand = pair_candidates(&self.state.x, &self.state.r, self.cfg.width, extra);
        let old = std::mem::take(&mut self.list.slots);
        let old_hists = std::mem::take(&mut self.list.hists);
        let old_laws = std::mem::replace(&mut self.list.laws, vec![self.mono_pp]);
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
                    self.list.laws.push(old_laws[s.law as usize]);
                    s.law = (self.list.laws.len() - 1) as u32;
                }
                slots.push(s);
                hists.push(old_hists[k]);
                k += 1;
            } else {
                let (ri, rj) = (self.state.r[i as usize], self.state.r[j as usize]);
                let law = if ri == r0 && rj == r0 {
                    0
                } else {
                    self.list.laws.push(law_pp(&self.cfg, ri, rj));
                    (self.list.laws.len() - 1) as u32
                };
                slots.push(Slot { i, j, law, active: false });
                hists.push(ContactHistory::default());
            }
        }
        if let Some(s) = old[k..].iter().find(|s| s.active) {
            return Err(self.lost(s));
        }
        self.list.slots = slots;
        self.list.hists = hists;
        for d in &mut self.state.disp {
            *d = Vector3::zeros();
        }
        self.list.need_rebuild = false;
        self.rebuilds += 1;
        self.plan_parts();
        Ok(())
    }

    fn lost(&self, s: &Slot) -> DemError {
        DemError::LostContact {
            i: s.i as usize,
            j: s.j as usize,
            skin: self.cfg.skin,
            time: self.time,
            step: self.steps,
        }
    }

    /// After a drift: stop on a step longer than half the skin, rebuild the pair list
    /// once a particle moved half the skin since the last rebuild (`max_disp2`: the
    /// largest squared displacement since then, infinite for a step too long).
    pub(super) fn check_drift(&mut self, max_disp2: f64) -> Result<(), DemError> {
        let dt = self.cfg.dt;
        let half_skin = 0.5 * self.cfg.skin;
        if max_disp2 == f64::INFINITY {
            let v = &self.state.v;
            let i = (0..self.len())
                .find(|&i| {
                    let s = (v[i] * dt).norm();
                    s.is_nan() || s > half_skin
                })
                .unwrap_or(0);
            return Err(DemError::StepTooLong {
                i,
                distance: (v[i] * dt).norm(),
                half_skin,
                time: self.time,
                step: self.steps,
            });
        }
        if max_disp2 > half_skin * half_skin {
            self.rebuild()?;
        }
        Ok(())
    }
}

/// Candidate pairs `(i, j)`, `i < j`, sorted, whose centre distance (minimum image in
/// x, y; positions wrapped into `[0, width)`) is below `r_i + r_j + extra`. Cells are at
/// least `2 r_max + extra` wide; fewer than three across, every column is searched.
pub(crate) fn pair_candidates(x: &[Vector3<f64>], r: &[f64], width: f64, extra: f64) -> Vec<(u32, u32)> {
    let n = x.len();
    if n < 2 {
        return Vec::new();
    }
    let rmax = r.iter().copied().fold(0.0, f64::max);
    let cs = 2.0 * rmax + extra;
    let nx = ((width / cs).floor() as usize).max(1);
    let csx = width / nx as f64;
    let zmin = x.iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
    let zmax = x.iter().map(|p| p.z).fold(f64::NEG_INFINITY, f64::max);
    let nz = (((zmax - zmin) / cs).floor() as usize) + 1;
    let cell_of = |p: &Vector3<f64>| -> (usize, usize, usize) {
        let cx = ((p.x / csx).floor() as isize).rem_euclid(nx as isize) as usize;
        let cy = ((p.y / csx).floor() as isize).rem_euclid(nx as isize) as usize;
        let cz = (((p.z - zmin) / cs).floor() as usize).min(nz - 1);
        (cx, cy, cz)
    };
    let idx = |c: (usize, usize, usize)| (c.2 * nx + c.1) * nx + c.0;
    let ncell = nx * nx * nz;
    // Counting sort of particles into cells.
    let mut start = vec![0u32; ncell + 1];
    let cell: Vec<usize> = x.iter().map(|p| idx(cell_of(p))).collect();
    for &c in &cell {
        start[c + 1] += 1;
    }
    for c in 0..ncell {
        start[c + 1] += start[c];
    }
    let mut fill = start.clone();
    let mut members = vec![0u32; n];
    for (i, &c) in cell.iter().enumerate() {
        members[fill[c] as usize] = i as u32;
        fill[c] += 1;
    }
    let per_particle: Vec<Vec<u32>> = (0..n)
        .into_par_iter()
        .map(|i| {
            let (cx, cy, cz) = cell_of(&x[i]);
            let mut out = Vec::new();
            let xs: &[isize] = if nx >= 3 {
                &[-1, 0, 1]
            } else if nx == 2 {
                &[0, 1]
            } else {
                &[0]
            };
            for dz in -1isize..=1 {
                let z = cz as isize + dz;
                if z < 0 || z >= nz as isize {
                    continue;
                }
                for &dy in xs {
                    let y = (cy as isize + dy).rem_euclid(nx as isize) as usize;
                    for &dx in xs {
                        let xc = (cx as isize + dx).rem_euclid(nx as isize) as usize;
                        let c = idx((xc, y, z as usize));
                        for &j in &members[start[c] as usize..start[c + 1] as usize] {
                            if (j as usize) <= i {
                                continue;
                            }
                            let d = min_image(x[j as usize] - x[i], width);
                            let cut = r[i] + r[j as usize] + extra;
                            if d.norm_squared() < cut * cut {
                                out.push(j);
                            }
                        }
                    }
                }
            }
            out.sort_unstable();
            out
        })
        .collect();
    let mut pairs = Vec::with_capacity(per_particle.iter().map(Vec::len).sum());
    for (i, js) in per_particle.into_iter().enumerate() {
        pairs.extend(js.into_iter().map(|j| (i as u32, j)));
    }
    pairs
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dem::periodic::min_image;
    use rand::{RngExt, SeedableRng};

    #[test]
    fn cells_find_the_same_pairs_as_brute_force() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(3);
        let w = 10.0;
        let x: Vec<Vector3<f64>> = (0..400)
            .map(|_| Vector3::new(rng.random::<f64>() * w, rng.random::<f64>() * w, rng.random::<f64>() * 6.0))
            .collect();
        let r: Vec<f64> = (0..400).map(|_| 0.4 + 0.2 * rng.random::<f64>()).collect();
        let got = pair_candidates(&x, &r, w, 0.3);
        let mut want = Vec::new();
        for i in 0..x.len() {
            for j in i + 1..x.len() {
                let c = r[i] + r[j] + 0.3;
                if min_image(x[j] - x[i], w).norm_squared() < c * c {
                    want.push((i as u32, j as u32));
                }
            }
        }
        assert!(!want.is_empty());
        assert_eq!(got, want);
    }
}
