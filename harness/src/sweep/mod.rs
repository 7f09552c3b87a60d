//! `harness sweep`: Monte-Carlo and gain sweeps over a scenario.
//!
//! ```text
//! harness sweep SCENARIO --seeds A..B [--set NAME=V1,V2,...]... [--jobs N] [--shard I/M]
//!               [--out FILE] [--no-header] [--keep-runs DIR] [--controller native|fmu]
//! harness sweep --definition models/sweeps/estimators.toml [--full] ...
//! ```
//!
//! - [`plan`]: the runs (cartesian product of the settings and the seeds, numbered; shards);
//! - [`settings`]: what `--set` accepts (controller parameters by FMU name, `box_size`,
//!   `duration`, dotted scenario keys);
//! - [`definition`]: sweep definition files of `models/sweeps/`;
//! - [`fly`]: one run in memory; [`table`]: the CSV; [`pool`]: the worker threads.
//!
//! Rows come out in run order whatever `--jobs` is, and carry no wall-clock figures, so the
//! same sweep gives the same bytes. A run that fails fills its `error` column and the sweep
//! goes on; the command then exits non-zero.

pub mod definition;
pub mod fly;
pub mod plan;
pub mod pool;
pub mod settings;
pub mod table;

use std::fs::File;
use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::time::Instant;

use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::run::cli::BackendArg;
use crate::run::setup::ensure_default_fmu;
use crate::scenario::Backend;
use fly::{fly_in_memory, keep_run, FlyOptions};
use plan::{Axis, Plan, Shard};
use table::{Row, TableWriter};

/// `harness sweep`.
#[derive(Args, Debug, Clone)]
pub struct SweepArgs {
    /// The base scenario (TOML); or give --definition.
    #[arg(required_unless_present = "definition", conflicts_with = "definition")]
    pub scenario: Option<PathBuf>,
    /// A sweep definition file (models/sweeps/*.toml) giving the scenario, seeds and settings.
    #[arg(long, value_name = "FILE")]
    pub definition: Option<PathBuf>,
    /// With --definition: its full set of seeds instead of the default, smaller one.
    #[arg(long, requires = "definition")]
    pub full: bool,
    /// Seeds: A..B (A to B - 1), A..=B (A to B), or one seed (required without --definition;
    /// with it, replaces the definition's seeds).
    #[arg(long, value_name = "A..B", required_unless_present = "definition", value_parser = seeds_arg)]
    pub seeds: Option<Seeds>,
    /// NAME=V1,V2,...: vary a controller parameter by its FMU name (K, K2, observer_kind,
    /// ...), `box_size` (side of the square start box, m), `duration`, or a dotted scenario
    /// key (mocap.position_noise_std, vehicles.random.min_separation, ...). Repeatable: the
    /// runs are the cartesian product, the first --set varying slowest and the seeds fastest.
    #[arg(long = "set", value_name = "NAME=V1,V2", value_parser = set_arg)]
    pub set: Vec<Axis>,
    /// Worker threads, at least 1 (default: the number of cores).
    #[arg(long, short, value_parser = jobs_arg)]
    pub jobs: Option<usize>,
    /// Run only block I of M contiguous blocks of runs; `cat` of the M shards' CSVs in order
    /// is the table of the whole sweep (only shard 1 writes the header).
    #[arg(long, value_name = "I/M", value_parser = shard_arg)]
    pub shard: Option<Shard>,
    /// The CSV file (default: stdout).
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Do not write the header line (shards 2..M never do).
    #[arg(long)]
    pub no_header: bool,
    /// Also write every run's full output (as `harness run`) into DIR/run_NNNNN/ (flies each
    /// run a second time).
    #[arg(long, value_name = "DIR")]
    pub keep_runs: Option<PathBuf>,
    /// Controller backend, overriding the scenario's.
    #[arg(long, value_enum)]
    pub controller: Option<BackendArg>,
    /// Controller FMU, overriding the scenario's.
    #[arg(long, value_name = "FMU")]
    pub fmu: Option<PathBuf>,
    /// No progress bar and no summary on stderr.
    #[arg(long, short)]
    pub quiet: bool,
}

/// The seeds of `--seeds`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Seeds(pub Vec<u64>);

// The command line's values are checked by clap, so a mistake exits with status 2.
fn seeds_arg(text: &str) -> Result<Seeds, String> {
    plan::parse_seeds(text).map(Seeds)
}

fn shard_arg(text: &str) -> Result<Shard, String> {
    Shard::parse(text)
}

fn set_arg(text: &str) -> Result<Axis, String> {
    Axis::parse(text)
}

fn jobs_arg(text: &str) -> Result<usize, String> {
    match text.trim().parse::<usize>() {
        Ok(0) => Err("give at least one worker".into()),
        Ok(n) => Ok(n),
        Err(_) => Err("expected a number of worker threads (1, 2, ...)".into()),
    }
}

/// How to run a plan.
#[derive(Clone, Debug)]
pub struct SweepOptions {
    pub fly: FlyOptions,
    pub jobs: usize,
    pub shard: Shard,
    pub header: bool,
    pub keep_runs: Option<PathBuf>,
    /// A progress bar on stderr when it is a terminal.
    pub progress: bool,
}

/// What a sweep did.
#[derive(Clone, Debug)]
pub struct SweepResult {
    pub rows: Vec<Row>,
    pub failed: usize,
    pub wall_time_s: f64,
}

