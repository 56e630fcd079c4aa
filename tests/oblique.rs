//! `jkrdem oblique` through the binary: its table, its agreement with `jkrdem impact` at
//! normal incidence, and its refusals.

use std::process::{Command, Output};

fn jkrdem(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_jkrdem")).args(args).output().expect("binary runs")
}

mod common;

/// Columns of `oblique.csv` (and of `jkrdem oblique`, the same columns).
const E_T: usize = 7;
const MAX_OVERLAP: usize = 19;

/// The alumina sphere on a glass plate of the oblique-impact literature (d = 5 mm), e_n = 0.98.
fn alumina() -> Vec<&'static str> {
    let mut a = common::ALUMINA.to_vec();
    a.extend(["--restitution", "0.98", "--wall-youngs", "7e10", "--wall-poisson", "0.25"]);
    a
}

fn run(extra: &[&str]) -> Output {
    let mut a = vec!["oblique"];
    a.extend(alumina());
    a.extend(extra);
    jkrdem(&a)
}

/// The CSV as rows of named columns.
fn table(o: &Output) -> Vec<std::collections::HashMap<String, String>> {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8(o.stdout.clone()).unwrap();
    let mut lines = text.lines();
    let head: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    lines.map(|l| head.iter().cloned().zip(l.split(',').map(String::from)).collect()).collect()
}

fn num(row: &std::collections::HashMap<String, String>, col: &str) -> f64 {
    row[col].parse().unwrap()
}

#[test]
fn the_table_has_one_row_per_angle_and_normal_incidence_is_the_normal_impact() {
    let o = run(&["--friction", "0.092", "--speed", "3.9", "--angle", "0,30,60"]);
    let text = String::from_utf8(o.stdout.clone()).unwrap();
    assert!(text.starts_with("speed,angle,v_n,v_t,spin_in,partner_spin_in,e_n,e_t"), "{text}");
    let head = text.lines().next().unwrap();
    assert_eq!(head.split(',').position(|c| c == "e_t"), Some(E_T));
    assert_eq!(head.split(',').position(|c| c == "max_overlap"), Some(MAX_OVERLAP));
    let rows = table(&o);
    assert_eq!(rows.len(), 3);
    let mut a = vec!["impact"];
    a.extend(alumina());
    a.extend(["--velocity", "3.9"]);
    let n = String::from_utf8(jkrdem(&a).stdout).unwrap();
    let data: Vec<&str> = n.lines().filter(|l| !l.starts_with('#')).collect();
    let ie = data[0].split(',').position(|h| h == "e").unwrap();
    assert_eq!(
        rows[0]["e_n"],
        data[1].split(',').nth(ie).unwrap(),
        "normal incidence: e_n is the normal impact's, to the bit"
    );
    // At 60 degrees the contact slides throughout; its rebound angle is below the incidence.
    assert_eq!(rows[2]["regime"], "sliding");
    let rebound = num(&rows[2], "rebound_angle");
    assert!(rebound > 50.0 && rebound < 60.0, "{rebound}");
}

#[test]
fn normal_and_tangential_speeds_give_the_same_impacts_as_speed_and_angle() {
    let polar = table(&run(&["--friction", "0.092", "--speed", "3.9", "--angle", "30,60"]));
    let (s30, c30) = 30f64.to_radians().sin_cos();
    let (s60, c60) = 60f64.to_radians().sin_cos();
    for (row, (vn, vt)) in polar.iter().zip([(3.9 * c30, 3.9 * s30), (3.9 * c60, 3.9 * s60)]) {
        let split = table(&run(&[
            "--friction",
            "0.092",
            "--normal-speed",
            &vn.to_string(),
            "--tangential-speed",
            &vt.to_string(),
        ]));
        for col in ["angle", "e_n", "e_t", "spin_out", "rebound_angle"] {
            let (a, b) = (num(row, col), num(&split[0], col));
            assert!((a - b).abs() <= 1e-9 * a.abs().max(1.0), "{col}: {a} vs {b}");
        }
    }
}

