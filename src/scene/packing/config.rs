//! The deposition scene's parameters: what one packing run needs, in SI units, with
//! the checks and the derived time scales (model.md §4, §7). The study files'
//! sections (`[particle]`, `[partner]`, `[contact]`, `[deposition]`, `[run]`,
//! `[structure]`) are read by [`crate::study`] and turned into a [`PackingConfig`].

use crate::contact::reduction::MaterialSet;
use crate::contact::{BreakRule, Damping, Particle, Partner, Resistance};
use crate::error::{check, InvalidParam};
use serde::{Deserialize, Serialize};

/// One deposition: particles, contact law, wall, injection, time stepping and the
/// structure analysis. Built by the studies from their sections; [`validate`](Self::validate)
/// checks every field.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PackingConfig {
    /// Particle material; its radius is the mean radius `r` \[m\].
    pub particle: Particle,
    /// Polydispersity: radii uniform in `r (1 -+ size_spread)`, in [0, 0.5) (0: monodisperse).
    pub size_spread: f64,
    /// Particle-particle surface energy `gamma` [J/m^2] (work of adhesion `2 gamma`).
    pub surface_energy: f64,
    /// Normal damping, `alpha` or a Hertzian restitution.
    pub damping: Damping,
    /// Break rule.
    pub break_rule: BreakRule,
    /// Sliding, twisting and rolling resistances of the particle-particle contacts.
    pub resistance: Resistance,
    /// The bottom wall at `z = 0`: [`Partner::RigidWall`] or [`Partner::Wall`].
    pub wall: Partner,
    /// Particle-wall surface energy [J/m^2]; `None`: the particles'.
    pub wall_surface_energy: Option<f64>,
    /// Resistances of the particle-wall contacts; `None`: the particles'.
    pub wall_resistance: Option<Resistance>,
    /// Box, injection and seed.
    pub deposition: DepositionParams,
    /// Time stepping, stopping and safety limits.
    pub run: RunParams,
    /// Structure analysis.
    pub structure: StructureParams,
}

/// A [`PackingConfig`] whose every field has been checked ([`PackingConfig::check`]):
/// what the deposition takes without checking again. It reads as the config it holds
/// (`Deref`); a changed config is checked again ([`CheckedPacking::into_inner`], then
/// [`PackingConfig::check`]), except for the seed, which any value may take
/// ([`CheckedPacking::with_seed`]).
///
/// ```
/// let text = std::fs::read_to_string("studies/pack_small.toml").unwrap();
/// let cfg = jkrdem::study::packing::PackingStudy::from_toml(&text, "pack_small").unwrap();
/// let checked = cfg.clone().check().unwrap().with_seed(7);
/// assert_eq!((checked.deposition.seed, checked.deposition.count), (7, cfg.deposition.count));
/// let mut bad = cfg;
/// bad.surface_energy = -1.0;
/// assert_eq!(bad.check().unwrap_err().field, "contact.surface_energy");
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct CheckedPacking(PackingConfig);

impl CheckedPacking {
    /// The config.
    pub fn config(&self) -> &PackingConfig {
        &self.0
    }

    /// The config, to change (and check again).
    pub fn into_inner(self) -> PackingConfig {
        self.0
    }

    /// The same scene with random seed `seed` (`deposition.seed`).
    pub fn with_seed(mut self, seed: u64) -> Self {
        self.0.deposition.seed = seed;
        self
    }
}

impl std::ops::Deref for CheckedPacking {
    type Target = PackingConfig;
    fn deref(&self) -> &PackingConfig {
        &self.0
    }
}

/// A deposition scene, checked ([`CheckedPacking`], taken as it is) or not
/// ([`PackingConfig`], checked here): what the deposition (`deposit`) and
/// its engine settings (`deposit::engine_config`) take.
pub trait DepositionScene {
    /// The checked scene: borrowed where it is already checked.
    fn checked(&self) -> Result<std::borrow::Cow<'_, CheckedPacking>, InvalidParam>;

