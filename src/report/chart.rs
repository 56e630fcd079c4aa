//! Line and point charts drawn with plotters into an SVG string, with a provenance
//! comment.
//!
//! A [`Chart`] is a title, two axis labels (each with its unit, `name [unit]`),
//! optional log axes and a list of [`Series`]. The legend has its own panel right of
//! the plot, one entry per series drawn in that series' style, so it hides no data.
//! Tick labels carry the decimals their spacing needs ([`super::ticks`]), the grid
//! has major lines only, in light grey.
//!
//! ```
//! use jkrdem::report::chart::{Chart, Series, Style};
//! let chart = Chart {
//!     title: "Restitution".into(),
//!     x_label: "impact speed v [m/s]".into(),
//!     y_label: "restitution e [-]".into(),
//!     log_x: true,
//!     log_y: false,
//!     series: vec![
//!         Series::new("data", vec![(0.1, 0.5), (1.0, 0.8)], Style::ErrorBars).with_errors(vec![0.05, 0.02]),
//!         Series::band("68% band", vec![(0.1, 0.45, 0.55), (1.0, 0.78, 0.82)]),
//!         Series::hline("Hertz limit", 0.9),
//!     ],
//! };
//! let svg = chart.to_svg(None).unwrap();
//! assert!(svg.contains("68% band") && !svg.contains("(upper)"));
//! ```
//!
//! Over 700 lines on purpose: one concept, the line/point chart, drawn once for the four
//! combinations of linear and log axes with one legend; its axis ranges are in
//! `axes.rs`, tick labels in `ticks.rs`, and a further cut would split one drawing
//! routine in two.

use super::axes::{data_range, pad, reach};
use super::ticks::{self, TICKS};
use crate::error::{Error, Result};
use crate::io::Provenance;
use plotters::coord::Shift;
use plotters::prelude::*;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// A solid line through the points.
    Line,
    /// A dashed line through the points.
    Dashed,
    /// Unconnected markers.
    Points,
    /// A solid line with a marker at every point (trade-off curves; with
    /// [`Series::with_point_labels`], each point labelled).
    LinePoints,
    /// Markers with vertical error bars of half-width [`Series::y_err`] (measured data).
    ErrorBars,
    /// A filled band from each point's `y` (lower) to [`Series::upper`]: one legend entry.
    Band,
    /// A dashed horizontal line across the plot at the first point's `y`.
    HLine,
    /// A dashed vertical line across the plot at the first point's `x`.
    VLine,
    /// A text along the top of the plot at each point's `x` (from
    /// [`Series::point_labels`]; `y` unused), for a second scale such as the lambda
    /// of each speed-up.
    XMarks,
}

/// A marker shape.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    /// Filled circle.
    Circle,
    /// Filled triangle.
    Triangle,
    /// Filled square.
    Square,
    /// Cross.
    Cross,
    /// Large hollow circle, to flag points (failures).
    Ring,
}

/// Marker shapes given in turn to the series that have markers.
const MARKERS: [Marker; 4] = [Marker::Circle, Marker::Triangle, Marker::Square, Marker::Cross];

/// One series of a chart.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Points `(x, y)`; for a [`Style::Band`], `y` is the lower edge.
    pub points: Vec<(f64, f64)>,
    /// How it is drawn.
    pub style: Style,
    /// Upper edge of a [`Style::Band`], one per point.
    pub upper: Vec<f64>,
    /// Half-widths of the error bars of a [`Style::ErrorBars`] series, one per point
    /// (none: markers only).
    pub y_err: Vec<f64>,
    /// A text beside each point (empty: none).
    pub point_labels: Vec<String>,
    /// The marker; `None`: the next of the chart's shapes.
    pub marker: Option<Marker>,
}

