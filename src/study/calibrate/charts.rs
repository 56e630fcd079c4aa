//! The calibration's charts (docs/calibration.md, "Outputs"), drawn with
//! [`crate::report::chart`]:
//!
//! - `posterior_P1_P2.svg` for each pair of parameters (`i < j`): thinned posterior
//!   samples, the prior box (the bounds), the packings run and the posterior mean; with
//!   one parameter `posterior_P.svg`, a histogram of the posterior as a density in the
//!   prior's unit coordinate against the prior's flat density 1;
//! - `emulator_OBS[_VARIANT]_P.svg` for each target and each parameter: the emulator
//!   mean along the parameter over its bounds (the others at the posterior mean), its
//!   +-2 sd bands, the seed means of the packings run, the target's +-2 sd band and the
//!   posterior mean.
//!
//! A `scale = "log"` parameter has a log axis. The axis ranges, ticks, bands and
//! legends are the chart module's (bands narrower than a pixel leave the legend).

use super::parameter::{Parameter, Scale};
use super::planned::CalRun;
use super::posterior::{Emulated, Samples};
use crate::error::Result;
use crate::io::{OutputDir, Provenance};
use crate::report::chart::{Chart, Marker, Series, Style};
use crate::report::ticks::log_sig;
use std::path::PathBuf;

/// Posterior samples drawn in each pair chart (thinned evenly from the chain).
pub const PAIR_POINTS: usize = 800;
/// Points along each emulator slice.
pub const SLICE_POINTS: usize = 61;
/// Bins of the one-parameter posterior histogram (equal in the unit coordinate, over
/// the samples' range).
pub const BINS: usize = 20;

/// What the charts are drawn from.
pub struct Inputs<'a> {
    /// The free parameters (bounds, scale).
    pub parameters: &'a [Parameter],
    /// Variant names, indexed by [`super::targets::Target::variant`] (`[0]` = `base`).
    pub variants: &'a [String],
    /// One model per target.
    pub models: &'a [Emulated],
    /// The posterior samples (unit coordinates).
    pub samples: &'a Samples,
    /// The points run, unit coordinates.
    pub points: &'a [Vec<f64>],
    /// `means[t][i]`: target `t`'s observable, mean of the seeds of point `i` (NaN where
    /// no bed settled).
    pub means: &'a [Vec<f64>],
    /// The parameters whose prior is a fit's posterior (`prior = "fit.json"`), not the
    /// box's uniform one: their prior is named so and not drawn.
    pub fit_prior: &'a [String],
}

/// The unit of a scene key, by its last segment (`[-]` for the dimensionless ones,
/// `[scene units]` for a key not listed).
///
/// ```
/// use jkrdem::study::calibrate::charts::unit_of;
/// assert_eq!(unit_of("contact.surface_energy"), "J/m^2");
/// assert_eq!(unit_of("contact.resistance.mu"), "-");
/// ```
pub fn unit_of(key: &str) -> &'static str {
    match key.rsplit('.').next().unwrap_or(key) {
        "surface_energy" | "real_surface_energy" => "J/m^2",
        "youngs" => "Pa",
        "theta_crit" => "rad",
        "velocity" => "m/s",
        "gravity" => "m/s^2",
        "radius" => "m",
        "density" => "kg/m^3",
        "max_time" => "s",
        "rolling_stiffness" => "N/m",
        "limit_pull_off_force" => "N",
        "box_width" | "insert_gap" | "bottom_margin" | "top_margin" | "freeze_depth" => "diameters",
        "mu" | "poisson" | "restitution" | "alpha" | "damping" | "rolling_damping" | "rolling_friction"
        | "stream_fraction" | "cloud_fraction" | "size_spread" | "lambda" => "-",
        _ => "scene units",
    }
}

/// The unit of an observable of [`super::observables::OBSERVABLES`].
fn observable_unit(name: &str) -> &'static str {
    if name.starts_with("coordination_number") {
        "contacts per particle"
    } else {
        "-"
    }
}

