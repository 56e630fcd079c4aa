//! The packing fraction against the adhesion number (issue 15): a small sweep through the
//! binary forms a settled bed at the weakly and at the strongly adhesive end, denser and
//! better connected at small Ad; a deposition that forms no bed says so and writes no
//! packing fraction.

use serde_json::Value;
use std::path::PathBuf;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("jkrdem-adh-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn shipped() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/studies/adhesion_sweep.toml")).unwrap()
}

fn jkrdem(dir: &std::path::Path, args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_jkrdem")).current_dir(dir).args(args).output().unwrap()
}

#[test]
fn small_sweep_spans_dense_and_loose_beds() {
    let dir = tmp("sweep");
    let text = shipped()
        .replace(
            "adhesion_numbers = [0.001, 0.003, 0.01, 0.03, 0.1, 0.3, 1.0, 3.0, 10.0, 30.0, 100.0]",
            "adhesion_numbers = [0.01, 10.0]",
        )
        .replace("seeds = 3", "seeds = 2")
        .replace("count = 1000", "count = 400")
        .replace("box_width = 8.0", "box_width = 6.0")
        + "\n[structure]\nbottom_margin = 1.5\ntop_margin = 1.5\n";
    std::fs::write(dir.join("s.toml"), text).unwrap();
    let o = jkrdem(&dir, &["run", "s.toml", "--output", "out", "--quiet"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("out/summary.json")).unwrap()).unwrap();
    let points = s["points"].as_array().unwrap();
    assert_eq!(points.len(), 2);
    let get = |i: usize, k: &str| points[i][k]["mean"].as_f64().unwrap();
    for (i, p) in points.iter().enumerate() {
        assert_eq!(p["beds"], 2, "point {i}: {p}");
        assert_eq!(p["runs"], 2, "point {i}: {p}");
    }
    // Weak adhesion packs dense and well connected, strong adhesion loose (measured at
    // 1000 spheres: 0.595 / Z 4.0 at Ad = 0.01, 0.364 / Z 3.3 at Ad = 10).
    let (phi_weak, phi_strong) = (get(0, "packing_fraction"), get(1, "packing_fraction"));
    assert!(phi_weak > 0.5 && phi_strong < 0.45 && phi_weak - phi_strong > 0.1, "{phi_weak} {phi_strong}");
    assert!(get(0, "coordination_number") > get(1, "coordination_number") + 0.3);
    // The geometric count (neighbours within 0.02 d): a weakly adhesive bed without load
    // has many near contacts that carry no force (measured at 1000 spheres, Ad = 0.001:
    // 5.6 against 3.6); in a strongly adhesive bed the two counts agree.
    let (zg_weak, zg_strong) = (get(0, "coordination_number_gap"), get(1, "coordination_number_gap"));
    eprintln!(
        "Z: force {} / {}, geometric {zg_weak} / {zg_strong}",
        get(0, "coordination_number"),
        get(1, "coordination_number")
    );
    assert!(zg_weak > get(0, "coordination_number") + 0.5, "{zg_weak}");
    assert!((zg_strong - get(1, "coordination_number")).abs() < 0.3, "{zg_strong}");
    for f in ["runs.csv", "packing_fraction_vs_ad.svg", "coordination_number_vs_ad.svg"] {
        assert!(dir.join("out").join(f).exists(), "{f}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_deposition_that_forms_no_bed_says_so() {
    let dir = tmp("nobed");
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/studies/pack_small.toml"))
        .unwrap()
        .replace("surface_energy = 3.125e-3", "surface_energy = 1e-9")
        .replace("damping = { restitution = 0.5 }", "damping = { restitution = 0.99 }")
        .replace("count = 1000", "count = 100");
    std::fs::write(dir.join("p.toml"), text).unwrap();
    let o = jkrdem(&dir, &["run", "p.toml", "--output", "out", "--quiet"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{}", String::from_utf8_lossy(&o.stdout));
    assert!(err.contains("no bed formed"), "{err}");
    assert!(!dir.join("out/summary.json").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A packing run on a reduced set is labelled by the real set's adhesion number
/// (model.md §7), its own kept apart: the fast law scales gamma by lambda^(2/5).
#[test]
fn a_reduced_packing_is_labelled_by_the_real_adhesion_number() {
    let dir = tmp("label");
    let lambda: f64 = 1e-2;
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/studies/pack_small.toml"))
        .unwrap()
        .replace("youngs = 1e7 ", "youngs = 1e9 ")
        .replace("count = 1000", "count = 60")
        .replace("box_width = 8.0", "box_width = 4.0")
        .replace("bottom_margin = 3.0", "bottom_margin = 0.5")
        .replace("top_margin = 3.0", "top_margin = 0.5")
        + &format!("\n[reduction]\nlaw = \"fast\"\nlambda = {lambda}\n");
    std::fs::write(dir.join("p.toml"), text).unwrap();
    let o = jkrdem(&dir, &["run", "p.toml", "--output", "out", "--quiet"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("out/summary.json")).unwrap()).unwrap();
    // pack_small: gamma = 3.125e-3 J/m^2, rho 2500, U0 0.5 m/s, r 5 um: Ad = 1.
    let ad = s["adhesion_number"].as_f64().unwrap();
    let reduced = s["adhesion_number_reduced"].as_f64().unwrap();
    assert!((ad - 1.0).abs() < 1e-12, "{ad}");
    assert!((reduced / lambda.powf(0.4) - 1.0).abs() < 1e-9, "{reduced}");
    std::fs::remove_dir_all(&dir).unwrap();
}
