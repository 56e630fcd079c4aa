//! What the command-line tests share.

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
