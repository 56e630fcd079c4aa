use super::*;
use crate::numerics::design::{Design, DesignKind};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;
use std::f64::consts::PI;

/// `n` Latin-hypercube points of the box `[lo_j, hi_j]` (log-uniform where `log[j]`).
fn lhs(n: usize, seed: u64, lo: &[f64], hi: &[f64], log: &[bool]) -> Vec<Vec<f64>> {
    let d = Design::new(DesignKind::Lhs, n, seed, lo.len()).unwrap();
    (0..n).map(|i| box_point(&d.point(i), lo, hi, log)).collect()
}

fn box_point(u: &[f64], lo: &[f64], hi: &[f64], log: &[bool]) -> Vec<f64> {
    (0..u.len())
        .map(|j| if log[j] { (lo[j].ln() + u[j] * (hi[j] / lo[j]).ln()).exp() } else { lo[j] + u[j] * (hi[j] - lo[j]) })
        .collect()
}

/// A damping-like factor on [0.1, 0.4] and a surface-energy-like one on [1e-4, 1e-1].
fn smooth2(x: &[f64]) -> f64 {
    (10.0 * x[0]).sin() + 0.5 * (x[1].log10() + 2.5).powi(2)
}

const LO2: [f64; 2] = [0.1, 1e-4];
const HI2: [f64; 2] = [0.4, 1e-1];

#[test]
fn recovers_a_smooth_2d_function_through_seed_noise() {
    let t0 = std::time::Instant::now();
    let mut rng = StdRng::seed_from_u64(1);
    let sd = 0.1;
    let x = lhs(60, 2, &LO2, &HI2, &[false, true]);
    let y: Vec<f64> = x.iter().map(|r| smooth2(r) + sd * rng.sample::<f64, _>(StandardNormal)).collect();
    let em = Emulator::fit(&x, &y, &vec![sd * sd; 60], &EmulatorOptions::default()).unwrap();
    assert_eq!(em.log_scaled(), &[false, true]);
    assert!((em.nugget() - sd * sd).abs() < 1e-12);
    // Held-out points: the latent function, and fresh noisy replica means.
    let xt = lhs(400, 3, &LO2, &HI2, &[false, true]);
    let (m, v) = em.predict(&xt);
    let f: Vec<f64> = xt.iter().map(|r| smooth2(r)).collect();
    let z: Vec<f64> = (0..400).map(|i| (f[i] - m[i]) / v[i].sqrt()).collect();
    let zmax = z.iter().fold(0f64, |a, b| a.max(b.abs()));
    let (imax, max_err) = (0..400).map(|i| (i, (f[i] - m[i]).abs())).max_by(|a, b| a.1.total_cmp(&b.1)).unwrap();
    let rms = ((0..400).map(|i| (f[i] - m[i]).powi(2)).sum::<f64>() / 400.0).sqrt();
    let latent = z.iter().filter(|z| z.abs() < 1.96).count() as f64 / 400.0;
    let noisy = (0..400)
        .filter(|&i| {
            let yn = f[i] + sd * rng.sample::<f64, _>(StandardNormal);
            (yn - m[i]).abs() < 1.96 * (v[i] + em.nugget()).sqrt()
        })
        .count() as f64
        / 400.0;
    let loo = em.loo();
    eprintln!(
        "smooth2: rms err {rms:.4}, max err {max_err:.4} at {:?} (sd {:.4}), max |z| {zmax:.2}, latent coverage {latent:.3}, \
         noisy coverage {noisy:.3}, LOO rmse {:.4} q2 {:.4} cov {:.3}, l {:?}, {:.3} s",
        xt[imax],
        v[imax].sqrt(),
        loo.rmse,
        loo.q2,
        loo.coverage95,
        em.length_scales(),
        t0.elapsed().as_secs_f64()
    );
    let rms_sd = (v.iter().sum::<f64>() / 400.0).sqrt();
    eprintln!("smooth2: rms predictive sd {rms_sd:.4}");
    // Pooling 60 noisy means, the emulator beats a single replica mean (sd 0.1), and its
    // errors are the size it claims...
    assert!(rms < sd && (0.5..2.0).contains(&(rms / rms_sd)), "rms error {rms}, rms sd {rms_sd}");
    // ...and its errors stay within a few predictive sd.
    assert!(zmax < 4.5, "max |z| {zmax}");
    assert!(latent > 0.85, "latent coverage {latent}");
    // 400 fresh draws: binomial sd of the coverage 0.011.
    assert!((0.91..=0.99).contains(&noisy), "noisy coverage {noisy}");
    assert!((0.88..=1.0).contains(&loo.coverage95) && loo.q2 > 0.9, "{loo:?}");
}

