//! Argument types of the subcommands that are not studies (`impact`, `sticking`,
//! `fit --data`), and those subcommands: flags in, CSV text out.

use clap::{Args, ValueEnum};
use jkrdem::contact::{BreakRule, Damping, Particle, Partner};
use jkrdem::error::{InvalidParam, Result};
use jkrdem::io::table;
use jkrdem::scene::impact::batch::sweep;
use jkrdem::scene::impact::sticking::sticking_velocity;
use jkrdem::scene::impact::{ImpactModel, Integrator};
use jkrdem::study::oblique::{oblique_line, OBLIQUE_HEADER};
use jkrdem::study::sweep::{impact_row, IMPACT_HEADER};

/// Which partner `--partner` names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PartnerArg {
    /// A rigid flat wall (the default without `--wall-youngs`).
    RigidWall,
    /// An elastic wall (needs `--wall-youngs`, `--wall-poisson`).
    Wall,
    /// An identical particle, head-on (velocities are relative).
    Particle,
}

/// Which break rule `--break` names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum BreakArg {
    /// Contact lost at `delta = -delta_C` (default).
    Marshall,
    /// Contact lost at the tensile force peak `-F_C`, as LAMMPS.
    Lammps,
}

/// The physical parameters of an impact, as flags (SI units).
#[derive(Debug, Clone, Args)]
pub struct ImpactArgs {
    /// Particle radius [m].
    #[arg(long, allow_hyphen_values = true)]
    pub radius: f64,
    /// Particle density [kg/m^3].
    #[arg(long, allow_hyphen_values = true)]
    pub density: f64,
    /// Particle Young's modulus [Pa].
    #[arg(long, allow_hyphen_values = true)]
    pub youngs: f64,
    /// Particle Poisson ratio [-], in (-1, 0.5).
    #[arg(long, allow_hyphen_values = true)]
    pub poisson: f64,
    /// Surface energy gamma of the pair [J/m^2] (work of adhesion 2 gamma).
    #[arg(long, allow_hyphen_values = true)]
    pub surface_energy: f64,
    /// Normal damping (`--damping` or `--restitution`).
    #[command(flatten)]
    pub damping: DampingArgs,
    /// The partner and the break rule.
    #[command(flatten)]
    pub contact: PartnerArgs,
    /// Integrator step parameter h in (0, 1] (docs/impact.md).
    #[arg(long, allow_hyphen_values = true, default_value_t = 0.2)]
    pub step: f64,
}

/// Damping: exactly one of `--damping` and `--restitution`.
#[derive(Debug, Clone, Args)]
#[group(required = true, multiple = false)]
pub struct DampingArgs {
    /// Damping coefficient alpha >= 0.
    #[arg(long, allow_hyphen_values = true)]
    pub damping: Option<f64>,
    /// Target Hertzian restitution in (0, 1], converted to alpha.
    #[arg(long, allow_hyphen_values = true)]
    pub restitution: Option<f64>,
}

/// What the particle hits and how contacts break: shared by `impact`, `sticking` and
/// `fit --data`.
#[derive(Debug, Clone, Args)]
pub struct PartnerArgs {
    /// Wall Young's modulus [Pa] (elastic wall).
    #[arg(long, allow_hyphen_values = true, requires = "wall_poisson")]
    pub wall_youngs: Option<f64>,
    /// Wall Poisson ratio [-] (elastic wall).
    #[arg(long, allow_hyphen_values = true, requires = "wall_youngs")]
    pub wall_poisson: Option<f64>,
    /// What the particle hits (default: rigid wall, or wall with --wall-youngs).
    #[arg(long, value_enum)]
    pub partner: Option<PartnerArg>,
    /// Break rule.
    #[arg(long = "break", value_enum, default_value = "marshall")]
    pub break_rule: BreakArg,
}

