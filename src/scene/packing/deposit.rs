//! The deposition run: inject particles into the box at random lateral positions
//! with downward velocity `U0`, integrate until all are in and the bed is at rest.
//!
//! Injection: one particle every `V_p / (phi_in L^2 U0)` seconds (`V_p` of the mean
//! radius), its centre `insert_gap` diameters plus one radius above the top of the
//! bed (the highest centre of a particle joined to the wall through the contact
//! network, [`super::bed`]; the wall itself at first), at a uniformly random `(x, y)`
//! that keeps it clear of every particle by the contact range; if 100 tries fail
//! the injection waits a tenth of a period. All injected particles move alike until
//! they touch something, so the stream never collides with itself.
//!
//! Rest criterion: after the last injection, the kinetic energy per particle
//! (translation and rotation, or translation only) stays below `rest_energy * 0.5 m U0^2` for
//! `rest_time * t_c` (checked every 20 steps), and, under gravity, every particle is
//! joined to the wall through contacts (a cluster in flight, such as a bed that
//! bounced off a non-adhesive floor, is not at rest however slowly it moves). `max_time` ends the run with
//! `settled = false` instead. Without gravity, the particles that have escaped (free,
//! above the bed and moving away from it, [`super::bed`]) are left out of that energy:
//! they never come back. A rebounding particle does not raise the injection height
//! either, so the stream keeps hitting the bed and what bounces off it.

use super::config::{CheckedPacking, DepositionScene};
use crate::dem::{DemError, Engine, EngineConfig, Team, TeamUse};
use crate::error::{EngineFailure, Error, Result};
use crate::observe::Observer;
use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};

/// A finished deposition.
pub struct Deposit {
    /// The final state.
    pub engine: Engine,
    /// Whether the rest criterion was met (false: `max_time` reached).
    pub settled: bool,
    /// Wall-clock time of the integration \[s\].
    pub wall_time: f64,
    /// Sum over steps of the number of particles present.
    pub particle_steps: u64,
    /// Sum over steps of the particles integrated (present and not frozen): the work
    /// that freezing leaves.
    pub active_particle_steps: u64,
    /// Particles frozen at the end.
    pub frozen: usize,
    /// Wall-clock time of the `extra_steps` window \[s\] (0 without one).
    pub extra_wall_time: f64,
    /// The normalised kinetic energy at the end (escaped particles left out).
    pub kinetic_energy_ratio: f64,
    /// Which particles are joined to the wall through the contact network at the end.
    pub bed: Vec<bool>,
    /// Particles that escaped: free, above the bed and moving away (gravity 0 only).
    pub escaped: usize,
    /// How the deposition team ran its jobs, shared or solo (`None`: no team).
    pub team: Option<TeamUse>,
}

/// The engine settings of a scene (checked first, unless it is a [`CheckedPacking`]).
pub fn engine_config(spec: &impl DepositionScene) -> Result<EngineConfig> {
    settings(&*spec.checked()?)
}

/// The engine settings of a checked scene.
fn settings(spec: &CheckedPacking) -> Result<EngineConfig> {
    let particle = spec.particle;
    Ok(EngineConfig {
        particle,
        surface_energy: spec.surface_energy,
        wall: spec.wall,
        wall_surface_energy: spec.wall_surface_energy.unwrap_or(spec.surface_energy),
        alpha: spec.damping.alpha()?,
        rule: spec.break_rule,
        resistance: spec.resistance,
        wall_resistance: spec.wall_resistance,
        width: spec.deposition.box_width * 2.0 * particle.radius,
        dt: spec.time_step(),
        gravity: spec.deposition.gravity,
        skin: spec.run.skin * particle.radius,
        max_overlap: spec.run.max_overlap,
        range: spec.contact_range_bound(),
    })
}

/// Run the deposition of `spec`, telling `obs` of each particle injected (phase
/// "particles") and of the state every 2000 steps.
///
/// Threads: called from outside a rayon pool (one deposition owning the machine),
/// the contact parts run on a spinning [`Team`] of `min(threads, parts)` threads
/// (rayon's thread count, the engine's 2 parts); called from a rayon worker (runs
/// spread over a pool, as the reduction and uncertainty studies do), they run as
/// rayon tasks. The results are the same bits either way.
///
/// A [`PackingConfig`](super::PackingConfig) is checked first; a [`CheckedPacking`]
/// runs as it is.
pub fn deposit(spec: &impl DepositionScene, obs: &dyn Observer) -> Result<Deposit> {
    let spec = &*spec.checked()?;
    let threads = rayon::current_num_threads();
    if rayon::current_thread_index().is_none() && threads > 1 {
        let size = threads.min(crate::dem::PARTITIONS);
        Team::scope(size, |team| run(spec, obs, Some(team)).map(|d| Deposit { team: Some(team.usage()), ..d }))
    } else {
        // On a rayon worker the engine's rayon tasks start cheaply.
        rayon::scope(|_| run(spec, obs, None))
    }
}