    /// The scene's fields as they are, checked or not (nothing is checked here).
    fn config(&self) -> &PackingConfig;
}

impl DepositionScene for CheckedPacking {
    fn checked(&self) -> Result<std::borrow::Cow<'_, CheckedPacking>, InvalidParam> {
        Ok(std::borrow::Cow::Borrowed(self))
    }

    fn config(&self) -> &PackingConfig {
        &self.0
    }
}

impl DepositionScene for PackingConfig {
    fn checked(&self) -> Result<std::borrow::Cow<'_, CheckedPacking>, InvalidParam> {
        self.clone().check().map(std::borrow::Cow::Owned)
    }

    fn config(&self) -> &PackingConfig {
        self
    }
}

/// A planned deposition, checked once: at plan time ([`Checked`](Self::Checked): the
/// real set of a study file) or when it runs ([`Unchecked`](Self::Unchecked): a reduced
/// or sampled set, whose check the deposition (`deposit`) makes, so
/// that a study fails where it always has). It reads as its config (`Deref`).
#[derive(Debug, Clone, PartialEq)]
pub enum PlannedPacking {
    /// Checked when planned: the deposition takes it as it is.
    Checked(CheckedPacking),
    /// Checked when it runs.
    Unchecked(PackingConfig),
}

impl PlannedPacking {
    /// The config, checked or not.
    pub fn config(&self) -> &PackingConfig {
        match self {
            Self::Checked(c) => c,
            Self::Unchecked(c) => c,
        }
    }

    /// The config, to change (and check again).
    pub fn into_config(self) -> PackingConfig {
        match self {
            Self::Checked(c) => c.into_inner(),
            Self::Unchecked(c) => c,
        }
    }

    /// The same scene with random seed `seed` (`deposition.seed`; any value is valid).
    pub fn with_seed(self, seed: u64) -> Self {
        match self {
            Self::Checked(c) => Self::Checked(c.with_seed(seed)),
            Self::Unchecked(mut c) => {
                c.deposition.seed = seed;
                Self::Unchecked(c)
            }
        }
    }
}

impl std::ops::Deref for PlannedPacking {
    type Target = PackingConfig;
    fn deref(&self) -> &PackingConfig {
        PlannedPacking::config(self)
    }
}

impl DepositionScene for PlannedPacking {
    fn checked(&self) -> Result<std::borrow::Cow<'_, CheckedPacking>, InvalidParam> {
        match self {
            Self::Checked(c) => Ok(std::borrow::Cow::Borrowed(c)),
            Self::Unchecked(c) => c.checked(),
        }
    }

    fn config(&self) -> &PackingConfig {
        PlannedPacking::config(self)
    }
}

impl From<CheckedPacking> for PlannedPacking {
    fn from(c: CheckedPacking) -> Self {
        Self::Checked(c)
    }
}

impl From<PackingConfig> for PlannedPacking {
    fn from(c: PackingConfig) -> Self {
        Self::Unchecked(c)
    }
}

/// The deposition: box, injection stream, seed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DepositionParams {
    /// Number of particles to inject, >= 1 (required).
    pub count: usize,
    /// Box width in x and y, in particle diameters `2 r` (periodic). Default 10.
    #[serde(default = "d_box")]
    pub box_width: f64,
    /// Injection speed `U0` \[m/s\], downwards. Default 0.5.
    #[serde(default = "d_u0")]
    pub velocity: f64,
    /// Volume fraction of the injected stream `phi_in` \[-\], in (0, 0.3]: one particle
    /// every `V_p / (phi_in L^2 U0)` seconds. Small values approach one-by-one
    /// deposition. Default 0.05.
    #[serde(default = "d_stream")]
    pub stream_fraction: f64,
    /// Clearance between the highest particle that has touched the bed and the bottom
    /// of a new particle, in diameters, >= 0. Default 1.
    #[serde(default = "d_gap")]
    pub insert_gap: f64,
    /// Gravity [m/s^2] along -z, >= 0. Default 0 (off).
    #[serde(default)]
    pub gravity: f64,
    /// Instead of a stream: start all particles at once as a random non-overlapping
    /// cloud of this volume fraction, in (0, 0.35], all moving at `-U0` (the LAMMPS
    /// peer benchmark's scene, `benches/pack/in.pack`). Default: absent (stream).
    #[serde(default)]
    pub cloud_fraction: Option<f64>,
    /// Random seed (lateral positions, radii). Default 1.
    #[serde(default = "d_seed")]
    pub seed: u64,
}

