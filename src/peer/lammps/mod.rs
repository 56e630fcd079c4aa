//! LAMMPS `pair_style granular` (29 Sep 2021): export this model's set as an include
//! file with a runnable check deck ([`export`]), and read a user's `pair_coeff ...
//! jkr` line back into this model ([`import`]). The conventions and their faults in
//! that version: docs/lammps.md.
//!
//! ```
//! use jkrdem::peer::lammps::coeffs::{tsuji_alpha, tsuji_restitution};
//! // The restitution to give LAMMPS's tsuji damping for this model's alpha = 0.2:
//! let e = tsuji_restitution(0.2).unwrap();
//! assert!((tsuji_alpha(e) - 0.2).abs() < 1e-14);
//! ```

pub mod coeffs;
pub mod deck;
pub mod import;
pub mod matching;
pub mod parse;

use crate::error::{Error, Result};
use crate::io::{OutputDir, Provenance};
use crate::peer::source::ExportSource;
use deck::{check_deck, include_files, law_export, recommended_step, LawExport};
use matching::{match_sticking_velocity, sticking_velocity};
use serde::Serialize;
use std::path::PathBuf;

/// The LAMMPS version whose conventions the export writes and whose runs checked it.
pub const CHECKED_VERSION: &str = "29 Sep 2021 - Update 2";

/// The version of the `lmp` on this machine's PATH (`lmp -h`'s first line that names
/// one, e.g. "29 Sep 2021 - Update 2"), or `None` where there is none.
pub fn installed_version() -> Option<String> {
    let out = std::process::Command::new("lmp").arg("-h").output().ok()?;
    let text = String::from_utf8_lossy(&out.stdout);
    text.lines().find_map(|l| l.split_once("Simulator - ").map(|(_, v)| v.trim().to_string()))
}

/// The header line about the LAMMPS found here, and whether it is another version
/// than [`CHECKED_VERSION`] (then also a warning).
fn version_line(found: Option<&str>) -> (String, Option<String>) {
    match found {
        None => (
            format!("no lmp found on this machine's PATH; the conventions are those of LAMMPS {CHECKED_VERSION}"),
            None,
        ),
        Some(v) if v == CHECKED_VERSION => (format!("LAMMPS found on this machine: {v}, the version checked"), None),
        Some(v) => {
            let w = format!(
                "WARNING: the LAMMPS found here is {v}, not {CHECKED_VERSION}, the only version these conventions were checked on (its granular models were rewritten in 2023): run in.check_impacts before trusting the set"
            );
            (w.clone(), Some(w))
        }
    }
}

/// What to do with a law that breaks at `-delta_C` (Marshall), which LAMMPS cannot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Match {
    /// Refuse it (the default: never a set that silently means something else).
    Refuse,
    /// Write the surface energy that gives LAMMPS the same sticking velocity.
    StickingVelocity,
}

/// Options of an export.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ExportOptions {
    /// The Marshall break.
    pub matching: Match,
    /// The top impact speed \[m/s\] for the time step and the check (default: the
    /// source's, else 20 times the largest sticking velocity).
    pub speed: Option<f64>,
    /// A time step \[s\] to write instead of the recommended one (refused above the
    /// stable step, [`deck::stable_step`], unless `force`).
    pub timestep: Option<f64>,
    /// Write a `timestep` above the stable step.
    pub force: bool,
}

/// A finished export, not yet written.
#[derive(Debug, Clone, Serialize)]
pub struct Exported {
    /// The laws, mapped, with their checks.
    pub laws: Vec<LawExport>,
    /// The time step written \[s\].
    pub timestep: f64,
    /// The recommended one \[s\].
    pub recommended_timestep: f64,
    /// The top speed used \[m/s\].
    pub top_speed: f64,
    /// The source.
    pub source: ExportSource,
    /// The `lmp` found on this machine when exporting, if any.
    pub lammps_found: Option<String>,
    /// Warnings for the terminal (a LAMMPS of another version).
    pub warnings: Vec<String>,
    /// The files: `(name, contents)`.
    #[serde(skip)]
    pub files: Vec<(String, String)>,
}

