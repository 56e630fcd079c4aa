//! Studies built on the engine. [`fit`]: the inversion of measured restitution curves
//! into DEM parameters (issue 3).

pub mod fit;
