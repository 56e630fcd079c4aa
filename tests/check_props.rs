//! Property tests: random mutations of the shipped study files and data files (a value
//! changed to a random or extreme number, a key deleted, duplicated or renamed, a wrong
//! type, the file truncated; garbage cells, missing columns, NaN in a CSV) are planned
//! by the library and checked by `jkrdem check`: the answer is a plan or a named input
//! error (exit 0 or 2), never a panic (exit 101) and never a hang.

use proptest::prelude::*;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

/// The cases are the same on every run (a CI run must not fail by chance): a fixed
/// seed, unless `PROPTEST_RNG_SEED` asks for another (`PROPTEST_RNG_SEED=$RANDOM
/// PROPTEST_CASES=3000 cargo test --release --test check_props` explores further).
fn seed() -> proptest::test_runner::RngSeed {
    match std::env::var("PROPTEST_RNG_SEED").ok().and_then(|s| s.parse().ok()) {
        Some(s) => proptest::test_runner::RngSeed::Fixed(s),
        None => proptest::test_runner::RngSeed::Fixed(0x6a6b_7264_656d),
    }
}

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn files(dir: &str, ext: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(root().join(dir))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == ext))
        .collect();
    v.sort();
    v
}

/// Replacement values: extremes, wrong types, random numbers.
fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("0".to_string()),
        Just("-1".to_string()),
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-inf".to_string()),
        Just("1e300".to_string()),
        Just("-1e300".to_string()),
        Just("1e-300".to_string()),
        Just("9223372036854775807".to_string()),
        Just("4000000000".to_string()),
        Just("\"text\"".to_string()),
        Just("true".to_string()),
        Just("[]".to_string()),
        Just("[1e300, -2]".to_string()),
        Just("{ a = 1 }".to_string()),
        any::<f64>().prop_map(|x| format!("{x:e}")),
        any::<i64>().prop_map(|x| x.to_string()),
    ]
}

#[derive(Debug, Clone)]
enum Mutation {
    /// Set the value of the k-th `key = value` line.
    Value(usize, String),
    /// Delete the k-th `key = value` line.
    Delete(usize),
    /// Duplicate the k-th line.
    Duplicate(usize),
    /// Rename the key of the k-th line.
    Rename(usize),
    /// Keep only the first fraction of the text.
    Truncate(f64),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        4 => (any::<usize>(), value()).prop_map(|(k, v)| Mutation::Value(k, v)),
        1 => any::<usize>().prop_map(Mutation::Delete),
        1 => any::<usize>().prop_map(Mutation::Duplicate),
        1 => any::<usize>().prop_map(Mutation::Rename),
        1 => (0.0..1.0f64).prop_map(Mutation::Truncate),
    ]
}

fn apply(text: &str, m: &Mutation) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let keyed: Vec<usize> = (0..lines.len())
        .filter(|&i| {
            let t = lines[i].trim_start();
            !t.starts_with('#') && !t.starts_with('[') && t.contains('=')
        })
        .collect();
    if keyed.is_empty() {
        return format!("{text}\nkey = 1\n");
    }
    let pick = |k: usize| keyed[k % keyed.len()];
    match m {
        Mutation::Value(k, v) => {
            let i = pick(*k);
            let key = lines[i].split('=').next().unwrap().to_string();
            lines[i] = format!("{key}= {v}");
        }
        Mutation::Delete(k) => {
            lines.remove(pick(*k));
        }
        Mutation::Duplicate(k) => {
            let i = pick(*k);
            let l = lines[i].clone();
            lines.insert(i, l);
        }
        Mutation::Rename(k) => {
            let i = pick(*k);
            lines[i] = format!("renamed_{}", lines[i].trim_start());
        }
        Mutation::Truncate(f) => {
            let n = (text.len() as f64 * f) as usize;
            let mut cut = n.min(text.len());
            while !text.is_char_boundary(cut) {
                cut -= 1;
            }
            return text[..cut].to_string();
        }
    }
    lines.join("\n") + "\n"
}

/// A copy of studies/, studies/data/ and data/ in a fresh folder, so that relative data
/// paths resolve and a data file can be mutated.
fn sandbox(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("jkrdem-props-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    for sub in ["studies", "studies/data", "data"] {
        std::fs::create_dir_all(d.join(sub)).unwrap();
        for f in std::fs::read_dir(root().join(sub)).unwrap().flatten() {
            if f.path().is_file() {
                std::fs::copy(f.path(), d.join(sub).join(f.file_name())).unwrap();
            }
        }
    }
    d
}

/// Plan through the library (nothing written); a panic fails the property.
fn plan_answers(path: &Path) -> Result<(), String> {
    let opts = jkrdem::study::RunOptions::default();
    match jkrdem::study::plan_only(path, &opts) {
        Ok((_, study)) => {
            let w = study.work();
            prop_assert_ok(w.particle_steps.is_finite() && w.memory.is_finite(), "work not finite")
        }
        Err(e) => {
            let msg = e.to_string();
            prop_assert_ok(e.exit_code() == 2 && !msg.is_empty() && !msg.contains('\n'), &msg)
        }
    }
}

