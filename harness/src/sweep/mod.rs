//! `harness sweep`: Monte-Carlo and gain sweeps over a scenario.
//!
//! ```text
//! harness sweep SCENARIO --seeds A..B [--set NAME=V1,V2,...]... [--jobs N] [--shard I/M]
//!               [--out FILE] [--no-header] [--keep-runs DIR] [--controller native|fmu]
//! harness sweep --definition models/sweeps/estimators.toml [--full] ...
//! harness sweep ... --slurm --out FILE [--shards M] [--work-dir DIR] [--slurm-arg=OPT]...
//!               [--resume] [--slurm-dry-run]
//! harness sweep merge PART... --out FILE
//! ```
//!
//! - [`plan`]: the runs (cartesian product of the settings and the seeds, numbered; shards);
//! - [`settings`]: what `--set` accepts (controller parameters by FMU name, `box_size`,
//!   `duration`, dotted scenario keys);
//! - [`definition`]: sweep definition files of `models/sweeps/`;
//! - [`fly`]: one run in memory; [`table`]: the CSV; [`pool`]: the worker threads;
//! - [`part`]: a shard's CSV with its manifest, and the merge; [`slurm`]: the job array.
//!
//! Rows come out in run order whatever `--jobs` is, and carry no wall-clock figures, so the
//! same sweep gives the same bytes. A run that fails fills its `error` column and the sweep
//! goes on; the command then exits non-zero.

pub mod definition;
mod error;
pub mod fly;
pub mod part;
pub mod plan;
pub mod pool;
pub mod settings;
pub mod slurm;
pub mod table;

use std::fs::File;
use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use clap::{Args, Subcommand};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::run::cli::BackendArg;
use crate::run::setup::ensure_default_fmu;
use crate::scenario::Backend;
use fly::{fly_in_memory, keep_run, FlyOptions};
use plan::{Axis, Plan, Shard};
use table::{Row, TableWriter};

pub use error::SweepError;

/// `harness sweep`.
#[derive(Args, Debug, Clone)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct SweepArgs {
    #[command(subcommand)]
    /// `merge`, or none for a sweep.
    pub action: Option<SweepAction>,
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
    pub set: Vec<SetArg>,
    /// Worker threads, at least 1 (default: the number of cores).
    #[arg(long, short, value_parser = jobs_arg)]
    pub jobs: Option<usize>,
    /// Run only block I of M contiguous blocks of runs; `cat` of the M shards' CSVs in order
    /// is the table of the whole sweep (only shard 1 writes the header). With --out, a
    /// manifest FILE.manifest.json is written beside it for `harness sweep merge`.
    #[arg(long, value_name = "I/M", value_parser = shard_arg, conflicts_with = "slurm")]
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
    /// Run the sweep as one Slurm job array (one shard per array task) and merge the parts
    /// into --out, byte for byte the table one machine writes.
    #[arg(long, requires = "out")]
    pub slurm: bool,
    /// With --slurm: the number of shards (array tasks); default one per 4 runs, at most 1000.
    #[arg(long, value_name = "M", requires = "slurm")]
    pub shards: Option<usize>,
    /// With --slurm: the directory of the parts, logs and job script, on a file system the
    /// nodes share (default: FILE.slurm beside --out).
    #[arg(long, value_name = "DIR", requires = "slurm")]
    pub work_dir: Option<PathBuf>,
    /// With --slurm: one more sbatch option, e.g. --slurm-arg=--partition=short,
    /// --slurm-arg=--time=30, --slurm-arg=--mem=2G (repeatable).
    #[arg(
        long = "slurm-arg",
        value_name = "OPT",
        requires = "slurm",
        allow_hyphen_values = true
    )]
    pub slurm_args: Vec<String>,
    /// With --slurm: print the job script instead of submitting it.
    #[arg(long, requires = "slurm")]
    pub slurm_dry_run: bool,
    /// With --slurm: keep the complete parts of this sweep in the work directory and submit
    /// only the other shards.
    #[arg(long, requires = "slurm")]
    pub resume: bool,
    /// With --slurm: seconds between two squeue polls.
    #[arg(
        long,
        value_name = "S",
        default_value_t = 2.0,
        requires = "slurm",
        hide = true
    )]
    pub slurm_poll: f64,
}

/// `harness sweep merge`.
#[derive(Subcommand, Debug, Clone)]
pub enum SweepAction {
    /// Merge the parts of a sharded sweep (`--shard I/M --out PART`) into one table, after
    /// checking that they are every shard of one sweep, once, each complete.
    Merge(MergeArgs),
}

/// `harness sweep merge PART... --out FILE`.
#[derive(Args, Debug, Clone)]
pub struct MergeArgs {
    /// The part files, in any order (each with its PART.manifest.json beside it).
    #[arg(required = true, value_name = "PART")]
    pub parts: Vec<PathBuf>,
    /// The merged table.
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
    /// No summary on stderr.
    #[arg(long, short)]
    pub quiet: bool,
}

/// The seeds of `--seeds`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Seeds(pub Vec<u64>, pub String);