impl Series {
    /// A series.
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>, style: Style) -> Self {
        Self { label: label.into(), points, style, upper: vec![], y_err: vec![], point_labels: vec![], marker: None }
    }

    /// A filled band from `(x, lower, upper)` triples.
    pub fn band(label: impl Into<String>, xlu: Vec<(f64, f64, f64)>) -> Self {
        let mut s = Self::new(label, xlu.iter().map(|p| (p.0, p.1)).collect(), Style::Band);
        s.upper = xlu.iter().map(|p| p.2).collect();
        s
    }

    /// A horizontal reference line at `y`.
    pub fn hline(label: impl Into<String>, y: f64) -> Self {
        Self::new(label, vec![(f64::NAN, y)], Style::HLine)
    }

    /// Points flagged as failures (large dark rings); `None` when there are none, so
    /// that no legend entry names an empty set.
    pub fn flags(label: impl Into<String>, points: Vec<(f64, f64)>) -> Option<Self> {
        (!points.is_empty()).then(|| Self::new(label, points, Style::Points).with_marker(Marker::Ring))
    }

    /// Texts along the top of the plot at the given `x` values.
    pub fn x_marks(label: impl Into<String>, marks: Vec<(f64, String)>) -> Self {
        let pts = marks.iter().map(|m| (m.0, f64::NAN)).collect();
        Self::new(label, pts, Style::XMarks).with_point_labels(marks.into_iter().map(|m| m.1).collect())
    }

    /// A vertical reference line at `x`.
    pub fn vline(label: impl Into<String>, x: f64) -> Self {
        Self::new(label, vec![(x, f64::NAN)], Style::VLine)
    }

    /// With error bars of half-width `err` (one per point).
    pub fn with_errors(mut self, err: Vec<f64>) -> Self {
        self.y_err = err;
        self
    }

    /// With a text beside each point.
    pub fn with_point_labels(mut self, labels: Vec<String>) -> Self {
        self.point_labels = labels;
        self
    }

    /// With the given marker.
    pub fn with_marker(mut self, m: Marker) -> Self {
        self.marker = Some(m);
        self
    }

    /// Whether the series has something to draw on axes of the given kinds: two
    /// usable points for a line or band, one for markers, a finite value for a
    /// reference line.
    fn drawable(&self, log_x: bool, log_y: bool) -> bool {
        let okx = |x: f64| x.is_finite() && (!log_x || x > 0.0);
        let oky = |y: f64| y.is_finite() && (!log_y || y > 0.0);
        let usable = self.points.iter().filter(|p| okx(p.0) && oky(p.1)).count();
        match self.style {
            Style::Line | Style::Dashed => usable >= 2,
            Style::Points | Style::LinePoints | Style::ErrorBars => usable >= 1,
            Style::Band => {
                self.points.iter().zip(&self.upper).filter(|(p, u)| okx(p.0) && oky(p.1) && oky(**u)).count() >= 2
            }
            Style::HLine => self.points.first().is_some_and(|p| oky(p.1)),
            Style::VLine => self.points.first().is_some_and(|p| okx(p.0)),
            Style::XMarks => self.points.iter().zip(&self.point_labels).any(|(p, _)| okx(p.0)),
        }
    }

    /// A reference drawn across the plot (it does not set the axes on its own).
    fn is_reference(&self) -> bool {
        matches!(self.style, Style::HLine | Style::VLine | Style::XMarks)
    }

    fn has_marker(&self) -> bool {
        matches!(self.style, Style::Points | Style::LinePoints | Style::ErrorBars)
    }

    /// The `(x, y)` values this series needs inside the axes.
    fn extent(&self) -> Vec<(f64, f64)> {
        let mut v = self.points.clone();
        v.extend(self.points.iter().zip(&self.upper).map(|(p, u)| (p.0, *u)));
        for (p, e) in self.points.iter().zip(&self.y_err) {
            v.push((p.0, p.1 - e));
            v.push((p.0, p.1 + e));
        }
        v
    }
}

/// A line/point chart.
#[derive(Debug, Clone)]
pub struct Chart {
    /// Title.
    pub title: String,
    /// x-axis label, with its unit: `name [unit]`.
    pub x_label: String,
    /// y-axis label, with its unit.
    pub y_label: String,
    /// Logarithmic x axis.
    pub log_x: bool,
    /// Logarithmic y axis.
    pub log_y: bool,
    /// The series.
    pub series: Vec<Series>,
}

/// Series colours, in turn.
pub const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(90, 90, 90),
];

/// Canvas size in pixels and the width of the legend panel.
const SIZE: (u32, u32) = (960, 560);
const LEGEND_W: u32 = 250;
/// Colour of flag rings (failures).
const FLAG: RGBColor = RGBColor(30, 30, 30);
/// Grid colour (major lines only).
const GRID: RGBColor = RGBColor(225, 225, 225);

