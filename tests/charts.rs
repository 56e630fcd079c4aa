//! The charts a person reads: axes fitted to the data, log ticks over the data, bands
//! seen or left out of the legend, histogram bars inside the frame, no legend without
//! data. Each test renders through the library and reads the SVG text back.

use jkrdem::report::bars::histogram_svg;
use jkrdem::report::chart::{Chart, Series, Style, NO_DATA};

/// Write `svg` under `$JKRDEM_CHART_DUMP/name` when that is set (to look at by eye).
fn dump(name: &str, svg: &str) {
    if let Ok(d) = std::env::var("JKRDEM_CHART_DUMP") {
        std::fs::write(std::path::Path::new(&d).join(name), svg).unwrap();
    }
}

/// The number in attribute `name="..."` of the element text `tag`.
fn attr(tag: &str, name: &str) -> Option<f64> {
    let key = format!(" {name}=\"");
    let i = tag.find(&key)? + key.len();
    tag[i..].split('"').next()?.parse().ok()
}

/// An SVG read back: the plot frame (from the two axis lines), texts with their
/// anchor point, circles and rectangles.
struct Read {
    /// Left, right, top, bottom of the plot area [px].
    frame: (f64, f64, f64, f64),
    texts: Vec<(f64, f64, String)>,
    circles: Vec<(f64, f64)>,
    rects: Vec<(f64, f64, f64, f64)>,
}

fn read(svg: &str) -> Read {
    let mut texts = vec![];
    for t in svg.split("<text").skip(1) {
        let (tag, rest) = t.split_once('>').unwrap();
        let body = rest.split("</text>").next().unwrap().trim().to_string();
        texts.push((attr(tag, "x").unwrap(), attr(tag, "y").unwrap(), body));
    }
    let mut circles = vec![];
    for t in svg.split("<circle").skip(1) {
        let tag = t.split('>').next().unwrap();
        circles.push((attr(tag, "cx").unwrap(), attr(tag, "cy").unwrap()));
    }
    let mut rects = vec![];
    for t in svg.split("<rect").skip(1) {
        let tag = t.split('>').next().unwrap();
        let v = |n| attr(tag, n).unwrap();
        rects.push((v("x"), v("y"), v("width"), v("height")));
    }
    // The axes: the longest black vertical and horizontal two-point lines.
    let (mut yaxis, mut xaxis) = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0));
    for t in svg.split("<polyline").skip(1) {
        let tag = t.split('>').next().unwrap();
        if !tag.contains("stroke=\"#000000\"") {
            continue;
        }
        let pts: Vec<(f64, f64)> = tag
            .split("points=\"")
            .nth(1)
            .unwrap()
            .split('"')
            .next()
            .unwrap()
            .split_whitespace()
            .map(|p| {
                let (a, b) = p.split_once(',').unwrap();
                (a.parse().unwrap(), b.parse().unwrap())
            })
            .collect();
        if let [a, b] = pts[..] {
            if a.0 == b.0 && (b.1 - a.1).abs() > (yaxis.2 - yaxis.1) {
                yaxis = (a.0, a.1.min(b.1), a.1.max(b.1));
            }
            if a.1 == b.1 && (b.0 - a.0).abs() > (xaxis.2 - xaxis.1) {
                xaxis = (a.1, a.0.min(b.0), a.0.max(b.0));
            }
        }
    }
    Read { frame: (xaxis.1, xaxis.2, yaxis.1, yaxis.2), texts, circles, rects }
}

impl Read {
    /// Numeric tick labels of the y axis (left of the frame) as (value, pixel y).
    fn y_ticks(&self) -> Vec<(f64, f64)> {
        let (l, _, t, b) = self.frame;
        let on = self.texts.iter().filter(|(x, y, _)| *x < l && *y >= t - 1.0 && *y <= b + 1.0);
        on.filter_map(|(_, y, s)| s.parse::<f64>().ok().map(|v| (v, *y))).collect()
    }

    /// Numeric tick labels of the x axis (below the frame) as (value, pixel x).
    fn x_ticks(&self) -> Vec<(f64, f64)> {
        let (l, r, _, b) = self.frame;
        let on = self.texts.iter().filter(|(x, y, _)| *y > b && *y < b + 30.0 && *x >= l - 1.0 && *x <= r + 1.0);
        on.filter_map(|(_, x, s)| s.parse::<f64>().ok().map(|v| (v, *x))).collect()
    }

    /// The values at the top and bottom of a linear y axis, from two tick labels.
    fn y_axis_range(&self) -> (f64, f64) {
        let t = self.y_ticks();
        assert!(t.len() >= 2, "y tick labels: {t:?}");
        let (a, b) = (t[0], t[t.len() - 1]);
        let per_px = (b.0 - a.0) / (b.1 - a.1);
        let at = |py: f64| a.0 + (py - a.1) * per_px;
        (at(self.frame.3), at(self.frame.2))
    }

    /// Whether the legend panel (right of the plot), its lines joined, reads `s`.
    fn legend_has(&self, s: &str) -> bool {
        self.legend().join(" ").contains(s)
    }

