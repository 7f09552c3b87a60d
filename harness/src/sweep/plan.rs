//! The runs of a sweep: the cartesian product of its axes and its seeds, numbered, and the
//! shard of them one process flies.
//!
//! Run numbering: the first axis varies slowest, the seeds fastest. With axes A (values
//! a0, a1) and B (b0, b1, b2) and seeds 1..3, run 0 is (a0, b0, seed 1), run 1 (a0, b0,
//! seed 2), run 2 (a0, b1, seed 1), ..., run 11 (a1, b2, seed 2). So the seeds of one
//! setting are neighbours in the table.
//!
//! A shard `I/M` is a contiguous block of run indices, `[(I-1) n / M, I n / M)` with integer
//! division, so `cat shard1.csv shard2.csv ... shardM.csv` is the table one process writes
//! (only shard 1 writes the header).

use std::path::{Path, PathBuf};

use toml::Table;

use super::settings::{self, SetValue, Target};
use super::SweepError;
use crate::scenario::Scenario;

/// One axis of the sweep: one or more names set together (a definition file may tie, say,
/// the motion-capture noise and the Kalman filter's noise level), one value tuple per step.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// The names the axis sets, together.
    pub names: Vec<String>,
    targets: Vec<Target>,
    /// `steps[i][n]`: the value of `names[n]` at step i.
    pub steps: Vec<Vec<SetValue>>,
}

impl Axis {
    /// `NAME=V1,V2,...` as given to `--set` (commas inside brackets or quotes do not split).
    pub fn parse(arg: &str) -> Result<Self, SweepError> {
        let Some((name, values)) = arg.split_once('=') else {
            return Err(SweepError::SetSyntax.in_set(arg));
        };
        let name = name.trim();
        let values: Vec<SetValue> = split_values(values)
            .iter()
            .map(|v| SetValue::parse(v))
            .collect();
        if values.iter().any(|v| v.text.is_empty()) {
            return Err(SweepError::EmptyValue.in_set(arg));
        }
        Self::zipped(vec![name.to_owned()], vec![values]).map_err(|e| e.in_set(arg))
    }

    /// An axis that sets every `names[n]` to `columns[n][i]` at step i.
    pub fn zipped(names: Vec<String>, columns: Vec<Vec<SetValue>>) -> Result<Self, SweepError> {
        let targets = names
            .iter()
            .map(|n| settings::target(n))
            .collect::<Result<Vec<_>, _>>()?;
        let steps = columns.first().map_or(0, Vec::len);
        if steps == 0 {
            return Err(SweepError::NoValues(names));
        }
        if let Some((n, c)) = names.iter().zip(&columns).find(|(_, c)| c.len() != steps) {
            return Err(SweepError::UnevenAxis {
                name: n.clone(),
                count: c.len(),
                first: names[0].clone(),
                steps,
            });
        }
        Ok(Self {
            names,
            targets,
            steps: (0..steps)
                .map(|i| columns.iter().map(|c| c[i].clone()).collect())
                .collect(),
        })
    }
}

/// Split `a,b,[c,d],"e,f"` at the top-level commas.
fn split_values(text: &str) -> Vec<String> {
    let (mut out, mut current, mut depth, mut quoted) = (Vec::new(), String::new(), 0i32, false);
    for c in text.chars() {
        match c {
            '"' => quoted = !quoted,
            '[' | '{' if !quoted => depth += 1,
            ']' | '}' if !quoted => depth -= 1,
            ',' if !quoted && depth == 0 => {
                out.push(std::mem::take(&mut current));
                continue;
            }
            _ => {}
        }
        current.push(c);
    }
    out.push(current);
    out
}

