//! The bed census on a non-adhesive floor (surface energy 1e-9 J/m^2): a cloud that
//! bounces off the floor as one body is not at rest while it rises, so the run goes on
//! until the bed stands on the floor; and a scene that forms no bed is refused with a
//! message whose counts add up to the particles and whose advice fits the scene.

mod common;

use common::shipped::sandbox;
use std::process::Command;

fn jkrdem(dir: &std::path::Path, args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_jkrdem")).current_dir(dir).args(args).output().unwrap()
}

/// The LAMMPS peer scene (studies/pack_peer.toml: floor gamma = 1e-9, e = 0.9, a
/// falling cloud under gravity) at 100 spheres.
const SMALL_PEER: [&str; 8] = [
    "--set",
    "deposition.count=100",
    "--set",
    "deposition.box_width=4.0",
    "--set",
    "structure.bottom_margin=1.0",
    "--set",
    "structure.top_margin=1.0",
];

#[test]
fn a_bed_on_a_non_adhesive_floor_rests_on_the_floor() {
    let dir = sandbox("census-floor");
    let mut args = vec!["run", "studies/pack_peer.toml", "--quiet", "--output", "out/peer"];
    args.extend(SMALL_PEER);
    let o = jkrdem(&dir, &args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("out/peer/summary.json")).unwrap()).unwrap();
    assert_eq!(s["settled"], true, "{s}");
    // Every sphere is joined to the floor through contacts, and some touch it: before
    // the rest rule required that, this scene stopped with the bed in flight (the
    // whole cloud 2 r or more above the floor, rising at 8 mm/s, 0 wall contacts).
    assert_eq!(s["bed_particles"], 100, "{s}");
    assert!(s["structure"]["wall_contacts"].as_u64().unwrap() >= 1, "{s}");
    let phi = s["structure"]["packing_fraction"].as_f64().unwrap();
    assert!((0.3..0.55).contains(&phi), "{phi}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn no_bed_is_refused_with_counts_that_add_up_and_advice_that_fits() {
    let dir = sandbox("census-nobed");
    // No gravity, and the run ends before the bounced cloud can come back.
    let mut args = vec![
        "run",
        "studies/pack_peer.toml",
        "--quiet",
        "--output",
        "out/peer",
        "--set",
        "deposition.gravity=0.0",
        "--set",
        "run.max_time=1.5e-3",
    ];
    args.extend(SMALL_PEER);
    let o = jkrdem(&dir, &args);
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("no bed formed: of 100 particles"), "{err}");
    // "of N particles, A are joined ..., B escaped upward, C are still falling and D
    // are off the wall": A + B + C + D = N.
    let numbers: Vec<usize> = err
        .split("of 100 particles, ")
        .nth(1)
        .unwrap()
        .split(';')
        .next()
        .unwrap()
        .split(|c: char| !c.is_ascii_digit())
        .filter_map(|w| w.parse().ok())
        .collect();
    assert_eq!(numbers.len(), 4, "{err}");
    assert_eq!(numbers.iter().sum::<usize>(), 100, "{err}");
    // The run was cut short: the advice is the end time, not gravity it already has
    // none of and not a stream it does not use.
    assert!(err.contains("raise run.max_time"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}
