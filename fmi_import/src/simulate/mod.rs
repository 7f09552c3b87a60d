//! One co-simulation FMU, simulated exactly as fmpy 0.3.32's
//! `simulate_fmu` does it (`simulation.py`: `simulate_fmu`, `simulateCS`, `Input`,
//! `Recorder`), so that the two give the same numbers.
//!
//! The loop: `fmi2Instantiate`, `fmi2SetupExperiment(tolerance, start, stop)`, start values
//! settable in Instantiated, `fmi2EnterInitializationMode`, start values settable in
//! Initialization Mode, inputs at the start time, `fmi2ExitInitializationMode`, record. Then
//! per step: the next regular point is `start + (n + 1) * interval` (multiplied, never
//! accumulated); an FMU that can vary its step also stops at input events and at the stop
//! time; inputs are applied at the step's left end (after any event there);
//! `fmi2DoStep(t, h, fmi2True)`; record; `n` advances when the regular point was reached. A
//! step discarded with `fmi2Terminated` ends the simulation at the last successful time.
//!
//! FMI 3.0 (fmpy's `simulateCS` for `fmiVersion` 3.0, event mode and early return not used):
//! the same loop, with start values settable in Instantiated set before
//! `fmi3EnterInitializationMode(tolerance, start, stop)`; `fmi3DoStep` reports
//! `terminateSimulation`, which ends the simulation after recording the step; an early return
//! is an error (it was not allowed), and so is any status worse than fmi3Warning. The default
//! output interval is the CoSimulation's `fixedInternalStepSize` when it has one.

mod background;
mod error;
mod input;
mod recorder;
mod signals;

pub use background::BackgroundCsv;
pub use error::{SetupError, SignalsError};
use fmi::{fmi2Status, fmi2StatusKind};

pub use input::{isclose, locate, next_event, time_events, Input, Pick};
pub use recorder::{
    default_output_variables, Column, CsvRows, Recorder, RowFormatter, RowSink, SimulationResult,
    Values,
};
pub use signals::{
    parse_signals, push_numpy_float32, push_python_repr, python_repr, read_signals, SignalTable,
};

use crate::fmu::{
    Causality, FmiVersion, Fmu, FmuError, Initial, Instance, ModelDescription, ScalarVariable,
    Value, Variability, VariableType,
};

/// What to simulate, besides the FMU.
#[derive(Clone, Debug, Default)]
pub struct SimulationOptions {
    /// Start time, s; `None`: the DefaultExperiment's, else 0.
    pub start_time: Option<f64>,
    /// Stop time, s; `None`: the DefaultExperiment's, else the start time + 1.
    pub stop_time: Option<f64>,
    /// Output interval, s; `None`: derived as fmpy derives it ([`experiment`]).
    pub output_interval: Option<f64>,
    /// Relative tolerance handed to the FMU; `None`: the DefaultExperiment's, if any.
    pub relative_tolerance: Option<f64>,
    /// Start values as text, converted by the variable's type as fmpy converts them.
    pub start_values: Vec<(String, String)>,
    /// Input signals, applied as fmpy's `Input` applies them.
    pub input: Option<SignalTable>,
    /// Variables to record; `None`: [`default_output_variables`].
    pub output_variables: Option<Vec<String>>,
    /// `loggingOn` at instantiation: the FMU logs its debug messages.
    pub debug_logging: bool,
}

/// The resolved times of a simulation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Experiment {
    /// Start time, s.
    pub start_time: f64,
    /// Stop time, s.
    pub stop_time: f64,
    /// Output interval, s.
    pub output_interval: f64,
    /// Relative tolerance handed to the FMU, if any.
    pub tolerance: Option<f64>,
}

/// Why a simulation stopped.
#[derive(Debug, thiserror::Error)]
pub enum SimulateError {
    /// Bad options or input, found before the FMU ran.
    #[error("{0}")]
    Setup(SetupError),
    /// The FMU failed; `partial` holds what was recorded until then.
    #[error("at t = {time}: {source}")]
    Fmu {
        /// The simulated time of the failed call, s.
        time: f64,
        /// What was recorded before the failure.
        partial: Box<SimulationResult>,
        /// The FMU's error.
        source: FmuError,
    },
}

