//! `jkrdem oblique` through the binary: its table, its agreement with `jkrdem impact` at
//! normal incidence, and its refusals.

use std::process::{Command, Output};

fn jkrdem(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_jkrdem")).args(args).output().expect("binary runs")
}

/// The alumina sphere on a glass plate of the oblique-impact literature (d = 5 mm).
const ALUMINA: [&str; 16] = [
    "--radius",
    "2.5e-3",
    "--density",
    "4000",
    "--youngs",
    "3.8e11",
    "--poisson",
    "0.23",
    "--surface-energy",
    "1e-9",
    "--restitution",
    "0.98",
    "--wall-youngs",
    "7e10",
    "--wall-poisson",
    "0.25",
];

fn run(extra: &[&str]) -> Output {
    let mut a = vec!["oblique"];
    a.extend(ALUMINA);
    a.extend(extra);
    jkrdem(&a)
}

#[test]
fn the_table_has_one_row_per_angle_and_normal_incidence_is_the_normal_impact() {
    let o = run(&["--friction", "0.092", "--speed", "3.9", "--angle", "0,30,60"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8(o.stdout).unwrap();
    let rows: Vec<Vec<&str>> = text.lines().map(|l| l.split(',').collect()).collect();
    assert_eq!(rows[0][..6], ["angle", "v_n", "v_t", "spin_in", "e_n", "e_t"]);
    assert_eq!(rows.len(), 4);
    let mut a = vec!["impact"];
    a.extend(ALUMINA);
    a.extend(["--velocity", "3.9"]);
    let n = String::from_utf8(jkrdem(&a).stdout).unwrap();
    let data: Vec<&str> = n.lines().filter(|l| !l.starts_with('#')).collect();
    let ie = data[0].split(',').position(|h| h == "e").unwrap();
    assert_eq!(
        rows[1][4],
        data[1].split(',').nth(ie).unwrap(),
        "normal incidence: e_n is the normal impact's, to the bit"
    );
    // At 60 degrees the contact slides throughout; its rebound angle is below the incidence.
    assert_eq!(rows[3][10], "sliding");
    let rebound: f64 = rows[3][7].parse().unwrap();
    assert!(rebound > 50.0 && rebound < 60.0, "{rebound}");
}

#[test]
fn bad_oblique_inputs_are_named() {
    for (extra, want) in [
        (vec!["--speed", "3.9", "--angle", "90"], "--angle"),
        (vec!["--speed", "3.9", "--angle", "-5"], "--angle"),
        (vec!["--speed", "3.9", "--angle", "30", "--friction", "-0.1"], "--friction"),
        (vec!["--speed", "-1", "--angle", "30"], "--speed"),
        (vec!["--speed", "3.9", "--angle", "30", "--theta-crit", "-1"], "--theta-crit"),
    ] {
        let o = run(&extra);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {err}");
        assert!(err.contains(want) && err.trim().lines().count() == 1, "{extra:?}: {err}");
        assert!(o.stdout.is_empty());
    }
}
