//! The packing scene of a reduction study: every law and factor over the seeds against
//! the real depositions (runs in [`super::depositions`]), the answer per law,
//! and the packing time-step sweep.

use super::depositions::{compare, run_observed, PackingComparison, PackingRow, PackingRun, PackingScene};
use super::{answer_line, Common, Part};
use crate::contact::reduction::ReductionLaw;
use crate::error::Result;
use crate::io::{table, Provenance};
use crate::observe::Observer;
use crate::report::chart::{Chart, Series, Style};
use crate::report::ticks;
use crate::study::resume::{Depositions, Job};
use serde::Serialize;
use serde_json::json;

/// The answer of the packing scene for one law.
#[derive(Debug, Clone, Serialize)]
pub struct PackingAnswer {
    /// Law name.
    pub law: &'static str,
    /// Smallest tested lambda such that it and every larger tested lambda keep the packing
    /// fraction and coordination number within the tolerance (in real seed-to-seed sd),
    /// the final overlaps within the limit, and every run settled.
    pub smallest_lambda: Option<f64>,
    /// Measured speed-up in steps there.
    pub speedup_steps: Option<f64>,
    /// The first failing lambda and why.
    pub first_failure: Option<(f64, String)>,
}

/// The packing answer per law (rows per law in decreasing lambda).
pub fn packing_answer(
    rows: &[super::depositions::PackingRow],
    laws: &[ReductionLaw],
    tol: f64,
    overlap_limit: f64,
) -> Vec<PackingAnswer> {
    laws.iter()
        .map(|l| {
            let (mut best, mut fail) = (None, None);
            for r in rows.iter().filter(|r| r.law == l.name() && r.lambda < 1.0) {
                let why = if !r.settled {
                    Some("a run did not settle".to_string())
                } else if r.error_packing_fraction.is_nan() || r.error_packing_fraction > tol {
                    Some(format!("packing fraction off by {:.2} sd > {tol}", r.error_packing_fraction))
                } else if r.error_coordination.is_nan() || r.error_coordination > tol {
                    Some(format!("coordination number off by {:.2} sd > {tol}", r.error_coordination))
                } else if r.max_relative_overlap > overlap_limit {
                    Some(format!("overlap/radius {:.4} > limit {overlap_limit}", r.max_relative_overlap))
                } else {
                    None
                };
                match why {
                    None => best = Some((r.lambda, r.speedup_steps)),
                    Some(w) => {
                        fail = Some((r.lambda, w));
                        break;
                    }
                }
            }
            PackingAnswer {
                law: l.name(),
                smallest_lambda: best.map(|b| b.0),
                speedup_steps: best.map(|b| b.1),
                first_failure: fail,
            }
        })
        .collect()
}

/// One point of the packing time-step sweep.
#[derive(Debug, Clone, Serialize)]
pub struct PackingStability {
    /// Time-step factor `f_c`.
    pub time_step_factor: f64,
    /// Packing fraction and coordination number, if the run succeeded.
    pub result: Option<(f64, f64)>,
    /// Steps, if it succeeded.
    pub steps: Option<u64>,
    /// The engine's diagnosis, if it failed.
    pub failure: Option<String>,
}

