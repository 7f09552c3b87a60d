//! Drive the pure-Rust controller with an input table the way fmpy 0.3.32's `simulate_fmu`
//! drives the FMU, and write the outputs it gives: the reference of the fmpy comparison test.
//!
//! ```sh
//! cargo run --release -p harness --bin control_replay -- --input in.csv --output out.csv \
//!     --stop 10 --interval 0.05 [--start 0] [--max-vehicles 16] \
//!     [--param formation=2 --param use_observer=1 ...]
//! ```
//!
//! fmpy's rules come from the importer, [`fmi_import::simulate`], the same code that
//! `harness simulate` runs: the CSV is read by [`read_signals`], the communication points
//! are fmpy's [`Grid`] for an FMU with canHandleVariableCommunicationStepSize="true" (regular
//! points cut short at input events and at the stop time), the inputs are taken from the
//! table at each step's left end by [`locate`] (Reals interpolated linearly, Booleans and
//! tunable parameters held, taking the value after an event), and the events are
//! [`time_events`]. The row after a step holds the outputs of `step(t_n)` at time
//! `t_{n+1}`. Row 0, at the start time, holds the outputs before any step: zeros, and
//! `thrust_cmd` = `thrust` (the FMU's documented behaviour).
//!
//! The parameter, input and output names come from the FMU's variable table
//! (`controller_fmu::fmi2::variables`), the one place they are written; the fuzzer's
//! reference model (`controller_fmu/tests/robust_model/layout.rs`) rebuilds the layout
//! independently and checks the table against it. Every input column must be present;
//! tunable Real parameters may appear as columns too.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{anyhow, bail, Context as _};
use clap::Parser;
use controller_fmu::control::{Controller, Inputs, NeighbourInputs, Outputs, Params};
use controller_fmu::fmi2::params::ParamSlot;
use controller_fmu::fmi2::variables::{
    NeighbourInput, NeighbourOutput, Output, OwnInput, Slot, Value, VarType,
};
use fmi_import::simulate::{
    locate, next_event, read_signals, time_events, Experiment, Grid, SignalTable,
};

/// The command line.
#[derive(Parser)]
#[command(
    name = "control_replay",
    about = "The pure-Rust controller on fmpy's grid: the reference of the fmpy check"
)]
struct Args {
    /// CSV of the inputs (first column the time; every input of the FMU, tunable Reals may
    /// be columns too).
    #[arg(long)]
    input: PathBuf,
    /// CSV to write the outputs to.
    #[arg(long)]
    output: PathBuf,
    /// Start time, s.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    start: f64,
    /// Stop time, s.
    #[arg(long, allow_negative_numbers = true)]
    stop: f64,
    /// Output interval, s (> 0).
    #[arg(long)]
    interval: f64,
    /// The group size the FMU was packed for (the vehicle and its neighbours).
    #[arg(long, default_value_t = 16)]
    max_vehicles: usize,
    /// A parameter, NAME=VALUE, as the FMU's variable table names it (repeatable).
    #[arg(long = "param", value_name = "NAME=VALUE")]
    params: Vec<String>,
}

/// `NAME=VALUE` into `params`, the name and type from the FMU's variable table.
fn set_param(params: &mut Params, assignment: &str) -> anyhow::Result<()> {
    let (name, value) = assignment
        .split_once('=')
        .ok_or_else(|| anyhow!("--param {assignment}: expected NAME=VALUE"))?;
    let bad = || anyhow!("--param {assignment}: bad value");
    let slot = ParamSlot::ALL
        .into_iter()
        .find(|p| p.name() == name)
        .ok_or_else(|| anyhow!("--param {name}: unknown parameter"))?;
    let value = match slot.ty() {
        VarType::Boolean => Value::Boolean(match value {
            "1" | "true" | "True" => true,
            "0" | "false" | "False" => false,
            _ => return Err(bad()),
        }),
        VarType::Int32 => Value::Int32(value.parse().map_err(|_| bad())?),
        VarType::Float64 => Value::Float64(value.parse().map_err(|_| bad())?),
        // The controller has no String parameters.
        VarType::String => return Err(bad()),
    };
    slot.set(params, value).map_err(|_| bad())
}

/// The index of the column `name` of `table`, naming the file when it is missing.
fn column(table: &SignalTable, path: &Path, name: &str) -> anyhow::Result<usize> {
    table
        .names
        .iter()
        .position(|n| n == name)
        .ok_or_else(|| anyhow!("{}: input column {name} is missing", path.display()))
}

/// The input columns, by name, of a group of `m + 1` vehicles: the own ones, and per
/// neighbour x, y, course and valid.
fn input_columns(
    table: &SignalTable,
    path: &Path,
    m: usize,
) -> anyhow::Result<(Vec<usize>, Vec<[usize; 4]>)> {
    let own = OwnInput::ALL
        .iter()
        .map(|&o| column(table, path, &Slot::Own(o).name()))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let mut neighbours = Vec::with_capacity(m);
    for j in 0..m {
        let mut columns = [0; 4];
        for (c, f) in columns.iter_mut().zip(NeighbourInput::ALL) {
            *c = column(table, path, &Slot::NeighbourIn(j, f).name())?;
        }
        neighbours.push(columns);
    }
    Ok((own, neighbours))
}