impl PartnerArgs {
    /// The checked partner: `--partner particle`, an elastic wall from the wall flags, or a
    /// rigid wall.
    pub fn partner(&self) -> Result<Partner, InvalidParam> {
        let wall = match (self.wall_youngs, self.wall_poisson) {
            (Some(e), Some(nu)) => Some(Partner::wall(e, nu).map_err(as_flag)?),
            _ => None,
        };
        match (self.partner, wall) {
            (Some(PartnerArg::Particle), Some(_)) | (Some(PartnerArg::RigidWall), Some(_)) => {
                Err(InvalidParam::new("--wall-youngs", self.wall_youngs.unwrap_or(0.0), "only with --partner wall"))
            }
            (Some(PartnerArg::Particle), None) => Ok(Partner::Particle),
            (Some(PartnerArg::Wall), None) => Err(InvalidParam::new(
                "--wall-youngs",
                "missing",
                "a modulus [Pa] > 0, with --wall-poisson, for --partner wall",
            )),
            (_, Some(w)) => Ok(w),
            (_, None) => Ok(Partner::RigidWall),
        }
    }

    /// The break rule.
    pub fn rule(&self) -> BreakRule {
        match self.break_rule {
            BreakArg::Marshall => BreakRule::Marshall,
            BreakArg::Lammps => BreakRule::Lammps,
        }
    }
}

impl ImpactArgs {
    /// The checked particle (errors name the flag).
    pub fn particle(&self) -> Result<Particle, InvalidParam> {
        Particle::new(self.radius, self.density, self.youngs, self.poisson).map_err(as_flag)
    }

    /// The checked model.
    pub fn model(&self) -> Result<ImpactModel> {
        let damping = match (self.damping.damping, self.damping.restitution) {
            (Some(a), _) => Damping::Alpha(a),
            (None, Some(e)) => Damping::Restitution(e),
            (None, None) => unreachable!("clap requires one of --damping, --restitution"),
        };
        let particle = self.particle()?;
        let partner = self.contact.partner()?;
        Ok(ImpactModel::new(particle, partner, self.surface_energy, damping, self.contact.rule()).map_err(as_flag)?)
    }

    /// The checked integrator.
    pub fn integrator(&self) -> Result<Integrator, InvalidParam> {
        Integrator::with_step(self.step).map_err(as_flag)
    }
}

/// `jkrdem impact`: the CSV table of impacts at the given speeds; errors name them
/// `flag` (the spelling the user wrote: `--speed`, or the old `--velocity`).
pub fn impact_csv(args: &ImpactArgs, velocities: &[f64], flag: &str) -> Result<String> {
    Ok(table::render(None, &IMPACT_HEADER, &impact_rows(args, velocities, flag)?))
}

/// The rows of [`impact_csv`] (columns [`IMPACT_HEADER`]), checked finite: the Python
/// package's `jkrdem.impact` calls this too.
pub fn impact_rows(args: &ImpactArgs, velocities: &[f64], flag: &str) -> Result<Vec<Vec<f64>>> {
    let model = args.model()?;
    let integ = args.integrator()?;
    for &v in velocities {
        model.check_speed(flag, v)?;
    }
    let impacts = sweep(&model, velocities, &integ)?;
    let rows: Vec<Vec<f64>> = impacts.iter().map(impact_row).collect();
    for r in &rows {
        if let Some((col, v)) = IMPACT_HEADER.iter().zip(r).find(|(_, v)| !v.is_finite()) {
            return Err(jkrdem::Error::Scene(format!(
                "{col} = {v} at {flag} {:e} m/s: these inputs are outside what the model resolves in double precision",
                r[0]
            )));
        }
    }
    Ok(rows)
}

