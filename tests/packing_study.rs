//! Deposition studies: structure against the published trend, determinism,
//! failure checks and input validation.

use jkrdem::contact::Partner;
use jkrdem::dem::{Engine, EngineConfig, Team};
use jkrdem::observe::Silent;
use jkrdem::scene::packing::summarize;
use jkrdem::scene::packing::{deposit, PackingConfig};
use jkrdem::study::packing::PackingStudy;
use nalgebra::Vector3;

mod common;
use common::gas::{gas, gas_config};

/// A small, fast deposition at adhesion number `ad`: 250 spheres in a 5 d box,
/// reduced modulus, a dense stream, and strong gravity so that the weakly adhesive
/// particles that rebound come back (U0^2 / 2g = 10 d).
fn small_spec(ad: f64) -> PackingConfig {
    let gamma = ad * 2500.0 * 0.25 * 5e-6;
    PackingStudy::from_toml(
        &format!(
            r#"
kind = "packing"
name = "test"
[particle]
radius = 5e-6
density = 2500.0
youngs = 1e7
poisson = 0.17
[contact]
surface_energy = {gamma}
damping = {{ restitution = 0.5 }}
[deposition]
count = 250
box_width = 5.0
stream_fraction = 0.3
gravity = 1250.0
[run]
time_step_factor = 0.1
rest_time = 200
rest_energy = 1e-3
max_time = 2e-3
[structure]
bottom_margin = 2.0
top_margin = 2.0
"#
        ),
        "test",
    )
    .unwrap()
}

#[test]
fn packing_fraction_and_coordination_fall_with_adhesion() {
    let mut last = (1.0, 10.0);
    for ad in [0.01, 1.0, 10.0] {
        let spec = small_spec(ad);
        assert!((spec.adhesion_number() - ad).abs() < 1e-12 * ad);
        let dep = deposit(&spec, &Silent).unwrap();
        assert!(dep.settled, "Ad = {ad} did not settle");
        let s = summarize(&spec, &dep).unwrap();
        eprintln!(
            "Ad = {ad}: phi = {:.4} (voronoi {:.4}), Z = {:.3}, slab {} particles",
            s.structure.packing_fraction,
            s.structure.packing_fraction_voronoi,
            s.structure.coordination_number,
            s.structure.slab_count
        );
        // Published ranges (model.md §7): phi 0.135-0.639, Z 2.11-6.40.
        assert!(
            s.structure.packing_fraction > 0.135 && s.structure.packing_fraction < 0.639,
            "phi {}",
            s.structure.packing_fraction
        );
        assert!(
            s.structure.coordination_number > 2.11 && s.structure.coordination_number < 6.40,
            "Z {}",
            s.structure.coordination_number
        );
        assert!(
            s.structure.packing_fraction < last.0 && s.structure.coordination_number < last.1,
            "no fall at Ad = {ad}"
        );
        assert!((s.structure.packing_fraction_voronoi / s.structure.packing_fraction - 1.0).abs() < 0.05);
        let total: f64 = s.structure.contact_distribution.iter().sum();
        assert!((total - 1.0).abs() < 1e-12);
        last = (s.structure.packing_fraction, s.structure.coordination_number);
    }
}

fn run_gas(threads: usize, team: bool) -> Vec<Vector3<f64>> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| {
        let mut e = gas(0.0);
        e.set_partitions(3);
        if team {
            Team::scope(threads, |t| (0..3000).for_each(|_| e.step_in(t).unwrap()));
        } else {
            (0..3000).for_each(|_| e.step().unwrap());
        }
        assert!(e.contact_count().0 > 10);
        e.positions().iter().chain(e.velocities()).chain(e.spins()).copied().collect()
    })
}

/// The gas of [`gas`] after 3000 steps, through the batched or the scalar contact path.
fn run_gas_path(spread: f64, batched: bool) -> (Vec<Vector3<f64>>, u64) {
    let mut e = gas(spread);
    e.set_batched(batched);
    (0..3000).for_each(|_| e.step().unwrap());
    assert!(e.contact_count().0 > 10);
    (e.positions().iter().chain(e.velocities()).chain(e.spins()).copied().collect(), e.breaks())
}

#[test]
fn batched_and_scalar_contacts_give_the_same_bits() {
    // Monodisperse (one law in every lane) and polydisperse (a law per lane).
    for spread in [0.0, 0.08] {
        let (batched, breaks) = run_gas_path(spread, true);
        assert!(breaks > 0, "the scene should break contacts (spread {spread})");
        assert_eq!((batched, breaks), run_gas_path(spread, false), "spread {spread}");
    }
}

