//! The engine: parallel batches of impacts and the sticking-velocity finder.

pub mod batch;
pub mod sticking;
