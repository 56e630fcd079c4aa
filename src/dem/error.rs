//! Typed failures of the engine. They state what happened, where and when, in the
//! engine's own terms (its settings, [`super::EngineConfig`]); what to change in a
//! study file is the caller's to say (the deposition adds it, see
//! [`crate::scene::packing::deposit()`]).

use crate::error::{Error, InvalidParam};
use std::fmt;

/// The other side of a contact.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Counterpart {
    /// Another particle, by index.
    Particle(usize),
    /// The wall at `z = 0`.
    Wall,
}

impl From<Option<usize>> for Counterpart {
    /// `Some(j)`: particle `j`; `None`: the wall.
    fn from(j: Option<usize>) -> Self {
        j.map_or(Counterpart::Wall, Counterpart::Particle)
    }
}

impl fmt::Display for Counterpart {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Counterpart::Particle(j) => write!(f, "particle {j}"),
            Counterpart::Wall => write!(f, "the wall"),
        }
    }
}

/// A failure of the engine. `time` is the simulated time \[s\] and `step` the number
/// of steps completed when it was detected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DemError {
    /// A contact law could not be built from the settings (material or pair
    /// parameters out of range).
    #[error("{0}")]
    Param(#[from] InvalidParam),
    /// A contact overlap beyond the limit [`super::EngineConfig::max_overlap`]:
    /// `ratio` is the largest overlap / smaller radius of the evaluation (not a number
    /// where it was not finite), `i` and `other` the contact that has it.
    #[error(
        "overlap {ratio:.4} of the radius between particle {i} and {other} exceeds the limit max_overlap = {limit} at t = {time:.6e} s (step {step})"
    )]
    Overlap {
        /// The particle.
        i: usize,
        /// The other particle, or the wall.
        other: Counterpart,
        /// Overlap / smaller radius \[-\].
        ratio: f64,
        /// The limit \[-\].
        limit: f64,
        /// Simulated time \[s\].
        time: f64,
        /// Steps completed.
        step: u64,
    },
    /// A particle moved more than half the Verlet skin in one step (or by a distance
    /// that is not a number): a contact could be missed.
    #[error(
        "particle {i} moved {distance:.3e} m in one step, more than half the skin ({half_skin:.3e} m): contacts could be missed (t = {time:.6e} s, step {step})"
    )]
    StepTooLong {
        /// The particle.
        i: usize,
        /// Its displacement in the step \[m\].
        distance: f64,
        /// Half the skin \[m\].
        half_skin: f64,
        /// Simulated time \[s\].
        time: f64,
        /// Steps completed.
        step: u64,
    },
    /// A force or torque that is not finite after an evaluation.
    #[error("non-finite force or torque on particle {i} at t = {time:.6e} s (step {step})")]
    NonFinite {
        /// The first particle (lowest index) with such a load.
        i: usize,
        /// Simulated time \[s\].
        time: f64,
        /// Steps completed.
        step: u64,
    },
    /// An active contact was no longer among the candidate pairs at a rebuild: the
    /// particles moved apart by more than the skin between two rebuilds.
    #[error(
        "the active contact {i}-{j} fell out of the neighbour list (skin {skin:.3e} m too small for the motion; t = {time:.6e} s, step {step})"
    )]
    LostContact {
        /// First particle.
        i: usize,
        /// Second particle.
        j: usize,
        /// The skin \[m\].
        skin: f64,
        /// Simulated time \[s\].
        time: f64,
        /// Steps completed.
        step: u64,
    },
}

impl From<DemError> for Error {
    /// The engine's failure as the crate's error, without advice: a parameter error
    /// stays one, everything else is a [`Error::Simulation`] with the engine's text.
    /// Callers that know the study file add what to change (see
    /// [`crate::scene::packing::deposit()`]).
    fn from(e: DemError) -> Self {
        match e {
            DemError::Param(p) => Error::Param(p),
            e => Error::Simulation(e.to_string()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn failures_state_facts_and_name_no_study_keys() {
        let (time, step) = (1.5e-6, 42);
        let cases = [
            (
                DemError::Overlap { i: 3, other: Some(7).into(), ratio: 0.25, limit: 0.2, time, step },
                "overlap 0.2500 of the radius between particle 3 and particle 7 exceeds the limit max_overlap = 0.2",
            ),
            (
                DemError::Overlap { i: 3, other: None.into(), ratio: f64::NAN, limit: 0.2, time, step },
                "between particle 3 and the wall",
            ),
            (
                DemError::StepTooLong { i: 5, distance: 1e-6, half_skin: 7.5e-7, time, step },
                "particle 5 moved 1.000e-6 m in one step, more than half the skin (7.500e-7 m)",
            ),
            (DemError::NonFinite { i: 9, time, step }, "non-finite force or torque on particle 9"),
            (DemError::LostContact { i: 1, j: 2, skin: 1.5e-6, time, step }, "the active contact 1-2 fell out"),
        ];
        for (e, want) in cases {
            let msg = e.to_string();
            assert!(msg.contains(want) && msg.contains("step 42)"), "{msg}");
            assert!(!msg.contains("run.") && !msg.contains("time_step_factor"), "advice in {msg}");
            assert!(Error::from(e).to_string().starts_with("simulation failed: "));
        }
    }
}