#[test]
fn recovers_a_1d_function_nearly_exactly_without_noise() {
    let x: Vec<Vec<f64>> = (0..20).map(|i| vec![i as f64 / 19.0 * 3.0]).collect();
    let y: Vec<f64> = x.iter().map(|r| r[0].sin() * r[0]).collect();
    for kernel in [KernelKind::SquaredExp, KernelKind::Matern52] {
        let em = Emulator::fit(&x, &y, &[0.0; 20], &EmulatorOptions { kernel, ..Default::default() }).unwrap();
        let xt: Vec<Vec<f64>> = (0..97).map(|i| vec![0.01 + i as f64 * 0.03]).collect();
        let (m, v) = em.predict(&xt);
        let err = xt.iter().zip(&m).fold(0f64, |a, (r, m)| a.max((r[0].sin() * r[0] - m).abs()));
        let zmax = (0..97).fold(0f64, |a, i| a.max((xt[i][0].sin() * xt[i][0] - m[i]).abs() / v[i].sqrt()));
        eprintln!("1d {kernel:?}: max err {err:.2e}, max |z| {zmax:.2}");
        assert!(err < 1e-3 && zmax < 4.0, "{kernel:?}: {err} {zmax}");
    }
}

#[test]
fn variance_is_the_nugget_at_data_and_the_prior_far_away() {
    let x: Vec<Vec<f64>> = (0..15).map(|i| vec![i as f64 / 14.0]).collect();
    let mut rng = StdRng::seed_from_u64(5);
    let y: Vec<f64> = x.iter().map(|r| (6.0 * r[0]).cos() + 0.1 * rng.sample::<f64, _>(StandardNormal)).collect();
    let em = Emulator::fit(&x, &y, &[0.01; 15], &EmulatorOptions::default()).unwrap();
    let (_, v) = em.predict(&x);
    assert!(v.iter().all(|&v| v > 0.0 && v <= em.nugget()), "{v:?} vs nugget {}", em.nugget());
    let (m, v) = em.predict(&[vec![100.0], vec![-50.0]]);
    let ybar = y.iter().sum::<f64>() / 15.0;
    for i in 0..2 {
        assert!((v[i] / em.prior_variance() - 1.0).abs() < 1e-9, "{} vs {}", v[i], em.prior_variance());
        assert!((m[i] - ybar).abs() < 1e-9);
    }
}

#[test]
fn loo_formulas_match_a_refit_without_each_point() {
    // Heteroscedastic: half the points 16 times noisier, so the nuggets come from the
    // fitted noise model and differ point by point; the posterior refactorised without
    // point i must give the closed-form LOO of the fit's factorisation.
    let mut rng = StdRng::seed_from_u64(8);
    let x = lhs(25, 4, &LO2, &HI2, &[false, true]);
    let nv: Vec<f64> = (0..25).map(|i| if x[i][0] > 0.5 * (LO2[0] + HI2[0]) { 0.04 } else { 0.0025 }).collect();
    let y: Vec<f64> =
        x.iter().zip(&nv).map(|(r, v)| smooth2(r) + v.sqrt() * rng.sample::<f64, _>(StandardNormal)).collect();
    let em = Emulator::fit(&x, &y, &nv, &EmulatorOptions { replicas: 4, ..Default::default() }).unwrap();
    assert_eq!(em.noise_model().kind, "fitted");
    let g = &em.nugget;
    assert!(g.iter().copied().fold(0.0, f64::max) > 3.0 * g.iter().copied().fold(f64::INFINITY, f64::min), "{g:?}");
    let loo = em.loo();
    let em_ys: Vec<f64> = y.iter().map(|v| (v - em.y_mean) / em.y_sd).collect();
    for i in [0, 7, 24] {
        let keep = |k: &usize| *k != i;
        let xs: Vec<Vec<f64>> =
            em.post.inputs().iter().enumerate().filter(|(k, _)| keep(k)).map(|(_, r)| r.clone()).collect();
        let ys: Vec<f64> = em_ys.iter().enumerate().filter(|(k, _)| keep(k)).map(|(_, v)| *v).collect();
        let gs: Vec<f64> = g.iter().enumerate().filter(|(k, _)| keep(k)).map(|(_, v)| *v).collect();
        let post = build_gp(em.kernel, em.s2, &gs, &xs, &ys).unwrap();
        let (m, v) = post.mean_var(&[em.post.inputs()[i].clone()]);
        let r = (em_ys[i] - m[0]) * em.y_sd;
        let z = (em_ys[i] - m[0]) / (v[0] + g[i]).sqrt();
        assert!((r - loo.residuals[i]).abs() < 1e-8 * em.y_sd, "{r} vs {}", loo.residuals[i]);
        assert!((z - loo.standardised[i]).abs() < 1e-7, "{z} vs {}", loo.standardised[i]);
    }
}

