//! The contact law: pair quantities, JKR normal force with hysteresis, damping
//! (and, for the packing engine, the tangential, twisting and rolling resistances).

pub mod batch;
pub mod damping;
pub mod full;
pub mod history;
pub mod jkr;
pub mod normal;
pub mod pair;
pub mod reduction;
pub mod resistance;

pub use damping::Damping;
pub use full::{ContactLaw, ContactLoad, Kinematics};
pub use history::ContactHistory;
pub use jkr::BreakRule;
pub use normal::{NormalContact, NormalLaw};
pub use pair::{Pair, Particle, Partner};
pub use resistance::Resistance;
