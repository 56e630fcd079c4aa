//! The packing engine against closed forms and the 1D impact solver.

use jkrdem::contact::{BreakRule, Damping, Particle, Partner, Resistance};
use jkrdem::dem::{Engine, EngineConfig};
use jkrdem::scene::impact::{ImpactModel, Integrator};
use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};

const R: f64 = 5e-6;

fn config(gamma: f64, alpha: f64, res: Resistance, gravity: f64, dt_factor: f64) -> EngineConfig {
    let particle = Particle::new(R, 2500.0, 1e7, 0.2).unwrap();
    let tc = R * (2500f64.powi(2) / (1e14 * 0.5)).powf(0.2);
    EngineConfig {
        particle,
        surface_energy: gamma,
        wall: Partner::RigidWall,
        wall_surface_energy: gamma,
        alpha,
        rule: BreakRule::Marshall,
        resistance: res,
        wall_resistance: None,
        width: 12.0 * R,
        dt: dt_factor * tc,
        gravity,
        skin: 0.3 * R,
        max_overlap: 0.2,
        range: 0.05 * R,
    }
}

/// Random non-overlapping particles with random velocities of size ~u.
fn gas(eng: &mut Engine, n: usize, u: f64, seed: u64) {
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let w = eng.config().width;
    while eng.len() < n {
        let p = Vector3::new(rng.random::<f64>() * w, rng.random::<f64>() * w, R * (1.5 + 8.0 * rng.random::<f64>()));
        if (0..eng.len()).all(|j| jkrdem::dem::min_image(eng.position(j) - p, w).norm() > 2.2 * R) {
            let v = Vector3::new(rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5)
                * (2.0 * u);
            eng.add(p, v, R).unwrap();
        }
    }
}

#[test]
fn elastic_gas_conserves_energy_and_dissipative_gas_only_loses_it() {
    rayon::scope(|_| energy_scene());
}

fn energy_scene() {
    // Elastic: tiny gamma (pull-off work ~1e-10 of the kinetic energy), no damping,
    // no friction. Gravity keeps the gas near the wall; many collisions.
    let g = 2500.0;
    let mut eng = Engine::new(config(1e-7, 0.0, Resistance::none(), g, 0.02)).unwrap();
    gas(&mut eng, 30, 0.5, 7);
    let e0 = eng.energy().total();
    let mut worst: f64 = 0.0;
    for _ in 0..40 {
        for _ in 0..1000 {
            eng.step().unwrap();
        }
        worst = worst.max((eng.energy().total() - e0).abs() / e0);
    }
    assert!(eng.breaks() > 50, "only {} collisions", eng.breaks());
    eprintln!("elastic: {} collisions, worst relative energy error {worst:.2e}", eng.breaks());
    assert!(worst < 1e-5, "relative energy error {worst:.2e}");

    // Dissipative: damping (e = 0.7), friction, rolling resistance, adhesion.
    let alpha = Damping::Restitution(0.7).alpha().unwrap();
    let res = Resistance { mu: 0.3, theta_crit: 0.01, ..Resistance::default() };
    let mut eng = Engine::new(config(1e-4, alpha, res, g, 0.02)).unwrap();
    gas(&mut eng, 30, 0.5, 7);
    let e0 = eng.energy().total();
    let mut prev = e0;
    for _ in 0..40 {
        for _ in 0..1000 {
            eng.step().unwrap();
        }
        let e = eng.energy().total();
        assert!(e <= prev + 1e-3 * e0, "energy rose from {prev:.4e} to {e:.4e}");
        prev = e;
    }
    assert!(prev < 0.5 * e0, "lost too little: {:.3}", prev / e0);
}

