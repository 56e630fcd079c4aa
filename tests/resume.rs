//! Resume (issue 23, item 4): the adhesion sweep and the reduction study's packing scene
//! keep each finished deposition in `depositions.csv`; a rerun of a finished study runs
//! none, and a study stopped after its first deposition resumes to the rows of an
//! uninterrupted run, bit for bit on every observable.

mod common;

use jkrdem::observe::{Observer, Silent};
use jkrdem::study::{run_study, RunOptions};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("jkrdem-resume-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Counts what a study tells it; asks to stop once `stop_after` units were run.
struct Counting {
    advanced: AtomicU64,
    resumed: AtomicU64,
    stop_after: u64,
}

impl Counting {
    fn new(stop_after: u64) -> Self {
        Self { advanced: 0.into(), resumed: 0.into(), stop_after }
    }
}

impl Observer for Counting {
    fn advance(&self, n: u64) {
        self.advanced.fetch_add(n, Ordering::SeqCst);
    }
    fn resumed(&self, n: u64) {
        self.resumed.fetch_add(n, Ordering::SeqCst);
    }
    fn cancelled(&self) -> bool {
        self.advanced.load(Ordering::SeqCst) >= self.stop_after
    }
}

/// A sweep of 4 depositions of 150 spheres (2 adhesion numbers x 2 seeds).
fn sweep_text() -> String {
    let shipped =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/adhesion_sweep.toml")).unwrap();
    shipped
        .replace(
            "adhesion_numbers = [0.001, 0.003, 0.01, 0.03, 0.1, 0.3, 1.0, 3.0, 10.0, 30.0, 100.0]",
            "adhesion_numbers = [0.03, 10.0]",
        )
        .replace("seeds = 3", "seeds = 2")
        .replace("count = 1000", "count = 150")
        .replace("box_width = 8.0", "box_width = 5.0")
        + "\n[structure]\nbottom_margin = 1.0\ntop_margin = 1.0\n"
}

/// The data rows of a CSV (no comment lines), each split into fields, with the
/// columns named in `drop` removed.
fn rows(path: &Path, drop: &[&str]) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let keep: Vec<usize> = (0..header.len()).filter(|&i| !drop.contains(&header[i])).collect();
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            keep.iter().map(|&i| f[i].to_string()).collect()
        })
        .collect()
}

fn stored(dir: &Path) -> usize {
    std::fs::read_to_string(dir.join("depositions.csv"))
        .map_or(0, |t| t.lines().filter(|l| !l.starts_with('#') && !l.starts_with("key,")).count())
}

