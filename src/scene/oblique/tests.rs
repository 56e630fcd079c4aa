//! The oblique scene against closed forms, references and conservation laws
//! (docs/oblique.md).

use super::*;
use crate::contact::full::Kinematics;
use crate::contact::jkr::X_SNAP;
use crate::contact::ContactHistory;
use nalgebra::Vector3;

fn alumina() -> (Particle, Partner) {
    (Particle::new(2.5e-3, 4000.0, 3.8e11, 0.23).unwrap(), Partner::Wall { youngs: 7e10, poisson: 0.25 })
}

#[test]
fn normal_incidence_is_the_normal_impact_bit_for_bit() {
    let p = Particle::new(5e-6, 2500.0, 7e10, 0.17).unwrap();
    let partners = [Partner::RigidWall, Partner::Particle, Partner::Wall { youngs: 2e11, poisson: 0.29 }];
    let cases = [(BreakRule::Marshall, 0.05), (BreakRule::Lammps, 0.05), (BreakRule::Marshall, 0.0)];
    for (rule, gamma, partner) in cases.into_iter().flat_map(|(r, g)| partners.map(|p| (r, g, p))) {
        let m = ObliqueModel::new(p, partner, gamma, Damping::Restitution(0.8), rule, &Resistance::default()).unwrap();
        for v in [0.02, 0.05, 0.3, 3.0] {
            let o = m.impact(v, 0.0, 0.0, &Integrator::default()).unwrap();
            let n = m.normal.impact(v, &Integrator::default()).unwrap();
            assert_eq!(o.normal, n);
            assert_eq!((o.v_t_out, o.spin_out, o.partner_spin_out), (0.0, 0.0, 0.0));
        }
    }
}

/// Gross sliding throughout (no adhesion, tan(angle) > (7/2) mu (1 + e_n)): the
/// tangential impulse is `mu` times the elastic normal impulse, which for a
/// non-adhesive contact is the whole normal impulse `m v_n (1 + e_n)` (the dashpot's
/// impulse `int eta(delta) d delta` vanishes over a path that returns to
/// `delta = 0`): `u_out = u_in - mu (1 + e_n) v_n`, `w_out = w_in + (5/2) mu (1 + e_n)
/// v_n / r` (lever `r`, to `delta_max / r`; the quadrature of the impulse over the
/// normal steps to 1e-3), `beta = -(1 - (7/2) mu (1 + e_n) v_n / v_s,in)`.
#[test]
fn gross_sliding_follows_the_impulse_closed_form() {
    let (p, w) = alumina();
    let res = Resistance { mu: 0.092, rolling: false, twisting: false, ..Resistance::default() };
    let m = ObliqueModel::new(p, w, 1e-9, Damping::Restitution(0.98), BreakRule::Marshall, &res).unwrap();
    for a in [40.0f64, 45.0, 60.0, 70.0] {
        let (s, c) = a.to_radians().sin_cos();
        let (vn, vt) = (3.9 * c, 3.9 * s);
        let i = m.impact(vn, vt, 0.0, &Integrator::default()).unwrap();
        assert_eq!(i.regime, Regime::Sliding, "{a} deg");
        let j = 0.092 * (1.0 + i.normal.e) * vn;
        let du = (vt - i.v_t_out) / j;
        let dw = i.spin_out * p.radius / (2.5 * j);
        let lever = i.normal.max_overlap / p.radius;
        assert!((du - 1.0).abs() < 1e-3, "{a} deg: tangential impulse / closed form = {du}");
        // the spin: the lever r - delta (to delta_max / r) and the impulse's quadrature (1e-3)
        assert!((dw - 1.0).abs() < lever + 1e-3, "{a} deg: spin / closed form = {dw} (delta_max / r = {lever})");
        // beta carries the spin's error (2.5 j / v_t times delta_max / r + 1e-3) and
        // the impulse's (j / v_t times 1e-3).
        let beta = -(1.0 - 3.5 * j / vt);
        let tol = 2.5 * j / vt * (lever + 1e-3) + j / vt * 1e-3;
        assert!((i.beta - beta).abs() < tol, "{a} deg: beta {} vs {beta} (allowed {tol:.2e})", i.beta);
    }
}

