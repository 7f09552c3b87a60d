//! Formation metrics from the true states (never from the controllers' estimates), and the
//! true relative quantities the estimates are compared with.
//!
//! - Order parameter p_theta = (1/N) sum_k [cos theta_k, sin theta_k] of (2.7), from the true
//!   courses of every vehicle in the group (virtual ones included: they are members the
//!   others steer by); |p_theta| = 1 in a parallel formation.
//! - Circle centres (2.3), c_k = r_k + omega0^-1 [-sin theta_k, cos theta_k], with the true
//!   velocity direction theta_k. By (4.4) the radius stays 1/omega0 at any speed (the turn
//!   rate becomes s_k omega0). The spread is max_k |c_k - mean(c)|.
//! - Estimate errors as in figure 3.4: per pair (k, j) the distance between the observer's
//!   (x, y) and the true relative position in B_k, and between its (s, v) and the true
//!   path-frame velocity.
//! - Window metrics over the first and last quarter of the run ([`windows`]): oscillation of
//!   the turn rates and range of |p_theta| (figure 4.4), mean turn rate and speed (figure
//!   4.3: s_k omega0), the spread early and late (figures 4.6, 5.10), and the offset of a
//!   boat's circle from its virtual leader's (figure 5.8).

use serde::Serialize;

use crate::run::record::{Relative, Sample, TrueState};

pub mod windows;

/// Threshold of `time_to_order_0_99_s`.
pub const ORDER_THRESHOLD: f64 = 0.99;
/// Threshold of `time_to_center_spread_0_05_s`, m.
pub const SPREAD_THRESHOLD: f64 = 0.05;

/// Which formation the group flies: selects the metrics that apply.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FormationKind {
    /// Parallel motion: the order parameter tends to 1.
    Parallel,
    /// Circular motion: the centres tend to one point.
    Circular,
}

/// What the metrics need to know about the run.
#[derive(Clone, Debug, PartialEq)]
pub struct MetricsConfig {
    /// Which formation the run steers to.
    pub formation: FormationKind,
    /// omega0 of each row's vehicle (virtual ones: the first controlled vehicle's), rad/s
    /// per (m/s).
    pub omega0: Vec<f64>,
    /// Per controlled vehicle: whether it runs the observer (estimate errors apply).
    pub use_observer: Vec<bool>,
    /// Per controlled vehicle, the depth setpoint, m; `None` for planar plants.
    pub depth_setpoint: Option<Vec<f64>>,
}

/// The metrics of `summary.json`; `None` (null) where one does not apply.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct MetricsSummary {
    /// |p_theta| at the last sample.
    pub order_parameter_final: Option<f64>,
    /// Parallel: the first sample time from which |p_theta| stays above 0.99 to the end.
    pub time_to_order_0_99_s: Option<f64>,
    /// Circular: max_k |c_k - mean(c)| at the last sample, m.
    pub center_spread_final_m: Option<f64>,
    /// Circular: the first sample time from which the spread stays below 0.05 m.
    pub time_to_center_spread_0_05_s: Option<f64>,
    /// Circular: mean distance of the controlled vehicles from the mean centre over the
    /// second half of the run, m (1/omega0 on the circle).
    pub radius_mean_m: Option<f64>,
    /// Submarine: RMS of depth - setpoint over the controlled vehicles and the second half
    /// of the run (after the transient), m.
    pub depth_error_rms_m: Option<f64>,
    /// Observer: the largest velocity-estimate error |(s, v)_hat - (s, v)| over all pairs at
    /// the last sample, m/s.
    pub estimate_error_final: Option<f64>,
    /// Observer: the largest position-estimate error over all pairs at the last sample, m.
    pub position_estimate_error_final_m: Option<f64>,
    /// Submarine: the largest |depth - setpoint| over the controlled vehicles and the second
    /// half of the run, m.
    pub depth_error_max_m: Option<f64>,
    /// Mean true turn rate of the controlled vehicles over the last quarter, rad/s (s_k
    /// omega0 on the circle, 0 in parallel).
    pub turn_rate_mean_last_quarter_rad_s: Option<f64>,
    /// Mean horizontal speed of the controlled vehicles over the last quarter, m/s.
    pub speed_mean_last_quarter_m_s: Option<f64>,
    /// Oscillation: RMS of each controlled vehicle's turn rate about its own mean over the
    /// last quarter, pooled, rad/s ([`windows::pooled_oscillation`]); 0 when every boat
    /// flies straight or circles steadily.
    pub turn_rate_oscillation_last_quarter_rad_s: Option<f64>,
    /// max - min of |p_theta| over the last quarter.
    pub order_parameter_range_last_quarter: Option<f64>,
    /// Circular: mean centre spread over the first quarter, m.
    pub center_spread_first_quarter_m: Option<f64>,
    /// Circular: mean centre spread over the last quarter, m.
    pub center_spread_last_quarter_m: Option<f64>,
    /// Circular: mean distance of the controlled vehicles from the mean centre over the
    /// last quarter, m.
    pub radius_mean_last_quarter_m: Option<f64>,
    /// Circular with virtual vehicles: mean over the last quarter of the distance between
    /// each controlled vehicle's circle centre and the virtual vehicles' mean centre, m
    /// ([`windows::virtual_circle_offsets`]).
    pub virtual_center_offset_m: Option<f64>,
    /// Circular with virtual vehicles: mean over the last quarter of the controlled
    /// vehicles' distance from the virtual vehicles' centre minus the virtual circle's
    /// radius, m (positive outside).
    pub virtual_radius_offset_m: Option<f64>,
    /// Submarine: contacts between vehicles so far.
    pub collisions: Option<u64>,
    /// Submarine in the tank: contacts with the wall or floor so far.
    pub wall_contacts: Option<u64>,
    /// Submarine with `[radio]`: per vehicle, the control periods with the command link
    /// down (section 5.1); null without `[radio]`.
    pub radio_loss_periods: Option<Vec<u64>>,
}