    /// Texts right of the plot.
    fn legend(&self) -> Vec<&str> {
        self.texts.iter().filter(|(x, _, _)| *x > self.frame.1).map(|t| t.2.as_str()).collect()
    }
}

/// The shipped loose adhesion sweep (docs/figures/adhesion_sweep_loose/runs.csv):
/// (Ad, packing fraction, coordination number) per deposition.
fn loose_runs() -> Vec<(f64, f64, f64)> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/figures/adhesion_sweep_loose/runs.csv");
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| head.iter().position(|h| *h == n).unwrap();
    let (a, p, z) = (col("adhesion_number"), col("packing_fraction"), col("coordination_number"));
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[a].parse().unwrap(), f[p].parse().unwrap(), f[z].parse().unwrap())
        })
        .collect()
}

/// Every deposition, the mean with a 95% interval (t, 2 dof) per Ad, and the two
/// literature lines: the series the adhesion sweep draws.
fn sweep_chart(runs: &[(f64, f64)], refs: [(&str, f64); 2]) -> (Chart, (f64, f64)) {
    let mut ads: Vec<f64> = runs.iter().map(|r| r.0).collect();
    ads.dedup();
    let (mut means, mut errs) = (vec![], vec![]);
    for a in &ads {
        let v: Vec<f64> = runs.iter().filter(|r| r.0 == *a).map(|r| r.1).collect();
        let n = v.len() as f64;
        let m = v.iter().sum::<f64>() / n;
        let sd = (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        means.push((*a, m));
        errs.push(4.303 * sd / n.sqrt());
    }
    let lo = means.iter().zip(&errs).map(|(m, e)| m.1 - e).chain(runs.iter().map(|r| r.1)).fold(f64::MAX, f64::min);
    let hi = means.iter().zip(&errs).map(|(m, e)| m.1 + e).chain(runs.iter().map(|r| r.1)).fold(f64::MIN, f64::max);
    let chart = Chart {
        title: "loose sweep".into(),
        x_label: "adhesion number Ad [-]".into(),
        y_label: "y [-]".into(),
        log_x: true,
        log_y: false,
        series: vec![
            Series::new("each deposition", runs.to_vec(), Style::Points),
            Series::new("mean", means, Style::ErrorBars).with_errors(errs),
            Series::hline(refs[0].0, refs[0].1),
            Series::hline(refs[1].0, refs[1].1),
        ],
    };
    (chart, (lo, hi))
}

/// The phi(Ad) and Z(Ad) charts of the shipped loose sweep: the data's range covers at
/// least half of the plot height (the shipped figure drawn before the fit used a sixth:
/// random close packing at 0.64 set the axis); the far line is named off the scale, the
/// near one drawn; the log x axis labels its three Ad values.
#[test]
fn loose_sweep_charts_fit_their_data() {
    let runs = loose_runs();
    assert_eq!(runs.len(), 9);
    let cases = [
        ("phi", runs.iter().map(|r| (r.0, r.1)).collect::<Vec<_>>(), [("rcp 0.64", 0.64), ("loosest 0.135", 0.135)]),
        ("z", runs.iter().map(|r| (r.0, r.2)).collect(), [("rcp Z = 6", 6.0), ("loosest Z = 2.11", 2.11)]),
    ];
    for (name, data, refs) in cases {
        let (chart, (lo, hi)) = sweep_chart(&data, refs);
        let svg = chart.to_svg(None).unwrap();
        dump(&format!("loose_{name}.svg"), &svg);
        let r = read(&svg);
        let (bottom, top) = r.y_axis_range();
        let share = (hi - lo) / (top - bottom);
        assert!(share >= 0.5, "{name}: data {lo}..{hi} use {share:.2} of the axis {bottom}..{top}");
        assert!(r.legend_has(&format!("{} (off the scale, above the plot)", refs[0].0)), "{name}: {:?}", r.legend());
        assert!(r.legend().contains(&refs[1].0), "{name}: {:?}", r.legend());
        let (l, rt, t, b) = r.frame;
        let marks: Vec<_> = r.circles.iter().filter(|c| c.0 < rt).collect();
        assert_eq!(marks.len(), 12, "{name}: nine runs and three means");
        assert!(marks.iter().all(|c| c.0 > l && c.1 > t && c.1 < b), "{name}: markers inside the frame");
        let xt: Vec<f64> = r.x_ticks().iter().map(|t| t.0).collect();
        for ad in [100.0, 1000.0] {
            assert!(xt.contains(&ad), "{name}: x ticks {xt:?}");
        }
    }
}

/// Log axes over narrow data label at least two ticks inside the data, on both axes,
/// and the labels differ.
#[test]
fn log_axes_label_two_ticks_inside_narrow_data() {
    let c = Chart::log_log(
        "narrow",
        "x [-]",
        "y [-]",
        vec![Series::new("d", vec![(110.0, 1.05), (150.0, 1.07), (190.0, 1.08)], Style::LinePoints)],
    );
    let svg = c.to_svg(None).unwrap();
    dump("narrow_log.svg", &svg);
    let r = read(&svg);
    let xs: Vec<f64> = r.x_ticks().iter().map(|t| t.0).filter(|v| (110.0..=190.0).contains(v)).collect();
    let ys: Vec<f64> = r.y_ticks().iter().map(|t| t.0).filter(|v| (1.05..=1.08).contains(v)).collect();
    assert!(xs.len() >= 2, "x ticks {:?}", r.x_ticks());
    assert!(ys.len() >= 2, "y ticks {:?}", r.y_ticks());
    let mut labels: Vec<String> = r.y_ticks().iter().map(|t| t.0.to_string()).collect();
    let n = labels.len();
    labels.dedup();
    assert_eq!(labels.len(), n, "{labels:?}");
}

fn band_chart(half_width: f64) -> Chart {
    Chart {
        title: "band".into(),
        x_label: "x [-]".into(),
        y_label: "y [-]".into(),
        log_x: false,
        log_y: false,
        series: vec![
            Series::new("line", vec![(0.0, 0.0), (1.0, 1.0)], Style::Line),
            Series::band(
                "the band",
                vec![(0.0, 0.5 - half_width, 0.5 + half_width), (1.0, 0.5 - half_width, 0.5 + half_width)],
            ),
        ],
    }
}

/// A band narrower than a pixel is left out of the legend (and not drawn); a band a
/// few pixels wide is drawn and named.
#[test]
fn bands_narrower_than_a_pixel_are_left_out_of_the_legend() {
    let thin = band_chart(1e-5).to_svg(None).unwrap();
    let wide = band_chart(0.02).to_svg(None).unwrap();
    dump("band_thin.svg", &thin);
    dump("band_wide.svg", &wide);
    let (t, w) = (read(&thin), read(&wide));
    assert!(t.legend_has("line") && !t.legend_has("the band"), "{:?}", t.legend());
    assert!(w.legend_has("line") && w.legend_has("the band"), "{:?}", w.legend());
    assert_eq!(thin.matches("<polygon").count(), 0);
    assert!(wide.matches("<polygon").count() >= 1);
}

/// The last (and first) bar of a histogram lie inside the frame, with room to spare.
#[test]
fn histogram_end_bars_lie_inside_the_frame() {
    let edges: Vec<f64> = (0..=30).map(|k| 0.41 + 0.0016 * k as f64).collect();
    let fractions: Vec<f64> = (0..30).map(|k| if k % 3 == 0 { 0.05 } else { 0.025 }).collect();
    let svg = histogram_svg("h", "phi [-]", "fraction [-]", &edges, &fractions, None).unwrap();
    dump("histogram.svg", &svg);
    let r = read(&svg);
    let bars: Vec<_> = r.rects.iter().filter(|b| b.3 > 0.0 && b.2 < 100.0).collect();
    assert_eq!(bars.len(), 30);
    let right = bars.iter().map(|b| b.0 + b.2).fold(f64::MIN, f64::max);
    let left = bars.iter().map(|b| b.0).fold(f64::MAX, f64::min);
    assert!(right < r.frame.1 - 2.0 && left > r.frame.0 + 2.0, "bars {left}..{right}, frame {:?}", r.frame);
}

/// A chart without data draws the note and no legend entry, even for its reference
/// lines; a histogram without data draws the note and no bar; a series with nothing
/// visible (a line of one point) gets no entry beside drawn ones.
#[test]
fn no_data_draws_a_note_and_no_legend() {
    let empty = Chart {
        title: "empty".into(),
        x_label: "x [-]".into(),
        y_label: "y [-]".into(),
        log_x: false,
        log_y: true,
        series: vec![
            Series::new("restitution", vec![], Style::LinePoints),
            Series::new("negative on a log axis", vec![(1.0, -1.0)], Style::Points),
            Series::hline("Hertz limit", 0.9),
        ],
    };
    let svg = empty.to_svg(None).unwrap();
    dump("empty.svg", &svg);
    let r = read(&svg);
    assert!(svg.contains(NO_DATA));
    assert!(r.legend().is_empty(), "{:?}", r.legend());
    let h = histogram_svg("h", "x [-]", "fraction [-]", &[], &[], None).unwrap();
    assert!(h.contains(NO_DATA));
    let h = histogram_svg("h", "x [-]", "fraction [-]", &[0.0, 1.0], &[0.0], None).unwrap();
    assert!(h.contains(NO_DATA) && read(&h).rects.len() == 1, "only the background");
    let one = Chart {
        series: vec![
            Series::new("a line of one point", vec![(1.0, 1.0)], Style::Line),
            Series::new("points", vec![(1.0, 1.0), (2.0, 3.0)], Style::Points),
        ],
        log_y: false,
        ..empty
    };
    let svg = one.to_svg(None).unwrap();
    let r = read(&svg);
    assert!(!svg.contains(NO_DATA));
    assert_eq!(r.legend(), vec!["points"]);
}
