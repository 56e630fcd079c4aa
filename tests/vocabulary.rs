//! One vocabulary and no silent nonsense, through the binary: the same flag for the
//! same quantity (old spellings kept), usage without arguments, errors that point to
//! the subcommand's help, absurd inputs and conflicting flags refused, short numbers.

use std::process::{Command, Output};

mod common;

fn jkrdem(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_jkrdem")).args(args).output().expect("binary runs")
}

fn impact(extra: &[&str]) -> Output {
    jkrdem(&[&["impact"], &common::IMPACT_FLAGS[..], extra].concat())
}

/// Exit 2, one line naming `what`, nothing on stdout, no panic.
fn refused(o: &Output, what: &[&str]) -> String {
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(o.stdout.is_empty(), "nothing printed on stdout: {}", String::from_utf8_lossy(&o.stdout));
    assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
    for w in what {
        assert!(err.contains(w), "'{err}' names {w}");
    }
    assert!(!err.contains("panicked") && !err.contains("NaN"), "{err}");
    err
}

fn oblique(extra: &[&str]) -> Output {
    let a = ["--restitution", "0.98", "--wall-youngs", "7e10", "--wall-poisson", "0.25", "--friction", "0.092"];
    jkrdem(&[&["oblique"], &common::ALUMINA[..], &a[..], extra].concat())
}

#[test]
fn the_same_speed_flag_everywhere_and_the_old_spellings_still_work() {
    let new = impact(&["--speed", "0.5,2"]);
    let old = impact(&["--velocity", "0.5,2"]);
    assert!(new.status.success(), "{}", String::from_utf8_lossy(&new.stderr));
    assert_eq!(new.stdout, old.stdout, "--velocity is --speed");
    let stuck: Vec<&str> =
        std::str::from_utf8(&new.stdout).unwrap().lines().skip(1).map(|l| l.split(',').nth(3).unwrap()).collect();
    assert!(stuck.iter().all(|s| *s == "0" || *s == "1"), "stuck is 0 or 1: {stuck:?}");
    for (sub, flag) in
        [("impact", "--speed"), ("oblique", "--speed"), ("export lammps", "--speed"), ("import lammps", "--speed")]
    {
        let mut a: Vec<&str> = sub.split(' ').collect();
        a.push("--help");
        let help = String::from_utf8(jkrdem(&a).stdout).unwrap();
        assert!(help.contains(&format!("{flag} <")), "{sub} has {flag}: {help}");
    }
    let help = String::from_utf8(jkrdem(&["import", "lammps", "--help"]).stdout).unwrap();
    assert!(help.contains("--real-theta-crit") && help.contains("real-rolling-angle"), "{help}");
}

#[test]
fn no_arguments_print_the_usage_and_errors_point_to_the_subcommand_help() {
    let o = jkrdem(&[]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("Usage: jkrdem ") && err.contains("impact"), "{err}");
    refused(&jkrdem(&["impact", "--radius", "1"]), &["--density", "see jkrdem impact --help"]);
    refused(&impact(&["--speed", "-1"]), &["--speed", "see jkrdem impact --help"]);
    refused(&jkrdem(&["export", "lammps"]), &["see jkrdem export lammps --help"]);
}

