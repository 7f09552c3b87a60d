//! SVG plots of a run (plotters): overhead trajectories with x to the right and y up, as in
//! figures 2.2 to 4.6; order parameter; circle-centre spread; estimate errors as in
//! figure 3.4; depth. Each is written only where it applies. Every line is drawn from its
//! series thinned by [`super::decimate`] (minimum and maximum per bucket), so a plot's size
//! is bounded whatever the run's length and log rate; a chart of more than
//! [`decimate::MAX_LINES`] lines draws their maximum and median instead.
//!
//! Made to be read where the report shows them, 32em wide (about 512 px): every plot has the
//! same size `SIZE`, so plots side by side have the same height, and fonts and lines are
//! sized for that scale (plotters writes a font of n px as `font-size` n / 1.24 into the SVG:
//! tick labels of `TICK_FONT` are 19.4 px of a 720 px wide image, 13.8 px on the page). Vehicle k has one colour in every plot ([`super::palette`]); figures of the
//! whole group (order parameter, spread) are drawn in black.

use std::path::{Path, PathBuf};

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::decimate;
use super::palette::vehicle_color;
use crate::metrics::{FormationKind, Recorder, ORDER_THRESHOLD, SPREAD_THRESHOLD};

type PlotResult<T> = Result<T, Box<dyn std::error::Error>>;

/// Every plot's size in px (4:3).
const SIZE: (u32, u32) = (720, 540);
const CAPTION_FONT: u32 = 28;
const DESC_FONT: u32 = 26;
const TICK_FONT: u32 = 24;
const LEGEND_FONT: u32 = 23;
const LINE_WIDTH: u32 = 3;
/// Ticks per axis, at most.
const TICKS: usize = 6;

/// The charts of this module: f64 on both axes, drawn into an SVG.
type Chart<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The mesh of a chart with the fonts above.
fn mesh(chart: &mut Chart, x_desc: &str, y_desc: &str) -> PlotResult<()> {
    chart
        .configure_mesh()
        .x_labels(TICKS)
        .y_labels(TICKS)
        .label_style(("sans-serif", TICK_FONT))
        .axis_desc_style(("sans-serif", DESC_FONT))
        .x_desc(x_desc)
        .y_desc(y_desc)
        .draw()?;
    Ok(())
}

/// The legend box of a chart.
fn legend<'b>(chart: &mut Chart<'b, 'b>) -> PlotResult<()> {
    chart
        .configure_series_labels()
        .label_font(("sans-serif", LEGEND_FONT))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

/// A named line over time, in `color`; an empty label keeps it out of the legend.
struct Line<'a> {
    label: String,
    values: &'a [f64],
    color: RGBColor,
}

/// Write every plot that applies into `dir`; returns the files written.
pub fn write_all(dir: &Path, recorder: &Recorder, controlled: usize) -> PlotResult<Vec<PathBuf>> {
    let mut written = Vec::new();
    if recorder.time.is_empty() {
        return Ok(written);
    }
    let path = dir.join("trajectories.svg");
    trajectories(&path, recorder, controlled)?;
    written.push(path);

    let path = dir.join("order_parameter.svg");
    time_plot(
        &path,
        "Order parameter |p_theta| (true courses)",
        "|p_theta|",
        &recorder.time,
        &[Line {
            label: "|p_theta|".into(),
            values: &recorder.order,
            color: BLACK,
        }],
        (recorder.config().formation == FormationKind::Parallel).then_some(ORDER_THRESHOLD),
        Some((0.0, 1.02)),
    )?;
    written.push(path);

    if !recorder.center_spread.is_empty() {
        let path = dir.join("center_spread.svg");
        time_plot(
            &path,
            "Circle-centre spread max |c_k - mean c| (2.3)",
            "spread (m)",
            &recorder.time,
            &[Line {
                label: "spread".into(),
                values: &recorder.center_spread,
                color: BLACK,
            }],
            Some(SPREAD_THRESHOLD),
            None,
        )?;
        written.push(path);
    }

    if !recorder.pairs.is_empty() {
        let path = dir.join("estimate_errors.svg");
        estimate_errors(&path, recorder)?;
        written.push(path);
    }

    if !recorder.depth.is_empty() {
        let path = dir.join("depth.svg");
        let lines: Vec<Line> = recorder
            .depth
            .iter()
            .enumerate()
            .map(|(k, d)| Line {
                label: format!("vehicle {k}"),
                values: d,
                color: vehicle_color(k),
            })
            .collect();
        time_plot(
            &path,
            "Depth (positive down)",
            "depth (m)",
            &recorder.time,
            &lines,
            None,
            None,
        )?;
        written.push(path);
    }
    Ok(written)
}

