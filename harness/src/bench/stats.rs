//! Repeated measurements and what is reported of them: the median with the min and the max,
//! and the least-squares power law of a scaling series.

use std::time::Instant;

/// The median, min and max of repeated measurements of one figure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spread {
    /// The median sample.
    pub median: f64,
    /// The smallest sample.
    pub min: f64,
    /// The largest sample.
    pub max: f64,
}

impl Spread {
    /// The spread of `samples` (at least one, all finite; the median of an even count is the
    /// mean of the two middle values).
    pub fn of(samples: &[f64]) -> Spread {
        assert!(!samples.is_empty(), "a spread needs at least one sample");
        let mut sorted = samples.to_vec();
        sorted.sort_by(f64::total_cmp);
        let n = sorted.len();
        let median = if n % 2 == 1 {
            sorted[n / 2]
        } else {
            0.5 * (sorted[n / 2 - 1] + sorted[n / 2])
        };
        Spread {
            median,
            min: sorted[0],
            max: sorted[n - 1],
        }
    }

    /// Every figure multiplied by `factor` (a positive unit conversion).
    pub fn scaled(self, factor: f64) -> Spread {
        Spread {
            median: self.median * factor,
            min: self.min * factor,
            max: self.max * factor,
        }
    }

    /// The reciprocal figure (a rate from a time): min and max swap.
    pub fn reciprocal(self, numerator: f64) -> Spread {
        Spread {
            median: numerator / self.median,
            min: numerator / self.max,
            max: numerator / self.min,
        }
    }

    /// `median [min, max]` with `digits` significant digits and `unit` appended.
    pub fn show(&self, unit: &str) -> String {
        let unit = if unit.is_empty() {
            String::new()
        } else {
            format!(" {unit}")
        };
        format!(
            "{}{unit} [{}, {}]",
            significant(self.median),
            significant(self.min),
            significant(self.max)
        )
    }
}

/// A number with three significant digits, without exponent for everyday magnitudes.
pub fn significant(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    let magnitude = x.abs();
    if magnitude >= 1e7 || (magnitude < 1e-3 && magnitude > 0.0) {
        return format!("{x:.2e}");
    }
    let decimals = if magnitude >= 100.0 {
        0
    } else if magnitude >= 10.0 {
        1
    } else if magnitude >= 1.0 {
        2
    } else {
        3
    };
    format!("{x:.decimals$}")
}

/// `repetitions` samples of a measurement (at least one), after one discarded warm-up
/// sample. `measure` times what it means to time and returns that figure.
pub fn samples<E>(
    repetitions: usize,
    mut measure: impl FnMut() -> Result<f64, E>,
) -> Result<Vec<f64>, E> {
    measure()?;
    (0..repetitions.max(1)).map(|_| measure()).collect()
}

/// Seconds since `start`.
pub fn seconds_since(start: Instant) -> f64 {
    start.elapsed().as_secs_f64()
}

/// The power law y = c x^p fitted by least squares to (ln x, ln y); returns (p, c).
/// Needs at least two distinct positive x and positive y.
pub fn fit_power_law(points: &[(f64, f64)]) -> Option<(f64, f64)> {
    let logs: Vec<(f64, f64)> = points
        .iter()
        .filter(|(x, y)| *x > 0.0 && *y > 0.0)
        .map(|(x, y)| (x.ln(), y.ln()))
        .collect();
    let n = logs.len() as f64;
    if logs.len() < 2 {
        return None;
    }
    let mean_x = logs.iter().map(|p| p.0).sum::<f64>() / n;
    let mean_y = logs.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = logs.iter().map(|p| (p.0 - mean_x).powi(2)).sum();
    let sxy: f64 = logs.iter().map(|p| (p.0 - mean_x) * (p.1 - mean_y)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let slope = sxy / sxx;
    Some((slope, (mean_y - slope * mean_x).exp()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_min_max() {
        let s = Spread::of(&[3.0, 1.0, 2.0]);
        assert_eq!((s.median, s.min, s.max), (2.0, 1.0, 3.0));
        assert_eq!(Spread::of(&[4.0, 1.0, 2.0, 3.0]).median, 2.5);
        let r = Spread::of(&[1.0, 2.0, 4.0]).reciprocal(8.0);
        assert_eq!((r.median, r.min, r.max), (4.0, 2.0, 8.0));
    }

    #[test]
    fn power_law_recovers_exponent_and_constant() {
        // y = 3 x^1.7 exactly, and a pure quadratic with a linear term (exponent between 1 and 2).
        let exact: Vec<(f64, f64)> = [2.0, 4.0, 8.0, 16.0]
            .iter()
            .map(|&x: &f64| (x, 3.0 * x.powf(1.7)))
            .collect();
        let (p, c) = fit_power_law(&exact).unwrap();
        assert!(
            (p - 1.7).abs() < 1e-12 && (c - 3.0).abs() < 1e-12,
            "{p} {c}"
        );
        let mixed: Vec<(f64, f64)> = [2.0, 4.0, 8.0, 16.0, 32.0, 64.0]
            .iter()
            .map(|&x: &f64| (x, x * x + 10.0 * x))
            .collect();
        let (p, _) = fit_power_law(&mixed).unwrap();
        assert!(p > 1.0 && p < 2.0, "{p}");
        assert!(fit_power_law(&[(1.0, 1.0)]).is_none());
        assert!(fit_power_law(&[(2.0, 1.0), (2.0, 3.0)]).is_none());
    }

    #[test]
    fn three_significant_digits() {
        assert_eq!(significant(1234.4), "1234");
        assert_eq!(significant(12.345), "12.3");
        assert_eq!(significant(1.2345), "1.23");
        assert_eq!(significant(0.12345), "0.123");
        assert_eq!(significant(0.00012), "1.20e-4");
    }
}
