//! Oblique impacts per second on the current thread pool (`RAYON_NUM_THREADS=1` for one
//! core): 100,000 alumina-on-glass impacts at 3.9 m/s, angles 0-70 degrees, default step.
//! `cargo run --release --example oblique_bench`
use jkrdem::contact::{BreakRule, Damping, Particle, Partner, Resistance};
use jkrdem::scene::impact::Integrator;
use jkrdem::scene::oblique::ObliqueModel;

fn main() {
    let p = Particle::new(2.5e-3, 4000.0, 3.8e11, 0.23).unwrap();
    let res = Resistance { mu: 0.092, ..Resistance::default() };
    let m = ObliqueModel::new(
        p,
        Partner::Wall { youngs: 7e10, poisson: 0.25 },
        1e-9,
        Damping::Restitution(0.98),
        BreakRule::Marshall,
        &res,
    )
    .unwrap();
    let n = 100_000;
    let angles: Vec<f64> = (0..n).map(|k| 70.0 * k as f64 / n as f64).collect();
    let t = std::time::Instant::now();
    let v = m.sweep(3.9, &angles, 0.0, &Integrator::default()).unwrap();
    let s = t.elapsed().as_secs_f64();
    let steps: u64 = v.iter().map(|i| i.normal.steps).sum();
    println!(
        "{n} oblique impacts in {s:.3} s on {} threads: {:.3e} impacts/s, {:.1} steps per impact",
        rayon::current_num_threads(),
        n as f64 / s,
        steps as f64 / n as f64
    );
}