/// One `--set NAME=V1,V2`: the axis and the text it was given as (the Slurm tasks get it back).
#[derive(Clone, Debug)]
pub struct SetArg(pub Axis, pub String);

// The command line's values are checked by clap, so a mistake exits with status 2.
fn seeds_arg(text: &str) -> Result<Seeds, SweepError> {
    plan::parse_seeds(text).map(|seeds| Seeds(seeds, text.to_owned()))
}

fn shard_arg(text: &str) -> Result<Shard, SweepError> {
    Shard::parse(text)
}

fn set_arg(text: &str) -> Result<SetArg, SweepError> {
    Axis::parse(text).map(|axis| SetArg(axis, text.to_owned()))
}

fn jobs_arg(text: &str) -> Result<usize, SweepError> {
    match text.trim().parse::<usize>() {
        Ok(0) => Err(SweepError::NoWorkers),
        Ok(n) => Ok(n),
        Err(_) => Err(SweepError::NotAJobCount),
    }
}

/// How to run a plan.
#[derive(Clone, Debug)]
pub struct SweepOptions {
    /// The backend and FMU the runs fly with.
    pub fly: FlyOptions,
    /// Worker threads.
    pub jobs: usize,
    /// The shard of the runs to fly.
    pub shard: Shard,
    /// Write the CSV header (shard 1 only).
    pub header: bool,
    /// Write each run's output into `DIR/run_NNNNN/` too.
    pub keep_runs: Option<PathBuf>,
    /// A progress bar on stderr when it is a terminal.
    pub progress: bool,
}

/// What a sweep did.
#[derive(Clone, Debug)]
pub struct SweepResult {
    /// One row per run flown, in run order.
    pub rows: Vec<Row>,
    /// Runs that stopped with an error.
    pub failed: usize,
    /// Wall time of the whole shard, s.
    pub wall_time_s: f64,
}

/// Run the shard of `plan` that `options` names, writing the CSV to `out` row by row.
pub fn run_plan(
    plan: &Plan,
    options: &SweepOptions,
    out: impl Write,
) -> Result<SweepResult, SweepError> {
    let started = Instant::now();
    prepare_fmu(plan, &options.fly)?;
    let range = options.shard.range(plan.len());
    let mut writer = TableWriter::new(out, plan, options.header && options.shard.index == 1)
        .map_err(SweepError::WriteCsv)?;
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
                    error: Some(e.to_string()),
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
                        error: Some(e.to_string()),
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
        return Err(SweepError::WriteCsv(e));
    }
    writer
        .into_inner()
        .and_then(|mut w| w.flush())
        .map_err(SweepError::WriteCsv)?;
    let failed = rows.iter().filter(|r| r.flight.error.is_some()).count();
    Ok(SweepResult {
        rows,
        failed,
        wall_time_s: started.elapsed().as_secs_f64(),
    })
}

/// Build the default FMU once, before the workers (or the cluster's tasks) need it.
fn prepare_fmu(plan: &Plan, fly: &FlyOptions) -> Result<(), SweepError> {
    let first = plan.scenario(&plan.run(0)).ok();
    let uses_fmu =
        |s: &crate::scenario::Scenario| fly.backend.unwrap_or(s.controller.backend) == Backend::Fmu;
    if let Some(s) = first.filter(uses_fmu) {
        let path = fly.fmu.clone().unwrap_or(s.controller.fmu.clone());
        ensure_default_fmu(&path).map_err(|e| SweepError::PrepareFmu(Box::new(e)))?;
    }
    Ok(())
}

fn progress_bar(len: u64, enabled: bool) -> ProgressBar {
    if !(enabled && std::io::stderr().is_terminal()) {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} runs ({elapsed}, {eta} left)")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar
}