/// The packing scene: every law and factor over the seeds, against the real runs, and
/// the time-step sweep; every finished deposition kept in `dir`'s `depositions.csv`.
pub(super) fn packing_part(
    scene: &super::depositions::PackingScene,
    c: &Common,
    factors: &[f64],
    dir: &std::path::Path,
    prov: &Provenance,
    obs: &dyn Observer,
) -> Result<Part> {
    let store = Depositions::<PackingRun>::open(dir, &prov.csv_comment(), &super::depositions::PARAMS)?;
    let (compared, stab) = store.conclude(packing_runs(scene, c, factors, &store, obs))?;
    let rows: Vec<super::depositions::PackingRow> = compared.iter().map(|r| r.row.clone()).collect();
    let answer = packing_answer(&rows, &c.laws, c.packing_tolerance, c.overlap_limit);
    let csv = table::render_records(Some(prov), &rows)?;
    let mut files = vec![("reduce_packing.csv".to_string(), csv.into_bytes())];
    const FLOOR: f64 = 1e-3;
    let err = |r: &PackingRow| r.error_packing_fraction.max(r.error_coordination).max(FLOOR);
    let mut series: Vec<Series> = c
        .laws
        .iter()
        .map(|l| {
            let mine: Vec<&PackingRow> = rows.iter().filter(|r| r.law == l.name() && r.lambda < 1.0).collect();
            Series::new(l.name(), mine.iter().map(|r| (r.speedup_steps, err(r))).collect(), Style::LinePoints)
                .with_point_labels(mine.iter().map(|r| format!("lambda {}", ticks::log(r.lambda))).collect())
        })
        .collect();
    series.push(Series::hline(format!("tolerance {} sd", c.packing_tolerance), c.packing_tolerance));
    let flagged: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.lambda < 1.0 && (r.max_relative_overlap > c.overlap_limit || !r.settled))
        .map(|r| (r.speedup_steps, err(r)))
        .collect();
    series.extend(Series::flags(format!("fails: overlap > {} radius or not settled", c.overlap_limit), flagged));
    let chart = Chart::log_log(
        format!("Packings: error against measured speed-up (errors below {FLOOR} drawn at {FLOOR})"),
        "speed-up in steps, real / reduced [-]",
        "max(|d phi|, |d Z|) / real seed-to-seed sd [-]",
        series,
    );
    files.push(("tradeoff_packing.svg".into(), chart.to_svg(Some(prov))?.into_bytes()));

    if let Some(first) = stab.first().and_then(|s| s.result) {
        // The reference run (smallest f_c) is not a point of its own error curve.
        let pts: Vec<(f64, f64)> = stab
            .iter()
            .skip(1)
            .filter_map(|s| s.result.map(|(p, _)| (s.time_step_factor, (p - first.0).abs().max(1e-6))))
            .collect();
        let mut series = vec![Series::new("|phi - phi(smallest f_c)|", pts, Style::LinePoints)];
        let failed = stab.iter().find(|s| s.failure.is_some());
        if let Some(f) = failed {
            series.push(Series::vline(format!("engine failure at f_c = {}", f.time_step_factor), f.time_step_factor));
        }
        let title = format!(
            "Packing: error against time-step factor{}",
            if failed.is_some() { ", up to failure" } else { " (no failure in the swept range)" }
        );
        let chart = Chart::log_log(
            title,
            "time-step factor f_c = dt / t_c [-]",
            "|d phi| (below 1e-6 drawn at 1e-6) [-]",
            series,
        );
        files.push(("stability_packing.svg".into(), chart.to_svg(Some(prov))?.into_bytes()));
    }
    let text = answer
        .iter()
        .map(|a| answer_line(a.law, a.smallest_lambda, a.speedup_steps, " in steps", &a.first_failure))
        .collect::<Vec<_>>()
        .join("\n")
        + &format!("\n({})", store.account())
        + &format!("\nnote: {}", scene_note(scene));
    let (reused, ran) = store.counts();
    let json = json!({
        "resumed": {"store": crate::study::resume::STORE, "depositions_run": ran, "depositions_reused": reused},
        "tolerance_sd": c.packing_tolerance,
        "overlap_limit": c.overlap_limit,
        "seeds": scene.seeds,
        "rows": compared,
        "answer": answer,
        "note": scene_note(scene),
        "stability": stab,
    });
    Ok(Part { files, json, text, answers: None })
}