/// `jkrdem sticking`: the sticking velocity as a one-column CSV.
pub fn sticking_csv(args: &ImpactArgs, rel_tol: f64) -> Result<String> {
    let model = args.model()?;
    let integ = args.integrator()?;
    let rel_tol = jkrdem::error::check::open_range("--rel-tol", rel_tol, 0.0, 0.1)?;
    if model.is_hertz() {
        return Err(as_flag(jkrdem::scene::impact::sticking::no_sticking_without_adhesion()).into());
    }
    let v = sticking_velocity(&model, &integ, rel_tol)?;
    Ok(format!("v_crit\n{v}\n"))
}

/// The known properties for `jkrdem fit --data`: the flags of `jkrdem impact` without
/// the fitted ones (`--surface-energy`, `--damping`, `--restitution`). `--youngs` is the
/// modulus the user chooses for the DEM set.
#[derive(Debug, Clone, Args)]
pub struct KnownArgs {
    /// Particle radius [m].
    #[arg(long, allow_hyphen_values = true)]
    pub radius: Option<f64>,
    /// Particle density [kg/m^3].
    #[arg(long, allow_hyphen_values = true)]
    pub density: Option<f64>,
    /// The Young's modulus chosen for the DEM set [Pa].
    #[arg(long, allow_hyphen_values = true)]
    pub youngs: Option<f64>,
    /// Particle Poisson ratio [-].
    #[arg(long, allow_hyphen_values = true)]
    pub poisson: Option<f64>,
    /// The partner and the break rule.
    #[command(flatten)]
    pub contact: PartnerArgs,
}

impl KnownArgs {
    /// The first of these flags given, if any: they belong to `--data` (a study file
    /// names its own particle and partner), so a study file with one is refused.
    pub fn given(&self) -> Option<&'static str> {
        let c = &self.contact;
        [
            ("--radius", self.radius.is_some()),
            ("--density", self.density.is_some()),
            ("--youngs", self.youngs.is_some()),
            ("--poisson", self.poisson.is_some()),
            ("--wall-youngs", c.wall_youngs.is_some()),
            ("--wall-poisson", c.wall_poisson.is_some()),
            ("--partner", c.partner.is_some()),
        ]
        .into_iter()
        .find(|(_, on)| *on)
        .map(|(f, _)| f)
    }
}

impl KnownArgs {
    /// The known properties of a quick fit from the flags: the particle (each of
    /// `--radius`, `--density`, `--youngs`, `--poisson` required, `why` saying where),
    /// the partner and the break rule.
    pub fn known(
        &self,
        why: &str,
    ) -> Result<(Particle, jkrdem::contact::Partner, jkrdem::study::fit::KnownProperties)> {
        let need = |v: Option<f64>, flag: &str| v.ok_or_else(|| InvalidParam::new(flag, "missing", why));
        let particle = Particle::new(
            need(self.radius, "--radius")?,
            need(self.density, "--density")?,
            need(self.youngs, "--youngs")?,
            need(self.poisson, "--poisson")?,
        )
        .map_err(as_flag)?;
        let partner = self.contact.partner()?;
        Ok((particle, partner, jkrdem::study::fit::KnownProperties::new(particle, partner, self.contact.rule())))
    }
}

