//! The charts of the shipped studies, through the real binary: units on every axis,
//! tick labels that differ, one legend entry per band, error bars on measured data,
//! the overlap limit and the lambda scale on the trade-off chart, "up to failure"
//! only over a failure.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Run `jkrdem run STUDY --output DIR --quiet` and return DIR.
fn run(study: &Path, tag: &str) -> PathBuf {
    let out = std::env::temp_dir().join(format!("jkrdem-charts-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let o = Command::new(env!("CARGO_BIN_EXE_jkrdem"))
        .args(["run", study.to_str().unwrap(), "--output", out.to_str().unwrap(), "--quiet"])
        .output()
        .expect("binary runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    out
}

/// The text elements of an SVG, in document order.
fn texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| t.split_once('>').and_then(|(_, r)| r.split_once("</text>")))
        .map(|(t, _)| t.trim().to_string())
        .collect()
}

fn svgs(dir: &Path) -> Vec<(String, String)> {
    let mut v: Vec<(String, String)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "svg"))
        .map(|p| (p.file_name().unwrap().to_string_lossy().to_string(), std::fs::read_to_string(&p).unwrap()))
        .collect();
    v.sort();
    v
}

/// What every chart must show, whatever the study.
fn check_common(name: &str, svg: &str) {
    let t = texts(svg);
    let with_unit = t.iter().filter(|s| s.contains(" [") && s.ends_with(']')).count();
    let axes = if name == "tornado.svg" { 1 } else { 2 };
    assert!(with_unit >= axes, "{name}: axis labels with units in {t:?}");
    // Tick labels: consecutive numbers along an axis never read the same.
    let nums: Vec<&String> = t.iter().filter(|s| s.parse::<f64>().is_ok()).collect();
    assert!(nums.len() >= 4, "{name}: ticks {t:?}");
    for w in nums.windows(2) {
        assert_ne!(w[0], w[1], "{name}: repeated tick label in {nums:?}");
    }
    assert!(!svg.contains("(upper)"), "{name}: a band has one legend entry");
    assert!(svg.starts_with("<!-- provenance:") && svg.contains("<svg"), "{name}: provenance");
}

/// Run a shipped study and check what every one of its charts must show.
fn run_checked(study: &str, tag: &str) -> PathBuf {
    let out = run(&root().join("studies").join(study), tag);
    for (n, s) in svgs(&out) {
        check_common(&n, &s);
    }
    out
}

#[test]
fn impact_sweep_and_fit_charts() {
    let out = run_checked("quickstart.toml", "quick");
    let r = std::fs::read_to_string(out.join("restitution.svg")).unwrap();
    assert!(r.contains("restitution e [-]") && r.contains("sticking velocity"));

    // Data with standard deviations: drawn with error bars, labelled so.
    let out = run_checked("fit_af_on_si_thornton_ning.toml", "fit");
    let f = std::fs::read_to_string(out.join("fit.svg")).unwrap();
    assert!(f.contains("data (bars: 1 sd)") && f.contains("68% band of the fit"), "fit legend");
}

#[test]
fn reduction_charts_show_the_overlap_limit_and_name_a_failure_only_when_there_is_one() {
    let out = run_checked("reduce_impacts.toml", "reduce");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("reduce.json")).unwrap()).unwrap();
    let summary = &json["impacts"];
    let limit = summary["overlap_limit"].as_f64().unwrap();
    let over = summary["rows"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r["lambda"].as_f64().unwrap() < 1.0 && r["max_relative_overlap"].as_f64().unwrap() > limit)
        .count();
    let trade = std::fs::read_to_string(out.join("tradeoff.svg")).unwrap();
    assert_eq!(over > 0, trade.contains("fails: overlap"), "overlap flags ({over} rows past the limit)");
    assert!(trade.contains("lambda 0.001") && trade.contains("tolerance"), "lambda scale and tolerance");
    let failed = summary["stability"].as_array().unwrap().iter().any(|s| !s["failure"].is_null());
    let stab = std::fs::read_to_string(out.join("stability.svg")).unwrap();
    assert_eq!(failed, stab.contains("up to failure"));
    assert!(failed, "the shipped sweep reaches a failure");

    // The same study with only small steps: no failure, and the title says so.
    let dir = std::env::temp_dir().join(format!("jkrdem-charts-small-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(root().join("studies/reduce_impacts.toml")).unwrap();
    let i = text.find("steps = [").unwrap();
    let j = i + text[i..].find(']').unwrap();
    let edited = format!("{}steps = [0.05, 0.1]{}", &text[..i], &text[j + 1..]);
    let study = dir.join("reduce_small_steps.toml");
    std::fs::write(&study, edited).unwrap();
    let out = run(&study, "reduce-small");
    let stab = std::fs::read_to_string(out.join("stability.svg")).unwrap();
    assert!(!stab.contains("up to failure") && stab.contains("no failure in the swept range"));
}

#[test]
fn uncertainty_charts() {
    let out = run(&root().join("studies/uncertainty_ishigami.toml"), "uq");
    let all = svgs(&out);
    assert!(all.iter().any(|(n, _)| n == "tornado.svg") && all.iter().any(|(n, _)| n == "convergence.svg"));
    for (n, s) in &all {
        check_common(n, s);
    }
    let c = &all.iter().find(|(n, _)| n == "convergence.svg").unwrap().1;
    assert!(c.contains("samples N [-]") && c.contains("95% interval of the mean"));
}
