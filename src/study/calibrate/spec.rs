//! The calibration study file (`kind = "calibrate"`), read and checked before any
//! packing runs: the scene (a packing study file), the free parameters (dotted keys of
//! the scene, each a `--set` override), the scene variants, the targets, the budget
//! and the design.
//!
//! ```toml
//! kind = "calibrate"
//! name = "cal"
//! scene = "scene.toml"                  # a kind = "packing" file, relative to this one
//! set = ["deposition.count=500"]        # optional: overrides of the scene, every variant
//! seed = 1                              # design and sampler seed (default 1)
//! prior = "fit_out/fit.json"             # optional: a normal fit's posterior as the prior
//! [[parameter]]
//! name = "contact.surface_energy"       # a numeric key of the scene
//! low = 3e-4
//! high = 3e-2
//! scale = "log"                         # or "linear" (default)
//! [[variant]]                           # optional: the same powder in another scene
//! name = "fast"
//! set = ["deposition.velocity=1.0"]
//! [targets]
//! file = "targets.csv"                  # observable,value,sd[,variant]
//! [budget]
//! packings = 24                         # the most depositions run, all variants and seeds
//! seeds = 1                             # depositions per point and variant (default 1)
//! [design]
//! initial = 5                           # space-filling points (default 3 d + 2)
//! sequential = 4                        # rounds of added points (default 4)
//! batch = 2                             # points per round (default 2)
//! [validation]
//! draws = 3                             # direct packings at posterior draws (default 3)
//! ```

use super::parameter::{Parameter, Scale};
use super::targets::{self, Target};
use crate::error::{Error, InvalidParam, Result};
use crate::scene::packing::PlannedPacking;
use crate::study::file::{load, StudyFile};
use crate::study::overrides::Override;
use crate::study::shared::PackingStudy;
use serde::Deserialize;
use std::path::PathBuf;

/// A calibration study file as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CalibrateFile {
    /// Always `calibrate`.
    pub kind: String,
    /// Names the output folder.
    pub name: String,
    /// Output folder (default `out/<name>`).
    pub output: Option<String>,
    /// The packing study file of the scene, relative to this file.
    pub scene: String,
    /// The free parameters.
    pub parameter: Vec<ParameterSpec>,
    /// `KEY=VALUE` overrides of the scene for every variant (before each variant's own):
    /// the scene as this calibration runs it.
    #[serde(default)]
    pub set: Vec<String>,
    /// Scene variants the targets may name.
    #[serde(default)]
    pub variant: Vec<VariantSpec>,
    /// The targets file.
    pub targets: TargetsSection,
    /// The packing budget.
    pub budget: BudgetSection,
    /// The design sizes.
    #[serde(default)]
    pub design: DesignSection,
    /// Seed of the design pool and the sampler (default 1).
    pub seed: Option<u64>,
    /// The validation packings after the design.
    pub validation: Option<ValidationSection>,
    /// A normal fit's `fit.json` (relative to this file): its posterior is the prior of
    /// the parameters it informs ([`super::prior`]).
    pub prior: Option<String>,
}

/// `[validation]`: direct packings at the posterior mean and at `draws` posterior draws,
/// each variant the targets use, `budget.seeds` seeds each, outside `budget.packings`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ValidationSection {
    /// Posterior draws packed directly besides the posterior mean (default 3, 0 ..= 20).
    pub draws: Option<usize>,
}

/// `[[parameter]]` as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParameterSpec {
    /// The dotted key of the scene file.
    pub name: String,
    /// Lower bound (the key's units).
    pub low: f64,
    /// Upper bound.
    pub high: f64,
    /// `linear` (default) or `log`.
    pub scale: Option<String>,
}

/// `[[variant]]` as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VariantSpec {
    /// Its name, as the targets' `variant` column gives it.
    pub name: String,
    /// `KEY=VALUE` overrides of the scene.
    pub set: Vec<String>,
}

/// `[targets]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TargetsSection {
    /// The CSV file, relative to the study file.
    pub file: String,
}

