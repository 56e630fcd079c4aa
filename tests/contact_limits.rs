//! The sliding, twisting and rolling resistances reach their limits (seed Eqs. 3a-3c)
//! and turn irreversible there. Scene: one particle-particle contact at a fixed
//! overlap, driven at constant relative velocity, then reversed.

use jkrdem::contact::full::{evaluate, ContactLaw, Kinematics};
use jkrdem::contact::{BreakRule, ContactHistory, Pair, Particle, Resistance};
use nalgebra::Vector3;

fn law(res: Resistance) -> ContactLaw {
    let p = Particle::new(5e-6, 2500.0, 7e10, 0.17).unwrap();
    let pair = Pair::particles(&p, &p, 0.05).unwrap();
    let i = 0.4 * p.mass() * 25e-12;
    ContactLaw::new(&pair, i / 2.0, 0.0, BreakRule::Marshall, &res)
}

fn kin(law: &ContactLaw, dv: Vector3<f64>, w_i: Vector3<f64>) -> Kinematics {
    // Overlap of half the equilibrium overlap.
    let delta = 0.5 * law.normal().overlap_scale() / 3.0;
    Kinematics { n: Vector3::z(), delta, dv, w_i, w_j: Vector3::zeros(), lever_i: 5e-6, lever_j: 5e-6 }
}

/// Drive `steps` steps forward, then `back` steps in reverse; returns the magnitudes
/// of the load and whether the limit flag was set at each step.
fn drive(
    law: &ContactLaw,
    dv: Vector3<f64>,
    w: Vector3<f64>,
    steps: usize,
    back: usize,
    dt: f64,
    pick: impl Fn(&jkrdem::contact::ContactLoad) -> (f64, bool),
) -> Vec<(f64, bool)> {
    let mut h = ContactHistory::default();
    let mut out = Vec::new();
    for k in 0..steps + back {
        let s = if k < steps { 1.0 } else { -1.0 };
        let l = evaluate(law, &mut h, &kin(law, dv * s, w * s), dt).unwrap();
        out.push(pick(&l));
    }
    out
}

#[test]
fn sliding_starts_at_the_critical_force() {
    let law = law(Resistance { mu: 0.3, theta_crit: 0.0, ..Resistance::default() });
    let c = law.normal().attached(kin(&law, Vector3::zeros(), Vector3::zeros()).delta).unwrap();
    let kt = law.tangential_stiffness(c.a);
    let fcrit = law.sliding_limit(c.ah);
    // Closed form of Eq. 3a.
    let s = c.ah.powf(1.5);
    assert!((fcrit - 0.3 * law.normal().pull_off_force() * (4.0 * (s * s - s) + 2.0).abs()).abs() < 1e-12 * fcrit);
    let (u, dt) = (1e-3, 1e-9);
    let n_lim = (fcrit / (kt * u * dt)).ceil() as usize;
    let r = drive(&law, Vector3::x() * u, Vector3::zeros(), n_lim + 20, 5, dt, |l| (l.force.x, l.sliding));
    for (k, &(fx, sl)) in r.iter().enumerate().take(n_lim - 1) {
        let want = -kt * u * dt * (k + 1) as f64;
        assert!((fx - want).abs() < 1e-9 * fcrit, "step {k}: {fx} vs {want}");
        assert!(!sl);
    }
    for &(fx, sl) in &r[n_lim..n_lim + 20] {
        assert!(sl);
        assert!((fx + fcrit).abs() < 1e-12 * fcrit);
    }
    // Irreversible: after reversal the spring unloads from the critical stretch.
    let (fx, sl) = r[n_lim + 20];
    assert!(!sl);
    assert!((fx - (-fcrit + kt * u * dt)).abs() < 1e-9 * fcrit);
}

#[test]
fn twisting_turns_irreversible_at_the_critical_moment() {
    let law = law(Resistance { mu: 0.3, theta_crit: 0.0, ..Resistance::default() });
    let c = law.normal().attached(kin(&law, Vector3::zeros(), Vector3::zeros()).delta).unwrap();
    let ktw = 0.5 * law.tangential_stiffness(c.a) * c.a * c.a;
    let mcrit = law.twisting_limit(c.ah);
    assert!((mcrit - 3.0 * std::f64::consts::PI * c.a * law.sliding_limit(c.ah) / 16.0).abs() < 1e-12 * mcrit);
    let (om, dt) = (1e2, 1e-9);
    let n_lim = (mcrit / (ktw * om * dt)).ceil() as usize;
    let r = drive(&law, Vector3::zeros(), Vector3::z() * om, n_lim + 10, 1, dt, |l| (l.torque_i.z, l.twisting));
    for (k, &(m, t)) in r.iter().enumerate().take(n_lim - 1) {
        assert!((m + ktw * om * dt * (k + 1) as f64).abs() < 1e-9 * mcrit, "step {k}");
        assert!(!t);
    }
    for &(m, t) in &r[n_lim..n_lim + 10] {
        assert!(t && (m + mcrit).abs() < 1e-12 * mcrit);
    }
    let (m, t) = r[n_lim + 10];
    assert!(!t && (m - (-mcrit + ktw * om * dt)).abs() < 1e-9 * mcrit);
}