fn finite_range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let mut range: Option<(f64, f64)> = None;
    for v in values.filter(|v| v.is_finite()) {
        range = Some(match range {
            None => (v, v),
            Some((lo, hi)) => (lo.min(v), hi.max(v)),
        });
    }
    range
}

fn padded(range: Option<(f64, f64)>) -> (f64, f64) {
    let (lo, hi) = range.unwrap_or((0.0, 1.0));
    let pad = ((hi - lo) * 0.05).max(1e-9);
    (lo - pad, hi + pad)
}

fn trajectories(path: &Path, recorder: &Recorder, controlled: usize) -> PlotResult<()> {
    let xs = finite_range(recorder.paths.iter().flatten().map(|p| p[0]));
    let ys = finite_range(recorder.paths.iter().flatten().map(|p| p[1]));
    let (x0, x1) = padded(xs);
    let (y0, y1) = padded(ys);
    // Equal scales: widen one axis so that a metre is as long on both and a circle looks
    // round in the plot area (the image's size less the label areas and margins).
    let (x_area, y_area, margin) = (66u32, 100u32, 15u32);
    let plot_w = f64::from(SIZE.0 - y_area - 2 * margin);
    let plot_h = f64::from(SIZE.1 - x_area - 2 * margin - CAPTION_FONT - 10);
    let per_metre = (plot_w / (x1 - x0)).min(plot_h / (y1 - y0));
    let (half_w, half_h) = (plot_w / per_metre / 2.0, plot_h / per_metre / 2.0);
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    let root = SVGBackend::new(path, SIZE).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption("Overhead trajectories", ("sans-serif", CAPTION_FONT))
        .margin(margin)
        .x_label_area_size(x_area)
        .y_label_area_size(y_area)
        .build_cartesian_2d(cx - half_w..cx + half_w, cy - half_h..cy + half_h)?;
    mesh(&mut chart, "x (m)", "y (m)")?;
    // Four points per bucket (the extremes of x and y).
    let buckets = (decimate::CHART_POINTS / (4 * recorder.paths.len().max(1))).clamp(4, 1000);
    for (k, p) in recorder.paths.iter().enumerate() {
        let color = vehicle_color(k);
        let label = if k < controlled {
            format!("vehicle {k}")
        } else {
            format!("virtual {}", k - controlled)
        };
        let points = decimate::path(p, buckets);
        let style = if k < controlled {
            color.stroke_width(LINE_WIDTH)
        } else {
            color.mix(0.6).stroke_width(LINE_WIDTH - 1)
        };
        chart
            .draw_series(LineSeries::new(points.iter().copied(), style))?
            .label(label)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 24, y)], color.stroke_width(LINE_WIDTH))
            });
        if let (Some(first), Some(last)) = (points.first(), points.last()) {
            chart.draw_series([Circle::new(*first, 5, color.filled())])?;
            chart.draw_series([TriangleMarker::new(*last, 8, color.filled())])?;
        }
    }
    if recorder.paths.len() <= LEGEND_LINES {
        legend(&mut chart)?;
    }
    root.present()?;
    Ok(())
}

/// Charts with more lines than this have no legend.
const LEGEND_LINES: usize = 12;

fn time_plot(
    path: &Path,
    title: &str,
    y_label: &str,
    time: &[f64],
    lines: &[Line],
    threshold: Option<f64>,
    y_range: Option<(f64, f64)>,
) -> PlotResult<()> {
    let root = SVGBackend::new(path, SIZE).into_drawing_area();
    root.fill(&WHITE)?;
    draw_time_chart(&root, title, y_label, time, lines, threshold, y_range)?;
    root.present()?;
    Ok(())
}

