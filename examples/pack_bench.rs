//! Packed-bed throughput: `pack_bench STUDY.toml WINDOW [PARTS]` deposits the study
//! once, then times WINDOW more steps of the bed with rayon (`Engine::step`) and with a
//! spinning team (`Engine::advance`, as a deposition runs) of each thread count, and
//! prints particle-steps per second (wall clock) for each. Environment:
//! `PACK_BENCH_THREADS` (default "1 2"), `PACK_BENCH_RAYON=0` (team only),
//! `PACK_BENCH_ADVANCE` (steps per `advance`, default 20).
use jkrdem::observe::Silent;
use jkrdem::scene::packing::deposit;
use jkrdem::study::packing::PackingStudy;

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let spec = PackingStudy::from_toml(&std::fs::read_to_string(&a[1]).expect("study"), &a[1]).expect("spec");
    let window: u64 = a[2].parse().expect("window");
    // Optional third argument: the engine's partition count (default 2).
    let parts: Option<usize> = a.get(3).map(|c| c.parse().expect("partitions"));
    let t0 = std::time::Instant::now();
    let mut dep = deposit(&spec, &Silent).expect("deposit");
    let n = dep.engine.len() as u64;
    if let Some(c) = parts {
        dep.engine.set_partitions(c);
    }
    println!(
        "deposition: N {n}, steps {}, settled {}, wall {:.1} s, {:.3e} particle-steps/s",
        dep.engine.steps(),
        dep.settled,
        t0.elapsed().as_secs_f64(),
        dep.particle_steps as f64 / dep.wall_time
    );
    let (pp, pw) = dep.engine.contact_count();
    println!("contacts: {pp} particle-particle, {pw} wall, {} pair-list entries", dep.engine.pair_list_len());
    // PACK_BENCH_THREADS="1 2" (default): the thread counts to time.
    let counts: Vec<usize> = std::env::var("PACK_BENCH_THREADS")
        .unwrap_or_else(|_| "1 2".into())
        .split_whitespace()
        .map(|t| t.parse().expect("thread count"))
        .collect();
    // PACK_BENCH_RAYON=0: time the team only.
    let rayon_too = std::env::var("PACK_BENCH_RAYON").map(|v| v != "0").unwrap_or(true);
    for threads in counts.iter().copied().filter(|_| rayon_too) {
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
    // The same window with a spinning team of each size (Engine::advance, as `deposit`).
    for threads in counts {
        let eng = &mut dep.engine;
        let cpu0 = thread_cpu();
        let t = jkrdem::dem::Team::scope(threads, |team| {
            let t = std::time::Instant::now();
            // As a deposition advances: up to PACK_BENCH_ADVANCE (default 20) steps at a
            // time (Engine::advance).
            let batch: u64 = std::env::var("PACK_BENCH_ADVANCE").map(|v| v.parse().expect("steps")).unwrap_or(20);
            let mut left = window;
            while left > 0 {
                let k = left.min(batch);
                eng.advance(k, Some(team)).expect("step");
                left -= k;
            }
            t.elapsed().as_secs_f64()
        });
        // The leader's own CPU time (Linux): a rate that a loaded machine's time slices
        // taken by other processes do not lower (with 1 thread the leader does all).
        let cpu = match (cpu0, thread_cpu()) {
            (Some(a), Some(b)) => {
                format!(", leader cpu {:.2} s, {:.3e} particle-steps per cpu-s", b - a, (n * window) as f64 / (b - a))
            }
            _ => String::new(),
        };
        println!(
            "packed window (team): N {n}, threads {threads}, {window} steps, {t:.2} s, {:.3e} particle-steps/s, {:.3e} per thread{cpu}",
            (n * window) as f64 / t,
            (n * window) as f64 / t / threads as f64
        );
    }
}

/// CPU time of the calling thread \[s\] (`/proc/thread-self/schedstat`), if readable.
fn thread_cpu() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    Some(s.split_whitespace().next()?.parse::<f64>().ok()? * 1e-9)
}
