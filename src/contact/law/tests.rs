//! The law's unit tests: the slider rule (one lane and four), the root of a rounded
//! square, and the Newton steps of the contact radius.

use super::*;
use crate::contact::lane::{F4, LANES};

fn v(x: f64, y: f64, z: f64) -> V3<f64> {
    V3 { x, y, z }
}

/// The spring-dashpot-slider rule: below the limit the load is `k s + eta v` and
/// the spring `s`; above, the load is the limit along the trial load and the spring
/// holds `limit / k` (`spring`) or `(limit - eta v) / k` (`total`).
#[test]
fn the_slider_is_a_spring_dashpot_below_its_limit_and_slips_at_it() {
    let (s, vel, k, eta) = (v(1e-9, -2e-9, 0.0), v(0.5, 0.1, 0.0), 100.0, 1e-7);
    let mut spring = V3::zero();
    let (r, over) = slider(&mut spring, s, vel, k, eta, 1.0, true);
    assert!(!over && spring == s);
    assert_eq!(r, s.scale(k).add(vel.scale(eta)));
    let trial = s.scale(k).add(vel.scale(eta));
    let limit = 0.25 * trial.dot(trial).sqrt();
    for total in [false, true] {
        let mut spring = V3::zero();
        let (r, over) = slider(&mut spring, s, vel, k, eta, limit, total);
        assert!(over);
        assert!((r.dot(r).sqrt() / limit - 1.0).abs() < 1e-15);
        // Along the trial load.
        assert!((r.dot(trial) / (r.dot(r).sqrt() * trial.dot(trial).sqrt()) - 1.0).abs() < 1e-15);
        let carried = if total { spring.scale(k).add(vel.scale(eta)) } else { spring.scale(k) };
        assert!((carried.sub(r).dot(carried.sub(r))).sqrt() < 1e-15 * limit);
    }
}

/// The planar slider's `|x|` for `(x^2)^(1/2)`: the same bits wherever the rounded
/// square is normal (random magnitudes over the whole normal range).
#[test]
fn the_root_of_a_rounded_square_is_the_magnitude() {
    let mut seed = 0x853c_49e6_748f_ea9bu64;
    for _ in 0..1_000_000 {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        // Exponents -511..=511: squares from 2^-1022 up, finite.
        let e = (seed % 1023) as i32 - 511;
        let x = f64::from_bits((seed >> 12) | 0x3ff0_0000_0000_0000)
            * 2f64.powi(e)
            * if seed & 1 == 1 { -1.0 } else { 1.0 };
        let len2 = x * x;
        let t = T1(x);
        assert_eq!(t.norm(len2).to_bits(), len2.sqrt().to_bits(), "{x:e}");
    }
    for x in [1e-160, 1e-300, 3e154, 1.5e-154] {
        assert_eq!(T1(x).norm(x * x), (x * x).sqrt());
    }
}

/// Lanes over and under their limits in one batch: each lane the scalar rule.
#[test]
fn the_slider_on_four_lanes_is_the_scalar_slider_in_each() {
    let limits = [1e-9, 1.0, 3e-8, 0.0];
    let s1 = v(1e-9, -2e-9, 5e-10);
    let v1 = v(0.5, 0.1, -0.2);
    let f4 = |a: f64| F4([a; LANES]);
    let s4 = V3 { x: f4(s1.x), y: f4(s1.y), z: f4(s1.z) };
    let v4 = V3 { x: f4(v1.x), y: f4(v1.y), z: f4(v1.z) };
    let mut spring4 = V3::<F4>::zero();
    let (r4, over4) = slider(&mut spring4, s4, v4, f4(100.0), f4(1e-7), F4(limits), true);
    for (l, &lim) in limits.iter().enumerate() {
        let mut spring = V3::zero();
        let (r, over) = slider(&mut spring, s1, v1, 100.0, 1e-7, lim, true);
        assert_eq!(over4.0[l], over);
        assert_eq!([r4.x.0[l], r4.y.0[l], r4.z.0[l]].map(f64::to_bits), [r.x, r.y, r.z].map(f64::to_bits));
        assert_eq!([spring4.x.0[l], spring4.y.0[l]].map(f64::to_bits), [spring.x, spring.y].map(f64::to_bits));
    }
}

#[test]
fn newton_steps_converge_on_the_branch_and_geometry_is_the_overlap() {
    let (third2, x_warm, x_accept) = solve_constants(true);
    assert_eq!(third2, 2.0 / 3.0);
    assert!(x_warm > x_accept && x_accept > X_END);
    assert_eq!(solve_constants(false), (0.0, 0.0, 0.0));
    let d = 1.7;
    let mut x = 1.6;
    let mut converged = false;
    for _ in 0..6 {
        (x, converged) = newton_step(x, d, third2);
    }
    assert!(converged && (x * (x * x * x - third2) - d).abs() < 1e-15 * d);
    let (n, delta, li, lj) = pair_geometry(v(0.0, 3.0, 4.0), 25.0, 2.0, 3.5);
    // n = d * (1 / |d|): the reciprocal first, as the kernel does.
    assert_eq!((n, delta, li, lj), (v(0.0, 3.0 * (1.0 / 5.0), 4.0 * (1.0 / 5.0)), 0.5, 1.75, 3.25));
    // The sliding limit `mu F_L |f + 2c|` and the twisting limit `3 pi a F_S / 16`.
    assert_eq!(sliding_limit(2.0, -3.0, 2.0), 2.0);
    assert!((twisting_limit(1.6, 2.0) - 0.6 * PI).abs() < 1e-15);
    assert_eq!(scaled_force(0.5, 1.0), -1.0);
    assert!(warm_start(x_warm + 1e-12, x_warm) && !warm_start(x_warm, x_warm));
}
