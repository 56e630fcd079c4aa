//! A checked calibration ([`CalibratePlan`], run by `run.rs`) and the record of one of
//! its packings ([`CalRun`], a row of the store `depositions.csv`): what the loop, the
//! validation, the results and the charts all read.

use super::observables::OBSERVABLES;
use super::spec::Spec;
use crate::io::Provenance;
use crate::study::resume::Record;
use crate::study::store::Row;

/// One finished deposition: the observables (NaN where the bed did not settle), and
/// why it failed (empty when it did not).
#[derive(Debug, Clone)]
pub struct CalRun {
    /// [`OBSERVABLES`] values.
    pub values: Vec<f64>,
    /// The reason the bed gave no structure, or empty.
    pub failure: String,
}

/// The store's numeric columns: the observables.
const COLUMNS: &[&str] = OBSERVABLES;

impl Record for CalRun {
    fn observable_names() -> &'static [&'static str] {
        COLUMNS
    }
    fn tail_names() -> &'static [&'static str] {
        &["failure"]
    }
    fn observables(&self) -> Vec<f64> {
        self.values.clone()
    }
    fn tail(&self) -> String {
        serde_json::Value::String(self.failure.clone()).to_string()
    }
    fn from_stored(row: &Row, tail: &str) -> Option<Self> {
        Some(Self { values: row.observables.clone(), failure: serde_json::from_str(tail).ok()? })
    }
}

/// A checked calibration, ready to run.
pub struct CalibratePlan {
    /// The checked file.
    pub spec: Spec,
    /// Its provenance.
    pub prov: Provenance,
}