#[test]
fn adhesion_sweep_reruns_without_work_and_resumes_to_the_same_rows() {
    let dir = tmp("adh");
    let study = dir.join("s.toml");
    std::fs::write(&study, sweep_text()).unwrap();
    // A clean run through the binary.
    let clean = dir.join("clean");
    let run = || {
        std::process::Command::new(env!("CARGO_BIN_EXE_jkrdem"))
            .args(["run", study.to_str().unwrap(), "--output", clean.to_str().unwrap(), "--quiet"])
            .output()
            .unwrap()
    };
    let o = run();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("4 depositions run, 0 reused from depositions.csv"));
    assert_eq!(stored(&clean), 4);
    assert!(!clean.join("run_state.json").exists(), "a finished run leaves no state file");
    // The second run finds every deposition stored and runs none.
    let o = run();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("0 depositions run, 4 reused from depositions.csv"), "{out}");
    assert_eq!(stored(&clean), 4, "nothing appended");
    let obs = Counting::new(u64::MAX);
    run_study(&study, &RunOptions::into_dir(&clean), &obs).unwrap();
    assert_eq!((obs.advanced.load(Ordering::SeqCst), obs.resumed.load(Ordering::SeqCst)), (0, 4));

    // Interrupted after the first deposition (what Ctrl-C does), then resumed.
    let part = dir.join("part");
    let stop = Counting::new(1);
    let e = run_study(&study, &RunOptions::into_dir(&part), &stop).unwrap_err();
    assert!(matches!(e, jkrdem::Error::Cancelled), "{e}");
    let n = stored(&part);
    assert!((1..4).contains(&n), "{n} depositions stored");
    let state: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(part.join("run_state.json")).unwrap()).unwrap();
    assert_eq!(state["state"], "interrupted");
    assert!(state["message"].as_str().unwrap().contains("rerun the same command to resume"), "{state}");
    assert!(!part.join("runs.csv").exists());
    let resume = Counting::new(u64::MAX);
    let done = run_study(&study, &RunOptions::into_dir(&part), &resume).unwrap();
    assert_eq!(resume.resumed.load(Ordering::SeqCst), n as u64);
    assert_eq!(resume.advanced.load(Ordering::SeqCst), 4 - n as u64);
    assert!(done.summary.contains(&format!("{} depositions run, {n} reused", 4 - n)), "{}", done.summary);
    assert!(!part.join("run_state.json").exists());
    // The same rows as the uninterrupted run, every observable to the last digit
    // (only the wall times differ).
    let a = rows(&clean.join("runs.csv"), &["wall_time_s"]);
    assert_eq!(a.len(), 4);
    assert_eq!(rows(&part.join("runs.csv"), &["wall_time_s"]), a);
    let points = |d: &Path| {
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap()).unwrap();
        let mut p = s["points"].clone();
        p.as_array_mut().unwrap().iter_mut().for_each(|x| x["wall_time_s"] = 0.into());
        p
    };
    assert_eq!(points(&part), points(&clean));

    // A changed input that sets results runs again; a cosmetic one (the histogram's
    // bins, the order of the list) does not.
    let cosmetic =
        sweep_text().replace("adhesion_numbers = [0.03, 10.0]", "adhesion_numbers = [10.0, 0.03]") + "bins = 7\n";
    std::fs::write(&study, cosmetic).unwrap();
    let again = Counting::new(u64::MAX);
    run_study(&study, &RunOptions::into_dir(&part), &again).unwrap();
    assert_eq!((again.advanced.load(Ordering::SeqCst), again.resumed.load(Ordering::SeqCst)), (0, 4));
    std::fs::write(&study, sweep_text().replace("time_step_factor = 0.1", "time_step_factor = 0.09")).unwrap();
    // (Stopped at once: the count of the stored depositions it found is made first.)
    let changed = Counting::new(0);
    let e = run_study(&study, &RunOptions::into_dir(&part), &changed).unwrap_err();
    assert!(matches!(e, jkrdem::Error::Cancelled), "{e}");
    assert_eq!(changed.resumed.load(Ordering::SeqCst), 0, "a new time step reuses nothing");
    assert_eq!(stored(&part), 4, "and ran nothing");
    std::fs::remove_dir_all(&dir).unwrap();
}

const PACKING_STUDY: &str = r#"
kind = "reduce"
name = "rp"
[reduce]
laws = ["fast", "none"]
lambdas = [0.1]
[packing]
seeds = [1, 2]
[particle]
radius = 2.5e-6
density = 2500.0
youngs = 7.0e7
poisson = 0.17
[contact]
surface_energy = 0.05
damping = { alpha = 0.2 }
[deposition]
count = 60
box_width = 4.0
velocity = 1.0
cloud_fraction = 0.25
gravity = 9.81
[run]
time_step_factor = 0.1
rest_time = 200
[structure]
bottom_margin = 0.5
top_margin = 0.5
[stability]
time_step_factors = [0.05, 0.1]
"#;

