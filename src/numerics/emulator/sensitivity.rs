//! Sobol' indices of the emulator's mean.

use super::Emulator;
use crate::error::{Error, Result};
use crate::numerics::design::{Block, Design, DesignKind};
use crate::numerics::sobol::{sobol_indices, SobolIndex};

/// Sobol' indices of the emulator's predictive mean over `factors` independent factors:
/// `to_params` maps a point `u` of the open unit cube `(0, 1)^factors` (one coordinate
/// per factor, e.g. through each factor's inverse CDF) to the emulator's parameter
/// vector. The Saltelli matrices `A`, `B`, `AB_i` of `samples` base rows come from the
/// study's scrambled Sobol' design ([`Design`], kind `sobol`, seeded by `seed`), the
/// indices and their `resamples` bootstrap intervals from [`sobol_indices`].
///
/// The intervals cover only the Monte Carlo error of the Saltelli estimate on the
/// emulator's mean: not the emulator's own uncertainty (its predictive variance, the
/// seed noise left in its training means) nor its bias where it fits poorly; look at
/// [`Emulator::loo`] for those. Points `to_params` sends outside the training box are
/// extrapolations ([`Emulator::count_outside`]).
///
/// Errors: no resamples, a design the study would reject (see [`Design::new`]), or a parameter vector
/// the emulator cannot predict at (wrong length, not finite).
pub fn sobol_from_emulator(
    em: &Emulator,
    to_params: impl Fn(&[f64]) -> Vec<f64>,
    factors: usize,
    samples: usize,
    seed: u64,
    resamples: usize,
) -> Result<Vec<SobolIndex>> {
    if resamples == 0 {
        return Err(Error::Input("emulator: Sobol' indices need at least one bootstrap resample".into()));
    }
    let design = Design::new(DesignKind::Sobol, samples, seed, factors)?;
    let x: Vec<Vec<f64>> = (0..design.runs()).map(|r| to_params(&design.point(r))).collect();
    let (mean, _) = em.predict(&x);
    if let Some(r) = mean.iter().position(|m| !m.is_finite()) {
        return Err(Error::Input(format!(
            "emulator: cannot predict at parameter vector {:?} (Saltelli run {r})",
            x[r]
        )));
    }
    let (mut fa, mut fb) = (vec![0.0; samples], vec![0.0; samples]);
    let mut fab = vec![vec![0.0; samples]; factors];
    for (r, m) in mean.into_iter().enumerate() {
        match design.block(r) {
            Block::A(j) => fa[j] = m,
            Block::B(j) => fb[j] = m,
            Block::AB(i, j) => fab[i][j] = m,
            Block::Plain(_) => {} // a sobol design has none
        }
    }
    Ok(sobol_indices(&fa, &fb, &fab, resamples, seed))
}
