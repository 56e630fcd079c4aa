//! Other DEM codes: this model's parameters written in their conventions and read
//! back from them. One peer so far, LAMMPS `pair_style granular` ([`lammps`]); the
//! map, what it holds exactly and what only approximately: docs/lammps.md.
//!
//! Layer: above the studies (it reads study files, fit and calibration folders
//! through [`source`] and [`calibrated`], the one on the other; [`read`] picks one by
//! what a path is), below the binary.

pub mod calibrated;
pub mod lammps;
pub mod source;

use crate::error::{InvalidParam, Result};
use source::{ExportSource, Which};
use std::path::Path;

/// A study file (`*.toml`), a fit's output folder or a calibration's output folder
/// (refused where a target was unreachable: [`calibrated::read`] with `force`
/// exports it anyway), by what `path` is.
///
/// ```
/// use jkrdem::peer::{read, source::Which};
/// let s = read("studies/pack_peer.toml".as_ref(), Which::Reduced, None).unwrap();
/// assert_eq!(s.laws.len(), 2); // particle-particle and the floor
/// assert_eq!(s.max_speed, Some(0.5)); // the deposition's velocity
/// ```
pub fn read(path: &Path, which: Which, pp_surface_energy: Option<f64>) -> Result<ExportSource> {
    if calibrated::is_calibration(path) {
        return calibrated::read(path, which, pp_surface_energy, false);
    }
    if path.is_dir() {
        return source::from_fit(path, which, pp_surface_energy);
    }
    if !path.exists() {
        return Err(InvalidParam::new(
            "SOURCE",
            path.display(),
            "a study file (TOML), a fit's or a calibration's output folder",
        )
        .into());
    }
    let mut s = source::from_study(path, which)?;
    source::with_pp_surface_energy(&mut s, pp_surface_energy)?;
    Ok(s)
}
