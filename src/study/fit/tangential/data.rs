//! The oblique-impact measurement file: tangential restitution, rebound angle and/or
//! rebound spin against the impact angle (docs/fit.md, "The tangential fit").
//!
//! Format: CSV, column `angle` [deg from the normal, in [0, 90)] and one or more of
//! `e_t` \[-\] (`u_out / u_in` of the centre of mass), `rebound_angle` [deg from the
//! normal], `spin` [rad/s, the sign of docs/oblique.md: positive is topspin for a
//! particle moving in `+x`], each with an optional standard deviation `e_t_sd`,
//! `rebound_angle_sd`, `spin_sd` (same unit, > 0). The impact speed \[m/s\] is a column
//! `speed` or one comment line `# speed = 3.9`. Lines starting with `#` are comments;
//! a value `nan` marks an observable not measured at that row (`e_t` must be `nan` at
//! normal incidence, where it is undefined). The incident spin is zero.

use crate::error::{Error, InvalidParam, Result};
use crate::io::table::parse_numeric;
use crate::scene::oblique::{check_angle, ObliqueImpact};
use serde::Serialize;
use std::path::Path;

/// What was measured at each angle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Observable {
    /// Tangential restitution of the centre of mass `e_t = u_out / u_in` \[-\].
    ETangential,
    /// Rebound angle of the centre of mass [deg from the normal].
    ReboundAngle,
    /// Rebound spin [rad/s].
    Spin,
}

impl Observable {
    /// Every observable, in the order of the data file's columns.
    pub const ALL: [Observable; 3] = [Observable::ETangential, Observable::ReboundAngle, Observable::Spin];

    /// The data file's column.
    pub fn column(self) -> &'static str {
        match self {
            Observable::ETangential => "e_t",
            Observable::ReboundAngle => "rebound_angle",
            Observable::Spin => "spin",
        }
    }

    /// The column of its standard deviation.
    pub fn sd_column(self) -> &'static str {
        match self {
            Observable::ETangential => "e_t_sd",
            Observable::ReboundAngle => "rebound_angle_sd",
            Observable::Spin => "spin_sd",
        }
    }

    /// Its unit, for labels.
    pub fn unit(self) -> &'static str {
        match self {
            Observable::ETangential => "-",
            Observable::ReboundAngle => "deg from the normal",
            Observable::Spin => "rad/s",
        }
    }

    /// Its value in an impact's result (NaN where undefined: `e_t` at normal incidence,
    /// the rebound angle of a stuck particle).
    ///
    /// ```
    /// use jkrdem::contact::{BreakRule, Damping, Particle, Partner, Resistance};
    /// use jkrdem::scene::{impact::Integrator, oblique::ObliqueModel};
    /// use jkrdem::study::fit::tangential::Observable;
    /// let p = Particle::new(2.5e-3, 4000.0, 3.8e11, 0.23).unwrap();
    /// let m = ObliqueModel::new(p, Partner::RigidWall, 1e-9, Damping::Restitution(0.98), BreakRule::Marshall,
    ///     &Resistance::default()).unwrap();
    /// let i = m.impact(2.0, 2.0, 0.0, &Integrator::default()).unwrap();
    /// assert_eq!(Observable::ETangential.of(&i), i.e_t);
    /// ```
    pub fn of(self, i: &ObliqueImpact) -> f64 {
        match self {
            Observable::ETangential => i.e_t,
            Observable::ReboundAngle => i.rebound_angle,
            Observable::Spin => i.spin_out,
        }
    }
}

/// One measured observable against the rows of the file.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Series {
    /// What it is.
    pub observable: Observable,
    /// Its values per row (unit of [`Observable::unit`]; NaN: not measured there).
    pub value: Vec<f64>,
    /// Their standard deviations, when the file gives them (NaN where not measured).
    pub sd: Option<Vec<f64>>,
}

impl Series {
    /// Rows where it was measured.
    pub fn measured(&self) -> impl Iterator<Item = usize> + '_ {
        self.value.iter().enumerate().filter(|p| p.1.is_finite()).map(|p| p.0)
    }

    /// Standard deviation at row `i` (1 without an sd column: unit weights).
    pub fn sd_at(&self, i: usize) -> f64 {
        self.sd.as_ref().map_or(1.0, |s| s[i])
    }
}

/// Oblique-impact data, validated (module docs).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ObliqueData {
    /// Impact angles [deg from the normal], in [0, 90).
    pub angle: Vec<f64>,
    /// Impact speeds \[m/s\] per row (all equal with a `# speed` line).
    pub speed: Vec<f64>,
    /// `"column"` or `"header"`: where the speed came from.
    pub speed_from: String,
    /// The measured observables, in the order of [`Observable::ALL`].
    pub series: Vec<Series>,
    /// Where the data came from (file name), for messages.
    pub source: String,
}

/// The columns a data file may have.
pub const COLUMNS: &str = "angle, speed, e_t, e_t_sd, rebound_angle, rebound_angle_sd, spin, spin_sd";

