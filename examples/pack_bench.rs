//! Packed-bed throughput: `pack_bench STUDY.toml WINDOW` deposits the study once,
//! then times WINDOW more steps of the settled bed on 1 and on 2 rayon threads and
//! prints particle-steps per second (wall clock) for each.
use jkrdem::scene::packing::{deposit, PackingSpec};

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let spec = PackingSpec::from_toml(&std::fs::read_to_string(&a[1]).expect("study")).expect("spec");
    let window: u64 = a[2].parse().expect("window");
    // Optional third argument: the engine's parallel chunk (default 64).
    let chunk: Option<usize> = a.get(3).map(|c| c.parse().expect("chunk"));
    let t0 = std::time::Instant::now();
    let mut dep = deposit(&spec, false).expect("deposit");
    let n = dep.engine.len() as u64;
    if let Some(c) = chunk {
        dep.engine.set_parallel_chunk(c);
    }
    println!(
        "deposition: N {n}, steps {}, settled {}, wall {:.1} s, {:.3e} particle-steps/s",
        dep.engine.steps,
        dep.settled,
        t0.elapsed().as_secs_f64(),
        dep.particle_steps as f64 / dep.wall_time
    );
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
        let eng = &mut dep.engine;
        let t = pool.install(|| {
            let t = std::time::Instant::now();
            for _ in 0..window {
                eng.step().expect("step");
            }
            t.elapsed().as_secs_f64()
        });
        println!(
            "packed window: N {n}, threads {threads}, {window} steps, {t:.2} s, {:.3e} particle-steps/s, {:.3e} per thread",
            (n * window) as f64 / t,
            (n * window) as f64 / t / threads as f64
        );
    }
}