#[test]
fn advancing_many_steps_at_once_gives_the_bits_of_single_steps() {
    let gas = || gas(0.0);
    let state = |e: &Engine| -> Vec<Vector3<f64>> {
        e.positions().iter().chain(e.velocities()).chain(e.spins()).copied().collect()
    };
    let mut one = gas();
    (0..3000).for_each(|_| one.step().unwrap());
    // Uneven batches, rayon and a team of two.
    let mut many = gas();
    for k in [1u64, 7, 992, 1000, 1000] {
        many.advance(k, None).unwrap();
    }
    assert_eq!((many.steps(), many.rebuilds(), many.breaks()), (one.steps(), one.rebuilds(), one.breaks()));
    assert_eq!(state(&many), state(&one));
    let mut team = gas();
    Team::scope(2, |t| (0..3).for_each(|_| team.advance(1000, Some(t)).unwrap()));
    assert_eq!(state(&team), state(&one));
    assert!(one.rebuilds() > 1 && one.contact_count().0 > 10);
}

#[test]
fn results_do_not_depend_on_the_number_of_threads() {
    let one = run_gas(1, false);
    assert_eq!(one, run_gas(2, false));
    // A spinning team of 2 and of 3 threads: the same bits.
    assert_eq!(one, run_gas(2, true));
    assert_eq!(one, run_gas(3, true));
}

#[test]
fn failures_stop_the_run_with_a_named_limit() {
    let r = 5e-6;
    let two = |cfg: EngineConfig, u: f64| {
        let mut e = Engine::new(cfg).unwrap();
        let c = Vector3::new(4.0 * r, 4.0 * r, 6.0 * r);
        e.add(c, Vector3::new(0.0, 0.0, u), r).unwrap();
        e.add(c + Vector3::z() * 2.2 * r, Vector3::new(0.0, 0.0, -u), r).unwrap();
        let mut out = Ok(());
        for _ in 0..20_000 {
            out = e.step().map_err(jkrdem::Error::from);
            if out.is_err() {
                break;
            }
        }
        out.unwrap_err().to_string()
    };
    let cfg = EngineConfig { gravity: 0.0, ..gas_config() };
    let msg = two(EngineConfig { max_overlap: 1e-3, ..cfg }, 0.5);
    assert!(msg.contains("max_overlap"), "{msg}");
    let msg = two(cfg, 1e3);
    assert!(msg.contains("half the skin"), "{msg}");
    let mut e = Engine::new(cfg).unwrap();
    e.add(Vector3::new(4.0 * r, 4.0 * r, 6.0 * r), Vector3::new(f64::NAN, 0.0, 0.0), r).unwrap();
    let msg = jkrdem::Error::from(e.step().unwrap_err()).to_string();
    assert!(msg.starts_with("simulation failed"), "{msg}");
}

#[test]
fn bad_input_names_field_value_and_range() {
    let base = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/studies/pack_small.toml")).unwrap();
    let spec = PackingStudy::from_toml(&base, "pack_small").unwrap();
    assert_eq!(spec.deposition.count, 1000);
    assert!((spec.adhesion_number() - 1.0).abs() < 1e-12);
    let cases = [
        ("count = 1000", "count = 0", "deposition.count"),
        ("velocity = 0.5 ", "velocity = -0.5 ", "deposition.velocity"),
        ("mu = 0.3", "mu = -0.3", "contact.resistance.mu"),
        ("time_step_factor = 0.1", "time_step_factor = 0.9", "run.time_step_factor"),
        ("box_width = 8.0", "box_width = 2.0", "deposition.box_width"),
        ("radius = 5e-6", "radius = 0.0", "particle.radius"),
        ("stream_fraction = 0.1", "stream_fraction = 0.5", "deposition.stream_fraction"),
    ];
    for (from, to, field) in cases {
        assert!(base.contains(from), "{from}");
        let text = base.replacen(from, to, 1);
        let err = PackingStudy::from_toml(&text, "pack_small").unwrap_err().to_string();
        assert!(err.contains(field) && err.contains("allowed"), "{field}: {err}");
    }
    let err = PackingStudy::from_toml(&base.replacen("kind = \"packing\"", "kind = \"impact\"", 1), "pack_small")
        .unwrap_err();
    assert!(err.to_string().contains("kind"));
}

#[test]
fn polydisperse_stream_and_cloud_scenes_run() {
    let mut spec = small_spec(1.0);
    spec.deposition.count = 120;
    spec.size_spread = 0.2;
    spec.structure.bottom_margin = 1.0;
    spec.structure.top_margin = 1.0;
    let dep = deposit(&spec, &Silent).unwrap();
    let r = dep.engine.radii();
    let (lo, hi) = r.iter().fold((f64::MAX, 0.0f64), |a, &x| (a.0.min(x), a.1.max(x)));
    assert!(lo >= 0.8 * 5e-6 && hi <= 1.2 * 5e-6 && hi - lo > 0.2 * 5e-6);
    let s = summarize(&spec, &dep).unwrap();
    assert!(s.structure.packing_fraction > 0.2 && s.structure.packing_fraction < 0.7);
    assert!(s.structure.local_fraction.iter().all(|f| *f > 0.0 && *f < 1.0));
    // Cloud start (the LAMMPS peer scene): all particles in at t = 0.
    let mut spec = small_spec(1.0);
    spec.deposition.count = 120;
    spec.deposition.cloud_fraction = Some(0.25);
    spec.run.max_time = Some(1e-5);
    let dep = deposit(&spec, &Silent).unwrap();
    assert_eq!(dep.engine.len(), 120);
}

