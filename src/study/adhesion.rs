//! The adhesion sweep (`kind = "adhesion_sweep"`): the packing fraction and the
//! coordination number against the adhesion number `Ad = gamma / (rho U0^2 r)`
//! (model.md §7), the headline result of the adhesive-packing literature.
//!
//! The file is a packing study (`[particle]`, `[partner]`, `[contact]` without
//! `surface_energy`, `[deposition]`, `[run]`, `[structure]`, optional `[reduction]`)
//! plus a `[sweep]`: at each adhesion number the surface energy is
//! `gamma = Ad rho U0^2 r` (the real set's, before any reduction), or with
//! `set_by = "velocity"` the injection speed is `U0 = sqrt(gamma / (Ad rho r))` at the
//! file's surface energy (the material fixed, the impact speed swept), and the
//! deposition runs once per seed. Output folder: `runs.csv` (one row per deposition),
//! `summary.json` (per adhesion number: mean, sd and 95% interval of the mean of the
//! packing fraction and coordination number, cost) and two charts,
//! `packing_fraction_vs_ad.svg` and `coordination_number_vs_ad.svg`.
//!
//! A deposition that forms no bed, or does not settle, is kept as a row with its
//! reason and no structure; the study fails (after writing everything) when an
//! adhesion number has no bed at all.
//!
//! Each finished deposition is kept in `depositions.csv` the moment it finishes
//! ([`super::resume`]): a rerun after Ctrl-C or a kill runs only the missing ones and
//! writes the results of an uninterrupted run.

use super::file::StudyFile;
use super::interface::{RunOptions, Study, StudyOutcome};
use super::resume::{self, count, Depositions, Job, Record};
use super::sections::PackingSections;
use super::shared::{check_size, packing_contact_options};
use super::store;
use crate::contact::reduction::Reduction;
use crate::error::{Error, InvalidParam, Result};
use crate::io::{table, OutputDir, Provenance};
use crate::observe::Observer;
use crate::report::chart::{Chart, Series, Style};
use crate::scene::packing::{deposit, summarize, PlannedPacking};
use serde::{Deserialize, Serialize};

/// `[sweep]` of an adhesion sweep.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSection {
    /// Adhesion numbers `Ad = gamma / (rho U0^2 r)` \[-\], each > 0 (at least one).
    pub adhesion_numbers: Vec<f64>,
    /// Depositions per adhesion number (seeds `deposition.seed`, `+1`, ...), in
    /// [1, 1000]. Default 3.
    #[serde(default = "d_seeds")]
    pub seeds: usize,
    /// What each adhesion number sets: `surface_energy` (default; `contact.surface_energy`
    /// absent, `deposition.velocity` fixed) or `velocity` (`contact.surface_energy`
    /// given, `deposition.velocity` absent).
    pub set_by: Option<String>,
}

fn d_seeds() -> usize {
    3
}

/// An adhesion-sweep study file: a packing study's sections, spelled as there, and
/// its `[sweep]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct AdhesionSweepFile {
    // `kind`, `name` and `output` are read by the file layer (`StudyFile`); named
    // here so that `deny_unknown_fields` takes them.
    #[allow(dead_code)]
    kind: String,
    #[allow(dead_code)]
    name: String,
    #[allow(dead_code)]
    output: Option<String>,
    particle: super::sections::ParticleSection,
    partner: Option<super::sections::PartnerSection>,
    contact: super::sections::ContactSection,
    deposition: crate::scene::packing::DepositionParams,
    run: Option<crate::scene::packing::RunParams>,
    structure: Option<crate::scene::packing::StructureParams>,
    reduction: Option<super::sections::ReductionSection>,
    sweep: SweepSection,
}

/// One planned point: its adhesion number and the deposition that runs (reduced if
/// the file asks).
#[derive(Debug, Clone)]
struct Point {
    ad: f64,
    /// Surface energy of the real set \[J/m^2\].
    gamma: f64,
    /// Injection speed `U0` \[m/s\].
    velocity: f64,
    /// The real set, checked when planned, or a reduced set, checked when it runs (its
    /// contact range is the reduction's).
    scene: PlannedPacking,
    /// Every input that sets the point's results (the store key's fingerprint).
    fingerprint: String,
}

