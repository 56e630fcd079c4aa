//! The LAMMPS export and import, through the binary, checked by running LAMMPS.
//!
//! The tests that run `lmp` need Debian's `lammps` package (`apt-get install lammps`;
//! `.ci/run` installs it when `lmp` is missing). Without `lmp` they fail under CI
//! (`CI` set) and are skipped, saying so, elsewhere.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn jkrdem(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_jkrdem")).args(args).output().expect("binary runs")
}

mod common;

/// `jkrdem CMD` with the quickstart's particle on its steel-like wall, then `more`.
fn quickstart_args<'a>(cmd: &'a str, more: &[&'a str]) -> Vec<&'a str> {
    let mut a = vec![cmd];
    a.extend(common::IMPACT_FLAGS);
    a.extend(["--wall-youngs", "2e11", "--wall-poisson", "0.29", "--partner", "wall"]);
    a.extend(more);
    a
}

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn tmp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("jkrdem-lammps-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Whether `lmp` can run here; under CI its absence is a failure, not a skip.
fn have_lmp(test: &str) -> bool {
    let ok = Command::new("lmp").arg("-h").output().is_ok_and(|o| o.status.success());
    if !ok {
        assert!(std::env::var_os("CI").is_none(), "{test}: lmp not found under CI (.ci/run installs Debian's lammps)");
        eprintln!("SKIPPED {test}: lmp not found (apt-get install lammps)");
    }
    ok
}

fn ok(o: &Output) -> String {
    assert!(o.status.success(), "exit {:?}: {}", o.status.code(), String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// One row of `check_impacts.csv`.
struct Row {
    scene: String,
    k: usize,
    v: f64,
    e: f64,
    e_jkrdem: f64,
    attached: bool,
    t: f64,
    t_jkrdem: f64,
}

/// Run the check deck in `dir` at time step `dt` (None: the recommended one); returns
/// the rows `(scene, k, v, e_lammps, e_jkrdem, attached, t_lammps, t_jkrdem)`.
fn run_deck(dir: &Path, dt: Option<f64>) -> Vec<Row> {
    let mut c = Command::new("lmp");
    c.current_dir(dir).args(["-log", "none", "-screen", "none"]);
    if let Some(dt) = dt {
        c.args(["-var", "dt", &format!("{dt:e}")]);
    }
    let o = c.args(["-in", "in.check_impacts"]).output().expect("lmp runs");
    assert!(o.status.success(), "lmp failed: {}", String::from_utf8_lossy(&o.stdout));
    let text = std::fs::read_to_string(dir.join("check_impacts.csv")).unwrap();
    text.lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            Row {
                scene: f[0].to_string(),
                k: f[1].parse().unwrap(),
                v: f[2].parse().unwrap(),
                e: f[3].parse().unwrap(),
                e_jkrdem: f[4].parse().unwrap(),
                attached: f[5] == "1",
                t: f[6].parse().unwrap(),
                t_jkrdem: f[7].parse().unwrap(),
            }
        })
        .collect()
}

/// The sticking velocity LAMMPS shows in the bracket rows (k = 1..40) of `scene`: the
/// midpoint of the fastest stuck and the slowest released speed (all stuck below it,
/// all released above it).
fn lammps_sticking(rows: &[Row], scene: &str) -> f64 {
    let b: Vec<_> = rows.iter().filter(|r| r.scene == scene && r.k <= 40).collect();
    let stuck = b.iter().filter(|r| r.attached).map(|r| r.v).fold(0.0, f64::max);
    let free = b.iter().filter(|r| !r.attached).map(|r| r.v).fold(f64::INFINITY, f64::min);
    assert!(stuck < free, "{scene}: stuck and released speeds interleave");
    assert!(stuck > 0.0 && free.is_finite(), "{scene}: the bracket does not straddle the sticking velocity");
    0.5 * (stuck + free)
}

/// Largest |e_lammps - e_jkrdem| over the e(v) rows (k > 40, all above 1.05 v_s).
fn max_de(rows: &[Row], scene: &str) -> f64 {
    rows.iter().filter(|r| r.scene == scene && r.k > 40).map(|r| (r.e - r.e_jkrdem).abs()).fold(0.0, f64::max)
}

/// Largest relative contact-time difference over the rows of `scene` from `k0` on.
fn max_dt_rel(rows: &[Row], scene: &str, k0: usize) -> f64 {
    rows.iter().filter(|r| r.scene == scene && r.k >= k0).map(|r| (r.t / r.t_jkrdem - 1.0).abs()).fold(0.0, f64::max)
}

fn sticking_of(export_json: &Path, label: &str) -> f64 {
    let j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(export_json).unwrap()).unwrap();
    j["export"]["laws"].as_array().unwrap().iter().find(|l| l["source"]["label"] == label).unwrap()["sticking_velocity"]
        .as_f64()
        .unwrap()
}

/// A reduced packing scene with the LAMMPS break rule: polystyrene-like spheres on an
/// elastic wall with its own surface energy, the fast law at lambda = 0.01.
const PACKING_LAMMPS: &str = r#"
kind = "packing"
name = "ps_lammps"
[particle]
radius = 2e-6
density = 1050.0
youngs = 3.4e9
poisson = 0.34
[contact]
surface_energy = 0.02
damping = { restitution = 0.7 }
break_rule = "lammps"
[contact.resistance]
mu = 0.4
theta_crit = 0.02
[partner]
kind = "wall"
youngs = 7e10
poisson = 0.22
surface_energy = 0.035
[reduction]
law = "fast"
lambda = 0.01
[deposition]
count = 100
box_width = 6.0
velocity = 1.0
"#;

#[test]
fn lammps_reproduces_the_exported_set_and_converges_with_the_step() {
    if !have_lmp("lammps_reproduces_the_exported_set_and_converges_with_the_step") {
        return;
    }
    let d = tmp("lammps-rule");
    let study = d.join("ps.toml");
    std::fs::write(&study, PACKING_LAMMPS).unwrap();
    let out = d.join("export");
    ok(&jkrdem(&["export", "lammps", study.to_str().unwrap(), "--output", out.to_str().unwrap()]));
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("export.json")).unwrap()).unwrap();
    let dt = j["export"]["timestep"].as_f64().unwrap();
    let mut last = [f64::INFINITY; 2];
    for (k, f) in [1.0, 0.5, 0.25].iter().enumerate() {
        let rows = run_deck(&out, Some(dt * f));
        for (s, scene) in ["particle-particle", "particle-wall"].iter().enumerate() {
            let de = max_de(&rows, scene);
            let vs = lammps_sticking(&rows, scene);
            let target = sticking_of(&out.join("export.json"), scene);
            eprintln!(
                "{scene}: dt = {:e} s: max |de| = {de:.3e}, LAMMPS sticking velocity / jkrdem = {:.5}",
                dt * f,
                vs / target
            );
            assert!((vs / target - 1.0).abs() < 0.01, "{scene}: sticking velocity off by more than 1 %");
            if k == 0 {
                assert!(de < 5e-3, "{scene}: max |de| = {de} at the recommended step");
                let dtc = max_dt_rel(&rows, scene, 41);
                eprintln!("{scene}: max relative contact-time difference {dtc:.2e}");
                assert!(dtc < 0.01, "{scene}: contact times differ by {dtc}");
            }
            // first order in dt: halving the step must shrink the worst error
            assert!(de < 0.8 * last[s], "{scene}: max |de| {de} did not fall from {}", last[s]);
            last[s] = de;
        }
    }
}

