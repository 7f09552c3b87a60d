//! `replay.html`: one self-contained page that plays a run back (no network: the data are
//! embedded as JSON, the drawing is a canvas script in the page, `replay.html` beside this
//! file). The vehicles as oriented hulls (capsules of the vehicle file's length and width for
//! submarines, arrowheads for particles), their trails, every vehicle's circle centre (2.3)
//! in a circular formation, the formation's centroid, virtual vehicles (hollow, dashed
//! trails) and the tank wall where there is one; a time slider, play/pause, a speed choice,
//! and the order parameter |p_theta| (2.7) under the scene with a cursor.
//!
//! The logged samples are decimated to at most [`MAX_FRAMES`] frames (every n-th, the last
//! one always kept), positions rounded to 0.1 mm and angles to 1e-4 rad.
//!
//! For tests and scripts, `<body>` carries `data-frames`, `data-vehicles` and, once the first
//! frame is drawn, `data-ready="true"`, the shown `data-frame` and `data-time`, and
//! `data-hulls` (each row's hull centre in canvas pixels, `x,y;x,y;...`); a script error
//! lands in `data-errors`. The fragment `#frame=N`, `#frame=last` or `#t=SECONDS` opens the
//! page paused at that instant; without one it plays from the start.

use std::path::Path;

use serde::Serialize;

use super::palette::VEHICLE_COLORS;
use crate::metrics::order_parameter;
use crate::run::record::Sample;

/// At most this many frames are embedded.
pub const MAX_FRAMES: usize = 2000;

const TEMPLATE: &str = include_str!("replay.html");

/// The samples of a run, as the page needs them.
#[derive(Clone, Debug, Default)]
pub struct ReplayRecorder {
    time: Vec<f64>,
    /// Per row (controlled vehicles first, then virtual ones): per sample.
    x: Vec<Vec<f64>>,
    y: Vec<Vec<f64>>,
    yaw: Vec<Vec<f64>>,
    course: Vec<Vec<f64>>,
    order: Vec<f64>,
}

impl ReplayRecorder {
    /// Keep the positions, yaw and course of every row of `sample` and its order parameter.
    pub fn record(&mut self, sample: &Sample) {
        let rows = sample.rows.len();
        if self.x.len() < rows {
            for series in [&mut self.x, &mut self.y, &mut self.yaw, &mut self.course] {
                series.resize(rows, vec![f64::NAN; self.time.len()]);
            }
        }
        self.time.push(sample.time);
        self.order
            .push(order_parameter(sample.rows.iter().map(|r| r.truth.course)));
        for (k, row) in sample.rows.iter().enumerate() {
            let t = &row.truth;
            self.x[k].push(t.x);
            self.y[k].push(t.y);
            self.yaw[k].push(t.yaw);
            self.course[k].push(t.course);
        }
    }

    /// The number of samples recorded.
    pub fn samples(&self) -> usize {
        self.time.len()
    }
}

/// What the page says about the run beyond the samples.
#[derive(Clone, Debug)]
pub struct ReplayInfo {
    /// The page's title (the scenario's name).
    pub title: String,
    /// The scenario's description.
    pub description: String,
    /// Controlled vehicles (the first rows).
    pub vehicles: usize,
    /// A circular formation: the page draws each vehicle's circle centre of (2.3).
    pub circular: bool,
    /// Per row, rad/s (the circle centres of (2.3)).
    pub omega0: Vec<f64>,
    /// Hull length and width, m (submarines).
    pub hull: Option<(f64, f64)>,
    /// Tank wall radius, m, centred on the origin.
    pub tank_radius: Option<f64>,
}

#[derive(Serialize)]
struct Hull {
    length: f64,
    width: f64,
}

#[derive(Serialize)]
struct Data<'a> {
    title: &'a str,
    description: &'a str,
    vehicles: usize,
    circular: bool,
    omega0: &'a [f64],
    hull: Option<Hull>,
    tank_radius: Option<f64>,
    colors: Vec<String>,
    samples: usize,
    stride: usize,
    t: Vec<f64>,
    x: Vec<Vec<Option<f64>>>,
    y: Vec<Vec<Option<f64>>>,
    yaw: Vec<Vec<Option<f64>>>,
    course: Vec<Vec<Option<f64>>>,
    order: Vec<Option<f64>>,
}