fn d_box() -> f64 {
    10.0
}
fn d_u0() -> f64 {
    0.5
}
fn d_stream() -> f64 {
    0.05
}
fn d_gap() -> f64 {
    1.0
}
fn d_seed() -> u64 {
    1
}

/// Time stepping, stopping criterion and failure limits.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RunParams {
    /// `f_c` of `dt = f_c t_c`, `t_c = r (rho^2 / (E^2 U0))^(1/5)` (model.md §4), in
    /// (0, 0.5]. Default 0.05 (about 100 steps per Hertz contact).
    pub time_step_factor: f64,
    /// Verlet skin, in radii, in (0, 1]: neighbour pairs are kept up to
    /// `r_i + r_j + |delta_break| + skin`, rebuilt when a particle moved `skin/2`. Default 0.3.
    pub skin: f64,
    /// Largest allowed overlap as a fraction of the smaller radius, in (0, 1); beyond it
    /// the run stops with an error. Default 0.2.
    pub max_overlap: f64,
    /// At rest when the kinetic energy (translation + rotation) per particle is below
    /// `rest_energy * 0.5 m U0^2` ... Default 1e-4.
    pub rest_energy: f64,
    /// ... for `rest_time` collision times `t_c` without interruption. Default 2000.
    pub rest_time: f64,
    /// Whether the rest criterion counts rotational kinetic energy. Default true
    /// (false: translation only, as LAMMPS's `ke`).
    pub rest_includes_rotation: bool,
    /// Hard limit on simulated time \[s\]; reaching it ends the run with
    /// `settled = false`. Default: 10 times the injection time plus 2e5 `t_c`.
    pub max_time: Option<f64>,
    /// Steps run after the end of the deposition with the packed bed, timed apart
    /// (throughput of a packed bed, as `npacked` of the LAMMPS peer input). Default 0.
    pub extra_steps: u64,
    /// Whether a packing study may end without every particle injected or without
    /// settling (by `max_time`) and still succeed. Default false: the results are
    /// written, and the study exits with an error that says what happened.
    pub allow_unsettled: bool,
    /// Freeze particles (no integration, still obstacles) whose centre lies more than
    /// `freeze_depth` diameters below the highest particle that touched the bed and
    /// whose speed is below 1e-3 U0. Default: absent (off).
    pub freeze_depth: Option<f64>,
}

impl Default for RunParams {
    fn default() -> Self {
        Self {
            time_step_factor: 0.05,
            skin: 0.3,
            max_overlap: 0.2,
            rest_energy: 1e-4,
            rest_time: 2000.0,
            rest_includes_rotation: true,
            max_time: None,
            extra_steps: 0,
            allow_unsettled: false,
            freeze_depth: None,
        }
    }
}

/// Structure analysis of the final packing.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StructureParams {
    /// Bulk slab starts this many mean diameters above the wall. Default 3.
    pub bottom_margin: f64,
    /// Bulk slab ends this many mean diameters below the highest particle centre. Default 3.
    pub top_margin: f64,
    /// Bins of the local packing fraction histogram on [0, 1]. Default 20.
    pub bins: usize,
    /// Surface gap, in mean diameters, below which two particles count as neighbours
    /// for the geometric coordination number (`coordination_number_gap`), in [0, 0.5].
    /// Default 0.02. Not serialized: a deposition's serialized config is the
    /// uncertainty store's key (`study::uq::packing`), and the gap sets none of the
    /// stored observables, so changing it, or a store written before it existed, keeps
    /// the runs.
    #[serde(skip_serializing)]
    pub contact_gap: f64,
}