/// `jkrdem fit --data FILE`: CSV rows `name,value,sd`. With `output` the fit is also
/// written there as a fit study writes it (`fit.json`, `fit_curve.csv`, `fit.svg`,
/// named after the data file), so `jkrdem export lammps FOLDER` reads it; the folder
/// is checked (jkrdem's `--overwrite` rules) before the fit runs.
pub fn quick_fit_csv(
    data: &std::path::Path,
    k: &KnownArgs,
    output: Option<&std::path::Path>,
    overwrite: bool,
) -> Result<String> {
    use jkrdem::study::fit::{quick_fit, quick_fit_into, FitData};
    let (particle, partner, known) = k.known("required with --data")?;
    let d = FitData::read(data)?;
    let fit = match output {
        None => quick_fit(&d, &known)?,
        Some(dir) => {
            let name = data.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "fit".into());
            let out = jkrdem::io::OutputDir::prepare_for(dir, "fit", &name, overwrite)?;
            let mut prov = jkrdem::io::Provenance::new(
                "fit",
                serde_json::json!({"name": name, "command": "fit --data", "data": data.display().to_string(),
                    "known": {"particle": particle, "partner": partner, "break": k.contact.rule().name()}}),
                serde_json::json!({"break_rule": k.contact.rule().name(), "damping": "eta_N = alpha sqrt(m* (4/3) E a)",
                    "model": "e = Phi(alpha, v / v_c0) of the impact engine (docs/fit.md)"}),
                vec![],
            );
            prov.read_file(data)?;
            let fit = quick_fit_into(&d, &known, &name, &out, &prov)?;
            eprintln!("fit written to {}/ (fit.json, fit_curve.csv, fit.svg)", out.path().display());
            fit
        }
    };
    for line in fit.notices() {
        eprintln!("{line}");
    }
    let mut s = String::from("name,value,sd\n");
    for (n, v, sd) in fit.rows {
        s.push_str(&format!("{n},{v},{sd}\n"));
    }
    Ok(s)
}

/// The tangential flags of `jkrdem oblique` (docs/contact.md, `[contact.resistance]`).
/// The impacts are given either as `--speed` and `--angle`, or as `--normal-speed` and
/// `--tangential-speed`.
#[derive(Debug, Clone, Args)]
pub struct ObliqueArgs {
    /// Impact angles [deg from the normal, in [0, 90)], comma separated (with --speed).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub angle: Vec<f64>,
    /// Impact speed [m/s] (normal speed v cos(angle), tangential v sin(angle)).
    #[arg(long, allow_hyphen_values = true)]
    pub speed: Option<f64>,
    /// Normal (approach) speed [m/s] (with --tangential-speed, instead of --speed and --angle).
    #[arg(long, allow_hyphen_values = true)]
    pub normal_speed: Option<f64>,
    /// Tangential speeds [m/s], comma separated (with --normal-speed).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub tangential_speed: Vec<f64>,
    /// Incident spin [rad/s] about the axis normal to the plane of impact (positive:
    /// topspin, reducing the slip of a particle moving in +x).
    #[arg(long, allow_hyphen_values = true, default_value_t = 0.0)]
    pub spin: f64,
    /// Incident spin of the partner particle [rad/s] (--partner particle only).
    #[arg(long, allow_hyphen_values = true, default_value_t = 0.0)]
    pub partner_spin: f64,
    /// Sliding friction coefficient mu >= 0.
    #[arg(long, allow_hyphen_values = true, default_value_t = 0.3)]
    pub friction: f64,
    /// Critical rolling angle theta_crit [rad] >= 0.
    #[arg(long, allow_hyphen_values = true, default_value_t = 0.01)]
    pub theta_crit: f64,
    /// Damping coefficient alpha_t of the tangential and rolling dashpots (default: the normal alpha).
    #[arg(long, allow_hyphen_values = true)]
    pub tangential_damping: Option<f64>,
    /// Damping coefficient of the rolling dashpot alone (default: --tangential-damping).
    #[arg(long, allow_hyphen_values = true)]
    pub rolling_damping: Option<f64>,
    /// A constant rolling spring k_roll [N/m] (default: the seed's 4 F_C ah^(3/2)).
    #[arg(long, allow_hyphen_values = true)]
    pub rolling_stiffness: Option<f64>,
    /// Multiplier of the seed's rolling spring [-] (default 1; not with --rolling-stiffness,
    /// which replaces the seed's spring).
    #[arg(long, allow_hyphen_values = true, default_value_t = 1.0, conflicts_with = "rolling_stiffness")]
    pub rolling_stiffness_factor: f64,
    /// Rolling friction mu_r [-]: the rolling limit mu_r F_L |F_ne/F_C + 2| R instead of the seed's.
    #[arg(long, allow_hyphen_values = true)]
    pub rolling_friction: Option<f64>,
    /// No rolling resistance (refused with the rolling flags it would silence).
    #[arg(long, conflicts_with_all = ["rolling_stiffness", "rolling_stiffness_factor", "rolling_friction", "rolling_damping"])]
    pub no_rolling: bool,
    /// How a spring at its limit is reset: total (default; spring and dashpot together
    /// carry the limit, as LAMMPS) or spring (the spring alone).
    #[arg(long, value_enum, default_value = "total")]
    pub slip_rule: SlipArg,
}

