//! Studies: jobs described by a TOML study file, run by `jkrdem run STUDY.toml`.
//!
//! Every kind reads the same shared sections ([`sections`]: `[particle]`, `[partner]`,
//! `[contact]`, `[reduction]`, `[integrator]`, `[deposition]`, `[run]`,
//! `[structure]`) plus its own, is planned into a checked [`Study`] ([`interface`], the
//! one thing every kind knows) by the table [`KINDS`] ([`kind`], the one file that knows
//! every kind), and runs with an [`Observer`](crate::observe::Observer).
//! Kinds: [`sweep`] (impact sweeps), [`fit`] (inversion of restitution data),
//! [`packing`] (one deposition), [`adhesion`] (packings against the adhesion number), [`reduce`] (stiffness-reduction studies, with
//! [`reduce::depositions`]), [`uq`] (uncertainty propagation), [`calibrate`] (parameters
//! calibrated to bulk packing measurements). Old spellings of keys are
//! refused by [`legacy`].

pub mod adhesion;
pub mod budget;
pub mod calibrate;
pub mod check;
pub mod file;
pub mod fit;
pub mod interface;
pub mod kind;
pub mod legacy;
pub mod oblique;
pub mod overrides;
pub mod packing;
pub mod reduce;
pub mod resume;
pub mod sections;
pub mod shard;
pub mod shared;
pub mod store;
pub mod sweep;
pub mod uq;
pub mod work;

pub use file::{load, StudyFile};
pub use interface::{RunOptions, Study, StudyOutcome};
pub use kind::{plan_only, plan_study, run_study, Kind, Planned, KINDS};