/// `A..B` (A to B - 1), `A..=B` (A to B) or a single seed `A`.
pub fn parse_seeds(text: &str) -> Result<Vec<u64>, SweepError> {
    let number = |s: &str| {
        s.trim()
            .parse::<u64>()
            .ok()
            .filter(|&v| i64::try_from(v).is_ok())
            .ok_or_else(|| SweepError::NotASeed {
                text: text.to_owned(),
                seed: s.trim().to_owned(),
            })
    };
    let seeds: Vec<u64> = if let Some((a, b)) = text.split_once("..=") {
        (number(a)?..=number(b)?).collect()
    } else if let Some((a, b)) = text.split_once("..") {
        (number(a)?..number(b)?).collect()
    } else {
        vec![number(text)?]
    };
    if seeds.is_empty() {
        return Err(SweepError::EmptySeeds(text.to_owned()));
    }
    Ok(seeds)
}

/// `--shard I/M`: the I-th (1-based) of M contiguous blocks of runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// The shard, from 1.
    pub index: usize,
    /// The number of shards.
    pub count: usize,
}

impl Shard {
    /// `I/M`, as given to `--shard`.
    pub fn parse(text: &str) -> Result<Self, SweepError> {
        let parsed = text
            .split_once('/')
            .and_then(|(i, m)| Some((i.trim().parse().ok()?, m.trim().parse().ok()?)));
        match parsed {
            Some((index, count)) if count >= 1 && (1..=count).contains(&index) => {
                Ok(Self { index, count })
            }
            _ => Err(SweepError::Shard(text.to_owned())),
        }
    }

    /// The whole sweep.
    pub const ALL: Self = Self { index: 1, count: 1 };

    /// The run indices of this shard among `total`.
    pub fn range(&self, total: usize) -> std::ops::Range<usize> {
        let start = (self.index - 1) * total / self.count;
        let end = self.index * total / self.count;
        start..end
    }
}

/// Run number `index`: its seed and the step of every axis.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RunSpec {
    /// The run's number.
    pub index: usize,
    /// Its seed.
    pub seed: u64,
    /// The step of each axis.
    pub steps: Vec<usize>,
}

/// A checked sweep: the base scenario's document, its axes and seeds.
#[derive(Clone, Debug)]
pub struct Plan {
    /// The base scenario.
    pub scenario_file: PathBuf,
    base: Table,
    /// The axes, the first varying slowest.
    pub axes: Vec<Axis>,
    /// The seeds, varying fastest.
    pub seeds: Vec<u64>,
}

impl Plan {
    /// Read the base scenario and check that it, and every value of every axis on its own,
    /// makes a valid scenario. Errors name the file or the `--set` and the value.
    pub fn new(scenario_file: &Path, axes: Vec<Axis>, seeds: Vec<u64>) -> Result<Self, SweepError> {
        Scenario::from_file(scenario_file).map_err(SweepError::Scenario)?;
        let text = std::fs::read_to_string(scenario_file).map_err(|error| SweepError::Read {
            path: scenario_file.to_path_buf(),
            error,
        })?;
        let base: Table = toml::from_str(&text)
            .map_err(|e| SweepError::ScenarioToml(e.message().to_owned()).in_file(scenario_file))?;
        let mut seen: Vec<&str> = Vec::new();
        for name in axes.iter().flat_map(|a| &a.names) {
            if seen.contains(&name.as_str()) {
                return Err(SweepError::SetTwice(name.clone()));
            }
            seen.push(name);
        }
        let plan = Self {
            scenario_file: scenario_file.to_path_buf(),
            base,
            axes,
            seeds,
        };
        for axis in &plan.axes {
            for step in &axis.steps {
                for ((name, target), value) in axis.names.iter().zip(&axis.targets).zip(step) {
                    let mut doc = plan.base.clone();
                    settings::apply(&mut doc, target, &value.value)
                        .and_then(|()| plan.check(&doc))
                        .map_err(|e| e.in_set(format!("{name}={}", value.text)))?;
                }
            }
        }
        Ok(plan)
    }

    /// Number of runs.
    pub fn len(&self) -> usize {
        self.axes.iter().map(|a| a.steps.len()).product::<usize>() * self.seeds.len()
    }

    /// No runs.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The CSV columns of the settings, one per name, axis by axis.
    pub fn setting_names(&self) -> Vec<&str> {
        self.axes
            .iter()
            .flat_map(|a| a.names.iter().map(String::as_str))
            .collect()
    }

