//! `jkrdem check STUDY.toml`: a study file parsed, checked and planned as `run` would,
//! with nothing run, created or written; what it will cost ([`Work`]) and where its
//! results would go.

use super::interface::RunOptions;
use super::kind::plan_only;
use super::work::{impact_rate, packing_rate, Work};
use crate::error::{Error, Result};
use std::path::Path;

/// What `check` found: the report, and the refusal of the output folder if `run`
/// would refuse it (the inputs themselves passed).
#[derive(Debug)]
pub struct CheckReport {
    /// The lines to print.
    pub text: String,
    /// The work estimate.
    pub work: Work,
    /// Estimated wall time on this machine \[s\], if a rate could be measured.
    pub wall_time: Option<f64>,
    /// Why `run` would refuse the output folder, if it would.
    pub refusal: Option<Error>,
}

/// A count in short scientific form (`4.63e8`), plain below 1e5.
fn short(x: f64) -> String {
    if x.abs() < 1e5 {
        format!("{}", x.round())
    } else {
        format!("{x:.2e}")
    }
}

/// Bytes as KiB, MiB or GiB.
fn bytes(b: f64) -> String {
    let units = [("GiB", 1024f64.powi(3)), ("MiB", 1024f64.powi(2)), ("KiB", 1024.0)];
    for (u, s) in units {
        if b >= s {
            return format!("{:.1} {u}", b / s);
        }
    }
    format!("{b:.0} bytes")
}

/// Seconds in words: `42 s`, `12 min`, `3.4 h`.
fn duration(s: f64) -> String {
    if s < 1.0 {
        "under a second".into()
    } else if s < 120.0 {
        format!("about {s:.0} s")
    } else if s < 7200.0 {
        format!("about {:.0} min", s / 60.0)
    } else {
        format!("about {:.1} h", s / 3600.0)
    }
}

/// Check the study file at `path` with the options of a run (`opts`: output folder,
/// `--overwrite`, memory limit): read, validate and plan it, estimate its work and its
/// wall time on this machine (the engine's throughput measured on the study's own
/// material in well under a second), and say what would happen to the output folder.
/// Nothing is created or written. An input error is the `Err`; a folder that `run`
/// would refuse is [`CheckReport::refusal`].
pub fn check_study(path: &Path, opts: &RunOptions) -> Result<CheckReport> {
    let (file, study) = plan_only(path, opts)?;
    let work = study.work();
    let threads = rayon::current_num_threads();
    let mut lines = vec![
        format!("{}: valid", path.display()),
        format!("kind: {}, name: {}", file.kind, file.name),
        format!("work: {}", work.what),
    ];
    let mut wall = 0.0;
    let mut measured = true;
    if work.impacts > 0 {
        lines.push(format!("  impacts: {}", short(work.impacts as f64)));
        match impact_rate() {
            Ok(rate) => wall += work.impacts as f64 / (rate * threads as f64),
            Err(_) => measured = false,
        }
    }
    if work.depositions > 0 {
        lines.push(format!(
            "  depositions: {}, about {} particle-steps (cost law, docs/performance.md); at most {} if every one ran to run.max_time",
            work.depositions,
            short(work.particle_steps),
            short(work.particle_steps_max)
        ));
        // One deposition runs on a team of up to the engine's parts; several run side by side.
        let side = if work.depositions == 1 {
            threads.min(crate::dem::PARTITIONS)
        } else {
            threads.min(work.depositions as usize)
        };
        match work.scene.as_ref().map(packing_rate) {
            Some(Ok(rate)) => {
                wall += work.particle_steps / (rate * side as f64);
                lines.push(format!(
                    "  measured now: {} particle-steps/s on one thread on this study's material (a stack of spheres in contact), taken as {side} thread(s) at that rate",
                    short(rate)
                ));
            }
            Some(Err(e)) => {
                measured = false;
                lines.push(format!("  throughput not measured: {e}"));
            }
            None => measured = false,
        }
    }
    let wall_time = (measured && (work.impacts > 0 || work.depositions > 0)).then_some(wall);
    match wall_time {
        Some(w) => lines.push(format!(
            "expected wall time: {} on this machine ({threads} thread(s); an estimate{})",
            duration(w),
            if work.depositions > 0 {
                ": the steps of a deposition vary about 2x from seed to seed, and a shared machine's throughput drifts"
            } else {
                ""
            }
        )),
        None if work.impacts == 0 && work.depositions == 0 => {
            lines.push("expected wall time: not estimated for this kind (docs/performance.md lists the measured times of the shipped studies)".into())
        }
        None => lines.push("expected wall time: not estimated (the throughput could not be measured)".into()),
    }
    lines.push(format!(
        "memory: about {} (limit {}; --max-memory raises it)",
        bytes(work.memory),
        bytes(opts.budget.max_memory)
    ));
    let dir = file.output_dir(opts.output.as_deref());
    let refusal = match crate::io::output_status(&dir, &file.kind, &file.name, opts.overwrite) {
        Ok(s) => {
            lines.push(format!("output folder: {}: {s}", dir.display()));
            None
        }
        Err(e) => {
            lines.push(format!("output folder: {}: refused", dir.display()));
            Some(e)
        }
    };
    let mut text = lines.join("\n");
    text.push('\n');
    Ok(CheckReport { text, work, wall_time, refusal })
}
