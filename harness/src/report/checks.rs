//! What each thesis figure must show (the claims in the scenarios' `[thesis]` tables), as checks on a run's
//! `summary.json` metrics, chosen by the figure number of the scenario's `[thesis]` table.
//! The thresholds are the physical ones the figure tests use (`harness/tests/thesis_*.rs`):
//! |p_theta| > 0.99, circle-centre spread < 0.05 m, radius within 5 % of 1/omega0, depth
//! within 5 cm, turn-rate oscillation above 0.05 rad/s RMS for the oscillating run and below
//! 0.02 rad/s for a steady one. A figure without checks here gets its metrics and no verdict.

use crate::metrics::MetricsSummary;

/// The figure 4.4 oscillation: RMS turn rate about its mean over the last quarter, rad/s.
pub const OSCILLATING: f64 = 0.05;
/// Below this RMS turn rate the boats fly steadily, rad/s.
pub const STEADY: f64 = 0.02;

/// One check: what must hold, what the run shows, and whether it holds (`None`: the metric
/// is missing).
#[derive(Clone, Debug, PartialEq)]
pub struct Check {
    /// What must hold, in words (the thesis's claim).
    pub what: String,
    /// What the run shows.
    pub observed: String,
    /// Whether it holds.
    pub holds: Option<bool>,
}

/// What the checks need besides the metrics.
#[derive(Clone, Copy, Debug)]
pub struct Context {
    /// omega0 of the first vehicle, rad/s per (m/s).
    pub omega0: f64,
    /// The plant is the submarine fleet (not the particles).
    pub submarine: bool,
    /// The scenario has virtual vehicles.
    pub virtual_vehicles: bool,
}

fn show(v: Option<f64>, unit: &str) -> String {
    v.map_or("n/a".to_owned(), |v| format!("{v:.4}{unit}"))
}

fn check(what: impl Into<String>, observed: String, holds: Option<bool>) -> Check {
    Check {
        what: what.into(),
        observed,
        holds,
    }
}

fn settles(m: &MetricsSummary) -> Check {
    check(
        "|p_theta| settles above 0.99 (2.7) and stays there",
        match m.time_to_order_0_99_s {
            Some(t) => format!(
                "from t = {t:.2} s; final {}",
                show(m.order_parameter_final, "")
            ),
            None => format!("not settled; final {}", show(m.order_parameter_final, "")),
        },
        m.order_parameter_final
            .map(|_| m.time_to_order_0_99_s.is_some()),
    )
}

fn spread_settles(m: &MetricsSummary) -> Check {
    check(
        "circle-centre spread (2.3) settles below 0.05 m",
        match m.time_to_center_spread_0_05_s {
            Some(t) => format!(
                "from t = {t:.2} s; final {}",
                show(m.center_spread_final_m, " m")
            ),
            None => format!("not settled; final {}", show(m.center_spread_final_m, " m")),
        },
        m.center_spread_final_m
            .map(|_| m.time_to_center_spread_0_05_s.is_some()),
    )
}

fn radius(m: &MetricsSummary, c: &Context) -> Check {
    let r = m.radius_mean_last_quarter_m.or(m.radius_mean_m);
    let target = 1.0 / c.omega0;
    check(
        format!("radius within 5 % of 1/omega0 = {target:.3} m"),
        format!("mean radius {}", show(r, " m")),
        r.map(|r| (r / target - 1.0).abs() < 0.05),
    )
}

fn depth(m: &MetricsSummary) -> Check {
    check(
        "depth held within 5 cm after the transient (largest error, second half)",
        show(m.depth_error_max_m.or(m.depth_error_rms_m), " m"),
        m.depth_error_max_m
            .or(m.depth_error_rms_m)
            .map(|d| d < 0.05),
    )
}

fn steady(m: &MetricsSummary) -> Check {
    let osc = m.turn_rate_oscillation_last_quarter_rad_s;
    check(
        format!("flies steadily: turn-rate oscillation below {STEADY} rad/s RMS (last quarter)"),
        show(osc, " rad/s"),
        osc.map(|o| o < STEADY),
    )
}

fn oscillates(m: &MetricsSummary) -> Check {
    let osc = m.turn_rate_oscillation_last_quarter_rad_s;
    check(
        format!(
            "keeps oscillating: turn-rate oscillation above {OSCILLATING} rad/s RMS (last quarter)"
        ),
        format!(
            "{}; |p_theta| range {}",
            show(osc, " rad/s"),
            show(m.order_parameter_range_last_quarter, "")
        ),
        osc.map(|o| o > OSCILLATING),
    )
}

fn turn_rate(m: &MetricsSummary, c: &Context) -> Check {
    let expected = m.speed_mean_last_quarter_m_s.map(|s| s * c.omega0);
    check(
        "turn rate within 5 % of s_k omega0 (4.4)",
        format!(
            "{} against {}",
            show(m.turn_rate_mean_last_quarter_rad_s, " rad/s"),
            show(expected, " rad/s")
        ),
        m.turn_rate_mean_last_quarter_rad_s
            .zip(expected)
            .map(|(t, e)| (t / e - 1.0).abs() < 0.05),
    )
}

