//! One run of a sweep, in memory: the loop of `harness run` with the same backends and the
//! same metrics, but no timeseries, plots or summary on disk (unless `--keep-runs`).

use std::path::{Path, PathBuf};

use controller_fmu::control::{Formation, Params};

use crate::metrics::{FormationKind, MetricsConfig, MetricsSummary, Recorder};
use crate::run::setup::{build_plant, neighbour_slots, run_scenario, RunOptions};
use crate::run::{fly, vehicle_params, ControlCommand, ControllerBank, FmuBank, Schedule};
use crate::scenario::{Backend, PlantConfig, Scenario};

/// How the runs of a sweep are flown.
#[derive(Clone, Debug, Default)]
pub struct FlyOptions {
    /// Override the scenario's controller backend.
    pub backend: Option<Backend>,
    /// Override the scenario's FMU.
    pub fmu: Option<PathBuf>,
}

/// What one run gave: the metrics of `summary.json`, the sweep's own order-parameter range
/// over the second half, and the error if it stopped early (metrics then cover the samples
/// so far).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Flight {
    pub metrics: MetricsSummary,
    /// min and max of |p_theta| over the samples at t >= duration / 2: a run that settled has
    /// both above 0.99; one that oscillates swings between them.
    pub order_last_half: Option<(f64, f64)>,
    pub error: Option<String>,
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
    let mut controllers: Box<dyn ControllerBank> = match backend {
        Backend::Native => {
            match crate::run::native::NativeBank::new(params.clone(), neighbour_slots(scenario)) {
                Ok(b) => Box::new(b),
                Err(e) => return Flight::failed(e),
            }
        }
        Backend::Fmu => {
            let path = options.fmu.as_deref().unwrap_or(&scenario.controller.fmu);
            match FmuBank::new(path, scenario) {
                Ok(b) => Box::new(b),
                Err(e) => return Flight::failed(e.to_string()),
            }
        }
    };
    let mut plant = match build_plant(scenario, &params) {
        Ok(p) => p,
        Err(e) => return Flight::failed(e.to_string()),
    };
    let schedule = schedule(scenario, &params);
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
    let (collisions, walls) = plant.contacts();
    Flight {
        metrics: recorder.summary(collisions, walls),
        order_last_half: order_last_half(&recorder),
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

/// The schedule `harness run` builds (`run::execute::run_with`).
fn schedule(scenario: &Scenario, params: &[Params]) -> Schedule {
    Schedule {
        rates: scenario.rates,
        total_ticks: scenario.total_ticks(),
        latency: scenario.controller.latency,
        neutral: params
            .iter()
            .map(|p| ControlCommand {
                thrust_cmd: p.thrust,
                ..ControlCommand::default()
            })
            .collect(),
        virtual_vehicles: scenario.virtual_vehicles.clone(),
    }
}

/// The metrics configuration `harness run` uses (`run::execute`); the test
/// `sweep_cli::a_sweep_row_has_the_metrics_of_harness_run` holds the two together.
fn metrics_config(scenario: &Scenario, params: &[Params]) -> MetricsConfig {
    let first = &params[0];
    let rows = scenario.vehicles() + scenario.virtual_vehicles.len();
    MetricsConfig {
        formation: match first.formation {
            Formation::Parallel => FormationKind::Parallel,
            Formation::Circular => FormationKind::Circular,
        },
        omega0: (0..rows)
            .map(|k| params.get(k).unwrap_or(first).omega0)
            .collect(),
        use_observer: params.iter().map(|p| p.use_observer).collect(),
        depth_setpoint: matches!(scenario.plant, PlantConfig::Submarine { .. })
            .then(|| params.iter().map(|p| p.depth_setpoint).collect()),
    }
}

fn order_last_half(recorder: &Recorder) -> Option<(f64, f64)> {
    let end = *recorder.time.last()?;
    recorder
        .time
        .iter()
        .zip(&recorder.order)
        .filter(|(&t, _)| t >= end / 2.0)
        .map(|(_, &p)| p)
        .fold(None, |acc, p| match acc {
            None => Some((p, p)),
            Some((lo, hi)) => Some((f64::min(lo, p), f64::max(hi, p))),
        })
}