/// Collide particle 1 into particle 0 (or particle 0 into the wall) and return the
/// normal restitution `-(v_rel . n)_out / (v_rel . n)_in`, `n` the line of centres at
/// formation and at break.
fn engine_restitution(cfg: EngineConfig, u: f64, offset: f64, wall: bool) -> f64 {
    let mut eng = Engine::new(cfg).unwrap();
    let w = cfg.width;
    let rel = |e: &Engine| -> (f64, Vector3<f64>) {
        if wall {
            (e.velocity(0).dot(&-Vector3::z()), -Vector3::z())
        } else {
            let d = jkrdem::dem::min_image(e.position(1) - e.position(0), w);
            let n = d / d.norm();
            ((e.velocity(0) - e.velocity(1)).dot(&n), n)
        }
    };
    if wall {
        eng.add(Vector3::new(0.5 * w, 0.5 * w, 1.2 * R), Vector3::new(0.0, 0.0, -u), R).unwrap();
    } else {
        // Far from the wall: nothing else to touch.
        eng.add(Vector3::new(0.5 * w, 0.5 * w, 6.0 * R), Vector3::new(0.0, 0.0, 0.5 * u), R).unwrap();
        eng.add(Vector3::new(0.5 * w + offset * 2.0 * R, 0.5 * w, 8.3 * R), Vector3::new(0.0, 0.0, -0.5 * u), R)
            .unwrap();
    }
    let active = |e: &Engine| {
        let (pp, pw) = e.contact_count();
        if wall {
            pw > 0
        } else {
            pp > 0
        }
    };
    let mut v_in = None;
    for _ in 0..200_000 {
        let was = active(&eng);
        let before = rel(&eng).0;
        eng.step().unwrap();
        let now = active(&eng);
        if !was && now {
            v_in = Some(before);
        }
        if was && !now {
            let v_out = rel(&eng).0;
            return -v_out / v_in.unwrap();
        }
    }
    panic!("no separation");
}

#[test]
fn normal_restitution_matches_the_impact_solver() {
    rayon::scope(|_| {
        let gamma = 2e-4;
        let alpha = Damping::Restitution(0.8).alpha().unwrap();
        let u = 0.5;
        let p = Particle::new(R, 2500.0, 1e7, 0.2).unwrap();
        let integ = Integrator::default();
        let want_pp = ImpactModel::new(p, Partner::Particle, gamma, Damping::Alpha(alpha), BreakRule::Marshall)
            .unwrap()
            .impact(u, &integ)
            .unwrap()
            .e;
        let want_pw = ImpactModel::new(p, Partner::RigidWall, gamma, Damping::Alpha(alpha), BreakRule::Marshall)
            .unwrap()
            .impact(u, &integ)
            .unwrap()
            .e;
        assert!(want_pp > 0.3 && want_pp < 0.8, "{want_pp}");
        let res = Resistance { mu: 0.3, theta_crit: 0.01, ..Resistance::default() };
        let cfg = config(gamma, alpha, res, 0.0, 0.005);
        let head_on = engine_restitution(cfg, u, 0.0, false);
        assert!((head_on / want_pp - 1.0).abs() < 5e-4, "head-on {head_on} vs {want_pp}");
        let wall = engine_restitution(cfg, u, 0.0, true);
        assert!((wall / want_pw - 1.0).abs() < 5e-4, "wall {wall} vs {want_pw}");
        // Oblique: impact parameter 0.3 d; the normal turns a little during contact.
        let oblique = engine_restitution(cfg, u * (1.0f64 - 0.09).sqrt().recip(), 0.3, false);
        eprintln!("e: head-on {head_on} wall {wall} oblique {oblique}; 1D {want_pp} {want_pw}");
        assert!((oblique / want_pp - 1.0).abs() < 2e-3, "oblique {oblique} vs {want_pp}");
    });
}