/// `[budget]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BudgetSection {
    /// The most depositions the calibration runs (all points, variants and seeds).
    pub packings: usize,
    /// Depositions per point and variant (seeds `deposition.seed`, `+1`, ...; default 1).
    pub seeds: Option<usize>,
}

/// `[design]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DesignSection {
    /// Space-filling points first (default `3 d + 2`, at least `d + 2`).
    pub initial: Option<usize>,
    /// Rounds of points added where the posterior is (default 4).
    pub sequential: Option<usize>,
    /// Points per round (default 2).
    pub batch: Option<usize>,
}

/// A checked calibration.
#[derive(Debug, Clone)]
pub struct Spec {
    /// The study's name.
    pub name: String,
    /// The scene file as read (before any override).
    pub scene: StudyFile,
    /// The free parameters.
    pub parameters: Vec<Parameter>,
    /// Variant names (`[0]` = `base`, the scene as written) and their overrides.
    pub variants: Vec<(String, Vec<Override>)>,
    /// The targets.
    pub targets: Vec<Target>,
    /// The packing budget.
    pub packings: usize,
    /// Depositions per point and variant.
    pub seeds: usize,
    /// Space-filling points.
    pub initial: usize,
    /// Sequential rounds.
    pub sequential: usize,
    /// Points per round.
    pub batch: usize,
    /// Design and sampler seed.
    pub seed: u64,
    /// Validation draws (besides the posterior mean), 0 ..= 20.
    pub draws: usize,
    /// The fit's posterior as the prior, if `prior` is given (else uniform in the box).
    pub prior: Option<super::prior::Prior>,
}

impl Spec {
    /// The log prior density at unit point `u` beyond the uniform box: the fit's
    /// ([`super::prior::Prior::log_density`]), or 0 without `prior`.
    pub fn log_prior(&self, u: &[f64]) -> f64 {
        self.prior.as_ref().map_or(0.0, |p| p.log_density(u))
    }

    /// The variants the targets name (indices), each once, in order.
    pub fn used_variants(&self) -> Vec<usize> {
        let mut v: Vec<usize> = self.targets.iter().map(|t| t.variant).collect();
        v.sort_unstable();
        v.dedup();
        v
    }

    /// Depositions per design point: used variants times seeds.
    pub fn per_point(&self) -> usize {
        self.used_variants().len() * self.seeds
    }

    /// The validation's depositions, outside `budget.packings`:
    /// `(1 + draws) x variants x seeds`.
    pub fn validation_packings(&self) -> usize {
        (1 + self.draws) * self.per_point()
    }

    /// The deposition scene of `variant` with the parameters at physical values `x`:
    /// the scene file with the variant's and the parameters' overrides, parsed and
    /// checked by the packing kind's own code (reduction included): the real set checked
    /// here, a reduced one when it runs ([`PlannedPacking`]).
    pub fn scene_config(&self, variant: usize, x: &[f64]) -> Result<PlannedPacking> {
        let mut o = self.variants[variant].1.clone();
        o.extend(
            self.parameters.iter().zip(x).map(|(p, v)| Override { key: p.name.clone(), value: toml::Value::Float(*v) }),
        );
        let s: PackingStudy = self.scene.clone().with_overrides(&o)?.parse()?;
        Ok(s.planned()?.0)
    }
}

/// The `KEY=VALUE` overrides of the scene written at `field` (`set`, `variant.N.set`),
/// each checked for form; a key that is a free parameter is refused (the calibration
/// sets it).
fn scene_overrides(field: &str, set: &[String], parameters: &[Parameter]) -> Result<Vec<Override>> {
    let o = set
        .iter()
        .map(|s| Override::parse(s).map_err(|e| Error::Input(format!("invalid {field}: {e}"))))
        .collect::<Result<Vec<_>>>()?;
    if let Some(o) = o.iter().find(|o| parameters.iter().any(|p| p.name == o.key)) {
        return Err(InvalidParam::new(field, format!("\"{}\"", o.text()), "keys other than the free parameters").into());
    }
    Ok(o)
}

