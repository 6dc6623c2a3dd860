//! Drawing a [`Chart`] as SVG with plotters: a title band (wrapped lines), the plot, and a
//! legend band below the plot, so that neither title nor legend can cover or leave the
//! picture.

use crate::{Error, Result};
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::layout::{text_width, tick_label, wrap};
use super::palette::series_colour;
use super::{dash_tag, ensure_font, series_dash, Chart, SeriesStyle};

/// Margin around the plot and the bands [px].
const MARGIN: u32 = 15;
/// Font size of the title (plotters' size; SVG `font-size` is this / 1.24).
const TITLE_SIZE: u32 = 22;
/// Height of one title line [px].
const TITLE_LINE: u32 = 26;
/// Font size of legend labels.
const LEGEND_SIZE: u32 = 14;
/// Height of one legend line [px].
const LEGEND_LINE: u32 = 18;
/// Width of a legend entry's sample (line or marker) and its gap to the label [px].
const SAMPLE: u32 = 40;
/// Share of the available width that wrapped text may fill: the browser may render
/// `sans-serif` with a font up to about a tenth wider than the embedded one measured here.
const FILL: f64 = 0.88;

fn err<E: std::fmt::Debug>(e: E) -> Error {
    Error::analysis("chart rendering", format!("{e:?}"))
}

/// One legend entry: its label's lines, how its series is drawn, its colour.
struct Entry {
    lines: Vec<String>,
    style: SeriesStyle,
    colour: RGBAColor,
}

/// Where the legend entries go: (x, y) of each entry's top left in the legend band, and
/// the band's height.
fn legend_layout(entries: &mut [Entry], width: u32) -> (Vec<(i32, i32)>, u32) {
    if entries.is_empty() {
        return (Vec::new(), MARGIN);
    }
    let avail = width.saturating_sub(2 * MARGIN);
    let limit = ((f64::from(avail) * FILL) as u32).saturating_sub(SAMPLE);
    let natural = entries
        .iter()
        .map(|e| SAMPLE + 16 + text_width(&e.lines.join(" "), LEGEND_SIZE))
        .max()
        .unwrap_or(SAMPLE);
    let ncols = (avail / natural.max(1)).clamp(1, 4) as usize;
    if ncols == 1 {
        for e in entries.iter_mut() {
            e.lines = wrap(&e.lines.join(" "), LEGEND_SIZE, limit);
        }
    }
    let col_w = avail / ncols as u32;
    let mut pos = Vec::with_capacity(entries.len());
    let mut y = 6u32;
    for row in entries.chunks(ncols) {
        for (c, _) in row.iter().enumerate() {
            pos.push(((MARGIN + c as u32 * col_w) as i32, y as i32));
        }
        y += row.iter().map(|e| e.lines.len() as u32).max().unwrap_or(1) * LEGEND_LINE + 2;
    }
    (pos, y + MARGIN)
}

/// Render `chart` to an SVG string.
pub fn svg(chart: &Chart) -> Result<String> {
    ensure_font();
    let ((x0, x1), (y0, y1)) = chart.bounds()?;
    let width = chart.size.0;
    let title_lines = if chart.title.trim().is_empty() {
        Vec::new()
    } else {
        let limit = (f64::from(width.saturating_sub(2 * MARGIN)) * FILL) as u32;
        wrap(&chart.title, TITLE_SIZE, limit)
    };
    let title_h = MARGIN + TITLE_LINE * title_lines.len() as u32;
    // each series' colour (dash-tagged) and legend label
    let same = if chart.distinguish {
        chart.coincident_with(y1 - y0)
    } else {
        vec![None; chart.series.len()]
    };
    let mut dashes = Vec::new();
    let mut colours = Vec::with_capacity(chart.series.len());
    let mut entries = Vec::new();
    for (k, s) in chart.series.iter().enumerate() {
        let mut colour = match s.colour {
            Some((r, g, b)) => RGBColor(r, g, b).into(),
            None => series_colour(s.colour_of.unwrap_or(k)),
        };
        if chart.distinguish && s.style == SeriesStyle::Line && !series_dash(k).is_empty() {
            colour.3 = dash_tag(k);
            dashes.push((k, series_dash(k)));
        }
        colours.push(colour);
        let label = match same[k] {
            Some(i) => {
                // the earlier series by its short name (before any ` (` or `:`)
                let other = &chart.series[i].label;
                let short = other.split([':', '(']).next().unwrap_or(other).trim();
                format!("{} = {short} (coincide)", s.label)
            }
            None => s.label.clone(),
        };
        if !label.is_empty() {
            entries.push(Entry {
                lines: vec![label],
                style: s.style,
                colour,
            });
        }
    }
    let (legend_pos, legend_h) = legend_layout(&mut entries, width);
    let height = title_h + chart.size.1 + legend_h;
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let (top, rest) = root.split_vertically(title_h);
        let (plot, bottom) = rest.split_vertically(chart.size.1);
        let style = ("sans-serif", TITLE_SIZE)
            .into_font()
            .color(&BLACK)
            .pos(Pos::new(HPos::Center, VPos::Top));
        for (i, line) in title_lines.iter().enumerate() {
            let y = MARGIN as i32 + (TITLE_LINE * i as u32) as i32 - 4;
            top.draw_text(line, &style, ((width / 2) as i32, y))
                .map_err(err)?;
        }
        let ranges = ((x0, x1), (y0, y1));
        match (chart.x_log, chart.y_log) {
            (false, false) => draw_plot(&plot, chart, x0..x1, y0..y1, ranges, &colours)?,
            (true, false) => {
                draw_plot(&plot, chart, (x0..x1).log_scale(), y0..y1, ranges, &colours)?
            }
            (false, true) => {
                draw_plot(&plot, chart, x0..x1, (y0..y1).log_scale(), ranges, &colours)?
            }
            (true, true) => draw_plot(
                &plot,
                chart,
                (x0..x1).log_scale(),
                (y0..y1).log_scale(),
                ranges,
                &colours,
            )?,
        }
        draw_legend(&bottom, &entries, &legend_pos)?;
        root.present().map_err(err)?;
    }
    for (k, dash) in dashes {
        buf = buf.replace(
            &format!("opacity=\"{}\"", dash_tag(k)),
            &format!("opacity=\"1\" stroke-dasharray=\"{dash}\""),
        );
    }
    Ok(buf)
}

