//! The packing engine against closed forms and the 1D impact solver.

use jkrdem::contact::{BreakRule, Damping, Particle, Partner, Resistance};
use jkrdem::scene::impact::{ImpactModel, Integrator};
use jkrdem::scene::packing::engine::{Engine, EngineConfig};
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
        if (0..eng.len()).all(|j| jkrdem::scene::packing::cells::min_image(eng.x[j] - p, w).norm() > 2.2 * R) {
            let v = Vector3::new(rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5) * (2.0 * u);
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
    assert!(eng.breaks > 50, "only {} collisions", eng.breaks);
    eprintln!("elastic: {} collisions, worst relative energy error {worst:.2e}", eng.breaks);
    assert!(worst < 1e-5, "relative energy error {worst:.2e}");

    // Dissipative: damping (e = 0.7), friction, rolling resistance, adhesion.
    let alpha = Damping::Restitution(0.7).alpha().unwrap();
    let res = Resistance { mu: 0.3, theta_crit: 0.01, limit_pull_off_force: None, damping: None };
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