#[test]
fn two_particles_spin_alike_and_a_partner_spin_is_kept_apart() {
    let pp = |extra: &[&str]| {
        let mut a = vec!["oblique"];
        a.extend(&alumina()[..12]);
        a.extend(["--partner", "particle", "--friction", "0.092", "--speed", "3.9", "--angle", "45"]);
        a.extend(extra);
        table(&jkrdem(&a))
    };
    let r = &pp(&[])[0];
    // Equal spheres, no incident spin: the friction couple spins both the same way.
    assert!(num(r, "spin_out") > 0.0);
    assert!((num(r, "spin_out") - num(r, "partner_spin_out")).abs() < 1e-9 * num(r, "spin_out"));
    assert_eq!(r["regime"], "sliding");
    // In gross sliding the relative tangential impulse is mu (1 + e_n) m* v_n, whatever
    // the spins: a partner spin changes the spins, not e_t (to the levers' delta/r).
    let s = &pp(&["--partner-spin", "200"])[0];
    assert!((num(s, "e_t") - num(r, "e_t")).abs() < 1e-3, "{} vs {}", s["e_t"], r["e_t"]);
    assert!((num(s, "partner_spin_out") - num(r, "partner_spin_out") - 200.0).abs() < 1.0);
}

#[test]
fn bad_oblique_inputs_are_named() {
    for (extra, want) in [
        (vec!["--speed", "3.9", "--angle", "90"], "--angle"),
        (vec!["--speed", "3.9", "--angle", "-5"], "--angle"),
        (vec!["--speed", "3.9", "--angle", "30", "--friction", "-0.1"], "--friction"),
        (vec!["--speed", "-1", "--angle", "30"], "--speed"),
        (vec!["--speed", "3.9", "--angle", "30", "--theta-crit", "-1"], "--theta-crit"),
        (vec!["--speed", "3.9", "--angle", "30", "--normal-speed", "1", "--tangential-speed", "1"], "--speed/--angle"),
        (vec!["--speed", "3.9", "--tangential-speed", "1"], "--speed/--angle"),
        (vec!["--speed", "3.9"], "--angle"),
        (vec!["--angle", "30"], "--speed"),
        (vec!["--normal-speed", "1"], "--tangential-speed"),
        (vec!["--tangential-speed", "1"], "--normal-speed"),
        (vec!["--normal-speed", "0", "--tangential-speed", "1"], "--normal-speed"),
        (vec![], "--speed"),
        (vec!["--speed", "3.9", "--angle", "30", "--partner-spin", "5"], "--partner-spin"),
    ] {
        let o = run(&extra);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {err}");
        assert!(err.contains(want) && err.trim().lines().count() == 1, "{extra:?}: {err}");
        assert!(o.stdout.is_empty());
    }
}

