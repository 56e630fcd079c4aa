//! Error types. Every user-facing failure is an [`Error`]; input errors map to exit code 2.
//!
//! The engine's typed failures ([`DemError`], in [`engine`]) live here too, so that
//! [`Error::Simulation`] carries them typed while this base layer imports nothing.

use std::fmt;

pub mod engine;

pub use engine::{Counterpart, DemError, EngineFailure};

/// A parameter outside its allowed range, reported as one line naming the
/// field, the value and the range.
#[derive(Debug, Clone, PartialEq)]
pub struct InvalidParam {
    /// The field as the user wrote it (`radius`, `--radius`, `particle.radius`).
    pub field: String,
    /// The offending value, as text.
    pub value: String,
    /// The allowed range, in words (`finite and > 0`).
    pub allowed: String,
    /// The file the value was read from, if the message names it (`study.toml`): the
    /// line then starts `study.toml: invalid ...`.
    pub file: Option<String>,
}

impl InvalidParam {
    /// A new error for `field` with `value` outside `allowed`.
    ///
    /// A value that is one number is written short: `1e300`, not 301 digits.
    ///
    /// ```
    /// use jkrdem::error::InvalidParam;
    /// assert_eq!(InvalidParam::new("spin", 1e300, "finite").value, "1e300");
    /// assert_eq!(InvalidParam::new("x", 2.5e-9, "> 0").value, "2.5e-9");
    /// assert_eq!(InvalidParam::new("x", 0.25, "> 0").value, "0.25");
    /// ```
    pub fn new(field: impl Into<String>, value: impl fmt::Display, allowed: impl Into<String>) -> Self {
        Self { field: field.into(), value: short_number(value.to_string()), allowed: allowed.into(), file: None }
    }

    /// A new error with `value` exactly as given (a TOML or JSON value as the file
    /// holds it), not written short.
    ///
    /// ```
    /// use jkrdem::error::InvalidParam;
    /// assert_eq!(InvalidParam::as_written("kind", "1000000000", "a string").value, "1000000000");
    /// ```
    pub fn as_written(field: impl Into<String>, value: impl fmt::Display, allowed: impl Into<String>) -> Self {
        Self { field: field.into(), value: value.to_string(), allowed: allowed.into(), file: None }
    }

    /// Name the file the value was read from, written first in the message.
    ///
    /// ```
    /// use jkrdem::error::InvalidParam;
    /// let e = InvalidParam::new("name", "\"a b\"", "letters").in_file("s.toml");
    /// assert_eq!(e.to_string(), "s.toml: invalid name = \"a b\": allowed letters");
    /// ```
    pub fn in_file(mut self, file: impl fmt::Display) -> Self {
        self.file = Some(file.to_string());
        self
    }

    /// Prefix the field with the study-file section it came from: `particle.radius`.
    pub fn in_section(mut self, section: &str) -> Self {
        self.field = format!("{section}.{}", self.field);
        self
    }
}

/// `text` in short scientific form when it is one number of more than 8 characters
/// that Rust wrote out in full (`1000000000` -> `1e9`, `0.0000001` -> `1e-7`); any
/// other text unchanged.
fn short_number(text: String) -> String {
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() && text.len() > 8 && !text.contains(['e', 'E']) => {
            let sci = format!("{v:e}");
            if sci.len() < text.len() {
                sci
            } else {
                text
            }
        }
        _ => text,
    }
}

impl fmt::Display for InvalidParam {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(file) = &self.file {
            write!(f, "{file}: ")?;
        }
        write!(f, "invalid {} = {}: allowed {}", self.field, self.value, self.allowed)
    }
}

impl std::error::Error for InvalidParam {}

/// All errors of the library.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A parameter outside its allowed range (exit code 2).
    #[error("{0}")]
    Param(#[from] InvalidParam),
    /// Input that cannot be used: a malformed study or data file (exit code 2).
    #[error("{0}")]
    Input(String),
    /// The DEM engine detected a failure (a diagnosis, not numbers): its typed
    /// [`DemError`], with what to change where the caller knew it (exit code 1; boxed
    /// to keep every `Result` small).
    #[error("simulation failed: {0}")]
    Simulation(Box<EngineFailure>),
    /// A scene's own computation failed outside the DEM engine: the impact model found
    /// no rebound or no root, a packing has no particles or no Voronoi cell to analyse,
    /// a run was not what its study needs (exit code 1; the same one-line prefix as
    /// [`Error::Simulation`]).
    #[error("simulation failed: {0}")]
    Scene(String),
    /// A numerical analysis failed: a fit, an optimiser, an emulator or a posterior
    /// that gives no answer for these data (exit code 1; the same one-line prefix as
    /// [`Error::Simulation`]).
    #[error("simulation failed: {0}")]
    Analysis(String),
    /// A result could not be serialised or charted (a bug or an unrepresentable value;
    /// exit code 1).
    #[error("cannot write the report: {0}")]
    Report(String),
    /// The observer asked to stop (Ctrl-C); finished work is kept (exit code 130).
    #[error("interrupted; rerun the same command to resume where the study supports it")]
    Cancelled,
    /// An I/O failure while reading or writing files.
    #[error("{context}: {source}")]
    Io {
        /// What was being done.
        context: String,
        /// The underlying error.
        source: std::io::Error,
    },
}

