//! Scenes: what is simulated. A head-on impact is one-dimensional ([`impact`]).

pub mod impact;
pub mod packing;
