//! `jkrdem check STUDY.toml` through the real binary: every shipped study checks
//! (exit 0, its work and output folder printed, nothing created), a broken one is
//! refused with exit 2 naming the field, and a folder `run` would refuse is named.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn jkrdem(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_jkrdem")).args(args).output().expect("binary runs")
}

/// A fresh empty folder under the system's temporary folder.
fn scratch(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("jkrdem-check-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn shipped() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("studies"))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    v
}

#[test]
fn check_every_shipped_study_exits_0_and_creates_nothing() {
    let tmp = scratch("shipped");
    let studies = shipped();
    assert!(studies.len() >= 20, "{studies:?}");
    for s in &studies {
        let out = tmp.join(s.file_stem().unwrap());
        let o = jkrdem(&["check", s.to_str().unwrap(), "--output", out.to_str().unwrap()]);
        let text = String::from_utf8_lossy(&o.stdout);
        assert_eq!(o.status.code(), Some(0), "{}: {}{}", s.display(), text, String::from_utf8_lossy(&o.stderr));
        for line in ["valid", "kind: ", "work: ", "expected wall time: ", "memory: about ", "output folder: "] {
            assert!(text.contains(line), "{}: no '{line}' in\n{text}", s.display());
        }
        assert!(text.contains("does not exist: it will be created"), "{}: {text}", s.display());
        assert!(!text.contains("NaN") && !text.contains("inf"), "{}: {text}", s.display());
        assert!(!out.exists(), "{}: check created {}", s.display(), out.display());
    }
    assert_eq!(std::fs::read_dir(&tmp).unwrap().count(), 0, "check wrote into {}", tmp.display());
    // Without --output: the default folder out/<name> is not created either.
    let o = Command::new(env!("CARGO_BIN_EXE_jkrdem"))
        .current_dir(&tmp)
        .args(["check", studies[0].to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0));
    assert!(!tmp.join("out").exists());
    let _ = std::fs::remove_dir_all(&tmp);
}

#[test]
fn check_prints_the_work_of_a_packing_and_a_sweep() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let o = jkrdem(&["check", root.join("studies/pack_small.toml").to_str().unwrap(), "--output", "/nonexistent/x"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{text}");
    // pack_small: one deposition of 1000 spheres, measured 5.17e7 particle-steps; the
    // law's estimate must be within a factor of 3 of it.
    let steps: f64 = text
        .split("about ")
        .nth(1)
        .and_then(|t| t.split(' ').next())
        .and_then(|t| t.parse().ok())
        .unwrap_or_else(|| panic!("no particle-steps in {text}"));
    assert!(text.contains("depositions: 1,"), "{text}");
    assert!(steps > 5.17e7 / 3.0 && steps < 5.17e7 * 3.0, "{steps} in {text}");
    assert!(text.contains("particle-steps/s on one thread"), "{text}");
    let o = jkrdem(&["check", root.join("studies/quickstart.toml").to_str().unwrap(), "--output", "/nonexistent/x"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("impacts: 200"), "{text}");
}

#[test]
fn check_refuses_a_broken_study_naming_the_field() {
    let tmp = scratch("broken");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("studies/pack_small.toml")).unwrap();
    for (from, to, field) in [
        ("count = 1000", "count = -5", "deposition.count"),
        ("count = 1000", "count = 0", "deposition.count"),
        ("radius = 5e-6", "radius = -5e-6", "particle.radius"),
        ("time_step_factor = 0.1", "time_step_factor = nan", "run.time_step_factor"),
        // Found by tests/check_props.rs: accepted, and a run of 1e305 steps.
        ("time_step_factor = 0.1", "time_step_factor = 1e-300", "run.time_step_factor"),
        ("max_time = 2e-2", "max_time = 1e300", "run.max_time"),
        ("density = 2500.0", "density = \"heavy\"", "density"),
    ] {
        assert!(text.contains(from), "{from}");
        let f = tmp.join("broken.toml");
        std::fs::write(&f, text.replacen(from, to, 1)).unwrap();
        let out = tmp.join("out");
        let o = jkrdem(&["check", f.to_str().unwrap(), "--output", out.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{to}: {err}");
        assert!(err.contains(field), "{to}: no {field} in {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(o.stdout.is_empty(), "{to}: {}", String::from_utf8_lossy(&o.stdout));
        assert!(!out.exists());
    }
    let _ = std::fs::remove_dir_all(&tmp);
}

#[test]
fn check_names_a_folder_run_would_refuse_and_touches_nothing() {
    let tmp = scratch("refused");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mine = tmp.join("mine");
    std::fs::create_dir_all(&mine).unwrap();
    std::fs::write(mine.join("summary.json"), "my own").unwrap();
    let study = root.join("studies/quickstart.toml");
    let o = jkrdem(&["check", study.to_str().unwrap(), "--output", mine.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains(mine.to_str().unwrap()), "{err}");
    assert!(String::from_utf8_lossy(&o.stdout).contains("refused"));
    assert_eq!(std::fs::read_to_string(mine.join("summary.json")).unwrap(), "my own");
    assert_eq!(std::fs::read_dir(&mine).unwrap().count(), 1);
    // With --overwrite it says what run would do, and still writes nothing.
    let o = jkrdem(&["check", study.to_str().unwrap(), "--output", mine.to_str().unwrap(), "--overwrite"]);
    assert_eq!(o.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&o.stdout).contains("--overwrite writes into it"));
    assert_eq!(std::fs::read_dir(&mine).unwrap().count(), 1);
    let _ = std::fs::remove_dir_all(&tmp);
}
