//! `jkrdem export lammps` and `jkrdem import lammps`: flags in, files or a report out.

use clap::{Args, ValueEnum};
use jkrdem::error::{Error, InvalidParam, Result};
use jkrdem::io::{OutputDir, Provenance};
use jkrdem::peer::lammps::import::{import, Bodies, ImportOptions, Real};
use jkrdem::peer::lammps::parse::{read, Vars};
use jkrdem::peer::lammps::{export, ExportOptions, Match};
use jkrdem::peer::source::Which;
use std::path::{Path, PathBuf};

/// `--set`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SetArg {
    /// The set the study or fit runs (reduced where it has a reduction).
    Reduced,
    /// The real (unreduced) set.
    Real,
}

/// `--match`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MatchArg {
    /// A surface energy that gives LAMMPS the Marshall law's sticking velocity.
    StickingVelocity,
}

/// `jkrdem export lammps` flags.
#[derive(Debug, Clone, Args)]
pub struct ExportArgs {
    /// A study file (TOML), a fit's output folder (with fit.json) or a calibration's
    /// (with calibration.json: its scene at the posterior means).
    pub source: PathBuf,
    /// Output folder (default: out/<name>_lammps for a study, <folder>/lammps for a fit or a calibration).
    #[arg(long)]
    pub output: Option<PathBuf>,
    /// Which set to write.
    #[arg(long = "set", value_enum, default_value = "reduced")]
    pub set: SetArg,
    /// Write a Marshall-break law (which LAMMPS cannot represent) with the surface energy
    /// that keeps its sticking velocity; without it such a law is refused.
    #[arg(long = "match", value_enum)]
    pub matching: Option<MatchArg>,
    /// Top impact speed [m/s] for the time step and the check (default: the source's).
    #[arg(long, allow_hyphen_values = true)]
    pub speed: Option<f64>,
    /// Time step [s] to write instead of the recommended one (refused above the
    /// stable step, 0.2 of the Hertz contact time at the top speed, unless --force).
    #[arg(long, allow_hyphen_values = true)]
    pub timestep: Option<f64>,
    /// Write a --timestep above the stable step, or export a calibration flagged
    /// unreachable (with --timestep or a calibration folder only).
    #[arg(long)]
    pub force: bool,
    /// Surface energy [J/m^2] of the particle-particle law when the source describes
    /// particle-wall contacts only.
    #[arg(long, allow_hyphen_values = true)]
    pub pp_surface_energy: Option<f64>,
    /// Replace another job's results in the output folder.
    #[arg(long)]
    pub overwrite: bool,
}

/// `jkrdem import lammps` flags.
#[derive(Debug, Clone, Args)]
pub struct ImportArgs {
    /// A LAMMPS input or include file with a `pair_coeff ... jkr` line.
    pub file: PathBuf,
    /// Particle radius [m].
    #[arg(long, allow_hyphen_values = true)]
    pub radius: f64,
    /// Particle density [kg/m^3].
    #[arg(long, allow_hyphen_values = true)]
    pub density: f64,
    /// What the line is a contact of.
    #[arg(long, visible_alias = "partner", value_enum, default_value = "particles")]
    pub bodies: BodiesArg,
    /// The `pair_coeff` to read, by its two type fields ("1 2"); default the first.
    #[arg(long)]
    pub types: Option<String>,
    /// The file's numbers are SI although it sets no `units` (an include file).
    #[arg(long, value_name = "si")]
    pub units: Option<String>,
    /// A variable as `lmp -var NAME VALUE` sets it, as NAME=VALUE (repeatable).
    #[arg(long = "var", value_name = "NAME=VALUE")]
    pub vars: Vec<String>,
    /// Speeds [m/s] for e(v), comma separated (default: 12 from 1.05 to 20 v_s).
    #[arg(long = "speed", visible_alias = "speeds", value_delimiter = ',', allow_hyphen_values = true)]
    pub speeds: Vec<f64>,
    /// Real Young's modulus [Pa]: compare with the sticking and fast reductions of it.
    #[arg(long, allow_hyphen_values = true)]
    pub real_youngs: Option<f64>,
    /// Real surface energy [J/m^2] (with --real-youngs).
    #[arg(long, allow_hyphen_values = true, requires = "real_youngs")]
    pub real_surface_energy: Option<f64>,
    /// Real sliding friction (with --real-youngs).
    #[arg(long, allow_hyphen_values = true, requires = "real_youngs")]
    pub real_friction: Option<f64>,
    /// Real critical rolling angle [rad] (with --real-youngs).
    #[arg(
        long = "real-theta-crit",
        visible_alias = "real-rolling-angle",
        allow_hyphen_values = true,
        requires = "real_youngs"
    )]
    pub real_rolling_angle: Option<f64>,
    /// Print JSON instead of the text report.
    #[arg(long)]
    pub json: bool,
}

/// `--bodies`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum BodiesArg {
    /// Two identical particles.
    #[value(alias = "particle")]
    Particles,
    /// A particle and a frozen wall body.
    Wall,
}