/// An engine failure as the crate's error, with what to change in the study file
/// (the engine states the facts in its own terms; the keys are the study's).
fn with_advice(e: DemError) -> Error {
    let advice = match e {
        DemError::Overlap { .. } => ": reduce run.time_step_factor or check the material",
        DemError::StepTooLong { .. } => "; reduce run.time_step_factor or raise run.skin",
        DemError::Param(_) | DemError::NonFinite { .. } | DemError::LostContact { .. } => return e.into(),
    };
    EngineFailure::new(e).with_advice(advice).into()
}

fn run(spec: &CheckedPacking, obs: &dyn Observer, team: Option<&Team>) -> Result<Deposit> {
    let cfg = settings(spec)?;
    let mut eng = Engine::new(cfg).map_err(with_advice)?;
    let d = &spec.deposition;
    let r0 = cfg.particle.radius;
    let u0 = d.velocity;
    let tc = spec.collision_time();
    let period = spec.injection_period();
    let max_time = spec.max_time();
    let rest_time = spec.run.rest_time * tc;
    let e_ref = 0.5 * cfg.particle.mass() * u0 * u0;
    let mut rng = rand::rngs::StdRng::seed_from_u64(d.seed);
    let spread = spec.size_spread;
    obs.begin("particles", d.count as u64);
    if let Some(phi0) = d.cloud_fraction {
        let mut rng_r = rand::rngs::StdRng::seed_from_u64(d.seed ^ 0x5eed);
        for p in super::cloud::rsa_cloud(d.count, r0 * (1.0 + spread), cfg.width, phi0, d.seed)? {
            let r = if spread > 0.0 { r0 * (1.0 + spread * (2.0 * rng_r.random::<f64>() - 1.0)) } else { r0 };
            eng.add(p, Vector3::new(0.0, 0.0, -u0), r).map_err(with_advice)?;
        }
        obs.advance(d.count as u64);
    }
    let start = std::time::Instant::now();
    let mut t_next = 0.0;
    let mut rest_since: Option<f64> = None;
    let mut particle_steps = 0u64;
    let mut active_particle_steps = 0u64;
    let mut frozen_now = 0usize;
    let mut settled = false;
    let mut ke_ratio = f64::INFINITY;
    // The bed's top centre [m] (0: the wall), from the contact network at each check.
    let mut z_top: f64 = 0.0;
    loop {
        if eng.len() < d.count && eng.time() >= t_next {
            let r = if spread > 0.0 { r0 * (1.0 + spread * (2.0 * rng.random::<f64>() - 1.0)) } else { r0 };
            let z = z_top + r0 + (2.0 * d.insert_gap * r0) + r;
            let mut placed = false;
            for _ in 0..100 {
                let p = Vector3::new(rng.random::<f64>() * cfg.width, rng.random::<f64>() * cfg.width, z);
                let clear = (0..eng.len()).all(|j| {
                    let c = r + eng.radius(j) + cfg.range + cfg.skin;
                    (eng.position(j).z - z).abs() >= c
                        || crate::dem::min_image(eng.position(j) - p, cfg.width).norm_squared() >= c * c
                });
                if clear {
                    eng.add(p, Vector3::new(0.0, 0.0, -u0), r).map_err(with_advice)?;
                    placed = true;
                    break;
                }
            }
            t_next += if placed { period } else { 0.1 * period };
            if placed {
                obs.advance(1);
            }
        }
        // Advance to the next event: a check (every 20 steps), the next injection, or
        // the end time, whichever comes first (the same steps as one at a time).
        let dt = eng.config().dt;
        let injecting = eng.len() < d.count;
        let (mut t, mut k) = (eng.time(), 0u64);
        while k < 20 - eng.steps() % 20 {
            t += dt;
            k += 1;
            if t >= max_time || (injecting && t >= t_next) {
                break;
            }
        }
        eng.advance(k, team).map_err(with_advice)?;
        particle_steps += k * eng.len() as u64;
        active_particle_steps += k * (eng.len() - frozen_now) as u64;
        if eng.steps() % 20 == 0 {
            let census = Census::of(&eng, cfg.gravity == 0.0 && eng.len() == d.count);
            z_top = census.top;
            if let Some(depth) = spec.run.freeze_depth {
                let zf = z_top - depth * 2.0 * r0;
                for i in 0..eng.len() {
                    if !eng.is_frozen(i)
                        && census.bed[i]
                        && eng.position(i).z < zf
                        && eng.velocity(i).norm() < 1e-3 * u0
                        && eng.spin(i).norm() * eng.radius(i) < 1e-3 * u0
                    {
                        eng.freeze(i);
                        frozen_now += 1;
                    }
                }
            }
            let rot = spec.run.rest_includes_rotation;
            let ke = if rot { eng.kinetic_energy() } else { eng.translational_energy() };
            let gone: f64 = census.escaped.iter().map(|&i| eng.particle_kinetic_energy(i, rot)).sum();
            let present = (eng.len() - census.escaped.len()).max(1);
            ke_ratio = (ke - gone).max(0.0) / (present as f64 * e_ref);
            // Under gravity nothing is at rest in the air: a bed that bounced off a
            // non-adhesive floor and rises slowly has a small kinetic energy too.
            let supported = cfg.gravity == 0.0 || census.bed.iter().all(|&b| b);
            if eng.len() == d.count {
                if ke_ratio < spec.run.rest_energy && supported {
                    let since = *rest_since.get_or_insert(eng.time());
                    if eng.time() - since >= rest_time {
                        settled = true;
                        break;
                    }
                } else {
                    rest_since = None;
                }
            }
            if eng.steps() % 2000 == 0 {
                obs.message(&format!("t = {:.3e} s, KE/KE0 = {:.2e}", eng.time(), ke_ratio));
                if obs.cancelled() {
                    return Err(crate::Error::Cancelled);
                }
            }
        }
        if eng.time() >= max_time {
            break;
        }
    }
    let wall_time = start.elapsed().as_secs_f64();
    let extra = std::time::Instant::now();
    eng.advance(spec.run.extra_steps, team).map_err(with_advice)?;
    let extra_wall_time = extra.elapsed().as_secs_f64();
    obs.message(&format!("t = {:.3e} s, settled: {settled}", eng.time()));
    obs.finish();
    let frozen = (0..eng.len()).filter(|&i| eng.is_frozen(i)).count();
    let census = Census::of(&eng, cfg.gravity == 0.0 && eng.len() == d.count);
    Ok(Deposit {
        engine: eng,
        settled,
        wall_time,
        particle_steps,
        active_particle_steps,
        frozen,
        extra_wall_time,
        kinetic_energy_ratio: ke_ratio,
        escaped: census.escaped.len(),
        bed: census.bed,
        team: None,
    })
}

