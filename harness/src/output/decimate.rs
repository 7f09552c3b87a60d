//! Series thinned for drawing: a plot needs no more points per line than it has pixels, and
//! an SVG with every sample of a long run is tens of megabytes. The thinning keeps, per
//! bucket of consecutive samples, the smallest and the largest value (in time order), so a
//! spike of a single sample still shows; the first and last points are always kept.
//! Non-finite values are dropped, as the plots drop them.

/// Most lines a chart draws one by one; beyond that it draws [`envelope`]s.
pub const MAX_LINES: usize = 64;

/// Points a chart spends on all its lines together (two per bucket).
pub const CHART_POINTS: usize = 32_000;

/// Buckets per line for a chart of `lines` lines: at most 1000 (more than the plot's
/// pixels), at least 64, about [`CHART_POINTS`] points in all.
pub fn buckets_per_line(lines: usize) -> usize {
    (CHART_POINTS / (2 * lines.max(1))).clamp(64, 1000)
}

/// Sorted, deduplicated indices, as points.
fn points_at(mut picked: Vec<usize>, point: impl Fn(usize) -> (f64, f64)) -> Vec<(f64, f64)> {
    picked.sort_unstable();
    picked.dedup();
    picked.into_iter().map(point).collect()
}

/// The bucket bounds of `n` samples in `buckets` buckets of (nearly) equal length.
fn bucket_bounds(n: usize, buckets: usize) -> impl Iterator<Item = (usize, usize)> {
    (0..buckets).map(move |b| (b * n / buckets, (b + 1) * n / buckets))
}

/// `(time[i], values[i])` for the finite values, thinned to the first and last point and,
/// per bucket of consecutive samples, the minimum and the maximum (in time order). A series
/// of at most `2 * buckets` finite points comes back whole.
pub fn min_max(time: &[f64], values: &[f64], buckets: usize) -> Vec<(f64, f64)> {
    let n = time.len().min(values.len());
    let finite = |i: usize| values[i].is_finite();
    let count = (0..n).filter(|&i| finite(i)).count();
    let point = |i: usize| (time[i], values[i]);
    if count <= 2 * buckets.max(1) {
        return (0..n).filter(|&i| finite(i)).map(point).collect();
    }
    let mut picked = Vec::with_capacity(2 * buckets + 2);
    picked.extend((0..n).find(|&i| finite(i)));
    picked.extend((0..n).rev().find(|&i| finite(i)));
    for (lo, hi) in bucket_bounds(n, buckets) {
        let mut low: Option<usize> = None;
        let mut high: Option<usize> = None;
        for i in (lo..hi).filter(|&i| finite(i)) {
            if low.is_none_or(|j| values[i] < values[j]) {
                low = Some(i);
            }
            if high.is_none_or(|j| values[i] > values[j]) {
                high = Some(i);
            }
        }
        picked.extend(low);
        picked.extend(high);
    }
    points_at(picked, point)
}

/// A path in the plane (a trajectory), thinned as [`min_max`] does per coordinate: per bucket
/// of consecutive points the ones with the smallest and largest x and y, in path order, and
/// the first and last points. Points with a non-finite coordinate are dropped.
pub fn path(points: &[[f64; 2]], buckets: usize) -> Vec<(f64, f64)> {
    let finite = |i: usize| points[i][0].is_finite() && points[i][1].is_finite();
    let n = points.len();
    let point = |i: usize| (points[i][0], points[i][1]);
    let count = (0..n).filter(|&i| finite(i)).count();
    if count <= 4 * buckets.max(1) {
        return (0..n).filter(|&i| finite(i)).map(point).collect();
    }
    let mut picked = Vec::with_capacity(4 * buckets + 2);
    picked.extend((0..n).find(|&i| finite(i)));
    picked.extend((0..n).rev().find(|&i| finite(i)));
    for (lo, hi) in bucket_bounds(n, buckets) {
        for axis in [0, 1] {
            let mut low: Option<usize> = None;
            let mut high: Option<usize> = None;
            for i in (lo..hi).filter(|&i| finite(i)) {
                if low.is_none_or(|j| points[i][axis] < points[j][axis]) {
                    low = Some(i);
                }
                if high.is_none_or(|j| points[i][axis] > points[j][axis]) {
                    high = Some(i);
                }
            }
            picked.extend(low);
            picked.extend(high);
        }
    }
    points_at(picked, point)
}

