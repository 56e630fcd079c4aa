//! The written report of a fit: `fit_curve.csv`, `fit.svg`, `fit.json`,
//! `posterior.csv`, and the short summary for stdout ([`summary_text`]); a fit study
//! run and written ([`run_fit_study`], [`quick_fit_into`]).

use super::data::FitData;
use super::known::KnownProperties;
use super::report::{
    fit_data, quick_outcome, quick_rows, study_data, study_run, DataSummary, FitOutcome, FitReport, QuickFit,
};
use super::spec::FitSpec;
use crate::error::Result;
use crate::io::{table, OutputDir, Provenance};
use crate::numerics::mcmc;
use crate::report::chart::{Chart, Series, Style};
use std::path::Path;

/// Run a fit study: read the data (relative to `base_dir`), fit, write `fit.json`,
/// `fit_curve.csv`, `fit.svg` (and `posterior.csv` when sampling) into `out`.
pub fn run_fit_study(spec: &FitSpec, base_dir: &Path, out: &OutputDir, prov: &Provenance) -> Result<FitReport> {
    let data = study_data(spec, base_dir)?;
    let (known, run) = study_run(spec)?;
    let mut o = fit_data(&data, &known, &run)?;
    o.report.name = spec.name.clone();
    o.report.provenance = Some(prov.clone());
    write_outputs(&o, out, prov)?;
    Ok(o.report)
}

/// [`quick_fit`](super::report::quick_fit), its outcome also written into `out` as a
/// fit study writes it (`fit.json`, `fit_curve.csv`, `fit.svg`), under the name `name`
/// and with the provenance `prov`: `jkrdem export lammps` reads the folder as a fit
/// study's.
pub fn quick_fit_into(
    data: &FitData,
    known: &KnownProperties,
    name: &str,
    out: &OutputDir,
    prov: &Provenance,
) -> Result<QuickFit> {
    let mut o = quick_outcome(data, known)?;
    o.report.name = name.to_string();
    o.report.provenance = Some(prov.clone());
    write_outputs(&o, out, prov)?;
    Ok(quick_rows(&o))
}

/// The fitted curve on a grid of 200 speeds spanning the data: columns
/// `v_in, e_fit, e_sd, e_lo, e_hi` (68% band: posterior 16/84% quantiles when
/// sampled, else `e_fit -+ e_sd` from the linearised covariance).
pub fn fitted_curve(o: &FitOutcome) -> Vec<Vec<f64>> {
    let r = &o.report;
    let vmin = r.data.v_in.iter().copied().fold(f64::INFINITY, f64::min);
    let vmax = r.data.v_in.iter().copied().fold(0.0, f64::max);
    let v = crate::scene::impact::batch::grid(vmin / 1.3, vmax * 1.3, 200, true);
    let (a, lv) = (r.best.alpha, r.best.v_c0.ln());
    let e = o.curve(a, lv.exp(), &v);
    let sd: Vec<f64> = match &r.lsq {
        Some(l) => {
            let h = 1e-4;
            let ea_p = o.curve(a + h, lv.exp(), &v);
            let ea_m = o.curve((a - h).max(0.0), lv.exp(), &v);
            let el_p = o.curve(a, (lv + h).exp(), &v);
            let el_m = o.curve(a, (lv - h).exp(), &v);
            let da = a + h - (a - h).max(0.0);
            let c = l.covariance;
            (0..v.len())
                .map(|i| {
                    let g0 = (ea_p[i] - ea_m[i]) / da;
                    let g1 = (el_p[i] - el_m[i]) / (2.0 * h);
                    (g0 * g0 * c[0][0] + 2.0 * g0 * g1 * c[0][1] + g1 * g1 * c[1][1]).max(0.0).sqrt()
                })
                .collect()
        }
        None => vec![f64::NAN; v.len()],
    };
    let (lo, hi): (Vec<f64>, Vec<f64>) = match &o.chain {
        Some(c) => {
            let stride = (c.samples.len() / 400).max(1);
            let curves: Vec<Vec<f64>> =
                c.samples.iter().step_by(stride).map(|s| o.curve(s[0], s[1].exp(), &v)).collect();
            (0..v.len())
                .map(|i| {
                    let mut col: Vec<f64> = curves.iter().map(|cv| cv[i]).collect();
                    col.sort_by(f64::total_cmp);
                    (mcmc::quantile(&col, 0.16), mcmc::quantile(&col, 0.84))
                })
                .unzip()
        }
        None => (0..v.len()).map(|i| ((e[i] - sd[i]).max(0.0), (e[i] + sd[i]).min(1.0))).unzip(),
    };
    (0..v.len()).map(|i| vec![v[i], e[i], sd[i], lo[i], hi[i]]).collect()
}

/// The measured restitution, with its error bars where the data give them.
fn data_series(d: &DataSummary) -> Series {
    let pts: Vec<(f64, f64)> = d.v_in.iter().copied().zip(d.e.iter().copied()).collect();
    match &d.e_sd {
        Some(sd) => Series::new("data (bars: 1 sd)", pts, Style::ErrorBars).with_errors(sd.clone()),
        None => Series::new("data", pts, Style::Points),
    }
}

