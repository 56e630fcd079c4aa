//! The adaptive stop of an uncertainty study (`[design.stop]`, `mc` designs): the
//! samples run in batches, and the study stops as soon as the 95% intervals of the
//! variance split of the primary observable ([`crate::numerics::stats::split_intervals`]) are as
//! narrow as asked, or when a budget is spent: the design's `samples`, or a number of
//! particle-steps. What ended it is reported.
//!
//! The decision depends only on the rows in the store, so a resumed study stops where
//! the uninterrupted one would.

use crate::error::{InvalidParam, Result};
use crate::numerics::stats::{split_intervals, SplitIntervals};
use serde::{Deserialize, Serialize};

/// `[design.stop]` as written in a study file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StopSpec {
    /// Stop when the 95% interval of the parameter share of the variance is narrower
    /// than this, in (0, 1].
    pub share_width: Option<f64>,
    /// Stop when the 95% interval of the parameter sd (the spread of the mean over the
    /// parameters, in the observable's units) is narrower than this, > 0.
    pub spread_width: Option<f64>,
    /// Samples per batch, >= 1. Default 8.
    pub batch: Option<usize>,
    /// Samples before the first check, >= 3. Default 8.
    pub min_samples: Option<usize>,
    /// Stop once the runs spent this many particle-steps (packing scenes), > 0.
    pub budget_particle_steps: Option<f64>,
}

/// A checked stop rule. Both widths, when given, must be met.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StopRule {
    /// Target width of the share's 95% interval.
    pub share_width: Option<f64>,
    /// Target width of the parameter sd's 95% interval.
    pub spread_width: Option<f64>,
    /// Samples per batch.
    pub batch: usize,
    /// Samples before the first check.
    pub min_samples: usize,
    /// Particle-steps budget.
    pub budget_particle_steps: Option<f64>,
}

/// Why a study stopped.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "reason", rename_all = "snake_case")]
pub enum StopReason {
    /// The intervals are as narrow as asked.
    Converged,
    /// Every sample of the design ran (`design.samples`) before the intervals were.
    SamplesSpent,
    /// The particle-steps budget is spent.
    BudgetSpent {
        /// Particle-steps spent.
        particle_steps: f64,
    },
}

impl StopReason {
    /// In words.
    pub fn describe(&self) -> String {
        match self {
            Self::Converged => "the intervals are as narrow as asked".into(),
            Self::SamplesSpent => "design.samples spent before the intervals were as narrow as asked".into(),
            Self::BudgetSpent { particle_steps } => {
                format!(
                    "particle-steps budget spent ({particle_steps:.3e}) before the intervals were as narrow as asked"
                )
            }
        }
    }
}

impl StopSpec {
    /// The checked rule for a design of `samples` samples with `replicas` replicas.
    pub fn rule(&self, samples: usize, replicas: usize) -> Result<StopRule> {
        if replicas < 2 {
            return Err(InvalidParam::new(
                "design.replicas",
                replicas,
                ">= 2 with [design.stop] (the split needs replicas)",
            )
            .into());
        }
        if self.share_width.is_none() && self.spread_width.is_none() {
            return Err(InvalidParam::new("design.stop", "no target", "share_width and/or spread_width").into());
        }
        if let Some(w) = self.share_width {
            if !(w > 0.0 && w <= 1.0) {
                return Err(InvalidParam::new("design.stop.share_width", w, "in (0, 1]").into());
            }
        }
        if let Some(w) = self.spread_width {
            if !(w.is_finite() && w > 0.0) {
                return Err(InvalidParam::new("design.stop.spread_width", w, "> 0 (the observable's units)").into());
            }
        }
        let batch = self.batch.unwrap_or(8);
        if batch == 0 {
            return Err(InvalidParam::new("design.stop.batch", batch, ">= 1").into());
        }
        let min_samples = self.min_samples.unwrap_or(8);
        if !(3..=samples).contains(&min_samples) {
            return Err(InvalidParam::new(
                "design.stop.min_samples",
                min_samples,
                format!("in [3, design.samples = {samples}]"),
            )
            .into());
        }
        if let Some(b) = self.budget_particle_steps {
            if !(b.is_finite() && b > 0.0) {
                return Err(InvalidParam::new("design.stop.budget_particle_steps", b, "> 0").into());
            }
        }
        Ok(StopRule {
            share_width: self.share_width,
            spread_width: self.spread_width,
            batch,
            min_samples,
            budget_particle_steps: self.budget_particle_steps,
        })
    }
}