fn estimates_vanish(m: &MetricsSummary) -> Check {
    check(
        "estimate errors tend to zero: final velocity error below 0.01 m/s, position below 0.01 m",
        format!(
            "{}, {}",
            show(m.estimate_error_final, " m/s"),
            show(m.position_estimate_error_final_m, " m")
        ),
        m.estimate_error_final
            .zip(m.position_estimate_error_final_m)
            .map(|(v, p)| v < 0.01 && p < 0.01),
    )
}

fn approaches(m: &MetricsSummary) -> Check {
    let (early, late) = (
        m.center_spread_first_quarter_m,
        m.center_spread_last_quarter_m,
    );
    check(
        "approaches the circle: spread falls tenfold from the first to the last quarter, to below 0.15 m",
        format!("{} to {}", show(early, " m"), show(late, " m")),
        early.zip(late).map(|(e, l)| l < e / 10.0 && l < 0.15),
    )
}

fn small_offset(m: &MetricsSummary, c: &Context) -> Check {
    let (what, value) = if c.virtual_vehicles {
        (
            "settles on the virtual vehicle's circle with an offset of the order the tank showed (0.1 m): centre offset below 0.3 m",
            m.virtual_center_offset_m,
        )
    } else {
        (
            "settles on a common circle with an offset of the order the tank showed (0.1 m): centre spread below 0.3 m (last quarter)",
            m.center_spread_last_quarter_m,
        )
    };
    check(what, show(value, " m"), value.map(|v| v < 0.3))
}

fn no_collisions(m: &MetricsSummary) -> Check {
    check(
        "no collisions between boats",
        m.collisions.map_or("n/a".into(), |c| c.to_string()),
        m.collisions.map(|c| c == 0),
    )
}

/// The checks of thesis figure `figure`, or none when it has no criteria here.
pub fn for_figure(figure: &str, m: &MetricsSummary, c: &Context) -> Vec<Check> {
    let mut checks = match figure {
        "2.2" | "3.3" => vec![settles(m)],
        "2.3" => vec![spread_settles(m), radius(m, c)],
        "3.4" => vec![spread_settles(m), radius(m, c), estimates_vanish(m)],
        "4.2" => vec![settles(m), steady(m), no_collisions(m)],
        "4.3" => vec![radius(m, c), turn_rate(m, c), no_collisions(m)],
        "4.4" => vec![oscillates(m)],
        "4.5" => vec![settles(m), steady(m)],
        "4.6" => vec![approaches(m), radius(m, c)],
        "5.7" | "5.9" | "5.11" => vec![settles(m)],
        "5.8" | "5.10" | "5.12" => vec![small_offset(m, c)],
        _ => return Vec::new(),
    };
    // The chapter 4 submarine figures are held to depth within 5 cm; the tank runs of
    // chapter 5 are judged on alignment and offset only (their short crossings start with the
    // depth loop's transient).
    if c.submarine && figure.starts_with("4.") {
        checks.push(depth(m));
    }
    checks
}

/// The verdict over `checks`: `Some(true)` when every one holds, `Some(false)` when one
/// fails, `None` when there are none or a metric is missing.
pub fn verdict(checks: &[Check]) -> Option<bool> {
    if checks.is_empty() {
        return None;
    }
    if checks.iter().any(|c| c.holds == Some(false)) {
        return Some(false);
    }
    checks.iter().all(|c| c.holds == Some(true)).then_some(true)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn context() -> Context {
        Context {
            omega0: 0.25,
            submarine: true,
            virtual_vehicles: false,
        }
    }

    #[test]
    fn the_oscillation_figure_holds_when_the_boats_keep_weaving() {
        let m = MetricsSummary {
            turn_rate_oscillation_last_quarter_rad_s: Some(0.08),
            depth_error_max_m: Some(0.01),
            ..MetricsSummary::default()
        };
        let checks = for_figure("4.4", &m, &context());
        assert_eq!(checks.len(), 2);
        assert_eq!(verdict(&checks), Some(true));
        let steady = MetricsSummary {
            turn_rate_oscillation_last_quarter_rad_s: Some(0.01),
            ..m
        };
        assert_eq!(
            verdict(&for_figure("4.4", &steady, &context())),
            Some(false)
        );
    }

    #[test]
    fn radius_is_judged_against_one_over_omega0() {
        let m = |r| MetricsSummary {
            radius_mean_last_quarter_m: Some(r),
            ..MetricsSummary::default()
        };
        // 1/omega0 = 4 m: 4.19 is inside 5 %, 4.21 outside.
        assert_eq!(radius(&m(4.19), &context()).holds, Some(true));
        assert_eq!(radius(&m(4.21), &context()).holds, Some(false));
        assert_eq!(radius(&MetricsSummary::default(), &context()).holds, None);
    }

    #[test]
    fn missing_metrics_give_no_verdict_and_unknown_figures_no_checks() {
        let checks = for_figure("2.2", &MetricsSummary::default(), &context());
        assert_eq!(checks.len(), 1, "the depth check is for chapter 4 only");
        assert_eq!(verdict(&checks), None);
        assert!(for_figure("9.9", &MetricsSummary::default(), &context()).is_empty());
    }
}