/// The tangential restitution converges with the normal step: the least-squares
/// order over h = 0.2 ... 0.025 against h = 0.0015625 is at least 1 (Verlet is second
/// order between the stick-slip switches, which are not located: first order there).
/// Without the tangential dashpot, or with it and `slip_rule = total`; with the
/// dashpot and the default `spring` rule it does not converge for weakly adhesive
/// contacts (docs/oblique.md, "A finding").
#[test]
fn the_tangential_restitution_converges_with_the_step() {
    let (p, w) = alumina();
    let no_dashpot = Resistance { mu: 0.092, damping: Some(0.0), ..Resistance::default() };
    let total = Resistance { mu: 0.092, slip_rule: crate::contact::SlipRule::Total, ..Resistance::default() };
    for (res, a) in [5.0f64, 10.0, 20.0, 45.0].iter().flat_map(|&a| [(no_dashpot, a), (total, a)]) {
        let m = ObliqueModel::new(p, w, 1e-9, Damping::Restitution(0.98), BreakRule::Marshall, &res).unwrap();
        let (s, c) = a.to_radians().sin_cos();
        let e = |h: f64| m.impact(3.9 * c, 3.9 * s, 0.0, &Integrator::with_step(h).unwrap()).unwrap().e_t;
        let reference = e(0.0015625);
        let pts: Vec<(f64, f64)> =
            [0.2, 0.1, 0.05, 0.025].iter().map(|&h: &f64| (h.ln(), (e(h) - reference).abs().max(1e-15).ln())).collect();
        let n = pts.len() as f64;
        let (mx, my) = (pts.iter().map(|p| p.0).sum::<f64>() / n, pts.iter().map(|p| p.1).sum::<f64>() / n);
        let order = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>()
            / pts.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
        assert!(order >= 1.0, "{a} deg, {:?}: order {order}", res.slip_rule);
    }
}

#[test]
fn an_impact_never_gains_energy_beyond_the_normal_integration_error() {
    // Without the tangential dashpot, or with it and slip_rule = total (see
    // docs/oblique.md, "A finding"), at the default and a 16 times finer step.
    let (p, w) = alumina();
    let no_dashpot = Resistance { mu: 0.092, damping: Some(0.0), ..Resistance::default() };
    let total = Resistance { mu: 0.092, slip_rule: crate::contact::SlipRule::Total, ..Resistance::default() };
    for (e, h, res) in [
        (0.98, 0.2, no_dashpot),
        (1.0, 0.2, no_dashpot),
        (1.0, 0.0125, no_dashpot),
        (0.98, 0.2, total),
        (0.98, 0.0125, total),
    ] {
        let m = ObliqueModel::new(p, w, 1e-9, Damping::Restitution(e), BreakRule::Marshall, &res).unwrap();
        for a in (0..45).map(|k| 2.0 * k as f64) {
            let (s, c) = a.to_radians().sin_cos();
            for spin in [0.0, 500.0, -500.0] {
                let i = m.impact(3.9 * c, 3.9 * s, spin, &Integrator::with_step(h).unwrap()).unwrap();
                let ke = |vn: f64, vt: f64, w: f64| 0.5 * p.mass() * (vn * vn + vt * vt) + 0.5 * m.law.inertia * w * w;
                let (before, after) = (ke(3.9 * c, 3.9 * s, spin), ke(i.normal.v_out, i.v_t_out, i.spin_out));
                // The normal integration's own error is below 1e-5 in e (docs/impact.md).
                assert!(after <= before * (1.0 + 2e-5), "{a} deg, spin {spin}: {after} > {before}");
            }
        }
    }
}

