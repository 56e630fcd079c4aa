//! Re-emulate a finished emulated study's store with the current emulator, without
//! running anything: the samples left out for an unsettled replica, the summary statistics of every observable (as `summary.json`
//! has them), Bartlett's test, the noise model, and for the first two observables the
//! plug-in parameter sd, seed sd and share with the pooled nugget and with the fitted
//! noise model forced (test level 0.999), the seed variance averaged over the design and
//! over the pool.
//!
//! With a third argument, the store of a direct Monte Carlo of the same study on the
//! first draws of the same pool, it checks the emulator out of sample: at each direct
//! sample, the standardised residual of the replica mean against the emulator's
//! prediction; the spread of the emulated means at the direct draws against the spread
//! of the direct means and over the whole pool; and, over the pool cut into disjoint sets
//! of as many draws as the direct study has, how often such a set spreads as wide as the
//! direct draws and how often its percentile-bootstrap interval of the sd (the direct
//! study's `sd_ci95`) holds the pool's value.
//!
//! `cargo run --release --example reemulate -- STUDY.toml STORE.csv [DIRECT.csv]`, for
//! example `studies/uncertainty_silica_packing_wide.toml
//! docs/figures/uncertainty_silica_packing_wide/samples.csv
//! docs/figures/uncertainty_silica_packing_wide/direct_samples.csv` (docs/performance.md,
//! "The emulator on packings").

use jkrdem::numerics::emulator::{Emulator, EmulatorOptions};
use jkrdem::study::uq;
use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let a: Vec<String> = std::env::args().collect();
    if a.len() != 3 && a.len() != 4 {
        return Err("usage: reemulate STUDY.toml STORE.csv [DIRECT.csv]".into());
    }
    let study = jkrdem::study::file::load(Path::new(&a[1]))?;
    let plan = uq::plan_of(&study)?;
    let set = plan.emulator.clone().ok_or("the study has no [emulator]")?;
    let n_obs = plan.scene.observable_names().len();
    let store = Path::new(&a[2]);
    let mut rows = plan
        .check_rows(jkrdem::study::store::read(store, &plan.header(), plan.parameter_names().len(), n_obs)?, store)?;
    rows.sort_by_key(|r| (r.sample, r.replica));
    let pool = uq::emulated::pool(&plan);
    // The samples the study's emulators train on (emulator.unsettled).
    let (train, dropped) = uq::emulated::training_rows(&plan, &set, &rows);
    println!("{} runs; samples left out for an unsettled replica: {dropped:?}", rows.len());
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    for (o, name) in plan.scene.observable_names().iter().enumerate().take(2) {
        let (x, y, nv) = uq::emulated::training(&train, plan.replicas, o);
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
    if let Some(direct) = a.get(3) {
        against_direct(&plan, &train, &pool, Path::new(direct))?;
    }
    Ok(())
}

/// The out-of-sample check against a direct Monte Carlo's store (see the module docs),
/// of emulators trained on `rows`.
fn against_direct(
    plan: &uq::run::Plan,
    rows: &[jkrdem::study::store::Row],
    pool: &[Vec<f64>],
    path: &Path,
) -> Result<(), Box<dyn std::error::Error>> {
    use jkrdem::numerics::stats::{bootstrap_ci, mean, sd, Moment};
    let names = plan.scene.observable_names();
    let mut direct = jkrdem::study::store::read(path, &plan.header(), plan.parameter_names().len(), names.len())?;
    direct.sort_by_key(|r| (r.sample, r.replica));
    let r = plan.replicas;
    if direct.is_empty() || direct.len() % r != 0 {
        return Err(format!("{}: {} rows, not whole samples of {r} replicas", path.display(), direct.len()).into());
    }
    for row in &direct {
        if pool.get(row.sample) != Some(&row.params) {
            return Err(format!(
                "{}: sample {} is not draw {} of this study's pool",
                path.display(),
                row.sample,
                row.sample
            )
            .into());
        }
    }
    let k = direct.len() / r;
    let at: Vec<Vec<f64>> = direct.chunks(r).map(|g| g[0].params.clone()).collect();
    for (o, name) in names.iter().enumerate().take(2) {
        let (x, y, nv) = uq::emulated::training(rows, r, o);
        let em = Emulator::fit(&x, &y, &nv, &EmulatorOptions { replicas: r, ..Default::default() })?;
        let (m, v) = em.predict(&at);
        let (_, yd, nvd) = uq::emulated::training(&direct, r, o);
        // The noise of a replica mean, pooled over the direct samples.
        let noise = mean(&nvd);
        let z: Vec<f64> = yd.iter().zip(&m).zip(&v).map(|((y, m), v)| (y - m) / (v + noise).sqrt()).collect();
        let inside = z.iter().filter(|z| z.abs() <= 1.96).count();
        let rmse = (yd.iter().zip(&m).map(|(y, m)| (y - m).powi(2)).sum::<f64>() / k as f64).sqrt();
        let in_design = direct.chunks(r).filter(|g| rows.iter().any(|t| t.sample == g[0].sample)).count();
        let worst = (0..k).max_by(|&i, &j| z[i].abs().total_cmp(&z[j].abs())).unwrap_or(0);
        println!(
            "{name} against the direct store ({k} samples of {r}, {in_design} of them also design points): {inside} of {k} standardised residuals within 1.96 (mean {:.2}, sd {:.2}), rmse {rmse:.4} against a replica mean's seed sd {:.4}",
            mean(&z),
            sd(&z),
            noise.sqrt()
        );
        println!(
            "  largest: sample {} at {:?}, direct {:.4}, emulated {:.4} (sd {:.4}), z {:.2}",
            direct[worst * r].sample,
            at[worst],
            yd[worst],
            m[worst],
            v[worst].sqrt(),
            z[worst]
        );
        let pool_m = em.predict(pool).0;
        let (sd_at, sd_pool) = (sd(&m), sd(&pool_m));
        println!(
            "  sd of the replica means: direct {:.4}, emulated at the direct draws {sd_at:.4}, emulated over the pool {sd_pool:.4}",
            sd(&yd)
        );
        let sets: Vec<&[f64]> = pool_m.chunks_exact(k).collect();
        let wider = sets.iter().filter(|s| sd(s) >= sd_at).count();
        let covered = sets
            .iter()
            .enumerate()
            .filter(|(i, s)| {
                let groups: Vec<Vec<f64>> = s.iter().map(|&v| vec![v]).collect();
                let ci = bootstrap_ci(&groups, Moment::Sd, 2000, 0.95, *i as u64);
                ci[0] <= sd_pool && sd_pool <= ci[1]
            })
            .count();
        println!(
            "  over {} disjoint sets of {k} pool draws: {wider} spread at least as wide as the direct draws; {covered} percentile-bootstrap 95 % intervals of the sd hold the pool's {sd_pool:.4}",
            sets.len()
        );
    }
    Ok(())
}