impl ObliqueData {
    /// Read and validate a data file; every refusal is `Error::Input` or
    /// `Error::Param` (exit code 2) in one line naming the file and the field.
    pub fn read(path: &Path) -> Result<Self> {
        Self::parse(&crate::study::fit::data::read_text(path)?, &path.display().to_string())
    }

    /// Parse and validate data-file text; `source` names it in messages.
    ///
    /// ```
    /// use jkrdem::study::fit::tangential::ObliqueData;
    /// let d = ObliqueData::parse("# speed = 3.9\nangle,e_t,e_t_sd\n0,nan,nan\n20,0.8,0.01\n40,0.9,0.01\n", "x").unwrap();
    /// assert_eq!((d.speed[1], d.series[0].measured().count()), (3.9, 2));
    /// let e = ObliqueData::parse("# speed = 3.9\nangle,e_t\n95,0.9\n", "x").unwrap_err();
    /// assert!(e.to_string().contains("angle"));
    /// assert!(ObliqueData::parse("angle,e_t\n30,0.9\n", "x").is_err()); // no speed
    /// ```
    pub fn parse(text: &str, source: &str) -> Result<Self> {
        let table = parse_numeric(text, source)?;
        let allowed: Vec<&str> = COLUMNS.split(", ").collect();
        for (k, h) in table.header.iter().enumerate() {
            if !allowed.contains(&h.as_str()) {
                return Err(Error::Input(format!("{source}: unknown column '{h}': allowed {COLUMNS}")));
            }
            if table.header[..k].contains(h) {
                return Err(Error::Input(format!("{source}: column '{h}' appears twice")));
            }
        }
        let col = |name: &str| table.column(name);
        let angle_col = col("angle").ok_or_else(|| {
            Error::Input(format!(
                "{source}: missing column 'angle' [deg from the normal]: allowed a header of angle, one or more of \
                 e_t, rebound_angle, spin (each with an optional _sd column), and speed [m/s] unless a \
                 '# speed = V' line gives it"
            ))
        })?;
        for o in Observable::ALL {
            if col(o.sd_column()).is_some() && col(o.column()).is_none() {
                return Err(Error::Input(format!(
                    "{source}: column '{}' without '{}': allowed an sd column only beside its observable",
                    o.sd_column(),
                    o.column()
                )));
            }
        }
        let present: Vec<Observable> = Observable::ALL.into_iter().filter(|o| col(o.column()).is_some()).collect();
        if present.is_empty() {
            return Err(Error::Input(format!(
                "{source}: no observable column (found '{}'): allowed one or more of e_t, rebound_angle, spin",
                table.header.join(",")
            )));
        }
        let ncol = table.header.len();
        for (i, r) in table.rows.iter().enumerate() {
            if r.len() != ncol {
                return Err(Error::Input(format!("{source}: row {} has {} fields, expected {ncol}", i + 1, r.len())));
            }
        }
        let column = |k: usize| -> Vec<f64> { table.rows.iter().map(|r| r[k]).collect() };
        let header_speed = parse_speed_line(text, source)?;
        let (speed, speed_from) = match (col("speed"), header_speed) {
            (Some(k), None) => (column(k), "column"),
            (None, Some(v)) => (vec![v; table.rows.len()], "header"),
            (Some(k), Some(v)) => {
                if let Some(w) = column(k).into_iter().find(|w| *w != v) {
                    return Err(Error::Input(format!(
                        "{source}: the speed column ({w} m/s) contradicts the '# speed = {v}' line: allowed one \
                         of them, or both equal"
                    )));
                }
                (vec![v; table.rows.len()], "header")
            }
            (None, None) => {
                return Err(Error::Input(format!(
                    "{source}: missing the impact speed: allowed a 'speed' column [m/s] or a '# speed = V' line"
                )))
            }
        };
        let series = present
            .into_iter()
            .map(|o| Series {
                observable: o,
                value: column(col(o.column()).unwrap_or(0)),
                sd: col(o.sd_column()).map(column),
            })
            .collect();
        Self::new(column(angle_col), speed, speed_from, series, source)
    }

