//! Shared by the harness's integration tests: the workspace root, the packed controller FMU,
//! a native run of a scenario read back from its `summary.json`, and the rows of a
//! `timeseries.csv`.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use harness::run::setup::{run_scenario, RunOptions};
use harness::scenario::{Backend, Scenario};

/// The workspace root (where `models/` is).
pub fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

/// The packed controller FMU where `pack` puts it, packed by cargo when missing.
pub fn controller_fmu() -> PathBuf {
    let root = workspace();
    let target =
        std::env::var_os("CARGO_TARGET_DIR").map_or_else(|| root.join("target"), |d| root.join(d));
    let fmu = target.join("fmu/FormationController.fmu");
    if !fmu.exists() {
        let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
        let status = std::process::Command::new(cargo)
            .current_dir(&root)
            .args(["run", "--release", "-p", "controller_fmu", "--bin", "pack"])
            .status()
            .unwrap();
        assert!(
            status.success() && fmu.exists(),
            "could not pack {}",
            fmu.display()
        );
    }
    fmu
}

/// Fly `scenario` with the native controllers into `dir`; its `summary.json`.
pub fn run_native(scenario: &Scenario, dir: &Path) -> serde_json::Value {
    let options = RunOptions {
        out_dir: Some(dir.to_path_buf()),
        backend: Some(Backend::Native),
        ..RunOptions::default()
    };
    run_scenario(scenario, &options).unwrap_or_else(|e| panic!("{e}"));
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

/// Rows of the timeseries at `path` as (time, vehicle, the named columns), each named cell
/// read by `cell` ([`number`] or [`number_or_nan`]).
pub fn rows(path: &Path, names: &[&str], cell: fn(&str) -> f64) -> Vec<(f64, usize, Vec<f64>)> {
    let mut reader = csv::Reader::from_path(path).unwrap();
    let header = reader.headers().unwrap().clone();
    let index: Vec<usize> = names
        .iter()
        .map(|n| header.iter().position(|h| h == *n).unwrap())
        .collect();
    reader
        .records()
        .map(|r| {
            let r = r.unwrap();
            (
                r[0].parse().unwrap(),
                r[1].parse().unwrap(),
                index.iter().map(|&i| cell(&r[i])).collect(),
            )
        })
        .collect()
}

/// A cell that must hold a number.
pub fn number(cell: &str) -> f64 {
    cell.parse().unwrap()
}

/// A cell that holds a number or is empty (NaN).
pub fn number_or_nan(cell: &str) -> f64 {
    cell.parse().unwrap_or(f64::NAN)
}