/// Check a calibration study file: every refusal is one line naming the field, the
/// value and what is allowed, found before any packing runs. The scene is planned at
/// both bounds of every parameter in every variant, so a key the scene does not take, or
/// a bound the scene refuses, is found here.
pub fn check(file: &StudyFile) -> Result<Spec> {
    let f: CalibrateFile = file.parse()?;
    let base = file.base_dir();
    let scene_path: PathBuf = base.join(&f.scene);
    let scene = load(&scene_path).map_err(|e| Error::Input(format!("invalid scene = \"{}\": {e}", f.scene)))?;
    if scene.kind != "packing" {
        return Err(InvalidParam::new(
            "scene",
            format!("\"{}\" (kind = \"{}\")", f.scene, scene.kind),
            "a study file of kind = \"packing\"",
        )
        .into());
    }
    if f.parameter.is_empty() {
        return Err(InvalidParam::new("parameter", "none", "at least one [[parameter]]").into());
    }
    let mut parameters = vec![];
    for (i, p) in f.parameter.iter().enumerate() {
        let field = |k: &str| format!("parameter.{i}.{k}");
        if parameters.iter().any(|q: &Parameter| q.name == p.name) {
            return Err(InvalidParam::new(field("name"), format!("\"{}\"", p.name), "each parameter once").into());
        }
        if !(p.low.is_finite() && p.high.is_finite() && p.low < p.high) {
            return Err(InvalidParam::new(
                field("low"),
                format!("{} (high = {})", p.low, p.high),
                "finite and below high",
            )
            .into());
        }
        let scale = match p.scale.as_deref() {
            None | Some("linear") => Scale::Linear,
            Some("log") => Scale::Log,
            Some(o) => {
                return Err(InvalidParam::new(field("scale"), format!("\"{o}\""), "\"linear\" or \"log\"").into())
            }
        };
        if scale == Scale::Log && p.low <= 0.0 {
            return Err(InvalidParam::new(field("low"), p.low, "> 0 for scale = \"log\"").into());
        }
        parameters.push(Parameter { name: p.name.clone(), low: p.low, high: p.high, scale });
    }
    let common = scene_overrides("set", &f.set, &parameters)?;
    let mut variants: Vec<(String, Vec<Override>)> = vec![("base".into(), vec![])];
    for (i, v) in f.variant.iter().enumerate() {
        if variants.iter().any(|(n, _)| *n == v.name) || v.name.is_empty() {
            return Err(InvalidParam::new(
                format!("variant.{i}.name"),
                format!("\"{}\"", v.name),
                "a name not empty, not \"base\" and each once",
            )
            .into());
        }
        let o = scene_overrides(&format!("variant.{i}.set"), &v.set, &parameters)?;
        variants.push((v.name.clone(), o));
    }
    // The fit's prior; the fit parameters no calibration parameter takes are fixed in
    // the scene, before each variant's own settings.
    let prior = f.prior.as_deref().map(|p| super::prior::check(p, &base, &parameters, &scene)).transpose()?;
    for (_, o) in variants.iter_mut() {
        o.splice(0..0, prior.iter().flat_map(|p| p.fixed.clone()).chain(common.iter().cloned()));
    }
    let tpath = base.join(&f.targets.file);
    let text = std::fs::read_to_string(&tpath)
        .map_err(|e| Error::Input(format!("invalid targets.file = \"{}\": cannot read it: {e}", f.targets.file)))?;
    let names: Vec<String> = variants.iter().map(|(n, _)| n.clone()).collect();
    let targets = targets::parse(&tpath, &text, &names)?;
    let d = parameters.len();
    let seeds = f.budget.seeds.unwrap_or(1);
    if !(1..=64).contains(&seeds) {
        return Err(InvalidParam::new("budget.seeds", seeds, "in [1, 64]").into());
    }
    let initial = f.design.initial.unwrap_or(3 * d + 2);
    if initial < d + 2 {
        return Err(
            InvalidParam::new("design.initial", initial, format!(">= {} (d + 2, d = {d} parameters)", d + 2)).into()
        );
    }
    let sequential = f.design.sequential.unwrap_or(4);
    let batch = f.design.batch.unwrap_or(2);
    if batch == 0 && sequential > 0 {
        return Err(InvalidParam::new("design.batch", batch, ">= 1 (or design.sequential = 0)").into());
    }
    let draws = f.validation.as_ref().and_then(|v| v.draws).unwrap_or(3);
    if draws > 20 {
        return Err(InvalidParam::new("validation.draws", draws, "in [0, 20]").into());
    }
    let spec = Spec {
        name: f.name,
        scene,
        parameters,
        variants,
        targets,
        packings: f.budget.packings,
        seeds,
        initial,
        sequential,
        batch,
        seed: f.seed.unwrap_or(1),
        draws,
        prior,
    };
    let per = spec.per_point();
    if spec.packings < initial * per {
        return Err(InvalidParam::new(
            "budget.packings",
            spec.packings,
            format!(
                ">= {} (the initial design: {initial} points x {} variant(s) x {seeds} seed(s); the whole design needs {}; the validation runs {} more outside the budget: (1 + {draws} draws) x {} variant(s) x {seeds} seed(s))",
                initial * per,
                per / seeds,
                (initial + sequential * batch) * per,
                spec.validation_packings(),
                per / seeds
            ),
        )
        .into());
    }
    // Every variant at both bounds of every parameter (the others at their midpoints),
    // through the packing kind's own parsing and checks.
    let mid: Vec<f64> = spec.parameters.iter().map(|p| p.physical(0.5)).collect();
    for v in 0..spec.variants.len() {
        for (j, p) in spec.parameters.iter().enumerate() {
            for b in [p.low, p.high] {
                let mut x = mid.clone();
                x[j] = b;
                spec.scene_config(v, &x).map_err(|e| {
                    let field = if spec.variants[v].1.is_empty() {
                        format!("parameter.{j}.name")
                    } else {
                        format!("parameter.{j}.name / variant {}", spec.variants[v].0)
                    };
                    Error::Input(format!(
                        "invalid {field} = \"{}\" at {b}: the scene {} does not take it: {e}",
                        p.name,
                        spec.scene.path.display()
                    ))
                })?;
            }
        }
    }
    Ok(spec)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A study folder with the shipped small packing as its scene.
    fn folder(tag: &str, study: &str, targets: &str) -> StudyFile {
        let dir = std::env::temp_dir().join(format!("jkrdem-calspec-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("scene.toml"), include_str!("../../../studies/pack_small.toml")).unwrap();
        std::fs::write(dir.join("t.csv"), targets).unwrap();
        std::fs::write(dir.join("cal.toml"), study).unwrap();
        load(&dir.join("cal.toml")).unwrap()
    }

    const HEAD: &str = "kind = \"calibrate\"\nname = \"c\"\nscene = \"scene.toml\"\n[targets]\nfile = \"t.csv\"\n";
    const PF: &str = "observable,value,sd\npacking_fraction,0.45,0.01\n";

    fn study(params: &str, budget: &str) -> String {
        format!("{HEAD}{params}[budget]\n{budget}\n")
    }

    const GAMMA: &str = "[[parameter]]\nname = \"contact.surface_energy\"\nlow = 3e-4\nhigh = 3e-2\nscale = \"log\"\n";

    fn err(tag: &str, study: &str, targets: &str) -> String {
        check(&folder(tag, study, targets)).unwrap_err().to_string()
    }

    #[test]
    fn a_good_calibration_is_checked_with_its_defaults() {
        let s = check(&folder("good", &study(GAMMA, "packings = 12"), PF)).unwrap();
        assert_eq!((s.initial, s.sequential, s.batch, s.seeds, s.per_point()), (5, 4, 2, 1, 1));
        let c = s.scene_config(0, &[1e-3]).unwrap();
        assert_eq!(c.surface_energy, 1e-3);
    }

    #[test]
    fn bad_parameters_are_refused_before_any_work() {
        let e = err("key", &study(GAMMA.replace("surface_energy", "surface_energi").as_str(), "packings = 12"), PF);
        assert!(e.contains("parameter.0.name") && e.contains("contact.surface_energi"), "{e}");
        let e = err("bounds", &study(&GAMMA.replace("high = 3e-2", "high = 3e-4"), "packings = 12"), PF);
        assert!(e.contains("parameter.0.low") && e.contains("below high"), "{e}");
        let e = err("log", &study(&GAMMA.replace("low = 3e-4", "low = -1.0"), "packings = 12"), PF);
        assert!(e.contains("parameter.0.low = -1") && e.contains("scale = \"log\""), "{e}");
        let e = err("scale", &study(&GAMMA.replace("\"log\"", "\"ln\""), "packings = 12"), PF);
        assert!(e.contains("parameter.0.scale") && e.contains("\"linear\" or \"log\""), "{e}");
        // A bound the scene refuses: a negative surface energy.
        let lin = "[[parameter]]\nname = \"contact.surface_energy\"\nlow = -1e-3\nhigh = 3e-2\n";
        let e = err("range", &study(lin, "packings = 12"), PF);
        assert!(e.contains("parameter.0.name") && e.contains("at -0.001"), "{e}");
    }

    #[test]
    fn bad_targets_and_budgets_are_refused() {
        let e = err("obs", &study(GAMMA, "packings = 12"), "observable,value,sd\nporosity,0.5,0.1\n");
        assert!(e.contains("\"porosity\"") && e.contains("coordination_number"), "{e}");
        let e = err("sd", &study(GAMMA, "packings = 12"), "observable,value,sd\npacking_fraction,0.5,0\n");
        assert!(e.contains("invalid sd = 0"), "{e}");
        let e = err("budget", &study(GAMMA, "packings = 4"), PF);
        assert!(e.contains("budget.packings = 4") && e.contains(">= 5") && e.contains("needs 13"), "{e}");
        assert!(e.contains("validation runs 4 more outside the budget"), "{e}");
        let e = err("draws", &format!("{}[validation]\ndraws = 21\n", study(GAMMA, "packings = 12")), PF);
        assert!(e.contains("validation.draws = 21") && e.contains("in [0, 20]"), "{e}");
        let e = err("seeds", &study(GAMMA, "packings = 12\nseeds = 3"), PF);
        assert!(e.contains(">= 15"), "{e}");
        let e = err("init", &format!("{}[design]\ninitial = 2\n", study(GAMMA, "packings = 12")), PF);
        assert!(e.contains("design.initial = 2") && e.contains(">= 3"), "{e}");
    }

    #[test]
    fn variants_are_checked_and_named_by_the_targets() {
        let v = "[[variant]]\nname = \"fast\"\nset = [\"deposition.velocity=1.0\"]\n";
        let two = "observable,value,sd,variant\npacking_fraction,0.45,0.01,base\npacking_fraction,0.40,0.01,fast\n";
        let s = check(&folder("var", &format!("{}{v}", study(GAMMA, "packings = 12")), two)).unwrap();
        assert_eq!(s.per_point(), 2);
        assert!((s.scene_config(1, &[1e-3]).unwrap().deposition.velocity - 1.0).abs() < 1e-15);
        let e = err("var-budget", &format!("{}{v}", study(GAMMA, "packings = 8")), two);
        assert!(e.contains(">= 10"), "{e}");
        let bad = "[[variant]]\nname = \"fast\"\nset = [\"deposition.velocityy=1.0\"]\n";
        let e = err("var-key", &format!("{}{bad}", study(GAMMA, "packings = 12")), two);
        assert!(e.contains("variant fast") && e.contains("velocityy"), "{e}");
    }

    #[test]
    fn a_scene_of_another_kind_is_refused() {
        let f = folder("kind", &study(GAMMA, "packings = 12"), PF);
        let dir = f.base_dir();
        std::fs::write(dir.join("scene.toml"), "kind = \"fit\"\nname = \"x\"\n").unwrap();
        let e = check(&load(&dir.join("cal.toml")).unwrap()).unwrap_err().to_string();
        assert!(e.contains("scene") && e.contains("kind = \"packing\""), "{e}");
    }
}