/// Write `fit.json`, `fit_curve.csv`, `fit.svg` and (when sampled) `posterior.csv`.
pub fn write_outputs(o: &FitOutcome, out: &OutputDir, prov: &Provenance) -> Result<()> {
    out.write_json("fit.json", &o.report)?;
    let rows = fitted_curve(o);
    let band = if o.chain.is_some() { "posterior 16/84% quantiles" } else { "e_fit -+ e_sd (linearised covariance)" };
    let mut csv = prov.csv_comment();
    csv.push_str(&format!("# fitted curve of '{}'; e_lo/e_hi: 68% band, {band}\n", o.report.name));
    csv.push_str(&table::render(None, &["v_in", "e_fit", "e_sd", "e_lo", "e_hi"], &rows));
    out.write("fit_curve.csv", csv.as_bytes())?;
    let d = &o.report.data;
    let chart =
        Chart {
            title: format!("{}: restitution fit", o.report.name),
            x_label: "impact speed v_in [m/s]".into(),
            y_label: "restitution e [-]".into(),
            log_x: true,
            log_y: false,
            series: vec![
                data_series(d),
                Series::new("fit", rows.iter().map(|r| (r[0], r[1])).collect(), Style::Line),
                Series::band("68% band of the fit", rows.iter().map(|r| (r[0], r[3], r[4])).collect()),
            ]
            .into_iter()
            .chain(d.v_stick.as_ref().map(|m| {
                Series::vline(format!("measured sticking velocity {:.3e} +- {:.1e} m/s", m.value, m.sd), m.value)
            }))
            .collect(),
        };
    out.write("fit.svg", chart.to_svg(Some(prov))?.as_bytes())?;
    if let Some(c) = &o.chain {
        let unit = o.report.known.unit_v_c0()?;
        let cpref = o.report.derived.prefactor;
        let rows: Vec<Vec<f64>> = (0..c.samples.len())
            .map(|i| {
                let v = c.samples[i][1].exp();
                vec![
                    c.samples[i][0],
                    v,
                    v / cpref,
                    (v / unit).powf(1.2),
                    c.log_post[i],
                    c.walker[i] as f64,
                    c.step[i] as f64,
                ]
            })
            .collect();
        let text = table::render(
            Some(prov),
            &["alpha", "v_c0", "combination", "surface_energy", "log_posterior", "walker", "step"],
            &rows,
        );
        out.write("posterior.csv", text.as_bytes())?;
    }
    Ok(())
}

/// A short human summary of a report.
pub fn summary_text(r: &FitReport) -> String {
    let b = &r.best;
    let d = &r.derived;
    let pm = |x: Option<f64>| x.map_or(String::new(), |s| format!(" +- {s:.3}"));
    let pme = |x: Option<f64>| x.map_or(String::new(), |s| format!(" +- {s:.3e}"));
    let mut s = format!(
        "fit '{}': {} points ({} rebounds) from {}\n",
        r.name, r.data.n_points, r.data.n_rebound, r.data.source
    );
    s.push_str(&format!(
        "  alpha = {:.4}{}   (Hertz limit e = {:.3})\n  v_c0  = {:.4e}{} m/s   sticking velocity v_s = {:.4e}{} m/s\n",
        b.alpha,
        pm(b.sd_alpha),
        b.hertz_restitution,
        b.v_c0,
        pme(b.sd_v_c0),
        b.sticking_velocity,
        pme(b.sd_sticking_velocity)
    ));
    s.push_str(&format!(
        "  gamma^(5/6) E^(-1/3) = {:.4e} (SI); at the chosen E = {:.4e} Pa: surface_energy = {:.4e} J/m^2\n",
        d.combination, d.youngs, d.surface_energy
    ));
    if let (Some(l), Some(g)) = (d.lambda, d.real_surface_energy) {
        s.push_str(&format!(
            "  reduction lambda = {l:.4e}: real gamma = {g:.4e} J/m^2, gamma_r = gamma lambda^(2/5), time step x{:.3}\n",
            d.time_step_gain.unwrap_or(f64::NAN)
        ));
    }
    if let Some(st) = &r.staged {
        s.push_str(&format!(
            "  staged inversion: alpha = {:.4}, v_c0 = {:.4e} m/s ({} iterations, v_s {})\n",
            st.alpha,
            st.v_c0,
            st.iterations.len() - 1,
            st.sticking_source
        ));
    }
    s.push_str(&format!(
        "  chi2 = {:.3}, dof = {}, reduced chi2 = {:.3}\n",
        r.misfit.chi2, r.misfit.dof, r.misfit.reduced_chi2
    ));
    s.push_str("  NOT determined: gamma and E separately (only gamma^(5/6) E^(-1/3)); gamma is for the chosen E\n");
    if r.misfit.flags.is_empty() {
        s.push_str("  misfit: none flagged\n");
    }
    for f in &r.misfit.flags {
        s.push_str(&format!("  MISFIT: {f}\n"));
    }
    for w in &r.warnings {
        s.push_str(&format!("  WARNING: {w}\n"));
    }
    s
}
