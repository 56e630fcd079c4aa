//! The tangential fit (`kind = "fit_oblique"`): recovery of known friction and
//! tangential damping from synthetic noisy data within the reported intervals, a
//! parameter the data cannot carry flagged, the shipped data regenerating, the study
//! through the binary, and its refusals (exit 2, nothing written).

use jkrdem::contact::Resistance;
use jkrdem::numerics::mcmc::McmcSettings;
use jkrdem::study::fit::tangential::synth::{alumina, alumina_law, render_shipped, synthetic, ObliqueSynthetic};
use jkrdem::study::fit::tangential::{fit, FreeParam, ObliqueData, Param, TangentialProblem, TangentialSettings};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn jkrdem(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_jkrdem")).args(args).output().expect("binary runs")
}

fn tmp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("jkrdem-fit-oblique-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A short sampler: a few seconds in release.
fn quick(seed: u64) -> TangentialSettings {
    TangentialSettings {
        starts: 2,
        seed,
        profiles: false,
        mcmc: Some(McmcSettings { walkers: 8, samples: 1600, burn_in: 100, seed, ..McmcSettings::default() }),
        ..TangentialSettings::default()
    }
}

/// e_t alone, 14 angles 5-70 deg, sd 0.01: the known mu = 0.092 lies inside the
/// posterior 95% interval and inside the linearised one; the interval's width agrees
/// with the linearised sd (1.96 sd each side, within 40%) and is narrow (< 0.01).
#[test]
fn recovers_mu_from_noisy_tangential_restitution() {
    let mut spec: ObliqueSynthetic = alumina().unwrap();
    spec.angles = (1..=14).map(|k| 5.0 * k as f64).collect();
    spec.seed = 11;
    let (full, _) = synthetic(&spec).unwrap();
    let mut data = full.clone();
    data.series.truncate(1); // e_t only
    let data = ObliqueData::new(data.angle, data.speed, "header", data.series, "e_t only").unwrap();
    let free = vec![FreeParam::new(Param::Mu, 0.0, 0.5).unwrap()];
    let mut law = spec.law;
    law.resistance.mu = 0.3; // the start, far from the truth
    let p = TangentialProblem::new(&data, law, free, spec.integ);
    let (r, chain) = fit(&p, &quick(3)).unwrap();
    let mu = &r.parameters[0];
    let (lo, hi) = mu.interval_95.unwrap();
    assert!(lo < 0.092 && 0.092 < hi, "mu = {} [{lo}, {hi}]", mu.value);
    assert!((mu.value - 0.092).abs() < 1.96 * mu.sd, "mu = {} +- {}", mu.value, mu.sd);
    let width = hi - lo;
    assert!((width / (2.0 * 1.96 * mu.sd) - 1.0).abs() < 0.4, "95% width {width} against sd {}", mu.sd);
    assert!(width < 0.01 && width > 1e-4, "95% width {width}");
    assert!(mu.identified && r.flags.is_empty(), "{:?}", r.flags);
    assert_eq!(chain.unwrap().samples.len(), 1600);
    assert!(r.identifiability.rows_sliding >= 7, "{:?}", r.identifiability);
}

/// The shipped set (e_t, rebound angle and spin): mu and the tangential damping (true:
/// the normal alpha) both inside their posterior 95% intervals, both determined.
#[test]
fn recovers_mu_and_tangential_damping_from_the_shipped_set() {
    let path = root().join("studies/data/synthetic_alumina_oblique.csv");
    let data = ObliqueData::read(&path).unwrap();
    let truth = alumina_law().unwrap();
    let free =
        vec![FreeParam::new(Param::Mu, 0.0, 0.5).unwrap(), FreeParam::new(Param::TangentialDamping, 0.0, 1.0).unwrap()];
    let mut law = truth;
    law.resistance.mu = 0.3;
    let p = TangentialProblem::new(&data, law, free, jkrdem::scene::impact::Integrator::default());
    let (r, _) = fit(&p, &quick(5)).unwrap();
    for (e, t) in r.parameters.iter().zip([0.092, truth.alpha]) {
        let (lo, hi) = e.interval_95.unwrap();
        assert!(lo < t && t < hi, "{} = {} [{lo}, {hi}], true {t}", e.name, e.value);
        assert!(e.identified, "{}: {}", e.name, e.verdict);
    }
    assert!(r.misfit.reduced_chi2 < 1.5 && r.misfit.reduced_chi2 > 0.6, "{}", r.misfit.reduced_chi2);
}

/// Without adhesion the rolling couple has no effect: theta_crit, freed beside mu, is
/// flagged as not identifiable (and left to its bounds) while mu stays determined.
#[test]
fn a_parameter_the_data_cannot_carry_is_flagged() {
    let mut spec = alumina().unwrap();
    spec.angles = (1..=14).map(|k| 5.0 * k as f64).collect();
    spec.law.resistance = Resistance { rolling: true, ..spec.law.resistance };
    let (data, _) = synthetic(&spec).unwrap();
    let free = vec![FreeParam::new(Param::Mu, 0.0, 0.5).unwrap(), FreeParam::new(Param::ThetaCrit, 0.0, 0.1).unwrap()];
    let p = TangentialProblem::new(&data, spec.law, free, spec.integ);
    let (r, _) = fit(&p, &quick(7)).unwrap();
    let (mu, th) = (&r.parameters[0], &r.parameters[1]);
    assert!(mu.identified, "{}", mu.verdict);
    assert!(!th.identified, "{}", th.verdict);
    assert!(th.posterior.unwrap().sd > 0.5 * th.prior_sd, "{:?}", th.posterior);
    assert!(r.flags.iter().any(|f| f.starts_with("theta_crit is not identifiable")), "{:?}", r.flags);
    assert_eq!(r.identifiability.not_determined, vec!["theta_crit".to_string()]);
}

#[test]
fn shipped_oblique_data_regenerate() {
    for (name, text) in render_shipped().unwrap() {
        let shipped = std::fs::read_to_string(root().join("studies/data").join(&name)).unwrap();
        assert_eq!(shipped, text, "studies/data/{name} differs from its generator");
        assert!(shipped.starts_with(&format!("# {name}: SYNTHETIC")));
    }
}

/// The shipped study (with a shorter chain) through the binary: every file, mu's
/// interval around the truth in fit.json.
#[test]
fn the_study_writes_its_outputs() {
    let d = tmp("study");
    let text = std::fs::read_to_string(root().join("studies/fit_oblique_alumina.toml"))
        .unwrap()
        .replace("data = \"data/", &format!("data = \"{}/studies/data/", root().display()))
        .replace("samples = 4000", "samples = 800")
        .replace("walkers = 16", "walkers = 8")
        .replace("burn_in = 300", "burn_in = 60")
        .replace("starts = 4", "starts = 2");
    let study = d.join("s.toml");
    std::fs::write(&study, text).unwrap();
    let out = d.join("out");
    let o = jkrdem(&["run", study.to_str().unwrap(), "--output", out.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in ["fit.json", "posterior.csv", "fit_curve.csv", "fit_e_t.svg", "fit_rebound_angle.svg", "fit_spin.svg"] {
        assert!(out.join(f).exists(), "{f}");
    }
    let j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("fit.json")).unwrap()).unwrap();
    let mu = &j["fit"]["parameters"][0];
    assert_eq!(mu["name"], "mu");
    let (lo, hi) = (mu["interval_95"][0].as_f64().unwrap(), mu["interval_95"][1].as_f64().unwrap());
    assert!(lo < 0.092 && 0.092 < hi, "[{lo}, {hi}]");
    assert!(j["provenance"]["seeds"][0].as_u64() == Some(1) && j["timing"]["fit_impacts"].as_u64().unwrap() > 1000);
    let post = std::fs::read_to_string(out.join("posterior.csv")).unwrap();
    assert!(post.lines().any(|l| l == "mu,tangential_damping,log_posterior,walker,step"));
    // No NaN printed: an undefined value (e_t at normal incidence) is an empty cell.
    let curve = std::fs::read_to_string(out.join("fit_curve.csv")).unwrap();
    assert!(curve.lines().filter(|l| !l.starts_with('#')).all(|l| !l.to_lowercase().contains("nan")), "{curve}");
}

/// Bad data files: one line naming the input and what is allowed, exit 2, no output
/// folder.
#[test]
fn bad_data_files_are_refused_before_anything_is_written() {
    let d = tmp("bad");
    let study = std::fs::read_to_string(root().join("studies/fit_oblique_alumina.toml")).unwrap();
    let cases = [
        ("no_angle", "# speed = 3.9\ne_t,e_t_sd\n0.9,0.01\n0.8,0.01\n", "missing column 'angle'"),
        ("bad_angle", "# speed = 3.9\nangle,e_t,e_t_sd\n30,0.9,0.01\n95,0.8,0.01\n", "invalid"),
        ("no_observable", "# speed = 3.9\nangle,e_t_sd\n30,0.01\n40,0.01\n", "without 'e_t'"),
        ("none_at_all", "# speed = 3.9\nangle\n30\n40\n", "no observable column"),
        ("no_speed", "angle,e_t,e_t_sd\n30,0.9,0.01\n40,0.8,0.01\n", "missing the impact speed"),
        ("two_speeds", "# speed = 3.9\nangle,speed,e_t,e_t_sd\n30,2.0,0.9,0.01\n40,2.0,0.8,0.01\n", "contradicts"),
        ("unknown", "# speed = 3.9\nangle,e_n\n30,0.9\n", "unknown column 'e_n'"),
    ];
    for (tag, csv, expect) in cases {
        let data = d.join(format!("{tag}.csv"));
        std::fs::write(&data, csv).unwrap();
        let s = d.join(format!("{tag}.toml"));
        std::fs::write(&s, study.replace("data/synthetic_alumina_oblique.csv", data.to_str().unwrap())).unwrap();
        let out = d.join(format!("out_{tag}"));
        let o = jkrdem(&["run", s.to_str().unwrap(), "--output", out.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{tag}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{tag}: {err}");
        assert!(err.contains(expect) && err.contains(&format!("{tag}.csv")), "{tag}: {err}");
        if tag == "bad_angle" {
            assert!(err.contains("angle (row 2)") && err.contains("[0, 90)"), "{err}");
        }
        assert!(!out.exists(), "{tag}: output folder written");
    }
    // A rolling parameter freed where rolling is off is refused too.
    let s = d.join("rolling.toml");
    std::fs::write(
        &s,
        study
            .replace("data = \"data/", &format!("data = \"{}/studies/data/", root().display()))
            .replace("tangential_damping = [0.0, 1.0]", "theta_crit = [0.0, 0.1]"),
    )
    .unwrap();
    let out = d.join("out_rolling");
    let o = jkrdem(&["run", s.to_str().unwrap(), "--output", out.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("fit.free.theta_crit") && err.contains("rolling = false"), "{err}");
    assert!(!out.exists());
}
