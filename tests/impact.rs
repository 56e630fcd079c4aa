//! The impact engine against closed forms (model.md §5, §6): undamped e(v) and
//! sticking velocity, the Hertz limit of the damping convention, self-similarity,
//! the two break rules, time-step convergence, and deterministic batches.

use jkrdem::contact::jkr::{self, BreakRule};
use jkrdem::prelude::*;
use jkrdem::scene::impact::scaled_impact;

fn silica() -> Particle {
    Particle::new(5e-6, 2500.0, 7e10, 0.17).unwrap()
}

fn partners() -> [Partner; 3] {
    [Partner::RigidWall, Partner::wall(2e11, 0.29).unwrap(), Partner::Particle]
}

fn model(partner: Partner, gamma: f64, damping: Damping, rule: BreakRule) -> ImpactModel {
    ImpactModel::new(silica(), partner, gamma, damping, rule).unwrap()
}

#[test]
fn undamped_restitution_matches_closed_form() {
    let integ = Integrator::default();
    for partner in partners() {
        for rule in [BreakRule::Marshall, BreakRule::Lammps] {
            let m = model(partner, 0.05, Damping::Alpha(0.0), rule);
            let vc0 = m.undamped_sticking_velocity();
            let vs = grid(1.05 * vc0, 1000.0 * vc0, 300, true);
            let mut worst: f64 = 0.0;
            for r in sweep(&m, &vs, &integ).unwrap() {
                let exact = (1.0 - (vc0 / r.v_in).powi(2)).sqrt();
                worst = worst.max((r.e - exact).abs());
                assert!(!r.stuck);
            }
            assert!(worst <= 1e-4, "{partner:?} {rule:?}: max |e - e_exact| = {worst:e}");
            // Below v_c0 the particle sticks.
            let below = m.impact(0.95 * vc0, &integ).unwrap();
            assert!(below.stuck && below.e == 0.0 && below.v_out == 0.0);
        }
    }
}

#[test]
fn undamped_sticking_velocity_formula() {
    let integ = Integrator::default();
    for partner in partners() {
        let m = model(partner, 0.05, Damping::Alpha(0.0), BreakRule::Marshall);
        let pair = m.pair;
        // model.md §6: v_c0 = 3.279 gamma^(5/6) rho^(-1/2) R^(-5/6) E^(-1/3) for a wall; in
        // general sqrt(2 W / m*) with W = 0.9355 F_C delta_C.
        let w = 0.935_502_783 * pair.pull_off_force() * pair.critical_overlap();
        let vc0 = (2.0 * w / pair.mass).sqrt();
        assert!((m.undamped_sticking_velocity() / vc0 - 1.0).abs() < 1e-8);
        if partner != Partner::Particle {
            let f = 3.279
                * 0.05f64.powf(5.0 / 6.0)
                * 2500f64.powf(-0.5)
                * pair.radius.powf(-5.0 / 6.0)
                * pair.youngs.powf(-1.0 / 3.0);
            assert!((vc0 / f - 1.0).abs() < 2e-4, "3.279 coefficient: {}", vc0 / f);
        }
        let found = sticking_velocity(&m, &integ, DEFAULT_REL_TOL).unwrap();
        assert!((found / vc0 - 1.0).abs() <= 1e-4, "{partner:?}: {found} vs {vc0}");
    }
}

#[test]
fn restitution_requested_comes_back_in_the_hertz_limit() {
    let integ = Integrator::default();
    for e0 in [0.3, 0.5, 0.7, 0.9] {
        for partner in partners() {
            // Negligible surface energy: v / v_c0 ~ 1e6.
            let m = model(partner, 1e-9, Damping::Restitution(e0), BreakRule::Marshall);
            assert!(m.undamped_sticking_velocity() < 1e-6);
            for v in [0.1, 1.0, 10.0] {
                let r = m.impact(v, &integ).unwrap();
                assert!((r.e - e0).abs() <= 1e-3, "e0 = {e0}, v = {v}: e = {}", r.e);
            }
        }
    }
}