/// The true relative state of j seen from k in k's path frame B_k.
///
/// Position: r_{j/k} rotated by -theta_k (3.2). Velocity: (3.4) and (3.5) with speeds,
/// [s, v] = [s_j cos(theta_j - theta_k) - s_k, s_j sin(theta_j - theta_k)]
///          - omega_k [-y_{j/k}, x_{j/k}],
/// which is (3.5) when s_j = s_k = 1.
pub fn relative_truth(k: &TrueState, j: &TrueState) -> Relative {
    relative_truth_with(k, k.course.sin_cos(), j)
}

/// [`relative_truth`] with the sine and cosine of `k.course` given (computed once for all
/// of k's neighbours).
pub fn relative_truth_with(k: &TrueState, (sin_k, cos_k): (f64, f64), j: &TrueState) -> Relative {
    let (dx, dy) = (j.x - k.x, j.y - k.y);
    let x = cos_k * dx + sin_k * dy;
    let y = -sin_k * dx + cos_k * dy;
    let rel_course = wrap_angle(j.course - k.course);
    let (sin_d, cos_d) = rel_course.sin_cos();
    Relative {
        x,
        y,
        s: j.speed * cos_d - k.speed + k.turn_rate * y,
        v: j.speed * sin_d - k.turn_rate * x,
        rel_course,
    }
}

/// An angle wrapped to (-pi, pi].
pub fn wrap_angle(a: f64) -> f64 {
    plant::testbed::wrap_angle(a)
}

/// |p_theta| of the courses (2.7).
pub fn order_parameter(courses: impl IntoIterator<Item = f64>) -> f64 {
    let (mut c, mut s, mut n) = (0.0, 0.0, 0usize);
    for course in courses {
        c += course.cos();
        s += course.sin();
        n += 1;
    }
    if n == 0 {
        return 0.0;
    }
    (c / n as f64).hypot(s / n as f64)
}

/// The circle centre (2.3) of a vehicle at (x, y) with course `course`.
pub fn circle_center(x: f64, y: f64, course: f64, omega0: f64) -> [f64; 2] {
    [x - course.sin() / omega0, y + course.cos() / omega0]
}

/// max_k |c_k - mean(c)| and mean(c).
pub fn center_spread(centers: &[[f64; 2]]) -> (f64, [f64; 2]) {
    if centers.is_empty() {
        return (0.0, [0.0, 0.0]);
    }
    let n = centers.len() as f64;
    let mean = [
        centers.iter().map(|c| c[0]).sum::<f64>() / n,
        centers.iter().map(|c| c[1]).sum::<f64>() / n,
    ];
    let spread = centers
        .iter()
        .map(|c| (c[0] - mean[0]).hypot(c[1] - mean[1]))
        .fold(0.0, f64::max);
    (spread, mean)
}

