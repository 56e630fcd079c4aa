//! The contact law: pair quantities, JKR normal force with hysteresis, damping
//! (and, for the packing engine, the tangential, twisting and rolling resistances).
//!
//! The full law is written once, in `law` (crate-internal), over a lane type
//! (`lane`: `f64` or four lanes `F4`); [`full::evaluate`] runs it for one contact,
//! the crate-internal `batch` for four at a time, with the same bits.

pub(crate) mod batch;
pub mod damping;
pub mod full;
pub mod history;
pub mod jkr;
mod lane;
mod law;
pub mod normal;
pub mod pair;
pub mod params;
pub mod reduction;
pub mod resistance;
mod vec3;

pub use damping::Damping;
pub use full::{ContactLoad, Kinematics};
pub use history::ContactHistory;
pub use jkr::BreakRule;
pub use normal::NormalContact;
pub use pair::{Pair, Particle, Partner};
pub use params::{ContactLaw, NormalLaw};
pub use resistance::{Resistance, SlipRule};
