//! What one deposition reports: the structure of its bulk slab, whether it settled,
//! and its cost in steps and particle-steps.

use super::config::PackingConfig;
use super::deposit::Deposit;
use super::structure::{analyze, Structure};
use crate::error::Result;
use serde::Serialize;

/// What a packing run reports (also written as `summary.json`).
#[derive(Debug, Clone, Serialize)]
pub struct PackingSummary {
    /// Particles injected.
    pub count: usize,
    /// Particles the deposition asked for (`deposition.count`); `count` is below it when
    /// the run ended (`run.max_time`) before every particle was injected.
    pub requested: usize,
    /// Adhesion number `Ad = gamma / (rho U0^2 r)` \[-\] of the real property set
    /// (model.md §7: a reduced packing is labelled by the real-property `Ad`).
    pub adhesion_number: f64,
    /// The adhesion number of the reduced set that ran, where a `[reduction]` changed
    /// the surface energy (`None`: the set ran unreduced).
    pub adhesion_number_reduced: Option<f64>,
    /// The structure of the bulk slab: packing fraction, coordination number, rattlers,
    /// wall contacts, distributions.
    pub structure: Structure,
    /// Whether the rest criterion was met.
    pub settled: bool,
    /// Kinetic energy / (N 0.5 m U0^2) at the end \[-\].
    pub kinetic_energy_ratio: f64,
    /// Time steps.
    pub steps: u64,
    /// Particle-steps of the deposition: the sum over steps of the particles present
    /// (the work; `extra_steps` not included).
    pub particle_steps: u64,
    /// Particle-steps integrated (frozen particles left out, `run.freeze_depth`).
    pub active_particle_steps: u64,
    /// Time step \[s\].
    pub dt: f64,
    /// Collision time `t_c` \[s\].
    pub collision_time: f64,
    /// Simulated time \[s\].
    pub simulated_time: f64,
    /// Wall-clock time of the integration \[s\].
    pub wall_time: f64,
    /// Particle-steps per second of wall time.
    pub particle_steps_per_s: f64,
    /// Particle-steps per second of the `extra_steps` packed-bed window (0 without one).
    pub packed_particle_steps_per_s: f64,
    /// Steps of the packed-bed window.
    pub extra_steps: u64,
    /// Rayon threads used.
    pub threads: usize,
    /// Pair-list rebuilds.
    pub rebuilds: u64,
    /// Contacts broken during the run.
    pub breaks: u64,
    /// Particles frozen at the end.
    pub frozen: usize,
    /// Particles joined to the wall through the contact network at the end (the bed).
    pub bed_particles: usize,
    /// Particles that escaped: free, above the bed and moving away from it, in a box
    /// without gravity (they never come back; left out of the rest criterion).
    pub escaped: usize,
    /// How the deposition team ran its parallel jobs (two per step): `shared_jobs`
    /// spread over the threads, `solo_jobs` on one thread while that measured faster
    /// (cores shared with other processes), `switches` between the two; `null` for a
    /// run without a team (one thread, or runs spread over a pool). The results do not
    /// depend on it.
    pub team: Option<crate::dem::TeamUse>,
}

