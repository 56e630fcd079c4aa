//! The results of a finished calibration ([`Calibrated`]: every number the loop made,
//! kept together so that other outputs can be drawn from it) and their files:
//! `calibration.json` and `posterior.csv`, the warnings and the summary line.

use super::identify::{self, Across, Advice, Response, Ridge};
use super::parameter::Scale;
use super::planned::{CalRun, CalibratePlan};
use super::posterior::{self, Emulated, Samples};
use super::validation::{self, Packed};
use crate::error::Result;
use crate::io::{table, OutputDir, Provenance};
use crate::study::interface::StudyOutcome;
use crate::study::resume;
use serde::Serialize;

/// Everything a finished calibration holds.
pub struct Calibrated<'a> {
    /// The plan (checked file and provenance).
    pub plan: &'a CalibratePlan,
    /// The pool of unit points (box corners and Latin hypercube) of the start and of
    /// the reachability check.
    pub box_pool: Vec<Vec<f64>>,
    /// The design points run, unit coordinates.
    pub points: Vec<Vec<f64>>,
    /// Their depositions (per point: variant slot `i`, seed `s` at `i seeds + s`).
    pub runs: Vec<Vec<CalRun>>,
    /// The emulator of each target.
    pub models: Vec<Emulated>,
    /// The posterior samples.
    pub post: Samples,
    /// Sequential rounds done.
    pub rounds: usize,
    /// Why the design stopped.
    pub stop: String,
    /// The validation packings.
    pub validation: Vec<Packed>,
    /// Emulators of every observable in every variant run (targeted or not).
    pub responses: Vec<Response>,
    /// Warnings of the loop (an observable with no emulator).
    pub notes: Vec<String>,
    /// Depositions reused from and run into the store.
    pub reused_ran: (usize, usize),
}

/// One parameter of `calibration.json`.
#[derive(Debug, Serialize)]
pub struct ParameterResult {
    /// The dotted key.
    pub name: String,
    /// Posterior mean, the key's units.
    pub mean: f64,
    /// Posterior sd.
    pub sd: f64,
    /// 2.5% quantile.
    pub q025: f64,
    /// 97.5% quantile.
    pub q975: f64,
    /// Posterior sd of the unit coordinate below half the prior's (1 / sqrt 12).
    pub identifiable: bool,
    /// Posterior sd over prior sd, unit coordinate.
    pub sd_ratio: f64,
    /// `linear` or `log`.
    pub scale: &'static str,
    /// The bounds.
    pub low: f64,
    /// Upper bound.
    pub high: f64,
    /// `as written` (no `[reduction]` in the scene) or `real: ...` and what the packing
    /// runs at ([`super::real::statements`]).
    pub value: String,
}

/// One target of `calibration.json`: the emulator's prediction over the posterior.
#[derive(Debug, Serialize)]
pub struct Predicted {
    /// The observable.
    pub observable: String,
    /// The scene variant.
    pub variant: String,
    /// Mean prediction over posterior draws.
    pub mean: f64,
    /// Its sd (spread over the draws and the emulator variance).
    pub sd: f64,
    /// Seed-to-seed sd of one packing.
    pub seed_sd: f64,
    /// The target.
    pub target: f64,
    /// Its sd.
    pub target_sd: f64,
    /// No point of the box within 3 combined sd of the target.
    pub unreachable: bool,
    /// The prediction nearest the target in the box (mean, sd) and its misfit in sd.
    pub nearest: [f64; 3],
}