fn prop_assert_ok(ok: bool, msg: &str) -> Result<(), String> {
    if ok {
        Ok(())
    } else {
        Err(msg.to_string())
    }
}

/// `jkrdem check` with a 30 s limit: its exit code.
fn check_exit(path: &Path, out: &Path) -> i32 {
    let mut child = Command::new(env!("CARGO_BIN_EXE_jkrdem"))
        .args(["check", path.to_str().unwrap(), "--output", out.to_str().unwrap()])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    loop {
        if let Some(s) = child.try_wait().unwrap() {
            return s.code().unwrap_or(-1);
        }
        if t0.elapsed() > Duration::from_secs(30) {
            let _ = child.kill();
            panic!("jkrdem check {} hung (over 30 s)", path.display());
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, failure_persistence: None, rng_seed: seed(), ..ProptestConfig::default() })]

    /// Mutated study files, planned by the library: a plan or a one-line input error.
    #[test]
    fn mutated_study_files_plan_or_name_the_error(which in any::<usize>(), ms in prop::collection::vec(mutation(), 1..4)) {
        let studies = files("studies", "toml");
        let src = &studies[which % studies.len()];
        let mut text = std::fs::read_to_string(src).unwrap();
        for m in &ms {
            text = apply(&text, m);
        }
        // In a copy of studies/ and data/ (never in the repository's studies/).
        static SANDBOX: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
        let dir = SANDBOX.get_or_init(|| sandbox("plan")).join("studies");
        let path = dir.join(format!("mutated-{}.toml", which % 1000));
        std::fs::write(&path, &text).unwrap();
        let r = plan_answers(&path);
        let _ = std::fs::remove_file(&path);
        prop_assert!(r.is_ok(), "{}: {:?}: {}\n{text}", src.display(), ms, r.unwrap_err());
    }
}

/// Garbage in a data file: a cell replaced, a column dropped, NaN.
fn corrupt(text: &str, how: usize, at: usize, junk: &str) -> String {
    let mut lines: Vec<Vec<String>> = text.lines().map(|l| l.split(',').map(str::to_string).collect()).collect();
    let data: Vec<usize> = (0..lines.len()).filter(|&i| !lines[i][0].trim_start().starts_with('#')).collect();
    if data.is_empty() {
        return junk.to_string();
    }
    let i = data[at % data.len()];
    let j = at % lines[i].len();
    match how % 4 {
        0 => lines[i][j] = junk.to_string(),
        1 => {
            for l in lines.iter_mut() {
                if l.len() > 1 {
                    l.remove(j.min(l.len() - 1));
                }
            }
        }
        2 => lines[i][j] = "NaN".to_string(),
        _ => lines.truncate(i),
    }
    lines.iter().map(|l| l.join(",")).collect::<Vec<_>>().join("\n") + "\n"
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 40, failure_persistence: None, rng_seed: seed(), ..ProptestConfig::default() })]

    /// Mutated data files (and a few mutated study files) through `jkrdem check`:
    /// exit 0 or 2, never 101, never a hang.
    #[test]
    fn mutated_data_files_check_exits_0_or_2(
        which in any::<usize>(), how in any::<usize>(), at in any::<usize>(),
        junk in prop_oneof![Just("abc".to_string()), Just("".to_string()), Just("1e300".to_string()),
                            Just("-inf".to_string()), any::<f64>().prop_map(|x| x.to_string())],
        m in mutation(),
    ) {
        let sb = sandbox(&format!("{}", which % 100_000));
        let mut data = files("data", "csv");
        data.extend(files("studies/data", "csv"));
        let d = &data[which % data.len()];
        let rel = d.strip_prefix(root()).unwrap();
        let text = std::fs::read_to_string(d).unwrap();
        std::fs::write(sb.join(rel), corrupt(&text, how, at, &junk)).unwrap();
        // The studies that read data files, and one study file mutated as well.
        let studies = files("studies", "toml");
        let readers: Vec<&PathBuf> = studies.iter().filter(|s| {
            let t = std::fs::read_to_string(s).unwrap();
            t.contains(".csv")
        }).collect();
        let out = sb.join("out");
        for s in &readers {
            let p = sb.join("studies").join(s.file_name().unwrap());
            let code = check_exit(&p, &out);
            prop_assert!(code == 0 || code == 2, "{} with {} corrupted: exit {code}", s.display(), rel.display());
        }
        let s = &studies[at % studies.len()];
        let p = sb.join("studies").join(s.file_name().unwrap());
        std::fs::write(&p, apply(&std::fs::read_to_string(s).unwrap(), &m)).unwrap();
        let code = check_exit(&p, &out);
        prop_assert!(code == 0 || code == 2, "{} mutated by {m:?}: exit {code}", s.display());
        prop_assert!(!out.exists(), "check created {}", out.display());
        let _ = std::fs::remove_dir_all(&sb);
    }
}
