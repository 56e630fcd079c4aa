//! Linked cells and the Verlet pair list of the packing engine: periodic in x and y,
//! open in z. Cost linear in the number of particles.

use nalgebra::Vector3;
use rayon::prelude::*;

/// Candidate pairs `(i, j)`, `i < j`, sorted, whose centre distance (minimum image in
/// x, y) is below `r_i + r_j + extra`. Cells are at least `2 r_max + extra` wide; the
/// box must hold three cells across (checked by the spec).
pub fn pair_candidates(x: &[Vector3<f64>], r: &[f64], width: f64, extra: f64) -> Vec<(u32, u32)> {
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

/// Wrap a coordinate into `[0, width)` (also when `rem_euclid` rounds up to `width`).
#[inline]
pub fn wrap(c: f64, width: f64) -> f64 {
    // Fast paths, bitwise equal to `rem_euclid` (Sterbenz: `c - width` is exact there).
    if (0.0..width).contains(&c) {
        return c;
    }
    if (width..2.0 * width).contains(&c) {
        return c - width;
    }
    let w = c.rem_euclid(width);
    if w >= width {
        0.0
    } else {
        w
    }
}

/// Minimum image of a separation in a box periodic in x and y of width `width` \[m\].
#[inline]
pub fn min_image(mut d: Vector3<f64>, width: f64) -> Vector3<f64> {
    d.x = shift(d.x, width);
    d.y = shift(d.y, width);
    d
}

/// Minimum image of one periodic component: positions are wrapped into
/// `[0, width)`, so one conditional shift suffices there.
#[inline]
fn shift(c: f64, width: f64) -> f64 {
    let h = 0.5 * width;
    if c.abs() > width {
        c - width * (c / width).round()
    } else if c > h {
        c - width
    } else if c < -h {
        c + width
    } else {
        c
    }
}

#[cfg(test)]
mod tests {
    use super::*;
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
