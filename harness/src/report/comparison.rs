//! A sweep definition's section of the report: the runs grouped by every setting but the
//! compared one (`compare`, e.g. `observer_kind`), the compared values side by side with
//! their convergence, time to |p_theta| > 0.99 and estimate errors, who wins where, and the
//! runs that oscillate.

use std::fmt::Write;

use super::checks::OSCILLATING;
use super::html::escape;
use crate::sweep::definition::Definition;
use crate::sweep::table::Row;

/// The figures of one compared value at one setting, over its seeds.
#[derive(Clone, Debug, PartialEq)]
pub struct Cell {
    /// The compared value (its label in the table).
    pub value: String,
    /// Runs at this setting and value.
    pub runs: usize,
    /// Runs whose |p_theta| settled above 0.99 and stayed there for at least the last
    /// quarter of the run ([`converged`]).
    pub converged: usize,
    /// Median settling time of the converged runs, s.
    pub median_time_s: Option<f64>,
    /// Means over the runs of the last-half mean estimate errors (m/s, m).
    pub velocity_error: Option<f64>,
    /// Means over the runs of the last-half mean position-estimate errors, m.
    pub position_error: Option<f64>,
    /// Runs whose turn rates keep oscillating (figure 4.4's criterion).
    pub oscillating: usize,
    /// Runs that stopped with an error.
    pub failed: usize,
}

/// One setting of the other axes, with a cell per compared value.
#[derive(Clone, Debug, PartialEq)]
pub struct Group {
    /// The other axes' `(name, value text)`.
    pub setting: Vec<(String, String)>,
    /// One cell per compared value.
    pub cells: Vec<Cell>,
}

impl Group {
    /// The value that converges most often, faster on a tie; `None` if none converged.
    pub fn fastest(&self) -> Option<&Cell> {
        self.cells
            .iter()
            .filter(|c| c.converged > 0)
            .min_by(|a, b| {
                b.converged.cmp(&a.converged).then(
                    a.median_time_s
                        .unwrap_or(f64::INFINITY)
                        .total_cmp(&b.median_time_s.unwrap_or(f64::INFINITY)),
                )
            })
    }

    /// The value with the smallest mean position-estimate error.
    pub fn best_estimate(&self) -> Option<&Cell> {
        self.cells
            .iter()
            .filter(|c| c.position_error.is_some())
            .min_by(|a, b| {
                a.position_error
                    .unwrap_or(f64::INFINITY)
                    .total_cmp(&b.position_error.unwrap_or(f64::INFINITY))
            })
    }
}

/// Settled above 0.99 by three quarters of the run: a run that merely re-enters the band
/// near its end (the weaving of figure 4.4) has not converged.
pub fn converged(row: &Row) -> Option<f64> {
    row.flight
        .metrics
        .time_to_order_0_99_s
        .filter(|&t| t <= 0.75 * row.flight.duration_s)
}

fn oscillating(row: &Row) -> bool {
    row.flight
        .metrics
        .turn_rate_oscillation_last_quarter_rad_s
        .is_some_and(|o| o > OSCILLATING)
}

fn mean(values: impl Iterator<Item = f64>) -> Option<f64> {
    let v: Vec<f64> = values.filter(|v| v.is_finite()).collect();
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

fn median(mut v: Vec<f64>) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    Some(if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    })
}

/// `(name, value)` of the settings that define a group.
type Setting = Vec<(String, String)>;
/// The rows of one group by compared value.
type ByValue<'a> = Vec<(String, Vec<&'a Row>)>;

/// Group `rows` by every setting but `compare`, in run order.
#[expect(clippy::expect_used, reason = "the element was pushed the line before")]
pub fn group(rows: &[Row], compare: &str) -> Vec<Group> {
    let mut groups: Vec<Group> = Vec::new();
    let key = |r: &Row| -> Vec<(String, String)> {
        r.settings
            .iter()
            .filter(|(n, _)| n != compare)
            .cloned()
            .collect()
    };
    let mut members: Vec<(Setting, ByValue)> = Vec::new();
    for row in rows {
        let k = key(row);
        let value = row.setting(compare).unwrap_or("").to_owned();
        let entry = match members.iter_mut().position(|(g, _)| *g == k) {
            Some(i) => &mut members[i].1,
            None => {
                members.push((k, Vec::new()));
                &mut members.last_mut().expect("just pushed").1
            }
        };
        match entry.iter_mut().find(|(v, _)| *v == value) {
            Some((_, list)) => list.push(row),
            None => entry.push((value, vec![row])),
        }
    }
    for (setting, values) in members {
        let cells = values
            .into_iter()
            .map(|(value, rows)| {
                let finished: Vec<&&Row> =
                    rows.iter().filter(|r| r.flight.error.is_none()).collect();
                Cell {
                    value,
                    runs: rows.len(),
                    converged: finished.iter().filter(|r| converged(r).is_some()).count(),
                    median_time_s: median(finished.iter().filter_map(|r| converged(r)).collect()),
                    velocity_error: mean(
                        finished
                            .iter()
                            .filter_map(|r| r.flight.last_half.velocity_error_mean),
                    ),
                    position_error: mean(
                        finished
                            .iter()
                            .filter_map(|r| r.flight.last_half.position_error_mean),
                    ),
                    oscillating: finished.iter().filter(|r| oscillating(r)).count(),
                    failed: rows.len() - finished.len(),
                }
            })
            .collect();
        groups.push(Group { setting, cells });
    }
    groups
}