/// One deposition of the sweep.
#[derive(Debug, Clone, Serialize)]
pub struct SweepRun {
    /// Adhesion number of the real set \[-\].
    pub adhesion_number: f64,
    /// Surface energy of the real set \[J/m^2\].
    pub surface_energy: f64,
    /// Injection speed `U0` \[m/s\].
    pub velocity: f64,
    /// Deposition seed.
    pub seed: u64,
    /// Bulk packing fraction (NaN without a bed).
    pub packing_fraction: f64,
    /// Mean coordination number (NaN without a bed).
    pub coordination_number: f64,
    /// Coordination number without rattlers (NaN without a bed).
    pub coordination_number_no_rattlers: f64,
    /// Geometric coordination number: neighbours within `structure.contact_gap` (NaN
    /// without a bed).
    pub coordination_number_gap: f64,
    /// Particles joined to the wall at the end.
    pub bed_particles: usize,
    /// Particles that escaped upward.
    pub escaped: usize,
    /// Whether the rest criterion was met.
    pub settled: bool,
    /// Time steps.
    pub steps: u64,
    /// Particle-steps (the work).
    pub particle_steps: u64,
    /// Wall time \[s\].
    pub wall_time_s: f64,
    /// Why the run gave no structure ("" when it did).
    pub failure: String,
}

/// Statistics at one adhesion number, over the runs that formed a settled bed.
#[derive(Debug, Clone, Serialize)]
pub struct SweepPoint {
    /// Adhesion number \[-\].
    pub adhesion_number: f64,
    /// Runs with a settled bed / runs.
    pub beds: usize,
    /// Runs.
    pub runs: usize,
    /// Mean, sd and 95% Student-t interval of the mean of the packing fraction.
    pub packing_fraction: Moments,
    /// The same for the coordination number.
    pub coordination_number: Moments,
    /// The same for the geometric coordination number (`structure.contact_gap`).
    pub coordination_number_gap: Moments,
    /// Mean particle-steps of one deposition.
    pub particle_steps: f64,
    /// Mean wall time of one deposition \[s\].
    pub wall_time_s: f64,
}

/// Mean, standard deviation and the 95% interval of the mean.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Moments {
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation (NaN for one value).
    pub sd: f64,
    /// `mean -+ t_{0.975, n-1} sd / sqrt(n)` (NaN for one value).
    pub ci95: [f64; 2],
}