/// The series the metrics and plots are made of, one entry per sample.
#[derive(Clone, Debug, Default)]
pub struct Recorder {
    config: Option<MetricsConfig>,
    /// Sample times, s.
    pub time: Vec<f64>,
    /// |p_theta| at each sample.
    pub order: Vec<f64>,
    /// Circular only.
    pub center_spread: Vec<f64>,
    /// Circular only: distance of each controlled vehicle from the mean centre.
    pub radius: Vec<Vec<f64>>,
    /// Per row: (x, y).
    pub paths: Vec<Vec<[f64; 2]>>,
    /// Per controlled vehicle: depth, m (submarine).
    pub depth: Vec<Vec<f64>>,
    /// Per observing pair (k, j): label and series of position / velocity estimate errors.
    pub pairs: Vec<(usize, usize)>,
    /// Per pair, position-estimate error, m.
    pub position_error: Vec<Vec<f64>>,
    /// Per pair, velocity-estimate error, m/s.
    pub velocity_error: Vec<Vec<f64>>,
    /// Per controlled vehicle: true turn rate, rad/s, and horizontal speed, m/s.
    pub turn_rate: Vec<Vec<f64>>,
    /// Per controlled vehicle, horizontal speed, m/s.
    pub speed: Vec<Vec<f64>>,
    /// Circular with virtual vehicles: the centre and radius offsets of
    /// [`windows::virtual_circle_offsets`] at each sample.
    pub virtual_offsets: Vec<(f64, f64)>,
    /// Samples the run is expected to take ([`Recorder::expect_samples`]): the capacity each
    /// pair's series starts with, so that N^2 series do not grow by reallocation.
    expected_samples: usize,
}

impl Recorder {
    /// An empty recorder for a run of `config`.
    pub fn new(config: MetricsConfig) -> Self {
        Self {
            config: Some(config),
            ..Self::default()
        }
    }

    /// Tell the recorder how many samples the run will take (at most 2^20 are reserved):
    /// the per-pair series are then allocated once.
    pub fn expect_samples(&mut self, samples: usize) {
        self.expected_samples = samples.min(1 << 20);
    }

    #[expect(clippy::expect_used, reason = "Recorder::new sets the config")]
    /// What the run is.
    pub fn config(&self) -> &MetricsConfig {
        self.config.as_ref().expect("Recorder::new sets the config")
    }

    /// Take in one sample.
    #[expect(clippy::expect_used, reason = "Recorder::new sets the config")]
    pub fn record(&mut self, sample: &Sample) {
        let config = self.config.clone().expect("Recorder::new sets the config");
        self.time.push(sample.time);
        self.order
            .push(order_parameter(sample.rows.iter().map(|r| r.truth.course)));
        if self.paths.len() < sample.rows.len() {
            self.paths.resize(sample.rows.len(), Vec::new());
        }
        for (path, row) in self.paths.iter_mut().zip(&sample.rows) {
            path.push([row.truth.x, row.truth.y]);
        }
        let controlled: Vec<_> = sample.rows.iter().filter(|r| !r.is_virtual).collect();
        if config.formation == FormationKind::Circular {
            let centers: Vec<[f64; 2]> = sample
                .rows
                .iter()
                .zip(&config.omega0)
                .map(|(r, &w)| circle_center(r.truth.x, r.truth.y, r.truth.course, w))
                .collect();
            let (spread, mean) = center_spread(&centers);
            self.center_spread.push(spread);
            let split = |want_virtual: bool| -> Vec<([f64; 2], [f64; 2])> {
                sample
                    .rows
                    .iter()
                    .zip(&centers)
                    .filter(|(r, _)| r.is_virtual == want_virtual)
                    .map(|(r, c)| ([r.truth.x, r.truth.y], *c))
                    .collect()
            };
            if let Some(offsets) = windows::virtual_circle_offsets(&split(false), &split(true)) {
                self.virtual_offsets.push(offsets);
            }
            self.radius.push(
                controlled
                    .iter()
                    .map(|r| (r.truth.x - mean[0]).hypot(r.truth.y - mean[1]))
                    .collect(),
            );
        }
        if self.turn_rate.len() < controlled.len() {
            self.turn_rate.resize(controlled.len(), Vec::new());
            self.speed.resize(controlled.len(), Vec::new());
        }
        for (k, r) in controlled.iter().enumerate() {
            self.turn_rate[k].push(r.truth.turn_rate);
            self.speed[k].push(r.truth.speed);
        }
        if config.depth_setpoint.is_some() {
            if self.depth.len() < controlled.len() {
                self.depth.resize(controlled.len(), Vec::new());
            }
            for (d, r) in self.depth.iter_mut().zip(&controlled) {
                d.push(r.truth.depth);
            }
        }
        let mut pair = 0;
        for (k, row) in controlled.iter().enumerate() {
            if !config.use_observer.get(k).copied().unwrap_or(false) {
                continue;
            }
            for n in &row.neighbours {
                let (p, v) = match &n.estimate {
                    Some(e) => (
                        (e.x - n.truth.x).hypot(e.y - n.truth.y),
                        (e.s - n.truth.s).hypot(e.v - n.truth.v),
                    ),
                    None => (f64::NAN, f64::NAN),
                };
                if pair == self.pairs.len() {
                    self.pairs.push((k, n.vehicle));
                    let earlier = self.time.len() - 1;
                    let series = || {
                        let mut v = Vec::with_capacity(self.expected_samples.max(earlier + 1));
                        v.resize(earlier, f64::NAN);
                        v
                    };
                    self.position_error.push(series());
                    self.velocity_error.push(series());
                }
                self.position_error[pair].push(p);
                self.velocity_error[pair].push(v);
                pair += 1;
            }
        }
    }

