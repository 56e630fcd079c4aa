//! Uncertainty propagation and sensitivity (issue 6): propagation through a model with
//! a known answer, Sobol' indices of the Ishigami function, resume after a kill, shards
//! merged into exactly the single-run result, and bad input.

use jkrdem::study::shard::Shard;
use jkrdem::study::uq::scene::Ishigami;
use serde_json::Value;
use std::path::Path;

mod common;
use common::uq::{merge, run, summary, tmp, unstamped, NOISY};

const IMPACT: &str = r#"
kind = "uncertainty"
name = "delta"
[scene]
kind = "impact"
observables = ["undamped_sticking_velocity"]
[particle]
radius = 2.45e-6
density = 1350.0
youngs = 1.2e9
poisson = 0.3
[partner]
kind = "rigid_wall"
[contact]
surface_energy = 0.1
damping = { alpha = 0.3 }
"#;

/// Natural logs of column `col` of a finished study's store.
fn log_column(out: &Path, col: &str) -> Vec<f64> {
    // The key column is hexadecimal: read the file by hand.
    let text = std::fs::read_to_string(out.join("samples.csv")).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let c = header.iter().position(|h| *h == col).unwrap();
    lines.map(|l| l.split(',').nth(c).unwrap().parse::<f64>().unwrap().ln()).collect()
}

fn mean_sd(x: &[f64]) -> (f64, f64) {
    let m = x.iter().sum::<f64>() / x.len() as f64;
    (m, (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (x.len() - 1) as f64).sqrt())
}

