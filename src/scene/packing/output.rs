//! Files of a packing run: `particles.csv`, `summary.json`,
//! `contact_number_distribution.csv`, `local_packing_fraction_distribution.csv`,
//! their SVG histograms, and `packing.xyz` (extended XYZ) of the final packing.

use super::deposit::{deposit, Deposit};
use super::spec::PackingSpec;
use super::structure::{analyze, Structure};
use crate::error::Result;
use crate::io::{table, OutputDir, Provenance};
use crate::report::chart::histogram_svg;
use serde::Serialize;

/// What a packing run reports (also written as `summary.json`).
#[derive(Debug, Clone, Serialize)]
pub struct PackingSummary {
    /// Study name.
    pub name: String,
    /// Particles injected.
    pub count: usize,
    /// Adhesion number `Ad = gamma / (rho U0^2 r)` \[-\] (model.md §7).
    pub adhesion_number: f64,
    /// Bulk packing fraction (slab volume) \[-\].
    pub packing_fraction: f64,
    /// Bulk packing fraction from Voronoi cells \[-\].
    pub packing_fraction_voronoi: f64,
    /// Mean particle-particle contact number in the slab \[-\].
    pub coordination_number: f64,
    /// Same, rattlers (fewer than 2 contacts) excluded \[-\].
    pub coordination_number_no_rattlers: f64,
    /// Fraction of rattlers in the slab \[-\].
    pub rattler_fraction: f64,
    /// Particle-wall contacts.
    pub wall_contacts: usize,
    /// Full structure record (slab, distributions).
    pub structure: Structure,
    /// Whether the rest criterion was met.
    pub settled: bool,
    /// Kinetic energy / (N 0.5 m U0^2) at the end \[-\].
    pub kinetic_energy_ratio: f64,
    /// Time steps.
    pub steps: u64,
    /// Time step \[s\].
    pub dt: f64,
    /// Collision time `t_c` \[s\].
    pub collision_time: f64,
    /// Simulated time \[s\].
    pub simulated_time: f64,
    /// Wall-clock time of the integration \[s\].
    pub wall_time: f64,
    /// Particle-steps per second of wall time.
    pub particle_steps_per_s: f64,
    /// Particle-steps per second of the `extra_steps` packed-bed window (0 without one).
    pub packed_particle_steps_per_s: f64,
    /// Steps of the packed-bed window.
    pub extra_steps: u64,
    /// Rayon threads used.
    pub threads: usize,
    /// Pair-list rebuilds.
    pub rebuilds: u64,
    /// Contacts broken during the run.
    pub breaks: u64,
    /// Particles frozen at the end.
    pub frozen: usize,
}

/// Summarise a finished deposition.
pub fn summarize(spec: &PackingSpec, dep: &Deposit) -> Result<PackingSummary> {
    let e = &dep.engine;
    let (pp, pw) = e.contact_numbers();
    let s = &spec.structure;
    let st = analyze(e.positions(), e.radii(), &pp, &pw, e.config().width, s.bottom_margin, s.top_margin, s.bins)?;
    Ok(PackingSummary {
        name: spec.name.clone(),
        count: e.len(),
        adhesion_number: spec.adhesion_number(),
        packing_fraction: st.packing_fraction,
        packing_fraction_voronoi: st.packing_fraction_voronoi,
        coordination_number: st.coordination_number,
        coordination_number_no_rattlers: st.coordination_number_no_rattlers,
        rattler_fraction: st.rattler_fraction,
        wall_contacts: st.wall_contacts,
        structure: st,
        settled: dep.settled,
        kinetic_energy_ratio: dep.kinetic_energy_ratio,
        steps: e.steps() - spec.run.extra_steps,
        dt: e.config().dt,
        collision_time: spec.collision_time(),
        simulated_time: e.time(),
        wall_time: dep.wall_time,
        particle_steps_per_s: dep.particle_steps as f64 / dep.wall_time.max(1e-9),
        packed_particle_steps_per_s: if spec.run.extra_steps > 0 {
            (spec.run.extra_steps * e.len() as u64) as f64 / dep.extra_wall_time.max(1e-9)
        } else {
            0.0
        },
        extra_steps: spec.run.extra_steps,
        threads: rayon::current_num_threads(),
        rebuilds: e.rebuilds(),
        breaks: e.breaks(),
        frozen: dep.frozen,
    })
}

