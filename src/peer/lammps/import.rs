//! `jkrdem import lammps`: what a user's `pair_coeff ... jkr` line means in this
//! model: e(v), the sticking velocity, the damping coefficient, and, given the real
//! modulus, how far the set is from the `sticking` and `fast` reductions of the real
//! one (model.md §5).

use super::coeffs::{inertia, PairLaw};
use super::matching::{law_impact, sticking_velocity, velocity_scale};
use super::parse::{CoeffLine, Input};
use crate::contact::damping::restitution_from_alpha;
use crate::error::{check, Error, InvalidParam, Result};
use serde::Serialize;
use std::f64::consts::PI;

/// What the imported line is a contact of.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Bodies {
    /// Two identical particles (`R* = r/2`, `m* = m/2`).
    Particles,
    /// A particle and a frozen wall body (`R* = r`, `m* = m`).
    Wall,
}

/// The real properties to compare with, all optional but the modulus.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Real {
    /// Real Young's modulus \[Pa\] (same Poisson ratio as the file's).
    pub youngs: f64,
    /// Real surface energy [J/m^2].
    pub surface_energy: Option<f64>,
    /// Real sliding friction \[-\].
    pub friction: Option<f64>,
    /// Real critical rolling angle \[rad\].
    pub rolling_angle: Option<f64>,
}

/// Options of an import.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ImportOptions {
    /// Particle radius \[m\].
    pub radius: f64,
    /// Particle density [kg/m^3].
    pub density: f64,
    /// What the line is a contact of.
    pub bodies: Bodies,
    /// Which `pair_coeff` (its two type fields); `None`: the first.
    pub types: Option<(String, String)>,
    /// The file's numbers are SI although it sets no `units`.
    pub assume_si: bool,
    /// Speeds \[m/s\] for e(v); empty: 12 log-spaced in [1.05, 20] v_s.
    pub speeds: Vec<f64>,
    /// The real set, to compare with the reductions.
    pub real: Option<Real>,
}

/// One reduction law's view of the file's set.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LawView {
    /// `sticking` or `fast`.
    pub law: &'static str,
    /// The real surface energy this law would have reduced to the file's [J/m^2].
    pub implied_real_surface_energy: f64,
    /// The file's surface energy over the law's reduction of the real one \[-\].
    pub surface_energy_ratio: Option<f64>,
    /// The file's sticking velocity over the real set's (both with LAMMPS's break) \[-\].
    pub sticking_velocity_ratio: Option<f64>,
    /// The real friction this law would have reduced to the file's \[-\].
    pub implied_real_friction: f64,
    /// The file's friction over the law's reduction of the real one \[-\].
    pub friction_ratio: Option<f64>,
    /// The real rolling angle this law would have reduced to the file's (from
    /// `mu_roll = 2 theta_crit` at the equilibrium contact) \[rad\].
    pub implied_real_rolling_angle: Option<f64>,
    /// The file's rolling friction over the law's reduction of the real one \[-\].
    pub rolling_ratio: Option<f64>,
    /// The rolling spring over the law's `4 c_R F_C / R*` at the equilibrium contact \[-\].
    pub rolling_stiffness_ratio: Option<f64>,
}

/// The comparison with the reductions of the real set.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReductionCheck {
    /// `lambda = E_file / E_real` \[-\].
    pub lambda: f64,
    /// Time-step gain over the real set, `lambda^(-2/5)` \[-\].
    pub time_step_gain: f64,
    /// The `sticking` and `fast` laws.
    pub laws: Vec<LawView>,
}

/// What the line means in this model.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Imported {
    /// The file line.
    pub line: usize,
    /// Its type fields.
    pub types: (String, String),
    /// The law (LAMMPS break rule).
    pub law: PairLaw,
    /// Hertzian restitution of its damping \[-\].
    pub hertz_restitution: f64,
    /// Sticking velocity \[m/s\].
    pub sticking_velocity: f64,
    /// Undamped sticking velocity \[m/s\].
    pub undamped_sticking_velocity: f64,
    /// e(v): `(v [m/s], e, stuck, contact time [s])`.
    pub curve: Vec<(f64, f64, bool, f64)>,
    /// The comparison with the real set, when given.
    pub reductions: Option<ReductionCheck>,
    /// What was read but not imported.
    pub notes: Vec<String>,
}