impl Calibrated<'_> {
    /// The parameters' posterior summaries (physical units) and statements.
    pub fn parameters(&self) -> Result<Vec<ParameterResult>> {
        let spec = &self.plan.spec;
        let prior_sd = 1.0 / 12f64.sqrt();
        let mean_u: Vec<f64> = (0..spec.parameters.len()).map(|j| self.post.mean_sd(j).0).collect();
        let x: Vec<f64> = spec.parameters.iter().zip(&mean_u).map(|(p, u)| p.physical(*u)).collect();
        let values = super::real::statements(spec, &x)?;
        Ok(spec
            .parameters
            .iter()
            .zip(values)
            .enumerate()
            .map(|(j, (p, value))| {
                let x: Vec<f64> = self.post.u.iter().map(|u| p.physical(u[j])).collect();
                let (mean, sd, q025, q975) = posterior::summary(&x);
                let ratio = self.post.mean_sd(j).1 / prior_sd;
                ParameterResult {
                    name: p.name.clone(),
                    mean,
                    sd,
                    q025,
                    q975,
                    identifiable: ratio < 0.5,
                    sd_ratio: ratio,
                    scale: if p.scale == Scale::Log { "log" } else { "linear" },
                    low: p.low,
                    high: p.high,
                    value,
                }
            })
            .collect())
    }

    /// Each target's prediction over about 500 posterior draws, and its reachability.
    pub fn predicted(&self) -> Vec<Predicted> {
        let draws = self.post.thinned(500);
        self.models
            .iter()
            .map(|m| {
                let pr: Vec<(f64, f64)> = draws.iter().map(|(u, _)| m.predict(u)).collect();
                let n = pr.len() as f64;
                let mean = pr.iter().map(|p| p.0).sum::<f64>() / n;
                let var = pr.iter().map(|p| (p.0 - mean).powi(2) + p.1).sum::<f64>() / n;
                let (z, nm, ns) = posterior::reach(m, &self.box_pool);
                let t = &m.target;
                Predicted {
                    observable: t.name().into(),
                    variant: self.plan.spec.variants[t.variant].0.clone(),
                    mean,
                    sd: var.sqrt(),
                    seed_sd: m.seed_var.sqrt(),
                    target: t.value,
                    target_sd: t.sd,
                    unreachable: z > 3.0,
                    nearest: [nm, ns, z],
                }
            })
            .collect()
    }

    /// The identifiability: the correlation matrix, its ridges, and the advice for the
    /// parameters not identifiable or on a ridge (with its sentences).
    #[allow(clippy::type_complexity)]
    pub fn identifiability(
        &self,
        params: &[ParameterResult],
    ) -> (Vec<Vec<f64>>, Vec<Ridge>, Vec<Advice>, Vec<Across>, Vec<String>) {
        let spec = &self.plan.spec;
        let names: Vec<String> = spec.parameters.iter().map(|p| p.name.clone()).collect();
        let corr = identify::correlations(&self.post);
        let ridges = identify::ridges(&names, &corr);
        let need: Vec<usize> = (0..names.len())
            // A parameter on a ridge is asked about across the ridge instead: its own
            // gradient would name observables that move with the targets (along the
            // ridge's normal), which cannot separate the pair.
            .filter(|&j| !params[j].identifiable && !ridges.iter().any(|r| r.a == names[j] || r.b == names[j]))
            .collect();
        let variants: Vec<String> = spec.variants.iter().map(|v| v.0.clone()).collect();
        let targeted: Vec<(usize, usize)> = spec.targets.iter().map(|t| (t.observable, t.variant)).collect();
        let mean_u: Vec<f64> = (0..names.len()).map(|j| self.post.mean_sd(j).0).collect();
        let (advice, mut sentences) = identify::advise(&names, &variants, &need, &self.responses, &targeted, &mean_u);
        let pairs: Vec<(usize, usize)> = ridges
            .iter()
            .filter_map(|r| Some((names.iter().position(|n| *n == r.a)?, names.iter().position(|n| *n == r.b)?)))
            .collect();
        let (across, more) =
            identify::across_ridges(&names, &variants, &pairs, &self.post, &self.responses, &targeted, &mean_u);
        sentences.extend(more);
        (corr, ridges, advice, across, sentences)
    }

    /// Write `calibration.json` and `posterior.csv`; the outcome with its summary.
    pub fn write(&self, out: &OutputDir) -> Result<StudyOutcome> {
        let spec = &self.plan.spec;
        let params = self.parameters()?;
        let predicted = self.predicted();
        let (corr, ridges, advice, across, pin) = self.identifiability(&params);
        let checks = validation::assess(spec, &self.models, &self.validation);
        let (verdict, vwarn) = validation::verdict(&checks);
        let mut warnings = vec![];
        for p in predicted.iter().filter(|p| p.unreachable) {
            warnings.push(format!(
                "target {} = {} (variant {}) is unreachable within the bounds: the nearest prediction is {:.4} +- {:.4} ({:.1} combined sd away); the posterior is not a fit of it",
                p.observable, p.target, p.variant, p.nearest[0], p.nearest[1], p.nearest[2]
            ));
        }
        for p in params.iter().filter(|p| !p.identifiable) {
            warnings.push(format!(
                "{} is not identifiable from these targets: its posterior sd is {:.2} of the prior's",
                p.name, p.sd_ratio
            ));
        }
        warnings.extend(ridges.iter().map(|r| r.statement.clone()));
        warnings.extend(pin);
        warnings.extend(vwarn);
        let failed = self.runs.iter().chain(self.validation.iter().map(|p| &p.runs)).flatten();
        let failed = failed.filter(|r| !r.failure.is_empty()).count();
        if failed > 0 {
            warnings.push(format!("{failed} deposition(s) gave no settled bed and were left out of the emulators"));
        }
        warnings.extend(self.notes.iter().cloned());
        warnings.extend(spec.prior.iter().flat_map(|p| p.warnings.iter().cloned()));
        let (reused, ran) = self.reused_ran;
        let unreachable = predicted.iter().any(|p| p.unreachable);
        let names: Vec<&str> = spec.parameters.iter().map(|p| p.name.as_str()).collect();
        #[derive(Serialize)]
        struct Json<'a> {
            provenance: &'a Provenance,
            name: &'a str,
            parameters: &'a [ParameterResult],
            predicted: &'a [Predicted],
            correlation_parameters: &'a [&'a str],
            correlations: &'a [Vec<f64>],
            ridges: &'a [Ridge],
            advice: &'a [Advice],
            across_ridges: &'a [Across],
            validation: &'a [validation::Point],
            validation_verdict: &'a str,
            packings_run: usize,
            packings_reused: usize,
            points: usize,
            validation_points: usize,
            sequential_rounds: usize,
            stop: &'a str,
            mcmc_acceptance: f64,
            unreachable: bool,
            warnings: &'a [String],
            method: &'static str,
            prior: Option<&'a super::prior::PriorRecord>,
        }
        let json = Json {
            provenance: &self.plan.prov,
            name: &spec.name,
            parameters: &params,
            predicted: &predicted,
            correlation_parameters: &names,
            correlations: &corr,
            ridges: &ridges,
            advice: &advice,
            across_ridges: &across,
            validation: &checks,
            validation_verdict: &verdict,
            packings_run: ran,
            packings_reused: reused,
            points: self.points.len(),
            validation_points: self.validation.len(),
            sequential_rounds: self.rounds,
            stop: &self.stop,
            mcmc_acceptance: self.post.acceptance,
            unreachable,
            warnings: &warnings,
            method: "docs/calibration.md",
            prior: spec.prior.as_ref().map(|p| &p.record),
        };
        let mut header: Vec<&str> = names.clone();
        header.push("log_posterior");
        let rows: Vec<Vec<f64>> = self
            .post
            .u
            .iter()
            .zip(&self.post.log_post)
            .map(|(u, l)| {
                let mut r: Vec<f64> = spec.parameters.iter().zip(u).map(|(p, v)| p.physical(*v)).collect();
                r.push(*l);
                r
            })
            .collect();
        // The scene as this calibration ran it (the base variant: the prior's fixed
        // values and `set` applied), for `jkrdem export lammps` of the calibrated set.
        let scene = spec.scene.clone().with_overrides(&spec.variants[0].1)?;
        let scene_text = format!(
            "# The scene of calibration \"{}\" as it ran (base variant): {}{}\n# The free parameters are at the scene's own values here; calibration.json has their posterior.\n{}",
            spec.name,
            spec.scene.path.display(),
            if scene.overrides.is_empty() { String::new() } else { format!(" with {}", scene.overrides.join(", ")) },
            scene.text
        );
        let files = vec![
            out.write_json("calibration.json", &json)?,
            out.write("scene.toml", scene_text.as_bytes())?,
            out.write("posterior.csv", table::render(Some(&self.plan.prov), &header, &rows).as_bytes())?,
            out.file(resume::STORE),
        ];
        let summary = params
            .iter()
            .map(|p| {
                format!(
                    "{} = {:.4e} +- {:.2e} (95%: {:.4e} .. {:.4e}{})",
                    p.name,
                    p.mean,
                    p.sd,
                    p.q025,
                    p.q975,
                    if p.identifiable { "" } else { ", not identifiable" }
                )
            })
            .collect::<Vec<_>>()
            .join("; ");
        Ok(StudyOutcome {
            output: out.path().to_path_buf(),
            files,
            summary: format!(
                "{}{summary}; {} points + {} validation, {ran} packings run, {reused} reused; stop: {}; {verdict}",
                if unreachable {
                    "NOT A FIT (a target is unreachable within the bounds, see the warnings): "
                } else {
                    ""
                },
                self.points.len(),
                self.validation.len(),
                self.stop
            ),
            warnings,
        })
    }
}