#[test]
fn a_matched_marshall_export_gives_lammps_the_marshall_sticking_velocity() {
    if !have_lmp("a_matched_marshall_export_gives_lammps_the_marshall_sticking_velocity") {
        return;
    }
    let d = tmp("matched");
    let out = d.join("export");
    let study = root().join("studies/quickstart.toml");
    let o = jkrdem(&["export", "lammps", study.to_str().unwrap(), "--output", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "a Marshall set must be refused without --match");
    assert!(!out.join("jkrdem.lammps").exists());
    ok(&jkrdem(&[
        "export",
        "lammps",
        study.to_str().unwrap(),
        "--output",
        out.to_str().unwrap(),
        "--match",
        "sticking-velocity",
    ]));
    // The Marshall target from the normal-impact engine (quickstart: 5 um silica on steel).
    let target: f64 = ok(&jkrdem(&quickstart_args("sticking", &[]))).lines().nth(1).unwrap().parse().unwrap();
    let rows = run_deck(&out, None);
    let vs = lammps_sticking(&rows, "particle-wall");
    eprintln!("matched: LAMMPS sticking velocity {vs:e} m/s, Marshall target {target:e} m/s, ratio {:.5}", vs / target);
    assert!((vs / target - 1.0).abs() < 0.01);
    // Above it LAMMPS follows the Marshall curve up to the stated residual and its step error.
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("export.json")).unwrap()).unwrap();
    let wall = j["export"]["laws"]
        .as_array()
        .unwrap()
        .iter()
        .find(|l| l["source"]["label"] == "particle-wall")
        .unwrap()
        .clone();
    let residual = wall["matched"]["max_restitution_difference"].as_f64().unwrap();
    let speeds: Vec<String> =
        rows.iter().filter(|r| r.scene == "particle-wall" && r.k > 40).map(|r| format!("{:e}", r.v)).collect();
    let velocity = speeds.join(",");
    let csv = ok(&jkrdem(&quickstart_args("impact", &["--velocity", &velocity])));
    let header: Vec<&str> = csv.lines().find(|l| !l.starts_with('#')).unwrap().split(',').collect();
    let ie = header.iter().position(|h| *h == "e").unwrap();
    let marshall: Vec<f64> = csv
        .lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .map(|l| l.split(',').nth(ie).unwrap().parse().unwrap())
        .collect();
    let lam: Vec<f64> = rows.iter().filter(|r| r.scene == "particle-wall" && r.k > 40).map(|r| r.e).collect();
    let worst = lam.iter().zip(&marshall).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    eprintln!("matched: max |e_lammps - e_marshall| = {worst:.3e} (stated residual {residual:.3e})");
    assert!(worst < residual + 5e-3);
}