fn num(v: Option<f64>, digits: usize) -> String {
    v.map_or("–".to_owned(), |v| format!("{v:.digits$}"))
}

/// The section's HTML: description, the comparison table, the winners, the oscillating runs.
pub fn render(
    def: &Definition,
    rows: &[Row],
    csv_link: &str,
    wall_time_s: f64,
    full: bool,
) -> String {
    let mut h = String::new();
    let title = if def.title.is_empty() {
        &def.name
    } else {
        &def.title
    };
    let _ = writeln!(h, "<section id=\"sweep-{}\">", escape(&def.name));
    let _ = writeln!(h, "<h2>{}</h2>", escape(title));
    let _ = writeln!(h, "<p>{}</p>", escape(&def.description));
    let seeds = if full { &def.full_seeds } else { &def.seeds };
    let _ = writeln!(
        h,
        "<p class=\"meta\">Sweep definition <code>{}</code> on <code>{}</code>: {} runs ({} seeds per setting{}), {:.1} s. Every run: <a href=\"{}\">{}</a>.</p>",
        escape(&def.file.display().to_string()),
        escape(&def.scenario.display().to_string()),
        rows.len(),
        seeds.len(),
        if full { ", --full" } else { "; --full for more" },
        wall_time_s,
        escape(csv_link),
        escape(csv_link)
    );
    let Some(compare) = &def.compare else {
        h.push_str("<p>No compared setting (`compare`): see the CSV.</p>\n</section>\n");
        return h;
    };
    let groups = group(rows, compare);
    let _ = writeln!(
        h,
        "<p>Per setting and {}: runs converged (|p_theta| settled above 0.99 and stayed there for at least the last quarter of the run), median time to settle over those, mean estimate errors over the second half (velocity m/s, position m, over all observing pairs), runs whose turn rates keep oscillating (RMS above {OSCILLATING} rad/s over the last quarter, figure 4.4's criterion). <b>Bold</b>: fastest to converge (most runs, then shortest median) and smallest position error.</p>",
        escape(compare)
    );
    h.push_str("<table>\n<tr>");
    let setting_names: Vec<&String> = groups
        .first()
        .map(|g| g.setting.iter().map(|(n, _)| n).collect())
        .unwrap_or_default();
    for n in &setting_names {
        let _ = write!(h, "<th>{}</th>", escape(n));
    }
    let _ = writeln!(
        h,
        "<th>{}</th><th>converged</th><th>median time to 0.99 (s)</th><th>velocity error (m/s)</th><th>position error (m)</th><th>oscillating</th></tr>",
        escape(compare)
    );
    for g in &groups {
        let fastest = g.fastest().map(|c| c.value.clone());
        let best = g.best_estimate().map(|c| c.value.clone());
        for (i, c) in g.cells.iter().enumerate() {
            h.push_str("<tr>");
            if i == 0 {
                for (_, v) in &g.setting {
                    let _ = write!(h, "<td rowspan=\"{}\">{}</td>", g.cells.len(), escape(v));
                }
            }
            let bold = |on: bool, s: String| if on { format!("<b>{s}</b>") } else { s };
            let is_fast = fastest.as_deref() == Some(c.value.as_str());
            let is_best = best.as_deref() == Some(c.value.as_str());
            let _ = writeln!(
                h,
                "<td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                escape(def.label(&c.value)),
                bold(
                    is_fast,
                    format!(
                        "{} of {}{}",
                        c.converged,
                        c.runs,
                        if c.failed > 0 {
                            format!(" ({} failed)", c.failed)
                        } else {
                            String::new()
                        }
                    )
                ),
                bold(is_fast, num(c.median_time_s, 1)),
                num(c.velocity_error, 3),
                bold(is_best, num(c.position_error, 4)),
                c.oscillating
            );
        }
    }
    h.push_str("</table>\n");
    // Who wins how often.
    let mut tally: Vec<(String, usize, usize)> = Vec::new();
    for g in &groups {
        for (winner, slot) in [(g.fastest(), 1), (g.best_estimate(), 2)] {
            if let Some(c) = winner {
                let i = match tally.iter().position(|(v, _, _)| *v == c.value) {
                    Some(i) => i,
                    None => {
                        tally.push((c.value.clone(), 0, 0));
                        tally.len() - 1
                    }
                };
                if slot == 1 {
                    tally[i].1 += 1;
                } else {
                    tally[i].2 += 1;
                }
            }
        }
    }
    h.push_str("<p>Wins over the ");
    let _ = write!(h, "{} settings: ", groups.len());
    let parts: Vec<String> = tally
        .iter()
        .map(|(v, fast, best)| {
            format!(
                "{}: fastest in {fast}, best estimate in {best}",
                escape(def.label(v))
            )
        })
        .collect();
    h.push_str(&parts.join("; "));
    h.push_str(".</p>\n");
    let osc: Vec<&Row> = rows.iter().filter(|r| oscillating(r)).collect();
    let _ = writeln!(
        h,
        "<h3>Runs that keep oscillating ({} of {})</h3>",
        osc.len(),
        rows.len()
    );
    if osc.is_empty() {
        h.push_str("<p>None.</p>\n");
    } else {
        h.push_str("<table>\n<tr><th>run</th><th>seed</th>");
        if let Some(r) = osc.first() {
            for (n, _) in &r.settings {
                let _ = write!(h, "<th>{}</th>", escape(n));
            }
        }
        h.push_str("<th>turn-rate oscillation (rad/s RMS)</th><th>|p_theta| range, last quarter</th><th>settled</th></tr>\n");
        for r in osc {
            let _ = write!(h, "<tr><td>{}</td><td>{}</td>", r.run.index, r.run.seed);
            for (n, v) in &r.settings {
                let shown = if n == compare { def.label(v) } else { v };
                let _ = write!(h, "<td>{}</td>", escape(shown));
            }
            let m = &r.flight.metrics;
            let _ = writeln!(
                h,
                "<td>{}</td><td>{}</td><td>{}</td></tr>",
                num(m.turn_rate_oscillation_last_quarter_rad_s, 3),
                num(m.order_parameter_range_last_quarter, 4),
                m.time_to_order_0_99_s
                    .map_or("no".to_owned(), |t| format!("at {t:.1} s"))
            );
        }
        h.push_str("</table>\n");
    }
    let failed: Vec<&Row> = rows.iter().filter(|r| r.flight.error.is_some()).collect();
    if !failed.is_empty() {
        let _ = writeln!(h, "<h3>Failed runs ({})</h3>\n<ul>", failed.len());
        for r in failed {
            let _ = writeln!(
                h,
                "<li>run {}: <span class=\"error\">{}</span></li>",
                r.run.index,
                escape(r.flight.error.as_deref().unwrap_or(""))
            );
        }
        h.push_str("</ul>\n");
    }
    h.push_str("</section>\n");
    h
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::fly::{Flight, LastHalf};
    use crate::sweep::plan::RunSpec;

    fn row(index: usize, b: &str, kind: &str, time: Option<f64>, pos: f64) -> Row {
        let mut flight = Flight {
            duration_s: 40.0,
            ..Flight::default()
        };
        flight.metrics.time_to_order_0_99_s = time;
        flight.last_half = LastHalf {
            position_error_mean: Some(pos),
            ..LastHalf::default()
        };
        Row {
            run: RunSpec {
                index,
                seed: 1,
                steps: vec![],
            },
            settings: vec![("box".into(), b.into()), ("kind".into(), kind.into())],
            flight,
        }
    }

    #[test]
    fn groups_compare_values_by_the_other_settings() {
        let rows = vec![
            row(0, "4", "1", None, 0.3),
            row(1, "4", "1", Some(10.0), 0.1),
            row(2, "4", "2", Some(6.0), 0.02),
            row(3, "4", "2", Some(8.0), 0.04),
            row(4, "8", "1", Some(3.0), 0.5),
            // Settled only in the last quarter (after 30 s of 40): not converged.
            row(6, "8", "2", Some(35.0), 0.01),
            row(5, "8", "2", None, 0.01),
        ];
        let groups = group(&rows, "kind");
        assert_eq!(groups.len(), 2);
        let g = &groups[0];
        assert_eq!(g.setting, vec![("box".to_owned(), "4".to_owned())]);
        assert_eq!(g.cells[0].converged, 1);
        assert_eq!(g.cells[1].converged, 2);
        assert_eq!(g.cells[1].median_time_s, Some(7.0));
        assert!((g.cells[0].position_error.unwrap() - 0.2).abs() < 1e-15);
        assert_eq!(g.fastest().unwrap().value, "2");
        assert_eq!(g.best_estimate().unwrap().value, "2");
        // Box 8: kind 1 is the only one that converged; kind 2 estimates best.
        assert_eq!(
            (groups[1].cells[1].runs, groups[1].cells[1].converged),
            (2, 0)
        );
        assert_eq!(groups[1].fastest().unwrap().value, "1");
        assert_eq!(groups[1].best_estimate().unwrap().value, "2");
    }
}