/// Run the deposition study `spec` and write its files into `out`; `prov` heads every
/// file; `progress` shows a progress bar. Returns the summary.
pub fn run_packing(spec: &PackingSpec, out: &OutputDir, prov: &Provenance, progress: bool) -> Result<PackingSummary> {
    let dep = deposit(spec, progress)?;
    let sum = summarize(spec, &dep)?;
    write_outputs(&dep, &sum, out, prov)?;
    Ok(sum)
}

/// Write the files of a finished run.
pub fn write_outputs(dep: &Deposit, sum: &PackingSummary, out: &OutputDir, prov: &Provenance) -> Result<()> {
    let e = &dep.engine;
    let st = &sum.structure;
    let (pp, pw) = e.contact_numbers();
    let rows: Vec<Vec<f64>> = (0..e.len())
        .map(|i| {
            vec![
                i as f64,
                e.position(i).x,
                e.position(i).y,
                e.position(i).z,
                e.radius(i),
                pp[i] as f64,
                pw[i] as f64,
                st.local_fraction[i],
                st.in_slab[i] as u8 as f64,
            ]
        })
        .collect();
    out.write(
        "particles.csv",
        table::render(
            Some(prov),
            &["id", "x", "y", "z", "radius", "contacts", "wall_contacts", "local_packing_fraction", "in_slab"],
            &rows,
        )
        .as_bytes(),
    )?;
    #[derive(Serialize)]
    struct Json<'a> {
        provenance: &'a Provenance,
        #[serde(flatten)]
        summary: &'a PackingSummary,
    }
    out.write_json("summary.json", &Json { provenance: prov, summary: sum })?;
    let cn: Vec<Vec<f64>> = st.contact_distribution.iter().enumerate().map(|(k, f)| vec![k as f64, *f]).collect();
    out.write("contact_number_distribution.csv", table::render(Some(prov), &["contacts", "fraction"], &cn).as_bytes())?;
    let lf: Vec<Vec<f64>> = st
        .local_fraction_hist
        .iter()
        .enumerate()
        .map(|(k, f)| vec![st.local_fraction_edges[k], st.local_fraction_edges[k + 1], *f])
        .collect();
    out.write(
        "local_packing_fraction_distribution.csv",
        table::render(Some(prov), &["bin_lo", "bin_hi", "fraction"], &lf).as_bytes(),
    )?;
    let edges: Vec<f64> = (0..=st.contact_distribution.len()).map(|k| k as f64 - 0.5).collect();
    out.write(
        "contact_number_distribution.svg",
        histogram_svg(
            "Contact number (bulk slab)",
            "contacts per particle",
            &edges,
            &st.contact_distribution,
            Some(prov),
        )?
        .as_bytes(),
    )?;
    out.write(
        "local_packing_fraction_distribution.svg",
        histogram_svg(
            "Local packing fraction (Voronoi, bulk slab)",
            "V_p / V_cell",
            &st.local_fraction_edges,
            &st.local_fraction_hist,
            Some(prov),
        )?
        .as_bytes(),
    )?;
    let w = e.config().width;
    let mut xyz = format!(
        "{}\nLattice=\"{w} 0 0 0 {w} 0 0 0 {}\" Properties=species:S:1:pos:R:3:radius:R:1:contacts:I:1:local_packing_fraction:R:1 pbc=\"T T F\"\n",
        e.len(),
        st.top + 2.0 * e.config().particle.radius
    );
    for (i, x) in e.positions().iter().enumerate() {
        xyz.push_str(&format!("P {} {} {} {} {} {}\n", x.x, x.y, x.z, e.radius(i), pp[i], st.local_fraction[i]));
    }
    out.write("packing.xyz", xyz.as_bytes())?;
    Ok(())
}
