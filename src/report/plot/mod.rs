//! Line and scatter charts written as SVG, with a font embedded in the binary.
//!
//! `plotters` needs a font to lay out text even for SVG. A fresh machine may have no
//! system fonts, so DejaVu Sans (Bitstream Vera licence, `assets/fonts/`) is compiled in
//! and registered once. Titles and legend labels are wrapped to the picture's width with
//! that font's metrics, and the legend sits below the plot, where it hides no data.

mod layout;
pub mod palette;
mod render;

use std::path::Path;
use std::sync::Once;

use crate::{Error, Result};
use plotters::style::FontStyle;

pub use layout::{text_width, tick_label, wrap};

static FONT_BYTES: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

fn ensure_font() {
    REGISTER.call_once(|| {
        // The bytes are a valid TTF checked by the test below; a failure would only
        // make text disappear, never corrupt a chart.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT_BYTES);
    });
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SeriesStyle {
    /// Straight segments between consecutive points.
    Line,
    /// A dot at each point.
    Points,
    /// A cross at each point (reference values such as the seed study's).
    Cross,
}

/// One named data series of a chart.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// (x, y) points in chart units.
    pub points: Vec<(f64, f64)>,
    /// Line or points.
    pub style: SeriesStyle,
    /// Draw in the colour of series `k` instead of its own (markers that belong to a
    /// line); `None`: its own.
    pub colour_of: Option<usize>,
    /// An explicit colour (a value scale such as speed); wins over `colour_of`.
    pub colour: Option<(u8, u8, u8)>,
}

impl Series {
    fn new(label: impl Into<String>, points: Vec<(f64, f64)>, style: SeriesStyle) -> Self {
        Self {
            label: label.into(),
            points,
            style,
            colour_of: None,
            colour: None,
        }
    }

    /// A line series.
    pub fn line(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self::new(label, points, SeriesStyle::Line)
    }

    /// A point (scatter) series.
    pub fn points(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self::new(label, points, SeriesStyle::Points)
    }

    /// A series of cross markers (reference values).
    pub fn crosses(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self::new(label, points, SeriesStyle::Cross)
    }

    /// Drawn in the colour of series `k`; with an empty label it has no legend entry.
    pub fn coloured_as(mut self, k: usize) -> Self {
        self.colour_of = Some(k);
        self
    }

    /// Drawn in this colour (builder style).
    pub fn in_colour(mut self, rgb: (u8, u8, u8)) -> Self {
        self.colour = Some(rgb);
        self
    }

    /// Horizontal reference lines at each `y` across `x0..x1`, one legend entry.
    pub fn levels(label: impl Into<String>, ys: &[f64], (x0, x1): (f64, f64)) -> Self {
        let mut points = Vec::with_capacity(3 * ys.len());
        for &y in ys {
            if !points.is_empty() {
                points.push((f64::NAN, f64::NAN));
            }
            points.extend([(x0, y), (x1, y)]);
        }
        Self::line(label, points)
    }
}

/// SVG dash patterns (`stroke-dasharray`, px) of line series 0, 1, …: solid first, then
/// patterns distinct in length and rhythm, so that a later line drawn over an identical
/// earlier one leaves gaps through which the earlier one shows.
const DASHES: [&str; 8] = [
    "",
    "9 4",
    "2 3",
    "13 3 3 3",
    "5 5",
    "16 6",
    "2 7",
    "9 3 2 3 2 3",
];

/// Two line series coincide when their x agree and their y differ by at most this
/// fraction of the chart's y range (about two pixels at the default size).
pub const COINCIDE_FRACTION: f64 = 0.005;

/// Dash pattern of line series `k`.
fn series_dash(k: usize) -> &'static str {
    DASHES[k % DASHES.len()]
}

/// Opacity that tags the strokes of line series `k` in the SVG, so that its dash
/// pattern can be written in afterwards (plotters' SVG backend has no dash attribute).
fn dash_tag(k: usize) -> f64 {
    1.0 - 1e-6 * (k + 1) as f64
}

/// Whether two point lists coincide within `tol` in y (and 1e-9 relative in x).
fn coincide(a: &[(f64, f64)], b: &[(f64, f64)], tol: f64) -> bool {
    a.len() == b.len()
        && !a.is_empty()
        && a.iter().zip(b).all(|(p, q)| {
            let same =
                |u: f64, v: f64, t: f64| (u.is_nan() && v.is_nan()) || (u - v).abs() <= t || u == v;
            same(p.0, q.0, 1e-9 * p.0.abs().max(q.0.abs())) && same(p.1, q.1, tol)
        })
}

