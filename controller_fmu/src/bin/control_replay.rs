//! Drive the pure-Rust controller with an input table the way fmpy 0.3.32's `simulate_fmu`
//! drives the FMU, and write the outputs it gives: the reference of the fmpy comparison test.
//!
//! ```sh
//! control_replay --input in.csv --output out.csv --stop 10 --interval 0.05 \
//!     [--start 0] [--max-vehicles 16] [--param formation=2 --param use_observer=1 ...]
//! ```
//!
//! fmpy's co-simulation loop (simulation.py, `simulateCS`, with
//! canHandleVariableCommunicationStepSize="true"), reproduced here: the next regular point is
//! `start + (n + 1) * interval` (multiplied, not accumulated), cut short at input events
//! (repeated times, changes of discrete inputs) and at the stop time; before each step the
//! inputs are set from the table at the step's left end (Reals interpolated linearly with
//! fmpy's weights `w0 = (t1 - t) / (t1 - t0)`, `w1 = 1 - w0`; Booleans and tunable
//! parameters held, taking the value after an event); the row after a step holds the
//! outputs of `step(t_n)` at time `t_{n+1}`. Row 0, at the start time, holds the outputs
//! before any step: zeros, and `thrust_cmd` = `thrust` (the FMU's documented behaviour).
//!
//! The parameter, input and output names come from the FMU's variable table
//! (`controller_fmu::fmi2::variables`), the one place they are written; the fuzzer's
//! reference model (`tests/robust_model/layout.rs`) rebuilds the layout independently and
//! checks the table against it. Every input column must be present; tunable Real parameters
//! may appear as columns too.
use controller_fmu::control::{Controller, Inputs, NeighbourInputs, Outputs, Params};
use controller_fmu::fmi2::params::ParamSlot;
use controller_fmu::fmi2::variables::{
    NeighbourInput, NeighbourOutput, Output, OwnInput, Slot, Value, VarType,
};
use std::fmt::Write as _;
use std::process::ExitCode;

/// `math.isclose` with its defaults (rel_tol = 1e-9, abs_tol = 0), as fmpy uses it.
fn isclose(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= 1e-9 * a.abs().max(b.abs())
}

struct Table {
    path: String,
    names: Vec<String>,
    time: Vec<f64>,
    /// columns[c][row]
    columns: Vec<Vec<f64>>,
}

fn parse_cell(cell: &str) -> Option<f64> {
    match cell {
        "true" | "True" | "TRUE" => Some(1.0),
        "false" | "False" | "FALSE" => Some(0.0),
        _ => cell.parse().ok(),
    }
}

fn read_table(path: &str) -> Result<Table, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let (_, header) = lines.next().ok_or(format!("{path}: empty file"))?;
    let names: Vec<String> = header.split(',').map(|s| s.trim().to_string()).collect();
    if names.first().map(String::as_str) != Some("time") {
        return Err(format!("{path}:1: the first column must be `time`"));
    }
    let mut time = Vec::new();
    let mut columns = vec![Vec::new(); names.len() - 1];
    for (i, line) in lines {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        if cells.len() != names.len() {
            return Err(format!(
                "{path}:{}: {} cells, the header has {}",
                i + 1,
                cells.len(),
                names.len()
            ));
        }
        for (c, cell) in cells.iter().enumerate() {
            let value = parse_cell(cell).ok_or_else(|| {
                format!(
                    "{path}:{}: column {}: `{cell}` is not a number",
                    i + 1,
                    names[c]
                )
            })?;
            if c == 0 {
                if time.last().is_some_and(|&last| value < last) {
                    return Err(format!("{path}:{}: time goes backwards", i + 1));
                }
                time.push(value);
            } else {
                columns[c - 1].push(value);
            }
        }
    }
    if time.is_empty() {
        return Err(format!("{path}: no rows"));
    }
    Ok(Table {
        path: path.to_string(),
        names: names[1..].to_vec(),
        time,
        columns,
    })
}