#[test]
fn likelihood_gradient_matches_finite_differences() {
    let x = lhs(20, 6, &[0.0; 3], &[1.0; 3], &[false; 3]);
    let y: Vec<f64> = x.iter().map(|r| (3.0 * r[0]).sin() + r[1] * r[2]).collect();
    for kind in [KernelKind::SquaredExp, KernelKind::Matern52] {
        let g = [0.01; 20];
        let p = hyper::Problem::new(&x, &y, &g, kind);
        let theta = vec![-0.7, 0.2, 0.5, 0.3];
        let (_, g) = p.evaluate(&theta).unwrap();
        for k in 0..4 {
            let h = 1e-5;
            let (mut a, mut b) = (theta.clone(), theta.clone());
            a[k] += h;
            b[k] -= h;
            let fd = (p.evaluate(&a).unwrap().0 - p.evaluate(&b).unwrap().0) / (2.0 * h);
            assert!((fd - g[k]).abs() < 1e-5 * (1.0 + fd.abs()), "{kind:?} {k}: {fd} vs {}", g[k]);
        }
    }
}

#[test]
fn select_fills_the_gap_first_then_spreads() {
    let x: Vec<Vec<f64>> =
        (0..=20).map(|i| i as f64 / 20.0).filter(|v| !(0.36..0.74).contains(v)).map(|v| vec![v]).collect();
    let y: Vec<f64> = x.iter().map(|r| (4.0 * r[0]).sin()).collect();
    let em = Emulator::fit(&x, &y, &vec![1e-4; x.len()], &EmulatorOptions::default()).unwrap();
    let cand: Vec<Vec<f64>> = (0..=100).map(|i| vec![i as f64 / 100.0]).collect();
    let first = em.select(&cand, 1);
    assert_eq!(first.len(), 1);
    assert!((cand[first[0]][0] - 0.55).abs() <= 0.03, "first pick {}", cand[first[0]][0]);
    let picks = em.select(&cand, 6);
    assert_eq!(picks[0], first[0]);
    let mut at: Vec<f64> = picks.iter().map(|&i| cand[i][0]).collect();
    eprintln!("select: {at:?}");
    at.sort_by(f64::total_cmp);
    assert!(at.windows(2).all(|w| w[1] - w[0] > 0.04), "picks not spread: {at:?}");
    // More picks than candidates: each once.
    let all = em.select(&cand[..5], 9);
    let mut s = all.clone();
    s.sort();
    assert_eq!(s, vec![0, 1, 2, 3, 4]);
    assert!(em.select(&[], 3).is_empty() && em.select(&[vec![0.1, 0.2]], 1).is_empty());
}

#[test]
fn outside_flags_points_beyond_the_training_box() {
    let x = lhs(20, 9, &LO2, &HI2, &[false, true]);
    let y: Vec<f64> = x.iter().map(|r| smooth2(r)).collect();
    let em = Emulator::fit(&x, &y, &[1e-4; 20], &EmulatorOptions::default()).unwrap();
    let (lo0, hi1) = (x.iter().map(|r| r[0]).fold(f64::INFINITY, f64::min), x.iter().map(|r| r[1]).fold(0.0, f64::max));
    assert!(!em.outside(&x[3]) && !em.outside(&[0.25, 1e-2]) && !em.outside(&[lo0, hi1]));
    assert!(em.outside(&[lo0 - 1e-3, 1e-2]) && em.outside(&[0.25, hi1 * 1.001]) && em.outside(&[0.25]));
    assert_eq!(em.count_outside(&[vec![0.25, 1e-2], vec![0.5, 1e-2], vec![0.2, 1.0]]), 2);
}

