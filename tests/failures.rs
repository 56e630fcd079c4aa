//! Every failure a user can meet, through the real binary: named, early, exit code 2 for
//! bad input and 1 for a failed run, one line, nothing half-written, no panic.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_jkrdem"))
}

fn jkrdem(args: &[&str]) -> Output {
    bin().args(args).output().expect("binary runs")
}

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn tmp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("jkrdem-fail-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

mod common;

/// `jkrdem impact` with [`common::IMPACT_FLAGS`] (speeds to add).
fn impact_args() -> Vec<&'static str> {
    let mut a = vec!["impact"];
    a.extend(common::IMPACT_FLAGS);
    a
}

/// `jkrdem fit --data DATA` with the known properties of a 1 um particle.
fn quick_fit(data: &str) -> Output {
    jkrdem(&["fit", "--data", data, "--radius", "1e-6", "--density", "1000", "--youngs", "1e9", "--poisson", "0.3"])
}

/// Exit `code`, one line on stderr naming every `needle`, nothing on stdout, no panic.
fn assert_fails(out: &Output, code: i32, needles: &[&str]) -> String {
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(code), "stderr: {err}");
    assert!(out.stdout.is_empty(), "stdout: {}", String::from_utf8_lossy(&out.stdout));
    assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
    for n in needles {
        assert!(err.contains(n), "'{err}' names {n}");
    }
    assert!(!err.contains("panicked"), "{err}");
    err
}

fn write_study(dir: &Path, file: &str, edit: impl Fn(String) -> String) -> PathBuf {
    let text = std::fs::read_to_string(root().join("studies").join(file)).unwrap();
    let p = dir.join(file);
    std::fs::write(&p, edit(text)).unwrap();
    // Relative data paths of the shipped studies resolve against studies/.
    let _ = std::fs::create_dir_all(dir.join("data"));
    p
}

#[test]
fn an_unwritable_output_folder_is_refused_before_any_work() {
    let study = root().join("studies/reduce_packing_quick.toml");
    let t = std::time::Instant::now();
    let out = jkrdem(&["run", study.to_str().unwrap(), "--output", "/proc/jkrdem-x", "--quiet"]);
    assert_fails(&out, 2, &["/proc/jkrdem-x"]);
    // The study computes for tens of seconds; refused before it, the answer is at once.
    assert!(t.elapsed().as_secs_f64() < 5.0, "took {:?}", t.elapsed());
}

#[test]
fn a_closed_pipe_ends_quietly_and_a_full_disk_is_an_error() {
    let speeds: Vec<String> = (1..=3000).map(|i| format!("{}", 0.001 * i as f64)).collect();
    let speeds = speeds.join(",");
    let mut args: Vec<&str> = impact_args();
    args.extend(["--velocity", &speeds]);
    let mut child = bin().args(&args).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
    let mut first = [0u8; 16];
    child.stdout.as_mut().unwrap().read_exact(&mut first).unwrap();
    drop(child.stdout.take()); // the reader goes away, as `| head -1` does
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(out.stderr.is_empty(), "{}", String::from_utf8_lossy(&out.stderr));
    if Path::new("/dev/full").exists() {
        let full = std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap();
        let out = bin().args(&args).stdout(full).stderr(Stdio::piped()).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{err}");
        assert!(err.contains("standard output") && !err.contains("panicked"), "{err}");
    }
}

#[test]
fn argument_errors_show_the_whole_message_in_one_line() {
    assert_fails(&jkrdem(&["impact", "--velocity", "1"]), 2, &["--radius", "--density", "--youngs", "--poisson"]);
    let mut args = impact_args();
    args.extend(["--velocity", "1", "--break", "foo"]);
    assert_fails(&jkrdem(&args), 2, &["foo", "marshall", "lammps"]);
    let out = jkrdem(&["help", "--help"]);
    assert_eq!(out.status.code(), Some(0));
}