#[test]
fn a_wall_without_adhesion_is_a_flat_floor_that_lammps_reproduces() {
    if !have_lmp("a_wall_without_adhesion_is_a_flat_floor_that_lammps_reproduces") {
        return;
    }
    // The packing peer scene: its floor has surface energy 1e-9 J/m^2.
    let d = tmp("floor");
    let out = d.join("export");
    let study = root().join("benches/pack/peer_template.toml");
    ok(&jkrdem(&["export", "lammps", study.to_str().unwrap(), "--output", out.to_str().unwrap()]));
    assert!(out.join("floor.lammps").exists());
    let rows = run_deck(&out, None);
    let floor: Vec<&Row> = rows.iter().filter(|r| r.scene == "particle-floor").collect();
    assert_eq!(floor.len(), 12);
    assert!(rows.iter().all(|r| r.scene != "particle-wall"), "the sphere wall cannot resolve this neck");
    let de = floor.iter().map(|r| (r.e - r.e_jkrdem).abs()).fold(0.0, f64::max);
    let dtc = max_dt_rel(&rows, "particle-floor", 1);
    eprintln!("floor: max |de| = {de:.2e}, max relative contact-time difference {dtc:.2e}");
    // The contact time sees the modulus (t ~ E*^(-2/5)): wall/gran's E / (2 (1 - nu)) convention.
    assert!(de < 1e-3 && dtc < 0.01);
    let de_pp = max_de(&rows, "particle-particle");
    assert!(de_pp < 5e-3, "particle-particle max |de| = {de_pp}");
}

#[test]
fn import_of_the_export_is_the_set() {
    let d = tmp("roundtrip");
    let study = d.join("ps.toml");
    // The peer-mapping rolling options make every number of the set map exactly.
    let text = PACKING_LAMMPS.replace(
        "theta_crit = 0.02",
        "theta_crit = 0.02\ndamping = 0.2\nrolling_stiffness = 5.0\nrolling_friction = 0.05\nrolling_damping = 0.6",
    );
    std::fs::write(&study, text).unwrap();
    let out = d.join("export");
    ok(&jkrdem(&["export", "lammps", study.to_str().unwrap(), "--output", out.to_str().unwrap()]));
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("export.json")).unwrap()).unwrap();
    for (label, types, bodies, file) in
        [("particle-particle", "1 1", "particles", "jkrdem.lammps"), ("particle-wall", "1 2", "wall", "wall.lammps")]
    {
        let inc = out.join(file);
        let law = &j["export"]["laws"].as_array().unwrap().iter().find(|l| l["source"]["label"] == label).unwrap()
            ["source"]["law"];
        let imp: serde_json::Value = serde_json::from_str(&ok(&jkrdem(&[
            "import",
            "lammps",
            inc.to_str().unwrap(),
            "--units",
            "si",
            "--types",
            types,
            "--bodies",
            bodies,
            "--radius",
            "2e-6",
            "--density",
            "1050",
            "--json",
        ])))
        .unwrap();
        let back = &imp["law"];
        let rel = |p: &str| {
            let (a, b) = (law.pointer(p).unwrap().as_f64().unwrap(), back.pointer(p).unwrap().as_f64().unwrap());
            assert!((a / b - 1.0).abs() < 1e-12, "{label} {p}: exported {a}, imported {b}");
        };
        for p in [
            "/pair/radius",
            "/pair/mass",
            "/pair/youngs",
            "/pair/shear",
            "/pair/surface_energy",
            "/inertia",
            "/alpha",
            "/resistance/mu",
            "/resistance/rolling_stiffness",
            "/resistance/rolling_friction",
            "/resistance/rolling_damping",
            "/resistance/damping",
        ] {
            // the wall's R* differs from the pair's only through the bodies; both are exact here
            rel(p);
        }
        assert_eq!(back["rule"], "lammps");
        assert_eq!(back["resistance"]["twisting"], true);
    }
}

