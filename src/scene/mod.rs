//! Scenes: what is simulated. A head-on impact is one-dimensional ([`impact`], with its
//! parallel batches and the sticking-velocity search); an oblique impact adds the
//! tangential direction and the spin in the plane of impact ([`oblique`]); a deposition
//! packing needs the full 3D contact ([`packing`]).

pub mod impact;
pub mod oblique;
pub mod packing;
