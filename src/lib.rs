//! # jkrdem
//!
//! A fast adhesive (JKR) discrete element method for fine, sticky powders, after
//! Chen, Liu & Li, Chem. Eng. Sci. 193 (2019) 336. Data flows one way:
//! study file -> plan ([`study`]) -> scene ([`scene`]) -> engine -> law
//! ([`contact`]) -> observables -> writers ([`io`], [`report`]); progress flows back
//! through an [`observe::Observer`]. The map: docs/architecture.md.
//!
//! ```
//! use jkrdem::prelude::*;
//! let p = Particle::new(5e-6, 2500.0, 7e10, 0.17).unwrap();
//! let model = ImpactModel::new(p, Partner::RigidWall, 0.05, Damping::Restitution(0.9), BreakRule::Marshall).unwrap();
//! let r = model.impact(1.0, &Integrator::default()).unwrap();
//! assert!(r.e > 0.8 && r.e < 0.9);
//! ```
#![warn(missing_docs)]

pub mod contact;
pub mod dem;
pub mod error;
pub mod io;
pub mod numerics;
pub mod observe;
pub mod peer;
pub mod report;
pub mod scene;
pub mod study;

pub use error::{Error, Result};

/// The common types in one import.
pub mod prelude {
    pub use crate::contact::{BreakRule, Damping, NormalLaw, Pair, Particle, Partner};
    pub use crate::error::{Error, Result};
    pub use crate::scene::impact::batch::{grid, run_jobs, sweep, ImpactJob};
    pub use crate::scene::impact::sticking::{sticking_velocity, DEFAULT_REL_TOL};
    pub use crate::scene::impact::{Impact, ImpactModel, Integrator};
}

/// The tool version, recorded in every output.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
