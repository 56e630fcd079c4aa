//! Pair quantities of model.md §1: effective radius, mass, moduli, and the JKR
//! scales (pull-off force, zero-load contact radius, critical overlap).

use crate::error::{check, InvalidParam};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// A spherical particle's material and size (SI units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Particle {
    /// Radius `r` \[m\].
    pub radius: f64,
    /// Density `rho` [kg/m^3].
    pub density: f64,
    /// Young's modulus `E` \[Pa\].
    pub youngs: f64,
    /// Poisson ratio `s` \[-\], in (-1, 0.5).
    pub poisson: f64,
}

impl Particle {
    /// A checked particle. Errors name the field (`radius`, `density`, `youngs`, `poisson`).
    ///
    /// ```
    /// let p = jkrdem::contact::Particle::new(5e-6, 2500.0, 7e10, 0.17).unwrap();
    /// assert!((p.mass() - 2500.0 * 4.0 / 3.0 * std::f64::consts::PI * 125e-18).abs() < 1e-25);
    /// assert!(jkrdem::contact::Particle::new(-1.0, 2500.0, 7e10, 0.17).is_err());
    /// ```
    pub fn new(radius: f64, density: f64, youngs: f64, poisson: f64) -> Result<Self, InvalidParam> {
        Ok(Self {
            radius: check::positive("radius", radius)?,
            density: check::positive("density", density)?,
            youngs: check::positive("youngs", youngs)?,
            poisson: check::poisson("poisson", poisson)?,
        })
    }

    /// Mass `m = rho 4/3 pi r^3` \[kg\].
    pub fn mass(&self) -> f64 {
        self.density * 4.0 / 3.0 * PI * self.radius.powi(3)
    }

    /// Shear modulus `G = E / (2 (1 + s))` \[Pa\].
    pub fn shear(&self) -> f64 {
        self.youngs / (2.0 * (1.0 + self.poisson))
    }

    /// Moment of inertia of the solid sphere about a diameter, `I = (2/5) m r^2`
    /// \[kg m^2\] (computed `0.4 m r r`, the engine's order).
    ///
    /// ```
    /// let p = jkrdem::contact::Particle::new(5e-6, 2500.0, 7e10, 0.17).unwrap();
    /// assert!((p.inertia() / (2.0 / 5.0 * p.mass() * 25e-12) - 1.0).abs() < 1e-15);
    /// ```
    pub fn inertia(&self) -> f64 {
        sphere_inertia(self.mass(), self.radius)
    }
}

/// Moment of inertia `I = (2/5) m r^2` \[kg m^2\] of a solid sphere of mass `m` \[kg\]
/// and radius `r` \[m\], computed `0.4 m r r` ([`Particle::inertia`] of numbers that
/// are not a particle's, as a LAMMPS input's).
///
/// ```
/// assert_eq!(jkrdem::contact::pair::sphere_inertia(2.0, 3.0), 0.4 * 2.0 * 3.0 * 3.0);
/// ```
#[inline]
pub fn sphere_inertia(m: f64, r: f64) -> f64 {
    0.4 * m * r * r
}

/// What a particle hits in a two-body impact.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Partner {
    /// A flat wall that does not deform: its modulus terms drop out.
    RigidWall,
    /// A flat elastic wall of infinite mass.
    Wall {
        /// Young's modulus of the wall \[Pa\].
        youngs: f64,
        /// Poisson ratio of the wall \[-\].
        poisson: f64,
    },
    /// A second, identical particle (head-on impact; velocities are relative).
    Particle,
}

impl Partner {
    /// An elastic wall, checked (fields `wall_youngs`, `wall_poisson`).
    pub fn wall(youngs: f64, poisson: f64) -> Result<Self, InvalidParam> {
        Ok(Partner::Wall {
            youngs: check::positive("wall_youngs", youngs)?,
            poisson: check::poisson("wall_poisson", poisson)?,
        })
    }

    /// [`Partner::wall`], its errors naming the fields of a study-file section:
    /// `partner.youngs`, `partner.poisson`.
    ///
    /// ```
    /// let e = jkrdem::contact::Partner::wall_in("partner", -1.0, 0.3).unwrap_err();
    /// assert_eq!(e.field, "partner.youngs");
    /// ```
    pub fn wall_in(section: &str, youngs: f64, poisson: f64) -> Result<Self, InvalidParam> {
        Self::wall(youngs, poisson).map_err(|e| {
            let field = e.field.trim_start_matches("wall_").to_string();
            InvalidParam { field, ..e }.in_section(section)
        })
    }
}