impl Table {
    fn column(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// fmpy's `Input.interpolate` for one column (after_event as fmpy passes it).
    fn value(&self, c: usize, time: f64, discrete: bool, after_event: bool) -> f64 {
        let t = &self.time;
        let v = &self.columns[c];
        let n = t.len();
        if n < 2 {
            return v[0];
        }
        let i0 = t.partition_point(|&x| x < time); // numpy searchsorted, side="left"
        if i0 == 0 {
            return v[0];
        }
        if i0 == n {
            return v[n - 1];
        }
        if discrete {
            let mut i = i0 - 1;
            if after_event {
                while i + 1 < n && (t[i + 1] < time || isclose(time, t[i + 1])) {
                    i += 1;
                }
            }
            return v[i];
        }
        let mut i0 = i0;
        if isclose(time, t[i0]) && i0 < n - 1 && isclose(t[i0], t[i0 + 1]) {
            if after_event {
                while i0 < n - 1 && isclose(t[i0], t[i0 + 1]) {
                    i0 += 1;
                }
            }
            return v[i0];
        }
        let (i0, i1) = (i0 - 1, i0);
        let (t0, t1) = (t[i0], t[i1]);
        let w0 = (t1 - time) / (t1 - t0);
        let w1 = 1.0 - w0;
        w0 * v[i0] + w1 * v[i1]
    }

    /// fmpy's `Input.findEvents`: repeated times, and the times at which a discrete column
    /// changes.
    fn events(&self, discrete_columns: &[usize]) -> Vec<f64> {
        let mut events = vec![f64::INFINITY];
        let t = &self.time;
        if t.len() >= 2 {
            for i in 0..t.len() - 1 {
                if t[i + 1] - t[i] == 0.0 {
                    events.push(t[i]);
                }
            }
            for &c in discrete_columns {
                let v = &self.columns[c];
                for i in 0..v.len() - 1 {
                    if v[i + 1] != v[i] {
                        events.push(t[i + 1]);
                    }
                }
            }
        }
        events.sort_by(f64::total_cmp);
        events.dedup();
        events
    }
}

/// `NAME=VALUE` into `params`, the name and type from the FMU's variable table.
fn set_param(params: &mut Params, assignment: &str) -> Result<(), String> {
    let (name, value) = assignment
        .split_once('=')
        .ok_or(format!("--param {assignment}: expected NAME=VALUE"))?;
    let bad = || format!("--param {assignment}: bad value");
    let slot = ParamSlot::ALL
        .into_iter()
        .find(|p| p.name() == name)
        .ok_or(format!("--param {name}: unknown parameter"))?;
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

struct Options {
    input: String,
    output: String,
    start: f64,
    stop: f64,
    interval: f64,
    max_vehicles: usize,
    params: Params,
}

fn parse_args() -> Result<Options, String> {
    let mut args = std::env::args().skip(1);
    let (mut input, mut output, mut stop, mut interval) = (None, None, None, None);
    let (mut start, mut max_vehicles, mut params) = (0.0, 16, Params::default());
    while let Some(flag) = args.next() {
        let mut value = || args.next().ok_or(format!("{flag} needs a value"));
        let number = |v: String| {
            v.parse::<f64>()
                .map_err(|_| format!("{flag}: bad number {v}"))
        };
        match flag.as_str() {
            "--input" => input = Some(value()?),
            "--output" => output = Some(value()?),
            "--start" => start = number(value()?)?,
            "--stop" => stop = Some(number(value()?)?),
            "--interval" => interval = Some(number(value()?)?),
            "--max-vehicles" => {
                max_vehicles = value()?.parse().map_err(|_| "--max-vehicles: bad number")?
            }
            "--param" => set_param(&mut params, &value()?)?,
            other => return Err(format!("unknown argument {other}")),
        }
    }
    Ok(Options {
        input: input.ok_or("--input is required")?,
        output: output.ok_or("--output is required")?,
        start,
        stop: stop.ok_or("--stop is required")?,
        interval: interval
            .filter(|h| *h > 0.0)
            .ok_or("--interval > 0 is required")?,
        max_vehicles,
        params,
    })
}

/// The input columns, by name, of a group of `max_vehicles`.
fn input_columns(table: &Table, m: usize) -> Result<(Vec<usize>, Vec<[usize; 4]>), String> {
    let find = |name: &str| {
        table
            .column(name)
            .ok_or(format!("{}: input column {name} is missing", table.path))
    };
    let own = OwnInput::ALL
        .iter()
        .map(|&o| find(&Slot::Own(o).name()))
        .collect::<Result<Vec<_>, _>>()?;
    let mut neighbours = Vec::with_capacity(m);
    for j in 0..m {
        let mut columns = [0; 4];
        for (c, f) in columns.iter_mut().zip(NeighbourInput::ALL) {
            *c = find(&Slot::NeighbourIn(j, f).name())?;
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

fn run(opts: Options) -> Result<(), String> {
    let table = read_table(&opts.input)?;
    let m = opts
        .max_vehicles
        .checked_sub(1)
        .ok_or("--max-vehicles must be >= 1")?;
    let (own, neighbours) = input_columns(&table, m)?;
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
    let mut discrete: Vec<usize> = neighbours.iter().map(|n| n[3]).collect();
    discrete.extend(tunable.iter().map(|(c, _)| *c));
    let events = table.events(&discrete);

    let params_at = |base: &Params, time: f64, after_event: bool| {
        let mut p = base.clone();
        for (c, slot) in &tunable {
            // A Real into a Real parameter: never refused.
            let _ = slot.set(
                &mut p,
                Value::Float64(table.value(*c, time, true, after_event)),
            );
        }
        p
    };
    let inputs_at = |time: f64| {
        let v = |c: usize| table.value(c, time, false, true);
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
                valid: table.value(n[3], time, true, true) != 0.0,
            })
            .collect();
        inputs
    };

    let initial = params_at(&opts.params, opts.start, false);
    let mut controller = Controller::new(initial.clone(), m)
        .map_err(|e| format!("parameter {}: {}", e.name, e.message))?;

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
    write_row(&mut out, opts.start, &before);

    let (start, stop, interval) = (opts.start, opts.stop, opts.interval);
    let mut time = start;
    let mut n_steps: u64 = 0;
    while !(time > stop || isclose(time, stop)) {
        let next_regular = start + (n_steps + 1) as f64 * interval;
        let mut next = next_regular;
        let next_event = events
            .iter()
            .copied()
            .find(|&e| e > time && !isclose(e, time))
            .unwrap_or(f64::INFINITY);
        if next > next_event && !isclose(next, next_event) {
            next = next_event;
        }
        if next > stop && !isclose(next, stop) {
            next = stop;
        }
        let params = params_at(controller.params(), time, true);
        if &params != controller.params() {
            controller
                .set_params(params)
                .map_err(|e| format!("t = {time}: parameter {}: {}", e.name, e.message))?;
        }
        let outputs = controller.step(time, &inputs_at(time));
        time = next;
        write_row(&mut out, time, &outputs);
        if isclose(time, next_regular) {
            n_steps += 1;
        }
    }
    std::fs::write(&opts.output, out).map_err(|e| format!("{}: {e}", opts.output))
}

fn main() -> ExitCode {
    match parse_args().and_then(run) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("control_replay: {e}");
            ExitCode::FAILURE
        }
    }
}