/// Import the chosen `pair_coeff` of `input`.
pub fn import(input: &Input, opts: &ImportOptions) -> Result<Imported> {
    match input.units.as_deref() {
        Some("si") => {}
        Some(u) => {
            return Err(Error::Input(format!(
                "units {u}: only SI inputs can be imported (LAMMPS 'units si'); write the set in SI"
            )))
        }
        None if opts.assume_si => {}
        None => return Err(Error::Input(
            "the file sets no units (LAMMPS's default is lj): pass --units si if its numbers are SI (an include file)"
                .into(),
        )),
    }
    let r = check::positive("--radius", opts.radius)?;
    let rho = check::positive("--density", opts.density)?;
    let line: &CoeffLine = match &opts.types {
        None => input.coeffs.first().ok_or_else(|| Error::Input("no pair_coeff line in the file".into()))?,
        Some(t) => input.coeffs.iter().find(|c| &c.types == t).ok_or_else(|| {
            let have: Vec<String> = input.coeffs.iter().map(|c| format!("{} {}", c.types.0, c.types.1)).collect();
            InvalidParam::new(
                "--types",
                format!("{} {}", t.0, t.1),
                format!("one of the file's pair_coeff types: {}", have.join(", ")),
            )
        })?,
    };
    let m = rho * 4.0 / 3.0 * PI * r.powi(3);
    let (rs, ms, is) = match opts.bodies {
        Bodies::Particles => (0.5 * r, 0.5 * m, inertia(m, r, true)),
        Bodies::Wall => (r, m, inertia(m, r, false)),
    };
    let law = line.coeff.to_law(rs, ms, is).map_err(|e| Error::Input(format!("line {}: {e}", line.line)))?;
    let v_s = sticking_velocity(&law)?;
    let v_c0 = (2.0 * law.rule.scaled_pull_off_work()).sqrt() * velocity_scale(&law);
    let speeds = if opts.speeds.is_empty() {
        (0..12).map(|k| 1.05 * v_s * (20.0f64 / 1.05).powf(k as f64 / 11.0)).collect()
    } else {
        opts.speeds.iter().map(|&v| check::positive("--speed", v)).collect::<Result<Vec<_>, _>>()?
    };
    let curve =
        speeds.iter().map(|&v| law_impact(&law, v).map(|(e, s, t)| (v, e, s, t))).collect::<Result<Vec<_>>>()?;
    let reductions = match opts.real {
        None => None,
        Some(real) => Some(compare(&law, &line.coeff, &real, v_s)?),
    };
    Ok(Imported {
        line: line.line,
        types: line.types.clone(),
        hertz_restitution: restitution_from_alpha(law.alpha),
        law,
        sticking_velocity: v_s,
        undamped_sticking_velocity: v_c0,
        curve,
        reductions,
        notes: input.notes.clone(),
    })
}

/// The `sticking` and `fast` views of the file's set against the real one.
fn compare(law: &PairLaw, c: &super::coeffs::PairCoeff, real: &Real, v_s: f64) -> Result<ReductionCheck> {
    let e_r = check::positive("--real-youngs", real.youngs)?;
    let lambda = c.youngs / e_r;
    if lambda > 1.0 + 1e-12 {
        return Err(InvalidParam::new(
            "--real-youngs",
            e_r,
            format!("at least the file's modulus {:e} Pa (a reduction lowers the modulus)", c.youngs),
        )
        .into());
    }
    let g = law.pair.surface_energy;
    let f_c = law.pair.pull_off_force();
    let mut views = vec![];
    for (name, p_mu) in [("sticking", 0.0), ("fast", -0.4)] {
        let target_g = real.surface_energy.map(|gr| gr * lambda.powf(0.4));
        let v_ratio = match real.surface_energy {
            None => None,
            Some(gr) => {
                let mut real_law = *law;
                real_law.pair.youngs = law.pair.youngs / lambda;
                real_law.pair.shear = law.pair.shear / lambda;
                real_law.pair.surface_energy = gr;
                Some(v_s / sticking_velocity(&real_law)?)
            }
        };
        let mu_r = c.rolling.map(|r| r.friction);
        views.push(LawView {
            law: name,
            implied_real_surface_energy: g * lambda.powf(-0.4),
            surface_energy_ratio: target_g.map(|t| g / t),
            sticking_velocity_ratio: v_ratio,
            implied_real_friction: c.friction / lambda.powf(p_mu),
            friction_ratio: real.friction.map(|mu| c.friction / (mu * lambda.powf(p_mu))),
            implied_real_rolling_angle: mu_r.map(|m| 0.5 * m / lambda.powf(p_mu)),
            rolling_ratio: match (mu_r, real.rolling_angle) {
                (Some(m), Some(t)) => Some(m / (2.0 * t * lambda.powf(p_mu))),
                _ => None,
            },
            rolling_stiffness_ratio: c.rolling.map(|r| r.stiffness / (4.0 * lambda.powf(p_mu) * f_c / law.pair.radius)),
        });
    }
    Ok(ReductionCheck { lambda, time_step_gain: lambda.powf(-0.4), laws: views })
}