/// Effective quantities of a contact pair, model.md §1 (SI units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pair {
    /// Effective radius `R = (1/r_i + 1/r_j)^-1` \[m\] (wall: `r_i`).
    pub radius: f64,
    /// Effective mass `m* = (1/m_i + 1/m_j)^-1` \[kg\] (wall: `m_i`).
    pub mass: f64,
    /// Effective modulus `1/E = (1-s_i^2)/E_i + (1-s_j^2)/E_j` \[Pa\].
    pub youngs: f64,
    /// Effective shear modulus `1/G = (2-s_i)/G_i + (2-s_j)/G_j` \[Pa\].
    pub shear: f64,
    /// Surface energy `gamma` of the pair [J/m^2] (work of adhesion `2 gamma`).
    pub surface_energy: f64,
}

impl Pair {
    /// The pair of two particles `i`, `j` with surface energy `gamma >= 0` [J/m^2]
    /// (`gamma = 0`: no adhesion, the Hertz limit, where `F_C = a0 = 0`; the laws that
    /// need adhesion refuse it themselves).
    ///
    /// ```
    /// use jkrdem::contact::{Pair, Particle};
    /// let p = Particle::new(5e-6, 2500.0, 7e10, 0.17).unwrap();
    /// let pair = Pair::particles(&p, &p, 0.05).unwrap();
    /// assert!((pair.radius - 2.5e-6).abs() < 1e-18);
    /// assert!((pair.youngs - 7e10 / (2.0 * (1.0 - 0.17f64.powi(2)))).abs() < 1.0);
    /// ```
    pub fn particles(i: &Particle, j: &Particle, gamma: f64) -> Result<Self, InvalidParam> {
        Ok(Self::particles_checked(i, j, check::non_negative("surface_energy", gamma)?))
    }

    /// [`Pair::particles`] of a surface energy already checked (`gamma >= 0`, finite):
    /// for the crate's layers that carry checked parameters down.
    pub(crate) fn particles_checked(i: &Particle, j: &Particle, gamma: f64) -> Self {
        Self {
            radius: 1.0 / (1.0 / i.radius + 1.0 / j.radius),
            mass: 1.0 / (1.0 / i.mass() + 1.0 / j.mass()),
            youngs: 1.0 / (compliance(i.youngs, i.poisson) + compliance(j.youngs, j.poisson)),
            shear: 1.0 / (shear_compliance(i) + shear_compliance(j)),
            surface_energy: gamma,
        }
    }

    /// The pair of particle `p` and a flat wall (`Partner::RigidWall` or `Partner::Wall`),
    /// or of two identical particles (`Partner::Particle`); `gamma >= 0` as in [`Pair::particles`].
    pub fn new(p: &Particle, partner: &Partner, gamma: f64) -> Result<Self, InvalidParam> {
        Ok(Self::new_checked(p, partner, check::non_negative("surface_energy", gamma)?))
    }

    /// [`Pair::new`] of a surface energy already checked (`gamma >= 0`, finite).
    pub(crate) fn new_checked(p: &Particle, partner: &Partner, gamma: f64) -> Self {
        let (c_wall, g_wall) = match *partner {
            Partner::Particle => return Self::particles_checked(p, p, gamma),
            Partner::RigidWall => (0.0, 0.0),
            Partner::Wall { youngs, poisson } => {
                let w = Particle { radius: 1.0, density: 1.0, youngs, poisson };
                (compliance(youngs, poisson), shear_compliance(&w))
            }
        };
        Self {
            radius: p.radius,
            mass: p.mass(),
            youngs: 1.0 / (compliance(p.youngs, p.poisson) + c_wall),
            shear: 1.0 / (shear_compliance(p) + g_wall),
            surface_energy: gamma,
        }
    }

    /// Pull-off force `F_C = 3 pi gamma R` \[N\].
    pub fn pull_off_force(&self) -> f64 {
        3.0 * PI * self.surface_energy * self.radius
    }