fn draw_time_chart(
    area: &DrawingArea<SVGBackend, plotters::coord::Shift>,
    title: &str,
    y_label: &str,
    time: &[f64],
    lines: &[Line],
    threshold: Option<f64>,
    y_range: Option<(f64, f64)>,
) -> PlotResult<()> {
    let t_end = time.last().copied().unwrap_or(1.0).max(1e-9);
    let (y0, y1) = y_range.unwrap_or_else(|| {
        padded(finite_range(
            lines
                .iter()
                .flat_map(|l| l.values.iter().copied())
                .chain(threshold),
        ))
    });
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", CAPTION_FONT))
        .margin(15)
        .x_label_area_size(66)
        .y_label_area_size(100)
        .build_cartesian_2d(time[0]..t_end, y0..y1)?;
    mesh(&mut chart, "time (s)", y_label)?;
    let envelope;
    let lines = if lines.len() > decimate::MAX_LINES {
        let series: Vec<&[f64]> = lines.iter().map(|l| l.values).collect();
        envelope = decimate::envelope(&series);
        &[
            Line {
                label: format!("max over {} lines", lines.len()),
                values: &envelope.0,
                color: BLACK,
            },
            Line {
                label: format!("median over {} lines", lines.len()),
                values: &envelope.1,
                color: RGBColor(120, 120, 120),
            },
        ][..]
    } else {
        lines
    };
    let buckets = decimate::buckets_per_line(lines.len());
    let width = if lines.len() > 6 { 2 } else { LINE_WIDTH };
    for line in lines {
        let color = line.color;
        let points = decimate::min_max(time, line.values, buckets);
        let series = chart.draw_series(LineSeries::new(points, color.stroke_width(width)))?;
        if !line.label.is_empty() {
            series.label(line.label.clone()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 24, y)], color.stroke_width(LINE_WIDTH))
            });
        }
    }
    if let Some(level) = threshold {
        chart.draw_series(LineSeries::new(
            [(time[0], level), (t_end, level)],
            BLACK.mix(0.5).stroke_width(2),
        ))?;
    }
    // A legend names two or more lines (the title names a single one).
    let labelled = lines.iter().filter(|l| !l.label.is_empty()).count();
    if (2..=LEGEND_LINES).contains(&labelled) {
        legend(&mut chart)?;
    }
    Ok(())
}

/// One line per (observer k, neighbour j) pair, in observer k's colour; the legend names
/// each observer once.
fn per_pair<'a>(pairs: &[(usize, usize)], errors: &'a [Vec<f64>]) -> Vec<Line<'a>> {
    let mut named = Vec::new();
    pairs
        .iter()
        .zip(errors)
        .map(|(&(k, _), v)| Line {
            label: if named.contains(&k) {
                String::new()
            } else {
                named.push(k);
                format!("seen by {k}")
            },
            values: v,
            color: vehicle_color(k),
        })
        .collect()
}

fn estimate_errors(path: &Path, recorder: &Recorder) -> PlotResult<()> {
    let root = SVGBackend::new(path, SIZE).into_drawing_area();
    root.fill(&WHITE)?;
    let (top, bottom) = root.split_vertically(SIZE.1 / 2);
    let position = per_pair(&recorder.pairs, &recorder.position_error);
    // The top chart's legend serves both.
    let mut velocity = per_pair(&recorder.pairs, &recorder.velocity_error);
    velocity.iter_mut().for_each(|l| l.label.clear());
    draw_time_chart(
        &top,
        "Position estimate errors (fig. 3.4b)",
        "|r_hat - r| (m)",
        &recorder.time,
        &position,
        None,
        None,
    )?;
    draw_time_chart(
        &bottom,
        "Velocity estimate errors (fig. 3.4c)",
        "|v_hat - v| (m/s)",
        &recorder.time,
        &velocity,
        None,
        None,
    )?;
    root.present()?;
    Ok(())
}
