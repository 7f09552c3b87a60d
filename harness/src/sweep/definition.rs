//! Sweep definition files (`models/sweeps/*.toml`): a named sweep that `harness sweep
//! --definition FILE` runs and `harness report` renders as a section.
//!
//! ```toml
//! name = "estimators"                 # the section and the CSV's name
//! title = "Estimator comparison"
//! description = "..."
//! scenario = "models/sweeps/scenarios/estimators_parallel_sub.toml"
//! seeds = "1..4"                      # the default size (as --seeds)
//! full_seeds = "1..21"                # with --full
//! compare = "observer_kind"           # the setting compared side by side in the report
//! [labels]                            # optional names of the compared values
//! "1" = "(3.9), the thesis"
//! [[axis]]                            # one axis per table, first varies slowest;
//! box_size = [4.0, 8.0]               # several keys in one table are set together
//!                                     # (their columns in alphabetical order)
//! [[axis]]
//! "mocap.position_noise_std" = [0.0, 0.01]
//! ekf_position_noise = [0.001, 0.01]
//! ```
//! Paths are relative to the current directory (the project root), like scenario files.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::plan::{parse_seeds, Axis, Plan};
use super::settings::SetValue;
use super::SweepError;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct DefinitionFile {
    name: String,
    #[serde(default)]
    title: String,
    #[serde(default)]
    description: String,
    scenario: String,
    seeds: String,
    full_seeds: Option<String>,
    compare: Option<String>,
    #[serde(default)]
    labels: BTreeMap<String, String>,
    #[serde(default, rename = "axis")]
    axes: Vec<toml::Table>,
}

/// A checked sweep definition.
#[derive(Clone, Debug)]
pub struct Definition {
    /// The definition file.
    pub file: PathBuf,
    /// The sweep's name: its table is `NAME.csv`.
    pub name: String,
    /// The title the report gives it.
    pub title: String,
    /// What it shows, for the report.
    pub description: String,
    /// The base scenario (relative to the working directory).
    pub scenario: PathBuf,
    /// The seeds of a default run.
    pub seeds: Vec<u64>,
    /// The seeds of a `--full` run.
    pub full_seeds: Vec<u64>,
    /// The setting whose values the report compares side by side.
    pub compare: Option<String>,
    /// Display names of the compared values, by value text.
    pub labels: BTreeMap<String, String>,
    /// The axes, the first varying slowest.
    pub axes: Vec<Axis>,
}

impl Definition {
    /// Read and check `path`; errors name the file and the key.
    pub fn from_file(path: &Path) -> Result<Self, SweepError> {
        let at = |e: SweepError| e.in_file(path);
        let text = std::fs::read_to_string(path).map_err(|e| at(SweepError::ReadDefinition(e)))?;
        let raw: DefinitionFile =
            toml::from_str(&text).map_err(|e| at(SweepError::DefinitionToml(e)))?;
        if raw.name.is_empty()
            || !raw
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-'))
        {
            return Err(at(SweepError::BadName(raw.name).at_key("name")));
        }
        let seeds = parse_seeds(&raw.seeds).map_err(|e| at(e.at_key("seeds")))?;
        let full_seeds = match &raw.full_seeds {
            Some(s) => parse_seeds(s).map_err(|e| at(e.at_key("full_seeds")))?,
            None => seeds.clone(),
        };
        let mut axes = Vec::new();
        for (i, table) in raw.axes.iter().enumerate() {
            let mut names = Vec::new();
            let mut columns = Vec::new();
            for (name, values) in table {
                let toml::Value::Array(values) = values else {
                    return Err(at(SweepError::NotAList.at_key(format!("axis[{i}].{name}"))));
                };
                names.push(name.clone());
                columns.push(values.iter().cloned().map(SetValue::from_value).collect());
            }
            axes.push(Axis::zipped(names, columns).map_err(|e| {
                at(SweepError::Axis {
                    index: i,
                    error: Box::new(e),
                })
            })?);
        }
        if let Some(c) = &raw.compare {
            if !axes.iter().any(|a| a.names.contains(c)) {
                return Err(at(SweepError::NoSuchAxis(c.clone()).at_key("compare")));
            }
        }
        Ok(Self {
            file: path.to_path_buf(),
            name: raw.name,
            title: raw.title,
            description: raw.description,
            scenario: PathBuf::from(raw.scenario),
            seeds,
            full_seeds,
            compare: raw.compare,
            labels: raw.labels,
            axes,
        })
    }

    /// The plan with the default or the full seeds.
    pub fn plan(&self, full: bool) -> Result<Plan, SweepError> {
        let seeds = if full { &self.full_seeds } else { &self.seeds };
        Plan::new(&self.scenario, self.axes.clone(), seeds.clone())
            .map_err(|e| e.in_file(&self.file))
    }

    /// The label of a compared value.
    pub fn label<'a>(&'a self, value: &'a str) -> &'a str {
        self.labels.get(value).map_or(value, String::as_str)
    }
}
