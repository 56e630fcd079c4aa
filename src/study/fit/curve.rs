//! Evaluating a candidate curve `e(v; alpha, v_c0) = Phi(alpha, v / v_c0)`: from the
//! master table, or directly by the impact batch engine.

use super::known::KnownProperties;
use super::master::MasterTable;
use crate::error::Result;
use crate::scene::impact::batch::sweep;
use crate::scene::impact::sticking::damping_factor;
use crate::scene::impact::Integrator;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

/// How curves are evaluated.
#[derive(Debug)]
pub enum Evaluator {
    /// Interpolated from a master table (direct engine calls off the table).
    Table(Arc<MasterTable>),
    /// Every point run by the impact batch engine ([`sweep`], in parallel).
    Direct {
        /// The known properties (the model is rebuilt per candidate).
        known: KnownProperties,
        /// Integrator.
        integ: Integrator,
        /// Impact evaluations so far.
        impacts: AtomicU64,
    },
}

impl Evaluator {
    /// A direct evaluator for `known`.
    pub fn direct(known: KnownProperties, integ: Integrator) -> Self {
        Evaluator::Direct { known, integ, impacts: AtomicU64::new(0) }
    }

    /// Restitution \[-\] at speeds `v` \[m/s\] for damping `alpha` \[-\] and undamped sticking
    /// velocity `v_c0` \[m/s\]. NaN for an impossible candidate.
    pub fn curve(&self, alpha: f64, v_c0: f64, v: &[f64]) -> Vec<f64> {
        match self {
            Evaluator::Table(t) => v.iter().map(|&x| t.e(alpha, x / v_c0)).collect(),
            Evaluator::Direct { known, integ, impacts } => {
                impacts.fetch_add(v.len() as u64, Ordering::Relaxed);
                let run = || -> Result<Vec<f64>> {
                    let gamma = known.surface_energy(v_c0)?;
                    let m = known.model(gamma, alpha)?;
                    Ok(sweep(&m, v, integ)?.iter().map(|r| r.e).collect())
                };
                run().unwrap_or_else(|_| vec![f64::NAN; v.len()])
            }
        }
    }

    /// Damping factor `v_s / v_c0` \[-\] for `alpha` (table or engine).
    pub fn damping_factor(&self, alpha: f64) -> f64 {
        match self {
            Evaluator::Table(t) => t.damping_factor(alpha),
            Evaluator::Direct { known, integ, impacts } => {
                impacts.fetch_add(36, Ordering::Relaxed);
                damping_factor(alpha, known.rule, integ, 1e-10).unwrap_or(f64::NAN)
            }
        }
    }

    /// Impact evaluations made during fitting (table: off-table fallbacks only;
    /// direct: every point, and about 36 per sticking search).
    pub fn impacts(&self) -> u64 {
        match self {
            Evaluator::Table(t) => t.fallback_impacts(),
            Evaluator::Direct { impacts, .. } => impacts.load(Ordering::Relaxed),
        }
    }

    /// `"table"` or `"direct"`.
    pub fn kind(&self) -> &'static str {
        match self {
            Evaluator::Table(_) => "table",
            Evaluator::Direct { .. } => "direct",
        }
    }
}
