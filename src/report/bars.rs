//! Bar charts: histograms and the tornado chart of sensitivity indices.

use super::chart::{draw_err, with_comment, PALETTE};
use super::ticks::{self, TICKS};
use crate::error::Result;
use crate::io::Provenance;
use plotters::prelude::*;

/// Grid colour (major lines only).
const GRID: RGBColor = RGBColor(225, 225, 225);

/// A histogram drawn as bars: bin edges `edges` (n + 1, increasing) and the fraction
/// in each bin `fractions` (n). Axis labels name their units. The x axis reaches 3 % of
/// the bins' spread past the first and last edge, so that both end bars lie inside the
/// frame; with no bins or no non-zero fraction the plot carries the note
/// [`super::chart::NO_DATA`] instead of bars.
///
/// ```
/// let svg = jkrdem::report::bars::histogram_svg(
///     "Contacts", "contacts per particle [-]", "fraction of particles [-]",
///     &[-0.5, 0.5, 1.5], &[0.25, 0.75], None).unwrap();
/// assert!(svg.contains("fraction of particles [-]"));
/// ```
pub fn histogram_svg(
    title: &str,
    x_label: &str,
    y_label: &str,
    edges: &[f64],
    fractions: &[f64],
    prov: Option<&Provenance>,
) -> Result<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (800, 560)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let usable = edges.len() >= 2
            && edges.iter().all(|e| e.is_finite())
            && fractions.iter().any(|f| f.is_finite() && *f > 0.0);
        let mut x0 = edges.first().copied().filter(|_| usable).unwrap_or(0.0);
        let mut x1 = edges.last().copied().filter(|_| usable).unwrap_or(1.0);
        let narrow = (x1 - x0).partial_cmp(&(1e-9 * x0.abs().max(x1.abs()))) != Some(std::cmp::Ordering::Greater);
        if narrow {
            (x0, x1) = ticks::around(x0);
        }
        // Room past the end bars, so that the last bar is not cut by the frame.
        let room = 0.03 * (x1 - x0);
        (x0, x1) = (x0 - room, x1 + room);
        let ymax = fractions.iter().copied().filter(|f| f.is_finite()).fold(0.0, f64::max);
        let ymax = if ymax > 0.0 { ymax * 1.1 } else { 1.0 };
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(50)
            .y_label_area_size(75)
            .build_cartesian_2d(x0..x1, 0.0..ymax)
            .map_err(draw_err)?;
        let (xs, ys) = (x1 - x0, ymax);
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .x_labels(TICKS)
            .y_labels(TICKS)
            .x_label_formatter(&|v| ticks::linear(*v, xs))
            .y_label_formatter(&|v| ticks::linear(*v, ys))
            .max_light_lines(0)
            .bold_line_style(GRID)
            .disable_x_mesh()
            .axis_desc_style(("sans-serif", 15))
            .draw()
            .map_err(draw_err)?;
        if usable {
            chart
                .draw_series(
                    fractions.iter().enumerate().filter(|(i, c)| i + 1 < edges.len() && c.is_finite()).map(
                        |(i, &c)| Rectangle::new([(edges[i], 0.0), (edges[i + 1], c)], PALETTE[0].mix(0.7).filled()),
                    ),
                )
                .map_err(draw_err)?;
        } else {
            super::chart::no_data_note(&root)?;
        }
        root.present().map_err(draw_err)?;
    }
    Ok(with_comment(svg, prov))
}

/// One bar of a tornado chart: a parameter's first-order and total index with the 95%
/// interval of the total (for a correlation, `first == total` and a zero-width interval).
#[derive(Debug, Clone)]
pub struct Bar {
    /// Parameter name.
    pub name: String,
    /// First-order index (dark bar).
    pub first: f64,
    /// Total index (light bar).
    pub total: f64,
    /// 95% interval of the total (black line).
    pub ci95: [f64; 2],
}

/// A tornado chart, one slot per bar, the largest at the top (bars in the order given,
/// bottom first).
///
/// ```
/// use jkrdem::report::bars::{tornado_svg, Bar};
/// let b = Bar { name: "gamma".into(), first: 0.6, total: 0.7, ci95: [0.65, 0.75] };
/// assert!(tornado_svg("Sobol'", "Sobol' index [-]", &[b], None).unwrap().contains("gamma"));
/// ```
pub fn tornado_svg(title: &str, x_label: &str, bars: &[Bar], prov: Option<&Provenance>) -> Result<String> {
    let mut svg = String::new();
    {
        let h = 140 + 50 * bars.len() as u32;
        let root = SVGBackend::with_string(&mut svg, (800, h)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let lo = bars.iter().map(|b| b.first.min(b.ci95[0])).fold(0.0f64, f64::min).min(0.0);
        let hi = bars.iter().map(|b| b.total.max(b.ci95[1])).fold(0.0f64, f64::max).max(lo + 1e-9) * 1.05;
        let n = bars.len();
        let mut ch = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(15)
            .x_label_area_size(50)
            .y_label_area_size(20)
            .build_cartesian_2d(lo..hi, 0.0..n.max(1) as f64)
            .map_err(draw_err)?;
        let span = hi - lo;
        ch.configure_mesh()
            .disable_y_mesh()
            .x_desc(x_label)
            .y_labels(0)
            .x_labels(TICKS)
            .x_label_formatter(&|v| ticks::linear(*v, span))
            .max_light_lines(0)
            .bold_line_style(GRID)
            .axis_desc_style(("sans-serif", 15))
            .draw()
            .map_err(draw_err)?;
        let c = PALETTE[0];
        for (i, b) in bars.iter().enumerate() {
            // Slot [i, i + 1]: label on top, total (light) and first-order (dark) bars below.
            let y = i as f64;
            ch.draw_series([Rectangle::new([(0.0, y + 0.08), (b.total, y + 0.62)], c.mix(0.35).filled())])
                .map_err(draw_err)?;
            ch.draw_series([Rectangle::new([(0.0, y + 0.2), (b.first, y + 0.5)], c.filled())]).map_err(draw_err)?;
            ch.draw_series([PathElement::new(
                vec![(b.ci95[0], y + 0.35), (b.ci95[1], y + 0.35)],
                BLACK.stroke_width(2),
            )])
            .map_err(draw_err)?;
            let label = if b.first == b.total {
                format!("{}   ({:.3})", b.name, b.first)
            } else {
                format!("{}   ({:.3}, {:.3})", b.name, b.first, b.total)
            };
            ch.draw_series([Text::new(label, (lo + 0.005 * span, y + 0.95), ("sans-serif", 15))]).map_err(draw_err)?;
        }
        root.present().map_err(draw_err)?;
    }
    Ok(with_comment(svg, prov))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A histogram of one repeated value (every run settled) gets a readable axis.
    #[test]
    fn a_degenerate_histogram_has_distinct_ticks() {
        let svg =
            histogram_svg("settled", "settled [1 = yes]", "fraction of runs [-]", &[1.0, 1.0], &[1.0], None).unwrap();
        let labels: Vec<String> =
            crate::report::chart::svg_texts(&svg).into_iter().filter(|t| t.parse::<f64>().is_ok()).collect();
        let mut uniq = labels.clone();
        uniq.sort();
        uniq.dedup();
        assert!(labels.len() >= 4, "{labels:?}");
        assert_eq!(uniq.len(), labels.len(), "{labels:?}");
    }
}