#[test]
fn absurd_inputs_are_refused_with_a_range_in_short_numbers() {
    let err =
        refused(&oblique(&["--speed", "3.9", "--angle", "0,30", "--spin", "1e300"]), &["--spin", "1e300", "rad/s"]);
    assert!(err.len() < 250, "short: {err}");
    refused(&oblique(&["--normal-speed", "1", "--tangential-speed", "1e300"]), &["--tangential-speed", "1e300"]);
    let err = refused(&impact(&["--speed", "1e300"]), &["--speed", "1e300"]);
    assert!(!err.contains("00000000"), "{err}");
    // A large spin inside the range gives finite numbers.
    let o = oblique(&["--speed", "3.9", "--angle", "0,30", "--spin", "1e5"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8(o.stdout).unwrap();
    let head: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let e_n = head.iter().position(|h| *h == "e_n").unwrap();
    for l in text.lines().skip(1) {
        let v: f64 = l.split(',').nth(e_n).unwrap().parse().unwrap();
        assert!(v.is_finite() && v > 0.9 && v < 1.0, "{l}");
    }
}

#[test]
fn conflicting_flags_are_refused() {
    let polar = ["--speed", "3.9", "--angle", "30"];
    for extra in [
        &["--no-rolling", "--rolling-stiffness", "3"][..],
        &["--no-rolling", "--rolling-friction", "0.1"],
        &["--no-rolling", "--rolling-damping", "0.1"],
        &["--rolling-stiffness", "3", "--rolling-stiffness-factor", "2"],
    ] {
        refused(&oblique(&[&polar[..], extra].concat()), &["cannot be used with"]);
    }
    let study = concat!(env!("CARGO_MANIFEST_DIR"), "/studies/fit_synthetic_silica_on_si.toml");
    refused(&jkrdem(&["fit", study, "--youngs", "7e10"]), &["--youngs", "--data"]);
}

#[test]
fn an_exported_step_above_the_stable_one_needs_force() {
    let d = std::env::temp_dir().join(format!("jkrdem-vocab-export-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    let study = concat!(env!("CARGO_MANIFEST_DIR"), "/studies/pack_peer.toml");
    let out = d.join("x");
    let o = out.to_str().unwrap();
    let err = refused(
        &jkrdem(&["export", "lammps", study, "--output", o, "--timestep", "1"]),
        &["--timestep", "stable step"],
    );
    assert!(!out.join("jkrdem.lammps").exists(), "nothing written");
    // The stable step the message names is accepted; above it only with --force.
    let stable: f64 = err.split("stable step ").nth(1).unwrap().split(' ').next().unwrap().parse().unwrap();
    let ok = jkrdem(&["export", "lammps", study, "--output", o, "--timestep", &format!("{:e}", stable * 0.99)]);
    assert!(ok.status.success(), "{}", String::from_utf8_lossy(&ok.stderr));
    let forced = jkrdem(&["export", "lammps", study, "--output", o, "--timestep", "1", "--force"]);
    assert!(forced.status.success(), "{}", String::from_utf8_lossy(&forced.stderr));
    assert!(std::fs::read_to_string(out.join("jkrdem.lammps")).unwrap().contains("timestep 1"));
    let _ = std::fs::remove_dir_all(&d);
}

/// Run the shipped oblique study with its `[oblique]` angles replaced by `angles`;
/// returns the output and whether anything was written.
fn oblique_study(tag: &str, edit: impl Fn(String) -> String) -> (Output, bool) {
    let d = std::env::temp_dir().join(format!("jkrdem-vocab-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let shipped =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/studies/oblique_alumina.toml")).unwrap();
    let f = d.join("s.toml");
    std::fs::write(&f, edit(shipped)).unwrap();
    let out = d.join("out");
    let o = jkrdem(&["run", f.to_str().unwrap(), "--output", out.to_str().unwrap(), "--quiet"]);
    let wrote = out.join("oblique.csv").exists();
    let _ = std::fs::remove_dir_all(&d);
    (o, wrote)
}

#[test]
fn degenerate_and_repeated_sweeps_are_named_with_the_key_the_user_wrote() {
    let (o, wrote) = oblique_study("count1", |t| t.replace("count = 41", "count = 1"));
    refused(&o, &["oblique.count", "in [2, "]);
    assert!(!wrote);
    let (o, _) = oblique_study("to", |t| t.replace("to = 80.0", "to = 90.25"));
    refused(&o, &["oblique.to", "90.25", "[0, 90)"]);
    let (o, _) = oblique_study("dup", |t| t.replace("speeds = [3.9, 1.0]", "speeds = [3.9, 1.0, 3.9]"));
    refused(&o, &["oblique.speeds[2]", "3.9", "oblique.speeds[0]"]);
}

#[test]
fn a_packing_blames_the_inputs_not_the_derived_box() {
    let d = std::env::temp_dir().join(format!("jkrdem-vocab-box-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let shipped = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/studies/pack_small.toml")).unwrap();
    let set = |key: &str, value: &str| {
        shipped
            .lines()
            .map(|l| if l.starts_with(&format!("{key} =")) { format!("{key} = {value}") } else { l.to_string() })
            .collect::<Vec<_>>()
            .join("\n")
    };
    for (key, value, named) in
        [("surface_energy", "1e300", "contact.surface_energy"), ("radius", "1e300", "particle.radius")]
    {
        let f = d.join("p.toml");
        std::fs::write(&f, set(key, value)).unwrap();
        let o = jkrdem(&["run", f.to_str().unwrap(), "--output", d.join("o").to_str().unwrap(), "--quiet"]);
        let err = refused(&o, &[named, "1e300"]);
        assert!(!err.contains("box_width") && err.len() < 300, "{err}");
    }
    let _ = std::fs::remove_dir_all(&d);
}