#[test]
fn hertz_contact_time_and_overlap() {
    let integ = Integrator::default();
    for partner in partners() {
        let m = model(partner, 1e-9, Damping::Alpha(0.0), BreakRule::Marshall);
        let p = m.pair;
        for v in [0.1, 1.0, 10.0] {
            let r = m.impact(v, &integ).unwrap();
            // Hertz: t = 2.868 (m*^2 / (R E^2 v))^(1/5), delta_max = (15 m* v^2 / (16 E R^(1/2)))^(2/5).
            let t = 2.8683 * (p.mass * p.mass / (p.radius * p.youngs * p.youngs * v)).powf(0.2);
            let d = (15.0 * p.mass * v * v / (16.0 * p.youngs * p.radius.sqrt())).powf(0.4);
            assert!((r.contact_time / t - 1.0).abs() < 1e-3, "t {} vs {t}", r.contact_time);
            assert!((r.max_overlap / d - 1.0).abs() < 1e-3, "delta {} vs {d}", r.max_overlap);
        }
    }
}

#[test]
fn adhesive_max_overlap_from_energy_balance() {
    // Undamped: u(x_max) = v^2 / 2 in scaled units. Default step to 1e-6, a fine step to 1e-9.
    for (h, tol) in [(0.2, 1e-6), (0.025, 1e-9)] {
        let integ = Integrator::with_step(h).unwrap();
        for v_hat in [0.3, 0.8, 2.0, 20.0] {
            let r = scaled_impact(0.0, BreakRule::Marshall, v_hat, &integ).unwrap();
            let (mut lo, mut hi) = (1.0, 50.0);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if jkr::scaled_energy(mid) < 0.5 * v_hat * v_hat {
                    lo = mid
                } else {
                    hi = mid
                }
            }
            assert!((r.x_max / lo - 1.0).abs() < tol, "h {h}, v {v_hat}: {} vs {lo}", r.x_max);
        }
    }
}

#[test]
fn self_similarity_under_the_sticking_scaling() {
    let integ = Integrator::default();
    let base = model(Partner::wall(2e11, 0.29).unwrap(), 0.05, Damping::Alpha(0.3), BreakRule::Marshall);
    let vs = grid(0.2, 20.0, 60, true);
    let e1 = sweep(&base, &vs, &integ).unwrap();
    for lambda in [1e-1, 1e-2, 1e-3] {
        let p = Particle { youngs: silica().youngs * lambda, ..silica() };
        let w = Partner::wall(2e11 * lambda, 0.29).unwrap();
        let gamma = 0.05 * f64::powf(lambda, 0.4);
        let m = ImpactModel::new(p, w, gamma, Damping::Alpha(0.3), BreakRule::Marshall).unwrap();
        let el = sweep(&m, &vs, &integ).unwrap();
        for (a, b) in e1.iter().zip(&el) {
            assert!((a.e - b.e).abs() <= 1e-6, "lambda {lambda}, v {}: {} vs {}", a.v_in, a.e, b.e);
            assert_eq!(a.stuck, b.stuck);
            // Lengths and times scale by lambda^(-2/5).
            if !a.stuck {
                assert!((b.contact_time / a.contact_time / lambda.powf(-0.4) - 1.0).abs() < 1e-6);
            }
            assert!((b.max_overlap / a.max_overlap / lambda.powf(-0.4) - 1.0).abs() < 1e-6);
        }
    }
}

#[test]
fn lammps_rule_loses_about_half_the_energy() {
    let integ = Integrator::default();
    let m = model(Partner::Particle, 0.05, Damping::Alpha(0.0), BreakRule::Marshall);
    let l = model(Partner::Particle, 0.05, Damping::Alpha(0.0), BreakRule::Lammps);
    for k in [2.0, 5.0, 20.0] {
        let v = k * m.undamped_sticking_velocity();
        let (rm, rl) = (m.impact(v, &integ).unwrap(), l.impact(v, &integ).unwrap());
        assert!(rl.e > rm.e);
        let ratio = (1.0 - rm.e * rm.e) / (1.0 - rl.e * rl.e);
        assert!((ratio - 2.0248).abs() < 2e-3, "loss ratio {ratio}");
    }
    let sm = sticking_velocity(&m, &integ, 1e-7).unwrap();
    let sl = sticking_velocity(&l, &integ, 1e-7).unwrap();
    assert!((sm / sl - 1.42297).abs() < 1e-4, "sticking ratio {}", sm / sl);
    // With damping the lammps rule still sticks less.
    let md = model(Partner::Particle, 0.05, Damping::Alpha(0.3), BreakRule::Marshall);
    let ld = model(Partner::Particle, 0.05, Damping::Alpha(0.3), BreakRule::Lammps);
    assert!(sticking_velocity(&ld, &integ, 1e-6).unwrap() < sticking_velocity(&md, &integ, 1e-6).unwrap());
}

