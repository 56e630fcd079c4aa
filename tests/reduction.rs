//! Reduction laws (model.md §5): their arithmetic, that `sticking` and `fast` keep
//! binary impacts while `none` and `linear` do not, the reduce study's answer, and a
//! too large step caught with its cause.

use jkrdem::contact::reduction::{MaterialSet, Reduction, ReductionLaw};
use jkrdem::prelude::*;
use jkrdem::scene::impact::scaled_impact;

const REAL: MaterialSet = MaterialSet {
    youngs: 7e10,
    wall_youngs: Some(2e11),
    surface_energy: 0.05,
    friction: 0.3,
    rolling_angle: 0.01,
    rolling_stiffness: 1.0,
};

/// Write `study` into a fresh temporary folder named by `tag` and run it there; returns
/// the folder and the outcome (written to `out/` inside it).
fn run_in_temp(tag: &str, study: &str) -> (std::path::PathBuf, jkrdem::study::StudyOutcome) {
    let dir = std::env::temp_dir().join(format!("{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("study.toml");
    std::fs::write(&f, study).unwrap();
    let out =
        jkrdem::study::run_study(&f, &jkrdem::study::RunOptions::into_dir(dir.join("out")), &jkrdem::observe::Silent)
            .unwrap();
    (dir, out)
}

#[test]
fn arithmetic_of_each_law() {
    for lambda in [0.5, 1e-2, 1e-4] {
        let l: f64 = lambda;
        for law in ReductionLaw::ALL {
            let r = Reduction::new(law, l).unwrap().apply(&REAL);
            assert!((r.set.youngs / REAL.youngs - l).abs() < 1e-15);
            assert!((r.set.wall_youngs.unwrap() / 2e11 - l).abs() < 1e-15);
            let (g, mu, th, kr) = match law {
                ReductionLaw::None => (1.0, 1.0, 1.0, 1.0),
                ReductionLaw::Sticking => (l.powf(0.4), 1.0, 1.0, 1.0),
                ReductionLaw::Fast => (l.powf(0.4), l.powf(-0.4), l.powf(-0.4), l.powf(-0.4)),
                ReductionLaw::FastLimits => (l.powf(0.4), l.powf(-0.4), l.powf(-0.4), 1.0),
                ReductionLaw::Linear => (l, 1.0, 1.0, 1.0),
            };
            assert!((r.set.surface_energy / (0.05 * g) - 1.0).abs() < 1e-14, "{law:?}");
            assert!((r.set.friction / (0.3 * mu) - 1.0).abs() < 1e-14, "{law:?}");
            assert!((r.set.rolling_angle / (0.01 * th) - 1.0).abs() < 1e-14, "{law:?}");
            assert!((r.set.rolling_stiffness / kr - 1.0).abs() < 1e-14, "{law:?}");
            assert_eq!(r.changes.len(), 6);
        }
    }
    // `fast` keeps the sliding and rolling limits mu F_C and F_C theta at their real values.
    let r = Reduction::new(ReductionLaw::Fast, 1e-3).unwrap().apply(&REAL);
    assert!((r.set.friction * r.set.surface_energy / (REAL.friction * REAL.surface_energy) - 1.0).abs() < 1e-13);
    assert!(
        (r.set.rolling_angle * r.set.surface_energy / (REAL.rolling_angle * REAL.surface_energy) - 1.0).abs() < 1e-13
    );
    // ... and `fast` also the rolling spring c_R 4 F_C ah^(3/2) (and so its dashpot).
    assert!((r.set.rolling_stiffness * r.set.surface_energy / REAL.surface_energy - 1.0).abs() < 1e-13);
    let l = Reduction::new(ReductionLaw::FastLimits, 1e-3).unwrap().apply(&REAL);
    assert_eq!(
        (l.set.friction, l.set.rolling_angle, l.set.surface_energy),
        (r.set.friction, r.set.rolling_angle, r.set.surface_energy)
    );
    assert_eq!(l.set.rolling_stiffness, 1.0);
    assert!(Reduction::new(ReductionLaw::Fast, 0.0).is_err());
    assert!(Reduction::new(ReductionLaw::Fast, 1.5).is_err());
}

fn model(set: &MaterialSet) -> ImpactModel {
    let p = Particle::new(5e-6, 2500.0, set.youngs, 0.17).unwrap();
    let w = Partner::wall(set.wall_youngs.unwrap(), 0.29).unwrap();
    ImpactModel::new(p, w, set.surface_energy, Damping::Alpha(0.3), BreakRule::Marshall).unwrap()
}

#[test]
fn sticking_and_fast_keep_impacts_none_and_linear_do_not() {
    let integ = Integrator::default();
    let real = model(&REAL);
    let vs = sticking_velocity(&real, &integ, 1e-7).unwrap();
    let speeds = grid(0.5 * vs, 50.0 * vs, 40, true);
    let e_real = sweep(&real, &speeds, &integ).unwrap();
    for law in ReductionLaw::ALL {
        let m = model(&Reduction::new(law, 1e-2).unwrap().apply(&REAL).set);
        let e = sweep(&m, &speeds, &integ).unwrap();
        let de = e.iter().zip(&e_real).map(|(a, b)| (a.e - b.e).abs()).fold(0.0, f64::max);
        let dvs = (sticking_velocity(&m, &integ, 1e-7).unwrap() / vs - 1.0).abs();
        match law {
            ReductionLaw::Sticking | ReductionLaw::Fast | ReductionLaw::FastLimits => {
                assert!(de < 1e-9 && dvs < 1e-6, "{law:?}: {de} {dvs}")
            }
            ReductionLaw::None | ReductionLaw::Linear => assert!(de > 0.1 && dvs > 0.3, "{law:?}: {de} {dvs}"),
        }
    }
    // The undamped sticking velocity moves as the record says.
    for law in ReductionLaw::ALL {
        let r = Reduction::new(law, 1e-2).unwrap().apply(&REAL);
        let ratio = model(&r.set).undamped_sticking_velocity() / real.undamped_sticking_velocity();
        let expect = 1e-2f64.powf(law.exponents().0 * 5.0 / 6.0 - 1.0 / 3.0);
        assert!((ratio / expect - 1.0).abs() < 1e-12, "{law:?}");
    }
}

fn study_text(steps: &str) -> String {
    format!(
        r#"
kind = "reduce"
name = "t"
[particle]
radius = 5e-6
density = 2500.0
youngs = 7e10
poisson = 0.17
[partner]
kind = "wall"
youngs = 2e11
poisson = 0.29
[contact]
surface_energy = 0.05
damping = {{ alpha = 0.3 }}
[reduce]
lambdas = [0.1, 0.01, 1e-3, 1e-4]
tolerance = 0.01
overlap_limit = 0.05
[impacts]
from = 0.5
to = 100.0
count = 20
{steps}
"#
    )
}

#[test]
fn reduce_study_finds_the_largest_safe_lambda() {
    let dir = std::env::temp_dir().join(format!("jkrdem-reduce-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("r.toml");
    std::fs::write(&f, study_text("[stability]\nsteps = [0.1, 0.2, 0.4, 0.8, 1.6, 3.2, 6.4]")).unwrap();
    let out =
        jkrdem::study::run_study(&f, &jkrdem::study::RunOptions::into_dir(dir.join("out")), &jkrdem::observe::Silent)
            .unwrap();
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.output.join("reduce.json")).unwrap()).unwrap();
    let json = json["impacts"].clone();
    let ans = json["answer"].as_array().unwrap();
    let get = |law: &str| ans.iter().find(|a| a["law"] == law).unwrap().clone();
    let rows = json["rows"].as_array().unwrap();
    let ov = |law: &str, lam: f64| {
        rows.iter().find(|r| r["law"] == law && r["lambda"] == lam).unwrap()["max_relative_overlap"].as_f64().unwrap()
    };
    // sticking and fast: exact impacts, so only the overlap at the top speed limits them; it
    // grows as lambda^(-2/5) from the real run's, which predicts the answer.
    let predicted = [0.1, 0.01, 1e-3, 1e-4]
        .into_iter()
        .filter(|&l: &f64| ov("sticking", 1.0) * l.powf(-0.4) <= 0.05)
        .fold(1.0, f64::min);
    assert!(predicted < 1.0, "the test needs a reduction that passes");
    for law in ["sticking", "fast"] {
        let a = get(law);
        assert_eq!(a["smallest_lambda"].as_f64().unwrap(), predicted, "{law}: {a}");
        assert!(a["error"].as_f64().unwrap() < 1e-9);
        assert!(a["first_failure"][1].as_str().unwrap().contains("overlap"));
    }
    for law in ["none", "linear"] {
        let a = get(law);
        assert!(a["smallest_lambda"].is_null(), "{law}: {a}");
        assert!(a["first_failure"][1].as_str().unwrap().contains("tolerance"));
    }
    // The overlap grows as lambda^(-2/5) under sticking.
    assert!((ov("sticking", 1e-4) / ov("sticking", 1.0) / 1e-4f64.powf(-0.4) - 1.0).abs() < 1e-6);
    // The stability sweep: error grows with the step, and the sweep ends at a diagnosed failure.
    let st = json["stability"].as_array().unwrap();
    let errs: Vec<f64> = st.iter().filter_map(|s| s["error"].as_f64()).collect();
    assert!(errs.windows(2).all(|w| w[1] > w[0]), "{errs:?}");
    let fail = st.last().unwrap()["failure"].as_str().unwrap();
    assert!(fail.contains("energy grew") || fail.contains("non-finite"), "{fail}");
    assert!(fail.contains("too large"));
    for f in ["reduce.csv", "reduce.json", "tradeoff.svg", "stability.csv", "stability.svg"] {
        assert!(out.output.join(f).exists(), "{f}");
    }
}

#[test]
fn too_large_step_is_caught_with_its_cause() {
    let integ = Integrator { step: 6.4, max_steps: 10_000_000 };
    let mut caught = 0;
    for v in [2.0, 5.0, 20.0, 100.0] {
        match scaled_impact(0.3, BreakRule::Marshall, v, &integ) {
            Ok(_) => {}
            Err(e) => {
                let s = e.to_string();
                assert!(s.contains("too large") && (s.contains("energy grew") || s.contains("non-finite")), "{s}");
                caught += 1;
            }
        }
    }
    assert!(caught >= 3, "a step of 6.4 must fail in most impacts");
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
time_step_factors = [0.05, 0.1, 0.3, 0.5]
"#;

#[test]
fn packing_reduction_compares_laws_over_seeds() {
    let (dir, out) = run_in_temp("jkrdem-reduce-pack", PACKING_STUDY);
    let f = dir.join("study.toml");
    for name in ["reduce_packing.csv", "tradeoff_packing.svg", "stability_packing.svg", "reduce.json"] {
        assert!(out.output.join(name).exists(), "{name}");
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.output.join("reduce.json")).unwrap()).unwrap();
    let p = &json["packing"];
    let rows = p["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 4, "two laws x (real + one factor)");
    let row = |law: &str, lam: f64| rows.iter().find(|r| r["law"] == law && r["lambda"] == lam).unwrap().clone();
    // The real rows are the reference: no error, KS distance 0, speed-up 1.
    for law in ["fast", "none"] {
        let r = row(law, 1.0);
        assert_eq!(r["error_packing_fraction"], 0.0);
        assert_eq!(r["ks_local_fraction"], 0.0);
        assert_eq!(r["speedup_steps"], 1.0);
        assert!(r["packing_fraction"].as_f64().unwrap() > 0.1 && r["packing_fraction"].as_f64().unwrap() < 0.7);
        assert_eq!(r["runs"].as_array().unwrap().len(), 2);
    }
    // Overlaps: the fast law keeps impacts self-similar, so contact lengths grow as
    // lambda^(-2/5) = 2.5; under `none` the JKR lengths a0^2/R grow as lambda^(-2/3) = 4.6.
    let ov = |law: &str, lam: f64| row(law, lam)["max_relative_overlap"].as_f64().unwrap();
    let (fast, none) = (ov("fast", 0.1) / ov("fast", 1.0), ov("none", 0.1) / ov("none", 1.0));
    assert!((1.5..4.0).contains(&fast), "fast overlap ratio {fast}");
    assert!(none > fast, "none {none} vs fast {fast}");
    assert_eq!(p["answer"].as_array().unwrap().len(), 2);
    // The time-step sweep stops at a diagnosed failure or runs every factor.
    let st = p["stability"].as_array().unwrap();
    assert!(!st.is_empty());
    if let Some(f) = st.iter().find_map(|s| s["failure"].as_str()) {
        assert!(f.contains("limit") || f.contains("non-finite") || f.contains("overlap") || f.contains("moved"), "{f}");
    }
    // Bad packing inputs are refused before anything runs.
    let bad = PACKING_STUDY.replace("seeds = [1, 2]", "seeds = [1]");
    std::fs::write(&f, bad).unwrap();
    let e =
        jkrdem::study::run_study(&f, &jkrdem::study::RunOptions::into_dir(dir.join("bad")), &jkrdem::observe::Silent)
            .unwrap_err();
    assert!(e.to_string().contains("packing.seeds") && e.exit_code() == 2, "{e}");
    assert!(!dir.join("bad").exists());
}

/// A stream scene that ends at a fixed simulated time (`max_time`, before it settles).
const STREAM_STUDY: &str = r#"
kind = "reduce"
name = "stream"
[reduce]
laws = ["fast", "none"]
lambdas = [0.1, 0.01]
[packing]
seeds = [1, 2]
[particle]
radius = 2.5e-6
density = 2500.0
youngs = 7.0e8
poisson = 0.17
[contact]
surface_energy = 0.01
damping = { alpha = 0.2 }
[deposition]
count = 30
box_width = 4.0
velocity = 0.2
stream_fraction = 0.3
[run]
time_step_factor = 0.1
rest_time = 1000
max_time = 1.5e-4
[structure]
bottom_margin = 0.5
top_margin = 0.5
"#;

#[test]
fn reduced_runs_keep_the_physical_durations_and_take_fewer_steps() {
    use jkrdem::study::reduce::depositions::PackingScene;
    use jkrdem::study::reduce::ReduceStudy;
    let scene_of = |text: &str| -> jkrdem::Result<PackingScene> {
        let s: ReduceStudy = toml::from_str(text).unwrap();
        Ok(s.packing_scene()?.expect("a packing scene"))
    };
    // The rest duration and the time limit are carried over in seconds.
    let scene = scene_of(STREAM_STUDY).unwrap();
    let real = scene.spec(&scene.real(), 1);
    for law in [ReductionLaw::Fast, ReductionLaw::None] {
        let red = scene.spec(&Reduction::new(law, 1e-2).unwrap().apply(&scene.real()).set, 1);
        let (tr, tl) = (real.collision_time(), red.collision_time());
        assert!((tl / tr - 1e-2f64.powf(-0.4)).abs() < 1e-9, "t_c grows as lambda^(-2/5)");
        assert!((red.run.rest_time * tl / (real.run.rest_time * tr) - 1.0).abs() < 1e-12);
        assert_eq!(red.max_time(), real.max_time());
    }
    // The shipped packing reduction studies describe valid scenes.
    for f in ["studies/reduce_packing.toml", "studies/reduce_packing_quick.toml"] {
        let text = std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(f)).unwrap();
        scene_of(&text).unwrap();
    }
    // The runs end at the same simulated time: steps fall as lambda^(2/5).
    let (dir, out) = run_in_temp("jkrdem-reduce-stream", STREAM_STUDY);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.output.join("reduce.json")).unwrap()).unwrap();
    for r in json["packing"]["rows"].as_array().unwrap() {
        let lam = r["lambda"].as_f64().unwrap();
        let (got, expect) = (r["speedup_steps"].as_f64().unwrap(), lam.powf(-0.4));
        assert_eq!(r["speedup_expected"].as_f64().unwrap(), expect);
        assert!((got / expect - 1.0).abs() < 2e-3, "{} lambda {lam}: speed-up {got} vs {expect}", r["law"]);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The paper's finding on the shipped packing scene (studies/reduce_packing.toml,
/// 9.6e9 particle-steps, 6-16 minutes on 2 cores; run with `cargo test --release -- --ignored`): at
/// `lambda = 1e-2`, `fast` keeps the packing fraction and the coordination number
/// within 2 seed-to-seed sd of the real runs, while `none` moves the packing fraction
/// by more than 2 sd.
#[test]
#[ignore = "9.6e9 particle-steps (6-16 minutes on 2 cores): the shipped packing reduction study"]
fn fast_keeps_the_packing_none_does_not() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = std::env::temp_dir().join(format!("jkrdem-reduce-paper-{}", std::process::id()));
    let out = jkrdem::study::run_study(
        &root.join("studies/reduce_packing.toml"),
        &jkrdem::study::RunOptions::into_dir(&dir),
        &jkrdem::observe::Silent,
    )
    .unwrap();
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.output.join("reduce.json")).unwrap()).unwrap();
    let rows = json["packing"]["rows"].as_array().unwrap();
    let row = |law: &str| rows.iter().find(|r| r["law"] == law && r["lambda"] == 0.01).unwrap();
    let err = |law: &str, what: &str| row(law)[what].as_f64().unwrap().abs();
    assert!(err("fast", "error_packing_fraction") < 2.0, "{}", row("fast"));
    assert!(err("fast", "error_coordination") < 2.0, "{}", row("fast"));
    assert!(err("none", "error_packing_fraction") > 2.0, "{}", row("none"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// A small oblique reduction study: the reduce_impacts material with `mu = 0.1`, no
/// rolling resistance, two speeds (10 and 19 real sticking velocities) and four angles,
/// the two largest in gross sliding.
const OBLIQUE_STUDY: &str = r#"
kind = "reduce"
name = "ro"
[particle]
radius = 5e-6
density = 2500.0
youngs = 7e10
poisson = 0.17
[partner]
kind = "wall"
youngs = 2e11
poisson = 0.29
[contact]
surface_energy = 0.05
damping = { restitution = 0.9 }
[contact.resistance]
mu = 0.1
rolling = false
slip_rule = "total"
[reduce]
laws = ["none", "sticking", "fast"]
lambdas = [0.1, 1e-3]
[oblique]
speeds = [0.5, 1.0]
angles = [0.0, 30.0, 60.0, 75.0]
"#;

/// Without rolling resistance the oblique particle-wall problem under `sticking` (`gamma
/// lambda^(2/5)`, `mu` kept) is self-similar but for the lever `r - delta` (forces
/// scale by `lambda^(2/5)`, lengths and times by `lambda^(-2/5)`, so does `k_T = 8 G a`
/// against the normal stiffness; the limit `mu |F_ne + 2 F_C|` scales with the forces
/// only if `mu` is kept): in gross sliding `e_t` does not involve the lever and is
/// reproduced to rounding; elsewhere the error stays below the growth of
/// `delta_max / r`. `fast` multiplies `mu` by `lambda^(-2/5)` and fails at once.
#[test]
fn oblique_reduction_sticking_is_self_similar_fast_is_not() {
    let (dir, out) = run_in_temp("jkrdem-reduce-oblique", OBLIQUE_STUDY);
    for name in [
        "reduce_oblique.csv",
        "reduce_oblique_impacts.csv",
        "tradeoff_oblique.svg",
        "oblique_tangential.svg",
        "oblique_spin.svg",
        "reduce.json",
    ] {
        assert!(out.output.join(name).exists(), "{name}");
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.output.join("reduce.json")).unwrap()).unwrap();
    let o = &json["oblique"];
    let rows = o["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 9, "three laws x (real + two factors)");
    let row = |law: &str, lam: f64| rows.iter().find(|r| r["law"] == law && r["lambda"] == lam).unwrap().clone();
    let num = |r: &serde_json::Value, k: &str| r[k].as_f64().unwrap_or_else(|| panic!("{k}: {r}"));
    for law in ["none", "sticking", "fast"] {
        let r = row(law, 1.0);
        assert_eq!(num(&r, "error"), 0.0, "{law}: the real run is its own reference");
        assert_eq!(r["impacts"], 8);
    }
    // The real run slides throughout at the two largest angles of both speeds.
    assert_eq!(row("sticking", 1.0)["sliding"], 4);
    let table = std::fs::read_to_string(out.output.join("reduce_oblique_impacts.csv")).unwrap();
    let mut rdr = csv::ReaderBuilder::new().comment(Some(b'#')).from_reader(table.as_bytes());
    let head = rdr.headers().unwrap().clone();
    let col = |n: &str| head.iter().position(|h| h == n).unwrap();
    let (mut sliding_checked, real_ov) = (0, num(&row("sticking", 1.0), "max_relative_overlap"));
    for rec in rdr.records() {
        let rec = rec.unwrap();
        let f = |n: &str| rec[col(n)].parse::<f64>().unwrap();
        if &rec[col("law")] == "sticking" && &rec[col("regime")] == "sliding" {
            let d = (f("e_t") - f("e_t_real")).abs();
            assert!(d < 1e-12, "sticking, gross sliding at {} deg: |de_t| = {d}", f("angle"));
            sliding_checked += 1;
        }
    }
    assert_eq!(sliding_checked, 12, "four sliding impacts in each of three sticking rows");
    for lam in [0.1, 1e-3] {
        let s = row("sticking", lam);
        let grown = num(&s, "max_relative_overlap") - real_ov;
        assert!(num(&s, "error") > 0.0 && num(&s, "error") < grown, "sticking {lam}: {s} (delta_max/r grew {grown})");
        let fast = row("fast", lam);
        assert!(num(&fast, "error") > 0.1, "fast {lam}: {fast}");
        assert!(num(&fast, "sliding") < 4.0, "fast {lam}: the larger friction ends the gross sliding");
    }
    let ans = o["answer"].as_array().unwrap();
    let get = |law: &str| ans.iter().find(|a| a["law"] == law).unwrap().clone();
    assert_eq!(get("sticking")["smallest_lambda"], 1e-3);
    assert!(get("fast")["smallest_lambda"].is_null());
    assert!(get("fast")["first_failure"][1].as_str().unwrap().contains("tolerance"));
    // The shipped study (under a second): the answers docs/reduction.md reports.
    let shipped = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/reduce_oblique.toml");
    let out = jkrdem::study::run_study(
        &shipped,
        &jkrdem::study::RunOptions::into_dir(dir.join("shipped")),
        &jkrdem::observe::Silent,
    )
    .unwrap();
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.output.join("reduce.json")).unwrap()).unwrap();
    let both = json["binary_answer"].as_array().unwrap();
    let lam = |law: &str| both.iter().find(|a| a["law"] == law).unwrap()["smallest_lambda"].as_f64();
    assert_eq!(lam("sticking"), Some(0.03));
    for law in ["none", "fast", "fast_limits", "linear"] {
        assert_eq!(lam(law), None, "{law}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_oblique_reduction_inputs_are_refused_before_anything_runs() {
    let dir = std::env::temp_dir().join(format!("jkrdem-reduce-oblique-bad-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    for (from, to, want) in [
        ("angles = [0.0, 30.0, 60.0, 75.0]", "angles = [0.0, 90.0]", "oblique.angle"),
        ("angles = [0.0, 30.0, 60.0, 75.0]", "from = 0.0\nto = 95.0\ncount = 3", "[0, 90)"),
        ("speeds = [0.5, 1.0]", "speeds = [-0.5, 1.0]", "oblique.speeds"),
        ("speeds = [0.5, 1.0]", "speeds = [0.5]\nspin = nan", "oblique.spin"),
        ("speeds = [0.5, 1.0]", "speeds = [0.5, inf]", "oblique.speeds"),
    ] {
        let text = OBLIQUE_STUDY.replace(from, to);
        assert_ne!(text, OBLIQUE_STUDY, "{from}");
        let f = dir.join("bad.toml");
        std::fs::write(&f, text).unwrap();
        let out = dir.join("out");
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_jkrdem"))
            .args(["run", f.to_str().unwrap(), "--output", out.to_str().unwrap()])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{want}: {err}");
        assert!(err.contains(want) && err.trim().lines().count() == 1, "{want}: {err}");
        assert!(!out.exists(), "{want}: no output folder");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
