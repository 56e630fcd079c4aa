//! Structure of a packing (model.md §7): bulk packing fraction, coordination
//! numbers, contact-number distribution and the local packing fraction of
//! per-particle (radical) Voronoi cells from voro++ (`voro_rs`), periodic in x, y.
//!
//! Bulk slab: particle centres with `bottom_margin d < z < z_top - top_margin d`,
//! `d` the mean diameter and `z_top` the highest centre of the bed: of a particle joined
//! to the wall through the contact network ([`super::bed`]) when that is known, else of
//! a particle with at least one contact (a free particle or a floating cluster above the
//! bed does not move the slab): this drops the ordered layers at the wall and the loose,
//! still growing top.
//! - `packing_fraction = sum_slab V_p / (L^2 (z_hi - z_lo))` (centres counted in the slab)
//! - `packing_fraction_voronoi = sum_slab V_p / sum_slab V_cell`
//! - contact number of a particle: its attached contacts (JKR necks at negative
//!   overlap included), particle-particle only; wall contacts are counted apart.
//! - rattler: a slab particle with fewer than 2 contacts (particle + wall).
//! - geometric coordination number: the slab mean of the particles within a surface gap
//!   `contact_gap d` ([`near_neighbours`]), whether or not a contact force acts: the
//!   count of packing experiments and of much of the literature, which a bed without
//!   load (no gravity, weak adhesion) can hold well above its force contacts.

use super::config::StructureParams;
use crate::error::{Error, Result};
use nalgebra::Vector3;
use serde::Serialize;
use std::f64::consts::PI;
use voro_rs::prelude::*;

/// Structure measures of a packing.
#[derive(Debug, Clone, Serialize)]
pub struct Structure {
    /// Bulk packing fraction from the slab volume \[-\].
    pub packing_fraction: f64,
    /// Bulk packing fraction from the Voronoi cells of slab particles \[-\].
    pub packing_fraction_voronoi: f64,
    /// Mean particle-particle contact number over slab particles \[-\].
    pub coordination_number: f64,
    /// Same, over slab particles that are not rattlers \[-\].
    pub coordination_number_no_rattlers: f64,
    /// Mean number of particles within a surface gap `contact_gap d` of a slab particle
    /// \[-\].
    pub coordination_number_gap: f64,
    /// The gap of `coordination_number_gap`, mean diameters \[-\].
    pub contact_gap: f64,
    /// Fraction of slab particles that are rattlers \[-\].
    pub rattler_fraction: f64,
    /// Number of particle-wall contacts.
    pub wall_contacts: usize,
    /// Slab bounds `[z_lo, z_hi]` \[m\].
    pub slab: [f64; 2],
    /// Particles in the slab.
    pub slab_count: usize,
    /// Highest centre of a particle with contacts (the bed top) \[m\].
    pub top: f64,
    /// Whether each particle is in the slab.
    #[serde(skip)]
    pub in_slab: Vec<bool>,
    /// Local packing fraction `V_p / V_cell` of every particle \[-\].
    #[serde(skip)]
    pub local_fraction: Vec<f64>,
    /// Fraction of slab particles with `k` contacts, `k = 0, 1, ...`.
    pub contact_distribution: Vec<f64>,
    /// Histogram bin edges of the slab local packing fraction.
    pub local_fraction_edges: Vec<f64>,
    /// Fraction of slab particles per bin.
    pub local_fraction_hist: Vec<f64>,
}

