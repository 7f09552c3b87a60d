//! One FMU instance: the state machine's current state, the values of all variables, the
//! controller, the FMU states it handed out. Safe Rust: the exports in `exports.rs` turn C
//! arguments into slices and call these methods; every refusal is an `Err` with a message
//! naming the variable or argument, which the export logs with the call's name.
use super::logger::Logger;
use super::machine::MachineState;
use super::snapshot::Snapshot;
use super::values::Values;
use super::variables::{Causality, Slot, Value, VarType, Variability, Variable, VariableTable};
use crate::control::Controller;
use fmi::{fmi2Status, fmi2StatusKind};
use std::collections::HashSet;

/// What a call returns when it does not fail: fmi2OK or fmi2Warning.
pub type CallResult<T = fmi2Status> = Result<T, String>;

/// Relative tolerance of the check that fmi2DoStep's `currentCommunicationPoint` is the end
/// of the previous step: absorbs the rounding between `t + h` and a master's
/// `start + (n + 1) * interval`, refuses a skipped or repeated step.
const TIME_TOLERANCE: f64 = 1e-9;

pub struct Instance {
    pub(crate) log: Logger,
    pub(crate) table: VariableTable,
    pub(crate) state: MachineState,
    /// fmi2SetupExperiment's start time (0 until it is called).
    pub(crate) start_time: f64,
    /// The current communication point: the start time, then the end of the last step.
    pub(crate) time: f64,
    pub(crate) values: Values,
    /// Made at fmi2ExitInitializationMode from the parameters then set.
    pub(crate) controller: Option<Controller>,
    /// Addresses of the `Box<Snapshot>`es handed out as fmi2FMUstate and not yet freed.
    pub(crate) snapshots: HashSet<usize>,
}

impl Instance {
    pub fn new(log: Logger, table: VariableTable) -> Self {
        let values = Values::start(&table);
        Self {
            log,
            table,
            state: MachineState::Instantiated,
            start_time: 0.0,
            time: 0.0,
            values,
            controller: None,
            snapshots: HashSet::new(),
        }
    }

    pub fn state(&self) -> MachineState {
        self.state
    }

    fn variable(&self, vr: u32) -> CallResult<&Variable> {
        self.table.get(vr).ok_or_else(|| {
            format!(
                "unknown value reference {vr} (this FMU has value references 0 to {})",
                self.table.variables().len() - 1
            )
        })
    }

    fn typed_variable(&self, vr: u32, ty: VarType) -> CallResult<&Variable> {
        let v = self.variable(vr)?;
        if v.ty() != ty {
            return Err(format!(
                "value reference {vr} is {}, a {} variable, not a {}; use fmi2Get{}/fmi2Set{}",
                v.name,
                v.ty().name(),
                ty.name(),
                v.ty().name(),
                v.ty().name()
            ));
        }
        Ok(v)
    }

    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> CallResult {
        if !start.is_finite() {
            return Err(format!("startTime = {start} is not a finite number"));
        }
        if let Some(stop) = stop {
            if stop.is_nan() || stop < start {
                return Err(format!("stopTime = {stop} is before startTime = {start}"));
            }
        }
        self.start_time = start;
        self.time = start;
        self.log
            .event(&format!("fmi2SetupExperiment: start time {start}"));
        Ok(fmi2Status::OK)
    }

    pub fn enter_initialization_mode(&mut self) -> CallResult {
        self.state = MachineState::InitializationMode;
        Ok(fmi2Status::OK)
    }

    /// Make the controller from the parameters set so far; log the doubtful ones
    /// ([`crate::control::Params::warnings`]) as warnings and return fmi2Warning then.
    pub fn exit_initialization_mode(&mut self) -> CallResult {
        let params = self.values.params.clone();
        let warnings = params.warnings();
        let controller = Controller::new(params, self.table.neighbours())
            .map_err(|e| format!("parameter {}: {}", e.name, e.message))?;
        self.controller = Some(controller);
        for w in &warnings {
            self.log
                .warning(&format!("fmi2ExitInitializationMode: {w}"));
        }
        self.state = MachineState::StepComplete;
        self.time = self.start_time;
        self.log.event(&format!(
            "fmi2ExitInitializationMode: controller for up to {} neighbours ready at t = {}",
            self.table.neighbours(),
            self.time
        ));
        Ok(if warnings.is_empty() {
            fmi2Status::OK
        } else {
            fmi2Status::Warning
        })
    }

    pub fn terminate(&mut self) -> CallResult {
        self.state = MachineState::Terminated;
        Ok(fmi2Status::OK)
    }

    /// Back to the state after fmi2Instantiate: start values, no controller.
    pub fn reset(&mut self) -> CallResult {
        self.values = Values::start(&self.table);
        self.controller = None;
        self.start_time = 0.0;
        self.time = 0.0;
        self.state = MachineState::Instantiated;
        self.log.event("fmi2Reset: back to the start values");
        Ok(fmi2Status::OK)
    }

    /// The values of `vrs`, all of type `ty`.
    pub fn get_values(&self, vrs: &[u32], ty: VarType) -> CallResult<Vec<Value>> {
        vrs.iter()
            .map(|&vr| Ok(self.values.get(self.typed_variable(vr, ty)?.slot)))
            .collect()
    }