fn ishigami(x: &[f64]) -> f64 {
    x[0].sin() + 7.0 * x[1].sin().powi(2) + 0.1 * x[2].powi(4) * x[0].sin()
}

#[test]
fn sobol_indices_of_the_ishigami_function() {
    let t0 = std::time::Instant::now();
    let (lo, hi) = ([-PI; 3], [PI; 3]);
    let x = lhs(250, 11, &lo, &hi, &[false; 3]);
    let y: Vec<f64> = x.iter().map(|r| ishigami(r)).collect();
    let em = Emulator::fit(&x, &y, &[0.0; 250], &EmulatorOptions::default()).unwrap();
    let t_fit = t0.elapsed().as_secs_f64();
    let s = sobol_from_emulator(&em, |u| box_point(u, &lo, &hi, &[false; 3]), 3, 4096, 3, 100).unwrap();
    let t_all = t0.elapsed().as_secs_f64();
    // The same estimator on the function itself: the Monte Carlo error alone.
    let d = Design::new(DesignKind::Sobol, 4096, 3, 3).unwrap();
    let f: Vec<f64> = (0..d.runs()).map(|r| ishigami(&box_point(&d.point(r), &lo, &hi, &[false; 3]))).collect();
    let (fa, fb) =
        ((0..4096).map(|j| f[j * 5]).collect::<Vec<_>>(), (0..4096).map(|j| f[j * 5 + 1]).collect::<Vec<_>>());
    let fab: Vec<Vec<f64>> = (0..3).map(|i| (0..4096).map(|j| f[j * 5 + 2 + i]).collect()).collect();
    let direct = crate::numerics::sobol::sobol_indices(&fa, &fb, &fab, 1, 3);
    let (s1, st) = ([0.3139, 0.4424, 0.0], [0.5576, 0.4424, 0.2437]);
    eprintln!(
        "ishigami: LOO q2 {:.4} rmse {:.4} cov {:.3}; l {:?}; fit {t_fit:.2} s, all {t_all:.2} s",
        em.loo().q2,
        em.loo().rmse,
        em.loo().coverage95,
        em.length_scales()
    );
    for i in 0..3 {
        eprintln!(
            "  x{}: S1 {:.4} (direct {:.4}, exact {}) ST {:.4} (direct {:.4}, exact {}) ci {:?} {:?}",
            i + 1,
            s[i].first,
            direct[i].first,
            s1[i],
            s[i].total,
            direct[i].total,
            st[i],
            s[i].first_ci95,
            s[i].total_ci95
        );
    }
    for i in 0..3 {
        assert!((s[i].first - s1[i]).abs() < 0.05, "S1 of x{}: {} vs {}", i + 1, s[i].first, s1[i]);
        assert!((s[i].total - st[i]).abs() < 0.05, "ST of x{}: {} vs {}", i + 1, s[i].total, st[i]);
    }
}

/// `k` within variances of `replicas` normal draws each, sd `sd(i)`.
fn within(rng: &mut StdRng, k: usize, replicas: usize, sd: impl Fn(usize) -> f64) -> Vec<f64> {
    (0..k)
        .map(|i| {
            let v: Vec<f64> = (0..replicas).map(|_| sd(i) * rng.sample::<f64, _>(StandardNormal)).collect();
            let m = v.iter().sum::<f64>() / replicas as f64;
            v.iter().map(|a| (a - m).powi(2)).sum::<f64>() / (replicas - 1) as f64
        })
        .collect()
}

