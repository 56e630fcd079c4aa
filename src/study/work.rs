//! What a planned study will cost, before it runs: its work (impacts, depositions and
//! their particle-steps from the cost law of docs/performance.md, "Cost law"), its
//! memory, and a throughput measured on this machine in a fraction of a second, so
//! that `jkrdem check` can say what a run will take. Every number here is an
//! estimate: the particle-steps of a deposition vary by 2x from seed to seed.

use crate::error::{Error, Result};
use crate::scene::packing::{DepositionScene, PackingConfig, PlannedPacking};
use nalgebra::Vector3;

/// Steps of a deposition at the reference stiffness of the cost law: about 1e5 (0.9-1.1e5
/// measured for beds of 500-10000 spheres at `lambda = 1e-3`, docs/performance.md).
pub const REFERENCE_STEPS: f64 = 1e5;
/// Young's modulus of the reference \[Pa\]: silica (7e10 Pa) reduced by `lambda = 1e-3`.
pub const REFERENCE_YOUNGS: f64 = 7e7;
/// `run.time_step_factor` of the reference runs.
pub const REFERENCE_TIME_STEP_FACTOR: f64 = 0.1;

/// The estimated work of a planned study.
#[derive(Debug, Clone, Default)]
pub struct Work {
    /// What it computes, in words.
    pub what: String,
    /// Impacts (normal or oblique) computed, where known (0: none or not estimated).
    pub impacts: u64,
    /// Depositions (packings) run.
    pub depositions: u64,
    /// Estimated particle-steps over all depositions (cost law).
    pub particle_steps: f64,
    /// The particle-steps if every deposition ran to its `run.max_time` (an upper bound).
    pub particle_steps_max: f64,
    /// Estimated memory \[bytes\] (the estimate the plan checked against the budget).
    pub memory: f64,
    /// One of the depositions (the first), to measure the engine's throughput on, as
    /// planned: checked already or checked by the measurement.
    pub scene: Option<PlannedPacking>,
}

/// The steps of one deposition of `cfg`: `(estimate, bound)`. The estimate is the cost
/// law of docs/performance.md, `n_steps = 1e5 (0.1 / f_c) (E / 7e7 Pa)^(2/5)` (the
/// time step grows as `E^(-2/5)` while the phases that dominate are set in physical
/// time, so at `lambda = 1e-3` of silica it is the measured 1e5), or for a stream its
/// injection time `count * injection_period` plus the rest window `rest_time t_c`, in
/// steps, if that is longer (measured: `pack_small` 1.05x that, `adhesion_sweep_dilute`
/// 1.0-1.6x); the bound is `run.max_time / dt` (the run stops there). Both include
/// `run.extra_steps`.
///
/// ```
/// let text = std::fs::read_to_string("studies/pack_small.toml").unwrap();
/// let cfg = jkrdem::study::packing::PackingStudy::from_toml(&text, "pack_small").unwrap();
/// let (est, max) = jkrdem::study::work::deposition_steps(&cfg);
/// assert!(est > 5e4 && est < 2e5 && est <= max, "{est} {max}"); // measured: 88,860
/// ```
pub fn deposition_steps(cfg: &PackingConfig) -> (f64, f64) {
    let dt = cfg.time_step();
    let bound = (cfg.max_time() / dt).ceil();
    let law = REFERENCE_STEPS
        * (REFERENCE_TIME_STEP_FACTOR / cfg.run.time_step_factor)
        * (cfg.particle.youngs / REFERENCE_YOUNGS).powf(0.4);
    let stream = match cfg.deposition.cloud_fraction {
        Some(_) => 0.0,
        None => (cfg.deposition.count as f64 * cfg.injection_period() + cfg.run.rest_time * cfg.collision_time()) / dt,
    };
    let extra = cfg.run.extra_steps as f64;
    (law.max(stream).min(bound) + extra, bound + extra)
}

