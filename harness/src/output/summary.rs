//! `summary.json`: what ran, how long it took, the metrics, and the error if the run stopped.

use std::path::Path;

use serde::Serialize;

use crate::metrics::MetricsSummary;

/// The contents of `summary.json`.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    /// The scenario's name.
    pub scenario: String,
    pub description: String,
    /// The scenario file.
    pub scenario_file: String,
    /// `"submarine"` or `"particle"`.
    pub plant: String,
    /// The particle model's steering order, 1 (2.1) or 2 (2.5); null for the submarine.
    pub particle_order: Option<u8>,
    /// Number of controlled vehicles.
    pub vehicles: usize,
    pub virtual_vehicles: usize,
    /// Requested simulated time, s.
    pub duration_s: f64,
    /// Simulated time actually reached, s (less than `duration_s` after an error).
    pub simulated_s: f64,
    pub seed: u64,
    /// `"fmu"` or `"native"`.
    pub controller: String,
    /// The FMU flown by the `fmu` backend.
    pub fmu: Option<String>,
    pub rates_hz: Rates,
    /// The scenario's `controller.latency` (not counting the coupling's period).
    pub latency_periods: u32,
    /// `"sequential"` or `"jacobi"` (`[coupling] mode`).
    pub coupling: String,
    pub wall_time_s: f64,
    /// Simulated seconds per wall-clock second.
    pub realtime_factor: f64,
    pub metrics: MetricsSummary,
    /// Set when the run stopped early.
    pub error: Option<RunFailure>,
}

#[derive(Clone, Copy, Debug, Serialize)]
pub struct Rates {
    pub physics: u32,
    pub autopilot: u32,
    pub control: u32,
    pub mocap: u32,
    pub log: u32,
}

/// Why and when a run stopped.
#[derive(Clone, Debug, Serialize)]
pub struct RunFailure {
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
