//! The controller as a [`Model`] of the export frame: the parameters, inputs and outputs
//! (`Values`) and the [`Controller`] made at fmi2ExitInitializationMode. It calls only the
//! public API of [`crate::control`]; the frame owns the FMI side.
//!
//! The model's part of a serialized FMU state (little-endian, after the frame's header):
//! ```text
//! every parameter and input in table order (Real f64, Integer i32, Boolean u8)
//! outputs present u8 | [every output in table order, f64]
//! controller present u8 | [its parameters in table order | u64 length | Controller::serialize_state]
//! ```
//! The controller's own parameters are stored apart from the instance's because tunable
//! parameters set between steps reach the controller only at the next step.
use super::config::{max_vehicles_for, ConfigError, ConfigSource};
use super::params::ParamSlot;
use super::values::{neighbour_outputs, scalar_outputs, ValueError, Values};
use super::variables::{slots, Slot, TableError, Value, VariableTable, MODEL_IDENTIFIER};
use crate::control::{Controller, Outputs, Params, StateFault};
use fmi_export::bytes::put_value;
use fmi_export::{Causality, Failure, Log, Model, Reader, SetBatch, Status};
use std::path::Path;

/// The group size and where it came from.
#[derive(Clone, Debug)]
pub struct GroupConfig {
    /// The largest group the FMU serves, the vehicle itself included.
    pub max_vehicles: usize,
    /// Where that size came from, for the log.
    pub source: ConfigSource,
}

/// The controller as the export frame's model: its values, and the controller made at
/// fmi2ExitInitializationMode.
pub struct ControllerModel {
    neighbours: usize,
    values: Values,
    /// Made at fmi2ExitInitializationMode from the parameters then set.
    controller: Option<Controller>,
    /// The buffer the next fmi2DoStep writes its outputs into (the previous step's, swapped
    /// out), so a step allocates nothing; the outputs become visible only once checked.
    spare: Outputs,
}

/// The first output (in table order) that is not finite.
/// `in_use`: the neighbour outputs from it on are zero (see [`Controller::in_use`]).
fn first_non_finite(outputs: &Outputs, in_use: usize) -> Option<(Slot, f64)> {
    if let Some((o, x)) = scalar_outputs(outputs)
        .into_iter()
        .find(|(_, x)| !x.is_finite())
    {
        return Some((Slot::Out(o), x));
    }
    for (j, n) in outputs.neighbours.iter().enumerate().take(in_use) {
        if let Some((f, x)) = neighbour_outputs(n)
            .into_iter()
            .find(|(_, x)| !x.is_finite())
        {
            return Some((Slot::NeighbourOut(j, f), x));
        }
    }
    None
}