/// The same two-particle impact in the lab frame, written here from the packing
/// engine's pieces only: two bodies in 3D, the pair geometry of
/// `Kinematics::of_pair` (the normal turns, the springs are rotated onto the tangent
/// plane by the law), velocity Verlet at a fixed step `dt` \[s\]. Returns
/// `(e_n, u_out / u_in, w_i, w_j, turn)` in the frame of the line of centres at
/// separation, and the angle it turned.
fn lab_frame_pair(m: &ObliqueModel, v_n: f64, v_t: f64, spins: (f64, f64), dt: f64) -> (f64, f64, f64, f64, f64) {
    use crate::contact::full::evaluate;
    let (r, mass, inertia) = (m.normal.particle.radius, m.normal.particle.mass(), m.inertia);
    let (mut pi, mut pj) = (Vector3::new(0.0, 0.0, 2.0 * r), Vector3::zeros());
    let (mut vi, mut vj) = (Vector3::new(0.5 * v_t, 0.0, -0.5 * v_n), Vector3::new(-0.5 * v_t, 0.0, 0.5 * v_n));
    let (mut wi, mut wj) = (Vector3::new(0.0, spins.0, 0.0), Vector3::new(0.0, spins.1, 0.0));
    // First touch: snap-in with adhesion, x = 0 without.
    let x0 = if m.law.normal.adhesive { X_SNAP } else { 0.0 };
    let mut hist = ContactHistory { x: x0, ..ContactHistory::default() };
    let load = |hist: &mut ContactHistory, pi: Vector3<f64>, pj: Vector3<f64>, v, w, dt| {
        let d: Vector3<f64> = pj - pi;
        evaluate(&m.law, hist, &Kinematics::of_pair(d, d.norm_squared(), (r, r), v, w), dt)
    };
    let mut l = load(&mut hist, pi, pj, (vi, vj), (wi, wj), 0.0).unwrap();
    loop {
        vi += 0.5 * dt * l.force / mass;
        vj -= 0.5 * dt * l.force / mass;
        wi += 0.5 * dt * l.torque_i / inertia;
        wj += 0.5 * dt * l.torque_j / inertia;
        pi += dt * vi;
        pj += dt * vj;
        match load(&mut hist, pi, pj, (vi, vj), (wi, wj), dt) {
            Some(next) => l = next,
            None => break,
        }
        vi += 0.5 * dt * l.force / mass;
        vj -= 0.5 * dt * l.force / mass;
        wi += 0.5 * dt * l.torque_i / inertia;
        wj += 0.5 * dt * l.torque_j / inertia;
    }
    let n = (pi - pj).normalize();
    let t = Vector3::new(n.z, 0.0, -n.x);
    let dv = vi - vj;
    (dv.dot(&n) / v_n, dv.dot(&t) / v_t, wi.y, wj.y, n.x.atan2(n.z))
}

/// Two alumina spheres, no adhesion (gamma = 1e-9 on the JKR path, and 0 on the
/// Hertz path), 5-70 degrees: the turning-frame scene against the lab-frame reference
/// (`dt = 0.25 ns`, about 80,000 steps in contact). At the default step and at
/// h = 0.0125; spins relative to the gross-sliding spin `(5/4) mu (1 + e_n) v_n / r`.
/// The total angular momentum `m* rho u + I (w_i + w_j)` (rho at touch `2 r`, at
/// separation `2 r - delta_break`) is kept.
#[test]
fn two_particles_match_the_lab_frame_and_keep_the_angular_momentum() {
    for gamma in [1e-9, 0.0] {
        two_particles_at(gamma);
    }
}

