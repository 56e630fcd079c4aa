//! Shards: run `K` of `N` takes the design runs `r` with `r mod N = K` and writes its own
//! store; merging checks that every shard is there and that together they hold every
//! run exactly once.

use crate::error::{Error, InvalidParam, Result};
use std::path::{Path, PathBuf};

/// One share of a study: shard `k` of `n`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// This shard, `0 <= k < n`.
    pub k: usize,
    /// Number of shards, `>= 1`.
    pub n: usize,
}

impl Shard {
    /// Parse `K/N` (field `--shard`).
    ///
    /// ```
    /// use jkrdem::study::shard::Shard;
    /// assert_eq!(Shard::parse("2/4").unwrap(), Shard { k: 2, n: 4 });
    /// assert!(Shard::parse("4/4").is_err());
    /// ```
    pub fn parse(s: &str) -> Result<Self, InvalidParam> {
        let bad = || InvalidParam::new("--shard", s, "K/N with integers 0 <= K < N");
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let (k, n): (usize, usize) = (k.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
        if n == 0 || k >= n {
            return Err(bad());
        }
        Ok(Self { k, n })
    }

    /// Whether design run `r` belongs to this shard.
    pub fn owns(&self, r: usize) -> bool {
        r % self.n == self.k
    }

    /// This shard's store file name: `samples.shard-K-of-N.csv`.
    pub fn file_name(&self) -> String {
        format!("samples.shard-{}-of-{}.csv", self.k, self.n)
    }
}

/// The shard stores present in `dir`: every `samples.shard-K-of-N.csv`, all with one
/// `N` and every `K` in `0..N`, else an input error naming what is missing.
pub fn shard_files(dir: &Path) -> Result<Vec<(Shard, PathBuf)>> {
    let rd = std::fs::read_dir(dir).map_err(|e| Error::io(format!("cannot list {}", dir.display()), e))?;
    let mut found = vec![];
    for e in rd.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        if let Some(mid) = name.strip_prefix("samples.shard-").and_then(|s| s.strip_suffix(".csv")) {
            if let Some((k, n)) = mid.split_once("-of-") {
                if let (Ok(k), Ok(n)) = (k.parse::<usize>(), n.parse::<usize>()) {
                    if k < n {
                        found.push((Shard { k, n }, e.path()));
                    }
                }
            }
        }
    }
    found.sort_by_key(|s| (s.0.n, s.0.k));
    let n = match found.first() {
        None => {
            return Err(Error::Input(format!("{}: no shard stores samples.shard-K-of-N.csv to merge", dir.display())))
        }
        Some(s) => s.0.n,
    };
    if found.iter().any(|s| s.0.n != n) {
        return Err(Error::Input(format!("{}: shard stores of different shard counts N", dir.display())));
    }
    let missing: Vec<String> = (0..n).filter(|k| !found.iter().any(|s| s.0.k == *k)).map(|k| k.to_string()).collect();
    if !missing.is_empty() {
        return Err(Error::Input(format!(
            "{}: shard(s) {} of {n} missing (samples.shard-K-of-{n}.csv)",
            dir.display(),
            missing.join(", ")
        )));
    }
    Ok(found)
}