/// Why the controller's model refused a configuration, a value or a saved state.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// `resources/config.txt` does not give a usable group size.
    #[error("{0}")]
    Config(ConfigError),
    /// No variable table for the configured group size.
    #[error(transparent)]
    Table(#[from] TableError),
    /// A value that cannot go into its slot.
    #[error(transparent)]
    Value(#[from] ValueError),
    /// A parameter combination [`Params::validate`] refuses, in a set call.
    #[error("parameter {name} refused: {message}")]
    ParamRefused {
        /// The parameter's FMU name.
        name: &'static str,
        /// Why.
        message: String,
    },
    /// The parameters of a saved state that [`Params::validate`] refuses.
    #[error("parameter {name}: {message}")]
    StateParam {
        /// The parameter's FMU name.
        name: &'static str,
        /// Why.
        message: String,
    },
    /// The saved controller's parameters that [`Controller::new`] refuses.
    #[error("controller parameter {name}: {message}")]
    ControllerParam {
        /// The parameter's FMU name.
        name: &'static str,
        /// Why.
        message: String,
    },
    /// The saved controller state does not read back.
    #[error("controller state: {0}")]
    ControllerState(StateFault),
    /// The saved controller state is longer than what the controller reads.
    #[error("controller state: {read} of {len} bytes read; the rest is unexplained")]
    ControllerStateLength {
        /// Bytes read.
        read: usize,
        /// Bytes saved.
        len: usize,
    },
    /// A saved state in stepComplete without the controller fmi2DoStep needs.
    #[error("machine state stepComplete without a controller")]
    NoController,
    /// The bytes of a saved state do not read back.
    #[error(transparent)]
    Bytes(#[from] fmi_export::Error),
}

impl ControllerModel {
    fn param_check(params: &Params) -> Result<(), ModelError> {
        params.validate().map_err(|e| ModelError::ParamRefused {
            name: e.name,
            message: e.message,
        })
    }
}

impl Model for ControllerModel {
    type Slot = Slot;
    type Config = GroupConfig;
    type Error = ModelError;

    const IDENTIFIER: &'static str = MODEL_IDENTIFIER;
    const STATE_MAGIC: [u8; 8] = *b"FCFMUST1";

    fn configure(resources: Option<&Path>) -> Result<GroupConfig, ModelError> {
        let (max_vehicles, source) = max_vehicles_for(resources).map_err(ModelError::Config)?;
        Ok(GroupConfig {
            max_vehicles,
            source,
        })
    }

    fn describe(config: &GroupConfig) -> String {
        let source = match &config.source {
            ConfigSource::NoResourceLocation => "no resource location: default".to_string(),
            ConfigSource::Missing(p) => format!("{} not found: default", p.display()),
            ConfigSource::File(p) => p.display().to_string(),
        };
        format!(
            "for groups of up to {} vehicles (group size from {source})",
            config.max_vehicles
        )
    }

    /// The table of a group size is made once per process and copied for each instance:
    /// making it (names, start values, the SHA-256 GUID over its lines) took 9 M instructions
    /// for 64 vehicles, and every fmi2Instantiate asks for it (64 instances: 0.58 G).
    fn table(config: &GroupConfig) -> Result<fmi_export::VariableTable<Slot>, ModelError> {
        type Tables = Vec<(usize, fmi_export::VariableTable<Slot>)>;
        static TABLES: std::sync::Mutex<Tables> = std::sync::Mutex::new(Vec::new());
        let mut tables = TABLES.lock().unwrap_or_else(|p| p.into_inner());
        if let Some((_, table)) = tables.iter().find(|(n, _)| *n == config.max_vehicles) {
            return Ok(table.clone());
        }
        let table = VariableTable::new(config.max_vehicles)?.table().clone();
        tables.push((config.max_vehicles, table.clone()));
        Ok(table)
    }

    fn new(config: &GroupConfig, _table: &fmi_export::VariableTable<Slot>) -> Self {
        Self {
            neighbours: config.max_vehicles - 1,
            values: Values::start(config.max_vehicles - 1),
            controller: None,
            spare: Outputs::default(),
        }
    }

    #[inline(always)]
    fn get(&self, slot: Slot) -> Value {
        self.values.get(slot)
    }

    /// Integer codes that name nothing are refused here; the ranges of the reals, which
    /// depend on each other, in [`Model::check_parameters`].
    #[inline(always)]
    fn check(&self, slot: Slot, value: Value) -> Result<(), ModelError> {
        match slot {
            Slot::Param(p) => p
                .set(&mut self.values.params.clone(), value)
                .map_err(|e| ValueError::Param(e).into()),
            _ => Ok(()),
        }
    }

    fn check_parameters(&self, batch: &SetBatch<'_, Slot>) -> Result<(), ModelError> {
        let mut params = self.values.params.clone();
        for (slot, value) in batch.iter() {
            if let Slot::Param(p) = slot {
                p.set(&mut params, value).map_err(ValueError::Param)?;
            }
        }
        Self::param_check(&params)
    }

    /// Every Float64 input and output is a plain cell (see [`Values`]).
    fn real_cell(&self, slot: Slot) -> Option<u32> {
        self.values.cell(slot).map(|i| i as u32)
    }

    /// The valid flags: any Boolean goes (the only Int32 and Boolean inputs).
    fn accepts_any(&self, slot: Slot) -> bool {
        matches!(
            slot,
            Slot::NeighbourIn(_, super::variables::NeighbourInput::Valid)
        )
    }

    fn real_cells(&self) -> &[f64] {
        self.values.cells()
    }

    fn real_cells_mut(&mut self) -> &mut [f64] {
        self.values.cells_mut()
    }

    #[inline(always)]
    fn set(&mut self, slot: Slot, value: Value) {
        // Checked by `check` and the frame: the type matches and the codes name something.
        let _ = self.values.store(slot, value);
    }

    /// Make the controller from the parameters set so far; log the doubtful ones
    /// ([`crate::control::Params::warnings`]) as warnings and return a warning then.
    fn exit_initialization(&mut self, start_time: f64, log: &dyn Log) -> Result<Status, Failure> {
        let params = self.values.params.clone();
        let warnings = params.warnings();
        let controller = Controller::new(params, self.neighbours)
            .map_err(|e| format!("parameter {}: {}", e.name, e.message))?;
        self.controller = Some(controller);
        for w in &warnings {
            log.warning(&format!("fmi2ExitInitializationMode: {w}"));
        }
        if log.events_enabled() {
            log.event(&format!(
                "fmi2ExitInitializationMode: controller for up to {} neighbours ready at t = {start_time}",
                self.neighbours
            ));
        }
        Ok(if warnings.is_empty() {
            Status::Ok
        } else {
            Status::Warning
        })
    }

    /// Advance the controller to `t` and compute the commands there from the inputs set for
    /// `t`. Tunable parameters set since the last step reach the controller now.
    fn do_step(&mut self, t: f64, _h: f64, log: &dyn Log) -> Result<Status, Failure> {
        let Some(controller) = self.controller.as_mut() else {
            return Err("no controller (internal error)".into());
        };
        let mut status = Status::Ok;
        if controller.params() != &self.values.params {
            let before = controller.params().warnings();
            controller
                .set_params(self.values.params.clone())
                .map_err(|e| format!("parameter {} refused: {}", e.name, e.message))?;
            for w in self.values.params.warnings() {
                if !before.contains(&w) {
                    log.warning(&format!("fmi2DoStep at t = {t}: {w}"));
                    status = Status::Warning;
                }
            }
        }
        let mut outputs = std::mem::take(&mut self.spare);
        let bound = self.values.valid_bound();
        self.values.sync_inputs(bound);
        // Only the outputs of the slots in use are read (the cells of the others are zeroed
        // by publish_outputs), so those of the slots not visited are left unwritten.
        controller.step_into_visited(t, &self.values.inputs, bound, &mut outputs);
        if outputs.neighbours.len() != self.neighbours {
            return Err(Failure::Error(format!(
                "the controller returned {} neighbour outputs for {} slots (internal error)",
                outputs.neighbours.len(),
                self.neighbours
            )));
        }
        if let Some((slot, x)) = first_non_finite(&outputs, controller.in_use()) {
            // The diverged observer state is never stepped again (the error state allows no
            // fmi2DoStep); drop it, so that an FMU state taken now holds only finite numbers
            // and fmi2DeSerializeFMUstate reads it back.
            controller.reset();
            return Err(Failure::Error(format!(
                "output {} = {x} at t = {t}: the controller diverged (estimator: {}); the \
                 instance is now in the error state",
                slot.name(),
                self.values.params.observer_in_use()
            )));
        }
        if let Some(previous) = self.values.outputs.replace(outputs) {
            self.spare = previous;
        }
        self.values.publish_outputs(controller.in_use());
        Ok(status)
    }

    fn save(&self, out: &mut Vec<u8>) {
        let m = self.neighbours;
        for slot in slots(m).filter(|s| s.causality() != Causality::Output) {
            put_value(out, self.values.get(slot));
        }
        out.push(self.values.outputs.is_some() as u8);
        if self.values.outputs.is_some() {
            for slot in slots(m).filter(|s| s.causality() == Causality::Output) {
                put_value(out, self.values.get(slot));
            }
        }
        out.push(self.controller.is_some() as u8);
        if let Some(controller) = &self.controller {
            for p in ParamSlot::ALL {
                put_value(out, p.get(controller.params()));
            }
            let mut state = Vec::new();
            controller.serialize_state(&mut state);
            out.extend_from_slice(&(state.len() as u64).to_le_bytes());
            out.extend_from_slice(&state);
        }
    }

    /// Every code and value checked, and that a stepComplete state has a controller.
    fn restore(&mut self, bytes: &[u8], stepping: bool) -> Result<(), ModelError> {
        let m = self.neighbours;
        let mut r = Reader::new(bytes);
        let mut values = Values::start(m);
        for slot in slots(m).filter(|s| s.causality() != Causality::Output) {
            let value = r.value(slot.ty(), &slot.name())?;
            values.set(slot, value)?;
        }
        values
            .params
            .validate()
            .map_err(|e| ModelError::StateParam {
                name: e.name,
                message: e.message,
            })?;
        if r.flag("outputs")? {
            for slot in slots(m).filter(|s| s.causality() == Causality::Output) {
                let value = r.value(slot.ty(), &slot.name())?;
                values.set(slot, value)?;
            }
        }
        let controller = if r.flag("controller")? {
            let mut params = Params::default();
            for p in ParamSlot::ALL {
                let value = r.value(p.ty(), p.name())?;
                p.set(&mut params, value).map_err(ValueError::Param)?;
            }
            let mut controller =
                Controller::new(params, m).map_err(|e| ModelError::ControllerParam {
                    name: e.name,
                    message: e.message,
                })?;
            let len = r.u64()? as usize;
            let state_bytes = r.take(len)?;
            let read = controller
                .restore_state(state_bytes)
                .map_err(|e| ModelError::ControllerState(e.0))?;
            if read != len {
                return Err(ModelError::ControllerStateLength { read, len });
            }
            Some(controller)
        } else {
            None
        };
        r.finished()?;
        // fmi2DoStep needs the controller: a state cannot be stepComplete without one.
        if stepping && controller.is_none() {
            return Err(ModelError::NoController);
        }
        self.values = values;
        self.controller = controller;
        Ok(())
    }
}