    /// Zero-load contact radius `a0 = (9 pi gamma R^2 / E)^(1/3)` \[m\].
    pub fn a0(&self) -> f64 {
        (9.0 * PI * self.surface_energy * self.radius * self.radius / self.youngs).cbrt()
    }

    /// Critical overlap `delta_C = a0^2 / (2 6^(1/3) R)` \[m\].
    pub fn critical_overlap(&self) -> f64 {
        let a0 = self.a0();
        a0 * a0 / (2.0 * 6f64.cbrt() * self.radius)
    }
}

/// Normal compliance `(1 - s^2) / E` [1/Pa].
fn compliance(e: f64, s: f64) -> f64 {
    (1.0 - s * s) / e
}

/// Shear compliance term `(2 - s) / G` [1/Pa].
fn shear_compliance(p: &Particle) -> f64 {
    (2.0 - p.poisson) / p.shear()
}

#[cfg(test)]
mod tests {
    use crate::contact::{Pair, Particle, Partner};
    use std::f64::consts::PI;

    /// Relative difference.
    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    fn two() -> (Particle, Particle) {
        (Particle::new(3e-6, 2500.0, 7e10, 0.17).unwrap(), Particle::new(5e-6, 1800.0, 2e9, 0.35).unwrap())
    }

    /// model.md §1, each formula written out again in another arrangement (a few
    /// roundings apart: relative 1e-12 leaves room for them and for nothing else).
    #[test]
    fn pair_quantities_are_the_closed_forms_of_model_md() {
        let (i, j) = two();
        let gamma = 0.04;
        let p = Pair::particles(&i, &j, gamma).unwrap();
        assert!(rel(p.radius, i.radius * j.radius / (i.radius + j.radius)) < 1e-12);
        let (mi, mj) = (2500.0 * 4.0 / 3.0 * PI * 27e-18, 1800.0 * 4.0 / 3.0 * PI * 125e-18);
        assert!(rel(i.mass(), mi) < 1e-12 && rel(j.mass(), mj) < 1e-12);
        assert!(rel(p.mass, mi * mj / (mi + mj)) < 1e-12);
        let e_star = 1.0 / ((1.0 - 0.17f64.powi(2)) / 7e10 + (1.0 - 0.35f64.powi(2)) / 2e9);
        assert!(rel(p.youngs, e_star) < 1e-12);
        let (gi, gj) = (7e10 / (2.0 * 1.17), 2e9 / (2.0 * 1.35));
        assert!(rel(i.shear(), gi) < 1e-12 && rel(j.shear(), gj) < 1e-12);
        assert!(rel(p.shear, 1.0 / ((2.0 - 0.17) / gi + (2.0 - 0.35) / gj)) < 1e-12);
        assert_eq!(p.surface_energy, gamma);
        // JKR scales: F_C = 3 pi gamma R, a0^3 = 9 pi gamma R^2 / E, delta_C = a0^2 / (2 6^(1/3) R).
        let r = p.radius;
        assert!(rel(p.pull_off_force(), 3.0 * PI * gamma * r) < 1e-12);
        assert!(rel(p.a0().powi(3), 9.0 * PI * gamma * r * r / e_star) < 1e-12);
        assert!(rel(p.critical_overlap(), p.a0().powi(2) / (2.0 * 6f64.powf(1.0 / 3.0) * r)) < 1e-12);
        // The identity the normal law relies on: E a0^3 / (3 R) = F_C.
        assert!(rel(p.youngs * p.a0().powi(3) / (3.0 * r), p.pull_off_force()) < 1e-12);
    }

    #[test]
    fn the_pair_does_not_depend_on_the_order_of_its_particles() {
        let (i, j) = two();
        let (a, b) = (Pair::particles(&i, &j, 0.1).unwrap(), Pair::particles(&j, &i, 0.1).unwrap());
        for (x, y) in [(a.radius, b.radius), (a.mass, b.mass), (a.youngs, b.youngs), (a.shear, b.shear)] {
            assert!(rel(x, y) < 1e-15, "{x} {y}");
        }
    }

