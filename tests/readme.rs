//! Every command in the README's `sh` blocks runs, in order, in a sandbox holding
//! copies of `studies/`, `data/` and `benches/pack/` (so it writes only there). Study
//! runs are shrunk through the same code path as in `tests/shipped.rs` (the table in
//! `tests/common/shipped.rs`, as `--set` overrides appended to the command). Two
//! commands are not run, and the test says why: `cargo test` (this suite) and `cargo
//! install` (it would write into ~/.cargo/bin; the suite uses the binary it built).
//! The LAMMPS line needs `lmp`: under CI (`CI` set, as `.ci/run` installs it) its
//! absence fails the test; elsewhere the line is skipped, saying so.

mod common;

use common::shipped::{root, sandbox, shrink_of};
use std::process::Command;

/// The commands of the README's `sh` blocks: continuation lines joined, comments and
/// optional `[...]` parts dropped.
fn readme_commands() -> Vec<String> {
    let text = std::fs::read_to_string(root().join("README.md")).unwrap();
    let mut commands = vec![];
    let mut in_block = false;
    let mut current = String::new();
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            in_block = line.trim() == "```sh";
            continue;
        }
        if !in_block {
            continue;
        }
        let code = match line.find(" #") {
            Some(k) if !line.trim_start().starts_with('#') => &line[..k],
            _ => line,
        };
        let code = code.trim();
        if code.starts_with('#') || (code.is_empty() && current.is_empty()) {
            continue;
        }
        if let Some(head) = code.strip_suffix('\\') {
            current.push_str(head.trim());
            current.push(' ');
            continue;
        }
        current.push_str(code);
        let mut cmd = std::mem::take(&mut current);
        while let (Some(a), Some(b)) = (cmd.find(" ["), cmd.find(']')) {
            if b < a {
                break;
            }
            cmd.replace_range(a..=b, "");
        }
        if !cmd.trim().is_empty() {
            commands.push(cmd.trim().to_string());
        }
    }
    commands
}

/// The command as the test runs it: `cargo run --release --` as `jkrdem`, and each
/// shipped study's shrink appended to the `jkrdem` calls that run it.
fn as_run(cmd: &str) -> String {
    let cmd = cmd.replace("cargo run --release --", "jkrdem");
    let parts: Vec<String> = cmd
        .split("&&")
        .map(|part| {
            let words: Vec<&str> = part.split_whitespace().collect();
            let runs = words.first() == Some(&"jkrdem")
                && matches!(words.get(1), Some(&("run" | "pack" | "reduce" | "fit" | "merge")));
            let study = words.get(2).and_then(|w| w.strip_prefix("studies/"));
            match (runs, study.and_then(shrink_of)) {
                (true, Some(shrink)) => {
                    let sets: Vec<String> = shrink.iter().map(|o| format!("--set '{o}'")).collect();
                    format!("{} {}", part.trim(), sets.join(" "))
                }
                _ => part.trim().to_string(),
            }
        })
        .collect();
    parts.join(" && ")
}

#[test]
fn the_readme_names_its_commands() {
    let cmds = readme_commands();
    assert!(cmds.iter().any(|c| c == "cargo test --release"), "the test command: {cmds:?}");
    assert!(cmds.iter().any(|c| c.starts_with("cargo run --release -- run studies/quickstart.toml")), "{cmds:?}");
    assert!(cmds.len() > 20, "{cmds:?}");
    // Each jkrdem line is whole: no elided flags.
    assert!(cmds.iter().all(|c| !c.contains(" ... ")), "{cmds:?}");
}

#[test]
fn every_readme_command_runs() {
    let dir = sandbox("readme");
    let bin = std::path::Path::new(env!("CARGO_BIN_EXE_jkrdem")).parent().unwrap().to_path_buf();
    let path = format!("{}:{}", bin.display(), std::env::var("PATH").unwrap_or_default());
    let have_lmp = Command::new("sh").args(["-c", "command -v lmp"]).output().is_ok_and(|o| o.status.success());
    let mut ran = 0;
    for cmd in readme_commands() {
        if cmd.starts_with("cargo test") || cmd.starts_with("cargo install") {
            eprintln!("not run here: {cmd} (the suite itself / an install into ~/.cargo/bin)");
            continue;
        }
        if cmd.contains("lmp ") && !have_lmp {
            assert!(std::env::var_os("CI").is_none(), "CI must have lmp for: {cmd}");
            eprintln!("skipped (no lmp; apt-get install lammps): {cmd}");
            continue;
        }
        let run = as_run(&cmd);
        let o = Command::new("sh").current_dir(&dir).env("PATH", &path).args(["-c", &run]).output().unwrap();
        assert!(
            o.status.success(),
            "README command failed ({:?}): {run}\n{}\n{}",
            o.status.code(),
            String::from_utf8_lossy(&o.stderr),
            String::from_utf8_lossy(&o.stdout)
        );
        ran += 1;
    }
    assert!(ran > 20, "only {ran} commands ran");
    let _ = std::fs::remove_dir_all(&dir);
}