#[test]
fn rolling_turns_irreversible_at_the_critical_moment() {
    let theta = 0.01;
    let law = law(Resistance { mu: 0.0, theta_crit: theta, ..Resistance::default() });
    let c = law.normal().attached(kin(&law, Vector3::zeros(), Vector3::zeros()).delta).unwrap();
    let kr = law.rolling_stiffness(c.ah);
    let mcrit = law.rolling_limit(c.ah);
    assert!(
        (mcrit - 4.0 * law.normal().pull_off_force() * c.ah.powf(1.5) * theta * law.radius()).abs() < 1e-12 * mcrit
    );
    // Spin about y: v_L = -R w x n = -R w (y x z) = -R w x_hat; couple n x (k_R zeta) along -y.
    let (om, dt) = (1e2, 1e-9);
    let n_lim = (theta / (om * dt)).ceil() as usize; // critical rolling angle theta_crit
    let r = drive(&law, Vector3::zeros(), Vector3::y() * om, n_lim + 10, 1, dt, |l| (l.torque_i.y, l.rolling));
    for (k, &(m, rl)) in r.iter().enumerate().take(n_lim - 1) {
        let want = -kr * law.radius() * om * dt * (k + 1) as f64;
        assert!((m - want).abs() < 1e-9 * mcrit, "step {k}: {m} vs {want}");
        assert!(!rl);
    }
    for &(m, rl) in &r[n_lim..n_lim + 10] {
        assert!(rl && (m + mcrit).abs() < 1e-12 * mcrit);
    }
    let (m, rl) = r[n_lim + 10];
    assert!(!rl && (m - (-mcrit + kr * law.radius() * om * dt)).abs() < 1e-9 * mcrit);
}

#[test]
fn limit_pull_off_force_overrides_only_the_limits() {
    let base = law(Resistance { mu: 0.3, theta_crit: 0.01, ..Resistance::default() });
    let fc = base.normal().pull_off_force();
    let fast =
        law(Resistance { mu: 0.3, theta_crit: 0.01, limit_pull_off_force: Some(10.0 * fc), ..Resistance::default() });
    let ah = 1.2;
    assert!((fast.sliding_limit(ah) - 10.0 * base.sliding_limit(ah)).abs() < 1e-12 * fast.sliding_limit(ah));
    assert!((fast.rolling_limit(ah) - 10.0 * base.rolling_limit(ah)).abs() < 1e-12 * fast.rolling_limit(ah));
    assert_eq!(fast.rolling_stiffness(ah), base.rolling_stiffness(ah));
    assert_eq!(fast.tangential_stiffness(1e-7), base.tangential_stiffness(1e-7));
}

#[test]
fn warm_started_branch_solve_matches_the_closed_form() {
    use jkrdem::contact::full::solve_x;
    use jkrdem::contact::jkr::{branch_x, scaled_overlap, G_END};
    for rule in [BreakRule::Marshall, BreakRule::Lammps] {
        let p = Particle::new(5e-6, 2500.0, 7e10, 0.17).unwrap();
        let pair = Pair::particles(&p, &p, 0.05).unwrap();
        let law = ContactLaw::new(&pair, 1e-20, 0.1, rule, &Resistance::default());
        for k in 0..=2000 {
            let d = G_END + (3.0 - G_END) * (k as f64 / 2000.0).powi(2);
            let exact = branch_x(d).filter(|&x| x >= rule.x_break());
            for &rel in &[0.0, 1e-6, -1e-4, 1e-2] {
                let prev = exact.map_or(0.9, |x| x * (1.0 + rel));
                let got = solve_x(&law, d, if rel == 0.0 { 0.0 } else { prev });
                match (exact, got) {
                    (Some(a), Some(b)) => assert!((a - b).abs() <= 4e-15 * a, "d {d}: {a} vs {b}"),
                    (None, None) => {}
                    _ => panic!("{rule:?} d {d}: {exact:?} vs {got:?}"),
                }
            }
        }
        // Just beyond the break overlap the contact is lost.
        let db = scaled_overlap(rule.x_break());
        assert!(solve_x(&law, db - 1e-12, 0.9).is_none());
    }
}