/// A file-name part from a dotted key: letters, digits, `.`, `-`, `_` kept, others `_`.
fn file_part(s: &str) -> String {
    s.chars().map(|c| if c.is_ascii_alphanumeric() || "._-".contains(c) { c } else { '_' }).collect()
}

/// `x` in three significant digits.
fn num(x: f64) -> String {
    log_sig(x, 3)
}

/// The seed means of each target at each point run (NaN where no bed of that point and
/// variant settled): `runs[i]` holds point `i`'s depositions, variant slot by variant
/// slot (`used` the variant indices in slot order), `seeds` each.
pub fn seed_means(models: &[Emulated], used: &[usize], seeds: usize, runs: &[Vec<CalRun>]) -> Vec<Vec<f64>> {
    models
        .iter()
        .map(|m| {
            let slot = used.iter().position(|v| *v == m.target.variant).unwrap_or(0);
            runs.iter()
                .map(|r| {
                    let vals: Vec<f64> = r
                        .iter()
                        .skip(slot * seeds)
                        .take(seeds)
                        .filter_map(|c| c.values.get(m.target.observable).copied())
                        .filter(|v| v.is_finite())
                        .collect();
                    if vals.is_empty() {
                        f64::NAN
                    } else {
                        vals.iter().sum::<f64>() / vals.len() as f64
                    }
                })
                .collect()
        })
        .collect()
}

/// Write the charts into `out` (names in the module documentation), each with `prov` as
/// its leading comment; returns their paths. The posterior mean is the mean of the
/// physical values over the samples (as `calibration.json` gives it).
pub fn write(out: &OutputDir, prov: Option<&Provenance>, inp: &Inputs) -> Result<Vec<PathBuf>> {
    let ps = inp.parameters;
    let n = inp.samples.u.len().max(1) as f64;
    let mean: Vec<f64> =
        ps.iter().enumerate().map(|(j, p)| inp.samples.u.iter().map(|u| p.physical(u[j])).sum::<f64>() / n).collect();
    let mut files = vec![];
    if ps.len() == 1 {
        let name = format!("posterior_{}.svg", file_part(&ps[0].name));
        files.push(out.write(&name, histogram(inp, mean[0]).to_svg(prov)?.as_bytes())?);
    }
    for i in 0..ps.len() {
        for j in i + 1..ps.len() {
            let name = format!("posterior_{}_{}.svg", file_part(&ps[i].name), file_part(&ps[j].name));
            files.push(out.write(&name, pair(inp, i, j, &mean).to_svg(prov)?.as_bytes())?);
        }
    }
    for (t, m) in inp.models.iter().enumerate() {
        let variant = inp.variants.get(m.target.variant).map_or("base", String::as_str);
        let tag = if variant == "base" { String::new() } else { format!("_{}", file_part(variant)) };
        for (j, p) in ps.iter().enumerate() {
            let name = format!("emulator_{}{tag}_{}.svg", m.target.name(), file_part(&p.name));
            files.push(out.write(&name, slice(inp, t, j, &mean, variant).to_svg(prov)?.as_bytes())?);
        }
    }
    Ok(files)
}

/// [`write()`] for a finished calibration: its parameters, variants, emulators,
/// posterior, the points run and their seed means ([`seed_means`]), with the plan's
/// provenance.
pub fn write_results(out: &OutputDir, c: &super::results::Calibrated) -> Result<Vec<PathBuf>> {
    let spec = &c.plan.spec;
    let variants: Vec<String> = spec.variants.iter().map(|v| v.0.clone()).collect();
    let means = seed_means(&c.models, &spec.used_variants(), spec.seeds, &c.runs);
    let fit_prior: Vec<String> =
        spec.prior.iter().flat_map(|p| p.record.parameters.iter().map(|m| m.name.clone())).collect();
    let inp = Inputs {
        parameters: &spec.parameters,
        variants: &variants,
        models: &c.models,
        samples: &c.post,
        points: &c.points,
        means: &means,
        fit_prior: &fit_prior,
    };
    write(out, Some(&c.plan.prov), &inp)
}