/// fmpy's `auto_interval`: a round interval giving 500 to 1000 steps over `duration`.
pub fn auto_interval(duration: f64) -> f64 {
    let mut h = 10f64.powf(duration.log10().round_ties_even() - 3.0);
    let n = duration / h;
    if n >= 2500.0 {
        h *= 5.0;
    } else if n >= 2000.0 {
        h *= 4.0;
    } else if n >= 1000.0 {
        h *= 2.0;
    } else if n <= 200.0 {
        h /= 5.0;
    } else if n <= 250.0 {
        h /= 4.0;
    } else if n <= 500.0 {
        h /= 2.0;
    }
    h
}

/// The start, stop, interval and tolerance, defaulted from the DefaultExperiment exactly as
/// `simulate_fmu` and `simulateCS` derive them.
pub fn experiment(
    md: &ModelDescription,
    options: &SimulationOptions,
) -> Result<Experiment, SetupError> {
    let default = md.default_experiment.unwrap_or_default();
    let start_time = options.start_time.or(default.start_time).unwrap_or(0.0);
    let stop_time = options
        .stop_time
        .or(default.stop_time)
        .unwrap_or(start_time + 1.0);
    let tolerance = options.relative_tolerance.or(default.tolerance);
    if !start_time.is_finite() || !stop_time.is_finite() {
        return Err(SetupError::NotFinite {
            start: start_time,
            stop: stop_time,
        });
    }
    if stop_time < start_time {
        return Err(SetupError::StopBeforeStart {
            start: start_time,
            stop: stop_time,
        });
    }
    let output_interval = match options.output_interval {
        Some(h) => h,
        None => match md
            .co_simulation
            .fixed_internal_step_size
            .or(default.step_size)
        {
            Some(mut h) => {
                if h > 0.0 {
                    while (stop_time - start_time) / h > 1000.0 {
                        h *= 2.0;
                    }
                }
                h
            }
            None => auto_interval(stop_time - start_time),
        },
    };
    if stop_time > start_time && !(output_interval > 0.0 && output_interval.is_finite()) {
        return Err(SetupError::OutputInterval(output_interval));
    }
    Ok(Experiment {
        start_time,
        stop_time,
        output_interval,
        tolerance,
    })
}

/// fmpy's communication points (`simulateCS`): the regular points `start + (n + 1) *
/// interval` (multiplied, never accumulated), cut short at the next input event and at the
/// stop time when the FMU can vary its step. Times are compared with [`isclose`].
#[derive(Clone, Copy, Debug)]
pub struct Grid {
    start: f64,
    stop: f64,
    interval: f64,
    can_vary_step: bool,
    /// Regular points reached so far.
    n_steps: u64,
}

/// One step of a [`Grid`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridStep {
    /// The communication point the step ends at.
    pub to: f64,
    /// The regular point it was aiming for (`to`, unless an event or the stop time came
    /// first).
    pub regular: f64,
}

impl Grid {
    /// The grid of `exp`, for an FMU that can (`canHandleVariableCommunicationStepSize`) or
    /// cannot vary its communication step.
    pub fn new(exp: &Experiment, can_vary_step: bool) -> Grid {
        Grid {
            start: exp.start_time,
            stop: exp.stop_time,
            interval: exp.output_interval,
            can_vary_step,
            n_steps: 0,
        }
    }

    /// The step from `time` with the next input event at `next_event` (infinity if none), or
    /// `None` when the simulation is over: `time` reached the stop time, or the next regular
    /// point of an FMU that cannot vary its step lies past it.
    pub fn next_step(&self, time: f64, next_event: f64) -> Option<GridStep> {
        if time > self.stop || isclose(time, self.stop) {
            return None;
        }
        let regular = self.start + (self.n_steps + 1) as f64 * self.interval;
        let mut to = regular;
        if self.can_vary_step && to > next_event && !isclose(to, next_event) {
            to = next_event;
        }
        if to > self.stop && !isclose(to, self.stop) {
            if !self.can_vary_step {
                return None;
            }
            to = self.stop;
        }
        Some(GridStep { to, regular })
    }