#[test]
fn constant_rolling_spring_and_rolling_friction_follow_lammps_sds() {
    // Peer-mapping options: k_R = k_roll R (constant), limit mu_r F_L |F_ne/F_C + 2| R.
    let (k_roll, mu_r) = (209.4, 0.1);
    let seed = law(Resistance { mu: 0.0, theta_crit: 0.01, ..Resistance::default() });
    let sds = law(Resistance {
        mu: 0.0,
        theta_crit: 0.01,
        rolling_stiffness: Some(k_roll),
        rolling_friction: Some(mu_r),
        rolling_damping: Some(0.8),
        ..Resistance::default()
    });
    let r = sds.radius();
    for ah in [0.7, 1.0, 1.5] {
        assert_eq!(sds.rolling_stiffness(ah), k_roll * r);
        let s = ah * f64::sqrt(ah);
        let want = mu_r * sds.normal().pull_off_force() * (4.0 * (s * s - s) + 2.0).abs() * r;
        assert!((sds.rolling_limit(ah) - want).abs() < 1e-12 * want);
    }
    // The seed law is unchanged by default and differs from the constant spring.
    assert!(
        (seed.rolling_stiffness(1.0) - 4.0 * seed.normal().pull_off_force()).abs()
            < 1e-12 * seed.rolling_stiffness(1.0)
    );
    // Elastic rolling: couple k_roll R (R w dt k) per step, damping alpha_r sqrt(I* k_roll).
    let (om, dt) = (1e2, 1e-9);
    let r_loads = drive(&sds, Vector3::zeros(), Vector3::y() * om, 3, 0, dt, |l| (l.torque_i.y, l.rolling));
    let c = sds.normal().attached(kin(&sds, Vector3::zeros(), Vector3::zeros()).delta).unwrap();
    let eta = sds.eta_r_scale();
    assert!((eta - 0.8 * (sds.inertia() * k_roll).sqrt()).abs() < 1e-12 * eta);
    for (k, &(m, rl)) in r_loads.iter().enumerate() {
        let want = -(k_roll * r * r * om * dt * (k + 1) as f64 + eta * r * om);
        assert!((m - want).abs() < 1e-9 * want.abs(), "step {k}: {m} vs {want}");
        assert!(!rl && want.abs() < sds.rolling_limit(c.ah));
    }
}

#[test]
fn rolling_and_twisting_can_be_switched_off() {
    let full = law(Resistance { mu: 0.3, theta_crit: 0.01, ..Resistance::default() });
    let off = law(Resistance { mu: 0.3, theta_crit: 0.01, rolling: false, twisting: false, ..Resistance::default() });
    // Spin about y (rolling) and about z = n (twisting), no translation: the sliding
    // force alone remains, from the contact-point velocity of the spin about y.
    let w = Vector3::new(0.0, 1e2, 1e2);
    let k = kin(&full, Vector3::zeros(), w);
    let (mut h1, mut h2) = (ContactHistory::default(), ContactHistory::default());
    for _ in 0..5 {
        let a = evaluate(&full, &mut h1, &k, 1e-9).unwrap();
        let b = evaluate(&off, &mut h2, &k, 1e-9).unwrap();
        assert_eq!(a.force, b.force);
        // The sliding torque l_i n x F_t is all that is left.
        let ts = (Vector3::z() * k.lever_i).cross(&b.force);
        assert!(ts.norm() > 0.0 && (b.torque_i - ts).norm() <= 1e-12 * ts.norm());
        // The full law adds the rolling couple (along y) and the twisting couple (z).
        assert!((a.torque_i - b.torque_i).y.abs() > 0.0);
        assert!(a.torque_i.z.abs() > 0.0 && b.torque_i.z == 0.0);
    }
    assert_eq!(h2.roll, Vector3::zeros());
    assert_eq!(h2.twist, 0.0);
    assert_eq!(off.rolling_stiffness(1.0), 0.0);
    assert_eq!(off.rolling_limit(1.0), 0.0);
    assert_eq!(off.twisting_limit(1.0), 0.0);
}

#[test]
fn rolling_stiffness_factor_scales_the_rolling_spring_and_its_dashpot() {
    // k_R = c_R 4 F_C ah^(3/2), eta_R by c_R^(1/2); the limit is unchanged.
    let damped = Resistance { damping: Some(0.3), ..Resistance::default() };
    let base = law(damped);
    let c = 6.25;
    let scaled = law(Resistance { rolling_stiffness_factor: c, ..damped });
    for ah in [0.7, 1.0, 1.3] {
        assert!((scaled.rolling_stiffness(ah) / base.rolling_stiffness(ah) - c).abs() < 1e-12);
        assert_eq!(scaled.rolling_limit(ah), base.rolling_limit(ah));
    }
    assert!(base.eta_r_scale() > 0.0 && (scaled.eta_r_scale() / base.eta_r_scale() - c.sqrt()).abs() < 1e-12);
    // Pure rolling (w_j = -w_i, equal levers: no sliding, no twisting), one step from
    // rest with no rolling dashpot: the couple is k_R v_L dt, so it scales with c.
    let undamped =
        |c: f64| law(Resistance { rolling_stiffness_factor: c, rolling_damping: Some(0.0), ..Resistance::default() });
    let couple = |l: &ContactLaw| {
        let w = Vector3::new(0.3, 0.0, 0.0);
        let k = Kinematics { w_j: -w, ..kin(l, Vector3::zeros(), w) };
        evaluate(l, &mut ContactHistory::default(), &k, 1e-9).unwrap().torque_i.norm()
    };
    let (m1, mc) = (couple(&undamped(1.0)), couple(&undamped(c)));
    assert!(m1 > 0.0 && (mc / m1 - c).abs() < 1e-12, "{m1} {mc}");
    let bad = Resistance { rolling_stiffness_factor: 0.0, ..Resistance::default() };
    assert_eq!(bad.validate().unwrap_err().field, "rolling_stiffness_factor");
}
