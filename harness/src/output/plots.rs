//! SVG plots of a run (plotters): overhead trajectories with x to the right and y up, as in
//! figures 2.2 to 4.6; order parameter; circle-centre spread; estimate errors as in
//! figure 3.4; depth. Each is written only where it applies. Every line is drawn from its
//! series thinned by [`super::decimate`] (minimum and maximum per bucket), so a plot's size
//! is bounded whatever the run's length and log rate; a chart of more than
//! [`decimate::MAX_LINES`] lines draws their maximum and median instead.

use std::path::{Path, PathBuf};

use plotters::prelude::*;

use super::decimate;
use crate::metrics::{FormationKind, Recorder, ORDER_THRESHOLD, SPREAD_THRESHOLD};

type PlotResult<T> = Result<T, Box<dyn std::error::Error>>;

const SIZE: (u32, u32) = (800, 600);

/// A named line over time.
struct Line<'a> {
    label: String,
    values: &'a [f64],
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
    // Equal scales: widen the shorter axis so a circle looks round.
    let (w, h) = (800.0, 800.0);
    let span = (x1 - x0).max(y1 - y0);
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    let root = SVGBackend::new(path, (w as u32, h as u32)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption("Overhead trajectories", ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(
            cx - span / 2.0..cx + span / 2.0,
            cy - span / 2.0..cy + span / 2.0,
        )?;
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .draw()?;
    // Four points per bucket (the extremes of x and y).
    let buckets = (decimate::CHART_POINTS / (4 * recorder.paths.len().max(1))).clamp(4, 1000);
    for (k, p) in recorder.paths.iter().enumerate() {
        let color = Palette99::pick(k).to_rgba();
        let label = if k < controlled {
            format!("vehicle {k}")
        } else {
            format!("virtual {}", k - controlled)
        };
        let points = decimate::path(p, buckets);
        let style = if k < controlled {
            color.stroke_width(2)
        } else {
            color.stroke_width(1)
        };
        chart
            .draw_series(LineSeries::new(points.iter().copied(), style))?
            .label(label)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
        if let (Some(first), Some(last)) = (points.first(), points.last()) {
            chart.draw_series([Circle::new(*first, 4, color.filled())])?;
            chart.draw_series([TriangleMarker::new(*last, 6, color.filled())])?;
        }
    }
    if recorder.paths.len() <= LEGEND_LINES {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()?;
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
        .caption(title, ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(time[0]..t_end, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc("time (s)")
        .y_desc(y_label)
        .draw()?;
    let envelope;
    let lines = if lines.len() > decimate::MAX_LINES {
        let series: Vec<&[f64]> = lines.iter().map(|l| l.values).collect();
        envelope = decimate::envelope(&series);
        &[
            Line {
                label: format!("max over {} lines", lines.len()),
                values: &envelope.0,
            },
            Line {
                label: format!("median over {} lines", lines.len()),
                values: &envelope.1,
            },
        ][..]
    } else {
        lines
    };
    let buckets = decimate::buckets_per_line(lines.len());
    for (i, line) in lines.iter().enumerate() {
        let color = Palette99::pick(i).to_rgba();
        let points = decimate::min_max(time, line.values, buckets);
        chart
            .draw_series(LineSeries::new(points, color.stroke_width(2)))?
            .label(line.label.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
    }
    if let Some(level) = threshold {
        chart.draw_series(LineSeries::new(
            [(time[0], level), (t_end, level)],
            BLACK.mix(0.5),
        ))?;
    }
    if lines.len() <= LEGEND_LINES {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()?;
    }
    Ok(())
}

/// One line per (observer k, neighbour j) pair.
fn per_pair<'a>(pairs: &[(usize, usize)], errors: &'a [Vec<f64>]) -> Vec<Line<'a>> {
    pairs
        .iter()
        .zip(errors)
        .map(|(&(k, j), v)| Line {
            label: format!("{j} seen by {k}"),
            values: v,
        })
        .collect()
}

fn estimate_errors(path: &Path, recorder: &Recorder) -> PlotResult<()> {
    let root = SVGBackend::new(path, (800, 900)).into_drawing_area();
    root.fill(&WHITE)?;
    let (top, bottom) = root.split_vertically(450);
    let position = per_pair(&recorder.pairs, &recorder.position_error);
    let velocity = per_pair(&recorder.pairs, &recorder.velocity_error);
    draw_time_chart(
        &top,
        "Position estimate errors |r_hat - r| in B_k (fig. 3.4b)",
        "error (m)",
        &recorder.time,
        &position,
        None,
        None,
    )?;
    draw_time_chart(
        &bottom,
        "Velocity estimate errors |v_hat - v| in B_k (fig. 3.4c)",
        "error (m/s)",
        &recorder.time,
        &velocity,
        None,
        None,
    )?;
    root.present()?;
    Ok(())
}