    /// Whether the variable may be set in the current state (FMI 2.0, 4.2.4): inputs and
    /// parameters before the first step; afterwards inputs and tunable parameters; outputs
    /// never.
    fn check_settable(&self, v: &Variable) -> CallResult<()> {
        match v.causality() {
            Causality::Output => Err(format!("{} is an output and cannot be set", v.name)),
            Causality::Input => Ok(()),
            Causality::Parameter => {
                if self.state == MachineState::StepComplete && v.variability() == Variability::Fixed
                {
                    Err(format!(
                        "{} is a fixed parameter: set it before fmi2ExitInitializationMode \
                         (or after fmi2Reset)",
                        v.name
                    ))
                } else {
                    Ok(())
                }
            }
        }
    }

    /// Set `values[i]` to variable `vrs[i]`, all or nothing: a refused value (unknown
    /// reference, wrong type, not settable now, NaN or infinite, parameter out of range)
    /// leaves every variable as it was. Tunable parameters set between steps reach the
    /// controller at the next fmi2DoStep.
    pub fn set_values(&mut self, vrs: &[u32], values: &[Value]) -> CallResult {
        let mut candidate = self.values.clone();
        let mut params_touched = false;
        for (&vr, &value) in vrs.iter().zip(values) {
            let v = self.typed_variable(vr, value.ty())?;
            self.check_settable(v)?;
            if let Value::Real(x) = value {
                if !x.is_finite() {
                    return Err(format!("{} = {x} refused: not a finite number", v.name));
                }
            }
            candidate
                .set(v.slot, value)
                .map_err(|e| format!("{} refused: {e}", v.name))?;
            params_touched |= matches!(v.slot, Slot::Param(_));
        }
        if params_touched {
            candidate
                .params
                .validate()
                .map_err(|e| format!("parameter {} refused: {}", e.name, e.message))?;
        }
        self.values = candidate;
        Ok(fmi2Status::OK)
    }

    /// One communication step: advance the controller to `t` and compute the commands there
    /// from the inputs set for `t` (docs/design.md, "The controller's timing").
    pub fn do_step(&mut self, t: f64, h: f64) -> CallResult {
        if !(h > 0.0 && h.is_finite()) {
            return Err(format!(
                "communicationStepSize = {h} refused: must be positive and finite"
            ));
        }
        let tolerance = TIME_TOLERANCE * self.time.abs().max(1.0);
        if !t.is_finite() || (t - self.time).abs() > tolerance {
            return Err(format!(
                "currentCommunicationPoint = {t} refused: the previous communication point is \
                 {} (steps must follow each other; restore an FMU state to repeat one)",
                self.time
            ));
        }
        // The end of the step becomes the next communication point: it must be finite, or
        // the tolerance above turns infinite and accepts any later point.
        if !(t + h).is_finite() {
            return Err(format!(
                "communicationStepSize = {h} refused: the step would end at t + h = {}, \
                 beyond the range of a double",
                t + h
            ));
        }
        let Some(controller) = self.controller.as_mut() else {
            return Err("no controller (internal error)".into());
        };
        let mut status = fmi2Status::OK;
        if controller.params() != &self.values.params {
            let before = controller.params().warnings();
            controller
                .set_params(self.values.params.clone())
                .map_err(|e| format!("parameter {} refused: {}", e.name, e.message))?;
            for w in self.values.params.warnings() {
                if !before.contains(&w) {
                    self.log.warning(&format!("fmi2DoStep at t = {t}: {w}"));
                    status = fmi2Status::Warning;
                }
            }
        }
        let outputs = controller.step(t, &self.values.inputs);
        if outputs.neighbours.len() != self.table.neighbours() {
            self.state = MachineState::Error;
            return Err(format!(
                "the controller returned {} neighbour outputs for {} slots (internal error)",
                outputs.neighbours.len(),
                self.table.neighbours()
            ));
        }
        let candidate = Values {
            outputs: Some(outputs),
            ..self.values.clone()
        };
        for v in self.table.variables() {
            if v.causality() == Causality::Output {
                if let Value::Real(x) = candidate.get(v.slot) {
                    if !x.is_finite() {
                        self.state = MachineState::Error;
                        // The diverged observer state is never stepped again (the error state
                        // allows no fmi2DoStep); drop it, so that an FMU state taken now holds
                        // only finite numbers and fmi2DeSerializeFMUstate reads it back.
                        controller.reset();
                        return Err(format!(
                            "output {} = {x} at t = {t}: the controller diverged (estimator: \
                             {}); the instance is now in the error state",
                            v.name,
                            self.values.params.observer_in_use()
                        ));
                    }
                }
            }
        }
        self.values = candidate;
        self.time = t + h;
        Ok(status)
    }

    pub fn real_status(&self, kind: fmi2StatusKind) -> CallResult<f64> {
        if kind == fmi2StatusKind::LastSuccessfulTime {
            Ok(self.time)
        } else {
            Err(format!(
                "status kind {} is not defined for fmi2GetRealStatus (only fmi2LastSuccessfulTime)",
                kind.0
            ))
        }
    }

    pub fn boolean_status(&self, kind: fmi2StatusKind) -> CallResult<bool> {
        if kind == fmi2StatusKind::Terminated {
            // The FMU never asks the master to stop.
            Ok(false)
        } else {
            Err(format!(
                "status kind {} is not defined for fmi2GetBooleanStatus (only fmi2Terminated)",
                kind.0
            ))
        }
    }

    /// A copy of everything a future step depends on.
    pub fn snapshot(&self) -> Snapshot {
        Snapshot {
            state: self.state,
            start_time: self.start_time,
            time: self.time,
            values: self.values.clone(),
            controller: self.controller.clone(),
        }
    }

    pub fn restore(&mut self, snapshot: &Snapshot) {
        self.state = snapshot.state;
        self.start_time = snapshot.start_time;
        self.time = snapshot.time;
        self.values = snapshot.values.clone();
        self.controller = snapshot.controller.clone();
    }
}