#[test]
fn sizes_past_the_machine_are_refused_with_the_estimate() {
    let d = tmp("sizes");
    let p = write_study(&d, "pack_small.toml", |t| t.replace("count = 1000", "count = 1000000000"));
    let out = jkrdem(&["run", p.to_str().unwrap(), "--output", d.join("o").to_str().unwrap()]);
    assert_fails(&out, 2, &["deposition.count", "GiB", "--max-memory"]);
    assert!(!d.join("o").exists());
    // The same study passes the check on a (declared) bigger machine, then is refused
    // by nothing else: the check is the budget's alone.
    let p = write_study(&d, "quickstart.toml", |t| {
        t.replace("count = 200", "count = 10000000")
            + "\n[grid]\nradius = [1e-6, 2e-6, 3e-6, 4e-6, 5e-6, 6e-6, 7e-6, 8e-6, 9e-6, 1e-5]\n"
    });
    let out = jkrdem(&["run", p.to_str().unwrap(), "--output", d.join("o").to_str().unwrap()]);
    assert_fails(&out, 2, &["100000000 impacts", "GiB"]);
    let p = write_study(&d, "fit_synthetic_silica_on_si.toml", |t| {
        t.replace("samples = 10000", "samples = 100000000").replace("../data/", &format!("{}/data/", root().display()))
    });
    let out = jkrdem(&["run", p.to_str().unwrap(), "--output", d.join("o").to_str().unwrap()]);
    assert_fails(&out, 2, &["fit.samples", "GiB"]);
    let out = jkrdem(&["run", p.to_str().unwrap(), "--max-memory", "-1"]);
    assert_fails(&out, 2, &["--max-memory"]);
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn absurd_physics_is_bad_input() {
    let mut args = impact_args();
    args.extend(["--velocity", "1e8"]);
    assert_fails(&jkrdem(&args), 2, &["--velocity", "radii"]);
    let mut args: Vec<&str> = impact_args();
    args[2] = "1e300";
    args.extend(["--velocity", "1"]);
    assert_fails(&jkrdem(&args), 2, &["radius"]);
    let out = quick_fit("/nonexistent.csv");
    assert_fails(&out, 2, &["/nonexistent.csv"]);
}

#[test]
fn another_studys_folder_is_not_clobbered() {
    let d = tmp("clobber");
    let o = d.join("out");
    let ishigami = write_study(&d, "uncertainty_ishigami.toml", |t| t.replace("samples = 8192", "samples = 64"));
    let quick = root().join("studies/quickstart.toml");
    let ok = jkrdem(&["run", ishigami.to_str().unwrap(), "--output", o.to_str().unwrap(), "--quiet"]);
    assert!(ok.status.success(), "{}", String::from_utf8_lossy(&ok.stderr));
    let summary = std::fs::read_to_string(o.join("summary.json")).unwrap();
    let out = jkrdem(&["run", quick.to_str().unwrap(), "--output", o.to_str().unwrap()]);
    assert_fails(&out, 2, &["uncertainty", "uncertainty_ishigami", "--overwrite"]);
    assert_eq!(std::fs::read_to_string(o.join("summary.json")).unwrap(), summary, "untouched");
    // The same study reruns into its own folder; --overwrite replaces the other's files.
    assert!(jkrdem(&["run", ishigami.to_str().unwrap(), "--output", o.to_str().unwrap(), "--quiet"]).status.success());
    let out = jkrdem(&["run", quick.to_str().unwrap(), "--output", o.to_str().unwrap(), "--overwrite"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(!o.join("samples.csv").exists() && o.join("impacts.csv").exists());
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn a_packing_cut_short_says_so_and_keeps_its_results() {
    let d = tmp("short");
    let p = write_study(&d, "pack_small.toml", |t| {
        t.replace("count = 1000", "count = 120").replace("max_time = 2e-2", "max_time = 1e-4")
    });
    let o = d.join("o");
    let out = jkrdem(&["run", p.to_str().unwrap(), "--output", o.to_str().unwrap(), "--quiet"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("of 120 particles") && err.contains("run.max_time"), "{err}");
    let p = write_study(&d, "pack_small.toml", |t| t.replace("max_time = 2e-2", "max_time = 1e-6"));
    let out = jkrdem(&["run", p.to_str().unwrap(), "--output", d.join("o2").to_str().unwrap(), "--quiet"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("injected") && err.contains("run.max_time") && !err.contains("panicked"), "{err}");
    // Allowed by the study: exit 0, and the summary says what happened.
    let p = write_study(&d, "pack_small.toml", |t| {
        t.replace("count = 1000", "count = 120")
            .replace("max_time = 2e-2", "max_time = 1e-4\nallow_unsettled = true")
            .replace("bottom_margin = 3.0", "bottom_margin = 0.0")
            .replace("top_margin = 3.0", "top_margin = 0.0")
    });
    let out = jkrdem(&["run", p.to_str().unwrap(), "--output", d.join("o3").to_str().unwrap(), "--quiet"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("o3/summary.json")).unwrap()).unwrap();
    assert_eq!(s["settled"], false);
    assert_eq!(s["requested"], 120);
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn messages_name_the_field_the_value_and_the_range() {
    let d = tmp("messages");
    let p = write_study(&d, "pack_small.toml", |t| t.replace("size_spread = 0.0", "size_spread = 1.5"));
    let e = assert_fails(&jkrdem(&["run", p.to_str().unwrap()]), 2, &["particle.size_spread", "1.5", "[0, 0.5)"]);
    assert!(e.len() < 200, "{e}");
    let p = write_study(&d, "uncertainty_af_impact.toml", |t| {
        t.replace("matrix = [[1.0, -0.3], [-0.3, 1.0]]", "matrix = [[1.0, -0.3], [0.3, 1.0]]")
    });
    assert_fails(
        &jkrdem(&["run", p.to_str().unwrap()]),
        2,
        &["correlation.matrix", "surface_energy", "youngs", "symmetric"],
    );
    std::fs::write(d.join("empty.csv"), "v_in,e\n").unwrap();
    let out = quick_fit(d.join("empty.csv").to_str().unwrap());
    assert_fails(&out, 2, &["no data rows"]);
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn fit_from_data_warns_like_a_study_fit() {
    // The Thornton-Ning pseudo-experiment is elastic-plastic: the elastic JKR model
    // misfits it, and both paths say so on stderr.
    let data = root().join("data/af_on_si_thornton_ning.csv");
    let out = jkrdem(&[
        "fit",
        "--data",
        data.to_str().unwrap(),
        "--radius",
        "2.45e-6",
        "--density",
        "1350",
        "--youngs",
        "1.2e8",
        "--poisson",
        "0.3",
        "--wall-youngs",
        "1.82e10",
        "--wall-poisson",
        "0.3",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let quick = String::from_utf8_lossy(&out.stderr).to_string();
    let stdout = String::from_utf8_lossy(&out.stdout).to_string();
    assert!(stdout.contains("misfit_flags,"), "{stdout}");
    let d = tmp("fitwarn");
    let out = jkrdem(&[
        "run",
        root().join("studies/fit_af_on_si_thornton_ning.toml").to_str().unwrap(),
        "--output",
        d.join("o").to_str().unwrap(),
    ]);
    assert!(out.status.success());
    let study = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(quick.contains("MISFIT:"), "{quick}");
    let lines = |s: &str| s.lines().filter(|l| l.starts_with("MISFIT:")).count();
    assert_eq!(lines(&quick), lines(&study), "quick: {quick}\nstudy: {study}");
    std::fs::remove_dir_all(&d).unwrap();
}