    /// After `step` ended at `time`: the next regular point is aimed at once this one was
    /// reached.
    pub fn reached(&mut self, time: f64, step: GridStep) {
        if isclose(time, step.regular) {
            self.n_steps += 1;
        }
    }
}

/// fmpy's `settable_in_instantiated`.
fn settable_in_instantiated(v: &ScalarVariable) -> bool {
    v.causality == Causality::Input
        || (v.variability != Variability::Constant
            && matches!(v.initial, Some(Initial::Approx | Initial::Exact)))
}

/// fmpy's `settable_in_initialization_mode`.
fn settable_in_initialization_mode(v: &ScalarVariable) -> bool {
    v.causality == Causality::Input
        || (v.causality != Causality::Parameter && v.variability == Variability::Tunable)
        || (v.variability != Variability::Constant && v.initial == Some(Initial::Exact))
}

/// Start values still to set, in model order, with their converted values.
struct StartValues(Vec<(usize, Value)>);

impl StartValues {
    fn new(md: &ModelDescription, given: &[(String, String)]) -> Result<StartValues, SetupError> {
        let mut values = Vec::new();
        for (name, text) in given {
            let index = md
                .variable_index(name)
                .ok_or_else(|| SetupError::NoStartVariable {
                    name: name.clone(),
                    text: text.clone(),
                    model: md.model_name.clone(),
                })?;
            let value =
                md.variables[index]
                    .parse_value(text)
                    .map_err(|error| SetupError::StartValue {
                        name: name.clone(),
                        text: text.clone(),
                        error,
                    })?;
            values.retain(|(i, _)| *i != index); // the last one given wins, as in a dict
            values.push((index, value));
        }
        values.sort_by_key(|(i, _)| *i);
        Ok(StartValues(values))
    }

    /// fmpy's `apply_start_values`: set (one call per variable) those `settable` allows.
    fn apply(
        &mut self,
        instance: &mut Instance,
        md: &ModelDescription,
        settable: fn(&ScalarVariable) -> bool,
    ) -> Result<(), FmuError> {
        let mut remaining = Vec::new();
        for (index, value) in std::mem::take(&mut self.0) {
            let v = &md.variables[index];
            if !settable(v) {
                remaining.push((index, value));
                continue;
            }
            match (&value, v.ty) {
                (Value::Real(x), _) => instance.set_real(&[v.value_reference], &[*x])?,
                (Value::Integer(i), _) => instance.set_integer(&[v.value_reference], &[*i])?,
                (Value::Boolean(b), _) => instance.set_boolean(&[v.value_reference], &[*b])?,
                (Value::String(s), VariableType::String) => {
                    instance.set_string(&[v.value_reference], &[s])?
                }
                (Value::String(_), _) => {
                    unreachable!("parse_value gives Strings only for String variables")
                }
                // FMI 3.0's Float32, Int8 ... UInt64 and Enumeration: fmpy's `set<Type>`
                // (`setInt64` for an Enumeration), the value checked against the type.
                (Value::Float32(_) | Value::Int64(_) | Value::UInt64(_), _) => {
                    instance.set_value(&v.name, &value)?
                }
            }
        }
        self.0 = remaining;
        Ok(())
    }
}

/// Simulate `fmu` as fmpy's `simulate_fmu` does (co-simulation).
pub fn simulate(fmu: &Fmu, options: &SimulationOptions) -> Result<SimulationResult, SimulateError> {
    simulate_into(fmu, options, &mut ())
}