impl Default for StructureParams {
    fn default() -> Self {
        Self { bottom_margin: 3.0, top_margin: 3.0, bins: 20, contact_gap: 0.02 }
    }
}

impl PackingConfig {
    /// The parameters a stiffness reduction acts on (model.md §5), as this scene has them.
    pub fn material(&self) -> MaterialSet {
        MaterialSet {
            youngs: self.particle.youngs,
            wall_youngs: match self.wall {
                Partner::Wall { youngs, .. } => Some(youngs),
                _ => None,
            },
            surface_energy: self.surface_energy,
            friction: self.resistance.mu,
            rolling_angle: self.resistance.theta_crit,
            rolling_stiffness: self.resistance.rolling_stiffness_factor,
        }
    }

    /// This scene with the (reduced) parameter set `set` in place of
    /// [`material`](Self::material).
    ///
    /// The scene's durations stay those of this one, in seconds: the rest duration
    /// (`run.rest_time`, counted in collision times) is rescaled to the new collision
    /// time and the time limit is carried over, so that a reduced run simulates the
    /// same physical time and its step count falls as the time step grows
    /// (`lambda^(-2/5)`). A separate wall surface energy and wall resistance are scaled
    /// as the particles' are.
    pub fn with_material(&self, set: &MaterialSet) -> PackingConfig {
        let mut s = self.clone();
        let (tc, max_time, real) = (self.collision_time(), self.max_time(), self.material());
        s.particle.youngs = set.youngs;
        if let (Partner::Wall { poisson, .. }, Some(e)) = (s.wall, set.wall_youngs) {
            s.wall = Partner::Wall { youngs: e, poisson };
        }
        s.surface_energy = set.surface_energy;
        s.resistance.mu = set.friction;
        s.resistance.theta_crit = set.rolling_angle;
        s.resistance.rolling_stiffness_factor = set.rolling_stiffness;
        // A floor with its own surface energy or resistance is reduced by the same law.
        let (mut g, mut w) = (s.wall_surface_energy.unwrap_or(0.0), s.wall_resistance.unwrap_or_default());
        set.scale_like(&real, &mut g, &mut w);
        s.wall_surface_energy = s.wall_surface_energy.map(|_| g);
        s.wall_resistance = s.wall_resistance.map(|_| w);
        s.run.rest_time = self.run.rest_time * tc / s.collision_time();
        s.run.max_time = Some(max_time);
        s
    }

    /// The particle of mean radius, checked.
    pub fn particle(&self) -> Result<Particle, InvalidParam> {
        let p = &self.particle;
        Particle::new(p.radius, p.density, p.youngs, p.poisson).map_err(|e| e.in_section("particle"))
    }

    /// Adhesion number `Ad = gamma / (rho U0^2 r)` \[-\] (model.md §7: `w / (2 rho U0^2 R)`
    /// with `w = 2 gamma` and `R` the particle radius).
    pub fn adhesion_number(&self) -> f64 {
        self.surface_energy / (self.particle.density * self.deposition.velocity.powi(2) * self.particle.radius)
    }

    /// Collision time `t_c = r (rho^2 / (E^2 U0))^(1/5)` \[s\] (model.md §4, seed Sec. 2.2).
    pub fn collision_time(&self) -> f64 {
        let p = &self.particle;
        p.radius * (p.density.powi(2) / (p.youngs.powi(2) * self.deposition.velocity)).powf(0.2)
    }

