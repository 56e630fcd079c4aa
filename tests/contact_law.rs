//! The JKR normal law against closed forms (model.md §2): the attached-branch
//! solve against a double-double bisection, the force landmarks, the Hertz limit.

use jkrdem::contact::jkr::{self, branch_x, scaled_force, scaled_overlap, BreakRule, X_END, X_FMIN, X_SNAP};
use jkrdem::contact::{NormalLaw, Pair, Particle, Partner};

/// Double-double arithmetic, enough to evaluate the quartic's sign exactly.
#[derive(Clone, Copy)]
struct Dd(f64, f64);
fn two_sum(a: f64, b: f64) -> Dd {
    let s = a + b;
    let bb = s - a;
    Dd(s, (a - (s - bb)) + (b - bb))
}
fn add(a: Dd, b: Dd) -> Dd {
    let s = two_sum(a.0, b.0);
    let t = s.1 + a.1 + b.1;
    two_sum(s.0, t)
}
fn mul(a: Dd, b: Dd) -> Dd {
    let p = a.0 * b.0;
    let e = a.0.mul_add(b.0, -p);
    two_sum(p, e + a.0 * b.1 + a.1 * b.0)
}
/// Sign-exact `x^4 - (2/3) x - d` for f64 `x`, `d`.
fn quartic(x: f64, d: f64) -> f64 {
    let xx = Dd(x, 0.0);
    let x2 = mul(xx, xx);
    let x4 = mul(x2, x2);
    let two_thirds = Dd(2.0 / 3.0, 3.700_743_415_417_188e-17);
    let t = mul(two_thirds, xx);
    let r = add(add(x4, Dd(-t.0, -t.1)), Dd(-d, 0.0));
    r.0 + r.1
}
/// The largest root by bisection over f64 numbers, on `[6^(-1/3), big]`.
fn bisect_root(d: f64) -> f64 {
    let (mut lo, mut hi) = (X_END, 2.0 + d.abs().sqrt().sqrt() * 2.0);
    assert!(quartic(hi, d) > 0.0);
    for _ in 0..2000 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if quartic(mid, d) > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    if quartic(lo, d).abs() < quartic(hi, d).abs() {
        lo
    } else {
        hi
    }
}

#[test]
fn branch_solve_relative_error_below_1e_12_everywhere() {
    let g_end = scaled_overlap(X_END);
    let mut worst: f64 = 0.0;
    let mut checked = 0;
    // Distances above the branch end from 1e-15 to 1e8, log spaced, plus the snap-in region.
    for k in 0..=460 {
        let t = 10f64.powf(-15.0 + k as f64 * 0.05);
        let d = g_end + t;
        let Some(x) = branch_x(d) else {
            // Only allowed where d is not above the exact end.
            assert!(quartic(X_END, d) >= -1e-30, "no root returned for d = {d:e} on the branch");
            continue;
        };
        let r = bisect_root(d);
        let rel = ((x - r) / r).abs();
        worst = worst.max(rel);
        checked += 1;
        assert!(rel <= 1e-12, "d = {d:e}: x = {x:e}, bisection {r:e}, rel err {rel:e}");
    }
    assert!(checked > 440, "only {checked} points on the branch");
    eprintln!("worst relative error {worst:e} over {checked} points");
    assert!(worst <= 1e-12);
}

#[test]
fn branch_solve_refuses_below_the_end() {
    assert!(branch_x(scaled_overlap(X_END) - 1e-12).is_none());
    assert!(branch_x(-1.0).is_none());
    assert!(branch_x(f64::NAN).is_none());
}

