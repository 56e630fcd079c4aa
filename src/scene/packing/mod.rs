//! Deposition of adhesive spheres onto a wall in a laterally periodic box
//! (issue 4; model.md §7), built on the DEM engine [`crate::dem`] (particles,
//! neighbours, contacts, integration, thread team): the study ([`spec`]), the initial
//! cloud ([`cloud`]), the deposition run ([`deposit()`]), structure analysis
//! ([`structure`]) and output files ([`output`]).

pub mod cloud;
pub mod deposit;
pub mod output;
pub mod spec;
pub mod structure;

pub use deposit::{deposit, Deposit};
pub use output::{run_packing, PackingSummary};
pub use spec::PackingSpec;