#[test]
fn import_reads_the_peer_benchmark_input_and_reports_against_the_real_modulus() {
    // benches/pack/in.pack: variables, continuation lines, formulas with PI and ^.
    let o = ok(&jkrdem(&[
        "import",
        "lammps",
        root().join("benches/pack/in.pack").to_str().unwrap(),
        "--radius",
        "5e-6",
        "--density",
        "2500",
        "--var",
        "Efac=0.01",
        "--real-youngs",
        "7e10",
        "--real-surface-energy",
        "0.05",
        "--json",
    ]));
    let j: serde_json::Value = serde_json::from_str(&o).unwrap();
    let alpha = j["law"]["alpha"].as_f64().unwrap();
    let target = -(5f64.sqrt()) * 0.9f64.ln() / (std::f64::consts::PI.powi(2) + 0.9f64.ln().powi(2)).sqrt();
    assert!((alpha / target - 1.0).abs() < 2e-3, "tsuji 0.86212 is alpha(e = 0.9): {alpha} vs {target}");
    assert!((j["law"]["pair"]["youngs"].as_f64().unwrap() - 7e8 / (2.0 * (1.0 - 0.17f64 * 0.17))).abs() < 1.0);
    let r = &j["reductions"];
    assert!((r["lambda"].as_f64().unwrap() - 0.01).abs() < 1e-15);
    // in.pack keeps the real surface energy at E/100: 100^(2/5) = 6.31 times the sticking law's.
    let sticking = &r["laws"][0];
    assert!((sticking["surface_energy_ratio"].as_f64().unwrap() - 0.01f64.powf(-0.4)).abs() < 1e-9);
    assert!(sticking["sticking_velocity_ratio"].as_f64().unwrap() > 4.0);
}

#[test]
fn bad_inputs_are_named_and_nothing_is_written() {
    let d = tmp("bad");
    let out = d.join("out");
    let o_str = out.to_str().unwrap();
    let no_contact = d.join("nc.toml");
    std::fs::write(
        &no_contact,
        "kind = \"packing\"\nname = \"x\"\n[particle]\nradius = 1e-6\ndensity = 1000.0\nyoungs = 1e9\npoisson = 0.3\n",
    )
    .unwrap();
    let mut cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec!["export".into(), "lammps".into(), no_contact.display().to_string(), "--output".into(), o_str.into()],
            "[contact]",
        ),
        (
            vec![
                "export".into(),
                "lammps".into(),
                d.join("missing.toml").display().to_string(),
                "--output".into(),
                o_str.into(),
            ],
            "SOURCE",
        ),
        (vec!["export".into(), "lammps".into(), d.display().to_string(), "--output".into(), o_str.into()], "fit.json"),
    ];
    let fit = d.join("fit");
    std::fs::create_dir_all(&fit).unwrap();
    std::fs::write(
        fit.join("fit.json"),
        r#"{"known": {"particle": {"radius": 1e-6, "density": 1000.0, "youngs": 1e9, "poisson": 0.3}}}"#,
    )
    .unwrap();
    cases.push((
        vec!["export".into(), "lammps".into(), fit.display().to_string(), "--output".into(), o_str.into()],
        "known.partner",
    ));
    for (args, want) in cases {
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = jkrdem(&a);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{a:?}: {err}");
        assert!(err.contains(want) && err.trim().lines().count() == 1, "{a:?}: {err}");
        assert!(!out.exists(), "{a:?} wrote {}", out.display());
    }
    let lmp_file = |name: &str, text: &str| {
        let p = d.join(name);
        std::fs::write(&p, text).unwrap();
        p.display().to_string()
    };
    let imports = [
        (lmp_file("lj.in", "units lj\npair_style granular\npair_coeff * * jkr 1 0 0.3 1 damping velocity tangential mindlin NULL 1 0.5\n"), "units lj"),
        (lmp_file("nounits.in", "pair_style granular\npair_coeff * * jkr 1e9 0 0.3 0.01 damping velocity tangential mindlin NULL 1 0.5\n"), "--units si"),
        (lmp_file("hertz.in", "units si\npair_style granular\npair_coeff * * hertz/material 1e9 0.9 0.3 tangential mindlin NULL 1 0.5\n"), "hertz/material"),
        (lmp_file("nan.in", "units si\npair_style granular\npair_coeff * * jkr 1e9 abc 0.3 0.01 damping tsuji tangential mindlin NULL 1 0.5\n"), "'abc'"),
        (lmp_file("visc.in", "units si\npair_style granular\npair_coeff * * jkr 1e9 0.5 0.3 0.01 tangential mindlin NULL 1 0.5\n"), "viscoelastic"),
    ];
    for (f, want) in imports {
        let o = jkrdem(&["import", "lammps", &f, "--radius", "1e-6", "--density", "1000"]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{f}: {err}");
        assert!(err.contains(want) && err.trim().lines().count() == 1, "{f}: {err}");
        assert!(o.stdout.is_empty());
    }
}

