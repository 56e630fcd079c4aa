//! Typed failures of the DEM engine ([`DemError`]) and the engine failure as the crate
//! reports it ([`EngineFailure`]: the engine's facts, and what to change where the
//! caller knows the study file).
//!
//! They live in the base layer, beside [`super::Error`], so that the crate's error can
//! carry them typed without the base importing the engine: the engine (`dem`) produces
//! them and re-exports them as `dem::DemError` and `dem::Counterpart`. They state what
//! happened, where and when, in the engine's own terms (its settings,
//! `dem::EngineConfig`); what to change in a study file is the caller's to say (the
//! deposition, `scene::packing::deposit`, adds it as [`EngineFailure::advice`]).

use super::{Error, InvalidParam};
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
    /// A contact overlap beyond the limit `dem::EngineConfig::max_overlap`:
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

impl DemError {
    /// The failure's name in snake case, for callers that report it without matching
    /// (the Python package's `SimulationError.kind`): `param`, `overlap`,
    /// `step_too_long`, `non_finite`, `lost_contact`.
    ///
    /// ```
    /// use jkrdem::error::DemError;
    /// assert_eq!(DemError::NonFinite { i: 0, time: 0.0, step: 0 }.kind(), "non_finite");
    /// ```
    pub fn kind(&self) -> &'static str {
        match self {
            DemError::Param(_) => "param",
            DemError::Overlap { .. } => "overlap",
            DemError::StepTooLong { .. } => "step_too_long",
            DemError::NonFinite { .. } => "non_finite",
            DemError::LostContact { .. } => "lost_contact",
        }
    }
}

/// An engine failure as the crate reports it ([`Error::Simulation`]): the engine's
/// typed failure, what the caller was doing, and what to change where the caller knows
/// the study file. Its one line is `{during}: {error}{advice}`.
///
/// ```
/// use jkrdem::error::{DemError, EngineFailure, Error};
/// let e = DemError::NonFinite { i: 4, time: 1e-6, step: 7 };
/// let f = EngineFailure::new(e.clone()).with_advice("; reduce run.time_step_factor");
/// assert_eq!(f.to_string(), format!("{e}; reduce run.time_step_factor"));
/// assert!(matches!(Error::from(f).exit_code(), 1));
/// assert!(EngineFailure::new(e).during("rate probe").to_string().starts_with("rate probe: non-finite"));
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct EngineFailure {
    /// The engine's failure, in its own terms.
    pub error: DemError,
    /// What the caller was doing (`rate probe`), written before the engine's text.
    pub during: Option<String>,
    /// What to change, appended as written, its separator included
    /// (`; reduce run.time_step_factor or raise run.skin`).
    pub advice: Option<String>,
}

impl EngineFailure {
    /// The engine's failure, without context or advice.
    pub fn new(error: DemError) -> Self {
        Self { error, during: None, advice: None }
    }

    /// With what to change, appended as written (its separator included).
    pub fn with_advice(mut self, advice: impl Into<String>) -> Self {
        self.advice = Some(advice.into());
        self
    }

    /// With what the caller was doing, written before the engine's text.
    pub fn during(mut self, what: impl Into<String>) -> Self {
        self.during = Some(what.into());
        self
    }
}

impl fmt::Display for EngineFailure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(d) = &self.during {
            write!(f, "{d}: ")?;
        }
        write!(f, "{}", self.error)?;
        if let Some(a) = &self.advice {
            write!(f, "{a}")?;
        }
        Ok(())
    }
}

impl std::error::Error for EngineFailure {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&self.error)
    }
}

impl From<EngineFailure> for Error {
    fn from(f: EngineFailure) -> Self {
        Error::Simulation(Box::new(f))
    }
}

impl From<DemError> for Error {
    /// The engine's failure as the crate's error, without advice: a parameter error
    /// stays one, everything else is an [`Error::Simulation`] carrying it typed.
    /// Callers that know the study file add what to change (see
    /// `scene::packing::deposit`).
    fn from(e: DemError) -> Self {
        match e {
            DemError::Param(p) => Error::Param(p),
            e => Error::Simulation(Box::new(EngineFailure::new(e))),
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
            let err = Error::from(e.clone());
            assert_eq!(err.to_string(), format!("simulation failed: {msg}"));
            // Compared by kind and text: the overlap of NaN is not equal to itself.
            assert!(matches!(&err, Error::Simulation(f) if f.error.kind() == e.kind() && f.error.to_string() == msg));
            assert!(matches!(&err, Error::Simulation(f) if f.advice.is_none() && f.during.is_none()));
        }
    }

    #[test]
    fn a_parameter_error_of_the_engine_stays_a_parameter_error() {
        let p = InvalidParam::new("radius", -1.0, "finite and > 0");
        let e = Error::from(DemError::Param(p.clone()));
        assert!(matches!(&e, Error::Param(q) if *q == p));
        assert_eq!(e.exit_code(), 2);
    }

    #[test]
    fn the_advice_follows_the_facts_in_one_line() {
        let e = DemError::StepTooLong { i: 0, distance: 2e-6, half_skin: 1e-6, time: 0.0, step: 1 };
        let f = EngineFailure::new(e.clone()).with_advice("; raise run.skin");
        let err = Error::from(f);
        assert_eq!(err.to_string(), format!("simulation failed: {e}; raise run.skin"));
        assert_eq!(err.exit_code(), 1);
        assert_eq!(err.failure().as_deref(), Some(format!("{e}; raise run.skin").as_str()));
    }
}