/// The axes, mesh and series of `chart` on `area`.
fn draw_plot<X, Y>(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    chart: &Chart,
    x_spec: X,
    y_spec: Y,
    ((x0, x1), (y0, y1)): ((f64, f64), (f64, f64)),
    colours: &[RGBAColor],
) -> Result<()>
where
    X: AsRangedCoord<Value = f64>,
    Y: AsRangedCoord<Value = f64>,
    X::CoordDescType: ValueFormatter<f64>,
    Y::CoordDescType: ValueFormatter<f64>,
{
    let mut cc = ChartBuilder::on(area)
        .margin(MARGIN)
        .margin_top(4)
        .x_label_area_size(45)
        .y_label_area_size(75)
        .build_cartesian_2d(x_spec, y_spec)
        .map_err(err)?;
    let (x_span, y_span) = ((x1 - x0).abs(), (y1 - y0).abs());
    let (x_log, y_log) = (chart.x_log, chart.y_log);
    let fx = move |v: &f64| tick_label(*v, if x_log { *v } else { x_span }, x_log);
    let fy = move |v: &f64| tick_label(*v, if y_log { *v } else { y_span }, y_log);
    // light grid lines: a few per step on linear axes; none on a logarithmic one, where
    // plotters draws one per tenth and they crowd into a grey band below each decade
    let light = if x_log || y_log {
        RGBColor(255, 255, 255).mix(0.0)
    } else {
        BLACK.mix(0.06)
    };
    cc.configure_mesh()
        .max_light_lines(4)
        .light_line_style(light)
        .x_desc(chart.x_label.as_str())
        .y_desc(chart.y_label.as_str())
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .draw()
        .map_err(err)?;
    for (s, colour) in chart.series.iter().zip(colours) {
        let colour = *colour;
        // drawable points inside the x range, split into runs at the others (gaps)
        let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
        for &(x, y) in &s.points {
            let inside = chart.drawable((x, y)) && x >= x0.min(x1) && x <= x0.max(x1);
            if inside {
                if let Some(r) = runs.last_mut() {
                    r.push((x, y.clamp(y0.min(y1), y0.max(y1))));
                }
            } else if runs.last().is_some_and(|r| !r.is_empty()) {
                runs.push(Vec::new());
            }
        }
        runs.retain(|r| !r.is_empty());
        match s.style {
            SeriesStyle::Line => {
                cc.draw_series(
                    runs.into_iter()
                        .map(|r| PathElement::new(r, colour.stroke_width(2))),
                )
                .map_err(err)?;
            }
            SeriesStyle::Points => {
                cc.draw_series(
                    runs.concat()
                        .into_iter()
                        .map(|p| Circle::new(p, 3, colour.filled())),
                )
                .map_err(err)?;
            }
            SeriesStyle::Cross => {
                cc.draw_series(
                    runs.concat()
                        .into_iter()
                        .map(|p| Cross::new(p, 6, colour.stroke_width(2))),
                )
                .map_err(err)?;
            }
        }
    }
    Ok(())
}

/// The legend entries at their positions in the legend band.
fn draw_legend(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    entries: &[Entry],
    pos: &[(i32, i32)],
) -> Result<()> {
    let text = ("sans-serif", LEGEND_SIZE)
        .into_font()
        .color(&BLACK)
        .pos(Pos::new(HPos::Left, VPos::Center));
    let half = (LEGEND_LINE / 2) as i32;
    for (e, &(x, y)) in entries.iter().zip(pos) {
        let ym = y + half;
        let c = e.colour;
        match e.style {
            SeriesStyle::Line => area
                .draw(&PathElement::new(
                    vec![(x, ym), (x + 30, ym)],
                    c.stroke_width(2),
                ))
                .map_err(err)?,
            SeriesStyle::Points => area
                .draw(&Circle::new((x + 15, ym), 3, c.filled()))
                .map_err(err)?,
            SeriesStyle::Cross => area
                .draw(&Cross::new((x + 15, ym), 6, c.stroke_width(2)))
                .map_err(err)?,
        }
        for (i, line) in e.lines.iter().enumerate() {
            let yl = ym + (LEGEND_LINE as i32) * i as i32;
            area.draw_text(line, &text, (x + SAMPLE as i32, yl))
                .map_err(err)?;
        }
    }
    Ok(())
}
