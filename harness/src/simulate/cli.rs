//! The `harness simulate` command line: fmpy's and fmusim's option names.

use std::path::PathBuf;

use super::{
    read_signals, simulate_into, BackgroundCsv, CsvRows, SimulateError, SimulationOptions,
    SimulationResult,
};
use crate::fmu::{Fmu, FmuError};

/// Arguments of `harness simulate`, named like fmpy's and fmusim's options.
#[derive(Debug, Default, clap::Args)]
pub struct SimulateArgs {
    /// The FMU file.
    pub fmu: PathBuf,
    /// Start time (default: the DefaultExperiment's, else 0).
    #[arg(long, allow_negative_numbers = true)]
    pub start_time: Option<f64>,
    /// Stop time (default: the DefaultExperiment's, else start time + 1).
    #[arg(long, allow_negative_numbers = true)]
    pub stop_time: Option<f64>,
    /// Output interval (default: the DefaultExperiment's stepSize, doubled until there are at
    /// most 1000 steps; without one, fmpy's automatic interval).
    #[arg(long, allow_negative_numbers = true)]
    pub output_interval: Option<f64>,
    /// Tolerance passed to fmi2SetupExperiment (default: the DefaultExperiment's).
    #[arg(long, allow_negative_numbers = true)]
    pub relative_tolerance: Option<f64>,
    /// CSV file with the input signals (first column the time).
    #[arg(long)]
    pub input_file: Option<PathBuf>,
    /// CSV file to write the result to (default: stdout).
    #[arg(long)]
    pub output_file: Option<PathBuf>,
    /// A start value, NAME=VALUE (repeatable).
    #[arg(long = "start-value", value_name = "NAME=VALUE")]
    pub start_values: Vec<String>,
    /// A variable to record (repeatable; default: all outputs).
    #[arg(long = "output-variable", value_name = "NAME")]
    pub output_variables: Vec<String>,
    /// Turn on the FMU's debug logging and show all its messages.
    #[arg(long)]
    pub debug_logging: bool,
}

/// Parse `NAME=VALUE`.
fn split_start_value(text: &str) -> anyhow::Result<(String, String)> {
    match text.split_once('=') {
        Some((name, value)) if !name.trim().is_empty() => {
            Ok((name.trim().to_owned(), value.to_owned()))
        }
        _ => anyhow::bail!("--start-value {text:?}: expected NAME=VALUE"),
    }
}

/// Run `harness simulate`: write the CSV row by row (so what was recorded before an FMU
/// failure or crash is on disk), then report a failure naming the FMU and the time.
pub fn run(args: &SimulateArgs) -> anyhow::Result<()> {
    let start_values = args
        .start_values
        .iter()
        .map(|s| split_start_value(s))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let input = match &args.input_file {
        Some(path) => Some(read_signals(path)?),
        None => None,
    };
    let options = SimulationOptions {
        start_time: args.start_time,
        stop_time: args.stop_time,
        output_interval: args.output_interval,
        relative_tolerance: args.relative_tolerance,
        start_values,
        input,
        output_variables: (!args.output_variables.is_empty())
            .then(|| args.output_variables.clone()),
        debug_logging: args.debug_logging,
    };
    let fmu = Fmu::open(&args.fmu)?;
    // Rows are kept where the crash handler writes them out, so a crashing FMU loses none.
    let outcome = match &args.output_file {
        Some(path) => {
            let owned = path.clone();
            // Formatted and written on a second thread, into a buffer the crash handler
            // writes out.
            let mut rows =
                BackgroundCsv::create_on_first_row(move || std::fs::File::create(&owned));
            let outcome = simulate_into(&fmu, &options, &mut rows);
            let written = rows.rows_written();
            finish(
                written,
                |r| rows.finish(r),
                &outcome,
                path.display().to_string(),
            )?;
            outcome
        }
        None => {
            let mut rows = CsvRows::new(std::io::stdout().lock());
            let outcome = simulate_into(&fmu, &options, &mut rows);
            let written = rows.rows_written();
            finish(written, |r| rows.finish(r), &outcome, "stdout".into())?;
            outcome
        }
    };
    match outcome {
        Ok(_) => Ok(()),
        // It names the FMU file itself, and nothing ran yet.
        Err(SimulateError::Fmu {
            source: source @ FmuError::Instantiate { .. },
            ..
        }) => Err(source.into()),
        Err(SimulateError::Fmu { time, source, .. }) => Err(anyhow::anyhow!(
            "{}: simulation stopped at t = {time}: {source}",
            args.fmu.display()
        )),
        Err(SimulateError::Setup(message)) => {
            Err(anyhow::anyhow!("{}: {message}", args.fmu.display()))
        }
    }
}

/// Write what is left of the result (all of it, or what an FMU failure left) with `write`,
/// unless the simulation failed before it started (nothing recorded, `rows_written` 0).
fn finish(
    rows_written: usize,
    write: impl FnOnce(&SimulationResult) -> std::io::Result<()>,
    outcome: &Result<SimulationResult, SimulateError>,
    name: String,
) -> anyhow::Result<()> {
    let result = match outcome {
        Ok(result) => result,
        Err(SimulateError::Fmu { partial, .. }) => partial,
        Err(SimulateError::Setup(_)) => &SimulationResult::default(),
    };
    let nothing = result.time.is_empty() && rows_written == 0;
    if nothing && outcome.is_err() {
        return Ok(());
    }
    write(result).map_err(|e| anyhow::anyhow!("{name}: cannot write the result: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn start_values_need_name_and_value() {
        assert_eq!(
            split_start_value("a=1=2").unwrap(),
            ("a".into(), "1=2".into())
        );
        assert!(split_start_value("=1").is_err());
        assert!(split_start_value("a").is_err());
    }
}
