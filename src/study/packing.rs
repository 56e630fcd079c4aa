//! The packing study kind (`kind = "packing"`): one deposition of the `[particle]`,
//! `[partner]`, `[contact]`, `[deposition]`, `[run]`, `[structure]` sections, its
//! structure, and the files: `particles.csv`, `summary.json`,
//! `contact_number_distribution.csv`, `local_packing_fraction_distribution.csv`,
//! their SVG histograms, and `packing.xyz` (extended XYZ) of the final packing.

use super::file::StudyFile;
use super::interface::{RunOptions, Study, StudyOutcome};
use super::shared::{check_size, packing_contact_options};
use crate::error::Result;
use crate::io::{table, OutputDir, Provenance};
use crate::observe::Observer;
use crate::report::bars::histogram_svg;
use crate::scene::packing::{deposit, summarize, Deposit, PackingSummary, PlannedPacking};
use serde::Serialize;
use std::path::PathBuf;

/// The packing study file (it lives in [`shared`](super::shared): other kinds read it too).
pub use super::shared::PackingStudy;

/// A checked packing study.
pub struct PackingPlan {
    name: String,
    /// The scene, checked once (the real set when planned, a reduced one when it runs).
    cfg: PlannedPacking,
    /// The adhesion number of the real set (the label, model.md §7).
    real_ad: f64,
    prov: Provenance,
}

/// Plan a packing study file.
pub fn plan(file: &StudyFile, opts: &RunOptions) -> Result<Box<dyn Study>> {
    let s: PackingStudy = file.parse()?;
    let (cfg, reduced, real_ad) = s.planned()?;
    check_size(&cfg, 1, opts)?;
    let mut options = packing_contact_options(&cfg);
    if let Some(r) = reduced {
        options["reduction"] =
            serde_json::to_value(&r).map_err(|e| crate::Error::Input(format!("reduction record: {e}")))?;
    }
    let prov = file.provenance(options, vec![cfg.deposition.seed])?;
    Ok(Box::new(PackingPlan { name: s.name, cfg, real_ad, prov }))
}

impl Study for PackingPlan {
    fn work(&self) -> super::work::Work {
        let mut w = super::work::Work::named(format!("1 deposition of {} spheres", self.cfg.deposition.count));
        w.add_depositions(&self.cfg, 1);
        w.memory = self.cfg.deposition.count as f64 * super::budget::BYTES_PER_PARTICLE;
        w
    }

    fn run(&self, out: &OutputDir, obs: &dyn Observer) -> Result<StudyOutcome> {
        let dep = deposit(&self.cfg, obs)?;
        let short = |what: &str| {
            format!(
                "the deposition ended early: {what}; raise run.max_time (or set run.allow_unsettled = true to accept such a bed)"
            )
        };
        let mut sum = match summarize(&self.cfg, &dep) {
            Ok(s) => s,
            // A bed cut short may be too thin to analyse: say why it is thin.
            Err(e) if dep.engine.len() < self.cfg.deposition.count || !dep.settled => {
                return Err(crate::Error::Scene(short(&format!(
                    "{} of {} particles injected and the bed not settled by run.max_time = {:e} s, so no structure could be analysed ({e})",
                    dep.engine.len(),
                    self.cfg.deposition.count,
                    self.cfg.max_time()
                ))))
            }
            Err(e) => return Err(e),
        };
        sum.label_real(self.real_ad);
        write_outputs(&self.name, &dep, &sum, out, &self.prov)?;
        if let Some(what) = sum.shortfall(self.cfg.max_time()) {
            if !self.cfg.run.allow_unsettled {
                return Err(crate::Error::Scene(format!(
                    "{} (results written to {}/, summary.json: settled = false)",
                    short(&what),
                    out.path().display()
                )));
            }
        }
        let mut files: Vec<PathBuf> = std::fs::read_dir(out.path())
            .map_err(|e| crate::Error::io(format!("cannot list {}", out.path().display()), e))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.is_file())
            .collect();
        files.sort();
        let st = &sum.structure;
        let summary = format!(
            "{} particles, Ad = {:.4}{}: packing fraction {:.4}, coordination number {:.3} ({:.3} without rattlers), {} steps ({:.3e} particle-steps) in {:.1} s ({:.3e} particle-steps/s){}",
            sum.count,
            sum.adhesion_number,
            sum.adhesion_number_reduced.map(|a| format!(" (reduced set: {a:.4})")).unwrap_or_default(),
            st.packing_fraction,
            st.coordination_number,
            st.coordination_number_no_rattlers,
            sum.steps,
            sum.particle_steps as f64,
            sum.wall_time,
            sum.particle_steps_per_s,
            sum.shortfall(self.cfg.max_time()).map(|w| format!("; {w}")).unwrap_or_default()
        );
        Ok(StudyOutcome { output: out.path().to_path_buf(), files, summary, warnings: vec![] })
    }
}

/// Write the files of a finished run.
pub fn write_outputs(
    name: &str,
    dep: &Deposit,
    sum: &PackingSummary,
    out: &OutputDir,
    prov: &Provenance,
) -> Result<()> {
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
        name: &'a str,
        #[serde(flatten)]
        summary: &'a PackingSummary,
    }
    out.write_json("summary.json", &Json { provenance: prov, name, summary: sum })?;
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
            "contacts per particle [-]",
            "fraction of particles [-]",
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
            "local packing fraction V_p / V_cell [-]",
            "fraction of particles [-]",
            &st.local_fraction_edges,
            &st.local_fraction_hist,
            Some(prov),
        )?
        .as_bytes(),
    )?;
    let w = e.config().width;
    let mut xyz = format!(
        "{}\nLattice=\"{w} 0 0 0 {w} 0 0 0 {}\" Properties=species:S:1:pos:R:3:radius:R:1:contacts:I:1:local_packing_fraction:R:1 pbc=\"T T F\" jkrdem_provenance=\"{}\"\n",
        e.len(),
        st.top + 2.0 * e.config().particle.radius,
        // Extended XYZ: a quoted value, inner quotes escaped.
        prov.one_line().replace('\\', "\\\\").replace('"', "\\\"")
    );
    for (i, x) in e.positions().iter().enumerate() {
        xyz.push_str(&format!("P {} {} {} {} {} {}\n", x.x, x.y, x.z, e.radius(i), pp[i], st.local_fraction[i]));
    }
    out.write("packing.xyz", xyz.as_bytes())?;
    Ok(())
}
