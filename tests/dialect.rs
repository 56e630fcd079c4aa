//! One dialect: the same `[particle]`, `[partner]` and `[contact]` text loads into every
//! study kind, and an old spelling fails in every kind with an error naming the new one.

use jkrdem::study::{plan_study, RunOptions};
use std::path::{Path, PathBuf};

/// The shared sections, as a user writes them once.
const SHARED: &str = r#"
[particle]
radius = 2.5e-6
density = 2500.0
youngs = 7.0e8
poisson = 0.17

[partner]
kind = "wall"
youngs = 1.82e9
poisson = 0.3

[contact]
surface_energy = 0.05
damping = { alpha = 0.2 }
break_rule = "marshall"
"#;

/// The resistances, for the kinds with a tangential contact (packings, the reduction
/// study's laws, a fit's reported resistances).
const RESISTANCE: &str = "[contact.resistance]\nmu = 0.3\ntheta_crit = 0.01\n";

const DEPOSITION: &str = "[deposition]\ncount = 20\nbox_width = 5.0\nvelocity = 1.0\ncloud_fraction = 0.2\n";

/// The sampling sections of an uncertainty study.
const UQ: &str = "[[parameter]]\nname = \"surface_energy\"\ndist = \"uniform\"\nlow = 0.04\nhigh = 0.06\n[design]\nkind = \"mc\"\nsamples = 2\n";

/// Each kind's own sections, to go with [`SHARED`].
fn kinds() -> Vec<(&'static str, String)> {
    vec![
        ("impact_sweep", "[sweep]\nvelocities = [0.5, 1.0]\n".to_string()),
        ("oblique", "[oblique]\nspeeds = [1.0]\nangles = [10.0, 45.0]\n".to_string()),
        ("packing", DEPOSITION.to_string()),
        ("reduce", "[reduce]\nlambdas = [0.1]\n[impacts]\ncount = 4\n".to_string()),
        ("reduce", format!("[reduce]\nlambdas = [0.1]\n[packing]\nseeds = [1, 2]\n{DEPOSITION}")),
        ("uncertainty", format!("[scene]\nkind = \"impact\"\nobservables = [\"sticking_velocity\"]\n{UQ}")),
        ("uncertainty", format!("[scene]\nkind = \"packing\"\n{DEPOSITION}{UQ}")),
    ]
}

fn dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("jkrdem-dialect-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Plan `text` into a fresh output folder `d/out-N` (each study its own folder: a
/// folder holding another study's results is refused).
fn plan(d: &Path, text: &str) -> jkrdem::Result<()> {
    static N: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let n = N.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let f = d.join("s.toml");
    std::fs::write(&f, text).unwrap();
    plan_study(&f, &RunOptions::into_dir(d.join(format!("out-{n}")))).map(|_| ())
}

/// Whether any output folder was created in `d`.
fn any_output(d: &Path) -> bool {
    std::fs::read_dir(d).unwrap().flatten().any(|e| e.file_name().to_string_lossy().starts_with("out-"))
}

#[test]
fn the_same_shared_sections_load_into_every_kind() {
    let d = dir("same");
    for (k, (kind, own)) in kinds().into_iter().enumerate() {
        let text = format!("kind = \"{kind}\"\nname = \"t{k}\"\n{SHARED}\n{own}");
        plan(&d, &text).unwrap_or_else(|e| panic!("{kind}: {e}"));
    }
    // A fit reads the same particle, partner, break rule and resistances; it refuses the
    // two values it fits, by name.
    std::fs::write(d.join("d.csv"), "v_in,e\n0.5,0.2\n1.0,0.5\n2.0,0.6\n").unwrap();
    let fit = format!("kind = \"fit\"\nname = \"f\"\ndata = \"d.csv\"\n{SHARED}\n[fit]\nmethod = \"staged\"\n");
    let e = plan(&d, &fit).unwrap_err().to_string();
    assert!(e.contains("contact.surface_energy") && e.contains("fit"), "{e}");
    let fit = fit.replace("surface_energy = 0.05\ndamping = { alpha = 0.2 }\n", "");
    plan(&d, &fit).unwrap();
    // The resistances load alike where a tangential contact exists, and are refused by
    // name where none does.
    for (k, (kind, own)) in kinds().into_iter().enumerate() {
        let text = format!("kind = \"{kind}\"\nname = \"r{k}\"\n{SHARED}\n{RESISTANCE}\n{own}");
        let head_on = kind == "impact_sweep" || own.contains("kind = \"impact\"");
        match plan(&d, &text) {
            Ok(()) => assert!(!head_on, "{kind}: [contact.resistance] accepted by a head-on impact study"),
            Err(e) => {
                assert!(head_on, "{kind}: {e}");
                assert!(e.to_string().contains("contact.resistance"), "{e}");
            }
        }
    }
    let fit = fit.replace("[fit]", &format!("{RESISTANCE}\n[fit]"));
    plan(&d, &fit).unwrap();
    // The adhesion sweep reads the same sections; it sets the surface energy itself, so
    // it refuses one given, by name.
    let sweep = format!(
        "kind = \"adhesion_sweep\"\nname = \"a\"\n{SHARED}\n{RESISTANCE}\n{DEPOSITION}[sweep]\nadhesion_numbers = [0.1, 10.0]\n"
    );
    let e = plan(&d, &sweep).unwrap_err().to_string();
    assert!(e.contains("contact.surface_energy") && e.contains("adhesion_numbers"), "{e}");
    plan(&d, &sweep.replace("surface_energy = 0.05\n", "")).unwrap();
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn old_spellings_fail_in_every_kind_naming_the_new_one() {
    let d = dir("old");
    let old = [
        ("damping = { alpha = 0.2 }", "restitution = 0.9", "contact.damping = { restitution = E }"),
        ("damping = { alpha = 0.2 }", "damping = 0.2", "contact.damping = { alpha = A }"),
        ("break_rule = \"marshall\"", "break_rule = \"marshall\"\nfriction = 0.3", "contact.resistance.mu"),
        ("[partner]", "[wall]", "[partner]"),
    ];
    for (kind, own) in kinds() {
        for (from, to, new) in old {
            let text = format!("kind = \"{kind}\"\nname = \"t\"\n{}\n{own}", SHARED.replacen(from, to, 1));
            let e = plan(&d, &text).unwrap_err();
            assert_eq!(e.exit_code(), 2, "{kind}");
            assert!(e.to_string().contains(new), "{kind}: {e}");
            assert!(!any_output(&d), "{kind}: a refused file writes nothing");
        }
    }
    // Sections nested the old way.
    let e =
        plan(&d, "kind = \"uncertainty\"\nname = \"t\"\n[scene]\nkind = \"impact\"\n[scene.particle]\nradius = 1e-6\n")
            .unwrap_err();
    assert!(e.to_string().contains("[particle] at the top level"), "{e}");
    std::fs::remove_dir_all(&d).unwrap();
}