#[test]
fn lognormal_inputs_propagate_exactly_in_log_space() {
    // v_c0 ∝ gamma^(5/6) E^(-1/3) (model.md §6): with ln gamma ~ N(ln 0.1, 0.2^2) and
    // ln E ~ N(ln 1.2e9, 0.3^2) independent, ln v_c0 is normal with
    // sd = sqrt((5/6 0.2)^2 + (1/3 0.3)^2) and mean ln v_c0(median values).
    let dir = tmp("delta");
    let text = format!(
        "{IMPACT}\n[[parameter]]\nname = \"surface_energy\"\ndist = \"lognormal\"\nmedian = 0.1\nsigma = 0.2\n\
         [[parameter]]\nname = \"youngs\"\ndist = \"lognormal\"\nmedian = 1.2e9\nsigma = 0.3\n\
         [design]\nkind = \"mc\"\nsamples = 2000\nseed = 11\n"
    );
    let out = run(&dir, &text, None).unwrap();
    let y = log_column(&out, "undamped_sticking_velocity");
    assert_eq!(y.len(), 2000);
    let (m, s) = mean_sd(&y);
    let want_sd = ((5.0 / 6.0 * 0.2f64).powi(2) + (0.3f64 / 3.0).powi(2)).sqrt();
    let e_star = 1.2e9 / (1.0 - 0.09);
    let v_med = 3.279 * 0.1f64.powf(5.0 / 6.0) / 1350f64.sqrt() / 2.45e-6f64.powf(5.0 / 6.0) / f64::cbrt(e_star);
    let n = y.len() as f64;
    // Monte Carlo standard errors of the mean and sd of a normal sample; 3.279 is given to 4 digits.
    assert!((m - v_med.ln()).abs() < 4.0 * want_sd / n.sqrt() + 2e-4, "mean {m} vs {}", v_med.ln());
    assert!((s - want_sd).abs() < 4.0 * want_sd / (2.0 * (n - 1.0)).sqrt(), "sd {s} vs {want_sd}");
    // The summary reports the same spread (relative sd of v_c0 = sqrt(exp(s^2) - 1)).
    let st = &summary(&out)["observables"]["undamped_sticking_velocity"];
    let rel = st["sd"].as_f64().unwrap() / st["mean"].as_f64().unwrap();
    let want_rel = (want_sd.powi(2).exp() - 1.0).sqrt();
    assert!((rel - want_rel).abs() < 4.0 * want_rel / (2.0 * n).sqrt() * 1.5, "rel sd {rel} vs {want_rel}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn damped_sticking_velocity_spread_follows_the_delta_method() {
    // Small-CV normal inputs, engine sticking velocity (alpha fixed, so the damping factor
    // is constant): relative sd ≈ sqrt((5/6 cv_g)^2 + (1/3 cv_E)^2 + (5/6 cv_R)^2).
    let dir = tmp("damped");
    let text = format!(
        "{}\n[[parameter]]\nname = \"surface_energy\"\ndist = \"normal\"\nmean = 0.1\nsd = 0.005\n\
         [[parameter]]\nname = \"youngs\"\ndist = \"normal\"\nmean = 1.2e9\nsd = 0.06e9\n\
         [[parameter]]\nname = \"radius\"\ndist = \"truncated_normal\"\nmean = 2.45e-6\nsd = 0.1225e-6\nlow = 1e-6\nhigh = 4e-6\n\
         [design]\nkind = \"lhs\"\nsamples = 400\nseed = 5\n",
        IMPACT.replace("[\"undamped_sticking_velocity\"]", "[\"sticking_velocity\", \"undamped_sticking_velocity\"]")
    );
    let out = run(&dir, &text, None).unwrap();
    let st = &summary(&out)["observables"]["sticking_velocity"];
    let rel = st["sd"].as_f64().unwrap() / st["mean"].as_f64().unwrap();
    let want = ((5.0f64 / 6.0 * 0.05).powi(2) + (0.05f64 / 3.0).powi(2) + (5.0f64 / 6.0 * 0.05).powi(2)).sqrt();
    // Delta-method error O(cv^2) ~ 0.3% of want; MC standard error of an sd ~ want / sqrt(2N).
    assert!((rel - want).abs() < 4.0 * want / (2.0f64 * 400.0).sqrt(), "rel sd {rel} vs {want}");
    // Damping raises the sticking velocity by a factor of alpha alone: the same for every sample.
    let vs = log_column(&out, "sticking_velocity");
    let v0 = log_column(&out, "undamped_sticking_velocity");
    let f: Vec<f64> = vs.iter().zip(&v0).map(|(a, b)| a - b).collect();
    let (fm, fs) = mean_sd(&f);
    assert!(fm > 0.0 && fs < 1e-6, "ln damping factor {fm} +- {fs}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn ishigami_sobol_indices_match_the_analytic_values() {
    let dir = tmp("ishigami");
    let mut text = String::from("kind = \"uncertainty\"\nname = \"ishigami\"\n[scene]\nkind = \"ishigami\"\n");
    for x in ["x1", "x2", "x3"] {
        text += &format!(
            "[[parameter]]\nname = \"{x}\"\ndist = \"uniform\"\nlow = -3.141592653589793\nhigh = 3.141592653589793\n"
        );
    }
    text += "[design]\nkind = \"sobol\"\nsamples = 8192\nseed = 2\n[report]\nbootstrap = 500\n";
    let out = run(&dir, &text, None).unwrap();
    let s = summary(&out);
    assert_eq!(s["design"]["runs"], 8192 * 5);
    let idx = &s["observables"]["f"]["sensitivity"]["indices"];
    let (s1, st) = Ishigami::default().analytic_indices();
    for (i, x) in ["x1", "x2", "x3"].iter().enumerate() {
        for (key, ci, want) in [("first", "first_ci95", s1[i]), ("total", "total_ci95", st[i])] {
            let v = idx[x][key].as_f64().unwrap();
            let lo = idx[x][ci][0].as_f64().unwrap();
            let hi = idx[x][ci][1].as_f64().unwrap();
            assert!(lo <= want && want <= hi, "{x} {key}: {v} CI [{lo}, {hi}] misses {want}");
            assert!(hi - lo < 0.1 && lo <= v && v <= hi, "{x} {key}: CI [{lo}, {hi}]");
        }
    }
    // Ishigami variance: a^2/8 + b pi^4/5 + b^2 pi^8/18 + 1/2 = 13.8446.
    let sd = s["observables"]["f"]["sd"].as_f64().unwrap();
    assert!((sd * sd - 13.8446).abs() < 0.5, "variance {}", sd * sd);
    assert!(
        out.join("tornado.svg").exists()
            && out.join("histogram_f.svg").exists()
            && out.join("convergence.svg").exists()
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn replicas_split_parameter_and_seed_variance() {
    // f = 7 sin^2 x2 + noise: parameter variance 49/8, seed variance 1.
    let dir = tmp("split");
    let out = run(&dir, NOISY, None).unwrap();
    let sp = &summary(&out)["observables"]["f"]["split"];
    let (pv, sv) = (sp["parameter_variance"].as_f64().unwrap(), sp["seed_variance"].as_f64().unwrap());
    // Standard errors: sd of a sample variance of 7 sin^2 x2 is 49 sqrt(1/128 / N) = 0.097,
    // of the pooled within variance sqrt(2 / (N (R - 1))) = 0.018.
    assert!((pv - 49.0 / 8.0).abs() < 4.0 * 0.11, "parameter variance {pv}");
    assert!((sv - 1.0).abs() < 4.0 * 0.02, "seed variance {sv}");
    std::fs::remove_dir_all(&dir).unwrap();
}

fn cut_store(out: &Path, keep_rows: usize) {
    let p = out.join("samples.csv");
    let text = std::fs::read_to_string(&p).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let head = lines.iter().take_while(|l| l.starts_with('#')).count() + 1;
    let mut cut = lines[..head + keep_rows].join("\n");
    cut.push('\n');
    cut.push_str(&lines[head + keep_rows][..20]); // a line cut mid-way by the kill
    std::fs::write(&p, cut).unwrap();
    let _ = std::fs::remove_file(out.join("summary.json"));
}

#[test]
fn killed_and_resumed_study_equals_a_straight_run() {
    let (a, b) = (tmp("straight"), tmp("resumed"));
    let straight = run(&a, NOISY, None).unwrap();
    let resumed = run(&b, NOISY, None).unwrap();
    cut_store(&resumed, 3137);
    run(&b, NOISY, None).unwrap();
    let read = |p: &Path, f: &str| unstamped(&std::fs::read_to_string(p.join(f)).unwrap());
    assert_eq!(read(&straight, "summary.json"), read(&resumed, "summary.json"));
    assert_eq!(read(&straight, "samples.csv"), read(&resumed, "samples.csv"));
    assert_eq!(read(&straight, "samples.csv").lines().filter(|l| !l.starts_with('#')).count(), 1 + 2000 * 4);
    // A store of another study is refused, not mixed in.
    let other = NOISY.replace("seed = 3", "seed = 4");
    let e = run(&b, &other, None).unwrap_err().to_string();
    assert!(e.contains("inputs changed"), "{e}");
    std::fs::remove_dir_all(&a).unwrap();
    std::fs::remove_dir_all(&b).unwrap();
}

#[test]
fn sharded_and_merged_equals_unsharded() {
    let (a, b) = (tmp("single"), tmp("sharded"));
    let text = NOISY.replace("kind = \"mc\"", "kind = \"lhs\"").replace("samples = 2000", "samples = 301");
    let single = run(&a, &text, None).unwrap();
    for k in [2, 0, 3] {
        run(&b, &text, Some(Shard { k, n: 4 })).unwrap();
    }
    let e = merge(&b).unwrap_err().to_string();
    assert!(e.contains("shard(s) 1 of 4 missing"), "{e}");
    run(&b, &text, Some(Shard { k: 1, n: 4 })).unwrap();
    merge(&b).unwrap();
    let read = |p: &Path, f: &str| unstamped(&std::fs::read_to_string(p.join(f)).unwrap());
    assert_eq!(read(&single, "summary.json"), read(&b.join("out"), "summary.json"));
    assert_eq!(read(&single, "samples.csv"), read(&b.join("out"), "samples.csv"));
    // A row duplicated into another shard is caught.
    let s0 = read(&b.join("out"), "samples.shard-0-of-4.csv");
    let row = s0.lines().last().unwrap().to_string();
    let mut s1 = read(&b.join("out"), "samples.shard-1-of-4.csv");
    s1.push_str(&row);
    s1.push('\n');
    std::fs::write(b.join("out/samples.shard-1-of-4.csv"), s1).unwrap();
    let e = merge(&b).unwrap_err().to_string();
    assert!(e.contains("does not belong to shard 1/4"), "{e}");
    std::fs::remove_dir_all(&a).unwrap();
    std::fs::remove_dir_all(&b).unwrap();
}

/// The packing study of the Slurm test (tests/slurm/packing_study.toml) at a small
/// size: its shards merge into exactly the single run's results.
#[test]
fn packing_shards_merge_into_the_single_run() {
    let (a, b) = (tmp("pack-single"), tmp("pack-sharded"));
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/slurm/packing_study.toml"))
        .unwrap()
        .replace("count = 200", "count = 100")
        .replace("box_width = 5.0", "box_width = 3.5")
        .replace("samples = 100", "samples = 3");
    let single = run(&a, &text, None).unwrap();
    for k in 0..2 {
        run(&b, &text, Some(Shard { k, n: 2 })).unwrap();
    }
    merge(&b).unwrap();
    let read = |p: &Path, f: &str| unstamped(&std::fs::read_to_string(p.join(f)).unwrap());
    assert_eq!(read(&single, "summary.json"), read(&b.join("out"), "summary.json"));
    assert_eq!(read(&single, "samples.csv"), read(&b.join("out"), "samples.csv"));
    let s = summary(&single);
    assert_eq!(s["observables"]["packing_fraction"]["runs"], 6);
    std::fs::remove_dir_all(&a).unwrap();
    std::fs::remove_dir_all(&b).unwrap();
}

#[test]
fn sticking_reduction_leaves_the_sticking_velocity_unchanged() {
    // Against an elastic wall (reduced with the particle) and with the wall modulus sampled.
    let dir = tmp("reduce");
    let base = format!(
        "{}\n[[parameter]]\nname = \"surface_energy\"\ndist = \"uniform\"\nlow = 0.05\nhigh = 0.2\n\
         [[parameter]]\nname = \"wall_youngs\"\ndist = \"uniform\"\nlow = 1e9\nhigh = 2e11\n\
         [design]\nkind = \"mc\"\nsamples = 20\n",
        IMPACT
            .replace("[\"undamped_sticking_velocity\"]", "[\"sticking_velocity\", \"e_at_5.0\"]")
            .replace("kind = \"rigid_wall\"", "kind = \"wall\"\nyoungs = 1.82e11\npoisson = 0.3")
    );
    let plain = summary(&run(&dir, &base, None).unwrap());
    let with = |law: &str| {
        std::fs::remove_dir_all(dir.join("out")).unwrap();
        summary(&run(&dir, &format!("{base}\n[reduction]\nlaw = \"{law}\"\nlambda = 0.01\n"), None).unwrap())
    };
    let mean = |s: &Value, o: &str| s["observables"][o]["mean"].as_f64().unwrap();
    let reduced = with("sticking");
    for o in ["sticking_velocity", "e_at_5.0"] {
        let (a, b) = (mean(&plain, o), mean(&reduced, o));
        assert!(a > 0.0 && (a / b - 1.0).abs() < 1e-5, "{o}: {a} vs {b}");
    }
    // `fast` changes only friction and rolling on top of `sticking`: impacts identical.
    assert_eq!(mean(&with("fast"), "sticking_velocity"), mean(&reduced, "sticking_velocity"));
    // `linear` (gamma_r = lambda gamma) lowers every sticking velocity by lambda^(1/2)
    // (v ∝ gamma^(5/6) E^(-1/3), model.md §5), so the mean too.
    let lin = mean(&with("linear"), "sticking_velocity") / mean(&plain, "sticking_velocity");
    assert!((lin / 0.1 - 1.0).abs() < 1e-5, "linear: ratio {lin}");
    assert_ne!(plain["reduction_and_scene"], reduced["reduction_and_scene"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn correlated_parameters_and_posterior_rows() {
    let dir = tmp("corr");
    let mut post = String::from("# posterior of a fit\ngamma,alpha,lnL\n");
    for i in 0..50 {
        post += &format!("{},{},{}\n", 0.08 + 0.001 * i as f64, 0.1 + 0.002 * i as f64, -(i as f64));
    }
    std::fs::write(dir.join("post.csv"), post).unwrap();
    let text = r#"
kind = "uncertainty"
name = "corr"
[scene]
kind = "impact"
observables = ["undamped_sticking_velocity"]
[particle]
radius = 2.45e-6
density = 1350.0
youngs = 1.2e9
poisson = 0.3
[partner]
kind = "rigid_wall"
[contact]
surface_energy = 0.1
damping = { alpha = 0.3 }
[[parameter]]
name = "youngs"
dist = "normal"
mean = 1.2e9
sd = 0.1e9
[[parameter]]
name = "density"
dist = "normal"
mean = 1350.0
sd = 50.0
[correlation]
parameters = ["youngs", "density"]
matrix = [[1.0, 0.8], [0.8, 1.0]]
[posterior]
file = "post.csv"
columns = { surface_energy = "gamma", damping = "alpha" }
skip = 10
[design]
kind = "lhs"
samples = 1000
seed = 9
"#;
    let out = run(&dir, text, None).unwrap();
    let txt = std::fs::read_to_string(out.join("samples.csv")).unwrap();
    let mut lines = txt.lines().filter(|l| !l.starts_with('#'));
    assert_eq!(
        lines.next().unwrap(),
        "key,sample,replica,seed,youngs,density,damping,surface_energy,undamped_sticking_velocity"
    );
    // Posterior columns come in parameter-name order.
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').skip(4).map(|x| x.parse().unwrap()).collect::<Vec<f64>>())
        .map(|x| vec![x[0], x[1], x[3], x[2], x[4]])
        .collect();
    let (e, r): (Vec<f64>, Vec<f64>) = rows.iter().map(|x| (x[0], x[1])).unzip();
    let (me, se) = mean_sd(&e);
    let (mr, sr) = mean_sd(&r);
    let rho = e.iter().zip(&r).map(|(a, b)| (a - me) * (b - mr)).sum::<f64>() / (999.0 * se * sr);
    assert!((rho - 0.8).abs() < 4.0 * (1.0 - 0.64) / 1000f64.sqrt(), "correlation {rho}");
    // Posterior rows come whole: (gamma, alpha) pairs of rows 10..50, each row 1000/40 = 25 times (LHS strata).
    let mut counts = std::collections::HashMap::new();
    for x in &rows {
        let i = ((x[2] - 0.08) / 0.001).round() as i64;
        assert!((10..50).contains(&i) && (x[3] - (0.1 + 0.002 * i as f64)).abs() < 1e-12, "{x:?}");
        *counts.entry(i).or_insert(0) += 1;
    }
    assert!(counts.len() == 40 && counts.values().all(|&c| c == 25), "{counts:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_input_is_one_line_naming_field_value_and_range() {
    let dir = tmp("bad");
    let base =
        "kind = \"uncertainty\"\nname = \"bad\"\n[scene]\nkind = \"ishigami\"\n[design]\nkind = \"mc\"\nsamples = 10\n";
    let cases = [
        (
            "[[parameter]]\nname = \"x9\"\ndist = \"uniform\"\nlow = 0.0\nhigh = 1.0\n",
            "invalid parameter.name = x9: allowed a ishigami scene parameter: x1, x2, x3",
        ),
        (
            "[[parameter]]\nname = \"x1\"\ndist = \"uniform\"\nlow = 1.0\nhigh = 0.0\n",
            "invalid parameter.x1.high = 0: allowed > low = 1",
        ),
        (
            "[[parameter]]\nname = \"x1\"\ndist = \"normal\"\nmean = 0.0\nsd = -1.0\n",
            "invalid parameter.x1.sd = -1: allowed finite and > 0",
        ),
        (
            "[[parameter]]\nname = \"x1\"\ndist = \"gamma\"\nmean = 0.0\n",
            "invalid parameter.x1.dist = gamma: allowed normal, lognormal, uniform or truncated_normal",
        ),
        (
            "[[parameter]]\nname = \"x1\"\ndist = \"normal\"\nmean = 0.0\nsd = 1.0\nlow = 2.0\n",
            "invalid parameter.x1.low = given: allowed only mean, sd for dist = normal",
        ),
    ];
    for (extra, want) in cases {
        let p = dir.join("s.toml");
        std::fs::write(&p, format!("{base}{extra}")).unwrap();
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_jkrdem"))
            .args(["run", p.to_str().unwrap(), "--output"])
            .arg(dir.join("o"))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert_eq!(err.trim(), format!("error: {want}"));
    }
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_jkrdem"))
        .args(["run", "x.toml", "--shard", "3/3"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        String::from_utf8_lossy(&o.stderr).trim(),
        "error: invalid --shard = 3/3: allowed K/N with integers 0 <= K < N (see jkrdem run --help)"
    );
    assert!(!dir.join("o").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn binary_runs_shards_and_merges() {
    let dir = tmp("binary");
    let text = NOISY.replace("samples = 2000", "samples = 50");
    std::fs::write(dir.join("s.toml"), &text).unwrap();
    let bin = |args: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_jkrdem")).current_dir(&dir).args(args).output().unwrap()
    };
    for k in ["0/2", "1/2"] {
        let o = bin(&["run", "s.toml", "--output", "sh", "--quiet", "--shard", k]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    assert!(!dir.join("sh/summary.json").exists());
    let o = bin(&["merge", "s.toml", "--output", "sh"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = bin(&["run", "s.toml", "--output", "one", "--quiet"]);
    assert!(o.status.success());
    let read = |f: &str| unstamped(&std::fs::read_to_string(dir.join(f)).unwrap());
    assert_eq!(read("sh/summary.json"), read("one/summary.json"));
    // merge of a folder without shards: exit 2, one line.
    let o = bin(&["merge", "s.toml", "--output", "one"]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(String::from_utf8_lossy(&o.stderr).lines().count(), 1);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_drawn_value_out_of_range_is_an_input_error() {
    let dir = tmp("drawn");
    let text = format!(
        "{IMPACT}\n[[parameter]]\nname = \"surface_energy\"\ndist = \"normal\"\nmean = 0.1\nsd = 0.2\n\
         [design]\nkind = \"mc\"\nsamples = 50\n"
    );
    let e = run(&dir, &text, None).unwrap_err();
    assert_eq!(e.exit_code(), 2);
    let msg = e.to_string();
    assert!(msg.contains("drew a value the scene refuses: invalid surface_energy = -") && !msg.contains('\n'), "{msg}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The key of the first planned run of the shipped wide-prior packing study, its text
/// edited by `edit`.
fn wide_prior_key(edit: impl Fn(String) -> String) -> u64 {
    let path = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/studies/uncertainty_silica_packing_wide.toml"));
    let text = edit(std::fs::read_to_string(path).unwrap());
    let plan = jkrdem::study::uq::plan_of(&jkrdem::study::file::parse(path, text).unwrap()).unwrap();
    plan.planned(0, 0).key
}

#[test]
fn the_shipped_packing_stores_hold_the_runs_of_their_studies() {
    // docs/figures keeps the 56 runs of the shipped wide-prior study (re-emulated by
    // examples/reemulate.rs): every row must still be the run the study plans, or its
    // documented commands refuse the store ("inputs changed").
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let study = jkrdem::study::file::load(&root.join("studies/uncertainty_silica_packing_wide.toml")).unwrap();
    let plan = jkrdem::study::uq::plan_of(&study).unwrap();
    let store = root.join("docs/figures/uncertainty_silica_packing_wide/samples.csv");
    let n_obs = plan.scene.observable_names().len();
    let rows = jkrdem::study::store::read(&store, &plan.header(), plan.parameter_names().len(), n_obs).unwrap();
    assert_eq!(rows.len(), 56);
    let checked = plan.check_rows(rows, &store).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(checked.len(), 56);
    // The key covers what sets a stored observable (here the slab's margins), not the
    // gap of the geometric count, which sets none.
    let base = wide_prior_key(|t| t);
    let with = |s: &'static str| move |t: String| format!("{t}\n[structure]\n{s}\n");
    assert_eq!(wide_prior_key(with("contact_gap = 0.05")), base);
    assert_ne!(wide_prior_key(with("bottom_margin = 2.0")), base);
}

/// Root-mean-square error of the emulator of `observable`, trained on the shipped
/// wide-prior store with `emulator.unsettled` set to `unsettled`, at the direct Monte
/// Carlo's samples (draws 0-23 of the same pool), against their replica means; and the
/// seed sd of a replica mean there.
fn wide_prior_out_of_sample(unsettled: &str, observable: &str) -> (Vec<usize>, f64, f64) {
    use jkrdem::numerics::stats;
    use jkrdem::study::uq::{self, emulated};
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let path = root.join("studies/uncertainty_silica_packing_wide.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("[emulator]", &format!("[emulator]\nunsettled = \"{unsettled}\""));
    let plan = uq::plan_of(&jkrdem::study::file::parse(&path, text).unwrap()).unwrap();
    let set = plan.emulator.clone().unwrap();
    let figures = root.join("docs/figures/uncertainty_silica_packing_wide");
    let read = |f: &str| {
        let n = plan.scene.observable_names().len();
        let mut rows =
            jkrdem::study::store::read(&figures.join(f), &plan.header(), plan.parameter_names().len(), n).unwrap();
        rows.sort_by_key(|r| (r.sample, r.replica));
        rows
    };
    let (rows, direct) = (read("samples.csv"), read("direct_samples.csv"));
    let o = plan.scene.observable_names().iter().position(|n| n == observable).unwrap();
    let (train, dropped) = emulated::training_rows(&plan, &set, &rows);
    let em = emulated::fit(&plan, &set, &train, o).unwrap();
    let (x, y, nv) = emulated::training(&direct, plan.replicas, o);
    let pool = emulated::pool(&plan);
    assert!(direct.iter().all(|r| pool[r.sample] == r.params), "the direct samples are draws of the pool");
    let m = em.predict(&x).0;
    let rmse = (y.iter().zip(&m).map(|(a, b)| (a - b).powi(2)).sum::<f64>() / y.len() as f64).sqrt();
    (dropped, rmse, stats::mean(&nv).sqrt())
}

#[test]
fn unsettled_samples_left_out_of_the_emulator_bring_its_error_to_the_seed_noise() {
    // Three of the 28 samples have a replica that stopped at run.max_time, one of them
    // (1494) 0.05-0.1 below its settled neighbours in packing fraction. Trained on every
    // sample the emulator missed the direct runs by 0.0116 rms (seed sd of a mean 0.0031);
    // without those samples, by 0.0032 (docs/performance.md, "Out of sample").
    let (dropped, rmse_drop, noise) = wide_prior_out_of_sample("drop", "packing_fraction");
    assert_eq!(dropped, vec![1014, 1494, 1509]);
    let (kept, rmse_keep, _) = wide_prior_out_of_sample("keep", "packing_fraction");
    assert!(kept.is_empty());
    eprintln!("rmse {rmse_drop} (drop) {rmse_keep} (keep), seed sd of a mean {noise}");
    assert!(rmse_drop < 1.5 * noise && rmse_keep > 3.0 * noise, "{rmse_drop} {rmse_keep} {noise}");
}
