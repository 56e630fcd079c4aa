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
        let gamma = check::non_negative("surface_energy", gamma)?;
        Ok(Self {
            radius: 1.0 / (1.0 / i.radius + 1.0 / j.radius),
            mass: 1.0 / (1.0 / i.mass() + 1.0 / j.mass()),
            youngs: 1.0 / (compliance(i.youngs, i.poisson) + compliance(j.youngs, j.poisson)),
            shear: 1.0 / (shear_compliance(i) + shear_compliance(j)),
            surface_energy: gamma,
        })
    }

    /// The pair of particle `p` and a flat wall (`Partner::RigidWall` or `Partner::Wall`),
    /// or of two identical particles (`Partner::Particle`); `gamma >= 0` as in [`Pair::particles`].
    pub fn new(p: &Particle, partner: &Partner, gamma: f64) -> Result<Self, InvalidParam> {
        let gamma = check::non_negative("surface_energy", gamma)?;
        let (c_wall, g_wall) = match *partner {
            Partner::Particle => return Self::particles(p, p, gamma),
            Partner::RigidWall => (0.0, 0.0),
            Partner::Wall { youngs, poisson } => {
                let w = Particle { radius: 1.0, density: 1.0, youngs, poisson };
                (compliance(youngs, poisson), shear_compliance(&w))
            }
        };
        Ok(Self {
            radius: p.radius,
            mass: p.mass(),
            youngs: 1.0 / (compliance(p.youngs, p.poisson) + c_wall),
            shear: 1.0 / (shear_compliance(p) + g_wall),
            surface_energy: gamma,
        })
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