/// Run the subcommand; the error is the message for the user, with the file it concerns
/// as its context.
pub fn execute(args: &SweepArgs) -> anyhow::Result<()> {
    if let Some(SweepAction::Merge(merge)) = &args.action {
        return execute_merge(merge);
    }
    let mut axes = Vec::new();
    let (scenario, mut seeds) = match &args.definition {
        Some(file) => {
            let d = definition::Definition::from_file(file)?;
            axes = d.axes.clone();
            let seeds = if args.full { d.full_seeds } else { d.seeds };
            (d.scenario, seeds)
        }
        None => (
            args.scenario
                .clone()
                .ok_or_else(|| anyhow::anyhow!("a scenario or --definition is required"))?,
            Vec::new(),
        ),
    };
    if let Some(s) = &args.seeds {
        seeds = s.0.clone();
    }
    axes.extend(args.set.iter().map(|s| s.0.clone()));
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
    if args.slurm {
        return execute_slurm(args, &plan, &options);
    }
    let result = match &args.out {
        Some(path) => {
            // A part of a sharded sweep: its manifest is written once the rows are complete.
            let sweep = match args.shard {
                Some(_) => {
                    part::forget(path)?;
                    Some(part::fingerprint(&plan, &options.fly, options.header)?)
                }
                None => None,
            };
            let file =
                File::create(path).with_context(|| format!("cannot create {}", path.display()))?;
            let result = run_plan(&plan, &options, std::io::BufWriter::new(file))
                .with_context(|| path.display().to_string())?;
            if let Some(sweep) = &sweep {
                part::write_manifest(
                    path,
                    &part::Finished {
                        sweep,
                        shard: options.shard,
                        runs: plan.len(),
                        header: options.header && options.shard.index == 1,
                        failed_runs: result.failed,
                    },
                )?;
            }
            result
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
        anyhow::bail!(
            "interrupted by {}: {} of {} run(s) in the table (an interrupted run's error column says when)",
            crate::interrupt::name(signal),
            result.rows.len(),
            plan.len()
        );
    }
    failed_runs(result.failed, result.rows.len())
}

/// `--slurm`: the sweep as a job array, merged into `--out`.
fn execute_slurm(args: &SweepArgs, plan: &Plan, options: &SweepOptions) -> anyhow::Result<()> {
    let out = args.out.clone().context("--slurm needs --out")?;
    let absolute =
        |p: &std::path::Path| std::path::absolute(p).with_context(|| p.display().to_string());
    let runs = plan.len();
    let shards = match args.shards {
        Some(0) => anyhow::bail!("--shards 0: give at least one shard"),
        Some(m) if m > runs => {
            anyhow::bail!("--shards {m}: the sweep has {runs} run(s); give at most {runs}")
        }
        Some(m) => m,
        None => slurm::default_shards(runs),
    };
    let work_dir = match &args.work_dir {
        Some(dir) => absolute(dir)?,
        None => {
            let mut name = absolute(&out)?.into_os_string();
            name.push(".slurm");
            PathBuf::from(name)
        }
    };
    let exe =
        std::env::current_exe().context("cannot find the harness binary to run on the nodes")?;
    let mut command: Vec<String> = vec![exe.to_string_lossy().into_owned(), "sweep".into()];
    let mut push_path = |flag: Option<&str>, p: &std::path::Path| -> anyhow::Result<()> {
        command.extend(flag.map(str::to_owned));
        command.push(absolute(p)?.to_string_lossy().into_owned());
        Ok(())
    };
    match (&args.definition, &args.scenario) {
        (Some(d), _) => push_path(Some("--definition"), d)?,
        (None, Some(s)) => push_path(None, s)?,
        (None, None) => unreachable!("clap requires a scenario or a definition"),
    }
    if let Some(fmu) = &args.fmu {
        push_path(Some("--fmu"), fmu)?;
    }
    if let Some(keep) = &args.keep_runs {
        push_path(Some("--keep-runs"), keep)?;
    }
    if args.full {
        command.push("--full".into());
    }
    if let Some(seeds) = &args.seeds {
        command.extend(["--seeds".into(), seeds.1.clone()]);
    }
    for set in &args.set {
        command.extend(["--set".into(), set.1.clone()]);
    }
    if let Some(backend) = args.controller {
        let name = match backend {
            BackendArg::Fmu => "fmu",
            BackendArg::Native => "native",
        };
        command.extend(["--controller".into(), name.into()]);
    }
    if let Some(jobs) = args.jobs {
        command.extend(["--jobs".into(), jobs.to_string()]);
    }
    if args.no_header {
        command.push("--no-header".into());
    }
    if !(args.slurm_poll.is_finite() && args.slurm_poll > 0.0) {
        anyhow::bail!(
            "--slurm-poll {}: give a positive number of seconds",
            args.slurm_poll
        );
    }
    let job = slurm::SlurmJob {
        out,
        work_dir,
        shards,
        runs,
        sweep: part::fingerprint(plan, &options.fly, options.header)?,
        task_command: command,
        jobs_given: args.jobs.is_some(),
        sbatch_args: args.slurm_args.clone(),
        poll: std::time::Duration::from_secs_f64(args.slurm_poll),
        quiet: args.quiet,
    };
    if !args.slurm_dry_run {
        prepare_fmu(plan, &options.fly)?;
    }
    let Some(merged) = slurm::run(&job, args.resume, args.slurm_dry_run)? else {
        return Ok(());
    };
    failed_runs(merged.failed_runs, merged.runs)
}

fn failed_runs(failed: usize, runs: usize) -> anyhow::Result<()> {
    if failed > 0 {
        anyhow::bail!("{failed} of {runs} run(s) failed; their rows carry the error");
    }
    Ok(())
}

/// `harness sweep merge`.
fn execute_merge(args: &MergeArgs) -> anyhow::Result<()> {
    let merged = part::merge(&args.parts, &args.out)?;
    if !args.quiet {
        eprintln!(
            "harness sweep merge: {} run(s) from {} shard(s) into {}{}",
            merged.runs,
            merged.shards,
            args.out.display(),
            if merged.failed_runs > 0 {
                format!(", {} failed (see the error column)", merged.failed_runs)
            } else {
                String::new()
            }
        );
    }
    Ok(())
}