impl Work {
    /// Work of nothing but `what`.
    pub fn named(what: impl Into<String>) -> Self {
        Self { what: what.into(), ..Self::default() }
    }

    /// Add `count` depositions of `scene` (particle-steps `N n_steps` each, [`deposition_steps`]).
    pub fn add_depositions<S>(&mut self, scene: &S, count: u64)
    where
        S: DepositionScene + Clone + Into<PlannedPacking>,
    {
        let cfg = scene.config();
        let (est, max) = deposition_steps(cfg);
        let n = cfg.deposition.count as f64;
        self.depositions += count;
        self.particle_steps += count as f64 * n * est;
        self.particle_steps_max += count as f64 * n * max;
        if self.scene.is_none() {
            self.scene = Some(scene.clone().into());
        }
    }

    /// Add another part's work (a reduction study's scenes).
    pub fn add(&mut self, other: Work) {
        if !other.what.is_empty() {
            self.what = if self.what.is_empty() { other.what } else { format!("{}; {}", self.what, other.what) };
        }
        self.impacts += other.impacts;
        self.depositions += other.depositions;
        self.particle_steps += other.particle_steps;
        self.particle_steps_max += other.particle_steps_max;
        self.memory = self.memory.max(other.memory);
        if self.scene.is_none() {
            self.scene = other.scene;
        }
    }
}

/// The throughput of the deposition engine on `cfg`'s material and contact law, on one
/// thread \[particle-steps/s\], measured by stepping a bed for about 1e5 particle-steps
/// (a few tens of milliseconds): a simple-cubic stack of spheres, each pressed 0.5 % of
/// its radius into its neighbours below and above, on the floor, so that every particle
/// has contacts as in a bed (a falling cloud has none and runs faster). A scene planned
/// as checked is not checked again.
pub fn packing_rate(cfg: &PlannedPacking) -> Result<f64> {
    let ec = crate::scene::packing::deposit::engine_config(cfg)?;
    let r = ec.particle.radius;
    let per_row = ((ec.width / (2.0 * r)).floor() as usize).max(1);
    let spacing = ec.width / per_row as f64;
    let layers = 512usize.div_ceil(per_row * per_row).clamp(2, 64);
    let n = per_row * per_row * layers;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .map_err(|e| Error::Scene(format!("cannot start a thread for the rate probe: {e}")))?;
    pool.install(|| {
        let mut eng = crate::dem::Engine::new(ec)?;
        for k in 0..layers {
            for i in 0..per_row {
                for j in 0..per_row {
                    let x = Vector3::new(
                        (i as f64 + 0.5) * spacing,
                        (j as f64 + 0.5) * spacing,
                        r * (0.995 + 1.99 * k as f64),
                    );
                    eng.add(x, Vector3::zeros(), r)?;
                }
            }
        }
        eng.advance(20, None)?;
        let steps = (100_000 / n).clamp(20, 400) as u64;
        let t0 = std::time::Instant::now();
        eng.advance(steps, None)?;
        let s = t0.elapsed().as_secs_f64();
        Ok::<f64, crate::dem::DemError>(steps as f64 * n as f64 / s.max(1e-9))
    })
    .map_err(|e| crate::error::EngineFailure::new(e).during("rate probe").into())
}

/// The throughput of the impact engine on one thread \[impacts/s\]: 200 scaled impacts
/// (alpha = 0.3, Marshall's break, scaled speeds 0.5-100, the default integrator), timed.
pub fn impact_rate() -> Result<f64> {
    use crate::contact::BreakRule;
    use crate::scene::impact::{scaled_impact, Integrator};
    let integ = Integrator::default();
    let speeds = crate::scene::impact::batch::grid(0.5, 100.0, 200, true);
    let t0 = std::time::Instant::now();
    for v in &speeds {
        scaled_impact(0.3, BreakRule::Marshall, *v, &integ)?;
    }
    Ok(speeds.len() as f64 / t0.elapsed().as_secs_f64().max(1e-9))
}
