//! What a study may ask of the machine: its estimated memory is checked at plan time,
//! before anything is allocated, against a limit (by default 3/4 of the machine's
//! physical memory, else 8 GiB; `--max-memory GIB` raises it on big machines). A study
//! past it is refused with the estimate and its work, so a typo like
//! `count = 1000000000` costs nothing.

use crate::error::{Error, Result};

/// Memory limit of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Budget {
    /// Largest estimated memory a study may need \[bytes\].
    pub max_memory: f64,
}

impl Default for Budget {
    /// 3/4 of the physical memory (`MemTotal` of /proc/meminfo), else 8 GiB.
    fn default() -> Self {
        let total = std::fs::read_to_string("/proc/meminfo").ok().and_then(|m| {
            let line = m.lines().find(|l| l.starts_with("MemTotal:"))?;
            let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
            Some(kib * 1024.0)
        });
        Self { max_memory: total.map_or(8.0 * GIB, |t| 0.75 * t) }
    }
}

/// One gibibyte \[bytes\].
pub const GIB: f64 = 1024.0 * 1024.0 * 1024.0;

/// Estimated bytes per deposited particle: state, neighbour list with contact
/// histories, cells, Voronoi analysis and output rows. Measured: a 20,000-particle
/// cloud peaks at 44 MB (1.8 KB per particle); twice that, for the contacts of a bed.
pub const BYTES_PER_PARTICLE: f64 = 4096.0;

/// Estimated bytes per impact of a sweep (job, result, CSV and JSON text). Measured:
/// 1e6 impacts (100 sets x 10,000 speeds) peak at 426 MB.
pub const BYTES_PER_IMPACT: f64 = 500.0;

/// Estimated bytes per kept posterior sample of a fit (chain, derived quantities,
/// CSV row). Measured: 1e6 samples peak at 285 MB.
pub const BYTES_PER_SAMPLE: f64 = 300.0;

impl Budget {
    /// Refuse `bytes` over the limit; `field` and `value` name the input that sets the
    /// size, `work` says what it would compute.
    ///
    /// ```
    /// use jkrdem::study::budget::Budget;
    /// let b = Budget { max_memory: 1e9 };
    /// assert!(b.check("deposition.count", 1000, 1000.0 * 2048.0, "").is_ok());
    /// let e = b.check("deposition.count", 1_000_000_000, 2.048e12, "").unwrap_err().to_string();
    /// assert!(e.contains("deposition.count") && e.contains("--max-memory"), "{e}");
    /// ```
    pub fn check(&self, field: &str, value: impl std::fmt::Display, bytes: f64, work: &str) -> Result<()> {
        if bytes.is_finite() && bytes <= self.max_memory {
            return Ok(());
        }
        Err(Error::Input(format!(
            "invalid {field} = {value}: it needs about {:.1} GiB of memory{}, over the limit of {:.1} GiB (3/4 of this machine's memory; raise it with --max-memory GIB on a bigger machine)",
            bytes / GIB,
            if work.is_empty() { String::new() } else { format!(" ({work})") },
            self.max_memory / GIB
        )))
    }
}
