//! `jkrdem run STUDY --set KEY=VALUE`: the value reaches the run, is recorded, and a
//! wrong key or type is refused (exit 2, naming it) before anything is written.

mod common;

use common::shipped::sandbox;
use std::process::Command;

fn jkrdem(dir: &std::path::Path, args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_jkrdem")).current_dir(dir).args(args).output().unwrap()
}

#[test]
fn an_override_reaches_the_run_and_is_recorded() {
    let dir = sandbox("set-ok");
    let o = jkrdem(
        &dir,
        &["run", "studies/quickstart.toml", "--output", "out/q", "--set", "sweep.count=7", "--set", "sweep.to=50"],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(dir.join("out/q/impacts.csv")).unwrap();
    let rows = csv.lines().filter(|l| !l.starts_with('#')).count();
    assert_eq!(rows, 8, "a header and 7 impacts:\n{csv}");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("out/q/summary.json")).unwrap()).unwrap();
    let p = &s["provenance"];
    assert_eq!(p["overrides"], serde_json::json!(["sweep.count=7", "sweep.to=50"]), "{p}");
    assert_eq!(p["inputs"]["sweep"]["count"], 7);
    // The checksum is the file's on disk, not the text as run.
    let disk = jkrdem(&dir, &["run", "studies/quickstart.toml", "--output", "out/q2"]);
    assert!(disk.status.success());
    let s2: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("out/q2/summary.json")).unwrap()).unwrap();
    assert_eq!(p["study_file"], s2["provenance"]["study_file"]);
    assert!(s2["provenance"].get("overrides").is_none(), "no overrides, no field");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_wrong_key_or_type_is_refused_naming_it() {
    let dir = sandbox("set-bad");
    for (set, says) in [
        ("sweep.count=many", "sweep.count is an integer"),
        ("sweep.cont=7", "cont"),
        ("particle=1", "particle is a section"),
        ("sweep.count", "allowed KEY=VALUE"),
        ("particle.radius.x=1", "particle.radius is a value"),
    ] {
        let o = jkrdem(&dir, &["run", "studies/quickstart.toml", "--output", "out/bad", "--set", set]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "--set {set}: {err}");
        assert!(err.contains(says), "--set {set}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
        assert!(!dir.join("out/bad").exists(), "--set {set} wrote the output folder");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn repeats_in_the_sweep_lists_of_sweeps_and_reductions_are_named() {
    let dir = sandbox("set-repeats");
    for (study, set, field) in [
        ("adhesion_sweep.toml", "sweep.adhesion_numbers=[1.0, 10.0, 1.0]", "sweep.adhesion_numbers[2]"),
        ("reduce_impacts.toml", "reduce.lambdas=[0.1, 0.1]", "reduce.lambdas[1]"),
        ("reduce_packing_quick.toml", "packing.seeds=[1, 2, 1]", "packing.seeds[2]"),
        ("reduce_packing_quick.toml", "stability.time_step_factors=[0.1, 0.1]", "stability.time_step_factors[1]"),
    ] {
        let o = jkrdem(&dir, &["run", &format!("studies/{study}"), "--output", "out/rep", "--set", set]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{study} --set {set}: {err}");
        assert!(err.contains(field) && err.contains("a repeat of"), "{study} --set {set}: {err}");
        assert!(!dir.join("out/rep").exists());
    }
    let _ = std::fs::remove_dir_all(&dir);
}