fn two_particles_at(gamma: f64) {
    let (p, _) = alumina();
    let total = Resistance { mu: 0.092, slip_rule: crate::contact::SlipRule::Total, ..Resistance::default() };
    let m = ObliqueModel::new(p, Partner::Particle, gamma, Damping::Restitution(0.98), BreakRule::Marshall, &total)
        .unwrap();
    let r = p.radius;
    let rho_out = 2.0 * r - m.law.normal.break_overlap();
    for (a, spins) in [(5.0f64, (0.0, 0.0)), (20.0, (0.0, 0.0)), (45.0, (0.0, 0.0)), (70.0, (300.0, -200.0))] {
        let (s, c) = a.to_radians().sin_cos();
        let (vn, vt) = (3.9 * c, 3.9 * s);
        let (en, et, wi, wj, turn) = lab_frame_pair(&m, vn, vt, spins, 2.5e-10);
        let w_scale = 1.25 * 0.092 * 1.98 * vn / r;
        // (step, e_n, e_t, spin / w_scale, angular momentum) allowances
        for (h, tol_n, tol_t, tol_w, tol_l) in [(0.2, 1e-5, 5e-3, 4e-3, 1e-4), (0.0125, 1e-6, 2e-4, 2e-4, 1e-5)] {
            let i = m.impact_spins(vn, vt, spins, &Integrator::with_step(h).unwrap()).unwrap();
            let l_in = m.law.mass * 2.0 * r * vt + m.inertia * (spins.0 + spins.1);
            let l_out = m.law.mass * rho_out * i.v_t_out + m.inertia * (i.spin_out + i.partner_spin_out);
            let errs = [
                (i.normal.e - en).abs() / tol_n,
                (i.e_t - et).abs() / tol_t,
                (i.spin_out - wi).abs().max((i.partner_spin_out - wj).abs()) / w_scale / tol_w,
                (l_out / l_in - 1.0).abs() / tol_l,
                (i.turn - turn).abs() / (tol_t * turn.abs()),
            ];
            assert!(
                errs.iter().all(|&e| e < 1.0),
                "gamma {gamma}, {a} deg, h = {h}: errors / allowances (e_n, e_t, spin, L, turn) {errs:?}"
            );
        }
    }
}

/// Without the turning frame's terms the same impacts miss the lab-frame reference:
/// the terms are needed (alumina, 40 degrees, h = 0.0125: e_t off by 5.7e-4 without
/// them, by less than 5e-5 with).
#[test]
fn the_turning_frame_terms_matter() {
    let (p, _) = alumina();
    let total = Resistance { mu: 0.092, slip_rule: crate::contact::SlipRule::Total, ..Resistance::default() };
    let m =
        ObliqueModel::new(p, Partner::Particle, 1e-9, Damping::Restitution(0.98), BreakRule::Marshall, &total).unwrap();
    let (s, c) = 40f64.to_radians().sin_cos();
    let (_, et, _, _, _) = lab_frame_pair(&m, 3.9 * c, 3.9 * s, (0.0, 0.0), 2.5e-10);
    let integ = Integrator::with_step(0.0125).unwrap();
    let with = m.impact(3.9 * c, 3.9 * s, 0.0, &integ).unwrap().e_t;
    // The same hook with the frame held still (centres infinitely far apart).
    let without = {
        let mut t = Tangential {
            centres: f64::INFINITY,
            ..Tangential::new(&m, Scales::of(&m.normal, &m.law, 3.9 * c), 3.9 * s, (0.0, 0.0))
        };
        t.loads(X_SNAP, 3.9 * c / m.normal.velocity_scale, 0.0);
        scaled_impact_with(m.normal.alpha, m.normal.rule, 3.9 * c / m.normal.velocity_scale, &integ, &mut t).unwrap();
        t.u / (3.9 * s)
    };
    assert!((with - et).abs() < 5e-5, "with the terms: {with} vs {et}");
    assert!((without - et).abs() > 4e-4, "without the terms: {without} vs {et}");
}

