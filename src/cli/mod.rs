//! The command line's own parts (the binary only; the library knows no clap or
//! indicatif): argument types and the flag-driven subcommands ([`args`]), and the
//! terminal observer ([`progress`]), and the LAMMPS export and import ([`peer`]).

pub mod args;
pub mod peer;
pub mod progress;