#[test]
fn bartlett_flags_tenfold_variances_and_not_equal_ones() {
    let mut rng = StdRng::seed_from_u64(13);
    let trials = 400;
    let (mut false_alarms, mut hits) = (0, 0);
    for _ in 0..trials {
        let eq = within(&mut rng, 30, 4, |_| 1.0);
        false_alarms += bartlett(&eq, 4, 0.01).unwrap().heteroscedastic as usize;
        let het = within(&mut rng, 30, 4, |i| if i % 2 == 0 { 1.0 } else { 10f64.sqrt() });
        hits += bartlett(&het, 4, 0.01).unwrap().heteroscedastic as usize;
    }
    eprintln!("bartlett: false alarms {false_alarms}/{trials} at level 0.01, detections {hits}/{trials} (10x)");
    // Level 0.01: 4 expected of 400; 12 or more has probability about 1e-3.
    assert!(false_alarms < 12, "{false_alarms}");
    assert!(hits as f64 > 0.95 * trials as f64, "{hits}");
    // Exactly equal variances: T = 0; the scale does not matter.
    let h = bartlett(&[2.0; 30], 4, 0.01).unwrap();
    assert!(!h.heteroscedastic && h.statistic.abs() < 1e-9 && (h.p_value - 1.0).abs() < 1e-9);
    let a = bartlett(&[1.0, 3.0, 0.5], 5, 0.01).unwrap();
    let b = bartlett(&[0.1, 0.3, 0.05], 5, 0.01).unwrap();
    assert!((a.statistic - b.statistic).abs() < 1e-9 && a.dof == 2);
    assert!(bartlett(&[1.0, 0.0], 3, 0.01).unwrap().heteroscedastic);
    assert!(bartlett(&[1.0, 2.0], 1, 0.01).is_none() && bartlett(&[1.0, f64::NAN], 3, 0.01).is_none());
}

#[test]
fn the_fit_reports_heteroscedastic_noise() {
    let mut rng = StdRng::seed_from_u64(17);
    let x: Vec<Vec<f64>> = (0..30).map(|i| vec![i as f64 / 29.0]).collect();
    let y: Vec<f64> = x.iter().map(|r| r[0] * r[0]).collect();
    let opts = EmulatorOptions { replicas: 4, ..Default::default() };
    let eq: Vec<f64> = within(&mut rng, 30, 4, |_| 0.1).iter().map(|v| v / 4.0).collect();
    let het: Vec<f64> =
        within(&mut rng, 30, 4, |i| if i < 15 { 0.1 } else { 0.1 * 10f64.sqrt() }).iter().map(|v| v / 4.0).collect();
    let h_eq = *Emulator::fit(&x, &y, &eq, &opts).unwrap().heteroscedasticity().unwrap();
    let h_het = *Emulator::fit(&x, &y, &het, &opts).unwrap().heteroscedasticity().unwrap();
    eprintln!("fit: equal p {:.3}, 10x p {:.2e}", h_eq.p_value, h_het.p_value);
    assert!(!h_eq.heteroscedastic && h_het.heteroscedastic);
    assert!(Emulator::fit(&x, &y, &eq, &EmulatorOptions::default()).unwrap().heteroscedasticity().is_none());
}