/// Voronoi cell volumes [m^3] of spheres at `x` with radii `r` in the box
/// `[0, width)^2 x [0, z_max]`, periodic in x and y, radical (power) tessellation.
pub fn voronoi_volumes(x: &[Vector3<f64>], r: &[f64], width: f64, z_max: f64) -> Result<Vec<f64>> {
    let n = x.len();
    // voro++ works with absolute tolerances: compute in units of the mean diameter.
    let unit = 2.0 * r.iter().sum::<f64>() / n.max(1) as f64;
    let (w, zm) = (width / unit, z_max / unit);
    let nxy = (w.ceil() as i32).max(1);
    let nz = (zm.ceil() as i32).max(1);
    let mut con = ContainerRad::new([0.0, 0.0, 0.0], [w, w, zm], [nxy, nxy, nz], [true, true, false]);
    for (i, (p, &ri)) in x.iter().zip(r).enumerate() {
        let z = (p.z / unit).clamp(1e-9 * zm, zm * (1.0 - 1e-9));
        let (px, py) = (crate::dem::wrap(p.x / unit, w), crate::dem::wrap(p.y / unit, w));
        con.put(i as i32, [px, py, z], ri / unit);
    }
    let mut vol = vec![f64::NAN; n];
    let mut lp = LoopAll::of_container_rad(&mut con);
    if lp.start() {
        loop {
            let id = lp.particle_id() as usize;
            let cell: Option<VoroCellSgl> = con.compute_cell(&mut lp);
            if let Some(mut c) = cell {
                if id < n {
                    vol[id] = c.volume() * unit.powi(3);
                }
            }
            if !lp.inc() {
                break;
            }
        }
    }
    if let Some(i) = vol.iter().position(|v| !v.is_finite()) {
        return Err(Error::Scene(format!("voro++ computed no cell for particle {i}")));
    }
    Ok(vol)
}

/// Particles within a surface gap `gap` \[m\] of each particle: pairs with
/// `|x_i - x_j| < r_i + r_j + gap`, periodic in x and y over `[0, width)` (the nearest
/// image; positions wrapped into it), from the engine's cell-grid pair search.
///
/// ```
/// use jkrdem::scene::packing::structure::near_neighbours;
/// use nalgebra::Vector3;
/// // Three spheres of radius 0.5 in a row, 1.01 apart, in a periodic box of width 10.
/// let x: Vec<_> = (0..3).map(|i| Vector3::new(1.0 + 1.01 * i as f64, 5.0, 5.0)).collect();
/// let r = [0.5; 3];
/// assert_eq!(near_neighbours(&x, &r, 10.0, 0.02), vec![1, 2, 1]);
/// assert_eq!(near_neighbours(&x, &r, 10.0, 0.005), vec![0, 0, 0]);
/// ```
pub fn near_neighbours(x: &[Vector3<f64>], r: &[f64], width: f64, gap: f64) -> Vec<u32> {
    let mut count = vec![0u32; x.len()];
    for (i, j) in crate::dem::pair_candidates(x, r, width, gap) {
        count[i as usize] += 1;
        count[j as usize] += 1;
    }
    count
}