    /// Validated data from columns (module docs). Refuses, naming the row: an angle
    /// outside [0, 90), a speed not finite and positive, an infinite value, a finite
    /// `e_t` at normal incidence, a rebound angle outside (-90, 90), an sd not finite
    /// and positive where its value is measured, an observable never measured, and
    /// several observables without their standard deviations (they could not be
    /// weighed against each other).
    pub fn new(angle: Vec<f64>, speed: Vec<f64>, speed_from: &str, series: Vec<Series>, source: &str) -> Result<Self> {
        if angle.is_empty() {
            return Err(Error::Input(format!("{source}: no data rows (a header only)")));
        }
        for (i, (&a, &v)) in angle.iter().zip(&speed).enumerate() {
            check_angle(a)
                .map_err(|e| InvalidParam::new(format!("{source}: angle (row {})", i + 1), e.value, e.allowed))?;
            if !(v.is_finite() && v > 0.0) {
                return Err(
                    InvalidParam::new(format!("{source}: speed (row {})", i + 1), v, "finite and > 0 (m/s)").into()
                );
            }
        }
        for s in &series {
            let (name, sd_name) = (s.observable.column(), s.observable.sd_column());
            for (i, &x) in s.value.iter().enumerate() {
                let field = format!("{source}: {name} (row {})", i + 1);
                if x.is_infinite() {
                    return Err(InvalidParam::new(field, x, "a finite number, or nan where not measured").into());
                }
                if x.is_finite() && s.observable == Observable::ETangential && angle[i] == 0.0 {
                    return Err(
                        InvalidParam::new(field, x, "nan at angle 0 (e_t is undefined at normal incidence)").into()
                    );
                }
                if x.is_finite() && s.observable == Observable::ReboundAngle && x.abs() >= 90.0 {
                    return Err(InvalidParam::new(field, x, "in (-90, 90) degrees from the normal").into());
                }
                if let (Some(sd), true) = (&s.sd, x.is_finite()) {
                    if !(sd[i].is_finite() && sd[i] > 0.0) {
                        return Err(InvalidParam::new(
                            format!("{source}: {sd_name} (row {})", i + 1),
                            sd[i],
                            "finite and > 0 where the value is measured",
                        )
                        .into());
                    }
                }
            }
            if s.measured().next().is_none() {
                return Err(Error::Input(format!("{source}: column '{name}' has no measured value (all nan)")));
            }
        }
        if series.len() > 1 && series.iter().any(|s| s.sd.is_none()) {
            let names: Vec<&str> = series.iter().map(|s| s.observable.sd_column()).collect();
            return Err(Error::Input(format!(
                "{source}: several observables need their standard deviations ({}) to be weighed against each \
                 other: allowed one observable without sd, or every observable with its sd",
                names.join(", ")
            )));
        }
        Ok(Self { angle, speed, speed_from: speed_from.to_string(), series, source: source.to_string() })
    }

    /// Number of measured values (all observables).
    pub fn n_obs(&self) -> usize {
        self.series.iter().map(|s| s.measured().count()).sum()
    }

    /// Whether the file gave standard deviations (with several observables it must).
    pub fn has_sd(&self) -> bool {
        self.series.iter().all(|s| s.sd.is_some())
    }

    /// The distinct speeds \[m/s\], in order of first appearance.
    pub fn speeds(&self) -> Vec<f64> {
        let mut v: Vec<f64> = Vec::new();
        for &s in &self.speed {
            if !v.contains(&s) {
                v.push(s);
            }
        }
        v
    }

    /// Render as a data file with a `# speed = V` line when all rows share one speed
    /// (else a `speed` column), after the given comment lines (without `# `).
    pub fn to_csv(&self, comments: &[String]) -> String {
        let mut s: String = comments.iter().map(|c| format!("# {c}\n")).collect();
        let one = self.speeds().len() == 1;
        let mut head = vec!["angle".to_string()];
        if one {
            s.push_str(&format!("# speed = {}\n", self.speed[0]));
        } else {
            head.push("speed".into());
        }
        for x in &self.series {
            head.push(x.observable.column().into());
            if x.sd.is_some() {
                head.push(x.observable.sd_column().into());
            }
        }
        s.push_str(&head.join(","));
        s.push('\n');
        for i in 0..self.angle.len() {
            let mut row = vec![format!("{}", self.angle[i])];
            if !one {
                row.push(format!("{}", self.speed[i]));
            }
            for x in &self.series {
                row.push(format!("{:.6e}", x.value[i]));
                if let Some(sd) = &x.sd {
                    row.push(format!("{:.6e}", sd[i]));
                }
            }
            s.push_str(&row.join(","));
            s.push('\n');
        }
        s
    }
}

/// Find a `# speed = VALUE` comment line (m/s); comments beginning with the word
/// `speed` but no `=` are ordinary comments.
fn parse_speed_line(text: &str, source: &str) -> Result<Option<f64>> {
    let mut found = None;
    for line in text.lines() {
        let Some(c) = line.trim_start().strip_prefix('#') else {
            continue;
        };
        let Some(rest) = c.trim_start().strip_prefix("speed") else {
            continue;
        };
        // Only `# speed = ...` is the speed line; other comments may begin with the word.
        let Some(value) = rest.trim_start().strip_prefix('=') else {
            continue;
        };
        let bad = || Error::Input(format!("{source}: cannot read '{}': allowed '# speed = VALUE' (m/s)", line.trim()));
        let v: f64 = value.trim().parse().map_err(|_| bad())?;
        if found.is_some() {
            return Err(Error::Input(format!("{source}: more than one '# speed' line")));
        }
        found = Some(v);
    }
    Ok(found)
}