impl Moments {
    /// The moments of `x` (at least one value; NaN entries where undefined).
    ///
    /// ```
    /// use jkrdem::study::adhesion::Moments;
    /// let m = Moments::of(&[1.0, 2.0, 3.0]);
    /// assert_eq!(m.mean, 2.0);
    /// assert_eq!(m.sd, 1.0);
    /// // t_{0.975, 2} = 4.303: 2 -+ 4.303 / sqrt(3).
    /// assert!((m.ci95[1] - (2.0 + 4.3027 / 3f64.sqrt())).abs() < 1e-3);
    /// ```
    pub fn of(x: &[f64]) -> Self {
        use statrs::distribution::{ContinuousCDF, StudentsT};
        let n = x.len();
        let mean = x.iter().sum::<f64>() / n as f64;
        if n < 2 {
            return Self { mean, sd: f64::NAN, ci95: [f64::NAN; 2] };
        }
        let sd = (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt();
        let t = StudentsT::new(0.0, 1.0, (n - 1) as f64).map(|d| d.inverse_cdf(0.975)).unwrap_or(f64::NAN);
        let h = t * sd / (n as f64).sqrt();
        Self { mean, sd, ci95: [mean - h, mean + h] }
    }
}

/// A checked adhesion sweep.
pub struct AdhesionPlan {
    points: Vec<Point>,
    seeds: Vec<u64>,
    prov: Provenance,
}

/// Plan an adhesion sweep: every point's deposition is built and checked.
pub fn plan(file: &StudyFile, opts: &RunOptions) -> Result<Box<dyn Study>> {
    let f: AdhesionSweepFile = file.parse()?;
    let p = &f;
    let by_velocity = match f.sweep.set_by.as_deref().unwrap_or("surface_energy") {
        "surface_energy" => false,
        "velocity" => true,
        v => return Err(InvalidParam::new("sweep.set_by", v, "surface_energy or velocity").into()),
    };
    let velocity_given = file.table.get("deposition").and_then(|d| d.get("velocity")).is_some();
    match (by_velocity, p.contact.surface_energy) {
        (false, Some(g)) => return Err(InvalidParam::new(
            "contact.surface_energy",
            g,
            "absent: the sweep sets it from sweep.adhesion_numbers (gamma = Ad rho U0^2 r; or set_by = \"velocity\")",
        )
        .into()),
        (true, None) => {
            return Err(InvalidParam::new(
                "contact.surface_energy",
                "absent",
                "> 0 with sweep.set_by = \"velocity\" (each Ad sets U0 = sqrt(gamma / (Ad rho r)))",
            )
            .into())
        }
        (true, Some(g)) if !(g.is_finite() && g > 0.0) => {
            return Err(InvalidParam::new(
                "contact.surface_energy",
                g,
                "> 0 with sweep.set_by = \"velocity\": it needs adhesion (each Ad sets U0 = sqrt(gamma / (Ad rho r)), and Ad = 0 has no packing law)",
            )
            .into())
        }
        (true, Some(_)) if velocity_given => {
            return Err(InvalidParam::new(
                "deposition.velocity",
                p.deposition.velocity,
                "absent with sweep.set_by = \"velocity\" (each adhesion number sets it)",
            )
            .into())
        }
        _ => {}
    }
    if let Some(g) = p.partner.as_ref().and_then(|w| w.surface_energy) {
        return Err(InvalidParam::new(
            "partner.surface_energy",
            g,
            "absent: in an adhesion sweep the wall's surface energy is the particles'",
        )
        .into());
    }
    let ads = &f.sweep.adhesion_numbers;
    if ads.is_empty() {
        return Err(InvalidParam::new("sweep.adhesion_numbers", "[]", "at least one value > 0").into());
    }
    if let Some(a) = ads.iter().find(|a| !(a.is_finite() && **a > 0.0)) {
        return Err(InvalidParam::new("sweep.adhesion_numbers", a, "> 0").into());
    }
    crate::error::check::distinct("sweep.adhesion_numbers", ads)?;
    if !(1..=1000).contains(&f.sweep.seeds) {
        return Err(InvalidParam::new("sweep.seeds", f.sweep.seeds, "in [1, 1000]").into());
    }
    // The scene of the file once; each point sets its surface energy and speed on it
    // (the file's contact.surface_energy, given with set_by = "velocity", is taken below).
    let base = PackingSections {
        particle: &p.particle,
        partner: p.partner.as_ref(),
        contact: &p.contact,
        deposition: &p.deposition,
        run: p.run.as_ref(),
        structure: p.structure.as_ref(),
    }
    .assemble(Some(0.0))?;
    let (rho, r) = (p.particle.density, p.particle.radius);
    let points = ads
        .iter()
        .map(|&ad| {
            // Ad = gamma / (rho U0^2 r), solved for the swept quantity.
            let (gamma, u0) = match p.contact.surface_energy.filter(|_| by_velocity) {
                Some(g) => (g, (g / (ad * rho * r)).sqrt()),
                None => (ad * rho * p.deposition.velocity.powi(2) * r, p.deposition.velocity),
            };
            let mut real = base.clone();
            real.surface_energy = gamma;
            real.deposition.velocity = u0;
            let real = real.check()?;
            let scene = match &p.reduction {
                None => PlannedPacking::Checked(real),
                Some(red) => {
                    let law = Reduction::new(red.law()?, red.lambda()?).map_err(|e| e.in_section("reduction"))?;
                    PlannedPacking::Unchecked(real.with_material(&law.apply(&real.material()).set))
                }
            };
            let cfg = scene.config();
            // The geometric count's gap is left out of the deposition's JSON, but it
            // sets a stored number here.
            let fingerprint =
                format!("{};contact_gap={}", resume::fingerprint("adhesion_sweep", cfg)?, cfg.structure.contact_gap);
            Ok(Point { ad, gamma, velocity: u0, scene, fingerprint })
        })
        .collect::<Result<Vec<_>>>()?;
    let threads = rayon::current_num_threads();
    check_size(points[0].scene.config(), threads, opts)?;
    let seeds: Vec<u64> = (0..f.sweep.seeds as u64).map(|k| p.deposition.seed.wrapping_add(k)).collect();
    let mut options = packing_contact_options(points[0].scene.config());
    options["adhesion_numbers"] = serde_json::json!(ads);
    let prov = file.provenance(options, seeds.clone())?;
    Ok(Box::new(AdhesionPlan { points, seeds, prov }))
}

/// The parameter columns of a sweep's rows in `depositions.csv`.
const PARAMS: [&str; 3] = ["adhesion_number", "surface_energy", "velocity"];

impl Record for SweepRun {
    fn observable_names() -> &'static [&'static str] {
        &[
            "packing_fraction",
            "coordination_number",
            "coordination_number_no_rattlers",
            "coordination_number_gap",
            "bed_particles",
            "escaped",
            "settled",
            "steps",
            "particle_steps",
            "wall_time_s",
        ]
    }