    /// Wall: infinite radius and mass (`R = r`, `m* = m`); a rigid wall drops its
    /// compliance, an elastic one adds its own; `Partner::Particle` is the identical pair.
    #[test]
    fn wall_pairs_take_the_particle_radius_and_mass() {
        let (p, _) = two();
        let rigid = Pair::new(&p, &Partner::RigidWall, 0.05).unwrap();
        assert!(rigid.radius == p.radius && rel(rigid.mass, p.mass()) < 1e-15);
        assert!(rel(rigid.youngs, 7e10 / (1.0 - 0.17f64.powi(2))) < 1e-12);
        assert!(rel(rigid.shear, p.shear() / (2.0 - 0.17)) < 1e-12);
        let wall = Pair::new(&p, &Partner::wall(2e11, 0.3).unwrap(), 0.05).unwrap();
        assert!(wall.radius == p.radius && rel(wall.mass, p.mass()) < 1e-15);
        assert!(rel(wall.youngs, 1.0 / ((1.0 - 0.17f64.powi(2)) / 7e10 + (1.0 - 0.09) / 2e11)) < 1e-12);
        let g_wall = 2e11 / (2.0 * 1.3);
        assert!(rel(wall.shear, 1.0 / ((2.0 - 0.17) / p.shear() + (2.0 - 0.3) / g_wall)) < 1e-12);
        assert!(wall.youngs < rigid.youngs && wall.shear < rigid.shear);
        // (Fields to an ulp, not bits: `powi` in `mass()` may be constant-folded in one
        // call and not the other, and LLVM's folding need not round as `x * x * x` does.)
        let (a, b) = (Pair::new(&p, &Partner::Particle, 0.05).unwrap(), Pair::particles(&p, &p, 0.05).unwrap());
        for (x, y) in [(a.radius, b.radius), (a.mass, b.mass), (a.youngs, b.youngs), (a.shear, b.shear)] {
            assert!(rel(x, y) < 1e-15);
        }
        // Equal spheres: R = r / 2, m* = m / 2, E* = E / (2 (1 - s^2)).
        let same = Pair::particles(&p, &p, 0.05).unwrap();
        assert!(rel(same.radius, p.radius / 2.0) < 1e-15 && rel(same.mass, p.mass() / 2.0) < 1e-15);
        assert!(rel(same.youngs, rigid.youngs / 2.0) < 1e-15);
    }

    #[test]
    fn no_adhesion_has_no_pull_off_force_and_negative_surface_energy_is_refused() {
        let (i, j) = two();
        let p = Pair::particles(&i, &j, 0.0).unwrap();
        assert_eq!((p.pull_off_force(), p.a0(), p.critical_overlap()), (0.0, 0.0, 0.0));
        assert_eq!(Pair::particles(&i, &j, -1e-3).unwrap_err().field, "surface_energy");
        assert_eq!(Pair::new(&i, &Partner::RigidWall, f64::NAN).unwrap_err().field, "surface_energy");
        for (bad, field) in [
            (Particle::new(0.0, 1.0, 1.0, 0.2), "radius"),
            (Particle::new(1.0, -1.0, 1.0, 0.2), "density"),
            (Particle::new(1.0, 1.0, f64::INFINITY, 0.2), "youngs"),
            (Particle::new(1.0, 1.0, 1.0, 0.5), "poisson"),
            (Particle::new(1.0, 1.0, 1.0, -1.0), "poisson"),
        ] {
            assert_eq!(bad.unwrap_err().field, field);
        }
        assert_eq!(Partner::wall(1e9, 0.7).unwrap_err().field, "wall_poisson");
        assert_eq!(Partner::wall_in("partner", 1e9, 0.7).unwrap_err().field, "partner.poisson");
    }

    /// `I = (2/5) m r^2` of a solid sphere, written out as `(8/15) pi rho r^5`, and the
    /// bits of the expression the engine and the scenes used before (`0.4 m r r`).
    #[test]
    fn inertia_is_two_fifths_m_r_squared() {
        let (i, j) = two();
        for p in [i, j] {
            let closed = 8.0 / 15.0 * PI * p.density * p.radius.powi(5);
            assert!(rel(p.inertia(), closed) < 1e-12);
            assert_eq!(p.inertia(), 0.4 * p.mass() * p.radius * p.radius);
        }
        assert!(rel(j.inertia() / i.inertia(), (1800.0 / 2500.0) * (5.0f64 / 3.0).powi(5)) < 1e-12);
    }
}
