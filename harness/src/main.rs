//! `harness`: the command line. Only the clap definition and the dispatch live here; each
//! subcommand is a module of the library.
//!
//! Exit status: 0 success, 1 an error (named on stderr), 2 a command line mistake, 3 an FMU
//! crashed the process ([`harness::crash`]), 130/143 `run` or `sweep` stopped by
//! SIGINT/SIGTERM ([`harness::interrupt`]); a closed stdout or stderr ends the process by
//! SIGPIPE, quietly.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "harness", version, about = "An FMI 2.0 co-simulation master")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print an FMU's model, capabilities, default experiment and variables.
    Info(harness::info::InfoArgs),
    /// Simulate one co-simulation FMU the way fmpy's simulate_fmu does and write CSV.
    Simulate(harness::simulate::SimulateArgs),
    /// Fly a closed-loop scenario (default: five submarines, observer-based parallel formation).
    Run(harness::run::cli::RunArgs),
    /// Write a scenario as an SSP system (fleet FMU, controller FMUs, connections) for libcosim.
    Export(harness::export::ExportArgs),
    /// Monte-Carlo and gain sweeps: one CSV row of metrics per run.
    Sweep(harness::sweep::SweepArgs),
    /// Fly every scenario and the sweeps, and write DIR/index.html beside the thesis's claims.
    Report(harness::report::ReportArgs),
    /// Measure how fast the plant, the FMU and the master run, and write BENCHMARKS.md figures.
    Bench(harness::bench::BenchArgs),
}

fn main() -> ExitCode {
    harness::crash::install();
    let cli = Cli::parse();
    // `run` and `sweep` stop at the next tick on SIGINT/SIGTERM and exit 130/143; the other
    // commands die of them (and of SIGPIPE on a closed output), removing the unpacked FMUs.
    if matches!(cli.command, Command::Run(_) | Command::Sweep(_)) {
        harness::interrupt::install();
        harness::crash::clean_up_on(&[libc::SIGPIPE]);
    } else {
        harness::crash::clean_up_on(&[libc::SIGPIPE, libc::SIGINT, libc::SIGTERM]);
    }
    let result = match &cli.command {
        Command::Info(args) => harness::info::run(args),
        Command::Simulate(args) => harness::simulate::run(args),
        Command::Run(args) => harness::run::cli::execute(args),
        Command::Export(args) => harness::export::execute(args),
        Command::Sweep(args) => harness::sweep::execute(args),
        Command::Report(args) => harness::report::execute(args),
        Command::Bench(args) => harness::bench::run(args),
    };
    let interrupted = harness::interrupt::signal();
    match (result, interrupted) {
        (Err(e), Some(signal)) => {
            eprintln!("harness: {e:#}");
            ExitCode::from(harness::interrupt::exit_status(signal))
        }
        (Ok(()), Some(signal)) => ExitCode::from(harness::interrupt::exit_status(signal)),
        (Ok(()), None) => ExitCode::SUCCESS,
        (Err(e), None) => {
            eprintln!("harness: {e:#}");
            ExitCode::FAILURE
        }
    }
}