#[test]
fn a_fit_folder_exports_its_set_and_lammps_reproduces_it() {
    let d = tmp("fit");
    let fit = d.join("fit");
    let study = root().join("studies/fit_synthetic_ps_pair_lammps.toml");
    ok(&jkrdem(&["run", study.to_str().unwrap(), "--output", fit.to_str().unwrap(), "--quiet"]));
    ok(&jkrdem(&["export", "lammps", fit.to_str().unwrap()]));
    let out = fit.join("lammps");
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("export.json")).unwrap()).unwrap();
    let f: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(fit.join("fit.json")).unwrap()).unwrap();
    let law = &j["export"]["laws"][0]["source"]["law"];
    assert_eq!(j["export"]["laws"].as_array().unwrap().len(), 1, "a particle-pair fit has one law");
    assert_eq!(law["alpha"], f["derived"]["alpha"]);
    assert_eq!(law["pair"]["surface_energy"], f["derived"]["surface_energy"]);
    // A wall fit at a reduced modulus, exported at the real one (Marshall: matched).
    let fit2 = d.join("fit2");
    ok(&jkrdem(&[
        "run",
        root().join("studies/fit_synthetic_silica_on_si.toml").to_str().unwrap(),
        "--output",
        fit2.to_str().unwrap(),
        "--quiet",
    ]));
    let real = d.join("real");
    ok(&jkrdem(&[
        "export",
        "lammps",
        fit2.to_str().unwrap(),
        "--set",
        "real",
        "--match",
        "sticking-velocity",
        "--output",
        real.to_str().unwrap(),
    ]));
    let inc = std::fs::read_to_string(real.join("jkrdem.lammps")).unwrap();
    let wall = std::fs::read_to_string(real.join("wall.lammps")).unwrap();
    assert!(inc.contains("ASSUMED") && wall.contains("MATCHED") && inc.contains("set: real"));
    let j2: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(real.join("export.json")).unwrap()).unwrap();
    assert_eq!(j2["export"]["source"]["particle"]["youngs"].as_f64().unwrap(), 7e10);
    if !have_lmp("a_fit_folder_exports_its_set_and_lammps_reproduces_it") {
        return;
    }
    let rows = run_deck(&out, None);
    let vs = lammps_sticking(&rows, "particle-particle");
    let target = sticking_of(&out.join("export.json"), "particle-particle");
    let de = max_de(&rows, "particle-particle");
    eprintln!("fit export: LAMMPS sticking velocity / jkrdem = {:.5}, max |de| = {de:.2e}", vs / target);
    assert!((vs / target - 1.0).abs() < 0.01 && de < 5e-3);
}

/// The largest differences between LAMMPS and `jkrdem oblique` over a set of oblique
/// impacts (see [`lammps_oblique`]).
#[derive(Debug, Default)]
struct ObliqueDiffs {
    /// `e_n`, all angles, wall and pair.
    e_n: f64,
    /// `e_t` on the wall: all angles, and at 35 degrees and above.
    e_t_wall: f64,
    e_t_wall_sliding: f64,
    /// `e_t` of the pair: all angles, and at 35 degrees and above.
    e_t_pair: f64,
    e_t_pair_sliding: f64,
    /// Spin differences over the gross-sliding spin, wall and pair.
    spin_wall: f64,
    spin_pair: f64,
    /// Pairs stuck in both codes (not compared further).
    stuck: usize,
}

