//! The `[emulator]` table of an uncertainty study ([`EmulatorSpec`]) and its checked
//! settings ([`EmulatorSettings`]), which the plan (`run.rs`) carries and the emulated
//! study (`emulated/`) runs by: a leaf, so that the two need not import each other.

use crate::error::InvalidParam;
use crate::numerics::emulator::KernelKind;
use serde::{Deserialize, Serialize};

/// `[emulator]` as written in a study file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EmulatorSpec {
    /// Samples of the space-filling start, `>= d + 2` (default `max(2 d + 4, 8)`, `d`
    /// the number of sampled parameters).
    pub initial: Option<usize>,
    /// Samples added where the emulator is least certain (default: `initial`).
    pub sequential: Option<usize>,
    /// Samples added per round, >= 1 (default 4).
    pub batch: Option<usize>,
    /// `matern52` (default) or `squared_exp`.
    pub kernel: Option<String>,
    /// Joint posterior draws of the emulator behind every interval, in [20, 100000]
    /// (default 400).
    pub draws: Option<usize>,
    /// Pool points the draws are taken at, in [10, 2000] (default 300; the whole pool if
    /// smaller).
    pub draw_points: Option<usize>,
    /// Base rows of the Saltelli design of the emulated Sobol' indices, in [64, 1e6]
    /// (default 4096).
    pub sobol_samples: Option<usize>,
    /// Samples with a replica that did not settle (scenes with a `settled` observable):
    /// `drop` (default) leaves them out of the emulators the answer comes from, `keep`
    /// trains on them. The sequential design always sees them.
    pub unsettled: Option<String>,
}

/// Checked `[emulator]` settings.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EmulatorSettings {
    /// Space-filling start.
    pub initial: usize,
    /// Sequential additions.
    pub sequential: usize,
    /// Additions per round.
    pub batch: usize,
    /// Covariance function.
    pub kernel: KernelKind,
    /// Joint posterior draws.
    pub draws: usize,
    /// Pool points of the draws.
    pub draw_points: usize,
    /// Saltelli base rows.
    pub sobol_samples: usize,
    /// Whether samples with an unsettled replica are left out of the final emulators.
    pub drop_unsettled: bool,
}

impl EmulatorSpec {
    /// Check against a pool of `pool` samples of `d` parameters with `replicas` replicas.
    pub fn settings(
        &self,
        d: usize,
        pool: usize,
        replicas: usize,
    ) -> std::result::Result<EmulatorSettings, InvalidParam> {
        if replicas < 2 {
            return Err(InvalidParam::new(
                "design.replicas",
                replicas,
                ">= 2 with [emulator] (the replicas measure the seed noise, the emulator's nugget)",
            ));
        }
        let initial = self.initial.unwrap_or((2 * d + 4).max(8));
        if initial < d + 2 || initial > pool {
            return Err(InvalidParam::new(
                "emulator.initial",
                initial,
                format!("in [{}, {pool}] (d + 2 for {d} parameters, at most design.samples)", d + 2),
            ));
        }
        let sequential = self.sequential.unwrap_or(initial).min(pool - initial);
        if let Some(s) = self.sequential.filter(|&s| s > pool - initial) {
            return Err(InvalidParam::new(
                "emulator.sequential",
                s,
                format!("in [0, {}] (design.samples - emulator.initial)", pool - initial),
            ));
        }
        let batch = self.batch.unwrap_or(4);
        if batch == 0 {
            return Err(InvalidParam::new("emulator.batch", batch, ">= 1"));
        }
        let kernel = match self.kernel.as_deref().unwrap_or("matern52") {
            "matern52" => KernelKind::Matern52,
            "squared_exp" => KernelKind::SquaredExp,
            k => return Err(InvalidParam::new("emulator.kernel", k, "matern52 or squared_exp")),
        };
        let draws = self.draws.unwrap_or(400);
        if !(20..=100_000).contains(&draws) {
            return Err(InvalidParam::new("emulator.draws", draws, "in [20, 100000]"));
        }
        let draw_points = self.draw_points.unwrap_or(300);
        if !(10..=2000).contains(&draw_points) {
            return Err(InvalidParam::new("emulator.draw_points", draw_points, "in [10, 2000]"));
        }
        let sobol_samples = self.sobol_samples.unwrap_or(4096);
        if !(64..=1_000_000).contains(&sobol_samples) {
            return Err(InvalidParam::new("emulator.sobol_samples", sobol_samples, "in [64, 1000000]"));
        }
        let drop_unsettled = match self.unsettled.as_deref().unwrap_or("drop") {
            "drop" => true,
            "keep" => false,
            u => return Err(InvalidParam::new("emulator.unsettled", u, "drop or keep")),
        };
        Ok(EmulatorSettings {
            initial,
            sequential,
            batch,
            kernel,
            draws,
            draw_points: draw_points.min(pool),
            sobol_samples,
            drop_unsettled,
        })
    }
}