/// Analyse a packing: positions `x` \[m\], radii `r` \[m\], particle-particle contact
/// numbers `pp` and wall contacts `pw` per particle, box width \[m\], the slab margins,
/// histogram bins and neighbour gap of `params`; `bed`: which particles are joined to
/// the wall (`None`: every particle with a contact counts for the bed's top).
pub fn analyze(
    x: &[Vector3<f64>],
    r: &[f64],
    pp: &[u32],
    pw: &[u32],
    width: f64,
    params: &StructureParams,
    bed: Option<&[bool]>,
) -> Result<Structure> {
    let StructureParams { bottom_margin, top_margin, bins, contact_gap } = *params;
    let n = x.len();
    if n == 0 {
        return Err(Error::Scene("no particles to analyse".into()));
    }
    let d = 2.0 * r.iter().sum::<f64>() / n as f64;
    let all_top = x.iter().map(|p| p.z).fold(f64::NEG_INFINITY, f64::max);
    let in_bed = |i: usize| bed.map_or(pp[i] + pw[i] > 0, |b| b[i]);
    let bed_top = (0..n).filter(|&i| in_bed(i)).map(|i| x[i].z).fold(f64::NEG_INFINITY, f64::max);
    let top = if bed_top.is_finite() { bed_top } else { all_top };
    let (lo, hi) = (bottom_margin * d, top - top_margin * d);
    if hi <= lo {
        return Err(Error::Scene(format!(
            "the bed (top centre at {:.2} d) is too thin for a bulk slab between {bottom_margin} d above the wall and {top_margin} d below the top: inject more particles or lower structure.bottom_margin / top_margin",
            top / d
        )));
    }
    let in_slab: Vec<bool> = x.iter().map(|p| p.z > lo && p.z < hi).collect();
    let vp: Vec<f64> = r.iter().map(|ri| 4.0 / 3.0 * PI * ri.powi(3)).collect();
    let vol = voronoi_volumes(x, r, width, all_top + 2.0 * d)?;
    let local: Vec<f64> = vp.iter().zip(&vol).map(|(a, b)| a / b).collect();
    let idx: Vec<usize> = (0..n).filter(|&i| in_slab[i]).collect();
    let ns = idx.len();
    let sum_vp: f64 = idx.iter().map(|&i| vp[i]).sum();
    let sum_vc: f64 = idx.iter().map(|&i| vol[i]).sum();
    let z_all = idx.iter().map(|&i| pp[i] as f64).sum::<f64>() / ns as f64;
    let non_rattlers: Vec<usize> = idx.iter().copied().filter(|&i| pp[i] + pw[i] >= 2).collect();
    let z_nr = non_rattlers.iter().map(|&i| pp[i] as f64).sum::<f64>() / non_rattlers.len().max(1) as f64;
    let near = near_neighbours(x, r, width, contact_gap * d);
    let z_gap = idx.iter().map(|&i| near[i] as f64).sum::<f64>() / ns as f64;
    let kmax = idx.iter().map(|&i| pp[i] as usize).max().unwrap_or(0);
    let mut counts = vec![0usize; kmax + 1];
    for &i in &idx {
        counts[pp[i] as usize] += 1;
    }
    let dist: Vec<f64> = counts.iter().map(|&c| c as f64 / ns as f64).collect();
    let edges: Vec<f64> = (0..=bins).map(|k| k as f64 / bins as f64).collect();
    let mut hcount = vec![0usize; bins];
    for &i in &idx {
        hcount[((local[i] * bins as f64).floor() as usize).min(bins - 1)] += 1;
    }
    let hist: Vec<f64> = hcount.iter().map(|&c| c as f64 / ns as f64).collect();
    Ok(Structure {
        packing_fraction: sum_vp / (width * width * (hi - lo)),
        packing_fraction_voronoi: sum_vp / sum_vc,
        coordination_number: z_all,
        coordination_number_no_rattlers: z_nr,
        coordination_number_gap: z_gap,
        contact_gap,
        rattler_fraction: 1.0 - non_rattlers.len() as f64 / ns as f64,
        wall_contacts: pw.iter().map(|&k| k as usize).sum(),
        slab: [lo, hi],
        slab_count: ns,
        top,
        in_slab,
        local_fraction: local,
        contact_distribution: dist,
        local_fraction_edges: edges,
        local_fraction_hist: hist,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn near_neighbours_see_the_periodic_image_in_a_narrow_box() {
        // Width 2.5, radius 0.5: two cells across. Centres 1.5 apart directly, 1.0
        // through the boundary: touching through the image only.
        let x = vec![Vector3::new(0.5, 1.0, 1.0), Vector3::new(2.0, 1.0, 1.0)];
        assert_eq!(near_neighbours(&x, &[0.5, 0.5], 2.5, 0.01), vec![1, 1]);
        assert_eq!(near_neighbours(&x, &[0.45, 0.45], 2.5, 0.01), vec![0, 0]);
    }

    #[test]
    fn simple_cubic_lattice_has_the_closed_form_fraction() {
        // Spheres of radius 0.5 on a unit cubic lattice: V_cell = 1, phi = pi/6.
        let m = 6;
        let mut x = Vec::new();
        for i in 0..m {
            for j in 0..m {
                for k in 0..10 {
                    x.push(Vector3::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5));
                }
            }
        }
        let n = x.len();
        let r = vec![0.5; n];
        let vol = voronoi_volumes(&x, &r, m as f64, 10.0).unwrap();
        assert!(vol.iter().all(|v| (v - 1.0).abs() < 1e-9), "{:?}", &vol[..5]);
        let pp = vec![6u32; n];
        let pw = vec![0u32; n];
        let s = analyze(&x, &r, &pp, &pw, m as f64, &StructureParams::default(), None).unwrap();
        assert!((s.packing_fraction_voronoi - PI / 6.0).abs() < 1e-9);
        // Slab (3, 9.5 - 3): layers at 3.5, 4.5, 5.5 -> 3 layers in a height 3.5.
        assert_eq!(s.slab_count, 3 * m * m);
        assert!((s.packing_fraction - 3.0 * PI / 6.0 / 3.5).abs() < 1e-9);
        assert_eq!(s.coordination_number, 6.0);
        assert_eq!(s.contact_distribution[6], 1.0);
        // Touching faces (gap 0 < 0.02 d): 6 neighbours; the edge diagonals are sqrt 2 - 1
        // = 0.41 d apart.
        assert_eq!(s.coordination_number_gap, 6.0);
        // Radius 0.495: face gaps 0.01 / 0.99 = 0.0101 d, inside 0.02 d, outside 0.005 d.
        let r2 = vec![0.495; n];
        let wide = analyze(&x, &r2, &pp, &pw, m as f64, &StructureParams::default(), None).unwrap();
        assert_eq!(wide.coordination_number_gap, 6.0);
        let tight = StructureParams { contact_gap: 0.005, ..StructureParams::default() };
        assert_eq!(analyze(&x, &r2, &pp, &pw, m as f64, &tight, None).unwrap().coordination_number_gap, 0.0);
    }

    #[test]
    fn body_centred_cubic_cells_are_half_the_cube() {
        // bcc, lattice constant 1, touching along the body diagonal (r = sqrt(3)/4): each
        // Voronoi cell (a truncated octahedron) holds half the cube, 1/2; the fraction
        // is sqrt(3) pi / 8. Cells away from the floor and the top are whole.
        let (m, layers) = (4usize, 8usize);
        let mut x = Vec::new();
        for i in 0..m {
            for j in 0..m {
                for k in 0..layers {
                    let (a, b, c) = (i as f64, j as f64, k as f64);
                    x.push(Vector3::new(a + 0.25, b + 0.25, c + 0.5));
                    x.push(Vector3::new(a + 0.75, b + 0.75, c + 1.0));
                }
            }
        }
        let r = vec![3f64.sqrt() / 4.0; x.len()];
        let vol = voronoi_volumes(&x, &r, m as f64, layers as f64 + 1.5).unwrap();
        let inner: Vec<f64> = x.iter().zip(&vol).filter(|(p, _)| p.z > 2.0 && p.z < 6.0).map(|(_, v)| *v).collect();
        assert_eq!(inner.len(), 7 * m * m); // z = 2.5, 3, ..., 5.5
        assert!(inner.iter().all(|v| (v - 0.5).abs() < 1e-9), "{:?}", &inner[..4]);
        let phi = 4.0 / 3.0 * PI * r[0].powi(3) / 0.5;
        assert!((phi - 3f64.sqrt() * PI / 8.0).abs() < 1e-12);
        // Eight neighbours at sqrt(3)/2 (touching), none of the six at 1 (gap 0.13 d).
        let nn = near_neighbours(&x, &r, m as f64, 1e-9);
        let inner_nn: Vec<u32> = x.iter().zip(&nn).filter(|(p, _)| p.z > 2.0 && p.z < 6.0).map(|(_, n)| *n).collect();
        assert!(inner_nn.iter().all(|&n| n == 8), "{:?}", &inner_nn[..4]);
    }
}