/// Export `src` for LAMMPS: map every law (matching the sticking velocity of a
/// Marshall break when asked, refusing it otherwise), choose the time step, and
/// build the include file, the check deck and this model's expected e(v).
pub fn export(src: &ExportSource, opts: &ExportOptions, prov: &Provenance) -> Result<Exported> {
    let mut prepared = vec![];
    for t in &src.laws {
        let (law, matched) = match (t.law.rule, opts.matching) {
            (crate::contact::BreakRule::Lammps, _) => (t.law, None),
            (_, Match::StickingVelocity) => {
                let (l, m) = match_sticking_velocity(&t.law)?;
                (l, Some(m))
            }
            (rule, Match::Refuse) => {
                return Err(Error::Input(format!(
                    "contact.break_rule = \"{}\" ({} law): LAMMPS breaks contacts at the tensile force peak, so this set cannot be written as it is; pass --match sticking-velocity (a surface energy that keeps the sticking velocity, its e(v) residual stated), or use break_rule = \"lammps\"",
                    rule.name(),
                    t.label
                )))
            }
        };
        let mapped = law.to_lammps(t.poisson).map_err(|e| Error::Input(format!("{} law: {e}", t.label)))?;
        let v_s = sticking_velocity(&law)?;
        prepared.push((t.clone(), matched, mapped, v_s, law));
    }
    let v_s_max = prepared.iter().map(|p| p.3).fold(0.0, f64::max);
    let top = match opts.speed {
        Some(v) => crate::error::check::positive("--speed", v)?,
        None => {
            src.max_speed.or(src.relative_max_speed.map(|k| k * v_s_max)).unwrap_or(20.0 * v_s_max).max(1.5 * v_s_max)
        }
    };
    // No check speed may overlap more than MAX_OVERLAP_RATIO radii (Hertz estimate).
    for p in &prepared {
        let pair = &p.4.pair;
        let d = crate::scene::impact::MAX_OVERLAP_RATIO * src.particle.radius;
        let v_max = (d.powf(2.5) * 16.0 * pair.youngs * pair.radius.sqrt() / (15.0 * pair.mass)).sqrt();
        if top > v_max {
            return Err(Error::Input(format!(
                "--speed {top} m/s: the {} law overlaps more than {} radii above {v_max:.4e} m/s (Hertz estimate): allowed up to that",
                p.0.label,
                crate::scene::impact::MAX_OVERLAP_RATIO
            )));
        }
    }
    let laws = prepared
        .into_iter()
        .map(|(t, m, mapped, v_s, _)| law_export(t, m, mapped, v_s, top))
        .collect::<Result<Vec<_>>>()?;
    let recommended = recommended_step(&laws);
    let stable = deck::stable_step(&laws);
    let dt = match opts.timestep {
        Some(t) => {
            let t = crate::error::check::positive("--timestep", t)?;
            if t > stable && !opts.force {
                return Err(crate::error::InvalidParam::new(
                    "--timestep",
                    t,
                    format!(
                        "up to the stable step {stable:.3e} s ({STABLE_FRACTION} of the Hertz contact time at {top:.3e} m/s; recommended {recommended:.3e} s), or pass --force to write it anyway",
                        STABLE_FRACTION = deck::STABLE_FRACTION
                    ),
                )
                .into());
            }
            t
        }
        None => recommended,
    };
    let mut header = vec![
        format!("jkrdem {} export for LAMMPS pair_style granular, in the conventions of LAMMPS {CHECKED_VERSION} (the version its check ran on)", crate::VERSION),
        format!("source: {} {}; set: {}{}", src.origin, src.path.display(), match src.which { crate::peer::source::Which::Reduced => "the one it runs", crate::peer::source::Which::Real => "real (unreduced)" },
            src.reduction.as_ref().map(|(l, x)| format!(" (reduction {l}, lambda = {x})")).unwrap_or_default()),
        format!("created {} by jkrdem {}{}", prov.created_utc, crate::VERSION, crate::io::provenance::COMMIT.map(|c| format!(" ({c})")).unwrap_or_default()),
        format!("particle: r = {:e} m, rho = {:e} kg/m^3, E = {:e} Pa, nu = {}", src.particle.radius, src.particle.density, src.particle.youngs, src.particle.poisson),
        "units: SI. [exact]: the number reproduces this model's term; [approximate]: what differs is said on its line.".into(),
        "every conversion, and what LAMMPS 29 Sep 2021 cannot do: jkrdem's docs/lammps.md, 'The map'".into(),
    ];
    let found = installed_version();
    let (line, warning) = version_line(found.as_deref());
    header.push(line);
    header.extend(src.notes.iter().map(|n| format!("NOTE: {n}")));
    let mut files = include_files(&header, &laws, dt);
    files.extend(check_deck(&laws, src.particle.radius, src.particle.density, dt));
    if let Some(f) = deck::floor_file(&laws) {
        files.push(("floor.lammps".to_string(), f));
    }
    Ok(Exported {
        laws,
        timestep: dt,
        recommended_timestep: recommended,
        top_speed: top,
        source: src.clone(),
        lammps_found: found,
        warnings: warning.into_iter().collect(),
        files,
    })
}

impl Exported {
    /// Write the files and `export.json` (the provenance and every mapping) into
    /// `out`, each atomically; returns their paths.
    pub fn write(&self, out: &OutputDir, prov: &Provenance) -> Result<Vec<PathBuf>> {
        let mut paths = vec![];
        for (name, text) in &self.files {
            paths.push(out.write(name, text.as_bytes())?);
        }
        paths.push(out.write_json("export.json", &serde_json::json!({"provenance": prov, "export": self}))?);
        Ok(paths)
    }

    /// A few lines for the terminal: per law, the sticking velocity and any match or
    /// assumption; the time step.
    pub fn summary(&self) -> String {
        let mut s = String::new();
        for l in &self.laws {
            s.push_str(&format!("{}: sticking velocity {:.6e} m/s", l.source.label, l.sticking_velocity));
            if let Some(m) = &l.matched {
                s.push_str(&format!(
                    "; Marshall break matched: surface energy {:.6e} -> {:.6e} J/m^2, e(v) residual up to {:.4}",
                    m.surface_energy, m.lammps_surface_energy, m.max_restitution_difference
                ));
            }
            if l.source.assumed.is_some() {
                s.push_str(" (ASSUMED: see the file header)");
            }
            s.push('\n');
        }
        s.push_str(&format!(
            "timestep {:e} s (recommended {:e} s); check deck: lmp -in in.check_impacts\n",
            self.timestep, self.recommended_timestep
        ));
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn another_lammps_version_is_warned_about() {
        assert!(version_line(Some(CHECKED_VERSION)).1.is_none());
        assert!(version_line(None).0.contains("no lmp"));
        let (line, w) = version_line(Some("2 Aug 2023"));
        assert!(line.contains("WARNING") && w.is_some());
    }
}