/// How a series came out on the plot, for its legend entry.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Shown {
    /// Drawn: a legend entry in its style.
    Drawn,
    /// Nothing visible (no drawable points, or a band narrower than a pixel): no entry.
    Hidden,
    /// A reference line outside the fitted axis: an entry that says so, without a sample.
    OffScale {
        /// Above (or right of) the plot, else below (or left).
        above: bool,
        /// A horizontal line (else vertical).
        horizontal: bool,
    },
}

/// An error of the drawing backend, as a simulation error (exit 1).
pub(crate) fn draw_err<E: std::fmt::Debug>(e: E) -> Error {
    Error::Analysis(format!("chart drawing failed: {e:?}"))
}

/// Runs `$body` with `$mk` bound to a closure that makes the marker `$m` of radius
/// `$r` pixels in colour `$c` at a point (data or pixel coordinates).
macro_rules! with_marker {
    ($m:expr, $c:expr, $r:expr, |$mk:ident| $body:expr) => {{
        let r: i32 = $r;
        match $m {
            Marker::Circle => {
                let $mk = |at| Circle::new(at, r, $c.filled());
                $body
            }
            Marker::Triangle => {
                let $mk = |at| TriangleMarker::new(at, r + 1, $c.filled());
                $body
            }
            Marker::Square => {
                let $mk = |at| EmptyElement::at(at) + Rectangle::new([(-r, -r), (r, r)], $c.filled());
                $body
            }
            Marker::Cross => {
                let $mk = |at| Cross::new(at, r, $c.stroke_width(2));
                $body
            }
            Marker::Ring => {
                let $mk = |at| Circle::new(at, r + 5, $c.stroke_width(2));
                $body
            }
        }
    }};
}

/// How one series looks: its colour, marker, marker radius and line width. Series
/// drawn earlier get wider lines and larger markers, so that a later series lying
/// exactly on an earlier one leaves it visible around its edges.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Look {
    color: RGBColor,
    marker: Option<Marker>,
    radius: i32,
    width: u32,
}

/// Split `s` into lines of at most about `width` characters at spaces.
fn wrap(s: &str, width: usize) -> Vec<String> {
    let mut lines = vec![String::new()];
    for w in s.split(' ') {
        let last = lines.last_mut().expect("one line");
        if !last.is_empty() && last.len() + 1 + w.len() > width {
            lines.push(w.to_string());
        } else {
            if !last.is_empty() {
                last.push(' ');
            }
            last.push_str(w);
        }
    }
    lines
}

impl Chart {
    /// A chart with both axes logarithmic (error against step or speed-up).
    ///
    /// ```
    /// use jkrdem::report::chart::{Chart, Series, Style};
    /// let mut s = vec![Series::new("fast", vec![(2.5, 1e-3), (6.3, 2e-3)], Style::LinePoints)];
    /// s.extend(Series::flags("fails: overlap", vec![(6.3, 2e-3)]));
    /// s.extend(Series::flags("never shown", vec![]));
    /// let svg = Chart::log_log("t", "speed-up [-]", "error [-]", s).to_svg(None).unwrap();
    /// assert!(svg.contains("fails: overlap") && !svg.contains("never shown"));
    /// ```
    pub fn log_log(title: impl Into<String>, x_label: &str, y_label: &str, series: Vec<Series>) -> Self {
        Self { title: title.into(), x_label: x_label.into(), y_label: y_label.into(), log_x: true, log_y: true, series }
    }

    /// The look of each series.
    fn looks(&self) -> Vec<Look> {
        let is_line = |s: &Series| matches!(s.style, Style::Line | Style::Dashed | Style::LinePoints);
        let (mut k, n) = (0, self.series.len());
        (0..n)
            .map(|i| {
                let s = &self.series[i];
                let marker = s.has_marker().then(|| {
                    s.marker.unwrap_or_else(|| {
                        k += 1;
                        MARKERS[(k - 1) % MARKERS.len()]
                    })
                });
                let later_lines = self.series[i + 1..].iter().filter(|t| is_line(t)).count().min(3);
                let later_marks = self.series[i + 1..].iter().filter(|t| t.has_marker() && t.marker.is_none()).count();
                Look {
                    // Flags are dark whatever their place.
                    color: if marker == Some(Marker::Ring) { FLAG } else { PALETTE[i % PALETTE.len()] },
                    marker,
                    radius: 3 + later_marks.min(3) as i32,
                    width: 2 + later_lines as u32,
                }
            })
            .collect()
    }

