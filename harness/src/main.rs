//! `harness`: the command line. Only the clap definition and the dispatch live here; each
//! subcommand is a module of the library.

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
    /// Measure how fast the plant, the FMU and the master run, and write BENCHMARKS.md figures.
    Bench(harness::bench::BenchArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Info(args) => harness::info::run(args),
        Command::Simulate(args) => harness::simulate::run(args),
        Command::Bench(args) => harness::bench::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("harness: {e:#}");
            ExitCode::FAILURE
        }
    }
}
