//! One run from start to finish: backends from the scenario, the loop, and the output
//! directory (`timeseries.csv`, `summary.json`, plots, `replay.html`). A failure mid-run keeps everything
//! computed so far: the CSV is flushed and `summary.json` carries the error and its time.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use controller_fmu::control::{Formation, Params};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use super::backend::{ControlCommand, ControllerBank, Plant};
use super::closed_loop::{fly, Schedule};
use crate::metrics::{FormationKind, MetricsConfig, MetricsSummary, Recorder};
use crate::output::summary::Rates as SummaryRates;
use crate::output::{plots, replay, OutputDir, RunFailure, Summary, TimeseriesWriter};
use crate::scenario::{params, ParticleOrder, PlantConfig, Scenario};

/// Why a run did not finish. `out_dir` is set when partial output was written there.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{}", self.describe())]
pub struct RunError {
    /// What went wrong, naming the file, key or FMU call.
    pub message: String,
    /// Simulated time of a failure inside the loop, s; `None` for a failure in the setup.
    pub time: Option<f64>,
    /// The directory holding the output written before the failure, if any.
    pub out_dir: Option<PathBuf>,
}

impl RunError {
    /// The message, after "run stopped at simulated t = .. s: " when the loop failed (an
    /// interrupt's message says when already) and before " (output so far in ..)" when
    /// partial output was written.
    fn describe(&self) -> String {
        let mut text = match self.time {
            Some(t) if !self.message.starts_with("interrupted at t = ") => {
                format!("run stopped at simulated t = {t} s: {}", self.message)
            }
            _ => self.message.clone(),
        };
        if let Some(dir) = &self.out_dir {
            text.push_str(&format!(" (output so far in {})", dir.display()));
        }
        text
    }

    pub(crate) fn setup(message: impl Into<String>) -> Self {
        Self {
            message: message.into(),
            time: None,
            out_dir: None,
        }
    }
}

/// What a finished run produced.
#[derive(Clone, Debug)]
pub struct RunReport {
    /// The output directory.
    pub out_dir: PathBuf,
    /// What `summary.json` holds.
    pub summary: Summary,
    /// Every file written.
    pub files: Vec<PathBuf>,
}

/// The parameters of every vehicle: the controller's defaults with the scenario's
/// assignments.
pub fn vehicle_params(scenario: &Scenario) -> Result<Vec<Params>, RunError> {
    scenario
        .controller
        .parameters
        .iter()
        .enumerate()
        .map(|(k, a)| {
            params::resolve(a).map_err(|m| {
                RunError::setup(format!("{}: vehicle {k}: {m}", scenario.source.display()))
            })
        })
        .collect()
}

/// `out/<scenario name>/`.
pub fn default_out_dir(scenario: &Scenario) -> PathBuf {
    Path::new("out").join(&scenario.name)
}