fn write_row(out: &mut String, time: f64, o: &Outputs) {
    let _ = write!(
        out,
        "{time:?},{:?},{:?},{:?},{:?},{:?},{:?}",
        o.turn_rate_cmd, o.steer_cmd, o.elevator_cmd, o.thrust_cmd, o.order_estimate, o.k_effective
    );
    for n in &o.neighbours {
        let _ = write!(
            out,
            ",{:?},{:?},{:?},{:?},{:?}",
            n.rel_course, n.est_x, n.est_y, n.est_s, n.est_v
        );
    }
    out.push('\n');
}

fn run(args: &Args) -> anyhow::Result<()> {
    let mut base = Params::default();
    for assignment in &args.params {
        set_param(&mut base, assignment)?;
    }
    if args.interval.is_nan() || args.interval <= 0.0 {
        bail!("--interval > 0 is required");
    }
    let table = read_signals(&args.input)?;
    let m = args
        .max_vehicles
        .checked_sub(1)
        .ok_or_else(|| anyhow!("--max-vehicles must be >= 1"))?;
    let (own, neighbours) = input_columns(&table, &args.input, m)?;
    // The tunable (Real) parameters that appear as columns.
    let tunable: Vec<(usize, ParamSlot)> = table
        .names
        .iter()
        .enumerate()
        .filter_map(|(c, n)| {
            ParamSlot::ALL
                .into_iter()
                .find(|p| p.name() == n && p.tunable())
                .map(|p| (c, p))
        })
        .collect();
    // The held columns: the neighbours' validity (discrete Booleans) and the tunables.
    let held = neighbours
        .iter()
        .map(|n| n[3])
        .chain(tunable.iter().map(|(c, _)| *c))
        .map(|c| table.columns[c].as_slice());
    let events = time_events(&table.time, held);
    let value = |c: usize, time: f64, discrete: bool, after_event: bool| {
        locate(&table.time, time, discrete, after_event).value(&table.columns[c])
    };

    let params_at = |base: &Params, time: f64, after_event: bool| {
        let mut p = base.clone();
        for (c, slot) in &tunable {
            // A Real into a Real parameter: never refused.
            let _ = slot.set(&mut p, Value::Float64(value(*c, time, true, after_event)));
        }
        p
    };
    let inputs_at = |time: f64| {
        let v = |c: usize| value(c, time, false, true);
        let mut inputs = Inputs::default();
        inputs.own.x = v(own[0]);
        inputs.own.y = v(own[1]);
        inputs.own.course = v(own[2]);
        inputs.own.speed = v(own[3]);
        inputs.own.turn_rate = v(own[4]);
        inputs.own.depth = v(own[5]);
        inputs.neighbours = neighbours
            .iter()
            .map(|n| NeighbourInputs {
                x: v(n[0]),
                y: v(n[1]),
                course: v(n[2]),
                valid: value(n[3], time, true, true) != 0.0,
            })
            .collect();
        inputs
    };

    let initial = params_at(&base, args.start, false);
    let mut controller = Controller::new(initial.clone(), m)
        .map_err(|e| anyhow!("parameter {}: {}", e.name, e.message))?;

    // The columns in the order write_row writes them: the table's output order.
    let mut out = String::from("time");
    for o in Output::ALL {
        let _ = write!(out, ",{}", Slot::Out(o).name());
    }
    for j in 0..m {
        for f in NeighbourOutput::ALL {
            let _ = write!(out, ",{}", Slot::NeighbourOut(j, f).name());
        }
    }
    out.push('\n');
    let before = Outputs {
        thrust_cmd: initial.thrust,
        neighbours: vec![Default::default(); m],
        ..Default::default()
    };
    write_row(&mut out, args.start, &before);

    let experiment = Experiment {
        start_time: args.start,
        stop_time: args.stop,
        output_interval: args.interval,
        tolerance: None,
    };
    // The FMU declares canHandleVariableCommunicationStepSize="true".
    let mut grid = Grid::new(&experiment, true);
    let mut time = args.start;
    while let Some(step) = grid.next_step(time, next_event(&events, time)) {
        let params = params_at(controller.params(), time, true);
        if &params != controller.params() {
            controller
                .set_params(params)
                .map_err(|e| anyhow!("t = {time}: parameter {}: {}", e.name, e.message))?;
        }
        let outputs = controller.step(time, &inputs_at(time));
        time = step.to;
        write_row(&mut out, time, &outputs);
        grid.reached(time, step);
    }
    std::fs::write(&args.output, out).with_context(|| args.output.display().to_string())
}

fn main() -> ExitCode {
    match run(&Args::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("control_replay: {e:#}");
            ExitCode::FAILURE
        }
    }
}