/// Two adhesive 5 um silica spheres, 0.005-2 m/s (below and above the sticking
/// velocity), 0-85 degrees: every impact ends (stuck or apart, none runs to the
/// step cap), and none gains energy, counting the spins and the stored adhesion
/// (the kinetic energy at separation, or of a stuck pair at the proof of sticking,
/// is at most the incident one).
#[test]
fn adhesive_pairs_end_and_gain_no_energy() {
    let p = Particle::new(5e-6, 2500.0, 7e10, 0.17).unwrap();
    let res = Resistance { mu: 0.3, slip_rule: crate::contact::SlipRule::Total, ..Resistance::default() };
    let m =
        ObliqueModel::new(p, Partner::Particle, 0.05, Damping::Restitution(0.9), BreakRule::Marshall, &res).unwrap();
    let ke = |vn: f64, vt: f64, wi: f64, wj: f64| {
        0.5 * m.law.mass * (vn * vn + vt * vt) + 0.5 * m.inertia * (wi * wi + wj * wj)
    };
    let (mut stuck, mut apart) = (0, 0);
    for v in [0.005, 0.02, 0.1, 0.5, 2.0] {
        for a in [0.0f64, 10.0, 30.0, 60.0, 85.0] {
            let (s, c) = a.to_radians().sin_cos();
            let i = m.impact_spins(v * c, v * s, (0.0, 0.0), &Integrator::default()).unwrap();
            let after = ke(i.normal.v_out, i.v_t_out, i.spin_out, i.partner_spin_out);
            assert!(after <= ke(v * c, v * s, 0.0, 0.0) * (1.0 + 2e-5), "{v} m/s, {a} deg: energy gained");
            if i.normal.stuck {
                stuck += 1;
            } else {
                apart += 1;
            }
        }
    }
    assert!(stuck > 0 && apart > 0, "stuck {stuck}, apart {apart}");
}

/// An undamped constant rolling spring returns its energy: at normal incidence with
/// spin and no friction (adhesive silica on a rigid wall, rebounding), the spin's
/// energy at separation plus the spring's `k_roll |zeta|^2 / 2` is the incident spin
/// energy (the spin's equation `I dw/dt = -k_roll R zeta`, `d zeta/dt = R w`) to the
/// integration error, which falls at second order; with the rolling dashpot on,
/// energy is lost. (The seed's spring `4 F_C ah^(3/2)`
/// changes with the contact and is not conservative by construction.)
#[test]
fn an_undamped_rolling_spring_returns_its_energy() {
    let p = Particle::new(5e-6, 2500.0, 7e10, 0.17).unwrap();
    let k_roll = 5e3;
    let run = |damping: f64, h: f64| {
        let res = Resistance {
            mu: 0.0,
            theta_crit: 1e3,
            damping: Some(0.0),
            rolling_damping: Some(damping),
            rolling_stiffness: Some(k_roll),
            ..Resistance::default()
        };
        let m = ObliqueModel::new(p, Partner::RigidWall, 0.05, Damping::Alpha(0.0), BreakRule::Marshall, &res).unwrap();
        let n = &m.normal;
        let (v, w0) = (0.5, 2e5);
        let mut hook = Tangential::new(&m, Scales::of(n, &m.law, v), 0.0, (w0, 0.0));
        hook.loads(X_SNAP, v / n.velocity_scale, 0.0);
        let integ = Integrator::with_step(h).unwrap();
        let s = scaled_impact_with(n.alpha, n.rule, v / n.velocity_scale, &integ, &mut hook).unwrap();
        assert!(!s.stuck);
        let e_in = 0.5 * m.inertia * w0 * w0;
        let stored = 0.5 * k_roll * hook.hist.roll * hook.hist.roll;
        // the spin did turn: the spring matters here
        assert!((hook.w_i - w0).abs() > 0.05 * w0, "{} vs {w0}", hook.w_i);
        (0.5 * m.inertia * hook.w_i * hook.w_i + stored) / e_in
    };
    // The balance closes as the step shrinks, at second order (Verlet): measured
    // 4.8e-4 at the default step, 7.0e-7 at h = 0.0125.
    let errs: Vec<f64> = [0.2, 0.1, 0.05, 0.025, 0.0125].iter().map(|&h| (run(0.0, h) - 1.0).abs()).collect();
    assert!(errs[0] < 1e-3 && errs[4] < 2e-6, "{errs:?}");
    for w in errs.windows(2) {
        assert!(w[1] < w[0] / 3.5, "halving the step: {errs:?}");
    }
    let damped = run(0.3, 0.2);
    assert!(damped < 1.0 - 1e-2, "damped: energy out / in = {damped}");
}