/// The axis label of a parameter.
fn label(p: &Parameter) -> String {
    let scale = if p.scale == Scale::Log { ", log prior" } else { "" };
    format!("{} [{}]{scale}", p.name, unit_of(&p.name))
}

/// The prior's name for a legend.
fn prior_name(inp: &Inputs, p: &Parameter) -> &'static str {
    if inp.fit_prior.contains(&p.name) {
        "fit posterior"
    } else if p.scale == Scale::Log {
        "log-uniform"
    } else {
        "uniform"
    }
}

/// The pair chart of parameters `i` (x) and `j` (y).
fn pair(inp: &Inputs, i: usize, j: usize, mean: &[f64]) -> Chart {
    let (a, b) = (&inp.parameters[i], &inp.parameters[j]);
    let thin = inp.samples.thinned(PAIR_POINTS);
    let corners = vec![(a.low, b.low), (a.high, b.low), (a.high, b.high), (a.low, b.high), (a.low, b.low)];
    let series = vec![
        Series::new(
            format!("prior box: the bounds ({} x {} prior)", prior_name(inp, a), prior_name(inp, b)),
            corners,
            Style::Line,
        ),
        Series::new(
            format!("posterior samples ({} of {})", thin.len(), inp.samples.u.len()),
            thin.iter().map(|(u, _)| (a.physical(u[i]), b.physical(u[j]))).collect(),
            Style::Points,
        )
        .with_marker(Marker::Circle),
        Series::new(
            format!("packings run ({} points)", inp.points.len()),
            inp.points.iter().map(|u| (a.physical(u[i]), b.physical(u[j]))).collect(),
            Style::Points,
        )
        .with_marker(Marker::Cross),
        Series::new(
            format!("posterior mean ({} = {}, {} = {})", a.name, num(mean[i]), b.name, num(mean[j])),
            vec![(mean[i], mean[j])],
            Style::Points,
        )
        .with_marker(Marker::Triangle),
    ];
    Chart {
        title: format!("Posterior of {} and {}", a.name, b.name),
        x_label: label(a),
        y_label: label(b),
        log_x: a.scale == Scale::Log,
        log_y: b.scale == Scale::Log,
        series,
    }
}

/// The histogram of a one-parameter posterior as a density in the unit coordinate `u`
/// (the prior's: its density is 1 over the bounds), [`BINS`] bins equal in `u` over the
/// samples' range (so that a narrow posterior is resolved).
fn histogram(inp: &Inputs, mean: f64) -> Chart {
    let p = &inp.parameters[0];
    let us: Vec<f64> = inp.samples.u.iter().map(|u| u[0]).filter(|v| (0.0..=1.0).contains(v)).collect();
    let (mut lo, mut hi) = us.iter().fold((1.0f64, 0.0f64), |(a, b), v| (a.min(*v), b.max(*v)));
    if hi - lo < 1e-6 {
        (lo, hi) = ((lo - 0.01).max(0.0), (hi + 0.01).min(1.0));
    }
    let w = (hi - lo) / BINS as f64;
    let mut counts = [0usize; BINS];
    for v in &us {
        counts[(((v - lo) / w) as usize).min(BINS - 1)] += 1;
    }
    let total = us.len().max(1) as f64;
    let edge = |k: usize| p.physical(lo + k as f64 * w);
    let steps: Vec<(f64, f64, f64)> = (0..BINS)
        .flat_map(|k| {
            let f = counts[k] as f64 / (total * w);
            [(edge(k), 0.0, f), (edge(k + 1), 0.0, f)]
        })
        .collect();
    let mut series = vec![Series::band(format!("posterior ({} samples, {BINS} bins)", us.len()), steps)];
    if inp.fit_prior.contains(&p.name) {
        // A fit's posterior as the prior: named, not drawn as the flat density.
        series[0].label.push_str(", prior: a fit's posterior (not drawn)");
    } else {
        series.push(Series::new(
            format!("prior: {} in the bounds, density 1", prior_name(inp, p)),
            vec![(p.low, 1.0), (p.high, 1.0)],
            Style::Dashed,
        ));
    }
    series.extend([
        Series::new(
            format!("packings run ({} points)", inp.points.len()),
            inp.points.iter().map(|u| (p.physical(u[0]), 0.0)).collect(),
            Style::Points,
        )
        .with_marker(Marker::Cross),
        Series::vline(format!("posterior mean {} = {}", p.name, num(mean)), mean),
    ]);
    let u = if p.scale == Scale::Log { "u = ln(x / low) / ln(high / low)" } else { "u = (x - low) / (high - low)" };
    Chart {
        title: format!("Posterior of {}", p.name),
        x_label: label(p),
        y_label: format!("posterior density in {u} [-]"),
        log_x: p.scale == Scale::Log,
        log_y: false,
        series,
    }
}