/// [`simulate`], handing `rows` the result after every recorded row (to write it out at
/// once).
pub fn simulate_into(
    fmu: &Fmu,
    options: &SimulationOptions,
    rows: &mut dyn RowSink,
) -> Result<SimulationResult, SimulateError> {
    let md = fmu.model_description();
    let setup = SimulateError::Setup;
    let exp = experiment(md, options).map_err(setup)?;
    let mut start_values = StartValues::new(md, &options.start_values).map_err(setup)?;
    let mut input = match &options.input {
        Some(table) => Some(Input::new(md, table).map_err(setup)?),
        None => None,
    };
    let mut recorder = Recorder::new(md, options.output_variables.as_deref()).map_err(setup)?;
    // The regular grid's rows (capped: a run that stops early should not have claimed it all).
    let grid = (exp.stop_time - exp.start_time) / exp.output_interval;
    if grid.is_finite() && grid >= 0.0 {
        recorder.reserve((grid as usize).saturating_add(2).min(1 << 22));
    }
    if !recorder.skipped_strings().is_empty() {
        let kinds = match md.version {
            FmiVersion::Fmi2 => "String",
            FmiVersion::Fmi3 => "String, Binary and Clock",
        };
        eprintln!(
            "harness: {}: {kinds} variables are left out of the result, as fmpy does: {}",
            fmu.path().display(),
            recorder.skipped_strings().join(", ")
        );
    }
    let can_vary_step = md.co_simulation.can_handle_variable_communication_step_size;

    let name = md.co_simulation.model_identifier.clone();
    let mut instance = fmu
        .instantiate(&name, options.debug_logging)
        .map_err(|source| SimulateError::Fmu {
            time: exp.start_time,
            partial: Box::default(),
            source,
        })?;

    let mut time = exp.start_time;
    let mut run = |instance: &mut Instance,
                   recorder: &mut Recorder,
                   time: &mut f64|
     -> Result<Result<(), SetupError>, FmuError> {
        instance.setup_experiment(exp.tolerance, *time, Some(exp.stop_time))?;
        start_values.apply(instance, md, settable_in_instantiated)?;
        instance.enter_initialization_mode()?;
        start_values.apply(instance, md, settable_in_initialization_mode)?;
        if let Some(input) = &mut input {
            input.apply(instance, *time, false)?;
        }
        instance.exit_initialization_mode()?;
        if !start_values.0.is_empty() {
            let names = start_values
                .0
                .iter()
                .map(|(i, _)| md.variables[*i].name.clone())
                .collect();
            return Ok(Err(SetupError::StartValuesNotSet(names)));
        }
        recorder.sample(instance, *time)?;
        rows.row_recorded(recorder.result());

        let mut grid = Grid::new(&exp, can_vary_step);
        loop {
            let next_input_event = input
                .as_ref()
                .map_or(f64::INFINITY, |i| i.next_event(*time));
            let Some(step) = grid.next_step(*time, next_input_event) else {
                break;
            };
            let next_point = step.to;
            let step_size = next_point - *time;
            if let Some(input) = &mut input {
                input.apply(instance, *time, true)?;
            }
            if instance.is_fmi3() {
                let done = instance.do_step3(*time, step_size, true)?;
                if done.early_return {
                    return Ok(Err(SetupError::EarlyReturn));
                }
                *time = next_point;
                recorder.sample(instance, *time)?;
                rows.row_recorded(recorder.result());
                if done.terminate_simulation {
                    break;
                }
                grid.reached(*time, step);
                continue;
            }
            match instance.do_step(*time, step_size, true) {
                Ok(_) => *time = next_point,
                Err(e) if e.status() == Some(fmi2Status::Discard) => {
                    if instance.get_boolean_status(fmi2StatusKind::Terminated)? {
                        *time = instance.get_real_status(fmi2StatusKind::LastSuccessfulTime)?;
                        recorder.sample(instance, *time)?;
                        rows.row_recorded(recorder.result());
                        break;
                    }
                    return Ok(Err(SetupError::DiscardedForever(Box::new(e))));
                }
                Err(e) => return Err(e),
            }
            recorder.sample(instance, *time)?;
            rows.row_recorded(recorder.result());
            grid.reached(*time, step);
        }
        instance.terminate()?;
        Ok(Ok(()))
    };
    match run(&mut instance, &mut recorder, &mut time) {
        Ok(Ok(())) => Ok(recorder.into_result()),
        Ok(Err(message)) => Err(SimulateError::Setup(message)),
        Err(source) => Err(SimulateError::Fmu {
            time,
            partial: Box::new(recorder.into_result()),
            source,
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn auto_interval_matches_fmpy() {
        // fmpy.util.auto_interval of these durations (Python 3.11, numpy).
        for (duration, expected) in [
            (1.0, 0.002),
            (2.0, 0.004),
            (10.0, 0.02),
            (3.0, 0.005),
            (0.5, 0.0005),
            (100.0, 0.2),
            (7.0, 0.01),
        ] {
            assert_eq!(auto_interval(duration), expected, "{duration}");
        }
    }
}