    fn tail_names() -> &'static [&'static str] {
        &["failure"]
    }

    fn observables(&self) -> Vec<f64> {
        vec![
            self.packing_fraction,
            self.coordination_number,
            self.coordination_number_no_rattlers,
            self.coordination_number_gap,
            self.bed_particles as f64,
            self.escaped as f64,
            self.settled as u8 as f64,
            self.steps as f64,
            self.particle_steps as f64,
            self.wall_time_s,
        ]
    }

    fn tail(&self) -> String {
        // A JSON string: quoted, its newlines escaped.
        serde_json::Value::String(self.failure.clone()).to_string()
    }

    fn from_stored(row: &store::Row, tail: &str) -> Option<Self> {
        let (p, o) = (&row.params, &row.observables);
        Some(Self {
            adhesion_number: p[0],
            surface_energy: p[1],
            velocity: p[2],
            seed: row.seed,
            packing_fraction: o[0],
            coordination_number: o[1],
            coordination_number_no_rattlers: o[2],
            coordination_number_gap: o[3],
            bed_particles: count(o[4])? as usize,
            escaped: count(o[5])? as usize,
            settled: match count(o[6])? {
                0 => false,
                1 => true,
                _ => return None,
            },
            steps: count(o[7])?,
            particle_steps: count(o[8])?,
            wall_time_s: o[9],
            failure: serde_json::from_str(tail).ok()?,
        })
    }
}

/// Run one deposition of the sweep (stopping when `obs` is cancelled); a run without
/// a settled bed is a row with its reason.
fn run_one(point: &Point, seed: u64, obs: &dyn Observer) -> Result<SweepRun> {
    // A reduced set is checked here, once, by the deposition.
    let cfg = point.scene.clone().with_seed(seed);
    let dep = deposit(&cfg, obs)?;
    let mut row = SweepRun {
        adhesion_number: point.ad,
        surface_energy: point.gamma,
        velocity: point.velocity,
        seed,
        packing_fraction: f64::NAN,
        coordination_number: f64::NAN,
        coordination_number_no_rattlers: f64::NAN,
        coordination_number_gap: f64::NAN,
        bed_particles: dep.bed.iter().filter(|&&b| b).count(),
        escaped: dep.escaped,
        settled: dep.settled,
        steps: dep.engine.steps(),
        particle_steps: dep.particle_steps,
        wall_time_s: dep.wall_time,
        failure: String::new(),
    };
    match summarize(&cfg, &dep) {
        Ok(sum) => {
            if let Some(why) = sum.shortfall(cfg.max_time()) {
                row.failure = why;
            } else {
                let st = &sum.structure;
                row.packing_fraction = st.packing_fraction;
                row.coordination_number = st.coordination_number;
                row.coordination_number_no_rattlers = st.coordination_number_no_rattlers;
                row.coordination_number_gap = st.coordination_number_gap;
            }
        }
        Err(e) => row.failure = e.failure().ok_or(e)?,
    }
    Ok(row)
}

