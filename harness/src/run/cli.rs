//! The `harness run` subcommand: arguments and what it prints.

use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};

use super::setup::{run_scenario, RunOptions};
use crate::scenario::{Backend, Scenario};

/// The scenario run when none is named (relative to the project root).
pub use crate::scenario::DEFAULT_SCENARIO;

/// `harness run [SCENARIO] [--out DIR]`: fly a closed-loop scenario.
// The field docs are clap's help text, shown as written: `<scenario name>` is a word of the
// help, not an HTML tag.
#[allow(rustdoc::invalid_html_tags)]
#[derive(Args, Debug, Clone)]
pub struct RunArgs {
    /// Scenario file (TOML); default models/scenarios/default.toml: five submarines in the
    /// observer-based parallel formation.
    pub scenario: Option<PathBuf>,
    /// Output directory (default out/<scenario name>/).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Controller backend, overriding the scenario's.
    #[arg(long, value_enum)]
    pub controller: Option<BackendArg>,
    /// Controller FMU, overriding the scenario's.
    #[arg(long, value_name = "FMU")]
    pub fmu: Option<PathBuf>,
    /// No progress bar and no summary on stdout.
    #[arg(long, short)]
    pub quiet: bool,
    /// Also write neighbours.csv (every vehicle's estimate and the truth of each neighbour),
    /// as `[log] neighbours = true` in the scenario does.
    #[arg(long)]
    pub log_neighbours: bool,
}

/// `--backend`: how the controllers are run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum BackendArg {
    /// One instance of the controller FMU per vehicle.
    Fmu,
    /// The control crate linked in.
    Native,
}

/// Run the subcommand; the error (a [`ScenarioError`](crate::scenario::ScenarioError) or a
/// [`RunError`](super::RunError) naming the file, key or simulated time) is for the user.
pub fn execute(args: &RunArgs) -> anyhow::Result<()> {
    let path = args
        .scenario
        .clone()
        .unwrap_or_else(|| crate::scenario::project_root().join(DEFAULT_SCENARIO));
    if args.scenario.is_none() && !path.exists() {
        anyhow::bail!(
            "no scenario given and {} is not there: run inside the project, or name a scenario file",
            path.display()
        );
    }
    let mut scenario = Scenario::from_file(&path)?;
    if args.log_neighbours {
        scenario.log.neighbours = true;
    }
    for warning in &scenario.warnings {
        eprintln!("harness: warning: {warning}");
    }
    let options = RunOptions {
        out_dir: args.out.clone(),
        backend: args.controller.map(|b| match b {
            BackendArg::Fmu => Backend::Fmu,
            BackendArg::Native => Backend::Native,
        }),
        fmu: args.fmu.clone(),
        progress: !args.quiet,
        build_missing_fmu: true,
    };
    let report = run_scenario(&scenario, &options)?;
    if !args.quiet {
        print_report(&report.out_dir, &report.summary);
    }
    Ok(())
}

fn print_report(dir: &Path, s: &crate::output::Summary) {
    let m = &s.metrics;
    let show = |v: Option<f64>| v.map_or("n/a".to_owned(), |v| format!("{v:.4}"));
    println!(
        "{}: {} {} vehicle(s), {} s simulated in {:.2} s ({:.1}x real time), controller {}",
        s.scenario,
        s.vehicles,
        s.plant,
        s.duration_s,
        s.wall_time_s,
        s.realtime_factor,
        s.controller
    );
    println!(
        "  |p_theta| final {}, settled above 0.99 at {} s; centre spread final {} m, settled below 0.05 m at {} s",
        show(m.order_parameter_final),
        show(m.time_to_order_0_99_s),
        show(m.center_spread_final_m),
        show(m.time_to_center_spread_0_05_s)
    );
    println!(
        "  radius mean {} m, depth error rms {} m, estimate error final {} m/s, collisions {}",
        show(m.radius_mean_m),
        show(m.depth_error_rms_m),
        show(m.estimate_error_final),
        m.collisions.map_or("n/a".to_owned(), |c| c.to_string())
    );
    println!("  output in {}", dir.display());
}