/// The bed and the escaped particles at one moment.
struct Census {
    /// Joined to the wall through contacts.
    bed: Vec<bool>,
    /// The bed's top centre \[m\] (0: none).
    top: f64,
    /// Escaped particles (only counted when `escapes` was asked).
    escaped: Vec<usize>,
}

impl Census {
    /// The bed of `eng`; with `escapes`, also the particles that escaped: no contact,
    /// moving up, and their bottom above the bed's top particle by more than the
    /// contact range (in a box without gravity, once every particle is in).
    fn of(eng: &Engine, escapes: bool) -> Self {
        let n = eng.len();
        let pairs: Vec<(usize, usize)> = eng.contact_pairs().collect();
        let wall: Vec<bool> = (0..n).map(|i| eng.wall_contact(i)).collect();
        let bed = super::bed::wall_connected(n, pairs.iter().copied(), &wall);
        let z: Vec<f64> = eng.positions().iter().map(|p| p.z).collect();
        let top = super::bed::top(&z, &bed);
        let mut escaped = vec![];
        if escapes {
            let mut free = wall.iter().map(|&w| !w).collect::<Vec<bool>>();
            for &(i, j) in &pairs {
                free[i] = false;
                free[j] = false;
            }
            let rmax = eng.radii().iter().copied().fold(0.0, f64::max);
            let clear = top + rmax + eng.config().range;
            escaped = (0..n).filter(|&i| free[i] && eng.velocity(i).z > 0.0 && z[i] - eng.radius(i) > clear).collect();
        }
        Self { bed, top, escaped }
    }
}