#[test]
fn bad_inputs_are_errors_not_panics() {
    let x: Vec<Vec<f64>> = (0..6).map(|i| vec![i as f64, (i * i) as f64]).collect();
    let y = vec![1.0, 2.0, 0.5, 3.0, 2.5, 1.0];
    let nv = vec![0.01; 6];
    let o = EmulatorOptions::default();
    let err = |r: Result<Emulator>| match r {
        Err(Error::Input(m)) => m,
        Err(e) => panic!("not an input error: {e}"),
        Ok(_) => panic!("accepted"),
    };
    assert!(Emulator::fit(&x, &y, &nv, &o).is_ok());
    assert!(err(Emulator::fit(&[], &[], &[], &o)).contains("no training inputs"));
    assert!(err(Emulator::fit(&x[..3], &y[..3], &nv[..3], &o)).contains("at least 4"));
    assert!(err(Emulator::fit(&x, &y[..5], &nv, &o)).contains("outputs"));
    assert!(err(Emulator::fit(&x, &y, &nv[..2], &o)).contains("noise variances"));
    let mut xr = x.clone();
    xr[2] = vec![1.0];
    assert!(err(Emulator::fit(&xr, &y, &nv, &o)).contains("row 2"));
    xr[2] = vec![1.0, f64::NAN];
    assert!(err(Emulator::fit(&xr, &y, &nv, &o)).contains("not finite"));
    let mut yb = y.clone();
    yb[4] = f64::INFINITY;
    assert!(err(Emulator::fit(&x, &yb, &nv, &o)).contains("output 4"));
    let mut nb = nv.clone();
    nb[1] = -1e-3;
    assert!(err(Emulator::fit(&x, &y, &nb, &o)).contains("noise variance 1"));
    assert!(err(Emulator::fit(&x, &[2.0; 6], &nv, &o)).contains("all equal"));
    let xc: Vec<Vec<f64>> = x.iter().map(|r| vec![r[0], 7.0]).collect();
    assert!(err(Emulator::fit(&xc, &y, &nv, &o)).contains("dimension 1 is constant"));
    assert!(err(Emulator::fit(&x, &y, &nv, &EmulatorOptions { starts: vec![], ..o.clone() })).contains("starting"));
    assert!(err(Emulator::fit(&x, &y, &nv, &EmulatorOptions { hetero_alpha: 1.5, ..o.clone() })).contains("level"));
    // Huge noise and duplicated points: a fit, not a panic.
    let xd: Vec<Vec<f64>> = x.iter().chain(&x).cloned().collect();
    let yd: Vec<f64> = y.iter().chain(&y).copied().collect();
    assert!(Emulator::fit(&xd, &yd, &[0.0; 12], &o).is_ok());
    assert!(Emulator::fit(&x, &y, &[1e12; 6], &o).is_ok());
    // Predictions where the emulator cannot go: NaN, not a panic.
    let em = Emulator::fit(&x, &y, &nv, &o).unwrap();
    let (m, v) = em.predict(&[vec![1.0], vec![1.0, f64::NAN], vec![2.0, 3.0]]);
    assert!(m[0].is_nan() && v[1].is_nan() && m[2].is_finite() && v[2].is_finite());
    assert!(em.predict(&[]).0.is_empty());
    assert!(matches!(sobol_from_emulator(&em, |u| u.to_vec(), 3, 64, 1, 10), Err(Error::Input(_))));
    assert!(sobol_from_emulator(&em, |u| u.to_vec(), 2, 1, 1, 10).is_err());
}

#[test]
fn joint_draws_have_the_predictive_mean_and_variance() {
    let mut rng = StdRng::seed_from_u64(5);
    let sd = 0.1;
    let x = lhs(30, 6, &LO2, &HI2, &[false, true]);
    let y: Vec<f64> = x.iter().map(|r| smooth2(r) + sd * rng.sample::<f64, _>(StandardNormal)).collect();
    let em = Emulator::fit(&x, &y, &vec![sd * sd; 30], &EmulatorOptions::default()).unwrap();
    // Some points between the data, one far outside (variance near the prior).
    let mut pts = lhs(20, 7, &LO2, &HI2, &[false, true]);
    pts.push(vec![2.0, 10.0]);
    let (m, v) = em.predict(&pts);
    let k = 4000;
    let draws = em.draws(&pts, k, 9).unwrap();
    assert_eq!(draws.len(), k);
    for j in 0..pts.len() {
        let col: Vec<f64> = draws.iter().map(|d| d[j]).collect();
        let mean = col.iter().sum::<f64>() / k as f64;
        let var = col.iter().map(|a| (a - mean).powi(2)).sum::<f64>() / (k - 1) as f64;
        // Standard errors: sqrt(v / k) for the mean, v sqrt(2 / k) for the variance.
        assert!((mean - m[j]).abs() < 5.0 * (v[j] / k as f64).sqrt() + 1e-9, "point {j}: {mean} vs {}", m[j]);
        assert!((var - v[j]).abs() < 5.0 * v[j] * (2.0 / k as f64).sqrt() + 1e-9, "point {j}: {var} vs {}", v[j]);
    }
    // Jointly drawn: two points close together move together.
    let near = [vec![0.25, 1e-2], vec![0.2501, 1e-2]];
    let d = em.draws(&near, 500, 3).unwrap();
    let diff: f64 = d.iter().map(|p| (p[0] - p[1]).abs()).fold(0.0, f64::max);
    let (_, vn) = em.predict(&near);
    assert!(diff < 0.05 * vn[0].sqrt(), "{diff}");
    // Same seed, same draws; a point the emulator cannot take is an error.
    assert_eq!(em.draws(&pts, 3, 9).unwrap()[..3], draws[..3]);
    assert!(em.draws(&[vec![f64::NAN, 1e-2]], 3, 1).is_err());
}