    /// Run number `index` (< [`Self::len`]).
    pub fn run(&self, index: usize) -> RunSpec {
        let mut rest = index;
        let seed = self.seeds[rest % self.seeds.len()];
        rest /= self.seeds.len();
        let mut steps = vec![0; self.axes.len()];
        for (i, axis) in self.axes.iter().enumerate().rev() {
            steps[i] = rest % axis.steps.len();
            rest /= axis.steps.len();
        }
        RunSpec { index, seed, steps }
    }

    /// The values of the settings of `run`, in [`Self::setting_names`] order.
    pub fn values(&self, run: &RunSpec) -> Vec<&SetValue> {
        self.axes
            .iter()
            .zip(&run.steps)
            .flat_map(|(a, &s)| a.steps[s].iter())
            .collect()
    }

    /// The checked scenario of `run`.
    pub fn scenario(&self, run: &RunSpec) -> Result<Scenario, SweepError> {
        let mut doc = self.base.clone();
        doc.insert("seed".into(), toml::Value::Integer(run.seed as i64));
        for (axis, &step) in self.axes.iter().zip(&run.steps) {
            for (target, value) in axis.targets.iter().zip(&axis.steps[step]) {
                settings::apply(&mut doc, target, &value.value)?;
            }
        }
        let text = toml::to_string(&doc).map_err(SweepError::WriteScenario)?;
        Scenario::from_toml_str(&text, &self.scenario_file).map_err(describe)
    }

    fn check(&self, doc: &Table) -> Result<(), SweepError> {
        let text = toml::to_string(doc).map_err(SweepError::WriteScenario)?;
        let scenario = Scenario::from_toml_str(&text, &self.scenario_file).map_err(describe)?;
        crate::run::vehicle_params(&scenario)
            .map(drop)
            .map_err(|e| SweepError::SetScenario {
                key: None,
                message: e.message,
            })
    }
}

/// A scenario error of a modified document: its key and message (its line numbers are those
/// of the rewritten text, not of the file).
fn describe(e: crate::scenario::ScenarioError) -> SweepError {
    SweepError::SetScenario {
        key: e.key,
        message: e.message,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeds_follow_rust_ranges() {
        assert_eq!(parse_seeds("1..4").unwrap(), vec![1, 2, 3]);
        assert_eq!(parse_seeds("1..=4").unwrap(), vec![1, 2, 3, 4]);
        assert_eq!(parse_seeds(" 7 ").unwrap(), vec![7]);
        assert!(parse_seeds("4..4")
            .unwrap_err()
            .to_string()
            .contains("empty"));
        assert!(parse_seeds("a..4").unwrap_err().to_string().contains("`a`"));
        assert!(parse_seeds("-1..4").is_err());
    }

    #[test]
    fn shards_are_contiguous_and_cover_every_run_once() {
        for total in [0, 1, 7, 10, 11] {
            for count in 1..=5 {
                let mut next = 0;
                for index in 1..=count {
                    let r = Shard { index, count }.range(total);
                    assert_eq!(r.start, next);
                    next = r.end;
                }
                assert_eq!(next, total);
            }
        }
        assert_eq!(Shard::parse("2/3").unwrap(), Shard { index: 2, count: 3 });
        for bad in ["0/3", "4/3", "1/0", "x", "1/"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn values_split_at_top_level_commas() {
        assert_eq!(
            split_values("1, [2,3] ,\"a,b\""),
            vec!["1", " [2,3] ", "\"a,b\""]
        );
    }

    #[test]
    fn zipped_axes_need_equal_lengths() {
        let v = |t: &str| SetValue::parse(t);
        let err = Axis::zipped(
            vec!["K".into(), "K2".into()],
            vec![vec![v("1"), v("2")], vec![v("3")]],
        )
        .unwrap_err()
        .to_string();
        assert!(err.contains("`K2` has 1 values but `K` has 2"), "{err}");
        let err = Axis::parse("K").unwrap_err().to_string();
        assert!(err.contains("NAME=V1"), "{err}");
        let err = Axis::parse("K=1,,2").unwrap_err().to_string();
        assert!(err.contains("empty value"), "{err}");
    }
}