/// Export `study` (a packing study's sections: particle, contact, wall partner) from
/// `dir`, then run 17 oblique impacts at 0-80 degrees and speed `v` [m/s] in one LAMMPS
/// run at dt = t_H / 200, or the export's recommended step where smaller (for 30 t_H),
/// each against a second sphere (`pair granular`: the
/// line of centres turns) and, with `floor` (its `jkrdem` flags), on the exported flat
/// floor; beside `jkrdem oblique` at its default step with the particle and contact
/// flags `flags`. The pairs are
/// compared in the lab frame (jkrdem's frame at separation turned back by its `turn`);
/// they start apart by a free flight placed so that they meet on the intended line of
/// centres.
fn lammps_oblique(dir: &Path, study: &str, flags: &[&str], v: f64, mu: f64, floor: Option<&[&str]>) -> ObliqueDiffs {
    std::fs::write(dir.join("set.toml"), study).unwrap();
    let export = dir.join("export");
    ok(&jkrdem(&["export", "lammps", dir.join("set.toml").to_str().unwrap(), "--output", export.to_str().unwrap()]));
    let angles: Vec<f64> = (0..17).map(|k| 5.0 * k as f64).collect();
    let list = angles.iter().map(|a| a.to_string()).collect::<Vec<_>>().join(",");
    let speed = v.to_string();
    let jk = |partner: &[&str]| -> Vec<std::collections::HashMap<String, f64>> {
        let mut a = vec!["oblique"];
        a.extend(flags);
        a.extend(["--speed", &speed, "--angle", &list]);
        a.extend(partner);
        let text = ok(&jkrdem(&a));
        let mut lines = text.lines();
        let head: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
        lines.map(|l| head.iter().cloned().zip(l.split(',').map(|x| x.parse().unwrap_or(f64::NAN))).collect()).collect()
    };
    let wall = floor.map_or_else(Vec::new, &jk);
    let floor = floor.is_some();
    let pair = jk(&["--partner", "particle"]);
    let ej: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(export.join("export.json")).unwrap()).unwrap();
    let r: f64 = flags[flags.iter().position(|f| *f == "--radius").unwrap() + 1].parse().unwrap();
    let rho: f64 = flags[flags.iter().position(|f| *f == "--density").unwrap() + 1].parse().unwrap();
    // Atoms: per angle a pair far above the floor, and with `floor` one sphere on it.
    let n = angles.len();
    let per = if floor { 3 } else { 2 };
    let s = 6.0 * r;
    let mut data = format!(
        "oblique impacts\n\n{} atoms\n1 atom types\n\n{} {} xlo xhi\n{} {} ylo yhi\n{} {} zlo zhi\n\nAtoms # sphere\n\n",
        per * n,
        -s,
        s * n as f64,
        -s,
        s,
        -r,
        60.0 * r
    );
    let mut vel = String::from("\nVelocities\n\n");
    let tau = 1e-3 * ej["export"]["laws"][0]["hertz_time"].as_f64().unwrap();
    for (k, a) in angles.iter().enumerate() {
        let (sa, ca) = a.to_radians().sin_cos();
        let x = s * k as f64;
        let id = per * k + 1;
        let (hx, hz) = (0.5 * v * sa * tau, -0.5 * v * ca * tau);
        data.push_str(&format!("{id} 1 {} {rho} {:.17e} 0 {:.17e}\n", 2.0 * r, x - hx, 30.0 * r + r - hz));
        data.push_str(&format!("{} 1 {} {rho} {:.17e} 0 {:.17e}\n", id + 1, 2.0 * r, x + hx, 30.0 * r - r + hz));
        vel.push_str(&format!("{id} {:.17e} 0 {:.17e} 0 0 0\n", 0.5 * v * sa, -0.5 * v * ca));
        vel.push_str(&format!("{} {:.17e} 0 {:.17e} 0 0 0\n", id + 1, -0.5 * v * sa, 0.5 * v * ca));
        if floor {
            data.push_str(&format!("{} 1 {} {rho} {x} 0 {}\n", id + 2, 2.0 * r, r * 1.0001));
            vel.push_str(&format!("{} {:.17e} 0 {:.17e} 0 0 0\n", id + 2, v * sa, -v * ca));
        }
    }
    std::fs::write(dir.join("oblique.data"), data + &vel).unwrap();
    let t_h = ej["export"]["laws"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l["hertz_time"].as_f64().unwrap())
        .fold(f64::INFINITY, f64::min);
    // The export's recommended step where it is smaller (adhesive sets: 0.002 delta_C / v_s).
    let include = std::fs::read_to_string(export.join("jkrdem.lammps")).unwrap();
    let recommended: f64 =
        include.lines().find_map(|l| l.strip_prefix("timestep ")).map(|v| v.trim().parse().unwrap()).unwrap();
    let dt = (t_h / 200.0).min(recommended);
    let floor_inc = if floor { "include export/floor.lammps\n" } else { "" };
    std::fs::write(
        dir.join("in.oblique"),
        format!(
            "units si\natom_style sphere\natom_modify map array\nboundary f f f\nread_data oblique.data\n\
             include export/jkrdem.lammps\n{floor_inc}timestep {:e}\nfix nve all nve/sphere\n\
             neighbor {:e} bin\nthermo 0\nrun {}\n\
             write_dump all custom final.dump id x z vx vz omegay modify sort id format float %.17g\n",
            dt,
            0.04 * r,
            (30.0 * t_h / dt).ceil()
        ),
    )
    .unwrap();
    let o =
        Command::new("lmp").current_dir(dir).args(["-in", "in.oblique", "-log", "none", "-screen", "none"]).output();
    ok(&o.unwrap());
    let dump = std::fs::read_to_string(dir.join("final.dump")).unwrap();
    let atoms: Vec<Vec<f64>> = dump
        .split("ITEM: ATOMS")
        .last()
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(atoms.len(), per * n);
    let mut d = ObliqueDiffs::default();
    for (k, a) in angles.iter().enumerate() {
        let (sa, ca) = a.to_radians().sin_cos();
        let (vt, vn) = (v * sa, v * ca);
        // The gross-sliding spin of the wall impact, the scale of the spin differences.
        let w_scale = 2.5 * mu * 2.0 * vn / r;
        let (pi, pj) = (&atoms[per * k], &atoms[per * k + 1]);
        let p = &pair[k];
        if p["stuck"] == 1.0 {
            // Stuck in jkrdem: still in contact, orbiting, in LAMMPS (centres closer than 2 r).
            let dist = ((pi[1] - pj[1]).powi(2) + (pi[2] - pj[2]).powi(2)).sqrt();
            assert!(dist < 2.0 * r, "{a} deg: stuck in jkrdem only");
            d.stuck += 1;
            continue;
        }
        // jkrdem's pair in the lab frame: e_n v_n along n(turn), u_out along t(turn).
        let (st, ct) = p["turn"].sin_cos();
        let (u_out, v_out) = (p["v_t_out"], p["e_n"] * vn);
        let (dvx, dvz) = (v_out * st + u_out * ct, v_out * ct - u_out * st);
        let (lx, lz) = (pi[3] - pj[3], pi[4] - pj[4]);
        d.e_n = d.e_n.max((lz - dvz).abs() / vn);
        if vt > 0.0 {
            d.e_t_pair = d.e_t_pair.max((lx - dvx).abs() / vt);
            if *a >= 35.0 {
                d.e_t_pair_sliding = d.e_t_pair_sliding.max((lx - dvx).abs() / vt);
            }
        }
        d.spin_pair =
            d.spin_pair.max((pi[5] - p["spin_out"]).abs().max((pj[5] - p["partner_spin_out"]).abs()) / (0.5 * w_scale));
        if floor {
            let (fl, w) = (&atoms[per * k + 2], &wall[k]);
            d.e_n = d.e_n.max((fl[4] / vn - w["e_n"]).abs());
            if vt > 0.0 {
                d.e_t_wall = d.e_t_wall.max((fl[3] / vt - w["e_t"]).abs());
                if *a >= 35.0 {
                    d.e_t_wall_sliding = d.e_t_wall_sliding.max((fl[3] / vt - w["e_t"]).abs());
                }
            }
            d.spin_wall = d.spin_wall.max((fl[5] - w["spin_out"]).abs() / w_scale);
        }
    }
    eprintln!("oblique vs LAMMPS: {d:?}");
    d
}