#[test]
fn a_fitted_noise_model_follows_a_noisy_corner_and_keeps_the_quiet_signal() {
    // f = 0.1 sin(20 x) on [0, 1], seed sd 0.02 below x = 0.7 and 0.3 above, two replicas
    // per point (the packing studies' design: one degree of freedom per within variance).
    // The pooled nugget (sd of a mean about 0.12) is as large as the signal: it smooths the
    // quiet part away, as the non-settling corner did to the packing emulator.
    let mut rng = StdRng::seed_from_u64(21);
    let n = 40;
    let f = |x: f64| 0.1 * (20.0 * x).sin();
    let x: Vec<Vec<f64>> = (0..n).map(|i| vec![(i as f64 + 0.5) / n as f64]).collect();
    let sd = |x: f64| if x < 0.7 { 0.02 } else { 0.3 };
    let (mut y, mut nv) = (vec![], vec![]);
    for r in &x {
        let reps: Vec<f64> = (0..2).map(|_| f(r[0]) + sd(r[0]) * rng.sample::<f64, _>(StandardNormal)).collect();
        let m = 0.5 * (reps[0] + reps[1]);
        y.push(m);
        nv.push(((reps[0] - m).powi(2) + (reps[1] - m).powi(2)) / 2.0);
    }
    let pooled = Emulator::fit(&x, &y, &nv, &EmulatorOptions::default()).unwrap();
    let fitted = Emulator::fit(&x, &y, &nv, &EmulatorOptions { replicas: 2, ..Default::default() }).unwrap();
    assert_eq!(pooled.noise_model().kind, "pooled");
    assert_eq!(fitted.noise_model().kind, "fitted", "{:?}", fitted.heteroscedasticity());
    // The nuggets follow the truth (variance of a two-replica mean) within a factor 4
    // away from the step.
    for (r, g) in x.iter().zip(fitted.nuggets()) {
        let truth = sd(r[0]).powi(2) / 2.0;
        let edge = (r[0] - 0.7).abs() < 0.1;
        assert!(edge || (g / truth > 0.25 && g / truth < 4.0), "x {}: nugget {g:e} vs {truth:e}", r[0]);
    }
    // The seed variance of one run from the model: 0.02^2 on the quiet part, 0.3^2 on the
    // noisy one (within a factor 4); none with the pooled nugget.
    assert!(pooled.seed_variance(&x).is_none());
    let sv = fitted.seed_variance(&[vec![0.3], vec![0.9]]).unwrap();
    assert!(sv[0] / 4e-4 > 0.25 && sv[0] / 4e-4 < 4.0 && sv[1] / 0.09 > 0.25 && sv[1] / 0.09 < 4.0, "{sv:?}");
    // The quiet part: the fitted model keeps the signal, the pooled one loses it.
    let quiet: Vec<Vec<f64>> = (0..200).map(|i| vec![0.0125 + 0.5875 * i as f64 / 199.0]).collect();
    let stats = |em: &Emulator| {
        let m = em.predict(&quiet).0;
        let rmse = (quiet.iter().zip(&m).map(|(r, m)| (m - f(r[0])).powi(2)).sum::<f64>() / 200.0).sqrt();
        let mean = m.iter().sum::<f64>() / 200.0;
        (rmse, (m.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / 200.0).sqrt())
    };
    let ((e_pooled, s_pooled), (e_fitted, s_fitted)) = (stats(&pooled), stats(&fitted));
    let truth_sd = {
        let v: Vec<f64> = quiet.iter().map(|r| f(r[0])).collect();
        let m = v.iter().sum::<f64>() / 200.0;
        (v.iter().map(|a| (a - m).powi(2)).sum::<f64>() / 200.0).sqrt()
    };
    eprintln!(
        "quiet part: rmse pooled {e_pooled:.4} fitted {e_fitted:.4}; sd of the signal {truth_sd:.4}, pooled {s_pooled:.4}, fitted {s_fitted:.4}; {:?}",
        fitted.noise_model()
    );
    assert!(e_fitted < 0.5 * e_pooled, "{e_fitted} vs {e_pooled}");
    assert!((s_fitted / truth_sd - 1.0).abs() < 0.1, "{s_fitted} vs {truth_sd}");
}