#[test]
fn force_landmarks() {
    // Zero force at ah = 1.
    assert_eq!(scaled_force(1.0), 0.0);
    // Minimum -F_C at ah = 2^(-2/3): value and stationarity.
    assert!((scaled_force(X_FMIN) + 1.0).abs() < 1e-14);
    let h = 1e-5;
    assert!(scaled_force(X_FMIN + h) > scaled_force(X_FMIN) && scaled_force(X_FMIN - h) > scaled_force(X_FMIN));
    assert!((X_FMIN * X_FMIN - 2f64.powf(-2.0 / 3.0)).abs() < 1e-15);
    // Snap-in: delta = 0 at ah = (2/3)^(2/3), force -8/9 F_C.
    assert!(scaled_overlap(X_SNAP).abs() < 1e-15);
    assert!((scaled_force(X_SNAP) + 8.0 / 9.0).abs() < 1e-14);
    // Branch end (Marshall break): delta = -delta_C, force -5/9 F_C.
    let delta_c_scaled = 1.0 / (2.0 * 6f64.cbrt());
    assert!((scaled_overlap(X_END) + delta_c_scaled).abs() < 1e-15);
    assert!((scaled_force(X_END) + 5.0 / 9.0).abs() < 1e-14);
}

#[test]
fn dimensional_law_snap_in_and_break() {
    let p = Particle::new(5e-6, 2500.0, 7e10, 0.17).unwrap();
    let pair = Pair::new(&p, &Partner::RigidWall, 0.05).unwrap();
    for rule in [BreakRule::Marshall, BreakRule::Lammps] {
        let law = NormalLaw::new(&pair, 0.3, rule);
        let c = law.attached(0.0).unwrap();
        assert!((c.force / pair.pull_off_force() + 8.0 / 9.0).abs() < 1e-12);
        assert!((c.a - pair.a0() * (2.0f64 / 3.0).powf(2.0 / 3.0)).abs() < 1e-12 * pair.a0());
        let b = law.break_overlap();
        assert!(law.attached(b * (1.0 - 1e-9)).is_some());
        assert!(law.attached(b * (1.0 + 1e-9)).is_none());
    }
    let law = NormalLaw::new(&pair, 0.0, BreakRule::Marshall);
    assert!((law.break_overlap() + pair.critical_overlap()).abs() < 1e-12 * pair.critical_overlap());
    let law = NormalLaw::new(&pair, 0.0, BreakRule::Lammps);
    let at_break = law.attached(law.break_overlap() * (1.0 - 1e-12)).unwrap();
    assert!((at_break.force / pair.pull_off_force() + 1.0).abs() < 1e-6);
}

#[test]
fn hertz_limit_for_large_overlap() {
    let p = Particle::new(5e-6, 2500.0, 7e10, 0.17).unwrap();
    let pair = Pair::new(&p, &Partner::RigidWall, 0.05).unwrap();
    let law = NormalLaw::new(&pair, 0.0, BreakRule::Marshall);
    let mut prev = f64::INFINITY;
    for k in 1..=6 {
        let delta = law.overlap_scale() * 10f64.powi(k);
        let c = law.attached(delta).unwrap();
        let hertz = 4.0 * pair.youngs * c.a.powi(3) / (3.0 * pair.radius);
        let rel = (c.force - hertz).abs() / hertz;
        // F = Hertz (1 - ah^(-3/2)): the deviation falls as ah^(-3/2).
        assert!((rel - c.ah.powf(-1.5)).abs() < 1e-9, "rel {rel} vs {}", c.ah.powf(-1.5));
        assert!(rel < prev);
        prev = rel;
    }
    assert!(prev < 1e-4);
}

#[test]
fn stored_energy_is_the_work_of_the_force() {
    // u(x) = int_0^delta f d(delta): check by quadrature in x.
    let n = 20000;
    for &xe in &[X_END, X_FMIN, 1.0, 1.7] {
        let (a, b) = (X_SNAP, xe);
        let h = (b - a) / n as f64;
        let mut s = 0.0;
        for i in 0..=n {
            let x = a + i as f64 * h;
            let w = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            s += w * scaled_force(x) * jkr::scaled_overlap_dx(x);
        }
        s *= h / 3.0;
        assert!((jkr::scaled_energy(xe) - s).abs() < 1e-12, "x = {xe}");
    }
    // Pull-off works: 0.9355 F_C delta_C (Marshall), about half of it for LAMMPS.
    let w_m = BreakRule::Marshall.scaled_pull_off_work() * 2.0 * 6f64.cbrt();
    assert!((w_m - 0.9355).abs() < 5e-5);
    let ratio = BreakRule::Marshall.scaled_pull_off_work() / BreakRule::Lammps.scaled_pull_off_work();
    assert!((ratio - 2.0248).abs() < 1e-3);
}