/// Why `dep` holds no bed to summarise, if it does not: fewer than half of the
/// particles that arrived are joined to the wall through contacts. The message
/// accounts for every particle (in the bed, escaped upward, still falling, and the
/// rest: not joined to the wall) and its advice fits the scene (a run cut short, a
/// box without gravity, or a bed in flight).
fn no_bed(spec: &PackingConfig, dep: &Deposit, pp: &[u32], pw: &[u32]) -> Option<String> {
    let e = &dep.engine;
    let n = e.len();
    let in_bed = dep.bed.iter().filter(|&&b| b).count();
    // Particles still on their way in (no contact, falling): not a bed that failed to
    // form, only one not yet complete (a run cut short by run.max_time).
    let incoming = (0..n).filter(|&i| !dep.bed[i] && pp[i] == 0 && pw[i] == 0 && e.velocity(i).z < 0.0).count();
    if 2 * in_bed >= n - incoming {
        return None;
    }
    // The three groups are disjoint: escaped particles move up, incoming ones down,
    // and neither touches anything.
    let loose = n.saturating_sub(in_bed + dep.escaped + incoming);
    let advice = if !dep.settled {
        format!("the run reached run.max_time = {:.3e} s first: raise run.max_time", spec.max_time())
    } else if spec.deposition.gravity == 0.0 {
        "add gravity (deposition.gravity), raise deposition.stream_fraction or the damping".to_string()
    } else {
        "raise the damping or the floor's surface energy (partner.surface_energy)".to_string()
    };
    Some(format!(
        "no bed formed: of {n} particles, {in_bed} are joined to the wall through contacts, {} escaped upward, {incoming} are still falling and {loose} are off the wall in clusters or rebounds, so no packing fraction is reported; {advice}",
        dep.escaped
    ))
}

/// Summarise a finished deposition.
pub fn summarize(spec: &PackingConfig, dep: &Deposit) -> Result<PackingSummary> {
    if dep.engine.is_empty() {
        return Err(crate::Error::Scene(format!(
            "no particle was injected by run.max_time = {:e} s (one every {:.3e} s)",
            spec.max_time(),
            spec.injection_period()
        )));
    }
    let e = &dep.engine;
    let (pp, pw) = e.contact_numbers();
    let in_bed = dep.bed.iter().filter(|&&b| b).count();
    if let Some(why) = no_bed(spec, dep, &pp, &pw) {
        return Err(crate::Error::Scene(why));
    }
    let s = &spec.structure;
    let width = e.config().width;
    let bed = Some(dep.bed.as_slice());
    let st = analyze(e.positions(), e.radii(), &pp, &pw, width, s, bed)?;
    Ok(PackingSummary {
        count: e.len(),
        requested: spec.deposition.count,
        adhesion_number: spec.adhesion_number(),
        adhesion_number_reduced: None,
        structure: st,
        settled: dep.settled,
        kinetic_energy_ratio: dep.kinetic_energy_ratio,
        steps: e.steps() - spec.run.extra_steps,
        particle_steps: dep.particle_steps,
        active_particle_steps: dep.active_particle_steps,
        dt: e.config().dt,
        collision_time: spec.collision_time(),
        simulated_time: e.time(),
        wall_time: dep.wall_time,
        particle_steps_per_s: dep.particle_steps as f64 / dep.wall_time.max(1e-9),
        packed_particle_steps_per_s: if spec.run.extra_steps > 0 {
            (spec.run.extra_steps * e.len() as u64) as f64 / dep.extra_wall_time.max(1e-9)
        } else {
            0.0
        },
        extra_steps: spec.run.extra_steps,
        threads: rayon::current_num_threads(),
        rebuilds: e.rebuilds(),
        breaks: e.breaks(),
        frozen: dep.frozen,
        bed_particles: in_bed,
        escaped: dep.escaped,
        team: dep.team,
    })
}

impl PackingSummary {
    /// Label the summary by the real set's adhesion number `real_ad` when the run used a
    /// reduced set (its own `Ad` is kept in `adhesion_number_reduced`).
    pub fn label_real(&mut self, real_ad: f64) {
        if real_ad != self.adhesion_number {
            self.adhesion_number_reduced = Some(self.adhesion_number);
            self.adhesion_number = real_ad;
        }
    }

    /// What kept the run from a complete, settled bed, in words (`None`: nothing).
    pub fn shortfall(&self, max_time: f64) -> Option<String> {
        if self.count < self.requested {
            Some(format!(
                "only {} of {} particles were injected by run.max_time = {max_time:e} s, and the bed did not settle",
                self.count, self.requested
            ))
        } else if !self.settled {
            Some(format!(
                "all {} particles were injected, but the bed did not settle by run.max_time = {max_time:e} s (kinetic energy ratio {:.3e})",
                self.count, self.kinetic_energy_ratio
            ))
        } else {
            None
        }
    }
}
