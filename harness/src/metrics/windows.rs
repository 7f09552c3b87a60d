//! Metrics over a window of the run: the first quarter (the transient) and the last quarter
//! (the steady state the thesis's figures show). They measure what a figure claims beyond
//! the final value: that an oscillation goes on (figure 4.4), that the centres draw together
//! (figures 4.6, 5.10, 5.12), that a boat circles at s_k omega0 (figure 4.3), and how far a
//! submarine's circle sits from its virtual leader's (figure 5.8).
//!
//! Window of `time` (sample times, increasing, first at the run's start): the first quarter is
//! every sample with t <= t_0 + (t_end - t_0) / 4, the last quarter every sample with
//! t >= t_end - (t_end - t_0) / 4.

/// Indices of the last quarter of `time`.
pub fn last_quarter(time: &[f64]) -> Vec<usize> {
    let Some((&first, &last)) = time.first().zip(time.last()) else {
        return Vec::new();
    };
    let from = last - (last - first) / 4.0;
    (0..time.len()).filter(|&i| time[i] >= from).collect()
}

/// Indices of the first quarter of `time`.
pub fn first_quarter(time: &[f64]) -> Vec<usize> {
    let Some((&first, &last)) = time.first().zip(time.last()) else {
        return Vec::new();
    };
    let to = first + (last - first) / 4.0;
    (0..time.len()).filter(|&i| time[i] <= to).collect()
}

/// Mean of `series` at `window`, skipping non-finite values; `None` if none is left.
pub fn window_mean(series: &[f64], window: &[usize]) -> Option<f64> {
    let values: Vec<f64> = window
        .iter()
        .filter_map(|&i| series.get(i).copied())
        .filter(|v| v.is_finite())
        .collect();
    (!values.is_empty()).then(|| values.iter().sum::<f64>() / values.len() as f64)
}

/// Mean over several vehicles' series at `window` (all samples pooled).
pub fn pooled_mean(series: &[Vec<f64>], window: &[usize]) -> Option<f64> {
    let values: Vec<f64> = series
        .iter()
        .flat_map(|s| window.iter().filter_map(|&i| s.get(i).copied()))
        .filter(|v| v.is_finite())
        .collect();
    (!values.is_empty()).then(|| values.iter().sum::<f64>() / values.len() as f64)
}

/// Oscillation of several vehicles' series over `window`: the RMS of each vehicle's
/// deviation from its own mean over the window, pooled over the vehicles,
/// sqrt( sum_k sum_i (x_k,i - mean_k)^2 / sum_k n_k ).
///
/// For turn rates: 0 for boats flying straight or on steady circles, whatever the circle; a
/// sine of amplitude A gives A / sqrt(2) over whole periods.
pub fn pooled_oscillation(series: &[Vec<f64>], window: &[usize]) -> Option<f64> {
    let mut sum = 0.0;
    let mut count = 0usize;
    for s in series {
        let values: Vec<f64> = window
            .iter()
            .filter_map(|&i| s.get(i).copied())
            .filter(|v| v.is_finite())
            .collect();
        if values.is_empty() {
            continue;
        }
        let mean = values.iter().sum::<f64>() / values.len() as f64;
        sum += values.iter().map(|v| (v - mean).powi(2)).sum::<f64>();
        count += values.len();
    }
    (count > 0).then(|| (sum / count as f64).sqrt())
}

/// max - min of `series` over `window` (finite values); `None` if none.
pub fn window_range(series: &[f64], window: &[usize]) -> Option<f64> {
    let values = window
        .iter()
        .filter_map(|&i| series.get(i).copied())
        .filter(|v| v.is_finite());
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    (lo <= hi).then_some(hi - lo)
}

/// The largest |x - setpoint| over several vehicles' series at `window`.
pub fn pooled_max_abs_error(
    series: &[Vec<f64>],
    setpoints: &[f64],
    window: &[usize],
) -> Option<f64> {
    series
        .iter()
        .zip(setpoints)
        .flat_map(|(s, &set)| {
            window
                .iter()
                .filter_map(move |&i| s.get(i).map(|v| (v - set).abs()))
        })
        .filter(|v| v.is_finite())
        .fold(None, |acc: Option<f64>, v| {
            Some(acc.map_or(v, |a| a.max(v)))
        })
}