    /// Injection period \[s\]: one particle every `V_p / (phi_in L^2 U0)` (stream).
    pub fn injection_period(&self) -> f64 {
        let r = self.particle.radius;
        let width = self.deposition.box_width * 2.0 * r;
        4.0 / 3.0 * std::f64::consts::PI * r.powi(3)
            / (self.deposition.stream_fraction * width * width * self.deposition.velocity)
    }

    /// The simulated-time limit \[s\]: `run.max_time`, or by default ten times the
    /// injection time `count * injection_period` plus `2e5 t_c`.
    pub fn max_time(&self) -> f64 {
        self.run
            .max_time
            .unwrap_or(10.0 * self.injection_period() * self.deposition.count as f64 + 2e5 * self.collision_time())
    }

    /// Time step `dt = f_c t_c` \[s\].
    pub fn time_step(&self) -> f64 {
        self.run.time_step_factor * self.collision_time()
    }

    /// This config, checked ([`validate`](Self::validate)): the one check a scene takes.
    pub fn check(self) -> Result<CheckedPacking, InvalidParam> {
        self.validate()?;
        Ok(CheckedPacking(self))
    }

    /// Check every field; the error names the parameter as the study files spell it
    /// (`section.field`), the value and the range.
    pub fn validate(&self) -> Result<(), InvalidParam> {
        self.particle()?;
        if !(self.size_spread.is_finite() && self.size_spread >= 0.0 && self.size_spread < 0.5) {
            return Err(InvalidParam::new("particle.size_spread", self.size_spread, "in [0, 0.5)"));
        }
        let sec = |e: InvalidParam| e.in_section("contact");
        check::non_negative("surface_energy", self.surface_energy).map_err(sec)?;
        self.damping.alpha().map_err(sec)?;
        self.resistance.validate().map_err(|e| e.in_section("contact.resistance"))?;
        self.resistance.check_surface_energy(self.surface_energy).map_err(|e| e.in_section("contact.resistance"))?;
        match self.wall {
            Partner::RigidWall => {}
            Partner::Wall { youngs, poisson } => {
                Partner::wall_in("partner", youngs, poisson)?;
            }
            Partner::Particle => {
                return Err(InvalidParam::new(
                    "partner.kind",
                    "\"particle\"",
                    "\"wall\" or \"rigid_wall\" (the bed's floor)",
                ))
            }
        }
        if let Some(r) = &self.wall_resistance {
            r.validate().map_err(|e| e.in_section("partner.resistance"))?;
        }
        if let Some(g) = self.wall_surface_energy {
            check::non_negative("surface_energy", g).map_err(|e| e.in_section("partner"))?;
        }
        // The floor's law: its own surface energy and resistances, or the particles'.
        let wall_gamma = self.wall_surface_energy.unwrap_or(self.surface_energy);
        let wall_res = self.wall_resistance.unwrap_or(self.resistance);
        let wall_sec = if self.wall_resistance.is_some() { "partner.resistance" } else { "contact.resistance" };
        wall_res.check_surface_energy(wall_gamma).map_err(|e| e.in_section(wall_sec))?;
        let d = &self.deposition;
        let sec = |e: InvalidParam| e.in_section("deposition");
        if d.count == 0 {
            return Err(sec(InvalidParam::new("count", 0, ">= 1")));
        }
        check::positive("velocity", d.velocity).map_err(sec)?;
        if !(d.stream_fraction.is_finite() && d.stream_fraction > 0.0 && d.stream_fraction <= 0.3) {
            return Err(sec(InvalidParam::new("stream_fraction", d.stream_fraction, "in (0, 0.3]")));
        }
        check::non_negative("insert_gap", d.insert_gap).map_err(sec)?;
        check::non_negative("gravity", d.gravity).map_err(sec)?;
        if let Some(f) = d.cloud_fraction {
            if !(f > 0.0 && f <= 0.35) {
                return Err(sec(InvalidParam::new("cloud_fraction", f, "in (0, 0.35]")));
            }
        }
        let r = &self.run;
        let sec = |e: InvalidParam| e.in_section("run");
        if !(r.time_step_factor > 0.0 && r.time_step_factor <= 0.5) {
            return Err(sec(InvalidParam::new("time_step_factor", r.time_step_factor, "in (0, 0.5]")));
        }
        if !(r.skin > 0.0 && r.skin <= 1.0) {
            return Err(sec(InvalidParam::new("skin", r.skin, "in (0, 1]")));
        }
        check::open_range("max_overlap", r.max_overlap, 0.0, 1.0).map_err(sec)?;
        check::positive("rest_energy", r.rest_energy).map_err(sec)?;
        check::non_negative("rest_time", r.rest_time).map_err(sec)?;
        if let Some(t) = r.max_time {
            check::positive("max_time", t).map_err(sec)?;
        }
        if let Some(f) = r.freeze_depth {
            check::positive("freeze_depth", f).map_err(sec)?;
        }
        let s = &self.structure;
        let sec = |e: InvalidParam| e.in_section("structure");
        check::non_negative("bottom_margin", s.bottom_margin).map_err(sec)?;
        check::non_negative("top_margin", s.top_margin).map_err(sec)?;
        if s.bins == 0 || s.bins > 10_000 {
            return Err(sec(InvalidParam::new("bins", s.bins, "in [1, 10000]")));
        }
        if !(s.contact_gap.is_finite() && (0.0..=0.5).contains(&s.contact_gap)) {
            return Err(sec(InvalidParam::new("contact_gap", s.contact_gap, "in [0, 0.5]")));
        }
        // Box wide enough for three linked cells (unique minimum image).
        let rmax = self.particle.radius * (1.0 + self.size_spread);
        let cell = 2.0 * rmax + self.run.skin * self.particle.radius + self.contact_range_bound();
        let width = d.box_width * 2.0 * self.particle.radius;
        let range = self.contact_range_bound();
        if !(cell.is_finite() && range.is_finite()) {
            // Not the box: the inputs that set the neighbour cell are out of reach.
            return Err(InvalidParam::new(
                "particle.radius, contact.surface_energy, particle.youngs",
                format!("{:e} m, {:e} J/m^2, {:e} Pa", self.particle.radius, self.surface_energy, self.particle.youngs),
                "values whose contact range (the neighbour cell) is finite in double precision",
            ));
        }
        if range > self.particle.radius {
            // A neck longer than a radius: the surface energy and modulus, not the box.
            return Err(InvalidParam::new(
                "contact.surface_energy, particle.youngs",
                format!(
                    "{:e} J/m^2, {:e} Pa",
                    self.surface_energy.max(self.wall_surface_energy.unwrap_or(0.0)),
                    self.particle.youngs
                ),
                format!(
                    "values whose contact range (the break overlap) stays below one particle radius (these reach {:.3e} radii)",
                    range / self.particle.radius
                ),
            ));
        }
        if !(d.box_width.is_finite() && width >= 3.0 * cell) {
            return Err(InvalidParam::new(
                "deposition.box_width",
                d.box_width,
                format!(">= {:.3} diameters (three neighbour cells)", 3.0 * cell / (2.0 * self.particle.radius)),
            ));
        }
        Ok(())
    }

