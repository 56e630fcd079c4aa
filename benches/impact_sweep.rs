//! Impact-engine throughput and accuracy benchmark (plain Rust, no criterion).
//!
//! A sweep of 10,000 impacts, speeds log-spaced from 0.5 to 100 times the sticking
//! velocity, alpha = 0.3, silica-like 5 um particles (r = 5 um, rho = 2500 kg/m^3,
//! E = 70 GPa, nu = 0.17, gamma = 0.05 J/m^2), Marshall break rule, against a rigid
//! wall and against an identical particle (head-on), on 1 and 2 rayon threads.
//!
//! Reports the median impacts per second over a few repeats, per core, the mean
//! steps per impact and the accuracy: max |e - e_ref| against a run with a 16x
//! smaller step, and for alpha = 0 against the closed form
//! `e = sqrt(1 - (v_c0 / v)^2)`.
//!
//! Run: `cargo bench --bench impact_sweep`

use jkrdem::contact::{BreakRule, Damping, Particle, Partner};
use jkrdem::scene::impact::batch::{grid, sweep};
use jkrdem::scene::impact::sticking::sticking_velocity;
use jkrdem::scene::impact::{Impact, ImpactModel, Integrator};
use std::time::Instant;

const N: usize = 10_000;
const REPEATS: usize = 5;
const ALPHA: f64 = 0.3;

fn model(partner: Partner, alpha: f64) -> ImpactModel {
    let p = Particle::new(5e-6, 2500.0, 7e10, 0.17).expect("particle");
    ImpactModel::new(p, partner, 0.05, Damping::Alpha(alpha), BreakRule::Marshall).expect("model")
}

fn max_de(a: &[Impact], b: &[Impact]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x.e - y.e).abs()).fold(0.0, f64::max)
}

/// Median wall time [s] of `REPEATS` sweeps on a local pool of `threads` threads.
fn time_sweep(m: &ImpactModel, v: &[f64], integ: &Integrator, threads: usize) -> f64 {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("thread pool");
    // warm-up
    pool.install(|| sweep(m, v, integ)).expect("sweep");
    let mut t: Vec<f64> = (0..REPEATS)
        .map(|_| {
            let t0 = Instant::now();
            let out = pool.install(|| sweep(m, v, integ)).expect("sweep");
            let dt = t0.elapsed().as_secs_f64();
            std::hint::black_box(out);
            dt
        })
        .collect();
    t.sort_by(|a, b| a.total_cmp(b));
    t[REPEATS / 2]
}

fn main() {
    let integ = Integrator::default();
    let fine = Integrator { step: integ.step / 16.0, ..integ };
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    println!("# impact_sweep: {N} impacts, v = 0.5..100 v_s (log), alpha = {ALPHA}, marshall rule");
    println!(
        "# integrator step {} (reference step {}), {REPEATS} repeats, median; available_parallelism = {cores}",
        integ.step, fine.step
    );
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!("# load average at start (1, 5, 15 min): {}", load.trim());
    println!();
    println!("| partner | threads | impacts/s | impacts/s/thread | steps/impact | max abs(e - e_ref), alpha=0.3 | max abs(e - e_exact), alpha=0 | same, v >= 1.05 v_c0 |");
    println!("|---|---|---|---|---|---|---|---|");
    for (name, partner) in [("rigid wall", Partner::RigidWall), ("particle", Partner::Particle)] {
        let m = model(partner, ALPHA);
        let vs = sticking_velocity(&m, &integ, 1e-6).expect("sticking velocity");
        let v = grid(0.5 * vs, 100.0 * vs, N, true);
        let out = sweep(&m, &v, &integ).expect("sweep");
        let reference = sweep(&m, &v, &fine).expect("reference sweep");
        let de_ref = max_de(&out, &reference);
        let steps = out.iter().map(|r| r.steps as f64).sum::<f64>() / N as f64;

        // alpha = 0: closed form, same grid relative to v_c0
        let m0 = model(partner, 0.0);
        let vc0 = m0.undamped_sticking_velocity();
        let v0 = grid(0.5 * vc0, 100.0 * vc0, N, true);
        let out0 = sweep(&m0, &v0, &integ).expect("sweep alpha=0");
        let (mut de0, mut de0_far) = (0.0f64, 0.0f64);
        for r in &out0 {
            let ex = if r.v_in > vc0 { (1.0 - (vc0 / r.v_in).powi(2)).sqrt() } else { 0.0 };
            let d = (r.e - ex).abs();
            de0 = de0.max(d);
            if r.v_in >= 1.05 * vc0 {
                de0_far = de0_far.max(d);
            }
        }

        for threads in [1usize, 2] {
            let t = time_sweep(&m, &v, &integ, threads);
            let rate = N as f64 / t;
            println!(
                "| {name} | {threads} | {rate:.3e} | {:.3e} | {steps:.1} | {de_ref:.2e} | {de0:.2e} | {de0_far:.2e} |",
                rate / threads as f64
            );
        }
    }
}
