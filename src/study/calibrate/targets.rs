//! The measured targets of a calibration: a CSV file with the columns
//! `observable,value,sd` and an optional `variant` (the name of a `[[variant]]` of the
//! study; empty or absent: the scene as written, variant `base`). `#` lines are comments.

use super::observables::{index, OBSERVABLES};
use crate::error::{Error, Result};
use std::path::Path;

/// One measured bulk number.
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    /// Index into [`OBSERVABLES`].
    pub observable: usize,
    /// Index of the scene variant (0: `base`, the scene as written).
    pub variant: usize,
    /// The measured value (the observable's units: dimensionless for every observable).
    pub value: f64,
    /// Its standard deviation (measurement uncertainty), same units, > 0.
    pub sd: f64,
}

impl Target {
    /// The observable's name.
    pub fn name(&self) -> &'static str {
        OBSERVABLES[self.observable]
    }
}

/// Read the targets of `text` (the file `path`, named in errors), `variants` the
/// variant names (`variants[0]` = `base`). Errors, one line each naming file, line,
/// field, value and what is allowed: a missing column, an observable the scene does not
/// produce, an unknown variant, a value not finite, `sd <= 0`, the same observable and
/// variant twice, no target at all.
pub fn parse(path: &Path, text: &str, variants: &[String]) -> Result<Vec<Target>> {
    let at = |line: usize, m: String| Error::Input(format!("{}:{line}: {m}", path.display()));
    let mut rows = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let (hl, header) = rows.next().ok_or_else(|| Error::Input(format!("{}: no header line", path.display())))?;
    let cols: Vec<&str> = header.split(',').map(str::trim).collect();
    let col = |name: &str| cols.iter().position(|c| *c == name);
    let need = |name: &str| {
        col(name).ok_or_else(|| {
            at(hl + 1, format!("missing column '{name}': allowed columns observable,value,sd[,variant]"))
        })
    };
    let (co, cv, cs) = (need("observable")?, need("value")?, need("sd")?);
    let cvar = col("variant");
    if let Some(c) = cols.iter().find(|c| !["observable", "value", "sd", "variant"].contains(c)) {
        return Err(at(hl + 1, format!("unknown column '{c}': allowed observable,value,sd[,variant]")));
    }
    let mut out: Vec<Target> = vec![];
    for (l, line) in rows {
        let n = l + 1;
        let f: Vec<&str> = line.split(',').map(str::trim).collect();
        if f.len() != cols.len() {
            return Err(at(n, format!("{} fields, the header has {}", f.len(), cols.len())));
        }
        let name = f[co];
        let observable = index(name).ok_or_else(|| {
            at(n, format!("invalid observable = \"{name}\": the scene produces {}", OBSERVABLES.join(", ")))
        })?;
        let vname = cvar.map(|c| f[c]).filter(|s| !s.is_empty()).unwrap_or("base");
        let variant = variants.iter().position(|v| v == vname).ok_or_else(|| {
            at(
                n,
                format!(
                    "invalid variant = \"{vname}\": allowed {} (the study's [[variant]] names)",
                    variants.join(", ")
                ),
            )
        })?;
        let num = |field: &str, s: &str| -> Result<f64> {
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| at(n, format!("invalid {field} = \"{s}\": allowed a finite number")))
        };
        let value = num("value", f[cv])?;
        let sd = num("sd", f[cs])?;
        if sd <= 0.0 {
            return Err(at(n, format!("invalid sd = {sd}: allowed > 0 (the measurement's standard deviation)")));
        }
        if out.iter().any(|t| t.observable == observable && t.variant == variant) {
            return Err(at(n, format!("invalid observable = \"{name}\": given twice for variant {vname}")));
        }
        out.push(Target { observable, variant, value, sd });
    }
    if out.is_empty() {
        return Err(Error::Input(format!(
            "{}: no target rows: allowed at least one observable,value,sd",
            path.display()
        )));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(text: &str) -> String {
        parse(Path::new("t.csv"), text, &["base".into(), "fast".into()]).unwrap_err().to_string()
    }

    #[test]
    fn targets_are_read_with_their_variant() {
        let t = parse(
            Path::new("t.csv"),
            "# lab\nobservable,value,sd,variant\npacking_fraction,0.45,0.01,\ncoordination_number,4.1,0.2,fast\n",
            &["base".into(), "fast".into()],
        )
        .unwrap();
        assert_eq!(t.len(), 2);
        assert_eq!((t[0].variant, t[1].variant, t[1].observable), (0, 1, 2));
    }

    #[test]
    fn bad_targets_are_refused_naming_field_value_and_range() {
        let e = err("observable,value,sd\nporosity,0.5,0.01\n");
        assert!(e.contains("t.csv:2") && e.contains("\"porosity\"") && e.contains("packing_fraction_voronoi"), "{e}");
        let e = err("observable,value,sd\npacking_fraction,0.5,0\n");
        assert!(e.contains("invalid sd = 0") && e.contains("> 0"), "{e}");
        let e = err("observable,value,sd\npacking_fraction,0.5,-0.1\n");
        assert!(e.contains("invalid sd = -0.1"), "{e}");
        let e = err("observable,value,sd,variant\npacking_fraction,0.5,0.01,slow\n");
        assert!(e.contains("\"slow\"") && e.contains("base, fast"), "{e}");
        let e = err("observable,value\npacking_fraction,0.5\n");
        assert!(e.contains("missing column 'sd'"), "{e}");
        let e = err("observable,value,sd\npacking_fraction,nan,0.01\n");
        assert!(e.contains("invalid value"), "{e}");
        let e = err("observable,value,sd\npacking_fraction,0.5,0.01\npacking_fraction,0.5,0.01\n");
        assert!(e.contains("twice"), "{e}");
        assert!(err("observable,value,sd\n").contains("no target rows"));
    }
}
