//! Oblique impacts per second on the current thread pool (`RAYON_NUM_THREADS=1` for one
//! core), and their accuracy at that step: `N` (default 100,000) alumina-on-glass
//! impacts at 3.9 m/s, angles 0-80 degrees, at the step `STEP` (default 0.2, the default
//! step), timed inside the process (the loop only); the accuracy is the largest
//! difference over 81 angles 0-80 degrees from the same impacts at h = 0.00625.
//! `cargo run --release --example oblique_bench [STEP] [N]`
use jkrdem::contact::{BreakRule, Damping, Particle, Partner, Resistance};
use jkrdem::scene::impact::Integrator;
use jkrdem::scene::oblique::ObliqueModel;

fn main() {
    let step: f64 = std::env::args().nth(1).map_or(0.2, |s| s.parse().expect("STEP: a number"));
    let integ = Integrator::with_step(step).expect("STEP in (0, 1]");
    let n: usize = std::env::args().nth(2).map_or(100_000, |s| s.parse().expect("N: a count"));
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
    let angles: Vec<f64> = (0..n).map(|k| 80.0 * k as f64 / (n - 1).max(1) as f64).collect();
    let t = std::time::Instant::now();
    let v = m.sweep(3.9, &angles, 0.0, &integ).unwrap();
    let s = t.elapsed().as_secs_f64();
    let steps: u64 = v.iter().map(|i| i.normal.steps).sum();
    // Accuracy against the fine step.
    let check: Vec<f64> = (0..81).map(|k| k as f64).collect();
    let fine = m.sweep(3.9, &check, 0.0, &Integrator::with_step(0.00625).unwrap()).unwrap();
    let coarse = m.sweep(3.9, &check, 0.0, &integ).unwrap();
    let w_scale = 2.5 * 0.092 * 1.98 * 3.9 / p.radius;
    let (mut de_n, mut de_t, mut dw) = (0f64, 0f64, 0f64);
    for (f, c) in fine.iter().zip(&coarse) {
        de_n = de_n.max((f.normal.e - c.normal.e).abs());
        if f.v_t > 0.0 {
            de_t = de_t.max((f.e_t - c.e_t).abs());
        }
        dw = dw.max((f.spin_out - c.spin_out).abs() / w_scale);
    }
    println!(
        "step {step}: {n} oblique impacts in {s:.3} s on {} threads: {:.3e} impacts/s, {:.1} steps per impact; \
         max error over 0-80 degrees against h = 0.00625: e_n {de_n:.1e}, e_t {de_t:.1e}, spin {dw:.1e} of the sliding spin at normal speed 3.9",
        rayon::current_num_threads(),
        n as f64 / s,
        steps as f64 / n as f64
    );
}
