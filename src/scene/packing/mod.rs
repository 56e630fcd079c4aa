//! The deposition scene (model.md §7): adhesive spheres injected onto a wall in a
//! laterally periodic box until the bed is at rest. Its parameters ([`config`]), the
//! run ([`deposit()`]), the initial cloud ([`cloud`]), the structure analysis of the
//! bed ([`structure`]) and what a run reports ([`summary`]). The particle engine it
//! runs on is [`crate::scene::packing::engine`].

pub mod cells;
pub mod cloud;
pub mod config;
pub mod deposit;
pub mod engine;
pub mod structure;
pub mod summary;
pub mod team;

pub use config::{DepositionParams, PackingConfig, RunParams, StructureParams};
pub use deposit::{deposit, Deposit};
pub use summary::{summarize, PackingSummary};