    /// An upper bound of the contact range `|delta_break|` \[m\] over all pairs.
    pub fn contact_range_bound(&self) -> f64 {
        let rmax = self.particle.radius * (1.0 + self.size_spread);
        let p = Particle { radius: rmax, ..self.particle };
        let gw = self.wall_surface_energy.unwrap_or(self.surface_energy).max(self.surface_energy);
        let mut range: f64 = 0.0;
        let wall = if matches!(self.wall, Partner::Wall { .. }) { self.wall } else { Partner::RigidWall };
        for partner in [Partner::Particle, wall, Partner::RigidWall] {
            if let Ok(pair) = crate::contact::Pair::new(&p, &partner, gw) {
                let law = crate::contact::NormalLaw::new(&pair, 0.0, self.break_rule);
                range = range.max(law.break_overlap().abs());
            }
        }
        range
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene() -> PackingConfig {
        PackingConfig {
            particle: Particle { radius: 5e-6, density: 2500.0, youngs: 7e7, poisson: 0.17 },
            size_spread: 0.0,
            surface_energy: 1e-3,
            damping: Damping::Alpha(0.1),
            break_rule: BreakRule::Marshall,
            resistance: Resistance::default(),
            wall: Partner::RigidWall,
            wall_surface_energy: None,
            wall_resistance: None,
            deposition: DepositionParams {
                count: 100,
                box_width: 10.0,
                velocity: 0.5,
                stream_fraction: 0.05,
                insert_gap: 1.0,
                gravity: 0.0,
                cloud_fraction: None,
                seed: 1,
            },
            run: RunParams::default(),
            structure: StructureParams::default(),
        }
    }

    #[test]
    fn time_scales_and_adhesion_number_are_the_closed_forms() {
        let s = scene();
        let (r, rho, e, u0) = (5e-6, 2500.0f64, 7e7f64, 0.5f64);
        // t_c = r (rho^2 / (E^2 U0))^(1/5), dt = f_c t_c (model.md §4).
        let tc = r * (rho * rho / (e * e * u0)).powf(0.2);
        assert!((s.collision_time() / tc - 1.0).abs() < 1e-14);
        assert!((s.time_step() / (0.05 * tc) - 1.0).abs() < 1e-14);
        // One particle every V_p / (phi_in L^2 U0); Ad = gamma / (rho U0^2 r) (§7).
        let l = 10.0 * 2.0 * r;
        let period = 4.0 / 3.0 * std::f64::consts::PI * r.powi(3) / (0.05 * l * l * u0);
        assert!((s.injection_period() / period - 1.0).abs() < 1e-14);
        assert!((s.adhesion_number() - 1e-3 / (rho * u0 * u0 * r)).abs() < 1e-15);
        assert!((s.max_time() - (10.0 * period * 100.0 + 2e5 * tc)).abs() < 1e-12 * s.max_time());
        // The bound of the contact range: the largest break overlap of the pairs.
        let pair = crate::contact::Pair::new(&s.particle, &Partner::RigidWall, 1e-3).unwrap();
        let wall = crate::contact::NormalLaw::new(&pair, 0.0, BreakRule::Marshall).break_overlap().abs();
        assert!(s.contact_range_bound() >= wall && s.contact_range_bound() < s.particle.radius);
    }

    #[test]
    fn the_check_names_the_field_and_a_checked_scene_reads_as_the_config() {
        let checked = scene().check().unwrap();
        assert_eq!(checked.config(), &scene());
        assert_eq!(checked.clone().with_seed(9).deposition.seed, 9);
        assert!(matches!(checked.checked().unwrap(), std::borrow::Cow::Borrowed(_)));
        assert!(matches!(scene().checked().unwrap(), std::borrow::Cow::Owned(_)));
        let bad = |f: &dyn Fn(&mut PackingConfig)| {
            let mut s = scene();
            f(&mut s);
            s.check().unwrap_err().field
        };
        assert_eq!(bad(&|s| s.surface_energy = -1.0), "contact.surface_energy");
        assert_eq!(bad(&|s| s.size_spread = 0.5), "particle.size_spread");
        assert_eq!(bad(&|s| s.deposition.count = 0), "deposition.count");
        assert_eq!(bad(&|s| s.run.skin = 0.0), "run.skin");
        assert_eq!(bad(&|s| s.structure.bins = 0), "structure.bins");
        assert_eq!(bad(&|s| s.wall = Partner::Particle), "partner.kind");
        assert_eq!(bad(&|s| s.deposition.box_width = 2.0), "deposition.box_width");
        assert_eq!(scene().validate(), Ok(()));
    }
}
