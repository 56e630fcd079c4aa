//! SVG charts drawn with plotters into a string, with a provenance comment.

use crate::error::{Error, Result};
use crate::io::Provenance;
use plotters::prelude::*;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// A line through the points.
    Line,
    /// A dashed line.
    Dashed,
    /// Unconnected markers.
    Points,
}

/// One series of a chart.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Points `(x, y)`.
    pub points: Vec<(f64, f64)>,
    /// How it is drawn.
    pub style: Style,
}

impl Series {
    /// A series.
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>, style: Style) -> Self {
        Self { label: label.into(), points, style }
    }
}

/// A line/point chart.
#[derive(Debug, Clone)]
pub struct Chart {
    /// Title.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// Logarithmic x axis.
    pub log_x: bool,
    /// Logarithmic y axis.
    pub log_y: bool,
    /// The series.
    pub series: Vec<Series>,
}

const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(90, 90, 90),
];

fn range(vals: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in vals.filter(|v| v.is_finite() && (!log || *v > 0.0)) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return if log { (0.1, 10.0) } else { (0.0, 1.0) };
    }
    if log {
        (lo / 1.2, hi * 1.2)
    } else if hi > lo {
        let pad = 0.05 * (hi - lo);
        (lo - pad, hi + pad)
    } else {
        (lo - 0.5, hi + 0.5)
    }
}

/// A short tick label: plain for moderate magnitudes, `1e-6` style otherwise.
fn tick(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 {
        "0".into()
    } else if (1e-3..1e4).contains(&a) {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    } else {
        let s = format!("{v:.2e}");
        // 1.00e-6 -> 1e-6, 2.50e3 -> 2.5e3
        match s.split_once('e') {
            Some((m, e)) => format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.')),
            None => s,
        }
    }
}

fn draw_err<E: std::fmt::Debug>(e: E) -> Error {
    Error::Input(format!("chart drawing failed: {e:?}"))
}

impl Chart {
    /// Render the chart as SVG text, with `prov` as a leading XML comment.
    pub fn to_svg(&self, prov: Option<&Provenance>) -> Result<String> {
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, (800, 560)).into_drawing_area();
            root.fill(&WHITE).map_err(draw_err)?;
            let xr = range(self.series.iter().flat_map(|s| s.points.iter().map(|p| p.0)), self.log_x);
            let yr = range(self.series.iter().flat_map(|s| s.points.iter().map(|p| p.1)), self.log_y);
            macro_rules! body {
                ($chart:expr) => {{
                    let mut chart = $chart;
                    chart
                        .configure_mesh()
                        .x_desc(self.x_label.as_str())
                        .y_desc(self.y_label.as_str())
                        .x_label_formatter(&|v| tick(*v))
                        .y_label_formatter(&|v| tick(*v))
                        .draw()
                        .map_err(draw_err)?;
                    for (i, s) in self.series.iter().enumerate() {
                        let c = PALETTE[i % PALETTE.len()];
                        let pts: Vec<(f64, f64)> = s
                            .points
                            .iter()
                            .copied()
                            .filter(|p| {
                                p.0.is_finite()
                                    && p.1.is_finite()
                                    && (!self.log_x || p.0 > 0.0)
                                    && (!self.log_y || p.1 > 0.0)
                            })
                            .collect();
                        match s.style {
                            Style::Line => {
                                chart
                                    .draw_series(LineSeries::new(pts, c.stroke_width(2)))
                                    .map_err(draw_err)?
                                    .label(s.label.as_str())
                                    .legend(move |(x, y)| {
                                        PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                                    });
                            }
                            Style::Dashed => {
                                chart
                                    .draw_series(DashedLineSeries::new(pts, 6, 4, c.stroke_width(2)))
                                    .map_err(draw_err)?
                                    .label(s.label.as_str())
                                    .legend(move |(x, y)| {
                                        PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(1))
                                    });
                            }
                            Style::Points => {
                                chart
                                    .draw_series(pts.into_iter().map(|p| Circle::new(p, 3, c.filled())))
                                    .map_err(draw_err)?
                                    .label(s.label.as_str())
                                    .legend(move |(x, y)| Circle::new((x + 10, y), 3, c.filled()));
                            }
                        }
                    }
                    chart
                        .configure_series_labels()
                        .background_style(WHITE.mix(0.8))
                        .border_style(BLACK)
                        .position(SeriesLabelPosition::LowerRight)
                        .draw()
                        .map_err(draw_err)?;
                }};
            }
            let mut b = ChartBuilder::on(&root);
            b.caption(self.title.as_str(), ("sans-serif", 22)).margin(15).x_label_area_size(45).y_label_area_size(60);
            match (self.log_x, self.log_y) {
                (false, false) => body!(b.build_cartesian_2d(xr.0..xr.1, yr.0..yr.1).map_err(draw_err)?),
                (true, false) => body!(b.build_cartesian_2d((xr.0..xr.1).log_scale(), yr.0..yr.1).map_err(draw_err)?),
                (false, true) => body!(b.build_cartesian_2d(xr.0..xr.1, (yr.0..yr.1).log_scale()).map_err(draw_err)?),
                (true, true) => {
                    body!(b.build_cartesian_2d((xr.0..xr.1).log_scale(), (yr.0..yr.1).log_scale()).map_err(draw_err)?)
                }
            }
            root.present().map_err(draw_err)?;
        }
        Ok(with_comment(svg, prov))
    }
}

/// A histogram drawn as bars: bin edges `edges` (n+1) and `counts` (n).
pub fn histogram_svg(
    title: &str,
    x_label: &str,
    edges: &[f64],
    counts: &[f64],
    prov: Option<&Provenance>,
) -> Result<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (800, 560)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let x0 = edges.first().copied().unwrap_or(0.0);
        let x1 = edges.last().copied().unwrap_or(1.0).max(x0 + 1e-12);
        let ymax = counts.iter().copied().fold(0.0, f64::max).max(1e-12) * 1.1;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 22))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, 0.0..ymax)
            .map_err(draw_err)?;
        chart.configure_mesh().x_desc(x_label).y_desc("fraction").draw().map_err(draw_err)?;
        chart
            .draw_series(
                counts
                    .iter()
                    .enumerate()
                    .map(|(i, &c)| Rectangle::new([(edges[i], 0.0), (edges[i + 1], c)], PALETTE[0].mix(0.7).filled())),
            )
            .map_err(draw_err)?;
        root.present().map_err(draw_err)?;
    }
    Ok(with_comment(svg, prov))
}

fn with_comment(svg: String, prov: Option<&Provenance>) -> String {
    match prov {
        None => svg,
        Some(p) => {
            let c = format!("<!-- provenance: {} -->\n", p.one_line().replace("--", "- -"));
            match svg.find("?>") {
                Some(i) if svg.starts_with("<?xml") => {
                    format!("{}\n{}{}", &svg[..i + 2], c, &svg[i + 2..])
                }
                _ => format!("{c}{svg}"),
            }
        }
    }
}