impl ObliqueArgs {
    /// The impacts asked for, as `(angle [deg], v_n, v_t)` [m/s]: one of the two ways
    /// of giving them, each checked; both, neither or half of one is an error naming
    /// the flags.
    pub fn impacts(&self) -> Result<Vec<(f64, f64, f64)>> {
        use jkrdem::error::check;
        use jkrdem::scene::oblique::check_angle;
        let polar = self.speed.is_some() || !self.angle.is_empty();
        let split = self.normal_speed.is_some() || !self.tangential_speed.is_empty();
        match (polar, split) {
            (true, true) => Err(InvalidParam::new(
                "--speed/--angle",
                "given with --normal-speed/--tangential-speed",
                "one way of giving the impacts: --speed with --angle, or --normal-speed with --tangential-speed",
            )
            .into()),
            (false, false) => Err(InvalidParam::new(
                "--speed",
                "missing",
                "--speed with --angle, or --normal-speed with --tangential-speed",
            )
            .into()),
            (true, false) => {
                let v = check::positive("--speed", self.speed.ok_or_else(|| missing("--speed", "--angle"))?)?;
                if self.angle.is_empty() {
                    return Err(missing("--angle", "--speed").into());
                }
                self.angle
                    .iter()
                    .map(|&a| {
                        check_angle(a).map_err(as_flag)?;
                        let (s, c) = a.to_radians().sin_cos();
                        Ok((a, v * c, v * s))
                    })
                    .collect()
            }
            (false, true) => {
                let vn = check::positive(
                    "--normal-speed",
                    self.normal_speed.ok_or_else(|| missing("--normal-speed", "--tangential-speed"))?,
                )?;
                if self.tangential_speed.is_empty() {
                    return Err(missing("--tangential-speed", "--normal-speed").into());
                }
                self.tangential_speed
                    .iter()
                    .map(|&vt| {
                        if !vt.is_finite() {
                            return Err(InvalidParam::new("--tangential-speed", vt, "a finite number [m/s]").into());
                        }
                        Ok((vt.atan2(vn).to_degrees(), vn, vt))
                    })
                    .collect()
            }
        }
    }
}

/// A parameter error with its field renamed to the command-line flag that set it:
/// `surface_energy` becomes `--surface-energy` (a field already a flag is kept).
fn as_flag(mut e: InvalidParam) -> InvalidParam {
    if !e.field.starts_with("--") {
        e.field = format!("--{}", e.field.replace('_', "-"));
    }
    e
}

/// The error of a flag that needs another.
fn missing(flag: &str, with: &str) -> InvalidParam {
    InvalidParam::new(flag, "missing", format!("required with {with}"))
}

/// `--slip-rule`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SlipArg {
    /// The spring alone is reset to the limit.
    Spring,
    /// Spring and dashpot together carry the limit (LAMMPS).
    Total,
}