    /// The metrics over everything recorded so far.
    pub fn summary(&self, collisions: Option<u64>, wall_contacts: Option<u64>) -> MetricsSummary {
        let config = self.config();
        let n = self.time.len();
        let mut m = MetricsSummary {
            collisions,
            wall_contacts,
            ..MetricsSummary::default()
        };
        if n == 0 {
            return m;
        }
        let half = self.time[n - 1] / 2.0;
        let second_half: Vec<usize> = (0..n).filter(|&i| self.time[i] >= half).collect();
        m.order_parameter_final = Some(self.order[n - 1]);
        let late = windows::last_quarter(&self.time);
        let early = windows::first_quarter(&self.time);
        m.turn_rate_mean_last_quarter_rad_s = windows::pooled_mean(&self.turn_rate, &late);
        m.speed_mean_last_quarter_m_s = windows::pooled_mean(&self.speed, &late);
        m.turn_rate_oscillation_last_quarter_rad_s =
            windows::pooled_oscillation(&self.turn_rate, &late);
        m.order_parameter_range_last_quarter = windows::window_range(&self.order, &late);
        match config.formation {
            FormationKind::Parallel => {
                m.time_to_order_0_99_s =
                    settle_time(&self.time, &self.order, |p| p > ORDER_THRESHOLD);
            }
            FormationKind::Circular => {
                m.center_spread_final_m = self.center_spread.last().copied();
                m.time_to_center_spread_0_05_s =
                    settle_time(&self.time, &self.center_spread, |s| s < SPREAD_THRESHOLD);
                let radii: Vec<f64> = second_half
                    .iter()
                    .flat_map(|&i| self.radius[i].iter().copied())
                    .collect();
                m.radius_mean_m = mean(&radii);
                m.center_spread_first_quarter_m = windows::window_mean(&self.center_spread, &early);
                m.center_spread_last_quarter_m = windows::window_mean(&self.center_spread, &late);
                let late_radii: Vec<f64> = late
                    .iter()
                    .flat_map(|&i| self.radius[i].iter().copied())
                    .collect();
                m.radius_mean_last_quarter_m = mean(&late_radii);
                if self.virtual_offsets.len() == n {
                    let (centre, radius): (Vec<f64>, Vec<f64>) =
                        self.virtual_offsets.iter().copied().unzip();
                    m.virtual_center_offset_m = windows::window_mean(&centre, &late);
                    m.virtual_radius_offset_m = windows::window_mean(&radius, &late);
                }
            }
        }
        if let Some(setpoints) = &config.depth_setpoint {
            let errors: Vec<f64> = self
                .depth
                .iter()
                .zip(setpoints)
                .flat_map(|(d, &s)| second_half.iter().map(move |&i| d[i] - s))
                .collect();
            m.depth_error_rms_m =
                mean(&errors.iter().map(|e| e * e).collect::<Vec<_>>()).map(f64::sqrt);
            m.depth_error_max_m =
                windows::pooled_max_abs_error(&self.depth, setpoints, &second_half);
        }
        if !self.pairs.is_empty() {
            let last = |series: &[Vec<f64>]| {
                series
                    .iter()
                    .filter_map(|s| s.last().copied())
                    .filter(|v| v.is_finite())
                    .fold(None, |acc: Option<f64>, v| {
                        Some(acc.map_or(v, |a| a.max(v)))
                    })
            };
            m.estimate_error_final = last(&self.velocity_error);
            m.position_estimate_error_final_m = last(&self.position_error);
        }
        m
    }
}

