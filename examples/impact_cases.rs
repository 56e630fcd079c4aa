//! Run our impact engine on a list of head-on equal-sphere impacts (the LAMMPS
//! side-by-side of `benches/impact_vs_lammps.sh`).
//!
//! Usage: `impact_cases R RHO E NU GAMMA < speeds.txt > ours.csv`
//! (one relative incident speed [m/s] per line; undamped, `lammps` break rule,
//! particle partner, default integrator). Prints CSV `v_in,e,e_exact,stuck,steps,
//! contact_time` on stdout, and on stderr `vc0=<m/s>` and `time_per_impact_s=<s>`
//! (median over repeats of the whole list on one rayon thread).
//!
//! `impact_cases R RHO E NU GAMMA --vc0` prints only the undamped sticking velocity.

use jkrdem::contact::{BreakRule, Damping, Particle, Partner};
use jkrdem::scene::impact::batch::sweep;
use jkrdem::scene::impact::{ImpactModel, Integrator};
use std::io::BufRead;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 5 {
        eprintln!("usage: impact_cases R RHO E NU GAMMA [--vc0] < speeds.txt");
        std::process::exit(2);
    }
    let num = |i: usize| -> f64 {
        args[i].parse().unwrap_or_else(|_| panic!("argument {} is not a number: {}", i + 1, args[i]))
    };
    let p = Particle::new(num(0), num(1), num(2), num(3)).expect("particle");
    let m = ImpactModel::new(p, Partner::Particle, num(4), Damping::Alpha(0.0), BreakRule::Lammps).expect("model");
    let vc0 = m.undamped_sticking_velocity();
    if args.iter().any(|a| a == "--vc0") {
        println!("{vc0:.17e}");
        return;
    }
    let v: Vec<f64> = std::io::stdin()
        .lock()
        .lines()
        .map(|l| l.expect("stdin"))
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.trim().parse().expect("speed"))
        .collect();
    let integ = Integrator::default();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("pool");
    let out = pool.install(|| sweep(&m, &v, &integ)).expect("sweep");
    // timing: repeat the whole list until >= 0.2 s per sample, 5 samples, median
    let reps = (2000 / v.len().max(1)).max(1) * 10;
    let mut samples: Vec<f64> = (0..5)
        .map(|_| {
            let t0 = Instant::now();
            for _ in 0..reps {
                std::hint::black_box(pool.install(|| sweep(&m, &v, &integ)).expect("sweep"));
            }
            t0.elapsed().as_secs_f64() / (reps * v.len()) as f64
        })
        .collect();
    samples.sort_by(|a, b| a.total_cmp(b));
    println!("v_in,e,e_exact,stuck,steps,contact_time");
    for r in &out {
        let ex = if r.v_in > vc0 { (1.0 - (vc0 / r.v_in).powi(2)).sqrt() } else { 0.0 };
        println!("{:.17e},{:.17e},{:.17e},{},{},{:.6e}", r.v_in, r.e, ex, r.stuck as u8, r.steps, r.contact_time);
    }
    eprintln!("vc0={vc0:.17e}");
    eprintln!("time_per_impact_s={:.6e}", samples[2]);
}