#[test]
fn packing_reduction_resumes_to_the_same_comparison() {
    let dir = tmp("red");
    let study = dir.join("s.toml");
    std::fs::write(&study, PACKING_STUDY).unwrap();
    let clean = dir.join("clean");
    let first = run_study(&study, &RunOptions::into_dir(&clean), &Silent).unwrap();
    // 6 depositions (the real set and two reduced ones, over 2 seeds) and the time-step
    // sweep's f_c = 0.05 (its 0.1 is the real set's first deposition).
    assert!(first.summary.contains("7 depositions run, 1 reused from depositions.csv"), "{}", first.summary);
    assert_eq!(stored(&clean), 7);
    let again = Counting::new(u64::MAX);
    let second = run_study(&study, &RunOptions::into_dir(&clean), &again).unwrap();
    assert_eq!(again.advanced.load(Ordering::SeqCst), 0, "{}", second.summary);
    assert!(second.summary.contains("0 depositions run, 8 reused"), "{}", second.summary);

    let part = dir.join("part");
    let stop = Counting::new(1);
    assert!(matches!(run_study(&study, &RunOptions::into_dir(&part), &stop), Err(jkrdem::Error::Cancelled)));
    let n = stored(&part);
    assert!((1..7).contains(&n), "{n} stored");
    run_study(&study, &RunOptions::into_dir(&part), &Silent).unwrap();
    let a = rows(&clean.join("reduce_packing.csv"), &["wall_time_s"]);
    assert_eq!(a.len(), 4);
    assert_eq!(rows(&part.join("reduce_packing.csv"), &["wall_time_s"]), a);
    let packing = |d: &Path| {
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("reduce.json")).unwrap()).unwrap();
        let mut p = s["packing"].clone();
        p.as_object_mut().unwrap().remove("resumed");
        for r in p["rows"].as_array_mut().unwrap() {
            r["wall_time_s"] = 0.into();
            r["runs"].as_array_mut().unwrap().iter_mut().for_each(|x| x["wall_time_s"] = 0.into());
        }
        p
    };
    assert_eq!(packing(&part), packing(&clean));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// An uncertainty study stopped part way leaves `run_state.json` saying so (its runs
/// are kept in `samples.csv`), and the rerun resumes from them and removes it.
#[test]
fn an_interrupted_uncertainty_study_says_so_and_resumes() {
    let dir = std::env::temp_dir().join(format!("jkrdem-resume-uq-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let study = dir.join("study.toml");
    std::fs::write(&study, common::uq::NOISY).unwrap();
    let opts = RunOptions::into_dir(dir.join("out"));
    let stop = Counting::new(100);
    let e = run_study(&study, &opts, &stop).expect_err("cancelled");
    assert!(matches!(e, jkrdem::Error::Cancelled), "{e}");
    let st: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("out/run_state.json")).unwrap()).unwrap();
    assert_eq!(st["state"], "interrupted", "{st}");
    assert!(st["message"].as_str().unwrap().contains("rerun the same command to resume"), "{st}");
    let kept = st["runs_stored"].as_u64().unwrap();
    assert!((100..8000).contains(&kept), "{st}");
    let again = RunsPhase::default();
    run_study(&study, &opts, &again).unwrap();
    assert_eq!(again.resumed.load(Ordering::SeqCst), kept, "the kept runs are reused");
    assert_eq!(again.runs.load(Ordering::SeqCst), 8000 - kept, "only the rest is run");
    assert!(!dir.join("out/run_state.json").exists(), "a finished run leaves no state file");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Counts the units of the "runs" phase only (the report phases advance too).
#[derive(Default)]
struct RunsPhase {
    in_runs: std::sync::atomic::AtomicBool,
    runs: AtomicU64,
    resumed: AtomicU64,
}

impl Observer for RunsPhase {
    fn begin(&self, label: &str, _total: u64) {
        self.in_runs.store(label == "runs", Ordering::SeqCst);
    }
    fn advance(&self, n: u64) {
        if self.in_runs.load(Ordering::SeqCst) {
            self.runs.fetch_add(n, Ordering::SeqCst);
        }
    }
    fn resumed(&self, n: u64) {
        self.resumed.fetch_add(n, Ordering::SeqCst);
    }
}
