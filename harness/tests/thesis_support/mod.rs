//! Shared by the thesis_* tests: fly a shipped figure scenario (optionally with another seed or
//! an edited line) with the native controllers, and read back its metrics and timeseries.

#![allow(dead_code)]

use std::path::Path;

use harness::metrics::MetricsSummary;
use harness::run::setup::{run_scenario, RunOptions};
use harness::scenario::{Backend, Scenario};

#[path = "../support/mod.rs"]
mod support;
// Not every test binary that includes this module reads the hulls.
#[allow(unused_imports)]
pub use support::hull_contacts;
pub use support::workspace;
use support::{number_or_nan, rows};

/// One finished run: its metrics and the directory holding its output.
pub struct Flown {
    pub metrics: MetricsSummary,
    pub out: tempfile::TempDir,
}

/// The text of `models/scenarios/<name>.toml` with the vehicle file made absolute, the seed
/// replaced (when given; random initial conditions are drawn from it) and each `(from, to)`
/// replaced once (`from` must occur).
pub fn scenario_text(name: &str, seed: Option<u64>, edits: &[(&str, &str)]) -> String {
    let path = workspace().join(format!("models/scenarios/{name}.toml"));
    let mut text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
    let vehicle = workspace().join("models/albacore.toml");
    text = text.replace(
        "vehicle = \"../albacore.toml\"",
        &format!("vehicle = {:?}", vehicle.to_str().unwrap()),
    );
    if let Some(seed) = seed {
        let line = text
            .lines()
            .find(|l| l.starts_with("seed = "))
            .unwrap_or_else(|| panic!("{name}: no seed line"))
            .to_owned();
        text = text.replacen(&line, &format!("seed = {seed}"), 1);
    }
    for (from, to) in edits {
        assert!(text.contains(from), "{name}: `{from}` not in the scenario");
        text = text.replacen(from, to, 1);
    }
    text
}

/// Fly `name` natively (the FMU flies the same control crate; `run_backends` checks that).
pub fn fly(name: &str, seed: Option<u64>, edits: &[(&str, &str)]) -> Flown {
    let text = scenario_text(name, seed, edits);
    let scenario = Scenario::from_toml_str(&text, Path::new(&format!("{name}.toml")))
        .unwrap_or_else(|e| panic!("{e}"));
    let out = tempfile::tempdir().unwrap();
    let options = RunOptions {
        out_dir: Some(out.path().to_path_buf()),
        backend: Some(Backend::Native),
        ..RunOptions::default()
    };
    let report = run_scenario(&scenario, &options).unwrap_or_else(|e| panic!("{name}: {e}"));
    Flown {
        metrics: report.summary.metrics,
        out,
    }
}

/// A metric that must apply.
pub fn get(value: Option<f64>, what: &str) -> f64 {
    value.unwrap_or_else(|| panic!("{what} is null"))
}

/// Rows of timeseries.csv as (time, vehicle, the named columns), empty cells as NaN.
pub fn columns(dir: &Path, names: &[&str]) -> Vec<(f64, usize, Vec<f64>)> {
    rows(&dir.join("timeseries.csv"), names, number_or_nan)
}
