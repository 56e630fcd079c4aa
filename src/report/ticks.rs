//! Tick labels that always differ from their neighbours.
//!
//! Plotters places at most `n` ticks on an axis, at "nice" values (1, 2 or 5 times a
//! power of ten) spaced at least `(hi - lo) / n` apart. A label rounded to the decimal
//! of that spacing therefore differs from the next one; fewer decimals would print
//! "1.0" on every tick of a narrow axis.

/// Number of labelled ticks asked of plotters on each axis.
pub const TICKS: usize = 8;

/// The label of the tick at `v` on a linear axis spanning `span` (= hi - lo > 0).
///
/// Moderate magnitudes are printed plainly with the decimals the spacing needs;
/// very small or large ones in `1.25e-6` form with the mantissa digits it needs.
///
/// ```
/// use jkrdem::report::ticks::linear;
/// // A narrow axis around 1: neighbouring ticks differ.
/// assert_ne!(linear(1.0, 1e-5), linear(1.000002, 1e-5));
/// assert_eq!(linear(0.5, 1.0), "0.5");
/// assert_eq!(linear(2e-6, 1e-5), "2e-6");
/// assert_eq!(linear(1.5e-9, 5e-9), "1.5e-9");
/// ```
pub fn linear(v: f64, span: f64) -> String {
    let step = (span / TICKS as f64).abs().max(f64::MIN_POSITIVE);
    // A tick at zero computed as 1e-17 prints as zero.
    let v = if v.abs() < step * 1e-6 { 0.0 } else { v };
    let a = v.abs();
    let step_exp = step.log10().floor() as i32;
    if (a == 0.0 || (1e-3..1e5).contains(&a)) && step_exp >= -6 {
        let d = (-step_exp).max(0) as usize;
        format!("{v:.d$}")
    } else {
        let exp = if a == 0.0 { step_exp } else { a.log10().floor() as i32 };
        let d = (exp - step_exp).clamp(0, 12) as usize;
        short_exp(&format!("{v:.d$e}"))
    }
}

/// The label of the tick at `v` on a logarithmic axis: three significant digits,
/// trailing zeros dropped (`0.002`, `1e-9`, `2.5e6`).
///
/// ```
/// use jkrdem::report::ticks::log;
/// assert_eq!(log(1e-9), "1e-9");
/// assert_eq!(log(0.002), "0.002");
/// assert_eq!(log(2.5e6), "2.5e6");
/// ```
pub fn log(v: f64) -> String {
    log_sig(v, 3)
}