/// Fly `scenario` with the given backends and write the output into `out_dir`.
/// `params` are the vehicles' parameters (see [`vehicle_params`]): they select the metrics
/// and the neutral commands before the first delayed one.
pub fn run_with(
    scenario: &Scenario,
    params: &[Params],
    plant: &mut dyn Plant,
    controllers: &mut dyn ControllerBank,
    fmu: Option<&Path>,
    out_dir: &Path,
    show_progress: bool,
) -> Result<RunReport, RunError> {
    let slots = scenario.vehicles() - 1 + scenario.virtual_vehicles.len();
    // A setup mistake writes nothing: the checks that need no output come first.
    if controllers.capacity() < slots {
        return Err(RunError::setup(too_few_slots(
            controllers.capacity(),
            scenario,
        )));
    }
    let mut dir = OutputDir::prepare(out_dir).map_err(|e| {
        RunError::setup(format!(
            "cannot prepare the output directory {}: {e}",
            out_dir.display()
        ))
    })?;
    let csv_path = out_dir.join("timeseries.csv");
    let neighbours_path = scenario
        .log
        .neighbours
        .then(|| out_dir.join("neighbours.csv"));
    let summary_path = out_dir.join("summary.json");
    for path in [
        Some(&csv_path),
        neighbours_path.as_ref(),
        Some(&summary_path),
    ]
    .into_iter()
    .flatten()
    {
        dir.claim(path)
            .map_err(|e| RunError::setup(format!("cannot write in {}: {e}", out_dir.display())))?;
    }
    let mut writer = TimeseriesWriter::create(&csv_path, neighbours_path.as_deref())
        .map_err(|e| RunError::setup(format!("cannot write into {}: {e}", out_dir.display())))?;
    let mut recorder = Recorder::new(metrics_config(scenario, params));
    let mut replay = replay::ReplayRecorder::default();
    let schedule = schedule(scenario, params);
    let log_every = scenario.rates.ticks(scenario.rates.log_hz).max(1);
    recorder.expect_samples(usize::try_from(schedule.total_ticks / log_every + 1).unwrap_or(0));

    let started = Instant::now();
    let bar = Progress::new(schedule.total_ticks, show_progress);
    let mut reached = 0.0;
    let result = fly(
        plant,
        controllers,
        &schedule,
        &mut |sample| {
            reached = sample.time;
            if sample.log {
                recorder.record(sample);
                replay.record(sample);
            }
            writer
                .write(sample)
                .map_err(|e| format!("cannot write into {}: {e}", out_dir.display()).into())
        },
        &mut |tick| bar.update(tick, scenario.rates.time(tick), started),
    );
    bar.finish();
    let wall = started.elapsed().as_secs_f64();
    let flushed = writer.flush();

    let extras = plant.extras();
    let failure = result.as_ref().err().map(|e| RunFailure {
        message: e.message.clone(),
        time_s: e.time,
    });
    let simulated = match &result {
        Ok(()) => scenario.duration,
        Err(e) => e.time.max(reached),
    };
    let summary = Summary {
        scenario: scenario.name.clone(),
        description: scenario.description.clone(),
        scenario_file: scenario.source.display().to_string(),
        plant: match &scenario.plant {
            PlantConfig::Particle { .. } => "particle".into(),
            PlantConfig::Submarine { .. } => "submarine".into(),
        },
        particle_order: match &scenario.plant {
            PlantConfig::Particle {
                order: ParticleOrder::First,
                ..
            } => Some(1),
            PlantConfig::Particle {
                order: ParticleOrder::Second,
                ..
            } => Some(2),
            PlantConfig::Submarine { .. } => None,
        },
        vehicles: scenario.vehicles(),
        virtual_vehicles: scenario.virtual_vehicles.len(),
        duration_s: scenario.duration,
        simulated_s: simulated,
        seed: scenario.seed,
        controller: controllers.backend().to_owned(),
        fmu: fmu.map(|p| p.display().to_string()),
        rates_hz: SummaryRates {
            physics: scenario.rates.physics_hz,
            autopilot: scenario.rates.autopilot_hz,
            control: scenario.rates.control_hz,
            mocap: scenario.rates.mocap_hz,
            log: scenario.rates.log_hz,
        },
        latency_periods: scenario.controller.latency,
        coupling: scenario.coupling.name().to_owned(),
        wall_time_s: wall,
        realtime_factor: if wall > 0.0 {
            simulated / wall
        } else {
            f64::INFINITY
        },
        metrics: MetricsSummary {
            radio_loss_periods: extras.radio_loss_periods,
            ..recorder.summary(extras.collisions, extras.wall_contacts)
        },
        error: failure,
    };
    let mut files = vec![csv_path.clone()];
    files.extend(neighbours_path);
    files.push(summary_path.clone());
    let wrote_summary = summary.write(&summary_path);
    let partial = |message: String, time: Option<f64>| RunError {
        message,
        time,
        out_dir: Some(out_dir.to_path_buf()),
    };
    if let Err(e) = flushed {
        return Err(partial(
            format!("cannot write into {}: {e}", out_dir.display()),
            None,
        ));
    }
    if let Err(e) = wrote_summary {
        return Err(partial(
            format!("cannot write {}: {e}", summary_path.display()),
            None,
        ));
    }
    match plots::write_all(out_dir, &recorder, scenario.vehicles()) {
        Ok(written) => {
            for path in &written {
                if let Err(e) = dir.claim(path) {
                    return Err(partial(
                        format!("cannot write in {}: {e}", out_dir.display()),
                        None,
                    ));
                }
            }
            files.extend(written)
        }
        Err(e) => return Err(partial(format!("cannot draw the plots: {e}"), None)),
    }
    let replay_path = out_dir.join("replay.html");
    if replay.samples() > 0 {
        replay::write(
            &replay_path,
            &replay,
            &replay_info(scenario, recorder.config()),
        )
        .map_err(|e| partial(format!("cannot write {}: {e}", replay_path.display()), None))?;
        files.push(replay_path);
    }
    if let Err(e) = result {
        return Err(partial(e.message, Some(e.time)));
    }
    Ok(RunReport {
        out_dir: out_dir.to_path_buf(),
        summary,
        files,
    })
}