fn rounded(v: f64, scale: f64) -> Option<f64> {
    v.is_finite().then(|| (v * scale).round() / scale)
}

/// The sample indices kept: every `stride`-th and the last.
fn kept(samples: usize, max_frames: usize) -> (usize, Vec<usize>) {
    if samples == 0 {
        return (1, Vec::new());
    }
    let stride = samples.div_ceil(max_frames.max(2) - 1).max(1);
    let mut indices: Vec<usize> = (0..samples).step_by(stride).collect();
    if indices.last() != Some(&(samples - 1)) {
        indices.push(samples - 1);
    }
    (stride, indices)
}

/// The page's HTML for `replay`.
#[expect(
    clippy::expect_used,
    reason = "plain numbers and strings always serialize"
)]
pub fn page(replay: &ReplayRecorder, info: &ReplayInfo) -> String {
    let (stride, indices) = kept(replay.samples(), MAX_FRAMES);
    let pick = |series: &[Vec<f64>], scale: f64| -> Vec<Vec<Option<f64>>> {
        series
            .iter()
            .map(|s| indices.iter().map(|&i| rounded(s[i], scale)).collect())
            .collect()
    };
    let data = Data {
        title: &info.title,
        description: &info.description,
        vehicles: info.vehicles,
        circular: info.circular,
        omega0: &info.omega0,
        hull: info.hull.map(|(length, width)| Hull { length, width }),
        tank_radius: info.tank_radius,
        colors: VEHICLE_COLORS.iter().map(|c| c.to_string()).collect(),
        samples: replay.samples(),
        stride,
        t: indices
            .iter()
            .map(|&i| rounded(replay.time[i], 1e6).unwrap_or(0.0))
            .collect(),
        x: pick(&replay.x, 1e4),
        y: pick(&replay.y, 1e4),
        yaw: pick(&replay.yaw, 1e4),
        course: pick(&replay.course, 1e4),
        order: indices
            .iter()
            .map(|&i| rounded(replay.order[i], 1e5))
            .collect(),
    };
    // Inside <script>, `</` would end the element: JSON allows `<\/`.
    let json = serde_json::to_string(&data)
        .expect("the replay data serialize")
        .replace("</", "<\\/");
    TEMPLATE
        .replacen("__REPLAY_TITLE__", &html_escape(&info.title), 1)
        .replacen("__REPLAY_DATA__", &json, 1)
}

fn html_escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Write `replay.html` at `path`.
pub fn write(path: &Path, replay: &ReplayRecorder, info: &ReplayInfo) -> std::io::Result<()> {
    std::fs::write(path, page(replay, info))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimation_keeps_at_most_the_limit_and_the_last_sample() {
        for samples in [1, 2, 5, 1999, 2000, 2001, 2401, 100_000] {
            let (stride, kept) = kept(samples, MAX_FRAMES);
            assert!(kept.len() <= MAX_FRAMES, "{samples}: {}", kept.len());
            assert_eq!(kept[0], 0);
            assert_eq!(*kept.last().unwrap(), samples - 1);
            assert!(kept.windows(2).all(|w| w[1] - w[0] <= stride));
            if samples < MAX_FRAMES {
                assert_eq!(kept.len(), samples);
            }
        }
    }

    #[test]
    fn the_data_cannot_close_the_script_element() {
        let info = ReplayInfo {
            title: "a </script> b".into(),
            description: "</script><script>alert(1)</script>".into(),
            vehicles: 0,
            circular: false,
            omega0: vec![],
            hull: None,
            tank_radius: None,
        };
        let html = page(&ReplayRecorder::default(), &info);
        assert_eq!(html.matches("</script>").count(), 2, "the page's own two");
        assert!(html.contains("<title>a &lt;/script&gt; b (replay)</title>"));
    }
}