/// Oblique impacts side by side: the alumina sphere on glass (no adhesion in effect,
/// e_n = 0.999, mu = 0.092, no rolling), 17 angles 0-80 degrees at 3.9 m/s, on the
/// exported flat floor (`fix wall/gran ... tangential mindlin`) and against a second
/// sphere (`pair granular ... tangential mindlin`), in one LAMMPS run. The allowances
/// are what this build measures, with margin (docs/oblique.md, "LAMMPS").
#[test]
fn oblique_impacts_agree_with_lammps_on_a_wall_and_between_two_spheres() {
    if !have_lmp("oblique_impacts_agree_with_lammps_on_a_wall_and_between_two_spheres") {
        return;
    }
    let dir = tmp("oblique");
    let study = "kind = \"packing\"\nname = \"alumina_on_glass\"\n\
         [particle]\nradius = 2.5e-3\ndensity = 4000.0\nyoungs = 3.8e11\npoisson = 0.23\n\
         [contact]\nsurface_energy = 1e-9\ndamping = { restitution = 0.999 }\nbreak_rule = \"lammps\"\n\
         [contact.resistance]\nmu = 0.092\nrolling = false\ntwisting = false\n\
         [partner]\nkind = \"wall\"\nyoungs = 7e10\npoisson = 0.25\n\
         [deposition]\ncount = 1\nbox_width = 4.0\nvelocity = 3.9\n";
    let mut flags = common::ALUMINA.to_vec();
    flags.extend(["--restitution", "0.999", "--break", "lammps", "--friction", "0.092", "--no-rolling"]);
    let wall = ["--wall-youngs", "7e10", "--wall-poisson", "0.25"];
    let d = lammps_oblique(&dir, study, &flags, 3.9, 0.092, Some(&wall));
    // Measured 2026-12-15: e_n 3.4e-6; gross sliding 2.3e-4 (wall and pair); all angles:
    // pair 1.5e-3 in e_t, 1.2e-3 in spin; wall 6.4e-3 and 5.8e-3 (micro-slip, 5-15
    // degrees: LAMMPS's flat wall differs there, its pair does not; docs/oblique.md).
    assert!(d.e_n < 2e-5, "{d:?}");
    assert!(d.e_t_wall_sliding < 5e-4 && d.e_t_pair_sliding < 5e-4, "{d:?}");
    assert!(d.e_t_pair < 3e-3 && d.spin_pair < 3e-3, "{d:?}");
    assert!(d.e_t_wall < 1e-2 && d.spin_wall < 1e-2, "{d:?}");
}