#[test]
fn contact_survives_neighbour_rebuilds_at_negative_overlap() {
    let res = Resistance { mu: 0.3, theta_crit: 0.01, ..Resistance::default() };
    let cfg = config(0.01, 0.0, res, 0.0, 0.02);
    let mut eng = Engine::new(cfg).unwrap();
    let w = cfg.width;
    let c = Vector3::new(0.5 * w, 0.5 * w, 5.0 * R);
    // Touching at zero overlap, with a tangential relative velocity to load the springs.
    eng.add(c, Vector3::new(0.0, 0.01, 0.0), R).unwrap();
    eng.add(c + Vector3::x() * 2.0 * R, Vector3::new(0.0, -0.01, 0.0), R).unwrap();
    eng.set_spin(0, Vector3::new(0.0, 0.0, 1e3));
    for _ in 0..20 {
        eng.step().unwrap();
    }
    let h = eng.history(0, 1).expect("contact formed");
    assert!(h.slide.norm() > 0.0 && h.roll.norm() > 0.0 && h.twist == 0.0);
    // Pull apart to half the critical overlap (a neck), at rest.
    let law = eng.pair_law(R, R).unwrap();
    let neck = 0.5 * law.normal().break_overlap();
    for i in 0..2 {
        eng.set_velocity(i, Vector3::zeros());
        eng.set_spin(i, Vector3::zeros());
    }
    eng.set_position(1, eng.position(0) + Vector3::x() * (2.0 * R - neck));
    let h = eng.history(0, 1).unwrap();
    for _ in 0..3 {
        eng.rebuild_neighbours().unwrap();
        assert_eq!(eng.history(0, 1), Some(h), "history changed by a rebuild");
    }
    eng.step().unwrap();
    assert!(eng.history(0, 1).is_some(), "neck lost");
    let (f0, _) = eng.load(0);
    assert!(f0.x > 0.0, "neck force not attractive: {f0:?}");
    // A pair that never touched, at the same negative overlap, does not attract.
    let mut fresh = Engine::new(cfg).unwrap();
    fresh.add(c, Vector3::zeros(), R).unwrap();
    fresh.add(c + Vector3::x() * (2.0 * R - neck), Vector3::zeros(), R).unwrap();
    fresh.step().unwrap();
    assert!(fresh.history(0, 1).is_none());
    assert_eq!(fresh.load(0).0.norm(), 0.0);
    // Beyond the break overlap the neck is lost.
    eng.set_position(1, eng.position(0) + Vector3::x() * (2.0 * R - 1.01 * law.normal().break_overlap()));
    eng.step().unwrap();
    assert!(eng.history(0, 1).is_none());
}

/// A sphere launched sliding on the wall (no spin) must end rolling without slip at
/// `5/7` of its speed, spinning forwards: angular momentum about the contact point is
/// conserved by friction and gravity. Guards the sign of the wall's tangential force
/// and torque (the lift-off study, docs/performance.md (packing section)); wall without rolling
/// and twisting resistance, as a LAMMPS `wall/gran` wall.
#[test]
fn sliding_sphere_on_the_wall_ends_rolling_at_five_sevenths() {
    let res = Resistance { mu: 0.3, theta_crit: 0.01, ..Resistance::default() };
    let wall_res = Resistance { rolling: false, twisting: false, ..res };
    let g = 1e4;
    let cfg = EngineConfig { wall_resistance: Some(wall_res), ..config(1e-9, 0.3, res, g, 0.1) };
    let mut e = Engine::new(cfg).unwrap();
    let p = cfg.particle;
    // Hertz equilibrium overlap under the weight (rigid wall: E* = E / (1 - nu^2)).
    let es = p.youngs / (1.0 - p.poisson * p.poisson);
    let delta = (3.0 * p.mass() * g / (4.0 * es * R.sqrt())).powf(2.0 / 3.0);
    let v0 = 0.01;
    e.add(Vector3::new(6.0 * R, 6.0 * R, R - delta), Vector3::new(v0, 0.0, 0.0), R).unwrap();
    let lever = R - delta;
    let l0 = p.mass() * v0 * lever;
    while e.time() < 2e-4 {
        e.step().unwrap();
    }
    assert!(e.wall_contact(0), "the sphere left the wall");
    let (v, w) = (e.velocity(0), e.spin(0));
    // Angular momentum about the contact point, m v l + I w.
    let i = 0.4 * p.mass() * R * R;
    let l = p.mass() * v.x * lever + i * w.y;
    assert!((l / l0 - 1.0).abs() < 1e-3, "L {l} vs {l0}");
    assert!((v.x / (5.0 / 7.0 * v0) - 1.0).abs() < 2e-3, "v {} vs {}", v.x, 5.0 / 7.0 * v0);
    assert!(w.y > 0.0 && (w.y * lever / v.x - 1.0).abs() < 1e-3, "no-slip: w r {} vs v {}", w.y * lever, v.x);
}
