//! Deposition of adhesive spheres onto a wall in a laterally periodic box
//! (issue 4; model.md §7): the engine ([`engine`]), linked cells ([`cells`]), the
//! study ([`spec`]), the deposition run ([`deposit()`]), structure analysis
//! ([`structure`]), output files ([`output`]) and the spinning thread team ([`team`]).

pub mod cells;
pub mod cloud;
pub mod deposit;
pub mod engine;
pub mod output;
pub mod spec;
pub mod structure;
pub mod team;

pub use deposit::{deposit, Deposit};
pub use output::{run_packing, PackingSummary};
pub use spec::PackingSpec;