/// Per sample, the largest and the median of the finite values of many series (NaN where
/// none is finite): what a chart of more than [`MAX_LINES`] lines draws instead.
pub fn envelope(series: &[&[f64]]) -> (Vec<f64>, Vec<f64>) {
    let n = series.iter().map(|s| s.len()).max().unwrap_or(0);
    let mut max = Vec::with_capacity(n);
    let mut median = Vec::with_capacity(n);
    let mut column = Vec::with_capacity(series.len());
    for i in 0..n {
        column.clear();
        column.extend(
            series
                .iter()
                .filter_map(|s| s.get(i).copied())
                .filter(|v| v.is_finite()),
        );
        if column.is_empty() {
            max.push(f64::NAN);
            median.push(f64::NAN);
            continue;
        }
        max.push(column.iter().copied().fold(f64::NEG_INFINITY, f64::max));
        let mid = column.len() / 2;
        let (_, m, _) = column.select_nth_unstable_by(mid, f64::total_cmp);
        median.push(*m);
    }
    (max, median)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn series(n: usize) -> (Vec<f64>, Vec<f64>) {
        let time: Vec<f64> = (0..n).map(|i| i as f64 * 0.01).collect();
        let values = time.iter().map(|t| (0.7 * t).sin()).collect();
        (time, values)
    }

    #[test]
    fn a_single_sample_spike_survives() {
        let (time, mut values) = series(30_000);
        values[12_345] = 50.0;
        values[20_001] = -40.0;
        let thin = min_max(&time, &values, 500);
        assert!(thin.len() <= 2 * 500 + 2, "{}", thin.len());
        assert!(thin.contains(&(time[12_345], 50.0)));
        assert!(thin.contains(&(time[20_001], -40.0)));
        // In time order, from the first sample to the last.
        assert!(thin.windows(2).all(|w| w[0].0 < w[1].0));
        assert_eq!(thin[0], (time[0], values[0]));
        assert_eq!(*thin.last().unwrap(), (time[29_999], values[29_999]));
    }

    #[test]
    fn every_bucket_keeps_its_extremes() {
        let (time, values) = series(10_000);
        let buckets = 100;
        let thin = min_max(&time, &values, buckets);
        for (lo, hi) in bucket_bounds(values.len(), buckets) {
            let slice = &values[lo..hi];
            let max = slice.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let min = slice.iter().copied().fold(f64::INFINITY, f64::min);
            let kept: Vec<f64> = thin
                .iter()
                .filter(|(t, _)| *t >= time[lo] && *t <= time[hi - 1])
                .map(|p| p.1)
                .collect();
            assert!(kept.contains(&max) && kept.contains(&min), "{lo}..{hi}");
        }
    }

    #[test]
    fn short_series_and_gaps_come_back_whole() {
        let time = [0.0, 1.0, 2.0, 3.0];
        let values = [1.0, f64::NAN, 3.0, f64::INFINITY];
        assert_eq!(min_max(&time, &values, 10), vec![(0.0, 1.0), (2.0, 3.0)]);
        let mut long = vec![1.0; 1000];
        long[..10].fill(f64::NAN);
        let t: Vec<f64> = (0..1000).map(f64::from).collect();
        let thin = min_max(&t, &long, 20);
        assert!(thin.iter().all(|p| p.1 == 1.0) && thin[0].0 == 10.0);
    }

    #[test]
    fn a_path_keeps_its_farthest_excursion() {
        let mut points: Vec<[f64; 2]> = (0..40_000)
            .map(|i| {
                let a = i as f64 * 1e-3;
                [4.0 * a.cos(), 4.0 * a.sin()]
            })
            .collect();
        points[31_000] = [100.0, -3.0];
        let thin = path(&points, 250);
        assert!(thin.len() <= 4 * 250 + 2);
        assert!(thin.contains(&(100.0, -3.0)));
        assert_eq!(thin[0], (points[0][0], points[0][1]));
    }

    #[test]
    fn the_envelope_is_the_max_and_median() {
        let a = [1.0, 5.0, f64::NAN];
        let b = [2.0, f64::NAN, f64::NAN];
        let c = [3.0, 4.0, f64::NAN];
        let (max, median) = envelope(&[&a, &b, &c]);
        assert_eq!(max[..2], [3.0, 5.0]);
        assert_eq!(median[..2], [2.0, 5.0]);
        assert!(max[2].is_nan() && median[2].is_nan());
    }

    #[test]
    fn the_budget_bounds_points_per_chart() {
        assert_eq!(buckets_per_line(1), 1000);
        assert_eq!(buckets_per_line(20), 800);
        assert_eq!(buckets_per_line(64), 250);
        assert_eq!(buckets_per_line(10_000), 64);
    }
}