/// The error when the controllers have fewer neighbour slots than `scenario` needs.
pub(crate) fn too_few_slots(capacity: usize, scenario: &Scenario) -> String {
    let slots = scenario.vehicles() - 1 + scenario.virtual_vehicles.len();
    format!(
        "the controllers have {capacity} neighbour slots but every vehicle of {} has {slots} neighbours \
         ({} controlled, {} virtual); repack the FMU with `--max-vehicles {}`",
        scenario.source.display(),
        scenario.vehicles(),
        scenario.virtual_vehicles.len(),
        slots + 1
    )
}

/// What the replay page shows beyond the samples: names, the formation, the hull, the tank.
fn replay_info(scenario: &Scenario, metrics: &MetricsConfig) -> replay::ReplayInfo {
    let (hull, tank_radius) = match &scenario.plant {
        PlantConfig::Submarine { vehicle, tank } => (
            plant::vehicle::VehicleParams::from_file(vehicle)
                .ok()
                .map(|v| (v.length, v.width)),
            tank.then(|| plant::tank::TankSpec::default().radius),
        ),
        PlantConfig::Particle { .. } => (None, None),
    };
    replay::ReplayInfo {
        title: scenario.name.clone(),
        description: scenario.description.clone(),
        vehicles: scenario.vehicles(),
        circular: metrics.formation == FormationKind::Circular,
        omega0: metrics.omega0.clone(),
        hull,
        tank_radius,
    }
}

/// The loop's schedule for `scenario`: its rates, length and command delay, the per-neighbour
/// log's rate when `neighbours.csv` is written, and every vehicle's neutral command (its trim
/// thrust) until the first delayed command arrives. The delay is the scenario's `latency`
/// plus the one period of Jacobi coupling ([`crate::scenario::Coupling::command_delay`]):
/// under Jacobi the plant flies the neutral commands, which are the controller FMU's outputs
/// before its first step, over the first period. `harness run` and the sweep's in-memory runs
/// both fly this.
pub(crate) fn schedule(scenario: &Scenario, params: &[Params]) -> Schedule {
    Schedule {
        rates: scenario.rates,
        total_ticks: scenario.total_ticks(),
        latency: scenario.controller.latency + scenario.coupling.command_delay(),
        neutral: params
            .iter()
            .map(|p| ControlCommand {
                thrust_cmd: p.thrust,
                ..ControlCommand::default()
            })
            .collect(),
        virtual_vehicles: scenario.virtual_vehicles.clone(),
        neighbour_log_hz: scenario
            .log
            .neighbours
            .then_some(scenario.log.neighbours_hz),
        // The metrics read the neighbour rows of the observing vehicles only.
        neighbour_rows: params.iter().map(|p| p.use_observer).collect(),
    }
}

/// What the metrics need to know of the run: the formation, every row's omega0 (virtual
/// vehicles take the first vehicle's), which vehicles observe, and the depth setpoints of a
/// submarine run. `harness run` and the sweep's in-memory runs both record with this.
pub(crate) fn metrics_config(scenario: &Scenario, params: &[Params]) -> MetricsConfig {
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

/// A progress bar on stderr when it is a terminal and the run has taken over a second.
struct Progress {
    bar: Option<ProgressBar>,
    shown: std::cell::Cell<bool>,
}

impl Progress {
    fn new(total_ticks: u64, enabled: bool) -> Self {
        let bar = (enabled && std::io::stderr().is_terminal()).then(|| {
            let bar =
                ProgressBar::with_draw_target(Some(total_ticks), ProgressDrawTarget::hidden());
            bar.set_style(
                ProgressStyle::with_template("{bar:40} {msg} ({elapsed}, {eta} left)")
                    .unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            bar
        });
        Self {
            bar,
            shown: std::cell::Cell::new(false),
        }
    }

    fn update(&self, tick: u64, t: f64, started: Instant) {
        let Some(bar) = &self.bar else { return };
        if !self.shown.get() && started.elapsed() > Duration::from_secs(1) {
            bar.set_draw_target(ProgressDrawTarget::stderr());
            self.shown.set(true);
        }
        bar.set_position(tick);
        if self.shown.get() {
            bar.set_message(format!("t = {t:.1} s"));
        }
    }

    fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}