/// The label of the tick at `v` on a logarithmic axis with `sig` (>= 1) significant
/// digits, trailing zeros dropped; [`log`] is `log_sig(v, 3)`.
///
/// ```
/// use jkrdem::report::ticks::log_sig;
/// assert_eq!(log_sig(1.065, 4), "1.065");
/// assert_eq!(log_sig(2.5e6, 2), "2.5e6");
/// ```
pub fn log_sig(v: f64, sig: usize) -> String {
    let sig = sig.max(1) as i32;
    let a = v.abs();
    if v == 0.0 {
        "0".into()
    } else if (1e-3..1e4).contains(&a) {
        let d = (sig - 1 - a.log10().floor() as i32).max(0) as usize;
        let s = format!("{v:.d$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        let d = (sig - 1) as usize;
        let s = format!("{v:.d$e}");
        match s.split_once('e') {
            Some((m, e)) if m.contains('.') => format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.')),
            _ => s,
        }
    }
}

/// The fewest significant digits (3 to 12) at which the log-axis labels of `points`
/// all differ from their neighbours.
///
/// ```
/// use jkrdem::report::ticks::log_digits;
/// assert_eq!(log_digits(&[1.0, 2.0, 5.0]), 3);
/// assert_eq!(log_digits(&[1.06, 1.065, 1.07]), 4);
/// ```
pub fn log_digits(points: &[f64]) -> usize {
    (3..=12).find(|&d| points.windows(2).all(|w| log_sig(w[0], d) != log_sig(w[1], d))).unwrap_or(12)
}

/// An axis window around a single value `v` (an axis whose data do not spread): +-10 %
/// of `v`, or +-0.5 around zero.
///
/// ```
/// use jkrdem::report::ticks::around;
/// assert_eq!(around(1.0), (0.9, 1.1));
/// assert_eq!(around(0.0), (-0.5, 0.5));
/// ```
pub fn around(v: f64) -> (f64, f64) {
    let w = if v == 0.0 { 0.5 } else { 0.1 * v.abs() };
    (v - w, v + w)
}

/// Tick positions for a logarithmic axis from `lo` to `hi` (0 < lo < hi): every
/// decade when the axis spans many (thinned to at most ten), 1-2-5 per decade over
/// a few, finer within one, and never fewer than two.
///
/// ```
/// use jkrdem::report::ticks::log_points;
/// assert_eq!(log_points(1.5, 50.0), vec![2.0, 5.0, 10.0, 20.0, 50.0]);
/// assert_eq!(log_points(1e-12, 1.0).len(), 7);
/// ```
pub fn log_points(lo: f64, hi: f64) -> Vec<f64> {
    let usable = lo > 0.0 && hi > lo && hi.is_finite();
    if !usable {
        return vec![];
    }
    let span = (hi / lo).log10();
    let mantissas: &[f64] = if span > 3.0 {
        &[1.0]
    } else if span > 1.0 {
        &[1.0, 2.0, 5.0]
    } else {
        &[1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0]
    };
    let stride = if span > 3.0 { (span / 9.0).ceil().max(1.0) as i32 } else { 1 };
    let (d0, d1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    let mut out = vec![];
    for d in (d0..=d1).filter(|d| d.rem_euclid(stride) == 0) {
        for m in mantissas {
            // Parse the decimal text so that 5e-3 is the double nearest 0.005.
            let v: f64 = format!("{m}e{d}").parse().expect("a number");
            if v >= lo && v <= hi {
                out.push(v);
            }
        }
    }
    if out.len() < 2 {
        // A narrow axis: nice linear steps.
        let raw = (hi - lo) / 5.0;
        let p = 10f64.powf(raw.log10().floor());
        let step = [1.0, 2.0, 5.0, 10.0].iter().map(|m| m * p).find(|s| *s >= raw).unwrap_or(10.0 * p);
        let first = (lo / step).ceil() as i64;
        out = (first..).map(|k| k as f64 * step).take_while(|v| *v <= hi).collect();
    }
    out
}

/// Tick positions for a logarithmic axis from `lo` to `hi` that label the data
/// `dlo..=dhi` (inside the axis): [`log_points`], or, where fewer than two of those lie
/// within the data, nice linear steps (1, 2 or 5 times a power of ten, at most half the
/// data's spread) so that at least two labelled ticks fall inside the data.
///
/// ```
/// use jkrdem::report::ticks::log_axis_points;
/// // Data from 110 to 190: decade ticks would label only 150.
/// let p = log_axis_points(105.0, 200.0, 110.0, 190.0);
/// assert!(p.iter().filter(|v| (110.0..=190.0).contains(*v)).count() >= 2, "{p:?}");
/// ```
pub fn log_axis_points(lo: f64, hi: f64, dlo: f64, dhi: f64) -> Vec<f64> {
    let out = log_points(lo, hi);
    let within = |v: &&f64| **v >= dlo * (1.0 - 1e-12) && **v <= dhi * (1.0 + 1e-12);
    let usable = dlo > 0.0 && dhi > dlo && dhi.is_finite() && lo > 0.0 && hi > lo;
    if !usable || out.iter().filter(within).count() >= 2 {
        return out;
    }
    let half = (dhi - dlo) / 2.0;
    let p = 10f64.powf(half.log10().floor());
    let step = [5.0, 2.0, 1.0].iter().map(|m| m * p).find(|s| *s <= half * (1.0 + 1e-12)).unwrap_or(p);
    let first = (lo / step).ceil() as i64;
    let lin: Vec<f64> =
        (first..).map(|k| k as f64 * step).take_while(|v| *v <= hi).filter(|v| *v > 0.0).take(40).collect();
    // Thin an axis much wider than its data, keeping the ticks inside the data.
    let n = lin.len();
    if n <= 12 {
        return lin;
    }
    let stride = n.div_ceil(10);
    lin.into_iter().enumerate().filter(|(i, v)| i % stride == 0 || (*v >= dlo && *v <= dhi)).map(|(_, v)| v).collect()
}

/// `1.50e-6` stays, `1e0` becomes `1`.
fn short_exp(s: &str) -> String {
    match s.strip_suffix("e0") {
        Some(m) => m.to_string(),
        None => s.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every pair of neighbouring nice ticks on axes of many spans and offsets reads
    /// differently.
    #[test]
    fn neighbouring_ticks_differ() {
        for &span in &[1e-9, 3e-7, 1e-5, 0.002, 0.07, 1.0, 35.0, 4e3, 2e6, 7e9] {
            for &centre in &[0.0f64, 1.0, -3.0, 0.64, 1e-6, 5e4, 2e8] {
                if span < centre.abs() * 1e-7 {
                    continue; // the ticks themselves are not distinct in f64
                }
                // Nice step: the 1-2-5 value at or above span / TICKS.
                let raw: f64 = span / TICKS as f64;
                let p = 10f64.powf(raw.log10().floor());
                let step = [1.0, 2.0, 5.0, 10.0].iter().map(|m| m * p).find(|s| *s >= raw * (1.0 - 1e-12)).unwrap();
                let first = ((centre - span / 2.0) / step).ceil() * step;
                let labels: Vec<String> = (0..TICKS).map(|k| linear(first + k as f64 * step, span)).collect();
                for w in labels.windows(2) {
                    assert_ne!(w[0], w[1], "span {span}, centre {centre}: {labels:?}");
                }
            }
        }
    }

    #[test]
    fn log_points_cover_any_range() {
        for &(lo, hi) in &[(1.05, 1.08), (0.3, 0.9), (1.5, 50.0), (1e-16, 1.0), (2e3, 2e9)] {
            let p = log_points(lo, hi);
            assert!(p.len() >= 2 && p.len() <= 12, "{lo}..{hi}: {p:?}");
            assert!(p.iter().all(|v| *v >= lo && *v <= hi) && p.windows(2).all(|w| w[0] < w[1]));
            let labels: Vec<String> = p.iter().map(|v| log(*v)).collect();
            assert!(labels.windows(2).all(|w| w[0] != w[1]), "{labels:?}");
        }
    }

    /// Over any positive data range, a log axis labels at least two ticks inside the
    /// data, and the labels (at the digits the chart uses) all differ.
    #[test]
    fn log_axes_label_at_least_two_ticks_inside_the_data() {
        let cases: [(f64, f64); 8] = [
            (1.05, 1.08),
            (110.0, 190.0),
            (0.3, 0.9),
            (100.0, 1000.0),
            (1e-6, 1e-2),
            (0.0503, 0.0507),
            (2e3, 2e9),
            (1.5, 50.0),
        ];
        for (dlo, dhi) in cases {
            let f = (dhi / dlo).powf(0.05).min(1.2);
            let p = log_axis_points(dlo / f, dhi * f, dlo, dhi);
            let inside = p.iter().filter(|v| **v >= dlo && **v <= dhi).count();
            assert!(inside >= 2 && p.len() <= 14, "{dlo}..{dhi}: {p:?}");
            let d = log_digits(&p);
            let labels: Vec<String> = p.iter().map(|v| log_sig(*v, d)).collect();
            assert!(labels.windows(2).all(|w| w[0] != w[1]), "{labels:?}");
        }
    }

    #[test]
    fn log_ticks_differ_over_decades_and_within_one() {
        let decades: Vec<String> = (-12..6).map(|k| log(10f64.powi(k))).collect();
        let within: Vec<String> = [1.0, 1.2, 1.4, 1.6, 1.8, 2.0].iter().map(|v| log(*v)).collect();
        for l in [decades, within] {
            for w in l.windows(2) {
                assert_ne!(w[0], w[1]);
            }
        }
    }
}
