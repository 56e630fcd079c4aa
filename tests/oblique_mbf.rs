//! The Maw, Barber & Fawcett (1976) regime: elastic, non-adhesive oblique impacts with
//! Hertz-Mindlin micro-slip, in MBF's normalised angles (docs/oblique.md, "Maw, Barber
//! and Fawcett").
//!
//! The reference is written here, from the equations, without the library's law: a
//! sphere on a flat elastic plate, Hertz normal force `F_n = (4/3) E* R^(1/2) delta^(3/2)`,
//! the no-slip Mindlin spring `F_t = -8 G* a xi` on the elastic tangential displacement
//! `xi` (`a = (R delta)^(1/2)`), the Coulomb limit `mu F_n` (the spring reset to the
//! limit when exceeded), no damping, the lever `r - delta`; classical RK4 at 400,000
//! steps per contact. MBF's normalisation: `Psi_1 = (kappa / mu) v_s,in / v_n,in`,
//! `Psi_2 = (kappa / mu) v_s,out / v_n,in`, with `kappa = k_t / k_n = 4 G* / E*` (the
//! tangential over the normal tangent stiffness, `2 (1 - nu) / (2 - nu)` for one
//! material) and `chi = kappa (1 + m r^2 / I) / 2`; in gross sliding `Psi_2 = Psi_1 - 4 chi`.

use jkrdem::contact::{BreakRule, Damping, Particle, Partner, Resistance};
use jkrdem::scene::impact::Integrator;
use jkrdem::scene::oblique::ObliqueModel;

/// The alumina sphere on glass (d = 5 mm), elastic (e_n = 1), mu = 0.092.
struct Case {
    r: f64,
    m: f64,
    inertia: f64,
    e_star: f64,
    g_star: f64,
    mu: f64,
}

fn case() -> Case {
    let (r, rho, e1, n1, e2, n2) = (2.5e-3, 4000.0, 3.8e11, 0.23, 7e10, 0.25);
    let m = rho * 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
    let e_star = 1.0 / ((1.0 - n1 * n1) / e1 + (1.0 - n2 * n2) / e2);
    let g_star = 1.0 / (2.0 * (2.0 - n1) * (1.0 + n1) / e1 + 2.0 * (2.0 - n2) * (1.0 + n2) / e2);
    Case { r, m, inertia: 0.4 * m * r * r, e_star, g_star, mu: 0.092 }
}

impl Case {
    fn kappa(&self) -> f64 {
        4.0 * self.g_star / self.e_star
    }
    fn chi(&self) -> f64 {
        0.5 * self.kappa() * (1.0 + self.m * self.r * self.r / self.inertia)
    }

    /// The reference impact at `(v_n, v_t)` \[m/s\], no spin: `v_s,out / v_n,in`.
    fn reference(&self, v_n: f64, v_t: f64) -> f64 {
        let k_n = 4.0 / 3.0 * self.e_star * self.r.sqrt();
        // Hertz contact time 2.87 (m^2 / (R E*^2 v))^(1/5), with a margin.
        let t_c = 2.87 * (self.m * self.m / (self.r * self.e_star * self.e_star * v_n)).powf(0.2);
        let dt = t_c / 400_000.0;
        // State: overlap, its rate, u, w, xi.
        type S = [f64; 5];
        let rhs = |s: &S| -> S {
            let d = s[0].max(0.0);
            let f_n = k_n * d * d.sqrt();
            let k_t = 8.0 * self.g_star * (self.r * d).sqrt();
            let lever = self.r - d;
            let f_t = (-k_t * s[4]).clamp(-self.mu * f_n, self.mu * f_n);
            let slip = s[2] - lever * s[3];
            [s[1], -f_n / self.m, f_t / self.m, -lever * f_t / self.inertia, slip]
        };
        let mut s: S = [0.0, v_n, v_t, 0.0, 0.0];
        loop {
            let add = |a: &S, k: &S, h: f64| -> S { std::array::from_fn(|i| a[i] + h * k[i]) };
            let k1 = rhs(&s);
            let k2 = rhs(&add(&s, &k1, 0.5 * dt));
            let k3 = rhs(&add(&s, &k2, 0.5 * dt));
            let k4 = rhs(&add(&s, &k3, dt));
            let next: S = std::array::from_fn(|i| s[i] + dt / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]));
            // The slider: at the limit the spring is reset to limit / k_t.
            let d = next[0].max(0.0);
            let (f_n, k_t) = (k_n * d * d.sqrt(), 8.0 * self.g_star * (self.r * d).sqrt());
            let mut n = next;
            if k_t > 0.0 && (k_t * n[4]).abs() > self.mu * f_n {
                n[4] = n[4].signum() * self.mu * f_n / k_t;
            }
            if n[0] <= 0.0 && n[1] < 0.0 {
                return (n[2] - self.r * n[3]) / v_n;
            }
            s = n;
        }
    }
}

