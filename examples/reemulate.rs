//! Re-emulate a finished emulated study's store with the current emulator, without
//! running anything: the summary statistics of every observable (as `summary.json`
//! has them), Bartlett's test, the noise model, and for the first two observables the
//! plug-in parameter sd, seed sd and share with the pooled nugget and with the fitted
//! noise model forced (test level 0.999), the seed variance averaged over the design and
//! over the pool.
//!
//! `cargo run --release --example reemulate -- STUDY.toml STORE.csv`, for example
//! `studies/uncertainty_silica_packing_wide.toml docs/figures/uncertainty_silica_packing_wide/samples.csv`
//! (docs/performance.md, "The emulator on packings").

use jkrdem::study::uq;
use jkrdem::study::uq::emulator::{Emulator, EmulatorOptions};
use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let a: Vec<String> = std::env::args().collect();
    if a.len() != 3 {
        return Err("usage: reemulate STUDY.toml STORE.csv".into());
    }
    let study = jkrdem::study::file::load(Path::new(&a[1]))?;
    let plan = uq::plan_of(&study)?;
    let set = plan.emulator.clone().ok_or("the study has no [emulator]")?;
    let n_obs = plan.scene.observable_names().len();
    let store = Path::new(&a[2]);
    let mut rows =
        plan.check_rows(uq::store::read(store, &plan.header(), plan.parameter_names().len(), n_obs)?, store)?;
    rows.sort_by_key(|r| (r.sample, r.replica));
    let pool = uq::emulated::pool(&plan);
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    for (o, name) in plan.scene.observable_names().iter().enumerate().take(2) {
        let (x, y, nv) = uq::emulated::training(&rows, plan.replicas, o);
        for alpha in [0.01, 0.999] {
            let opts = EmulatorOptions { replicas: plan.replicas, hetero_alpha: alpha, ..Default::default() };
            let em = Emulator::fit(&x, &y, &nv, &opts)?;
            let m = em.predict(&pool).0;
            let mu = mean(&m);
            let sp2 = m.iter().map(|v| (v - mu).powi(2)).sum::<f64>() / (m.len() - 1) as f64;
            let w2 = em.seed_variance(&pool).map_or(mean(&nv) * plan.replicas as f64, |v| mean(&v));
            let w2_design = em.seed_variance(&x).map_or(f64::NAN, |v| mean(&v));
            println!(
                "{name}, test level {alpha}: noise model {} (nuggets {:.2e}..{:.2e}), plug-in mean {mu:.4}, parameter sd {:.4}, seed sd {:.4} over the pool ({:.4} over the design, {:.4} pooled), share {:.3}, LOO Q^2 {:.3}",
                em.noise_model().kind,
                em.noise_model().range[0],
                em.noise_model().range[1],
                sp2.sqrt(),
                w2.sqrt(),
                w2_design.sqrt(),
                (mean(&nv) * plan.replicas as f64).sqrt(),
                sp2 / (sp2 + w2),
                em.loo().q2
            );
        }
    }
    let res = uq::emulated::summary::emulate(&plan, &set, &rows, &pool, &jkrdem::observe::Silent)?;
    for (name, f) in &res.observables {
        match f {
            Ok((em, s)) => {
                println!("{name}: {}", serde_json::to_string(s)?);
                println!("  bartlett {:?}", em.heteroscedasticity());
            }
            Err(e) => println!("{name}: {e}"),
        }
    }
    Ok(())
}
