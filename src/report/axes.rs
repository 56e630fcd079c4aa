//! The ranges of a chart's axes: the data's own range, its margin, and which reference
//! lines it takes in (a reference that would squeeze the data into a small part of the
//! plot is left off the scale and named in the legend instead).

use super::ticks;

/// The smallest and largest of `vals` that an axis can show (finite; positive on a
/// log axis), or `None`.
pub(crate) fn data_range(vals: impl Iterator<Item = f64>, log: bool) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in vals.filter(|v| v.is_finite() && (!log || *v > 0.0)) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    lo.is_finite().then_some((lo, hi))
}

/// The axis range over the data range `d` with a margin (5 % of the spread each side;
/// on a log axis 5 % of the decades, at most a factor 1.2).
pub(crate) fn pad(d: Option<(f64, f64)>, log: bool) -> (f64, f64) {
    let Some((lo, hi)) = d else {
        return if log { (0.1, 10.0) } else { (0.0, 1.0) };
    };
    if log {
        if hi > lo {
            let f = (hi / lo).powf(0.05).min(1.2);
            (lo / f, hi * f)
        } else {
            (lo / 2.0, hi * 2.0)
        }
    } else if hi > lo {
        let pad = 0.05 * (hi - lo);
        (lo - pad, hi + pad)
    } else {
        ticks::around(lo)
    }
}

/// A reference off the scale: its series index and whether it lies above the range.
pub(crate) type OffScale = (usize, bool);

/// The data range `d` widened to reference values `refs` that lie within reach: a
/// reference is taken in when it at most doubles the spread (in decades on a log
/// axis), so that the data keep at least half of the axis. The others are returned as
/// off the scale (series index, `true` for those above the range).
pub(crate) fn reach(d: Option<(f64, f64)>, refs: &[(usize, f64)], log: bool) -> (Option<(f64, f64)>, Vec<OffScale>) {
    let Some((lo, hi)) = d else {
        // No data: the references alone set nothing; they are all off the (empty) scale.
        return (None, refs.iter().map(|r| (r.0, true)).collect());
    };
    let t = |v: f64| if log { v.ln() } else { v };
    let spread = if hi > lo {
        t(hi) - t(lo)
    } else {
        let w = pad(Some((lo, hi)), log);
        t(w.1) - t(w.0)
    };
    let (mut a, mut b) = (lo, hi);
    let mut off = vec![];
    for &(i, v) in refs {
        if !(v.is_finite() && (!log || v > 0.0)) {
            continue;
        }
        let out = (t(lo) - t(v)).max(t(v) - t(hi)).max(0.0);
        if out <= spread * (1.0 + 1e-9) {
            a = a.min(v);
            b = b.max(v);
        } else {
            off.push((i, v > hi));
        }
    }
    (Some((a, b)), off)
}
