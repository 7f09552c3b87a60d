//! One run of a sweep, in memory: the loop of `harness run` with the same backends and the
//! same metrics, but no timeseries, plots or summary on disk (unless `--keep-runs`).

use std::path::{Path, PathBuf};

use crate::metrics::{MetricsSummary, Recorder};
use crate::run::execute::{metrics_config, schedule};
use crate::run::setup::{build_controllers, build_plant, run_scenario, RunOptions};
use crate::run::{fly, vehicle_params, Schedule};
use crate::scenario::{Backend, Scenario};

/// How the runs of a sweep are flown.
#[derive(Clone, Debug, Default)]
pub struct FlyOptions {
    /// Override the scenario's controller backend.
    pub backend: Option<Backend>,
    /// Override the scenario's FMU.
    pub fmu: Option<PathBuf>,
}

/// What one run gave: the metrics of `summary.json`, the sweep's own figures over the second
/// half, and the error if it stopped early (metrics then cover the samples so far).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Flight {
    /// The scenario's duration, s (0 when it could not be built).
    pub duration_s: f64,
    /// The run's metrics (those of `summary.json`).
    pub metrics: MetricsSummary,
    /// Figures over the second half of the run.
    pub last_half: LastHalf,
    /// Why the run stopped early, or could not start.
    pub error: Option<String>,
}

/// Figures over the samples at t >= (last sample time) / 2, beyond `summary.json`: they tell
/// a run that settled from one that oscillates, and average the estimate errors instead of
/// taking one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LastHalf {
    /// min and max of |p_theta|: a settled run has both above 0.99; an oscillating one
    /// swings between them.
    pub order_min: Option<f64>,
    /// The largest |p_theta| over the second half.
    pub order_max: Option<f64>,
    /// Mean over the observing pairs and the samples of the velocity-estimate error, m/s.
    pub velocity_error_mean: Option<f64>,
    /// The same for the position-estimate error, m.
    pub position_error_mean: Option<f64>,
}

impl Flight {
    fn failed(message: String) -> Self {
        Self {
            error: Some(message),
            ..Self::default()
        }
    }
}

/// Fly `scenario` in memory.
pub fn fly_in_memory(scenario: &Scenario, options: &FlyOptions) -> Flight {
    let params = match vehicle_params(scenario) {
        Ok(p) => p,
        Err(e) => return Flight::failed(e.to_string()),
    };
    let backend = options.backend.unwrap_or(scenario.controller.backend);
    let fmu = options.fmu.as_deref().unwrap_or(&scenario.controller.fmu);
    let mut controllers = match build_controllers(scenario, &params, backend, fmu) {
        Ok(c) => c,
        Err(e) => return Flight::failed(e.to_string()),
    };
    let mut plant = match build_plant(scenario, &params) {
        Ok(p) => p,
        Err(e) => return Flight::failed(e.to_string()),
    };
    let schedule = Schedule {
        // Nothing goes to disk here.
        neighbour_log_hz: None,
        ..schedule(scenario, &params)
    };
    let mut recorder = Recorder::new(metrics_config(scenario, &params));
    let result = fly(
        plant.as_mut(),
        controllers.as_mut(),
        &schedule,
        &mut |sample| {
            recorder.record(sample);
            Ok(())
        },
        &mut |_| {},
    );
    let extras = plant.extras();
    Flight {
        duration_s: scenario.duration,
        metrics: recorder.summary(extras.collisions, extras.wall_contacts),
        last_half: last_half(&recorder),
        error: result
            .err()
            .map(|e| format!("run stopped at simulated t = {} s: {}", e.time, e.message)),
    }
}

/// Also write the run's full output into `dir` as `harness run` does (a second flight of
/// the same deterministic run). Returns an error message when that fails.
pub fn keep_run(scenario: &Scenario, options: &FlyOptions, dir: &Path) -> Option<String> {
    let run = RunOptions {
        out_dir: Some(dir.to_path_buf()),
        backend: options.backend,
        fmu: options.fmu.clone(),
        progress: false,
        build_missing_fmu: false,
    };
    run_scenario(scenario, &run).err().map(|e| e.to_string())
}

fn last_half(recorder: &Recorder) -> LastHalf {
    let Some(&end) = recorder.time.last() else {
        return LastHalf::default();
    };
    let late: Vec<usize> = (0..recorder.time.len())
        .filter(|&i| recorder.time[i] >= end / 2.0)
        .collect();
    let order = late.iter().map(|&i| recorder.order[i]);
    let mean_error = |series: &[Vec<f64>]| {
        let values: Vec<f64> = series
            .iter()
            .flat_map(|s| late.iter().filter_map(|&i| s.get(i).copied()))
            .filter(|v| v.is_finite())
            .collect();
        (!values.is_empty()).then(|| values.iter().sum::<f64>() / values.len() as f64)
    };
    LastHalf {
        order_min: order.clone().reduce(f64::min),
        order_max: order.reduce(f64::max),
        velocity_error_mean: mean_error(&recorder.velocity_error),
        position_error_mean: mean_error(&recorder.position_error),
    }
}