impl Error {
    /// Exit code for the command line: 2 for bad input, 130 when interrupted, 1 for
    /// everything else.
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Param(_) | Error::Input(_) => 2,
            Error::Cancelled => 130,
            _ => 1,
        }
    }

    /// The reason a run failed, without the `simulation failed: ` prefix: for an
    /// engine failure ([`Error::Simulation`]), a scene's ([`Error::Scene`]) or an
    /// analysis's ([`Error::Analysis`]); `None` for every other error. The studies that
    /// keep a failed run as a row with its reason use it.
    ///
    /// ```
    /// use jkrdem::Error;
    /// assert_eq!(Error::Scene("no rebound found".into()).failure().as_deref(), Some("no rebound found"));
    /// assert_eq!(Error::Input("bad".into()).failure(), None);
    /// ```
    pub fn failure(&self) -> Option<String> {
        match self {
            Error::Simulation(f) => Some(f.to_string()),
            Error::Scene(why) | Error::Analysis(why) => Some(why.clone()),
            _ => None,
        }
    }

    /// An I/O error with its context.
    pub fn io(context: impl Into<String>, source: std::io::Error) -> Self {
        Error::Io { context: context.into(), source }
    }
}

/// Result alias of the library.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Checks on parameter values, each returning the value or an [`InvalidParam`].
pub mod check {
    use super::InvalidParam;

    /// Finite and strictly positive.
    pub fn positive(field: &str, v: f64) -> Result<f64, InvalidParam> {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(InvalidParam::new(field, v, "finite and > 0"))
        }
    }

    /// Finite and non-negative.
    pub fn non_negative(field: &str, v: f64) -> Result<f64, InvalidParam> {
        if v.is_finite() && v >= 0.0 {
            Ok(v)
        } else {
            Err(InvalidParam::new(field, v, "finite and >= 0"))
        }
    }

    /// Poisson ratio in the open interval (-1, 0.5).
    pub fn poisson(field: &str, v: f64) -> Result<f64, InvalidParam> {
        if v.is_finite() && v > -1.0 && v < 0.5 {
            Ok(v)
        } else {
            Err(InvalidParam::new(field, v, "in (-1, 0.5)"))
        }
    }

    /// Restitution coefficient in (0, 1].
    pub fn restitution(field: &str, v: f64) -> Result<f64, InvalidParam> {
        if v.is_finite() && v > 0.0 && v <= 1.0 {
            Ok(v)
        } else {
            Err(InvalidParam::new(field, v, "in (0, 1]"))
        }
    }

    /// A sweep list without repeated values: the first repeat is named (`field[k]`, its
    /// value, and the index it repeats).
    ///
    /// ```
    /// use jkrdem::error::check::distinct;
    /// assert!(distinct("sweep.velocities", &[1.0, 2.0]).is_ok());
    /// let e = distinct("sweep.velocities", &[1.0, 2.0, 1.0]).unwrap_err();
    /// assert_eq!(e.field, "sweep.velocities[2]");
    /// ```
    pub fn distinct(field: &str, values: &[f64]) -> Result<(), InvalidParam> {
        // Sorted by value then index (n log n, for long generated lists): a repeat is
        // next to its first occurrence; the earliest repeat in the list is reported.
        let mut order: Vec<usize> = (0..values.len()).collect();
        order.sort_by(|&a, &b| values[a].total_cmp(&values[b]).then(a.cmp(&b)));
        let repeat =
            order.windows(2).filter(|w| values[w[0]] == values[w[1]]).map(|w| (w[1], w[0])).min_by_key(|&(k, _)| k);
        match repeat {
            None => Ok(()),
            Some((k, _)) => {
                let j = values[..k].iter().position(|w| *w == values[k]).unwrap_or(0);
                Err(InvalidParam::new(
                    format!("{field}[{k}]"),
                    values[k],
                    format!("values that differ (a repeat of {field}[{j}])"),
                ))
            }
        }
    }

    /// In the open interval (lo, hi).
    pub fn open_range(field: &str, v: f64, lo: f64, hi: f64) -> Result<f64, InvalidParam> {
        if v.is_finite() && v > lo && v < hi {
            Ok(v)
        } else {
            Err(InvalidParam::new(field, v, format!("in ({lo}, {hi})")))
        }
    }
}