/// Run `jkrdem export lammps`: map, check the output folder, write; returns the text
/// for stdout.
pub fn export_lammps(a: &ExportArgs) -> Result<String> {
    let which = match a.set {
        SetArg::Reduced => Which::Reduced,
        SetArg::Real => Which::Real,
    };
    let calibration = jkrdem::peer::calibrated::is_calibration(&a.source);
    if a.force && a.timestep.is_none() && !calibration {
        return Err(InvalidParam::new("--force", "given", "with --timestep or a calibration's output folder").into());
    }
    let src = if calibration {
        jkrdem::peer::calibrated::read(&a.source, which, a.pp_surface_energy, a.force)?
    } else {
        jkrdem::peer::read(&a.source, which, a.pp_surface_energy)?
    };
    let out_path = match &a.output {
        Some(p) => p.clone(),
        None if a.source.is_dir() => a.source.join("lammps"),
        None => Path::new("out").join(format!("{}_lammps", stem(&a.source))),
    };
    if out_path.is_file() {
        return Err(InvalidParam::new("--output", out_path.display(), "a folder (this is a file)").into());
    }
    let opts = ExportOptions {
        matching: if a.matching.is_some() { Match::StickingVelocity } else { Match::Refuse },
        speed: a.speed,
        timestep: a.timestep,
        force: a.force,
    };
    let mut prov = Provenance::new(
        "export lammps",
        serde_json::json!({"source": a.source.display().to_string(), "set": format!("{:?}", a.set).to_lowercase(),
            "match": a.matching.map(|_| "sticking-velocity"), "speed": a.speed, "timestep": a.timestep,
            "pp_surface_energy": a.pp_surface_energy}),
        serde_json::json!({"peer": "LAMMPS pair_style granular", "conventions": jkrdem::peer::lammps::CHECKED_VERSION}),
        vec![],
    );
    if calibration {
        for f in jkrdem::peer::calibrated::files_read(&a.source)? {
            prov.read_file(&f)?;
        }
    } else {
        let read_path = if a.source.is_dir() { a.source.join("fit.json") } else { a.source.clone() };
        prov.read_file(&read_path)?;
    }
    let exported = export(&src, &opts, &prov)?;
    for w in &exported.warnings {
        eprintln!("{w}");
    }
    let out = OutputDir::prepare_for(&out_path, "export-lammps", &stem(&a.source), a.overwrite)?;
    let files = exported.write(&out, &prov)?;
    let mut s = exported.summary();
    s.push_str(&format!("written to {}/\n", out.path().display()));
    for f in files {
        s.push_str(&format!("  {}\n", f.display()));
    }
    Ok(s)
}

fn stem(p: &Path) -> String {
    let p = if p.is_dir() { p.canonicalize().unwrap_or_else(|_| p.to_path_buf()) } else { p.to_path_buf() };
    p.file_stem().map(|s| s.to_string_lossy().into_owned()).filter(|s| !s.is_empty()).unwrap_or_else(|| "export".into())
}

/// Run `jkrdem import lammps`; returns the report.
pub fn import_lammps(a: &ImportArgs) -> Result<String> {
    let assume_si = match a.units.as_deref() {
        None => false,
        Some("si") => true,
        Some(u) => return Err(InvalidParam::new("--units", u, "si (only SI inputs can be imported)").into()),
    };
    let mut vars = vec![];
    for v in &a.vars {
        let (k, x) = v.split_once('=').ok_or_else(|| InvalidParam::new("--var", v, "NAME=VALUE"))?;
        vars.push((k.to_string(), x.to_string()));
    }
    let types = match &a.types {
        None => None,
        Some(t) => {
            let w: Vec<&str> = t.split_whitespace().collect();
            match w.as_slice() {
                [i, j] => Some((i.to_string(), j.to_string())),
                _ => return Err(InvalidParam::new("--types", t, "two type fields, as \"1 2\"").into()),
            }
        }
    };
    let text = std::fs::read_to_string(&a.file)
        .map_err(|e| Error::Input(format!("cannot read LAMMPS file {}: {e}", a.file.display())))?;
    let input = read(&text, Vars::with(&vars)).map_err(|e| Error::Input(format!("{}: {e}", a.file.display())))?;
    let opts = ImportOptions {
        radius: a.radius,
        density: a.density,
        bodies: match a.bodies {
            BodiesArg::Particles => Bodies::Particles,
            BodiesArg::Wall => Bodies::Wall,
        },
        types,
        assume_si,
        speeds: a.speeds.clone(),
        real: a.real_youngs.map(|youngs| Real {
            youngs,
            surface_energy: a.real_surface_energy,
            friction: a.real_friction,
            rolling_angle: a.real_rolling_angle,
        }),
    };
    let imp = import(&input, &opts).map_err(|e| match e {
        Error::Input(m) => Error::Input(format!("{}: {m}", a.file.display())),
        other => other,
    })?;
    if a.json {
        serde_json::to_string_pretty(&imp).map(|s| s + "\n").map_err(|e| Error::Report(e.to_string()))
    } else {
        Ok(imp.text())
    }
}