/// A 2-D chart: title, axis labels (with units) and series.
#[derive(Debug, Clone)]
pub struct Chart {
    /// Title drawn above the plot (wrapped to the picture's width); detail belongs in the
    /// figure's caption.
    pub title: String,
    /// x-axis label, including the unit, e.g. `time [s]`.
    pub x_label: String,
    /// y-axis label, including the unit.
    pub y_label: String,
    /// Data series.
    pub series: Vec<Series>,
    /// Same scale on both axes (profiles, geometry).
    pub equal_aspect: bool,
    /// Pixel size of the plot (width, height) without the title and legend bands.
    pub size: (u32, u32),
    /// Fixed y-axis range (data outside is clipped); automatic when `None`.
    pub y_range: Option<(f64, f64)>,
    /// Fixed x-axis range; automatic when `None`.
    pub x_range: Option<(f64, f64)>,
    /// Logarithmic x axis (only positive x are drawn).
    pub x_log: bool,
    /// Logarithmic y axis (only positive y are drawn).
    pub y_log: bool,
    /// Draw every line series with its own dash pattern and say in the legend which
    /// ones coincide (charts with many similar curves, e.g. eight wheel loads).
    pub distinguish: bool,
}

impl Chart {
    /// A new empty chart of the default size (900 x 560 px plot).
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series: Vec::new(),
            equal_aspect: false,
            size: (900, 560),
            y_range: None,
            x_range: None,
            x_log: false,
            y_log: false,
            distinguish: false,
        }
    }

    /// Turn on dash patterns per line series and the coincidence notes (builder style).
    pub fn distinguishable(mut self) -> Self {
        self.distinguish = true;
        self
    }

    /// Logarithmic axes (builder style).
    pub fn log_log(mut self) -> Self {
        self.x_log = true;
        self.y_log = true;
        self
    }

    /// For each series, the index of the first earlier line series it coincides with
    /// (within `COINCIDE_FRACTION` of the y range `span`), computed from the data.
    pub fn coincident_with(&self, span: f64) -> Vec<Option<usize>> {
        let tol = COINCIDE_FRACTION * span.abs();
        let lines: Vec<bool> = self
            .series
            .iter()
            .map(|s| s.style == SeriesStyle::Line)
            .collect();
        let mut out: Vec<Option<usize>> = vec![None; self.series.len()];
        for j in 0..self.series.len() {
            if !lines[j] {
                continue;
            }
            out[j] = (0..j).find(|&i| {
                lines[i]
                    && out[i].is_none()
                    && coincide(&self.series[i].points, &self.series[j].points, tol)
            });
        }
        out
    }

    /// Add a series (builder style).
    pub fn with(mut self, s: Series) -> Self {
        self.series.push(s);
        self
    }

    /// Whether a point can be drawn on this chart's axes.
    fn drawable(&self, (x, y): (f64, f64)) -> bool {
        x.is_finite() && y.is_finite() && (!self.x_log || x > 0.0) && (!self.y_log || y > 0.0)
    }

    /// Axis ranges: the data padded by 5 % (a factor on a logarithmic axis), or the fixed
    /// ranges; with `equal_aspect` the shorter side widened to the same scale.
    fn bounds(&self) -> Result<((f64, f64), (f64, f64))> {
        let mut xmin = f64::INFINITY;
        let mut xmax = f64::NEG_INFINITY;
        let mut ymin = f64::INFINITY;
        let mut ymax = f64::NEG_INFINITY;
        for s in &self.series {
            for &p in &s.points {
                if self.drawable(p) {
                    xmin = xmin.min(p.0);
                    xmax = xmax.max(p.0);
                    ymin = ymin.min(p.1);
                    ymax = ymax.max(p.1);
                }
            }
        }
        if !xmin.is_finite() {
            return Err(Error::analysis(
                format!("chart `{}`", self.title),
                "no finite data",
            ));
        }
        let pad = |lo: f64, hi: f64, log: bool| {
            if log {
                let f = if hi > lo { (hi / lo).powf(0.05) } else { 2.0 };
                return (lo / f, hi * f);
            }
            let span = (hi - lo).abs();
            let p = if span > 0.0 {
                0.05 * span
            } else {
                0.5 * lo.abs().max(1e-12)
            };
            (lo - p, hi + p)
        };
        let (mut x, mut y) = (pad(xmin, xmax, self.x_log), pad(ymin, ymax, self.y_log));
        if let Some(r) = self.y_range {
            y = r;
        }
        if let Some(r) = self.x_range {
            x = r;
        }
        if self.equal_aspect && !self.x_log && !self.y_log {
            let (w, h) = (self.size.0 as f64 - 120.0, self.size.1 as f64 - 80.0);
            let sx = (x.1 - x.0) / w;
            let sy = (y.1 - y.0) / h;
            if sx > sy {
                let c = 0.5 * (y.0 + y.1);
                let half = 0.5 * sx * h;
                y = (c - half, c + half);
            } else {
                let c = 0.5 * (x.0 + x.1);
                let half = 0.5 * sy * w;
                x = (c - half, c + half);
            }
        }
        Ok((x, y))
    }

    /// Render the chart to an SVG string.
    pub fn to_svg(&self) -> Result<String> {
        render::svg(self)
    }

    /// Render and write the chart to `path` (SVG).
    pub fn write_svg(&self, path: &Path) -> Result<()> {
        let svg = self.to_svg()?;
        std::fs::write(path, svg).map_err(|e| Error::io(path, e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Catches the blank-chart failure mode of plotters without a font: the axis
    /// labels, title and legend must be present as text in the SVG.
    #[test]
    fn svg_contains_axis_labels_title_and_legend() {
        let c = Chart::new("Free response", "time [s]", "displacement [m]")
            .with(Series::line(
                "detailed",
                vec![(0.0, 0.0), (1.0, 0.5), (2.0, 0.2)],
            ))
            .with(Series::points("seed", vec![(0.5, 0.1)]));
        let svg = c.to_svg().unwrap();
        assert!(svg.contains("time [s]"));
        assert!(svg.contains("displacement [m]"));
        assert!(svg.contains("Free response"));
        assert!(svg.contains("detailed"));
        assert!(svg.contains("<polyline") || svg.contains("<path"));
    }

    /// The stroke attributes of the polylines drawn in `rgb` (hex, upper case).
    fn strokes_of<'a>(svg: &'a str, rgb: &str) -> Vec<&'a str> {
        svg.split("<polyline")
            .skip(1)
            .map(|p| p.split("points=").next().unwrap_or(""))
            .filter(|p| p.contains(&format!("stroke=\"#{rgb}\"")))
            .collect()
    }

    /// Catches coinciding series that hide each other: in a distinguishable chart the
    /// second of two identical curves is dashed (the first solid shows through its gaps)
    /// and the legend says they coincide; a curve that differs by more than the
    /// tolerance gets no such note, and no tag opacity is left in the SVG.
    #[test]
    fn coinciding_series_are_dashed_and_noted() {
        let a: Vec<(f64, f64)> = (0..50)
            .map(|i| (i as f64, (0.2 * i as f64).sin()))
            .collect();
        let b = a.clone();
        // differs by 10 % of the y range at one point only
        let mut c = a.clone();
        c[25].1 += 0.2;
        let chart = Chart::new("loads", "t [s]", "Q [kN]")
            .with(Series::line("wheel 41", a))
            .with(Series::line("wheel 31", b))
            .with(Series::line("wheel 42", c))
            .distinguishable();
        let svg = chart.to_svg().unwrap();
        assert!(svg.contains("wheel 31 = wheel 41 (coincide)"), "no note");
        assert!(!svg.contains("wheel 42 = "), "false coincidence");
        let first = strokes_of(&svg, "0072B2");
        let second = strokes_of(&svg, "D55E00");
        assert!(!first.is_empty() && !second.is_empty());
        assert!(first.iter().all(|p| !p.contains("stroke-dasharray")));
        assert!(second
            .iter()
            .all(|p| p.contains(&format!("stroke-dasharray=\"{}\"", DASHES[1]))));
        assert!(!svg.contains(&format!("opacity=\"{}\"", dash_tag(1))));
        // without the option nothing changes
        let plain = Chart {
            distinguish: false,
            ..chart
        }
        .to_svg()
        .unwrap();
        assert!(!plain.contains("stroke-dasharray") && !plain.contains("(coincide)"));
    }

    /// Catches reference levels joined into one zig-zag: two levels are two separate
    /// horizontal polylines under one legend entry.
    #[test]
    fn levels_are_separate_horizontal_lines() {
        let chart = Chart::new("x", "t [s]", "z [m]")
            .with(Series::line("data", vec![(0.0, 0.0), (1.0, 1.0)]))
            .with(Series::levels("seed", &[0.2, 0.8], (0.0, 1.0)));
        let svg = chart.to_svg().unwrap();
        let lines = strokes_of(&svg, "D55E00");
        // two levels plus the legend sample
        assert_eq!(lines.len(), 3, "{lines:?}");
        assert_eq!(svg.matches("seed").count(), 1, "one legend entry");
    }

    /// Every `<text>` of an SVG written by plotters: its left and right edge [px]
    /// (measured with the embedded font at the size plotters laid it out with) and its
    /// content; rotated text (the y-axis label) is left out.
    fn text_extents(svg: &str) -> Vec<(f64, f64, String)> {
        let attr = |tag: &str, name: &str| -> Option<String> {
            let i = tag.find(&format!(" {name}=\""))? + name.len() + 3;
            Some(tag[i..].split('"').next()?.to_string())
        };
        svg.split("<text")
            .skip(1)
            .filter_map(|t| {
                let (tag, rest) = t.split_once('>')?;
                if tag.contains("rotate(") {
                    return None;
                }
                let content = rest.split("</text>").next()?.trim().to_string();
                let x: f64 = attr(tag, "x")?.parse().ok()?;
                let size: f64 = attr(tag, "font-size")?.parse().ok()?;
                let w = f64::from(text_width(&content, (size * 1.24).round() as u32));
                let (l, r) = match attr(tag, "text-anchor")?.as_str() {
                    "middle" => (x - w / 2.0, x + w / 2.0),
                    "end" => (x - w, x),
                    _ => (x, x + w),
                };
                Some((l, r, content))
            })
            .collect()
    }

    /// Catches titles and legend labels cut at the picture's edges (a title wider than
    /// the chart is wrapped, a long legend label too) and a legend drawn over the data
    /// (it sits below the plot: every legend text is lower than the plot's bottom).
    #[test]
    fn no_text_leaves_the_picture() {
        let long = "Wheel loads against time, bogie twist at 0.1 m/s (tare; ramp ends at 0.0792 s, settled value = mean over the last 0.857 s) — axis cut at 2·Q0 = 53.1 kN: quasi-static peaks at 80.3 kN";
        let mut chart = Chart::new(long, "time [s]", "wheel load [kN]").distinguishable();
        for k in 0..9 {
            chart = chart.with(Series::line(
                format!(
                    "wheel {k}: {}",
                    "a long legend label that explains the curve ".repeat(1 + k % 3)
                ),
                (0..20).map(|i| (i as f64, (i * k) as f64)).collect(),
            ));
        }
        let svg = chart.to_svg().unwrap();
        let width: f64 = svg
            .split("width=\"")
            .nth(1)
            .unwrap()
            .split('"')
            .next()
            .unwrap()
            .parse()
            .unwrap();
        let texts = text_extents(&svg);
        assert!(texts.len() > 20, "{}", texts.len());
        for (l, r, t) in &texts {
            assert!(
                *l >= 0.0 && *r <= width,
                "{t}: {l:.0}..{r:.0} outside 0..{width}"
            );
        }
        // the title is on several lines, every word kept
        let title_words: usize = texts
            .iter()
            .filter(|(_, _, t)| long.contains(t.as_str()) && t.len() > 3)
            .map(|(_, _, t)| t.split_whitespace().count())
            .sum();
        assert_eq!(title_words, long.split_whitespace().count());
        // the legend below the plot: its labels lie below the x-axis label
        let y_of = |needle: &str| -> f64 {
            let t = svg
                .split("<text")
                .find(|t| {
                    t.split_once('>')
                        .is_some_and(|(_, c)| c.trim().starts_with(needle))
                })
                .unwrap();
            t.split(" y=\"")
                .nth(1)
                .unwrap()
                .split('"')
                .next()
                .unwrap()
                .parse()
                .unwrap()
        };
        assert!(y_of("wheel 0:") > y_of("time [s]"));
    }

    /// A chart without finite data is an error, not an empty picture.
    #[test]
    fn empty_chart_is_an_error() {
        let c = Chart::new("t", "x", "y").with(Series::line("nan", vec![(f64::NAN, 1.0)]));
        assert!(c.to_svg().is_err());
    }
}
