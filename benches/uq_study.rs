//! Uncertainty-study throughput (plain Rust, no criterion): a study run end to end
//! (plan, runs appended to the store, statistics with 1000 bootstrap resamples, charts)
//! into a fresh folder, on 1 and 2 rayon threads, median of 3.
//!
//! * `studies/uncertainty_af_impact.toml`: 200 LHS samples, impact scene, 4 observables
//!   (sticking velocity by bisection, v_c0, e at 2 and 10 m/s);
//! * `studies/uncertainty_silica_posterior.toml`: fit posterior, Sobol' design, 4096 runs.
//!
//! Run: `cargo bench --bench uq_study`

use jkrdem::io::OutputDir;
use jkrdem::observe::Silent;
use jkrdem::study::file::load;
use jkrdem::study::store;
use jkrdem::study::uq::{plan_of, provenance, write_results, STORE};
use std::path::Path;
use std::time::Instant;

/// Median `(end-to-end, runs only, runs)` [s] over 3 fresh runs.
fn time_study(path: &str, threads: usize) -> (f64, f64, usize) {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
    let study = load(Path::new(path)).expect("study");
    let mut t: Vec<(f64, f64, usize)> = (0..3)
        .map(|k| {
            let dir = std::env::temp_dir().join(format!("jkrdem-uq-bench-{}-{threads}-{k}", std::process::id()));
            let _ = std::fs::remove_dir_all(&dir);
            let t0 = Instant::now();
            let plan = plan_of(&study).expect("plan");
            let out = OutputDir::create(&dir).expect("out");
            let prov = provenance(&study, &plan).expect("provenance");
            let t1 = Instant::now();
            pool.install(|| plan.execute(&out.file(STORE), &prov.csv_comment(), None, &Silent)).expect("runs");
            let runs_s = t1.elapsed().as_secs_f64();
            let n_obs = plan.scene.observable_names().len();
            let rows =
                store::read(&out.file(STORE), &plan.header(), plan.parameter_names().len(), n_obs).expect("read");
            let rows = plan.complete_rows(rows, out.path()).expect("complete");
            pool.install(|| write_results(&plan, &rows, &rows, None, &out, &prov, &jkrdem::observe::Silent))
                .expect("results");
            let s = t0.elapsed().as_secs_f64();
            std::fs::remove_dir_all(&dir).expect("clean");
            (s, runs_s, plan.design.runs() * plan.replicas)
        })
        .collect();
    t.sort_by(|a, b| a.0.total_cmp(&b.0));
    t[1]
}

fn main() {
    println!("study | threads | runs | end-to-end [s] | runs only [s] | runs per minute (runs only)");
    println!("---|---|---|---|---|---");
    for path in ["studies/uncertainty_af_impact.toml", "studies/uncertainty_silica_posterior.toml"] {
        for threads in [1, 2] {
            let (s, r, runs) = time_study(path, threads);
            println!("{path} | {threads} | {runs} | {s:.3} | {r:.3} | {:.0}", runs as f64 / r * 60.0);
        }
    }
}
