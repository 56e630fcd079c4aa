//! Old spellings of study-file keys (before the sections were shared by every kind):
//! a file that uses one fails with an error naming the new spelling, before anything
//! else is read, so that an old file is never half-read.

use crate::error::{Error, InvalidParam, Result};

/// `(old key, new spelling)`. A key with a trailing `.*` matches the section itself.
const RENAMED: &[(&str, &str)] = &[
    ("contact.restitution", "contact.damping = { restitution = E }"),
    ("contact.friction", "contact.resistance.mu"),
    ("contact.rolling", "contact.resistance.theta_crit"),
    ("reduce.friction", "contact.resistance.mu"),
    ("reduce.rolling_angle", "contact.resistance.theta_crit"),
    ("particle.real_youngs", "particle.youngs (the real modulus) with [reduction] lambda = E_chosen / E_real"),
    ("particle.reduction", "[reduction] lambda = ..."),
    ("wall", "[partner] with kind = \"wall\" (youngs, poisson) or kind = \"rigid_wall\""),
];

/// Sections that used to be nested under `[scene]` (uncertainty) or `[packing]`
/// (reduction) and are now top-level.
const NESTED: &[&str] = &["particle", "partner", "contact", "wall", "integrator", "deposition", "run", "structure"];

/// Refuse a study file that uses an old spelling; the error names the file, the old
/// key and the new one.
///
/// ```
/// let t: toml::Table = toml::from_str("[contact]\nrestitution = 0.9").unwrap();
/// let e = jkrdem::study::legacy::check(&t, "s.toml").unwrap_err().to_string();
/// assert!(e.contains("contact.damping = { restitution = E }"), "{e}");
/// ```
pub fn check(table: &toml::Table, source: &str) -> Result<()> {
    let old = |key: &str, new: &str| {
        Err(Error::Input(format!("{source}: `{key}` is an old spelling; write {new} instead (docs/study-files.md)")))
    };
    for (key, new) in RENAMED {
        if lookup(table, key).is_some() {
            return old(key, new);
        }
    }
    if let Some(v) = lookup(table, "contact.damping") {
        if v.is_float() || v.is_integer() {
            return old("contact.damping = <number>", "contact.damping = { alpha = A }");
        }
    }
    if let Some(toml::Value::Table(t)) = lookup(table, "contact.damping") {
        let keys: Vec<&str> = t.keys().map(String::as_str).collect();
        if keys.len() != 1 || !matches!(keys[0], "alpha" | "restitution") {
            let value = format!("{{ {} }}", t.iter().map(|(k, v)| format!("{k} = {v}")).collect::<Vec<_>>().join(", "));
            let allowed = "exactly one of { alpha = A } (A >= 0) or { restitution = E } (E in (0, 1])";
            return Err(InvalidParam::as_written("contact.damping", value, allowed).in_file(source).into());
        }
    }
    for outer in ["scene", "packing"] {
        for inner in NESTED {
            if lookup(table, &format!("{outer}.{inner}")).is_some() {
                let new =
                    if *inner == "wall" { "[partner] with kind = \"wall\"".to_string() } else { format!("[{inner}]") };
                return old(&format!("[{outer}.{inner}]"), &format!("{new} at the top level of the file"));
            }
        }
    }
    Ok(())
}

/// The value at a dotted path, if present.
fn lookup<'a>(table: &'a toml::Table, path: &str) -> Option<&'a toml::Value> {
    let mut parts = path.split('.');
    let mut v = table.get(parts.next()?)?;
    for p in parts {
        v = v.as_table()?.get(p)?;
    }
    Some(v)
}
