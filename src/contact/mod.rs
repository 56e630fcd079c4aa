//! The contact law: pair quantities, JKR normal force with hysteresis, damping
//! (and, for the packing engine, the tangential, twisting and rolling resistances).

pub mod damping;
pub mod jkr;
pub mod normal;
pub mod pair;
pub mod reduction;

pub use damping::Damping;
pub use jkr::BreakRule;
pub use normal::{NormalContact, NormalLaw};
pub use pair::{Pair, Particle, Partner};
