//! A random, non-overlapping initial cloud (random sequential addition), the start of
//! the LAMMPS peer benchmark (`benches/pack/in.pack`, after `gen_cloud.py`).

use crate::dem::min_image;
use crate::error::{Error, Result};
use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};
use std::f64::consts::PI;

/// `n` centres of spheres of radius `r` \[m\] in a box periodic in x, y of width
/// `width` \[m\], heights in `[1.05 r, H_c + r]` with `H_c = n V_p / (phi0 L^2)`, so that
/// the cloud has volume fraction `phi0`; centre distances at least `1.02 (2 r)`.
/// Returned by increasing height: particles that end up neighbours get nearby
/// indices, which the packing engine's parts (index ranges) rely on for locality.
pub fn rsa_cloud(n: usize, r: f64, width: f64, phi0: f64, seed: u64) -> Result<Vec<Vector3<f64>>> {
    let d = 2.0 * r;
    let vp = 4.0 / 3.0 * PI * r.powi(3);
    let hc = n as f64 * vp / (phi0 * width * width);
    let (z0, z1) = (1.05 * r, hc + r);
    let dmin = 1.02 * d;
    let nxy = ((width / dmin).floor() as usize).max(1);
    let nz = (((z1 - z0) / dmin).floor() as usize + 1).max(1);
    let (csxy, csz) = (width / nxy as f64, (z1 - z0) / nz as f64);
    let mut cells: Vec<Vec<u32>> = vec![Vec::new(); nxy * nxy * nz];
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let mut pos: Vec<Vector3<f64>> = Vec::with_capacity(n);
    let mut tries = 0usize;
    while pos.len() < n {
        tries += 1;
        if tries > 200 * n {
            return Err(Error::Scene(format!(
                "random sequential addition stalled at {} of {n} particles (volume fraction {phi0} too high)",
                pos.len()
            )));
        }
        let p = Vector3::new(
            rng.random::<f64>() * width,
            rng.random::<f64>() * width,
            z0 + rng.random::<f64>() * (z1 - z0),
        );
        let ci = ((p.x / csxy) as usize).min(nxy - 1);
        let cj = ((p.y / csxy) as usize).min(nxy - 1);
        let ck = (((p.z - z0) / csz) as usize).min(nz - 1);
        let mut ok = true;
        'outer: for di in -1i64..=1 {
            for dj in -1i64..=1 {
                for dk in -1i64..=1 {
                    let k = ck as i64 + dk;
                    if k < 0 || k >= nz as i64 {
                        continue;
                    }
                    let i = (ci as i64 + di).rem_euclid(nxy as i64) as usize;
                    let j = (cj as i64 + dj).rem_euclid(nxy as i64) as usize;
                    for &q in &cells[(k as usize * nxy + j) * nxy + i] {
                        if min_image(p - pos[q as usize], width).norm_squared() < dmin * dmin {
                            ok = false;
                            break 'outer;
                        }
                    }
                }
            }
        }
        if ok {
            cells[(ck * nxy + cj) * nxy + ci].push(pos.len() as u32);
            pos.push(p);
        }
    }
    pos.sort_by(|a, b| a.z.total_cmp(&b.z));
    Ok(pos)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cloud_has_no_overlaps_and_the_volume_fraction_asked() {
        let (n, r, width, phi0) = (400, 1.0, 16.0, 0.2);
        let x = rsa_cloud(n, r, width, phi0, 3).unwrap();
        assert_eq!(x.len(), n);
        // Every centre distance (periodic in x, y) at least 1.02 (2 r).
        for i in 0..n {
            for j in 0..i {
                let d = min_image(x[i] - x[j], width).norm();
                assert!(d >= 1.02 * 2.0 * r, "{i} {j}: {d}");
            }
        }
        // Inside the box, sorted by height, in [1.05 r, H_c + r].
        let hc = n as f64 * 4.0 / 3.0 * PI * r.powi(3) / (phi0 * width * width);
        assert!(x.iter().all(|p| (0.0..width).contains(&p.x) && (0.0..width).contains(&p.y)));
        assert!(x.windows(2).all(|w| w[0].z <= w[1].z));
        assert!(x[0].z >= 1.05 * r && x[n - 1].z <= hc + r);
        // The volume fraction asked, measured over the height the centres take up, and
        // uniform in height: half the centres in the lower half.
        let (lo, hi) = (x[0].z, x[n - 1].z);
        let phi = n as f64 * 4.0 / 3.0 * PI * r.powi(3) / (width * width * (hi - lo));
        assert!((phi / phi0 - 1.0).abs() < 0.02, "phi = {phi}");
        let lower = x.iter().filter(|p| p.z < 0.5 * (lo + hi)).count();
        assert!((lower as f64 / n as f64 - 0.5).abs() < 0.1, "{lower} of {n} in the lower half");
        // Deterministic in the seed; too dense a cloud stalls with an error.
        assert_eq!(rsa_cloud(n, r, width, phi0, 3).unwrap(), x);
        assert!(rsa_cloud(n, r, width, 0.7, 3).is_err());
    }
}
