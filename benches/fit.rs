//! Benchmark of the inversion (issue 3): a fit of the shipped 20-point data set
//! `data/synthetic_silica_on_si.csv`. Wall time and impact evaluations for the
//! master-table build, the least-squares fit (table and direct evaluation) and
//! 10,000 posterior samples. `RAYON_NUM_THREADS=2 cargo bench --bench fit`.
use jkrdem::contact::{BreakRule, Particle, Partner};
use jkrdem::study::fit::master::{MasterTable, TableSettings};
use jkrdem::study::fit::report::{fit_data, master_table, FitRun};
use jkrdem::study::fit::{FitData, KnownProperties};
use std::path::Path;
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/synthetic_silica_on_si.csv");
    let data = FitData::read(&path).expect("data");
    let known = KnownProperties::new(
        Particle::new(2.5e-6, 2500.0, 7e10, 0.17).unwrap(),
        Partner::wall(1.82e11, 0.3).unwrap(),
        BreakRule::Marshall,
    );
    println!("threads: {}", rayon::current_num_threads());
    println!("{:<44} {:>10} {:>14} {:>12}", "task", "wall [s]", "impacts", "curves");
    let reps = 5;
    let mut tb = Vec::new();
    let mut tab = None;
    for _ in 0..reps {
        let t = Instant::now();
        tab = Some(MasterTable::build(BreakRule::Marshall, TableSettings::default()).unwrap());
        tb.push(t.elapsed().as_secs_f64());
    }
    let tab = tab.unwrap();
    println!(
        "{:<44} {:>10.4} {:>14} {:>12}",
        "master table build + error check (once)",
        median(tb),
        tab.build_impacts + tab.check_impacts,
        "-"
    );
    let _ = master_table(BreakRule::Marshall, 1.5).unwrap(); // warm the shared cache
    for (label, evaluator, mcmc) in [
        ("least squares, table (staged + 8 starts)", "table", false),
        ("least squares, direct engine", "direct", false),
        ("lsq + 10,000 posterior samples, table", "table", true),
    ] {
        let mut run = FitRun { evaluator: evaluator.into(), ..FitRun::default() };
        run.methods.mcmc = mcmc;
        let mut times = Vec::new();
        let mut last = None;
        let n = if evaluator == "direct" { 3 } else { reps };
        for _ in 0..n {
            let t = Instant::now();
            let o = fit_data(&data, &known, &run).unwrap();
            times.push(t.elapsed().as_secs_f64());
            last = Some(o);
        }
        let o = last.unwrap();
        let ev = &o.report.evaluator;
        let curves = ev.curve_evaluations + o.report.posterior.as_ref().map_or(0, |p| p.chain.evaluations);
        println!("{:<44} {:>10.4} {:>14} {:>12}", label, median(times), ev.fit_impacts, curves);
    }
}
