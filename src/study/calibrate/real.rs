//! Real or reduced: what a calibrated value is when the scene has a `[reduction]`.
//!
//! Every point of a calibration is the scene file with `--set` overrides, so a free
//! parameter replaces the key of the file as written. The packing kind reads the
//! sections as the real set and only then applies `[reduction]`
//! ([`crate::study::shared::PackingStudy::reduced_config`]: `real_config` from the
//! sections, then [`crate::contact::reduction::Reduction::apply`]); so the calibrated
//! value, and every number `calibration.json` gives for it, is the real one, and the
//! packing runs at its reduced value.

use super::spec::Spec;
use crate::error::Result;
use crate::study::overrides::Override;
use crate::study::shared::PackingStudy;

/// The name of the reduced-set entry ([`crate::contact::reduction::Change`]) whose
/// factor a scene key takes under `[reduction]`, if it is one (a floor's own surface
/// energy and resistances scale as the particles').
fn change_of(key: &str) -> Option<&'static str> {
    Some(match key {
        "particle.youngs" => "youngs",
        "partner.youngs" => "wall_youngs",
        "contact.surface_energy" | "partner.surface_energy" => "surface_energy",
        "contact.resistance.mu" | "partner.resistance.mu" => "friction",
        "contact.resistance.theta_crit" | "partner.resistance.theta_crit" => "rolling_angle",
        "contact.resistance.rolling_stiffness_factor" | "partner.resistance.rolling_stiffness_factor" => {
            "rolling_stiffness_factor"
        }
        _ => return None,
    })
}

/// The statement for each parameter at physical values `x`, in the variants the targets
/// use: `as written` where the scene has no `[reduction]`, else `real` and what the
/// reduction runs the packing at (the factor reduced / real of the law at its lambda).
/// Where the variants differ (a variant that sets `reduction.*`) each is named.
pub fn statements(spec: &Spec, x: &[f64]) -> Result<Vec<String>> {
    let vs = spec.used_variants();
    let mut per: Vec<Vec<String>> = vec![];
    for &v in &vs {
        let mut o = spec.variants[v].1.clone();
        o.extend(
            spec.parameters.iter().zip(x).map(|(p, v)| Override { key: p.name.clone(), value: toml::Value::Float(*v) }),
        );
        let s: PackingStudy = spec.scene.clone().with_overrides(&o)?.parse()?;
        let (_, reduced) = s.reduced_config()?;
        per.push(
            spec.parameters
                .iter()
                .map(|p| match &reduced {
                    None => "as written".to_string(),
                    Some(r) => {
                        let law = format!("[reduction] law = \"{}\", lambda = {}", r.law.name(), r.lambda);
                        let factor = change_of(&p.name)
                            .and_then(|n| r.changes.iter().find(|c| c.name == n))
                            .filter(|c| c.real != 0.0)
                            .map(|c| c.reduced / c.real);
                        match factor {
                            Some(f) if (f - 1.0).abs() > 1e-12 => format!(
                                "real: the value calibrated and reported is the real one; {law} runs the packing at {f:.4e} x it"
                            ),
                            _ => format!("real: {law} leaves it as written"),
                        }
                    }
                })
                .collect(),
        );
    }
    Ok((0..spec.parameters.len())
        .map(|j| {
            if per.iter().all(|s| s[j] == per[0][j]) {
                per[0][j].clone()
            } else {
                vs.iter()
                    .zip(&per)
                    .map(|(v, s)| format!("variant {}: {}", spec.variants[*v].0, s[j]))
                    .collect::<Vec<_>>()
                    .join("; ")
            }
        })
        .collect())
}