/// Adhesive pairs with rolling resistance side by side: the packing peer scene's
/// material (5 um, E = 7e8 Pa, gamma = 0.05 J/m^2, e = 0.9, mu = 0.5, the lammps break)
/// with a constant rolling spring and its dashpot (`rolling sds`, mapped exactly) and
/// no twisting, 17 angles 0-80 degrees at 3 times the sticking velocity, in one LAMMPS
/// run.
#[test]
fn adhesive_oblique_pairs_with_rolling_agree_with_lammps() {
    if !have_lmp("adhesive_oblique_pairs_with_rolling_agree_with_lammps") {
        return;
    }
    let dir = tmp("oblique-adhesive");
    let study = "kind = \"packing\"\nname = \"adhesive_pairs\"\n\
         [particle]\nradius = 5e-6\ndensity = 2500.0\nyoungs = 7e8\npoisson = 0.17\n\
         [contact]\nsurface_energy = 0.05\ndamping = { restitution = 0.9 }\nbreak_rule = \"lammps\"\n\
         [contact.resistance]\nmu = 0.5\ndamping = 0.0642\nrolling_stiffness = 0.5\nrolling_damping = 0.3\nrolling_friction = 0.1\ntwisting = false\n\
         [partner]\nkind = \"wall\"\nyoungs = 7e8\npoisson = 0.17\nsurface_energy = 1e-9\n\
         [deposition]\ncount = 1\nbox_width = 4.0\nvelocity = 0.5\n";
    let flags = [
        "--radius",
        "5e-6",
        "--density",
        "2500",
        "--youngs",
        "7e8",
        "--poisson",
        "0.17",
        "--surface-energy",
        "0.05",
        "--restitution",
        "0.9",
        "--break",
        "lammps",
        "--friction",
        "0.5",
        "--rolling-stiffness",
        "0.5",
        "--rolling-damping",
        "0.3",
        "--rolling-friction",
        "0.1",
        "--tangential-damping",
        "0.0642",
        "--step",
        "0.0125",
    ];
    let d = lammps_oblique(&dir, study, &flags, 1.0, 0.5, None);
    // Measured 2026-12-15 (LAMMPS at the export's recommended step, jkrdem at h = 0.0125;
    // at its default step jkrdem's e_t is off by up to 1e-2 in adhesive micro-slip,
    // docs/oblique.md): e_n 2.7e-4, e_t 2.2e-3 (7.8e-4 at 35 degrees and above), spin
    // 6.4e-4 of the gross-sliding spin; the 80-degree pair sticks in both.
    assert_eq!(d.stuck, 1, "{d:?}");
    assert!(d.e_n < 1e-3 && d.e_t_pair < 5e-3 && d.spin_pair < 3e-3, "{d:?}");
    assert!(d.e_t_pair_sliding < 2e-3, "{d:?}");
}