/// Target `t`'s emulator along parameter `j`, the others at the posterior mean.
fn slice(inp: &Inputs, t: usize, j: usize, mean: &[f64], variant: &str) -> Chart {
    let ps = inp.parameters;
    let (p, m) = (&ps[j], &inp.models[t]);
    let at: Vec<f64> = ps.iter().zip(mean).map(|(q, x)| q.unit(*x).clamp(0.0, 1.0)).collect();
    let (mut line, mut one, mut mean_band) = (vec![], vec![], vec![]);
    for k in 0..SLICE_POINTS {
        let mut u = at.clone();
        u[j] = k as f64 / (SLICE_POINTS - 1) as f64;
        let x = p.physical(u[j]);
        let (y, v) = m.predict(&u);
        let (se, s1) = (v.max(0.0).sqrt(), (v.max(0.0) + m.seed_var).sqrt());
        line.push((x, y));
        one.push((x, y - 2.0 * s1, y + 2.0 * s1));
        mean_band.push((x, y - 2.0 * se, y + 2.0 * se));
    }
    let tg = &m.target;
    let others: Vec<String> = ps
        .iter()
        .zip(mean)
        .enumerate()
        .filter(|(k, _)| *k != j)
        .map(|(_, (q, x))| format!("{} = {}", q.name, num(*x)))
        .collect();
    let at_text = if others.is_empty() { String::new() } else { format!(" ({})", others.join(", ")) };
    let runs: Vec<(f64, f64)> = inp
        .points
        .iter()
        .zip(inp.means.get(t).map_or(&[][..], Vec::as_slice))
        .map(|(u, y)| (p.physical(u[j]), *y))
        .collect();
    let mut series = vec![Series::band(
        format!("target {} +- 2 sd ({} +- {})", tg.name(), num(tg.value), num(2.0 * tg.sd)),
        vec![
            (p.low, tg.value - 2.0 * tg.sd, tg.value + 2.0 * tg.sd),
            (p.high, tg.value - 2.0 * tg.sd, tg.value + 2.0 * tg.sd),
        ],
    )];
    // The seed sd widens the band nowhere by more than 5 % of its widest: one band, said so.
    let widest = one.iter().map(|a| a.2 - a.1).fold(0.0, f64::max);
    let merged = one.iter().zip(&mean_band).all(|(a, b)| (a.2 - a.1) - (b.2 - b.1) <= 0.05 * widest);
    if merged {
        series.push(Series::band(
            format!(
                "emulator +- 2 sd (emulator and seed-to-seed sd; the seed sd, {}, adds under 5 %)",
                num(m.seed_var.sqrt())
            ),
            one,
        ));
    } else {
        series.push(Series::band("emulator +- 2 sd of one packing (emulator and seed-to-seed sd)", one));
        series.push(Series::band("emulator +- 2 sd of the seed mean (emulator sd only)", mean_band));
    }
    series.push(Series::new(format!("emulator mean, others at the posterior mean{at_text}"), line, Style::Line));
    let label_runs = if ps.len() > 1 {
        "packings run: seed means (the other parameters at their own values)"
    } else {
        "packings run: seed means"
    };
    series.push(Series::new(label_runs, runs, Style::Points).with_marker(Marker::Circle));
    series.push(Series::vline(format!("posterior mean {} = {}", p.name, num(mean[j])), mean[j]));
    Chart {
        title: format!("{} (variant {variant}) along {}", tg.name(), p.name),
        x_label: label(p),
        y_label: format!("{} [{}]", tg.name(), observable_unit(tg.name())),
        log_x: p.scale == Scale::Log,
        log_y: false,
        series,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::calibrate::targets::Target;

    /// A synthetic calibration: a packing fraction falling (and wiggling, so that the
    /// emulator is unsure between the points) with the first unit coordinate and rising
    /// gently with the second.
    fn phi(u: &[f64]) -> f64 {
        0.5 - 0.15 * u[0] + 0.03 * (9.0 * u[0]).sin() + 0.02 * u.get(1).copied().unwrap_or(0.0)
    }

    /// Parameters, models, samples, points run and their seed means.
    type Synthetic = (Vec<Parameter>, Vec<Emulated>, Samples, Vec<Vec<f64>>, Vec<Vec<f64>>);

    fn setup(d: usize) -> Synthetic {
        let mut ps =
            vec![Parameter { name: "contact.surface_energy".into(), low: 3e-4, high: 3e-2, scale: Scale::Log }];
        if d == 2 {
            ps.push(Parameter { name: "contact.resistance.mu".into(), low: 0.1, high: 0.6, scale: Scale::Linear });
        }
        let points: Vec<Vec<f64>> =
            (0..7).map(|k| (0..d).map(|j| ((k * (j + 3)) % 7) as f64 / 6.0).collect()).collect();
        let y: Vec<f64> = points.iter().map(|u| phi(u)).collect();
        let target = Target { observable: 0, variant: 0, value: 0.44, sd: 0.01 };
        let m = Emulated::fit(target, &points, &y, &[0.0; 7], 1).unwrap();
        // Samples around u0 = 0.4, spread in the other coordinate.
        let u: Vec<Vec<f64>> = (0..2000)
            .map(|k| (0..d).map(|j| 0.4 + 0.1 * (((k * (7 + j)) % 101) as f64 / 100.0 - 0.5)).collect())
            .collect();
        let samples = Samples { log_post: vec![0.0; u.len()], u, acceptance: 0.3 };
        (ps, vec![m], samples, points, vec![y])
    }

    fn dir(tag: &str) -> OutputDir {
        let d = std::env::temp_dir().join(format!("jkrdem-calcharts-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        OutputDir::create(d).unwrap()
    }

    /// The file's text elements joined by spaces (legend labels wrap over lines).
    fn read_svg(p: &std::path::Path) -> String {
        let s = std::fs::read_to_string(p).unwrap();
        assert!(s.contains("<svg") && s.trim_end().ends_with("</svg>"), "{}", p.display());
        crate::report::chart::svg_texts(&s).join(" ")
    }

    #[test]
    fn two_parameters_give_a_pair_chart_and_a_slice_per_parameter() {
        let (ps, mut models, samples, points, means) = setup(2);
        // A seed sd well above the emulator's: two bands.
        models[0].seed_var = 1e-4;
        let variants = vec!["base".to_string()];
        let inp = Inputs {
            parameters: &ps,
            variants: &variants,
            models: &models,
            samples: &samples,
            points: &points,
            means: &means,
            fit_prior: &[],
        };
        let out = dir("two");
        let files = write(&out, None, &inp).unwrap();
        let names: Vec<String> = files.iter().map(|f| f.file_name().unwrap().to_string_lossy().into_owned()).collect();
        assert_eq!(
            names,
            [
                "posterior_contact.surface_energy_contact.resistance.mu.svg",
                "emulator_packing_fraction_contact.surface_energy.svg",
                "emulator_packing_fraction_contact.resistance.mu.svg"
            ]
        );
        let pair = read_svg(&files[0]);
        for l in [
            "prior box: the bounds (log-uniform x uniform prior)",
            "posterior samples (1000 of 2000)",
            "packings run (7 points)",
            "posterior mean (contact.surface_energy = ",
        ] {
            assert!(pair.contains(l), "{l}: {pair}");
        }
        assert!(
            pair.contains("contact.surface_energy [J/m^2], log prior") && pair.contains("contact.resistance.mu [-]")
        );
        let slice = read_svg(&files[1]);
        for l in [
            "target packing_fraction +- 2 sd (0.44 +- 0.02)",
            "emulator +- 2 sd of one packing (emulator and seed-to-seed sd)",
            "emulator +- 2 sd of the seed mean (emulator sd only)",
            "emulator mean, others at the posterior mean (contact.resistance.mu = ",
            "packings run: seed means (the other parameters at their own values)",
            "posterior mean contact.surface_energy = ",
        ] {
            assert!(slice.contains(l), "{l}: {slice}");
        }
        assert!(!slice.contains("NaN"));
        let _ = std::fs::remove_dir_all(out.path());
    }

    #[test]
    fn one_parameter_gives_a_histogram_against_the_flat_prior() {
        let (ps, mut models, samples, points, means) = setup(1);
        // No seed noise: one band, said so.
        models[0].seed_var = 0.0;
        let variants = vec!["base".to_string()];
        let inp = Inputs {
            parameters: &ps,
            variants: &variants,
            models: &models,
            samples: &samples,
            points: &points,
            means: &means,
            fit_prior: &[],
        };
        let out = dir("one");
        let files = write(&out, None, &inp).unwrap();
        assert_eq!(files.len(), 2);
        let h = read_svg(&out.file("posterior_contact.surface_energy.svg"));
        for l in [
            "posterior (2000 samples, 20 bins)",
            "prior: log-uniform in the bounds, density 1",
            "packings run (7 points)",
        ] {
            assert!(h.contains(l), "{l}: {h}");
        }
        let s = read_svg(&out.file("emulator_packing_fraction_contact.surface_energy.svg"));
        assert!(s.contains("packings run: seed means") && !s.contains("their own values"));
        assert!(s.contains("the seed sd, 0, adds under 5 %") && !s.contains("of the seed mean"), "{s}");
        // The histogram is a density in the unit coordinate: it integrates to 1.
        let band = &histogram(&inp, 0.0).series[0];
        let area: f64 = band
            .points
            .chunks(2)
            .zip(band.upper.chunks(2))
            .map(|(x, f)| (ps[0].unit(x[1].0) - ps[0].unit(x[0].0)) * f[0])
            .sum();
        assert!((area - 1.0).abs() < 1e-9, "{area}");
        // A fit's posterior as the prior: named, and no flat density drawn.
        let fit = vec!["contact.surface_energy".to_string()];
        let c = histogram(&Inputs { fit_prior: &fit, ..inp }, 0.0);
        assert!(
            c.series[0].label.contains("prior: a fit's posterior")
                && c.series.iter().all(|s| !s.label.contains("density 1"))
        );
        let _ = std::fs::remove_dir_all(out.path());
    }

    #[test]
    fn seed_means_average_the_settled_beds_of_the_targets_variant() {
        let (_, models, ..) = setup(1);
        let bed = |phi: f64| CalRun { values: vec![phi; 6], failure: String::new() };
        let failed = CalRun { values: vec![f64::NAN; 6], failure: "did not settle".into() };
        // Two variants in slot order [0, 1], two seeds each.
        let runs = vec![vec![bed(0.4), bed(0.5), bed(0.1), bed(0.1)], vec![failed.clone(), failed, bed(0.2), bed(0.2)]];
        let m = seed_means(&models, &[0, 1], 2, &runs);
        assert!((m[0][0] - 0.45).abs() < 1e-15 && m[0][1].is_nan(), "{m:?}");
    }
}