/// Run the shard of `plan` that `options` names, writing the CSV to `out` row by row.
pub fn run_plan(
    plan: &Plan,
    options: &SweepOptions,
    out: impl Write,
) -> Result<SweepResult, String> {
    let started = Instant::now();
    let backend_of =
        |s: &crate::scenario::Scenario| options.fly.backend.unwrap_or(s.controller.backend);
    // Build the default FMU once, before the workers need it.
    let first = plan.scenario(&plan.run(0)).ok();
    if let Some(s) = first.filter(|s| backend_of(s) == Backend::Fmu) {
        let path = options.fly.fmu.clone().unwrap_or(s.controller.fmu.clone());
        ensure_default_fmu(&path).map_err(|e| e.to_string())?;
    }
    let range = options.shard.range(plan.len());
    let mut writer = TableWriter::new(out, plan, options.header && options.shard.index == 1)
        .map_err(|e| format!("cannot write the CSV: {e}"))?;
    let bar = progress_bar(range.len() as u64, options.progress);
    let mut rows = Vec::with_capacity(range.len());
    let mut write_error = None;
    pool::run_ordered(
        range.len(),
        options.jobs,
        |i| {
            if crate::interrupt::requested() {
                // Interrupted: runs not started yet are left out of the table.
                return None;
            }
            let run = plan.run(range.start + i);
            let flight = match plan.scenario(&run) {
                Err(e) => fly::Flight {
                    error: Some(e),
                    ..fly::Flight::default()
                },
                Ok(scenario) => {
                    let mut flight = fly_in_memory(&scenario, &options.fly);
                    if let Some(dir) = &options.keep_runs {
                        let dir = dir.join(format!("run_{:05}", run.index));
                        if let Some(e) = keep_run(&scenario, &options.fly, &dir) {
                            flight.error.get_or_insert(e);
                        }
                    }
                    flight
                }
            };
            Some(Row::new(plan, run, flight))
        },
        |i, result| {
            let row = match result {
                Ok(None) => return,
                Ok(Some(row)) => Ok(row),
                Err(e) => Err(e),
            };
            let row = row.unwrap_or_else(|e| {
                let run = plan.run(range.start + i);
                Row::new(
                    plan,
                    run,
                    fly::Flight {
                        error: Some(e),
                        ..fly::Flight::default()
                    },
                )
            });
            if write_error.is_none() {
                if let Err(e) = writer.write(&row) {
                    write_error = Some(e);
                }
            }
            rows.push(row);
        },
        |n| bar.set_position(n as u64),
    );
    bar.finish_and_clear();
    if let Some(e) = write_error {
        return Err(format!("cannot write the CSV: {e}"));
    }
    writer
        .into_inner()
        .and_then(|mut w| w.flush())
        .map_err(|e| format!("cannot write the CSV: {e}"))?;
    let failed = rows.iter().filter(|r| r.flight.error.is_some()).count();
    Ok(SweepResult {
        rows,
        failed,
        wall_time_s: started.elapsed().as_secs_f64(),
    })
}

fn progress_bar(len: u64, enabled: bool) -> ProgressBar {
    if !(enabled && std::io::stderr().is_terminal()) {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} runs ({elapsed}, {eta} left)")
            .expect("the template is valid"),
    );
    bar
}

/// Run the subcommand; the error is the message for the user.
pub fn execute(args: &SweepArgs) -> Result<(), String> {
    let mut axes = Vec::new();
    let (scenario, mut seeds) = match &args.definition {
        Some(file) => {
            let d = definition::Definition::from_file(file)?;
            axes = d.axes.clone();
            let seeds = if args.full { d.full_seeds } else { d.seeds };
            (d.scenario, seeds)
        }
        None => (
            args.scenario.clone().expect("clap requires a scenario"),
            Vec::new(),
        ),
    };
    if let Some(s) = &args.seeds {
        seeds = s.0.clone();
    }
    axes.extend(args.set.iter().cloned());
    let plan = Plan::new(&scenario, axes, seeds)?;
    let options = SweepOptions {
        fly: FlyOptions {
            backend: args.controller.map(|b| match b {
                BackendArg::Fmu => Backend::Fmu,
                BackendArg::Native => Backend::Native,
            }),
            fmu: args.fmu.clone(),
        },
        jobs: args.jobs.unwrap_or_else(pool::default_jobs),
        shard: args.shard.unwrap_or(Shard::ALL),
        header: !args.no_header,
        keep_runs: args.keep_runs.clone(),
        progress: !args.quiet,
    };
    let result = match &args.out {
        Some(path) => {
            let file =
                File::create(path).map_err(|e| format!("cannot create {}: {e}", path.display()))?;
            run_plan(&plan, &options, std::io::BufWriter::new(file))
                .map_err(|e| format!("{}: {e}", path.display()))?
        }
        None => run_plan(&plan, &options, std::io::stdout().lock())?,
    };
    if !args.quiet {
        eprintln!(
            "harness sweep: {} run(s) of {} in {:.1} s with {} worker(s){}",
            result.rows.len(),
            plan.len(),
            result.wall_time_s,
            options.jobs,
            if result.failed > 0 {
                format!(", {} failed (see the error column)", result.failed)
            } else {
                String::new()
            }
        );
    }
    if let Some(signal) = crate::interrupt::signal() {
        return Err(format!(
            "interrupted by {}: {} of {} run(s) in the table (an interrupted run's error column says when)",
            crate::interrupt::name(signal),
            result.rows.len(),
            plan.len()
        ));
    }
    if result.failed > 0 {
        return Err(format!(
            "{} of {} run(s) failed; their rows carry the error",
            result.failed,
            result.rows.len()
        ));
    }
    Ok(())
}
