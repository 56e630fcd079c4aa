//! Progress in logs (issue 23, item 8): when stderr is not a terminal (a log file, a
//! pipe: here a captured pipe) a study prints a one-line report every
//! `JKRDEM_PROGRESS_INTERVAL` seconds (phase, done / total, rate, time left); nothing
//! with `--quiet`; a bad interval is refused before any work.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("jkrdem-progress-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A sweep of 4 depositions of 150 spheres (about a second each on one core).
fn study(dir: &Path) -> PathBuf {
    let shipped =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/adhesion_sweep.toml")).unwrap();
    let text = shipped
        .replace(
            "adhesion_numbers = [0.001, 0.003, 0.01, 0.03, 0.1, 0.3, 1.0, 3.0, 10.0, 30.0, 100.0]",
            "adhesion_numbers = [0.03, 10.0]",
        )
        .replace("seeds = 3", "seeds = 2")
        .replace("count = 1000", "count = 150")
        .replace("box_width = 8.0", "box_width = 5.0")
        + "\n[structure]\nbottom_margin = 1.0\ntop_margin = 1.0\n";
    let p = dir.join("s.toml");
    std::fs::write(&p, text).unwrap();
    p
}

fn run(study: &Path, out: &Path, interval: &str, quiet: bool) -> Output {
    let mut a = vec!["run", study.to_str().unwrap(), "--output", out.to_str().unwrap()];
    if quiet {
        a.push("--quiet");
    }
    Command::new(env!("CARGO_BIN_EXE_jkrdem")).args(&a).env("JKRDEM_PROGRESS_INTERVAL", interval).output().unwrap()
}

/// `H:MM:SS` as seconds.
fn clock(s: &str) -> Option<u64> {
    let f: Vec<u64> = s.split(':').map(|x| x.parse().ok()).collect::<Option<_>>()?;
    (f.len() == 3 && f[1] < 60 && f[2] < 60).then(|| f[0] * 3600 + f[1] * 60 + f[2])
}

/// A progress line: `progress: LABEL: DONE/TOTAL (P%), RATE/s, elapsed H:MM:SS, left
/// H:MM:SS | MESSAGE` (or `left unknown`, or `done` at the end): (label, done, total, end).
fn parse(line: &str) -> Option<(String, u64, u64, bool)> {
    let rest = line.strip_prefix("progress: ")?;
    let rest = rest.split(" | ").next()?;
    let (label, rest) = rest.split_once(": ")?;
    let f: Vec<&str> = rest.split(", ").collect();
    if f.len() != 4 {
        return None;
    }
    let (count, pct) = f[0].split_once(' ')?;
    let (done, total) = count.split_once('/')?;
    let (done, total): (u64, u64) = (done.parse().ok()?, total.parse().ok()?);
    let p: f64 = pct.strip_prefix('(')?.strip_suffix("%)")?.parse().ok()?;
    if total > 0 && (p - 100.0 * done as f64 / total as f64).abs() > 0.5 {
        return None;
    }
    let rate = f[1].strip_suffix("/s")?;
    if rate != "-" && !rate.parse::<f64>().is_ok_and(|r| r.is_finite() && r > 0.0) {
        return None;
    }
    clock(f[2].strip_prefix("elapsed ")?)?;
    let end = match f[3] {
        "done" => true,
        "left unknown" => rate == "-",
        l => {
            clock(l.strip_prefix("left ")?)?;
            false
        }
    };
    (done <= total).then(|| (label.to_string(), done, total, end))
}

#[test]
fn a_log_gets_a_progress_line_every_interval_and_quiet_gets_none() {
    let dir = tmp("log");
    let s = study(&dir);
    let o = run(&s, &dir.join("a"), "0.2", false);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    let lines: Vec<&str> = err.lines().filter(|l| l.starts_with("progress: ")).collect();
    assert!(lines.len() >= 3, "a study of seconds at 0.2 s gives several lines:\n{err}");
    let parsed: Vec<_> = lines.iter().map(|l| parse(l).unwrap_or_else(|| panic!("malformed: '{l}'"))).collect();
    // The depositions phase ends with its line: all 4 done.
    let deps: Vec<_> = parsed.iter().filter(|p| p.0 == "depositions").collect();
    assert!(deps.iter().all(|p| p.2 == 4), "{lines:?}");
    assert!(deps.windows(2).all(|w| w[0].1 <= w[1].1), "done never falls: {lines:?}");
    assert!(deps.last().is_some_and(|p| p.3 && p.1 == 4), "{lines:?}");
    // No bar drawing into a log: no carriage returns or escape sequences.
    assert!(!err.contains('\r') && !err.contains('\u{1b}'), "{err:?}");
    // --quiet: nothing at all on stderr (one deposition of a second or so).
    let one = std::fs::read_to_string(&s).unwrap().replace("seeds = 2", "seeds = 1").replace("[0.03, 10.0]", "[10.0]");
    std::fs::write(&s, one).unwrap();
    let o = run(&s, &dir.join("b"), "0.2", true);
    assert!(o.status.success());
    assert!(o.stderr.is_empty(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_bad_interval_is_refused_before_any_work() {
    let dir = tmp("bad");
    let s = study(&dir);
    for bad in ["0", "-3", "abc", "inf", "1e300"] {
        let o = run(&s, &dir.join("out"), bad, false);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{bad}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(err.contains("JKRDEM_PROGRESS_INTERVAL") && err.contains("(0, 86400]"), "{err}");
        assert!(!dir.join("out").join("depositions.csv").exists(), "{bad}: no work done");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