impl StopRule {
    /// The sample counts at which the rule is checked: `min_samples`, then every
    /// `batch` more, and `samples` (the design's) last.
    ///
    /// ```
    /// use jkrdem::study::uq::stop::StopRule;
    /// let r = StopRule { share_width: Some(0.2), spread_width: None, batch: 8, min_samples: 10, budget_particle_steps: None };
    /// assert_eq!(r.checkpoints(30), vec![10, 18, 26, 30]);
    /// ```
    pub fn checkpoints(&self, samples: usize) -> Vec<usize> {
        let mut v: Vec<usize> = (0..).map(|k| self.min_samples + k * self.batch).take_while(|&n| n < samples).collect();
        v.push(samples);
        v
    }

    /// Whether the intervals of `groups` (the primary observable, one group of replicas
    /// per sample) are as narrow as asked; with the intervals.
    pub fn met(&self, groups: &[Vec<f64>]) -> (bool, Option<SplitIntervals>) {
        let Some(iv) = split_intervals(groups) else { return (false, None) };
        let width = |c: [f64; 2]| c[1] - c[0];
        let share = self.share_width.is_none_or(|w| width(iv.parameter_fraction_ci95) < w);
        let spread = self.spread_width.is_none_or(|w| width(iv.parameter_sd_ci95) < w);
        (share && spread, Some(iv))
    }

    /// Why to stop after `done` of `samples` samples with `spent` particle-steps, if so.
    pub fn decide(&self, groups: &[Vec<f64>], done: usize, samples: usize, spent: f64) -> Option<StopReason> {
        if self.met(groups).0 {
            Some(StopReason::Converged)
        } else if self.budget_particle_steps.is_some_and(|b| spent >= b) {
            Some(StopReason::BudgetSpent { particle_steps: spent })
        } else if done >= samples {
            Some(StopReason::SamplesSpent)
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn groups(n: usize, sp: f64) -> Vec<Vec<f64>> {
        let normal = |k: &[u64]| {
            crate::numerics::dist::phi_inv(crate::numerics::hash::unit(crate::numerics::hash::derive(9, k)))
        };
        (0..n as u64)
            .map(|i| {
                let p = sp * normal(&[i]);
                (0..3).map(|r| p + normal(&[i, r + 1])).collect()
            })
            .collect()
    }

    #[test]
    fn more_samples_narrow_the_share_until_the_rule_is_met() {
        let rule = StopSpec {
            share_width: Some(0.3),
            spread_width: None,
            batch: None,
            min_samples: None,
            budget_particle_steps: None,
        }
        .rule(400, 3)
        .unwrap();
        // Share 0.5: 8 samples leave a wide interval, 400 a narrow one.
        assert!(!rule.met(&groups(8, 1.0)).0);
        let (ok, iv) = rule.met(&groups(400, 1.0));
        let iv = iv.unwrap();
        assert!(ok, "{iv:?}");
        assert!(iv.parameter_fraction_ci95[0] < 0.5 && 0.5 < iv.parameter_fraction_ci95[1]);
        // The first checkpoint where it is met, and the budgets.
        let first = rule.checkpoints(400).into_iter().find(|&n| rule.met(&groups(n, 1.0)[..n]).0).unwrap();
        assert!(first > 8 && first < 400, "{first}");
        let g = groups(8, 1.0);
        assert_eq!(rule.decide(&g, 8, 400, 0.0), None);
        assert_eq!(rule.decide(&g, 400, 400, 0.0), Some(StopReason::SamplesSpent));
        let budget = StopRule { budget_particle_steps: Some(1e9), ..rule.clone() };
        assert_eq!(budget.decide(&g, 8, 400, 2e9), Some(StopReason::BudgetSpent { particle_steps: 2e9 }));
    }

    #[test]
    fn bad_rules_name_the_field() {
        let s = |w: f64| StopSpec {
            share_width: Some(w),
            spread_width: None,
            batch: None,
            min_samples: None,
            budget_particle_steps: None,
        };
        assert!(s(0.0).rule(10, 2).unwrap_err().to_string().contains("design.stop.share_width"));
        assert!(s(0.2).rule(10, 1).unwrap_err().to_string().contains("design.replicas"));
        assert!(s(0.2).rule(5, 2).unwrap_err().to_string().contains("design.stop.min_samples"));
        let none = StopSpec { share_width: None, ..s(0.1) };
        assert!(none.rule(10, 2).unwrap_err().to_string().contains("design.stop"));
    }
}