impl Imported {
    /// The report: `#` comment lines, then the e(v) CSV.
    pub fn text(&self) -> String {
        let l = &self.law;
        let p = &l.pair;
        let mut s = format!(
            "# pair_coeff {} {} (line {}) in jkrdem's terms (LAMMPS break at the tensile force peak = break_rule \"lammps\")\n",
            self.types.0, self.types.1, self.line
        );
        s.push_str(&format!(
            "# E* = {:e} Pa, G* = {:e} Pa, gamma = {:e} J/m^2, R* = {:e} m, m* = {:e} kg\n",
            p.youngs, p.shear, p.surface_energy, p.radius, p.mass
        ));
        s.push_str(&format!("# damping alpha = {} (Hertz restitution {:.6})\n", l.alpha, self.hertz_restitution));
        s.push_str(&format!(
            "# sticking velocity {:e} m/s (undamped {:e} m/s); sliding friction mu = {}\n",
            self.sticking_velocity, self.undamped_sticking_velocity, l.resistance.mu
        ));
        s.push_str("# slip rule: LAMMPS's, spring and dashpot together at the limit (jkrdem: slip_rule = \"total\")\n");
        if let Some(k) = l.resistance.rolling_stiffness {
            s.push_str(&format!(
                "# rolling sds: k_roll = {k:e} N/m, i.e. the seed's spring 4 c_R F_C / R* at equilibrium with c_R = {:.6}; mu_roll = {} (seed theta_crit = mu_roll / 2 = {})\n",
                k * p.radius / (4.0 * p.pull_off_force()),
                l.resistance.rolling_friction.unwrap_or(0.0),
                l.resistance.theta_crit
            ));
        }
        if let Some(r) = &self.reductions {
            s.push_str(&format!(
                "# against the real modulus: lambda = {:.6e}, time-step gain lambda^(-2/5) = {:.4}\n",
                r.lambda, r.time_step_gain
            ));
            for v in &r.laws {
                s.push_str(&format!(
                    "#   {} law: implied real surface energy {:e} J/m^2, friction {}",
                    v.law, v.implied_real_surface_energy, v.implied_real_friction
                ));
                if let Some(t) = v.implied_real_rolling_angle {
                    s.push_str(&format!(", rolling angle {t}"));
                }
                s.push('\n');
                let mut parts = vec![];
                if let Some(x) = v.surface_energy_ratio {
                    parts.push(format!("surface energy {x:.4}x the law's"));
                }
                if let Some(x) = v.sticking_velocity_ratio {
                    parts.push(format!("sticking velocity {x:.4}x the real set's"));
                }
                if let Some(x) = v.friction_ratio {
                    parts.push(format!("friction {x:.4}x"));
                }
                if let Some(x) = v.rolling_ratio {
                    parts.push(format!("rolling friction {x:.4}x"));
                }
                if let Some(x) = v.rolling_stiffness_ratio {
                    parts.push(format!("rolling spring {x:.4}x"));
                }
                if !parts.is_empty() {
                    s.push_str(&format!("#     the file's: {}\n", parts.join(", ")));
                }
            }
        }
        for n in &self.notes {
            s.push_str(&format!("# note: {n}\n"));
        }
        s.push_str("v_in,e,stuck,contact_time\n");
        for (v, e, st, t) in &self.curve {
            s.push_str(&format!("{v},{e},{},{t}\n", u8::from(*st)));
        }
        s
    }
}
