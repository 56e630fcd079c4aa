//! Scenes: what is simulated. A head-on impact is one-dimensional ([`impact`], with its
//! parallel batches and the sticking-velocity search); a deposition packing needs the
//! full 3D contact ([`packing`]).

pub mod impact;
pub mod packing;