/// `jkrdem oblique`: the CSV table of oblique impacts at the given angles.
pub fn oblique_csv(args: &ImpactArgs, o: &ObliqueArgs) -> Result<String> {
    use jkrdem::contact::Resistance;
    use jkrdem::scene::oblique::ObliqueModel;
    let base = args.model()?;
    let integ = args.integrator()?;
    let res = Resistance {
        mu: o.friction,
        theta_crit: o.theta_crit,
        damping: o.tangential_damping,
        rolling_damping: o.rolling_damping,
        rolling: !o.no_rolling,
        rolling_stiffness: o.rolling_stiffness,
        rolling_stiffness_factor: o.rolling_stiffness_factor,
        rolling_friction: o.rolling_friction,
        slip_rule: match o.slip_rule {
            SlipArg::Spring => jkrdem::contact::SlipRule::Spring,
            SlipArg::Total => jkrdem::contact::SlipRule::Total,
        },
        ..Resistance::default()
    };
    res.validate().map_err(|e| {
        let flag = match e.field.as_str() {
            "mu" => "--friction".to_string(),
            "damping" => "--tangential-damping".to_string(),
            f => format!("--{}", f.replace('_', "-")),
        };
        InvalidParam { field: flag, ..e }
    })?;
    let impacts = o.impacts()?;
    // A surface (or tangential) speed beyond the bar wave speed sqrt(E/rho) is no
    // impact: the centrifugal stress rho (omega r)^2 would exceed the modulus.
    let c = (base.particle.youngs / base.particle.density).sqrt();
    let r = base.particle.radius;
    for (field, v) in [("--spin", o.spin), ("--partner-spin", o.partner_spin)] {
        if !(v.is_finite() && v.abs() * r <= c) {
            return Err(InvalidParam::new(
                field,
                v,
                format!("|spin| r up to the bar wave speed sqrt(E/rho) = {c:.3e} m/s: |spin| <= {:.3e} rad/s", c / r),
            )
            .into());
        }
    }
    for &(_, _, vt) in &impacts {
        if vt.abs() > c {
            let field = if o.speed.is_some() { "--speed" } else { "--tangential-speed" };
            return Err(InvalidParam::new(
                field,
                vt,
                format!("tangential speeds up to the bar wave speed sqrt(E/rho) = {c:.3e} m/s"),
            )
            .into());
        }
    }
    if o.partner_spin != 0.0 && base.partner != jkrdem::contact::Partner::Particle {
        return Err(InvalidParam::new("--partner-spin", o.partner_spin, "0 unless --partner particle").into());
    }
    let model = ObliqueModel::new(
        base.particle,
        base.partner,
        base.pair.surface_energy,
        Damping::Alpha(base.alpha),
        base.rule,
        &res,
    )
    .map_err(as_flag)?;
    for &(_, vn, _) in &impacts {
        base.check_speed("--speed", vn)?;
    }
    let speeds: Vec<(f64, f64)> = impacts.iter().map(|&(_, vn, vt)| (vn, vt)).collect();
    let results = model.batch(&speeds, (o.spin, o.partner_spin), &integ)?;
    let mut s = OBLIQUE_HEADER.join(",");
    s.push('\n');
    for ((a, vn, vt), i) in impacts.iter().zip(&results) {
        let defined = [
            ("v_t_out", i.v_t_out),
            ("spin_out", i.spin_out),
            ("partner_spin_out", i.partner_spin_out),
            ("e_n", i.normal.e),
            ("e_t", if *vt == 0.0 { 0.0 } else { i.e_t }),
            ("rebound_angle", if i.normal.stuck { 0.0 } else { i.rebound_angle }),
            ("slip_fraction", i.slip_fraction),
            ("contact_time", i.normal.contact_time),
            ("max_overlap", i.normal.max_overlap),
            ("turn", i.turn),
        ];
        if let Some((col, v)) = defined.iter().find(|(_, v)| !v.is_finite()) {
            return Err(jkrdem::Error::Scene(format!(
                "{col} = {v} at angle {a} deg, v_n = {vn:e} m/s, v_t = {vt:e} m/s, --spin {:e} rad/s: these inputs are outside what the model resolves in double precision",
                o.spin
            )));
        }
        s.push_str(&oblique_line(o.speed.unwrap_or(vn.hypot(*vt)), *a, i, r, 0, &res, model.law.alpha_t()));
    }
    Ok(s)
}
