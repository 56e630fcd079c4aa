//! Issue 3: the inversion of restitution curves. Each test states what it shows.

use jkrdem::contact::{BreakRule, Particle, Partner};
use jkrdem::error::Error;
use jkrdem::io::{OutputDir, Provenance};
use jkrdem::scene::impact::batch::sweep;
use jkrdem::scene::impact::{scaled_impact, Integrator};
use jkrdem::study::fit::curve::Evaluator;
use jkrdem::study::fit::lsq::{self, LsqSettings};
use jkrdem::study::fit::problem::{Bounds, Problem};
use jkrdem::study::fit::report::{fit_data, master_table, FitRun};
use jkrdem::study::fit::synth::{self, SyntheticSpec};
use jkrdem::study::fit::thornton_ning::ThorntonNing;
use jkrdem::study::fit::{quick_fit, run_fit_study, FitData, FitSpec, KnownProperties, Measured};
use rand::rngs::StdRng;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn silica() -> KnownProperties {
    KnownProperties::new(Particle::new(2.5e-6, 2500.0, 7e10, 0.17).unwrap(), Partner::RigidWall, BreakRule::Marshall)
}

fn spec(alpha: f64, e_sd: f64, v_stick: Option<f64>) -> SyntheticSpec {
    SyntheticSpec {
        file: "test",
        known: silica(),
        surface_energy: 0.05,
        alpha,
        from: 0.7,
        to: 30.0,
        count: 20,
        e_sd,
        v_stick_rel_sd: v_stick,
        seed: 11,
    }
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("jkrdem_fit_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// The master table's interpolation error is measured and small, and holds at random
/// points off the grid (both break rules).
#[test]
fn master_table_matches_direct_evaluation() {
    let integ = Integrator { step: 0.05, ..Integrator::default() };
    for rule in [BreakRule::Marshall, BreakRule::Lammps] {
        let t = master_table(rule, 1.5).unwrap();
        assert!(t.error.max_abs_e < 1e-3, "{rule:?}: {:?}", t.error);
        assert!(t.error.rms_e < 1e-4, "{rule:?}: {:?}", t.error);
        assert!(t.error.max_rel_damping_factor < 1e-3);
        let root = (2.0 * rule.scaled_pull_off_work()).sqrt();
        let mut rng = StdRng::seed_from_u64(5);
        use rand::RngExt;
        let mut worst: f64 = 0.0;
        for _ in 0..300 {
            let a: f64 = rng.random_range(0.0..1.5);
            let u = t.damping_factor(a) * rng.random_range(1.01f64..500.0);
            let d = scaled_impact(a, rule, u * root, &integ).unwrap().e;
            worst = worst.max((t.e(a, u) - d).abs());
        }
        assert!(worst < 1e-3, "{rule:?}: worst random-point error {worst}");
        // Undamped: the exact e = sqrt(1 - 1/u^2).
        for u in [1.1, 2.0, 10.0, 300.0] {
            assert!((t.e(0.0, u) - (1.0 - 1.0 / (u * u)).sqrt()).abs() < 1e-4);
        }
        assert_eq!(t.e(0.7, 0.99 * t.damping_factor(0.7)), 0.0);
    }
}

/// Coverage of the Jacobian 68% intervals of alpha and ln v_c0 over `n` noisy
/// repeats of the synthetic set `s` (noise sd 0.01; a measured sticking velocity with
/// 3% noise when `v_stick`).
fn coverage(s: &SyntheticSpec, v_stick: bool, n: u64) -> (f64, f64) {
    let (clean, [v_c0, v_s], _) = synth::synthetic(s).unwrap();
    let ev = Evaluator::Table(master_table(s.known.rule, 1.5).unwrap());
    let sd = 0.01;
    let noise = Normal::new(0.0, sd).unwrap();
    let vs_noise = Normal::new(0.0, 0.03 * v_s).unwrap();
    let (mut hit_a, mut hit_v) = (0, 0);
    let settings = LsqSettings { starts: 2, profiles: false, ..LsqSettings::default() };
    for seed in 0..n {
        let mut rng = StdRng::seed_from_u64(1000 + seed);
        let e: Vec<f64> = clean
            .e
            .iter()
            .map(|&e| if e == 0.0 { 0.0 } else { (e + noise.sample(&mut rng)).clamp(0.001, 1.0) })
            .collect();
        let m = v_stick.then(|| Measured { value: v_s + vs_noise.sample(&mut rng), sd: 0.03 * v_s });
        let d = FitData::new(clean.v_in.clone(), e, Some(vec![sd; clean.v_in.len()]), m, "rt").unwrap();
        let p = Problem::new(&d, &ev, Bounds::for_data(&d, 1.5));
        let f = lsq::fit(&p, None, &settings).unwrap();
        hit_a += usize::from((f.alpha - s.alpha).abs() <= f.sd_alpha);
        hit_v += usize::from((f.ln_v_c0 - v_c0.ln()).abs() <= f.sd_ln_v_c0);
    }
    (hit_a as f64 / n as f64, hit_v as f64 / n as f64)
}

/// Round trip with coverage: 200 noisy sets from a known truth; the 68% intervals of
/// alpha and ln v_c0 from the Jacobian covariance hold in about 68% of repeats
/// (marshall and a wall; lammps, a particle pair and a measured sticking velocity).
#[test]
fn round_trip_coverage() {
    let mut pair = spec(0.6, 0.0, None);
    pair.known =
        KnownProperties::new(Particle::new(1e-6, 1050.0, 3e9, 0.33).unwrap(), Partner::Particle, BreakRule::Lammps);
    pair.surface_energy = 0.02;
    for (s, v_stick) in [(spec(0.3, 0.0, None), false), (pair, true)] {
        let n = 200;
        let (fa, fv) = coverage(&s, v_stick, n);
        eprintln!("68% coverage over {n} seeds ({:?}): alpha {fa}, ln v_c0 {fv}", s.known.rule);
        // Binomial(200, 0.68): sd 0.033; 3 sd either side.
        assert!((0.58..=0.78).contains(&fa), "alpha coverage {fa}");
        assert!((0.58..=0.78).contains(&fv), "v_c0 coverage {fv}");
    }
}

/// The report recovers the truth and names gamma and E as not separately
/// identifiable; the ridge it lists is gamma ∝ E^(2/5).
#[test]
fn report_states_the_ridge() {
    let (d, [v_c0, _], _) = synth::synthetic(&spec(0.3, 0.01, None)).unwrap();
    let o = fit_data(&d, &silica(), &FitRun::default()).unwrap();
    let r = &o.report;
    let l = r.lsq.as_ref().unwrap();
    // Truth inside the 99.9% joint confidence region: Mahalanobis distance^2 < 13.8
    // (chi-square, 2 degrees of freedom).
    let c = nalgebra::Matrix2::new(l.covariance[0][0], l.covariance[0][1], l.covariance[1][0], l.covariance[1][1]);
    let dv = nalgebra::Vector2::new(l.alpha - 0.3, l.ln_v_c0 - v_c0.ln());
    let m2 = (dv.transpose() * c.try_inverse().unwrap() * dv)[(0, 0)];
    assert!(m2 < 13.8, "Mahalanobis^2 {m2}");
    let nd = r.identifiability.not_determined.join(" ");
    assert!(nd.contains("surface energy gamma") && nd.contains("Young's modulus E"));
    assert!(r.identifiability.statement.contains("does NOT determine gamma and E separately"));
    let (e0, g0) = r.identifiability.ridge[0];
    for &(e, g) in &r.identifiability.ridge[1..] {
        assert!(((g / g0) / (e / e0).powf(0.4) - 1.0).abs() < 1e-12);
    }
    // Profiles bracket the best fit and their 68% intervals are close to +- sd.
    for (pr, (best, sd)) in l.profiles.iter().zip([(l.alpha, l.sd_alpha), (l.ln_v_c0, l.sd_ln_v_c0)]) {
        assert!(pr.interval_68.0 < best && best < pr.interval_68.1);
        let half = 0.5 * (pr.interval_68.1 - pr.interval_68.0);
        assert!((half / sd - 1.0).abs() < 0.25, "{}: {half} vs {sd}", pr.parameter);
    }
}

/// On noise-free data the staged inversion and the full fit agree (with and without
/// a measured sticking velocity), and both find the truth.
#[test]
fn staged_and_lsq_agree_on_noise_free_data() {
    for v_stick in [false, true] {
        let (mut d, [v_c0, v_s], _) = synth::synthetic(&spec(0.4, 0.0, None)).unwrap();
        d.e_sd = Some(vec![0.01; d.v_in.len()]);
        if v_stick {
            d.v_stick = Some(Measured { value: v_s, sd: 0.01 * v_s });
        }
        let o = fit_data(&d, &silica(), &FitRun::default()).unwrap();
        let st = o.report.staged.as_ref().unwrap();
        let l = o.report.lsq.as_ref().unwrap();
        assert!(st.converged);
        assert!((st.alpha - l.alpha).abs() < 1e-3, "{v_stick}: {} vs {}", st.alpha, l.alpha);
        assert!((st.v_c0.ln() - l.ln_v_c0).abs() < 1e-3, "{v_stick}: {} vs {}", st.v_c0, l.v_c0);
        assert!((l.alpha - 0.4).abs() < 1e-3);
        assert!((l.ln_v_c0 - v_c0.ln()).abs() < 1e-3);
        // Every intermediate number is present.
        assert!(st.iterations.len() >= 2 && st.high_branch_v.len() >= st.low_branch_v.len());
        assert_eq!(st.sticking_source, if v_stick { "measured" } else { "located from the points" });
    }
}

/// The chosen reduced modulus changes gamma exactly as model.md §5 says, and the
/// engine run with the reduced set (and with the real set) reproduces the fitted curve.
#[test]
fn reduced_set_reproduces_the_fit() {
    let text = std::fs::read_to_string(root().join("studies/fit_synthetic_silica_on_si.toml")).unwrap();
    let mut spec = FitSpec::from_toml(&text, "silica").unwrap();
    spec.fit.method = "lsq".into();
    let data = jkrdem::study::fit::report::study_data(&spec, &root().join("studies")).unwrap();
    let (known, run) = jkrdem::study::fit::report::study_run(&spec).unwrap();
    let o = fit_data(&data, &known, &run).unwrap();
    let d = &o.report.derived;
    let lambda = d.lambda.unwrap();
    assert_eq!(lambda, 0.01);
    let g_real = d.real_surface_energy.unwrap();
    assert!((d.surface_energy / (g_real * lambda.powf(0.4)) - 1.0).abs() < 1e-12);
    assert!((d.reduced_resistances.friction.unwrap() / (0.3 * lambda.powf(-0.4)) - 1.0).abs() < 1e-12);
    assert!((d.time_step_gain.unwrap() - lambda.powf(-0.4)).abs() < 1e-12);
    let integ = Integrator::default();
    let v = &data.v_in;
    let reduced = known.model(d.surface_energy, d.alpha).unwrap();
    let real = o.report.reduction.unwrap().real.model(g_real, d.alpha).unwrap();
    assert_eq!(reduced.particle.youngs, 7e8);
    let er: Vec<f64> = sweep(&reduced, v, &integ).unwrap().iter().map(|r| r.e).collect();
    let ee: Vec<f64> = sweep(&real, v, &integ).unwrap().iter().map(|r| r.e).collect();
    let fitted = o.curve(d.alpha, d.v_c0, v);
    for i in 0..v.len() {
        assert!((er[i] - ee[i]).abs() < 1e-9, "self-similarity at {}", v[i]);
        assert!((er[i] - fitted[i]).abs() < 1e-3, "engine {} vs fit {} at {}", er[i], fitted[i], v[i]);
    }
}

/// The Thornton-Ning pseudo-experiment: the fit runs, flags its misfit, and lands in
/// a physically sensible range; all outputs are written.
#[test]
fn thornton_ning_misfit_is_reported() {
    let tn = ThorntonNing::from_property_table(&root().join("data/af_on_si.csv")).unwrap();
    assert!((tn.sticking_velocity() - 0.567).abs() < 0.01);
    let path = root().join("studies/fit_af_on_si_thornton_ning.toml");
    let mut spec = FitSpec::read(&path).unwrap();
    spec.fit.samples = 2000;
    let dir = temp_dir("tn");
    let out = OutputDir::create(&dir).unwrap();
    let prov = Provenance::new("fit", serde_json::json!({}), serde_json::json!({}), vec![1]);
    let r = run_fit_study(&spec, path.parent().unwrap(), &out, &prov).unwrap();
    assert!(r.misfit.reduced_chi2 > 5.0, "{}", r.misfit.reduced_chi2);
    assert!(r.misfit.flags.iter().any(|f| f.contains("chi-square too large")));
    assert!(r.misfit.flags.iter().any(|f| f.contains("systematic residuals")));
    // Stated range: the Hertz limit within the measured e range; the sticking velocity
    // within a factor 2 of Thornton-Ning's combined one.
    let emax = r.data.e.iter().copied().fold(0.0, f64::max);
    let emin = r.data.e.iter().copied().filter(|e| *e > 0.0).fold(1.0, f64::min);
    assert!(r.best.hertz_restitution > emin && r.best.hertz_restitution < emax);
    let vc = tn.combined_sticking_velocity();
    assert!(r.best.sticking_velocity > 0.5 * vc && r.best.sticking_velocity < 2.0 * vc);
    assert!(r.best.alpha > 0.2 && r.best.alpha < 1.2);
    for f in ["fit.json", "fit_curve.csv", "fit.svg", "posterior.csv"] {
        assert!(dir.join(f).is_file(), "{f}");
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("fit.json")).unwrap()).unwrap();
    assert!(json["staged"]["iterations"].as_array().unwrap().len() >= 2);
    assert!(json["lsq"]["covariance"].is_array());
    let posterior = std::fs::read_to_string(dir.join("posterior.csv")).unwrap();
    assert_eq!(posterior.lines().filter(|l| !l.starts_with('#')).count(), 2001);
    let _ = std::fs::remove_dir_all(&dir);
}

fn refused(text: &str, words: &str) {
    match FitData::parse(text, "t.csv") {
        Err(e @ (Error::Input(_) | Error::Param(_))) => {
            assert_eq!(e.exit_code(), 2);
            assert!(e.to_string().contains(words), "'{e}' lacks '{words}'");
        }
        other => panic!("expected refusal containing '{words}', got {other:?}"),
    }
}

/// Each unusable input is refused with its message (exit code 2).
#[test]
fn refusals() {
    refused("v_in,e\n1,0.5\n", "fewer than the 2 fitted parameters");
    refused("v_in,e\n1,0\n2,0\n3,0\n", "all 3 points are stuck");
    refused("v_in,e\n1,0.5\n2,1.2\n3,0.6\n", "e (row 2)");
    refused("v_in,e\n1,0.5\n2,-0.1\n3,0.6\n", "e (row 2)");
    refused("v_in,e\n1,0.5\n0,0.6\n3,0.6\n", "v_in (row 2)");
    refused("v_in,e\n1,0.5\n-2,0.6\n3,0.6\n", "finite and > 0");
    refused("# v_stick = 2.0 +- 0.1\nv_in,e\n1,0.5\n3,0.6\n4,0.6\n", "rebounds (e = 0.5) at v_in = 1");
    refused("# v_stick = 0.5 +- 0.1\nv_in,e\n1,0\n3,0.6\n4,0.6\n", "sticks at v_in = 1");
    refused("v,e\n1,0.5\n2,0.6\n", "header must be");
    refused("v_in,e,e_sd\n1,0.5,0\n2,0.6,0.1\n", "e_sd (row 1)");
    refused("v_in,e\n1,0.5\n2,0.6\n", "without an e_sd column");
    refused("# v_stick = fast\nv_in,e\n1,0.5\n2,0.6\n3,0.6\n", "v_stick = VALUE +- SD");
    // One rebound plus a measured sticking velocity is enough.
    assert!(FitData::parse("# v_stick = 0.5 +- 0.1\nv_in,e,e_sd\n1,0.5,0.1\n", "t").is_ok());
}

/// The shipped data sets are exactly what the generator writes.
#[test]
fn shipped_data_regenerate() {
    let dir = root().join("data");
    for (name, text) in synth::render_shipped(&dir).unwrap() {
        let shipped = std::fs::read_to_string(dir.join(&name)).unwrap();
        assert_eq!(shipped, text, "data/{name} differs from its generator");
        let d = FitData::parse(&shipped, &name).unwrap();
        assert!(d.v_in.len() >= 16);
    }
}

/// The posterior agrees with the least-squares fit and is reproducible by seed.
#[test]
fn posterior_matches_lsq_and_is_seeded() {
    let (d, _, _) = synth::synthetic(&spec(0.3, 0.01, None)).unwrap();
    let mut run = FitRun::default();
    run.methods.mcmc = true;
    run.mcmc.samples = 6000;
    run.lsq.profiles = false;
    let o = fit_data(&d, &silica(), &run).unwrap();
    let l = o.report.lsq.as_ref().unwrap();
    let p = o.report.posterior.as_ref().unwrap();
    assert!((p.alpha.mean - l.alpha).abs() < 0.3 * l.sd_alpha);
    assert!((p.alpha.sd / l.sd_alpha - 1.0).abs() < 0.2, "{} vs {}", p.alpha.sd, l.sd_alpha);
    let lv: Vec<f64> = o.chain.as_ref().unwrap().samples.iter().map(|s| s[1]).collect();
    let m = jkrdem::numerics::mcmc::marginal(&lv);
    assert!((m.mean - l.ln_v_c0).abs() < 0.3 * l.sd_ln_v_c0);
    assert!((m.sd / l.sd_ln_v_c0 - 1.0).abs() < 0.2);
    assert!((p.correlation - l.correlation).abs() < 0.15);
    let acc = p.chain.acceptance;
    assert!(acc > 0.2 && acc < 0.9, "acceptance {acc}");
    let o2 = fit_data(&d, &silica(), &run).unwrap();
    assert_eq!(o.chain.as_ref().unwrap().samples, o2.chain.as_ref().unwrap().samples);
}

/// The table-based fit agrees with a fit in which every candidate curve is run by the
/// impact batch engine.
#[test]
fn table_fit_matches_direct_fit() {
    let (d, _, _) = synth::synthetic(&spec(0.3, 0.01, None)).unwrap();
    let mut run = FitRun::default();
    run.lsq.profiles = false;
    run.lsq.starts = 2;
    let t = fit_data(&d, &silica(), &run).unwrap();
    run.evaluator = "direct".into();
    let x = fit_data(&d, &silica(), &run).unwrap();
    let (lt, lx) = (t.report.lsq.unwrap(), x.report.lsq.unwrap());
    assert!((lt.alpha - lx.alpha).abs() < 0.1 * lt.sd_alpha, "{} vs {}", lt.alpha, lx.alpha);
    assert!((lt.ln_v_c0 - lx.ln_v_c0).abs() < 0.1 * lt.sd_ln_v_c0);
    assert!(x.report.evaluator.fit_impacts > 1000);
    // The table needs the engine only off its grid (far-off candidates).
    assert!(t.report.evaluator.fit_impacts * 10 < x.report.evaluator.fit_impacts);
}

/// Every shipped study parses, reads its data, and the quick fit gives the rows the
/// CLI prints.
#[test]
fn studies_parse_and_quick_fit_rows() {
    for entry in std::fs::read_dir(root().join("studies")).unwrap() {
        let p = entry.unwrap().path();
        let file = p.file_name().unwrap().to_string_lossy().to_string();
        // The normal fits (`fit_oblique_*` is the tangential fit: tests/fit_oblique.rs).
        if !file.starts_with("fit_") || file.starts_with("fit_oblique") {
            continue;
        }
        let s = FitSpec::read(&p).unwrap();
        let d = jkrdem::study::fit::report::study_data(&s, p.parent().unwrap()).unwrap();
        let (known, _) = jkrdem::study::fit::report::study_run(&s).unwrap();
        if s.name == "synthetic_silica_on_si" {
            let rows = quick_fit(&d, &known).unwrap().rows;
            let names: Vec<&str> = rows.iter().map(|r| r.0.as_str()).collect();
            assert_eq!(&names[..3], &["alpha", "v_c0", "surface_energy"]);
            assert!(rows.iter().all(|r| r.1.is_finite() && r.2.is_finite()));
            // gamma at the chosen (reduced) modulus: 0.05 lambda^(2/5) within 3 sd.
            let g = 0.05 * 0.01f64.powf(0.4);
            assert!((rows[2].1 - g).abs() < 3.0 * rows[2].2, "{} vs {g}", rows[2].1);
        }
    }
    let bad = "kind = \"fit\"\nname = \"x\"\ndata = \"d.csv\"\n[particle]\nradius = 1e-6\ndensity = 1000.0\npoisson = 0.3\nyoungs = 1e9\n[partner]\nkind = \"rigid_wall\"\n[reduction]\nlambda = 2.0\n";
    let s = FitSpec::from_toml(bad, "bad").unwrap();
    let e = s.known().unwrap_err();
    assert_eq!(e.exit_code(), 2);
    assert!(e.to_string().contains("reduction.lambda"), "{e}");
    // The old spelling is refused, naming the new one.
    let old = bad.replace("youngs = 1e9", "real_youngs = 1e9");
    let e = FitSpec::from_toml(&old, "old").unwrap_err().to_string();
    assert!(e.contains("particle.real_youngs") && e.contains("[reduction] lambda"), "{e}");
    let _ = Path::new(".");
}

/// Thornton & Ning's adhesive sticking velocity is the undamped sticking velocity of
/// model.md §6 with `Gamma = 2 gamma` (their 1.84 is 3.279 / 2^(5/6), rounded).
#[test]
fn thornton_ning_sticking_velocity_is_v_c0() {
    let tn = ThorntonNing::from_property_table(&root().join("data/af_on_si.csv")).unwrap();
    let k = KnownProperties::new(
        Particle::new(2.45e-6, 1350.0, 1.2e9, 0.3).unwrap(),
        Partner::wall(1.82e11, 0.3).unwrap(),
        BreakRule::Marshall,
    );
    assert!((k.effective_modulus().unwrap() / tn.e_star - 1.0).abs() < 1e-12);
    let v_c0 = k.model(tn.work_of_adhesion / 2.0, 0.0).unwrap().undamped_sticking_velocity();
    assert!((v_c0 / tn.sticking_velocity() - 1.0).abs() < 2e-3, "{v_c0} vs {}", tn.sticking_velocity());
    // e_p = 1 at the yield velocity, decreasing above it; e = 0 below V_s.
    let vy = tn.yield_velocity();
    assert!((tn.plastic_restitution(vy * 1.000001) - 1.0).abs() < 1e-3);
    assert!(tn.plastic_restitution(10.0) > tn.plastic_restitution(100.0));
    assert_eq!(tn.restitution(0.99 * tn.sticking_velocity()), 0.0);
}

/// The misfit flags fire on what they claim to detect, and only then.
#[test]
fn misfit_flags() {
    use jkrdem::study::fit::misfit::assess;
    let alternating: Vec<f64> = (0..20).map(|i| if i % 2 == 0 { 1.0 } else { -1.0 }).collect();
    let blocks: Vec<f64> = (0..20).map(|i| if i < 10 { 1.0 } else { -1.0 }).collect();
    assert!(assess(&alternating, 18.0, 18, true).flags.is_empty());
    let big = assess(&alternating, 100.0, 18, true);
    assert!(big.flags.iter().any(|f| f.contains("too large")));
    let small = assess(&alternating, 3.0, 18, true);
    assert!(small.flags.iter().any(|f| f.contains("too small")));
    let sys = assess(&blocks, 18.0, 18, true);
    assert_eq!(sys.runs, 2);
    assert!(sys.flags.iter().any(|f| f.contains("systematic residuals")));
    // Without e_sd the chi-square is not testable.
    assert!(assess(&alternating, 100.0, 18, false).chi2_p_value.is_none());
}

/// Study options: `method = "staged"` alone reports the staged result without
/// uncertainties; `fit.v_stick` overrides the data file and needs its sd.
#[test]
fn study_options() {
    let path = root().join("studies/fit_synthetic_silica_on_si.toml");
    let mut spec = FitSpec::read(&path).unwrap();
    spec.fit.method = "staged".into();
    let dir = temp_dir("staged");
    let out = OutputDir::create(&dir).unwrap();
    let prov = Provenance::new("fit", serde_json::json!({}), serde_json::json!({}), vec![]);
    let r = run_fit_study(&spec, path.parent().unwrap(), &out, &prov).unwrap();
    assert_eq!(r.best.source, "staged");
    assert!(r.lsq.is_none() && r.posterior.is_none() && r.best.sd_alpha.is_none());
    assert!(!dir.join("posterior.csv").exists() && dir.join("fit.svg").is_file());
    let _ = std::fs::remove_dir_all(&dir);
    spec.fit.v_stick = Some(0.1417);
    let e = jkrdem::study::fit::report::study_data(&spec, path.parent().unwrap()).unwrap_err();
    assert!(e.to_string().contains("v_stick_sd"));
    spec.fit.v_stick_sd = Some(0.005);
    let d = jkrdem::study::fit::report::study_data(&spec, path.parent().unwrap()).unwrap();
    assert_eq!(d.v_stick.unwrap().value, 0.1417);
    spec.fit.method = "bogus".into();
    assert_eq!(spec.methods().unwrap_err().exit_code(), 2);
}