/// The statistics of each adhesion number over its settled beds.
pub fn points(rows: &[SweepRun]) -> Vec<SweepPoint> {
    let mut ads: Vec<f64> = rows.iter().map(|r| r.adhesion_number).collect();
    ads.sort_by(f64::total_cmp);
    ads.dedup();
    ads.iter()
        .map(|&ad| {
            let at: Vec<&SweepRun> = rows.iter().filter(|r| r.adhesion_number == ad).collect();
            let ok: Vec<&&SweepRun> = at.iter().filter(|r| r.failure.is_empty()).collect();
            let phi: Vec<f64> = ok.iter().map(|r| r.packing_fraction).collect();
            let z: Vec<f64> = ok.iter().map(|r| r.coordination_number).collect();
            let zg: Vec<f64> = ok.iter().map(|r| r.coordination_number_gap).collect();
            let n = at.len() as f64;
            SweepPoint {
                adhesion_number: ad,
                beds: ok.len(),
                runs: at.len(),
                packing_fraction: Moments::of(&phi),
                coordination_number: Moments::of(&z),
                coordination_number_gap: Moments::of(&zg),
                particle_steps: at.iter().map(|r| r.particle_steps as f64).sum::<f64>() / n,
                wall_time_s: at.iter().map(|r| r.wall_time_s).sum::<f64>() / n,
            }
        })
        .collect()
}

/// A chart of one observable against Ad: every run, and the means with their 95% intervals.
fn chart(rows: &[SweepRun], pts: &[SweepPoint], phi: bool, prov: &Provenance) -> Result<String> {
    let (name, label) =
        if phi { ("packing fraction", "packing fraction phi [-]") } else { ("coordination number", "Z [-]") };
    let pick = |m: &SweepPoint| if phi { m.packing_fraction } else { m.coordination_number };
    let runs: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.failure.is_empty())
        .map(|r| (r.adhesion_number, if phi { r.packing_fraction } else { r.coordination_number }))
        .collect();
    let with_ci: Vec<&SweepPoint> = pts.iter().filter(|p| pick(p).ci95[0].is_finite()).collect();
    let mut series = vec![
        Series::new("each deposition", runs, Style::Points),
        Series::new(
            "mean (bars: 95% interval of the mean)",
            with_ci.iter().map(|p| (p.adhesion_number, pick(p).mean)).collect(),
            Style::ErrorBars,
        )
        .with_errors(with_ci.iter().map(|p| pick(p).ci95[1] - pick(p).mean).collect()),
    ];
    // The literature's limits (model.md §7): random close packing at small Ad, the
    // loosest adhesive packings reported at large Ad.
    if !phi {
        let with_gap: Vec<&SweepPoint> = pts.iter().filter(|p| p.coordination_number_gap.ci95[0].is_finite()).collect();
        series.push(
            Series::new(
                "geometric: neighbours within structure.contact_gap (mean, 95% interval)",
                with_gap.iter().map(|p| (p.adhesion_number, p.coordination_number_gap.mean)).collect(),
                Style::ErrorBars,
            )
            .with_errors(
                with_gap.iter().map(|p| p.coordination_number_gap.ci95[1] - p.coordination_number_gap.mean).collect(),
            ),
        );
    }
    if phi {
        series.push(Series::hline("random close packing, 0.64", 0.64));
        series.push(Series::hline("loosest reported adhesive packing, 0.135", 0.135));
    } else {
        series.push(Series::hline("random close packing, Z = 6", 6.0));
        series.push(Series::hline("loosest reported adhesive packing, Z = 2.11", 2.11));
    }
    let c = Chart {
        title: format!("The {name} against the adhesion number Ad = gamma / (rho U0^2 r)"),
        x_label: "adhesion number Ad [-]".into(),
        y_label: label.into(),
        log_x: true,
        log_y: false,
        series,
    };
    c.to_svg(Some(prov))
}