/// How a controlled vehicle's circle sits against its virtual leaders' at one sample.
///
/// `controlled`: the controlled vehicles' positions and their (2.3) circle centres;
/// `virtual_rows`: the same for the virtual vehicles. With c_v the mean of the virtual
/// vehicles' centres and R_v their mean distance from it (the virtual circle's radius):
/// - centre offset: mean over the controlled vehicles of |c_k - c_v|, m (the "error in the
///   centers of rotation" of section 5.3.1);
/// - radius offset: mean over the controlled vehicles of |r_k - c_v| - R_v, m, positive
///   outside the virtual circle (the offset of the traced radius of section 5.3.1).
///
/// `None` without a controlled or a virtual vehicle.
pub fn virtual_circle_offsets(
    controlled: &[([f64; 2], [f64; 2])],
    virtual_rows: &[([f64; 2], [f64; 2])],
) -> Option<(f64, f64)> {
    if controlled.is_empty() || virtual_rows.is_empty() {
        return None;
    }
    let n = virtual_rows.len() as f64;
    let cv = [
        virtual_rows.iter().map(|(_, c)| c[0]).sum::<f64>() / n,
        virtual_rows.iter().map(|(_, c)| c[1]).sum::<f64>() / n,
    ];
    let dist = |p: [f64; 2]| (p[0] - cv[0]).hypot(p[1] - cv[1]);
    let rv = virtual_rows.iter().map(|(r, _)| dist(*r)).sum::<f64>() / n;
    let m = controlled.len() as f64;
    let centre = controlled.iter().map(|(_, c)| dist(*c)).sum::<f64>() / m;
    let radius = controlled.iter().map(|(r, _)| dist(*r) - rv).sum::<f64>() / m;
    Some((centre, radius))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn quarters_of_a_run() {
        let t: Vec<f64> = (0..=8).map(f64::from).collect();
        assert_eq!(first_quarter(&t), vec![0, 1, 2]);
        assert_eq!(last_quarter(&t), vec![6, 7, 8]);
        assert!(last_quarter(&[]).is_empty());
    }

    #[test]
    fn oscillation_of_a_sine_is_its_amplitude_over_root_two() {
        // 0.2 sin(2 pi t / 4) sampled at 20 Hz over 10 whole periods, offset by a steady
        // turn of 0.3 rad/s that must not count; a second vehicle flies steadily.
        let t: Vec<f64> = (0..800).map(|i| f64::from(i) / 20.0).collect();
        let osc: Vec<f64> = t
            .iter()
            .map(|&t| 0.3 + 0.2 * (PI * t / 2.0).sin())
            .collect();
        let steady = vec![0.3; t.len()];
        let all: Vec<usize> = (0..t.len()).collect();
        let one = pooled_oscillation(std::slice::from_ref(&osc), &all).unwrap();
        assert!((one - 0.2 / 2f64.sqrt()).abs() < 1e-12, "{one}");
        // Pooled with the steady one: half the samples deviate, sqrt(0.02 / 2) = 0.1.
        let both = pooled_oscillation(&[osc, steady], &all).unwrap();
        assert!((both - 0.1).abs() < 1e-12, "{both}");
        assert_eq!(pooled_oscillation(&[], &all), None);
    }

    #[test]
    fn means_ranges_and_errors_skip_gaps() {
        let s = [1.0, f64::NAN, 3.0, 7.0];
        assert_eq!(window_mean(&s, &[0, 1, 2]), Some(2.0));
        assert_eq!(window_range(&s, &[0, 1, 2, 3]), Some(6.0));
        assert_eq!(window_range(&s, &[1]), None);
        assert_eq!(
            pooled_mean(&[vec![1.0, 2.0], vec![4.0, 5.0]], &[1]),
            Some(3.5)
        );
        let depth = [vec![1.0, 1.02, 0.97], vec![2.0, 2.04, 1.99]];
        let worst = pooled_max_abs_error(&depth, &[1.0, 2.0], &[1, 2]).unwrap();
        assert!((worst - 0.04).abs() < 1e-12, "{worst}");
    }

    #[test]
    fn a_boat_circling_outside_its_virtual_leader() {
        // The virtual vehicle on radius 2.5 about (1, -2); the boat on radius 2.6 about
        // (1.06, -1.92): centre offset 0.1 (a 3-4-5 triangle), and the boat at polar angle
        // 0.7 is |(1.06 + 2.6 cos 0.7, -1.92 + 2.6 sin 0.7) - (1, -2)| - 2.5 from the
        // virtual circle.
        let (cx, cy) = (1.0, -2.0);
        let virtual_rows = [([cx + 2.5 * 0.3f64.cos(), cy + 2.5 * 0.3f64.sin()], [cx, cy])];
        let boat_centre = [1.06, -1.92];
        let boat = [
            boat_centre[0] + 2.6 * 0.7f64.cos(),
            boat_centre[1] + 2.6 * 0.7f64.sin(),
        ];
        let (centre, radius) =
            virtual_circle_offsets(&[(boat, boat_centre)], &virtual_rows).unwrap();
        assert!((centre - 0.1).abs() < 1e-12, "{centre}");
        let expected = (boat[0] - cx).hypot(boat[1] - cy) - 2.5;
        assert!((radius - expected).abs() < 1e-12, "{radius} vs {expected}");
        assert!(radius > 0.0 && radius < 0.2);
        assert_eq!(virtual_circle_offsets(&[], &virtual_rows), None);
    }
}