#[test]
fn wall_resistance_overrides_the_particles_at_the_wall_only() {
    let base = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/studies/pack_small.toml")).unwrap();
    let spec = PackingStudy::from_toml(&base, "pack_small").unwrap();
    assert!(spec.wall_resistance.is_none());
    let cfg = jkrdem::scene::packing::deposit::engine_config(&spec).unwrap();
    let e = Engine::new(cfg).unwrap();
    let r = cfg.particle.radius;
    assert!(e.wall_law(r).unwrap().rolling() && e.wall_law(r).unwrap().twisting());
    let text = format!("{base}\n[partner.resistance]\nmu = 0.5\nrolling = false\ntwisting = false\n");
    let spec = PackingStudy::from_toml(&text, "pack_small").unwrap();
    let w = spec.wall_resistance.unwrap();
    assert!(!w.rolling && !w.twisting && w.mu == 0.5);
    let cfg = jkrdem::scene::packing::deposit::engine_config(&spec).unwrap();
    let e = Engine::new(cfg).unwrap();
    let (pw, pp) = (e.wall_law(r).unwrap(), e.pair_law(r, r).unwrap());
    assert!(!pw.rolling() && !pw.twisting() && pw.mu() == 0.5);
    assert!(pp.rolling() && pp.twisting() && pp.mu() == spec.resistance.mu);
    let bad = format!("{base}\n[partner.resistance]\nrolling_stiffness = -1.0\n");
    let err = PackingStudy::from_toml(&bad, "pack_small").unwrap_err().to_string();
    assert!(err.contains("partner.resistance.rolling_stiffness"), "{err}");
}

/// `[reduction]` in a packing study runs the reduced set of model.md §5: the modulus
/// (particle and wall) times lambda, the surface energy times lambda^(2/5) for `fast`,
/// the time step longer by lambda^(-2/5), the scene's durations kept in seconds; the
/// same scene as the reduce study's for that law.
#[test]
fn a_packing_study_runs_a_reduced_set_with_the_real_durations() {
    use jkrdem::contact::reduction::{Reduction, ReductionLaw};
    let base = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/studies/pack_small.toml")).unwrap();
    let wall =
        base.replace("kind = \"rigid_wall\"", "kind = \"wall\"\nyoungs = 2e7\npoisson = 0.3\nsurface_energy = 2e-3");
    let real = PackingStudy::from_toml(&wall, "real").unwrap();
    let lambda = 1e-2;
    let text = format!("{wall}\n[reduction]\nlaw = \"fast\"\nlambda = {lambda}\n");
    let red = PackingStudy::from_toml(&text, "reduced").unwrap();
    let rel = |a: f64, b: f64| (a / b - 1.0).abs();
    assert!(rel(red.particle.youngs, lambda * real.particle.youngs) < 1e-12);
    match (red.wall, real.wall) {
        (Partner::Wall { youngs: a, .. }, Partner::Wall { youngs: b, .. }) => assert!(rel(a, lambda * b) < 1e-12),
        w => panic!("wall kept: {w:?}"),
    }
    assert!(rel(red.surface_energy, real.surface_energy * lambda.powf(0.4)) < 1e-12);
    assert!(rel(red.wall_surface_energy.unwrap(), 2e-3 * lambda.powf(0.4)) < 1e-12);
    assert!(rel(red.time_step(), real.time_step() * lambda.powf(-0.4)) < 1e-12);
    assert!(rel(red.max_time(), real.max_time()) < 1e-15);
    assert!(rel(red.run.rest_time * red.collision_time(), real.run.rest_time * real.collision_time()) < 1e-12);
    let via_law = real.with_material(&Reduction::new(ReductionLaw::Fast, lambda).unwrap().apply(&real.material()).set);
    assert_eq!(format!("{via_law:?}"), format!("{red:?}"));
    // A bad factor is named in its section.
    let bad = text.replace(&format!("lambda = {lambda}"), "lambda = 2.0");
    let e = PackingStudy::from_toml(&bad, "bad").unwrap_err().to_string();
    assert!(e.contains("reduction.lambda") && e.contains("(0, 1]"), "{e}");
}