    /// Render the chart as SVG text, with `prov` as a leading XML comment.
    pub fn to_svg(&self, prov: Option<&Provenance>) -> Result<String> {
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
            root.fill(&WHITE).map_err(draw_err)?;
            let root = root.titled(&self.title, ("sans-serif", 20)).map_err(draw_err)?;
            let (plot, legend) = root.split_horizontally(SIZE.0 - LEGEND_W);
            let looks = self.looks();
            let shown = self.draw_plot(&plot, &looks)?;
            self.draw_legend(&legend, &looks, &shown)?;
            root.present().map_err(draw_err)?;
        }
        Ok(with_comment(svg, prov))
    }

    /// Draw the plot: axes fitted to the data series (reference lines join them when
    /// within reach, [`reach`]); returns how each series came out.
    fn draw_plot(&self, area: &DrawingArea<SVGBackend<'_>, Shift>, looks: &[Look]) -> Result<Vec<Shown>> {
        let (log_x, log_y) = (self.log_x, self.log_y);
        let mut shown: Vec<Shown> =
            self.series.iter().map(|s| if s.drawable(log_x, log_y) { Shown::Drawn } else { Shown::Hidden }).collect();
        let data: Vec<(f64, f64)> = self
            .series
            .iter()
            .zip(&shown)
            .filter(|(s, sh)| **sh == Shown::Drawn && !s.is_reference())
            .flat_map(|(s, _)| s.extent())
            .filter(|p| p.0.is_finite() && p.1.is_finite() && (!log_x || p.0 > 0.0) && (!log_y || p.1 > 0.0))
            .collect();
        let no_data = data.is_empty();
        let dx = data_range(data.iter().map(|p| p.0), log_x);
        let dy = data_range(data.iter().map(|p| p.1), log_y);
        let refs = |st: Style, y: bool| -> Vec<(usize, f64)> {
            let on = self.series.iter().enumerate().filter(|(i, s)| s.style == st && shown[*i] == Shown::Drawn);
            on.filter_map(|(i, s)| s.points.first().map(|p| (i, if y { p.1 } else { p.0 }))).collect()
        };
        let (fit_y, off_h) = reach(dy, &refs(Style::HLine, true), log_y);
        let (fit_x, off_v) = reach(dx, &refs(Style::VLine, false), log_x);
        for (i, above) in off_h {
            shown[i] = Shown::OffScale { above, horizontal: true };
        }
        for (i, above) in off_v {
            shown[i] = Shown::OffScale { above, horizontal: false };
        }
        if no_data {
            // Nothing to read: no legend entry at all, a note on the plot instead.
            shown.iter_mut().for_each(|s| *s = Shown::Hidden);
        }
        let xr = pad(fit_x, log_x);
        let mut yr = pad(fit_y, log_y);
        if self.series.iter().zip(&shown).any(|(s, sh)| s.style == Style::XMarks && *sh == Shown::Drawn) {
            // Headroom for the marks along the top.
            yr.1 = if self.log_y { yr.1 * (yr.1 / yr.0).powf(0.08) } else { yr.1 + 0.08 * (yr.1 - yr.0) };
        }
        // Log ticks: at least two labelled inside the data, with the digits that tell them apart.
        let xpts = dx.map_or_else(|| ticks::log_points(xr.0, xr.1), |d| ticks::log_axis_points(xr.0, xr.1, d.0, d.1));
        let ypts = dy.map_or_else(|| ticks::log_points(yr.0, yr.1), |d| ticks::log_axis_points(yr.0, yr.1, d.0, d.1));
        let (xd, yd) = (ticks::log_digits(&xpts), ticks::log_digits(&ypts));
        let xf = move |v: &f64| if log_x { ticks::log_sig(*v, xd) } else { ticks::linear(*v, xr.1 - xr.0) };
        let yf = move |v: &f64| if log_y { ticks::log_sig(*v, yd) } else { ticks::linear(*v, yr.1 - yr.0) };
        let ok = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite() && (!log_x || p.0 > 0.0) && (!log_y || p.1 > 0.0);
        let clamp_y = |y: f64| if log_y { y.max(yr.0) } else { y };
        macro_rules! body {
            ($chart:expr) => {{
                let mut chart = $chart;
                chart
                    .configure_mesh()
                    .x_desc(self.x_label.as_str())
                    .y_desc(self.y_label.as_str())
                    .x_labels(TICKS)
                    .y_labels(TICKS)
                    .x_label_formatter(&xf)
                    .y_label_formatter(&yf)
                    .max_light_lines(0)
                    .bold_line_style(GRID)
                    .axis_desc_style(("sans-serif", 15))
                    .draw()
                    .map_err(draw_err)?;
                let plot_h = chart.plotting_area().dim_in_pixel().1.max(1) as f64;
                let frac = |lo: f64, hi: f64| {
                    if log_y {
                        (hi / lo).ln().abs() / (yr.1 / yr.0).ln()
                    } else {
                        (hi - lo).abs() / (yr.1 - yr.0)
                    }
                };
                // Bands and reference lines first, lines next, markers on top.
                for pass in 0..3 {
                    for (i, (s, look)) in self.series.iter().zip(looks).enumerate() {
                        if shown[i] != Shown::Drawn {
                            continue;
                        }
                        let layer = match s.style {
                            Style::Band | Style::HLine | Style::VLine | Style::XMarks => 0,
                            Style::Line | Style::Dashed | Style::LinePoints => 1,
                            Style::Points | Style::ErrorBars => 2,
                        };
                        if layer != pass {
                            continue;
                        }
                        let (c, w) = (look.color, look.width);
                        let pts: Vec<(f64, f64)> = s.points.iter().copied().filter(ok).collect();
                        match s.style {
                            Style::Band => {
                                let kept: Vec<(f64, f64, f64)> = s
                                    .points
                                    .iter()
                                    .zip(&s.upper)
                                    .filter(|(p, u)| ok(p) && ok(&(p.0, **u)))
                                    .map(|(p, u)| (p.0, p.1, *u))
                                    .collect();
                                // A band no wider than a pixel anywhere is not seen: no entry either.
                                let widest = kept.iter().map(|p| frac(p.1, p.2) * plot_h).fold(0.0, f64::max);
                                if widest < 1.0 {
                                    shown[i] = Shown::Hidden;
                                    continue;
                                }
                                let mut poly: Vec<(f64, f64)> = kept.iter().map(|p| (p.0, p.1)).collect();
                                poly.extend(kept.iter().rev().map(|p| (p.0, p.2)));
                                chart
                                    .draw_series(std::iter::once(Polygon::new(poly, c.mix(0.22).filled())))
                                    .map_err(draw_err)?;
                            }
                            Style::HLine | Style::VLine => {
                                let line = match (s.style, s.points.first()) {
                                    (Style::HLine, Some(p)) if p.1.is_finite() => vec![(xr.0, p.1), (xr.1, p.1)],
                                    (Style::VLine, Some(p)) if p.0.is_finite() => vec![(p.0, yr.0), (p.0, yr.1)],
                                    _ => vec![],
                                };
                                chart
                                    .draw_series(DashedLineSeries::new(line, 8, 5, c.stroke_width(1)))
                                    .map_err(draw_err)?;
                            }
                            Style::XMarks => {
                                let marks = s.points.iter().zip(&s.point_labels).filter(|(p, _)| {
                                    p.0.is_finite() && (!log_x || p.0 > 0.0) && p.0 >= xr.0 && p.0 <= xr.1
                                });
                                chart
                                    .draw_series(marks.map(|(p, l)| {
                                        EmptyElement::at((p.0, yr.1))
                                            + PathElement::new(vec![(0, 0), (0, 6)], c.stroke_width(1))
                                            + Text::new(l.clone(), (3, 6), ("sans-serif", 12).into_font().color(&c))
                                    }))
                                    .map_err(draw_err)?;
                            }
                            Style::Line | Style::LinePoints => {
                                chart.draw_series(LineSeries::new(pts.clone(), c.stroke_width(w))).map_err(draw_err)?;
                            }
                            Style::Dashed => {
                                chart
                                    .draw_series(DashedLineSeries::new(pts.clone(), 6, 4, c.stroke_width(w)))
                                    .map_err(draw_err)?;
                            }
                            Style::Points => {}
                            Style::ErrorBars => {
                                let bars = s.points.iter().zip(&s.y_err).filter(|(p, _)| ok(p)).map(|(p, e)| {
                                    ErrorBar::new_vertical(
                                        p.0,
                                        clamp_y(p.1 - e),
                                        p.1,
                                        clamp_y(p.1 + e),
                                        c.stroke_width(1),
                                        8,
                                    )
                                });
                                chart.draw_series(bars).map_err(draw_err)?;
                            }
                        }
                        if let Some(m) = look.marker {
                            with_marker!(m, c, look.radius, |mk| {
                                chart.draw_series(pts.iter().map(|p| mk(*p))).map_err(draw_err)?;
                            });
                        }
                        if s.style != Style::XMarks {
                            let labelled = s.points.iter().zip(&s.point_labels).filter(|(p, _)| ok(p));
                            chart
                                .draw_series(labelled.map(|(p, l)| {
                                    EmptyElement::at(*p)
                                        + Text::new(l.clone(), (7, -16), ("sans-serif", 12).into_font().color(&c))
                                }))
                                .map_err(draw_err)?;
                        }
                    }
                }
            }};
        }
        let mut b = ChartBuilder::on(area);
        b.margin(15).margin_top(25).x_label_area_size(50).y_label_area_size(75);
        let lx = || (xr.0..xr.1).log_scale().with_key_points(xpts.clone());
        let ly = || (yr.0..yr.1).log_scale().with_key_points(ypts.clone());
        match (self.log_x, self.log_y) {
            (false, false) => body!(b.build_cartesian_2d(xr.0..xr.1, yr.0..yr.1).map_err(draw_err)?),
            (true, false) => body!(b.build_cartesian_2d(lx(), yr.0..yr.1).map_err(draw_err)?),
            (false, true) => body!(b.build_cartesian_2d(xr.0..xr.1, ly()).map_err(draw_err)?),
            (true, true) => body!(b.build_cartesian_2d(lx(), ly()).map_err(draw_err)?),
        }
        if no_data {
            no_data_note(area)?;
        }
        Ok(shown)
    }

    /// One entry per series drawn, each sample in the series' own style; a reference
    /// line off the scale gets a text entry that says where it lies; a series not seen
    /// gets none.
    fn draw_legend(&self, area: &DrawingArea<SVGBackend<'_>, Shift>, looks: &[Look], shown: &[Shown]) -> Result<()> {
        let mut y = 40i32;
        for ((s, look), sh) in self.series.iter().zip(looks).zip(shown) {
            match *sh {
                Shown::Hidden => continue,
                Shown::OffScale { above, horizontal } => {
                    let (side, arrow) = match (horizontal, above) {
                        (true, true) => ("above", "\u{2191}"),
                        (true, false) => ("below", "\u{2193}"),
                        (false, true) => ("right of", "\u{2192}"),
                        (false, false) => ("left of", "\u{2190}"),
                    };
                    let font = ("sans-serif", 15).into_font().color(&look.color);
                    area.draw(&Text::new(arrow, (18, y - 9), font)).map_err(draw_err)?;
                    let lines = wrap(&format!("{} (off the scale, {side} the plot)", s.label), 30);
                    for (k, l) in lines.iter().enumerate() {
                        area.draw(&Text::new(l.clone(), (48, y - 7 + 16 * k as i32), ("sans-serif", 13)))
                            .map_err(draw_err)?;
                    }
                    y += 16 * lines.len() as i32 + 10;
                    continue;
                }
                Shown::Drawn => {}
            }
            let c = look.color;
            let (x0, x1, xm) = (8i32, 40i32, 24i32);
            match s.style {
                Style::Line | Style::LinePoints => {
                    area.draw(&PathElement::new(vec![(x0, y), (x1, y)], c.stroke_width(look.width)))
                        .map_err(draw_err)?;
                }
                Style::Dashed | Style::HLine | Style::VLine => {
                    let w = if s.style == Style::Dashed { look.width } else { 1 };
                    for k in 0..3 {
                        let a = x0 + 12 * k;
                        area.draw(&PathElement::new(vec![(a, y), (a + 7, y)], c.stroke_width(w))).map_err(draw_err)?;
                    }
                }
                Style::Band => {
                    area.draw(&Rectangle::new([(x0, y - 7), (x1, y + 7)], c.mix(0.22).filled())).map_err(draw_err)?;
                }
                Style::ErrorBars => {
                    area.draw(&PathElement::new(vec![(xm, y - 8), (xm, y + 8)], c.stroke_width(1)))
                        .map_err(draw_err)?;
                }
                Style::XMarks => {
                    area.draw(&PathElement::new(vec![(x0, y - 6), (x0, y)], c.stroke_width(1))).map_err(draw_err)?;
                    area.draw(&Text::new("abc", (x0 + 3, y - 2), ("sans-serif", 12).into_font().color(&c)))
                        .map_err(draw_err)?;
                }
                Style::Points => {}
            }
            if let Some(m) = look.marker {
                with_marker!(m, c, look.radius, |mk| area.draw(&mk((xm, y))).map_err(draw_err)?);
            }
            let lines = wrap(&s.label, 30);
            for (k, l) in lines.iter().enumerate() {
                area.draw(&Text::new(l.clone(), (48, y - 7 + 16 * k as i32), ("sans-serif", 13))).map_err(draw_err)?;
            }
            y += 16 * lines.len() as i32 + 10;
        }
        Ok(())
    }
}