/// The first time from which `ok` holds at every sample to the end; `None` if it fails at
/// the last sample.
pub fn settle_time(time: &[f64], values: &[f64], ok: impl Fn(f64) -> bool) -> Option<f64> {
    let mut first = None;
    for (&t, &v) in time.iter().zip(values) {
        if ok(v) {
            first.get_or_insert(t);
        } else {
            first = None;
        }
    }
    first
}

fn mean(values: &[f64]) -> Option<f64> {
    (!values.is_empty()).then(|| values.iter().sum::<f64>() / values.len() as f64)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn order_parameter_of_aligned_and_balanced_groups() {
        assert!((order_parameter([0.3, 0.3, 0.3]) - 1.0).abs() < 1e-15);
        assert!(order_parameter([0.0, 2.0 * PI / 3.0, 4.0 * PI / 3.0]) < 1e-15);
        // Two at right angles: |(1 + 0, 0 + 1)| / 2 = sqrt(2) / 2.
        assert!((order_parameter([0.0, PI / 2.0]) - 0.5f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn vehicles_on_one_circle_share_its_centre() {
        // Counter-clockwise around (2, -1) at radius 4 = 1/omega0: course = angle + pi/2.
        let omega0 = 0.25;
        let centers: Vec<[f64; 2]> = [0.1, 1.7, 3.0, 5.5]
            .iter()
            .map(|&a: &f64| {
                circle_center(
                    2.0 + 4.0 * a.cos(),
                    -1.0 + 4.0 * a.sin(),
                    a + PI / 2.0,
                    omega0,
                )
            })
            .collect();
        let (spread, mean) = center_spread(&centers);
        assert!(spread < 1e-12, "{spread}");
        assert!((mean[0] - 2.0).abs() < 1e-12 && (mean[1] + 1.0).abs() < 1e-12);
    }

    #[test]
    fn relative_truth_matches_differentiated_positions() {
        // Two vehicles on arcs; differentiate the B_k coordinates numerically.
        let at = |t: f64| {
            let k = TrueState {
                x: 2.0 * (0.3 * t).sin(),
                y: 2.0 - 2.0 * (0.3 * t).cos(),
                course: 0.3 * t,
                speed: 0.6,
                turn_rate: 0.3,
                ..Default::default()
            };
            let j = TrueState {
                x: 5.0 + 1.2 * t,
                y: -1.0 + 0.5 * t,
                course: 0.5f64.atan2(1.2),
                speed: 1.3,
                turn_rate: 0.0,
                ..Default::default()
            };
            (k, j)
        };
        let h = 1e-5;
        let t = 1.7;
        let (k0, j0) = at(t - h);
        let (k1, j1) = at(t + h);
        let (k, j) = at(t);
        let r0 = relative_truth(&k0, &j0);
        let r1 = relative_truth(&k1, &j1);
        let r = relative_truth(&k, &j);
        assert!(
            ((r1.x - r0.x) / (2.0 * h) - r.s).abs() < 1e-8,
            "{} {}",
            (r1.x - r0.x) / (2.0 * h),
            r.s
        );
        assert!(((r1.y - r0.y) / (2.0 * h) - r.v).abs() < 1e-8);
        assert!((r.rel_course - (j.course - k.course)).abs() < 1e-15);
    }

    #[test]
    fn settle_time_is_the_last_entry_into_the_band() {
        let t = [0.0, 1.0, 2.0, 3.0, 4.0];
        assert_eq!(
            settle_time(&t, &[0.0, 1.0, 0.0, 1.0, 1.0], |v| v > 0.5),
            Some(3.0)
        );
        assert_eq!(
            settle_time(&t, &[1.0, 1.0, 1.0, 1.0, 0.0], |v| v > 0.5),
            None
        );
        assert_eq!(settle_time(&t, &[1.0; 5], |v| v > 0.5), Some(0.0));
    }

    #[test]
    fn wrap_angle_lands_in_the_half_open_interval() {
        for (a, w) in [
            (PI, PI),
            (-PI, PI),
            (3.0 * PI, PI),
            (0.5, 0.5),
            (-0.5 - 2.0 * PI, -0.5),
        ] {
            assert!(
                (wrap_angle(a) - w).abs() < 1e-12,
                "{a} -> {}",
                wrap_angle(a)
            );
        }
    }
}
