//! What the uncertainty-study tests share: a temporary folder, running a study text,
//! merging, comparing outputs without their time stamps, and the noisy model study.

use jkrdem::io::OutputDir;
use jkrdem::observe::Silent;
use jkrdem::study::file::load;
use jkrdem::study::shard::Shard;
use jkrdem::study::uq::{plan_of, provenance, run_plan};
use jkrdem::study::{run_study, RunOptions};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// A fresh temporary folder for test `name`.
pub fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("jkrdem-uq-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Write `text` as `study.toml` in `dir` and run it into `dir/out` (optionally one shard).
pub fn run(dir: &Path, text: &str, shard: Option<Shard>) -> jkrdem::Result<PathBuf> {
    let p = dir.join("study.toml");
    std::fs::write(&p, text).unwrap();
    let study = load(&p)?;
    let plan = plan_of(&study)?;
    // As `jkrdem run --shard` prepares it: the folder's marker names the study, so a
    // later shard or the merge reuses it (a folder without one is not jkrdem's).
    let out = OutputDir::prepare_for(dir.join("out"), "uncertainty", &study.name, false)?;
    run_plan(&plan, &out, &provenance(&study, &plan)?, shard, &Silent)?;
    Ok(dir.join("out"))
}

/// `jkrdem merge` of the study in `dir` (shards in `dir/out`).
pub fn merge(dir: &Path) -> jkrdem::Result<jkrdem::study::StudyOutcome> {
    let opts = RunOptions { merge: true, ..RunOptions::into_dir(dir.join("out")) };
    run_study(&dir.join("study.toml"), &opts, &Silent)
}

/// `text` with the values that name when and where a run happened blanked: the
/// provenance's `created_utc` and file paths. Everything else must match to the byte.
pub fn unstamped(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(i) = ["\"created_utc\":", "\"path\":"].iter().filter_map(|k| rest.find(k).map(|i| i + k.len())).min()
    {
        out.push_str(&rest[..i]);
        rest = &rest[i..];
        let open = rest.find('"').expect("a string value");
        let close = open + 1 + rest[open + 1..].find('"').expect("closed");
        out.push_str(&rest[..open]);
        out.push_str("\"\"");
        rest = &rest[close + 1..];
    }
    out.push_str(rest);
    out
}

pub fn summary(out: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
}

/// f = 7 sin^2 x2 + N(0, 1) seed noise (x1 all but fixed): parameter variance 49/8,
/// seed variance 1.
pub const NOISY: &str = r#"
kind = "uncertainty"
name = "noisy"
[scene]
kind = "ishigami"
noise = 1.0
[[parameter]]
name = "x2"
dist = "uniform"
low = -3.141592653589793
high = 3.141592653589793
[[parameter]]
name = "x1"
dist = "normal"
mean = 0.0
sd = 1e-9
[design]
kind = "mc"
samples = 2000
seed = 3
replicas = 4
[report]
bootstrap = 200
"#;
