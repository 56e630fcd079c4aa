//! What the command-line tests share.
// Each test binary uses a part of this module.
#![allow(dead_code)]

pub mod shipped;
pub mod uq;

/// The flags of a 5 um silica-like sphere for `jkrdem impact` and `sticking`.
pub const IMPACT_FLAGS: [&str; 12] = [
    "--radius",
    "5e-6",
    "--density",
    "2500",
    "--youngs",
    "7e10",
    "--poisson",
    "0.17",
    "--surface-energy",
    "0.05",
    "--restitution",
    "0.9",
];

/// The alumina sphere of the oblique-impact literature (d = 5 mm, E = 380 GPa,
/// nu = 0.23), no adhesion in effect: the particle flags of `jkrdem oblique`.
pub const ALUMINA: [&str; 10] =
    ["--radius", "2.5e-3", "--density", "4000", "--youngs", "3.8e11", "--poisson", "0.23", "--surface-energy", "1e-9"];
