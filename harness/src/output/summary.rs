//! `summary.json`: what ran, how long it took, the metrics, and the error if the run stopped.

use std::path::Path;

use serde::Serialize;

use crate::metrics::MetricsSummary;

/// The contents of `summary.json`.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    /// The scenario's name.
    pub scenario: String,
    /// The scenario's description.
    pub description: String,
    /// The scenario file.
    pub scenario_file: String,
    /// `"submarine"` or `"particle"`.
    pub plant: String,
    /// The particle model's steering order, 1 (2.1) or 2 (2.5); null for the submarine.
    pub particle_order: Option<u8>,
    /// Number of controlled vehicles.
    pub vehicles: usize,
    /// Number of `[[virtual]]` vehicles.
    pub virtual_vehicles: usize,
    /// Requested simulated time, s.
    pub duration_s: f64,
    /// Simulated time actually reached, s (less than `duration_s` after an error).
    pub simulated_s: f64,
    /// The scenario's seed of every random draw (initial conditions, sensor noise).
    pub seed: u64,
    /// `"fmu"` or `"native"`.
    pub controller: String,
    /// The FMU flown by the `fmu` backend.
    pub fmu: Option<String>,
    /// The rates of the run, Hz.
    pub rates_hz: Rates,
    /// The scenario's `controller.latency` (not counting the coupling's period).
    pub latency_periods: u32,
    /// `"sequential"` or `"jacobi"` (`[coupling] mode`).
    pub coupling: String,
    /// Wall-clock time of the loop, s.
    pub wall_time_s: f64,
    /// Simulated seconds per wall-clock second.
    pub realtime_factor: f64,
    /// The formation metrics of the run (over the samples reached).
    pub metrics: MetricsSummary,
    /// Set when the run stopped early.
    pub error: Option<RunFailure>,
}

/// The rates of `summary.json`'s `rates_hz`, Hz.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Rates {
    /// The physics (base) rate.
    pub physics: u32,
    /// The submarine autopilot's rate.
    pub autopilot: u32,
    /// The controllers' rate.
    pub control: u32,
    /// The motion capture's rate.
    pub mocap: u32,
    /// The rate of `timeseries.csv` and the metrics.
    pub log: u32,
}

/// Why and when a run stopped.
#[derive(Clone, Debug, Serialize)]
pub struct RunFailure {
    /// The error's text.
    pub message: String,
    /// Simulated time of the failure, s.
    pub time_s: f64,
}

impl Summary {
    /// Write as pretty JSON to `path`.
    pub fn write(&self, path: &Path) -> std::io::Result<()> {
        let text = serde_json::to_string_pretty(self).map_err(std::io::Error::other)?;
        std::fs::write(path, text + "\n")
    }
}