/// The depositions of the packing scene: the comparison of every law and factor, and
/// the time-step sweep on the real-property deposition (first seed), up to the
/// engine's failure (a failed run is not stored: a rerun runs it again).
fn packing_runs(
    scene: &PackingScene,
    c: &Common,
    factors: &[f64],
    store: &Depositions<PackingRun>,
    obs: &dyn Observer,
) -> Result<(Vec<PackingComparison>, Vec<PackingStability>)> {
    let compared = compare(scene, &c.laws, &c.lambdas, store, obs)?;
    let mut stab = Vec::new();
    let mut fs = factors.to_vec();
    fs.sort_by(f64::total_cmp);
    let real = scene.real();
    obs.begin("time-step factors", fs.len() as u64);
    let describe = |j: &Job, r: &PackingRun| format!("f_c = {:e}: phi {:.4}", j.params[1], r.packing_fraction);
    for f in fs {
        let mut sc = scene.clone();
        sc.base.run.time_step_factor = f;
        let job = sc.job(&real, 1.0, 0, 0)?;
        match store.run(&[job], obs, &|j, inner| run_observed(&sc, &real, j.seed, inner), &describe) {
            Ok(r) => stab.push(PackingStability {
                time_step_factor: f,
                result: Some((r[0].packing_fraction, r[0].coordination_number)),
                steps: Some(r[0].steps),
                failure: None,
            }),
            Err(e) => {
                let m = e.failure().ok_or(e)?;
                stab.push(PackingStability { time_step_factor: f, result: None, steps: None, failure: Some(m) });
                obs.advance(1);
                break;
            }
        }
    }
    obs.finish();
    Ok((compared, stab))
}

/// What a packing answer depends on, for the printed summary and `reduce.json`: this
/// scene (a falling cloud or a stream, its volume fraction, bed size, seeds) and what
/// docs/reduction.md records for the other regime, so that the answer of a small or
/// dense scene is not read as the tool's general one.
fn scene_note(scene: &PackingScene) -> String {
    let d = &scene.base.deposition;
    let n = scene.seeds.len();
    let what = match d.cloud_fraction {
        Some(f) => format!(
            "a dense cloud of {} spheres at volume fraction {f}, falling at {} m/s (box {} diameters), {n} seeds. \
             A cloud lands as one body and compacts its bottom layers with a force set by its momentum, not by \
             F_C: on the shipped cloud (reduce_packing_quick) every tested law failed at lambda = 1e-2",
            d.count, d.velocity, d.box_width
        ),
        None => format!(
            "a stream of {} spheres at volume fraction {}, arriving at {} m/s (box {} diameters), {n} seeds. \
             A reduction holds where arrivals are rare on the bed's time scale: on a dense stream (volume \
             fraction 0.3, 200 spheres, five seeds) fast_limits was off by 4.3 sd already at lambda = 1e-1",
            d.count, d.stream_fraction, d.velocity, d.box_width
        ),
    };
    let seeds = if n < 8 {
        format!(
            "; with {n} seeds the real runs' spread is itself uncertain (four seeds moved fast's margin at 1e-2 by \
             about 1 sd between two realisations of the same study)"
        )
    } else {
        String::new()
    };
    format!(
        "this answer holds for its scene: {what}{seeds}. The 'fast down to 1e-3' result is for the dilute stream \
         of studies/reduce_packing.toml (200 spheres, volume fraction 0.03, 8 seeds); docs/reduction.md, \
         'Packings: what was measured'."
    )
}

#[cfg(test)]
mod note_tests {
    use super::*;
    use crate::study::reduce::ReduceStudy;

    fn scene(file: &str) -> PackingScene {
        let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("studies").join(file);
        let study: ReduceStudy = crate::study::file::load(&path).unwrap().parse().unwrap();
        study.packing_scene().unwrap().unwrap()
    }

    /// The quick study's note says it is a small dense cloud with three seeds and where
    /// the 1e-3 result holds; the full study's note calls its scene a stream.
    #[test]
    fn the_note_names_the_scene_and_where_the_1e3_result_holds() {
        let quick = scene_note(&scene("reduce_packing_quick.toml"));
        for s in ["dense cloud of 150 spheres", "volume fraction 0.25", "3 seeds", "studies/reduce_packing.toml"] {
            assert!(quick.contains(s), "{s}: {quick}");
        }
        let full = scene_note(&scene("reduce_packing.toml"));
        assert!(full.contains("a stream of 200 spheres at volume fraction 0.03") && full.contains("8 seeds"), "{full}");
        assert!(!full.contains("spread is itself uncertain"), "eight seeds: {full}");
    }
}