/// The text "no data to plot" across the middle of `area`.
pub(crate) fn no_data_note(area: &DrawingArea<SVGBackend<'_>, Shift>) -> Result<()> {
    let (w, h) = area.dim_in_pixel();
    area.draw(&Text::new(NO_DATA, (w as i32 / 2 - 70, h as i32 / 2 - 10), ("sans-serif", 20))).map_err(draw_err)
}

/// The note a chart with nothing to plot carries instead of data and legend.
pub const NO_DATA: &str = "no data to plot";

/// `svg` with `prov` as an XML comment after the declaration.
pub(crate) fn with_comment(svg: String, prov: Option<&Provenance>) -> String {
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

/// The text elements of an SVG, in document order (for the unit tests of the charts).
#[cfg(test)]
pub(crate) fn svg_texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| t.split_once('>').and_then(|(_, r)| r.split_once("</text>")))
        .map(|(t, _)| t.trim().to_string())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_legend_entry_per_series_and_no_data_hidden_behind_it() {
        let c = Chart {
            title: "t".into(),
            x_label: "x [m]".into(),
            y_label: "y [-]".into(),
            log_x: false,
            log_y: false,
            series: vec![
                Series::new("alpha line", vec![(0.0, 0.0), (1.0, 1.0)], Style::Line),
                Series::band("the band", vec![(0.0, -0.1, 0.1), (1.0, 0.9, 1.1)]),
                Series::new("points", vec![(0.5, 0.5)], Style::Points),
            ],
        };
        let svg = c.to_svg(None).unwrap();
        let t = svg_texts(&svg);
        for l in ["alpha line", "the band", "points", "x [m]", "y [-]"] {
            assert_eq!(t.iter().filter(|s| s.as_str() == l).count(), 1, "{l}: {t:?}");
        }
    }

    #[test]
    fn error_bars_are_drawn_and_widen_the_axis() {
        let s = Series::new("data", vec![(1.0, 1.0), (2.0, 2.0)], Style::ErrorBars).with_errors(vec![5.0, 0.1]);
        let ext = s.extent();
        assert!(ext.iter().any(|p| p.1 == -4.0) && ext.iter().any(|p| p.1 == 6.0));
        let c = Chart {
            title: "t".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            log_x: false,
            log_y: false,
            series: vec![s],
        };
        let bare =
            Chart { series: vec![Series::new("data", vec![(1.0, 1.0), (2.0, 2.0)], Style::Points)], ..c.clone() };
        // Each bar is three strokes more than the bare markers.
        let lines = |svg: &str| svg.matches("<polyline").count() + svg.matches("<line").count();
        assert!(lines(&c.to_svg(None).unwrap()) >= lines(&bare.to_svg(None).unwrap()) + 2);
    }

    #[test]
    fn markers_cycle_and_labels_wrap() {
        let c = Chart {
            title: "t".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            log_x: true,
            log_y: true,
            series: vec![
                Series::new("a", vec![(1.0, 1.0)], Style::LinePoints),
                Series::new("b", vec![(2.0, 2.0)], Style::LinePoints),
                Series::new("ref", vec![(2.0, 2.0)], Style::Line),
                Series::new("flag", vec![(2.0, 2.0)], Style::Points).with_marker(Marker::Ring),
            ],
        };
        let looks = c.looks();
        let m: Vec<_> = looks.iter().map(|l| l.marker).collect();
        assert_eq!(m, vec![Some(Marker::Circle), Some(Marker::Triangle), None, Some(Marker::Ring)]);
        // Earlier lines are wider and earlier markers larger, so coinciding series all show.
        assert!(looks[0].width > looks[1].width && looks[0].radius > looks[1].radius);
        assert_eq!(wrap("a b c", 3), vec!["a b", "c"]);
        assert_eq!(wrap("averyverylongword", 3), vec!["averyverylongword"]);
    }
}