#[test]
fn the_oblique_study_writes_its_table_and_charts_and_refuses_bad_angles() {
    let d = std::env::temp_dir().join(format!("jkrdem-oblique-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let study = concat!(env!("CARGO_MANIFEST_DIR"), "/studies/oblique_alumina.toml");
    // At a 4 times finer step than the default: the micro-slip region's integration
    // error at the default step is several 1e-3 in e_t (docs/oblique.md).
    let fine = d.join("fine.toml");
    let text = std::fs::read_to_string(study).unwrap().replace("[oblique]", "[integrator]\nstep = 0.05\n\n[oblique]");
    std::fs::write(&fine, text).unwrap();
    let out = d.join("out");
    let o = jkrdem(&["run", fine.to_str().unwrap(), "--output", out.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in ["oblique.csv", "summary.json", "tangential_restitution.svg", "rebound_angle.svg", "spin.svg"] {
        assert!(out.join(f).exists(), "{f}");
    }
    let csv = std::fs::read_to_string(out.join("oblique.csv")).unwrap();
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap_or(f64::NAN)).collect())
        .collect();
    assert_eq!(rows.len(), 82);
    // Hertz-Mindlin-Coulomb without adhesion is self-similar in the speed but for the
    // lever r - delta of the tangential force: e_t(angle) at 3.9 and 1.0 m/s agrees to
    // the relative overlap delta_max / r of the faster impacts.
    let (fast, slow) = rows.split_at(41);
    let worst = fast.iter().zip(slow).skip(1).map(|(a, b)| (a[E_T] - b[E_T]).abs()).fold(0.0, f64::max);
    let lever = fast.iter().map(|r| r[MAX_OVERLAP]).fold(0.0, f64::max) / 2.5e-3;
    assert!(worst < lever, "e_t differs by {worst} between the speeds (delta_max / r = {lever})");
    // The classic shape: a minimum between 10 and 30 degrees, back towards 1 at grazing.
    let (imin, _) =
        fast.iter()
            .enumerate()
            .skip(1)
            .fold((0, f64::INFINITY), |b, (k, r)| if r[E_T] < b.1 { (k, r[E_T]) } else { b });
    assert!((10.0..30.0).contains(&fast[imin][1]), "minimum of e_t at {} deg", fast[imin][1]);
    assert!(fast[40][E_T] > 0.95);
    // A bad angle is refused before anything is written.
    let bad = d.join("bad.toml");
    std::fs::write(&bad, std::fs::read_to_string(study).unwrap().replace("to = 80.0", "to = 95.0")).unwrap();
    let out2 = d.join("out2");
    let o = jkrdem(&["run", bad.to_str().unwrap(), "--output", out2.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("oblique.to = 95") && err.contains("[0, 90)"), "{err}");
    assert!(!out2.join("oblique.csv").exists());
}

#[test]
fn the_oblique_study_sweeps_a_grid_of_resistances_and_names_a_bad_one() {
    let d = std::env::temp_dir().join(format!("jkrdem-oblique-grid-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let shipped =
        std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/oblique_alumina.toml"))
            .unwrap()
            .replace("speeds = [3.9, 1.0]", "speeds = [3.9]");
    let study = |grid: &str| {
        let f = d.join("g.toml");
        std::fs::write(&f, format!("{shipped}\n[grid]\n{grid}\n")).unwrap();
        let out = d.join("out");
        let _ = std::fs::remove_dir_all(&out);
        (jkrdem(&["run", f.to_str().unwrap(), "--output", out.to_str().unwrap(), "--quiet"]), out)
    };
    let (o, out) = study("mu = [0.05, 0.2]\ndamping = [0.0, 0.1]");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out.join("oblique.csv")).unwrap();
    let mut lines = csv.lines().filter(|l| !l.starts_with('#'));
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| head.iter().position(|h| *h == name).unwrap();
    let cli = String::from_utf8(run(&["--speed", "3.9", "--angle", "10"]).stdout).unwrap();
    assert_eq!(cli.lines().next().unwrap(), head.join(","), "jkrdem oblique writes the study's columns");
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|x| x.parse().unwrap_or(f64::NAN)).collect()).collect();
    assert_eq!(rows.len(), 4 * 41, "2 x 2 points x 41 angles");
    let points: std::collections::BTreeSet<(u64, u64)> =
        rows.iter().map(|r| (r[col("mu")].to_bits(), r[col("damping")].to_bits())).collect();
    assert_eq!(points.len(), 4);
    // In gross sliding (60 degrees, both mu) e_t = 1 - mu (1 + e_n) / tan(angle), to 2e-3
    // (the impulse closed form), whatever the tangential damping.
    for r in rows.iter().filter(|r| r[col("angle")] == 60.0) {
        let (mu, e_n) = (r[col("mu")], r[col("e_n")]);
        let want = 1.0 - mu * (1.0 + e_n) / 60f64.to_radians().tan();
        assert!((r[col("e_t")] - want).abs() < 2e-3, "mu {mu}: e_t {} vs {want}", r[col("e_t")]);
    }
    for (grid, want) in
        [("mu = [0.1, -0.1]", "grid.mu"), ("theta_crit = []", "grid.theta_crit"), ("friction = [0.1]", "friction")]
    {
        let (o, out) = study(grid);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{grid}: {err}");
        assert!(err.contains(want) && err.trim().lines().count() == 1, "{grid}: {err}");
        assert!(!out.exists(), "{grid}: nothing written");
    }
    let _ = std::fs::remove_dir_all(&d);
}