#[test]
fn damping_raises_the_sticking_velocity_monotonically() {
    let integ = Integrator::default();
    let mut prev = 1.0;
    for alpha in [0.05, 0.1, 0.3, 0.6, 1.0] {
        let f = jkrdem::scene::impact::sticking::damping_factor(alpha, BreakRule::Marshall, &integ, 1e-7).unwrap();
        assert!(f > prev, "alpha {alpha}: factor {f}");
        prev = f;
    }
}

#[test]
fn time_step_convergence_is_fourth_order() {
    let fine = Integrator::with_step(0.2 / 64.0).unwrap();
    let mut orders = vec![];
    for &(alpha, k) in &[(0.3, 1.5), (0.3, 5.0), (1.0, 3.0), (0.1, 30.0)] {
        for rule in [BreakRule::Marshall, BreakRule::Lammps] {
            let v = k * jkrdem::scene::impact::sticking::scaled_sticking_velocity(alpha, rule, &fine, 1e-9).unwrap();
            let refe = scaled_impact(alpha, rule, v, &fine).unwrap().e;
            let err =
                |h: f64| (scaled_impact(alpha, rule, v, &Integrator::with_step(h).unwrap()).unwrap().e - refe).abs();
            let (e1, e2) = (err(0.4), err(0.2));
            orders.push((e1 / e2).log2());
        }
    }
    let mean = orders.iter().sum::<f64>() / orders.len() as f64;
    assert!((3.5..=4.6).contains(&mean), "observed orders {orders:?}");
}

#[test]
fn undamped_sticking_velocity_converges_for_both_rules() {
    // Near v_c0 the particle barely reaches the break; for `lammps` it turns there with
    // v -> 0, so a break inside a step that also holds the turning point must be found.
    for rule in [BreakRule::Marshall, BreakRule::Lammps] {
        let vc0 = (2.0 * rule.scaled_pull_off_work()).sqrt();
        let dev = |h: f64| {
            let integ = Integrator::with_step(h).unwrap();
            jkrdem::scene::impact::sticking::scaled_sticking_velocity(0.0, rule, &integ, 1e-11).unwrap() / vc0 - 1.0
        };
        let (d1, d2, d3) = (dev(0.4), dev(0.2), dev(0.1));
        assert!(d2.abs() < 2e-6, "{rule:?}: default step deviation {d2:e}");
        assert!((d1 / d2).log2() > 3.5 && (d2 / d3).log2() > 3.5, "{rule:?}: {d1:e} {d2:e} {d3:e}");
    }
}

#[test]
fn stuck_is_declared_after_the_first_compression() {
    let integ = Integrator::default();
    // Undamped, just below v_c0: provably stuck at once, reported after the first compression.
    let vc0 = (2.0 * BreakRule::Marshall.scaled_pull_off_work()).sqrt();
    let r = scaled_impact(0.0, BreakRule::Marshall, 0.999 * vc0, &integ).unwrap();
    assert!(r.stuck && r.steps < 100 && r.x_max > jkr::X_SNAP);
    // Damped, just below the sticking velocity: declared within the first rebound.
    let vs = jkrdem::scene::impact::sticking::scaled_sticking_velocity(0.3, BreakRule::Marshall, &integ, 1e-8).unwrap();
    let r = scaled_impact(0.3, BreakRule::Marshall, 0.99 * vs, &integ).unwrap();
    assert!(r.stuck && r.steps < 500);
    let r = scaled_impact(0.3, BreakRule::Marshall, 1.01 * vs, &integ).unwrap();
    assert!(!r.stuck && r.e > 0.0);
}

#[test]
fn batch_order_is_deterministic_over_thread_counts() {
    let m = model(Partner::Particle, 0.05, Damping::Alpha(0.3), BreakRule::Marshall);
    let vs = grid(0.01, 50.0, 2000, true);
    let integ = Integrator::default();
    let run = |n: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(n).build().unwrap();
        pool.install(|| sweep(&m, &vs, &integ).unwrap())
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(a, b);
    assert!(a.iter().zip(&vs).all(|(r, v)| r.v_in == *v));
}
