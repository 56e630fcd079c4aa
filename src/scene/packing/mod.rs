//! The deposition scene (model.md §7): adhesive spheres injected onto a wall in a
//! laterally periodic box until the bed is at rest, built on the DEM engine
//! [`crate::dem`]. Its parameters ([`config`]), the run ([`deposit()`]), the initial
//! cloud ([`cloud`]), the structure analysis of the bed ([`structure`]) and what a run
//! reports ([`summary`]).

pub mod bed;
pub mod cloud;
pub mod config;
pub mod deposit;
pub mod structure;
pub mod summary;

pub use config::{
    CheckedPacking, DepositionParams, DepositionScene, PackingConfig, PlannedPacking, RunParams, StructureParams,
};
pub use deposit::{deposit, Deposit};
pub use summary::{summarize, PackingSummary};
