//! The `harness simulate` command line: fmpy's and fmusim's option names.

use std::path::{Path, PathBuf};

use super::{read_signals, simulate, SimulateError, SimulationOptions, SimulationResult};
use crate::fmu::Fmu;

/// Arguments of `harness simulate`, named like fmpy's and fmusim's options.
#[derive(Debug, Default, clap::Args)]
pub struct SimulateArgs {
    /// The FMU file.
    pub fmu: PathBuf,
    /// Start time (default: the DefaultExperiment's, else 0).
    #[arg(long)]
    pub start_time: Option<f64>,
    /// Stop time (default: the DefaultExperiment's, else start time + 1).
    #[arg(long)]
    pub stop_time: Option<f64>,
    /// Output interval (default: the DefaultExperiment's stepSize, doubled until there are at
    /// most 1000 steps; without one, fmpy's automatic interval).
    #[arg(long)]
    pub output_interval: Option<f64>,
    /// Tolerance passed to fmi2SetupExperiment (default: the DefaultExperiment's).
    #[arg(long)]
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
fn split_start_value(text: &str) -> Result<(String, String), String> {
    match text.split_once('=') {
        Some((name, value)) if !name.trim().is_empty() => {
            Ok((name.trim().to_owned(), value.to_owned()))
        }
        _ => Err(format!("--start-value {text:?}: expected NAME=VALUE")),
    }
}

/// Run `harness simulate`: write the CSV (also what was recorded before an FMU failure).
pub fn run(args: &SimulateArgs) -> anyhow::Result<()> {
    let start_values = args
        .start_values
        .iter()
        .map(|s| split_start_value(s))
        .collect::<Result<Vec<_>, _>>()
        .map_err(anyhow::Error::msg)?;
    let input = match &args.input_file {
        Some(path) => Some(read_signals(path).map_err(anyhow::Error::msg)?),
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
    let (result, failure) = match simulate(&fmu, &options) {
        Ok(result) => (result, None),
        Err(SimulateError::Fmu {
            time,
            partial,
            source,
        }) => (
            *partial,
            Some(anyhow::anyhow!(
                "{}: simulation stopped at t = {time}: {source}",
                args.fmu.display()
            )),
        ),
        Err(SimulateError::Setup(message)) => {
            return Err(anyhow::anyhow!("{}: {message}", args.fmu.display()))
        }
    };
    write_result(&result, args.output_file.as_deref())?;
    match failure {
        None => Ok(()),
        Some(e) => Err(e),
    }
}

fn write_result(result: &SimulationResult, path: Option<&Path>) -> anyhow::Result<()> {
    match path {
        Some(path) => {
            let file = std::fs::File::create(path)
                .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
            let mut out = std::io::BufWriter::new(file);
            result
                .write_csv(&mut out)
                .and_then(|()| std::io::Write::flush(&mut out))
                .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))
        }
        None => {
            let stdout = std::io::stdout();
            result.write_csv(&mut stdout.lock())?;
            Ok(())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn start_values_need_name_and_value() {
        assert_eq!(split_start_value("a=1=2"), Ok(("a".into(), "1=2".into())));
        assert!(split_start_value("=1").is_err());
        assert!(split_start_value("a").is_err());
    }
}