impl Study for AdhesionPlan {
    fn work(&self) -> super::work::Work {
        let n = self.points.len() * self.seeds.len();
        let mut w = super::work::Work::named(format!(
            "{} adhesion numbers x {} seeds = {n} depositions of {} spheres",
            self.points.len(),
            self.seeds.len(),
            self.points[0].scene.config().deposition.count
        ));
        for p in &self.points {
            w.add_depositions(&p.scene, self.seeds.len() as u64);
        }
        let copies = rayon::current_num_threads().min(n) as f64;
        w.memory = copies * self.points[0].scene.config().deposition.count as f64 * super::budget::BYTES_PER_PARTICLE;
        w
    }

    fn run(&self, out: &OutputDir, obs: &dyn Observer) -> Result<StudyOutcome> {
        let jobs: Vec<Job> = (self.points.iter().enumerate())
            .flat_map(|(i, p)| {
                self.seeds.iter().enumerate().map(move |(k, &seed)| {
                    Job::new(&p.fingerprint, &PARAMS, vec![p.ad, p.gamma, p.velocity], i, k, seed)
                })
            })
            .collect();
        let store = Depositions::<SweepRun>::open(out.path(), &self.prov.csv_comment(), &PARAMS)?;
        obs.begin("depositions", jobs.len() as u64);
        let describe = |j: &Job, r: &SweepRun| {
            let what = if r.failure.is_empty() {
                format!("phi {:.4}, Z {:.3}", r.packing_fraction, r.coordination_number)
            } else {
                "no settled bed".to_string()
            };
            format!("Ad = {:.3e}, seed {}: {what}", r.adhesion_number, j.seed)
        };
        let rows = store.run(&jobs, obs, &|j, inner| run_one(&self.points[j.sample], j.seed, inner), &describe);
        obs.finish();
        let rows = store.conclude(rows)?;
        let (reused, ran) = store.counts();
        let pts = points(&rows);
        let mut files = vec![out.write("runs.csv", table::render_records(Some(&self.prov), &rows)?.as_bytes())?];
        files.push(out.write_json(
            "summary.json",
            &serde_json::json!({
                "provenance": self.prov,
                "definition": "Ad = gamma / (rho U0^2 r), real-property gamma (model.md §7)",
                "seeds": self.seeds,
                "points": pts,
                "particle_steps": rows.iter().map(|r| r.particle_steps).sum::<u64>(),
                "wall_time_s": rows.iter().map(|r| r.wall_time_s).sum::<f64>(),
                "resumed": {"store": resume::STORE, "depositions_run": ran, "depositions_reused": reused},
            }),
        )?);
        files.push(out.write("packing_fraction_vs_ad.svg", chart(&rows, &pts, true, &self.prov)?.as_bytes())?);
        files.push(out.write("coordination_number_vs_ad.svg", chart(&rows, &pts, false, &self.prov)?.as_bytes())?);
        let warnings: Vec<String> = rows
            .iter()
            .filter(|r| !r.failure.is_empty())
            .map(|r| format!("Ad = {:.3e}, seed {}: {}", r.adhesion_number, r.seed, r.failure))
            .collect();
        if let Some(p) = pts.iter().find(|p| p.beds == 0) {
            return Err(Error::Scene(format!(
                "no settled bed at Ad = {:.3e} in {} deposition(s): {} (results written to {}/)",
                p.adhesion_number,
                p.runs,
                warnings.first().cloned().unwrap_or_default(),
                out.path().display()
            )));
        }
        let line: Vec<String> = pts
            .iter()
            .map(|p| {
                format!(
                    "Ad {:.3}: phi {:.3} Z {:.2}",
                    p.adhesion_number, p.packing_fraction.mean, p.coordination_number.mean
                )
            })
            .collect();
        let ps: u64 = rows.iter().map(|r| r.particle_steps).sum();
        Ok(StudyOutcome {
            output: out.path().to_path_buf(),
            files,
            summary: format!(
                "{} depositions ({}), {:.3e} particle-steps; {}",
                rows.len(),
                store.account(),
                ps as f64,
                line.join("; ")
            ),
            warnings,
        })
    }
}