/// `(Psi_1, Psi_2)` of jkrdem's scene at the given step, the same impacts.
fn scene(c: &Case, angles: &[f64], step: f64) -> Vec<(f64, f64)> {
    let p = Particle::new(c.r, 4000.0, 3.8e11, 0.23).unwrap();
    let res = Resistance { mu: c.mu, damping: Some(0.0), rolling: false, twisting: false, ..Resistance::default() };
    let m = ObliqueModel::new(
        p,
        Partner::Wall { youngs: 7e10, poisson: 0.25 },
        1e-9,
        Damping::Alpha(0.0),
        BreakRule::Marshall,
        &res,
    )
    .unwrap();
    assert!((m.normal.pair.shear / c.g_star - 1.0).abs() < 1e-12, "the pair's G* is MBF's");
    let q = c.kappa() / c.mu;
    m.sweep(3.9, angles, 0.0, &Integrator::with_step(step).unwrap())
        .unwrap()
        .iter()
        .map(|i| {
            let slip_out = i.v_t_out - c.r * i.spin_out;
            (q * i.v_t / i.v_n, q * slip_out / i.v_n)
        })
        .collect()
}

/// Angles whose `Psi_1` spans 0.1-10 (stick, micro-slip, gross sliding).
fn angles(c: &Case) -> Vec<f64> {
    let q = c.kappa() / c.mu;
    [0.1, 0.3, 0.6, 1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0]
        .iter()
        .map(|psi: &f64| (psi / q).atan().to_degrees())
        .collect()
}

#[test]
fn the_scene_follows_the_reference_over_the_whole_mbf_curve() {
    let c = case();
    let a = angles(&c);
    let fine = scene(&c, &a, 0.0125);
    let default = scene(&c, &a, 0.2);
    let q = c.kappa() / c.mu;
    for ((&angle, f), d) in a.iter().zip(&fine).zip(&default) {
        let (vn, vt) = (3.9 * angle.to_radians().cos(), 3.9 * angle.to_radians().sin());
        let psi2 = q * c.reference(vn, vt);
        // Psi_2 is of order 1-10; the scene's levers and break differ from the
        // reference's by delta_max / r (about 1e-3) and the adhesion (1e-9 J/m^2).
        assert!((f.1 - psi2).abs() < 2e-3 * (1.0 + psi2.abs()), "Psi_1 {:.2}: h = 0.0125 {} vs {psi2}", f.0, f.1);
        assert!((d.1 - psi2).abs() < 2e-2 * (1.0 + psi2.abs()), "Psi_1 {:.2}: h = 0.2 {} vs {psi2}", d.0, d.1);
    }
}

#[test]
fn the_mbf_curve_has_its_shape() {
    let c = case();
    let a = angles(&c);
    let pts = scene(&c, &a, 0.0125);
    let four_chi = 4.0 * c.chi();
    // Pure stick as Psi_1 -> 0: Psi_2 / Psi_1 tends to a constant of chi alone (the
    // tangential oscillation of the stuck contact point over one contact).
    let ratio = |i: usize| pts[i].1 / pts[i].0;
    assert!((ratio(0) - ratio(1)).abs() < 0.02 * ratio(0).abs(), "{} {}", ratio(0), ratio(1));
    // Micro-slip in between: the contact point's slip reverses (Psi_2 < 0), which
    // rigid-body theory (stick or slide) cannot give, with its deepest point below -1.
    let lowest = pts.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    assert!(lowest < -1.0, "{pts:?}");
    assert!(pts.iter().any(|p| p.0 < four_chi && p.1 < 0.0) && pts[0].1 > 0.0, "{pts:?}");
    // Gross sliding above Psi_1 = 4 chi: Psi_2 = Psi_1 - 4 chi, to the spin's lever
    // (the couple's arm is r - delta: Psi_2 is higher by up to 5 kappa delta_max / r).
    // delta_max at 3.9 m/s normal (Hertz), a bound for every impact here.
    let d_max = (15.0 * c.m * 3.9f64.powi(2) / (16.0 * c.e_star * c.r.sqrt())).powf(0.4);
    let lever = 5.0 * c.kappa() * d_max / c.r;
    for &(p1, p2) in pts.iter().filter(|p| p.0 >= four_chi + 1.0) {
        let d = p2 - (p1 - four_chi);
        assert!(d > 0.0 && d < lever, "Psi_1 {p1}: {p2} vs {} (lever allowance {lever})", p1 - four_chi);
    }
    // And never below the sliding line: friction cannot do more than slide.
    for &(p1, p2) in &pts {
        assert!(p2 >= p1 - four_chi, "Psi_1 {p1}: {p2} below {}", p1 - four_chi);
    }
}
